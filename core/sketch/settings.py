"""The labeller's settings: the ``[sketch]`` table of config/default.toml, read once.

What each value means, and why it has its value, is said in config/default.toml (the
defaults live only there); here are their types and the ranges they may take.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any, Mapping

from sketchmo.core.config import default_config, limits, read_settings

__all__ = ["SketchSettings", "default_sketch_settings", "sketch_settings"]

#: Costs are sums of squared distances and -log p terms of a few units each.
_COST = limits(0.0, 1000.0)
_FRACTION = limits(0.0, 1.0)
_DEGREES = limits(0.0, 180.0)
#: A stroke's turning summed along it: up to a hundred times round.
_TURNING = limits(0.0, 36000.0)


@dataclass(frozen=True)
class SketchSettings:
    """The ``[sketch]`` settings; see config/default.toml for what each one means.

    Build with :func:`sketch_settings` (from a whole configuration) or
    :func:`default_sketch_settings` (the shipped values).
    """

    # -- cleaning a stroke (clean.py) --
    resample_px: float = field(metadata=limits(0.1, 100.0))
    smoothing_passes: int = field(metadata=limits(0, 100))
    min_sample_gap_px: float = field(metadata=limits(0.0, 100.0))
    min_stroke_fraction: float = field(metadata=_FRACTION)
    scribble_path: float = field(metadata=limits(1.0, 100.0))
    scribble_turn_deg: float = field(metadata=_TURNING)
    scribble_back_deg: float = field(metadata=_TURNING)
    scribble_loop_deg: float = field(metadata=_TURNING)
    scribble_smooth: float = field(metadata=_FRACTION)
    scribble_vee_path: float = field(metadata=limits(1.0, 100.0))
    tremor_smooth_fraction: float = field(metadata=_FRACTION)
    tremor_smooth_extent: float = field(metadata=_FRACTION)
    tremor_path_ratio: float = field(metadata=limits(1.0, 100.0))
    tremor_line_path: float = field(metadata=limits(1.0, 100.0))
    tremor_line_stretch: float = field(metadata=_FRACTION)
    tremor_line_straightness: float = field(metadata=_FRACTION)
    few_lines_tolerance: float = field(metadata=_FRACTION)
    few_lines_max: int = field(metadata=limits(3, 100))
    few_lines_min_piece: float = field(metadata=_FRACTION)
    few_lines_min_extent: float = field(metadata=_FRACTION)
    touching_lines_max: int = field(metadata=limits(1, 100))
    touching_lines_min_extent: float = field(metadata=_FRACTION)
    touched_min_extent: float = field(metadata=_FRACTION)
    eight_loop_area: float = field(metadata=_FRACTION)
    # -- elbows and knees (corners.py) --
    corner_method: str = field(metadata=limits(choices=("shortstraw", "polyline")))
    straw_window: int = field(metadata=limits(1, 50))
    straw_ratio: float = field(metadata=limits(0.01, 1.0))
    min_corner_deg: float = field(metadata=_DEGREES)
    corner_root_gap: float = field(metadata=_FRACTION)
    merged_root_gap: float = field(metadata=_FRACTION)
    corner_end_gap: float = field(metadata=_FRACTION)
    slight_root_gap: float = field(metadata=_FRACTION)
    slight_root_bend_deg: float = field(metadata=_DEGREES)
    foot_length: float = field(metadata=_FRACTION)
    foot_turn_deg: float = field(metadata=_DEGREES)
    foot_level_deg: float = field(metadata=_DEGREES)
    corner_at: str = field(metadata=limits(choices=("lines", "curve")))
    fillet_tolerance_sd: float = field(metadata=limits(0.0, 100.0))
    fillet_min_tolerance_px: float = field(metadata=limits(0.0, 100.0))
    fillet_max_shift: float = field(metadata=limits(0.0, 10.0))
    fillet_max_wobble: float = field(metadata=_FRACTION)
    fillet_slack: float = field(metadata=limits(0.0, 10.0))
    # -- joints on the trunk (figure.py) --
    spine_fraction: float = field(metadata=_FRACTION)
    neck_fraction: float = field(metadata=_FRACTION)
    skipped_apex_gap: float = field(metadata=_FRACTION)
    upper_torso: float = field(metadata=_FRACTION)
    arm_starts_apart: float = field(metadata=_FRACTION)
    arm_line_margin: float = field(metadata=limits(0.0, 10.0))
    neck_at_top: float = field(metadata=_FRACTION)
    neck_at_pelvis: float = field(metadata=_FRACTION)
    attach_tolerance: float = field(metadata=limits(0.0, 10.0))
    orient_reverse_limb_cost: float = field(metadata=limits(0.0, 10.0))
    orient_reverse_torso_cost: float = field(metadata=limits(0.0, 10.0))
    # -- reading the figure (pieces.py, scoring.py, reading.py) --
    touch_fraction: float = field(metadata=_FRACTION)
    near_factor: float = field(metadata=limits(0.0, 10.0))
    min_piece_fraction: float = field(metadata=_FRACTION)
    cusp_deg: float = field(metadata=_DEGREES)
    cusp_chord_fraction: float = field(metadata=_FRACTION)
    touch_bend_deg: float = field(metadata=_DEGREES)
    loop_closure: float = field(metadata=_FRACTION)
    loop_radius_spread: float = field(metadata=_FRACTION)
    nested_head_ratio: float = field(metadata=_FRACTION)
    return_turn_deg: float = field(metadata=_DEGREES)
    return_off_figure: float = field(metadata=limits(0.0, 10.0))
    max_run: int = field(metadata=limits(1, 20))
    figure_eight_dip: float = field(metadata=_FRACTION)
    away_gap: float = field(metadata=_FRACTION)
    away_extent: float = field(metadata=_FRACTION)
    # -- scenery (scenery.py, messages.py) --
    scenery_straight: float = field(metadata=_FRACTION)
    scenery_level: float = field(metadata=limits(0.0, 10.0))
    scenery_closed: float = field(metadata=_FRACTION)
    scenery_thin: float = field(metadata=limits(0.0, 10.0))
    scenery_perimeter: float = field(metadata=_FRACTION)
    scenery_min_length: float = field(metadata=limits(0.0, 10.0))
    scenery_low: float = field(metadata=_FRACTION)
    ground_line_low: float = field(metadata=_FRACTION)
    # -- scoring and searching readings (trunks.py, scoring.py, reading.py) --
    attach_sd: float = field(metadata=limits(0.001, 10.0))
    merged_attach_sd: float = field(metadata=limits(0.001, 10.0))
    skipped_apex_travel: float = field(metadata=limits(0.0, 10.0))
    skipped_apex_middle: float = field(metadata=limits(0.0, 0.5))
    skipped_apex_share_deg: float = field(metadata=limits(0.0, 180.0))
    prior_cost_cap: float = field(metadata=_COST)
    length_prior_cap: float = field(metadata=_COST)
    fold_cost_cap: float = field(metadata=_COST)
    head_loop_spread: float = field(metadata=_FRACTION)
    reverse_limb_cost: float = field(metadata=_COST)
    return_cost: float = field(metadata=_COST)
    cut_arm_cost: float = field(metadata=_COST)
    missing_part_cost: float = field(metadata=_COST)
    ignore_piece_cost: float = field(metadata=_COST)
    ignore_length_cost: float = field(metadata=_COST)
    join_cost: float = field(metadata=_COST)
    join_min_cos: float = field(metadata=limits(-1.0, 1.0))
    corner_trunk_cost: float = field(metadata=_COST)
    min_trunk_fraction: float = field(metadata=_FRACTION)
    # Never negative: the search's lower bounds leave the overlap cost out.
    overlap_cost: float = field(metadata=_COST)
    rule_margin: float = field(metadata=_COST)
    rule_sure_cost: float = field(metadata=_COST)
    capped_rule_margin: float = field(metadata=_COST)
    misfit_rule_margin: float = field(metadata=_COST)
    rule_misfit_cost: float = field(metadata=_COST)
    top_limbs: int = field(metadata=limits(1, 100))
    top_pairs: int = field(metadata=limits(1, 1000))
    sides_from_stroke_order: bool


def sketch_settings(cfg: Mapping[str, Any]) -> tuple[SketchSettings, list[str]]:
    """The ``[sketch]`` table of a whole configuration (as
    :func:`sketchmo.core.config.load_config` returns it).

    Returns
    -------
    settings : SketchSettings
    notes : list of str
        One line per value that was not valid and was replaced by the shipped default.
    """
    return read_settings(SketchSettings, cfg, "sketch")


@functools.lru_cache(maxsize=1)
def default_sketch_settings() -> SketchSettings:
    """The shipped ``[sketch]`` settings."""
    return sketch_settings(default_config())[0]
