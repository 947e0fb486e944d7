"""Phase 1 of sketch understanding: clean one pen stroke.

Non-finite and absurd samples are dropped, a pen at rest is thinned, and the stroke is
smoothed with a parametric smoothing spline and resampled evenly by arc length. The pen's
first and last samples are put back as the ends (joints sit where the pen went down and
up). Only positions are used: time and pressure are not carried along.
"""
from __future__ import annotations

import warnings as _pywarnings
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from sketchmo.core.errors import SketchmoError
from sketchmo.core.io.strokelog import Stroke
from sketchmo.core.sketch.curves import (arc_length, linspace_to, points_at, resample_count,
                                         turning_angle_deg)

#: Larger |coordinates| (px) are not a drawing (arithmetic on them would overflow).
MAX_COORD = 1e6
#: Most points a resampled stroke gets: a scribble across the canvas must not cost seconds
#: (the corner fit is quadratic in it).
MAX_POINTS = 400
#: A spline through jittery, unevenly spaced samples can swing far out: it is refused when
#: it leaves the samples' box by more than this many px or is longer than the polyline by
#: this factor (plus the margin).
_SPLINE_MARGIN_PX = 3.0
_SPLINE_MAX_STRETCH = 1.25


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


def smooth_resample(xy: np.ndarray, step: float, smoothing: float) -> np.ndarray:
    """Smooth a stroke with a parametric smoothing spline and resample it by arc length.

    Parameters
    ----------
    xy : array, shape (n, 2)
        Finite samples, consecutive duplicates removed.
    step : float
        Resampling step in pixels.
    smoothing : float
        Spline smoothing per point in px² (scipy ``splprep`` ``s = smoothing * n``).

    Returns
    -------
    array, shape (m, 2), m >= 2
        With 3 samples or fewer the polyline itself (its samples are its corners).
    """
    n = len(xy)
    u = arc_length(xy)
    u_len = float(u[-1])
    u = u / u_len
    dense_u = linspace_to(1.0, max(4 * n, 120))
    dense = None
    if n >= 4:
        # Imported here, not at the top: scipy.interpolate costs ~0.3 s of every process
        # that imports the labeller, most of which never label a stroke.
        from scipy import interpolate
        try:
            with _pywarnings.catch_warnings():
                _pywarnings.simplefilter("ignore")  # FITPACK's "s too small" chatter
                tck, _ = interpolate.splprep([xy[:, 0], xy[:, 1]], u=u, k=3,
                                             s=float(smoothing) * n)
            dense = np.empty((len(dense_u), 2))
            dense[:, 0], dense[:, 1] = interpolate.splev(dense_u, tck)
            lo, hi = xy.min(axis=0) - _SPLINE_MARGIN_PX, xy.max(axis=0) + _SPLINE_MARGIN_PX
            s = arc_length(dense)
            # Inside the box (NaN and inf are not) and not much longer than the samples.
            if (not ((dense >= lo).all() and (dense <= hi).all())
                    or float(s[-1]) > _SPLINE_MAX_STRETCH * u_len + 5.0):
                dense = None
        except (ValueError, TypeError, SystemError):
            dense = None  # degenerate input: fall back to the raw polyline
    if dense is None:
        dense = points_at(xy, u, dense_u)
        s = arc_length(dense)
    m = min(max(int(np.ceil(s[-1] / max(step, 1e-6) - 1e-9)) + 1, 2), MAX_POINTS)
    return points_at(dense, s, linspace_to(float(s[-1]), m))


def thin(xy: np.ndarray, gap: float) -> np.ndarray:
    """Mask keeping a sample only if it is at least ``gap`` px (city block) from the last
    kept one, and always the last: a pen at rest jitters in place, which an interpolating
    spline would turn into loops."""
    n = len(xy)
    keep = np.zeros(n, dtype=bool)
    if n == 0:
        return keep
    step = np.abs(np.diff(xy, axis=0)).sum(axis=1)
    if (step >= gap).all():
        keep[:] = True      # the usual pen in motion: nothing to thin
        return keep
    # Sequential (each sample against the last kept one), on Python floats: a numpy
    # scalar per sample costs more than the test.
    pts = xy.tolist()
    kept = [0]
    lx, ly = pts[0]
    for i in range(1, n):
        x, y = pts[i]
        if abs(x - lx) + abs(y - ly) >= gap:
            kept.append(i)
            lx, ly = x, y
    keep[kept] = True
    if n > 1 and not keep[-1]:
        # The stroke's end matters more than the sample before it: it replaces it
        # (keeping both, a hair apart, makes the spline swing wildly).
        j = np.flatnonzero(keep)[-1]
        if j > 0:
            keep[j] = False
        keep[-1] = np.linalg.norm(xy[-1] - xy[0]) > 1e-6 or j > 0
    return keep


@dataclass
class CleanStroke:
    """One cleaned stroke.

    Attributes
    ----------
    index : int
        Position in the posture (0 = first drawn).
    pts : array, shape (m, 2)
        Smoothed, evenly resampled, in drawing order; a single point for a dot.
    length : float
        Arc length of ``pts``, px (0 for a dot).
    raw : array, shape (n, 2)
        The finite, thinned pen samples.
    """

    index: int
    pts: np.ndarray
    length: float
    raw: np.ndarray

    @property
    def is_dot(self) -> bool:
        return self.length <= 0.0

    @property
    def is_scribble(self) -> bool:
        """Far more path than extent, or turning round and round: not a body part."""
        if self.is_dot:
            return False
        extent = float(np.linalg.norm(np.ptp(self.pts, axis=0)))
        return (self.length > SCRIBBLE_PATH * max(extent, 1e-6)
                or float(turning_angle_deg(resample_count(self.pts, _TURN_POINTS)).sum())
                > SCRIBBLE_TURN_DEG)


def clean_stroke(stroke: Any, i: int, cfg: Mapping[str, Any], min_len: float,
                 warns: list[str]) -> CleanStroke | None:
    """Clean stroke ``i``; None (with a warning) if it has no usable samples.

    A stroke shorter than ``min_len`` px comes back as a dot (one point: its mean), which
    the figure reader may take as a head; it does not warn here.
    """
    xy = as_points(stroke)
    with np.errstate(invalid="ignore"):
        finite = (np.abs(xy) < MAX_COORD).all(axis=1)
    if not finite.all():
        bad = int((~finite).sum())
        warns.append(f"stroke {i + 1}: {bad} sample{'s' if bad > 1 else ''} with invalid "
                     f"coordinates left out")
        xy = xy[finite]
    if len(xy) == 0:
        warns.append(f"stroke {i + 1} has no usable samples: draw it again")
        return None
    xy = xy[thin(xy, float(cfg["min_sample_gap_px"]))]
    raw_len = float(arc_length(xy)[-1])
    if raw_len < min_len:
        return CleanStroke(i, xy.mean(axis=0, keepdims=True), 0.0, xy)
    pts = smooth_resample(xy, float(cfg["resample_px"]), float(cfg["smoothing"]))
    pts[0], pts[-1] = xy[0], xy[-1]
    return CleanStroke(i, pts, float(arc_length(pts)[-1]), xy)
