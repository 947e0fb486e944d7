"""Curve helpers shared by the sketch labeller, the corner finder and the sketch simulator.

One implementation of arc length, evenly spaced resampling and point lookup along a
polyline, so that the labeller and the simulator that tests it measure strokes the same
way. All points are 2D, shape (n, 2); lengths are in the points' units.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

__all__ = ["angle_between_deg", "arc_length", "distance", "distinct_rows", "evenly_spaced", "joined_lengths",
           "lengths_and_resampled", "nearest_on_polyline", "nearest_on_polyline_many",
           "nearest_on_polylines", "norm", "norms", "offsets", "point_at", "points_at",
           "polyline_length", "resample", "resample_count", "resample_many", "segment_d2",
           "self_crossings", "turning_angle_deg"]


def norms(v: np.ndarray) -> np.ndarray:
    """Lengths of 2D vectors, shape (..., 2) -> (...)."""
    x, y = v[..., 0], v[..., 1]
    return np.sqrt(x * x + y * y)


def norm(v: np.ndarray) -> float:
    """Length of one 2D vector, shape (2,), as a float (as :func:`norms` computes it, on
    Python floats: numpy calls on one vector cost more than the arithmetic)."""
    x, y = np.asarray(v, dtype=np.float64).tolist()
    return math.sqrt(x * x + y * y)


def distance(p: Sequence[float], q: Sequence[float]) -> float:
    """The distance between two points given as Python floats (x, y), as :func:`norms`
    computes it (for points taken out of arrays once, e.g. a stroke's ends, tested many
    times)."""
    dx, dy = p[0] - q[0], p[1] - q[1]
    return math.sqrt(dx * dx + dy * dy)


def angle_between_deg(u: np.ndarray, v: np.ndarray, min_length: float) -> float:
    """How far direction ``v`` turns from ``u`` (2D vectors, shape (2,)), in degrees (0 =
    the same way, 180 = back); 0 if either is shorter than ``min_length``. On Python
    floats: numpy calls on one pair of 2-vectors cost more than the arithmetic."""
    ux, uy = np.asarray(u, dtype=np.float64).tolist()
    vx, vy = np.asarray(v, dtype=np.float64).tolist()
    length_u, length_v = math.sqrt(ux * ux + uy * uy), math.sqrt(vx * vx + vy * vy)
    if length_u < min_length or length_v < min_length:
        return 0.0
    cos = (ux * vx + uy * vy) / (length_u * length_v)
    return math.degrees(math.acos(min(max(cos, -1.0), 1.0)))


def distinct_rows(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct rows of an array, in the order they first come, and which of them each
    row is (``np.unique(rows, axis=0, return_inverse=True)`` up to the order; a dict of
    the rows is far cheaper than its sort for the few dozen points of a drawing).

    Parameters
    ----------
    rows : array, shape (n, k)

    Returns
    -------
    distinct : array, shape (d, k)
    which : array of int, shape (n,)
        ``rows[i] == distinct[which[i]]``.
    """
    index: dict[tuple[float, ...], int] = {}
    which = [index.setdefault(row, len(index)) for row in map(tuple, rows.tolist())]
    return (np.array(list(index), dtype=rows.dtype).reshape(-1, rows.shape[1]),
            np.array(which, dtype=np.intp))


def offsets(counts: Sequence[int] | np.ndarray) -> np.ndarray:
    """Where each of several arrays laid end to end starts: 0, then the running total of
    ``counts`` (the lengths), shape (len(counts),), int."""
    counts = np.asarray(counts, dtype=np.intp)
    return np.concatenate([[0], np.cumsum(counts[:-1])]).astype(np.intp)


def _joined_arc_length(polys: Sequence[np.ndarray]
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Several polylines laid end to end, with each point's arc length along its own
    polyline offset so the polylines never share a value (a gap of 1 before each).

    Returns
    -------
    pts : array, shape (N, 2)
        Every point, the polylines one after another.
    along : array, shape (N,)
        Running arc length; a polyline's own lengths are ``along - along[first]``.
    first, last : int arrays, shape (len(polys),)
        Where each polyline starts and ends in ``pts``.
    """
    counts = np.array([len(p) for p in polys])
    first = offsets(counts)
    last = first + counts - 1
    pts = np.concatenate(polys)
    step = np.empty(len(pts))
    step[1:] = norms(pts[1:] - pts[:-1])
    step[first] = 1.0                      # the gap before each polyline
    return pts, np.cumsum(step), first, last


def segment_d2(px: np.ndarray, py: np.ndarray, ax: np.ndarray, ay: np.ndarray,
               dx: np.ndarray, dy: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Squared distance from points to segments (not their infinite lines), x and y apart.

    Parameters
    ----------
    px, py : arrays
        The points.
    ax, ay, dx, dy : arrays
        The segments' starts and vectors (end - start); all six broadcast together.

    Returns
    -------
    d2, u : arrays, shape of the broadcast
        Squared distances, and where along each segment (0..1) the nearest point is.
    dd : array, shape of ``dx``
        Squared segment lengths (at least 1e-12).
    """
    dd = np.maximum(dx * dx + dy * dy, 1e-12)
    # In place where it can be: the arrays can be large (trunks x points x segments of a
    # cluttered drawing), and there each array alive at once costs more (fresh memory)
    # than its arithmetic.
    rx, ry = px - ax, py - ay
    u = rx * dx
    u += ry * dy
    u /= dd
    np.clip(u, 0.0, 1.0, out=u)
    rx -= u * dx                # the point relative to its nearest on the segment
    ry -= u * dy
    rx *= rx
    ry *= ry
    rx += ry
    return rx, u, dd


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
    if len(points) == 0:
        return np.zeros(0)
    return np.concatenate([[0.0], np.cumsum(norms(points[1:] - points[:-1]))])


def self_crossings(points: np.ndarray) -> np.ndarray:
    """Where a polyline crosses itself: for each crossing of two segments that do not
    share a vertex, the arc lengths of its first and second passage.

    Parameters
    ----------
    points : array, shape (n, 2)

    Returns
    -------
    array, shape (k, 2)
        Arc lengths ``(s_first, s_second)``, ``s_first < s_second``.
    """
    points = np.asarray(points, dtype=np.float64)
    if len(points) < 4:
        return np.zeros((0, 2))
    s = arc_length(points)
    p, r = points[:-1], points[1:] - points[:-1]                         # (n-1, 2)
    qp = p[None, :, :] - p[:, None, :]                                   # q_j - p_i
    rxs = r[:, None, 0] * r[None, :, 1] - r[:, None, 1] * r[None, :, 0]  # r_i x r_j
    ok = np.abs(rxs) > 1e-12
    den = np.where(ok, rxs, 1.0)
    t = (qp[..., 0] * r[None, :, 1] - qp[..., 1] * r[None, :, 0]) / den  # along segment i
    u = (qp[..., 0] * r[:, None, 1] - qp[..., 1] * r[:, None, 0]) / den  # along segment j
    i, j = np.nonzero(ok & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1))
    later = j > i + 1  # each pair once, neighbours (which share a vertex) never
    i, j = i[later], j[later]
    seg = norms(r)
    return np.stack([s[i] + t[i, j] * seg[i], s[j] + u[i, j] * seg[j]], axis=1)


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


def evenly_spaced(total: float, m: int) -> np.ndarray:
    """``np.linspace(0.0, total, m)`` for ``total > 0`` and ``m >= 2``, the same numbers
    (0 .. m - 1 times the step, the last exactly ``total``), shape (m,), without the
    checks that make linspace cost more than the rest of a resampling."""
    t = np.arange(m) * (total / (m - 1))
    t[-1] = total
    return t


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
    return points_at(points, s, evenly_spaced(total, m))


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
    pts, along, first, last = _joined_arc_length(polys)
    total = along[last] - along[first]
    m = np.minimum(np.maximum(np.ceil(total / spacing - 1e-9).astype(np.intp) + 1, 2), max_points)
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
    return points_at(points, s, evenly_spaced(float(s[-1]), n))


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
    ax, ay = points[:-1, 0], points[:-1, 1]
    d2, u, dd = segment_d2(qs[:, 0, None], qs[:, 1, None], ax, ay,
                           points[1:, 0] - ax, points[1:, 1] - ay)            # (k, n-1)
    dist = np.sqrt(d2)
    j = np.argmin(dist, axis=1)
    s = arc_length(points)
    rows = np.arange(len(qs))
    return dist[rows, j], s[j] + u[rows, j] * np.sqrt(dd[j])


def nearest_on_polylines(qs: np.ndarray, polys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`nearest_on_polyline` of several points to several polylines at once.

    Parameters
    ----------
    qs : array, shape (Q, 2)
    polys : array, shape (T, M, 2), M >= 2
        Polylines of one point count (a shorter one padded by repeating its last point:
        a segment of length 0, which is never nearer than the real one before it).

    Returns
    -------
    distances, arc lengths : arrays, shape (T, Q)
        Arc lengths count a segment of length 0 as 1e-6.
    """
    ax, ay = polys[:, None, :-1, 0], polys[:, None, :-1, 1]              # (T, 1, M-1)
    d2, u, dd = segment_d2(qs[None, :, None, 0], qs[None, :, None, 1], ax, ay,
                           polys[:, None, 1:, 0] - ax, polys[:, None, 1:, 1] - ay)
    nearest = d2.argmin(axis=2)                                          # (T, Q)
    t, q = np.arange(len(polys))[:, None], np.arange(len(qs))[None, :]   # (T, 1), (1, Q)
    seg_len = np.sqrt(dd[:, 0])                                          # (T, M-1)
    seg_start = np.zeros((len(polys), seg_len.shape[1] + 1))
    seg_start[:, 1:] = np.cumsum(seg_len, axis=1)                        # (T, M)
    s = seg_start[t, nearest] + u[t, q, nearest] * seg_len[t, nearest]
    return np.sqrt(d2[t, q, nearest]), s


def joined_lengths(polys: list[np.ndarray]) -> np.ndarray:
    """Arc length of each polyline, as :func:`lengths_and_resampled` gives it (the same
    bits: laid end to end on one arc-length axis), without resampling them.

    Parameters
    ----------
    polys : list of arrays, shape (n_i, 2), n_i >= 1

    Returns
    -------
    array, shape (T,)
    """
    _, along, first, last = _joined_arc_length(polys)
    return along[last] - along[first]


def lengths_and_resampled(polys: list[np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Arc length of each polyline and ``n`` points evenly spaced along it (as
    :func:`resample_count`), for many polylines at once.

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
    pts, along, first, last = _joined_arc_length(polys)
    lengths = along[last] - along[first]
    targets = (np.arange(n)[None, :] * (lengths[:, None] / (n - 1))) + along[first][:, None]
    targets[:, -1] = along[last]
    out = np.empty((len(polys), n, 2))
    out[..., 0] = np.interp(targets, along, pts[:, 0])
    out[..., 1] = np.interp(targets, along, pts[:, 1])
    return lengths, out


def turning_angle_deg(points: np.ndarray, signed: bool = False) -> np.ndarray:
    """Turn of the path at each interior vertex, degrees (0 = straight on).

    Parameters
    ----------
    points : array, shape (..., n, 2)
        One polyline, or several of the same point count.
    signed : bool
        Keep the sense of each turn (positive from +x towards +y), so that a loop's turns
        add up to about 360 degrees and a zig-zag's cancel.

    Returns
    -------
    array, shape (..., n - 2)
    """
    d = np.diff(np.asarray(points, dtype=np.float64), axis=-2)
    ang = np.arctan2(d[..., 1], d[..., 0])
    turn = (np.diff(ang, axis=-1) + np.pi) % (2 * np.pi) - np.pi
    return np.degrees(turn if signed else np.abs(turn))
