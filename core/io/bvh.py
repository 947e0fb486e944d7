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
from pathlib import Path

import numpy as np

from sketchmo.core.errors import MotionFileError, read_motion_text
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
    motion_line0 = head.count("\n") + 1

    names: list[str] = []
    parents: list[int] = []
    offsets: list[np.ndarray] = []
    channels: list[list[str]] = []
    end_parents: list[int] = []
    end_offsets: list[np.ndarray] = []
    stack: list[int] = []
    toks = list(_tokens_with_lines(head))
    i = 1
    pending: int | None = None  # joint (or -2 - end) whose "{" we expect
    in_end: list[bool] = []

    def need(k: int, what: str) -> list[tuple[str, int]]:
        if i + k > len(toks):
            raise MotionFileError(path, f"hierarchy ends early, expected {what} (truncated?)",
                                  toks[-1][1] if toks else 1)
        return toks[i:i + k]

    while i < len(toks):
        tok, no = toks[i]
        up = tok.upper()
        if up in ("ROOT", "JOINT"):
            (name, _), = need(2, "a joint name")[1:]
            if up == "ROOT" and names:
                raise MotionFileError(path, "more than one ROOT (only one skeleton per file)", no)
            if up == "JOINT" and not stack:
                raise MotionFileError(path, "JOINT outside ROOT", no)
            names.append(name)
            parents.append(stack[-1] if stack else -1)
            offsets.append(np.zeros(3))
            channels.append([])
            pending = len(names) - 1
            i += 2
        elif up == "END":
            if not stack:
                raise MotionFileError(path, "End Site outside a joint", no)
            end_parents.append(stack[-1])
            end_offsets.append(np.zeros(3))
            pending = -2
            i += 2
        elif tok == "{":
            if pending is None:
                raise MotionFileError(path, "unexpected '{'", no)
            in_end.append(pending == -2)
            stack.append(stack[-1] if pending == -2 else pending)
            pending = None
            i += 1
        elif tok == "}":
            if not stack:
                raise MotionFileError(path, "unbalanced '}'", no)
            stack.pop()
            in_end.pop()
            i += 1
        elif up == "OFFSET":
            vals = need(4, "3 offset numbers")[1:]
            try:
                v = np.array([float(t) for t, _ in vals])
            except ValueError:
                raise MotionFileError(path, "non-numeric OFFSET", no) from None
            if in_end and in_end[-1]:
                end_offsets[-1] = v
            elif stack:
                offsets[stack[-1]] = v
            i += 4
        elif up == "CHANNELS":
            (cnt, _), = need(2, "a channel count")[1:]
            try:
                n = int(cnt)
            except ValueError:
                raise MotionFileError(path, f"channel count {cnt!r} is not a number", no) from None
            ch = [t.lower() for t, _ in need(2 + n, f"{n} channel names")[2:]]
            bad = [c for c in ch if c not in _ROT and c not in _POS]
            if bad or n < 0:
                raise MotionFileError(path, f"unknown channel {bad[0] if bad else cnt!r}", no)
            if not stack or (in_end and in_end[-1]):
                raise MotionFileError(path, "CHANNELS outside a joint", no)
            channels[stack[-1]] = ch
            i += 2 + n
        else:
            raise MotionFileError(path, f"unexpected {tok!r} in HIERARCHY", no)
    if stack:
        raise MotionFileError(path, "unbalanced '{' in HIERARCHY (truncated?)")
    if not names:
        raise MotionFileError(path, "no ROOT joint")

    # MOTION: "Frames: N", "Frame Time: t", then N lines of numbers.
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
    n_ch = sum(len(c) for c in channels)
    data_lines = [ln for ln in mlines[k:] if ln.strip()]
    data_line0 = motion_line0 + k
    table = _parse_table(path, data_lines, n_ch, data_line0)
    if table.shape[0] < n_frames:
        if table.shape[0] == 0:
            raise MotionFileError(path, f"no frames (header says {n_frames})")
        # A file cut short: keep the frames that are there, and say so.
        warnings.warn(f"{path}: {table.shape[0]} of {n_frames} frames (truncated file)")
    table = table[:n_frames]
    n_frames = table.shape[0]

    n_j = len(names)
    offs = np.array(offsets)
    rot = np.empty((n_frames, n_j, 4))
    trans = None
    root_pos = np.broadcast_to(offs[0], (n_frames, 3)).copy()
    col = 0
    euler_orders = []
    for j, ch in enumerate(channels):
        cols = table[:, col:col + len(ch)]
        col += len(ch)
        rot_axes = "".join(_ROT[c] for c in ch if c in _ROT)
        euler_orders.append(rot_axes if len(rot_axes) == 3 else "ZYX")
        rcols = [i for i, c in enumerate(ch) if c in _ROT]
        m = euler_to_matrix(np.deg2rad(cols[:, rcols]), rot_axes)
        rot[:, j] = matrix_to_quat(m)
        pcols = [(i, _POS[c]) for i, c in enumerate(ch) if c in _POS]
        if pcols:
            if j == 0:
                for i, a in pcols:
                    root_pos[:, a] = cols[:, i]
            else:
                if trans is None:
                    trans = np.broadcast_to(offs, (n_frames, n_j, 3)).copy()
                for i, a in pcols:
                    trans[:, j, a] = cols[:, i]
    skel = Skeleton(names, np.array(parents, dtype=np.intp), offs,
                    np.array(end_parents, dtype=np.intp), np.array(end_offsets).reshape(-1, 3),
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
