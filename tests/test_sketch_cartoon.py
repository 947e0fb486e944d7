"""Drawings as people make them (issue 18): cartoon heads of any size, drawn first or last;
geometry over stroke order; mats and ground lines left out; crossed legs as loops."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import held_out_frames

from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.model.body import JOINT_INDEX, figure_height
from sketchmo.core.sketch.curves import resample as resample_polyline
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.testing.drawing_styles import STYLES
from sketchmo.core.testing.drawing_ways import MATRIX_WAYS
from sketchmo.core.testing.simulate import simulate_posture

CANVAS = (600, 600)
J = JOINT_INDEX

#: A figure whose head (a circle from y = 70 to 300) is half its height (to the feet at
#: y = 560; canvas px, y down).
BODY = {"neck": (300, 300), "pelvis": (300, 400), "r_elbow": (250, 340), "r_hand": (200, 380),
        "l_elbow": (350, 340), "l_hand": (400, 380), "r_knee": (270, 480), "r_foot": (260, 560),
        "l_knee": (330, 480), "l_foot": (340, 560)}
HEAD_CENTRE, HEAD_RADIUS = (300, 185), 115


def line(*points) -> np.ndarray:
    return resample_polyline(np.asarray(points, dtype=float), 2.0)


def circle(centre, radius, turns: float = 1.0, start: float = 0.5 * np.pi) -> np.ndarray:
    a = start + np.linspace(0.0, 2 * np.pi * turns, 90)
    return np.asarray(centre, float) + radius * np.stack([np.cos(a), np.sin(a)], axis=1)


def body_strokes(b=BODY) -> list[np.ndarray]:
    """Torso (neck -> pelvis), right arm, left arm, right leg, left leg."""
    return [line(b["neck"], b["pelvis"]), line(b["neck"], b["r_elbow"], b["r_hand"]),
            line(b["neck"], b["l_elbow"], b["l_hand"]), line(b["pelvis"], b["r_knee"], b["r_foot"]),
            line(b["pelvis"], b["l_knee"], b["l_foot"])]


@pytest.mark.parametrize("turns", [0.92, 1.0, 1.1])
@pytest.mark.parametrize("head_last", [False, True])
def test_head_half_the_figure_height_is_the_head(head_last, turns):
    """A head circle of 230 px on a 490 px figure (open by a quarter of its diameter,
    closed, or overlapping itself), drawn first or last: the head, every other stroke its
    part, nothing left out, the limbs where they were drawn."""
    head = circle(HEAD_CENTRE, HEAD_RADIUS, turns)
    strokes = body_strokes() + [head] if head_last else [head] + body_strokes()
    lp = label_posture(strokes, canvas=CANVAS)
    h = len(strokes) - 1 if head_last else 0
    assert lp.parts[h] == ["head"], (lp.parts, lp.warnings)
    assert lp.ignored == {} and lp.complete, lp.warnings
    parts = sorted(p for i, ps in enumerate(lp.parts) if i != h for p in ps)
    assert parts == ["left arm", "left leg", "right arm", "right leg", "torso"]
    # Arms are arms and legs are legs (the head's size does not swap them).
    for role, end in (("right arm", "r_hand"), ("left arm", "l_hand"),
                      ("right leg", "r_foot"), ("left leg", "l_foot")):
        stroke = next(i for i, ps in enumerate(lp.parts) if any(p == role for p in ps))
        kind = "arm" if "arm" in role else "leg"
        assert kind in " ".join(lp.parts[stroke])
    hands = sorted(lp.joints_px[[J["r_hand"], J["l_hand"]], 0].tolist())
    feet = lp.joints_px[[J["r_foot"], J["l_foot"]], 1]
    assert hands == pytest.approx([200, 400], abs=3) and feet == pytest.approx([560, 560], abs=3)
    assert lp.joints_px[J["head"], 1] == pytest.approx(70, abs=6)


@pytest.mark.parametrize("head_last", [False, True])
def test_a_small_head_over_a_drawn_neck_is_the_head(head_last):
    """A running figure whose torso starts at the bottom of a small head circle, the arms
    40 px lower (a neck drawn under the head: CMU proportions). A standard head put on
    the drawn trunk made the body too long and its legs too short to pay for the head:
    the circle was read as extra, the head joint on the torso's top."""
    strokes = [line((300, 130), (310, 300)), line((300, 170), (250, 230), (280, 280)),
               line((300, 170), (350, 200), (380, 150)), line((310, 300), (380, 380), (340, 470)),
               line((310, 300), (260, 390), (200, 430))]
    head = circle((298, 100), 30, 1.02)
    strokes = strokes + [head] if head_last else [head] + strokes
    lp = label_posture(strokes, canvas=CANVAS)
    h = len(strokes) - 1 if head_last else 0
    assert lp.parts[h] == ["head"] and lp.ignored == {}, (lp.parts, lp.warnings)
    assert lp.joints_px[J["head"]] == pytest.approx([298, 70], abs=4)
    assert lp.joints_px[J["neck"]] == pytest.approx([302, 170], abs=4)


@pytest.mark.parametrize("head_last", [False, True])
def test_merged_arms_raised_into_a_big_head_start_at_the_shoulders(head_last):
    """Both arms in one stroke from the shoulders up into a head circle 40 % of the
    figure's height (the shape of a tuning-subject drawing of bench_styles cartoon merged
    limbs): the shoulders sit low on the trunk drawn through the head, the hands nearer
    its upper half, yet the arms start where the stroke turns, not at the hands."""
    shoulders = (304, 236)
    strokes = [line((305, 240), (303, 280), (306, 330)),
               line((250, 140), (238, 186), shoulders, (372, 165), (372, 125)),
               line((263, 512), (285, 420), (306, 332), (356, 420), (361, 502))]
    head = circle((300, 140), 97)
    lp = label_posture(strokes + [head] if head_last else [head] + strokes, canvas=CANVAS)
    assert lp.complete, lp.warnings
    assert lp.joints_px[J["neck"]] == pytest.approx(shoulders, abs=6)
    hands = np.array(sorted(lp.joints_px[[J["r_hand"], J["l_hand"]]].tolist()))
    assert hands == pytest.approx(np.array([[250, 140], [372, 125]]), abs=3)


@pytest.mark.parametrize("head_last", [False, True])
def test_a_torso_drawn_up_through_the_head_keeps_the_head_on_top(head_last):
    """The torso line drawn from above the head circle, through it, to the pelvis: the
    head's top was put across the head from the line's end, i.e. at its bottom."""
    b = dict(BODY, neck=(300, 200), pelvis=(300, 400))
    strokes = [line((300, 60), (300, 400))] + body_strokes(b)[1:]
    head = circle((300, 130), 50)
    lp = label_posture(strokes + [head] if head_last else [head] + strokes, canvas=CANVAS)
    assert lp.joints_px[J["head"]] == pytest.approx([300, 80], abs=4)
    assert lp.joints_px[J["neck"]] == pytest.approx([300, 200], abs=4)


@pytest.mark.parametrize("head_last", [False, True])
def test_a_dot_head_filled_in_with_a_little_scribble_is_the_head(head_last):
    """A head drawn as a dot filled in with a few turns of the pen (12 px across): it was
    a scribble, left out, and the head joint sat on the torso's top."""
    rng = np.random.default_rng(3)
    dot = np.array([300.0, 100.0]) + rng.uniform(-6, 6, (9, 2))
    strokes = [line((300, 120), (300, 300)), line((300, 160), (250, 220), (210, 270)),
               line((300, 160), (350, 220), (390, 270)), line((300, 300), (280, 400), (270, 500)),
               line((300, 300), (330, 400), (340, 500))]
    lp = label_posture(strokes + [dot] if head_last else [dot] + strokes, canvas=CANVAS)
    h = len(strokes) if head_last else 0
    assert lp.parts[h] == ["head"] and lp.ignored == {}, lp.warnings
    assert lp.joints_px[J["head"], 1] < 112


def test_a_hip_bar_drawn_before_the_legs_does_not_take_a_legs_slot():
    """Head, torso, arms, a short bar across the hips, then the legs from its ends: the
    rule's order gave the bar the right leg's slot and left the last leg out (the
    reading from the drawing was cheaper, but by less than the rule's margin)."""
    strokes = [circle((300, 90), 30), line((300, 120), (300, 300)),
               line((300, 160), (250, 220), (210, 270)), line((300, 160), (350, 220), (390, 270)),
               line((270, 300), (330, 300)), line((270, 300), (260, 400), (255, 500)),
               line((330, 300), (340, 400), (345, 500))]
    lp = label_posture(strokes, canvas=CANVAS)
    legs = sorted(str(p.value) for p in lp.parts[5] + lp.parts[6])
    assert legs == ["left leg", "right leg"] and lp.parts[4] == ["torso"], lp.parts
    assert lp.complete and lp.ignored == {}


def test_a_shoulder_bar_is_the_torso_not_an_extra_stroke():
    strokes = [circle((300, 90), 30), line((300, 120), (300, 300)), line((250, 160), (350, 160)),
               line((250, 160), (230, 220), (215, 280)), line((350, 160), (370, 220), (385, 280)),
               line((300, 300), (280, 400), (270, 500)), line((300, 300), (330, 400), (340, 500))]
    lp = label_posture(strokes, canvas=CANVAS)
    assert lp.parts[2] == ["torso"] and lp.ignored == {} and lp.complete, lp.warnings


def test_arms_hanging_from_the_pelvis_are_legs():
    """Torso then two strokes from its bottom (a figure drawn without arms, in the rule's
    order): the rule's slots call them arms, the drawing says legs."""
    b = BODY
    strokes = [line((300, 200), b["neck"], b["pelvis"]),
               line(b["pelvis"], b["r_knee"], b["r_foot"]),
               line(b["pelvis"], b["l_knee"], b["l_foot"])]
    lp = label_posture(strokes, canvas=CANVAS)
    assert sorted(lp.parts[1] + lp.parts[2]) == ["left leg", "right leg"], lp.parts
    assert sorted(lp.missing) == ["left arm", "right arm"]
    assert lp.joints_px[J["pelvis"]] == pytest.approx(b["pelvis"], abs=3)


def _with_head(strokes):
    """The rule's strokes: the torso drawn from the top of the head (a line) down."""
    return [line((300, 220), BODY["neck"], BODY["pelvis"])] + strokes[1:]


@pytest.mark.parametrize("first", [False, True])
@pytest.mark.parametrize("kind", ["ground line", "mat", "mat box"])
def test_mat_and_ground_line_are_left_out_with_their_reason(kind, first):
    """A ground line under the feet, a mat (a long thin rectangle in one stroke) under the
    figure, or a mat drawn as a box (the rectangle and its thickness line), drawn before
    or after the figure: left out, saying what they look like; the figure reads as drawn,
    in the rule's order."""
    figure = _with_head(body_strokes())
    if kind == "ground line":
        scenery = [line((150, 565), (470, 567))]
    else:
        x0, x1, y0, y1 = 120.0, 520.0, 565.0, 585.0
        scenery = [line((x1, y0), (x1, y1), (x0, y1), (x0, y0), (x1, y0))]
        if kind == "mat box":
            scenery.append(line((x0, y1 + 8), (x1, y1 + 8)))
    strokes = scenery + figure if first else figure + scenery
    lp = label_posture(strokes, canvas=CANVAS)
    at = list(range(len(scenery))) if first else list(range(5, 5 + len(scenery)))
    assert sorted(lp.ignored) == at, (lp.parts, lp.warnings)
    looks = "ground line" if kind == "ground line" else "mat"
    assert f"stroke {at[0] + 1} looks like a {looks}" in lp.ignored[at[0]]
    fig_parts = [p for i, p in enumerate(lp.parts) if i not in at]
    assert fig_parts == [["head", "torso"], ["right arm"], ["left arm"], ["right leg"], ["left leg"]]
    assert lp.complete and lp.joints_px[J["r_foot"]] == pytest.approx(BODY["r_foot"], abs=3)


@pytest.mark.parametrize("one_stroke", [True, False])
def test_figure_eight_is_two_legs(one_stroke):
    """Crossed legs as one figure-eight (pelvis -> knee -> foot -> back, twice) or two
    loops: two legs, each foot where its loop turns back (not back at the pelvis)."""
    b = BODY
    right = line(b["pelvis"], b["r_knee"], b["r_foot"], b["pelvis"])
    left = line(b["pelvis"], b["l_knee"], b["l_foot"], b["pelvis"])
    legs = [np.concatenate([right, left[1:]])] if one_stroke else [right, left]
    strokes = _with_head(body_strokes())[:3] + legs
    lp = label_posture(strokes, canvas=CANVAS)
    leg_parts = sorted(p for ps in lp.parts[3:] for p in ps)
    assert leg_parts == ["left leg", "right leg"], (lp.parts, lp.warnings)
    assert lp.complete and lp.ignored == {}
    feet = sorted(lp.joints_px[[J["r_foot"], J["l_foot"]]].tolist())
    assert np.allclose(feet, sorted([b["r_foot"], b["l_foot"]]), atol=6), feet
    knees = sorted(lp.joints_px[[J["r_knee"], J["l_knee"]]].tolist())
    assert np.allclose(knees, sorted([b["r_knee"], b["l_knee"]]), atol=8), knees


@pytest.fixture(scope="module")
def bodies(shared) -> np.ndarray:
    return held_out_frames(6, seed=21)


def _legs_read_from_one_stroke(lp, sim) -> list[list[str]]:
    """What the stroke drawing both legs was read as."""
    return [sorted(str(getattr(p, "value", p)) for p in lp.parts[i])
            for i, kind in enumerate(sim.kinds) if kind == "legs"]


@pytest.mark.parametrize("style", ["quick", "sparse", "cartoon"])
def test_cmu_figure_eights_are_both_legs_in_every_style(shared, style):
    """Real CMU postures (held-out subjects) with crossed legs drawn as one figure-eight
    stroke: the stroke is both legs, also drawn quickly (its turn at the pelvis cut round,
    passing well off the pelvis) or with few samples, and each leg's foot is not back at
    the pelvis (its loop's return is left off)."""
    rng = np.random.default_rng(47)
    read, shins = [], []
    for b in held_out_frames(4, seed=5):
        while True:       # one stroke or two loops, even odds: keep the one-stroke ones
            lp, sim = _drawn(b, "figure-eight legs", style, rng)
            if "legs" in sim.kinds:
                break
        read += _legs_read_from_one_stroke(lp, sim)
        h = float(figure_height(sim.joints_px))
        for knee, foot in (("r_knee", "r_foot"), ("l_knee", "l_foot")):
            # The foot far from the pelvis as drawn (not on the loop's way back).
            drawn = np.linalg.norm(sim.joints_px[J[foot]] - sim.joints_px[J["pelvis"]])
            got = np.linalg.norm(lp.joints_px[J[foot]] - lp.joints_px[J["pelvis"]])
            shins.append(got / max(drawn, 1e-9) if drawn > 0.15 * h else 1.0)
    # Before: a figure-eight was not both legs in 4-8 of these 16 drawings, and drawn
    # quickly, a leg's foot was back at the pelvis in half of them.
    assert sum(r != ["left leg", "right leg"] for r in read) <= len(read) // 8, read
    shins = np.asarray(shins)
    assert np.nanmedian(shins) > 0.7 and np.mean(~(shins >= 0.5)) <= 0.1, shins.round(2)


def _drawn(body, way: str, style: str, rng):
    sim = simulate_posture(body, float(rng.uniform(0, 2 * np.pi)), rng, canvas=CANVAS,
                           way=MATRIX_WAYS[way], style=STYLES[style])
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                     + [json.dumps(e) for e in sim.events])
    log = parse_stroke_log(text)
    return label_posture(log.postures[0], canvas=log.canvas), sim


def _joint_error(lp, sim) -> float:
    """Median joint error, % of the figure height (the better side if left/right is open)."""
    h = float(figure_height(sim.joints_px))
    cands = [lp] + ([lp.swapped()] if lp.lr_ambiguous else [])
    return min(float(np.nanmedian(np.linalg.norm(c.joints_px - sim.joints_px, axis=1))) / h * 100
               for c in cands)


@pytest.mark.parametrize("way, max_median, min_complete", [
    ("rule", 3.0, 0.9), ("head circle", 3.0, 0.9), ("scenery", 3.0, 0.85),
    ("figure-eight legs", 4.0, 0.7), ("trunk into leg", 3.5, 0.8), ("merged limbs", 3.5, 0.8),
])
def test_cmu_postures_in_cartoon_style_read_within_joint_bounds(bodies, way, max_median,
                                                                min_complete):
    """Real CMU postures (held-out subjects) drawn in the cartoon style (heads 15-53 % of
    the height, drawn first or last; arm lengths varied): read as the right figure."""
    rng = np.random.default_rng(31)
    errs, complete = [], []
    for b in bodies:
        lp, sim = _drawn(b, way, "cartoon", rng)
        errs.append(_joint_error(lp, sim))
        complete.append(lp.complete)
    assert np.median(errs) < max_median, errs
    assert np.mean(complete) >= min_complete, complete


def _bent_leg_errors(style: str, per_motion: int) -> tuple[np.ndarray, np.ndarray]:
    """Real CMU postures (held-out subjects, ``per_motion`` frames of each motion) drawn
    as a tree pose in ``style``: the bent leg's (the higher foot's) knee and foot errors,
    fractions of the figure's height, each shape (n,)."""
    rng = np.random.default_rng(53)
    feet, knees = [], []
    for b in held_out_frames(per_motion, seed=8):
        lp, sim = _drawn(b, "tree pose", style, rng)
        h = float(figure_height(sim.joints_px))
        side = "r" if sim.joints_px[J["r_foot"], 1] < sim.joints_px[J["l_foot"], 1] else "l"
        # The bent leg (the higher foot) as drawn: its joints or, undecided sides, the
        # other leg's.
        want = sim.joints_px[[J[f"{side}_knee"], J[f"{side}_foot"]]]
        options = [lp.joints_px[[J[f"{s}_knee"], J[f"{s}_foot"]]] for s in "rl"]
        got = min(options, key=lambda j: float(np.linalg.norm(j - want, axis=1).sum()))
        knees.append(float(np.linalg.norm(got[0] - want[0])) / h)
        feet.append(float(np.linalg.norm(got[1] - want[1])) / h)
    return np.asarray(knees), np.asarray(feet)


@pytest.mark.parametrize("style", ["clean", "sparse", "cartoon"])
def test_cmu_tree_pose_bent_leg_ends_at_its_foot(shared, style):
    """Real CMU postures (held-out subjects) drawn as a tree pose: the bent leg's stroke
    runs on from its foot back to the standing leg; the foot is where it turned back (not
    on the standing leg, with the knee on the foot)."""
    knees, feet = _bent_leg_errors(style, 4)
    # Before: the foot off by more than a tenth of the height (on the standing leg, the
    # knee on the foot) in 3-6 of these 16.
    assert (np.asarray(feet) > 0.1).sum() <= 2, np.round(feet, 2)
    assert np.median(knees) < 0.035, np.round(knees, 2)


def test_cmu_tree_pose_bent_leg_read_as_drawn_only_from_where_it_turns_back(shared):
    """Real CMU postures (held-out subjects) drawn as a tree pose in four styles (256
    drawings): the bent leg read with its return as drawn (the knee on the foot, the foot
    by the other leg) costs what a corner left unexplained does, but only read from the
    end it turns back from: a leg whose foot rests on the other leg is a leg as drawn from
    the hip (read from the foot, its thigh would be the "return"). Feet off by more than a
    tenth of the height: 17 of these; 22 with the cost at 2.5 and charged at either end."""
    off = sum(int((_bent_leg_errors(style, 16)[1] > 0.1).sum())
              for style in ("clean", "quick", "tremor", "sparse"))
    assert off <= 19, off
