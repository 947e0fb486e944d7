"""A sketch simulator: real 3D postures drawn as stick figures, the way a person would.

Used by the labelling tests and benchmark, the retrieval benchmark and the GUI tests: it
turns a 3D posture and a view azimuth into stroke-log events (:mod:`.strokelog`), five
strokes in the order of the drawing rules, fitted to the canvas.

What a person gets wrong, each scaled by ``noise`` (0 = a clean, exact drawing; 1 = a
typical quick sketch; 2 = sloppy):

- proportions: every limb drawn longer or shorter (log-normal, 12 % sd at noise 1) and
  turned a little (3° sd) -- this is the figure the person *meant* (``joints_px``);
- arms started a little off the torso (along the upper arm, and beside / along the
  torso), legs a little off the pelvis;
- corners rounded (a curve cut across the elbow / knee);
- the ends overshot or undershot along the limb;
- a slow wobble across the stroke, a little tremor and digitiser noise;
- pen dynamics: a minimum-jerk speed profile per straight part (slow at corners and
  ends), sampled at 100-200 Hz with timing jitter, pressure ramping up and down.

What strokes are drawn can change (``way=``, :mod:`.drawing_ways`), and how the pen moves
beyond this sloppiness (``style=``, :mod:`.drawing_styles`: rounded corners, a cartoon's
big head, heavy tremor, a slow frame loop).

Projection convention as :mod:`sketchmo.core.search.features`: the camera looks from
``D = (sin a, 0, cos a)``; the 2D frame is ``right = up × D``, ``up = +Y``, no mirroring.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from sketchmo.core.model.body import JOINT_INDEX, LIMBS, N_JOINTS, STROKES, figure_height
from sketchmo.core.io.strokelog import write_stroke_log
from sketchmo.core.model.examples import example_postures  # noqa: F401  (re-exported for tests)
from sketchmo.core.search.features import azimuth_basis, project_azimuth  # noqa: F401
from sketchmo.core.sketch.curves import arc_length, points_at, resample

_J = JOINT_INDEX
#: Limbs in the order the intended figure is rebuilt from the pelvis outwards.
_BUILD_ORDER = (2, 1, 0, 3, 4, 5, 6, 7, 8, 9, 10)


@dataclass
class SimulatedPosture:
    """One simulated drawing and what it should be read as.

    Attributes
    ----------
    events : list of dict
        Stroke-log pen events (``down`` / ``move`` / ``up``), five strokes.
    joints_px : array, shape (12, 2)
        The figure the simulated person meant to draw (after their changes of
        proportion and angle), canvas pixels, y down: the labeller's target.
    true_px : array, shape (12, 2)
        The exact projection of the 3D posture under the same canvas fit.
    t_end : float
        Time of the last event.
    kinds : list of str
        What each stroke draws, in drawing order (:attr:`DrawnStroke.kind`).
    """

    events: list[dict]
    joints_px: np.ndarray
    true_px: np.ndarray
    t_end: float
    kinds: list[str] = field(default_factory=list)


def _rot(v: np.ndarray, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v)
    return v / n if n > 1e-12 else np.zeros(2)


def _intended_figure(j2: np.ndarray, rng: np.random.Generator, noise: float,
                     angle_sd_deg: float) -> np.ndarray:
    """Rebuild the figure limb by limb from the pelvis with changed lengths and angles."""
    out = np.empty_like(j2)
    out[_J["pelvis"]] = j2[_J["pelvis"]]
    for li in _BUILD_ORDER:
        a, b = (_J[n] for n in LIMBS[li])
        v = j2[b] - j2[a]
        if noise > 0:
            turn = rng.normal(0.0, angle_sd_deg * noise)
            v = _rot(v, turn) * np.exp(rng.normal(0.0, 0.12 * noise))
        out[b] = out[a] + v
    return out


def _fit_canvas(fig: np.ndarray, canvas: tuple[float, float], rng: np.random.Generator
                ) -> tuple[float, np.ndarray, tuple[np.ndarray, np.ndarray]]:
    """Scale, offset and bounding box putting a y-up figure in the canvas (y down), at
    55-80 % of the canvas, placed at random: ``px = off + s (x - lo_x, hi_y - y)``."""
    w, h = canvas
    lo, hi = fig.min(axis=0), fig.max(axis=0)
    size = np.maximum(hi - lo, 1e-6)
    fill = rng.uniform(0.55, 0.8)
    s = fill * min(w / size[0], h / size[1])
    free = np.array([w, h]) - s * size
    off = free * rng.uniform(0.3, 0.7, size=2)
    return s, off, (lo, hi)


def _to_px(fig: np.ndarray, s: float, off: np.ndarray, box: tuple) -> np.ndarray:
    lo, hi = box
    return np.stack([off[0] + s * (fig[:, 0] - lo[0]), off[1] + s * (hi[1] - fig[:, 1])], axis=1)


def _round_corners(path: np.ndarray, rho: np.ndarray, n_arc: int = 12
                   ) -> tuple[np.ndarray, list[int]]:
    """Replace interior vertices by quadratic Bézier arcs cutting ``rho`` × the shorter
    neighbouring segment; returns the dense polyline and the index of each corner's apex."""
    pts = [path[0]]
    apex = []
    for i in range(1, len(path) - 1):
        a, b, c = path[i - 1], path[i], path[i + 1]
        r = rho[i - 1] * min(np.linalg.norm(b - a), np.linalg.norm(c - b))
        if r < 1e-6:
            apex.append(len(pts))
            pts.append(b)
            continue
        p0, p2 = b + _unit(a - b) * r, b + _unit(c - b) * r
        tt = np.linspace(0.0, 1.0, n_arc)[:, None]
        arc = (1 - tt) ** 2 * p0 + 2 * (1 - tt) * tt * b + tt ** 2 * p2
        apex.append(len(pts) + n_arc // 2)
        pts.extend(arc)
    pts.append(path[-1])
    return np.asarray(pts), apex


def _densify(pts: np.ndarray, step: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    dense = resample(pts, step)
    return dense, arc_length(dense)


def _draw_stroke(stroke: "DrawnStroke", rng: np.random.Generator, noise: float, fig_h: float,
                 t0: float, rate: float, speed: float, snap: bool = False
                 ) -> tuple[list[dict], float]:
    """Pen events drawing ``stroke`` (its polyline in canvas px and how it is drawn, see
    :class:`DrawnStroke`) starting at time ``t0``."""
    path, tremor, pressure, sparse = stroke.path, stroke.tremor, stroke.pressure, stroke.sparse
    corners = len(path) - 2
    rho = np.clip(np.abs(rng.normal(0.15, 0.08, size=corners)) * noise, 0.0, 0.45) \
        if noise > 0 and not stroke.pre_rounded else np.zeros(corners)
    rounded, apex = _round_corners(path, rho)
    if stroke.pauses is not None:  # the pen slows down at these vertices only
        apex = [apex[i - 1] for i in stroke.pauses if 0 < i < len(path) - 1]
    dense, s = _densify(rounded)
    total = s[-1]
    if noise > 0 and total > 0:
        # Wobble: a few slow sinusoids across the stroke plus fine tremor, along the normal.
        tang = np.gradient(dense, axis=0)
        tang /= np.maximum(np.linalg.norm(tang, axis=1, keepdims=True), 1e-12)
        normal = np.stack([-tang[:, 1], tang[:, 0]], axis=1)
        off = np.zeros(len(s))
        waves = [(total * rng.uniform(0.3, 1.2), 0.004 * fig_h) for _ in range(3)] + \
            [(rng.uniform(8.0, 25.0), 0.5) for _ in range(2)]   # (wavelength, sd) in px
        for wl, sd in waves:
            phase = rng.uniform(0, 2 * np.pi)
            off += rng.normal(0.0, sd * noise) * np.sin(2 * np.pi * s / wl + phase)
        dense = dense + normal * off[:, None]
    # Minimum-jerk timing per straight part: the pen slows down at corners and ends.
    apex_s = []
    if len(apex):
        seg_r = np.linalg.norm(np.diff(rounded, axis=0), axis=1)
        sr = np.concatenate([[0.0], np.cumsum(seg_r)])
        apex_s = [sr[a] for a in apex]
    knots = np.array([0.0, *apex_s, total])
    seg_len = np.diff(knots)
    seg_T = (0.06 + seg_len / speed) * stroke.pace
    tau = np.linspace(0.0, 1.0, 64)
    mj = 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5
    times, arcs = [0.0], [0.0]
    t_acc = 0.0
    for k0, L, T in zip(knots[:-1], seg_len, seg_T):
        times.extend(t_acc + T * tau[1:])
        arcs.extend(k0 + L * mj[1:])
        t_acc += T
    times, arcs = np.asarray(times), np.asarray(arcs)
    dt = 1.0 / rate
    n = max(int(t_acc / dt), 1)
    ts = np.arange(n + 1) * dt
    if noise > 0:
        ts[1:-1] += rng.uniform(-0.1, 0.1, size=n - 1) * dt
    ts[-1] = t_acc
    ts = np.sort(ts)
    if stroke.frame_hz is not None:
        # A frame loop polls the moving pen at its ticks (random phase); the pen-down and
        # the lift are input events, reported where they happened.
        period = 1.0 / stroke.frame_hz
        ticks = rng.uniform(0.0, period) + period * np.arange(int(t_acc / period) + 1)
        ts = np.concatenate([[0.0], ticks[(ticks > 0.0) & (ticks < t_acc)], [t_acc]])
    if sparse:  # a flick: the pen reports only at the polyline's corners
        ts = np.linspace(0.0, t_acc, len(path))
        sa = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        sa = sa * (total / max(sa[-1], 1e-9))
    else:
        sa = np.interp(ts, times, arcs)
    xy = points_at(dense, s, sa)
    if tremor is not None:  # physiological tremor: a wobble across the stroke in time
        tang = np.gradient(xy, axis=0) if len(xy) > 1 else np.zeros_like(xy)
        tang /= np.maximum(np.linalg.norm(tang, axis=1, keepdims=True), 1e-12)
        amp, hz = tremor
        xy = xy + np.stack([-tang[:, 1], tang[:, 0]], axis=1) * (
            amp * np.sin(2 * np.pi * hz * ts + rng.uniform(0, 2 * np.pi)))[:, None]
    if stroke.tremor_xy is not None:  # tremor of the hand: both axes, in time
        amp, hz = stroke.tremor_xy
        phase = rng.uniform(0, 2 * np.pi, size=2)
        xy = xy + amp * np.sin(2 * np.pi * hz * ts[:, None] + phase)
    if noise > 0:  # digitiser noise, sample by sample
        xy += rng.normal(0.0, 0.3 * noise, size=xy.shape)
    if snap:  # a mouse reports whole pixels
        xy = np.round(xy)
    # Pressure: ramps in and out over a few tens of milliseconds.
    pmax = rng.uniform(0.5, 0.9) if pressure is None else pressure
    tin, tout = rng.uniform(0.02, 0.06), rng.uniform(0.02, 0.05)
    ramp = np.clip(np.minimum(ts / tin, (t_acc - ts) / tout), 0.0, 1.0)
    p = np.clip(pmax * (0.15 + 0.85 * ramp * ramp * (3 - 2 * ramp)) +
                rng.normal(0.0, 0.01, size=len(ts)), 0.02, 1.0)
    events = []
    for i, ((x, y), t, pi) in enumerate(zip(xy, ts, p)):
        kind = "down" if i == 0 else ("up" if i == len(ts) - 1 else "move")
        events.append({"type": kind, "t": round(float(t0 + t), 4), "x": round(float(x), 2),
                       "y": round(float(y), 2), "p": round(float(pi), 3)})
    return events, t0 + t_acc


@dataclass
class DrawnStroke:
    """One stroke to draw: its polyline (canvas px) and how it is drawn.

    ``tremor``: (amplitude px, frequency Hz) of a wobble across the stroke; ``pressure``:
    peak pressure (None = a pen's usual 0.5-0.9); ``sparse``: only the polyline's vertices
    are sampled (a fast mouse flick gives 2-3 samples).

    For the drawing styles (:mod:`.drawing_styles`): ``kind`` names what the stroke draws
    ("torso", "right arm", ..., "head circle", "scenery"; ways and styles keep it);
    ``pre_rounded``: the path is already the curve the pen draws (no corner rounding);
    ``pauses``: the vertices where the pen slows down (None = every interior vertex);
    ``pace``: stroke duration factor (2.5 = drawn 2.5x slower); ``tremor_xy``: (amplitude
    px per axis, frequency Hz) of a hand tremor in both axes; ``frame_hz``: the pen is
    polled at this rate (a frame loop) instead of the digitiser's 100-200 Hz.
    """

    path: np.ndarray
    tremor: tuple[float, float] | None = None
    pressure: float | None = None
    sparse: bool = False
    kind: str = ""
    pre_rounded: bool = False
    pauses: Sequence[int] | None = None
    pace: float = 1.0
    tremor_xy: tuple[float, float] | None = None
    frame_hz: float | None = None


def rule_paths(g, rng: np.random.Generator, noise: float, fig_h: float) -> list[np.ndarray]:
    """The five strokes of the drawing rule as polylines (canvas px): torso head -> pelvis,
    right arm, left arm, right leg, left leg, from the trunk outwards. ``g(name)`` gives the
    intended figure's joint."""

    def overshoot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        # Move end b along a→b by a random over/undershoot (never past the middle).
        if noise == 0:
            return b
        d = np.linalg.norm(b - a)
        delta = max(rng.normal(0.0, 0.025 * fig_h * noise), -0.3 * d)
        return b + _unit(b - a) * delta

    torso_dir = _unit(g("spine") - g("neck"))
    paths = []
    head = overshoot(g("neck"), g("head"))
    pelvis = overshoot(g("spine"), g("pelvis"))
    paths.append(np.array([head, g("neck"), g("spine"), pelvis]))
    for side in ("r", "l"):
        neck, elbow = g("neck"), g(f"{side}_elbow")
        start = neck.copy()
        if noise > 0:
            alpha = min(abs(rng.normal(0.0, 0.06 * noise)), 0.3)
            along = torso_dir * rng.normal(0.0, 0.015 * fig_h * noise)
            beside = np.array([torso_dir[1], -torso_dir[0]]) * rng.normal(0.0, 0.01 * fig_h * noise)
            start = neck + alpha * (elbow - neck) + along + beside
        paths.append(np.array([start, elbow, overshoot(elbow, g(f"{side}_hand"))]))
    for side in ("r", "l"):
        start = g("pelvis") + (rng.normal(0.0, 0.012 * fig_h * noise, size=2) if noise > 0 else 0.0)
        knee = g(f"{side}_knee")
        paths.append(np.array([start, knee, overshoot(knee, g(f"{side}_foot"))]))

    return paths


def simulate_posture(joints3d: np.ndarray, azimuth: float, rng: np.random.Generator, *,
                     noise: float = 1.0, canvas: tuple[float, float] = (600, 600),
                     t0: float = 0.0, angle_sd_deg: float = 3.0, reverse_torso: float = 0.0,
                     reverse_limbs: float = 0.0, mouse: bool = False,
                     way: Callable | None = None, style: Any = None) -> SimulatedPosture:
    """Draw one 3D posture as a person would.

    Parameters
    ----------
    joints3d : array, shape (12, 3)
        Metres, Y up, :data:`~sketchmo.core.model.body.JOINTS` order.
    azimuth : float
        View azimuth in radians (camera at ``(sin a, 0, cos a)``).
    rng : numpy.random.Generator
    noise : float
        Sloppiness, 0 = exact (see the module docstring).
    canvas : (w, h)
        Canvas size in pixels.
    t0 : float
        Time of the first sample, seconds.
    angle_sd_deg : float
        Limb-angle error of the intended figure at noise 1.
    reverse_torso, reverse_limbs : float
        Probabilities of drawing the torso pelvis → head, and a limb from its far end
        (both break the habit, not the rules the labeller relies on).
    mouse : bool
        Whole-pixel positions and pressure 1.0, as a mouse reports them (default: a pen
        tablet, sub-pixel positions and pressure ramps).
    way : callable, optional
        ``way(strokes, g, rng, fig_h) -> strokes``: re-draws the rule's five
        :class:`DrawnStroke` the way a person does (see :mod:`.drawing_ways`); ``g(name)``
        gives a joint of the intended figure.
    style : DrawingStyle, optional
        How the pen moves (:mod:`.drawing_styles`): it may change the intended figure
        (``style.figure(fig, rng)``, y up, before the canvas fit), re-draw the strokes
        after the way (``style.strokes(strokes, g, rng, fig_h)``) and pick a mouse
        (``style.mouse(rng)``). None = the plain simulator at ``noise``.

    Returns
    -------
    SimulatedPosture
    """
    joints3d = np.asarray(joints3d, dtype=np.float64)
    if joints3d.shape != (N_JOINTS, 3) or not np.isfinite(joints3d).all():
        raise ValueError(f"joints3d must be a finite (12, 3) array, not {joints3d.shape}")
    noise = max(float(noise), 0.0)
    true2 = project_azimuth(joints3d, azimuth)
    fig2 = _intended_figure(true2, rng, noise, angle_sd_deg)
    if style is not None:
        fig2 = style.figure(fig2, rng)
        mouse = mouse or style.mouse(rng)
    s, off, box = _fit_canvas(fig2, canvas, rng)
    fig = _to_px(fig2, s, off, box)
    true = _to_px(true2, s, off, box)
    fig_h = float(figure_height(fig))
    rate = rng.uniform(100.0, 200.0)
    speed = rng.uniform(500.0, 1200.0)  # px/s peak-ish drawing speed
    g = lambda name: fig[_J[name]]  # noqa: E731
    paths = rule_paths(g, rng, noise, fig_h)
    strokes = [DrawnStroke(p, kind=kind) for p, kind in zip(paths, STROKES)]
    for i, st in enumerate(strokes):
        if rng.random() < (reverse_torso if i == 0 else reverse_limbs):
            st.path = st.path[::-1]
    if way is not None:
        strokes = way(strokes, g, rng, fig_h)
    if style is not None:
        strokes = style.strokes(strokes, g, rng, fig_h)
    w, h = canvas
    events: list[dict] = []
    t = float(t0)
    for st in strokes:
        evs, t_end = _draw_stroke(st, rng, noise, fig_h, t, rate, speed, snap=mouse)
        for ev in evs:  # the canvas clips the pen
            ev["x"] = min(max(ev["x"], 0.0), float(w))
            ev["y"] = min(max(ev["y"], 0.0), float(h))
            if mouse:
                ev["p"] = 1.0
        events.extend(evs)
        t = t_end + rng.uniform(0.15, 0.5)
    return SimulatedPosture(events, fig, true, events[-1]["t"], [st.kind for st in strokes])


def simulate_posture_events(joints3d: np.ndarray, azimuth: float, rng: np.random.Generator,
                            **kwargs) -> list[dict]:
    """Pen events of one simulated posture (see :func:`simulate_posture` for the
    parameters); no ``next_posture``."""
    return simulate_posture(joints3d, azimuth, rng, **kwargs).events


def simulate_session(postures3d: Sequence[np.ndarray] | np.ndarray,
                     azimuths: Sequence[float] | float,
                     rng: np.random.Generator, *, t0: float = 0.0, **kwargs
                     ) -> tuple[list[dict], list[SimulatedPosture]]:
    """Several postures drawn one after the other, each ended by ``next_posture``.

    Parameters
    ----------
    postures3d : array, shape (k, 12, 3)
    azimuths : float or sequence of k floats
        One view for all, or one per posture (radians).
    rng : numpy.random.Generator
    t0 : float
    **kwargs
        Passed to :func:`simulate_posture` (``noise``, ``canvas``, ...).

    Returns
    -------
    events : list of dict
        Without the session header.
    postures : list of SimulatedPosture
        Their targets.
    """
    postures3d = np.asarray(postures3d, dtype=np.float64).reshape(-1, N_JOINTS, 3)
    az = np.broadcast_to(np.asarray(azimuths, dtype=np.float64), (len(postures3d),))
    events: list[dict] = []
    sims: list[SimulatedPosture] = []
    t = float(t0)
    for pose, a in zip(postures3d, az):
        sim = simulate_posture(pose, float(a), rng, t0=t, **kwargs)
        sims.append(sim)
        events.extend(sim.events)
        t = sim.t_end + rng.uniform(0.5, 1.5)
        events.append({"type": "next_posture", "t": round(t, 4)})
        t += rng.uniform(0.5, 1.5)
    return events, sims


def simulate_log(postures3d: Sequence[np.ndarray] | np.ndarray, azimuths: Sequence[float] | float,
                 rng: np.random.Generator, **kwargs) -> list[dict]:
    """Events of a simulated session (see :func:`simulate_session`), header not included."""
    return simulate_session(postures3d, azimuths, rng, **kwargs)[0]


def write_simulated_log(path: str | os.PathLike, postures3d: Sequence[np.ndarray] | np.ndarray,
                        azimuths: Sequence[float] | float, rng: np.random.Generator, *,
                        canvas: tuple[float, float] = (600, 600), **kwargs
                        ) -> list[SimulatedPosture]:
    """Simulate a session and write it as a stroke log file; returns the targets."""
    events, sims = simulate_session(postures3d, azimuths, rng, canvas=canvas, **kwargs)
    write_stroke_log(path, events, canvas)
    return sims
