"""The status bar (input device, timings of the last search, frame rate, session log)
and the banner (errors, warnings, notes across the top of the window)."""
from __future__ import annotations

from typing import Any

from imgui_bundle import imgui

from sketchmo.app.gui import style
from sketchmo.app.gui.style import u32, vec2


def gui(app: Any) -> None:
    state = app.state
    dim = imgui.ImVec4(*style.TEXT_DIM)
    device = app.device_name
    imgui.text(f"Input: {device}")
    if app.device_message and app.device_message != f"tablet: {device}":
        imgui.same_line()
        imgui.text_colored(dim, f"({app.device_message[:70]})")
    t = state.timings
    imgui.same_line(0, 30)
    if t:
        parts = [f"{k} {t[k]:.0f} ms" for k in ("label", "search", "sequence") if k in t]
        imgui.text("Last search: " + ", ".join(parts))
    else:
        imgui.text_colored(dim, "Last search: -")
    if state.candidate_latency_ms is not None:
        imgui.same_line(0, 30)
        imgui.text(f"candidates shown {state.candidate_latency_ms:.0f} ms after the last stroke")
    imgui.same_line(0, 30)
    imgui.text_colored(dim, f"{imgui.get_io().framerate:.0f} fps")
    if state.record_path is not None:
        imgui.same_line(0, 30)
        imgui.text_colored(dim, f"recording {state.record_path.name}")
    if app.replay is not None and not app.replay.finished:
        imgui.same_line(0, 30)
        imgui.text_colored(imgui.ImVec4(*style.ACCENT),
                           f"replaying {app.replay.position}/{len(app.replay.events)}")


def banner(app: Any) -> None:
    """Messages, newest last, each with a dismiss button. Nothing when there are none."""
    state = app.state
    msgs = list(state.banner.messages)
    if not msgs:
        app.layout["banner"] = None
        return
    x0, y0 = imgui.get_cursor_screen_pos()
    bg = {"error": style.ERROR_BG, "warning": style.WARNING_BG, "info": style.INFO_BG}
    for i, m in enumerate(msgs):
        imgui.push_id(i)
        x, y = imgui.get_cursor_screen_pos()
        w = imgui.get_content_region_avail().x
        h = imgui.get_frame_height() + 6
        imgui.get_window_draw_list().add_rect_filled(vec2(x, y), vec2(x + w, y + h),
                                                     u32(bg.get(m.level, style.INFO_BG)), 4.0)
        imgui.set_cursor_screen_pos(vec2(x + 10, y + 3))
        imgui.align_text_to_frame_padding()
        prefix = {"error": "Error: ", "warning": "Warning: "}.get(m.level, "")
        text = prefix + m.text
        avail = w - 90
        while text and imgui.calc_text_size(text).x > avail:
            text = text[:-4] + ".."
        imgui.text(text)
        imgui.same_line(w - 60)
        if imgui.button("OK", vec2(50, 0)):
            state.banner.messages.remove(m)
        imgui.set_cursor_screen_pos(vec2(x, y + h + 3))
        imgui.pop_id()
    x1, y1 = imgui.get_cursor_screen_pos()
    app.layout["banner"] = [round(x0, 1), round(y0, 1), round(x0 + imgui.get_content_region_avail().x, 1),
                            round(y1, 1)]
    imgui.dummy(vec2(1, 1))
