"""The sketch simulator, and the labeller measured on simulated drawings of real postures."""
from __future__ import annotations

import numpy as np
import pytest

from sketchmo.core.model.body import JOINT_INDEX, figure_height
from sketchmo.core.search.features import limb_directions, project_views, view_bases
from sketchmo.core.testing.simulate import (azimuth_basis, example_postures, project_azimuth,
                                    simulate_log, simulate_posture, simulate_posture_events,
                                    simulate_session, write_simulated_log)
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.io.strokelog import parse_stroke_log, read_stroke_log

CANVAS = (600, 600)
#: A spread of CMU motions (walk, run, jump, dance, boxing, acrobatics, ...).
CMU_MOTIONS = ("02/02_01.amc", "02/02_05.amc", "05/05_02.amc", "09/09_01.amc",
               "14/14_06.amc", "16/16_01.amc", "49/49_02.amc", "49/49_06.amc", "127/127_05.amc")


def strokes_of(events: list[dict]) -> list[list]:
    """Postures (lists of strokes) as the reader sees them."""
    import json
    text = json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)}) + "\n" + \
        "\n".join(json.dumps(e) for e in events) + "\n"
    log = parse_stroke_log(text)
    assert log.warnings == []
    return log.postures


def score(postures3d: np.ndarray, noise: float, seed: int, **kw):
    """Labelling error of simulated drawings: joint error (% of figure height, all joints)
    and direction error (degrees, limbs drawn >= 5 % of the figure height long)."""
    rng = np.random.default_rng(seed)
    az = rng.uniform(0, 2 * np.pi, len(postures3d))
    events, sims = simulate_session(postures3d, az, rng, noise=noise, canvas=CANVAS, **kw)
    joint_err, dir_err, not_ok = [], [], []
    for strokes, sim in zip(strokes_of(events), sims):
        lp = label_posture(strokes, canvas=CANVAS)
        if not lp.ok:
            not_ok.append(lp.warnings)
        h = figure_height(sim.joints_px)
        joint_err.append(np.linalg.norm(lp.joints_px - sim.joints_px, axis=1) / h * 100)
        d, length = limb_directions(sim.joints_px * [1, -1])
        cos = np.clip(np.sum(d * lp.directions, axis=1), -1, 1)
        e = np.degrees(np.arccos(cos))
        dir_err.append(np.where(length > 0.05 * h, e, np.nan))
    # A sloppy (noise 2) drawing now and then starts its arms at the very top of the torso,
    # which no labeller can read as a head (the old one did not either).
    assert len(not_ok) <= max(1, len(sims) // 50), not_ok
    return np.asarray(joint_err), np.asarray(dir_err)


# -- projection ---------------------------------------------------------------------------

def test_azimuth_projection_matches_the_index_views():
    pts = np.random.default_rng(0).normal(size=(12, 3))
    views = project_views(pts, 8)
    for k in range(8):
        a = 2 * np.pi * k / 8
        np.testing.assert_allclose(azimuth_basis(a), view_bases(8)[k], atol=1e-12)
        np.testing.assert_allclose(project_azimuth(pts, a), views[k], atol=1e-12)


def test_front_view_has_no_mirroring():
    pose = example_postures()[1]             # arms out, facing +Z, right hand at -X
    j2 = project_azimuth(pose, 0.0)
    assert j2[JOINT_INDEX["r_hand"], 0] < j2[JOINT_INDEX["l_hand"], 0]   # viewer's left
    j2 = project_azimuth(pose, np.pi)        # from behind: right hand on the right
    assert j2[JOINT_INDEX["r_hand"], 0] > j2[JOINT_INDEX["l_hand"], 0]


# -- the drawing ----------------------------------------------------------------------------

def test_events_are_a_valid_posture_drawn_in_rule_order():
    pose = example_postures()[2]
    sim = simulate_posture(pose, 0.7, np.random.default_rng(3), noise=1.0, canvas=CANVAS)
    kinds = [e["type"] for e in sim.events]
    assert kinds.count("down") == 5 and kinds.count("up") == 5
    assert set(kinds) <= {"down", "move", "up"}
    t = np.array([e["t"] for e in sim.events])
    assert np.all(np.diff(t) >= 0)
    xy = np.array([[e["x"], e["y"]] for e in sim.events])
    assert (xy >= 0).all() and (xy[:, 0] <= CANVAS[0]).all() and (xy[:, 1] <= CANVAS[1]).all()
    p = np.array([e["p"] for e in sim.events])
    assert (p > 0).all() and (p <= 1).all()
    (strokes,) = strokes_of(sim.events)
    assert len(strokes) == 5
    # Torso from the head, limbs from the trunk, in the rules' order.
    j = sim.joints_px
    h = figure_height(j)
    starts = [s.xy[0] for s in strokes]
    assert np.linalg.norm(starts[0] - j[JOINT_INDEX["head"]]) < 0.1 * h
    for s, end in zip(strokes[1:], ("r_hand", "l_hand", "r_foot", "l_foot")):
        assert np.linalg.norm(s.xy[-1] - j[JOINT_INDEX[end]]) < 0.1 * h
    # Figure fitted to the canvas: 55-80 % of it in its larger relative extent.
    extent = (j.max(axis=0) - j.min(axis=0)) / np.asarray(CANVAS)
    assert 0.5 < extent.max() < 0.85


def test_sampling_rate_and_pressure_ramps():
    sim = simulate_posture(example_postures()[0], 0.0, np.random.default_rng(5), noise=1.0)
    (strokes,) = strokes_of(sim.events)
    for s in strokes:
        dt = np.median(np.diff(s.t))
        assert 1 / 210 <= dt <= 1 / 95
        mid = s.p[len(s.p) // 2]
        assert s.p[0] < mid and s.p[-1] < mid
        # The pen slows down at the ends: first and last steps are shorter than the middle.
        step = np.linalg.norm(np.diff(s.xy, axis=0), axis=1)
        assert step[0] < np.median(step) and step[-1] < np.median(step)


def test_deterministic_for_a_seed_and_noise_changes_the_drawing():
    pose = example_postures()[3]
    a = simulate_posture_events(pose, 1.0, np.random.default_rng(9), noise=1.0)
    b = simulate_posture_events(pose, 1.0, np.random.default_rng(9), noise=1.0)
    c = simulate_posture_events(pose, 1.0, np.random.default_rng(10), noise=1.0)
    assert a == b and a != c


def test_zero_noise_draws_the_exact_projection():
    pose = example_postures()[4]
    sim = simulate_posture(pose, 0.4, np.random.default_rng(1), noise=0.0)
    np.testing.assert_allclose(sim.joints_px, sim.true_px)
    # Straight-limbed projection up to the canvas fit (scale, flip, shift).
    j2 = project_azimuth(pose, 0.4)
    d_px, _ = limb_directions(sim.joints_px * [1, -1])
    d_3d, _ = limb_directions(j2)
    np.testing.assert_allclose(d_px, d_3d, atol=1e-9)


def test_mouse_mode_and_reversed_strokes():
    sim = simulate_posture(example_postures()[0], 0.0, np.random.default_rng(2), noise=1.0,
                           mouse=True, reverse_torso=1.0, reverse_limbs=1.0)
    xy = np.array([[e["x"], e["y"]] for e in sim.events])
    assert np.all(xy == np.round(xy)) and all(e["p"] == 1.0 for e in sim.events)
    (strokes,) = strokes_of(sim.events)
    h = figure_height(sim.joints_px)
    assert np.linalg.norm(strokes[0].xy[0] - sim.joints_px[JOINT_INDEX["pelvis"]]) < 0.1 * h
    assert np.linalg.norm(strokes[1].xy[0] - sim.joints_px[JOINT_INDEX["r_hand"]]) < 0.1 * h


def test_session_and_log_file(tmp_path):
    poses = example_postures()
    events = simulate_log(poses, 0.5, np.random.default_rng(0), noise=0.5)
    assert sum(e["type"] == "next_posture" for e in events) == len(poses)
    sims = write_simulated_log(tmp_path / "sim.jsonl", poses[:3], [0.0, 1.0, 2.0],
                               np.random.default_rng(0), canvas=(800, 500))
    log = read_stroke_log(tmp_path / "sim.jsonl")
    assert log.canvas == (800, 500) and log.warnings == []
    assert len(log.postures) == len(sims) == 3
    assert all(len(p) == 5 for p in log.postures)


def test_bad_posture_is_refused():
    with pytest.raises(ValueError):
        simulate_posture(np.zeros((11, 3)), 0.0, np.random.default_rng(0))
    bad = example_postures()[0].copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError):
        simulate_posture(bad, 0.0, np.random.default_rng(0))


# -- labelling accuracy on simulated drawings -------------------------------------------------

def test_hand_made_postures_zero_noise_is_nearly_exact():
    joint_err, dir_err = score(np.repeat(example_postures(), 5, axis=0), 0.0, seed=1)
    assert np.nanmedian(dir_err) < 0.5
    assert np.nanpercentile(dir_err, 95) < 5.0
    assert np.median(joint_err) < 0.5


@pytest.fixture(scope="module")
def cmu_postures(shared) -> np.ndarray:
    """120 random frames of real CMU motions (12-joint bodies, metres, Y up)."""
    from sketchmo.core.library.scan import load_motion
    rng = np.random.default_rng(2014)
    bodies = [load_motion(shared / "mocap" / "cmu" / rel).body for rel in CMU_MOTIONS
              if (shared / "mocap" / "cmu" / rel).is_file()]
    assert len(bodies) >= 4, "too few CMU motions found"
    which = rng.integers(len(bodies), size=120)
    picks = [bodies[i][rng.integers(len(bodies[i]))] for i in which]
    return np.asarray(picks)


@pytest.mark.slow
def test_real_postures_zero_noise(cmu_postures):
    joint_err, dir_err = score(cmu_postures, 0.0, seed=3)
    # The remaining error is the rules' own: the spine at the torso's arc midpoint (the
    # imported CMU spine sits 2/3 of the way down) and slightly bent limbs read straight.
    assert np.nanmedian(dir_err) < 0.6
    assert np.nanpercentile(dir_err, 90) < 3.0
    assert np.median(joint_err) < 0.3
    assert np.percentile(joint_err, 90) < 5.0


@pytest.mark.parametrize("noise, dir_median, dir_p90, joint_median", [
    (0.5, 1.6, 4.5, 1.2),
    (1.0, 3.0, 9.0, 2.5),
    (2.0, 6.0, 20.0, 4.0),
])
@pytest.mark.slow
def test_real_postures_with_noise(cmu_postures, noise, dir_median, dir_p90, joint_median):
    joint_err, dir_err = score(cmu_postures, noise, seed=4, reverse_torso=0.3,
                               reverse_limbs=0.2)
    assert np.nanmedian(dir_err) < dir_median
    assert np.nanpercentile(dir_err, 90) < dir_p90
    assert np.median(joint_err) < joint_median
    # Wrong-way labels (a hand read as the shoulder, the head as the pelvis) are rare.
    assert np.mean(dir_err[np.isfinite(dir_err)] > 90) < 0.01


# -- drawing styles and the matrix's ways ------------------------------------------------------

from sketchmo.core.testing.drawing_styles import (STYLES, Cartoon, Sparse, Tremor,  # noqa: E402
                                                  chaikin)
from sketchmo.core.testing.drawing_ways import MATRIX_WAYS  # noqa: E402


def drawn_strokes(events: list[dict]) -> list[dict]:
    """Per stroke: its samples (n, 2), times (n,) and pressures (n,)."""
    out = []
    for e in events:
        if e["type"] == "down":
            cur = []
        cur.append(e)
        if e["type"] == "up":
            out.append({k: np.array([[s["x"], s["y"]] for s in cur] if k == "xy" else
                                    [s[k] for s in cur]) for k in ("xy", "t", "p")})
    return out


def distance_to_polyline(poly: np.ndarray, p: np.ndarray) -> float:
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(((p - a) * ab).sum(axis=1) / np.maximum((ab * ab).sum(axis=1), 1e-12), 0, 1)
    return float(np.linalg.norm(a + t[:, None] * ab - p, axis=1).min())


def test_clean_style_is_the_plain_simulator():
    pose = example_postures()[2]
    for way in MATRIX_WAYS.values():
        plain = simulate_posture(pose, 0.8, np.random.default_rng(4), way=way)
        clean = simulate_posture(pose, 0.8, np.random.default_rng(4), way=way,
                                 style=STYLES["clean"])
        assert plain.events == clean.events
        np.testing.assert_array_equal(plain.joints_px, clean.joints_px)


def test_every_style_draws_every_way_as_a_valid_log():
    pose = example_postures()[5]
    for style in STYLES.values():
        for name, way in MATRIX_WAYS.items():
            sim = simulate_posture(pose, 1.1, np.random.default_rng(7), way=way, style=style,
                                   canvas=CANVAS)
            (strokes,) = strokes_of(sim.events)
            assert len(strokes) >= 3, (style.name, name)
            assert all(len(s.xy) >= 2 for s in strokes)
            assert np.isfinite(sim.joints_px).all()


def test_chaikin_cuts_a_quarter_of_each_segment():
    corner = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 60.0]])
    curve = chaikin(corner)
    np.testing.assert_allclose(curve[[0, -1]], corner[[0, -1]])
    # The curve is the straight segments up to a quarter (and an eighth more after the
    # second round) from the corner, and passes the corner at (a + c) / 8.
    off_line = curve[(np.abs(curve[:, 1]) > 1e-9) & (np.abs(curve[:, 0] - 100) > 1e-9)]
    assert off_line[:, 0].min() >= 100 - 100 / 4 and off_line[:, 1].max() <= 60 / 4
    apex = corner[1] + ((corner[0] - corner[1]) + (corner[2] - corner[1])) / 8
    assert distance_to_polyline(curve, apex) < 1e-9


def test_quick_corners_are_rounded_by_the_expected_cut():
    pose = example_postures()[5]                  # the kick: elbows bent seen from the side
    for seed in range(5):
        sim = simulate_posture(pose, np.pi / 2, np.random.default_rng(seed), noise=0.0,
                               style=STYLES["quick"], canvas=CANVAS)
        arm = drawn_strokes(sim.events)[1]["xy"]   # the right arm, drawn from the neck
        j = sim.joints_px
        elbow = j[JOINT_INDEX["r_elbow"]]
        upper, fore = j[JOINT_INDEX["neck"]] - elbow, j[JOINT_INDEX["r_hand"]] - elbow
        cut = np.linalg.norm(upper + fore) / 8
        assert cut > 0.015 * figure_height(j)       # a visible rounding...
        missed = distance_to_polyline(arm, elbow)
        assert abs(missed - cut) < 0.05 * cut + 0.5  # ...by the described cut
        # and the ends run on past the hand (an overshoot, never short of it)
        hand = j[JOINT_INDEX["r_hand"]]
        assert 0.004 * figure_height(j) < np.linalg.norm(arm[-1] - hand) < 0.031 * figure_height(j)


def test_cartoon_heads_have_the_described_sizes():
    rng = np.random.default_rng(0)
    pose = project_azimuth(example_postures()[0], 0.0)
    fractions = []
    for _ in range(3000):
        fig = Cartoon().figure(pose, rng)
        d = np.linalg.norm(fig[JOINT_INDEX["head"]] - fig[JOINT_INDEX["neck"]])
        fractions.append(d / figure_height(fig))
    fractions = np.array(fractions)
    assert fractions.min() >= 0.15 and fractions.max() <= 0.53
    assert abs(np.median(fractions) - 0.30) < 0.01
    # Drawn: a loop of that diameter on the neck, first or last, open or overlapping by
    # up to a fifth of its diameter.
    first = []
    for seed in range(40):
        sim = simulate_posture(example_postures()[1], 0.0, np.random.default_rng(seed),
                               noise=0.0, style=STYLES["cartoon"], canvas=CANVAS)
        strokes = drawn_strokes(sim.events)
        j = sim.joints_px
        diameter = np.linalg.norm(j[JOINT_INDEX["head"]] - j[JOINT_INDEX["neck"]])
        assert 0.15 <= diameter / figure_height(j) <= 0.53
        centre = 0.5 * (j[JOINT_INDEX["head"]] + j[JOINT_INDEX["neck"]])
        loops = [k for k, s in enumerate(strokes)
                 if np.allclose(np.linalg.norm(s["xy"] - centre, axis=1), diameter / 2, atol=1.0)]
        assert loops in ([0], [len(strokes) - 1])
        first.append(loops == [0])
        loop = strokes[loops[0]]["xy"]
        assert np.linalg.norm(loop[0] - loop[-1]) <= 0.2 * diameter + 1.0
    assert 0 < sum(first) < len(first)


def test_tremor_frequency_amplitude_pace_and_pressure():
    pose = example_postures()[2]
    kw = dict(noise=0.0, canvas=CANVAS)
    shaky = simulate_posture(pose, 0.5, np.random.default_rng(3), style=Tremor(), **kw)
    still = simulate_posture(pose, 0.5, np.random.default_rng(3), style=Tremor(amplitude=0.0), **kw)
    h = figure_height(shaky.joints_px)
    a, b = drawn_strokes(shaky.events)[0], drawn_strokes(still.events)[0]
    wobble = a["xy"] - b["xy"]                    # the tremor alone (same drawing without it)
    assert np.abs(wobble).max() == pytest.approx(0.012 * h, rel=0.05, abs=0.02)
    t = a["t"] - a["t"][0]
    dt = np.median(np.diff(t))
    grid = np.arange(0, t[-1], dt)
    x = np.interp(grid, t, wobble[:, 0])
    spectrum = np.abs(np.fft.rfft(x - x.mean()))
    peak = np.fft.rfftfreq(len(grid), dt)[spectrum.argmax()]
    assert 6.0 - 0.5 <= peak <= 12.0 + 0.5
    # 2.5 times slower than the same drawing at the plain pace, near-zero pressure
    plain = simulate_posture(pose, 0.5, np.random.default_rng(3), style=Tremor(pace=1.0), **kw)
    first = drawn_strokes(plain.events)[0]
    duration = first["t"][-1] - first["t"][0]
    assert a["t"][-1] - a["t"][0] == pytest.approx(2.5 * duration, rel=1e-3)
    assert max(s["p"].max() for s in drawn_strokes(shaky.events)) < 0.1


def test_sparse_straight_limbs_get_two_or_three_samples():
    counts = []
    for seed in range(40):
        # arms out: straight limbs, at the slow end of the frame loop
        slowest = STYLES["sparse"].frame_hz[0]
        sim = simulate_posture(example_postures()[1], 0.0, np.random.default_rng(seed),
                               style=Sparse(frame_hz=(slowest, slowest)), canvas=CANVAS)
        strokes = drawn_strokes(sim.events)
        counts.append([len(s["xy"]) for s in strokes])
        # the pen-down and the lift are where the stroke starts and ends
        j = sim.joints_px
        assert np.linalg.norm(strokes[1]["xy"][-1] - j[JOINT_INDEX["r_hand"]]) < 0.1 * figure_height(j)
        assert np.linalg.norm(strokes[3]["xy"][0] - j[JOINT_INDEX["pelvis"]]) < 0.05 * figure_height(j)
    counts = np.array(counts)
    arms = counts[:, 1:3]
    assert counts.min() >= 2 and counts.max() <= 5
    assert arms.max() <= 4 and np.isin(np.median(arms), (2, 2.5, 3))
    # the default frame loop (5-15 Hz) never reports more than a handful
    sim = simulate_posture(example_postures()[1], 0.0, np.random.default_rng(1),
                           style=STYLES["sparse"], canvas=CANVAS)
    assert all(2 <= len(s["xy"]) <= 10 for s in drawn_strokes(sim.events))


def _near(points: np.ndarray, p: np.ndarray, tol: float = 1.0) -> np.ndarray:
    return np.linalg.norm(points - p, axis=1) < tol


def test_figure_eight_legs_are_one_self_crossing_stroke_or_two_loops():
    seen = set()
    for seed in range(12):
        sim = simulate_posture(example_postures()[4], 0.0, np.random.default_rng(seed),
                               noise=0.0, way=MATRIX_WAYS["figure-eight legs"], canvas=CANVAS)
        strokes = [s["xy"] for s in drawn_strokes(sim.events)]
        pelvis = sim.joints_px[JOINT_INDEX["pelvis"]]
        if len(strokes) == 4:                     # torso, arms, one figure-eight
            eight = strokes[3]
            at = np.flatnonzero(_near(eight, pelvis))
            # it starts and ends at the pelvis and passes through it once between the legs
            assert at[0] == 0 and at[-1] == len(eight) - 1
            middle = at[(at > 0.2 * len(eight)) & (at < 0.8 * len(eight))]
            assert len(middle) >= 1
            for joint in ("r_knee", "r_foot", "l_knee", "l_foot"):
                assert _near(eight, sim.joints_px[JOINT_INDEX[joint]]).any()
            seen.add("eight")
        else:                                     # two loops hanging from the pelvis
            assert len(strokes) == 5
            for leg in strokes[3:]:
                assert _near(leg[[0, -1]], pelvis).all()
            seen.add("loops")
    assert seen == {"eight", "loops"}


def test_scenery_lies_under_or_beside_the_figure():
    kinds = set()
    for seed in range(30):
        sim = simulate_posture(example_postures()[0], 0.0, np.random.default_rng(seed),
                               noise=0.0, way=MATRIX_WAYS["scenery"], canvas=(2000, 2000))
        strokes = [s["xy"] for s in drawn_strokes(sim.events)]
        lowest = sim.joints_px[:, 1].max()
        h = figure_height(sim.joints_px)
        # Scenery: the strokes at or below the figure's lowest point, drawn before or after it.
        below = [bool(s[:, 1].min() >= lowest - 0.5) for s in strokes]
        extra = [s for s, b in zip(strokes, below) if b]
        assert len(strokes) == 5 + len(extra) and len(extra) in (1, 2)
        n = len(extra)
        assert below[:n] == [True] * n or below[-n:] == [True] * n
        assert all(s[:, 1].max() <= lowest + 0.2 * h for s in extra)
        mat = extra[0]
        if np.linalg.norm(mat[0] - mat[-1]) < 1.0:   # a mat: a closed long thin rectangle
            size = mat.max(axis=0) - mat.min(axis=0)
            if 0 < mat[:, 0].min() and mat[:, 0].max() < 2000:    # not cut by the canvas
                assert 0.8 * h - 1 <= size[0] <= 1.3 * h + 1 and size[0] / size[1] >= 7.5
                kinds.add("whole mat")
            kinds.add("box" if len(extra) == 2 else "rectangle")
        else:
            assert len(extra) == 1
            kinds.add("ground line")
    assert kinds == {"ground line", "rectangle", "box", "whole mat"}


def test_trunk_into_leg_and_tree_pose():
    pose = example_postures()[5]                  # the kick: the left leg stands
    for seed in range(4):
        rng = np.random.default_rng(seed)
        sim = simulate_posture(pose, np.pi / 2, rng, noise=0.0, way=MATRIX_WAYS["trunk into leg"])
        strokes = [s["xy"] for s in drawn_strokes(sim.events)]
        j = sim.joints_px
        assert len(strokes) == 4
        assert _near(strokes[0][:1], j[JOINT_INDEX["head"]]).all()
        assert _near(strokes[0][-1:], j[JOINT_INDEX["l_foot"]]).all()
        sim = simulate_posture(pose, np.pi / 2, np.random.default_rng(seed), noise=0.0,
                               way=MATRIX_WAYS["tree pose"])
        strokes = [s["xy"] for s in drawn_strokes(sim.events)]
        j = sim.joints_px
        bent = strokes[3]                         # pelvis -> knee -> foot -> back to the leg
        assert _near(bent, j[JOINT_INDEX["r_foot"]]).any()
        standing = j[[JOINT_INDEX["pelvis"], JOINT_INDEX["l_knee"], JOINT_INDEX["l_foot"]]]
        assert distance_to_polyline(standing, bent[-1]) < 1.0
        assert np.linalg.norm(bent[-1] - j[JOINT_INDEX["r_foot"]]) > 0.05 * figure_height(j)
