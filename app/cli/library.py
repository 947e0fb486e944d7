"""``sketchmo inspect`` (one motion file) and ``sketchmo index`` (build or load an index)."""
from __future__ import annotations

import argparse
import warnings

from sketchmo.core.errors import SketchmoError

from sketchmo.app.cli.common import (TerminalProgress, add_common, config_from, error,
                                     limit_blas_threads, print_json, report_library_problems,
                                     warn)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("inspect", help="show a motion file's 12-joint body on one frame")
    p.add_argument("file", help=".amc (its subject's .asf beside it) or .bvh file")
    p.add_argument("--frame", type=int, default=0, help="0-based frame, at the file's own rate")
    add_common(p)
    p.set_defaults(func=run_inspect)
    register_index(sub)


def run_inspect(args: argparse.Namespace) -> int:
    cfg = config_from(args)
    if cfg is None:
        return 2
    from sketchmo.core.config import read_settings
    from sketchmo.core.library.scan import load_motion
    from sketchmo.core.library.settings import LibrarySettings
    from sketchmo.core.model.body import JOINTS
    from sketchmo.core.model.rigs import load_profiles

    settings, notes = read_settings(LibrarySettings, cfg, "library")
    for note in notes:
        warn(note)
    try:
        profiles = load_profiles(settings.rig_profiles or None)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            motion = load_motion(args.file, profiles, settings.amc_default_fps)
        for w in caught:
            warn(str(w.message))
    except SketchmoError as exc:
        error(str(exc))
        return 1
    if not 0 <= args.frame < motion.n_frames:
        error(f"{args.file}: frame {args.frame} out of range (the file has {motion.n_frames} frames, 0..{motion.n_frames - 1})")
        return 1
    body = motion.body[args.frame]
    out = {
        "name": motion.id, "format": motion.format, "rig": motion.rig, "fps": motion.fps,
        "frames": motion.n_frames,
        "joints": {n: [round(float(v), 5) for v in body[i]] for i, n in enumerate(JOINTS)},
    }
    if args.json:
        print_json(out)
    else:
        print(f"{out['name']}  ({out['format']}, rig {out['rig']}, {out['fps']:g} fps, "
              f"{out['frames']} frames{', ' + motion.description if motion.description else ''})")
        print(f"frame {args.frame} — 12-joint body, metres, Y up:")
        for n, (x, y, z) in out["joints"].items():
            print(f"  {n:<8} {x:8.3f} {y:8.3f} {z:8.3f}")
    return 0


def register_index(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("index", help="build (or load from the cache) a library's posture index")
    p.add_argument("--library", metavar="PATH",
                   help="folder of .asf/.amc/.bvh (default: [library] path, else the demo library)")
    p.add_argument("--rebuild", action="store_true", help="ignore the cache")
    add_common(p)
    p.set_defaults(func=run_index)


def run_index(args: argparse.Namespace) -> int:
    cfg = config_from(args)
    if cfg is None:
        return 2
    limit_blas_threads(cfg)
    from sketchmo.core.build.pipeline import open_library

    try:
        opened = open_library(cfg, args.library, progress=TerminalProgress("loading motions"),
                            notify=warn, use_cache=not args.rebuild)
    except SketchmoError as exc:
        error(str(exc))
        return 1
    idx = opened.index
    report_library_problems(opened)
    out = {
        "library": str(opened.library_path), "demo": opened.is_demo,
        "motions": len(idx.motions), "frames": int(opened.n_frames),
        "key_postures": idx.n_key_postures, "views": idx.n_views,
        "projected_postures": idx.n_projected, "skipped": opened.skipped,
        "warnings": opened.warnings,
        "build_s": round(opened.build_s, 3), "cached": opened.cached,
    }
    if args.json:
        print_json(out)
    else:
        kind = "demo library (synthetic)" if opened.is_demo else "library"
        how = "loaded from cache" if opened.cached else "built"
        print(f"{kind} {out['library']}: {out['motions']} motions, {out['frames']} frames, "
              f"{out['key_postures']} key postures × {out['views']} views = "
              f"{out['projected_postures']} projected postures ({how} in {out['build_s']:.2f} s)")
        if opened.skipped:
            print(f"{len(opened.skipped)} file(s) skipped (see the warnings above)")
    if not idx.motions:
        error("no usable motions in the library")
        return 1
    return 0
