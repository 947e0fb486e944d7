"""The engine's verdict on a sketched posture: was it understood?

One function, :func:`posture_verdict`, decides it for every front end (the CLI's JSON and
text, the GUI's notes and grid): a drawing that is no stick figure at all -- writing, a
filled-in box, a scribble -- is "not a stick figure" and its candidates are withheld; a
complete figure whose best candidate scores below ``understood_min_score`` was most likely
read wrongly (``demo_understood_min_score`` in the synthetic demo library, whose few
motions are far from most postures people draw); anything else was understood. The
reason is in the user's words.

The settings are read from the ``[verdict]`` table (:class:`VerdictSettings`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from sketchmo.core.config import default_config, limits, read_settings

__all__ = ["NOT_A_STICK_FIGURE", "Verdict", "VerdictSettings", "not_a_figure", "part_turns",
           "posture_verdict", "verdict_settings"]

#: The reason given for a drawing that is no stick figure (the CLI's JSON says it verbatim).
NOT_A_STICK_FIGURE = "not a stick figure"


@dataclass(frozen=True)
class VerdictSettings:
    """The ``[verdict]`` table; see config/default.toml for each one."""

    understood_min_score: float = field(metadata=limits(0.0, 1.0))
    demo_understood_min_score: float = field(metadata=limits(0.0, 1.0))
    figure_min_ink: float = field(metadata=limits(0.0, 1.0))
    figure_max_cost: float = field(metadata=limits(0.0, 1000.0))
    figure_max_left_out: int = field(metadata=limits(0, 1000))
    figure_never_cost: float = field(metadata=limits(0.0, 1000.0))
    limb_max_turns: float = field(metadata=limits(0.0, 100.0))
    torso_max_turns: float = field(metadata=limits(0.0, 100.0))
    winding_min_extent: float = field(metadata=limits(0.0, 10.0))


def verdict_settings(cfg: Mapping[str, Any] | None = None) -> tuple[VerdictSettings, list[str]]:
    """The verdict's settings from a whole configuration (None: the shipped one), and
    one-line notes about values replaced by their defaults."""
    return read_settings(VerdictSettings, default_config() if cfg is None else cfg, "verdict")


@dataclass(frozen=True)
class Verdict:
    """Was a posture understood, and if not, why.

    Attributes
    ----------
    understood : bool
    reason : str
        Why not, in the user's words ("" when understood).
    withhold : bool
        The drawing is no stick figure: its candidates are not to be shown.
    """

    understood: bool
    reason: str = ""
    withhold: bool = False

    def as_dict(self) -> dict:
        """The JSON form: ``{"understood": bool, "reason": str}``."""
        return {"understood": self.understood, "reason": self.reason}


def part_turns(polyline: np.ndarray, step: float) -> float:
    """How many full turns a part's polyline makes: the sum of its absolute turning
    angles, / 2 pi, measured on its samples every ``step`` px (a coarse step, so a hand's
    tremor does not count).

    Parameters
    ----------
    polyline : array, shape (n, 2)
    step : float
        Sample spacing in px (> 0).
    """
    pts = np.asarray(polyline, dtype=np.float64)
    pts = pts[np.isfinite(pts).all(axis=1)]
    if len(pts) < 3:
        return 0.0
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 2 * step:
        return 0.0
    at = np.linspace(0.0, s[-1], int(s[-1] // step) + 1)
    coarse = np.stack([np.interp(at, s, pts[:, 0]), np.interp(at, s, pts[:, 1])], axis=1)
    d = np.diff(coarse, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.angle(np.exp(1j * np.diff(heading)))
    return float(np.abs(turn).sum() / (2 * math.pi))


def not_a_figure(lp: Any, settings: VerdictSettings) -> bool:
    """Whether a labelled posture's geometry says it is no stick figure: little of the ink
    is in the figure, the figure fits badly and many strokes are left out (writing: most
    letters are left out, the rest read as parts that do not join up), or a part winds
    round like a scribble (a filled box's zig-zag, a doodle). Turns are measured every
    tenth of the figure's size."""
    if not lp.usable:
        return False
    if lp.reading_cost > settings.figure_never_cost:
        return True  # no drawn figure was ever read at such a cost (writing read in order)
    if (lp.ink_explained < settings.figure_min_ink
            and lp.reading_cost > settings.figure_max_cost
            and len(lp.ignored) > settings.figure_max_left_out):
        return True
    size = max(_figure_size(lp), 1.0)
    step = 0.1 * size
    for part, polyline in lp.strokes.items():
        # Only a part spanning much of the figure: a small wobbly loop (a head drawn with
        # a shaking hand) winds at this step too.
        if _extent(polyline) < settings.winding_min_extent * size:
            continue
        most = settings.torso_max_turns if part == "torso" else settings.limb_max_turns
        if part_turns(polyline, step) > most:
            return True
    return False


def _extent(points: np.ndarray) -> float:
    """The diagonal of the box of the finite points (n, 2); 0 for none."""
    p = np.asarray(points, dtype=np.float64)
    p = p[np.isfinite(p).all(axis=1)]
    return float(np.linalg.norm(p.max(axis=0) - p.min(axis=0))) if len(p) else 0.0


def _figure_size(lp: Any) -> float:
    """The diagonal of the box of every part's polyline (px), 0 without any."""
    parts = [np.asarray(v, dtype=np.float64) for v in lp.strokes.values()]
    return _extent(np.concatenate(parts)) if parts else 0.0


def posture_verdict(lp: Any, candidates: Sequence[Any] | None,
                    settings: VerdictSettings | None = None, *, final: bool = True,
                    demo_library: bool = False) -> Verdict:
    """The engine's verdict on one labelled posture and its candidates.

    Parameters
    ----------
    lp : LabelledPosture
        As :func:`sketchmo.core.sketch.label.label_posture` returns it.
    candidates : sequence of Candidate or None
        Its candidates, best first (None or empty: not searched yet).
    settings : VerdictSettings, optional
        None: the shipped ones.
    final : bool
        The posture is meant to be done; False while it is being drawn (a missing torso
        is no reason yet).
    demo_library : bool
        The candidates are of the synthetic demo library (``demo_understood_min_score``).

    Returns
    -------
    Verdict
    """
    if settings is None:
        settings = verdict_settings()[0]
    if not lp.usable:
        return Verdict(False, "nothing could be read as a stick figure part")
    if not_a_figure(lp, settings):
        return Verdict(False, NOT_A_STICK_FIGURE, withhold=True)
    if final and "torso" in lp.missing:
        return Verdict(False, "no torso found")
    if lp.complete and candidates:
        best = float(candidates[0].score)
        least = (settings.demo_understood_min_score if demo_library
                 else settings.understood_min_score)
        if best < least:
            library, lacks = (("posture of the demo library", "the demo's few motions lack it "
                               "(open a folder of motions)") if demo_library
                              else ("library posture", "the library lacks it"))
            return Verdict(False, f"read as a figure, but no {library} is close (best score "
                                  f"{best:.2f}): it may be misread, or {lacks}")
    return Verdict(True)
