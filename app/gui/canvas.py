"""The drawing canvas: the hint above it, the strokes (width following pen pressure,
coloured by the part each was read as), the reading (labelled joints and limbs), the
buttons and the messages under it.

The canvas has a fixed logical size in pixels (``[gui] canvas_size``, or a replayed log's);
it is shown scaled to fit its panel. Strokes are kept in logical pixels, so the reading
does not depend on the window size. The run loop turns the mouse into logical pixels with
the placement :func:`gui` returns and hands it to the tablet layer with the pen's events
(one input path).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from imgui_bundle import imgui

from sketchmo.core.io.strokelog import Stroke
from sketchmo.core.model.body import JOINT_INDEX, JOINTS, LIMB_FROM, LIMB_TO
from sketchmo.core.sketch.curves import resample

from sketchmo.app.gui import palette
from sketchmo.app.gui.intents import Clear, NextPosture, Retrieve, Undo
from sketchmo.app.gui.readout import PARTS, PostureReadout
from sketchmo.app.gui.screen import CanvasView
from sketchmo.app.gui.session import Posture
from sketchmo.app.gui.state import AppState
from sketchmo.app.gui.style import TextFlow, button_height, u32, vec2, wrap_lines

#: The hint above the canvas: what to draw, not in which order.
HINT = "head, body, arms, legs - any order"

#: Pressure -> width levels: a stroke is drawn as a few polylines, one per run of samples
#: at the same level (a handful of draw calls instead of one per segment).
_WIDTH_LEVELS = 6

_JOINT_SHORT = {"head": "head", "neck": "neck", "spine": "spine", "pelvis": "pelvis",
                "r_elbow": "R elbow", "r_hand": "R hand", "l_elbow": "L elbow",
                "l_hand": "L hand", "r_knee": "R knee", "r_foot": "R foot",
                "l_knee": "L knee", "l_foot": "L foot"}
_LIMB_INKS = palette.limb_inks()


@dataclass
class CanvasFrame:
    """What the canvas reports to the run loop: where it is, and whether it is pressed."""

    view: CanvasView
    active: bool


def stroke_runs(xy: np.ndarray, p: np.ndarray, width: float) -> list[tuple[np.ndarray, float]]:
    """Split a stroke into runs of equal pressure level: [(points (n, 2), thickness)].

    Consecutive runs share their boundary point so the line stays connected.
    """
    if len(xy) == 0:
        return []
    if len(xy) == 1:
        return [(np.vstack([xy, xy + 0.01]), width)]
    level = np.clip((np.asarray(p, float) * _WIDTH_LEVELS).astype(int), 0, _WIDTH_LEVELS - 1)
    seg_level = np.maximum(level[:-1], level[1:])
    cuts = np.flatnonzero(np.diff(seg_level)) + 1
    starts = np.concatenate([[0], cuts])
    ends = np.concatenate([cuts, [len(seg_level)]])
    out = []
    for a, b in zip(starts, ends):  # few runs per stroke
        thick = width * (0.35 + 0.9 * (seg_level[a] + 0.5) / _WIDTH_LEVELS)
        out.append((xy[a:b + 1], float(thick)))
    return out


#: A finished stroke as the painter caches it: its posture, the posture's version (a
#: stroke change bumps it) and its index there, and its ink.
StrokeKey = tuple[Posture, int, int, tuple]


class StrokePainter:
    """Draws strokes with a cache of their screen-space polylines (finished strokes do
    not change, so their ImVec2 lists are built once per canvas placement)."""

    MAX_CACHED = 400

    def __init__(self) -> None:
        self._cache: dict[tuple, list[tuple[list[imgui.ImVec2], float]]] = {}

    @staticmethod
    def _screen_runs(xy: np.ndarray, p: np.ndarray, view: CanvasView, width: float
                     ) -> list[tuple[list[imgui.ImVec2], float]]:
        return [([imgui.ImVec2(float(x), float(y)) for x, y in view.to_screen(q)], t)
                for q, t in stroke_runs(xy, p, width)]

    def draw(self, dl: imgui.ImDrawList, xy: np.ndarray, p: np.ndarray, view: CanvasView,
             color: tuple, width: float, cache_key: StrokeKey | None = None) -> None:
        """Stroke points ``xy`` (n, 2) with pressures ``p`` (n,); a finished stroke gives
        its ``cache_key`` (the open one changes every frame)."""
        runs = None
        if cache_key is not None:
            key = (cache_key, view.origin, view.scale, width)
            runs = self._cache.get(key)
            if runs is None:
                if len(self._cache) > self.MAX_CACHED:
                    self._cache.clear()
                runs = self._cache[key] = self._screen_runs(xy, p, view, width)
        else:
            runs = self._screen_runs(xy, p, view, width)
        col = u32(color)
        for pts, thick in runs:
            dl.add_polyline(pts, col, thick, 0)


_PAINTER = StrokePainter()


def stroke_inks(readout: PostureReadout | None, n: int) -> list[tuple]:
    """Ink of each of ``n`` strokes: the part it was read as (unread ink without a reading).
    A stroke of both sides gets :data:`~.palette.BOTH_SIDES_INK` here; it is drawn in
    its sides' inks (:func:`stroke_pieces`)."""
    parts = readout.parts if readout is not None else []
    return [palette.stroke_ink(parts[i] if i < len(parts) else None) for i in range(n)]


#: Where a stroke of both arms or both legs passes from one side to the other, and the
#: joints that end each side.
_SIDE_HUBS = {"arm": ("neck", "r_hand", "l_hand"), "leg": ("pelvis", "r_foot", "l_foot")}


def stroke_pieces(xy: np.ndarray, parts: list[str] | None, ink: tuple,
                  readout: PostureReadout | None) -> list[tuple[int, int, tuple]]:
    """How to ink one stroke: ``[(start, end, ink)]`` runs of its points ``xy`` (n, 2).

    A stroke read as both arms (through the shoulders) or both legs (an upside-down V) is
    cut where it passes closest to the joint the sides share (neck, pelvis), and each piece
    takes its side's ink -- the figure's right warm, its left cool -- as a stroke of one
    side would. Every other stroke is one run of ``ink``. The pieces share the cut point.
    """
    whole = [(0, len(xy), ink)]
    if ink != palette.BOTH_SIDES_INK or readout is None or len(xy) < 3:
        return whole
    limbs = {p.split()[1] for p in parts or [] if p.startswith(("right", "left"))}
    if len(limbs) != 1:
        return whole
    limb = limbs.pop()
    hub, right_end, left_end = (readout.labelled.joints_px[JOINT_INDEX[n]]
                                for n in _SIDE_HUBS[limb])
    if not (np.isfinite(hub).all() and np.isfinite(right_end).all() and np.isfinite(left_end).all()):
        return whole
    cut = int(np.clip(np.linalg.norm(xy - hub, axis=1).argmin(), 1, len(xy) - 2))
    first_right = (np.linalg.norm(xy[0] - right_end) <= np.linalg.norm(xy[0] - left_end))
    sides = ("right", "left") if first_right else ("left", "right")
    return [(0, cut + 1, palette.PART_INK[f"{sides[0]} {limb}"]),
            (cut, len(xy), palette.PART_INK[f"{sides[1]} {limb}"])]


def guide(state: AppState) -> None:
    """Which posture this is, the hint (what to draw, any order) and the parts found so
    far, each in its colour."""
    s = state.session
    cur = s.current
    results = state.current_results(cur)
    readout = results.readout if results is not None else None
    n_drawn = len(s.drawn_postures())
    posture_no = s.current_index + 1
    flow = TextFlow(state.screen.layout["texts"], "left")
    flow.add(f"Key posture {posture_no}" + (f" of {max(n_drawn, posture_no)}" if n_drawn > 1 else ""))
    if results is not None and not results.understood():
        flow.add("not understood - the labels show how it was read; Undo or Clear to redraw",
                 palette.WARN_TEXT)
    elif readout is not None and readout.complete:
        flow.add("complete - Enter: next posture, F: find the motion", palette.OK_TEXT)
    elif cur.strokes:
        # An empty canvas writes the hint on the paper itself; once drawing starts the
        # hint moves up here.
        flow.add(f"draw a stick figure: {HINT}", palette.TEXT_DIM)
    found = frozenset(readout.found) if readout is not None else frozenset()
    partial = frozenset(readout.partial) if readout is not None else frozenset()
    pad = imgui.get_style().frame_padding
    x, y = imgui.get_cursor_screen_pos()
    right = x + imgui.get_content_region_avail().x
    key = (found, partial, x, y, right, imgui.get_font_size(), pad.x, pad.y)
    chips = _CHIPS.get(key)
    if chips is None:
        if len(_CHIPS) > 100:
            _CHIPS.clear()
        chips = _CHIPS[key] = _chips(found, partial, x, y, right, pad)
    dl = imgui.get_window_draw_list()
    for method, args in chips.calls:
        getattr(dl, method)(*args)
    state.screen.layout["part_chips"] = chips.boxes
    state.screen.layout["part_chip_states"] = chips.states
    state.screen.layout["hint"] = HINT
    imgui.set_cursor_screen_pos(vec2(x, chips.bottom))
    imgui.dummy(vec2(1, chips.height + pad.y))


@dataclass(frozen=True)
class _Chips:
    """The part chips as drawn: the draw list's calls as (method name, arguments), each
    chip's box and state by part, and the last row's top and height (screen pixels)."""

    calls: list[tuple[str, tuple]]
    boxes: dict[str, list[float]]
    states: dict[str, str]
    bottom: float
    height: float


#: The chips' drawing while the parts read and the place do not change: by (found,
#: partial, corner, right edge, font size, padding).
_CHIPS: dict[tuple, _Chips] = {}


def _chips(found: frozenset, partial: frozenset, left: float, y: float, right: float,
           pad: imgui.ImVec2) -> _Chips:
    """One chip per part, in rows that fit between ``left`` and ``right``."""
    x = left
    h = imgui.get_text_line_height() + 2 * pad.y
    calls: list[tuple[str, tuple]] = []
    boxes, states = {}, {}
    for part in PARTS:
        # A part read but too short to match: its ink outlined, with a "?" (its stroke is
        # coloured and its joints placed, so an empty chip would contradict the canvas).
        label = part + " ?" if part in partial else part
        w = imgui.calc_text_size(label).x + 2 * pad.x
        if x > left and x + w > right:  # the next row: no chip cut at the panel's edge
            x, y = left, y + h + pad.y
        corners = (vec2(x, y), vec2(x + w, y + h))
        if part in found:
            calls.append(("add_rect_filled", (*corners, u32(palette.CHIP_INK[part]), 6.0)))
            col = u32((1, 1, 1, 1))
        elif part in partial:
            calls.append(("add_rect", (*corners, u32(palette.CHIP_INK[part]), 6.0, 3.0)))
            col = u32(palette.WARN_TEXT)
        else:
            calls.append(("add_rect", (*corners, u32(palette.TEXT_DIM), 6.0, 1.0)))
            col = u32(palette.TEXT_DIM)
        calls.append(("add_text", (vec2(x + pad.x, y + pad.y), col, label)))
        boxes[part] = [round(x, 1), round(y, 1), round(x + w, 1), round(y + h, 1)]
        states[part] = "found" if part in found else "partial" if part in partial else ""
        x += w + pad.x
    return _Chips(calls, boxes, states, y, h)


def gui(state: AppState, size: tuple[float, float]) -> CanvasFrame:
    """The canvas in a box of ``size`` screen pixels; returns its placement."""
    cw, ch = state.canvas_size
    scale = max(0.05, min(size[0] / cw, size[1] / ch))
    x0, y0 = imgui.get_cursor_screen_pos()
    x0 += (size[0] - cw * scale) / 2
    view = CanvasView((x0, y0), scale, (cw, ch))
    r = view.rect
    dl = imgui.get_window_draw_list()
    dl.add_rect_filled(vec2(r[0], r[1]), vec2(r[2], r[3]), u32(palette.PAPER), 4.0)
    dl.add_rect(vec2(r[0], r[1]), vec2(r[2], r[3]), u32(palette.PAPER_EDGE), 4.0, 1.0)
    imgui.set_cursor_screen_pos(vec2(r[0], r[1]))
    imgui.invisible_button("##canvas", vec2(max(1.0, r[2] - r[0]), max(1.0, r[3] - r[1])))
    active = imgui.is_item_active()
    dl.push_clip_rect(vec2(r[0], r[1]), vec2(r[2], r[3]), True)
    s = state.session
    width = max(1.5, 3.2 * scale * max(cw, ch) / 600)
    if not s.current.strokes and s.open_pts is None:
        # Onion skin: the previous posture, faint, to keep scale and placement.
        prev = s.grid_posture()
        if prev is not None:
            for i, st in enumerate(prev.strokes):
                _PAINTER.draw(dl, st.xy, st.p, view, palette.GHOST, width * 0.8,
                              (prev, prev.version, i, palette.GHOST))
        state.screen.layout["texts"] += _empty_hint(dl, view, s.current_index + 1)
    results = state.current_results(s.current)
    readout = results.readout if results is not None else None
    cur = s.current
    inking = _inking(cur, readout)
    for i, (st, runs) in enumerate(zip(cur.strokes, inking.pieces)):
        for k, (a, b, piece_ink) in enumerate(runs):
            _PAINTER.draw(dl, st.xy[a:b], st.p[a:b], view, piece_ink, width,
                          (cur, cur.version, i, (k, piece_ink)))
    open_pts = s.open_points()
    if len(open_pts):
        _PAINTER.draw(dl, open_pts[:, :2], open_pts[:, 3], view, palette.UNREAD_INK, width)
    if readout is not None:
        misread = not results.understood()
        # A misread figure: the strokes' roles are what matters, joint names would clutter.
        state.screen.layout["joint_labels"] = _reading_overlay(dl, view, readout, cur.strokes,
                                                               joint_names=not misread)
        state.screen.layout["role_labels"] = (
            _role_labels(dl, view, readout, s.current.strokes) if misread else [])
    hover = state.screen.tablet_hover
    if hover is not None:
        c = view.to_screen(np.asarray(hover, float))
        dl.add_circle(vec2(*c), 5.0, u32((0.2, 0.2, 0.2, 0.8)), 16, 1.5)
    dl.pop_clip_rect()
    state.screen.layout["canvas"] = [round(float(v_), 1) for v_ in r]
    state.screen.layout["panels"]["canvas"] = state.screen.layout["canvas"]
    state.screen.layout["stroke_inks"] = inking.report_inks
    state.screen.layout["stroke_piece_inks"] = inking.report_pieces
    return CanvasFrame(view, active)


@dataclass(frozen=True)
class _Inking:
    """How a posture's strokes are inked: per stroke its pieces ``[(start, end, ink)]``
    (:func:`stroke_pieces`), and the inks as the layout reports them (RGB rounded)."""

    pieces: list[list[tuple[int, int, tuple]]]
    report_inks: list[list[float]]
    report_pieces: list[list[list[float]]]


#: The last inking worked out: ((posture, version, readout), inking).
_INKING: list = [None, None]


def _inking(posture: Posture, readout: PostureReadout | None) -> _Inking:
    """The inking of ``posture``'s strokes as ``readout`` read them, worked out once per
    strokes and reading (not every frame: a stroke of both sides is cut at a searched
    point)."""
    last = _INKING[0]
    if last is not None and last[0] is posture and last[1] == posture.version and last[2] is readout:
        return _INKING[1]
    inks = stroke_inks(readout, len(posture.strokes))
    pieces = []
    for i, (st, ink) in enumerate(zip(posture.strokes, inks)):
        parts = readout.parts[i] if readout is not None and i < len(readout.parts) else None
        pieces.append(stroke_pieces(st.xy, parts, ink, readout))
    inking = _Inking(pieces, [[round(c, 3) for c in ink[:3]] for ink in inks],
                     [[[round(c, 3) for c in piece_ink[:3]] for _, _, piece_ink in runs]
                      for runs in pieces])
    _INKING[:] = [(posture, posture.version, readout), inking]
    return inking


def _empty_hint(dl: imgui.ImDrawList, view: CanvasView, posture_no: int) -> list[list]:
    """The hint written on the empty paper, each line centred and wrapped to the paper's
    width; returns the lines' boxes (``layout["texts"]`` rows of the panel "canvas")."""
    r = view.rect
    margin = 0.04 * (r[2] - r[0])
    paragraphs = [f"Draw key posture {posture_no} here",
                  f"a stick figure: {HINT}",
                  "(the figure's right arm and leg in front view are on your left)"]
    y = r[1] + (r[3] - r[1]) * 0.06
    boxes = []
    for i, text in enumerate(paragraphs):
        col = u32((0.25, 0.25, 0.28, 1.0) if i == 0 else (0.42, 0.42, 0.45, 1.0))
        for line in wrap_lines(text, r[2] - r[0] - 2 * margin):
            w = imgui.calc_text_size(line).x
            x = (r[0] + r[2] - w) / 2
            dl.add_text(vec2(x, y), col, line)
            boxes.append(["canvas", line, round(x, 1), round(y, 1), round(x + w, 1),
                          round(y + imgui.get_text_line_height(), 1)])
            y += imgui.get_text_line_height_with_spacing()
    return boxes


@dataclass
class _OverlayPlan:
    """What the reading overlay draws, in screen pixels (worked out once per reading and
    canvas placement: placing the labels is the costly part)."""

    lines: list[tuple[imgui.ImVec2, imgui.ImVec2, int]]
    dots: list[imgui.ImVec2]
    radius: float
    labels: list[tuple[imgui.ImVec2, str]]


#: The last overlay worked out: (readout, origin, scale, font size, joint names), plan.
_OVERLAY: list = [None, None]


def _overlay_plan(view: CanvasView, readout: PostureReadout, strokes: Sequence[Stroke],
                  joint_names: bool) -> _OverlayPlan:
    key = (view.origin, view.scale, imgui.get_font_size(), joint_names)
    if _OVERLAY[0] is not None and _OVERLAY[0][0] is readout and _OVERLAY[0][1:] == key:
        return _OVERLAY[1]
    lp = readout.labelled
    pts = view.to_screen(lp.joints_px)
    present = np.asarray(lp.present, bool)
    lines, segments = [], []
    for k in np.flatnonzero(present):
        a, b = pts[LIMB_FROM[k]], pts[LIMB_TO[k]]
        if np.isfinite(a).all() and np.isfinite(b).all():
            lines.append((vec2(*a), vec2(*b), u32((*_LIMB_INKS[k][:3], 0.55))))
            segments.append(np.array([a, b]))
    rad = max(3.0, 5.0 * view.scale)
    # The joints of matched limbs only, as the guide's chips count them.
    matched = readout.matched_joints
    shown = [i for i, (x, y) in enumerate(pts) if matched[i] and np.isfinite(x) and np.isfinite(y)]
    labels: list[tuple[imgui.ImVec2, str]] = []
    if joint_names and shown:
        # Left and right guessed (not the rule's order): the side joints say so, in the
        # sides' own inks still (Swap L/R flips them).
        guessed = "?" if readout.lr_ambiguous else ""
        texts = [_JOINT_SHORT.get(JOINTS[i], JOINTS[i])
                 + (guessed if JOINTS[i][:2] in ("r_", "l_") else "") for i in shown]
        sizes = np.array([[imgui.calc_text_size(t).x, imgui.get_text_line_height()] for t in texts])
        # Off the limb lines and the strokes: a head circle's name written on the circle
        # is hard to read.
        ink = segments + [view.to_screen(st.xy) for st in strokes]
        corners = place_labels(pts[shown], sizes, rad, _prefers_left(pts, shown), ink)
        labels = [(vec2(float(x), float(y)), t) for (x, y), t in zip(corners, texts)]
    plan = _OverlayPlan(lines, [vec2(*pts[i]) for i in shown], rad, labels)
    _OVERLAY[:] = [(readout, *key), plan]
    return plan


def _reading_overlay(dl: imgui.ImDrawList, view: CanvasView, readout: PostureReadout,
                     strokes: Sequence[Stroke], joint_names: bool) -> list[str]:
    """The figure as read: thin limb lines in their part's colour, and the labelled joints;
    returns the joint labels written."""
    plan = _overlay_plan(view, readout, strokes, joint_names)
    for a, b, col in plan.lines:
        dl.add_line(a, b, col, 2.0)
    col, ring, txt = u32(palette.JOINT), u32((1, 1, 1, 1)), u32(palette.JOINT_TEXT)
    for dot in plan.dots:
        dl.add_circle_filled(dot, plan.radius + 1.5, ring)
        dl.add_circle_filled(dot, plan.radius, col)
    for corner, label in plan.labels:
        dl.add_text(corner, txt, label)
    return [label for _, label in plan.labels]


def _prefers_left(pts: np.ndarray, shown: list[int]) -> np.ndarray:
    """Per shown joint, whether its label belongs left of it: limb joints left of the
    trunk keep their labels outside the figure."""
    trunk_x = pts[:4, 0][np.isfinite(pts[:4, 0])]
    mid_x = float(trunk_x.mean()) if len(trunk_x) else float(np.nanmean(pts[:, 0]))
    return np.array([JOINTS[i].startswith(("r_", "l_")) and pts[i, 0] < mid_x for i in shown])


def place_labels(points: np.ndarray, sizes: np.ndarray, rad: float,
                 prefer_left: np.ndarray, lines: Sequence[np.ndarray] = (),
                 rings: int = 1) -> np.ndarray:
    """Top-left corners of joint labels that do not cover each other, the joints or the
    lines drawn.

    Parameters
    ----------
    points : array, shape (n, 2)
        Joint positions, screen pixels.
    sizes : array, shape (n, 2)
        Each label's width and height, pixels.
    rad : float
        Joint dot radius, pixels.
    prefer_left : array of bool, shape (n,)
        Whether a label's first choice is left of its joint (else right).
    lines : sequence of arrays, each of shape (k, 2)
        Polylines a label keeps off (screen pixels): the figure's limb lines and the
        strokes themselves.
    rings : int
        How far out a label may go: ring k puts the spots k label heights further from
        the point, tried only when no spot of the rings before is free.

    Returns
    -------
    array, shape (n, 2)
        Each label's top-left corner. Labels are placed in order. Each goes to the
        nearest ring with a spot that overlaps no earlier label and no other joint's dot,
        and takes there the first spot (beside, then above or below, then further out)
        that also keeps off the lines, else the first free one; with none free in any
        ring, its first choice. Knees and hands often meet, and their names written over
        each other read as neither; "spine" written over the torso line is hard to read.
    """
    points = np.asarray(points, float)
    ink = _points_along(lines, _INK_STEP_PX)
    placed: list[tuple[float, float, float, float]] = []
    out = np.empty_like(points)
    for i, ((x, y), (w, h)) in enumerate(zip(points, sizes)):
        others = np.delete(points, i, axis=0)
        first = None
        for ring in range(rings):
            spots = _spots(x, y, w, h, rad, rad + 3.0 + ring * h, prefer_left[i])
            first = first or spots[0]
            clear = [spot for spot in spots
                     if not _covers(spot, w, h, placed, others, rad)]
            off_lines = [(sx, sy) for sx, sy in clear
                         if not _inside(ink, (sx, sy, sx + w, sy + h))]
            if clear:
                break
        sx, sy = (off_lines or clear or [first])[0]
        out[i] = sx, sy
        placed.append((sx - 1, sy, sx + w + 1, sy + h))
    return out


def _spots(x: float, y: float, w: float, h: float, rad: float, gap: float,
           prefer_left: bool) -> list[tuple[float, float]]:
    """Where a w x h label of the point (x, y) may go, best first, ``gap`` from it: beside
    (the preferred side first), above, below, then beside lower and higher."""
    sides = (x - gap - w, x + gap) if prefer_left else (x + gap, x - gap - w)
    spots = [(sx, y - rad - 4) for sx in sides]
    spots += [(x - w / 2, y - gap - h), (x - w / 2, y + gap)]
    return spots + [(sx, y + rad) for sx in sides] + [(sx, y - rad - 4 - h) for sx in sides]


#: Spacing of the points along the lines a label is kept off (screen pixels): closer
#: than a letter is high, so no line slips between two points through a label.
_INK_STEP_PX = 4.0


def _points_along(polylines: Sequence[np.ndarray], step: float) -> np.ndarray:
    """Points (m, 2) at most ``step`` apart along each polyline (k, 2), ends included."""
    return np.vstack([np.zeros((0, 2))]
                     + [resample(np.asarray(line, float).reshape(-1, 2), step)
                        for line in polylines])


def _covers(spot: tuple[float, float], w: float, h: float,
            placed: list[tuple[float, float, float, float]], others: np.ndarray,
            rad: float) -> bool:
    """Would a label at ``spot`` cover an earlier label or another joint's dot?"""
    box = (spot[0] - 1, spot[1], spot[0] + w + 1, spot[1] + h)
    if any(_overlap(box, b) for b in placed):
        return True
    grown = (box[0] - rad, box[1] - rad, box[2] + rad, box[3] + rad)
    return _inside(others, grown)


def _inside(pts: np.ndarray, box: tuple[float, float, float, float]) -> bool:
    """Is any of the points (shape (m, 2)) strictly inside the box (x0, y0, x1, y1)?"""
    return bool(len(pts)) and bool(np.any((pts[:, 0] > box[0]) & (pts[:, 0] < box[2])
                                          & (pts[:, 1] > box[1]) & (pts[:, 1] < box[3])))


def _overlap(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def role_label(i: int, parts: list[str]) -> str:
    """What stroke ``i`` (0-based) was read as, for its label: "3: left arm", "1: torso"
    (a stroke that is head and torso is labelled by the torso), "2: head" (the head
    alone), "4: left out"."""
    shown = [p for p in parts if p != "head"] or list(parts)
    return f"{i + 1}: " + (" + ".join(shown) or "left out")


#: A misread drawing's strokes are often close together (letters): their labels may go
#: further from the stroke's middle than a joint's, rather than over each other.
_ROLE_LABEL_RINGS = 4


def _role_labels(dl: imgui.ImDrawList, view: CanvasView, readout: PostureReadout,
                 strokes: list[Stroke]) -> list[list]:
    """Each stroke's role written by its middle (a misread drawing: show what went wrong),
    the labels kept off each other and the strokes as the joints' are; returns them as
    ``[text, x0, y0, x1, y1]`` (screen pixels, backing included)."""
    if not strokes:
        return []
    pad = 3.0  # the white backing around each text
    key = (view.origin, view.scale, imgui.get_font_size(), len(strokes))
    cached = _ROLE_PLAN[0]
    if cached is None or cached[0] is not readout or cached[1:] != key:
        # Placing them is the costly part: once per reading and placement.
        parts = [readout.parts[i] if i < len(readout.parts) else [] for i in range(len(strokes))]
        texts = [role_label(i, p) for i, p in enumerate(parts)]
        h = imgui.get_text_line_height()
        sizes = np.array([[imgui.calc_text_size(t).x + 2 * pad, h + 2] for t in texts])
        screen = [view.to_screen(st.xy) for st in strokes]
        mids = np.array([xy[len(xy) // 2] for xy in screen])
        corners = place_labels(mids, sizes, 3.0, np.zeros(len(strokes), bool), screen,
                               rings=_ROLE_LABEL_RINGS)
        labels = [(text, u32(palette.stroke_ink(p)), float(x), float(y), float(x + w),
                   float(y + bh)) for text, p, (x, y), (w, bh) in zip(texts, parts, corners, sizes)]
        _ROLE_PLAN[:] = [(readout, *key), labels]
    boxes = []
    for text, ink, x0, y0, x1, y1 in _ROLE_PLAN[1]:
        dl.add_rect_filled(vec2(x0, y0), vec2(x1, y1), u32((1, 1, 1, 0.85)), 3.0)
        dl.add_text(vec2(x0 + pad, y0 + 1), ink, text)
        boxes.append([text, round(x0, 1), round(y0, 1), round(x1, 1), round(y1, 1)])
    return boxes


#: The last role labels placed: (readout, origin, scale, font size, strokes), then per
#: stroke (text, ink, x0, y0, x1, y1).
_ROLE_PLAN: list = [None, []]


_CONTROL_LABELS = ("Undo  Ctrl+Z", "Clear  Del", "Next posture  Enter", "Find motion  F")


def controls_fit_one_row(width: float) -> bool:
    """Whether the four buttons fit side by side in ``width`` pixels."""
    pad = imgui.get_style().frame_padding.x * 2 + imgui.get_style().item_spacing.x
    return sum(imgui.calc_text_size(t).x + pad for t in _CONTROL_LABELS) + 40 <= width


#: Messages under the canvas buttons, and the text lines the layout keeps for them.
MESSAGES_SHOWN = 3
MESSAGE_ROWS = 3


def controls(state: AppState) -> None:
    """Undo / Clear / Next posture / Find motion, with their shortcuts, then the messages
    about the current posture's reading."""
    s = state.session
    h = button_height()
    labels = _CONTROL_LABELS
    one_row = controls_fit_one_row(imgui.get_content_region_avail().x)
    if imgui.button(labels[0], vec2(0, h)):
        state.request(Undo())
    imgui.same_line()
    if imgui.button(labels[1], vec2(0, h)):
        state.request(Clear())
    imgui.same_line()
    imgui.begin_disabled(not s.current.strokes)
    if imgui.button(labels[2], vec2(0, h)):
        state.request(NextPosture())
    imgui.end_disabled()
    if one_row:
        imgui.same_line()  # else on its own row: never clipped, whatever the text size
    ready = state.library.retriever is not None and any(p.strokes for p in s.postures)
    imgui.begin_disabled(not ready or state.busy)
    imgui.push_style_color(imgui.Col_.button, imgui.ImVec4(0.18, 0.5, 0.25, 1.0))
    imgui.push_style_color(imgui.Col_.button_hovered, imgui.ImVec4(0.22, 0.6, 0.3, 1.0))
    if imgui.button(labels[3], vec2(-1, h)):
        state.request(Retrieve())
    imgui.pop_style_color(2)
    imgui.end_disabled()
    notes = state.posture_notes(s.current)
    state.screen.layout["messages"] = [n.text for n in notes]
    for n in notes[:MESSAGES_SHOWN]:
        flow = TextFlow(state.screen.layout["texts"], "left")
        if n.warning:
            flow.add(f"! {n.text}", palette.WARN_TEXT)
        else:
            flow.add(n.text, palette.TEXT_DIM)
