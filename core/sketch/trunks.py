"""Phase 2c of sketch understanding: every trunk the reader tries.

A trunk is a run of pieces read either way, or two runs of two strokes joined end to end
where one's pen end meets the other's (a torso drawn in two strokes), each also with a
head loop or dot at its top where one is close. Each trunk runs from its head end to the
pelvis.

Coordinates: canvas pixels, y down.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from sketchmo.core.sketch.curves import joined_lengths, norms, polyline_length
from sketchmo.core.sketch.pieces import Blob, Piece, Run
from sketchmo.core.sketch.settings import SketchSettings

__all__ = ["Trunk", "head_tops_of", "standard_head", "trunks_of"]

@dataclass
class Trunk:
    """One way of reading pieces as the trunk.

    Attributes
    ----------
    pts : array, shape (n, 2)
        Head -> pelvis (a head blob's top first, if it has one).
    mask : int
        Its pieces (and its blob's), as a bit mask.
    strokes : tuple of int
        The strokes it is drawn with, head side first.
    cost : float
        Of joining two strokes, and of its blob's distance from its top.
    blob : Blob or None
        The head loop or dot at its top.
    split : int
        A trunk of two strokes: how many of ``pts`` the head-side one drew (0: one stroke).
    body : array, shape (k, 2), or None
        What the priors measure limbs against (None: ``pts``). With a head blob: the
        drawn trunk below it with a head of the measured proportion on top, whatever the
        blob's size (a cartoon head half the figure's height must not make every limb
        look short, nor move the neck down the trunk).
    """

    pts: np.ndarray
    mask: int
    strokes: tuple[int, ...]
    cost: float
    blob: Blob | None = None
    split: int = 0
    body: np.ndarray | None = None

    @property
    def measured(self) -> np.ndarray:
        """The polyline limbs are scored against, shape (k, 2)."""
        return self.pts if self.body is None else self.body


def _continues(out_chord: np.ndarray, in_chord: np.ndarray, min_cos: float) -> np.ndarray:
    """Does a second stroke carry on from where the first ends (a torso drawn in two
    strokes), rather than turn back (two legs from the pelvis)? Compares the chords of
    the third of each next to the joint: the cosine of the turn between them is above
    ``min_cos`` (``join_min_cos``).

    Parameters
    ----------
    out_chord, in_chord : arrays, shape (J, 2)
        The first's chord into the joint, the second's chord out of it.
    min_cos : float

    Returns
    -------
    array of bool, shape (J,)
    """
    nu, nv = norms(out_chord), norms(in_chord)
    dot = out_chord[:, 0] * in_chord[:, 0] + out_chord[:, 1] * in_chord[:, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        return (nu > 0) & (nv > 0) & (dot / (nu * nv) > min_cos)


def _joined(runs: Sequence[Run], pieces: Sequence[Piece], tol: float, join_cost: float,
            min_cos: float) -> list[Trunk]:
    """Trunks of two runs of two strokes joined end to end: where one's pen-up meets the
    other's pen-down (or any two pen ends, never at a cut), the second carrying on from
    the first (:func:`_continues`)."""
    n_pieces = {}
    for p in pieces:
        n_pieces[p.stroke] = n_pieces.get(p.stroke, 0) + 1
    # Are a run's first / last points where the pen went down or up?
    pen = [(pieces[r.pieces[0]].order == 0,
            pieces[r.pieces[-1]].order == n_pieces[r.strokes[0]] - 1) for r in runs]
    ends_at = [r for r, pe in zip(runs, pen) if any(pe)]
    if not ends_at:
        return []
    firsts = np.array([r.pts[0] for r in ends_at])
    lasts = np.array([r.pts[-1] for r in ends_at])
    # Every pen end against every other, x and y apart (numpy is slow at broadcasting over
    # a last axis of two): tip 2e is run e's first point, 2e + 1 its last.
    tips = np.stack([firsts, lasts], axis=1).reshape(-1, 2)                  # (2E, 2)
    at_pen = np.array([pe for pe in pen if any(pe)]).reshape(-1)             # (2E,)
    stroke = np.repeat([r.strokes[0] for r in ends_at], 2)
    dx = tips[:, None, 0] - tips[None, :, 0]
    dy = tips[:, None, 1] - tips[None, :, 1]
    meet = ((np.sqrt(dx * dx + dy * dy) < tol) & at_pen[:, None] & at_pen[None, :]
            & (stroke[:, None] != stroke[None, :]))                          # (2E, 2E)
    # ``joins[x, y, i, j]``: run x's tip i (as it ends the first part: 0 = its last point
    # forwards, 1 = its first) meets run y's tip j (0 = its first point forwards, 1 = its
    # last), both pen ends, of two different strokes.
    n = len(ends_at)
    joins = meet.reshape(n, 2, n, 2)[:, ::-1].transpose(0, 2, 1, 3)
    # The chord of the third of each run next to each end: [e, 0] forwards, [e, 1]
    # reversed; "out" into its last point, "in" out of its first.
    third = [max(len(r.pts) // 3, 1) for r in ends_at]
    at_third = np.array([r.pts[k] for r, k in zip(ends_at, third)])
    before_third = np.array([r.pts[-1 - k] for r, k in zip(ends_at, third)])
    out_chord = np.stack([lasts - before_third, firsts - at_third], axis=1)  # (E, 2, 2)
    in_chord = np.stack([at_third - firsts, before_third - lasts], axis=1)
    xs, ys, ias, jbs = np.nonzero(joins)
    ok = _continues(out_chord[xs, ias], in_chord[ys, jbs], min_cos)
    out = []
    for x, y, ia, jb in zip(xs[ok].tolist(), ys[ok].tolist(), ias[ok].tolist(), jbs[ok].tolist()):
        a, b = ends_at[x], ends_at[y]
        pa = a.pts if ia == 0 else a.pts[::-1]
        pb = b.pts if jb == 0 else b.pts[::-1]
        out.append(Trunk(np.concatenate([pa, pb]), a.mask | b.mask, a.strokes + b.strokes,
                         join_cost, split=len(pa)))
    return out


def standard_head(top: np.ndarray, trunk: np.ndarray, neck_fraction: float) -> np.ndarray:
    """The trunk below a drawn head with a head of the measured proportion on top: the
    neck ``neck_fraction`` of the way down from the head, toward ``top`` (the drawn head's
    top).

    Parameters
    ----------
    top : array, shape (2,)
    trunk : array, shape (n, 2)
        Neck -> pelvis.
    neck_fraction : float

    Returns
    -------
    array, shape (n + 1, 2)
    """
    head = _head_points(top[None], trunk[:1], np.array([polyline_length(trunk)]), neck_fraction)
    return np.concatenate([head, trunk])


def _head_points(tops: np.ndarray, necks: np.ndarray, lengths: np.ndarray,
                 neck_fraction: float) -> np.ndarray:
    """The top of a head of the measured proportion on each of several trunks
    (:func:`standard_head`): arrays ``tops``, ``necks`` (H, 2), ``lengths`` (H,) of the
    trunks below the heads; shape (H, 2). A head drawn smaller (its top nearer the trunk)
    keeps its drawn top: its trunk stroke then starts above the shoulders (a neck drawn
    under the head), and a standard head on top would make the body too long."""
    up = tops - necks
    drawn = norms(up)
    up = up / np.maximum(drawn, 1e-9)[:, None]
    head = lengths * neck_fraction / max(1.0 - neck_fraction, 1e-6)
    return necks + np.minimum(head, drawn)[:, None] * up


def head_tops_of(centres: np.ndarray, radii: np.ndarray, trunks: Sequence[np.ndarray]
                 ) -> np.ndarray:
    """The top of each head loop or dot sitting on a trunk's first point: across the head
    from where the trunk meets it (a head drawn to one side tilts the head that way) --
    unless the trunk runs on past the head's centre (the torso line drawn up through the
    head), where it is the head's point the trunk points at.

    Parameters
    ----------
    centres : array, shape (H, 2)
    radii : array, shape (H,)
    trunks : list of H arrays, shape (n_i, 2)
        Each from its head end.

    Returns
    -------
    array, shape (H, 2)
    """
    ends = np.array([t[0] for t in trunks])                                  # (H, 2)
    # The trunk's way out at its top: from a quarter of it down to its end.
    out = ends - np.array([t[min(max(len(t) // 4, 1), len(t) - 1)] for t in trunks])
    out = out / np.maximum(norms(out), 1e-9)[:, None]
    across = centres - ends
    across = across / np.maximum(norms(across), 1e-9)[:, None]
    past = (across * out).sum(axis=1) < 0                                    # (H,)
    return centres + np.where(past[:, None], out, across) * radii[:, None]


def _with_blobs(base: list[Trunk], blobs: Sequence[Blob], tol: float, sd: float,
                neck_fraction: float, head_spread: float = 0.0) -> list[Trunk]:
    """The trunks, and each with a head loop / dot at its top where one is close (costing
    its distance from the top, in ``sd`` trunk lengths, squared); such a trunk is scored
    with a head of the measured proportion (:func:`standard_head`). A trunk with a round
    head loop (varying less than ``head_spread``) at its top is not also tried without
    it: a drawn head is not left out for a figure of CMU proportions."""
    out = list(base)
    if not blobs or not base:
        return out
    tops = np.array([t.pts[0] for t in base])                                # (B, 2)
    centres = np.array([bl.centre for bl in blobs])                          # (K, 2)
    radii = np.array([bl.radius for bl in blobs])
    dists = norms(centres[None] - tops[:, None])                             # (B, K)
    near = (np.abs(dists - radii[None]) < 2 * tol) & (dists > 1e-6)
    pairs = [(ti, k) for ti, k in zip(*np.nonzero(near)) if not base[ti].mask & blobs[k].mask]
    if not pairs:
        return out
    ti, k = np.array(pairs).T
    # Each trunk with its head's top (the blob's far side) and a standard head on top.
    gap = np.abs(dists[ti, k] - radii[k])
    head_tops = head_tops_of(centres[k], radii[k], [base[i].pts for i in ti])
    lengths = joined_lengths([base[i].pts for i in ti])
    heads = _head_points(head_tops, tops[ti], lengths, neck_fraction)
    costs = (gap / np.maximum(lengths, 1e-6) / sd) ** 2
    headed = set()
    for i, kb, top, head, cost in zip(ti.tolist(), k.tolist(), head_tops, heads, costs.tolist()):
        t, bl = base[i], blobs[kb]
        out.append(Trunk(np.concatenate([top[None], t.pts]), t.mask | bl.mask, t.strokes,
                         t.cost + cost, bl, t.split + 1 if t.split else 0,
                         np.concatenate([head[None], t.pts])))
        if bl.mask and bl.spread < head_spread:
            headed.add(i)
    return [t for i, t in enumerate(base) if i not in headed] + out[len(base):]


def _at_corner(run: Run, pieces: Sequence[Piece]) -> bool:
    """Does a run start or end at a sharp corner of its stroke (:attr:`Piece.after_corner`:
    where a merged stroke turns from one limb into the other)?"""
    after = run.pieces[-1] + 1
    return bool(pieces[run.pieces[0]].after_corner
                or (after < len(pieces) and pieces[after].after_corner
                    and pieces[after].stroke == run.strokes[0]))


def trunks_of(runs: Sequence[Run], blobs: Sequence[Blob], pieces: Sequence[Piece], tol: float,
              settings: SketchSettings) -> list[Trunk]:
    """Every trunk the reader tries: each run either way (costing ``corner_trunk_cost``
    from or to a sharp corner of its stroke; none through one), two runs joined end to
    end (costing ``join_cost``), each with or without a head blob at its top.

    Parameters
    ----------
    runs, blobs, pieces : the posture's (:mod:`~sketchmo.core.sketch.pieces`)
    tol : float
        Touch distance, px.
    settings : SketchSettings

    Returns
    -------
    list of Trunk
    """
    # No trunk turns at a sharp corner of its stroke: that is a merged stroke's apex (both
    # arms hanging by the body go down and back up there, two legs part there).
    runs = [r for r in runs if not any(pieces[i].after_corner for i in r.pieces[1:])]
    base = [Trunk(pts, r.mask, r.strokes,
                  settings.corner_trunk_cost if _at_corner(r, pieces) else 0.0)
            for r in runs for pts in (r.pts, r.pts[::-1])]
    base += _joined(runs, pieces, tol, settings.join_cost, settings.join_min_cos)
    return _with_blobs(base, blobs, tol, settings.attach_sd, settings.neck_fraction,
                       settings.head_loop_spread)
