"""The key-posture strip: every posture as a thumbnail of its strokes (coloured as read);
click to edit it, Redraw to draw it again, Swap L/R to exchange the reading's left and
right, ◀ ▶ to reorder, Delete to remove, + for a new one."""
from __future__ import annotations

from typing import Any

import numpy as np
from imgui_bundle import imgui

from sketchmo.app.gui import palette
from sketchmo.app.gui.canvas import stroke_inks
from sketchmo.app.gui.state import AppState, CanvasView
from sketchmo.app.gui.style import button_height, u32, vec2, vec4

#: Screen polylines of finished strokes, while the strip does not move (a cache).
_LINES: dict[tuple, list] = {}
_MAX_LINES = 300
#: Strokes longer than this are thinned for the small thumbnail.
_THUMB_POINTS = 80


def gui(state: AppState, height: float) -> None:
    s = state.session
    imgui.text("Key postures")
    imgui.same_line()
    imgui.text_colored(vec4(palette.TEXT_DIM),
                       "click one to edit it; the motion passes through them in this order")
    bh = button_height()
    child_h = height - imgui.get_text_line_height_with_spacing() - 4
    sp = imgui.get_style()
    # Two rows of small buttons under each thumbnail (a narrow posture: more fit the strip).
    thumb = max(48.0, child_h - 2 * (bh * 0.9 + sp.item_spacing.y) - 2 * sp.window_padding.y
                - sp.scrollbar_size - 4)
    imgui.begin_child("##strip", vec2(0, child_h), imgui.ChildFlags_.borders,
                      imgui.WindowFlags_.horizontal_scrollbar)
    n = len(s.postures)
    swaps = []
    # The strip's own memory (imgui's per-window storage): which slot it last scrolled to.
    storage, scrolled_key = imgui.get_state_storage(), imgui.get_id("scrolled_to")
    for i, p in enumerate(list(s.postures)):
        imgui.push_id(i)
        imgui.begin_group()
        _thumbnail(state, i, p, thumb)
        if p is s.current and storage.get_int(scrolled_key, -1) != i:
            imgui.set_scroll_here_x(0.5)  # keep the posture being drawn in view
            storage.set_int(scrolled_key, i)
        small = vec2(0, bh * 0.9)
        imgui.begin_disabled(i == 0)
        if imgui.arrow_button("##left", imgui.Dir.left):
            state.request("move_posture", **{"from": i, "to": i - 1})
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(i >= n - 1)
        if imgui.arrow_button("##right", imgui.Dir.right):
            state.request("move_posture", **{"from": i, "to": i + 1})
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(not p.strokes and n == 1)
        if imgui.button("Delete", small):
            state.request("delete_posture", index=i)
        imgui.end_disabled()
        imgui.begin_disabled(not p.strokes)
        if imgui.button("Redraw", small):
            state.request("select_posture", index=i)
            state.request("clear")
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(not p.strokes)
        if p.swapped:
            imgui.push_style_color(imgui.Col_.button, vec4((*palette.ACCENT[:3], 0.55)))
        if imgui.button("Swap L/R", small):
            state.request("swap_sides", posture=i)
        if p.swapped:
            imgui.pop_style_color()
        if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
            imgui.set_tooltip("exchange the figure's left and right in this posture's reading "
                              "(if it was read the wrong way round)")
        rmin, rmax = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        swaps.append([round(rmin.x, 1), round(rmin.y, 1), round(rmax.x, 1), round(rmax.y, 1)])
        imgui.end_disabled()
        imgui.end_group()
        imgui.pop_id()
        imgui.same_line(0, 8)
    state.screen.layout["swap_buttons"] = swaps
    if s.postures[-1].strokes:
        if imgui.button("+ New\nposture", vec2(imgui.calc_text_size("posture").x + 24, thumb)):
            state.request("next_posture")
    imgui.end_child()


def _thumbnail(state: AppState, i: int, p: Any, size: float) -> None:
    s = state.session
    current = p is s.current
    x, y = imgui.get_cursor_screen_pos()
    pad = imgui.get_style().frame_padding.x * 2 + imgui.get_style().item_spacing.x
    w = max(size, imgui.calc_text_size("RedrawSwap L/R").x + 2 * pad)
    if imgui.invisible_button("##thumb", vec2(w, size)) and not current:
        state.request("select_posture", index=i)
    dl = imgui.get_window_draw_list()
    dl.add_rect_filled(vec2(x, y), vec2(x + w, y + size), u32(palette.PAPER), 4.0)
    results = state.current_results(p)
    reading = results.reading if results is not None else None
    pts = [st.xy for st in p.strokes]
    inks = stroke_inks(reading, len(pts))
    if current and s.open_pts:
        pts.append(s.open_points()[:, :2])
        inks.append(palette.UNREAD_INK)
    if pts:
        allp = np.concatenate(pts)
        lo, hi = allp.min(0), allp.max(0)
        span = max(float((hi - lo).max()), 1.0)
        scale = (size - 12) / span
        center = (lo + hi) / 2
        view = CanvasView((x + w / 2 - center[0] * scale, y + size / 2 - center[1] * scale), scale,
                          state.canvas_size)
        if len(_LINES) > _MAX_LINES:
            _LINES.clear()
        for xy, ink in zip(pts, inks):
            key = (id(xy), len(xy), round(x, 1), round(y, 1), round(scale, 4))
            line = _LINES.get(key)
            if line is None:
                step = max(1, len(xy) // (_THUMB_POINTS // 2)) if len(xy) > _THUMB_POINTS else 1
                line = _LINES[key] = [imgui.ImVec2(float(a), float(b))
                                      for a, b in view.to_screen(xy[::step])]
            dl.add_polyline(line, u32(ink), 2.0, 0)
    border = palette.ACCENT if current else palette.PAPER_EDGE
    dl.add_rect(vec2(x, y), vec2(x + w, y + size), u32(border), 4.0, 3.0 if current else 1.0)
    label = f"{i + 1}"
    dl.add_rect_filled(vec2(x + 2, y + 2), vec2(x + 8 + imgui.calc_text_size(label).x, y + 4 +
                       imgui.get_text_line_height()), u32(border if current else (0.3, 0.3, 0.3, 1)), 3.0)
    dl.add_text(vec2(x + 5, y + 3), u32((0.05, 0.05, 0.05, 1) if current else (1, 1, 1, 1)), label)
    n = len(p.strokes)
    if results is not None and not results.understood(state.settings.understood_min_score):
        status = "not understood"
    elif reading is not None and reading.complete:
        status = "complete"
    else:
        status = f"{n} stroke{'s' if n != 1 else ''}"
    if p.swapped:
        status += ", L/R swapped"
    if p.selected:
        status += f", {len(p.selected)} picked"
    tw = imgui.calc_text_size(status).x
    dl.add_text(vec2(x + w - tw - 5, y + size - imgui.get_text_line_height() - 3),
                u32((0.3, 0.3, 0.3, 1)), status)
