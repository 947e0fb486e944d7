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

from sketchmo.app.cli import main as cli_main
from sketchmo.core.config import load_config
from sketchmo.core.library.build import open_library
from sketchmo.core.testing.simulate import write_simulated_log


def _sketchmo(args: list[str], env: dict) -> subprocess.CompletedProcess:
    """A fresh `sketchmo` process: nothing imported beforehand."""
    return subprocess.run([sys.executable, "-m", "sketchmo.app.cli", *args], env=env,
                          capture_output=True, text=True, timeout=300)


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
