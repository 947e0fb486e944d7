"""The stroke log: the replayable record of a sketching session (JSON Lines).

The GUI writes it as the user draws, the CLI and the tests read it, the simulator makes
it. One UTF-8 JSON object per line:

``{"type": "session", "version": 1, "canvas": [w, h]}``
    Always the first line. Canvas size in pixels.
``{"type": "down" | "move" | "up", "t": s, "x": px, "y": px, "p": 0..1}``
    Pen samples. Canvas pixels, origin top-left, y pointing *down*; ``t`` in seconds
    (any origin, non-decreasing); ``p`` pressure (1.0 for a mouse; missing = 1.0).
    ``down`` starts a stroke, ``up`` ends it; both carry a sample.
``{"type": "next_posture", "t": s}``
    Ends the current key posture; the next strokes go to a new posture at the end.

GUI actions (they edit the postures; the reader applies them so that
:attr:`StrokeLog.postures` is what the user ended with):

``{"type": "undo", "t": s}``
    Removes the last stroke of the current posture (an open stroke counts as the last).
``{"type": "clear", "t": s}``
    Removes every stroke of the current posture.
``{"type": "select_posture", "t": s, "index": i}``
    Makes posture ``i`` (0-based, in the current order) the current one, e.g. to redraw
    a middle posture: the GUI then sends ``clear`` and the new strokes. Strokes drawn
    without a ``clear`` are added to it (e.g. a forgotten leg). ``next_posture`` then goes
    on to a new posture at the end.
``{"type": "delete_posture", "t": s, "index": i}``
    Removes posture ``i``. If it was the current one, drawing goes on in a new posture at
    the end.
``{"type": "move_posture", "t": s, "from": i, "to": j}``
    Moves posture ``i`` to position ``j`` (``list.insert(j, list.pop(i))``); the current
    posture stays current wherever it goes.
``{"type": "select_candidates", "t": s, "posture": i, "candidates": [r, ...]}``
    The user's choice among posture ``i``'s retrieved candidates (0-based ranks). Kept
    with the posture (it follows moves); redrawing the posture forgets it.
``{"type": "swap_sides", "t": s, "posture": i}``
    Exchanges the figure's left and right in posture ``i``'s reading (the user saw it
    read the wrong way round); a second one undoes it. The candidates are searched again,
    so the posture's picks are forgotten; ``clear`` resets it. Readers that predate it
    warn "unknown event type" and keep the rest of the log.
``{"type": "retrieve", "t": s}`` and ``{"type": "export", "t": s, "path": "..."}``
    Recorded for replay; they do not change the postures.

Any other type is kept in :attr:`StrokeLog.events` and otherwise ignored, with a warning.
Postures left empty are dropped from :attr:`StrokeLog.postures`.

Reading never fails on a bad *line*: malformed lines, impossible events and a log cut
off mid-stroke become warnings naming the line, and everything usable is kept. Only an
unusable log (unreadable file, no valid session header, unknown version) raises
:class:`StrokeLogError`.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Iterable

import numpy as np

from sketchmo.core.model.body import STROKES
from sketchmo.core.errors import SketchmoError

#: The version this module reads and writes.
VERSION = 1
#: Strokes that make a complete posture (the drawing rule).
N_STROKES = len(STROKES)

PEN_TYPES = ("down", "move", "up")
EDIT_TYPES = ("next_posture", "undo", "clear", "select_posture", "delete_posture",
              "move_posture", "select_candidates", "swap_sides")
RECORD_TYPES = ("retrieve", "export")
KNOWN_TYPES = ("session", *PEN_TYPES, *EDIT_TYPES, *RECORD_TYPES)

#: After this many warnings of one kind, the rest are counted rather than listed.
_MAX_WARNINGS_PER_KIND = 5


class StrokeLogError(SketchmoError, ValueError):
    """The log cannot be used at all; the message is one line for the user."""


@dataclass
class Stroke:
    """One pen stroke as recorded (raw samples, canvas pixels, y down).

    Attributes
    ----------
    xy : array, shape (n, 2)
        Sample positions in canvas pixels (origin top-left, y down).
    t : array, shape (n,)
        Sample times in seconds, non-decreasing.
    p : array, shape (n,)
        Pressure 0..1.
    line : int
        Line number of the stroke's ``down`` event in the log (0 if not from a file).
    """

    xy: np.ndarray
    t: np.ndarray
    p: np.ndarray
    line: int = 0

    def __len__(self) -> int:
        return len(self.xy)


@dataclass
class StrokeLog:
    """A read stroke log.

    Attributes
    ----------
    canvas : tuple (w, h)
        Canvas size in pixels.
    version : int
    postures : list of list of Stroke
        The key postures the user ended with (edits applied, empty ones dropped), each
        the strokes in drawing order.
    candidates : list of (list of int) or None
        Per posture, the candidate ranks the user selected (``select_candidates``), or
        None.
    swapped : list of bool
        Per posture, whether the user exchanged the reading's left and right
        (``swap_sides``).
    events : list of dict
        Every well-formed event, header included, in file order (for replay).
    warnings : list of str
        One line each, naming the line of the log they concern.
    """

    canvas: tuple[float, float]
    version: int = VERSION
    postures: list[list[Stroke]] = field(default_factory=list)
    candidates: list[list[int] | None] = field(default_factory=list)
    swapped: list[bool] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)


class _Warnings:
    """Collects warnings, listing at most a few of each kind (a broken GUI can repeat the
    same mistake thousands of times)."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.counts: dict[str, int] = {}

    def add(self, kind: str, message: str) -> None:
        n = self.counts.get(kind, 0) + 1
        self.counts[kind] = n
        if n <= _MAX_WARNINGS_PER_KIND:
            self.lines.append(message)

    def finish(self) -> list[str]:
        out = list(self.lines)
        for kind, n in self.counts.items():
            if n > _MAX_WARNINGS_PER_KIND:
                out.append(f"... and {n - _MAX_WARNINGS_PER_KIND} more warnings like "
                           f"'{kind}'")
        return out


class EditedPosture:
    """A key posture being built by events; identity matters (the current one follows
    moves).

    Attributes
    ----------
    strokes : list of Stroke
    selected : list of int or None
        Candidate ranks the user picked (``select_candidates``); a stroke change forgets
        them.
    version : int
        Bumped on every stroke change, so derived data (labels, candidates) can tell it is
        stale.
    swapped : bool
        The user exchanged the reading's left and right (``swap_sides``); ``clear`` resets it.
    """

    __slots__ = ("strokes", "selected", "version", "swapped")

    def __init__(self) -> None:
        self.strokes: list[Stroke] = []
        self.selected: list[int] | None = None
        self.version = 0
        self.swapped = False

    def touch(self) -> None:
        self.version += 1
        self.selected = None

    @property
    def complete(self) -> bool:
        """All five strokes of the drawing rule are there."""
        return len(self.strokes) >= N_STROKES


#: The types json gives a number (bool is an int subclass, so an exact-type test).
_NUMBER = frozenset((int, float))


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _index(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _parse_header(obj: Any, lineno: int) -> tuple[int, tuple[float, float]]:
    if not isinstance(obj, dict) or obj.get("type") != "session":
        raise StrokeLogError(
            f'line {lineno}: expected the session header {{"type": "session", "version": 1, '
            f'"canvas": [w, h]}}')
    version = obj.get("version")
    if not _index(version):
        raise StrokeLogError(f"line {lineno}: the session header has no integer version")
    if version != VERSION:
        raise StrokeLogError(
            f"line {lineno}: stroke log version {version} is not supported "
            f"(this sketchmo reads version {VERSION})")
    canvas = obj.get("canvas")
    if (not isinstance(canvas, list) or len(canvas) != 2 or not all(_finite(c) for c in canvas)
            or min(canvas) <= 0):
        raise StrokeLogError(
            f"line {lineno}: the session header needs \"canvas\": [width, height] in pixels")
    return version, (float(canvas[0]), float(canvas[1]))


class _NoWarnings:
    def add(self, kind: str, message: str) -> None:
        pass


class PostureEditor:
    """The one interpreter of stroke-log events: pen samples build strokes, edit events edit
    postures. The log reader and the GUI both apply events through it, so a recorded log
    reads back as exactly what the window showed.

    Parameters
    ----------
    warn : object with ``add(kind, message)``, optional
        Receives a one-line message for every event that cannot be applied as it stands
        (default: ignore them).

    Attributes
    ----------
    postures : list of EditedPosture
        In order; the last may be the empty posture being started.
    current : EditedPosture
        The posture strokes go to.
    open_pts : list of (x, y, t, p) or None
        Samples of the stroke being drawn.
    """

    def __init__(self, warn: Any = None) -> None:
        self.warn = warn if warn is not None else _NoWarnings()
        self.postures: list[EditedPosture] = [EditedPosture()]
        self.current: EditedPosture = self.postures[0]
        # The open stroke as lists of samples, and the line of its down event.
        self.open_pts: list[tuple[float, float, float, float]] | None = None
        self.open_line = 0
        self.last_t = -math.inf

    # -- pen --------------------------------------------------------------------------
    def _sample(self, ev: dict, lineno: int) -> tuple[float, float, float, float] | None:
        x, y, t, p = ev.get("x"), ev.get("y"), ev.get("t"), ev.get("p", 1.0)
        # A well-formed sample (nearly all of them) takes one test: JSON numbers are int
        # or float (not bool), finite, time not running back, pressure in 0..1. Anything
        # else goes the long way, which says what was wrong.
        if (type(x) in _NUMBER and type(y) in _NUMBER and type(t) in _NUMBER
                and type(p) in _NUMBER and math.isfinite(x) and math.isfinite(y)
                and math.isfinite(t) and t >= self.last_t and 0.0 <= p <= 1.0):
            self.last_t = t = float(t)
            return float(x), float(y), t, float(p)
        if not (_finite(x) and _finite(y)):
            self.warn.add("bad coordinates",
                          f"line {lineno}: {ev['type']} has no finite x/y; sample skipped")
            return None
        if not _finite(t):
            self.warn.add("bad time", f"line {lineno}: {ev['type']} has no finite t; "
                                      f"using the previous sample's time")
            t = self.last_t if math.isfinite(self.last_t) else 0.0
        elif t < self.last_t:
            # Time must not run backwards; keep the sample (file order is authoritative)
            # but clamp its time so downstream speed estimates stay sane.
            self.warn.add("time backwards", f"line {lineno}: time goes backwards "
                                            f"({t:g} s after {self.last_t:g} s); clamped")
            t = self.last_t
        if not _finite(p):
            self.warn.add("bad pressure", f"line {lineno}: pressure is not a number; using 1.0")
            p = 1.0
        elif not 0.0 <= p <= 1.0:
            self.warn.add("pressure range", f"line {lineno}: pressure {p:g} outside 0..1; clipped")
            p = min(max(p, 0.0), 1.0)
        self.last_t = float(t)
        return float(x), float(y), float(t), float(p)

    def _close(self) -> None:
        if self.open_pts is None:
            return
        pts = self.open_pts
        self.open_pts = None
        if not pts:
            self.warn.add("empty stroke", f"line {self.open_line}: stroke has no valid "
                                          f"samples; dropped")
            return
        arr = np.asarray(pts, dtype=np.float64)
        self.current.strokes.append(Stroke(arr[:, :2].copy(), arr[:, 2].copy(),
                                           arr[:, 3].copy(), self.open_line))
        self.current.touch()

    def _interrupt(self, lineno: int, what: str) -> None:
        if self.open_pts is not None:
            self.warn.add("open stroke", f"line {lineno}: {what} while a stroke is open "
                                         f"(no 'up'); the stroke ends here")
            self._close()

    def apply(self, ev: dict, lineno: int = 0) -> str | None:
        """Apply one pen or edit event (other types are not the editor's business).

        Returns
        -------
        str or None
            ``"stroke"`` when a stroke was completed, the event's type when it was applied,
            None when it was ignored (with a warning) or changed nothing.
        """
        kind = ev.get("type")
        if kind in PEN_TYPES:
            return self.pen(ev, lineno)
        if kind in EDIT_TYPES:
            return self.edit(ev, lineno)
        return None

    def pen(self, ev: dict, lineno: int = 0) -> str | None:
        kind = ev["type"]
        if kind == "down":
            self._interrupt(lineno, "'down'")
            self.open_pts = []
            self.open_line = lineno
        elif self.open_pts is None:
            self.warn.add("no down", f"line {lineno}: '{kind}' outside a stroke "
                                     f"(no 'down' before it); ignored")
            return None
        s = self._sample(ev, lineno)
        if s is not None:
            self.open_pts.append(s)
        if kind == "up":
            n_before = len(self.current.strokes)
            self._close()
            return "stroke" if len(self.current.strokes) > n_before else None
        return kind

    # -- edits ------------------------------------------------------------------------
    def _to_fresh(self) -> None:
        """Make a new (or the trailing empty) posture at the end current."""
        if self.postures and not self.postures[-1].strokes:
            self.current = self.postures[-1]
        else:
            self.current = EditedPosture()
            self.postures.append(self.current)

    def _posture_index(self, ev: dict, key: str, lineno: int) -> int | None:
        i = ev.get(key)
        if not _index(i) or not 0 <= i < len(self.postures):
            self.warn.add("bad index", f"line {lineno}: {ev['type']} {key}={i!r} is not a "
                                       f"posture (0..{len(self.postures) - 1}); ignored")
            return None
        return i

    def edit(self, ev: dict, lineno: int = 0) -> str | None:
        kind = ev["type"]
        if kind == "undo":
            if self.open_pts is not None:  # undo during a stroke cancels it
                self.open_pts = None
            elif self.current.strokes:
                self.current.strokes.pop()
                self.current.touch()
            else:
                self.warn.add("nothing to undo", f"line {lineno}: undo on an empty posture; "
                                                 f"ignored")
                return None
            return kind
        self._interrupt(lineno, f"'{kind}'")
        if kind == "next_posture":
            if not self.current.strokes and self.current is self.postures[-1]:
                self.warn.add("empty next", f"line {lineno}: next_posture on an empty "
                                            f"posture; ignored")
            self._to_fresh()
        elif kind == "clear":
            if not self.current.strokes:
                return None
            self.current.strokes.clear()
            self.current.swapped = False
            self.current.touch()
        elif kind == "swap_sides":
            i = self._posture_index(ev, "posture", lineno)
            if i is None:
                return None
            self.postures[i].swapped = not self.postures[i].swapped
            self.postures[i].touch()  # a new reading: new candidates, the picks forgotten
        elif kind == "select_posture":
            i = self._posture_index(ev, "index", lineno)
            if i is None:
                return None
            self.current = self.postures[i]
        elif kind == "delete_posture":
            i = self._posture_index(ev, "index", lineno)
            if i is None:
                return None
            gone = self.postures.pop(i)
            if gone is self.current or not self.postures:
                self._to_fresh()
        elif kind == "move_posture":
            i = self._posture_index(ev, "from", lineno)
            j = ev.get("to")
            if i is None:
                return None
            if not _index(j) or not 0 <= j < len(self.postures):
                self.warn.add("bad index", f"line {lineno}: move_posture to={j!r} is not a "
                                           f"posture (0..{len(self.postures) - 1}); ignored")
                return None
            self.postures.insert(j, self.postures.pop(i))
        elif kind == "select_candidates":
            i = self._posture_index(ev, "posture", lineno)
            ranks = ev.get("candidates")
            if i is None:
                return None
            if not isinstance(ranks, list) or not all(_index(r) and r >= 0 for r in ranks):
                self.warn.add("bad candidates", f"line {lineno}: select_candidates needs "
                                                f"\"candidates\": [ranks >= 0]; ignored")
                return None
            self.postures[i].selected = list(ranks)
        return kind

    def finish(self, lineno: int) -> list["EditedPosture"]:
        """The postures the user ended with (empty ones dropped, with a warning)."""
        if self.open_pts is not None:
            self.warn.add("cut off", f"line {lineno}: the log ends inside a stroke (cut off?); "
                                     f"the stroke keeps its {len(self.open_pts)} samples")
            self._close()
        kept = [p for p in self.postures if p.strokes]
        n_empty = sum(1 for p in self.postures[:-1] if not p.strokes)
        if n_empty:
            self.warn.add("empty posture", f"{n_empty} empty posture(s) left out")
        return kept


def _check_event(obj: Any, lineno: int, warn: _Warnings) -> dict | None:
    if not isinstance(obj, dict):
        warn.add("not an object", f"line {lineno}: not a JSON object; skipped")
        return None
    kind = obj.get("type")
    if not isinstance(kind, str):
        warn.add("no type", f"line {lineno}: event has no \"type\"; skipped")
        return None
    return obj


_RAW_DECODE = json.JSONDecoder().raw_decode


def _json_line(text: str) -> Any:
    """``json.loads`` of a stripped line, without its whitespace scans (a log has
    thousands of lines and is read on every query)."""
    obj, end = _RAW_DECODE(text)
    if end != len(text):
        raise json.JSONDecodeError("Extra data", text, end)
    return obj


def parse_stroke_log(data: bytes | str, source: str = "stroke log") -> StrokeLog:
    """Read a stroke log from its contents (see :func:`read_stroke_log`).

    Parameters
    ----------
    data : bytes or str
        The whole file.
    source : str
        Name used in error messages.

    Raises
    ------
    StrokeLogError
        No usable session header (missing, malformed, unknown version).
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    lines = data.splitlines(keepends=True)
    warn = _Warnings()
    log: StrokeLog | None = None
    reader = PostureEditor(warn)
    lineno = 0
    for lineno, raw in enumerate(lines, start=1):
        # Only the very last line can be cut off by a crash mid-write.
        cut = lineno == len(lines) and not raw.endswith((b"\n", b"\r"))
        try:
            text = raw.decode("utf-8").strip()
        except UnicodeDecodeError:
            if log is None:
                raise StrokeLogError(f"{source}: line {lineno}: not UTF-8 text") from None
            warn.add("not utf-8", f"line {lineno}: not UTF-8 text; skipped")
            continue
        if not text:
            continue
        try:
            obj = _json_line(text)
        except (json.JSONDecodeError, RecursionError) as exc:
            why = getattr(exc, "msg", "nested too deeply")
            if log is None:
                raise StrokeLogError(f"{source}: line {lineno}: not valid JSON ({why}); "
                                     f"expected the session header") from None
            if cut:
                warn.add("cut line", f"line {lineno}: the last line is cut off (log "
                                     f"truncated?); loaded everything before it")
            else:
                warn.add("bad json", f"line {lineno}: not valid JSON ({why}); skipped")
            continue
        if log is None:
            try:
                version, canvas = _parse_header(obj, lineno)
            except StrokeLogError as exc:
                raise StrokeLogError(f"{source}: {exc}") from None
            log = StrokeLog(canvas=canvas, version=version)
            log.events.append(obj)
            continue
        ev = _check_event(obj, lineno, warn)
        if ev is None:
            continue
        log.events.append(ev)
        kind = ev["type"]
        if kind in PEN_TYPES:
            reader.pen(ev, lineno)
        elif kind in EDIT_TYPES:
            reader.edit(ev, lineno)
        elif kind in RECORD_TYPES:
            pass
        elif kind == "session":
            warn.add("second header", f"line {lineno}: a second session header; ignored")
        else:
            warn.add(f"unknown type {kind}", f"line {lineno}: unknown event type {kind!r}; "
                                             f"ignored")
    if log is None:
        raise StrokeLogError(f"{source}: empty (no session header)")
    kept = reader.finish(lineno)
    log.postures = [p.strokes for p in kept]
    log.candidates = [p.selected for p in kept]
    log.swapped = [p.swapped for p in kept]
    log.warnings = warn.finish()
    return log


def read_stroke_log(path: str | os.PathLike) -> StrokeLog:
    """Read a stroke log file, applying the GUI's posture edits.

    Parameters
    ----------
    path : path-like

    Returns
    -------
    StrokeLog
        Canvas, final postures, every event (for replay) and the warnings.

    Raises
    ------
    StrokeLogError
        The file cannot be read or has no usable session header / an unknown version.
    """
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise StrokeLogError(f"{path}: cannot read ({exc.strerror})") from None
    return parse_stroke_log(data, source=str(path))


def _clean(value: Any) -> Any:
    """JSON-safe copy of an event value (numpy scalars and arrays to Python)."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


class StrokeLogWriter:
    """Appends events to a stroke log, one flushed line per event.

    Each event is written and flushed as soon as it arrives, so a crash loses at most the
    event being written (which the reader then reports as a cut-off last line).

    Parameters
    ----------
    path : path-like
    canvas : (w, h)
        Canvas size in pixels; written in the session header.
    append : bool
        Continue an existing log (no new header; a cut-off last line is closed first so
        it stays one bad line). A missing or empty file gets a header either way.
    fsync : bool
        Also ``os.fsync`` after every event (survives an OS crash; slower).

    Examples
    --------
    >>> with StrokeLogWriter(path, (600, 600)) as w:  # doctest: +SKIP
    ...     w.write({"type": "down", "t": 0.0, "x": 10, "y": 20, "p": 0.5})
    """

    def __init__(self, path: str | os.PathLike, canvas: tuple[float, float], *,
                 append: bool = False, fsync: bool = False) -> None:
        if len(canvas) != 2 or not all(_finite(float(c)) and float(c) > 0 for c in canvas):
            raise StrokeLogError(f"canvas must be [width, height] > 0, not {canvas!r}")
        self.path = os.fspath(path)
        self.canvas = (float(canvas[0]), float(canvas[1]))
        self._fsync = fsync
        existing = append and os.path.exists(self.path) and os.path.getsize(self.path) > 0
        self._fh = open(self.path, "ab" if existing else "wb")
        if existing:
            with open(self.path, "rb") as fh:
                fh.seek(-1, os.SEEK_END)
                if fh.read(1) != b"\n":
                    self._fh.write(b"\n")
        else:
            w, h = self.canvas
            self._emit({"type": "session", "version": VERSION,
                        "canvas": [int(w) if w.is_integer() else w,
                                   int(h) if h.is_integer() else h]})

    def _emit(self, event: dict) -> None:
        line = json.dumps(_clean(event), ensure_ascii=False, allow_nan=False,
                          separators=(", ", ": "))
        self._fh.write(line.encode("utf-8") + b"\n")
        self._fh.flush()
        if self._fsync:
            os.fsync(self._fh.fileno())

    def write(self, event: dict) -> None:
        """Append one event (a dict with a string ``"type"``; finite numbers only).

        Raises
        ------
        StrokeLogError
            Not a dict with a ``type``, a second session header, or a NaN/inf value.
        """
        if not isinstance(event, dict) or not isinstance(event.get("type"), str):
            raise StrokeLogError(f"an event must be a dict with a string 'type', not {event!r}")
        if event["type"] == "session":
            raise StrokeLogError("the session header is written by the writer itself")
        try:
            self._emit(event)
        except ValueError:
            raise StrokeLogError(f"event has a non-finite number: {event!r}") from None

    def write_all(self, events: Iterable[dict]) -> None:
        """Append several events (a leading session header is skipped)."""
        for ev in events:
            if isinstance(ev, dict) and ev.get("type") == "session":
                continue
            self.write(ev)

    def close(self) -> None:
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> "StrokeLogWriter":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write_stroke_log(path: str | os.PathLike, events: Iterable[dict],
                     canvas: tuple[float, float]) -> None:
    """Write a whole stroke log: the session header, then ``events`` (a session header
    among them is skipped).

    Parameters
    ----------
    path : path-like
    events : iterable of dict
    canvas : (w, h)
    """
    with StrokeLogWriter(path, canvas) as w:
        w.write_all(events)
