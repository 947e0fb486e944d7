"""Retrieval's settings, read once from the ``[retrieval]``, ``[motion_graph]`` and
``[index]`` tables (their defaults and reasons live only in config/default.toml)."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RetrievalSettings:
    """See config/default.toml for what each value means."""

    candidates: int
    selected: int
    auto_pool: int
    candidate_pool_min: int
    candidate_pool_factor: int
    duplicate_window_s: float
    segment_margin_s: float
    weigh_foreshortening: bool
    mirror_tolerant: bool
    sequence_method: str
    accept_min: float
    accept_margin: float
    dp_accept_slack: float
    peaks_per_motion: int
    peak_separation_s: float
    alternative_exclusion_s: float
    splice_cost: float
    gap_cost_per_s: float
    view_cost_per_rad: float
    rank_splice_penalty: float
    as_drawn_pairing_bonus: float
    reading_score_margin: float
    motion_store_size: int
    index_kind: str
    matrix_max_rows: int
    paper_tree_threshold: float
    tree_eps: float
    graph_search_s: float
    blend_s: float
    blend_speed: float
    transition_merge_frames: int

    @classmethod
    def from_config(cls, cfg: dict) -> "RetrievalSettings":
        r, g, i = cfg["retrieval"], cfg["motion_graph"], cfg["index"]
        return cls(
            candidates=int(r["candidates"]), selected=int(r["selected"]),
            auto_pool=int(r["auto_pool"]), candidate_pool_min=int(r["candidate_pool_min"]),
            candidate_pool_factor=int(r["candidate_pool_factor"]),
            duplicate_window_s=float(r["duplicate_window_s"]),
            segment_margin_s=float(r["segment_margin_s"]),
            weigh_foreshortening=bool(r["weigh_foreshortening"]),
            mirror_tolerant=bool(r["mirror_tolerant"]),
            sequence_method=str(r["sequence_method"]), accept_min=float(r["accept_min"]),
            accept_margin=float(r["accept_margin"]), dp_accept_slack=float(r["dp_accept_slack"]),
            peaks_per_motion=int(r["peaks_per_motion"]),
            peak_separation_s=float(r["peak_separation_s"]),
            alternative_exclusion_s=float(r["alternative_exclusion_s"]),
            splice_cost=float(r["splice_cost"]), gap_cost_per_s=float(r["gap_cost_per_s"]),
            view_cost_per_rad=float(r["view_cost_per_rad"]),
            rank_splice_penalty=float(r["rank_splice_penalty"]),
            as_drawn_pairing_bonus=float(r["as_drawn_pairing_bonus"]),
            reading_score_margin=float(r["reading_score_margin"]),
            motion_store_size=int(r["motion_store_size"]),
            index_kind=str(i["kind"]), matrix_max_rows=int(i["matrix_max_rows"]),
            paper_tree_threshold=float(i["paper_tree_threshold"]),
            tree_eps=float(i["tree_eps"]),
            graph_search_s=float(g["search_s"]), blend_s=float(g["blend_s"]),
            blend_speed=float(g["blend_speed"]),
            transition_merge_frames=int(g["transition_merge_frames"]))

    def accept(self, best_global: float) -> float:
        """A later sketch is found in a motion where a frame scores at least this."""
        return max(self.accept_min, best_global - self.accept_margin)
