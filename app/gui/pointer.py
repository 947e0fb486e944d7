"""Mouse input at its own rate: every cursor move and left-button change the window system
delivers is queued with its own time, whatever the frame rate, and the frame drains the
queue.

Sampling the mouse once per frame lost most of a stroke when frames were slow (a head
circle drawn in 0.85 s at 5-10 fps became 7 points). So GLFW's cursor-position and
mouse-button callbacks feed a :class:`PointerQueue` instead. They are installed through
hello_imgui's ``post_init_add_platform_backend_callbacks``, before imgui's GLFW backend
installs its own: that backend keeps ours as the "previous user callbacks" and calls them
before its own, so imgui still gets every event. (pyGLFW's ``set_*_callback`` returns the
previous callback only when pyGLFW set it, never the backend's C one, so chaining the
other way round is not possible from Python.)

GLFW runs the callbacks while it polls the window's events, once per frame: every sample
is kept, in order, but the samples of one slow frame carry times close together (the
time they were delivered; GLFW does not pass on the X server's event times). Tablet pens
do not go through here: their reports are read and timed by the tablet's own thread
(:mod:`sketchmo.app.tablet.device`).

Samples are in window coordinates (imgui's, = GLFW's screen coordinates); the frame turns
them into canvas pixels with the canvas placement of the latest frame (:func:`canvas_samples`).
"""
from __future__ import annotations

import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Callable, Sequence

from sketchmo.app.gui.screen import CanvasView

#: More samples than this between two frames (minutes of a stalled loop): the oldest go.
MAX_QUEUED = 20000


@dataclass(frozen=True, slots=True)
class PointerSample:
    """One mouse sample: where the pointer was (window coordinates), whether the left
    button was held, and when (``time.monotonic`` seconds)."""

    x: float
    y: float
    down: bool
    t: float


class PointerQueue:
    """Mouse samples from the window system's callbacks (any thread) until the frame takes
    them (:meth:`drain`).

    Parameters
    ----------
    clock : callable
        Seconds for samples not given a time (default ``time.monotonic``, the tablet's
        and the stroke log's clock).
    """

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self.clock = clock
        self._lock = threading.Lock()
        self._samples: deque[PointerSample] = deque(maxlen=MAX_QUEUED)
        self._x = self._y = 0.0
        self._down = False

    def moved(self, x: float, y: float, t: float | None = None) -> None:
        """The pointer is at (x, y) (window coordinates)."""
        with self._lock:
            self._x, self._y = float(x), float(y)
            self._samples.append(PointerSample(self._x, self._y, self._down,
                                               self.clock() if t is None else float(t)))

    def button(self, down: bool, t: float | None = None, at: tuple[float, float] | None = None
               ) -> None:
        """The left button went down or up, where the pointer last was (or ``at``)."""
        with self._lock:
            if at is not None:
                self._x, self._y = float(at[0]), float(at[1])
            self._down = bool(down)
            self._samples.append(PointerSample(self._x, self._y, self._down,
                                               self.clock() if t is None else float(t)))

    def drain(self) -> list[PointerSample]:
        """Every sample since the last call, oldest first."""
        with self._lock:
            out = list(self._samples)
            self._samples.clear()
        return out


def canvas_samples(samples: Sequence[PointerSample], view: CanvasView
                   ) -> list[tuple[float, float, bool, float]]:
    """Samples in canvas pixels: ``(x, y, down, t)`` for ``TabletInput.poll``."""
    out = []
    for s in samples:
        x, y = view.to_canvas(s.x, s.y)
        out.append((x, y, s.down, s.t))
    return out


def install_glfw_callbacks(queue: PointerQueue) -> bool:
    """Feed ``queue`` from the GLFW window hello_imgui made (call from
    ``post_init_add_platform_backend_callbacks``). Returns False when there is no GLFW
    window to listen to (another backend): the caller falls back to per-frame sampling."""
    try:
        import glfw  # imgui_bundle points pyGLFW at its own GLFW library
        from imgui_bundle import glfw_utils, hello_imgui

        if not hello_imgui.get_glfw_window_address():
            return False
        window = glfw_utils.glfw_window_hello_imgui()
    except Exception:  # no pyGLFW, or not the GLFW backend
        return False

    def on_cursor(_window: Any, x: float, y: float) -> None:
        queue.moved(x, y)

    def on_button(_window: Any, button: int, action: int, _mods: int) -> None:
        if button == glfw.MOUSE_BUTTON_LEFT and action in (glfw.PRESS, glfw.RELEASE):
            queue.button(action == glfw.PRESS)

    x, y = glfw.get_cursor_pos(window)
    queue.moved(x, y)
    glfw.set_cursor_pos_callback(window, on_cursor)
    glfw.set_mouse_button_callback(window, on_button)
    return True


class PointerFeed:
    """Test hook: feeds a stroke log's pen events into a :class:`PointerQueue` from a
    thread, at the log's own pace and in window coordinates, as the GLFW callbacks would.

    The app starts one when ``SKETCHMO_GUI_POINTER_LOG`` names a log (with
    ``SKETCHMO_GUI_FRAME_SLEEP_MS`` slowing its frames, tests check that every sample is
    recorded). Each sample keeps the log's time, shifted to the moment the feed starts.

    Parameters
    ----------
    events : list of dict
        Stroke-log events; only ``down`` / ``move`` / ``up`` are fed.
    queue : PointerQueue
    """

    def __init__(self, events: Sequence[dict], queue: PointerQueue) -> None:
        self.events = [ev for ev in events if ev.get("type") in ("down", "move", "up")]
        self.queue = queue
        self._thread: threading.Thread | None = None
        self._done = threading.Event()

    @property
    def started(self) -> bool:
        return self._thread is not None

    @property
    def finished(self) -> bool:
        return self._done.is_set()

    def start(self, view_of: Callable[[], CanvasView]) -> None:
        """Feed the events, each placed on the canvas where the latest frame drew it
        (``view_of()``): a banner that comes or goes moves the canvas, and a pen held at
        a canvas point stays on that point."""
        self._thread = threading.Thread(target=self._run, args=(view_of,), name="sketchmo-feed",
                                        daemon=True)
        self._thread.start()

    def _run(self, view_of: Callable[[], CanvasView]) -> None:
        try:
            if not self.events:
                return
            view = view_of()
            t0, first = time.monotonic(), float(self.events[0]["t"])
            for ev in self.events:
                t = t0 + float(ev["t"]) - first
                time.sleep(max(0.0, t - time.monotonic()))
                view = view_of() or view
                x, y = (float(v) for v in view.to_screen((float(ev["x"]), float(ev["y"]))))
                if ev["type"] == "move":
                    self.queue.moved(x, y, t)
                else:
                    self.queue.button(ev["type"] == "down", t, at=(x, y))
        finally:
            self._done.set()
