"""Orthographic view projection (paper §5.2) and the limb-direction feature (§5.3).

Conventions
-----------
- World: metres, Y up.
- View k (0-based here, ``k = 0 .. n_views-1``; the paper counts from 1) looks from the
  camera direction ``D_k = (sin(2πk/n), 0, cos(2πk/n))`` towards the body. Its 2D frame is
  what that camera sees: ``right = up × D``, ``up = +Y``. No mirroring: a figure facing the
  camera has its right hand on the viewer's left.
- A limb-direction (LD) feature is an array of shape ``(..., 11, 2)`` of unit 2D vectors in
  :data:`sketchmo.core.model.body.LIMBS` order (22 numbers), in a frame whose y axis points up.
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.body import limb_vectors

#: Below this length (in the input's units) a limb's direction is undefined; it gets the
#: direction (0, 0) and a zero weight.
_TINY = 1e-9


def azimuth_direction(azimuth: np.ndarray | float) -> np.ndarray:
    """Camera direction D = (sin a, 0, cos a) at azimuth ``a`` (radians): from the body
    towards the camera, which looks back along -D.

    Returns
    -------
    array, shape (..., 3)
    """
    a = np.asarray(azimuth, dtype=np.float64)
    return np.stack([np.sin(a), np.zeros_like(a), np.cos(a)], axis=-1)


def azimuth_basis(azimuth: np.ndarray | float) -> np.ndarray:
    """Projection matrix of the view at ``azimuth`` (radians): the one view basis that
    the index, the sketch simulator and the renderer share.

    Returns
    -------
    array, shape (..., 3, 2)
        Columns ``right = up x D`` and ``up = +Y``, so ``points @ basis`` gives the 2D
        coordinates (y up, no mirroring) a camera at +D sees.
    """
    d = azimuth_direction(azimuth)
    up = np.array([0.0, 1.0, 0.0])
    right = np.cross(up, d)
    return np.stack([right, np.broadcast_to(up, right.shape)], axis=-1)


def view_bases(n_views: int) -> np.ndarray:
    """Projection matrices of the index's views.

    Returns
    -------
    array, shape (n_views, 3, 2)
        ``points @ bases[k]`` gives the 2D coordinates seen in view k.
    """
    return azimuth_basis(2.0 * np.pi * np.arange(n_views) / n_views)


def project_azimuth(points: np.ndarray, azimuth: float) -> np.ndarray:
    """Orthographic projection at an arbitrary azimuth.

    Parameters
    ----------
    points : array, shape (..., 3)
        Metres, Y up.
    azimuth : float
        Radians.

    Returns
    -------
    array, shape (..., 2)
        y-up 2D coordinates in metres.
    """
    return np.asarray(points, dtype=np.float64) @ azimuth_basis(float(azimuth))


def project_views(points: np.ndarray, n_views: int) -> np.ndarray:
    """Project 3D points orthographically onto every view.

    Parameters
    ----------
    points : array, shape (..., J, 3)
    n_views : int

    Returns
    -------
    array, shape (..., n_views, J, 2)
    """
    points = np.asarray(points, dtype=np.float64)
    bases = view_bases(n_views)
    return np.einsum("...jc,vcd->...vjd", points, bases)


def limb_directions(joints2d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The LD feature of 2D poses (eq. 3) and each limb's projected length.

    Parameters
    ----------
    joints2d : array, shape (..., 12, 2)
        Joint positions in a y-up 2D frame.

    Returns
    -------
    directions : array, shape (..., 11, 2)
        Unit limb directions; (0, 0) for a limb of zero length.
    lengths : array, shape (..., 11)
        Limb lengths in the input's units.
    """
    vec = limb_vectors(joints2d)
    lengths = np.linalg.norm(vec, axis=-1)
    safe = np.where(lengths > _TINY, lengths, 1.0)
    directions = np.where((lengths > _TINY)[..., None], vec / safe[..., None], 0.0)
    return directions, lengths


def posture_features(joints3d: np.ndarray, n_views: int) -> tuple[np.ndarray, np.ndarray]:
    """LD features of 3D postures in every view, with each limb's foreshortening.

    Parameters
    ----------
    joints3d : array, shape (N, 12, 3)
    n_views : int

    Returns
    -------
    directions : array, shape (N, n_views, 11, 2)
    visibility : array, shape (N, n_views, 11)
        Projected limb length over the limb's 3D length (1 = parallel to the image plane,
        0 = pointing at the camera). Later matching weighs limbs by it.
    """
    joints3d = np.asarray(joints3d, dtype=np.float64)
    proj = project_views(joints3d, n_views)
    directions, lengths2d = limb_directions(proj)
    lengths3d = np.linalg.norm(limb_vectors(joints3d), axis=-1)[:, None, :]
    visibility = np.clip(lengths2d / np.maximum(lengths3d, _TINY), 0.0, 1.0)
    return directions, visibility
