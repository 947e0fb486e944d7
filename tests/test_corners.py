"""Elbows and knees where the person meant them (rounded, sharp, sparse, hairpin corners),
and scribbles told from tremor and loops at the figure's scale."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import held_out_frames

from sketchmo.core.io.strokelog import parse_stroke_log
from sketchmo.core.model.body import JOINT_INDEX, figure_height
from sketchmo.core.sketch.clean import clean_strokes
from sketchmo.core.sketch.corners import fillet_corner, find_limb_corners
from sketchmo.core.sketch.curves import resample
from sketchmo.core.sketch.figure import corners_on_raw
from sketchmo.core.sketch.label import label_posture
from sketchmo.core.sketch.settings import default_sketch_settings
from sketchmo.core.testing.drawing_styles import STYLES, chaikin
from sketchmo.core.testing.drawing_ways import MATRIX_WAYS
from sketchmo.core.testing.simulate import simulate_posture

CANVAS = (600, 600)
ELBOWS = [JOINT_INDEX["r_elbow"], JOINT_INDEX["l_elbow"]]


def rounded_l(corner: np.ndarray, a: np.ndarray, b: np.ndarray, radius: float,
              step: float = 1.0) -> np.ndarray:
    """The polyline a -> corner -> b with its corner replaced by a circular fillet of
    ``radius`` (tangent to both segments), sampled every ``step`` px."""
    u = (a - corner) / np.linalg.norm(a - corner)
    v = (b - corner) / np.linalg.norm(b - corner)
    half = 0.5 * np.arccos(np.clip(u @ v, -1.0, 1.0))       # half the inner angle
    back = radius / np.tan(half)                            # corner -> tangent points
    t1, t2 = corner + back * u, corner + back * v
    centre = corner + radius / np.sin(half) * (u + v) / np.linalg.norm(u + v)
    a1, a2 = (np.arctan2(*(t - centre)[::-1]) for t in (t1, t2))
    sweep = (a2 - a1 + np.pi) % (2 * np.pi) - np.pi
    ang = a1 + np.linspace(0.0, sweep, 40)
    arc = centre + radius * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    return resample(np.concatenate([[a], arc, [b]]), step)


def limb_corner(stroke: np.ndarray) -> np.ndarray:
    """The corner the labeller places on a limb stroke drawn with these samples (resampled
    as it does; on the samples when no fillet is found)."""
    settings = default_sketch_settings()
    step = settings.resample_px
    pts = resample(stroke, step)
    k = find_limb_corners([pts], min_bend_deg=15.0)[0]
    assert k is not None
    on_raw = corners_on_raw([stroke], pts[k][None], pts[:1], pts[-1:], 2.0 * step)[0]
    meet = fillet_corner(pts, k, on_raw, max_shift=settings.fillet_max_shift,
                         max_wobble=settings.fillet_max_wobble, slack=settings.fillet_slack,
                         tolerance_sd=settings.fillet_tolerance_sd,
                         min_tolerance=settings.fillet_min_tolerance_px)
    return on_raw if meet is None else meet


@pytest.mark.parametrize("radius", [10.0, 20.0, 30.0])
@pytest.mark.parametrize("bend_deg", [60.0, 90.0, 120.0])
def test_a_rounded_corner_is_where_the_lines_meet(radius, bend_deg):
    corner = np.array([200.0, 200.0])
    a = corner + [-120.0, 0.0]
    turn = np.radians(bend_deg)
    b = corner + 120.0 * np.array([np.cos(turn), np.sin(turn)])
    stroke = rounded_l(corner, a, b, radius)
    on_curve = stroke[np.argmin(np.linalg.norm(stroke - corner, axis=1))]
    assert np.linalg.norm(on_curve - corner) > 1.5          # the fillet really cuts it
    assert np.linalg.norm(limb_corner(stroke) - corner) < 1.0


def test_a_quick_pens_corner_is_where_the_lines_meet():
    # Two rounds of Chaikin corner cutting at 1/4 (the quick drawing style).
    stroke = resample(chaikin(np.array([[100.0, 300.0], [200.0, 300.0], [200.0, 200.0]])), 1.0)
    assert np.linalg.norm(limb_corner(stroke) - [200.0, 300.0]) < 1.0


@pytest.mark.parametrize("bend_deg", [30.0, 90.0, 150.0])
def test_a_sharp_corner_stays_on_its_vertex(bend_deg):
    corner = np.array([200.0, 200.0])
    turn = np.radians(bend_deg)
    stroke = resample(np.array([corner + [-100.0, 0.0], corner,
                                corner + 90.0 * np.array([np.cos(turn), np.sin(turn)])]), 1.0)
    assert np.linalg.norm(limb_corner(stroke) - corner) < 0.5


def test_two_and_three_sample_strokes_keep_their_corner_sample():
    # A slow frame loop's limb: three samples, the middle one the elbow.
    strokes = [np.array([[300, 80], [300, 300]]), np.array([[300, 140], [240, 200], [180, 150]]),
               np.array([[300, 140], [350, 200], [400, 260]]), np.array([[300, 300], [280, 500]]),
               np.array([[300, 300], [330, 400], [360, 500]])]
    lp = label_posture([np.asarray(s, float) for s in strokes], canvas=CANVAS)
    np.testing.assert_allclose(lp.joints_px[JOINT_INDEX["r_elbow"]], [240, 200], atol=0.5)
    np.testing.assert_allclose(lp.joints_px[JOINT_INDEX["l_knee"]], [330, 400], atol=3.0)


def test_a_hairpin_keeps_its_tip():
    out = resample(np.array([[100.0, 200.0], [200.0, 200.0]]), 1.0)
    back = resample(np.array([[200.0, 200.0], [110.0, 206.0]]), 1.0)
    stroke = np.concatenate([out, back[1:]])
    assert np.linalg.norm(limb_corner(stroke) - [200.0, 200.0]) < 1.5


def test_an_overshooting_corner_is_not_pushed_past_the_overshoot():
    # The pen runs 12 px past the corner before turning back into the forearm.
    stroke = resample(np.array([[100.0, 300.0], [212.0, 300.0], [200.0, 296.0],
                                [200.0, 200.0]]), 1.0)
    got = limb_corner(stroke)
    assert np.linalg.norm(got - [200.0, 300.0]) < 13.0 and got[0] < 213.0


# -- real postures, drawn by the simulator ------------------------------------------------

@pytest.fixture(scope="module")
def bodies(shared) -> np.ndarray:
    return held_out_frames(12, seed=21)


def drawn(body: np.ndarray, style: str, way: str, rng: np.random.Generator):
    sim = simulate_posture(body, float(rng.uniform(0, 2 * np.pi)), rng, canvas=CANVAS,
                           way=MATRIX_WAYS[way], style=STYLES[style])
    text = "\n".join([json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})]
                     + [json.dumps(e) for e in sim.events])
    return sim, parse_stroke_log(text).postures[0]


def test_quick_drawings_get_their_elbows_where_meant(bodies):
    """Real CMU postures drawn with rounded corners (48 drawings): the elbows within 1.8 %
    of the figure's height (median; on the curve they were 2.5 %; bench_styles.py's 100
    held-out quick drawings have 1.4 %)."""
    rng = np.random.default_rng(3)
    errs = []
    for b in bodies:
        sim, strokes = drawn(b, "quick", "rule", rng)
        lp = label_posture(strokes, canvas=CANVAS)
        h = float(figure_height(sim.joints_px))
        errs += list(np.linalg.norm(lp.joints_px[ELBOWS] - sim.joints_px[ELBOWS], axis=1) / h)
    assert np.nanmedian(errs) * 100 <= 1.8, np.round(np.sort(errs) * 100, 2)


def test_tremor_lines_and_head_circles_are_not_scribbles(bodies):
    rng = np.random.default_rng(4)
    kinds, n = [], 0
    for b in bodies:
        sim, strokes = drawn(b, "tremor", "head circle", rng)
        cleaned = clean_strokes([np.asarray(s.xy, float) for s in strokes],
                                default_sketch_settings(), 0.01 * np.hypot(*CANVAS), [])
        kinds += [k for k, c in zip(sim.kinds, cleaned) if c is not None and c.is_scribble]
        n += len(strokes)
    # Before, half the tremor lines and every circle were.
    assert "head circle" not in kinds and len(kinds) <= 0.05 * n, kinds


def test_a_quick_head_circle_is_not_a_scribble(bodies):
    rng = np.random.default_rng(5)
    scribbles = 0
    for b in bodies:
        sim, strokes = drawn(b, "quick", "head circle", rng)
        lp = label_posture(strokes, canvas=CANVAS)
        scribbles += sum("scribble" in why for why in lp.ignored.values())
    assert scribbles == 0


def _cleaned(*strokes: np.ndarray):
    return clean_strokes([np.asarray(s, float) for s in strokes], default_sketch_settings(),
                         6.0, [])


def test_cross_outs_and_coils_are_still_scribbles():
    figure = [np.array([[300, 80], [300, 300]]), np.array([[300, 300], [260, 500]])]
    # Back and forth six times across 60 px, 8 px apart.
    zigzag = np.array([[420 + 60 * (i % 2), 200 + 8 * i] for i in range(7)], float)
    ang = np.linspace(0, 6 * np.pi, 120)         # three loops of 15 px, moving on slowly
    coil = np.stack([450 + 15 * np.cos(ang) + 2 * ang, 400 + 15 * np.sin(ang)], axis=1)
    cleaned = _cleaned(*figure, zigzag, coil)
    assert [c.is_scribble for c in cleaned] == [False, False, True, True]


def test_a_wobbly_line_is_a_line_and_a_circle_a_loop():
    figure = [np.array([[300, 80], [300, 300]]), np.array([[300, 300], [260, 500]])]
    s = np.linspace(0.0, 1.0, 400)[:, None]
    # A 130 px arm with 7.5 cycles of a 5 px tremor (1.2 % of the 420 px figure): on the
    # pen's scale it turned back and forth at every one of 16 points.
    arm = (np.array([300, 140]) + s * [-110, 70]
           + 5.0 * np.stack([np.sin(15 * np.pi * s[:, 0]), np.cos(15 * np.pi * s[:, 0] + 1)], 1))
    # A head circle drawn round 1.15 times: 2.55 times as much path as extent.
    ang = np.linspace(0, 2.3 * np.pi, 60)
    circle = np.stack([300 + 25 * np.cos(ang), 50 + 25 * np.sin(ang)], axis=1)
    cleaned = _cleaned(*figure, arm, circle)
    assert [c.is_scribble for c in cleaned] == [False, False, False, False]


def test_a_hook_at_a_limbs_far_end_is_no_corner():
    """A straight arm whose stroke ends in a small hook (a hand's tremor as the pen
    lifts): left out of the fit (``end_gap``), the hook is no elbow; a bent arm ending in
    one keeps its elbow."""
    straight = resample(np.array([[300.0, 140.0], [380.0, 152.0], [420.0, 160.0],
                                  [423.0, 166.0]]), 2.0)
    assert find_limb_corners([straight], min_bend_deg=15.0)[0] is not None   # the hook
    assert find_limb_corners([straight], min_bend_deg=15.0, end_gap=0.1) == [None]
    bent = resample(np.array([[300.0, 140.0], [360.0, 200.0], [300.0, 260.0],
                              [296.0, 266.0]]), 2.0)
    k = find_limb_corners([bent], min_bend_deg=15.0, end_gap=0.1)[0]
    assert k is not None and np.linalg.norm(bent[k] - [360.0, 200.0]) < 4.0, k
