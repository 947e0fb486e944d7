"""Colours and sizes the panels share (one place to tune contrast and touch targets)."""
from __future__ import annotations

from imgui_bundle import imgui

from sketchmo.app.gui.render import LEFT_RGB, RIGHT_RGB, TRUNK_RGB

#: Canvas paper and ink.
PAPER = (0.97, 0.96, 0.93, 1.0)
PAPER_EDGE = (0.55, 0.55, 0.55, 1.0)
GHOST = (0.78, 0.78, 0.78, 1.0)
TORSO_INK = (0.16, 0.16, 0.18, 1.0)
#: One colour per stroke of the drawing rule (torso, right arm, left arm, right leg,
#: left leg): the figure's right warm, its left cool, as on the 3D skeletons.
STROKE_INK = (
    TORSO_INK,
    (*(c * 0.95 for c in RIGHT_RGB), 1.0),
    (*(c * 0.9 for c in LEFT_RGB), 1.0),
    (*(c * 0.75 for c in RIGHT_RGB), 1.0),
    (*(c * 0.7 for c in LEFT_RGB), 1.0),
)
EXTRA_INK = (0.55, 0.1, 0.55, 1.0)  # strokes past the fifth
JOINT = (0.1, 0.65, 0.25, 1.0)
ACCENT = (1.0, 0.78, 0.2, 1.0)  # selection / highlight
TEXT_DIM = (0.68, 0.70, 0.74, 1.0)
ERROR_BG = (0.62, 0.12, 0.12, 1.0)
WARNING_BG = (0.55, 0.38, 0.05, 1.0)
INFO_BG = (0.14, 0.34, 0.55, 1.0)
TRUNK = (*TRUNK_RGB, 1.0)


def u32(rgba: tuple[float, ...]) -> int:
    """A colour for draw lists."""
    return imgui.get_color_u32(imgui.ImVec4(*rgba))


def vec2(x: float, y: float) -> imgui.ImVec2:
    return imgui.ImVec2(float(x), float(y))


def button_height() -> float:
    return imgui.get_frame_height() * 1.25
