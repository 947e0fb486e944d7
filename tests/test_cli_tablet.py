"""``sketchmo tablet …`` on the real shared data (and on a fake hidapi for list/record)."""
from __future__ import annotations

import csv
import json
import re
import subprocess
import sys

import pytest

from sketchmo.app.cli import main
from sketchmo.app.tablet.recording import read_recording
from sketchmo.app.tablet.quirks import load_quirks, make_decoder

from test_tablet_device import FakeHid, huion_hs610, keyboard, xppen_deco01v2


def run(capsys, *argv: str) -> tuple[int, str, str]:
    rc = main(list(argv))
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    return rc, out, err


def one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    return lines[0]


# --- describe ----------------------------------------------------------------------------------

@pytest.mark.parametrize("name, device, want", [
    ("wacom_ctl4100_intuos_s_056a_0374.rdesc.txt", "056a:0374", [(0x10, 27, 15200, 9500, 4095)]),
    ("wacom_pth660_intuos_pro_m_056a_0357.rdesc.txt", "056a:0357", [(0x10, 27, 44800, 29600, 8191)] * 2),
    ("huion_kamvas_pro19_256c_006b.rdesc.txt", "256c:006b", [(0x0A, 10, 32767, 32767, 16383)]),
    ("xppen_artist24_28bd_093a.rdesc.txt", "28bd:093a", [(0x07, 10, 32767, 32767, 8191)]),
    ("huion_inspiroy2s_h641p_256c_0066.rdesc.txt", "256c:0066", [(0x0A, 10, 32767, 32767, 8191)]),
    ("huion_hs610_256c_006d.rdesc.txt", "256c:006d",
     [(0x08, 12, 50800, 31750, 8191), (0x0A, 10, 32767, 32767, 8191), (0x08, 12, 50800, 31750, 8191)]),
])
def test_describe_shared_descriptors(shared, capsys, name, device, want):
    rc, out, err = run(capsys, "tablet", "describe", "--descriptor",
                       str(shared / "tablets" / "descriptors" / name), "--device", device, "--json")
    assert rc == 0 and err == ""
    doc = json.loads(out)
    got = [(r["report_id"], r["report_length"], d["x_max"], d["y_max"], d["pressure_max"])
           for d in doc["descriptors"] for r in d["pen_reports"]]
    assert got == want


def test_describe_lists_fields_with_bit_offsets(shared, capsys):
    rc, out, _ = run(capsys, "tablet", "describe", "--descriptor",
                     str(shared / "tablets" / "recordings" / "xppen_deco01v2_pen_coords.hid"), "--json")
    assert rc == 0
    (entry,) = json.loads(out)["descriptors"]
    assert (entry["vendor_id"], entry["product_id"], entry["decoder"]) == ("28bd", "0905", "descriptor")
    assert entry["remap"] == {"eraser": "barrel2"}
    (report,) = entry["pen_reports"]
    fields = {(f["role"], f["bit_offset"], f["bit_size"], f["logical_min"], f["logical_max"]) for f in report["fields"]}
    assert {("tip", 8, 1, 0, 1), ("barrel", 9, 1, 0, 1), ("eraser", 10, 1, 0, 1), ("in_range", 13, 1, 0, 1),
            ("x", 16, 16, 0, 32767), ("y", 32, 16, 0, 32767), ("pressure", 48, 16, 0, 8191)} <= fields
    assert report["physical_size_mm"] == [254.0, 158.75]  # 10 x 6.25 in from the descriptor


def test_describe_legacy_wacom_and_binary_and_hex_files(shared, capsys, tmp_path):
    rc, out, _ = run(capsys, "tablet", "describe", "--descriptor",
                     str(shared / "tablets" / "recordings" / "wacom_penstation2_056a_0061.hid"), "--json")
    entry = json.loads(out)["descriptors"][0]
    assert rc == 0 and entry["decoder"] == "wacom_graphire" and (entry["x_max"], entry["y_max"]) == (3250, 2320)
    raw = read_recording(shared / "tablets" / "recordings" / "huion_hs610_default_pen_tilt.hid").devices[0].descriptor
    (tmp_path / "rd.bin").write_bytes(raw)  # as read from /sys/…/report_descriptor
    dump = "\n".join(raw[i:i + 16].hex(" ") for i in range(0, len(raw), 16))  # usbhid-dump style
    (tmp_path / "rd.txt").write_text("001:005:001:DESCRIPTOR         1557634289.487561\n" + dump + "\n")
    for f in ("rd.bin", "rd.txt"):
        rc, out, _ = run(capsys, "tablet", "describe", "--descriptor", str(tmp_path / f), "--json")
        rep = json.loads(out)["descriptors"][0]
        assert rc == 0 and (rep["x_max"], rep["pressure_max"]) == (32767, 8191), f
    # The text form lists the same pen fields as the JSON form, one line each.
    rc, out, _ = run(capsys, "tablet", "describe", "--descriptor", str(tmp_path / "rd.bin"))
    assert rc == 0 and "  pen report 0x0a, 10 bytes\n" in out
    text_fields = [(int(m[1]), int(m[2]), int(m[3]), int(m[4]), m[5], m[6]) for m in re.finditer(
        r"^    bit +(\d+) \(byte +(\d+) bit (\d)\) +(\d+) bits  (\S+) +(\S+) ", out, re.MULTILINE)]
    (json_report,) = rep["pen_reports"]
    assert text_fields == [(f["bit_offset"], f["byte"], f["bit"], f["bit_size"], f["role"], f["usage"])
                           for f in json_report["fields"]]
    assert [f[4] for f in text_fields] == ["tip", "barrel", "eraser", "invert", "invert", "invert",
                                           "in_range", "x", "y", "pressure", "tilt_x", "tilt_y"]


def test_describe_errors_are_one_line(capsys, tmp_path):
    bad = tmp_path / "bad.bin"
    bad.write_bytes(bytes([0x05, 0x01, 0x26, 0xFF]))
    rc, out, err = run(capsys, "tablet", "describe", "--descriptor", str(bad), "--json")
    assert rc == 1 and json.loads(out)["descriptors"][0]["error"].startswith("byte 2:")
    assert "is invalid: byte 2: item 0x26 needs 2 data bytes" in one_line(err)
    rc, out, err = run(capsys, "tablet", "describe", "--descriptor", str(tmp_path / "none.hid"))
    assert rc == 1 and out == "" and "cannot read" in one_line(err)
    rc, out, err = run(capsys, "tablet", "describe", "--descriptor", str(bad), "--device", "huion")
    assert rc == 1 and "--device must be VID:PID" in one_line(err)


# --- decode -----------------------------------------------------------------------------------

@pytest.mark.slow
def test_decode_every_pen_recording_to_json_lines(shared, capsys):
    quirks = load_quirks()
    samples = [r for r in csv.DictReader(
        [l for l in (shared / "tablets" / "samples.tsv").read_text().splitlines() if not l.startswith("#")],
        delimiter="\t")]
    checked = 0
    for path in sorted((shared / "tablets" / "recordings").glob("*_pen_*.hid")) + [
            shared / "tablets" / "recordings" / "wacom_penstation2_056a_0061.hid"]:
        rc, out, err = run(capsys, "tablet", "decode", "--recording", str(path), "--json")
        assert rc == 0, err
        dev = read_recording(path).devices[0]
        dec = make_decoder(dev.descriptor, quirks.for_device(dev.vendor_id, dev.product_id))
        pen_events = [e for e in dev.events if dec.decode(e.data, e.t) is not None]
        lines = out.splitlines()
        assert len(lines) == len(pen_events) == dec.stats.decoded
        assert one_line(err).startswith(f"sketchmo: {path}: {dec.stats.decoded} pen reports decoded")
        by_time = {}
        for line, e in zip(lines, pen_events):
            assert line.startswith('{"t": ' + e.t_text + ",")  # the time as written in the file
            rec = json.loads(line)
            assert list(rec) == ["t", "x", "y", "pressure", "tip", "in_range", "barrel", "eraser"]
            by_time.setdefault(e.t_text, rec)
        for row in (r for r in samples if r["file"] == path.name):
            rec = by_time[row["time_s"]]
            assert round(rec["x"] * dec.x_max) == int(row["x"]) and round(rec["y"] * dec.y_max) == int(row["y"])
            assert round(rec["pressure"] * dec.pressure_max) == min(int(row["pressure"]), dec.pressure_max)
            assert (rec["tip"], rec["in_range"], rec["barrel"]) == (row["tip"] == "1", row["in_range"] == "1", row["button1"] == "1")
            checked += 1
    assert checked == 48  # every row of samples.tsv


def test_decode_strokes_and_all_fields(shared, capsys):
    path = str(shared / "tablets" / "recordings" / "huion_hs610_default_pen_pressure.hid")
    rc, out, _ = run(capsys, "tablet", "decode", "--recording", path, "--strokes", "600x400")
    events = [json.loads(l) for l in out.splitlines()]
    assert rc == 0 and [e["type"] for e in events].count("down") == 1 and events[-1]["type"] == "up"
    assert all(0 <= e["x"] <= 600 and 0 <= e["y"] <= 400 for e in events)
    assert max(e["p"] for e in events) == 1.0
    rc, out, _ = run(capsys, "tablet", "decode", "--recording", path, "--all-fields")
    first = json.loads(out.splitlines()[0])
    assert (first["x_raw"], first["y_raw"], first["tilt_x"], first["tilt_y"]) == (13641, 15937, -36, -22)


def test_a_bad_tablet_setting_is_a_warning_and_the_shipped_value(shared, capsys, tmp_path):
    """[tablet] goes through the shared settings reader: a pressure curve that is not a
    number is one warning line, and the strokes come out as with the shipped curve."""
    path = str(shared / "tablets" / "recordings" / "huion_hs610_default_pen_pressure.hid")
    cfg = tmp_path / "bad.toml"
    cfg.write_text('[tablet]\npressure_gamma = "soft"\n')
    rc, shipped, _ = run(capsys, "tablet", "decode", "--recording", path, "--strokes", "600x400")
    rc_bad, out, err = run(capsys, "tablet", "decode", "--recording", path, "--strokes", "600x400",
                           "--config", str(cfg))
    assert rc == rc_bad == 0 and out == shipped
    assert err.splitlines()[0] == ("sketchmo: warning: [tablet] pressure_gamma = 'soft' is not "
                                   "valid; using 1.0")


def test_decode_refuses_non_pen_and_broken_files_in_one_line(shared, capsys, tmp_path):
    rc, out, err = run(capsys, "tablet", "decode", "--recording",
                       str(shared / "tablets" / "recordings" / "xppen_deco01v2_frame_buttons.hid"), "--json")
    assert rc == 1 and out == "" and "declares no pen report" in one_line(err)
    broken = tmp_path / "b.hid"
    broken.write_text("R: 2 05 0d\nE: 0.1 3 07 a0\n")
    rc, out, err = run(capsys, "tablet", "decode", "--recording", str(broken), "--json")
    assert rc == 1 and out == "" and one_line(err) == f"sketchmo: {broken}:2: E: line says 3 bytes but has 2"


# --- list and record (fake hidapi standing in for hardware) -------------------------------------

@pytest.fixture
def fake_hidraw(monkeypatch):
    """Install a fake ``hidraw`` module (what cython-hidapi provides on Linux)."""
    def install(*interfaces):
        world = FakeHid(*interfaces, name="hidraw")
        monkeypatch.setitem(sys.modules, "hidraw", world.as_module())
        monkeypatch.setattr(sys, "platform", "linux")
        return world
    return install


def test_list_json_shows_pens_and_reasons(capsys, fake_hidraw):
    fake_hidraw(*huion_hs610(), keyboard())
    rc, out, err = run(capsys, "tablet", "list", "--json")
    assert rc == 0 and err == ""
    doc = json.loads(out)
    assert doc["backend"] == "hidraw"
    rows = {d["path"]: d for d in doc["devices"]}
    assert rows["fake:huion:1"]["looks_like_pen"] is True
    assert rows["fake:huion:1"]["name"] == "Huion HS610"
    assert rows["fake:huion:1"]["reasons"][-1].startswith("descriptor: pen report 0x0a")
    assert rows["fake:kbd:0"]["looks_like_pen"] is False
    # The text form: one line per interface (marked when it looks like a pen), its reasons below.
    rc, out, _ = run(capsys, "tablet", "list")
    lines = out.splitlines()
    assert rc == 0 and lines[0] == f"backend: hidraw, {len(doc['devices'])} HID interface(s)"
    for d in doc["devices"]:
        (i,) = [n for n, l in enumerate(lines) if l.endswith(f"[{d['path']}]")]
        mark = "PEN?" if d["looks_like_pen"] else "    "
        assert lines[i].startswith(f"{mark} {d['vendor_id']}:{d['product_id']} if{d['interface']:<2} ")
        assert d["name"] in lines[i]
        assert lines[i + 1:i + 1 + len(d["reasons"])] == [f"       - {r}" for r in d["reasons"]]


def test_list_without_hidapi_is_one_line(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "hidraw", None)
    monkeypatch.setitem(sys.modules, "hid", None)
    rc, out, err = run(capsys, "tablet", "list", "--json")
    assert rc == 1 and out == "" and one_line(err).startswith("sketchmo: hidapi is not usable")


def test_record_without_a_tablet_says_so_in_one_line(capsys, fake_hidraw, tmp_path):
    fake_hidraw(keyboard())
    rc, out, err = run(capsys, "tablet", "record", "--out", str(tmp_path / "r.hid"))
    assert rc == 1 and out == ""
    assert one_line(err) == ("sketchmo: no pen tablet found (1 HID interface(s) seen); plug one in, "
                             "or see `sketchmo tablet list`")
    assert not (tmp_path / "r.hid").exists()


def test_record_then_decode_round_trips(capsys, fake_hidraw, tmp_path, shared):
    world = fake_hidraw(*xppen_deco01v2())
    out_file = tmp_path / "rec.hid"
    rc, out, err = run(capsys, "tablet", "record", "--out", str(out_file), "--count", "300", "--json")
    assert rc == 0, err
    assert json.loads(out) == {"out": str(out_file), "device": "XP-Pen Deco 01 V2", "vendor_id": "28bd",
                               "product_id": "0905", "reports": 300}
    rec = read_recording(out_file).devices[0]
    pen = world.interfaces[1]
    assert (rec.vendor_id, rec.product_id, rec.descriptor) == (0x28BD, 0x0905, pen.descriptor)
    assert [e.data for e in rec.events] == pen.reports[:300]
    rc, decoded, _ = run(capsys, "tablet", "decode", "--recording", str(out_file), "--json")
    rc2, original, _ = run(capsys, "tablet", "decode", "--recording",
                           str(shared / "tablets" / "recordings" / "xppen_deco01v2_pen_pressure.hid"), "--json")
    strip_t = lambda text: [{k: v for k, v in json.loads(l).items() if k != "t"} for l in text.splitlines()]  # noqa: E731
    assert rc == rc2 == 0 and strip_t(decoded) == strip_t(original)[:300]


def test_real_hidapi_record_with_no_tablet_exits_1(tmp_path):
    """The real hidapi on this machine (no tablet attached): a clear line, exit 1."""
    proc = subprocess.run([sys.executable, "-m", "sketchmo.app.cli", "tablet", "record", "--out",
                           str(tmp_path / "r.hid")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 1 and proc.stdout == ""
    assert len(proc.stderr.strip().splitlines()) == 1 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("sketchmo: ")
