"""Finding tablets: HID interfaces as hidapi enumerates them, classified (pen digitizer,
known vendor), grouped per physical device, and the messages about access rights.

No hidapi import: the backend is passed in (:mod:`sketchmo.app.tablet.backend`).
"""
from __future__ import annotations

import errno
import os
import sys
from dataclasses import dataclass, field
from typing import Any, Iterable

from sketchmo.app.tablet.backend import Backend
from sketchmo.app.tablet.errors import NoPenReport
from sketchmo.app.tablet.layout import find_pen_layouts, is_pen_application
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.quirks import USB_ID_MAX, QuirksTable, make_decoder, matches_full_mode
from sketchmo.app.tablet.usages import PAGE_DIGITIZER, PAGE_WACOM, USAGE_NAMES

__all__ = ["DeviceInfo", "list_devices", "find_tablet", "udev_rule", "permission_message",
           "parse_device_setting", "is_permission_error", "UDEV_RULE_FILE"]

#: Where the udev rule goes (Linux).
UDEV_RULE_FILE = "/etc/udev/rules.d/70-sketchmo-tablets.rules"


@dataclass
class DeviceInfo:
    """One HID interface (top-level collection) as hidapi enumerates it, classified.

    Attributes
    ----------
    path : bytes
    vendor_id, product_id, interface, usage_page, usage : int
    manufacturer, product, serial : str
    pen_application : bool
        The top collection is a Digitizer/Pen (page 0x0D or Wacom's 0xFF0D).
    known_vendor : bool
        The vendor is in the quirks table.
    quirks_name : str
    reasons : list of str
        Why it looks (or does not look) like a pen, for ``sketchmo tablet list``.
    """

    path: bytes
    vendor_id: int
    product_id: int
    interface: int = -1
    usage_page: int = 0
    usage: int = 0
    manufacturer: str = ""
    product: str = ""
    serial: str = ""
    pen_application: bool = False
    known_vendor: bool = False
    quirks_name: str = ""
    reasons: list[str] = field(default_factory=list)

    @property
    def vid_pid(self) -> str:
        return f"{self.vendor_id:04x}:{self.product_id:04x}"

    @property
    def looks_like_pen(self) -> bool:
        return self.pen_application or self.known_vendor

    @property
    def display_name(self) -> str:
        name = self.quirks_name or " ".join(x for x in (self.manufacturer, self.product) if x)
        return name or f"HID device {self.vid_pid}"

    @property
    def path_text(self) -> str:
        return self.path.decode("utf-8", "replace") if isinstance(self.path, bytes) else str(self.path)

    def physical_key(self) -> tuple:
        """Identifies the physical device the interface belongs to."""
        return (self.vendor_id, self.product_id, self.serial, _usb_device_of(self.path_text))

    def as_dict(self) -> dict[str, Any]:
        return {"path": self.path_text, "vendor_id": f"{self.vendor_id:04x}",
                "product_id": f"{self.product_id:04x}", "interface": self.interface,
                "usage_page": f"{self.usage_page:04x}", "usage": f"{self.usage:04x}",
                "manufacturer": self.manufacturer, "product": self.product,
                "name": self.display_name, "looks_like_pen": self.looks_like_pen,
                "reasons": list(self.reasons)}


def _usb_device_of(path: str) -> str:
    """The USB device (not interface) a hidapi path belongs to, "" when unknown."""
    if path.startswith("/dev/hidraw"):  # hidraw: /sys/class/hidraw/N/device -> …/1-2/1-2:1.0/0003:…
        try:
            real = os.path.realpath(f"/sys/class/hidraw/{os.path.basename(path)}/device")
            return os.path.dirname(os.path.dirname(real))
        except OSError:
            return ""
    if ":" in path and "-" in path.split(":")[0]:  # libusb: "bus-ports:config.interface"
        return path.split(":")[0]
    return ""


def _info_from(raw: dict[str, Any], quirks: QuirksTable) -> DeviceInfo:
    info = DeviceInfo(
        path=raw.get("path") or b"", vendor_id=int(raw.get("vendor_id") or 0),
        product_id=int(raw.get("product_id") or 0), interface=int(raw.get("interface_number", -1)),
        usage_page=int(raw.get("usage_page") or 0), usage=int(raw.get("usage") or 0),
        manufacturer=raw.get("manufacturer_string") or "", product=raw.get("product_string") or "",
        serial=raw.get("serial_number") or "",
    )
    q = quirks.for_device(info.vendor_id, info.product_id)
    info.known_vendor = q.known_vendor
    info.quirks_name = q.name
    info.pen_application = is_pen_application(info.usage_page, info.usage)
    if info.pen_application:
        kind = USAGE_NAMES[PAGE_DIGITIZER].get(info.usage, f"usage {info.usage:#x}")
        page = "Wacom vendor page FF0D" if info.usage_page == PAGE_WACOM else "Digitizer page 0D"
        info.reasons.append(f"top collection is {kind} on the {page}")
    elif info.usage_page or info.usage:
        info.reasons.append(f"top collection {info.usage_page:04X}:{info.usage:04X} is not a pen digitizer")
    if info.known_vendor:
        info.reasons.append(f"vendor {info.vendor_id:04x} is in the quirks table"
                            + (f" ({q.name})" if q.name else ""))
    return info


def list_devices(backend: Backend, quirks: QuirksTable, probe: bool = False) -> list[DeviceInfo]:
    """Enumerate HID interfaces and classify them.

    Parameters
    ----------
    probe : bool
        Also open pen-looking interfaces to read their descriptors (adds a reason:
        the pen report found, none, or why it could not be opened).
    """
    infos = [_info_from(raw, quirks) for raw in backend.enumerate()]
    # hidapi lists one entry per top-level collection; keep one per path for probing.
    if probe:
        seen: dict[bytes, list[str]] = {}
        for info in infos:
            if not info.looks_like_pen:
                continue
            if info.path not in seen:
                seen[info.path] = _probe(backend, info, quirks)
            info.reasons.extend(seen[info.path])
    return infos


def _probe(backend: Backend, info: DeviceInfo, quirks: QuirksTable) -> list[str]:
    dev = backend.new_device()
    try:
        dev.open_path(info.path)
    except (OSError, ValueError) as exc:
        if is_permission_error(exc, info.path_text):
            return [f"cannot open: {permission_message(info, backend.name, fallback='')}"]
        return [f"cannot open: {exc}"]
    try:
        raw = bytes(dev.get_report_descriptor())
        desc = parse_descriptor(raw)
        layouts = find_pen_layouts(desc)
        if layouts:
            return [f"descriptor: pen report 0x{lay.report_id:02x} ({lay.report_length} bytes, "
                    f"x_max {lay.x_max}, y_max {lay.y_max}, pressure_max {lay.pressure_max})"
                    for lay in layouts]
        q = quirks.for_device(info.vendor_id, info.product_id)
        try:
            dec = make_decoder(desc, q)
            when = " once switched to full mode" if q.full_mode and matches_full_mode(desc, q.full_mode) else ""
            return [f"descriptor declares no pen report; the quirks' {dec.name} decoder reads it{when}"]
        except NoPenReport:
            return ["descriptor: no pen report"]
    except (OSError, ValueError) as exc:  # DescriptorError is a ValueError
        return [f"descriptor unreadable: {exc}"]
    finally:
        dev.close()


def is_permission_error(exc: BaseException, path: str) -> bool:
    if isinstance(exc, PermissionError) or getattr(exc, "errno", None) in (errno.EACCES, errno.EPERM):
        return True
    # hidapi says only "open failed": ask the node itself.
    node = path if path.startswith("/dev/") else _usb_node(path)
    if node and os.path.exists(node):
        try:
            with open(node, "rb"):
                pass
        except PermissionError:
            return True
        except OSError:
            return False
    return False


def _usb_node(path: str) -> str | None:
    """/dev/bus/usb/BBB/DDD for a libusb hidapi path ("1-2:1.0"), when sysfs knows it."""
    dev = _usb_device_of(path)
    if not dev:
        return None
    base = dev if dev.startswith("/") else f"/sys/bus/usb/devices/{dev}"
    try:
        with open(f"{base}/busnum") as b, open(f"{base}/devnum") as d:
            return f"/dev/bus/usb/{int(b.read()):03d}/{int(d.read()):03d}"
    except (OSError, ValueError):
        return None


def udev_rule(vendor_id: int, backend_name: str = "hidraw") -> str:
    """The udev rule line giving the logged-in user access to a vendor's tablets."""
    subsystem = 'KERNEL=="hidraw*"' if backend_name == "hidraw" else 'SUBSYSTEM=="usb"'
    return f'{subsystem}, ATTRS{{idVendor}}=="{vendor_id:04x}", TAG+="uaccess"'


def permission_message(info: DeviceInfo, backend_name: str, fallback: str = "; using the mouse") -> str:
    """One line telling the user how to grant access (then ``fallback``)."""
    name = f"{info.display_name} ({info.path_text})"
    if sys.platform == "darwin":
        return (f"no permission to open {name}: allow Input Monitoring for this app in System "
                f"Settings > Privacy & Security{fallback}")
    if sys.platform.startswith("linux"):
        rule = udev_rule(info.vendor_id, backend_name)
        return (f"no permission to open {name}: run  echo '{rule}' | sudo tee {UDEV_RULE_FILE} "
                f"&& sudo udevadm control --reload && sudo udevadm trigger  then re-plug the "
                f"tablet{fallback}")
    return f"no permission to open {name}{fallback}"


def parse_device_setting(text: str) -> tuple[str, tuple[int, int] | None]:
    """``[tablet] device``: ``""`` (auto), ``"mouse"``, or ``"VID:PID"`` in hex.

    Returns
    -------
    (mode, ids)
        mode is ``"auto"``, ``"mouse"`` or ``"forced"``.

    Raises
    ------
    ValueError
        Anything else (one-line message).
    """
    text = (text or "").strip().lower()
    if not text or text == "auto":
        return "auto", None
    if text == "mouse":
        return "mouse", None
    parts = text.split(":")
    try:
        if len(parts) == 2:
            vid, pid = int(parts[0], 16), int(parts[1], 16)
            if 0 <= vid <= USB_ID_MAX and 0 <= pid <= USB_ID_MAX:
                return "forced", (vid, pid)
    except ValueError:
        pass
    raise ValueError(f"[tablet] device must be \"\", \"mouse\" or \"VID:PID\" in hex, not {text!r}")


def find_tablet(infos: Iterable[DeviceInfo], forced: tuple[int, int] | None = None) -> list[list[DeviceInfo]]:
    """Candidate tablets, best first, each as the list of its interfaces.

    With ``forced`` (VID, PID) only that device counts, pen-looking or not. Otherwise a
    device counts when one of its interfaces is a pen digitizer or its vendor is in the
    quirks table; devices with a digitizer collection come first.
    """
    groups: dict[tuple, list[DeviceInfo]] = {}
    for info in infos:
        groups.setdefault(info.physical_key(), []).append(info)
    out = []
    for members in groups.values():
        if forced is not None:
            if (members[0].vendor_id, members[0].product_id) == forced:
                out.append(members)
        elif any(m.looks_like_pen for m in members):
            out.append(members)
    # Digitizer collections first; within a device, digitizer interfaces first.
    out.sort(key=lambda ms: not any(m.pen_application for m in ms))
    return [sorted(ms, key=lambda m: not m.pen_application) for ms in out]
