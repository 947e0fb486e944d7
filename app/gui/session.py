"""The sketching session: key postures edited by stroke-log events, and the log they are
recorded to (no GUI code here).

:class:`SketchSession` is the engine's :class:`~sketchmo.core.io.strokelog.PostureEditor` —
the same interpreter the log reader uses, so ``read_stroke_log(recorded).postures`` is
what the window showed — plus the few queries the panels ask. Every event the app
handles (tablet, mouse, button, shortcut, replayed log) goes through
:meth:`SketchSession.apply`; the app writes it to the :class:`Recording` first (see
``AppState.handle``).
"""
from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

from sketchmo.core.io.strokelog import (EditedPosture, PostureEditor, StrokeLogError,
                                        StrokeLogWriter)

from sketchmo.app.gui.banner import Banner

#: A key posture being drawn.
Posture = EditedPosture

__all__ = ["Posture", "Recording", "SketchSession"]

#: Editor warnings worth telling the user: a GUI action that named something not there.
#: (A move outside a stroke — the pen left the canvas — or undo on nothing is routine.)
_SHOWN = ("bad index", "bad candidates")


#: Notes kept until the frame loop moves them to the banner (a replay can feed many events
#: in one frame; the banner shows only its last few lines anyway).
_MAX_NOTES = 20


class _Notes:
    """Keeps the editor's user-worthy warnings for the banner."""

    def __init__(self) -> None:
        self.lines: list[str] = []

    def add(self, kind: str, message: str) -> None:
        if kind in _SHOWN:
            self.lines.append(message.removeprefix("line 0: "))
            del self.lines[:-_MAX_NOTES]


class SketchSession(PostureEditor):
    """Key postures and the stroke being drawn.

    Attributes (besides :class:`PostureEditor`'s)
    ---------------------------------------------
    notes : list of str
        Events that could not be applied (shown to the user, never raised).
    """

    def __init__(self) -> None:
        self._notes = _Notes()
        super().__init__(self._notes)

    @property
    def notes(self) -> list[str]:
        return self._notes.lines

    @property
    def current_index(self) -> int:
        return self.postures.index(self.current)

    def drawn_postures(self) -> list[EditedPosture]:
        """Postures with at least one stroke, in order (what a reader of the log keeps)."""
        return [p for p in self.postures if p.strokes]

    def grid_posture(self) -> EditedPosture | None:
        """The posture whose candidates the grid shows: the current one, or while a new
        one is still empty, the last drawn one before it."""
        if self.current.strokes:
            return self.current
        return next((p for p in reversed(self.postures[:self.current_index]) if p.strokes), None)

    def open_points(self) -> np.ndarray:
        """The open stroke's samples as an (n, 4) array of x, y, t, p."""
        if not self.open_pts:
            return np.zeros((0, 4))
        return np.asarray(self.open_pts, float)

    @property
    def empty(self) -> bool:
        return not any(p.strokes for p in self.postures) and self.open_pts is None


class Recording:
    """The stroke log the session is written to, one event at a time (flushed per event).

    A log that cannot be written is a banner warning, never a crash.

    Parameters
    ----------
    canvas_size : (w, h)
        The canvas the events' coordinates are in (the log's header).
    sessions_dir : Path
        Where a log goes when no path is given.
    banner : Banner

    Attributes
    ----------
    path : Path or None
        The log being written (the last one, after :meth:`stop`).
    """

    def __init__(self, canvas_size: tuple[float, float], sessions_dir: Path,
                 banner: Banner) -> None:
        self.canvas_size = canvas_size
        self.sessions_dir = sessions_dir
        self.banner = banner
        self.path: Path | None = None
        self._writer: StrokeLogWriter | None = None

    @property
    def active(self) -> bool:
        return self._writer is not None

    def _new_log_path(self) -> Path:
        """A new file in the sessions folder, named by the time (never an existing one)."""
        self.sessions_dir.mkdir(parents=True, exist_ok=True)
        stamp = time.strftime("%Y%m%d-%H%M%S")
        target = self.sessions_dir / f"session-{stamp}.jsonl"
        n = 2
        while target.exists():
            target = self.sessions_dir / f"session-{stamp}-{n}.jsonl"
            n += 1
        return target

    def start(self, path: str | os.PathLike | None = None) -> None:
        """Close the current log and start a new one (``path``, else a new file in the
        sessions folder)."""
        self.stop()
        try:
            if path is None:
                target = self._new_log_path()
            else:
                target = Path(path)
                target.parent.mkdir(parents=True, exist_ok=True)
            self._writer = StrokeLogWriter(target, self.canvas_size)
            self.path = target
        except (OSError, StrokeLogError) as exc:
            why = getattr(exc, "strerror", None) or str(exc)
            self.banner.add(f"session not recorded: cannot write {path or self.sessions_dir} "
                            f"({why})", "warning")
            self._writer, self.path = None, None

    def stop(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def write(self, event: dict) -> None:
        """Append one event (nothing while not recording)."""
        if self._writer is None:
            return
        try:
            self._writer.write(event)
        except (OSError, StrokeLogError) as exc:
            self.banner.add(f"stroke log: {exc}", "warning")
