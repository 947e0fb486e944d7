"""Labelling-speed benchmark: time per posture of :func:`label_posture`, per way of drawing.

Real postures (random frames of the *held-out* CMU subjects 09, 16, 127, 03, read from
../shared/mocap/cmu) are drawn by the simulator every way of
:data:`sketchmo.core.testing.drawing_ways.WAYS` (noise 1, random azimuth), written to and
read back from a stroke log (as the app gets them), and labelled. Per way the table gives
the labelling time per posture, wall clock and the process's own CPU time, median and
95th percentile (each drawing labelled ``--repeat`` times, in rounds through all drawings
in shuffled order, its fastest run kept: on a shared machine the others measure the
neighbours), and the joint error against the
posture the simulated person meant (% of figure height, median).

With ``--baseline CHECKOUT`` the same drawings are also labelled, in a child process, by
the code of another checkout of the project (e.g. ``git worktree add ../base main``),
timed in turns with this one, and the two outputs compared: joint differences in px (max
and median over all drawings and joints), drawings whose reading (rule / inferred, the
parts of each stroke, which limbs are present) changed.

Run by hand::

    python tests/benchmarks/bench_label_speed.py [--per-way 30] [--repeat 3] [--seed 1]
        [--baseline PATH] [--profile WAY] [--quick]
"""
from __future__ import annotations

import argparse
import json
import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

SHARED = Path(__file__).resolve().parents[3] / "shared"
HELD_OUT = ("09", "16", "127", "03")
CANVAS = (600, 600)
#: Motions read per subject (random frames of these are drawn).
MOTIONS_PER_SUBJECT = 4


def make_drawings(per_way: int, seed: int) -> list[dict]:
    """``per_way`` simulated drawings of each way: dicts with way, strokes (list of (n, 2)
    arrays, as read back from a stroke log) and the intended joints (12, 2) px."""
    from sketchmo.core.io.strokelog import parse_stroke_log
    from sketchmo.core.library.scan import load_motion
    from sketchmo.core.testing.drawing_ways import WAYS
    from sketchmo.core.testing.simulate import simulate_posture

    bodies = []
    for subject in HELD_OUT:
        for path in sorted((SHARED / "mocap" / "cmu" / subject).glob("*.amc"))[:MOTIONS_PER_SUBJECT]:
            bodies.append(load_motion(path).body)
    if not bodies:
        sys.exit(f"no CMU motions of subjects {', '.join(HELD_OUT)} under {SHARED}")
    rng = np.random.default_rng(seed)
    out = []
    for name, way in WAYS.items():
        for _ in range(per_way):
            body = bodies[int(rng.integers(len(bodies)))]
            frame = body[int(rng.integers(len(body)))]
            sim = simulate_posture(frame, float(rng.uniform(0, 2 * np.pi)), rng, noise=1.0,
                                   canvas=CANVAS, way=way)
            text = "\n".join([json.dumps({"type": "session", "version": 1,
                                          "canvas": list(CANVAS)})]
                             + [json.dumps(e) for e in sim.events])
            log = parse_stroke_log(text)
            out.append({"way": name, "strokes": [np.asarray(s.xy, float) for s in log.postures[0]],
                        "truth": np.asarray(sim.joints_px, float)})
    return out


def _sketch_settings():
    """The ``[sketch]`` settings as this checkout's labeller takes them: a SketchSettings,
    or the raw table for a checkout older than it (``--baseline``)."""
    from sketchmo.core.config import load_config
    cfg = load_config()
    try:
        from sketchmo.core.sketch.settings import sketch_settings
    except ImportError:
        return cfg["sketch"]
    return sketch_settings(cfg)[0]


def label_all(drawings: list[dict], repeat: int) -> list[dict]:
    """Label each drawing ``repeat`` times: its output and its fastest wall / CPU time.

    The runs go in rounds, each through every drawing in a new shuffled order: a slow
    spell of the machine (a neighbour on the host, a clock change) then costs a drawing
    one of its runs, not all of them, and not a whole way's drawings at once."""
    from sketchmo.core.sketch.label import label_posture

    cfg = _sketch_settings()
    label_posture(drawings[0]["strokes"], cfg, canvas=CANVAS)     # imports, caches
    walls = np.full((len(drawings), repeat), np.inf)
    cpus = np.full((len(drawings), repeat), np.inf)
    outputs = [None] * len(drawings)
    rng = np.random.default_rng(0)
    for r in range(repeat):
        for i in rng.permutation(len(drawings)):
            t, c = time.perf_counter(), time.process_time()
            outputs[i] = label_posture(drawings[i]["strokes"], cfg, canvas=CANVAS)
            walls[i, r] = time.perf_counter() - t
            cpus[i, r] = time.process_time() - c
    out = []
    for i, lp in enumerate(outputs):
        # (``reading`` in checkouts older than the rename, for --baseline)
        kind = lp.reading_kind if hasattr(lp, "reading_kind") else lp.reading
        out.append({"joints": lp.joints_px, "reading": kind, "parts": lp.parts,
                    "present": lp.present, "warnings": lp.warnings,
                    "wall": float(walls[i].min()), "cpu": float(cpus[i].min())})
    return out


def _child(args: argparse.Namespace) -> None:
    """Label the pickled drawings and pickle the results (run with another checkout)."""
    drawings = pickle.loads(Path(args.child_in).read_bytes())
    Path(args.child_out).write_bytes(pickle.dumps(label_all(drawings, args.repeat)))


def _run_checkout(checkout: Path, drawings_file: Path, out_file: Path, repeat: int) -> list[dict]:
    """Label in a child process that imports ``sketchmo`` from ``checkout`` (a namespace
    directory of symlinks put first on its path)."""
    ns = Path(tempfile.mkdtemp(prefix="bench-label-ns-"))
    (ns / "sketchmo").mkdir()
    for sub, src in (("core", "core"), ("app", "app"), ("config", "config")):
        (ns / "sketchmo" / sub).symlink_to(checkout.resolve() / src)
    env = dict(os.environ, PYTHONPATH=str(ns))
    code = ("import sys, runpy; sys.argv = sys.argv[1:]; "
            "runpy.run_path(sys.argv[0], run_name='__main__')")
    subprocess.run([sys.executable, "-c", code, str(Path(__file__).resolve()),
                    "--child-in", str(drawings_file), "--child-out", str(out_file),
                    "--repeat", str(repeat)], env=env, check=True, cwd=str(ns))
    return pickle.loads(out_file.read_bytes())


def _stats(rows: list[dict], key: str) -> tuple[float, float]:
    v = 1000.0 * np.array([r[key] for r in rows])
    return float(np.median(v)), float(np.percentile(v, 95))


def _joint_err(drawings: list[dict], rows: list[dict]) -> float:
    from sketchmo.core.model.body import figure_height
    errs = []
    for d, r in zip(drawings, rows):
        e = np.linalg.norm(r["joints"] - d["truth"], axis=1) / float(figure_height(d["truth"]))
        errs.extend(100.0 * e[np.isfinite(e)])
    return float(np.median(errs)) if errs else float("nan")


def _table(drawings: list[dict], runs: dict[str, list[dict]]) -> str:
    ways = list(dict.fromkeys(d["way"] for d in drawings))
    head = f"{'way':<22} | {'code':<8} | wall ms med / p95 | cpu ms med / p95 | joint err %H"
    lines = [head, "-" * len(head)]
    for way in ways + ["all"]:
        idx = [i for i, d in enumerate(drawings) if way in ("all", d["way"])]
        for name, rows in runs.items():
            sel = [rows[i] for i in idx]
            (wm, wp), (cm, cp) = _stats(sel, "wall"), _stats(sel, "cpu")
            lines.append(f"{way:<22} | {name:<8} | {wm:7.2f} / {wp:6.2f} | {cm:7.2f} / {cp:6.2f} "
                         f"| {_joint_err([drawings[i] for i in idx], sel):6.2f}")
    return "\n".join(lines)


def compare(drawings: list[dict], old: list[dict], new: list[dict]) -> str:
    """Joint differences (px) and changed readings between two runs on the same drawings."""
    diffs, changed, messages = [], [], []
    for i, (a, b) in enumerate(zip(old, new)):
        same_nan = np.array_equal(np.isnan(a["joints"]), np.isnan(b["joints"]))
        d = np.linalg.norm(a["joints"] - b["joints"], axis=1)
        diffs.extend(d[np.isfinite(d)])
        if (a["reading"] != b["reading"] or a["parts"] != b["parts"] or not same_nan
                or not np.array_equal(a["present"], b["present"])):
            changed.append(i)
        elif a.get("warnings") != b.get("warnings"):
            messages.append(i)
    diffs = np.asarray(diffs) if diffs else np.zeros(1)
    lines = [f"{len(drawings)} drawings: joint difference px max {diffs.max():.3g}, "
             f"median {np.median(diffs):.3g}, p99 {np.percentile(diffs, 99):.3g}; "
             f"joints moved > 1 px: {int((diffs > 1.0).sum())} of {len(diffs)}; "
             f"reading changed in {len(changed)} drawings, only the messages in "
             f"{len(messages)}"]
    for i in changed[:20]:
        lines.append(f"  #{i} ({drawings[i]['way']}): {old[i]['reading']} {old[i]['parts']} -> "
                     f"{new[i]['reading']} {new[i]['parts']}")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--per-way", type=int, default=30, help="drawings per way")
    ap.add_argument("--repeat", type=int, default=3, help="labellings per drawing (fastest kept)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--baseline", type=Path, help="another checkout to time and compare with")
    ap.add_argument("--profile", metavar="WAY", help="cProfile labelling the drawings of one way")
    ap.add_argument("--quick", action="store_true", help="CI smoke: 2 drawings a way, 1 run")
    ap.add_argument("--child-in", help=argparse.SUPPRESS)
    ap.add_argument("--child-out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child_in:
        return _child(args)
    if args.quick:
        args.per_way, args.repeat = min(args.per_way, 2), 1
    drawings = make_drawings(args.per_way, args.seed)
    if args.profile:
        import cProfile
        import pstats
        from sketchmo.core.sketch.label import label_posture
        cfg = _sketch_settings()
        sel = [d for d in drawings if d["way"] == args.profile] or sys.exit(f"no way {args.profile!r}")
        label_posture(sel[0]["strokes"], cfg, canvas=CANVAS)
        prof = cProfile.Profile()
        prof.enable()
        for _ in range(5):
            for d in sel:
                label_posture(d["strokes"], cfg, canvas=CANVAS)
        prof.disable()
        pstats.Stats(prof).sort_stats(os.environ.get("SORT", "cumulative")).print_stats(int(os.environ.get("NSTAT", "45")))
        return
    runs: dict[str, list[dict]] = {}
    if args.baseline is None:
        runs["this"] = label_all(drawings, args.repeat)
    else:
        with tempfile.TemporaryDirectory() as tmp:
            f_in, f_out = Path(tmp) / "drawings.pkl", Path(tmp) / "out.pkl"
            f_in.write_bytes(pickle.dumps(drawings))
            # In turns (baseline, this, baseline, this), fastest of each kept: the machine's
            # load changes over minutes.
            for turn in range(2):
                got = {"baseline": _run_checkout(args.baseline, f_in, f_out, args.repeat),
                       "this": label_all(drawings, args.repeat)}
                for name, rows in got.items():
                    if name not in runs:
                        runs[name] = rows
                    else:
                        for a, b in zip(runs[name], rows):
                            a["wall"], a["cpu"] = min(a["wall"], b["wall"]), min(a["cpu"], b["cpu"])
    n_ways = len({d["way"] for d in drawings})
    print(f"{len(drawings)} drawings ({n_ways} ways x {args.per_way}) of held-out CMU subjects "
          f"{', '.join(HELD_OUT)}; noise 1; fastest of {args.repeat} runs each"
          + (" (and of 2 turns)" if args.baseline else ""))
    print(_table(drawings, runs))
    if args.baseline is not None:
        print(compare(drawings, runs["baseline"], runs["this"]))


if __name__ == "__main__":
    main()
