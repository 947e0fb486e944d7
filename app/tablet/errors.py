"""The errors of the pen-tablet layer.

Every one is a :class:`~sketchmo.core.errors.SketchmoError`: its ``str()`` is a complete
one-line message, so the CLI prints it and the GUI worker shows it as a user error, never
a traceback. The parsing errors are also ``ValueError`` (callers that read untrusted bytes
catch ``(OSError, ValueError)`` around hidapi and parsing together).
"""
from __future__ import annotations

from sketchmo.core.errors import SketchmoError

__all__ = ["DescriptorError", "RecordingError", "PenError", "NoPenReport", "QuirksError",
           "TabletOpenError"]


class DescriptorError(SketchmoError, ValueError):
    """The bytes are not a valid report descriptor; the message is one line saying where."""


class RecordingError(SketchmoError, ValueError):
    """A recording file is malformed; the message is one line naming the file and line."""


class PenError(SketchmoError, ValueError):
    """Bad pen-layer input (canvas size, pressure curve, parameter block)."""


class NoPenReport(PenError):
    """The descriptor (and the quirks table) describe no pen report."""


class QuirksError(PenError):
    """The quirks table is invalid."""


class TabletOpenError(SketchmoError):
    """A tablet was found but cannot be used.

    Attributes
    ----------
    permission : bool
        The cause is missing access rights.
    """

    def __init__(self, message: str, permission: bool = False) -> None:
        super().__init__(message)
        self.permission = permission
