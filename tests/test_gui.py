"""The kiosk app, headless: real windows under Xvfb with software OpenGL, driven by stroke
logs that the sketch simulator draws from real CMU postures.

The app runs as a subprocess (``python -m sketchmo.app.cli gui --replay LOG
--screenshot PNG --exit-after-replay``) with its cache and data folders in tmp_path; the
screenshot's pixels, its ``PNG.json`` sidecar (layout rectangles, what the window shows),
the recorded stroke log and the exported BVH are checked.

Without ``DISPLAY`` a session fixture starts its own Xvfb; the tests skip (saying why)
only when Xvfb is not installed. The first part needs no display at all.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
from virtual_display import start_xvfb  # noqa: E402

from sketchmo.core.io.strokelog import parse_stroke_log, read_stroke_log, write_stroke_log

# Real windows and real benchmark runs: minutes, not seconds (pytest -m "not slow").
pytestmark = pytest.mark.slow

ROOT = Path(__file__).resolve().parents[1]
CANVAS = (600, 600)
#: Real CMU trials the main library is made of (subject 14: jumping jacks, squats, ...).
CMU_TRIALS = ("14/14_06.amc", "14/14_14.amc")


# -- no display needed ------------------------------------------------------------------

def _events(log_path: Path) -> list[dict]:
    return read_stroke_log(log_path).events


def test_session_applies_edits_like_the_log_reader():
    """The window's posture model and the log reader agree on every edit."""
    from sketchmo.app.gui.session import SketchSession

    rng = np.random.default_rng(5)
    events = []
    t = 0.0
    for step in range(400):
        t += 0.01
        r = rng.random()
        if r < 0.55:
            x, y = rng.uniform(0, 600, 2)
            kind = ("down", "move", "move", "up")[step % 4]
            events.append({"type": kind, "t": t, "x": float(x), "y": float(y), "p": 0.5})
        elif r < 0.65:
            events.append({"type": "next_posture", "t": t})
        elif r < 0.72:
            events.append({"type": "undo", "t": t})
        elif r < 0.76:
            events.append({"type": "clear", "t": t})
        elif r < 0.84:
            events.append({"type": "select_posture", "t": t, "index": int(rng.integers(0, 4))})
        elif r < 0.89:
            events.append({"type": "delete_posture", "t": t, "index": int(rng.integers(0, 4))})
        elif r < 0.95:
            events.append({"type": "move_posture", "t": t, "from": int(rng.integers(0, 4)),
                           "to": int(rng.integers(0, 4))})
        else:
            events.append({"type": "select_candidates", "t": t, "posture": int(rng.integers(0, 3)),
                           "candidates": [0, 2]})
    events.append({"type": "up", "t": t + 0.01, "x": 1.0, "y": 1.0, "p": 0.5})
    session = SketchSession()
    for ev in events:
        session.apply(ev)
    session.apply({"type": "next_posture", "t": t + 1})  # closes any open stroke
    header = json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})
    log = parse_stroke_log(header + "\n" + "\n".join(json.dumps(e) for e in events) + "\n")
    mine = session.drawn_postures()
    assert len(mine) == len(log.postures)
    for p, q, sel in zip(mine, log.postures, log.candidates):
        assert len(p.strokes) == len(q)
        for a, b in zip(p.strokes, q):
            np.testing.assert_allclose(a.xy, b.xy)
        assert p.selected == sel


def test_logs_equal_rebases_time_and_names_the_difference():
    from sketchmo.app.gui.replay import logs_equal

    head = {"type": "session", "version": 1, "canvas": [600, 600]}
    a = [head, {"type": "down", "t": 10.0, "x": 1, "y": 2, "p": 1}, {"type": "undo", "t": 11.5}]
    b = [head, {"type": "down", "t": 0.0, "x": 1, "y": 2, "p": 1}, {"type": "undo", "t": 1.5}]
    assert logs_equal(a, b) == (True, "")
    c = [head, {"type": "down", "t": 0.0, "x": 1, "y": 3, "p": 1}, {"type": "undo", "t": 1.5}]
    ok, why = logs_equal(a, c)
    assert not ok and "event 0" in why and "y" in why
    assert not logs_equal(a, a[:2])[0]
    assert not logs_equal(a, [dict(head, canvas=[800, 600])] + a[1:])[0]


def test_joint_labels_avoid_each_other_and_the_other_joints():
    """A knee and a hand side by side (a crouch seen from the front): written at their
    first choice, the hand's name covers the knee's dot and runs into the knee's name."""
    from sketchmo.app.gui.canvas import place_labels

    rad = 5.0
    pts = np.array([[128.0, 295.0], [187.0, 297.0], [290.0, 158.0], [300.0, 300.0]])
    sizes = np.array([[48.0, 15.0], [50.0, 15.0], [34.0, 15.0], [40.0, 15.0]])
    left = np.array([True, True, False, False])
    corners = place_labels(pts, sizes, rad, left)
    boxes = np.hstack([corners, corners + sizes])

    def hits(a, b):
        return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]

    for i in range(len(pts)):
        for j in range(len(pts)):
            if i != j:
                assert not hits(boxes[i], boxes[j]), (i, j)
                dot = [*(pts[j] - rad), *(pts[j] + rad)]
                assert not hits(boxes[i], dot), (i, j)
    # Alone, a label takes its first choice: beside the joint, on its preferred side.
    assert corners[2][0] > pts[2][0] and corners[0][0] + sizes[0][0] < pts[0][0]
    # The hand's first choice (left of it) would cover the knee's dot.
    first = [pts[1][0] - rad - 3 - sizes[1][0], pts[1][1] - rad - 4]
    assert hits([*first, *(np.array(first) + sizes[1])], [*(pts[0] - rad), *(pts[0] + rad)])


def test_a_joint_label_keeps_off_the_figures_lines():
    """The spine's name, its sides taken by the elbows' dots, went above the joint: onto
    the torso line, where it is hard to read. It now goes where no line runs."""
    from sketchmo.app.gui.canvas import place_labels

    rad = 5.0
    pts = np.array([[300.0, 200.0], [330.0, 198.0], [270.0, 198.0]])  # spine, two elbows
    sizes = np.array([[40.0, 15.0], [10.0, 15.0], [10.0, 15.0]])
    torso = np.array([[[300.0, 100.0], [300.0, 300.0]]])
    corners = place_labels(pts, sizes, rad, np.array([False, False, True]), torso)
    x0, y0 = corners[0]
    assert not (x0 < 300.0 < x0 + sizes[0, 0])  # the box does not straddle the line
    dots = np.vstack([pts[1:] - rad, pts[1:] + rad])
    assert not ((dots[:, 0] > x0) & (dots[:, 0] < x0 + 40) & (dots[:, 1] > y0)
                & (dots[:, 1] < y0 + 15)).any()  # nor covers the elbows
    # Without the lines to keep off, its first free spot is above the joint, on the line.
    above = place_labels(pts, sizes, rad, np.array([False, False, True]))[0]
    assert above[0] < 300.0 < above[0] + sizes[0, 0]


def test_a_joint_label_keeps_off_the_strokes_too():
    """The head joint on top of a big head circle: the name written beside it, its first
    choice, lies on the circle. Given the strokes as well as the limb lines, it goes where
    no ink is."""
    from sketchmo.app.gui.canvas import place_labels

    rad, r = 5.0, 55.0
    top = np.array([[300.0, 100.0]])
    size = np.array([[34.0, 15.0]])
    angle = np.linspace(0.0, 2.0 * np.pi, 40)
    circle = np.column_stack([300.0 + r * np.sin(angle), 100.0 + r - r * np.cos(angle)])

    def inked(corner):
        x0, y0 = corner
        return ((circle[:, 0] > x0) & (circle[:, 0] < x0 + 34.0)
                & (circle[:, 1] > y0) & (circle[:, 1] < y0 + 15.0)).any()

    assert inked(place_labels(top, size, rad, np.array([False]))[0])
    assert not inked(place_labels(top, size, rad, np.array([False]), [circle])[0])


def test_a_posture_thumbnail_shows_a_wide_drawing_whole():
    """Written letters (wider than tall) in the strip's upright thumbnail: scaled by their
    height, the first and last letters were cut off at its sides."""
    from sketchmo.app.gui.strip import fitted_view
    from sketchmo.core.testing.not_figures import written_word

    strokes = written_word("HELLO", (40, 220), 100)
    pts = np.vstack([np.asarray(s, float) for s in strokes])
    box = (100.0, 50.0, 185.0, 150.0)  # 85 x 100, as the strip's thumbnails
    view = fitted_view(pts.min(0), pts.max(0), box, (600.0, 600.0))
    on_screen = view.to_screen(pts)
    assert (on_screen[:, 0] >= box[0]).all() and (on_screen[:, 0] <= box[2]).all()
    assert (on_screen[:, 1] >= box[1]).all() and (on_screen[:, 1] <= box[3]).all()
    assert np.ptp(on_screen[:, 0]) > 0.8 * (box[2] - box[0])  # as large as fits


def test_png_round_trip(tmp_path):
    from sketchmo.app.gui.screenshot import read_png, write_png

    img = np.random.default_rng(0).integers(0, 256, (37, 53, 3), dtype=np.uint8)
    write_png(tmp_path / "x.png", img)
    np.testing.assert_array_equal(read_png(tmp_path / "x.png"), img)


def test_bad_gui_settings_fall_back_to_the_shipped_defaults_with_a_note():
    from sketchmo.app.gui.settings import gui_settings
    from sketchmo.core.config import default_config

    shipped = default_config()["gui"]
    # understood_min_score moved to [verdict] (tests/test_verdict.py): an old [gui] key
    # is ignored.
    out, notes = gui_settings({"gui": {"canvas_size": [0, "x"], "idle_timeout_s": -3,
                                       "thumbnail_px": 96, "understood_min_score": 1.5}})
    assert out.canvas_size == tuple(float(v) for v in shipped["canvas_size"])
    assert out.idle_timeout_s == shipped["idle_timeout_s"]
    assert out.thumbnail_px == 96
    assert len(notes) == 2 and all(n.startswith("[gui] ") for n in notes)
    # Every setting comes from config/default.toml: nothing is defaulted in the code.
    assert gui_settings({})[0] == gui_settings({"gui": shipped})[0] and not gui_settings({})[1]


def test_app_state_library_worker_search_and_kiosk_reset(tmp_path, monkeypatch):
    """Without a window: the library opens in a worker thread, a completed posture is
    searched at once, and a kiosk reset starts a clean canvas and a new session log."""
    from sketchmo.app.gui.state import AppState
    from sketchmo.core.config import load_config
    from sketchmo.core.testing.simulate import example_postures, simulate_posture

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    state = AppState.create(load_config(None), kiosk=True)
    state.start_recording(None)
    first_log = state.recording.path
    assert first_log.parent == tmp_path / "data" / "sketchmo" / "sessions"
    state.open_library(None)
    deadline = time.monotonic() + 60
    while state.busy and time.monotonic() < deadline:
        time.sleep(0.02)
    state.update(0.0)
    assert state.library.retriever is not None and state.library.opened.is_demo
    sim = simulate_posture(example_postures()[1], 0.0, np.random.default_rng(0), canvas=CANVAS)
    for ev in sim.events:
        state.handle(ev)
    results = state.current_results(state.session.current)
    assert results is not None and len(results.candidates) > 0 and results.readout.complete
    state.reset()
    assert (state.session.empty and not state.posture_search.per_posture
            and state.recording.path != first_log)
    assert len(read_stroke_log(first_log).postures) == 1
    state.stop_recording()


def test_a_short_windows_tabs_follow_the_user(tmp_path, monkeypatch):
    """Where the right column shows one panel at a time: the candidates while drawing,
    the motion once Find motion searches, the candidates again when nothing was found or
    the drawing changes; a tab's click shows its panel."""
    from sketchmo.app.gui.intents import Retrieve, ShowPanel
    from sketchmo.app.gui.state import CANDIDATES_PANEL, MOTION_PANEL, AppState
    from sketchmo.core.config import load_config
    from sketchmo.core.testing.simulate import example_postures, simulate_posture

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    state = AppState.create(load_config(None))

    def settle() -> None:
        deadline = time.monotonic() + 60
        while state.busy and time.monotonic() < deadline:
            time.sleep(0.02)
        state.update(0.0)

    state.handle(Retrieve().event(0.0))  # no library yet: nothing searched, nothing shown
    assert state.right_panel == CANDIDATES_PANEL
    state.open_library(None)
    settle()
    events = simulate_posture(example_postures()[1], 0.0, np.random.default_rng(0),
                              canvas=CANVAS).events
    for ev in events:
        state.handle(ev)
    assert state.right_panel == CANDIDATES_PANEL
    state.handle(Retrieve().event(events[-1]["t"] + 1.0))
    assert state.right_panel == MOTION_PANEL
    settle()
    assert state.motions.found and state.right_panel == MOTION_PANEL
    state.request(ShowPanel(CANDIDATES_PANEL))
    state.apply_intents()
    assert state.right_panel == CANDIDATES_PANEL
    state.request(ShowPanel(MOTION_PANEL))
    state.apply_intents()
    state.handle(dict(events[0], t=events[-1]["t"] + 2.0))  # the pen goes down again
    assert state.right_panel == CANDIDATES_PANEL


def test_every_intent_has_a_handler_and_every_log_event_an_intent():
    import typing

    from sketchmo.app.gui.intents import LOGGED_INTENTS, Intent
    from sketchmo.app.gui.state import INTENT_HANDLERS
    from sketchmo.core.io.strokelog import EDIT_TYPES, RECORD_TYPES

    assert set(INTENT_HANDLERS) == set(typing.get_args(Intent))
    assert sorted(c.kind for c in LOGGED_INTENTS) == sorted((*EDIT_TYPES, *RECORD_TYPES))


def test_intents_are_recorded_as_the_log_events_the_reader_applies(tmp_path, monkeypatch):
    """Buttons become intents, intents become stroke-log events: the recorded log reads
    back as the postures, picks and swaps the window ended with."""
    from sketchmo.app.gui.intents import (MovePosture, NextPosture, SelectCandidates,
                                          SelectPosture, SwapSides, Undo)
    from sketchmo.app.gui.state import AppState
    from sketchmo.core.config import load_config
    from sketchmo.core.testing.simulate import example_postures, simulate_posture

    monkeypatch.setenv("XDG_DATA_HOME", str(tmp_path / "data"))
    state = AppState.create(load_config(None))
    state.start_recording(tmp_path / "log.jsonl")
    rng = np.random.default_rng(1)
    for k, intents in enumerate(([NextPosture()], [SelectPosture(0), SwapSides(0), Undo()])):
        for ev in simulate_posture(example_postures()[k], 0.1 * k, rng, canvas=CANVAS).events:
            state.handle(dict(ev, t=ev["t"] + 10.0 * k))
        for intent in intents:
            state.request(intent)
        state.apply_intents()
    state.request(SelectCandidates(1, (2, 0)))
    state.request(MovePosture(1, 0))
    state.apply_intents()
    state.stop_recording()
    log = read_stroke_log(tmp_path / "log.jsonl")
    assert not log.warnings
    assert [e["type"] for e in log.events[-5:]] == ["select_posture", "swap_sides", "undo",
                                                    "select_candidates", "move_posture"]
    assert log.events[-1]["from"] == 1 and log.events[-1]["to"] == 0
    drawn = state.session.drawn_postures()
    assert [len(p) for p in log.postures] == [len(p.strokes) for p in drawn] == [5, 4]
    assert log.candidates == [[2, 0], None] and log.swapped == [False, True]


# -- a real window ----------------------------------------------------------------------

@pytest.fixture(scope="session")
def display_env() -> dict[str, str]:
    """Environment for the app: an Xvfb of 1600x1000 started here (the tests measure the
    layout at that size), or the existing DISPLAY when there is no Xvfb."""
    env = dict(os.environ)
    if shutil.which("Xvfb") is None:
        if env.get("DISPLAY"):
            yield env
            return
        pytest.skip("Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libglx-mesa0)")
    try:
        proc, env = start_xvfb("1600x1000")
    except RuntimeError as exc:
        pytest.fail(str(exc))
    yield env
    proc.terminate()
    proc.wait(timeout=10)


@pytest.fixture(scope="session")
def cmu_library(shared, tmp_path_factory) -> Path:
    """A small real library: two CMU subject-14 trials (symlinked, read in place) and the
    CMU index for their descriptions."""
    root = tmp_path_factory.mktemp("cmu14")
    src = shared / "mocap" / "cmu"
    for rel in ("14/14.asf", *CMU_TRIALS):
        (root / Path(rel).name).symlink_to(src / rel)
    (root / "index.csv").symlink_to(src / "index.csv")
    return root


@pytest.fixture(scope="session")
def cmu_bodies(shared) -> list[np.ndarray]:
    from sketchmo.core.library.scan import load_motion

    return [load_motion(shared / "mocap" / "cmu" / rel).body for rel in CMU_TRIALS]


def simulated_events(bodies: list[np.ndarray], picks: list[tuple[int, int]], seed: int,
                     azimuth: float = 0.25, keep_last: bool = True) -> list[dict]:
    """Pen events of postures drawn by the simulator from real frames ``(motion, frame)``;
    with ``keep_last`` the final ``next_posture`` is dropped (the last sketch stays on the
    canvas)."""
    from sketchmo.core.testing.simulate import simulate_session

    postures = np.stack([bodies[m][f] for m, f in picks])
    events, _ = simulate_session(postures, azimuth, np.random.default_rng(seed), canvas=CANVAS,
                                 noise=1.0)
    return events[:-1] if keep_last else events


def one_posture(bodies, motion: int, frame: int, seed: int, t0: float) -> list[dict]:
    from sketchmo.core.testing.simulate import simulate_posture

    sim = simulate_posture(bodies[motion][frame], 0.25, np.random.default_rng(seed), t0=t0,
                           canvas=CANVAS, noise=1.0)
    return sim.events


def after(events: list[dict], kind: str, **fields) -> dict:
    return {"type": kind, "t": round(events[-1]["t"] + 0.3, 4), **fields}


def run_app(tmp_path: Path, env: dict, *args: str, log: list[dict] | None = None,
            name: str = "run", timeout: float = 90) -> tuple[subprocess.CompletedProcess, dict, Path]:
    """Run the app on a replay; returns the process, the screenshot sidecar and the
    recorded log's path."""
    work = tmp_path / name
    work.mkdir()
    argv = [sys.executable, "-m", "sketchmo.app.cli", "gui", "--exit-after-replay",
            "--screenshot", str(work / "shot.png"), "--record", str(work / "recorded.jsonl")]
    if log is not None:
        write_stroke_log(work / "replayed.jsonl", log, CANVAS)
        argv += ["--replay", str(work / "replayed.jsonl")]
    argv += list(args)
    run_env = dict(env, XDG_CACHE_HOME=str(tmp_path / "cache"), XDG_DATA_HOME=str(work / "data"))
    proc = subprocess.run(argv, cwd=work, env=run_env, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    side = json.loads((work / "shot.png.json").read_text())
    return proc, side, work


def sidecars_of(tmp_path: Path, env: dict, library: Path, logs: dict[str, list[dict]]
                ) -> dict[str, dict]:
    """Run the app on each replay (by name) on one library; returns each run's screenshot
    sidecar."""
    return {name: run_app(tmp_path, env, "--library", str(library), log=log, name=name)[1]
            for name, log in logs.items()}


def screenshot(work: Path) -> np.ndarray:
    from sketchmo.app.gui.screenshot import read_png

    return read_png(work / "shot.png").astype(int)


def region(img: np.ndarray, rect: list[float]) -> np.ndarray:
    x0, y0, x1, y1 = (int(round(v)) for v in rect)
    return img[y0 + 2:y1 - 2, x0 + 2:x1 - 2]


def stroke_pixels(img: np.ndarray, rect: list[float]) -> int:
    """Pixels in the canvas that are ink, not paper (paper is near-white and grey-ish)."""
    from sketchmo.app.gui import palette

    paper = np.array(palette.PAPER[:3]) * 255
    px = region(img, rect)
    return int((np.abs(px - paper).sum(-1) > 120).sum())


def assert_recorded_equals_replayed(work: Path) -> None:
    from sketchmo.app.gui.replay import logs_equal

    ok, why = logs_equal(_events(work / "replayed.jsonl"), _events(work / "recorded.jsonl"))
    assert ok, why



@pytest.mark.gui
def test_replay_shows_strokes_and_candidates_records_and_exports(tmp_path, display_env,
                                                                  cmu_library, cmu_bodies):
    events = simulated_events(cmu_bodies, [(0, 400), (0, 470), (1, 1200)], seed=7)
    export = tmp_path / "exports" / "jump.bvh"
    events.append(after(events, "select_candidates", posture=2, candidates=[0, 1]))
    events.append(after(events, "retrieve"))
    events.append(after(events, "export", path=str(export), result=0))
    proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library), log=events)
    state = side["state"]
    assert [p["strokes"] for p in state["postures"]] == [5, 5, 5]
    assert all(p["labelled"] and p["candidates"] >= 8 for p in state["postures"])
    assert state["postures"][2]["selected"] == [0, 1]
    assert side["layout"]["scrub_picked"] == [2]  # the result passes through a pick of sketch 3
    assert state["library"]["motions"] == 2 and not state["library"]["demo"]
    assert state["results"] >= 1 and state["playing"] and state["playback_frames"] > 1
    assert not [m for m in state["banner"] if m["level"] == "error"], state["banner"]
    img = screenshot(work)
    assert img.shape[:2] == (side["size"][1], side["size"][0])
    assert stroke_pixels(img, side["layout"]["canvas"]) > 1500
    cells = side["layout"]["cells"]
    assert len(cells) >= 8
    from sketchmo.app.gui.palette import THUMBNAIL_BG
    bg = np.array(THUMBNAIL_BG) * 255
    for cell in cells:  # every thumbnail shows a skeleton
        px = region(img, cell)
        assert (np.abs(px - bg).sum(-1) > 60).sum() > 150, cell
    viewport = region(img, side["layout"]["viewport"])
    assert viewport.std() > 5  # the playing result is drawn
    assert_recorded_equals_replayed(work)
    from sketchmo.core.library.scan import load_motion
    motion = load_motion(export)
    assert motion.n_frames > 1 and state["last_export"] == str(export)
    assert side["layout"]["status_export"] == f"saved {export}"  # the whole path
    # Rule drawings are searched both ways by default ([sketch] sides_from_stroke_order):
    # tiles out of score order are the readings taking turns, and the heading says so.
    scores = side["layout"]["cells_score"]
    in_order = scores == sorted(scores, reverse=True)
    from sketchmo.app.gui.candidates import READINGS_IN_TURN
    assert side["layout"]["candidates_order"] == ("" if in_order else READINGS_IN_TURN)


@pytest.mark.gui
def test_undo_clear_redraw_a_middle_posture_reorder_delete_and_play(tmp_path, display_env,
                                                                     cmu_bodies):
    bodies = cmu_bodies
    ev = simulated_events(bodies, [(0, 300), (0, 600), (1, 900)], seed=11, keep_last=False)
    # Posture 3 gets a sixth stroke by mistake: undo it.
    extra = one_posture(bodies, 1, 1000, seed=3, t0=ev[-1]["t"] + 1)[:]
    down = [i for i, e in enumerate(extra) if e["type"] == "down"][1]
    up = next(i for i, e in enumerate(extra) if e["type"] == "up" and i > down)
    ev.append(after(ev, "select_posture", index=2))
    ev += [dict(e, t=round(ev[-1]["t"] + 0.3 + e["t"] - extra[down]["t"], 4))
           for e in extra[down:up + 1]]
    ev.append(after(ev, "undo"))
    # Redraw the middle posture: select it, clear, five new strokes.
    ev.append(after(ev, "select_posture", index=1))
    ev.append(after(ev, "clear"))
    ev += one_posture(bodies, 1, 1500, seed=5, t0=ev[-1]["t"] + 0.3)
    # Reorder (first to last), pick candidates, add a posture, delete it, search.
    ev.append(after(ev, "move_posture", **{"from": 0, "to": 2}))
    ev.append(after(ev, "select_candidates", posture=0, candidates=[1]))
    ev.append(after(ev, "next_posture"))
    ev += one_posture(bodies, 0, 100, seed=9, t0=ev[-1]["t"] + 0.3)
    ev.append(after(ev, "delete_posture", index=3))
    ev.append(after(ev, "select_posture", index=0))
    ev.append(after(ev, "retrieve"))
    proc, side, work = run_app(tmp_path, display_env, log=ev)
    expected = read_stroke_log(work / "replayed.jsonl")
    state = side["state"]
    drawn = [p for p in state["postures"] if p["strokes"]]
    assert [p["strokes"] for p in drawn] == [len(p) for p in expected.postures] == [5, 5, 5]
    assert [p["selected"] for p in drawn] == expected.candidates
    assert state["current"] == 0
    assert state["results"] >= 1 and state["playing"]
    assert state["playback_frame"] is not None
    assert stroke_pixels(screenshot(work), side["layout"]["canvas"]) > 1500
    assert_recorded_equals_replayed(work)


@pytest.mark.gui
def test_missing_library_folder_shows_the_error_and_keeps_running(tmp_path, display_env,
                                                                  cmu_bodies):
    missing = tmp_path / "no such library"
    events = simulated_events(cmu_bodies, [(0, 250)], seed=2)
    proc, side, work = run_app(tmp_path, display_env, "--library", str(missing), log=events)
    state = side["state"]
    errors = [m["text"] for m in state["banner"] if m["level"] == "error"]
    assert any(str(missing) in e or missing.name in e for e in errors), state["banner"]
    assert state["library"]["demo"]  # the kiosk carries on with the demo library
    assert state["postures"][0]["candidates"] > 0
    banner = side["layout"]["banner"]
    img = screenshot(work)
    from sketchmo.app.gui import palette
    red = np.array(palette.ERROR_BG[:3]) * 255
    assert (np.abs(region(img, banner) - red).sum(-1) < 40).sum() > 2000  # the banner is shown
    assert_recorded_equals_replayed(work)


@pytest.mark.gui
def test_library_of_broken_files_shows_the_error_and_keeps_running(tmp_path, display_env,
                                                                   cmu_bodies):
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "a.bvh").write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n")
    (broken / "b.amc").write_text(":FULLY-SPECIFIED\n1\nroot 0 0 zero\n")
    (broken / "c.bvh").write_bytes(b"\x00\xff" * 100)
    events = simulated_events(cmu_bodies, [(1, 500)], seed=4)
    events.append(after(events, "retrieve"))
    proc, side, work = run_app(tmp_path, display_env, "--library", str(broken), log=events)
    state = side["state"]
    assert state["library"]["motions"] == 0
    assert "no usable motions" in (state["library_error"] or "")
    assert any(m["level"] == "error" and "no usable motions" in m["text"] for m in state["banner"])
    assert state["postures"][0]["strokes"] == 5 and state["results"] == 0
    assert stroke_pixels(screenshot(work), side["layout"]["canvas"]) > 500
    assert_recorded_equals_replayed(work)


@pytest.mark.gui
def test_log_with_bad_lines_is_replayed_with_a_warning(tmp_path, display_env, cmu_bodies):
    events = simulated_events(cmu_bodies, [(0, 800), (1, 300)], seed=6)
    work = tmp_path / "bad"
    work.mkdir()
    good = work / "good.jsonl"
    write_stroke_log(good, events, CANVAS)
    lines = good.read_text().splitlines()
    lines.insert(40, "{not json")
    lines.insert(90, '{"type": "move"')
    lines.insert(120, '"just a string"')
    lines.insert(200, '{"type": "select_posture", "t": 1.0, "index": 99}')
    bad = work / "bad.jsonl"
    bad.write_text("\n".join(lines) + "\n{\"type\": \"mo")  # and cut off at the end
    out = tmp_path / "out.png"
    env = dict(display_env, XDG_CACHE_HOME=str(tmp_path / "cache"),
               XDG_DATA_HOME=str(work / "data"))
    proc = subprocess.run([sys.executable, "-m", "sketchmo.app.cli", "gui", "--replay", str(bad),
                           "--record", str(work / "recorded.jsonl"), "--screenshot", str(out),
                           "--exit-after-replay"], env=env, capture_output=True, text=True,
                          timeout=90, cwd=work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    side = json.loads(Path(f"{out}").with_suffix(".png.json").read_text())
    state = side["state"]
    assert any(m["level"] == "warning" and "problem" in m["text"] for m in state["banner"])
    assert [p["strokes"] for p in state["postures"]][:2] == [5, 5]
    from sketchmo.app.gui.replay import logs_equal
    ok, why = logs_equal(read_stroke_log(bad).events, _events(work / "recorded.jsonl"))
    assert ok, why


@pytest.mark.gui
def test_unusable_log_and_no_replay_still_exit_cleanly(tmp_path, display_env):
    work = tmp_path / "nolog"
    work.mkdir()
    (work / "junk.jsonl").write_text("this is not a stroke log\n")
    env = dict(display_env, XDG_CACHE_HOME=str(tmp_path / "cache"),
               XDG_DATA_HOME=str(work / "data"))
    proc = subprocess.run([sys.executable, "-m", "sketchmo.app.cli", "gui", "--replay",
                           str(work / "junk.jsonl"), "--screenshot", str(work / "s.png"),
                           "--exit-after-replay", "--fullscreen"], env=env, capture_output=True,
                          text=True, timeout=90, cwd=work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    state = json.loads((work / "s.png.json").read_text())["state"]
    assert any(m["level"] == "error" and "cannot replay" in m["text"] for m in state["banner"])
    # The session was recorded to the sessions folder under XDG_DATA_HOME.
    sessions = list((work / "data" / "sketchmo" / "sessions").glob("session-*.jsonl"))
    assert len(sessions) == 1 and read_stroke_log(sessions[0]).canvas == CANVAS
    assert not (work / "imgui.ini").exists()


@pytest.mark.gui
def test_an_exception_in_a_frame_becomes_a_banner_not_a_crash(tmp_path, display_env, cmu_bodies):
    events = simulated_events(cmu_bodies, [(0, 250)], seed=8)
    env = dict(display_env, SKETCHMO_GUI_FAULT_FRAME="12")
    proc, side, work = run_app(tmp_path, env, log=events)
    assert "injected fault" in proc.stderr  # one line; the traceback goes to a log file
    assert "Traceback" in (work / "data" / "sketchmo" / "gui-errors.log").read_text()
    state = side["state"]
    assert any("internal error" in m["text"] and "injected fault" in m["text"]
               for m in state["banner"]), state["banner"]
    assert state["postures"][0]["candidates"] > 0  # and the app went on working
    assert_recorded_equals_replayed(work)


# -- reading the drawing: live candidates, the hint, swap, "not understood" ----------------

def strokes_of(events: list[dict], n: int) -> list[dict]:
    """The events of the first ``n`` strokes."""
    ups = [i for i, e in enumerate(events) if e["type"] == "up"]
    return events[:ups[n - 1] + 1]


def test_swap_sides_is_an_edit_event_that_old_logs_never_see():
    """swap_sides toggles one posture's reading, forgets its picks, is undone by a second
    one and reset by clear; a bad index is a warning; logs without it read as before."""
    from sketchmo.core.io.strokelog import PostureEditor

    down = {"type": "down", "t": 0.0, "x": 10.0, "y": 10.0, "p": 1.0}
    up = {"type": "up", "t": 0.1, "x": 10.0, "y": 90.0, "p": 1.0}
    warnings = []

    class Warn:
        def add(self, kind, message):
            warnings.append(kind)

    ed = PostureEditor(Warn())
    for ev in (down, up, {"type": "select_candidates", "t": 0.2, "posture": 0, "candidates": [1]}):
        ed.apply(ev)
    version = ed.current.version
    assert ed.apply({"type": "swap_sides", "t": 0.3, "posture": 0}) == "swap_sides"
    assert ed.current.swapped and ed.current.selected is None and ed.current.version > version
    ed.apply({"type": "swap_sides", "t": 0.4, "posture": 0})
    assert not ed.current.swapped
    ed.apply({"type": "swap_sides", "t": 0.5, "posture": 0})
    ed.apply({"type": "clear", "t": 0.6})
    assert not ed.current.swapped
    assert ed.apply({"type": "swap_sides", "t": 0.7, "posture": 3}) is None
    assert warnings == ["bad index"]
    header = json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})
    old = parse_stroke_log("\n".join([header, json.dumps(down), json.dumps(up)]) + "\n")
    assert not old.warnings and len(old.postures) == 1


def test_reading_of_a_partial_figure_and_its_left_right_swap(cmu_bodies):
    """Two strokes of a rule drawing are a trunk and the right arm, searchable but not
    complete, and say what is missing only when final; a swapped reading exchanges the
    figure's sides in the feature retrieval is given."""
    from sketchmo.app.gui.readout import read_posture
    from sketchmo.core.config import load_config
    from sketchmo.core.io.strokelog import parse_stroke_log as parse
    from sketchmo.core.sketch.settings import sketch_settings
    from sketchmo.core.model.body import MIRROR_LIMBS

    events = one_posture(cmu_bodies, 0, 400, seed=3, t0=0.0)
    header = json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})
    strokes = parse(header + "\n" + "\n".join(json.dumps(e) for e in events) + "\n").postures[0]
    sketch_cfg = sketch_settings(load_config(None))[0]
    two = read_posture(strokes[:2], sketch_cfg, CANVAS)
    assert two.searchable and not two.complete
    assert two.parts[1] == ["right arm"] and "left leg" in two.missing
    assert any("no left arm and no right leg and no left leg found" in m
               for m in two.messages(final=True))
    assert not any("found" in m for m in two.messages(final=False))
    assert not read_posture(strokes[:1], sketch_cfg, CANVAS).searchable  # a trunk, no limb
    full = read_posture(strokes, sketch_cfg, CANVAS)
    swapped = read_posture(strokes, sketch_cfg, CANVAS, swapped=True)
    assert full.complete and swapped.complete and not full.missing
    assert swapped.parts[1] == ["left arm"] and swapped.parts[4] == ["right leg"]
    np.testing.assert_allclose(swapped.labelled.directions,
                               np.asarray(full.labelled.directions)[MIRROR_LIMBS])


def _swap_on_ink() -> tuple:
    from sketchmo.app.gui import palette

    # The Swap button of a swapped posture: the accent at 55 % over the window's background.
    return tuple(c * 0.55 + b * 0.45 for c, b in zip(palette.ACCENT[:3], (0.08, 0.08, 0.09)))


SWAP_ON_INK = _swap_on_ink()


def canvas_ink_pixels(img: np.ndarray, rect: list[float], ink: tuple, tol: float = 45) -> int:
    """Pixels within ``tol`` (summed over RGB, 0..255) of the colour ``ink`` in ``rect``."""
    px = region(img, rect)
    return int((np.abs(px - np.array(ink[:3]) * 255).sum(-1) < tol).sum())


@pytest.mark.gui
def test_candidates_are_live_after_the_second_stroke_with_the_hint(tmp_path, display_env,
                                                                  cmu_library, cmu_bodies):
    from sketchmo.app.gui import palette
    from sketchmo.app.gui.canvas import HINT

    events = strokes_of(one_posture(cmu_bodies, 0, 400, seed=3, t0=0.0), 2)
    proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library), log=events)
    posture = side["state"]["postures"][0]
    assert posture["strokes"] == 2 and not posture["complete"]
    assert posture["candidates"] >= 8  # searched on the parts drawn, no fifth stroke needed
    layout = side["layout"]
    assert layout["candidates_final"] is False and len(layout["cells"]) >= 8
    assert layout["hint"] == HINT and "any order" in HINT
    img = screenshot(work)
    bg = np.array(palette.THUMBNAIL_BG) * 255
    for cell in layout["cells"]:
        assert (np.abs(region(img, cell) - bg).sum(-1) > 60).sum() > 150, cell
    chips = layout["part_chips"]
    found, not_found = chips["right arm"], chips["left leg"]
    assert canvas_ink_pixels(img, found, palette.CHIP_INK["right arm"]) > 100
    assert canvas_ink_pixels(img, not_found, palette.CHIP_INK["left leg"]) < 10
    # The second stroke is drawn in the right arm's ink (read as it), the first in the trunk's.
    assert layout["stroke_inks"] == [[round(c, 3) for c in palette.stroke_ink(p)[:3]]
                                     for p in (["head", "torso"], ["right arm"])]
    assert canvas_ink_pixels(img, layout["canvas"], palette.PART_INK["right arm"]) > 150
    assert canvas_ink_pixels(img, layout["swap_button"], SWAP_ON_INK) < 10  # not swapped
    assert_recorded_equals_replayed(work)


@pytest.mark.gui
def test_candidates_of_the_swapped_reading_are_tagged_on_their_tiles(tmp_path, display_env,
                                                                     cmu_library, cmu_bodies):
    """Both arms in one stroke, both legs in one: left and right are undecided, both
    readings are searched, and the tiles of the swapped one say so (a pen rarely hovers)."""
    from sketchmo.app.gui import palette
    from sketchmo.core.testing.drawing_ways import WAYS
    from sketchmo.core.testing.simulate import simulate_posture

    sim = simulate_posture(cmu_bodies[1][1200], 0.3, np.random.default_rng(4), canvas=CANVAS,
                           noise=1.0, way=WAYS["merged arms+legs"])
    proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library),
                               log=sim.events)
    layout = side["layout"]
    tagged = layout["cells_mirrored"]
    assert len(tagged) == len(layout["cells"]) >= 8 and 0 < sum(tagged) < len(tagged)
    tags = layout["cells_tag"]
    # Mirrored alone is "L/R swapped"; mirrored with the legs paired back, only the arms
    # are exchanged.
    assert all((t in ("L/R swapped", "arms swapped")) == m for t, m in zip(tags, tagged))
    assert {"", "L/R swapped"} <= set(tags) and set(tags) <= {"", "L/R swapped", "legs swapped",
                                                               "arms swapped"}
    img = screenshot(work)
    for cell, tag in zip(layout["cells"], tags):
        top = [cell[0], cell[1], cell[2], cell[1] + 22]
        n = canvas_ink_pixels(img, top, palette.MIRRORED_TAG_BG)
        assert (n > 150) if tag else (n < 10), (cell, tag, n)


@pytest.mark.gui
def test_swap_control_flips_the_reading_and_replays(tmp_path, display_env, cmu_library,
                                                    cmu_bodies):
    from sketchmo.app.gui import palette

    events = simulated_events(cmu_bodies, [(0, 400), (1, 1200)], seed=5)
    events.append(after(events, "swap_sides", posture=1))
    proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library), log=events)
    plain, swapped = side["state"]["postures"][:2]
    assert not plain["swapped"] and swapped["swapped"]
    assert plain["parts"][1] == ["right arm"] and swapped["parts"][1] == ["left arm"]
    assert swapped["parts"][3] == ["left leg"] and swapped["candidates"] >= 8
    layout = side["layout"]
    img = screenshot(work)
    # The swapped posture is the one being edited: its Swap button is highlighted (the
    # unswapped posture's is not: test_candidates_are_live_after_the_second_stroke...).
    assert side["state"]["current"] == 1
    assert canvas_ink_pixels(img, layout["swap_button"], SWAP_ON_INK) > 300
    # On the canvas the second stroke is now in the left arm's ink.
    assert layout["stroke_inks"][1] == [round(c, 3) for c in palette.PART_INK["left arm"][:3]]
    assert_recorded_equals_replayed(work)
    recorded = read_stroke_log(work / "recorded.jsonl")
    assert not recorded.warnings  # the swap is a known edit event
    assert [e for e in recorded.events if e["type"] == "swap_sides"][0]["posture"] == 1


@pytest.mark.gui
def test_a_misread_drawing_is_said_not_understood_with_its_strokes_labelled(
        tmp_path, display_env, cmu_library, cmu_bodies):
    """The threshold is config ([verdict] understood_min_score, the engine's verdict):
    raised above any score, every complete figure counts as misread, so the message and the
    stroke labels must appear; with the shipped threshold the same drawing is understood
    and says nothing of it."""
    from sketchmo.app.gui import palette

    events = simulated_events(cmu_bodies, [(1, 1200)], seed=5)
    strict = tmp_path / "strict.toml"
    strict.write_text("[verdict]\nunderstood_min_score = 1.0\n")
    runs = {}
    for name, extra in (("shipped", []), ("strict", ["--config", str(strict)])):
        proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library), *extra,
                                   log=events, name=name)
        runs[name] = (side, screenshot(work))
    ok, bad = runs["shipped"][0]["state"]["postures"][0], runs["strict"][0]["state"]["postures"][0]
    assert ok["complete"] and ok["understood"] and ok["best_score"] > 0.93
    assert not any("not understood" in m.lower() for m in ok["messages"])
    assert not bad["understood"]
    assert bad["messages"][0].startswith("Not understood: read as a figure, but no library "
                                         "posture is close")
    # Under the canvas: the message in warning ink; on the canvas: a label per stroke.
    layout = runs["strict"][0]["layout"]
    x0, _, x1, y1 = layout["canvas"]
    below = [x0 - 60, y1, x1 + 60, y1 + 140]
    warn_ok = canvas_ink_pixels(runs["shipped"][1], below, palette.WARN_TEXT)
    warn_bad = canvas_ink_pixels(runs["strict"][1], below, palette.WARN_TEXT)
    assert warn_bad > warn_ok + 200
    white = (1.0, 1.0, 1.0)  # the labels' backing (the paper is 36 away from it)
    assert (canvas_ink_pixels(runs["strict"][1], layout["canvas"], white, tol=15)
            > canvas_ink_pixels(runs["shipped"][1], layout["canvas"], white, tol=15) + 300)


@pytest.mark.gui
def test_writing_is_not_a_stick_figure_and_gets_no_candidates(tmp_path, display_env,
                                                              cmu_library):
    """Letters written on the canvas: the engine's verdict says "not a stick figure", the
    grid shows no tiles and the note under the canvas says why. Each stroke's role is
    written beside it, the labels clear of each other (close letters' labels were written
    over each other, "1: t 2: r 3: le")."""
    from sketchmo.core.testing.not_figures import drawing_events, written_word

    events = drawing_events(written_word("HELLO", (40, 220), 100))
    proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library),
                               log=events)
    p = side["state"]["postures"][0]
    assert p["labelled"] and not p["understood"] and p["candidates"] == 0
    assert p["messages"][0].startswith("Not understood: not a stick figure")
    labels = side["layout"]["role_labels"]
    assert [text.split(":")[0] for text, *_ in labels] == [str(i + 1) for i in range(p["strokes"])]
    boxes = [box for _, *box in labels]
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert not (a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]), labels


def test_a_stroke_read_as_the_head_alone_is_labelled_head():
    from sketchmo.app.gui.canvas import role_label

    assert role_label(1, ["head"]) == "2: head"
    assert role_label(0, ["head", "torso"]) == "1: torso"
    assert role_label(2, ["right arm"]) == "3: right arm"
    assert role_label(3, []) == "4: left out"


# -- input at its own rate: no pen sample lost to a slow frame ----------------------------

#: Every frame sleeps this long (the app's test hook): 5 fps, a busy machine.
SLOW_FRAME_MS = 200


def mouse_strokes(events: list[dict]) -> list[dict]:
    """Pen events as a mouse draws them: pressure 1, no point repeated within a stroke."""
    out = []
    for ev in events:
        if ev["type"] == "move" and out and (out[-1]["x"], out[-1]["y"]) == (ev["x"], ev["y"]):
            continue
        out.append(dict(ev, p=1.0))
    return out


@pytest.mark.gui
def test_a_slow_frame_loop_keeps_every_pointer_sample_with_its_time(tmp_path, display_env,
                                                                    cmu_bodies):
    """A drawn posture fed as mouse samples through the pointer queue (as GLFW's callbacks
    feed it) while every frame sleeps 200 ms: every sample is recorded, in canvas pixels,
    with the time it was given, though a frame takes in a dozen of them."""
    strokes = mouse_strokes(one_posture(cmu_bodies, 0, 400, seed=3, t0=0.0))
    work = tmp_path / "fed"
    work.mkdir()
    write_stroke_log(work / "fed.jsonl", strokes, CANVAS)
    env = dict(display_env, SKETCHMO_GUI_POINTER_LOG=str(work / "fed.jsonl"),
               SKETCHMO_GUI_FRAME_SLEEP_MS=str(SLOW_FRAME_MS))
    proc, side, run = run_app(tmp_path, env, "--stats", str(work / "stats.json"), name="slow")
    from sketchmo.app.gui.replay import logs_equal

    recorded = _events(run / "recorded.jsonl")
    ok, why = logs_equal(_events(work / "fed.jsonl"), recorded)
    assert ok, why
    phases = json.loads((work / "stats.json").read_text())["phases"]
    intervals = [ph["interval_ms_median"] for ph in phases.values()]
    assert min(intervals) >= SLOW_FRAME_MS  # the frames were slow ...
    span = strokes[-1]["t"] - strokes[0]["t"]
    assert len(strokes) > 4 * span * 1e3 / SLOW_FRAME_MS  # ... and took in many samples each
    assert side["state"]["postures"][0]["strokes"] == 5


@pytest.mark.gui
def test_pointer_moves_on_the_real_window_are_all_kept_at_5_fps(tmp_path, display_env):
    """xdotool moves the X pointer over the canvas (a 200 Hz stroke of 120 moves) while the
    app's frames take 200 ms: GLFW's callbacks queue every move and each becomes a stroke
    point, where sampling once per frame kept 3 or 4."""
    if shutil.which("xdotool") is None:
        pytest.skip("xdotool is not installed (apt-get install xdotool; tests/run.sh does)")
    work = tmp_path / "xdo"
    work.mkdir()
    env = dict(display_env, SKETCHMO_GUI_FRAME_SLEEP_MS=str(SLOW_FRAME_MS),
               XDG_CACHE_HOME=str(tmp_path / "cache"), XDG_DATA_HOME=str(work / "data"))
    # The mouse alone: a HID device of the machine taken for a tablet would hold the canvas.
    (work / "mouse.toml").write_text('[tablet]\ndevice = "mouse"\n')
    argv = [sys.executable, "-m", "sketchmo.app.cli", "gui", "--exit-after-replay",
            "--linger", "10", "--screenshot", str(work / "shot.png"),
            "--record", str(work / "recorded.jsonl"), "--config", str(work / "mouse.toml")]
    app = subprocess.Popen(argv, cwd=work, env=env, stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 90
        sidecar = work / "shot.png.json"
        while not sidecar.exists() and app.poll() is None and time.monotonic() < deadline:
            time.sleep(0.1)
        assert sidecar.exists(), app.stderr.read() if app.poll() is not None else "no screenshot"
        time.sleep(0.2)  # the sidecar is written whole before the next frame
        side = json.loads(sidecar.read_text())
        assert side["mouse_input"] == "callbacks", "no GLFW callbacks: the mouse is sampled per frame"
        x0, y0, x1, y1 = side["layout"]["canvas"]
        # The app's own window (GLFW sets its pid), not any window of that name.
        window = subprocess.run(["xdotool", "search", "--all", "--onlyvisible", "--pid",
                                 str(app.pid), "--name", "sketchmo"], env=env,
                                capture_output=True, text=True, timeout=30).stdout.split()
        assert len(window) == 1, f"windows of the app: {window}"
        moves = [(round(x0 + 60 + 2.5 * i), round((y0 + y1) / 2 + 40 * np.sin(i / 9)))
                 for i in range(1, 121)]
        start = (round(x0 + 60), round((y0 + y1) / 2))
        # --sync: the pointer is on the canvas before the button goes down.
        cmd = ["xdotool", "mousemove", "--sync", "--window", window[0], *map(str, start),
               "mousedown", "1"]
        for x, y in moves:
            cmd += ["mousemove", "--window", window[0], str(x), str(y), "sleep", "0.005"]
        cmd += ["mouseup", "1", "getmouselocation"]
        pointer = subprocess.run(cmd, env=env, check=True, timeout=30, capture_output=True,
                                 text=True).stdout.strip()
        out, err = app.communicate(timeout=60)
    finally:
        if app.poll() is None:
            app.kill()
    assert app.returncode == 0 and "Traceback" not in err, err[-3000:]
    events = _events(work / "recorded.jsonl")
    pen = [e for e in events if e["type"] in ("down", "move", "up")]
    assert [e["type"] for e in pen] == ["down"] + ["move"] * len(moves) + ["up"], (
        f"{len(pen)} pen events; pointer after the stroke: {pointer}; canvas {x0, y0, x1, y1};"
        f" app's stderr: {err[-1000:]!r}")
    # Each point where it was sent, in canvas pixels (the layout is rounded to 0.1 px).
    scale = (x1 - x0) / CANVAS[0]
    sent = np.array([start, *moves], float)
    got = np.array([[e["x"], e["y"]] for e in pen[:-1]])
    np.testing.assert_allclose(got, (sent - [x0, y0]) / scale, atol=0.5)
    assert all(b["t"] >= a["t"] for a, b in zip(pen, pen[1:]))


# -- nothing stale: what no longer describes the drawing is cleared or marked ---------------

@pytest.mark.gui
def test_after_clear_no_timing_or_latency_of_the_old_figure_is_shown(tmp_path, display_env,
                                                                    cmu_library, cmu_bodies):
    events = one_posture(cmu_bodies, 0, 400, seed=3, t0=0.0)
    drawn = list(events)
    events.append(after(events, "clear"))
    runs = sidecars_of(tmp_path, display_env, cmu_library, {"drawn": drawn, "cleared": events})
    shown = runs["drawn"]["layout"]["status_search"]
    assert shown[0].startswith("Last search: label") and "candidates shown" in shown[1]
    assert runs["drawn"]["state"]["candidate_latencies_ms"]
    cleared = runs["cleared"]
    assert cleared["state"]["candidate_latencies_ms"]  # measured, but of a figure now gone
    assert cleared["layout"]["status_search"] == []
    assert cleared["layout"]["candidates_title"] == "Candidates" and not cleared["layout"]["cells"]


@pytest.mark.gui
def test_motions_found_before_a_posture_was_added_are_marked_out_of_date(
        tmp_path, display_env, cmu_library, cmu_bodies):
    """Two postures searched, then a third drawn and a fourth begun: the results say the
    drawing changed, the status bar drops their timing, and the grid says whose candidates
    it shows while the posture being drawn is empty."""
    from sketchmo.app.gui.result import OUT_OF_DATE

    events = simulated_events(cmu_bodies, [(0, 400), (0, 470)], seed=7)
    events.append(after(events, "retrieve"))
    searched = list(events)
    events.append(after(events, "next_posture"))
    events += one_posture(cmu_bodies, 1, 1200, seed=4, t0=events[-1]["t"] + 0.3)
    events.append(after(events, "next_posture"))
    runs = sidecars_of(tmp_path, display_env, cmu_library,
                       {"searched": searched, "changed": events})
    before, changed = runs["searched"], runs["changed"]
    assert before["state"]["results"] >= 1 and not before["state"]["results_out_of_date"]
    assert before["layout"]["results_note"] is None
    assert any(t.startswith("Last search:") and "sequence" in t
               for t in before["layout"]["status_search"])
    assert before["layout"]["candidates_title"] == "Candidates for key posture 2"
    state = changed["state"]
    assert state["results"] >= 1 and state["results_out_of_date"] and state["current"] == 3
    assert changed["layout"]["results_note"] == OUT_OF_DATE
    assert not any("sequence" in t for t in changed["layout"]["status_search"])
    title = changed["layout"]["candidates_title"]
    assert title.startswith("Candidates for key posture 3") and "key posture 4 is empty" in title


# -- the grid's order, export feedback, chips and labels, side colours ----------------------

def test_chips_agree_with_the_strokes_and_labels_of_sparse_drawings(cmu_bodies):
    """Strokes of two to five points (what a slow frame loop used to record) can put a
    knee on its foot: that limb has no length and is not matched, though the stroke was
    read as the leg. Its chip must then say "read, too short" (partial), not "missing",
    and the canvas labels only the joints of matched limbs, so chips and labels agree."""
    from sketchmo.app.gui.readout import PARTS, read_posture
    from sketchmo.core.config import load_config
    from sketchmo.core.io.strokelog import parse_stroke_log as parse
    from sketchmo.core.model.body import LIMB_TO, STROKE_LIMBS
    from sketchmo.core.sketch.settings import sketch_settings

    sketch_cfg = sketch_settings(load_config(None))[0]
    header = json.dumps({"type": "session", "version": 1, "canvas": list(CANVAS)})
    rng = np.random.default_rng(0)
    for k in range(300):
        events = one_posture(cmu_bodies, k % 2, (300 + 31 * k) % 4000, seed=k, t0=0.0)
        strokes = parse(header + "\n" + "\n".join(json.dumps(e) for e in events)).postures[0]
        for st in strokes:  # keep a few points of each stroke, in order, a hand's jitter
            keep = np.sort(rng.choice(len(st.xy), min(len(st.xy), rng.integers(2, 5)),
                                      replace=False))
            st.xy, st.t, st.p = st.xy[keep] + rng.normal(0, 4, (len(keep), 2)), st.t[keep], st.p[keep]
        readout = read_posture(strokes, sketch_cfg, CANVAS)
        read = {p for parts in readout.parts for p in parts}
        found, partial = set(readout.found), set(readout.partial)
        assert not found & partial
        for part in PARTS[2:]:  # a part a stroke was read as has a chip that says so
            assert (part in read) == (part in found | partial), (k, part, readout.parts)
        labelled = readout.matched_joints
        for part, limbs in STROKE_LIMBS.items():
            if part != "torso" and part not in found | partial:
                assert not labelled[LIMB_TO[list(limbs)]].any(), (k, part)
        assert np.isfinite(readout.labelled.joints_px[labelled]).all()
        for part in partial:
            assert any(f"the {part} is too short to match" in m for m in readout.messages(True))
            assert not any(f"no {part}" in m for m in readout.messages(True))
    # The case the chips got wrong (a limb of no length) no longer occurs in this sample
    # since elbows and knees are placed where the straight stretches meet; the checks of
    # a partial part above stay for when it does.


@pytest.mark.gui
def test_merged_limbs_keep_side_colours_with_a_guessed_mark_and_tiles_say_their_order(
        tmp_path, display_env, cmu_library, cmu_bodies):
    """Both arms in one stroke and both legs in one: each stroke is drawn in its two sides'
    inks (the figure's right warm, left cool, never one mauve), the side joints' labels
    carry a "?" (the sides are guessed), and when the tiles take the readings in turn the
    heading says so."""
    from sketchmo.app.gui import palette
    from sketchmo.app.gui.candidates import READINGS_IN_TURN
    from sketchmo.core.testing.drawing_ways import WAYS
    from sketchmo.core.testing.simulate import simulate_posture

    sim = simulate_posture(cmu_bodies[1][1200], 0.3, np.random.default_rng(4), canvas=CANVAS,
                           noise=1.0, way=WAYS["merged arms+legs"])
    proc, side, work = run_app(tmp_path, display_env, "--library", str(cmu_library),
                               log=sim.events)
    layout = side["layout"]
    posture = side["state"]["postures"][0]
    assert posture["complete"]

    def ink(name):
        return [round(c, 3) for c in palette.PART_INK[name][:3]]

    merged = [i for i, parts in enumerate(posture["parts"])
              if {"right arm", "left arm"} <= set(parts) or {"right leg", "left leg"} <= set(parts)]
    assert merged
    for i in merged:
        limb = "arm" if "right arm" in posture["parts"][i] else "leg"
        assert sorted(layout["stroke_piece_inks"][i]) == sorted([ink(f"right {limb}"),
                                                                 ink(f"left {limb}")])
    img = screenshot(work)
    assert canvas_ink_pixels(img, layout["canvas"], palette.BOTH_SIDES_INK, tol=20) < 20
    for name in ("right leg", "left leg", "right arm", "left arm"):
        assert canvas_ink_pixels(img, layout["canvas"], palette.PART_INK[name], tol=30) > 60, name
    sided = [t for t in layout["joint_labels"] if t.startswith(("R ", "L "))]
    assert sided and all(t.endswith("?") for t in sided)
    scores = layout["cells_score"]
    in_order = all(a >= b for a, b in zip(scores, scores[1:]))
    assert layout["candidates_order"] == ("" if in_order else READINGS_IN_TURN)


# -- the kiosk's layout, scaled to the screen ------------------------------------------------

def _texts_outside_panels(layout: dict) -> list:
    """Every reported text box that runs past its panel's rectangle (0.5 px of rounding)."""
    bad = []
    for panel, text, x0, y0, x1, y1 in layout["texts"]:
        r = layout["panels"].get(panel)
        if r is None or x0 < r[0] - 0.5 or x1 > r[2] + 0.5 or y0 < r[1] - 0.5 or y1 > r[3] + 0.5:
            bad.append((panel, text, [x0, y0, x1, y1], r))
    return bad


@pytest.fixture(scope="session")
def kiosk_session(cmu_bodies) -> list[dict]:
    """Three postures, a search, and a fourth posture begun (its hint on the paper)."""
    events = simulated_events(cmu_bodies, [(0, 400), (0, 470), (1, 1200)], seed=7)
    events.append(after(events, "retrieve"))
    events.append(after(events, "next_posture"))
    return events


@pytest.fixture(scope="session")
def desktop_canvas_edge(tmp_path_factory, display_env, cmu_library, kiosk_session) -> float:
    """The canvas's edge in the 1600 x 1000 desktop window (pixels)."""
    tmp = tmp_path_factory.mktemp("desktop")
    proc, side, work = run_app(tmp, display_env, "--library", str(cmu_library),
                               log=kiosk_session)
    x0, _, x1, _ = side["layout"]["canvas"]
    assert not _texts_outside_panels(side["layout"])
    return x1 - x0


@pytest.mark.gui
@pytest.mark.parametrize("size", ["1280x800", "1920x1080", "3840x2160"])
def test_kiosk_layout_fits_the_screen_with_a_canvas_no_smaller_than_the_desktops(
        size, tmp_path, cmu_library, kiosk_session, desktop_canvas_edge):
    """--fullscreen on a screen of that size: the screenshot is the whole screen, no text
    runs past its panel (headings, hints, messages, the status bar wrap instead), the text
    grows with the screen, and the canvas is at least as large as the desktop window's."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libglx-mesa0)")
    xvfb, env = start_xvfb(size)
    try:
        proc, side, work = run_app(tmp_path, env, "--fullscreen", "--library", str(cmu_library),
                                   log=kiosk_session, timeout=240)
    finally:
        xvfb.terminate()
        xvfb.wait(timeout=10)
    w, h = (int(v) for v in size.split("x"))
    assert side["size"] == [w, h]
    layout = side["layout"]
    assert len(layout["texts"]) >= 8 and not _texts_outside_panels(layout)
    panels = layout["panels"]
    # The session ends drawing a new posture: its candidates are shown, stacked over the
    # result or (too short for both) in their tab.
    right = ["candidates", "result"] if layout["right_tabs"] is None else ["candidates"]
    assert [p for p in ("candidates", "result") if p in panels] == right
    for name in ("left", *right, "strip", "footer"):
        x0, y0, x1, y1 = panels[name]
        assert 0 <= x0 < x1 <= w + 0.5 and 0 <= y0 < y1 <= h + 0.5, (name, panels[name])
    hint = [t for t in layout["texts"] if t[0] == "canvas"]
    assert hint and "Draw key posture 4 here" in [t[1] for t in hint]
    x0, y0, x1, y1 = layout["canvas"]
    assert x1 - x0 >= desktop_canvas_edge and y1 - y0 >= desktop_canvas_edge
    line_h = max(t[5] - t[3] for t in layout["texts"])
    assert line_h >= 0.016 * h  # text scaled to the screen (17 px on 1000)
    assert side["state"]["results"] >= 1 and len(layout["cells"]) >= 8


@pytest.mark.gui
def test_a_laptop_window_puts_the_strip_under_the_results_and_keeps_a_large_canvas(
        tmp_path, cmu_library, kiosk_session, desktop_canvas_edge):
    """A desktop window on a 1366x768 laptop screen: with the key-posture strip under the
    canvas the canvas was 293 px (the strip and the messages took the rest); the strip
    now goes under the results, and the export folder is not cut to a few letters."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libglx-mesa0)")
    xvfb, env = start_xvfb("1366x768")
    try:  # the session up to its search: the motion found is shown
        proc, side, work = run_app(tmp_path, env, "--library", str(cmu_library),
                                   log=kiosk_session[:-1], timeout=240)
    finally:
        xvfb.terminate()
        xvfb.wait(timeout=10)
    layout = side["layout"]
    assert side["size"] == [1366, 768] and not layout["strip_under_canvas"]
    assert not _texts_outside_panels(layout)
    x0, y0, x1, y1 = layout["canvas"]
    assert y1 - y0 >= 0.6 * 768 and y1 - y0 >= desktop_canvas_edge
    strip, result = layout["panels"]["strip"], layout["panels"]["result"]
    assert strip[1] >= result[3] and strip[3] <= 768  # under the results, on the screen
    assert side["state"]["results"] >= 1
    assert layout["export_where"].endswith("/exports") and len(layout["export_where"]) >= 16


@pytest.mark.gui
@pytest.mark.parametrize("window", [("1024x600", "--fullscreen"), ("1366x768",)])
def test_a_short_window_shows_candidates_and_motion_in_turn_each_at_a_usable_size(
        window, tmp_path, cmu_library, kiosk_session):
    """A 1024x600 kiosk screen, and a laptop's window: stacked in the right column the
    candidate tiles were 40-58 px (a thumb's width) and the 3D view a 40-px strip. The
    two now take the column in turn under two tabs: the candidates while drawing, the
    motion after Find motion."""
    if shutil.which("Xvfb") is None:
        pytest.skip("Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libglx-mesa0)")
    size, *args = window
    xvfb, env = start_xvfb(size)
    try:
        sides = {name: run_app(tmp_path, env, *args, "--library", str(cmu_library), log=log,
                               name=name, timeout=240)[1]
                 for name, log in (("drawing", kiosk_session), ("found", kiosk_session[:-1]))}
    finally:
        xvfb.terminate()
        xvfb.wait(timeout=10)
    drawing, found = sides["drawing"]["layout"], sides["found"]["layout"]
    assert drawing["right_tabs"]["shown"] == "candidates" and "result" not in drawing["panels"]
    assert len(drawing["cells"]) >= 8 and not _texts_outside_panels(drawing)
    assert min(x1 - x0 for x0, _, x1, _ in drawing["cells"]) >= 64
    assert found["right_tabs"]["shown"] == "motion" and "candidates" not in found["panels"]
    x0, y0, x1, y1 = found["viewport"]
    assert y1 - y0 >= 150 and x1 - x0 >= 300 and not _texts_outside_panels(found)
    w, h = (int(v) for v in size.split("x"))
    for layout in (drawing, found):
        for name, (x0, y0, x1, y1) in layout["panels"].items():
            assert 0 <= x0 < x1 <= w + 0.5 and 0 <= y0 < y1 <= h + 0.5, (name, size)


@pytest.mark.parametrize("source", ["demo", "cmu"])
def test_the_3d_view_frames_every_frame_of_the_clip_whole(shared, source):
    """The demo jump's hands, raised at its top, went out of the viewport's top edge: the
    camera aimed 0.9 m over the ground whatever the clip."""
    from sketchmo.app.gui.playback import Playback
    from sketchmo.app.gui.result import Viewport3D
    from sketchmo.core.library.demo import demo_motions
    from sketchmo.core.library.scan import load_motion
    motions = (demo_motions() if source == "demo"
               else [load_motion(shared / "mocap" / "cmu" / m) for m in ("16/16_01.amc",
                                                                        "09/09_01.amc")])
    view = Viewport3D(renderer=None)
    for motion in motions:
        playback = Playback(motion, [])
        for frame in range(0, playback.n_frames, 3):
            playback.frame = float(frame)
            vp, _ = view.view(playback, 16 / 9)
            pts = playback.points[frame]
            pts = pts[np.isfinite(pts).all(axis=1)]
            clip = np.c_[pts, np.ones(len(pts))] @ vp.T
            ndc = clip[:, :2] / clip[:, 3:]
            assert np.abs(ndc).max() < 1.0, (motion.id, frame, np.abs(ndc).max(axis=0))
