"""Reader and writer of hid-recorder text files (hid-tools' ``hid-recorder`` format).

Line types (one per line, ``#`` starts a comment line)::

    N: <device name>
    P: <physical path>
    I: <bus> <vendor id hex> <product id hex>
    D: <device index>          (multi-device recordings: following lines belong to it)
    R: <length> <hex bytes>    (the report descriptor)
    E: <sec.usec> <length> <hex bytes>   (one report as read from the device)

The shared ``.rdesc.txt`` files are the same format without ``E:`` lines, holding several
``R:`` lines (one per USB interface) separated by ``## …`` heading comments; a new ``R:``
line for a device that already has a descriptor starts a new device entry, labelled with
the last ``##`` heading seen.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Iterable

from sketchmo.app.tablet.errors import RecordingError

__all__ = ["RecordingError", "RecordedEvent", "RecordedDevice", "HidRecording",
           "parse_recording", "read_recording", "write_recording", "format_event_line"]


@dataclass(frozen=True, slots=True)
class RecordedEvent:
    """One ``E:`` line.

    Attributes
    ----------
    t : float
        Time in seconds (as written; relative to the recording's start).
    t_text : str
        The time exactly as written in the file (e.g. ``"1.069981"``).
    data : bytes
        The report bytes, report ID first when the device uses report IDs.
    line : int
        1-based line number in the file.
    """

    t: float
    t_text: str
    data: bytes
    line: int


@dataclass(slots=True)
class RecordedDevice:
    """One device (or interface) of a recording.

    Attributes
    ----------
    name : str
        ``N:`` line, "" when absent.
    bus, vendor_id, product_id : int or None
        From the ``I:`` line.
    phys : str
    descriptor : bytes or None
        ``R:`` bytes.
    label : str
        Last ``## `` heading comment before the ``R:`` line ("" when none).
    events : list of RecordedEvent
    """

    name: str = ""
    bus: int | None = None
    vendor_id: int | None = None
    product_id: int | None = None
    phys: str = ""
    descriptor: bytes | None = None
    label: str = ""
    events: list[RecordedEvent] = field(default_factory=list)


@dataclass(slots=True)
class HidRecording:
    """A parsed recording: its devices in file order and the file's comment lines."""

    devices: list[RecordedDevice]
    comments: list[str]
    source: str = ""

    @property
    def events(self) -> list[RecordedEvent]:
        """All events of all devices, in file order."""
        return sorted((e for d in self.devices for e in d.events), key=lambda e: e.line)

    def device_with_events(self) -> RecordedDevice | None:
        """The device whose reports were recorded (the first with events, else the first)."""
        for d in self.devices:
            if d.events:
                return d
        return self.devices[0] if self.devices else None


_HEX_BYTE = re.compile(r"^[0-9a-fA-F]{1,2}$")
_TIME = re.compile(r"^\d+(\.\d+)?$")


def _hex_bytes(tokens: list[str], where: str) -> bytes:
    for tok in tokens:
        if not _HEX_BYTE.match(tok):
            raise RecordingError(f"{where}: {tok!r} is not a hex byte")
    return bytes(int(tok, 16) for tok in tokens)


def _length_and_bytes(rest: list[str], where: str, what: str) -> bytes:
    if not rest or not rest[0].isdigit():
        raise RecordingError(f"{where}: {what} line needs '<length> <hex bytes>'")
    declared = int(rest[0])
    data = _hex_bytes(rest[1:], where)
    if len(data) != declared:
        raise RecordingError(f"{where}: {what} line says {declared} bytes but has {len(data)}")
    return data


def parse_recording(text: str, source: str = "<text>") -> HidRecording:
    """Parse hid-recorder text.

    Parameters
    ----------
    text : str
    source : str
        Name used in error messages (usually the file path).

    Returns
    -------
    HidRecording

    Raises
    ------
    RecordingError
        A line is malformed (bad hex, length mismatch, bad time, bad ``I:``).
    """
    devices: list[RecordedDevice] = []
    by_index: dict[int, RecordedDevice] = {}
    comments: list[str] = []
    current: RecordedDevice | None = None
    heading = ""

    def new_device() -> RecordedDevice:
        dev = RecordedDevice(label=heading)
        devices.append(dev)
        return dev

    for lineno, raw_line in enumerate(text.splitlines(), start=1):
        line = raw_line.strip()
        if not line:
            continue
        where = f"{source}:{lineno}"
        if line.startswith("#"):
            comments.append(line)
            if line.startswith("## "):
                heading = line[3:].strip()
            continue
        if len(line) < 2 or line[1] != ":":
            raise RecordingError(f"{where}: not a hid-recorder line ({line[:40]!r})")
        tag, rest = line[0], line[2:].split()
        if tag == "D":
            if not rest or not rest[0].isdigit():
                raise RecordingError(f"{where}: D: line needs a device index")
            idx = int(rest[0])
            if idx not in by_index:
                # The first D: adopts the device already being described (hid-recorder
                # writes "D: 0" after the header of device 0).
                if current is not None and current not in by_index.values():
                    by_index[idx] = current
                else:
                    by_index[idx] = new_device()
            current = by_index[idx]
            continue
        if current is None:
            current = new_device()
        if tag == "N":
            if current.name and current.descriptor is not None and not current.events:
                current = new_device()
            current.name = line[2:].strip()
        elif tag == "P":
            current.phys = line[2:].strip()
        elif tag == "I":
            if len(rest) != 3:
                raise RecordingError(f"{where}: I: line needs '<bus> <vid> <pid>'")
            try:
                current.bus, current.vendor_id, current.product_id = (int(x, 16) for x in rest)
            except ValueError:
                raise RecordingError(f"{where}: I: line has non-hex values") from None
        elif tag == "R":
            data = _length_and_bytes(rest, where, "R:")
            if current.descriptor is not None:
                # Another interface of the same file: a new entry that inherits identity.
                prev = current
                current = new_device()
                current.name, current.bus = prev.name, prev.bus
                current.vendor_id, current.product_id = prev.vendor_id, prev.product_id
            current.descriptor = data
            current.label = heading
        elif tag == "E":
            if len(rest) < 2 or not _TIME.match(rest[0]):
                raise RecordingError(f"{where}: E: line needs '<sec.usec> <length> <hex bytes>'")
            data = _length_and_bytes(rest[1:], where, "E:")
            current.events.append(RecordedEvent(float(rest[0]), rest[0], data, lineno))
        else:
            # Newer hid-recorder versions may add tags; unknown ones carry nothing we use.
            continue
    return HidRecording(devices, comments, source)


def read_recording(path: str | os.PathLike) -> HidRecording:
    """Read a hid-recorder file (``.hid``) or a shared ``.rdesc.txt`` file.

    Raises
    ------
    RecordingError
        The file cannot be read, is not text, or is malformed.
    """
    p = Path(path)
    try:
        text = p.read_text("utf-8")
    except OSError as exc:
        raise RecordingError(f"{p}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise RecordingError(f"{p}: not a text file (hid-recorder files are text)") from None
    return parse_recording(text, str(p))


def format_event_line(t: float, data: bytes) -> str:
    """One ``E:`` line (without newline) for a report read at ``t`` seconds."""
    return f"E: {t:.6f} {len(data)} {data.hex(' ')}"


def write_recording(out: IO[str], *, name: str, vendor_id: int, product_id: int,
                    descriptor: bytes, events: Iterable[tuple[float, bytes]] = (),
                    bus: int = 3, comments: Iterable[str] = ()) -> None:
    """Write a recording header and events in hid-recorder format.

    Parameters
    ----------
    out : text stream
    name : str
        Device name (``N:``).
    vendor_id, product_id : int
    descriptor : bytes
        The report descriptor the events are to be read with.
    events : iterable of (t, bytes)
        Report time in seconds (relative) and raw bytes; more can be appended later with
        :func:`format_event_line`.
    bus : int
        Bus type (3 = USB).
    comments : iterable of str
        Lines written first, each prefixed with ``# ``.
    """
    for c in comments:
        out.write(f"# {c}\n")
    out.write(f"N: {name}\n")
    out.write(f"I: {bus:x} {vendor_id:04x} {product_id:04x}\n")
    out.write(f"R: {len(descriptor)} {bytes(descriptor).hex(' ')}\n")
    for t, data in events:
        out.write(format_event_line(t, bytes(data)) + "\n")
