"""Test-only dependencies stay test-only (runs whether or not they are installed)."""
from __future__ import annotations

import ast

from conftest import ROOT


def test_the_app_never_imports_hid_tools():
    """hid-tools is GPL-2.0 and a test-only dependency: no module of the app or the engine
    may import it (checked on the import statements of every source file)."""
    offenders = []
    for path in sorted((ROOT / "app").rglob("*.py")) + sorted((ROOT / "core").rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            offenders += [f"{path.relative_to(ROOT)}:{node.lineno}" for n in names
                          if n.split(".")[0] == "hidtools"]
    assert offenders == []
