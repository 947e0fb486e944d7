"""The ``[tablet]`` settings, read once by the shared settings reader
(:func:`sketchmo.core.config.read_settings`); config/default.toml says what each one means
and holds every default."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping

from sketchmo.core.config import limits, read_settings

#: ``[tablet] backend`` values.
BACKEND_CHOICES = ("auto", "hidraw", "hid")


@dataclass(frozen=True)
class TabletSettings:
    """The ``[tablet]`` table, typed and bounded.

    ``device`` is checked where it is used
    (:func:`~sketchmo.app.tablet.discovery.parse_device_setting`: ``""``, ``"mouse"`` or
    ``"VID:PID"``).
    """

    device: str
    #: Beyond these the pressure curve is a step.
    pressure_gamma: float = field(metadata=limits(1e-3, 1e3))
    quirks: str
    backend: str = field(metadata=limits(choices=BACKEND_CHOICES))
    #: An hour at most: longer is "never" in a kiosk.
    rescan_interval_s: float = field(metadata=limits(0, 3600))
    mouse_pressure: float = field(metadata=limits(0, 1))
    #: 0 would spin; a second would make closing slow.
    read_timeout_ms: int = field(metadata=limits(1, 1000))


def tablet_settings(cfg: Mapping[str, Any]) -> tuple[TabletSettings, list[str]]:
    """The ``[tablet]`` settings of ``cfg`` and one note per bad value (replaced by the
    shipped default)."""
    return read_settings(TabletSettings, cfg, "tablet")
