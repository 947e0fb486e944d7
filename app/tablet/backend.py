"""What the tablet layer needs of hidapi, as types: a device handle and a backend (a
hidapi module, or a fake with the same entry points in tests). Importing this module
imports no hidapi; :func:`sketchmo.app.tablet.device.load_backend` does, when asked.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Protocol

__all__ = ["HidDevice", "Backend", "DESCRIPTOR_MAX_BYTES"]

#: Largest report descriptor asked of a device (HID_MAX_DESCRIPTOR_SIZE in Linux and hidapi).
DESCRIPTOR_MAX_BYTES = 4096


class HidDevice(Protocol):
    """The part of cython-hidapi's ``hid.device`` used here (a fake offers the same)."""

    def open_path(self, path: bytes) -> None: ...
    def get_report_descriptor(self, max_length: int = DESCRIPTOR_MAX_BYTES) -> list[int]: ...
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
