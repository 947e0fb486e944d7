"""Paper-scale library: cold build, warm load, memory, cache size and query latency tails.

The library is every shared CMU ASF/AMC motion copied ``--copies`` times (default 12:
2,376 motions, about 12x the shared set; the paper indexed the whole CMU database, 2,434
files) with perturbed joint rotations, written as .amc files to a temporary folder outside
the repository (``scale_library.py``; reused when complete). Every measurement runs in its
own process, as a user meets it:

- cold build: ``sketchmo index`` with an empty cache (wall time, peak RSS of the process
  and its scan workers), and the cache's size on disk;
- warm load: ``open_library`` from the cache; GUI library open: what the GUI's loading
  thread does (``open_library``, ``Retriever``, ``prepare()``);
- queries: all stroke logs (simulated drawings of library postures, one and three
  postures each) in one ``sketchmo query --json`` process; p50/p95/max of every stage of
  the JSON ``timing_ms``, and the process's peak RSS;
- start-up: ``sketchmo --help``, and a one-log ``sketchmo query`` on the cached library.

``--python`` runs the same measurements with another interpreter (an older checkout's
venv) for before/after tables. ``--quick`` is the CI smoke version (one subject, two
copies). Run by hand: ``python tests/benchmarks/bench_scale.py [--copies 12]``.
"""
from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from scale_library import make_scale_library  # noqa: E402

SHARED = Path(__file__).resolve().parents[3] / "shared"

#: The issue's targets (None = report only).
TARGETS = {"cold build s": 120.0, "query RSS MB": 1500.0, "GUI open (warm) s": 2.0,
           "one-posture total p95 ms": 10.0, "three-posture total p95 ms": 60.0,
           "sketchmo --help s": 0.2, "one-log query s": 0.4}

_RUNNER = r"""
import json, resource, subprocess, sys, time
t = time.perf_counter()
p = subprocess.run(sys.argv[1:], capture_output=True, text=True)
wall = time.perf_counter() - t
use = resource.getrusage(resource.RUSAGE_CHILDREN)
rss, cpu = use.ru_maxrss / 1024.0, use.ru_utime + use.ru_stime
print(json.dumps({"wall": wall, "rss_mb": rss, "cpu": cpu, "rc": p.returncode, "out": p.stdout,
                  "err": p.stderr[-3000:]}))
"""

_OPEN = r"""
import sys, time, json
t = time.perf_counter()
from sketchmo.core.config import load_config
from sketchmo.core.build.pipeline import open_library
cfg = load_config()
opened = open_library(cfg, sys.argv[1])
if sys.argv[2] == "gui":
    from sketchmo.core.retrieval.retriever import Retriever
    Retriever(opened, cfg).prepare()
print(json.dumps({"s": time.perf_counter() - t, "cached": opened.cached}))
"""


def measure(cmd: list[str], env: dict) -> dict:
    """Run ``cmd`` in a fresh process: wall seconds, peak RSS (MB) and CPU seconds of it
    and its children (CPU time says what wall time would be on an idle machine)."""
    proc = subprocess.run([sys.executable, "-c", _RUNNER, *cmd], env=env, capture_output=True,
                          text=True)
    out = json.loads(proc.stdout)
    if out["rc"] != 0:
        raise SystemExit(f"{' '.join(cmd[:4])} failed:\n{out['err']}")
    return out


def write_logs(python: str, library: Path, folder: Path, n_each: int, env: dict) -> list[Path]:
    """Simulated drawings of library postures: n one-posture and n three-posture logs."""
    script = r"""
import sys, numpy as np
from pathlib import Path
from sketchmo.core.config import load_config
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.testing.simulate import write_simulated_log
opened = open_library(load_config(), sys.argv[1])
rng = np.random.default_rng(11)
out, n = Path(sys.argv[2]), int(sys.argv[3])
for i in range(2 * n):
    m = opened.index.motions[int(rng.integers(len(opened.index.motions)))]
    body = opened.motion_body(m.id)
    k = 1 if i < n else 3
    frames = np.sort(rng.choice(len(body), k, replace=False))
    name = ("one" if k == 1 else "three") + f"_{i:03d}.jsonl"
    write_simulated_log(out / name, np.asarray(body[frames]), float(rng.uniform(0, 2 * np.pi)),
                        rng, noise=1.0)
"""
    folder.mkdir(parents=True, exist_ok=True)
    subprocess.run([python, "-c", script, str(library), str(folder), str(n_each)], env=env,
                   check=True)
    return sorted(folder.glob("*.jsonl"))


def stage_stats(lines: list[str]) -> dict[str, dict[str, float]]:
    """p50/p95/max (ms) of each timing stage and the total, per log kind."""
    rows: dict[str, list[dict]] = {"one": [], "three": []}
    for line in lines:
        d = json.loads(line)
        t = d["timing_ms"]
        t = {**t, "search+sequence": t["search"] + t["sequence"],
             "total": t["label"] + t["search"] + t["sequence"]}
        rows["one" if Path(d["log"]).name.startswith("one") else "three"].append(t)
    out = {}
    for kind, ts in rows.items():
        for stage in ("label", "search", "sequence", "search+sequence", "total"):
            a = np.array([t[stage] for t in ts])
            out[f"{kind}-posture {stage}"] = {"p50": float(np.median(a)),
                                             "p95": float(np.percentile(a, 95)),
                                             "max": float(a.max())}
    return out


def du_mb(folder: Path) -> float:
    return sum(f.stat().st_size for f in folder.rglob("*") if f.is_file()) / 2**20


def run(python: str, library: Path, cache: Path, logs: list[Path], make_logs,
        keep_cache: bool = False) -> dict:
    env = {**os.environ, "XDG_CACHE_HOME": str(cache)}
    if not keep_cache:
        shutil.rmtree(cache, ignore_errors=True)
    res: dict = {}
    cold = measure([python, "-m", "sketchmo.app.cli", "index", "--library", str(library),
                    "--json"], env)
    built = json.loads(cold["out"])
    build = "index from the kept cache" if built["cached"] else "cold build"
    res.update({"motions": built["motions"], "frames": built["frames"],
                "projected postures": built["projected_postures"],
                f"{build} s": cold["wall"], f"{build} CPU s": cold["cpu"],
                "build peak RSS MB": cold["rss_mb"],
                "cache MB": du_mb(cache)})
    for label, mode in (("warm load", "load"), ("GUI open (warm)", "gui")):
        walls, cpus, rss = [], [], 0.0
        for _ in range(3):
            m = measure([python, "-c", _OPEN, str(library), mode], env)
            walls.append(m["wall"])
            cpus.append(m["cpu"])
            rss = max(rss, m["rss_mb"])
        res[f"{label} s"] = float(np.median(walls))
        res[f"{label} CPU s"] = float(np.median(cpus))
        res[f"{label} RSS MB"] = rss
    if not logs:  # drawn from this build (the first run is this checkout's)
        logs.extend(make_logs(env))
    q = measure([python, "-m", "sketchmo.app.cli", "query", "--library", str(library), "--log",
                 *map(str, logs), "--json"], env)
    res["query RSS MB"] = q["rss_mb"]
    res["stages"] = stage_stats(q["out"].splitlines())
    helps = [measure([python, "-m", "sketchmo.app.cli", "--help"], env) for _ in range(5)]
    res["sketchmo --help s"] = float(np.median([h["wall"] for h in helps]))
    res["sketchmo --help CPU s"] = float(np.median([h["cpu"] for h in helps]))
    one = [measure([python, "-m", "sketchmo.app.cli", "query", "--library", str(library),
                    "--log", str(logs[0]), "--json"], env) for _ in range(3)]
    res["one-log query s"] = float(np.median([o["wall"] for o in one]))
    res["one-log query CPU s"] = float(np.median([o["cpu"] for o in one]))
    st = res["stages"]
    res["one-posture total p95 ms"] = st["one-posture total"]["p95"]
    res["three-posture total p95 ms"] = st["three-posture total"]["p95"]
    return res


def report(results: dict[str, dict]) -> None:
    names = list(results)
    # Every measure any run has (a kept cache's run has no cold build, another run may).
    keys = list(dict.fromkeys(k for r in results.values() for k in r if k != "stages"))
    print(f"{'measure':<34}" + "".join(f"{n:>14}" for n in names) + f"{'target':>10}")
    for k in keys:
        cells = [results[n].get(k, "-") for n in names]
        vals = "".join(f"{v:>14,.3f}" if isinstance(v, float) else
                       f"{v:>14,}" if isinstance(v, int) else f"{v:>14}" for v in cells)
        target = TARGETS.get(k)
        print(f"{k:<34}{vals}{'' if target is None else f'{target:>10g}'}")
    print("\nper stage, ms (p50 / p95 / max):")
    for stage in next(iter(results.values()))["stages"]:
        cells = "".join(f"{s['p50']:>8.1f}/{s['p95']:>6.1f}/{s['max']:>6.1f}"
                        for s in (results[n]["stages"][stage] for n in names))
        print(f"  {stage:<32}{cells}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="CI smoke run (one subject, 2 copies)")
    ap.add_argument("--copies", type=int, default=12, help="perturbed copies of the CMU set")
    ap.add_argument("--logs", type=int, default=60, help="logs of each kind (1 and 3 postures)")
    ap.add_argument("--library", type=Path, default=None,
                    help="where the generated library goes (default: a temp folder)")
    ap.add_argument("--python", action="append", default=[], metavar="NAME=PYTHON",
                    help="also measure with another interpreter (e.g. before=/venv/bin/python)")
    ap.add_argument("--cache", type=Path, default=None, metavar="DIR",
                    help="keep each interpreter's cache under DIR/NAME and reuse it (the cold "
                         "build is then measured only when that cache is empty): iterate on "
                         "queries without a 5-minute build each time")
    args = ap.parse_args()
    copies, subjects, n_logs = (2, ["02"], 6) if args.quick else (args.copies, None, args.logs)
    tmp = Path(tempfile.mkdtemp(prefix="sketchmo-bench-scale-"))
    library = args.library or (tmp / "library" if args.quick
                               else Path(tempfile.gettempdir()) / f"sketchmo-scale-x{copies}")
    t0 = time.perf_counter()
    make_scale_library(SHARED / "mocap" / "cmu", library, copies, subjects)
    print(f"library: {library} ({copies} perturbed copies; made or found in "
          f"{time.perf_counter() - t0:.0f} s)", flush=True)
    interpreters = {"this": sys.executable}
    interpreters.update(dict(p.split("=", 1) for p in args.python))
    try:
        logs: list[Path] = []

        def make_logs(env: dict) -> list[Path]:
            return write_logs(sys.executable, library, tmp / "logs", n_logs, env)

        caches = args.cache or tmp
        results = {name: run(py, library, caches / f"cache-{name}", logs, make_logs,
                             keep_cache=args.cache is not None)
                   for name, py in interpreters.items()}
        report(results)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
