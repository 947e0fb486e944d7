"""GUI frame-time benchmark: the real app in a real window (Xvfb + Mesa llvmpipe when no
DISPLAY is set), measured by the app itself (``--stats``).

Two runs, each ``sketchmo gui --exit-after-replay --linger S --stats JSON``:

- idle: the window with an empty canvas (library loaded, nothing drawn);
- playing: a replayed session (real CMU postures drawn by the sketch simulator, a real
  two-trial CMU library) that ends with 16 candidate thumbnails on screen and the found
  motion playing in the 3D viewport, then ``S`` seconds of frames.

Per phase it prints the frame interval (wall time between frames: what the user sees)
and the app's own work per frame (Python + the GL calls it makes), median and 95th
percentile, and of that work the 3D viewport's drawing (on software GL its first call
also waits for the driver to finish drawing the last frame); the work's CPU time on the
GUI thread (what it costs without the time other processes or the driver's own threads
took: steadier on a busy machine); and the candidate latency (a posture's last pen-up to all its thumbnails
drawn) of every completed posture, and the reading + search done after every stroke
(the live candidate grid).

``--python NAME=PYTHON`` (repeatable) compares interpreters (another checkout's venv: a
before/after table): the playing run only, this interpreter ("this") and each named one in
turn, ``--rounds`` times, on the same replay; it prints every run and the median over the
rounds of each figure. On a busy machine wall times swing with the load from run to run;
taking the versions in turn spreads the load over both, and the CPU times are steadier.

Run by hand::

    python tests/benchmarks/bench_gui.py [--linger 6] [--size 1600x1000] [--quick]
        [--python before=/path/to/venv/bin/python --rounds 5]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

SHARED = Path(__file__).resolve().parents[2].parent / "shared"
TRIALS = ("14/14_06.amc", "14/14_14.amc")
CANVAS = (600, 600)


def start_xvfb(size: str) -> tuple[subprocess.Popen | None, dict]:
    env = dict(os.environ)
    if env.get("DISPLAY"):
        return None, env
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from virtual_display import start_xvfb as start

    try:
        proc, env = start(size)
    except RuntimeError as exc:
        sys.exit(f"bench_gui: no DISPLAY and {exc}")
    return proc, env


def make_library(root: Path) -> Path:
    lib = root / "cmu14"
    lib.mkdir()
    for rel in ("14/14.asf", *TRIALS):
        (lib / Path(rel).name).symlink_to(SHARED / "mocap" / "cmu" / rel)
    (lib / "index.csv").symlink_to(SHARED / "mocap" / "cmu" / "index.csv")
    return lib


def make_log(path: Path) -> None:
    from sketchmo.core.library.scan import load_motion
    from sketchmo.core.testing.simulate import simulate_session
    from sketchmo.core.io.strokelog import write_stroke_log

    bodies = [load_motion(SHARED / "mocap" / "cmu" / rel).body for rel in TRIALS]
    picks = np.stack([bodies[0][400], bodies[0][470], bodies[1][1200]])
    events, _ = simulate_session(picks, 0.25, np.random.default_rng(7), canvas=CANVAS, noise=1.0)
    events = events[:-1]
    events.append({"type": "retrieve", "t": events[-1]["t"] + 0.5})
    write_stroke_log(path, events, CANVAS)


def run(env: dict, work: Path, name: str, args: list[str], linger: float,
        python: str = sys.executable) -> dict:
    stats = work / f"{name}.json"
    argv = [python, "-m", "sketchmo.app.cli", "gui", "--exit-after-replay",
            "--linger", str(linger), "--stats", str(stats), "--record", str(work / f"{name}.jsonl"),
            "--screenshot", str(work / f"{name}.png"), *args]
    proc = subprocess.run(argv, env=env, cwd=work, capture_output=True, text=True, timeout=300)
    if proc.returncode != 0:
        sys.exit(f"bench_gui: the app failed ({proc.returncode}): {proc.stderr[-2000:]}")
    return json.loads(stats.read_text())


#: The figures of a playing phase compared between interpreters: (label, stats key).
COMPARED = (("work median", "work_ms_median"), ("work p95", "work_ms_p95"),
            ("CPU median", "work_cpu_ms_median"), ("CPU p95", "work_cpu_ms_p95"),
            ("3D view median", "viewport_ms_median"), ("interval median", "interval_ms_median"))


def playing_phase(stats: dict) -> dict:
    """The phase of a run's statistics with the result playing (16 thumbnails shown)."""
    return next(v for k, v in stats["phases"].items() if k.startswith("playing"))


def compare(env: dict, work: Path, common: list[str], pythons: list[tuple[str, str]],
            rounds: int, linger: float) -> None:
    """The playing run with each interpreter in turn, ``rounds`` times; print every run
    and the medians over the rounds."""
    runs: dict[str, list[dict]] = {name: [] for name, _ in pythons}
    print(f"{'run':<16} " + " ".join(f"{label:>15}" for label, _ in COMPARED) + "  (ms)")
    for r in range(rounds):
        for name, python in pythons:
            # Each interpreter its own cache: another checkout may store the index otherwise.
            env_n = dict(env, XDG_CACHE_HOME=str(work / "cache" / name))
            ph = playing_phase(run(env_n, work, f"playing-{name}", common, linger, python))
            runs[name].append(ph)
            print(f"{name + ' ' + str(r + 1):<16} "
                  + " ".join(f"{ph.get(key, np.nan):>15.2f}" for _, key in COMPARED), flush=True)
    for name, phs in runs.items():
        print(f"{name + ' median':<16} " + " ".join(
            f"{np.median([ph.get(key, np.nan) for ph in phs]):>15.2f}" for _, key in COMPARED))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--linger", type=float, default=6.0, help="seconds measured after the replay")
    ap.add_argument("--size", default="1600x1000", help="screen (and window) size")
    ap.add_argument("--quick", action="store_true", help="short run for CI")
    ap.add_argument("--keep", metavar="DIR", help="keep screenshots and stats here")
    ap.add_argument("--python", action="append", default=[], metavar="NAME=PYTHON",
                    help="compare with another interpreter (e.g. before=/venv/bin/python)")
    ap.add_argument("--rounds", type=int, default=5, help="runs per interpreter with --python")
    args = ap.parse_args()
    pythons = [("this", sys.executable)] + [tuple(p.split("=", 1)) for p in args.python]
    if any(len(p) != 2 or not p[1] for p in pythons):
        sys.exit("bench_gui: --python takes NAME=PYTHON")
    linger = 1.5 if args.quick else args.linger
    xvfb, env = start_xvfb(args.size)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            work = Path(args.keep) if args.keep else Path(tmp)
            work.mkdir(parents=True, exist_ok=True)
            w, h = args.size.split("x")
            (work / "bench.toml").write_text(f"[gui]\nwidth = {w}\nheight = {h}\ncandidates = 16\n")
            env = dict(env, XDG_CACHE_HOME=str(work / "cache"), XDG_DATA_HOME=str(work / "data"))
            lib = make_library(work) if not (work / "cmu14").exists() else work / "cmu14"
            make_log(work / "session.jsonl")
            common = ["--config", str(work / "bench.toml"), "--library", str(lib)]
            if args.python:
                compare(env, work, common + ["--replay", str(work / "session.jsonl")], pythons,
                        args.rounds, linger)
                return
            idle = run(env, work, "idle", common, linger)
            playing = run(env, work, "playing", common + ["--replay", str(work / "session.jsonl")],
                          linger)
    finally:
        if xvfb is not None:
            xvfb.terminate()
    print(f"GL renderer: {playing.get('gl_renderer', '?')}   window {args.size}")
    print(f"{'phase':<14} {'frames':>6} {'interval ms (median / p95)':>28} {'work ms (median / p95)':>24}"
          f" {'of which 3D view':>18} {'work CPU ms':>14}")
    rows = [("idle", idle["phases"].get("idle"))]
    rows += [(k, v) for k, v in playing["phases"].items() if k.startswith("playing")]
    for name, ph in rows:
        if not ph:
            continue
        print(f"{name:<14} {ph['frames']:>6} {ph['interval_ms_median']:>15.1f} / "
              f"{ph['interval_ms_p95']:>6.1f}    {ph['work_ms_median']:>12.1f} / {ph['work_ms_p95']:>6.1f}"
              f"    {ph.get('viewport_ms_median', 0.0):>6.1f} / {ph.get('viewport_ms_p95', 0.0):>5.1f}"
              f"    {ph.get('work_cpu_ms_median', 0.0):>5.1f} / {ph.get('work_cpu_ms_p95', 0.0):>5.1f}")
    lat = playing["candidate_latency_ms"]
    print("candidate latency ms (the pen-up completing a figure to all its thumbnails drawn): "
          + ", ".join(f"{v:.0f}" for v in lat))
    per_stroke = np.array(playing.get("stroke_update_ms") or [np.nan])
    print(f"read + search after each stroke (live candidates), {len(per_stroke)} strokes: "
          f"median {np.median(per_stroke):.1f} ms, p95 {np.percentile(per_stroke, 95):.1f} ms")
    print(f"thumbnails rendered: {playing['thumbnails_rendered']} (once each), "
          f"viewport renders: {playing['viewport_renders']}")


if __name__ == "__main__":
    main()
