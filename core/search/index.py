"""The posture index: every key posture of a library, projected onto every view, searchable
by limb-direction similarity (paper §5.4, eq. 5).

For unit limb directions, eq. 5's mean cosine is ``Sim(a, b) = 1 − ‖a − b‖² / (2·11)`` with
a and b the 22-number features, so the best Sim is the nearest 22-D vector. Three exact
back ends and the paper's tree answer the same question:

- ``"exact"``: scipy's cKDTree, exact top-k by eq. 5 (the default: fastest);
- ``"matrix"``: a blocked float32 matrix product (exact; also does weighted and partial
  queries — limbs missing from a sketch, foreshortened limbs — exactly);
- ``"brute"``: plain float64 numpy over everything (the reference);
- ``"paper"``: the paper's k-d tree (:mod:`sketchmo.core.search.paper_tree`), approximate.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from sketchmo.core.model.body import N_LIMBS
from sketchmo.core.search.features import posture_features
from sketchmo.core.search.scoring import score_projected

#: Search answers remembered (a query's postures are searched a few times in a row).
_MEMO_SIZE = 16
#: The k-d tree's leaf size (measured at 10x: 16 and 64 query no faster than 32).
_TREE_LEAF_SIZE = 32


@dataclass
class MotionInfo:
    """What the index keeps of a motion (the motion itself is loaded again on demand)."""

    id: str
    source: str
    format: str
    fps: float
    n_frames: int
    rig: str
    description: str


class PostureIndex:
    """Key postures × views with their LD features.

    Attributes
    ----------
    motions : list of MotionInfo
    kp_motion : array of int, shape (K,)
        Motion (index into ``motions``) of each key posture.
    kp_frame : array of int, shape (K,)
    kp_body : array, shape (K, 12, 3), float32
        The 3D 12-joint body of each key posture, metres.
    directions : array, shape (K, V, 11, 2), float32
    visibility : array, shape (K, V, 11), float32
        Projected over 3D limb length (foreshortening), per view.
    n_views : int
    weighted : array, shape (K, V, 11, 2), float32, optional
        ``directions × visibility`` (computed when not given; the cache stores it).
    """

    def __init__(self, motions, kp_motion, kp_frame, kp_body, directions, visibility,
                 n_views: int, params: dict | None = None, weighted: np.ndarray | None = None):
        self.motions: list[MotionInfo] = list(motions)
        self.kp_motion = np.asarray(kp_motion, dtype=np.int32)
        self.kp_frame = np.asarray(kp_frame, dtype=np.int32)
        self.kp_body = np.asarray(kp_body, dtype=np.float32)
        self.directions = np.asarray(directions, dtype=np.float32)
        self.visibility = np.asarray(visibility, dtype=np.float32)
        self.n_views = int(n_views)
        self.params = dict(params or {})
        self.motion_index = {m.id: i for i, m in enumerate(self.motions)}
        self._flat = np.ascontiguousarray(self.directions.reshape(-1, 2 * N_LIMBS))
        self._vis_flat = np.ascontiguousarray(self.visibility.reshape(-1, N_LIMBS))
        self._kdtree = None
        #: Exact searches answered by a matrix product before the k-d tree is built (see
        #: :meth:`defer_tree`); 0 = build the tree on the first exact search.
        self._searches_before_tree = 0
        #: The process said it makes few searches (:meth:`defer_tree`; see :meth:`resolve`).
        self._few_searches = False
        self._sq_norms: np.ndarray | None = None
        if weighted is None:
            weighted = self.directions * self.visibility[..., None]
        self.weighted = np.asarray(weighted, dtype=np.float32)
        self._flat_vis = self.weighted.reshape(-1, 2 * N_LIMBS)
        self._paper = None
        #: Recent deep answers by query (see :meth:`search_rows`'s ``prefetch``).
        self._memo: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}

    # -- sizes ---------------------------------------------------------------------------
    @property
    def n_key_postures(self) -> int:
        return int(self.kp_frame.shape[0])

    @property
    def n_projected(self) -> int:
        return self._flat.shape[0]

    @property
    def features(self) -> np.ndarray:
        """All projected postures' features, shape (K·V, 22), float32; row r is key posture
        ``r // V`` in view ``r % V``."""
        return self._flat

    # -- back ends -----------------------------------------------------------------------
    def resolve(self, method: str, matrix_max_rows: int) -> str:
        """``"auto"``: by the searches the process will make. One that searches a few
        sketches (it said so with :meth:`defer_tree`: a one-log command line) takes the
        exact matrix product up to ``matrix_max_rows`` projected postures (no tree to
        build, no scipy.spatial import: it starts faster), the k-d tree above; any other
        (the GUI, several logs) the k-d tree, the faster search once built. Any other
        method as given."""
        if method != "auto":
            return method
        few = self._few_searches and self.n_projected <= matrix_max_rows
        return "matrix" if few else "exact"

    @property
    def kdtree(self):
        """scipy's cKDTree over :attr:`features`, built on first use or by :meth:`prepare`
        (0.05 s at 76,032 rows, 0.6-0.75 s at 935,216; the cache does not store it, since
        cKDTree has no public way to save and restore a built tree)."""
        if self._kdtree is None:
            from scipy.spatial import cKDTree

            self._kdtree = cKDTree(self._flat, leafsize=_TREE_LEAF_SIZE,
                                   balanced_tree=False, compact_nodes=False)
        return self._kdtree

    @property
    def has_tree(self) -> bool:
        """Whether the k-d tree is built."""
        return self._kdtree is not None

    def defer_tree(self, searches: int) -> None:
        """Answer the next ``searches`` exact searches without the k-d tree, then build it.

        A short-lived process (one stroke log on the command line) searches a few times:
        importing scipy.spatial and building the tree over 10⁶ vectors costs it more than
        a matrix product over all of them for each search. The answers are the exact
        nearest (:meth:`_matrix_query`); the tree's are within ``1 + eps`` of them.
        It also marks the process as one of few searches (:meth:`resolve` ``"auto"``).
        """
        self._searches_before_tree = int(searches)
        self._few_searches = self._searches_before_tree > 0

    def prepare(self, method: str) -> None:
        """Build the search structure of ``method`` now (the library load does this, so
        the first query does not pay for it)."""
        if self.n_projected and method == "exact":
            self.kdtree  # noqa: B018
        elif self.n_projected and method == "paper":
            self.paper_tree  # noqa: B018

    @property
    def paper_tree(self):
        if self._paper is None:
            from sketchmo.core.search.paper_tree import PaperTree

            self._paper = PaperTree(self._flat.reshape(-1, N_LIMBS, 2),
                                    leaf_size=self.params["paper_tree_leaf_size"])
        return self._paper

    def search_rows(self, query: np.ndarray, k: int, method: str = "exact",
                    weights: np.ndarray | None = None, use_visibility: bool = False,
                    paper_threshold: float = 0.3, prefetch: int = 0
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Top-k projected postures for one sketch feature.

        Parameters
        ----------
        query : array, shape (11, 2)
            Unit limb directions, y up; rows of missing limbs are ignored when their
            weight is 0.
        k : int
        method : {"exact", "matrix", "brute", "paper"}
        weights : array, shape (11,), optional
            Per-limb weights of the sketch (0 = limb not drawn). Weighted or partial queries
            always run on the matrix back end (exact).
        use_visibility : bool
            Weigh each database limb by its foreshortening too (matrix back end).
        prefetch : int
            ``"exact"`` and the matrix product: find at least this many and remember the
            answer, so that the next searches of the same query (a posture's candidates,
            then the sequence search's deeper pool) take a prefix instead of searching
            again. A prefix is used only where no two of its scores tie (both back ends
            order ties in a way that depends on k), so answers are a fresh search's.

        Returns
        -------
        rows : array of int, shape (k,)
            Rows of :attr:`features`, best first.
        scores : array, shape (k,)
            Eq. 5 (weighted mean cosine), best first.
        """
        q = np.asarray(query, dtype=np.float64).reshape(N_LIMBS, 2)
        k = int(min(max(k, 1), self.n_projected))
        plain = weights is None or np.all(np.asarray(weights) == 1.0)
        if not plain or use_visibility or method == "matrix":
            w = np.ones(N_LIMBS) if plain else np.asarray(weights, dtype=np.float64)
            return self.search_weighted(q[None], w[None], k, prefetch, use_visibility)[0]
        if method == "exact":
            return self.search_exact(q[None], k, prefetch)[0]
        if method == "brute":
            sim = score_projected(self._flat.astype(np.float64), q)[:, 0]
            rows = np.argsort(-sim, kind="stable")[:k]
            return rows, sim[rows]
        if method == "paper":
            rows = self.paper_tree.search(q, k, threshold=paper_threshold)
            return rows, score_projected(self._flat[rows], q)[:, 0].astype(np.float64)
        raise ValueError(f"unknown index method {method!r} (exact, matrix, brute or paper)")

    def _remembered(self, key: tuple, k: int, prefetch: int, direction: float,
                    search: Callable[[int], tuple[np.ndarray, np.ndarray]]
                    ) -> tuple[np.ndarray, np.ndarray]:
        """``search(k)`` (rows and values, best first; values rise for ``direction`` 1,
        fall for -1), answered from a remembered deeper search of the same key where
        that gives the same answer: no two of the first k + 1 values tie."""
        hit = self._memo.get(key)
        if hit is None or len(hit[0]) < min(k + 1, self.n_projected):
            # One more than asked: whether the next one ties with the last is seen.
            hit = search(int(min(max(k, prefetch) + 1, self.n_projected)))
            if len(self._memo) >= _MEMO_SIZE:
                self._memo.pop(next(iter(self._memo)))
            self._memo[key] = hit
        rows, values = hit
        if np.all(direction * np.diff(values[:k + 1]) > 0):  # no tie inside or at the cut
            return rows[:k], values[:k]
        return search(k)  # ties: their order depends on k, so search for k itself

    def search_exact(self, queries: np.ndarray, k: int, prefetch: int = 0, eps: float = 0.0
                     ) -> list[tuple[np.ndarray, np.ndarray]]:
        """:meth:`search_rows` ``"exact"`` (unweighted eq. 5) of several queries at once: the
        ones not remembered are searched in one k-d tree call (a sketch's readings).

        Parameters
        ----------
        queries : array, shape (R, 11, 2)
            Unit limb directions, y up.
        k, prefetch : int
            As in :meth:`search_rows`.
        eps : float
            The tree's approximation (cKDTree ``eps``): the i-th row found is at most
            ``1 + eps`` times as far as the true i-th nearest; 0 = exact. With eps > 0
            a remembered deeper answer's prefix may differ from a fresh search of
            depth k (it is as near or nearer). The search without a tree
            (:meth:`defer_tree`) is always exact.

        Returns
        -------
        list of R (rows, scores), each shape (k,), best first
        """
        qf = np.asarray(queries, dtype=np.float32).reshape(-1, 2 * N_LIMBS)
        k = int(min(max(k, 1), self.n_projected))
        keys = [("exact", float(eps), q.tobytes()) for q in qf]
        depth = int(min(max(k, prefetch) + 1, self.n_projected))
        missing = [i for i, key in enumerate(keys)
                   if len(self._memo.get(key, ((),))[0]) < min(k + 1, self.n_projected)]
        if missing:
            for i, hit in zip(missing, self._nearest(qf[missing], depth, eps)):
                self._remember(keys[i], hit)
        out = []
        for q, key in zip(qf, keys):
            rows, dist = self._remembered(key, k, prefetch, 1.0,
                                          lambda d, q=q: self._nearest(q[None], d, eps)[0])
            out.append((rows.astype(np.intp), 1.0 - dist ** 2 / (2.0 * N_LIMBS)))
        return out

    def _nearest(self, queries: np.ndarray, k: int, eps: float = 0.0
                 ) -> list[tuple[np.ndarray, np.ndarray]]:
        """The k nearest rows of each query (shape (R, 22), float32) and their Euclidean
        distances, nearest first: from the k-d tree, or from :meth:`_matrix_query` while
        the tree is deferred."""
        if self._kdtree is None and self._searches_before_tree > 0:
            self._searches_before_tree -= 1
            return self._matrix_query(queries, k)
        dist, rows = self.kdtree.query(queries, k=k, eps=eps)
        dist, rows = dist.reshape(len(queries), k), rows.reshape(len(queries), k)
        return [(r, d) for r, d in zip(rows, dist)]

    #: Squared distances computed in float32 are within this of the exact ones (rows and
    #: queries of 11 unit vectors: |x|², |q|² ≤ 11, x·q accumulates 22 products; float32
    #: rounding stays below 1e-4 of that): rows this close to the k-th are re-checked.
    _F32_SLACK = 1e-3

    def _matrix_query(self, queries: np.ndarray, k: int) -> list[tuple[np.ndarray, np.ndarray]]:
        """The k-d tree's answer without a tree: squared distances of every row by one
        float32 matrix product (|x|² + |q|² − 2 x·q), then every row that may be among the
        k nearest (within :data:`_F32_SLACK`) measured exactly in float64 as the tree
        measures, and sorted."""
        if self._sq_norms is None:
            self._sq_norms = np.einsum("ij,ij->i", self._flat, self._flat)
        q = np.asarray(queries, dtype=np.float32)
        d2 = self._flat @ (-2.0 * q.T)  # (N, R)
        d2 += self._sq_norms[:, None]
        d2 += np.einsum("ij,ij->i", q, q)[None, :]
        out = []
        for j in range(len(q)):
            col = d2[:, j]
            kth = np.partition(col, k - 1)[k - 1]
            near = np.flatnonzero(col <= kth + self._F32_SLACK)
            diff = self._flat[near].astype(np.float64) - q[j].astype(np.float64)
            dist = np.sqrt(np.einsum("ij,ij->i", diff, diff))
            order = np.argsort(dist, kind="stable")[:k]
            out.append((near[order], dist[order]))
        return out

    def search_weighted(self, queries: np.ndarray, weights: np.ndarray, k: int,
                        prefetch: int = 0, use_visibility: bool = False
                        ) -> list[tuple[np.ndarray, np.ndarray]]:
        """:meth:`search_rows`' matrix back end (the weighted eq. 5, exact) of several
        queries: the ones not remembered are scored in one matrix product (a sketch's
        readings: at 10x one product of four costs about what two of one did).

        Parameters
        ----------
        queries : array, shape (R, 11, 2)
        weights : array, shape (R, 11)
        k, prefetch : int
            As in :meth:`search_rows`.
        use_visibility : bool

        Returns
        -------
        list of R (rows, scores), each shape (k,), best first
        """
        qs = np.asarray(queries, dtype=np.float64).reshape(-1, N_LIMBS, 2)
        ws = np.asarray(weights, dtype=np.float64).reshape(-1, N_LIMBS)
        k = int(min(max(k, 1), self.n_projected))
        keys = [("matrix", q.tobytes(), None if np.all(w == 1.0) else w.tobytes(), use_visibility)
                for q, w in zip(qs, ws)]
        depth = int(min(max(k, prefetch) + 1, self.n_projected))
        missing = [i for i, key in enumerate(keys)
                   if len(self._memo.get(key, ((),))[0]) < min(k + 1, self.n_projected)]
        if missing:
            for i, hit in zip(missing, self._search_weighted(qs[missing], depth, ws[missing],
                                                             use_visibility)):
                self._remember(keys[i], hit)
        return [self._remembered(key, k, prefetch, -1.0,
                                 lambda d, q=q, w=w: self._search_weighted(q[None], d, w[None],
                                                                           use_visibility)[0])
                for key, q, w in zip(keys, qs, ws)]

    def _remember(self, key: tuple, hit: tuple[np.ndarray, np.ndarray]) -> None:
        self._memo.pop(key, None)
        if len(self._memo) >= _MEMO_SIZE:
            self._memo.pop(next(iter(self._memo)))
        self._memo[key] = hit

    def _search_weighted(self, qs: np.ndarray, k: int, weights: np.ndarray,
                         use_visibility: bool) -> list[tuple[np.ndarray, np.ndarray]]:
        """Top k of each query (shape (R, 11, 2), weights (R, 11)) by the weighted eq. 5
        over every row, one matrix product for all."""
        if use_visibility:
            scores = score_projected(self._flat, qs, weights, self._vis_flat, self._flat_vis)
        else:
            scores = score_projected(self._flat, qs, weights)
        out = []
        for sc in scores.T:
            part = np.argpartition(-sc, k - 1)[:k] if k < len(sc) else np.arange(len(sc))
            order = part[np.argsort(-sc[part], kind="stable")]
            out.append((order.astype(np.intp), sc[order].astype(np.float64)))
        return out

    def rerank(self, rows: np.ndarray, query: np.ndarray, weights: np.ndarray | None = None,
               use_visibility: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Score given rows by the weighted eq. 5 and sort them, best first.

        Used to weigh foreshortened limbs cheaply: an exact unweighted top-K from the
        k-d tree, re-scored with the weights.
        """
        rows = np.asarray(rows, dtype=np.intp)
        if use_visibility:
            sc = score_projected(self._flat[rows], query, weights, self._vis_flat[rows],
                                 self._flat_vis[rows])[:, 0]
        else:
            sc = score_projected(self._flat[rows], query, weights)[:, 0]
        order = np.argsort(-sc, kind="stable")
        return rows[order], sc[order].astype(np.float64)

    def postures_of(self, motion: str) -> np.ndarray:
        """Key-posture rows (into ``kp_*``) of one motion, in frame order."""
        mi = self.motion_index[motion]
        return np.flatnonzero(self.kp_motion == mi)


def index_from_key_postures(infos: list[MotionInfo], key_frames: list[np.ndarray],
                            key_bodies: list[np.ndarray], n_views: int,
                            params: dict) -> PostureIndex:
    """The index of given key postures, projected onto ``n_views`` views.

    Parameters
    ----------
    infos : one per motion
    key_frames : per motion, its key-posture frames, shape (K_m,)
    key_bodies : per motion, those frames' 12-joint bodies, shape (K_m, 12, 3)
    """
    if key_bodies:
        body = np.concatenate(key_bodies).astype(np.float32)
        kp_motion = np.concatenate([np.full(len(f), i, dtype=np.int32)
                                    for i, f in enumerate(key_frames)])
        kp_frame = np.concatenate(key_frames).astype(np.int32)
    else:
        body = np.zeros((0, 12, 3), np.float32)
        kp_motion = kp_frame = np.zeros(0, np.int32)
    directions, visibility = posture_features(body, n_views)
    return PostureIndex(infos, kp_motion, kp_frame, body, directions, visibility, n_views, params)
