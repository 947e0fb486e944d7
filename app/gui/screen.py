"""What the run loop and the panels tell each other about the screen: the canvas's
placement, the input device, the layout report, and the GL objects panels draw with."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # OpenGL is imported once the window is up
    from sketchmo.app.gui.render import SkeletonRenderer, ThumbnailCache
    from sketchmo.app.gui.result import Viewport3D


@dataclass
class CanvasView:
    """Where the canvas is on screen this frame (logical px <-> screen px)."""

    origin: tuple[float, float]
    scale: float
    size: tuple[float, float]

    def to_screen(self, xy: np.ndarray) -> np.ndarray:
        """Canvas pixels (..., 2) to screen pixels (..., 2)."""
        return np.asarray(self.origin, float) + np.asarray(xy, float) * self.scale

    def to_canvas(self, x: float, y: float) -> tuple[float, float]:
        return ((x - self.origin[0]) / self.scale, (y - self.origin[1]) / self.scale)

    @property
    def rect(self) -> tuple[float, float, float, float]:
        x0, y0 = self.origin
        return (x0, y0, x0 + self.size[0] * self.scale, y0 + self.size[1] * self.scale)


@dataclass
class Screen:
    """What the run loop tells the panels (input device, replay progress, the canvas's
    placement and press state) and what they report back: ``layout``, where each part was
    drawn and with what (rectangles, inks, the messages shown), written into the
    screenshot's sidecar for tests. It is the one thing panels write, and the app never
    reads it back to decide anything."""

    device_name: str = "mouse"
    device_message: str | None = None
    tablet_hover: tuple[float, float] | None = None
    replay_progress: tuple[int, int] | None = None  # (fed, total) while replaying
    canvas: CanvasView | None = None
    canvas_active: bool = False
    #: JSON values only (it is written to the sidecar as it is).
    layout: dict[str, Any] = field(default_factory=dict)


@dataclass
class Graphics:
    """The GL objects the panels draw with (None until the window is up, or if 3D
    rendering is unavailable)."""

    renderer: SkeletonRenderer | None = None
    thumbnails: ThumbnailCache | None = None
    viewport: Viewport3D | None = None
