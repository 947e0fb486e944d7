"""The status bar (input device, timings of the last search, frame rate, session log)
and the banner (errors, warnings, notes across the top of the window)."""
from __future__ import annotations

from imgui_bundle import imgui

from sketchmo.app.gui import palette
from sketchmo.app.gui.intents import DismissMessage
from sketchmo.app.gui.state import AppState
from sketchmo.app.gui.style import TextFlow, u32, vec2


def gui(state: AppState) -> None:
    """One line (two where the screen is narrow): input, timings, fps, the session log;
    and the exported file's whole path on a line of its own."""
    scr = state.screen
    dim = palette.TEXT_DIM
    flow = TextFlow(scr.layout["texts"], "footer", gap=30)
    flow.add(f"Input: {scr.device_name}")
    if scr.device_message and scr.device_message != f"tablet: {scr.device_name}":
        flow.add(f"({scr.device_message})", dim)
    shown = search_texts(state)
    for text in shown:
        flow.add(text)
    if not shown:
        flow.add("Last search: -", dim)
    scr.layout["status_search"] = shown
    flow.add(f"{imgui.get_io().framerate:.0f} fps", dim)
    if state.recording.path is not None:
        flow.add(f"recording {state.recording.path.name}", dim)
    if scr.replay_progress is not None:
        flow.add("replaying %d/%d" % scr.replay_progress, palette.ACCENT)
    saved = state.motions.last_export
    scr.layout["status_export"] = f"saved {saved}" if saved else None
    if saved:  # the whole path, on its own line: where the file is matters
        TextFlow(scr.layout["texts"], "footer").add(f"saved {saved}", palette.OK_TEXT)


def search_texts(state: AppState) -> list[str]:
    """The status bar's timings, only of what is on screen now: the reading and search
    of the grid's posture as drawn, the sequence search of motions still listed for this
    drawing, and how soon the figure's candidates were shown."""
    results = state.current_results(state.session.grid_posture())
    parts = []
    if results is not None and results.label_ms is not None:
        parts += [f"label {results.label_ms:.0f} ms", f"search {results.search_ms:.0f} ms"]
    motions = state.motions
    if "sequence" in motions.timings and motions.found and not state.motions_out_of_date:
        parts.append(f"sequence {motions.timings['sequence']:.0f} ms")
    out = ["Last search: " + ", ".join(parts)] if parts else []
    if results is not None and results.shown_ms is not None:
        out.append(f"candidates shown {results.shown_ms:.0f} ms after the figure's last stroke")
    return out


def banner(state: AppState) -> None:
    """Messages, newest last, each with a dismiss button. Nothing when there are none."""
    msgs = list(state.banner.messages)
    if not msgs:
        state.screen.layout["banner"] = None
        return
    x0, y0 = imgui.get_cursor_screen_pos()
    bg = {"error": palette.ERROR_BG, "warning": palette.WARNING_BG, "info": palette.INFO_BG}
    for i, m in enumerate(msgs):
        imgui.push_id(i)
        x, y = imgui.get_cursor_screen_pos()
        w = imgui.get_content_region_avail().x
        h = imgui.get_frame_height() + 6
        imgui.get_window_draw_list().add_rect_filled(vec2(x, y), vec2(x + w, y + h),
                                                     u32(bg.get(m.level, palette.INFO_BG)), 4.0)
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
            state.request(DismissMessage(i))
        imgui.set_cursor_screen_pos(vec2(x, y + h + 3))
        imgui.pop_id()
    x1, y1 = imgui.get_cursor_screen_pos()
    state.screen.layout["banner"] = [round(x0, 1), round(y0, 1), round(x0 + imgui.get_content_region_avail().x, 1),
                            round(y1, 1)]
    imgui.dummy(vec2(1, 1))
