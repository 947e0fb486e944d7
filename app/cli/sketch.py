"""``sketchmo sketch``: label the key postures of a stroke log (what the GUI recorded).

Prints, per posture, how its strokes were read (each stroke's parts, or why it was left
out; the rule's stroke order or an inferred reading), the 12 joints in canvas pixels and
what was wrong with the drawing.
Exit status 0 whenever the log could be read (even if a posture has problems: they are
in its warnings); 2 if the log is unusable (missing file, no session header, unknown
version) or the config cannot be read.
"""
from __future__ import annotations

import argparse

from sketchmo.core.model.body import LIMB_NAMES, STROKE_LIMBS
from sketchmo.core.errors import SketchmoError
from sketchmo.core.sketch.label import label_log, sketch_settings
from sketchmo.core.io.strokelog import read_stroke_log
from sketchmo.core.retrieval.verdict import VerdictSettings, posture_verdict, verdict_settings

from sketchmo.app.cli.common import add_common, config_from, error, print_json, warn


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sketch", help="label the sketched postures of a stroke log",
                       description="Read a stroke log (JSON Lines, see README) and print "
                                   "each key posture's 12 joints in canvas pixels.")
    p.add_argument("--log", required=True, metavar="FILE", help="stroke log (.jsonl)")
    add_common(p)
    p.set_defaults(func=run_sketch)


def _posture_json(i: int, lp, candidates, judge: VerdictSettings) -> dict:
    return {
        "index": i,
        "joints": lp.joints_dict(),
        "directions": {name: ([round(float(v), 5) for v in d] if ok else None)
                       for name, d, ok in zip(LIMB_NAMES, lp.directions, lp.present)},
        "present": [name for name, ok in zip(LIMB_NAMES, lp.present) if ok],
        "ok": lp.ok,
        "reading": lp.reading_kind,
        "lr_ambiguous": lp.lr_ambiguous,
        "missing": list(lp.missing),
        "strokes": [({"index": k, "parts": parts} if parts else
                     {"index": k, "parts": [], "ignored": lp.ignored.get(k, "")})
                    for k, parts in enumerate(lp.parts)],
        "candidates": candidates,
        "warnings": list(lp.warnings),
        # The verdict on the drawing alone (``sketch`` searches no library).
        **posture_verdict(lp, None, judge).as_dict(),
    }


def run_sketch(args: argparse.Namespace) -> int:
    cfg = config_from(args)
    if cfg is None:
        return 2
    settings, notes = sketch_settings(cfg)
    judge, more_notes = verdict_settings(cfg)
    for note in notes + more_notes:
        warn(note)
    try:
        log = read_stroke_log(args.log)
        postures = label_log(log, settings)
    except SketchmoError as exc:
        error(str(exc))
        return 2
    for w in log.warnings:
        warn(f"{args.log}: {w}")
    if not log.postures:
        warn(f"{args.log}: no strokes: nothing to label")
    if args.json:
        print_json({
            "canvas": [int(c) if float(c).is_integer() else c for c in log.canvas],
            "postures": [_posture_json(i, lp, c, judge)
                         for i, (lp, c) in enumerate(zip(postures, log.candidates))],
            "log_warnings": list(log.warnings),
        })
        return 0
    w, h = log.canvas
    print(f"{args.log}: {len(postures)} posture{'s' if len(postures) != 1 else ''}, "
          f"canvas {w:g}x{h:g} px")
    for i, lp in enumerate(postures):
        missing = [r for r, ids in STROKE_LIMBS.items() if not lp.present[list(ids)].all()]
        state = "ok" if lp.ok else ("partial (missing " + ", ".join(missing) + ")"
                                    if lp.usable else "unusable")
        how = ("rule reading" if lp.reading_kind == "rule" else "inferred reading") + (
            ", left/right undecided" if lp.lr_ambiguous else "")
        verdict = posture_verdict(lp, None, judge)
        print(f"posture {i + 1}: {state}, {how}, " + (
            "understood" if verdict.understood else f"not understood: {verdict.reason}"))
        for k, parts in enumerate(lp.parts):
            print(f"  stroke {k + 1}: " + (", ".join(parts) if parts else
                                           "ignored (" + lp.ignored.get(k, "") + ")"))
        for name, xy in lp.joints_dict().items():
            where = "-" if xy is None else f"{xy[0]:7.1f} {xy[1]:7.1f}"
            print(f"  {name:<8} {where}")
        for msg in lp.warnings:
            print(f"  ! {msg}")
    return 0
