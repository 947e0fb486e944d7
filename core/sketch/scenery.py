"""Scenery drawn with the figure: a ground line, a mat (a long thin box or rectangle under
or beside the figure, in one stroke or several). It is left out before the figure is read
(never read as a limb) and the messages say what it looks like.

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from sketchmo.core.sketch.clean import CleanStroke
from sketchmo.core.sketch.curves import norms
from sketchmo.core.sketch.settings import SketchSettings

__all__ = ["scenery_kind", "scenery_shape", "scenery_strokes"]

def scenery_shape(st: CleanStroke, settings: SketchSettings) -> str | None:
    """"line" for a straight level stroke, "box" for a thin level rectangle, else None
    (``scenery_straight``, ``scenery_level``; ``scenery_closed``, ``scenery_thin``,
    ``scenery_perimeter``)."""
    length = st.length
    # On Python floats (the arithmetic of norm): numpy calls on single points cost more.
    first_x, first_y = st.pts[0].tolist()
    last_x, last_y = st.pts[-1].tolist()
    dx, dy = last_x - first_x, last_y - first_y
    chord = math.sqrt(dx * dx + dy * dy)
    if chord > settings.scenery_straight * length and abs(dy) < settings.scenery_level * abs(dx):
        return "line"
    w, h = st.extent.tolist()
    if (chord < settings.scenery_closed * length and h < settings.scenery_thin * w
            and abs(length - 2 * (w + h)) < settings.scenery_perimeter * 2 * (w + h)):
        return "box"
    return None


def scenery_kind(st: CleanStroke, figure_pts: np.ndarray, tol: float, settings: SketchSettings,
                 touch_pts: np.ndarray | None = None) -> str | None:
    """What stroke ``st`` looks like next to the figure drawn with ``figure_pts``
    (shape (n, 2)): "ground line", "mat" or None (part of the figure, as far as can be
    told).

    Scenery is level (a straight line or a thin rectangle), at least
    ``scenery_min_length`` of the figure's height long, at or below its lowest point (no
    higher than ``scenery_low`` of it above), and its ends touch none of ``touch_pts``
    (shape (m, 2); default ``figure_pts``): a leg drawn level starts at the pelvis.
    """
    if st.is_dot or len(figure_pts) < 2:
        return None
    shape = scenery_shape(st, settings)
    if shape is None:
        return None
    height = float(np.ptp(figure_pts[:, 1]))
    lowest = float(figure_pts[:, 1].max())
    if height <= 0 or st.length < settings.scenery_min_length * height:
        return None
    if st.pts[:, 1].min() < lowest - settings.scenery_low * height:
        return None
    touch_pts = figure_pts if touch_pts is None else touch_pts
    ends_free = len(touch_pts) == 0 or all(float(norms(touch_pts - end).min()) > tol
                                           for end in st.pts[[0, -1]])
    if not ends_free:
        return None
    return "ground line" if shape == "line" else "mat"


def scenery_strokes(strokes: Sequence[CleanStroke], tol: float, settings: SketchSettings
                    ) -> dict[int, str]:
    """The strokes of a posture that are scenery (:func:`scenery_kind`), measured against
    the strokes that are not level lines or thin boxes: stroke index -> what it looks
    like."""
    shaped = {st.index: scenery_shape(st, settings) for st in strokes if not st.is_dot}
    rest = [st.pts for st in strokes if not st.is_dot and shaped[st.index] is None]
    if not rest:
        return {}
    figure_pts = np.concatenate(rest)
    out = {}
    for st in strokes:
        if not st.is_dot and shaped[st.index] is not None:
            # Its ends may touch a mat (a mat's thickness line), not another line.
            touch = [o.pts for o in strokes if o.index != st.index and shaped.get(o.index) != "box"]
            kind = scenery_kind(st, figure_pts, tol, settings,
                                np.concatenate(touch) if touch else np.zeros((0, 2)))
            if kind is not None:
                out[st.index] = kind
    return out
