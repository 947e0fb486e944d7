"""Drawings that are no stick figure, for testing the engine's verdict: written words (a
small stroke font), a scribbled-in box and a scribble.

Coordinates: canvas pixels, origin top-left, y down. Every drawing is a list of strokes,
each an array of shape (n, 2), in drawing order, sampled every few pixels as a pen would.
"""
from __future__ import annotations

import numpy as np

__all__ = ["FONT", "drawing_events", "filled_box", "scribble", "write_drawing_log", "written_word"]


def _arc(cx: float, cy: float, rx: float, ry: float, a0: float, a1: float,
         n: int = 24) -> list[tuple[float, float]]:
    """Points of an elliptic arc in a letter's unit box (y down), angles in degrees."""
    t = np.radians(np.linspace(a0, a1, n))
    return [(cx + rx * np.cos(a), cy + ry * np.sin(a)) for a in t]


#: Letter -> its strokes as polylines in a unit box: x 0..1 across, y 0..1 down from the
#: cap height to the base line (a descender goes below 1).
FONT: dict[str, list[list[tuple[float, float]]]] = {
    "H": [[(0, 0), (0, 1)], [(1, 0), (1, 1)], [(0, 0.5), (1, 0.5)]],
    "E": [[(1, 0), (0, 0), (0, 1), (1, 1)], [(0, 0.5), (0.8, 0.5)]],
    "L": [[(0, 0), (0, 1), (0.9, 1)]],
    "O": [_arc(0.5, 0.5, 0.5, 0.5, -90, 275, 40)],
    "y": [[(0, 0.35), (0.5, 1)], [(1, 0.35), (0.5, 1), (0.25, 1.35)]],
    "o": [_arc(0.5, 0.68, 0.45, 0.32, -90, 275, 32)],
    "g": [_arc(0.5, 0.68, 0.45, 0.32, -40, 330, 32) + [(0.95, 0.4), (0.95, 1.2)]
          + _arc(0.5, 1.2, 0.45, 0.2, 0, 160, 12)],
    "a": [_arc(0.5, 0.68, 0.45, 0.32, -30, 330, 32), [(0.95, 0.38), (0.95, 1.0)]],
}


def _sampled(points: np.ndarray, step: float) -> np.ndarray:
    """A polyline (n, 2) with samples at most ``step`` px apart (a pen's samples)."""
    out = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        k = max(1, int(np.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(1, k + 1) / k)[:, None])
    return np.concatenate(out)


def written_word(word: str, origin: tuple[float, float] = (80.0, 200.0),
                 height: float = 120.0, rng: np.random.Generator | None = None,
                 jitter: float = 1.0, step: float = 4.0) -> list[np.ndarray]:
    """``word`` written in :data:`FONT` letters, ``height`` px tall, from ``origin`` (the
    first letter's top-left): one array (n, 2) per pen stroke, a little hand jitter."""
    rng = np.random.default_rng(0) if rng is None else rng
    width = 0.6 * height
    strokes = []
    x0, y0 = origin
    for k, ch in enumerate(word):
        for line in FONT[ch]:
            pts = np.asarray(line, float) * [width, height] + [x0 + k * 1.35 * width, y0]
            pts = _sampled(pts, step)
            strokes.append(pts + rng.normal(0.0, jitter, pts.shape))
    return strokes


def filled_box(origin: tuple[float, float] = (150.0, 150.0), size: tuple[float, float] =
               (260.0, 200.0), rows: int = 14, rng: np.random.Generator | None = None,
               step: float = 4.0) -> list[np.ndarray]:
    """A rectangle drawn in one stroke, then scribbled in with one zig-zag stroke."""
    rng = np.random.default_rng(0) if rng is None else rng
    (x, y), (w, h) = origin, size
    outline = np.array([(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y + 2)])
    ys = y + np.linspace(0.05, 0.95, rows) * h
    zigzag = np.array([(x + (0.03 if i % 2 == 0 else 0.97) * w, yy) for i, yy in enumerate(ys)])
    return [_sampled(p, step) + rng.normal(0.0, 1.0, _sampled(p, step).shape)
            for p in (outline, zigzag)]


def scribble(center: tuple[float, float] = (300.0, 300.0), radius: float = 120.0,
             n_turns: int = 9, rng: np.random.Generator | None = None,
             step: float = 4.0) -> list[np.ndarray]:
    """One stroke going round and across at random, as a doodle does."""
    rng = np.random.default_rng(0) if rng is None else rng
    t = np.linspace(0.0, 2 * np.pi * n_turns, 40 * n_turns)
    r = radius * (0.4 + 0.6 * np.abs(np.sin(t * 0.37 + rng.uniform(0, 6))))
    wobble = rng.normal(0.0, 0.15, len(t)).cumsum() * 0.2
    pts = np.stack([center[0] + r * np.cos(t + wobble), center[1] + 0.8 * r * np.sin(1.3 * t)],
                   axis=1)
    return [_sampled(pts, step)]


def drawing_events(strokes: list[np.ndarray], rate_hz: float = 100.0) -> list[dict]:
    """Pen events (down / move / up, as a stroke log holds them) of ``strokes`` (arrays
    (n, 2), canvas px): samples ``1 / rate_hz`` apart, 0.3 s between strokes, pressure 0.6."""
    events, t = [], 0.0
    for pts in strokes:
        for i, (x, y) in enumerate(pts):
            kind = "down" if i == 0 else ("up" if i == len(pts) - 1 else "move")
            events.append({"type": kind, "t": round(t, 4), "x": round(float(x), 2),
                           "y": round(float(y), 2), "p": 0.6})
            t += 1.0 / rate_hz
        t += 0.3
    return events


def write_drawing_log(path, strokes: list[np.ndarray], canvas: tuple[float, float] = (600, 600)
                      ) -> None:
    """Write ``strokes`` (arrays (n, 2), canvas px) as a one-posture stroke log."""
    from sketchmo.core.io.strokelog import write_stroke_log

    write_stroke_log(path, drawing_events(strokes), canvas)
