"""Ways people draw a stick figure that are not the drawing rule, for the simulator.

Each way is a function ``way(strokes, g, rng, fig_h) -> strokes`` for
:func:`sketchmo.core.testing.simulate.simulate_posture`: it gets the rule's five strokes
(torso head -> pelvis, right arm, left arm, right leg, left leg, as
:class:`~sketchmo.core.testing.simulate.DrawnStroke`), ``g(name)`` (a joint of the
intended figure, canvas px) and the figure height, and returns the strokes as drawn.
:data:`WAYS` lists them by name ("rule" is the rule itself).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from sketchmo.core.testing.simulate import DrawnStroke

Way = Callable[[list, Callable, np.random.Generator, float], list]
#: A drawn head circle's radius, as a fraction of head-to-neck (the CMU head joint is the
#: top of the head: the circle's top sits there).
_HEAD_RADIUS = 0.35


def rule(strokes, g, rng, fig_h):
    return strokes


def head_circle(strokes, g, rng, fig_h):
    """The head as a circle (its top at the head joint), the torso from its bottom."""
    head, neck = g("head"), g("neck")
    u = (head - neck) / max(np.linalg.norm(head - neck), 1e-9)
    r = _HEAD_RADIUS * np.linalg.norm(head - neck)
    c = head - r * u
    a0 = rng.uniform(0, 2 * np.pi)
    ang = a0 + np.linspace(0, 2 * np.pi * rng.uniform(1.0, 1.08), 25)
    circle = c + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    torso = strokes[0].path
    trunk = np.concatenate([[c - r * u], torso[1:]])
    return [DrawnStroke(circle), DrawnStroke(trunk)] + strokes[1:]


def any_order(strokes, g, rng, fig_h):
    """The five strokes in another order (never the rule's)."""
    order = np.arange(5)
    while (order == np.arange(5)).all():
        order = rng.permutation(5)
    return [strokes[i] for i in order]


def merged_limbs(strokes, g, rng, fig_h):
    """Both arms in one stroke (hand to hand through the shoulders), both legs in one
    (an inverted V, foot to foot through the pelvis)."""
    ra, la, rl, ll = (s.path for s in strokes[1:])
    arms = np.concatenate([ra[::-1], la[1:]])
    legs = np.concatenate([rl[::-1], ll[1:]])
    return [strokes[0], DrawnStroke(arms), DrawnStroke(legs)]


def torso_two(strokes, g, rng, fig_h):
    """The torso in two strokes: head to neck, neck to pelvis."""
    t = strokes[0].path
    return [DrawnStroke(t[:2]), DrawnStroke(t[1:])] + strokes[1:]


def _ground(g, rng, fig_h):
    feet = np.stack([g("r_foot"), g("l_foot")])
    y = feet[:, 1].max() + rng.uniform(0.01, 0.04) * fig_h
    x0, x1 = feet[:, 0].min() - 0.3 * fig_h, feet[:, 0].max() + 0.3 * fig_h
    return np.array([[x0, y], [x1, y + rng.normal(0, 0.01 * fig_h)]])


def _scribble(g, rng, fig_h):
    c = np.array([g("pelvis")[0] + rng.choice([-1, 1]) * 0.6 * fig_h, g("neck")[1]])
    return c + rng.normal(0, 0.05 * fig_h, (8, 2))


def extra_first(strokes, g, rng, fig_h):
    """A ground line or a scribble drawn first."""
    extra = _ground(g, rng, fig_h) if rng.random() < 0.5 else _scribble(g, rng, fig_h)
    return [DrawnStroke(extra)] + strokes


def extra_last(strokes, g, rng, fig_h):
    """A ground line or a scribble drawn last."""
    extra = _ground(g, rng, fig_h) if rng.random() < 0.5 else _scribble(g, rng, fig_h)
    return strokes + [DrawnStroke(extra)]


def backwards(strokes, g, rng, fig_h):
    """Every stroke drawn from its far end."""
    return [DrawnStroke(s.path[::-1]) for s in strokes]


def tremor(strokes, g, rng, fig_h):
    """Heavy tremor (6-12 Hz, about 1 % of the figure height) and near-zero pressure."""
    return [DrawnStroke(s.path, tremor=(0.01 * fig_h, rng.uniform(6.0, 12.0)),
                        pressure=rng.uniform(0.02, 0.06)) for s in strokes]


def sparse(strokes, g, rng, fig_h):
    """A fast mouse flick: 2-3 samples a stroke (the torso's head, neck and pelvis)."""
    out = []
    for s in strokes:
        p = s.path if len(s.path) <= 3 else s.path[[0, 1, -1]]
        out.append(DrawnStroke(p, sparse=True))
    return out


def lr_swapped(strokes, g, rng, fig_h):
    """The figure's left arm and leg drawn before the right ones."""
    return [strokes[0], strokes[2], strokes[1], strokes[4], strokes[3]]


def leg_from_trunk(strokes, g, rng, fig_h):
    """The torso drawn on into the right leg without lifting the pen."""
    t, rl = strokes[0].path, strokes[3].path
    return [DrawnStroke(np.concatenate([t, rl[1:]])), strokes[1], strokes[2], strokes[4]]


def cluttered(strokes, g, rng, fig_h):
    """Twelve strokes: a head circle, the torso in two, the four limbs, a ground line and
    five scribbles around the figure (a busy kiosk drawing)."""
    out = torso_two(head_circle(strokes, g, rng, fig_h)[1:], g, rng, fig_h)
    out = head_circle(strokes, g, rng, fig_h)[:1] + out + [DrawnStroke(_ground(g, rng, fig_h))]
    while len(out) < 12:
        out.append(DrawnStroke(_scribble(g, rng, fig_h)))
    return out


WAYS: dict[str, Way] = {
    "rule": rule, "head circle": head_circle, "any order": any_order,
    "merged arms+legs": merged_limbs, "torso in two": torso_two, "extra first": extra_first,
    "extra last": extra_last, "backwards": backwards, "tremor+no pressure": tremor,
    "2-3 samples": sparse, "left/right swapped": lr_swapped, "leg from trunk": leg_from_trunk,
    "cluttered, 12 strokes": cluttered,
}
