"""A parsed HID report descriptor: collections, fields and reports (HID 1.11 §5, §6.2.2).

A report descriptor is a byte string of *items* (:mod:`sketchmo.app.tablet.items`);
:func:`~sketchmo.app.tablet.parser.parse_descriptor` turns it into these types: the data
fields of every report (input, output, feature), each with its report ID, bit offset, bit
size, usages, logical/physical range and unit, so that a report's bytes can be read without
knowing the device.

Covered: short and long items; the global state table with Push/Pop; local state (usages,
usage ranges, delimiters) cleared after each main item; report IDs; usage pages and
extended (32-bit) usages; logical and physical ranges (with the usual "maximum is unsigned
when the minimum is not negative" reading); unit and unit exponent (both the 4-bit nibble
form of the spec and the signed-byte form some descriptors use); array vs variable fields;
constant (padding) fields; zero-length items (e.g. ``0xA0`` = Collection with no data =
Physical, ``0x14`` = Logical Minimum 0); nested collections.

Conventions
-----------
- A *usage* is an extended 32-bit value ``page << 16 | id``, e.g. Generic Desktop X is
  ``0x0001_0030``.
- Bit offsets count from the first byte of the report **as read from the device**: when
  the descriptor uses report IDs, byte 0 is the report ID and the first field starts at
  bit 8; otherwise the first field starts at bit 0.
- Limits follow the Linux HID core, so that whatever Linux accepts parses here too, and
  hostile input cannot make the parser allocate without bound.

Pure Python (no device access); :mod:`sketchmo.app.tablet.layout` finds the pen in it.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from sketchmo.app.tablet.items import (
    COLLECTION_KINDS, COLLECTION_VENDOR_FIRST, FLAG_CONSTANT, FLAG_NULL_STATE, FLAG_RELATIVE,
    FLAG_VARIABLE, Item,
)

__all__ = ["Collection", "Field", "Report", "ReportDescriptor"]


@dataclass(frozen=True, slots=True, eq=False)
class Collection:
    """A Collection … End Collection group.

    Attributes
    ----------
    kind : int
        Collection type (see :data:`COLLECTION_KINDS`).
    usage : int
        Extended usage naming the collection (0 when none was given).
    parent : Collection or None
        Enclosing collection.
    depth : int
        0 for a top-level collection.
    offset : int
        Byte offset of the Collection item.
    """

    kind: int
    usage: int
    parent: "Collection | None"
    depth: int
    offset: int

    @property
    def kind_name(self) -> str:
        return COLLECTION_KINDS.get(self.kind, "vendor" if self.kind >= COLLECTION_VENDOR_FIRST else "reserved")

    @property
    def application(self) -> "Collection":
        """The outermost (top-level) collection containing this one."""
        c = self
        while c.parent is not None:
            c = c.parent
        return c

    def path(self) -> tuple["Collection", ...]:
        """Collections from the top level down to this one."""
        out: list[Collection] = []
        c: Collection | None = self
        while c is not None:
            out.append(c)
            c = c.parent
        return tuple(reversed(out))


@dataclass(frozen=True, slots=True)
class Field:
    """The data described by one Input, Output or Feature main item.

    A field holds ``count`` values of ``bit_size`` bits each, packed from ``bit_offset``.

    Attributes
    ----------
    kind : str
        ``"input"``, ``"output"`` or ``"feature"``.
    report_id : int
        0 when the descriptor uses no report IDs.
    bit_offset : int
        Position of the first value in the report (see module conventions).
    bit_size, count : int
        Report Size and Report Count in effect.
    flags : int
        The main item's data bits (constant, variable, relative, …).
    usage_ranges : tuple of (int, int)
        The local usages as inclusive ranges of extended usages, in declaration order
        (a single Usage is a range of one).
    logical_min, logical_max, physical_min, physical_max : int
        Ranges in effect (physical = logical when both physical bounds are 0, per spec).
    unit : int
        Unit code (HID 1.11 §6.2.2.7), 0 = none.
    unit_exponent : int
        Power of ten applied to physical values, already sign-extended.
    collection : Collection or None
        Innermost enclosing collection.
    item_offset : int
        Byte offset of the main item in the descriptor.
    """

    kind: str
    report_id: int
    bit_offset: int
    bit_size: int
    count: int
    flags: int
    usage_ranges: tuple[tuple[int, int], ...]
    logical_min: int
    logical_max: int
    physical_min: int
    physical_max: int
    unit: int
    unit_exponent: int
    collection: Collection | None
    item_offset: int

    @property
    def is_constant(self) -> bool:
        return bool(self.flags & FLAG_CONSTANT)

    @property
    def is_variable(self) -> bool:
        return bool(self.flags & FLAG_VARIABLE)

    @property
    def is_array(self) -> bool:
        return not self.flags & FLAG_VARIABLE

    @property
    def is_relative(self) -> bool:
        return bool(self.flags & FLAG_RELATIVE)

    @property
    def has_null_state(self) -> bool:
        return bool(self.flags & FLAG_NULL_STATE)

    @property
    def is_signed(self) -> bool:
        """Values are two's complement when the logical minimum is negative (HID 1.11 §5.8)."""
        return self.logical_min < 0

    @property
    def bit_length(self) -> int:
        return self.bit_size * self.count

    @property
    def application(self) -> Collection | None:
        return self.collection.application if self.collection is not None else None

    @property
    def usage_count(self) -> int:
        return sum(hi - lo + 1 for lo, hi in self.usage_ranges)

    def usage_at(self, index: int) -> int:
        """Usage of value ``index`` of a variable field (0 when the field has none).

        Per HID 1.11 §6.2.2.8, when there are fewer usages than values the last usage
        applies to the remaining values.
        """
        if not self.usage_ranges:
            return 0
        for lo, hi in self.usage_ranges:
            span = hi - lo + 1
            if index < span:
                return lo + index
            index -= span
        return self.usage_ranges[-1][1]

    def value_bit_offset(self, index: int) -> int:
        """Bit offset of value ``index`` (0-based) in the report."""
        return self.bit_offset + index * self.bit_size


@dataclass(slots=True)
class Report:
    """All fields of one (kind, report ID) pair, in report order.

    Attributes
    ----------
    kind : str
    report_id : int
    fields : list of Field
    bit_length : int
        Length including the report ID byte when the descriptor uses IDs.
    """

    kind: str
    report_id: int
    fields: list[Field] = field(default_factory=list)
    bit_length: int = 0

    @property
    def byte_length(self) -> int:
        """Bytes on the wire, including the report ID byte when there is one."""
        return (self.bit_length + 7) // 8


@dataclass(slots=True)
class ReportDescriptor:
    """A parsed report descriptor.

    Attributes
    ----------
    raw : bytes
    items : list of Item
    collections : list of Collection
        In declaration order (top-level ones have ``depth == 0``).
    fields : list of Field
        Every Input/Output/Feature field in declaration order.
    reports : dict
        ``(kind, report_id) -> Report``.
    uses_report_ids : bool
    warnings : list of str
        Oddities that did not stop parsing (one line each).
    """

    raw: bytes
    items: list[Item]
    collections: list[Collection]
    fields: list[Field]
    reports: dict[tuple[str, int], Report]
    uses_report_ids: bool
    warnings: list[str]

    def report(self, kind: str, report_id: int) -> Report | None:
        return self.reports.get((kind, report_id))

    def input_reports(self) -> list[Report]:
        return [r for (k, _), r in sorted(self.reports.items()) if k == "input"]

    @property
    def top_level_collections(self) -> list[Collection]:
        return [c for c in self.collections if c.parent is None]
