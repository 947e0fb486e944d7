"""Figures drawn by hand the way people draw yoga poses (issue 18's description of public
drawings), not by the simulator: each stroke must be read as a person reads it."""
from __future__ import annotations

import numpy as np
import pytest

from sketchmo.core.model.body import JOINT_INDEX as J
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.sketch.settings import default_sketch_settings

CANVAS = (600, 600)


def polyline(*points, step: float = 6.0, seed: int = 0) -> np.ndarray:
    """Pen samples every ``step`` px along ``points``, with a hand's jitter (0.8 px)."""
    pts = np.asarray(points, dtype=float)
    out = [pts[:1]]
    for a, b in zip(pts[:-1], pts[1:]):
        n = max(int(np.linalg.norm(b - a) / step), 1)
        out.append(a + (b - a) * np.linspace(0, 1, n + 1)[1:, None])
    out = np.concatenate(out)
    return out + np.random.default_rng(seed).normal(0.0, 0.8, out.shape)


def loop(centre, radius: float, from_deg: float, to_deg: float, seed: int = 0) -> np.ndarray:
    """A circle's arc drawn from ``from_deg`` to ``to_deg`` (y down), samples every ~6 px."""
    n = max(int(np.radians(abs(to_deg - from_deg)) * radius / 6.0), 4)
    t = np.radians(np.linspace(from_deg, to_deg, n))
    arc = np.stack([centre[0] + radius * np.cos(t), centre[1] + radius * np.sin(t)], axis=1)
    return arc + np.random.default_rng(seed).normal(0.0, 0.8, arc.shape)


def roles(lp) -> list[set[str]]:
    return [{getattr(p, "value", p) for p in parts} for parts in lp.parts]


def tree_pose(hands_y: float) -> list[np.ndarray]:
    """Head circle first; the torso drawn on into the standing leg; the bent leg's foot
    brought back to the standing knee; both arms one stroke, raised, the hands joined
    above the head (a loop round the head)."""
    return [loop((300, 120), 45, -60, 260, seed=1),
            polyline((300, 165), (300, 300), (295, 420), (292, 520), seed=2),
            polyline((300, 300), (350, 350), (330, 400), (298, 410), seed=3),
            polyline((300, hands_y), (228, 105), (268, 188), (300, 183), (332, 188), (372, 105),
                     (302, hands_y + 2), seed=4)]


def test_arms_joined_above_the_head_are_arms_not_a_second_head():
    for hands_y in (45.0, 60.0):
        lp = label_posture(tree_pose(hands_y), canvas=CANVAS)
        assert roles(lp) == [{"head"}, {"torso", "right leg"}, {"left leg"},
                             {"right arm", "left arm"}], hands_y
        hands = lp.joints_px[[J["r_hand"], J["l_hand"]]]
        elbows = lp.joints_px[[J["r_elbow"], J["l_elbow"]]]
        assert (hands[:, 1] < 75).all()                        # above the head, together
        assert np.linalg.norm(hands[0] - hands[1]) < 20
        assert sorted(elbows[:, 0] < 300) == [False, True]     # one elbow out to each side
        assert (np.abs(elbows[:, 0] - 300) > 50).all()


def test_without_the_nested_loop_rule_the_arms_loop_takes_the_head():
    """The test above fails without ``nested_head_ratio`` (1.0 turns it off): the loop of
    the arms is then a head candidate too, never read as arms."""
    import dataclasses
    off = dataclasses.replace(default_sketch_settings(), nested_head_ratio=1.0)
    lp = label_posture(tree_pose(45.0), off, canvas=CANVAS)
    assert "right arm" not in roles(lp)[3]


def test_eyes_in_a_head_leave_it_the_head():
    head = loop((300, 130), 45, 0, 362, seed=5)
    eyes = [loop((282, 118), 12, 0, 362, seed=6), loop((318, 118), 12, 0, 362, seed=7)]
    body = [polyline((300, 175), (300, 330), seed=8),
            polyline((300, 200), (240, 260), (210, 320), seed=9),
            polyline((300, 200), (360, 260), (390, 320), seed=10),
            polyline((300, 330), (270, 420), (260, 510), seed=11),
            polyline((300, 330), (330, 420), (340, 510), seed=12)]
    lp = label_posture([head] + eyes + body, canvas=CANVAS)
    assert roles(lp)[0] == {"head"}
    assert roles(lp)[3:] == [{"torso"}, {"right arm"}, {"left arm"}, {"right leg"}, {"left leg"}]
    assert abs(lp.joints_px[J["head"], 1] - 85) < 12        # the top of the drawn head


def figure_eight(centre, half_width: float, seed: int = 0, start: float = 0.5) -> np.ndarray:
    """Crossed legs as one figure-eight (a lemniscate) drawn from the pelvis at its middle
    (``start`` 0.5 pi): one loop out to a knee and back, on through the pelvis into the
    other; begun elsewhere, from a point on a loop."""
    t = np.linspace(start * np.pi, (start + 2) * np.pi, 80)
    d = 1 + np.sin(t) ** 2
    pts = np.stack([centre[0] + half_width * np.cos(t) / d,
                    centre[1] + half_width * np.sin(t) * np.cos(t) / d], axis=1)
    return pts + np.random.default_rng(seed).normal(0.0, 0.8, pts.shape)


def test_a_lotus_with_the_hands_on_the_knees_keeps_its_torso():
    """Seated cross-legged: the arms hang from the shoulders to the knees, as long as the
    torso. A leg running from one loop of the eight on into the other made the arm that
    reaches the right knee the cheaper trunk (old code: 20 of 20 jitters misread)."""
    misread = 0
    for seed in range(6):
        strokes = [loop((300, 150), 40, 0, 370, seed=seed),
                   polyline((300, 190), (300, 335), seed=seed + 1),
                   figure_eight((300, 345), 105, seed=seed + 2),
                   polyline((300, 210), (250, 270), (230, 330), seed=seed + 3),
                   polyline((300, 210), (350, 270), (370, 330), seed=seed + 4)]
        lp = label_posture(strokes, canvas=CANVAS)
        misread += roles(lp) != [{"head"}, {"torso"}, {"right leg", "left leg"}, {"right arm"},
                                 {"left arm"}]
    assert misread == 0


@pytest.mark.parametrize("start", [0.1, 0.25, 0.75, 1.25])
def test_a_figure_eight_begun_round_a_loop_is_two_legs_from_the_pelvis(start):
    """The lotus's eight begun on one of its loops, not at the crossing: cut where it
    passed its start, the legs ran from a knee (old code: the torso and an arm exchanged,
    the feet at the pen's first point). Restarted at the crossing, both legs hang from the
    pelvis, the torso's end."""
    strokes = [loop((300, 150), 40, 0, 370, seed=1), polyline((300, 190), (300, 335), seed=2),
               figure_eight((300, 345), 105, seed=3, start=start),
               polyline((300, 210), (250, 270), (230, 330), seed=4),
               polyline((300, 210), (350, 270), (370, 330), seed=5)]
    lp = label_posture(strokes, canvas=CANVAS)
    assert roles(lp) == [{"head"}, {"torso"}, {"right leg", "left leg"}, {"right arm"},
                         {"left arm"}]
    assert np.linalg.norm(lp.joints_px[J["pelvis"]] - (300, 340)) < 15
    knees = lp.joints_px[[J["r_knee"], J["l_knee"]]]
    assert sorted(np.round(knees[:, 0] - 300).tolist())[0] < -50 < 50 < sorted(
        np.round(knees[:, 0] - 300).tolist())[1]  # one knee out on each side


def test_a_figure_without_arms_stands_on_its_legs_under_its_head():
    """Head circle first, the torso, two legs; no arms drawn (public drawings sometimes
    lack a part). The rule's order took the legs for arms (hanging from the pelvis: a
    misfit, but within the margin) and turned the figure upside down; then a reading with
    the head loop left out made the legs' proportion look more like CMU bodies'."""
    strokes = [loop((300, 150), 35, 0, 365, seed=1), polyline((300, 185), (300, 330), seed=2),
               polyline((300, 330), (270, 420), (260, 510), seed=3),
               polyline((300, 330), (330, 420), (340, 510), seed=4)]
    lp = label_posture(strokes, canvas=CANVAS)
    assert roles(lp) == [{"head"}, {"torso"}, {"right leg"}, {"left leg"}]
    assert lp.joints_px[J["head"], 1] < 130 and lp.joints_px[J["pelvis"], 1] > 300
    assert sorted(lp.missing) == ["left arm", "right arm"]
