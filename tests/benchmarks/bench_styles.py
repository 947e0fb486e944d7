"""Drawing-style matrix: every style of pen movement x every way of drawing, read and searched.

The reader passes what our own simulator draws; drawings made by other people show what it
has not met. This is the measuring stick for them: each *style*
(:data:`sketchmo.core.testing.drawing_styles.STYLES`: clean = the plain simulator at noise
1, quick = rounded corners and overshoot, cartoon = a big head circle and odd limb
lengths, tremor = a heavy hand tremor drawn slowly at near-zero pressure, sparse = a slow
frame loop's few samples) draws each *way*
(:data:`sketchmo.core.testing.drawing_ways.MATRIX_WAYS`: the rule, another order, merged
limbs, the torso in two, a head circle, an extra stroke, the sides swapped, scenery,
figure-eight legs, the torso on into the standing leg, a tree pose's returning foot). The
styles were written from descriptions of how people draw and then frozen, not tuned to the
reader.

Postures: random frames of the *held-out* CMU subjects 09, 16, 127, 03 (the reader was
tuned on 02, 05, 14, 49), the same ``--per-cell`` frames and random azimuths in every cell.
Each drawing is written to and read back from a stroke log, labelled with
:func:`label_posture` and searched in the shared CMU library (all 8 subjects). Per cell:

- top-4: the drawn motion's posture (benchmark rule of bench_retrieval.py) among the first
  four candidates of a reading the engine offers, each reading searched on its own (the
  "any reading top-4" of bench_drawing.py): for an undecided left / right
  (``lr_ambiguous``) every reading retrieval searches; for the "sides swapped" way also the
  mirrored reading (the user's swap button, as bench_drawing.py counts it). "no swap" is
  the same without the button (it differs only for "sides swapped");
- joint error: distance of each labelled joint from the one the simulated person meant
  (the simulator's intended joints: a cartoon's head joint is the top of its big head),
  % of the intended figure's height (median / p90 over all joints; for an undecided
  left / right, the best of the readings retrieval searches, as bench_drawing.py); elbow
  and knee medians alone;
- forearm / shin direction error: angle between the labelled and the intended elbow ->
  hand / knee -> foot, degrees (median / p90; limbs drawn shorter than 5 % of the figure
  height, foreshortened to a point, are left out, as in tests/test_simulate.py);
- incomplete: drawings with a part missing (their missing limbs count in no error above);
- label ms: wall-clock labelling time per drawing, median / 95th percentile, and the 95th
  percentile of the process's own CPU time (stroke log as read, retrieval not included; on
  a shared machine the wall clock also counts waiting for a core).

Run by hand::

    python tests/benchmarks/bench_styles.py [--per-cell 100] [--seed 1]
        [--styles clean,quick] [--ways "rule,sides swapped"] [--quick] [--out DIR]
        [--failures DIR]

Writes tests/benchmarks/results/styles.txt and styles.png (the full matrix only, or to
``--out``); ``--quick`` (CI smoke: subject 09's library, 4 drawings a cell) writes only
with ``--out``. ``--failures DIR`` plots up to four failing drawings of each cell (missed
top-4 first, then the largest joint errors) to DIR/<style>-<way>.png.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

# -- the engine's entry points (the only imports of sketchmo; module paths may move) ------
from sketchmo.core.config import load_config
from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.model.body import (JOINT_INDEX, JOINTS, LIMB_FROM, LIMB_TO, LIMBS,
                                     figure_height)
from sketchmo.core.retrieval.candidates import reading, readings
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.sketch.settings import SketchSettings, sketch_settings
from sketchmo.core.testing.drawing_styles import STYLES
from sketchmo.core.testing.drawing_ways import MATRIX_WAYS
from sketchmo.core.testing.evaluate import same_posture
from sketchmo.core.testing.simulate import simulate_posture

SHARED = Path(__file__).resolve().parents[3] / "shared"
RESULTS = Path(__file__).resolve().parent / "results"
HELD_OUT = ("09", "16", "127", "03")
#: The subjects the reader's settings are tuned on (``--subjects tuning``): tuning loops use
#: these, reports use HELD_OUT.
TUNING = ("02", "05", "14", "49")
CANVAS = (600, 600)
SWAPPED_WAY = "sides swapped"
#: Joint permutation exchanging the figure's legs only (another arm-leg pairing).
LEGS_SWAPPED_JOINTS = np.arange(len(JOINTS))
for _a, _b in (("r_knee", "l_knee"), ("r_foot", "l_foot")):
    LEGS_SWAPPED_JOINTS[JOINT_INDEX[_a]], LEGS_SWAPPED_JOINTS[JOINT_INDEX[_b]] = \
        JOINT_INDEX[_b], JOINT_INDEX[_a]
ELBOWS = [JOINT_INDEX["r_elbow"], JOINT_INDEX["l_elbow"]]
KNEES = [JOINT_INDEX["r_knee"], JOINT_INDEX["l_knee"]]
FOREARMS = [LIMBS.index(("r_elbow", "r_hand")), LIMBS.index(("l_elbow", "l_hand"))]
SHINS = [LIMBS.index(("r_knee", "r_foot")), LIMBS.index(("l_knee", "l_foot"))]


@dataclasses.dataclass
class Drawing:
    """One drawing of the matrix, read and searched."""

    style: str
    way: str
    hit: bool                 # top-4, any reading offered (and the swap button)
    hit_no_swap: bool         # top-4, any reading offered without the button
    joint_err: np.ndarray     # (12,) % of figure height, NaN where not labelled
    dir_err: np.ndarray       # (11,) degrees, NaN where not labelled or foreshortened
    complete: bool
    label_s: float
    label_cpu_s: float
    misread: list[str]        # strokes not read as what they draw ("head circle as nothing")
    rule: bool                # read in the rule's stroke order
    sim: object = None        # SimulatedPosture and the labelled posture (for --failures)
    lp: object = None
    strokes: list = dataclasses.field(default_factory=list)


def draw_and_label(body: np.ndarray, azimuth: float, way, style, rng,
                   label_settings: SketchSettings):
    """Simulate, write / read as a stroke log, label: (LabelledPosture, sim, strokes as
    read, wall seconds, CPU seconds)."""
    sim = simulate_posture(body, azimuth, rng, noise=1.0, canvas=CANVAS, way=way, style=style)
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                     + [json.dumps(e) for e in sim.events])
    log = parse_stroke_log(text)
    t, c = time.perf_counter(), time.process_time()
    lp = label_posture(log.postures[0], label_settings, canvas=log.canvas)
    return lp, sim, log.postures[0], time.perf_counter() - t, time.process_time() - c


def best_reading(lp, sim) -> np.ndarray:
    """The labelled joints (12, 2) px closest to the intended ones among the readings
    retrieval searches (either side, either arm-leg pairing, for an undecided left/right)."""
    h = float(figure_height(sim.joints_px))
    options = [lp.joints_px]
    if lp.lr_ambiguous:
        options += [lp.swapped().joints_px]
        options += [j[LEGS_SWAPPED_JOINTS] for j in options]

    def median_error(j):
        e = np.linalg.norm(j - sim.joints_px, axis=1) / h
        return np.nanmedian(e) if np.isfinite(e).any() else np.inf
    return min(options, key=median_error)


def errors(joints: np.ndarray, sim) -> tuple[np.ndarray, np.ndarray]:
    """Joint errors (12,) in % of figure height, limb direction errors (11,) in degrees."""
    truth = sim.joints_px
    h = float(figure_height(truth))
    joint_err = np.linalg.norm(joints - truth, axis=1) / h * 100.0
    want = truth[LIMB_TO] - truth[LIMB_FROM]
    got = joints[LIMB_TO] - joints[LIMB_FROM]
    cos = (want * got).sum(axis=1) / np.maximum(
        np.linalg.norm(want, axis=1) * np.linalg.norm(got, axis=1), 1e-12)
    dir_err = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    dir_err[np.linalg.norm(want, axis=1) < 0.05 * h] = np.nan
    dir_err[~np.isfinite(got).all(axis=1)] = np.nan
    return joint_err, dir_err


#: Why the reader left a stroke out, from the start of its message.
IGNORED = (("looks like a scribble", "a scribble"), ("too short", "too short"),
           ("does not touch", "not touching"), ("is extra", "extra"),
           ("ground line", "a ground line"), ("a prop", "a prop"),
           ("does not fit", "not fitting"))


def _sideless(parts) -> list[str]:
    return sorted(p.replace("right ", "").replace("left ", "") for p in parts)


def expected_parts(kind: str) -> list[list[str]]:
    """What a reader should read a stroke of this kind as (left and right not told apart:
    an undecided reading may take either side)."""
    if kind in ("extra", "scenery"):
        return [[]]
    if kind == "head circle":
        return [["head"]]
    if kind in ("torso", "neck"):
        return [["torso"], ["head", "torso"]] + ([["head"]] if kind == "neck" else [])
    if kind.startswith("torso and "):
        return [["leg", "torso"], ["head", "leg", "torso"]]
    if kind in ("arms", "legs"):
        return [[kind[:-1]] * 2]
    return [_sideless([kind])]


def misreadings(lp, kinds: list[str]) -> list[str]:
    """The drawn strokes the reader did not read as what they draw, e.g. "head circle as
    nothing (extra)", "scenery as arm"."""
    out = []
    for i, (kind, parts) in enumerate(zip(kinds, lp.parts)):
        if _sideless(parts) in expected_parts(kind):
            continue
        if parts:
            out.append(f"{kind} as {'+'.join(_sideless(parts))}")
        else:
            why = lp.ignored.get(i, "")
            reason = next((short for key, short in IGNORED if key in why), "left out")
            out.append(f"{kind} as nothing ({reason})")
    return out


def top4(retr: Retriever, feats: list, truth, motion: str, frame: int, fps: float) -> bool:
    """Any of the readings finds the posture among its own first four candidates."""
    for f in feats:
        if any(same_posture(c.body, truth, c.motion, c.frame, motion, frame, fps)
               for c in retr.candidates(f, 4)):
            return True
    return False


def measure_cell(style_name: str, way_name: str, trials: list, opened, retr: Retriever,
                 cfg: dict, seed: int, keep: bool) -> list[Drawing]:
    rng = np.random.default_rng(seed)
    label_settings = sketch_settings(cfg)[0]
    out = []
    for motion, frame, az in trials:
        info = opened.index.motions[motion]
        truth = opened.motion_body(info.id)[frame]
        lp, sim, strokes, dt, dc = draw_and_label(truth, az, MATRIX_WAYS[way_name],
                                              STYLES[style_name], rng, label_settings)
        joint_err, dir_err = errors(best_reading(lp, sim), sim)
        hit = hit_no_swap = False
        if lp.usable:
            feat = SketchFeature.from_labelled(lp)
            offered = [dataclasses.replace(reading(feat, m, lg), lr_ambiguous=False)
                       for m, lg in readings(feat, retr.settings)]
            hit_no_swap = top4(retr, offered, truth, info.id, frame, info.fps)
            hit = hit_no_swap
            if way_name == SWAPPED_WAY and not hit:
                hit = top4(retr, [feat.mirrored()], truth, info.id, frame, info.fps)
        out.append(Drawing(style_name, way_name, hit, hit_no_swap, joint_err, dir_err,
                           bool(lp.complete), dt, dc, misreadings(lp, sim.kinds), lp.reading_kind == "rule",
                           *((sim, lp, strokes) if keep else ())))
    return out


def summarise(cell: list[Drawing]) -> dict:
    def pct(values, q):
        v = np.asarray(values, dtype=np.float64)
        v = v[np.isfinite(v)]
        return float(np.percentile(v, q)) if len(v) else float("nan")
    joints = np.concatenate([d.joint_err for d in cell])
    elbows = np.concatenate([d.joint_err[ELBOWS] for d in cell])
    knees = np.concatenate([d.joint_err[KNEES] for d in cell])
    forearms = np.concatenate([d.dir_err[FOREARMS] for d in cell])
    shins = np.concatenate([d.dir_err[SHINS] for d in cell])
    n = len(cell)
    ms = [1000.0 * d.label_s for d in cell]
    cpu_ms = [1000.0 * d.label_cpu_s for d in cell]
    misread = Counter(m for d in cell for m in set(d.misread))
    return {"style": cell[0].style, "way": cell[0].way, "n": n,
            "top4": 100.0 * sum(d.hit for d in cell) / n,
            "top4_no_swap": 100.0 * sum(d.hit_no_swap for d in cell) / n,
            "joint_med": pct(joints, 50), "joint_p90": pct(joints, 90),
            "elbow_med": pct(elbows, 50), "knee_med": pct(knees, 50),
            "forearm_med": pct(forearms, 50), "forearm_p90": pct(forearms, 90),
            "shin_med": pct(shins, 50), "shin_p90": pct(shins, 90),
            "incomplete": 100.0 * sum(not d.complete for d in cell) / n,
            "ms_med": pct(ms, 50), "ms_p95": pct(ms, 95), "cpu_p95": pct(cpu_ms, 95),
            "rule": 100.0 * sum(d.rule for d in cell) / n,
            "misread_any": 100.0 * sum(bool(d.misread) for d in cell) / n,
            "misread_miss": 100.0 * sum(bool(d.misread) for d in cell if not d.hit)
            / max(sum(not d.hit for d in cell), 1),
            "misread": [(m, 100.0 * c / n) for m, c in misread.most_common(3)]}


COLUMNS = ("style", "way", "top-4 %", "no swap %", "joint %H med / p90", "elbow / knee %H",
           "forearm deg med / p90", "shin deg med / p90", "incomplete %",
           "label ms med / p95 (cpu p95)")


def table(rows: list[dict]) -> str:
    widths = (8, 18, 7, 9, 18, 15, 21, 18, 12, 27)
    head = " | ".join(f"{c:<{w}}" for c, w in zip(COLUMNS, widths))
    lines = [head, "-" * len(head)]
    for r in rows:
        cells = (r["style"], r["way"], f"{r['top4']:.1f}", f"{r['top4_no_swap']:.1f}",
                 f"{r['joint_med']:.2f} / {r['joint_p90']:.2f}",
                 f"{r['elbow_med']:.2f} / {r['knee_med']:.2f}",
                 f"{r['forearm_med']:.1f} / {r['forearm_p90']:.1f}",
                 f"{r['shin_med']:.1f} / {r['shin_p90']:.1f}", f"{r['incomplete']:.1f}",
                 f"{r['ms_med']:.1f} / {r['ms_p95']:.1f} ({r['cpu_p95']:.1f})")
        lines.append(" | ".join(f"{c:<{w}}" for c, w in zip(cells, widths)))
    return "\n".join(lines)


def misread_table(rows: list[dict]) -> str:
    """Per cell: drawings with a stroke not read as what it draws, the share of the
    top-4 misses that have one, and the commonest misreadings."""
    lines = ["How the drawings were read, per cell: % read by the rule's stroke order | % of "
             "drawings with a stroke not read as what it draws (left / right not told apart) | "
             "% of the top-4 misses with one | the commonest such (% of drawings)"]
    for r in rows:
        common = "; ".join(f"{m} {v:.0f}" for m, v in r["misread"]) or "-"
        lines.append(f"{r['style']:<8} | {r['way']:<18} | {r['rule']:5.1f} | "
                     f"{r['misread_any']:5.1f} | "
                     f"{r['misread_miss']:5.1f} | {common}")
    return "\n".join(lines)


def targets(rows: list[dict]) -> str:
    """Issue 18's targets, checked on the matrix."""
    by = {(r["style"], r["way"]): r for r in rows}
    base = by.get(("clean", "rule"))
    lines = []
    if base is not None:
        far = [f"{s}/{w} {r['top4']:.1f}" for (s, w), r in by.items()
               if r["top4"] < base["top4"] - 3.0]
        lines.append(f"cells more than 3 points below clean/rule top-4 ({base['top4']:.1f} %): "
                     f"{len(far)} of {len(rows)}" + (f": {', '.join(far)}" if far else ""))
    for (s, w), r in by.items():
        if s == "quick" and w == "rule":
            lines.append(f"quick/rule: elbow median {r['elbow_med']:.2f} %H (target <= 1.5), "
                         f"forearm median {r['forearm_med']:.1f} deg (<= 4), p90 "
                         f"{r['forearm_p90']:.1f} deg (<= 12)")
    for s in dict.fromkeys(r["style"] for r in rows):
        rule, swapped = by.get((s, "rule")), by.get((s, SWAPPED_WAY))
        if rule and swapped:
            lines.append(f"{s}: sides swapped top-4 {swapped['top4']:.1f} % (no swap button "
                         f"{swapped['top4_no_swap']:.1f} %) vs rule {rule['top4']:.1f} % "
                         f"(target: within 3 points)")
    return "\n".join(lines)


def plot(rows: list[dict], path: Path) -> None:
    """Heat maps, styles x ways: top-4, joint error, elbow error, forearm and shin
    direction error (medians), labelling time p95."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    styles = list(dict.fromkeys(r["style"] for r in rows))
    ways = list(dict.fromkeys(r["way"] for r in rows))
    by = {(r["style"], r["way"]): r for r in rows}
    panels = [("top4", "top-4 %, any reading offered (higher is better)", "RdYlGn", "{:.0f}",
               (50.0, 100.0)),
              ("joint_med", "joint error median, % of figure height", "RdYlGn_r", "{:.1f}",
               (0.0, 6.0)),
              ("elbow_med", "elbow error median, % of figure height", "RdYlGn_r", "{:.1f}",
               (0.0, 6.0)),
              ("forearm_med", "forearm direction error median, degrees", "RdYlGn_r", "{:.0f}",
               (0.0, 20.0)),
              ("shin_med", "shin direction error median, degrees", "RdYlGn_r", "{:.0f}",
               (0.0, 20.0)),
              ("ms_p95", "labelling time p95, ms", "RdYlGn_r", "{:.0f}", (0.0, 40.0))]
    fig, axes = plt.subplots(3, 2, figsize=(17, 13.5))
    n = rows[0]["n"]
    fig.suptitle(f"Drawing styles x ways: {n} drawings a cell, held-out CMU subjects "
                 f"{', '.join(HELD_OUT)}, CMU library", fontsize=14)
    for ax, (key, title, cmap, fmt, (lo, hi)) in zip(axes.ravel(), panels):
        grid = np.array([[by[(s, w)][key] if (s, w) in by else np.nan for w in ways]
                         for s in styles])
        ax.imshow(grid, cmap=cmap, vmin=lo, vmax=hi, aspect="auto")
        ax.set_title(title, fontsize=12)
        ax.set_xticks(range(len(ways)))
        ax.set_xticklabels(ways, rotation=35, ha="right", fontsize=10)
        ax.set_yticks(range(len(styles)))
        ax.set_yticklabels(styles, fontsize=11)
        for i, s in enumerate(styles):
            for j, w in enumerate(ways):
                if (s, w) not in by:
                    continue
                v = grid[i, j]
                text = fmt.format(v)
                if key == "top4" and w == SWAPPED_WAY:
                    text += f"\n({by[(s, w)]['top4_no_swap']:.0f})"
                ax.text(j, i, text, ha="center", va="center", fontsize=10,
                        color="black" if np.isfinite(v) else "gray")
    fig.text(0.01, 0.005, "top-4 of sides swapped: with the swap button (without it)",
             fontsize=10)
    fig.tight_layout(rect=(0, 0.015, 1, 0.97))
    fig.savefig(path, dpi=80)
    plt.close(fig)


def plot_failures(cell: list[Drawing], path: Path, k: int = 4) -> int:
    """Up to ``k`` failing drawings of a cell (missed top-4 first, then the largest median
    joint errors): the strokes as read (numbered at their start, with what each was read
    as), the intended figure (red) and the labelled one (blue)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def badness(d):
        e = d.joint_err[np.isfinite(d.joint_err)]
        return (not d.hit, float(np.median(e)) if len(e) else np.inf)
    worst = [d for d in sorted(cell, key=badness, reverse=True)[:k]
             if not d.hit or badness(d)[1] > 3.0]
    if not worst:
        return 0
    cols = min(2, len(worst))
    rows = (len(worst) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(7 * cols, 7.6 * rows), squeeze=False)
    for ax in axes.ravel()[len(worst):]:
        ax.axis("off")
    for ax, d in zip(axes.ravel(), worst):
        pts = [np.asarray(s.xy, float) for s in d.strokes]
        for i, xy in enumerate(pts):
            ax.plot(xy[:, 0], xy[:, 1], "-", color="0.3", lw=1.2)
            ax.plot(xy[:, 0], xy[:, 1], ".", color="0.3", ms=3)
            ax.text(xy[0, 0], xy[0, 1], str(i + 1), color="darkgreen", fontsize=14,
                    fontweight="bold")
        for joints, colour, label in ((d.sim.joints_px, "red", "intended"),
                                      (d.lp.joints_px, "blue", "labelled")):
            for a, b in zip(LIMB_FROM, LIMB_TO):
                ax.plot(joints[[a, b], 0], joints[[a, b], 1], "-", color=colour, lw=2, alpha=0.55)
            ax.plot(joints[:, 0], joints[:, 1], "o", color=colour, ms=4, label=label)
            for name in ("head", "r_elbow", "r_hand", "r_knee", "r_foot"):
                p = joints[JOINT_INDEX[name]]
                if np.isfinite(p).all():
                    ax.text(p[0] + 4, p[1] - 4, name, color=colour, fontsize=9)
        allpts = np.concatenate(pts + [d.sim.joints_px])
        lo, hi = allpts.min(axis=0), allpts.max(axis=0)
        centre, half = 0.5 * (lo + hi), 0.55 * (hi - lo).max() + 10
        ax.set_xlim(centre[0] - half, centre[0] + half)
        ax.set_ylim(centre[1] + half, centre[1] - half)
        ax.set_aspect("equal")
        read = [f"{i + 1}: {', '.join(p) if p else 'ignored: ' + d.lp.ignored.get(i, '?')}"
                for i, p in enumerate(d.lp.parts)]
        read = [f"{r}  [draws: {k}]" for r, k in zip(read, d.sim.kinds)]
        ax.set_title(f"{'hit' if d.hit else 'MISS'}, {d.lp.reading_kind} reading, joint error median "
                     f"{badness(d)[1]:.1f} %H\n" + "\n".join(read), fontsize=9, loc="left")
        ax.legend(fontsize=9, loc="lower right")
    fig.suptitle(f"{cell[0].style} / {cell[0].way}", fontsize=14)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    fig.savefig(path, dpi=70)
    plt.close(fig)
    return len(worst)


def pick(names: str | None, known: dict) -> list[str]:
    if not names:
        return list(known)
    wanted = [n.strip() for n in names.split(",") if n.strip()]
    unknown = [n for n in wanted if n not in known]
    if unknown:
        sys.exit(f"unknown: {', '.join(unknown)} (known: {', '.join(known)})")
    return wanted


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--per-cell", type=int, default=100, help="drawings per style x way")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--styles", help=f"comma-separated, of: {', '.join(STYLES)}")
    ap.add_argument("--ways", help=f"comma-separated, of: {', '.join(MATRIX_WAYS)}")
    ap.add_argument("--quick", action="store_true",
                    help="CI smoke: subject 09's library, 4 drawings a cell, no files written")
    ap.add_argument("--subjects", default="held-out",
                    help="whose postures are drawn: held-out (09,16,127,03: for reports), "
                         "tuning (02,05,14,49: for tuning loops) or a comma-separated list")
    ap.add_argument("--out", type=Path, help="folder for styles.txt and styles.png")
    ap.add_argument("--failures", type=Path, help="folder for plots of failing drawings")
    args = ap.parse_args()
    styles, ways = pick(args.styles, STYLES), pick(args.ways, MATRIX_WAYS)
    cfg = load_config()
    from threadpoolctl import threadpool_limits
    threadpool_limits(limits=int(cfg["retrieval"]["blas_threads"]) or None, user_api="blas")
    tmp = tempfile.TemporaryDirectory() if args.quick else None
    if tmp is not None:
        cfg["index"]["cache_dir"] = tmp.name
        args.per_cell = min(args.per_cell, 4)
    lib = SHARED / "mocap" / "cmu" / ("09" if args.quick else "")
    opened = open_library(cfg, lib)
    retr = Retriever(opened, cfg)
    rng = np.random.default_rng(args.seed)
    subjects = {"held-out": HELD_OUT, "tuning": TUNING}.get(args.subjects,
                                                            tuple(args.subjects.split(",")))
    if args.quick:
        subjects = ("09",)
    pool = [i for i, m in enumerate(opened.index.motions) if Path(m.source).parent.name in subjects]
    if not pool:
        sys.exit(f"no motions of subjects {', '.join(subjects)} in {lib}")
    trials = []
    for _ in range(args.per_cell):
        mi = pool[int(rng.integers(len(pool)))]
        n_frames = len(opened.motion_body(opened.index.motions[mi].id))
        trials.append((mi, int(rng.integers(n_frames)), float(rng.uniform(0, 2 * np.pi))))
    label_posture([np.array([[0.0, 0.0], [0.0, 100.0]])], canvas=CANVAS)  # imports
    if args.failures:
        args.failures.mkdir(parents=True, exist_ok=True)
    rows = []
    t0 = time.perf_counter()
    for si, style in enumerate(styles):
        for wi, way in enumerate(ways):
            seed = args.seed * 1000 + 100 * list(STYLES).index(style) + list(MATRIX_WAYS).index(way)
            cell = measure_cell(style, way, trials, opened, retr, cfg, seed, bool(args.failures))
            rows.append(summarise(cell))
            if args.failures:
                plot_failures(cell, args.failures / f"{style}-{way.replace(' ', '_')}.png")
            print(f"  {style} / {way}: top-4 {rows[-1]['top4']:.1f} % "
                  f"({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
    which = "held-out" if subjects == HELD_OUT else "NOT held-out"
    text = (f"{len(trials)} drawings per cell (style x way) of {which} CMU subjects "
            f"{', '.join(subjects)}; library {lib.name or 'cmu'} ({len(opened.index.motions)} "
            f"motions, {opened.index.n_projected:,} projected postures); noise 1, random "
            f"azimuths, seed {args.seed}\n" + table(rows) + "\n\n" + targets(rows) + "\n\n"
            + misread_table(rows))
    print(text)
    out = args.out or (None if args.quick or args.styles or args.ways or subjects != HELD_OUT
                       else RESULTS)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "styles.txt").write_text(text + "\n")
        plot(rows, out / "styles.png")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
