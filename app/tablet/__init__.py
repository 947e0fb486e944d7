"""Pen-tablet input: HID bytes -> pen samples -> stroke events, plus the device layer.

Pure parsing (no device access, testable headless)::

    items.py       descriptor bytes -> items; item tags by name
    parser.py      items -> descriptor.py's ReportDescriptor (collections, fields, reports)
    usages.py      usage pages, usages and units by name
    layout.py      the pen report(s) of a descriptor (roles: tip, x, pressure, …)
    samples.py     PenSample, DecodeStats, the PenDecoder interface
    decoders.py    descriptor-driven and per-model (old Wacom, Huion full mode) decoders
    quirks.py      vendor quirks (config/tablets.toml), Huion's parameter block, make_decoder
    strokes.py     pressure curve, tablet -> canvas mapping, stroke events
    recording.py   hid-recorder files (the shared real data, ``sketchmo tablet record``)

Devices (hidapi is imported only by device.py, and only when asked)::

    backend.py     the hidapi types; discovery.py finds tablets; opening.py opens one
    device.py      TabletInput: the GUI's pen input with hot-plug and the mouse fallback

All errors are in errors.py and are ``SketchmoError``s (one-line messages).
"""
