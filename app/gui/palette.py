"""The app's colours, in one place: the figure's right warm and its left cool on the
canvas, the strip and the 3D skeletons alike, so a sketch and its matches read the same.

Also the colour of each bone of a 12-joint body or a full skeleton (the renderer takes
these arrays; it knows nothing of bodies or sides).
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.body import JOINT_INDEX, LIMB_FROM, LIMB_TO, STROKE_LIMBS

#: Linear RGB 0..1: the figure's right side, left side, trunk (3D skeletons).
RIGHT_RGB = (0.93, 0.45, 0.18)
LEFT_RGB = (0.22, 0.55, 0.95)
TRUNK_RGB = (0.80, 0.80, 0.78)

#: Canvas paper and ink.
PAPER = (0.97, 0.96, 0.93, 1.0)
PAPER_EDGE = (0.55, 0.55, 0.55, 1.0)
GHOST = (0.78, 0.78, 0.78, 1.0)  # the previous posture under an empty canvas
TORSO_INK = (0.16, 0.16, 0.18, 1.0)
#: A stroke not read yet (being drawn, or not labelled).
UNREAD_INK = (0.35, 0.35, 0.38, 1.0)
#: A stroke the reading left out (not part of the figure).
IGNORED_INK = (0.62, 0.60, 0.58, 1.0)
#: A stroke read as parts of both sides (both arms through the shoulders): neither hue.
BOTH_SIDES_INK = (0.50, 0.22, 0.55, 1.0)
#: One colour per part of the figure: arms brighter than legs so the four limbs differ.
PART_INK: dict[str, tuple[float, float, float, float]] = {
    "head": TORSO_INK,
    "torso": TORSO_INK,
    "right arm": (*(c * 0.95 for c in RIGHT_RGB), 1.0),
    "left arm": (*(c * 0.9 for c in LEFT_RGB), 1.0),
    "right leg": (*(c * 0.75 for c in RIGHT_RGB), 1.0),
    "left leg": (*(c * 0.7 for c in LEFT_RGB), 1.0),
}
#: The guide's chip of a part found: its ink, the trunk's lightened (dark ink on the dark
#: window would look like a part not found).
CHIP_INK = {part: (0.42, 0.42, 0.46, 1.0) if part in ("head", "torso") else (*ink[:3], 0.9)
            for part, ink in PART_INK.items()}
JOINT = (0.1, 0.65, 0.25, 1.0)
JOINT_TEXT = (0.05, 0.35, 0.12, 1.0)
ACCENT = (1.0, 0.78, 0.2, 1.0)  # selection / highlight
OK_TEXT = (0.45, 0.85, 0.5, 1.0)
WARN_TEXT = (1.0, 0.75, 0.35, 1.0)
MIRRORED_TAG_BG = (0.45, 0.32, 0.62, 0.95)  # candidate found with left / right swapped
TEXT_DIM = (0.68, 0.70, 0.74, 1.0)
ERROR_BG = (0.62, 0.12, 0.12, 1.0)
WARNING_BG = (0.55, 0.38, 0.05, 1.0)
INFO_BG = (0.14, 0.34, 0.55, 1.0)
#: Offscreen 3D backgrounds (candidate thumbnails, the playback viewport).
THUMBNAIL_BG = (0.13, 0.14, 0.16)
VIEWPORT_BG = (0.16, 0.17, 0.20)

_SIDE_JOINTS = {
    "right": ("r_elbow", "r_hand", "r_knee", "r_foot"),
    "left": ("l_elbow", "l_hand", "l_knee", "l_foot"),
}


def stroke_ink(parts: list[str] | None) -> tuple[float, float, float, float]:
    """The ink of a stroke read as ``parts`` (None: not read yet; []: left out)."""
    if parts is None:
        return UNREAD_INK
    if not parts:
        return IGNORED_INK
    sides = {p.split()[0] for p in parts if p.startswith(("right", "left"))}
    if len(sides) > 1:
        return BOTH_SIDES_INK
    limb = next((p for p in parts if p in PART_INK and p not in ("head", "torso")), parts[0])
    return PART_INK.get(limb, UNREAD_INK)


def limb_colors() -> np.ndarray:
    """Colour of each of the 11 limbs, shape (11, 3): right warm, left cool, trunk grey."""
    colors = np.empty((len(LIMB_TO), 3), np.float32)
    colors[:] = TRUNK_RGB
    right = [JOINT_INDEX[n] for n in _SIDE_JOINTS["right"]]
    left = [JOINT_INDEX[n] for n in _SIDE_JOINTS["left"]]
    colors[np.isin(LIMB_TO, right)] = RIGHT_RGB
    colors[np.isin(LIMB_TO, left)] = LEFT_RGB
    return colors


def limb_inks() -> list[tuple[float, float, float, float]]:
    """Canvas ink of each of the 11 limbs (the part it belongs to), for the reading overlay."""
    ink = [TORSO_INK] * len(LIMB_TO)
    for part, limbs in STROKE_LIMBS.items():
        for k in limbs:
            ink[k] = PART_INK[part]
    return ink


#: :func:`limb_colors`, computed once (the candidate grid asks every frame).
LIMB_RGB = limb_colors()


def body_bones(body: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Bones of a 12-joint body: segments (11, 2, 3) and colours (11, 3)."""
    body = np.asarray(body, np.float32)
    return np.stack([body[LIMB_FROM], body[LIMB_TO]], 1), LIMB_RGB


def skeleton_bone_table(parents: np.ndarray, end_parents: np.ndarray, body_points: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which FK points each bone of a full skeleton joins, and its colour.

    Parameters
    ----------
    parents : (J,) parent joint of each joint (-1 for the root)
    end_parents : (E,) joint each End Site hangs from
    body_points : (12,) FK point of each body joint (to tell left from right)

    Returns
    -------
    bone_from, bone_to : (B,) int point indices
    colors : (B, 3) float32
    """
    parents = np.asarray(parents, np.intp)
    end_parents = np.asarray(end_parents, np.intp)
    point_parent = np.concatenate([parents, end_parents])
    joints = np.flatnonzero(point_parent >= 0)
    bone_to = joints
    bone_from = point_parent[joints]

    def ancestors(points: list[int]) -> np.ndarray:
        mark = np.zeros(len(point_parent), bool)
        for p in points:  # a few chains of a few joints, once per result
            while p >= 0 and not mark[p]:
                mark[p] = True
                p = int(point_parent[p])
        return mark

    bp = np.asarray(body_points, np.intp)
    right = ancestors([int(bp[JOINT_INDEX[n]]) for n in _SIDE_JOINTS["right"]])
    left = ancestors([int(bp[JOINT_INDEX[n]]) for n in _SIDE_JOINTS["left"]])
    colors = np.empty((len(bone_to), 3), np.float32)
    colors[:] = TRUNK_RGB
    colors[right[bone_to] & ~left[bone_to]] = RIGHT_RGB
    colors[left[bone_to] & ~right[bone_to]] = LEFT_RGB
    return bone_from.astype(np.intp), bone_to.astype(np.intp), colors
