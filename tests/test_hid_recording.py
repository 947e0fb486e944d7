"""hid-recorder files: reading the shared recordings and descriptor files, writing, errors."""
from __future__ import annotations

import io

import pytest

from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.errors import RecordingError
from sketchmo.app.tablet.recording import (
    format_event_line, parse_recording, read_recording, write_recording,
)

# Reports per recording, counted from the E: lines (grep -c '^E:').
EXPECTED_EVENTS = {
    "huion_hs610_default_pen_buttons.hid": 1200,
    "huion_hs610_default_pen_coords.hid": 2953,
    "huion_hs610_default_pen_pressure.hid": 1327,
    "huion_hs610_default_pen_tilt.hid": 5058,
    "huion_hs610_enabled_frame_buttons.hid": 26,
    "huion_hs610_enabled_frame_dials.hid": 88,
    "huion_hs610_enabled_pen_buttons.hid": 1284,
    "huion_hs610_enabled_pen_coords.hid": 2597,
    "huion_hs610_enabled_pen_pressure.hid": 1026,
    "wacom_penstation2_056a_0061.hid": 874,
    "xppen_deco01v2_frame_buttons.hid": 16,
    "xppen_deco01v2_pen_buttons.hid": 968,
    "xppen_deco01v2_pen_coords.hid": 4697,
    "xppen_deco01v2_pen_pressure.hid": 2713,
}


def test_every_shared_recording_reads(shared):
    files = sorted((shared / "tablets" / "recordings").glob("*.hid"))
    assert {f.name for f in files} == set(EXPECTED_EVENTS)
    for f in files:
        rec = read_recording(f)
        assert len(rec.devices) == 1, f.name
        dev = rec.devices[0]
        assert len(dev.events) == EXPECTED_EVENTS[f.name]
        assert dev.descriptor is not None and dev.bus == 3
        assert (dev.vendor_id, dev.product_id) in {(0x256C, 0x006D), (0x28BD, 0x0905), (0x056A, 0x0061)}
        times = [e.t for e in dev.events]
        assert times == sorted(times) and times[0] == 0.0


def test_report_lengths_match_the_descriptor(shared):
    """README: every E: length equals its report's declared length, but for one junk report."""
    odd = []
    for f in sorted((shared / "tablets" / "recordings").glob("*.hid")):
        dev = read_recording(f).devices[0]
        lengths = {r.report_id: r.byte_length for r in parse_descriptor(dev.descriptor).input_reports()}
        odd += [(f.name, e.data.hex(" ")) for e in dev.events if lengths.get(e.data[0]) != len(e.data)]
    assert odd == [("huion_hs610_enabled_pen_coords.hid", "78 cc 00 08 78 cc 00 08 78 cc 00 08")]


def test_penstation2_header_and_time_text(shared):
    rec = read_recording(shared / "tablets" / "recordings" / "wacom_penstation2_056a_0061.hid")
    dev = rec.devices[0]
    assert dev.name == "WACOM FT-0203-UV1.4-2"
    assert dev.phys == "usb-0000:00:1d.0-1.8/input0"
    assert len(dev.descriptor) == 110
    e = dev.events[0]
    assert (e.t_text, e.data) == ("0.000000", bytes.fromhex("63 00 00 00 00 00 00 00"))
    assert any(c.startswith("# source:") for c in rec.comments)


def test_descriptor_files_give_one_entry_per_interface(shared):
    rec = read_recording(shared / "tablets" / "descriptors" / "xppen_deco01v2_28bd_0905.rdesc.txt")
    assert [len(d.descriptor) for d in rec.devices] == [177, 107, 36, 29, 177, 237, 36, 173]
    assert rec.devices[1].label.startswith("capture A, interface 1")
    assert all(not d.events for d in rec.devices)


def test_write_then_read_round_trips(tmp_path):
    descriptor = bytes.fromhex("05 0d 09 02 a1 01 85 07 c0")
    events = [(0.0, bytes.fromhex("07 a0 b4 31")), (1.069981, bytes.fromhex("07 a1 ff 7f"))]
    path = tmp_path / "r.hid"
    with open(path, "w") as fh:
        write_recording(fh, name="Test Pen", vendor_id=0x28BD, product_id=0x0905,
                        descriptor=descriptor, events=events, comments=["made by a test"])
        fh.write(format_event_line(2.5, b"\x07\x00") + "\n")
    rec = read_recording(path)
    dev = rec.devices[0]
    assert (dev.name, dev.vendor_id, dev.product_id, dev.descriptor) == ("Test Pen", 0x28BD, 0x0905, descriptor)
    assert [(e.t, e.data) for e in dev.events] == [*events, (2.5, b"\x07\x00")]
    assert [e.t_text for e in dev.events] == ["0.000000", "1.069981", "2.500000"]
    assert rec.comments == ["# made by a test"]


@pytest.mark.parametrize("text, message", [
    ("R: 3 05 0d\n", "<text>:1: R: line says 3 bytes but has 2"),
    ("R: 2 05 0g\n", "<text>:1: '0g' is not a hex byte"),
    ("R: 1 05\nE: 1.0 2 07\n", "<text>:2: E: line says 2 bytes but has 1"),
    ("R: 1 05\nE: soon 1 07\n", "<text>:2: E: line needs '<sec.usec> <length> <hex bytes>'"),
    ("I: 3 zz 1\n", "<text>:1: I: line has non-hex values"),
    ("hello\n", "<text>:1: not a hid-recorder line ('hello')"),
])
def test_malformed_lines_name_the_line(text, message):
    with pytest.raises(RecordingError) as info:
        parse_recording(text)
    assert str(info.value) == message


def test_unreadable_and_binary_files(tmp_path):
    with pytest.raises(RecordingError, match="cannot read"):
        read_recording(tmp_path / "missing.hid")
    binary = tmp_path / "b.hid"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(RecordingError, match="not a text file"):
        read_recording(binary)


def test_multi_device_recording_with_d_lines():
    text = io.StringIO()
    text.write("D: 0\nR: 1 05\nN: first\nI: 3 1 2\nD: 1\nR: 1 06\nN: second\nI: 3 3 4\n")
    text.write("D: 0\nE: 0.1 1 aa\nD: 1\nE: 0.2 1 bb\n")
    rec = parse_recording(text.getvalue())
    assert [d.name for d in rec.devices] == ["first", "second"]
    assert [[e.data for e in d.events] for d in rec.devices] == [[b"\xaa"], [b"\xbb"]]
    assert [e.data for e in rec.events] == [b"\xaa", b"\xbb"]
