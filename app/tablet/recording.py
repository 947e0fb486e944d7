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
    parser = _RecordingParser(source)
    for lineno, raw_line in enumerate(text.splitlines(), start=1):
        parser.line(raw_line.strip(), lineno)
    return HidRecording(parser.devices, parser.comments, source)


class _RecordingParser:
    """State of one pass over a recording: the devices so far, the one being described,
    and the last ``## `` heading (the label of the next descriptor)."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.devices: list[RecordedDevice] = []
        self.by_index: dict[int, RecordedDevice] = {}
        self.comments: list[str] = []
        self.current: RecordedDevice | None = None
        self.heading = ""

    def new_device(self) -> RecordedDevice:
        dev = RecordedDevice(label=self.heading)
        self.devices.append(dev)
        return dev

    def line(self, line: str, lineno: int) -> None:
        if not line:
            return
        where = f"{self.source}:{lineno}"
        if line.startswith("#"):
            self.comments.append(line)
            if line.startswith("## "):
                self.heading = line[3:].strip()
            return
        if len(line) < 2 or line[1] != ":":
            raise RecordingError(f"{where}: not a hid-recorder line ({line[:40]!r})")
        tag, rest = line[0], line[2:].split()
        if tag == "D":
            self.device_index(rest, where)
            return
        if self.current is None:
            self.current = self.new_device()
        current = self.current
        if tag == "N":
            if current.name and current.descriptor is not None and not current.events:
                current = self.current = self.new_device()
            current.name = line[2:].strip()
        elif tag == "P":
            current.phys = line[2:].strip()
        elif tag == "I":
            self.identity(rest, where)
        elif tag == "R":
            self.descriptor(_length_and_bytes(rest, where, "R:"))
        elif tag == "E":
            if len(rest) < 2 or not _TIME.match(rest[0]):
                raise RecordingError(f"{where}: E: line needs '<sec.usec> <length> <hex bytes>'")
            data = _length_and_bytes(rest[1:], where, "E:")
            current.events.append(RecordedEvent(float(rest[0]), rest[0], data, lineno))
        # Other tags: newer hid-recorder versions may add some; they carry nothing we use.

    def device_index(self, rest: list[str], where: str) -> None:
        if not rest or not rest[0].isdigit():
            raise RecordingError(f"{where}: D: line needs a device index")
        idx = int(rest[0])
        if idx not in self.by_index:
            # The first D: adopts the device already being described (hid-recorder
            # writes "D: 0" after the header of device 0).
            if self.current is not None and self.current not in self.by_index.values():
                self.by_index[idx] = self.current
            else:
                self.by_index[idx] = self.new_device()
        self.current = self.by_index[idx]

    def identity(self, rest: list[str], where: str) -> None:
        if len(rest) != 3:
            raise RecordingError(f"{where}: I: line needs '<bus> <vid> <pid>'")
        try:
            self.current.bus, self.current.vendor_id, self.current.product_id = (int(x, 16) for x in rest)
        except ValueError:
            raise RecordingError(f"{where}: I: line has non-hex values") from None

    def descriptor(self, data: bytes) -> None:
        current = self.current
        if current.descriptor is not None:
            # Another interface of the same file: a new entry that inherits identity.
            prev = current
            current = self.current = self.new_device()
            current.name, current.bus = prev.name, prev.bus
            current.vendor_id, current.product_id = prev.vendor_id, prev.product_id
        current.descriptor = data
        current.label = self.heading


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
