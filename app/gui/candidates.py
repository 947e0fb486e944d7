"""The candidate grid: the top matches of the posture being drawn as 3D skeletons seen
from the view they matched in, with motion name, description and score. Click to pick or
unpick (the user's selection for the sequence search). Live: it follows the drawing from
the moment there is a body and a limb (matched on the parts drawn, marked "so far"), and
is final when the figure is complete. Thumbnails come from the texture cache, rendered
once each."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from imgui_bundle import imgui

from sketchmo.core.search.features import azimuth_direction

from sketchmo.app.gui import palette
from sketchmo.app.gui.intents import CandidatesShown, SelectCandidates
from sketchmo.app.gui.library import Library
from sketchmo.app.gui.posture_search import PostureResults
from sketchmo.app.gui.readout import PostureReadout
from sketchmo.app.gui.session import Posture
from sketchmo.app.gui.state import AppState
from sketchmo.app.gui.style import TextFlow, fit_text, u32, vec2, vec4

if TYPE_CHECKING:
    from sketchmo.core.retrieval.results import Candidate

    from sketchmo.app.gui.render import ThumbnailCache

#: On a candidate found with the sketch's left and right swapped.
MIRRORED_TAG = "L/R swapped"
#: On one found with the sketch's legs paired the other way with its arms.
LEGS_TAG = "legs swapped"
#: Both: the mirror with the legs exchanged back, i.e. only the arms exchanged.
ARMS_TAG = "arms swapped"


def reading_tag(mirrored: bool, legs_swapped: bool) -> str:
    """The tile's tag for the reading a candidate was found with ("" = as drawn)."""
    return {(True, False): MIRRORED_TAG, (False, True): LEGS_TAG,
            (True, True): ARMS_TAG}.get((bool(mirrored), bool(legs_swapped)), "")


#: The grid's heading when the tiles take the readings in turn (not in score order).
READINGS_IN_TURN = "readings in turn: the best of each reading, then the next best of each"


def tile_order_note(cands: list[Candidate]) -> str:
    """What the heading says about the tiles' order: "" when they are in score order;
    :data:`READINGS_IN_TURN` when several readings alternate (the search gives each
    reading's best first, so one reading's near-copies cannot crowd out the others)."""
    scores = [float(c.score) for c in cands]
    if all(a >= b for a, b in zip(scores, scores[1:])):
        return ""
    readings = {(bool(c.mirrored), bool(c.legs_swapped)) for c in cands}
    return READINGS_IN_TURN if len(readings) > 1 else ""


def _grid_shape(n: int, w: float, h: float, label_h: float, gap: float) -> tuple[int, float]:
    """Columns and cell edge that fit ``n`` square images (plus labels) in w × h."""
    best = (1, 0.0)
    for cols in range(1, max(1, n) + 1):
        rows = math.ceil(n / cols)
        edge = min((w - gap * (cols - 1)) / cols, (h - gap * (rows - 1)) / rows - label_h)
        if edge > best[1]:
            best = (cols, edge)
    return best


def _label_height() -> float:
    """A tile's label under its image: motion name, then score and description."""
    return imgui.get_text_line_height() * 2 + 6


#: Lines the grid's heading takes at most (title, "so far", how the tiles are ordered and
#: how to pick, wrapped).
_HEADING_LINES = 3


def min_height(width: float, n: int, min_edge: float) -> float:
    """The height (screen pixels) a panel ``width`` wide needs to show ``n`` tiles with
    images at least ``min_edge`` wide, and the heading."""
    style = imgui.get_style()
    inner = width - style.window_padding.x * 2
    cols = max(1, int((inner + _TILE_GAP) // (min_edge + _TILE_GAP)))
    rows = math.ceil(max(1, n) / cols)
    return (imgui.get_text_line_height_with_spacing() * _HEADING_LINES
            + rows * (min_edge + _label_height() + _TILE_GAP) - _TILE_GAP
            + style.window_padding.y * 2)


def _direction(view: int, n_views: int) -> np.ndarray:
    """Camera direction (3,) of index view ``view`` of ``n_views`` (the index's azimuths)."""
    return azimuth_direction(2 * np.pi * view / max(1, n_views))


#: Space between tiles (screen pixels).
_TILE_GAP = 8.0


@dataclass(frozen=True)
class _Grid:
    """Where the tiles go: the top-left corner, columns, a tile's image edge and label
    height, and the gap between tiles (screen pixels)."""

    x0: float
    y0: float
    cols: int
    edge: float
    label_h: float
    gap: float = _TILE_GAP

    def corner(self, rank: int) -> tuple[float, float]:
        r, k = divmod(rank, self.cols)
        return (self.x0 + k * (self.edge + self.gap),
                self.y0 + r * (self.edge + self.label_h + self.gap))

    def height(self, n: int) -> float:
        return math.ceil(n / self.cols) * (self.edge + self.label_h + self.gap) - self.gap


def gui(state: AppState, size: tuple[float, float]) -> None:
    """The grid of the posture :meth:`~.session.SketchSession.grid_posture` names."""
    layout = state.screen.layout
    layout["cells"] = []
    posture = state.session.grid_posture()
    if posture is None:
        TextFlow(layout["texts"], "candidates").add("Candidates")
        layout["candidates_title"] = "Candidates"
        _center_note("Draw a key posture on the canvas: its closest matches in the library "
                     "appear here while you draw, as soon as there is a body and a limb.")
        return
    results = state.current_results(posture)
    _heading(state, posture, results)
    if results is None:
        _center_note("searching ...")
        return
    cands = results.candidates
    if not cands:
        if results.verdict is not None and results.verdict.withhold:
            # The engine withheld them: say why instead of showing tiles.
            _center_note(f"No candidates: {results.verdict.reason}. Clear and draw a figure.")
        else:
            _center_note(f"No candidates yet: {_why_none(state.library, results.readout)}.")
        return
    thumbnail_keys = [(state.library.generation, c.motion, c.frame, c.view) for c in cands]
    layout["cells"] = _tiles(state, posture, cands, thumbnail_keys)
    layout["cells_mirrored"] = [bool(c.mirrored) for c in cands]
    layout["cells_score"] = [round(float(c.score), 4) for c in cands]
    layout["cells_tag"] = [reading_tag(c.mirrored, c.legs_swapped) for c in cands]
    thumbs = state.graphics.thumbnails
    if results.stroke_ended_at is not None and thumbs is not None and all(
            thumbs.has(key) for key in thumbnail_keys):
        # Latency: the last pen-up to every thumbnail on screen.
        state.request(CandidatesShown(posture))


def _heading(state: AppState, posture: Posture, results: PostureResults | None) -> None:
    """Which posture the candidates are of, whether they are final, how to pick."""
    readout = results.readout if results is not None else None
    title = f"Candidates for key posture {state.session.postures.index(posture) + 1}"
    flow = TextFlow(state.screen.layout["texts"], "candidates")
    flow.add(title)
    if posture is not state.session.current:
        # The posture being drawn is still empty: say whose candidates these are.
        note = f"(the last one drawn; key posture {state.session.current_index + 1} is empty)"
        flow.add(note, palette.WARN_TEXT)
        title += " " + note
    state.screen.layout["candidates_title"] = title
    final = readout is not None and readout.complete
    state.screen.layout["candidates_final"] = final
    if results is not None and results.candidates and not final:
        flow.add("so far, on the parts drawn", palette.WARN_TEXT)
    order = tile_order_note(results.candidates) if results is not None else ""
    state.screen.layout["candidates_order"] = order
    if order:
        flow.add(order + ";", palette.TEXT_DIM)
    flow.add("click the ones that fit to pick them (none picked = automatic)", palette.TEXT_DIM)


def _why_none(library: Library, readout: PostureReadout | None) -> str:
    """Why a posture has no candidates, in the user's words."""
    if library.retriever is None:
        return ("the library has no usable motions; open another folder below"
                if library.opened is not None else "the library is still loading")
    if readout is None or not readout.searchable:
        return "draw the body and a limb to see matches"
    return "no match found"


def _tiles(state: AppState, posture: Posture, cands: list[Candidate],
           thumbnail_keys: list[tuple[int, str, int, int]]) -> list[list[float]]:
    """Every candidate as a clickable tile (a click picks or unpicks it); returns the
    tiles' image rectangles."""
    label_h = _label_height()
    avail = imgui.get_content_region_avail()
    cols, edge = _grid_shape(len(cands), avail.x, avail.y, label_h, _TILE_GAP)
    x0, y0 = imgui.get_cursor_screen_pos()
    grid = _Grid(x0, y0, cols, max(edge, 40.0), label_h)
    idx = state.session.postures.index(posture)
    picked = set(posture.selected or [])
    opened = state.library.opened
    n_views = opened.index.n_views if opened is not None else 8
    cells = []
    font_size = imgui.get_font_size()
    for rank, (c, key) in enumerate(zip(cands, thumbnail_keys)):
        x, y = grid.corner(rank)
        face_key = (key, rank, x, y, grid.edge, label_h, font_size)
        face = _FACES.get(face_key)
        if face is None:
            if len(_FACES) > 500:
                _FACES.clear()
            face = _FACES[face_key] = _face(c, rank, x, y, grid.edge, label_h)
        imgui.set_cursor_screen_pos(face.image[0])
        imgui.push_id(rank)
        if imgui.invisible_button("##cand", face.button):
            picked ^= {rank}
            state.request(SelectCandidates(idx, tuple(sorted(picked))))
        hovered = imgui.is_item_hovered()
        imgui.pop_id()
        _draw_tile(state.graphics.thumbnails, c, key, face, n_views, on=rank in picked,
                   hovered=hovered)
        cells.append(face.cell)
    imgui.set_cursor_screen_pos(vec2(x0, y0 + grid.height(len(cands))))
    imgui.dummy(vec2(1, 1))  # an item after moving the cursor (imgui's layout rule)
    return cells


@dataclass(frozen=True)
class _TileFace:
    """What a tile shows that does not change from frame to frame, in screen pixels: the
    image's corners, the button's size, the border's corners, the pick mark's box, the
    texts and tag with their places and colours, and the image's box for the layout
    report."""

    image: tuple[imgui.ImVec2, imgui.ImVec2]
    button: imgui.ImVec2
    border: tuple[imgui.ImVec2, imgui.ImVec2]
    mark: tuple[imgui.ImVec2, imgui.ImVec2, imgui.ImVec2]
    rects: list[tuple[imgui.ImVec2, imgui.ImVec2, int]]
    texts: list[tuple[imgui.ImVec2, int, str]]
    tooltip: str
    cell: list[float]


#: Tile faces by (thumbnail key, rank, corner, edge, label height, font size).
_FACES: dict[tuple, _TileFace] = {}


def _face(c: Candidate, rank: int, x: float, y: float, edge: float, label_h: float) -> _TileFace:
    line_h = imgui.get_text_line_height()
    rects, texts = [], []
    texts.append((vec2(x + 5, y + 3), u32((0.85, 0.85, 0.85, 1)), f"{rank + 1}"))
    tag = reading_tag(c.mirrored, c.legs_swapped)
    if tag:
        # Found with another reading of the sketch: say so on the tile, not only on
        # hover (a pen on a kiosk rarely hovers).
        tag_x = x + 5 + imgui.calc_text_size(f"{rank + 1}").x + 6
        shown = fit_text(tag, x + edge - 6 - tag_x)  # a small tile: cut, never past its edge
        tw = imgui.calc_text_size(shown).x
        rects.append((vec2(tag_x - 3, y + 3), vec2(tag_x + tw + 3, y + 4 + line_h),
                      u32(palette.MIRRORED_TAG_BG)))
        texts.append((vec2(tag_x, y + 3), u32((1, 1, 1, 1)), shown))
    texts.append((vec2(x + 4, y + edge + 2), u32((0.95, 0.95, 0.95, 1)),
                  fit_text(c.motion, edge - 8)))
    desc = c.description if c.description and c.description != c.motion else f"frame {c.frame}"
    texts.append((vec2(x + 4, y + edge + 3 + line_h), u32(palette.TEXT_DIM),
                  fit_text(f"{c.score:.3f}  {desc}", edge - 8)))
    tooltip = (f"{c.motion}  frame {c.frame}  view {c.view}\n{c.description}\n"
               f"score {c.score:.4f}" + (f"  ({tag})" if tag else ""))
    mark = (vec2(x + edge - 30, y + 4), vec2(x + edge - 4, y + 4 + line_h + 2),
            vec2(x + edge - 26, y + 5))
    return _TileFace((vec2(x, y), vec2(x + edge, y + edge)), vec2(edge, edge + label_h),
                     (vec2(x, y), vec2(x + edge, y + edge + label_h)), mark, rects, texts,
                     tooltip, [round(x, 1), round(y, 1), round(x + edge, 1), round(y + edge, 1)])


def _draw_tile(thumbs: ThumbnailCache | None, c: Candidate, key: tuple[int, str, int, int],
               face: _TileFace, n_views: int, on: bool, hovered: bool) -> None:
    """One candidate: its skeleton from the view it matched in, the pick mark, its rank,
    the reading it was found with, its motion, score and description (all but the pick
    mark and the border's colour worked out once per place: the grid is drawn every
    frame)."""
    dl = imgui.get_window_draw_list()
    if thumbs is not None:
        tex = thumbs.get(key)  # rendered once: no bones or camera to work out again
        if tex is None:
            segs, colors = palette.body_bones(c.body)
            tex = thumbs.texture(key, segs, colors, c.body, _direction(c.view, n_views))
        dl.add_image(imgui.ImTextureRef(tex), *face.image, _UV0, _UV1)
    border = palette.ACCENT if on else ((0.6, 0.6, 0.65, 1) if hovered else (0.3, 0.3, 0.34, 1))
    dl.add_rect(*face.border, u32(border), 4.0, 4.0 if on else 1.0)
    if on:
        mark_min, mark_max, mark_text = face.mark
        dl.add_rect_filled(mark_min, mark_max, u32(palette.ACCENT), 3.0)
        dl.add_text(mark_text, u32((0, 0, 0, 1)), "ok")
    for a, b, col in face.rects:
        dl.add_rect_filled(a, b, col, 3.0)
    for at, col, text in face.texts:
        dl.add_text(at, col, text)
    if hovered:
        imgui.set_tooltip(face.tooltip)


#: The thumbnails are rendered upside down (GL's origin is bottom-left).
_UV0, _UV1 = imgui.ImVec2(0, 1), imgui.ImVec2(1, 0)


def _center_note(text: str) -> None:
    avail = imgui.get_content_region_avail()
    imgui.dummy(vec2(1, avail.y * 0.35))
    imgui.indent(24)
    imgui.push_text_wrap_pos(imgui.get_cursor_pos_x() + avail.x - 48)
    imgui.text_colored(vec4(palette.TEXT_DIM), text)
    imgui.pop_text_wrap_pos()
    imgui.unindent(24)
