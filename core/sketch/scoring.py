"""Phase 2b of sketch understanding: how plausible a stick figure a reading makes.

A run of pieces read as a limb costs the squared distance (in ``attach_sd`` trunk lengths)
from its start to where it belongs on the trunk, plus the measured priors
(:mod:`sketchmo.core.sketch.priors_table`, costs ``-log p / p_max``) of where it meets the
trunk, which way it points and how long it is; a trunk costs how far it folds back on
itself; a limb lying on the trunk costs ``overlap_cost`` times the fraction of it that does.

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.sketch.curves import distinct_rows, nearest_on_polylines, norms, segment_d2
from sketchmo.core.sketch.priors_table import PRIORS
from sketchmo.core.sketch.settings import SketchSettings

__all__ = ["attach_costs", "fold_cost", "limb_costs", "on_trunk", "prior_cost", "trunk_lengths"]

#: Each prior's histogram of costs, as an array.
_PRIOR_COSTS = {name: np.asarray(h["cost"], dtype=np.float64) for name, h in PRIORS.items()}


def prior_cost(name: str, x: np.ndarray, cap: float) -> np.ndarray:
    """Measured cost (-log p / p_max) of feature ``name`` at values ``x``, capped.

    Parameters
    ----------
    name : str
        A feature of :data:`~sketchmo.core.sketch.priors_table.PRIORS`.
    x : array, any shape
    cap : float
        Costs above it are ``cap``: a person may draw a figure the data never showed.

    Returns
    -------
    array, shape of ``x``
        The cost of the histogram bin ``floor((x - lo) / (hi - lo) * bins)`` (clamped to
        the first and last bin).
    """
    h, costs = PRIORS[name], _PRIOR_COSTS[name]
    x = np.asarray(x, dtype=np.float64)
    bins = len(costs)
    idx = ((x - h["lo"]) / (h["hi"] - h["lo"]) * bins).astype(np.intp)
    # take's "clip" clamps the bin to the first and last (cheaper than np.clip and index).
    return np.minimum(costs.take(idx, mode="clip"), cap)


def trunk_lengths(trunks: np.ndarray) -> np.ndarray:
    """Arc length of each trunk polyline: ``trunks`` (T, M, 2) -> (T,). The scoring
    functions take it from a caller that has it (their unit of distance and length)."""
    return norms(trunks[:, 1:] - trunks[:, :-1]).sum(axis=1)


def _nearest_on_trunks(ends: np.ndarray, trunks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distance from each run end to each trunk, and the arc length along the trunk of
    the nearest point (:func:`~sketchmo.core.sketch.curves.nearest_on_polylines`).

    Runs of consecutive pieces share their ends (where the pieces were cut), so each
    distinct point is measured once.

    Parameters
    ----------
    ends : array, shape (R, 2, 2)
    trunks : array, shape (T, M, 2)

    Returns
    -------
    distances, arc lengths : arrays, shape (T, R, 2)
    """
    points, which = distinct_rows(ends.reshape(-1, 2))
    d, s = nearest_on_polylines(points, trunks)                      # (T, distinct points)
    shape = (len(trunks),) + ends.shape[:2]
    return d[:, which].reshape(shape), s[:, which].reshape(shape)


def attach_costs(trunks: np.ndarray, ends: np.ndarray, settings: SketchSettings,
                 length: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The part of :func:`limb_costs` that says where a run joins the trunk: as an arm,
    the squared distance of its root from the trunk (in ``attach_sd`` trunk lengths) and
    the prior of where along the trunk it is; as a leg, that of its root from the pelvis.

    Parameters
    ----------
    trunks : array, shape (T, M, 2)
    ends : array, shape (R, 2, 2)
    settings : SketchSettings
    length : array, shape (T,), optional
        :func:`trunk_lengths` of ``trunks``, when the caller has it.

    Returns
    -------
    arm, leg : arrays, shape (T, R, 2)
    """
    length = trunk_lengths(trunks) if length is None else length
    L = np.maximum(length, 1e-6)[:, None, None]
    sd = settings.attach_sd
    d_trunk, s_trunk = _nearest_on_trunks(ends, trunks)
    neck_frac = s_trunk / L
    # x and y apart: numpy is slow at broadcasting over a last axis of two.
    pelvis = trunks[:, -1]                                           # (T, 2)
    dx = ends[None, :, :, 0] - pelvis[:, None, None, 0]              # (T, R, 2)
    dy = ends[None, :, :, 1] - pelvis[:, None, None, 1]
    d_pelvis = np.sqrt(dx * dx + dy * dy)
    return ((d_trunk / L / sd) ** 2 + prior_cost("neck_frac", neck_frac, settings.prior_cost_cap),
            (d_pelvis / L / sd) ** 2)


def limb_costs(trunks: np.ndarray, ends: np.ndarray, lengths: np.ndarray,
               settings: SketchSettings,
               attach: tuple[np.ndarray, np.ndarray] | None = None,
               length: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Cost of each run as an arm and as a leg, rooted at either end, for several trunks:
    where it joins the trunk (:func:`attach_costs`), which way it points and how long it
    is.

    Parameters
    ----------
    trunks : array, shape (T, M, 2)
        Trunk polylines, head -> pelvis, evenly resampled (M points each).
    ends : array, shape (R, 2, 2)
        Each run's first and last point.
    lengths : array, shape (R,)
    settings : SketchSettings
    attach : (arm, leg) arrays, shape (T, R, 2), optional
        :func:`attach_costs` of these trunks and ends, when the caller has them already.
    length : array, shape (T,), optional
        :func:`trunk_lengths` of ``trunks``, when the caller has it.

    Returns
    -------
    arm, leg : arrays, shape (T, R, 2)
        ``[t, r, k]``: run r as a limb of trunk t with its end k at the trunk. Without
        the overlap cost (:func:`on_trunk`).
    """
    length = trunk_lengths(trunks) if length is None else length
    arm_at, leg_at = attach_costs(trunks, ends, settings, length) if attach is None else attach
    # The trunk's length is the unit of every distance and length.
    L = np.maximum(length, 1e-6)[:, None, None]
    up = trunks[:, 0] - trunks[:, -1]
    up = up / np.maximum(norms(up), 1e-9)[:, None]                   # (T, 2)
    cap = settings.prior_cost_cap
    # People draw limbs longer and shorter than bodies are: a limb's length tells less
    # than where it joins the trunk.
    length_cap = min(cap, settings.length_prior_cap)
    v = ends[:, ::-1] - ends                                         # root -> far end
    cos_up = (v[None, ..., 0] * up[:, None, None, 0]
              + v[None, ..., 1] * up[:, None, None, 1]) / np.maximum(norms(v), 1e-9)[None]
    # Per end of each run, shape (R, 2), like the other terms: numpy adds arrays of one
    # shape far faster than it broadcasts over a last axis of two.
    log_len = np.log(np.maximum(np.repeat(lengths[:, None], 2, axis=1)[None] / L, 1e-6))
    reverse = np.repeat([[0.0, settings.reverse_limb_cost]], len(lengths), axis=0)
    arm = (arm_at + prior_cost("cos_arm", cos_up, cap) + prior_cost("log_arm", log_len, length_cap)
           + reverse)
    leg = (leg_at + prior_cost("cos_leg", -cos_up, cap) + prior_cost("log_leg", log_len, length_cap)
           + reverse)
    return arm, leg


def on_trunk(qs: np.ndarray, trunks: np.ndarray, tol: float,
             wanted: np.ndarray | None = None) -> np.ndarray:
    """Which points lie within ``tol`` of which trunk polyline (of the ``wanted`` pairs).

    Only the (trunk, point) pairs whose point is inside the trunk's box grown by ``tol``
    are measured (about half of them in a cluttered drawing): a point outside is
    farther than ``tol`` from every segment. The margin on the box is far above the
    rounding of the distances, so the answer is the full test's.

    Parameters
    ----------
    qs : array, shape (Q, 2)
    trunks : array, shape (T, M, 2), M >= 2
    tol : float
    wanted : array of bool, shape (T, Q), optional
        The (trunk, point) pairs to measure (None: all); the others are False.

    Returns
    -------
    array of bool, shape (T, Q)
    """
    margin = tol * (1.0 + 1e-9) + 1e-9
    lo, hi = trunks.min(axis=1) - margin, trunks.max(axis=1) + margin         # (T, 2)
    qx, qy = qs[None, :, 0], qs[None, :, 1]
    inside = ((qx >= lo[:, None, 0]) & (qx <= hi[:, None, 0])
              & (qy >= lo[:, None, 1]) & (qy <= hi[:, None, 1]))               # (T, Q)
    ti, qi = np.nonzero(inside if wanted is None else inside & wanted)
    out = np.zeros((len(trunks), len(qs)), dtype=bool)
    if len(ti):
        near = trunks[ti]                                                    # (P, M, 2)
        ax, ay = near[:, :-1, 0], near[:, :-1, 1]
        d2 = segment_d2(qs[qi, 0, None], qs[qi, 1, None], ax, ay,
                        near[:, 1:, 0] - ax, near[:, 1:, 1] - ay)[0].min(axis=1)
        out[ti, qi] = np.sqrt(d2) < tol
    return out


def fold_cost(trunks: np.ndarray, cap: float, length: np.ndarray | None = None) -> np.ndarray:
    """Measured cost (prior ``torso_chord``) of how far each trunk folds back on itself:
    a body's head-to-pelvis distance is nearly its torso's length; a stroke that goes
    down and back up (both arms in one stroke hanging by the sides) is no trunk.

    Parameters
    ----------
    trunks : array, shape (T, M, 2)
        Evenly resampled (coarsely: a wobble or tremor does not make a trunk shorter).
    cap : float
    length : array, shape (T,), optional
        :func:`trunk_lengths` of ``trunks``, when the caller has it.

    Returns
    -------
    array, shape (T,)
    """
    length = np.maximum(trunk_lengths(trunks) if length is None else length, 1e-9)
    return prior_cost("torso_chord", norms(trunks[:, 0] - trunks[:, -1]) / length, cap)
