"""Stability maps: where each method fails, and whether the tool says so.

Two maps, each a list of runs around a default with one or two parameters changed:

- :func:`sph_stability_map`: short SPH dam breaks (Martin & Moyce's column, a = 1 m, up to
  t = 1 s, T = t sqrt(2g/a) = 4.4: the front meets the far wall at T ~ 3.8 and splashes up it)
  over the CFL factor, the artificial viscosity alpha, c0 / max|v|, the resolution and the
  density filters (delta-SPH, MLS);
- :func:`swe1d_stability_map`: the 1D model holding a steady jump over the Courant number
  (above 1 too, with a fixed dt, since the adaptive one refuses it; the solver stops a fixed
  dt at the first step over 1), the TVD term on or off and high inflow Froude numbers.

Each run is classified as

- ``blew up``: the tool stopped it (its health check raised; the one-line message is kept);
- ``refused``: the input was rejected before the run (e.g. an adaptive Courant number > 1);
- ``noisy``: it finished, but a measured noise figure is above a threshold (defined and
  justified at :data:`SPH_NOISE_FACTOR`, :data:`SWE1D_OSCILLATION_LIMIT`);
- ``stable``: it finished below the thresholds;
- ``not caught``: the tool let it finish although it is broken (fluid inside a wall, mechanical
  energy growing, a Courant number above 1 accepted silently); ``undetected`` says what is
  wrong. A failure the tool does not detect is a bug to fix: the map shows each one.

:func:`plot_stability_map` draws either list as a categorical map.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial import cKDTree

from reference.atomic import atomic_savefig
from reference.errors import InputError, SolverError
from reference.hydraulics import GRAVITY, belanger, velocity_from_froude
from reference.measurement import locate_shock
from reference.swe1d import Boundary, Grid, Numerics, run
from sph.engine.physics import FLUID
from sph.engine.simulation import Callback, Scheme, Simulation, SimulationError
from sph.scenarios.dambreak import TANK_LENGTH, DamBreak, run_dambreak
from validation.suites import swe1d as swe1d_suite
from validation.suites.sph_engine import front_error

STATUSES = ("stable", "noisy", "blew up", "refused", "not caught")
COLOURS = {"stable": "tab:green", "noisy": "tab:orange", "blew up": "tab:red",
           "refused": "tab:gray", "not caught": "tab:purple"}

# --- SPH ------------------------------------------------------------------------------------

#: The default scheme of :class:`sph.scenarios.dambreak.DamBreak`, the centre of the SPH map.
SPH_DEFAULT: dict[str, float] = {"cfl": 0.2, "alpha": 0.01, "c0_factor": 10.0, "delta": 0.1,
                                 "mls_every": 0, "dx_over_a": 1 / 20}
SPH_T_END = 1.0  # s: T = 4.4 for a = 1 m, past the impact on the far wall (T ~ 3.8)
SPH_SAMPLE_EVERY = 0.05  # s: 21 samples of the noise and the wall checks per run

#: A finished run is noisy when the median of its particle-scale pressure noise
#: (:func:`pressure_noise`) exceeds this factor times that of the default scheme at the same
#: dx. Measured (docs/validation.md): the stable runs with a density filter (alpha 0-0.1,
#: c0 5-20 max|v|, CFL up to 0.4, MLS) stay within 1.25x (a/10) and 1.52x (a/20) of the
#: default; without any density filter (delta = 0, no MLS) the noise is 7.3x-9.3x. 3 lies in
#: that gap (its geometric middle is 3.3).
SPH_NOISE_FACTOR = 3.0
#: Mechanical energy (kinetic + potential + elastic) may not grow: the tank is closed and its
#: walls still. A rise above its running minimum by more than this fraction of the potential
#: energy the collapse can release (1.6 rho0 g a^3) in a run that finished is flagged. The
#: health check has its own energy check (sph.engine.simulation.ENERGY_GROWTH_TOLERANCE: 0.5 % of
# the : energy above the lowest state, 1.19-1.22x this scale here, every 50 steps); this one,
# sampled
#: every 0.05 s, checks that check. Measured (docs/validation.md): 0 for every finished run at
#: CFL <= 0.4 (a/10, a/20, a/40); 6-20 % in the runs at CFL 0.5-0.6 (a/10) that finished before
#: the health check had its energy check; 12-23 % in runs at CFL 0.6 before it stopped them.
SPH_ENERGY_GROWTH_LIMIT = 0.01
#: A fluid particle centre this many dx past a wall face (three quarters of its dx-wide cell
#: inside the wall) is flagged: the health check stops only centres dx/2 past the bed (the
#: first boundary layer) or past the side walls (the domain). Measured: the finished runs stay
#: within 0.17 dx (c0 = 5 max|v|); c0 = 3 max|v| reaches 0.24 dx before it blows up.
SPH_PENETRATION_LIMIT = 0.25


@dataclasses.dataclass(frozen=True)
class StabilityDamBreak(DamBreak):
    """:class:`sph.scenarios.dambreak.DamBreak` with the speed of sound and the MLS filter settable.

    Attributes
    ----------
    c0_factor : float
        c0 over the Ritter front speed 2 sqrt(2 g a) (the dam break's max|v|); 10 in
        :class:`~sph.scenarios.dambreak.DamBreak`.
    mls_every : int
        MLS density filter every this many steps; 0 = off (:class:`sph.engine.simulation.Scheme`).
    """

    c0_factor: float = 10.0
    mls_every: int = 0

    @property
    def ritter_speed(self) -> float:
        """Ritter front speed 2 sqrt(2 g a) [m/s]: the dam break's max|v|."""
        return 2.0 * math.sqrt(2.0 * self.g * self.a)

    @property
    def c0(self) -> float:
        """Speed of sound [m/s]: ``c0_factor`` x the Ritter front speed."""
        return self.c0_factor * self.ritter_speed

    def scheme(self) -> Scheme:
        """The WCSPH scheme, with ``mls_every`` applied."""
        return dataclasses.replace(super().scheme(), mls_every=int(self.mls_every))


def wendland_weights(r: np.ndarray, h: float) -> np.ndarray:
    """2D Wendland C2 kernel W(r, h) [1/m^2] for an array of distances r [m], shape (n,).

    NumPy twin of :func:`sph.engine.kernel.wendland_w` (the tests compare them).
    """
    q = np.asarray(r, dtype=float) / h
    t = np.clip(1.0 - 0.5 * q, 0.0, None)
    return 7.0 / (4.0 * math.pi * h * h) * t ** 4 * (2.0 * q + 1.0)


def pressure_noise(x: np.ndarray, y: np.ndarray, p: np.ndarray, h: float, dx: float,
                   interior: float = 0.9) -> float:
    """Particle-scale pressure noise: RMS of p_i minus its kernel (Shepard) average [Pa].

    The Shepard average sum_j W_ij p_j / sum_j W_ij over the support 2h (self included) keeps
    the smooth part of the field (a linear field exactly, on a symmetric neighbourhood); what
    is left is the particle-to-particle noise. Only interior particles count: those whose
    kernel sum dx^2 sum_j W_ij is at least ``interior`` (a free surface or a wall cuts the
    support, and a one-sided average would read the pressure gradient as noise).

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Fluid particle positions [m].
    p : ndarray, shape (n,)
        Their pressures [Pa].
    h, dx : float
        Smoothing length and particle spacing [m].
    interior : float
        Smallest kernel sum of an interior particle [-] (1.01 on a full lattice support).

    Returns
    -------
    float
        RMS noise [Pa]; 0 if no particle is interior.
    """
    n = x.shape[0]
    if n == 0:
        return 0.0
    pts = np.column_stack([x, y])
    pairs = cKDTree(pts).query_pairs(2.0 * h, output_type="ndarray")
    w0 = float(wendland_weights(np.zeros(1), h)[0])
    wsum = np.full(n, w0)
    psum = w0 * np.asarray(p, dtype=float)
    if pairs.size:
        i, j = pairs[:, 0], pairs[:, 1]
        w = wendland_weights(np.hypot(x[i] - x[j], y[i] - y[j]), h)
        np.add.at(wsum, i, w)
        np.add.at(wsum, j, w)
        np.add.at(psum, i, w * p[j])
        np.add.at(psum, j, w * p[i])
    inside = wsum * dx * dx >= interior
    if not inside.any():
        return 0.0
    return float(np.sqrt(np.mean((p[inside] - psum[inside] / wsum[inside]) ** 2)))


def _largest_rise(e: list[float]) -> float:
    """Largest rise of a series above its running minimum: max_t (e(t) - min_{s<=t} e(s))."""
    arr = np.asarray(e, dtype=float)
    return float(np.max(arr - np.minimum.accumulate(arr))) if arr.size else 0.0


def _first_rise(t: list[float], e: list[float], limit: float) -> float | None:
    """First time [s] the series stands more than ``limit`` above its running minimum."""
    arr = np.asarray(e, dtype=float)
    if not arr.size:
        return None
    over = np.flatnonzero(arr - np.minimum.accumulate(arr) > limit)
    return float(t[over[0]]) if over.size else None


def _wall_penetration(x: np.ndarray, y: np.ndarray, length: float) -> float:
    """Deepest a fluid particle centre lies past a wall face (bed y = 0, walls x = 0 and
    x = length) [m]; negative when all are inside the tank."""
    if x.size == 0:
        return -math.inf
    return float(max(np.max(-y), np.max(-x), np.max(x - length)))


class _Monitor:
    """Callback that samples a dam break: pressure noise, wall penetration, max speed and
    mechanical energy, kept even when the run fails."""

    def __init__(self, length: float) -> None:
        self.length = length
        self.noise: list[float] = []
        self.penetration: list[float] = []
        self.speed: list[float] = []
        self.energy: list[float] = []
        self.t: list[float] = []

    def __call__(self, sim: Simulation) -> None:
        p = sim.p
        f = p.kind == FLUID
        x, y = p.x[f], p.y[f]
        self.t.append(sim.t)
        self.noise.append(pressure_noise(x, y, sim.pressure()[f], sim.s.h, sim.s.dx))
        self.penetration.append(_wall_penetration(x, y, self.length))
        self.speed.append(float(np.max(np.hypot(p.u[f], p.v[f]))) if f.any() else 0.0)
        e = sim.energies()
        self.energy.append(e["kinetic"] + e["potential"] + e["elastic"])


def sph_run(cfl: float = SPH_DEFAULT["cfl"], alpha: float = SPH_DEFAULT["alpha"],
            c0_factor: float = SPH_DEFAULT["c0_factor"], delta: float = SPH_DEFAULT["delta"],
            mls_every: int = int(SPH_DEFAULT["mls_every"]),
            dx_over_a: float = SPH_DEFAULT["dx_over_a"], a: float = 1.0,
            t_end: float = SPH_T_END, threads: int | None = 1) -> dict[str, Any]:
    """One dam break of the map, with its raw measurements (not yet classified).

    Parameters
    ----------
    cfl, alpha, c0_factor, delta, mls_every
        Scheme settings (:class:`StabilityDamBreak`).
    dx_over_a : float
        Particle spacing over the column width [-] (at most 1/10).
    a : float
        Column width [m].
    t_end : float
        Simulated time [s].
    threads : int or None
        Numba threads.

    Returns
    -------
    dict
        The settings, ``error`` (the health check's message, or None), ``t_failed`` [s],
        ``noise`` (largest pressure noise over the samples, over rho0 g 2a) and
        ``noise_median``, ``penetration_dx`` (deepest a fluid particle got past a wall face, in
        dx), ``energy_growth`` (largest rise of the mechanical energy above its running
        minimum, over the potential energy the collapse can release; ``t_energy_rise``: when
        it first passed :data:`SPH_ENERGY_GROWTH_LIMIT`), ``v_max`` [m/s] and
        ``c0_over_v_max`` (c0 over the fastest particle seen), the front against Martin &
        Moyce (``front_mean_error``, ``front_max_error``, ``front_Z`` at their times),
        ``n_particles``, ``n_steps``, ``wall_time_s``.
    """
    scene = StabilityDamBreak(a=a, dx=dx_over_a * a, t_end=t_end, alpha=alpha, delta=delta,
                              cfl=cfl, c0_factor=c0_factor, mls_every=mls_every)
    s = scene.scheme()
    mon = _Monitor(TANK_LENGTH * a)
    row: dict[str, Any] = {"cfl": cfl, "alpha": alpha, "c0_factor": c0_factor, "delta": delta,
                           "mls_every": mls_every, "dx_over_a": dx_over_a, "c0": s.c0}
    front: list[tuple[float, float]] = []
    error = None
    t_failed = None
    n_steps = 0
    n_particles = 0
    t0 = time.perf_counter()
    try:
        res = run_dambreak(scene, threads=threads, sample_every=0.01,
                           callbacks=[Callback(SPH_SAMPLE_EVERY, mon)])
        front, n_steps, n_particles = res.front, res.n_steps, res.n_particles
    except SimulationError as exc:
        error, t_failed = str(exc).splitlines()[0], exc.t
        if exc.state is not None:
            n_particles = exc.state.n
    wall = time.perf_counter() - t0
    rho_g_h = s.rho0 * scene.g * 2.0 * a
    released = 1.6 * s.rho0 * scene.g * a ** 3  # J/m: 2a x a column -> 0.4a deep over 5a
    fe = front_error(front, a) if len(front) > 1 else None
    v_max = max(mon.speed) if mon.speed else 0.0
    out = row | {
        "error": error, "t_failed": t_failed,
        "noise": max(mon.noise) / rho_g_h if mon.noise else math.nan,
        "noise_median": float(np.median(mon.noise)) / rho_g_h if mon.noise else math.nan,
        "penetration_dx": max(mon.penetration) / scene.dx if mon.penetration else math.nan,
        "energy_growth": _largest_rise(mon.energy) / released if mon.energy else math.nan,
        "t_energy_rise": _first_rise(mon.t, mon.energy, SPH_ENERGY_GROWTH_LIMIT * released),
        "v_max": v_max, "c0_over_v_max": s.c0 / v_max if v_max > 0 else None,
        "front_mean_error": fe["mean_relative_error"] if fe else None,
        "front_max_error": fe["max_abs_relative_error"] if fe else None,
        "front_Z": fe["Z_sph_at_measured"] if fe else None,
        "n_particles": n_particles, "n_steps": n_steps, "wall_time_s": wall,
    }
    # JSON-ready: a figure that could not be measured is None, not NaN
    return {k: None if isinstance(v, float) and not math.isfinite(v) else v
            for k, v in out.items()}


def classify_sph(row: dict[str, Any], reference_noise: float | None) -> dict[str, Any]:
    """Status of one SPH run (:func:`sph_run`) against the default run's noise at its dx.

    Parameters
    ----------
    row : dict
        A row of :func:`sph_run`.
    reference_noise : float or None
        ``noise_median`` of the default scheme at the same dx; None: not classified as noisy.

    Returns
    -------
    dict
        ``status`` (one of :data:`STATUSES`), ``reason`` (why, in words), ``noise_ratio``,
        ``undetected`` (None, or what is wrong with a run the health check let finish) and
        ``caught_late_s`` (a run that blew up: how long [s] after its mechanical energy began
        to grow the health check stopped it; None if it did not grow).
    """
    if row["error"] is not None:
        # how long the health check let a growing energy run before it stopped the run
        late = (row["t_failed"] - row["t_energy_rise"]
                if row.get("t_energy_rise") is not None and row.get("t_failed") is not None
                else None)
        return {"status": "blew up", "reason": row["error"], "noise_ratio": None,
                "undetected": None, "caught_late_s": late}
    ratio = (row["noise_median"] / reference_noise
             if reference_noise and reference_noise > 0 else None)
    noisy = ratio is not None and ratio > SPH_NOISE_FACTOR
    reason = (f"pressure noise {ratio:.1f}x the default's (limit {SPH_NOISE_FACTOR:g}x)"
              if ratio is not None else "no reference noise")
    wrong = []
    if (row["penetration_dx"] or 0.0) > SPH_PENETRATION_LIMIT:
        wrong.append(f"a fluid particle centre {row['penetration_dx']:.2f} dx inside a wall")
    if (row["energy_growth"] or 0.0) > SPH_ENERGY_GROWTH_LIMIT:
        wrong.append(f"mechanical energy grew by {100 * row['energy_growth']:.1f} % of the "
                     "releasable potential energy")
    status = "not caught" if wrong else "noisy" if noisy else "stable"
    return {"status": status, "reason": reason, "noise_ratio": ratio,
            "undetected": "; ".join(wrong) or None, "caught_late_s": None}


def _sph_studies(quick: bool) -> list[tuple[str, str, list[Any], str, list[Any],
                                            Callable[[Any, Any], dict[str, Any]]]]:
    """(study, x name, x values, y name, y values, settings(x, y)) of the SPH map."""
    res = 1 / 10 if quick else 1 / 20  # the resolution of every study but the last
    cfls = [0.2, 0.4, 0.5, 0.6, 0.8, 2.0] if quick else [0.2, 0.4, 0.5, 0.6, 0.8, 1.2, 2.0]
    filters = ["delta 0.1", "none", "MLS/30", "delta 0.1 + MLS/30"]
    f_set = {"delta 0.1": (0.1, 0), "none": (0.0, 0), "MLS/30": (0.0, 30),
             "delta 0.1 + MLS/30": (0.1, 30)}
    dxs = [1 / 10, 1 / 20] if quick else [1 / 10, 1 / 20, 1 / 40]
    studies = [
        (f"CFL x alpha (a/{round(1 / res)})", "CFL", cfls, "alpha", [0.0, 0.01, 0.1],
         lambda x, y: {"cfl": x, "alpha": y, "dx_over_a": res}),
        ("c0 / max|v| x density diffusion", "c0 / Ritter speed", [3.0, 5.0, 10.0, 20.0],
         "delta", [0.1] if quick else [0.0, 0.1],
         lambda x, y: {"c0_factor": x, "delta": y, "dx_over_a": res}),
        ("density filter", "filter", filters, "", [""],
         lambda x, y: {"delta": f_set[x][0], "mls_every": f_set[x][1], "dx_over_a": res}),
        ("resolution", "dx", [f"a/{round(1 / d)}" for d in dxs], "delta",
         [0.1] if quick else [0.0, 0.1],
         lambda x, y: {"dx_over_a": 1 / int(x[2:]), "delta": y}),
    ]
    if not quick:  # the quick map's CFL x alpha too: at a/10 a CFL 0.5 run finishes broken
        studies.insert(1, ("CFL x alpha (a/10)", "CFL", [0.2, 0.4, 0.5, 0.6, 0.8, 2.0], "alpha",
                           [0.0, 0.01, 0.1],
                           lambda x, y: {"cfl": x, "alpha": y, "dx_over_a": 1 / 10}))
    return studies


def sph_stability_map(quick: bool = False, a: float = 1.0, t_end: float = SPH_T_END,
                      threads: int | None = 1,
                      log: Callable[[str], None] | None = None) -> list[dict[str, Any]]:
    """SPH dam breaks around the default scheme, classified (see the module docstring).

    The default is :data:`SPH_DEFAULT` (CFL 0.2, alpha 0.01, c0 = 10 x the Ritter speed,
    delta 0.1, no MLS) at dx = a/20 (``quick``: a/10, fewer values; under a minute on one
    thread; the full map about 4 minutes). Studies: CFL x alpha (and at a/10 too in the
    full map), c0 / max|v| x delta, the density filter (delta-SPH, MLS every 30 steps, both,
    none), the resolution (a/10, a/20, a/40 in the full map). A run shared by studies runs once.

    Parameters
    ----------
    quick : bool
        The small map.
    a : float
        Column width [m].
    t_end : float
        Simulated time per run [s].
    threads : int or None
        Numba threads.
    log : callable, optional
        Called with a line per run.

    Returns
    -------
    list of dict
        One row per cell: ``study``, ``x_name``, ``x``, ``y_name``, ``y``, the measurements
        of :func:`sph_run`, the classification of :func:`classify_sph`, ``front_shift``
        (mean relative difference of the front from the default run's at the same dx, at
        Martin & Moyce's times) and ``front_shift_dx`` (the same between the default runs at
        a/10 and a/20: the front's own discretisation change, for scale).
    """
    cache: dict[tuple[Any, ...], dict[str, Any]] = {}

    def get(settings: dict[str, Any]) -> dict[str, Any]:
        full = SPH_DEFAULT | settings
        key = tuple(sorted(full.items()))
        if key not in cache:
            cache[key] = sph_run(a=a, t_end=t_end, threads=threads, **full)
            if log is not None:
                r = cache[key]
                log(f"sph stability {settings}: {r['error'] or 'finished'} "
                    f"({r['wall_time_s']:.1f} s)")
        return cache[key]

    cells = []
    for study, xn, xs, yn, ys, fn in _sph_studies(quick):
        for y in ys:
            for x in xs:
                cells.append((study, xn, x, yn, y, get(fn(x, y))))
    default = {d: get({"dx_over_a": d}) for d in (1 / 10, 1 / 20)}
    shift_dx = _front_shift(default[1 / 10], default[1 / 20])
    rows = []
    for study, xn, x, yn, y, r in cells:
        ref = get({"dx_over_a": r["dx_over_a"]})
        rows.append({"study": study, "x_name": xn, "x": x, "y_name": yn, "y": y} | r
                    | classify_sph(r, ref["noise_median"])
                    | {"front_shift": _front_shift(r, ref), "front_shift_dx": shift_dx})
    return rows


def _front_shift(run_: dict[str, Any], ref: dict[str, Any]) -> float | None:
    """Mean of Z_run / Z_ref - 1 at the measured times both cover; None if either failed."""
    if not run_["front_Z"] or not ref["front_Z"]:
        return None
    n = min(len(run_["front_Z"]), len(ref["front_Z"]))
    return float(np.mean(np.asarray(run_["front_Z"][:n]) / np.asarray(ref["front_Z"][:n])
                         - 1.0))


# --- 1D -------------------------------------------------------------------------------------

#: A finished 1D run is noisy when its depth overshoots Belanger's y2 or undershoots y1 by more
#: than this fraction, or it reaches no steady state (a limit cycle). Measured (F1 = 2-12, 200
#: cells, docs/validation.md): the TVD scheme at Cr = 0.5 stays within 8e-5; plain MacCormack,
#: where it survives (F1 = 2), over- and undershoots by 1.5-3.4 %. 1e-3 is the geometric middle
#: of that gap.
SWE1D_OSCILLATION_LIMIT = 1.0e-3


def swe1d_run(F1: float, courant: float, tvd: str = "characteristic", fixed_dt: bool = False,
              cells: int = 200, y1: float = swe1d_suite.DEFAULT_Y1) -> dict[str, Any]:
    """The frictionless steady jump of :func:`validation.suites.swe1d.steady_jump`, with the
    Courant number set by the adaptive dt or by a fixed dt.

    Parameters
    ----------
    F1 : float
        Inflow Froude number [-].
    courant : float
        Target Courant number [-]. Adaptive: passed to :class:`reference.swe1d.Numerics`
        (which refuses more than 1). Fixed: dt = courant dx / max(|u| + sqrt(g h)) of the
        initial state, kept for the whole run (the solver stops it at the first step whose
        Courant number dt max(|u| + c) / dx exceeds 1).
    tvd : str
        TVD form ("characteristic", "componentwise", "none").
    fixed_dt : bool
        Fixed instead of adaptive dt.
    cells : int
        Grid cells.
    y1 : float
        Inflow depth [m].

    Returns
    -------
    dict
        ``F1, courant, tvd, dt_mode, error`` (the solver's or the input check's one-line
        message), ``refused`` (the input was rejected), ``steady``, ``undershoot`` (1 - min
        h / y1), ``overshoot`` (max h / y2 - 1), ``y2_error``, ``courant_realised`` (dt
        max(|u| + c) / dx at the end, fixed dt), ``n_steps``, ``wall_time_s``.
    """
    v1 = float(velocity_from_froude(F1, y1))
    b = belanger(y1, v1)
    length = 20.0 * b.y2  # the set-up of swe1d_suite.steady_jump
    grid = Grid(length, cells)
    state = swe1d_suite.ramp_state(grid, 0.25 * length, y1, b.q, b.y2)
    t_max = 100.0 * length / math.sqrt(GRAVITY * b.y2)
    row: dict[str, Any] = {"F1": F1, "courant": courant, "tvd": tvd,
                           "dt_mode": "fixed" if fixed_dt else "adaptive", "cells": cells,
                           "error": None, "refused": False, "steady": None,
                           "undershoot": None, "overshoot": None, "y2_error": None,
                           "courant_realised": None, "n_steps": None}
    smax0 = float(np.max(np.abs(state.q / state.h) + np.sqrt(GRAVITY * state.h)))
    dt = courant * grid.dx / smax0 if fixed_dt else None
    t0 = time.perf_counter()
    try:
        numerics = Numerics(courant=min(courant, 1.0) if fixed_dt else courant, dt=dt, tvd=tvd)
        res = run(state, Boundary.inflow(y1, b.q), Boundary.depth(b.y2), t_end=t_max,
                  numerics=numerics)
    except InputError as exc:
        return row | {"error": str(exc), "refused": True, "wall_time_s": 0.0}
    except SolverError as exc:
        return row | {"error": str(exc).splitlines()[0],
                      "wall_time_s": time.perf_counter() - t0}
    wall = time.perf_counter() - t0
    h, q = res.state.h, res.state.q
    jump = locate_shock(grid.x, h)
    realised = (dt * float(np.max(np.abs(q / h) + np.sqrt(GRAVITY * h))) / grid.dx
                if dt is not None else None)
    return row | {"steady": res.steady, "undershoot": max(0.0, 1.0 - float(h.min()) / y1),
                  "overshoot": max(0.0, float(h.max()) / b.y2 - 1.0),
                  "y2_error": jump.y_down / b.y2 - 1.0 if jump is not None else None,
                  "jump_found": jump is not None, "courant_realised": realised,
                  "n_steps": res.n_steps, "wall_time_s": wall}


def classify_swe1d(row: dict[str, Any]) -> dict[str, Any]:
    """Status of one 1D run (:func:`swe1d_run`): ``status``, ``reason``, ``undetected``."""
    if row["refused"]:
        return {"status": "refused", "reason": row["error"], "undetected": None}
    if row["error"] is not None:
        return {"status": "blew up", "reason": row["error"], "undetected": None}
    osc = max(row["undershoot"], row["overshoot"])
    reasons = []
    if osc > SWE1D_OSCILLATION_LIMIT:
        reasons.append(f"oscillation {100 * osc:.2g} % (limit "
                       f"{100 * SWE1D_OSCILLATION_LIMIT:g} %)")
    if not row["steady"]:
        reasons.append("no steady state (limit cycle)")
    wrong = []
    if not row.get("jump_found", True):
        wrong.append("no jump in the result, and no error")
    cr = row["courant_realised"]
    if cr is not None and cr > 1.0 + 1e-3:  # 1e-3: above round-off of dt, below a real excess
        wrong.append(f"ran at Courant number {cr:.4g} > 1 (fixed dt) without an error or "
                     "a warning")
    return {"status": "not caught" if wrong else "noisy" if reasons else "stable",
            "reason": "; ".join(reasons) or f"oscillation {100 * osc:.2g} %, steady",
            "undetected": "; ".join(wrong) or None}


def swe1d_stability_map(quick: bool = False,
                        froudes: Iterable[float] | None = None,
                        courants: Iterable[float] | None = None,
                        cells: int | None = None) -> list[dict[str, Any]]:
    """The 1D model holding a steady jump: Courant number x F1, TVD on / off, adaptive and
    fixed dt (the only way past Courant 1: the adaptive dt refuses it, and the solver stops a
    fixed dt at its first step past 1).

    Parameters
    ----------
    quick : bool
        Fewer F1 and Courant values on 100 cells (a few seconds).
    froudes, courants : iterable of float, optional
        Override the F1 and Courant values.
    cells : int, optional
        Override the grid size.

    Returns
    -------
    list of dict
        One row per cell: ``study`` ("TVD, adaptive dt", ...), ``x_name`` "Courant", ``x``,
        ``y_name`` "F1", ``y``, the fields of :func:`swe1d_run` and of
        :func:`classify_swe1d`.
    """
    f1s = list(froudes or ((2.0, 4.0, 8.0, 16.0) if quick else (2.0, 4.0, 8.0, 12.0, 16.0)))
    crs = list(courants or ((0.5, 0.9, 1.0, 1.1, 1.2) if quick
                            else (0.5, 0.7, 0.9, 1.0, 1.1, 1.2)))
    n = cells or (100 if quick else 200)
    swe1d_suite.warm_up()
    rows = []
    for tvd, tvd_name in (("characteristic", "TVD"), ("none", "plain MacCormack")):
        for fixed in (False, True):
            study = f"{tvd_name}, {'fixed' if fixed else 'adaptive'} dt"
            for f in f1s:
                for cr in crs:
                    r = swe1d_run(f, cr, tvd=tvd, fixed_dt=fixed, cells=n)
                    rows.append({"study": study, "x_name": "Courant", "x": cr, "y_name": "F1",
                                 "y": f} | r | classify_swe1d(r))
    return rows


def sph_label(row: dict[str, Any]) -> str:
    """Cell text of a finished SPH run: its pressure noise over the default's."""
    ratio = row.get("noise_ratio")
    return f"{ratio:.1f}x" if ratio is not None else ""


def swe1d_label(row: dict[str, Any]) -> str:
    """Cell text of a finished 1D run: its largest over- or undershoot in %."""
    if row.get("undershoot") is None:
        return ""
    return f"{100 * max(row['undershoot'], row['overshoot']):.2g}%"


# --- the map --------------------------------------------------------------------------------


def _message_kind(msg: str) -> str:
    """A message with its numbers blanked: runs failing the same way share a kind."""
    out, prev_digit = [], False
    for ch in msg:
        digit = ch.isdigit() or (prev_digit and ch in ".e-+")
        if not digit:
            out.append(ch)
        elif not prev_digit:
            out.append("#")
        prev_digit = digit
    return "".join(out)


def plot_stability_map(rows: list[dict[str, Any]], path: str | Path, title: str = "",
                       label: Callable[[dict[str, Any]], str] | None = None) -> Path:
    """Draw a stability map as a PNG: one panel per study, cells coloured by status.

    Each panel puts the study's ``x`` values on the horizontal axis and its ``y`` values on
    the vertical one (categorical). A failed cell carries the number of its message in the
    list below the panels (runs failing the same way, numbers aside, share a number), and so
    does a run the tool let finish although broken (``not caught``: its ``undetected``).

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`sph_stability_map` or :func:`swe1d_stability_map` (keys ``study,
        x_name, x, y_name, y, status, reason, undetected``).
    path : str or Path
        PNG file to write.
    title : str
        Figure title.
    label : callable, optional
        Text drawn in a cell that did not fail, e.g. a noise figure.

    Returns
    -------
    Path
        ``path``.
    """
    from validation.plots import pyplot

    plt = pyplot()

    path = Path(path)
    studies = list(dict.fromkeys(r["study"] for r in rows))
    kinds: dict[str, tuple[int, str, int]] = {}  # kind -> (number, example, count)

    def note(msg: str) -> int:
        k = _message_kind(msg)
        num, ex, cnt = kinds.get(k, (len(kinds) + 1, msg, 0))
        kinds[k] = (num, ex, cnt + 1)
        return num

    texts = []  # first pass: the cell texts, which number the messages
    for r in rows:
        text = ""
        if r["status"] in ("blew up", "refused"):
            text = f"[{note(r['reason'])}]"
        elif label is not None:
            text = label(r)
        if r.get("undetected"):
            text = (text + " " if text else "") + f"[{note(r['undetected'])}]"
        texts.append(text)
    lines = [f"[{num}] {'(' + str(cnt) + ' runs) ' if cnt > 1 else ''}{ex}"
             for num, ex, cnt in sorted(kinds.values())]
    wrapped = "\n".join(_wrap(line, 140) for line in lines) or "no run failed"
    n_lines = wrapped.count("\n") + 1
    ncol = min(len(studies), 2)
    nrow = math.ceil(len(studies) / ncol)
    notes_h = 0.5 + 0.12 * n_lines  # inches: the legend and one line per message
    fig = plt.figure(figsize=(5.2 * ncol, 2.7 * nrow + notes_h + 0.4))
    grid = fig.add_gridspec(nrow + 1, ncol, height_ratios=[2.7] * nrow + [notes_h])
    for i, study in enumerate(studies):
        ax = fig.add_subplot(grid[i // ncol, i % ncol])
        sel = [(r, t) for r, t in zip(rows, texts, strict=True) if r["study"] == study]
        xs = list(dict.fromkeys(r["x"] for r, _ in sel))
        ys = list(dict.fromkeys(r["y"] for r, _ in sel))
        for r, text in sel:
            cx, cy = xs.index(r["x"]), ys.index(r["y"])
            ax.add_patch(plt.Rectangle((cx - 0.45, cy - 0.45), 0.9, 0.9,
                                       color=COLOURS[r["status"]]))
            ax.text(cx, cy, text, ha="center", va="center", fontsize=7)
        ax.set_xlim(-0.5, len(xs) - 0.5)
        ax.set_ylim(-0.5, len(ys) - 0.5)
        ax.set_xticks(range(len(xs)), [_tick(x) for x in xs], fontsize=8)
        ax.set_yticks(range(len(ys)), [_tick(y) for y in ys], fontsize=8)
        ax.set_xlabel(sel[0][0]["x_name"], fontsize=8)
        ax.set_ylabel(sel[0][0]["y_name"], fontsize=8)
        ax.set_title(study, fontsize=9)
    legend = fig.add_subplot(grid[nrow, :])
    legend.axis("off")
    handles = [plt.Line2D([], [], marker="s", ls="", ms=10, color=c, label=k)
               for k, c in COLOURS.items()]
    legend.legend(handles=handles, loc="upper center", ncol=len(handles), fontsize=8,
                  frameon=False)
    legend.text(0.0, 1.0 - 0.4 / notes_h, wrapped, ha="left", va="top", fontsize=6.5,
                family="monospace", transform=legend.transAxes)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def _tick(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _wrap(line: str, width: int) -> str:
    import textwrap

    return "\n".join(textwrap.wrap(line, width, subsequent_indent="    ")) or line
