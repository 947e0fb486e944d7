"""Ways people draw a stick figure that are not the drawing rule, for the simulator.

Each way is a function ``way(strokes, g, rng, fig_h) -> strokes`` for
:func:`sketchmo.core.testing.simulate.simulate_posture`: it gets the rule's five strokes
(torso head -> pelvis, right arm, left arm, right leg, left leg, as
:class:`~sketchmo.core.testing.simulate.DrawnStroke`), ``g(name)`` (a joint of the
intended figure, canvas px) and the figure height, and returns the strokes as drawn; each
stroke keeps or gets a ``kind`` saying what it draws ("torso", "right arm", "legs", "head
circle", "extra", "scenery", ...), which the drawing styles (:mod:`.drawing_styles`) read.
:data:`WAYS` lists them by name ("rule" is the rule itself); :data:`MATRIX_WAYS` the ways
of the drawing-style matrix (tests/benchmarks/bench_styles.py).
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
    return [DrawnStroke(circle, kind="head circle"), DrawnStroke(trunk, kind="torso")] + strokes[1:]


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
    return [strokes[0], DrawnStroke(arms, kind="arms"), DrawnStroke(legs, kind="legs")]


def torso_two(strokes, g, rng, fig_h):
    """The torso in two strokes: head to neck, neck to pelvis."""
    t = strokes[0].path
    return [DrawnStroke(t[:2], kind="neck"), DrawnStroke(t[1:], kind="torso")] + strokes[1:]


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
    return [DrawnStroke(extra, kind="extra")] + strokes


def extra_last(strokes, g, rng, fig_h):
    """A ground line or a scribble drawn last."""
    extra = _ground(g, rng, fig_h) if rng.random() < 0.5 else _scribble(g, rng, fig_h)
    return strokes + [DrawnStroke(extra, kind="extra")]


def backwards(strokes, g, rng, fig_h):
    """Every stroke drawn from its far end."""
    return [DrawnStroke(s.path[::-1], kind=s.kind) for s in strokes]


def tremor(strokes, g, rng, fig_h):
    """Heavy tremor (6-12 Hz, about 1 % of the figure height) and near-zero pressure."""
    return [DrawnStroke(s.path, tremor=(0.01 * fig_h, rng.uniform(6.0, 12.0)),
                        pressure=rng.uniform(0.02, 0.06), kind=s.kind) for s in strokes]


def sparse(strokes, g, rng, fig_h):
    """A fast mouse flick: 2-3 samples a stroke (the torso's head, neck and pelvis)."""
    out = []
    for s in strokes:
        p = s.path if len(s.path) <= 3 else s.path[[0, 1, -1]]
        out.append(DrawnStroke(p, sparse=True, kind=s.kind))
    return out


def lr_swapped(strokes, g, rng, fig_h):
    """The figure's left arm and leg drawn before the right ones."""
    return [strokes[0], strokes[2], strokes[1], strokes[4], strokes[3]]


def leg_from_trunk(strokes, g, rng, fig_h):
    """The torso drawn on into the right leg without lifting the pen."""
    t, rl = strokes[0].path, strokes[3].path
    return [DrawnStroke(np.concatenate([t, rl[1:]]), kind="torso and right leg"), strokes[1],
            strokes[2], strokes[4]]


def cluttered(strokes, g, rng, fig_h):
    """Twelve strokes: a head circle, the torso in two, the four limbs, a ground line and
    five scribbles around the figure (a busy kiosk drawing)."""
    out = torso_two(head_circle(strokes, g, rng, fig_h)[1:], g, rng, fig_h)
    out = head_circle(strokes, g, rng, fig_h)[:1] + out + [
        DrawnStroke(_ground(g, rng, fig_h), kind="extra")]
    while len(out) < 12:
        out.append(DrawnStroke(_scribble(g, rng, fig_h), kind="extra"))
    return out


# -- ways for the drawing-style matrix (tests/benchmarks/bench_styles.py) -------------------

def _by_kind(strokes: list, kind: str) -> DrawnStroke:
    return next(s for s in strokes if s.kind == kind)


def extra_stroke(strokes, g, rng, fig_h):
    """A ground line or a scribble, drawn first or last (even odds)."""
    return (extra_first if rng.random() < 0.5 else extra_last)(strokes, g, rng, fig_h)


def scenery(strokes, g, rng, fig_h):
    """Scenery drawn with the figure, before or after it (even odds), one of three kinds:

    - a ground line under the feet: 0-4 % of the figure height H below the figure's lowest
      point, reaching 0.1-0.4 H past it on each side, tilted a little (1 % H sd);
    - a mat drawn as a rectangle (one closed stroke from a random corner);
    - a mat drawn as a box: the rectangle and, under its front edge, the mat's thickness
      (a second, parallel stroke).

    A mat is long and thin, 0.8-1.3 H long (a yoga mat is about as long as its user) and
    3-10 % H thick, lying at the floor (the figure's lowest point): under the figure
    (centred on it, 0.1 H sd) or beside it (starting 0.05-0.25 H past its left or right
    edge).
    """
    pts = np.concatenate([s.path for s in strokes])
    lo, hi = pts.min(axis=0), pts.max(axis=0)      # canvas px, y down: hi[1] is the lowest
    floor = hi[1] + rng.uniform(0.0, 0.04) * fig_h
    kind = ("ground line", "rectangle", "box")[int(rng.integers(3))]
    if kind == "ground line":
        x0 = lo[0] - rng.uniform(0.1, 0.4) * fig_h
        x1 = hi[0] + rng.uniform(0.1, 0.4) * fig_h
        line = np.array([[x0, floor], [x1, floor + rng.normal(0.0, 0.01 * fig_h)]])
        extra = [line if rng.random() < 0.5 else line[::-1]]
    else:
        length, thick = rng.uniform(0.8, 1.3) * fig_h, rng.uniform(0.03, 0.1) * fig_h
        if rng.random() < 0.5:      # under the figure
            x0 = 0.5 * (lo[0] + hi[0]) + rng.normal(0.0, 0.1 * fig_h) - 0.5 * length
        else:                       # beside it
            gap = rng.uniform(0.05, 0.25) * fig_h
            x0 = hi[0] + gap if rng.random() < 0.5 else lo[0] - gap - length
        corners = np.array([[x0, floor], [x0 + length, floor], [x0 + length, floor + thick],
                            [x0, floor + thick]])
        corners = np.roll(corners, -int(rng.integers(4)), axis=0)
        extra = [np.concatenate([corners, corners[:1]])]
        if kind == "box":
            drop = rng.uniform(0.3, 0.6) * thick
            edge = floor + thick + drop
            extra.append(np.array([[x0, edge], [x0 + length, edge]]))
    extra = [DrawnStroke(p, kind="scenery") for p in extra]
    return extra + strokes if rng.random() < 0.5 else strokes + extra


def figure_eight_legs(strokes, g, rng, fig_h):
    """Crossed legs (a lotus / cross-legged figure) drawn as loops, even odds:

    - one figure-eight stroke: pelvis -> right knee -> right foot -> back through the pelvis
      -> left knee -> left foot -> back to the pelvis;
    - two loops hanging from the pelvis, each pelvis -> knee -> foot -> pelvis.

    A loop's return runs from the foot back to the pelvis (in a lotus pose, feet tucked in,
    it runs along the other shin); the legs are drawn where the rule draws them.
    """
    right, left = _by_kind(strokes, "right leg"), _by_kind(strokes, "left leg")
    rl, ll = right.path, left.path
    if rng.random() < 0.5:
        loops = [DrawnStroke(np.concatenate([rl, ll, rl[:1]]), kind="legs")]
    else:
        loops = [DrawnStroke(np.concatenate([rl, rl[:1]]), kind="right leg"),
                 DrawnStroke(np.concatenate([ll, ll[:1]]), kind="left leg")]
    at = next(i for i, s in enumerate(strokes) if s is right or s is left)
    rest = [s for s in strokes if s is not right and s is not left]
    return rest[:at] + loops + rest[at:]


def _standing_side(g) -> str:
    """The leg whose foot is lower on the canvas (y down): the one standing."""
    return "right" if g("r_foot")[1] >= g("l_foot")[1] else "left"


def trunk_into_leg(strokes, g, rng, fig_h):
    """The torso drawn straight on into the standing leg (the one whose foot is lower)
    without lifting the pen, as public drawings of standing figures often are; the arms and
    the other leg as the rule draws them."""
    torso = _by_kind(strokes, "torso")
    leg = _by_kind(strokes, f"{_standing_side(g)} leg")
    trunk = DrawnStroke(np.concatenate([torso.path, leg.path[1:]]), kind=f"torso and {leg.kind}")
    return [trunk if s is torso else s for s in strokes if s is not leg]


def _nearest_on_polyline(poly: np.ndarray, p: np.ndarray) -> np.ndarray:
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-12), 0.0, 1.0)
    near = a + t[:, None] * ab
    return near[np.argmin(np.linalg.norm(near - p, axis=1))]


def tree_pose(strokes, g, rng, fig_h):
    """A tree pose's strokes: the torso on into the standing leg (as :func:`trunk_into_leg`),
    and the bent leg drawn pelvis -> knee -> foot with the foot brought back to the
    standing leg (the stroke runs on to the standing leg's nearest point, where a tree
    pose's foot rests)."""
    side = _standing_side(g)
    bent = _by_kind(strokes, "left leg" if side == "right" else "right leg")
    out = trunk_into_leg(strokes, g, rng, fig_h)
    stand = np.array([g("pelvis"), g(f"{side[0]}_knee"), g(f"{side[0]}_foot")])
    back = _nearest_on_polyline(stand, bent.path[-1])
    leg = DrawnStroke(np.concatenate([bent.path, back[None]]), kind=bent.kind)
    return [leg if s is bent else s for s in out]


WAYS: dict[str, Way] = {
    "rule": rule, "head circle": head_circle, "any order": any_order,
    "merged arms+legs": merged_limbs, "torso in two": torso_two, "extra first": extra_first,
    "extra last": extra_last, "backwards": backwards, "tremor+no pressure": tremor,
    "2-3 samples": sparse, "left/right swapped": lr_swapped, "leg from trunk": leg_from_trunk,
    "cluttered, 12 strokes": cluttered,
}

#: The ways of the drawing-style matrix (tests/benchmarks/bench_styles.py): what strokes
#: people draw, each drawn in every style of :mod:`.drawing_styles`.
MATRIX_WAYS: dict[str, Way] = {
    "rule": rule, "any order": any_order, "merged limbs": merged_limbs,
    "torso in two": torso_two, "head circle": head_circle, "extra stroke": extra_stroke,
    "sides swapped": lr_swapped, "scenery": scenery, "figure-eight legs": figure_eight_legs,
    "trunk into leg": trunk_into_leg, "tree pose": tree_pose,
}
