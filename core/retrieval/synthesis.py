"""From a sequence result to one playable motion: motion-graph transitions between its
segments, and the spliced clip."""
from __future__ import annotations

import warnings
from collections import OrderedDict

import numpy as np

from sketchmo.core.build.pipeline import LoadedLibrary
from sketchmo.core.library.scan import load_motion
from sketchmo.core.model.motion import Motion
from sketchmo.core.model.rigs import load_profiles
from sketchmo.core.retrieval.results import SequenceResult
from sketchmo.core.retrieval.splice import Piece, splice
from sketchmo.core.search.settings import MotionGraphSettings


class MotionStore:
    """Full motions from the cache folder (or parsed again from their files, with the
    ``[library]`` settings the library was opened with) on demand; the ``capacity`` most
    recently used are kept."""

    def __init__(self, opened: LoadedLibrary, capacity: int):
        self.opened = opened
        self.capacity = capacity
        self._cache: OrderedDict[str, Motion] = OrderedDict()
        self._profiles = None

    def get(self, motion_id: str) -> Motion:
        if motion_id in self._cache:
            self._cache.move_to_end(motion_id)
            return self._cache[motion_id]
        info = self.opened.index.motions[self.opened.index.motion_index[motion_id]]
        m = self.opened.cached_motion(motion_id)
        if m is None:
            library = self.opened.settings.library
            if self._profiles is None:
                self._profiles = load_profiles(library.rig_profiles or None)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                m = load_motion(info.source, self._profiles, library.amc_default_fps)
            m.id = info.id
            m.description = info.description
        self._cache[motion_id] = m
        if len(self._cache) > self.capacity:
            self._cache.popitem(last=False)
        return m


def connect(opened: LoadedLibrary, graph: MotionGraphSettings, result: SequenceResult) -> None:
    """Find a motion-graph transition between consecutive segments.

    The seam may leave segment a anywhere in the ``search_s`` after its last sketch and
    enter segment b anywhere in the ``search_s`` before its first, so the segments are
    trimmed to where the transition goes. Where the graph has no path, the seam is a
    direct blend (said in the result's warnings).
    """
    idx = opened.index
    result.transitions = []
    window = graph.search_s
    for a, b in zip(result.segments, result.segments[1:]):
        ma, mb = idx.motion_index[a.motion], idx.motion_index[b.motion]
        ia, ib = idx.motions[ma], idx.motions[mb]
        last_a, first_b = a.frames[-1], b.frames[0]
        a_frames = np.arange(last_a, min(ia.n_frames, last_a + int(window * ia.fps) + 1))
        b_frames = np.arange(max(0, first_b - int(window * ib.fps)), first_b + 1)
        found = opened.graph.connect(ma, a_frames, mb, b_frames)
        if found is None:
            result.warnings.append(
                f"no motion-graph path from {a.motion} to {b.motion}: joined by a direct blend")
            result.transitions.append([])
            continue
        leave, via, enter = found
        a.end, b.start = leave, enter
        runs: list[list] = []
        for m, t0, t1 in via:
            mid = idx.motions[m].id
            # Witness edges a few frames apart in one motion play as one run.
            if (runs and runs[-1][0] == mid and t0 >= runs[-1][1]
                    and t0 - runs[-1][2] <= graph.transition_merge_frames):
                runs[-1][2] = t1
            else:
                runs.append([mid, t0, t1])
        result.transitions.append([tuple(r) for r in runs])


def _pieces(store: MotionStore, result: SequenceResult) -> list[Piece]:
    pieces: list[Piece] = []
    for n, seg in enumerate(result.segments):
        if n and result.transitions and n - 1 < len(result.transitions):
            for mid, t0, t1 in result.transitions[n - 1]:
                pieces.append(Piece(store.get(mid), t0, t1))
        pieces.append(Piece(store.get(seg.motion), seg.start, seg.end))
    if len({tuple(p.motion.skeleton.names) for p in pieces}) > 1:
        # Cannot splice across skeletons: play the first segment only.
        seg = result.segments[0]
        pieces = [Piece(store.get(seg.motion), seg.start, seg.end)]
    return pieces


def synthesize(opened: LoadedLibrary, graph: MotionGraphSettings, store: MotionStore,
               result: SequenceResult) -> tuple[Motion, list[int]]:
    """The result as one motion: a single segment's frames, or segments and motion-graph
    transitions spliced. Returns the motion and the output frames where each sketch
    matched."""
    if len(result.segments) > 1 and len(result.transitions) != len(result.segments) - 1:
        connect(opened, graph, result)
    pieces = _pieces(store, result)
    motion, seams = splice(pieces, graph.blend_s, motion_id="result",
                           blend_speed=graph.blend_speed)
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
