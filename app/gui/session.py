"""The sketching session: key postures edited by stroke-log events (no GUI code here).

:class:`SketchSession` is the engine's :class:`~sketchmo.core.io.strokelog.PostureEditor` —
the same interpreter the log reader uses, so ``read_stroke_log(recorded).postures`` is
what the window showed — plus the few queries the panels ask. Every event the app
handles (tablet, mouse, button, shortcut, replayed log) goes through
:meth:`SketchSession.apply`; the app records it first (see ``state.py``).
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.io.strokelog import EditedPosture, PostureEditor

#: A key posture being drawn.
Posture = EditedPosture

__all__ = ["Posture", "SketchSession"]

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

    def open_points(self) -> np.ndarray:
        """The open stroke's samples as an (n, 4) array of x, y, t, p."""
        if not self.open_pts:
            return np.zeros((0, 4))
        return np.asarray(self.open_pts, float)

    @property
    def empty(self) -> bool:
        return not any(p.strokes for p in self.postures) and self.open_pts is None
