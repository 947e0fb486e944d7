"""A large benchmark library made of real motions: every shared CMU ASF/AMC motion copied
``copies`` times with its joint rotations perturbed, written as real .amc files (so the
whole pipeline — parsing, FK, clustering, the motion graph — sees distinct data).

The files go to a temporary folder outside the repository (never committed); a folder
already holding a complete set is reused. Used by ``bench_scale.py``.
"""
from __future__ import annotations

import shutil
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

#: Per-file, per-channel constant offset of the joint rotations (degrees, s.d.) and the
#: amplitude of a slow drift on top (degrees), with periods of 2-6 s: clearly another
#: performance of the same move, still a plausible body.
OFFSET_DEG = 4.0
DRIFT_DEG = 3.0


def _parse_amc(path: Path) -> tuple[list[str], list[tuple[str, int]], np.ndarray]:
    """Header lines, the (bone, channel count) layout of a frame, and the values
    (frames, channels)."""
    lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().isdigit())
    header = lines[:start]
    layout: list[tuple[str, int]] = []
    values: list[float] = []
    frames = 0
    for line in lines[start:]:
        parts = line.split()
        if not parts:
            continue
        if len(parts) == 1 and parts[0].isdigit():
            frames += 1
            continue
        if frames == 1:
            layout.append((parts[0], len(parts) - 1))
        values.extend(float(v) for v in parts[1:])
    width = sum(n for _, n in layout)
    frames = len(values) // width
    return header, layout, np.asarray(values[: frames * width]).reshape(frames, width)


def _write_amc(path: Path, header: list[str], layout: list[tuple[str, int]],
               values: np.ndarray) -> None:
    template = "%d\n" + "".join(f"{name}" + " %.5g" * n + "\n" for name, n in layout)
    frames = np.concatenate([np.arange(1, len(values) + 1)[:, None], values], axis=1)
    body = (template * len(values)) % tuple(frames.ravel().tolist())
    path.write_text("\n".join(header) + "\n" + body, encoding="utf-8")


def _perturb_copy(job: tuple[Path, Path, int, float]) -> int:
    src, dst, seed, fps = job
    header, layout, values = _parse_amc(src)
    rng = np.random.default_rng(seed)
    t = np.arange(len(values)) / fps
    out = values.copy()
    col = 0
    for name, n in layout:
        if name != "root":  # the root's path stays; every joint's rotation changes
            offset = rng.normal(0.0, OFFSET_DEG, n)
            period = rng.uniform(2.0, 6.0, n)
            phase = rng.uniform(0, 2 * np.pi, n)
            out[:, col:col + n] += offset + DRIFT_DEG * np.sin(2 * np.pi * t[:, None] / period + phase)
        col += n
    _write_amc(dst, header, layout, out)
    return len(values)


def make_scale_library(source: Path, target: Path, copies: int, subjects: list[str] | None = None,
                       workers: int = 2) -> Path:
    """Write ``copies`` perturbed copies of every .amc below ``source`` (with its .asf and
    the CMU index.csv) to ``target/copyNN/<subject>/``; returns ``target``."""
    done = target / f"complete-{copies}.txt"
    if done.is_file():
        return target
    shutil.rmtree(target, ignore_errors=True)
    target.mkdir(parents=True)
    if (source / "index.csv").is_file():
        shutil.copy(source / "index.csv", target / "index.csv")
    jobs = []
    for k in range(copies):
        for sdir in sorted(p for p in source.iterdir() if p.is_dir()):
            if subjects and sdir.name not in subjects:
                continue
            out = target / f"copy{k:02d}" / sdir.name
            out.mkdir(parents=True)
            for asf in sdir.glob("*.asf"):
                shutil.copy(asf, out / asf.name)
            for n, amc in enumerate(sorted(sdir.glob("*.amc"))):
                jobs.append((amc, out / amc.name, 1000 * k + n + 7919 * int(sdir.name), 120.0))
    with ProcessPoolExecutor(workers) as pool:
        frames = sum(pool.map(_perturb_copy, jobs, chunksize=4))
    done.write_text(f"{len(jobs)} motions, {frames} frames\n", encoding="utf-8")
    return target
