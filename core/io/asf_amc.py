"""Acclaim ASF/AMC (the CMU database's native format) → :class:`~sketchmo.core.model.motion.Motion`.

The ASF gives bones in a rest pose (global ``direction`` × ``length``) with a local frame
``C`` (``axis`` angles and order); an AMC frame gives each bone's rotation ``M`` about its
``dof`` axes. A bone's world rotation is ``G = G_parent · C · M · C⁻¹`` (Acclaim's rule;
the first axis listed is applied first). We turn each bone into a joint at the bone's start
whose local rotation is ``C · M · C⁻¹``, so ASF and BVH motions share one FK.

Lengths are scaled to metres by CMU's rule, metres = length × (1/u) × 2.54 / 100, with
u the ASF's ``:units length`` (0.45 for the CMU set).
"""
from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sketchmo.core.errors import MotionFileError
from sketchmo.core.io.text import read_motion_text
from sketchmo.core.model.motion import Motion, Skeleton
from sketchmo.core.model.rotations import euler_to_matrix

_AXIS = {"rx": "X", "ry": "Y", "rz": "Z", "tx": "X", "ty": "Y", "tz": "Z"}


@dataclass
class AsfBone:
    name: str
    direction: np.ndarray  # (3,) unit, global rest frame
    length: float  # ASF units
    axis: np.ndarray  # (3,) degrees
    axis_order: str
    dof: list[str]


@dataclass
class AsfSkeleton:
    """A parsed ASF file (lengths still in ASF units)."""

    path: str
    name: str
    length_unit: float  # ":units length" (CMU: 0.45)
    angle_deg: bool
    root_order: list[str]  # e.g. ["tx", "ty", "tz", "rx", "ry", "rz"]
    root_axis: str
    root_orientation: np.ndarray  # (3,) degrees
    bones: list[AsfBone]
    parents: dict[str, str]  # bone -> parent ("root" for the root's children)

    def metres_per_unit(self) -> float:
        # CMU's FAQ: inches = length / 0.45 ... × 2.54 cm; generalised to ":units length".
        return (1.0 / self.length_unit) * 2.54 / 100.0


def _floats(tokens: list[str], path: str, line: int, what: str) -> np.ndarray:
    try:
        return np.array([float(t) for t in tokens], dtype=np.float64)
    except ValueError:
        raise MotionFileError(path, f"non-numeric {what}: {' '.join(tokens)!r}", line) from None


class _AsfReader:
    """Reads an ASF file line by line; each ``:section`` has its own method."""

    def __init__(self, path: str) -> None:
        self.path = path
        self.name = Path(path).stem
        self.length_unit, self.angle_deg = 1.0, True
        self.root_order = ["tx", "ty", "tz", "rx", "ry", "rz"]
        self.root_axis, self.root_orient = "XYZ", np.zeros(3)
        self.bones: list[AsfBone] = []
        self.parents: dict[str, str] = {}
        self.bone: dict | None = None  # the bone between "begin" and "end"
        self.bone_line = 0
        self.seen_bonedata = False

    def read(self, text: str) -> AsfSkeleton:
        sections = {"units": self.units, "root": self.root, "bonedata": self.bonedata,
                    "hierarchy": self.hierarchy}
        section = None
        for no, raw in enumerate(text.splitlines(), 1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            if line.startswith(":"):
                head, *rest = line.split(None, 1)
                section = head[1:].lower()
                if section == "name" and rest:
                    self.name = rest[0].strip()
                self.seen_bonedata |= section == "bonedata"
                continue
            tok = line.split()
            if section in sections:
                sections[section](tok[0].lower(), tok, no)
        self.check()
        return AsfSkeleton(self.path, self.name, self.length_unit, self.angle_deg,
                           self.root_order, self.root_axis, self.root_orient, self.bones,
                           self.parents)

    def units(self, key: str, tok: list[str], no: int) -> None:
        if key == "length" and len(tok) > 1:
            self.length_unit = float(_floats(tok[1:2], self.path, no, "length unit")[0])
            if self.length_unit <= 0:
                raise MotionFileError(self.path, "length unit must be positive", no)
        elif key == "angle" and len(tok) > 1:
            self.angle_deg = tok[1].lower().startswith("deg")

    def root(self, key: str, tok: list[str], no: int) -> None:
        if key == "order":
            self.root_order = [t.lower() for t in tok[1:]]
        elif key == "axis" and len(tok) > 1:
            self.root_axis = tok[1].upper()
        elif key == "orientation":
            self.root_orient = _floats(tok[1:4], self.path, no, "root orientation")

    def bonedata(self, key: str, tok: list[str], no: int) -> None:
        if key == "begin":
            self.bone, self.bone_line = {"dof": []}, no
        elif key == "end":
            self.end_bone(no)
        elif self.bone is not None:
            self.bone_field(key, tok, no)

    def end_bone(self, no: int) -> None:
        cur = self.bone
        if cur is None:
            raise MotionFileError(self.path, "'end' without 'begin'", no)
        for need in ("name", "direction", "length"):
            if need not in cur:
                raise MotionFileError(self.path, f"bone without {need}", self.bone_line)
        self.bones.append(AsfBone(cur["name"], cur["direction"], cur["length"],
                                  cur.get("axis", np.zeros(3)), cur.get("axis_order", "XYZ"),
                                  cur["dof"]))
        self.bone = None

    def bone_field(self, key: str, tok: list[str], no: int) -> None:
        cur, path = self.bone, self.path
        if key == "name":
            cur["name"] = tok[1]
        elif key == "direction":
            d = _floats(tok[1:4], path, no, "direction")
            if d.shape != (3,):
                raise MotionFileError(path, "direction needs 3 numbers", no)
            n = np.linalg.norm(d)
            cur["direction"] = d / n if n > 0 else d
        elif key == "length":
            cur["length"] = float(_floats(tok[1:2], path, no, "length")[0])
        elif key == "axis":
            cur["axis"] = _floats(tok[1:4], path, no, "axis")
            cur["axis_order"] = tok[4].upper() if len(tok) > 4 else "XYZ"
        elif key == "dof":
            cur["dof"] = [t.lower() for t in tok[1:]]
            bad = [d for d in cur["dof"] if d not in _AXIS and d != "l"]
            if bad:
                raise MotionFileError(path, f"unknown dof {bad[0]!r}", no)

    def hierarchy(self, key: str, tok: list[str], no: int) -> None:
        if key not in ("begin", "end"):
            for child in tok[1:]:
                self.parents[child] = tok[0]

    def check(self) -> None:
        path = self.path
        if not self.seen_bonedata:
            raise MotionFileError(path, "not an ASF file (no :bonedata section)")
        if self.bone is not None:
            raise MotionFileError(path, "file ends inside a bone (truncated?)", self.bone_line)
        names = {b.name for b in self.bones}
        for child, parent in self.parents.items():
            if child not in names:
                raise MotionFileError(path, f"hierarchy names unknown bone {child!r}")
            if parent != "root" and parent not in names:
                raise MotionFileError(path, f"hierarchy names unknown bone {parent!r}")
        orphans = [b.name for b in self.bones if b.name not in self.parents]
        if orphans:
            raise MotionFileError(path, f"bone {orphans[0]!r} is not in the hierarchy")


def read_asf(path: str | Path) -> AsfSkeleton:
    """Parse an ASF skeleton file.

    Raises
    ------
    MotionFileError
        Unreadable file, missing sections, bad numbers, a hierarchy naming unknown bones.
    """
    path = str(path)
    return _AsfReader(path).read(read_motion_text(path, "ASF"))


def _frame_blocks(lines: list[str], start: int, path: str):
    """Slow, exact AMC reading: yields (frame_no, {bone: (values, line_no)})."""
    frame = None
    values: dict[str, tuple[list[str], int]] = {}
    for no in range(start, len(lines)):
        line = lines[no].strip()
        if not line or line.startswith("#"):
            continue
        tok = line.split()
        if len(tok) == 1 and tok[0].isdigit():
            if frame is not None:
                yield frame, values
            frame, values = int(tok[0]), {}
            continue
        if frame is None:
            raise MotionFileError(path, f"data before the first frame number: {line[:40]!r}", no + 1)
        values[tok[0]] = (tok[1:], no + 1)
    if frame is not None:
        yield frame, values


def read_amc(path: str | Path, asf: AsfSkeleton) -> tuple[np.ndarray, np.ndarray, int]:
    """Parse an AMC motion for a skeleton.

    A file in the regular layout (every frame lists the same bones in the same order, one
    line each) is read in one pass over its bytes (:func:`_read_amc_regular`); any other
    file, or a broken one, is read line by line so that errors carry their line number.

    Returns
    -------
    root : array, shape (F, len(asf.root_order))
        Root channel values, file units and degrees, in ``asf.root_order``.
    bones : array, shape (F, n_dof_total)
        Bone dof values in ASF bone order, degrees.
    n_frames : int

    Raises
    ------
    MotionFileError
        Unreadable, no frames, non-numeric values, a bone the ASF lacks, a wrong value count,
        a truncated last frame.
    """
    path = str(path)
    text = read_motion_text(path, "AMC")
    layout = _AmcLayout(asf)
    fast = _read_amc_regular(text, layout)
    if fast is not None:
        return fast
    return _read_amc_general(text, path, layout)


class _AmcLayout:
    """Where each bone's dof values go in the ``bones`` array :func:`read_amc` returns."""

    def __init__(self, asf: AsfSkeleton) -> None:
        self.asf_name = Path(asf.path).name
        self.n_root = len(asf.root_order)
        self.dof_counts = [len([d for d in b.dof if d != "l"]) for b in asf.bones]
        self.slot_of = {b.name: i for i, b in enumerate(asf.bones)}
        self.col0 = np.concatenate([[0], np.cumsum(self.dof_counts)]).astype(int)

    def n_values(self, bone: str) -> int | None:
        """How many values a ``bone`` line carries (None: the skeleton has no such bone)."""
        if bone == "root":
            return self.n_root
        k = self.slot_of.get(bone)
        return None if k is None else self.dof_counts[k]


def _header_lines(lines: list[str]) -> int:
    """How many leading lines are the AMC header (``:`` keywords, ``#`` comments, blanks)."""
    for i, line in enumerate(lines):
        s = line.strip()
        if not (s.startswith(":") or s.startswith("#") or not s):
            return i
    return len(lines)


def _read_amc_general(text: str, path: str, layout: _AmcLayout
                      ) -> tuple[np.ndarray, np.ndarray, int]:
    """Slow, exact AMC reading, line by line: any bone order, bones missing on some frames;
    every error names its line."""
    lines = text.splitlines()
    n_root, dof_counts, slot_of, col0 = (layout.n_root, layout.dof_counts, layout.slot_of,
                                         layout.col0)
    roots, rows = [], []
    for frame, values in _frame_blocks(lines, _header_lines(lines), path):
        root = np.zeros(n_root)
        row = np.zeros(col0[-1])
        for bone, (vals, no) in values.items():
            if bone == "root":
                v = _floats(vals, path, no, "root values")
                if len(v) != n_root:
                    raise MotionFileError(path, f"root has {len(v)} values, expected {n_root}", no)
                root = v
                continue
            if bone not in slot_of:
                raise MotionFileError(path, f"bone {bone!r} is not in the skeleton {layout.asf_name}", no)
            v = _floats(vals, path, no, f"values for {bone}")
            k = slot_of[bone]
            if len(v) != dof_counts[k]:
                raise MotionFileError(
                    path, f"bone {bone!r} has {len(v)} values, expected {dof_counts[k]} "
                    f"(frame {frame}; truncated?)", no)
            row[col0[k]:col0[k + 1]] = v
        if "root" not in values:
            raise MotionFileError(path, f"frame {frame} has no root line (truncated?)")
        roots.append(root)
        rows.append(row)
    if not roots:
        raise MotionFileError(path, "no frames")
    return np.array(roots), np.array(rows), len(roots)


_DIGIT = np.zeros(256, bool)
_DIGIT[48:58] = True


def _plain_header(header: str) -> bool:
    """No control characters but tab, newline and carriage return-newline in the header
    (where line breaks must fall where ``str.splitlines`` puts them)."""
    return all(ch in "\t\n" or ch >= " " for ch in header.replace("\r\n", "\n"))


def _first_frame(text: str, start: int) -> list[str] | None:
    """The bone names of the first frame's lines (in order), read from ``text[start:]``,
    which must begin with the first frame number; None if it does not."""
    names: list[str] = []
    pos = start
    while True:
        end = text.find("\n", pos)
        end = len(text) if end < 0 else end
        tok = text[pos:end].split()
        if not names and pos == start:
            if len(tok) != 1 or not tok[0].isdigit():
                return None
        elif not tok or (len(tok) == 1 and tok[0].isdigit()):
            return names  # a blank line (irregular) or the second frame number
        else:
            names.append(tok[0])
        if end == len(text):
            return names
        pos = end + 1


def _read_amc_regular(text: str, layout: _AmcLayout
                      ) -> tuple[np.ndarray, np.ndarray, int] | None:
    """Fast path for the common layout: a frame number line, then one line per bone in
    the same order on every frame, no blank or comment lines among them.

    The whole file is checked and parsed with a few array passes over its bytes: every
    line's token count and every bone line's name (in place, byte by byte) against the
    first frame's; the frame-number lines hold digits only; then the names are blanked
    and all numbers read by numpy's C text reader, one row per frame. It returns None
    for anything else (the general reader then reads the file or names its error), so a
    file it accepts gives exactly what the general reader would.
    """
    if not text.isascii():
        return None
    start = _header_end(text)
    names = _first_frame(text, start)
    if not names or "root" not in names or len(set(names)) != len(names):
        return None
    counts = [layout.n_values(n) for n in names]
    if any(c is None for c in counts):
        return None
    frames = _FrameBytes.of(text, start)
    if frames is None:
        return None
    starts = frames.line_starts(names, counts)
    if starts is None or not frames.frame_numbers_are_digits(starts):
        return None
    numeric = frames.numbers_only(starts, names)
    if numeric is None:
        return None
    table = _number_table(numeric, len(starts), 1 + sum(counts))
    if table is None:
        return None
    return (*_root_and_bone_columns(table, names, counts, layout), len(starts))


def _header_end(text: str) -> int:
    """Where the first frame starts: after the ``:`` keywords, ``#`` comments and blank
    lines of the header."""
    start = 0
    while start < len(text):
        end = text.find("\n", start)
        end = len(text) if end < 0 else end
        s = text[start:end].strip()
        if s and not s.startswith(":") and not s.startswith("#"):
            break
        start = end + 1
    return start


class _FrameBytes:
    """The frames of an ASCII AMC file (its text after the header) as bytes, with where
    its lines start and end."""

    def __init__(self, u8: np.ndarray, newlines: np.ndarray, has_controls: bool) -> None:
        self.u8 = u8
        self.newlines = newlines
        #: Tabs or carriage returns (before newlines) among the frames.
        self.has_controls = has_controls
        self.line_start = np.concatenate([[0], newlines + 1])
        self.line_end = np.concatenate([newlines, [len(u8)]])

    @classmethod
    def of(cls, text: str, start: int) -> "_FrameBytes | None":
        """The frames of ``text`` from ``start``, or None where the general reader must
        decide: control characters other than tab, newline and a carriage return before a
        newline (``str.splitlines`` and ``str.split`` take some of them as line breaks or
        spaces), a '#' or DEL among the frames, or a header that is not plain text."""
        data = text[start:].rstrip().encode("ascii")
        u8 = np.frombuffer(data, np.uint8)
        newlines = np.flatnonzero(u8 == 10)
        n_controls = np.count_nonzero(u8 < 32) - len(newlines)
        if n_controls:
            n_crlf = data.count(b"\r\n")
            if n_controls != data.count(b"\t") + n_crlf or data.count(b"\r") != n_crlf:
                return None
        if b"#" in data or b"\x7f" in data or not _plain_header(text[:start]):
            return None
        return cls(u8, newlines, bool(n_controls))

    def line_starts(self, names: list[str], counts: list[int]) -> np.ndarray | None:
        """Where each line starts, shape (frames, 1 + bones), if every frame has a frame
        number line and a line per bone of ``names`` with its ``counts`` values (tokens
        counted, not read); else None."""
        per_frame = 1 + len(names)
        if len(self.line_start) % per_frame:
            return None
        n_frames = len(self.line_start) // per_frame
        # Tokens per line, from where tokens start: a non-space after a space or at the
        # start (what is left at or below ' ' is a tab, newline or carriage return).
        printable = self.u8 > 32
        token_start = printable.copy()
        token_start[1:] &= ~printable[:-1]
        tokens_before = np.searchsorted(np.flatnonzero(token_start), self.line_start)
        per_line = np.diff(np.append(tokens_before, np.count_nonzero(token_start)))
        per_line = per_line.reshape(n_frames, per_frame)
        expected = np.array([1] + [1 + c for c in counts])
        if not np.array_equal(per_line, np.broadcast_to(expected, per_line.shape)):
            return None
        return self.line_start.reshape(n_frames, per_frame)

    def frame_numbers_are_digits(self, starts: np.ndarray) -> bool:
        """Whether each frame's first line holds digits, with spaces (or a '\\r') around
        them."""
        frame_len = self.line_end[::starts.shape[1]] - starts[:, 0]
        width = int(frame_len.max())
        if width > 32:
            return False
        at = starts[:, 0, None] + np.arange(width)
        inside = np.arange(width) < frame_len[:, None]
        chars = self.u8[np.minimum(at, len(self.u8) - 1)]
        return bool(np.all(~inside | _DIGIT[chars] | (chars <= 32)))

    def numbers_only(self, starts: np.ndarray, names: list[str]) -> np.ndarray | None:
        """The bytes with every bone line's name blanked and one line per frame (the
        newlines inside a frame become spaces), plus a final newline; None where a bone
        line does not start with its name, followed by a space or the line's end."""
        padded = np.concatenate([self.u8, np.array([10], np.uint8)])
        numeric = padded.copy()
        for row, name in enumerate(names, 1):
            want = np.frombuffer(name.encode("ascii"), np.uint8)
            at = starts[:, row, None] + np.arange(len(want))
            if not (np.array_equal(padded[at], np.broadcast_to(want, at.shape))
                    and np.all(padded[at[:, -1] + 1] <= 32)):
                return None
            numeric[at] = 32
        numeric[self.newlines] = 32
        if self.has_controls:  # carriage returns (before newlines) and tabs
            numeric[:-1][self.u8 < 32] = 32
        numeric[starts[1:, 0] - 1] = 10
        return numeric


def _number_table(numeric: np.ndarray, n_frames: int, n_values: int) -> np.ndarray | None:
    """The numbers of :meth:`_FrameBytes.numbers_only`'s bytes, shape (n_frames, n_values),
    by numpy's C text reader; None where a value is not a finite number or a row has
    another count."""
    try:
        table = np.loadtxt(io.StringIO(numeric[:-1].tobytes().decode("ascii")), dtype=np.float64,
                           comments=None, ndmin=2)
    except ValueError:
        return None
    if table.shape != (n_frames, n_values) or not np.all(np.isfinite(table)):
        return None
    return table


def _root_and_bone_columns(table: np.ndarray, names: list[str], counts: list[int],
                           layout: _AmcLayout) -> tuple[np.ndarray, np.ndarray]:
    """The table's columns (frame number, then each bone of ``names`` in file order) as
    the root's values and the bones' in ASF bone order."""
    root = np.zeros((len(table), layout.n_root))
    bones = np.zeros((len(table), int(layout.col0[-1])))
    c = 1
    for name, k in zip(names, counts):
        if name == "root":
            root = table[:, c:c + k]
        else:
            s = layout.slot_of[name]
            bones[:, layout.col0[s]:layout.col0[s + 1]] = table[:, c:c + k]
        c += k
    return root, bones


def asf_to_skeleton(asf: AsfSkeleton) -> tuple[Skeleton, list[np.ndarray]]:
    """Joints at bone starts (root first), offsets in metres, and each bone's ``C``.

    Returns
    -------
    skeleton : Skeleton
        Joint 0 is ``root``; joint i ≥ 1 is ASF bone i-1, ordered so parents come first.
    frames : list of array (3, 3)
        ``C`` (the bone's local axis frame) per joint; for the root, its orientation.
    """
    scale = asf.metres_per_unit()
    by_name = {b.name: b for b in asf.bones}
    order: list[str] = []
    # Breadth-first from the root keeps parents before children.
    queue = ["root"]
    children: dict[str, list[str]] = {}
    for b in asf.bones:
        children.setdefault(asf.parents[b.name], []).append(b.name)
    while queue:
        n = queue.pop(0)
        order.append(n)
        queue.extend(children.get(n, []))
    if len(order) != len(asf.bones) + 1:
        raise MotionFileError(asf.path, "hierarchy has a cycle or unreachable bones")
    idx = {n: i for i, n in enumerate(order)}
    parents = np.array([-1] + [idx[asf.parents[n]] for n in order[1:]], dtype=np.intp)
    offsets = np.zeros((len(order), 3))
    for i, n in enumerate(order[1:], 1):
        p = asf.parents[n]
        if p != "root":
            pb = by_name[p]
            offsets[i] = pb.direction * pb.length * scale
    leaves = [n for n in order[1:] if n not in children]
    end_parents = np.array([idx[n] for n in leaves], dtype=np.intp)
    end_offsets = np.array([by_name[n].direction * by_name[n].length * scale for n in leaves]
                           ).reshape(-1, 3)
    frames = [_axis_frame(asf.root_orientation, asf.root_axis, asf.angle_deg)]
    frames += [_axis_frame(by_name[n].axis, by_name[n].axis_order, True) for n in order[1:]]
    skel = Skeleton(order, parents, offsets, end_parents, end_offsets, ["ZYX"] * len(order))
    return skel, frames


def _axis_frame(angles: np.ndarray, order: str, degrees: bool) -> np.ndarray:
    """``C`` from an ASF ``axis`` line: value i is about axis ``order[i]``, and (Acclaim's
    rule) the first is applied first, so "XYZ" gives Rz · Ry · Rx."""
    a = np.deg2rad(angles) if degrees else np.asarray(angles, float)
    order = order.upper()
    return euler_to_matrix(a[::-1][None, :], order[::-1])[0]


def _dof_quats(values: np.ndarray, axes: list[str], degrees: bool, frame: np.ndarray
               ) -> np.ndarray:
    """A joint's local rotations ``C · M · C⁻¹`` as unit quaternions ``(w, x, y, z)``,
    ``w >= 0``, from its dof values: ``M`` applies the first dof listed first, ``C`` is the
    joint's axis frame.

    Composed from half-angle axis quaternions (no matrices: a few operations on (F,)
    arrays per dof), and ``C · M · C⁻¹`` is the same angle about ``C`` times ``M``'s axis.

    Parameters
    ----------
    values : array, shape (F, n) — dof values, degrees if ``degrees``
    axes : list of n dof names; "rx"/"tx" turn about X and so on (as Acclaim readers
        commonly take a bone's dof list)
    frame : array, shape (3, 3) — ``C``

    Returns
    -------
    array, shape (F, 4)
    """
    n_frames = values.shape[0]
    q = np.zeros((n_frames, 4))
    q[:, 0] = 1.0
    half = (np.deg2rad(values) if degrees else np.asarray(values, float)) * 0.5
    for col, dof in enumerate(axes):
        c, s = np.cos(half[:, col]), np.sin(half[:, col])
        w, x, y, z = q.T.copy()
        # p ⊗ q with p = (c, s·e): w' = c·w - s·(e·v), v' = c·v + s·w·e + s·(e × v).
        axis = _AXIS[dof]
        if axis == "X":
            q[:, 0], q[:, 1], q[:, 2], q[:, 3] = c * w - s * x, c * x + s * w, c * y - s * z, c * z + s * y
        elif axis == "Y":
            q[:, 0], q[:, 1], q[:, 2], q[:, 3] = c * w - s * y, c * x + s * z, c * y + s * w, c * z - s * x
        else:
            q[:, 0], q[:, 1], q[:, 2], q[:, 3] = c * w - s * z, c * x - s * y, c * y + s * x, c * z + s * w
    q[:, 1:] = q[:, 1:] @ frame.T
    return np.where(q[:, :1] < 0, -q, q)


def load_asf_amc(asf_path: str | Path, amc_path: str | Path, fps: float,
                 asf: AsfSkeleton | None = None) -> Motion:
    """Read an ASF/AMC pair into a Motion (metres, Y up, local quaternions).

    The Motion's ``rig``, ``body_points`` and ``driving`` are filled by
    :func:`sketchmo.core.model.rigs.attach_body`; this returns them unset.
    """
    asf = asf or read_asf(asf_path)
    root_vals, bone_vals, n_frames = read_amc(amc_path, asf)
    skel, frames = asf_to_skeleton(asf)
    scale = asf.metres_per_unit()
    by_name = {b.name: b for b in asf.bones}
    bone_col = {}
    c = 0
    for b in asf.bones:
        k = len([d for d in b.dof if d != "l"])
        bone_col[b.name] = (c, c + k)
        c += k
    rot = np.empty((n_frames, skel.n_joints, 4))
    # Root: translation channels and rotation channels in the ASF ":root order".
    r_idx = [i for i, d in enumerate(asf.root_order) if d.startswith("r")]
    root_pos = np.zeros((n_frames, 3))
    for i, d in enumerate(asf.root_order):
        if d.startswith("t"):
            root_pos[:, "xyz".index(d[1])] = root_vals[:, i]
    root_pos *= scale
    rot[:, 0] = _dof_quats(root_vals[:, r_idx], [asf.root_order[i] for i in r_idx],
                           asf.angle_deg, frames[0])
    for j, n in enumerate(skel.names[1:], 1):
        lo, hi = bone_col[n]
        axes = [d for d in by_name[n].dof if d != "l"]
        rot[:, j] = _dof_quats(bone_vals[:, lo:hi], axes, asf.angle_deg, frames[j])
    if not np.all(np.isfinite(rot)) or not np.all(np.isfinite(root_pos)):
        raise MotionFileError(str(amc_path), "values are not finite numbers")
    return Motion(id=Path(amc_path).stem, source=str(amc_path), format="amc", fps=float(fps),
                  skeleton=skel, root_positions=root_pos, rotations=rot)
