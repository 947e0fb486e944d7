"""Key postures, projection, the LD feature, the indexes and the cache — on real data."""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from sketchmo.app.cli import main as cli_main
from sketchmo.core.model.body import JOINT_INDEX, LIMB_NAMES
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.search.features import limb_directions, posture_features, project_views
from sketchmo.core.search.index import PostureIndex
from sketchmo.core.search.keypostures import key_postures
from sketchmo.core.library.scan import load_library, load_motion


@pytest.fixture(scope="module")
def walk(shared):
    return load_motion(shared / "mocap" / "cmu" / "02" / "02_01.amc")


@pytest.fixture(scope="module")
def subject16(shared):
    return load_library(shared / "mocap" / "cmu" / "16")


def test_standing_still_is_one_key_posture(walk):
    still = walk.slice(0, 1)
    n = 240
    rng = np.random.default_rng(1)
    rot = np.repeat(still.rotations, n, axis=0)
    rot += rng.normal(0, 2e-4, rot.shape)  # sensor jitter
    rot /= np.linalg.norm(rot, axis=-1, keepdims=True)
    still.rotations = rot
    still.root_positions = np.repeat(still.root_positions, n, axis=0)
    assert len(key_postures(still, 0.1)) == 1


def test_walk_cycle_has_several_key_postures_per_second(walk):
    cfg = load_config()
    frames = key_postures(walk, cfg["keyposture"]["threshold"])
    assert frames[0] == 0 and np.all(np.diff(frames) > 0)
    assert len(frames) / walk.duration >= 2.0


@pytest.mark.slow
def test_threshold_moves_count_monotonically(subject16):
    thresholds = [0.02, 0.05, 0.1, 0.2, 0.4, 0.8]
    for m in subject16.motions[:10]:
        counts = [len(key_postures(m, t)) for t in thresholds]
        assert all(a >= b for a, b in zip(counts, counts[1:])), (m.id, counts)
        assert counts[0] > counts[-1]


def _t_pose() -> np.ndarray:
    """A figure facing +Z, arms out sideways (its left = +X), legs straight down."""
    j = np.zeros((12, 3))
    at = JOINT_INDEX
    j[at["pelvis"]] = (0, 1.0, 0)
    j[at["spine"]] = (0, 1.2, 0)
    j[at["neck"]] = (0, 1.5, 0)
    j[at["head"]] = (0, 1.7, 0)
    j[at["l_elbow"]] = (0.3, 1.5, 0)
    j[at["l_hand"]] = (0.6, 1.5, 0)
    j[at["r_elbow"]] = (-0.3, 1.5, 0)
    j[at["r_hand"]] = (-0.3, 1.5, 0.3)  # right forearm points forward, at the front camera
    j[at["l_knee"]] = (0.1, 0.5, 0)
    j[at["l_foot"]] = (0.1, 0.0, 0)
    j[at["r_knee"]] = (-0.1, 0.5, 0)
    j[at["r_foot"]] = (-0.1, 0.0, 0)
    return j


def test_projection_front_view_right_hand_on_viewers_left():
    proj = project_views(_t_pose(), 8)  # (8, 12, 2)
    front = proj[0]
    assert front[JOINT_INDEX["r_elbow"], 0] < 0 < front[JOINT_INDEX["l_elbow"], 0]
    # view 2 looks from +X (the figure's left side): the camera's right is -Z
    side = proj[2]
    assert side[JOINT_INDEX["r_hand"], 0] == pytest.approx(-0.3)
    # view 4 is the back: left and right swap on screen
    assert proj[4][JOINT_INDEX["r_elbow"], 0] > 0


def test_ld_feature_and_foreshortening():
    dirs, vis = posture_features(_t_pose()[None], 8)
    assert dirs.shape == (1, 8, 11, 2) and vis.shape == (1, 8, 11)
    li = LIMB_NAMES.index
    # front view: the neck→head limb points up, the left upper arm points right (+x)
    np.testing.assert_allclose(dirs[0, 0, li("neck-head")], [0, 1], atol=1e-9)
    np.testing.assert_allclose(dirs[0, 0, li("neck-l_elbow")], [1, 0], atol=1e-9)
    # the right forearm points at the front camera: no length, no weight, no direction
    assert vis[0, 0, li("r_elbow-r_hand")] == pytest.approx(0.0)
    np.testing.assert_allclose(dirs[0, 0, li("r_elbow-r_hand")], [0, 0])
    # from the side (view 2) it is full length, pointing to the camera's left (-x)
    assert vis[0, 2, li("r_elbow-r_hand")] == pytest.approx(1.0)
    np.testing.assert_allclose(dirs[0, 2, li("r_elbow-r_hand")], [-1, 0], atol=1e-9)
    d2, _ = limb_directions(project_views(_t_pose(), 8))
    np.testing.assert_allclose(d2, dirs[0])


@pytest.fixture(scope="module")
def index16(shared, tmp_path_factory):
    """Subject 16's index at a fine key-posture threshold, in the paper's 8 views, as
    the build pipeline makes it."""
    cfg = load_config()
    cfg["keyposture"]["threshold"], cfg["features"]["views"] = 0.05, 8
    cfg["index"]["cache_dir"] = str(tmp_path_factory.mktemp("cache"))
    return open_library(cfg, shared / "mocap" / "cmu" / "16").index


def test_exact_index_equals_brute_force(index16):
    rng = np.random.default_rng(7)
    idx = index16
    real = idx.features[rng.integers(0, idx.n_projected, 40)].reshape(-1, 11, 2)
    noisy = real + rng.normal(0, 0.2, real.shape)
    rand = rng.normal(size=(20, 11, 2))
    for q in np.concatenate([noisy, rand]):
        q = q / np.linalg.norm(q, axis=-1, keepdims=True)
        rb, sb = idx.search_rows(q, 8, "brute")
        for method in ("exact", "matrix"):
            r, s = idx.search_rows(q, 8, method)
            np.testing.assert_allclose(s, sb, atol=1e-4)
            # same set (ties may reorder)
            assert set(r) == set(rb) or np.allclose(np.sort(s), np.sort(sb), atol=1e-5)
    # a feature taken from the index finds itself first, with score 1
    r, s = idx.search_rows(real[0], 1, "exact")
    assert s[0] == pytest.approx(1.0, abs=1e-5)


def test_remembered_tree_answers_equal_fresh_searches(index16):
    """A search served from a remembered deeper answer (candidates, then the sequence
    search's pool) gives what a fresh search of that depth gives — also where distances
    tie, which the tree orders differently for different depths: in the index twice over
    every posture has a twin."""
    idx = index16
    twice = PostureIndex(idx.motions, np.r_[idx.kp_motion, idx.kp_motion],
                         np.r_[idx.kp_frame, idx.kp_frame], np.r_[idx.kp_body, idx.kp_body],
                         np.r_[idx.directions, idx.directions],
                         np.r_[idx.visibility, idx.visibility], idx.n_views)
    rng = np.random.default_rng(11)
    qs = idx.features[rng.integers(0, idx.n_projected, 25)].reshape(-1, 11, 2)
    qs = qs + rng.normal(0, 0.1, qs.shape)
    qs /= np.linalg.norm(qs, axis=-1, keepdims=True)
    for index in (idx, twice):
        for q in qs:
            qf = q.reshape(-1).astype(np.float32)
            index.search_rows(q, 8, prefetch=96)
            index.search_rows(q, 8, use_visibility=True, prefetch=96)
            assert ("exact", 0.0, qf.tobytes()) in index._memo
            for k in (8, 32, 45, 96):
                rows, scores = index.search_rows(q, k, prefetch=96)
                dist, fresh = index.kdtree.query(qf, k=k)
                np.testing.assert_array_equal(rows, fresh)
                np.testing.assert_array_equal(scores, 1.0 - dist ** 2 / 22.0)
                rows, scores = index.search_rows(q, k, use_visibility=True, prefetch=96)
                (fresh, fresh_scores), = index._search_weighted(q[None], k, np.ones((1, 11)), True)
                np.testing.assert_array_equal(rows, fresh)
                np.testing.assert_array_equal(scores, fresh_scores)


def _copy_of(idx: PostureIndex) -> PostureIndex:
    return PostureIndex(idx.motions, idx.kp_motion, idx.kp_frame, idx.kp_body, idx.directions,
                        idx.visibility, idx.n_views)


def _queries(idx: PostureIndex, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    qs = idx.features[rng.integers(0, idx.n_projected, n)].reshape(-1, 11, 2)
    qs = qs + rng.normal(0, 0.1, qs.shape)
    return qs / np.linalg.norm(qs, axis=-1, keepdims=True)


def test_deferred_tree_answers_as_the_tree(index16):
    """Without a tree (a one-log command line: :meth:`PostureIndex.defer_tree`) exact
    searches give the tree's rows and scores, several readings at once, and the tree is
    built once the deferred searches are used up."""
    deferred = _copy_of(index16)
    deferred.defer_tree(3)
    qs = _queries(index16, 12, 9).reshape(4, 3, 11, 2)  # 4 sketches of 3 readings
    for i, group in enumerate(qs):
        got = deferred.search_exact(group, 46)
        assert deferred.has_tree == (i >= 3)
        for q, (rows, scores) in zip(group, got):
            dist, fresh = index16.kdtree.query(q.reshape(-1).astype(np.float32), k=46)
            np.testing.assert_array_equal(rows, fresh)
            np.testing.assert_allclose(scores, 1.0 - dist ** 2 / 22.0, rtol=0, atol=1e-12)


def test_paper_tree_recall_is_measured(index16):
    rng = np.random.default_rng(3)
    idx = index16
    qs = idx.features[rng.integers(0, idx.n_projected, 60)].reshape(-1, 11, 2)
    qs = qs + rng.normal(0, 0.15, qs.shape)
    qs /= np.linalg.norm(qs, axis=-1, keepdims=True)
    recalls = {}
    for thr in (0.01, 0.3):
        hits = []
        for q in qs:
            exact = set(idx.search_rows(q, 4, "exact")[0])
            paper = set(idx.search_rows(q, 4, "paper", paper_threshold=thr)[0])
            hits.append(len(exact & paper) / 4)
        recalls[thr] = float(np.mean(hits))
    # descending both sides more often can only find more
    assert recalls[0.3] >= recalls[0.01]
    assert recalls[0.01] < 1.0  # a narrow search does miss: the tree is approximate
    assert recalls[0.3] > 0.5


def test_weighted_and_partial_queries(index16):
    idx = index16
    q = idx.features[123].reshape(11, 2).copy()
    w = np.ones(11)
    w[[5, 6]] = 0  # left arm not drawn
    q[[5, 6]] = [[1, 0], [1, 0]]  # garbage where the limb is missing
    rows, scores = idx.search_rows(q, 3, weights=w)
    assert 123 in rows and scores[0] == pytest.approx(1.0, abs=1e-5)
    rows2, _ = idx.search_rows(q, 3)
    full = idx.search_rows(idx.features[123].reshape(11, 2), 1)[0]
    assert full[0] == 123 or np.allclose(idx.features[full[0]], idx.features[123])
    del rows2
    # reranking with visibility returns the same rows, reordered by the weighted score
    r, s = idx.search_rows(q, 50)
    rr, ss = idx.rerank(r, q, w, use_visibility=True)
    assert set(rr) == set(r) and np.all(np.diff(ss) <= 1e-9)


def _small_library(shared, tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    for f in sorted((shared / "mocap" / "cmu-bvh").glob("*.bvh"))[:4]:
        shutil.copy(f, lib / f.name)
    return lib


def test_cache_rebuilds_when_a_file_changes(shared, tmp_path):
    lib = _small_library(shared, tmp_path)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    first = open_library(cfg, lib)
    assert not first.cached
    again = open_library(cfg, lib)
    assert again.cached and again.index.n_projected == first.index.n_projected
    np.testing.assert_array_equal(again.index.features, first.index.features)
    # change one file's content (same name): rebuilt
    f = sorted(lib.glob("*.bvh"))[0]
    text = f.read_text().splitlines()
    text = text[:-40]
    hdr = next(i for i, ln in enumerate(text) if ln.startswith("Frames:"))
    text[hdr] = f"Frames: {len(text) - hdr - 2}"
    f.write_text("\n".join(text) + "\n")
    changed = open_library(cfg, lib)
    assert not changed.cached
    # a parameter that changes the index: rebuilt too
    cfg["features"]["views"] = 24
    more = open_library(cfg, lib)
    assert not more.cached and more.index.n_views == 24
    # superseded cache files of this library are removed, the current ones kept
    assert len(list((tmp_path / "cache").glob("index-*.npz"))) == 1
    assert len(list((tmp_path / "cache").glob("motions-*"))) == 1
    assert open_library(cfg, lib).cached


def test_truncated_cache_is_rebuilt_not_loaded(shared, tmp_path):
    lib = _small_library(shared, tmp_path)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    first = open_library(cfg, lib)
    (cache_file,) = (tmp_path / "cache").glob("index-*.npz")
    data = cache_file.read_bytes()
    cache_file.write_bytes(data[: len(data) // 2])
    messages: list[str] = []
    again = open_library(cfg, lib, notify=messages.append)
    assert not again.cached and len(messages) == 1 and "corrupted" in messages[0]
    np.testing.assert_array_equal(again.index.features, first.index.features)
    # flipped bytes in the middle: the CRC check catches them
    data = bytearray(cache_file.read_bytes())
    mid = len(data) // 2
    data[mid:mid + 64] = bytes(64)
    cache_file.write_bytes(bytes(data))
    messages.clear()
    third = open_library(cfg, lib, notify=messages.append)
    assert not third.cached and messages
    assert open_library(cfg, lib).cached


def test_index_cli(shared, tmp_path, capsys, monkeypatch):
    lib = _small_library(shared, tmp_path)
    (lib / "broken.bvh").write_text("HIERARCHY\nROOT a\n{\n")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cli_main(["index", "--library", str(lib), "--json"]) == 0
    cap = capsys.readouterr()
    out = json.loads(cap.out)
    assert out["motions"] == 4 and out["views"] == load_config()["features"]["views"]
    assert out["cached"] is False
    assert out["projected_postures"] == out["key_postures"] * out["views"]
    assert len(out["skipped"]) == 1 and out["skipped"][0]["file"].endswith("broken.bvh")
    assert "broken.bvh" in cap.err
    assert (tmp_path / "xdg" / "sketchmo").is_dir()
    assert cli_main(["index", "--library", str(lib), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cached"] is True


def test_cache_keeps_whole_motions_for_playback(shared, tmp_path):
    lib = _small_library(shared, tmp_path)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    open_library(cfg, lib)
    warm = open_library(cfg, lib)
    assert warm.cached and warm.motion_dir is not None
    for info in warm.index.motions:
        m = warm.cached_motion(info.id)
        src = load_motion(info.source)
        assert m.id == info.id and m.fps == src.fps and m.skeleton.names == src.skeleton.names
        np.testing.assert_allclose(m.body, src.body, atol=1e-4)
    # a damaged motion file is not fatal: the caller parses the source instead
    victim = sorted(warm.motion_dir.glob("*.npz"))[0]
    victim.write_bytes(b"broken")
    assert warm.cached_motion(warm.index.motions[0].id) is None


def test_library_of_only_broken_files_opens_empty(tmp_path, capsys):
    lib = tmp_path / "broken"
    lib.mkdir()
    (lib / "a.bvh").write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n")
    (lib / "b.bvh").write_bytes(b"\x00\xff" * 50)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    opened = open_library(cfg, lib)
    assert opened.index.motions == [] and len(opened.skipped) == 2
    assert cli_main(["index", "--library", str(lib), "--json", "--config", _cfg_file(tmp_path)]) == 1
    cap = capsys.readouterr()
    assert json.loads(cap.out)["motions"] == 0 and "no usable motions" in cap.err


def _cfg_file(tmp_path) -> str:
    f = tmp_path / "c.toml"
    f.write_text(f'[index]\ncache_dir = "{tmp_path / "cache2"}"\n')
    return str(f)


def test_cached_load_builds_the_k_d_tree(shared, tmp_path):
    """With the k-d tree in use ([index] kind "exact") a cached load builds it (the cache
    stores only public arrays, no tree), and it answers as the tree of the first build; a
    deferred tree (one-log command line) is not built at load at all."""
    lib = _small_library(shared, tmp_path)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    cfg["index"]["kind"] = "exact"
    first = open_library(cfg, lib)
    assert not first.cached and first.index.has_tree
    (cache_file,) = (tmp_path / "cache").glob("index-*.npz")
    with np.load(cache_file) as z:
        assert not any(name.startswith("kdtree") for name in z.files)
    deferred = open_library(cfg, lib, defer_tree=True)
    assert deferred.cached and not deferred.index.has_tree
    again = open_library(cfg, lib)
    assert again.cached and again.index.has_tree
    for q in _queries(first.index, 10, 3):
        (rows_a, sc_a), = first.index.search_exact(q[None], 32)
        (rows_b, sc_b), = again.index.search_exact(q[None], 32)
        np.testing.assert_array_equal(rows_a, rows_b)
        np.testing.assert_array_equal(sc_a, sc_b)
    np.testing.assert_array_equal(again.index.kdtree.indices, first.index.kdtree.indices)


def test_auto_index_kind_follows_the_searches_the_process_makes(shared, tmp_path):
    """``[index] kind = "auto"``: a process of few searches (a one-log command line,
    which defers the tree) takes the matrix product below matrix_max_rows; any other (the
    GUI, several logs) the k-d tree, built at load, whatever the library's size."""
    lib = _small_library(shared, tmp_path)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    assert cfg["index"]["kind"] == "auto"
    many = open_library(cfg, lib)
    rows = cfg["index"]["matrix_max_rows"]
    assert many.index.n_projected <= rows
    assert many.index.resolve("auto", rows) == "exact" and many.index.has_tree
    few = open_library(cfg, lib, defer_tree=True)
    assert few.index.resolve("auto", rows) == "matrix" and not few.index.has_tree
    assert few.index.resolve("auto", few.index.n_projected - 1) == "exact"
    assert many.index.resolve("matrix", rows) == "matrix"
