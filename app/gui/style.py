"""Sizes and the small imgui helpers the panels share (colours are in :mod:`.palette`)."""
from __future__ import annotations

from imgui_bundle import imgui


def u32(rgba: tuple[float, ...]) -> int:
    """A colour for draw lists."""
    return imgui.get_color_u32(imgui.ImVec4(*rgba))


def vec4(rgba: tuple[float, ...]) -> imgui.ImVec4:
    return imgui.ImVec4(*rgba)


def vec2(x: float, y: float) -> imgui.ImVec2:
    return imgui.ImVec2(float(x), float(y))


def button_height() -> float:
    """Touch-friendly buttons: a quarter taller than imgui's frame."""
    return imgui.get_frame_height() * 1.25
