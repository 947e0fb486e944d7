"""Phase 3 of sketch understanding: joints of a read figure.

Given what each part of the figure was drawn as -- the trunk as one polyline from its head
end to the pelvis (a drawn head loop or dot put in front of it), and each limb as a
polyline -- place the 12 joints:

- which trunk end is the head is decided from all limbs together (legs start at the
  pelvis, arms on the upper trunk); the drawing direction only breaks ties. The same
  decision orients each limb (its start is the end at the trunk);
- neck = where the trunk crosses the line joining the two arms' starts (the nearest trunk
  point if it does not); spine = halfway by arc length from neck to pelvis;
- hands / feet = the limb ends away from the neck / pelvis; elbow / knee = where the
  lines of the two straight stretches either side of the limb's corner
  (:func:`sketchmo.core.sketch.corners.find_limb_corner`) meet
  (:func:`~sketchmo.core.sketch.corners.fillet_corner`: a rounded corner is cut), else
  that corner put back on the pen's samples, or the limb's arc-length midpoint if it has
  no corner.

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from sketchmo.core.model.body import ARMS, JOINT_INDEX, LEGS, N_JOINTS, LimbRole
from sketchmo.core.sketch.corners import (bend_angle_deg, fillet_corner, find_limb_corner,
                                          find_limb_corners)
from sketchmo.core.sketch.curves import (arc_length, nearest_on_polyline, norm, norms, point_at,
                                         points_at, polyline_length)
from sketchmo.core.sketch.settings import SketchSettings

__all__ = ["LIMB_JOINTS", "Figure", "corners_on_raw", "orient_figure",
           "place_joints", "place_limbs", "place_trunk", "place_trunk_without_torso"]

#: Joints of each limb: (corner, far end, root).
LIMB_JOINTS = {
    LimbRole.RIGHT_ARM: ("r_elbow", "r_hand", "neck"), LimbRole.LEFT_ARM: ("l_elbow", "l_hand", "neck"),
    LimbRole.RIGHT_LEG: ("r_knee", "r_foot", "pelvis"), LimbRole.LEFT_LEG: ("l_knee", "l_foot", "pelvis"),
}
_J = JOINT_INDEX


@dataclass
class Figure:
    """Joints placed on a read figure (canvas px, y down; NaN where unknown)."""

    joints: np.ndarray
    strokes: dict[str, np.ndarray] = field(default_factory=dict)
    corner_found: dict[str, bool] = field(default_factory=dict)
    neck_ok: bool = True
    #: Arc length of the neck along ``strokes["torso"]`` (None without a trunk).
    s_neck: float | None = None


def _line_crossings(p0: np.ndarray, p1: np.ndarray, pts: np.ndarray, s: np.ndarray,
                    lo: float, hi: float) -> np.ndarray:
    """Arc lengths where the polyline ``pts`` (cumulative arc length ``s``) crosses the
    line p0 + v (p1 - p0), v in [lo, hi]."""
    (ox, oy), (r1, r2) = p0, p1 - p0
    ex, ey = pts[1:, 0] - pts[:-1, 0], pts[1:, 1] - pts[:-1, 1]
    wx, wy = pts[:-1, 0] - ox, pts[:-1, 1] - oy
    den = r1 * ey - r2 * ex
    ok = np.abs(den) > 1e-12
    den = np.where(ok, den, 1.0)
    v, u = (wx * ey - wy * ex) / den, (wx * r2 - wy * r1) / den
    hit = ok & (u >= 0.0) & (u <= 1.0) & (v >= lo) & (v <= hi)
    return (s[:-1] + u * np.sqrt(ex * ex + ey * ey))[hit]


def _neck_from_starts(starts: list[np.ndarray], torso: np.ndarray, s_t: np.ndarray,
                      settings: SketchSettings) -> float:
    """Arc length of the neck along the trunk from the arm starts (where the line through
    them crosses it: ``arm_starts_apart``, ``arm_line_margin``)."""
    L = s_t[-1]
    if len(starts) == 2 and norm(starts[1] - starts[0]) > settings.arm_starts_apart * L:
        p0, p1 = starts
        margin = settings.arm_line_margin
        cross = _line_crossings(p0, p1, torso, s_t, -margin, 1.0 + margin)
        if len(cross) == 1:             # the usual case: no nearest of several to find
            return float(cross[0])
        if len(cross):
            pts_c = points_at(torso, s_t, cross)
            return float(cross[np.argmin(norms(pts_c - 0.5 * (p0 + p1)))])
        d = p1 - p0
        u = np.clip(((torso - p0) @ d) / max(float(d @ d), 1e-12), 0.0, 1.0)
        return float(s_t[int(np.argmin(norms(torso - (p0 + u[:, None] * d))))])
    return nearest_on_polyline(np.mean(starts, axis=0), torso)[1]


def orient_figure(torso: np.ndarray, limbs: dict[str, np.ndarray], settings: SketchSettings
                  ) -> tuple[bool, np.ndarray, list[bool]]:
    """Which trunk end is the head, and which limbs to read from their last point.

    All limbs decide the trunk together: each limb costs the distance (in trunk lengths)
    from its start to where it belongs -- an arm to the nearest point of the upper trunk
    (``settings.upper_torso``), a leg to the pelvis end -- its start being whichever end is
    cheaper, reading it backwards costing ``settings.orient_reverse_limb_cost`` more; the
    trunk read pelvis -> head costs ``settings.orient_reverse_torso_cost`` more. One table of distances from
    every limb end to every trunk point serves both orientations.

    Parameters
    ----------
    torso : array, shape (m, 2)
    limbs : dict role -> array (k, 2)

    Returns
    -------
    head_last : bool
        The trunk's *last* point is the head (it was drawn pelvis -> head).
    s_t : array, shape (m,)
        Arc length along the trunk as oriented (head first).
    reverse : list of bool, one per limb in ``limbs`` order
        Read the limb from its last point (so that it starts at the trunk so oriented).
    """
    s = arc_length(torso)
    scale = max(float(s[-1]), 1e-6)
    if not limbs:
        return False, s, []
    f = s / max(s[-1], 1e-12)
    is_arm = np.array([LimbRole(r).is_arm for r in limbs])
    ends = np.array([[p[0], p[-1]] for p in limbs.values()])             # (L, 2, 2)
    dist = norms(ends[:, :, None, :] - torso[None, None])                # (L, 2, m)

    def limb_costs(upper: np.ndarray, pelvis: int) -> np.ndarray:
        """(forwards, reversed) cost of each limb, shape (L, 2)."""
        near_upper = np.where(upper, dist, np.inf).min(axis=2)
        costs = np.where(is_arm[:, None], near_upper, dist[:, :, pelvis]) / scale
        costs[:, 1] += settings.orient_reverse_limb_cost
        return costs

    total = []
    for last in (False, True):
        upper = f >= 1.0 - settings.upper_torso if last else f <= settings.upper_torso
        torso_cost = settings.orient_reverse_torso_cost if last else 0.0
        total.append(torso_cost + limb_costs(upper, 0 if last else -1).min(axis=1).sum())
    head_last = bool(total[1] < total[0])
    if head_last:
        torso = torso[::-1]
        dist = dist[:, :, ::-1]
        s = arc_length(torso)
    costs = limb_costs(s <= settings.upper_torso * s[-1], -1)
    return head_last, s, (costs[:, 0] > costs[:, 1]).tolist()


def _same_point(p: np.ndarray, q: np.ndarray) -> bool:
    """Whether two points, shape (2,), are the very same (a stroke cut in two: both pieces
    keep the cut's point); on Python floats, which compare far cheaper than a numpy call."""
    return p.tolist() == q.tolist()


def _shared_starts(limbs: Mapping[str, np.ndarray]) -> dict[str, bool]:
    """The arms, and the legs, that share an end point (one stroke of both, cut where it
    turns at the shoulders or hips, or where it crosses the trunk): both start there.

    Parameters
    ----------
    limbs : dict role -> array (k, 2)

    Returns
    -------
    dict role -> bool
        For each limb of such a pair, whether to read it from its last point.
    """
    out = {}
    for a, b in (ARMS, LEGS):
        if a not in limbs or b not in limbs:
            continue
        for ra in (False, True):
            for rb in (False, True):
                start_a = limbs[a][-1] if ra else limbs[a][0]
                start_b = limbs[b][-1] if rb else limbs[b][0]
                if a not in out and _same_point(start_a, start_b):
                    out[a], out[b] = ra, rb
    return out


def place_trunk(fig: Figure, torso: np.ndarray, limbs: dict[str, np.ndarray],
                settings: SketchSettings, warns: list[str]) -> None:
    """Head, neck, spine and pelvis on the trunk; orients ``torso`` and ``limbs`` in place
    (trunk head -> pelvis, limbs trunk -> far end)."""
    head_last, s_t, reverse = orient_figure(torso, limbs, settings)
    if head_last:
        torso = torso[::-1].copy()
    L = s_t[-1]
    # A pair drawn in one stroke starts where the stroke turned, whatever the distances say
    # (a cartoon's big head puts the shoulders low on the trunk drawn through it).
    paired = _shared_starts(limbs)
    for role, rev in zip(list(limbs), reverse):
        if paired.get(role, rev):
            limbs[role] = limbs[role][::-1].copy()
    arms = [r for r in ARMS if r in limbs]
    if not arms:
        s_neck = settings.neck_fraction * L
        warns.append(f"no arms: the neck is placed at {settings.neck_fraction:.0%} of the torso")
    frac = settings.spine_fraction

    def neck_and_spine(s_neck: float) -> np.ndarray:
        return points_at(torso, s_t, np.array([s_neck, s_neck + frac * (L - s_neck)]))

    neck_spine = None if arms else neck_and_spine(s_neck)
    # Two passes so that hands and starts agree ("hand = the end away from the neck").
    for _ in range(2 if arms else 0):
        s_neck = _neck_from_starts([limbs[r][0] for r in arms], torso, s_t, settings)
        neck_spine = neck_and_spine(s_neck)
        flipped = False
        for r in arms:
            to_start, to_end = norms(limbs[r][[0, -1]] - neck_spine[0])
            if to_start > to_end and r not in paired:
                limbs[r] = limbs[r][::-1].copy()
                flipped = True
        if not flipped:
            break
    if s_neck < settings.neck_at_top * L:
        fig.neck_ok = False
        warns.append("the arms start at the very top of the torso: draw the head too "
                     "(a circle, or the torso stroke from the top of the head)")
    elif s_neck > settings.neck_at_pelvis * L:
        warns.append("the arms start near the pelvis: arms start at the shoulders")
    fig.joints[_J["head"]], fig.joints[_J["pelvis"]] = torso[0], torso[-1]
    fig.joints[[_J["neck"], _J["spine"]]] = neck_spine
    fig.strokes["torso"], fig.s_neck = torso, s_neck


def place_trunk_without_torso(fig: Figure, limbs: dict[str, np.ndarray]) -> None:
    """No trunk drawn: neck and pelvis from where the arms / legs start (orienting each
    pair of limbs so that their starts are closest)."""
    for a, b in (ARMS, LEGS):
        if a in limbs and b in limbs:
            best = min(((np.linalg.norm((limbs[a][-1] if ra else limbs[a][0])
                                        - (limbs[b][-1] if rb else limbs[b][0]))
                         + 1e-6 * (ra + rb), ra, rb)
                        for ra in (False, True) for rb in (False, True)))
            if best[1]:
                limbs[a] = limbs[a][::-1].copy()
            if best[2]:
                limbs[b] = limbs[b][::-1].copy()
    for root, roles in (("neck", ARMS), ("pelvis", LEGS)):
        starts = [limbs[r][0] for r in roles if r in limbs]
        if starts:
            fig.joints[_J[root]] = np.mean(starts, axis=0)


def corners_on_raw(raws: list[np.ndarray], corners: np.ndarray, starts: np.ndarray,
                   ends: np.ndarray, radius: float) -> np.ndarray:
    """Put corners found on the resampled strokes onto the pen's own samples: among the
    raw samples within ``radius`` of a corner, the one farthest from the chord start-end
    (the corner vertex of a start-corner-end polyline; resampling cuts it by a few px).

    Parameters
    ----------
    raws : list of L arrays, shape (n_i, 2)
    corners, starts, ends : arrays, shape (L, 2)
    radius : float

    Returns
    -------
    array, shape (L, 2)
        The corner itself where no sample is that close or the chord has no length.
    """
    out = corners.copy()
    for i, raw in enumerate(raws):
        chord = ends[i] - starts[i]
        chord_len = norm(chord)
        near_x, near_y = raw[:, 0] - corners[i, 0], raw[:, 1] - corners[i, 1]
        near = near_x * near_x + near_y * near_y <= radius * radius
        if chord_len < 1e-9 or not near.any():
            continue
        off_chord = np.abs((raw[:, 0] - starts[i, 0]) * chord[1]
                           - (raw[:, 1] - starts[i, 1]) * chord[0]) / chord_len
        out[i] = raw[np.where(near, off_chord, -1.0).argmax()]
    return out


def _hugs_root(root: np.ndarray, corner: np.ndarray, limb: np.ndarray, gap: float,
               max_bend_deg: float) -> bool:
    """Whether a limb's corner is a slight bend within ``gap`` of its length from the
    joint it hangs from (neck / pelvis): a person sees a straight limb there, the bend
    being where a merged stroke turned at the shoulder or the pen rounded it, and an
    upper limb that short would give the feature the direction of a few pixels. A sharp
    bend there is kept (an upper arm pointing at the viewer).

    Parameters
    ----------
    root, corner : arrays, shape (2,)
    limb : array, shape (n, 2)
        From the trunk end to the hand / foot.
    gap : float
        Fraction of the limb's length.
    max_bend_deg : float
        Bends (limb start -> corner -> end) below it count as slight.
    """
    if math.isnan(root[0]) or math.isnan(root[1]):
        return False
    return bool(norm(corner - root) < gap * polyline_length(limb)
                and bend_angle_deg(limb[0], corner, limb[-1]) < max_bend_deg)


def _ankle_before_foot(leg: np.ndarray, settings: SketchSettings) -> int | None:
    """Where a leg drawn with its foot ends: the index of its ankle, when its far end is a
    short, straight, nearly level stretch (the foot: at most ``foot_length`` of the leg,
    within ``foot_level_deg`` of level) turning off the shin by ``foot_turn_deg`` or
    more; else None. The knee is looked for above it (the foot's turn is sharper than
    most knees') and the foot joint, an ankle in the data, put there.

    Parameters
    ----------
    leg : array, shape (n, 2)
        From the pelvis, evenly spaced.
    settings : SketchSettings
    """
    s = arc_length(leg)
    length = s[-1]
    if len(leg) < 6 or length <= 0:
        return None
    # Ankles where the foot would be 5 % .. foot_length of the leg long.
    ankles = np.flatnonzero((s >= (1.0 - settings.foot_length) * length)
                            & (s <= 0.95 * length) & (s > 0))
    if len(ankles) == 0:
        return None
    foot = leg[-1] - leg[ankles]                                            # (K, 2)
    foot_len = norms(foot)
    level = np.abs(foot[:, 1]) <= np.tan(np.radians(settings.foot_level_deg)) * np.abs(foot[:, 0])
    straight = foot_len >= 0.9 * (length - s[ankles])
    if not (level & straight).any():        # most legs: no foot, whatever the turn
        return None
    # The shin's direction into the ankle: over twice the foot's length (or to the pelvis).
    shin_from = np.searchsorted(s, np.maximum(s[ankles] - 2.0 * (length - s[ankles]), 0.0))
    shin = leg[ankles] - leg[np.minimum(shin_from, ankles - 1)]
    cos = (foot * shin).sum(axis=1) / np.maximum(foot_len * norms(shin), 1e-12)
    turn = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    ok = (turn >= settings.foot_turn_deg) & level & straight
    if not ok.any():
        return None
    return int(ankles[np.where(ok, turn, -1.0).argmax()])


def _merged(role: LimbRole, limbs: Mapping[str, np.ndarray]) -> bool:
    """Whether a limb starts at the very same point as the other limb of its pair: both
    arms or both legs drawn in one stroke, cut where they meet. Such a stroke is drawn
    loosely: its apex lies off the trunk or across it (a hand's tremor, the pen's noise),
    each limb's first stretch from it being a stub or an overshoot, and a shaky hand
    leaves a hook at each end (``merged_root_gap``, ``corner_end_gap``)."""
    pair = ARMS if role in ARMS else LEGS
    other = pair[1] if role == pair[0] else pair[0]
    return other in limbs and _same_point(limbs[role][0], limbs[other][0])


def place_limbs(fig: Figure, limbs: dict[str, np.ndarray], raws: Mapping[str, np.ndarray],
                settings: SketchSettings) -> None:
    """Elbows / knees and hands / feet: trunk end -> corner -> far end."""
    roles = [r for r in LIMB_JOINTS if r in limbs]
    for role in roles:
        # The end far from the neck / pelvis is the hand / foot (no root: NaN, as drawn).
        to_start, to_end = norms(limbs[role][[0, -1]] - fig.joints[_J[LIMB_JOINTS[role][2]]])
        if to_start > to_end:
            limbs[role] = limbs[role][::-1].copy()
        if role in LEGS:
            ankle = _ankle_before_foot(limbs[role], settings)
            if ankle is not None:
                limbs[role] = limbs[role][:ankle + 1]
    method, min_bend = settings.corner_method, settings.min_corner_deg
    if method == "polyline":
        merged = [_merged(r, limbs) for r in roles]
        corners = find_limb_corners(
            [limbs[r] for r in roles], min_bend_deg=min_bend,
            root_gap=[settings.merged_root_gap if m else settings.corner_root_gap
                      for m in merged],
            end_gap=[settings.corner_end_gap if m else 0.0 for m in merged])
    else:
        corners = [find_limb_corner(limbs[r], method=method, min_bend_deg=min_bend,
                                    window=settings.straw_window,
                                    ratio=settings.straw_ratio) for r in roles]
    bent = [(r, k) for r, k in zip(roles, corners) if k is not None]
    if bent:
        on_raw = corners_on_raw([raws[r] for r, _ in bent],
                                np.array([limbs[r][k] for r, k in bent]),
                                np.array([limbs[r][0] for r, _ in bent]),
                                np.array([limbs[r][-1] for r, _ in bent]),
                                2.0 * settings.resample_px)
        for (role, k), at in zip(bent, on_raw):
            meet = (fillet_corner(limbs[role], k, at, min_bend_deg=min_bend,
                                  max_shift=settings.fillet_max_shift,
                                  max_wobble=settings.fillet_max_wobble,
                                  slack=settings.fillet_slack,
                                  tolerance_sd=settings.fillet_tolerance_sd,
                                  min_tolerance=settings.fillet_min_tolerance_px)
                    if settings.corner_at == "lines" else None)
            fig.joints[_J[LIMB_JOINTS[role][0]]] = at if meet is None else meet
    for role, k in zip(roles, corners):
        mid_name, end_name, root_name = LIMB_JOINTS[role]
        pts = limbs[role]
        if k is not None and _hugs_root(fig.joints[_J[root_name]], fig.joints[_J[mid_name]],
                                        pts, settings.slight_root_gap,
                                        settings.slight_root_bend_deg):
            k = None
        if k is None:
            s = arc_length(pts)
            fig.joints[_J[mid_name]] = point_at(pts, s, 0.5 * s[-1])
        fig.corner_found[role] = k is not None
        fig.joints[_J[end_name]] = pts[-1]
        fig.strokes[role] = pts


def place_joints(torso: np.ndarray | None, limbs: dict[str, np.ndarray],
                 raws: Mapping[str, np.ndarray], settings: SketchSettings,
                 warns: list[str]) -> Figure:
    """All joints of a read figure.

    Parameters
    ----------
    torso : array, shape (m, 2), or None
        The trunk polyline, head loop / dot in front if one was drawn.
    limbs : dict role -> array (k, 2)
        "right arm", "left arm", "right leg", "left leg" (any subset).
    raws : dict role -> array (n, 2)
        The pen samples each limb was drawn with (corners are put back on them).
    """
    fig = Figure(np.full((N_JOINTS, 2), np.nan))
    limbs = dict(limbs)
    if torso is not None:
        place_trunk(fig, torso, limbs, settings, warns)
    else:
        place_trunk_without_torso(fig, limbs)
    place_limbs(fig, limbs, raws, settings)
    if torso is not None and _apex_skipped(fig, raws, settings):
        _standard_neck(fig, settings)
    return fig


def _apex_skipped(fig: Figure, raws: Mapping[str, np.ndarray], settings: SketchSettings
                  ) -> bool:
    """Whether both arms start at one point (a stroke of both arms cut where it crosses
    the trunk) that no pen sample of theirs is near (within ``skipped_apex_gap`` trunk
    lengths): the stroke's turn at the shoulders fell between two samples (a slow frame
    loop), so where its chord crosses the trunk does not say where the neck is."""
    if not all(r in fig.strokes for r in ARMS):
        return False
    L = polyline_length(fig.strokes["torso"])
    start = fig.strokes[ARMS[0]][0]
    if norm(fig.strokes[ARMS[1]][0] - start) > settings.arm_starts_apart * L:
        return False
    samples = np.concatenate([raws[r] for r in ARMS])
    return bool(norms(samples - start).min() > settings.skipped_apex_gap * L)


def _standard_neck(fig: Figure, settings: SketchSettings) -> None:
    """Neck and spine where they are with no arm drawn: the neck ``neck_fraction`` of the
    trunk down from the head, the spine ``spine_fraction`` of the way on to the pelvis."""
    torso = fig.strokes["torso"]
    s_t = arc_length(torso)
    s_neck = settings.neck_fraction * s_t[-1]
    fig.joints[[_J["neck"], _J["spine"]]] = points_at(
        torso, s_t, np.array([s_neck, s_neck + settings.spine_fraction * (s_t[-1] - s_neck)]))
    fig.s_neck = s_neck
