"""Candidate key postures for one sketch (paper §6): the index's top matches, both
left/right readings where the sketch does not decide them, near-duplicates collapsed."""
from __future__ import annotations

import numpy as np

from sketchmo.core.retrieval.results import Candidate, SketchFeature
from sketchmo.core.retrieval.settings import RetrievalSettings
from sketchmo.core.search.index import PostureIndex


def search_rows(index: PostureIndex, sketch: SketchFeature, k: int, st: RetrievalSettings
                ) -> tuple[np.ndarray, np.ndarray]:
    """Top-k projected-posture rows and their eq. 5 scores, best first."""
    q, w = sketch.directions, sketch.weights
    kind = index.resolve(st.index_kind, st.matrix_max_rows)
    # The deepest pool a query asks for (the sequence search's), found at once.
    deepest = max(st.candidate_pool_min,
                  st.candidate_pool_factor * max(st.auto_pool, st.selected, st.candidates))
    if sketch.partial or (kind == "matrix" and st.weigh_foreshortening):
        # The matrix product scores the weighted eq. 5 exactly over every posture.
        rows, scores = index.search_rows(q, k, weights=w, use_visibility=st.weigh_foreshortening,
                                         prefetch=deepest)
    else:
        rows, scores = index.search_rows(q, k, method=kind,
                                         paper_threshold=st.paper_tree_threshold,
                                         prefetch=deepest)
        if st.weigh_foreshortening:
            rows, scores = index.rerank(rows, q, None, use_visibility=True)
    return np.asarray(rows, dtype=np.intp), np.asarray(scores, dtype=np.float64)


def both_readings(sketch: SketchFeature, st: RetrievalSettings) -> bool:
    """Search the left/right-swapped sketch too?"""
    return st.mirror_tolerant or sketch.lr_ambiguous


def find_candidates(index: PostureIndex, fps: np.ndarray, sketch: SketchFeature, m_c: int,
                    st: RetrievalSettings) -> list[Candidate]:
    """The top ``m_c`` key postures for a sketch, near-duplicates collapsed.

    Near-duplicates: same motion and view, frames within ``duplicate_window_s``; the best
    of them stays. Where both readings are searched, candidates of the swapped one are
    marked ``mirrored``.

    Parameters
    ----------
    fps : array, shape (M,)
        Frame rate of every motion of the index.
    """
    pool = max(st.candidate_pool_min, st.candidate_pool_factor * m_c)
    rows, scores = search_rows(index, sketch, pool, st)
    mirrored = np.zeros(len(rows), dtype=bool)
    if both_readings(sketch, st):
        m_rows, m_scores = search_rows(index, sketch.mirrored(), pool, st)
        rows = np.concatenate([rows, m_rows])
        scores = np.concatenate([scores, m_scores])
        mirrored = np.concatenate([mirrored, np.ones(len(m_rows), dtype=bool)])
        # Alternate the readings (each one's best, then each one's second, ...): a 2D
        # drawing cannot say which is right, and sorting by score alone let near-copies
        # of one reading push the other out of the first few.
        rank = np.concatenate([np.arange(len(rows) - len(m_rows)), np.arange(len(m_rows))])
        order = np.lexsort((-scores, rank))
        rows, scores, mirrored = rows[order], scores[order], mirrored[order]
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
                             bool(mirrored[i])))
    return out
