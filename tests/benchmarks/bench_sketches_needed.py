"""How many sketches does a person need before the clip they want comes first?

A simulated user wants a target clip (a motion of the held-out CMU subjects) and draws its
key postures one at a time: three random frames of the clip, in order, ≥ 0.4 s apart and
distinct poses (pairwise yaw-aligned error ≥ 0.1 m), from one azimuth ± ``--jitter`` rad
(default 0.2) at simulator noise ``--noise`` (default 1), through
the sketch simulator, stroke log and labelling. After each sketch the sequence search runs
on the sketches so far; with picks, the user first picks what the retrieval benchmark's
simulated kiosk user picks (``retrieval_eval.simulated_user``): every tile of the kiosk's
grid (``[gui] candidates``) whose figure is the posture they drew, look-alikes of other
motions included, nothing when no tile shows it. The user stops when the target clip is
the first result (every segment of it is the target clip).

Reported: the share of targets found within 1, 2 and 3 sketches, with and without picks.

Run by hand: ``python tests/benchmarks/bench_sketches_needed.py [--targets 100]`` (the
shared CMU set; a few minutes); ``--quick`` is the CI smoke version (subject 02 alone).
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from retrieval_eval import kiosk_tiles, sequence_trials, simulated_user  # noqa: E402

from sketchmo.core.build.pipeline import open_library  # noqa: E402
from sketchmo.core.config import load_config  # noqa: E402
from sketchmo.core.retrieval.retriever import Retriever  # noqa: E402

SHARED = Path(__file__).resolve().parents[3] / "shared"
HELD_OUT = ("09", "16", "127", "03")
MOST = 3


def targets(opened, cfg: dict, n: int, subjects: tuple[str, ...], seed: int,
            noise: float = 1.0, jitter: float = 0.2):
    """(motion index, frames (3,), sketches) of ``n`` target clips: the retrieval
    benchmark's three-sketch trials (frames 0.4 s apart, poses distinct, one azimuth)."""
    assert MOST == 3, "sequence_trials draws three sketches a clip"
    trials = sequence_trials(opened, cfg, n, noise, seed, view_jitter=jitter,
                             subjects=set(subjects))
    return [(t.motion, t.frames, t.sketches) for t in trials]


def sketches_needed(opened, retriever: Retriever, target, picks: bool, tiles: int
                    ) -> int | None:
    """Sketches drawn until the target clip came first (None: not within three);
    ``tiles``: the kiosk grid the user picks from."""
    mi, frames, sketches = target
    info = opened.index.motions[mi]
    body = opened.motion_body(info.id)
    chosen: list[list] = []
    for n in range(1, MOST + 1):
        chosen.append(simulated_user(retriever, sketches[n - 1], body[int(frames[n - 1])], tiles)
                      if picks else [])
        results = retriever.sequence(sketches[:n], chosen if any(chosen) else None)
        if results and all(s.motion == info.id for s in results[0].segments):
            return n
    return None


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="CI smoke run (subject 02, 6 targets)")
    ap.add_argument("--targets", type=int, default=100)
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--noise", type=float, default=1.0, help="sketch simulator noise")
    ap.add_argument("--jitter", type=float, default=0.2, help="view jitter, radians")
    args = ap.parse_args(argv)
    cfg = load_config()
    tmp = None
    if args.quick:
        tmp = tempfile.TemporaryDirectory()
        cfg["index"]["cache_dir"] = tmp.name
    lib = SHARED / "mocap" / "cmu" / ("02" if args.quick else "")
    subjects = ("02",) if args.quick else HELD_OUT
    n = 6 if args.quick else args.targets
    opened = open_library(cfg, lib)
    retriever = Retriever(opened, cfg)
    trials = targets(opened, cfg, n, subjects, args.seed, args.noise, args.jitter)
    print(f"{len(trials)} target clips of subjects {', '.join(subjects)} (noise {args.noise}, "
          f"view jitter {args.jitter} rad); library "
          f"{len(opened.index.motions)} motions, {opened.index.n_projected:,} projected postures")
    for picks in (False, True):
        needed = [sketches_needed(opened, retriever, t, picks, kiosk_tiles(cfg))
                  for t in trials]
        shares = [sum(k is not None and k <= m for k in needed) / len(trials)
                  for m in range(1, MOST + 1)]
        print(f"  {'with picks   ' if picks else 'without picks'}: found within 1 sketch "
              f"{100 * shares[0]:5.1f} %, 2 {100 * shares[1]:5.1f} %, 3 {100 * shares[2]:5.1f} %")
    return 0


if __name__ == "__main__":
    sys.exit(main())
