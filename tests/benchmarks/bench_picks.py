"""Do picks steer the motion? Through the query CLI, held-out three-posture logs.

Each log: three random frames (≥ 0.4 s apart, distinct poses) of one motion of the
held-out subjects, drawn by the sketch simulator from one azimuth ± 0.2 rad, then a
``select_candidates`` event picking posture 1's third tile (rank 2). All logs go to one
``sketchmo query --json`` run. Reported: the share of first results whose segment for
sketch 1 is in the picked motion within ``[retrieval] duplicate_window_s`` of the picked
frame; the same for the first result's other sketches is not asked.

Run by hand: ``python tests/benchmarks/bench_picks.py [--logs 60] [--method dp]``
(the whole shared CMU set; about a minute a hundred logs once the library is cached).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from sketchmo.app.cli import main as cli_main
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.io.strokelog import write_stroke_log
from sketchmo.core.testing.evaluate import yaw_aligned_error
from sketchmo.core.testing.simulate import simulate_session

SHARED = Path(__file__).resolve().parents[3] / "shared"
HELD_OUT = ("09", "16", "127", "03")
CANVAS = (600, 600)


def held_out_logs(opened, folder: Path, n: int, seed: int, rank: int = 2, posture: int = 1
                  ) -> list[Path]:
    """Write ``n`` simulated three-posture logs picking ``posture``'s tile ``rank``."""
    rng = np.random.default_rng(seed)
    idx = opened.index
    pool = [i for i, m in enumerate(idx.motions) if m.id.split("_")[0] in HELD_OUT]
    out = []
    while len(out) < n:
        info = idx.motions[int(pool[int(rng.integers(len(pool)))])]
        body = opened.motion_body(info.id)
        gap = int(0.4 * info.fps)
        if len(body) < 3 * gap + 2:
            continue
        fr = np.sort(rng.choice(len(body), 3, replace=False))
        if np.min(np.diff(fr)) < gap or min(
                yaw_aligned_error(body[fr[a]], body[fr[b]]) for a, b in ((0, 1), (1, 2), (0, 2))) < 0.1:
            continue
        az = float(rng.uniform(0, 2 * np.pi))
        events, _ = simulate_session(body[fr], az + rng.normal(0, 0.2, 3), rng, canvas=CANVAS)
        t = events[-1]["t"] + 1.0
        events.append({"type": "select_candidates", "t": round(t, 4), "posture": posture,
                       "candidates": [rank]})
        path = folder / f"log{len(out):03d}.jsonl"
        write_stroke_log(path, events, CANVAS)
        out.append(path)
    return out


def passes_through_pick(opened, answer: dict, posture: int, rank: int, window_s: float) -> bool:
    """The first result's segment for sketch ``posture`` is in the picked candidate's
    motion within ``window_s`` of its frame."""
    cands = answer["postures"][posture]["candidates"]
    results = answer["sequence"]["results"]
    if len(cands) <= rank or not results:
        return False
    pick = cands[rank]
    fps = opened.index.motions[opened.index.motion_index[pick["motion"]]].fps
    for seg in results[0]["segments"]:
        for k, f in zip(seg["sketches"], seg["frames"]):
            if k == posture:
                return seg["motion"] == pick["motion"] and abs(f - pick["frame"]) <= window_s * fps
    return False


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--logs", type=int, default=60)
    ap.add_argument("--seed", type=int, default=19)
    ap.add_argument("--method", choices=("dp", "greedy"), default=None)
    ap.add_argument("--library", default=str(SHARED / "mocap" / "cmu"))
    args = ap.parse_args()
    cfg = load_config()
    window = float(cfg["retrieval"]["duplicate_window_s"])
    opened = open_library(cfg, args.library)
    with tempfile.TemporaryDirectory() as tmp:
        logs = held_out_logs(opened, Path(tmp), args.logs, args.seed)
        argv = ["query", "--library", args.library, "--json", "--log", *map(str, logs)]
        if args.method:
            argv += ["--method", args.method]
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            cli_main(argv)
    answers = [json.loads(line) for line in buf.getvalue().splitlines()]
    hits = sum(passes_through_pick(opened, a, 1, 2, window) for a in answers)
    flagged = sum(bool(a["sequence"]["results"])
                  and a["sequence"]["results"][0].get("honours_picks") is False for a in answers)
    seq_ms = np.array([a["timing_ms"]["sequence"] for a in answers])
    print(f"{len(answers)} held-out logs ({args.method or 'default'} method): first result "
          f"through the pick {hits}/{len(answers)} ({100 * hits / max(1, len(answers)):.0f} %), "
          f"flagged as missing a pick {flagged}; sequence p50 {np.median(seq_ms):.1f} ms, "
          f"p95 {np.percentile(seq_ms, 95):.1f} ms")


if __name__ == "__main__":
    sys.exit(main())
