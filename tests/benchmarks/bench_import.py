"""Import speed: parse + FK of the whole shared CMU set (and the BVH sets), and the AMC
readers file by file.

Run by hand: ``python tests/benchmarks/bench_import.py [--quick]``. Prints two tables:
load + FK per set, and per-file AMC parse time (CPU seconds) of the one-pass reader of
the regular layout against the line-by-line reader, same files, same run.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from sketchmo.core.io.asf_amc import _AmcLayout, _read_amc_general, _read_amc_regular, read_asf
from sketchmo.core.io.text import read_motion_text
from sketchmo.core.library.scan import load_library

SHARED = Path(__file__).resolve().parents[3] / "shared"


def parse_table(folder: Path) -> None:
    """Per-file CPU time of both AMC readers on every .amc below ``folder``."""
    files = sorted(folder.rglob("*.amc"))
    times: dict[str, list[float]] = {"regular (one pass)": [], "general (line by line)": []}
    same = 0
    for amc in files:
        asf = read_asf(amc.parent / f"{amc.stem.split('_')[0]}.asf")
        text = read_motion_text(str(amc), "AMC")
        layout = _AmcLayout(asf)
        t0 = time.process_time()
        fast = _read_amc_regular(text, layout)
        t1 = time.process_time()
        general = _read_amc_general(text, str(amc), layout)
        t2 = time.process_time()
        times["regular (one pass)"].append(t1 - t0)
        times["general (line by line)"].append(t2 - t1)
        same += fast is not None and all(np.array_equal(a, b) for a, b in zip(fast[:2], general[:2]))
    mb = sum(f.stat().st_size for f in files) / 2**20
    print(f"\nAMC parse, {len(files)} files, {mb:.0f} MB (CPU s; identical results: {same}/{len(files)})")
    print(f"{'reader':<26}{'total s':>9}{'median ms':>11}{'p95 ms':>9}{'max ms':>9}{'MB/s':>8}")
    for name, t in times.items():
        ms = np.array(t) * 1000
        print(f"{name:<26}{ms.sum() / 1000:>9.2f}{np.median(ms):>11.1f}"
              f"{np.percentile(ms, 95):>9.1f}{ms.max():>9.1f}{mb / (ms.sum() / 1000):>8.1f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="one CMU subject only (CI smoke)")
    args = ap.parse_args()
    sets = [("cmu/02", "CMU ASF/AMC, subject 02")] if args.quick else [
        ("cmu", "CMU ASF/AMC, all"), ("cmu-bvh", "CMU BVH"), ("bandai", "Bandai BVH")]
    print(f"{'set':<28}{'motions':>8}{'frames':>9}{'seconds':>9}{'frames/s':>10}")
    for folder, label in sets:
        t0 = time.perf_counter()
        lib = load_library(SHARED / "mocap" / folder)
        for m in lib.motions:
            m.points  # FK included  # noqa: B018
        dt = time.perf_counter() - t0
        print(f"{label:<28}{len(lib.motions):>8}{lib.n_frames:>9}{dt:>9.2f}{lib.n_frames / dt:>10.0f}")
    parse_table(SHARED / "mocap" / sets[0][0])


if __name__ == "__main__":
    main()
