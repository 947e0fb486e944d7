"""Merged limbs (issue 18): both arms in one stroke, both legs in one inverted V. A stroke
sampled rarely (or drawn quickly) cuts its apex off; the stub of the other limb left at
a limb's root is not its elbow / knee, and real CMU postures drawn so read within
bounds."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import held_out_frames
from test_sketch_cartoon import _drawn, _joint_error

from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.library.scan import load_motion
from sketchmo.core.model.body import JOINT_INDEX, figure_height
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.sketch.pieces import skipped_apexes
from sketchmo.core.testing.drawing_styles import STYLES
from sketchmo.core.testing.drawing_ways import MATRIX_WAYS
from sketchmo.core.testing.simulate import simulate_posture

CANVAS = (640, 560)


def test_a_merged_arms_stroke_sampled_rarely_keeps_its_elbow_off_the_neck():
    """Both arms in one stroke sampled at 4-15 Hz (a tuning-subject drawing of
    bench_styles sparse): the left arm's start crosses the trunk a few px before the
    stroke's turn at the neck; its elbow is not put on that turn, next to the neck."""
    torso = np.array([[323.0, 163.0], [326.0, 196.0], [328.0, 226.0], [323.0, 270.0],
                      [328.0, 295.0], [328.0, 297.0]])
    arms = np.array([[376.0, 309.0], [376.0, 308.0], [370.0, 283.0], [336.0, 243.0],
                     [323.0, 236.0], [278.0, 272.0], [267.0, 285.0], [266.0, 286.0]])
    legs = np.array([[327.0, 483.0], [326.0, 468.0], [328.0, 394.0], [328.0, 376.0],
                     [328.0, 312.0], [321.0, 307.0], [313.0, 374.0], [312.0, 395.0],
                     [317.0, 453.0], [326.0, 506.0], [326.0, 507.0]])
    lp = label_posture([torso, arms, legs], canvas=CANVAS)
    j = lp.joints_px
    neck = j[JOINT_INDEX["neck"]]
    elbows = j[[JOINT_INDEX["r_elbow"], JOINT_INDEX["l_elbow"]]]
    assert (np.linalg.norm(elbows - neck, axis=1) > 12.0).all(), (elbows, neck)
    # The knees (drawn at about (326, 380) and (309, 391)) are not on the pelvis either.
    knees = j[[JOINT_INDEX["r_knee"], JOINT_INDEX["l_knee"]]]
    assert (knees[:, 1] > 350.0).all(), knees


def test_a_merged_arms_stroke_turning_back_on_the_trunk_is_both_arms():
    """Both arms in one stroke sampled at 4-15 Hz (a tuning-subject drawing of bench_styles
    sparse), hands hanging by the body: read from one hand, the stroke turns back at the
    shoulder, on the trunk, and runs on as the other arm to the other hand. That is two
    arms meeting at the shoulder, not one arm drawn with a return (which left the left
    arm missing)."""
    torso = np.array([[309.0, 84.0], [308.0, 143.0], [306.0, 228.0], [305.0, 264.0]])
    arms = np.array([[294.0, 277.0], [319.0, 223.0], [305.0, 216.0], [281.0, 286.0]])
    legs = np.array([[312.0, 533.0], [273.0, 431.0], [308.0, 269.0], [274.0, 336.0],
                     [299.0, 441.0], [327.0, 472.0]])
    lp = label_posture([torso, arms, legs], canvas=(600, 600))
    assert len(lp.parts[1]) == 2, lp.parts
    hands = lp.joints_px[[JOINT_INDEX["r_hand"], JOINT_INDEX["l_hand"]]]
    # The hands where the stroke ends (either side: left and right are not told apart).
    ends = arms[[0, -1]]
    to_end = np.linalg.norm(hands[:, None] - ends[None], axis=2)          # (hand, end)
    assert min(to_end[0, 0] + to_end[1, 1], to_end[0, 1] + to_end[1, 0]) < 10.0, hands


@pytest.fixture(scope="module")
def bodies(shared) -> np.ndarray:
    return held_out_frames(4, seed=41)


@pytest.mark.parametrize("style, max_median, max_mean_corner", [
    # Measured on these 16 (elbows and knees, % of the height): sparse 3.8 (4.3 with a
    # corner allowed at the root), clean 2.1 (2.6).
    ("sparse", 3.0, 4.0), ("clean", 3.0, 2.3),
])
def test_cmu_postures_drawn_with_merged_limbs_read_within_joint_bounds(bodies, style,
                                                                       max_median,
                                                                       max_mean_corner):
    """Real CMU postures (held-out subjects) drawn with both arms in one stroke and both
    legs in one: read as the right figure, the elbows and knees where they were drawn
    (mean error, % of the figure's height)."""
    rng = np.random.default_rng(43)
    corners = [JOINT_INDEX[name] for name in ("r_elbow", "l_elbow", "r_knee", "l_knee")]
    errs, corner_errs = [], []
    for b in bodies:
        lp, sim = _drawn(b, "merged limbs", style, rng)
        errs.append(_joint_error(lp, sim))
        h = float(figure_height(sim.joints_px))
        cands = [lp] + ([lp.swapped()] if lp.lr_ambiguous else [])
        best = min(cands, key=lambda c: np.nanmedian(np.linalg.norm(c.joints_px - sim.joints_px,
                                                                    axis=1)))
        corner_errs += (np.linalg.norm(best.joints_px[corners] - sim.joints_px[corners], axis=1)
                        / h * 100).tolist()
    assert np.median(errs) < max_median, errs
    assert np.isfinite(corner_errs).mean() >= 0.9, corner_errs
    assert np.nanmean(corner_errs) < max_mean_corner, corner_errs


@pytest.fixture(scope="module")
def more_bodies(shared) -> np.ndarray:
    return held_out_frames(6, seed=47)


def test_shaky_merged_limbs_are_limbs_not_scribbles(more_bodies):
    """Real CMU postures (held-out subjects) drawn with a heavy tremor, both arms in one
    stroke and both legs in one: such a stroke turns back at its apex and elbows, its
    path 2-3 times its extent as a scribble's, yet its long straight limbs make it a
    line drawing: nearly all are read as two limbs (measured on these 24: 43 of 48; 41
    when they are taken for scribbles)."""
    rng = np.random.default_rng(53)
    read, errs = [], []
    for b in more_bodies:
        lp, sim = _drawn(b, "merged limbs", "tremor", rng)
        errs.append(_joint_error(lp, sim))
        read += [len(parts) == 2 for kind, parts in zip(sim.kinds, lp.parts)
                 if kind in ("arms", "legs")]
    assert np.mean(read) >= 42 / 48, read
    assert np.median(errs) < 2.5, errs


@pytest.fixture(scope="module")
def shaky_bodies(shared) -> np.ndarray:
    return held_out_frames(6, seed=67)


def _shaky_merged_strokes(bodies, seed: int) -> tuple[list[bool], list[str]]:
    """The postures drawn with a heavy tremor, both arms in one stroke and both legs in
    one: per merged stroke, whether it was read as two limbs, and the messages of those
    left out as scribbles."""
    rng = np.random.default_rng(seed)
    read, scribbles = [], []
    for b in bodies:
        lp, sim = _drawn(b, "merged limbs", "tremor", rng)
        for i, (kind, parts) in enumerate(zip(sim.kinds, lp.parts)):
            if kind in ("arms", "legs"):
                read.append(len(parts) == 2)
                if "scribble" in lp.ignored.get(i, ""):
                    scribbles.append(f"{kind}: {lp.ignored[i]}")
    return read, scribbles


def test_a_shaky_vee_of_both_arms_or_legs_is_no_scribble(shaky_bodies):
    """Real CMU postures (held-out subjects) drawn with a heavy tremor, both arms in one
    stroke and both legs in one: a shaky V (two lines meeting at the shoulder or hip) is
    never left out as a scribble, and nearly every one is read as its two limbs (measured
    on these 24: 47 of 48, none a scribble; 45 with 2 scribbles when a V could be one)."""
    read, scribbles = _shaky_merged_strokes(shaky_bodies, seed=59)
    assert not scribbles, scribbles
    assert np.mean(read) >= 47 / 48, read


def test_a_straight_arm_of_a_merged_stroke_has_its_elbow_midway():
    """A figure drawn with the mouse on the kiosk (xdotool; the pen's samples as the app
    logged them): head, torso, both arms as one inverted V with its apex at the neck, two
    legs and a ground line. The arms are straight save a slight turn near the apex; a
    person puts each elbow well away from the neck (the left one about midway), not on
    that turn 23 px from it (which gave the upper arm a direction 14 deg off)."""
    strokes = [np.array(s, float) for s in (
        [[328.9, 83.5], [326.3, 92.4], [321.2, 101.4], [314.8, 107.8], [304.5, 110.4],
         [295.5, 110.4], [286.5, 107.8], [278.8, 101.4], [273.7, 92.4], [272.4, 83.5],
         [273.7, 73.2], [278.8, 64.2], [286.5, 57.8], [295.5, 55.2], [304.5, 55.2],
         [314.8, 57.8], [321.2, 64.2], [326.3, 73.2], [328.9, 83.5], [328.9, 83.5]],
        [[300.6, 115.6], [300.6, 160.5], [300.6, 205.4], [300.6, 250.4], [300.6, 288.9],
         [300.6, 288.9]],
        [[210.8, 243.9], [236.4, 205.4], [262.1, 166.9], [287.8, 141.2], [300.6, 134.8],
         [319.9, 147.7], [345.6, 179.7], [371.3, 211.8], [396.9, 243.9], [396.9, 243.9]],
        [[300.6, 288.9], [319.9, 340.2], [335.3, 391.6], [345.6, 443.0], [352.0, 487.9],
         [352.0, 487.9]],
        [[300.6, 288.9], [281.4, 340.2], [266.0, 391.6], [255.7, 443.0], [249.3, 487.9],
         [249.3, 487.9]],
        [[140.2, 513.6], [217.2, 513.6], [294.2, 513.6], [371.3, 513.6], [448.3, 513.6],
         [499.6, 513.6], [499.6, 513.6]])]
    lp = label_posture(strokes, canvas=(600, 600))
    j = lp.joints_px
    neck = j[JOINT_INDEX["neck"]]
    for elbow, hand in (("r_elbow", "r_hand"), ("l_elbow", "l_hand")):
        upper = np.linalg.norm(j[JOINT_INDEX[elbow]] - neck)
        fore = np.linalg.norm(j[JOINT_INDEX[hand]] - j[JOINT_INDEX[elbow]])
        assert 0.4 < upper / fore < 2.5, (elbow, upper, fore)


def test_simplified_keeps_the_corners_of_a_shaky_line_of_both_arms():
    """Ramer-Douglas-Peucker: both arms drawn hand to hand through the shoulders, the
    elbows bent past a right angle and a wiggle of 2 px on every line, simplify to the
    five points hand, elbow, shoulder, elbow, hand (within a 4 px tolerance)."""
    from sketchmo.core.sketch.clean import simplified

    corners = np.array([[260.0, 150.0], [230.0, 230.0], [300.0, 180.0], [370.0, 230.0],
                        [340.0, 150.0]])
    line = np.concatenate([np.linspace(a, b, 40, endpoint=False)
                           for a, b in zip(corners[:-1], corners[1:])] + [corners[-1:]])
    wiggle = 2.0 * np.sin(np.arange(len(line)))[:, None] * np.array([[0.6, 0.8]])
    kept = simplified(line + wiggle, 4.0)
    assert len(kept) == 5, kept
    assert np.abs(line[kept] - corners).max() < 1e-9, line[kept]


@pytest.fixture(scope="module")
def bent_bodies(shared) -> np.ndarray:
    return held_out_frames(10, seed=84)


def test_shaky_merged_arms_bent_at_the_elbows_are_no_scribble(bent_bodies):
    """Real CMU postures (held-out subjects) drawn with a heavy tremor, both arms in one
    stroke and both legs in one: a shaky stroke of both arms whose elbows bend past a
    right angle is neither a V nor long straight lines, yet, simplified, it is four long
    lines (hand, elbow, shoulder, elbow, hand) and no scribble (measured on these 40: 2 of
    80 merged strokes scribbles; 4 when the few-lines test is not made), and nearly every
    one is read as its two limbs (78 of 80; 76)."""
    read, scribbles = _shaky_merged_strokes(bent_bodies, seed=85)
    assert len(scribbles) <= 2, scribbles
    assert np.mean(read) >= 78 / 80, read


def test_merged_legs_sampled_past_the_hips_are_both_legs():
    """A real CMU posture (tuning subject 49, motion 49_01, frame 580) drawn in the sparse
    style with merged limbs (bench_styles sparse, a mouse's whole pixels): the frame loop
    skipped the hips' apex, so the legs stroke turns on a chord short of the pelvis, and
    both of its limbs start there. Counted once (the two legs meet at one point), that
    distance is no reason to read the legs as an arm and the lower trunk (which left the
    figure upside down)."""
    torso = np.array([[336.0, 159.0], [335.0, 174.0], [331.0, 227.0], [329.0, 277.0],
                      [329.0, 292.0]])
    arms = np.array([[318.0, 311.0], [330.0, 288.0], [338.0, 250.0], [334.0, 255.0],
                     [326.0, 296.0], [322.0, 307.0]])
    legs = np.array([[352.0, 490.0], [351.0, 486.0], [333.0, 414.0], [330.0, 362.0],
                     [322.0, 314.0], [276.0, 387.0], [261.0, 425.0], [264.0, 513.0],
                     [266.0, 525.0]])
    # The joints the simulated person meant (JOINTS order), canvas px.
    intended = np.array([[335.0, 160.0], [333.0, 225.0], [329.0, 277.0], [328.0, 300.0],
                         [345.0, 270.0], [320.0, 303.0], [333.0, 288.0], [318.0, 316.0],
                         [334.0, 415.0], [355.0, 504.0], [260.0, 419.0], [266.0, 525.0]])
    lp = label_posture([torso, arms, legs], canvas=(600, 600))
    assert sorted(lp.parts[0]) == ["head", "torso"], lp.parts
    assert sorted(lp.parts[1]) == ["left arm", "right arm"], lp.parts
    assert sorted(lp.parts[2]) == ["left leg", "right leg"], lp.parts
    h = float(figure_height(intended))
    readings = [lp.joints_px] + ([lp.swapped().joints_px] if lp.lr_ambiguous else [])
    worst = min(float(np.nanmax(np.linalg.norm(j - intended, axis=1))) / h for j in readings)
    assert worst < 0.1, worst


@pytest.mark.parametrize("torso, arms, legs, intended", [
    # The hips fell between two samples near the knees: the stroke turns sharply on a
    # chord about 100 px (0.75 trunk lengths) below the pelvis (read by the rule: the
    # legs as the left arm, no legs).
    ([[320, 141], [323, 249], [324, 269]],
     [[273, 277], [293, 248], [367, 243], [364, 282]],
     [[317, 492], [301, 369], [334, 367], [362, 498]],
     [[321, 127], [324, 189], [326, 248], [325, 270], [292, 248], [271, 284], [368, 248],
      [361, 282], [299, 381], [316, 480], [342, 409], [361, 492]]),
    # ... and turns there in two halves of about 70 degrees, neither a cusp: a U of two
    # shins (left out as not touching the figure; the torso read on into a leg).
    ([[340, 174], [337, 209], [333, 294], [333, 302]],
     [[212, 153], [270, 212], [395, 190], [413, 148]],
     [[263, 462], [262, 461], [311, 366], [370, 379], [398, 473]],
     [[340, 167], [333, 231], [335, 280], [333, 303], [215, 200], [214, 157], [410, 185],
      [410, 146], [301, 404], [258, 469], [386, 408], [402, 481]]),
])
def test_merged_legs_whose_hips_fell_between_two_samples_are_both_legs(torso, arms, legs,
                                                                        intended):
    """Real CMU postures (tuning subjects) drawn in the sparse style with merged limbs
    (bench_styles sparse, a mouse's whole pixels, 4 or 5 samples a stroke): the frame
    loop skipped the hips, so the legs' stroke goes from one knee to the other in one
    step. Between those two samples the pen went up to the pelvis and back: the two legs
    meet where it may have gone, and both feet are where the stroke ends."""
    legs = np.array(legs, dtype=float)
    lp = label_posture([np.array(torso, dtype=float), np.array(arms, dtype=float), legs],
                       canvas=(600, 600))
    assert sorted(lp.parts[0]) == ["head", "torso"], lp.parts
    assert sorted(lp.parts[2]) == ["left leg", "right leg"], lp.parts
    intended = np.array(intended, dtype=float)
    h = float(figure_height(intended))
    legs_at = [JOINT_INDEX[j] for j in ("r_knee", "r_foot", "l_knee", "l_foot")]
    readings = [lp.joints_px] + ([lp.swapped().joints_px] if lp.lr_ambiguous else [])
    worst = min(float(np.max(np.linalg.norm(j[legs_at] - intended[legs_at], axis=1))) / h
                for j in readings)
    assert worst < 0.1, worst


@pytest.mark.parametrize("raw, skipped", [
    # Legs, the hips between the knees' samples: 94 and 82 degrees either end of the step.
    ([[317, 492], [301, 369], [334, 367], [362, 498]], [1]),
    # Legs as a U of two shins: 75 and 64 degrees.
    ([[263, 462], [262, 461], [311, 366], [370, 379], [398, 473]], [2]),
    # Arms, the neck between the elbows' samples: 125 and 54 degrees (a cusp at one elbow).
    ([[340, 235], [342, 206], [368, 227], [366, 270]], [1]),
    # Legs with the hips sampled: the stroke turns 165 degrees there, 22 beside it.
    ([[267, 435], [243, 382], [219, 290], [228, 219], [210, 355], [240, 469], [241, 472]], []),
])
def test_a_sparse_stroke_skipped_its_apex_in_the_step_it_turns_across(raw, skipped):
    """Merged-limbs strokes of real CMU postures (tuning subjects, bench_styles sparse): the
    step between two samples across which the stroke turns in two parts is where it
    skipped its apex; a stroke turning sharply at a sample has its apex there."""
    raw = np.array(raw, dtype=float)
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(raw, axis=0), axis=1))])
    found = skipped_apexes(raw, float(s[-1]), 15.0, 100.0, 30.0)
    assert [int(np.searchsorted(s, middle)) - 1 for middle, _ in found] == skipped, found
    for (middle, half), i in zip(found, skipped):
        assert middle == pytest.approx(0.5 * (s[i] + s[i + 1]))
        assert half == pytest.approx(0.5 * (s[i + 1] - s[i]))


def test_a_merged_arms_chord_across_the_trunk_does_not_place_the_neck():
    """A real CMU posture (tuning subject 02, motion 02_01, frame 118) drawn in the sparse
    style with merged limbs: the arms stroke has four samples (hand, elbow, elbow, hand),
    its turn at the shoulders fell between two of them, and its chord crosses the trunk
    well below the shoulders (at y 250; the neck was meant at y 199). No pen sample is
    near that crossing, so the neck is put where it is with no arms drawn."""
    torso = np.array([[338.0, 128.0], [338.0, 133.0], [331.0, 244.0], [332.0, 273.0]])
    arms = np.array([[399.0, 312.0], [395.0, 261.0], [305.0, 242.0], [287.0, 298.0]])
    legs = np.array([[346.0, 493.0], [353.0, 464.0], [344.0, 337.0], [322.0, 362.0],
                     [323.0, 480.0], [322.0, 485.0]])
    intended_neck = np.array([336.0, 199.0])
    lp = label_posture([torso, arms, legs], canvas=(600, 600))
    assert sorted(lp.parts[1]) == ["left arm", "right arm"], lp.parts
    neck = lp.joints_px[JOINT_INDEX["neck"]]
    # A tenth of the figure's height (36 px) at most; the chord crosses 51 px below.
    assert np.linalg.norm(neck - intended_neck) < 36.0, neck


@pytest.mark.parametrize("torso, arms, legs", [
    ([[200, 126], [204, 187], [195, 251], [196, 264]],
     [[221, 285], [220, 284], [201, 210], [217, 228], [247, 240]],
     [[192, 479], [225, 390], [195, 283], [193, 365], [177, 450], [174, 463]]),
    ([[240, 123], [293, 187], [291, 257]],
     [[277, 315], [306, 260], [272, 209], [229, 252]],
     [[398, 495], [301, 433], [292, 280], [246, 383], [279, 521]]),
])
def test_a_merged_arms_stroke_folded_by_the_trunk_is_no_trunk(torso, arms, legs):
    """Both arms in one stroke sampled at 4-15 Hz, hanging by the body (tuning-subject
    drawings of bench_styles sparse): the stroke goes down from the shoulders and back up,
    folded on itself, and touches the trunk's line at the shoulders. Read as the trunk,
    with the straight line cut there as two arms, it cost less than the figure drawn while
    a folded trunk cost no more than any other unlikely prior."""
    lp = label_posture([np.array(s, dtype=float) for s in (torso, arms, legs)],
                       canvas=(600, 600))
    assert sorted(lp.parts[0]) == ["head", "torso"], lp.parts
    assert sorted(lp.parts[1]) == ["left arm", "right arm"], lp.parts
    assert sorted(lp.parts[2]) == ["left leg", "right leg"], lp.parts


def _polyline(*corners: tuple[float, float], step: float = 3.0) -> np.ndarray:
    """Straight lines through ``corners``, sampled about every ``step`` px: shape (n, 2)."""
    out = [np.asarray(corners[0], dtype=float)]
    for a, b in zip(corners[:-1], corners[1:]):
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        n = max(int(np.linalg.norm(b - a) / step), 1)
        out += [a + (b - a) * t for t in np.arange(1, n + 1) / n]
    return np.array(out)


def test_an_arm_folded_back_to_the_trunk_keeps_its_forearm():
    """Both arms in one stroke, its apex just across the trunk; the left forearm folds
    back and its hand ends on the trunk (a hand on the chest). That arm is read as drawn,
    the hand where the stroke ends and the elbow at its fold; read without its "return"
    (as a tree pose's leg is), the forearm was lost and the elbow put on the apex's stub
    (measured: the hand 54 px from where it was drawn)."""
    torso = _polyline((300, 100), (300, 300))
    arms = _polyline((215, 245), (240, 185), (310, 140), (350, 260), (296, 250))
    legs = _polyline((250, 460), (300, 300), (350, 460))
    lp = label_posture([torso, arms, legs], canvas=(600, 600))
    assert sorted(lp.parts[1]) == ["left arm", "right arm"], lp.parts
    j = lp.joints_px
    hands = j[[JOINT_INDEX["r_hand"], JOINT_INDEX["l_hand"]]]
    elbows = j[[JOINT_INDEX["r_elbow"], JOINT_INDEX["l_elbow"]]]
    folded = int(np.argmin(np.linalg.norm(hands - [296.0, 250.0], axis=1)))
    assert np.linalg.norm(hands[folded] - [296.0, 250.0]) < 5.0, hands
    assert np.linalg.norm(elbows[folded] - [350.0, 260.0]) < 10.0, elbows


@pytest.fixture(scope="module")
def shaky_merged_arms(shared) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """80 real CMU postures (held-out subjects) drawn with a heavy tremor, both arms in
    one stroke and both legs in one: each drawing's upper-arm and forearm direction
    errors, degrees (the better side where left and right are open), shape (80, 2)
    each, NaN for a limb seen end on; and the merged strokes left out as scribbles."""
    from sketchmo.core.model.body import LIMB_FROM, LIMB_TO, LIMBS

    rng = np.random.default_rng(73)
    upper = [LIMBS.index(("neck", "r_elbow")), LIMBS.index(("neck", "l_elbow"))]
    fore = [LIMBS.index(("r_elbow", "r_hand")), LIMBS.index(("l_elbow", "l_hand"))]
    uppers, fores, scribbles = [], [], []
    for b in held_out_frames(20, seed=71):
        lp, sim = _drawn(b, "merged limbs", "tremor", rng)
        scribbles += [f"{kind}: {lp.ignored[i]}" for i, kind in enumerate(sim.kinds)
                      if kind in ("arms", "legs") and "scribble" in lp.ignored.get(i, "")]
        truth = sim.joints_px
        cands = [lp] + ([lp.swapped()] if lp.lr_ambiguous else [])
        best = min(cands, key=lambda c: np.nanmedian(np.linalg.norm(c.joints_px - truth, axis=1)))
        want, got = truth[LIMB_TO] - truth[LIMB_FROM], best.joints_px[LIMB_TO] - best.joints_px[LIMB_FROM]
        cos = (want * got).sum(axis=1) / np.maximum(
            np.linalg.norm(want, axis=1) * np.linalg.norm(got, axis=1), 1e-12)
        err = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        err[np.linalg.norm(want, axis=1) < 0.05 * figure_height(truth)] = np.nan
        uppers.append(err[upper])
        fores.append(err[fore])
    return np.array(uppers), np.array(fores), scribbles


def test_shaky_merged_arms_point_from_the_neck_not_along_the_apex(shaky_merged_arms):
    """A merged arms stroke's apex drawn with a tremor lies off the trunk or across it,
    and each arm's first stretch from it is a stub or an overshoot: no elbow is looked for
    there (``merged_root_gap``), so the upper arms point where they were drawn. Measured
    on these 80 drawings (160 upper arms): 3 more than 45 deg off (7 with no more room at
    the root than a limb drawn alone has)."""
    upper = shaky_merged_arms[0]
    assert np.nansum(upper > 45.0) <= 3, np.sort(upper[np.isfinite(upper)])[-8:]


def test_a_shaky_hands_hook_is_no_forearm(shaky_merged_arms):
    """A hand's tremor as the pen lifts leaves a hook at the stroke's end; the elbow is
    not put at its start (``corner_end_gap``), which made a straight arm's forearm the
    hook. Measured on these 80 drawings (155 forearms): median 4.4 deg, 4 more than 45 deg
    off (5.0 and 8 with the hook in the corner fit)."""
    fore = shaky_merged_arms[1]
    assert np.nanmedian(fore) < 4.8, np.nanmedian(fore)
    assert np.nansum(fore > 45.0) <= 5, np.sort(fore[np.isfinite(fore)])[-8:]


def test_small_shaky_folded_arms_on_the_trunk_are_no_scribble(shaky_merged_arms):
    """Both arms folded in one small shaky stroke look like a scribble (path over twice
    its extent, turning back at every elbow), but its middle lies on the trunk (the
    shoulders) and it is a few lines: no merged stroke of these 80 drawings is left out
    as a scribble (3 of 160 without that test)."""
    assert not shaky_merged_arms[2], shaky_merged_arms[2]


def _read_as_drawn(lp) -> bool:
    """Torso (with or without the head), both arms, both legs: each stroke read as what
    it draws (left and right not told apart)."""
    parts = [sorted(str(p).replace("right ", "").replace("left ", "") for p in ps)
             for ps in lp.parts]
    return (parts[0] in (["torso"], ["head", "torso"]) and parts[1] == ["arm", "arm"]
            and parts[2] == ["leg", "leg"])


@pytest.mark.parametrize("motion, frame, azimuth, at_least", [
    # Measured, 12 drawings each, read as drawn: bent over, arms hanging, 6 before this
    # change, 8 with it; the other 11 before, 12 with it.
    ("49/49_11.amc", 995, 0.394, 8), ("14/14_31.amc", 1587, 2.261, 12),
])
def test_quick_merged_limbs_of_a_bent_posture_read_as_drawn(shared, motion, frame, azimuth,
                                                            at_least):
    """Real CMU postures (tuning subjects) drawn quickly, both arms in one stroke and both
    legs in one: the rounded apex of the legs' V is a corner of the stroke, and no trunk
    reads one leg up to it (its head on a foot, the real torso an arm), nor the arms'
    stroke, folded at the shoulders, as a trunk."""
    body = load_motion(shared / "mocap" / "cmu" / motion).body[frame]
    read = 0
    for seed in range(12):
        rng = np.random.default_rng(seed)
        sim = simulate_posture(body, azimuth, rng, canvas=CANVAS,
                               way=MATRIX_WAYS["merged limbs"], style=STYLES["quick"])
        text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                         + [json.dumps(e) for e in sim.events])
        log = parse_stroke_log(text)
        read += _read_as_drawn(label_posture(log.postures[0], canvas=log.canvas))
    assert read >= at_least, read
