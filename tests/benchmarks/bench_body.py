"""One body whatever the rig: single-posture success on held-out CMU subjects and on a
mixed-rig library (CMU ASF/AMC + CMU BVH + Bandai BVH).

Sketches are simulated drawings (noise 1, random azimuths, the drawing rule) of random
frames; the labeller puts the sketch's spine halfway along the drawn trunk, so the
library's spine should be the 3D point halfway along the pelvis -> neck chain on every rig
(``Motion.spine_chain``), not a rig-specific joint. Run by hand, before and after a change
to the body definition::

    python tests/benchmarks/bench_body.py [--trials 300] [--seed 3] [--quick]
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from sketchmo.core.config import load_config
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.retrieval.retriever import Retriever

sys.path.insert(0, str(Path(__file__).resolve().parent))
from retrieval_eval import sketch_of  # noqa: E402
from sketchmo.core.testing.evaluate import same_posture  # noqa: E402

SHARED = Path(__file__).resolve().parents[3] / "shared"
HELD_OUT = ("09", "16", "127", "03")


def success(loaded, retriever, cfg, motions: list[int], n: int, seed: int) -> tuple[float, float]:
    """Top-1 and top-4 single-posture success on ``n`` random frames of ``motions``."""
    rng = np.random.default_rng(seed)
    idx = loaded.index
    hits1 = hits4 = 0
    for _ in range(n):
        info = idx.motions[int(rng.choice(motions))]
        body = loaded.motion_body(info.id)
        f = int(rng.integers(len(body)))
        sk, _ = sketch_of(body[f], float(rng.uniform(0, 2 * np.pi)), rng, 1.0, cfg)
        cands = retriever.candidates(sk, 4)
        ok = [same_posture(c.body, body[f], c.motion, c.frame, info.id, f, info.fps)
              for c in cands]
        hits1 += bool(ok[:1] and ok[0])
        hits4 += any(ok)
    return 100.0 * hits1 / n, 100.0 * hits4 / n


def mixed_library(folder: Path, quick: bool) -> Path:
    """CMU subjects (ASF/AMC), the CMU BVH clips and the Bandai clips in one folder."""
    cmu = SHARED / "mocap" / "cmu"
    for subject in (("02", "16") if quick else ("02", "09", "14", "16", "127")):
        shutil.copytree(cmu / subject, folder / "cmu" / subject)
    shutil.copy(cmu / "index.csv", folder / "cmu" / "index.csv")
    shutil.copytree(SHARED / "mocap" / "cmu-bvh", folder / "cmu-bvh")
    bandai = sorted((SHARED / "mocap" / "bandai").glob("*.bvh"))
    (folder / "bandai").mkdir()
    for f in bandai[: 10 if quick else len(bandai)]:
        shutil.copy(f, folder / "bandai" / f.name)
    return folder


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=300)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="a few trials on small libraries (CI)")
    args = ap.parse_args()
    n = 20 if args.quick else args.trials
    with tempfile.TemporaryDirectory() as tmp:
        cfg = load_config()
        cfg["index"]["cache_dir"] = str(Path(tmp) / "cache")
        rows = []
        cmu = open_library(cfg, SHARED / "mocap" / "cmu")
        held = [i for i, m in enumerate(cmu.index.motions)
                if Path(m.source).parent.name in HELD_OUT]
        rows.append(("CMU library, held-out subjects' postures", len(cmu.index.motions),
                     *success(cmu, Retriever(cmu, cfg), cfg, held, n, args.seed)))
        mixed = open_library(cfg, mixed_library(Path(tmp) / "mixed", args.quick))
        r = Retriever(mixed, cfg)
        for rig in ("cmu_asf", "cmu_bvh", "bandai"):
            of_rig = [i for i, m in enumerate(mixed.index.motions) if m.rig == rig]
            rows.append((f"mixed library, {rig} postures", len(mixed.index.motions),
                         *success(mixed, r, cfg, of_rig, n, args.seed)))
    print(f"single-posture success, {n} simulated sketches per row (noise 1, the rule)")
    print(f"{'sketches of':44s} {'motions':>8s} {'top-1 %':>8s} {'top-4 %':>8s}")
    for name, motions, top1, top4 in rows:
        print(f"{name:44s} {motions:8d} {top1:8.1f} {top4:8.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
