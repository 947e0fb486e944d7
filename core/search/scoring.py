"""Eq. 5, the one scorer: how well a sketched posture matches a projected library posture.

Eq. 5 is the mean cosine between corresponding limb directions. Here it is weighted:

    Sim = Σ_l w_l a_l cos_l / Σ_l w_l a_l

with ``w_l`` the sketch's limb weights (1 drawn, 0 missing: a partial sketch is matched on
the limbs it has) and ``a_l`` the library limb's visibility (projected over 3D length:
foreshortened limbs say less about the pose) or 1 when foreshortening is not weighed.
Every caller — the posture index's back ends, the paper's tree, the in-motion search —
scores through this module.

Two forms of library posture are scored:

- projected features (:func:`score_projected`): unit 2D directions ``d`` (N, 11, 2) and
  visibility ``a`` (N, 11), for the index's key postures in every view;
- 3D unit limb vectors (:func:`score_limb_units_by_view`), for every sampled frame of a motion:
  since ``d_l a_l = u_l · B_v`` (the projection of the 3D unit vector onto view v), the
  weighted numerator is *linear* in ``u`` and one matrix product scores every view at
  once; the all-limbs denominator ``Σ_l a_l`` is stored per frame and view.
"""
from __future__ import annotations

import numpy as np

from sketchmo.core.model.body import N_LIMBS, limb_vectors

#: Denominators below this are treated as this (a posture with no visible limb).
_EPS = 1e-6


def sketch_arrays(directions: np.ndarray, weights: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Sketches as the scorer takes them.

    Parameters
    ----------
    directions : array, shape (S, 11, 2) or (11, 2)
        Unit limb directions of each sketch, y up.
    weights : array, shape (S, 11) or (11,), optional
        Limb weights (default all 1).

    Returns
    -------
    weighted : array, shape (22, S), float32
        ``w_l · q_l`` per sketch, flattened limb-major.
    weights : array, shape (11, S), float32
    """
    q = np.asarray(directions, dtype=np.float64).reshape(-1, N_LIMBS, 2)
    w = (np.ones(q.shape[:2]) if weights is None
         else np.asarray(weights, dtype=np.float64).reshape(-1, N_LIMBS))
    weighted = (q * w[..., None]).reshape(len(q), -1).T
    return weighted.astype(np.float32), w.T.astype(np.float32)


def score_projected(directions: np.ndarray, sketch_dirs: np.ndarray,
                    sketch_weights: np.ndarray | None = None,
                    visibility: np.ndarray | None = None,
                    weighted_directions: np.ndarray | None = None) -> np.ndarray:
    """Eq. 5 of sketches against projected postures.

    Parameters
    ----------
    directions : array, shape (N, 22) or (N, 11, 2)
        Unit limb directions of the library postures.
    sketch_dirs : array, shape (S, 11, 2) or (11, 2)
    sketch_weights : array, shape (S, 11) or (11,), optional
    visibility : array, shape (N, 11), optional
        Weigh each library limb by it (foreshortening); None = all 1.
    weighted_directions : array, shape (N, 22), optional
        ``directions × visibility``, when the caller keeps it (saves the product).

    Returns
    -------
    array, shape (N, S), float32 (float64 for float64 input)
    """
    flat = np.asarray(directions).reshape(len(directions), 2 * N_LIMBS)
    qw, w = sketch_arrays(sketch_dirs, sketch_weights)
    if visibility is None:
        return (flat @ qw) / np.maximum(w.sum(axis=0), _EPS)
    vis = np.asarray(visibility).reshape(len(flat), N_LIMBS)
    if weighted_directions is None:
        weighted_directions = (flat.reshape(-1, N_LIMBS, 2) * vis[..., None]).reshape(len(flat), -1)
    return (weighted_directions @ qw) / np.maximum(vis @ w, _EPS)


def limb_units(bodies: np.ndarray) -> np.ndarray:
    """3D unit vectors of the 11 limbs; (0, 0, 0) for a limb of zero length.

    Parameters
    ----------
    bodies : array, shape (N, 12, 3)

    Returns
    -------
    array, shape (N, 11, 3), float32
    """
    vec = limb_vectors(np.asarray(bodies, dtype=np.float64))
    length = np.linalg.norm(vec, axis=-1, keepdims=True)
    return np.where(length > 1e-9, vec / np.maximum(length, 1e-9), 0.0).astype(np.float32)


def unit_visibility(units: np.ndarray, bases: np.ndarray) -> np.ndarray:
    """Visibility (projected length of a unit limb) in every view.

    Parameters
    ----------
    units : array, shape (N, 11, 3)
    bases : array, shape (V, 3, 2)
        View projection matrices (:func:`sketchmo.core.search.features.view_bases`).

    Returns
    -------
    array, shape (N, V, 11), float32
    """
    proj = np.einsum("nlc,vcd->nvld", units, bases.astype(np.float32))
    return np.sqrt((proj * proj).sum(axis=-1))


def score_limb_units_by_view(units: np.ndarray, bases: np.ndarray, sketch_dirs: np.ndarray,
                             sketch_weights: np.ndarray | None = None,
                             use_visibility: bool = True,
                             full_denominator: np.ndarray | None = None) -> np.ndarray:
    """Eq. 5 of sketches against 3D postures seen from every view, laid out view by view:
    each view's (S, N) block contiguous, so a best-over-views is V elementwise maxima
    rather than a reduction along a short axis.

    Parameters
    ----------
    units : array, shape (N, 11, 3)
        3D unit limb vectors (:func:`limb_units`).
    bases : array, shape (V, 3, 2)
    sketch_dirs : array, shape (S, 11, 2) or (11, 2)
    sketch_weights : array, shape (S, 11) or (11,), optional
    use_visibility : bool
        Weigh library limbs by their foreshortening (the linear fast path); else plain
        weighted mean cosine (directions normalised per view, slower).
    full_denominator : array, shape (N, V), optional
        ``Σ_l a_l`` per posture and view, used for sketches with every limb drawn.

    Returns
    -------
    array, shape (V, S, N), float32
    """
    qw, w = sketch_arrays(sketch_dirs, sketch_weights)
    n_sk, n_views, n = qw.shape[1], len(bases), len(units)
    b = bases.astype(np.float32)
    if not use_visibility:
        proj = np.einsum("nlc,vcd->nvld", units, b)
        length = np.sqrt((proj * proj).sum(axis=-1, keepdims=True))
        dirs = np.where(length > 1e-9, proj / np.maximum(length, 1e-9), 0.0)
        sc = dirs.reshape(n * n_views, -1) @ qw / np.maximum(w.sum(axis=0), _EPS)
        return sc.reshape(n, n_views, n_sk).transpose(1, 2, 0)
    # M[v, s, l, c] = Σ_d B_v[c, d] · (w q)_s[l, d]: numerator = M (V·S, 33) @ uᵀ (33, N).
    m = np.einsum("vcd,lds->vslc", b, qw.reshape(N_LIMBS, 2, n_sk))
    num = (m.reshape(n_views * n_sk, 3 * N_LIMBS) @ units.reshape(n, -1).T)
    num = num.reshape(n_views, n_sk, n)
    full = np.all(w == 1.0, axis=0)
    if full.all() and full_denominator is not None:  # one (V, N) denominator for all
        den_v = np.maximum(np.asarray(full_denominator, dtype=np.float32).T, _EPS)
        num /= den_v[:, None, :]
        return num
    den = np.empty_like(num)
    if full.any():
        if full_denominator is None:
            full_denominator = unit_visibility(units, bases).sum(axis=-1)
        den[:, full] = np.asarray(full_denominator, dtype=np.float32).T[:, None, :]
    if not full.all():
        den[:, ~full] = (unit_visibility(units, bases) @ w[:, ~full]).transpose(1, 2, 0)
    np.maximum(den, _EPS, out=den)
    num /= den
    return num
