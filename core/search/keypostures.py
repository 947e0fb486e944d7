"""Key postures by sequential threshold clustering (paper §5.1, eq. 1).

The first frame opens a cluster and is its centre; each later frame is compared with the
centre of the last cluster, and when the distance exceeds the threshold it opens a new
cluster and becomes its centre. The centres are the key postures.

Distance (eq. 1): ``d(p_i, p_j) = Σ_k w_k ‖log(q_{j,k}⁻¹ q_{i,k})‖²`` over local joint
rotations, ``w_k = 1`` for joints that move the 12-joint body (``Motion.driving``) and 0 for
ankles, toes, wrists, fingers. ``‖log q‖`` is half the rotation angle, so the threshold is
in rad². The root's heading (yaw about +Y) is left out: the views around the vertical axis
already cover it, so turning on the spot is not a new posture; its tilt is kept (a lying
figure differs from a standing one).
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.motion import Motion
from sketchmo.core.model.rotations import heading_angle, quat_multiply, yaw_quat


def clustering_rotations(motion: Motion) -> tuple[np.ndarray, np.ndarray]:
    """The rotations eq. 1 compares: driving joints only, root heading removed.

    Returns
    -------
    rotations : array, shape (F, K, 4)
    joints : array of int, shape (K,)
        Which joints of the motion these are.
    """
    driving = motion.driving if motion.driving is not None else np.ones(
        motion.skeleton.n_joints, bool)
    joints = np.flatnonzero(driving)
    rot = motion.rotations[:, joints].copy()
    if len(joints) and joints[0] == 0:
        yaw = heading_angle(rot[:, 0])
        rot[:, 0] = quat_multiply(yaw_quat(-yaw), rot[:, 0])
    return rot, joints


def posture_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Eq. 1 between rotation sets, broadcasting over leading axes.

    Parameters
    ----------
    a, b : array, shape (..., K, 4)
        Unit quaternions of the weighted joints (weights already applied by selection).

    Returns
    -------
    array, shape (...)
    """
    # The scalar part of b⁻¹·a is the 4-D dot product a·b, so ‖log(b⁻¹a)‖ = arccos|a·b|.
    dot = np.abs(np.sum(np.asarray(a) * np.asarray(b), axis=-1))
    half = np.arccos(np.minimum(dot, 1.0))
    return (half * half).sum(axis=-1)


def threshold_clusters(rotations: np.ndarray, threshold: float, chunk: int = 16) -> np.ndarray:
    """Sequential threshold clustering of a frame sequence.

    Vectorised over frames: from each centre, distances to the following frames are computed
    a chunk at a time and the first one over the threshold becomes the next centre, so the
    Python loop runs once per key posture, not per frame.

    Parameters
    ----------
    rotations : array, shape (F, K, 4)
    threshold : float
        rad² (see module docstring).

    Returns
    -------
    array of int, shape (C,)
        Frame index of every cluster centre, increasing, starting at 0.
    """
    n = rotations.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.intp)
    centres = [0]
    c = 0
    start = 1
    step = chunk
    while start < n:
        stop = min(n, start + step)
        d = posture_distance(rotations[start:stop], rotations[c][None])
        over = np.flatnonzero(d > threshold)
        if len(over):
            c = start + int(over[0])
            centres.append(c)
            start = c + 1
            # Next chunk about twice the last cluster's length: few wasted distances.
            step = max(chunk, 2 * (int(over[0]) + 1))
        else:
            start = stop
            step *= 2
    return np.array(centres, dtype=np.intp)


def key_postures(motion: Motion, threshold: float) -> np.ndarray:
    """Frame indices of a motion's key postures (see :func:`threshold_clusters`)."""
    rot, _ = clustering_rotations(motion)
    return threshold_clusters(rot, threshold)
