"""The on-disk index cache: build once, load in well under a second afterwards.

The cache file is keyed by the library's content and by every parameter that changes the
index. Content: every motion file, skeleton and CMU ``index.csv`` below the library folder,
each by relative path, size, modification time and a SHA-1 of its bytes (the SHA-1s are
remembered in a manifest and recomputed only for files whose size or time changed).
Writing is atomic (temp file + rename), so a crash mid-write never leaves a cache that
loads wrong; a truncated or corrupted file fails its zip CRC check, is reported in one
line and rebuilt.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from sketchmo.core.config import cache_dir
from sketchmo.core.errors import SketchmoError
from sketchmo.core.search.index import MotionInfo, PostureIndex, build_index
from sketchmo.core.library.scan import Library, load_library, resolve_library_path
from sketchmo.core.model.motion import motion_from_arrays, motion_to_arrays
from sketchmo.core.model.rigs import load_profiles

#: Bump when the cache layout or anything computed into it changes.
CACHE_VERSION = 4
Notify = Callable[[str], None]
Progress = Callable[[int, int, str], None]


def _content_files(root: Path) -> list[Path]:
    if root.is_file():
        return [root]
    wanted = {".amc", ".asf", ".bvh"}
    return sorted(p for p in root.rglob("*")
                  if p.is_file() and (p.suffix.lower() in wanted or p.name == "index.csv"))


def _sha1(path: Path) -> str:
    h = hashlib.sha1()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _root_key(root: Path) -> str:
    return hashlib.sha1(str(Path(root).resolve()).encode()).hexdigest()[:16]


def _prune_superseded(cache: Path, root: Path, index_path: Path) -> None:
    """Remember which cache files are the library's current ones and delete the files an
    earlier build of the same library (other content or parameters) left behind."""
    marker = cache / f"current-{_root_key(root)}.txt"
    try:
        previous = marker.read_text(encoding="utf-8").strip()
    except OSError:
        previous = ""
    if previous and previous != index_path.name:
        old = cache / previous
        old.unlink(missing_ok=True)
        shutil.rmtree(old.with_name(old.stem.replace("index-", "motions-")), ignore_errors=True)
    if previous != index_path.name:
        _atomic_write_bytes(marker, index_path.name.encode())


def library_fingerprint(root: Path, cache: Path) -> str:
    """SHA-256 over (relative path, SHA-1) of every content file, reusing remembered SHA-1s
    of files whose size and mtime are unchanged."""
    root = Path(root)
    manifest_path = cache / f"manifest-{_root_key(root)}.json"
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        manifest = {}
    new_manifest = {}
    h = hashlib.sha256()
    base = root if root.is_dir() else root.parent
    for f in _content_files(root):
        st = f.stat()
        rel = f.relative_to(base).as_posix()
        old = manifest.get(rel)
        if old and old[0] == st.st_size and old[1] == st.st_mtime_ns:
            digest = old[2]
        else:
            digest = _sha1(f)
        new_manifest[rel] = [st.st_size, st.st_mtime_ns, digest]
        h.update(rel.encode() + b"\0" + digest.encode() + b"\n")
    if new_manifest != manifest:
        _atomic_write_bytes(manifest_path, json.dumps(new_manifest).encode())
    return h.hexdigest()


def _atomic_write(path: Path, write) -> None:
    """Write through ``write(fileobj)`` to a temp file beside ``path``, fsync, rename: a
    crash mid-write leaves the old file (or none), never a half-written one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    _atomic_write(path, lambda fh: fh.write(data))


def save_arrays(path: Path, arrays: dict[str, np.ndarray], meta: dict) -> None:
    """Write arrays and a JSON meta record as one .npz, atomically."""
    header = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    _atomic_write(path, lambda fh: np.savez(fh, __meta__=header, **arrays))


class CacheError(SketchmoError):
    """A cache file is unreadable, truncated, corrupted or stale (one-line message)."""


def load_arrays(path: Path, expect_key: str) -> tuple[dict[str, np.ndarray], dict]:
    """Read a cache file fully (every member's CRC is checked) and check its key."""
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise CacheError(f"index cache {path.name} is corrupted ({type(exc).__name__}); rebuilding") from None
    try:
        meta = json.loads(arrays.pop("__meta__").tobytes().decode())
    except (KeyError, ValueError, UnicodeDecodeError):
        raise CacheError(f"index cache {path.name} has no valid header; rebuilding") from None
    if meta.get("version") != CACHE_VERSION or meta.get("key") != expect_key:
        raise CacheError(f"index cache {path.name} is stale; rebuilding")
    return arrays, meta


def index_to_arrays(index: PostureIndex, frame_body: np.ndarray,
                    frame_offsets: np.ndarray) -> tuple[dict, dict]:
    arrays = {"kp_motion": index.kp_motion, "kp_frame": index.kp_frame,
              "kp_body": index.kp_body, "directions": index.directions,
              "visibility": index.visibility, "frame_body": frame_body,
              "frame_offsets": frame_offsets}
    meta = {"motions": [m.__dict__ for m in index.motions], "n_views": index.n_views,
            "params": index.params}
    return arrays, meta


@dataclass
class OpenedIndex:
    """An index ready to search, with what the caller should tell the user."""

    index: PostureIndex
    library_path: Path
    is_demo: bool
    cached: bool
    build_s: float
    skipped: list[dict] = field(default_factory=list)
    frame_body: np.ndarray | None = None  # (total frames, 12, 3) float32, every frame
    frame_offsets: np.ndarray | None = None  # (M + 1,) start of each motion in frame_body
    extras: dict = field(default_factory=dict)
    n_frames: int = 0
    motion_dir: Path | None = None  # per-motion arrays, so results need no file parsing

    def cached_motion(self, motion: str):
        """The full motion from the cache folder, or None (then parse its source file)."""
        if self.motion_dir is None:
            return None
        i = self.index.motion_index[motion]
        try:
            with np.load(self.motion_dir / f"{i:05d}.npz", allow_pickle=False) as z:
                return motion_from_arrays({k: z[k] for k in z.files})
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            return None

    def motion_body(self, motion: str) -> np.ndarray:
        """Every frame of one motion's 12-joint body, shape (F, 12, 3)."""
        i = self.index.motion_index[motion]
        return self.frame_body[self.frame_offsets[i]:self.frame_offsets[i + 1]]


#: Functions that add derived data (e.g. the motion graph) to a fresh build:
#: ``hook(opened, library, cfg) -> dict of arrays`` stored with the index.
BUILD_HOOKS: list[Callable] = []


def index_params(cfg: dict) -> dict:
    return {
        "threshold": float(cfg["keyposture"]["threshold"]),
        "views": int(cfg["features"]["views"]),
        "amc_default_fps": float(cfg["library"]["amc_default_fps"]),
        "graph_threshold": float(cfg["motion_graph"]["threshold"]),
        "paper_tree_leaf_size": int(cfg["index"]["paper_tree_leaf_size"]),
    }


def open_index(cfg: dict, library: str | Path | None = None, progress: Progress | None = None,
               notify: Notify | None = None, use_cache: bool = True) -> OpenedIndex:
    """Load the index of a library from the cache, or build (and cache) it.

    Parameters
    ----------
    cfg : configuration dict
    library : folder or file; default ``[library] path`` or the demo library
    progress : callable(done, total, what), optional — build progress (terminal bar, GUI)
    notify : callable(str), optional — one-line messages (stale or corrupted cache, …)

    Raises
    ------
    MotionFileError
        The library folder does not exist.
    """
    notify = notify or (lambda msg: None)
    root, is_demo = resolve_library_path(cfg, library)
    params = index_params(cfg)
    rig_file = cfg["library"].get("rig_profiles") or ""
    profiles = load_profiles(rig_file or None)
    cdir = cache_dir(cfg)
    key = None
    path = None
    if use_cache and root.exists():
        try:
            content = library_fingerprint(root, cdir)
            key = hashlib.sha256(json.dumps(
                {"content": content, "params": params, "profiles": profiles,
                 "version": CACHE_VERSION}, sort_keys=True).encode()).hexdigest()
            path = cdir / f"index-{key[:24]}.npz"
        except OSError as exc:
            notify(f"cache folder {cdir} unusable ({exc.strerror}); building in memory")
            path = None
    if path is not None and path.exists():
        t0 = time.perf_counter()
        try:
            arrays, meta = load_arrays(path, key)
            opened = _from_arrays(arrays, meta, root, is_demo)
            mdir = path.with_name(path.stem.replace("index-", "motions-"))
            opened.motion_dir = mdir if mdir.is_dir() else None
            opened.build_s = time.perf_counter() - t0
            return opened
        except CacheError as exc:
            notify(str(exc))
    t0 = time.perf_counter()
    lib = load_library(root, profiles, params["amc_default_fps"], progress=progress)
    index = build_index(lib, params["threshold"], params["views"], params=params)
    frame_body, frame_offsets = _frame_bodies(lib)
    opened = OpenedIndex(index, root, is_demo, False, 0.0,
                         [{"file": s.file, "error": s.error} for s in lib.skipped],
                         frame_body, frame_offsets, n_frames=lib.n_frames)
    for hook in BUILD_HOOKS:
        opened.extras.update(hook(opened, lib, cfg))
    opened.build_s = time.perf_counter() - t0
    if path is not None:
        arrays, meta = index_to_arrays(index, frame_body, frame_offsets)
        arrays.update({f"extra_{k}": v for k, v in opened.extras.items()})
        meta.update({"version": CACHE_VERSION, "key": key, "skipped": opened.skipped,
                     "n_frames": opened.n_frames})
        try:
            opened.motion_dir = _save_motions(path.with_name(path.stem.replace("index-", "motions-")), lib)
            save_arrays(path, arrays, meta)
            _prune_superseded(cdir, root, path)
        except OSError as exc:
            notify(f"could not write the index cache {path} ({exc.strerror})")
    return opened


def _save_motions(folder: Path, lib: Library) -> Path:
    """Every motion's arrays, one .npz each, written to a temp folder renamed into place
    (a crash leaves no half folder)."""
    if folder.is_dir():
        return folder
    tmp = Path(tempfile.mkdtemp(dir=folder.parent, prefix=folder.name + ".", suffix=".tmp"))
    try:
        for i, m in enumerate(lib.motions):
            np.savez(tmp / f"{i:05d}.npz", **motion_to_arrays(m))
        os.replace(tmp, folder)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return folder


def _frame_bodies(lib: Library) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.zeros(len(lib.motions) + 1, dtype=np.int64)
    for i, m in enumerate(lib.motions):
        offsets[i + 1] = offsets[i] + m.n_frames
    if not lib.motions:
        return np.zeros((0, 12, 3), np.float32), offsets
    return np.concatenate([m.body for m in lib.motions]).astype(np.float32), offsets


def _from_arrays(arrays: dict, meta: dict, root: Path, is_demo: bool) -> OpenedIndex:
    motions = [MotionInfo(**m) for m in meta["motions"]]
    index = PostureIndex(motions, arrays["kp_motion"], arrays["kp_frame"], arrays["kp_body"],
                         arrays["directions"], arrays["visibility"], meta["n_views"],
                         meta.get("params"))
    extras = {k[len("extra_"):]: v for k, v in arrays.items() if k.startswith("extra_")}
    return OpenedIndex(index, root, is_demo, True, 0.0, meta.get("skipped", []),
                       arrays["frame_body"], arrays["frame_offsets"], extras,
                       int(meta.get("n_frames", 0)))
