"""Phase 4 of sketch understanding: which limbs are present, and what to tell the user.

Messages name the real problem in the user's words: which part is missing ("no left leg
found"), which stroke was left out and why ("stroke 7 looks like a ground line, not part
of the figure", "stroke 1 looks like a mat"), which limb starts far from the trunk. They never ask to undo a stroke
that was read as part of the figure.
"""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from sketchmo.core.model.body import LIMB_FROM, LIMB_TO, N_LIMBS, PARTS, STROKE_LIMBS, LimbRole
from sketchmo.core.sketch.clean import CleanStroke
from sketchmo.core.sketch.curves import norm, norms, polyline_length
from sketchmo.core.sketch.figure import Figure
from sketchmo.core.sketch.scenery import scenery_kind, scenery_shape
from sketchmo.core.sketch.settings import SketchSettings

__all__ = ["attach_warnings", "ignored_reason", "missing_parts", "presence"]



def presence(fig: Figure, has_torso: bool, yup: np.ndarray) -> np.ndarray:
    """Which of the 11 limbs are labelled, shape (11,) bool."""
    present = np.zeros(N_LIMBS, dtype=bool)
    present[[i for role, limb_ids in STROKE_LIMBS.items()
             if role in fig.strokes or (role == "torso" and has_torso) for i in limb_ids]] = True
    if not fig.neck_ok:
        present[0] = False
    finite = np.isfinite(yup).all(axis=1)
    present &= finite[LIMB_FROM] & finite[LIMB_TO]
    return present


def missing_parts(present: np.ndarray, has_head: bool) -> list[str]:
    """Parts not found, in :data:`PARTS` order."""
    out = [] if has_head and present[0] else ["head"]
    out += [role for role, ids in STROKE_LIMBS.items()
            if role != "torso" and not present[list(ids)].all()]
    if not (present[1] and present[2]):
        out.insert(1 if out and out[0] == "head" else 0, "torso")
    return out


def ignored_reason(st: CleanStroke | None, figure_pts: np.ndarray, tol: float,
                   min_len: float, complete: bool, settings: SketchSettings,
                   hands: np.ndarray | None = None) -> str:
    """Why stroke ``st`` is not part of the figure, in the user's words (a ground line:
    straight and level as scenery is, on average no higher than ``ground_line_low`` of
    the figure's height above its lowest point; a prop: beside a complete figure, it
    passes within ``tol`` of one of the ``hands``, shape (k, 2))."""
    name = f"stroke {st.index + 1}" if st is not None else "a stroke"
    if st is None or st.is_dot:
        return f"{name} is too short to be a part (at least {min_len:.0f} px): left out"
    pts = st.pts
    # (Only a box can be a mat: its shape first, the figure's measures for a box only.)
    if (len(figure_pts) and scenery_shape(st, settings) == "box"
            and scenery_kind(st, figure_pts, tol, settings) == "mat"):
        return f"{name} looks like a mat, not part of the figure"
    d = pts[-1] - pts[0]
    dx, dy = d.tolist()
    # Level and straight first: the figure's height is measured for such a stroke only.
    if (len(figure_pts) and abs(dy) < settings.scenery_level * abs(dx)
            and float(np.linalg.norm(d)) > settings.scenery_straight * st.length):
        lo_y = float(figure_pts[:, 1].max())
        height = float(np.ptp(figure_pts[:, 1])) or 1.0
        if pts[:, 1].mean() > lo_y - settings.ground_line_low * height:
            return f"{name} looks like a ground line, not part of the figure"
    if st.is_scribble:
        return f"{name} looks like a scribble, not part of the figure"
    if len(figure_pts):
        sampled = pts[::4]
        # Only the figure's points in the stroke's box grown by tol can come that near
        # (most strokes left out lie well away from the figure).
        lo, hi = sampled.min(axis=0) - tol, sampled.max(axis=0) + tol
        near = figure_pts[((figure_pts >= lo) & (figure_pts <= hi)).all(axis=1)]
        if len(near) == 0 or float(norms(near[None, :, :] - sampled[:, None, :]).min()) > tol:
            return f"{name} does not touch the figure: left out"
        # A stroke beside a whole figure that runs through a hand is held.
        if complete and hands is not None and any(float(norms(pts - hand).min()) <= tol
                                                  for hand in hands):
            return f"{name} looks like a prop held in a hand, not part of the figure"
    if complete:
        return f"{name} is extra: the figure already has a head, torso, two arms and two legs"
    return f"{name} does not fit the figure as an arm, leg or torso: left out"


def attach_warnings(fig: Figure, roles_of: Mapping[str, Sequence[int]],
                    settings: SketchSettings) -> list[str]:
    """Limbs that start far from the trunk (still labelled)."""
    out: list[str] = []
    torso = fig.strokes.get("torso")
    if torso is None:
        return out
    L = polyline_length(torso)
    tol = settings.attach_tolerance * L
    n_upper = max(int(len(torso) * 0.5), 1)
    for role, pts in fig.strokes.items():
        if role == "torso":
            continue
        which = ", ".join(f"stroke {i + 1}" for i in roles_of.get(role, ()))
        if LimbRole(role).is_arm:
            d = float(norms(torso[:n_upper] - pts[0]).min())
            where, rule = "torso", "arms start at the torso"
        else:
            d = norm(pts[0] - torso[-1])
            where, rule = "pelvis", "legs start at the pelvis"
        if d > tol:
            out.append(f"{which} ({role}) starts far from the {where} ({d:.0f} px): {rule}")
    return out
