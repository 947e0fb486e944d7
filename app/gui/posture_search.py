"""What was read and found for each key posture: its readout (how the labeller read it)
and its candidates in the library, redone whenever its strokes change (no drawing).

Every stroke is read and searched in the very frame it ends, so the candidate grid
follows the drawing; a posture whose search found the retriever busy (a worker holds the
lock) is searched again next frame.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Sequence

from sketchmo.app.gui.library import Library
from sketchmo.app.gui.readout import PostureReadout, read_posture
from sketchmo.app.gui.session import Posture

if TYPE_CHECKING:
    from sketchmo.core.retrieval.results import Candidate
    from sketchmo.core.retrieval.retriever import SketchFeature
    from sketchmo.core.sketch.settings import SketchSettings
    from sketchmo.core.retrieval.verdict import Verdict, VerdictSettings


@dataclass
class PostureResults:
    """What was read and found for one posture (valid while ``version`` matches the
    posture's).

    Attributes
    ----------
    version : int
        The posture version these results are of (-1: none yet).
    readout : PostureReadout or None
    candidates : list of Candidate
        Best first, in the sketch's frame (views as matched).
    stroke_ended_at : float or None
        ``perf_counter`` when the posture's last stroke ended, until its candidates were
        all on screen (the latency measure).
    verdict : Verdict or None
        The engine's verdict on the reading and its candidates
        (:func:`sketchmo.core.retrieval.verdict.posture_verdict`, the posture still being drawn:
        missing parts are no reason yet); None before the first reading.
    label_ms, search_ms : float or None
        How long reading and searching these strokes took (None: not searched).
    shown_ms : float or None
        The figure's last pen-up to all its candidates on screen (None: not measured for
        these strokes).
    """

    version: int = -1
    readout: PostureReadout | None = None
    candidates: list[Candidate] = field(default_factory=list)
    stroke_ended_at: float | None = None
    verdict: Verdict | None = None
    label_ms: float | None = None
    search_ms: float | None = None
    shown_ms: float | None = None

    def understood(self) -> bool:
        """The engine's verdict (True while nothing is read yet)."""
        return self.verdict is None or self.verdict.understood


@dataclass
class Note:
    """A line under the canvas about the posture's reading."""

    text: str
    warning: bool = True  # else a neutral note


def posture_notes(results: PostureResults | None, final: bool) -> list[Note]:
    """What to tell the user about a posture's reading, most important first: the
    engine's verdict when it was not understood, then the reading's messages.

    Parameters
    ----------
    results : PostureResults or None
        The posture's current results.
    final : bool
        The posture is meant to be done (say what is missing).
    """
    if results is None or results.readout is None:
        return []
    readout = results.readout
    out = []
    if not results.understood():
        out.append(Note(f"Not understood: {results.verdict.reason}. The labels show how each "
                        f"stroke was read."))
    out += [Note(m) for m in readout.messages(final=final)]
    if readout.lr_ambiguous:
        out.append(Note("left and right were guessed: Swap L/R below flips them", False))
    return out


class PostureSearch:
    """The readout and candidates of every posture, and how long they took.

    Parameters
    ----------
    sketch : SketchSettings
        The labeller's settings (the ``[sketch]`` table, read once).
    canvas_size : (w, h)
    n_candidates : int
        Candidates per posture (``[gui] candidates``; 0: ``[retrieval] candidates``).
    library : Library
        Whose retriever is searched (under its lock).
    verdict : VerdictSettings, optional
        The engine's verdict settings (``[retrieval]``); None: the shipped ones.

    Attributes
    ----------
    per_posture : dict of Posture to PostureResults
    timings : dict of str to float
        Label and search time of the last search (ms; the status bar shows the grid
        posture's own, :class:`PostureResults`).
    candidate_latencies_ms : list of float
        Last stroke of a complete figure to all its candidates on screen (ms), per figure.
    stroke_update_ms : list of float
        Reading and searching after each stroke (ms): the live grid's cost (benchmark).
    """

    def __init__(self, sketch: SketchSettings, canvas_size: tuple[float, float],
                 n_candidates: int, library: Library,
                 verdict: VerdictSettings | None = None) -> None:
        self.sketch = sketch
        self.verdict_settings = verdict
        self.canvas_size = canvas_size
        self.n_candidates = n_candidates
        self.library = library
        self.per_posture: dict[Posture, PostureResults] = {}
        self.timings: dict[str, float] = {}
        self.candidate_latencies_ms: list[float] = []
        self.stroke_update_ms: list[float] = []

    # -- the table ---------------------------------------------------------------------
    def results_of(self, posture: Posture) -> PostureResults:
        r = self.per_posture.get(posture)
        if r is None:
            r = self.per_posture[posture] = PostureResults()
        return r

    def current(self, posture: Posture | None) -> PostureResults | None:
        """``posture``'s results if they are of its strokes as they are now, else None."""
        r = self.per_posture.get(posture) if posture is not None else None
        return r if r is not None and r.version == posture.version else None

    def keep_only(self, postures: Sequence[Posture]) -> None:
        """Forget the results of postures no longer in the session."""
        alive = set(postures)
        for p in [p for p in self.per_posture if p not in alive]:
            del self.per_posture[p]

    def invalidate(self) -> None:
        """Another library: every posture is searched again."""
        for r in self.per_posture.values():
            r.version = -1

    def clear(self) -> None:
        self.per_posture.clear()

    # -- searching ---------------------------------------------------------------------
    def label_and_search(self, posture: Posture, wait: bool = False) -> bool:
        """Read ``posture``'s strokes and search the library with them, if its strokes
        changed. Searches once the readout has a trunk and a limb (matched on the limbs
        present). Returns False when the retriever was busy (try again next frame) unless
        ``wait``."""
        r = self.results_of(posture)
        if r.version == posture.version:
            return True
        if not posture.strokes:
            r.version, r.readout, r.candidates, r.verdict = posture.version, None, [], None
            r.label_ms = r.search_ms = r.shown_ms = None
            return True
        from sketchmo.core.retrieval.retriever import SketchFeature
        from sketchmo.core.retrieval.verdict import posture_verdict

        t0 = time.perf_counter()
        readout = read_posture(posture.strokes, self.sketch, self.canvas_size,
                               swapped=posture.swapped)
        t1 = time.perf_counter()
        candidates: list[Candidate] = []
        retriever = self.library.retriever
        # A drawing that is no stick figure is not searched (the grid says why).
        verdict = posture_verdict(readout.labelled, None, self.verdict_settings, final=False)
        if retriever is not None and readout.searchable and not verdict.withhold:
            if not self.library.lock.acquire(blocking=wait):
                return False
            try:
                candidates = retriever.candidates(SketchFeature.from_labelled(readout.labelled),
                                                  self.n_candidates or None)
            finally:
                self.library.lock.release()
        t2 = time.perf_counter()
        if candidates:
            verdict = posture_verdict(readout.labelled, candidates, self.verdict_settings,
                                      final=False, demo_library=retriever.opened.is_demo)
        r.version, r.readout, r.candidates, r.verdict = (posture.version, readout, candidates,
                                                         verdict)
        r.label_ms, r.search_ms, r.shown_ms = (t1 - t0) * 1e3, (t2 - t1) * 1e3, None
        self.timings["label"], self.timings["search"] = r.label_ms, r.search_ms
        return True

    def label_and_search_all(self, postures: Sequence[Posture], wait: bool = False) -> None:
        for p in postures:
            if not self.label_and_search(p, wait=wait):
                return

    def stroke_ended(self, posture: Posture) -> None:
        """A stroke of ``posture`` ended: read and search it now (the live grid's budget is
        100 ms from pen-up), and start its latency measure."""
        self.results_of(posture).stroke_ended_at = t0 = time.perf_counter()
        self.label_and_search(posture)
        self.stroke_update_ms.append((time.perf_counter() - t0) * 1e3)

    def candidates_shown(self, posture: Posture) -> None:
        """Every candidate of ``posture`` is on screen: the latency measure ends."""
        r = self.per_posture.get(posture)
        if r is None or r.stroke_ended_at is None:
            return
        if r.readout is not None and r.readout.complete:  # measured on finished figures
            r.shown_ms = (time.perf_counter() - r.stroke_ended_at) * 1e3
            self.candidate_latencies_ms.append(r.shown_ms)
        r.stroke_ended_at = None

    def features_and_selections(self, postures: Sequence[Posture]
                                ) -> tuple[list[SketchFeature], list[list[Candidate]]]:
        """Sketch features of the searchable postures and the user's picked candidates
        for each (what the sequence search is given)."""
        from sketchmo.core.retrieval.retriever import SketchFeature

        feats, sels = [], []
        for p in postures:
            r = self.current(p)
            if r is None or r.readout is None or not r.readout.labelled.usable:
                continue
            feats.append(SketchFeature.from_labelled(r.readout.labelled))
            sels.append([r.candidates[k] for k in p.selected or [] if k < len(r.candidates)])
        return feats, sels
