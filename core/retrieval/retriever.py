"""Retrieval (paper §6, Algorithm 1), one facade over its stages:

- :mod:`~sketchmo.core.retrieval.results`: the sketch feature, candidates, segments, results;
- :mod:`~sketchmo.core.retrieval.candidates`: candidate postures for one sketch;
- :mod:`~sketchmo.core.retrieval.sequence` and :mod:`~sketchmo.core.retrieval.ordering`:
  the in-motion search, Algorithm 1 (greedy) and the global ordering search (dp);
- :mod:`~sketchmo.core.retrieval.synthesis`: motion-graph transitions and splicing.

Beyond the paper: the global ordering search, foreshortened limbs weighed by their
projected length, both left/right readings of a sketch that does not decide them, and
partial sketches matched on the limbs they have.
"""
from __future__ import annotations

import time
from typing import Callable

import numpy as np

from sketchmo.core.build.pipeline import LoadedLibrary
from sketchmo.core.config import read_settings
from sketchmo.core.model.motion import Motion
from sketchmo.core.retrieval.candidates import find_candidates, pool_depth
from sketchmo.core.retrieval.ordering import global_ordering
from sketchmo.core.retrieval.results import (Candidate, Segment, SequenceResult,  # noqa: F401
                                             SketchFeature)
from sketchmo.core.retrieval.sequence import (InMotionSearch, greedy, mark_picks,
                                              picks_note, rank, single_posture,
                                              sketch_readings)
from sketchmo.core.retrieval.settings import RetrievalSettings
from sketchmo.core.retrieval.synthesis import MotionStore, connect, synthesize
from sketchmo.core.search.motiongraph import MotionGraph


class Retriever:
    """Searches one opened library (see :func:`sketchmo.core.build.pipeline.open_library`).

    Parameters
    ----------
    opened : LoadedLibrary
        Searched with the ``[index]`` and ``[motion_graph]`` settings it was opened with.
    cfg : configuration dict
        Its ``[retrieval]`` table is read.
    notify : callable(str), optional
        One-line notes about ``[retrieval]`` values replaced by their defaults.
    """

    def __init__(self, opened: LoadedLibrary, cfg: dict,
                 notify: Callable[[str], None] | None = None):
        notify = notify or (lambda msg: None)
        self.opened = opened
        self.index = opened.index
        self.settings, notes = read_settings(RetrievalSettings, cfg, "retrieval")
        for note in notes:
            notify(note)
        self.index_settings = opened.settings.index
        self.graph_settings = opened.settings.motion_graph
        self.store = MotionStore(opened, self.settings.motion_store_size)
        self.in_motion = InMotionSearch(opened.index, opened.frame_features, self.settings)

    @property
    def graph(self) -> MotionGraph:
        return self.opened.graph

    def prepare(self) -> float:
        """Build the index's search structure now (the k-d tree, if the library load did
        not); the in-motion features and the graph are ready with the library. Returns the
        seconds it took. Kept for callers that prepare in a loading thread (the GUI)."""
        t0 = time.perf_counter()
        self.index.prepare(self.index.resolve(self.index_settings.kind,
                                              self.index_settings.matrix_max_rows))
        return time.perf_counter() - t0

    def candidates(self, sketch: SketchFeature, m_c: int | None = None,
                   n_sketches: int | None = None) -> list[Candidate]:
        """The top ``m_c`` (default ``[retrieval] candidates``) key postures for a sketch.

        ``n_sketches``: how many postures the query has, when known (the command line
        knows, the GUI does not): the index search then finds at once just as many as the
        sequence search of that many postures will ask for (a one-posture query needs
        half the depth, and the k-d tree's time grows with it).
        """
        return find_candidates(self.index, self.in_motion.fps, sketch,
                               int(m_c or self.settings.candidates), self.settings,
                               self.index_settings, pool_depth(self.settings, n_sketches))

    def frame_step(self, mi: int) -> int:
        return self.in_motion.frame_step(mi)

    def frame_scores(self, mi: int, sketch: SketchFeature) -> tuple[np.ndarray, np.ndarray]:
        """Best eq. 5 score over views of every sampled frame of motion ``mi`` (every
        :meth:`frame_step`-th frame), and that view; shapes (sampled frames,)."""
        sc, views = self.in_motion.scores(mi, [[sketch]])
        return sc[0], views[0]

    def sequence(self, sketches: list[SketchFeature],
                 selections: list[list[Candidate]] | None = None,
                 method: str | None = None, max_results: int = 5) -> list[SequenceResult]:
        """Motions containing the sketched postures in order (Algorithm 1 or the DP).

        Parameters
        ----------
        sketches : the key postures, in order
        selections : per sketch, the candidates the user picked; for a sketch with none,
            Algorithm 1 takes the top ``[retrieval] selected`` and the global search the
            top ``[retrieval] auto_pool``. A pick means "this one": results pass through
            one of a sketch's picks (its motion, within ``duplicate_window_s`` of its
            frame), those passing through the most picks first; each result's
            ``honours_picks`` and its segments' ``picked`` say which (and the first
            result warns when it misses a pick)
        method : "greedy" (the paper's Algorithm 1) or "dp" (global ordering search)
        """
        if not sketches:
            return []
        st = self.settings
        method = method or st.sequence_method
        if method not in ("greedy", "dp"):
            raise ValueError(f"unknown sequence method {method!r} (greedy or dp)")
        picked = list(selections) if selections is not None else [None] * len(sketches)
        picks = [list(sel or []) for sel in picked]
        if len(sketches) == 1:  # one posture: its candidates are the answer
            pool = picked[0] or find_candidates(self.index, self.in_motion.fps, sketches[0],
                                                3 * max_results, st, self.index_settings,
                                                pool_depth(st, 1, max_results))
            results = single_posture(self.in_motion, pool, max_results)
            mark_picks(self.in_motion, results, picks)
            return results
        pools = [self.candidates(s, max(st.auto_pool, st.selected)) for s in sketches]
        readings = sketch_readings(sketches, picked, st)
        # A sketch the user picked nothing for takes its top m (the CLI's "selection").
        chosen = [sel if sel else pool[: st.selected] for sel, pool in zip(picked, pools)]
        best_global = [max((c.score for c in pool[:1]), default=0.0) for pool in pools]
        if method == "greedy":
            results = greedy(self.in_motion, readings, chosen, best_global, picks)
        else:
            # The global search looks through the wider pool where the user chose nothing.
            lists = [sel if sel else pool for sel, pool in zip(picked, pools)]
            results = global_ordering(self.in_motion, readings, lists, best_global, max_results,
                                      picks)
        mark_picks(self.in_motion, results, picks)
        results = rank(results, st)[:max_results]
        note = picks_note(results[0], picks) if results else None
        if note:
            results[0].warnings.append(note)
        # The best result is spliced now (its transitions are part of the answer); the
        # alternatives when they are played (synthesize), which keeps the search fast.
        if results and len(results[0].segments) > 1:
            connect(self.opened, self.graph_settings, results[0])
        return results

    def synthesize(self, result: SequenceResult) -> tuple[Motion, list[int]]:
        """The result as one motion, and the output frames where each sketch matched."""
        return synthesize(self.opened, self.graph_settings, self.store, result)
