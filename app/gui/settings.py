"""The ``[gui]`` settings, read once by the shared settings reader
(:func:`sketchmo.core.config.read_settings`); config/default.toml says what each one means
and holds every default."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from sketchmo.core.config import limits, read_settings

#: A count, a size or a time: anything from zero up.
_NOT_NEGATIVE = limits(0)


@dataclass(frozen=True)
class GuiSettings:
    """The ``[gui]`` table, typed and bounded."""

    width: int = field(metadata=_NOT_NEGATIVE)
    height: int = field(metadata=_NOT_NEGATIVE)
    canvas_size: tuple[float, float] = field(metadata=limits(16, 8192))
    idle_timeout_s: float = field(metadata=_NOT_NEGATIVE)
    sessions_dir: str
    export_dir: str
    export_name: str
    thumbnail_px: int = field(metadata=_NOT_NEGATIVE)
    candidates: int = field(metadata=_NOT_NEGATIVE)
    msaa_samples: int = field(metadata=_NOT_NEGATIVE)
    window_msaa_samples: int = field(metadata=_NOT_NEGATIVE)
    font_scale: float = field(metadata=_NOT_NEGATIVE)
    kiosk_font_scale: float = field(metadata=_NOT_NEGATIVE)
    replay_events_per_frame: int = field(metadata=_NOT_NEGATIVE)
    banner_info_s: float = field(metadata=_NOT_NEGATIVE)
    banner_warning_s: float = field(metadata=_NOT_NEGATIVE)
    banner_kiosk_error_s: float = field(metadata=_NOT_NEGATIVE)
    banner_lines: int = field(metadata=_NOT_NEGATIVE)
    strip_under_min_canvas_px: float = field(metadata=_NOT_NEGATIVE)
    min_tile_px: float = field(metadata=_NOT_NEGATIVE)
    min_view_px: float = field(metadata=_NOT_NEGATIVE)


def gui_settings(cfg: Mapping[str, Any]) -> tuple[GuiSettings, list[str]]:
    """The ``[gui]`` settings of ``cfg`` and one note per bad value (replaced by the
    shipped default)."""
    return read_settings(GuiSettings, cfg, "gui")
