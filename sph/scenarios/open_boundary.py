"""Open boundaries of a channel: an inflow buffer, an outflow buffer and particle recycling.

A hydraulic-jump flume is open at both ends: a supercritical stream of depth y1 and velocity
V1 enters, and the subcritical stream leaves at the tailwater depth. Both ends are buffer
zones in the sense of Federico et al. (2012, Eur. J. Mech. B/Fluids 34, 35-46) and Tafuni et
al. (2018, Comput. Methods Appl. Mech. Eng. 342, 604-624): particles whose velocity is imposed
and which give the fluid near the end a full kernel support.

- **Inflow buffer** (kind INFLOW): ``columns`` columns of particles on the fluid lattice just
  upstream of the inlet section ``x_in``, rows at bed + (k + 1/2) dx below y1, velocity
  (V1, 0), density hydrostatic under the depth y1 (reset every step, so the stream enters
  at the prescribed pressure as well). The buffer moves rigidly at V1. A buffer particle that
  passes ``x_in`` becomes FLUID; each time the rear column has moved one spacing, a fresh
  column is taken from the pool and placed one spacing behind it, so the lattice entering the
  flume is exact and the inflow discharge is y1 V1 to within one column.
- **Outflow buffer** (kind OUTFLOW): a FLUID particle that passes ``x_out`` is given the
  velocity (u_out, 0) and moves rigidly with it; past ``x_end`` (at least 2h further) it is
  parked in the pool. The outlet velocity is set every step from the depth h_o measured just
  upstream of ``x_out`` (over a window of 4 dx) so that the
  incoming shallow-water characteristic carries the tailwater y_t (a non-reflecting,
  subcritical outlet condition)::

      u_out = q / y_t - 2 sqrt(g y_t) + 2 sqrt(g h_o)

  i.e. u - 2 sqrt(g h) at the outlet equals its value in a uniform stream of depth y_t. In a
  steady state u_out h_o = q, whose only subcritical solution is h_o = y_t; waves reaching
  the outlet leave instead of being reflected (a fixed u_out = q / y_t, tried first,
  reflected them and set up a seiche of +-0.1 m between gate and outlet at y2 = 0.52 m).
  This is the "fixed tailwater" control; :class:`TailwaterController` moves y_t to hold
  the jump toe, as a tailgate does.

  h_o is the window's *momentum depth* (``outlet_depth = "momentum"``, the default): the
  depth of the uniform, hydrostatic stream with the window's momentum flux
  ``M = sum V (u^2 + p/rho) / w`` and discharge (:func:`reference.hydraulics.subcritical_depth`),
  or its surface level (``"surface"``, the earlier law). A tailwater is the depth of
  the uniform stream far downstream, and on a frictionless bed M is conserved from the outlet
  to there, so the momentum law holds M(y_t); the surface law held y_t as the *surface* of
  water that still carries the jump's near-bed jet (momentum coefficient 1.4-1.9), i.e. a
  larger M than the uniform stream's, and the tailgate controller then found a tailwater 9-12 %
  below Belanger's, against 3.5 % below with the momentum law (docs/flume.md, "Where it
  fails").
- **Pool** (kind INACTIVE): parked particles, skipped by every pair loop, kept at a parking
  point outside the flume (clamped into a corner cell of the grid no fluid reaches). The
  particle arrays keep their size for the whole run: no reallocation, no Python lists.

Mass bookkeeping: every particle has the same mass, so the fluid mass changes only by the
conversions counted here (``n_in``, ``n_out``); :meth:`OpenBoundaries.mass_balance` compares
the fluid mass with the initial mass plus inflow minus outflow, which exposes particles lost
any other way, and the inflow count with the prescribed discharge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from reference.errors import InputError
from sph.engine.kernel import particle_mass
from sph.engine.particles import hydrostatic_density
from sph.engine.physics import BOUNDARY, FLUID, GAMMA, INACTIVE, INFLOW, OUTFLOW, tait_pressure
from sph.measurement.jump_diagnostics import uniform_stream_depth

if TYPE_CHECKING:
    from sph.engine.simulation import Simulation


OUTLET_WINDOW = 4  # width of the outlet depth window in dx
OUTLET_DEPTHS = ("momentum", "surface")  # what h_o of the outlet condition is


# -- per-step kernels: one pass over the particle arrays each (the masks they replace made
# 15 passes a step, 15 % of a flume step's wall time at 5 particles per y1) ---------------------

@njit(cache=True, inline="always", error_model="numpy")
def _hydrostatic(depth: float, rho0: float, b: float, g: float) -> float:
    """Density [kg/m^3] whose Tait pressure is rho0 g depth (:func:`hydrostatic_density`)."""
    return rho0 * (1.0 + rho0 * g * max(depth, 0.0) / b) ** (1.0 / GAMMA)


@njit(cache=True, error_model="numpy")
def inflow_pass(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, rho: np.ndarray,
                kind: np.ndarray, x_in: float, v1: float, top: float, rho0: float, b: float,
                g: float) -> int:
    """Move the inflow buffer rigidly, convert buffer particles past ``x_in`` to FLUID and
    reset the hydrostatic density under the inflow surface ``top`` [m] of the buffer and of
    the walls upstream of x_in (Tait constant b [Pa]); arrays of shape (n,), written in place.
    Returns the number converted."""
    n_in = 0
    for i in range(x.shape[0]):
        k = kind[i]
        if k == INFLOW:
            u[i] = v1
            v[i] = 0.0
            if x[i] >= x_in:
                kind[i] = FLUID
                n_in += 1
            else:
                rho[i] = _hydrostatic(top - y[i], rho0, b, g)
        elif k == BOUNDARY and x[i] < x_in:
            rho[i] = _hydrostatic(top - y[i], rho0, b, g)
    return n_in


@njit(cache=True, error_model="numpy")
def outlet_pass(x: np.ndarray, kind: np.ndarray, x_out: float, width: float,
                window: np.ndarray) -> tuple[int, int]:
    """Convert FLUID particles past ``x_out`` to OUTFLOW and list, in index order, the FLUID
    particles of the window [x_out - width, x_out) into ``window`` (shape (n,)).
    Returns (converted, listed)."""
    n_out = 0
    m = 0
    x0 = x_out - width
    for i in range(x.shape[0]):
        if kind[i] == FLUID:
            if x[i] >= x_out:
                kind[i] = OUTFLOW
                n_out += 1
            elif x[i] >= x0:
                window[m] = i
                m += 1
    return n_out, m


@njit(cache=True, error_model="numpy")
def outflow_pass(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, rho: np.ndarray,
                 kind: np.ndarray, x_out: float, x_end: float, u_out: float, h_out: float,
                 park_x: float, park_y: float, rho0: float, b: float, g: float) -> None:
    """Move the outflow buffer at ``u_out`` [m/s], park its particles past ``x_end`` in the
    pool (INACTIVE at the parking point, at rest, rho0) and reset the hydrostatic density
    under the outlet surface ``h_out`` [m] of the walls past x_out; arrays of shape (n,),
    written in place."""
    for i in range(x.shape[0]):
        k = kind[i]
        if k == BOUNDARY and x[i] >= x_out:
            rho[i] = _hydrostatic(h_out - y[i], rho0, b, g)
        elif k == OUTFLOW:
            if x[i] >= x_end:
                kind[i] = INACTIVE
                x[i] = park_x
                y[i] = park_y
                u[i] = 0.0
                v[i] = 0.0
                rho[i] = rho0
            else:
                u[i] = u_out
                v[i] = 0.0


class PoolExhaustedError(RuntimeError):
    """The recycling pool ran out of particles for the inflow buffer."""


@njit(cache=True, error_model="numpy")
def outlet_window(x: np.ndarray, y: np.ndarray, u: np.ndarray, rho: np.ndarray,
                  sel: np.ndarray, x0: float, dx: float, top: np.ndarray, mass: float,
                  rho0: float, b: float) -> tuple[float, float]:
    """One pass over the outlet window's particles ``sel`` (indices, shape (k,)): the top
    particle's y of each column of width dx from x0 into ``top`` (shape (ncol,), -inf where
    empty; a particle past the last column counts in it), and the sums of V u and of
    V (u^2 + p / rho) over them (V = mass / rho, p the Tait pressure) [m^3/s, m^4/s^2]."""
    ncol = top.shape[0]
    for c in range(ncol):
        top[c] = -np.inf
    q = 0.0
    m = 0.0
    for k in range(sel.shape[0]):
        i = sel[k]
        c = min(int((x[i] - x0) / dx), ncol - 1)
        if y[i] > top[c]:
            top[c] = y[i]
        vol = mass / rho[i]
        q += vol * u[i]
        m += vol * (u[i] * u[i] + tait_pressure(rho[i], rho0, b) / rho[i])
    return q, m


@dataclass
class OpenBoundaries:
    """Inflow buffer, outflow buffer and the particle pool of a channel (SI units).

    Attributes
    ----------
    x_in : float
        Inlet section [m]: buffer particles downstream of it are fluid.
    bed_in : float
        Bed elevation under the inflow buffer [m].
    y1, v1 : float
        Inflow depth [m] and velocity [m/s].
    dx : float
        Particle spacing [m]; y1 should be a multiple of it (rows = round(y1/dx)).
    x_out : float
        Outlet section [m]: fluid particles downstream of it join the outflow buffer.
    x_end : float
        End of the outflow buffer [m] (>= x_out + 2h): particles past it go to the pool.
    tailwater : float
        Tailwater depth y_t [m] held at the outlet (above the upstream bed level); mutable.
    park : tuple of float
        Parking point of pooled particles [m].
    rho0, c0, g : float
        Reference density [kg/m^3], speed of sound [m/s], gravity [m/s^2] (inflow density).
    columns : int
        Columns of the inflow buffer (>= 3 covers the support 2h = 2.6 dx).
    outlet_depth : str
        The depth h_o of the outlet condition (module docstring): "momentum" (the window's
        momentum depth) or "surface" (its surface level).
    """

    x_in: float
    bed_in: float
    y1: float
    v1: float
    dx: float
    x_out: float
    x_end: float
    tailwater: float
    park: tuple[float, float]
    rho0: float
    c0: float
    g: float
    columns: int = 4
    outlet_depth: str = "momentum"
    u_out: float = math.nan  # outlet velocity of the last step [m/s]
    h_out: float = math.nan  # outlet surface level measured in the last step [m]
    h_momentum: float = math.nan  # outlet momentum depth of the last step [m]
    n_in: int = 0
    n_out: int = 0
    n_fluid0: int = -1
    t0: float = 0.0
    x_rear: float = math.nan  # x of the rear (upstream-most) buffer column [m]
    rows_y: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rows_rho: np.ndarray = field(default_factory=lambda: np.zeros(0))
    _window: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64),
                                repr=False)

    def __post_init__(self) -> None:
        for name in ("y1", "v1", "dx", "tailwater", "rho0", "c0", "g"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"open boundaries: {name} = {val!r} must be > 0")
        if not self.x_in < self.x_out < self.x_end:
            raise InputError(
                f"open boundaries: need x_in < x_out < x_end, got {self.x_in}, {self.x_out}, "
                f"{self.x_end} m")
        if self.columns < 3:
            raise InputError(f"open boundaries: columns = {self.columns} must be >= 3")
        if self.outlet_depth not in OUTLET_DEPTHS:
            raise InputError(f"open boundaries: outlet_depth = {self.outlet_depth!r} "
                             f"must be one of {', '.join(OUTLET_DEPTHS)}")
        rows = max(1, round(self.y1 / self.dx))
        self.rows_y = self.bed_in + (np.arange(rows) + 0.5) * self.dx
        self.rows_rho = hydrostatic_density(self.bed_in + rows * self.dx - self.rows_y,
                                            self.rho0, self.c0, self.g)

    # -- building ------------------------------------------------------------------------------
    def buffer_particles(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Initial inflow buffer: positions x, y [m] and density [kg/m^3], shape (columns*rows,).

        Columns at x_in - (c + 1/2) dx, c = 0 .. columns-1: the fluid lattice continued
        upstream of the inlet.
        """
        xs = self.x_in - (np.arange(self.columns) + 0.5) * self.dx
        xx, yy = np.meshgrid(xs, self.rows_y, indexing="xy")
        rho = np.broadcast_to(self.rows_rho[:, None], xx.shape)
        return xx.ravel(), yy.ravel(), rho.ravel().copy()

    @property
    def rows(self) -> int:
        """Particle rows of the inflow stream."""
        return int(self.rows_y.shape[0])

    @property
    def discharge(self) -> float:
        """Prescribed unit discharge rows dx V1 [m^2/s] (= y1 V1 when y1 is a multiple of dx)."""
        return self.rows * self.dx * self.v1

    def start(self, sim: Simulation) -> None:
        """Record the initial fluid count and the rear buffer column (call once, before run)."""
        p = sim.p
        buf = p.kind == INFLOW
        if not buf.any():
            raise InputError("open boundaries: the particle set has no INFLOW buffer")
        self.x_rear = float(np.min(p.x[buf]))
        self.n_fluid0 = int(np.count_nonzero(p.kind == FLUID))
        self.t0 = sim.t

    # -- every step ----------------------------------------------------------------------------
    def after_drift(self, sim: Simulation, dt: float) -> None:
        """Convert, spawn and park particles after the positions moved by dt [s].

        The buffers moved rigidly with their imposed velocities (the drift moved them). The
        buffer's rows get the hydrostatic density of the inflow back, and so do the wall
        particles under and above the buffer (bed upstream of the inlet, gate plate): they
        see particles only leave at the buffer's rear, and by continuity alone their density
        fell to 0.5 rho0 in 0.2 s (above the stream the depth is < 0: rho0). Likewise under
        the outflow buffer, where particles only arrive (+10 % in 0.1 s).
        """
        p = sim.p
        b = self.c0 * self.c0 * self.rho0 / GAMMA
        self.x_rear += self.v1 * dt
        self.n_in += inflow_pass(p.x, p.y, p.u, p.v, p.rho, p.kind, self.x_in, self.v1,
                                 self.bed_in + self.rows * self.dx, self.rho0, b, self.g)
        while self.x_rear - self.dx >= self.x_in - (self.columns - 0.5) * self.dx - 1e-9 * self.dx:
            self._spawn_column(sim, self.x_rear - self.dx)
            self.x_rear -= self.dx
        window = getattr(self, "_window", None)  # absent from a checkpoint of older code
        if window is None or window.shape[0] != p.n:
            window = self._window = np.empty(p.n, dtype=np.int64)
        n_out, m = outlet_pass(p.x, p.kind, self.x_out, OUTLET_WINDOW * self.dx, window)
        self.n_out += n_out
        self.u_out = self._outlet_velocity(p.x, p.y, p.u, p.rho, window[:m])
        outflow_pass(p.x, p.y, p.u, p.v, p.rho, p.kind, self.x_out, self.x_end, self.u_out,
                     self.h_out, self.park[0], self.park[1], self.rho0, b, self.g)

    def outlet_velocity(self, x: np.ndarray, y: np.ndarray, kind: np.ndarray, u: np.ndarray,
                        rho: np.ndarray) -> float:
        """u_out [m/s] from the depth h_o of the window upstream of x_out (module doc);
        positions x, y [m], kinds, velocities u [m/s] and densities rho [kg/m^3] of every
        particle, shape (n,).

        The surface level ``h_out`` is the median over the window's columns (width dx) of the
        top fluid particle's y + dx/2, i.e. the level above the upstream bed (the tailwater
        datum); a particle count (volume) read 5-10 % low once the particles near the outlet
        spread out. With ``outlet_depth = "momentum"`` h_o is the window's momentum depth
        ``h_momentum`` instead (:meth:`momentum_depth`).
        """
        w = OUTLET_WINDOW * self.dx
        sel = np.flatnonzero((kind == FLUID) & (x >= self.x_out - w) & (x < self.x_out))
        return self._outlet_velocity(x, y, u, rho, sel)

    def _outlet_velocity(self, x: np.ndarray, y: np.ndarray, u: np.ndarray, rho: np.ndarray,
                         sel: np.ndarray) -> float:
        """:meth:`outlet_velocity` of the window's particles ``sel`` (indices, shape (k,))."""
        w = OUTLET_WINDOW * self.dx
        top = np.empty(OUTLET_WINDOW)
        q, m = outlet_window(x, y, u, rho, sel, self.x_out - w, self.dx, top,
                             particle_mass(self.dx, self.rho0), self.rho0, self._b())
        # the median of <= OUTLET_WINDOW columns: sorted floats (np.median costs 0.1 ms here)
        cols = sorted(float(t) for t in top if t > -math.inf)
        self.h_out = 0.0
        if cols:
            mid = len(cols) // 2
            med = cols[mid] if len(cols) % 2 else 0.5 * (cols[mid - 1] + cols[mid])
            self.h_out = med + 0.5 * self.dx
        h = self.h_out
        if self.outlet_depth == "momentum":
            self.h_momentum = self._momentum_depth(q / w, m / w, sel.size)
            h = self.h_momentum
        yt = self.tailwater
        # u - 2 sqrt(g h) is the invariant entering through a subcritical outlet: fixed at
        # its value for (q / y_t, y_t); a deeper outlet then drains faster
        u_out = (self.discharge / yt - 2.0 * math.sqrt(self.g * yt)
                 + 2.0 * math.sqrt(self.g * max(h, 0.0)))
        return max(u_out, 0.0)

    def momentum_depth(self, u: np.ndarray, rho: np.ndarray) -> float:
        """Depth [m] of the uniform, hydrostatic stream with the momentum flux and discharge
        of the outlet window's fluid particles (those in [x_out - 4 dx, x_out): velocities u
        [m/s], densities rho [kg/m^3], shape (k,)); 0 for an empty window.

        The window's sums of :func:`sph.measurement.jump_diagnostics.column_fluxes`, written out
        here (:func:`outlet_window`; that function's input checks cost as much again, every
        step): ``q = sum V u / w``, ``M = sum V (u^2 + p/rho) / w``, V = m/rho, p by the
        solver's Tait equation; then :func:`sph.measurement.jump_diagnostics.uniform_stream_depth`.
        A window carrying no more than a critical stream's momentum (a surge passing, or water
        flowing back) gives the critical depth of its discharge.
        """
        n = u.size
        zeros = np.zeros(n)
        q, m = outlet_window(zeros, zeros, u, rho, np.arange(n), 0.0, 1.0,
                             np.empty(OUTLET_WINDOW), particle_mass(self.dx, self.rho0),
                             self.rho0, self._b())
        width = OUTLET_WINDOW * self.dx
        return self._momentum_depth(q / width, m / width, n)

    def _b(self) -> float:
        return self.rho0 * self.c0 * self.c0 / GAMMA

    def _momentum_depth(self, q: float, m: float, n: int) -> float:
        """The uniform stream's depth of discharge q [m^2/s] and momentum flux m [m^3/s^2]
        (0 for an empty window, the critical depth where none carries it)."""
        if n == 0:
            return 0.0
        h = uniform_stream_depth(m, q, self.g)
        return h if math.isfinite(h) else (q * q / self.g) ** (1.0 / 3.0)

    def _spawn_column(self, sim: Simulation, x: float) -> None:
        p = sim.p
        free = np.flatnonzero(p.kind == INACTIVE)
        if free.size < self.rows:
            raise PoolExhaustedError(
                f"sph: the particle pool is empty at t = {sim.t:.4g} s ({free.size} left, a "
                f"column needs {self.rows}); the flume stores more water than planned (tailwater "
                "rising): raise the pool size or lower the tailwater")
        take = free[: self.rows]
        p.kind[take] = INFLOW
        p.x[take] = x
        p.y[take] = self.rows_y
        p.u[take] = self.v1
        p.v[take] = 0.0
        p.rho[take] = self.rows_rho

    # -- bookkeeping ---------------------------------------------------------------------------
    def mass_balance(self, sim: Simulation) -> dict[str, float]:
        """Fluid mass bookkeeping [kg/m] and its relative errors.

        Returns
        -------
        dict
            ``mass_in``, ``mass_out``, ``storage_change`` (fluid mass now minus at start),
            ``mass_balance_error`` = (in - out - storage change) / max(in, 1 particle)
            (particles lost other than through the outlet), ``inflow_error`` = the counted
            inflow relative to rho0 q t minus one (the buffer's accuracy; within one column
            over short times).
        """
        m = sim.s.mass
        n_fluid = int(np.count_nonzero(sim.p.kind == FLUID))
        m_in = m * self.n_in
        m_out = m * self.n_out
        storage = m * (n_fluid - self.n_fluid0)
        expected = self.rho0 * self.discharge * (sim.t - self.t0)
        return {
            "mass_in": m_in,
            "mass_out": m_out,
            "storage_change": storage,
            "mass_balance_error": (m_in - m_out - storage) / max(m_in, m),
            "inflow_error": (m_in / expected - 1.0) if expected > 0 else 0.0,
        }


@dataclass
class TailwaterController:
    """Holds the jump toe at a target by moving the tailwater (what the tailgate does).

    Proportional-integral law on the toe error e = x_toe - x_target [m] (a toe downstream
    of the target needs more tailwater)::

        y_t = y_t0 + kp e + (kp / t_i) int e dt,   clipped to [y_min, y_max]

    On a horizontal bed the toe moves at a speed roughly proportional to the tailwater's
    departure from the conjugate depth, so the toe position integrates the tailwater error
    and the proportional term alone already makes the loop stable; the integral removes the
    offset. The outlet depth answers a change of y_t only after a long wave has crossed the
    reach, so the gains are kept low (kp = 0.1: 1 cm of tailwater per 10 cm of toe error).

    Attributes
    ----------
    boundaries : OpenBoundaries
        The outlet whose tailwater y_t is set.
    x_target : float
        Target toe position [m].
    y_t0 : float
        Initial tailwater [m].
    kp : float
        Proportional gain [m of tailwater per m of toe error].
    t_i : float
        Integral time [s].
    y_min, y_max : float
        Bounds of the tailwater [m].
    t_start : float
        Time [s] before which the tailwater is held at y_t0 and the toe is not fed back
        (the start-up: the initial roller first collapses and reforms, and a PI loop fed
        with that transient overshoots).
    """

    boundaries: OpenBoundaries
    x_target: float
    y_t0: float
    kp: float = 0.1
    t_i: float = 2.0
    y_min: float = 0.0
    y_max: float = math.inf
    integral: float = 0.0
    y_t: float = math.nan
    t_last: float = math.nan
    t_start: float = 0.0

    def __post_init__(self) -> None:
        for name in ("y_t0", "kp", "t_i"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"tailwater controller: {name} = {val!r} must be > 0")
        self.y_t = self.y_t0

    def update(self, t: float, x_toe: float) -> float:
        """Feed the toe measured at time t [s] (NaN: no jump seen, or before t_start: hold);
        returns y_t [m]."""
        if math.isfinite(x_toe) and t >= self.t_start:
            err = x_toe - self.x_target
            step = err * (t - self.t_last) if math.isfinite(self.t_last) else 0.0
            self.t_last = t
            y = self.y_t0 + self.kp * (err + (self.integral + step) / self.t_i)
            if self.y_min <= y <= self.y_max:
                self.integral += step  # no wind-up while the tailwater sits at a bound
            self.y_t = min(max(y, self.y_min), self.y_max)
            self.boundaries.tailwater = self.y_t
        return self.y_t
