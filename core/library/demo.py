"""The built-in demo library: a dozen keyframed motions on a CMU-like skeleton, made here.

This is synthetic demo content (no captured data): enough for the app to start on a fresh
machine and show the whole workflow. Motions are written as BVH through our own writer and
read back through our own importer, like any library.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from sketchmo.core.model.motion import Motion, Skeleton
from sketchmo.core.model.rotations import axis_rotation, matrix_to_quat
from sketchmo.core.io.bvh import write_bvh

DEMO_VERSION = 1
FPS = 30.0

# name, parent, offset (metres; T-pose, facing +Z, figure's left = +X)
_JOINTS = [
    ("Hips", None, (0, 0, 0)),
    ("LHipJoint", "Hips", (0, 0, 0)),
    ("LeftUpLeg", "LHipJoint", (0.09, -0.06, 0.0)),
    ("LeftLeg", "LeftUpLeg", (0, -0.43, 0)),
    ("LeftFoot", "LeftLeg", (0, -0.42, 0)),
    ("LeftToeBase", "LeftFoot", (0, -0.05, 0.13)),
    ("RHipJoint", "Hips", (0, 0, 0)),
    ("RightUpLeg", "RHipJoint", (-0.09, -0.06, 0.0)),
    ("RightLeg", "RightUpLeg", (0, -0.43, 0)),
    ("RightFoot", "RightLeg", (0, -0.42, 0)),
    ("RightToeBase", "RightFoot", (0, -0.05, 0.13)),
    ("LowerBack", "Hips", (0, 0, 0)),
    ("Spine", "LowerBack", (0, 0.12, 0)),
    ("Spine1", "Spine", (0, 0.14, 0)),
    ("Neck", "Spine1", (0, 0.20, 0)),
    ("Head", "Neck", (0, 0.10, 0.01)),
    ("LeftShoulder", "Spine1", (0.02, 0.17, 0)),
    ("LeftArm", "LeftShoulder", (0.16, 0.0, 0)),
    ("LeftForeArm", "LeftArm", (0.28, 0, 0)),
    ("LeftHand", "LeftForeArm", (0.25, 0, 0)),
    ("RightShoulder", "Spine1", (-0.02, 0.17, 0)),
    ("RightArm", "RightShoulder", (-0.16, 0.0, 0)),
    ("RightForeArm", "RightArm", (-0.28, 0, 0)),
    ("RightHand", "RightForeArm", (-0.25, 0, 0)),
]
_ENDS = {"LeftToeBase": (0, 0, 0.05), "RightToeBase": (0, 0, 0.05), "Head": (0, 0.15, 0),
         "LeftHand": (0.08, 0, 0), "RightHand": (-0.08, 0, 0)}
_HIP_HEIGHT = 0.06 + 0.43 + 0.42 + 0.05  # standing, feet flat


def demo_skeleton() -> Skeleton:
    names = [n for n, _, _ in _JOINTS]
    parents = np.array([-1 if p is None else names.index(p) for _, p, _ in _JOINTS], np.intp)
    offsets = np.array([o for _, _, o in _JOINTS], float)
    end_names = list(_ENDS)
    return Skeleton(names, parents, offsets,
                    np.array([names.index(n) for n in end_names], np.intp),
                    np.array([_ENDS[n] for n in end_names], float), ["ZYX"] * len(names))


def _deg(x):
    return np.deg2rad(x)


class _Pose:
    """Per-frame joint angles (degrees) for a motion of F frames; composed into local
    rotations as Ry(twist) · Rx(flex) · Rz(side)."""

    def __init__(self, n: int):
        self.n = n
        self.flex: dict[str, np.ndarray] = {}
        self.side: dict[str, np.ndarray] = {}
        self.twist: dict[str, np.ndarray] = {}
        self.root = np.zeros((n, 3))
        self.root[:, 1] = _HIP_HEIGHT
        self.heading = np.zeros(n)
        # Arms hang down by default (T-pose rotated by 75 degrees about Z).
        self.set("LeftArm", side=-75)
        self.set("RightArm", side=75)

    def set(self, joint: str, flex=None, side=None, twist=None) -> None:
        for table, v in ((self.flex, flex), (self.side, side), (self.twist, twist)):
            if v is not None:
                table[joint] = np.broadcast_to(np.asarray(v, float), (self.n,)) + table.get(joint, 0)

    def motion(self, name: str, description: str) -> Motion:
        skel = demo_skeleton()
        rot = np.empty((self.n, skel.n_joints, 4))
        for j, jn in enumerate(skel.names):
            m = (axis_rotation("Y", _deg(self.twist.get(jn, np.zeros(self.n))))
                 @ axis_rotation("X", _deg(self.flex.get(jn, np.zeros(self.n))))
                 @ axis_rotation("Z", _deg(self.side.get(jn, np.zeros(self.n)))))
            if j == 0:
                m = axis_rotation("Y", _deg(self.heading)) @ m
            rot[:, j] = matrix_to_quat(m)
        return Motion(id=name, source=f"demo:{name}", format="synthetic", fps=FPS,
                      skeleton=skel, root_positions=self.root.copy(), rotations=rot,
                      description=description)


def _t(seconds: float) -> np.ndarray:
    return np.arange(int(round(seconds * FPS))) / FPS


def _smooth(t, keys):
    """Piecewise-smooth (cosine-eased) interpolation through (time, value) keys."""
    kt = np.array([k[0] for k in keys], float)
    kv = np.array([k[1] for k in keys], float)
    i = np.clip(np.searchsorted(kt, t, side="right") - 1, 0, len(kt) - 2)
    u = np.clip((t - kt[i]) / np.maximum(kt[i + 1] - kt[i], 1e-9), 0, 1)
    u = 0.5 - 0.5 * np.cos(np.pi * u)
    return kv[i] + (kv[i + 1] - kv[i]) * u


def _gait(name: str, desc: str, seconds: float, speed: float, cadence: float, hip: float,
          knee: float, arm: float, elbow: float, lean: float, bounce: float) -> Motion:
    t = _t(seconds)
    ph = 2 * np.pi * cadence * t
    p = _Pose(len(t))
    for side, sgn in (("Left", 1), ("Right", -1)):
        s = np.sin(ph + (0 if sgn > 0 else np.pi))
        c = np.cos(ph + (0 if sgn > 0 else np.pi))
        p.set(f"{side}UpLeg", flex=-hip * s)
        p.set(f"{side}Leg", flex=knee * np.clip(c, 0, None) + 5)
        p.set(f"{side}Arm", flex=arm * s * 0.0)
        p.set(f"{side}Arm", flex=-arm * np.sin(ph + (np.pi if sgn > 0 else 0)))
        p.set(f"{side}ForeArm", twist=0, flex=0)
        p.set(f"{side}ForeArm", side=sgn * -elbow * 0 + 0)
        # Elbow bends forward: rotate the forearm about the arm's flexion axis.
        p.set(f"{side}ForeArm", flex=-elbow)
    p.set("LowerBack", flex=lean)
    p.root[:, 2] = speed * t
    p.root[:, 1] = _HIP_HEIGHT - 0.02 + bounce * np.abs(np.sin(ph))
    return p.motion(name, desc)


def _walk():
    return _gait("demo_walk", "walk (synthetic demo)", 4.0, 1.3, 0.9, 25, 45, 20, 15, 3, 0.03)


def _run():
    return _gait("demo_run", "run (synthetic demo)", 3.0, 3.5, 1.4, 45, 95, 45, 80, 12, 0.07)


def _jump():
    t = _t(3.0)
    p = _Pose(len(t))
    crouch = _smooth(t, [(0, 0), (0.6, 1), (0.9, 1), (1.1, 0), (1.6, 0), (1.8, 0.6), (2.2, 0), (3, 0)])
    air = np.clip(np.sin(np.pi * (t - 1.1) / 0.5), 0, None) * ((t > 1.1) & (t < 1.6))
    arms = _smooth(t, [(0, 0), (0.6, -40), (1.0, 160), (1.5, 160), (1.9, 0), (3, 0)])
    for side in ("Left", "Right"):
        p.set(f"{side}UpLeg", flex=-70 * crouch)
        p.set(f"{side}Leg", flex=110 * crouch)
        p.set(f"{side}Arm", flex=-arms)
    p.set("LowerBack", flex=35 * crouch)
    p.root[:, 1] = _HIP_HEIGHT - 0.35 * crouch + 0.45 * air
    return p.motion("demo_jump", "jump up with arm swing (synthetic demo)")


def _wave():
    t = _t(4.0)
    p = _Pose(len(t))
    up = _smooth(t, [(0, 0), (0.7, 1), (3.3, 1), (4, 0)])
    p.set("RightArm", side=-150 * up)
    p.set("RightForeArm", side=(40 + 30 * np.sin(2 * np.pi * 1.5 * t)) * up)
    return p.motion("demo_wave", "wave the right hand (synthetic demo)")


def _punch():
    t = _t(3.0)
    p = _Pose(len(t))
    guard = _smooth(t, [(0, 0), (0.4, 1), (2.6, 1), (3, 0)])
    jab_r = _smooth(t, [(0, 0), (0.8, 0), (1.0, 1), (1.3, 0), (3, 0)])
    jab_l = _smooth(t, [(0, 0), (1.6, 0), (1.8, 1), (2.1, 0), (3, 0)])
    for side, jab, sgn in (("Right", jab_r, 1), ("Left", jab_l, -1)):
        p.set(f"{side}Arm", side=sgn * 65 * jab, flex=-60 * guard - 20 * jab)
        p.set(f"{side}ForeArm", flex=-120 * guard * (1 - jab))
    p.set("LeftUpLeg", flex=-15 * guard)
    p.set("LeftLeg", flex=20 * guard)
    p.set("LowerBack", twist=20 * jab_r - 20 * jab_l)
    return p.motion("demo_punch", "boxing: right and left jab (synthetic demo)")


def _kick():
    t = _t(3.0)
    p = _Pose(len(t))
    kick = _smooth(t, [(0, 0), (0.8, 0.3), (1.2, 1), (1.6, 0.3), (2.0, 0), (3, 0)])
    knee = _smooth(t, [(0, 0), (0.8, 90), (1.2, 5), (1.6, 90), (2.0, 0), (3, 0)])
    p.set("RightUpLeg", flex=-95 * kick)
    p.set("RightLeg", flex=knee)
    p.set("LowerBack", flex=-15 * kick)
    p.set("LeftArm", side=35 * kick)
    p.set("RightArm", side=-35 * kick)
    return p.motion("demo_kick", "front kick with the right leg (synthetic demo)")


def _crouch(p: "_Pose", amount: np.ndarray, hip: float, knee: float, ankle: float,
            arm: float, forearm: float, back: float, drop: float, back_shift: float) -> None:
    """Both legs and arms flexed together, pelvis lowered and moved back: squats and
    sitting down are the same movement with other angles (degrees at ``amount`` = 1)."""
    for side in ("Left", "Right"):
        p.set(f"{side}UpLeg", flex=hip * amount)
        p.set(f"{side}Leg", flex=knee * amount)
        p.set(f"{side}Foot", flex=ankle * amount)
        p.set(f"{side}Arm", flex=arm * amount)
        p.set(f"{side}ForeArm", flex=forearm * amount)
    p.set("LowerBack", flex=back * amount)
    p.root[:, 1] = _HIP_HEIGHT - drop * amount
    p.root[:, 2] = -back_shift * amount


def _squat():
    t = _t(4.0)
    p = _Pose(len(t))
    d = _smooth(t, [(0, 0), (1, 1), (1.5, 1), (2.5, 0), (3.2, 1), (4, 0)])
    _crouch(p, d, hip=-100, knee=120, ankle=-20, arm=-90, forearm=0, back=30, drop=0.45,
            back_shift=0.2)
    return p.motion("demo_squat", "squats, arms forward (synthetic demo)")


def _jumping_jack():
    t = _t(4.0)
    p = _Pose(len(t))
    o = 0.5 - 0.5 * np.cos(2 * np.pi * 1.0 * t)
    p.set("LeftArm", side=-150 * o)
    p.set("RightArm", side=150 * o)
    p.set("LeftUpLeg", side=20 * o)
    p.set("RightUpLeg", side=-20 * o)
    p.root[:, 1] = _HIP_HEIGHT - 0.03 + 0.08 * np.abs(np.sin(2 * np.pi * 1.0 * t))
    return p.motion("demo_jumping_jack", "jumping jacks (synthetic demo)")


def _bow():
    t = _t(3.0)
    p = _Pose(len(t))
    b = _smooth(t, [(0, 0), (1, 1), (1.8, 1), (2.7, 0), (3, 0)])
    p.set("LowerBack", flex=40 * b)
    p.set("Spine", flex=25 * b)
    p.set("Neck", flex=15 * b)
    p.set("LeftArm", side=12 * b)
    p.set("RightArm", side=-12 * b)
    return p.motion("demo_bow", "bow (synthetic demo)")


def _sit():
    t = _t(4.0)
    p = _Pose(len(t))
    s = _smooth(t, [(0, 0), (1.5, 1), (2.5, 1), (4, 0)])
    _crouch(p, s, hip=-90, knee=90, ankle=0, arm=-30, forearm=-40, back=15, drop=0.43,
            back_shift=0.35)
    return p.motion("demo_sit", "sit down on a chair and stand up (synthetic demo)")


def _reach_up():
    t = _t(3.0)
    p = _Pose(len(t))
    r = _smooth(t, [(0, 0), (1, 1), (2, 1), (3, 0)])
    p.set("LeftArm", flex=-160 * r)
    p.set("RightArm", flex=-160 * r)
    p.set("LowerBack", flex=-10 * r)
    return p.motion("demo_reach", "reach up with both arms (synthetic demo)")


def _lie_down():
    t = _t(4.0)
    p = _Pose(len(t))
    d = _smooth(t, [(0, 0), (1.5, 0.5), (2.5, 1), (4, 1)])
    k = _smooth(t, [(0, 0), (1.5, 1), (2.5, 0), (4, 0)])
    p.set("Hips", flex=90 * d)
    for side in ("Left", "Right"):
        p.set(f"{side}UpLeg", flex=-80 * k)
        p.set(f"{side}Leg", flex=100 * k)
    p.root[:, 1] = _HIP_HEIGHT - (_HIP_HEIGHT - 0.12) * d
    return p.motion("demo_lie_down", "kneel and lie down on the floor (synthetic demo)")


DEMO_MOTIONS = (_walk, _run, _jump, _wave, _punch, _kick, _squat, _jumping_jack, _bow, _sit,
                _reach_up, _lie_down)


def demo_motions() -> list[Motion]:
    """The demo motions, built in memory."""
    return [f() for f in DEMO_MOTIONS]


def write_demo_library(folder: str | Path) -> Path:
    """Write the demo motions as BVH files into ``folder`` (created; returns it)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    for m in demo_motions():
        write_bvh(folder / f"{m.id}.bvh", m)
    (folder / "README.txt").write_text(
        "sketchmo demo library: synthetic keyframed motions generated by sketchmo itself.\n"
        "Not motion capture.\n", encoding="utf-8")
    return folder


def demo_library_path(cache_root: str | Path) -> Path:
    """The demo library folder under the cache, written on first use."""
    folder = Path(cache_root) / f"demo-v{DEMO_VERSION}"
    if not all((folder / f"demo{f.__name__}.bvh").exists() for f in DEMO_MOTIONS):
        write_demo_library(folder)
    return folder
