"""A found motion playing in the 3D viewport: its FK points, bone table and clock."""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.motion import Motion

from sketchmo.app.gui.palette import skeleton_bone_table


class Playback:
    """A synthesized result playing in the viewport.

    Parameters
    ----------
    motion : Motion
    marks : list of int
        Output frames where each sketched posture matched.
    picked : set of int, optional
        The sketches (indices into ``marks``) that matched a candidate the user picked.
    speed : float
        Playback speed (a new result keeps the previous one's).
    """

    def __init__(self, motion: Motion, marks: list[int], speed: float = 1.0,
                 picked: set[int] | None = None) -> None:
        self.motion = motion
        self.marks = list(marks)
        self.picked = set(picked or ())
        self.points = motion.points  # (F, P, 3) float32, computed once
        self.bone_from, self.bone_to, self.colors = skeleton_bone_table(
            motion.skeleton.parents, motion.skeleton.end_parents, motion.body_points)
        # Every frame's bones (F, B, 2, 3), made once: the viewport draws a new frame of
        # them every frame it shows.
        self.bones = np.stack([self.points[:, self.bone_from], self.points[:, self.bone_to]], 2)
        self.frame = 0.0
        self.playing = True
        self.speed = float(speed)
        foot = self.points[..., 1].min()
        self.ground_y = float(foot) if np.isfinite(foot) else 0.0
        top = self.points[..., 1].max()
        #: From the lowest point of the clip to its highest (a jump with the arms up).
        self.height = float(top - self.ground_y) if np.isfinite(top) else 0.0

    @property
    def n_frames(self) -> int:
        return int(self.points.shape[0])

    def advance(self, dt: float) -> None:
        if self.playing and self.n_frames > 1:
            self.frame = (self.frame + dt * self.motion.fps * self.speed) % self.n_frames

    def segments(self) -> np.ndarray:
        """Bones of the current frame, shape (B, 2, 3)."""
        return self.bones[int(self.frame) % self.n_frames]

    def root(self) -> np.ndarray:
        """The root point (3,) of the current frame (the camera follows it)."""
        return self.points[int(self.frame) % self.n_frames, 0]
