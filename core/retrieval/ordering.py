"""The global ordering search (``sequence_method = "dp"``, beyond the paper).

States for sketch j: the best frame of each stretch scoring ≥ the acceptance level in
every motion of any selected candidate, plus the selected candidates. Moving on inside one
motion (later frame) costs a little per second of gap and per radian of view change;
switching motion costs ``splice_cost``. The best total score wins; alternatives follow.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sketchmo.core.retrieval.results import Candidate, SequenceResult, SketchFeature, overlapping
from sketchmo.core.retrieval.sequence import InMotionSearch, near_picks, segment_peaks


@dataclass
class _States:
    """Every sketch's matches as arrays (one entry per state)."""

    motion: list[np.ndarray]
    frame: list[np.ndarray]
    view: list[np.ndarray]
    score: list[np.ndarray]


def _collect_states(search: InMotionSearch, readings: list[list[SketchFeature]],
                    selections: list[list[Candidate]], best_global: list[float]) -> _States | None:
    st, idx = search.st, search.index
    motions = list(dict.fromkeys(idx.motion_index[c.motion] for sel in selections for c in sel))
    # Looser than the greedy search's level: the DP weighs the matches against each other.
    accept = [st.accept(g) - st.dp_accept_slack for g in best_global]
    found: list[dict] = [{(idx.motion_index[c.motion], c.frame): (c.score, c.view) for c in sel}
                         for sel in selections]
    if not motions:
        return None
    # Every motion scored in one product, the peaks of all motions found at once.
    scores, views, starts = search.scores_of(motions, readings)
    mi = np.asarray(motions, dtype=np.int64)
    step = search.features.steps[mi].astype(np.int64)
    sep = np.maximum(1, (st.peak_separation_s * search.fps[mi] / step).astype(np.int64))
    rows, cols = segment_peaks(scores, np.asarray(accept), starts, sep, st.peaks_per_motion)
    seg = np.searchsorted(starts, cols, side="right") - 1
    p_motion, p_frame = mi[seg], (cols - starts[seg]) * step[seg]
    p_score, p_view = scores[rows, cols].astype(np.float64), views[rows, cols].astype(np.int64)
    out: list[list[np.ndarray]] = [[], [], [], []]
    for j, table in enumerate(found):
        at = np.flatnonzero(rows == j)
        pm, pf, ps, pv = p_motion[at], p_frame[at], p_score[at], p_view[at]
        # A peak on a candidate's frame replaces the candidate's score where it is higher;
        # the other peaks follow the candidates, motion by motion, frame by frame.
        known = np.zeros(len(at), dtype=bool)
        for i in np.flatnonzero(np.isin(pm * (1 << 32) + pf,
                                        [m * (1 << 32) + f for m, f in table])):
            key = (int(pm[i]), int(pf[i]))
            known[i] = True
            if ps[i] > table[key][0]:
                table[key] = (float(ps[i]), int(pv[i]))
        if not table and not len(at):
            return None
        keys = list(table)
        new = ~known
        out[0].append(np.r_[np.array([k[0] for k in keys], dtype=np.int64), pm[new]])
        out[1].append(np.r_[np.array([k[1] for k in keys], dtype=np.int64), pf[new]])
        out[2].append(np.r_[np.array([table[k][1] for k in keys], dtype=np.int64), pv[new]])
        out[3].append(np.r_[np.array([table[k][0] for k in keys], dtype=np.float64), ps[new]])
    return _States(*out)


def _transition_costs(search: InMotionSearch, s: _States) -> list[np.ndarray]:
    """Cost to each state of sketch j from each of sketch j-1, for j = 1 .. n-1: arrays
    of shape (states of j, states of j-1), so the DP reduces along contiguous rows."""
    st, n_views = search.st, search.index.n_views
    costs = []
    for j in range(1, len(s.motion)):
        pm, pf, pv = s.motion[j - 1], s.frame[j - 1], s.view[j - 1]
        cm, cf, cv = s.motion[j], s.frame[j], s.view[j]
        same = (cm[:, None] == pm[None, :]) & (cf[:, None] > pf[None, :])
        inside = np.zeros(same.shape)
        if st.gap_cost_per_s:  # (a zero cost adds exact zeros: skipped)
            inside += st.gap_cost_per_s * ((cf[:, None] - pf[None, :]) / search.fps[cm][:, None])
        if st.view_cost_per_rad:
            # One camera draws the whole sequence: a change of view inside a motion costs.
            dv = np.abs(cv[:, None] - pv[None, :]) % n_views
            inside += st.view_cost_per_rad * (np.minimum(dv, n_views - dv) * (2 * np.pi / n_views))
        costs.append(np.where(same, inside, st.splice_cost))
    return costs


class _ForwardPass:
    """The DP's forward pass over the states, kept from one answer to the next.

    After an answer its matches (and states near them) are masked (score -inf). Values
    then never rise, so a state whose best predecessor was not changed keeps that
    predecessor and its value: only the states downstream of a change are recomputed,
    with the same arithmetic as a full pass (the same numbers, not an approximation).
    """

    def __init__(self, scores: list[np.ndarray], costs: list[np.ndarray]):
        self.scores, self.costs = scores, costs
        self.value, self.back = [scores[0]], []
        for j in range(1, len(scores)):
            b, v = self._rows(j, np.arange(len(scores[j])))
            self.back.append(b)
            self.value.append(v)

    def _rows(self, j: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Best predecessor and value of the given states of sketch j."""
        total = self.value[j - 1][None, :] - self.costs[j - 1][rows]  # (rows, states of j-1)
        b = np.argmax(total, axis=1)
        return b, total[np.arange(len(rows)), b] + self.scores[j][rows]

    def best(self) -> tuple[list[int], float]:
        path = [int(np.argmax(self.value[-1]))]
        for j in range(len(self.scores) - 1, 0, -1):
            path.append(int(self.back[j - 1][path[-1]]))
        return path[::-1], float(self.value[-1].max())

    def mask(self, masked: list[np.ndarray]) -> None:
        """Give the states ``masked[j]`` of each sketch j the score -inf."""
        for sc, m in zip(self.scores, masked):
            sc[m] = -np.inf  # value[0] is scores[0]: masked with it
        changed = np.zeros(len(self.scores[0]), dtype=bool)
        changed[masked[0]] = True
        for j in range(1, len(self.scores)):
            redo = changed[self.back[j - 1]]  # best predecessor changed
            redo[masked[j]] = True
            rows = np.flatnonzero(redo)
            if len(rows):
                self.back[j - 1][rows], self.value[j][rows] = self._rows(j, rows)
            changed = redo


def _result_from_path(search: InMotionSearch, s: _States, path: list[int]) -> SequenceResult:
    """Consecutive picks in one motion, later frames, form one segment."""
    picks = [(int(s.motion[j][p]), int(s.frame[j][p]), float(s.score[j][p]))
             for j, p in enumerate(path)]
    segs, run = [], [0]
    for j in range(1, len(picks) + 1):
        if j < len(picks) and picks[j][0] == picks[run[-1]][0] and picks[j][1] > picks[run[-1]][1]:
            run.append(j)
            continue
        segs.append(search.segment(picks[run[0]][0], run, [picks[r][1] for r in run],
                                   [picks[r][2] for r in run]))
        run = [j]
    return SequenceResult(segs, len(segs) > 1, float(np.mean([p[2] for p in picks])))


def global_ordering(search: InMotionSearch, readings: list[list[SketchFeature]],
                    selections: list[list[Candidate]], best_global: list[float],
                    max_results: int, picks: list[list[Candidate]] | None = None
                    ) -> list[SequenceResult]:
    """The best path, then alternatives: each next one may not reuse (within
    ``alternative_exclusion_s``) a match of an earlier answer, so the list offers other
    motions and other occurrences (another cycle of a repeated move), not near-copies.

    ``picks``: per sketch, the candidates the user picked. A state at a picked posture
    (:func:`near_picks`) earns a bonus larger than any path's score and costs, so the
    best path passes through as many picks as any path can (a splice where no motion has
    them all), and among those has the best score; the bonus is not in the result's score.
    """
    s = _collect_states(search, readings, selections, best_global)
    if s is None:
        return []
    n = len(readings)
    costs = _transition_costs(search, s)
    window = search.st.alternative_exclusion_s
    results: list[SequenceResult] = []
    scores = [x.astype(np.float64) for x in s.score]
    # Scores are at most 1 and costs at least 0 and at most splice_cost a step: one more
    # pick on the path outweighs every other difference between two paths.
    bonus = 2.0 * n + search.st.splice_cost * n + 1.0
    at_pick = [near_picks(search, sel, s.motion[j], s.frame[j]) if sel else
               np.zeros(len(s.motion[j]), dtype=bool)
               for j, sel in enumerate(picks or [[] for _ in range(n)])]
    forward = _ForwardPass([sc + bonus * near for sc, near in zip(scores, at_pick)], costs)
    for _ in range(3 * max_results):
        path, total = forward.best()
        if not np.isfinite(total):
            break
        total -= bonus * sum(bool(at_pick[j][p]) for j, p in enumerate(path))
        if total < -n:
            break
        res = _result_from_path(search, s, path)
        forward.mask([np.flatnonzero(
            (s.motion[j] == s.motion[j][p])
            & (np.abs(s.frame[j] - s.frame[j][p]) <= window * search.fps[s.motion[j][p]]))
            for j, p in enumerate(path)])
        if any(overlapping(res, other) for other in results):
            continue
        res.score = total / n
        results.append(res)
        if len(results) >= max_results:
            break
    return results
