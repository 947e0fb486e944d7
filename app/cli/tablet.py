"""``sketchmo tablet``: list HID devices, describe a descriptor, decode or make a recording.

Also a support tool: a user can send us what their tablet says (``tablet list --json``,
``tablet record``), and we can replay it (``tablet describe``, ``tablet decode``).
"""
from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path
from typing import IO, Any, Callable, TypeVar

from sketchmo.app.tablet.discovery import find_tablet, list_devices, parse_device_setting
from sketchmo.app.tablet.errors import (
    DescriptorError, NoPenReport, PenError, RecordingError, TabletOpenError,
)
from sketchmo.app.tablet.opening import OpenTablet, open_tablet
from sketchmo.app.tablet.parser import parse_descriptor
from sketchmo.app.tablet.quirks import (FULL_MODE_STRING_INDEX, QuirksTable, load_quirks,
                                        make_decoder)
from sketchmo.app.tablet.recording import (
    RecordedDevice, format_event_line, parse_recording, read_recording, write_recording,
)
from sketchmo.app.tablet.settings import TabletSettings, tablet_settings
from sketchmo.app.tablet.strokes import CanvasMapping, StrokeBuilder

from sketchmo.app.cli.common import add_common, config_from, error, print_json, warn


#: How long one read of ``tablet record`` waits: bounds how late ``--seconds`` stops it.
RECORD_READ_TIMEOUT_MS = 100
#: ``tablet record`` flushes the file every this many reports (a crash loses fewer).
RECORD_FLUSH_EVERY = 100


def register(sub: argparse._SubParsersAction) -> None:
    tablet = sub.add_parser("tablet", help="pen tablets: list, describe, decode, record",
                            description="Pen tablets read through hidapi (see README, 'Pen tablets').")
    actions = tablet.add_subparsers(dest="tablet_command", metavar="ACTION")
    tablet.set_defaults(func=lambda args: _usage(tablet))

    p = actions.add_parser("list", help="HID devices, which look like pens, and why")
    p.add_argument("--no-probe", action="store_true",
                   help="do not open pen-looking devices to read their descriptors")
    add_common(p)
    p.set_defaults(func=run_list)

    p = actions.add_parser("describe", help="the pen report(s) a report descriptor declares")
    p.add_argument("--descriptor", required=True, metavar="FILE",
                   help=".rdesc.txt / .hid file (R: lines), a raw binary descriptor "
                        "(e.g. /sys/class/hidraw/hidraw0/device/report_descriptor), or a hex dump")
    p.add_argument("--device", metavar="VID:PID", help="apply this device's quirks (default: the file's I: line)")
    add_common(p)
    p.set_defaults(func=run_describe)

    p = actions.add_parser("decode", help="decode a hid-recorder file into JSON Lines pen samples")
    p.add_argument("--recording", required=True, metavar="FILE.hid")
    p.add_argument("--device", metavar="VID:PID", help="apply this device's quirks (default: the file's I: line)")
    p.add_argument("--all-fields", action="store_true",
                   help="also barrel2, tilt and the raw logical values")
    p.add_argument("--strokes", metavar="WxH",
                   help="print stroke events for a canvas of WxH pixels instead of samples")
    add_common(p)
    p.set_defaults(func=run_decode)

    p = actions.add_parser("record", help="record a real tablet into a hid-recorder file")
    p.add_argument("--out", required=True, metavar="FILE.hid")
    p.add_argument("--device", metavar="VID:PID", help="record this device (default: as the app picks)")
    p.add_argument("--seconds", type=float, default=0.0, help="stop after this long (default: Ctrl-C)")
    p.add_argument("--count", type=int, default=0, help="stop after this many reports")
    add_common(p)
    p.set_defaults(func=run_record)


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help(sys.stderr)
    return 2


def _ids(text: str | None) -> tuple[int, int] | None:
    if not text:
        return None
    m = re.fullmatch(r"\s*([0-9a-fA-F]{1,4}):([0-9a-fA-F]{1,4})\s*", text)
    if not m:
        raise ValueError(f"--device must be VID:PID in hex (e.g. 256c:006d), not {text!r}")
    return int(m.group(1), 16), int(m.group(2), 16)


_Prepared = TypeVar("_Prepared")


def _setup(args: argparse.Namespace, prepare: Callable[[TabletSettings], _Prepared]
           ) -> tuple[TabletSettings, QuirksTable, _Prepared] | int:
    """Every tablet command's start: the ``[tablet]`` settings (exit 2 if the config
    cannot be read; a bad value is a warning, its default used), the quirks table, then
    ``prepare(settings)`` (the command's own arguments and files); a bad quirks file or
    argument is one line on stderr and exit 1. Returns (settings, quirks, prepared) or the
    exit status."""
    cfg = config_from(args)
    if cfg is None:
        return 2
    settings, notes = tablet_settings(cfg)
    for note in notes:
        warn(note)
    try:
        return settings, load_quirks(settings.quirks or None), prepare(settings)
    except (PenError, RecordingError, ValueError) as exc:
        error(str(exc))
        return 1


# --- list ---------------------------------------------------------------------------------------

def run_list(args: argparse.Namespace) -> int:
    from sketchmo.app.tablet.device import load_backend  # hidapi is imported only when needed

    got = _setup(args, lambda settings: None)
    if isinstance(got, int):
        return got
    settings, quirks, _ = got
    backend, reason = load_backend(settings.backend)
    if backend is None:
        error(reason)
        return 1
    try:
        infos = list_devices(backend, quirks, probe=not args.no_probe)
    except OSError as exc:
        error(f"cannot list HID devices ({exc})")
        return 1
    if not infos:
        warn(f"no HID devices found (backend {backend.name})")
    if args.json:
        print_json({"backend": backend.name, "devices": [i.as_dict() for i in infos]})
        return 0
    print(f"backend: {backend.name}, {len(infos)} HID interface(s)")
    for i in infos:
        mark = "PEN?" if i.looks_like_pen else "    "
        print(f"{mark} {i.vid_pid} if{i.interface:<2} {i.usage_page:04X}:{i.usage:04X}  "
              f"{i.display_name}  [{i.path_text}]")
        for r in i.reasons:
            print(f"       - {r}")
    return 0


# --- describe -----------------------------------------------------------------------------------

_HEX_LINE = re.compile(r"^\s*(?:[0-9A-Fa-f]{2}\s+)*[0-9A-Fa-f]{2}\s*$")


def _descriptors_of(path: Path) -> list[RecordedDevice]:
    """The descriptors in a file: R: lines, else a raw binary descriptor, else a hex dump."""
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise RecordingError(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is not None and re.search(r"^R:", text, re.MULTILINE):
        return [d for d in parse_recording(text, str(path)).devices if d.descriptor is not None]
    if text is not None and any(_HEX_LINE.match(l) for l in text.splitlines()):
        hexed = " ".join(l for l in text.splitlines() if _HEX_LINE.match(l))
        return [RecordedDevice(descriptor=bytes.fromhex(hexed), label="hex dump")]
    if text is None or not re.sub(r"\s", "", text).isprintable():
        if not data:
            raise RecordingError(f"{path}: empty file")
        return [RecordedDevice(descriptor=data, label="binary descriptor")]
    raise RecordingError(f"{path}: no descriptor found (expected R: lines, hex bytes or a binary descriptor)")


def run_describe(args: argparse.Namespace) -> int:
    got = _setup(args, lambda settings: (_ids(args.device),
                                         _descriptors_of(Path(args.descriptor))))
    if isinstance(got, int):
        return got
    _, quirks, (forced, devices) = got
    out = []
    for index, dev in enumerate(devices):
        vid, pid = forced or (dev.vendor_id, dev.product_id)
        entry: dict[str, Any] = {
            "index": index, "label": dev.label, "length": len(dev.descriptor),
            "vendor_id": f"{vid:04x}" if vid is not None else None,
            "product_id": f"{pid:04x}" if pid is not None else None,
        }
        try:
            desc = parse_descriptor(dev.descriptor)
        except DescriptorError as exc:
            entry.update(error=str(exc), pen_reports=[])
            out.append(entry)
            continue
        entry["input_reports"] = {f"0x{r.report_id:02x}": r.byte_length for r in desc.input_reports()}
        entry["warnings"] = desc.warnings
        q = quirks.for_device(vid, pid)
        try:
            decoder = make_decoder(desc, q)
            entry.update(decoder.describe())
            if q.full_mode and not q.decoder and decoder.name == q.full_mode.get("decoder"):
                entry["note"] = (f"vendor full-mode report: the tablet sends it only after USB string "
                                 f"descriptor {q.full_mode.get('string_index', FULL_MODE_STRING_INDEX)} is read")
        except NoPenReport as exc:
            entry.update(decoder=None, pen_reports=[], note=str(exc))
        out.append(entry)
    found = sum(1 for e in out if e.get("pen_reports"))
    if args.json:
        print_json({"file": args.descriptor, "descriptors": out})
    else:
        _print_describe(args.descriptor, out)
    invalid = [e for e in out if "error" in e]
    if not found:
        why = f" (descriptor {invalid[0]['index']} is invalid: {invalid[0]['error']})" if invalid else ""
        error(f"{args.descriptor}: no pen report in {len(out)} descriptor(s){why}")
        return 1
    for e in invalid:
        warn(f"{args.descriptor}: descriptor {e['index']} is invalid: {e['error']}")
    return 0


def _print_describe(name: str, entries: list[dict[str, Any]]) -> None:
    print(f"{name}: {len(entries)} descriptor(s)")
    for e in entries:
        ids = f" {e['vendor_id']}:{e['product_id']}" if e.get("vendor_id") else ""
        print(f"\n[{e['index']}] {e['label'] or 'descriptor'} ({e['length']} bytes){ids}")
        if "error" in e:
            print(f"  invalid: {e['error']}")
            continue
        reports = ", ".join(f"{k}: {v} B" for k, v in e["input_reports"].items())
        print(f"  input reports: {reports or 'none'}")
        if not e.get("pen_reports"):
            print(f"  no pen report ({e.get('note', '')})")
            continue
        if e.get("note"):
            print(f"  note: {e['note']}")
        print(f"  decoder {e['decoder']}: x_max {e['x_max']}, y_max {e['y_max']}, "
              f"pressure_max {e['pressure_max']}"
              + (f", area {e['area_mm'][0]:.1f} x {e['area_mm'][1]:.1f} mm" if e.get("area_mm") else "")
              + (f", remap {e['remap']}" if e.get("remap") else ""))
        for rep in e["pen_reports"]:
            print(f"  pen report 0x{rep['report_id']:02x}, {rep['report_length']} bytes")
            if "layout" in rep:
                print(f"    {rep['layout']}")
            for f in rep.get("fields", []):
                print(f"    bit {f['bit_offset']:>3} (byte {f['byte']:>2} bit {f['bit']})  "
                      f"{f['bit_size']:>2} bits  {f['role']:<13} {f['usage']} {f['usage_name']:<24} "
                      f"logical {f['logical_min']}..{f['logical_max']}"
                      + (f"  physical {f['physical_min']}..{f['physical_max']} {f['unit']}" if f["unit"] else ""))


# --- decode --------------------------------------------------------------------------------------

_JSON_NUMBER = re.compile(r"^(0|[1-9]\d*)(\.\d+)?$")


def _sample_line(t_text: str, record: dict[str, Any]) -> str:
    # "t" is the report's time exactly as written in the file (a valid JSON number).
    body = json.dumps({k: (round(v, 6) if isinstance(v, float) else v) for k, v in record.items() if k != "t"})
    t = t_text if _JSON_NUMBER.match(t_text) else json.dumps(float(t_text))
    return '{"t": ' + t + ", " + body[1:]


def run_decode(args: argparse.Namespace) -> int:
    got = _setup(args, lambda settings: (_ids(args.device),
                                         _canvas(args.strokes) if args.strokes else None,
                                         read_recording(args.recording)))
    if isinstance(got, int):
        return got
    settings, quirks, (forced, canvas, rec) = got
    dev = rec.device_with_events()
    if dev is None or dev.descriptor is None:
        error(f"{args.recording}: no R: descriptor line")
        return 1
    if not dev.events:
        error(f"{args.recording}: no E: report lines (for a descriptor file use `sketchmo tablet describe`)")
        return 1
    vid, pid = forced or (dev.vendor_id, dev.product_id)
    try:
        decoder = make_decoder(dev.descriptor, quirks.for_device(vid, pid))
    except (NoPenReport, DescriptorError) as exc:
        error(f"{args.recording}: {exc}")
        return 1
    builder = None
    if canvas is not None:
        builder = StrokeBuilder(CanvasMapping.keep_aspect(decoder.aspect, *canvas),
                                settings.pressure_gamma)
    write = sys.stdout.write
    for e in dev.events:
        s = decoder.decode(e.data, e.t)
        if s is None:
            continue
        if builder is None:
            write(_sample_line(e.t_text, s.as_dict(full=args.all_fields)) + "\n")
        else:
            for ev in builder.feed(s):
                write(json.dumps(ev) + "\n")
    if builder is not None:
        for ev in builder.finish():
            write(json.dumps(ev) + "\n")
    sys.stdout.flush()
    print(f"sketchmo: {args.recording}: {decoder.stats.summary()} ({decoder.name} decoder, "
          f"x_max {decoder.x_max}, y_max {decoder.y_max}, pressure_max {decoder.pressure_max})",
          file=sys.stderr)
    return 0


def _canvas(text: str) -> tuple[float, float]:
    m = re.fullmatch(r"\s*(\d+(?:\.\d+)?)[xX](\d+(?:\.\d+)?)\s*", text)
    if not m or float(m.group(1)) <= 0 or float(m.group(2)) <= 0:
        raise ValueError(f"--strokes must be WxH in pixels (e.g. 600x600), not {text!r}")
    return float(m.group(1)), float(m.group(2))


# --- record --------------------------------------------------------------------------------------

def run_record(args: argparse.Namespace) -> int:
    from sketchmo.app.tablet.device import load_backend  # hidapi is imported only when needed

    got = _setup(args, lambda settings: _ids(args.device)
                 or parse_device_setting(settings.device)[1])
    if isinstance(got, int):
        return got
    settings, quirks, forced = got
    backend, reason = load_backend(settings.backend)
    if backend is None:
        error(f"cannot record: {reason}")
        return 1
    try:
        infos = list_devices(backend, quirks)
    except OSError as exc:
        error(f"cannot list HID devices ({exc})")
        return 1
    groups = find_tablet(infos, forced)
    if not groups:
        what = f"{forced[0]:04x}:{forced[1]:04x}" if forced else "pen tablet"
        error(f"no {what} found ({len(infos)} HID interface(s) seen); plug one in, or see `sketchmo tablet list`")
        return 1
    try:
        tablet = open_tablet(backend, groups[0], quirks)
    except TabletOpenError as exc:
        error(str(exc))
        return 1
    for note in tablet.notes:
        warn(note)
    out = Path(args.out)
    try:
        fh = open(out, "w", encoding="utf-8")
    except OSError as exc:
        tablet.close()
        error(f"{out}: cannot write ({exc.strerror or exc})")
        return 1
    print(f"sketchmo: recording {tablet.name} ({tablet.info.path_text}) to {out}; Ctrl-C stops",
          file=sys.stderr)
    n = 0
    try:
        with fh:
            write_recording(
                fh, name=tablet.name, vendor_id=tablet.info.vendor_id, product_id=tablet.info.product_id,
                descriptor=tablet.descriptor,
                comments=[f"recorded by sketchmo tablet record, {time.strftime('%Y-%m-%d %H:%M:%S')}",
                          f"backend {backend.name}, interface {tablet.info.interface}, "
                          f"path {tablet.info.path_text}, decoder {tablet.decoder.name}"])
            n = _record_events(tablet, fh, args.seconds, args.count)
    except KeyboardInterrupt:
        pass  # Ctrl-C before the first report
    finally:
        tablet.close()
    print(f"sketchmo: {n} report(s) written to {out}", file=sys.stderr)
    if args.json:
        print_json({"out": str(out), "device": tablet.name, "vendor_id": f"{tablet.info.vendor_id:04x}",
                    "product_id": f"{tablet.info.product_id:04x}", "reports": n})
    return 0


def _record_events(tablet: OpenTablet, fh: IO[str], seconds: float, count: int) -> int:
    """Write the tablet's reports as ``E:`` lines until ``seconds`` or ``count`` (0 = no
    limit), Ctrl-C or unplugging; returns how many were written."""
    n = 0
    start = time.monotonic()
    t0 = None
    try:
        while not (seconds and time.monotonic() - start >= seconds) and not (count and n >= count):
            try:
                data = tablet.read(RECORD_READ_TIMEOUT_MS)
            except OSError:
                warn("the tablet went away; recording stopped")
                break
            if not data:
                continue
            now = time.monotonic()
            t0 = now if t0 is None else t0
            fh.write(format_event_line(now - t0, data) + "\n")
            n += 1
            if n % RECORD_FLUSH_EVERY == 0:
                fh.flush()
    except KeyboardInterrupt:
        pass  # Ctrl-C is how a recording normally ends
    return n
