"""The paper's k-d tree over limb directions (Tang et al. 2014, §5.4), as written.

Each node splits on the limb whose directions vary most (eq. 4:
``σ_i = mean (1 − cos(ld_i, mean ld_i))²``); the node holds the posture whose limb i is
closest to the mean; the postures are halved by the line (through the origin of the
direction plane) along that posture's limb i. Search descends both sides where
``1 − |cos(ld_target,i, ld_node,i)| < threshold`` (the target is near the splitting line),
else only the target's side, and ranks what it reaches by eq. 5. It is approximate: its
recall against the exact answer is measured by ``tests/benchmarks/bench_index.py``.
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.search.scoring import score_projected


class PaperTree:
    """Build once over directions of shape (N, 11, 2); :meth:`search` returns rows."""

    def __init__(self, directions: np.ndarray, leaf_size: int = 16):
        self.dirs = np.asarray(directions, dtype=np.float32)
        n = self.dirs.shape[0]
        self.leaf_size = max(1, int(leaf_size))
        limb, nodepost, left, right, lo, hi = [], [], [], [], [], []
        perm = np.empty(n, dtype=np.intp)
        filled = 0
        # Iterative build: (node id, member rows) on a stack; children ids patched in later.
        stack = [(self._new(limb, nodepost, left, right, lo, hi), np.arange(n))]
        while stack:
            node, members = stack.pop()
            if len(members) <= self.leaf_size:
                lo[node], hi[node] = filled, filled + len(members)
                perm[filled:filled + len(members)] = members
                filled += len(members)
                continue
            d = self.dirs[members]  # (m, 11, 2)
            mean = d.mean(axis=0)
            mean /= np.maximum(np.linalg.norm(mean, axis=-1, keepdims=True), 1e-12)
            cos = np.einsum("mlc,lc->ml", d, mean)
            sigma = ((1.0 - cos) ** 2).mean(axis=0)
            i = int(np.argmax(sigma))
            p = int(np.argmax(cos[:, i]))
            nvec = d[p, i]
            cross = nvec[0] * d[:, i, 1] - nvec[1] * d[:, i, 0]
            rest = np.ones(len(members), bool)
            rest[p] = False
            lmask = (cross >= 0) & rest
            rmask = (cross < 0) & rest
            if not lmask.any() or not rmask.any():  # a split that halves nothing: leaf
                lo[node], hi[node] = filled, filled + len(members)
                perm[filled:filled + len(members)] = members
                filled += len(members)
                continue
            limb[node], nodepost[node] = i, int(members[p])
            a = self._new(limb, nodepost, left, right, lo, hi)
            b = self._new(limb, nodepost, left, right, lo, hi)
            left[node], right[node] = a, b
            stack.append((a, members[lmask]))
            stack.append((b, members[rmask]))
        self.limb = np.array(limb, dtype=np.intp)
        self.post = np.array(nodepost, dtype=np.intp)
        self.left = np.array(left, dtype=np.intp)
        self.right = np.array(right, dtype=np.intp)
        self.lo = np.array(lo, dtype=np.intp)
        self.hi = np.array(hi, dtype=np.intp)
        self.perm = perm[:filled]

    @staticmethod
    def _new(limb, post, left, right, lo, hi) -> int:
        for lst, v in ((limb, -1), (post, -1), (left, -1), (right, -1), (lo, 0), (hi, 0)):
            lst.append(v)
        return len(limb) - 1

    @property
    def n_nodes(self) -> int:
        return len(self.limb)

    def candidates(self, target: np.ndarray, threshold: float) -> np.ndarray:
        """Rows the search reaches for one target (11, 2)."""
        t = np.asarray(target, dtype=np.float32)
        found: list[np.ndarray] = []
        posts: list[int] = []
        stack = [0]
        limb, post, left, right, lo, hi = self.limb, self.post, self.left, self.right, self.lo, self.hi
        dirs, perm = self.dirs, self.perm
        while stack:
            node = stack.pop()
            if left[node] < 0:
                found.append(perm[lo[node]:hi[node]])
                continue
            i = limb[node]
            nvec = dirs[post[node], i]
            posts.append(post[node])
            ti = t[i]
            c = float(nvec[0] * ti[0] + nvec[1] * ti[1])
            if 1.0 - abs(c) < threshold:
                stack.append(left[node])
                stack.append(right[node])
            elif nvec[0] * ti[1] - nvec[1] * ti[0] >= 0:
                stack.append(left[node])
            else:
                stack.append(right[node])
        rows = np.concatenate(found + [np.array(posts, dtype=np.intp)]) if found or posts else np.zeros(0, np.intp)
        return rows

    def search(self, target: np.ndarray, k: int, threshold: float = 0.3) -> np.ndarray:
        """The best ``k`` (by eq. 5) of the rows the search reaches, best first."""
        rows = self.candidates(target, threshold)
        if len(rows) == 0:
            return rows
        sim = score_projected(self.dirs[rows], target)[:, 0]
        k = min(k, len(rows))
        part = np.argpartition(-sim, k - 1)[:k]
        return rows[part[np.argsort(-sim[part], kind="stable")]]
