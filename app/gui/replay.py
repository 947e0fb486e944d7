"""Replaying a stroke log through the app's input path, and comparing logs.

The replay hands the log's events, a few per frame (timing compressed), to the same
handler the pen and mouse events go to (``AppState.handle``). It waits while the app is
busy (a library loading, a search running), so actions such as ``retrieve`` and
``export`` see the state they saw when recorded.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

from sketchmo.core.io.strokelog import PEN_TYPES, StrokeLog

if TYPE_CHECKING:
    from sketchmo.app.gui.state import AppState


class Replay:
    """Feeds a read :class:`~sketchmo.core.io.strokelog.StrokeLog` to the app.

    Parameters
    ----------
    log : StrokeLog
    pen_events_per_frame : int
        Pen samples fed per frame; any other event (an edit or action) ends the frame's
        batch so its effect is drawn before the next one.
    """

    def __init__(self, log: StrokeLog, pen_events_per_frame: int = 40) -> None:
        self.events = [ev for ev in log.events if ev.get("type") != "session"]
        self.per_frame = max(1, int(pen_events_per_frame))
        self.position = 0
        self.settle_frames = 0

    @property
    def fed_all(self) -> bool:
        return self.position >= len(self.events)

    @property
    def finished(self) -> bool:
        """Every event fed and a few frames drawn since (thumbnails, results shown)."""
        return self.fed_all and self.settle_frames >= 4

    def next_events(self, busy: bool) -> list[dict]:
        """This frame's events (none while the app is busy)."""
        if busy:
            self.settle_frames = 0
            return []
        if self.fed_all:
            self.settle_frames += 1
            return []
        out: list[dict] = []
        while self.position < len(self.events) and len(out) < self.per_frame:
            ev = self.events[self.position]
            self.position += 1
            out.append(ev)
            if ev.get("type") not in PEN_TYPES or ev.get("type") == "up":
                break  # let the app draw (and search) before the next step
        return out


def _rebased(events: list[dict]) -> list[dict]:
    """Events without the session header, times relative to the first timed event."""
    evs = [ev for ev in events if ev.get("type") != "session"]
    t0 = next((ev["t"] for ev in evs if isinstance(ev.get("t"), (int, float))), 0.0)
    out = []
    for ev in evs:
        e = dict(ev)
        if isinstance(e.get("t"), (int, float)):
            e["t"] = e["t"] - t0
        out.append(e)
    return out


def logs_equal(a: list[dict], b: list[dict], time_tolerance: float = 1e-6) -> tuple[bool, str]:
    """Whether two logs' events are the same session: the same events in the same order,
    equal in every field, times compared after re-basing each log on its first timed
    event (the header's canvas must match too).

    Returns
    -------
    (bool, str)
        And, when they differ, where.
    """
    ha = next((e for e in a if e.get("type") == "session"), None)
    hb = next((e for e in b if e.get("type") == "session"), None)
    if (ha or {}).get("canvas") != (hb or {}).get("canvas"):
        return False, f"canvas {(ha or {}).get('canvas')} != {(hb or {}).get('canvas')}"
    ra, rb = _rebased(a), _rebased(b)
    if len(ra) != len(rb):
        return False, f"{len(ra)} events != {len(rb)} events"
    for i, (x, y) in enumerate(zip(ra, rb)):
        if set(x) != set(y):
            return False, f"event {i}: fields {sorted(x)} != {sorted(y)}"
        for k in x:
            vx, vy = x[k], y[k]
            if isinstance(vx, (int, float)) and isinstance(vy, (int, float)) \
                    and not isinstance(vx, bool) and not isinstance(vy, bool):
                tol = time_tolerance if k == "t" else 1e-9
                if not math.isclose(vx, vy, rel_tol=0, abs_tol=tol):
                    return False, f"event {i}: {k} {vx!r} != {vy!r}"
            elif vx != vy:
                return False, f"event {i}: {k} {vx!r} != {vy!r}"
    return True, ""


def describe_state(state: AppState) -> dict[str, Any]:
    """A JSON summary of what the window shows (for tests and the benchmark)."""
    s = state.session
    postures = []
    for p in s.postures:
        r = state.current_results(p)
        readout = r.readout if r is not None else None
        postures.append({
            "strokes": len(p.strokes), "selected": p.selected, "swapped": p.swapped,
            "candidates": len(r.candidates) if r is not None else 0,
            "best_score": float(r.candidates[0].score) if r is not None and r.candidates else None,
            "labelled": bool(readout is not None and readout.labelled.usable),
            "complete": bool(readout is not None and readout.complete),
            "understood": r.understood() if r is not None else True,
            "parts": readout.parts if readout is not None else [],
            "present": ([bool(v) for v in readout.labelled.present] if readout is not None else []),
            "messages": [n.text for n in state.posture_notes(p)],
        })
    mo, lib = state.motions, state.library
    pb = mo.playback
    return {
        "postures": postures,
        "current": s.current_index,
        "results": len(mo.found),
        "results_out_of_date": state.motions_out_of_date,
        "result_index": mo.selected,
        "playing": bool(pb is not None and pb.playing),
        "playback_frames": pb.n_frames if pb is not None else 0,
        "playback_frame": float(pb.frame) if pb is not None else None,
        "banner": [{"level": m.level, "text": m.text} for m in state.banner.messages],
        "library": None if lib.opened is None else {
            "demo": bool(lib.opened.is_demo), "motions": len(lib.opened.index.motions),
            "path": str(lib.opened.library_path)},
        "library_error": lib.error,
        "record_path": str(state.recording.path) if state.recording.path else None,
        "last_export": mo.last_export,
        "timings_ms": {k: round(v, 3) for k, v in state.timings.items()},
        "candidate_latencies_ms": [round(v, 2)
                                   for v in state.posture_search.candidate_latencies_ms],
    }
