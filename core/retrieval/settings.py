"""The ``[retrieval]`` table, read once (its defaults and reasons live only in
config/default.toml). The index's and the motion graph's tables are the search stage's
(:mod:`sketchmo.core.search.settings`); retrieval takes them from the opened library."""
from __future__ import annotations

from dataclasses import dataclass, field

from sketchmo.core.config import limits


@dataclass(frozen=True)
class RetrievalSettings:
    """See config/default.toml for what each value means. Scores are eq. 5's mean cosine,
    in [-1, 1]."""

    candidates: int = field(metadata=limits(1, 1000))
    selected: int = field(metadata=limits(1, 1000))
    auto_pool: int = field(metadata=limits(1, 10000))
    candidate_pool_min: int = field(metadata=limits(1, 100000))
    candidate_pool_factor: int = field(metadata=limits(1, 100))
    duplicate_window_s: float = field(metadata=limits(0, 60))
    segment_margin_s: float = field(metadata=limits(0, 60))
    weigh_foreshortening: bool
    mirror_tolerant: bool
    sequence_method: str = field(metadata=limits(choices=("dp", "greedy")))
    accept_min: float = field(metadata=limits(-1, 1))
    accept_margin: float = field(metadata=limits(0, 2))
    dp_accept_slack: float = field(metadata=limits(0, 2))
    peaks_per_motion: int = field(metadata=limits(1, 1000))
    peak_separation_s: float = field(metadata=limits(0, 60))
    alternative_exclusion_s: float = field(metadata=limits(0, 3600))
    splice_cost: float = field(metadata=limits(0, 100))
    gap_cost_per_s: float = field(metadata=limits(0, 100))
    view_cost_per_rad: float = field(metadata=limits(0, 100))
    rank_splice_penalty: float = field(metadata=limits(0, 10))
    as_drawn_pairing_bonus: float = field(metadata=limits(0, 1))
    reading_score_margin: float = field(metadata=limits(0, 2))
    motion_store_size: int = field(metadata=limits(1, 10000))
    blas_threads: int = field(metadata=limits(0, 1024))

    def accept(self, best_global: float) -> float:
        """A later sketch is found in a motion where a frame scores at least this."""
        return max(self.accept_min, best_global - self.accept_margin)
