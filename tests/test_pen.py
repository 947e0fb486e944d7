"""Pen layer on real tablet data: layouts vs devices.json, samples.tsv values, every recorded
report, skips, quirks, canvas mapping, strokes from a recorded session, fuzzing."""
from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sketchmo.app.tablet.decoders import DescriptorPenDecoder, HuionFullModeDecoder
from sketchmo.app.tablet.errors import DescriptorError, NoPenReport, PenError, QuirksError
from sketchmo.app.tablet.layout import find_pen_layouts
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.quirks import load_quirks, make_decoder, parse_huion_parameter_block
from sketchmo.app.tablet.recording import read_recording
from sketchmo.app.tablet.samples import PenSample
from sketchmo.app.tablet.strokes import (
    CanvasMapping, StrokeBuilder, pressure_curve, samples_to_strokes,
)

QUIRKS = load_quirks()


def _tablets(shared: Path) -> Path:
    return shared / "tablets"


def _decoder_for(path: Path):
    dev = read_recording(path).device_with_events()
    return dev, make_decoder(dev.descriptor, QUIRKS.for_device(dev.vendor_id, dev.product_id))


# --- layouts vs devices.json ------------------------------------------------------------------

_ROLE_OF_BIT_NAME = [
    ("secondary tip", "secondary_tip"), ("secondary barrel", "barrel2"), ("tip", "tip"),
    ("barrel", "barrel"), ("eraser", "eraser"), ("invert", "invert"), ("in range", "in_range"),
]


def _role_of(name: str) -> str | None:
    name = name.lower()
    for prefix, role in _ROLE_OF_BIT_NAME:
        if name.startswith(prefix):
            return role
    return None  # "const, set by firmware", "Wacom Sense", …


def _devices(shared: Path) -> list[dict]:
    return json.loads((_tablets(shared) / "devices.json").read_text())["devices"]


def _pen_spec(dev: dict, devices: list[dict]) -> dict:
    spec = dev.get("pen_report") or dev.get("default_mode_pen_report")
    if "same_layout_as" in spec:  # "Huion HS610 default mode"
        base = next(d for d in devices if spec["same_layout_as"].startswith(d["name"]))
        spec = {**_pen_spec(base, devices), **spec}
    return spec


def _layout_for(path: Path, report_id: int):
    for dev in read_recording(path).devices:
        for layout in find_pen_layouts(parse_descriptor(dev.descriptor)):
            if layout.report_id == report_id:
                return layout
    return None


def _device_names() -> list[str]:
    # Parametrised by what devices.json lists today (the shared data may gain or lose
    # models); the test itself reads the file again through the fixture.
    from conftest import SHARED
    try:
        return [d["name"] for d in _devices(SHARED)]
    except (OSError, ValueError, KeyError):
        return ["devices.json unreadable"]


def test_devices_json_lists_tablets(shared):
    devices = _devices(shared)
    assert len(devices) >= 5
    assert len({(d["vid"], d["pid"]) for d in devices}) == len(devices)


@pytest.mark.parametrize("name", _device_names())
def test_pen_layout_matches_devices_json(shared, name):
    devices = _devices(shared)
    dev = next(d for d in devices if d["name"] == name)
    spec = _pen_spec(dev, devices)
    rid = int(spec["id"], 16)
    vid, pid = int(dev["vid"], 16), int(dev["pid"], 16)
    quirks = QUIRKS.for_device(vid, pid)
    if quirks.decoder:  # legacy fixed layout: the descriptor cannot say; the quirks must match
        dec = make_decoder(read_recording(_tablets(shared) / dev["recordings"][0]).devices[0].descriptor, quirks)
        assert dec.name == "wacom_graphire" and dec.report_id == rid
        for key, attr in (("x", "x_max"), ("y", "y_max"), ("pressure", "pressure_max")):
            assert getattr(dec, attr) == int(re.search(r"max (\d+)", spec[key]).group(1))
        return
    path = _tablets(shared) / dev["descriptor_file"]
    if not path.exists():
        pytest.skip(f"devices.json names {dev['descriptor_file']}, which is not in the shared data")
    layout = _layout_for(path, rid)
    assert layout is not None, f"no pen report 0x{rid:02x} found in {path.name}"
    assert layout.report_length == spec["length"]
    assert quirks.name, "every device of devices.json has a quirks entry"
    for bit, name in spec.get("byte1_bits", {}).items():
        role = _role_of(name)
        bits = [int(b) for b in bit.split("-")]
        if role is None:
            # Constant or unused bits must not be read as any pen switch.
            for b in bits:
                assert all(v.bit_offset != 8 + b for vs in layout.switches.values() for v in vs)
            continue
        assert 8 + bits[0] in [v.bit_offset for v in layout.switches[role]], (name, bit)
    for role in ("x", "y", "pressure"):
        if role not in spec:
            continue
        m = re.search(r"bytes (\d+)-(\d+)", spec[role])
        first, last = int(m.group(1)), int(m.group(2))
        v = layout.values[role]
        assert (v.bit_offset, v.bit_size) == (first * 8, (last - first + 1) * 8), role
        mx = re.search(r"max (\d+)", spec[role])
        if mx:
            assert v.logical_max == int(mx.group(1)), role
    if "pressure_max" in spec:
        assert layout.pressure_max == spec["pressure_max"]
    if "tilt" in spec:
        m = re.search(r"bytes? (\d+)\s*[,/]\s*(\d+) int8(?: (-?\d+)\.\.(-?\d+))?", spec["tilt"])
        tx, ty = layout.values["tilt_x"], layout.values["tilt_y"]
        assert (tx.bit_offset, ty.bit_offset, tx.bit_size, tx.signed) == (int(m.group(1)) * 8, int(m.group(2)) * 8, 8, True)
        if m.group(3):
            assert (tx.logical_min, tx.logical_max) == (int(m.group(3)), int(m.group(4)))


def test_huion_full_mode_maxima_match_devices_json(shared):
    hs610 = next(d for d in _devices(shared) if d["name"] == "Huion HS610")
    full = hs610["full_mode_report"]
    _, dec = _decoder_for(_tablets(shared) / "recordings" / "huion_hs610_enabled_pen_coords.hid")
    assert isinstance(dec, HuionFullModeDecoder)
    assert (dec.report_id, dec.REPORT_LENGTH) == (int(full["id"], 16), full["length"])
    assert (dec.x_max, dec.y_max, dec.pressure_max) == (50800, 31750, 8191)


def test_wacom_vendor_page_pen_is_found(shared):
    layout = _layout_for(_tablets(shared) / "descriptors" / "wacom_pth660_intuos_pro_m_056a_0357.rdesc.txt", 0x10)
    assert layout.application == 0xFF0D0001
    assert (layout.x_max, layout.y_max, layout.pressure_max) == (44800, 29600, 8191)
    assert layout.physical_size_mm() is not None
    # 27-byte report: decode a synthetic one built by the layout's own offsets.
    report = bytearray(27)
    report[0], report[1] = 0x10, 0b0010_0001  # tip + in range
    report[2:5] = (22400).to_bytes(3, "little")
    report[5:8] = (29600).to_bytes(3, "little")
    report[8:10] = (4096).to_bytes(2, "little")
    dec = DescriptorPenDecoder(parse_descriptor(read_recording(
        _tablets(shared) / "descriptors" / "wacom_pth660_intuos_pro_m_056a_0357.rdesc.txt").devices[0].descriptor))
    s = dec.decode(bytes(report), 1.0)
    assert (s.tip, s.in_range, s.x, s.y) == (True, True, 0.5, 1.0)
    assert s.pressure == pytest.approx(4096 / 8191)


# --- samples.tsv ----------------------------------------------------------------------------------

def _samples(shared: Path) -> list[dict]:
    lines = [l for l in (_tablets(shared) / "samples.tsv").read_text().splitlines() if not l.startswith("#")]
    return list(csv.DictReader(lines, delimiter="\t"))


def test_samples_tsv_decode_to_the_listed_values(shared):
    rows = _samples(shared)
    assert len(rows) == 48  # the file holds 48 rows (its README says 58)
    decoders: dict[str, tuple] = {}
    for row in rows:
        path = _tablets(shared) / "recordings" / row["file"]
        if row["file"] not in decoders:
            dev, _ = _decoder_for(path)
            decoders[row["file"]] = dev
        dev = decoders[row["file"]]
        data = bytes.fromhex(row["report_hex"])
        # The row is a real report of that file at that time.
        assert any(e.data == data and e.t_text == row["time_s"] for e in dev.events), row
        dec = make_decoder(dev.descriptor, QUIRKS.for_device(dev.vendor_id, dev.product_id))
        s = dec.decode(data, float(row["time_s"]))
        assert s is not None, row
        got = (int(s.in_range), int(s.tip), int(s.barrel), int(s.barrel2), s.x_raw, s.y_raw, s.pressure_raw)
        want = tuple(int(row[k]) for k in ("in_range", "tip", "button1", "button2", "x", "y", "pressure"))
        assert got == want, row
        assert s.eraser is False  # button 2 of these pens is a side button, not an eraser
        assert s.x == pytest.approx(s.x_raw / dec.x_max) and s.y == pytest.approx(s.y_raw / dec.y_max)
        assert s.pressure == pytest.approx(min(1.0, s.pressure_raw / dec.pressure_max))
        if row["tilt_x"]:
            flip = -1 if dec.name == "huion_v2_full" else 1  # the kernel negates full-mode tilt Y
            assert (s.tilt_x, s.tilt_y) == (int(row["tilt_x"]), flip * int(row["tilt_y"])), row


# --- every recorded report --------------------------------------------------------------------

EXPECTED_DECODES = {
    # file: (decoder, decoded, {skip reason: count})
    "huion_hs610_default_pen_buttons.hid": ("descriptor", 1200, {}),
    "huion_hs610_default_pen_coords.hid": ("descriptor", 2953, {}),
    "huion_hs610_default_pen_pressure.hid": ("descriptor", 1327, {}),
    "huion_hs610_default_pen_tilt.hid": ("descriptor", 5058, {}),
    "huion_hs610_enabled_frame_buttons.hid": ("huion_v2_full", 0, {"pad report": 26}),
    "huion_hs610_enabled_frame_dials.hid": ("huion_v2_full", 0, {"pad report": 88}),
    "huion_hs610_enabled_pen_buttons.hid": ("huion_v2_full", 1284, {}),
    "huion_hs610_enabled_pen_coords.hid": ("huion_v2_full", 2596, {"unknown report id": 1}),
    "huion_hs610_enabled_pen_pressure.hid": ("huion_v2_full", 1026, {}),
    "wacom_penstation2_056a_0061.hid": ("wacom_graphire", 757, {"not a pen report": 117}),
    "xppen_deco01v2_pen_buttons.hid": ("descriptor", 968, {}),
    "xppen_deco01v2_pen_coords.hid": ("descriptor", 4697, {}),
    "xppen_deco01v2_pen_pressure.hid": ("descriptor", 2713, {}),
}


def _notes_rule(data: bytes, in_range_bit: int) -> tuple:
    """The hand-written rule of NOTES.md for default-mode Huion 0x0A and XP-Pen 0x07."""
    return (bool(data[1] & 1), bool(data[1] & 2), bool(data[1] & 4), bool(data[1] >> in_range_bit & 1),
            int.from_bytes(data[2:4], "little"), int.from_bytes(data[4:6], "little"),
            int.from_bytes(data[6:8], "little"))


def test_every_recorded_report_decodes_or_is_skipped_with_a_reason(shared):
    total = 0
    for path in sorted((_tablets(shared) / "recordings").glob("*.hid")):
        if path.name == "xppen_deco01v2_frame_buttons.hid":
            dev = read_recording(path).devices[0]
            with pytest.raises(NoPenReport):  # the keyboard interface: no pen there
                make_decoder(dev.descriptor, QUIRKS.for_device(dev.vendor_id, dev.product_id))
            continue
        name, decoded, skipped = EXPECTED_DECODES[path.name]
        dev, dec = _decoder_for(path)
        samples = [dec.decode(e.data, e.t) for e in dev.events]
        assert dec.name == name, path.name
        assert (dec.stats.decoded, dict(dec.stats.skipped)) == (decoded, skipped), path.name
        assert dec.stats.total == len(dev.events)
        if name == "descriptor":  # the generic extractor agrees with the hand-written rules
            in_range_bit = 6 if dev.vendor_id == 0x256C else 5
            for e, s in zip(dev.events, samples):
                assert (s.tip, s.barrel, s.barrel2, s.in_range, s.x_raw, s.y_raw, s.pressure_raw) \
                    == _notes_rule(e.data, in_range_bit), e.line
        for s in samples:
            if s is not None:
                assert 0.0 <= s.x <= 1.0 and 0.0 <= s.y <= 1.0 and 0.0 <= s.pressure <= 1.0
        total += dec.stats.decoded
    assert total == 24579  # 10538 + 4906 Huion, 8378 XP-Pen, 757 Wacom


def test_junk_report_is_counted_by_id(shared):
    _, dec = _decoder_for(_tablets(shared) / "recordings" / "huion_hs610_enabled_pen_coords.hid")
    assert dec.decode(bytes.fromhex("78 cc 00 08 78 cc 00 08 78 cc 00 08")) is None
    assert dec.stats.unknown_ids == {0x78: 1}
    assert "unknown report id 0x78: 1" in dec.stats.summary()


def test_short_reports_and_unknown_ids_are_skipped_with_counts(shared):
    for path in sorted((_tablets(shared) / "recordings").glob("*pen_pressure.hid")) + [
            _tablets(shared) / "recordings" / "wacom_penstation2_056a_0061.hid"]:
        dev, dec = _decoder_for(path)
        real = next(e.data for e in dev.events if dec.decode(e.data) is not None)
        before = dec.stats.decoded
        for n in range(len(real)):
            assert dec.decode(real[:n]) is None
        assert dec.stats.skipped["short report"] == len(real) - 1
        assert dec.stats.skipped["empty report"] == 1
        assert dec.decode(bytes([0x55]) + real[1:]) is None
        assert dec.stats.unknown_ids[0x55] == 1
        assert dec.stats.decoded == before
        # A longer read (hidapi on some systems pads to the largest report) still decodes.
        assert dec.decode(real + b"\x00" * 8) is not None


# --- quirks -------------------------------------------------------------------------------------

def test_shipped_quirks(tmp_path):
    hs610 = QUIRKS.for_device(0x256C, 0x006D)
    assert hs610.name == "Huion HS610" and hs610.remap == {"eraser": "barrel2"}
    assert hs610.full_mode["string_index"] == 200 and hs610.full_mode["x_max"] == 50800
    kamvas = QUIRKS.for_device(0x256C, 0x006B)
    assert kamvas.remap == {"eraser": "eraser", "secondary_tip": "barrel2", "invert": "ignore"}
    xp = QUIRKS.for_device(0x28BD, 0x0905)
    assert xp.init_output_reports == (bytes.fromhex("02b0040000000000000000"[:20]),)
    assert xp.init_output_usage_page == 0xFF0A and xp.init_send is False
    wacom = QUIRKS.for_device(0x056A, 0x0374)
    assert wacom.init_feature_reports == (b"\x02\x02",) and wacom.init_send
    assert QUIRKS.for_device(0x056A, 0x0061).decoder == "wacom_graphire"
    unknown = QUIRKS.for_device(0x1234, 0x5678)
    assert (unknown.name, unknown.known_vendor) == ("", False)
    assert QUIRKS.for_device(0x256C, 0x9999).known_vendor  # new Huion model: vendor entry


def test_user_quirks_file_merges_over_the_shipped_table(tmp_path):
    user = tmp_path / "my.toml"
    user.write_text('[device."256c:006e"]\narea_mm = [254.0, 158.75]\nremap = { eraser = "eraser" }\n'
                    '[device."1234:0001"]\nname = "Homebrew pen"\n')
    q = load_quirks(user)
    m10k = q.for_device(0x256C, 0x006E)
    assert m10k.name == "Gaomon M10K (2018)" and m10k.area_mm == (254.0, 158.75)
    assert m10k.remap == {"eraser": "eraser"}
    assert q.for_device(0x1234, 0x0001).name == "Homebrew pen"


@pytest.mark.parametrize("text, message", [
    ('[device."256c:006d"]\ncolour = "red"\n', "unknown key 'colour'"),
    ('[device."256c:006d"]\nremap = { eraser = "rubber" }\n', "remap target 'rubber' unknown"),
    ('[device."256c"]\nname = "x"\n', 'key must be "VID:PID"'),
    ('[vendor."zz"]\nname = "x"\n', "'zz' is not a hex USB ID"),
    ('[device."056a:0062"]\ndecoder = "wacom_graphire"\n', "needs x_max, y_max and pressure_max"),
    ('[vendor."28bd".init]\noutput_reports = ["02 zz"]\n', "is not hex bytes"),
    ("[vendor\n", "not valid TOML"),
])
def test_bad_quirks_files_give_one_line(tmp_path, text, message):
    user = tmp_path / "bad.toml"
    user.write_text(text)
    with pytest.raises(QuirksError) as info:
        load_quirks(user)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_huion_parameter_block_from_the_real_probe(shared):
    probe = (_tablets(shared) / "raw" / "huion_hs610" / "probe.txt").read_text().splitlines()
    strings = {int(l.split()[1], 16): bytes.fromhex(" ".join(l.split()[2:])) for l in probe if l.startswith("S ")}
    params = parse_huion_parameter_block(strings[0xC8])
    assert (params.x_max, params.y_max, params.pressure_max, params.resolution) == (50800, 31750, 8191, 5080)
    assert params.area_mm == pytest.approx((254.0, 158.75))
    with pytest.raises(PenError, match="text"):
        parse_huion_parameter_block(strings[0xC9])  # "HUION_T194_190307": firmware name
    # What hidapi's libusb backend hands back (a str of UTF-16 code units) round-trips.
    as_str = strings[0xC8][2:-1].decode("utf-16-le")
    assert parse_huion_parameter_block(b"\x00\x03" + as_str.encode("utf-16-le")) == params
    # With the block read from the device, the full-mode decoder takes its maxima.
    dev = read_recording(_tablets(shared) / "recordings" / "huion_hs610_enabled_pen_pressure.hid").devices[0]
    vendor_wide = QUIRKS.for_device(0x256C, 0x7777)  # a Huion the table has no maxima for
    with pytest.raises(NoPenReport, match="maxima are unknown"):
        make_decoder(dev.descriptor, vendor_wide)
    dec = make_decoder(dev.descriptor, vendor_wide, full_mode=params)
    assert (dec.x_max, dec.y_max, dec.area_mm) == (50800, 31750, pytest.approx((254.0, 158.75)))


# --- canvas mapping, pressure curve, strokes ------------------------------------------------------

def test_canvas_mapping_keeps_the_aspect_ratio():
    m = CanvasMapping.keep_aspect(254.0 / 158.75, 600, 600)  # HS610 (16:10) on a square canvas
    assert m.to_canvas(0.5, 0.5) == pytest.approx((300.0, 300.0))
    assert m.du == pytest.approx(0.625) and m.dv == 1.0
    # 10 mm right and 10 mm down on the tablet are the same number of canvas pixels.
    dx = m.to_canvas(0.5 + 10 / 254.0, 0.5)[0] - 300.0
    dy = m.to_canvas(0.5, 0.5 + 10 / 158.75)[1] - 300.0
    assert dx == pytest.approx(dy) and dx == pytest.approx(600 / 158.75 * 10)
    assert m.to_canvas(0.0, 0.0) == (0.0, 0.0) and m.to_canvas(1.0, 1.0) == (600.0, 600.0)  # clamped
    tall = CanvasMapping.keep_aspect(1.0, 400, 800)  # square tablet on a tall canvas
    assert (tall.du, tall.dv) == (pytest.approx(0.5), 1.0)  # full tablet height, middle half
    assert tall.to_canvas(0.5, 0.25) == pytest.approx((200.0, 200.0))
    assert tall.to_canvas(0.75, 1.0) == pytest.approx((400.0, 800.0))
    with pytest.raises(PenError):
        CanvasMapping.keep_aspect(1.6, 0, 600)


def test_pressure_curve():
    assert pressure_curve(0.25, 1.0) == 0.25
    assert pressure_curve(0.25, 0.5) == pytest.approx(0.5)
    assert pressure_curve(1.5, 2.0) == 1.0 and pressure_curve(-1, 2.0) == 0.0
    with pytest.raises(PenError, match="pressure_gamma"):
        StrokeBuilder(CanvasMapping.keep_aspect(1, 10, 10), gamma=0)


def _raw_strokes(events, tip_bit_in_range) -> list[tuple[float, float, int]]:
    """Independent oracle from the raw bytes: (down t, up t, max raw pressure) per tip run.

    ``tip_bit_in_range(bytes)`` gives (tip, in range, raw pressure), or None for reports
    that are not pen reports (other report IDs, pad reports).
    """
    runs, start, peak = [], None, 0
    for e in events:
        bits = tip_bit_in_range(e.data)
        if bits is None:
            continue
        tip, in_range, p = bits
        if tip and in_range:
            if start is None:
                start, peak = e.t, 0
            peak = max(peak, p)
        elif start is not None:
            runs.append((start, e.t, peak))
            start = None
    return runs


@pytest.mark.parametrize("name, oracle", [
    ("huion_hs610_default_pen_pressure.hid", lambda d: (d[1] & 1, d[1] & 0x40, d[6] | d[7] << 8)),
    ("xppen_deco01v2_pen_coords.hid", lambda d: (d[1] & 1, d[1] & 0x20, d[6] | d[7] << 8)),
    ("huion_hs610_enabled_pen_pressure.hid", lambda d: None if d[0] != 8 or d[1] & 0xF0 in (0xE0, 0xF0)
     else (d[1] & 1, d[1] & 0x80, d[6] | d[7] << 8)),
    ("wacom_penstation2_056a_0061.hid", lambda d: None if d[0] != 2
     else (d[1] & 1, d[1] & 0x80, d[6] | (d[7] & 3) << 8)),
])
def test_recorded_session_becomes_strokes_with_pressure(shared, name, oracle):
    dev, dec = _decoder_for(_tablets(shared) / "recordings" / name)
    mapping = CanvasMapping.keep_aspect(dec.aspect, 600, 600)
    samples = [s for e in dev.events if (s := dec.decode(e.data, e.t)) is not None]
    strokes = samples_to_strokes(samples, mapping, gamma=1.0)
    runs = _raw_strokes(dev.events, oracle)
    assert len(runs) >= 1 and len(strokes) == len(runs)
    for stroke, (t_down, t_up, peak) in zip(strokes, runs):
        kinds = [ev["type"] for ev in stroke]
        assert kinds[0] == "down" and kinds[-1] == "up" and set(kinds[1:-1]) <= {"move"}
        assert stroke[0]["t"] == t_down and stroke[-1]["t"] == t_up
        assert max(ev["p"] for ev in stroke) == pytest.approx(min(1.0, peak / dec.pressure_max))
        assert stroke[-1]["p"] == 0.0
        for ev in stroke:
            assert 0.0 <= ev["x"] <= 600.0 and 0.0 <= ev["y"] <= 600.0
            assert set(ev) == {"type", "t", "x", "y", "p"}
    # A softer curve raises mid pressures but keeps the peak.
    soft = samples_to_strokes(samples, mapping, gamma=0.5)
    mid = next(ev for ev in strokes[0] if 0.05 < ev["p"] < 0.9)
    mid_soft = soft[0][strokes[0].index(mid)]
    assert mid_soft["p"] == pytest.approx(mid["p"] ** 0.5)


def _sample(t, tip, in_range=True, x=0.5, y=0.5, p=0.5):
    return PenSample(t, x, y, p, tip, in_range, False, False, False)


def test_leaving_range_with_the_tip_down_ends_the_stroke_at_the_last_point():
    b = StrokeBuilder(CanvasMapping.keep_aspect(1.0, 100, 100))
    assert b.feed(_sample(0.0, False)) == [] and b.hover == (50.0, 50.0)
    assert b.feed(_sample(0.1, True, x=0.1))[0]["type"] == "down"
    assert b.feed(_sample(0.2, True, x=0.2, p=0.25))[0]["type"] == "move"
    assert b.feed(_sample(0.3, True, in_range=False, x=0.9)) == [
        {"type": "up", "t": 0.2, "x": pytest.approx(20.0), "y": 50.0, "p": 0.25}]
    assert b.hover is None and not b.active
    assert b.finish() == []
    b.feed(_sample(1.0, True))
    assert b.finish() == [{"type": "up", "t": 1.0, "x": 50.0, "y": 50.0, "p": 0.5}]
    # Tip up in range: the up is that real report, pressure 0.
    b.feed(_sample(2.0, True))
    assert b.feed(_sample(2.1, False, x=0.6)) == [{"type": "up", "t": 2.1, "x": pytest.approx(60.0), "y": 50.0, "p": 0.0}]


# --- fuzzing ---------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def real_decoders_and_reports(shared):
    out = []
    for path in sorted((_tablets(shared) / "recordings").glob("*.hid")):
        dev = read_recording(path).devices[0]
        try:
            dec = make_decoder(dev.descriptor, QUIRKS.for_device(dev.vendor_id, dev.product_id))
        except NoPenReport:
            continue
        out.append((dev, dec, [e.data for e in dev.events[:200]]))
    return out


def _check_sample(s) -> None:
    if s is not None:
        assert 0.0 <= s.x <= 1.0 and 0.0 <= s.y <= 1.0 and 0.0 <= s.pressure <= 1.0


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@pytest.mark.slow
@given(data=st.data())
def test_fuzz_decoders_with_random_and_mutated_reports(real_decoders_and_reports, data):
    dev, dec, reports = data.draw(st.sampled_from(real_decoders_and_reports))
    _check_sample(dec.decode(data.draw(st.binary(max_size=40)), 0.0))
    report = bytearray(data.draw(st.sampled_from(reports)))
    for _ in range(data.draw(st.integers(1, 4))):
        if report and data.draw(st.booleans()):
            report[data.draw(st.integers(0, len(report) - 1))] = data.draw(st.integers(0, 255))
        else:
            cut = data.draw(st.integers(0, len(report)))
            report = report[:cut] + bytearray(data.draw(st.binary(max_size=4)))
    _check_sample(dec.decode(bytes(report), 0.0))


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_mutated_descriptors_then_decode(real_decoders_and_reports, data):
    dev, _, reports = data.draw(st.sampled_from(real_decoders_and_reports))
    raw = bytearray(dev.descriptor)
    for _ in range(data.draw(st.integers(1, 6))):
        raw[data.draw(st.integers(0, len(raw) - 1))] = data.draw(st.integers(0, 255))
    try:
        dec = make_decoder(bytes(raw), QUIRKS.for_device(dev.vendor_id, dev.product_id))
    except (DescriptorError, NoPenReport):
        return
    for r in reports[:50]:
        _check_sample(dec.decode(r, 0.0))
    _check_sample(dec.decode(data.draw(st.binary(max_size=64)), 0.0))
