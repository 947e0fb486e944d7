"""The device layer (app/tablet: discovery, opening, device) driven by a fake hidapi whose
device objects replay real recorded reports from ../shared/tablets/recordings.

The fake stands in for hardware only: it offers what cython-hidapi offers (``enumerate()``
and ``device()`` with ``open_path``, ``get_report_descriptor``, ``read``, …) and behaves like
a tablet (unplugging makes ``read`` raise OSError, no access makes ``open_path`` raise).
Everything of ours runs for real, threads included.
"""
from __future__ import annotations

import errno
import sys
import threading
import time
import types
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from sketchmo.app.tablet.backend import Backend
from sketchmo.app.tablet.device import TabletInput, load_backend
from sketchmo.app.tablet.discovery import find_tablet, list_devices, parse_device_setting, udev_rule
from sketchmo.app.tablet.errors import TabletOpenError
from sketchmo.app.tablet.opening import open_tablet
from sketchmo.app.tablet.quirks import load_quirks, make_decoder
from sketchmo.app.tablet.recording import read_recording
from sketchmo.app.tablet.strokes import CanvasMapping, samples_to_strokes
from sketchmo.core.config import default_config, merge_tables

SHARED = Path(__file__).resolve().parents[1].parent / "shared"
RECORDINGS = SHARED / "tablets" / "recordings"
CANVAS = (600.0, 400.0)
QUIRKS = load_quirks()


# --- the fake hidapi -----------------------------------------------------------------------------

@dataclass
class FakeInterface:
    """One HID interface of a fake tablet: a descriptor and the reports it will send."""

    path: bytes
    vendor_id: int
    product_id: int
    interface: int
    usage_page: int
    usage: int
    descriptor: bytes
    reports: list[bytes]
    product: str = ""
    manufacturer: str = ""
    plugged: bool = True
    deny: bool = False                   # open_path fails with EACCES
    fail_after: int | None = None        # read raises OSError after this many reports (unplug)
    quiet: bool = False                  # sends nothing (e.g. compat interface in full mode)
    indexed_strings: dict[int, str] | None = None  # None = the hidraw backend: not supported
    features: list[bytes] = field(default_factory=list)
    writes: list[bytes] = field(default_factory=list)
    opens: int = 0
    closes: int = 0
    string_reads: list[int] = field(default_factory=list)

    @classmethod
    def from_recording(cls, name: str, path: bytes, interface: int, usage_page: int, usage: int,
                       **kw) -> "FakeInterface":
        dev = read_recording(RECORDINGS / name).devices[0]
        return cls(path, dev.vendor_id, dev.product_id, interface, usage_page, usage,
                   dev.descriptor, [e.data for e in dev.events], product=dev.name, **kw)

    def as_enumerate_dict(self) -> dict:
        return {"path": self.path, "vendor_id": self.vendor_id, "product_id": self.product_id,
                "serial_number": "", "release_number": 0x100, "manufacturer_string": self.manufacturer,
                "product_string": self.product, "usage_page": self.usage_page, "usage": self.usage,
                "interface_number": self.interface}


class FakeHidDevice:
    """Like ``hid.device()``: one handle, replaying its interface's reports from the start."""

    def __init__(self, world: "FakeHid") -> None:
        self.world = world
        self.iface: FakeInterface | None = None
        self.pos = 0

    def open_path(self, path: bytes) -> None:
        iface = self.world.by_path(path)
        if iface is None or not iface.plugged:
            raise OSError("open failed")
        if iface.deny:
            raise OSError(errno.EACCES, "Permission denied")
        iface.opens += 1
        self.iface = iface
        self.pos = 0

    def get_report_descriptor(self, max_length: int = 4096) -> list[int]:
        return list(self.iface.descriptor[:max_length])

    def read(self, max_length: int, timeout_ms: int = 0) -> list[int]:
        iface = self.iface
        if not iface.plugged:
            raise OSError("read error")
        if iface.fail_after is not None and self.pos >= iface.fail_after:
            self.world.unplug(iface.vendor_id, iface.product_id)
            raise OSError("read error")
        if iface.quiet or self.pos >= len(iface.reports):
            time.sleep(timeout_ms / 1000.0)
            return []
        data = iface.reports[self.pos]
        self.pos += 1
        return list(data[:max_length])

    def get_indexed_string(self, index: int) -> str:
        self.iface.string_reads.append(index)
        if self.iface.indexed_strings is None:
            raise OSError("hid_get_indexed_string: not supported by hidraw")
        self.world.on_string_read(self.iface, index)
        return self.iface.indexed_strings[index]

    def send_feature_report(self, buff) -> int:
        self.iface.features.append(bytes(buff))
        return len(buff)

    def write(self, buff) -> int:
        self.iface.writes.append(bytes(buff))
        return len(buff)

    def close(self) -> None:
        if self.iface is not None:
            self.iface.closes += 1


class FakeHid:
    """A set of fake interfaces, plug/unplug-able, as a hidapi backend."""

    def __init__(self, *interfaces: FakeInterface, name: str = "hidraw") -> None:
        self.interfaces = list(interfaces)
        self.name = name
        self.lock = threading.Lock()

    def by_path(self, path: bytes) -> FakeInterface | None:
        return next((i for i in self.interfaces if i.path == path), None)

    def enumerate(self, vendor_id: int = 0, product_id: int = 0) -> list[dict]:
        with self.lock:
            return [i.as_enumerate_dict() for i in self.interfaces if i.plugged]

    def device(self) -> FakeHidDevice:
        return FakeHidDevice(self)

    def unplug(self, vid: int, pid: int) -> None:
        with self.lock:
            for i in self.interfaces:
                if (i.vendor_id, i.product_id) == (vid, pid):
                    i.plugged = False

    def plug(self, vid: int, pid: int) -> None:
        with self.lock:
            for i in self.interfaces:
                if (i.vendor_id, i.product_id) == (vid, pid):
                    i.plugged, i.fail_after = True, None

    def on_string_read(self, iface: FakeInterface, index: int) -> None:
        if index == 200:  # Huion: full mode; the compat pen interface goes quiet
            for i in self.interfaces:
                if i.vendor_id == iface.vendor_id and i is not iface:
                    i.quiet = True

    def backend(self) -> Backend:
        return Backend(self.name, self.enumerate, self.device)

    def as_module(self) -> types.ModuleType:
        """The fake as an importable ``hidraw``/``hid`` module (for the CLI tests)."""
        mod = types.ModuleType(self.name)
        mod.enumerate = self.enumerate
        mod.device = self.device
        return mod


def huion_hs610(**kw) -> list[FakeInterface]:
    """HS610: interface 0 = vendor page (full-mode reports), 1 = Digitizer Pen (compat)."""
    probe = (SHARED / "tablets" / "raw" / "huion_hs610" / "probe.txt").read_text().splitlines()
    block = next(bytes.fromhex(" ".join(l.split()[2:])) for l in probe if l.startswith("S C8 "))
    strings = {200: block[2:-1].decode("utf-16-le")} if kw.pop("libusb", False) else None
    return [
        FakeInterface.from_recording(kw.pop("full_recording", "huion_hs610_enabled_pen_pressure.hid"),
                                     b"fake:huion:0", 0, 0xFF00, 0x0001, indexed_strings=strings),
        FakeInterface.from_recording(kw.pop("compat_recording", "huion_hs610_default_pen_pressure.hid"),
                                     b"fake:huion:1", 1, 0x000D, 0x0002, indexed_strings=strings, **kw),
    ]


def xppen_deco01v2(recording: str = "xppen_deco01v2_pen_pressure.hid", **kw) -> list[FakeInterface]:
    keyboard = FakeInterface.from_recording("xppen_deco01v2_frame_buttons.hid", b"fake:xp:0", 0, 0x0001, 0x0002)
    pen = FakeInterface.from_recording(recording, b"fake:xp:1", 1, 0x000D, 0x0002, **kw)
    return [keyboard, pen]


def keyboard() -> FakeInterface:
    return FakeInterface(b"fake:kbd:0", 0x046D, 0xC31C, 0, 0x0001, 0x0006,
                         bytes.fromhex("05 01 09 06 a1 01 75 08 95 08 81 02 c0"), [], product="Keyboard K120")


def config(**tablet) -> dict:
    """The shipped config with fast rescans and reads (and ``tablet`` overrides)."""
    return merge_tables(default_config(), {"tablet": {"rescan_interval_s": 0.02, "read_timeout_ms": 2, **tablet}})


def pump(ti: TabletInput, until, timeout: float = 10.0, mouse=None) -> list[dict]:
    """poll() like a GUI frame loop until ``until(events, ti)`` holds."""
    events: list[dict] = []
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        events += ti.poll(mouse)
        if until(events, ti):
            return events
        time.sleep(0.002)
    raise AssertionError(f"timed out; device={ti.device_name!r} messages={ti.messages} events={len(events)}")


def offline_events(iface: FakeInterface, reports: list[bytes], quirks=QUIRKS, **kw) -> tuple[list[dict], object]:
    """What the same reports give through the pure decode -> strokes pipeline directly (times aside)."""
    dec = make_decoder(iface.descriptor, quirks.for_device(iface.vendor_id, iface.product_id), **kw)
    samples = [s for r in reports if (s := dec.decode(r, 0.0)) is not None]
    mapping = CanvasMapping.keep_aspect(dec.aspect, *CANVAS)
    return [ev for stroke in samples_to_strokes(samples, mapping) for ev in stroke], dec


def shape(events: list[dict]) -> list[tuple]:
    return [(e["type"], e["x"], e["y"], e["p"]) for e in events]


# --- tests --------------------------------------------------------------------------------------------

def test_list_devices_says_which_look_like_pens_and_why():
    world = FakeHid(*huion_hs610(), keyboard())
    infos = list_devices(world.backend(), QUIRKS, probe=True)
    by_path = {i.path: i for i in infos}
    pen = by_path[b"fake:huion:1"]
    assert pen.looks_like_pen and pen.pen_application
    assert pen.reasons == [
        "top collection is Pen on the Digitizer page 0D",
        "vendor 256c is in the quirks table (Huion HS610)",
        "descriptor: pen report 0x0a (10 bytes, x_max 32767, y_max 32767, pressure_max 8191)",
    ]
    vendor = by_path[b"fake:huion:0"]
    assert vendor.looks_like_pen and not vendor.pen_application
    assert vendor.reasons[-1] == ("descriptor declares no pen report; the quirks' huion_v2_full "
                                  "decoder reads it once switched to full mode")
    kbd = by_path[b"fake:kbd:0"]
    assert not kbd.looks_like_pen and kbd.reasons == ["top collection 0001:0006 is not a pen digitizer"]
    assert [[m.path for m in g] for g in find_tablet(infos)] == [[b"fake:huion:1", b"fake:huion:0"]]


def test_hidraw_huion_stays_in_compat_mode_and_says_why():
    ifaces = huion_hs610()
    world = FakeHid(*ifaces, name="hidraw")
    expected, dec = offline_events(ifaces[1], ifaces[1].reports)
    with TabletInput(config(), CANVAS, backend=world.backend()) as ti:
        events = pump(ti, lambda ev, ti: len(ev) >= len(expected))
        assert ti.device_name == "Huion HS610"
        assert "string descriptor 200" in ti.messages[0] and "hidraw backend cannot read" in ti.messages[0]
    assert dec.name == "descriptor" and dec.x_max == 32767
    assert shape(events) == shape(expected)
    assert [e["type"] for e in events].count("down") == 1 and events[-1]["type"] == "up"
    assert ifaces[0].string_reads == [200]


def test_huion_full_mode_when_the_backend_can_read_string_200():
    ifaces = huion_hs610(libusb=True)
    world = FakeHid(*ifaces, name="hid")
    expected, dec = offline_events(ifaces[0], ifaces[0].reports)
    assert dec.name == "huion_v2_full" and (dec.x_max, dec.y_max) == (50800, 31750)
    with TabletInput(config(backend="hid"), CANVAS, backend=world.backend()) as ti:
        events = pump(ti, lambda ev, ti: len(ev) >= len(expected))
        assert ti.messages == ["tablet: Huion HS610"]
    assert shape(events) == shape(expected)
    assert ifaces[1].closes == ifaces[1].opens  # the quiet compat interface is not kept open
    assert max(e["p"] for e in events) == 1.0  # the recording reaches 8191


def test_unplug_mid_stroke_ends_the_stroke_then_mouse_then_replug_resumes():
    recording = "xppen_deco01v2_pen_pressure.hid"
    probe = xppen_deco01v2(recording)[1]
    dec = make_decoder(probe.descriptor, QUIRKS.for_device(probe.vendor_id, probe.product_id))
    tips = [i for i, r in enumerate(probe.reports) if (s := dec.decode(r)) and s.tip]
    cut = tips[0] + 40  # well inside the first stroke
    assert cut in tips
    ifaces = xppen_deco01v2(recording, fail_after=cut)
    world = FakeHid(*ifaces)
    expected, _ = offline_events(ifaces[1], ifaces[1].reports[:cut])  # ends with finish()'s up
    assert shape(expected)[-1] == ("up", *shape(expected)[-2][1:])  # at the last point, its pressure
    with TabletInput(config(), CANVAS, backend=world.backend()) as ti:
        # (Before the tablet connects the device is "mouse" too, with no message yet.)
        events = pump(ti, lambda ev, ti: ti.device_name == "mouse" and bool(ti.messages)
                      and ti.messages[-1].endswith("disconnected; using the mouse"))
        assert shape(events) == shape(expected)  # nothing lost, nothing invented
        assert events[-1]["t"] == events[-2]["t"]
        assert ti.messages == ["tablet: XP-Pen Deco 01 V2", "tablet XP-Pen Deco 01 V2 disconnected; using the mouse"]
        assert not ti.connected and ti.hover is None
        # The mouse now draws (pressure 1.0, canvas pixels); off the canvas it draws nothing
        # (not pressed onto the edge) and goes on when it is back.
        assert ti.poll((10.0, 20.0, True)) == [{"type": "down", "t": pytest.approx(time.monotonic(), abs=5), "x": 10.0, "y": 20.0, "p": 1.0}]
        assert ti.poll((700.0, 25.0, True)) == []
        assert [(e["type"], e["x"]) for e in ti.poll((590.0, 25.0, True))] == [("move", 590.0)]
        up = ti.poll((730.0, 25.0, False))
        assert [(e["type"], e["x"]) for e in up] == [("up", 600.0)]
        # Plug it in again: the tablet resumes.
        world.plug(0x28BD, 0x0905)
        again = pump(ti, lambda ev, ti: ti.connected and any(e["type"] == "down" for e in ev))
        assert ti.device_name == "XP-Pen Deco 01 V2"
        assert ti.messages[-1] == "tablet: XP-Pen Deco 01 V2"
        assert again[0]["type"] == "down" and shape(again)[0] == shape(expected)[0]


def test_no_permission_gives_one_udev_message_then_the_mouse():
    ifaces = xppen_deco01v2()
    for i in ifaces:
        i.deny = True
    world = FakeHid(*ifaces)
    with TabletInput(config(), CANVAS, backend=world.backend()) as ti:
        pump(ti, lambda ev, ti: bool(ti.messages))
        time.sleep(0.2)  # ten rescans or so
        ti.poll()
        assert len(ti.messages) == 1, ti.messages
        msg = ti.message
        assert msg.startswith("no permission to open XP-Pen Deco 01 V2")
        if sys.platform.startswith("linux"):
            assert udev_rule(0x28BD, "hidraw") in msg and "udevadm" in msg
            assert udev_rule(0x28BD, "hidraw") == 'KERNEL=="hidraw*", ATTRS{idVendor}=="28bd", TAG+="uaccess"'
        assert msg.endswith("using the mouse") and "\n" not in msg
        assert ti.device_name == "mouse"
        assert [e["type"] for e in ti.poll((5.0, 5.0, True))] == ["down"]
        assert sum(i.opens for i in ifaces) == 0


def test_without_hidapi_the_app_runs_on_the_mouse(monkeypatch):
    monkeypatch.setitem(sys.modules, "hid", None)      # as if the package were not installed
    monkeypatch.setitem(sys.modules, "hidraw", None)
    backend, reason = load_backend("auto")
    assert backend is None and reason.startswith("hidapi is not usable")
    with TabletInput(config(), CANVAS) as ti:
        assert ti.device_name == "mouse" and ti.message.startswith("hidapi is not usable")
        assert ti.message.endswith("; using the mouse")
        assert [e["type"] for e in ti.poll((1.0, 1.0, True)) + ti.poll((2.0, 1.0, False))] == ["down", "up"]
    assert load_backend("usb")[1].startswith("[tablet] backend must be")


def test_config_mouse_and_bad_device_setting():
    world = FakeHid(*xppen_deco01v2())
    with TabletInput(config(device="mouse"), CANVAS, backend=world.backend()) as ti:
        time.sleep(0.05)
        assert ti.poll() == [] and ti.messages == [] and ti._thread is None
    with TabletInput(config(device="wacom"), CANVAS, backend=world.backend()) as ti:
        assert ti.messages == ['[tablet] device must be "", "mouse" or "VID:PID" in hex, not \'wacom\'; using the mouse']
    with TabletInput(config(device="mouse", pressure_gamma="soft", mouse_pressure=0.5), CANVAS) as ti:
        assert ti.messages == ["[tablet] pressure_gamma = 'soft' is not valid; using 1.0"]
        assert ti.poll((1.0, 1.0, True))[0]["p"] == 0.5
    assert parse_device_setting(" 28BD:0905 ") == ("forced", (0x28BD, 0x0905))
    assert parse_device_setting("") == ("auto", None)


def test_forced_device_wins_and_a_missing_one_is_reported_once():
    world = FakeHid(*huion_hs610(), *xppen_deco01v2())
    with TabletInput(config(device="28bd:0905"), CANVAS, backend=world.backend()) as ti:
        pump(ti, lambda ev, ti: ti.connected)
        assert ti.device_name == "XP-Pen Deco 01 V2"
    with TabletInput(config(device="dead:beef"), CANVAS, backend=world.backend()) as ti:
        pump(ti, lambda ev, ti: bool(ti.messages))
        time.sleep(0.1)
        ti.poll()
        assert ti.messages == ["tablet dead:beef ([tablet] device) not found; using the mouse"]


def test_penstation2_gets_the_mode_feature_report_and_the_legacy_decoder():
    iface = FakeInterface.from_recording("wacom_penstation2_056a_0061.hid", b"fake:wacom:0", 0, 0x000D, 0x0001)
    world = FakeHid(iface)
    expected, dec = offline_events(iface, iface.reports)
    assert dec.name == "wacom_graphire"
    with TabletInput(config(), CANVAS, backend=world.backend()) as ti:
        events = pump(ti, lambda ev, ti: len(ev) >= len(expected))
        assert ti.device_name == "Wacom PenStation2"
    assert shape(events) == shape(expected)
    assert iface.features == [b"\x02\x02"]


def test_open_tablet_does_not_send_the_xppen_init_by_default():
    ifaces = xppen_deco01v2()
    tablet = open_tablet(FakeHid(*ifaces).backend(), find_tablet(list_devices(FakeHid(*ifaces).backend(), QUIRKS))[0], QUIRKS)
    try:
        assert tablet.info.path == b"fake:xp:1" and tablet.decoder.name == "descriptor"
        assert tablet.read_size == 64 and tablet.notes == []
        assert all(i.writes == [] and i.features == [] for i in ifaces)
        assert tablet.read(5) == ifaces[1].reports[0]
    finally:
        tablet.close()
    # A keyboard-only "tablet" (forced) has no pen interface: a clear error.
    with pytest.raises(TabletOpenError, match="no interface carries pen reports"):
        open_tablet(FakeHid(ifaces[0]).backend(), [list_devices(FakeHid(ifaces[0]).backend(), QUIRKS)[0]], QUIRKS)


def test_mouse_does_not_draw_while_the_pen_is_in_range():
    world = FakeHid(*xppen_deco01v2("xppen_deco01v2_pen_buttons.hid"))  # hovers, never touches
    with TabletInput(config(), CANVAS, backend=world.backend()) as ti:
        pump(ti, lambda ev, ti: ti.hover is not None)
        assert ti.poll((10.0, 10.0, True)) == []  # the pen's own pointer click: ignored
        assert ti.poll((10.0, 10.0, False)) == []
        # Control: once the tablet is gone, the same click draws.
        world.unplug(0x28BD, 0x0905)
        pump(ti, lambda ev, ti: ti.device_name == "mouse")
        assert [e["type"] for e in ti.poll((10.0, 10.0, True)) + ti.poll((10.0, 10.0, False))] == ["down", "up"]


def test_canvas_rect_and_resize():
    with TabletInput(config(device="mouse"), (100, 50, 300, 200)) as ti:
        assert [(e["x"], e["y"]) for e in ti.poll((400.0, 10.0, True))] == []  # outside: no stroke
        ti.set_canvas((800, 600))
        assert ti.poll((400.0, 10.0, True)) == []  # still the same press: a stroke needs a new one
        ti.poll((400.0, 10.0, False))
        assert [(e["x"], e["y"]) for e in ti.poll((400.0, 10.0, True))] == [(400.0, 10.0)]
