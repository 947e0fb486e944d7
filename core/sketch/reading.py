"""Phase 2 of sketch understanding: which strokes are which part of the figure.

A posture is whatever strokes the person drew: any count, any order, any direction. The
reader

1. sets aside closed loops and dots (head candidates);
2. splits the other strokes where they cross each other and where another stroke's end
   touches them (a merged-arms stroke at the trunk, an inverted-V legs stroke at the
   pelvis, a trunk at the arms' starts), giving *pieces*;
3. enumerates readings: a trunk (a run of pieces of one stroke, or two runs of two strokes
   joined end to end), oriented either way, an optional head loop / dot at its top, and
   two arms and two legs, each a run of pieces not in the trunk; everything else is
   ignored;
4. scores each reading by how plausible a stick figure it is -- limb lengths relative to
   the trunk, where the limbs meet the trunk, which way they point -- with priors measured
   on CMU bodies from many views (:mod:`sketchmo.core.sketch.priors_table`), plus costs
   for a missing part and for an ignored piece; keeps the best.

The rule's reading (strokes in the order torso, right arm, left arm, right leg, left leg)
is scored the same way and wins unless an inferred reading beats it by ``rule_margin``:
drawings that follow the rule read exactly as before. Left and right come from the rule's
order; an inferred reading calls the earlier-drawn arm (leg) the right one and marks the
posture left/right-ambiguous: neither which side is the figure's right nor which arm goes
with which leg (both meet the trunk at one point) is in a stick figure, so retrieval
searches every such reading (:func:`sketchmo.core.retrieval.candidates.readings`).

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

import functools
import heapq
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from sketchmo.core.model.body import ARMS, LEGS, STROKES, LimbRole
from sketchmo.core.sketch.settings import SketchSettings
from sketchmo.core.sketch.clean import CleanStroke
from sketchmo.core.sketch.curves import (arc_length, lengths_and_resampled, norms,
                                         points_at, polyline_lengths,
                                         resample_count_both_ways, segment_d2)
from sketchmo.core.sketch.priors_table import PRIORS

#: Points a stroke is cut to when looking for crossings (enough for where, not for shape).
_CROSS_POINTS = 48
#: Segments per chunk of such a stroke (a divisor of _CROSS_POINTS): crossings and closest
#: points are looked for only between chunks whose boxes meet.
_CHUNK = 8
#: Top-scoring limb candidates per role kept when pairing them, and cheapest arm pairs and
#: leg pairs combined per trunk. Measured on the tuning subjects (30 drawings a way): 6 / 8
#: missed the best reading of 1 in 6 "any order" drawings, 14 / 40 about none, no slower
#: (the best reading is found sooner, so fewer trunks are tried).
_TOP_LIMBS = 14
_TOP_PAIRS = 40
#: Trunks whose overlap cost is measured at a time (the search tries about one a drawing).
_MEASURE_BATCH = 8
#: Points along a run tested for lying on the trunk.
_OVERLAP_SAMPLES = 4
#: Points a trunk is cut to for scoring (where limbs meet it, not its shape, matters).
_TRUNK_POINTS = 12
#: A closed loop is a head when its points' distance to its centre varies by less than
#: this fraction (a drawn circle or oval; a merged-arms stroke with the hands together is
#: not one).
_LOOP_RADIUS_SPREAD = 0.3
#: Two strokes join into one trunk only if they turn by less than this at the joint
#: (cos 60 deg): a torso drawn in two strokes bends at the neck, two legs fold back.
_JOIN_MIN_COS = 0.5
#: Strokes passing within this many touch tolerances of each other are cut there.
_NEAR_FACTOR = 1.5
#: Longest run of pieces of one stroke read as one part.
_MAX_RUN = 3


@dataclass
class Piece:
    stroke: int
    order: int
    pts: np.ndarray
    length: float


@dataclass
class Run:
    """Consecutive pieces (or, for a trunk, two runs joined end to end)."""

    pieces: tuple[int, ...]
    mask: int
    pts: np.ndarray
    length: float
    key: tuple[int, int]        # (stroke, first piece order): drawing order
    strokes: tuple[int, ...]


@dataclass
class Blob:
    """A closed loop or a dot: a head candidate."""

    stroke: int
    centre: np.ndarray
    radius: float
    mask: int = 0           # the pieces of a loop (it may also be read as a limb)


@dataclass
class Reading:
    """One way of reading the strokes as a figure.

    ``torso`` runs from the head (a loop's top or a dot when one was drawn) to the pelvis;
    ``limbs`` map a role to its polyline from the trunk end; ``roles`` map a stroke index
    to the parts it was read as.
    """

    kind: str
    cost: float
    torso: np.ndarray | None = None
    torso_strokes: tuple[int, ...] = ()
    head_stroke: int | None = None
    limbs: dict[str, np.ndarray] = field(default_factory=dict)
    limb_strokes: dict[str, tuple[int, ...]] = field(default_factory=dict)
    raws: dict[str, np.ndarray] = field(default_factory=dict)
    #: A trunk of two strokes: how many of ``torso``'s points the first one drew.
    torso_split: int = 0
    #: A rule reading good enough that no other is looked for.
    sure: bool = False
    #: A rule reading with a stroke that fits its part worse than the part missing.
    capped: bool = False

    def roles(self) -> dict[int, list[str]]:
        out: dict[int, list[str]] = {}
        for s in self.torso_strokes:
            out.setdefault(s, []).append("torso")
        if self.head_stroke is not None:
            out.setdefault(self.head_stroke, []).append("head")
        for role, strokes in self.limb_strokes.items():
            for s in strokes:
                out.setdefault(s, []).append(role)
        return out


#: The priors' histograms laid end to end in one array (made once, not on every call).
_PRIOR_NAMES = tuple(PRIORS)
_PRIOR_FLAT = np.concatenate([np.asarray(PRIORS[k]["cost"], dtype=np.float64)
                              for k in _PRIOR_NAMES])


@functools.lru_cache(maxsize=None)
def _prior_tables(names: tuple[str, ...]) -> tuple[np.ndarray, ...]:
    """Per feature of ``names``: lo, hi - lo, bin count (float), last bin, offset of its
    histogram in :data:`_PRIOR_FLAT`; each shape (F, 1)."""
    sizes = [len(PRIORS[k]["cost"]) for k in _PRIOR_NAMES]
    start = dict(zip(_PRIOR_NAMES, np.concatenate([[0], np.cumsum(sizes)[:-1]]).tolist()))
    col = lambda vals, dtype: np.array(vals, dtype=dtype)[:, None]     # noqa: E731
    return (col([PRIORS[k]["lo"] for k in names], np.float64),
            col([PRIORS[k]["hi"] - PRIORS[k]["lo"] for k in names], np.float64),
            col([len(PRIORS[k]["cost"]) for k in names], np.float64),
            col([len(PRIORS[k]["cost"]) - 1 for k in names], np.intp),
            col([start[k] for k in names], np.intp))


def prior_costs(names: tuple[str, ...], x: np.ndarray, cap: float) -> np.ndarray:
    """Measured costs (-log p / p_max) of several features at once, capped.

    Parameters
    ----------
    names : tuple of F feature names of :data:`PRIORS`
    x : array, shape (F, ...)
        ``x[f]``: values of feature ``names[f]``.
    cap : float

    Returns
    -------
    array, shape of ``x``
        Each value as :func:`prior_cost` gives it (one numpy pass for all features: the
        labeller's arrays are small, so the number of numpy calls is what costs).
    """
    lo, span, bins, top, offset = _prior_tables(tuple(names))
    flat = np.asarray(x, float).reshape(len(names), -1)
    idx = ((flat - lo) / span * bins).astype(np.intp)
    np.maximum(idx, 0, out=idx)
    np.minimum(idx, top, out=idx)
    idx += offset
    return np.minimum(_PRIOR_FLAT[idx], cap).reshape(np.shape(x))


def prior_cost(name: str, x: np.ndarray, cap: float) -> np.ndarray:
    """Measured cost (-log p / p_max) of feature ``name`` at values ``x``, capped."""
    x = np.asarray(x, float)
    return prior_costs((name,), x[None], cap)[0]


# -- pieces ----------------------------------------------------------------------------

def find_blobs(strokes: Sequence[CleanStroke], tol: float, closure: float
               ) -> tuple[list[Blob], list[CleanStroke]]:
    """Dots and closed loops (head candidates), and the strokes that are not dots (loops
    included: a folded arm can look like one)."""
    lines = [st for st in strokes if not st.is_dot]
    loop = [False] * len(lines)
    if lines:
        # Closed and round enough, all strokes at once; the radius test only for those.
        counts = [len(st.pts) for st in lines]
        every = np.concatenate([st.pts for st in lines])
        first = np.zeros(len(lines), dtype=np.intp)
        np.add.accumulate(counts[:-1], out=first[1:])
        last = first + np.array(counts) - 1
        gap = norms(every[last] - every[first])
        ext = np.maximum.reduceat(every, first) - np.minimum.reduceat(every, first)
        length = np.array([st.length for st in lines])
        loop = ((gap < np.maximum(closure * length, 0.5 * tol))
                & (ext.min(axis=1) > 0.4 * ext.max(axis=1)) & (length > 2 * tol)).tolist()
    blobs = []
    line_at = iter(zip(lines, loop))
    for st in strokes:
        if st.is_dot:
            blobs.append(Blob(st.index, st.pts[0].copy(), 0.0))
            continue
        _, closed = next(line_at)
        if closed:
            centre = st.pts.mean(axis=0)
            r = norms(st.pts - centre)
            # Round: about as far from its centre all the way (not hand-elbow-neck-...).
            if r.std() < _LOOP_RADIUS_SPREAD * r.mean():
                blobs.append(Blob(st.index, centre, float(r.mean())))
    return blobs, lines


def _crossings(a: np.ndarray, b: np.ndarray, s_a: np.ndarray, s_b: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where polylines ``a[p]`` and ``b[p]`` cross, for P pairs at once.

    Parameters
    ----------
    a, b : arrays, shape (P, A, 2) and (P, B, 2)
        A repeated point (padding) makes a segment of length 0, which crosses nothing.
    s_a, s_b : arrays, shape (P, A) and (P, B)
        Their cumulative arc lengths.

    Returns
    -------
    pair, along_a, along_b : arrays, shape (H,)
        For each crossing: which pair, and its arc length along ``a[pair]`` and ``b[pair]``.
    """
    px, py = a[:, :-1, 0, None], a[:, :-1, 1, None]
    rx, ry = a[:, 1:, 0, None] - px, a[:, 1:, 1, None] - py        # (P, A-1, 1)
    qx, qy = b[:, None, :-1, 0], b[:, None, :-1, 1]
    sx, sy = b[:, None, 1:, 0] - qx, b[:, None, 1:, 1] - qy        # (P, 1, B-1)
    rxs = rx * sy - ry * sx
    qpx, qpy = qx - px, qy - py
    ok = np.abs(rxs) > 1e-12
    den = np.where(ok, rxs, 1.0)
    t = (qpx * sy - qpy * sx) / den
    u = (qpx * ry - qpy * rx) / den
    hit = ok & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    p, i, j = np.nonzero(hit)
    return (p, s_a[p, i] + t[hit] * np.sqrt(rx[p, i, 0] ** 2 + ry[p, i, 0] ** 2),
            s_b[p, j] + u[hit] * np.sqrt(sx[p, 0, j] ** 2 + sy[p, 0, j] ** 2))


def _cusps(pts: np.ndarray, s: np.ndarray, min_turn_deg: float, window: int = 3
           ) -> list[list[float]]:
    """Arc lengths of sharp corners: local maxima of the turn between the chords ``window``
    points before and after, turning at least ``min_turn_deg`` (an inverted V's apex).

    Parameters
    ----------
    pts : array, shape (S, n, 2)
        S polylines of n points each.
    s : array, shape (S, n)
        Their cumulative arc lengths.

    Returns
    -------
    list of S lists of float
    """
    n = pts.shape[1]
    if n < 2 * window + 1:
        return [[] for _ in range(len(pts))]
    a = pts[:, window:n - window] - pts[:, :n - 2 * window]
    b = pts[:, 2 * window:] - pts[:, window:n - window]
    cos = ((a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1])
           / np.maximum(norms(a) * norms(b), 1e-12))
    turn = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    peak = ((turn >= min_turn_deg) & (turn >= np.roll(turn, 1, axis=1))
            & (turn >= np.roll(turn, -1, axis=1)))
    s_mid = s[:, window:n - window]
    return [s_mid[i][peak[i]].tolist() for i in range(len(pts))]


def split_pieces(lines: Sequence[CleanStroke], tol: float, min_piece: float,
                 cusp_deg: float = 180.0) -> list[Piece]:
    """Cut strokes where they cross each other, where another stroke's end touches them or
    it passes close by, and at sharp corners (turning ``cusp_deg`` or more)."""
    if not lines:
        return []
    # _CROSS_POINTS segments each (what resampling at a length / _CROSS_POINTS step gives),
    # all strokes in one pass.
    coarse_all = lengths_and_resampled([st.pts for st in lines], _CROSS_POINTS + 1)[1]
    ends = np.array([p for st in lines for p in (st.pts[0], st.pts[-1])]).reshape(-1, 2)
    owner = np.repeat(np.arange(len(lines)), 2)
    near = _NEAR_FACTOR * tol
    lo = coarse_all.min(axis=1) - near
    hi = coarse_all.max(axis=1) + near
    s_all = np.zeros(coarse_all.shape[:2])
    np.add.accumulate(norms(coarse_all[:, 1:] - coarse_all[:, :-1]), axis=1, out=s_all[:, 1:])
    # Strokes whose boxes (grown by the near distance) do not overlap never meet.
    meet = (lo[:, None] <= hi[None]).all(-1) & (lo[None] <= hi[:, None]).all(-1)
    cuts_of: list[list[float]] = [[] for _ in lines]
    cusps_of: list[list[float]] = [[] for _ in lines]
    ks, ms = np.nonzero(np.triu(meet, 1))
    if len(ks):
        # Every coarse stroke has the same point count. Cut into chunks of _CHUNK
        # segments, only chunks whose boxes overlap can cross, and only chunks whose
        # boxes come within the near distance hold the closest points of two strokes
        # that come that close: most of the segment pairs are never looked at.
        n_pts = coarse_all.shape[1]
        n_chunks = (n_pts - 1) // _CHUNK
        at = np.arange(n_chunks)[:, None] * _CHUNK + np.arange(_CHUNK + 1)[None]  # (C, c+1)
        cp, cs = coarse_all[:, at], s_all[:, at]              # (S, C, c+1, 2), (S, C, c+1)
        clo, chi = cp.min(axis=2) - 1e-9, cp.max(axis=2) + 1e-9                # (S, C, 2)
        lo_k, hi_k = clo[ks][:, :, None], chi[ks][:, :, None]                  # (P, C, 1, 2)
        lo_m, hi_m = clo[ms][:, None], chi[ms][:, None]                        # (P, 1, C, 2)
        p_i, ca, cb = np.nonzero(((lo_k <= hi_m) & (lo_m <= hi_k)).all(axis=-1))
        if len(p_i):
            hit, on_k, on_m = _crossings(cp[ks[p_i], ca], cp[ms[p_i], cb],
                                         cs[ks[p_i], ca], cs[ms[p_i], cb])
            for p, x, y in zip(p_i[hit].tolist(), on_k.tolist(), on_m.tolist()):
                cuts_of[ks[p]].append(x)
                cuts_of[ms[p]].append(y)
        # Where they come closest (an arms stroke passing beside the trunk): only chunks
        # whose boxes are no farther apart than the closest of the chunks' end points
        # (an upper bound of the closest distance) can hold the closest points.
        gap = np.maximum(np.maximum(lo_m - hi_k, lo_k - hi_m), 0.0)
        gap2 = (gap * gap).sum(axis=-1)                                        # (P, C, C)
        rep = coarse_all[:, ::_CHUNK]                                          # (S, C+1, 2)
        rx = rep[ks][:, :, None, 0] - rep[ms][:, None, :, 0]
        ry = rep[ks][:, :, None, 1] - rep[ms][:, None, :, 1]
        bound = (rx * rx + ry * ry).reshape(len(ks), -1).min(axis=1)           # (P,)
        p_i, ca, cb = np.nonzero((gap2 < near * near) & (gap2 <= bound[:, None, None]))
        if len(p_i):
            a, b = cp[ks[p_i], ca], cp[ms[p_i], cb]                            # (H, c+1, 2)
            ex = a[:, :, None, 0] - b[:, None, :, 0]
            ey = a[:, :, None, 1] - b[:, None, :, 1]
            d2 = (ex * ex + ey * ey).reshape(len(p_i), -1)
            # The flat index (i * n_pts + j) the whole-stroke argmin would give: of equal
            # distances, the first.
            flat = (at[ca][:, :, None] * n_pts + at[cb][:, None, :]).reshape(len(p_i), -1)
            low = d2.min(axis=1)
            flat = np.where(d2 == low[:, None], flat, flat.max() + 1).min(axis=1)
            order = np.lexsort((flat, low, p_i))
            first = order[np.r_[True, p_i[order][1:] != p_i[order][:-1]]]
            for h in first[low[first] < near * near].tolist():
                p = int(p_i[h])
                i, j = divmod(int(flat[h]), n_pts)
                cuts_of[ks[p]].append(float(s_all[ks[p], i]))
                cuts_of[ms[p]].append(float(s_all[ms[p], j]))
    # Sharp corners, all strokes at once.
    for k, at in enumerate(_cusps(coarse_all, s_all, cusp_deg)):
        cusps_of[k].extend(at)
    # Where another stroke's end touches each stroke: all strokes at once, padded with
    # their last point (a zero-length segment, which argmin never prefers to the real one).
    n_max = max(len(st.pts) for st in lines)
    polys = np.array([np.concatenate([st.pts, np.repeat(st.pts[-1:], n_max - len(st.pts), axis=0)])
                      for st in lines])
    d_end, s_end = _nearest_batch(ends, polys)                       # (S, 2S)
    touch = (d_end < tol) & (owner[None, :] != np.arange(len(lines))[:, None])
    pieces: list[Piece] = []
    for k, st in enumerate(lines):
        cuts = cuts_of[k]
        cuts.extend(s_end[k][touch[k]].tolist())
        L = st.length
        # A sharp corner is where a merged stroke turns from one limb into the other (an
        # inverted V's apex): a touch or crossing cut beside it would leave the apex, and
        # a stub of the other limb, on one of them.
        apex = cusps_of[k]          # Python floats: a few, each numpy test costs more
        if apex:
            cuts = [c for c in cuts if not any(abs(a - c) < min_piece for a in apex)]
        cuts = sorted(cuts + apex)
        cuts = [c for c in cuts if min_piece < c < L - min_piece]
        bounds = [0.0]
        for c in cuts:
            if c - bounds[-1] >= min_piece:
                bounds.append(float(c))
        bounds.append(L)
        s_st = arc_length(st.pts)
        # Each piece's part of the stroke, its end points found in one interpolation.
        at = points_at(st.pts, s_st, np.array(bounds))
        lo_i = np.searchsorted(s_st, bounds, side="right").tolist()
        hi_i = np.searchsorted(s_st, bounds, side="left").tolist()
        for j, (s0, s1) in enumerate(zip(bounds[:-1], bounds[1:])):
            pts = np.concatenate([at[j:j + 1], st.pts[lo_i[j]:hi_i[j + 1]], at[j + 1:j + 2]])
            pieces.append(Piece(st.index, j, pts, float(s1 - s0)))
    return pieces


def runs_of(pieces: Sequence[Piece]) -> list[Run]:
    """Runs of consecutive pieces of one stroke (up to _MAX_RUN, and every whole stroke)."""
    by_stroke: dict[int, list[int]] = {}
    for i, p in enumerate(pieces):
        by_stroke.setdefault(p.stroke, []).append(i)
    out = []
    for stroke, ids in by_stroke.items():
        for a in range(len(ids)):
            for b in range(a, len(ids)):
                if b - a + 1 > _MAX_RUN and not (a == 0 and b == len(ids) - 1):
                    continue
                sel = ids[a:b + 1]
                pts = np.concatenate([pieces[sel[0]].pts] + [pieces[i].pts[1:] for i in sel[1:]])
                out.append(Run(tuple(sel), sum(1 << i for i in sel), pts,
                               sum(pieces[i].length for i in sel), (stroke, pieces[sel[0]].order),
                               (stroke,)))
    return out


# -- scoring ---------------------------------------------------------------------------

@dataclass
class _Trunk:
    pts: np.ndarray            # head -> pelvis
    mask: int
    strokes: tuple[int, ...]
    cost: float
    blob: Blob | None = None
    split: int = 0             # joined trunk: points of its first (head-side) stroke


def _segment_d2(qs: np.ndarray, polys: np.ndarray, sq: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Squared distance from each point to each segment of each polyline.

    Parameters
    ----------
    qs : array, shape (Q, 2)
    polys : array, shape (T, M, 2), M >= 2
    sq : array, shape (T, M-1), optional
        The segments' squared lengths ``dx * dx + dy * dy`` if the caller has them.

    Returns
    -------
    d2, u : arrays, shape (T, Q, M-1)
        Squared distances, and where along each segment (0..1) the nearest point is.
    dd : array, shape (T, 1, M-1)
        Squared segment lengths (at least 1e-12).
    """
    ax, ay = polys[:, None, :-1, 0], polys[:, None, :-1, 1]            # (T, 1, M-1)
    dx, dy = polys[:, None, 1:, 0] - ax, polys[:, None, 1:, 1] - ay
    dd = None if sq is None else np.maximum(sq, 1e-12)[:, None, :]
    return segment_d2(qs[None, :, None, 0] - ax, qs[None, :, None, 1] - ay, dx, dy, dd)


def _nearest_batch(qs: np.ndarray, polys: np.ndarray, sq: np.ndarray | None = None
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each point ``qs`` (Q, 2) to each polyline ``polys`` (T, M, 2) and
    the arc length of the nearest point on it: two arrays, shape (T, Q). ``sq`` (T, M-1):
    the segments' squared lengths, if the caller has them."""
    dist, u, dd = _segment_d2(qs, polys, sq)
    n_t, n_q, n_seg = dist.shape
    # The nearest segment of each (polyline, point) row, picked from the flat arrays
    # (one index array instead of three broadcast ones: fewer numpy calls, same numbers).
    flat = dist.reshape(n_t * n_q, n_seg)
    j = flat.argmin(axis=1)                                           # (T*Q,)
    pick = j + np.arange(0, n_t * n_q * n_seg, n_seg)
    seg_len = np.sqrt(dd[:, 0])                                       # (T, M-1)
    s0 = np.zeros((n_t, n_seg + 1))
    np.add.accumulate(seg_len, axis=1, out=s0[:, 1:])
    row = np.arange(n_t).repeat(n_q)
    at_seg = seg_len.ravel()[j + row * n_seg]
    s = s0.ravel()[j + row * (n_seg + 1)] + u.ravel()[pick] * at_seg
    return np.sqrt(flat.ravel()[pick]).reshape(n_t, n_q), s.reshape(n_t, n_q)


#: The features :func:`_limb_costs` scores, in the order it stacks them.
_LIMB_PRIORS = ("neck_frac", "cos_arm", "cos_leg", "log_arm", "log_leg")


def _trunk_lengths(trunks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Squared segment lengths, shape (T, M-1), and lengths (at least 1e-6), shape (T,),
    of trunk polylines ``trunks`` (T, M, 2): the limb costs' unit of length."""
    seg = trunks[:, 1:] - trunks[:, :-1]
    sq = seg[..., 0] * seg[..., 0] + seg[..., 1] * seg[..., 1]       # as norms
    return sq, np.maximum(np.add.reduce(np.sqrt(sq), axis=1), 1e-6)


def _limb_costs(trunks: np.ndarray, ends: np.ndarray, lengths: np.ndarray,
                settings: SketchSettings) -> tuple[np.ndarray, np.ndarray]:
    """Cost of each run as an arm and as a leg, rooted at either end, for several trunks.

    Parameters
    ----------
    trunks : array, shape (T, M, 2)
        Trunk polylines, head -> pelvis, evenly resampled (M points each).
    ends : array, shape (R, 2, 2)
        Each run's first and last point.
    lengths : array, shape (R,)

    Returns
    -------
    arm, leg : arrays, shape (T, R, 2)
        ``[t, r, k]``: run r as a limb of trunk t with its end k at the trunk. Without
        the overlap cost (:func:`infer_reading` adds it for the trunks it tries).
    """
    n_t, n_r = len(trunks), len(ends)
    sq, L = _trunk_lengths(trunks)
    L = L[:, None, None]
    up = trunks[:, 0] - trunks[:, -1]
    up = up / np.maximum(norms(up), 1e-9)[:, None]                   # (T, 2)
    cap, sd = settings.prior_cost_cap, settings.attach_sd
    d_trunk, s_trunk = _nearest_batch(ends.reshape(-1, 2), trunks, sq)
    d_trunk, frac = d_trunk.reshape(n_t, n_r, 2), s_trunk.reshape(n_t, n_r, 2) / L
    d_pelvis = norms(ends[None] - trunks[:, None, None, -1])         # (T, R, 2)
    v = ends[:, ::-1] - ends                                         # root -> far end
    vn = np.maximum(norms(v), 1e-9)
    cos_up = (v[None, ..., 0] * up[:, None, None, 0]
              + v[None, ..., 1] * up[:, None, None, 1]) / vn[None]
    log_len = np.log(np.maximum(lengths[None, :, None] / L, 1e-6))
    reverse = np.array([0.0, settings.reverse_limb_cost])
    feats = np.empty((5, n_t, n_r, 2))
    feats[0], feats[1], feats[2], feats[3], feats[4] = frac, cos_up, -cos_up, log_len, log_len
    neck_p, cos_arm_p, cos_leg_p, log_arm_p, log_leg_p = prior_costs(_LIMB_PRIORS, feats, cap)
    arm = (d_trunk / L / sd) ** 2 + neck_p + cos_arm_p + log_arm_p + reverse
    leg = (d_pelvis / L / sd) ** 2 + cos_leg_p + log_leg_p + reverse
    return arm, leg


#: :data:`_PRIOR_FLAT` as Python floats, for :func:`_limb_costs_as` (made once).
_PRIOR_FLAT_LIST = _PRIOR_FLAT.tolist()


def _limb_costs_as(trunks: np.ndarray, ends: np.ndarray, lengths: np.ndarray,
                   as_arm: Sequence[bool], settings: SketchSettings
                   ) -> list[list[tuple[float, float]]]:
    """:func:`_limb_costs` of the rule reading: each run only as the part the rule gives
    it (arm or leg), a few trunks, in Python floats.

    The same numbers as ``_limb_costs(...)[0 if arm else 1][t, r].tolist()``: numpy does
    the nearest-point search, the trunk lengths and the logarithms (its rounding of a sum
    and of ``log`` is not Python's), Python the rest in numpy's order of operations
    (some 20 numbers; a numpy call on them costs more than the arithmetic).

    Parameters
    ----------
    trunks : array, shape (T, M, 2)
    ends : array, shape (R, 2, 2)
    lengths : array, shape (R,)
    as_arm : sequence of R bools
        Run r is read as an arm (else as a leg).

    Returns
    -------
    list (T) of lists (R) of (cost rooted at its first point, at its last point)
    """
    n_t, n_r = len(trunks), len(ends)
    if n_r == 0:
        return [[] for _ in range(n_t)]
    sq, L_t = _trunk_lengths(trunks)                                             # (T,)
    d_trunk, s_trunk = _nearest_batch(ends.reshape(-1, 2), trunks, sq)           # (T, 2R)
    log_len = np.log(np.maximum(lengths[None, :] / L_t[:, None], 1e-6)).tolist()  # (T, R)
    d_trunk, s_trunk, L_t = d_trunk.tolist(), s_trunk.tolist(), L_t.tolist()
    ends_l, tips = ends.tolist(), trunks[:, [0, -1]].tolist()
    cap, sd = settings.prior_cost_cap, settings.attach_sd
    reverse = (0.0, settings.reverse_limb_cost)
    lo, span, bins, top, offset = (t[:, 0].tolist() for t in _prior_tables(_LIMB_PRIORS))
    table = _PRIOR_FLAT_LIST

    def prior(f: int, x: float) -> float:
        """:func:`prior_costs` of one value of feature ``_LIMB_PRIORS[f]``."""
        i = int((x - lo[f]) / span[f] * bins[f])        # truncation, as astype(intp)
        c = table[offset[f] + (0 if i < 0 else top[f] if i > top[f] else i)]
        return c if c < cap else cap

    out = []
    for t in range(n_t):
        (hx, hy), (px, py) = tips[t]
        ux, uy, L = hx - px, hy - py, L_t[t]
        un = max(math.sqrt(ux * ux + uy * uy), 1e-9)
        ux, uy = ux / un, uy / un
        row = []
        for r in range(n_r):
            pair = []
            for k in (0, 1):
                (ex, ey), (fx, fy) = ends_l[r][k], ends_l[r][1 - k]
                vx, vy = fx - ex, fy - ey                          # root -> far end
                cos_up = (vx * ux + vy * uy) / max(math.sqrt(vx * vx + vy * vy), 1e-9)
                if as_arm[r]:
                    a = d_trunk[t][2 * r + k] / L / sd
                    c = (a * a + prior(0, s_trunk[t][2 * r + k] / L) + prior(1, cos_up)
                         + prior(3, log_len[t][r]) + reverse[k])
                else:
                    dx, dy = ex - px, ey - py
                    a = math.sqrt(dx * dx + dy * dy) / L / sd
                    c = a * a + prior(2, -cos_up) + prior(4, log_len[t][r]) + reverse[k]
                pair.append(c)
            row.append((pair[0], pair[1]))
        out.append(row)
    return out


def _on_trunk(qs: np.ndarray, trunks: np.ndarray, tol: float) -> np.ndarray:
    """Which points lie within ``tol`` of which trunk polyline.

    Only the (trunk, point) pairs whose point is inside the trunk's box grown by ``tol``
    are measured (about half of them in a cluttered drawing): a point outside is
    farther than ``tol`` from every segment. The margin on the box is far above the
    rounding of the distances, so the answer is the full test's.

    Parameters
    ----------
    qs : array, shape (Q, 2)
    trunks : array, shape (T, M, 2), M >= 2
    tol : float

    Returns
    -------
    array of bool, shape (T, Q)
    """
    margin = tol * (1.0 + 1e-9) + 1e-9
    lo, hi = trunks.min(axis=1) - margin, trunks.max(axis=1) + margin         # (T, 2)
    qx, qy = qs[None, :, 0], qs[None, :, 1]
    ti, qi = np.nonzero((qx >= lo[:, None, 0]) & (qx <= hi[:, None, 0])
                        & (qy >= lo[:, None, 1]) & (qy <= hi[:, None, 1]))
    out = np.zeros((len(trunks), len(qs)), dtype=bool)
    if len(ti):
        near = trunks[ti]                                                    # (P, M, 2)
        ax, ay = near[:, :-1, 0], near[:, :-1, 1]
        d2 = segment_d2(qs[qi, 0, None] - ax, qs[qi, 1, None] - ay,
                        near[:, 1:, 0] - ax, near[:, 1:, 1] - ay)[0].min(axis=1)
        # Only whether each point is within tol: squared distances will do.
        out[ti, qi] = np.sqrt(d2) < tol
    return out


def _fold_cost(trunks: np.ndarray, cap: float) -> np.ndarray:
    """Measured cost (prior ``torso_chord``) of how far each trunk folds back on itself:
    a body's head-to-pelvis distance is nearly its torso's length; a stroke that goes
    down and back up (both arms in one stroke hanging by the sides) is no trunk.

    Parameters
    ----------
    trunks : array, shape (T, M, 2)
        Evenly resampled (coarsely: a wobble or tremor does not make a trunk shorter).

    Returns
    -------
    array, shape (T,)
    """
    length = np.maximum(norms(trunks[:, 1:] - trunks[:, :-1]).sum(axis=1), 1e-9)
    return prior_cost("torso_chord", norms(trunks[:, 0] - trunks[:, -1]) / length, cap)


def _best_pairs(cost: np.ndarray, masks: Sequence[int], valid: np.ndarray, missing: float,
                keep: int) -> list[tuple[float, int, tuple[int, ...]]]:
    """The ``keep`` cheapest ways to pick two disjoint runs (or fewer, each absent one
    costing ``missing``): (cost, mask, run ids)."""
    order = [int(i) for i in np.argsort(cost) if valid[i]][:_TOP_LIMBS]
    out = [(2 * missing, 0, ())]
    for x, a in enumerate(order):
        out.append((cost[a] + missing, masks[a], (a,)))
        for b in order[x + 1:]:
            if not masks[a] & masks[b]:
                out.append((cost[a] + cost[b], masks[a] | masks[b], (a, b)))
    out.sort(key=lambda t: t[0])
    return out[:keep]


def _continues(out_chord: np.ndarray, in_chord: np.ndarray) -> np.ndarray:
    """Does a second stroke carry on from where the first ends (a torso drawn in two
    strokes), rather than turn back (two legs from the pelvis)? Compares the chords of
    the third of each next to the joint.

    Parameters
    ----------
    out_chord, in_chord : arrays, shape (J, 2)
        The first's chord into the joint, the second's chord out of it.

    Returns
    -------
    array of bool, shape (J,)
    """
    nu, nv = norms(out_chord), norms(in_chord)
    dot = out_chord[:, 0] * in_chord[:, 0] + out_chord[:, 1] * in_chord[:, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        return (nu > 0) & (nv > 0) & (dot / (nu * nv) > _JOIN_MIN_COS)


def _trunks(runs: Sequence[Run], blobs: Sequence[Blob], pieces: Sequence[Piece], tol: float,
            settings: SketchSettings) -> list[_Trunk]:
    """Every trunk the reader tries: each run either way, two whole-stroke-end runs joined
    end to end, each with or without a head blob at its top."""
    base: list[_Trunk] = []
    for r in runs:
        for pts in (r.pts, r.pts[::-1]):
            base.append(_Trunk(pts, r.mask, r.strokes, 0.0))
    stroke_len = {}
    for p in pieces:
        stroke_len[p.stroke] = stroke_len.get(p.stroke, 0) + 1
    def pen_ends(r: Run) -> tuple[bool, bool]:
        """Are the run's first / last points where the pen went down or up?"""
        return (pieces[r.pieces[0]].order == 0,
                pieces[r.pieces[-1]].order == stroke_len[r.strokes[0]] - 1)

    pen = [pen_ends(r) for r in runs]
    ends_at = [r for r, pe in zip(runs, pen) if any(pe)]
    join_cost = settings.join_cost
    if not ends_at:
        return _with_blobs(base, blobs, tol, settings)
    firsts = np.array([r.pts[0] for r in ends_at])
    lasts = np.array([r.pts[-1] for r in ends_at])
    tips = np.stack([firsts, lasts], axis=1)                                 # (E, 2, 2)
    at_pen = np.array([pe for pe in pen if any(pe)])                         # (E, 2)
    stroke = np.array([r.strokes[0] for r in ends_at])
    # Two strokes make one trunk where one's pen-up meets the other's pen-down (or any two
    # pen ends): never at a cut. ``joins[x, y, i, j]``: run x's tip i (as it ends the
    # first part: 0 = its last point forwards, 1 = its first) meets run y's tip j (0 = its
    # first point forwards, 1 = its last), both pen ends, of two different strokes.
    tips_x = tips[:, ::-1]
    joins = ((norms(tips_x[:, None, :, None] - tips[None, :, None, :]) < tol)
             & at_pen[:, None, ::-1, None] & at_pen[None, :, None, :]
             & (stroke[:, None] != stroke[None, :])[:, :, None, None])
    # The chord of the third of each run next to each end: [e, 0] forwards, [e, 1]
    # reversed; "out" into its last point, "in" out of its first.
    third = [max(len(r.pts) // 3, 1) for r in ends_at]
    at_third = np.array([r.pts[k] for r, k in zip(ends_at, third)])
    before_third = np.array([r.pts[-1 - k] for r, k in zip(ends_at, third)])
    out_chord = np.stack([lasts - before_third, firsts - at_third], axis=1)  # (E, 2, 2)
    in_chord = np.stack([at_third - firsts, before_third - lasts], axis=1)
    xs, ys, ias, jbs = np.nonzero(joins)
    ok = _continues(out_chord[xs, ias], in_chord[ys, jbs])
    for x, y, ia, jb in zip(xs[ok].tolist(), ys[ok].tolist(), ias[ok].tolist(), jbs[ok].tolist()):
        a, b = ends_at[x], ends_at[y]
        pa = a.pts if ia == 0 else a.pts[::-1]
        pb = b.pts if jb == 0 else b.pts[::-1]
        base.append(_Trunk(np.concatenate([pa, pb]), a.mask | b.mask,
                           a.strokes + b.strokes, join_cost, split=len(pa)))
    return _with_blobs(base, blobs, tol, settings)


def _with_blobs(base: list[_Trunk], blobs: Sequence[Blob], tol: float,
                settings: SketchSettings) -> list[_Trunk]:
    """The trunks, and each with a head loop / dot at its top where one is close."""
    out = list(base)
    if not blobs or not base:
        return out
    sd = settings.attach_sd
    # Every trunk top against every blob at once; only the close pairs in Python.
    tops = np.array([t.pts[0] for t in base])                                # (B, 2)
    centres = np.array([bl.centre for bl in blobs])                          # (K, 2)
    radii = np.array([bl.radius for bl in blobs])
    dists = norms(centres[None] - tops[:, None])                             # (B, K)
    near = (np.abs(dists - radii[None]) < 2 * tol) & (dists > 1e-6)
    pairs = np.nonzero(near)
    # Trunk lengths of the close pairs, in one pass.
    length_of = dict(zip(pairs[0].tolist(),
                         polyline_lengths([base[ti].pts for ti in pairs[0].tolist()]).tolist()
                         if len(pairs[0]) else []))
    for ti, k in zip(*pairs):
        t, bl = base[ti], blobs[k]
        if not t.mask & bl.mask:
            off = bl.centre - t.pts[0]
            dist = float(dists[ti, k])
            gap = abs(dist - bl.radius)
            top = bl.centre + off / dist * bl.radius
            L = max(length_of[int(ti)], 1e-6)
            out.append(_Trunk(np.concatenate([top[None], t.pts]), t.mask | bl.mask,
                              t.strokes, t.cost + (gap / L / sd) ** 2, bl,
                              t.split + 1 if t.split else 0))
    return out


# -- search ----------------------------------------------------------------------------

@dataclass
class _Setup:
    strokes: dict[int, CleanStroke]
    blobs: list[Blob]
    pieces: list[Piece]
    runs: list[Run]
    ends: np.ndarray           # (R, 2, 2)
    samples: np.ndarray        # (R, k, 2) interior points of each run
    lengths: np.ndarray        # (R,)
    ignore: np.ndarray         # (R,) ignore cost of each run's pieces
    piece_ignore: np.ndarray   # (P,)
    blob_ignore: float
    tol: float


def _setup(strokes: Sequence[CleanStroke], settings: SketchSettings, size: float,
           split: bool = True) -> _Setup:
    tol = settings.touch_fraction * size
    if split:
        blobs, lines = find_blobs(strokes, tol, settings.loop_closure)
        pieces = split_pieces(lines, tol, settings.min_piece_fraction * size,
                              settings.cusp_deg)
        runs = runs_of(pieces)
    else:
        # Whole strokes, one run each: all the rule's reading needs. Of the head
        # candidates only the dots matter to it (a loop is one of its pieces, never a
        # blob left out), so loops are not looked for.
        blobs = [Blob(st.index, st.pts[0].copy(), 0.0) for st in strokes if st.is_dot]
        lines = [st for st in strokes if not st.is_dot]
        pieces = [Piece(st.index, 0, st.pts, st.length) for st in lines]
        runs = [Run((i,), 1 << i, p.pts, p.length, (p.stroke, 0), (p.stroke,))
                for i, p in enumerate(pieces)]
    # From Python floats: one array made of numbers, not of 2R small arrays.
    ends = (np.array([r.pts[0].tolist() + r.pts[-1].tolist() for r in runs]).reshape(-1, 2, 2)
            if runs else np.zeros((0, 2, 2)))
    lengths = np.array([r.length for r in runs])
    # The overlap samples only serve the inferred reading (the rule's has no overlap cost).
    # Evenly spaced interior points of each run.
    samples = (lengths_and_resampled([r.pts for r in runs], _OVERLAP_SAMPLES + 2)[1][:, 1:-1]
               if runs and split else np.zeros((len(runs), 0, 2)))
    # Ignoring a piece costs a little plus its length (in figure sizes, at most one): a
    # long stroke left out is less likely than a short tick.
    piece_ignore = np.array([settings.ignore_piece_cost + settings.ignore_length_cost
                             * min(p.length / max(size, 1e-6), 1.0) for p in pieces])
    each = piece_ignore.tolist()        # a run has 1 to _MAX_RUN pieces: Python floats
    ignore = np.array([sum(each[i] for i in r.pieces) for r in runs])
    for bl in blobs:
        bl.mask = sum(1 << i for i, p in enumerate(pieces) if p.stroke == bl.stroke)
    return _Setup({s.index: s for s in strokes}, blobs, pieces, runs, ends, samples, lengths, ignore,
                  piece_ignore, settings.ignore_piece_cost, tol)


def _assemble(kind: str, cost: float, trunk: _Trunk | None, arms: Sequence[int],
              arm_roots: Sequence[int], legs: Sequence[int], leg_roots: Sequence[int],
              su: _Setup) -> Reading:
    """A :class:`Reading` from chosen runs (the earlier-drawn of a pair is the right one)."""
    rd = Reading(kind, cost)
    if trunk is not None:
        rd.torso, rd.torso_strokes = trunk.pts, trunk.strokes
        rd.head_stroke = trunk.blob.stroke if trunk.blob is not None else None
        rd.torso_split = trunk.split
    for names, ids, roots in ((ARMS, arms, arm_roots), (LEGS, legs, leg_roots)):
        pairs = sorted(zip(ids, roots), key=lambda t: su.runs[t[0]].key)
        for role, (r, k) in zip(names, pairs):
            run = su.runs[r]
            rd.limbs[role] = run.pts if k == 0 else run.pts[::-1]
            rd.limb_strokes[role] = run.strokes
            rd.raws[role] = su.strokes[run.strokes[0]].raw
    return rd


def infer_reading(su: _Setup, settings: SketchSettings) -> Reading | None:
    """The most plausible reading of the strokes as a figure (None: nothing to read).

    All trunks are scored at once, without the overlap cost; they are then tried cheapest
    lower bound first (its two best arms and two best legs, overlaps allowed, no overlap
    cost), stopping once the bound passes the best full reading found. The overlap cost
    (never negative) is measured only for the trunks tried: the same reading as scoring
    every trunk with it.
    """
    if not su.runs:
        return None
    missing = settings.missing_part_cost
    masks = [r.mask for r in su.runs]
    dots = [bl for bl in su.blobs if not bl.mask]
    total_ignore = float(su.piece_ignore.sum()) + su.blob_ignore * len(dots)
    min_trunk = settings.min_trunk_fraction * float(su.lengths.max())
    trunks = _trunks(su.runs, su.blobs, su.pieces, su.tol, settings)
    trunk_len, coarse = lengths_and_resampled([t.pts for t in trunks], _TRUNK_POINTS)
    long_enough = trunk_len >= min_trunk
    if not long_enough.any():
        return None
    trunks = [t for t, ok in zip(trunks, long_enough) if ok]
    coarse = coarse[long_enough]
    # Without the overlap cost first (it only adds): a lower bound of every trunk's
    # costs; the overlap is measured only for the few trunks the search tries.
    arm, leg = _limb_costs(coarse, su.ends, su.lengths, settings)
    piece_bits = _bits([t.mask for t in trunks], len(su.pieces))                # (T, P)
    valid = piece_bits @ _bits(masks, len(su.pieces)).T == 0                    # (T, R)
    arm_eff = np.where(valid, arm.min(axis=2) - su.ignore, np.inf)
    leg_eff = np.where(valid, leg.min(axis=2) - su.ignore, np.inf)
    base = (np.array([t.cost for t in trunks]) + total_ignore - piece_bits @ su.piece_ignore
            - np.array([su.blob_ignore if t.blob is not None and not t.blob.mask else 0.0
                        for t in trunks])
            + _fold_cost(coarse, settings.prior_cost_cap))

    def two_best(eff: np.ndarray) -> np.ndarray:
        e = np.minimum(np.sort(eff, axis=1)[:, :2], missing)
        return e.sum(axis=1) if e.shape[1] == 2 else e.sum(axis=1) + missing

    overlap = settings.overlap_cost
    # (A negative overlap cost would lower each of the four limbs by at most itself.)
    bound = base + two_best(arm_eff) + two_best(leg_eff) + 4.0 * min(overlap, 0.0)
    by_bound = np.argsort(bound).tolist()
    exact: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    queue: list[tuple[float, int]] = []         # (lower bound with the overlap, trunk)

    def measure(batch: list[int]) -> None:
        """The overlap cost of a few trunks (one pass), and their lower bounds with it."""
        arm_b, leg_b = arm[batch], leg[batch]
        if su.samples.size:
            # The fraction of each run's samples on the trunk (a limb drawn on top of the
            # trunk is more likely a trunk piece).
            on = _on_trunk(su.samples.reshape(-1, 2), coarse[batch], su.tol)
            over = overlap * on.reshape(len(batch), len(masks), -1).mean(axis=2)[..., None]
            arm_b, leg_b = arm_b + over, leg_b + over
        a_eff = np.where(valid[batch], arm_b.min(axis=2) - su.ignore, np.inf)
        l_eff = np.where(valid[batch], leg_b.min(axis=2) - su.ignore, np.inf)
        low = (base[batch] + two_best(a_eff) + two_best(l_eff)).tolist()
        for k, ti in enumerate(batch):
            exact[ti] = (a_eff[k], l_eff[k], np.argmin(arm_b[k], axis=1),
                         np.argmin(leg_b[k], axis=1))
            heapq.heappush(queue, (low[k], ti))

    best: tuple[float, Any] | None = None
    done = 0                                    # trunks of ``by_bound`` measured
    while True:
        # Tried cheapest lower bound first, as if every trunk had been measured: measure
        # more until the cheapest measured one is no dearer than any other's bound.
        nxt = float(bound[by_bound[done]]) if done < len(by_bound) else np.inf
        if (done < len(by_bound) and (not queue or queue[0][0] > nxt)
                and (best is None or nxt < best[0])):
            measure(by_bound[done:done + _MEASURE_BATCH])
            done += _MEASURE_BATCH
            continue
        if not queue or (best is not None and queue[0][0] >= best[0]):
            break
        _, ti = heapq.heappop(queue)
        a_eff, l_eff = exact[ti][:2]
        arm_pairs = _best_pairs(a_eff, masks, valid[ti], missing, _TOP_PAIRS)
        leg_pairs = _best_pairs(l_eff, masks, valid[ti], missing, _TOP_PAIRS)
        # Both lists are sorted by cost: stop a row (and the rows) once nothing can win.
        for ca, ma, ia in arm_pairs:
            if best is not None and base[ti] + ca + leg_pairs[0][0] >= best[0]:
                break
            for cl, ml, il in leg_pairs:
                c = base[ti] + ca + cl
                if best is not None and c >= best[0]:
                    break
                if not ma & ml:
                    best = (c, (ti, ia, il))
    c, (ti, ia, il) = best
    arm_k, leg_k = exact[ti][2:]
    return _assemble("inferred", c, trunks[ti], ia, [int(arm_k[i]) for i in ia], il,
                     [int(leg_k[i]) for i in il], su)


def _bits(masks: Sequence[int], n: int) -> np.ndarray:
    """The bit masks (Python ints of any size) as rows of 0 / 1, shape (len(masks), n),
    float (exact: they are summed in matrix products)."""
    width = max((n + 7) // 8, 1)
    raw = np.frombuffer(b"".join(m.to_bytes(width, "little") for m in masks), dtype=np.uint8)
    return np.unpackbits(raw.reshape(len(masks), width), axis=1,
                         bitorder="little")[:, :n].astype(np.float64)


def rule_reading(su: _Setup, n_strokes: int, settings: SketchSettings) -> Reading | None:
    """The rule's reading: stroke i is part :data:`STROKES` [i]; scored like any other."""
    whole = {}
    for i, r in enumerate(su.runs):
        st = su.strokes[r.strokes[0]]
        if len(r.strokes) == 1 and abs(r.length - st.length) < 1e-6 * max(st.length, 1.0):
            whole[r.strokes[0]] = i
    missing = settings.missing_part_cost
    used = [whole.get(i) for i in range(min(n_strokes, len(STROKES)))]
    used += [None] * (len(STROKES) - len(used))
    ignored = sum(su.piece_ignore[i] for i, p in enumerate(su.pieces) if p.stroke >= len(STROKES))
    ignored += su.blob_ignore * sum(b.stroke >= len(STROKES) and not b.mask for b in su.blobs)
    best = None
    capped: dict[int, bool] = {}
    trunk_run = used[0]
    options = ([su.runs[trunk_run].pts, su.runs[trunk_run].pts[::-1]]
               if trunk_run is not None else [None])
    if trunk_run is not None:
        # Both ways of the trunk at once. No overlap cost: the person said which stroke
        # is which (an arm may hang along the trunk).
        # Python floats: a handful of numbers, each numpy call would cost more. Only the
        # limb runs, each as the part its slot is.
        limb_runs = [r for r in used[1:] if r is not None]
        costs = _limb_costs_as(resample_count_both_ways(options[0], _TRUNK_POINTS),
                               su.ends[limb_runs], su.lengths[limb_runs],
                               [slot < 2 for slot, r in enumerate(used[1:]) if r is not None],
                               settings)
        of_run = [dict(zip(limb_runs, row)) for row in costs]
    for o, pts in enumerate(options):
        capped[id(pts)] = False
        c = ignored + (missing * 3 if pts is None else 0.0)
        roots = []
        for slot, r in enumerate(used[1:]):
            if r is None or pts is None:
                c += missing if r is None else 0.0
                roots.append(0)
                continue
            fwd, rev = of_run[o][r]
            roots.append(0 if fwd <= rev else 1)
            low = fwd if fwd <= rev else rev
            # A stroke the person drew as this part costs no more than the part missing
            # (but then the rule's reading is not sure).
            c += min(low, missing)
            capped[id(pts)] = capped.get(id(pts), False) or low > missing
        if best is None or c < best[0]:
            best = (c, pts, roots)
    c, pts, roots = best
    rd = Reading("rule", c)
    rd.capped = capped[id(pts)]
    # Sure: the strokes drawn fit their parts (parts not drawn at all do not count).
    n_missing = sum(r is None for r in used) + (pts is None) * 2
    rd.sure = c - missing * n_missing <= settings.rule_sure_cost and not rd.capped
    if pts is not None:
        # As drawn: the figure phase decides which end is the head exactly as before
        # (drawing direction breaking ties), and orients the limbs to match.
        rd.torso, rd.torso_strokes = su.runs[trunk_run].pts, (0,)
    for slot, (role, r) in enumerate(zip(LimbRole, used[1:])):
        if r is not None:
            run = su.runs[r]
            rd.limbs[role] = run.pts if pts is None or roots[slot] == 0 else run.pts[::-1]
            rd.limb_strokes[role] = run.strokes
            rd.raws[role] = su.strokes[run.strokes[0]].raw
    return rd


def read_figure(strokes: Sequence[CleanStroke], n_strokes: int, settings: SketchSettings,
                size: float) -> tuple[Reading | None, Reading | None]:
    """The reading to use and the rule's reading (for messages).

    Parameters
    ----------
    strokes : the posture's usable cleaned strokes (their ``index`` is the drawing order)
    n_strokes : how many strokes the posture has (usable or not)
    size : float
        Figure size in px (touch tolerances are fractions of it).

    Returns
    -------
    chosen, rule : Reading or None
    """
    whole = _setup(strokes, settings, size, split=False)
    rule = rule_reading(whole, n_strokes, settings)
    if rule is not None and (rule.sure or not whole.runs):
        return rule, rule
    # Scribbles are never a part: left out before reading (the messages say why).
    su = _setup([st for st in strokes if not st.is_scribble], settings, size)
    inferred = infer_reading(su, settings)
    margin = settings.capped_rule_margin if rule is not None and rule.capped else settings.rule_margin
    if rule is not None and (inferred is None or rule.cost <= inferred.cost + margin):
        return rule, rule
    return inferred, rule
