"""Sketch understanding (paper §4): five strokes → 12 labelled joints → limb directions.

The drawing rules (§4.1): one key posture is five strokes in the order of
:data:`sketchmo.core.model.body.STROKES` -- torso (head included, head to pelvis or back), right
arm, left arm, right leg, left leg (the figure's right). Arms start near the torso and end
at the hands; legs start near the pelvis and end at the feet.

Labelling (§4.2), as done by :func:`label_posture`:

1. Every stroke is cleaned (non-finite samples dropped), smoothed with a parametric
   smoothing spline and resampled evenly by arc length; time and pressure are carried
   along.
2. Which torso end is the head is decided from all strokes together: legs start at the
   pelvis and arms start on the upper torso; the drawing direction only breaks ties. The
   same decision orients each limb (its start is the end at the trunk), so a limb drawn
   backwards still works.
3. Neck = where the torso crosses the line joining the two arms' starts (the nearest
   torso point if it does not); spine = halfway by arc length from neck to pelvis;
   hands / feet = the limb ends away from the neck / pelvis; elbow / knee = the limb's
   corner (:func:`sketchmo.core.sketch.corners.find_limb_corner`), or its arc-length midpoint if
   it has none.
4. The LD feature is computed in the index's frame (y up) with
   :func:`sketchmo.core.search.features.limb_directions`.

Rule-breaking input never raises: each problem becomes a one-line warning naming the
stroke, and limbs that cannot be labelled are masked out (``present``), so the posture
can still be matched on the limbs it has.

Coordinates: canvas pixels, origin top-left, y down, unless a name says ``yup``.
"""
from __future__ import annotations

import functools
import warnings as _pywarnings
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import interpolate

from sketchmo.core.model.body import (JOINT_INDEX, JOINTS, LIMB_FROM, LIMB_TO, N_JOINTS, N_LIMBS,
                   STROKE_LIMBS, STROKES)
from sketchmo.core.sketch.corners import find_limb_corner
from sketchmo.core.errors import SketchmoError
from sketchmo.core.search.features import limb_directions
from sketchmo.core.io.strokelog import Stroke, StrokeLog

#: Cost (in torso lengths) of reading a limb against its drawing direction, and of reading
#: the torso as drawn pelvis → head. Small: only ties are decided by drawing direction.
_REVERSE_LIMB_COST = 0.08
_REVERSE_TORSO_COST = 0.03
#: Arms start on this upper fraction of the torso (by arc length from the head).
_UPPER_TORSO = 0.5
#: Two arm starts closer than this (torso lengths) define no line: side views.
_SAME_POINT = 0.03
#: The line through the arm starts may cross the torso this far (in multiples of the
#: starts' distance) beyond either start and still count.
_LINE_MARGIN = 0.75
#: Larger |coordinates| (px) are not a drawing.
_MAX_COORD = 1e6
#: Most points a resampled stroke gets (the corner fit is quadratic in it).
_MAX_POINTS = 400


class SketchError(SketchmoError, ValueError):
    """Input that cannot be a stroke list at all (wrong type / shape)."""


@dataclass
class LabelledPosture:
    """The labelled joints and LD feature of one sketched key posture.

    Attributes
    ----------
    joints_px : array, shape (12, 2)
        Joint positions in canvas pixels (y down), :data:`~sketchmo.core.model.body.JOINTS`
        order; NaN where unknown.
    directions : array, shape (11, 2)
        Unit limb directions in the index's y-up frame, (0, 0) where not present.
    lengths : array, shape (11,)
        Limb lengths in pixels (0 where not present).
    present : array of bool, shape (11,)
        Which limbs were labelled; match on these only.
    warnings : list of str
        One line each, for the user.
    canvas : (w, h) or None
    strokes : dict str -> array (m, 2)
        The smoothed, resampled stroke of each role that was usable ("torso", ...).
    corner_found : dict str -> bool
        Per limb stroke ("right arm", ...): True if the elbow / knee is a found corner,
        False if it is the arc-length midpoint.
    """

    joints_px: np.ndarray
    directions: np.ndarray
    lengths: np.ndarray
    present: np.ndarray
    warnings: list[str] = field(default_factory=list)
    canvas: tuple[float, float] | None = None
    strokes: dict[str, np.ndarray] = field(default_factory=dict)
    corner_found: dict[str, bool] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """All 11 limbs labelled."""
        return bool(self.present.all())

    @property
    def usable(self) -> bool:
        """At least one limb labelled (the posture can be matched on what it has)."""
        return bool(self.present.any())

    @property
    def joints_yup(self) -> np.ndarray:
        """Joints, shape (12, 2), in a y-up frame (``y' = h - y``; ``-y`` without a canvas)."""
        h = self.canvas[1] if self.canvas else 0.0
        return np.stack([self.joints_px[:, 0], h - self.joints_px[:, 1]], axis=1)

    def joints_dict(self) -> dict[str, list[float] | None]:
        """Joint name -> [x, y] in canvas pixels (None if unknown), for JSON."""
        return {name: (None if not np.isfinite(xy).all() else [round(float(xy[0]), 2),
                                                                round(float(xy[1]), 2)])
                for name, xy in zip(JOINTS, self.joints_px)}


# -- configuration ---------------------------------------------------------------------

@functools.lru_cache(maxsize=1)
def _default_table() -> tuple[tuple[str, Any], ...]:
    from sketchmo.core.config import default_config
    return tuple(default_config().get("sketch", {}).items())


def sketch_settings(table: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The ``[sketch]`` settings: the shipped defaults with ``table`` merged over them."""
    out = dict(_default_table())
    if table:
        out.update(table)
    return out


# -- stroke preparation ----------------------------------------------------------------

def _stroke_name(i: int) -> str:
    role = f" ({STROKES[i]})" if i < len(STROKES) else ""
    return f"stroke {i + 1}{role}"


def _as_points(stroke: Any) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    if isinstance(stroke, Stroke):
        return stroke.xy, stroke.t, stroke.p
    try:
        xy = np.asarray(stroke, dtype=np.float64)
    except (TypeError, ValueError):
        raise SketchError("a stroke must be a Stroke or an (n, 2) array of points") from None
    if xy.ndim != 2 or xy.shape[1] < 2:
        if xy.size == 0:
            return np.zeros((0, 2)), None, None
        raise SketchError(f"a stroke must have shape (n, 2), not {xy.shape}")
    return xy[:, :2], None, None


def smooth_resample(xy: np.ndarray, step: float, smoothing: float,
                    extra: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray | None]:
    """Smooth a stroke with a parametric smoothing spline and resample it by arc length.

    Parameters
    ----------
    xy : array, shape (n, 2)
        Finite samples, consecutive duplicates removed.
    step : float
        Resampling step in pixels.
    smoothing : float
        Spline smoothing per point in px² (scipy ``splprep`` ``s = smoothing * n``).
    extra : array, shape (n, c), optional
        Per-sample values (time, pressure) carried to the resampled points by the chord
        length parameter.

    Returns
    -------
    points : array, shape (m, 2), m >= 2
    extra : array, shape (m, c) or None
    """
    n = len(xy)
    seg = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    u = np.concatenate([[0.0], np.cumsum(seg)])
    u_len = float(u[-1])
    u /= u_len
    dense_u = np.linspace(0.0, 1.0, max(4 * n, 120))
    dense = None
    if n >= 4:
        k = 3
        try:
            with _pywarnings.catch_warnings():
                _pywarnings.simplefilter("ignore")  # FITPACK's "s too small" chatter
                tck, _ = interpolate.splprep([xy[:, 0], xy[:, 1]], u=u, k=k,
                                             s=float(smoothing) * n)
            dense = np.stack(interpolate.splev(dense_u, tck), axis=1)
            # A spline through jittery, unevenly spaced samples can swing far out; then
            # the raw polyline is the better curve.
            lo, hi = xy.min(axis=0) - 3.0, xy.max(axis=0) + 3.0
            spline_len = np.linalg.norm(np.diff(dense, axis=0), axis=1).sum()
            if (not np.isfinite(dense).all() or (dense < lo).any() or (dense > hi).any()
                    or spline_len > 1.25 * u_len + 5.0):
                dense = None
        except (ValueError, TypeError, SystemError):
            dense = None  # degenerate input: fall back to the raw polyline
    if dense is None:
        dense = np.stack([np.interp(dense_u, u, xy[:, 0]), np.interp(dense_u, u, xy[:, 1])],
                         axis=1)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    # At most _MAX_POINTS points: a scribble across the canvas must not cost seconds.
    m = min(max(int(np.ceil(s[-1] / max(step, 1e-6) - 1e-9)) + 1, 2), _MAX_POINTS)
    target = np.linspace(0.0, s[-1], m)
    ut = np.interp(target, s, dense_u)
    pts = np.stack([np.interp(target, s, dense[:, 0]), np.interp(target, s, dense[:, 1])],
                   axis=1)
    ex = None
    if extra is not None:
        ex = np.stack([np.interp(ut, u, extra[:, c]) for c in range(extra.shape[1])], axis=1)
    return pts, ex


def _thin(xy: np.ndarray, gap: float) -> np.ndarray:
    """Mask keeping a sample only if it is at least ``gap`` px from the last kept one (and
    always the last): a pen at rest jitters in place, which an interpolating spline
    would turn into loops."""
    n = len(xy)
    keep = np.zeros(n, dtype=bool)
    if n == 0:
        return keep
    keep[0] = True
    last = xy[0]
    for i in range(1, n):
        if abs(xy[i, 0] - last[0]) + abs(xy[i, 1] - last[1]) >= gap:
            keep[i] = True
            last = xy[i]
    if n > 1 and not keep[-1]:
        # The stroke's end matters more than the sample before it: it replaces it
        # (keeping both, a hair apart, makes the spline swing wildly).
        j = np.flatnonzero(keep)[-1]
        if j > 0:
            keep[j] = False
        keep[-1] = np.linalg.norm(xy[-1] - xy[0]) > 1e-6 or j > 0
    return keep


@dataclass
class _Prepared:
    pts: np.ndarray          # (m, 2) smoothed, resampled, in drawing order
    length: float            # arc length, px
    raw: np.ndarray          # (n, 2) finite raw samples


def _prepare(stroke: Any, i: int, cfg: Mapping[str, Any], min_len: float,
             warns: list[str]) -> _Prepared | None:
    name = _stroke_name(i)
    xy, t, p = _as_points(stroke)
    # Non-finite or absurd (beyond a million px: arithmetic would overflow) = invalid.
    with np.errstate(invalid="ignore"):
        finite = (np.abs(xy) < _MAX_COORD).all(axis=1)
    if not finite.all():
        bad = int((~finite).sum())
        warns.append(f"{name}: {bad} sample{'s' if bad > 1 else ''} with invalid "
                     f"coordinates left out")
        xy = xy[finite]
        t = t[finite] if t is not None and len(t) == len(finite) else None
        p = p[finite] if p is not None and len(p) == len(finite) else None
    if len(xy) == 0:
        warns.append(f"{name} has no usable samples: draw it again")
        return None
    keep = _thin(xy, float(cfg.get("min_sample_gap_px", 1.0)))
    xy = xy[keep]
    raw_len = float(np.linalg.norm(np.diff(xy, axis=0), axis=1).sum()) if len(xy) > 1 else 0.0
    if raw_len < min_len:
        what = "a dot" if raw_len < 1e-6 else f"{raw_len:.0f} px"
        warns.append(f"{name} is too short ({what}; at least {min_len:.0f} px): draw it again")
        return None
    extra = None
    if t is not None and p is not None and len(t) == len(keep) and len(p) == len(keep):
        extra = np.stack([np.asarray(t, float)[keep], np.asarray(p, float)[keep]], axis=1)
    pts, _ = smooth_resample(xy, float(cfg["resample_px"]), float(cfg["smoothing"]), extra)
    # The ends are where the pen went down and up: joints (head, hands, feet) sit there,
    # not where the smoothing spline happens to end.
    pts[0], pts[-1] = xy[0], xy[-1]
    length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
    return _Prepared(pts, length, xy)


# -- geometry helpers ------------------------------------------------------------------

def _arclen(pts: np.ndarray) -> np.ndarray:
    return np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])


def _point_at(pts: np.ndarray, s: np.ndarray, target: float) -> np.ndarray:
    return np.array([np.interp(target, s, pts[:, 0]), np.interp(target, s, pts[:, 1])])


def _dist_to_polyline(q: np.ndarray, pts: np.ndarray) -> tuple[float, float]:
    """Distance from point q to a polyline and the arc length of the nearest point."""
    if len(pts) < 2:
        return float(np.linalg.norm(pts[0] - q)), 0.0
    a, b = pts[:-1], pts[1:]
    d = b - a
    dd = np.maximum((d * d).sum(axis=1), 1e-12)
    u = np.clip(((q - a) * d).sum(axis=1) / dd, 0.0, 1.0)
    near = a + u[:, None] * d
    dist = np.linalg.norm(near - q, axis=1)
    j = int(np.argmin(dist))
    s = _arclen(pts)
    return float(dist[j]), float(s[j] + u[j] * np.sqrt(dd[j]))


def _segment_to_polyline(p0: np.ndarray, p1: np.ndarray, pts: np.ndarray) -> float:
    """Arc length of the polyline point nearest to the segment p0-p1."""
    # Nearest polyline vertex to the segment; resampled strokes are dense enough.
    d = p1 - p0
    dd = max(float(d @ d), 1e-12)
    u = np.clip(((pts - p0) @ d) / dd, 0.0, 1.0)
    dist = np.linalg.norm(pts - (p0 + u[:, None] * d), axis=1)
    return float(_arclen(pts)[int(np.argmin(dist))])


def _line_crossings(p0: np.ndarray, p1: np.ndarray, pts: np.ndarray,
                    lo: float, hi: float) -> np.ndarray:
    """Arc lengths where the polyline crosses the line p0 + v (p1 - p0), v in [lo, hi]."""
    a, b = pts[:-1], pts[1:]
    r = p1 - p0
    e = b - a

    def cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return x[..., 0] * y[..., 1] - x[..., 1] * y[..., 0]

    den = cross(r, e)
    ok = np.abs(den) > 1e-12
    den = np.where(ok, den, 1.0)
    w = a - p0
    v = cross(w, e) / den      # along the line
    u = cross(w, r) / den      # along the torso segment
    hit = ok & (u >= 0.0) & (u <= 1.0) & (v >= lo) & (v <= hi)
    s = _arclen(pts)
    return (s[:-1] + u * np.linalg.norm(e, axis=1))[hit]


def _corner_on_raw(raw: np.ndarray, corner: np.ndarray, start: np.ndarray, end: np.ndarray,
                   radius: float) -> np.ndarray:
    """Put a corner found on the smoothed stroke onto the pen's own samples.

    The spline rounds a sharp corner by a few pixels; the corner vertex of a
    start-corner-end polyline is its point farthest from the chord start-end, so among
    the raw samples within ``radius`` of the smoothed corner take the farthest from it.
    """
    near = raw[np.sum((raw - corner) ** 2, axis=1) <= radius * radius]
    if len(near) == 0:
        return corner.copy()
    chord = end - start
    cn = np.linalg.norm(chord)
    if cn < 1e-9:
        return corner.copy()
    rel = near - start
    dist = np.abs(rel[:, 0] * chord[1] - rel[:, 1] * chord[0]) / cn
    return near[int(np.argmax(dist))].copy()


def _midpoint(pts: np.ndarray) -> np.ndarray:
    s = _arclen(pts)
    return _point_at(pts, s, 0.5 * s[-1])


# -- labelling -------------------------------------------------------------------------

def _orient_limb_cost(pts: np.ndarray, anchor_pts: np.ndarray, scale: float) -> tuple[float, bool]:
    """Best (cost, reversed) for a limb whose start must lie near ``anchor_pts``."""
    d0 = np.min(np.linalg.norm(anchor_pts - pts[0], axis=1))
    d1 = np.min(np.linalg.norm(anchor_pts - pts[-1], axis=1))
    fwd, rev = d0 / scale, d1 / scale + _REVERSE_LIMB_COST
    return (fwd, False) if fwd <= rev else (rev, True)


def _decide_head(torso: np.ndarray, limbs: dict[str, np.ndarray], scale: float) -> bool:
    """True if the torso's *last* point is the head (it was drawn pelvis → head)."""
    s = _arclen(torso)
    f = s / s[-1]
    costs = []
    for head_last in (False, True):
        upper = torso[f >= 1.0 - _UPPER_TORSO] if head_last else torso[f <= _UPPER_TORSO]
        pelvis = torso[:1] if head_last else torso[-1:]
        c = _REVERSE_TORSO_COST if head_last else 0.0
        for role, pts in limbs.items():
            anchor = upper if "arm" in role else pelvis
            c += _orient_limb_cost(pts, anchor, scale)[0]
        costs.append(c)
    return costs[1] < costs[0]


def _paired_starts(a: np.ndarray, b: np.ndarray) -> tuple[bool, bool]:
    """Without a torso: orient two limbs so that their starts are closest (they share a
    trunk point), drawing order breaking ties. Returns (a reversed, b reversed)."""
    best = None
    for ra in (False, True):
        for rb in (False, True):
            pa, pb = (a[-1] if ra else a[0]), (b[-1] if rb else b[0])
            cost = np.linalg.norm(pa - pb) + 1e-6 * (ra + rb)
            if best is None or cost < best[0]:
                best = (cost, ra, rb)
    return best[1], best[2]


def label_posture(strokes: Sequence[Any], config_sketch_table: Mapping[str, Any] | None = None,
                  *, canvas: tuple[float, float] | None = None) -> LabelledPosture:
    """Label the 12 joints of one sketched posture and compute its LD feature.

    Parameters
    ----------
    strokes : sequence of Stroke or array (n, 2)
        The posture's strokes in drawing order (canvas pixels, y down).
    config_sketch_table : mapping, optional
        The ``[sketch]`` configuration table (missing keys take the shipped defaults).
    canvas : (w, h), optional
        Canvas size in pixels: scales the "too short" threshold and defines the y flip.
        Without it the figure's bounding box is used.

    Returns
    -------
    LabelledPosture
        Never raises for bad drawing; see its ``warnings`` and ``present``.

    Raises
    ------
    SketchError
        ``strokes`` is not a sequence of point arrays at all.
    """
    cfg = sketch_settings(config_sketch_table)
    warns: list[str] = []
    if isinstance(strokes, (str, bytes)) or not hasattr(strokes, "__len__"):
        raise SketchError("strokes must be a sequence of strokes")
    n = len(strokes)
    if n > len(STROKES):
        extra = f"stroke {len(STROKES) + 1}" if n == len(STROKES) + 1 else \
            f"strokes {len(STROKES) + 1}-{n}"
        warns.append(f"{n} strokes: a posture has {len(STROKES)} ({', '.join(STROKES)}); "
                     f"{extra} ignored (undo {'it' if n == len(STROKES) + 1 else 'them'})")
    elif n < len(STROKES):
        missing = list(STROKES[n:])
        what = missing[0] if len(missing) == 1 else ", ".join(missing[:-1]) + " and " + missing[-1]
        if n == 0:
            warns.append("no strokes: draw the torso (head to pelvis), then the right arm, "
                         "left arm, right leg and left leg")
        else:
            warns.append(f"only {n} stroke{'s' if n > 1 else ''}: draw the {what}")

    # Threshold for "too short": a fraction of the canvas diagonal (or of the figure's).
    if canvas is not None:
        diag = float(np.hypot(*canvas))
    else:
        pts_all = [np.asarray(_as_points(s)[0], float) for s in strokes[:len(STROKES)]]
        pts_all = [p[np.isfinite(p).all(axis=1)] for p in pts_all if len(p)]
        pts_all = [p for p in pts_all if len(p)]
        diag = float(np.linalg.norm(np.ptp(np.concatenate(pts_all), axis=0))) if pts_all else 0.0
    # Never below 2 px: a stroke must have a direction, whatever the canvas.
    min_len = max(float(cfg["min_stroke_fraction"]) * diag, 2.0)

    prepared: dict[str, _Prepared] = {}
    for i, stroke in enumerate(strokes[:len(STROKES)]):
        prep = _prepare(stroke, i, cfg, min_len, warns)
        if prep is not None:
            prepared[STROKES[i]] = prep

    joints = np.full((N_JOINTS, 2), np.nan)
    out_strokes: dict[str, np.ndarray] = {}
    corner_found: dict[str, bool] = {}
    limbs = {r: p.pts for r, p in prepared.items() if r != "torso"}
    torso = prepared["torso"].pts if "torso" in prepared else None
    neck_ok = True

    if torso is not None:
        scale = max(prepared["torso"].length, 1e-6)
        if _decide_head(torso, limbs, scale):
            torso = torso[::-1].copy()
        s_t = _arclen(torso)
        L = s_t[-1]
        joints[JOINT_INDEX["head"]] = torso[0]
        joints[JOINT_INDEX["pelvis"]] = torso[-1]
        upper = torso[s_t <= _UPPER_TORSO * L]
        # Orient each limb: start at the trunk (arms: upper torso, legs: pelvis).
        for role in list(limbs):
            anchor = upper if "arm" in role else torso[-1:]
            if _orient_limb_cost(limbs[role], anchor, scale)[1]:
                limbs[role] = limbs[role][::-1].copy()
        # Neck: torso ∩ line through the arm starts; two passes so that hands and starts
        # agree ("hand = the end away from the neck").
        arms = [r for r in ("right arm", "left arm") if r in limbs]
        s_neck = None
        for _ in range(2):
            starts = [limbs[r][0] for r in arms]
            if len(starts) == 2 and np.linalg.norm(starts[1] - starts[0]) > _SAME_POINT * L:
                p0, p1 = starts
                mid = 0.5 * (p0 + p1)
                cross = _line_crossings(p0, p1, torso, -_LINE_MARGIN, 1.0 + _LINE_MARGIN)
                if len(cross):
                    pts_c = np.stack([_point_at(torso, s_t, c) for c in cross])
                    s_neck = float(cross[np.argmin(np.linalg.norm(pts_c - mid, axis=1))])
                else:
                    s_neck = _segment_to_polyline(p0, p1, torso)
            elif starts:
                s_neck = _dist_to_polyline(np.mean(starts, axis=0), torso)[1]
            else:
                s_neck = float(cfg["neck_fraction"]) * L
                warns.append(f"no arms: the neck is placed at {cfg['neck_fraction']:.0%} of "
                             f"the torso")
                break
            neck = _point_at(torso, s_t, s_neck)
            flipped = False
            for r in arms:
                if np.linalg.norm(limbs[r][0] - neck) > np.linalg.norm(limbs[r][-1] - neck):
                    limbs[r] = limbs[r][::-1].copy()
                    flipped = True
            if not flipped:
                break
        neck = _point_at(torso, s_t, s_neck)
        if s_neck < 0.03 * L:
            neck_ok = False
            warns.append("the arms start at the very top of the torso: draw the head as part "
                         "of the torso stroke (head to pelvis)")
        elif s_neck > 0.9 * L:
            warns.append("the arms start near the pelvis: arms start at the shoulders")
        joints[JOINT_INDEX["neck"]] = neck
        frac = float(cfg["spine_fraction"])
        joints[JOINT_INDEX["spine"]] = _point_at(torso, s_t, s_neck + frac * (L - s_neck))
        out_strokes["torso"] = torso
        tol = float(cfg["attach_tolerance"]) * L
        for r in arms:
            d = _dist_to_polyline(limbs[r][0], upper)[0]
            if d > tol:
                warns.append(f"{_stroke_name(STROKES.index(r))} starts far from the torso "
                             f"({d:.0f} px): arms start at the torso")
        for r in ("right leg", "left leg"):
            if r in limbs:
                d = float(np.linalg.norm(limbs[r][0] - torso[-1]))
                if d > tol:
                    warns.append(f"{_stroke_name(STROKES.index(r))} starts far from the "
                                 f"pelvis ({d:.0f} px): legs start at the pelvis")
    else:
        # No torso: the trunk joints the limbs need come from where they start.
        for a, b in (("right arm", "left arm"), ("right leg", "left leg")):
            if a in limbs and b in limbs:
                ra, rb = _paired_starts(limbs[a], limbs[b])
                if ra:
                    limbs[a] = limbs[a][::-1].copy()
                if rb:
                    limbs[b] = limbs[b][::-1].copy()
        arm_starts = [limbs[r][0] for r in ("right arm", "left arm") if r in limbs]
        leg_starts = [limbs[r][0] for r in ("right leg", "left leg") if r in limbs]
        if arm_starts:
            joints[JOINT_INDEX["neck"]] = np.mean(arm_starts, axis=0)
        if leg_starts:
            joints[JOINT_INDEX["pelvis"]] = np.mean(leg_starts, axis=0)

    # Limbs: trunk end → corner (elbow / knee) → far end (hand / foot).
    method = str(cfg["corner_method"])
    for role, (mid_name, end_name, root_name) in {
        "right arm": ("r_elbow", "r_hand", "neck"), "left arm": ("l_elbow", "l_hand", "neck"),
        "right leg": ("r_knee", "r_foot", "pelvis"), "left leg": ("l_knee", "l_foot", "pelvis"),
    }.items():
        if role not in limbs:
            continue
        pts = limbs[role]
        root = joints[JOINT_INDEX[root_name]]
        if (np.isfinite(root).all()
                and np.linalg.norm(pts[0] - root) > np.linalg.norm(pts[-1] - root)):
            pts = pts[::-1].copy()  # the far end from neck / pelvis is the hand / foot
        k = find_limb_corner(pts, method=method, min_bend_deg=float(cfg["min_corner_deg"]),
                             window=int(cfg["straw_window"]), ratio=float(cfg["straw_ratio"]))
        if k is None:
            joints[JOINT_INDEX[mid_name]] = _midpoint(pts)
        else:
            joints[JOINT_INDEX[mid_name]] = _corner_on_raw(
                prepared[role].raw, pts[k], pts[0], pts[-1], 2.0 * float(cfg["resample_px"]))
        corner_found[role] = k is not None
        joints[JOINT_INDEX[end_name]] = pts[-1]
        out_strokes[role] = pts

    # Which limbs are present: their strokes were usable and their joints known.
    present = np.zeros(N_LIMBS, dtype=bool)
    for role, limb_ids in STROKE_LIMBS.items():
        if role in out_strokes or (role == "torso" and torso is not None):
            present[list(limb_ids)] = True
    if not neck_ok:
        present[0] = False
    present &= np.isfinite(joints[LIMB_FROM]).all(axis=1) & np.isfinite(joints[LIMB_TO]).all(axis=1)

    h = canvas[1] if canvas is not None else 0.0
    yup = np.stack([joints[:, 0], h - joints[:, 1]], axis=1)
    directions, lengths = limb_directions(np.nan_to_num(yup))
    present &= lengths > 1e-9
    directions = np.where(present[:, None], directions, 0.0)
    lengths = np.where(present, lengths, 0.0)
    if not present.all() and present.any():
        missing = [r for r, ids in STROKE_LIMBS.items() if not present[list(ids)].all()]
        warns.append(f"matching on {int(present.sum())} of {N_LIMBS} limbs "
                     f"(missing: {', '.join(missing)})")
    elif not present.any() and n:
        warns.append("nothing to match: no limb could be labelled")
    return LabelledPosture(joints, directions, lengths, present, warns,
                           None if canvas is None else (float(canvas[0]), float(canvas[1])),
                           out_strokes, corner_found)


def label_log(log: StrokeLog, config_sketch_table: Mapping[str, Any] | None = None
              ) -> list[LabelledPosture]:
    """Label every posture of a read stroke log (see :func:`label_posture`)."""
    return [label_posture(p, config_sketch_table, canvas=log.canvas) for p in log.postures]


__all__ = ["LabelledPosture", "SketchError", "label_log", "label_posture", "smooth_resample",
           "sketch_settings"]
