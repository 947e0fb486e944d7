"""The parallel scan's worker processes do not outlive the process that started them."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest


def _children(pid: int) -> list[int]:
    kids: list[int] = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids += [int(k) for k in (task / "children").read_text().split()]
    return kids


def _alive(pid: int) -> bool:
    """Running (not gone, not a zombie left for init to reap)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_scan_workers_exit_when_the_parent_is_killed(shared, tmp_path):
    script = tmp_path / "scan.py"
    script.write_text(
        "from sketchmo.core.library.scan import scan_library\n"
        "if __name__ == '__main__':\n"
        f"    scan_library({str(shared / 'mocap' / 'cmu')!r}, workers=2)\n", encoding="utf-8")
    parent = subprocess.Popen([sys.executable, str(script)])
    try:
        deadline = time.monotonic() + 120
        workers: list[int] = []
        while time.monotonic() < deadline and parent.poll() is None:
            workers = [k for k in _children(parent.pid)
                       if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()
                       and b"resource_tracker" not in Path(f"/proc/{k}/cmdline").read_bytes()]
            if len(workers) >= 2:
                break
            time.sleep(0.2)
        assert len(workers) >= 2, "the scan did not start its workers"
        time.sleep(1.0)  # the workers are busy with their first folders
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
        deadline = time.monotonic() + 15
        while time.monotonic() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.2)
        assert not any(_alive(w) for w in workers)
    finally:
        if parent.poll() is None:
            parent.kill()
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)


def test_symlinked_folders_are_scanned_once_and_a_link_loop_ends(shared, tmp_path):
    """A library assembled from links to where the data lives (a common set-up) held no
    motions: the scan, like pathlib's rglob, did not follow symlinked folders."""
    from sketchmo.core.build.cache import library_fingerprint
    from sketchmo.core.library.scan import motion_files, scan_library

    lib = tmp_path / "lib"
    lib.mkdir()
    (lib / "02").symlink_to(shared / "mocap" / "cmu" / "02", target_is_directory=True)
    (lib / "loop").mkdir()
    (lib / "loop" / "back").symlink_to(lib, target_is_directory=True)  # lib/loop/back -> lib
    files = motion_files(lib)
    real = sorted((shared / "mocap" / "cmu" / "02").glob("*.amc"))
    assert [f.name for f in files] == [f.name for f in real]
    scan = scan_library(lib)
    assert len(scan.items) == len(real) and not scan.skipped
    # The cache fingerprint sees the linked files too (else the cache would not notice
    # the link going away), and the loop does not change it.
    cache = tmp_path / "cache"
    cache.mkdir()
    linked = library_fingerprint(lib, cache)
    (lib / "02").unlink()
    assert library_fingerprint(lib, cache) != linked
