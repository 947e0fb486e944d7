"""Report-descriptor items (HID 1.11 §5.8, §6.2.2): splitting bytes into items, the item
tags by name, and the main-item data bits.

Like hid-tools, code names an item by its tag's name (``"Logical Minimum"``), from the
tables here, never by a bare tag number.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

from sketchmo.app.tablet.errors import DescriptorError

__all__ = ["Item", "iter_items", "ITEM_MAIN", "ITEM_GLOBAL", "ITEM_LOCAL",
           "ITEM_RESERVED", "ITEM_LONG", "MAIN_TAGS", "GLOBAL_TAGS", "LOCAL_TAGS",
           "REPORT_KINDS", "COLLECTION_KINDS", "FLAG_CONSTANT", "FLAG_VARIABLE", "FLAG_RELATIVE",
           "FLAG_NULL_STATE"]

ITEM_MAIN, ITEM_GLOBAL, ITEM_LOCAL, ITEM_RESERVED, ITEM_LONG = "main", "global", "local", "reserved", "long"
#: bType (bits 2-3 of a short item's prefix) -> item kind.
ITEM_KINDS = (ITEM_MAIN, ITEM_GLOBAL, ITEM_LOCAL, ITEM_RESERVED)
#: bSize (bits 0-1 of the prefix) -> data bytes; 3 means 4.
SHORT_ITEM_DATA_SIZES = (0, 1, 2, 4)
#: A long item: prefix FE, then bDataSize, bLongItemTag, data (§6.2.2.3).
LONG_ITEM_PREFIX = 0xFE
LONG_ITEM_HEADER_BYTES = 3

#: Main item tags (§6.2.2.4).
MAIN_TAGS = {0x8: "Input", 0x9: "Output", 0xB: "Feature", 0xA: "Collection",
             0xC: "End Collection"}
#: Global item tags (§6.2.2.7).
GLOBAL_TAGS = {0x0: "Usage Page", 0x1: "Logical Minimum", 0x2: "Logical Maximum",
               0x3: "Physical Minimum", 0x4: "Physical Maximum", 0x5: "Unit Exponent",
               0x6: "Unit", 0x7: "Report Size", 0x8: "Report ID", 0x9: "Report Count",
               0xA: "Push", 0xB: "Pop"}
#: Local item tags (§6.2.2.8).
LOCAL_TAGS = {0x0: "Usage", 0x1: "Usage Minimum", 0x2: "Usage Maximum",
              0x3: "Designator Index", 0x4: "Designator Minimum", 0x5: "Designator Maximum",
              0x7: "String Index", 0x8: "String Minimum", 0x9: "String Maximum",
              0xA: "Delimiter"}
_TAGS_BY_KIND = {ITEM_MAIN: MAIN_TAGS, ITEM_GLOBAL: GLOBAL_TAGS, ITEM_LOCAL: LOCAL_TAGS}

#: The main items that declare report data, and the report kind they belong to.
REPORT_KINDS = {"Input": "input", "Output": "output", "Feature": "feature"}

#: Collection types (§6.2.2.6); 0x80..0xFF are vendor-defined.
COLLECTION_KINDS = {0: "physical", 1: "application", 2: "logical", 3: "report",
                    4: "named array", 5: "usage switch", 6: "usage modifier"}
COLLECTION_VENDOR_FIRST = 0x80

# Main-item data bits of Input/Output/Feature (§6.2.2.5); only these change how a field
# is read (wrap, linearity, preferred state, volatility and buffered bytes do not).
FLAG_CONSTANT = 0x001
FLAG_VARIABLE = 0x002
FLAG_RELATIVE = 0x004
FLAG_NULL_STATE = 0x040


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
    def name(self) -> str | None:
        """The tag's name (``"Usage Page"``, ``"Input"``, …), None for an unknown tag."""
        return _TAGS_BY_KIND.get(self.kind, {}).get(self.tag)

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
        if prefix == LONG_ITEM_PREFIX:
            if i + LONG_ITEM_HEADER_BYTES > n:
                raise DescriptorError(f"byte {i}: long item header truncated")
            size, tag = data[i + 1], data[i + 2]
            start = i + LONG_ITEM_HEADER_BYTES
            if start + size > n:
                raise DescriptorError(f"byte {i}: long item needs {size} data bytes, {n - start} left")
            yield Item(i, ITEM_LONG, tag, data[start:start + size])
            i = start + size
            continue
        size = SHORT_ITEM_DATA_SIZES[prefix & 0x3]
        kind = ITEM_KINDS[(prefix >> 2) & 0x3]
        if i + 1 + size > n:
            raise DescriptorError(
                f"byte {i}: item 0x{prefix:02x} needs {size} data bytes, {n - i - 1} left")
        yield Item(i, kind, prefix >> 4, data[i + 1:i + 1 + size])
        i += 1 + size
