"""Slow work off the UI thread: :class:`Job` runs a function in a daemon thread that the
frame loop polls; a worker's unexpected exception goes to ``gui-errors.log``, never to
the user as a traceback."""
from __future__ import annotations

import os
import threading
import time
import traceback
from pathlib import Path
from typing import Callable, Generic, TypeVar

from sketchmo.core.errors import SketchmoError


def user_data_dir() -> Path:
    """``$XDG_DATA_HOME/sketchmo``, else ``~/.local/share/sketchmo``."""
    xdg = os.environ.get("XDG_DATA_HOME")
    return (Path(xdg) if xdg else Path.home() / ".local" / "share") / "sketchmo"


def log_exception(exc: BaseException, what: str) -> str:
    """Append ``exc``'s traceback to ``gui-errors.log`` in the user data folder (never
    shown to the user); returns " (details in PATH)" or "" if it cannot be written."""
    try:
        log = user_data_dir() / "gui-errors.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        with open(log, "a", encoding="utf-8") as fh:
            fh.write(f"--- {time.strftime('%Y-%m-%d %H:%M:%S')} {what}\n")
            fh.write("".join(traceback.format_exception(exc)))
        return f" (details in {log})"
    except OSError:
        return ""


#: What a job's function returns.
R = TypeVar("R")


class Job(Generic[R]):
    """A function run in a daemon thread; the GUI polls :attr:`done`.

    Attributes
    ----------
    name : str
    result : R or None
        What the function returned (None until done, or after an error).
    error : str or None
        One line (``SketchmoError`` text, or the exception type and message).
    progress : (done, total, what)
    collected : bool
        The frame loop has handled the finished job.
    """

    def __init__(self, name: str, fn: Callable[[Job[R]], R]) -> None:
        self.name = name
        self.result: R | None = None
        self.error: str | None = None
        self.progress: tuple[int, int, str] = (0, 0, "")
        self.done = False
        self.collected = False
        self._fn = fn
        self._thread = threading.Thread(target=self._run, name=f"sketchmo-{name}", daemon=True)
        self._thread.start()

    @property
    def running(self) -> bool:
        return not self.done

    def _run(self) -> None:
        try:
            self.result = self._fn(self)
        except SketchmoError as exc:
            self.error = str(exc)
        except Exception as exc:  # a worker must never take the window down
            self.error = f"{type(exc).__name__}: {exc}"
            log_exception(exc, f"{self.name}: {self.error}")
        finally:
            self.done = True

    def report(self, done: int, total: int, what: str = "") -> None:
        """Progress callback (called from the worker thread)."""
        self.progress = (int(done), int(total), str(what))

    def collect(self) -> bool:
        """True once, in the first frame after the job finished (the frame that handles
        its result)."""
        if self.done and not self.collected:
            self.collected = True
            return True
        return False
