"""The motion library the window searches: opened (or built) in a worker thread, its
retriever, and what went wrong (no drawing; the library bar is :mod:`.library_panel`).

The retriever is shared with the other workers (the sequence search, splicing) under
:attr:`Library.lock`; the per-stroke candidate search only runs when the lock is free, so
a frame never waits for a worker.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from sketchmo.core.errors import SketchmoError
from sketchmo.core.build.pipeline import LoadedLibrary

from sketchmo.app.gui.banner import Banner
from sketchmo.app.gui.jobs import Job

if TYPE_CHECKING:  # the retriever is imported in the worker (start-up time)
    from sketchmo.core.retrieval.retriever import Retriever


@dataclass(frozen=True)
class OpenedLibrary:
    """What the loading worker hands back.

    Attributes
    ----------
    library : LoadedLibrary
    fallback_error : str or None
        The folder asked for could not be opened (why); ``library`` is the demo instead.
    retriever : Retriever or None
        None when the library has no usable motions.
    """

    library: LoadedLibrary
    fallback_error: str | None
    retriever: Retriever | None


class Library:
    """The loaded library and its retriever (both None while loading or after an error).

    Parameters
    ----------
    cfg : dict
        The full config (the library build and the retriever read their tables).
    banner : Banner
        Where loading problems are told.

    Attributes
    ----------
    opened : LoadedLibrary or None
    retriever : Retriever or None
    error : str or None
        Why there is nothing to search (shown in the library bar).
    job : Job or None
        The last load.
    path_text : str
        The library bar's folder field.
    generation : int
        How many libraries have been loaded: what the thumbnails of this one are keyed by.
    lock : threading.Lock
        Held while a thread uses the retriever.
    """

    def __init__(self, cfg: dict[str, Any], banner: Banner) -> None:
        self.cfg = cfg
        self.banner = banner
        self.opened: LoadedLibrary | None = None
        self.retriever: Retriever | None = None
        self.error: str | None = None
        self.job: Job[OpenedLibrary] | None = None
        self.path_text = ""
        self.generation = 0
        self.lock = threading.Lock()
        self._load_notes: list[str] = []

    @property
    def loading(self) -> bool:
        return self.job is not None and self.job.running

    def open(self, path: str | None, fallback_to_demo: bool = False) -> None:
        """Open (or build) the library at ``path`` (None: the demo) in a worker thread;
        with ``fallback_to_demo`` a folder that cannot be opened gives the demo library
        (the kiosk must stay usable) and an error saying why."""
        if self.loading:
            self.banner.add("a library is still loading", "info")
            return
        from sketchmo.core.build.pipeline import open_library

        cfg = self.cfg
        notes = self._load_notes = []

        def work(job: Job[OpenedLibrary]) -> OpenedLibrary:
            from sketchmo.core.retrieval.retriever import Retriever

            try:
                opened = open_library(cfg, path or None, progress=job.report, notify=notes.append)
                fallback = None
            except SketchmoError as exc:
                if not fallback_to_demo or not path:
                    raise
                opened = open_library(cfg, None, progress=job.report, notify=notes.append)
                fallback = str(exc)
            retriever = None
            if opened.index.motions:
                # Built here, off the UI thread, with its in-motion search features
                # ready, so the first "Find motion" is as fast as the rest.
                retriever = Retriever(opened, cfg, notify=notes.append)
                retriever.prepare()
            return OpenedLibrary(opened, fallback, retriever)

        self.job = Job("library", work)

    def collect(self) -> bool:
        """Take a finished load in; True when another library is in (every search made
        with the old one is stale)."""
        if self.job is None or not self.job.collect():
            return False
        for note in self._load_notes:
            self.banner.add(note, "warning")
        if self.job.error or self.job.result is None:
            self.error = self.job.error
            self.banner.add(f"library not opened: {self.job.error}", "error")
            return False
        self._take(self.job.result)
        return True

    def _take(self, loaded: OpenedLibrary) -> None:
        opened = loaded.library
        if loaded.fallback_error:
            self.banner.add(f"{loaded.fallback_error}; using the synthetic demo library instead",
                            "error")
        self.opened, self.error, self.retriever = opened, None, None
        self.generation += 1
        if not opened.index.motions:
            n = len(opened.skipped)
            first = f": {opened.skipped[0]['error']}" if n else ""
            self.error = f"no usable motions in {opened.library_path}"
            self.banner.add(f"{self.error} ({n} file(s) skipped{first})", "error")
        else:
            self.retriever = loaded.retriever
            if opened.skipped:
                self.banner.add(f"{len(opened.skipped)} file(s) of the library skipped "
                                f"(first: {opened.skipped[0]['error']})", "warning")
            if opened.warnings:
                more = f" (+{len(opened.warnings) - 1} more)" if len(opened.warnings) > 1 else ""
                self.banner.add(f"{opened.warnings[0]}{more}", "warning")
        self.path_text = "" if opened.is_demo else str(opened.library_path)
