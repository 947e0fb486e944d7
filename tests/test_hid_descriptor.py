"""HID report-descriptor parser: the real descriptors in ../shared/tablets, checked against
the field tables their files carry, plus hand-built descriptors for each spec feature, plus
fuzzing (only DescriptorError may escape)."""
from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sketchmo.app.tablet.errors import DescriptorError
from sketchmo.app.tablet.items import iter_items
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.usages import length_in_mm, unit_name, usage_name
from sketchmo.app.tablet.recording import read_recording


def _descriptor_files(shared: Path) -> list[Path]:
    files = sorted((shared / "tablets" / "descriptors").glob("*.rdesc.txt"))
    files += sorted((shared / "tablets" / "recordings").glob("*.hid"))
    return files


def _all_descriptors(shared: Path) -> list[tuple[str, bytes]]:
    out = []
    for f in _descriptor_files(shared):
        for i, dev in enumerate(read_recording(f).devices):
            if dev.descriptor is not None:
                out.append((f"{f.name}#{i}", dev.descriptor))
    return out


def test_every_shared_descriptor_parses(shared):
    descs = _all_descriptors(shared)
    # 7 descriptor files with 19 R: lines, 14 recordings with one each.
    assert len(descs) == 33
    for name, raw in descs:
        d = parse_descriptor(raw)
        assert d.warnings == [], name
        assert d.reports, name
        # Every byte belongs to exactly one item.
        assert sum(1 + it.size if it.kind != "long" else 3 + it.size for it in d.items) == len(raw)


# --- against the walker tables in the .rdesc.txt comments ------------------------------------

_ROW = re.compile(
    r"^#\s+In\s+RID 0x([0-9A-F]{2})\s+byte\s+(\d+) bit (\d)\s+(\d+) bits\s+(.+?)\s+logical "
    r"(-?\d+)\.\.(-?\d+)\s+(.+?)\s+\(app ([0-9A-F]{4}):([0-9A-F]{4})\)$")
_LENGTHS = re.compile(r"^#\s+input report lengths \(bytes incl\. report ID\): (.*)$")


def _walker_tables(path: Path) -> list[tuple[bytes, list[tuple], dict[int, int]]]:
    """(descriptor bytes, rows, report lengths) for each R: line of a .rdesc.txt file."""
    tables: list[tuple[bytes, list[tuple], dict[int, int]]] = []
    for line in path.read_text().splitlines():
        if line.startswith("R:"):
            tokens = line.split()[2:]
            tables.append((bytes(int(t, 16) for t in tokens), [], {}))
            continue
        if not tables:
            continue
        m = _ROW.match(line)
        if m:
            rid, byte, bit, bits, _name, lo, hi, flags, app_page, app_id = m.groups()
            n = 1
            c = re.search(r"\(x(\d+) consecutive\)", flags)
            if c:  # the walker folds runs of identical values into one row
                n = int(c.group(1))
            kind = "const" if "const" in flags else "array" if "array" in flags else "var"
            for k in range(n):
                off = int(byte) * 8 + int(bit) + k * int(bits)
                tables[-1][1].append((int(rid, 16), off, int(bits), int(lo), int(hi), kind,
                                      "rel" in flags, "null" in flags,
                                      int(app_page, 16) << 16 | int(app_id, 16)))
        m = _LENGTHS.match(line)
        if m:
            for part in m.group(1).split(","):
                rid, n = part.strip().split(":")
                tables[-1][2][int(rid, 16)] = int(n)
    return tables


def _our_rows(raw: bytes) -> list[tuple]:
    rows = []
    for f in parse_descriptor(raw).fields:
        if f.kind != "input" or f.bit_length == 0:
            continue
        app = f.application.usage if f.application else 0
        common = (f.logical_min, f.logical_max)
        if f.is_constant:
            rows.append((f.report_id, f.bit_offset, f.bit_length, *common, "const", f.is_relative,
                         f.has_null_state, app))
        elif f.is_array:
            rows.append((f.report_id, f.bit_offset, f.bit_length, *common, "array", f.is_relative,
                         f.has_null_state, app))
        else:
            for i in range(f.count):
                rows.append((f.report_id, f.value_bit_offset(i), f.bit_size, *common, "var",
                             f.is_relative, f.has_null_state, app))
    return rows


def test_fields_match_the_walker_tables_in_the_shared_files(shared):
    checked_rows = 0
    checked_tables = 0
    for path in sorted((shared / "tablets" / "descriptors").glob("*.rdesc.txt")):
        for raw, rows, lengths in _walker_tables(path):
            if not rows:
                continue
            ours = _our_rows(raw)
            # The walker merges adjacent constant runs; compare constant bits per report.
            ours_var = Counter(r for r in ours if r[5] != "const")
            theirs_var = Counter(r for r in rows if r[5] != "const")
            assert ours_var == theirs_var, path.name
            pad = lambda rs: Counter(r[0] for r in rs if r[5] == "const" for _ in range(r[2]))  # noqa: E731
            assert pad(ours) == pad(rows), path.name
            d = parse_descriptor(raw)
            assert {r.report_id: r.byte_length for r in d.input_reports()} == lengths, path.name
            checked_rows += len(rows)
            checked_tables += 1
    assert checked_tables == 18  # the PTH-660 v1.50 copy carries no table
    assert checked_rows > 300


def test_huion_hs610_pen_interface_fields(shared):
    rec = read_recording(shared / "tablets" / "descriptors" / "huion_hs610_256c_006d.rdesc.txt")
    d = parse_descriptor(rec.devices[1].descriptor)
    rep = d.report("input", 0x0A)
    assert rep.byte_length == 10
    x = next(f for f in rep.fields if f.usage_at(0) == 0x00010030)
    assert (x.bit_offset, x.bit_size, x.count, x.logical_max) == (16, 16, 2, 32767)
    assert x.usage_at(1) == 0x00010031
    assert x.unit == 0x33 and x.unit_exponent == -3  # 55 0d: the bogus "inch cubed"
    assert (x.physical_min, x.physical_max) == (0, 2048)
    tilt = next(f for f in rep.fields if f.usage_at(0) == 0x000D003D)
    assert (tilt.logical_min, tilt.logical_max, tilt.is_signed) == (-127, 127, True)
    # Six switch bits with four usages: the last usage (Invert) repeats (HID 1.11 §6.2.2.8).
    switches = rep.fields[0]
    assert [switches.usage_at(i) & 0xFF for i in range(6)] == [0x42, 0x44, 0x45, 0x3C, 0x3C, 0x3C]
    assert rep.fields[0].collection.usage == 0x000D0020  # Stylus, inside the Pen application
    assert rep.fields[0].application.usage == 0x000D0002


def test_hs610_generated_descriptor_zero_length_items_and_signed_exponent(shared):
    rec = read_recording(shared / "tablets" / "descriptors" / "huion_hs610_256c_006d.rdesc.txt")
    raw = rec.devices[2].descriptor
    items = list(iter_items(raw))
    assert any(it.offset == 10 and it.kind == "main" and it.tag == 0xA and it.size == 0 for it in items)
    d = parse_descriptor(raw)
    rep = d.report("input", 0x08)
    x = next(f for f in rep.fields if f.usage_at(0) == 0x00010030)
    assert (x.bit_offset, x.bit_size, x.logical_max) == (16, 24, 50800)
    assert x.unit == 0x13 and x.unit_exponent == -3  # 55 fd: signed-byte exponent
    assert length_in_mm(x.physical_max, x.unit, x.unit_exponent) == pytest.approx(254.0)
    # After Pop the usage page is Digitizer again: 09 30 = Tip Pressure, 16 bits at byte 8.
    p = next(f for f in rep.fields if f.usage_at(0) == 0x000D0030)
    assert (p.bit_offset, p.bit_size, p.logical_max) == (64, 16, 8191)
    tilt = next(f for f in rep.fields if f.usage_at(0) == 0x000D003D)
    assert (tilt.logical_min, tilt.logical_max) == (-60, 60)
    assert (tilt.physical_min, tilt.physical_max) == (-60, 60)  # 35 c4 45 3c, unit deg (0x14)
    assert unit_name(tilt.unit, tilt.unit_exponent) == "deg"
    assert x.collection.kind_name == "physical"  # A0 = Collection with no data


def test_wacom_vendor_page_extended_usages(shared):
    rec = read_recording(shared / "tablets" / "descriptors" / "wacom_ctl4100_intuos_s_056a_0374.rdesc.txt")
    d = parse_descriptor(rec.devices[0].descriptor)
    rep = d.report("input", 0x10)
    usages = {f.usage_at(i): f for f in rep.fields if f.is_variable and not f.is_constant
              for i in range(f.count)}
    assert 0xFF0D0130 in usages and 0xFF0D0131 in usages  # X/Y on the vendor page
    x = usages[0xFF0D0130]
    assert (x.bit_offset, x.bit_size, x.logical_max) == (16, 24, 15200)
    assert length_in_mm(x.physical_max, x.unit, x.unit_exponent) == pytest.approx(152.0)
    assert usage_name(0xFF0D0042) == "Wacom Tip Switch"
    assert usage_name(0xFF0D0130) == "Wacom X"
    serial = next(f for f in rep.fields if f.bit_offset == 17 * 8)
    assert (serial.logical_min, serial.logical_max) == (-2**31, 2**31 - 1)


# --- hand-built descriptors, one spec feature each ---------------------------------------------

def test_long_item_is_skipped_and_bytes_are_consumed():
    raw = bytes([0xFE, 0x02, 0x10, 0xAA, 0xBB, 0x05, 0x0D, 0x09, 0x02, 0xA1, 0x01, 0x75, 0x08,
                 0x95, 0x01, 0x85, 0x01, 0x81, 0x02, 0xC0])
    d = parse_descriptor(raw)
    assert d.items[0].kind == "long" and d.items[0].data == b"\xaa\xbb" and d.items[0].tag == 0x10
    assert d.report("input", 1).byte_length == 2
    assert "long item" in d.warnings[0]


def test_push_pop_restores_globals():
    raw = bytes([0x05, 0x0D, 0x09, 0x02, 0xA1, 0x01, 0x85, 0x03,
                 0x15, 0x00, 0x25, 0x01, 0x75, 0x01, 0x95, 0x01,
                 0xA4,                          # Push
                 0x05, 0x01, 0x26, 0xFF, 0x0F, 0x75, 0x10, 0x09, 0x30, 0x81, 0x02,
                 0xB4,                          # Pop: page 0x0D, 1-bit, max 1 again
                 0x09, 0x42, 0x81, 0x02, 0x75, 0x07, 0x81, 0x03, 0xC0])
    d = parse_descriptor(raw)
    x, tip, pad = d.report("input", 3).fields
    assert (x.usage_at(0), x.bit_size, x.logical_max, x.bit_offset) == (0x010030, 16, 4095, 8)
    assert (tip.usage_at(0), tip.bit_size, tip.logical_max, tip.bit_offset) == (0x0D0042, 1, 1, 24)
    assert pad.is_constant and pad.bit_length == 7
    assert d.report("input", 3).byte_length == 4


def test_pop_without_push_and_unbalanced_collections_are_errors():
    with pytest.raises(DescriptorError, match="Pop without Push"):
        parse_descriptor(bytes([0xB4]))
    with pytest.raises(DescriptorError, match="End Collection without Collection"):
        parse_descriptor(bytes([0xC0]))
    d = parse_descriptor(bytes([0xA1, 0x01]))
    assert "not closed" in d.warnings[0]


def test_truncated_item_and_invalid_report_id():
    with pytest.raises(DescriptorError, match="byte 2: item 0x26 needs 2 data bytes, 1 left"):
        parse_descriptor(bytes([0x05, 0x01, 0x26, 0xFF]))
    with pytest.raises(DescriptorError, match="report ID 0"):
        parse_descriptor(bytes([0x85, 0x00]))
    with pytest.raises(DescriptorError, match="report size"):
        parse_descriptor(bytes([0x76, 0x01, 0x01]))  # 257 bits


def test_extended_usage_overrides_the_usage_page():
    # Usage Page GD, then a 4-byte usage on the Digitizer page: Tip Pressure.
    raw = bytes([0x05, 0x01, 0x0B, 0x30, 0x00, 0x0D, 0x00, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02])
    f = parse_descriptor(raw).fields[0]
    assert f.usage_at(0) == 0x000D0030
    assert not parse_descriptor(raw).uses_report_ids and f.bit_offset == 0


def test_usage_page_after_usages_applies_to_them():
    # Usage X (page 0), then Usage Page GD, then Input: the kernel gives X page GD.
    raw = bytes([0x09, 0x30, 0x05, 0x01, 0x75, 0x08, 0x95, 0x01, 0x81, 0x02])
    assert parse_descriptor(raw).fields[0].usage_at(0) == 0x00010030


def test_usage_ranges_arrays_and_unsigned_logical_max():
    # Keyboard-style array: usage min 0, max 0xFF, logical 0..255 written as 26 ff 00.
    raw = bytes([0x05, 0x07, 0x19, 0x00, 0x29, 0xFF, 0x15, 0x00, 0x25, 0xFF,
                 0x75, 0x08, 0x95, 0x06, 0x81, 0x00])
    f = parse_descriptor(raw).fields[0]
    assert f.is_array and f.usage_ranges == ((0x00070000, 0x000700FF),)
    assert f.logical_max == 255  # 25 ff read unsigned because the minimum is not negative
    assert f.usage_count == 256
    # Buttons 1..3 as a variable field.
    raw = bytes([0x05, 0x09, 0x19, 0x01, 0x29, 0x03, 0x25, 0x01, 0x75, 0x01, 0x95, 0x03, 0x81, 0x02])
    f = parse_descriptor(raw).fields[0]
    assert [f.usage_at(i) for i in range(3)] == [0x00090001, 0x00090002, 0x00090003]
    # Negative minimum: the maximum is signed too (15 81 25 7f = -127..127).
    raw = bytes([0x15, 0x81, 0x25, 0x7F, 0x75, 0x08, 0x95, 0x01, 0x81, 0x06])
    f = parse_descriptor(raw).fields[0]
    assert (f.logical_min, f.logical_max, f.is_relative) == (-127, 127, True)


def test_delimiter_keeps_the_first_alternative_usage():
    raw = bytes([0x05, 0x01, 0xA9, 0x01, 0x09, 0x30, 0x09, 0x31, 0xA9, 0x00, 0x09, 0x38,
                 0x75, 0x08, 0x95, 0x02, 0x81, 0x02])
    f = parse_descriptor(raw).fields[0]
    assert [f.usage_at(0), f.usage_at(1)] == [0x00010030, 0x00010038]


def test_local_state_is_cleared_after_each_main_item():
    raw = bytes([0x05, 0x0D, 0x09, 0x42, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02, 0x81, 0x02])
    first, second = parse_descriptor(raw).fields
    assert first.usage_at(0) == 0x000D0042 and second.usage_ranges == ()
    assert (first.bit_offset, second.bit_offset) == (0, 1)


def test_unit_exponent_nibble_and_physical_defaults():
    # 55 0e = -2 (nibble), physical 0/0 -> equal to logical.
    raw = bytes([0x55, 0x0E, 0x65, 0x11, 0x26, 0xE8, 0x03, 0x75, 0x10, 0x95, 0x01, 0x81, 0x02])
    f = parse_descriptor(raw).fields[0]
    assert f.unit_exponent == -2 and (f.physical_min, f.physical_max) == (0, 1000)
    assert length_in_mm(f.physical_max, f.unit, f.unit_exponent) == pytest.approx(100.0)
    assert unit_name(0x11, -2) == "cm*1e-2"


def test_a_garbage_unit_exponent_leaves_the_size_unknown(shared):
    """A 4-byte unit exponent (0x300A0002, as the fuzz test wrote one into a descriptor)
    made 10 ** exponent overflow and the decoder's construction raise: the size is now
    unknown and the tablet still decodes."""
    from sketchmo.app.tablet.quirks import load_quirks, make_decoder

    raw = bytes([0x57, 0x02, 0x00, 0x0A, 0x30, 0x65, 0x11, 0x26, 0xE8, 0x03, 0x75, 0x10,
                 0x95, 0x01, 0x81, 0x02])
    f = parse_descriptor(raw).fields[0]
    assert f.unit_exponent == 0x300A0002 and f.unit == 0x11
    assert length_in_mm(f.physical_max, f.unit, f.unit_exponent) is None
    recording = read_recording(shared / "tablets" / "recordings" / "xppen_deco01v2_pen_coords.hid")
    dev = recording.devices[0]
    quirks = load_quirks().for_device(dev.vendor_id, dev.product_id)
    assert make_decoder(dev.descriptor, quirks).area_mm == pytest.approx((254.0, 158.75))
    assert dev.descriptor.count(bytes([0x55, 0x0D])) == 1  # its one unit exponent, -3
    broken = dev.descriptor.replace(bytes([0x55, 0x0D]), bytes([0x57, 0x02, 0x00, 0x0A, 0x30]))
    dec = make_decoder(broken, quirks)
    assert dec.area_mm is None
    samples = [dec.decode(ev.data, ev.t) for ev in dev.events]
    assert sum(s is not None for s in samples) > 100


def test_nested_collections_record_their_path():
    raw = bytes([0x05, 0x0D, 0x09, 0x02, 0xA1, 0x01, 0x09, 0x20, 0xA1, 0x00, 0x09, 0x42,
                 0xA1, 0x02, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02, 0xC0, 0xC0, 0xC0])
    d = parse_descriptor(raw)
    f = d.fields[0]
    assert [c.kind_name for c in f.collection.path()] == ["application", "physical", "logical"]
    assert f.collection.usage == 0x000D0042  # a collection takes the first pending usage
    assert f.application.usage == 0x000D0002
    assert len(d.top_level_collections) == 1


# --- fuzzing ------------------------------------------------------------------------------------

def _check_parse(raw: bytes) -> None:
    try:
        d = parse_descriptor(raw)
    except DescriptorError as exc:
        assert "\n" not in str(exc)
        return
    for r in d.reports.values():
        assert r.byte_length <= 16384 + 1


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.binary(max_size=300))
def test_fuzz_random_bytes_only_raise_descriptor_error(raw):
    _check_parse(raw)


@pytest.fixture(scope="module")
def real_descriptors(shared) -> list[bytes]:
    return [raw for _, raw in _all_descriptors(shared)]


@pytest.mark.slow
@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fuzz_mutated_real_descriptors(real_descriptors, data):
    raw = bytearray(data.draw(st.sampled_from(real_descriptors)))
    for _ in range(data.draw(st.integers(1, 8))):
        op = data.draw(st.sampled_from(["flip", "set", "cut", "insert", "dup"]))
        pos = data.draw(st.integers(0, max(0, len(raw) - 1)))
        if op == "flip" and raw:
            raw[pos] ^= 1 << data.draw(st.integers(0, 7))
        elif op == "set" and raw:
            raw[pos] = data.draw(st.integers(0, 255))
        elif op == "cut":
            del raw[pos:pos + data.draw(st.integers(1, 8))]
        elif op == "insert":
            raw[pos:pos] = data.draw(st.binary(min_size=1, max_size=6))
        elif op == "dup" and raw:
            raw[pos:pos] = raw[pos:pos + data.draw(st.integers(1, 20))]
    _check_parse(bytes(raw))
