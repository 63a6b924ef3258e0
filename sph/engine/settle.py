"""Damped settling: bring a particle set to rest in equilibrium with its walls before t = 0.

Why. A fluid block on the lattice with hydrostatic density is in equilibrium with dynamic
boundary particles (they continue the lattice and carry the hydrostatic pressure), but not
with repulsive walls (Monaghan & Kos 1999, :mod:`sph.engine.repulsive`): next to such a wall the
kernel support of a fluid particle is cut, and the wall force R(y) at the lattice distance
dx/2 (~270 m/s^2 in the 0.5 m tank at dx = 0.05 m) is not the ~150 m/s^2 the cut pressure
support calls for, so the water is thrown off the wall. Its equilibrium lies a stand-off
distance away from the wall (where R balances the pressure; ~1.4 dx at the bed and up to 2h
near the surface, where the pressure vanishes) and is found by letting the water settle.

How. The run is advanced with a linear drag: after every step the velocities are multiplied by
exp(-dt / tau), i.e. dv/dt = a - v / tau. The drag vanishes at rest, so the equilibrium
positions and densities are those of the undamped scheme; it removes kinetic energy from every
mode: modes faster than 1/(2 tau) decay at the rate 1/(2 tau), slower (overdamped) ones at
about omega^2 tau. With tau ~ sqrt(H/g) (H the water depth) the first sloshing mode of a tank
as wide as it is deep (omega^2 ~ pi g / W) is near critical damping. At the end the velocities
are set to zero: the settled state is the start *at rest* of the run that follows (at its own
t = 0, with fresh statistics: build a new Simulation from the returned particles).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np

from reference.errors import InputError
from sph.engine.particles import Particles, hydrostatic_density
from sph.engine.physics import FLUID, REPULSIVE
from sph.engine.simulation import Callback, Domain, Scheme, Simulation


@dataclass(frozen=True)
class Settled:
    """Outcome of :func:`settle` (SI units).

    Attributes
    ----------
    particles : Particles
        The settled state (a copy; sorted by cell, ids kept), velocities zero.
    n_steps : int
        Steps of the settling run.
    wall_time_s : float
        Its wall-clock time [s].
    v_max : float
        Largest fluid speed at the end of settling, before the velocities were zeroed [m/s].
    """

    particles: Particles
    n_steps: int
    wall_time_s: float
    v_max: float


def settle(particles: Particles, scheme: Scheme, domain: Domain, t_settle: float, tau: float,
           threads: int | None = None) -> Settled:
    """Run ``t_settle`` [s] with velocity damping of time constant ``tau`` [s].

    Parameters
    ----------
    particles : Particles
        Initial state; not modified.
    scheme, domain
        As for :class:`sph.engine.simulation.Simulation`.
    t_settle : float
        Settling time [s], > 0; several tau and several periods of the slowest mode to damp.
    tau : float
        Damping time constant [s], > 0.
    threads : int, optional
        Numba threads (default: all).

    Returns
    -------
    Settled
        The settled particles (velocities zeroed) and the cost of settling.

    Raises
    ------
    InputError
        If t_settle or tau is not a positive finite time.
    sph.engine.simulation.SimulationError
        If the settling run fails its health check.
    """
    for name, val in (("t_settle", t_settle), ("tau", tau)):
        if not (math.isfinite(val) and val > 0):
            raise InputError(f"{name} must be a positive time in s, got {val}")
    last = [0.0]

    def damp(sim: Simulation) -> None:
        k = math.exp(-(sim.t - last[0]) / tau)  # exact decay of dv/dt = -v/tau over the step
        last[0] = sim.t
        sim.p.u *= k
        sim.p.v *= k

    # every = 0: fires after every step (and at the start, where it does nothing: dt = 0)
    sim = Simulation(particles.copy(), scheme, domain, callbacks=[Callback(0.0, damp)],
                     threads=threads)
    wall0 = time.perf_counter()
    stats = sim.run(t_settle)
    out = sim.p.copy()
    f = out.kind == FLUID
    v_max = float(np.max(np.hypot(out.u[f], out.v[f]))) if f.any() else 0.0
    out.u[:] = 0.0
    out.v[:] = 0.0
    return Settled(out, stats.n_steps, time.perf_counter() - wall0, v_max)


STRIP_COLUMNS = 10  # width of the stand-off strip in dx: a period of >= 5 cells of h
STRIP_ROWS = 16  # the most rows the stand-off strip holds (standoff's docstring)
STRIP_SETTLE = 10.0  # the strip's settling time in sqrt(depth/g) (standoff's docstring)
_STANDOFFS: dict[tuple[float, Scheme], float] = {}


def standoff(depth: float, scheme: Scheme, threads: int | None = None) -> float:
    """Height [m] of the lowest particle row above a straight repulsive wall, water at rest
    ``depth`` [m] deep, measured by settling.

    Next to a repulsive wall the water stands where the wall force R(y) balances the cut
    pressure support of the lowest rows (module docstring), a distance that depends on the
    bed pressure over A = 0.01 c0^2 / h and on h/dx. It is measured on a periodic strip
    ``STRIP_COLUMNS`` dx wide (the scheme's dx, c0, h, kernel, artificial viscosity and
    density diffusion; no MLS filter, which does not run periodic) over a wall line at y = 0
    with spacing ``scheme.repulsive_spacing`` dx: the lattice, its lowest row at 1.5 dx and
    hydrostatic, is settled for ``STRIP_SETTLE`` sqrt(depth/g) with tau = sqrt(depth/g) and
    the mean height of the lowest row is returned (10 units: the strip has no sloshing mode
    to damp, and 20, the tank's settling, changed the F1 = 4 flume's stand-offs by 0.1 and
    0.2 %; 6 by 2 %). The result is kept for the
    process (the same depth and scheme give the same strip).

    Water deeper than ``STRIP_ROWS`` rows is measured on a coarser strip of that many rows,
    the same c0 and h/dx, and the result scaled by dx over the strip's spacing: at a given
    bed pressure over A, the stand-off in units of dx hardly depends on the rows (measured
    on the F1 = 4 flume's scheme: 2.40 and 2.43 dx under 5 and 10 rows, 1.75 and 1.69 dx
    under 26 and 52), and the strip's cost grows with the cube of its rows.

    Parameters
    ----------
    depth : float
        Water depth [m] (the lattice's rows times dx; at least 3 rows).
    scheme : Scheme
        The scheme of the run whose walls are measured.
    threads : int, optional
        Numba threads.

    Returns
    -------
    float
        Stand-off of the lowest row [m] (dx/2 for a wall the lattice continues).
    """
    key = (float(depth), scheme)
    if key in _STANDOFFS:
        return _STANDOFFS[key]
    rows = round(depth / scheme.dx) if math.isfinite(depth) else 0
    if rows < 3:
        raise InputError(f"standoff: depth = {depth!r} m must hold >= 3 rows of "
                         f"dx = {scheme.dx:g} m")
    if rows > STRIP_ROWS:
        coarse = replace(scheme, dx=scheme.dx * rows / STRIP_ROWS)
        out = standoff(coarse.dx * STRIP_ROWS, coarse, threads) * scheme.dx / coarse.dx
        _STANDOFFS[key] = out
        return out
    dx = scheme.dx
    s = replace(scheme, mls_every=0)
    period = STRIP_COLUMNS * dx
    gx, gy = np.meshgrid((np.arange(STRIP_COLUMNS) + 0.5) * dx, (np.arange(rows) + 1.5) * dx)
    x, y = gx.ravel(), gy.ravel()
    g = -s.gravity[1]
    rho = hydrostatic_density(rows * dx + dx - y, s.rho0, s.c0, g)
    db = s.repulsive_spacing * dx
    nw = round(period / db)
    wx = (np.arange(nw) + 0.5) * period / nw
    n, m = x.size, wx.size
    water = Particles(x, y, np.zeros(n), np.zeros(n), rho, np.full(n, FLUID, np.int8),
                      np.arange(n, dtype=np.int64))
    wall = Particles(wx, np.zeros(m), np.zeros(m), np.zeros(m), np.full(m, s.rho0),
                     np.full(m, REPULSIVE, np.int8), np.arange(n, n + m, dtype=np.int64),
                     np.zeros(m), np.ones(m))
    s = replace(s, repulsive_spacing=(period / nw) / dx)
    dom = Domain(0.0, period, -0.5 * dx, 4.0 * rows * dx, bottom=-0.5 * dx, period_x=period)
    unit = math.sqrt(depth / g)
    st = settle(Particles.concat(water, wall), s, dom, STRIP_SETTLE * unit, unit,
                threads=threads)
    f = st.particles.kind == FLUID
    yf = st.particles.y[f]
    out = float(np.mean(yf[yf < float(np.min(yf)) + 0.5 * dx]))
    _STANDOFFS[key] = out
    return out
