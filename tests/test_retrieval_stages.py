"""Retrieval's stages on real CMU motions: the stored in-motion features score like eq. 5
computed from scratch, one-posture answers come from candidates, sketches whose left and
right are undecided are searched both ways, the cache is memory-mapped and aligned, and a
parallel scan gives what a serial one does."""
from __future__ import annotations

import json

import numpy as np
import pytest

from sketchmo.core.config import load_config
from sketchmo.core.library.build import open_library
from sketchmo.core.library.scan import load_library
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
from sketchmo.core.retrieval.sequence import peaks
from sketchmo.core.search.features import posture_features


@pytest.fixture(scope="module")
def cfg(tmp_path_factory):
    c = load_config()
    c["index"]["cache_dir"] = str(tmp_path_factory.mktemp("cache"))
    return c


@pytest.fixture(scope="module")
def opened(cfg, shared):
    open_library(cfg, shared / "mocap" / "cmu" / "02")  # build, then load from the cache
    return open_library(cfg, shared / "mocap" / "cmu" / "02")


@pytest.fixture(scope="module")
def retriever(opened, cfg):
    return Retriever(opened, cfg)


def exact_sketch(opened, motion: str, frame: int, view: int) -> SketchFeature:
    d, _ = posture_features(opened.motion_body(motion)[frame][None], opened.index.n_views)
    return SketchFeature(d[0, view].astype(np.float64), np.ones(11))


def test_stored_frame_features_score_as_eq5_from_scratch(opened, retriever):
    rng = np.random.default_rng(3)
    for mi in rng.choice(len(opened.index.motions), 4, replace=False):
        motion = opened.index.motions[mi].id
        body = opened.motion_body(motion)
        step = retriever.frame_step(mi)
        d, vis = posture_features(np.asarray(body[::step]), opened.index.n_views)
        sk = exact_sketch(opened, motion, int(rng.integers(len(body))), int(rng.integers(16)))
        for weights in (np.ones(11), np.r_[np.ones(5), 0, 0, np.ones(4)]):  # full, partial
            sk.weights = weights
            cos = (d * sk.directions).sum(-1)
            ref = (cos * vis * weights).sum(-1) / np.maximum((vis * weights).sum(-1), 1e-6)
            got, views = retriever.frame_scores(mi, sk)
            np.testing.assert_allclose(got, ref.max(axis=1), atol=2e-6)
            np.testing.assert_array_equal(ref[np.arange(len(ref)), views], ref.max(axis=1))


def test_cache_is_memory_mapped_and_aligned(opened):
    from sketchmo.core.library.cache import MMAP_MIN_BYTES

    assert opened.cached
    large = [a for a in (opened.frame_body, opened.frame_features.units, opened.index.features,
                         opened.index.kp_body) if a.nbytes >= MMAP_MIN_BYTES]
    assert large
    for arr in large:
        base = arr
        while getattr(base, "base", None) is not None and not isinstance(base, np.memmap):
            base = base.base
        assert isinstance(base, np.memmap)
        assert arr.ctypes.data % 64 == 0 and not arr.flags.writeable


def test_one_posture_answer_is_its_candidates(opened, retriever):
    sk = exact_sketch(opened, "02_05", 300, 5)
    cands = retriever.candidates(sk, 15)
    results = retriever.sequence([sk])
    assert results and len(results) <= 5
    first = results[0].segments[0]
    assert (first.motion, first.frames) == (cands[0].motion, [cands[0].frame])
    assert results[0].score == pytest.approx(cands[0].score)
    for a, b in zip(results, results[1:]):  # no two answers show overlapping frames
        sa, sb = a.segments[0], b.segments[0]
        assert sa.motion != sb.motion or sa.end < sb.start or sb.end < sa.start


class _Labelled:
    """What the labeller gives (sketchmo.core.sketch.label.LabelledPosture's fields)."""

    def __init__(self, feat: SketchFeature, lr_ambiguous: bool):
        self.directions, self.present = feat.directions, feat.weights
        self.lr_ambiguous = lr_ambiguous


def test_lr_ambiguous_sketch_is_searched_both_ways(opened, retriever):
    key_frame = int(opened.index.kp_frame[opened.index.postures_of("02_05")[6]])
    truth = exact_sketch(opened, "02_05", key_frame, 0)
    swapped = truth.mirrored()  # drawn with the figure's sides the other way round
    plain = retriever.candidates(SketchFeature.from_labelled(_Labelled(swapped, False)))
    ambiguous = SketchFeature.from_labelled(_Labelled(swapped, True))
    assert ambiguous.lr_ambiguous and not SketchFeature.from_labelled(
        _Labelled(swapped, False)).lr_ambiguous
    both = retriever.candidates(ambiguous)
    assert both[0].mirrored and both[0].score == pytest.approx(1.0, abs=1e-4)
    assert plain[0].score < both[0].score
    assert json.loads(json.dumps(both[0].as_dict()))["mirrored"] is True


def test_picked_mirrored_candidate_means_the_mirrored_sketch(opened, retriever):
    frames = [100, 420, 700]
    truth = [exact_sketch(opened, "02_05", f, 3) for f in frames]
    sketches = [SketchFeature(s.mirrored().directions, s.weights, lr_ambiguous=True)
                for s in truth]
    picks = [[c for c in retriever.candidates(s) if c.mirrored][:1] for s in sketches]
    assert all(p and p[0].mirrored for p in picks)
    best = retriever.sequence(sketches, picks)[0]
    # every sketch, read mirrored as picked, matches its frame almost exactly
    assert all(score > 0.99 for seg in best.segments for score in seg.scores), best


def test_peaks_are_separated_local_maxima():
    sc = np.array([[0.1, 0.9, 0.2, 0.95, 0.3, 0.3, 0.8, 0.1]])
    assert peaks(sc, np.array([0.5]), 1, 8)[0].tolist() == [1, 3, 6]
    assert peaks(sc, np.array([0.5]), 2, 8)[0].tolist() == [3, 6]
    assert peaks(sc, np.array([0.5]), 1, 1)[0].tolist() == [3]
    assert peaks(sc, np.array([0.85]), 0, 8)[0].tolist() == [1, 3]


def test_parallel_scan_equals_serial(shared, tmp_path):
    folder = shared / "mocap" / "cmu"
    serial = load_library(folder / "02")
    from sketchmo.core.library.scan import scan_library

    par = scan_library(folder / "02", workers=2)
    assert par.ids == [m.id for m in serial.motions]
    for a, b in zip(par.items, serial.motions):
        np.testing.assert_array_equal(a.body, b.body)
