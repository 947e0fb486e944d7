"""Rig profiles: which points of a skeleton are the paper's 12 body joints.

Profiles are data (``config/rigs.toml``, extendable by a user TOML file). A profile maps
each body joint to candidate point names; :func:`attach_body` picks the first profile that
fits a skeleton and fills ``Motion.rig``, ``Motion.body_points`` and ``Motion.driving``.
"""
from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

import numpy as np

from sketchmo.core.config import merge_tables
from sketchmo.core.model.body import JOINTS
from sketchmo.core.errors import RigError
from sketchmo.core.model.motion import Motion, Skeleton


def load_profiles(extra: str | Path | None = None) -> dict[str, dict]:
    """The built-in profiles, with a user file's profiles merged over them (a same-named
    profile changes only the keys the user gives; the user's profiles are tried first)."""
    text = resources.files("sketchmo.config").joinpath("rigs.toml").read_text("utf-8")
    profiles = tomllib.loads(text)
    if extra:
        try:
            with open(extra, "rb") as fh:
                user = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise RigError(f"rig profiles {extra}: {exc}") from None
        merged = merge_tables(profiles, user)  # a built-in profile named again changes key by key
        profiles = {name: merged[name] for name in (*user, *profiles)}  # the user's are tried first
    return profiles


def _strip(name: str) -> str:
    return name.split(":")[-1]


def _resolve(skel: Skeleton, candidates: list[str]) -> int | None:
    for cand in candidates:
        idx = skel.point_index(cand)
        if idx is not None:
            return idx
    return None


def match_profile(skel: Skeleton, profiles: dict[str, dict]) -> tuple[str, np.ndarray]:
    """The first profile whose ``requires`` and 12 body joints all resolve.

    Returns
    -------
    name : str
    body_points : array of int, shape (12,)

    Raises
    ------
    RigError
        No profile fits; the message names the joints the closest profile misses.
    """
    stripped = Skeleton([_strip(n) for n in skel.names], skel.parents, skel.offsets,
                        skel.end_parents, skel.end_offsets, skel.euler_orders)
    best: tuple[int, str, list[str]] | None = None
    for name, prof in profiles.items():
        missing = [r for r in prof.get("requires", []) if stripped.point_index(r) is None]
        points = []
        for joint in JOINTS:
            idx = _resolve(stripped, list(prof.get(joint, [])))
            if idx is None:
                missing.append(f"{joint} ({' or '.join(prof.get(joint, [])) or 'no names'})")
            points.append(idx)
        if not missing:
            return name, np.array(points, dtype=np.intp)
        if best is None or len(missing) < best[0]:
            best = (len(missing), name, missing)
    if best is None:
        raise RigError("no rig profiles configured")
    raise RigError(f"unknown rig: closest profile '{best[1]}' lacks " + ", ".join(best[2][:6])
                   + (" …" if len(best[2]) > 6 else ""))


def driving_joints(skel: Skeleton, body_points: np.ndarray) -> np.ndarray:
    """Joints whose rotation moves at least one body joint (the w_k = 1 of eq. 1).

    A joint's position depends on its strict ancestors' rotations; an End Site's on its
    joint and that joint's ancestors.

    Returns
    -------
    array of bool, shape (J,)
    """
    n = skel.n_joints
    out = np.zeros(n, dtype=bool)
    for p in body_points:
        j = int(skel.end_parents[p - n]) if p >= n else int(skel.parents[p])
        while j >= 0:
            out[j] = True
            j = int(skel.parents[j])
    return out


def attach_body(motion: Motion, profiles: dict[str, dict]) -> None:
    """Fill ``rig``, ``body_points`` and ``driving`` of a motion in place (see
    :func:`match_profile` for errors)."""
    motion.rig, motion.body_points = match_profile(motion.skeleton, profiles)
    motion.driving = driving_joints(motion.skeleton, motion.body_points)
