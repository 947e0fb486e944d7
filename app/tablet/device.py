"""Pen tablets through hidapi: discovery, opening with quirks, a reader thread, hot-plug,
and the mouse fallback.

The GUI makes one :class:`TabletInput` and, every frame, calls ``poll(mouse)`` to get the
stroke events of that frame (``{"type", "t", "x", "y", "p"}`` dicts in canvas pixels) and
reads ``device_name`` (tablet name or ``"mouse"``) and ``message`` (a one-line status for
the user, or None) for the status bar.

- A background thread owns the device: it scans for a tablet every
  ``[tablet] rescan_interval_s``, opens it (descriptor, quirks, init reports), reads
  reports into a queue, and on a read error (unplugged) reports the loss and goes back to
  scanning. So unplugging mid-stroke ends the stroke at its last point and falls back to
  the mouse; plugging in again resumes the tablet.
- hidapi is imported lazily: without the package or its shared library the app runs on
  the mouse, with one message saying why.
- A device hidapi cannot open for lack of permission gives one message on how to grant it
  (a udev rule on Linux), then the mouse.

Backends (``[tablet] backend``): ``"hidraw"`` (Linux: cython-hidapi's hidraw module; the
kernel drivers stay bound, so hid-uclogic and wacom do their mode switches, but indexed
strings cannot be read), ``"hid"`` (the default module: libusb on Linux, which detaches
the kernel driver but can read Huion's string descriptor 200; native elsewhere), or
``"auto"`` (hidraw on Linux, else hid).

Tests drive all of this with a fake backend whose device objects replay real recorded
reports (see tests/test_tablet_device.py): the backend and clock are constructor
arguments, nothing else is stubbed.
"""
from __future__ import annotations

import dataclasses
import errno
import importlib
import os
import queue
import sys
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Protocol

from sketchmo.app.tablet.descriptor import ReportDescriptor, parse_descriptor
from sketchmo.app.tablet.pen import (
    CanvasMapping, HuionParameters, NoPenReport, PenDecoder, PenError, QuirksTable,
    StrokeBuilder, TabletQuirks, find_pen_layouts, is_pen_application, load_quirks,
    make_decoder, matches_full_mode, parse_huion_parameter_block,
)

__all__ = ["Backend", "DeviceInfo", "OpenTablet", "TabletInput", "TabletOpenError",
           "load_backend", "list_devices", "open_tablet", "find_tablet", "udev_rule",
           "parse_device_setting"]

#: Where the udev rule goes (Linux).
UDEV_RULE_FILE = "/etc/udev/rules.d/70-sketchmo-tablets.rules"


# --- backend ------------------------------------------------------------------------------

class HidDevice(Protocol):
    """The part of cython-hidapi's ``hid.device`` used here (a fake offers the same)."""

    def open_path(self, path: bytes) -> None: ...
    def get_report_descriptor(self, max_length: int = 4096) -> list[int]: ...
    def read(self, max_length: int, timeout_ms: int = 0) -> list[int]: ...
    def write(self, buff: Any) -> int: ...
    def send_feature_report(self, buff: Any) -> int: ...
    def get_indexed_string(self, index: int) -> str: ...
    def close(self) -> None: ...


@dataclass
class Backend:
    """A hidapi module (or a stand-in with the same two entry points).

    Attributes
    ----------
    name : str
        ``"hidraw"``, ``"hid"``, or a fake's name.
    enumerate : callable
        ``() -> list of dict`` with hidapi's keys (path, vendor_id, product_id, …).
    new_device : callable
        ``() -> HidDevice``.
    """

    name: str
    enumerate: Callable[[], list[dict[str, Any]]]
    new_device: Callable[[], HidDevice]

    @classmethod
    def from_module(cls, module: Any, name: str) -> "Backend":
        return cls(name, lambda: list(module.enumerate()), module.device)


def load_backend(choice: str = "auto") -> tuple[Backend | None, str]:
    """Import hidapi.

    Parameters
    ----------
    choice : str
        ``"auto"``, ``"hidraw"`` or ``"hid"``.

    Returns
    -------
    (Backend or None, str)
        The backend, or None and a one-line reason (package or library missing).
    """
    if choice not in ("auto", "hidraw", "hid"):
        return None, f"[tablet] backend must be \"auto\", \"hidraw\" or \"hid\", not {choice!r}"
    order = {"auto": ["hidraw", "hid"] if sys.platform.startswith("linux") else ["hid"],
             "hidraw": ["hidraw"], "hid": ["hid"]}[choice]
    reasons = []
    for name in order:
        try:
            module = importlib.import_module(name)
        except (ImportError, OSError) as exc:  # no package, or its shared library is missing
            reasons.append(f"{name}: {exc}")
            continue
        if not (hasattr(module, "enumerate") and hasattr(module, "device")):
            reasons.append(f"{name}: not cython-hidapi (pip install hidapi)")
            continue
        return Backend.from_module(module, name), ""
    return None, "hidapi is not usable (" + "; ".join(reasons) + ")"


# --- discovery ----------------------------------------------------------------------------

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
        kind = {0x01: "Digitizer", 0x02: "Pen"}.get(info.usage, f"usage {info.usage:#x}")
        page = "Wacom vendor page FF0D" if info.usage_page == 0xFF0D else "Digitizer page 0D"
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
        if _is_permission_error(exc, info.path_text):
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


def _is_permission_error(exc: BaseException, path: str) -> bool:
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
            if 0 <= vid <= 0xFFFF and 0 <= pid <= 0xFFFF:
                return "forced", (vid, pid)
    except ValueError:
        pass
    raise ValueError(f"[tablet] device must be \"\", \"mouse\" or \"VID:PID\" in hex, not {text!r}")


# --- opening ----------------------------------------------------------------------------

class TabletOpenError(Exception):
    """A tablet was found but cannot be used; ``str()`` is one line for the user.

    Attributes
    ----------
    permission : bool
        The cause is missing access rights.
    """

    def __init__(self, message: str, permission: bool = False) -> None:
        super().__init__(message)
        self.permission = permission


@dataclass
class OpenTablet:
    """A tablet opened and initialised, ready to read.

    Attributes
    ----------
    name : str
    info : DeviceInfo
        The interface being read.
    device : HidDevice
    descriptor : bytes
    decoder : PenDecoder
    read_size : int
        Bytes asked for per read (the largest input report).
    notes : list of str
        One-line remarks for the user (e.g. compat mode, an init report that failed).
    """

    name: str
    info: DeviceInfo
    device: HidDevice
    descriptor: bytes
    decoder: PenDecoder
    read_size: int
    notes: list[str] = field(default_factory=list)

    def read(self, timeout_ms: int) -> bytes:
        """One report, or b"" on timeout.

        Raises
        ------
        OSError
            The device went away (hidapi raises IOError, an OSError).
        """
        data = self.device.read(self.read_size, timeout_ms)
        if data is None:  # some hidapi builds return None instead of raising
            raise OSError("read failed")
        return bytes(data)

    def close(self) -> None:
        try:
            self.device.close()
        except Exception:  # closing a vanished device may fail; nothing to do about it
            pass


@dataclass
class _Opened:
    info: DeviceInfo
    device: HidDevice
    raw: bytes
    desc: ReportDescriptor


def _largest_input(desc: ReportDescriptor) -> int:
    return max([r.byte_length for r in desc.input_reports()] + [64])


def open_tablet(backend: Backend, interfaces: list[DeviceInfo], quirks: QuirksTable) -> OpenTablet:
    """Open the best pen interface of one physical tablet and initialise it.

    Steps: open every interface and parse its descriptor; build a decoder for each (the
    descriptor's pen report, or a per-model decoder from the quirks); if the quirks give a
    Huion-style full mode and the vendor interface is there, read the switching string
    (with hidraw this fails: compat mode, and a note says so); send the init reports the
    quirks ask for; keep the interface with the highest resolution.

    Raises
    ------
    TabletOpenError
        No interface can be opened (``permission`` set when access was denied), or none
        carries pen reports.
    """
    if not interfaces:
        raise TabletOpenError("no interfaces to open")
    first = interfaces[0]
    q = quirks.for_device(first.vendor_id, first.product_id)
    name = q.name or first.display_name
    opened: list[_Opened] = []
    errors: list[str] = []
    denied: DeviceInfo | None = None
    seen_paths: set = set()
    for info in interfaces:
        if info.path in seen_paths:
            continue
        seen_paths.add(info.path)
        dev = backend.new_device()
        try:
            dev.open_path(info.path)
        except (OSError, ValueError) as exc:
            if _is_permission_error(exc, info.path_text):
                denied = denied or info
            errors.append(f"{info.path_text}: {exc}")
            continue
        try:
            raw = bytes(dev.get_report_descriptor())
            opened.append(_Opened(info, dev, raw, parse_descriptor(raw)))
        except (OSError, ValueError) as exc:
            errors.append(f"{info.path_text}: descriptor unreadable ({exc})")
            _close_quietly(dev)
    if not opened:
        if denied is not None:
            raise TabletOpenError(permission_message(denied, backend.name), permission=True)
        raise TabletOpenError(f"cannot open {name}: " + "; ".join(errors))

    notes: list[str] = []
    candidates: list[tuple[_Opened, PenDecoder]] = []
    full_mode_iface: _Opened | None = None
    for o in opened:
        try:
            candidates.append((o, make_decoder(o.desc, _without_full_mode(q))))
        except NoPenReport:
            if q.full_mode and matches_full_mode(o.desc, q.full_mode):
                full_mode_iface = o

    if full_mode_iface is not None:
        params = _read_full_mode_parameters(full_mode_iface, q, notes, backend.name)
        if params is not None:
            try:
                candidates.append((full_mode_iface, make_decoder(full_mode_iface.desc, q, full_mode=params)))
            except NoPenReport as exc:
                notes.append(str(exc))

    if not candidates:
        for o in opened:
            _close_quietly(o.device)
        raise TabletOpenError(f"{name}: no interface carries pen reports")
    # Highest resolution wins: in full mode the compat interface goes quiet.
    best, decoder = max(candidates, key=lambda c: c[1].x_max * c[1].y_max)
    if q.init_send:
        _send_init(best, opened, q, notes, backend)
    for o in opened:
        if o is not best:
            _close_quietly(o.device)
    return OpenTablet(name, best.info, best.device, best.raw, decoder, _largest_input(best.desc), notes)


def _without_full_mode(q: TabletQuirks) -> TabletQuirks:
    # The vendor interface must only be decoded once the switch has been confirmed.
    return dataclasses.replace(q, full_mode=None)


def _read_full_mode_parameters(o: _Opened, q: TabletQuirks, notes: list[str],
                               backend_name: str) -> HuionParameters | None:
    index = int(q.full_mode.get("string_index", 200))
    try:
        text = o.device.get_indexed_string(index)
    except (OSError, ValueError, AttributeError) as exc:
        notes.append(f"{q.name or 'tablet'}: full mode needs USB string descriptor {index}, which "
                     f"the {backend_name} backend cannot read ({exc}); using compat mode "
                     f"(coordinates scaled by the firmware). For full resolution let the kernel's "
                     f"hid-uclogic driver bind, or set [tablet] backend = \"hid\"")
        return None
    try:
        return parse_huion_parameter_block(b"\x00\x03" + str(text).encode("utf-16-le", "surrogatepass"))
    except PenError as exc:
        notes.append(f"{q.name or 'tablet'}: string descriptor {index} is not a parameter block "
                     f"({exc}); using compat mode")
        return None


def _send_init(best: _Opened, opened: list[_Opened], q: TabletQuirks, notes: list[str],
               backend: Backend) -> None:
    declared_features = {rid for (kind, rid) in best.desc.reports if kind == "feature"}
    for report in q.init_feature_reports:
        if report[0] not in declared_features:
            continue  # never send a report the device does not declare
        try:
            best.device.send_feature_report(list(report))
        except (OSError, ValueError) as exc:
            notes.append(f"{q.name}: init feature report {report.hex(' ')} failed ({exc})")
    if not q.init_output_reports:
        return
    target = next((o for o in opened if any(c.usage >> 16 == q.init_output_usage_page
                                             for c in o.desc.top_level_collections)), None)
    if target is None:
        notes.append(f"{q.name}: no interface on page {q.init_output_usage_page:#06x} for the init report")
        return
    for report in q.init_output_reports:
        try:
            target.device.write(list(report))
        except (OSError, ValueError) as exc:
            notes.append(f"{q.name}: init output report failed ({exc})")


def _close_quietly(dev: HidDevice) -> None:
    try:
        dev.close()
    except Exception:  # a half-open device may refuse; nothing to recover
        pass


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


# --- the GUI-facing input -------------------------------------------------------------------

_SAMPLE, _CONNECTED, _DISCONNECTED, _MESSAGE = "sample", "connected", "disconnected", "message"


class TabletInput:
    """Pen input for the GUI, with the mouse as fallback.

    Parameters
    ----------
    config : dict
        The app config; reads ``[tablet]`` (device, pressure_gamma, quirks, backend,
        rescan_interval_s, mouse_pressure).
    canvas : tuple
        ``(width, height)`` of the canvas in pixels, or a rect ``(x, y, width, height)``
        (only the size matters: events are in canvas pixels, origin top-left).
    backend : Backend, None or "config"
        ``"config"`` imports hidapi per ``[tablet] backend``; None = no tablet support;
        tests pass a fake.
    clock : callable
        Seconds, for event times (default ``time.monotonic``).
    start : bool
        Start the device thread now.

    Attributes
    ----------
    device_name : str
        The tablet's name, or ``"mouse"``.
    message : str or None
        The latest one-line status for the user (connected, disconnected, no permission, …).
    messages : list of str
        Every message so far, oldest first.
    """

    def __init__(self, config: dict[str, Any], canvas: tuple[float, ...], *,
                 backend: Backend | None | str = "config",
                 clock: Callable[[], float] = time.monotonic, start: bool = True) -> None:
        tab = dict(config.get("tablet", {}))
        self.clock = clock
        self.device_name = "mouse"
        self.message: str | None = None
        self.messages: list[str] = []
        self._queue: queue.Queue = queue.Queue()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._tablet_connected = False
        self._aspect = 1.0
        self.gamma = self._number(tab, "pressure_gamma", 1.0, 1e-3, 1e3)
        self.mouse_pressure = self._number(tab, "mouse_pressure", 1.0, 0.0, 1.0)
        self.rescan_interval_s = self._number(tab, "rescan_interval_s", 1.0, 0.0, 3600.0)
        self.read_timeout_ms = int(self._number(tab, "read_timeout_ms", 20, 1, 1000))
        self._width, self._height = self._size_of(canvas)
        self._builder = StrokeBuilder(CanvasMapping.keep_aspect(1.0, self._width, self._height), self.gamma)
        self._mouse_active = False
        self._mouse_prev_down = False
        self._mouse_last: tuple[float, float] | None = None

        try:
            self._mode, self._forced = parse_device_setting(str(tab.get("device", "")))
        except ValueError as exc:
            self._say(f"{exc}; using the mouse")
            self._mode, self._forced = "mouse", None
        if self._mode == "mouse":
            self._backend = None
            return
        try:
            self._quirks = load_quirks(tab.get("quirks") or None)
        except PenError as exc:
            self._say(f"{exc}; using the built-in quirks")
            self._quirks = load_quirks(None)
        if backend == "config":
            backend, reason = load_backend(str(tab.get("backend", "auto")))
            if backend is None:
                self._say(f"{reason}; using the mouse")
        self._backend = backend
        if self._backend is not None and start:
            self.start()

    # -- lifecycle ---------------------------------------------------------------------
    def start(self) -> None:
        """Start the device thread (done by the constructor unless ``start=False``)."""
        if self._backend is None or self._thread is not None:
            return
        self._thread = threading.Thread(target=self._run, name="sketchmo-tablet", daemon=True)
        self._thread.start()

    def close(self) -> None:
        """Stop the device thread and close the tablet."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=2.0)
            self._thread = None

    def __enter__(self) -> "TabletInput":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _number(self, tab: dict[str, Any], key: str, default: float, lo: float, hi: float) -> float:
        """``[tablet] key`` as a number in [lo, hi]; a bad value says so once and uses the default."""
        value = tab.get(key, default)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not lo <= value <= hi:
            self._say(f"[tablet] {key} must be a number in {lo:g}..{hi:g}, not {value!r}; using {default:g}")
            return float(default)
        return float(value)

    # -- GUI side ---------------------------------------------------------------------
    @staticmethod
    def _size_of(canvas: tuple[float, ...]) -> tuple[float, float]:
        if len(canvas) == 4:
            return float(canvas[2]), float(canvas[3])
        if len(canvas) == 2:
            return float(canvas[0]), float(canvas[1])
        raise ValueError(f"canvas must be (width, height) or (x, y, width, height), not {canvas!r}")

    def set_canvas(self, canvas: tuple[float, ...]) -> None:
        """The canvas changed size; the mapping follows (an open stroke keeps going)."""
        self._width, self._height = self._size_of(canvas)
        self._builder.mapping = CanvasMapping.keep_aspect(self._aspect, self._width, self._height)

    @property
    def connected(self) -> bool:
        """A tablet is open and being read."""
        return self._tablet_connected

    @property
    def hover(self) -> tuple[float, float] | None:
        """Pen position in canvas px while it hovers or draws, else None (draw a cursor)."""
        return self._builder.hover

    @property
    def eraser(self) -> bool:
        """The pen's eraser end is in use (as of the last pen report)."""
        return self._builder.eraser

    def _say(self, text: str) -> None:
        self.message = text
        self.messages.append(text)

    def poll(self, mouse: tuple[float, float, bool] | None = None) -> list[dict[str, Any]]:
        """The stroke events since the last call. Call once per frame.

        Parameters
        ----------
        mouse : (x, y, left_button_down), optional
            The mouse in canvas pixels. It draws when no tablet is connected, and also when
            one is but its pen is out of range (with the kernel driver bound, the pen
            moves the system pointer too; its clicks must not draw twice).

        Returns
        -------
        list of dict
            ``{"type": "down"|"move"|"up", "t": s, "x": px, "y": px, "p": 0..1}``, in order.
        """
        events: list[dict[str, Any]] = []
        while True:
            try:
                kind, payload = self._queue.get_nowait()
            except queue.Empty:
                break
            if kind == _SAMPLE:
                if not self._mouse_active:
                    events.extend(self._builder.feed(payload))
            elif kind == _CONNECTED:
                name, aspect, notes = payload
                self._tablet_connected = True
                self.device_name = name
                self._aspect = aspect
                self._builder = StrokeBuilder(CanvasMapping.keep_aspect(aspect, self._width, self._height), self.gamma)
                self._say(f"tablet: {name}" + (f" ({'; '.join(notes)})" if notes else ""))
            elif kind == _DISCONNECTED:
                events.extend(self._builder.finish())  # the stroke ends at its last point
                self._builder.hover = None
                self._tablet_connected = False
                self.device_name = "mouse"
                self._say(f"tablet {payload} disconnected; using the mouse")
            elif kind == _MESSAGE:
                self._say(payload)
        if mouse is not None:
            events.extend(self._mouse(mouse))
        return events

    def _mouse(self, mouse: tuple[float, float, bool]) -> list[dict[str, Any]]:
        x, y, down = float(mouse[0]), float(mouse[1]), bool(mouse[2])
        pressed = down and not self._mouse_prev_down
        self._mouse_prev_down = down
        x = min(max(x, 0.0), self._width)
        y = min(max(y, 0.0), self._height)
        t = self.clock()
        p = self.mouse_pressure
        if self._mouse_active:
            if not down:
                self._mouse_active = False
                return [{"type": "up", "t": t, "x": x, "y": y, "p": p}]
            if (x, y) != self._mouse_last:
                self._mouse_last = (x, y)
                return [{"type": "move", "t": t, "x": x, "y": y, "p": p}]
            return []
        pen_busy = self._tablet_connected and (self._builder.active or self._builder.hover is not None)
        inside = 0.0 <= float(mouse[0]) <= self._width and 0.0 <= float(mouse[1]) <= self._height
        if pressed and inside and not pen_busy:
            self._mouse_active = True
            self._mouse_last = (x, y)
            return [{"type": "down", "t": t, "x": x, "y": y, "p": p}]
        return []

    # -- device thread -------------------------------------------------------------------
    def _run(self) -> None:
        said: set[str] = set()  # each message once: no nagging on every rescan

        def say(text: str) -> None:
            if text not in said:
                said.add(text)
                self._queue.put((_MESSAGE, text))

        while not self._stop.is_set():
            tablet = self._connect(say)
            if tablet is None:
                self._stop.wait(self.rescan_interval_s)
                continue
            self._queue.put((_CONNECTED, (tablet.name, tablet.decoder.aspect, tablet.notes)))
            said.clear()  # after a (re)connection, problems are news again
            self._read_until_gone(tablet, say)
            tablet.close()
            self._queue.put((_DISCONNECTED, tablet.name))

    def _connect(self, say: Callable[[str], None]) -> OpenTablet | None:
        try:
            infos = list_devices(self._backend, self._quirks)
        except Exception as exc:  # a backend failing to enumerate must not kill the thread
            say(f"cannot list HID devices ({exc}); using the mouse")
            return None
        groups = find_tablet(infos, self._forced)
        if not groups and self._forced is not None:
            say(f"tablet {self._forced[0]:04x}:{self._forced[1]:04x} ([tablet] device) not found; using the mouse")
        for members in groups:
            try:
                return open_tablet(self._backend, members, self._quirks)
            except TabletOpenError as exc:
                say(str(exc) if exc.permission else f"{exc}; using the mouse")
        return None

    def _read_until_gone(self, tablet: OpenTablet, say: Callable[[str], None]) -> None:
        decode = tablet.decoder.decode
        while not self._stop.is_set():
            try:
                data = tablet.read(self.read_timeout_ms)
            except (OSError, ValueError):  # unplugged (hidapi: IOError / "read error")
                return
            if not data:
                continue
            try:
                sample = decode(data, self.clock())
            except Exception as exc:  # a decoder bug must not take the pen away silently
                say(f"tablet report could not be decoded ({type(exc).__name__}: {exc})")
                continue
            if sample is not None:
                self._queue.put((_SAMPLE, sample))
