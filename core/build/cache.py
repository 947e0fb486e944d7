"""The on-disk cache of built libraries: content fingerprint and atomic array store.

The cache file is keyed by the library's content and by every parameter that changes the
index. Content: every motion file, skeleton and CMU ``index.csv`` below the library folder,
each by relative path, size, modification time and a SHA-1 of its bytes (the SHA-1s are
remembered in a manifest and recomputed only for files whose size or time changed).
Writing is atomic (temp file + rename), so a crash mid-write never leaves a cache that
loads wrong. Every member's zip CRC is checked once: the writer knows its data, and a
file read in full once is remembered (its size and mtime, in a small ``.verified`` file
beside it); a file whose size or time differs from that record (truncated, rewritten,
copied in) is streamed through the CRC check again, and a corrupted one is reported in
one line and rebuilt. Small members are read whole, and reading checks their CRC.
"""
from __future__ import annotations

import hashlib
import json
import os
import shutil
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from sketchmo.core.errors import SketchmoError
from sketchmo.core.library.scan import library_files

#: Bump when the cache layout or anything computed into it changes (5: the motion graph
#: and the scan's warnings are always stored; 6: the in-motion search's frame features
#: and the index's directions × visibility are stored, large members memory-mapped; 7: a
#: trial of a halfway spine, reverted, so caches it wrote are stale; 9: the k-d tree's
#: node buffer and point order are stored; 10: they are not, the tree is built on load).
CACHE_VERSION = 10


_CONTENT_SUFFIXES = (".amc", ".asf", ".bvh")


def _content_files(root: Path) -> list[tuple[str, os.stat_result]]:
    """Every content file below ``root`` (or ``root`` itself, a file) as the scan walks the
    folder (:func:`~sketchmo.core.library.scan.library_files`): its path relative to the
    library's folder, POSIX style, and its stat, in the order of sorted paths."""
    return library_files(root, _CONTENT_SUFFIXES, ("index.csv",))


def _sha1(path: Path) -> str:
    h = hashlib.sha1()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def verified_record(index_path: Path) -> Path:
    """The file that remembers the size and mtime of an index file whose CRCs passed."""
    return index_path.with_name(index_path.name + ".verified")


def _stat_record(path: Path) -> bytes:
    st = path.stat()
    return json.dumps({"size": st.st_size, "mtime_ns": st.st_mtime_ns}).encode()


def _is_verified(path: Path) -> bool:
    try:
        return verified_record(path).read_bytes() == _stat_record(path)
    except OSError:
        return False


def _remember_verified(path: Path) -> None:
    try:
        _atomic_write_bytes(verified_record(path), _stat_record(path))
    except OSError:
        pass  # next load checks the CRCs again


def motions_folder(index_path: Path) -> Path:
    """The folder of per-motion arrays that belongs to an index file."""
    return index_path.with_name(index_path.stem.replace("index-", "motions-"))


def _root_key(root: Path) -> str:
    return hashlib.sha1(str(Path(root).resolve()).encode()).hexdigest()[:16]


def prune_superseded(cache: Path, root: Path, index_path: Path) -> None:
    """Remember which cache files are the library's current ones and delete the files an
    earlier build of the same library (other content or parameters) left behind."""
    marker = cache / f"current-{_root_key(root)}.txt"
    try:
        previous = marker.read_text(encoding="utf-8").strip()
    except OSError:
        previous = ""
    if previous and previous != index_path.name:
        old = cache / previous
        old.unlink(missing_ok=True)
        verified_record(old).unlink(missing_ok=True)
        shutil.rmtree(motions_folder(old), ignore_errors=True)
    if previous != index_path.name:
        _atomic_write_bytes(marker, index_path.name.encode())


def library_fingerprint(root: Path, cache: Path) -> str:
    """SHA-256 over (relative path, SHA-1) of every content file, reusing remembered SHA-1s
    of files whose size and mtime are unchanged."""
    root = Path(root)
    manifest_path = cache / f"manifest-{_root_key(root)}.json"
    try:
        manifest = json.loads(manifest_path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        manifest = {}
    new_manifest = {}
    h = hashlib.sha256()
    base = root if root.is_dir() else root.parent
    for rel, st in _content_files(root):
        old = manifest.get(rel)
        if old and old[0] == st.st_size and old[1] == st.st_mtime_ns:
            digest = old[2]
        else:
            digest = _sha1(base / rel)
        new_manifest[rel] = [st.st_size, st.st_mtime_ns, digest]
        h.update(rel.encode() + b"\0" + digest.encode() + b"\n")
    if new_manifest != manifest:
        _atomic_write_bytes(manifest_path, json.dumps(new_manifest).encode())
    return h.hexdigest()


def _atomic_write(path: Path, write) -> None:
    """Write through ``write(fileobj)`` to a temp file beside ``path``, fsync, rename: a
    crash mid-write leaves the old file (or none), never a half-written one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    _atomic_write(path, lambda fh: fh.write(data))


#: Array data in the cache starts at multiples of this many bytes: a memory map of a
#: misaligned float32 array is not handed to BLAS (numpy's fallback loop is several
#: times slower).
ALIGN = 64
_PAD_FIELD = 0x5350  # a private zip extra-field id ("PS"), ignored by readers


def _write_aligned_npz(fh, arrays: dict[str, np.ndarray]) -> None:
    """An .npz (stored, not compressed) whose members' array data are ALIGN-aligned:
    padding goes into each member's local-header extra field."""
    with zipfile.ZipFile(fh, "w", zipfile.ZIP_STORED, allowZip64=True) as zf:
        for name, arr in arrays.items():
            arr = np.ascontiguousarray(arr)
            info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_STORED
            zip64 = arr.nbytes > (1 << 30)  # zipfile appends its 20-byte zip64 field
            start = zf.fp.tell() + 30 + len(info.filename.encode()) + 4 + (20 if zip64 else 0)
            pad = -start % ALIGN
            info.extra = _PAD_FIELD.to_bytes(2, "little") + pad.to_bytes(2, "little") + bytes(pad)
            with zf.open(info, "w", force_zip64=zip64) as out:
                np.lib.format.write_array(out, arr, allow_pickle=False)


def save_arrays(path: Path, arrays: dict[str, np.ndarray], meta: dict) -> None:
    """Write arrays and a JSON meta record as one .npz, atomically, array data aligned
    for memory mapping."""
    header = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    verified_record(path).unlink(missing_ok=True)
    _atomic_write(path, lambda fh: _write_aligned_npz(fh, {"__meta__": header, **arrays}))
    _remember_verified(path)  # written from memory: nothing to check


class CacheError(SketchmoError):
    """A cache file is unreadable, truncated, corrupted or stale (one-line message)."""


#: Members at least this large are memory-mapped, not read into memory.
MMAP_MIN_BYTES = 1 << 20


def _verify_member(zf: zipfile.ZipFile, info: zipfile.ZipInfo) -> None:
    """Stream one member through its CRC check without keeping it (zipfile raises
    BadZipFile at the end on a mismatch)."""
    with zf.open(info) as fh:
        while fh.read(1 << 22):
            pass


def _mapped_member(path: Path, raw, info: zipfile.ZipInfo) -> np.ndarray:
    """A stored (uncompressed) .npy member as a read-only memory map of the file."""
    if info.compress_type != zipfile.ZIP_STORED:
        raise ValueError("compressed member")
    raw.seek(info.header_offset)
    local = raw.read(30)
    if local[:4] != b"PK\x03\x04":
        raise ValueError("bad local header")
    name_len, extra_len = int.from_bytes(local[26:28], "little"), int.from_bytes(local[28:30], "little")
    raw.seek(info.header_offset + 30 + name_len + extra_len)
    version = np.lib.format.read_magic(raw)
    read_header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                   else np.lib.format.read_array_header_2_0)
    shape, fortran, dtype = read_header(raw)
    if dtype.hasobject:
        raise ValueError("object array")
    offset = raw.tell()
    if offset + int(np.prod(shape)) * dtype.itemsize > path.stat().st_size:
        raise ValueError("member runs past the end of the file")
    return np.memmap(path, dtype=dtype, mode="r", offset=offset, shape=shape,
                     order="F" if fortran else "C")


def load_arrays(path: Path, expect_key: str) -> tuple[dict[str, np.ndarray], dict]:
    """Read a cache file and check its key and (see the module note) its members' CRCs.

    Members of :data:`MMAP_MIN_BYTES` or more come back memory-mapped (read-only): only
    the pages a search touches stay in memory. They are streamed through their CRC check
    unless the file is the one last checked or written (same size and mtime).
    """
    arrays: dict[str, np.ndarray] = {}
    try:
        verified = _is_verified(path)
        with zipfile.ZipFile(path) as zf, open(path, "rb") as raw:
            for info in zf.infolist():
                name = info.filename.removesuffix(".npy")
                if info.file_size >= MMAP_MIN_BYTES:
                    if not verified:
                        _verify_member(zf, info)
                    arrays[name] = _mapped_member(path, raw, info)
                else:
                    with zf.open(info) as fh:  # read to its end: zipfile checks the CRC
                        arrays[name] = np.lib.format.read_array(fh, allow_pickle=False)
                        fh.read()
    except FileNotFoundError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        raise CacheError(f"index cache {path.name} is corrupted ({type(exc).__name__}); rebuilding") from None
    try:
        meta = json.loads(arrays.pop("__meta__").tobytes().decode())
    except (KeyError, ValueError, UnicodeDecodeError):
        raise CacheError(f"index cache {path.name} has no valid header; rebuilding") from None
    if meta.get("version") != CACHE_VERSION or meta.get("key") != expect_key:
        raise CacheError(f"index cache {path.name} is stale; rebuilding")
    if not verified:
        _remember_verified(path)
    return arrays, meta
