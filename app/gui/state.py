"""The app state: session, library, candidates, results, playback, banner (no drawing).

One :class:`AppState` per window. Its :meth:`AppState.handle` is the single entry point
of every event -- pen, mouse, buttons, shortcuts and replayed logs alike: the event is
recorded to the session's stroke log first (flushed per event), then applied.

Slow work (opening a library, the sequence search, splicing) runs in a worker thread
(:class:`Job`); the retriever is shared under a lock, and the per-frame candidate search
only runs when the lock is free, so a frame never waits for the worker.
"""
from __future__ import annotations

import os
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from sketchmo.core.errors import SketchmoError
from sketchmo.core.io.strokelog import StrokeLogError, StrokeLogWriter

from sketchmo.app.gui.session import Posture, SketchSession


def user_data_dir() -> Path:
    """``$XDG_DATA_HOME/sketchmo``, else ``~/.local/share/sketchmo``."""
    xdg = os.environ.get("XDG_DATA_HOME")
    return (Path(xdg) if xdg else Path.home() / ".local" / "share") / "sketchmo"


def log_exception(exc: BaseException, what: str) -> str:
    """Append ``exc``'s traceback to ``gui-errors.log`` in the user data folder (never
    shown to the user); returns " (details in PATH)" or "" if it cannot be written."""
    try:
        log = user_data_dir() / "gui-errors.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        with open(log, "a", encoding="utf-8") as fh:
            fh.write(f"--- {time.strftime('%Y-%m-%d %H:%M:%S')} {what}\n")
            fh.write("".join(traceback.format_exception(exc)))
        return f" (details in {log})"
    except OSError:
        return ""


def gui_settings(cfg: dict[str, Any]) -> dict[str, Any]:
    """The ``[gui]`` table with defaults filled in and bad values replaced (with notes)."""
    table = dict(cfg.get("gui", {}))
    notes: list[str] = []
    defaults: dict[str, Any] = {
        "width": 1600, "height": 1000, "canvas_size": [600, 600], "idle_timeout_s": 120,
        "sessions_dir": "", "export_dir": "", "thumbnail_px": 160, "candidates": 12,
        "replay_events_per_frame": 40, "msaa_samples": 4, "window_msaa_samples": 0, "font_scale": 1.0,
        "kiosk_font_scale": 1.35, "export_name": "sketchmo_result.bvh",
    }
    out: dict[str, Any] = {}
    for key, default in defaults.items():
        value = table.get(key, default)
        if key == "canvas_size":
            ok = (isinstance(value, list) and len(value) == 2
                  and all(isinstance(v, (int, float)) and not isinstance(v, bool) and 16 <= v <= 8192
                          for v in value))
        elif isinstance(default, str):
            ok = isinstance(value, str)
        else:
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and value >= 0
        if not ok:
            notes.append(f"[gui] {key} = {value!r} is not valid; using {default!r}")
            value = default
        out[key] = value
    out["notes"] = notes
    return out


class Job:
    """A function run in a daemon thread; the GUI polls :attr:`done`.

    Attributes
    ----------
    name : str
    result : Any
    error : str or None
        One line (``SketchmoError`` text, or the exception type and message).
    progress : (done, total, what)
    """

    def __init__(self, name: str, fn: Callable[["Job"], Any]) -> None:
        self.name = name
        self.result: Any = None
        self.error: str | None = None
        self.progress: tuple[int, int, str] = (0, 0, "")
        self.done = False
        self.started = time.perf_counter()
        self.seconds = 0.0
        self._fn = fn
        self._thread = threading.Thread(target=self._run, name=f"sketchmo-{name}", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self.result = self._fn(self)
        except SketchmoError as exc:
            self.error = str(exc)
        except Exception as exc:  # a worker must never take the window down
            self.error = f"{type(exc).__name__}: {exc}"
            log_exception(exc, f"{self.name}: {self.error}")
        finally:
            self.seconds = time.perf_counter() - self.started
            self.done = True

    def report(self, done: int, total: int, what: str = "") -> None:
        """Progress callback (called from the worker thread)."""
        self.progress = (int(done), int(total), str(what))


@dataclass
class Message:
    text: str
    level: str  # "error" | "warning" | "info"
    at: float


class Banner:
    """Messages across the top of the window: errors stay until dismissed (or a kiosk
    reset), the rest fade after a while."""

    INFO_S = 8.0
    WARNING_S = 20.0

    def __init__(self) -> None:
        self.messages: list[Message] = []

    def add(self, text: str, level: str = "error") -> None:
        text = " ".join(str(text).split())  # one line
        for m in self.messages:
            if m.text == text:
                m.at = time.monotonic()
                return
        self.messages.append(Message(text, level, time.monotonic()))
        del self.messages[:-6]

    def expire(self, kiosk: bool) -> None:
        now = time.monotonic()
        keep_error = 60.0 if kiosk else float("inf")
        life = {"info": self.INFO_S, "warning": self.WARNING_S, "error": keep_error}
        self.messages = [m for m in self.messages if now - m.at < life.get(m.level, 10.0)]

    def clear(self) -> None:
        self.messages.clear()


@dataclass
class PostureView:
    """What was derived from one posture's strokes (valid while ``version`` matches)."""

    version: int = -1
    labelled: Any = None  # LabelledPosture
    candidates: list = field(default_factory=list)  # list[Candidate]
    completed_at: float | None = None  # when its last stroke ended (latency measure)


class Playback:
    """A synthesized result playing in the viewport.

    Parameters
    ----------
    motion : Motion
    marks : list of int
        Output frames where each sketched posture matched.
    """

    def __init__(self, motion: Any, marks: list[int]) -> None:
        from sketchmo.app.gui.render import skeleton_bone_table

        self.motion = motion
        self.marks = list(marks)
        self.points = motion.points  # (F, P, 3) float32, computed once
        self.bone_from, self.bone_to, self.colors = skeleton_bone_table(
            motion.skeleton.parents, motion.skeleton.end_parents, motion.body_points)
        self.frame = 0.0
        self.playing = True
        self.speed = 1.0
        foot = self.points[..., 1].min()
        self.ground_y = float(foot) if np.isfinite(foot) else 0.0

    @property
    def n_frames(self) -> int:
        return int(self.points.shape[0])

    def advance(self, dt: float) -> None:
        if self.playing and self.n_frames > 1:
            self.frame = (self.frame + dt * self.motion.fps * self.speed) % self.n_frames

    def segments(self) -> np.ndarray:
        """Bones of the current frame, shape (B, 2, 3), one array op (no loop)."""
        pts = self.points[int(self.frame) % self.n_frames]
        return np.stack([pts[self.bone_from], pts[self.bone_to]], 1)


class AppState:
    """Everything the panels show and change.

    Parameters
    ----------
    cfg : dict
        The full config.
    kiosk : bool
        Fullscreen kiosk mode (idle reset, larger targets).
    canvas_size : (w, h), optional
        Logical canvas size in pixels (a replayed log's); default ``[gui] canvas_size``.
    """

    def __init__(self, cfg: dict[str, Any], kiosk: bool = False,
                 canvas_size: tuple[float, float] | None = None) -> None:
        self.cfg = cfg
        self.gui = gui_settings(cfg)
        self.kiosk = kiosk
        self.banner = Banner()
        for note in self.gui.pop("notes"):
            self.banner.add(note, "warning")
        w, h = canvas_size or self.gui["canvas_size"]
        self.canvas_size = (float(w), float(h))
        self.session = SketchSession()
        self.views: dict[Posture, PostureView] = {}
        self.writer: StrokeLogWriter | None = None
        self.record_path: Path | None = None
        self.clock = time.monotonic
        # library
        self.opened: Any = None
        self.retriever: Any = None
        self.library_error: str | None = None
        self.lock = threading.Lock()
        self.library_job: Job | None = None
        self.library_path_text = ""
        # results
        self.results: list = []
        self.result_index = -1
        self.playback: Playback | None = None
        self.retrieve_job: Job | None = None
        self.play_job: Job | None = None
        self.export_name = str(self.gui["export_name"])
        self.last_export: str | None = None
        self.timings: dict[str, float] = {}
        self.candidate_latency_ms: float | None = None
        self.last_input = time.monotonic()
        self.device_name = "mouse"
        self.device_message: str | None = None
        self.thumbnails_rendered = 0

    # -- directories -----------------------------------------------------------------
    def sessions_dir(self) -> Path:
        return Path(self.gui["sessions_dir"]).expanduser() if self.gui["sessions_dir"] \
            else user_data_dir() / "sessions"

    def export_dir(self) -> Path:
        return Path(self.gui["export_dir"]).expanduser() if self.gui["export_dir"] \
            else user_data_dir() / "exports"

    # -- recording ---------------------------------------------------------------------
    def start_recording(self, path: str | os.PathLike | None = None) -> None:
        """Close the current log and start a new one (``path``, else a new file in the
        sessions folder). A folder that cannot be written gives a banner, not a crash."""
        self.stop_recording()
        try:
            if path is None:
                folder = self.sessions_dir()
                folder.mkdir(parents=True, exist_ok=True)
                stamp = time.strftime("%Y%m%d-%H%M%S")
                target = folder / f"session-{stamp}.jsonl"
                n = 2
                while target.exists():
                    target = folder / f"session-{stamp}-{n}.jsonl"
                    n += 1
            else:
                target = Path(path)
                target.parent.mkdir(parents=True, exist_ok=True)
            self.writer = StrokeLogWriter(target, self.canvas_size)
            self.record_path = target
        except (OSError, StrokeLogError) as exc:
            why = getattr(exc, "strerror", None) or str(exc)
            self.banner.add(f"session not recorded: cannot write {path or self.sessions_dir()} "
                            f"({why})", "warning")
            self.writer, self.record_path = None, None

    def stop_recording(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.writer = None

    # -- the one event path -----------------------------------------------------------
    def action(self, kind: str, **fields: Any) -> None:
        """A GUI action (button or shortcut) as an event through :meth:`handle`."""
        self.handle({"type": kind, "t": round(self.clock(), 4), **fields})

    def handle(self, ev: dict) -> None:
        """Record then apply one event (pen, edit, retrieve, export)."""
        if self.writer is not None:
            try:
                self.writer.write(ev)
            except (OSError, StrokeLogError) as exc:
                self.banner.add(f"stroke log: {exc}", "warning")
        kind = ev.get("type")
        before = self.session.current
        changed = self.session.apply(ev)
        if changed == "stroke" and len(before.strokes) == 5:
            self.view(before).completed_at = time.perf_counter()
            self.refresh(before)  # candidates in this very frame (the 100 ms budget)
        if changed in ("delete_posture", "move_posture"):
            self._forget_results()
        if kind == "retrieve":
            self.start_retrieval()
        elif kind == "export":
            self.export(ev.get("path"), ev.get("result"))
        if changed:
            self._prune_views()

    # -- derived data -----------------------------------------------------------------
    def view(self, posture: Posture) -> PostureView:
        v = self.views.get(posture)
        if v is None:
            v = self.views[posture] = PostureView()
        return v

    def _prune_views(self) -> None:
        alive = set(self.session.postures)
        for p in [p for p in self.views if p not in alive]:
            del self.views[p]

    def searchable(self, posture: Posture) -> bool:
        """Complete postures are searched at once; a partial one once the user moved on."""
        return posture.complete or (posture is not self.session.current and bool(posture.strokes))

    def refresh(self, posture: Posture, wait: bool = False) -> bool:
        """Label and search ``posture`` if its strokes changed. Returns False when the
        retriever was busy (try again next frame) unless ``wait``."""
        v = self.view(posture)
        if v.version == posture.version or not self.searchable(posture):
            return True
        from sketchmo.core.retrieval.retriever import SketchFeature
        from sketchmo.core.sketch.label import label_posture

        t0 = time.perf_counter()
        v.labelled = label_posture(posture.strokes, self.cfg["sketch"], canvas=self.canvas_size)
        t1 = time.perf_counter()
        v.candidates = []
        if self.retriever is not None and v.labelled.usable:
            if not self.lock.acquire(blocking=wait):
                return False
            try:
                v.candidates = self.retriever.candidates(SketchFeature.from_labelled(v.labelled),
                                                         int(self.gui["candidates"]) or None)
            finally:
                self.lock.release()
        t2 = time.perf_counter()
        v.version = posture.version
        self.timings["label"] = (t1 - t0) * 1e3
        self.timings["search"] = (t2 - t1) * 1e3
        return True

    def refresh_all(self, wait: bool = False) -> None:
        for p in self.session.postures:
            if not self.refresh(p, wait=wait):
                return

    def invalidate_candidates(self) -> None:
        """The library changed: every posture is searched again."""
        for v in self.views.values():
            v.version = -1
        self._forget_results()

    def grid_posture(self) -> Posture | None:
        """The posture whose candidates the grid shows: the current one, or while a new
        one is still empty, the last drawn one before it."""
        cur = self.session.current
        if cur.strokes:
            return cur
        idx = self.session.current_index
        for p in reversed(self.session.postures[:idx]):
            if p.strokes:
                return p
        return None

    # -- library ------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        return any(j is not None and not j.done
                   for j in (self.library_job, self.retrieve_job, self.play_job))

    def open_library(self, path: str | None, fallback_to_demo: bool = False) -> None:
        """Open (or build) a library's index in a worker thread."""
        if self.library_job is not None and not self.library_job.done:
            self.banner.add("a library is still loading", "info")
            return
        from sketchmo.core.library.build import open_library

        cfg = self.cfg
        notes: list[str] = []

        def work(job: Job) -> Any:
            from sketchmo.core.retrieval.retriever import Retriever

            try:
                opened, fallback = open_library(cfg, path or None, progress=job.report,
                                              notify=notes.append), None
            except SketchmoError as exc:
                if not fallback_to_demo or not path:
                    raise
                # The kiosk must stay usable: say what is wrong, carry on with the demo.
                opened, fallback = open_library(cfg, None, progress=job.report,
                                              notify=notes.append), str(exc)
            retriever = None
            if opened.index.motions:
                # Built here, off the UI thread, with its in-motion search features
                # ready, so the first "Find motion" is as fast as the rest.
                retriever = Retriever(opened, cfg)
                retriever.prepare()
            return opened, fallback, retriever

        self.library_job = Job("library", work)
        self.library_job.notes = notes  # type: ignore[attr-defined]
        self.library_job.path = path  # type: ignore[attr-defined]

    def _library_done(self, job: Job) -> None:
        for note in getattr(job, "notes", []):
            self.banner.add(note, "warning")
        if job.error:
            self.library_error = job.error
            self.banner.add(f"library not opened: {job.error}", "error")
            return
        opened, fallback_error, retriever = job.result
        if fallback_error:
            self.banner.add(f"{fallback_error}; using the synthetic demo library instead", "error")
        self.opened = opened
        self.library_error = None
        self.retriever = None
        if not opened.index.motions:
            n = len(opened.skipped)
            first = f": {opened.skipped[0]['error']}" if n else ""
            self.library_error = f"no usable motions in {opened.library_path}"
            self.banner.add(f"{self.library_error} ({n} file(s) skipped{first})", "error")
        else:
            self.retriever = retriever
            if opened.skipped:
                self.banner.add(f"{len(opened.skipped)} file(s) of the library skipped "
                                f"(first: {opened.skipped[0]['error']})", "warning")
            if opened.warnings:
                more = f" (+{len(opened.warnings) - 1} more)" if len(opened.warnings) > 1 else ""
                self.banner.add(f"{opened.warnings[0]}{more}", "warning")
        self.library_path_text = "" if opened.is_demo else str(opened.library_path)
        self.invalidate_candidates()

    # -- retrieval ----------------------------------------------------------------------
    def features_and_selections(self) -> tuple[list, list, list[int]]:
        """Sketch features of the usable postures, the user's selected candidates for
        each, and which posture each came from."""
        from sketchmo.core.retrieval.retriever import SketchFeature

        feats, sels, which = [], [], []
        for i, p in enumerate(self.session.postures):
            v = self.views.get(p)
            if v is None or v.labelled is None or not v.labelled.usable or v.version != p.version:
                continue
            feats.append(SketchFeature.from_labelled(v.labelled))
            ranks = p.selected or []
            sels.append([v.candidates[r] for r in ranks if r < len(v.candidates)])
            which.append(i)
        return feats, sels, which

    def start_retrieval(self) -> None:
        """The "Find motion" action: the sequence search in a worker thread."""
        if self.retriever is None:
            self.banner.add("no library loaded: nothing to search", "warning")
            return
        if self.retrieve_job is not None and not self.retrieve_job.done:
            return
        self.refresh_all(wait=True)
        feats, sels, which = self.features_and_selections()
        if not feats:
            self.banner.add("draw a key posture first (five strokes)", "info")
            return
        retriever, lock = self.retriever, self.lock
        use_sel = sels if any(sels) else None

        def work(job: Job) -> Any:
            with lock:
                t0 = time.perf_counter()
                results = retriever.sequence(feats, use_sel)
                t1 = time.perf_counter()
                played = retriever.synthesize(results[0]) if results else None
                t2 = time.perf_counter()
            return results, played, (t1 - t0) * 1e3, (t2 - t1) * 1e3

        self._forget_results()
        self.retrieve_job = Job("retrieve", work)

    def _retrieval_done(self, job: Job) -> None:
        if job.error:
            self.banner.add(f"motion search failed: {job.error}", "error")
            return
        results, played, seq_ms, synth_ms = job.result
        self.results = results
        self.timings["sequence"] = seq_ms
        self.timings["splice"] = synth_ms
        if not results:
            self.banner.add("no motion contains these key postures in order; try fewer "
                            "postures or select other candidates", "info")
            return
        self.result_index = 0
        self._play(played)

    def _play(self, played: tuple | None) -> None:
        if played is None:
            return
        motion, marks = played
        speed = self.playback.speed if self.playback else 1.0
        self.playback = Playback(motion, marks)
        self.playback.speed = speed

    def select_result(self, i: int) -> None:
        """Play result ``i`` (spliced in a worker thread)."""
        if not 0 <= i < len(self.results) or i == self.result_index or self.busy:
            return
        self.result_index = i
        retriever, lock, result = self.retriever, self.lock, self.results[i]

        def work(job: Job) -> Any:
            with lock:
                return retriever.synthesize(result)

        self.play_job = Job("play", work)

    def _forget_results(self) -> None:
        self.results = []
        self.result_index = -1
        self.playback = None

    # -- export -------------------------------------------------------------------------
    def export_target(self) -> Path:
        """Where the Export button writes: the kiosk folder, the name field, never over an
        existing file (a number is added)."""
        name = os.path.basename(self.export_name.strip()) or "sketchmo_result.bvh"
        if not name.lower().endswith(".bvh"):
            name += ".bvh"
        target = self.export_dir() / name
        n = 2
        while target.exists():
            target = target.with_name(f"{Path(name).stem}_{n}.bvh")
            n += 1
        return target

    def request_export(self) -> None:
        """The Export button: logs an export event with the chosen path, which writes it."""
        if self.playback is None:
            self.banner.add("nothing to export yet: press Find motion first", "info")
            return
        self.action("export", path=str(self.export_target()), result=self.result_index)

    def export(self, path: Any, result: Any = None) -> None:
        from sketchmo.core.io.bvh import write_bvh

        if not isinstance(path, str) or not path:
            self.banner.add("export: no file name", "warning")
            return
        if isinstance(result, int) and result != self.result_index and 0 <= result < len(self.results):
            with self.lock:
                motion, _ = self.retriever.synthesize(self.results[result])
        elif self.playback is not None:
            motion = self.playback.motion
        else:
            self.banner.add("nothing to export yet: press Find motion first", "info")
            return
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            write_bvh(path, motion)
        except (OSError, SketchmoError, ValueError) as exc:
            self.banner.add(f"export to {path} failed: {getattr(exc, 'strerror', None) or exc}")
            return
        self.last_export = path
        self.banner.add(f"exported {path}", "info")

    # -- per frame ------------------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Collect finished jobs, search stale postures, advance playback."""
        for attr, done in (("library_job", self._library_done),
                           ("retrieve_job", self._retrieval_done),
                           ("play_job", None)):
            job = getattr(self, attr)
            if job is not None and job.done and not getattr(job, "collected", False):
                job.collected = True  # type: ignore[attr-defined]
                if done is not None:
                    done(job)
                elif job.error:
                    self.banner.add(f"could not play that result: {job.error}")
                else:
                    self._play(job.result)
        grid = self.grid_posture()
        if grid is not None:
            self.refresh(grid)  # first: it is what the user looks at
        self.refresh_all()
        if self.playback is not None:
            self.playback.advance(dt)
        self.banner.expire(self.kiosk)

    def reset(self) -> None:
        """A clean canvas for the next visitor: new session (and log), no results."""
        self.session = SketchSession()
        self.views.clear()
        self._forget_results()
        self.banner.clear()
        self.candidate_latency_ms = None
        if self.writer is not None:
            self.start_recording(None)
