"""``sketchmo query``: stroke logs in, candidate postures and retrieved motions out."""
from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import TYPE_CHECKING

from sketchmo.core.errors import SketchmoError

from sketchmo.app.cli.common import (TerminalProgress, add_common, config_from, error,
                                     limit_blas_threads, print_json, report_library_problems,
                                     warn)

if TYPE_CHECKING:  # imported when a query runs (`sketchmo --help` pays for none of it)
    from sketchmo.core.retrieval.results import Candidate, SequenceResult
    from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
    from sketchmo.core.sketch.label import LabelledPosture
    from sketchmo.core.sketch.settings import SketchSettings
    from sketchmo.core.retrieval.verdict import VerdictSettings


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
    """Exit 2 on a bad config or argument, 1 when the library cannot be searched or a
    log cannot be read or its export written, else 0."""
    cfg = config_from(args)
    if cfg is None:
        return 2
    limit_blas_threads(cfg)
    # The engine is imported after the BLAS cap and before the clocks start (the steps
    # below import what they use again, at no cost).
    import sketchmo.core.io.strokelog  # noqa: F401
    import sketchmo.core.build.pipeline  # noqa: F401
    import sketchmo.core.retrieval.retriever  # noqa: F401
    import sketchmo.core.sketch.label  # noqa: F401
    from sketchmo.core.sketch.settings import sketch_settings
    from sketchmo.core.retrieval.verdict import verdict_settings

    if args.top is not None and args.top < 1:
        error("--top must be at least 1")
        return 2
    t0 = time.perf_counter()
    retriever = _open_retriever(cfg, args)
    if retriever is None:
        return 1
    label_settings, notes = sketch_settings(cfg)
    judge, more_notes = verdict_settings(cfg)
    for note in notes + more_notes:
        warn(note)
    load_ms = (time.perf_counter() - t0) * 1e3
    status = 0
    for log_path in args.log:
        answer = _query_log(log_path, retriever, label_settings, judge, args.top,
                            args.method)
        if answer is None:
            status = 1
            continue
        out, results = answer
        out["timing_ms"]["load"] = round(load_ms, 2)
        load_ms = 0.0  # the index is loaded once for all logs
        if args.export and not _export_best(out, results, retriever, args.export,
                                            several=len(args.log) > 1):
            status = 1
        if args.json:
            print_json(out)
        else:
            _print_text(out)
    return status


def _open_retriever(cfg: dict, args: argparse.Namespace) -> Retriever | None:
    """The library's retriever, or None after saying why there is nothing to search."""
    from sketchmo.core.build.pipeline import open_library
    from sketchmo.core.retrieval.retriever import Retriever

    try:
        # One log searches a few sketches: answered without waiting for the k-d tree.
        opened = open_library(cfg, args.library, progress=TerminalProgress("loading motions"),
                              notify=warn, defer_tree=len(args.log) == 1)
    except SketchmoError as exc:
        error(str(exc))
        return None
    report_library_problems(opened)
    if not opened.index.motions:
        error(f"no usable motions in {opened.library_path}")
        return None
    return Retriever(opened, cfg, notify=warn)


def _query_log(log_path: str, retriever: Retriever, label_settings: SketchSettings,
               judge: VerdictSettings, top: int | None,
               method: str | None) -> tuple[dict, list[SequenceResult]] | None:
    """One log's answer: its JSON object (``timing_ms`` ``load`` still 0) and the
    sequence results, or None after saying why the log cannot be read."""
    from sketchmo.core.io.strokelog import read_stroke_log
    from sketchmo.core.retrieval.sequence import picks_note
    from sketchmo.core.sketch.label import label_log

    t1 = time.perf_counter()
    try:
        log = read_stroke_log(log_path)
    except SketchmoError as exc:
        error(str(exc))
        return None
    for w in log.warnings:
        warn(f"{log_path}: {w}")
    postures = label_log(log, label_settings)
    t2 = time.perf_counter()
    out_postures, features, shown = _search_postures(postures, retriever, judge, top)
    picks, warnings = _picks(log.candidates, shown, str(log_path))
    t3 = time.perf_counter()
    results = (retriever.sequence(features, picks if any(picks) else None, method=method)
               if features else [])
    t4 = time.perf_counter()
    note = picks_note(results[0], picks) if results else None
    if note:
        warnings.append(f"{log_path}: {note}")
    for w in warnings:
        warn(w)
    out = {
        "log": str(log_path),
        "postures": out_postures,
        "sequence": {"results": [r.as_dict() for r in results]},
        "timing_ms": {"load": 0.0, "label": round((t2 - t1) * 1e3, 2),
                      "search": round((t3 - t2) * 1e3, 2),
                      "sequence": round((t4 - t3) * 1e3, 2)},
    }
    if warnings:
        out["warnings"] = warnings
    return out, results


def _picks(ranks: list[list[int] | None], shown: list[list[Candidate] | None], log_path: str
           ) -> tuple[list[list[Candidate]], list[str]]:
    """The candidates the log's ``select_candidates`` picked (ranks into each posture's
    shown candidates), one list per searched posture; and one-line warnings about picks
    that name no shown candidate or a posture that was not searched."""
    picks, warnings = [], []
    for i, cands in enumerate(shown):
        chosen = (ranks[i] if i < len(ranks) else None) or []
        if cands is None:
            if chosen:
                warnings.append(f"{log_path}: posture {i + 1} was not searched: its picked "
                                f"candidates are ignored")
            continue
        bad = [r for r in chosen if r >= len(cands)]
        if bad:
            warnings.append(f"{log_path}: posture {i + 1} has {len(cands)} candidates: "
                            f"picked rank(s) {', '.join(str(r) for r in bad)} ignored")
        picks.append([cands[r] for r in dict.fromkeys(chosen) if r < len(cands)])
    return picks, warnings


def _search_postures(postures: list[LabelledPosture], retriever: Retriever,
                     judge: VerdictSettings, top: int | None
                     ) -> tuple[list[dict], list[SketchFeature], list[list[Candidate] | None]]:
    """Each posture's candidates, warnings and the engine's verdict (its JSON entry), the
    features of the usable ones for the sequence search, and per posture the candidates
    shown (None: not searched). A drawing that is no stick figure keeps no candidates and
    is not searched for the sequence."""
    from sketchmo.core.retrieval.retriever import SketchFeature
    from sketchmo.core.retrieval.verdict import not_a_figure, posture_verdict

    entries, features, shown = [], [], []
    searched = [lp.usable and not not_a_figure(lp, judge) for lp in postures]
    for lp, search in zip(postures, searched):
        entry = {"candidates": [], "warnings": list(lp.warnings)}
        candidates = []
        if search:
            feat = SketchFeature.from_labelled(lp)
            features.append(feat)
            candidates = retriever.candidates(feat, top, sum(searched))
            entry["candidates"] = [c.as_dict() for c in candidates]
        elif not lp.usable:
            entry["warnings"].append("not searched: nothing could be labelled")
        verdict = posture_verdict(lp, candidates, judge,
                                  demo_library=retriever.opened.is_demo)
        entry.update(verdict.as_dict())
        entries.append(entry)
        shown.append(candidates if search else None)
    return entries, features, shown


def _export_best(out: dict, results: list[SequenceResult], retriever: Retriever, export: str,
                 several: bool) -> bool:
    """Write the log's best result as BVH (then ``out["export"]`` names the file); False
    when the file could not be written."""
    log_path = out["log"]
    target = _export_path(Path(export), Path(log_path), several)
    if not results:
        warn(f"{log_path}: nothing retrieved, so nothing exported")
        return True
    from sketchmo.core.io.bvh import write_bvh

    try:
        motion, _marks = retriever.synthesize(results[0])
        write_bvh(target, motion)
    except (OSError, SketchmoError, ValueError) as exc:
        error(f"export to {target} failed: {exc}")
        return False
    out["export"] = str(target)
    return True


def _print_text(out: dict) -> None:
    print(f"{out['log']}:")
    for i, p in enumerate(out["postures"], 1):
        print(f"  posture {i}: " + ("understood" if p["understood"] else
                                     f"not understood: {p['reason']}"))
        for w in p["warnings"]:
            print(f"    ! {w}")
        for r, c in enumerate(p["candidates"], 1):
            print(f"    {r:>2}. {c['motion']:<24} frame {c['frame']:>6}  view {c['view']:>2}  "
                  f"score {c['score']:.3f}")
    for n, r in enumerate(out["sequence"]["results"], 1):
        kind = "spliced" if r["synthesized"] else "segment"
        segs = ", ".join(f"{s['motion']} [{s['start']}..{s['end']}]" for s in r["segments"])
        picked = ("" if "honours_picks" not in r else
                  ", through the picks" if r["honours_picks"] else ", misses a pick")
        print(f"  result {n} ({kind}, score {r['score']:.3f}{picked}): {segs}")
    for w in out.get("warnings", []):
        print(f"  ! {w}")
    t = out["timing_ms"]
    print(f"  time: load {t['load']:.0f} ms, label {t['label']:.1f} ms, "
          f"search {t['search']:.1f} ms, sequence {t['sequence']:.1f} ms")
    if "export" in out:
        print(f"  exported {out['export']}")
