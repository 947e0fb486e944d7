"""The build pipeline: a library folder to everything retrieval searches, in one place.

    files --scan--> motions --key postures + views + LD features--> index
          --every frame's body--> motion graph          (all cached together)

:func:`open_library` loads a build from the cache or runs :func:`build_stages`, which
always builds every stage: nothing depends on which modules happen to be imported (an
index written by ``sketchmo index`` is the one ``query`` and the GUI read back).
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from sketchmo.core.build.cache import (CACHE_VERSION, CacheError, library_fingerprint,
                                       load_arrays, motions_folder, prune_superseded,
                                       save_arrays)
from sketchmo.core.config import cache_dir, read_settings
from sketchmo.core.library.scan import resolve_library_path, scan_library
from sketchmo.core.library.settings import LibrarySettings
from sketchmo.core.model.motion import Motion, motion_from_arrays, motion_to_arrays
from sketchmo.core.model.rigs import load_profiles
from sketchmo.core.search.frame_features import (FrameFeatures, build_frame_features,
                                                 frame_steps)
from sketchmo.core.search.index import MotionInfo, PostureIndex, index_from_key_postures
from sketchmo.core.search.keypostures import key_postures
from sketchmo.core.search.motiongraph import MotionGraph, MotionGraphBuilder
from sketchmo.core.search.settings import (FeatureSettings, IndexSettings, KeypostureSettings,
                                           MotionGraphSettings)

Notify = Callable[[str], None]
#: progress(done, total, what), called after each file of the scan.
Progress = Callable[[int, int, str], None]


@dataclass(frozen=True)
class BuildSettings:
    """The tables the build reads, each once into its stage's settings."""

    library: LibrarySettings
    keyposture: KeypostureSettings
    features: FeatureSettings
    index: IndexSettings
    motion_graph: MotionGraphSettings

    @classmethod
    def read(cls, cfg: dict) -> tuple["BuildSettings", list[str]]:
        """The settings of ``cfg``, and one-line notes about values replaced by the shipped
        defaults (see :func:`~sketchmo.core.config.read_settings`)."""
        library, notes = read_settings(LibrarySettings, cfg, "library")
        keyposture, more = read_settings(KeypostureSettings, cfg, "keyposture")
        notes += more
        features, more = read_settings(FeatureSettings, cfg, "features")
        notes += more
        index, more = read_settings(IndexSettings, cfg, "index")
        notes += more
        motion_graph, more = read_settings(MotionGraphSettings, cfg, "motion_graph")
        notes += more
        return cls(library, keyposture, features, index, motion_graph), notes


@dataclass
class LoadedLibrary:
    """A library ready to search: its index, every frame's body, its motion graph, and
    what the caller should tell the user.

    Attributes
    ----------
    index : PostureIndex
    frame_body : array, shape (total frames, 12, 3), float32
        Every frame of every motion on the 12-joint body, motions one after another.
    frame_offsets : array of int, shape (M + 1,)
        Where each motion starts in ``frame_body``.
    graph : MotionGraph
    frame_features : FrameFeatures
        The in-motion search's features of every sampled frame.
    settings : BuildSettings
        What it was opened with (retrieval searches and plays it with the same).
    skipped : list of {"file", "error"}
        Files the scan could not use.
    warnings : list of str
        One line each about files that loaded with damage (a cut-off BVH, ...).
    motion_dir : Path or None
        Per-motion arrays in the cache, so results play without parsing files again.
    """

    index: PostureIndex
    library_path: Path
    is_demo: bool
    cached: bool
    build_s: float
    frame_body: np.ndarray
    frame_offsets: np.ndarray
    graph: MotionGraph
    frame_features: FrameFeatures
    settings: BuildSettings
    skipped: list[dict] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    n_frames: int = 0
    motion_dir: Path | None = None

    def cached_motion(self, motion: str) -> Motion | None:
        """The full motion from the cache folder, or None (then parse its source file)."""
        if self.motion_dir is None:
            return None
        i = self.index.motion_index[motion]
        try:
            with np.load(self.motion_dir / f"{i:05d}.npz", allow_pickle=False) as z:
                m = motion_from_arrays({k: z[k] for k in z.files})
        except (OSError, ValueError, KeyError, EOFError):
            return None
        m.id = motion  # the arrays were written before clashing ids were made unique
        return m

    def motion_body(self, motion: str) -> np.ndarray:
        """Every frame of one motion's 12-joint body, shape (F, 12, 3)."""
        i = self.index.motion_index[motion]
        return self.frame_body[self.frame_offsets[i]:self.frame_offsets[i + 1]]


def build_params(settings: BuildSettings) -> dict:
    """Every setting that changes what the pipeline builds (part of the cache key)."""
    return {
        "threshold": settings.keyposture.threshold,
        "views": settings.features.views,
        "amc_default_fps": settings.library.amc_default_fps,
        "graph_threshold": settings.motion_graph.threshold,
        "graph_hz": settings.motion_graph.sample_hz,
        "paper_tree_leaf_size": settings.index.paper_tree_leaf_size,
        "search_hz": settings.features.search_hz,
    }


@dataclass
class MotionDigest:
    """What the build keeps of one motion; the full motion stays in the scan's worker
    (which also writes its arrays to the cache's motion folder).

    Attributes
    ----------
    info : MotionInfo
    skeleton_key : (rig, joint names) — motions with the same key can be spliced
    key_frames : array of int, shape (K,)
    body : array, shape (F, 12, 3), float32
    file_number : int
        The file's place in the scan (names its cached arrays until it has an index).
    frame_features : FrameFeatures or None
        The in-motion search's features of this motion alone, computed in the worker
        (None once :func:`build_stages` has joined them).
    """

    info: MotionInfo
    skeleton_key: tuple
    key_frames: np.ndarray
    body: np.ndarray
    file_number: int
    frame_features: FrameFeatures | None


@dataclass(frozen=True)
class Digester:
    """Turns a loaded motion into its :class:`MotionDigest` (picklable: it runs in the
    scan's worker processes)."""

    threshold: float
    #: ``[features] views`` and ``search_hz``, for the motion's frame features
    #: (per frame, so the same as computed on the whole library).
    views: int
    search_hz: float
    motion_dir: str | None = None

    def __call__(self, m: Motion, file_number: int) -> MotionDigest:
        if self.motion_dir is not None:
            np.savez(Path(self.motion_dir) / f"file-{file_number:05d}.npz", **motion_to_arrays(m))
        info = MotionInfo(m.id, m.source, m.format, m.fps, m.n_frames, m.rig, m.description)
        body = np.asarray(m.body, dtype=np.float32)
        features = build_frame_features(body, np.array([0, len(body)]),
                                        frame_steps(np.array([m.fps]), self.search_hz),
                                        self.views)
        return MotionDigest(info, (m.rig, tuple(m.skeleton.names)),
                            key_postures(m, self.threshold).astype(np.int32), body, file_number,
                            features)


class GraphFeed:
    """The motion graph's clustering fed each digest as the scan delivers it (in library
    order), so it runs while the workers parse the next files: at 10x it is half of a cold
    build and would otherwise start only after the scan."""

    def __init__(self, settings: MotionGraphSettings) -> None:
        self.builder = MotionGraphBuilder(settings.threshold)
        self.graph_hz = settings.sample_hz
        self.skeletons: dict[tuple, int] = {}

    def __call__(self, d: MotionDigest) -> None:
        group = self.skeletons.setdefault(d.skeleton_key, len(self.skeletons))
        step = int(frame_steps(np.array([d.info.fps], dtype=np.float64), self.graph_hz)[0])
        self.builder.add_motion(d.body, group, step)


def build_stages(digests: list[MotionDigest], params: dict, graph_feed: GraphFeed
                 ) -> tuple[PostureIndex, np.ndarray, np.ndarray, MotionGraph, FrameFeatures]:
    """Every stage after the scan: views and LD features of the key postures (the index),
    every frame's body, the motion graph (``graph_feed``: its clustering, fed every digest
    during the scan), the in-motion search's frame features.

    Parameters
    ----------
    digests : one per motion, in library order
    params : dict
        :func:`build_params` (the index keeps it; its ``views`` are projected).
    graph_feed : GraphFeed

    Returns
    -------
    index, frame_body (total frames, 12, 3), frame_offsets (M + 1,), graph, frame_features
    """
    index = index_from_key_postures([d.info for d in digests], [d.key_frames for d in digests],
                                    [d.body[d.key_frames] for d in digests], params["views"],
                                    params)
    _release_freed_memory()
    offsets = np.concatenate([[0], np.cumsum([len(d.body) for d in digests], dtype=np.int64)])
    # Each motion's body is copied in and its own array let go at once (the digest keeps
    # a view): the library's frames are held once, not twice, while they are joined.
    frame_body = np.empty((int(offsets[-1]), 12, 3), np.float32)
    for d, a, b in zip(digests, offsets[:-1], offsets[1:]):
        frame_body[a:b] = d.body
        d.body = frame_body[a:b]
    if digests:
        features = _joined_frame_features([d.frame_features for d in digests])
        for d in digests:
            d.frame_features = None  # joined: the parts need not wait for the graph
    else:  # an empty library: empty arrays of the right shapes
        features = build_frame_features(frame_body, offsets, np.zeros(0, np.int64),
                                        params["views"])
    _release_freed_memory()
    graph = graph_feed.builder.finish()
    return index, frame_body, offsets, graph, features


def _release_freed_memory() -> None:
    """Give the pages of freed temporaries back to the system (glibc keeps them in the
    heap): at 10x the index stage's left ~400 MB that the motion graph's then came on
    top of in the build's peak RSS. A no-op where there is no glibc."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _joined_frame_features(parts: list[FrameFeatures]) -> FrameFeatures:
    """One motion's frame features after another, as :func:`build_frame_features` gives
    them for the whole library."""
    offsets = np.concatenate([[0], np.cumsum([len(p.units) for p in parts], dtype=np.int64)])
    return FrameFeatures(np.concatenate([p.units for p in parts]),
                         np.concatenate([p.denominator for p in parts]), offsets,
                         np.concatenate([p.steps for p in parts]).astype(np.int64))


def prepare_search(index: PostureIndex, settings: IndexSettings, defer_tree: bool = False
                   ) -> None:
    """Build the search structure ``[index] kind`` uses (the k-d tree) when the library
    loads, not on the first query; with ``defer_tree`` (a process that searches a few
    sketches, e.g. one stroke log) answer the first ``[index] searches_before_tree``
    searches without it (the same answers) and build it only if more follow."""
    if defer_tree:
        index.defer_tree(settings.searches_before_tree)
        return
    index.prepare(index.resolve(settings.kind, settings.matrix_max_rows))


def _cache_key(cdir: Path, root: Path, params: dict, profiles: dict, notify: Notify
               ) -> tuple[str, Path] | None:
    try:
        content = library_fingerprint(root, cdir)
    except OSError as exc:
        notify(f"cache folder {cdir} unusable ({exc.strerror}); building in memory")
        return None
    key = hashlib.sha256(json.dumps(
        {"content": content, "params": params, "profiles": profiles,
         "version": CACHE_VERSION}, sort_keys=True).encode()).hexdigest()
    return key, cdir / f"index-{key[:24]}.npz"


def _to_arrays(built: LoadedLibrary) -> tuple[dict, dict]:
    idx = built.index
    arrays = {"kp_motion": idx.kp_motion, "kp_frame": idx.kp_frame, "kp_body": idx.kp_body,
              "directions": idx.directions, "visibility": idx.visibility,
              "weighted": idx.weighted,
              "frame_body": built.frame_body, "frame_offsets": built.frame_offsets,
              **built.graph.to_arrays(), **built.frame_features.to_arrays()}
    meta = {"motions": [m.__dict__ for m in idx.motions], "n_views": idx.n_views,
            "params": idx.params, "skipped": built.skipped, "warnings": built.warnings,
            "n_frames": built.n_frames}
    return arrays, meta


def _from_arrays(arrays: dict, meta: dict, root: Path, is_demo: bool,
                 settings: BuildSettings) -> LoadedLibrary:
    motions = [MotionInfo(**m) for m in meta["motions"]]
    index = PostureIndex(motions, arrays["kp_motion"], arrays["kp_frame"], arrays["kp_body"],
                         arrays["directions"], arrays["visibility"], meta["n_views"],
                         meta["params"], arrays["weighted"])
    graph = MotionGraph.from_arrays(arrays, arrays["frame_offsets"])
    return LoadedLibrary(index, root, is_demo, True, 0.0, arrays["frame_body"],
                         arrays["frame_offsets"], graph, FrameFeatures.from_arrays(arrays),
                         settings, meta["skipped"], meta["warnings"], int(meta["n_frames"]))


def open_library(cfg: dict, library: str | Path | None = None, progress: Progress | None = None,
                 notify: Notify | None = None, use_cache: bool = True,
                 defer_tree: bool = False) -> LoadedLibrary:
    """Load a library's build from the cache, or run the whole pipeline (and cache it).

    Parameters
    ----------
    cfg : configuration dict
    library : folder or file; default ``[library] path`` or the demo library
    progress : callable(done, total, what), optional — scan progress (terminal bar, GUI)
    notify : callable(str), optional — one-line messages about the settings (a value
        replaced by its default) and the cache (stale, corrupted, unwritable); the scan's
        own warnings are in the result's ``warnings``
    defer_tree : bool
        Do not build the k-d tree now (see :func:`prepare_search`).

    Raises
    ------
    MotionFileError
        The library folder does not exist.
    """
    notify = notify or (lambda msg: None)
    settings, notes = BuildSettings.read(cfg)
    for note in notes:
        notify(note)
    cdir = cache_dir(settings.index.cache_dir)
    root, is_demo = resolve_library_path(settings.library, cdir, library)
    params = build_params(settings)
    profiles = load_profiles(settings.library.rig_profiles or None)
    keyed = _cache_key(cdir, root, params, profiles, notify) if use_cache and root.exists() else None
    if keyed is not None and keyed[1].exists():
        key, path = keyed
        t0 = time.perf_counter()
        try:
            arrays, meta = load_arrays(path, key)
            loaded = _from_arrays(arrays, meta, root, is_demo, settings)
        except (CacheError, KeyError) as exc:
            notify(str(exc) if isinstance(exc, CacheError)
                   else f"index cache {path.name} lacks {exc}; rebuilding")
        else:
            mdir = motions_folder(path)
            loaded.motion_dir = mdir if mdir.is_dir() else None
            prepare_search(loaded.index, settings.index, defer_tree)
            loaded.build_s = time.perf_counter() - t0
            return loaded
    t0 = time.perf_counter()
    tmp_dir = _new_motion_dir(keyed[1]) if keyed is not None else None
    try:
        graph_feed = GraphFeed(settings.motion_graph)
        scan = scan_library(root, profiles, settings.library.amc_default_fps, progress,
                            Digester(settings.keyposture.threshold, settings.features.views,
                                     settings.features.search_hz, tmp_dir and str(tmp_dir)),
                            # 0 workers: one per core
                            settings.library.workers or os.cpu_count() or 1,
                            settings.library.parallel_min_files,
                            on_item=graph_feed)
        for d, mid in zip(scan.items, scan.ids):
            d.info.id = mid
        index, frame_body, frame_offsets, graph, features = build_stages(scan.items, params,
                                                                         graph_feed)
    except BaseException:
        if tmp_dir is not None:
            shutil.rmtree(tmp_dir, ignore_errors=True)
        raise
    skipped = [{"file": s.file, "error": s.error} for s in scan.skipped]
    built = LoadedLibrary(index, root, is_demo, False, 0.0, frame_body, frame_offsets, graph,
                          features, settings, skipped, list(scan.warnings), int(frame_offsets[-1]))
    prepare_search(index, settings.index, defer_tree)
    built.build_s = time.perf_counter() - t0
    if keyed is not None:
        _write_cache(built, keyed, tmp_dir, [d.file_number for d in scan.items], root, notify)
    return built


def _new_motion_dir(index_path: Path) -> Path | None:
    try:
        index_path.parent.mkdir(parents=True, exist_ok=True)
        return Path(tempfile.mkdtemp(dir=index_path.parent, prefix="motions-", suffix=".tmp"))
    except OSError:
        return None


def _write_cache(built: LoadedLibrary, keyed: tuple[str, Path], tmp_dir: Path | None,
                 file_numbers: list[int], root: Path, notify: Notify) -> None:
    """The index file, and the motions' arrays renamed from file to motion numbers and
    moved into place (a crash leaves no half folder: it is renamed whole)."""
    key, path = keyed
    arrays, meta = _to_arrays(built)
    meta.update({"version": CACHE_VERSION, "key": key})
    folder = motions_folder(path)
    try:
        if tmp_dir is not None:
            for i, n in enumerate(file_numbers):
                os.replace(tmp_dir / f"file-{n:05d}.npz", tmp_dir / f"{i:05d}.npz")
            if folder.is_dir():
                shutil.rmtree(tmp_dir, ignore_errors=True)
            else:
                os.replace(tmp_dir, folder)
            built.motion_dir = folder
        save_arrays(path, arrays, meta)
        prune_superseded(path.parent, root, path)
    except OSError as exc:
        if tmp_dir is not None:
            shutil.rmtree(tmp_dir, ignore_errors=True)
        notify(f"could not write the index cache {path} ({exc.strerror})")
