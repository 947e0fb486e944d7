"""Corner finding on pen strokes: ShortStraw and a single-corner polyline fit.

The sketch labeller needs one thing from a limb stroke: where it bends (the elbow or
knee), if it bends at all. Two finders:

- :func:`shortstraw` -- Wolin, Eoff & Hammond, "ShortStraw: a simple and effective corner
  finder for polylines", SBIM 2008: resample evenly, a point whose "straw" (the chord
  between its W-th neighbours) is short is a corner; then split segments that are not
  lines and merge corners between collinear neighbours.
- :func:`best_single_corner` -- the interior point whose two-segment polyline
  (start → corner → end) fits the stroke best in least squares. Made for limbs, which
  bend once at most.

:func:`find_limb_corner` combines them with the bend-angle threshold the labeller uses.
All points are 2D canvas pixels, shape (n, 2).
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from sketchmo.core.sketch.curves import (angle_between_deg, norm, norms,
                                         resample as resample_polyline, segment_d2)

__all__ = ["bend_angle_deg", "best_single_corner", "fillet_corner", "find_limb_corner",
           "find_limb_corners", "polyline_residuals", "shortstraw", "straight_stretch"]


def _path_length(points: np.ndarray, a: int, b: int) -> float:
    return float(norms(np.diff(points[a:b + 1], axis=0)).sum())


def _is_line(points: np.ndarray, a: int, b: int, threshold: float) -> bool:
    path = _path_length(points, a, b)
    if path <= 0:
        return True
    return norm(points[b] - points[a]) / path > threshold


def shortstraw(points: np.ndarray, window: int = 3, ratio: float = 0.95,
               line_threshold: float = 0.95, resample: bool = True
               ) -> tuple[np.ndarray, np.ndarray]:
    """ShortStraw corners (Wolin et al. 2008).

    Parameters
    ----------
    points : array, shape (n, 2)
    window : int
        Straw half-width W in resampled points (paper: 3).
    ratio : float
        A point is a corner candidate if its straw < ``ratio`` × median straw (paper: 0.95).
    line_threshold : float
        Chord / path length above which a run counts as a line (paper: 0.95).
    resample : bool
        Resample at the paper's spacing (bounding-box diagonal / 40) first.

    Returns
    -------
    resampled : array, shape (m, 2)
        The points the corners index into.
    corners : array of int, shape (c,)
        Indices into ``resampled``, first and last point included, increasing.
    """
    pts = np.asarray(points, dtype=np.float64)
    if resample:
        diag = float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) if len(pts) else 0.0
        pts = resample_polyline(pts, diag / 40.0) if diag > 0 else pts[:1]
    n = len(pts)
    if n < 2 * window + 1:
        return pts, np.array([0, n - 1] if n >= 2 else [0], dtype=np.intp)
    straws = np.full(n, np.inf)
    straws[window:n - window] = norms(pts[2 * window:] - pts[:n - 2 * window])
    t = float(np.median(straws[window:n - window])) * ratio
    corners = [0]
    i = window
    while i < n - window:
        if straws[i] < t:
            j = i
            while j < n - window and straws[j] < t:
                j += 1
            corners.append(i + int(np.argmin(straws[i:j])))
            i = j
        else:
            i += 1
    corners.append(n - 1)
    _split_curved_runs(pts, straws, corners, window, line_threshold)
    _merge_collinear(pts, corners, line_threshold)
    return pts, np.asarray(corners, dtype=np.intp)


def _split_curved_runs(pts: np.ndarray, straws: np.ndarray, corners: list[int], window: int,
                       line_threshold: float) -> None:
    """ShortStraw's top-down pass: a run between corners that is not a line hides a
    corner, at the shortest straw of its middle half (``corners`` grows in place)."""
    k = 1
    while k < len(corners):
        a, b = corners[k - 1], corners[k]
        if b - a > 2 * window and not _is_line(pts, a, b, line_threshold):
            quarter = (b - a) // 4
            lo, hi = a + quarter, b - quarter
            if hi > lo:
                c = lo + int(np.argmin(straws[lo:hi]))
                if np.isfinite(straws[c]) and a < c < b:
                    corners.insert(k, c)
                    continue
        k += 1


def _merge_collinear(pts: np.ndarray, corners: list[int], line_threshold: float) -> None:
    """ShortStraw's collinearity pass: drop a corner whose neighbours are joined by a line
    (``corners`` shrinks in place)."""
    k = 1
    while k < len(corners) - 1:
        if _is_line(pts, corners[k - 1], corners[k + 1], line_threshold):
            corners.pop(k)
        else:
            k += 1


def polyline_residuals(points: np.ndarray, corners: np.ndarray | None = None) -> np.ndarray:
    """Squared-distance residual of each two-segment fit start → points[k] → end.

    Parameters
    ----------
    points : array, shape (n, 2)
    corners : array of int, shape (K,), optional
        The interior indices k to fit (default: all of them).

    Returns
    -------
    array, shape (n,), or (K,) for given ``corners``
        ``r[k]`` = summed squared distance of points 0..k to the segment p0-pk and of
        points k..n-1 to the segment pk-p_{n-1}; ``inf`` at both ends.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if corners is None:
        res = np.full(n, np.inf)
        if n >= 3:
            res[1:-1] = polyline_residuals(p, np.arange(1, n - 1))
        return res
    k = np.asarray(corners, dtype=np.intp)
    px, py = p[None, :, 0], p[None, :, 1]                       # (1, n)
    cx, cy = p[k, 0, None], p[k, 1, None]                       # (K, 1) the corners
    # Each point against the one segment it belongs to: points 0..k to p0-pk, the rest to
    # pk-p_{n-1}. To the segment, not the infinite line: a hairpin's return leg lies on
    # the line of its outward leg, but far from the segment.
    on_first = np.arange(n)[None, :] <= k[:, None]              # (K, n)
    ax, ay = np.where(on_first, p[0, 0], cx), np.where(on_first, p[0, 1], cy)
    dx, dy = np.where(on_first, cx, p[-1, 0]) - ax, np.where(on_first, cy, p[-1, 1]) - ay
    return segment_d2(px, py, ax, ay, dx, dy)[0].sum(axis=1)


def best_single_corner(points: np.ndarray) -> int | None:
    """Index of the interior point whose two-segment polyline fits ``points`` best.

    Parameters
    ----------
    points : array, shape (n, 2)

    Returns
    -------
    int or None
        None if the stroke has fewer than 3 points.
    """
    res = polyline_residuals(points)
    if not np.isfinite(res).any():
        return None
    return int(np.argmin(res))


def bend_angle_deg(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> float:
    """How far the path a → b → c turns at b, in degrees (0 = straight on, 180 = back)."""
    return angle_between_deg(np.asarray(b, dtype=np.float64) - a,
                             np.asarray(c, dtype=np.float64) - b, 1e-12)


def find_limb_corner(points: np.ndarray, *, method: str = "shortstraw", min_bend_deg: float = 20.0,
                     window: int = 3, ratio: float = 0.95) -> int | None:
    """The one corner of a limb stroke (elbow / knee), or None if it is straight.

    Parameters
    ----------
    points : array, shape (n, 2)
        The (evenly resampled) stroke from the trunk end to the hand / foot.
    method : {"shortstraw", "polyline"}
        ``shortstraw``: ShortStraw's interior corners are the candidates and the one whose
        start → corner → end polyline fits best wins. ``polyline``: every interior point
        is a candidate.
    min_bend_deg : float
        The chosen corner must turn start → corner → end by at least this much.
    window, ratio : ShortStraw parameters.

    Returns
    -------
    int or None
        Index into ``points``.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    if n < 3:
        return None
    if method == "polyline":
        return find_limb_corners([p], min_bend_deg=min_bend_deg)[0]
    if method == "shortstraw":
        res = polyline_residuals(p)
        rs, corners = shortstraw(p, window=window, ratio=ratio)
        interior = corners[1:-1]
        if len(interior) == 0:
            return None
        # ShortStraw works on its own coarser resampling, which can put a corner a little
        # beside the sharpest point: refine each within two of its spacings on the input.
        spacing = float(np.linalg.norm(rs[1] - rs[0])) if len(rs) > 1 else 0.0
        d2 = ((p[None, :, :] - rs[interior][:, None, :]) ** 2).sum(axis=-1)
        near = d2 <= (2.0 * spacing) ** 2 + 1e-9
        near[np.arange(len(interior)), np.argmin(d2, axis=1)] = True
        near[:, [0, -1]] = False
        if not near.any():
            return None
        local = np.where(near, res[None, :], np.inf)
        best = np.argmin(local, axis=1)
        k = int(best[np.argmin(local[np.arange(len(interior)), best])])
    else:
        raise ValueError(f"unknown corner method {method!r} (shortstraw or polyline)")
    if bend_angle_deg(p[0], p[k], p[-1]) < min_bend_deg:
        return None
    return k


def _best_corner(points: np.ndarray, coarse: int, first: int = 1) -> int:
    """The interior index (``first`` or later) of least :func:`polyline_residuals` (the
    first of equal ones) of a polyline of at least 3 points; one of more than
    ``coarse + 8`` points is searched on every ``ceil(n / coarse)``-th point first, then
    on every point within that stride of the best."""
    n = len(points)
    first = min(max(first, 1), n - 2)
    if n <= coarse + 8:
        candidates = np.arange(first, n - 1)
    else:
        stride = math.ceil(n / coarse)
        candidates = np.arange(max(stride, first), n - 1, stride)
        if len(candidates) == 0:
            candidates = np.array([first])
        best = int(candidates[polyline_residuals(points, candidates).argmin()])
        candidates = np.arange(max(first, best - stride), min(n - 1, best + stride + 1))
    return int(candidates[polyline_residuals(points, candidates).argmin()])


def find_limb_corners(limbs: list[np.ndarray], *, min_bend_deg: float = 20.0,
                      coarse: int = 32, root_gap: float | Sequence[float] = 0.0,
                      end_gap: float | Sequence[float] = 0.0) -> list[int | None]:
    """:func:`find_limb_corner` (method "polyline") of several limbs.

    Parameters
    ----------
    limbs : list of arrays, shape (n_i, 2)
        Each from the trunk end to the hand / foot.
    min_bend_deg : float
        The chosen corner must turn start -> corner -> end by at least this much.
    coarse : int
        A limb of more than ``coarse + 8`` points is searched on about ``coarse`` evenly
        spaced candidates first, then on every point within a stride of the best: the
        same answer for a single-bend stroke at a fraction of the cost.
    root_gap : float, or sequence of float (one per limb)
        No corner is looked for within this fraction of a limb's points (of its length:
        limbs are evenly resampled) from its trunk end: a turn there is where a merged
        stroke, sampled too rarely to keep its apex, turned from the one limb into the
        other (a stub of the other limb's start left by the cut at the trunk).
    end_gap : float, or sequence of float (one per limb)
        This fraction of a limb's points at its far end is left out of the fit and of the
        bend: a hand's tremor as the pen lifts leaves a hook there, which the fit would
        take for the forearm (and the bend to it for the elbow's).

    Returns
    -------
    list of int or None
        Index into each limb; None if it is straight or has fewer than 3 points.
    """
    root_gaps = [root_gap] * len(limbs) if np.isscalar(root_gap) else list(root_gap)
    end_gaps = [end_gap] * len(limbs) if np.isscalar(end_gap) else list(end_gap)
    out: list[int | None] = []
    for limb, at_root, at_end in zip(limbs, root_gaps, end_gaps):
        p = np.asarray(limb, dtype=np.float64)
        first = math.ceil(at_root * (len(p) - 1))
        fitted = p[:max(len(p) - math.ceil(at_end * (len(p) - 1)), 3)]
        k = _best_corner(fitted, coarse, first) if len(p) >= 3 else None
        out.append(k if k is not None
                   and bend_angle_deg(fitted[0], fitted[k], fitted[-1]) >= min_bend_deg
                   else None)
    return out


def _fit_line(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Total-least-squares line of points, shape (m, 2), m >= 2: (centroid (2,), unit
    direction (2,), rms distance of the points from it)."""
    centre = points.sum(axis=0) / len(points)        # the mean, without its overhead
    dx, dy = points[:, 0] - centre[0], points[:, 1] - centre[1]
    # The principal axis of the 2 x 2 scatter matrix, in closed form.
    angle = 0.5 * math.atan2(2.0 * float(dx @ dy), float(dx @ dx) - float(dy @ dy))
    direction = np.array([math.cos(angle), math.sin(angle)])
    off = dx * direction[1] - dy * direction[0]
    return centre, direction, math.sqrt(float(off @ off) / len(points))


def straight_stretch(side: np.ndarray, tolerance_sd: float, min_tolerance: float
                     ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """The line of a limb's straight stretch, grown from its far end towards its corner.

    The far half of ``side`` is taken as straight; the stretch then runs on towards the
    corner while the points stay within ``tolerance_sd`` times the far half's rms
    distance from its line (at least ``min_tolerance`` px): where a rounded corner (a
    fillet) starts to leave the line, the stretch ends. Its line is fitted again on the
    whole stretch.

    Parameters
    ----------
    side : array, shape (m, 2), m >= 2
        From the far end (hand, foot, shoulder, hip) to the corner.
    tolerance_sd, min_tolerance : float
        ``fillet_tolerance_sd``, ``fillet_min_tolerance_px`` of config/default.toml.

    Returns
    -------
    centre, direction : arrays, shape (2,)
        A point of the line and its unit direction (pointing from the far end on).
    rms : float
        The far half's rms distance from its line (the hand's wobble).
    leaves : array, shape (2,)
        The stretch's last point: where the stroke leaves the line (a fillet's start; the
        corner itself for a sharp one).
    """
    m = len(side)
    seed = max(2, (m + 1) // 2)
    centre, direction, rms = _fit_line(side[:seed])
    spread = side - centre
    off = np.abs(spread[:, 0] * direction[1] - spread[:, 1] * direction[0])
    beyond = np.flatnonzero(off[seed:] > max(tolerance_sd * rms, min_tolerance))
    end = seed + (int(beyond[0]) if len(beyond) else m - seed)
    if end > seed:
        centre, direction, _ = _fit_line(side[:end])
    if float((side[-1] - side[0]) @ direction) < 0.0:
        direction = -direction
    return centre, direction, rms, side[end - 1]


def _fillet_reach(turn_deg: float) -> float:
    """How far a circular fillet's corner lies beyond the fillet's middle, in multiples of
    the distance from that middle to where the fillet leaves a line, for a path turning
    ``turn_deg``: r (1 / cos(turn / 2) - 1) against 2 r sin(turn / 4); at most 3."""
    half = math.radians(turn_deg) / 2.0
    return min((1.0 / max(math.cos(half), 1e-9) - 1.0) / max(2.0 * math.sin(half / 2.0), 1e-9),
               3.0)


def fillet_corner(points: np.ndarray, k: int, on_curve: np.ndarray | None = None, *,
                  min_bend_deg: float = 15.0, max_shift: float, max_wobble: float,
                  slack: float, tolerance_sd: float, min_tolerance: float
                  ) -> np.ndarray | None:
    """Where a limb bent at ``points[k]`` meant its corner: where the lines of its two
    straight stretches meet, seen from the corner on the curve.

    A corner drawn round (a fillet of any radius; 0 = a sharp corner, whose lines meet at
    the drawn vertex) is cut: the meant corner lies off the curve, outwards along the
    corner's bisector, where the upper arm's and the forearm's lines cross
    (:func:`straight_stretch` on each side of ``k``). Only that outward move is taken
    (along the limb, the lines' crossing is ill-defined for a slight bend), at most

    - ``slack`` times as far as a circular fillet puts it that reaches from the corner on
      the curve to where the stroke leaves the farther line (:func:`_fillet_reach`; 0 for
      a sharp corner, whose stretches run up to it),
    - ``max_shift`` times the shorter side's chord times sin(bend / 2) (two rounds of
      corner cutting at a quarter pass the corner at a quarter of that, sides equal).

    Parameters
    ----------
    points : array, shape (n, 2)
        The evenly resampled limb, trunk end first.
    k : int
        Its corner on the curve (:func:`find_limb_corner`), 0 < k < n - 1.
    on_curve : array, shape (2,), optional
        The corner as drawn (default ``points[k]``; e.g. the pen's own sample there).
    min_bend_deg : float
        Lines turning less than this are near-parallel: no meeting point.
    max_shift, slack : float
    max_wobble : float
        Sides farther from straight than this (rms distance from their line, in limb
        chords: a tremor) give no lines to trust.
    tolerance_sd, min_tolerance : float
        Of each side's straight stretch (:func:`straight_stretch`).

    The ``[sketch]`` settings ``fillet_*`` of config/default.toml give them.

    Returns
    -------
    array, shape (2,), or None
        None when the lines are not straight or do not meet ahead of the curve (use the
        on-curve corner).
    """
    p = np.asarray(points, dtype=np.float64)
    if not 0 < k < len(p) - 1:
        return None
    corner = p[k] if on_curve is None else np.asarray(on_curve, dtype=np.float64)
    first, second = p[:k + 1], p[k:][::-1]
    c1, d1, rms1, leaves1 = straight_stretch(first, tolerance_sd, min_tolerance)
    c2, d2, rms2, leaves2 = straight_stretch(second, tolerance_sd, min_tolerance)
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    # Both directions point towards the corner: the path turns from d1 into -d2.
    turn = math.degrees(math.acos(min(max(float(d1 @ -d2), -1.0), 1.0)))
    if turn < min_bend_deg or abs(cross) < 1e-9:
        return None
    w = c2 - c1
    meet = c1 + (w[0] * d2[1] - w[1] * d2[0]) / cross * d1
    outward = d1 + d2
    outward /= max(norm(outward), 1e-12)
    chords = norm(first[-1] - first[0]), norm(second[-1] - second[0])
    reach = min(chords)
    if max(rms1, rms2) > max_wobble * sum(chords):
        return None
    fillet = max(norm(leaves1 - corner), norm(leaves2 - corner))
    limit = min(max_shift * reach * math.sin(math.radians(turn) / 2.0),
                slack * _fillet_reach(turn) * fillet)
    shift = float((meet - corner) @ outward)
    if shift <= 0.0:
        return None
    return corner + min(shift, limit) * outward
