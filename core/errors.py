"""Errors the engine raises for bad input. Each message is one line a user can act on."""
from __future__ import annotations


class SketchmoError(Exception):
    """Base class: an error whose ``str()`` is a complete one-line message."""


class MotionFileError(SketchmoError):
    """A motion file (ASF, AMC, BVH) is broken or unreadable.

    Parameters
    ----------
    path : str
    reason : str
    line : int, optional
        1-based line number, when known.
    """

    def __init__(self, path: str, reason: str, line: int | None = None):
        self.path = str(path)
        self.reason = reason
        self.line = line
        where = f"{self.path}:{line}" if line else self.path
        super().__init__(f"{where}: {reason}")


class RigError(SketchmoError):
    """A skeleton cannot be mapped to the 12-joint body."""
