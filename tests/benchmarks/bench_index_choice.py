"""Per-log query time of a multi-log ``sketchmo query`` process (what ``[index] kind =
"auto"`` chooses for a process of many searches), one- and three-posture logs.

Logs: the sketch simulator draws random postures of the library's motions (three from one
motion, ≥ 0.4 s apart, for a three-posture log); all go to one ``sketchmo query --json``
run (in this process, the library already cached). Reported per kind of log: p50 / p95 of
``timing_ms`` label + search + sequence, and of the candidate search alone.

Run by hand: ``python tests/benchmarks/bench_index_choice.py --library DIR [--logs 30]``
(e.g. the shared CMU set, or a scale_library.py copy of it).
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import tempfile
from pathlib import Path

import numpy as np

from sketchmo.app.cli import main as cli_main
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.io.strokelog import write_stroke_log
from sketchmo.core.testing.simulate import simulate_session

CANVAS = (600, 600)


def write_logs(opened, folder: Path, n: int, postures: int, seed: int) -> list[Path]:
    rng = np.random.default_rng(seed)
    idx = opened.index
    out = []
    while len(out) < n:
        info = idx.motions[int(rng.integers(len(idx.motions)))]
        body = opened.motion_body(info.id)
        gap = int(0.4 * info.fps)
        if len(body) < postures * gap + 2:
            continue
        fr = np.sort(rng.choice(len(body), postures, replace=False))
        if postures > 1 and np.min(np.diff(fr)) < gap:
            continue
        az = float(rng.uniform(0, 2 * np.pi))
        events, _ = simulate_session(body[fr], az + rng.normal(0, 0.2, postures), rng,
                                     canvas=CANVAS)
        path = folder / f"p{postures}_{len(out):03d}.jsonl"
        write_stroke_log(path, events, CANVAS)
        out.append(path)
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--library", required=True)
    ap.add_argument("--logs", type=int, default=30, help="logs of each kind")
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    opened = open_library(load_config(), args.library, defer_tree=True)
    print(f"{args.library}: {opened.index.n_projected:,} projected postures")
    with tempfile.TemporaryDirectory() as tmp:
        logs = (write_logs(opened, Path(tmp), args.logs, 1, args.seed)
                + write_logs(opened, Path(tmp), args.logs, 3, args.seed + 1))
        del opened
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            cli_main(["query", "--library", args.library, "--json", "--log", *map(str, logs)])
    answers = [json.loads(line) for line in buf.getvalue().splitlines()]
    for kind in (1, 3):
        mine = [a["timing_ms"] for a in answers if len(a["postures"]) == kind]
        total = np.array([sum(t[s] for s in ("label", "search", "sequence")) for t in mine])
        search = np.array([t["search"] for t in mine])
        print(f"  {kind} posture(s), {len(mine)} logs: per log p50 {np.median(total):.1f} ms, "
              f"p95 {np.percentile(total, 95):.1f} ms (candidate search p50 "
              f"{np.median(search):.1f}, p95 {np.percentile(search, 95):.1f} ms)")


if __name__ == "__main__":
    main()
