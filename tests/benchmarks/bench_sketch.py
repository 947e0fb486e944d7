"""Sketch labelling benchmark: accuracy against drawing noise, and time per posture.

Real postures from ../shared/mocap/cmu (random frames of a spread of motions), each drawn
by the simulator (:mod:`sketchmo.core.testing.simulate`) from a random azimuth, written to and
read back from a stroke log, and labelled. Prints one row per noise level:

- joint error: distance of each labelled joint from the one the simulated person meant to
  draw, in % of the figure height (:func:`sketchmo.core.model.body.figure_height`);
- direction error: angle between labelled and intended limb directions, in degrees, over
  limbs drawn at least 5 % of the figure height long (a limb pointing at the viewer has
  no direction to get right); "true" compares with the exact projection instead;
- >90 deg: % of limbs pointing the wrong way (a hand read as the shoulder, the head as
  the pelvis); missing: % of limbs not labelled; ms: labelling time per posture.

Run by hand::

    python tests/benchmarks/bench_sketch.py [--postures 300] [--seed 1] [--quick]
        [--corner-method shortstraw|polyline] [--min-corner-deg 20] [--reverse] [--sweep]
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sketchmo.core.model.body import figure_height
from sketchmo.core.search.features import limb_directions
from sketchmo.core.testing.simulate import example_postures, write_simulated_log
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.sketch.settings import default_sketch_settings
from sketchmo.core.io.strokelog import read_stroke_log

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
MOTIONS = ("02/02_01.amc", "02/02_05.amc", "02/02_03.amc", "05/05_02.amc", "09/09_01.amc",
           "14/14_02.amc", "14/14_06.amc", "16/16_01.amc", "49/49_02.amc", "49/49_06.amc",
           "127/127_05.amc")
NOISE_LEVELS = (0.0, 0.5, 1.0, 1.5, 2.0)


def real_postures(n: int, rng: np.random.Generator) -> tuple[np.ndarray, str]:
    """n random frames from the CMU motions listed above (hand-made ones without data)."""
    try:
        from sketchmo.core.library.scan import load_motion
    except ImportError:
        load_motion = None
    bodies = []
    if load_motion is not None and SHARED.is_dir():
        for rel in MOTIONS:
            path = SHARED / "mocap" / "cmu" / rel
            if path.is_file():
                try:
                    bodies.append(load_motion(path).body)
                except Exception as exc:  # a broken file only shrinks the pool
                    print(f"skipping {rel}: {exc}", file=sys.stderr)
    if not bodies:
        pool = example_postures()
        return pool[rng.integers(0, len(pool), n)], "hand-made postures (no CMU data)"
    picks = [b[rng.integers(0, len(b))] for b in (bodies[i] for i in rng.integers(0, len(bodies), n))]
    return np.asarray(picks), f"{len(bodies)} CMU motions"


def measure(postures: np.ndarray, noise: float, cfg: dict, seed: int, tmp: Path,
            **sim_kwargs) -> dict:
    rng = np.random.default_rng(seed)
    az = rng.uniform(0.0, 2.0 * np.pi, len(postures))
    log_path = tmp / f"bench_{noise}.jsonl"
    sims = write_simulated_log(log_path, postures, az, rng, noise=noise, canvas=(600, 600),
                               **sim_kwargs)
    log = read_stroke_log(log_path)
    assert len(log.postures) == len(sims), (len(log.postures), len(sims))
    jerr, derr, derr_true, missing, times = [], [], [], [], []
    settings = dataclasses.replace(default_sketch_settings(), **cfg)
    for strokes, sim in zip(log.postures, sims):
        t = time.perf_counter()
        lp = label_posture(strokes, settings, canvas=log.canvas)
        times.append(time.perf_counter() - t)
        h = float(figure_height(sim.joints_px))
        jerr.extend(np.linalg.norm(lp.joints_px - sim.joints_px, axis=1) / h * 100.0)
        for target, out in ((sim.joints_px, derr), (sim.true_px, derr_true)):
            d, length = limb_directions(target * [1.0, -1.0])
            keep = (length > 0.05 * h) & lp.present
            cos = np.clip(np.sum(d * lp.directions, axis=-1), -1.0, 1.0)
            out.extend(np.degrees(np.arccos(cos))[keep])
        missing.append(1.0 - lp.present.mean())
    jerr = np.asarray(jerr)
    jerr = jerr[np.isfinite(jerr)]
    return {
        "noise": noise,
        "joint_med": np.median(jerr), "joint_p90": np.percentile(jerr, 90),
        "dir_med": np.median(derr), "dir_p90": np.percentile(derr, 90),
        "dir_true_med": np.median(derr_true),
        "flipped": 100.0 * np.mean(np.asarray(derr) > 90.0),
        "missing": 100.0 * np.mean(missing), "ms": 1000.0 * np.mean(times),
    }


def table(rows: list[dict]) -> str:
    head = ("noise | joint err %H median / p90 | dir err deg median / p90 | vs true median "
            "| >90 deg % | missing % | ms/posture")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['noise']:5.1f} | {r['joint_med']:10.2f} / {r['joint_p90']:5.2f}      "
                     f"| {r['dir_med']:9.2f} / {r['dir_p90']:5.2f}     | {r['dir_true_med']:14.2f} "
                     f"| {r['flipped']:9.2f} | {r['missing']:9.2f} | {r['ms']:10.2f}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--postures", type=int, default=300)
    ap.add_argument("--quick", action="store_true", help="40 postures, noise 0 and 1 (CI smoke)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--corner-method", default=None)
    ap.add_argument("--min-corner-deg", type=float, default=None)
    ap.add_argument("--reverse", action="store_true",
                    help="draw 30 %% of torsos pelvis→head and 20 %% of limbs backwards")
    ap.add_argument("--sweep", action="store_true",
                    help="compare corner methods and thresholds at noise 1")
    args = ap.parse_args()
    if args.quick:
        args.postures = min(args.postures, 40)
    rng = np.random.default_rng(args.seed)
    postures, source = real_postures(args.postures, rng)
    cfg = {}
    if args.corner_method:
        cfg["corner_method"] = args.corner_method
    if args.min_corner_deg is not None:
        cfg["min_corner_deg"] = args.min_corner_deg
    with tempfile.TemporaryDirectory() as tmp:
        if args.sweep:
            print(f"{len(postures)} postures from {source}; noise 1.0")
            for method in ("shortstraw", "polyline"):
                for deg in (10.0, 15.0, 20.0, 30.0):
                    for noise in (0.0, 1.0):
                        r = measure(postures, noise, {**cfg, "corner_method": method,
                                                       "min_corner_deg": deg}, args.seed, Path(tmp))
                        print(f"{method:10s} {deg:4.0f} deg  noise {noise:.0f}: joint {r['joint_med']:.2f}/"
                              f"{r['joint_p90']:.2f} %H, dir {r['dir_med']:.2f}/{r['dir_p90']:.2f} deg")
            return
        sim = {"reverse_torso": 0.3, "reverse_limbs": 0.2} if args.reverse else {}
        levels = (0.0, 1.0) if args.quick else NOISE_LEVELS
        rows = [measure(postures, noise, cfg, args.seed, Path(tmp), **sim) for noise in levels]
    print(f"{len(postures)} postures from {source}, random azimuths, canvas 600x600, "
          f"config {cfg or 'defaults'}{', strokes reversed at random' if args.reverse else ''}")
    print(table(rows))


if __name__ == "__main__":
    main()
