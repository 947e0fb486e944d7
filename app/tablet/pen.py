"""Pen tablets: pen-report layout, decoding, vendor quirks, canvas mapping and strokes.

The pipeline, all pure (no device access; :mod:`sketchmo.app.tablet.device` does the I/O)::

    report bytes --PenDecoder.decode--> PenSample --StrokeBuilder.feed--> stroke events

- :func:`find_pen_layouts` reads the pen report(s) out of a parsed descriptor: the
  Digitizer page 0x0D usages (Tip Switch 0x42, In Range 0x32, Tip Pressure 0x30, Barrel
  0x44, Secondary Barrel 0x5A, Eraser 0x45, Invert 0x3C, X/Y Tilt 0x3D/0x3E) with X/Y from
  Generic Desktop 0x30/0x31, inside a Digitizer (0x01) or Pen (0x02) application; Wacom's
  vendor page 0xFF0D counts as an alias of 0x0D, with X/Y at FF0D:0130/0131.
- Vendor quirks are data (``config/tablets.toml``, see :func:`load_quirks`): button
  remaps, the active area, init reports, the Huion full mode, and per-model decoders for
  devices whose descriptor does not describe their reports (old Wacoms, Huion's vendor
  full-mode report).
- :class:`CanvasMapping` maps the tablet's normalised area onto the canvas keeping the
  aspect ratio; :class:`StrokeBuilder` turns samples into the stroke events the app uses,
  ``{"type": "down"|"move"|"up", "t": s, "x": px, "y": px, "p": 0..1}`` (canvas pixels,
  origin top-left, y down).

Conventions: normalised x, y are in [0, 1] with (0, 0) the tablet's top-left (HID X grows
right, Y grows towards the user); pressure in [0, 1]; tilt in the device's raw logical
units (degrees on every tablet seen). Byte offsets count from byte 0 = report ID.
"""
from __future__ import annotations

import copy
import math
import os
import tomllib
from collections import Counter
from dataclasses import dataclass, field
from importlib import resources
from typing import Any, Iterable, Iterator, Protocol

from sketchmo.app.tablet.descriptor import (
    DescriptorError, Field, ReportDescriptor, length_in_mm, parse_descriptor, unit_name,
    usage_name,
)

__all__ = [
    "PenError", "NoPenReport", "QuirksError", "PenSample", "PenValue", "PenLayout",
    "DecodeStats", "PenDecoder", "DescriptorPenDecoder", "WacomGraphireDecoder",
    "HuionFullModeDecoder", "HuionParameters", "TabletQuirks", "QuirksTable",
    "CanvasMapping", "StrokeBuilder", "find_pen_layouts", "make_decoder", "load_quirks",
    "parse_huion_parameter_block", "pressure_curve", "samples_to_strokes", "MODEL_DECODERS",
    "is_pen_application", "decode_reports", "pen_role", "DescriptorError", "matches_full_mode",
]


class PenError(ValueError):
    """Base class of this module's errors; messages are one line for the user."""


class NoPenReport(PenError):
    """The descriptor (and the quirks table) describe no pen report."""


class QuirksError(PenError):
    """The quirks table is invalid."""


# --- usages -------------------------------------------------------------------------------

#: Descriptor usages the decoder understands, by role.
ROLE_BY_USAGE: dict[int, str] = {
    0x000D0042: "tip", 0x000D0043: "secondary_tip", 0x000D0044: "barrel",
    0x000D0046: "tablet_pick",
    0x000D005A: "barrel2", 0x000D0045: "eraser", 0x000D003C: "invert",
    0x000D0032: "in_range", 0x000D0030: "pressure", 0x000D003D: "tilt_x",
    0x000D003E: "tilt_y", 0x00010030: "x", 0x00010031: "y",
    0xFF0D0130: "x", 0xFF0D0131: "y",
}
SWITCH_ROLES = ("tip", "secondary_tip", "barrel", "barrel2", "eraser", "invert", "in_range",
                "tablet_pick")
VALUE_ROLES = ("x", "y", "pressure", "tilt_x", "tilt_y")
#: Application collections that hold a pen: Digitizer, Pen (page 0x0D and Wacom's 0xFF0D).
PEN_APPLICATIONS = frozenset({0x000D0001, 0x000D0002, 0xFF0D0001, 0xFF0D0002})
#: Where a descriptor switch ends up in a :class:`PenSample` unless a quirk says otherwise.
#: Invert (eraser end in range) and Eraser (eraser end touching) both mean "eraser";
#: hid-uclogic's generated descriptors (Huion, XP-Pen with the kernel driver bound) declare
#: the upper side button as Tablet Pick.
DEFAULT_REMAP: dict[str, str] = {
    "tip": "tip", "barrel": "barrel", "barrel2": "barrel2", "eraser": "eraser",
    "invert": "eraser", "secondary_tip": "ignore", "in_range": "in_range",
    "tablet_pick": "barrel2",
}
REMAP_TARGETS = frozenset({"tip", "barrel", "barrel2", "eraser", "in_range", "ignore"})


def pen_role(usage: int) -> str | None:
    """Role of an extended usage in a pen report, or None.

    FF0D (Wacom) usages below 0x100 mirror the Digitizer page; FF0D:0130/0131 are X/Y.
    """
    if usage >> 16 == 0xFF0D and usage & 0xFFFF < 0x100:
        usage = 0x000D0000 | (usage & 0xFFFF)
    return ROLE_BY_USAGE.get(usage)


def is_pen_application(usage_page: int, usage: int) -> bool:
    """Whether a top-level collection (as hidapi's enumerate reports it) is a pen digitizer."""
    return ((usage_page & 0xFFFF) << 16 | (usage & 0xFFFF)) in PEN_APPLICATIONS


# --- layout -------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class PenValue:
    """One value of a pen report.

    Attributes
    ----------
    role : str
        ``"x"``, ``"tip"``, … (see :data:`ROLE_BY_USAGE`).
    usage : int
        Extended usage as declared.
    bit_offset, bit_size : int
        Position in the report (bit 0 = LSB of byte 0, the report ID).
    signed : bool
    logical_min, logical_max, physical_min, physical_max : int
    unit, unit_exponent : int
    """

    role: str
    usage: int
    bit_offset: int
    bit_size: int
    signed: bool
    logical_min: int
    logical_max: int
    physical_min: int
    physical_max: int
    unit: int
    unit_exponent: int

    @classmethod
    def from_field(cls, role: str, f: Field, index: int) -> "PenValue":
        return cls(role, f.usage_at(index), f.value_bit_offset(index), f.bit_size, f.is_signed,
                   f.logical_min, f.logical_max, f.physical_min, f.physical_max, f.unit,
                   f.unit_exponent)

    @property
    def end_byte(self) -> int:
        """Bytes a report needs to hold this value."""
        return (self.bit_offset + self.bit_size + 7) // 8

    def as_dict(self) -> dict[str, Any]:
        return {
            "role": self.role, "usage": f"{self.usage >> 16:04X}:{self.usage & 0xFFFF:04X}",
            "usage_name": usage_name(self.usage), "bit_offset": self.bit_offset,
            "byte": self.bit_offset // 8, "bit": self.bit_offset % 8, "bit_size": self.bit_size,
            "signed": self.signed, "logical_min": self.logical_min,
            "logical_max": self.logical_max, "physical_min": self.physical_min,
            "physical_max": self.physical_max, "unit": unit_name(self.unit, self.unit_exponent),
        }


@dataclass(frozen=True, slots=True)
class PenLayout:
    """Where a pen report keeps its values.

    Attributes
    ----------
    report_id : int
        0 when the descriptor uses no report IDs.
    report_length : int
        Bytes of the report including the report ID byte.
    application : int
        Extended usage of the top-level collection (e.g. 0x000D0002 = Pen).
    values : dict
        role -> :class:`PenValue`, the first occurrence of each role.
    switches : dict
        switch role -> all its occurrences (some firmwares declare copies; they are ORed).
    """

    report_id: int
    report_length: int
    application: int
    values: dict[str, PenValue]
    switches: dict[str, tuple[PenValue, ...]]

    @property
    def x_max(self) -> int:
        return self.values["x"].logical_max

    @property
    def y_max(self) -> int:
        return self.values["y"].logical_max

    @property
    def pressure_max(self) -> int | None:
        p = self.values.get("pressure")
        return p.logical_max if p else None

    def physical_size_mm(self) -> tuple[float, float] | None:
        """Active area (width, height) in mm from the descriptor, or None when its units
        are not a plain length (Huion's "inch cubed", say) or the extents are empty."""
        x, y = self.values["x"], self.values["y"]
        w = length_in_mm(x.physical_max - x.physical_min, x.unit, x.unit_exponent)
        h = length_in_mm(y.physical_max - y.physical_min, y.unit, y.unit_exponent)
        if w is None or h is None or w <= 0 or h <= 0:
            return None
        return (w, h)

    def as_dict(self) -> dict[str, Any]:
        fields = sorted((v for vs in self.switches.values() for v in vs), key=lambda v: v.bit_offset)
        fields += [v for r, v in self.values.items() if r not in self.switches]
        fields.sort(key=lambda v: v.bit_offset)
        size = self.physical_size_mm()
        return {
            "report_id": self.report_id, "report_length": self.report_length,
            "application": usage_name(self.application),
            "x_max": self.x_max, "y_max": self.y_max, "pressure_max": self.pressure_max,
            "physical_size_mm": [round(size[0], 2), round(size[1], 2)] if size else None,
            "fields": [v.as_dict() for v in fields],
        }


def find_pen_layouts(descriptor: ReportDescriptor) -> list[PenLayout]:
    """The pen input reports of a descriptor.

    A report counts as a pen report when, inside a Digitizer/Pen application collection
    (page 0x0D or 0xFF0D), it has absolute variable X and Y and at least one of Tip
    Switch, In Range or Tip Pressure. Constant (padding) fields are never read: firmwares
    set "constant" bits (NOTES §1), so only declared usages count.

    Returns
    -------
    list of PenLayout
        In report-ID order; empty when there is no pen.
    """
    layouts: list[PenLayout] = []
    for report in descriptor.input_reports():
        values: dict[str, PenValue] = {}
        switches: dict[str, list[PenValue]] = {}
        application = 0
        for f in report.fields:
            app = f.application
            if app is None or app.usage not in PEN_APPLICATIONS:
                continue
            if f.is_constant or f.is_array or f.is_relative or f.bit_size == 0:
                continue
            for i in range(f.count):
                role = pen_role(f.usage_at(i))
                if role is None:
                    continue
                v = PenValue.from_field(role, f, i)
                if role in SWITCH_ROLES:
                    switches.setdefault(role, []).append(v)
                values.setdefault(role, v)
                application = application or app.usage
        if "x" in values and "y" in values and ({"tip", "in_range", "pressure"} & values.keys()):
            layouts.append(PenLayout(report.report_id, report.byte_length, application, values,
                                     {k: tuple(v) for k, v in switches.items()}))
    return layouts


# --- samples and decoders -----------------------------------------------------------------

@dataclass(slots=True)
class PenSample:
    """One decoded pen report.

    Attributes
    ----------
    t : float
        Seconds (the report's time: recording time, or monotonic clock when live).
    x, y : float
        Position in [0, 1] of the tablet's logical range, (0, 0) = top-left. Only
        meaningful when ``in_range`` (out-of-range reports carry stale or edge values).
    pressure : float
        Tip pressure in [0, 1] (linear, before the pressure curve).
    tip, in_range, barrel, barrel2, eraser : bool
        Tip touching; pen close enough to be tracked; lower/upper side button; eraser end
        in use (Eraser or Invert).
    tilt_x, tilt_y : int
        Raw tilt (degrees on all known tablets; 0 when the report has none).
    x_raw, y_raw, pressure_raw : int
        The logical values as read.
    """

    t: float
    x: float
    y: float
    pressure: float
    tip: bool
    in_range: bool
    barrel: bool
    barrel2: bool
    eraser: bool
    tilt_x: int = 0
    tilt_y: int = 0
    x_raw: int = 0
    y_raw: int = 0
    pressure_raw: int = 0

    @property
    def tilt(self) -> tuple[int, int]:
        """(tilt_x, tilt_y), raw."""
        return (self.tilt_x, self.tilt_y)

    def as_dict(self, full: bool = False) -> dict[str, Any]:
        """The CLI's JSON Lines record (``full`` adds barrel2, tilt and raw values)."""
        d: dict[str, Any] = {"t": self.t, "x": self.x, "y": self.y, "pressure": self.pressure,
                             "tip": self.tip, "in_range": self.in_range,
                             "barrel": self.barrel, "eraser": self.eraser}
        if full:
            d.update(barrel2=self.barrel2, tilt_x=self.tilt_x, tilt_y=self.tilt_y,
                     x_raw=self.x_raw, y_raw=self.y_raw, pressure_raw=self.pressure_raw)
        return d


@dataclass(slots=True)
class DecodeStats:
    """What a decoder did with the reports it was given.

    Attributes
    ----------
    decoded : int
        Reports that produced a :class:`PenSample`.
    skipped : Counter
        reason -> count, reasons being ``"unknown report id"``, ``"short report"``,
        ``"not a pen report"`` (declared, e.g. pad or mouse), ``"pad report"`` (vendor
        pad/ring), ``"other tool"`` (puck), ``"empty report"``.
    unknown_ids : Counter
        report ID -> count, for the "unknown report id" skips.
    """

    decoded: int = 0
    skipped: Counter = field(default_factory=Counter)
    unknown_ids: Counter = field(default_factory=Counter)

    @property
    def total(self) -> int:
        return self.decoded + sum(self.skipped.values())

    def skip(self, reason: str, report: bytes | None = None) -> None:
        self.skipped[reason] += 1
        if reason == "unknown report id" and report:
            self.unknown_ids[report[0]] += 1

    def summary(self) -> str:
        """One line, e.g. ``"2596 pen reports decoded; skipped 1 (unknown report id 0x78: 1)"``."""
        parts = []
        for reason, n in sorted(self.skipped.items()):
            if reason == "unknown report id":
                ids = ", ".join(f"0x{i:02x}: {c}" for i, c in sorted(self.unknown_ids.items()))
                parts.append(f"{reason} {ids}")
            else:
                parts.append(f"{reason}: {n}")
        skipped = sum(self.skipped.values())
        tail = f"; skipped {skipped} ({'; '.join(parts)})" if skipped else "; skipped 0"
        return f"{self.decoded} pen reports decoded{tail}"


class PenDecoder(Protocol):
    """What every decoder offers.

    Attributes
    ----------
    name : str
        What decodes (``"descriptor"``, ``"wacom_graphire"``, ``"huion_v2_full"``).
    x_max, y_max, pressure_max : int
        The tablet's logical maxima.
    area_mm : tuple of float or None
        Active area (width, height) in mm when known.
    stats : DecodeStats
    """

    name: str
    x_max: int
    y_max: int
    pressure_max: int
    area_mm: tuple[float, float] | None
    stats: DecodeStats

    @property
    def aspect(self) -> float:
        """Width / height of the active area (mm when known, else the logical maxima)."""

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        """Decode one report; None (and a counted reason in ``stats``) when it is not a
        usable pen report. Never raises on any bytes."""

    def describe(self) -> dict[str, Any]:
        """JSON-able summary (for ``sketchmo tablet describe``)."""


def _norm(raw: int, lo: int, hi: int) -> float:
    if hi <= lo:
        return 0.0
    v = (raw - lo) / (hi - lo)
    return 0.0 if v < 0.0 else 1.0 if v > 1.0 else v


def _aspect(area_mm: tuple[float, float] | None, x_max: int, y_max: int) -> float:
    if area_mm and area_mm[0] > 0 and area_mm[1] > 0:
        return area_mm[0] / area_mm[1]
    return x_max / y_max if x_max > 0 and y_max > 0 else 1.0


def _declared_input_ids(descriptor: ReportDescriptor | None) -> frozenset[int]:
    if descriptor is None:
        return frozenset()
    return frozenset(rid for (kind, rid) in descriptor.reports if kind == "input")


class _CompiledValue:
    """A :class:`PenValue` pre-digested for fast reading."""

    __slots__ = ("start", "end", "shift", "mask", "sign_bit", "lo", "hi")

    def __init__(self, v: PenValue) -> None:
        self.start = v.bit_offset >> 3
        self.end = (v.bit_offset + v.bit_size + 7) >> 3
        self.shift = v.bit_offset & 7
        self.mask = (1 << v.bit_size) - 1
        self.sign_bit = (1 << (v.bit_size - 1)) if v.signed else 0
        self.lo, self.hi = v.logical_min, v.logical_max

    def read(self, report: bytes) -> int:
        value = (int.from_bytes(report[self.start:self.end], "little") >> self.shift) & self.mask
        if self.sign_bit and value & self.sign_bit:
            value -= self.mask + 1
        return value


class DescriptorPenDecoder:
    """Decodes the pen report(s) a descriptor declares.

    Parameters
    ----------
    descriptor : ReportDescriptor
    remap : dict, optional
        Descriptor switch role -> sample field (``"tip"``, ``"barrel"``, ``"barrel2"``,
        ``"eraser"``, ``"in_range"``, ``"ignore"``), merged over :data:`DEFAULT_REMAP`;
        e.g. ``{"eraser": "barrel2"}`` for pens that report their upper button as Eraser.
    area_mm : tuple of float, optional
        Active area (width, height) in mm, overriding the descriptor's physical extents.

    Raises
    ------
    NoPenReport
        The descriptor has no pen report.
    """

    name = "descriptor"

    def __init__(self, descriptor: ReportDescriptor, remap: dict[str, str] | None = None,
                 area_mm: tuple[float, float] | None = None) -> None:
        self.layouts = find_pen_layouts(descriptor)
        if not self.layouts:
            raise NoPenReport("the descriptor declares no pen report (no X/Y with tip, "
                              "in-range or pressure in a Digitizer/Pen collection)")
        self.descriptor = descriptor
        self.remap = {**DEFAULT_REMAP, **(remap or {})}
        self.stats = DecodeStats()
        self.uses_report_ids = descriptor.uses_report_ids
        self._declared = _declared_input_ids(descriptor)
        # The first pen report gives the tablet's maxima (multi-pen-report devices are
        # rare and share the coordinate range).
        first = self.layouts[0]
        self.x_max, self.y_max = first.x_max, first.y_max
        self.pressure_max = first.pressure_max or 0
        self.area_mm = area_mm or first.physical_size_mm()
        self._compiled = {lay.report_id: self._compile(lay) for lay in self.layouts}

    def _compile(self, lay: PenLayout) -> tuple:
        def one(role: str) -> _CompiledValue | None:
            v = lay.values.get(role)
            return _CompiledValue(v) if v else None

        # Switch copies by target; a 1-bit switch becomes (byte index, bit mask), which is
        # all a switch ever is on real tablets, and cheap to test.
        targets: dict[str, list[tuple[int, int] | _CompiledValue]] = {}
        for role, copies in lay.switches.items():
            target = self.remap.get(role, "ignore")
            if target == "ignore":
                continue
            for v in copies:
                bit = (v.bit_offset >> 3, 1 << (v.bit_offset & 7)) if v.bit_size == 1 else _CompiledValue(v)
                targets.setdefault(target, []).append(bit)
        switches = tuple((self._SWITCH_FIELDS.index(t), tuple(c)) for t, c in targets.items())
        return (lay.report_length, one("x"), one("y"), one("pressure"), one("tilt_x"),
                one("tilt_y"), switches, "in_range" in targets)

    _SWITCH_FIELDS = ("tip", "in_range", "barrel", "barrel2", "eraser")

    @property
    def aspect(self) -> float:
        """Width / height of the active area (from mm when known, else logical maxima)."""
        return _aspect(self.area_mm, self.x_max, self.y_max)

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        if not report:
            self.stats.skip("empty report")
            return None
        rid = report[0] if self.uses_report_ids else 0
        compiled = self._compiled.get(rid)
        if compiled is None:
            self.stats.skip("not a pen report" if rid in self._declared else "unknown report id",
                            report)
            return None
        length, cx, cy, cp, ctx, cty, switches, has_in_range = compiled
        if len(report) < length:
            self.stats.skip("short report")
            return None
        flags = [False, not has_in_range, False, False, False]  # no In Range usage: always in range
        for index, copies in switches:
            for c in copies:
                if c.__class__ is tuple:
                    if report[c[0]] & c[1]:
                        flags[index] = True
                        break
                elif c.read(report):
                    flags[index] = True
                    break
        x_raw, y_raw = cx.read(report), cy.read(report)
        tip = flags[0]
        p_raw = cp.read(report) if cp else 0
        pressure = _norm(p_raw, cp.lo, cp.hi) if cp else float(tip)
        self.stats.decoded += 1
        return PenSample(
            t=t, x=_norm(x_raw, cx.lo, cx.hi), y=_norm(y_raw, cy.lo, cy.hi), pressure=pressure,
            tip=tip, in_range=flags[1], barrel=flags[2], barrel2=flags[3], eraser=flags[4],
            tilt_x=ctx.read(report) if ctx else 0, tilt_y=cty.read(report) if cty else 0,
            x_raw=x_raw, y_raw=y_raw, pressure_raw=p_raw,
        )

    def describe(self) -> dict[str, Any]:
        return {"decoder": self.name, "x_max": self.x_max, "y_max": self.y_max,
                "pressure_max": self.pressure_max,
                "area_mm": list(self.area_mm) if self.area_mm else None,
                "remap": {k: v for k, v in self.remap.items() if DEFAULT_REMAP.get(k) != v},
                "pen_reports": [lay.as_dict() for lay in self.layouts]}


def _int8(b: int) -> int:
    return b - 256 if b & 0x80 else b


class _FixedLayoutDecoder:
    """What the per-model decoders share: maxima, area, stats, and the checks every report
    passes before its bytes are read (not empty, the pen's report id, long enough)."""

    name = ""
    REPORT_LENGTH = 0
    LAYOUT = ""

    def __init__(self, x_max: int, y_max: int, pressure_max: int, report_id: int,
                 descriptor: ReportDescriptor | None = None,
                 area_mm: tuple[float, float] | None = None) -> None:
        self.x_max, self.y_max, self.pressure_max = int(x_max), int(y_max), int(pressure_max)
        self.report_id = report_id
        self.area_mm = area_mm
        self.stats = DecodeStats()
        self._declared = _declared_input_ids(descriptor)

    @property
    def aspect(self) -> float:
        return _aspect(self.area_mm, self.x_max, self.y_max)

    def _pen_report(self, report: bytes) -> bool:
        if not report:
            self.stats.skip("empty report")
            return False
        if report[0] != self.report_id:
            self.stats.skip("not a pen report" if report[0] in self._declared else "unknown report id",
                            report)
            return False
        if len(report) < self.REPORT_LENGTH:
            self.stats.skip("short report")
            return False
        return True

    def describe(self) -> dict[str, Any]:
        return {"decoder": self.name, "x_max": self.x_max, "y_max": self.y_max,
                "pressure_max": self.pressure_max,
                "area_mm": list(self.area_mm) if self.area_mm else None,
                "pen_reports": [{"report_id": self.report_id, "report_length": self.REPORT_LENGTH,
                                 "layout": self.LAYOUT, "x_max": self.x_max, "y_max": self.y_max,
                                 "pressure_max": self.pressure_max}]}


class WacomGraphireDecoder(_FixedLayoutDecoder):
    """Fixed-layout decoder of the Wacom GRAPHIRE protocol (PenStation2, Graphire, …).

    These tablets declare their pen report as opaque vendor bytes, so the layout comes
    from the Linux driver (``wacom_graphire_irq()`` in drivers/hid/wacom_wac.c)::

        byte 1: bit7 in proximity; bits 5-6 tool (0 pen, 1 eraser, 2/3 mouse);
                bit0 tip, bit1 side button, bit2 side button 2
        X = LE16 @2, Y = LE16 @4, pressure = byte6 | (byte7 & 3) << 8

    Parameters
    ----------
    x_max, y_max, pressure_max : int
        Per model (the driver's table; PenStation2: 3250, 2320, 255).
    report_id : int
    descriptor : ReportDescriptor, optional
        To tell declared-but-not-pen reports from unknown ones in the stats.
    """

    name = "wacom_graphire"
    REPORT_LENGTH = 8
    LAYOUT = ("byte1 bit7 prox, bits5-6 tool, bit0 tip, bit1/bit2 buttons; X LE16@2; Y LE16@4; "
              "pressure byte6|(byte7&3)<<8")

    def __init__(self, x_max: int, y_max: int, pressure_max: int, report_id: int = 2,
                 descriptor: ReportDescriptor | None = None,
                 area_mm: tuple[float, float] | None = None) -> None:
        super().__init__(x_max, y_max, pressure_max, report_id, descriptor, area_mm)

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        if not self._pen_report(report):
            return None
        b1 = report[1]
        in_range = bool(b1 & 0x80)
        tool = (b1 >> 5) & 0x3
        if in_range and tool >= 2:
            self.stats.skip("other tool")  # the mouse puck: not a pen
            return None
        x_raw = report[2] | report[3] << 8
        y_raw = report[4] | report[5] << 8
        p_raw = report[6] | (report[7] & 0x3) << 8
        self.stats.decoded += 1
        return PenSample(
            t=t, x=_norm(x_raw, 0, self.x_max), y=_norm(y_raw, 0, self.y_max),
            pressure=_norm(p_raw, 0, self.pressure_max), tip=bool(b1 & 0x1), in_range=in_range,
            barrel=bool(b1 & 0x2), barrel2=bool(b1 & 0x4), eraser=in_range and tool == 1,
            x_raw=x_raw, y_raw=y_raw, pressure_raw=p_raw,
        )


class HuionFullModeDecoder(_FixedLayoutDecoder):
    """Huion/Gaomon "full mode" vendor report (after USB string descriptor 200 is read).

    Interface 0, report 0x08, 12 bytes (layout per hid-uclogic v2, NOTES §3)::

        byte 1: 0x80 in range | 0x01 tip | 0x02 lower button | 0x04 upper button;
                0x00 = left proximity; 0xE0 = pad buttons; 0xF0 = touch ring
        X = LE16 @2 | byte8 << 16;  Y = LE16 @4 | byte9 << 16;  pressure = LE16 @6
        tilt X = int8 @10; tilt Y = int8 @11 (negated when ``tilt_y_flipped``, as the kernel does)

    Parameters
    ----------
    x_max, y_max, pressure_max : int
        From the string-200 parameter block (:func:`parse_huion_parameter_block`) or the
        quirks table.
    """

    name = "huion_v2_full"
    REPORT_LENGTH = 12
    LAYOUT = ("byte1 0x80 in range|0x01 tip|0x02/0x04 buttons (0xE0 pad, 0xF0 ring); "
              "X LE16@2|byte8<<16; Y LE16@4|byte9<<16; pressure LE16@6; tilt int8@10/11")

    def __init__(self, x_max: int, y_max: int, pressure_max: int, report_id: int = 0x08,
                 tilt_y_flipped: bool = True, descriptor: ReportDescriptor | None = None,
                 area_mm: tuple[float, float] | None = None) -> None:
        super().__init__(x_max, y_max, pressure_max, report_id, descriptor, area_mm)
        self.tilt_y_flipped = tilt_y_flipped

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        if not self._pen_report(report):  # e.g. the 78 cc 00 08 … junk: unknown report id
            return None
        b1 = report[1]
        if b1 & 0xF0 in (0xE0, 0xF0):
            self.stats.skip("pad report")
            return None
        x_raw = report[2] | report[3] << 8 | report[8] << 16
        y_raw = report[4] | report[5] << 8 | report[9] << 16
        p_raw = report[6] | report[7] << 8
        tilt_y = _int8(report[11])
        self.stats.decoded += 1
        return PenSample(
            t=t, x=_norm(x_raw, 0, self.x_max), y=_norm(y_raw, 0, self.y_max),
            pressure=_norm(p_raw, 0, self.pressure_max), tip=bool(b1 & 0x1),
            in_range=bool(b1 & 0x80), barrel=bool(b1 & 0x2), barrel2=bool(b1 & 0x4),
            eraser=False, tilt_x=_int8(report[10]), tilt_y=-tilt_y if self.tilt_y_flipped else tilt_y,
            x_raw=x_raw, y_raw=y_raw, pressure_raw=p_raw,
        )


#: Per-model decoders by the name the quirks table uses.
MODEL_DECODERS = {WacomGraphireDecoder.name: WacomGraphireDecoder,
                  HuionFullModeDecoder.name: HuionFullModeDecoder}


@dataclass(frozen=True, slots=True)
class HuionParameters:
    """The parameter block Huion v2 firmwares return as USB string descriptor 200.

    Attributes
    ----------
    x_max, y_max : int
        Logical maxima of the full-mode coordinates.
    pressure_max : int
    resolution : int
        Lines per inch.
    """

    x_max: int
    y_max: int
    pressure_max: int
    resolution: int

    @property
    def area_mm(self) -> tuple[float, float] | None:
        if self.resolution <= 0:
            return None
        return (self.x_max / self.resolution * 25.4, self.y_max / self.resolution * 25.4)


def parse_huion_parameter_block(descriptor: bytes) -> HuionParameters:
    """Parse Huion's string-descriptor-200 parameter block.

    Parameters
    ----------
    descriptor : bytes
        The whole string descriptor, starting with bLength and bDescriptorType (0x03):
        X max LE24 @2, Y max LE24 @5, pressure max LE16 @8, resolution LE16 @10.
        (From hidapi's ``get_indexed_string`` str ``s`` use ``b"\\x00\\x03" + s.encode("utf-16-le")``.)

    Raises
    ------
    PenError
        Too short, or plain UTF-16 text (some tablets return their model name for every
        unknown index; hid-uclogic rejects those the same way).
    """
    data = bytes(descriptor)
    if len(data) < 12:
        raise PenError(f"Huion parameter block too short ({len(data)} bytes, need 12)")
    payload = data[2:]
    if len(payload) >= 2 and all(0x20 <= payload[i] < 0x7F and payload[i + 1] == 0
                                 for i in range(0, len(payload) - 1, 2)):
        raise PenError("string descriptor 200 is text, not a Huion parameter block")
    x_max = int.from_bytes(data[2:5], "little")
    y_max = int.from_bytes(data[5:8], "little")
    p_max = int.from_bytes(data[8:10], "little")
    res = int.from_bytes(data[10:12], "little")
    if not (x_max and y_max and p_max):
        raise PenError("Huion parameter block has a zero maximum")
    return HuionParameters(x_max, y_max, p_max, res)


# --- quirks -------------------------------------------------------------------------------

_QUIRK_KEYS = {"name", "remap", "area_mm", "decoder", "x_max", "y_max", "pressure_max",
               "report_id", "init", "full_mode", "note", "pen_interface_usage_page"}
_INIT_KEYS = {"feature_reports", "output_reports", "output_usage_page", "send", "note"}
_FULL_MODE_KEYS = {"string_index", "decoder", "report_id", "report_length",
                   "interface_usage_page", "x_max", "y_max", "pressure_max", "tilt_y_flipped",
                   "note"}


def _hex_report(text: str, where: str) -> bytes:
    try:
        data = bytes.fromhex(text)
    except ValueError:
        raise QuirksError(f"{where}: {text!r} is not hex bytes") from None
    if not data:
        raise QuirksError(f"{where}: empty report")
    return data


@dataclass(frozen=True)
class TabletQuirks:
    """Quirks of one device (vendor entry merged with its VID:PID entry).

    Attributes
    ----------
    name : str
        "" when the device is unknown.
    known_vendor : bool
        The vendor has an entry (used to spot tablets whose top collection is not a
        digitizer, e.g. a Huion's vendor interface).
    remap : dict
        Descriptor switch role -> sample field (see :class:`DescriptorPenDecoder`).
    area_mm : tuple of float or None
    decoder : str or None
        Per-model decoder for devices whose descriptor does not describe the pen report.
    decoder_params : dict
        ``x_max``, ``y_max``, ``pressure_max``, ``report_id`` for that decoder.
    init_feature_reports : tuple of bytes
        Sent with ``send_feature_report`` after opening (Wacom mode switch).
    init_output_reports : tuple of bytes
        Sent with ``write`` to the interface on ``init_output_usage_page``.
    init_output_usage_page : int or None
    init_send : bool
        Whether the app sends the init reports.
    full_mode : dict or None
        Huion-style full mode: ``string_index``, ``decoder``, ``report_id``,
        ``report_length``, ``interface_usage_page``, optional maxima, ``tilt_y_flipped``.
    """

    name: str = ""
    known_vendor: bool = False
    remap: dict[str, str] = field(default_factory=dict)
    area_mm: tuple[float, float] | None = None
    decoder: str | None = None
    decoder_params: dict[str, int] = field(default_factory=dict)
    init_feature_reports: tuple[bytes, ...] = ()
    init_output_reports: tuple[bytes, ...] = ()
    init_output_usage_page: int | None = None
    init_send: bool = False
    full_mode: dict[str, Any] | None = None


def _deep_merge(base: dict, over: dict) -> dict:
    out = copy.deepcopy(base)
    for k, v in over.items():
        out[k] = _deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else copy.deepcopy(v)
    return out


def _check_keys(table: dict, allowed: set[str], where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise QuirksError(f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})")


class QuirksTable:
    """The vendor quirks table: ``[vendor."VID"]`` entries and ``[device."VID:PID"]``
    entries (hex), the latter merged over the former.

    Parameters
    ----------
    data : dict
        Parsed TOML with ``vendor`` and ``device`` tables.
    source : str
        For messages.

    Raises
    ------
    QuirksError
        Unknown keys, bad IDs, bad hex reports, unknown decoder or remap target.
    """

    def __init__(self, data: dict[str, Any], source: str = "tablets.toml") -> None:
        self.source = source
        extra = sorted(set(data) - {"vendor", "device"})
        if extra:
            raise QuirksError(f"{source}: unknown table {extra[0]!r} (expected [vendor.\"VID\"] or [device.\"VID:PID\"])")
        self.vendors: dict[int, dict] = {}
        self.devices: dict[tuple[int, int], dict] = {}
        for key, entry in (data.get("vendor") or {}).items():
            vid = self._parse_id(key, f"{source}: [vendor.{key!r}]")
            self.vendors[vid] = entry
        for key, entry in (data.get("device") or {}).items():
            where = f"{source}: [device.{key!r}]"
            if key.count(":") != 1:
                raise QuirksError(f"{where}: key must be \"VID:PID\" in hex")
            v, p = key.split(":")
            self.devices[(self._parse_id(v, where), self._parse_id(p, where))] = entry
        # Validate every entry now, so a bad table fails at start-up, not at plug-in.
        for vid in self.vendors:
            self.for_device(vid, None)
        for vid, pid in self.devices:
            self.for_device(vid, pid)

    @staticmethod
    def _parse_id(text: str, where: str) -> int:
        try:
            value = int(text, 16)
        except ValueError:
            raise QuirksError(f"{where}: {text!r} is not a hex USB ID") from None
        if not 0 <= value <= 0xFFFF:
            raise QuirksError(f"{where}: {text!r} is not a 16-bit USB ID")
        return value

    def known_vendor(self, vendor_id: int) -> bool:
        return vendor_id in self.vendors or any(v == vendor_id for v, _ in self.devices)

    def for_device(self, vendor_id: int | None, product_id: int | None) -> TabletQuirks:
        """The merged quirks of a device (an empty :class:`TabletQuirks` when unknown)."""
        if vendor_id is None:
            return TabletQuirks()
        entry: dict = {}
        where = f"{self.source}: [vendor.\"{vendor_id:04x}\"]"
        if vendor_id in self.vendors:
            entry = _deep_merge(entry, self.vendors[vendor_id])
        if product_id is not None and (vendor_id, product_id) in self.devices:
            entry = _deep_merge(entry, self.devices[(vendor_id, product_id)])
            where = f"{self.source}: [device.\"{vendor_id:04x}:{product_id:04x}\"]"
        if not entry:
            return TabletQuirks(known_vendor=self.known_vendor(vendor_id))
        return self._build(entry, where, self.known_vendor(vendor_id))

    @staticmethod
    def _build(e: dict, where: str, known: bool) -> TabletQuirks:
        _check_keys(e, _QUIRK_KEYS, where)
        remap = dict(e.get("remap") or {})
        for role, target in remap.items():
            if role not in DEFAULT_REMAP:
                raise QuirksError(f"{where}: remap of unknown switch {role!r} (known: {', '.join(DEFAULT_REMAP)})")
            if target not in REMAP_TARGETS:
                raise QuirksError(f"{where}: remap target {target!r} unknown (use {', '.join(sorted(REMAP_TARGETS))})")
        area = e.get("area_mm")
        if area is not None:
            if (not isinstance(area, list) or len(area) != 2
                    or not all(isinstance(a, (int, float)) and a > 0 for a in area)):
                raise QuirksError(f"{where}: area_mm must be [width, height] in mm, both > 0")
            area = (float(area[0]), float(area[1]))
        decoder = e.get("decoder")
        if decoder is not None and decoder not in MODEL_DECODERS:
            raise QuirksError(f"{where}: unknown decoder {decoder!r} (known: {', '.join(MODEL_DECODERS)})")
        params = {k: int(e[k]) for k in ("x_max", "y_max", "pressure_max", "report_id") if k in e}
        if decoder and not {"x_max", "y_max", "pressure_max"} <= params.keys():
            raise QuirksError(f"{where}: decoder {decoder!r} needs x_max, y_max and pressure_max")
        init = e.get("init") or {}
        _check_keys(init, _INIT_KEYS, f"{where} init")
        features = tuple(_hex_report(r, f"{where} init.feature_reports") for r in init.get("feature_reports", ()))
        outputs = tuple(_hex_report(r, f"{where} init.output_reports") for r in init.get("output_reports", ()))
        full = e.get("full_mode")
        if full is not None:
            _check_keys(full, _FULL_MODE_KEYS, f"{where} full_mode")
            if full.get("decoder") not in MODEL_DECODERS:
                raise QuirksError(f"{where} full_mode: decoder must be one of {', '.join(MODEL_DECODERS)}")
            full = dict(full)
        return TabletQuirks(
            name=str(e.get("name", "")), known_vendor=known, remap=remap, area_mm=area,
            decoder=decoder, decoder_params=params, init_feature_reports=features,
            init_output_reports=outputs, init_output_usage_page=init.get("output_usage_page"),
            init_send=bool(init.get("send", False)), full_mode=full,
        )


def load_quirks(extra: str | os.PathLike | None = None) -> QuirksTable:
    """The shipped quirks table (``sketchmo.config/tablets.toml``), with ``extra`` (a user
    TOML file, config ``[tablet] quirks``) merged over it entry by entry.

    Raises
    ------
    QuirksError
        A file is unreadable, not TOML, or has invalid entries.
    """
    text = resources.files("sketchmo.config").joinpath("tablets.toml").read_text("utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # a shipped-file bug, but say so in one line
        raise QuirksError(f"built-in tablets.toml: not valid TOML ({exc})") from None
    source = "tablets.toml"
    if extra:
        try:
            with open(extra, "rb") as fh:
                user = tomllib.load(fh)
        except OSError as exc:
            raise QuirksError(f"quirks file {extra}: cannot read ({exc.strerror or exc})") from None
        except tomllib.TOMLDecodeError as exc:
            raise QuirksError(f"quirks file {extra}: not valid TOML ({exc})") from None
        data = _deep_merge(data, user)
        source = f"tablets.toml + {extra}"
    return QuirksTable(data, source)


def matches_full_mode(descriptor: ReportDescriptor, full: dict[str, Any]) -> bool:
    """Whether a descriptor is the vendor interface that carries full-mode reports
    (the quirks' ``full_mode`` report ID and length, on ``interface_usage_page``)."""
    rep = descriptor.report("input", int(full.get("report_id", 0x08)))
    if rep is None or rep.byte_length != int(full.get("report_length", 12)):
        return False
    page = full.get("interface_usage_page")
    if page is None:
        return True
    return any(c.usage >> 16 == page for c in descriptor.top_level_collections)


def make_decoder(descriptor: bytes | ReportDescriptor | None, quirks: TabletQuirks | None = None,
                 *, full_mode: HuionParameters | None = None) -> PenDecoder:
    """The decoder for one device interface.

    Order: a per-model decoder named by the quirks (old fixed-layout devices); else the
    descriptor's own pen report(s) with the quirks' remap; else, for a vendor interface
    matching the quirks' ``full_mode``, the full-mode decoder, with maxima from
    ``full_mode`` (the parameter block read from the device) or from the quirks table.

    Parameters
    ----------
    descriptor : bytes or ReportDescriptor or None
    quirks : TabletQuirks, optional
    full_mode : HuionParameters, optional

    Raises
    ------
    NoPenReport
        Nothing decodes pen reports on this interface.
    DescriptorError
        The descriptor bytes are invalid.
    """
    quirks = quirks or TabletQuirks()
    desc = parse_descriptor(descriptor) if isinstance(descriptor, (bytes, bytearray)) else descriptor
    if quirks.decoder:
        cls = MODEL_DECODERS[quirks.decoder]
        return cls(descriptor=desc, area_mm=quirks.area_mm, **quirks.decoder_params)
    if desc is not None:
        try:
            return DescriptorPenDecoder(desc, quirks.remap, quirks.area_mm)
        except NoPenReport:
            if not (quirks.full_mode and matches_full_mode(desc, quirks.full_mode)):
                raise
        fm = quirks.full_mode
        params = ({"x_max": full_mode.x_max, "y_max": full_mode.y_max,
                   "pressure_max": full_mode.pressure_max} if full_mode else
                  {k: fm[k] for k in ("x_max", "y_max", "pressure_max") if k in fm})
        if len(params) < 3:
            raise NoPenReport(f"full-mode vendor interface of {quirks.name or 'this tablet'}, "
                              "but its maxima are unknown (the device's parameter block was not "
                              "read and the quirks table has no x_max/y_max/pressure_max)")
        area = (full_mode.area_mm if full_mode else None) or quirks.area_mm
        kwargs: dict[str, Any] = {"report_id": int(fm.get("report_id", 0x08)), "descriptor": desc,
                                  "area_mm": area}
        if "tilt_y_flipped" in fm:
            kwargs["tilt_y_flipped"] = bool(fm["tilt_y_flipped"])
        return MODEL_DECODERS[fm["decoder"]](**params, **kwargs)
    raise NoPenReport("no descriptor and no per-model decoder for this device")


# --- canvas mapping and strokes -------------------------------------------------------------

def pressure_curve(p: float, gamma: float) -> float:
    """The configured pressure curve ``p ** gamma`` on [0, 1] (gamma < 1 = softer pen)."""
    p = 0.0 if p < 0.0 else 1.0 if p > 1.0 else p
    return p ** gamma


@dataclass(frozen=True, slots=True)
class CanvasMapping:
    """Tablet area -> canvas, keeping the aspect ratio.

    The largest centred part of the tablet that has the canvas's aspect ratio maps onto
    the whole canvas (every canvas pixel reachable, no stretching); the strips outside it
    clamp to the canvas edges.

    Attributes
    ----------
    width, height : float
        Canvas size in pixels.
    u0, v0, du, dv : float
        The used part of the tablet, in normalised tablet coordinates.
    """

    width: float
    height: float
    u0: float
    v0: float
    du: float
    dv: float

    @classmethod
    def keep_aspect(cls, tablet_aspect: float, width: float, height: float) -> "CanvasMapping":
        """Mapping for a tablet of ``tablet_aspect`` (width / height of its active area)
        onto a ``width`` x ``height`` px canvas.

        Raises
        ------
        PenError
            Non-positive sizes or aspect.
        """
        if not (width > 0 and height > 0):
            raise PenError(f"canvas size must be positive, got {width} x {height}")
        if not (tablet_aspect > 0 and math.isfinite(tablet_aspect)):
            raise PenError(f"tablet aspect ratio must be positive, got {tablet_aspect}")
        canvas_aspect = width / height
        if tablet_aspect >= canvas_aspect:  # tablet wider: use its full height
            du = canvas_aspect / tablet_aspect
            return cls(float(width), float(height), (1.0 - du) / 2.0, 0.0, du, 1.0)
        dv = tablet_aspect / canvas_aspect
        return cls(float(width), float(height), 0.0, (1.0 - dv) / 2.0, 1.0, dv)

    def to_canvas(self, x: float, y: float) -> tuple[float, float]:
        """Normalised tablet (x, y) -> canvas pixels (clamped to [0, width] x [0, height])."""
        u = (x - self.u0) / self.du
        v = (y - self.v0) / self.dv
        u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u
        v = 0.0 if v < 0.0 else 1.0 if v > 1.0 else v
        return (u * self.width, v * self.height)


class StrokeBuilder:
    """Turns pen samples into stroke events.

    A stroke starts ("down") on the first report with the tip down while in range,
    continues ("move") while the tip stays down, and ends ("up") on the first report with
    the tip up — a real sample, at that report's position with p = 0. When the pen leaves
    range or the device goes away with the tip down, :meth:`finish` ends the stroke with
    an "up" repeating its last point (same t, position and pressure), so nothing is
    invented. The tip bit decides, never pressure > 0 (old Wacoms report pressure while
    hovering).

    Parameters
    ----------
    mapping : CanvasMapping
    gamma : float
        Pressure curve exponent (> 0).
    """

    def __init__(self, mapping: CanvasMapping, gamma: float = 1.0) -> None:
        if not (gamma > 0 and math.isfinite(gamma)):
            raise PenError(f"pressure_gamma must be a positive number, got {gamma}")
        self.mapping = mapping
        self.gamma = float(gamma)
        self.active = False
        #: Last hover position in canvas px (None when out of range), for a cursor.
        self.hover: tuple[float, float] | None = None
        #: Eraser end in use, as of the last sample.
        self.eraser = False
        self._last: dict[str, Any] | None = None  # the open stroke's last event

    def feed(self, s: PenSample) -> list[dict[str, Any]]:
        """Events caused by one sample (none or one)."""
        if not s.in_range:
            self.hover = None
            return self.finish()
        x, y = self.mapping.to_canvas(s.x, s.y)
        self.hover = (x, y)
        self.eraser = s.eraser
        if s.tip:
            ev = {"type": "move" if self.active else "down", "t": s.t, "x": x, "y": y,
                  "p": pressure_curve(s.pressure, self.gamma)}
            self.active = True
            self._last = ev
            return [ev]
        if self.active:
            self.active = False
            self._last = None
            return [{"type": "up", "t": s.t, "x": x, "y": y, "p": 0.0}]
        return []

    def finish(self) -> list[dict[str, Any]]:
        """End an open stroke at its last point (pen left range, tablet unplugged)."""
        last, self._last = self._last, None
        was_active, self.active = self.active, False
        if not was_active or last is None:
            return []
        return [{**last, "type": "up"}]


def samples_to_strokes(samples: Iterable[PenSample], mapping: CanvasMapping,
                       gamma: float = 1.0) -> list[list[dict[str, Any]]]:
    """Group the events of a sample stream into strokes (each ``[down, move…, up]``)."""
    builder = StrokeBuilder(mapping, gamma)
    strokes: list[list[dict[str, Any]]] = []
    for s in samples:
        for ev in builder.feed(s):
            if ev["type"] == "down":
                strokes.append([])
            strokes[-1].append(ev)
    for ev in builder.finish():
        strokes[-1].append(ev)
    return strokes


def decode_reports(decoder: PenDecoder, reports: Iterable[tuple[float, bytes]]) -> Iterator[PenSample]:
    """Decode ``(t, bytes)`` pairs, yielding only the pen samples (skips are in ``decoder.stats``)."""
    for t, data in reports:
        s = decoder.decode(data, t)
        if s is not None:
            yield s

