"""Parser of HID report descriptors (HID 1.11 §6.2.2), one phase per method: the items
(:func:`~sketchmo.app.tablet.items.iter_items`), the global state with Push/Pop, the local
state (usages, ranges, delimiters), then each main item (collections, and the fields that
make up the reports). The result is a :class:`~sketchmo.app.tablet.descriptor.ReportDescriptor`.
"""
from __future__ import annotations

from dataclasses import dataclass

from sketchmo.app.tablet.descriptor import Collection, Field, Report, ReportDescriptor
from sketchmo.app.tablet.errors import DescriptorError
from sketchmo.app.tablet.items import (
    ITEM_GLOBAL, ITEM_LOCAL, ITEM_LONG, ITEM_MAIN, REPORT_KINDS, Item, iter_items,
)
from sketchmo.app.tablet.usages import extended

__all__ = ["parse_descriptor", "DescriptorError"]

# Limits taken from the Linux HID core (drivers/hid/hid-core.c, include/linux/hid.h).
MAX_REPORT_SIZE_BITS = 256          # "invalid report_size" above this
MAX_REPORT_COUNT = 12288            # HID_MAX_USAGES
MAX_REPORT_BYTES = 16384            # HID_MAX_BUFFER_SIZE
MAX_PUSH_DEPTH = 4                  # HID_GLOBAL_STACK_SIZE
MAX_COLLECTION_DEPTH = 64           # far above any real device (kernel: 4, grown on demand)
MAX_USAGES_PER_ITEM = 12288         # HID_MAX_USAGES
MAX_REPORT_ID = 0xFF                # a report ID is one byte on the wire; 0 is reserved
REPORT_ID_BITS = 8                  # the report ID byte that leads each numbered report
#: Delimiter item data: open / close a set of alternative usages (§6.2.2.8).
DELIMITER_OPEN, DELIMITER_CLOSE = 1, 0
#: Largest Unit Exponent value that is the spec's 4-bit two's-complement nibble.
UNIT_EXPONENT_NIBBLE_MAX = 0x0F


# --- parser state -------------------------------------------------------------------------------

@dataclass(slots=True)
class _Globals:
    """The global state table (§6.2.2.7), saved and restored whole by Push/Pop."""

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
    # (e.g. hid-uclogic's generated ones: 55 fd) write a signed byte instead. Linux reads
    # both the same way.
    v = item.unsigned
    if v <= UNIT_EXPONENT_NIBBLE_MAX:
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

    def repage_trailing(self, page: int) -> None:
        """Give the current usage page to usages declared before a late Usage Page item.

        Usage Page is global and, read literally, applies to every usage of the coming main
        item; most descriptors set it first, but some (seen on Primax keyboards) declare it
        after the usages. Linux (hid_concatenate_last_usage_page) re-pages the trailing
        non-extended usages back to the last one that already has the current page; so do we.
        """
        for entry in reversed(self.usages):
            lo, hi, extended = entry
            if extended:
                continue
            if (lo >> 16) == page:
                break
            entry[0] = extended(page, lo)
            entry[1] = extended(page, hi)


def _complete_usage(value: int, size: int, page: int) -> tuple[int, bool]:
    """Extended usage for a Usage/Usage Min/Usage Max item of ``size`` data bytes."""
    if size == 4:  # a 32-bit usage carries its own page (HID 1.11 §6.2.2.8)
        return value, True
    return extended(page, value), False


class _Parser:
    """One pass over the items: global and local state, then each main item."""

    def __init__(self) -> None:
        self.g = _Globals()
        self.stack: list[_Globals] = []
        self.loc = _Locals()
        self.open_collections: list[Collection] = []
        self.collections: list[Collection] = []
        self.fields: list[Field] = []
        self.reports: dict[tuple[str, int], Report] = {}
        self.warnings: list[str] = []
        self.uses_ids = False
        self.fields_before_first_id = False

    def feed(self, it: Item) -> None:
        if it.kind == ITEM_LONG:
            self.warnings.append(f"byte {it.offset}: long item tag 0x{it.tag:02x} ignored (none are defined)")
        elif it.kind == ITEM_GLOBAL:
            self.global_item(it)
        elif it.kind == ITEM_LOCAL:
            self.local_item(it)
        elif it.kind == ITEM_MAIN:
            self.main_item(it)
        else:
            self.warnings.append(f"byte {it.offset}: reserved item type (tag 0x{it.tag:x}) ignored")

    # -- global items ------------------------------------------------------------------
    def global_item(self, it: Item) -> None:
        g, name = self.g, it.name
        if name == "Usage Page":
            g.usage_page = it.unsigned & 0xFFFF
            if it.size == 4 and it.unsigned > 0xFFFF:
                self.warnings.append(f"byte {it.offset}: usage page 0x{it.unsigned:x} truncated to 16 bits")
        elif name == "Logical Minimum":
            g.logical_min = it.signed
        elif name == "Logical Maximum":
            g.logical_max = it.signed if g.logical_min < 0 else it.unsigned
        elif name == "Physical Minimum":
            g.physical_min = it.signed
        elif name == "Physical Maximum":
            g.physical_max = it.signed if g.physical_min < 0 else it.unsigned
        elif name == "Unit Exponent":
            g.unit_exponent = _unit_exponent(it)
        elif name == "Unit":
            g.unit = it.unsigned
        elif name == "Report Size":
            g.report_size = self._bounded(it, "report size", "bits", MAX_REPORT_SIZE_BITS)
        elif name == "Report ID":
            self._report_id(it)
        elif name == "Report Count":
            g.report_count = self._bounded(it, "report count", "", MAX_REPORT_COUNT)
        elif name == "Push":
            if len(self.stack) >= MAX_PUSH_DEPTH:
                raise DescriptorError(f"byte {it.offset}: Push nested deeper than {MAX_PUSH_DEPTH}")
            self.stack.append(g.copy())
        elif name == "Pop":
            if not self.stack:
                raise DescriptorError(f"byte {it.offset}: Pop without Push")
            self.g = self.stack.pop()
        else:
            self.warnings.append(f"byte {it.offset}: reserved global tag 0x{it.tag:x} ignored")

    @staticmethod
    def _bounded(it: Item, what: str, unit: str, limit: int) -> int:
        value = it.unsigned
        if value > limit:
            raise DescriptorError(f"byte {it.offset}: {what} {value}{' ' + unit if unit else ''} is over {limit}")
        return value

    def _report_id(self, it: Item) -> None:
        rid = it.unsigned
        if rid == 0 or rid > MAX_REPORT_ID:
            raise DescriptorError(f"byte {it.offset}: report ID {rid} is invalid (must be 1..{MAX_REPORT_ID})")
        self.g.report_id = rid
        if not self.uses_ids and self.fields_before_first_id:
            self.warnings.append(f"byte {it.offset}: report ID declared after fields without one")
        self.uses_ids = True

    # -- local items -------------------------------------------------------------------
    def local_item(self, it: Item) -> None:
        loc, name, page = self.loc, it.name, self.g.usage_page
        if name == "Usage":
            if loc.accepting():
                u, ext = _complete_usage(it.unsigned, it.size, page)
                loc.add(u, u, ext)
                if loc.delimiter_depth:
                    loc.delimiter_first_done = True
        elif name == "Usage Minimum":
            loc.usage_min = _complete_usage(it.unsigned, it.size, page)
        elif name == "Usage Maximum":
            self._usage_range(it)
        elif name == "Delimiter":
            self._delimiter(it)
        elif name is None:
            self.warnings.append(f"byte {it.offset}: reserved local tag 0x{it.tag:x} ignored")
        # Designator and string indices are not needed to read reports.

    def _usage_range(self, it: Item) -> None:
        loc = self.loc
        hi, hi_ext = _complete_usage(it.unsigned, it.size, self.g.usage_page)
        if loc.usage_min is None:
            self.warnings.append(f"byte {it.offset}: Usage Maximum without Usage Minimum ignored")
            return
        lo, lo_ext = loc.usage_min
        loc.usage_min = None
        if (lo >> 16) != (hi >> 16):
            # Spec: both ends of a range must be on the same page; keep the page of the
            # minimum, as Linux does.
            self.warnings.append(f"byte {it.offset}: usage range crosses usage pages")
            hi = extended(lo >> 16, hi)
        if hi < lo:
            self.warnings.append(f"byte {it.offset}: Usage Maximum below Usage Minimum ignored")
            return
        if loc.accepting():
            loc.add(lo, hi, lo_ext or hi_ext)

    def _delimiter(self, it: Item) -> None:
        loc = self.loc
        if it.unsigned == DELIMITER_OPEN:
            loc.delimiter_depth += 1
            loc.delimiter_first_done = False
        elif it.unsigned == DELIMITER_CLOSE:
            if not loc.delimiter_depth:
                self.warnings.append(f"byte {it.offset}: Delimiter close without open")
            else:
                loc.delimiter_depth -= 1
        else:
            self.warnings.append(f"byte {it.offset}: Delimiter value {it.unsigned} ignored")

    # -- main items --------------------------------------------------------------------
    def main_item(self, it: Item) -> None:
        name = it.name
        if self.loc.usage_min is not None:
            self.warnings.append(f"byte {it.offset}: Usage Minimum without Usage Maximum ignored")
        self.loc.repage_trailing(self.g.usage_page)
        if name == "Collection":
            self._open_collection(it)
        elif name == "End Collection":
            if not self.open_collections:
                raise DescriptorError(f"byte {it.offset}: End Collection without Collection")
            self.open_collections.pop()
        elif name in REPORT_KINDS:
            self._add_field(it, REPORT_KINDS[name])
        else:
            self.warnings.append(f"byte {it.offset}: unknown main item tag 0x{it.tag:x} ignored")
        self.loc = _Locals()  # local items only apply to the next main item

    def _open_collection(self, it: Item) -> None:
        if len(self.open_collections) >= MAX_COLLECTION_DEPTH:
            raise DescriptorError(f"byte {it.offset}: collections nested deeper than {MAX_COLLECTION_DEPTH}")
        usage = self.loc.usages[0][0] if self.loc.usages else 0
        parent = self.open_collections[-1] if self.open_collections else None
        c = Collection(kind=it.unsigned & 0xFF, usage=usage, parent=parent,
                       depth=len(self.open_collections), offset=it.offset)
        self.collections.append(c)
        self.open_collections.append(c)

    def _add_field(self, it: Item, kind: str) -> None:
        g = self.g
        if not self.uses_ids:
            self.fields_before_first_id = True
        key = (kind, g.report_id)
        rep = self.reports.get(key)
        if rep is None:
            rep = self.reports[key] = Report(kind, g.report_id, [], REPORT_ID_BITS if g.report_id else 0)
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
            usage_ranges=tuple((lo, hi) for lo, hi, _ in self.loc.usages),
            logical_min=g.logical_min, logical_max=g.logical_max,
            physical_min=phys_min, physical_max=phys_max,
            unit=g.unit, unit_exponent=g.unit_exponent,
            collection=self.open_collections[-1] if self.open_collections else None,
            item_offset=it.offset,
        )
        rep.fields.append(f)
        rep.bit_length += nbits
        self.fields.append(f)

    # -- end ---------------------------------------------------------------------------
    def finish(self, raw: bytes, items: list[Item]) -> "ReportDescriptor":
        if self.open_collections:
            self.warnings.append(f"{len(self.open_collections)} collection(s) not closed at the end")
        if self.stack:
            self.warnings.append(f"{len(self.stack)} Push without Pop at the end")
        return ReportDescriptor(raw, items, self.collections, self.fields, self.reports,
                                self.uses_ids, self.warnings)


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
    parser = _Parser()
    for it in items:
        parser.feed(it)
    return parser.finish(raw, items)
