"""A private Xvfb for the GUI tests and benchmark.

Xvfb picks a free display number itself (``-displayfd``) and writes it to a pipe, so
nothing probes lock files and nothing races another X server for a number.
"""
from __future__ import annotations

import os
import select
import shutil
import subprocess
import tempfile
import ctypes
import ctypes.util
import time


def start_xvfb(size: str = "1600x1000", timeout_s: float = 15.0) -> tuple[subprocess.Popen, dict]:
    """Start Xvfb; return the process and an environment whose DISPLAY points at it (with
    software OpenGL). Raises RuntimeError if Xvfb is missing or does not come up."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise RuntimeError("Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libglx-mesa0)")
    read_fd, write_fd = os.pipe()
    log = tempfile.TemporaryFile()
    proc = subprocess.Popen([xvfb, "-displayfd", str(write_fd), "-screen", "0", f"{size}x24",
                             "-nolisten", "tcp", "-noreset"], pass_fds=(write_fd,),
                            stdout=subprocess.DEVNULL, stderr=log)
    os.close(write_fd)
    # Read up to the newline: Xvfb may write the number and the newline separately, and
    # dies ("cannot write display number") if the pipe is closed in between.
    data = b""
    deadline = time.monotonic() + timeout_s
    try:
        while not data.endswith(b"\n") and time.monotonic() < deadline:
            ready, _, _ = select.select([read_fd], [], [], max(0.0, deadline - time.monotonic()))
            chunk = os.read(read_fd, 64) if ready else b""
            if not chunk:
                break
            data += chunk
    finally:
        os.close(read_fd)
    number = data.decode().strip()
    # The number is written a moment before the server accepts clients: wait until one
    # can connect (what GLFW will do), asking Xlib itself.
    if not number.isdigit() or not _wait_accepting(f":{number}", proc, timeout_s):
        proc.kill()
        log.seek(0)
        last = [ln for ln in log.read().decode(errors="replace").splitlines() if ln.strip()][-3:]
        raise RuntimeError(f"Xvfb did not start (display {number or '?'}): {' | '.join(last)}")
    env = dict(os.environ, DISPLAY=f":{number}", LIBGL_ALWAYS_SOFTWARE="1")
    # GLFW 3.4 takes Wayland when a session offers it; the app must come up on this server.
    env.pop("WAYLAND_DISPLAY", None)
    env["XDG_SESSION_TYPE"] = "x11"
    return proc, env


def _wait_accepting(display: str, proc: subprocess.Popen, timeout_s: float) -> bool:
    name = ctypes.util.find_library("X11")
    if name is None:  # no Xlib to ask: give the server a moment
        time.sleep(1.0)
        return proc.poll() is None
    xlib = ctypes.CDLL(name)
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    deadline = time.monotonic() + timeout_s
    while proc.poll() is None and time.monotonic() < deadline:
        handle = xlib.XOpenDisplay(display.encode())
        if handle:
            xlib.XCloseDisplay(handle)
            return True
        time.sleep(0.02)
    return False
