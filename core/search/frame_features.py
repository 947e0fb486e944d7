"""The in-motion search's features, an index stage: every sampled frame's 3D unit limb
vectors and its all-limbs eq. 5 denominator in every view (see
:mod:`sketchmo.core.search.scoring`), built once with the index, stored in the cache and
memory-mapped from it (no per-query computation, no LRU).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sketchmo.core.search.features import view_bases
from sketchmo.core.search.scoring import limb_units, unit_visibility

#: Frames processed per block while building (bounds the temporary (block, V, 11, 2)).
_BLOCK = 65536


@dataclass
class FrameFeatures:
    """Sampled frames of every motion, motions one after another.

    Attributes
    ----------
    units : array, shape (samples, 11, 3), float32
        3D unit limb vectors of every ``steps[m]``-th frame of each motion m.
    denominator : array, shape (samples, V), float32
        ``Σ_l visibility_l`` in each view (eq. 5's denominator for a sketch with every
        limb drawn).
    offsets : array of int, shape (M + 1,)
        Where each motion's samples start.
    steps : array of int, shape (M,)
        Frame step of each motion's samples (sample i is frame ``i * steps[m]``).
    """

    units: np.ndarray
    denominator: np.ndarray
    offsets: np.ndarray
    steps: np.ndarray

    @property
    def n_views(self) -> int:
        return int(self.denominator.shape[1])

    def of_motion(self, mi: int) -> tuple[np.ndarray, np.ndarray, int]:
        """Units (S, 11, 3), denominators (S, V) and frame step of motion ``mi``."""
        a, b = int(self.offsets[mi]), int(self.offsets[mi + 1])
        return self.units[a:b], self.denominator[a:b], int(self.steps[mi])

    def to_arrays(self) -> dict[str, np.ndarray]:
        return {"ff_units": self.units, "ff_denominator": self.denominator,
                "ff_offsets": self.offsets, "ff_steps": self.steps}

    @classmethod
    def from_arrays(cls, arrays: dict) -> "FrameFeatures":
        return cls(arrays["ff_units"], arrays["ff_denominator"], arrays["ff_offsets"],
                   arrays["ff_steps"])


def frame_steps(fps: np.ndarray, search_hz: float) -> np.ndarray:
    """Every n-th frame so that about ``search_hz`` postures a second are looked at.

    Returns
    -------
    array of int, shape (M,)
    """
    return np.maximum(1, np.round(np.asarray(fps, float) / search_hz)).astype(np.int64)


def build_frame_features(frame_body: np.ndarray, frame_offsets: np.ndarray,
                         steps: np.ndarray, n_views: int) -> FrameFeatures:
    """Sample every motion and compute its limb units and denominators.

    Parameters
    ----------
    frame_body : array, shape (total frames, 12, 3)
    frame_offsets : array of int, shape (M + 1,)
    steps : array of int, shape (M,)
    n_views : int
    """
    frame_offsets = np.asarray(frame_offsets, dtype=np.int64)
    steps = np.asarray(steps, dtype=np.int64)
    counts = -(-np.diff(frame_offsets) // np.maximum(steps, 1))  # ceil: frames 0, s, 2s, ...
    offsets = np.concatenate([[0], np.cumsum(counts, dtype=np.int64)])
    motion = np.repeat(np.arange(len(counts)), counts)
    local = np.arange(offsets[-1]) - offsets[:-1][motion]
    frames = frame_offsets[:-1][motion] + local * steps[motion]
    units = np.empty((len(frames), 11, 3), np.float32)
    denominator = np.empty((len(frames), n_views), np.float32)
    bases = view_bases(n_views)
    for lo in range(0, len(frames), _BLOCK):
        sel = frames[lo:lo + _BLOCK]
        u = limb_units(frame_body[sel])
        units[lo:lo + len(sel)] = u
        denominator[lo:lo + len(sel)] = unit_visibility(u, bases).sum(axis=-1)
    return FrameFeatures(units, denominator, offsets, steps)
