"""Retrieval (paper §6, Algorithm 1): candidate postures for a sketch, the posture-by-
posture sequence search, and splicing groups through the motion graph.

Beyond the paper:

- the global ordering search (``sequence_method = "dp"``): dynamic programming over every
  sketch's matches, with temporal order inside a motion free and a cost for each splice, so
  one badly drawn key posture no longer splits the result (Algorithm 1's weakness);
- foreshortened limbs weighed by their projected length, mirror-tolerant matching, and
  partial sketches matched on the limbs they have.
"""
from __future__ import annotations

import time
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np
from scipy.ndimage import maximum_filter1d

from sketchmo.core.model.body import MIRROR_LIMBS, N_LIMBS
from sketchmo.core.library.build import LoadedLibrary
from sketchmo.core.search.features import posture_features
from sketchmo.core.library.scan import load_motion
from sketchmo.core.model.motion import Motion
from sketchmo.core.retrieval.motiongraph import MotionGraph
from sketchmo.core.model.rigs import load_profiles
from sketchmo.core.retrieval.splice import Piece, splice


@dataclass
class SketchFeature:
    """What retrieval needs of a sketched posture.

    Attributes
    ----------
    directions : array, shape (11, 2)
        Unit limb directions, y up.
    weights : array, shape (11,)
        1 for a drawn limb, 0 for a missing one.
    """

    directions: np.ndarray
    weights: np.ndarray

    @classmethod
    def from_labelled(cls, lp) -> "SketchFeature":
        """From a :class:`sketchmo.core.sketch.label.LabelledPosture`."""
        return cls(np.asarray(lp.directions, float), np.asarray(lp.present, float))

    @property
    def partial(self) -> bool:
        return bool(np.any(self.weights == 0))

    def mirrored(self) -> "SketchFeature":
        """Left and right swapped (a person who mixed up the figure's sides)."""
        return SketchFeature(self.directions[MIRROR_LIMBS], self.weights[MIRROR_LIMBS])


@dataclass
class Candidate:
    """A key posture that matches a sketch."""

    motion: str
    frame: int
    view: int
    score: float
    posture: int  # row of the index's key-posture arrays
    body: np.ndarray  # (12, 3) metres
    description: str = ""
    mirrored: bool = False

    def as_dict(self) -> dict:
        d = {"motion": self.motion, "frame": self.frame, "view": self.view,
             "score": round(float(self.score), 5)}
        if self.mirrored:
            d["mirrored"] = True
        return d


@dataclass
class Segment:
    """Frames ``start .. end`` (inclusive) of a motion, and where the sketches matched."""

    motion: str
    start: int
    end: int
    sketches: list[int] = field(default_factory=list)
    frames: list[int] = field(default_factory=list)
    scores: list[float] = field(default_factory=list)

    def as_dict(self) -> dict:
        return {"motion": self.motion, "start": int(self.start), "end": int(self.end),
                "sketches": self.sketches, "frames": [int(f) for f in self.frames]}


@dataclass
class SequenceResult:
    """A retrieved motion: one segment, or several spliced through the motion graph."""

    segments: list[Segment]
    synthesized: bool
    score: float
    transitions: list[list[tuple[str, int, int]]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def as_dict(self) -> dict:
        d = {"segments": [s.as_dict() for s in self.segments], "synthesized": self.synthesized,
             "score": round(float(self.score), 5)}
        if self.transitions:
            d["transitions"] = [[{"motion": m, "start": a, "end": b} for m, a, b in tr]
                                for tr in self.transitions]
        if self.warnings:
            d["warnings"] = self.warnings
        return d


class MotionStore:
    """Full motions loaded again from their files on demand (most recently used kept)."""

    def __init__(self, opened: LoadedLibrary, cfg: dict, capacity: int = 16):
        self.opened = opened
        self.cfg = cfg
        self.capacity = capacity
        self._cache: OrderedDict[str, Motion] = OrderedDict()
        self._profiles = None

    def get(self, motion_id: str) -> Motion:
        if motion_id in self._cache:
            self._cache.move_to_end(motion_id)
            return self._cache[motion_id]
        info = self.opened.index.motions[self.opened.index.motion_index[motion_id]]
        m = self.opened.cached_motion(motion_id)
        if m is not None:
            return self._keep(motion_id, m)
        if self._profiles is None:
            self._profiles = load_profiles(self.cfg["library"].get("rig_profiles") or None)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            m = load_motion(info.source, self._profiles, float(self.cfg["library"]["amc_default_fps"]))
        m.id = info.id
        m.description = info.description
        return self._keep(motion_id, m)

    def _keep(self, motion_id: str, m: Motion) -> Motion:
        self._cache[motion_id] = m
        if len(self._cache) > self.capacity:
            self._cache.popitem(last=False)
        return m


class Retriever:
    """Searches one opened index (see :func:`sketchmo.core.library.build.open_library`)."""

    def __init__(self, opened: LoadedLibrary, cfg: dict):
        self.opened = opened
        self.index = opened.index
        self.cfg = cfg
        r = cfg["retrieval"]
        self.m_c = int(r["candidates"])
        self.m_sel = int(r["selected"])
        self.dup_s = float(r["duplicate_window_s"])
        self.margin_s = float(r["segment_margin_s"])
        self.weigh_vis = bool(r["weigh_foreshortening"])
        self.mirror = bool(r["mirror_tolerant"])
        self.method = str(r["sequence_method"])
        self.accept_min = float(r.get("accept_min", 0.75))
        self.accept_margin = float(r.get("accept_margin", 0.1))
        self.splice_cost = float(r.get("splice_cost", 0.3))
        self.gap_cost = float(r.get("gap_cost_per_s", 0.0))
        self.view_cost = float(r.get("view_cost_per_rad", 0.0))
        self.max_peaks = int(r.get("peaks_per_motion", 8))
        self.search_hz = float(r.get("search_hz", 30.0))
        self.auto_pool = int(r.get("auto_pool", 32))
        self.index_kind = str(cfg["index"]["kind"])
        self.paper_thr = float(cfg["index"]["paper_tree_threshold"])
        self._frame_feats: OrderedDict[int, tuple[np.ndarray, np.ndarray]] = OrderedDict()
        self.store = MotionStore(opened, cfg)
        self._fps = np.array([m.fps for m in self.index.motions])
        self._feat_capacity = 256

    # -- single posture ------------------------------------------------------------------
    def candidates(self, sketch: SketchFeature, m_c: int | None = None) -> list[Candidate]:
        """The top ``m_c`` key postures for a sketch, near-duplicates collapsed.

        Near-duplicates: same motion and view, frames within ``duplicate_window_s``; the
        best of them stays.
        """
        m_c = int(m_c or self.m_c)
        pool = max(32, 3 * m_c)  # headroom for the near-duplicates collapsed below
        rows, scores = self._search(sketch, pool)
        mirrored = np.zeros(len(rows), dtype=bool)
        if self.mirror:
            m_rows, m_scores = self._search(sketch.mirrored(), pool)
            rows = np.concatenate([rows, m_rows])
            scores = np.concatenate([scores, m_scores])
            mirrored = np.concatenate([mirrored, np.ones(len(m_rows), dtype=bool)])
            order = np.argsort(-scores, kind="stable")
            rows, scores, mirrored = rows[order], scores[order], mirrored[order]
        idx = self.index
        kp, view = np.divmod(rows, idx.n_views)
        mi = idx.kp_motion[kp]
        frame = idx.kp_frame[kp]
        fps = self._fps[mi]
        # A candidate is a near-duplicate of any better one of the same motion and view
        # within the window (rows come best first); the best of each bunch stays.
        near = ((mi[:, None] == mi[None, :]) & (view[:, None] == view[None, :])
                & (np.abs(frame[:, None] - frame[None, :]) <= self.dup_s * fps[:, None]))
        keep = ~np.tril(near, k=-1).any(axis=1)
        out = []
        for i in np.flatnonzero(keep)[:m_c]:
            info = idx.motions[mi[i]]
            out.append(Candidate(info.id, int(frame[i]), int(view[i]), float(scores[i]),
                                 int(kp[i]), idx.kp_body[kp[i]], info.description,
                                 bool(mirrored[i])))
        return out

    def _search(self, sketch: SketchFeature, k: int) -> tuple[np.ndarray, np.ndarray]:
        q, w = sketch.directions, sketch.weights
        idx = self.index
        if sketch.partial:
            rows, scores = idx.search_rows(q, k, weights=w, use_visibility=self.weigh_vis)
        else:
            rows, scores = idx.search_rows(q, k, method=self.index_kind,
                                           paper_threshold=self.paper_thr)
            if self.weigh_vis:
                rows, scores = idx.rerank(rows, q, None, use_visibility=True)
        return np.asarray(rows, dtype=np.intp), np.asarray(scores, dtype=np.float64)

    # -- inside one motion ---------------------------------------------------------------
    def frame_step(self, mi: int) -> int:
        """In-motion search looks at about 30 postures a second (every n-th frame)."""
        return max(1, int(round(self.index.motions[mi].fps / self.search_hz)))

    def prepare(self) -> float:
        """Compute the in-motion search features of every motion now (a few hundred ms for
        the CMU set) instead of on first use; the GUI calls it in its loading thread.
        Returns the seconds it took."""
        t0 = time.perf_counter()
        self._feat_capacity = max(self._feat_capacity, len(self.index.motions))
        for mi in range(len(self.index.motions)):
            self.motion_features(mi)
        return time.perf_counter() - t0

    def motion_features(self, mi: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Features of motion ``mi`` every :meth:`frame_step` frames, in every view, ready
        for matrix products: directions (S·V, 22), directions × visibility (S·V, 22) and
        visibility (S·V, 11). Computed once per motion and kept (LRU)."""
        if mi in self._frame_feats:
            self._frame_feats.move_to_end(mi)
            return self._frame_feats[mi]
        body = self.opened.motion_body(self.index.motions[mi].id)[:: self.frame_step(mi)]
        d, v = posture_features(body, self.index.n_views)
        d = d.astype(np.float32)
        v = v.astype(np.float32)
        flat = d.reshape(-1, 2 * N_LIMBS)
        dv = (d * v[..., None]).reshape(-1, 2 * N_LIMBS)
        self._frame_feats[mi] = (flat, dv, v.reshape(-1, N_LIMBS))
        if len(self._frame_feats) > self._feat_capacity:
            self._frame_feats.popitem(last=False)
        return self._frame_feats[mi]

    def frame_scores(self, mi: int, sketch: SketchFeature) -> tuple[np.ndarray, np.ndarray]:
        """Best eq. 5 score over views for the sampled frames of motion ``mi`` (every
        :meth:`frame_step`-th frame), and that view."""
        sc, views = self.frame_scores_many(mi, [sketch])
        return sc[0], views[0]

    def frame_scores_many(self, mi: int, sketches: list[SketchFeature]
                          ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`frame_scores` for several sketches at once (one matrix product).

        Returns
        -------
        scores, views : arrays, shape (n_sketches, sampled frames)
        """
        flat, dv, vis = self.motion_features(mi)
        q = np.stack([(s.directions * s.weights[:, None]).reshape(-1) for s in sketches],
                     axis=1).astype(np.float32)  # (22, S)
        w = np.stack([s.weights for s in sketches], axis=1).astype(np.float32)  # (11, S)
        if self.weigh_vis:
            sc = (dv @ q) / np.maximum(vis @ w, 1e-6)
        else:
            sc = (flat @ q) / np.maximum(w.sum(axis=0), 1e-6)
        sc = sc.T.reshape(len(sketches), -1, self.index.n_views)
        views = np.argmax(sc, axis=2)
        return np.take_along_axis(sc, views[..., None], axis=2)[..., 0], views

    def _accept(self, best_global: float) -> float:
        return max(self.accept_min, best_global - self.accept_margin)

    def find_in_motion(self, mi: int, sketch: SketchFeature, after: int, accept: float
                       ) -> tuple[int, float] | None:
        """The best-scoring frame after ``after`` if it scores ≥ ``accept``, else None."""
        sc, _ = self.frame_scores(mi, sketch)
        step = self.frame_step(mi)
        first = after // step + 1
        sc = sc[first:]
        if not len(sc):
            return None
        f = int(np.argmax(sc))
        if sc[f] < accept:
            return None
        return (first + f) * step, float(sc[f])

    # -- sequences -----------------------------------------------------------------------
    def sequence(self, sketches: list[SketchFeature],
                 selections: list[list[Candidate]] | None = None,
                 method: str | None = None, max_results: int = 5) -> list[SequenceResult]:
        """Motions containing the sketched postures in order (Algorithm 1 or the DP).

        Parameters
        ----------
        sketches : the key postures, in order
        selections : per sketch, the candidates the user picked; for a sketch with none,
            Algorithm 1 takes the top ``[retrieval] selected`` and the global search the
            top ``[retrieval] auto_pool``
        method : "greedy" (the paper's Algorithm 1) or "dp" (global ordering search)
        """
        if not sketches:
            return []
        pools = [self.candidates(s, max(self.auto_pool, self.m_sel)) for s in sketches]
        if selections is None:
            selections = [None] * len(sketches)
        # A sketch the user picked nothing for takes its top m (the CLI's "selection").
        user = [bool(sel) for sel in selections]
        selections = [sel if sel else pool[: self.m_sel] for sel, pool in zip(selections, pools)]
        best_global = [max((c.score for c in pool[:1]), default=0.0) for pool in pools]
        method = method or self.method
        if method == "greedy":
            results = self._greedy(sketches, selections, best_global)
        elif method == "dp":
            # The global search looks through the wider pool where the user chose nothing.
            lists = [sel if u else pool for sel, pool, u in zip(selections, pools, user)]
            results = self._dp(sketches, lists, best_global, max_results)
        else:
            raise ValueError(f"unknown sequence method {method!r} (greedy or dp)")
        results = results[:max_results]
        # The best result is spliced now (its transitions are part of the answer); the
        # alternatives when they are played (synthesize), which keeps the search fast.
        if results and len(results[0].segments) > 1:
            self._connect(results[0])
        return results

    def _segment(self, mi: int, sketch_ids: list[int], frames: list[int], scores: list[float]) -> Segment:
        info = self.index.motions[mi]
        margin = int(round(self.margin_s * info.fps))
        return Segment(info.id, max(0, frames[0] - margin), min(info.n_frames - 1, frames[-1] + margin),
                       list(sketch_ids), list(frames), list(scores))

    def _greedy(self, sketches, selections, best_global) -> list[SequenceResult]:
        """Algorithm 1: from S_i, follow each selected candidate's motion as far as the later
        sketches are found in order; keep the motions reaching the largest k; go on at k+1."""
        n = len(sketches)
        i = 0
        groups: list[list[Segment]] = []
        while i < n:
            best_k, best = i, []
            for cand in selections[i]:
                mi = self.index.motion_index[cand.motion]
                frames, scores, k = [cand.frame], [cand.score], i
                f = cand.frame
                for j in range(i + 1, n):
                    hit = self.find_in_motion(mi, sketches[j], f, self._accept(best_global[j]))
                    if hit is None:
                        break
                    f = hit[0]
                    frames.append(f)
                    scores.append(hit[1])
                    k = j
                seg = self._segment(mi, list(range(i, k + 1)), frames, scores)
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

    def _dp(self, sketches, selections, best_global, max_results) -> list[SequenceResult]:
        """Global ordering search over every sketch's matches in the candidates' motions.

        States for sketch j: the best frame of each stretch scoring ≥ the acceptance level
        in every motion of any selected candidate, plus the selected candidates. Moving on
        inside one motion (later frame) costs a little per second of gap; switching motion
        costs ``splice_cost``. The best total score wins; other single-motion answers
        follow as alternatives.
        """
        n = len(sketches)
        motions = list(dict.fromkeys(self.index.motion_index[c.motion]
                                     for sel in selections for c in sel))
        accept = [self._accept(g) - 0.1 for g in best_global]  # looser: the DP weighs them
        found: list[dict] = [{(self.index.motion_index[c.motion], c.frame): (c.score, c.view)
                              for c in sel} for sel in selections]
        for mi in motions:
            scores, views = self.frame_scores_many(mi, sketches)
            step = self.frame_step(mi)
            sep = max(1, int(0.2 * self.index.motions[mi].fps / step))
            for j in range(n):
                sc, st = scores[j], found[j]
                for f in _peaks(sc, accept[j], sep, self.max_peaks):
                    key = (mi, int(f) * step)
                    if float(sc[f]) > st.get(key, (-1.0, 0))[0]:
                        st[key] = (float(sc[f]), int(views[j, f]))
        states = [[(mi, f, s, v) for (mi, f), (s, v) in st.items()] for st in found]
        if any(not s for s in states):
            return []
        motion_of = [np.array([st[0] for st in sts]) for sts in states]
        frame_of = [np.array([st[1] for st in sts]) for sts in states]
        view_of = [np.array([st[3] for st in sts]) for sts in states]
        scores = [np.array([st[2] for st in sts]) for sts in states]
        costs = []  # transition cost from each state of sketch j-1 to each of sketch j
        for j in range(1, n):
            pm, pf, pv = motion_of[j - 1], frame_of[j - 1], view_of[j - 1]
            cm, cf, cv = motion_of[j], frame_of[j], view_of[j]
            fps = self._fps[cm]
            same = (pm[:, None] == cm[None, :]) & (cf[None, :] > pf[:, None])
            gap = (cf[None, :] - pf[:, None]) / fps[None, :]
            # One camera draws the whole sequence: a change of view inside a motion costs.
            dv = np.abs(pv[:, None] - cv[None, :]) % self.index.n_views
            dv = np.minimum(dv, self.index.n_views - dv) * (2 * np.pi / self.index.n_views)
            costs.append(np.where(same, self.gap_cost * gap + self.view_cost * dv,
                                  self.splice_cost))

        def best_path(sc: list[np.ndarray]) -> tuple[list[int], float]:
            value, back = sc[0], []
            for j in range(1, n):
                total = value[:, None] - costs[j - 1]
                b = np.argmax(total, axis=0)
                back.append(b)
                value = total[b, np.arange(total.shape[1])] + sc[j]
            path = [int(np.argmax(value))]
            for j in range(n - 1, 0, -1):
                path.append(int(back[j - 1][path[-1]]))
            return path[::-1], float(value.max())

        # The best path, then alternatives: each next one may not reuse (within 0.5 s) a
        # match of an earlier answer, so the list offers other motions and other
        # occurrences (another cycle of a repeated move), not near-copies.
        results: list[SequenceResult] = []
        sc = [x.copy() for x in scores]
        for _ in range(3 * max_results):
            path, total = best_path(sc)
            if not np.isfinite(total) or total < -n:
                break
            picks = [states[j][p] for j, p in enumerate(path)]
            res = self._result_from_picks(picks)
            for j, p in enumerate(path):
                near = ((motion_of[j] == motion_of[j][p]) & (np.abs(frame_of[j] - frame_of[j][p])
                        <= 0.5 * self._fps[motion_of[j][p]]))
                sc[j] = np.where(near, -np.inf, sc[j])
            if any(_overlapping(res, other) for other in results):
                continue
            res.score = total / n
            results.append(res)
            if len(results) >= max_results:
                break
        return results

    def _result_from_picks(self, picks: list[tuple]) -> SequenceResult:
        segs: list[Segment] = []
        run: list[int] = [0]
        for j in range(1, len(picks) + 1):
            if j < len(picks) and picks[j][0] == picks[run[-1]][0] and picks[j][1] > picks[run[-1]][1]:
                run.append(j)
                continue
            mi = picks[run[0]][0]
            segs.append(self._segment(mi, run, [picks[r][1] for r in run], [picks[r][2] for r in run]))
            run = [j]
        score = float(np.mean([p[2] for p in picks]))
        return SequenceResult(segs, len(segs) > 1, score)

    # -- splicing ------------------------------------------------------------------------
    @property
    def graph(self) -> MotionGraph:
        return self.opened.graph

    def _connect(self, result: SequenceResult) -> None:
        """Find a motion-graph transition between consecutive segments.

        The seam may leave segment a anywhere in the ``search_s`` after its last sketch and
        enter segment b anywhere in the ``search_s`` before its first, so the segments are
        trimmed to where the transition goes. Where the graph has no path, the seam is a
        direct blend (said in the result's warnings).
        """
        g = self.graph
        result.transitions = []
        window = float(self.cfg["motion_graph"].get("search_s", 2.0))
        for a, b in zip(result.segments, result.segments[1:]):
            ma, mb = self.index.motion_index[a.motion], self.index.motion_index[b.motion]
            ia, ib = self.index.motions[ma], self.index.motions[mb]
            last_a, first_b = a.frames[-1], b.frames[0]
            a_frames = np.arange(last_a, min(ia.n_frames, last_a + int(window * ia.fps) + 1))
            b_frames = np.arange(max(0, first_b - int(window * ib.fps)), first_b + 1)
            found = g.connect(ma, a_frames, mb, b_frames)
            if found is None:
                result.warnings.append(
                    f"no motion-graph path from {a.motion} to {b.motion}: joined by a direct blend")
                result.transitions.append([])
                continue
            leave, via, enter = found
            a.end, b.start = leave, enter
            runs: list[list] = []
            for m, t0, t1 in via:
                mid = self.index.motions[m].id
                if runs and runs[-1][0] == mid and t0 >= runs[-1][1] and t0 - runs[-1][2] <= 8:
                    runs[-1][2] = t1
                else:
                    runs.append([mid, t0, t1])
            result.transitions.append([tuple(r) for r in runs])

    def synthesize(self, result: SequenceResult) -> tuple[Motion, list[int]]:
        """The result as one motion: a single segment's frames, or segments and motion-graph
        transitions spliced. Returns the motion and the output frames where each sketch
        matched."""
        blend = float(self.cfg["motion_graph"]["blend_s"])
        if len(result.segments) > 1 and len(result.transitions) != len(result.segments) - 1:
            self._connect(result)
        pieces: list[Piece] = []
        for n, seg in enumerate(result.segments):
            if n and result.transitions and n - 1 < len(result.transitions):
                for mid, t0, t1 in result.transitions[n - 1]:
                    pieces.append(Piece(self.store.get(mid), t0, t1))
            pieces.append(Piece(self.store.get(seg.motion), seg.start, seg.end))
        groups = {tuple(p.motion.skeleton.names) for p in pieces}
        if len(groups) > 1:  # cannot splice across skeletons: play the first segment only
            seg = result.segments[0]
            pieces = [Piece(self.store.get(seg.motion), seg.start, seg.end)]
        motion, seams = splice(pieces, blend, motion_id="result",
                               blend_speed=float(self.cfg["motion_graph"].get("blend_speed", 1.0)))
        # Where did each sketch land in the output? Walk the pieces' frame counts.
        marks: list[int] = []
        starts = [0] + seams
        seg_piece = [i for i, p in enumerate(pieces)
                     if any(p.motion.id == s.motion and p.start == s.start and p.end == s.end
                            for s in result.segments)]
        for seg, pi in zip(result.segments, seg_piece):
            base = starts[pi] if pi < len(starts) else 0
            shift = 0 if pi == 0 else 1  # the spliced piece's first frame was dropped
            scale = motion.fps / pieces[pi].motion.fps
            for f in seg.frames:
                marks.append(int(round(base + (f - seg.start) * scale)) - shift)
        return motion, [max(0, min(motion.n_frames - 1, m)) for m in marks]


def _overlapping(a: SequenceResult, b: SequenceResult) -> bool:
    """Same motions in the same order, each pair of segments overlapping."""
    if [s.motion for s in a.segments] != [s.motion for s in b.segments]:
        return False
    return all(x.start <= y.end and y.start <= x.end for x, y in zip(a.segments, b.segments))


def _peaks(sc: np.ndarray, accept: float, min_sep: int, most: int) -> np.ndarray:
    """Indices of the best local maxima ≥ accept (maxima of a ±min_sep window), at most
    ``most`` of them, in increasing order."""
    if not len(sc):
        return np.zeros(0, np.intp)
    local = maximum_filter1d(sc, size=2 * min_sep + 1, mode="nearest")
    ok = np.flatnonzero((sc >= accept) & (sc >= local))
    if len(ok) > most:
        ok = ok[np.argsort(-sc[ok], kind="stable")[:most]]
    return np.sort(ok)
