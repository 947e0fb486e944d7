"""Named HID usage pages, usages and units, and their short human names.

Tables, not bare numbers (the habit of the kernel HID maintainers' hid-tools, whose
``hidtools.hut`` maps page -> usage id -> name): code says ``usage_of(PAGE_DIGITIZER,
"Tip Switch")`` and gets the extended usage ``0x000D0042``. Names follow the HID Usage
Tables 1.5; Wacom's vendor page 0xFF0D is named after hid-tools' ``ff0d_wacom.hut``.

An *extended usage* is the 32-bit value ``page << 16 | usage id``.
"""
from __future__ import annotations

__all__ = ["PAGE_GENERIC_DESKTOP", "PAGE_BUTTON", "PAGE_DIGITIZER", "PAGE_WACOM",
           "WACOM_MIRROR_LIMIT", "USAGE_NAMES", "extended", "usage_of", "usage_name",
           "unit_name", "length_in_mm"]

PAGE_GENERIC_DESKTOP = 0x01
PAGE_BUTTON = 0x09
PAGE_DIGITIZER = 0x0D
#: Wacom's vendor page: ids below :data:`WACOM_MIRROR_LIMIT` mirror the Digitizer page.
PAGE_WACOM = 0xFF0D
WACOM_MIRROR_LIMIT = 0x100

#: page -> usage id -> name, for the usages a pen tablet's descriptor uses.
USAGE_NAMES: dict[int, dict[int, str]] = {
    PAGE_GENERIC_DESKTOP: {
        0x01: "Pointer", 0x02: "Mouse", 0x06: "Keyboard", 0x07: "Keypad", 0x30: "X", 0x31: "Y",
        0x32: "Z", 0x38: "Wheel",
    },
    PAGE_DIGITIZER: {
        0x01: "Digitizer", 0x02: "Pen", 0x04: "Touch Screen", 0x05: "Touch Pad", 0x20: "Stylus",
        0x22: "Finger", 0x30: "Tip Pressure", 0x32: "In Range", 0x36: "Quality",
        0x39: "Tablet Function Keys", 0x3C: "Invert", 0x3D: "X Tilt", 0x3E: "Y Tilt",
        0x41: "Twist", 0x42: "Tip Switch", 0x43: "Secondary Tip Switch", 0x44: "Barrel Switch",
        0x45: "Eraser", 0x46: "Tablet Pick", 0x51: "Contact Identifier", 0x54: "Contact Count",
        0x56: "Scan Time", 0x5A: "Secondary Barrel Switch", 0x5B: "Transducer Serial",
    },
    # Only where FF0D differs from the Digitizer page (the rest is mirrored).
    PAGE_WACOM: {
        0x36: "Sense", 0x5C: "Serial Hi", 0x77: "Tool Type", 0x130: "X", 0x131: "Y",
        0x132: "Distance",
    },
}

_IDS_BY_NAME = {page: {name: uid for uid, name in names.items()} for page, names in USAGE_NAMES.items()}

#: What a page's names are shown with (GD X, Wacom Tip Switch).
_NAME_PREFIX = {PAGE_GENERIC_DESKTOP: "GD ", PAGE_WACOM: "Wacom "}


def extended(page: int, usage_id: int) -> int:
    """The extended usage ``page << 16 | usage_id``."""
    return (page & 0xFFFF) << 16 | (usage_id & 0xFFFF)


def usage_of(page: int, name: str) -> int:
    """Extended usage of a named usage, e.g. ``usage_of(PAGE_GENERIC_DESKTOP, "X") == 0x00010030``.

    Raises
    ------
    KeyError
        The page has no usage of that name (a typo in code, caught at import time).
    """
    if page == PAGE_WACOM and name not in _IDS_BY_NAME[PAGE_WACOM]:
        return extended(page, _IDS_BY_NAME[PAGE_DIGITIZER][name])
    return extended(page, _IDS_BY_NAME[page][name])


def usage_name(usage: int) -> str:
    """Short human name of an extended usage, e.g. ``"GD X"``, ``"Tip Switch"``,
    ``"Wacom Tip Switch"``, ``"Button 3"``, or ``"FF00:0001"`` when unknown."""
    page, uid = usage >> 16, usage & 0xFFFF
    name = USAGE_NAMES.get(page, {}).get(uid)
    if name is None and page == PAGE_WACOM and uid < WACOM_MIRROR_LIMIT:
        name = USAGE_NAMES[PAGE_DIGITIZER].get(uid)
    if name is None and page == PAGE_BUTTON and uid:
        return f"Button {uid}"
    if name is None:
        return f"{page:04X}:{uid:04X}"
    return _NAME_PREFIX.get(page, "") + name


# --- units (HID 1.11 §6.2.2.7) ----------------------------------------------------------------
# A unit code is nibbles: system, then the exponent of length, mass, time, … A plain length
# is "length exponent 1, nothing else"; rotation systems use the same nibble for angles.

UNIT_LENGTH_ONLY = 0x1            # the unit code above the system nibble for a pure length
_LENGTH_SYSTEMS = {1: "cm", 3: "in"}            # SI linear, English linear
_ROTATION_SYSTEMS = {2: "rad", 4: "deg"}        # SI rotation, English rotation
_MM_PER_LENGTH_UNIT = {1: 10.0, 3: 25.4}


def unit_name(unit: int, exponent: int = 0) -> str:
    """Human form of a HID unit code, e.g. ``unit_name(0x11, -3) == "cm*1e-3"``.

    Only the system and length/rotation nibbles get names; anything else is shown as the
    raw code (e.g. ``"unit 0x33"``, the bogus "inch cubed" of Huion descriptors).
    """
    if unit == 0:
        return ""
    system, rest = unit & 0xF, unit >> 4
    scale = f"*1e{exponent}" if exponent else ""
    if rest == UNIT_LENGTH_ONLY and system in _LENGTH_SYSTEMS:
        return _LENGTH_SYSTEMS[system] + scale
    if rest == UNIT_LENGTH_ONLY and system in _ROTATION_SYSTEMS:
        return _ROTATION_SYSTEMS[system] + scale
    return f"unit 0x{unit:x}" + (f" exp {exponent}" if exponent else "")


#: The widest unit exponent a descriptor can mean: a signed byte (hid-uclogic's generated
#: descriptors write one instead of the spec's nibble). A wider item is garbage.
UNIT_EXPONENT_LIMIT = 127


def length_in_mm(value: int, unit: int, exponent: int) -> float | None:
    """Physical ``value`` in millimetres when ``unit`` is a pure length (cm or inch) and
    ``exponent`` one a descriptor can mean, else None (the size is unknown)."""
    system = unit & 0xF
    if (unit >> 4 != UNIT_LENGTH_ONLY or system not in _LENGTH_SYSTEMS
            or abs(exponent) > UNIT_EXPONENT_LIMIT):
        return None
    return value * _MM_PER_LENGTH_UNIT[system] * (10.0 ** exponent)
