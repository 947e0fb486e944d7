"""Measure the stick-figure priors of :mod:`sketchmo.core.sketch.scoring` on real bodies.

The figure reader scores each way of reading a drawing as a body by how plausible the
resulting stick figure is: limb lengths relative to the trunk, where the arms meet the
trunk, which way the limbs point relative to the trunk. Those numbers are not guessed:
this script measures them on the shared CMU bodies (12-joint bodies as the library
computes them), projected orthographically from 16 azimuths around the vertical (the
index's views) and from 10 and 25 degrees above, and writes them as histograms of
costs (``-log p`` relative to the most likely bin) into ``core/sketch/priors_table.py``.

Only the tuning subjects are used (02, 05, 14, 49); the benchmarks report on the others.

Run by hand (offline: the labeller only reads the table it writes)::

    python tests/tools/measure_priors.py [--shared ../shared] [--every 20]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from sketchmo.core.model.body import JOINT_INDEX

#: Subjects whose motions the priors are measured on (held out of the benchmarks' reports).
TUNING_SUBJECTS = ("02", "05", "14", "49")
#: Feature name -> (low, high, bins) of its histogram.
BINS = {
    "log_arm": (-3.0, 1.5, 30),     # log(arm polyline length / torso length)
    "log_leg": (-3.0, 1.5, 30),     # log(leg polyline length / torso length)
    "neck_frac": (0.0, 1.0, 20),    # head-neck / head-neck-spine-pelvis, along the torso
    "cos_arm": (-1.0, 1.0, 20),     # cos(neck->hand, pelvis->neck)
    "cos_leg": (-1.0, 1.0, 20),     # cos(pelvis->foot, neck->pelvis)
    "torso_chord": (0.0, 1.0, 20),  # head-pelvis distance / head-neck-spine-pelvis length
}
#: Floor of a bin's probability relative to the most likely bin: a posture never seen in
#: the data still costs a bounded amount (-log 1e-3 ~ 6.9), a person may draw it.
_FLOOR = 1e-3
_J = JOINT_INDEX
#: How sloppily the measured bodies are "drawn" (:func:`as_drawn`): the sketch simulator's
#: noise-2 setting (12 % length and 3 deg angle sd per limb at noise 1).
DRAWN_LENGTH_SD = 0.24
DRAWN_ANGLE_SD_DEG = 6.0
#: Limbs in the order a figure is rebuilt from the pelvis outwards (as the simulator does).
_BUILD_ORDER = (2, 1, 0, 3, 4, 5, 6, 7, 8, 9, 10)


def figure_features(j2: np.ndarray) -> dict[str, np.ndarray]:
    """The prior features of 2D figures.

    Parameters
    ----------
    j2 : array, shape (n, 12, 2)
        Joints in any common units, any y direction.

    Returns
    -------
    dict of arrays, shape (2n,) for arm / leg features (both sides), (n,) otherwise
    (``neck_frac``, ``torso_chord``)
    """
    def seg(a: str, b: str) -> np.ndarray:
        return np.linalg.norm(j2[:, _J[b]] - j2[:, _J[a]], axis=-1)

    torso = seg("head", "neck") + seg("neck", "spine") + seg("spine", "pelvis")
    torso = np.maximum(torso, 1e-9)
    up = j2[:, _J["neck"]] - j2[:, _J["pelvis"]]
    up = up / np.maximum(np.linalg.norm(up, axis=-1, keepdims=True), 1e-9)

    def cos_to(v: np.ndarray, ref: np.ndarray) -> np.ndarray:
        return (v * ref).sum(-1) / np.maximum(np.linalg.norm(v, axis=-1), 1e-9)

    out = {"neck_frac": seg("head", "neck") / torso,
           "torso_chord": seg("head", "pelvis") / torso}
    arms, legs, ca, cl = [], [], [], []
    for s in ("r", "l"):
        arms.append((seg("neck", f"{s}_elbow") + seg(f"{s}_elbow", f"{s}_hand")) / torso)
        legs.append((seg("pelvis", f"{s}_knee") + seg(f"{s}_knee", f"{s}_foot")) / torso)
        ca.append(cos_to(j2[:, _J[f"{s}_hand"]] - j2[:, _J["neck"]], up))
        cl.append(cos_to(j2[:, _J[f"{s}_foot"]] - j2[:, _J["pelvis"]], -up))
    out["log_arm"] = np.log(np.maximum(np.concatenate(arms), 1e-6))
    out["log_leg"] = np.log(np.maximum(np.concatenate(legs), 1e-6))
    out["cos_arm"] = np.concatenate(ca)
    out["cos_leg"] = np.concatenate(cl)
    return out


def project(bodies: np.ndarray) -> np.ndarray:
    """Bodies (n, 12, 3), Y up, seen from 16 azimuths at 0, 10 and 25 degrees elevation:
    shape (48 n, 12, 2)."""
    views = []
    for elev in np.radians([0.0, 10.0, 25.0]):
        for az in 2 * np.pi * np.arange(16) / 16:
            d = np.array([np.sin(az) * np.cos(elev), np.sin(elev), np.cos(az) * np.cos(elev)])
            right = np.cross([0.0, 1.0, 0.0], d)
            right /= np.linalg.norm(right)
            up = np.cross(d, right)
            views.append(bodies @ np.stack([right, up], axis=1))
    return np.concatenate(views)


def as_drawn(j2: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """2D figures (n, 12, 2) as a sloppy person draws them: rebuilt from the pelvis with
    every limb's length changed log-normally (sd :data:`DRAWN_LENGTH_SD`) and turned
    (sd :data:`DRAWN_ANGLE_SD_DEG`). The priors score *drawings*, whose proportions vary
    far more than real bodies'."""
    from sketchmo.core.model.body import LIMBS
    out = j2.copy()
    for a, b in (LIMBS[i] for i in _BUILD_ORDER):
        ia, ib = _J[a], _J[b]
        v = j2[:, ib] - j2[:, ia]
        t = np.radians(rng.normal(0.0, DRAWN_ANGLE_SD_DEG, len(v)))
        c, s = np.cos(t), np.sin(t)
        v = np.stack([c * v[:, 0] - s * v[:, 1], s * v[:, 0] + c * v[:, 1]], axis=1)
        out[:, ib] = out[:, ia] + v * np.exp(rng.normal(0.0, DRAWN_LENGTH_SD, len(v)))[:, None]
    return out


def histograms(features: dict[str, np.ndarray]) -> dict[str, dict]:
    """Cost histograms (``-log(p / p_max)``, floored) of the features."""
    table = {}
    for name, (lo, hi, n) in BINS.items():
        x = np.clip(features[name], lo, hi - 1e-9)
        counts, _ = np.histogram(x, bins=n, range=(lo, hi))
        p = (counts + 0.5) / (counts.max() + 0.5)
        cost = -np.log(np.maximum(p, _FLOOR))
        table[name] = {"lo": lo, "hi": hi, "cost": [round(float(c), 3) for c in cost],
                       "median": round(float(np.median(features[name])), 4)}
    return table


def main() -> None:
    from sketchmo.core.library.scan import load_motion

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--shared", default=str(Path(__file__).resolve().parents[2].parent / "shared"))
    ap.add_argument("--every", type=int, default=20, help="use every n-th frame")
    args = ap.parse_args()
    root = Path(args.shared) / "mocap" / "cmu"
    bodies, n_motions = [], 0
    for subject in TUNING_SUBJECTS:
        for amc in sorted((root / subject).glob("*.amc")):
            bodies.append(load_motion(amc).body[::args.every])
            n_motions += 1
    all_bodies = np.concatenate(bodies)
    table = histograms(figure_features(as_drawn(project(all_bodies), np.random.default_rng(0))))
    import sketchmo.core.sketch
    out = Path(sketchmo.core.sketch.__file__).with_name("priors_table.py")
    out.write_text(
        '"""Stick-figure priors measured by tests/tools/measure_priors.py (generated: do not\n'
        'edit; run ``python tests/tools/measure_priors.py`` to remake).\n\n'
        f"Source: CMU subjects {', '.join(TUNING_SUBJECTS)}, {n_motions} motions, every "
        f"{args.every}th frame\n({len(all_bodies)} bodies), 16 azimuths x elevations 0 / 10 / 25 "
        'degrees, drawn with limb lengths / angles off by '
        f'{DRAWN_LENGTH_SD:.0%} / {DRAWN_ANGLE_SD_DEG:g} deg sd.\nEach feature: histogram\nrange [lo, hi), per-bin cost -log(p / p_max).\n"""\n'
        + "PRIORS = {\n" + "".join(f"    {k!r}: {v!r},\n" for k, v in table.items()) + "}\n")
    print(f"{n_motions} motions, {len(all_bodies)} bodies -> {out}")
    for name, h in table.items():
        print(f"  {name}: median {h['median']}")


if __name__ == "__main__":
    main()
