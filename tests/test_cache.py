"""The cache file: CRCs checked once (by the writer, or on the first load of a file it did
not write), and again whenever the file's size or time changes."""
from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from sketchmo.core.build.cache import (CACHE_VERSION, MMAP_MIN_BYTES, CacheError, load_arrays,
                                       save_arrays, verified_record)
from sketchmo.core.library.scan import load_library


@pytest.fixture(scope="module")
def bodies(shared) -> np.ndarray:
    """Every frame's joint rotations of subject 02's real motions (a few MB)."""
    lib = load_library(shared / "mocap" / "cmu" / "02")
    body = np.concatenate([m.rotations for m in lib.motions])
    assert body.nbytes >= 2 * MMAP_MIN_BYTES
    return body


def _write(path, body):
    meta = {"version": CACHE_VERSION, "key": "k"}
    save_arrays(path, {"frame_body": body, "small": np.arange(10)}, meta)


def test_written_file_loads_mapped_and_remembered(bodies, tmp_path):
    path = tmp_path / "index-a.npz"
    _write(path, bodies)
    assert verified_record(path).is_file()
    arrays, meta = load_arrays(path, "k")
    assert isinstance(arrays["frame_body"], np.memmap)
    np.testing.assert_array_equal(arrays["frame_body"], bodies)
    np.testing.assert_array_equal(arrays["small"], np.arange(10))


def test_a_copied_in_file_is_checked_once(bodies, tmp_path):
    path = tmp_path / "index-a.npz"
    _write(path, bodies)
    other = tmp_path / "index-b.npz"
    shutil.copy(path, other)  # new mtime, no record of its own
    assert not verified_record(other).exists()
    load_arrays(other, "k")
    assert verified_record(other).is_file()


def _damage(path, offset: int, keep_time: bool) -> None:
    st = path.stat()
    data = bytearray(path.read_bytes())
    data[offset:offset + 64] = bytes(64)
    path.write_bytes(bytes(data))
    if keep_time:
        os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))


def test_rewritten_or_truncated_files_are_checked_again(bodies, tmp_path):
    path = tmp_path / "index-a.npz"
    _write(path, bodies)
    # bytes zeroed inside the large (mapped) member, the file rewritten: CRC fails
    _damage(path, path.stat().st_size // 2, keep_time=False)
    with pytest.raises(CacheError, match="corrupted"):
        load_arrays(path, "k")
    # truncated, even with the old mtime put back: the size differs
    _write(path, bodies)
    st = path.stat()
    data = path.read_bytes()
    path.write_bytes(data[: len(data) - 1000])
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    with pytest.raises(CacheError, match="corrupted"):
        load_arrays(path, "k")


def test_small_members_are_always_crc_checked(bodies, tmp_path):
    """Small members are read whole, so zipfile's own CRC check covers them even when the
    file's size and time match its record."""
    path = tmp_path / "index-a.npz"
    _write(path, bodies)
    data = path.read_bytes()
    at = data.rindex(np.arange(10).tobytes())  # the small member's array data
    _damage(path, at, keep_time=True)
    with pytest.raises(CacheError, match="corrupted"):
        load_arrays(path, "k")


def _pathlib_fingerprint(root):
    """The fingerprint as it was computed with pathlib (rglob, sorted Paths): cache keys
    written before the scandir walk must stay valid."""
    import hashlib
    from sketchmo.core.build.cache import _sha1

    h = hashlib.sha256()
    files = sorted(p for p in root.rglob("*") if p.is_file()
                   and (p.suffix.lower() in {".amc", ".asf", ".bvh"} or p.name == "index.csv"))
    for f in files:
        h.update(f.relative_to(root).as_posix().encode() + b"\0" + _sha1(f).encode() + b"\n")
    return h.hexdigest()


def test_fingerprint_walk_keeps_the_keys(shared, tmp_path):
    """The scandir walk lists the same files in the same order as sorted pathlib paths
    (component by component: "a/b" before "a-c", which string order would swap), so a
    library keeps its cache key; a first and a remembered (manifest) pass agree."""
    from sketchmo.core.build.cache import _content_files, library_fingerprint

    root = shared / "mocap"
    listed = [rel for rel, _ in _content_files(root)]
    assert len(listed) > 100 and any("/" in rel for rel in listed)
    assert listed == [p.relative_to(root).as_posix() for p in sorted(
        p for p in root.rglob("*") if p.is_file()
        and (p.suffix.lower() in {".amc", ".asf", ".bvh"} or p.name == "index.csv"))]
    expected = _pathlib_fingerprint(root)
    assert library_fingerprint(root, tmp_path) == expected  # SHA-1s computed
    assert library_fingerprint(root, tmp_path) == expected  # SHA-1s from the manifest
    one = next(p for p in (root / "cmu").rglob("*.amc"))
    assert _content_files(one) == [(one.name, one.stat())]
