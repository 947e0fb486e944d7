"""Motions as arrays: a skeleton (hierarchy + rest offsets) and per-frame local rotations.

A :class:`Motion` holds a few numpy arrays (frames × joints × …), never a Python object per
frame. Forward kinematics (:func:`forward_kinematics`) is vectorised over frames; the only
Python loop is over the levels of the hierarchy (about ten).

Conventions: metres, Y up; quaternions ``(w, x, y, z)``; a joint's rotation is relative to
its parent's frame; a joint's position is where its bone starts, so it depends on the
rotations of its strict ancestors only. End Sites are extra points at the tips of leaf
joints.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sketchmo.core.model.body import N_JOINTS


@dataclass
class Skeleton:
    """A joint hierarchy with its rest offsets.

    Attributes
    ----------
    names : list of str, length J
    parents : array of int, shape (J,)
        Parent index, -1 for the root (index 0). Parents come before their children.
    offsets : array, shape (J, 3)
        Rest offset of each joint from its parent, metres (the root's is unused).
    end_parents : array of int, shape (E,)
        Joint each End Site hangs from.
    end_offsets : array, shape (E, 3)
        End Site offsets from their joint, metres.
    euler_orders : list of str, length J
        Rotation channel order to write in BVH (e.g. ``"ZYX"``).
    """

    names: list[str]
    parents: np.ndarray
    offsets: np.ndarray
    end_parents: np.ndarray
    end_offsets: np.ndarray
    euler_orders: list[str]

    @property
    def n_joints(self) -> int:
        return len(self.names)

    @property
    def point_names(self) -> list[str]:
        """Names of every FK point: the joints, then ``"<joint>.end"`` for each End Site."""
        return list(self.names) + [f"{self.names[j]}.end" for j in self.end_parents]

    def children(self, j: int) -> list[int]:
        return [int(c) for c in np.flatnonzero(self.parents == j)]

    def point_index(self, name: str) -> int | None:
        """Index of a point by name; ``"X.end"`` is X's End Site or, lacking one, where X's
        first child starts. Case-insensitive; returns None when absent."""
        lower = [n.lower() for n in self.names]
        key = name.lower()
        if key.endswith(".end"):
            base = key[:-4]
            if base not in lower:
                return None
            j = lower.index(base)
            ends = np.flatnonzero(self.end_parents == j)
            if len(ends):
                return self.n_joints + int(ends[0])
            kids = self.children(j)
            return kids[0] if kids else None
        return lower.index(key) if key in lower else None


@dataclass
class Motion:
    """One motion clip.

    Attributes
    ----------
    id : str
        Unique within a library (file stem, with the sub-folder when stems clash).
    source : str
        The file it came from (for an ASF/AMC pair, the AMC).
    format : {"amc", "bvh", "synthetic"}
    fps : float
    skeleton : Skeleton
    root_positions : array, shape (F, 3)
        World position of the root joint, metres.
    rotations : array, shape (F, J, 4)
        Local joint rotations, unit quaternions relative to the parent.
    translations : array, shape (F, J, 3), optional
        Per-frame local joint offsets, for rigs whose joints carry position channels;
        None means ``skeleton.offsets`` on every frame.
    rig : str
        Name of the rig profile that maps it to the 12-joint body.
    body_points : array of int, shape (12,)
        Index into the FK points (joints, then End Sites) of each body joint.
    driving : array of bool, shape (J,)
        Joints whose rotation moves some body joint (weight 1 in eq. 1).
    description : str
    """

    id: str
    source: str
    format: str
    fps: float
    skeleton: Skeleton
    root_positions: np.ndarray
    rotations: np.ndarray
    translations: np.ndarray | None = None
    rig: str = ""
    body_points: np.ndarray = field(default_factory=lambda: np.zeros(N_JOINTS, np.intp))
    driving: np.ndarray | None = None
    description: str = ""
    _points: np.ndarray | None = field(default=None, repr=False)

    @property
    def n_frames(self) -> int:
        return int(self.rotations.shape[0])

    @property
    def duration(self) -> float:
        return self.n_frames / self.fps

    @property
    def points(self) -> np.ndarray:
        """World positions of every FK point (joints, then End Sites), shape (F, P, 3),
        float32, computed once."""
        if self._points is None:
            self._points = forward_kinematics(
                self.skeleton, self.root_positions, self.rotations, self.translations
            ).astype(np.float32)
        return self._points

    @property
    def body(self) -> np.ndarray:
        """The 12-joint body on every frame, shape (F, 12, 3), metres, Y up."""
        return self.points[:, self.body_points, :]

    def slice(self, start: int, stop: int) -> "Motion":
        """Frames ``start .. stop-1`` as a new Motion (arrays copied)."""
        sl = slice(max(0, start), min(self.n_frames, stop))
        return Motion(
            id=self.id, source=self.source, format=self.format, fps=self.fps,
            skeleton=self.skeleton, root_positions=self.root_positions[sl].copy(),
            rotations=self.rotations[sl].copy(),
            translations=None if self.translations is None else self.translations[sl].copy(),
            rig=self.rig, body_points=self.body_points, driving=self.driving,
            description=self.description,
        )


def forward_kinematics(
    skeleton: Skeleton,
    root_positions: np.ndarray,
    rotations: np.ndarray,
    translations: np.ndarray | None = None,
) -> np.ndarray:
    """World positions of all joints and End Sites.

    Global rotations are composed as quaternions and offsets rotated by them, a level of
    the hierarchy at a time, on one (F,) array per component: no per-frame 3×3 matrix
    products (numpy's stacked ``matmul`` on 3×3 matrices was 7× slower here).

    Parameters
    ----------
    skeleton : Skeleton
    root_positions : array, shape (F, 3)
    rotations : array, shape (F, J, 4)
    translations : array, shape (F, J, 3), optional
        Per-frame local offsets replacing ``skeleton.offsets``.

    Returns
    -------
    array, shape (F, J + E, 3)
    """
    n_frames = rotations.shape[0]
    n = skeleton.n_joints
    local = np.ascontiguousarray(np.asarray(rotations, dtype=np.float64).transpose(2, 1, 0))
    glob = np.empty_like(local)  # (4, J, F)
    pos = np.empty((3, n + len(skeleton.end_parents), n_frames))
    glob[:, 0] = local[:, 0]
    pos[:, 0] = np.asarray(root_positions, dtype=np.float64).T
    for joints in _levels(skeleton.parents):
        parents = skeleton.parents[joints]
        pw, px, py, pz = parent = glob[:, parents]
        lw, lx, ly, lz = local[:, joints]
        glob[0, joints] = pw * lw - px * lx - py * ly - pz * lz
        glob[1, joints] = pw * lx + px * lw + py * lz - pz * ly
        glob[2, joints] = pw * ly - px * lz + py * lw + pz * lx
        glob[3, joints] = pw * lz + px * ly - py * lx + pz * lw
        off = (skeleton.offsets[joints].T[:, :, None] if translations is None
               else np.asarray(translations[:, joints], dtype=np.float64).transpose(2, 1, 0))
        pos[:, joints] = pos[:, parents] + _rotate(parent, off)
    ends = skeleton.end_parents
    if len(ends):
        pos[:, n:] = pos[:, ends] + _rotate(glob[:, ends], skeleton.end_offsets.T[:, :, None])
    return np.ascontiguousarray(pos.transpose(2, 1, 0))


def _levels(parents: np.ndarray) -> list[np.ndarray]:
    """Joints (not the root) grouped by depth in the hierarchy, shallowest first."""
    depth = np.zeros(len(parents), dtype=np.intp)
    for j in range(1, len(parents)):
        depth[j] = depth[parents[j]] + 1
    return [np.flatnonzero(depth == d) for d in range(1, int(depth.max(initial=0)) + 1)]


def _rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Vectors ``v`` (3, K, F or 1) rotated by unit quaternions ``q`` (4, K, F):
    ``v + w·t + u × t`` with ``t = 2 u × v``."""
    w, x, y, z = q
    vx, vy, vz = v
    tx, ty, tz = 2 * (y * vz - z * vy), 2 * (z * vx - x * vz), 2 * (x * vy - y * vx)
    return np.stack([vx + w * tx + (y * tz - z * ty),
                     vy + w * ty + (z * tx - x * tz),
                     vz + w * tz + (x * ty - y * tx)])


def motion_to_arrays(m: Motion) -> dict[str, np.ndarray]:
    """Everything needed to rebuild a motion without its source file (for the cache)."""
    sk = m.skeleton
    out = {
        "names": np.array(sk.names), "parents": sk.parents, "offsets": sk.offsets,
        "end_parents": sk.end_parents, "end_offsets": sk.end_offsets,
        "euler_orders": np.array(sk.euler_orders), "root_positions": m.root_positions,
        "rotations": m.rotations.astype(np.float32), "body_points": m.body_points,
        "driving": m.driving if m.driving is not None else np.ones(sk.n_joints, bool),
        "meta": np.array([m.id, m.source, m.format, m.rig, m.description]),
        "fps": np.array([m.fps]),
    }
    if m.translations is not None:
        out["translations"] = m.translations
    return out


def motion_from_arrays(a: dict) -> Motion:
    """Inverse of :func:`motion_to_arrays`."""
    sk = Skeleton([str(n) for n in a["names"]], a["parents"].astype(np.intp), a["offsets"],
                  a["end_parents"].astype(np.intp), a["end_offsets"].reshape(-1, 3),
                  [str(o) for o in a["euler_orders"]])
    mid, source, fmt, rig, desc = (str(x) for x in a["meta"])
    rot = a["rotations"].astype(np.float64)
    rot /= np.linalg.norm(rot, axis=-1, keepdims=True)
    return Motion(id=mid, source=source, format=fmt, fps=float(a["fps"][0]), skeleton=sk,
                  root_positions=a["root_positions"], rotations=rot,
                  translations=a.get("translations"), rig=rig,
                  body_points=a["body_points"].astype(np.intp), driving=a["driving"].astype(bool),
                  description=desc)
