"""HID report-descriptor parser, written against the HID 1.11 specification (§5, §6.2.2).

A report descriptor is a byte string of *items*. This module turns it into the list of
data fields of every report (input, output, feature), each with its report ID, bit offset,
bit size, usages, logical/physical range and unit, so that a report's bytes can be read
without knowing the device.

Covered: short items (0, 1, 2 or 4 data bytes) and long items (``0xFE``); the global
state table with Push/Pop; local state (usages, usage ranges, delimiters) cleared after
each main item; report IDs; usage pages and extended (32-bit) usages; logical and physical
ranges (with the usual "maximum is unsigned when the minimum is not negative" reading);
unit and unit exponent (both the 4-bit nibble form of the spec and the signed-byte form
some descriptors use); array vs variable fields; constant (padding) fields; zero-length
items (e.g. ``0xA0`` = Collection with no data = Physical, ``0x14`` = Logical Minimum 0);
nested collections.

Conventions
-----------
- A *usage* is an extended 32-bit value ``page << 16 | id``, e.g. Generic Desktop X is
  ``0x0001_0030``.
- Bit offsets count from the first byte of the report **as read from the device**: when
  the descriptor uses report IDs, byte 0 is the report ID and the first field starts at
  bit 8; otherwise the first field starts at bit 0.
- Limits follow the Linux HID core, so that whatever Linux accepts parses here too, and
  hostile input cannot make the parser allocate without bound.

Pure Python (no device access); see :mod:`sketchmo.app.tablet.pen` for the pen-specific layer.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterator

__all__ = [
    "DescriptorError", "Item", "Collection", "Field", "Report", "ReportDescriptor",
    "iter_items", "parse_descriptor", "usage_name", "unit_name", "extract_bits",
    "COLLECTION_KINDS",
]

# Limits taken from the Linux HID core (drivers/hid/hid-core.c, include/linux/hid.h).
MAX_REPORT_SIZE_BITS = 256          # "invalid report_size" above this
MAX_REPORT_COUNT = 12288            # HID_MAX_USAGES
MAX_REPORT_BYTES = 16384            # HID_MAX_BUFFER_SIZE
MAX_PUSH_DEPTH = 4                  # HID_GLOBAL_STACK_SIZE
MAX_COLLECTION_DEPTH = 64           # far above any real device (kernel: 4, grown on demand)
MAX_USAGES_PER_ITEM = 12288         # HID_MAX_USAGES

ITEM_MAIN, ITEM_GLOBAL, ITEM_LOCAL, ITEM_RESERVED, ITEM_LONG = "main", "global", "local", "reserved", "long"

# Main item tags (HID 1.11 §6.2.2.4).
MAIN_INPUT, MAIN_OUTPUT, MAIN_FEATURE, MAIN_COLLECTION, MAIN_END_COLLECTION = 0x8, 0x9, 0xB, 0xA, 0xC
REPORT_KINDS = {MAIN_INPUT: "input", MAIN_OUTPUT: "output", MAIN_FEATURE: "feature"}

#: Collection types (HID 1.11 §6.2.2.6); 0x80..0xFF are vendor-defined.
COLLECTION_KINDS = {0: "physical", 1: "application", 2: "logical", 3: "report",
                    4: "named array", 5: "usage switch", 6: "usage modifier"}

# Main-item data bits of Input/Output/Feature (HID 1.11 §6.2.2.5).
FLAG_CONSTANT = 0x001
FLAG_VARIABLE = 0x002
FLAG_RELATIVE = 0x004
FLAG_WRAP = 0x008
FLAG_NONLINEAR = 0x010
FLAG_NO_PREFERRED = 0x020
FLAG_NULL_STATE = 0x040
FLAG_VOLATILE = 0x080
FLAG_BUFFERED_BYTES = 0x100


class DescriptorError(ValueError):
    """The bytes are not a valid report descriptor; the message is one line saying where."""


@dataclass(frozen=True, slots=True)
class Item:
    """One item of a report descriptor.

    Attributes
    ----------
    offset : int
        Byte offset of the item's prefix in the descriptor.
    kind : str
        ``"main"``, ``"global"``, ``"local"``, ``"reserved"`` or ``"long"``.
    tag : int
        4-bit tag of a short item, or the 8-bit ``bLongItemTag`` of a long item.
    data : bytes
        The item's data bytes (0, 1, 2 or 4 for short items; any for long items).
    """

    offset: int
    kind: str
    tag: int
    data: bytes

    @property
    def size(self) -> int:
        return len(self.data)

    @property
    def unsigned(self) -> int:
        """Data as a little-endian unsigned integer (0 for a zero-length item)."""
        return int.from_bytes(self.data, "little", signed=False)

    @property
    def signed(self) -> int:
        """Data as a little-endian two's-complement integer (0 for a zero-length item)."""
        return int.from_bytes(self.data, "little", signed=True) if self.data else 0


def iter_items(data: bytes) -> Iterator[Item]:
    """Split a report descriptor into items.

    Parameters
    ----------
    data : bytes
        The raw descriptor.

    Yields
    ------
    Item

    Raises
    ------
    DescriptorError
        An item runs past the end of the data.
    """
    data = bytes(data)
    n = len(data)
    i = 0
    while i < n:
        prefix = data[i]
        if prefix == 0xFE:  # long item: FE, bDataSize, bLongItemTag, data
            if i + 3 > n:
                raise DescriptorError(f"byte {i}: long item header truncated")
            size, tag = data[i + 1], data[i + 2]
            if i + 3 + size > n:
                raise DescriptorError(f"byte {i}: long item needs {size} data bytes, {n - i - 3} left")
            yield Item(i, ITEM_LONG, tag, data[i + 3:i + 3 + size])
            i += 3 + size
            continue
        size = (0, 1, 2, 4)[prefix & 0x3]
        kind = (ITEM_MAIN, ITEM_GLOBAL, ITEM_LOCAL, ITEM_RESERVED)[(prefix >> 2) & 0x3]
        if i + 1 + size > n:
            raise DescriptorError(
                f"byte {i}: item 0x{prefix:02x} needs {size} data bytes, {n - i - 1} left")
        yield Item(i, kind, prefix >> 4, data[i + 1:i + 1 + size])
        i += 1 + size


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
        return COLLECTION_KINDS.get(self.kind, "vendor" if self.kind >= 0x80 else "reserved")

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

    def read(self, report: bytes, index: int = 0) -> int:
        """Read value ``index`` from a report (sign-extended when the field is signed).

        Raises
        ------
        IndexError
            The report is too short to hold the value.
        """
        return extract_bits(report, self.value_bit_offset(index), self.bit_size, self.is_signed)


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


@dataclass(slots=True)
class _Globals:
    usage_page: int = 0
    logical_min: int = 0
    logical_max: int = 0
    physical_min: int = 0
    physical_max: int = 0
    unit_exponent: int = 0
    unit: int = 0
    report_size: int = 0
    report_id: int = 0
    report_count: int = 0

    def copy(self) -> "_Globals":
        return _Globals(self.usage_page, self.logical_min, self.logical_max, self.physical_min,
                        self.physical_max, self.unit_exponent, self.unit, self.report_size,
                        self.report_id, self.report_count)


def _unit_exponent(item: Item) -> int:
    # The spec defines a 4-bit two's-complement nibble (0x0D = -3); some descriptors
    # (e.g. hid-uclogic's generated ones: 55 fd) write a signed byte instead.
    v = item.unsigned
    if v <= 0x0F:
        return v - 16 if v >= 8 else v
    return item.signed


class _Locals:
    """Local state: usages as [lo, hi, extended] ranges plus a pending Usage Minimum."""

    __slots__ = ("usages", "usage_min", "delimiter_depth", "delimiter_first_done", "total")

    def __init__(self) -> None:
        self.usages: list[list] = []
        self.usage_min: tuple[int, bool] | None = None
        self.delimiter_depth = 0
        self.delimiter_first_done = False
        self.total = 0

    def accepting(self) -> bool:
        # Inside a delimiter set only the first alternative usage is kept (as Linux does).
        return not (self.delimiter_depth and self.delimiter_first_done)

    def add(self, lo: int, hi: int, extended: bool) -> None:
        span = hi - lo + 1
        if self.total + span > MAX_USAGES_PER_ITEM:
            raise DescriptorError(f"more than {MAX_USAGES_PER_ITEM} usages before one main item")
        self.total += span
        self.usages.append([lo, hi, extended])


def _complete_usage(value: int, size: int, page: int) -> tuple[int, bool]:
    """Extended usage for a Usage/Usage Min/Usage Max item of ``size`` data bytes."""
    if size == 4:  # a 32-bit usage carries its own page (HID 1.11 §6.2.2.8)
        return value, True
    return (page << 16) | (value & 0xFFFF), False


def parse_descriptor(data: bytes) -> ReportDescriptor:
    """Parse a report descriptor.

    Parameters
    ----------
    data : bytes
        The raw descriptor (as returned by ``hid_get_report_descriptor`` or found in
        ``/sys/class/hidraw/*/device/report_descriptor``).

    Returns
    -------
    ReportDescriptor

    Raises
    ------
    DescriptorError
        The descriptor is structurally invalid (truncated item, End Collection without
        Collection, Pop without Push, report ID 0, a report larger than 16 KiB, …).
        Harmless oddities (unknown tags, unclosed collections at the end) are recorded in
        ``warnings`` instead.
    """
    raw = bytes(data)
    items = list(iter_items(raw))
    g = _Globals()
    stack: list[_Globals] = []
    loc = _Locals()
    open_collections: list[Collection] = []
    collections: list[Collection] = []
    fields: list[Field] = []
    reports: dict[tuple[str, int], Report] = {}
    warnings: list[str] = []
    uses_ids = False
    fields_before_first_id = False

    for it in items:
        if it.kind == ITEM_LONG:
            warnings.append(f"byte {it.offset}: long item tag 0x{it.tag:02x} ignored (none are defined)")
            continue
        if it.kind == ITEM_GLOBAL:
            tag = it.tag
            if tag == 0x0:
                g.usage_page = it.unsigned & 0xFFFF
                if it.size == 4 and it.unsigned > 0xFFFF:
                    warnings.append(f"byte {it.offset}: usage page 0x{it.unsigned:x} truncated to 16 bits")
            elif tag == 0x1:
                g.logical_min = it.signed
            elif tag == 0x2:
                g.logical_max = it.signed if g.logical_min < 0 else it.unsigned
            elif tag == 0x3:
                g.physical_min = it.signed
            elif tag == 0x4:
                g.physical_max = it.signed if g.physical_min < 0 else it.unsigned
            elif tag == 0x5:
                g.unit_exponent = _unit_exponent(it)
            elif tag == 0x6:
                g.unit = it.unsigned
            elif tag == 0x7:
                g.report_size = it.unsigned
                if g.report_size > MAX_REPORT_SIZE_BITS:
                    raise DescriptorError(
                        f"byte {it.offset}: report size {g.report_size} bits is over {MAX_REPORT_SIZE_BITS}")
            elif tag == 0x8:
                rid = it.unsigned
                if rid == 0 or rid > 0xFF:
                    raise DescriptorError(f"byte {it.offset}: report ID {rid} is invalid (must be 1..255)")
                g.report_id = rid
                if not uses_ids and fields_before_first_id:
                    warnings.append(f"byte {it.offset}: report ID declared after fields without one")
                uses_ids = True
            elif tag == 0x9:
                g.report_count = it.unsigned
                if g.report_count > MAX_REPORT_COUNT:
                    raise DescriptorError(
                        f"byte {it.offset}: report count {g.report_count} is over {MAX_REPORT_COUNT}")
            elif tag == 0xA:
                if len(stack) >= MAX_PUSH_DEPTH:
                    raise DescriptorError(f"byte {it.offset}: Push nested deeper than {MAX_PUSH_DEPTH}")
                stack.append(g.copy())
            elif tag == 0xB:
                if not stack:
                    raise DescriptorError(f"byte {it.offset}: Pop without Push")
                g = stack.pop()
            else:
                warnings.append(f"byte {it.offset}: reserved global tag 0x{tag:x} ignored")
            continue

        if it.kind == ITEM_LOCAL:
            tag = it.tag
            if tag == 0x0:  # Usage
                if loc.accepting():
                    u, ext = _complete_usage(it.unsigned, it.size, g.usage_page)
                    loc.add(u, u, ext)
                    if loc.delimiter_depth:
                        loc.delimiter_first_done = True
            elif tag == 0x1:  # Usage Minimum
                loc.usage_min = _complete_usage(it.unsigned, it.size, g.usage_page)
            elif tag == 0x2:  # Usage Maximum
                hi, hi_ext = _complete_usage(it.unsigned, it.size, g.usage_page)
                if loc.usage_min is None:
                    warnings.append(f"byte {it.offset}: Usage Maximum without Usage Minimum ignored")
                    continue
                lo, lo_ext = loc.usage_min
                loc.usage_min = None
                if (lo >> 16) != (hi >> 16):
                    # Spec: both ends of a range must be on the same page; keep the page of
                    # the minimum, as Linux does.
                    warnings.append(f"byte {it.offset}: usage range crosses usage pages")
                    hi = (lo & 0xFFFF0000) | (hi & 0xFFFF)
                if hi < lo:
                    warnings.append(f"byte {it.offset}: Usage Maximum below Usage Minimum ignored")
                    continue
                if loc.accepting():
                    loc.add(lo, hi, lo_ext or hi_ext)
            elif tag == 0xA:  # Delimiter: 1 opens a set of alternative usages, 0 closes it
                if it.unsigned == 1:
                    loc.delimiter_depth += 1
                    loc.delimiter_first_done = False
                elif it.unsigned == 0:
                    if not loc.delimiter_depth:
                        warnings.append(f"byte {it.offset}: Delimiter close without open")
                    else:
                        loc.delimiter_depth -= 1
                else:
                    warnings.append(f"byte {it.offset}: Delimiter value {it.unsigned} ignored")
            elif tag in (0x3, 0x4, 0x5, 0x7, 0x8, 0x9):
                pass  # designator and string indices: not needed to read reports
            else:
                warnings.append(f"byte {it.offset}: reserved local tag 0x{tag:x} ignored")
            continue

        if it.kind == ITEM_RESERVED:
            warnings.append(f"byte {it.offset}: reserved item type (tag 0x{it.tag:x}) ignored")
            continue

        # Main item.
        tag = it.tag
        if loc.usage_min is not None:
            warnings.append(f"byte {it.offset}: Usage Minimum without Usage Maximum ignored")
        _repage_trailing_usages(loc, g.usage_page)
        if tag == MAIN_COLLECTION:
            if len(open_collections) >= MAX_COLLECTION_DEPTH:
                raise DescriptorError(f"byte {it.offset}: collections nested deeper than {MAX_COLLECTION_DEPTH}")
            usage = loc.usages[0][0] if loc.usages else 0
            parent = open_collections[-1] if open_collections else None
            c = Collection(kind=it.unsigned & 0xFF, usage=usage, parent=parent,
                           depth=len(open_collections), offset=it.offset)
            collections.append(c)
            open_collections.append(c)
        elif tag == MAIN_END_COLLECTION:
            if not open_collections:
                raise DescriptorError(f"byte {it.offset}: End Collection without Collection")
            open_collections.pop()
        elif tag in REPORT_KINDS:
            kind = REPORT_KINDS[tag]
            if not uses_ids:
                fields_before_first_id = True
            key = (kind, g.report_id)
            rep = reports.get(key)
            if rep is None:
                rep = reports[key] = Report(kind, g.report_id, [], 8 if g.report_id else 0)
            nbits = g.report_size * g.report_count
            if rep.bit_length + nbits > MAX_REPORT_BYTES * 8:
                raise DescriptorError(
                    f"byte {it.offset}: {kind} report {g.report_id} grows over {MAX_REPORT_BYTES} bytes")
            phys_min, phys_max = g.physical_min, g.physical_max
            if phys_min == 0 and phys_max == 0:  # spec: physical extents default to logical
                phys_min, phys_max = g.logical_min, g.logical_max
            f = Field(
                kind=kind, report_id=g.report_id, bit_offset=rep.bit_length,
                bit_size=g.report_size, count=g.report_count, flags=it.unsigned,
                usage_ranges=tuple((lo, hi) for lo, hi, _ in loc.usages),
                logical_min=g.logical_min, logical_max=g.logical_max,
                physical_min=phys_min, physical_max=phys_max,
                unit=g.unit, unit_exponent=g.unit_exponent,
                collection=open_collections[-1] if open_collections else None,
                item_offset=it.offset,
            )
            rep.fields.append(f)
            rep.bit_length += nbits
            fields.append(f)
        else:
            warnings.append(f"byte {it.offset}: unknown main item tag 0x{tag:x} ignored")
        loc = _Locals()  # local items only apply to the next main item

    if open_collections:
        warnings.append(f"{len(open_collections)} collection(s) not closed at the end")
    if stack:
        warnings.append(f"{len(stack)} Push without Pop at the end")
    return ReportDescriptor(raw, items, collections, fields, reports, uses_ids, warnings)


def _repage_trailing_usages(loc: _Locals, page: int) -> None:
    """Give the current usage page to usages declared before a late Usage Page item.

    Usage Page is global and, read literally, applies to every usage of the coming main
    item; most descriptors set it first, but some (seen on Primax keyboards) declare it
    after the usages. Linux (hid_concatenate_last_usage_page) re-pages the trailing
    non-extended usages back to the last one that already has the current page; so do we.
    """
    for entry in reversed(loc.usages):
        lo, hi, extended = entry
        if extended:
            continue
        if (lo >> 16) == page:
            break
        entry[0] = (page << 16) | (lo & 0xFFFF)
        entry[1] = (page << 16) | (hi & 0xFFFF)


def extract_bits(report: bytes, bit_offset: int, bit_size: int, signed: bool = False) -> int:
    """Read a little-endian bit field from a report.

    Parameters
    ----------
    report : bytes
    bit_offset : int
        Bit position of the field's least significant bit (bit 0 = LSB of byte 0).
    bit_size : int
        Width in bits (> 0).
    signed : bool
        Sign-extend from the field's top bit.

    Returns
    -------
    int

    Raises
    ------
    IndexError
        The report ends before the field does.
    """
    start = bit_offset >> 3
    end = (bit_offset + bit_size + 7) >> 3
    if end > len(report):
        raise IndexError(f"report of {len(report)} bytes ends before bit {bit_offset + bit_size}")
    value = (int.from_bytes(report[start:end], "little") >> (bit_offset & 7)) & ((1 << bit_size) - 1)
    if signed and bit_size and value >> (bit_size - 1):
        value -= 1 << bit_size
    return value


# --- names, for humans (CLI `tablet describe`) -------------------------------------------

_PAGE_NAMES = {0x01: "GD", 0x09: "Button", 0x0C: "Consumer", 0x0D: "Digitizer", 0x07: "Key",
               0xFF0D: "Wacom"}
_USAGE_NAMES = {
    0x010001: "Pointer", 0x010002: "Mouse", 0x010006: "Keyboard", 0x010007: "Keypad",
    0x010030: "X", 0x010031: "Y", 0x010032: "Z", 0x010038: "Wheel",
    0x0D0001: "Digitizer", 0x0D0002: "Pen", 0x0D0004: "Touch Screen", 0x0D0005: "Touch Pad",
    0x0D0020: "Stylus", 0x0D0022: "Finger", 0x0D0030: "Tip Pressure", 0x0D0032: "In Range",
    0x0D0036: "Quality", 0x0D0039: "Tablet Function Keys", 0x0D003C: "Invert",
    0x0D003D: "X Tilt", 0x0D003E: "Y Tilt", 0x0D0041: "Twist", 0x0D0042: "Tip Switch",
    0x0D0043: "Secondary Tip Switch", 0x0D0044: "Barrel Switch", 0x0D0045: "Eraser",
    0x0D0046: "Tablet Pick", 0x0D0051: "Contact Identifier", 0x0D0054: "Contact Count",
    0x0D0056: "Scan Time", 0x0D005A: "Secondary Barrel Switch", 0x0D005B: "Transducer Serial",
    0xFF0D0001: "Wacom Digitizer", 0xFF0D0020: "Wacom Stylus", 0xFF0D0036: "Wacom Sense",
    0xFF0D0130: "Wacom X", 0xFF0D0131: "Wacom Y", 0xFF0D0132: "Wacom Distance",
    0xFF0D005C: "Wacom Serial Hi", 0xFF0D0077: "Wacom Tool Type",
}


def usage_name(usage: int) -> str:
    """Short human name of an extended usage, e.g. ``"GD X"``, ``"Tip Switch"``,
    ``"Wacom Tip Switch"``, or ``"FF00:0001"`` when unknown."""
    page, uid = usage >> 16, usage & 0xFFFF
    name = _USAGE_NAMES.get(usage)
    if name is None and page == 0xFF0D and uid < 0x100:
        mirrored = _USAGE_NAMES.get(0x0D0000 | uid)  # FF0D mirrors the Digitizer page
        if mirrored:
            name = f"Wacom {mirrored}"
    if name is None and page == 0x09 and uid:
        name = f"Button {uid}"
    if name is None:
        return f"{page:04X}:{uid:04X}"
    return f"GD {name}" if page == 0x01 else name


_LENGTH_UNITS = {1: "cm", 3: "in"}
_ROTATION_UNITS = {2: "rad", 4: "deg"}


def unit_name(unit: int, exponent: int = 0) -> str:
    """Human form of a HID unit code, e.g. ``unit_name(0x11, -3) == "cm*1e-3"``.

    Only the system and length/rotation nibbles get names; anything else is shown as the
    raw code (e.g. ``"unit 0x33"``, the bogus "inch cubed" of Huion descriptors).
    """
    if unit == 0:
        return ""
    system = unit & 0xF
    rest = unit >> 4
    scale = f"*1e{exponent}" if exponent else ""
    if rest == 0x1 and system in _LENGTH_UNITS:
        return _LENGTH_UNITS[system] + scale
    if rest == 0x1 and system in _ROTATION_UNITS:
        return _ROTATION_UNITS[system] + scale
    return f"unit 0x{unit:x}" + (f" exp {exponent}" if exponent else "")


def length_in_mm(value: int, unit: int, exponent: int) -> float | None:
    """Physical ``value`` in millimetres when ``unit`` is a pure length (cm or inch), else None."""
    if unit >> 4 != 0x1 or (unit & 0xF) not in _LENGTH_UNITS:
        return None
    per_unit_mm = 10.0 if unit & 0xF == 1 else 25.4
    return value * per_unit_mm * (10.0 ** exponent)
