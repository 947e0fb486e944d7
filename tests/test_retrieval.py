"""Retrieval on real CMU motions: candidates, sequences, splicing, export, the query CLI;
the stages: stored in-motion features score like eq. 5 computed from scratch, one-posture
answers come from candidates, sketches whose left and right are undecided are searched both
ways, the cache is memory-mapped and aligned, a parallel scan gives what a serial one does."""
from __future__ import annotations

import json

import numpy as np
import pytest

from sketchmo.app.cli import main as cli_main
from sketchmo.core.io.bvh import write_bvh
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.search.features import posture_features
from sketchmo.core.library.scan import load_library, load_motion, scan_library
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
from sketchmo.core.retrieval.sequence import peaks
from sketchmo.core.testing.simulate import write_simulated_log


@pytest.fixture(scope="module")
def cfg(tmp_path_factory):
    c = load_config()
    c["index"]["cache_dir"] = str(tmp_path_factory.mktemp("cache"))
    return c


@pytest.fixture(scope="module")
def opened(cfg, shared):
    return open_library(cfg, shared / "mocap" / "cmu" / "02")


@pytest.fixture(scope="module")
def retriever(opened, cfg):
    return Retriever(opened, cfg)


def exact_sketch(opened, motion: str, frame: int, view: int) -> SketchFeature:
    """The feature a perfect drawing of that frame from that view would give."""
    d, _ = posture_features(opened.motion_body(motion)[frame][None], opened.index.n_views)
    return SketchFeature(d[0, view].astype(np.float64), np.ones(11))


def test_library_posture_comes_back_first(opened, retriever):
    idx = opened.index
    rng = np.random.default_rng(0)
    for kp in rng.choice(idx.n_key_postures, 15, replace=False):
        motion = idx.motions[idx.kp_motion[kp]].id
        frame = int(idx.kp_frame[kp])
        view = int(rng.integers(idx.n_views))
        top = retriever.candidates(exact_sketch(opened, motion, frame, view))[0]
        assert top.score == pytest.approx(1.0, abs=1e-5)
        if (top.motion, top.frame, top.view) != (motion, frame, view):
            # only an identical-looking posture may come before it
            assert np.allclose(idx.directions[top.posture, top.view],
                               idx.directions[kp, view], atol=1e-3)


def test_near_duplicates_are_collapsed(opened, retriever, cfg):
    sk = exact_sketch(opened, "02_01", 100, 0)
    cands = retriever.candidates(sk, 8)
    assert len(cands) == 8
    window = cfg["retrieval"]["duplicate_window_s"]
    for i, a in enumerate(cands):
        for b in cands[i + 1:]:
            fps = opened.index.motions[opened.index.motion_index[a.motion]].fps
            assert not (a.motion == b.motion and a.view == b.view
                        and abs(a.frame - b.frame) <= window * fps)
    assert all(c.body.shape == (12, 3) for c in cands)


def _key_frame(opened, motion: str, n: int) -> int:
    return int(opened.index.kp_frame[opened.index.postures_of(motion)[n]])


def test_partial_sketch_matches_on_drawn_limbs(opened, retriever):
    sk = exact_sketch(opened, "02_05", _key_frame(opened, "02_05", 6), 3)
    sk.weights[[5, 6]] = 0.0  # no left arm
    sk.directions[[5, 6]] = 0.0
    top = retriever.candidates(sk)[0]
    assert top.score == pytest.approx(1.0, abs=1e-4)


def test_mirror_tolerant_matching(opened, cfg):
    c = json.loads(json.dumps(cfg))
    c["retrieval"]["mirror_tolerant"] = True
    r = Retriever(opened, c)
    sk = exact_sketch(opened, "02_05", _key_frame(opened, "02_05", 6), 0).mirrored()  # sides mixed up
    top = r.candidates(sk)[0]
    assert top.mirrored and top.score == pytest.approx(1.0, abs=1e-4)
    plain = Retriever(opened, cfg).candidates(sk)[0]
    assert plain.score < top.score


@pytest.mark.parametrize("method", ["dp", "greedy"])
def test_three_sketches_from_one_motion_give_that_motion(opened, retriever, method):
    frames = [40, 150, 260]
    sketches = [exact_sketch(opened, "02_01", f, 2) for f in frames]
    results = retriever.sequence(sketches, method=method)
    assert results
    best = results[0]
    assert not best.synthesized and len(best.segments) == 1
    seg = best.segments[0]
    assert seg.motion in ("02_01", "02_02")  # both are plain walks
    if seg.motion == "02_01" and method == "dp":
        # (Algorithm 1 starts from the candidate key posture, which may be another cycle)
        assert seg.start <= frames[0] and seg.end >= frames[-1]
    assert seg.frames == sorted(seg.frames)


def _max_joint_speed(points: np.ndarray, fps: float) -> np.ndarray:
    return np.linalg.norm(np.diff(points, axis=0), axis=-1).max(axis=1) * fps


def _strides(opened, motion: str) -> list[int]:
    """Two frames of a walk at full stride (feet far apart), ≥ 0.5 s apart."""
    body = opened.motion_body(motion)
    spread = np.linalg.norm(body[:, 9] - body[:, 11], axis=-1)
    order = np.argsort(-spread)
    first = int(order[0])
    second = next(int(f) for f in order if abs(int(f) - first) > 60)
    return sorted([first, second])


def test_two_motions_are_spliced_smoothly(opened, retriever, cfg):
    f1, f2 = _strides(opened, "02_01")
    sketches = [exact_sketch(opened, "02_01", f1, 2), exact_sketch(opened, "02_01", f2, 2),
                exact_sketch(opened, "02_05", 500, 2)]
    results = retriever.sequence(sketches, method="dp")
    best = results[0]
    assert best.synthesized and len(best.segments) == 2
    assert best.segments[0].motion in ("02_01", "02_02")
    assert len(best.transitions) == 1
    motion, marks = retriever.synthesize(best)
    assert len(marks) == 3 and marks == sorted(marks)
    # no joint jumps at a seam: per-frame joint speed stays within the sources' range
    speeds = _max_joint_speed(motion.points.astype(float), motion.fps)
    sources = {s.motion for s in best.segments} | {m for tr in best.transitions for m, _, _ in tr}
    src_max = max(_max_joint_speed(retriever.store.get(m).points.astype(float), motion.fps).max()
                  for m in sources)
    assert speeds.max() <= src_max * 1.05
    # the sketched postures are where the marks say
    for mark, sk in zip(marks, sketches):
        d, _ = posture_features(motion.body[mark][None].astype(float), opened.index.n_views)
        assert (np.einsum("vlc,lc->vl", d[0], sk.directions).mean(axis=1)).max() > 0.9


def test_exported_bvh_round_trips(opened, retriever, tmp_path):
    f1, _ = _strides(opened, "02_01")
    sketches = [exact_sketch(opened, "02_01", f1, 2), exact_sketch(opened, "02_05", 500, 2)]
    best = retriever.sequence(sketches)[0]
    motion, _ = retriever.synthesize(best)
    out = tmp_path / "result.bvh"
    write_bvh(out, motion)
    back = load_motion(out)
    assert back.n_frames == motion.n_frames
    np.testing.assert_allclose(back.body, motion.body, atol=2e-3)


@pytest.mark.slow
def test_query_cli(opened, cfg, shared, tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    rng = np.random.default_rng(4)
    body = opened.motion_body("02_05")
    log1 = tmp_path / "punch.jsonl"
    write_simulated_log(log1, body[[100, 400, 700]], 0.5, rng, noise=0.5)
    log2 = tmp_path / "broken.jsonl"
    log2.write_text('{"type": "session", "version": 1, "canvas": [600, 600]}\nnot json\n')
    out_bvh = tmp_path / "out.bvh"
    status = cli_main(["query", "--library", str(shared / "mocap" / "cmu" / "02"),
                       "--log", str(log1), str(log2), "--top", "5", "--json",
                       "--export", str(out_bvh)])
    cap = capsys.readouterr()
    lines = [json.loads(line) for line in cap.out.splitlines()]
    assert len(lines) == 2  # JSON Lines, one object per log
    first = lines[0]
    assert set(first) >= {"log", "postures", "sequence", "timing_ms"}
    assert set(first["timing_ms"]) == {"load", "label", "search", "sequence"}
    assert len(first["postures"]) == 3
    assert all(len(p["candidates"]) == 5 for p in first["postures"])
    assert set(first["postures"][0]["candidates"][0]) >= {"motion", "frame", "view", "score"}
    res = first["sequence"]["results"]
    assert res and set(res[0]) >= {"segments", "synthesized"}
    assert any(s["motion"] == "02_05" for s in res[0]["segments"])
    assert lines[1]["timing_ms"]["load"] == 0.0  # the index was loaded once
    assert "line 2" in cap.err  # the bad line is reported with its number
    exported = tmp_path / "out_punch.bvh"
    assert exported.exists() and load_motion(exported).n_frames > 0
    # A log with a bad line is read with a warning, and an unretrievable one exports
    # nothing with a warning: neither is a failure (README: non-zero only when nothing
    # usable was found).
    assert status == 0


def test_query_cli_without_a_library(tmp_path, capsys):
    log = tmp_path / "x.jsonl"
    log.write_text('{"type": "session", "version": 1, "canvas": [600, 600]}\n')
    assert cli_main(["query", "--library", str(tmp_path / "nope"), "--log", str(log), "--json"]) == 1
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err.count("\n") == 1 and "nope" in cap.err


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
            # the view found is a best one (float32 scores may pick either of a near-tie)
            np.testing.assert_allclose(ref[np.arange(len(ref)), views], ref.max(axis=1),
                                       atol=2e-6)


def test_cache_is_memory_mapped_and_aligned(cfg, shared):
    from sketchmo.core.build.cache import MMAP_MIN_BYTES

    opened = open_library(cfg, shared / "mocap" / "cmu" / "02")  # built by the fixture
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


@pytest.mark.slow
def test_parallel_scan_equals_serial(shared, tmp_path):
    folder = shared / "mocap" / "cmu"
    serial = load_library(folder / "02")
    par = scan_library(folder / "02", workers=2)
    assert par.ids == [m.id for m in serial.motions]
    for a, b in zip(par.items, serial.motions):
        np.testing.assert_array_equal(a.body, b.body)


def test_inferred_sketch_is_also_searched_with_its_legs_paired_the_other_way(opened, retriever):
    # An inferred reading pairs the earlier-drawn arm with the earlier-drawn leg; drawn in
    # another order, its legs go with the wrong arms. Retrieval searches that pairing too.
    from sketchmo.core.retrieval.candidates import LEGS_SWAPPED
    key_frame = int(opened.index.kp_frame[opened.index.postures_of("02_05")[6]])
    truth = exact_sketch(opened, "02_05", key_frame, 0)
    repaired = SketchFeature(truth.directions[LEGS_SWAPPED], truth.weights)
    assert not np.allclose(repaired.directions, truth.directions)
    rule = retriever.candidates(repaired)
    inferred = retriever.candidates(SketchFeature(repaired.directions, repaired.weights, True))
    assert not any(c.legs_swapped for c in rule)
    assert inferred[0].legs_swapped and inferred[0].score == pytest.approx(1.0, abs=1e-4)
    assert rule[0].score < inferred[0].score
    assert json.loads(json.dumps(inferred[0].as_dict()))["legs_swapped"] is True
    # The pick settles the pairing for the sequence search too.
    best = retriever.sequence([SketchFeature(repaired.directions, repaired.weights, True)],
                              [[inferred[0]]])[0]
    assert all(score > 0.99 for seg in best.segments for score in seg.scores), best


def test_blas_threads_are_capped_before_and_after_numpy_loads():
    """``[retrieval] blas_threads`` holds whether numpy is loaded yet (environment) or
    already (threadpoolctl)."""
    import subprocess
    import sys

    script = """
import json, sys
from sketchmo.app.cli.common import limit_blas_threads
from sketchmo.core.config import load_config
cfg = load_config()
cfg["retrieval"]["blas_threads"] = 1
if sys.argv[1] == "after":
    import numpy
limit_blas_threads(cfg)
import numpy
from threadpoolctl import threadpool_info
print(json.dumps([i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]))
"""
    for when in ("before", "after"):
        out = subprocess.run([sys.executable, "-c", script, when], capture_output=True,
                             text=True, check=True).stdout
        threads = json.loads(out)
        assert threads and all(t == 1 for t in threads), (when, threads)


def test_one_posture_query_fetches_only_its_depth(cfg, shared):
    """Told that the query has one posture, the k-d tree search finds as many as the
    one-posture answer asks for (46 rows, not the sequence search's 97) and the
    candidates and answers are the same as without being told (rule and inferred
    sketches, the latter searched in four readings at once)."""
    from sketchmo.core.retrieval.candidates import pool_depth

    tree_cfg = {**cfg, "index": {**cfg["index"], "kind": "exact", "tree_eps": 0.0}}
    opened = open_library(tree_cfg, shared / "mocap" / "cmu" / "02")
    told, untold = Retriever(opened, tree_cfg), Retriever(opened, tree_cfg)
    st = told.settings
    assert pool_depth(st, 1) == 45 and pool_depth(st) == 96
    rng = np.random.default_rng(4)
    for i in range(6):
        kp = int(rng.integers(opened.index.n_key_postures))
        motion = opened.index.motions[opened.index.kp_motion[kp]].id
        sk = exact_sketch(opened, motion, int(opened.index.kp_frame[kp]), i)
        sk.directions = sk.directions + rng.normal(0, 0.05, sk.directions.shape)
        sk.directions /= np.linalg.norm(sk.directions, axis=-1, keepdims=True)
        sk.lr_ambiguous = i % 2 == 1
        opened.index._memo.clear()
        a = told.candidates(sk, None, 1)
        depths = {len(rows) for rows, _ in opened.index._memo.values()}
        assert depths == {46} and len(opened.index._memo) == (4 if sk.lr_ambiguous else 1)
        ra = told.sequence([sk])
        opened.index._memo.clear()
        b = untold.candidates(sk)
        assert {len(rows) for rows, _ in opened.index._memo.values()} == {97}
        rb = untold.sequence([sk])
        assert [c.as_dict() for c in a] == [c.as_dict() for c in b]
        assert [r.as_dict() for r in ra] == [r.as_dict() for r in rb]
