"""The build pipeline as a user meets it: `sketchmo index` in one process, `query` in
another, and what they say about damaged files. Both tests failed before the pipeline was
explicit (the motion graph was built only when the retrieval module had been imported, and
the scan's warnings were collected but never shown)."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from sketchmo.app.cli import main as cli_main
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.testing.simulate import write_simulated_log


def _sketchmo(args: list[str], env: dict) -> subprocess.CompletedProcess:
    """A fresh `sketchmo` process: nothing imported beforehand."""
    return subprocess.run([sys.executable, "-m", "sketchmo.app.cli", *args], env=env,
                          capture_output=True, text=True, timeout=300)


@pytest.mark.slow
def test_index_then_query_in_fresh_processes_splices_through_the_graph(shared, tmp_path):
    lib = shared / "mocap" / "cmu" / "02"
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "xdg")}
    built = _sketchmo(["index", "--library", str(lib), "--json"], env)
    assert built.returncode == 0, built.stderr
    assert json.loads(built.stdout)["cached"] is False
    (index_file,) = (tmp_path / "xdg" / "sketchmo").glob("index-*.npz")
    with np.load(index_file) as z:
        assert "mg_frame_cluster" in z.files and "mg_edge_src" in z.files

    # Two strides of a walk, then bending over to scoop: no one motion holds all three in
    # order, and the shared CMU graph links 02_01 to 02_06 (through three transitions).
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "xdg" / "sketchmo")
    loaded = open_library(cfg, lib)
    assert loaded.cached and loaded.graph.n_nodes > 0
    walk, scoop = loaded.motion_body("02_01"), loaded.motion_body("02_06")
    spread = np.linalg.norm(walk[:, 9] - walk[:, 11], axis=-1)  # feet apart: full strides
    first = int(np.argmax(spread))
    second = next(int(f) for f in np.argsort(-spread) if abs(int(f) - first) > 60)
    log = tmp_path / "walk_then_scoop.jsonl"
    write_simulated_log(log, np.stack([walk[min(first, second)], walk[max(first, second)],
                                       scoop[len(scoop) // 2]]), np.pi / 4, np.random.default_rng(7),
                        noise=0.0)
    queried = _sketchmo(["query", "--library", str(lib), "--log", str(log), "--json"], env)
    assert queried.returncode == 0, queried.stderr
    best = json.loads(queried.stdout)["sequence"]["results"][0]
    assert best["synthesized"] and len(best["segments"]) == 2
    # The seam went through the motion graph: no "joined by a direct blend" warning.
    assert len(best["transitions"]) == 1
    assert not any("direct blend" in w for w in best.get("warnings", [])), best


def test_damaged_file_warnings_reach_the_user_built_and_cached(shared, tmp_path, capsys,
                                                                monkeypatch):
    lib = tmp_path / "lib"
    lib.mkdir()
    good = sorted((shared / "mocap" / "cmu-bvh").glob("*.bvh"))[0]
    (lib / good.name).write_bytes(good.read_bytes())
    text = good.read_text()
    (lib / "cut_off.bvh").write_text(text[: len(text) * 2 // 3])  # ends mid-frame
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    for cached in (False, True):
        assert cli_main(["index", "--library", str(lib), "--json"]) == 0
        cap = capsys.readouterr()
        out = json.loads(cap.out)
        assert out["cached"] is cached and out["motions"] == 2
        (warning,) = out["warnings"]
        assert "cut_off.bvh" in warning and "truncated" in warning
        assert "cut_off.bvh" in cap.err and "truncated" in cap.err


@pytest.mark.slow
def test_graph_clustered_during_the_scan_is_the_graph_of_all_frames_at_once(shared, tmp_path):
    """The build feeds the motion graph's clustering each motion as the parallel scan
    delivers it; the graph must be the one clustered from every frame at once, in library
    order (it fails if motions arrive out of file order or lose their frame steps, or if
    fed pieces are dropped or repeated)."""
    from sketchmo.core.search.motiongraph import LeaderClustering, build_motion_graph
    from sketchmo.core.search.frame_features import frame_steps

    lib = tmp_path / "lib"
    lib.mkdir()
    for subject in ("02", "05", "14"):  # three folders: three scan tasks, read in place
        (lib / subject).mkdir()
        for f in (shared / "mocap" / "cmu" / subject).iterdir():
            (lib / subject / f.name).symlink_to(f)
    cfg = load_config()
    cfg["index"]["cache_dir"] = str(tmp_path / "cache")
    cfg["library"]["workers"], cfg["library"]["parallel_min_files"] = 2, 1
    loaded = open_library(cfg, lib)
    n_motions = len(loaded.frame_offsets) - 1
    assert n_motions > 10 and loaded.graph.n_nodes > 100
    fps = np.array([m.fps for m in loaded.index.motions], dtype=np.float64)
    at_once = build_motion_graph(loaded.frame_body, loaded.frame_offsets,
                                 np.zeros(n_motions, np.int64),  # one rig: CMU ASF
                                 float(cfg["motion_graph"]["threshold"]),
                                 frame_steps(fps, float(cfg["motion_graph"]["sample_hz"])))
    streamed = loaded.graph.to_arrays()
    for name, values in at_once.to_arrays().items():
        assert np.array_equal(streamed[name], values), name

    # Fed in uneven pieces, across batch boundaries, the clustering is the same.
    vectors = loaded.frame_body[::4].reshape(-1, 36).astype(np.float64)
    whole = LeaderClustering(0.06, batch=512, axes_sample=len(vectors))
    whole.add(vectors)
    pieces = LeaderClustering(0.06, batch=512, axes_sample=len(vectors))
    for lo, hi in ((0, 1), (1, 700), (700, 701), (701, 5000), (5000, len(vectors))):
        pieces.add(vectors[lo:hi])
    (lab_w, cen_w), (lab_p, cen_p) = whole.finish(), pieces.finish()
    assert len(cen_w) > 50 and np.array_equal(lab_w, lab_p) and np.array_equal(cen_w, cen_p)
