"""Candidate key postures for one sketch (paper §6): the index's top matches, every
left/right reading the sketch does not decide, near-duplicates collapsed."""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.body import LIMBS, MIRROR_LIMBS
from sketchmo.core.retrieval.results import Candidate, SketchFeature
from sketchmo.core.retrieval.settings import RetrievalSettings
from sketchmo.core.search.index import PostureIndex
from sketchmo.core.search.settings import IndexSettings


def pool_depth(st: RetrievalSettings, n_sketches: int | None = None, max_results: int = 5
               ) -> int:
    """The deepest candidate pool a query of ``n_sketches`` postures asks of the index:
    a one-posture answer takes ``3 · max_results`` candidates (:meth:`Retriever.sequence`),
    several postures take the sequence search's pool; None = not known (the deepest)."""
    deepest = max(st.auto_pool, st.selected, st.candidates)
    if n_sketches == 1:
        deepest = max(st.candidates, 3 * max_results)
    return max(st.candidate_pool_min, st.candidate_pool_factor * deepest)


def search_rows(index: PostureIndex, sketches: list[SketchFeature], k: int,
                st: RetrievalSettings, search: IndexSettings, prefetch: int | None = None
                ) -> list[tuple[np.ndarray, np.ndarray]]:
    """Top-k projected-posture rows and their eq. 5 scores, best first, of each sketch
    (a sketch's readings: the k-d tree searches them in one call).

    Parameters
    ----------
    search : IndexSettings
        Which back end (``kind``) and its parameters.
    prefetch : int, optional
        Find this many at once and remember them (default :func:`pool_depth`): the same
        query's later, deeper searches take a prefix.
    """
    kind = index.resolve(search.kind, search.matrix_max_rows)
    prefetch = pool_depth(st) if prefetch is None else int(prefetch)
    matrix = kind == "matrix" and st.weigh_foreshortening
    partial = any(s.partial for s in sketches)  # readings of one sketch: all or none
    directions = np.stack([s.directions for s in sketches])
    if partial or matrix:
        # The matrix product scores the weighted eq. 5 exactly over every posture.
        found = index.search_weighted(directions, np.stack([s.weights for s in sketches]), k,
                                      prefetch, st.weigh_foreshortening)
    elif kind == "exact":
        found = index.search_exact(directions, k, prefetch, eps=search.tree_eps)
    else:
        found = [index.search_rows(s.directions, k, method=kind,
                                   paper_threshold=search.paper_tree_threshold, prefetch=prefetch)
                 for s in sketches]
    out = []
    for s, (rows, scores) in zip(sketches, found):
        if st.weigh_foreshortening and not (partial or matrix):
            rows, scores = index.rerank(rows, s.directions, None, use_visibility=True)
        out.append((np.asarray(rows, dtype=np.intp), np.asarray(scores, dtype=np.float64)))
    return out


#: Limb permutation exchanging the figure's two legs only (its arms stay).
LEGS_SWAPPED = np.array([MIRROR_LIMBS[i] if any("knee" in j for j in LIMBS[i]) else i
                         for i in range(len(LIMBS))], dtype=np.intp)


def both_readings(sketch: SketchFeature, st: RetrievalSettings) -> bool:
    """Search the left/right-swapped sketch too?"""
    return st.mirror_tolerant or sketch.lr_ambiguous


def reading(sketch: SketchFeature, mirrored: bool, legs_swapped: bool) -> SketchFeature:
    """The sketch read with the figure's sides exchanged (``mirrored``) and / or its legs
    paired the other way with its arms (``legs_swapped``, after the mirror)."""
    out = sketch.mirrored() if mirrored else sketch
    if legs_swapped:
        out = SketchFeature(out.directions[LEGS_SWAPPED], out.weights[LEGS_SWAPPED],
                            out.lr_ambiguous)
    return out


def readings(sketch: SketchFeature, st: RetrievalSettings) -> list[tuple[bool, bool]]:
    """The (mirrored, legs_swapped) readings searched for a sketch.

    A rule drawing says which stroke is which: one reading (and its mirror with
    ``mirror_tolerant``). An inferred reading (``lr_ambiguous``) decides neither the
    figure's right from its left nor which arm goes with which leg (a stick figure's arms
    and legs meet the trunk at one point each): all four.
    """
    if sketch.lr_ambiguous:
        return [(False, False), (True, False), (False, True), (True, True)]
    return [(False, False), (True, False)] if both_readings(sketch, st) else [(False, False)]


def find_candidates(index: PostureIndex, fps: np.ndarray, sketch: SketchFeature, m_c: int,
                    st: RetrievalSettings, search: IndexSettings, prefetch: int | None = None
                    ) -> list[Candidate]:
    """The top ``m_c`` key postures for a sketch, near-duplicates collapsed.

    Near-duplicates: same motion and view, frames within ``duplicate_window_s``; the best
    of them stays. Where several readings are searched (:func:`readings`), each candidate
    is marked with the one it matched (``mirrored``, ``legs_swapped``).

    Parameters
    ----------
    fps : array, shape (M,)
        Frame rate of every motion of the index.
    search, prefetch
        See :func:`search_rows`.
    """
    pool = max(st.candidate_pool_min, st.candidate_pool_factor * m_c)
    kinds = readings(sketch, st)
    found = search_rows(index, [reading(sketch, m, lg) for m, lg in kinds], pool, st, search,
                        prefetch)
    rows = np.concatenate([r for r, _ in found])
    scores = np.concatenate([sc for _, sc in found])
    which = np.repeat(np.arange(len(kinds)), [len(r) for r, _ in found])
    if len(kinds) > 1:
        # Alternate the readings (each one's best, then each one's second, ...), the better
        # scoring first within a round: a 2D drawing cannot say which is right, and sorting
        # by score alone let near-copies of one reading push the others out of the first
        # few. The arms and legs paired as drawn are a little more likely.
        rank = np.concatenate([np.arange(len(r)) for r, _ in found])
        bonus = np.array([0.0 if lg else st.as_drawn_pairing_bonus for _, lg in kinds])[which]
        # A reading whose best match is far below the best reading's is not a contender:
        # it comes after the others instead of taking every k-th place.
        best = np.array([sc.max() if len(sc) else -np.inf for _, sc in found])
        behind = (best.max() - best > st.reading_score_margin)[which]
        order = np.lexsort((-(scores + bonus), rank, behind))
        rows, scores, which = rows[order], scores[order], which[order]
    kp, view = np.divmod(rows, index.n_views)
    mi = index.kp_motion[kp]
    frame = index.kp_frame[kp]
    # A candidate is a near-duplicate of any better one of the same motion and view
    # within the window (rows come best first); the best of each bunch stays.
    near = ((mi[:, None] == mi[None, :]) & (view[:, None] == view[None, :])
            & (np.abs(frame[:, None] - frame[None, :]) <= st.duplicate_window_s * fps[mi][:, None]))
    keep = ~np.tril(near, k=-1).any(axis=1)
    out = []
    for i in np.flatnonzero(keep)[:m_c]:
        info = index.motions[mi[i]]
        out.append(Candidate(info.id, int(frame[i]), int(view[i]), float(scores[i]),
                             int(kp[i]), np.asarray(index.kp_body[kp[i]]), info.description,
                             *kinds[which[i]]))
    return out
