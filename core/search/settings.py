"""The search stage's tables, each read once: ``[keyposture]``, ``[features]``, ``[index]``
and ``[motion_graph]`` (their defaults and reasons live only in config/default.toml)."""
from __future__ import annotations

from dataclasses import dataclass, field

from sketchmo.core.config import limits


@dataclass(frozen=True)
class KeypostureSettings:
    """``[keyposture]``: eq. 1's clustering threshold, rad² (a sum of squared rotation
    angles over the body-driving joints; above ~100 every motion is one key posture)."""

    threshold: float = field(metadata=limits(1e-4, 100))


@dataclass(frozen=True)
class FeatureSettings:
    """``[features]``: the views the key postures are projected onto, and how many postures
    a second the in-motion search's stored frame features sample."""

    views: int = field(metadata=limits(1, 64))
    search_hz: float = field(metadata=limits(1, 1000))


@dataclass(frozen=True)
class IndexSettings:
    """``[index]``: the posture index's back end and the cache folder."""

    kind: str = field(metadata=limits(choices=("auto", "exact", "matrix", "paper", "brute")))
    matrix_max_rows: int = field(metadata=limits(0, 10**9))
    searches_before_tree: int = field(metadata=limits(0, 10**6))
    tree_eps: float = field(metadata=limits(0, 10))
    #: 1 - |cos| lies in [0, 1].
    paper_tree_threshold: float = field(metadata=limits(0, 1))
    paper_tree_leaf_size: int = field(metadata=limits(1, 10**6))
    cache_dir: str


@dataclass(frozen=True)
class MotionGraphSettings:
    """``[motion_graph]``: the graph's clustering (a build parameter) and the seams
    retrieval makes through it."""

    threshold: float = field(metadata=limits(1e-4, 10))
    sample_hz: float = field(metadata=limits(1, 1000))
    blend_s: float = field(metadata=limits(0, 10))
    blend_speed: float = field(metadata=limits(0.01, 100))
    search_s: float = field(metadata=limits(0, 60))
    transition_merge_frames: int = field(metadata=limits(0, 10**6))
