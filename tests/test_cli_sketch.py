"""``sketchmo sketch --log FILE [--json]``: output, warnings, errors, exit status."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from sketchmo.app.cli import main
from sketchmo.core.model.body import JOINTS
from sketchmo.core.testing.simulate import example_postures, write_simulated_log


@pytest.fixture()
def sim_log(tmp_path):
    path = tmp_path / "session.jsonl"
    sims = write_simulated_log(path, example_postures()[:3], [0.0, 0.8, 2.0],
                               np.random.default_rng(4), noise=0.5, canvas=(640, 480))
    return path, sims


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_output(capsys, sim_log):
    path, sims = sim_log
    code, out, err = run(capsys, "sketch", "--log", str(path), "--json")
    assert code == 0 and err == ""
    doc = json.loads(out)
    assert doc["canvas"] == [640, 480]
    assert len(doc["postures"]) == 3
    for p, sim in zip(doc["postures"], sims):
        assert list(p["joints"]) == list(JOINTS)
        got = np.array([p["joints"][n] for n in JOINTS])
        h = np.ptp(sim.joints_px[:, 1])
        assert np.median(np.linalg.norm(got - sim.joints_px, axis=1)) < 0.05 * h
        assert p["warnings"] == [] and p["ok"] is True and len(p["present"]) == 11
        assert all(abs(np.hypot(*d) - 1) < 1e-3 for d in p["directions"].values())


def test_text_output(capsys, sim_log):
    path, _ = sim_log
    code, out, err = run(capsys, "sketch", "--log", str(path))
    assert code == 0
    assert "3 postures, canvas 640x480 px" in out
    assert out.count("posture ") == 3 and "head" in out and "l_foot" in out


def test_partial_posture_and_log_warnings(capsys, tmp_path, sim_log):
    path, _ = sim_log
    lines = path.read_text().splitlines()
    # Drop the last stroke of the first posture (its left leg) and add a bad line.
    first_next = next(i for i, l in enumerate(lines) if '"next_posture"' in l)
    last_down = max(i for i, l in enumerate(lines[:first_next]) if '"down"' in l)
    lines = lines[:last_down] + ["{broken"] + lines[first_next:]
    bad = tmp_path / "partial.jsonl"
    bad.write_text("\n".join(lines) + "\n")
    code, out, err = run(capsys, "sketch", "--log", str(bad), "--json")
    assert code == 0
    doc = json.loads(out)
    p0 = doc["postures"][0]
    assert p0["ok"] is False and p0["joints"]["l_foot"] is None
    assert "no left leg found" in p0["warnings"]
    assert any("matching on 9 of 11 limbs" in w for w in p0["warnings"])
    assert p0["directions"]["l_knee-l_foot"] is None
    assert p0["reading"] == "rule" and p0["missing"] == ["left leg"]
    assert [s["parts"] for s in p0["strokes"]] == [["head", "torso"], ["right arm"],
                                                   ["left arm"], ["right leg"]]
    assert err.count("\n") == 1 and "warning" in err
    assert f"line {last_down + 1}: not valid JSON" in err
    code, out, _ = run(capsys, "sketch", "--log", str(bad))
    assert "posture 1: partial (missing left leg), rule reading" in out
    assert "! no left leg found" in out


@pytest.mark.parametrize("content, message", [
    (None, "cannot read"),
    ("", "empty"),
    ('{"type": "session", "version": 7, "canvas": [1, 1]}\n', "version 7 is not supported"),
    ('{"type": "down", "t": 0, "x": 1, "y": 1}\n', "expected the session header"),
])
def test_unusable_logs_exit_nonzero_with_one_line(capsys, tmp_path, content, message):
    path = tmp_path / "bad.jsonl"
    if content is not None:
        path.write_text(content)
    code, out, err = run(capsys, "sketch", "--log", str(path), "--json")
    assert code == 2 and out == ""
    assert err.startswith("sketchmo: ") and message in err and err.count("\n") == 1


def test_empty_session_is_not_an_error(capsys, tmp_path):
    path = tmp_path / "empty.jsonl"
    path.write_text('{"type": "session", "version": 1, "canvas": [600, 600]}\n')
    code, out, err = run(capsys, "sketch", "--log", str(path), "--json")
    assert code == 0 and json.loads(out)["postures"] == []
    assert "no strokes" in err


def test_bad_config_and_sketch_table_override(capsys, tmp_path, sim_log):
    path, _ = sim_log
    cfg = tmp_path / "bad.toml"
    cfg.write_text("[sketch\n")
    code, _, err = run(capsys, "sketch", "--log", str(path), "--config", str(cfg))
    assert code == 2 and "not valid TOML" in err
    cfg.write_text("[sketch]\nmin_stroke_fraction = 0.9\n")
    code, out, _ = run(capsys, "sketch", "--log", str(path), "--config", str(cfg), "--json")
    assert code == 0
    assert all("too short" in " ".join(p["warnings"]) for p in json.loads(out)["postures"])


def test_installed_entry_point_never_prints_a_traceback(tmp_path):
    path = tmp_path / "garbage.jsonl"
    path.write_bytes(b'{"type": "session", "version": 1, "canvas": [9, 9]}\n\x00\xff[[[\n')
    proc = subprocess.run([sys.executable, "-m", "sketchmo.app.cli", "sketch", "--log", str(path)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert "Traceback" not in proc.stderr


def test_a_posture_swapped_in_the_gui_is_read_swapped(capsys, sim_log):
    path, _ = sim_log
    code, out, _ = run(capsys, "sketch", "--log", str(path), "--json")
    plain = json.loads(out)["postures"]
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps({"type": "swap_sides", "t": 99.0, "posture": 1}) + "\n")
    code, out, err = run(capsys, "sketch", "--log", str(path), "--json")
    swapped = json.loads(out)["postures"]
    assert code == 0 and "swap_sides" not in err
    assert swapped[0]["joints"] == plain[0]["joints"] and swapped[2]["joints"] == plain[2]["joints"]
    for name in JOINTS:
        other = name.replace("l_", "#").replace("r_", "l_").replace("#", "r_")
        assert swapped[1]["joints"][name] == plain[1]["joints"][other]
