"""Phase 1 of sketch understanding: clean one pen stroke.

Non-finite and absurd samples are dropped, a pen at rest is thinned (:func:`thin`), and
the stroke is resampled evenly by arc length along the pen's samples (linearly between
them, :func:`~sketchmo.core.sketch.curves.resample_many`; optionally smoothed first by
``smoothing_passes`` of a [1, 2, 1] / 4 filter, :func:`smooth`), from the pen's first to
its last sample: joints sit where the pen went down and up. A shaky stroke (a hand's
tremor) is smoothed at the figure's scale (:func:`steadied`), and a figure-eight of both
legs begun round one loop is restarted at its crossing, the pelvis
(:func:`restarted_at_crossing`). A stroke too short to be a part becomes a dot, which may
be a head.
Only positions are used: time and pressure are not carried along.
"""
from __future__ import annotations

import bisect
import functools
import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from sketchmo.core.errors import SketchmoError
from sketchmo.core.io.strokelog import Stroke
from sketchmo.core.sketch.curves import (arc_length, lengths_and_resampled, norm, norms,
                                         offsets, points_at, polyline_length, resample,
                                         resample_count, resample_many, self_crossings,
                                         turning_angle_deg)
from sketchmo.core.sketch.settings import SketchSettings

__all__ = ["MAX_COORD", "MAX_POINTS", "CleanStroke", "SketchError", "as_points",
           "clean_strokes", "longest_straight", "restarted_at_crossing", "simplified", "smooth",
           "smooth_gaussian", "steadied", "thin", "thin_all"]

#: Larger |coordinates| (px) are not a drawing (arithmetic on them would overflow).
MAX_COORD = 1e6
#: Most points a resampled stroke gets: a scribble across the canvas must not cost seconds
#: (the corner fit is quadratic in it).
MAX_POINTS = 400
#: Strokes of fewer samples are not smoothed (their samples are their corners).
_MIN_SMOOTH_SAMPLES = 4
#: Points the turning is measured on (coarse: a shaky line must not add up to turns).
_TURN_POINTS = 16
#: Points a closed stroke is cut to when looking for where it crosses itself.
_CROSSING_POINTS = 64


class SketchError(SketchmoError, ValueError):
    """Input that cannot be a stroke list at all (wrong type / shape)."""


@dataclass(frozen=True, eq=False)
class CleanStroke:
    """One cleaned stroke.

    Attributes
    ----------
    index : int
        Position in the posture (0 = first drawn).
    pts : array, shape (m, 2)
        Evenly resampled (smoothed first only with smoothing_passes > 0, and after at the
        figure's scale if shaky: :func:`steadied`), in drawing order (a figure-eight from
        its crossing: :func:`restarted_at_crossing`); a single point (the samples' mean)
        for a dot.
    length : float
        Arc length of ``pts``, px (0 for a dot).
    raw : array, shape (n, 2)
        The finite, thinned pen samples.
    is_scribble : bool
        At the figure's scale, far more path than extent while turning back and forth, or
        turning round and round: not a body part (a tremor is no wiggle, a loop no scribble).
    box : (array, array), shapes (2,)
        Its bounding box: the least and the greatest x and y of ``pts`` (measured once, when
        not given: the reader asks for it at every step; :func:`clean_strokes` measures
        all strokes' boxes at once).
    """

    index: int
    pts: np.ndarray
    length: float
    raw: np.ndarray
    is_scribble: bool = False
    box: tuple[np.ndarray, np.ndarray] = None  # type: ignore[assignment]  # set below

    def __post_init__(self) -> None:
        if self.box is None:
            object.__setattr__(self, "box", (self.pts.min(axis=0), self.pts.max(axis=0)))

    @property
    def is_dot(self) -> bool:
        return self.length <= 0.0

    @property
    def extent(self) -> np.ndarray:
        """Its bounding box's size, shape (2,) (``np.ptp(pts, axis=0)``)."""
        lo, hi = self.box
        return hi - lo

    @functools.cached_property
    def width(self) -> float:
        """Its bounding box's diagonal, px."""
        return norm(self.extent)


def as_points(stroke: Any) -> np.ndarray:
    """A stroke's samples as an (n, 2) float array (a :class:`Stroke` or an array)."""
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


def thin(xy: np.ndarray, gap: float) -> np.ndarray:
    """Mask keeping a sample only if it is at least ``gap`` px (city block) from the last
    kept one, and always the last: a pen at rest jitters in place.

    Parameters
    ----------
    xy : array, shape (n, 2)
    gap : float

    Returns
    -------
    array of bool, shape (n,)
    """
    return thin_all([xy], gap)[0]


def thin_all(xys: Sequence[np.ndarray], gap: float) -> list[np.ndarray]:
    """:func:`thin` of each of several strokes (arrays of shape (n_i, 2)), their steps
    measured in one pass over all their samples (a posture has up to a dozen strokes).

    Returns
    -------
    list of arrays of bool, shape (n_i,)
    """
    every = np.concatenate([np.zeros((0, 2)), *xys])
    keep = np.ones(len(every), dtype=bool)
    # The samples after a short step (the steps between two strokes are never looked at).
    steps = np.abs(every[1:] - every[:-1])
    after_short = (np.flatnonzero(steps[:, 0] + steps[:, 1] < gap) + 1).tolist()
    # Each sample is tested against the last kept one, so one after the other (as Python
    # floats: a numpy scalar per sample would cost far more than the test). A sample whose
    # predecessor is kept is kept unless its step is short, so the test starts at each
    # short step and runs until a sample is kept again; the samples in between are kept.
    xs, ys = every.T.tolist()
    dropped = []
    masks = []
    first = 0
    for xy in xys:
        end = first + len(xy)
        masks.append(keep[first:end])       # a view: the drops below show in it
        i = first + 1
        for start in after_short[bisect.bisect_left(after_short, first + 1):
                                 bisect.bisect_left(after_short, end)]:
            if start < i:
                continue            # tested already, after a dropped sample
            anchor = start - 1      # the last kept sample
            last_x, last_y = xs[anchor], ys[anchor]
            dropped.append(start)   # its step from the anchor is short
            i = start + 1
            while i < end:
                x, y = xs[i], ys[i]
                i += 1
                if abs(x - last_x) + abs(y - last_y) >= gap:
                    break           # kept: the samples after it are kept again
                dropped.append(i - 1)
        if len(xy) > 1 and dropped and dropped[-1] == end - 1:
            # The stroke's end matters more than the last kept sample: it replaces it
            # (keeping both, a hair apart, makes a wild last step) -- unless that sample
            # is the start, on which the end then sits (or the end is dropped).
            if anchor > first:
                dropped[-1] = anchor
            elif math.hypot(*(xy[-1] - xy[0]).tolist()) > 1e-6:
                dropped.pop()
        first = end
    keep[dropped] = False
    return masks


def smooth(xy: np.ndarray, passes: int) -> np.ndarray:
    """A stroke's samples after ``passes`` of a [1, 2, 1] / 4 filter, its ends kept (none
    for a stroke of fewer than :data:`_MIN_SMOOTH_SAMPLES` samples: they are its corners).

    Parameters
    ----------
    xy : array, shape (n, 2)
    passes : int

    Returns
    -------
    array, shape (n, 2)
        ``xy`` itself when nothing is smoothed.
    """
    if passes <= 0 or len(xy) < _MIN_SMOOTH_SAMPLES:
        return xy
    out = np.array(xy, dtype=np.float64)
    for _ in range(passes):
        # Not the smoothing spline this replaced: no better on any measured way of
        # drawing (bench_drawing.py, bench_sketch.py), and numpy only (splprep cost
        # 0.2 ms a stroke and scipy.interpolate 0.15 s of a CLI start).
        out[1:-1] = 0.25 * (out[:-2] + out[2:]) + 0.5 * out[1:-1]
    return out


def _path_lengths(polys: Sequence[np.ndarray]) -> list[float]:
    """The arc length of each polyline (arrays of shape (n_i, 2), n_i >= 1), the same bits
    as :func:`~sketchmo.core.sketch.curves.polyline_length` gives, its steps measured in
    one pass over all of them."""
    if not polys:
        return []
    every = np.concatenate(polys)
    steps = norms(every[1:] - every[:-1])            # steps[j]: every[j] -> every[j + 1]
    lengths = []
    first = 0
    for poly in polys:
        lengths.append(float(steps[first:first + len(poly) - 1].sum()))
        first += len(poly)
    return lengths


def _boxes(polys: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """The bounding box of each polyline (arrays of shape (n_i, 2), n_i >= 1), in one pass
    over all of them: the least and the greatest x and y of each, arrays of shape
    (len(polys), 2)."""
    if not polys:
        return np.zeros((0, 2)), np.zeros((0, 2))
    every = np.concatenate(polys)
    first = offsets([len(poly) for poly in polys])
    return np.minimum.reduceat(every, first), np.maximum.reduceat(every, first)


def _box_diagonals(polys: Sequence[np.ndarray]) -> list[float]:
    """The diagonal of each polyline's bounding box (arrays of shape (n_i, 2), n_i >= 1),
    as ``norm(np.ptp(poly, axis=0))`` gives it, in one pass over all of them."""
    lo, hi = _boxes(polys)
    return norms(hi - lo).tolist()


def _usable_samples(xys: list[np.ndarray], warns: list[str]) -> list[np.ndarray]:
    """Each stroke's samples without the non-finite and absurd ones (a warning for each
    stroke that had some, or has none left)."""
    with np.errstate(invalid="ignore"):
        if xys and all(len(xy) for xy in xys) and (np.abs(np.concatenate(xys)) < MAX_COORD).all():
            return xys              # the usual case, in one test
    out = []
    for i, xy in enumerate(xys):
        with np.errstate(invalid="ignore"):
            finite = (np.abs(xy) < MAX_COORD).all(axis=1)
        if not finite.all():
            bad = int((~finite).sum())
            warns.append(f"stroke {i + 1}: {bad} sample{'s' if bad > 1 else ''} with "
                         f"invalid coordinates left out")
            xy = xy[finite]
        if len(xy) == 0:
            warns.append(f"stroke {i + 1} has no usable samples: draw it again")
        out.append(xy)
    return out


def smooth_gaussian(pts: np.ndarray, sigma: float) -> np.ndarray:
    """An evenly resampled stroke smoothed by a Gaussian of ``sigma`` points (its ends
    held: the stroke is padded with copies of them).

    Parameters
    ----------
    pts : array, shape (m, 2)
    sigma : float
        In resampled points; below 0.3 nothing is smoothed.

    Returns
    -------
    array, shape (m, 2)
    """
    if sigma < 0.3 or len(pts) < 3:
        return pts
    half = int(math.ceil(3.0 * sigma))
    kernel = np.exp(-0.5 * (np.arange(-half, half + 1) / sigma) ** 2)
    kernel /= kernel.sum()
    # x and y as rows (np.correlate takes one at a time), each padded with copies of its
    # ends. The kernel is symmetric: correlating with it is convolving.
    padded = np.empty((2, len(pts) + 2 * half))
    padded[:, :half] = pts[:1].T
    padded[:, half:-half] = pts.T
    padded[:, -half:] = pts[-1:].T
    out = np.empty(pts.shape)
    out[:, 0] = np.correlate(padded[0], kernel, mode="valid")
    out[:, 1] = np.correlate(padded[1], kernel, mode="valid")
    return out


def _scribbles(lines: Sequence[np.ndarray], lengths: Sequence[float], extents: Sequence[float],
               size: float, settings: SketchSettings) -> list[bool]:
    """Which of the resampled strokes (of those lengths, and boxes of those diagonals
    ``extents``) are scribbles: their path against their extent (``scribble_path``, with
    ``scribble_back_deg`` of turning back or ``scribble_loop_deg`` of turning) and their
    turning (``scribble_turn_deg``), the turning measured on :data:`_TURN_POINTS` evenly
    spaced points of the stroke smoothed over ``scribble_smooth`` of the figure's ``size``
    (px); see config/default.toml. Only a stroke that is one on the pen's own samples is
    smoothed (smoothing takes turning away)."""
    if not len(lines):
        return []
    lengths = np.asarray(lengths, dtype=np.float64)
    long_path = lengths > settings.scribble_path * np.maximum(np.asarray(extents), 1e-6)
    pen_turned = turning_angle_deg(lengths_and_resampled(list(lines), _TURN_POINTS)[1]).sum(axis=-1)
    out = np.zeros(len(lines), dtype=bool)
    maybe = np.flatnonzero(long_path | (pen_turned > settings.scribble_turn_deg))
    if len(maybe) == 0:
        return out.tolist()
    smoothed = [smooth_gaussian(lines[i], settings.scribble_smooth * size * (len(lines[i]) - 1)
                                / max(lengths[i], 1e-9)) for i in maybe]
    turn = turning_angle_deg(lengths_and_resampled(smoothed, _TURN_POINTS)[1], signed=True)
    turned = np.abs(turn).sum(axis=-1)
    # Turned in all minus turned net: twice what the stroke turned against its own sense.
    back = 0.5 * (turned - np.abs(turn.sum(axis=-1)))
    zigzag = long_path[maybe] & ((back >= settings.scribble_back_deg)
                                      | (turned > settings.scribble_loop_deg))
    out[maybe] = zigzag | (turned > settings.scribble_turn_deg)
    return out.tolist()


def longest_straight(pts: np.ndarray, straightness: float) -> float:
    """The longest stretch of a polyline that is nearly straight: its chord at least
    ``straightness`` times its arc length, px (0 for fewer than 2 points).

    Parameters
    ----------
    pts : array, shape (n, 2)
        Evenly spaced.
    straightness : float
        0..1.

    Returns
    -------
    float
    """
    if len(pts) < 2:
        return 0.0
    step = polyline_length(pts) / (len(pts) - 1)
    longest = 0.0
    for span in range(1, len(pts)):
        chords = norms(pts[span:] - pts[:-span])
        if not (chords >= straightness * span * step).any():
            break
        longest = span * step
    return longest


def steadied(pts: np.ndarray, length: float, sigma: float, path_ratio: float,
             spacing: float) -> tuple[np.ndarray, float]:
    """A shaky stroke as the line the hand meant: smoothed by a Gaussian of ``sigma`` px
    (along its arc length, ends included) and resampled again, if its path is more than
    ``path_ratio`` times the smoothed one's (a tremor's wiggles add path, and cusps and
    crossings, that the figure does not have); else the stroke as it is.

    Parameters
    ----------
    pts : array, shape (m, 2)
        Evenly resampled, ``length`` px long.
    length : float
    sigma : float
        Px.
    path_ratio : float
    spacing : float
        The resampling step, px.

    Returns
    -------
    pts : array, shape (k, 2)
    length : float
    """
    smoothed = _smoothed(pts, length, sigma)
    return _steadied_from(pts, length, smoothed, polyline_length(smoothed), path_ratio, spacing)


def _smoothed(pts: np.ndarray, length: float, sigma: float) -> np.ndarray:
    """:func:`steadied`'s Gaussian smoothing of a stroke (shape (m, 2), ``length`` px
    long), shape (m, 2); the stroke itself if it has under 3 points or no length."""
    if len(pts) < 3 or length <= 0:
        return pts
    # The ends are smoothed too: the pen's first and last samples are shaken as much.
    return smooth_gaussian(pts, sigma * (len(pts) - 1) / length)


def _steadied_from(pts: np.ndarray, length: float, smoothed: np.ndarray,
                   smoothed_length: float, path_ratio: float, spacing: float
                   ) -> tuple[np.ndarray, float]:
    """:func:`steadied` of a stroke (``pts``, shape (m, 2), ``length`` px long) smoothed
    already (``smoothed``, shape (m, 2), ``smoothed_length`` px long)."""
    if length <= path_ratio * smoothed_length:
        return pts, length
    out = resample(smoothed, spacing, MAX_POINTS)
    return out, polyline_length(out)


def _is_vee(pts: np.ndarray, length: float, extent: float, max_path: float) -> bool:
    """Is a polyline (shape (n, 2), ``length`` px long, ``extent`` px across its bounding
    box) two lines meeting at an apex (an inverted V: both arms or both legs in one
    stroke)? Cut somewhere (where the more bent half bends least), each half's path is
    less than ``max_path`` times its extent (its box's diagonal)."""
    if len(pts) < 3:
        return False
    # No half is wider than the whole: a stroke of more than twice that much path is none
    # (most scribbles; a hair of rounding to spare).
    if length >= 2.0 * max_path * max(extent, 1e-9) * (1.0 + 1e-9):
        return False
    path = np.concatenate([[0.0], np.cumsum(norms(pts[1:] - pts[:-1]))])     # (n,)
    # Each half's box, cut at every point: from the start up to it, and from it to the end.
    first = norms(np.maximum.accumulate(pts) - np.minimum.accumulate(pts))
    last = norms(np.maximum.accumulate(pts[::-1]) - np.minimum.accumulate(pts[::-1]))[::-1]
    inner = slice(1, len(pts) - 1)
    bent = np.maximum(path[inner] / np.maximum(first[inner], 1e-9),
                      (path[-1] - path[inner]) / np.maximum(last[inner], 1e-9))
    return bool(bent.min() < max_path)


def _line_once_steadied(pts: np.ndarray, length: float, extent: float, size: float,
                        settings: SketchSettings) -> bool:
    """Is a steadied stroke (``pts``, shape (k, 2), ``length`` px long and ``extent`` px
    across its bounding box) that its wiggles made a scribble on the pen's samples a line
    after all? Yes when its path is short against its extent (a scribble keeps far more
    path), or when it has a long straight stretch: a shaky stroke of both arms or both
    legs turns back at its apex and elbows (its path 2-3 times its extent, as a
    scribble's), but a scribble is a tangle of short lines."""
    if length < settings.tremor_line_path * extent:
        return True
    stretch = settings.tremor_line_stretch * size
    # Such a stretch has a chord of at least tremor_line_straightness of it, and no chord
    # is longer than the stroke's extent: most scribbles are too small to be measured (a
    # hair of rounding to spare).
    if extent * (1.0 + 1e-9) < settings.tremor_line_straightness * stretch:
        return False
    return longest_straight(pts, settings.tremor_line_straightness) >= stretch


def simplified(pts: np.ndarray, tolerance: float) -> np.ndarray:
    """The corners of a polyline simplified by Ramer-Douglas-Peucker: the fewest of its
    points, ends included, whose polyline every point lies within ``tolerance`` px of
    (each point's distance to the piece it falls on, not to that piece's line: a stroke
    running on past a piece's end keeps its turning point).

    Parameters
    ----------
    pts : array, shape (n, 2)
    tolerance : float
        Px.

    Returns
    -------
    array of int, shape (k,)
        Indices into ``pts``, increasing; 2 <= k <= n (1 for a single point).
    """
    if len(pts) < 3:
        return np.arange(len(pts))
    keep = np.zeros(len(pts), dtype=bool)
    keep[[0, -1]] = True
    spans = [(0, len(pts) - 1)]
    while spans:
        first, last = spans.pop()
        if last - first < 2:
            continue
        inner = pts[first + 1:last]                                    # (m, 2)
        chord = pts[last] - pts[first]
        along = np.clip((inner - pts[first]) @ chord / max(float(chord @ chord), 1e-12), 0.0, 1.0)
        off = norms(inner - (pts[first] + along[:, None] * chord))     # (m,)
        far = int(np.argmax(off))
        if off[far] > tolerance:
            split = first + 1 + far
            keep[split] = True
            spans += [(first, split), (split, last)]
    return np.flatnonzero(keep)


def _few_long_lines(pts: np.ndarray, extent: float, size: float, settings: SketchSettings
                    ) -> bool:
    """Is a stroke (``pts``, shape (k, 2); steadied if shaky; ``extent`` px across its
    bounding box) a few long lines: at most ``few_lines_max`` pieces once simplified to
    within ``few_lines_tolerance`` of the figure's ``size``, at least two corners, each
    piece at least ``few_lines_min_piece`` of the size and the stroke's extent at least
    ``few_lines_min_extent`` of it? Both arms in one stroke are four such pieces (hand,
    elbow, shoulder, elbow, hand) however sharply the elbows bend; a scribble is a small
    tangle of short lines."""
    if extent < settings.few_lines_min_extent * size:
        return False
    corners = pts[simplified(pts, settings.few_lines_tolerance * size)]
    pieces = norms(corners[1:] - corners[:-1])
    return bool(3 <= len(pieces) <= settings.few_lines_max
                and pieces.min() >= settings.few_lines_min_piece * size)


def _near_box(points: np.ndarray, around: np.ndarray, margin: float) -> np.ndarray:
    """The ``points`` (shape (n, 2)) inside the bounding box of ``around`` (shape (m, 2))
    grown by ``margin`` on every side, shape (k, 2): no other point is within ``margin``
    of any of ``around`` (a cheap cut before measuring every pair's distance)."""
    lo, hi = around.min(axis=0) - margin, around.max(axis=0) + margin
    return points[((points >= lo) & (points <= hi)).all(axis=1)]


def _middle(pts: np.ndarray) -> np.ndarray:
    """The middle half of an evenly resampled stroke (shape (k, 2)): shape (m, 2)."""
    return pts[len(pts) // 4:len(pts) - len(pts) // 4]


def _touches_midway(pts: np.ndarray, others: np.ndarray, tol: float) -> bool:
    """Does the middle half (by arc length) of a stroke (``pts``, shape (k, 2), evenly
    resampled) come within ``tol`` px of the middle halves of other strokes (``others``:
    their points, shape (N, 2))? Both arms drawn in one stroke pass the shoulders on
    the trunk, inside it; a scribble is drawn beside the figure, or by a hand or a foot."""
    middle = _middle(pts)
    if len(others) == 0 or len(middle) == 0:
        return False
    return _comes_within(middle, others, tol)


def _few_lines_on_figure(pts: np.ndarray, extent: float, others: np.ndarray, size: float,
                         settings: SketchSettings) -> bool:
    """Is a stroke that looks like a scribble (``pts``, shape (k, 2); steadied if shaky;
    ``extent`` px across its bounding box) a few lines lying on the figure: its middle on
    the middle of a figure stroke (``others``: those points, shape (N, 2);
    :func:`_touches_midway`, within ``touch_fraction`` of the figure's ``size``), at most
    ``touching_lines_max`` pieces once simplified (``few_lines_tolerance``) and at least
    ``touching_lines_min_extent`` of the size across? Both arms folded in one small shaky
    stroke are such; a scribble beside the figure is not."""
    if extent < settings.touching_lines_min_extent * size:
        return False
    # The touch first: it costs a fraction of the simplifying, and most scribbles fail it.
    if not _touches_midway(pts, others, settings.touch_fraction * size):
        return False
    pieces = len(simplified(pts, settings.few_lines_tolerance * size)) - 1
    return pieces <= settings.touching_lines_max


def _enclosed_area(loop: np.ndarray) -> float:
    """Area inside a loop (shape (n, 2)), closed from its last point to its first."""
    x, y = loop[:, 0], loop[:, 1]
    return 0.5 * abs(float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum()))


def _far_side(pts: np.ndarray, far: float) -> tuple[np.ndarray, float]:
    """The points of a stroke's polyline (``pts``, shape (m, 2), m >= 2) that stand for
    its stretches more than ``far`` px from its start, shape (k, 2), and its longest
    segment, px: each point stands for the polyline up to that far from it (so a test on
    the points never says "no" where a point between them would say "yes")."""
    step = norms(pts[1:] - pts[:-1]).max()
    return pts[norms(pts - pts[0]) > far - step], step


def _comes_within(pts: np.ndarray, others: np.ndarray, reach: float) -> bool:
    """Does some point of ``others`` (shape (k, 2)) come within ``reach`` px of some point
    of ``pts`` (shape (m, 2))? (Measured against the others inside the box of ``pts``
    only.)"""
    close = _near_box(others, pts, reach)
    return len(close) > 0 and bool(norms(pts[:, None, :] - close[None, :, :]).min() < reach)


def restarted_at_crossing(pts: np.ndarray, others: np.ndarray, tol: float, min_area: float
                          ) -> np.ndarray:
    """A closed stroke that crosses itself between two loops where the rest of the figure
    meets it, nearer than at the stroke's start (a figure-eight of both legs begun round
    one loop), restarted at that crossing, as if begun at the pelvis; any other stroke as
    it is (a pair of crossed legs begun at the pelvis crosses itself between the knees).

    Parameters
    ----------
    pts : array, shape (m, 2)
        Resampled.
    others : array, shape (k, 2)
        The points of the posture's other strokes.
    tol : float
        Touch distance, px: the stroke ends within it of its start, and the crossing is
        farther than ``2 tol`` from the start (a figure-eight begun at its crossing, or a
        head loop closed over its start, is as drawn).
    min_area : float
        Each loop encloses at least this part of the stroke's bounding-box diagonal
        squared ([sketch] eight_loop_area): not a curl on a loop, nor a loop whose way back
        crosses its way out (what lies between is a sliver).

    Returns
    -------
    array, shape (m', 2)
        From the crossing round to it again, in drawing order.
    """
    if len(pts) < 8 or norm(pts[-1] - pts[0]) >= tol or len(others) == 0:
        return pts
    # The crossing lies over 2 tol from the start, and the figure comes nearer to it than
    # tol and than to the start: unless the figure comes that near the stroke somewhere
    # that far out, there is none, and the crossings (their cost is quadratic in the
    # points) are not looked for. Most closed strokes are head loops and scribbles.
    away, step = _far_side(pts, 2 * tol)
    if len(away) == 0:
        return pts
    start_gap = norms(others - pts[0]).min()
    if not _comes_within(away, others, min(tol, start_gap) + step):
        return pts
    s = arc_length(pts)
    # Looked for on a coarse copy (every head loop is closed: this must cost little).
    coarse = resample_count(pts, _CROSSING_POINTS)
    crossings = self_crossings(coarse) * (s[-1] / polyline_length(coarse))
    far = norms(points_at(pts, s, crossings[:, 0]) - pts[0]) > 2 * tol
    if not far.any():
        return pts
    # Of the crossings far from the start, the one cutting the most even loops.
    loop = crossings[:, 1] - crossings[:, 0]
    evenness = np.where(far, np.minimum(loop, s[-1] - loop), -1.0)
    first, second = crossings[int(np.argmax(evenness))]
    at = points_at(pts, s, np.array([first]))
    meets = norms(others - at).min()
    if meets >= tol or meets >= start_gap:
        return pts  # the figure meets it at its start (the pelvis), or not at the crossing
    inner = (s > first) & (s < second)
    smaller = min(_enclosed_area(pts[inner]), _enclosed_area(pts[~inner]))
    if smaller < min_area * norm(np.ptp(pts, axis=0)) ** 2:
        return pts
    return np.concatenate([at, pts[s > first], pts[s < first], at])


def clean_strokes(strokes: Sequence[np.ndarray], settings: SketchSettings, min_len: float,
                  warns: list[str]) -> list[CleanStroke | None]:
    """Clean the strokes of one posture; None (with a warning) for one without usable
    samples.

    A stroke shorter than ``min_len`` px comes back as a dot (one point: its mean), which
    the figure reader may take as a head; it does not warn here.

    Parameters
    ----------
    strokes : sequence of arrays, shape (n_i, 2)
        The pen samples (:func:`as_points`).
    settings : SketchSettings
    min_len : float
    warns : list of str
        Warnings are appended to it.

    Returns
    -------
    list of CleanStroke or None, one per stroke
    """
    samples = _usable_samples(list(strokes), warns)
    raws = [xy[keep] if len(xy) else None
            for xy, keep in zip(samples, thin_all(samples, settings.min_sample_gap_px))]
    drawn = [i for i, raw in enumerate(raws) if raw is not None]
    raw_lows, raw_highs = _boxes([raws[i] for i in drawn])
    # A path is at least its box's diagonal: only the smaller strokes' paths are measured
    # (a hair of rounding to spare).
    diagonals = norms(raw_highs - raw_lows).tolist()
    small = [i for i, diagonal in zip(drawn, diagonals) if diagonal <= min_len * (1.0 + 1e-9)]
    too_short = {i for i, length in zip(small, _path_lengths([raws[i] for i in small]))
                 if length < min_len}
    lines = [i for i in drawn if len(raws[i]) >= 2 and i not in too_short]
    # All lines resampled in one pass (resample_many): a posture has up to a dozen.
    resampled, lengths = (resample_many([smooth(raws[i], settings.smoothing_passes) for i in lines],
                                        settings.resample_px, MAX_POINTS) if lines else ([], []))
    # The figure's size: the diagonal of all usable samples' bounding box (every drawn
    # stroke keeps its last sample at least).
    size = norm(raw_highs.max(axis=0) - raw_lows.min(axis=0)) if drawn else 0.0
    # Smoothed at the figure's scale, but never over much of a small stroke (a small head
    # circle shrinks, a short tick shortens: neither is a tremor).
    extents = _box_diagonals(resampled)
    sigmas = [min(settings.tremor_smooth_fraction * size, settings.tremor_smooth_extent * extent)
              for extent in extents]
    scribble = _scribbles(resampled, lengths, extents, size, settings)
    # Each line steadied (:func:`steadied`), the smoothed lines measured in one pass.
    smoothed = [_smoothed(pts, float(length), sigma)
                for pts, length, sigma in zip(resampled, lengths, sigmas)]
    steady = [_steadied_from(pts, float(length), smooth_pts, smooth_length,
                             settings.tremor_path_ratio, settings.resample_px)
              for pts, length, smooth_pts, smooth_length
              in zip(resampled, lengths, smoothed, _path_lengths(smoothed))]
    steady_extents = _box_diagonals([pts for pts, _ in steady])
    for k, ((pts, length), before) in enumerate(zip(steady, resampled)):
        # Two lines meeting at an apex (both arms or both legs in one stroke), shaky or not,
        # or a few long lines (both arms bent at the elbows), are no scribble.
        extent = steady_extents[k]
        if scribble[k] and (_is_vee(pts, length, extent, settings.scribble_vee_path)
                            or (pts is not before
                                and _line_once_steadied(pts, length, extent, size, settings))
                            or _few_long_lines(pts, extent, size, settings)):
            scribble[k] = False
    resampled, lengths = [pts for pts, _ in steady], [length for _, length in steady]
    tol = settings.touch_fraction * size
    closed = [k for k, pts in enumerate(resampled) if norm(pts[-1] - pts[0]) < tol]
    for k in closed:
        # (A figure-eight turns round and round like a scribble: it is kept as one later.)
        pts = resampled[k]
        others = np.concatenate([np.zeros((0, 2))] + [p for j, p in enumerate(resampled)
                                                      if j != k])
        again = restarted_at_crossing(pts, others, tol, settings.eight_loop_area)
        if again is not pts:
            resampled[k], lengths[k] = again, polyline_length(again)
    lows, highs = _boxes(resampled)
    still = [k for k, is_scribble in enumerate(scribble) if is_scribble]
    if still:
        # On the figure: on the middle of a large stroke that is no scribble (scribbles
        # drawn over each other touch too, small ones may pass as lines, and one by a
        # hand touches the arm's end).
        final_extents = norms(highs - lows).tolist()
        figure = np.concatenate([np.zeros((0, 2))] + [
            _middle(pts) for pts, is_scribble, extent in zip(resampled, scribble, final_extents)
            if not is_scribble and extent >= settings.touched_min_extent * size])
        for k in still:
            if _few_lines_on_figure(resampled[k], final_extents[k], figure, size, settings):
                scribble[k] = False
    line_of = {i: k for k, i in enumerate(lines)}
    out: list[CleanStroke | None] = []
    for i, raw in enumerate(raws):
        if raw is None:
            out.append(None)
        elif i in line_of:
            k = line_of[i]
            out.append(CleanStroke(i, resampled[k], float(lengths[k]), raw, scribble[k],
                                   (lows[k], highs[k])))
        else:
            out.append(CleanStroke(i, raw.mean(axis=0, keepdims=True), 0.0, raw))
    return out
