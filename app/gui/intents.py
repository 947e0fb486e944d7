"""What a panel, a button or a shortcut asks for: one small frozen dataclass per intent.

Panels never change the state while they draw; they record an intent
(``state.request(Undo())``) that :meth:`~sketchmo.app.gui.state.AppState.apply_intents`
applies after the frame, through a table from intent type to handler.

A :class:`LoggedIntent` is a stroke-log event (the edits core's
:class:`~sketchmo.core.io.strokelog.PostureEditor` interprets, and ``retrieve`` /
``export``): it is recorded to the session's log, then applied -- the same path a replayed
log's events take. The others only change what the window shows.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import ClassVar, Union

from sketchmo.app.gui.session import Posture


# -- stroke-log events --------------------------------------------------------------------

@dataclass(frozen=True)
class LoggedIntent:
    """An intent that is a stroke-log event of type :attr:`kind`."""

    kind: ClassVar[str]

    def event(self, t: float) -> dict:
        """The log event: ``{"type": kind, "t": t, ...fields}``."""
        return {"type": self.kind, "t": t, **self.fields()}

    def fields(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Undo(LoggedIntent):
    kind: ClassVar[str] = "undo"


@dataclass(frozen=True)
class Clear(LoggedIntent):
    kind: ClassVar[str] = "clear"


@dataclass(frozen=True)
class NextPosture(LoggedIntent):
    kind: ClassVar[str] = "next_posture"


@dataclass(frozen=True)
class SelectPosture(LoggedIntent):
    """Edit posture ``index``."""

    kind: ClassVar[str] = "select_posture"
    index: int


@dataclass(frozen=True)
class DeletePosture(LoggedIntent):
    kind: ClassVar[str] = "delete_posture"
    index: int


@dataclass(frozen=True)
class MovePosture(LoggedIntent):
    """Move posture ``source`` to place ``target`` (the log's ``from`` and ``to``)."""

    kind: ClassVar[str] = "move_posture"
    source: int
    target: int

    def fields(self) -> dict:
        return {"from": self.source, "to": self.target}


@dataclass(frozen=True)
class SelectCandidates(LoggedIntent):
    """The candidate ranks the user picked for posture ``posture``."""

    kind: ClassVar[str] = "select_candidates"
    posture: int
    candidates: tuple[int, ...]

    def fields(self) -> dict:
        return {"posture": self.posture, "candidates": list(self.candidates)}


@dataclass(frozen=True)
class SwapSides(LoggedIntent):
    """Exchange left and right in posture ``posture``'s reading."""

    kind: ClassVar[str] = "swap_sides"
    posture: int


@dataclass(frozen=True)
class Retrieve(LoggedIntent):
    """Find motion: the sequence search through the drawn postures."""

    kind: ClassVar[str] = "retrieve"


@dataclass(frozen=True)
class ExportMotion(LoggedIntent):
    """Write result ``result`` as BVH to ``path`` (made by :class:`RequestExport`)."""

    kind: ClassVar[str] = "export"
    path: str
    result: int


# -- the window only ----------------------------------------------------------------------

@dataclass(frozen=True)
class RequestExport:
    """The Export button: pick the file, then log an :class:`ExportMotion`."""


@dataclass(frozen=True)
class OpenLibrary:
    """Open the folder ``path`` (None: the demo library)."""

    path: str | None


@dataclass(frozen=True)
class EditLibraryPath:
    """The library bar's folder field changed."""

    text: str


@dataclass(frozen=True)
class EditExportName:
    """The export file name field changed."""

    text: str


@dataclass(frozen=True)
class SelectResult:
    """Play found motion ``index``."""

    index: int


@dataclass(frozen=True)
class DismissMessage:
    """The banner's OK on message ``index``."""

    index: int


@dataclass(frozen=True)
class CandidatesShown:
    """Every candidate of ``posture`` is on screen (ends the latency measure)."""

    posture: Posture


@dataclass(frozen=True)
class ShowPanel:
    """A tab of a short window's right column: ``"candidates"`` or ``"motion"``."""

    panel: str


@dataclass(frozen=True)
class Reset:
    """Kiosk: a clean canvas for the next visitor."""


@dataclass(frozen=True)
class PlayPause:
    pass


@dataclass(frozen=True)
class Seek:
    """Show frame ``frame`` of the playing motion (and pause)."""

    frame: float


@dataclass(frozen=True)
class SetSpeed:
    speed: float


@dataclass(frozen=True)
class Orbit:
    """Drag in the 3D view by (dx, dy) screen pixels."""

    dx: float
    dy: float


@dataclass(frozen=True)
class Zoom:
    """Mouse wheel over the 3D view."""

    wheel: float


#: The intents that are stroke-log events, one per edit and action type of the log.
LOGGED_INTENTS: tuple[type[LoggedIntent], ...] = (
    Undo, Clear, NextPosture, SelectPosture, DeletePosture, MovePosture, SelectCandidates,
    SwapSides, Retrieve, ExportMotion)

#: Every intent a panel can record.
Intent = Union[Undo, Clear, NextPosture, SelectPosture, DeletePosture, MovePosture,
               SelectCandidates, SwapSides, Retrieve, ExportMotion, RequestExport,
               OpenLibrary, EditLibraryPath, EditExportName, SelectResult, DismissMessage,
               CandidatesShown, ShowPanel, Reset, PlayPause, Seek, SetSpeed, Orbit, Zoom]
