"""The app state: one typed :class:`AppState` the panels draw from, made of small parts
that each own one job (no drawing here).

- the session (:mod:`.session`): the key postures, edited by stroke-log events, and the
  :class:`~.session.Recording` of those events;
- the library (:mod:`.library`): opening it in a worker thread, its retriever;
- the results: what was read and found for each posture (:mod:`.posture_search`) and the
  motions found through them, playing and exported (:mod:`.motions`);
- the screen (:mod:`.screen`): what the run loop and the panels tell each other.

Panels never change the state directly: they record *intents* (:mod:`.intents`, e.g.
``state.request(Undo())``) that :meth:`AppState.apply_intents` applies after the frame is
drawn, each by its handler in :data:`INTENT_HANDLERS`. Every edit -- pen, buttons,
shortcuts and replayed logs alike -- goes through :meth:`AppState.handle`: recorded to the
session's stroke log first (flushed per event), then applied by the session (core's
:class:`~sketchmo.core.io.strokelog.PostureEditor`, the log reader's interpreter).
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from sketchmo.core.sketch.settings import sketch_settings
from sketchmo.core.retrieval.verdict import verdict_settings

from sketchmo.app.gui.banner import Banner
from sketchmo.app.gui.intents import (
    LOGGED_INTENTS, CandidatesShown, DismissMessage, EditExportName, EditLibraryPath,
    ExportMotion, Intent, LoggedIntent, OpenLibrary, Orbit, PlayPause, RequestExport, Reset,
    Retrieve, Seek, SelectResult, SetSpeed, ShowPanel, Zoom,
)
from sketchmo.app.gui.jobs import user_data_dir
from sketchmo.app.gui.library import Library
from sketchmo.app.gui.motions import MotionResults
from sketchmo.app.gui.posture_search import Note, PostureResults, PostureSearch, posture_notes
from sketchmo.app.gui.screen import Graphics, Screen
from sketchmo.app.gui.session import Posture, Recording, SketchSession
from sketchmo.app.gui.settings import GuiSettings, gui_settings


#: The right column's two panels, shown as tabs where they do not both fit (the
#: layout's choice): the candidate grid, and the motion found with its 3D view.
CANDIDATES_PANEL, MOTION_PANEL = "candidates", "motion"


def _folder(configured: str, default_name: str) -> Path:
    """A configured folder, or ``default_name`` in the user data folder."""
    return Path(configured).expanduser() if configured else user_data_dir() / default_name


@dataclass(eq=False)
class AppState:
    """Everything the panels show. Build with :meth:`create`.

    Attributes
    ----------
    cfg : dict
        The full config (the labeller, the library build and the retriever read theirs).
    settings : GuiSettings
    kiosk : bool
        Fullscreen kiosk mode (idle reset, larger targets, errors fade).
    canvas_size : (w, h)
        Logical canvas size in pixels.
    banner : Banner
        Errors, warnings and notes across the top of the window.
    session, recording, library, posture_search, motions, screen, graphics
        The parts (see the module's docstring).
    intents : list
        Recorded by the panels this frame, applied after it.
    right_panel : str
        Which of the right column's panels a short window shows (:data:`CANDIDATES_PANEL`
        or :data:`MOTION_PANEL`): the candidates once the drawing changes, the motion
        once Find motion is pressed, back to the candidates if none was found.
    """

    cfg: dict[str, Any]
    settings: GuiSettings
    kiosk: bool
    canvas_size: tuple[float, float]
    banner: Banner
    recording: Recording
    library: Library
    posture_search: PostureSearch
    motions: MotionResults
    session: SketchSession = field(default_factory=SketchSession)
    screen: Screen = field(default_factory=Screen)
    graphics: Graphics = field(default_factory=Graphics)
    intents: list[Intent] = field(default_factory=list)
    right_panel: str = CANDIDATES_PANEL

    @classmethod
    def create(cls, cfg: dict[str, Any], kiosk: bool = False,
               canvas_size: tuple[float, float] | None = None) -> AppState:
        """The state for a window.

        Parameters
        ----------
        cfg : dict
            The full config.
        kiosk : bool
            Fullscreen kiosk mode.
        canvas_size : (w, h), optional
            Logical canvas size in pixels (a replayed log's); default ``[gui] canvas_size``.
        """
        settings, notes = gui_settings(cfg)
        banner = Banner(settings.banner_info_s, settings.banner_warning_s,
                        settings.banner_kiosk_error_s, settings.banner_lines)
        for note in notes:
            banner.add(note, "warning")
        sketch, notes = sketch_settings(cfg)
        for note in notes:
            banner.add(note, "warning")
        verdict, notes = verdict_settings(cfg)
        for note in notes:
            banner.add(note, "warning")
        w, h = canvas_size or settings.canvas_size
        size = (float(w), float(h))
        library = Library(cfg, banner)
        return cls(cfg, settings, kiosk, size, banner,
                   recording=Recording(size, _folder(settings.sessions_dir, "sessions"), banner),
                   library=library,
                   posture_search=PostureSearch(sketch, size, settings.candidates, library,
                                                 verdict),
                   motions=MotionResults(library, banner, _folder(settings.export_dir, "exports"),
                                         settings.export_name))

    # -- what the parts are doing ------------------------------------------------------
    @property
    def busy(self) -> bool:
        """A worker is running (a library loading, a search, a splice)."""
        return self.library.loading or self.motions.busy

    @property
    def timings(self) -> dict[str, float]:
        """Label, search, sequence and splice time of the last searches (ms)."""
        return {**self.posture_search.timings, **self.motions.timings}

    def drawing(self) -> tuple:
        """What the search for motions depends on: each drawn posture, in order, with its
        strokes' version (a stroke, clear or swap bumps it) and the user's picks."""
        return tuple((p, p.version, tuple(p.selected or ()))
                     for p in self.session.postures if p.strokes)

    @property
    def motions_out_of_date(self) -> bool:
        """The motions listed were found for a drawing that has changed since."""
        return self.motions.out_of_date(self.drawing())

    def current_results(self, posture: Posture | None) -> PostureResults | None:
        """``posture``'s results if they are of its strokes as they are now, else None."""
        return self.posture_search.current(posture)

    def posture_notes(self, posture: Posture) -> list[Note]:
        """What to tell the user about ``posture``'s reading, most important first."""
        results = self.current_results(posture)
        complete = results is not None and results.readout is not None and results.readout.complete
        # Missing parts are said once the posture is meant to be done: its figure is
        # complete, or the user moved on.
        final = complete or posture is not self.session.current
        return posture_notes(results, final)

    # -- recording ---------------------------------------------------------------------
    def start_recording(self, path: str | os.PathLike | None = None) -> None:
        """Record to ``path``, else a new file in the sessions folder."""
        self.recording.start(path)

    def stop_recording(self) -> None:
        self.recording.stop()

    # -- intents: what the panels ask for ------------------------------------------------
    def request(self, intent: Intent) -> None:
        """Record a user intent (a panel's button, field or drag); applied after drawing."""
        self.intents.append(intent)

    def apply_intents(self) -> None:
        """Apply the intents the panels recorded this frame, in order."""
        pending, self.intents = self.intents, []
        for intent in pending:
            INTENT_HANDLERS[type(intent)](self, intent)

    # -- the one event path ------------------------------------------------------------
    def perform(self, intent: LoggedIntent) -> None:
        """A GUI action (button or shortcut) as a stroke-log event through :meth:`handle`."""
        self.handle(intent.event(round(time.monotonic(), 4)))

    def handle(self, ev: dict) -> None:
        """Record then apply one event (pen, edit, retrieve, export)."""
        self.recording.write(ev)
        before = self.session.current
        changed = self.session.apply(ev)
        if changed == "stroke":
            self.posture_search.stroke_ended(before)
        if changed in ("delete_posture", "move_posture"):
            self.motions.forget()
        kind = ev.get("type")
        if kind == Retrieve.kind:
            self.start_retrieval()
        elif kind == ExportMotion.kind:
            self.motions.export(ev.get("path"), ev.get("result"))
        if changed:
            self.posture_search.keep_only(self.session.postures)
            self.right_panel = CANDIDATES_PANEL  # drawing: its candidates are what matter

    def open_library(self, path: str | None, fallback_to_demo: bool = False) -> None:
        """Open (or build) a library's index in a worker thread."""
        self.library.open(path, fallback_to_demo)

    def start_retrieval(self) -> None:
        """The "Find motion" action: the sequence search in a worker thread."""
        if self.library.retriever is None:
            self.banner.add("no library loaded: nothing to search", "warning")
            return
        if self.motions.searching:
            return
        self.posture_search.label_and_search_all(self.session.postures, wait=True)
        features, selections = self.posture_search.features_and_selections(self.session.postures)
        if not features:
            self.banner.add("draw a key posture first (head, body, arms, legs)", "info")
            return
        self.motions.search(features, selections, self.drawing())
        self.right_panel = MOTION_PANEL

    def request_export(self) -> None:
        """The Export button: logs an export event with the chosen path, which writes it."""
        if self.motions.playback is None:
            self.banner.add("nothing to export yet: press Find motion first", "info")
            return
        self.perform(ExportMotion(str(self.motions.export_target()), self.motions.selected))

    # -- per frame -----------------------------------------------------------------------
    def update(self, dt: float) -> None:
        """Collect finished jobs, search stale postures, advance playback, fade messages."""
        if self.library.collect():
            # Another library: every posture is searched again, the motions found are gone.
            self.posture_search.invalidate()
            self.motions.forget()
        if self.motions.collect() and not self.motions.found:
            self.right_panel = CANDIDATES_PANEL  # nothing found: pick other candidates
        for note in self.session.notes:
            self.banner.add(note, "warning")
        self.session.notes.clear()
        grid = self.session.grid_posture()
        if grid is not None:
            self.posture_search.label_and_search(grid)  # first: it is what the user looks at
        self.posture_search.label_and_search_all(self.session.postures)
        self.motions.advance(dt)
        self.banner.expire(self.kiosk)

    def reset(self) -> None:
        """A clean canvas for the next visitor: new session (and log), no results."""
        self.session = SketchSession()
        self.posture_search.clear()
        self.motions.forget()
        self.motions.last_export = None
        self.banner.clear()
        self.intents.clear()
        self.right_panel = CANDIDATES_PANEL
        if self.recording.active:
            self.recording.start(None)


# -- the intents' handlers ----------------------------------------------------------------

def _toggle_play(st: AppState, _: PlayPause) -> None:
    if st.motions.playback is not None:
        st.motions.playback.playing = not st.motions.playback.playing


def _seek(st: AppState, intent: Seek) -> None:
    if st.motions.playback is not None:
        st.motions.playback.frame, st.motions.playback.playing = float(intent.frame), False


def _set_speed(st: AppState, intent: SetSpeed) -> None:
    if st.motions.playback is not None:
        st.motions.playback.speed = float(intent.speed)


def _orbit(st: AppState, intent: Orbit) -> None:
    if st.graphics.viewport is not None:
        st.graphics.viewport.drag(intent.dx, intent.dy)


def _zoom(st: AppState, intent: Zoom) -> None:
    if st.graphics.viewport is not None:
        st.graphics.viewport.zoom(intent.wheel)


def _set_library_path(st: AppState, intent: EditLibraryPath) -> None:
    st.library.path_text = intent.text


def _set_export_name(st: AppState, intent: EditExportName) -> None:
    st.motions.export_name = intent.text


#: Intent type -> what applying it does. The stroke-log events all take the one event path.
INTENT_HANDLERS: dict[type, Callable[[AppState, Any], None]] = {
    **{kind: AppState.perform for kind in LOGGED_INTENTS},
    RequestExport: lambda st, _: st.request_export(),
    OpenLibrary: lambda st, intent: st.open_library(intent.path),
    EditLibraryPath: _set_library_path,
    EditExportName: _set_export_name,
    SelectResult: lambda st, intent: st.motions.select(intent.index),
    DismissMessage: lambda st, intent: st.banner.dismiss(intent.index),
    CandidatesShown: lambda st, intent: st.posture_search.candidates_shown(intent.posture),
    ShowPanel: lambda st, intent: setattr(st, "right_panel", intent.panel),
    Reset: lambda st, _: st.reset(),
    PlayPause: _toggle_play,
    Seek: _seek,
    SetSpeed: _set_speed,
    Orbit: _orbit,
    Zoom: _zoom,
}
