"""``sketchmo query``: stroke logs in, candidate postures and retrieved motions out."""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from sketchmo.core.errors import SketchmoError

from sketchmo.app.cli.common import (TerminalProgress, add_common, config_from, error,
                                     limit_blas_threads, print_json, report_library_problems,
                                     warn)


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("query", help="retrieve motions for sketched key postures (stroke logs)")
    p.add_argument("--library", metavar="PATH",
                   help="folder of .asf/.amc/.bvh (default: [library] path, else the demo library)")
    p.add_argument("--log", metavar="FILE", nargs="+", required=True,
                   help="stroke log(s); each is one query of one or more key postures")
    p.add_argument("--top", metavar="K", type=int, default=None,
                   help="candidates per posture (default: [retrieval] candidates)")
    p.add_argument("--method", choices=("dp", "greedy"), default=None,
                   help="sequence search: global ordering (dp) or the paper's Algorithm 1")
    p.add_argument("--export", metavar="OUT.bvh",
                   help="write the best sequence result as BVH (one file per log)")
    add_common(p)
    p.set_defaults(func=run_query)


def _export_path(out: Path, log: Path, several: bool) -> Path:
    return out.with_name(f"{out.stem}_{log.stem}{out.suffix or '.bvh'}") if several else out


def run_query(args: argparse.Namespace) -> int:
    cfg = config_from(args)
    if cfg is None:
        return 2
    limit_blas_threads(cfg)
    from sketchmo.core.io.strokelog import read_stroke_log
    from sketchmo.core.build.pipeline import open_library
    from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
    from sketchmo.core.sketch.label import label_log

    if args.top is not None and args.top < 1:
        error("--top must be at least 1")
        return 2
    t0 = time.perf_counter()
    try:
        # One log searches a few sketches: answered without waiting for the k-d tree.
        opened = open_library(cfg, args.library, progress=TerminalProgress("loading motions"),
                              notify=warn, defer_tree=len(args.log) == 1)
    except SketchmoError as exc:
        error(str(exc))
        return 1
    report_library_problems(opened)
    if not opened.index.motions:
        error(f"no usable motions in {opened.library_path}")
        return 1
    retriever = Retriever(opened, cfg, notify=warn)
    load_ms = (time.perf_counter() - t0) * 1e3
    status = 0
    several = len(args.log) > 1
    for log_path in args.log:
        t1 = time.perf_counter()
        try:
            log = read_stroke_log(log_path)
        except SketchmoError as exc:
            error(str(exc))
            status = 1
            continue
        for w in log.warnings:
            warn(f"{log_path}: {w}")
        postures = label_log(log, cfg["sketch"])
        t2 = time.perf_counter()
        out_postures, features = [], []
        n_usable = sum(1 for lp in postures if lp.usable)
        for lp in postures:
            entry = {"candidates": [], "warnings": list(lp.warnings)}
            if lp.usable:
                feat = SketchFeature.from_labelled(lp)
                features.append(feat)
                entry["candidates"] = [c.as_dict() for c in retriever.candidates(feat, args.top,
                                                                              n_usable)]
            else:
                entry["warnings"].append("not searched: nothing could be labelled")
            out_postures.append(entry)
        t3 = time.perf_counter()
        results = retriever.sequence(features, method=args.method) if features else []
        t4 = time.perf_counter()
        out = {
            "log": str(log_path),
            "postures": out_postures,
            "sequence": {"results": [r.as_dict() for r in results]},
            "timing_ms": {"load": round(load_ms, 2), "label": round((t2 - t1) * 1e3, 2),
                          "search": round((t3 - t2) * 1e3, 2),
                          "sequence": round((t4 - t3) * 1e3, 2)},
        }
        if args.export:
            target = _export_path(Path(args.export), Path(log_path), several)
            if not results:
                warn(f"{log_path}: nothing retrieved, so nothing exported")
            else:
                from sketchmo.core.io.bvh import write_bvh

                try:
                    motion, _marks = retriever.synthesize(results[0])
                    write_bvh(target, motion)
                    out["export"] = str(target)
                except (OSError, SketchmoError, ValueError) as exc:
                    error(f"export to {target} failed: {exc}")
                    status = 1
        if args.json:
            print_json(out)
        else:
            _print_text(out)
        load_ms = 0.0  # the index is loaded once for all logs
    return status


def _print_text(out: dict) -> None:
    print(f"{out['log']}:")
    for i, p in enumerate(out["postures"], 1):
        print(f"  posture {i}:")
        for w in p["warnings"]:
            print(f"    ! {w}")
        for r, c in enumerate(p["candidates"], 1):
            print(f"    {r:>2}. {c['motion']:<24} frame {c['frame']:>6}  view {c['view']:>2}  "
                  f"score {c['score']:.3f}")
    for n, r in enumerate(out["sequence"]["results"], 1):
        kind = "spliced" if r["synthesized"] else "segment"
        segs = ", ".join(f"{s['motion']} [{s['start']}..{s['end']}]" for s in r["segments"])
        print(f"  result {n} ({kind}, score {r['score']:.3f}): {segs}")
    t = out["timing_ms"]
    print(f"  time: load {t['load']:.0f} ms, label {t['label']:.1f} ms, "
          f"search {t['search']:.1f} ms, sequence {t['sequence']:.1f} ms")
    if "export" in out:
        print(f"  exported {out['export']}")
