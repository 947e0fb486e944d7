"""``sketchmo gui``: the kiosk app (see :mod:`sketchmo.app.gui`)."""
from __future__ import annotations

import argparse

from sketchmo.app.cli.common import config_from, error, limit_blas_threads


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("gui", help="the sketching app (pen tablet or mouse)")
    p.add_argument("--library", metavar="PATH",
                   help="folder of .asf/.amc/.bvh (default: [library] path, else the demo library)")
    p.add_argument("--config", metavar="FILE", help="TOML file merged over the defaults")
    p.add_argument("--replay", metavar="LOG",
                   help="feed a stroke log through the pen input path (a few events per frame)")
    p.add_argument("--record", metavar="LOG",
                   help="record the session to this file (default: a new file in [gui] sessions_dir)")
    p.add_argument("--screenshot", metavar="PNG",
                   help="save the window as PNG when the replay is done (and PNG.json: layout, state)")
    p.add_argument("--exit-after-replay", action="store_true",
                   help="quit with status 0 once the replay (and screenshot) is done")
    p.add_argument("--fullscreen", action="store_true",
                   help="kiosk mode: fullscreen, larger targets, idle reset, Esc resets")
    # Benchmark hooks (tests/benchmarks/bench_gui.py), not for users.
    p.add_argument("--stats", metavar="JSON", help=argparse.SUPPRESS)
    p.add_argument("--linger", metavar="S", type=float, default=0.0, help=argparse.SUPPRESS)
    p.set_defaults(func=run_gui)


def run_gui(args: argparse.Namespace) -> int:
    cfg = config_from(args)
    if cfg is None:
        return 2
    limit_blas_threads(cfg)  # the kiosk rasterises in software too: BLAS threads would compete
    try:
        from sketchmo.app.gui.main import Options, run
    except ImportError as exc:  # imgui-bundle / PyOpenGL missing or broken
        error(f"the GUI cannot start: {exc} (pip install imgui-bundle PyOpenGL glfw)")
        return 1
    options = Options(library=args.library, replay=args.replay, record=args.record,
                      screenshot=args.screenshot, exit_after_replay=args.exit_after_replay,
                      fullscreen=args.fullscreen, stats=args.stats, linger_s=max(0.0, args.linger))
    try:
        return run(cfg, options)
    except RuntimeError as exc:  # no display / no OpenGL context
        error(f"the GUI cannot start: {exc}")
        return 1
