"""Opening one physical tablet: every interface, its descriptor and decoder, Huion's full
mode when the backend can read the switching string, the init reports, and the choice of
the interface to read.

No hidapi import: the backend is passed in (:mod:`sketchmo.app.tablet.backend`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from sketchmo.app.tablet.backend import Backend, HidDevice
from sketchmo.app.tablet.descriptor import ReportDescriptor
from sketchmo.app.tablet.discovery import DeviceInfo, is_permission_error, permission_message
from sketchmo.app.tablet.errors import NoPenReport, PenError, TabletOpenError
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.quirks import (
    FULL_MODE_STRING_INDEX, USB_STRING_HEADER, HuionParameters, QuirksTable, TabletQuirks, make_decoder,
    matches_full_mode, parse_huion_parameter_block,
)
from sketchmo.app.tablet.samples import PenDecoder

__all__ = ["OpenTablet", "open_tablet", "TabletOpenError"]

#: Bytes asked for per read at least: hidapi's usual buffer, and a full-speed USB
#: interrupt packet, so a report longer than the descriptor says is not cut.
MIN_READ_BYTES = 64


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
    return max([r.byte_length for r in desc.input_reports()] + [MIN_READ_BYTES])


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
    opened = _open_interfaces(backend, interfaces, name)
    notes: list[str] = []
    candidates = _decoders_for(opened, q, notes, backend.name)
    if not candidates:
        for o in opened:
            _close_quietly(o.device)
        raise TabletOpenError(f"{name}: no interface carries pen reports")
    # Highest resolution wins: in full mode the compat interface goes quiet.
    best, decoder = max(candidates, key=lambda c: c[1].x_max * c[1].y_max)
    if q.init_send:
        _send_init(best, opened, q, notes)
    for o in opened:
        if o is not best:
            _close_quietly(o.device)
    return OpenTablet(name, best.info, best.device, best.raw, decoder, _largest_input(best.desc), notes)


def _open_interfaces(backend: Backend, interfaces: list[DeviceInfo], name: str) -> list[_Opened]:
    """Every interface (once per path) opened, with its descriptor parsed."""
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
            if is_permission_error(exc, info.path_text):
                denied = denied or info
            errors.append(f"{info.path_text}: {exc}")
            continue
        try:
            raw = bytes(dev.get_report_descriptor())
            opened.append(_Opened(info, dev, raw, parse_descriptor(raw)))
        except (OSError, ValueError) as exc:  # DescriptorError is a ValueError
            errors.append(f"{info.path_text}: descriptor unreadable ({exc})")
            _close_quietly(dev)
    if not opened:
        if denied is not None:
            raise TabletOpenError(permission_message(denied, backend.name), permission=True)
        raise TabletOpenError(f"cannot open {name}: " + "; ".join(errors))
    return opened


def _decoders_for(opened: list[_Opened], q: TabletQuirks, notes: list[str],
                  backend_name: str) -> list[tuple[_Opened, PenDecoder]]:
    """(interface, decoder) for each interface that carries pen reports; the vendor
    full-mode interface only once its parameter block has been read (which switches it)."""
    candidates: list[tuple[_Opened, PenDecoder]] = []
    full_mode_iface: _Opened | None = None
    for o in opened:
        try:
            candidates.append((o, make_decoder(o.desc, _without_full_mode(q))))
        except NoPenReport:
            if q.full_mode and matches_full_mode(o.desc, q.full_mode):
                full_mode_iface = o
    if full_mode_iface is not None:
        params = _read_full_mode_parameters(full_mode_iface, q, notes, backend_name)
        if params is not None:
            try:
                candidates.append((full_mode_iface, make_decoder(full_mode_iface.desc, q, full_mode=params)))
            except NoPenReport as exc:
                notes.append(str(exc))
    return candidates


def _without_full_mode(q: TabletQuirks) -> TabletQuirks:
    # The vendor interface must only be decoded once the switch has been confirmed.
    return dataclasses.replace(q, full_mode=None)


def _read_full_mode_parameters(o: _Opened, q: TabletQuirks, notes: list[str],
                               backend_name: str) -> HuionParameters | None:
    index = int(q.full_mode.get("string_index", FULL_MODE_STRING_INDEX))
    try:
        text = o.device.get_indexed_string(index)
    except (OSError, ValueError, AttributeError) as exc:
        notes.append(f"{q.name or 'tablet'}: full mode needs USB string descriptor {index}, which "
                     f"the {backend_name} backend cannot read ({exc}); using compat mode "
                     f"(coordinates scaled by the firmware). For full resolution let the kernel's "
                     f"hid-uclogic driver bind, or set [tablet] backend = \"hid\"")
        return None
    try:
        return parse_huion_parameter_block(USB_STRING_HEADER + str(text).encode("utf-16-le", "surrogatepass"))
    except PenError as exc:
        notes.append(f"{q.name or 'tablet'}: string descriptor {index} is not a parameter block "
                     f"({exc}); using compat mode")
        return None


def _send_init(best: _Opened, opened: list[_Opened], q: TabletQuirks, notes: list[str]) -> None:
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
