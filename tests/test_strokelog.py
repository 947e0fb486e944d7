"""The stroke log: writer, reader, GUI edit events, and every way a log can be broken."""
from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from sketchmo.core.errors import SketchmoError
from sketchmo.core.io.strokelog import (StrokeLogError, StrokeLogWriter, parse_stroke_log,
                                     read_stroke_log, write_stroke_log)

HEADER = {"type": "session", "version": 1, "canvas": [600, 400]}


def stroke(x0: float, y0: float, x1: float, y1: float, t0: float = 0.0, n: int = 5) -> list[dict]:
    """Pen events of a straight stroke from (x0, y0) to (x1, y1), n samples at 100 Hz."""
    evs = []
    for i in range(n):
        f = i / (n - 1)
        kind = "down" if i == 0 else ("up" if i == n - 1 else "move")
        evs.append({"type": kind, "t": t0 + 0.01 * i, "x": x0 + f * (x1 - x0),
                    "y": y0 + f * (y1 - y0), "p": 0.5})
    return evs


def text(*events: dict, header: dict | None = HEADER) -> str:
    lines = ([json.dumps(header)] if header else []) + [json.dumps(e) for e in events]
    return "\n".join(lines) + "\n"


def test_round_trip_through_the_writer(tmp_path):
    path = tmp_path / "s.jsonl"
    events = stroke(10, 10, 50, 10) + stroke(20, 0, 20, 40, t0=1) + [
        {"type": "next_posture", "t": 2.0}] + stroke(0, 0, 5, 5, t0=3)
    write_stroke_log(path, events, (600, 400))
    lines = path.read_text("utf-8").splitlines()
    assert json.loads(lines[0]) == HEADER
    log = read_stroke_log(path)
    assert log.canvas == (600.0, 400.0) and log.version == 1
    assert [len(p) for p in log.postures] == [2, 1]
    s = log.postures[0][0]
    assert s.xy.shape == (5, 2) and s.t.shape == (5,) and s.p.shape == (5,)
    np.testing.assert_allclose(s.xy[-1], [50, 10])
    np.testing.assert_allclose(s.t, 0.01 * np.arange(5))
    assert s.line == 2
    assert log.warnings == []
    assert len(log.events) == len(events) + 1 and log.events[0]["type"] == "session"


def test_writer_flushes_every_event_so_a_crash_loses_at_most_one(tmp_path):
    path = tmp_path / "live.jsonl"
    w = StrokeLogWriter(path, (600, 400))
    for ev in stroke(0, 0, 100, 0)[:3]:
        w.write(ev)
    # Read while the writer is still open (as after a crash): all written events are there.
    log = read_stroke_log(path)
    assert len(log.postures) == 1 and len(log.postures[0][0]) == 3
    assert any("ends inside a stroke" in m for m in log.warnings)
    w.close()


def test_writer_refuses_bad_events(tmp_path):
    with StrokeLogWriter(tmp_path / "w.jsonl", (10, 10)) as w:
        with pytest.raises(StrokeLogError):
            w.write({"x": 1})
        with pytest.raises(StrokeLogError):
            w.write({"type": "move", "t": 0, "x": float("nan"), "y": 0})
        with pytest.raises(StrokeLogError):
            w.write({"type": "session", "version": 1, "canvas": [1, 1]})
        w.write({"type": "move", "t": np.float64(0.5), "x": np.int64(3), "y": 2.0})
    assert json.loads((tmp_path / "w.jsonl").read_text().splitlines()[1])["x"] == 3
    with pytest.raises(StrokeLogError):
        StrokeLogWriter(tmp_path / "x.jsonl", (0, 10))


def test_append_resumes_and_closes_a_cut_line(tmp_path):
    path = tmp_path / "a.jsonl"
    path.write_bytes((text(*stroke(0, 0, 50, 0)) + '{"type": "mo').encode())
    with StrokeLogWriter(path, (600, 400), append=True) as w:
        w.write_all(stroke(0, 10, 50, 10, t0=1))
    log = read_stroke_log(path)
    assert [len(p) for p in log.postures] == [2]
    assert any(m.startswith("line 7: not valid JSON") for m in log.warnings)


def test_unicode_paths_and_values(tmp_path):
    path = tmp_path / "skizze-ü.jsonl"
    write_stroke_log(path, [{"type": "export", "t": 0, "path": "exports/ärger.bvh"}], (5, 5))
    assert read_stroke_log(path).events[1]["path"] == "exports/ärger.bvh"


# -- unusable logs ----------------------------------------------------------------------

@pytest.mark.parametrize("content, message", [
    ("", "empty"),
    ("\n\n", "empty"),
    (text(*stroke(0, 0, 1, 1), header=None), "expected the session header"),
    ("not json\n", "line 1: not valid JSON"),
    (text(header={"type": "session", "version": 2, "canvas": [1, 1]}),
     "version 2 is not supported"),
    (text(header={"type": "session", "version": "1", "canvas": [1, 1]}), "integer version"),
    (text(header={"type": "session", "version": 1}), "canvas"),
    (text(header={"type": "session", "version": 1, "canvas": [0, 5]}), "canvas"),
    (text(header={"type": "session", "version": 1, "canvas": "600x400"}), "canvas"),
])
def test_unusable_logs_raise_one_line_errors(content, message):
    with pytest.raises(StrokeLogError) as info:
        parse_stroke_log(content)
    assert message in str(info.value) and "\n" not in str(info.value)
    assert isinstance(info.value, SketchmoError)


def test_missing_file_and_non_utf8_header(tmp_path):
    with pytest.raises(StrokeLogError, match="cannot read"):
        read_stroke_log(tmp_path / "nope.jsonl")
    (tmp_path / "b.jsonl").write_bytes(b"\xff\xfe{}\n")
    with pytest.raises(StrokeLogError, match="UTF-8"):
        read_stroke_log(tmp_path / "b.jsonl")


# -- damaged lines: warnings with line numbers, the rest loads --------------------------

def test_malformed_lines_are_reported_with_their_number():
    content = text(*stroke(0, 0, 50, 0)).splitlines()
    content.insert(3, "{oops")            # line 4, inside the stroke
    content.insert(5, "[1, 2]")           # line 6
    content.insert(6, '{"t": 1}')         # line 7
    log = parse_stroke_log("\n".join(content) + "\n")
    assert len(log.postures[0][0]) == 5
    assert any(m.startswith("line 4: not valid JSON") for m in log.warnings)
    assert "line 6: not a JSON object; skipped" in log.warnings
    assert 'line 7: event has no "type"; skipped' in log.warnings


def test_non_utf8_line_is_skipped():
    data = text(*stroke(0, 0, 50, 0)).encode().splitlines(keepends=True)
    data.insert(2, b'{"type": "move", "x": "\xff"}\n')
    log = parse_stroke_log(b"".join(data))
    assert "line 3: not UTF-8 text; skipped" in log.warnings
    assert len(log.postures[0][0]) == 5


def test_log_cut_mid_stroke_loads_everything_before_the_cut():
    full = text(*stroke(0, 0, 50, 0), {"type": "next_posture", "t": 1},
                *stroke(0, 0, 0, 80, t0=2, n=9))
    cut = full[: full.index('"move", "t": 2.05') + 12]  # cut inside a line
    log = parse_stroke_log(cut)
    assert [len(p) for p in log.postures] == [1, 1]
    assert len(log.postures[1][0]) == 5          # down + 4 moves before the cut line
    assert any("the last line is cut off" in m for m in log.warnings)
    assert any("ends inside a stroke" in m for m in log.warnings)


def test_unknown_event_types_are_kept_and_warned():
    log = parse_stroke_log(text(*stroke(0, 0, 9, 9), {"type": "zoom", "t": 1, "factor": 2}))
    assert log.events[-1]["type"] == "zoom"
    assert "line 7: unknown event type 'zoom'; ignored" in log.warnings


def test_nan_coordinates_are_skipped_with_a_warning():
    evs = stroke(0, 0, 40, 0)
    evs[2]["x"] = float("nan")
    evs[3]["y"] = "12"
    log = parse_stroke_log(text(*evs))   # json.dumps writes NaN, json.loads reads it
    assert len(log.postures[0][0]) == 3
    assert any("line 4: move has no finite x/y" in m for m in log.warnings)
    assert any("line 5: move has no finite x/y" in m for m in log.warnings)


def test_bad_pressure_and_time_are_repaired():
    evs = stroke(0, 0, 40, 0)
    evs[1]["p"] = 3.0
    del evs[2]["p"]
    evs[3]["t"] = None
    log = parse_stroke_log(text(*evs))
    s = log.postures[0][0]
    assert s.p.tolist() == [0.5, 1.0, 1.0, 0.5, 0.5]
    assert s.t[3] == s.t[2]
    assert any("outside 0..1; clipped" in m for m in log.warnings)
    assert any("no finite t" in m for m in log.warnings)


def test_out_of_order_events():
    evs = ([{"type": "move", "t": 0, "x": 1, "y": 1}, {"type": "up", "t": 0, "x": 1, "y": 1}]
           + stroke(0, 0, 40, 0, t0=1)[:3]      # no up: next down closes it
           + stroke(0, 10, 40, 10, t0=2)[:3]    # no up: next_posture closes it
           + [{"type": "next_posture", "t": 3}]
           + stroke(0, 0, 40, 0, t0=5))
    evs[-2]["t"] = 4.0                           # time runs backwards
    log = parse_stroke_log(text(*evs))
    assert [[len(s) for s in p] for p in log.postures] == [[3, 3], [5]]
    w = "\n".join(log.warnings)
    assert "line 2: 'move' outside a stroke" in w and "line 3: 'up' outside a stroke" in w
    assert "line 7: 'down' while a stroke is open" in w
    assert "line 10: 'next_posture' while a stroke is open" in w
    assert "time goes backwards" in w
    assert np.all(np.diff(log.postures[1][0].t) >= 0)


def test_repeated_warnings_are_summarised():
    evs = [{"type": "move", "t": i, "x": 1, "y": 1} for i in range(40)]
    log = parse_stroke_log(text(*evs))
    assert len(log.warnings) == 6
    assert log.warnings[-1].startswith("... and 35 more warnings")


def test_second_header_and_empty_strokes():
    log = parse_stroke_log(text(HEADER, {"type": "down", "t": 0, "x": None, "y": 1},
                                {"type": "up", "t": 0, "x": None, "y": 1}))
    assert log.postures == []
    assert any("second session header" in m for m in log.warnings)
    assert any("stroke has no valid samples" in m for m in log.warnings)


# -- GUI edit events --------------------------------------------------------------------

_clock = itertools.count(100)


def posture(tag: float, n_strokes: int = 1) -> list[dict]:
    """A posture of n strokes whose first sample's x is ``tag`` (to recognise it), drawn
    later than every posture before it."""
    evs = []
    for k in range(n_strokes):
        evs += stroke(tag, 10 * k, tag + 30, 10 * k, t0=next(_clock))
    return evs


def tags(log) -> list[list[float]]:
    return [[float(s.xy[0, 0]) for s in p] for p in log.postures]


NEXT = {"type": "next_posture", "t": 1e6}


def test_undo_and_clear():
    log = parse_stroke_log(text(*posture(1, 3), {"type": "undo", "t": 9}, NEXT,
                                *posture(2, 2), {"type": "clear", "t": 9}, *posture(3, 1),
                                {"type": "undo", "t": 9}, {"type": "undo", "t": 9}))
    assert tags(log) == [[1, 1]]
    assert any("undo on an empty posture" in m for m in log.warnings)


def test_undo_during_a_stroke_cancels_it():
    evs = posture(1, 1) + stroke(5, 5, 9, 9)[:2] + [{"type": "undo", "t": 9}]
    log = parse_stroke_log(text(*evs))
    assert tags(log) == [[1]]


def test_select_posture_to_redraw_a_middle_one():
    evs = (posture(1) + [NEXT] + posture(2) + [NEXT] + posture(3) + [NEXT]
           + [{"type": "select_posture", "t": 9, "index": 1}, {"type": "clear", "t": 9}]
           + posture(20, 2)
           + [NEXT] + posture(4))                   # next goes on at the end
    log = parse_stroke_log(text(*evs))
    assert tags(log) == [[1], [20, 20], [3], [4]]
    assert log.warnings == []


def test_select_posture_then_add_a_forgotten_stroke():
    evs = posture(1, 4) + [NEXT] + posture(2) + [{"type": "select_posture", "t": 9, "index": 0}] \
        + posture(7)
    assert tags(parse_stroke_log(text(*evs))) == [[1, 1, 1, 1, 7], [2]]


def test_delete_and_move_postures():
    evs = (posture(1) + [NEXT] + posture(2) + [NEXT] + posture(3) + [NEXT] + posture(4)
           + [{"type": "move_posture", "t": 9, "from": 3, "to": 0}]     # 4 1 2 3, 4 current
           + [{"type": "delete_posture", "t": 9, "index": 2}]          # 4 1 3
           + posture(5))                                               # still drawing in 4
    assert tags(parse_stroke_log(text(*evs))) == [[4, 5], [1], [3]]


def test_deleting_the_current_posture_goes_on_in_a_new_one():
    evs = posture(1) + [NEXT] + posture(2) + [{"type": "delete_posture", "t": 9, "index": 1}] \
        + posture(3)
    assert tags(parse_stroke_log(text(*evs))) == [[1], [3]]


def test_bad_edit_indices_are_ignored_with_warnings():
    evs = posture(1) + [{"type": "select_posture", "t": 9, "index": 5},
                        {"type": "delete_posture", "t": 9, "index": -1},
                        {"type": "move_posture", "t": 9, "from": 0, "to": 3},
                        {"type": "select_posture", "t": 9, "index": True}]
    log = parse_stroke_log(text(*evs))
    assert tags(log) == [[1]]
    assert sum("is not a posture" in m for m in log.warnings) == 4


def test_candidates_follow_their_posture_and_reset_on_redraw():
    evs = (posture(1) + [NEXT] + posture(2) + [NEXT]
           + [{"type": "retrieve", "t": 9},
              {"type": "select_candidates", "t": 9, "posture": 0, "candidates": [0, 3]},
              {"type": "select_candidates", "t": 9, "posture": 1, "candidates": [1]},
              {"type": "select_candidates", "t": 9, "posture": 1, "candidates": ["x"]},
              {"type": "move_posture", "t": 9, "from": 0, "to": 1},
              {"type": "select_posture", "t": 9, "index": 0}]
           + posture(9)
           + [{"type": "export", "t": 9, "path": "out.bvh"}])
    log = parse_stroke_log(text(*evs))
    assert tags(log) == [[2, 9], [1]]
    assert log.candidates == [None, [0, 3]]
    assert any("select_candidates needs" in m for m in log.warnings)


def test_empty_postures_are_dropped():
    evs = posture(1) + [NEXT, NEXT] + posture(2) + [NEXT] + \
        [{"type": "select_posture", "t": 9, "index": 0}, {"type": "clear", "t": 9}, NEXT]
    log = parse_stroke_log(text(*evs))
    assert tags(log) == [[2]]
    assert any("next_posture on an empty posture" in m for m in log.warnings)
    assert any("1 empty posture(s) left out" in m for m in log.warnings)


def test_damaged_logs_load_or_fail_with_a_strokelogerror():
    import random
    base = text(*posture(1, 5), NEXT, *posture(2, 5)).encode()
    rnd = random.Random(4)
    loaded = 0
    for _ in range(300):
        b = bytearray(base)
        for _ in range(rnd.randint(1, 20)):
            i = rnd.randrange(len(b))
            op = rnd.random()
            if op < 0.4:
                b[i] = rnd.randrange(256)
            elif op < 0.7:
                del b[i:i + rnd.randint(1, 80)]
            else:
                b[i:i] = bytes(rnd.randrange(256) for _ in range(rnd.randint(1, 8)))
        try:
            log = parse_stroke_log(bytes(b[:rnd.randrange(len(b) + 1)]))
        except StrokeLogError as exc:
            assert "\n" not in str(exc)
            continue
        loaded += 1
        assert all("\n" not in w for w in log.warnings)
        for p in log.postures:
            for s in p:
                assert len(s.xy) == len(s.t) == len(s.p) > 0
                assert np.isfinite(s.xy).all() and np.all(np.diff(s.t) >= 0)
    assert loaded > 100


def test_swap_sides_reaches_the_read_log_per_posture():
    log = parse_stroke_log(text(
        *stroke(0, 0, 10, 10), {"type": "next_posture", "t": 1.0},
        *stroke(0, 0, 20, 20, t0=2.0), {"type": "swap_sides", "t": 3.0, "posture": 1},
        {"type": "next_posture", "t": 4.0}, *stroke(0, 0, 5, 5, t0=5.0),
        {"type": "swap_sides", "t": 6.0, "posture": 0},
        {"type": "swap_sides", "t": 6.5, "posture": 0}))  # swapped back
    assert len(log.postures) == 3 and log.swapped == [False, True, False]
    assert not log.warnings
