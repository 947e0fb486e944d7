"""The one TOML merge rule (core.config.merge_tables) and its three users: config files,
the tablet quirks table, rig profiles (the last on a real Bandai BVH file)."""
from __future__ import annotations

import copy

from sketchmo.app.tablet.quirks import load_quirks
from sketchmo.core.config import default_config, load_config, merge_tables
from sketchmo.core.library.scan import load_motion
from sketchmo.core.model.body import JOINTS
from sketchmo.core.model.rigs import load_profiles


def test_tables_merge_key_by_key_other_values_are_replaced():
    base = {"a": {"x": 1, "y": [1, 2], "deep": {"k": 1, "m": 2}}, "b": 1}
    over = {"a": {"y": [3], "deep": {"m": 5}}, "c": {"z": 1}}
    before = copy.deepcopy((base, over))
    out = merge_tables(base, over)
    assert out == {"a": {"x": 1, "y": [3], "deep": {"k": 1, "m": 5}}, "b": 1, "c": {"z": 1}}
    assert list(out) == ["a", "b", "c"]  # base's order, new keys after
    out["a"]["y"].append(4)
    out["c"]["z"] = 2
    assert (base, over) == before  # neither input is changed, nor shared with the result
    assert merge_tables({"a": 1}, {"a": {"b": 2}}) == {"a": {"b": 2}}
    assert merge_tables({"a": {"b": 2}}, {"a": 1}) == {"a": 1}


def test_config_file_changes_only_the_keys_it_gives(tmp_path, monkeypatch):
    monkeypatch.delenv("SKETCHMO_CONFIG", raising=False)
    user = tmp_path / "my.toml"
    user.write_text("[tablet]\npressure_gamma = 0.5\n")
    cfg, shipped = load_config(user), default_config()
    assert cfg["tablet"] == {**shipped["tablet"], "pressure_gamma": 0.5}
    assert {k: v for k, v in cfg.items() if k != "tablet"} == {k: v for k, v in shipped.items() if k != "tablet"}


def test_quirks_device_entry_merges_over_its_vendor_entry(tmp_path):
    user = tmp_path / "q.toml"
    user.write_text('[vendor."256c".full_mode]\nx_max = 1000\n')
    hs610 = load_quirks(user).for_device(0x256C, 0x006D)
    shipped = load_quirks().for_device(0x256C, 0x006D)
    # The device's own full_mode.x_max wins over the vendor's; the rest of the table stays.
    assert hs610.full_mode == shipped.full_mode and hs610.remap == shipped.remap
    other = load_quirks(user).for_device(0x256C, 0x7777)  # a Huion without a device entry
    assert other.full_mode == {**load_quirks().for_device(0x256C, 0x7777).full_mode, "x_max": 1000}


def test_rig_profile_named_again_changes_only_the_given_joints(shared, tmp_path):
    user = tmp_path / "rigs.toml"
    user.write_text('[bandai]\nhead = ["Head"]\n\n[my_rig]\nrequires = ["Pelvis"]\npelvis = ["Pelvis"]\n')
    builtin, merged = load_profiles(), load_profiles(user)
    assert merged["bandai"] == {**builtin["bandai"], "head": ["Head"]}
    assert list(merged) == ["bandai", "my_rig"] + [n for n in builtin if n != "bandai"]  # the user's first
    # A real Bandai file still maps, with the head now at the Head joint, not its end.
    path = shared / "mocap" / "bandai" / "dataset-1_bow_active_001.bvh"
    before, after = load_motion(path, builtin), load_motion(path, merged)
    assert before.rig == after.rig == "bandai"
    head = JOINTS.index("head")
    skel = after.skeleton
    assert after.body_points[head] == skel.point_index("Head") != before.body_points[head]
    others = [i for i in range(len(JOINTS)) if i != head]
    assert list(after.body_points[others]) == list(before.body_points[others])
