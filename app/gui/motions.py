"""The motions found through the key postures: the sequence search and splicing (worker
threads), the one playing, and BVH export (no drawing; the panel is :mod:`.result`)."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from sketchmo.core.errors import SketchmoError

from sketchmo.app.gui.banner import Banner
from sketchmo.app.gui.jobs import Job
from sketchmo.app.gui.library import Library
from sketchmo.app.gui.playback import Playback

if TYPE_CHECKING:
    from sketchmo.core.model.motion import Motion
    from sketchmo.core.retrieval.results import Candidate, SequenceResult
    from sketchmo.core.retrieval.retriever import SketchFeature

#: A result spliced into one motion, and the frames where each sketch matched.
Spliced = tuple["Motion", list[int]]


@dataclass(frozen=True)
class SearchOutcome:
    """What the sequence-search worker hands back: the results, the best one spliced,
    and how long each took (ms)."""

    found: list[SequenceResult]
    best: Spliced | None
    sequence_ms: float
    splice_ms: float


class MotionResults:
    """Motions found through the postures, the one playing, and export.

    Parameters
    ----------
    library : Library
        Whose retriever searches and splices (under its lock).
    banner : Banner
    export_dir : Path
        Where Export writes.
    export_name : str
        ``[gui] export_name``: the name field's start, and the name an empty field means.

    Attributes
    ----------
    found : list of SequenceResult
        Best first.
    selected : int
        The result playing (-1: none).
    playback : Playback or None
    search_job, play_job : Job or None
        The last sequence search, the last splice of another result.
    export_name : str
        The name field.
    last_export : str or None
        The last file written.
    timings : dict of str to float
        Sequence search and splice time of the last search (ms).
    searched_for : tuple or None
        What the drawing was when the results were searched for (the caller's
        :meth:`~.state.AppState.drawing`); once it differs, they are out of date.
    """

    def __init__(self, library: Library, banner: Banner, export_dir: Path,
                 export_name: str) -> None:
        self.library = library
        self.banner = banner
        self.export_dir = export_dir
        self.default_export_name = export_name
        self.found: list[SequenceResult] = []
        self.selected = -1
        self.playback: Playback | None = None
        self.search_job: Job[SearchOutcome] | None = None
        self.play_job: Job[Spliced] | None = None
        self.export_name = export_name
        self.last_export: str | None = None
        self.timings: dict[str, float] = {}
        self.searched_for: tuple | None = None

    @property
    def searching(self) -> bool:
        return self.search_job is not None and self.search_job.running

    @property
    def busy(self) -> bool:
        """A search or a splice is running."""
        return self.searching or (self.play_job is not None and self.play_job.running)

    def forget(self) -> None:
        """No results (the postures they were found through changed)."""
        self.found, self.selected, self.playback = [], -1, None
        self.searched_for = None
        self.timings.clear()

    def out_of_date(self, drawing: tuple) -> bool:
        """There are results (or a search) but of another drawing than ``drawing``."""
        return self.searched_for is not None and self.searched_for != drawing

    # -- the sequence search -------------------------------------------------------------
    def search(self, features: list[SketchFeature], selections: list[list[Candidate]],
               drawing: tuple) -> None:
        """The sequence search through ``features`` (and the user's picks, if any) in a
        worker thread; the best result plays when it is done. ``drawing`` says what the
        drawing is (:attr:`searched_for`)."""
        retriever, lock = self.library.retriever, self.library.lock
        if retriever is None:
            return
        picked = selections if any(selections) else None

        def work(job: Job[SearchOutcome]) -> SearchOutcome:
            with lock:
                t0 = time.perf_counter()
                found = retriever.sequence(features, picked)
                t1 = time.perf_counter()
                best = retriever.synthesize(found[0]) if found else None
                t2 = time.perf_counter()
            return SearchOutcome(found, best, (t1 - t0) * 1e3, (t2 - t1) * 1e3)

        self.forget()
        self.searched_for = drawing
        self.search_job = Job("retrieve", work)

    def _searched(self, job: Job[SearchOutcome]) -> None:
        if job.error or job.result is None:
            self.banner.add(f"motion search failed: {job.error}", "error")
            return
        outcome = job.result
        self.found = outcome.found
        self.timings["sequence"] = outcome.sequence_ms
        self.timings["splice"] = outcome.splice_ms
        if not outcome.found:
            self.banner.add("no motion contains these key postures in order; try fewer "
                            "postures or select other candidates", "info")
            return
        self.selected = 0
        self._play(outcome.best)

    # -- playing ---------------------------------------------------------------------------
    def _play(self, spliced: Spliced | None) -> None:
        if spliced is None:
            return
        motion, marks = spliced
        old = self.playback
        result = self.found[self.selected] if 0 <= self.selected < len(self.found) else None
        picked = {k for k, _, _ in result.picked_matches()} if result is not None else set()
        self.playback = Playback(motion, marks, old.speed if old else 1.0, picked)

    def select(self, i: int) -> None:
        """Play result ``i`` (spliced in a worker thread)."""
        retriever = self.library.retriever
        if (not 0 <= i < len(self.found) or i == self.selected or retriever is None
                or self.busy or self.library.loading):
            return
        self.selected = i
        lock, result = self.library.lock, self.found[i]

        def work(job: Job[Spliced]) -> Spliced:
            with lock:
                return retriever.synthesize(result)

        self.play_job = Job("play", work)

    def _spliced(self, job: Job[Spliced]) -> None:
        if job.error:
            self.banner.add(f"could not play that result: {job.error}")
        else:
            self._play(job.result)

    def collect(self) -> bool:
        """Take finished workers' results in (once per frame); True when a search's
        outcome was taken in this frame."""
        searched = self.search_job is not None and self.search_job.collect()
        if searched:
            self._searched(self.search_job)
        if self.play_job is not None and self.play_job.collect():
            self._spliced(self.play_job)
        return searched

    def advance(self, dt: float) -> None:
        if self.playback is not None:
            self.playback.advance(dt)

    # -- export ----------------------------------------------------------------------------
    def export_target(self) -> Path:
        """Where the Export button writes: the export folder, the name field, never over
        an existing file (a number is added)."""
        name = os.path.basename(self.export_name.strip()) or self.default_export_name
        if not name.lower().endswith(".bvh"):
            name += ".bvh"
        target = self.export_dir / name
        n = 2
        while target.exists():
            target = target.with_name(f"{Path(name).stem}_{n}.bvh")
            n += 1
        return target

    def export(self, path: object, result: object = None) -> None:
        """Write result ``result`` (default: the one playing) as BVH to ``path``; the
        values come from a log event, so anything unusable is a message."""
        from sketchmo.core.io.bvh import write_bvh

        if not isinstance(path, str) or not path:
            self.banner.add("export: no file name", "warning")
            return
        retriever = self.library.retriever
        if (isinstance(result, int) and result != self.selected and 0 <= result < len(self.found)
                and retriever is not None):
            with self.library.lock:
                motion, _ = retriever.synthesize(self.found[result])
        elif self.playback is not None:
            motion = self.playback.motion
        else:
            self.banner.add("nothing to export yet: press Find motion first", "info")
            return
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            write_bvh(path, motion)
        except (OSError, SketchmoError, ValueError) as exc:
            self.banner.add(f"export to {path} failed: {getattr(exc, 'strerror', None) or exc}")
            return
        self.last_export = path
        self.banner.add(f"exported {path}", "info")
