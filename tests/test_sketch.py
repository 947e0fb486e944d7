"""Sketch labelling on hand-made stick figures: joints, corners, directions, bad input."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from sketchmo.core.model.body import JOINT_INDEX, JOINTS, LIMB_NAMES
from sketchmo.core.sketch.corners import (best_single_corner, bend_angle_deg, find_limb_corner,
                                   polyline_residuals, shortstraw)
from sketchmo.core.sketch.curves import resample as resample_polyline
from sketchmo.core.search.features import limb_directions
from sketchmo.core.sketch.label import SketchError, label_log, label_posture, sketch_settings
from sketchmo.core.sketch.settings import default_sketch_settings
from sketchmo.core.io.strokelog import Stroke, parse_stroke_log

CANVAS = (600, 600)
J = JOINT_INDEX

#: A clear stick figure (canvas px, y down): the joints someone means when drawing it.
FIGURE = {
    "head": (300, 80), "neck": (300, 140), "spine": (300, 220), "pelvis": (300, 300),
    "r_elbow": (240, 200), "r_hand": (180, 150),     # bent right arm (viewer's left)
    "l_elbow": (350, 200), "l_hand": (400, 260),     # straight left arm
    "r_knee": (260, 400), "r_foot": (280, 500),      # bent right leg
    "l_knee": (330, 400), "l_foot": (360, 500),      # straight left leg
}


def line(*points, step: float = 2.0, wobble: float = 0.0, seed: int = 0) -> np.ndarray:
    """Densely sampled polyline through ``points`` (as a hand would sample it)."""
    pts = resample_polyline(np.asarray(points, dtype=float), step)
    if wobble:
        pts = pts + np.random.default_rng(seed).normal(0.0, wobble, pts.shape)
    return pts


def figure_strokes(fig=FIGURE, **kw) -> list[np.ndarray]:
    f = {k: np.asarray(v, float) for k, v in fig.items()}
    return [
        line(f["head"], f["neck"], f["spine"], f["pelvis"], **kw),
        line(f["neck"], f["r_elbow"], f["r_hand"], **kw),
        line(f["neck"], f["l_elbow"], f["l_hand"], **kw),
        line(f["pelvis"], f["r_knee"], f["r_foot"], **kw),
        line(f["pelvis"], f["l_knee"], f["l_foot"], **kw),
    ]


def expected() -> np.ndarray:
    return np.array([FIGURE[n] for n in JOINTS], dtype=float)


def errors(lp) -> dict[str, float]:
    return {n: float(e) for n, e in zip(JOINTS, np.linalg.norm(lp.joints_px - expected(), axis=1))}


def test_clear_figure_joints_within_a_few_pixels():
    lp = label_posture(figure_strokes(), canvas=CANVAS)
    assert lp.ok and lp.usable and lp.warnings == []
    err = errors(lp)
    # Hands, feet, head, pelvis and the found corners: where they were drawn.
    for name in ("head", "neck", "pelvis", "r_elbow", "r_hand", "l_hand", "r_knee",
                 "r_foot", "l_foot", "spine"):
        assert err[name] < 3.0, (name, err[name])
    # Straight limbs: the elbow / knee is the arc-length midpoint (here the drawn one).
    assert lp.corner_found == {"right arm": True, "left arm": False, "right leg": True,
                               "left leg": False}
    np.testing.assert_allclose(lp.joints_px[J["l_elbow"]], [350, 200], atol=3)
    np.testing.assert_allclose(lp.joints_px[J["l_knee"]], [330, 400], atol=3)


def test_straight_limb_elbow_is_the_midpoint_even_if_drawn_unevenly():
    fig = dict(FIGURE, l_elbow=(310, 152))  # the "drawn" elbow is near the start ...
    strokes = figure_strokes(fig)
    lp = label_posture(strokes, canvas=CANVAS)
    # ... but the arm is straight, so the labeller can only take the midpoint.
    assert not lp.corner_found["left arm"]
    np.testing.assert_allclose(lp.joints_px[J["l_elbow"]], [350, 200], atol=3)


def test_directions_are_in_the_y_up_frame():
    lp = label_posture(figure_strokes(), canvas=CANVAS)
    d = dict(zip(LIMB_NAMES, lp.directions))
    np.testing.assert_allclose(d["neck-head"], [0, 1], atol=0.02)       # head is up
    np.testing.assert_allclose(d["pelvis-spine"], [0, 1], atol=0.02)
    assert d["r_knee-r_foot"][1] < -0.9                                  # foot is down
    yup = expected() * [1, -1]
    want, lengths = limb_directions(yup)
    cos = np.sum(want * lp.directions, axis=1)
    assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 2.0
    np.testing.assert_allclose(lp.lengths, lengths, rtol=0.05, atol=2)
    np.testing.assert_allclose(np.linalg.norm(lp.directions, axis=1), 1.0)
    # The y-up joints: y' = h - y.
    np.testing.assert_allclose(lp.joints_yup[:, 1], 600 - lp.joints_px[:, 1])


def test_torso_drawn_pelvis_to_head_still_labels_the_head():
    strokes = figure_strokes()
    strokes[0] = strokes[0][::-1]
    lp = label_posture(strokes, canvas=CANVAS)
    assert lp.ok
    assert errors(lp)["head"] < 3 and errors(lp)["pelvis"] < 3


def test_head_decided_by_the_limbs_not_by_drawing_order():
    # Upside-down figure (a handstand) drawn pelvis first: the arms' starts and the legs'
    # starts, not the drawing direction, say which end is the head.
    fig = {k: (x, 600 - y) for k, (x, y) in FIGURE.items()}
    strokes = figure_strokes(fig)
    strokes[0] = strokes[0][::-1]
    lp = label_posture(strokes, canvas=CANVAS)
    np.testing.assert_allclose(lp.joints_px[J["head"]], fig["head"], atol=3)
    np.testing.assert_allclose(lp.joints_px[J["pelvis"]], fig["pelvis"], atol=3)
    assert lp.directions[0][1] < -0.99   # neck→head points down in the y-up frame


def test_limbs_drawn_backwards_still_work():
    strokes = [s if i == 0 else s[::-1] for i, s in enumerate(figure_strokes())]
    lp = label_posture(strokes, canvas=CANVAS)
    assert lp.ok
    for name in ("r_hand", "l_hand", "r_foot", "l_foot", "r_elbow", "r_knee"):
        assert errors(lp)[name] < 3.0, name


def test_arm_hanging_along_the_torso_in_side_view():
    # Side view: both arms start at the same point and one hangs along the body, its hand
    # near the hip. The neck comes from the nearest torso point, the hand from distance.
    fig = dict(FIGURE, r_elbow=(300, 220), r_hand=(305, 290), l_elbow=(330, 210),
               l_hand=(360, 160))
    lp = label_posture(figure_strokes(fig), canvas=CANVAS)
    got = {n: lp.joints_px[J[n]] for n in ("neck", "r_hand", "head", "pelvis")}
    np.testing.assert_allclose(got["neck"], fig["neck"], atol=3)
    np.testing.assert_allclose(got["r_hand"], fig["r_hand"], atol=3)
    np.testing.assert_allclose(got["head"], fig["head"], atol=3)


def test_neck_where_the_line_between_the_arm_starts_crosses_the_torso():
    # Arms started off the torso on either side (front view, shoulders), lower than the
    # drawn neck: the neck is where the shoulder line crosses the torso.
    fig = {k: np.asarray(v, float) for k, v in FIGURE.items()}
    strokes = figure_strokes()
    strokes[1] = line((280, 150), fig["r_elbow"], fig["r_hand"])
    strokes[2] = line((322, 158), fig["l_elbow"], fig["l_hand"])
    lp = label_posture(strokes, canvas=CANVAS)
    np.testing.assert_allclose(lp.joints_px[J["neck"]], [300, 154], atol=1.5)
    # Spine: halfway by arc length from the neck to the pelvis.
    np.testing.assert_allclose(lp.joints_px[J["spine"]], [300, (154 + 300) / 2], atol=1.5)


def test_wobbly_figure_is_still_close():
    lp = label_posture(figure_strokes(wobble=1.0), canvas=CANVAS)
    assert lp.ok
    assert max(errors(lp)[n] for n in ("head", "pelvis", "r_hand", "l_foot")) < 4
    assert errors(lp)["r_elbow"] < 6 and errors(lp)["r_knee"] < 6


def test_accepts_stroke_objects_and_labels_a_whole_log():
    strokes = figure_strokes()
    evs = []
    t = 0.0
    for s in strokes:
        for i, (x, y) in enumerate(s):
            kind = "down" if i == 0 else ("up" if i == len(s) - 1 else "move")
            evs.append({"type": kind, "t": t, "x": float(x), "y": float(y), "p": 0.7})
            t += 0.005
    evs.append({"type": "next_posture", "t": t})
    import json
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": [600, 600]})]
                     + [json.dumps(e) for e in evs] * 2) + "\n"
    log = parse_stroke_log(text.replace('"t": ', '"t": ', 1))
    assert len(log.postures) == 2
    out = label_log(log)
    assert all(lp.ok for lp in out)
    assert errors(out[0])["r_hand"] < 3
    assert isinstance(log.postures[0][0], Stroke)


def _with(**changes):
    """The shipped [sketch] settings with ``changes`` (as a user's config file gives them)."""
    from sketchmo.core.config import default_config
    cfg = default_config()
    cfg["sketch"].update(changes)
    settings, notes = sketch_settings(cfg)
    assert notes == []
    return settings


def test_config_overrides_merge_over_the_defaults():
    assert default_sketch_settings().resample_px > 0
    assert _with(min_corner_deg=90.0).min_corner_deg == 90.0
    # A threshold above the elbow's bend turns it into the midpoint.
    lp = label_posture(figure_strokes(), _with(min_corner_deg=120.0), canvas=CANVAS)
    assert not lp.corner_found["right arm"]
    lp = label_posture(figure_strokes(), _with(corner_method="shortstraw"), canvas=CANVAS)
    assert lp.corner_found["right arm"] and errors(lp)["r_elbow"] < 4


def test_bad_settings_take_the_shipped_value_with_a_note():
    from sketchmo.core.config import default_config
    cfg = default_config()
    cfg["sketch"].update(corner_method="magic", resample_px=0.0, attach_sd="wide")
    settings, notes = sketch_settings(cfg)
    assert settings == default_sketch_settings()
    assert len(notes) == 3 and all(n.startswith("[sketch] ") and "\n" not in n for n in notes)
    with pytest.raises(TypeError):
        label_posture(figure_strokes(), {"min_corner_deg": 120.0}, canvas=CANVAS)


# -- rule-breaking input ------------------------------------------------------------------

def test_fewer_strokes_say_what_to_draw_and_match_on_the_rest():
    lp = label_posture(figure_strokes()[:4], canvas=CANVAS)
    assert lp.warnings[0] == "no left leg found"
    assert lp.missing == ["left leg"] and lp.reading_kind == "rule" and not lp.complete
    assert "matching on 9 of 11 limbs" in lp.warnings
    assert not lp.ok and lp.usable
    assert lp.present.tolist() == [True] * 9 + [False, False]
    assert np.isnan(lp.joints_px[J["l_foot"]]).all() and np.isnan(lp.joints_px[J["l_knee"]]).all()
    assert (lp.directions[~lp.present] == 0).all() and (lp.lengths[~lp.present] == 0).all()
    lp = label_posture(figure_strokes()[:2], canvas=CANVAS)
    assert lp.warnings[:3] == ["no left arm found", "no right leg found", "no left leg found"]


def test_no_strokes():
    lp = label_posture([], canvas=CANVAS)
    assert not lp.usable and "no strokes" in lp.warnings[0]
    assert np.isnan(lp.joints_px).all()


def test_extra_strokes_are_left_out_with_the_reason():
    strokes = figure_strokes() + [line((0, 0), (100, 100)), line((5, 5), (9, 90))]
    lp = label_posture(strokes, canvas=CANVAS)
    assert lp.ok and lp.reading_kind == "rule"
    assert lp.warnings == ["stroke 6 does not touch the figure: left out",
                           "stroke 7 does not touch the figure: left out"]
    assert lp.ignored == {5: lp.warnings[0], 6: lp.warnings[1]}
    assert lp.parts == [["head", "torso"], ["right arm"], ["left arm"], ["right leg"],
                        ["left leg"], [], []]


def _cleaned(strokes):
    from sketchmo.core.sketch.clean import clean_strokes
    return clean_strokes(strokes, default_sketch_settings(), 2.0, [])


def test_small_doodles_away_from_the_figure_are_not_cut_into_pieces():
    from sketchmo.core.sketch.pieces import away_from_figure
    zigzag = line((520, 120), (560, 160), (530, 180), (570, 200), (540, 230))
    far_pole = line((40, 60), (40, 560))                 # as big as the figure: not a doodle
    loose_arm = line((315, 150), (350, 200), (400, 260))  # 15 px off the neck: a limb
    strokes = figure_strokes()[:2] + [loose_arm] + figure_strokes()[3:] + [zigzag, far_pole]
    s = default_sketch_settings()
    size = 600.0
    assert away_from_figure(_cleaned(strokes), s.away_gap * size, s.away_extent * size) == {5}
    # Drawn in another order (read by inference), the doodle is left out and the figure
    # read as without it.
    order = [4, 0, 3, 1, 2]
    alone = label_posture([strokes[i] for i in order], canvas=CANVAS)
    with_doodle = label_posture([strokes[i] for i in order] + [zigzag], canvas=CANVAS)
    assert with_doodle.reading_kind == alone.reading_kind == "inferred"
    assert with_doodle.parts == alone.parts + [[]] and 5 in with_doodle.ignored
    np.testing.assert_allclose(with_doodle.joints_px, alone.joints_px)


@pytest.mark.parametrize("order", [[0, 1, 2, 3, 4, 5, 6], [3, 4, 0, 1, 2, 5, 6]])
def test_a_neck_line_under_a_head_circle_is_part_of_the_head(order):
    f = {k: np.asarray(v, float) for k, v in FIGURE.items()}
    centre, r = np.array([300.0, 85.0]), 30.0                # its bottom 25 px over the neck
    turn = np.linspace(np.pi / 2, np.pi / 2 + 2 * np.pi * 1.03, 40)
    circle = centre + r * np.stack([np.cos(turn), np.sin(turn)], axis=1)
    neck = line((300, 115), (301, 140))
    strokes = [circle, neck, line(f["neck"], f["spine"], f["pelvis"])] + figure_strokes()[1:]
    lp = label_posture([strokes[i] for i in order], canvas=CANVAS)
    at = order.index(1)
    assert lp.parts[at] == ["head"] and lp.ignored == {}, lp.warnings
    assert lp.parts[order.index(0)] == ["head"] and lp.parts[order.index(2)] == ["torso"]
    np.testing.assert_allclose(lp.joints_px[J["neck"]], FIGURE["neck"], atol=6)


def test_an_arms_up_vee_meets_a_trunk_poking_into_it_at_its_apex():
    """Arms raised at 45 degrees in one stroke of 7 mouse samples (from a kiosk session
    driven by xdotool), the trunk's top 19 px above the V's apex: the V was cut beside
    the apex, the neck fell to 45 % of the trunk and an elbow onto the shoulder."""
    vee = np.array([[223.6, 32.1], [249.3, 70.6], [275.0, 109.1], [300.6, 134.8],
                    [326.3, 109.1], [352.0, 70.6], [377.7, 32.1], [377.7, 32.1]])
    legs = [np.array([[300.6, 288.9], [326.3, 353.1], [345.6, 417.3], [355.9, 487.9]]),
            np.array([[300.6, 288.9], [275.0, 353.1], [258.3, 417.3], [248.0, 487.9]])]
    trunk = np.array([[300.6, 115.6], [300.6, 173.3], [300.6, 231.1], [300.6, 288.9]])
    lp = label_posture(legs + [trunk, vee], canvas=CANVAS)
    assert sorted(lp.parts[3]) == ["left arm", "right arm"]
    np.testing.assert_allclose(lp.joints_px[J["neck"]], vee[3], atol=4)
    for elbow, hand in (("r_elbow", "r_hand"), ("l_elbow", "l_hand")):
        middle = 0.5 * (vee[3] + lp.joints_px[J[hand]])
        assert np.linalg.norm(lp.joints_px[J[elbow]] - middle) < 10, elbow


@pytest.mark.parametrize("toes", [-1, 1])
def test_feet_drawn_as_little_level_strokes_end_the_legs_at_the_ankles(toes):
    """Bent legs ending in an L (a foot, 30 px): its turn is sharper than the knee's, so
    it took the knee's place and the shin was read level."""
    f = {k: np.asarray(v, float) for k, v in FIGURE.items()}
    strokes = figure_strokes()[:3] + [
        line(f["pelvis"], f["r_knee"], f["r_foot"], f["r_foot"] + (30 * toes, 0)),
        line(f["pelvis"], f["l_knee"], (330, 500), (330 + 30 * toes, 500))]
    lp = label_posture(strokes, canvas=CANVAS)
    assert lp.ok and lp.corner_found["right leg"]
    for joint, at in (("r_knee", f["r_knee"]), ("r_foot", f["r_foot"]), ("l_foot", (330, 500))):
        np.testing.assert_allclose(lp.joints_px[J[joint]], at, atol=5, err_msg=joint)


def test_hands_faces_and_hair_are_named_with_their_part():
    """Little circles for hands, eyes and a mouth in the head, hair on it: details of a
    part, not strokes "extra: the figure already has a head, torso, two arms and two
    legs". A ball beside the hand is still left out."""
    f = {k: np.asarray(v, float) for k, v in FIGURE.items()}
    centre, r = np.array([300.0, 110.0]), 30.0
    turn = np.linspace(np.pi / 2, np.pi / 2 + 2 * np.pi * 1.03, 40)
    ring = np.stack([np.cos(turn), np.sin(turn)], axis=1)
    head = centre + r * ring
    body = [line(f["neck"], f["spine"], f["pelvis"])] + figure_strokes()[1:]
    hands = [f["r_hand"] + 8 * ring + (-6, -6), f["l_hand"] + 8 * ring + (6, 6)]
    face = [np.array([[290.0, 102], [291, 103]]), np.array([[310.0, 102], [311, 103]]),
            line((288, 118), (300, 126), (312, 118))]
    hair = [line((290, 82), (285, 64)), line((300, 80), (300, 62))]
    ball = f["l_hand"] + 25 * ring + (40, 10)
    lp = label_posture([head] + body + hands + face + hair + [ball], canvas=CANVAS)
    assert lp.parts[6:8] == [["right arm"], ["left arm"]]
    assert lp.parts[8:13] == [["head"]] * 5
    assert lp.parts[13] == [] and list(lp.ignored) == [13], lp.warnings


def test_zero_length_and_too_short_strokes():
    strokes = figure_strokes()
    strokes[2] = np.array([[300.0, 140.0]] * 4)          # a dot
    strokes[4] = line((300, 300), (303, 302))             # 4 px < 1 % of the diagonal
    lp = label_posture(strokes, canvas=CANVAS)
    assert "stroke 3 is too short to be a part (at least 8 px): left out" in lp.warnings
    assert "stroke 5 is too short to be a part (at least 8 px): left out" in lp.warnings
    assert lp.present.sum() == 7 and lp.missing == ["left arm", "left leg"]
    assert "no left arm found" in lp.warnings and "matching on 7 of 11 limbs" in lp.warnings
    # The right arm alone still gives the neck.
    np.testing.assert_allclose(lp.joints_px[J["neck"]], FIGURE["neck"], atol=3)


def test_nan_coordinates_are_dropped_and_reported():
    strokes = figure_strokes()
    strokes[1] = strokes[1].copy()
    strokes[1][[3, 10]] = np.nan
    strokes[3] = np.full((6, 2), np.nan)
    lp = label_posture(strokes, canvas=CANVAS)
    assert "stroke 2: 2 samples with invalid coordinates left out" in lp.warnings
    assert "stroke 4 has no usable samples: draw it again" in lp.warnings
    assert errors(lp)["r_hand"] < 3
    assert lp.present.sum() == 9


def test_missing_torso_still_matches_the_limbs():
    lp = label_posture([np.zeros((1, 2))] + figure_strokes()[1:], canvas=CANVAS)
    assert lp.present.tolist() == [False] * 3 + [True] * 8
    assert np.isnan(lp.joints_px[J["head"]]).all()
    np.testing.assert_allclose(lp.joints_px[J["pelvis"]], FIGURE["pelvis"], atol=3)
    np.testing.assert_allclose(lp.joints_px[J["neck"]], FIGURE["neck"], atol=3)
    assert "no torso found" in lp.warnings and "matching on 8 of 11 limbs" in lp.warnings


def test_no_arms_puts_the_neck_at_a_fraction_of_the_torso():
    strokes = figure_strokes()
    lp = label_posture([strokes[0], [], [], strokes[3], strokes[4]],
                       _with(neck_fraction=0.25), canvas=CANVAS)
    assert any("no arms" in m for m in lp.warnings)
    np.testing.assert_allclose(lp.joints_px[J["neck"]], [300, 80 + 0.25 * 220], atol=2)


def test_arms_from_the_top_of_the_torso_ask_for_the_head():
    fig = dict(FIGURE, neck=(300, 80))
    strokes = figure_strokes(fig)
    strokes[0] = line((300, 80), (300, 300))
    lp = label_posture(strokes, canvas=CANVAS)
    assert any("draw the head too" in m for m in lp.warnings)
    assert "no head found" in lp.warnings
    assert not lp.present[0] and lp.present[1:].all()


def test_limbs_far_from_the_trunk_are_warned_about():
    strokes = figure_strokes()
    strokes[2] = line((450, 150), (500, 200), (550, 260))
    strokes[4] = line((420, 420), (430, 500))
    lp = label_posture(strokes, canvas=CANVAS)
    assert any(m.startswith("stroke 3 (left arm) starts far from the torso") for m in lp.warnings)
    assert any(m.startswith("stroke 5 (left leg) starts far from the pelvis") for m in lp.warnings)
    assert lp.ok   # still labelled


def test_not_strokes_at_all_is_an_error():
    with pytest.raises(SketchError):
        label_posture("torso")
    with pytest.raises(SketchError):
        label_posture([np.zeros((3, 3, 3))])


def test_without_canvas_uses_the_figure_size():
    lp = label_posture(figure_strokes())
    assert lp.ok and lp.canvas is None
    np.testing.assert_allclose(lp.joints_yup[:, 1], -lp.joints_px[:, 1])


def test_labelling_is_fast():
    import time
    strokes = figure_strokes(wobble=0.5)
    t = time.perf_counter()
    for _ in range(20):
        label_posture(strokes, canvas=CANVAS)
    assert (time.perf_counter() - t) / 20 < 0.05   # interactive: well under 50 ms


# -- corner finders -----------------------------------------------------------------------

def test_shortstraw_finds_the_corners_of_a_polyline():
    pts = line((0, 0), (100, 0), (100, 100), (0, 100), step=1.0)
    rs, corners = shortstraw(pts)
    found = rs[corners]
    for want in ([0, 0], [100, 0], [100, 100], [0, 100]):
        assert np.min(np.linalg.norm(found - want, axis=1)) < 4
    assert len(corners) == 4
    rs, corners = shortstraw(line((0, 0), (200, 3), step=1.0))
    assert len(corners) == 2  # a line has only its ends


def test_single_corner_and_bend_threshold():
    pts = line((0, 0), (100, 0), (130, 60), step=2.0)
    k = best_single_corner(pts)
    np.testing.assert_allclose(pts[k], [100, 0], atol=2)
    assert bend_angle_deg(pts[0], pts[k], pts[-1]) == pytest.approx(63.4, abs=1)
    assert find_limb_corner(pts, min_bend_deg=70) is None
    assert find_limb_corner(line((0, 0), (100, 1), (200, 0))) is None
    # A hairpin (hand folded back to the shoulder): the corner is the far point.
    hp = line((0, 0), (100, 0), (20, 8))
    np.testing.assert_allclose(hp[find_limb_corner(hp)], [100, 0], atol=3)
    assert np.isinf(polyline_residuals(pts)[[0, -1]]).all()
    assert find_limb_corner(pts[:2]) is None
    with pytest.raises(ValueError):
        find_limb_corner(pts, method="magic")


def test_absurd_coordinates_are_invalid_not_overflow():
    strokes = figure_strokes()
    strokes[1] = strokes[1] * 1e200
    lp = label_posture(strokes, canvas=CANVAS)
    assert any(m.startswith("stroke 2:") and "invalid coordinates" in m
               for m in lp.warnings)
    assert np.isfinite(lp.directions).all() and lp.present.sum() == 9


coords = st.one_of(st.floats(min_value=-50, max_value=700),
                   st.sampled_from([float("nan"), float("inf"), 300.0, 300.5]))
stroke_st = st.lists(st.tuples(coords, coords), min_size=0, max_size=40).map(
    lambda pts: np.asarray(pts, dtype=float).reshape(-1, 2))


@pytest.mark.slow
@settings(max_examples=100, deadline=None)
@given(st.lists(stroke_st, min_size=0, max_size=7))
def test_any_scribble_labels_without_raising(strokes):
    lp = label_posture(strokes, canvas=CANVAS)
    assert lp.joints_px.shape == (12, 2) and lp.directions.shape == (11, 2)
    assert np.isfinite(lp.directions).all() and np.isfinite(lp.lengths).all()
    np.testing.assert_allclose(np.linalg.norm(lp.directions[lp.present], axis=1), 1.0)
    assert (lp.directions[~lp.present] == 0).all()
    assert all(isinstance(m, str) and "\n" not in m for m in lp.warnings)


# -- cleaning and corner finding agree with their definitions -------------------------

def _thin_one_by_one(xy: np.ndarray, gap: float) -> np.ndarray:
    """thin() as specified: each sample against the last kept one; the end replaces the
    sample before it (or is dropped if it sits on the only other kept one, the start)."""
    keep = np.zeros(len(xy), dtype=bool)
    if len(xy) == 0:
        return keep
    last = 0
    keep[0] = True
    for i in range(1, len(xy)):
        if np.abs(xy[i] - xy[last]).sum() >= gap:
            keep[i], last = True, i
    if len(xy) > 1 and not keep[-1]:
        j = np.flatnonzero(keep)[-1]
        if j > 0:
            keep[j] = False
        keep[-1] = np.linalg.norm(xy[-1] - xy[0]) > 1e-6 or j > 0
    return keep


#: Pen paths: tablet steps, and mouse steps of whole and half pixels (exactly a gap apart).
step_st = st.one_of(st.floats(-3, 3), st.sampled_from([-1.0, -0.5, 0.0, 0.5, 1.0, 2.0]))
walk_st = st.lists(st.tuples(step_st, step_st), min_size=0, max_size=60).map(
    lambda steps: np.cumsum(np.asarray(steps, dtype=float).reshape(-1, 2), axis=0))


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(walk_st, st.sampled_from([0.5, 1.0, 2.5]))
def test_thin_keeps_what_the_sample_by_sample_rule_keeps(xy, gap):
    from sketchmo.core.sketch.clean import thin
    np.testing.assert_array_equal(thin(xy, gap), _thin_one_by_one(xy, gap))


@pytest.mark.slow
@settings(max_examples=200, deadline=None)
@given(st.lists(walk_st, min_size=0, max_size=5), st.sampled_from([0.5, 1.0, 2.5]))
@example([np.zeros((2, 2)), np.zeros((0, 2))], 1.0)      # an end dropped, then no samples
def test_thinning_strokes_together_thins_each_as_alone(xys, gap):
    from sketchmo.core.sketch.clean import thin_all
    masks = thin_all(xys, gap)
    assert len(masks) == len(xys)
    for xy, mask in zip(xys, masks):
        np.testing.assert_array_equal(mask, _thin_one_by_one(xy, gap))


@pytest.mark.parametrize("passes", [0, 2])
def test_cleaned_strokes_are_thinned_then_resampled_evenly(passes):
    from sketchmo.core.sketch.clean import MAX_POINTS, clean_strokes, smooth, thin
    from sketchmo.core.sketch.curves import resample
    cfg = _with(smoothing_passes=passes)
    strokes = figure_strokes(wobble=0.7) + [np.array([[10.0, 10.0], [10.2, 10.1]])]
    cleaned = clean_strokes(strokes, cfg, 5.0, [])
    assert cleaned[-1].is_dot and not any(c.is_dot for c in cleaned[:-1])
    for xy, c in zip(strokes[:-1], cleaned):
        raw = xy[thin(xy, cfg.min_sample_gap_px)]
        np.testing.assert_array_equal(c.raw, raw)
        np.testing.assert_allclose(c.pts, resample(smooth(raw, passes), cfg.resample_px,
                                                   MAX_POINTS), atol=1e-9)
        assert c.length == pytest.approx(np.linalg.norm(np.diff(c.pts, axis=0), axis=1).sum())
        # The pen's own ends, evenly resampled in between.
        np.testing.assert_array_equal(c.pts[[0, -1]], raw[[0, -1]])
        gaps = np.linalg.norm(np.diff(c.pts, axis=0), axis=1)
        assert gaps.max() <= cfg.resample_px + 1e-9


def test_self_crossings_are_where_a_polyline_passes_a_point_twice():
    from sketchmo.core.sketch.curves import arc_length, points_at, self_crossings
    t = np.linspace(0.25 * np.pi, 2.25 * np.pi, 201)  # a lemniscate begun on a loop
    d = 1 + np.sin(t) ** 2
    eight = np.stack([100 * np.cos(t) / d, 100 * np.sin(t) * np.cos(t) / d], axis=1)
    s = arc_length(eight)
    (first, second), = self_crossings(eight)
    np.testing.assert_allclose(points_at(eight, s, np.array([first, second])), 0.0, atol=0.5)
    assert first < second and second - first == pytest.approx(s[-1] / 2, rel=0.02)
    # A polyline that never crosses itself, and one whose neighbouring segments only touch.
    assert len(self_crossings(np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float))) == 0
    zigzag = np.array([[0, 0], [1, 1], [2, 0], [3, 1]], float)
    assert len(self_crossings(zigzag)) == 0


def test_limb_corners_are_the_best_fitting_corner_of_all():
    """The limbs' corners (a long limb searched coarse to fine) are the best-fitting
    start-corner-end polyline over every interior point, where it bends enough."""
    from sketchmo.core.sketch.corners import find_limb_corners
    rng = np.random.default_rng(5)
    limbs = []
    for n_limb in range(40):
        bend = rng.uniform(-2.5, 2.5)
        a, b = rng.uniform(30, 160, 2)
        corner = np.array([a, 0.0])
        end = corner + b * np.array([np.cos(bend), np.sin(bend)])
        limbs.append(line((0, 0), corner, end, step=4.0, wobble=rng.uniform(0, 1.5),
                          seed=n_limb))
    limbs += [limbs[0][:2], limbs[1][:3]]              # too short / one interior point
    every_point = []
    for p in limbs:
        k = best_single_corner(p)
        every_point.append(k if k is not None and bend_angle_deg(p[0], p[k], p[-1]) >= 15.0
                           else None)
    assert find_limb_corners(limbs, min_bend_deg=15.0) == every_point
    assert [find_limb_corner(p, method="polyline", min_bend_deg=15.0) for p in limbs] == every_point
    assert sum(k is not None for k in every_point) > 20
    assert max(len(p) for p in limbs) > 40              # some searched coarse to fine


def test_labelling_needs_no_scipy():
    """scipy.interpolate cost 0.15 s of a one-log CLI start; labelling is numpy only."""
    import subprocess
    import sys
    code = ("import sys, numpy as np\n"
            "from sketchmo.core.sketch.label import label_posture\n"
            "s = [np.array([[0, 0], [0, 100.]]), np.array([[0, 20], [-40, 60.]]),\n"
            "     np.array([[0, 20], [40, 60.]]), np.array([[0, 100], [-30, 180.]]),\n"
            "     np.array([[0, 100], [30, 180.]])]\n"
            "assert label_posture(s, canvas=(600, 600)).ok\n"
            "print(sorted(m for m in sys.modules if m.startswith('scipy')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"


def _prior_by_hand(name: str, v: float, cap: float) -> float:
    """A prior's histogram read directly: the bin of v is floor((v - lo) / (hi - lo) *
    bins), clamped, its cost capped."""
    from sketchmo.core.sketch.priors_table import PRIORS
    h = PRIORS[name]
    bins = len(h["cost"])
    k = min(max(int((v - h["lo"]) / (h["hi"] - h["lo"]) * bins), 0), bins - 1)
    return min(h["cost"][k], cap)


def test_prior_costs_are_each_histogram_looked_up():
    """prior_cost (the reader's array lookup) against each histogram read directly."""
    from sketchmo.core.sketch.priors_table import PRIORS
    from sketchmo.core.sketch.scoring import prior_cost

    rng = np.random.default_rng(3)
    cap = 4.0
    for n in PRIORS:
        x = rng.uniform(PRIORS[n]["lo"] - 1.0, PRIORS[n]["hi"] + 1.0, (7, 5))
        got = prior_cost(n, x, cap)
        assert got.shape == x.shape
        for v, c in zip(x.ravel(), got.ravel()):
            assert c == _prior_by_hand(n, v, cap)


def test_points_on_the_trunk_equal_the_distance_to_every_segment():
    """The reader's box-pruned "within tol of the trunk" test against the distance from
    each point to every segment of each trunk (points near the boundary left out)."""
    from sketchmo.core.sketch.scoring import on_trunk

    rng = np.random.default_rng(5)
    trunks = np.cumsum(rng.normal(0.0, 20.0, (9, 12, 2)), axis=1) + 300.0     # (T, M, 2)
    qs = rng.uniform(200.0, 400.0, (60, 2))
    tol = 15.0
    a, b = trunks[:, None, :-1], trunks[:, None, 1:]                          # (T, 1, M-1, 2)
    d = b - a
    u = np.clip(((qs[None, :, None] - a) * d).sum(-1) / (d * d).sum(-1), 0.0, 1.0)
    dist = np.linalg.norm(qs[None, :, None] - (a + u[..., None] * d), axis=-1).min(axis=2)
    got = on_trunk(qs, trunks, tol)
    clear = np.abs(dist - tol) > 1e-6
    assert got.shape == (9, 60) and clear.mean() > 0.99
    assert 0 < (dist < tol).sum() < dist.size           # both answers occur
    assert np.array_equal(got[clear], (dist < tol)[clear])


def _limb_cost_by_hand(trunk: np.ndarray, root: np.ndarray, far: np.ndarray, length: float,
                      as_arm: bool, reverse: float, settings) -> float:
    """One run's cost as an arm or a leg of one trunk, from its definition: its root's
    squared distance from where it belongs (an arm: the trunk; a leg: the pelvis) in
    attach_sd trunk lengths, plus the priors of where it meets the trunk (arms), which way
    it points against the trunk's pelvis -> head direction, and its length (that one capped
    at length_prior_cap)."""
    from sketchmo.core.sketch.curves import nearest_on_polyline

    cap, sd = settings.prior_cost_cap, settings.attach_sd
    L = max(float(np.linalg.norm(np.diff(trunk, axis=0), axis=1).sum()), 1e-6)
    up = trunk[0] - trunk[-1]
    up = up / max(float(np.linalg.norm(up)), 1e-9)
    v = far - root
    cos_up = float(v @ up) / max(float(np.linalg.norm(v)), 1e-9)
    log_len = np.log(max(length / L, 1e-6))
    if as_arm:
        d, s = nearest_on_polyline(root, trunk)
        return ((d / L / sd) ** 2 + _prior_by_hand("neck_frac", s / L, cap)
                + _prior_by_hand("cos_arm", cos_up, cap)
                + _prior_by_hand("log_arm", log_len, min(cap, settings.length_prior_cap))
                + reverse)
    d = float(np.linalg.norm(root - trunk[-1]))
    return ((d / L / sd) ** 2 + _prior_by_hand("cos_leg", -cos_up, cap)
            + _prior_by_hand("log_leg", log_len, min(cap, settings.length_prior_cap)) + reverse)


def test_distinct_rows_are_numpys_unique_rows_in_first_come_order():
    """Run ends shared by runs of consecutive pieces are measured once: the distinct rows
    are np.unique's (as a set), first come first, and each row maps back to its own."""
    from sketchmo.core.sketch.curves import distinct_rows

    rng = np.random.default_rng(5)
    points = rng.uniform(0.0, 600.0, (9, 2))
    rows = points[rng.integers(0, 9, 30)]                      # each point several times
    distinct, which = distinct_rows(rows)
    assert np.array_equal(distinct[which], rows)
    assert np.array_equal(np.unique(distinct, axis=0), np.unique(rows, axis=0))
    assert len(distinct) == len(np.unique(rows, axis=0))
    firsts = [int(np.flatnonzero((rows == d).all(axis=1))[0]) for d in distinct]
    assert firsts == sorted(firsts)
    distinct, which = distinct_rows(np.zeros((0, 3)))
    assert distinct.shape == (0, 3) and which.shape == (0,)


def test_limbs_ruled_out_before_the_return_fit_have_no_return_to_cut():
    """A limb touching the figure at both ends is read without a return only if it turns
    back; the corner fit is skipped for one that cannot (every step within half the
    turn of their mean direction). Skipped or not, the cuts are the fit's, either way
    round: limbs bent from straight to folded, with and without a foot brought back."""
    from sketchmo.core.sketch.curves import resample_count
    from sketchmo.core.sketch.pieces import (_RETURN_POINTS, _cut_at_foot, _may_turn_back,
                                             _two_corner_fit, _without_return_either_way)

    rng = np.random.default_rng(3)
    turn, min_return = 60.0, 12.0
    skipped = 0
    for trial in range(200):
        knee = np.radians(rng.uniform(0.0, 150.0)) * rng.choice([-1.0, 1.0])
        hip = np.array([300.0, 200.0])
        at_knee = hip + 90.0 * np.array([0.0, 1.0])
        foot = at_knee + 80.0 * np.array([np.sin(knee), np.cos(knee)])
        points = [hip, at_knee, foot]
        if trial % 3 == 0:                      # the foot brought back towards the knee
            points.append(foot + rng.uniform(20.0, 60.0) * (at_knee - foot) / 80.0)
        pts = line(*points, wobble=rng.uniform(0.0, 1.5), seed=trial)
        q = resample_count(pts, _RETURN_POINTS)
        i, j = _two_corner_fit(q)
        last = _RETURN_POINTS - 1
        fitted = [_cut_at_foot(pts, q, i, j, min_return, turn),
                  _cut_at_foot(pts[::-1], q[::-1], last - j, last - i, min_return, turn)]
        got = _without_return_either_way(pts, min_return, turn)
        assert [c is None for c in got] == [c is None for c in fitted]
        assert all(np.array_equal(a, b) for a, b in zip(got, fitted) if a is not None)
        skipped += not _may_turn_back(q, turn)
    assert 20 < skipped < 180


def test_limb_costs_are_their_definition():
    """The reader's limb costs, all runs of all trunks at once, against each one worked
    out from its definition: drawn trunks both ways, runs near and far from them, short and
    long (every prior clamped at one end or the other somewhere), rooted at either end."""
    from sketchmo.core.sketch.curves import resample_count
    from sketchmo.core.sketch.scoring import limb_costs

    cfg = default_sketch_settings()
    rng = np.random.default_rng(11)
    for trial in range(20):
        trunk = line((300, 80), (300 + rng.normal(0, 30), 200), (300, 300), wobble=0.7,
                     seed=trial)
        trunks = np.stack([resample_count(trunk, 12), resample_count(trunk[::-1], 12)])
        n_runs = int(rng.integers(1, 7))
        ends = rng.uniform(0.0, 600.0, (n_runs, 2, 2))
        lengths = rng.uniform(1.0, 800.0, n_runs)
        arm, leg = limb_costs(trunks, ends, lengths, cfg)
        assert arm.shape == leg.shape == (2, n_runs, 2)
        for t in range(2):
            for r in range(n_runs):
                for k, reverse in ((0, 0.0), (1, cfg.reverse_limb_cost)):
                    for got, as_arm in ((arm, True), (leg, False)):
                        want = _limb_cost_by_hand(trunks[t], ends[r, k], ends[r, 1 - k],
                                                  lengths[r], as_arm, reverse, cfg)
                        assert got[t, r, k] == pytest.approx(want, rel=1e-9, abs=1e-9)
