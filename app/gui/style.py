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


def wrap_lines(text: str, width: float) -> list[str]:
    """``text`` broken at spaces into lines no wider than ``width`` pixels (a word wider
    than a line is broken where it must)."""
    if imgui.calc_text_size(text).x <= width:  # the usual case: one measure
        return [text]
    lines: list[str] = []
    line = ""
    for word in text.split(" "):
        trial = f"{line} {word}" if line else word
        if imgui.calc_text_size(trial).x <= width or not line:
            line = trial
        else:
            lines.append(line)
            line = word
        while imgui.calc_text_size(line).x > width and len(line) > 1:
            cut = len(line) - 1
            while cut > 1 and imgui.calc_text_size(line[:cut]).x > width:
                cut -= 1
            lines.append(line[:cut])
            line = line[cut:]
    lines.append(line)
    return lines


class TextFlow:
    """Texts side by side while they fit in the window's width, else on the next line; a
    text wider than a whole line is wrapped. Nothing runs past the panel's edge.

    Every text's box is appended to ``report`` as ``[panel, text, x0, y0, x1, y1]`` (the
    layout the tests check against the panel rectangles).

    Parameters
    ----------
    report : list
        Where the boxes go (``state.screen.layout["texts"]``).
    panel : str
        The panel's name in ``layout["panels"]``.
    gap : float
        Pixels between two texts on one line.
    """

    def __init__(self, report: list, panel: str, gap: float = 12.0) -> None:
        self.report = report
        self.panel = panel
        self.gap = gap
        self.left = imgui.get_cursor_screen_pos().x
        self.right = self.left + imgui.get_content_region_avail().x
        self.first = True

    def add(self, text: str, color: tuple[float, ...] | None = None) -> None:
        width = imgui.calc_text_size(text).x
        if not self.first:
            imgui.same_line(0, self.gap)
            if imgui.get_cursor_screen_pos().x + width > self.right:
                imgui.new_line()
        self.first = False
        x = imgui.get_cursor_screen_pos().x
        lines = [text] if x + width <= self.right else wrap_lines(text, self.right - x)
        for line in lines:
            if color is None:
                imgui.text(line)
            else:
                imgui.text_colored(vec4(color), line)
            lo, hi = imgui.get_item_rect_min(), imgui.get_item_rect_max()
            line_w = width if line is text else imgui.calc_text_size(line).x
            self.report.append([self.panel, line, round(lo.x, 1), round(lo.y, 1),
                                round(lo.x + line_w, 1), round(hi.y, 1)])


def report_panel(layout: dict, name: str) -> None:
    """Record the current window's rectangle as panel ``name`` (``layout["panels"]``)."""
    pos, size = imgui.get_window_pos(), imgui.get_window_size()
    layout.setdefault("panels", {})[name] = [round(pos.x, 1), round(pos.y, 1),
                                             round(pos.x + size.x, 1), round(pos.y + size.y, 1)]


def px(pixels: float) -> float:
    """A width given in pixels of text at scale 1, at the text scale in use (kiosk text is
    scaled to the screen: fixed widths must follow it)."""
    return pixels * imgui.get_style().font_scale_main


#: Texts already cut to a width, by (text, width, font size, which end is kept).
_FITTED: dict[tuple[str, int, float, bool], str] = {}


def fit_text(text: str, width: float, keep_end: bool = False) -> str:
    """``text`` cut to ``width`` pixels with ".." where it was cut: its end cut off, or,
    with ``keep_end``, its start (a path, whose file name matters most). Memoised: the
    panels draw the same labels every frame."""
    key = (text, int(width), imgui.get_font_size(), keep_end)
    shown = _FITTED.get(key)
    if shown is None:
        if len(_FITTED) > 2000:
            _FITTED.clear()
        shown = _FITTED[key] = _cut_to(text, width, keep_end)
    return shown


def _cut_to(text: str, width: float, keep_end: bool) -> str:
    if imgui.calc_text_size(text).x <= width:
        return text
    if keep_end:
        while len(text) > 4 and imgui.calc_text_size(".." + text).x > width:
            text = text[1:]
        return ".." + text
    while text and imgui.calc_text_size(text + "..").x > width:
        text = text[:-1]
    return text + ".."
