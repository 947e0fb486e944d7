"""Splicing motion pieces into one continuous motion.

At each seam the next piece is turned about +Y and moved in the ground plane so that it
starts where (and facing where) the previous piece ended, and the difference between the
two poses at the seam is faded out over a short window (a decaying per-joint rotation
offset, slerped towards identity; the same for the root height). Unlike a cross-fade to a
held pose, this keeps the new piece's own movement, so no joint jumps and none freezes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sketchmo.core.model.motion import Motion, forward_kinematics
from sketchmo.core.model.rotations import (heading_angle, quat_conjugate, quat_multiply, quat_slerp,
                        yaw_quat)


@dataclass
class Piece:
    """Frames ``start .. end`` (inclusive) of a motion."""

    motion: Motion
    start: int
    end: int


def _resample(rot: np.ndarray, pos: np.ndarray, fps_from: float, fps_to: float):
    if abs(fps_from - fps_to) < 1e-6 or len(rot) < 2:
        return rot, pos
    n = max(2, int(round((len(rot) - 1) * fps_to / fps_from)) + 1)
    src = np.linspace(0, len(rot) - 1, n)
    lo = np.floor(src).astype(int)
    hi = np.minimum(lo + 1, len(rot) - 1)
    u = src - lo
    r = quat_slerp(rot[lo], rot[hi], u[:, None])
    p = pos[lo] + (pos[hi] - pos[lo]) * u[:, None]
    return r, p


def _seam_gap(skel, prev_rot, prev_pos, new_rot, new_pos) -> float:
    """Largest joint distance (metres) between two poses: how far the blend must move."""
    rot = np.stack([prev_rot, new_rot])
    pos = np.stack([prev_pos, new_pos])
    pts = forward_kinematics(skel, pos, rot)
    return float(np.linalg.norm(pts[1] - pts[0], axis=-1).max())


def splice(pieces: list[Piece], blend_s: float = 0.2, motion_id: str = "spliced",
           blend_speed: float = 1.0) -> tuple[Motion, list[int]]:
    """Join pieces into one motion on the first piece's skeleton and frame rate.

    All pieces must share the skeleton's joint names (the motion graph only links motions
    of one skeleton group). A seam whose poses differ a lot (a direct blend where the
    motion graph had no path) is faded over a longer window, so that the fade moves no
    joint faster than ``blend_speed`` m/s on top of the motion's own movement.

    Returns
    -------
    motion : Motion
    seams : list of int
        Output frame index where each later piece starts.
    """
    if not pieces:
        raise ValueError("nothing to splice")
    first = pieces[0].motion
    fps = first.fps
    names = first.skeleton.names
    rots, poss, seams = [], [], []
    for n, pc in enumerate(pieces):
        m = pc.motion
        if m.skeleton.names != names:
            raise ValueError(f"cannot splice {m.id} onto {first.id}: different skeletons")
        s, e = max(0, pc.start), min(m.n_frames - 1, pc.end)
        rot = m.rotations[s:e + 1].copy()
        pos = m.root_positions[s:e + 1].copy()
        rot, pos = _resample(rot, pos, m.fps, fps)
        if n == 0:
            rots.append(rot)
            poss.append(pos)
            continue
        prev_rot, prev_pos = rots[-1][-1], poss[-1][-1]
        # Heading and ground position: continue from where the previous piece ended.
        dyaw = heading_angle(prev_rot[0]) - heading_angle(rot[0, 0])
        yq = yaw_quat(dyaw)
        rot[:, 0] = quat_multiply(yq, rot[:, 0])
        c, si = np.cos(dyaw), np.sin(dyaw)
        rel = pos - pos[0]
        x = c * rel[:, 0] + si * rel[:, 2]
        z = -si * rel[:, 0] + c * rel[:, 2]
        pos = np.stack([prev_pos[0] + x, pos[:, 1], prev_pos[2] + z], axis=-1)
        # Seam offset (previous last pose relative to this first pose), faded out.
        off = quat_multiply(rot[0], quat_conjugate(prev_rot))  # per joint: new0 = off·prev
        inv_off = quat_conjugate(off)
        height_off = prev_pos[1] - pos[0, 1]
        gap = _seam_gap(first.skeleton, prev_rot, prev_pos, rot[0], pos[0])
        w = max(1, int(round(max(blend_s, gap / max(blend_speed, 1e-3)) * fps)))
        w = min(w, max(1, len(rot) - 1))
        k = np.arange(len(rot))
        fade = np.clip(1.0 - k / w, 0.0, 1.0)
        fade = fade * fade * (3 - 2 * fade)  # smoothstep: no kink at either end
        ident = np.zeros_like(inv_off)
        ident[..., 0] = 1.0
        corr = quat_slerp(np.broadcast_to(ident, rot.shape), np.broadcast_to(inv_off, rot.shape),
                          np.broadcast_to(fade[:, None], rot.shape[:2]))
        rot = quat_multiply(corr, rot)
        pos[:, 1] += height_off * fade
        # Frame 0 of the new piece now equals the previous last frame: drop the duplicate.
        rot, pos = rot[1:], pos[1:]
        if len(rot) == 0:
            continue
        seams.append(sum(len(r) for r in rots))
        rots.append(rot)
        poss.append(pos)
    rotations = np.concatenate(rots)
    rotations /= np.linalg.norm(rotations, axis=-1, keepdims=True)
    out = Motion(id=motion_id, source=first.source, format=first.format, fps=fps,
                 skeleton=first.skeleton, root_positions=np.concatenate(poss),
                 rotations=rotations, translations=None, rig=first.rig,
                 body_points=first.body_points, driving=first.driving,
                 description="spliced: " + " + ".join(dict.fromkeys(p.motion.id for p in pieces)))
    return out, seams
