"""BVH import and export.

Import handles any rotation channel order per joint (ZYX, ZXY, YXZ, …, mixed in one file),
3 or 6 channels on any joint (position channels replace the offset), End Sites and Frame
Time. Angles are degrees; a channel list ``Zrotation Xrotation Yrotation`` means
``R = Rz @ Rx @ Ry`` (BVH's reading). Lengths are read in the file's units; the library
detects the unit (cm, inches, CMU units, metres, mm) from the body's size and scales to
metres with :func:`scale_motion`.
"""
from __future__ import annotations

import io
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from sketchmo.core.errors import MotionFileError
from sketchmo.core.io.text import read_motion_text
from sketchmo.core.model.motion import Motion, Skeleton
from sketchmo.core.model.rotations import euler_to_matrix, matrix_to_euler, matrix_to_quat, quat_to_matrix

_ROT = {"xrotation": "X", "yrotation": "Y", "zrotation": "Z"}
_POS = {"xposition": 0, "yposition": 1, "zposition": 2}

#: Candidate length units (metres per file unit), for unit detection.
UNITS: dict[str, float] = {
    "m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254, "cmu": (1.0 / 0.45) * 2.54 / 100.0,
}
#: A typical figure size (head-neck-spine-pelvis + one leg, metres; see body.figure_height).
TYPICAL_FIGURE_M = 1.55


def _tokens_with_lines(text: str):
    for no, line in enumerate(text.splitlines(), 1):
        for tok in line.replace("{", " { ").replace("}", " } ").split():
            yield tok, no


@dataclass
class _Hierarchy:
    """What the HIERARCHY section declares: joints in file order, End Sites, channels."""

    names: list[str] = field(default_factory=list)
    parents: list[int] = field(default_factory=list)
    offsets: list[np.ndarray] = field(default_factory=list)
    channels: list[list[str]] = field(default_factory=list)
    end_parents: list[int] = field(default_factory=list)
    end_offsets: list[np.ndarray] = field(default_factory=list)


class _HierarchyParser:
    """Reads the HIERARCHY tokens one keyword at a time; every error names its line."""

    _END_SITE = -2  # ``pending`` value: the next "{" opens an End Site

    def __init__(self, path: str, head: str) -> None:
        self.path = path
        self.toks = list(_tokens_with_lines(head))
        self.i = 1  # after "HIERARCHY"
        self.h = _Hierarchy()
        self.stack: list[int] = []  # open joints (an End Site repeats its parent)
        self.in_end: list[bool] = []  # per open brace: is it an End Site's
        self.pending: int | None = None  # joint (or _END_SITE) whose "{" comes next

    def fail(self, reason: str, line: int | None) -> MotionFileError:
        return MotionFileError(self.path, reason, line)

    def need(self, k: int, what: str) -> list[tuple[str, int]]:
        if self.i + k > len(self.toks):
            raise self.fail(f"hierarchy ends early, expected {what} (truncated?)",
                            self.toks[-1][1] if self.toks else 1)
        return self.toks[self.i:self.i + k]

    def parse(self) -> _Hierarchy:
        keywords = {"ROOT": self.joint, "JOINT": self.joint, "END": self.end_site,
                    "{": self.open, "}": self.close, "OFFSET": self.offset,
                    "CHANNELS": self.channel_list}
        while self.i < len(self.toks):
            tok, no = self.toks[self.i]
            handler = keywords.get(tok.upper())
            if handler is None:
                raise self.fail(f"unexpected {tok!r} in HIERARCHY", no)
            handler(tok.upper(), no)
        if self.stack:
            raise self.fail("unbalanced '{' in HIERARCHY (truncated?)", None)
        if not self.h.names:
            raise self.fail("no ROOT joint", None)
        return self.h

    def joint(self, kind: str, no: int) -> None:
        (name, _), = self.need(2, "a joint name")[1:]
        if kind == "ROOT" and self.h.names:
            raise self.fail("more than one ROOT (only one skeleton per file)", no)
        if kind == "JOINT" and not self.stack:
            raise self.fail("JOINT outside ROOT", no)
        self.h.names.append(name)
        self.h.parents.append(self.stack[-1] if self.stack else -1)
        self.h.offsets.append(np.zeros(3))
        self.h.channels.append([])
        self.pending = len(self.h.names) - 1
        self.i += 2

    def end_site(self, _kind: str, no: int) -> None:
        if not self.stack:
            raise self.fail("End Site outside a joint", no)
        self.h.end_parents.append(self.stack[-1])
        self.h.end_offsets.append(np.zeros(3))
        self.pending = self._END_SITE
        self.i += 2

    def open(self, _kind: str, no: int) -> None:
        if self.pending is None:
            raise self.fail("unexpected '{'", no)
        end = self.pending == self._END_SITE
        self.in_end.append(end)
        self.stack.append(self.stack[-1] if end else self.pending)
        self.pending = None
        self.i += 1

    def close(self, _kind: str, no: int) -> None:
        if not self.stack:
            raise self.fail("unbalanced '}'", no)
        self.stack.pop()
        self.in_end.pop()
        self.i += 1

    def offset(self, _kind: str, no: int) -> None:
        vals = self.need(4, "3 offset numbers")[1:]
        try:
            v = np.array([float(t) for t, _ in vals])
        except ValueError:
            raise self.fail("non-numeric OFFSET", no) from None
        if self.in_end and self.in_end[-1]:
            self.h.end_offsets[-1] = v
        elif self.stack:
            self.h.offsets[self.stack[-1]] = v
        self.i += 4

    def channel_list(self, _kind: str, no: int) -> None:
        (cnt, _), = self.need(2, "a channel count")[1:]
        try:
            n = int(cnt)
        except ValueError:
            raise self.fail(f"channel count {cnt!r} is not a number", no) from None
        ch = [t.lower() for t, _ in self.need(2 + n, f"{n} channel names")[2:]]
        bad = [c for c in ch if c not in _ROT and c not in _POS]
        if bad or n < 0:
            raise self.fail(f"unknown channel {bad[0] if bad else cnt!r}", no)
        if not self.stack or (self.in_end and self.in_end[-1]):
            raise self.fail("CHANNELS outside a joint", no)
        self.h.channels[self.stack[-1]] = ch
        self.i += 2 + n


def _read_frames(path: str, motion_text: str, motion_line0: int, n_ch: int
                 ) -> tuple[np.ndarray, float]:
    """The MOTION section: "Frames: N", "Frame Time: t", then N lines of numbers.

    Returns
    -------
    table : array, shape (frames, n_ch)
        A file cut short keeps the frames that are there (with a warning).
    frame_time : float, seconds
    """
    mlines = motion_text.splitlines()
    hdr: dict[str, str] = {}
    k = 0
    while k < len(mlines) and len(hdr) < 2:
        s = mlines[k].strip()
        k += 1
        if not s:
            continue
        key, colon, val = s.partition(":")
        if not colon:
            raise MotionFileError(path, f"expected 'Frames:' and 'Frame Time:', got {s[:40]!r}",
                                  motion_line0 + k - 1)
        hdr[key.strip().lower()] = val.strip()
    try:
        n_frames = int(hdr["frames"])
        frame_time = float(hdr["frame time"])
    except (KeyError, ValueError):
        raise MotionFileError(path, "bad or missing 'Frames:' / 'Frame Time:'", motion_line0) from None
    if frame_time <= 0 or not np.isfinite(frame_time):
        raise MotionFileError(path, f"Frame Time must be positive, got {frame_time}", motion_line0)
    data_lines = [ln for ln in mlines[k:] if ln.strip()]
    table = _parse_table(path, data_lines, n_ch, motion_line0 + k)
    if table.shape[0] < n_frames:
        if table.shape[0] == 0:
            raise MotionFileError(path, f"no frames (header says {n_frames})")
        warnings.warn(f"{path}: {table.shape[0]} of {n_frames} frames (truncated file)")
    return table[:n_frames], frame_time


def _channels_to_pose(h: _Hierarchy, table: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, list[str]]:
    """Channel columns to arrays.

    Returns
    -------
    rotations : array, shape (F, J, 4)
    root_positions : array, shape (F, 3)
    translations : array, shape (F, J, 3), or None when no joint but the root moves
    euler_orders : list of str, per joint (for writing the file back)
    """
    n_frames, n_j = table.shape[0], len(h.names)
    offs = np.array(h.offsets)
    rot = np.empty((n_frames, n_j, 4))
    trans = None
    root_pos = np.broadcast_to(offs[0], (n_frames, 3)).copy()
    col = 0
    euler_orders = []
    for j, ch in enumerate(h.channels):
        cols = table[:, col:col + len(ch)]
        col += len(ch)
        rot_axes = "".join(_ROT[c] for c in ch if c in _ROT)
        euler_orders.append(rot_axes if len(rot_axes) == 3 else "ZYX")
        rcols = [i for i, c in enumerate(ch) if c in _ROT]
        rot[:, j] = matrix_to_quat(euler_to_matrix(np.deg2rad(cols[:, rcols]), rot_axes))
        pcols = [(i, _POS[c]) for i, c in enumerate(ch) if c in _POS]
        if pcols and j == 0:
            for i, a in pcols:
                root_pos[:, a] = cols[:, i]
        elif pcols:
            if trans is None:
                trans = np.broadcast_to(offs, (n_frames, n_j, 3)).copy()
            for i, a in pcols:
                trans[:, j, a] = cols[:, i]
    return rot, root_pos, trans, euler_orders


def read_bvh(path: str | Path) -> Motion:
    """Parse a BVH file. Lengths stay in file units (``Motion.format == "bvh"``).

    Raises
    ------
    MotionFileError
        With the line number for structural errors, wrong channel counts, non-numeric values.
    """
    path = str(path)
    text = read_motion_text(path, "BVH")
    if not text.strip():
        raise MotionFileError(path, "empty file")
    head, sep, motion_text = text.partition("MOTION")
    if not head.lstrip().upper().startswith("HIERARCHY"):
        raise MotionFileError(path, "not a BVH file (no HIERARCHY at the start)", 1)
    if not sep:
        raise MotionFileError(path, "no MOTION section (truncated?)")
    h = _HierarchyParser(path, head).parse()
    table, frame_time = _read_frames(path, motion_text, head.count("\n") + 1,
                                     sum(len(c) for c in h.channels))
    rot, root_pos, trans, euler_orders = _channels_to_pose(h, table)
    skel = Skeleton(h.names, np.array(h.parents, dtype=np.intp), np.array(h.offsets),
                    np.array(h.end_parents, dtype=np.intp), np.array(h.end_offsets).reshape(-1, 3),
                    euler_orders)
    fps = 1.0 / frame_time
    if abs(fps - round(fps)) < 0.01:  # "0.008333" means 120 fps, not 120.0048
        fps = float(round(fps))
    return Motion(id=Path(path).stem, source=path, format="bvh", fps=fps,
                  skeleton=skel, root_positions=root_pos, rotations=rot, translations=trans)


def _parse_table(path: str, lines: list[str], n_ch: int, line0: int) -> np.ndarray:
    """Frame lines → (F, n_ch). Fast C parse; on any doubt, find the offending line."""
    if n_ch == 0:
        return np.zeros((len(lines), 0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            flat = np.fromstring("\n".join(lines), sep=" ")  # noqa: NPY201 - fast C parser
        except (DeprecationWarning, ValueError):
            flat = None
    if flat is not None and flat.size == n_ch * len(lines) and np.all(np.isfinite(flat)):
        return flat.reshape(len(lines), n_ch)
    rows = []
    for i, ln in enumerate(lines):
        tok = ln.split()
        try:
            v = np.array([float(t) for t in tok])
        except ValueError:
            raise MotionFileError(path, "non-numeric value in frame data", line0 + i) from None
        if len(v) != n_ch:
            if i == len(lines) - 1 and len(v) < n_ch:
                break  # the last line was cut off: drop it
            raise MotionFileError(
                path, f"frame has {len(v)} values but the hierarchy declares {n_ch} channels",
                line0 + i)
        if not np.all(np.isfinite(v)):
            raise MotionFileError(path, "non-finite value in frame data", line0 + i)
        rows.append(v)
    return np.array(rows).reshape(-1, n_ch)


def scale_motion(motion: Motion, metres_per_unit: float) -> None:
    """Scale a motion's lengths in place (offsets, End Sites, root and joint translations)."""
    s = float(metres_per_unit)
    motion.skeleton.offsets = motion.skeleton.offsets * s
    motion.skeleton.end_offsets = motion.skeleton.end_offsets * s
    motion.root_positions = motion.root_positions * s
    if motion.translations is not None:
        motion.translations = motion.translations * s
    motion._points = None


def detect_unit(figure_size: float) -> tuple[str, float]:
    """The unit that makes a figure of this size (file units) closest to a person's.

    Returns
    -------
    (name, metres_per_unit)
    """
    if not np.isfinite(figure_size) or figure_size <= 0:
        return "m", 1.0
    name = min(UNITS, key=lambda u: abs(np.log(figure_size * UNITS[u] / TYPICAL_FIGURE_M)))
    return name, UNITS[name]


def write_bvh(path: str | Path, motion: Motion, units: str = "cm") -> None:
    """Write a motion as BVH on its own skeleton.

    Joints keep their names, hierarchy, offsets and End Sites; the root gets 6 channels and
    every other joint 3 rotation channels in its original order (6 where the motion carries
    per-frame joint translations). Lengths are written in ``units`` (default centimetres).
    """
    skel = motion.skeleton
    k = 1.0 / UNITS[units]
    out = io.StringIO()
    out.write("HIERARCHY\n")
    kids = {j: skel.children(j) for j in range(skel.n_joints)}
    ends = {j: [e for e, p in enumerate(skel.end_parents) if p == j] for j in range(skel.n_joints)}
    has_trans = motion.translations is not None
    ch_lists: list[tuple[bool, str]] = []

    def fmt(v) -> str:
        return " ".join(f"{x * k:.6f}" for x in v)

    def joint(j: int, depth: int) -> None:
        pad = "  " * depth
        kind = "ROOT" if skel.parents[j] < 0 else "JOINT"
        order = skel.euler_orders[j] if len(skel.euler_orders[j]) == 3 else "ZYX"
        pos = skel.parents[j] < 0 or has_trans
        ch_lists.append((pos, order))
        chans = (["Xposition", "Yposition", "Zposition"] if pos else []) + [f"{a}rotation" for a in order]
        out.write(f"{pad}{kind} {skel.names[j]}\n{pad}{{\n")
        off = np.zeros(3) if skel.parents[j] < 0 else skel.offsets[j]
        out.write(f"{pad}  OFFSET {fmt(off)}\n")
        out.write(f"{pad}  CHANNELS {len(chans)} {' '.join(chans)}\n")
        for c in kids[j]:
            joint(c, depth + 1)
        for e in ends[j]:
            out.write(f"{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {fmt(skel.end_offsets[e])}\n{pad}  }}\n")
        out.write(f"{pad}}}\n")

    joint(0, 0)
    order_of_writing = _preorder(skel)
    out.write(f"MOTION\nFrames: {motion.n_frames}\nFrame Time: {1.0 / motion.fps:.8f}\n")
    mats = quat_to_matrix(motion.rotations)
    cols = []
    for (pos, order), j in zip(ch_lists, order_of_writing):
        if pos:
            p = motion.root_positions if skel.parents[j] < 0 else motion.translations[:, j]
            cols.append(p * k)
        cols.append(np.rad2deg(matrix_to_euler(mats[:, j], order)))
    table = np.concatenate(cols, axis=1) if cols else np.zeros((motion.n_frames, 0))
    np.savetxt(out, table, fmt="%.6f")
    tmp = Path(str(path) + ".tmp")
    tmp.write_text(out.getvalue(), encoding="utf-8")
    tmp.replace(path)


def _preorder(skel: Skeleton) -> list[int]:
    order: list[int] = []

    def walk(j: int) -> None:
        order.append(j)
        for c in skel.children(j):
            walk(c)

    walk(0)
    return order
