"""Where a pen report keeps its values: the pen usages by role, and the pen report(s) of a
parsed descriptor.

:func:`find_pen_layouts` reads the pen report(s) out of a descriptor: the Digitizer page
usages (Tip Switch, In Range, Tip Pressure, Barrel, Secondary Barrel, Eraser, Invert, X/Y
Tilt) with X/Y from Generic Desktop, inside a Digitizer or Pen application collection;
Wacom's vendor page 0xFF0D counts as an alias of the Digitizer page, with X/Y at
FF0D:0130/0131 (shared/tablets/NOTES.md §2).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from sketchmo.app.tablet.descriptor import Field, ReportDescriptor
from sketchmo.app.tablet.usages import (
    PAGE_DIGITIZER, PAGE_GENERIC_DESKTOP, PAGE_WACOM, WACOM_MIRROR_LIMIT, extended,
    length_in_mm, unit_name, usage_name, usage_of,
)

__all__ = ["ROLE_BY_USAGE", "SWITCH_ROLES", "PEN_APPLICATIONS", "DEFAULT_REMAP",
           "REMAP_TARGETS", "PenValue", "PenLayout", "pen_role", "is_pen_application",
           "find_pen_layouts"]

_DIGITIZER_ROLES = {
    "Tip Switch": "tip", "Secondary Tip Switch": "secondary_tip", "Barrel Switch": "barrel",
    "Tablet Pick": "tablet_pick", "Secondary Barrel Switch": "barrel2", "Eraser": "eraser",
    "Invert": "invert", "In Range": "in_range", "Tip Pressure": "pressure",
    "X Tilt": "tilt_x", "Y Tilt": "tilt_y",
}
#: Descriptor usages the decoder understands, by role.
ROLE_BY_USAGE: dict[int, str] = {
    **{usage_of(PAGE_DIGITIZER, name): role for name, role in _DIGITIZER_ROLES.items()},
    usage_of(PAGE_GENERIC_DESKTOP, "X"): "x", usage_of(PAGE_GENERIC_DESKTOP, "Y"): "y",
    usage_of(PAGE_WACOM, "X"): "x", usage_of(PAGE_WACOM, "Y"): "y",
}
SWITCH_ROLES = ("tip", "secondary_tip", "barrel", "barrel2", "eraser", "invert", "in_range",
                "tablet_pick")
#: Roles of which at least one makes X/Y a pen (not, say, a mouse-mode pointer).
PEN_EVIDENCE_ROLES = frozenset({"tip", "in_range", "pressure"})
#: Application collections that hold a pen: Digitizer, Pen (page 0x0D and Wacom's 0xFF0D).
PEN_APPLICATIONS = frozenset(usage_of(page, name) for page in (PAGE_DIGITIZER, PAGE_WACOM)
                             for name in ("Digitizer", "Pen"))
#: Where a descriptor switch ends up in a :class:`~sketchmo.app.tablet.decoders.PenSample`
#: unless a quirk says otherwise. Invert (eraser end in range) and Eraser (eraser end
#: touching) both mean "eraser"; hid-uclogic's generated descriptors (Huion, XP-Pen with
#: the kernel driver bound) declare the upper side button as Tablet Pick.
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
    if usage >> 16 == PAGE_WACOM and usage & 0xFFFF < WACOM_MIRROR_LIMIT:
        usage = extended(PAGE_DIGITIZER, usage & 0xFFFF)
    return ROLE_BY_USAGE.get(usage)


def is_pen_application(usage_page: int, usage: int) -> bool:
    """Whether a top-level collection (as hidapi's enumerate reports it) is a pen digitizer."""
    return extended(usage_page, usage) in PEN_APPLICATIONS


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
        """Value ``index`` of a variable field."""
        return cls(role, f.usage_at(index), f.value_bit_offset(index), f.bit_size, f.is_signed,
                   f.logical_min, f.logical_max, f.physical_min, f.physical_max, f.unit,
                   f.unit_exponent)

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
    set "constant" bits (shared/tablets/NOTES.md §1), so only declared usages count.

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
        if "x" in values and "y" in values and (PEN_EVIDENCE_ROLES & values.keys()):
            layouts.append(PenLayout(report.report_id, report.byte_length, application, values,
                                     {k: tuple(v) for k, v in switches.items()}))
    return layouts
