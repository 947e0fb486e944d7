"""Index benchmark: per-query latency of brute force, the paper's tree, the exact k-d tree
and the float32 matrix product, and the paper tree's recall@4, at paper scale and 10×.

Paper scale: the paper indexed 222,584 projected postures (CMU, 2,434 files). We index the
198 shared CMU motions with the key-posture threshold lowered to 0.015 rad² (225,352
projected postures); the 10× index adds 9 perturbed copies of every projected posture
(each limb direction turned by a random angle, σ = 3°).

Queries: features of random indexed postures with every limb turned by σ = 10° (what a
sketch of that posture looks like to the index).

Run by hand: ``python tests/benchmarks/bench_index.py`` (about 3 minutes);
``--quick`` runs a small version (one subject, fewer queries) for CI.
"""
from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.search.index import PostureIndex

SHARED = Path(__file__).resolve().parents[3] / "shared"


def rotate(dirs: np.ndarray, sigma_deg: float, rng) -> np.ndarray:
    a = np.deg2rad(rng.normal(0, sigma_deg, dirs.shape[:-1]))
    c, s = np.cos(a), np.sin(a)
    x, y = dirs[..., 0], dirs[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


def timed(fn, queries) -> tuple[np.ndarray, list]:
    times, results = [], []
    for q in queries:
        t = time.perf_counter()
        results.append(fn(q))
        times.append(time.perf_counter() - t)
    return np.array(times) * 1e3, results


def bench(index: PostureIndex, label: str, n_queries: int, n_brute: int, rng) -> None:
    rows = rng.integers(0, index.n_projected, n_queries)
    queries = rotate(index.features[rows].reshape(-1, 11, 2).astype(np.float64), 10.0, rng)
    t = time.perf_counter()
    index.kdtree
    kd_build = time.perf_counter() - t
    t = time.perf_counter()
    index.paper_tree
    paper_build = time.perf_counter() - t
    print(f"\n{label}: {index.n_projected:,} projected postures "
          f"(k-d tree build {kd_build:.2f} s, paper tree build {paper_build:.1f} s, "
          f"{index.paper_tree.n_nodes:,} nodes)")
    print(f"{'method':<34}{'median ms':>10}{'p95 ms':>10}{'recall@4':>10}")
    ex_t, ex_r = timed(lambda q: index.search_rows(q, 4, "exact")[0], queries)
    results = {"exact (cKDTree)": (ex_t, ex_r)}
    results["matrix (float32 product)"] = timed(
        lambda q: index.search_rows(q, 4, "matrix")[0], queries[:n_brute])
    results["brute force (numpy float64)"] = timed(
        lambda q: index.search_rows(q, 4, "brute")[0], queries[:n_brute])
    for thr in (0.05, 0.3):
        results[f"paper tree (threshold {thr})"] = timed(
            lambda q, thr=thr: index.search_rows(q, 4, "paper", paper_threshold=thr)[0], queries)
    for name, (t_ms, res) in results.items():
        recall = np.mean([len(set(a) & set(b)) / 4 for a, b in zip(ex_r, res)])
        print(f"{name:<34}{np.median(t_ms):>10.3f}{np.percentile(t_ms, 95):>10.3f}{recall:>10.3f}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="small run for CI")
    args = ap.parse_args()
    rng = np.random.default_rng(2014)
    cfg = load_config()
    with tempfile.TemporaryDirectory() as tmp:
        cfg["index"]["cache_dir"] = tmp
        lib = SHARED / "mocap" / "cmu" / ("02" if args.quick else "")
        # Cold build and warm load at the default threshold.
        t = time.perf_counter()
        cold = open_library(cfg, lib)
        cold_s = time.perf_counter() - t
        t = time.perf_counter()
        warm = open_library(cfg, lib)
        warm.index.kdtree
        warm_s = time.perf_counter() - t
        print(f"default threshold {cfg['keyposture']['threshold']}: {cold.index.n_projected:,} "
              f"projected postures; cold build {cold_s:.1f} s, warm load {warm_s:.3f} s "
              f"(cached={warm.cached})")
        cfg["keyposture"]["threshold"] = 0.015
        cfg["features"]["views"] = 8  # the paper's 8 views
        paper = open_library(cfg, lib).index
    bench(paper, "paper scale", 50 if args.quick else 500, 10 if args.quick else 50, rng)
    if args.quick:
        return
    big_dirs = np.concatenate([paper.directions] + [
        rotate(paper.directions.astype(np.float64), 3.0, rng).astype(np.float32)
        for _ in range(9)])
    k = paper.n_key_postures
    big = PostureIndex(paper.motions, np.tile(paper.kp_motion, 10), np.tile(paper.kp_frame, 10),
                       np.tile(paper.kp_body, (10, 1, 1)), big_dirs,
                       np.tile(paper.visibility, (10, 1, 1)), paper.n_views, paper.params)
    del k
    bench(big, "10x paper scale", 300, 10, rng)


if __name__ == "__main__":
    main()
