"""Motion libraries: scan a folder of .asf/.amc/.bvh files into motions on the 12-joint body.

A broken or unreadable file is reported (file, line, reason) and skipped; the rest loads.
"""
from __future__ import annotations

import csv
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from sketchmo.core.errors import MotionFileError, RigError, SketchmoError
from sketchmo.core.io.asf_amc import AsfSkeleton, load_asf_amc, read_asf
from sketchmo.core.io.bvh import detect_unit, read_bvh, scale_motion
from sketchmo.core.library.settings import LibrarySettings
from sketchmo.core.model.body import figure_height
from sketchmo.core.model.motion import Motion
from sketchmo.core.model.rigs import attach_body, load_profiles

MOTION_SUFFIXES = (".amc", ".bvh")

#: progress(done, total, what) — called after each file.
Progress = Callable[[int, int, str], None]


@dataclass
class SkippedFile:
    """A file the scan could not use, with a one-line reason."""

    file: str
    error: str
    line: int | None = None


@dataclass
class Library:
    """Motions loaded from one folder (or the demo library)."""

    root: str
    motions: list[Motion]
    skipped: list[SkippedFile] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.by_id = {m.id: m for m in self.motions}

    @property
    def n_frames(self) -> int:
        return sum(m.n_frames for m in self.motions)


def library_files(root: str | Path, suffixes: tuple[str, ...], names: tuple[str, ...] = ()
                  ) -> list[tuple[str, os.stat_result]]:
    """Every file below ``root`` (or ``root`` itself, a file) whose suffix (lower case) is
    one of ``suffixes`` or whose name is one of ``names``: its path relative to the
    library's folder, POSIX style, and its stat, in the order of sorted paths (component
    by component, as :class:`pathlib.Path` sorts).

    Symlinked folders are followed (a library is often assembled from links to where the
    data lives), each real folder once, so a link loop ends. One ``os.scandir`` walk with
    one stat per file: at 2,400 files pathlib's ``rglob``, ``is_file``, ``stat`` and
    ``relative_to`` took 0.1 s of every library load.
    """
    root = Path(root)
    if root.is_file():
        return [(root.name, root.stat())]
    found: list[tuple[tuple[str, ...], os.stat_result]] = []
    seen: set[str] = set()

    def walk(folder: str, parts: tuple[str, ...]) -> None:
        real = os.path.realpath(folder)
        if real in seen:
            return
        seen.add(real)
        try:
            entries = list(os.scandir(folder))
        except OSError:
            return  # an unreadable folder holds nothing for us (as pathlib's rglob)
        for entry in entries:
            if entry.is_dir():
                walk(entry.path, parts + (entry.name,))
            elif ((os.path.splitext(entry.name)[1].lower() in suffixes
                   or entry.name in names) and entry.is_file()):
                found.append((parts + (entry.name,), entry.stat()))

    walk(str(root), ())
    found.sort(key=lambda item: item[0])
    return [("/".join(parts), st) for parts, st in found]


def motion_files(root: str | Path) -> list[Path]:
    """Every .amc and .bvh below ``root`` (recursive through symlinked folders, sorted;
    see :func:`library_files`); ``root`` may be one file."""
    root = Path(root)
    if root.is_file():
        return [root]
    return [root / rel for rel, _st in library_files(root, MOTION_SUFFIXES)]


def _find_asf(amc: Path) -> Path:
    folder = amc.parent
    subject = amc.stem.split("_")[0]
    for cand in (folder / f"{subject}.asf", folder / f"{subject}.ASF"):
        if cand.is_file():
            return cand
    asfs = sorted(folder.glob("*.asf")) + sorted(folder.glob("*.ASF"))
    if len(asfs) == 1:
        return asfs[0]
    if not asfs:
        raise MotionFileError(str(amc), "no .asf skeleton beside this .amc")
    raise MotionFileError(str(amc), f"several .asf files beside this .amc and none is {subject}.asf")


@dataclass
class CmuIndex:
    """``index.csv`` of the CMU database: (subject, trial) → description, fps."""

    entries: dict[tuple[int, int], tuple[str, float]]

    @classmethod
    def find(cls, start: Path, levels: int = 3) -> "CmuIndex | None":
        folder = start if start.is_dir() else start.parent
        for _ in range(levels + 1):
            f = folder / "index.csv"
            if f.is_file():
                try:
                    return cls.read(f)
                except (OSError, ValueError, KeyError, csv.Error):
                    return None
            if folder.parent == folder:
                break
            folder = folder.parent
        return None

    @classmethod
    def read(cls, path: Path) -> "CmuIndex":
        entries = {}
        with open(path, newline="", encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                try:
                    entries[(int(row["subject"]), int(row["trial"]))] = (
                        row.get("description", "").strip(), float(row.get("fps") or 120))
                except ValueError:
                    continue
        return cls(entries)

    def lookup(self, stem: str) -> tuple[str, float] | None:
        parts = stem.split("_")
        if len(parts) != 2:
            return None
        try:
            return self.entries.get((int(parts[0]), int(parts[1])))
        except ValueError:
            return None


def load_motion(path: str | Path, profiles: dict | None = None, default_fps: float = 120.0,
                cmu_index: CmuIndex | None = None,
                asf_cache: dict[Path, AsfSkeleton] | None = None) -> Motion:
    """Load one .amc (with its subject's .asf beside it) or .bvh file onto the 12-joint body.

    Parameters
    ----------
    path : .amc or .bvh file
    profiles : rig profiles (default: the built-in ones)
    default_fps : frame rate for AMC files the CMU index does not list
    cmu_index : CmuIndex, optional
        Descriptions and frame rates; looked up beside the file when not given.

    Returns
    -------
    Motion
        Metres, Y up, with ``rig``, ``body_points`` and ``driving`` set.

    Raises
    ------
    MotionFileError, RigError
    """
    path = Path(path)
    profiles = profiles if profiles is not None else load_profiles()
    if cmu_index is None:
        cmu_index = CmuIndex.find(path)
    suffix = path.suffix.lower()
    desc = ""
    if suffix == ".amc":
        asf_path = _find_asf(path)
        asf = None
        if asf_cache is not None:
            asf = asf_cache.get(asf_path)
        if asf is None:
            asf = read_asf(asf_path)
            if asf_cache is not None:
                asf_cache[asf_path] = asf
        fps = default_fps
        info = cmu_index.lookup(path.stem) if cmu_index else None
        if info:
            desc, fps = info
        motion = load_asf_amc(asf_path, path, fps, asf)
        _attach(motion, profiles)
    elif suffix == ".bvh":
        motion = read_bvh(path)  # a truncated file warns (the library collects it)
        _attach(motion, profiles)
        # Unit detection from the body's posture-independent size on frame 0.
        size = float(figure_height(motion.slice(0, 1).body)[0])
        _unit, scale = detect_unit(size)
        scale_motion(motion, scale)
        desc = path.stem.replace("dataset-1_", "").replace("_", " ")
    else:
        raise MotionFileError(str(path), f"unsupported file type {path.suffix!r} (want .amc or .bvh)")
    motion.description = desc
    if not np.all(np.isfinite(motion.body)):
        raise MotionFileError(str(path), "forward kinematics gave non-finite positions")
    return motion


def _attach(motion: Motion, profiles: dict) -> None:
    try:
        attach_body(motion, profiles)
    except RigError as exc:
        raise RigError(f"{motion.source}: {exc}") from None


def _load_one(f: Path, profiles: dict, default_fps: float, cmu_index: CmuIndex | None,
              asf_cache: dict[Path, AsfSkeleton]) -> tuple[Motion | SkippedFile, list[str]]:
    """One file: its motion (or why it was skipped) and the warnings it raised."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            m = load_motion(f, profiles, default_fps, cmu_index or CmuIndex.find(f, levels=1),
                            asf_cache)
        return m, [str(w.message) for w in caught]
    except MotionFileError as exc:
        return SkippedFile(str(f), str(exc), exc.line), []
    except SketchmoError as exc:
        return SkippedFile(str(f), str(exc)), []
    except (ValueError, IndexError, MemoryError, OverflowError) as exc:
        return SkippedFile(str(f), f"{f}: cannot read ({type(exc).__name__}: {exc})"), []


def _scan_group(job: tuple) -> list[tuple[int, Any, list[str]]]:
    """Load one folder's files (they share the .asf) and digest each motion at once, so
    only the digest travels back from a worker process."""
    numbered, profiles, default_fps, cmu_index, digest = job
    asf_cache: dict[Path, AsfSkeleton] = {}
    out = []
    for n, f in numbered:
        m, notes = _load_one(f, profiles, default_fps, cmu_index, asf_cache)
        if isinstance(m, Motion) and digest is not None:
            m = digest(m, n)
        out.append((n, m, notes))
    return out


@dataclass
class Scan:
    """What a scan gives: per usable file its motion (or digest), in file order, with
    the motion ids (unique across the library); skipped files and warnings."""

    items: list[Any]
    ids: list[str]
    sources: list[str]
    skipped: list[SkippedFile]
    warnings: list[str]


def scan_library(root: str | Path, profiles: dict | None = None, default_fps: float = 120.0,
                 progress: Progress | None = None, digest: Callable[[Motion, int], Any] | None = None,
                 workers: int = 1, parallel_min_files: int = 1,
                 on_item: Callable[[Any], None] | None = None) -> Scan:
    """Load every motion below a folder, in ``workers`` processes (one folder of files per
    task; in this process below ``parallel_min_files`` files), each file parsed once; ``digest(motion, file_number)``, a picklable callable,
    turns each motion into what the caller keeps (in the worker: the full motion never
    crosses processes or stays in memory). ``on_item(item)`` is called with each item
    (skipped files left out) in file order, as soon as it and every file before it are
    in: the caller's next stage runs while the workers parse the rest.

    Raises
    ------
    MotionFileError
        ``root`` does not exist.
    """
    root = Path(root)
    if not root.exists():
        raise MotionFileError(str(root), "no such file or folder")
    profiles = profiles if profiles is not None else load_profiles()
    files = motion_files(root)
    cmu_index = CmuIndex.find(root)
    groups: dict[Path, list[tuple[int, Path]]] = {}
    for n, f in enumerate(files):
        groups.setdefault(f.parent, []).append((n, f))
    jobs = [(g, profiles, default_fps, cmu_index, digest) for g in groups.values()]
    results: dict[int, tuple[Any, list[str]]] = {}
    emitted = [0]   # files handed to on_item so far (in file order)

    def collect(done: list) -> None:
        _collect(done, results, progress, len(files))
        while on_item is not None and emitted[0] in results:
            item = results[emitted[0]][0]
            emitted[0] += 1
            if not isinstance(item, SkippedFile):
                on_item(item)
    if workers > 1 and len(jobs) > 1 and len(files) >= parallel_min_files:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor
        from concurrent.futures.process import BrokenProcessPool

        # spawn, not fork: the GUI scans from a thread, and forking a threaded process
        # can deadlock.
        ctx = multiprocessing.get_context("spawn")
        try:
            with ProcessPoolExecutor(min(workers, len(jobs)), mp_context=ctx,
                                     initializer=_exit_with_parent) as pool:
                for done in pool.map(_scan_group, jobs):
                    collect(done)
        except BrokenProcessPool:
            # A worker died (out of memory, or a calling script without the
            # `if __name__ == "__main__":` guard spawn needs): finish in this process.
            pass
    for job in jobs:
        if any(n not in results for n, _f in job[0]):
            collect(_scan_group(job))
    items, sources, skipped, notes = [], [], [], []
    for n, f in enumerate(files):
        item, file_notes = results[n]
        notes.extend(file_notes)
        if isinstance(item, SkippedFile):
            skipped.append(item)
        else:
            items.append(item)
            sources.append(str(f))
    return Scan(items, unique_ids(sources, root), sources, skipped, notes)


def _exit_with_parent() -> None:
    """In a scan worker: exit as soon as the process that started it is gone (killed, say),
    instead of finishing its share of files for nobody and waiting for more."""
    import multiprocessing
    import threading
    from multiprocessing.connection import wait

    parent = multiprocessing.parent_process()
    if parent is None:
        return

    def watch() -> None:
        wait([parent.sentinel])  # ready when the parent's end of the pipe closes
        os._exit(1)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


def _collect(done: list, results: dict, progress: Progress | None, total: int) -> None:
    for n, item, notes in done:
        results[n] = (item, notes)
        if progress:
            progress(len(results), total, Path(getattr(item, "source", "") or "").name)


def load_library(root: str | Path, profiles: dict | None = None, default_fps: float = 120.0,
                 progress: Progress | None = None, workers: int = 1) -> Library:
    """Load every motion below a folder; broken files are skipped with a reason.

    Motion ids are file stems, prefixed with the sub-folder when two stems clash.

    Raises
    ------
    MotionFileError
        ``root`` does not exist (a library with only broken files is returned, empty).
    """
    scan = scan_library(root, profiles, default_fps, progress, workers=workers)
    for m, mid in zip(scan.items, scan.ids):
        m.id = mid
    return Library(str(root), scan.items, scan.skipped, scan.warnings)


def unique_ids(sources: list[str], root: Path) -> list[str]:
    """Motion ids of files: their stems, or their path below ``root`` (without suffix)
    where two stems clash."""
    root = Path(root)
    stems = [Path(s).stem for s in sources]
    seen: dict[str, int] = {}
    for stem in stems:
        seen[stem] = seen.get(stem, 0) + 1
    ids = []
    for stem, src in zip(stems, sources):
        if seen[stem] > 1:
            try:
                rel = Path(src).resolve().relative_to(root.resolve())
                stem = "/".join(rel.with_suffix("").parts)
            except ValueError:
                stem = f"{Path(src).parent.name}/{stem}"
        ids.append(stem)
    return ids


def resolve_library_path(settings: LibrarySettings, cache: Path,
                         explicit: str | Path | None = None) -> tuple[Path, bool]:
    """The library to use: ``explicit``, else ``[library] path``, else the demo library
    (written into the ``cache`` folder on first use).

    Returns
    -------
    (path, is_demo)
    """
    from sketchmo.core.library.demo import demo_library_path

    chosen = explicit or settings.path
    if chosen:
        return Path(chosen).expanduser(), False
    return demo_library_path(cache), True
