"""The sketching session: key postures edited by stroke-log events (no GUI code here).

:class:`SketchSession` applies the events documented in :mod:`sketchmo.core.strokelog`
(pen samples and the GUI's edits) with the same meaning the log reader gives them, so
``read_stroke_log(recorded).postures`` is what the window showed. Every event the app
handles -- from the tablet, the mouse, a button, a shortcut or a replayed log -- goes
through :meth:`SketchSession.apply`; the app records it first (see ``state.py``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sketchmo.core.body import STROKES
from sketchmo.core.strokelog import EDIT_TYPES, PEN_TYPES, Stroke

#: Strokes that make a complete posture.
N_STROKES = len(STROKES)


@dataclass(eq=False)
class Posture:
    """One key posture being drawn (identity matters: the current one follows moves).

    Attributes
    ----------
    strokes : list of Stroke
    selected : list of int or None
        Candidate ranks the user picked (``select_candidates``), forgotten on redraw.
    version : int
        Bumped on every stroke change, so derived data (labels, candidates) knows when
        it is stale.
    """

    strokes: list[Stroke] = field(default_factory=list)
    selected: list[int] | None = None
    version: int = 0

    def touch(self) -> None:
        self.version += 1
        self.selected = None

    @property
    def complete(self) -> bool:
        return len(self.strokes) >= N_STROKES


def _finite(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _is_index(v: Any, n: int) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and 0 <= v < n


class SketchSession:
    """Key postures and the stroke being drawn.

    Attributes
    ----------
    postures : list of Posture
        In order; the last one may be the empty posture being started.
    current : Posture
        The posture strokes go to.
    open_stroke : list of (x, y, t, p) or None
        Samples of the stroke being drawn.
    notes : list of str
        Events that could not be applied (shown to the user, never raised).
    """

    def __init__(self) -> None:
        self.postures: list[Posture] = [Posture()]
        self.current: Posture = self.postures[0]
        self.open_stroke: list[tuple[float, float, float, float]] | None = None
        self.notes: list[str] = []

    # -- queries -------------------------------------------------------------------------
    @property
    def current_index(self) -> int:
        return self.postures.index(self.current)

    @property
    def next_stroke(self) -> int:
        """0-based index (into :data:`STROKES`) of the stroke to draw next (may be 5+)."""
        return len(self.current.strokes) + (1 if self.open_stroke is not None else 0)

    def drawn_postures(self) -> list[Posture]:
        """Postures with at least one stroke, in order (what a reader of the log keeps)."""
        return [p for p in self.postures if p.strokes]

    def open_points(self) -> np.ndarray:
        """The open stroke's samples as an (n, 4) array of x, y, t, p."""
        if not self.open_stroke:
            return np.zeros((0, 4))
        return np.asarray(self.open_stroke, float)

    @property
    def empty(self) -> bool:
        return not any(p.strokes for p in self.postures) and self.open_stroke is None

    # -- events --------------------------------------------------------------------------
    def apply(self, ev: dict) -> str | None:
        """Apply one event. Returns its type when it changed the postures, else None.

        Impossible events (a ``move`` with no ``down``, an index out of range) are
        ignored with a note, as the log reader does.
        """
        kind = ev.get("type")
        if kind in PEN_TYPES:
            return self._pen(ev)
        if kind in EDIT_TYPES:
            return self._edit(ev)
        return None

    def _note(self, text: str) -> None:
        self.notes.append(text)
        del self.notes[:-20]

    def _pen(self, ev: dict) -> str | None:
        kind = ev["type"]
        if kind == "down":
            self._close()
            self.open_stroke = []
        elif self.open_stroke is None:
            return None  # a move/up with no down (e.g. the pen left the canvas): nothing
        x, y, t, p = ev.get("x"), ev.get("y"), ev.get("t", 0.0), ev.get("p", 1.0)
        if _finite(x) and _finite(y):
            t = float(t) if _finite(t) else (self.open_stroke[-1][2] if self.open_stroke else 0.0)
            p = min(max(float(p), 0.0), 1.0) if _finite(p) else 1.0
            self.open_stroke.append((float(x), float(y), t, p))
        if kind == "up":
            self._close()
            return "stroke"
        return kind

    def _close(self) -> None:
        if self.open_stroke is None:
            return
        pts = self.open_stroke
        self.open_stroke = None
        if not pts:
            return
        arr = np.asarray(pts, float)
        self.current.strokes.append(Stroke(arr[:, :2].copy(), arr[:, 2].copy(), arr[:, 3].copy()))
        self.current.touch()

    def _to_fresh(self) -> None:
        if self.postures and not self.postures[-1].strokes:
            self.current = self.postures[-1]
        else:
            self.current = Posture()
            self.postures.append(self.current)

    def _edit(self, ev: dict) -> str | None:
        kind = ev["type"]
        n = len(self.postures)
        if kind == "undo":
            if self.open_stroke is not None:
                self.open_stroke = None
            elif self.current.strokes:
                self.current.strokes.pop()
                self.current.touch()
            else:
                return None
            return kind
        self._close()
        if kind == "next_posture":
            self._to_fresh()
        elif kind == "clear":
            if not self.current.strokes:
                return None
            self.current.strokes.clear()
            self.current.touch()
        elif kind == "select_posture":
            if not _is_index(ev.get("index"), n):
                self._note(f"select_posture: no posture {ev.get('index')!r}")
                return None
            self.current = self.postures[ev["index"]]
        elif kind == "delete_posture":
            if not _is_index(ev.get("index"), n):
                self._note(f"delete_posture: no posture {ev.get('index')!r}")
                return None
            gone = self.postures.pop(ev["index"])
            if gone is self.current or not self.postures:
                self._to_fresh()
        elif kind == "move_posture":
            i, j = ev.get("from"), ev.get("to")
            if not (_is_index(i, n) and _is_index(j, n)):
                self._note(f"move_posture: cannot move {i!r} to {j!r}")
                return None
            self.postures.insert(j, self.postures.pop(i))
        elif kind == "select_candidates":
            ranks = ev.get("candidates")
            if not _is_index(ev.get("posture"), n) or not isinstance(ranks, list) or not all(
                    isinstance(r, int) and not isinstance(r, bool) and r >= 0 for r in ranks):
                self._note("select_candidates: bad posture or ranks")
                return None
            self.postures[ev["posture"]].selected = list(ranks)
        return kind
