"""The benchmarks' quick versions still run and print their tables (CI smoke test; the
full runs are by hand, and their numbers live in the README)."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

# Each runs a benchmark script end to end (pytest -m "not slow" skips them).
pytestmark = pytest.mark.slow

BENCH = Path(__file__).resolve().parent / "benchmarks"


def run_bench(name: str, tmp_path: Path, *extra: str) -> str:
    env_cache = {"XDG_CACHE_HOME": str(tmp_path / "cache")}
    import os

    proc = subprocess.run([sys.executable, str(BENCH / name), "--quick", *extra],
                          capture_output=True, text=True, timeout=600,
                          env={**os.environ, **env_cache})
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


def test_bench_import_quick(tmp_path):
    out = run_bench("bench_import.py", tmp_path)
    row = next(line for line in out.splitlines() if line.startswith("CMU ASF/AMC"))
    motions, frames = (int(x) for x in row.split()[-4:-2])
    assert motions == 10 and frames > 10_000


def test_bench_index_quick(tmp_path):
    out = run_bench("bench_index.py", tmp_path)
    assert "cached=True" in out
    recalls = [float(line.split()[-1]) for line in out.splitlines()
               if line.startswith(("exact", "matrix", "brute"))]
    assert recalls == [1.0, 1.0, 1.0]  # the exact back ends agree with each other


@pytest.mark.parametrize("name", ["bench_retrieval.py"])
def test_bench_retrieval_quick(tmp_path, name):
    out = run_bench(name, tmp_path)
    top4 = re.search(r"top-4\s+([\d.]+) %", out)
    assert top4 and float(top4.group(1)) >= 80.0
    assert "3-sketch sequence with splicing" in out


def test_bench_sketch_quick(tmp_path):
    out = run_bench("bench_sketch.py", tmp_path)
    rows = {float(line.split("|")[0]): [float(x) for x in re.findall(r"[\d.]+", line.split("|", 1)[1])]
            for line in out.splitlines() if re.match(r"\s*\d+\.\d+ \|", line)}
    assert set(rows) == {0.0, 1.0}
    # clean drawings are read almost exactly; a quick sketch's limbs within a few degrees
    assert rows[0.0][2] < 1.0 and rows[1.0][2] < 5.0  # median direction error, degrees
    assert rows[0.0][6] == 0.0 and rows[1.0][5] < 1.0  # no limb missing, hardly one reversed


def test_bench_drawing_quick(tmp_path):
    out = run_bench("bench_drawing.py", tmp_path)
    rows = [line for line in out.splitlines() if "|" in line and not line.startswith("way")]
    assert len(rows) >= 12 and rows[0].startswith("rule")


def test_bench_by_hand_quick(tmp_path):
    out = run_bench("bench_by_hand.py", tmp_path)
    whole = re.search(r"every jitter: (\d+) of (\d+)", out)
    assert whole and int(whole.group(2)) == 17
    assert int(whole.group(1)) >= 15         # 16 of 17 when measured (docs/benchmarks.md)


def test_bench_scale_quick(tmp_path):
    out = run_bench("bench_scale.py", tmp_path)
    rows = {line.split()[0] for line in out.splitlines() if line.strip()}
    assert {"cold", "warm", "GUI", "query", "one-posture", "three-posture"} <= rows
    # the generated library is the perturbed copies: 2 x subject 02's 10 motions
    assert re.search(r"^motions\s+20\b", out, re.M)


def test_bench_label_speed_quick(tmp_path):
    out = run_bench("bench_label_speed.py", tmp_path)
    rows = [line for line in out.splitlines() if "| this" in line]
    assert len(rows) == 14                    # 13 ways of drawing and "all"
    # wall / CPU medians and p95 in ms, then the joint error (% of figure height)
    for row in rows:
        numbers = [float(x) for x in re.findall(r"\d+\.\d+", row.split("| this", 1)[1])]
        assert len(numbers) == 5 and all(x > 0 for x in numbers[:4])


def test_bench_styles_quick(tmp_path):
    from sketchmo.core.testing.drawing_styles import STYLES
    from sketchmo.core.testing.drawing_ways import MATRIX_WAYS

    out = run_bench("bench_styles.py", tmp_path, "--out", str(tmp_path / "out"))
    written = (tmp_path / "out" / "styles.txt").read_text()
    assert (tmp_path / "out" / "styles.png").stat().st_size > 10_000
    for text in (out, written):
        rows = {}
        for line in text.splitlines():
            cells = [c.strip() for c in line.split("|")]
            if len(cells) == 10 and cells[0] in STYLES:
                numbers = re.findall(r"-?\d+\.\d+|nan", " ".join(cells[2:]))
                rows[(cells[0], cells[1])] = [float(x) for x in numbers]
        # every style x way cell, each with its 14 numbers
        assert set(rows) == {(s, w) for s in STYLES for w in MATRIX_WAYS}
        for (style, way), v in rows.items():
            assert len(v) == 14, (style, way, v)
            top4, no_swap, *errs = v[:11]
            assert 0.0 <= no_swap <= top4 <= 100.0, (style, way)
            assert all(x >= 0.0 for x in errs if x == x), (style, way)
            assert v[-2] > 0.0 and v[-1] > 0.0       # label ms p95, CPU p95
        # the plain simulator drawing by the rule is read and found
        clean = rows[("clean", "rule")]
        assert clean[0] >= 75.0 and clean[2] < 4.0 and clean[6] < 8.0
    assert "quick/rule: elbow median" in out


def test_bench_sketches_needed_quick(tmp_path):
    out = run_bench("bench_sketches_needed.py", tmp_path)
    rows = [line for line in out.splitlines() if "found within 1 sketch" in line]
    assert [r.split(":")[0].strip() for r in rows] == ["without picks", "with picks"]
    for row in rows:
        shares = [float(x) for x in re.findall(r"([\d.]+) %", row)]
        assert len(shares) == 3 and shares == sorted(shares) and all(0 <= s <= 100 for s in shares)
