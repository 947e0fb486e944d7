"""Shared test helpers: where the real data lives (../shared beside the project, read in
place and never written)."""
from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"


@pytest.fixture(scope="session")
def shared() -> Path:
    if not SHARED.is_dir():
        pytest.fail(f"real test data missing: expected {SHARED} beside the project")
    return SHARED
