"""Curve helpers shared by the sketch labeller, the corner finder and the sketch simulator.

One implementation of arc length, evenly spaced resampling and point lookup along a
polyline, so that the labeller and the simulator that tests it measure strokes the same
way. All points are 2D, shape (n, 2); lengths are in the points' units.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np


def norms(v: np.ndarray) -> np.ndarray:
    """Lengths of 2D vectors, shape (..., 2) -> (...): ``np.linalg.norm(v, axis=-1)``
    without its per-call overhead (the labeller calls it thousands of times a posture)."""
    x, y = v[..., 0], v[..., 1]
    return np.sqrt(x * x + y * y)


def offsets(counts: Sequence[int] | np.ndarray) -> np.ndarray:
    """Where each of several arrays laid end to end starts: 0, then the running total of
    ``counts`` (the lengths), shape (len(counts),), int."""
    counts = np.asarray(counts, dtype=np.intp)
    return np.concatenate([[0], np.cumsum(counts[:-1])]).astype(np.intp)


def segment_d2(rx: np.ndarray, ry: np.ndarray, dx: np.ndarray, dy: np.ndarray,
               dd: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Squared distance from points to segments (not their infinite lines), x and y apart.

    Parameters
    ----------
    rx, ry : arrays, shape (...)
        The points relative to the segments' starts, at the full broadcast shape
        (overwritten: the work is done in place, as numpy temporaries and reductions over
        a last axis of 2 cost more than the arithmetic).
    dx, dy : arrays broadcastable to (...)
        The segments (end - start).
    dd : array, optional
        ``max(dx * dx + dy * dy, 1e-12)`` if the caller has it (computed on fewer
        segments than ``dx`` repeats them: the same numbers).

    Returns
    -------
    d2, u : arrays, shape (...)
        Squared distances, and where along each segment (0..1) the nearest point is.
    dd : array
        Squared segment lengths (at least 1e-12), the shape of ``dx``.
    """
    if dd is None:
        dd = np.maximum(dx * dx + dy * dy, 1e-12)
    u = rx * dx
    u += ry * dy
    u /= dd
    np.maximum(u, 0.0, out=u)       # clip to the segment (np.clip's own overhead is more)
    np.minimum(u, 1.0, out=u)
    rx -= u * dx
    ry -= u * dy
    rx *= rx
    ry *= ry
    rx += ry
    return rx, u, dd


def norm(v: np.ndarray) -> float:
    """Length of one 2D vector, shape (2,), as a float."""
    x, y = float(v[0]), float(v[1])
    return math.sqrt(x * x + y * y)


def linspace_to(stop: float, num: int) -> np.ndarray:
    """``np.linspace(0.0, stop, num)`` (the same numbers) for ``num >= 2``, without its
    per-call overhead."""
    out = np.arange(num) * (stop / (num - 1))
    out[-1] = stop
    return out


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length along a polyline.

    Parameters
    ----------
    points : array, shape (n, 2)

    Returns
    -------
    array, shape (n,)
        0 at the first point, the total length at the last (empty for n = 0).
    """
    points = np.asarray(points, dtype=np.float64)
    out = np.zeros(len(points))
    if len(points) > 1:
        np.add.accumulate(norms(points[1:] - points[:-1]), out=out[1:])
    return out


def polyline_length(points: np.ndarray) -> float:
    """Arc length of a polyline, shape (n, 2), n >= 1."""
    return float(norms(points[1:] - points[:-1]).sum())


def points_at(points: np.ndarray, s: np.ndarray, targets: np.ndarray | float) -> np.ndarray:
    """Points of a polyline at given arc lengths (linear between vertices, clamped).

    Parameters
    ----------
    points : array, shape (n, 2)
    s : array, shape (n,)
        Its cumulative arc length (:func:`arc_length`).
    targets : float or array, shape (m,)

    Returns
    -------
    array, shape (2,) for a scalar target, (m, 2) otherwise
    """
    t = np.asarray(targets, dtype=np.float64)
    out = np.empty(t.shape + (2,))
    out[..., 0] = np.interp(t, s, points[:, 0])
    out[..., 1] = np.interp(t, s, points[:, 1])
    return out


def point_at(points: np.ndarray, s: np.ndarray, target: float) -> np.ndarray:
    """The point at arc length ``target``, shape (2,) (see :func:`points_at`)."""
    return points_at(points, s, float(target))


def resample(points: np.ndarray, spacing: float, max_points: int | None = None) -> np.ndarray:
    """Resample a polyline at equal arc-length spacing, both ends kept.

    Parameters
    ----------
    points : array, shape (n, 2)
    spacing : float
        Wanted distance between neighbours (rounded so that the gaps are equal).
    max_points : int, optional
        At most this many points (the spacing grows instead).

    Returns
    -------
    array, shape (m, 2), m >= 2 (a copy of the input for n < 2)
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 2:
        return points.copy()
    s = arc_length(points)
    total = float(s[-1])
    if total <= 0 or spacing <= 0:
        return points[[0, -1]].copy()
    m = max(int(np.ceil(total / spacing - 1e-9)) + 1, 2)
    if max_points is not None:
        m = min(m, max(int(max_points), 2))
    return points_at(points, s, linspace_to(total, m))


def resample_many(polys: Sequence[np.ndarray], spacing: float, max_points: int
                  ) -> tuple[list[np.ndarray], np.ndarray]:
    """:func:`resample` of many polylines at once, each from its first point to its last
    exactly, and the arc length of each result.

    The polylines are laid end to end on one arc-length axis, each starting one unit
    after the previous ends (as in :func:`lengths_and_resampled`), so that one cumulative
    sum and one interpolation per coordinate serve all of them (equal to resampling each
    alone to ~1e-11 px).

    Parameters
    ----------
    polys : sequence of arrays, shape (n_i, 2), n_i >= 2, of positive length
    spacing : float, > 0
    max_points : int, >= 2

    Returns
    -------
    resampled : list of arrays, shape (m_i, 2), 2 <= m_i <= max_points
    lengths : array, shape (len(polys),)
    """
    counts = np.array([len(p) for p in polys])
    first = offsets(counts)
    last = first + counts - 1
    pts = np.concatenate(polys)
    step = np.empty(len(pts))
    step[1:] = norms(pts[1:] - pts[:-1])
    step[first] = 1.0                      # the gap before each polyline
    along = np.cumsum(step)
    total = along[last] - along[first]
    m = np.clip(np.ceil(total / spacing - 1e-9).astype(np.intp) + 1, 2, max_points)
    out_first = offsets(m)
    out_last = out_first + m - 1
    owner = np.repeat(np.arange(len(polys)), m)          # the polyline of each new point
    k = np.arange(len(owner)) - out_first[owner]         # and its index along it
    targets = along[first][owner] + k * (total / (m - 1))[owner]
    targets[out_last] = along[last]
    out = np.empty((len(targets), 2))
    out[:, 0] = np.interp(targets, along, pts[:, 0])
    out[:, 1] = np.interp(targets, along, pts[:, 1])
    out[out_first], out[out_last] = pts[first], pts[last]
    gaps = norms(out[1:] - out[:-1])                     # gaps[j]: out[j] -> out[j + 1]
    lengths = np.array([gaps[a:b].sum() for a, b in zip(out_first.tolist(), out_last.tolist())])
    return np.split(out, out_first[1:]), lengths


def resample_count(points: np.ndarray, n: int) -> np.ndarray:
    """``n`` points evenly spaced by arc length along a polyline, both ends kept.

    Parameters
    ----------
    points : array, shape (m, 2), m >= 1
    n : int, >= 2

    Returns
    -------
    array, shape (n, 2)
    """
    points = np.asarray(points, dtype=np.float64)
    s = arc_length(points)
    if len(points) < 2 or s[-1] <= 0:
        return np.repeat(points[:1], n, axis=0)
    return points_at(points, s, linspace_to(float(s[-1]), n))


def resample_count_both_ways(points: np.ndarray, n: int) -> np.ndarray:
    """:func:`resample_count` (``points`` of shape (m, 2), m >= 1; ``n`` >= 2) of a
    polyline and of it reversed, as one array of shape (2, n, 2): ``[0]`` along
    ``points``, ``[1]`` along ``points[::-1]``. The same numbers, from one set of segment
    lengths (the reversed polyline's are the same, reversed)."""
    points = np.asarray(points, dtype=np.float64)
    out = np.empty((2, n, 2))
    if len(points) < 2:
        out[:] = points[:1]
        return out
    step = norms(points[1:] - points[:-1])
    s = np.zeros((2, len(points)))
    np.add.accumulate(step, out=s[0, 1:])
    np.add.accumulate(step[::-1], out=s[1, 1:])
    if s[0, -1] <= 0:
        out[0], out[1] = points[0], points[-1]
        return out
    # linspace_to of both totals at once (the same numbers).
    targets = np.arange(n)[None, :] * (s[:, -1:] / (n - 1))
    targets[:, -1] = s[:, -1]
    for o, pts in ((0, points), (1, points[::-1])):
        out[o, :, 0] = np.interp(targets[o], s[o], pts[:, 0])
        out[o, :, 1] = np.interp(targets[o], s[o], pts[:, 1])
    return out


def nearest_on_polyline(q: np.ndarray, points: np.ndarray) -> tuple[float, float]:
    """Distance from a point to a polyline and the arc length of the nearest point on it.

    Parameters
    ----------
    q : array, shape (2,)
    points : array, shape (n, 2), n >= 1

    Returns
    -------
    (distance, arc length)
    """
    d, s = nearest_on_polyline_many(np.asarray(q, float)[None, :], points)
    return float(d[0]), float(s[0])


def nearest_on_polyline_many(qs: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`nearest_on_polyline` for several points at once.

    Parameters
    ----------
    qs : array, shape (k, 2)
    points : array, shape (n, 2), n >= 1

    Returns
    -------
    distances, arc lengths : arrays, shape (k,)
    """
    qs = np.asarray(qs, dtype=np.float64).reshape(-1, 2)
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 2:
        return norms(qs - points[:1]), np.zeros(len(qs))
    # x and y apart: numpy reductions over a last axis of 2 cost more than the arithmetic.
    ax, ay = points[:-1, 0], points[:-1, 1]
    dx, dy = points[1:, 0] - ax, points[1:, 1] - ay
    dd = np.maximum(dx * dx + dy * dy, 1e-12)
    rx, ry = qs[:, 0, None] - ax[None], qs[:, 1, None] - ay[None]
    u = np.clip((rx * dx + ry * dy) / dd, 0.0, 1.0)
    ex, ey = rx - u * dx, ry - u * dy
    dist = np.sqrt(ex * ex + ey * ey)
    j = np.argmin(dist, axis=1)
    s = arc_length(points)
    rows = np.arange(len(qs))
    return dist[rows, j], s[j] + u[rows, j] * np.sqrt(dd[j])


def polyline_lengths(polys: list[np.ndarray]) -> np.ndarray:
    """Arc length of each of many polylines (each (n_i, 2), n_i >= 1), shape (T,), in one
    pass over them laid end to end."""
    counts = np.array([len(p) for p in polys])
    first = np.zeros(len(polys), dtype=np.intp)
    np.add.accumulate(counts[:-1], out=first[1:])
    pts = np.concatenate(polys)
    step = np.empty(len(pts))
    step[0] = 0.0
    step[1:] = norms(pts[1:] - pts[:-1])
    step[first] = 0.0                      # the jump from one polyline to the next
    return np.add.reduceat(step, first)


def lengths_and_resampled(polys: list[np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of each polyline and ``n`` points evenly spaced along it (as
    :func:`resample_count`), for many polylines in one pass.

    The polylines are laid end to end, one unit apart, on one arc-length axis, so that one
    cumulative sum and one interpolation per coordinate serve all of them (equal to the
    per-polyline computation to ~1e-11 px).

    Parameters
    ----------
    polys : list of arrays, shape (n_i, 2), n_i >= 1
    n : int, >= 2

    Returns
    -------
    lengths : array, shape (T,)
    resampled : array, shape (T, n, 2)
    """
    counts = np.array([len(p) for p in polys])
    first = np.concatenate([[0], np.add.accumulate(counts)[:-1]])
    last = first + counts - 1
    pts = np.concatenate(polys)
    step = np.empty(len(pts))
    step[1:] = norms(pts[1:] - pts[:-1])
    step[first] = 1.0                      # the gap before each polyline
    along = np.add.accumulate(step)
    lengths = along[last] - along[first]
    targets = (np.arange(n)[None, :] * (lengths[:, None] / (n - 1))) + along[first][:, None]
    targets[:, -1] = along[last]
    out = np.empty((len(polys), n, 2))
    out[..., 0] = np.interp(targets, along, pts[:, 0])
    out[..., 1] = np.interp(targets, along, pts[:, 1])
    return lengths, out


def turning_angle_deg(points: np.ndarray) -> np.ndarray:
    """Turn of the path at each interior vertex, degrees (0 = straight on).

    Parameters
    ----------
    points : array, shape (..., n, 2)
        One polyline, or several of the same point count.

    Returns
    -------
    array, shape (..., n - 2)
    """
    d = np.diff(np.asarray(points, dtype=np.float64), axis=-2)
    ang = np.arctan2(d[..., 1], d[..., 0])
    turn = np.diff(ang, axis=-1)
    return np.degrees(np.abs((turn + np.pi) % (2 * np.pi) - np.pi))
