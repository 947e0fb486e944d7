"""Sketch understanding (paper §4): the strokes of one posture -> 12 labelled joints -> limb
directions.

The paper's drawing rule (§4.1) is five strokes in the order of
:data:`sketchmo.core.model.body.STROKES` -- torso (head included), right arm, left arm,
right leg, left leg. People do not always follow it, so a posture is whatever strokes
were drawn, in four phases:

1. :mod:`~sketchmo.core.sketch.clean` -- each stroke cleaned and evenly resampled by
   arc length (positions only);
2. :mod:`~sketchmo.core.sketch.reading` -- which strokes (or parts of strokes) are the
   head, trunk, arms and legs: the rule's reading when the drawing follows the rule, else
   the most plausible stick figure found among the ways of reading the strokes (the
   strokes cut into pieces by :mod:`~sketchmo.core.sketch.pieces`, trunks made of them by
   :mod:`~sketchmo.core.sketch.trunks`, scored by :mod:`~sketchmo.core.sketch.scoring`);
3. :mod:`~sketchmo.core.sketch.figure` -- the joints: neck where the arms meet the trunk,
   spine halfway down the trunk, elbows / knees at the limbs' corners;
4. :mod:`~sketchmo.core.sketch.messages` -- which limbs are present, what is missing,
   which strokes were left out and why.

The LD feature is computed in the index's frame (y up) with
:func:`sketchmo.core.search.features.limb_directions`. Bad drawing never raises: each
problem becomes a one-line warning, and limbs that cannot be labelled are masked out
(``present``), so the posture can still be matched on the limbs it has.

Coordinates: canvas pixels, origin top-left, y down, unless a name says ``yup``.
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from sketchmo.core.model.body import (ARMS, JOINT_INDEX, JOINTS, LEGS, MIRROR_JOINTS,
                                     MIRROR_LIMBS, N_JOINTS, N_LIMBS, PARTS, mirrored_part)
from sketchmo.core.io.strokelog import StrokeLog
from sketchmo.core.search.features import limb_directions
from sketchmo.core.sketch.clean import CleanStroke, SketchError, as_points, clean_strokes
from sketchmo.core.sketch.figure import LIMB_JOINTS, Figure, place_joints
from sketchmo.core.sketch.curves import arc_length, distance, norms
from sketchmo.core.sketch.messages import attach_warnings, ignored_reason, missing_parts, presence
from sketchmo.core.sketch.reading import Reading, read_figure
from sketchmo.core.sketch.settings import SketchSettings, default_sketch_settings, sketch_settings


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
        The resampled polyline of each part that was read ("torso" from the head
        to the pelvis, limbs from the trunk outwards).
    corner_found : dict str -> bool
        Per limb ("right arm", ...): True if the elbow / knee is a found corner, False if
        it is the arc-length midpoint.
    parts : list of list of str
        Per input stroke (i = i-th drawn), the parts it was read as ("head", "torso",
        "right arm", "left arm", "right leg", "left leg"); empty for an ignored stroke.
    ignored : dict int -> str
        Ignored stroke index -> why, in the user's words.
    reading_kind : {"rule", "inferred"}
        How the strokes were read (:attr:`Reading.kind
        <sketchmo.core.sketch.reading.Reading.kind>`): as the drawing rule's stroke order
        says, or inferred from the drawing. (The CLI's JSON calls it "reading".)
    lr_ambiguous : bool
        Left and right were not decided by the drawing (an inferred reading, or any
        reading unless ``[sketch] sides_from_stroke_order``): retrieval also tries the
        mirrored figure and the other pairing of arms with legs.
    missing : list of str
        Parts not found, e.g. ["left leg"].
    reading_cost : float
        The reading's cost (:attr:`Reading.cost <sketchmo.core.sketch.reading.Reading.cost>`:
        how badly the strokes fit a stick figure's parts; 0 for no reading).
    ink_explained : float
        The share of the drawn ink (arc length of every stroke) in strokes read as a part,
        0..1: a stick figure explains nearly all of it, writing or a doodle much less.
    scribbles : int
        Strokes that look like scribbles (wound up or zig-zagging, see
        :mod:`~sketchmo.core.sketch.clean`), whether or not they were read as a part.
    """

    joints_px: np.ndarray
    directions: np.ndarray
    lengths: np.ndarray
    present: np.ndarray
    warnings: list[str] = field(default_factory=list)
    canvas: tuple[float, float] | None = None
    strokes: dict[str, np.ndarray] = field(default_factory=dict)
    corner_found: dict[str, bool] = field(default_factory=dict)
    parts: list[list[str]] = field(default_factory=list)
    ignored: dict[int, str] = field(default_factory=dict)
    reading_kind: str = "rule"
    lr_ambiguous: bool = False
    missing: list[str] = field(default_factory=list)
    reading_cost: float = 0.0
    ink_explained: float = 0.0
    scribbles: int = 0

    @property
    def ok(self) -> bool:
        """All 11 limbs labelled."""
        return bool(self.present.all())

    @property
    def complete(self) -> bool:
        """Every part found (all 11 limbs present)."""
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

    def swapped(self) -> "LabelledPosture":
        """A copy with the figure's left and right exchanged (``lr_ambiguous`` kept)."""
        out = copy.deepcopy(self)
        out.joints_px = self.joints_px[MIRROR_JOINTS].copy()
        out.directions = self.directions[MIRROR_LIMBS].copy()
        out.lengths = self.lengths[MIRROR_LIMBS].copy()
        out.present = self.present[MIRROR_LIMBS].copy()
        out.parts = [[mirrored_part(p) for p in ps] for ps in self.parts]
        out.strokes = {mirrored_part(k): v.copy() for k, v in self.strokes.items()}
        out.corner_found = {mirrored_part(k): v for k, v in self.corner_found.items()}
        out.missing = [mirrored_part(m) for m in self.missing]
        return out


# -- labelling -------------------------------------------------------------------------

def _diagonal(points: Sequence[np.ndarray]) -> float:
    """The diagonal of the box of all finite points (arrays of shape (n, 2)); 0 for none."""
    every = np.concatenate([np.zeros((0, 2)), *points])
    every = every[np.isfinite(every).all(axis=1)]
    if len(every) == 0:
        return 0.0
    return math.hypot(*(every.max(axis=0) - every.min(axis=0)).tolist())


def _head_end(rd: Reading, flipped: bool) -> float:
    """Arc length, along the trunk as the figure reads it, where the first of its two
    strokes ends (the whole trunk's length if it has no split)."""
    s = arc_length(rd.torso[::-1] if flipped else rd.torso)
    split = len(rd.torso) - rd.torso_split if flipped else rd.torso_split
    return float(s[split - 1] if split else s[-1])


def _stroke_parts(rd: Reading, fig: Figure, n: int) -> list[list[str]]:
    """Per stroke, the parts it was read as. A trunk stroke is "head" and "torso" when the
    neck is inside it (and no head loop or dot is drawn); of a trunk drawn in two
    strokes, the one that ends at the neck is the "head", the other the "torso"; a head
    loop or dot is the "head"."""
    parts: list[list[str]] = [[] for _ in range(n)]
    for i, roles in rd.roles().items():
        parts[i] = [r for r in roles if r != "torso"]
    if rd.torso is not None and fig.s_neck is not None:
        flipped = not np.array_equal(fig.strokes["torso"][0], rd.torso[0])
        order = list(rd.torso_strokes)[::-1] if flipped else list(rd.torso_strokes)
        for k, i in enumerate(order):
            here = ["torso"]
            if k == 0 and fig.neck_ok:
                # Its part above the neck is the head (unless a head loop or dot is); all
                # of it if it ends at the neck (under a head loop: a neck drawn there).
                if len(order) > 1 and _head_end(rd, flipped) <= 1.1 * fig.s_neck:
                    here = ["head"]
                elif rd.head_stroke is None:
                    here = ["head", "torso"]
            parts[i] = here + parts[i]
    return [sorted(set(p), key=PARTS.index) for p in parts]


def _details_to_parts(parts: list[list[str]], rd: Reading, fig: Figure,
                      cleaned: Sequence[CleanStroke | None], tol: float) -> None:
    """Name the strokes read as no part that draw a detail of one (``parts`` is changed
    in place; ``tol``: the touch distance, px):

    - a neck: from the head loop or dot to the drawn trunk's top (``rd.torso[1]``: its
      first point is the head's top; both ends within ``tol``), the reader having
      seated the head on the trunk anyway: the head (its segment runs to the neck);
    - a face or hair: every point within ``tol`` of the head loop's circle or inside it
      (eyes, a mouth, a scribbled fringe): the head;
    - a shoulder or hip bar: across the trunk, its ends where the two arms (legs) start:
      the torso;
    - a hand or foot: no wider than ``tol``, every point within ``1.5 tol`` of the limb's
      end (a little circle or dot for a hand): that limb.
    """
    head = (cleaned[rd.head_stroke].pts if rd.head_stroke is not None and rd.torso is not None
            and len(rd.torso) >= 2 else None)
    if head is not None:
        centre = head.mean(axis=0)
        circle = (centre, float(norms(head - centre).mean()))
    for i, st in enumerate(cleaned):
        if parts[i] or st is None:
            continue
        if head is not None and _of_head(st, head, circle, rd.torso[1], tol):
            parts[i] = ["head"]
        elif _bar_across(st, fig, tol):
            parts[i] = ["torso"]
        else:
            limb = _at_limb_end(st, fig, tol)
            if limb is not None:
                parts[i] = [limb]


def _at_limb_end(st: CleanStroke, fig: Figure, tol: float) -> str | None:
    """The limb whose hand or foot ``st`` draws (no wider than ``tol``, every point
    within ``1.5 tol`` of the limb's end), or None (:func:`_details_to_parts`)."""
    if st.width > tol:
        return None
    for role in fig.strokes:
        if role in LIMB_JOINTS:
            end = fig.joints[JOINT_INDEX[LIMB_JOINTS[role][1]]]
            if (norms(st.pts - end) < 1.5 * tol).all():
                return role
    return None


def _of_head(st: CleanStroke, head: np.ndarray, circle: tuple[np.ndarray, float],
             trunk_top: np.ndarray, tol: float) -> bool:
    """Is ``st`` a neck drawn under the head loop or dot (points ``head``, shape (h, 2);
    ``circle``: their centre, shape (2,), and mean distance from it) down to the drawn
    trunk's top (shape (2,)), or a face or hair on the head (:func:`_details_to_parts`)?"""
    centre, radius = circle
    ends = [st.pts[0].tolist(), st.pts[-1].tolist()]    # Python floats: single points
    if not st.is_dot and not st.is_scribble:
        top = trunk_top.tolist()
        for at_head, at_top in ((0, 1), (1, 0)):
            if (distance(ends[at_top], top) < tol
                    and norms(head - np.array(ends[at_head])).min() < tol):
                return True                                                 # a neck
    # A face or hair: its first point first (most strokes are nowhere near the head).
    return bool(distance(ends[0], centre.tolist()) < radius + tol
                and (norms(st.pts - centre) < radius + tol).all())


def _bar_across(st: CleanStroke, fig: Figure, tol: float) -> bool:
    """Is ``st`` a shoulder or hip bar: passing within ``tol`` of the neck (pelvis), each
    end within ``tol`` of where one of the two arms (legs) starts?"""
    if st.is_dot or st.is_scribble:
        return False
    first, last = st.pts[0].tolist(), st.pts[-1].tolist()
    for pair, root in ((ARMS, "neck"), (LEGS, "pelvis")):
        if not all(r in fig.strokes for r in pair):
            continue
        start_a, start_b = (fig.strokes[r][0].tolist() for r in pair)
        # The ends first, on Python floats: most strokes are nowhere near the starts.
        if not ((distance(first, start_a) < tol and distance(last, start_b) < tol)
                or (distance(first, start_b) < tol and distance(last, start_a) < tol)):
            continue
        at = fig.joints[JOINT_INDEX[root]]
        if not np.isnan(at).any() and norms(st.pts - at).min() < tol:
            return True
    return False


def _result(fig: Figure, canvas: tuple[float, float] | None) -> tuple[np.ndarray, ...]:
    h = canvas[1] if canvas is not None else 0.0
    yup = fig.joints.copy()
    yup[:, 1] = h - fig.joints[:, 1]
    present = presence(fig, "torso" in fig.strokes, yup)
    directions, lengths = limb_directions(np.where(np.isnan(yup), 0.0, yup))
    present &= lengths > 1e-9
    return (np.where(present[:, None], directions, 0.0), np.where(present, lengths, 0.0),
            present)


def label_posture(strokes: Sequence[Any], settings: SketchSettings | None = None,
                  *, canvas: tuple[float, float] | None = None) -> LabelledPosture:
    """Label the 12 joints of one sketched posture and compute its LD feature.

    Parameters
    ----------
    strokes : sequence of Stroke or array (n, 2)
        The posture's strokes in drawing order (canvas pixels, y down): any number, any
        order, any direction.
    settings : SketchSettings, optional
        The ``[sketch]`` settings (:func:`~sketchmo.core.sketch.settings.sketch_settings`);
        None: the shipped ones.
    canvas : (w, h), optional
        Canvas size in pixels: scales the "too short" threshold and defines the y flip.
        Without it the figure's bounding box is used.

    Returns
    -------
    LabelledPosture
        Never raises for bad drawing; see its ``warnings``, ``ignored`` and ``present``.

    Raises
    ------
    SketchError
        ``strokes`` is not a sequence of point arrays at all.
    """
    if settings is None:
        settings = default_sketch_settings()
    elif not isinstance(settings, SketchSettings):
        raise TypeError("settings must be a SketchSettings (see sketch_settings), "
                        f"not {type(settings).__name__}")
    if isinstance(strokes, (str, bytes)) or not hasattr(strokes, "__len__"):
        raise SketchError("strokes must be a sequence of strokes")
    n = len(strokes)
    raw = [as_points(s) for s in strokes]
    diag = float(np.hypot(*canvas)) if canvas is not None else _diagonal(raw)
    # Never below 2 px: a stroke must have a direction, whatever the canvas.
    min_len = max(settings.min_stroke_fraction * diag, 2.0)
    warns: list[str] = []
    cleaned = clean_strokes(raw, settings, min_len, warns)
    usable = [c for c in cleaned if c is not None]
    if not usable:
        warns.insert(0, "no strokes: draw the figure -- torso (from the top of the head to the "
                        "pelvis), then the right arm, left arm, right leg and left leg")
        return _empty(n, warns, canvas, cleaned, min_len, settings)
    # The figure's size: the diagonal of the box of every cleaned point (the strokes' boxes).
    lo = np.min([c.box[0] for c in usable], axis=0)
    hi = np.max([c.box[1] for c in usable], axis=0)
    size = max(math.hypot(*(hi - lo).tolist()), 1e-6)
    rd = read_figure(usable, n, settings, size)
    fig = place_joints(rd.torso, rd.limbs, rd.raws, settings, warns)
    directions, lengths, present = _result(fig, canvas)
    parts = _stroke_parts(rd, fig, n)
    _details_to_parts(parts, rd, fig, cleaned, settings.touch_fraction * size)
    ignored = _left_out(fig, parts, cleaned, present, settings.touch_fraction * size, min_len,
                        settings)
    missing = missing_parts(present, rd.torso is not None)
    roles_of = {role: [i for i in range(n) if role in parts[i]] for role in fig.strokes}
    msgs = (list(ignored.values()) + [f"no {m} found" for m in missing] + warns
            + attach_warnings(fig, roles_of, settings) + _matching_message(present))
    return LabelledPosture(fig.joints, directions, lengths, present, msgs,
                           None if canvas is None else (float(canvas[0]), float(canvas[1])),
                           fig.strokes, fig.corner_found, parts, ignored, rd.kind,
                           _sides_undecided(rd, settings), missing, float(rd.cost),
                           _ink_explained(raw, parts),
                           sum(1 for c in usable if c.is_scribble))


def _ink_explained(raw: Sequence[np.ndarray], parts: list[list[str]]) -> float:
    """The share of the ink (arc length of the raw strokes, arrays (n, 2); steps between
    non-finite samples count nothing) in strokes read as a part; 0 without ink."""
    every = np.concatenate([np.zeros((0, 2)), *raw])
    with np.errstate(invalid="ignore", over="ignore"):  # inf - inf: left out below
        steps = norms(every[1:] - every[:-1])          # steps[j]: every[j] -> every[j + 1]
    all_finite = bool(np.isfinite(steps).all())     # the usual case, in one test
    ink = np.zeros(len(raw))
    first = 0
    for i, r in enumerate(raw):
        if len(r) > 1:
            own = steps[first:first + len(r) - 1]
            ink[i] = own.sum() if all_finite else own[np.isfinite(own)].sum()
        first += len(r)
    read = np.array([bool(p) for p in parts])
    total = ink.sum()
    return float(ink[read].sum() / total) if total > 0 else 0.0


def _sides_undecided(rd: Reading, settings: SketchSettings) -> bool:
    """Whether the drawing leaves the figure's left and right undecided: always for an
    inferred reading; for the rule's reading unless ``sides_from_stroke_order`` (a 2D stick
    figure does not show which way it faces, only the rule's order would say it)."""
    return rd.kind == "inferred" or not settings.sides_from_stroke_order


def _left_out(fig: Figure, parts: list[list[str]], cleaned: Sequence[CleanStroke | None],
              present: np.ndarray, tol: float, min_len: float, settings: SketchSettings
              ) -> dict[int, str]:
    """Each usable stroke not read as a part -> why, in the user's words."""
    left_out = [i for i, p in enumerate(parts) if not p and cleaned[i] is not None]
    fig_pts = (np.concatenate(list(fig.strokes.values())) if fig.strokes and left_out
               else np.zeros((0, 2)))
    hands = fig.joints[[JOINT_INDEX["r_hand"], JOINT_INDEX["l_hand"]]]
    hands = hands[np.isfinite(hands).all(axis=1)]
    return {i: ignored_reason(cleaned[i], fig_pts, tol, min_len, bool(present.all()), settings,
                              hands) for i in left_out}


def _matching_message(present: np.ndarray) -> list[str]:
    """What retrieval can match on, when it is not every limb."""
    n_present = int(present.sum())
    if n_present == 0:
        return ["nothing to match: no limb could be labelled"]
    return [f"matching on {n_present} of {N_LIMBS} limbs"] if n_present < N_LIMBS else []


def _empty(n: int, warns: list[str], canvas: tuple[float, float] | None,
           cleaned: Sequence[CleanStroke | None], min_len: float, settings: SketchSettings
           ) -> LabelledPosture:
    ignored = {i: ignored_reason(c, np.zeros((0, 2)), 0.0, min_len, False, settings)
               for i, c in enumerate(cleaned) if c is not None}
    return LabelledPosture(np.full((N_JOINTS, 2), np.nan), np.zeros((N_LIMBS, 2)),
                           np.zeros(N_LIMBS), np.zeros(N_LIMBS, dtype=bool),
                           warns + list(ignored.values()),
                           None if canvas is None else (float(canvas[0]), float(canvas[1])),
                           parts=[[] for _ in range(n)], ignored=ignored,
                           missing=list(PARTS))


def label_log(log: StrokeLog, settings: SketchSettings | None = None) -> list[LabelledPosture]:
    """Label every posture of a read stroke log (see :func:`label_posture`); a posture the
    user swapped left/right (``swap_sides``) is read swapped, as the GUI showed it."""
    swapped = log.swapped or [False] * len(log.postures)
    out = []
    for strokes, swap in zip(log.postures, swapped):
        lp = label_posture(strokes, settings, canvas=log.canvas)
        out.append(lp.swapped() if swap else lp)
    return out


__all__ = ["LabelledPosture", "SketchError", "SketchSettings", "label_log", "label_posture",
           "sketch_settings"]
