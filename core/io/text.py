"""Reading a motion file's text: one place that turns unreadable or binary files into
one-line errors."""
from __future__ import annotations

from pathlib import Path

from sketchmo.core.errors import MotionFileError


def read_motion_text(path: str, kind: str) -> str:
    """A motion file's text, or a one-line :class:`MotionFileError` if it cannot be read
    or is binary (``kind`` names the format in the message: "ASF", "AMC", "BVH")."""
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise MotionFileError(path, f"cannot read ({exc.strerror})") from None
    if "\x00" in text:
        raise MotionFileError(path, f"not {'an' if kind[0] in 'AEIOU' else 'a'} {kind} file (binary data)")
    return text
