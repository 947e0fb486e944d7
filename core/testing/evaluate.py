"""Measures used by the quality benchmark and the tests: is a retrieved posture "the same"
as the one sketched?"""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.body import JOINT_INDEX

_PELVIS = JOINT_INDEX["pelvis"]


def yaw_aligned_error(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Mean per-joint distance between 12-joint bodies after centring both on the pelvis and
    turning ``a`` about +Y to best fit ``b`` (closed-form least squares).

    Parameters
    ----------
    a, b : array, shape (..., 12, 3), broadcastable; metres

    Returns
    -------
    array, shape (...), metres
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    a = a - a[..., _PELVIS:_PELVIS + 1, :]
    b = b - b[..., _PELVIS:_PELVIS + 1, :]
    # Rotation about Y by t maps (x, z) to (x cos t + z sin t, -x sin t + z cos t).
    num = np.sum(a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2], axis=-1)
    den = np.sum(a[..., 0] * b[..., 0] + a[..., 2] * b[..., 2], axis=-1)
    t = np.arctan2(num, den)
    c, s = np.cos(t)[..., None], np.sin(t)[..., None]
    ax = a[..., 0] * c + a[..., 2] * s
    az = -a[..., 0] * s + a[..., 2] * c
    rot = np.stack([ax, a[..., 1], az], axis=-1)
    return np.linalg.norm(rot - b, axis=-1).mean(axis=-1)


def same_posture(candidate_body: np.ndarray, target_body: np.ndarray, candidate_motion: str,
                 candidate_frame: int, target_motion: str, target_frame: int, fps: float,
                 tolerance_m: float = 0.15, window_s: float = 0.25) -> bool:
    """The benchmark's success rule: within ``tolerance_m`` mean joint distance (pelvis-
    centred, yaw-aligned), or the same motion within ``window_s``."""
    if candidate_motion == target_motion and abs(candidate_frame - target_frame) <= window_s * fps:
        return True
    return bool(yaw_aligned_error(candidate_body, target_body) <= tolerance_m)
