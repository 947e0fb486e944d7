"""Phase 2a of sketch understanding: the strokes cut into the pieces a part may be made of.

Closed loops and dots are head candidates (:class:`Blob`). The other strokes are cut where
they cross each other, where another stroke's end touches them or they pass close by (a
merged-arms stroke at the trunk, an inverted-V legs stroke at the pelvis, a trunk at the
arms' starts), and at sharp corners, giving :class:`Piece` s; a part is a :class:`Run` of
consecutive pieces of one stroke.

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from sketchmo.core.sketch.clean import CleanStroke
from sketchmo.core.sketch.curves import (angle_between_deg, arc_length, distinct_rows,
                                         evenly_spaced, lengths_and_resampled,
                                         nearest_on_polylines, norm, norms, offsets, points_at,
                                         polyline_length, resample_count, segment_d2)

__all__ = ["Blob", "Piece", "Run", "away_from_figure", "comes_back", "cusps", "figure_eight_halves",
           "filled_dot", "find_blobs", "returning_runs", "runs_of", "skipped_apexes", "split_pieces",
           "without_return"]

#: Points a stroke is cut to when looking for crossings (enough for where, not for shape).
_CROSS_POINTS = 48
#: Points a stroke is cut to when telling how far from the others it is (a ground line's
#: points are then a fifth of a gap apart: near enough).
_AWAY_POINTS = 17
#: Segments per chunk of such a stroke (a divisor of _CROSS_POINTS): crossings and closest
#: points are looked for only between chunks whose boxes meet.
_CHUNK = 8


@dataclass
class Piece:
    """A stretch of one stroke between two cuts.

    Attributes
    ----------
    stroke : int
        The stroke's index in the posture.
    order : int
        Its place along the stroke (0 = where the pen went down).
    pts : array, shape (n, 2)
    length : float
    at_start : bool
        It ends where its stroke passes its own start (a figure-eight's pelvis, between
        its loops): no limb runs on through there.
    after_corner : bool
        It starts at a sharp corner of its stroke (:func:`cusps`: where a merged stroke
        turns from one limb into the other), not at a crossing or touch.
    """

    stroke: int
    order: int
    pts: np.ndarray
    length: float
    at_start: bool = False
    after_corner: bool = False


@dataclass
class Run:
    """Consecutive pieces of one stroke, read as one part.

    Attributes
    ----------
    pieces : tuple of int
        Indices into the posture's pieces.
    mask : int
        The same as a bit mask (bit i: piece i).
    pts : array, shape (n, 2)
    length : float
    key : (int, int)
        (stroke, first piece's order): drawing order.
    strokes : tuple of int
        The stroke it is part of.
    returns : (bool, bool)
        Read from its first point, and from its last: drawn on past where it turns back
        to the figure (a tree pose's foot brought back to the other leg). It is also read
        without its return (:func:`returning_runs`). A leg hip -> knee -> foot whose foot
        rests on the other leg turns back only read from the foot (the thigh then being
        the "return"): read from the hip it is a leg as drawn.
    through_start : bool
        It runs on through where its stroke passes its own start (a figure-eight's
        pelvis: one loop and on into the other): no limb does.
    return_cut : bool
        It is a run read without its return (:func:`returning_runs`): its pieces go on
        past its last point.
    """

    pieces: tuple[int, ...]
    mask: int
    pts: np.ndarray
    length: float
    key: tuple[int, int]
    strokes: tuple[int, ...]
    returns: tuple[bool, bool] = (False, False)
    through_start: bool = False
    return_cut: bool = False


@dataclass
class Blob:
    """A closed loop or a dot: a head candidate.

    Attributes
    ----------
    stroke : int
    centre : array, shape (2,)
    radius : float
        0 for a dot.
    mask : int
        The pieces of a loop (it may also be read as a limb), as a bit mask.
    spread : float
        How far its points' distance to its centre varies (std / mean; 0 for a dot and a
        true circle).
    """

    stroke: int
    centre: np.ndarray
    radius: float
    mask: int = 0
    spread: float = 0.0


def filled_dot(st: CleanStroke, tol: float) -> bool:
    """Is a stroke a dot filled in (a little scribble or coil no wider than half ``tol``,
    its path at least twice as long as it is wide), as a head is often drawn?"""
    return bool(0 < st.width <= 0.5 * tol and st.length >= 2.0 * st.width)


def find_blobs(strokes: Sequence[CleanStroke], tol: float, closure: float, spread: float,
               nested_ratio: float = 1.0) -> tuple[list[Blob], list[CleanStroke]]:
    """Dots and closed loops (head candidates), and the strokes that are not dots (loops
    included: a folded arm can look like one).

    A filled dot (:func:`filled_dot`) is a head candidate as a dot is. A loop's ends are
    closer than ``closure`` times its length (or half ``tol``), its box
    is not thin, it is longer than ``2 tol``, and its points are about as far from its
    centre all the way round (their distance to it varies by less than ``spread`` of its
    mean: a drawn circle or oval; a merged-arms stroke with the hands together is not
    one). Of two nested loops, the inner one at least ``nested_ratio`` of the outer's
    radius, only the inner is a head candidate: the outer is arms joined above the head
    (a tree pose's), not a head (eyes drawn in a head are far smaller).
    """
    blobs, lines = [], []
    for st in strokes:
        if st.is_dot:
            blobs.append(Blob(st.index, st.pts[0].copy(), 0.0))
            continue
        lines.append(st)
        lo, hi = st.box
        extent = st.extent
        if filled_dot(st, tol):
            # A dot filled in with a few turns of the pen: a head candidate as a dot is.
            blobs.append(Blob(st.index, 0.5 * (lo + hi), 0.5 * float(extent.max())))
            continue
        width, height = extent.tolist()
        closed = (norm(st.pts[-1] - st.pts[0]) < max(closure * st.length, 0.5 * tol)
                  and min(width, height) > 0.4 * max(width, height) and st.length > 2 * tol)
        if closed:
            # The box's centre: an open or overlapping stretch does not pull it over.
            centre = 0.5 * (lo + hi)
            r = norms(st.pts - centre)
            mean, std = float(r.mean()), float(r.std())
            # Round: about as far from its centre all the way (not hand-elbow-neck-...).
            if std < spread * mean:
                blobs.append(Blob(st.index, centre, mean, spread=std / mean))
    outer = {bl.stroke for bl in blobs for inner in blobs
             if inner is not bl and nested_ratio * bl.radius <= inner.radius < bl.radius
             and norm(inner.centre - bl.centre) < bl.radius}
    return [bl for bl in blobs if bl.stroke not in outer], lines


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


def cusps(pts: np.ndarray, s: np.ndarray, min_turn_deg: float, window: int = 3,
          min_chord: float = 0.0) -> list[list[float]]:
    """Arc lengths of sharp corners: local maxima of the turn between the chords ``window``
    points before and after (more points where that is shorter than ``min_chord``, up to a
    quarter of the stroke), turning at least ``min_turn_deg`` (an inverted V's apex).

    The chords are measured at the figure's scale (``min_chord``): a hand's tremor, a
    wiggle of a percent or two of the figure, turns a short chord by far more than the
    line does.

    Parameters
    ----------
    pts : array, shape (S, n, 2)
        S polylines of n points each, each evenly spaced.
    s : array, shape (S, n)
        Their cumulative arc lengths.
    min_turn_deg : float
    window : int
        Fewest points a chord spans.
    min_chord : float
        Shortest chord, px.

    Returns
    -------
    list of S lists of float
    """
    return _peaks(*_chord_turns(pts, s, window, min_chord), s, min_turn_deg)


def _chord_turns(pts: np.ndarray, s: np.ndarray, window: int, min_chord: float
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The turn (degrees) at each point of :func:`cusps`'s polylines, shape (S, n), 0
    where the chords do not fit, and where they fit (bool, shape (S, n))."""
    n = pts.shape[1]
    step = s[:, -1] / max(n - 1, 1)                                          # (S,)
    # A stroke shorter than four chords is measured with chords a quarter of its length (a
    # short folded arm still has its apex).
    # (np.minimum and np.maximum, not np.clip: its checks cost several times as much on
    # arrays this small.)
    spans = np.minimum(np.maximum(np.ceil(min_chord / np.maximum(step, 1e-12)), window),
                       max(window, (n - 1) // 4)).astype(int)
    at = np.arange(n)[None, :]                                               # (1, n)
    inside = (at - spans[:, None] >= 0) & (at + spans[:, None] <= n - 1)    # (S, n)
    before = np.maximum(at - spans[:, None], 0)
    after = np.minimum(at + spans[:, None], n - 1)
    rows = np.arange(len(pts))[:, None]
    a = pts - pts[rows, before]                                              # (S, n, 2)
    b = pts[rows, after] - pts
    cos = ((a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1])
           / np.maximum(norms(a) * norms(b), 1e-12))
    turn = np.where(inside, np.degrees(np.arccos(np.minimum(np.maximum(cos, -1.0), 1.0))), 0.0)
    return turn, inside


def _peaks(turn: np.ndarray, inside: np.ndarray, s: np.ndarray, min_turn_deg: float
           ) -> list[list[float]]:
    """Arc lengths ``s`` (S, n) of the local maxima of ``turn`` (:func:`_chord_turns`)
    turning at least ``min_turn_deg``, per polyline."""
    # A local maximum: never at an end, where the chords do not fit.
    peak = np.zeros(turn.shape, dtype=bool)
    peak[:, 1:-1] = (turn[:, 1:-1] >= turn[:, :-2]) & (turn[:, 1:-1] >= turn[:, 2:])
    peak &= inside & (turn >= min_turn_deg)
    return [s[i][peak[i]].tolist() for i in range(len(turn))]


def _chunk_boxes(coarse: np.ndarray, s: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The coarse strokes cut into chunks of :data:`_CHUNK` segments (neighbours share an
    end point), and each chunk's box.

    Parameters
    ----------
    coarse : array, shape (S, n, 2)
        Strokes of one point count n (a multiple of _CHUNK, plus 1).
    s : array, shape (S, n)
        Their cumulative arc lengths.

    Returns
    -------
    at : array of int, shape (C, _CHUNK + 1)
        Each chunk's point indices.
    chunks, chunk_s : arrays, shape (S, C, _CHUNK + 1, 2) and (S, C, _CHUNK + 1)
    lo, hi : arrays, shape (S, C, 2)
        The chunks' boxes, grown by 1e-9 px.
    """
    n_chunks = (coarse.shape[1] - 1) // _CHUNK
    at = np.arange(n_chunks)[:, None] * _CHUNK + np.arange(_CHUNK + 1)[None]
    chunks, chunk_s = coarse[:, at], s[:, at]
    return at, chunks, chunk_s, chunks.min(axis=2) - 1e-9, chunks.max(axis=2) + 1e-9


def _crossing_cuts(coarse: np.ndarray, s: np.ndarray, ks: np.ndarray, ms: np.ndarray,
                   near: float, tol: float, cuts_of: list[list[float]]) -> None:
    """Add to ``cuts_of`` where the stroke pairs ``(ks[p], ms[p])`` cross, and where the
    two come closest if that is within ``near`` (an arms stroke passing beside the trunk).

    Only chunks whose boxes overlap can cross, and only chunks whose boxes come within
    ``near`` and no farther apart than the closest of the chunks' end points (an upper
    bound of the closest distance) can hold the closest points: most segment pairs are
    never looked at.

    Parameters
    ----------
    coarse : array, shape (S, n, 2)
        The strokes, each resampled to the same point count.
    s : array, shape (S, n)
        Their cumulative arc lengths.
    ks, ms : arrays of int, shape (P,)
        Pairs of strokes whose boxes grown by ``near`` meet.
    near : float
    tol : float
        Touch distance: crossings between which the two stay this close are where they
        run together (:func:`_meeting_crossings`).
    cuts_of : list of S lists of float
        Per stroke, the arc lengths to cut at.
    """
    at, chunks, chunk_s, clo, chi = _chunk_boxes(coarse, s)
    lo_k, hi_k = clo[ks][:, :, None], chi[ks][:, :, None]                  # (P, C, 1, 2)
    lo_m, hi_m = clo[ms][:, None], chi[ms][:, None]                        # (P, 1, C, 2)
    # How far apart two chunks' boxes are in x and in y: 0 in both where they overlap
    # (one array op for both tests: numpy's reductions over a last axis of 2 are slow).
    gap = np.maximum(np.maximum(lo_m - hi_k, lo_k - hi_m), 0.0)            # (P, C, C, 2)
    gap_x, gap_y = gap[..., 0], gap[..., 1]
    p_i, ca, cb = np.nonzero((gap_x == 0) & (gap_y == 0))
    if len(p_i):
        hit, on_k, on_m = _crossings(chunks[ks[p_i], ca], chunks[ms[p_i], cb],
                                     chunk_s[ks[p_i], ca], chunk_s[ms[p_i], cb])
        of_pair: dict[int, list[tuple[float, float]]] = {}
        for p, x, y in zip(p_i[hit].tolist(), on_k.tolist(), on_m.tolist()):
            of_pair.setdefault(p, []).append((x, y))
        for p, hits in of_pair.items():
            k, m = int(ks[p]), int(ms[p])
            for x, y in _meeting_crossings(coarse[k], s[k], coarse[m], hits, tol):
                cuts_of[k].append(x)
                cuts_of[m].append(y)
    gap2 = gap_x * gap_x + gap_y * gap_y                                   # (P, C, C)
    chunk_ends = coarse[:, ::_CHUNK]                                       # (S, C+1, 2)
    ends_k, ends_m = chunk_ends[ks], chunk_ends[ms]                        # (P, C+1, 2)
    rx = ends_k[:, :, None, 0] - ends_m[:, None, :, 0]
    ry = ends_k[:, :, None, 1] - ends_m[:, None, :, 1]
    bound = (rx * rx + ry * ry).reshape(len(ks), -1).min(axis=1)           # (P,)
    p_i, ca, cb = np.nonzero((gap2 < near * near) & (gap2 <= bound[:, None, None]))
    if len(p_i):
        _closest_cuts(coarse, s, at, chunks, ks[p_i], ms[p_i], ca, cb, near, cuts_of)


def _meeting_crossings(a: np.ndarray, s_a: np.ndarray, b: np.ndarray,
                       hits: list[tuple[float, float]], tol: float) -> list[tuple[float, float]]:
    """The crossings of two strokes less those where the two run together: of consecutive
    crossings (along ``a``) between which ``a`` stays within ``tol`` of ``b``, only the
    first and the last, where they meet and part (a shaky arm hanging along the trunk
    crosses it again and again in between).

    Parameters
    ----------
    a, b : arrays, shape (n, 2)
        The two strokes' coarse points.
    s_a : array, shape (n,)
        ``a``'s cumulative arc lengths.
    hits : list of (float, float)
        Each crossing's arc length along ``a`` and along ``b``.
    tol : float
        Touch distance, px.

    Returns
    -------
    list of (float, float)
    """
    if len(hits) < 2:
        return hits
    hits = sorted(hits)
    along = np.array([x for x, _ in hits])
    # Each coarse point of ``a`` near ``b`` or not; a stretch between two crossings runs
    # together if all of its points are.
    close = norms(a[:, None] - b[None]).min(axis=1) < tol                  # (n,)
    first_after = np.searchsorted(s_a, along[:-1], side="right")
    last_before = np.searchsorted(s_a, along[1:], side="left")
    together = [bool(close[i:j].all()) for i, j in zip(first_after.tolist(), last_before.tolist())]
    inside = [i > 0 and together[i - 1] and i < len(together) and together[i]
              for i in range(len(hits))]
    return [h for h, drop in zip(hits, inside) if not drop]


def _closest_cuts(coarse: np.ndarray, s: np.ndarray, at: np.ndarray, chunks: np.ndarray,
                  k: np.ndarray, m: np.ndarray, ca: np.ndarray, cb: np.ndarray, near: float,
                  cuts_of: list[list[float]]) -> None:
    """Add to ``cuts_of`` where strokes ``k[h]`` and ``m[h]`` (H chunk pairs: chunk
    ``ca[h]`` of the one, ``cb[h]`` of the other, see :func:`_chunk_boxes`) come closest,
    per stroke pair, if that is within ``near``: the closest points of the whole strokes
    (of equal distances, the first)."""
    n_pts = coarse.shape[1]
    a, b = chunks[k, ca], chunks[m, cb]                                    # (H, c+1, 2)
    ex = a[:, :, None, 0] - b[:, None, :, 0]
    ey = a[:, :, None, 1] - b[:, None, :, 1]
    d2 = (ex * ex + ey * ey).reshape(len(k), -1)
    # The first closest in a chunk pair is the first in the whole strokes' order too: a
    # chunk's points are in the stroke's order.
    closest = d2.argmin(axis=1)
    low = d2[np.arange(len(k)), closest]
    on_a, on_b = np.divmod(closest, _CHUNK + 1)                          # (H,)
    # The flat index (i * n_pts + j) the whole-stroke argmin would give.
    flat = at[ca, on_a] * n_pts + at[cb, on_b]
    pair = k * len(coarse) + m
    order = np.lexsort((flat, low, pair))
    sorted_pair = pair[order]
    first = order[np.concatenate([[True], sorted_pair[1:] != sorted_pair[:-1]])]  # per pair
    for h in first[low[first] < near * near].tolist():
        i, j = divmod(int(flat[h]), n_pts)
        cuts_of[k[h]].append(float(s[k[h], i]))
        cuts_of[m[h]].append(float(s[m[h], j]))


def _touch_cuts(lines: Sequence[CleanStroke], tol: float) -> list[list[float]]:
    """Per stroke, the arc lengths where another stroke's end is within ``tol`` of it."""
    n_max = max(len(st.pts) for st in lines)
    # Padded to one length with their last point (a segment of length 0).
    polys = np.array([np.concatenate([st.pts, np.repeat(st.pts[-1:], n_max - len(st.pts), axis=0)])
                      for st in lines])
    ends = np.array([p for st in lines for p in (st.pts[0], st.pts[-1])])     # (2S, 2)
    owner = np.repeat(np.arange(len(lines)), 2)
    d_end, s_end = nearest_on_polylines(ends, polys)                        # (S, 2S)
    touch = (d_end < tol) & (owner[None, :] != np.arange(len(lines))[:, None])
    return [s_end[k][touch[k]].tolist() for k in range(len(lines))]


def skipped_apexes(raw: np.ndarray, length: float, min_step: float, min_turn_deg: float,
                   min_share_deg: float) -> list[tuple[float, float]]:
    """The pen steps of a stroke across which it turns at least ``min_turn_deg`` over the
    two corners either end, both turning the same way and each at least
    ``min_share_deg``, that step and its neighbours each at least ``min_step`` long: a
    stroke sampled rarely (a slow frame loop) that skipped its apex (both legs in one
    stroke, the hips between two samples) turns there in two parts (a sampled apex turns
    at its sample, the corners beside it little).

    Parameters
    ----------
    raw : array, shape (n, 2)
        The pen samples.
    length : float
        The stroke's length, px (arc lengths are scaled to it).
    min_step, min_turn_deg, min_share_deg : float

    Returns
    -------
    list of (float, float)
        Per such step, the arc length of its middle and half its length.
    """
    if len(raw) < 4:
        return []
    steps = raw[1:] - raw[:-1]                                               # (n - 1, 2)
    step_len = norms(steps)
    long = step_len >= min_step
    # Step i + 1 between the corners at samples i + 1 and i + 2.
    long_three = long[:-2] & long[1:-1] & long[2:]
    if not long_three.any():
        return []                       # sampled often enough: no step to look at
    heading = np.degrees(np.arctan2(steps[:, 1], steps[:, 0]))
    turn = (heading[1:] - heading[:-1] + 180.0) % 360.0 - 180.0             # (n - 2,)
    found = (long_three & (np.sign(turn[:-1]) == np.sign(turn[1:]))
             & (np.abs(turn[:-1] + turn[1:]) >= min_turn_deg)
             & (np.minimum(np.abs(turn[:-1]), np.abs(turn[1:])) >= min_share_deg))
    if not found.any():
        return []
    s = arc_length(raw)
    scale = length / max(float(s[-1]), 1e-12)
    return [(float(0.5 * (s[i + 1] + s[i + 2]) * scale), float(0.5 * step_len[i + 1] * scale))
            for i in np.flatnonzero(found)]


def _onto_bends(cuts: list[float], bends: list[float], reach: float) -> list[float]:
    """Touch cuts (arc lengths along a stroke) moved onto the nearest of its bends
    (arc lengths) within ``reach`` px: a trunk whose top pokes into an arms-up V touches
    the V beside its apex, but meets it at the apex (the shoulders), which a V of arms
    raised at 45 degrees turns too little to be cut at (``cusp_deg``)."""
    out = []
    for c in cuts:
        near = [b for b in bends if abs(b - c) < reach]
        out.append(min(near, key=lambda b: abs(b - c)) if near else c)
    return out


def _cut_stroke(st: CleanStroke, s_st: np.ndarray, cuts: list[float], apex: list[float],
                min_piece: float, passes_start: Sequence[float] = ()) -> list[Piece]:
    """The pieces of one stroke (``s_st``: the cumulative arc length of its points, shape
    (n,)) cut at arc lengths ``cuts`` and at its sharp corners ``apex``; no piece shorter
    than ``min_piece``. A piece ending within ``min_piece`` of an arc length
    ``passes_start`` (where the stroke passes its start: one of ``cuts``) is marked
    ``at_start``."""
    # A sharp corner is where a merged stroke turns from one limb into the other (an
    # inverted V's apex): a touch or crossing cut beside it would leave the apex, and a
    # stub of the other limb, on one of them.
    if apex:                    # (most strokes have none: no test per cut then)
        cuts = [c for c in cuts if not any(abs(a - c) < min_piece for a in apex)]
    cuts = sorted(cuts + apex)
    bounds = [0.0]
    for c in cuts:
        if min_piece < c < st.length - min_piece and c - bounds[-1] >= min_piece:
            bounds.append(float(c))
    bounds.append(st.length)
    # Each piece's part of the stroke, its end points interpolated at the cuts.
    at = points_at(st.pts, s_st, np.array(bounds))
    after = np.searchsorted(s_st, bounds, side="right").tolist()   # first point past a cut
    before = np.searchsorted(s_st, bounds, side="left").tolist()   # first point at or past it
    return [Piece(st.index, j, np.concatenate([at[j:j + 1], st.pts[after[j]:before[j + 1]],
                                               at[j + 1:j + 2]]), s1 - s0,
                  bool(passes_start) and j < len(bounds) - 2
                  and any(abs(s1 - c) < min_piece for c in passes_start),
                  s0 in apex)
            for j, (s0, s1) in enumerate(zip(bounds[:-1], bounds[1:]))]


def _on_strokes(cuts_of: list[list[float]], s: np.ndarray, lengths: np.ndarray
                ) -> list[list[float]]:
    """Arc lengths along the coarse strokes (per stroke) as arc lengths along the strokes
    themselves, where they are cut. The coarse points are evenly spaced along each
    stroke, but a tremor's wiggles, cut short between them, make the stroke itself up to
    a quarter longer: a corner found at 200 px along the coarse stroke lies near 250 px
    along the stroke.

    Parameters
    ----------
    cuts_of : list of S lists of float
    s : array, shape (S, n)
        The coarse strokes' cumulative arc lengths.
    lengths : array, shape (S,)
        The strokes' own lengths.
    """
    along = evenly_spaced(1.0, s.shape[1])[None, :] * lengths[:, None]            # (S, n)
    return [np.interp(cuts, s[k], along[k]).tolist() if cuts else []
            for k, cuts in enumerate(cuts_of)]


def split_pieces(lines: Sequence[CleanStroke], tol: float, min_piece: float,
                 near_factor: float, cusp_deg: float = 180.0, cusp_chord: float = 0.0,
                 dip: float = 0.0, bend_deg: float = 180.0, share_deg: float = 180.0
                 ) -> list[Piece]:
    """Cut strokes where they cross each other, where another stroke's end touches them or
    it passes close by (within ``near_factor`` times ``tol``), and at sharp corners
    (turning ``cusp_deg`` or more between chords at least ``cusp_chord`` long:
    :func:`cusps`).

    Parameters
    ----------
    lines : sequence of CleanStroke
        Strokes that are not dots.
    tol : float
        Touch distance, px.
    min_piece : float
        No piece is shorter than this (px).
    near_factor : float
    cusp_deg : float
    cusp_chord : float
        Px.
    dip : float
        A closed stroke is also cut where it comes back this close to its start
        (:func:`_return_cut_of`: a figure-eight drawn round at the pelvis).
    bend_deg : float
        A cut where another stroke's end touches moves onto a bend turning at least this
        much within ``min_piece`` of it (:func:`_onto_bends`).
    share_deg : float
        A pen step whose two corners turn ``cusp_deg`` together, each at least this much,
        is cut in its middle (:func:`skipped_apexes`). 180 = never.

    Returns
    -------
    list of Piece
        Stroke by stroke, each stroke's pieces in drawing order.
    """
    if not lines:
        return []
    # _CROSS_POINTS segments each (what resampling at a length / _CROSS_POINTS step gives).
    lengths, coarse = lengths_and_resampled([st.pts for st in lines], _CROSS_POINTS + 1)
    s = np.concatenate([np.zeros((len(lines), 1)),
                        np.cumsum(norms(coarse[:, 1:] - coarse[:, :-1]), axis=1)], axis=1)
    near = near_factor * tol
    lo, hi = coarse.min(axis=1) - near, coarse.max(axis=1) + near
    # Strokes whose boxes (grown by the near distance) do not overlap never meet.
    meet = (lo[:, None] <= hi[None]).all(-1) & (lo[None] <= hi[:, None]).all(-1)
    ks, ms = np.nonzero(np.triu(meet, 1))
    turn, inside = _chord_turns(coarse, s, 3, cusp_chord)
    apexes = _on_strokes(_peaks(turn, inside, s, cusp_deg), s, lengths)
    # A rarely sampled stroke's apex skipped between two samples (often too flat a turn
    # for a cusp at the figure's scale): cut in the middle of its step, not at a cusp
    # found at one of the step's samples.
    for k, st in enumerate(lines):
        for middle, half in skipped_apexes(st.raw, st.length, min_piece, cusp_deg, share_deg):
            apexes[k] = [a for a in apexes[k] if abs(a - middle) > half + min_piece] + [middle]
    cuts_of = _touch_cuts(lines, tol)
    if bend_deg < cusp_deg:
        # Touched beside a bend, a stroke is cut at the bend (an arms-up V at its apex).
        bends = _on_strokes(_peaks(turn, inside, s, bend_deg), s, lengths)
        cuts_of = [_onto_bends(c, b, min_piece) for c, b in zip(cuts_of, bends)]
    crossing: list[list[float]] = [[] for _ in lines]
    if len(ks):
        _crossing_cuts(coarse, s, ks, ms, near, tol, crossing)
    crossing = _on_strokes(crossing, s, lengths)
    pieces = []
    for k, st in enumerate(lines):
        s_st = arc_length(st.pts)
        returns = _return_cut_of(st.pts, tol, dip, s_st)
        # A closed stroke passing its start in its middle is a figure-eight: its start,
        # middle and end are the pelvis, and no limb runs on through there.
        closed = norm(st.pts[-1] - st.pts[0]) < tol
        pieces += _cut_stroke(st, s_st, crossing[k] + cuts_of[k] + returns, apexes[k],
                              min_piece, returns if closed else ())
    return pieces


def comes_back(st: CleanStroke, tol: float) -> bool:
    """Does a stroke end (or, in its middle half, pass) within ``tol`` of where it
    started, reaching at least ``4 tol`` across: a loop, or a figure-eight of both legs
    (not a small scribble)?"""
    if len(st.pts) <= 2 or st.width < 4 * tol:
        return False
    return bool(norm(st.pts[-1] - st.pts[0]) < tol or _return_cut(st, tol))


def away_from_figure(lines: Sequence[CleanStroke], gap: float, small: float) -> set[int]:
    """The strokes drawn away from the figure: each no wider than ``small`` px and
    farther than ``gap`` px from every stroke of the figure, the group of strokes (each
    within ``gap`` of another of it) with the most ink. No reading could join them to it
    (a limb that far from the trunk costs more than a missing one), so the reader need
    not cut them into pieces (a doodle or a word beside the figure).

    Parameters
    ----------
    lines : sequence of CleanStroke
        Strokes that are not dots.
    gap, small : float
        Px.

    Returns
    -------
    set of int
        Their stroke indices.
    """
    if len(lines) < 2:
        return set()
    n = _AWAY_POINTS
    coarse = lengths_and_resampled([st.pts for st in lines], n)[1]            # (S, n, 2)
    # Each coordinate contiguous: arithmetic on a strided column costs half as much again.
    x, y = coarse[..., 0].ravel(), coarse[..., 1].ravel()                    # (S n,)
    dx = x[:, None] - x[None, :]                                             # (S n, S n)
    dy = y[:, None] - y[None, :]
    near = (dx * dx + dy * dy < gap * gap).reshape(len(lines), n, len(lines) * n)
    # A stroke's own points first: numpy reduces an axis with others after it several
    # times faster than a short last axis.
    near = near.any(axis=1).reshape(len(lines), len(lines), n).any(axis=2)   # (S, S)
    group = _groups(near)
    ink = np.bincount(group, weights=[st.length for st in lines])
    figure = int(np.argmax(ink))
    return {st.index for st, g in zip(lines, group.tolist())
            if g != figure and st.width <= small}


def _groups(near: np.ndarray) -> np.ndarray:
    """The connected groups of a symmetric "near" relation (bool, shape (S, S)): each
    node's group number, shape (S,)."""
    # Python lists: the few strokes of a drawing cost less than a numpy call per stroke.
    neighbours = [[j for j, is_near in enumerate(row) if is_near] for row in near.tolist()]
    group = [-1] * len(near)
    for start in range(len(near)):
        if group[start] >= 0:
            continue
        group[start] = start
        todo = [start]
        while todo:
            for j in neighbours[todo.pop()]:
                if group[j] < 0:
                    group[j] = start
                    todo.append(j)
    return np.array(group)


def _passes_start(pts: np.ndarray, tol: float, dip: float = 0.0) -> bool:
    """Does a polyline (shape (n, 2)) pass within ``tol`` of its start in its middle
    half (or, closed, come back as close as ``dip`` says: :func:`_return_cut_of`)?"""
    return bool(_return_cut_of(pts, tol, dip))


def _return_cut(st: CleanStroke, tol: float, dip: float = 0.0) -> list[float]:
    """Where a stroke comes back to where it started, in its middle half (a figure-eight
    of both legs passes the pelvis between them): that arc length, or none."""
    return _return_cut_of(st.pts, tol, dip)


def _return_cut_of(pts: np.ndarray, tol: float, dip: float = 0.0,
                   s: np.ndarray | None = None) -> list[float]:
    """:func:`_return_cut` of a polyline (shape (n, 2); ``s``: its cumulative arc length,
    shape (n,), if known) that goes at least ``2 tol`` away from its start (a short one is
    never cut).

    Its middle half passes within ``tol`` of its start; or the polyline is closed (ends
    within ``tol`` of its start) and its middle half comes back to less than ``dip``
    times as far from the start as it went before and after (a figure-eight drawn
    quickly: the turn at the pelvis between the two loops is cut round; a single loop
    does not come back in its middle).
    """
    if s is None:
        s = arc_length(pts)
    d = norms(pts - pts[0])
    # The arc length rises along the polyline: its middle half is one stretch of points,
    # from the first past a quarter of its length to the last before three quarters.
    total = float(s[-1])
    first = int(np.searchsorted(s, 0.25 * total, side="right"))
    end = int(np.searchsorted(s, 0.75 * total, side="left"))
    if d.max() < 2 * tol or end <= first:
        return []
    i = first + int(d[first:end].argmin())
    nearest = float(d[i])
    if nearest < tol:
        return [float(s[i])]
    closed = d[-1] < tol
    if closed and nearest < dip * min(d[:i + 1].max(), d[i:].max()):
        return [float(s[i])]
    return []


def figure_eight_halves(st: CleanStroke, tol: float, min_return: float, min_turn_deg: float,
                        dip: float = 0.0) -> tuple[np.ndarray, np.ndarray] | None:
    """Both legs of a figure-eight stroke (pelvis -> one leg's loop -> back past the pelvis
    -> the other's): the stroke cut where it passes its start in its middle half, each
    half without its return to the pelvis (:func:`without_return`; as drawn if it has
    none), both from the pelvis end; None if the stroke does not pass its start.

    Parameters
    ----------
    st : CleanStroke
    tol, min_return, min_turn_deg, dip : float
        As for :func:`returning_runs`.

    Returns
    -------
    (array, shape (m, 2), array, shape (k, 2)) or None
    """
    if not comes_back(st, tol):
        return None
    cut = _return_cut(st, tol, dip)
    if not cut:
        return None
    s = arc_length(st.pts)
    mid = points_at(st.pts, s, np.array(cut))
    halves = (np.concatenate([st.pts[s < cut[0]], mid]),
              np.concatenate([mid, st.pts[s > cut[0]]]))
    out = []
    for half in halves:
        kept = without_return(half, min_return, min_turn_deg, closed=True)
        out.append(half if kept is None else kept)
    return out[0], out[1]


def runs_of(pieces: Sequence[Piece], max_run: int) -> list[Run]:
    """Runs of consecutive pieces of one stroke: up to ``max_run`` of them, and any number
    from either end of the stroke (a trunk drawn on into a leg starts where the pen went
    down, however often the arms and a shaky line cut it)."""
    by_stroke: dict[int, list[int]] = {}
    for i, p in enumerate(pieces):
        by_stroke.setdefault(p.stroke, []).append(i)
    out = []
    for stroke, ids in by_stroke.items():
        for a in range(len(ids)):
            for b in range(a, len(ids)):
                if b - a + 1 > max_run and not (a == 0 or b == len(ids) - 1):
                    continue
                sel = ids[a:b + 1]
                pts = np.concatenate([pieces[sel[0]].pts] + [pieces[i].pts[1:] for i in sel[1:]])
                out.append(Run(tuple(sel), sum(1 << i for i in sel), pts,
                               sum(pieces[i].length for i in sel), (stroke, pieces[sel[0]].order),
                               (stroke,), through_start=any(pieces[i].at_start for i in sel[:-1])))
    return out


#: Points a limb drawn with a return (a leg loop, a tree pose's foot brought back) is cut
#: to when its knee and foot are looked for.
_RETURN_POINTS = 25


@functools.lru_cache(maxsize=4)
def _segments_and_points(n: int) -> tuple[np.ndarray, ...]:
    """Every segment ``a -> b`` (a < b) between two of ``n`` points, each point ``k`` it
    stands for in a fit (``a <= k <= b``), and the three segments of each two-corner fit.

    Returns
    -------
    seg_a, seg_b, count : int arrays, shape (n (n - 1) / 2,)
        Each segment's ends (``np.triu_indices`` order) and how many points it stands for.
    k : int array, shape (count.sum(),) = (n (n - 1) (n + 4) / 6,)
        Those points, segment by segment (about a sixth of all n**3 triples).
    starts : int array, shape (n (n - 1) / 2,)
        Where each segment's points start in ``k``.
    first, middle, last : int arrays, shape (F,)
        Per polyline start -> i -> j -> end (1 <= i < j <= n - 2, in (i, j) order), its
        three segments.
    """
    seg_a, seg_b = np.triu_indices(n, 1)
    count = seg_b - seg_a + 1
    starts = offsets(count)
    k = np.repeat(seg_a, count) + np.arange(int(count.sum())) - np.repeat(starts, count)
    index = np.zeros((n, n), dtype=np.intp)
    index[seg_a, seg_b] = np.arange(len(seg_a))
    middle = np.flatnonzero((seg_a >= 1) & (seg_b <= n - 2))
    return (seg_a, seg_b, count, k, starts, index[0, seg_a[middle]], middle,
            index[seg_b[middle], n - 1])


def _two_corner_fit(q: np.ndarray) -> tuple[int, int]:
    """The two corners (i < j) of the start -> q[i] -> q[j] -> end polyline that fits
    evenly spaced points ``q`` (shape (n, 2)) best (least squared distance of each point
    to its segment; of equal fits, the first in (i, j) order)."""
    seg_a, seg_b, count, k, starts, first, middle, last = _segments_and_points(len(q))
    x, y = q[:, 0], q[:, 1]
    ax, ay = x[seg_a], y[seg_a]
    d2 = segment_d2(x[k], y[k], np.repeat(ax, count), np.repeat(ay, count),
                    np.repeat(x[seg_b] - ax, count), np.repeat(y[seg_b] - ay, count))[0]
    on_segment = np.add.reduceat(d2, starts)                # per segment a-b: of points a..b
    cost = on_segment[first] + on_segment[middle] + on_segment[last]
    best = middle[cost.argmin()]
    return int(seg_a[best]), int(seg_b[best])


def _turn_deg(a: np.ndarray, b: np.ndarray) -> float:
    """How far direction ``b`` (shape (2,)) turns from ``a``, degrees (0 if either is 0)."""
    return angle_between_deg(a, b, 1e-9)


def without_return(pts: np.ndarray, min_return: float, min_turn_deg: float,
                   closed: bool = False
                   ) -> np.ndarray | None:
    """A limb drawn hip -> knee -> foot -> back (a leg loop, or a tree pose's foot brought
    back to the other leg) without its return: the polyline up to where it turns back at
    the foot (its second corner), or None if it does not turn back (the last stretch
    shorter than ``min_return`` or turning back less than ``min_turn_deg``).

    A ``closed`` limb (a loop: it comes back to its root) turns back at the foot, so its
    foot is the corner turning more: the best fit may spend its second corner on a return
    drawn round (a figure-eight's turn at the pelvis), or both on a foot drawn round.

    Parameters
    ----------
    pts : array, shape (n, 2)
        From the hip (or shoulder) end.
    min_return, min_turn_deg : float
    closed : bool

    Returns
    -------
    array, shape (m, 2), or None
    """
    if len(pts) < 4:
        return None
    q = resample_count(pts, _RETURN_POINTS)
    i, j = _two_corner_fit(q)
    return _cut_at_foot(pts, q, i, j, min_return, min_turn_deg, closed)


def _without_return_either_way(pts: np.ndarray, min_return: float, min_turn_deg: float
                               ) -> list[np.ndarray | None]:
    """:func:`without_return` of a polyline (shape (n, 2)) read from its first point and
    from its last, of one fit: the points reversed, the best fit is the same corners."""
    if len(pts) < 4:
        return [None, None]
    q = resample_count(pts, _RETURN_POINTS)
    if not _may_turn_back(q, min_turn_deg):
        return [None, None]                 # no foot to cut at, whatever the fit
    i, j = _two_corner_fit(q)
    last = _RETURN_POINTS - 1
    return [_cut_at_foot(pts, q, i, j, min_return, min_turn_deg),
            _cut_at_foot(pts[::-1], q[::-1], last - j, last - i, min_return, min_turn_deg)]


def _loop_fit(pts: np.ndarray) -> tuple[np.ndarray, int, int] | None:
    """A loop (shape (n, 2), root first) resampled as :func:`without_return` does
    (shape (:data:`_RETURN_POINTS`, 2)) and the corners of its best fit, or None for
    fewer than 4 points: read as an open limb or as a ``closed`` one, the fit is the same
    (:func:`_cut_at_foot` of it)."""
    if len(pts) < 4:
        return None
    q = resample_count(pts, _RETURN_POINTS)
    i, j = _two_corner_fit(q)
    return q, i, j


def _may_turn_back(q: np.ndarray, min_turn_deg: float) -> bool:
    """Whether two chords of a polyline (shape (n, 2)) may turn ``min_turn_deg`` or more
    from one to the other, as a foot that :func:`without_return` cuts at does: not when
    every step of it points within half that of the steps' mean direction (a chord is a
    sum of steps, so it does too). A test far cheaper than the corner fit it spares (a
    straight or gently bent limb touching the figure at both ends)."""
    steps = q[1:] - q[:-1]
    lengths = norms(steps)
    moving = lengths > 0
    unit = steps[moving] / lengths[moving, None]
    mean = unit.sum(axis=0)
    if norm(mean) < 1e-9:
        return True                         # no steps, or steps that cancel: the fit tells
    # A hair inside the cone: the foot's turn is compared with min_turn_deg as computed.
    inside = math.cos(math.radians(0.5 * min_turn_deg)) + 1e-6
    return bool((unit @ (mean / norm(mean))).min() < inside)


def _cut_at_foot(pts: np.ndarray, q: np.ndarray, i: int, j: int, min_return: float,
                 min_turn_deg: float, closed: bool = False) -> np.ndarray | None:
    """:func:`without_return` of ``pts`` (shape (n, 2)), resampled as ``q``
    (:data:`_RETURN_POINTS`, 2), whose best fit has its corners at ``q[i]`` and ``q[j]``."""
    at_j = _turn_deg(q[j] - q[i], q[-1] - q[j])
    foot_at = j
    if closed:
        at_i = _turn_deg(q[i] - q[0], q[j] - q[i])
        if at_i > at_j:
            foot_at, at_j = i, at_i
    if norm(q[-1] - q[foot_at]) < min_return or at_j < min_turn_deg:
        return None
    s = arc_length(pts)
    foot = s[-1] * foot_at / (_RETURN_POINTS - 1)
    keep = s < foot
    return np.concatenate([pts[keep], points_at(pts, s, foot)[None]])


def _unless_another_limb(cut: np.ndarray | None, pts: np.ndarray, stroke: int,
                        all_pts: np.ndarray, owner: np.ndarray, gap: float, tol: float
                        ) -> np.ndarray | None:
    """A limb ``pts`` (shape (n, 2), root first) cut without its return (``cut``, shape
    (m, 2), or None: :func:`without_return`), or None when the return is another limb: it
    turns back within ``gap`` px of another stroke's points (``all_pts``, shape (N, 2), of
    strokes ``owner``, shape (N,)) and runs on more than ``tol`` px (a shorter one is an
    overshoot past the shoulder or hip)."""
    if cut is None or polyline_length(pts) - polyline_length(cut) <= tol:
        return cut
    others = all_pts[owner != stroke]
    if len(others) and float(norms(others - cut[-1]).min()) < gap:
        return None
    return cut


def returning_runs(runs: Sequence[Run], pieces: Sequence[Piece], lines: Sequence[CleanStroke],
                   tol: float, min_return: float, min_turn_deg: float,
                   heads: frozenset[int] = frozenset(), dip: float = 0.0,
                   off_figure: float = 0.0) -> list[Run]:
    """The runs, those drawn with a return also as limbs without it
    (:func:`without_return`): runs whose both ends are on the figure (a loop's ends meet;
    a tree pose's foot comes back to the other leg), read from either end. A loop is only
    read without its return (its ends meet: it points nowhere), unless it is of one of the
    strokes ``heads`` (head candidates: read as they are).

    Parameters
    ----------
    runs, pieces : the posture's
    lines : its strokes that are not dots
    tol : float
        Touch distance, px.
    min_return : float
        The shortest return, px.
    min_turn_deg : float
        The least turn back at the foot (:func:`without_return`).
    heads : frozenset of int
    dip : float
        A run coming back this close to its start is read as its parts
        (:func:`_return_cut_of`).
    off_figure : float
        A limb turns back at least this many ``tol`` from the other strokes: a stroke
        turning back nearer and running on more than ``tol`` (a merged-arms stroke sampled
        rarely, its apex on the trunk) is two limbs meeting there, not one and its return
        (:func:`_unless_another_limb`).

    Returns
    -------
    list of Run
        The cut ones with the pieces (and mask) of the run they are cut from, after the
        others.
    """
    kept: list[Run] = []
    cut_runs: list[Run] = []
    # Only a run longer than 4 tol may have a return (most runs are shorter).
    long = [r for r in runs if r.length >= 4 * tol]
    if not long or not lines:
        return list(runs)
    # Which long run ends touch another stroke: all at once, each distinct (stroke, end)
    # once (runs of consecutive pieces share the points they were cut at).
    all_pts = np.concatenate([st.pts for st in lines])                       # (N, 2)
    owner = np.repeat([st.index for st in lines], [len(st.pts) for st in lines])
    ends = np.array([r.pts[[0, -1]] for r in long])                          # (L, 2, 2)
    stroke_ends = np.column_stack([np.repeat([r.strokes[0] for r in long], 2),
                                   ends.reshape(-1, 2)])                     # (2L, 3)
    distinct, which = distinct_rows(stroke_ends)                             # (D, 3)
    d = norms(distinct[:, None, 1:] - all_pts[None])                         # (D, N)
    own = owner[None, :] == distinct[:, :1]
    touches = (np.where(own, np.inf, d).min(axis=1) < tol)[which].reshape(-1, 2)
    loops = norms(ends[:, 0] - ends[:, 1]) < tol
    looks = iter(zip(loops.tolist(), touches.all(axis=1).tolist()))           # per long run
    gap = off_figure * tol
    for r in runs:
        if r.length < 4 * tol:
            kept.append(r)
            continue
        loop, touch = next(looks)
        # A limb never comes back through its root: a run passing its start (both loops
        # of a figure-eight, a loop and on) is read as its parts (the stroke is cut there).
        if not (loop or touch) or _passes_start(r.pts, tol, dip):
            kept.append(r)
            continue
        # A stroke turning back on the figure (a merged-arms stroke's apex on the trunk)
        # is two limbs meeting there, not one and its return.
        if loop:
            fit = _loop_fit(r.pts)
            cuts = [None if fit is None else _cut_at_foot(r.pts, *fit, min_return, min_turn_deg)]
        else:
            cuts = _without_return_either_way(r.pts, min_return, min_turn_deg)
        cuts = [_unless_another_limb(c, pts, r.strokes[0], all_pts, owner, gap, tol)
                for c, pts in zip(cuts, (r.pts, r.pts[::-1]))]
        uncut = not loop or r.strokes[0] in heads or all(c is None for c in cuts)
        if loop and cuts[0] is None:
            # A leg loop whose fit spent a corner on a foot or return drawn round, or a
            # folded arm (hand back at the shoulder): scoring tells them apart.
            as_closed = (None if fit is None else
                         _cut_at_foot(r.pts, *fit, min_return, min_turn_deg, closed=True))
            cuts.append(_unless_another_limb(as_closed, r.pts, r.strokes[0], all_pts, owner,
                                             gap, tol))
        cut_runs += [Run(r.pieces, r.mask, c, polyline_length(c), r.key, r.strokes,
                         through_start=r.through_start, return_cut=True)
                     for c in cuts if c is not None]
        if uncut:
            # A loop's ends meet: read from either, it turns back where it does.
            returns = ((any(c is not None for c in cuts),) * 2 if loop
                       else (cuts[0] is not None, cuts[1] is not None))
            kept.append(dataclasses.replace(r, returns=returns))
    return kept + cut_runs
