"""The candidate grid: the top matches of the selected sketch as 3D skeletons seen from
the view they matched in, with motion name, description and score. Click to pick or
unpick (the user's selection for the sequence search). Shown as soon as a posture is
complete; thumbnails come from the texture cache, rendered once each."""
from __future__ import annotations

import math
import time
from typing import Any

from imgui_bundle import imgui

from sketchmo.app.gui import style
from sketchmo.app.gui.style import u32, vec2


def _grid_shape(n: int, w: float, h: float, label_h: float, gap: float) -> tuple[int, float]:
    """Columns and cell edge that fit ``n`` square images (plus labels) in w × h."""
    best = (1, 0.0)
    for cols in range(1, max(1, n) + 1):
        rows = math.ceil(n / cols)
        edge = min((w - gap * (cols - 1)) / cols, (h - gap * (rows - 1)) / rows - label_h)
        if edge > best[1]:
            best = (cols, edge)
    return best


def gui(app: Any, size: tuple[float, float]) -> None:
    state = app.state
    posture = state.grid_posture()
    idx = state.session.postures.index(posture) if posture is not None else -1
    view = state.views.get(posture) if posture is not None else None
    if posture is None:
        imgui.text("Candidates")
        _center_note(size, "Draw a key posture on the canvas: its closest matches in the "
                     "library appear here as soon as its 5 strokes are done.")
        app.layout["cells"] = []
        return
    imgui.text(f"Candidates for key posture {idx + 1}")
    imgui.same_line()
    imgui.text_colored(imgui.ImVec4(*style.TEXT_DIM),
                       "click the ones that fit to pick them (none picked = automatic)")
    if view is None or view.version != posture.version:
        msg = (f"Key posture {idx + 1}: draw stroke {len(posture.strokes) + 1} of 5 ..."
               if not posture.complete and posture is state.session.current else "searching ...")
        _center_note(size, msg)
        app.layout["cells"] = []
        return
    cands = view.candidates
    if not cands:
        why = (("the library has no usable motions; open another folder below"
                if state.opened is not None else "the library is still loading")
               if state.retriever is None else
               "nothing could be labelled in this sketch" if not view.labelled.usable else
               "no match found")
        _center_note(size, f"No candidates: {why}.")
        app.layout["cells"] = []
        return
    gap = 8.0
    line_h = imgui.get_text_line_height()
    label_h = line_h * 2 + 6
    avail = imgui.get_content_region_avail()
    cols, edge = _grid_shape(len(cands), avail.x, avail.y, label_h, gap)
    edge = max(edge, 40.0)
    x0, y0 = imgui.get_cursor_screen_pos()
    dl = imgui.get_window_draw_list()
    selected = set(posture.selected or [])
    n_views = state.opened.index.n_views if state.opened is not None else 8
    lib_key = id(state.opened)
    cells = []
    all_ready = True
    for rank, c in enumerate(cands):
        r, k = divmod(rank, cols)
        x = x0 + k * (edge + gap)
        y = y0 + r * (edge + label_h + gap)
        imgui.set_cursor_screen_pos(vec2(x, y))
        imgui.push_id(rank)
        if imgui.invisible_button("##cand", vec2(edge, edge + label_h)):
            picked = sorted(selected ^ {rank})
            state.action("select_candidates", posture=idx, candidates=picked)
            selected = set(picked)
        hovered = imgui.is_item_hovered()
        imgui.pop_id()
        tex = app.thumbnails.texture((lib_key, c.motion, c.frame, c.view), c.body, c.view, n_views)
        dl.add_image(imgui.ImTextureRef(tex), vec2(x, y), vec2(x + edge, y + edge),
                     vec2(0, 1), vec2(1, 0))
        on = rank in selected
        border = style.ACCENT if on else ((0.6, 0.6, 0.65, 1) if hovered else (0.3, 0.3, 0.34, 1))
        dl.add_rect(vec2(x, y), vec2(x + edge, y + edge + label_h), u32(border), 4.0,
                    4.0 if on else 1.0)
        if on:
            dl.add_rect_filled(vec2(x + edge - 30, y + 4), vec2(x + edge - 4, y + 4 + line_h + 2),
                               u32(style.ACCENT), 3.0)
            dl.add_text(vec2(x + edge - 26, y + 5), u32((0, 0, 0, 1)), "ok")
        dl.add_text(vec2(x + 5, y + 3), u32((0.85, 0.85, 0.85, 1)), f"{rank + 1}")
        name = _fit(c.motion, edge - 8)
        dl.add_text(vec2(x + 4, y + edge + 2), u32((0.95, 0.95, 0.95, 1)), name)
        desc = c.description if c.description and c.description != c.motion else f"frame {c.frame}"
        info = _fit(f"{c.score:.3f}  {desc}", edge - 8)
        dl.add_text(vec2(x + 4, y + edge + 3 + line_h), u32(style.TEXT_DIM), info)
        if hovered:
            imgui.set_tooltip(f"{c.motion}  frame {c.frame}  view {c.view}\n{c.description}\n"
                              f"score {c.score:.4f}" + ("  (mirrored)" if c.mirrored else ""))
        cells.append([round(x, 1), round(y, 1), round(x + edge, 1), round(y + edge, 1)])
        all_ready = all_ready and app.thumbnails.has((lib_key, c.motion, c.frame, c.view))
    rows = math.ceil(len(cands) / cols)
    imgui.set_cursor_screen_pos(vec2(x0, y0 + rows * (edge + label_h + gap) - gap))
    imgui.dummy(vec2(1, 1))  # an item after moving the cursor (imgui's layout rule)
    app.layout["cells"] = cells
    if all_ready and view.completed_at is not None:
        # Latency: last stroke's pen-up to every thumbnail on screen.
        state.candidate_latency_ms = (time.perf_counter() - view.completed_at) * 1e3
        app.latencies.append(state.candidate_latency_ms)
        view.completed_at = None


_FIT_CACHE: dict[tuple[str, int, float], str] = {}


def _fit(text: str, width: float) -> str:
    """``text`` cut to ``width`` pixels (memoised: the grid draws the same labels every frame)."""
    key = (text, int(width), imgui.get_font_size())
    hit = _FIT_CACHE.get(key)
    if hit is None:
        if len(_FIT_CACHE) > 2000:
            _FIT_CACHE.clear()
        hit = _FIT_CACHE[key] = _cut(text, width)
    return hit


def _cut(text: str, width: float) -> str:
    if imgui.calc_text_size(text).x <= width:
        return text
    while text and imgui.calc_text_size(text + "..").x > width:
        text = text[:-1]
    return text + ".."


def _center_note(size: tuple[float, float], text: str) -> None:
    avail = imgui.get_content_region_avail()
    imgui.dummy(vec2(1, avail.y * 0.35))
    imgui.indent(24)
    imgui.push_text_wrap_pos(imgui.get_cursor_pos_x() + avail.x - 48)
    imgui.text_colored(imgui.ImVec4(*style.TEXT_DIM), text)
    imgui.pop_text_wrap_pos()
    imgui.unindent(24)
