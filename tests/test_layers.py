"""The engine's stages import downward only.

    model <- io <- library <- search <- build <- retrieval
                                     <- sketch

A stage may import the stages below it (an arrow points from a stage to those that may
import it); ``config`` and ``errors`` are base utilities every stage may import;
``testing`` is test support and may import anything. Nothing in ``core`` imports the app.
Every module under core/ is parsed (imports inside functions count too). On the code
before core/build existed this failed: library/build.py imported search and retrieval.
"""
from __future__ import annotations

import ast
from pathlib import Path

CORE = Path(__file__).resolve().parents[1] / "core"

#: Stage -> the stages it may import (besides itself and the base utilities).
ALLOWED: dict[str, set[str]] = {
    "model": set(),
    "io": {"model"},
    "library": {"model", "io"},
    "search": {"model", "io", "library"},
    "build": {"model", "io", "library", "search"},
    "retrieval": {"model", "io", "library", "search", "build"},
    "sketch": {"model", "io", "library", "search"},
}
#: Base utilities: any stage may import them; they import only each other.
BASE: dict[str, set[str]] = {"errors": set(), "config": {"errors"}}
#: Test support: may import any stage.
TEST_SUPPORT = "testing"


def _stage_of(module: str) -> str | None:
    """The stage of a ``sketchmo.core`` module name (None: the package itself)."""
    parts = module.split(".")
    return parts[2] if len(parts) > 2 else None


def _imported(tree: ast.Module, package: str) -> list[tuple[int, str]]:
    """(line, module) of every import in a module of ``package``; ``from a import b``
    gives ``a.b`` (b may be a module)."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            out += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
    return sorted(out)


def layer_violations(core: Path) -> list[str]:
    """One line per import under ``core`` that breaks the rule."""
    problems = []
    for path in sorted(core.rglob("*.py")):
        rel = path.relative_to(core)
        parts = ("sketchmo", "core", *rel.with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        module = ".".join(parts)
        package = module if path.name == "__init__.py" else module.rpartition(".")[0]
        stage = _stage_of(module)
        for line, name in _imported(ast.parse(path.read_text(encoding="utf-8")), package):
            if name.split(".")[:2] == ["sketchmo", "app"]:
                problems.append(f"{rel}:{line}: core imports the app ({name})")
                continue
            if not name.startswith("sketchmo.core."):
                continue  # the standard library, numpy, scipy, or the package itself
            target = _stage_of(name)
            if stage in (None, TEST_SUPPORT) or target == stage:
                continue
            if stage in BASE:
                ok = target in BASE[stage]
            elif stage in ALLOWED:
                ok = target in BASE or target in ALLOWED[stage]
            else:
                problems.append(f"{rel}: stage {stage!r} is not in the layer table")
                break
            if not ok:
                problems.append(f"{rel}:{line}: {stage} imports {target} ({name})")
    return problems


def test_stages_import_downward_only():
    assert layer_violations(CORE) == []


def test_an_upward_import_is_found(tmp_path):
    """The check itself: an upward import, one from a function body, a relative one and an
    unknown stage are each reported."""
    (tmp_path / "search").mkdir()
    (tmp_path / "search" / "x.py").write_text(
        "from sketchmo.core.retrieval.results import Candidate\n"
        "def f():\n    import sketchmo.core.build.pipeline\n"
        "from ..sketch import label\n")
    (tmp_path / "newstage").mkdir()
    (tmp_path / "newstage" / "y.py").write_text("import sketchmo.core.model.body\n")
    (tmp_path / "config.py").write_text("from sketchmo.core.model import body\n")
    (tmp_path / "io").mkdir()
    (tmp_path / "io" / "z.py").write_text("from sketchmo.core.config import load_config\n"
                                          "from sketchmo.app.cli import main\n")
    found = layer_violations(tmp_path)
    assert found == ["config.py:1: config imports model (sketchmo.core.model.body)",
                     "io/z.py:2: core imports the app (sketchmo.app.cli.main)",
                     "newstage/y.py: stage 'newstage' is not in the layer table",
                     "search/x.py:1: search imports retrieval "
                     "(sketchmo.core.retrieval.results.Candidate)",
                     "search/x.py:3: search imports build (sketchmo.core.build.pipeline)",
                     "search/x.py:4: search imports sketch (sketchmo.core.sketch.label)"]
