"""A private Xvfb for the GUI tests and benchmark.

Xvfb picks a free display number itself (``-displayfd``) and writes it to a pipe, so
nothing probes lock files and nothing races another X server for a number.
"""
from __future__ import annotations

import os
import select
import shutil
import subprocess
import time
from pathlib import Path

#: Where every X server puts its sockets (fixed by X11 itself, not a scratch folder).
X11_SOCKETS = Path("/tmp/.X11-unix")


def start_xvfb(size: str = "1600x1000", timeout_s: float = 15.0) -> tuple[subprocess.Popen, dict]:
    """Start Xvfb; return the process and an environment whose DISPLAY points at it (with
    software OpenGL). Raises RuntimeError if Xvfb is missing or does not come up."""
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        raise RuntimeError("Xvfb is not installed (apt-get install xvfb libgl1-mesa-dri libglx-mesa0)")
    read_fd, write_fd = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(write_fd), "-screen", "0", f"{size}x24",
                             "-nolisten", "tcp", "-noreset"], pass_fds=(write_fd,),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_fd)
    try:
        ready, _, _ = select.select([read_fd], [], [], timeout_s)
        number = os.read(read_fd, 64).decode().strip() if ready else ""
    finally:
        os.close(read_fd)
    # The number is written a moment before the socket accepts connections: wait for it.
    deadline = time.monotonic() + timeout_s
    while (number.isdigit() and not (X11_SOCKETS / f"X{number}").exists()
           and proc.poll() is None and time.monotonic() < deadline):
        time.sleep(0.02)
    if not number.isdigit() or not (X11_SOCKETS / f"X{number}").exists():
        proc.kill()
        raise RuntimeError("Xvfb did not start")
    env = dict(os.environ, DISPLAY=f":{number}", LIBGL_ALWAYS_SOFTWARE="1")
    return proc, env
