"""Simulated-user evaluation of retrieval, shared by the quality benchmark and its CI smoke
test. Sketches come from the sketch simulator (core/simulate.py) drawing real postures of
the library from random azimuths; they go through the same stroke log → labelling →
retrieval path as a person's."""
from __future__ import annotations

import json
import time
from dataclasses import dataclass

import numpy as np

from sketchmo.app.gui.settings import gui_settings
from sketchmo.core.build.pipeline import LoadedLibrary
from sketchmo.core.testing.evaluate import same_posture, yaw_aligned_error
from sketchmo.core.retrieval.retriever import Candidate, Retriever, SketchFeature
from sketchmo.core.testing.simulate import simulate_posture
from sketchmo.core.sketch.label import label_posture, sketch_settings
from sketchmo.core.io.strokelog import parse_stroke_log

CANVAS = (600, 600)


def sketch_of(body: np.ndarray, azimuth: float, rng, noise: float, cfg: dict) -> tuple[SketchFeature, float]:
    """Simulate drawing a posture, write/read it as a stroke log, label it.
    Returns the feature and the labelling time (s)."""
    sim = simulate_posture(np.asarray(body, float), azimuth, rng, noise=noise, canvas=CANVAS)
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                     + [json.dumps(e) for e in sim.events])
    settings = sketch_settings(cfg)[0]
    t = time.perf_counter()
    log = parse_stroke_log(text)
    lp = label_posture(log.postures[0], settings, canvas=log.canvas)
    return SketchFeature.from_labelled(lp), time.perf_counter() - t


@dataclass
class SingleTrial:
    motion: int
    frame: int
    azimuth: float
    sketch: SketchFeature
    label_s: float


@dataclass
class SequenceTrial:
    motion: int
    frames: np.ndarray
    azimuth: float
    sketches: list[SketchFeature]
    label_s: float


def single_trials(opened: LoadedLibrary, cfg: dict, n: int, noise: float, seed: int) -> list[SingleTrial]:
    rng = np.random.default_rng(seed)
    idx = opened.index
    out = []
    for _ in range(n):
        mi = int(rng.integers(len(idx.motions)))
        body = opened.motion_body(idx.motions[mi].id)
        f = int(rng.integers(len(body)))
        az = float(rng.uniform(0, 2 * np.pi))
        sk, dt = sketch_of(body[f], az, rng, noise, cfg)
        out.append(SingleTrial(mi, f, az, sk, dt))
    return out


def subject_of(motion_id: str) -> str:
    """CMU subject of a motion id ("02_01", or "copy03/02/02_01" in a scale library)."""
    return motion_id.split("/")[-1].split("_")[0]


#: Subjects whose sketches tuned the sequence ranking; the others are held out of all
#: tuning, and the ranking is reported on them.
TUNING_SUBJECTS = ("02", "03", "05", "09", "16")


def sequence_trials(opened: LoadedLibrary, cfg: dict, n: int, noise: float, seed: int,
                    view_jitter: float = 0.2, subjects: set[str] | None = None,
                    exclude: set[str] | None = None) -> list[SequenceTrial]:
    """3-sketch queries from one motion: frames ≥ 0.4 s apart, poses distinct (pairwise
    yaw-aligned error ≥ 0.1 m), drawn from one azimuth ± ``view_jitter`` rad; from the
    motions of ``subjects`` only, or of all but ``exclude``."""
    rng = np.random.default_rng(seed)
    idx = opened.index
    pool = [i for i, m in enumerate(idx.motions)
            if (subjects is None or subject_of(m.id) in subjects)
            and (exclude is None or subject_of(m.id) not in exclude)]
    if not pool:
        raise ValueError("no motion of the wanted subjects in the library")
    out = []
    while len(out) < n:
        mi = int(pool[int(rng.integers(len(pool)))])
        info = idx.motions[mi]
        body = opened.motion_body(info.id)
        gap = int(0.4 * info.fps)
        if len(body) < 3 * gap + 2:
            continue
        fr = np.sort(rng.choice(len(body), 3, replace=False))
        if np.min(np.diff(fr)) < gap:
            continue
        if min(yaw_aligned_error(body[fr[a]], body[fr[b]]) for a, b in ((0, 1), (1, 2), (0, 2))) < 0.1:
            continue
        az = float(rng.uniform(0, 2 * np.pi))
        sks, dts = zip(*(sketch_of(body[f], az + rng.normal(0, view_jitter), rng, noise, cfg) for f in fr))
        out.append(SequenceTrial(mi, fr, az, list(sks), float(sum(dts))))
    return out


#: A tile shows the drawn posture when its body is within this mean joint distance of the
#: drawn one, pelvis-centred and turned about the vertical to fit (metres): the bound of
#: the benchmark's posture rule (:func:`same_posture`).
SAME_POSTURE_M = 0.15


def kiosk_tiles(cfg: dict) -> int:
    """Tiles the kiosk shows per sketched posture: ``[gui] candidates`` (0: the engine's
    ``[retrieval] candidates``)."""
    return gui_settings(cfg)[0].candidates or int(cfg["retrieval"]["candidates"])


def simulated_user(retriever: Retriever, sketch: SketchFeature, drawn_body: np.ndarray,
                   tiles: int | None = None) -> list[Candidate]:
    """The tiles a person at the kiosk picks for one sketch: every tile of the grid whose
    posture is the one they drew, within :data:`SAME_POSTURE_M`; none when no tile shows it.

    The person judges the figure on the tile, not its motion or frame: a look-alike
    posture of another motion is picked like the drawn frame itself (a thumbnail cannot
    tell motions apart), and a tile of the drawn motion a moment away whose pose has moved
    on is not.

    Parameters
    ----------
    drawn_body : array, shape (12, 3)
        The posture the sketch was drawn from, metres.
    tiles : int, optional
        Tiles in the grid (:func:`kiosk_tiles`); None: ``[retrieval] candidates``.
    """
    grid = retriever.candidates(sketch, tiles)
    return [c for c in grid if yaw_aligned_error(c.body, drawn_body) <= SAME_POSTURE_M]


def eval_single(opened: LoadedLibrary, retriever: Retriever, trials: list[SingleTrial],
                top_ks=(1, 2, 4, 8)) -> dict:
    idx = opened.index
    hits = {k: 0 for k in top_ks}
    times = []
    for tr in trials:
        info = idx.motions[tr.motion]
        truth = opened.motion_body(info.id)[tr.frame]
        t = time.perf_counter()
        cands = retriever.candidates(tr.sketch, max(top_ks))
        times.append(time.perf_counter() - t + tr.label_s)
        ok = [same_posture(c.body, truth, c.motion, c.frame, info.id, tr.frame, info.fps) for c in cands]
        for k in top_ks:
            hits[k] += any(ok[:k])
    n = max(1, len(trials))
    return {"success": {k: hits[k] / n for k in top_ks}, "ms": np.array(times) * 1e3}


def matches_every_sketch(opened: LoadedLibrary, result, body: np.ndarray, frames, info) -> bool:
    """The fair rule: the result matched every sketch, in order, on a frame whose 3D pose
    is the sketched one (benchmark posture rule; any motion, any cycle of a repeated move)."""
    matched = [(s.motion, f) for s in result.segments for f in s.frames]
    return len(matched) == len(frames) and all(
        same_posture(np.asarray(opened.motion_body(m)[f]), body[tf], m, f, info.id, int(tf), info.fps)
        for (m, f), tf in zip(matched, frames))


def eval_sequence(opened: LoadedLibrary, retriever: Retriever, trials: list[SequenceTrial],
                  method: str, user: bool, synthesize: bool = False,
                  tiles: int | None = None) -> dict:
    """Strict success: the first result has a segment of the target motion covering the
    sketched frames (``any`` also counts later results in the list). Lenient: the first
    result matched every sketch in the target motion. Fair top-1 / top-5: the first / one
    of the first five results matches every sketch (:func:`matches_every_sketch`).
    ``user``: the sketches' picks are :func:`simulated_user`'s from a grid of ``tiles``."""
    idx = opened.index
    first = anyr = lenient = fair1 = fair5 = 0
    times, synth_times = [], []
    for tr in trials:
        info = idx.motions[tr.motion]
        body = opened.motion_body(info.id)
        sel = None
        if user:
            sel = [simulated_user(retriever, s, body[f], tiles)
                   for s, f in zip(tr.sketches, tr.frames)]
        t = time.perf_counter()
        res = retriever.sequence(tr.sketches, sel, method=method)
        if synthesize and res:
            t2 = time.perf_counter()
            retriever.synthesize(res[0])
            synth_times.append(time.perf_counter() - t2)
        times.append(time.perf_counter() - t + tr.label_s)
        ok = [any(s.motion == info.id and s.start <= tr.frames[0] and s.end >= tr.frames[-1]
                  for s in r.segments) for r in res]
        first += bool(ok and ok[0])
        anyr += any(ok)
        # Lenient: the first result matched every sketch, in order, to the same posture
        # (benchmark rule) of the target motion — the sketched cycle of a repeated move
        # need not be the one picked.
        fair = [matches_every_sketch(opened, r, body, tr.frames, info) for r in res[:5]]
        fair1 += bool(fair and fair[0])
        fair5 += any(fair)
        if res:
            matched = [(s.motion, f) for s in res[0].segments for f in s.frames]
            lenient += len(matched) == len(tr.frames) and all(
                m == info.id and same_posture(body[f], body[tf], m, f, info.id, int(tf), info.fps)
                for (m, f), tf in zip(matched, tr.frames))
    n = max(1, len(trials))
    return {"first": first / n, "any": anyr / n, "lenient": lenient / n,
            "fair_top1": fair1 / n, "fair_top5": fair5 / n,
            "ms": np.array(times) * 1e3,
            "synth_ms": np.array(synth_times) * 1e3}


@dataclass
class MixedTrial:
    motions: tuple[int, int]
    frames: tuple[np.ndarray, int]
    sketches: list[SketchFeature]
    label_s: float


def mixed_trials(opened: LoadedLibrary, cfg: dict, n: int, noise: float, seed: int) -> list[MixedTrial]:
    """Two sketches from motion A (≥ 0.4 s apart, distinct) then one from motion B: the
    answer has to be spliced."""
    rng = np.random.default_rng(seed)
    idx = opened.index
    out = []
    while len(out) < n:
        a, b = (int(x) for x in rng.choice(len(idx.motions), 2, replace=False))
        ia = idx.motions[a]
        ba, bb = opened.motion_body(ia.id), opened.motion_body(idx.motions[b].id)
        gap = int(0.4 * ia.fps)
        if len(ba) < 2 * gap + 2:
            continue
        fr = np.sort(rng.choice(len(ba), 2, replace=False))
        if fr[1] - fr[0] < gap or yaw_aligned_error(ba[fr[0]], ba[fr[1]]) < 0.1:
            continue
        fb = int(rng.integers(len(bb)))
        if min(yaw_aligned_error(bb[fb], ba[f]) for f in fr) < 0.15:
            continue
        az = float(rng.uniform(0, 2 * np.pi))
        poses = [ba[fr[0]], ba[fr[1]], bb[fb]]
        sks, dts = zip(*(sketch_of(p, az + rng.normal(0, 0.2), rng, noise, cfg) for p in poses))
        out.append(MixedTrial((a, b), (fr, fb), list(sks), float(sum(dts))))
    return out


def eval_mixed(opened: LoadedLibrary, retriever: Retriever, trials: list[MixedTrial], method: str,
               user: bool, tiles: int | None = None) -> dict:
    """Success: the first result has a segment of A covering both of A's frames and a
    segment of B containing B's frame."""
    idx = opened.index
    ok_n = 0
    times = []
    for tr in trials:
        (a, b), (fr, fb) = tr.motions, tr.frames
        ia, ib = idx.motions[a], idx.motions[b]
        sel = None
        if user:
            truth = [(ia, int(fr[0])), (ia, int(fr[1])), (ib, fb)]
            sel = [simulated_user(retriever, s, opened.motion_body(i.id)[f], tiles)
                   for s, (i, f) in zip(tr.sketches, truth)]
        t = time.perf_counter()
        res = retriever.sequence(tr.sketches, sel, method=method)
        times.append(time.perf_counter() - t + tr.label_s)
        if res:
            segs = res[0].segments
            ok_a = any(s.motion == ia.id and s.start <= fr[0] and s.end >= fr[1] for s in segs)
            # B's posture may be matched in another motion that has it: judged by posture.
            bb = opened.motion_body(ib.id)[fb]
            ok_b = any(2 in s.sketches and same_posture(
                opened.motion_body(s.motion)[s.frames[s.sketches.index(2)]], bb, s.motion,
                s.frames[s.sketches.index(2)], ib.id, fb, ib.fps) for s in segs)
            ok_n += ok_a and ok_b
    return {"success": ok_n / max(1, len(trials)), "ms": np.array(times) * 1e3}
