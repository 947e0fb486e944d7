"""The 12-joint body is the same body on every rig: head at the top of the head, spine
halfway along the pelvis -> neck chain (where the labeller puts a sketch's)."""
from __future__ import annotations

import numpy as np
import pytest

from sketchmo.core.model.body import JOINT_INDEX, halfway_along
from sketchmo.core.library.scan import load_motion
from sketchmo.core.model.motion import motion_from_arrays, motion_to_arrays


def _first(shared, folder: str, pattern: str):
    return sorted((shared / "mocap" / folder).rglob(pattern))[0]


@pytest.mark.parametrize("folder, pattern, rig, chain", [
    ("cmu", "02_01.amc", "cmu_asf", ["root", "lowerback", "upperback", "thorax", "lowerneck"]),
    ("cmu-bvh", "*.bvh", "cmu_bvh", ["Hips", "LowerBack", "Spine", "Spine1", "Neck"]),
    ("bandai", "*.bvh", "bandai", ["Hips", "Spine", "Chest", "Neck"]),
])
def test_spine_is_halfway_along_the_rigs_own_spine_joints(shared, folder, pattern, rig, chain):
    m = load_motion(_first(shared, folder, pattern))
    assert m.rig == rig
    names = m.skeleton.point_names
    assert [names[p] for p in m.spine_chain] == chain
    body, pts = m.body, m.points[:, m.spine_chain]
    seg = np.linalg.norm(np.diff(pts, axis=1), axis=-1).sum(axis=1)
    pelvis, spine, neck = (JOINT_INDEX[j] for j in ("pelvis", "spine", "neck"))
    # halfway by arc length: the chain from the pelvis to the spine is half the chain
    to_spine = np.array([_arc_to(p, s) for p, s in zip(pts, body[:, spine])])
    np.testing.assert_allclose(to_spine, 0.5 * seg, rtol=1e-4, atol=1e-5)
    assert np.allclose(body[:, pelvis], pts[:, 0]) and np.allclose(body[:, neck], pts[:, -1])
    assert names[m.body_points[JOINT_INDEX["head"]]].lower() == "head.end"  # top of the head


def _arc_to(chain: np.ndarray, point: np.ndarray) -> float:
    """Arc length from the chain's start to a point lying on it."""
    total = 0.0
    for a, b in zip(chain, chain[1:]):
        ab, ap = b - a, point - a
        t = float(np.dot(ap, ab) / max(np.dot(ab, ab), 1e-12))
        if 0.0 <= t <= 1.0 and np.linalg.norm(ap - t * ab) < 1e-4:
            return total + t * float(np.linalg.norm(ab))
        total += float(np.linalg.norm(ab))
    raise AssertionError("the spine is not on the chain")


def test_spine_survives_the_cache_and_slicing(shared):
    m = load_motion(_first(shared, "cmu", "02_01.amc"))
    back = motion_from_arrays(motion_to_arrays(m))
    np.testing.assert_allclose(back.body, m.body, atol=1e-4)
    np.testing.assert_allclose(m.slice(10, 20).body, m.body[10:20], atol=1e-6)


def test_halfway_along_handles_zero_length_segments():
    chains = np.array([[[0, 0, 0], [0, 0, 0], [0, 2, 0], [0, 2, 0]],
                       [[1, 0, 0], [1, 0, 0], [1, 0, 0], [1, 0, 0]]], float)
    np.testing.assert_allclose(halfway_along(chains), [[0, 1, 0], [1, 0, 0]])
