"""Real CMU postures drawn the ways people draw stick figures are read as the right figure;
the rule's reading wins on rule drawings; the messages name the real problem."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from conftest import HELD_OUT_MOTIONS, held_out_frames

from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.model.body import JOINT_INDEX, figure_height
from sketchmo.core.sketch.label import LabelledPosture, label_posture
from sketchmo.core.sketch.settings import default_sketch_settings
from sketchmo.core.testing.drawing_ways import WAYS
from sketchmo.core.testing.simulate import simulate_posture

CANVAS = (600, 600)


@pytest.fixture(scope="module")
def bodies(shared) -> np.ndarray:
    return held_out_frames(5, seed=11)


def drawn(body: np.ndarray, way: str, rng: np.random.Generator, settings=None):
    sim = simulate_posture(body, float(rng.uniform(0, 2 * np.pi)), rng, canvas=CANVAS,
                           way=WAYS[way])
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                     + [json.dumps(e) for e in sim.events])
    log = parse_stroke_log(text)
    return label_posture(log.postures[0], settings, canvas=log.canvas), sim, log.postures[0]


def joint_error(lp: LabelledPosture, sim) -> float:
    """Median joint error, % of the figure height (the better side if left/right is open)."""
    h = float(figure_height(sim.joints_px))
    cands = [lp] + ([lp.swapped()] if lp.lr_ambiguous else [])
    return min(float(np.nanmedian(np.linalg.norm(c.joints_px - sim.joints_px, axis=1))) / h * 100
               for c in cands)


@pytest.mark.parametrize("way, max_median, min_complete", [
    ("rule", 3.0, 1.0), ("head circle", 3.0, 0.85), ("any order", 4.0, 0.75),
    ("merged arms+legs", 3.0, 0.85), ("torso in two", 3.0, 0.85), ("extra first", 3.0, 0.85),
    ("backwards", 3.0, 0.95), ("2-3 samples", 3.0, 0.95), ("tremor+no pressure", 3.5, 0.95),
    ("leg from trunk", 3.0, 0.85), ("cluttered, 12 strokes", 4.0, 0.75),
])
def test_each_way_reads_as_the_right_figure(bodies, way, max_median, min_complete):
    rng = np.random.default_rng(5)
    errs, complete = [], []
    for b in bodies:
        lp, sim, _ = drawn(b, way, rng)
        errs.append(joint_error(lp, sim))
        complete.append(lp.complete)
    assert np.median(errs) < max_median, errs
    assert np.mean(complete) >= min_complete, complete


def test_rule_drawings_keep_the_rule_reading_and_lr(bodies):
    # With the paper's rule for sides switched on ([sketch] sides_from_stroke_order).
    rule_sides = dataclasses.replace(default_sketch_settings(), sides_from_stroke_order=True)
    rng = np.random.default_rng(6)
    for b in bodies:
        for way in ("rule", "backwards", "extra last"):
            lp, sim, strokes = drawn(b, way, rng, rule_sides)
            assert lp.reading_kind == "rule" and not lp.lr_ambiguous, (way, lp.warnings)
            assert lp.parts[:5] == [["head", "torso"], ["right arm"], ["left arm"],
                                    ["right leg"], ["left leg"]]
            # The right hand is where the right arm stroke's far end is.
            far = [np.asarray(strokes[1].xy)[k] for k in (0, -1)]
            hand = lp.joints_px[JOINT_INDEX["r_hand"]]
            assert min(np.linalg.norm(hand - f) for f in far) < 1.0


def test_by_default_no_posture_takes_its_sides_from_the_stroke_order(bodies):
    rng = np.random.default_rng(6)
    for b in bodies[:4]:
        lp, sim, _ = drawn(b, "rule", rng)
        # Read by the rule's order, but left and right are left open: both are searched.
        assert lp.reading_kind == "rule" and lp.lr_ambiguous, lp.warnings
        assert joint_error(lp, sim) < 3.0


def test_head_circle_is_the_head_and_no_stroke_is_called_extra(bodies):
    rng = np.random.default_rng(7)
    lp, sim, _ = drawn(bodies[0], "head circle", rng)
    assert lp.reading_kind == "inferred" and lp.lr_ambiguous
    assert lp.parts[0] == ["head"] and "torso" in lp.parts[1]
    assert lp.ignored == {} and not any("undo" in w or "ignored" in w for w in lp.warnings)
    assert joint_error(lp, sim) < 4.0


def test_merged_limbs_are_split_and_not_reported_missing(bodies):
    rng = np.random.default_rng(8)
    lp, sim, _ = drawn(bodies[1], "merged arms+legs", rng)
    assert len(lp.parts) == 3 and lp.complete, lp.warnings
    assert sorted(lp.parts[1]) == ["left arm", "right arm"]
    assert sorted(lp.parts[2]) == ["left leg", "right leg"]
    assert not any("only 3 strokes" in w or "draw the right leg" in w for w in lp.warnings)


def test_ground_line_first_is_left_out_with_its_reason(bodies):
    rng = np.random.default_rng(9)
    for b in bodies[:6]:
        lp, sim, strokes = drawn(b, "extra first", rng)
        pts = np.asarray(strokes[0].xy)
        if np.ptp(pts[:, 1]) < 0.1 * np.ptp(pts[:, 0]):        # the ground line variant
            assert lp.parts[0] == [] and lp.complete
            assert lp.ignored[0] == "stroke 1 looks like a ground line, not part of the figure"
            assert lp.ignored[0] in lp.warnings
            return
    pytest.fail("no ground line drawn")


def test_a_prop_at_a_hand_is_left_out_and_named_a_prop(bodies):
    """A stick held across a hand and a ball in the other: they were "extra: the figure
    already has a head, torso, two arms and two legs"; they are named props, and the
    figure is read as without them."""
    from sketchmo.core.io.strokelog import Stroke

    rng = np.random.default_rng(12)
    for b in bodies:
        lp, sim, strokes = drawn(b, "rule", rng)
        assert lp.complete
        h = float(figure_height(sim.joints_px))
        hand, elbow = sim.joints_px[JOINT_INDEX["r_hand"]], sim.joints_px[JOINT_INDEX["r_elbow"]]
        forearm = (hand - elbow) / np.linalg.norm(hand - elbow)
        stick = hand + np.array([-forearm[1], forearm[0]]) * np.linspace(-0.08, 0.3, 30)[:, None] * h
        angle = np.linspace(0.0, 2.0 * np.pi, 30)[:, None]
        ball = (sim.joints_px[JOINT_INDEX["l_hand"]] + 0.06 * h
                * np.hstack([np.cos(angle), np.sin(angle) + 1.0]))
        t0 = max(float(s.t[-1]) for s in strokes) + 0.3
        props = [Stroke(xy, np.ones(30), t0 + k + np.linspace(0.0, 0.4, 30))
                 for k, xy in enumerate((stick, ball))]
        with_props = label_posture(list(strokes) + props, canvas=CANVAS)
        assert with_props.parts == lp.parts + [[], []]
        np.testing.assert_allclose(with_props.joints_px, lp.joints_px)
        n = len(strokes)
        assert with_props.ignored == {
            i: f"stroke {i + 1} looks like a prop held in a hand, not part of the figure"
            for i in (n, n + 1)}


def test_missing_leg_is_named(bodies):
    rng = np.random.default_rng(10)
    lp, sim, strokes = drawn(bodies[2], "any order", rng)
    # Leave out a stroke read as a leg: the message names the leg, nothing else is asked.
    drop = next(i for i, p in enumerate(lp.parts) if p in (["left leg"], ["right leg"]))
    rest = [s for i, s in enumerate(strokes) if i != drop]
    lp2 = label_posture(rest, canvas=CANVAS)
    assert lp2.missing == ["left leg"] or lp2.missing == ["right leg"]
    assert f"no {lp2.missing[0]} found" in lp2.warnings
    assert not any("undo" in w for w in lp2.warnings)


def test_swapped_exchanges_left_and_right(bodies):
    lp, _, _ = drawn(bodies[3], "head circle", np.random.default_rng(12))
    sw = lp.swapped()
    J = JOINT_INDEX
    np.testing.assert_array_equal(sw.joints_px[J["r_hand"]], lp.joints_px[J["l_hand"]])
    np.testing.assert_array_equal(sw.joints_px[J["head"]], lp.joints_px[J["head"]])
    assert sw.lr_ambiguous == lp.lr_ambiguous and sw.present.sum() == lp.present.sum()
    assert {k for k in sw.strokes} == {k for k in lp.strokes}
    np.testing.assert_array_equal(sw.strokes["left arm"], lp.strokes["right arm"])
    flat = lambda parts: sorted(p for ps in parts for p in ps)  # noqa: E731
    assert flat(sw.parts) == flat(lp.parts)
    assert sw.swapped().joints_px.tolist() == lp.joints_px.tolist() or np.allclose(
        np.nan_to_num(sw.swapped().joints_px), np.nan_to_num(lp.joints_px))


def test_torso_in_two_strokes_names_head_and_torso(bodies):
    rng = np.random.default_rng(13)
    named = []
    for b in bodies:
        lp, sim, _ = drawn(b, "torso in two", rng)
        named.append(lp.parts[0] == ["head"] and lp.parts[1] == ["torso"])
    assert np.mean(named) >= 0.8, named


def test_a_neck_line_between_head_circle_and_torso_is_part_of_the_head(bodies):
    """Cluttered drawings: head circle, a neck line under it, the torso, four limbs, a
    ground line and scribbles. The neck line was called "extra" in 52 of 60."""
    rng = np.random.default_rng(17)
    named = []
    for b in bodies:
        lp, sim, _ = drawn(b, "cluttered, 12 strokes", rng)
        assert sim.kinds[1] == "neck"
        named.append(lp.parts[1] == ["head"] and 1 not in lp.ignored)
    assert np.mean(named) >= 0.8, named


def _arms_down(shared, n: int) -> np.ndarray:
    """Postures of the held-out motions with both hands hanging below the spine joint."""
    from sketchmo.core.library.scan import load_motion
    J = JOINT_INDEX
    out = []
    for m in HELD_OUT_MOTIONS:
        path = shared / "mocap" / "cmu" / m
        if path.is_file():
            b = load_motion(path).body
            down = (b[:, J["r_hand"], 1] < b[:, J["spine"], 1]) & (
                b[:, J["l_hand"], 1] < b[:, J["spine"], 1])
            out.append(b[np.flatnonzero(down)[:: max(int(down.sum()) // n, 1)][:n]])
    return np.concatenate(out)


@pytest.mark.slow
def test_merged_arms_hanging_by_the_sides_are_not_read_as_the_trunk(shared):
    # Seen from the side, both arms drawn in one stroke hang along the torso: a stroke
    # going down and back up, whose ends (the hands) are near the hips. It is no trunk.
    rng = np.random.default_rng(14)
    trunk_right = []
    for b in _arms_down(shared, 20):
        sim = simulate_posture(b, float(rng.choice([0.5, -0.5]) * np.pi + rng.normal(0, 0.2)),
                               rng, canvas=CANVAS, way=WAYS["merged arms+legs"])
        text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                         + [json.dumps(e) for e in sim.events])
        lp = label_posture(parse_stroke_log(text).postures[0], canvas=CANVAS)
        trunk_right.append("torso" in lp.parts[0] and sorted(lp.parts[1]) == ["left arm",
                                                                               "right arm"])
    # Measured: 79 of 80 (75 of 80 without the trunk fold prior).
    assert np.mean(trunk_right) >= 0.97, trunk_right
