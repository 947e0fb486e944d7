"""The run loop: one window (fullscreen in kiosk mode), its layout, shortcuts, the idle
reset, replay / screenshot / exit for headless runs, and the guard that turns any
exception of a frame into a banner message instead of a crash.

Per frame: collect finished worker jobs and search changed postures
(``AppState.update``), feed the replay's events, poll the tablet (with every mouse sample
queued since the last frame, in canvas pixels: :mod:`.pointer`) and hand its events to
the same ``AppState.handle``, draw the panels (each ``panel.gui(state)`` reads the state
and records intents), then apply the intents and shortcuts.

Test hooks (environment variables, not settings):

- ``SKETCHMO_GUI_FAULT_FRAME=N``: frame N raises in the middle of drawing (it must become
  a banner, not a crash);
- ``SKETCHMO_GUI_FRAME_SLEEP_MS=MS``: every frame sleeps MS milliseconds (a slow machine:
  no pen sample may be lost);
- ``SKETCHMO_GUI_POINTER_LOG=LOG``: once the app is ready, LOG's strokes are fed as mouse
  samples through the pointer queue at their own pace (:class:`.pointer.PointerFeed`);
  with ``--exit-after-replay`` the app exits when they are all in.
"""
from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Callable

from imgui_bundle import hello_imgui, imgui
from imgui_bundle.imgui import internal as imgui_internal

from sketchmo.core.io.strokelog import StrokeLog, StrokeLogError, read_stroke_log

from sketchmo.app.gui import candidates, canvas, library_panel, result, status, strip, tabs
from sketchmo.app.gui.intents import (Clear, NextPosture, PlayPause, RequestExport, Reset,
                                      Retrieve, Undo)
from sketchmo.app.gui.jobs import log_exception
from sketchmo.app.gui.pointer import (PointerFeed, PointerQueue, canvas_samples,
                                      install_glfw_callbacks)
from sketchmo.app.gui.replay import Replay, describe_state
from sketchmo.app.gui.state import CANDIDATES_PANEL, AppState
from sketchmo.app.gui.style import report_panel, vec2

if TYPE_CHECKING:
    from sketchmo.app.tablet.device import TabletInput


#: Test hooks (see the module's docstring).
_FAULT_FRAME = int(os.environ.get("SKETCHMO_GUI_FAULT_FRAME", "-1") or -1)
_FRAME_SLEEP_S = float(os.environ.get("SKETCHMO_GUI_FRAME_SLEEP_MS", "0") or 0) / 1e3
_POINTER_LOG = os.environ.get("SKETCHMO_GUI_POINTER_LOG") or None


@dataclass
class Options:
    """What ``sketchmo gui`` was asked to do (see ``app/cli/gui.py``)."""

    library: str | None = None
    replay: str | None = None
    record: str | None = None
    screenshot: str | None = None
    exit_after_replay: bool = False
    fullscreen: bool = False
    stats: str | None = None  # frame-time statistics JSON (benchmark)
    linger_s: float = 0.0  # keep running this long after the replay (benchmark)


class App:
    """The window: state, devices, GL resources, and the per-frame work."""

    def __init__(self, cfg: dict[str, Any], options: Options) -> None:
        self.options = options
        replay_log: StrokeLog | None = None
        replay_error: str | None = None
        if options.replay:
            try:
                replay_log = read_stroke_log(options.replay)
            except StrokeLogError as exc:
                replay_error = str(exc)
        canvas_size = replay_log.canvas if replay_log is not None else None
        self.state = st = AppState.create(cfg, kiosk=options.fullscreen, canvas_size=canvas_size)
        self.replay: Replay | None = None
        if options.replay:
            if replay_log is None:
                st.banner.add(f"cannot replay: {replay_error}", "error")
                replay_log = StrokeLog(canvas=st.canvas_size)
            elif replay_log.warnings:
                st.banner.add(f"replay log {Path(options.replay).name}: "
                              f"{len(replay_log.warnings)} problem(s), e.g. "
                              f"{replay_log.warnings[0]}", "warning")
            self.replay = Replay(replay_log, int(st.settings.replay_events_per_frame))
        st.start_recording(options.record)
        st.open_library(options.library, fallback_to_demo=True)
        self.tablet: TabletInput | None = None
        try:
            from sketchmo.app.tablet.device import TabletInput
            self.tablet = TabletInput(cfg, st.canvas_size)
        except Exception as exc:  # no tablet layer: the mouse still works
            st.banner.add(f"tablet input unavailable ({exc}); using the mouse", "warning")
        #: Mouse samples as the window system delivers them (GLFW callbacks, once
        #: installed; until then, or without GLFW, the mouse is sampled once per frame).
        self.pointer = PointerQueue()
        self.pointer_callbacks = False
        self.pointer_feed: PointerFeed | None = None
        if _POINTER_LOG:
            try:
                self.pointer_feed = PointerFeed(read_stroke_log(_POINTER_LOG).events, self.pointer)
            except StrokeLogError as exc:
                st.banner.add(f"cannot feed {_POINTER_LOG}: {exc}", "error")
        self.frames = 0
        self.last_frame_t = time.perf_counter()
        self.prev_update_t: float | None = None
        #: (interval ms, work ms, phase, of the work: 3D viewport ms, the work's CPU ms on
        #: this thread: without the time other processes or the GL driver's threads took)
        self.frame_log: list[tuple[float, float, str, float, float]] = []
        self.shot_pending = False
        self.shot_done = False
        self.done_at: float | None = None
        self.errors_seen: set[str] = set()
        self.last_input = time.monotonic()
        self.ready_frames = 0
        self.fed_at = 0
        self.gl_renderer = ""
        self.screen_factor = 1.0
        #: The footer's height in the last frame (library bar, status bar: they may wrap).
        self.footer_h: float | None = None

    # -- callbacks ------------------------------------------------------------------------
    def add_input_callbacks(self) -> None:
        """Before imgui's GLFW backend installs its callbacks: ours, which it chains to."""
        if self.pointer_feed is not None:
            return  # the feed owns the mouse (the real pointer would cut into its strokes)
        try:
            self.pointer_callbacks = install_glfw_callbacks(self.pointer)
        except Exception as exc:  # per-frame mouse sampling still works
            self._report(exc, "mouse input callbacks unavailable")

    def post_init(self) -> None:
        """GL is up: shaders, meshes, caches; style for the screen."""
        from sketchmo.app.gui.palette import THUMBNAIL_BG
        from sketchmo.app.gui.render import SkeletonRenderer, ThumbnailCache
        from sketchmo.app.gui.result import Viewport3D

        settings = self.state.settings
        samples = int(settings.msaa_samples)
        try:
            from OpenGL import GL

            renderer_name = (GL.glGetString(GL.GL_RENDERER) or b"").decode(errors="replace")
            self.gl_renderer = renderer_name
            # Software GL (llvmpipe, softpipe): multisampling the viewport every frame costs
            # more than the rest of the frame; thumbnails are rendered once, so keep it there.
            software = any(k in renderer_name.lower() for k in ("llvmpipe", "softpipe", "swrast"))
            renderer = SkeletonRenderer()
            thumbnails = ThumbnailCache(renderer, int(settings.thumbnail_px), THUMBNAIL_BG,
                                        samples=samples)
            thumbnails.warm_up()
            self.state.graphics.renderer = renderer
            self.state.graphics.thumbnails = thumbnails
            self.state.graphics.viewport = Viewport3D(renderer, 0 if software else samples)
        except Exception as exc:
            self._report(exc, "3D rendering unavailable")
        self._apply_style(1.0)
        io = imgui.get_io()
        io.config_error_recovery = True
        io.config_error_recovery_enable_assert = False
        io.config_error_recovery_enable_tooltip = False
        io.config_error_recovery_enable_debug_log = True  # one of the three must be on

    def _apply_style(self, screen_factor: float) -> None:
        """Text size and spacing; in kiosk mode scaled by ``screen_factor`` (the screen's
        height over 1000 px), so the layout of a 1600 x 1000 kiosk keeps its proportions
        from a 1280 x 800 screen to a 4K one."""
        settings = self.state.settings
        style = imgui.get_style()
        if self.options.fullscreen:
            f = max(screen_factor, float(settings.font_scale) / float(settings.kiosk_font_scale))
            style.font_scale_main = float(settings.kiosk_font_scale) * f
        else:
            f = 1.0
            style.font_scale_main = float(settings.font_scale)
        style.frame_padding = vec2(10 * f, (10 if self.options.fullscreen else 7) * f)
        style.item_spacing = vec2(10 * f, 8 * f)
        style.window_padding = vec2(8 * f, 8 * f)
        style.frame_rounding = 5.0 * f
        style.grab_min_size = 14.0 * f
        style.scrollbar_size = (18.0 if self.options.fullscreen else 14.0) * f
        self.screen_factor = screen_factor

    def show_gui(self) -> None:
        if _FRAME_SLEEP_S:
            time.sleep(_FRAME_SLEEP_S)
        viewport = self.state.graphics.viewport
        view_s = viewport.render_s if viewport is not None else 0.0
        # The CPU clock only for --stats, and outside the wall-clock span: on a busy
        # machine its system call is where the process is put aside.
        c0 = time.thread_time() if self.options.stats else 0.0
        t0 = time.perf_counter()
        self._guarded(self._before_ui)
        recover = imgui_internal.ErrorRecoveryState()
        imgui_internal.error_recovery_store_state(recover)
        try:
            self._ui()
        except Exception as exc:  # never a crash or a frozen window: a banner instead
            imgui_internal.error_recovery_try_to_recover_state(recover)
            self._report(exc)
        self._guarded(self._after_ui)  # input, shortcuts, idle, exit: even if drawing failed
        t1 = time.perf_counter()
        c1 = time.thread_time() if self.options.stats else 0.0
        interval = (t0 - self.last_frame_t) * 1e3
        self.last_frame_t = t0
        if self.options.stats and self.frames > 2:
            view_ms = ((viewport.render_s - view_s) * 1e3) if viewport is not None else 0.0
            self.frame_log.append((interval, (t1 - t0) * 1e3, self._phase(), view_ms,
                                   (c1 - c0) * 1e3))
        self.frames += 1

    def _guarded(self, step: Callable[[], None]) -> None:
        try:
            step()
        except Exception as exc:
            self._report(exc)

    def before_swap(self) -> None:
        if not self.shot_pending:
            return
        self.shot_pending = False
        self.shot_done = True
        try:
            self._save_screenshot()
        except Exception as exc:
            self._report(exc, "screenshot failed")

    def before_exit(self) -> None:
        st = self.state
        st.stop_recording()
        if self.tablet is not None:
            self.tablet.close()
        if self.options.stats:
            self._write_stats()

    # -- the frame -----------------------------------------------------------------------
    def _before_ui(self) -> None:
        st = self.state
        if self.options.fullscreen:  # the screen's size is known once the window is up
            factor = round(imgui.get_io().display_size.y / 1000.0, 3)
            if factor > 0 and factor != self.screen_factor:
                self._apply_style(factor)
        now = time.perf_counter()
        dt = min(0.1, now - (self.prev_update_t if self.prev_update_t is not None else now))
        self.prev_update_t = now
        st.update(dt)
        if self.replay is not None:
            for ev in self.replay.next_events(st.busy):
                st.handle(ev)
            st.screen.replay_progress = (None if self.replay.finished
                                         else (self.replay.position, len(self.replay.events)))
        feed = self.pointer_feed
        if (feed is not None and not feed.started and st.screen.canvas is not None
                and self._library_ready()):
            feed.start(lambda: st.screen.canvas)
        self._input()  # before drawing, so a stroke shows in the frame it was drawn
        runner = hello_imgui.get_runner_params()
        # Render continuously while anything moves; idle (low fps) otherwise.
        runner.fps_idling.enable_idling = not (
            self.replay is not None or st.busy
            or st.motions.playback is not None or bool(self.options.stats)
            or st.screen.canvas_active)

    def _ui(self) -> None:
        vp = imgui.get_main_viewport()
        imgui.set_next_window_pos(vp.work_pos)
        imgui.set_next_window_size(vp.work_size)
        flags = (imgui.WindowFlags_.no_decoration | imgui.WindowFlags_.no_move
                 | imgui.WindowFlags_.no_saved_settings | imgui.WindowFlags_.no_bring_to_front_on_focus
                 | imgui.WindowFlags_.no_scrollbar | imgui.WindowFlags_.no_scroll_with_mouse)
        imgui.begin("##sketchmo", None, flags)
        self._layout()
        imgui.end()

    def _after_ui(self) -> None:
        self._shortcuts()
        self.state.apply_intents()
        self._idle()
        self._headless()

    def _layout(self) -> None:
        if self.frames == _FAULT_FRAME:  # tests: prove a failing frame becomes a banner
            raise RuntimeError("injected fault (SKETCHMO_GUI_FAULT_FRAME)")
        st = self.state
        layout = st.screen.layout
        layout["texts"], layout["panels"], layout["cells"] = [], {}, []
        banner_top = imgui.get_cursor_pos_y()
        status.banner(st)
        # The arrangement (the strip under the canvas or the results; the right column's
        # panels stacked or tabbed) is chosen as if no message were shown: one coming or
        # going shrinks the panels, it does not rearrange them.
        banner_h = imgui.get_cursor_pos_y() - banner_top
        avail = imgui.get_content_region_avail()
        footer_h = self.footer_h or imgui.get_frame_height_with_spacing() * 2 + 14
        main_h = max(200.0, avail.y - footer_h)
        left_w = min(max(avail.x * 0.40, 420.0), avail.x - 420.0)
        spacing = imgui.get_style().item_spacing
        line = imgui.get_text_line_height()
        # Left column: guide, canvas, buttons and messages (and the key-posture strip).
        imgui.begin_child("##left", vec2(left_w, main_h), 0, imgui.WindowFlags_.no_scrollbar)
        report_panel(layout, "left")
        canvas.guide(st)
        controls_h = (imgui.get_frame_height() * 1.25 + spacing.y * 2
                      + imgui.get_text_line_height_with_spacing() * canvas.MESSAGE_ROWS)
        if not canvas.controls_fit_one_row(imgui.get_content_region_avail().x):
            controls_h += imgui.get_frame_height() * 1.25 + spacing.y  # room for a 2nd row
        # The strip (thumbnails and a row of buttons) goes under the canvas only where
        # the canvas stays large: not on a kiosk's or a laptop's short screen, where it
        # goes under the results.
        strip_under_h = max(line * 12.5, main_h * 0.27)
        canvas_over_strip = (imgui.get_content_region_avail().y + banner_h - controls_h
                             - spacing.y - strip_under_h)
        strip_right = (self.options.fullscreen
                       or canvas_over_strip < st.settings.strip_under_min_canvas_px)
        strip_h = strip_under_h if not strip_right else max(line * 10.0, main_h * 0.24)
        layout["strip_under_canvas"] = not strip_right
        below = controls_h + spacing.y + (0.0 if strip_right else strip_h)
        canvas_h = max(100.0, imgui.get_content_region_avail().y - below)
        frame = canvas.gui(st, (imgui.get_content_region_avail().x, canvas_h))
        st.screen.canvas, st.screen.canvas_active = frame.view, frame.active
        canvas.controls(st)
        if not strip_right:
            imgui.set_cursor_pos_y(max(imgui.get_cursor_pos_y(), main_h - strip_h))
            strip.gui(st, strip_h - spacing.y)
        imgui.end_child()
        imgui.same_line()
        # Right column: candidate grid above, results and playback below (and the strip).
        imgui.begin_child("##right", vec2(0, main_h), 0, imgui.WindowFlags_.no_scrollbar)
        right_w = imgui.get_content_region_avail().x
        rest_h = main_h - (strip_h + spacing.y if strip_right else 0.0)
        layout["right_tabs"] = None
        if tabs.stacked_fits(st, right_w, rest_h + banner_h):
            cand_h = rest_h * 0.5
            self._candidates_panel(right_w, cand_h)
            self._result_panel(right_w, rest_h - cand_h - spacing.y)
        else:  # too short for both: one at a time, under a row of tabs
            panel_h = rest_h - tabs.gui(st)
            if st.right_panel == CANDIDATES_PANEL:
                self._candidates_panel(right_w, panel_h)
            else:
                self._result_panel(right_w, panel_h)
        if strip_right:
            imgui.begin_child("##strip_panel", vec2(right_w, strip_h), 0,
                              imgui.WindowFlags_.no_scrollbar)
            report_panel(layout, "strip")
            strip.gui(st, strip_h - spacing.y)
            imgui.end_child()
        imgui.end_child()
        imgui.separator()
        top = imgui.get_cursor_screen_pos().y
        imgui.begin_group()
        library_panel.gui(st)
        status.gui(st)
        imgui.end_group()
        x0 = imgui.get_window_pos().x
        layout["panels"]["footer"] = [round(x0, 1), round(top, 1),
                                      round(x0 + imgui.get_window_size().x, 1),
                                      round(imgui.get_item_rect_max().y, 1)]
        # Next frame's room for it: what it took (plus the separator and spacing).
        self.footer_h = imgui.get_item_rect_max().y - top + spacing.y * 2 + 6

    def _candidates_panel(self, w: float, h: float) -> None:
        imgui.begin_child("##candidates", vec2(w, h), imgui.ChildFlags_.borders,
                          imgui.WindowFlags_.no_scrollbar)
        report_panel(self.state.screen.layout, "candidates")
        candidates.gui(self.state, (w, h))
        imgui.end_child()

    def _result_panel(self, w: float, h: float) -> None:
        imgui.begin_child("##result", vec2(w, h), 0, imgui.WindowFlags_.no_scrollbar)
        report_panel(self.state.screen.layout, "result")
        result.gui(self.state, (w, h))
        imgui.end_child()

    def _input(self) -> None:
        """Pen and mouse through the tablet layer into the one event handler. Every mouse
        sample queued since the last frame counts (a press on the canvas starts a
        stroke), placed with the latest frame's canvas (the layout is stable)."""
        st = self.state
        scr = st.screen
        tab = self.tablet
        queued = self.pointer.drain()
        mouse, samples = None, []
        if scr.canvas is not None and self.replay is None:
            if self.pointer_callbacks or self.pointer_feed is not None:
                samples = canvas_samples(queued, scr.canvas)
            else:  # no callbacks: the mouse as it is now, pressed = the canvas is active
                io = imgui.get_io()
                mx, my = scr.canvas.to_canvas(io.mouse_pos.x, io.mouse_pos.y)
                mouse = (mx, my, bool(scr.canvas_active))
        events = []
        if tab is not None:
            try:
                events = tab.poll(mouse, samples)
            except Exception as exc:
                self._report(exc, "tablet")
            scr.device_name = tab.device_name
            scr.device_message = tab.message
            scr.tablet_hover = tab.hover
        if self.replay is not None:
            return  # a replay owns the canvas
        for ev in events:
            st.handle(ev)
        if events:
            self.last_input = time.monotonic()

    def _shortcuts(self) -> None:
        io = imgui.get_io()
        if io.mouse_delta.x or io.mouse_delta.y or imgui.is_any_mouse_down() or io.mouse_wheel:
            self.last_input = time.monotonic()
        if io.want_text_input or self.replay is not None and not self.replay.finished:
            return
        st = self.state
        key = imgui.Key

        def pressed(*keys: imgui.Key) -> bool:
            return any(imgui.is_key_pressed(k, False) for k in keys)

        if pressed(key.z) and io.key_ctrl:
            st.request(Undo())
        elif pressed(key.delete, key.backspace):
            st.request(Clear())
        elif pressed(key.enter, key.keypad_enter, key.n) and st.session.current.strokes:
            st.request(NextPosture())
        elif pressed(key.f) and st.library.retriever is not None and not st.busy:
            st.request(Retrieve())
        elif pressed(key.e) and st.motions.playback is not None and not st.busy:
            st.request(RequestExport())
        elif pressed(key.space) and st.motions.playback is not None:
            st.request(PlayPause())
        elif pressed(key.escape) and self.options.fullscreen:
            st.request(Reset())
        else:
            return
        self.last_input = time.monotonic()

    def _idle(self) -> None:
        """Kiosk: back to a clean canvas after ``[gui] idle_timeout_s`` without input."""
        st = self.state
        timeout = float(st.settings.idle_timeout_s)
        if not self.options.fullscreen or self.replay is not None or timeout <= 0:
            return
        if time.monotonic() - self.last_input > timeout and (not st.session.empty
                                                             or st.motions.found):
            st.reset()
            self.last_input = time.monotonic()

    def _headless(self) -> None:
        """Screenshot when the replay is done (or the app is ready), then exit if asked."""
        o = self.options
        ready = self.replay.finished if self.replay is not None else self._library_ready()
        feed = self.pointer_feed
        if feed is not None and not feed.finished:
            self.fed_at = self.frames
            ready = False
        elif feed is not None and self.frames < self.fed_at + 3:
            ready = False  # a few more frames: the last samples are drained and drawn
        if not ready:
            return
        self.ready_frames += 1
        if self.done_at is None:
            self.done_at = time.monotonic()
        if o.screenshot and not self.shot_done and not self.shot_pending and self.ready_frames >= 2:
            self.shot_pending = True
        shot_ok = not o.screenshot or self.shot_done
        lingered = time.monotonic() - self.done_at >= o.linger_s
        if o.exit_after_replay and shot_ok and lingered:
            hello_imgui.get_runner_params().app_shall_exit = True

    # -- helpers ---------------------------------------------------------------------------
    def _library_ready(self) -> bool:
        st = self.state
        return st.library.job is not None and st.library.job.done and not st.busy

    def _phase(self) -> str:
        st = self.state
        if st.motions.playback is not None and st.motions.playback.playing:
            shown = st.current_results(st.session.grid_posture())
            return "playing+%d" % (len(shown.candidates) if shown is not None else 0)
        if st.session.empty and not st.busy:
            return "idle"
        return "active"

    def _report(self, exc: BaseException, what: str = "internal error") -> None:
        text = f"{what}: {type(exc).__name__}: {exc}"
        if text not in self.errors_seen:  # one line on stderr; the details in a log file
            self.errors_seen.add(text)
            where = log_exception(exc, text)
            print(f"sketchmo: {text}{where}", file=sys.stderr)
        self.state.banner.add(text, "error")

    def _save_screenshot(self) -> None:
        from sketchmo.app.gui.screenshot import read_back_buffer, write_png

        path = Path(self.options.screenshot)
        path.parent.mkdir(parents=True, exist_ok=True)
        img = read_back_buffer()
        write_png(path, img)
        thumbnails = self.state.graphics.thumbnails
        side = {"size": [img.shape[1], img.shape[0]], "layout": self.state.screen.layout,
                "display_size": [imgui.get_io().display_size.x, imgui.get_io().display_size.y],
                # How mouse samples reach the canvas: every one the window system delivers,
                # or the mouse as it is once a frame (no GLFW callbacks).
                "mouse_input": "callbacks" if self.pointer_callbacks else "per-frame",
                "state": describe_state(self.state),
                "thumbnails_rendered": thumbnails.rendered if thumbnails else 0}
        Path(f"{path}.json").write_text(json.dumps(side, indent=1))

    def _write_stats(self) -> None:
        import numpy as np

        phases: dict[str, dict[str, float]] = {}
        for phase in sorted({row[2] for row in self.frame_log}):
            rows = np.array([(i, w, v, c) for i, w, p, v, c in self.frame_log if p == phase])
            iv, wk, vw, cpu = rows.T
            phases[phase] = {"frames": int(len(iv)), "interval_ms_median": float(np.median(iv)),
                             "interval_ms_p95": float(np.percentile(iv, 95)),
                             "work_ms_median": float(np.median(wk)),
                             "work_ms_p95": float(np.percentile(wk, 95)),
                             "viewport_ms_median": float(np.median(vw)),
                             "viewport_ms_p95": float(np.percentile(vw, 95)),
                             "work_cpu_ms_median": float(np.median(cpu)),
                             "work_cpu_ms_p95": float(np.percentile(cpu, 95))}
        gfx = self.state.graphics
        search = self.state.posture_search
        out = {"phases": phases, "candidate_latency_ms": search.candidate_latencies_ms,
               "stroke_update_ms": search.stroke_update_ms,
               "thumbnails_rendered": gfx.thumbnails.rendered if gfx.thumbnails else 0,
               "viewport_renders": gfx.viewport.renders if gfx.viewport else 0,
               "gl_renderer": self.gl_renderer,
               "state": describe_state(self.state)}
        Path(self.options.stats).write_text(json.dumps(out, indent=1))


def run(cfg: dict[str, Any], options: Options) -> int:
    """Open the window and run until it is closed (or the replay is done, if asked)."""
    app = App(cfg, options)
    settings = app.state.settings
    rp = hello_imgui.RunnerParams()
    rp.app_window_params.window_title = "sketchmo - find motion by sketching"
    rp.app_window_params.window_geometry.size = (int(settings.width), int(settings.height))
    if options.fullscreen:
        rp.app_window_params.window_geometry.full_screen_mode = \
            hello_imgui.FullScreenMode.full_monitor_work_area
    rp.imgui_window_params.default_imgui_window_type = \
        hello_imgui.DefaultImGuiWindowType.no_default_window
    rp.imgui_window_params.show_menu_bar = False
    rp.imgui_window_params.show_status_bar = False
    rp.fps_idling.enable_idling = False
    # The window itself needs no multisampling (imgui antialiases its own shapes); the
    # 3D views are multisampled offscreen. On software GL this halves the frame time.
    gl_options = hello_imgui.OpenGlOptions()
    gl_options.anti_aliasing_samples = int(settings.window_msaa_samples)
    rp.renderer_backend_options.open_gl_options = gl_options
    rp.ini_disable = True  # no imgui.ini left in the working folder
    rp.callbacks.post_init_add_platform_backend_callbacks = app.add_input_callbacks
    rp.callbacks.post_init = app.post_init
    rp.callbacks.show_gui = app.show_gui
    rp.callbacks.before_swap = app.before_swap
    rp.callbacks.before_exit = app.before_exit
    hello_imgui.run(rp)
    return 0
