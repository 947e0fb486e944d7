"""Retrieval quality and speed, against the paper's user-study numbers.

Sketches: the sketch simulator (core/simulate.py) draws real postures of the shared CMU
motions (which are all in the library) from random azimuths, with a person's wobble,
rounded corners, over/undershoot, changed proportions and pressure; each goes through the
stroke log → labelling → retrieval path.

- Single posture: success = one of the top k candidates is the same posture (12-joint
  positions pelvis-centred and yaw-aligned within 0.15 m mean joint distance, or the same
  motion within 0.25 s). Paper (user study): 93 %.
- Sequence: 3 sketches from one motion, ≥ 0.4 s apart, distinct poses, one azimuth ± 0.2
  rad. Strict success = the first result has a segment of the target motion covering the
  sketched frames; lenient = the first result matched every sketch, in order, to the same
  posture in the target motion; fair rule = the first result matched every sketch, in
  order, on a frame of the sketched 3D pose, in any motion. Paper: 85–95 % per
  participant. Picks: *auto* picks nothing; the *simulated user* picks as below.
- The simulated user (``retrieval_eval.simulated_user``) is a person at the kiosk. For
  each sketch they look at the kiosk's grid (``[gui] candidates`` tiles) and pick every
  tile whose figure is the posture they drew (within the posture rule's 0.15 m), and
  nothing when no tile shows it. A look-alike posture of another motion counts: a tile
  shows one frame's figure, a person cannot tell from it which clip it belongs to, and a
  figure within the benchmark's own same-posture bound is one they would take for theirs.
  Picks are obeyed (issue 19: the result passes through a picked posture in its motion,
  through one of several), so where a sketch's grid showed only look-alikes the first
  result passes through one of them: it has every drawn posture (fair rule, what this
  person asked for) but is not all the target motion (strict, lenient). The strict and
  lenient rows with picks measure how often the grid showed the target motion's own frame,
  not whether picks are followed.
- Speed, end to end from a finished stroke log, at paper scale (≥ 222,584 projected
  postures): single posture (parse + label + search), 3-sketch sequence (parse + label +
  search + sequence + splice).

Run by hand: ``python tests/benchmarks/bench_retrieval.py`` (about 15 minutes; writes
plots to tests/benchmarks/results/); ``--quick`` is the CI smoke version; ``--sequences``
prints only the sequence figures (the variants, the sequence rows, two motions, the fair
rule; a few minutes) and writes nothing.
"""
from __future__ import annotations

import argparse
import copy
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from retrieval_eval import (TUNING_SUBJECTS, eval_mixed, eval_sequence,  # noqa: E402
                            eval_single, kiosk_tiles, mixed_trials, sequence_trials,
                            single_trials)

from sketchmo.core.build.pipeline import open_library  # noqa: E402
from sketchmo.core.config import load_config  # noqa: E402
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature  # noqa: E402

SHARED = Path(__file__).resolve().parents[3] / "shared"
RESULTS = Path(__file__).resolve().parent / "results"


def pct(x: float) -> str:
    return f"{100 * x:5.1f} %"


def ms(a: np.ndarray) -> str:
    return f"median {np.median(a):6.2f} ms, p95 {np.percentile(a, 95):6.2f} ms"


def single_posture_figures(opened, retr: Retriever, base: dict, singles: list, quick: bool,
                           say) -> tuple[dict, list, list]:
    """Single-posture success by top k, by angle to the nearest view and by sketch noise
    (said as they come); returns them for the plot."""
    r = eval_single(opened, retr, singles)
    say("\nsingle posture (noise 1.0): " + ", ".join(f"top-{k} {pct(v)}" for k, v in r["success"].items()))
    topk = r["success"]

    # by angle between the sketch's azimuth and the nearest indexed view
    v = opened.index.n_views
    off = np.array([abs(((t.azimuth / (2 * np.pi) * v + 0.5) % 1.0) - 0.5) * 360.0 / v for t in singles])
    ok4 = []
    for t in singles:
        one = eval_single(opened, retr, [t], top_ks=(4,))
        ok4.append(one["success"][4])
    ok4 = np.array(ok4)
    bins = np.linspace(0, 180.0 / v, 4)
    by_angle = [(f"{a:.1f}-{b:.1f}°", float(ok4[(off >= a) & (off <= b)].mean()) if np.any((off >= a) & (off <= b)) else float("nan"))
                for a, b in zip(bins, bins[1:])]
    say("  top-4 by angle to the nearest view: " + ", ".join(f"{k} {pct(x)}" for k, x in by_angle))

    noise_levels = [0.0, 0.5, 1.0, 1.5, 2.0, 3.0] if not quick else [0.0, 2.0]
    by_noise = []
    for nz in noise_levels:
        tr = single_trials(opened, base, len(singles) // 2, nz, seed=10)
        by_noise.append((nz, eval_single(opened, retr, tr)["success"][4]))
    say("  top-4 by sketch noise: " + ", ".join(f"{nz:g}: {pct(x)}" for nz, x in by_noise))
    return topk, by_angle, by_noise


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="small CI smoke run")
    ap.add_argument("--sequences", action="store_true",
                    help="only the sequence figures, printed (results/ is not written)")
    args = ap.parse_args()
    quick, singles_too = args.quick, not args.sequences
    n_single, n_seq, n_mixed = (30, 10, 6) if quick else (400, 200, 100)
    lib = SHARED / "mocap" / "cmu" / ("02" if quick else "")
    base = load_config()
    tmp = tempfile.TemporaryDirectory()
    base["index"]["cache_dir"] = tmp.name
    report: list[str] = []

    def say(line: str = "") -> None:
        print(line, flush=True)
        report.append(line)

    opened = open_library(base, lib)
    retr = Retriever(opened, base)
    tiles = kiosk_tiles(base)  # the simulated user looks at the kiosk's grid
    say(f"library: {len(opened.index.motions)} motions, {opened.index.n_projected:,} projected "
        f"postures (views {base['features']['views']}, key-posture threshold "
        f"{base['keyposture']['threshold']})")
    singles = single_trials(opened, base, n_single, 1.0, seed=1)
    seqs = sequence_trials(opened, base, n_seq, 1.0, seed=2)
    mixed = mixed_trials(opened, base, n_mixed, 1.0, seed=3)

    # --- single posture ------------------------------------------------------------------
    if singles_too:
        topk, by_angle, by_noise = single_posture_figures(opened, retr, base, singles, quick,
                                                          say)

    # --- beyond the paper ----------------------------------------------------------------
    say("\nbeyond the paper (single top-4 / sequence lenient, dp + simulated user):")
    variants = [("8 views (paper)", {"features": {"views": 8}}),
                ("16 views (default)", {}),
                ("32 views", {"features": {"views": 32}}),
                ("16 views, no foreshortening weights", {"retrieval": {"weigh_foreshortening": False}})]
    if quick:
        variants = variants[:2]
    for label, change in variants:
        cfg = copy.deepcopy(base)
        for table, kv in change.items():
            cfg[table].update(kv)
        o = open_library(cfg, lib)
        rv = Retriever(o, cfg)
        s1 = eval_single(o, rv, singles)["success"][4]
        sq = eval_sequence(o, rv, seqs, "dp", True, tiles=tiles)
        say(f"  {label:<38} {o.index.n_projected:>8,} postures  single {pct(s1)}  "
            f"sequence {pct(sq['lenient'])} (strict {pct(sq['first'])})")
    if singles_too:
        # mirror tolerance on sketches whose sides were mixed up
        swapped = [type(t)(t.motion, t.frame, t.azimuth, t.sketch.mirrored(), t.label_s) for t in singles]
        cfg = copy.deepcopy(base)
        cfg["retrieval"]["mirror_tolerant"] = True
        r_m = eval_single(opened, Retriever(opened, cfg), swapped)["success"][4]
        r_p = eval_single(opened, retr, swapped)["success"][4]
        r_ok = eval_single(opened, Retriever(opened, cfg), singles)["success"][4]
        say(f"  left/right mixed up: top-4 {pct(r_p)} plain, {pct(r_m)} mirror-tolerant "
            f"(mirror-tolerant on correct sketches: {pct(r_ok)})")
        # partial sketches: one limb stroke left out
        rng = np.random.default_rng(7)
        partial = []
        for t in singles:
            w = t.sketch.weights.copy()
            stroke = rng.integers(1, 5)
            w[[3 + 2 * (stroke - 1), 4 + 2 * (stroke - 1)]] = 0.0
            partial.append(type(t)(t.motion, t.frame, t.azimuth, SketchFeature(t.sketch.directions, w), t.label_s))
        say(f"  one limb stroke missing: top-4 {pct(eval_single(opened, retr, partial)['success'][4])}")

    # --- sequences -----------------------------------------------------------------------
    say("\nsequences of 3 sketches from one motion (first result):")
    seq_rows = {}
    for method in ("greedy", "dp"):
        for user in (True, False):
            sq = eval_sequence(opened, retr, seqs, method, user, tiles=tiles)
            seq_rows[(method, user)] = sq
            who = "simulated user" if user else f"auto (top {base['retrieval']['selected']})"
            name = "Algorithm 1 (greedy)" if method == "greedy" else "global ordering (dp)"
            say(f"  {name:<22} {who:<18} lenient {pct(sq['lenient'])}  strict {pct(sq['first'])}  "
                f"strict in top 5 {pct(sq['any'])}  fair rule {pct(sq['fair_top1'])}")
    for method in ("greedy", "dp"):
        mx = eval_mixed(opened, retr, mixed, method, True, tiles=tiles)
        say(f"  two motions, spliced — {method:<6}: {pct(mx['success'])}")
    # The fair rule (every sketch matched, in order, on a frame of the sketched 3D pose;
    # repeated moves count), on sketches of subjects held out of all ranking tuning.
    tuning = set(TUNING_SUBJECTS)
    unranked_cfg = copy.deepcopy(base)
    unranked_cfg["retrieval"]["rank_splice_penalty"] = 0.0
    unranked = Retriever(opened, unranked_cfg)
    say(f"  fair rule, dp (ranking tuned on subjects {', '.join(sorted(tuning))}; "
        f"reported on the rest):")
    for noise, jitter in ((1.0, 0.2), (2.5, 0.4)):
        if quick:  # the smoke library is one subject: no split
            held = tuned = sequence_trials(opened, base, n_seq, noise, seed=4, view_jitter=jitter)
        else:
            held = sequence_trials(opened, base, n_seq, noise, seed=4, view_jitter=jitter,
                                   exclude=tuning)
            tuned = sequence_trials(opened, base, n_seq, noise, seed=5, view_jitter=jitter,
                                    subjects=tuning)
        for user in (False, True):
            who = "simulated user" if user else "auto"
            h, t = (eval_sequence(opened, retr, tr, "dp", user, tiles=tiles)
                    for tr in (held, tuned))
            h0 = eval_sequence(opened, unranked, held, "dp", user, tiles=tiles)
            say(f"    noise {noise:g}, view jitter {jitter:g} rad, {who:<15} held out: top-1 "
                f"{pct(h['fair_top1'])} (unranked {pct(h0['fair_top1'])})  top-5 "
                f"{pct(h['fair_top5'])}  strict {pct(h['first'])}   tuning: top-1 "
                f"{pct(t['fair_top1'])}  top-5 {pct(t['fair_top5'])}")
    if not singles_too:
        tmp.cleanup()
        return
    # One-posture answers come from the candidates; the full sequence search they replaced
    # is still reachable through the global ordering search with one sketch.
    from sketchmo.core.retrieval.ordering import global_ordering  # noqa: E402
    from sketchmo.core.testing.evaluate import same_posture  # noqa: E402

    ok_c = ok_s = 0
    for t in singles:
        info = opened.index.motions[t.motion]
        truth = opened.motion_body(info.id)[t.frame]
        pool = retr.candidates(t.sketch, max(retr.settings.auto_pool, retr.settings.selected))
        by_cands = retr.sequence([t.sketch])
        by_search = global_ordering(retr.in_motion, [[t.sketch]], [pool], [pool[0].score], 5)
        for res, acc in ((by_cands, "c"), (by_search, "s")):
            seg = res[0].segments[0] if res else None
            hit = bool(seg) and same_posture(np.asarray(opened.motion_body(seg.motion)[seg.frames[0]]),
                                             truth, seg.motion, seg.frames[0], info.id, t.frame,
                                             info.fps)
            ok_c += hit and acc == "c"
            ok_s += hit and acc == "s"
    say(f"  one-posture first answer is the sketched posture: from candidates "
        f"{pct(ok_c / len(singles))}, full sequence search {pct(ok_s / len(singles))}")

    # --- speed at paper scale ------------------------------------------------------------
    cfg = copy.deepcopy(base)
    cfg["keyposture"]["threshold"] = 0.02 if quick else 0.05
    o = open_library(cfg, lib)
    rs = Retriever(o, cfg)
    prep = rs.prepare()
    say(f"\nspeed at paper scale: {o.index.n_projected:,} projected postures (threshold "
        f"{cfg['keyposture']['threshold']}, {o.index.n_views} views; in-motion search "
        f"features built with the index, search structure ready at load: prepare() "
        f"{prep * 1e3:.1f} ms)")
    st = single_trials(o, cfg, n_single // 2, 1.0, seed=20)
    eval_single(o, rs, st[:10])  # warm up
    single_ms = eval_single(o, rs, st)["ms"]
    say(f"  single posture, log → candidates: {ms(single_ms)}   (paper 1.5 s; Choi et al. 8.2 s)")
    sq = sequence_trials(o, cfg, n_seq // 2, 1.0, seed=21)
    eval_sequence(o, rs, sq[:5], "dp", False, synthesize=True)
    seq_r = eval_sequence(o, rs, sq, "dp", False, synthesize=True)
    # eval_sequence's times include labelling; add the splice of the best result
    seq_ms = seq_r["ms"] + np.pad(seq_r["synth_ms"], (0, len(seq_r["ms"]) - len(seq_r["synth_ms"])))
    say(f"  3-sketch sequence with splicing:  {ms(seq_ms)}   (paper 2.5 s)")
    tmp.cleanup()

    if quick:
        return
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "retrieval.txt").write_text("\n".join(report) + "\n", encoding="utf-8")
    try:
        plot(topk, by_angle, by_noise, single_ms, seq_ms)
    except ImportError:
        print("retrieval.png not drawn: needs matplotlib (pip install -e '.[bench]')")


def plot(topk, by_angle, by_noise, single_ms, seq_ms) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 4, figsize=(16, 3.6))
    ks = list(topk)
    ax[0].plot(ks, [100 * topk[k] for k in ks], "o-")
    ax[0].axhline(93, ls="--", c="gray", label="paper (user study)")
    ax[0].set(xlabel="top k", ylabel="success %", title="single posture vs. top k", ylim=(50, 101))
    ax[0].legend(loc="lower right")
    ax[1].bar([a for a, _ in by_angle], [100 * x for _, x in by_angle])
    ax[1].set(xlabel="angle to nearest view", ylabel="top-4 success %", title="vs. view angle", ylim=(50, 101))
    ax[2].plot([n for n, _ in by_noise], [100 * x for _, x in by_noise], "o-")
    ax[2].set(xlabel="simulator noise (1 = a quick sketch)", ylabel="top-4 success %",
              title="vs. sketch noise", ylim=(0, 101))
    ax[3].hist(single_ms, bins=30, alpha=0.7, label="single posture")
    ax[3].hist(seq_ms, bins=30, alpha=0.7, label="3-sketch sequence + splice")
    ax[3].set(xlabel="ms, log → answer", ylabel="queries", title="latency at paper scale")
    ax[3].legend()
    fig.tight_layout()
    fig.savefig(RESULTS / "retrieval.png", dpi=90)


if __name__ == "__main__":
    main()
