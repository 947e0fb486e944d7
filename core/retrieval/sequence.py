"""The sequence search: motions containing the sketched postures in order.

- ``"greedy"``: the paper's Algorithm 1;
- ``"dp"``: the global ordering search (beyond the paper): dynamic programming over every
  sketch's matches, with temporal order inside a motion free and a cost for each splice,
  so one badly drawn key posture no longer splits the result.

Both look inside motions through :class:`InMotionSearch`, which scores the stored frame
features (:mod:`sketchmo.core.search.frame_features`) with the one eq. 5 scorer.
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.retrieval.candidates import reading, readings
from sketchmo.core.retrieval.results import (Candidate, Segment, SequenceResult,
                                             SketchFeature, overlapping)
from sketchmo.core.retrieval.settings import RetrievalSettings
from sketchmo.core.search.features import view_bases
from sketchmo.core.search.frame_features import FrameFeatures
from sketchmo.core.search.index import PostureIndex
from sketchmo.core.search.scoring import score_limb_units_by_view


def sketch_readings(sketches: list[SketchFeature], selections: list[list[Candidate] | None],
                    st: RetrievalSettings) -> list[list[SketchFeature]]:
    """Per sketch, the readings the in-motion search scores (the best counts).

    The user's picks decide: picked candidates all of one reading (mirrored or not, legs
    paired as drawn or not) mean that reading. With no pick (or mixed picks) a sketch
    whose left/right is undecided is scored every way (:func:`readings`).
    """
    out = []
    for sk, sel in zip(sketches, selections):
        kinds = {(c.mirrored, c.legs_swapped) for c in sel} if sel else set()
        if len(kinds) != 1:
            kinds = set(readings(sk, st))
        out.append([reading(sk, m, lg) for m, lg in sorted(kinds)])
    return out


def peaks(sc: np.ndarray, accept: np.ndarray, min_sep: int, most: int) -> list[np.ndarray]:
    """Per row, the indices of the best local maxima ≥ that row's accept level (maxima of
    a ±min_sep window, edges repeated), at most ``most`` of them, in increasing order.

    Parameters
    ----------
    sc : array, shape (rows, N)
    accept : array, shape (rows,)
    """
    sc = np.atleast_2d(sc)
    rows, cols = segment_peaks(sc, accept, np.array([0, sc.shape[1]]), np.array([min_sep]), most)
    return [cols[rows == r] for r in range(sc.shape[0])]


def _windowed_max(sc: np.ndarray, min_sep: int) -> np.ndarray:
    """Max of a ±min_sep window along the last axis, the window clipped at the ends."""
    local = sc.copy()
    # Sliding max, shift by shift, in place (a new array per shift doubled its time).
    for k in range(1, min(min_sep, sc.shape[1] - 1) + 1):
        np.maximum(local[:, k:], sc[:, :-k], out=local[:, k:])
        np.maximum(local[:, :-k], sc[:, k:], out=local[:, :-k])
    return local


def segment_peaks(sc: np.ndarray, accept: np.ndarray, starts: np.ndarray,
                  min_seps: np.ndarray, most: int) -> tuple[np.ndarray, np.ndarray]:
    """:func:`peaks` of every segment of the columns at once (segments are motions laid
    one after another: a window never reaches into the next one).

    Parameters
    ----------
    sc : array, shape (rows, N)
    accept : array, shape (rows,)
    starts : array of int, shape (segments + 1,)
        Segment s is columns ``starts[s] .. starts[s + 1] - 1``.
    min_seps : array of int, shape (segments,)
        Each segment's half window.

    Returns
    -------
    rows, cols : arrays of int, shape (P,)
        The peaks, row by row, columns increasing (so segment by segment); at most
        ``most`` per row and segment, the best ones.
    """
    sc = np.atleast_2d(sc)
    starts = np.asarray(starts, dtype=np.int64)
    counts = np.diff(starts)
    seg = np.repeat(np.arange(len(counts)), counts)
    local = np.empty_like(sc)
    min_seps = np.asarray(min_seps)
    for sep in np.unique(min_seps):
        # Segments of one window size, each followed by `sep` columns of -inf: the shifts
        # then never carry a value across segments (the same as clipping each window).
        chosen = np.flatnonzero(min_seps == sep)
        cols = np.flatnonzero(min_seps[seg] == sep)  # their columns, in order
        at = cols + np.repeat(np.arange(len(chosen)) * int(sep), counts[chosen])
        padded = np.full((sc.shape[0], len(cols) + len(chosen) * int(sep)), -np.inf, sc.dtype)
        padded[:, at] = sc[:, cols]
        local[:, cols] = _windowed_max(padded, int(sep))[:, at]
    ok = (sc >= np.asarray(accept, dtype=sc.dtype)[:, None]) & (sc >= local)
    rows, cols = np.nonzero(ok)
    group = rows * max(1, len(counts)) + seg[cols]
    # Best first inside each (row, segment), ties by column: the first `most` stay.
    order = np.lexsort((cols, -sc[rows, cols], group))
    first = np.flatnonzero(np.r_[True, group[order][1:] != group[order][:-1]])
    rank = np.arange(len(order)) - np.repeat(first, np.diff(np.r_[first, len(order)]))
    keep = np.sort(order[rank < most])
    return rows[keep], cols[keep]


class InMotionSearch:
    """Eq. 5 of sketches against every sampled frame of one motion, in every view."""

    def __init__(self, index: PostureIndex, features: FrameFeatures, st: RetrievalSettings):
        self.index, self.features, self.st = index, features, st
        self.bases = view_bases(index.n_views)
        self.fps = np.array([m.fps for m in index.motions], dtype=np.float64)

    def frame_step(self, mi: int) -> int:
        """The in-motion search looks at every n-th frame of motion ``mi``."""
        return int(self.features.steps[mi])

    def scores(self, mi: int, readings: list[list[SketchFeature]]
               ) -> tuple[np.ndarray, np.ndarray]:
        """Best score over views (and over each sketch's readings) of every sampled frame.

        Returns
        -------
        scores, views : arrays, shape (n_sketches, sampled frames)
        """
        scores, views, _ = self.scores_of([mi], readings)
        return scores, views

    def scores_of(self, motions: list[int], readings: list[list[SketchFeature]]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`scores` of several motions in one matrix product, motions one after
        another (per-motion calls cost more in numpy overhead than in arithmetic).

        Returns
        -------
        scores, views : arrays, shape (n_sketches, T)
            T = the motions' sampled frames, motion by motion.
        starts : array of int, shape (len(motions) + 1,)
            Where each motion's samples start in the T columns.
        """
        ff = self.features
        mi = np.asarray(motions, dtype=np.int64)
        lo, hi = ff.offsets[mi], ff.offsets[mi + 1]
        starts = np.concatenate([[0], np.cumsum(hi - lo, dtype=np.int64)])
        if len(mi) == 1:  # a view of the stored arrays, no copy
            units, den = ff.units[lo[0]:hi[0]], ff.denominator[lo[0]:hi[0]]
        else:
            rows = np.repeat(lo - starts[:-1], hi - lo) + np.arange(starts[-1])
            # np.take on plain arrays: half the time of indexing the memory maps.
            units = np.take(np.asarray(ff.units), rows, axis=0)
            den = np.take(np.asarray(ff.denominator), rows, axis=0)
        flat = [r for rs in readings for r in rs]
        sc = score_limb_units_by_view(units, self.bases, np.stack([r.directions for r in flat]),
                                      np.stack([r.weights for r in flat]),
                                      self.st.weigh_foreshortening, den)  # (V, R, T)
        # Best view of every reading and frame; ties go to the first view (as argmax). A
        # loop over views with the maximum kept in place: sc.max(0) and sc.argmax(0) over
        # the short first axis took a quarter longer.
        best, views = sc[0].copy(), np.zeros(sc.shape[1:], dtype=np.int64)
        for v in range(1, len(sc)):
            better = sc[v] > best
            views[better] = v
            np.maximum(best, sc[v], out=best)
        ends = np.cumsum([len(rs) for rs in readings])
        out_s, out_v = [], []
        for a, b in zip(np.r_[0, ends[:-1]], ends):
            if b - a == 1:
                out_s.append(best[a])
                out_v.append(views[a])
                continue
            pick = np.argmax(best[a:b], axis=0)  # the better reading (first on a tie)
            out_s.append(best[a:b][pick, np.arange(best.shape[1])])
            out_v.append(views[a:b][pick, np.arange(best.shape[1])])
        n = len(readings)
        return (np.array(out_s).reshape(n, -1), np.array(out_v).reshape(n, -1), starts)

    def find_after(self, mi: int, readings: list[SketchFeature], after: int, accept: float,
                   picks: list[Candidate] | None = None) -> tuple[int, float] | None:
        """The best-scoring frame after ``after`` if it scores ≥ ``accept``, else None.
        With ``picks``: the best frame after ``after`` at one of the picked postures
        (:func:`near_picks`), whatever it scores (the user chose it), else None."""
        sc = self.scores(mi, [readings])[0][0]
        step = self.frame_step(mi)
        if picks:
            frames = np.arange(len(sc)) * step
            sc = np.where(near_picks(self, picks, np.full(len(sc), mi), frames), sc, -np.inf)
            accept = -1.0
        first = after // step + 1
        sc = sc[first:]
        if not len(sc):
            return None
        f = int(np.argmax(sc))
        if not np.isfinite(sc[f]) or sc[f] < accept:
            return None
        return (first + f) * step, float(sc[f])

    def segment(self, mi: int, sketch_ids: list[int], frames: list[int], scores: list[float]
                ) -> Segment:
        """The matched frames of one motion with ``segment_margin_s`` around them."""
        info = self.index.motions[mi]
        margin = int(round(self.st.segment_margin_s * info.fps))
        return Segment(info.id, max(0, frames[0] - margin),
                       min(info.n_frames - 1, frames[-1] + margin),
                       list(sketch_ids), list(frames), list(scores))


def pick_window(search: InMotionSearch, mi: int) -> int:
    """Frames of motion ``mi`` either side of a picked frame that still count as the
    picked posture: ``duplicate_window_s``, the window inside which candidates are one
    posture (near-duplicates), so a pick means that candidate's whole bunch."""
    return int(round(search.st.duplicate_window_s * search.fps[mi]))


def near_picks(search: InMotionSearch, picks: list[Candidate], motions: np.ndarray,
               frames: np.ndarray) -> np.ndarray:
    """Which matches (motion rows, frames; shapes (S,)) are one of the picked postures:
    the picked motion, within :func:`pick_window` of the picked frame. Shape (S,), bool."""
    motions, frames = np.asarray(motions, dtype=np.int64), np.asarray(frames, dtype=np.int64)
    out = np.zeros(len(motions), dtype=bool)
    for c in picks:
        mi = search.index.motion_index[c.motion]
        out |= (motions == mi) & (np.abs(frames - c.frame) <= pick_window(search, mi))
    return out


def mark_picks(search: InMotionSearch, results: list[SequenceResult],
               picks: list[list[Candidate]]) -> None:
    """Set each segment's ``picked`` (per sketch: it matched a picked posture) and each
    result's ``honours_picks`` (it passes through a pick of every sketch with picks; None
    when nothing was picked)."""
    wanted = {j for j, sel in enumerate(picks) if sel}
    for res in results:
        honoured = set()
        for seg in res.segments:
            mi = search.index.motion_index[seg.motion]
            seg.picked = [bool(k < len(picks) and picks[k]
                               and near_picks(search, picks[k], [mi], [f])[0])
                          for k, f in zip(seg.sketches, seg.frames)]
            honoured |= {k for k, p in zip(seg.sketches, seg.picked) if p}
        res.honours_picks = wanted <= honoured if wanted else None


def picks_honoured(res: SequenceResult) -> int:
    """How many sketches of the result matched a picked posture."""
    return sum(sum(bool(p) for p in seg.picked) for seg in res.segments)


def picks_note(result: SequenceResult, picks: list[list[Candidate]]) -> str | None:
    """One line when ``result`` misses a sketch's picks (None when it honours them all)."""
    if result.honours_picks is not False:
        return None
    return (f"no result passes through every picked posture: the best passes through "
            f"{picks_honoured(result)} of {sum(bool(sel) for sel in picks)}")


def rank(results: list[SequenceResult], st: RetrievalSettings) -> list[SequenceResult]:
    """Answers best first: those passing through more of the user's picks first (a pick
    means "this one"; see :func:`mark_picks`), then mean score less
    ``rank_splice_penalty`` per splice (a wrong first answer tends to be spliced where the
    right one is a single motion); ties keep the search's order."""
    return sorted(results, key=lambda r: (-picks_honoured(r), -(
        r.score - st.rank_splice_penalty * (len(r.segments) - 1))))


def single_posture(search: InMotionSearch, candidates: list[Candidate], max_results: int
                   ) -> list[SequenceResult]:
    """A one-posture query's answers straight from its candidates (no sequence search):
    each candidate's frame with its margin, overlapping ones left out."""
    out: list[SequenceResult] = []
    for c in candidates:
        mi = search.index.motion_index[c.motion]
        res = SequenceResult([search.segment(mi, [0], [c.frame], [c.score])], False, c.score)
        if not any(overlapping(res, o) for o in out):
            out.append(res)
        if len(out) >= max_results:
            break
    return out


def greedy(search: InMotionSearch, readings: list[list[SketchFeature]],
           selections: list[list[Candidate]], best_global: list[float],
           picks: list[list[Candidate]] | None = None) -> list[SequenceResult]:
    """Algorithm 1: from S_i, follow each selected candidate's motion as far as the later
    sketches are found in order; keep the motions reaching the largest k; go on at k+1.

    ``picks``: per sketch, the candidates the user picked (the selection of that sketch).
    A motion followed reaches a picked sketch only through one of its picks; else the
    result goes on from the picks (a splice), so it passes through them.
    """
    n = len(readings)
    picks = picks or [[] for _ in range(n)]
    i = 0
    groups: list[list[Segment]] = []
    while i < n:
        best_k, best = i, []
        for cand in selections[i]:
            mi = search.index.motion_index[cand.motion]
            frames, scores, k = [cand.frame], [cand.score], i
            for j in range(i + 1, n):
                hit = search.find_after(mi, readings[j], frames[-1],
                                        search.st.accept(best_global[j]), picks[j])
                if hit is None:
                    break
                frames.append(hit[0])
                scores.append(hit[1])
                k = j
            seg = search.segment(mi, list(range(i, k + 1)), frames, scores)
            if k > best_k:
                best_k, best = k, [seg]
            elif k == best_k and all(s.motion != seg.motion for s in best):
                best.append(seg)
        if not best:  # no candidates at all for this sketch
            i += 1
            continue
        best.sort(key=lambda s: -float(np.mean(s.scores)))
        groups.append(best)
        i = best_k + 1
    if not groups:
        return []
    if len(groups) == 1:
        return [SequenceResult([seg], False, float(np.mean(seg.scores))) for seg in groups[0]]
    segs = [g[0] for g in groups]
    score = float(np.mean([s for seg in segs for s in seg.scores]))
    return [SequenceResult(segs, True, score)]
