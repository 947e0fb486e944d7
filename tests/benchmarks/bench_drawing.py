"""Drawing-way benchmark: real CMU postures drawn the ways people draw stick figures.

Each way (:data:`sketchmo.core.testing.drawing_ways.WAYS`: the rule, a head circle, another
stroke order, merged arms and legs, the torso in two strokes, an extra stroke first or
last, strokes backwards, heavy tremor with near-zero pressure, 2-3 samples a stroke,
left / right swapped, the torso drawn on into a leg) re-draws simulated sketches
(noise 1, random azimuth) of random frames of the *held-out* CMU subjects (09, 16, 127, 03;
the figure reader's priors and thresholds were tuned on 02, 05, 14, 49). Each drawing goes
through stroke log -> labelling -> retrieval on the shared CMU library, and the table
gives per way:

- labelled / warned / rejected: complete without a message / usable with messages or
  missing parts / nothing to match;
- rule %: postures read in the rule's order;
- joint error: distance of each labelled joint from the one the simulated person meant,
  % of the figure height (median / p90; for an inferred reading, whose left and right are
  undecided, the best of the readings retrieval searches: either side, either pairing of
  the arms with the legs);
- top-1 / top-4: the sketched posture among the first 1 / 4 candidates (benchmark rule of
  bench_retrieval.py), in the candidate list retrieval gives (for a posture flagged
  ``lr_ambiguous`` it holds every left/right reading, alternating). For the "left/right
  swapped" way it counts when either the labelled or the mirrored reading finds it;
- any reading top-4: the issue's rule for left and right ("both readings offered, so it
  counts when either is found") applied to every undecided posture: each reading
  retrieval offers searched on its own, a hit if any one's first four holds the posture
  (= top-4 for a posture the drawing decides);
- label ms: labelling time per posture, wall-clock median / 95th percentile, and the
  median CPU time (the process's own; on a shared machine the wall clock also counts
  waiting for a core). Timed on the stroke log as read, retrieval not included.

Run by hand::

    python tests/benchmarks/bench_drawing.py [--trials 100] [--seed 1] [--quick]
        [--subjects 02,05,14,49]   # the tuning subjects instead (what the settings were tuned on)

Writes tests/benchmarks/results/drawing.txt and drawing.png (held-out subjects, not with
--quick).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sketchmo.core.config import load_config
from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.model.body import JOINT_INDEX, JOINTS, figure_height
from sketchmo.core.retrieval.candidates import reading, readings
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
from sketchmo.core.sketch.label import SketchSettings, label_posture, sketch_settings
from sketchmo.core.testing.drawing_ways import WAYS
from sketchmo.core.testing.evaluate import same_posture
from sketchmo.core.testing.simulate import simulate_posture

SHARED = Path(__file__).resolve().parents[3] / "shared"
RESULTS = Path(__file__).resolve().parent / "results"
HELD_OUT = ("09", "16", "127", "03")
TUNING = ("02", "05", "14", "49")
CANVAS = (600, 600)


def draw_and_label(body: np.ndarray, azimuth: float, way, rng, sketch: SketchSettings):
    """Simulate, write / read as a stroke log, label: (LabelledPosture, sim, wall seconds,
    CPU seconds)."""
    sim = simulate_posture(body, azimuth, rng, noise=1.0, canvas=CANVAS, way=way)
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                     + [json.dumps(e) for e in sim.events])
    log = parse_stroke_log(text)
    t, c = time.perf_counter(), time.process_time()
    lp = label_posture(log.postures[0], sketch, canvas=log.canvas)
    return lp, sim, time.perf_counter() - t, time.process_time() - c


#: Joint permutation exchanging the figure's legs only (another arm-leg pairing).
LEGS_SWAPPED_JOINTS = np.arange(len(JOINTS))
for _a, _b in (("r_knee", "l_knee"), ("r_foot", "l_foot")):
    LEGS_SWAPPED_JOINTS[JOINT_INDEX[_a]], LEGS_SWAPPED_JOINTS[JOINT_INDEX[_b]] = \
        JOINT_INDEX[_b], JOINT_INDEX[_a]


def joint_errors(lp, sim) -> np.ndarray:
    """Per-joint error in % of figure height (if left/right is undecided, the best of the
    readings retrieval searches: either side, either arm-leg pairing)."""
    h = float(figure_height(sim.joints_px))
    readings = [lp.joints_px]
    if lp.lr_ambiguous:
        readings += [lp.swapped().joints_px]
        readings += [j[LEGS_SWAPPED_JOINTS] for j in readings]
    errs = [np.linalg.norm(j - sim.joints_px, axis=1) / h * 100.0 for j in readings]
    best = min(errs, key=lambda e: np.nanmedian(e) if np.isfinite(e).any() else np.inf)
    return best


def found(retr: Retriever, feats: list[SketchFeature], truth, motion: str, frame: int,
          fps: float) -> tuple[bool, bool]:
    """(top-1, top-4) success over one or more readings of the sketch."""
    top1 = top4 = False
    for f in feats:
        cands = retr.candidates(f, 4)
        ok = [same_posture(c.body, truth, c.motion, c.frame, motion, frame, fps) for c in cands]
        top1 |= bool(ok[:1] and ok[0])
        top4 |= any(ok)
    return top1, top4


def measure_way(name: str, way, trials: list, opened, retr: Retriever, sketch: SketchSettings,
                seed: int) -> dict:
    rng = np.random.default_rng(seed)
    counts = {"labelled": 0, "warned": 0, "rejected": 0, "rule": 0, "top1": 0, "top4": 0,
              "top4_any": 0}
    jerr, times, cpu = [], [], []
    for motion, frame, az in trials:
        info = opened.index.motions[motion]
        truth = opened.motion_body(info.id)[frame]
        lp, sim, dt, dc = draw_and_label(truth, az, way, rng, sketch)
        times.append(dt)
        cpu.append(dc)
        kind = ("rejected" if not lp.usable else
                "labelled" if lp.complete and not lp.warnings else "warned")
        counts[kind] += 1
        counts["rule"] += lp.reading_kind == "rule"
        e = joint_errors(lp, sim)
        jerr.extend(e[np.isfinite(e)])
        feat = SketchFeature.from_labelled(lp)
        # An lr_ambiguous sketch's candidates already come from all its readings; a figure
        # drawn with its sides swapped counts when the swap (the user's button) finds it.
        feats = [feat, feat.mirrored()] if name == "left/right swapped" else [feat]
        t1, t4 = found(retr, feats, truth, info.id, frame, info.fps) if lp.usable else (False, False)
        counts["top1"] += t1
        counts["top4"] += t4
        if lp.usable and feat.lr_ambiguous:
            # The rule for left/right: it counts when a reading offered finds it,
            # here each reading searched on its own (its own first four).
            alone = [dataclasses.replace(reading(feat, m, lg), lr_ambiguous=False)
                     for m, lg in readings(feat, retr.settings)]
            t4 = found(retr, alone, truth, info.id, frame, info.fps)[1]
        counts["top4_any"] += t4
    n = max(len(trials), 1)
    jerr = np.asarray(jerr) if jerr else np.array([np.nan])
    return {"way": name, **{k: 100.0 * v / n for k, v in counts.items()},
            "joint_med": float(np.median(jerr)), "joint_p90": float(np.percentile(jerr, 90)),
            "ms": 1000.0 * float(np.median(times)), "ms_p95": 1000.0 * float(np.percentile(times, 95)),
            "cpu_ms": 1000.0 * float(np.median(cpu))}


def table(rows: list[dict]) -> str:
    head = (f"{'way':<20} | labelled / warned / rejected % | rule % | joint err %H med / p90 "
            f"| top-1 % | top-4 % | any reading top-4 % | label ms med / p95 (cpu med)")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r['way']:<20} | {r['labelled']:8.0f} / {r['warned']:6.0f} / "
                     f"{r['rejected']:8.0f} | {r['rule']:6.0f} | {r['joint_med']:11.2f} / "
                     f"{r['joint_p90']:5.2f} | {r['top1']:7.1f} | {r['top4']:7.1f} | {r['top4_any']:19.1f} | "
                     f"{r['ms']:8.1f} / {r['ms_p95']:5.1f} ({r['cpu_ms']:5.1f})")
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    """Bars of top-4 per way (the grid's first four), a tick at the any-reading top-4, and
    the rule baseline - 3 points as a line; the axis spans 80-100 % (Pillow)."""
    from PIL import Image, ImageDraw

    w, h, left, bar, lo = 900, 74 + 28 * len(rows), 170, 26, 80.0
    img = Image.new("RGB", (w, h), "white")
    d = ImageDraw.Draw(img)
    d.text((10, 8), "top-4 retrieval per way of drawing (held-out CMU subjects), bars: the grid's "
                    "first four; tick: any reading's; blue line: rule baseline - 3 points",
           fill="black")
    scale = (w - left - 130) / (100.0 - lo)

    def at(v: float) -> float:
        return left + (max(v, lo) - lo) * scale

    base = rows[0]["top4"]
    for i, r in enumerate(rows):
        y = 34 + 28 * i
        d.text((10, y + 6), r["way"], fill="black")
        ok = r["top4"] >= base - 3.0
        d.rectangle([left, y, at(r["top4"]), y + bar - 6], fill=(80, 150, 80) if ok else (200, 90, 70))
        d.line([at(r["top4_any"]), y - 2, at(r["top4_any"]), y + bar - 4], fill="black", width=3)
        d.text((max(at(r["top4"]), at(r["top4_any"])) + 6, y + 6),
               f"{r['top4']:.1f} / {r['top4_any']:.1f} %", fill="black")
    for v in range(int(lo), 101, 5):
        d.text((at(v) - 8, h - 22), f"{v}", fill=(90, 90, 90))
    x = at(base - 3.0)
    d.line([x, 30, x, h - 26], fill=(40, 40, 200), width=2)
    img.save(path)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trials", type=int, default=100, help="postures per way")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--quick", action="store_true",
                    help="CI smoke: subject 09's library, 5 postures per way, no files written")
    ap.add_argument("--subjects", default=",".join(HELD_OUT),
                    help="CMU subjects to draw postures of (default: the held-out ones)")
    args = ap.parse_args()
    subjects = tuple(args.subjects.split(","))
    cfg = load_config()
    # As the app runs ([retrieval] blas_threads): OpenBLAS's idle threads spinning would
    # count in the labelling CPU time.
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=int(cfg["retrieval"]["blas_threads"]) or None, user_api="blas")
    tmp = tempfile.TemporaryDirectory() if args.quick else None
    if tmp is not None:
        cfg["index"]["cache_dir"] = tmp.name
        args.trials = min(args.trials, 5)
    lib = SHARED / "mocap" / "cmu" / ("09" if args.quick else "")
    opened = open_library(cfg, lib)
    retr = Retriever(opened, cfg)
    rng = np.random.default_rng(args.seed)
    pool = [i for i, m in enumerate(opened.index.motions)
            if Path(m.source).parent.name in subjects]
    if not pool:
        sys.exit(f"no motions of subjects {args.subjects} in {lib}")
    trials = []
    for _ in range(args.trials):
        mi = pool[int(rng.integers(len(pool)))]
        n_frames = len(opened.motion_body(opened.index.motions[mi].id))
        trials.append((mi, int(rng.integers(n_frames)), float(rng.uniform(0, 2 * np.pi))))
    sketch = sketch_settings(cfg)[0]
    rows = [measure_way(name, way, trials, opened, retr, sketch, args.seed + 1)
            for name, way in WAYS.items()]
    which = "held-out" if subjects == HELD_OUT else "tuning" if set(subjects) <= set(TUNING) else ""
    text = (f"{len(trials)} postures per way from {which} CMU subjects {', '.join(subjects)}; "
            f"library {lib.name or 'cmu'} ({len(opened.index.motions)} motions, "
            f"{opened.index.n_projected:,} projected postures); noise 1, random azimuths\n"
            + table(rows))
    print(text)
    if not args.quick and subjects == HELD_OUT:
        RESULTS.mkdir(exist_ok=True)
        (RESULTS / "drawing.txt").write_text(text + "\n")
        plot(rows, RESULTS / "drawing.png")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
