"""Pen decoders: report bytes -> :class:`~sketchmo.app.tablet.samples.PenSample`.

- :class:`DescriptorPenDecoder` reads the pen report(s) a descriptor declares, with the
  quirks' switch remap.
- Per-model decoders (:data:`MODEL_DECODERS`) for devices whose descriptor does not
  describe their reports: old Wacoms (opaque vendor bytes) and Huion's vendor full-mode
  report. Their layouts come from the Linux drivers and ../shared/tablets/NOTES.md.

Every decoder counts what it skips (:class:`~sketchmo.app.tablet.samples.DecodeStats`) and
never raises on any bytes. :func:`~sketchmo.app.tablet.quirks.make_decoder` picks one.
"""
from __future__ import annotations

from typing import Any

from sketchmo.app.tablet.descriptor import ReportDescriptor
from sketchmo.app.tablet.errors import NoPenReport
from sketchmo.app.tablet.layout import DEFAULT_REMAP, PenLayout, PenValue, find_pen_layouts
from sketchmo.app.tablet.samples import (
    SKIP_UNKNOWN_ID, DecodeStats, PenSample, aspect_ratio, declared_input_ids, normalise,
)

__all__ = ["DescriptorPenDecoder", "WacomGraphireDecoder", "HuionFullModeDecoder",
           "MODEL_DECODERS"]

SKIP_EMPTY, SKIP_SHORT, SKIP_NOT_PEN = "empty report", "short report", "not a pen report"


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
        self._declared = declared_input_ids(descriptor)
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
        return aspect_ratio(self.area_mm, self.x_max, self.y_max)

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        if not report:
            self.stats.skip(SKIP_EMPTY)
            return None
        rid = report[0] if self.uses_report_ids else 0
        compiled = self._compiled.get(rid)
        if compiled is None:
            self.stats.skip(SKIP_NOT_PEN if rid in self._declared else SKIP_UNKNOWN_ID, report)
            return None
        length, cx, cy, cp, ctx, cty, switches, has_in_range = compiled
        if len(report) < length:
            self.stats.skip(SKIP_SHORT)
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
        pressure = normalise(p_raw, cp.lo, cp.hi) if cp else float(tip)
        self.stats.decoded += 1
        return PenSample(
            t=t, x=normalise(x_raw, cx.lo, cx.hi), y=normalise(y_raw, cy.lo, cy.hi), pressure=pressure,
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
    """A byte read as two's complement (tilt)."""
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
        self._declared = declared_input_ids(descriptor)

    @property
    def aspect(self) -> float:
        return aspect_ratio(self.area_mm, self.x_max, self.y_max)

    def _pen_report(self, report: bytes) -> bool:
        if not report:
            self.stats.skip(SKIP_EMPTY)
            return False
        if report[0] != self.report_id:
            self.stats.skip(SKIP_NOT_PEN if report[0] in self._declared else SKIP_UNKNOWN_ID, report)
            return False
        if len(report) < self.REPORT_LENGTH:
            self.stats.skip(SKIP_SHORT)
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
    # Byte 1 (wacom_graphire_irq): proximity, tool type in bits 5-6, tip and two buttons.
    PROXIMITY, TIP, BUTTON, BUTTON2 = 0x80, 0x01, 0x02, 0x04
    TOOL_SHIFT, TOOL_MASK = 5, 0x3
    TOOL_ERASER, TOOL_MOUSE = 1, 2          # 0 pen, 1 eraser, 2 and 3 mouse
    PRESSURE_HIGH_BITS = 0x3                # pressure bits 8-9 in byte 7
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
        in_range = bool(b1 & self.PROXIMITY)
        tool = (b1 >> self.TOOL_SHIFT) & self.TOOL_MASK
        if in_range and tool >= self.TOOL_MOUSE:
            self.stats.skip("other tool")  # the mouse puck: not a pen
            return None
        x_raw = report[2] | report[3] << 8
        y_raw = report[4] | report[5] << 8
        p_raw = report[6] | (report[7] & self.PRESSURE_HIGH_BITS) << 8
        self.stats.decoded += 1
        return PenSample(
            t=t, x=normalise(x_raw, 0, self.x_max), y=normalise(y_raw, 0, self.y_max),
            pressure=normalise(p_raw, 0, self.pressure_max), tip=bool(b1 & self.TIP),
            in_range=in_range, barrel=bool(b1 & self.BUTTON), barrel2=bool(b1 & self.BUTTON2),
            eraser=in_range and tool == self.TOOL_ERASER,
            x_raw=x_raw, y_raw=y_raw, pressure_raw=p_raw,
        )


class HuionFullModeDecoder(_FixedLayoutDecoder):
    """Huion/Gaomon "full mode" vendor report (after USB string descriptor 200 is read).

    Interface 0, report 0x08, 12 bytes (layout per hid-uclogic v2, shared/tablets/NOTES.md §3)::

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
    REPORT_ID = 0x08
    REPORT_LENGTH = 12
    # Byte 1: the pen bits, or (high nibble) a pad-button or touch-ring report.
    IN_RANGE, TIP, LOWER_BUTTON, UPPER_BUTTON = 0x80, 0x01, 0x02, 0x04
    KIND_MASK = 0xF0
    PAD_KINDS = (0xE0, 0xF0)                # pad buttons, touch ring
    LAYOUT = ("byte1 0x80 in range|0x01 tip|0x02/0x04 buttons (0xE0 pad, 0xF0 ring); "
              "X LE16@2|byte8<<16; Y LE16@4|byte9<<16; pressure LE16@6; tilt int8@10/11")

    def __init__(self, x_max: int, y_max: int, pressure_max: int, report_id: int = REPORT_ID,
                 tilt_y_flipped: bool = True, descriptor: ReportDescriptor | None = None,
                 area_mm: tuple[float, float] | None = None) -> None:
        super().__init__(x_max, y_max, pressure_max, report_id, descriptor, area_mm)
        self.tilt_y_flipped = tilt_y_flipped

    def decode(self, report: bytes, t: float = 0.0) -> PenSample | None:
        if not self._pen_report(report):  # e.g. the 78 cc 00 08 … junk: unknown report id
            return None
        b1 = report[1]
        if b1 & self.KIND_MASK in self.PAD_KINDS:
            self.stats.skip("pad report")
            return None
        x_raw = report[2] | report[3] << 8 | report[8] << 16
        y_raw = report[4] | report[5] << 8 | report[9] << 16
        p_raw = report[6] | report[7] << 8
        tilt_y = _int8(report[11])
        self.stats.decoded += 1
        return PenSample(
            t=t, x=normalise(x_raw, 0, self.x_max), y=normalise(y_raw, 0, self.y_max),
            pressure=normalise(p_raw, 0, self.pressure_max), tip=bool(b1 & self.TIP),
            in_range=bool(b1 & self.IN_RANGE), barrel=bool(b1 & self.LOWER_BUTTON),
            barrel2=bool(b1 & self.UPPER_BUTTON),
            eraser=False, tilt_x=_int8(report[10]), tilt_y=-tilt_y if self.tilt_y_flipped else tilt_y,
            x_raw=x_raw, y_raw=y_raw, pressure_raw=p_raw,
        )


#: Per-model decoders by the name the quirks table uses.
MODEL_DECODERS = {WacomGraphireDecoder.name: WacomGraphireDecoder,
                  HuionFullModeDecoder.name: HuionFullModeDecoder}
