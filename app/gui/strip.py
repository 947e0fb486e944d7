"""The key-posture strip: every posture as a thumbnail of its strokes (coloured as read),
click one to edit it, + for a new one; under the thumbnails one row of buttons acts on the
posture being edited: ◀ ▶ to reorder, Delete, Redraw, Swap L/R to exchange the reading's
left and right."""
from __future__ import annotations

import numpy as np
from imgui_bundle import imgui

from sketchmo.app.gui import palette
from sketchmo.app.gui.canvas import stroke_inks, stroke_pieces
from sketchmo.app.gui.intents import (Clear, DeletePosture, MovePosture, NextPosture,
                                      SelectPosture, SwapSides)
from sketchmo.app.gui.posture_search import PostureResults
from sketchmo.app.gui.screen import CanvasView
from sketchmo.app.gui.session import Posture
from sketchmo.app.gui.state import AppState
from sketchmo.app.gui.style import TextFlow, button_height, u32, vec2, vec4

#: Most thumbnail faces and stroke bounds kept.
_MAX_LINES = 300
#: Strokes longer than this are thinned for the small thumbnail.
_THUMB_POINTS = 80
#: Thumbnail width / height: a standing figure is taller than wide.
_THUMB_ASPECT = 0.85


def gui(state: AppState, height: float) -> None:
    s = state.session
    heading_top = imgui.get_cursor_pos_y()
    flow = TextFlow(state.screen.layout["texts"], "strip" if "strip" in state.screen.layout.get(
        "panels", {}) else "left")
    flow.add("Key postures")
    flow.add("click one to edit it; the motion passes through them in this order",
             palette.TEXT_DIM)
    # A heading wrapped to two lines takes its room from the thumbnails.
    height -= imgui.get_cursor_pos_y() - heading_top - imgui.get_text_line_height_with_spacing()
    bh = button_height()
    sp = imgui.get_style()
    # One row of buttons for the posture being edited, under the thumbnails: buttons under
    # every thumbnail left them a third of the height (a 55 px figure on the kiosk).
    child_h = (height - imgui.get_text_line_height_with_spacing() - 4
               - (bh + sp.item_spacing.y))
    thumb = max(48.0, child_h - 2 * sp.window_padding.y - sp.scrollbar_size - 4)
    imgui.begin_child("##strip", vec2(0, child_h), imgui.ChildFlags_.borders,
                      imgui.WindowFlags_.horizontal_scrollbar)
    # The strip's own memory (imgui's per-window storage): which slot it last scrolled to.
    storage, scrolled_key = imgui.get_state_storage(), imgui.get_id("scrolled_to")
    for i, p in enumerate(list(s.postures)):
        imgui.push_id(i)
        _thumbnail(state, i, p, thumb)
        if p is s.current and storage.get_int(scrolled_key, -1) != i:
            imgui.set_scroll_here_x(0.5)  # keep the posture being drawn in view
            storage.set_int(scrolled_key, i)
        imgui.pop_id()
        imgui.same_line(0, 8)
    if s.postures[-1].strokes:
        if imgui.button("+ New\nposture", vec2(imgui.calc_text_size("posture").x + 24, thumb)):
            state.request(NextPosture())
    imgui.end_child()
    _posture_buttons(state, bh)


def _posture_buttons(state: AppState, bh: float) -> None:
    """◀ ▶ Delete Redraw Swap L/R, acting on the posture being edited."""
    s = state.session
    i, p, n = s.current_index, s.current, len(s.postures)
    size = vec2(0, bh)
    imgui.begin_disabled(i == 0)
    if imgui.arrow_button("##left", imgui.Dir.left):
        state.request(MovePosture(i, i - 1))
    imgui.end_disabled()
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip("move this posture earlier in the motion")
    imgui.same_line()
    imgui.begin_disabled(i >= n - 1)
    if imgui.arrow_button("##right", imgui.Dir.right):
        state.request(MovePosture(i, i + 1))
    imgui.end_disabled()
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip("move this posture later in the motion")
    imgui.same_line()
    imgui.begin_disabled(not p.strokes and n == 1)
    if imgui.button("Delete", size):
        state.request(DeletePosture(i))
    imgui.end_disabled()
    imgui.same_line()
    imgui.begin_disabled(not p.strokes)
    if imgui.button("Redraw", size):
        state.request(Clear())
    imgui.end_disabled()
    imgui.same_line()
    imgui.begin_disabled(not p.strokes)
    if p.swapped:
        imgui.push_style_color(imgui.Col_.button, vec4((*palette.ACCENT[:3], 0.55)))
    if imgui.button("Swap L/R", size):
        state.request(SwapSides(i))
    if p.swapped:
        imgui.pop_style_color()
    if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
        imgui.set_tooltip("exchange the figure's left and right in this posture's reading "
                          "(if it was read the wrong way round)")
    rmin, rmax = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    state.screen.layout["swap_button"] = [round(rmin.x, 1), round(rmin.y, 1), round(rmax.x, 1),
                                          round(rmax.y, 1)]
    imgui.end_disabled()
    imgui.same_line()
    imgui.text_colored(vec4(palette.TEXT_DIM), f"posture {i + 1}")


#: A thumbnail's drawing while its posture, its reading and its place do not change: by
#: (posture, version, picks, swap, number, current, x, y, size), the reading it was made
#: with and the draw list's calls as (method name, arguments).
_FACES: dict[tuple, tuple[object, list[tuple[str, tuple]]]] = {}


def _thumbnail(state: AppState, i: int, p: Posture, size: float) -> None:
    s = state.session
    current = p is s.current
    x, y = imgui.get_cursor_screen_pos()
    w = max(size * _THUMB_ASPECT, imgui.calc_text_size("not understood").x + 10)
    if imgui.invisible_button("##thumb", vec2(w, size)) and not current:
        state.request(SelectPosture(i))
    dl = imgui.get_window_draw_list()
    results = state.current_results(p)
    drawing = current and bool(s.open_pts)
    readout = results.readout if results is not None else None
    key = (p, p.version, tuple(p.selected or ()), p.swapped, i, current, x, y, size)
    cached = None if drawing else _FACES.get(key)
    if cached is not None and cached[0] is readout:
        face = cached[1]
    else:
        face = _thumbnail_face(state, i, p, results, current, drawing, x, y, w, size)
        if not drawing:
            if len(_FACES) > _MAX_LINES:
                _FACES.clear()
            _FACES[key] = (readout, face)
    for method, args in face:
        getattr(dl, method)(*args)


#: Paper left around a thumbnail's drawing (screen pixels, each side).
_THUMB_MARGIN = 6.0


def fitted_view(lo: np.ndarray, hi: np.ndarray, box: tuple[float, float, float, float],
                canvas_size: tuple[float, float]) -> CanvasView:
    """The view that shows the canvas rectangle ``lo``..``hi`` (canvas pixels, shape (2,)
    each) whole and centred in the screen box (x0, y0, x1, y1), a margin inside it: a wide
    drawing (written words, a figure lying down) fits by its width."""
    x0, y0, x1, y1 = box
    span_x, span_y = np.maximum(np.asarray(hi, float) - lo, 1.0)
    scale = min((x1 - x0 - 2 * _THUMB_MARGIN) / span_x, (y1 - y0 - 2 * _THUMB_MARGIN) / span_y)
    cx, cy = (np.asarray(lo, float) + hi) / 2
    return CanvasView(((x0 + x1) / 2 - cx * scale, (y0 + y1) / 2 - cy * scale), scale,
                      canvas_size)


def _thumbnail_face(state: AppState, i: int, p: Posture, results: PostureResults | None,
                    current: bool, drawing: bool, x: float, y: float, w: float, size: float
                    ) -> list[tuple[str, tuple]]:
    """The draw calls of one thumbnail: paper, strokes in their inks, border, number and
    status."""
    s = state.session
    calls: list[tuple[str, tuple]] = [("add_rect_filled", (vec2(x, y), vec2(x + w, y + size),
                                                           u32(palette.PAPER), 4.0))]
    readout = results.readout if results is not None else None
    pts = [st.xy for st in p.strokes]
    inks = stroke_inks(readout, len(pts))
    if drawing:
        pts.append(s.open_points()[:, :2])
        inks.append(palette.UNREAD_INK)
    if pts:
        lo, hi = _bounds(pts) if drawing else _finished_bounds(p)
        view = fitted_view(lo, hi, (x, y, x + w, y + size), state.canvas_size)
        for k, (xy, ink) in enumerate(zip(pts, inks)):
            parts = readout.parts[k] if readout is not None and k < len(readout.parts) else None
            runs = (stroke_pieces(xy, parts, ink, readout) if k < len(p.strokes)
                    else [(0, len(xy), ink)])
            for a, b, piece_ink in runs:
                calls.append(("add_polyline", (_thumbnail_line(view, xy[a:b]), u32(piece_ink),
                                               2.0, 0)))
    border = palette.ACCENT if current else palette.PAPER_EDGE
    calls.append(("add_rect", (vec2(x, y), vec2(x + w, y + size), u32(border), 4.0,
                               3.0 if current else 1.0)))
    label = f"{i + 1}"
    calls.append(("add_rect_filled", (vec2(x + 2, y + 2),
                                      vec2(x + 8 + imgui.calc_text_size(label).x,
                                           y + 4 + imgui.get_text_line_height()),
                                      u32(border if current else (0.3, 0.3, 0.3, 1)), 3.0)))
    calls.append(("add_text", (vec2(x + 5, y + 3),
                               u32((0.05, 0.05, 0.05, 1) if current else (1, 1, 1, 1)), label)))
    n = len(p.strokes)
    if results is not None and not results.understood():
        status = "not understood"
    elif readout is not None and readout.complete:
        status = "complete"
    else:
        status = f"{n} stroke{'s' if n != 1 else ''}"
    if p.swapped:
        status += ", L/R swapped"
    if p.selected:
        status += f", {len(p.selected)} picked"
    # Bottom right, one line per item when they do not fit on one.
    lines = [status] if imgui.calc_text_size(status).x <= w - 10 else status.split(", ")
    ty = y + size - 3
    for text in reversed(lines):
        ty -= imgui.get_text_line_height()
        calls.append(("add_text", (vec2(x + w - imgui.calc_text_size(text).x - 5, ty),
                                   u32((0.3, 0.3, 0.3, 1)), text)))
    return calls


#: The bounds of each posture's finished strokes, by (posture, version).
_BOUNDS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


def _bounds(pts: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Lowest and highest x, y of the strokes ``pts`` (each (n, 2)): two arrays (2,)."""
    allp = np.concatenate(pts)
    return allp.min(0), allp.max(0)


def _finished_bounds(p: Posture) -> tuple[np.ndarray, np.ndarray]:
    """:func:`_bounds` of ``p``'s strokes, worked out once per version (not every frame)."""
    key = (p, p.version)
    found = _BOUNDS.get(key)
    if found is None:
        if len(_BOUNDS) > _MAX_LINES:
            _BOUNDS.clear()
        found = _BOUNDS[key] = _bounds([st.xy for st in p.strokes])
    return found


def _thumbnail_line(view: CanvasView, xy: np.ndarray) -> list[imgui.ImVec2]:
    """Stroke points ``xy`` (n, 2) as a screen polyline, thinned for the small thumbnail."""
    step = max(1, len(xy) // (_THUMB_POINTS // 2)) if len(xy) > _THUMB_POINTS else 1
    return [imgui.ImVec2(float(a), float(b)) for a, b in view.to_screen(xy[::step])]
