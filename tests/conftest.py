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


#: Real CMU motions of the subjects held out of the reader's tuning (it is tuned on
#: 02, 05, 14, 49): one each of 09, 16, 127 and 03.
HELD_OUT_MOTIONS = ("09/09_01.amc", "16/16_01.amc", "127/127_05.amc", "03/03_01.amc")


def held_out_frames(per_motion: int, seed: int):
    """Random frames of :data:`HELD_OUT_MOTIONS` as 12-joint bodies.

    Returns
    -------
    ndarray, shape (per_motion * motions found, 12, 3)
        Metres, Y up; ``per_motion`` frames of each motion in turn.
    """
    import numpy as np

    from sketchmo.core.library.scan import load_motion

    rng = np.random.default_rng(seed)
    found = [load_motion(SHARED / "mocap" / "cmu" / m).body for m in HELD_OUT_MOTIONS
             if (SHARED / "mocap" / "cmu" / m).is_file()]
    assert len(found) >= 3, f"held-out CMU motions missing under {SHARED}"
    return np.asarray([b[rng.integers(len(b))] for b in found for _ in range(per_motion)])
