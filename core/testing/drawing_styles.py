"""Drawing styles for the simulator: how the pen moves, whatever strokes are drawn.

A way of drawing (:mod:`.drawing_ways`) says *what* strokes a person draws; a style says
*how their pen moves* while drawing them, and applies to every way. Each style was written
from a description of how people draw (quoted in its docstring) and then frozen: its
numbers were not tuned to what the figure reader handles. Every style starts from the
plain simulator at noise 1 (proportions, offsets, over/undershoot, wobble, digitiser
noise, pen dynamics; see :mod:`.simulate`) and changes only what its description says.

A style is given to :func:`~sketchmo.core.testing.simulate.simulate_posture` as
``style=``; it has three hooks:

- ``figure(fig, rng) -> fig``: the intended figure (12, 2), y up, before the canvas fit
  (a cartoon's big head and changed limb lengths; what the reader should find);
- ``strokes(strokes, g, rng, fig_h) -> strokes``: the way's
  :class:`~sketchmo.core.testing.simulate.DrawnStroke` list re-drawn (canvas px);
- ``mouse(rng) -> bool``: drawn with a mouse (whole pixels, pressure 1).

:data:`STYLES` lists them by name.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from sketchmo.core.model.body import JOINT_INDEX, figure_height
from sketchmo.core.testing.simulate import DrawnStroke

_J = JOINT_INDEX


class DrawingStyle:
    """The plain simulator: every hook leaves the drawing as it is."""

    name = "clean"

    def figure(self, fig: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        return fig

    def strokes(self, strokes: list, g, rng: np.random.Generator, fig_h: float) -> list:
        return strokes

    def mouse(self, rng: np.random.Generator) -> bool:
        return False


@dataclass(frozen=True)
class Clean(DrawingStyle):
    """``clean``: today's simulator at noise 1, unchanged (the matrix's baseline)."""

    name: str = "clean"


def chaikin(path: np.ndarray, rounds: int = 2, cut: float = 0.25) -> np.ndarray:
    """Chaikin corner cutting of an open polyline, its two ends kept.

    Each round replaces every segment ``p -> q`` by its points at ``cut`` and ``1 - cut``;
    at each corner the curve leaves the two segments ``cut`` of their length from it.

    Parameters
    ----------
    path : array, shape (n, 2)
    rounds : int
    cut : float

    Returns
    -------
    array, shape (m, 2)
    """
    pts = np.asarray(path, dtype=np.float64)
    for _ in range(rounds):
        if len(pts) < 3:
            break
        a, b = pts[:-1], pts[1:]
        q, r = (1 - cut) * a + cut * b, cut * a + (1 - cut) * b
        pts = np.concatenate([pts[:1], np.stack([q, r], axis=1).reshape(-1, 2), pts[-1:]])
    return pts


def _extend(path: np.ndarray, start: float, end: float) -> np.ndarray:
    """The polyline run on by ``start`` px before its first point and ``end`` px past its
    last, along its end directions."""
    def away(p, q):   # unit vector from q to p
        d = p - q
        n = np.linalg.norm(d)
        return d / n if n > 1e-9 else np.zeros(2)
    head = path[0] + start * away(path[0], path[1])
    tail = path[-1] + end * away(path[-1], path[-2])
    return np.concatenate([head[None], path, tail[None]])


@dataclass(frozen=True)
class Quick(DrawingStyle):
    """``quick``: "a quick pen with rounded corners: each corner (elbow, knee, and where a
    stroke turns) is cut over roughly a quarter of each adjoining segment -- think two
    rounds of Chaikin corner cutting -- plus a slight overshoot at stroke ends."

    Parameters (frozen): every stroke's polyline gets ``rounds`` = 2 rounds of Chaikin
    cutting at ``cut`` = 1/4 (:func:`chaikin`; the curve leaves each segment a quarter of
    its length from the corner and passes the corner at an eighth of the two segments'
    summed vectors), in place of noise 1's random corner rounding; the pen slows down only
    at the original corners. Each end runs on along the stroke by
    ``overshoot`` = 0.5-3 % of the figure height (uniform; "slight"). The quick pen draws
    ``pace`` = 0.5, twice as fast as the plain simulator.
    """

    name: str = "quick"
    rounds: int = 2
    cut: float = 0.25
    overshoot: tuple[float, float] = (0.005, 0.03)
    pace: float = 0.5

    def strokes(self, strokes, g, rng, fig_h):
        out = []
        for s in strokes:
            drawn = np.asarray(s.path, dtype=np.float64)
            path = _extend(drawn, rng.uniform(*self.overshoot) * fig_h,
                           rng.uniform(*self.overshoot) * fig_h)
            curve = chaikin(path, self.rounds, self.cut)
            # Where the pen slows: the curve's points nearest the original corners.
            pauses = sorted({int(np.argmin(np.linalg.norm(curve - c, axis=1)))
                             for c in drawn[1:-1]} - {0, len(curve) - 1})
            out.append(replace(s, path=curve, pre_rounded=True, pauses=pauses,
                               pace=s.pace * self.pace))
        return out


def _loop(centre: np.ndarray, radius: float, start: float, sweep: float, n: int) -> np.ndarray:
    ang = start + np.linspace(0.0, sweep, n)
    return centre + radius * np.stack([np.cos(ang), np.sin(ang)], axis=1)


@dataclass(frozen=True)
class Cartoon(DrawingStyle):
    """``cartoon``: "cartoon proportions: a head circle whose diameter is 15-53 % of the
    figure's height (median 30 %; a real head is ~13 %), loops left open by up to a fifth
    of their diameter or overlapping themselves, head drawn first or last; limb lengths
    varied (arms often drawn longer or shorter than real)."

    Parameters (frozen):

    - head: a circle sitting on the neck, its diameter D a fraction of the intended
      figure's height (:func:`~sketchmo.core.model.body.figure_height`, the head
      included) drawn from a triangular distribution on ``head`` = (15 %, 25.2 %, 53 %)
      (lower limit, mode, upper limit; its median is 30 %). The intended head joint is the
      circle's top, along the figure's own neck -> head direction. Every way draws it: a
      way's own head circle is replaced, and a head drawn as a line becomes the circle
      (the torso then starts at the neck).
    - the loop: left open (even odds) by a gap whose chord is up to ``gap`` = 1/5 of D
      (uniform), or overlapping itself by an arc whose chord is up to 1/5 of D; from a
      random angle, either way round, ``loop_points`` = 33 vertices;
    - order: the head is the first or the last stroke (even odds);
    - limbs: each arm (upper arm and forearm together) ``arm_sd`` = 0.3 log-normal length
      factor (an arm drawn 26 % longer or shorter is one sd), each leg ``leg_sd`` = 0.1,
      on top of noise 1's 12 % per limb.
    """

    name: str = "cartoon"
    head: tuple[float, float, float] = (0.15, 0.252, 0.53)
    gap: float = 0.2
    loop_points: int = 33
    arm_sd: float = 0.3
    leg_sd: float = 0.1

    def figure(self, fig, rng):
        fig = np.array(fig, dtype=np.float64)
        for root, mid, end, sd in (("neck", "r_elbow", "r_hand", self.arm_sd),
                                   ("neck", "l_elbow", "l_hand", self.arm_sd),
                                   ("pelvis", "r_knee", "r_foot", self.leg_sd),
                                   ("pelvis", "l_knee", "l_foot", self.leg_sd)):
            k = np.exp(rng.normal(0.0, sd))
            upper, lower = fig[_J[mid]] - fig[_J[root]], fig[_J[end]] - fig[_J[mid]]
            fig[_J[mid]] = fig[_J[root]] + k * upper
            fig[_J[end]] = fig[_J[mid]] + k * lower
        neck, head = fig[_J["neck"]], fig[_J["head"]]
        up = head - neck
        up = up / max(np.linalg.norm(up), 1e-9)
        f = rng.triangular(*self.head)
        # D = f (rest + D): the height counts the head's own diameter.
        rest = float(figure_height(fig)) - float(np.linalg.norm(head - neck))
        fig[_J["head"]] = neck + f * rest / (1.0 - f) * up
        return fig

    def strokes(self, strokes, g, rng, fig_h):
        neck, head = g("neck"), g("head")
        out = [s for s in strokes if s.kind != "head circle"]
        # The head drawn as a line: the torso's end nearest the head moves to the neck.
        ends = [(np.linalg.norm(s.path[e] - head), i, e) for i, s in enumerate(out)
                if s.kind.startswith("torso") or s.kind == "neck" for e in (0, -1)]
        if ends:
            _, i, e = min(ends)
            path = np.array(out[i].path, dtype=np.float64)
            path[e] = neck
            keep = np.concatenate([[True], np.linalg.norm(np.diff(path, axis=0), axis=1) > 1e-6])
            path = path[keep]
            if len(path) >= 2:
                out[i] = replace(out[i], path=path)
            else:
                del out[i]
        diameter = float(np.linalg.norm(head - neck))
        chord = rng.uniform(0.0, self.gap) * diameter
        miss = 2.0 * np.arcsin(min(chord / max(diameter, 1e-9), 1.0))
        sweep = 2 * np.pi + (miss if rng.random() < 0.5 else -miss)
        sweep *= 1 if rng.random() < 0.5 else -1
        circle = _loop(0.5 * (neck + head), 0.5 * diameter, rng.uniform(0, 2 * np.pi), sweep,
                       self.loop_points)
        drawn = DrawnStroke(circle, kind="head circle")
        return [drawn] + out if rng.random() < 0.5 else out + [drawn]


@dataclass(frozen=True)
class Tremor(DrawingStyle):
    """``tremor``: "heavy tremor: 6-12 Hz, amplitude ~1.2 % of the figure's height, drawn
    2.5x slower, near-zero pressure."

    Parameters (frozen): a hand tremor in both axes, each a sine of ``amplitude`` = 1.2 %
    of the figure height at one frequency per drawing (a person's tremor), uniform in
    ``hz`` = 6-12 Hz, random phases per stroke (on top of noise 1's own wobble); every
    stroke takes ``pace`` = 2.5 times as long; peak pressure uniform in ``pressure`` =
    0.02-0.06 per stroke (noise 1: 0.5-0.9).
    """

    name: str = "tremor"
    amplitude: float = 0.012
    hz: tuple[float, float] = (6.0, 12.0)
    pace: float = 2.5
    pressure: tuple[float, float] = (0.02, 0.06)

    def strokes(self, strokes, g, rng, fig_h):
        hz = rng.uniform(*self.hz)
        return [replace(s, tremor_xy=(self.amplitude * fig_h, hz), pace=s.pace * self.pace,
                        pressure=rng.uniform(*self.pressure)) for s in strokes]


@dataclass(frozen=True)
class Sparse(DrawingStyle):
    """``sparse``: "sparse samples: a pen/mouse sampled rarely, down to 2-3 samples per
    stroke for straight limbs (a slow frame loop)."

    Parameters (frozen): while the pen moves, a frame loop polls it at one rate per
    drawing, log-uniform in ``frame_hz`` = 4-15 Hz, at ticks of random phase; the
    pen-down and the lift are input events, reported where they happened (so a straight
    limb keeps its two ends: an arm, drawn in about a quarter of a second, gets 2-3
    samples at 4 Hz, a leg in 0.3-0.5 s 3-4). A mouse (whole pixels, pressure 1) with
    probability ``mouse_share`` = 1/2, else a pen.
    """

    name: str = "sparse"
    frame_hz: tuple[float, float] = (4.0, 15.0)
    mouse_share: float = 0.5

    def mouse(self, rng):
        return bool(rng.random() < self.mouse_share)

    def strokes(self, strokes, g, rng, fig_h):
        lo, hi = np.log(self.frame_hz)
        hz = float(np.exp(rng.uniform(lo, hi)))
        return [replace(s, frame_hz=hz) for s in strokes]


#: The styles of the drawing-style matrix, by name.
STYLES: dict[str, DrawingStyle] = {s.name: s for s in (Clean(), Quick(), Cartoon(), Tremor(),
                                                        Sparse())}
