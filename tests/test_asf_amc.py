"""AMC reading on real CMU bytes: the one-pass reader of the regular layout gives exactly
what the line-by-line reader gives, and leaves every irregular or broken file to it."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sketchmo.core.errors import MotionFileError
from sketchmo.core.io.asf_amc import (_AmcLayout, _read_amc_general, _read_amc_regular,
                                      read_amc, read_asf)


def _asf_for(amc: Path):
    return read_asf(amc.parent / f"{amc.stem.split('_')[0]}.asf")


def _both(text: str, asf, path: str = "x.amc"):
    layout = _AmcLayout(asf)
    return _read_amc_regular(text, layout), _read_amc_general(text, path, layout)


def _equal(a, b) -> bool:
    return a[2] == b[2] and np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@pytest.fixture(scope="module")
def subject02(shared):
    amc = shared / "mocap" / "cmu" / "02" / "02_01.amc"
    return amc.read_text(encoding="utf-8"), _asf_for(amc)


@pytest.mark.slow
def test_every_shared_amc_reads_the_same_both_ways(shared):
    files = sorted((shared / "mocap" / "cmu").rglob("*.amc"))
    assert len(files) == 198
    asfs: dict[Path, object] = {}
    for amc in files:
        asf = asfs.setdefault(amc.parent, _asf_for(amc))
        fast, general = _both(amc.read_text(encoding="utf-8"), asf, str(amc))
        assert fast is not None, f"{amc.name}: the regular layout was not recognised"
        assert _equal(fast, general), amc.name


def _frames(text: str) -> tuple[list[str], list[list[str]]]:
    """Header lines and the frames' line blocks (frame number first)."""
    lines = text.splitlines()
    first = next(i for i, ln in enumerate(lines) if ln.strip().isdigit())
    blocks: list[list[str]] = []
    for ln in lines[first:]:
        if ln.strip().isdigit():
            blocks.append([])
        blocks[-1].append(ln)
    return lines[:first], blocks


def _join(header: list[str], blocks: list[list[str]], newline: str = "\n") -> str:
    return newline.join(header + [ln for b in blocks for ln in b]) + newline


@pytest.mark.parametrize("change", ["reorder", "missing", "blank", "comment", "split"])
def test_irregular_files_are_left_to_the_general_reader(subject02, change):
    text, asf = subject02
    header, blocks = _frames(text)
    b = blocks[5]
    if change == "reorder":  # two bones swap places on one frame
        b[2], b[3] = b[3], b[2]
    elif change == "missing":  # a bone left out on one frame
        del b[4]
    elif change == "blank":
        b.insert(3, "")
    elif change == "comment":
        b.insert(3, "# a note")
    else:  # one bone's values run onto the next line
        name, *vals = b[2].split()
        b[2:3] = [f"{name} {' '.join(vals[:-1])}", vals[-1]]
    irregular = _join(header, blocks)
    fast, _ = _both(text, asf)
    assert fast is not None
    layout = _AmcLayout(asf)
    assert _read_amc_regular(irregular, layout) is None
    if change in ("reorder", "missing", "blank", "comment"):
        general = _read_amc_general(irregular, "x.amc", layout)
        if change == "missing":  # the general reader leaves the bone at zero
            assert np.count_nonzero(general[1][5] != fast[1][5]) > 0
        else:
            assert _equal(general, fast)
    else:
        with pytest.raises(MotionFileError):
            _read_amc_general(irregular, "x.amc", layout)


def test_crlf_and_tabs_read_the_same(subject02):
    text, asf = subject02
    header, blocks = _frames(text)
    fast, general = _both(text, asf)
    crlf = _join(header, blocks, "\r\n")
    assert _equal(_read_amc_regular(crlf, _AmcLayout(asf)), general)
    tabbed = text.replace(" ", "\t")
    got, ref = _both(tabbed, asf)
    assert _equal(ref, general)
    assert got is not None and _equal(got, general)


def test_shifted_values_are_not_misread(subject02):
    """One bone line with a value too many and the next with one too few keep the frame's
    count of numbers: still an error, with the line."""
    text, asf = subject02
    header, blocks = _frames(text)
    b = blocks[7]
    extra = b[8].split()[1]  # rhumerus has 3 values, rradius 1
    b[8] = b[8] + " " + extra
    b[9] = b[9].split()[0]
    broken = _join(header, blocks)
    assert _read_amc_regular(broken, _AmcLayout(asf)) is None
    with pytest.raises(MotionFileError) as exc:
        _read_amc_general(broken, "x.amc", _AmcLayout(asf))
    assert "x.amc:" in str(exc.value) and "\n" not in str(exc.value)


@pytest.mark.parametrize("damage, words", [
    ("truncate", "truncated"),
    ("non-numeric", "non-numeric"),
    ("unknown bone", "lfemurX"),
    ("frame number", "frame"),
])
def test_broken_files_keep_one_line_errors_with_the_line(shared, tmp_path, damage, words):
    src = shared / "mocap" / "cmu" / "02" / "02_02.amc"
    text = src.read_text(encoding="utf-8")
    lines = text.splitlines()
    if damage == "truncate":
        text = "\n".join(lines[: len(lines) // 2 + 3]) + "\n"
    elif damage == "non-numeric":
        lines[40] = lines[40].replace(lines[40].split()[1], "1.2.3", 1)
        text = "\n".join(lines) + "\n"
    elif damage == "unknown bone":
        text = text.replace("lfemur", "lfemurX", 3)
    else:  # a frame number that is not one: its bone lines come before any frame
        i = next(i for i, ln in enumerate(lines) if ln.strip() == "1")
        lines[i] = "1.0"
        text = "\n".join(lines) + "\n"
    bad = tmp_path / "02_99.amc"
    bad.write_text(text, encoding="utf-8")
    asf = _asf_for(src)
    assert _read_amc_regular(text, _AmcLayout(asf)) is None
    with pytest.raises(MotionFileError) as exc:
        read_amc(bad, asf)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(f"{bad}:") and words in msg
    if damage != "truncate":
        assert exc.value.line is not None
