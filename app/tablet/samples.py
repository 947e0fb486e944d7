"""Decoded pen reports: :class:`PenSample`, the :class:`DecodeStats` every decoder keeps,
and the :class:`PenDecoder` interface (see :mod:`sketchmo.app.tablet.decoders`).

Conventions: normalised x, y are in [0, 1] with (0, 0) the tablet's top-left (HID X grows
right, Y grows towards the user); pressure in [0, 1]; tilt in the device's raw logical
units (degrees on every tablet seen). Byte offsets count from byte 0 = report ID.
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Protocol

from sketchmo.app.tablet.descriptor import ReportDescriptor

__all__ = ["PenSample", "DecodeStats", "PenDecoder", "normalise", "aspect_ratio",
           "declared_input_ids", "SKIP_UNKNOWN_ID"]

#: The skip reason whose report IDs :class:`DecodeStats` also counts.
SKIP_UNKNOWN_ID = "unknown report id"


@dataclass(slots=True)
class PenSample:
    """One decoded pen report.

    Attributes
    ----------
    t : float
        Seconds (the report's time: recording time, or monotonic clock when live).
    x, y : float
        Position in [0, 1] of the tablet's logical range, (0, 0) = top-left. Only
        meaningful when ``in_range`` (out-of-range reports carry stale or edge values).
    pressure : float
        Tip pressure in [0, 1] (linear, before the pressure curve).
    tip, in_range, barrel, barrel2, eraser : bool
        Tip touching; pen close enough to be tracked; lower/upper side button; eraser end
        in use (Eraser or Invert).
    tilt_x, tilt_y : int
        Raw tilt (degrees on all known tablets; 0 when the report has none).
    x_raw, y_raw, pressure_raw : int
        The logical values as read.
    """

    t: float
    x: float
    y: float
    pressure: float
    tip: bool
    in_range: bool
    barrel: bool
    barrel2: bool
    eraser: bool
    tilt_x: int = 0
    tilt_y: int = 0
    x_raw: int = 0
    y_raw: int = 0
    pressure_raw: int = 0

    def as_dict(self, full: bool = False) -> dict[str, Any]:
        """The CLI's JSON Lines record (``full`` adds barrel2, tilt and raw values)."""
        d: dict[str, Any] = {"t": self.t, "x": self.x, "y": self.y, "pressure": self.pressure,
                             "tip": self.tip, "in_range": self.in_range,
                             "barrel": self.barrel, "eraser": self.eraser}
        if full:
            d.update(barrel2=self.barrel2, tilt_x=self.tilt_x, tilt_y=self.tilt_y,
                     x_raw=self.x_raw, y_raw=self.y_raw, pressure_raw=self.pressure_raw)
        return d


@dataclass(slots=True)
class DecodeStats:
    """What a decoder did with the reports it was given.

    Attributes
    ----------
    decoded : int
        Reports that produced a :class:`PenSample`.
    skipped : Counter
        reason -> count, reasons being ``"unknown report id"``, ``"short report"``,
        ``"not a pen report"`` (declared, e.g. pad or mouse), ``"pad report"`` (vendor
        pad/ring), ``"other tool"`` (puck), ``"empty report"``.
    unknown_ids : Counter
        report ID -> count, for the "unknown report id" skips.
    """

    decoded: int = 0
    skipped: Counter = field(default_factory=Counter)
    unknown_ids: Counter = field(default_factory=Counter)

    @property
    def total(self) -> int:
        return self.decoded + sum(self.skipped.values())

    def skip(self, reason: str, report: bytes | None = None) -> None:
        self.skipped[reason] += 1
        if reason == SKIP_UNKNOWN_ID and report:
            self.unknown_ids[report[0]] += 1

    def summary(self) -> str:
        """One line, e.g. ``"2596 pen reports decoded; skipped 1 (unknown report id 0x78: 1)"``."""
        parts = []
        for reason, n in sorted(self.skipped.items()):
            if reason == SKIP_UNKNOWN_ID:
                ids = ", ".join(f"0x{i:02x}: {c}" for i, c in sorted(self.unknown_ids.items()))
                parts.append(f"{reason} {ids}")
            else:
                parts.append(f"{reason}: {n}")
        skipped = sum(self.skipped.values())
        tail = f"; skipped {skipped} ({'; '.join(parts)})" if skipped else "; skipped 0"
        return f"{self.decoded} pen reports decoded{tail}"


class PenDecoder(Protocol):
    """What every decoder offers.

    Attributes
    ----------
    name : str
        What decodes (``"descriptor"``, ``"wacom_graphire"``, ``"huion_v2_full"``).
    x_max, y_max, pressure_max : int
        The tablet's logical maxima.
    area_mm : tuple of float or None
        Active area (width, height) in mm when known.
    stats : DecodeStats
    """

    name: str
    x_max: int
    y_max: int
    pressure_max: int
    area_mm: tuple[float, float] | None
    stats: DecodeStats

    @property
    def aspect(self) -> float:
        """Width / height of the active area (mm when known, else the logical maxima)."""

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        """Decode one report; None (and a counted reason in ``stats``) when it is not a
        usable pen report. Never raises on any bytes."""

    def describe(self) -> dict[str, Any]:
        """JSON-able summary (for ``sketchmo tablet describe``)."""


def normalise(raw: int, lo: int, hi: int) -> float:
    """``raw`` mapped from [lo, hi] to [0, 1], clamped (0 for an empty range)."""
    if hi <= lo:
        return 0.0
    v = (raw - lo) / (hi - lo)
    return 0.0 if v < 0.0 else 1.0 if v > 1.0 else v


def aspect_ratio(area_mm: tuple[float, float] | None, x_max: int, y_max: int) -> float:
    """Width / height of the active area: from mm when known, else from the logical maxima."""
    if area_mm and area_mm[0] > 0 and area_mm[1] > 0:
        return area_mm[0] / area_mm[1]
    return x_max / y_max if x_max > 0 and y_max > 0 else 1.0


def declared_input_ids(descriptor: ReportDescriptor | None) -> frozenset[int]:
    """Input report IDs a descriptor declares (to tell "not a pen report" from "unknown")."""
    if descriptor is None:
        return frozenset()
    return frozenset(rid for (kind, rid) in descriptor.reports if kind == "input")
