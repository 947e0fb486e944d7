"""Messages across the top of the window (errors, warnings, notes): the model only; the
status panel draws it."""
from __future__ import annotations

import time
from dataclasses import dataclass


@dataclass
class Message:
    """One banner line.

    Attributes
    ----------
    text : str
    level : str
        ``"error"``, ``"warning"`` or ``"info"``.
    at : float
        ``time.monotonic()`` when it was (last) added.
    """

    text: str
    level: str
    at: float


class Banner:
    """Errors stay until dismissed (in kiosk mode for ``kiosk_error_s``), warnings and
    notes fade after ``warning_s`` / ``info_s``; at most ``keep`` lines.

    Parameters
    ----------
    info_s, warning_s, kiosk_error_s : float
        Lifetimes in seconds (``[gui] banner_*``).
    keep : int
        Lines shown at once (older ones drop off).
    """

    def __init__(self, info_s: float, warning_s: float, kiosk_error_s: float, keep: int) -> None:
        self.info_s = float(info_s)
        self.warning_s = float(warning_s)
        self.kiosk_error_s = float(kiosk_error_s)
        self.keep = max(1, int(keep))
        self.messages: list[Message] = []

    def add(self, text: str, level: str = "error") -> None:
        text = " ".join(str(text).split())  # one line
        for m in self.messages:
            if m.text == text:
                m.at = time.monotonic()
                return
        self.messages.append(Message(text, level, time.monotonic()))
        del self.messages[:-self.keep]

    def dismiss(self, index: int) -> None:
        if 0 <= index < len(self.messages):
            del self.messages[index]

    def expire(self, kiosk: bool) -> None:
        now = time.monotonic()
        life = {"info": self.info_s, "warning": self.warning_s,
                "error": self.kiosk_error_s if kiosk else float("inf")}
        self.messages = [m for m in self.messages if now - m.at < life.get(m.level, self.info_s)]

    def clear(self) -> None:
        self.messages.clear()
