"""The app state, typed: settings, the sketching session and what was read and found for
each posture, the library, the motion results, what the screen reports back (no drawing).

Panels get the one :class:`AppState` and draw from it; they never change it directly:
they record *intents* (:meth:`AppState.request`) that :meth:`AppState.apply_intents`
applies after the frame is drawn. Every edit -- pen, buttons, shortcuts and replayed logs
alike -- goes through :meth:`AppState.handle`: recorded to the session's stroke log first
(flushed per event), then applied by the session (core's
:class:`~sketchmo.core.io.strokelog.PostureEditor`, the log reader's interpreter).

Slow work (opening a library, the sequence search, splicing) runs in a worker thread
(:class:`~sketchmo.app.gui.jobs.Job`); the retriever is shared under a lock, and the
per-stroke candidate search only runs when the lock is free, so a frame never waits for
the worker.
"""
from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from sketchmo.core.config import default_config
from sketchmo.core.errors import SketchmoError
from sketchmo.core.io.strokelog import EDIT_TYPES, StrokeLogError, StrokeLogWriter
from sketchmo.core.build.pipeline import LoadedLibrary

from sketchmo.app.gui.banner import Banner
from sketchmo.app.gui.jobs import Job, user_data_dir
from sketchmo.app.gui.playback import Playback
from sketchmo.app.gui.reading import Reading, read_posture
from sketchmo.app.gui.session import Posture, SketchSession


# -- settings ---------------------------------------------------------------------------

@dataclass(frozen=True)
class GuiSettings:
    """The ``[gui]`` table (see config/default.toml for what each one means)."""

    width: int
    height: int
    canvas_size: tuple[float, float]
    idle_timeout_s: float
    sessions_dir: str
    export_dir: str
    export_name: str
    thumbnail_px: int
    candidates: int
    msaa_samples: int
    window_msaa_samples: int
    font_scale: float
    kiosk_font_scale: float
    replay_events_per_frame: int
    banner_info_s: float
    banner_warning_s: float
    banner_kiosk_error_s: float
    banner_lines: int
    understood_min_score: float


def _valid(key: str, value: Any, default: Any) -> bool:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if key == "canvas_size":
        return (isinstance(value, list) and len(value) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) and 16 <= v <= 8192
                        for v in value))
    if isinstance(default, str):
        return isinstance(value, str)
    if key == "understood_min_score":
        return number and 0.0 <= value <= 1.0
    return number and value >= 0


def gui_settings(cfg: dict[str, Any]) -> tuple[GuiSettings, list[str]]:
    """The ``[gui]`` settings of ``cfg``; a bad value is replaced by the shipped default
    (config/default.toml, which has every key) with a note saying so."""
    shipped = default_config()["gui"]
    table = cfg.get("gui", {})
    notes: list[str] = []
    values: dict[str, Any] = {}
    for f in fields(GuiSettings):
        default = shipped[f.name]
        value = table.get(f.name, default)
        if not _valid(f.name, value, default):
            notes.append(f"[gui] {f.name} = {value!r} is not valid; using {default!r}")
            value = default
        values[f.name] = tuple(float(v) for v in value) if f.name == "canvas_size" else value
    return GuiSettings(**values), notes


# -- per posture ----------------------------------------------------------------------

@dataclass
class PostureResults:
    """What was read and found for one posture (valid while ``version`` matches the
    posture's).

    Attributes
    ----------
    version : int
        The posture version these results are of (-1: none yet).
    reading : Reading or None
    candidates : list of Candidate
        Best first, in the sketch's frame (views as matched).
    stroke_ended_at : float or None
        ``perf_counter`` when the posture's last stroke ended, until its candidates were
        all on screen (the latency measure).
    """

    version: int = -1
    reading: Reading | None = None
    candidates: list = field(default_factory=list)
    stroke_ended_at: float | None = None

    def understood(self, min_score: float) -> bool:
        """False when a complete figure's best match scores below ``min_score`` (it was
        most likely read wrongly); True otherwise (also while nothing is found yet)."""
        if self.reading is None or not self.reading.complete or not self.candidates:
            return True
        return float(self.candidates[0].score) >= min_score


# -- the library, the motion results, the screen ------------------------------------------

@dataclass
class LibraryState:
    """The loaded library and its retriever (both None while loading or after an error)."""

    opened: LoadedLibrary | None = None
    retriever: Any = None  # Retriever
    error: str | None = None
    job: Job | None = None
    path_text: str = ""  # the library bar's folder field


@dataclass
class MotionResults:
    """Motions found through the postures, the one playing, and export."""

    found: list = field(default_factory=list)  # list[SequenceResult]
    selected: int = -1
    playback: Playback | None = None
    search_job: Job | None = None
    play_job: Job | None = None
    export_name: str = ""
    last_export: str | None = None

    def forget(self) -> None:
        self.found, self.selected, self.playback = [], -1, None


@dataclass
class CanvasView:
    """Where the canvas is on screen this frame (logical px <-> screen px)."""

    origin: tuple[float, float]
    scale: float
    size: tuple[float, float]

    def to_screen(self, xy: np.ndarray) -> np.ndarray:
        """Canvas pixels (..., 2) to screen pixels (..., 2)."""
        return np.asarray(self.origin, float) + np.asarray(xy, float) * self.scale

    def to_canvas(self, x: float, y: float) -> tuple[float, float]:
        return ((x - self.origin[0]) / self.scale, (y - self.origin[1]) / self.scale)

    @property
    def rect(self) -> tuple[float, float, float, float]:
        x0, y0 = self.origin
        return (x0, y0, x0 + self.size[0] * self.scale, y0 + self.size[1] * self.scale)


@dataclass
class Screen:
    """What the run loop tells the panels (input device, replay progress, the canvas's
    placement and press state) and what they report back: ``layout``, where each part was
    drawn and with what (rectangles, inks, the messages shown), written into the
    screenshot's sidecar for tests. It is the one thing panels write, and the app never
    reads it back to decide anything."""

    device_name: str = "mouse"
    device_message: str | None = None
    tablet_hover: tuple[float, float] | None = None
    replay_progress: tuple[int, int] | None = None  # (fed, total) while replaying
    canvas: CanvasView | None = None
    canvas_active: bool = False
    layout: dict[str, Any] = field(default_factory=dict)


@dataclass
class Graphics:
    """The GL objects the panels draw with (None until the window is up, or if 3D
    rendering is unavailable)."""

    renderer: Any = None  # SkeletonRenderer
    thumbnails: Any = None  # ThumbnailCache
    viewport: Any = None  # Viewport3D


@dataclass
class Note:
    """A line under the canvas about the posture's reading."""

    text: str
    warning: bool = True  # else a neutral note


@dataclass
class Intent:
    """Something the user asked for in a panel, applied after the frame is drawn."""

    kind: str
    fields: dict[str, Any] = field(default_factory=dict)


#: Intents that are stroke-log events (recorded, then applied by the session).
_LOGGED = (*EDIT_TYPES, "retrieve")


# -- the state ---------------------------------------------------------------------------

@dataclass(eq=False)
class AppState:
    """Everything the panels show. Build with :meth:`create`."""

    cfg: dict[str, Any]
    settings: GuiSettings
    kiosk: bool
    canvas_size: tuple[float, float]
    banner: Banner
    session: SketchSession = field(default_factory=SketchSession)
    per_posture: dict[Posture, PostureResults] = field(default_factory=dict)
    library: LibraryState = field(default_factory=LibraryState)
    motions: MotionResults = field(default_factory=MotionResults)
    screen: Screen = field(default_factory=Screen)
    graphics: Graphics = field(default_factory=Graphics)
    intents: list[Intent] = field(default_factory=list)
    writer: StrokeLogWriter | None = None
    record_path: Path | None = None
    #: Label and search time of the last search (ms), for the status bar.
    timings: dict[str, float] = field(default_factory=dict)
    #: Last stroke of a complete figure to all its candidates on screen (ms), per figure.
    candidate_latencies_ms: list[float] = field(default_factory=list)
    #: Reading and searching after each stroke (ms): the live grid's cost (benchmark).
    stroke_update_ms: list[float] = field(default_factory=list)
    lock: threading.Lock = field(default_factory=threading.Lock)

    @classmethod
    def create(cls, cfg: dict[str, Any], kiosk: bool = False,
               canvas_size: tuple[float, float] | None = None) -> "AppState":
        """The state for a window.

        Parameters
        ----------
        cfg : dict
            The full config.
        kiosk : bool
            Fullscreen kiosk mode (idle reset, larger targets, errors fade).
        canvas_size : (w, h), optional
            Logical canvas size in pixels (a replayed log's); default ``[gui] canvas_size``.
        """
        settings, notes = gui_settings(cfg)
        banner = Banner(settings.banner_info_s, settings.banner_warning_s,
                        settings.banner_kiosk_error_s, settings.banner_lines)
        for note in notes:
            banner.add(note, "warning")
        w, h = canvas_size or settings.canvas_size
        state = cls(cfg, settings, kiosk, (float(w), float(h)), banner)
        state.motions.export_name = settings.export_name
        return state

    # -- directories -----------------------------------------------------------------
    def sessions_dir(self) -> Path:
        d = self.settings.sessions_dir
        return Path(d).expanduser() if d else user_data_dir() / "sessions"

    def export_dir(self) -> Path:
        d = self.settings.export_dir
        return Path(d).expanduser() if d else user_data_dir() / "exports"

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

    # -- intents: what the panels ask for ----------------------------------------------
    def request(self, kind: str, **fields_: Any) -> None:
        """Record a user intent (a panel's button, field or drag); applied after drawing."""
        self.intents.append(Intent(kind, fields_))

    def apply_intents(self) -> None:
        """Apply the intents the panels recorded this frame, in order."""
        pending, self.intents = self.intents, []
        for it in pending:
            self.apply_intent(it)

    def apply_intent(self, it: Intent) -> None:
        f, mo = it.fields, self.motions
        if it.kind in _LOGGED:
            self.action(it.kind, **f)
        elif it.kind == "export":
            self.request_export()
        elif it.kind == "open_library":
            self.open_library(f.get("path"))
        elif it.kind == "library_path_text":
            self.library.path_text = str(f["text"])
        elif it.kind == "export_name":
            mo.export_name = str(f["text"])
        elif it.kind == "select_result":
            self.select_result(int(f["index"]))
        elif it.kind == "dismiss":
            self.banner.dismiss(int(f["index"]))
        elif it.kind == "candidates_shown":
            self._candidates_shown(f["posture"])
        elif it.kind == "reset":
            self.reset()
        elif mo.playback is not None and it.kind in ("play_pause", "seek", "speed"):
            pb = mo.playback
            if it.kind == "play_pause":
                pb.playing = not pb.playing
            elif it.kind == "seek":
                pb.frame, pb.playing = float(f["frame"]), False
            else:
                pb.speed = float(f["speed"])
        elif self.graphics.viewport is not None and it.kind in ("orbit", "zoom"):
            if it.kind == "orbit":
                self.graphics.viewport.drag(f["dx"], f["dy"])
            else:
                self.graphics.viewport.zoom(f["wheel"])

    # -- the one event path -----------------------------------------------------------
    def action(self, kind: str, **fields_: Any) -> None:
        """A GUI action (button or shortcut) as an event through :meth:`handle`."""
        self.handle({"type": kind, "t": round(time.monotonic(), 4), **fields_})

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
        if changed == "stroke":
            # Live candidates: every stroke is read and searched in this very frame, so
            # the grid follows the drawing (the budget is 100 ms from pen-up).
            self.results_of(before).stroke_ended_at = t0 = time.perf_counter()
            self.label_and_search(before)
            self.stroke_update_ms.append((time.perf_counter() - t0) * 1e3)
        if changed in ("delete_posture", "move_posture"):
            self.motions.forget()
        if kind == "retrieve":
            self.start_retrieval()
        elif kind == "export":
            self.export(ev.get("path"), ev.get("result"))
        if changed:
            self._prune_results()

    # -- derived data -----------------------------------------------------------------
    def results_of(self, posture: Posture) -> PostureResults:
        r = self.per_posture.get(posture)
        if r is None:
            r = self.per_posture[posture] = PostureResults()
        return r

    def current_results(self, posture: Posture | None) -> PostureResults | None:
        """``posture``'s results if they are of its strokes as they are now, else None."""
        r = self.per_posture.get(posture) if posture is not None else None
        return r if r is not None and r.version == posture.version else None

    def _prune_results(self) -> None:
        alive = set(self.session.postures)
        for p in [p for p in self.per_posture if p not in alive]:
            del self.per_posture[p]

    def is_final(self, posture: Posture, results: PostureResults | None) -> bool:
        """The posture is meant to be done: its figure is complete, or the user moved on."""
        complete = results is not None and results.reading is not None and results.reading.complete
        return complete or posture is not self.session.current

    def posture_notes(self, posture: Posture) -> list[Note]:
        """What to tell the user about ``posture``'s reading, most important first."""
        results = self.current_results(posture)
        if results is None or results.reading is None:
            return []
        reading = results.reading
        out = []
        if not results.understood(self.settings.understood_min_score):
            best = results.candidates[0].score
            out.append(Note(f"Not understood: the best match scores only {best:.2f} (a figure "
                            f"read right scores about 0.99). The labels show how each stroke "
                            f"was read; if they are right, the library has no closer posture."))
        out += [Note(m) for m in reading.messages(final=self.is_final(posture, results))]
        if reading.lr_ambiguous:
            out.append(Note("left and right were guessed: Swap L/R below flips them", False))
        return out

    def label_and_search(self, posture: Posture, wait: bool = False) -> bool:
        """Read ``posture``'s strokes and search the library with them, if its strokes
        changed. Searches once the reading has a trunk and a limb (matched on the limbs
        present). Returns False when the retriever was busy (try again next frame) unless
        ``wait``."""
        r = self.results_of(posture)
        if r.version == posture.version:
            return True
        if not posture.strokes:
            r.version, r.reading, r.candidates = posture.version, None, []
            return True
        from sketchmo.core.retrieval.retriever import SketchFeature

        t0 = time.perf_counter()
        reading = read_posture(posture.strokes, self.cfg["sketch"], self.canvas_size,
                               swapped=posture.swapped)
        t1 = time.perf_counter()
        candidates: list = []
        retriever = self.library.retriever
        if retriever is not None and reading.searchable:
            if not self.lock.acquire(blocking=wait):
                return False
            try:
                candidates = retriever.candidates(SketchFeature.from_labelled(reading.labelled),
                                                  int(self.settings.candidates) or None)
            finally:
                self.lock.release()
        t2 = time.perf_counter()
        r.version, r.reading, r.candidates = posture.version, reading, candidates
        self.timings["label"] = (t1 - t0) * 1e3
        self.timings["search"] = (t2 - t1) * 1e3
        return True

    def label_and_search_all(self, wait: bool = False) -> None:
        for p in self.session.postures:
            if not self.label_and_search(p, wait=wait):
                return

    def _candidates_shown(self, posture: Posture) -> None:
        r = self.per_posture.get(posture)
        if r is None or r.stroke_ended_at is None:
            return
        if r.reading is not None and r.reading.complete:  # measured on finished figures
            self.candidate_latencies_ms.append((time.perf_counter() - r.stroke_ended_at) * 1e3)
        r.stroke_ended_at = None

    def grid_posture(self) -> Posture | None:
        """The posture whose candidates the grid shows: the current one, or while a new
        one is still empty, the last drawn one before it."""
        cur = self.session.current
        if cur.strokes:
            return cur
        idx = self.session.current_index
        return next((p for p in reversed(self.session.postures[:idx]) if p.strokes), None)

    # -- library ------------------------------------------------------------------------
    @property
    def busy(self) -> bool:
        return any(j is not None and j.running
                   for j in (self.library.job, self.motions.search_job, self.motions.play_job))

    def open_library(self, path: str | None, fallback_to_demo: bool = False) -> None:
        """Open (or build) a library's index in a worker thread."""
        if self.library.job is not None and self.library.job.running:
            self.banner.add("a library is still loading", "info")
            return
        from sketchmo.core.build.pipeline import open_library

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
                retriever = Retriever(opened, cfg, notify=notes.append)
                retriever.prepare()
            return opened, fallback, retriever

        self.library.job = Job("library", work, notes=notes)

    def _library_done(self, job: Job) -> None:
        lib = self.library
        for note in job.context.get("notes", []):
            self.banner.add(note, "warning")
        if job.error:
            lib.error = job.error
            self.banner.add(f"library not opened: {job.error}", "error")
            return
        opened, fallback_error, retriever = job.result
        if fallback_error:
            self.banner.add(f"{fallback_error}; using the synthetic demo library instead", "error")
        lib.opened, lib.error, lib.retriever = opened, None, None
        if not opened.index.motions:
            n = len(opened.skipped)
            first = f": {opened.skipped[0]['error']}" if n else ""
            lib.error = f"no usable motions in {opened.library_path}"
            self.banner.add(f"{lib.error} ({n} file(s) skipped{first})", "error")
        else:
            lib.retriever = retriever
            if opened.skipped:
                self.banner.add(f"{len(opened.skipped)} file(s) of the library skipped "
                                f"(first: {opened.skipped[0]['error']})", "warning")
            if opened.warnings:
                more = f" (+{len(opened.warnings) - 1} more)" if len(opened.warnings) > 1 else ""
                self.banner.add(f"{opened.warnings[0]}{more}", "warning")
        lib.path_text = "" if opened.is_demo else str(opened.library_path)
        # Another library: every posture is searched again, the motions found are gone.
        for r in self.per_posture.values():
            r.version = -1
        self.motions.forget()

    # -- retrieval ----------------------------------------------------------------------
    def features_and_selections(self) -> tuple[list, list]:
        """Sketch features of the searchable postures and the user's picked candidates
        for each."""
        from sketchmo.core.retrieval.retriever import SketchFeature

        feats, sels = [], []
        for p in self.session.postures:
            r = self.current_results(p)
            if r is None or r.reading is None or not r.reading.labelled.usable:
                continue
            feats.append(SketchFeature.from_labelled(r.reading.labelled))
            sels.append([r.candidates[k] for k in p.selected or [] if k < len(r.candidates)])
        return feats, sels

    def start_retrieval(self) -> None:
        """The "Find motion" action: the sequence search in a worker thread."""
        retriever = self.library.retriever
        if retriever is None:
            self.banner.add("no library loaded: nothing to search", "warning")
            return
        if self.motions.search_job is not None and self.motions.search_job.running:
            return
        self.label_and_search_all(wait=True)
        feats, sels = self.features_and_selections()
        if not feats:
            self.banner.add("draw a key posture first (head, body, arms, legs)", "info")
            return
        lock = self.lock
        use_sel = sels if any(sels) else None

        def work(job: Job) -> Any:
            with lock:
                t0 = time.perf_counter()
                found = retriever.sequence(feats, use_sel)
                t1 = time.perf_counter()
                played = retriever.synthesize(found[0]) if found else None
                t2 = time.perf_counter()
            return found, played, (t1 - t0) * 1e3, (t2 - t1) * 1e3

        self.motions.forget()
        self.motions.search_job = Job("retrieve", work)

    def _retrieval_done(self, job: Job) -> None:
        if job.error:
            self.banner.add(f"motion search failed: {job.error}", "error")
            return
        found, played, seq_ms, synth_ms = job.result
        self.motions.found = found
        self.timings["sequence"] = seq_ms
        self.timings["splice"] = synth_ms
        if not found:
            self.banner.add("no motion contains these key postures in order; try fewer "
                            "postures or select other candidates", "info")
            return
        self.motions.selected = 0
        self._play(played)

    def _play(self, played: tuple | None) -> None:
        if played is None:
            return
        motion, marks = played
        old = self.motions.playback
        self.motions.playback = Playback(motion, marks, old.speed if old else 1.0)

    def select_result(self, i: int) -> None:
        """Play result ``i`` (spliced in a worker thread)."""
        mo = self.motions
        if not 0 <= i < len(mo.found) or i == mo.selected or self.busy:
            return
        mo.selected = i
        retriever, lock, result = self.library.retriever, self.lock, mo.found[i]

        def work(job: Job) -> Any:
            with lock:
                return retriever.synthesize(result)

        mo.play_job = Job("play", work)

    # -- export -------------------------------------------------------------------------
    def export_target(self) -> Path:
        """Where the Export button writes: the kiosk folder, the name field, never over an
        existing file (a number is added)."""
        name = os.path.basename(self.motions.export_name.strip()) or self.settings.export_name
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
        if self.motions.playback is None:
            self.banner.add("nothing to export yet: press Find motion first", "info")
            return
        self.action("export", path=str(self.export_target()), result=self.motions.selected)

    def export(self, path: Any, result: Any = None) -> None:
        from sketchmo.core.io.bvh import write_bvh

        mo = self.motions
        if not isinstance(path, str) or not path:
            self.banner.add("export: no file name", "warning")
            return
        if isinstance(result, int) and result != mo.selected and 0 <= result < len(mo.found):
            with self.lock:
                motion, _ = self.library.retriever.synthesize(mo.found[result])
        elif mo.playback is not None:
            motion = mo.playback.motion
        else:
            self.banner.add("nothing to export yet: press Find motion first", "info")
            return
        try:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            write_bvh(path, motion)
        except (OSError, SketchmoError, ValueError) as exc:
            self.banner.add(f"export to {path} failed: {getattr(exc, 'strerror', None) or exc}")
            return
        mo.last_export = path
        self.banner.add(f"exported {path}", "info")

    # -- per frame ------------------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Collect finished jobs, search stale postures, advance playback, fade messages."""
        mo = self.motions
        for job, done in ((self.library.job, self._library_done),
                          (mo.search_job, self._retrieval_done), (mo.play_job, self._played)):
            if job is not None and job.done and not job.collected:
                job.collected = True
                done(job)
        for note in self.session.notes:
            self.banner.add(note, "warning")
        self.session.notes.clear()
        grid = self.grid_posture()
        if grid is not None:
            self.label_and_search(grid)  # first: it is what the user looks at
        self.label_and_search_all()
        if mo.playback is not None:
            mo.playback.advance(dt)
        self.banner.expire(self.kiosk)

    def _played(self, job: Job) -> None:
        if job.error:
            self.banner.add(f"could not play that result: {job.error}")
        else:
            self._play(job.result)

    def reset(self) -> None:
        """A clean canvas for the next visitor: new session (and log), no results."""
        self.session = SketchSession()
        self.per_posture.clear()
        self.motions.forget()
        self.banner.clear()
        self.intents.clear()
        if self.writer is not None:
            self.start_recording(None)
