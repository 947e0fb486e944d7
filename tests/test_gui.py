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


def test_png_round_trip(tmp_path):
    from sketchmo.app.gui.screenshot import read_png, write_png

    img = np.random.default_rng(0).integers(0, 256, (37, 53, 3), dtype=np.uint8)
    write_png(tmp_path / "x.png", img)
    np.testing.assert_array_equal(read_png(tmp_path / "x.png"), img)


def test_bad_gui_settings_fall_back_to_the_shipped_defaults_with_a_note():
    from sketchmo.app.gui.state import gui_settings
    from sketchmo.core.config import default_config

    shipped = default_config()["gui"]
    out, notes = gui_settings({"gui": {"canvas_size": [0, "x"], "idle_timeout_s": -3,
                                       "thumbnail_px": 96, "understood_min_score": 1.5}})
    assert out.canvas_size == tuple(float(v) for v in shipped["canvas_size"])
    assert out.idle_timeout_s == shipped["idle_timeout_s"]
    assert out.understood_min_score == shipped["understood_min_score"]
    assert out.thumbnail_px == 96
    assert len(notes) == 3 and all(n.startswith("[gui] ") for n in notes)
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
    first_log = state.record_path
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
    assert results is not None and len(results.candidates) > 0 and results.reading.complete
    state.reset()
    assert state.session.empty and not state.per_posture and state.record_path != first_log
    assert len(read_stroke_log(first_log).postures) == 1
    state.stop_recording()


# -- a real window ----------------------------------------------------------------------

@pytest.fixture(scope="session")
def display_env() -> dict[str, str]:
    """Environment for the app: the existing DISPLAY, or an Xvfb started here."""
    env = dict(os.environ)
    if env.get("DISPLAY"):
        yield env
        return
    if shutil.which("Xvfb") is None:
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
