"""Vendor quirks as data (``config/tablets.toml``), Huion's full-mode parameter block,
and choosing the decoder of a device interface (:func:`make_decoder`).

Quirks are button remaps, the active area, init reports, the Huion full mode, and
per-model decoders for devices whose descriptor does not describe their reports (old
Wacoms, Huion's vendor full-mode report). ``[vendor."VID"]`` entries hold what a vendor's
models share, ``[device."VID:PID"]`` entries are merged over them (and a user file over
the shipped table) by :func:`sketchmo.core.config.merge_tables`.
"""
from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from typing import Any

from sketchmo.app.tablet.decoders import (
    MODEL_DECODERS, DescriptorPenDecoder, HuionFullModeDecoder,
)
from sketchmo.app.tablet.descriptor import ReportDescriptor
from sketchmo.app.tablet.errors import NoPenReport, PenError, QuirksError
from sketchmo.app.tablet.layout import DEFAULT_REMAP, REMAP_TARGETS
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.samples import PenDecoder
from sketchmo.core.config import merge_tables

__all__ = ["HuionParameters", "parse_huion_parameter_block", "TabletQuirks", "QuirksTable",
           "load_quirks", "matches_full_mode", "make_decoder"]

MM_PER_INCH = 25.4
#: USB vendor and product IDs are 16-bit.
USB_ID_MAX = 0xFFFF
#: A USB string descriptor starts with bLength and bDescriptorType (0x03); hidapi hands
#: back only the text, so a placeholder header is put back before parsing.
USB_STRING_HEADER = b"\x00\x03"
USB_STRING_HEADER_BYTES = len(USB_STRING_HEADER)
#: The USB string descriptor whose reading switches Huion v2 firmwares to full mode
#: (hid-uclogic ``uclogic_params_pen_init_v2``), unless the quirks name another.
FULL_MODE_STRING_INDEX = 200
#: Huion's string-200 block (shared/tablets/NOTES.md §3): (start, end) byte ranges of
#: X max (LE24), Y max (LE24), pressure max (LE16) and resolution in lines per inch (LE16).
HUION_BLOCK_FIELDS = ((2, 5), (5, 8), (8, 10), (10, 12))
HUION_BLOCK_MIN_BYTES = HUION_BLOCK_FIELDS[-1][1]
#: The maxima a per-model decoder cannot do without.
_MAXIMA = ("x_max", "y_max", "pressure_max")


@dataclass(frozen=True, slots=True)
class HuionParameters:
    """The parameter block Huion v2 firmwares return as USB string descriptor 200.

    Attributes
    ----------
    x_max, y_max : int
        Logical maxima of the full-mode coordinates.
    pressure_max : int
    resolution : int
        Lines per inch.
    """

    x_max: int
    y_max: int
    pressure_max: int
    resolution: int

    @property
    def area_mm(self) -> tuple[float, float] | None:
        if self.resolution <= 0:
            return None
        return (self.x_max / self.resolution * MM_PER_INCH, self.y_max / self.resolution * MM_PER_INCH)


def parse_huion_parameter_block(descriptor: bytes) -> HuionParameters:
    """Parse Huion's string-descriptor-200 parameter block.

    Parameters
    ----------
    descriptor : bytes
        The whole string descriptor, starting with bLength and bDescriptorType (0x03):
        X max LE24 @2, Y max LE24 @5, pressure max LE16 @8, resolution LE16 @10.
        (From hidapi's ``get_indexed_string`` str ``s`` use ``b"\\x00\\x03" + s.encode("utf-16-le")``.)

    Raises
    ------
    PenError
        Too short, or plain UTF-16 text (some tablets return their model name for every
        unknown index; hid-uclogic rejects those the same way).
    """
    data = bytes(descriptor)
    if len(data) < HUION_BLOCK_MIN_BYTES:
        raise PenError(f"Huion parameter block too short ({len(data)} bytes, need {HUION_BLOCK_MIN_BYTES})")
    if _is_printable_utf16(data[USB_STRING_HEADER_BYTES:]):
        raise PenError("string descriptor 200 is text, not a Huion parameter block")
    x_max, y_max, p_max, res = (int.from_bytes(data[lo:hi], "little") for lo, hi in HUION_BLOCK_FIELDS)
    if not (x_max and y_max and p_max):
        raise PenError("Huion parameter block has a zero maximum")
    return HuionParameters(x_max, y_max, p_max, res)


def _is_printable_utf16(payload: bytes) -> bool:
    """Printable ASCII as UTF-16LE: a model or firmware name, not binary parameters."""
    return len(payload) >= 2 and all(0x20 <= payload[i] < 0x7F and payload[i + 1] == 0
                                     for i in range(0, len(payload) - 1, 2))


# --- quirks -------------------------------------------------------------------------------

_QUIRK_KEYS = {"name", "remap", "area_mm", "decoder", "x_max", "y_max", "pressure_max",
               "report_id", "init", "full_mode", "note"}
_INIT_KEYS = {"feature_reports", "output_reports", "output_usage_page", "send", "note"}
_FULL_MODE_KEYS = {"string_index", "decoder", "report_id", "report_length",
                   "interface_usage_page", "x_max", "y_max", "pressure_max", "tilt_y_flipped",
                   "note"}


def _hex_report(text: str, where: str) -> bytes:
    try:
        data = bytes.fromhex(text)
    except ValueError:
        raise QuirksError(f"{where}: {text!r} is not hex bytes") from None
    if not data:
        raise QuirksError(f"{where}: empty report")
    return data


@dataclass(frozen=True)
class TabletQuirks:
    """Quirks of one device (vendor entry merged with its VID:PID entry).

    Attributes
    ----------
    name : str
        "" when the device is unknown.
    known_vendor : bool
        The vendor has an entry (used to spot tablets whose top collection is not a
        digitizer, e.g. a Huion's vendor interface).
    remap : dict
        Descriptor switch role -> sample field (see :class:`DescriptorPenDecoder`).
    area_mm : tuple of float or None
    decoder : str or None
        Per-model decoder for devices whose descriptor does not describe the pen report.
    decoder_params : dict
        ``x_max``, ``y_max``, ``pressure_max``, ``report_id`` for that decoder.
    init_feature_reports : tuple of bytes
        Sent with ``send_feature_report`` after opening (Wacom mode switch).
    init_output_reports : tuple of bytes
        Sent with ``write`` to the interface on ``init_output_usage_page``.
    init_output_usage_page : int or None
    init_send : bool
        Whether the app sends the init reports.
    full_mode : dict or None
        Huion-style full mode: ``string_index``, ``decoder``, ``report_id``,
        ``report_length``, ``interface_usage_page``, optional maxima, ``tilt_y_flipped``.
    """

    name: str = ""
    known_vendor: bool = False
    remap: dict[str, str] = field(default_factory=dict)
    area_mm: tuple[float, float] | None = None
    decoder: str | None = None
    decoder_params: dict[str, int] = field(default_factory=dict)
    init_feature_reports: tuple[bytes, ...] = ()
    init_output_reports: tuple[bytes, ...] = ()
    init_output_usage_page: int | None = None
    init_send: bool = False
    full_mode: dict[str, Any] | None = None


def _check_keys(table: dict, allowed: set[str], where: str) -> None:
    extra = sorted(set(table) - allowed)
    if extra:
        raise QuirksError(f"{where}: unknown key {extra[0]!r} (allowed: {', '.join(sorted(allowed))})")


class QuirksTable:
    """The vendor quirks table: ``[vendor."VID"]`` entries and ``[device."VID:PID"]``
    entries (hex), the latter merged over the former.

    Parameters
    ----------
    data : dict
        Parsed TOML with ``vendor`` and ``device`` tables.
    source : str
        For messages.

    Raises
    ------
    QuirksError
        Unknown keys, bad IDs, bad hex reports, unknown decoder or remap target.
    """

    def __init__(self, data: dict[str, Any], source: str = "tablets.toml") -> None:
        self.source = source
        extra = sorted(set(data) - {"vendor", "device"})
        if extra:
            raise QuirksError(f"{source}: unknown table {extra[0]!r} (expected [vendor.\"VID\"] or [device.\"VID:PID\"])")
        self.vendors: dict[int, dict] = {}
        self.devices: dict[tuple[int, int], dict] = {}
        for key, entry in (data.get("vendor") or {}).items():
            vid = self._parse_id(key, f"{source}: [vendor.{key!r}]")
            self.vendors[vid] = entry
        for key, entry in (data.get("device") or {}).items():
            where = f"{source}: [device.{key!r}]"
            if key.count(":") != 1:
                raise QuirksError(f"{where}: key must be \"VID:PID\" in hex")
            v, p = key.split(":")
            self.devices[(self._parse_id(v, where), self._parse_id(p, where))] = entry
        # Validate every entry now, so a bad table fails at start-up, not at plug-in.
        for vid in self.vendors:
            self.for_device(vid, None)
        for vid, pid in self.devices:
            self.for_device(vid, pid)

    @staticmethod
    def _parse_id(text: str, where: str) -> int:
        try:
            value = int(text, 16)
        except ValueError:
            raise QuirksError(f"{where}: {text!r} is not a hex USB ID") from None
        if not 0 <= value <= USB_ID_MAX:
            raise QuirksError(f"{where}: {text!r} is not a 16-bit USB ID")
        return value

    def known_vendor(self, vendor_id: int) -> bool:
        return vendor_id in self.vendors or any(v == vendor_id for v, _ in self.devices)

    def for_device(self, vendor_id: int | None, product_id: int | None) -> TabletQuirks:
        """The merged quirks of a device (an empty :class:`TabletQuirks` when unknown)."""
        if vendor_id is None:
            return TabletQuirks()
        entry: dict = {}
        where = f"{self.source}: [vendor.\"{vendor_id:04x}\"]"
        if vendor_id in self.vendors:
            entry = merge_tables(entry, self.vendors[vendor_id])
        if product_id is not None and (vendor_id, product_id) in self.devices:
            entry = merge_tables(entry, self.devices[(vendor_id, product_id)])
            where = f"{self.source}: [device.\"{vendor_id:04x}:{product_id:04x}\"]"
        if not entry:
            return TabletQuirks(known_vendor=self.known_vendor(vendor_id))
        return self._build(entry, where, self.known_vendor(vendor_id))

    @staticmethod
    def _build(e: dict, where: str, known: bool) -> TabletQuirks:
        _check_keys(e, _QUIRK_KEYS, where)
        remap = dict(e.get("remap") or {})
        for role, target in remap.items():
            if role not in DEFAULT_REMAP:
                raise QuirksError(f"{where}: remap of unknown switch {role!r} (known: {', '.join(DEFAULT_REMAP)})")
            if target not in REMAP_TARGETS:
                raise QuirksError(f"{where}: remap target {target!r} unknown (use {', '.join(sorted(REMAP_TARGETS))})")
        area = e.get("area_mm")
        if area is not None:
            if (not isinstance(area, list) or len(area) != 2
                    or not all(isinstance(a, (int, float)) and a > 0 for a in area)):
                raise QuirksError(f"{where}: area_mm must be [width, height] in mm, both > 0")
            area = (float(area[0]), float(area[1]))
        decoder = e.get("decoder")
        if decoder is not None and decoder not in MODEL_DECODERS:
            raise QuirksError(f"{where}: unknown decoder {decoder!r} (known: {', '.join(MODEL_DECODERS)})")
        params = {k: int(e[k]) for k in ("x_max", "y_max", "pressure_max", "report_id") if k in e}
        if decoder and not set(_MAXIMA) <= params.keys():
            raise QuirksError(f"{where}: decoder {decoder!r} needs x_max, y_max and pressure_max")
        init = e.get("init") or {}
        _check_keys(init, _INIT_KEYS, f"{where} init")
        features = tuple(_hex_report(r, f"{where} init.feature_reports") for r in init.get("feature_reports", ()))
        outputs = tuple(_hex_report(r, f"{where} init.output_reports") for r in init.get("output_reports", ()))
        full = e.get("full_mode")
        if full is not None:
            _check_keys(full, _FULL_MODE_KEYS, f"{where} full_mode")
            if full.get("decoder") not in MODEL_DECODERS:
                raise QuirksError(f"{where} full_mode: decoder must be one of {', '.join(MODEL_DECODERS)}")
            full = dict(full)
        return TabletQuirks(
            name=str(e.get("name", "")), known_vendor=known, remap=remap, area_mm=area,
            decoder=decoder, decoder_params=params, init_feature_reports=features,
            init_output_reports=outputs, init_output_usage_page=init.get("output_usage_page"),
            init_send=bool(init.get("send", False)), full_mode=full,
        )


def load_quirks(extra: str | os.PathLike | None = None) -> QuirksTable:
    """The shipped quirks table (``sketchmo.config/tablets.toml``), with ``extra`` (a user
    TOML file, config ``[tablet] quirks``) merged over it entry by entry.

    Raises
    ------
    QuirksError
        A file is unreadable, not TOML, or has invalid entries.
    """
    text = resources.files("sketchmo.config").joinpath("tablets.toml").read_text("utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:  # a shipped-file bug, but say so in one line
        raise QuirksError(f"built-in tablets.toml: not valid TOML ({exc})") from None
    source = "tablets.toml"
    if extra:
        try:
            with open(extra, "rb") as fh:
                user = tomllib.load(fh)
        except OSError as exc:
            raise QuirksError(f"quirks file {extra}: cannot read ({exc.strerror or exc})") from None
        except tomllib.TOMLDecodeError as exc:
            raise QuirksError(f"quirks file {extra}: not valid TOML ({exc})") from None
        data = merge_tables(data, user)
        source = f"tablets.toml + {extra}"
    return QuirksTable(data, source)


def matches_full_mode(descriptor: ReportDescriptor, full: dict[str, Any]) -> bool:
    """Whether a descriptor is the vendor interface that carries full-mode reports
    (the quirks' ``full_mode`` report ID and length, on ``interface_usage_page``)."""
    rep = descriptor.report("input", int(full.get("report_id", HuionFullModeDecoder.REPORT_ID)))
    if rep is None or rep.byte_length != int(full.get("report_length", HuionFullModeDecoder.REPORT_LENGTH)):
        return False
    page = full.get("interface_usage_page")
    if page is None:
        return True
    return any(c.usage >> 16 == page for c in descriptor.top_level_collections)


def make_decoder(descriptor: bytes | ReportDescriptor | None, quirks: TabletQuirks | None = None,
                 *, full_mode: HuionParameters | None = None) -> PenDecoder:
    """The decoder for one device interface.

    Order: a per-model decoder named by the quirks (old fixed-layout devices); else the
    descriptor's own pen report(s) with the quirks' remap; else, for a vendor interface
    matching the quirks' ``full_mode``, the full-mode decoder, with maxima from
    ``full_mode`` (the parameter block read from the device) or from the quirks table.

    Parameters
    ----------
    descriptor : bytes or ReportDescriptor or None
    quirks : TabletQuirks, optional
    full_mode : HuionParameters, optional

    Raises
    ------
    NoPenReport
        Nothing decodes pen reports on this interface.
    DescriptorError
        The descriptor bytes are invalid.
    """
    quirks = quirks or TabletQuirks()
    desc = parse_descriptor(descriptor) if isinstance(descriptor, (bytes, bytearray)) else descriptor
    if quirks.decoder:
        cls = MODEL_DECODERS[quirks.decoder]
        return cls(descriptor=desc, area_mm=quirks.area_mm, **quirks.decoder_params)
    if desc is not None:
        try:
            return DescriptorPenDecoder(desc, quirks.remap, quirks.area_mm)
        except NoPenReport:
            if not (quirks.full_mode and matches_full_mode(desc, quirks.full_mode)):
                raise
        return _full_mode_decoder(desc, quirks, full_mode)
    raise NoPenReport("no descriptor and no per-model decoder for this device")


def _full_mode_decoder(desc: ReportDescriptor, quirks: TabletQuirks,
                       full_mode: HuionParameters | None) -> PenDecoder:
    """The vendor full-mode decoder, maxima from the device's parameter block or the table."""
    fm = quirks.full_mode
    params = ({"x_max": full_mode.x_max, "y_max": full_mode.y_max,
               "pressure_max": full_mode.pressure_max} if full_mode else
              {k: fm[k] for k in _MAXIMA if k in fm})
    if len(params) < len(_MAXIMA):
        raise NoPenReport(f"full-mode vendor interface of {quirks.name or 'this tablet'}, "
                          "but its maxima are unknown (the device's parameter block was not "
                          "read and the quirks table has no x_max/y_max/pressure_max)")
    area = (full_mode.area_mm if full_mode else None) or quirks.area_mm
    kwargs: dict[str, Any] = {"report_id": int(fm.get("report_id", HuionFullModeDecoder.REPORT_ID)),
                              "descriptor": desc, "area_mm": area}
    if "tilt_y_flipped" in fm:
        kwargs["tilt_y_flipped"] = bool(fm["tilt_y_flipped"])
    return MODEL_DECODERS[fm["decoder"]](**params, **kwargs)
