"""From pen samples to the app's stroke events: the pressure curve, the tablet -> canvas
mapping, and the stroke builder.

Stroke events are ``{"type": "down"|"move"|"up", "t": s, "x": px, "y": px, "p": 0..1}``
(canvas pixels, origin top-left, y down).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Iterable

from sketchmo.app.tablet.errors import PenError
from sketchmo.app.tablet.samples import PenSample

__all__ = ["pressure_curve", "CanvasMapping", "StrokeBuilder", "samples_to_strokes"]


def pressure_curve(p: float, gamma: float) -> float:
    """The configured pressure curve ``p ** gamma`` on [0, 1] (gamma < 1 = softer pen)."""
    p = 0.0 if p < 0.0 else 1.0 if p > 1.0 else p
    return p ** gamma


@dataclass(frozen=True, slots=True)
class CanvasMapping:
    """Tablet area -> canvas, keeping the aspect ratio.

    The largest centred part of the tablet that has the canvas's aspect ratio maps onto
    the whole canvas (every canvas pixel reachable, no stretching); the strips outside it
    clamp to the canvas edges.

    Attributes
    ----------
    width, height : float
        Canvas size in pixels.
    u0, v0, du, dv : float
        The used part of the tablet, in normalised tablet coordinates.
    """

    width: float
    height: float
    u0: float
    v0: float
    du: float
    dv: float

    @classmethod
    def keep_aspect(cls, tablet_aspect: float, width: float, height: float) -> "CanvasMapping":
        """Mapping for a tablet of ``tablet_aspect`` (width / height of its active area)
        onto a ``width`` x ``height`` px canvas.

        Raises
        ------
        PenError
            Non-positive sizes or aspect.
        """
        if not (width > 0 and height > 0):
            raise PenError(f"canvas size must be positive, got {width} x {height}")
        if not (tablet_aspect > 0 and math.isfinite(tablet_aspect)):
            raise PenError(f"tablet aspect ratio must be positive, got {tablet_aspect}")
        canvas_aspect = width / height
        if tablet_aspect >= canvas_aspect:  # tablet wider: use its full height
            du = canvas_aspect / tablet_aspect
            return cls(float(width), float(height), (1.0 - du) / 2.0, 0.0, du, 1.0)
        dv = tablet_aspect / canvas_aspect
        return cls(float(width), float(height), 0.0, (1.0 - dv) / 2.0, 1.0, dv)

    def to_canvas(self, x: float, y: float) -> tuple[float, float]:
        """Normalised tablet (x, y) -> canvas pixels (clamped to [0, width] x [0, height])."""
        u = (x - self.u0) / self.du
        v = (y - self.v0) / self.dv
        u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
        v = 0.0 if v < 0.0 else 1.0 if v > 1.0 else v
        return (u * self.width, v * self.height)


class StrokeBuilder:
    """Turns pen samples into stroke events.

    A stroke starts ("down") on the first report with the tip down while in range,
    continues ("move") while the tip stays down, and ends ("up") on the first report with
    the tip up — a real sample, at that report's position with p = 0. When the pen leaves
    range or the device goes away with the tip down, :meth:`finish` ends the stroke with
    an "up" repeating its last point (same t, position and pressure), so nothing is
    invented. The tip bit decides, never pressure > 0 (old Wacoms report pressure while
    hovering).

    Parameters
    ----------
    mapping : CanvasMapping
    gamma : float
        Pressure curve exponent (> 0).
    """

    def __init__(self, mapping: CanvasMapping, gamma: float = 1.0) -> None:
        if not (gamma > 0 and math.isfinite(gamma)):
            raise PenError(f"pressure_gamma must be a positive number, got {gamma}")
        self.mapping = mapping
        self.gamma = float(gamma)
        self.active = False
        #: Last hover position in canvas px (None when out of range), for a cursor.
        self.hover: tuple[float, float] | None = None
        self._last: dict[str, Any] | None = None  # the open stroke's last event

    def feed(self, s: PenSample) -> list[dict[str, Any]]:
        """Events caused by one sample (none or one)."""
        if not s.in_range:
            self.hover = None
            return self.finish()
        x, y = self.mapping.to_canvas(s.x, s.y)
        self.hover = (x, y)
        if s.tip:
            ev = {"type": "move" if self.active else "down", "t": s.t, "x": x, "y": y,
                  "p": pressure_curve(s.pressure, self.gamma)}
            self.active = True
            self._last = ev
            return [ev]
        if self.active:
            self.active = False
            self._last = None
            return [{"type": "up", "t": s.t, "x": x, "y": y, "p": 0.0}]
        return []

    def finish(self) -> list[dict[str, Any]]:
        """End an open stroke at its last point (pen left range, tablet unplugged)."""
        last, self._last = self._last, None
        was_active, self.active = self.active, False
        if not was_active or last is None:
            return []
        return [{**last, "type": "up"}]


def samples_to_strokes(samples: Iterable[PenSample], mapping: CanvasMapping,
                       gamma: float = 1.0) -> list[list[dict[str, Any]]]:
    """Group the events of a sample stream into strokes (each ``[down, move…, up]``)."""
    builder = StrokeBuilder(mapping, gamma)
    strokes: list[list[dict[str, Any]]] = []
    for s in samples:
        for ev in builder.feed(s):
            if ev["type"] == "down":
                strokes.append([])
            strokes[-1].append(ev)
    for ev in builder.finish():
        strokes[-1].append(ev)
    return strokes
