"""The ``[library]`` table, read once (its defaults and reasons live only in
config/default.toml)."""
from __future__ import annotations

from dataclasses import dataclass, field

from sketchmo.core.config import limits


@dataclass(frozen=True)
class LibrarySettings:
    """Where the motions come from and how they are read: see config/default.toml."""

    path: str
    amc_default_fps: float = field(metadata=limits(1, 10000))
    rig_profiles: str
    workers: int = field(metadata=limits(0, 1024))
    parallel_min_files: int = field(metadata=limits(0, 10**9))
