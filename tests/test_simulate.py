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
def test_real_postures_with_noise(cmu_postures, noise, dir_median, dir_p90, joint_median):
    joint_err, dir_err = score(cmu_postures, noise, seed=4, reverse_torso=0.3,
                               reverse_limbs=0.2)
    assert np.nanmedian(dir_err) < dir_median
    assert np.nanpercentile(dir_err, 90) < dir_p90
    assert np.median(joint_err) < joint_median
    # Wrong-way labels (a hand read as the shoulder, the head as the pelvis) are rare.
    assert np.mean(dir_err[np.isfinite(dir_err)] > 90) < 0.01
