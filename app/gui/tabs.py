"""A short window's right column: the candidates and the motion found as two tabs, where
both panels stacked would be too small to use (tiles a thumb wide, a 3D view a strip).
The state switches them for the user (:attr:`~.state.AppState.right_panel`); a click on a
tab switches them by hand."""
from __future__ import annotations

from imgui_bundle import imgui

from sketchmo.app.gui import candidates, result
from sketchmo.app.gui.intents import ShowPanel
from sketchmo.app.gui.state import CANDIDATES_PANEL, MOTION_PANEL, AppState
from sketchmo.app.gui.style import button_height, vec2

#: Panel -> its tab's title.
TAB_TITLES = {CANDIDATES_PANEL: "Candidates", MOTION_PANEL: "Motion found"}


def stacked_fits(state: AppState, width: float, height: float) -> bool:
    """Do the candidate grid and the result panel both keep a usable size stacked in a
    column ``width`` x ``height`` (screen pixels), half of it each?"""
    settings = state.settings
    retriever = state.library.retriever
    # The tiles a posture gets ([gui] candidates; 0: the retriever's own number).
    n = settings.candidates or (retriever.settings.candidates if retriever is not None else 1)
    half = (height - imgui.get_style().item_spacing.y) / 2
    return (candidates.min_height(width, n, settings.min_tile_px) <= half
            and result.controls_height() + settings.min_view_px <= half)


def gui(state: AppState) -> float:
    """The row of tabs; returns its height (screen pixels, spacing included)."""
    top = imgui.get_cursor_pos_y()
    style = imgui.get_style()
    width = (imgui.get_content_region_avail().x - style.item_spacing.x) / len(TAB_TITLES)
    for i, (panel, title) in enumerate(TAB_TITLES.items()):
        if i:
            imgui.same_line()
        shown = state.right_panel == panel
        face = imgui.Col_.tab_selected if shown else imgui.Col_.tab
        imgui.push_style_color(imgui.Col_.button, style.color_(face))
        imgui.push_style_color(imgui.Col_.button_hovered, style.color_(imgui.Col_.tab_hovered))
        if imgui.button(title, vec2(width, button_height())) and not shown:
            state.request(ShowPanel(panel))
        imgui.pop_style_color(2)
    state.screen.layout["right_tabs"] = {"shown": state.right_panel,
                                         "titles": list(TAB_TITLES.values())}
    return imgui.get_cursor_pos_y() - top
