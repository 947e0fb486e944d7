"""The paper's 12-joint body (Tang et al. 2014, §4.2) and its 11 limbs.

Every other module speaks in these names and this order: a body pose is an array of
shape ``(..., 12, D)`` indexed by :data:`JOINTS`, and a limb-direction feature is an array
of shape ``(..., 11, 2)`` indexed by :data:`LIMBS`, each limb pointing from its first joint
to its second (from the trunk outwards).
"""
from __future__ import annotations

import enum

import numpy as np

JOINTS: tuple[str, ...] = (
    "head", "neck", "spine", "pelvis",
    "r_elbow", "r_hand", "l_elbow", "l_hand",
    "r_knee", "r_foot", "l_knee", "l_foot",
)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(JOINTS)}

#: Limbs as (from, to) joint names; directions point from ``from`` to ``to``.
LIMBS: tuple[tuple[str, str], ...] = (
    ("neck", "head"),
    ("spine", "neck"),
    ("pelvis", "spine"),
    ("neck", "r_elbow"), ("r_elbow", "r_hand"),
    ("neck", "l_elbow"), ("l_elbow", "l_hand"),
    ("pelvis", "r_knee"), ("r_knee", "r_foot"),
    ("pelvis", "l_knee"), ("l_knee", "l_foot"),
)
LIMB_NAMES: tuple[str, ...] = tuple(f"{a}-{b}" for a, b in LIMBS)
LIMB_FROM = np.array([JOINT_INDEX[a] for a, _ in LIMBS], dtype=np.intp)
LIMB_TO = np.array([JOINT_INDEX[b] for _, b in LIMBS], dtype=np.intp)
N_JOINTS = len(JOINTS)
N_LIMBS = len(LIMBS)



class LimbRole(enum.StrEnum):
    """The four limbs of a drawn figure, as parts of it.

    A string enum: a member is equal to (and prints, and is written to JSON, as) its value,
    so logs, JSON output and the app compare it with plain strings like ``"right arm"``.
    """

    RIGHT_ARM = "right arm"
    LEFT_ARM = "left arm"
    RIGHT_LEG = "right leg"
    LEFT_LEG = "left leg"

    @property
    def is_arm(self) -> bool:
        return self in (LimbRole.RIGHT_ARM, LimbRole.LEFT_ARM)

    def mirrored(self) -> "LimbRole":
        """The same limb on the figure's other side."""
        return _MIRRORED_ROLE[self]


_MIRRORED_ROLE = {LimbRole.RIGHT_ARM: LimbRole.LEFT_ARM, LimbRole.LEFT_ARM: LimbRole.RIGHT_ARM,
                  LimbRole.RIGHT_LEG: LimbRole.LEFT_LEG, LimbRole.LEFT_LEG: LimbRole.RIGHT_LEG}
#: The arms and the legs, right one first.
ARMS: tuple[LimbRole, LimbRole] = (LimbRole.RIGHT_ARM, LimbRole.LEFT_ARM)
LEGS: tuple[LimbRole, LimbRole] = (LimbRole.RIGHT_LEG, LimbRole.LEFT_LEG)

#: The parts of a drawn figure, in the order messages and the canvas guide list them.
PARTS: tuple[str, ...] = ("head", "torso", *LimbRole)


def mirrored_part(part: str) -> str:
    """A part of :data:`PARTS` on the figure's other side ("head" and "torso" stay)."""
    return LimbRole(part).mirrored() if part in _LIMB_ROLE_NAMES else part


_LIMB_ROLE_NAMES = frozenset(role.value for role in LimbRole)

#: The five strokes of one sketched posture (paper §4.1), in drawing order, and the
#: limbs each one draws.
STROKES: tuple[str, ...] = ("torso", *LimbRole)
STROKE_LIMBS: dict[str, tuple[int, ...]] = {
    "torso": (0, 1, 2),
    LimbRole.RIGHT_ARM: (3, 4),
    LimbRole.LEFT_ARM: (5, 6),
    LimbRole.RIGHT_LEG: (7, 8),
    LimbRole.LEFT_LEG: (9, 10),
}

#: Joint permutation that swaps the figure's left and right (for mirror-tolerant matching).
MIRROR_JOINTS = np.array(
    [JOINT_INDEX[n.replace("r_", "#").replace("l_", "r_").replace("#", "l_")] for n in JOINTS],
    dtype=np.intp,
)
#: The same permutation on limbs.
MIRROR_LIMBS = np.array(
    [LIMBS.index((JOINTS[MIRROR_JOINTS[JOINT_INDEX[a]]], JOINTS[MIRROR_JOINTS[JOINT_INDEX[b]]]))
     for a, b in LIMBS],
    dtype=np.intp,
)


def limb_vectors(joints: np.ndarray) -> np.ndarray:
    """Vectors of the 11 limbs.

    Parameters
    ----------
    joints : array, shape (..., 12, D)
        Joint positions in :data:`JOINTS` order, any dimension D.

    Returns
    -------
    array, shape (..., 11, D)
        ``joints[to] - joints[from]`` for every limb in :data:`LIMBS` order.
    """
    joints = np.asarray(joints)
    return joints[..., LIMB_TO, :] - joints[..., LIMB_FROM, :]


def figure_height(joints: np.ndarray) -> np.ndarray:
    """Size of a figure: the summed lengths of the head-to-foot chain, averaged over sides.

    Independent of posture (a crouching figure is as "big" as a standing one), so it serves
    to express joint errors and limb lengths relative to the body.

    Parameters
    ----------
    joints : array, shape (..., 12, D)

    Returns
    -------
    array, shape (...)
    """
    lengths = np.linalg.norm(limb_vectors(joints), axis=-1)
    trunk = lengths[..., 0] + lengths[..., 1] + lengths[..., 2]
    legs = 0.5 * (lengths[..., 7] + lengths[..., 8] + lengths[..., 9] + lengths[..., 10])
    return trunk + legs
