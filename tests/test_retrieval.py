"""Retrieval on real CMU motions: candidates, sequences, splicing, export, the query CLI."""
from __future__ import annotations

import json

import numpy as np
import pytest

from sketchmo.app.cli import main as cli_main
from sketchmo.core.model.body import JOINTS
from sketchmo.core.io.bvh import write_bvh
from sketchmo.core.library.build import open_library
from sketchmo.core.config import load_config
from sketchmo.core.search.features import posture_features
from sketchmo.core.library.scan import load_motion
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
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
    assert status in (0, 1)


def test_query_cli_without_a_library(tmp_path, capsys):
    log = tmp_path / "x.jsonl"
    log.write_text('{"type": "session", "version": 1, "canvas": [600, 600]}\n')
    assert cli_main(["query", "--library", str(tmp_path / "nope"), "--log", str(log), "--json"]) == 1
    cap = capsys.readouterr()
    assert cap.out == "" and cap.err.count("\n") == 1 and "nope" in cap.err


def test_joint_names_unchanged():
    assert len(JOINTS) == 12
