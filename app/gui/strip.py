"""The key-posture strip: every posture as a thumbnail of its strokes; click to edit it,
Redraw to draw it again, ◀ ▶ to reorder, Delete to remove, + for a new one."""
from __future__ import annotations

from typing import Any

import numpy as np
from imgui_bundle import imgui

from sketchmo.app.gui import style
from sketchmo.app.gui.canvas import CanvasView, stroke_color
from sketchmo.app.gui.session import N_STROKES
from sketchmo.app.gui.style import u32, vec2


def gui(app: Any, height: float) -> None:
    state = app.state
    s = state.session
    imgui.text("Key postures")
    imgui.same_line()
    imgui.text_colored(imgui.ImVec4(*style.TEXT_DIM),
                       "click one to edit it; the motion passes through them in this order")
    bh = style.button_height()
    child_h = height - imgui.get_text_line_height_with_spacing() - 4
    sp = imgui.get_style()
    thumb = max(48.0, child_h - bh * 0.9 - sp.item_spacing.y - 2 * sp.window_padding.y
                - sp.scrollbar_size - 4)
    imgui.begin_child("##strip", vec2(0, child_h), imgui.ChildFlags_.borders,
                      imgui.WindowFlags_.horizontal_scrollbar)
    n = len(s.postures)
    for i, p in enumerate(list(s.postures)):
        imgui.push_id(i)
        imgui.begin_group()
        _thumbnail(app, i, p, thumb)
        if p is s.current and app.strip_scrolled_to is not p:
            imgui.set_scroll_here_x(0.5)  # keep the posture being drawn in view
            app.strip_scrolled_to = p
        small = vec2(0, bh * 0.9)
        imgui.begin_disabled(i == 0)
        if imgui.arrow_button("##left", imgui.Dir.left):
            state.action("move_posture", **{"from": i, "to": i - 1})
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(i >= n - 1)
        if imgui.arrow_button("##right", imgui.Dir.right):
            state.action("move_posture", **{"from": i, "to": i + 1})
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(not p.strokes)
        if imgui.button("Redraw", small):
            state.action("select_posture", index=i)
            state.action("clear")
        imgui.end_disabled()
        imgui.same_line()
        imgui.begin_disabled(not p.strokes and n == 1)
        if imgui.button("Delete", small):
            state.action("delete_posture", index=i)
        imgui.end_disabled()
        imgui.end_group()
        imgui.pop_id()
        imgui.same_line(0, 8)
    if s.postures[-1].strokes:
        if imgui.button("+ New\nposture", vec2(imgui.calc_text_size("posture").x + 24, thumb)):
            state.action("next_posture")
    imgui.end_child()


def _thumbnail(app: Any, i: int, p: Any, size: float) -> None:
    state = app.state
    s = state.session
    current = p is s.current
    x, y = imgui.get_cursor_screen_pos()
    w = max(size, imgui.calc_text_size("Redraw Delete").x + 2 * imgui.get_frame_height() + 24)
    clicked = imgui.invisible_button("##thumb", vec2(w, size))
    if clicked and not current:
        state.action("select_posture", index=i)
    dl = imgui.get_window_draw_list()
    dl.add_rect_filled(vec2(x, y), vec2(x + w, y + size), u32(style.PAPER), 4.0)
    cw, ch = state.canvas_size
    pts = [st.xy for st in p.strokes]
    if current and s.open_stroke:
        pts.append(s.open_points()[:, :2])
    if pts:
        allp = np.concatenate(pts)
        lo, hi = allp.min(0), allp.max(0)
        span = max(float((hi - lo).max()), 1.0)
        scale = (size - 12) / span
        center = (lo + hi) / 2
        view = CanvasView((x + w / 2 - center[0] * scale, y + size / 2 - center[1] * scale), scale,
                          (cw, ch))
        cache = app.strip_cache
        if len(cache) > 300:
            cache.clear()
        for k, xy in enumerate(pts):
            # Finished strokes keep their screen polyline while the strip does not move.
            key = (id(xy), len(xy), round(x, 1), round(y, 1), round(scale, 4))
            line = cache.get(key)
            if line is None:
                scr = view.to_screen(xy[:: max(1, len(xy) // 40)] if len(xy) > 80 else xy)
                line = cache[key] = [imgui.ImVec2(float(a), float(b)) for a, b in scr]
            dl.add_polyline(line, u32(stroke_color(k)), 2.0, 0)
    border = style.ACCENT if current else style.PAPER_EDGE
    dl.add_rect(vec2(x, y), vec2(x + w, y + size), u32(border), 4.0, 3.0 if current else 1.0)
    n = len(p.strokes)
    label = f"{i + 1}"
    dl.add_rect_filled(vec2(x + 2, y + 2), vec2(x + 8 + imgui.calc_text_size(label).x, y + 4 +
                       imgui.get_text_line_height()), u32(border if current else (0.3, 0.3, 0.3, 1)), 3.0)
    dl.add_text(vec2(x + 5, y + 3), u32((0.05, 0.05, 0.05, 1) if current else (1, 1, 1, 1)), label)
    status = f"{n}/{N_STROKES}" if n < N_STROKES else "done"
    if p.selected:
        status += f"  {len(p.selected)} picked"
    tw = imgui.calc_text_size(status).x
    dl.add_text(vec2(x + w - tw - 5, y + size - imgui.get_text_line_height() - 3),
                u32((0.3, 0.3, 0.3, 1)), status)
