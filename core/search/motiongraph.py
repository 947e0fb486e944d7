"""The motion graph (paper §6): clusters of all postures, linked where a motion goes from
one cluster to the next.

Clustering: postures are compared as 12-joint bodies centred on the pelvis and turned to
face +Z (so a posture's heading and place do not matter, and rigs of different skeletons
compare in metres); the distance is the RMS joint distance. Frames are taken in library
order; each joins the nearest existing centre within the threshold (found with a k-d tree
over the centres, never an all-pairs loop) or opens a new cluster. Motions of different
skeletons are clustered apart, because a splice must stay on one skeleton.

Nodes are clusters; an edge a → b exists where some motion has frame t in a and t + 1 in b,
and remembers one such (motion, t) as its witness, so a path is turned back into frames.
The graph is held as CSR arrays (edges sorted by source), built from the stored edge arrays
when the library loads; paths are found by a vectorised breadth-first search over them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sketchmo.core.model.body import JOINT_INDEX

_L = [JOINT_INDEX[n] for n in ("l_knee", "l_elbow")]
_R = [JOINT_INDEX[n] for n in ("r_knee", "r_elbow")]
_PELVIS = JOINT_INDEX["pelvis"]


def canonical_bodies(bodies: np.ndarray) -> np.ndarray:
    """Pelvis-centred bodies turned about +Y so the figure faces +Z.

    The facing is taken from the body itself (left knee and elbow minus right, crossed with
    up), so it works for any rig.

    Parameters
    ----------
    bodies : array, shape (N, 12, 3)

    Returns
    -------
    array, shape (N, 12, 3)
    """
    b = np.asarray(bodies, dtype=np.float64) - np.asarray(bodies)[:, _PELVIS:_PELVIS + 1]
    lateral = b[:, _L].mean(axis=1) - b[:, _R].mean(axis=1)
    # facing = lateral × up, in the ground plane
    fx, fz = -lateral[:, 2], lateral[:, 0]
    ang = np.arctan2(fx, fz)  # heading of the facing direction, 0 = +Z
    c, s = np.cos(-ang), np.sin(-ang)
    x, z = b[..., 0], b[..., 2]
    out = b.copy()
    out[..., 0] = c[:, None] * x + s[:, None] * z
    out[..., 2] = -s[:, None] * x + c[:, None] * z
    return out


class LeaderClustering:
    """Sequential leader clustering fed in pieces: each vector joins the nearest centre
    within ``threshold`` (Euclidean), else becomes a new centre.

    Fed piece by piece (:meth:`add`, in order) so that a library build clusters each
    motion while the scan still parses the next ones; :meth:`finish` gives the labels.
    Vectorised in batches: a batch is first matched against the existing centres with a
    k-d tree; the rest of the batch is clustered among itself by repeatedly taking the
    first unassigned vector as a new centre and assigning everything within the
    threshold, so the Python loop runs per new centre, not per vector. Within a batch a
    vector may thus join a centre opened later in that batch — a small, deliberate
    departure from strict order that keeps every member within the threshold.

    Distances are taken on the vectors turned onto the principal axes of the first
    ``axes_sample`` vectors (the same distances up to rounding): the k-d trees then split
    along the directions postures vary most, which halved the cost of the queries at
    2.3 M frames.
    """

    def __init__(self, threshold: float, batch: int = 4096, axes_sample: int = 20000) -> None:
        self.threshold = float(threshold)
        self.batch = int(batch)
        self.axes_sample = int(axes_sample)
        self._pending: list[np.ndarray] = []    # vectors not yet clustered, in order
        self._n_pending = 0
        self._axes: np.ndarray | None = None
        self._labels: list[np.ndarray] = []     # per batch
        self._centres: list[np.ndarray] = []    # the vectors that opened a cluster
        self._turned: list[np.ndarray] = []     # the same, turned
        self._n_centres = 0
        self._tree = None

    def add(self, vectors: np.ndarray) -> None:
        """Cluster the next vectors (shape (n, D)) after those already added."""
        v = np.asarray(vectors, dtype=np.float64)
        if len(v):
            self._pending.append(v)
            self._n_pending += len(v)
        if self._axes is None and self._n_pending < self.axes_sample:
            return  # the axes wait for enough vectors to measure them on
        self._run(final=False)

    def finish(self) -> tuple[np.ndarray, np.ndarray]:
        """Cluster what is left.

        Returns
        -------
        labels : array of int, shape (N,) — every vector added, in order
        centres : array, shape (C, D)
        """
        self._run(final=True)
        labels = np.concatenate(self._labels) if self._labels else np.zeros(0, np.int64)
        dim = self._centres[0].shape[1] if self._centres else 0
        centres = np.concatenate(self._centres) if self._centres else np.zeros((0, dim))
        return labels, centres

    def _run(self, final: bool) -> None:
        if not self._n_pending:
            return
        data = np.concatenate(self._pending) if len(self._pending) > 1 else self._pending[0]
        if self._axes is None:
            sample = data[:: max(1, len(data) // self.axes_sample)]
            self._axes = np.eye(data.shape[1])
            if len(sample) > 1:
                _, _, self._axes = np.linalg.svd(sample - sample.mean(axis=0),
                                                 full_matrices=False)
        done = len(data) if final else len(data) - len(data) % self.batch
        for lo in range(0, done, self.batch):
            self._batch(data[lo:min(done, lo + self.batch)])
        rest = data[done:]
        self._pending, self._n_pending = ([rest] if len(rest) else []), len(rest)

    def _batch(self, original: np.ndarray) -> None:
        from scipy.spatial import cKDTree  # build time only: queries never import it

        threshold = self.threshold
        chunk = original @ self._axes.T
        lab = np.full(len(chunk), -1, dtype=np.int64)
        if self._tree is not None:
            # Queries of a batch are independent: every core takes a share (same answer).
            d, i = self._tree.query(chunk, k=1, distance_upper_bound=threshold, workers=-1)
            ok = np.isfinite(d)
            lab[ok] = i[ok]
        opened: list[int] = []
        rest = np.flatnonzero(lab < 0)
        # A vector can only be within the threshold of a new centre if its first (widest)
        # coordinate is: that cheap test picks the few whose exact distance is taken
        # (with a hair of slack, so rounding cannot drop one the old loop kept).
        reach = threshold * (1.0 + 1e-9)
        first_coord = chunk[rest, 0]
        while len(rest):
            c = chunk[rest[0]]
            cand = np.flatnonzero(np.abs(first_coord - c[0]) <= reach)
            d = np.linalg.norm(chunk[rest[cand]] - c, axis=1)
            near = cand[d <= threshold]
            lab[rest[near]] = self._n_centres + len(opened)
            opened.append(int(rest[0]))
            keep = np.ones(len(rest), dtype=bool)
            keep[near] = False
            rest, first_coord = rest[keep], first_coord[keep]
        if opened:
            self._centres.append(original[opened])
            self._turned.append(chunk[opened])
            self._n_centres += len(opened)
            # sliding-midpoint splits: built 2x and queried 1.2x faster here, same answers
            self._tree = cKDTree(np.concatenate(self._turned), balanced_tree=False)
        self._labels.append(lab)


def _bfs_path(indptr: np.ndarray, indices: np.ndarray, sources: np.ndarray,
              is_target: np.ndarray) -> tuple[list[int], list[int]] | None:
    """Fewest-edges path from any source to any target, or None; stops at the first
    level that reaches a target (a level-synchronous multi-source BFS over CSR arrays).

    Returns
    -------
    (nodes, edges): the node path and the CSR positions of its edges.
    """
    n = len(indptr) - 1
    parent = np.full(n, -1, dtype=np.int64)
    via = np.full(n, -1, dtype=np.int64)
    seen = np.zeros(n, dtype=bool)
    frontier = np.unique(sources)
    seen[frontier] = True
    while len(frontier):
        hit = frontier[is_target[frontier]]
        if len(hit):
            nodes, edges = [int(hit[0])], []
            while parent[nodes[-1]] >= 0:
                edges.append(int(via[nodes[-1]]))
                nodes.append(int(parent[nodes[-1]]))
            return nodes[::-1], edges[::-1]
        start, count = indptr[frontier], indptr[frontier + 1] - indptr[frontier]
        total = int(count.sum())
        if not total:
            return None
        # Positions of every out-edge of the frontier, frontier node by frontier node.
        first = np.repeat(start - np.cumsum(count) + count, count)
        pos = first + np.arange(total)
        nbr, src = indices[pos], np.repeat(frontier, count)
        fresh = ~seen[nbr]
        nbr, src, pos = nbr[fresh], src[fresh], pos[fresh]
        nbr, keep = np.unique(nbr, return_index=True)  # the first edge to reach each node
        parent[nbr], via[nbr] = src[keep], pos[keep]
        seen[nbr] = True
        frontier = nbr
    return None


@dataclass
class MotionGraph:
    """Arrays of the motion graph (what the cache stores) and its CSR adjacency.

    Attributes
    ----------
    frame_cluster : array of int, shape (total frames,)
        Cluster (node) of every frame, frames in library order.
    edge_src, edge_dst : arrays of int, shape (E,)
    edge_motion, edge_frame, edge_step : arrays of int, shape (E,)
        Witness: motion index and frame t with t in src and t + step in dst.
    frame_offsets : array of int, shape (M + 1,)
    """

    frame_cluster: np.ndarray
    edge_src: np.ndarray
    edge_dst: np.ndarray
    edge_motion: np.ndarray
    edge_frame: np.ndarray
    frame_offsets: np.ndarray
    edge_step: np.ndarray

    def __post_init__(self) -> None:
        # The node count, once (a max over every frame: 1.4 ms at 2.3 M frames a call).
        self._n_nodes = int(self.frame_cluster.max()) + 1 if len(self.frame_cluster) else 0
        # CSR adjacency: edges sorted by source (stable, so equal sources keep their order).
        order = np.argsort(self.edge_src, kind="stable")
        self._edge_of = order
        self._indices = np.asarray(self.edge_dst)[order]
        out_degree = np.bincount(np.asarray(self.edge_src, dtype=np.int64), minlength=self.n_nodes)
        self._indptr = np.concatenate([[0], np.cumsum(out_degree, dtype=np.int64)])

    @property
    def n_nodes(self) -> int:
        return self._n_nodes

    def _witnesses(self, csr_edges: list[int]) -> list[tuple[int, int, int]]:
        """(motion, t, t + step) of each edge (CSR positions) along a path."""
        out = []
        for e in csr_edges:
            w = self._edge_of[e]
            t = int(self.edge_frame[w])
            out.append((int(self.edge_motion[w]), t, t + int(self.edge_step[w])))
        return out

    def connect(self, motion_a: int, a_frames: np.ndarray, motion_b: int, b_frames: np.ndarray
                ) -> tuple[int, list[tuple[int, int, int]], int] | None:
        """A shortest transition from some frame of ``a_frames`` (motion a) to some frame of
        ``b_frames`` (motion b).

        Breadth-first from every node the a-frames are in at once (edges all count one
        transition), stopping at the first b-frame node reached; among that node's frames
        the last is entered (closest to what follows). Returns (leave frame of a, witness transitions, enter frame of b),
        or None when no path exists.
        """
        off = self.frame_offsets
        a_nodes = self.frame_cluster[off[motion_a] + np.asarray(a_frames)]
        b_nodes = self.frame_cluster[off[motion_b] + np.asarray(b_frames)]
        common = np.intersect1d(a_nodes, b_nodes)
        if len(common):  # a frame of a already looks like a frame of b: cut there
            n = common[0]
            return (int(a_frames[np.flatnonzero(a_nodes == n)[0]]), [],
                    int(b_frames[np.flatnonzero(b_nodes == n)[-1]]))
        is_target = np.zeros(self.n_nodes, dtype=bool)
        is_target[b_nodes] = True
        found = _bfs_path(self._indptr, self._indices, a_nodes, is_target)
        if found is None:
            return None
        nodes, edges = found
        i_b = int(np.flatnonzero(b_nodes == nodes[-1])[-1])
        i_a = int(np.flatnonzero(a_nodes == nodes[0])[0])
        return int(a_frames[i_a]), self._witnesses(edges), int(b_frames[i_b])

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {"mg_frame_cluster": self.frame_cluster, "mg_edge_src": self.edge_src,
                "mg_edge_dst": self.edge_dst, "mg_edge_motion": self.edge_motion,
                "mg_edge_frame": self.edge_frame, "mg_edge_step": self.edge_step}

    @classmethod
    def from_arrays(cls, arrays: dict, frame_offsets: np.ndarray) -> "MotionGraph":
        return cls(arrays["mg_frame_cluster"], arrays["mg_edge_src"], arrays["mg_edge_dst"],
                   arrays["mg_edge_motion"], arrays["mg_edge_frame"], frame_offsets,
                   arrays["mg_edge_step"])


class MotionGraphBuilder:
    """Builds the motion graph motion by motion, in library order (:meth:`add_motion`),
    so that the clustering runs while the library is still being scanned; :meth:`finish`
    links the clusters. Motions of different skeletons are clustered apart.

    Parameters
    ----------
    threshold : float
        RMS joint distance, metres.
    """

    def __init__(self, threshold: float) -> None:
        self.threshold = float(threshold)
        self._clusterings: dict[int, LeaderClustering] = {}
        self._motions: list[tuple[int, int, int]] = []   # (skeleton group, frames, step)

    def add_motion(self, body: np.ndarray, skeleton_group: int, frame_step: int = 1) -> None:
        """The next motion: its bodies (shape (F, 12, 3)), its skeleton group (motions with
        the same value share a skeleton topology and may be spliced) and which frames
        are clustered (every ``frame_step``-th; the frames between take the cluster of the
        sampled frame before them)."""
        step = max(1, int(frame_step))
        group = int(skeleton_group)
        sampled = np.asarray(body)[::step]
        if group not in self._clusterings:
            self._clusterings[group] = LeaderClustering(self.threshold)
        self._clusterings[group].add(
            canonical_bodies(sampled).reshape(len(sampled), -1) / np.sqrt(12.0))
        self._motions.append((group, len(body), step))

    def finish(self) -> MotionGraph:
        """The graph of every motion added (frame numbers in the order they were added)."""
        n_motions = len(self._motions)
        groups = np.array([g for g, _n, _s in self._motions], dtype=np.int64)
        frames = np.array([n for _g, n, _s in self._motions], dtype=np.int64)
        steps = np.array([s for _g, _n, s in self._motions], dtype=np.int64)
        frame_offsets = np.concatenate([[0], np.cumsum(frames, dtype=np.int64)])
        if not n_motions or frame_offsets[-1] == 0:
            empty = np.zeros(0, dtype=np.int64)
            return MotionGraph(empty, empty, empty, empty, empty, frame_offsets, empty)
        motion_of_frame = np.repeat(np.arange(n_motions), frames)
        local = np.arange(int(frame_offsets[-1])) - frame_offsets[motion_of_frame]
        sampled = np.flatnonzero(local % steps[motion_of_frame] == 0)
        group_s = groups[motion_of_frame[sampled]]
        lab_s = np.zeros(len(sampled), dtype=np.int64)
        base = 0
        for g in np.unique(group_s):
            lab, centres = self._clusterings[int(g)].finish()
            lab_s[group_s == g] = lab + base
            base += len(centres)
        # Every frame takes the cluster of the sampled frame at or before it (same motion).
        labels = lab_s[np.searchsorted(sampled, np.arange(int(frame_offsets[-1])),
                                       side="right") - 1]
        # Edges: consecutive sampled frames of one motion in different clusters.
        ms = motion_of_frame[sampled]
        same = ms[:-1] == ms[1:]
        src, dst = lab_s[:-1], lab_s[1:]
        keep = same & (src != dst)
        wit = sampled[:-1][keep]
        src, dst = src[keep], dst[keep]
        pair = src * (base + 1) + dst
        _, first = np.unique(pair, return_index=True)
        wm = motion_of_frame[wit[first]]
        wf = wit[first] - frame_offsets[wm]
        return MotionGraph(labels, src[first], dst[first], wm.astype(np.int64),
                           wf.astype(np.int64), frame_offsets, steps[wm].astype(np.int64))


def build_motion_graph(frame_body: np.ndarray, frame_offsets: np.ndarray,
                       skeleton_groups: np.ndarray, threshold: float,
                       frame_steps: np.ndarray | None = None) -> MotionGraph:
    """Cluster every frame and link clusters adjacent in a motion (a
    :class:`MotionGraphBuilder` given every motion at once).

    Parameters
    ----------
    frame_body : array, shape (total frames, 12, 3)
    frame_offsets : array of int, shape (M + 1,)
    skeleton_groups : array of int, shape (M,)
        Motions with the same value share a skeleton topology and may be spliced.
    threshold : float
        RMS joint distance, metres.
    frame_steps : array of int, shape (M,), optional
        Cluster every n-th frame of each motion (e.g. 4 at 120 fps = 30 postures a second);
        the frames between take the cluster of the sampled frame before them. Default 1.
    """
    builder = MotionGraphBuilder(threshold)
    offsets = np.asarray(frame_offsets)
    for m in range(len(offsets) - 1):
        builder.add_motion(frame_body[offsets[m]:offsets[m + 1]], int(skeleton_groups[m]),
                           1 if frame_steps is None else int(frame_steps[m]))
    return builder.finish()
