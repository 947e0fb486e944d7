"""The result panel: Find motion, the retrieved results (a direct segment or spliced
segments), a 3D viewport playing the selected one (lit bones on a ground grid, orbit and
zoom with the mouse, the camera following the root), play / pause, a scrubber with the
sketched key postures marked where they matched, speed, and BVH export."""
from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np
from imgui_bundle import imgui

from sketchmo.app.gui import palette
from sketchmo.app.gui.intents import (EditExportName, Orbit, PlayPause, RequestExport, Seek,
                                      SelectResult, SetSpeed, Zoom)
from sketchmo.app.gui.playback import Playback
from sketchmo.app.gui.render import (RenderTarget, SkeletonRenderer, ground_grid, look_at,
                                     perspective, translation)
from sketchmo.app.gui.state import AppState
from sketchmo.app.gui.style import button_height, fit_text, px, u32, vec2, vec4

if TYPE_CHECKING:
    from sketchmo.core.retrieval.results import SequenceResult


#: The clip height (m) the default camera distance shows whole (a 40 degree field of
#: view at 3.4 m spans 2.5 m; a taller clip is viewed from farther).
_FITS_AT_DISTANCE = 2.2


class Viewport3D:
    """An orbit camera and the offscreen target the playing motion is drawn into."""

    def __init__(self, renderer: SkeletonRenderer, samples: int = 4) -> None:
        self.renderer = renderer
        self.samples = samples
        self.target: RenderTarget | None = None
        #: The target drawn into before ``target``: frames alternate between the two, so
        #: a frame never clears the texture the last one is still showing (the driver
        #: would wait for the last frame to be drawn first).
        self.spare: RenderTarget | None = None
        self.yaw = math.radians(35.0)
        self.pitch = math.radians(14.0)
        self.distance = 3.4
        self.renders = 0
        #: Seconds spent drawing so far (the benchmark's "of which 3D view").
        self.render_s = 0.0
        #: What the target shows: the playback, its frame, the size and the camera.
        self._drawn: tuple | None = None
        #: The ground grid's vertices and the (snapped centre, height) they are for.
        self._grid: tuple[tuple, np.ndarray] | None = None
        #: The camera at the origin: (yaw, pitch, distance, aspect), matrix, direction.
        self._turned: tuple[tuple, np.ndarray, np.ndarray] | None = None

    def render(self, playback: Playback, width: int, height: int) -> int:
        """Draw the current frame; returns the texture."""
        width, height = max(16, int(width)), max(16, int(height))
        frame = int(playback.frame) % playback.n_frames
        key = (playback, frame, width, height, self.yaw, self.pitch, self.distance)
        if key == self._drawn and self.target is not None:
            return self.target.texture  # same picture as last frame: no GL work
        t0 = time.perf_counter()
        self.target, self.spare = self.spare, self.target
        if self.target is None or (self.target.width, self.target.height) != (width, height):
            if self.target is not None:
                self.target.delete()
            self.target = RenderTarget(width, height, self.samples)
        self._drawn = key
        segs = playback.segments()
        root = playback.root()
        vp, eye_dir = self.view(playback, width / height)
        grid = self._ground(float(root[0]), float(root[2]), float(playback.ground_y))
        saved = self.target.begin(palette.VIEWPORT_BG)
        try:
            self.renderer.draw_lines(vp, grid)
            # Every joint drawn is a bone's end: bones and joints in one draw call.
            self.renderer.draw_skeleton(vp, eye_dir, segs, playback.colors, radius=0.026,
                                        joint_radius=0.032, joints_at_ends=True)
        finally:
            self.target.end(saved)
        self.renders += 1
        self.render_s += time.perf_counter() - t0
        return self.target.texture

    def view(self, playback: Playback, aspect: float) -> tuple[np.ndarray, np.ndarray]:
        """The view-projection matrix (4, 4) of the current frame and the camera's direction
        (3,): the camera follows the root across the ground, and frames the whole clip (a
        jump with the arms up is viewed from higher and farther)."""
        root = playback.root()
        target = np.array([root[0], playback.ground_y + max(0.9, 0.5 * playback.height),
                           root[2]])
        fit = max(1.0, playback.height / _FITS_AT_DISTANCE)
        turned, eye_dir = self._camera(aspect, self.distance * fit)
        return turned @ translation(-target), eye_dir  # following the root moves the camera

    def _camera(self, aspect: float, distance: float) -> tuple[np.ndarray, np.ndarray]:
        """The camera looking at the origin from ``distance``, as a view-projection matrix
        (4, 4), and its direction from the target (3,): it changes only when the view is
        orbited, zoomed or resized, so it is worked out then, not every frame."""
        key = (self.yaw, self.pitch, distance, aspect)
        if self._turned is None or self._turned[0] != key:
            eye_dir = np.array([math.sin(self.yaw) * math.cos(self.pitch), math.sin(self.pitch),
                                math.cos(self.yaw) * math.cos(self.pitch)])
            vp = (perspective(40.0, aspect, 0.05, 100.0)
                  @ look_at(eye_dir * distance, np.zeros(3)))
            self._turned = (key, vp, eye_dir)
        return self._turned[1], self._turned[2]

    def _ground(self, x: float, z: float, height: float, step: float = 0.5) -> np.ndarray:
        """The grid around (x, z) at ``height``: it moves in steps, so it is made anew only
        when the root crosses one (not every frame)."""
        key = (round(x / step), round(z / step), height)
        if self._grid is None or self._grid[0] != key:
            grid = ground_grid((x, z), step=step)
            grid[:, 1] = height
            self._grid = (key, grid)
        return self._grid[1]

    def drag(self, dx: float, dy: float) -> None:
        self.yaw -= dx * 0.01
        self.pitch = min(max(self.pitch + dy * 0.01, math.radians(-10)), math.radians(80))

    def zoom(self, wheel: float) -> None:
        self.distance = min(max(self.distance * (0.9 ** wheel), 1.0), 20.0)


#: Above the motions found once the drawing has changed since they were searched for.
OUT_OF_DATE = "drawing changed: F to search again"


def _result_label(r: SequenceResult, n: int) -> str:
    if r.synthesized:
        motions = " + ".join(s.motion for s in r.segments)
        return f"{n}. spliced: {motions}"
    s = r.segments[0]
    return f"{n}. {s.motion}  frames {s.start}-{s.end}"


def controls_height() -> float:
    """The playback and export rows under the 3D view (screen pixels): the panel's
    height less this is the view's."""
    return button_height() * 2 + imgui.get_style().item_spacing.y * 3 + 22


def gui(state: AppState, size: tuple[float, float]) -> None:
    mo = state.motions
    list_w = min(px(360.0), size[0] * 0.36)
    imgui.begin_child("##results", vec2(list_w, size[1]), imgui.ChildFlags_.borders)
    imgui.text("Results")
    stale = state.motions_out_of_date
    state.screen.layout["results_note"] = OUT_OF_DATE if stale else None
    if stale:
        imgui.same_line()
        imgui.text_colored(vec4(palette.WARN_TEXT), OUT_OF_DATE)
    if mo.search_job is not None and mo.search_job.running:
        imgui.text_colored(vec4(palette.TEXT_DIM), "searching the library ...")
    elif not mo.found:
        imgui.push_text_wrap_pos(0)
        imgui.text_colored(vec4(palette.TEXT_DIM),
                           "Draw one or more key postures, then press Find motion (F): the "
                           "motions that pass through them in order are listed here.")
        imgui.pop_text_wrap_pos()
    if stale:  # still playable and exportable, but visibly not of this drawing
        imgui.push_style_var(imgui.StyleVar_.alpha, imgui.get_style().alpha * 0.5)
    for i, r in enumerate(mo.found):
        imgui.push_id(i)
        sel = i == mo.selected
        if imgui.selectable(f"{_result_label(r, i + 1)}##r", sel)[0]:
            state.request(SelectResult(i))
        kind = f"{len(r.segments)} clips spliced" if r.synthesized else "one clip"
        imgui.text_colored(vec4(palette.TEXT_DIM), f"    score {r.score:.3f}, {kind}")
        if r.warnings and sel:
            for w in r.warnings[:2]:
                imgui.push_text_wrap_pos(0)
                imgui.text_colored(vec4(palette.WARN_TEXT), f"    ! {w}")
                imgui.pop_text_wrap_pos()
        imgui.pop_id()
    if stale:
        imgui.pop_style_var()
    imgui.end_child()
    imgui.same_line()
    imgui.begin_group()
    avail = imgui.get_content_region_avail()
    vw, vh = avail.x, max(60.0, size[1] - controls_height())
    pb = mo.playback
    viewport = state.graphics.viewport
    x, y = imgui.get_cursor_screen_pos()
    dl = imgui.get_window_draw_list()
    if pb is not None and viewport is not None:
        tex = viewport.render(pb, vw, vh)
        imgui.image(imgui.ImTextureRef(tex), vec2(vw, vh), vec2(0, 1), vec2(1, 0))
        imgui.set_cursor_screen_pos(vec2(x, y))
        imgui.invisible_button("##view3d", vec2(vw, vh))
        io = imgui.get_io()
        if imgui.is_item_active() and (io.mouse_delta.x or io.mouse_delta.y):
            state.request(Orbit(io.mouse_delta.x, io.mouse_delta.y))
        if imgui.is_item_hovered() and io.mouse_wheel:
            state.request(Zoom(io.mouse_wheel))
        dl.add_text(vec2(x + 8, y + 6), u32(palette.TEXT_DIM), "drag: orbit   wheel: zoom")
    else:
        dl.add_rect_filled(vec2(x, y), vec2(x + vw, y + vh), u32((*palette.VIEWPORT_BG, 1.0)), 4.0)
        msg = "the selected result plays here"
        if mo.play_job is not None and mo.play_job.running:
            msg = "splicing ..."
        w = imgui.calc_text_size(msg).x
        dl.add_text(vec2(x + (vw - w) / 2, y + vh / 2), u32(palette.TEXT_DIM), msg)
        imgui.dummy(vec2(vw, vh))
    state.screen.layout["viewport"] = [round(x, 1), round(y, 1), round(x + vw, 1), round(y + vh, 1)]
    _playback_controls(state)
    _export_controls(state)
    imgui.end_group()


def _playback_controls(state: AppState) -> None:
    pb = state.motions.playback
    bh = button_height()
    imgui.begin_disabled(pb is None)
    label = "Pause (Space)" if pb is not None and pb.playing else "Play (Space)"
    if imgui.button(label, vec2(imgui.calc_text_size("Pause (Space)").x + 24, bh)):
        state.request(PlayPause())
    imgui.same_line()
    n = pb.n_frames if pb is not None else 1
    frame = int(pb.frame) if pb is not None else 0
    speed_w = px(150.0)
    imgui.set_next_item_width(max(80.0, imgui.get_content_region_avail().x - speed_w
                                  - imgui.get_style().item_spacing.x))
    changed, frame = imgui.slider_int("##scrub", frame, 0, max(0, n - 1),
                                      f"frame %d / {n}" if pb is not None else "no result")
    smin, smax = imgui.get_item_rect_min(), imgui.get_item_rect_max()
    if changed:
        state.request(Seek(frame))
    if pb is not None and n > 1:
        dl = imgui.get_window_draw_list()
        grab = imgui.get_style().grab_min_size
        for k, m in enumerate(pb.marks):  # where each sketched posture matched
            mx = smin.x + grab / 2 + (smax.x - smin.x - grab) * m / (n - 1)
            # A sketch that matched a tile the user picked says so: the pick was honoured.
            ink = u32(palette.OK_TEXT if k in pb.picked else palette.ACCENT)
            dl.add_triangle_filled(vec2(mx - 6, smin.y - 1), vec2(mx + 6, smin.y - 1),
                                   vec2(mx, smin.y + 7), ink)
            dl.add_line(vec2(mx, smin.y), vec2(mx, smax.y), ink, 2.0)
            dl.add_text(vec2(mx + 3, smax.y + 1), ink,
                        f"{k + 1} picked" if k in pb.picked else f"{k + 1}")
        state.screen.layout["scrub_picked"] = sorted(pb.picked)
    imgui.same_line()
    imgui.set_next_item_width(speed_w)
    changed, speed = imgui.slider_float("##speed", pb.speed if pb is not None else 1.0, 0.1, 2.0,
                                        "speed %.2fx")
    if changed:
        state.request(SetSpeed(speed))
    imgui.end_disabled()


def _export_controls(state: AppState) -> None:
    mo = state.motions
    imgui.dummy(vec2(1, 10))
    imgui.align_text_to_frame_padding()
    imgui.text("Export BVH")
    imgui.same_line()
    # A narrow panel shortens the name's box before the folder: "..orts" tells nobody where.
    button_w = imgui.calc_text_size("Export  (E)").x + imgui.get_style().frame_padding.x * 2
    room = imgui.get_content_region_avail().x - button_w - px(200)
    imgui.set_next_item_width(min(px(260), max(px(140), room)))
    changed, text = imgui.input_text("##export_name", mo.export_name)
    if changed:
        state.request(EditExportName(text))
    imgui.same_line()
    imgui.begin_disabled(mo.playback is None or state.busy)
    if imgui.button("Export  (E)", vec2(0, button_height())):
        state.request(RequestExport())
    imgui.end_disabled()
    imgui.same_line()
    where = f"saved {mo.last_export}" if mo.last_export else f"to {mo.export_dir}"
    shown = fit_text(where, imgui.get_content_region_avail().x, keep_end=True)
    state.screen.layout["export_where"] = shown
    imgui.text_colored(vec4(palette.TEXT_DIM), shown)
    if imgui.is_item_hovered():
        imgui.set_tooltip(where)


#: Texts shortened to a width: by (text, width, font size). The export path is the same
#: frame after frame; shortening it measures it once per character cut.


