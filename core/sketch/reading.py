"""Phase 2 of sketch understanding: which strokes are which part of the figure.

A posture is whatever strokes the person drew: any count, any order, any direction. The
reader

1. leaves scenery out (a ground line, a mat: :mod:`~sketchmo.core.sketch.scenery`), sets
   aside closed loops and dots (head candidates) and cuts the other strokes into pieces
   where they meet (:mod:`~sketchmo.core.sketch.pieces`); a limb drawn with a return (a
   leg loop, a tree pose's foot brought back) is also read without it;
2. enumerates readings: a trunk (:mod:`~sketchmo.core.sketch.trunks`: a run of pieces of
   one stroke, or two runs of two strokes joined end to end, oriented either way, with an
   optional head loop / dot at its top), and two arms and two legs, each a run of pieces
   not in the trunk; everything else is ignored;
3. scores each reading by how plausible a stick figure it is
   (:mod:`~sketchmo.core.sketch.scoring`: priors measured on CMU bodies), plus costs for
   a missing part and for an ignored piece; keeps the best (:func:`infer_reading`).

The rule's reading (strokes in the order torso, right arm, left arm, right leg, left leg;
:func:`rule_reading`) is scored the same way and wins unless an inferred reading beats it
by ``rule_margin`` (``capped_rule_margin`` when the rule's reading is a poor figure:
geometry beats stroke order): drawings that follow the rule read exactly as before. A
head loop or dot drawn before or after the rule's five strokes is read with them. Limbs
are measured against the trunk under a head of the measured proportion, whatever the
drawn head's size, and a round head loop is never a limb while a reading with it as the
head exists. Left and right come from the rule's order; an inferred reading (and the
rule's order read with a head loop) calls the earlier-drawn arm (leg) the right one and
marks the posture left/right-ambiguous: neither which side is the figure's right
nor which arm goes with which leg (both meet the trunk at one point) is in a stick figure,
so retrieval searches every such reading (:func:`sketchmo.core.retrieval.candidates.readings`).

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from typing import Collection, Iterator, Literal, Sequence

import numpy as np

from sketchmo.core.model.body import ARMS, LEGS, STROKES, LimbRole
from sketchmo.core.sketch.clean import CleanStroke
from sketchmo.core.sketch.curves import (joined_lengths, lengths_and_resampled,
                                         nearest_on_polylines, norms, polyline_length,
                                         resample_count, segment_d2)
from sketchmo.core.sketch.pieces import (Blob, Piece, Run, away_from_figure, comes_back,
                                         figure_eight_halves, filled_dot, find_blobs,
                                         returning_runs, runs_of, split_pieces, without_return)
from sketchmo.core.sketch.scenery import scenery_strokes
from sketchmo.core.sketch.scoring import (attach_costs, fold_cost, limb_costs, on_trunk,
                                          trunk_lengths)
from sketchmo.core.sketch.settings import SketchSettings
from sketchmo.core.sketch.trunks import Trunk, head_tops_of, standard_head, trunks_of

__all__ = ["Drawing", "Reading", "infer_reading", "read_figure", "rule_reading"]

#: Trunks whose overlap cost is measured at a time (the search tries 1.3 a drawing: on
#: bench_label_speed's drawings 8 at a time measured 8.7 a drawing, 4 measure 5.3).
_MEASURE_BATCH = 4
#: Points along a run tested for lying on the trunk.
_OVERLAP_SAMPLES = 4
#: Points a trunk is cut to for scoring (where limbs meet it, not its shape, matters).
_TRUNK_POINTS = 12


@dataclass
class Reading:
    """One way of reading the strokes as a figure.

    Attributes
    ----------
    kind : {"rule", "inferred"}
        The drawing rule's stroke order was used, or the reading was inferred.
    cost : float
    torso : array, shape (n, 2), or None
        From the head (a loop's top or a dot when one was drawn) to the pelvis -- for the
        rule's reading as drawn (the figure phase decides which end is the head).
    torso_strokes : tuple of int
    head_stroke : int or None
        The head loop or dot.
    limbs, limb_strokes, raws : dicts keyed by LimbRole
        Each limb's polyline from the trunk end, its strokes, and the pen samples it was
        drawn with.
    torso_split : int
        A trunk of two strokes: how many of ``torso``'s points the first one drew.
    sure : bool
        A rule reading good enough that no other is looked for.
    capped : bool
        A rule reading with a stroke that fits its part worse than the part missing.
    misfit : bool
        A rule reading with a limb that is a far better figure as the other kind of limb
        ("arms" hanging from the pelvis).
    runs_on : bool
        A rule reading with a part missing and a leg meeting the trunk's stroke partway
        down: the stroke may run on through the pelvis into the missing leg.
    """

    kind: Literal["rule", "inferred"]
    cost: float
    torso: np.ndarray | None = None
    torso_strokes: tuple[int, ...] = ()
    head_stroke: int | None = None
    limbs: dict[LimbRole, np.ndarray] = field(default_factory=dict)
    limb_strokes: dict[LimbRole, tuple[int, ...]] = field(default_factory=dict)
    raws: dict[LimbRole, np.ndarray] = field(default_factory=dict)
    torso_split: int = 0
    sure: bool = False
    capped: bool = False
    misfit: bool = False
    runs_on: bool = False

    def roles(self) -> dict[int, list[str]]:
        """Stroke index -> the parts it was read as."""
        out: dict[int, list[str]] = {}
        for s in self.torso_strokes:
            out.setdefault(s, []).append("torso")
        if self.head_stroke is not None:
            out.setdefault(self.head_stroke, []).append("head")
        for role, strokes in self.limb_strokes.items():
            for s in strokes:
                out.setdefault(s, []).append(role)
        return out


@dataclass
class Drawing:
    """A posture's strokes as the reader reads them: head candidates, pieces, the runs of
    pieces a part may be, and what scoring needs of each run. Build with :meth:`whole`
    or :meth:`cut`.

    Attributes
    ----------
    strokes : dict int -> CleanStroke
        The strokes read, by index.
    blobs : list of Blob
    pieces : list of Piece
    runs : list of Run
    ends : array, shape (R, 2, 2)
        Each run's first and last point.
    lengths : array, shape (R,)
    samples : array, shape (R, k, 2)
        Evenly spaced interior points of each run, tested for lying on a trunk (k = 0:
        not tested).
    piece_ignore : array, shape (P,)
        The cost of leaving each piece out: ``ignore_piece_cost`` plus
        ``ignore_length_cost`` per figure size of its length (at most one).
    run_ignore : array, shape (R,)
        Of leaving a run's pieces out.
    leg_cost : array, shape (R, 2)
        Of reading a run as a leg as drawn, rooted at its first / last point:
        ``return_cost`` where it then runs on past where it turns back to the figure
        (:attr:`Run.returns`: a tree pose's foot brought back to the other leg; a hand on
        the hip is an arm as drawn), else 0.
    arm_cost : array, shape (R,)
        Of reading a run as an arm: ``cut_arm_cost`` for one read without its return
        (:attr:`Run.return_cut`: a folded forearm brought back to the body is the arm's
        own), else 0.
    blob_ignore : float
        Of leaving a dot out.
    tol : float
        Touch distance, px.
    halves : dict int -> (int, int)
        A figure-eight stroke (both legs in one) -> its two legs' runs
        (:func:`~sketchmo.core.sketch.pieces.figure_eight_halves`), for the rule's
        reading: they come after the whole strokes' runs.
    merged : array of int, shape (K, 2)
        Pairs of runs ``(a, b)`` of one stroke meeting where it turns sharply (run a
        ends where run b starts: both arms or both legs drawn in one stroke), read as
        a pair of limbs both rooted there (:func:`_merged_pairs`).
    apex_gaps : array, shape (K, 2, 2)
        The two pen samples either side of each merged pair's apex (:func:`_apex_gaps`).
    apex_travel : array, shape (K,)
        How far the pen may have gone between those two samples, px.
    """

    strokes: dict[int, CleanStroke]
    blobs: list[Blob]
    pieces: list[Piece]
    runs: list[Run]
    ends: np.ndarray
    lengths: np.ndarray
    samples: np.ndarray
    piece_ignore: np.ndarray
    run_ignore: np.ndarray
    leg_cost: np.ndarray
    arm_cost: np.ndarray
    blob_ignore: float
    tol: float
    halves: dict[int, tuple[int, int]] = field(default_factory=dict)
    merged: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=int))
    apex_gaps: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))
    apex_travel: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @classmethod
    def whole(cls, strokes: Sequence[CleanStroke], settings: SketchSettings, size: float,
              parts: Collection[int] | None = None) -> "Drawing":
        """Whole strokes, one run each: all the rule's reading needs. Of the head
        candidates only the dots matter to it (a loop is one of its pieces, never a blob
        left out), so loops are not looked for.

        Parameters
        ----------
        strokes : the posture's usable cleaned strokes
        settings : SketchSettings
        size : float
            Figure size in px (tolerances and costs are fractions of it).
        parts : collection of int, optional
            The strokes the rule may read as a part (None: all). The others are only
            left out, which their pieces decide, so their runs are kept as drawn.
        """
        blobs = [Blob(st.index, st.pts[0].copy(), 0.0) for st in strokes if st.is_dot]
        pieces = [Piece(st.index, 0, st.pts, st.length) for st in strokes if not st.is_dot]
        runs = [Run((i,), 1 << i, p.pts, p.length, (p.stroke, 0), (p.stroke,))
                for i, p in enumerate(pieces)]
        # A limb drawn as a loop (hip -> knee -> foot -> back to the hip) without its return.
        tol = settings.touch_fraction * size
        for i, r in enumerate(runs):
            if parts is not None and r.strokes[0] not in parts:
                continue
            if r.length > 4 * tol and np.hypot(*(r.pts[0] - r.pts[-1])) < tol:
                cut = without_return(r.pts, settings.min_piece_fraction * size,
                                     settings.return_turn_deg)
                if cut is not None:
                    runs[i] = Run(r.pieces, r.mask, cut, polyline_length(cut), r.key, r.strokes)
        # Both legs drawn as one figure-eight: its halves, for the legs' slots (of the
        # strokes the rule may read as a part: the others' halves are never looked up).
        by_index = {st.index: st for st in strokes}
        halves = {}
        for r in list(runs):
            if parts is not None and r.strokes[0] not in parts:
                continue
            legs = figure_eight_halves(by_index[r.strokes[0]], tol,
                                       settings.min_piece_fraction * size,
                                       settings.return_turn_deg, settings.figure_eight_dip)
            if legs is not None:
                halves[r.strokes[0]] = (len(runs), len(runs) + 1)
                runs += [Run(r.pieces, r.mask, leg, polyline_length(leg), r.key, r.strokes)
                         for leg in legs]
        drawing = cls._of(strokes, blobs, pieces, runs, settings, size, overlap_samples=False)
        drawing.halves = halves
        return drawing

    @classmethod
    def cut(cls, strokes: Sequence[CleanStroke], settings: SketchSettings, size: float
            ) -> "Drawing":
        """The strokes cut into pieces where they meet, loops and dots as head candidates
        (:mod:`~sketchmo.core.sketch.pieces`): what an inferred reading is made of.
        Parameters as :meth:`whole`."""
        tol = settings.touch_fraction * size
        blobs, lines = find_blobs(strokes, tol, settings.loop_closure,
                                  settings.loop_radius_spread, settings.nested_head_ratio)
        min_piece = settings.min_piece_fraction * size
        dip = settings.figure_eight_dip
        pieces = split_pieces(lines, tol, min_piece, settings.near_factor, settings.cusp_deg,
                              settings.cusp_chord_fraction * size, dip, settings.touch_bend_deg,
                              settings.skipped_apex_share_deg)
        runs = returning_runs(runs_of(pieces, settings.max_run), pieces, lines, tol, min_piece,
                              settings.return_turn_deg, frozenset(bl.stroke for bl in blobs), dip,
                              settings.return_off_figure)
        return cls._of(strokes, blobs, pieces, runs, settings, size, overlap_samples=True)

    @classmethod
    def _of(cls, strokes: Sequence[CleanStroke], blobs: list[Blob], pieces: list[Piece],
            runs: list[Run], settings: SketchSettings, size: float, overlap_samples: bool
            ) -> "Drawing":
        ends = np.array([[r.pts[0], r.pts[-1]] for r in runs]).reshape(-1, 2, 2)
        samples = (lengths_and_resampled([r.pts for r in runs], _OVERLAP_SAMPLES + 2)[1][:, 1:-1]
                   if runs and overlap_samples else np.zeros((len(runs), 0, 2)))
        # A long stroke left out is less likely than a short tick.
        piece_ignore = np.array([_ignore_cost(p.length, size, settings) for p in pieces])
        run_ignore = np.array([sum(piece_ignore[i] for i in r.pieces) for r in runs])
        leg_cost = settings.return_cost * np.array([r.returns for r in runs],
                                                   dtype=np.float64).reshape(-1, 2)
        arm_cost = np.array([settings.cut_arm_cost if r.return_cut else 0.0 for r in runs])
        for bl in blobs:
            bl.mask = sum(1 << i for i, p in enumerate(pieces) if p.stroke == bl.stroke)
        by_index = {st.index: st for st in strokes}
        merged = _merged_pairs(pieces, runs)
        gaps, travel = _apex_gaps(by_index, runs, merged, ends, settings.skipped_apex_travel,
                                   settings.skipped_apex_middle)
        return cls(by_index, blobs, pieces, runs, ends,
                   np.array([r.length for r in runs]), samples, piece_ignore, run_ignore,
                   leg_cost, arm_cost, settings.ignore_piece_cost, settings.touch_fraction * size,
                   merged=merged, apex_gaps=gaps, apex_travel=travel)


def _ignore_cost(length: float, size: float, settings: SketchSettings) -> float:
    """The cost of leaving out a piece ``length`` px long of a figure ``size`` px across."""
    share = min(length / max(size, 1e-6), 1.0)
    return settings.ignore_piece_cost + settings.ignore_length_cost * share


def _merged_pairs(pieces: Sequence[Piece], runs: Sequence[Run]) -> np.ndarray:
    """Pairs of runs of one stroke meeting at a sharp corner of it (a merged stroke's
    apex, :attr:`Piece.after_corner`): run a's last piece is just before run b's first,
    and both run from piece end to piece end (not cut without a return).

    Returns
    -------
    array of int, shape (K, 2)
        ``(a, b)``: run a ends where run b starts.
    """
    def plain(r: Run) -> bool:
        return bool((r.pts[0] == pieces[r.pieces[0]].pts[0]).all()
                    and (r.pts[-1] == pieces[r.pieces[-1]].pts[-1]).all())

    starting: dict[int, list[int]] = {}      # piece after a corner -> the runs starting there
    for i, r in enumerate(runs):
        if pieces[r.pieces[0]].after_corner and plain(r):
            starting.setdefault(r.pieces[0], []).append(i)
    # Only a run ending just before such a piece can pair: the others are not tested.
    pairs = [(i, j) for i, r in enumerate(runs) if r.pieces[-1] + 1 in starting and plain(r)
             for j in starting[r.pieces[-1] + 1] if runs[j].strokes == r.strokes]
    return np.array(pairs, dtype=int).reshape(-1, 2)


def _apex_gaps(strokes: dict[int, CleanStroke], runs: Sequence[Run], merged: np.ndarray,
               ends: np.ndarray, travel: float, middle: float
               ) -> tuple[np.ndarray, np.ndarray]:
    """The pen samples either side of each merged pair's apex, and how far the pen may
    have gone between them: ``travel`` times the longest other step between two samples
    of its stroke (at least the step itself). A stroke sampled rarely (a slow frame loop)
    skips the apex at the shoulders or hips: between the two samples the pen went out to
    it and back, as far as it goes between other samples. An apex cut less than
    ``middle`` of its step from one of its samples was sampled: both "samples" are then
    the apex itself and the reach 0.

    Parameters
    ----------
    strokes : dict int -> CleanStroke
    runs : sequence of Run
    merged : array of int, shape (K, 2)
        :func:`_merged_pairs`.
    ends : array, shape (R, 2, 2)
        Each run's first and last point.
    travel, middle : float

    Returns
    -------
    gaps : array, shape (K, 2, 2)
    reach : array, shape (K,)
    """
    gaps, reach = np.zeros((len(merged), 2, 2)), np.zeros(len(merged))
    for k, a in enumerate(merged[:, 0]):
        raw = strokes[runs[a].strokes[0]].raw
        steps = norms(raw[1:] - raw[:-1])                                     # (n - 1,)
        at = ends[a, 1]
        d2 = segment_d2(at[0], at[1], raw[:-1, 0], raw[:-1, 1],
                        raw[1:, 0] - raw[:-1, 0], raw[1:, 1] - raw[:-1, 1])[0]
        j = int(np.argmin(d2))
        from_samples = norms(raw[j:j + 2] - at)                                # (2,)
        if from_samples.min() <= middle * steps[j]:
            # Cut at (or by) a sample: the pen was there, the apex is where it is drawn.
            gaps[k] = at
            continue
        gaps[k] = raw[j:j + 2]
        reach[k] = max(steps[j], travel * float(np.delete(steps, j).max(initial=0.0)))
    return gaps, reach


def _via_gap(qs: np.ndarray, gaps: np.ndarray, reach: np.ndarray) -> np.ndarray:
    """How far points are from where the pen may have been between two samples: half of
    how much farther than ``reach`` a way from one sample through the point to the other
    is (0 inside the ellipse such ways within ``reach`` make).

    Parameters
    ----------
    qs : array, shape (..., 2)
    gaps : array, shape (K, 2, 2)
    reach : array, shape (K,)

    Returns
    -------
    array, shape (..., K)
    """
    def dist(to: np.ndarray) -> np.ndarray:
        # x and y apart: numpy is slow at broadcasting over a last axis of two.
        dx, dy = qs[..., None, 0] - to[:, 0], qs[..., None, 1] - to[:, 1]
        return np.sqrt(dx * dx + dy * dy)
    via = dist(gaps[:, 0]) + dist(gaps[:, 1])
    return np.maximum(0.5 * (via - reach), 0.0)


# -- the rule's reading ----------------------------------------------------------------

def _rule_runs(drawing: Drawing, slots: Sequence[int]) -> list[int | None]:
    """Per part of :data:`~sketchmo.core.model.body.STROKES`, the run of the whole stroke
    the rule says drew it: of stroke ``slots[k]`` for part k (None: that stroke was not
    drawn, or is a dot)."""
    whole = {}
    halves = {i for pair in drawing.halves.values() for i in pair}
    for i, r in enumerate(drawing.runs):
        if i in halves:
            continue
        st = drawing.strokes[r.strokes[0]]
        drawn = sum(drawing.pieces[i].length for i in r.pieces)
        if len(r.strokes) == 1 and abs(drawn - st.length) < 1e-6 * max(st.length, 1.0):
            whole[r.strokes[0]] = i
    used = [whole.get(i) for i in slots]
    return used + [None] * (len(STROKES) - len(used))


def _head_top(head: Blob, line: np.ndarray, tol: float) -> np.ndarray | None:
    """The top of head ``head`` sitting on the first point of trunk ``line`` (head end
    first; :func:`~sketchmo.core.sketch.trunks.head_tops_of`), or None if it does not
    sit there (within ``2 tol``)."""
    dist = float(np.hypot(*(head.centre - line[0])))
    if abs(dist - head.radius) >= 2 * tol or dist < 1e-6:
        return None
    return head_tops_of(head.centre[None], np.array([head.radius]), [line])[0]


#: A way of reading the rule's trunk (:func:`_rule_trunks`).
_RuleWay = tuple[int, np.ndarray, np.ndarray, float]
#: Per limb run of a rule's reading, its costs rooted at either end and the gain of the
#: other kind of limb (:func:`_rule_limb_costs`).
_RunCosts = dict[int, tuple[list[float], float]]


def _rule_trunks(drawing: Drawing, trunk_run: int, head: Blob | None, settings: SketchSettings
                 ) -> list[_RuleWay]:
    """The ways of reading the rule's trunk: (way, polyline head -> pelvis, what limbs are
    measured against, cost), way 0 as drawn, 1 reversed; with a head, only the ways whose
    top it sits on (the head's top first)."""
    pts = drawing.runs[trunk_run].pts
    out = []
    for way, line in ((0, pts), (1, pts[::-1])):
        if head is None:
            out.append((way, line, line, 0.0))
            continue
        top = _head_top(head, line, drawing.tol)
        if top is not None:
            gap = abs(float(np.hypot(*(head.centre - line[0]))) - head.radius)
            L = max(drawing.lengths[trunk_run], 1e-6)
            out.append((way, np.concatenate([top[None], line]),
                        standard_head(top, line, settings.neck_fraction),
                        (gap / L / settings.attach_sd) ** 2))
    return out


def _meets_midway(drawing: Drawing, trunk_run: int, runs: Sequence[int]) -> bool:
    """Does an end of one of ``runs`` touch run ``trunk_run`` (within the touch distance)
    more than two touch distances from both of its ends?"""
    trunk = drawing.runs[trunk_run].pts
    ends = np.concatenate([drawing.runs[r].pts[[0, -1]] for r in runs])      # (2 len(runs), 2)
    dist, along = nearest_on_polylines(ends, trunk[None])
    length = float(drawing.lengths[trunk_run])
    tol = drawing.tol
    return bool(((dist[0] < tol) & (along[0] > 2 * tol) & (along[0] < length - 2 * tol)).any())


def _rule_limb_costs(drawing: Drawing,
                     tries: Sequence[tuple[Sequence[np.ndarray], list[int | None]]],
                     settings: SketchSettings) -> list[list[_RunCosts]]:
    """Per reading the rule tries (without a head, with each head: its trunk's ways, the
    polylines limbs are measured against, and its limb runs by slot), per way of reading
    the trunk, each drawn limb run's cost rooted at its first / last point as the part
    its slot is (an arm or a leg), and how much cheaper where it joins the trunk would be
    for the other kind of limb. All in one pass: each cost is of one run and one way."""
    measured = [m for ways, _ in tries for m in ways]
    drawn = sorted({r for ways, runs in tries if ways for r in runs if r is not None})
    if not drawn or not measured:
        return [[{} for _ in ways] for ways, _ in tries]
    trunks = np.stack([resample_count(m, _TRUNK_POINTS) for m in measured])
    length = trunk_lengths(trunks)
    arm_at, leg_at = attach_costs(trunks, drawing.ends[drawn], settings, length)
    arm, leg = limb_costs(trunks, drawing.ends[drawn], drawing.lengths[drawn], settings,
                          (arm_at, leg_at), length)
    column = {r: k for k, r in enumerate(drawn)}
    out = []
    first_way = 0
    for ways, limb_runs in tries:
        if not ways:
            out.append([])
            continue
        rows = np.arange(first_way, first_way + len(ways))[:, None]
        first_way += len(ways)
        mine = [r for r in limb_runs if r is not None]
        cols = [column[r] for r in mine]
        as_arm = np.array([slot < 2 for slot, r in enumerate(limb_runs) if r is not None])
        as_arm = as_arm[None, :, None]
        costs = np.where(as_arm, arm[rows, cols], leg[rows, cols])                 # (W, R, 2)
        # Where it joins the trunk decides arm or leg, whatever its length.
        at_slot = _cheaper_end(np.where(as_arm, arm_at[rows, cols], leg_at[rows, cols]))
        at_other = _cheaper_end(np.where(as_arm, leg_at[rows, cols], arm_at[rows, cols]))
        gain = at_slot - at_other                                                   # (W, R)
        out.append([{r: (costs[way, k].tolist(), float(gain[way, k])) for k, r in enumerate(mine)}
                    for way in range(len(ways))])
    return out


def _rule_try(drawing: Drawing, n_strokes: int, head: Blob | None, scenery: Sequence[int],
              settings: SketchSettings) -> tuple[list[int], list[int | None], list[_RuleWay]]:
    """One reading the rule tries (without a head, or with ``head``): the strokes of its
    slots, the run of each part (:func:`_rule_runs`; None: not drawn) and the ways of
    reading its trunk (:func:`_rule_trunks`)."""
    head_stroke = -1 if head is None else head.stroke
    counted = [i for i in range(n_strokes) if i not in scenery and i != head_stroke]
    slots = counted[:len(STROKES)]
    used = _rule_runs(drawing, slots)
    if used[4] is None and used[3] is not None:
        # Both legs drawn as one figure-eight stroke (the last one drawn): its two loops.
        stroke = drawing.runs[used[3]].strokes[0]
        if stroke in drawing.halves:
            used[3:5] = drawing.halves[stroke]
    ways = [] if used[0] is None else _rule_trunks(drawing, used[0], head, settings)
    return slots, used, ways


def rule_reading(drawing: Drawing, n_strokes: int, settings: SketchSettings,
                 heads: Sequence[Blob] = (), scenery: Sequence[int] = ()) -> Reading:
    """The rule's reading: stroke i is part :data:`~sketchmo.core.model.body.STROKES` [i];
    scored like any other (without the overlap cost: the person said which stroke is
    which, and an arm may hang along the trunk).

    It is also read with each of ``heads`` (a head loop or dot drawn before or after the
    rule's five strokes): the rule's strokes then start after it if it was drawn first,
    and the trunk is read with the head at its top; such a reading is of kind "inferred"
    (the drawing did not follow the rule, so left and right are not taken from it). The
    cheapest wins (without a head on a tie, then the first head).

    A stroke drawn as a part costs no more than the part missing; the reading is then
    ``capped`` (and never ``sure``), as it is when a limb is a far better figure as the
    other kind of limb (``rule_misfit_cost``: "arms" hanging from the pelvis are legs).
    A reading with a part missing and a leg meeting the trunk's stroke partway down is
    ``runs_on`` (and never ``sure``): the trunk's stroke may run on into the missing leg.

    Parameters
    ----------
    drawing : Drawing
        Of whole strokes (:meth:`Drawing.whole`).
    n_strokes : int
        How many strokes the posture has (usable or not).
    settings : SketchSettings
    heads : sequence of Blob
    scenery : sequence of int
        Strokes left out as scenery: the rule counts the others.
    """
    with_heads = [None, *heads]
    tries = [_rule_try(drawing, n_strokes, head, scenery, settings) for head in with_heads]
    of_runs = _rule_limb_costs(drawing, [([w[2] for w in ways], used[1:])
                                         for _, used, ways in tries], settings)
    best = None
    for head, (slots, used, ways), of_run in zip(with_heads, tries, of_runs):
        rd = _rule_scored(drawing, head, slots, used, ways, of_run, settings)
        if best is None or rd.cost < best.cost:
            best = rd
    return best


def _rule_scored(drawing: Drawing, head: Blob | None, slots: list[int], used: list[int | None],
                 ways: list[_RuleWay], of_run: list[_RunCosts], settings: SketchSettings
                 ) -> Reading:
    """The rule's reading with ``head`` (or none) of one :func:`_rule_try`, its limb
    costs ``of_run`` (:func:`_rule_limb_costs`) given: see :func:`rule_reading`."""
    missing = settings.missing_part_cost
    head_stroke = -1 if head is None else head.stroke
    trunk_run, limb_runs = used[0], used[1:]
    first = slots[0] if slots else 0
    ignored = sum(drawing.piece_ignore[i] for i, p in enumerate(drawing.pieces)
                  if p.stroke not in slots and p.stroke != head_stroke)
    ignored += drawing.blob_ignore * sum(b.stroke not in slots and not b.mask
                                         and b.stroke != head_stroke for b in drawing.blobs)
    best = None
    for w in (range(len(ways)) if ways else (None,)):
        c = ignored + (missing * 3 if w is None else ways[w][3])
        roots, capped, misfit = [], False, False
        for r in limb_runs:
            if r is None or w is None:
                c += missing if r is None else 0.0
                roots.append(0)
                continue
            (fwd, rev), gain = of_run[w][r]
            roots.append(0 if fwd <= rev else 1)
            low = fwd if fwd <= rev else rev
            c += min(low, missing)
            misfit = misfit or gain > settings.rule_misfit_cost
            capped = capped or low > missing or misfit
        if best is None or c < best[0]:
            best = (c, w, roots, capped, misfit)
    c, w, roots, capped, misfit = best
    if head is not None and w is None:
        return Reading("rule", np.inf)
    # Sure: the strokes drawn fit their parts (parts not drawn at all do not count, unless
    # a stroke comes back to where it started: both legs may be one figure-eight).
    n_missing = sum(r is None for r in used) + (w is None) * 2
    hidden = n_missing > 0 and any(
        comes_back(drawing.strokes[drawing.runs[r].strokes[0]], drawing.tol)
        for r in used if r is not None)
    # Nor when a leg meets the trunk's stroke partway down: the stroke may run on through
    # the pelvis into the missing leg (a tree pose's standing leg). Read as the rule says,
    # the head and torso then reach down to the foot, a poor figure that still cost less
    # than a whole one by the rule's margin: it is held to capped_rule_margin.
    legs = [r for r in used[3:] if r is not None]
    runs_on = (n_missing > 0 and trunk_run is not None and bool(legs)
               and _meets_midway(drawing, trunk_run, legs))
    # A head loop is no part of the paper's rule: the stroke order names the parts, but
    # the drawing did not follow the rule, so its sides are not taken from the order.
    rd = Reading("rule" if head is None else "inferred", c, capped=capped, misfit=misfit,
                 runs_on=runs_on,
                 sure=(c - missing * n_missing <= settings.rule_sure_cost and not capped
                       and not hidden and not runs_on))
    if w is not None:
        # As drawn: the figure phase decides which end is the head exactly as before
        # (drawing direction breaking ties), and orients the limbs to match.
        rd.torso = drawing.runs[trunk_run].pts if head is None else ways[w][1]
        rd.torso_strokes = (first,)
        rd.head_stroke = None if head is None else head.stroke
    for role, r, root in zip(LimbRole, limb_runs, roots):
        if r is not None:
            run = drawing.runs[r]
            rd.limbs[role] = run.pts if root == 0 else run.pts[::-1]
            rd.limb_strokes[role] = run.strokes
            rd.raws[role] = drawing.strokes[run.strokes[0]].raw
    return rd


# -- the inferred reading --------------------------------------------------------------

@dataclass
class _TrunkScores:
    """Every trunk's costs before the search: each run as an arm and as a leg of it
    (without the overlap cost), and a lower bound of its best reading's cost."""

    trunks: list[Trunk]
    coarse: np.ndarray          # (T, _TRUNK_POINTS, 2) the trunks resampled
    arm: np.ndarray             # (T, R, 2) limb_costs
    leg: np.ndarray
    valid: np.ndarray           # (T, R) bool: the run shares no piece with the trunk
    base: np.ndarray            # (T,) the trunk's own cost and what it leaves out
    bound: np.ndarray           # (T,) base and the two best arms and legs
    gains: tuple[np.ndarray, np.ndarray]   # (T, K) each: _merged_gains


def _cheaper_end(cost: np.ndarray) -> np.ndarray:
    """Per run, the cost rooted at its cheaper end: ``cost`` (..., R, 2) -> (..., R).
    (``cost.min(axis=-1)`` is the same, but numpy reduces a last axis of two slowly.)"""
    return np.minimum(cost[..., 0], cost[..., 1])


def _cheaper_end_index(cost: np.ndarray) -> np.ndarray:
    """Per run, which end (0, 1) it is cheaper rooted at, the first on a tie: ``cost``
    (..., R, 2) -> int (..., R) (``cost.argmin(axis=-1)``, as :func:`_cheaper_end`)."""
    return (cost[..., 1] < cost[..., 0]).astype(np.intp)


def _two_best(eff: np.ndarray, missing: float) -> np.ndarray:
    """Per row of limb costs (T, R), the cost of its two cheapest (each at most
    ``missing``; a missing one costs ``missing``), overlaps allowed: shape (T,)."""
    e = np.minimum(np.sort(eff, axis=1)[:, :2], missing)
    return e.sum(axis=1) if e.shape[1] == 2 else e.sum(axis=1) + missing


def _cheapest_pair(eff: np.ndarray, apart: np.ndarray, missing: float) -> np.ndarray:
    """Per row of limb costs (B, R), the cost of its two cheapest runs that share no
    piece (``apart``, shape (R, R)), or of one (the other missing) or none, each missing
    one costing ``missing``: shape (B,). No pair of the search's is cheaper."""
    pairs = np.where(apart, eff[:, :, None] + eff[:, None, :], np.inf).min(axis=(1, 2))
    return np.minimum(np.minimum(pairs, eff.min(axis=1) + missing), 2 * missing)


def _bits(masks: Sequence[int], n: int) -> np.ndarray:
    """The bit masks (Python ints of any size) as rows of 0 / 1, shape (len(masks), n),
    float (exact: they are summed in matrix products)."""
    width = max((n + 7) // 8, 1)
    raw = np.frombuffer(b"".join(m.to_bytes(width, "little") for m in masks), dtype=np.uint8)
    return np.unpackbits(raw.reshape(len(masks), width), axis=1,
                         bitorder="little")[:, :n].astype(np.float64)


def _head_loop_mask(trunks: Sequence[Trunk], spread: float) -> int:
    """The pieces of every round loop (varying less than ``spread``) that some trunk
    has as its head, as a bit mask."""
    mask = 0
    for t in trunks:
        if t.blob is not None and t.blob.mask and t.blob.spread < spread:
            mask |= t.blob.mask
    return mask


def _head_loops_kept(trunks: list[Trunk], blobs: Sequence[Blob], spread: float) -> list[Trunk]:
    """The trunks, less those drawn with a round head loop's pieces (a circle is no
    trunk) while a trunk has that loop as its head."""
    heads = _head_loop_mask(trunks, spread)
    kept = [t for t in trunks if not t.mask & heads & ~(t.blob.mask if t.blob is not None else 0)]
    return kept or trunks


def _score_trunks(drawing: Drawing, run_pieces: np.ndarray, settings: SketchSettings
                  ) -> _TrunkScores | None:
    """Every trunk long enough (``min_trunk_fraction`` of the longest run) scored at once,
    without the overlap cost; None if there is none. ``run_pieces``: the pieces of each
    run, shape (R, P) (:func:`_bits`)."""
    missing = settings.missing_part_cost
    trunks = trunks_of(drawing.runs, drawing.blobs, drawing.pieces, drawing.tol, settings)
    trunk_len = joined_lengths([t.pts for t in trunks])
    long_enough = trunk_len >= settings.min_trunk_fraction * float(drawing.lengths.max())
    if not long_enough.any():
        return None
    trunks = [t for t, ok in zip(trunks, long_enough) if ok]
    trunks = _head_loops_kept(trunks, drawing.blobs, settings.head_loop_spread)
    coarse = lengths_and_resampled([t.measured for t in trunks], _TRUNK_POINTS)[1]
    coarse_len = trunk_lengths(coarse)
    arm, leg = limb_costs(coarse, drawing.ends, drawing.lengths, settings, length=coarse_len)
    n_pieces = len(drawing.pieces)
    trunk_pieces = _bits([t.mask for t in trunks], n_pieces)                     # (T, P)
    valid = trunk_pieces @ run_pieces.T == 0                                     # (T, R)
    # No limb runs on through where its stroke passes its start (a figure-eight's pelvis).
    valid &= ~np.array([r.through_start for r in drawing.runs])[None, :]
    heads = _head_loop_mask(trunks, settings.head_loop_spread)
    if heads:
        # A head loop is never a limb (the reading with it as the head exists).
        valid &= _bits([heads], n_pieces) @ run_pieces.T == 0
    arm_eff = np.where(valid, _cheaper_end(arm) + drawing.arm_cost - drawing.run_ignore, np.inf)
    leg_eff = np.where(valid, _cheaper_end(leg + drawing.leg_cost) - drawing.run_ignore, np.inf)
    dots = [bl for bl in drawing.blobs if not bl.mask]
    ignore_all = float(drawing.piece_ignore.sum()) + drawing.blob_ignore * len(dots)
    base = (np.array([t.cost for t in trunks]) + ignore_all - trunk_pieces @ drawing.piece_ignore
            - np.array([drawing.blob_ignore if t.blob is not None and not t.blob.mask else 0.0
                        for t in trunks])
            # Capped apart from the other priors: a trunk folded on itself is a stroke of
            # both arms hanging by the body far more often than a person drawing a torso so.
            + fold_cost(coarse, settings.fold_cost_cap, coarse_len))
    gains = _merged_gains(coarse, coarse_len, drawing, settings)
    arm_merged, leg_merged = _merged_costs(arm, leg, gains, drawing, valid)
    bound = (base + np.minimum(_two_best(arm_eff, missing), arm_merged.min(axis=1, initial=np.inf))
             + np.minimum(_two_best(leg_eff, missing), leg_merged.min(axis=1, initial=np.inf)))
    return _TrunkScores(trunks, coarse, arm, leg, valid, base, bound, gains)


def _merged_gains(coarse: np.ndarray, length: np.ndarray, drawing: Drawing,
                  settings: SketchSettings) -> tuple[np.ndarray, np.ndarray]:
    """How much less each merged pair (:attr:`Drawing.merged`) costs as two arms and as
    two legs of each trunk than its two limbs apart: both limbs start at one point, whose
    distance from where they belong (the trunk for arms, the pelvis for legs) is paid
    once, squared in ``merged_attach_sd`` trunk lengths, not twice in ``attach_sd``. A
    stroke sampled rarely (a slow frame loop) may skip the apex at the shoulders or hips:
    the two limbs then meet on a chord short of the trunk.

    Parameters
    ----------
    coarse : array, shape (T, M, 2)
        The trunks, head -> pelvis.
    length : array, shape (T,)
        Their lengths (:func:`~sketchmo.core.sketch.scoring.trunk_lengths`).
    drawing : Drawing
    settings : SketchSettings

    Returns
    -------
    arm, leg : arrays, shape (T, K)
        Never negative.
    """
    if not len(drawing.merged):
        return np.zeros((len(coarse), 0)), np.zeros((len(coarse), 0))
    at = drawing.ends[drawing.merged[:, 0], 1]                                 # (K, 2)
    L = np.maximum(length, 1e-6)[:, None]
    d_trunk = nearest_on_polylines(at, coarse)[0] / L                          # (T, K)
    d_pelvis = norms(at[None] - coarse[:, None, -1]) / L
    # Where the pen may have gone between the samples either side of the apex (it may have
    # skipped the shoulders or hips) is where the two limbs may meet.
    gaps, reach = drawing.apex_gaps, drawing.apex_travel
    near_trunk = np.minimum(d_trunk, _via_gap(coarse, gaps, reach).min(axis=1) / L)
    near_pelvis = np.minimum(d_pelvis, _via_gap(coarse[:, -1], gaps, reach) / L)

    def gain(d: np.ndarray, d_apex: np.ndarray) -> np.ndarray:
        return np.maximum(2.0 * (d / settings.attach_sd) ** 2
                          - (d_apex / settings.merged_attach_sd) ** 2, 0.0)
    return gain(d_trunk, near_trunk), gain(d_pelvis, near_pelvis)


def _merged_costs(arm: np.ndarray, leg: np.ndarray, gains: tuple[np.ndarray, np.ndarray],
                  drawing: Drawing, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each merged pair's cost as two arms and as two legs, both rooted where they meet
    (run a at its last point, run b at its first), less what leaving them out costs, as
    :func:`_score_trunks` counts limbs.

    Parameters
    ----------
    arm, leg : arrays, shape (T, R, 2)
        Limb costs (:func:`~sketchmo.core.sketch.scoring.limb_costs`).
    gains : (arm, leg) arrays, shape (T, K)
        :func:`_merged_gains`.
    drawing : Drawing
    valid : array of bool, shape (T, R)
        The runs each trunk may have as limbs.

    Returns
    -------
    arm, leg : arrays, shape (T, K)
        Inf where a run of the pair may not be a limb.
    """
    a, b = drawing.merged[:, 0], drawing.merged[:, 1]
    ok = valid[:, a] & valid[:, b]
    ignored = drawing.run_ignore[a] + drawing.run_ignore[b]
    as_arms = arm[:, a, 1] + arm[:, b, 0] - ignored - gains[0]
    as_legs = (leg[:, a, 1] + leg[:, b, 0] + drawing.leg_cost[a, 1] + drawing.leg_cost[b, 0]
               - ignored - gains[1])
    return np.where(ok, as_arms, np.inf), np.where(ok, as_legs, np.inf)


def _measure(scores: _TrunkScores, batch: list[int], drawing: Drawing, apart: np.ndarray,
             settings: SketchSettings) -> list[tuple[float, int, tuple[np.ndarray, ...]]]:
    """The overlap cost of a few trunks (one pass): per trunk, its lower bound with it
    (its cheapest arm pair and leg pair of runs ``apart``: :func:`_cheapest_pair`), its
    index, and its limb costs with it (arm, leg: (R,), each run's cheaper end), which
    end of each run is at the trunk (arm, leg: (R,)) and each merged pair's cost as two
    arms and as two legs (arm, leg: (K,), :func:`_merged_costs`)."""
    arm, leg = scores.arm[batch], scores.leg[batch]
    if drawing.samples.size:
        # The fraction of each run's samples on the trunk (a limb drawn on top of the
        # trunk is more likely a trunk piece). Only of the runs each trunk may have as
        # limbs: the others' costs are never used.
        wanted = np.repeat(scores.valid[batch], drawing.samples.shape[1], axis=1)
        on = on_trunk(drawing.samples.reshape(-1, 2), scores.coarse[batch], drawing.tol,
                      wanted)
        over = (settings.overlap_cost
                * on.reshape(len(batch), len(drawing.runs), -1).mean(axis=2)[..., None])
        arm, leg = arm + over, leg + over
    arm_eff = np.where(scores.valid[batch],
                       _cheaper_end(arm) + drawing.arm_cost - drawing.run_ignore, np.inf)
    leg_eff = np.where(scores.valid[batch],
                       _cheaper_end(leg + drawing.leg_cost) - drawing.run_ignore, np.inf)
    missing = settings.missing_part_cost
    gains = (scores.gains[0][batch], scores.gains[1][batch])
    arm_merged, leg_merged = _merged_costs(arm, leg, gains, drawing, scores.valid[batch])
    low = (scores.base[batch]
           + np.minimum(_cheapest_pair(arm_eff, apart, missing),
                        arm_merged.min(axis=1, initial=np.inf))
           + np.minimum(_cheapest_pair(leg_eff, apart, missing),
                        leg_merged.min(axis=1, initial=np.inf))).tolist()
    arm_end, leg_end = _cheaper_end_index(arm), _cheaper_end_index(leg + drawing.leg_cost)
    return [(low[k], ti, (arm_eff[k], leg_eff[k], arm_end[k], leg_end[k], arm_merged[k],
                          leg_merged[k]))
            for k, ti in enumerate(batch)]


#: A pick of limbs: (cost, bit mask of their pieces, run ids, which end of each run is at
#: the trunk, or None for each run's cheaper end).
_Pick = tuple[float, int, tuple[int, ...], tuple[int, ...] | None]


def _pairs_cheapest_first(cost: np.ndarray, masks: Sequence[int], valid: np.ndarray,
                          missing: float, top_limbs: int, keep: int,
                          merged: np.ndarray | None = None,
                          merged_cost: np.ndarray | None = None) -> Iterator[_Pick]:
    """The ``keep`` cheapest ways to pick two disjoint runs of the ``top_limbs`` cheapest
    (or fewer, each absent one costing ``missing``), or a merged pair (``merged``, shape
    (K, 2), costing ``merged_cost``, shape (K,): :func:`_merged_costs`): (cost, mask,
    run ids, which end of each is at the trunk: None for each run's cheaper end),
    cheapest first, made as they are asked for (the search mostly wants the first few,
    but the right arm pair may come late when the legs, cut into many runs, are cheap as
    arms too). Equal costs come in the order merged pairs, none, then per run its single
    and its pairs with later runs."""
    # On Python floats: the heap adds and compares them one by one.
    costs, ok = cost.tolist(), valid.tolist()
    order = [i for i in np.argsort(cost).tolist() if ok[i]][:top_limbs]
    c = [costs[a] for a in order]
    # (cost, x, y): y = -1 one run (x), x = -1 none, x = -2 merged pair y, else the pair
    # order[x], order[y]; each pair (x, y) is followed by (x, y + 1).
    heap = [(2 * missing, -1, -1)]
    if merged is not None:
        heap += [(m, -2, k) for k, m in enumerate(merged_cost.tolist()) if math.isfinite(m)]
    for x in range(len(order)):
        heap.append((c[x] + missing, x, -1))
        if x + 1 < len(order):
            heap.append((c[x] + c[x + 1], x, x + 1))
    heapq.heapify(heap)
    given = 0
    while heap and given < keep:
        total, x, y = heapq.heappop(heap)
        if x == -2:
            given += 1
            a, b = int(merged[y, 0]), int(merged[y, 1])
            yield total, masks[a] | masks[b], (a, b), (1, 0)
            continue
        if y < 0:
            given += 1
            yield (total, 0, (), None) if x < 0 else (total, masks[order[x]], (order[x],), None)
            continue
        if y + 1 < len(order):
            heapq.heappush(heap, (c[x] + c[y + 1], x, y + 1))
        a, b = order[x], order[y]
        if not masks[a] & masks[b]:
            given += 1
            yield total, masks[a] | masks[b], (a, b), None


def _best_limbs(base: float, arm_eff: np.ndarray, leg_eff: np.ndarray, masks: Sequence[int],
                valid: np.ndarray, settings: SketchSettings, best: float | None,
                merged: np.ndarray | None = None,
                merged_costs: tuple[np.ndarray, np.ndarray] | None = None
                ) -> tuple[float, tuple[int, ...], tuple[int, ...],
                           tuple[int, ...] | None, tuple[int, ...] | None] | None:
    """The cheapest two arms and two legs of one trunk (``base``: its own cost), of the
    ``top_pairs`` cheapest arm pairs and leg pairs (and the merged pairs ``merged``, as
    arms and as legs costing ``merged_costs``), if cheaper than ``best``: (cost, arm
    runs, leg runs, arm roots, leg roots: :func:`_pairs_cheapest_first`), else None."""
    missing = settings.missing_part_cost
    arm_merged, leg_merged = merged_costs if merged_costs is not None else (None, None)
    arm_pairs = _pairs_cheapest_first(arm_eff, masks, valid, missing, settings.top_limbs,
                                      settings.top_pairs, merged, arm_merged)
    leg_source = _pairs_cheapest_first(leg_eff, masks, valid, missing, settings.top_limbs,
                                       settings.top_pairs, merged, leg_merged)
    leg_pairs = [next(leg_source)]            # the leg pairs asked for so far
    found = None
    # Both are cheapest first: stop a row (and the rows) once nothing can win.
    for ca, ma, ia, ra in arm_pairs:
        if best is not None and base + ca + leg_pairs[0][0] >= best:
            break
        k = 0
        while True:
            if k == len(leg_pairs):
                more = next(leg_source, None)
                if more is None:
                    break
                leg_pairs.append(more)
            cl, ml, il, rl = leg_pairs[k]
            k += 1
            c = base + ca + cl
            if best is not None and c >= best:
                break
            if not ma & ml:
                best, found = c, (c, ia, il, ra, rl)
    return found


def infer_reading(drawing: Drawing, settings: SketchSettings) -> Reading | None:
    """The most plausible reading of the strokes as a figure (None: nothing to read).

    All trunks are scored at once, without the overlap cost; they are then tried cheapest
    lower bound first (its two best arms and two best legs, overlaps allowed, no overlap
    cost), stopping once the bound passes the best full reading found. The overlap cost
    (never negative) is measured only for the trunks tried: the same reading as scoring
    every trunk with it. Measured, a trunk's bound is its cheapest pair of arms and pair
    of legs that share no piece: a limb drawn with a return is also a run without it, of
    the same pieces, and the two are no pair (a tree pose tried 18 trunks, now 4).

    Parameters
    ----------
    drawing : Drawing
        Cut into pieces (:meth:`Drawing.cut`).
    settings : SketchSettings
    """
    if not drawing.runs:
        return None
    masks = [r.mask for r in drawing.runs]
    run_pieces = _bits(masks, len(drawing.pieces))                             # (R, P)
    scores = _score_trunks(drawing, run_pieces, settings)
    if scores is None:
        return None
    apart = run_pieces @ run_pieces.T == 0                                     # (R, R)
    by_bound = np.argsort(scores.bound).tolist()
    measured: dict[int, tuple[np.ndarray, ...]] = {}
    queue: list[tuple[float, int]] = []         # (lower bound with the overlap, trunk)
    # (cost, trunk, arm runs, leg runs, arm roots, leg roots: None = each run's cheaper end)
    best: tuple | None = None
    done = 0                                    # trunks of ``by_bound`` measured
    while True:
        # Tried cheapest lower bound first, as if every trunk had been measured: measure
        # more until the cheapest measured one is no dearer than any other's bound.
        nxt = float(scores.bound[by_bound[done]]) if done < len(by_bound) else np.inf
        if (done < len(by_bound) and (not queue or queue[0][0] > nxt)
                and (best is None or nxt < best[0])):
            for low, ti, limbs in _measure(scores, by_bound[done:done + _MEASURE_BATCH],
                                           drawing, apart, settings):
                measured[ti] = limbs
                heapq.heappush(queue, (low, ti))
            done += _MEASURE_BATCH
            continue
        if not queue or (best is not None and queue[0][0] >= best[0]):
            break
        _, ti = heapq.heappop(queue)
        arm_eff, leg_eff = measured[ti][:2]
        found = _best_limbs(scores.base[ti], arm_eff, leg_eff, masks, scores.valid[ti],
                            settings, None if best is None else best[0], drawing.merged,
                            measured[ti][4:])
        if found is not None:
            best = (found[0], ti) + found[1:]
    if best is None:
        # No trunk has a limb reading under the cost cap (a handful of tiny scribbles).
        return None
    cost, ti, arms, legs, arm_roots, leg_roots = best
    arm_end, leg_end = measured[ti][2:4]
    return _assemble(cost, scores.trunks[ti], arms, arm_roots or [int(arm_end[i]) for i in arms],
                     legs, leg_roots or [int(leg_end[i]) for i in legs], drawing)


def _assemble(cost: float, trunk: Trunk, arms: Sequence[int], arm_roots: Sequence[int],
              legs: Sequence[int], leg_roots: Sequence[int], drawing: Drawing) -> Reading:
    """The inferred :class:`Reading` of chosen runs (``roots``: which end of each is at
    the trunk; the earlier-drawn of a pair is the right one)."""
    rd = Reading("inferred", cost, trunk.pts, trunk.strokes,
                 trunk.blob.stroke if trunk.blob is not None else None, torso_split=trunk.split)
    for names, ids, roots in ((ARMS, arms, arm_roots), (LEGS, legs, leg_roots)):
        pairs = sorted(zip(ids, roots), key=lambda t: drawing.runs[t[0]].key)
        for role, (r, k) in zip(names, pairs):
            run = drawing.runs[r]
            rd.limbs[role] = run.pts if k == 0 else run.pts[::-1]
            rd.limb_strokes[role] = run.strokes
            rd.raws[role] = drawing.strokes[run.strokes[0]].raw
    return rd


def _rule_heads(strokes: Sequence[CleanStroke], n_strokes: int, settings: SketchSettings,
                size: float) -> list[Blob]:
    """A head drawn before or after the rule's five strokes: the first stroke, or the last
    one past the rule's five, when it is a dot or a round loop (``head_loop_spread``).
    ``strokes``: the posture's usable strokes, scenery left out."""
    if not strokes:
        return []
    ends = [strokes[0]] + ([strokes[-1]] if len(strokes) > len(STROKES) else [])
    blobs, _ = find_blobs(ends, settings.touch_fraction * size, settings.loop_closure,
                          settings.loop_radius_spread, settings.nested_head_ratio)
    return [bl for bl in blobs if bl.spread < settings.head_loop_spread]


def read_figure(strokes: Sequence[CleanStroke], n_strokes: int, settings: SketchSettings,
                size: float) -> Reading:
    """The reading to use: the rule's, unless an inferred one is cheaper by more than
    ``rule_margin`` (``capped_rule_margin`` when the rule's is capped or runs on,
    ``misfit_rule_margin`` when its limbs are where the other kind belongs, or when it
    leaves out a stroke the inferred one makes a part of).

    Parameters
    ----------
    strokes : sequence of CleanStroke
        The posture's usable cleaned strokes (their ``index`` is the drawing order).
    n_strokes : int
        How many strokes the posture has (usable or not).
    settings : SketchSettings
    size : float
        Figure size in px (touch tolerances are fractions of it).
    """
    # Scenery (a ground line, a mat) is never a part: left out before reading.
    scenery = scenery_strokes(strokes, settings.touch_fraction * size, settings)
    strokes = [st for st in strokes if st.index not in scenery]
    # The rule reads the first five strokes that are not scenery, or the five after a
    # head drawn first: a later stroke is only left out.
    counted = [i for i in range(n_strokes) if i not in scenery]
    whole = Drawing.whole(strokes, settings, size, parts=set(counted[:len(STROKES) + 1]))
    rule = rule_reading(whole, n_strokes, settings, _rule_heads(strokes, n_strokes, settings, size),
                        tuple(scenery))
    if rule.sure or not whole.runs:
        return rule
    # Scribbles are never a part: left out before reading (the messages say why); but a
    # stroke that comes back to where it started (a head loop, legs as a figure-eight)
    # is no scribble, however much it turns; nor is a dot filled in (a head).
    tol = settings.touch_fraction * size
    kept = [st for st in strokes
            if not st.is_scribble or comes_back(st, tol) or filled_dot(st, tol)]
    # Nor is a small stroke away from the figure (a doodle beside it): no limb is that far.
    away = away_from_figure([st for st in kept if not st.is_dot], settings.away_gap * size,
                            settings.away_extent * size)
    inferred = infer_reading(Drawing.cut([st for st in kept if st.index not in away],
                                         settings, size), settings)
    if inferred is not None:
        # Left out, as the rule's reading leaves them out: at the same cost.
        inferred.cost += sum(_ignore_cost(st.length, size, settings) for st in kept
                             if st.index in away)
    # A rule's reading that leaves out a stroke another reading makes a part of (a hip
    # bar drawn before the legs took a leg's slot, the last leg left over) is no more
    # plausible than a misfit.
    fewer = inferred is not None and bool(set(inferred.roles()) - set(rule.roles()))
    margin = (settings.misfit_rule_margin if rule.misfit or fewer else
              settings.capped_rule_margin if rule.capped or rule.runs_on
              else settings.rule_margin)
    if inferred is None or rule.cost <= inferred.cost + margin:
        return rule
    return inferred
