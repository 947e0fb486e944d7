"""Pen-tablet input: HID report-descriptor and hid-recorder parsing, pen report layouts,
decoders and quirks, canvas mapping and strokes (pure, testable headless), and the hidapi
device layer with hot-plug and the mouse fallback (device).
"""
