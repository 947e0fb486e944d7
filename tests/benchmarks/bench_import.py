"""Import speed: parse + FK of the whole shared CMU set (and the BVH sets).

Run by hand: ``python tests/benchmarks/bench_import.py [--quick]``. Prints a table.
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

from sketchmo.core.library.scan import load_library

SHARED = Path(__file__).resolve().parents[3] / "shared"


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


if __name__ == "__main__":
    main()
