"""Pen input for the GUI: the hidapi backend (the only place hidapi is imported, and only
when asked), a device thread with hot-plug, and the mouse fallback.

The GUI makes one :class:`TabletInput` and, every frame, calls ``poll(mouse_samples=...)``
with the mouse samples the window system delivered since the last frame (each with its
own time) to get the stroke events of that frame (``{"type", "t", "x", "y", "p"}`` dicts
in canvas pixels) and reads ``device_name`` (tablet name or ``"mouse"``) and ``message``
(a one-line status for the user, or None) for the status bar. Pen reports are queued by
the device thread as they arrive, each timed then, so a slow frame loses none either.

- A background thread owns the device: it scans for a tablet every
  ``[tablet] rescan_interval_s`` (:mod:`~sketchmo.app.tablet.discovery`), opens it
  (:mod:`~sketchmo.app.tablet.opening`: descriptor, quirks, init reports), reads
  reports into a queue, and on a read error (unplugged) reports the loss and goes back to
  scanning. So unplugging mid-stroke ends the stroke at its last point and falls back to
  the mouse; plugging in again resumes the tablet.
- hidapi is imported lazily: without the package or its shared library the app runs on
  the mouse, with one message saying why.
- A device hidapi cannot open for lack of permission gives one message on how to grant it
  (a udev rule on Linux), then the mouse.

Backends (``[tablet] backend``): ``"hidraw"`` (Linux: cython-hidapi's hidraw module; the
kernel drivers stay bound, so hid-uclogic and wacom do their mode switches, but indexed
strings cannot be read), ``"hid"`` (the default module: libusb on Linux, which detaches
the kernel driver but can read Huion's string descriptor 200; native elsewhere), or
``"auto"`` (hidraw on Linux, else hid).

Tests drive all of this with a fake backend whose device objects replay real recorded
reports (see tests/test_tablet_device.py): the backend and clock are constructor
arguments, nothing else is stubbed.
"""
from __future__ import annotations

import importlib
import queue
import sys
import threading
import time
from typing import Any, Callable, Sequence

from sketchmo.app.tablet.backend import Backend
from sketchmo.app.tablet.discovery import find_tablet, list_devices, parse_device_setting
from sketchmo.app.tablet.errors import PenError, TabletOpenError
from sketchmo.app.tablet.opening import OpenTablet, open_tablet
from sketchmo.app.tablet.quirks import load_quirks
from sketchmo.app.tablet.settings import BACKEND_CHOICES, tablet_settings
from sketchmo.app.tablet.strokes import CanvasMapping, StrokeBuilder

__all__ = ["TabletInput", "load_backend", "BACKEND_CHOICES"]

#: How long close() waits for the device thread: a few read timeouts, at most.
THREAD_JOIN_TIMEOUT_S = 2.0


def load_backend(choice: str) -> tuple[Backend | None, str]:
    """Import hidapi.

    Parameters
    ----------
    choice : str
        ``"auto"``, ``"hidraw"`` or ``"hid"``.

    Returns
    -------
    (Backend or None, str)
        The backend, or None and a one-line reason (package or library missing).
    """
    if choice not in BACKEND_CHOICES:
        return None, f"[tablet] backend must be \"auto\", \"hidraw\" or \"hid\", not {choice!r}"
    order = {"auto": ["hidraw", "hid"] if sys.platform.startswith("linux") else ["hid"],
             "hidraw": ["hidraw"], "hid": ["hid"]}[choice]
    reasons = []
    for name in order:
        try:
            module = importlib.import_module(name)
        except (ImportError, OSError) as exc:  # no package, or its shared library is missing
            reasons.append(f"{name}: {exc}")
            continue
        if not (hasattr(module, "enumerate") and hasattr(module, "device")):
            reasons.append(f"{name}: not cython-hidapi (pip install hidapi)")
            continue
        return Backend.from_module(module, name), ""
    return None, "hidapi is not usable (" + "; ".join(reasons) + ")"


# --- the GUI-facing input -------------------------------------------------------------------

_SAMPLE, _CONNECTED, _DISCONNECTED, _MESSAGE = "sample", "connected", "disconnected", "message"


class TabletInput:
    """Pen input for the GUI, with the mouse as fallback.

    Parameters
    ----------
    config : dict
        The app config (:func:`sketchmo.core.config.load_config`); its ``[tablet]`` table
        is read as :class:`~sketchmo.app.tablet.settings.TabletSettings` (a bad value is a
        message, and the shipped default is used).
    canvas : tuple
        ``(width, height)`` of the canvas in pixels, or a rect ``(x, y, width, height)``
        (only the size matters: events are in canvas pixels, origin top-left).
    backend : Backend, None or "config"
        ``"config"`` imports hidapi per ``[tablet] backend``; None = no tablet support;
        tests pass a fake.
    clock : callable
        Seconds, for event times (default ``time.monotonic``).
    start : bool
        Start the device thread now.

    Attributes
    ----------
    device_name : str
        The tablet's name, or ``"mouse"``.
    message : str or None
        The latest one-line status for the user (connected, disconnected, no permission, …).
    messages : list of str
        Every message so far, oldest first.
    """

    def __init__(self, config: dict[str, Any], canvas: tuple[float, ...], *,
                 backend: Backend | None | str = "config",
                 clock: Callable[[], float] = time.monotonic, start: bool = True) -> None:
        tab, notes = tablet_settings(config)
        self.settings = tab
        self.clock = clock
        self.device_name = "mouse"
        self.message: str | None = None
        self.messages: list[str] = []
        self._queue: queue.Queue = queue.Queue()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._tablet_connected = False
        self._aspect = 1.0
        for note in notes:
            self._say(note)
        self.gamma = tab.pressure_gamma
        self.mouse_pressure = tab.mouse_pressure
        self.rescan_interval_s = tab.rescan_interval_s
        self.read_timeout_ms = tab.read_timeout_ms
        self._width, self._height = self._size_of(canvas)
        self._builder = StrokeBuilder(CanvasMapping.keep_aspect(1.0, self._width, self._height), self.gamma)
        self._mouse_active = False
        self._mouse_prev_down = False
        self._mouse_last: tuple[float, float] | None = None

        try:
            self._mode, self._forced = parse_device_setting(tab.device)
        except ValueError as exc:
            self._say(f"{exc}; using the mouse")
            self._mode, self._forced = "mouse", None
        if self._mode == "mouse":
            self._backend = None
            return
        try:
            self._quirks = load_quirks(tab.quirks or None)
        except PenError as exc:
            self._say(f"{exc}; using the built-in quirks")
            self._quirks = load_quirks(None)
        if backend == "config":
            backend, reason = load_backend(tab.backend)
            if backend is None:
                self._say(f"{reason}; using the mouse")
        self._backend = backend
        if self._backend is not None and start:
            self.start()

    # -- lifecycle ---------------------------------------------------------------------
    def start(self) -> None:
        """Start the device thread (done by the constructor unless ``start=False``)."""
        if self._backend is None or self._thread is not None:
            return
        self._thread = threading.Thread(target=self._run, name="sketchmo-tablet", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the device thread and close the tablet."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=THREAD_JOIN_TIMEOUT_S)
            self._thread = None

    def __enter__(self) -> "TabletInput":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- GUI side ---------------------------------------------------------------------
    @staticmethod
    def _size_of(canvas: tuple[float, ...]) -> tuple[float, float]:
        if len(canvas) == 4:
            return float(canvas[2]), float(canvas[3])
        if len(canvas) == 2:
            return float(canvas[0]), float(canvas[1])
        raise ValueError(f"canvas must be (width, height) or (x, y, width, height), not {canvas!r}")

    def set_canvas(self, canvas: tuple[float, ...]) -> None:
        """The canvas changed size; the mapping follows (an open stroke keeps going)."""
        self._width, self._height = self._size_of(canvas)
        self._builder.mapping = CanvasMapping.keep_aspect(self._aspect, self._width, self._height)

    @property
    def connected(self) -> bool:
        """A tablet is open and being read."""
        return self._tablet_connected

    @property
    def hover(self) -> tuple[float, float] | None:
        """Pen position in canvas px while it hovers or draws, else None (draw a cursor)."""
        return self._builder.hover

    def _say(self, text: str) -> None:
        self.message = text
        self.messages.append(text)

    def poll(self, mouse: tuple[float, float, bool] | None = None,
             mouse_samples: Sequence[tuple[float, float, bool, float]] = ()
             ) -> list[dict[str, Any]]:
        """The stroke events since the last call. Call once per frame.

        Parameters
        ----------
        mouse : (x, y, left_button_down), optional
            The mouse in canvas pixels now (timed by the clock). It draws when no tablet is
            connected, and also when one is but its pen is out of range (with the kernel
            driver bound, the pen moves the system pointer too; its clicks must not draw
            twice).
        mouse_samples : sequence of (x, y, left_button_down, t)
            Every mouse sample since the last call, oldest first, each with its own time
            (canvas pixels, seconds of the clock): the GUI queues them as the window
            system delivers them, so a slow frame loses none. Taken after ``mouse``.

        Returns
        -------
        list of dict
            ``{"type": "down"|"move"|"up", "t": s, "x": px, "y": px, "p": 0..1}``, in order.
        """
        events: list[dict[str, Any]] = []
        while True:
            try:
                kind, payload = self._queue.get_nowait()
            except queue.Empty:
                break
            if kind == _SAMPLE:
                if not self._mouse_active:
                    events.extend(self._builder.feed(payload))
            elif kind == _CONNECTED:
                name, aspect, notes = payload
                self._tablet_connected = True
                self.device_name = name
                self._aspect = aspect
                self._builder = StrokeBuilder(CanvasMapping.keep_aspect(aspect, self._width, self._height), self.gamma)
                self._say(f"tablet: {name}" + (f" ({'; '.join(notes)})" if notes else ""))
            elif kind == _DISCONNECTED:
                events.extend(self._builder.finish())  # the stroke ends at its last point
                self._builder.hover = None
                self._tablet_connected = False
                self.device_name = "mouse"
                self._say(f"tablet {payload} disconnected; using the mouse")
            elif kind == _MESSAGE:
                self._say(payload)
        if mouse is not None:
            events.extend(self._mouse(mouse, self.clock()))
        for x, y, down, t in mouse_samples:
            events.extend(self._mouse((x, y, down), float(t)))
        return events

    def _mouse(self, mouse: tuple[float, float, bool], t: float) -> list[dict[str, Any]]:
        x, y, down = float(mouse[0]), float(mouse[1]), bool(mouse[2])
        pressed = down and not self._mouse_prev_down
        self._mouse_prev_down = down
        inside = 0.0 <= x <= self._width and 0.0 <= y <= self._height
        x = min(max(x, 0.0), self._width)
        y = min(max(y, 0.0), self._height)
        p = self.mouse_pressure
        if self._mouse_active:
            if not down:
                self._mouse_active = False
                return [{"type": "up", "t": t, "x": x, "y": y, "p": p}]
            # Off the canvas the stroke is not drawn: pressed onto the edge, a leg that
            # overshoots the bottom would grow a foot along it.
            if inside and (x, y) != self._mouse_last:
                self._mouse_last = (x, y)
                return [{"type": "move", "t": t, "x": x, "y": y, "p": p}]
            return []
        pen_busy = self._tablet_connected and (self._builder.active or self._builder.hover is not None)
        if pressed and inside and not pen_busy:
            self._mouse_active = True
            self._mouse_last = (x, y)
            return [{"type": "down", "t": t, "x": x, "y": y, "p": p}]
        return []

    # -- device thread -------------------------------------------------------------------
    def _run(self) -> None:
        said: set[str] = set()  # each message once: no nagging on every rescan

        def say(text: str) -> None:
            if text not in said:
                said.add(text)
                self._queue.put((_MESSAGE, text))

        while not self._stop.is_set():
            tablet = self._connect(say)
            if tablet is None:
                self._stop.wait(self.rescan_interval_s)
                continue
            self._queue.put((_CONNECTED, (tablet.name, tablet.decoder.aspect, tablet.notes)))
            said.clear()  # after a (re)connection, problems are news again
            self._read_until_gone(tablet, say)
            tablet.close()
            self._queue.put((_DISCONNECTED, tablet.name))

    def _connect(self, say: Callable[[str], None]) -> OpenTablet | None:
        try:
            infos = list_devices(self._backend, self._quirks)
        except Exception as exc:  # a backend failing to enumerate must not kill the thread
            say(f"cannot list HID devices ({exc}); using the mouse")
            return None
        groups = find_tablet(infos, self._forced)
        if not groups and self._forced is not None:
            say(f"tablet {self._forced[0]:04x}:{self._forced[1]:04x} ([tablet] device) not found; using the mouse")
        for members in groups:
            try:
                return open_tablet(self._backend, members, self._quirks)
            except TabletOpenError as exc:
                say(str(exc) if exc.permission else f"{exc}; using the mouse")
        return None

    def _read_until_gone(self, tablet: OpenTablet, say: Callable[[str], None]) -> None:
        decode = tablet.decoder.decode
        while not self._stop.is_set():
            try:
                data = tablet.read(self.read_timeout_ms)
            except (OSError, ValueError):  # unplugged (hidapi: IOError / "read error")
                return
            if not data:
                continue
            try:
                sample = decode(data, self.clock())
            except Exception as exc:  # a decoder bug must not take the pen away silently
                say(f"tablet report could not be decoded ({type(exc).__name__}: {exc})")
                continue
            if sample is not None:
                self._queue.put((_SAMPLE, sample))
