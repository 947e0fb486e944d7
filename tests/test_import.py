"""Motion import on real data: CMU ASF/AMC, CMU BVH, Bandai BVH; and bad input."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from sketchmo.app.cli import main as cli_main
from sketchmo.core.model.body import JOINT_INDEX, JOINTS, figure_height
from sketchmo.core.io.bvh import read_bvh, write_bvh
from sketchmo.core.errors import MotionFileError, RigError
from sketchmo.core.library.scan import load_library, load_motion
from sketchmo.core.model.rigs import load_profiles, match_profile
from sketchmo.core.model.rotations import euler_to_matrix, matrix_to_euler


@pytest.fixture(scope="module")
def cmu_library(shared):
    return load_library(shared / "mocap" / "cmu")


@pytest.mark.slow
def test_every_cmu_file_loads(cmu_library, shared):
    n_amc = len(list((shared / "mocap" / "cmu").rglob("*.amc")))
    assert n_amc == 198
    assert len(cmu_library.motions) == n_amc
    assert cmu_library.skipped == []
    assert {m.rig for m in cmu_library.motions} == {"cmu_asf"}
    assert cmu_library.n_frames > 150_000
    # ids are unique, frame rates come from index.csv
    assert len({m.id for m in cmu_library.motions}) == n_amc
    assert all(m.fps == 120.0 for m in cmu_library.motions)
    assert cmu_library.by_id["02_01"].description == "walk"


def test_bone_lengths_constant_over_frames(cmu_library):
    for m in cmu_library.motions[::20]:
        pts = m.points.astype(np.float64)
        par = m.skeleton.parents
        kids = np.arange(1, m.skeleton.n_joints)
        lengths = np.linalg.norm(pts[:, kids] - pts[:, par[kids]], axis=-1)
        assert np.ptp(lengths, axis=0).max() < 1e-4, m.id


def test_walking_feet_touch_the_floor(cmu_library):
    for mid in ("02_01", "16_15", "16_16"):
        m = cmu_library.by_id.get(mid)
        if m is None:
            continue
        lowest = m.points[:, :, 1].min(axis=1)  # lowest point each frame
        assert abs(np.median(lowest)) < 0.06, (mid, np.median(lowest))
        # ankles (the body's feet) are above the floor but low
        assert 0.0 < np.median(m.body[:, JOINT_INDEX["l_foot"], 1]) < 0.2


def test_standing_height_is_human(cmu_library):
    m = cmu_library.by_id["02_01"]
    pts = m.points[0]
    height = pts[:, 1].max() - pts[:, 1].min()
    assert 1.4 < height < 2.0
    assert 1.3 < figure_height(m.body[:1])[0] < 2.0


def test_figure_faces_camera_convention(cmu_library):
    # CMU figures: their left is +X. A camera at +Z sees a figure facing +Z with its right
    # hand on the viewer's left (negative x in the view's right axis).
    m = cmu_library.by_id["02_01"]
    b = m.body[0]
    assert b[JOINT_INDEX["l_elbow"], 0] > b[JOINT_INDEX["r_elbow"], 0]


@pytest.mark.parametrize("folder,rig,fps,n", [("cmu-bvh", "cmu_bvh", 120.0, 9),
                                              ("bandai", "bandai", 30.0, 53)])
@pytest.mark.slow
def test_bvh_rigs_map_to_12_joints(shared, folder, rig, fps, n):
    lib = load_library(shared / "mocap" / folder)
    assert len(lib.motions) == n and not lib.skipped
    for m in lib.motions:
        assert m.rig == rig and m.fps == fps
        b = m.body
        assert b.shape == (m.n_frames, 12, 3)
        size = figure_height(b[:1])[0]
        assert 1.1 < size < 2.0, (m.id, size)  # units detected: metres
        assert b[..., 1].min() > -0.1


def _pose_bvh(order_a: str, order_b: str, angles_deg: np.ndarray) -> str:
    """A two-joint BVH where the child uses order_b; same rotation expressed per order."""
    m = euler_to_matrix(np.deg2rad(angles_deg), "ZYX")
    a = np.rad2deg(matrix_to_euler(m, order_a))
    b = np.rad2deg(matrix_to_euler(m, order_b))
    ch_a = " ".join(f"{c}rotation" for c in order_a)
    ch_b = " ".join(f"{c}rotation" for c in order_b)
    return (
        "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
        f"{ch_a}\n JOINT Chest\n {{\n  OFFSET 0 10 0\n  CHANNELS 3 {ch_b}\n"
        "  End Site\n  {\n   OFFSET 0 20 5\n  }\n }\n}\n"
        f"MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 90 0 {' '.join(map(str, a))} "
        f"{' '.join(map(str, b))}\n"
    )


def test_channel_orders_agree(tmp_path):
    angles = np.array([30.0, -50.0, 70.0])
    ref = None
    for oa, ob in [("ZYX", "ZYX"), ("ZXY", "YXZ"), ("XYZ", "YZX"), ("YXZ", "XZY")]:
        f = tmp_path / f"{oa}_{ob}.bvh"
        f.write_text(_pose_bvh(oa, ob, angles))
        pts = read_bvh(f).points[0]
        if ref is None:
            ref = pts
        np.testing.assert_allclose(pts, ref, atol=1e-4)
    # and the rotation is not the identity (the test can fail)
    assert np.linalg.norm(ref[-1] - ref[1] - np.array([0, 20, 5])) > 1.0


def test_bvh_round_trip(shared, tmp_path):
    for src in [shared / "mocap" / "cmu-bvh" / "neutral_01_000.bvh",
                shared / "mocap" / "bandai" / "dataset-1_kick_normal_001.bvh",
                shared / "mocap" / "cmu" / "02" / "02_05.amc"]:
        m = load_motion(src)
        out = tmp_path / f"{src.stem}.bvh"
        write_bvh(out, m)
        back = load_motion(out)
        assert back.n_frames == m.n_frames and back.fps == pytest.approx(m.fps, rel=1e-6)
        np.testing.assert_allclose(back.body, m.body, atol=2e-3)


def test_mixamo_and_daz_names(tmp_path):
    profiles = load_profiles()
    from sketchmo.core.library.demo import demo_motions
    m = demo_motions()[0]
    renames = {
        "mixamo_lafan": {"LowerBack": "Spine", "Spine": "Spine1", "Spine1": "Spine2"},
        "daz": {"Hips": "hip", "LowerBack": "abdomen", "Spine": "chest", "Spine1": "chest2",
                "Neck": "neck", "Head": "head", "LeftArm": "lShldr", "LeftForeArm": "lForeArm",
                "LeftHand": "lHand", "RightArm": "rShldr", "RightForeArm": "rForeArm",
                "RightHand": "rHand", "LeftUpLeg": "lThigh", "LeftLeg": "lShin",
                "LeftFoot": "lFoot", "RightUpLeg": "rThigh", "RightLeg": "rShin",
                "RightFoot": "rFoot"},
    }
    for rig, ren in renames.items():
        names = [ren.get(n, n) for n in m.skeleton.names]
        if rig == "mixamo_lafan":
            names = [f"mixamorig:{n}" for n in names]
        skel = type(m.skeleton)(names, m.skeleton.parents, m.skeleton.offsets,
                                m.skeleton.end_parents, m.skeleton.end_offsets,
                                m.skeleton.euler_orders)
        got, points = match_profile(skel, profiles)
        assert got == rig
        assert len(points) == 12


def test_unknown_rig_names_missing_joints(tmp_path):
    f = tmp_path / "odd.bvh"
    f.write_text("HIERARCHY\nROOT Base\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition "
                 "Zposition Zrotation Xrotation Yrotation\n JOINT Arm\n {\n  OFFSET 0 1 0\n"
                 "  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 1 0\n"
                 "  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n")
    with pytest.raises(RigError) as exc:
        load_motion(f)
    msg = str(exc.value)
    assert "unknown rig" in msg and "head" in msg and "\n" not in msg


# --- bad input ---------------------------------------------------------------------------

def _bad_library(shared: Path, tmp_path: Path) -> Path:
    lib = tmp_path / "lib"
    (lib / "02").mkdir(parents=True)
    src = shared / "mocap" / "cmu" / "02"
    shutil.copy(src / "02.asf", lib / "02" / "02.asf")
    shutil.copy(src / "02_01.amc", lib / "02" / "02_01.amc")  # good
    text = (src / "02_02.amc").read_text()
    lines = text.splitlines()
    (lib / "02" / "02_90.amc").write_text("\n".join(lines[: len(lines) // 2 + 3]) + "\n")  # truncated
    (lib / "02" / "02_91.amc").write_text(text.replace("lfemur", "lfemurX", 3))  # unknown bone
    bvh = (shared / "mocap" / "cmu-bvh" / "neutral_01_000.bvh").read_text()
    head, _, data = bvh.partition("MOTION")
    rows = data.splitlines()
    rows[5] = " ".join(rows[5].split()[:-2])
    (lib / "wrong_channels.bvh").write_text(head + "MOTION" + "\n".join(rows))
    rows = data.splitlines()
    rows[6] = rows[6].replace(rows[6].split()[3], "abc", 1)
    (lib / "non_numeric.bvh").write_text(head + "MOTION" + "\n".join(rows))
    (lib / "empty.bvh").write_text("")
    (lib / "garbage.bvh").write_bytes(bytes(range(256)) * 8)
    (lib / "garbage.amc").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(200))
    shutil.copy(shared / "mocap" / "cmu-bvh" / "neutral_01_000.bvh", lib / "good.bvh")
    return lib


def test_bad_files_are_skipped_with_one_line_reasons(shared, tmp_path):
    lib = load_library(_bad_library(shared, tmp_path))
    assert sorted(m.id for m in lib.motions) == ["02_01", "good"]
    reasons = {Path(s.file).name: s.error for s in lib.skipped}
    assert set(reasons) == {"02_90.amc", "02_91.amc", "wrong_channels.bvh", "non_numeric.bvh",
                            "empty.bvh", "garbage.bvh", "garbage.amc"}
    for name, msg in reasons.items():
        assert "\n" not in msg and name in msg
    assert "truncated" in reasons["02_90.amc"]
    assert "lfemurX" in reasons["02_91.amc"] and ":" in reasons["02_91.amc"]
    assert "channels" in reasons["wrong_channels.bvh"]
    assert "non-numeric" in reasons["non_numeric.bvh"]
    assert "empty" in reasons["empty.bvh"]
    assert "binary" in reasons["garbage.bvh"]
    # line numbers where the file has them
    assert any(s.line for s in lib.skipped if s.file.endswith("wrong_channels.bvh"))


def test_inspect_cli_json(shared, capsys):
    f = shared / "mocap" / "cmu" / "02" / "02_01.amc"
    assert cli_main(["inspect", str(f), "--frame", "10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["format"] == "amc" and out["rig"] == "cmu_asf" and out["fps"] == 120.0
    assert out["frames"] == 343 and list(out["joints"]) == list(JOINTS)
    m = load_motion(f)
    np.testing.assert_allclose(out["joints"]["head"], m.body[10, 0], atol=1e-4)


def test_inspect_cli_bad_input(tmp_path, capsys):
    bad = tmp_path / "bad.bvh"
    bad.write_bytes(b"\x00\x01garbage")
    assert cli_main(["inspect", str(bad), "--json"]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.count("\n") == 1 and "bad.bvh" in captured.err


def test_library_of_only_broken_files_is_empty_not_a_crash(tmp_path):
    (tmp_path / "a.bvh").write_text("HIERARCHY\nROOT x\n{")
    lib = load_library(tmp_path)
    assert lib.motions == [] and len(lib.skipped) == 1
    with pytest.raises(MotionFileError):
        load_library(tmp_path / "missing")


@pytest.mark.slow
def test_parallel_scan_from_an_unguarded_script_still_loads(shared, tmp_path):
    """spawn re-runs a calling script without the `__main__` guard in every worker, which
    then dies; the scan finishes in the calling process instead of failing."""
    import subprocess
    import sys

    script = tmp_path / "unguarded.py"
    script.write_text(
        "from sketchmo.core.library.scan import scan_library\n"
        f"scan = scan_library({str(shared / 'mocap' / 'cmu' / '02')!r}, workers=2)\n"
        "print(len(scan.items), len(scan.skipped))\n", encoding="utf-8")
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split()[-2:] == ["10", "0"]
