"""The library panel: which library is loaded (name, counts, index status), a path field
to open another folder, and the index build's progress (it runs in a worker thread)."""
from __future__ import annotations

from imgui_bundle import imgui

from sketchmo.core.build.pipeline import LoadedLibrary

from sketchmo.app.gui.intents import EditLibraryPath, OpenLibrary
from sketchmo.app.gui.state import AppState
from sketchmo.app.gui.style import button_height, px, vec2, vec4


def describe(opened: LoadedLibrary) -> str:
    """One line: name, counts and index status of an opened library."""
    idx = opened.index
    name = "synthetic demo" if opened.is_demo else opened.library_path.name or str(opened.library_path)
    n_kp = len(idx.kp_frame) if hasattr(idx, "kp_frame") else 0
    status = (f"index loaded from cache in {opened.build_s:.2f} s" if opened.cached
              else f"index built in {opened.build_s:.1f} s")
    skipped = f", {len(opened.skipped)} file(s) skipped" if opened.skipped else ""
    return (f"{name}: {len(idx.motions)} motions, {n_kp} key postures x {idx.n_views} views; "
            f"{status}{skipped}")


def _button_room() -> float:
    """The "Open folder" button's width and the gaps around it."""
    style = imgui.get_style()
    return imgui.calc_text_size("Open folder").x + style.frame_padding.x * 2 + style.item_spacing.x * 3


def gui(state: AppState) -> None:
    lib = state.library
    job = lib.job
    imgui.align_text_to_frame_padding()
    imgui.text("Library")
    imgui.same_line()
    if job is not None and job.running:
        done, total, what = job.progress
        frac = done / total if total else 0.0
        imgui.set_next_item_width(px(420))
        imgui.progress_bar(frac, vec2(px(420), 0), f"loading {done}/{total} {what[-40:]}" if total
                           else "opening the library ...")
    else:
        # Room for the folder field and its button beside the text, else they go below.
        text = (lib.error or describe(lib.opened)) if lib.opened is not None else (lib.error or "none")
        color = (1.0, 0.55, 0.45, 1.0) if lib.error or lib.opened is None else (0.85, 0.9, 0.95, 1.0)
        field_room = min(px(520.0), imgui.get_content_region_avail().x * 0.4) + _button_room()
        imgui.push_text_wrap_pos(imgui.get_cursor_pos_x() + imgui.get_content_region_avail().x
                                 - field_room)
        imgui.text_colored(vec4(color), text)
        imgui.pop_text_wrap_pos()
        lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        state.screen.layout["texts"].append(["footer", text, round(lo.x, 1), round(lo.y, 1),
                                             round(hi.x, 1), round(hi.y, 1)])
    imgui.same_line()
    right = imgui.get_content_region_avail().x
    field_w = max(px(160.0), min(px(520.0), right - _button_room()))
    imgui.same_line(imgui.get_cursor_pos_x() + max(0.0, right - field_w - _button_room()))
    imgui.set_next_item_width(field_w)
    enter, text = imgui.input_text_with_hint(
        "##libpath", "folder of .asf/.amc/.bvh (empty = demo)", lib.path_text,
        imgui.InputTextFlags_.enter_returns_true)
    if text != lib.path_text:
        state.request(EditLibraryPath(text))
    imgui.same_line()
    imgui.begin_disabled(job is not None and job.running)
    if imgui.button("Open folder", vec2(0, button_height() * 0.85)) or enter:
        state.request(OpenLibrary(text.strip() or None))
    imgui.end_disabled()
