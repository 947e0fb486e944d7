"""Differential test: our report-descriptor parser against hid-tools, the kernel HID
maintainers' Python tools (``hidtools.hid.ReportDescriptor``; GPL-2.0, a test-only
dependency from the ``test`` extra, never imported by the app).

Every descriptor in ../shared/tablets (the ``R:`` lines of descriptors/*.rdesc.txt and of
recordings/*.hid) is parsed by both; the reports (kind and ID), their lengths, and every
field's bit offset, size, count, usage (page and id) and logical range must agree, and so
must the raw values our decoders read from every recorded pen report.

Where the two differ by design (checked, not compared):

- Physical extents: when both are 0 the HID spec (1.11 §6.2.2.7) says they default to
  the logical ones; we apply that, hid-tools keeps 0..0.
- Unit Exponent written as a signed byte (``55 fd`` in hid-uclogic's generated
  descriptors): the spec's form is a 4-bit nibble, Linux reads both (-3 here); hid-tools
  reads the byte as a nibble and gets 237. We follow the kernel.
"""
from __future__ import annotations

import pytest

from sketchmo.app.tablet.errors import NoPenReport
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.quirks import load_quirks, make_decoder
from sketchmo.app.tablet.recording import read_recording

hid = pytest.importorskip(
    "hidtools.hid", reason="hid-tools is not installed (it comes with pip install -e '.[test]')")

from conftest import ROOT, SHARED  # noqa: E402  (after the skip: the module needs hid-tools)

TABLETS = SHARED / "tablets"
#: hid-tools reads a Unit Exponent item as the spec's nibble: values above this mean the
#: descriptor wrote a signed byte instead (see the module docstring).
HID_TOOLS_NIBBLE_MAX = 7


def _descriptor_ids() -> list[str]:
    files = sorted((TABLETS / "descriptors").glob("*.rdesc.txt")) + sorted((TABLETS / "recordings").glob("*.hid"))
    ids = []
    for f in files:
        devices = read_recording(f).devices
        ids += [f"{f.parent.name}/{f.name}#{i}" for i, d in enumerate(devices) if d.descriptor is not None]
    return ids or ["no shared descriptors found"]


def _descriptor(ident: str) -> bytes:
    path, index = ident.rsplit("#", 1)
    return read_recording(TABLETS / path).devices[int(index)].descriptor


def _ours(raw: bytes) -> dict[tuple[str, int], tuple[int, list]]:
    """(kind, report ID) -> (bits, rows), rows split the way hid-tools splits fields:
    one per value of a variable (or usage-carrying constant) field, one per array field,
    one per usage-less constant (padding) field."""
    out = {}
    for (kind, rid), rep in parse_descriptor(raw).reports.items():
        rows = []
        for f in rep.fields:
            limits = (f.logical_min, f.logical_max)
            if f.is_array and not f.is_constant:
                usages = tuple(u for lo, hi in f.usage_ranges for u in range(lo, hi + 1))
                rows.append((f.bit_offset, f.bit_size, f.count, usages, *limits, f))
            elif f.is_constant and not f.usage_ranges:
                rows.append((f.bit_offset, f.bit_length, 1, 0, *limits, f))
            else:
                rows += [(f.value_bit_offset(i), f.bit_size, 1, f.usage_at(i), *limits, f)
                         for i in range(f.count)]
        out[(kind, rid)] = (rep.bit_length, rows)
    return out


def _theirs(raw: bytes) -> dict[tuple[str, int], tuple[int, list]]:
    rd = hid.ReportDescriptor.from_bytes(list(raw))
    out = {}
    for kind, reports in (("input", rd.input_reports), ("output", rd.output_reports),
                          ("feature", rd.feature_reports)):
        for rid, r in reports.items():
            rows = [(f.start, f.size, f.count, tuple(f.usages) if f.usages is not None else f.usage,
                     f.logical_min, f.logical_max, f) for f in r.fields]
            out[(kind, max(rid, 0))] = (r.bitsize, rows)  # hid-tools: -1 = no report IDs
    return out


@pytest.mark.parametrize("ident", _descriptor_ids())
def test_fields_agree_with_hid_tools(shared, ident):
    raw = _descriptor(ident)
    ours, theirs = _ours(raw), _theirs(raw)
    assert sorted(ours) == sorted(theirs), "report kinds and IDs"
    for key, (bits, rows) in ours.items():
        their_bits, their_rows = theirs[key]
        assert bits == their_bits, f"{key}: report length in bits"
        assert [r[:-1] for r in rows] == [r[:-1] for r in their_rows], f"{key}: fields"
        for mine, other in ((r[-1], t[-1]) for r, t in zip(rows, their_rows)):
            if (other.physical_min, other.physical_max) != (0, 0):
                assert (mine.physical_min, mine.physical_max) == (other.physical_min, other.physical_max)
            else:  # the spec's default, which hid-tools does not apply
                assert (mine.physical_min, mine.physical_max) == (mine.logical_min, mine.logical_max)
            assert mine.unit == other.unit, f"{key} bit {mine.bit_offset}: unit"
            if -8 <= other.unit_exp <= HID_TOOLS_NIBBLE_MAX:
                assert mine.unit_exponent == other.unit_exp, f"{key} bit {mine.bit_offset}: unit exponent"
            else:  # a signed-byte exponent: hid-tools read it as a nibble (module docstring)
                assert -128 <= mine.unit_exponent < 0 and (mine.unit_exponent + 256) - 16 == other.unit_exp


def test_signed_byte_unit_exponent_is_the_one_difference(shared):
    """The HS610 generated descriptor writes ``55 fd``: -3 for us and the kernel."""
    raw = read_recording(TABLETS / "descriptors" / "huion_hs610_256c_006d.rdesc.txt").devices[2].descriptor
    x = next(f for f in parse_descriptor(raw).report("input", 0x08).fields if f.usage_at(0) == 0x00010030)
    theirs = next(f for f in hid.ReportDescriptor.from_bytes(list(raw)).input_reports[0x08].fields
                  if f.usage == 0x00010030)
    assert (x.bit_offset, x.bit_size, x.logical_max) == (theirs.start, theirs.size, theirs.logical_max)
    assert x.unit_exponent == -3 and theirs.unit_exp > HID_TOOLS_NIBBLE_MAX


_RAW_ROLES = {"x": "x_raw", "y": "y_raw", "pressure": "pressure_raw", "tilt_x": "tilt_x", "tilt_y": "tilt_y"}


@pytest.mark.slow
def test_decoded_values_equal_hid_tools_field_values(shared):
    """Every recorded report our descriptor decoder reads: x, y, pressure and tilt as
    hid-tools' ``HidField.get_values`` reads the same bits."""
    quirks = load_quirks()
    checked = 0
    for path in sorted((TABLETS / "recordings").glob("*.hid")):
        dev = read_recording(path).devices[0]
        try:
            dec = make_decoder(dev.descriptor, quirks.for_device(dev.vendor_id, dev.product_id))
        except NoPenReport:  # the keyboard interface: nothing to compare
            continue
        if dec.name != "descriptor":
            continue  # per-model decoders read what the descriptor does not describe
        reports = hid.ReportDescriptor.from_bytes(list(dev.descriptor)).input_reports
        for e in dev.events:
            s = dec.decode(e.data, e.t)
            if s is None:
                continue
            layout = next(lay for lay in dec.layouts if lay.report_id == e.data[0])
            by_start = {f.start: f for f in reports[layout.report_id].fields}
            for role, attr in _RAW_ROLES.items():
                if role in layout.values:
                    field = by_start[layout.values[role].bit_offset]
                    assert getattr(s, attr) == field.get_values(list(e.data))[0], (path.name, e.line, role)
                    checked += 1
    assert checked == 94_580  # x, y, pressure, tilt x/y of 10,538 Huion + 8,378 XP-Pen reports
