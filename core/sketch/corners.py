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

import numpy as np

from sketchmo.core.sketch.curves import norm, norms, resample as resample_polyline, segment_d2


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

    # Top-down pass: a run between corners that is not a line hides a corner.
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
    # Collinearity pass: drop a corner whose neighbours are joined by a line.
    k = 1
    while k < len(corners) - 1:
        if _is_line(pts, corners[k - 1], corners[k + 1], line_threshold):
            corners.pop(k)
        else:
            k += 1
    return pts, np.asarray(corners, dtype=np.intp)


def polyline_residuals(points: np.ndarray) -> np.ndarray:
    """Squared-distance residual of each two-segment fit start → points[k] → end.

    Parameters
    ----------
    points : array, shape (n, 2)

    Returns
    -------
    array, shape (n,)
        ``r[k]`` = summed squared distance of points 0..k to the segment p0-pk and of
        points k..n-1 to the segment pk-p_{n-1}; ``inf`` at both ends.
    """
    p = np.asarray(points, dtype=np.float64)
    n = len(p)
    res = np.full(n, np.inf)
    if n < 3:
        return res
    k = np.arange(1, n - 1)
    px, py = p[None, :, 0], p[None, :, 1]                       # (1, n)
    cx, cy = p[k, 0, None], p[k, 1, None]                       # (K, 1) the corners
    # Each point against the one segment it belongs to: points 0..k to p0-pk, the rest to
    # pk-p_{n-1}. To the segment, not the infinite line: a hairpin's return leg lies on
    # the line of its outward leg, but far from the segment.
    on_first = np.arange(n)[None, :] <= k[:, None]              # (K, n)
    ax, ay = np.where(on_first, p[0, 0], cx), np.where(on_first, p[0, 1], cy)
    dx, dy = np.where(on_first, cx, p[-1, 0]) - ax, np.where(on_first, cy, p[-1, 1]) - ay
    d2 = segment_d2(px - ax, py - ay, dx, dy)[0]
    res[k] = d2.sum(axis=1)
    return res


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
    # Python floats: three points are not worth numpy's per-call overhead.
    (ax, ay), (bx, by), (cx, cy) = (np.asarray(q, dtype=np.float64).tolist() for q in (a, b, c))
    return _bend_deg(ax, ay, bx, by, cx, cy)


def _bend_deg(ax: float, ay: float, bx: float, by: float, cx: float, cy: float) -> float:
    """:func:`bend_angle_deg` of three points given as coordinates."""
    ux, uy, vx, vy = bx - ax, by - ay, cx - bx, cy - by
    nu, nv = math.sqrt(ux * ux + uy * uy), math.sqrt(vx * vx + vy * vy)
    if nu < 1e-12 or nv < 1e-12:
        return 0.0
    cos = min(max((ux * vx + uy * vy) / (nu * nv), -1.0), 1.0)
    return math.degrees(math.acos(cos))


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


def _candidate_rows(cands: list[range]) -> np.ndarray:
    """Candidate indices of several polylines as one array, shape (L, K), a row padded
    by repeating its last candidate (which then never is the first of the least)."""
    k_max = max(len(c) for c in cands)
    return np.array([list(c) + [c[-1]] * (k_max - len(c)) for c in cands], dtype=np.intp)


def _best_corners(pad: np.ndarray, last: np.ndarray, k: np.ndarray) -> list[int]:
    """Of each polyline's candidate corners (increasing interior indices), the one of least
    :func:`polyline_residuals` (the first of equal ones): several polylines in one padded
    computation instead of one per polyline.

    Parameters
    ----------
    pad : array, shape (L, N, 2)
        The polylines, each padded to N = its longest by repeating its last point.
    last : array of int, shape (L,)
        Each one's last index (N - 1 for the longest).
    k : array of int, shape (L, K)
        Their candidates (:func:`_candidate_rows`).

    Returns
    -------
    list of int, one per polyline
    """
    n_max = pad.shape[1]
    rows = np.arange(len(pad))[:, None]
    at_k, end = pad[rows, k], pad[rows[:, 0], last]                   # (L, K, 2), (L, 2)
    cx, cy = at_k[..., 0], at_k[..., 1]                              # (L, K)
    sx, sy = pad[:, :1, 0], pad[:, :1, 1]                            # (L, 1)
    ex, ey = end[:, :1], end[:, 1:]
    px, py = pad[:, None, :, 0], pad[:, None, :, 1]                 # (L, 1, N)
    # Points 0..k of a candidate's row take the segment p0-pk, the others pk-p_{n-1}: a
    # row is two runs of one value each, laid down by repeat (np.where with a mask
    # costs three times as much on these shapes; the numbers are the same). All five
    # values a point needs -- its segment's start x, y, its vector x, y and squared
    # length -- in one array, so that one repeat lays them all down.
    runs = np.empty(k.shape + (2,), dtype=np.intp)
    runs[..., 0] = k + 1
    runs[..., 1] = n_max - 1 - k
    seg = np.empty((5,) + k.shape + (2,))                             # (5, L, K, 2)
    seg[0, ..., 0], seg[0, ..., 1] = sx, cx
    seg[1, ..., 0], seg[1, ..., 1] = sy, cy
    seg[2, ..., 0], seg[2, ..., 1] = cx - sx, ex - cx
    seg[3, ..., 0], seg[3, ..., 1] = cy - sy, ey - cy
    np.maximum(seg[2] * seg[2] + seg[3] * seg[3], 1e-12, out=seg[4])
    ax, ay, dx, dy, dd = seg.reshape(5, -1).repeat(runs.ravel(), axis=1).reshape(
        (5,) + k.shape + (n_max,))                                    # each (L, K, N)
    d2 = segment_d2(px - ax, py - ay, dx, dy, dd)[0]
    # The padding (copies of the last point, on the second segment, whose end it is) is
    # exactly 0 from it (u = dd / dd = 1) unless that segment is shorter than 1e-6 px.
    if np.logical_or.reduce(seg[4, ..., 1] <= 1e-12, axis=None):
        d2 *= np.arange(n_max)[None, None, :] <= last[:, None, None]
    # A row's padding repeats its last candidate (the same residual): never the first
    # of the least.
    return k[rows[:, 0], np.add.reduce(d2, axis=2).argmin(axis=1)].tolist()


def find_limb_corners(limbs: list[np.ndarray], *, min_bend_deg: float = 20.0,
                      coarse: int = 32) -> list[int | None]:
    """:func:`find_limb_corner` (method "polyline") of several limbs at once.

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

    Returns
    -------
    list of int or None
        Index into each limb; None if it is straight or has fewer than 3 points.
    """
    out: list[int | None] = [None] * len(limbs)
    todo = [i for i, p in enumerate(limbs) if len(p) >= 3]
    if not todo:
        return out
    polys = [np.asarray(limbs[i], dtype=np.float64) for i in todo]
    n_of = [len(p) for p in polys]
    # The limbs padded once for both passes (each by repeating its last point).
    pad = np.empty((len(polys), max(n_of), 2))
    for i, p in enumerate(polys):
        pad[i, :len(p)] = p
        pad[i, len(p):] = p[-1]
    last = np.array(n_of) - 1
    # First pass: every interior point of a short limb, a strided few of a long one.
    strides = [math.ceil(n / coarse) if n > coarse + 8 else 0 for n in n_of]
    best = _best_corners(pad, last, _candidate_rows(
        [range(st, n - 1, st) if st else range(1, n - 1) for n, st in zip(n_of, strides)]))
    # Second pass, long limbs only: every point within a stride of the coarse best.
    fine = [i for i, st in enumerate(strides) if st]
    if fine:
        near = [range(max(1, best[i] - strides[i]), min(n_of[i] - 1, best[i] + strides[i] + 1))
                for i in fine]
        # The fine limbs' rows, as long as the longest of them (as if padded alone).
        sub = pad[fine, :max(n_of[i] for i in fine)]
        for i, k in zip(fine, _best_corners(sub, last[fine], _candidate_rows(near))):
            best[i] = k
    for i, p, k in zip(todo, polys, best):
        (ax, ay), (bx, by), (cx, cy) = p[[0, k, len(p) - 1]].tolist()
        if _bend_deg(ax, ay, bx, by, cx, cy) >= min_bend_deg:
            out[i] = k
    return out
