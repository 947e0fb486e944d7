"""Phase 1 of sketch understanding: clean one pen stroke.

Non-finite and absurd samples are dropped, a pen at rest is thinned, and the stroke is
resampled evenly by arc length along the pen's samples (linearly between them; optionally
smoothed first by ``smoothing_passes`` of a [1, 2, 1] / 4 filter), from the pen's first
to its last sample: joints sit where the pen went down and up. Only positions are used:
time and pressure are not carried along.

All strokes of a posture are cleaned together (:func:`clean_strokes`): laid end to end in
one array, so that each step is one numpy operation for the posture, not one per stroke.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from sketchmo.core.errors import SketchmoError
from sketchmo.core.io.strokelog import Stroke
from sketchmo.core.sketch.settings import SketchSettings
from sketchmo.core.sketch.curves import lengths_and_resampled, norms, turning_angle_deg

#: Larger |coordinates| (px) are not a drawing (arithmetic on them would overflow).
MAX_COORD = 1e6
#: Most points a resampled stroke gets: a scribble across the canvas must not cost seconds
#: (the corner fit is quadratic in it).
MAX_POINTS = 400
#: Strokes of fewer samples are not smoothed (their samples are their corners).
_MIN_SMOOTH_SAMPLES = 4


#: A scribble: its path is this many times its extent, or it turns this many degrees in all
#: (a drawn circle is about 2.2 times its extent and turns 360 degrees).
SCRIBBLE_PATH = 2.5
SCRIBBLE_TURN_DEG = 720.0
#: Points the turning is measured on (coarse: a shaky line must not add up to turns).
_TURN_POINTS = 16


class SketchError(SketchmoError, ValueError):
    """Input that cannot be a stroke list at all (wrong type / shape)."""


def as_points(stroke: Any) -> np.ndarray:
    """A stroke's samples as an (n, 2) float array (a :class:`Stroke` or an array)."""
    if (type(stroke) is np.ndarray and stroke.dtype == np.float64 and stroke.ndim == 2
            and stroke.shape[1] == 2):
        return stroke               # already one (the labeller passes its strokes twice)
    if isinstance(stroke, Stroke):
        return np.asarray(stroke.xy, dtype=np.float64)
    try:
        xy = np.asarray(stroke, dtype=np.float64)
    except (TypeError, ValueError):
        raise SketchError("a stroke must be a Stroke or an (n, 2) array of points") from None
    if xy.ndim != 2 or xy.shape[1] < 2:
        if xy.size == 0:
            return np.zeros((0, 2))
        raise SketchError(f"a stroke must have shape (n, 2), not {xy.shape}")
    return xy[:, :2]


def _smooth_resample_many(xy: np.ndarray, first: np.ndarray, counts: np.ndarray,
                          step: float, passes: int, steps: np.ndarray | None = None
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smooth and resample many strokes laid end to end in one array (see
    :func:`smooth_resample`).

    Parameters
    ----------
    xy : array, shape (N, 2)
        The strokes' samples, one stroke after the other.
    first, counts : arrays of int, shape (S,)
        Where each stroke starts in ``xy`` and how many samples it has (at least 2).
    step : float
        Resampling step in px.
    passes : int
        Passes of the [1, 2, 1] / 4 filter (strokes of 4 samples or more).
    steps : array, shape (N,), optional
        ``steps[i]``: the length of the step ``xy[i - 1]`` -> ``xy[i]`` (any value at
        a stroke's start), if the caller has them: used when not smoothing.

    Returns
    -------
    pts : array, shape (M, 2)
        The resampled strokes, one after the other.
    out_first : array of int, shape (S,)
        Where each starts in ``pts``.
    lengths : array, shape (S,)
        Arc length of each resampled stroke.
    """
    last = first + counts - 1
    sm = xy
    if passes > 0:
        inner = np.ones(len(xy), dtype=bool)      # smoothed: not an end, stroke long enough
        inner[first] = inner[last] = False
        inner[np.repeat(counts < _MIN_SMOOTH_SAMPLES, counts)] = False
    for _ in range(passes):
        # Not the smoothing spline this replaced: no better on any measured way of
        # drawing (bench_drawing.py, bench_sketch.py), and numpy only (splprep cost
        # 0.2 ms a stroke and scipy.interpolate 0.15 s of a CLI start).
        nxt = sm.copy()
        nxt[1:-1] = 0.25 * (sm[:-2] + sm[2:]) + 0.5 * sm[1:-1]
        sm = np.where(inner[:, None], nxt, xy)
    # One arc-length axis for all: each stroke starts one unit after the previous ends.
    if passes == 0 and steps is not None:
        seg = steps.copy()
    else:
        seg = np.empty(len(sm))
        seg[1:] = norms(sm[1:] - sm[:-1])
    seg[first] = 1.0                        # first[0] is 0
    along = np.add.accumulate(seg)
    total = along[last] - along[first]
    m = np.minimum(np.maximum(np.ceil(total / max(step, 1e-6) - 1e-9).astype(np.intp) + 1, 2),
                   MAX_POINTS)
    out_first = np.zeros(len(m), dtype=np.intp)
    np.add.accumulate(m[:-1], out=out_first[1:])
    # Methods, not np.repeat / np.sum: the same C code without a Python wrapper a call.
    k = np.arange(int(np.add.reduce(m))) - out_first.repeat(m)     # index within its stroke
    targets = along[first].repeat(m) + k * (total / (m - 1)).repeat(m)
    out_last = out_first + m - 1
    targets[out_last] = along[last]
    pts = np.empty((len(targets), 2))
    pts[:, 0] = np.interp(targets, along, sm[:, 0])
    pts[:, 1] = np.interp(targets, along, sm[:, 1])
    pts[out_first], pts[out_last] = xy[first], xy[last]     # exactly the pen's ends
    d = np.empty(len(pts))
    d[0] = 0.0
    d[1:] = norms(pts[1:] - pts[:-1])
    d[out_first] = 0.0
    lengths = np.add.reduceat(d, out_first)
    return pts, out_first, lengths


def smooth_resample(xy: np.ndarray, step: float, passes: int = 0) -> np.ndarray:
    """Resample a stroke evenly by arc length, optionally smoothed first.

    Parameters
    ----------
    xy : array, shape (n, 2), n >= 2
        Finite samples, consecutive duplicates removed.
    step : float
        Resampling step in pixels.
    passes : int
        Passes of a [1, 2, 1] / 4 filter over the samples, the ends kept (none with 3
        samples or fewer: they are the stroke's corners).

    Returns
    -------
    array, shape (m, 2), m >= 2
        From ``xy[0]`` to ``xy[-1]``, ``step`` apart or a little less (at most
        :data:`MAX_POINTS` points).
    """
    xy = np.asarray(xy, dtype=np.float64)
    return _smooth_resample_many(xy, np.array([0]), np.array([len(xy)]), step, passes)[0]


def _thin_dropped(xs: list[float], ys: list[float], first: int, n: int, short: list[int],
                  gap: float) -> list[int]:
    """The samples :func:`thin` drops from the stroke ``xs, ys[first:first + n]`` (its
    coordinates as two lists: one list a column converts several times faster than a list
    of pairs).

    ``short`` lists (increasing) the indices i of that stroke's samples less than ``gap``
    from sample i - 1 (the only ones that can be dropped, or that follow a dropped one).
    Python floats: a numpy scalar per sample costs more than the test.
    """
    end = first + n
    dropped: list[int] = []
    at, i, prev_kept, n_short = 0, first + 1, True, len(short)
    lx = ly = 0.0
    while i < end:
        if prev_kept:
            # After a kept sample every sample a full gap from its predecessor is kept:
            # jump to the next short step.
            while at < n_short and short[at] < i:
                at += 1
            if at == n_short:
                break
            i = short[at]
            lx, ly = xs[i - 1], ys[i - 1]
        x, y = xs[i], ys[i]
        if abs(x - lx) + abs(y - ly) >= gap:
            lx, ly, prev_kept = x, y, True
        else:
            dropped.append(i)
            prev_kept = False
        i += 1
    if n > 1 and dropped and dropped[-1] == end - 1:
        # The stroke's end matters more than the sample before it: it replaces it
        # (keeping both, a hair apart, makes a wild last step).
        gone = set(dropped)
        j = end - 2
        while j in gone:
            j -= 1
        dropped.pop()
        if j > first:
            dropped.append(j)
        else:
            x0, y0, x1, y1 = xs[first], ys[first], xs[end - 1], ys[end - 1]
            if math.hypot(x1 - x0, y1 - y0) <= 1e-6:
                dropped.append(end - 1)
        dropped.sort()
    return dropped


def thin(xy: np.ndarray, gap: float) -> np.ndarray:
    """Mask keeping a sample only if it is at least ``gap`` px (city block) from the last
    kept one, and always the last: a pen at rest jitters in place.

    Parameters
    ----------
    xy : array, shape (n, 2)

    Returns
    -------
    array of bool, shape (n,)
    """
    keep = np.ones(len(xy), dtype=bool)
    if len(xy) < 2:
        return keep
    short = (np.flatnonzero(np.abs(xy[1:] - xy[:-1]).sum(axis=1) < gap) + 1).tolist()
    if short:
        xs, ys = xy[:, :2].T.tolist()
        keep[_thin_dropped(xs, ys, 0, len(xy), short, gap)] = False
    return keep


@dataclass
class CleanStroke:
    """One cleaned stroke.

    Attributes
    ----------
    index : int
        Position in the posture (0 = first drawn).
    pts : array, shape (m, 2)
        Evenly resampled (smoothed first only with smoothing_passes > 0), in drawing order; a single point for a dot.
    length : float
        Arc length of ``pts``, px (0 for a dot).
    raw : array, shape (n, 2)
        The finite, thinned pen samples.
    peers : list of CleanStroke, optional
        The posture's strokes (this one included): the first asked whether it is a
        scribble answers for all of them in one pass. Lazily: a rule drawing the reader
        is sure of never asks (deciding it for every posture cost 12 % of a rule
        drawing's labelling).
    """

    index: int
    pts: np.ndarray
    length: float
    raw: np.ndarray
    peers: list["CleanStroke"] | None = field(default=None, repr=False, compare=False)
    _scribble: bool | None = field(default=None, repr=False, compare=False)

    @property
    def is_dot(self) -> bool:
        return self.length <= 0.0

    @property
    def is_scribble(self) -> bool:
        """Far more path than extent, or turning round and round: not a body part."""
        if self._scribble is None:
            mark_scribbles(self.peers or [self])
        return bool(self._scribble)


def mark_scribbles(strokes: Sequence[CleanStroke]) -> None:
    """Decide :attr:`CleanStroke.is_scribble` of many strokes in one pass: its path
    (:data:`SCRIBBLE_PATH`) and turning (:data:`SCRIBBLE_TURN_DEG`, measured on
    :data:`_TURN_POINTS` evenly spaced points) against its extent."""
    lines = [st for st in strokes if st._scribble is None and not st.is_dot]
    for st in strokes:
        if st.is_dot:
            st._scribble = False
    if not lines:
        return
    counts = [len(st.pts) for st in lines]
    every = np.concatenate([st.pts for st in lines])
    first = np.zeros(len(lines), dtype=np.intp)
    np.add.accumulate(counts[:-1], out=first[1:])
    extent = norms(np.maximum.reduceat(every, first) - np.minimum.reduceat(every, first))
    turn = turning_angle_deg(lengths_and_resampled([st.pts for st in lines], _TURN_POINTS)[1])
    length = np.array([st.length for st in lines])
    flags = ((length > SCRIBBLE_PATH * np.maximum(extent, 1e-6))
             | (turn.sum(axis=-1) > SCRIBBLE_TURN_DEG)).tolist()
    for st, flag in zip(lines, flags):
        st._scribble = flag


def clean_strokes(strokes: Sequence[Any], settings: SketchSettings, min_len: float,
                  warns: list[str]) -> list[CleanStroke | None]:
    """Clean the strokes of one posture; None (with a warning) for one without usable
    samples.

    A stroke shorter than ``min_len`` px comes back as a dot (one point: its mean), which
    the figure reader may take as a head; it does not warn here.

    Parameters
    ----------
    strokes : sequence of Stroke or array (n, 2)
    settings : SketchSettings
    min_len : float
    warns : list of str
        Warnings are appended to it.

    Returns
    -------
    list of CleanStroke or None, one per stroke
    """
    gap = settings.min_sample_gap_px
    xys = [as_points(stroke) for stroke in strokes]
    with np.errstate(invalid="ignore"):
        # One test for the posture; stroke by stroke only when something is wrong.
        all_finite = (bool(xys) and all(len(xy) for xy in xys)
                      and bool((np.abs(np.concatenate(xys)) < MAX_COORD).all()))
    if not all_finite:
        for i, xy in enumerate(xys):
            with np.errstate(invalid="ignore"):
                finite = (np.abs(xy) < MAX_COORD).all(axis=1)
            if not finite.all():
                bad = int((~finite).sum())
                warns.append(f"stroke {i + 1}: {bad} sample{'s' if bad > 1 else ''} with "
                             f"invalid coordinates left out")
                xys[i] = xy = xy[finite]
            if len(xy) == 0:
                warns.append(f"stroke {i + 1} has no usable samples: draw it again")
    out: list[CleanStroke | None] = [None] * len(xys)
    todo = [i for i, xy in enumerate(xys) if len(xy)]
    if not todo:
        return out
    raws = [xys[i] for i in todo]
    counts = np.array([len(xy) for xy in raws])
    allxy = np.concatenate(raws)
    first = np.zeros(len(raws), dtype=np.intp)
    np.add.accumulate(counts[:-1], out=first[1:])
    # Thinning is sequential, but only strokes with a step shorter than the gap need it.
    step = np.empty(len(allxy))
    step[0] = np.inf
    step[1:] = np.add.reduce(np.abs(allxy[1:] - allxy[:-1]), axis=1)
    step[first] = np.inf
    short = (step < gap).nonzero()[0]
    if len(short):
        xs, ys = allxy.T.tolist()
        keep = np.ones(len(allxy), dtype=bool)
        which = np.searchsorted(first, short, side="right") - 1
        bounds = (which[1:] != which[:-1]).nonzero()[0] + 1
        short_list = short.tolist()
        for lo, hi in zip([0] + bounds.tolist(), bounds.tolist() + [len(short)]):
            k = int(which[lo])
            keep[_thin_dropped(xs, ys, int(first[k]), int(counts[k]), short_list[lo:hi],
                               gap)] = False
        allxy = allxy[keep]
        counts = np.add.reduceat(keep.astype(np.intp), first)
        first[1:] = np.add.accumulate(counts[:-1])
        ends = first.tolist() + [len(allxy)]
        raws = [allxy[a:b] for a, b in zip(ends[:-1], ends[1:])]
    seg = np.zeros(len(allxy))
    seg[1:] = norms(allxy[1:] - allxy[:-1])
    seg[first] = 0.0
    raw_len = np.add.reduceat(seg, first)
    lines = (raw_len >= min_len) & (counts >= 2)
    line_ids = lines.nonzero()[0]
    if len(line_ids):
        if len(line_ids) < len(raws):       # leave the dots out
            allxy = np.concatenate([raws[j] for j in line_ids.tolist()])
            first = np.zeros(len(line_ids), dtype=np.intp)
            np.add.accumulate(counts[line_ids][:-1], out=first[1:])
        pts, out_first, lengths = _smooth_resample_many(
            allxy, first, counts[line_ids], settings.resample_px,
            settings.smoothing_passes, seg if len(line_ids) == len(raws) else None)
        ends = out_first.tolist() + [len(pts)]
        for j, a, b, length in zip(line_ids.tolist(), ends[:-1], ends[1:], lengths.tolist()):
            out[todo[j]] = CleanStroke(todo[j], pts[a:b], length, raws[j])
    for j in (~lines).nonzero()[0].tolist():
        i = todo[j]
        out[i] = CleanStroke(i, raws[j].mean(axis=0, keepdims=True), 0.0, raws[j])
    peers = [st for st in out if st is not None]
    for st in peers:
        st.peers = peers
    return out
