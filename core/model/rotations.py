"""Rotation helpers, vectorised over any leading axes.

scipy's ``Rotation`` does the conversions where speed does not matter (matrix to Euler
angles with its gimbal-lock handling, slerp). Euler angles to matrices, matrices to
quaternions and quaternions to matrices stay written out: they run on every rotation of
every frame at import and in forward kinematics, where ``Rotation`` measured 4x, 2x and
1.5x slower (124,000 rotations: 74 vs 294 ms, 50 vs 94 ms, 20 vs 31 ms).

Conventions: quaternions are ``(w, x, y, z)``, unit, arrays of shape ``(..., 4)``; rotation
matrices act on column vectors, shape ``(..., 3, 3)``; angles in radians unless a name says
``deg``. An Euler order string lists axes in the order their matrices are multiplied left
to right, e.g. ``"ZYX"`` means ``R = Rz @ Ry @ Rx`` (the BVH reading of its channel list):
scipy's *intrinsic* (upper-case) sequence of the same letters.
"""
from __future__ import annotations

import warnings

import numpy as np

_AXES = {"X": 0, "Y": 1, "Z": 2}


def axis_rotation(axis: str, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices about one principal axis.

    Parameters
    ----------
    axis : {"X", "Y", "Z"}
    angle : array, shape (...)

    Returns
    -------
    array, shape (..., 3, 3)
    """
    angle = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros(angle.shape + (3, 3))
    i = _AXES[axis.upper()]
    j, k = (i + 1) % 3, (i + 2) % 3
    out[..., i, i] = 1.0
    out[..., j, j] = c
    out[..., k, k] = c
    out[..., j, k] = -s
    out[..., k, j] = s
    return out


def euler_to_matrix(angles: np.ndarray, order: str) -> np.ndarray:
    """Matrices from Euler angles.

    Parameters
    ----------
    angles : array, shape (..., len(order))
        Angles in radians, column i about axis ``order[i]``.
    order : str
        Axes, multiplied left to right (``"ZYX"`` → ``Rz @ Ry @ Rx``).

    Returns
    -------
    array, shape (..., 3, 3)
    """
    angles = np.asarray(angles, dtype=np.float64)
    out = None
    for i, axis in enumerate(order):
        r = axis_rotation(axis, angles[..., i])
        out = r if out is None else out @ r
    if out is None:
        return np.broadcast_to(np.eye(3), angles.shape[:-1] + (3, 3)).copy()
    return out


def matrix_to_euler(m: np.ndarray, order: str) -> np.ndarray:
    """Inverse of :func:`euler_to_matrix` for three distinct axes (any of the 6 orders).

    Parameters
    ----------
    m : array, shape (..., 3, 3)
    order : str of 3 distinct axes

    Returns
    -------
    array, shape (..., 3), radians; the middle angle in [-π/2, π/2].
    """
    from scipy.spatial.transform import Rotation  # 0.35 s of imports: only where used

    with warnings.catch_warnings():
        # At gimbal lock scipy warns and puts the whole rotation into the first angle (the
        # third is 0), which is what we want; the warning would reach the user as a
        # damaged-file note.
        warnings.simplefilter("ignore", UserWarning)
        return Rotation.from_matrix(np.asarray(m, dtype=np.float64)).as_euler(order.upper())


def matrix_to_quat(m: np.ndarray) -> np.ndarray:
    """Unit quaternions ``(w, x, y, z)`` of rotation matrices, shape (..., 3, 3) → (..., 4),
    with ``w >= 0``."""
    m = np.asarray(m, dtype=np.float64)
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    cand = np.stack([
        1.0 + tr,
        1.0 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2],
        1.0 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2],
        1.0 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2],
    ], axis=-1)
    best = np.argmax(cand, axis=-1)
    q = np.empty(m.shape[:-2] + (4,))
    # Each branch is exact where its diagonal term is largest (numerically stable choice).
    r = np.sqrt(np.maximum(np.take_along_axis(cand, best[..., None], -1)[..., 0], 1e-300))
    s = 0.5 / r
    b0, b1, b2, b3 = (best == 0), (best == 1), (best == 2), (best == 3)
    q[..., 0] = np.select([b0, b1, b2, b3], [
        0.5 * r, (m[..., 2, 1] - m[..., 1, 2]) * s, (m[..., 0, 2] - m[..., 2, 0]) * s,
        (m[..., 1, 0] - m[..., 0, 1]) * s])
    q[..., 1] = np.select([b0, b1, b2, b3], [
        (m[..., 2, 1] - m[..., 1, 2]) * s, 0.5 * r, (m[..., 0, 1] + m[..., 1, 0]) * s,
        (m[..., 0, 2] + m[..., 2, 0]) * s])
    q[..., 2] = np.select([b0, b1, b2, b3], [
        (m[..., 0, 2] - m[..., 2, 0]) * s, (m[..., 0, 1] + m[..., 1, 0]) * s, 0.5 * r,
        (m[..., 1, 2] + m[..., 2, 1]) * s])
    q[..., 3] = np.select([b0, b1, b2, b3], [
        (m[..., 1, 0] - m[..., 0, 1]) * s, (m[..., 0, 2] + m[..., 2, 0]) * s,
        (m[..., 1, 2] + m[..., 2, 1]) * s, 0.5 * r])
    q = np.where(q[..., :1] < 0, -q, q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions, shape (..., 4) → (..., 3, 3)."""
    q = np.asarray(q, dtype=np.float64)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty(q.shape[:-1] + (3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - z * w)
    out[..., 0, 2] = 2 * (x * z + y * w)
    out[..., 1, 0] = 2 * (x * y + z * w)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - x * w)
    out[..., 2, 0] = 2 * (x * z - y * w)
    out[..., 2, 1] = 2 * (y * z + x * w)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` (apply b, then a), broadcasting, shape (..., 4)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ], axis=-1)


def quat_conjugate(q: np.ndarray) -> np.ndarray:
    """Inverse of unit quaternions, shape (..., 4)."""
    q = np.asarray(q, dtype=np.float64)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_slerp(a: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical interpolation from ``a`` (t=0) to ``b`` (t=1), along the short arc.

    Parameters
    ----------
    a, b : array, shape (..., 4)
    t : array, broadcastable to a.shape[:-1]
    """
    from scipy.spatial.transform import Rotation  # 0.35 s of imports: only where used

    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    t = np.asarray(t, dtype=np.float64)
    shape = np.broadcast_shapes(a.shape[:-1], b.shape[:-1], t.shape)
    ra = Rotation.from_quat(np.broadcast_to(a, shape + (4,)), scalar_first=True)
    rb = Rotation.from_quat(np.broadcast_to(b, shape + (4,)), scalar_first=True)
    # a · exp(t · log(a⁻¹ b)): rotvecs take the short arc, as slerp must.
    step = Rotation.from_rotvec((ra.inv() * rb).as_rotvec() * np.broadcast_to(t, shape)[..., None])
    return (ra * step).as_quat(scalar_first=True)


def yaw_quat(angle: np.ndarray) -> np.ndarray:
    """Rotation about +Y by ``angle`` (radians), shape (...) → (..., 4)."""
    angle = np.asarray(angle, dtype=np.float64)
    z = np.zeros_like(angle)
    return np.stack([np.cos(angle / 2), z, np.sin(angle / 2), z], axis=-1)


def heading_angle(q: np.ndarray) -> np.ndarray:
    """Yaw about +Y of rotations: the angle of the rotated +Z axis in the ground plane.

    Parameters
    ----------
    q : array, shape (..., 4)

    Returns
    -------
    array, shape (...), radians, so that ``yaw_quat(heading_angle(q))`` turns +Z the way q does.
    """
    m = quat_to_matrix(q)
    fwd = m[..., :, 2]
    return np.arctan2(fwd[..., 0], fwd[..., 2])
