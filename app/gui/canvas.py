"""The drawing canvas: the stroke guide, the strokes (width following pen pressure), the
labelled joints of a complete posture, and undo / clear / next buttons.

The canvas has a fixed logical size in pixels (``[gui] canvas_size``, or a replayed log's);
it is shown scaled to fit its panel. Strokes are kept in logical pixels, so the labels do
not depend on the window size. Mouse input is converted to logical pixels and handed to
the :class:`~sketchmo.app.tablet.device.TabletInput` with the pen's events (one input path).
"""
from __future__ import annotations

from typing import Any

import numpy as np
from imgui_bundle import imgui

from sketchmo.core.model.body import JOINTS, STROKES

from sketchmo.app.gui import style
from sketchmo.app.gui.style import u32, vec2

#: Pressure → width levels: a stroke is drawn as a few polylines, one per run of samples
#: at the same level (a handful of draw calls instead of one per segment).
_WIDTH_LEVELS = 6

_JOINT_SHORT = {"head": "head", "neck": "neck", "spine": "spine", "pelvis": "pelvis",
                "r_elbow": "R elbow", "r_hand": "R hand", "l_elbow": "L elbow",
                "l_hand": "L hand", "r_knee": "R knee", "r_foot": "R foot",
                "l_knee": "L knee", "l_foot": "L foot"}


class CanvasView:
    """Where the canvas is on screen this frame (logical px ↔ screen px)."""

    def __init__(self, origin: tuple[float, float], scale: float, size: tuple[float, float]):
        self.origin = np.array(origin, float)
        self.scale = float(scale)
        self.size = size

    def to_screen(self, xy: np.ndarray) -> np.ndarray:
        return self.origin + np.asarray(xy, float) * self.scale

    def to_canvas(self, x: float, y: float) -> tuple[float, float]:
        return ((x - self.origin[0]) / self.scale, (y - self.origin[1]) / self.scale)

    @property
    def rect(self) -> tuple[float, float, float, float]:
        x0, y0 = self.origin
        return (x0, y0, x0 + self.size[0] * self.scale, y0 + self.size[1] * self.scale)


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


def _screen_runs(xy: np.ndarray, p: np.ndarray, view: CanvasView, width: float
                 ) -> list[tuple[list, float]]:
    return [([imgui.ImVec2(float(x), float(y)) for x, y in view.to_screen(q)], t)
            for q, t in stroke_runs(xy, p, width)]


class StrokePainter:
    """Draws strokes with a cache of their screen-space polylines (finished strokes do
    not change, so their ImVec2 lists are built once per canvas placement)."""

    def __init__(self) -> None:
        self._cache: dict[tuple, list[tuple[list, float]]] = {}

    def _runs(self, key: tuple, xy: np.ndarray, p: np.ndarray, view: CanvasView, width: float
              ) -> list[tuple[list, float]]:
        runs = self._cache.get(key)
        if runs is None:
            runs = _screen_runs(xy, p, view, width)
            if len(self._cache) > 400:
                self._cache.clear()
            self._cache[key] = runs
        return runs

    def draw(self, dl: Any, xy: np.ndarray, p: np.ndarray, view: CanvasView, color: tuple,
             width: float, cache_key: Any = None) -> None:
        if cache_key is not None:
            key = (cache_key, tuple(view.origin), view.scale, width)
            runs = self._runs(key, xy, p, view, width)
        else:
            runs = _screen_runs(xy, p, view, width)
        col = u32(color)
        for pts, thick in runs:
            dl.add_polyline(pts, col, thick, 0)


def stroke_color(i: int) -> tuple:
    return style.STROKE_INK[i] if i < len(style.STROKE_INK) else style.EXTRA_INK


def guide(app: Any) -> None:
    """The drawing rule, the next stroke highlighted: 1 torso → 2 right arm → …"""
    s = app.state.session
    nxt = s.next_stroke
    dl = imgui.get_window_draw_list()
    posture_no = s.current_index + 1
    n_drawn = len(s.drawn_postures())
    label = f"Key posture {posture_no}" + (f" of {max(n_drawn, posture_no)}" if n_drawn > 1 else "")
    imgui.text(label)
    imgui.same_line()
    if nxt < len(STROKES):
        imgui.text_colored(imgui.ImVec4(*style.TEXT_DIM), f"draw stroke {nxt + 1}: {STROKES[nxt]}")
    else:
        imgui.text_colored(imgui.ImVec4(0.45, 0.85, 0.5, 1.0),
                           "complete - Enter: next posture, F: find the motion")
    # Chips.
    pad = imgui.get_style().frame_padding
    x, y = imgui.get_cursor_screen_pos()
    h = imgui.get_text_line_height() + 2 * pad.y
    arrow = h * 0.45
    for i, name in enumerate(STROKES):
        text = f"{i + 1} {name}"
        w = imgui.calc_text_size(text).x + 2 * pad.x
        done, is_next = i < nxt, i == nxt
        ink = stroke_color(i)
        if is_next:
            dl.add_rect_filled(vec2(x, y), vec2(x + w, y + h), u32(style.ACCENT), 6.0)
            col = u32((0.08, 0.08, 0.08, 1.0))
        elif done:
            dl.add_rect_filled(vec2(x, y), vec2(x + w, y + h), u32((*ink[:3], 0.9)), 6.0)
            col = u32((1, 1, 1, 1))
        else:
            dl.add_rect(vec2(x, y), vec2(x + w, y + h), u32(style.TEXT_DIM), 6.0, 1.0)
            col = u32(style.TEXT_DIM)
        dl.add_text(vec2(x + pad.x, y + pad.y), col, text)
        x += w
        if i < len(STROKES) - 1:
            cx, cy = x + arrow * 0.9, y + h / 2
            dl.add_triangle_filled(vec2(cx - arrow * 0.35, cy - arrow * 0.45),
                                   vec2(cx - arrow * 0.35, cy + arrow * 0.45),
                                   vec2(cx + arrow * 0.45, cy), u32(style.TEXT_DIM))
            x += arrow * 1.8
    imgui.dummy(vec2(1, h + pad.y))


def gui(app: Any, size: tuple[float, float]) -> CanvasView:
    """The canvas in a box of ``size`` screen pixels; returns its placement (for mouse
    input, which the run loop feeds to the tablet layer)."""
    state = app.state
    cw, ch = state.canvas_size
    scale = max(0.05, min(size[0] / cw, size[1] / ch))
    x0, y0 = imgui.get_cursor_screen_pos()
    x0 += (size[0] - cw * scale) / 2
    view = CanvasView((x0, y0), scale, (cw, ch))
    r = view.rect
    dl = imgui.get_window_draw_list()
    dl.add_rect_filled(vec2(r[0], r[1]), vec2(r[2], r[3]), u32(style.PAPER), 4.0)
    dl.add_rect(vec2(r[0], r[1]), vec2(r[2], r[3]), u32(style.PAPER_EDGE), 4.0, 1.0)
    imgui.set_cursor_screen_pos(vec2(r[0], r[1]))
    imgui.invisible_button("##canvas", vec2(max(1.0, r[2] - r[0]), max(1.0, r[3] - r[1])))
    app.canvas_active = imgui.is_item_active()
    app.canvas_hovered = imgui.is_item_hovered()
    dl.push_clip_rect(vec2(r[0], r[1]), vec2(r[2], r[3]), True)
    s = state.session
    width = max(1.5, 3.2 * scale * max(cw, ch) / 600)
    painter: StrokePainter = app.painter
    if not s.current.strokes and s.open_stroke is None:
        # Onion skin: the previous posture, faint, to keep scale and placement.
        prev = state.grid_posture()
        if prev is not None:
            for st in prev.strokes:
                painter.draw(dl, st.xy, st.p, view, style.GHOST, width * 0.8, ("ghost", id(st)))
        _empty_hint(dl, view, s.current_index + 1)
    for i, st in enumerate(s.current.strokes):
        painter.draw(dl, st.xy, st.p, view, stroke_color(i), width, id(st))
    open_pts = s.open_points()
    if len(open_pts):
        painter.draw(dl, open_pts[:, :2], open_pts[:, 3], view, stroke_color(len(s.current.strokes)),
                     width)
    v = state.views.get(s.current)
    if v is not None and v.labelled is not None and v.version == s.current.version:
        _joints(dl, view, v.labelled)
    hover = app.tablet_hover
    if hover is not None:
        c = view.to_screen(np.asarray(hover, float))
        dl.add_circle(vec2(*c), 5.0, u32((0.2, 0.2, 0.2, 0.8)), 16, 1.5)
    dl.pop_clip_rect()
    app.layout["canvas"] = [round(float(v_), 1) for v_ in r]
    return view


def _empty_hint(dl: Any, view: CanvasView, posture_no: int) -> None:
    r = view.rect
    lines = [f"Draw key posture {posture_no} here",
             "5 strokes: torso (head down to pelvis), then right arm,",
             "left arm, right leg, left leg (the figure's right)"]
    y = r[1] + (r[3] - r[1]) * 0.06
    for i, text in enumerate(lines):
        w = imgui.calc_text_size(text).x
        col = u32((0.25, 0.25, 0.28, 1.0) if i == 0 else (0.42, 0.42, 0.45, 1.0))
        dl.add_text(vec2((r[0] + r[2] - w) / 2, y), col, text)
        y += imgui.get_text_line_height_with_spacing()


def _joints(dl: Any, view: CanvasView, lp: Any) -> None:
    pts = view.to_screen(lp.joints_px)
    rad = max(3.0, 5.0 * view.scale)
    col, ring = u32(style.JOINT), u32((1, 1, 1, 1))
    txt = u32((0.05, 0.35, 0.12, 1.0))
    for name, (x, y) in zip(JOINTS, pts):
        if not (np.isfinite(x) and np.isfinite(y)):
            continue
        dl.add_circle_filled(vec2(x, y), rad + 1.5, ring)
        dl.add_circle_filled(vec2(x, y), rad, col)
        label = _JOINT_SHORT.get(name, name)
        # The figure's right is drawn on the viewer's left (front view): labels go outside.
        dx = -(rad + 3 + imgui.calc_text_size(label).x) if name.startswith("r_") else rad + 3
        dl.add_text(vec2(x + dx, y - rad - 4), txt, label)


_CONTROL_LABELS = ("Undo  Ctrl+Z", "Clear  Del", "Next posture  Enter", "Find motion  F")


def controls_fit_one_row(width: float) -> bool:
    """Whether the four buttons fit side by side in ``width`` pixels."""
    pad = imgui.get_style().frame_padding.x * 2 + imgui.get_style().item_spacing.x
    return sum(imgui.calc_text_size(t).x + pad for t in _CONTROL_LABELS) + 40 <= width


def controls(app: Any) -> None:
    """Undo / Clear / Next posture / Find motion, with their shortcuts."""
    state = app.state
    s = state.session
    h = style.button_height()
    labels = _CONTROL_LABELS
    one_row = controls_fit_one_row(imgui.get_content_region_avail().x)
    if imgui.button(labels[0], vec2(0, h)):
        state.action("undo")
    imgui.same_line()
    if imgui.button(labels[1], vec2(0, h)):
        state.action("clear")
    imgui.same_line()
    imgui.begin_disabled(not s.current.strokes)
    if imgui.button(labels[2], vec2(0, h)):
        state.action("next_posture")
    imgui.end_disabled()
    if one_row:
        imgui.same_line()  # else on its own row: never clipped, whatever the text size
    ready = state.retriever is not None and any(p.strokes for p in s.postures)
    imgui.begin_disabled(not ready or state.busy)
    imgui.push_style_color(imgui.Col_.button, imgui.ImVec4(0.18, 0.5, 0.25, 1.0))
    imgui.push_style_color(imgui.Col_.button_hovered, imgui.ImVec4(0.22, 0.6, 0.3, 1.0))
    if imgui.button(labels[3], vec2(-1, h)):
        state.action("retrieve")
    imgui.pop_style_color(2)
    imgui.end_disabled()
    v = state.views.get(s.current)
    if v is not None and v.labelled is not None and v.labelled.warnings:
        for w in v.labelled.warnings[:2]:
            imgui.text_colored(imgui.ImVec4(1.0, 0.75, 0.35, 1.0), f"! {w}")
