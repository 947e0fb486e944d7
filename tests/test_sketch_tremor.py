"""A hand's tremor (issue 18): real CMU postures drawn with a heavy tremor read as the
right figure, and a shaky line is read as the line the hand meant."""
from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from conftest import held_out_frames
from test_sketch_cartoon import CANVAS, _drawn, _joint_error

from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.model.body import JOINT_INDEX as J, figure_height
from sketchmo.core.sketch.clean import CleanStroke, steadied
from sketchmo.core.sketch.curves import arc_length, polyline_length, resample
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.sketch.pieces import cusps, split_pieces
from sketchmo.core.sketch.settings import default_sketch_settings
from sketchmo.core.testing.drawing_styles import STYLES
from sketchmo.core.testing.drawing_ways import MATRIX_WAYS
from sketchmo.core.testing.simulate import simulate_posture


@pytest.fixture(scope="module")
def bodies(shared) -> np.ndarray:
    return held_out_frames(6, seed=23)


def _torso_strokes_read_with_a_leg(lp, sim) -> list[bool]:
    """Per stroke drawn as the torso and a leg: was a leg read in it?"""
    return [any("leg" in part for part in parts)
            for kind, parts in zip(sim.kinds, lp.parts) if str(kind).startswith("torso and ")]


@pytest.mark.parametrize("way, max_median, min_complete", [
    ("any order", 3.0, 0.9), ("trunk into leg", 3.5, 0.85), ("tree pose", 4.0, 0.8),
    ("torso in two", 3.5, 0.85),
])
def test_cmu_postures_drawn_with_tremor_read_within_joint_bounds(bodies, way, max_median,
                                                                 min_complete):
    """Real CMU postures (held-out subjects) drawn with a heavy tremor (1.2 % of the
    height at 6-12 Hz, drawn 2.5 times slower): read as the right figure; a trunk drawn
    on into the standing leg is cut at the pelvis."""
    rng = np.random.default_rng(37)
    errs, complete, with_leg = [], [], []
    for b in bodies:
        lp, sim = _drawn(b, way, "tremor", rng)
        errs.append(_joint_error(lp, sim))
        complete.append(lp.complete)
        with_leg += _torso_strokes_read_with_a_leg(lp, sim)
    assert np.median(errs) < max_median, errs
    assert np.mean(complete) >= min_complete, complete
    if with_leg:
        assert np.mean(with_leg) >= 0.85, with_leg


def _shaky(line: np.ndarray, amplitude: float, wavelength: float) -> np.ndarray:
    """A polyline (shape (n, 2)) resampled at 1 px with a sideways sine wiggle."""
    pts = resample(line, 1.0)
    s = arc_length(pts)
    along = np.gradient(pts, axis=0)
    normal = np.stack([-along[:, 1], along[:, 0]], axis=1)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    return pts + amplitude * np.sin(2 * np.pi * s / wavelength)[:, None] * normal


def test_a_shaky_line_is_steadied_and_a_steady_one_kept():
    """A line wiggling 5 px either side every 12 px is read about as long, and ending about
    where, it was meant; an elbow drawn steadily is left exactly as drawn."""
    meant = np.array([[100.0, 100.0], [100.0, 300.0]])
    shaky = resample(_shaky(meant, 5.0, 12.0), 4.0)
    pts, length = steadied(shaky, polyline_length(shaky), 6.0, 1.25, 4.0)
    assert polyline_length(shaky) > 1.5 * 200
    assert abs(length - 200.0) < 20.0, length
    assert (np.linalg.norm(pts[[0, -1]] - meant, axis=1) < 6.0).all(), pts[[0, -1]]
    elbow = resample(np.array([[0.0, 0.0], [80.0, 0.0], [80.0, 80.0]]), 4.0)
    kept, kept_length = steadied(elbow, polyline_length(elbow), 6.0, 1.25, 4.0)
    assert kept is elbow and kept_length == polyline_length(elbow)


def test_tremor_makes_no_cusps_and_an_apex_is_still_one():
    """Measured between chords at the figure's scale, a shaky straight line has no sharp
    corner and an inverted V drawn with the same tremor has one, at its apex."""
    line = _shaky(np.array([[100.0, 100.0], [100.0, 400.0]]), 3.0, 10.0)
    apex = _shaky(np.array([[0.0, 300.0], [100.0, 0.0], [200.0, 300.0]]), 3.0, 10.0)
    both = [resample(p, 1.0) for p in (line, apex)]
    n = 49
    coarse = np.stack([p[np.linspace(0, len(p) - 1, n).round().astype(int)] for p in both])
    s = np.stack([arc_length(c) for c in coarse])
    assert any(cusps(coarse, s, 100.0, min_chord=0.0)), "the wiggles should fool short chords"
    found = cusps(coarse, s, 100.0, min_chord=30.0)
    assert found[0] == []
    assert len(found[1]) == 1 and abs(found[1][0] - 0.5 * s[1, -1]) < 0.1 * s[1, -1], found


def _drawn_frames(way: str, seed: int):
    """32 held-out CMU postures drawn ``way`` with a tremor: (SimulatedPosture, its
    strokes as read from its stroke log) each."""
    rng = np.random.default_rng(seed + 1)
    for b in held_out_frames(8, seed=seed):
        sim = simulate_posture(b, float(rng.uniform(0, 2 * np.pi)), rng, canvas=CANVAS,
                               way=MATRIX_WAYS[way], style=STYLES["tremor"])
        text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                         + [json.dumps(e) for e in sim.events])
        yield sim, parse_stroke_log(text).postures[0]


def test_a_torso_in_two_shaky_strokes_is_read_as_the_widest_search_reads_it(shared):
    """Drawn with a tremor, the legs are cut into many runs that are cheap as arms too, so
    the cheapest arm pairs are all legs: the reader still finds the cheapest reading (the
    one searching every pair finds), rather than an arm read as the lower torso. Real CMU
    postures (held-out subjects) drawn as a torso in two strokes; with the 14 / 40 limb
    candidates and pairs kept before, one of these 32 was read otherwise."""
    widest = dataclasses.replace(default_sketch_settings(), top_limbs=100, top_pairs=1000)
    differ = []
    for k, (sim, strokes) in enumerate(_drawn_frames("torso in two", seed=5)):
        read = label_posture(strokes, canvas=CANVAS)
        if read.parts != label_posture(strokes, widest, canvas=CANVAS).parts:
            differ.append((k, read.parts))
    assert not differ, differ


def test_a_shaky_trunk_run_on_into_the_standing_leg_of_a_tree_pose_keeps_its_leg():
    """A tree pose drawn with a tremor, the torso drawn on into the standing leg (four
    strokes): the rule's reading of that stroke as the head and torso down to the foot,
    a leg missing, is not taken as sure while the other leg meets it partway down, so the
    leg in it is found. Real CMU postures (held-out subjects); two of these 32 lost it
    before."""
    lost = []
    for k, (sim, strokes) in enumerate(_drawn_frames("tree pose", seed=5)):
        lp = label_posture(strokes, canvas=CANVAS)
        if not all(_torso_strokes_read_with_a_leg(lp, sim)):
            lost.append((k, lp.parts))
    assert not lost, lost


def test_a_shaky_corner_is_cut_where_the_stroke_turns():
    """A tremor makes a stroke far longer than the coarse copy its corners and crossings
    are found on: the cut must land where the stroke itself turns (an inverted V drawn
    shakily, cut at its apex), not as far along the stroke as the corner is along the
    copy (before: about halfway up the first side)."""
    meant = np.array([[0.0, 300.0], [100.0, 0.0], [200.0, 300.0]])
    pts = resample(_shaky(meant, 3.0, 10.0), 1.0)
    stroke = CleanStroke(0, pts, polyline_length(pts), pts)
    assert stroke.length > 1.5 * polyline_length(meant)
    pieces = split_pieces([stroke], 20.0, 15.0, 1.5, cusp_deg=100.0, cusp_chord=60.0)
    assert len(pieces) == 2 and pieces[1].after_corner
    assert np.linalg.norm(pieces[0].pts[-1] - meant[1]) < 10.0, pieces[0].pts[-1]


def test_cmu_pelvis_of_a_shaky_trunk_run_on_into_the_standing_leg():
    """Real CMU postures (held-out subjects) drawn with a tremor as a tree pose, the torso
    drawn on into the standing leg: the stroke is cut at the pelvis where it turns into
    the leg, so the pelvis is labelled there. Median pelvis error of these 128: 1.26 % of
    the height; 1.59 % when the corner was cut as far along the stroke as it lies along
    its coarse copy (a shaky stroke is longer: the cut came 30-40 px up the torso)."""
    rng = np.random.default_rng(6)
    errs = []
    for b in held_out_frames(32, seed=5):
        lp, sim = _drawn(b, "tree pose", "tremor", rng)
        h = float(figure_height(sim.joints_px))
        errs.append(float(np.linalg.norm(lp.joints_px[J["pelvis"]]
                                         - sim.joints_px[J["pelvis"]])) / h)
    assert np.median(errs) < 0.014, np.round(errs, 3)
