"""Still water in a tank: the hydrostatic test of the engine (SI units, per unit depth).

Water of depth H fills a tank of width W; at rest it must stay at rest, with the pressure at
the bottom close to rho0 g H. c0 follows the Mach rule with the velocity scale sqrt(2 g H)
(the speed a disturbance of the free surface can reach).

With dynamic boundary particles the hydrostatic lattice is the initial state. With repulsive
walls (Monaghan & Kos 1999) it is not an equilibrium (:mod:`sph.engine.settle`): the water is first
settled with velocity damping, for ``settle_time`` with the time constant ``settle_tau`` (both
in units of sqrt(H/g)), and the test starts from that state at rest.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from reference.errors import InputError
from sph.engine.particles import Particles, box_walls, fluid_block, repulsive_box
from sph.engine.physics import FLUID
from sph.engine.settle import settle
from sph.engine.simulation import Callback, Domain, Scheme, Simulation

# Settling of the repulsive-wall tank, in units of sqrt(H/g) (0.226 s for H = 0.5 m): tau of
# about one unit damps the first sloshing mode near critically (sph.engine.settle); 20 units let the
# water find its stand-off from the walls (measured at dx = 0.05 m: the largest speed while
# settling falls from 12 % of sqrt(gH) at 5 units to 1-3 % from 10 units on).
SETTLE_TIME_REPULSIVE = 20.0
SETTLE_TAU = 1.0
# Artificial viscosity. Repulsive walls exert no viscous force (the pair loop skips them), and
# the cut kernel support next to a side wall leaves the fluid there ~20 % short of the
# pressure support it needs against gravity (measured at dx = 0.05 m: -2.1 m/s^2 relative to
# the interior on the lattice), which drives a circulation along the walls. alpha = 0.01 does
# not damp it (the noise grows from 2 % to 6 % of sqrt(gH) over 4 s at dx = 0.05 m, to 19 %
# at 0.025 m); alpha = 0.1, the upper end of the usual 0.01-0.1, does (docs/sph.md).
ALPHA_DYNAMIC = 0.01
ALPHA_REPULSIVE = 0.1


@dataclass(frozen=True)
class HydrostaticTank:
    """Tank of width ``width`` [m] holding water ``depth`` [m] deep, spacing ``dx`` [m]."""

    width: float = 1.0
    depth: float = 0.5
    dx: float = 0.025
    alpha: float | None = None  # None: ALPHA_DYNAMIC or ALPHA_REPULSIVE
    delta: float = 0.1
    kernel: str = "wendland"
    mls_every: int = 0
    boundary: str = "dynamic"  # or "repulsive" (Monaghan & Kos 1999), settled first
    g: float = 9.81
    settle_time: float | None = None  # [sqrt(H/g)]; None: SETTLE_TIME_REPULSIVE or 0 (dynamic)
    settle_tau: float = SETTLE_TAU  # [sqrt(H/g)]

    def __post_init__(self) -> None:
        for name in ("width", "depth", "dx"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"{name} must be a positive length in m, got {val}")
        if self.boundary not in ("dynamic", "repulsive"):
            raise InputError(f"boundary must be dynamic or repulsive, got "
                             f"{self.boundary!r}")
        if self.settle_time is not None and not (math.isfinite(self.settle_time)
                                                 and self.settle_time >= 0):
            raise InputError(f"settle_time must be >= 0 (units of sqrt(H/g)), got "
                             f"{self.settle_time}")
        if not (math.isfinite(self.settle_tau) and self.settle_tau > 0):
            raise InputError(f"settle_tau must be > 0 (units of sqrt(H/g)), got "
                             f"{self.settle_tau}")
        if self.dx > self.depth / 8:
            raise InputError(f"dx = {self.dx} m leaves fewer than 8 particles over the "
                             f"depth {self.depth} m")

    @property
    def c0(self) -> float:
        """Speed of sound [m/s]: 10 sqrt(2 g H)."""
        return 10.0 * math.sqrt(2.0 * self.g * self.depth)

    @property
    def artificial_viscosity(self) -> float:
        """Monaghan's alpha: ``alpha``, or the default of the boundary type."""
        if self.alpha is not None:
            return self.alpha
        return ALPHA_REPULSIVE if self.boundary == "repulsive" else ALPHA_DYNAMIC

    @property
    def settling(self) -> tuple[float, float]:
        """Settling time and damping time constant [s] (time 0: no settling)."""
        unit = math.sqrt(self.depth / self.g)
        t = self.settle_time
        if t is None:
            t = SETTLE_TIME_REPULSIVE if self.boundary == "repulsive" else 0.0
        return t * unit, self.settle_tau * unit

    def build(self) -> tuple[Particles, Scheme, Domain]:
        """Particles, scheme and domain of the tank."""
        s = Scheme(dx=self.dx, c0=self.c0, kernel=self.kernel,
                   alpha=self.artificial_viscosity,
                   delta=self.delta, mls_every=self.mls_every, gravity=(0.0, -self.g))
        water = fluid_block(0.0, 0.0, self.width, self.depth, self.dx, s.rho0, s.c0, self.g)
        if self.boundary == "dynamic":
            walls = box_walls(0.0, self.width, 0.0, 1.5 * self.depth, self.dx, s.rho0, s.c0,
                              self.g, surface=lambda x: np.full_like(x, self.depth))
        else:
            walls = repulsive_box(0.0, self.width, 0.0, 1.5 * self.depth, self.dx, s.rho0,
                                  s.repulsive_spacing)
        dom = Domain(-0.5 * self.dx, self.width + 0.5 * self.dx, -0.5 * self.dx,
                     3.0 * self.depth, bottom=-0.5 * self.dx)
        return Particles.concat(water, walls), s, dom


def bottom_pressure(sim: Simulation, tank: HydrostaticTank) -> float:
    """Mean pressure [Pa] of the fluid particles in the lowest particle row, plus rho0 g dx/2:
    the pressure at the base of the fluid (the row's particles stand for the layer dx thick
    around them). With dynamic boundaries that base is the bed; repulsive walls hold it a
    stand-off distance above the wall line, and their force, which reaches 2h into the fluid,
    carries part of the weight of the rows above the lowest directly (docs/sph.md)."""
    p = sim.pressure()
    f = sim.p.kind == FLUID
    row = f & (sim.p.y < float(np.min(sim.p.y[f])) + 0.5 * tank.dx)
    return float(np.mean(p[row])) + sim.s.rho0 * tank.g * 0.5 * tank.dx


def wall_load(sim: Simulation, width: float) -> float:
    """Vertical force of the repulsive walls on the fluid per unit bed length [Pa]: the bed
    pressure the wall feels; at rest it carries the weight, rho0 g H for water of depth H."""
    _, ay = sim.repulsive_accelerations()
    return sim.s.mass * float(np.sum(ay[sim.p.kind == FLUID])) / width


def run_tank(tank: HydrostaticTank, t_end: float = 2.0, threads: int | None = None,
             progress: Any = None, sample_every: float = 0.05) -> dict[str, float]:
    """Run the tank at rest (after settling, with repulsive walls) and report the velocity
    noise and the bottom pressure.

    Returns
    -------
    dict
        ``v_max`` [m/s] (largest fluid speed at t_end), ``v_rms`` [m/s], ``v_max_over_c`` (in
        units of sqrt(g H)), ``v_peak_over_c`` (the largest speed sampled every
        ``sample_every`` s over the run, same units), ``p_bottom`` [Pa] and
        ``p_bottom_error`` (relative to rho0 g H), ``surface_drop`` [m] (settling of the top
        row over the run), cost figures; with repulsive walls also ``wall_load_error``
        (:func:`wall_load` relative to rho0 g H), ``settle_time_s``, ``settle_wall_time_s``,
        ``settle_v_max_over_c`` (speed left at the end of settling) and ``settle_rise`` [m]
        (rise of the top row while settling: the water stands off the walls).
    """
    particles, scheme, domain = tank.build()
    c_ref = math.sqrt(tank.g * tank.depth)
    out: dict[str, float] = {}
    t_settle, tau = tank.settling
    if t_settle > 0:
        top_lattice = float(np.max(particles.y[particles.kind == FLUID]))
        st = settle(particles, scheme, domain, t_settle, tau, threads=threads)
        particles = st.particles
        out |= {"settle_time_s": t_settle, "settle_wall_time_s": st.wall_time_s,
                "settle_v_max_over_c": st.v_max / c_ref,
                "settle_rise": float(np.max(particles.y[particles.kind == FLUID])) - top_lattice}
    peak = [0.0]

    def track(sim: Simulation) -> None:
        f = sim.p.kind == FLUID
        peak[0] = max(peak[0], float(np.max(np.hypot(sim.p.u[f], sim.p.v[f]))))

    sim = Simulation(particles, scheme, domain, callbacks=[Callback(sample_every, track)],
                     threads=threads)
    top0 = float(np.max(sim.p.y[sim.p.kind == FLUID]))
    stats = sim.run(t_end, progress=progress)
    f = sim.p.kind == FLUID
    speed = np.hypot(sim.p.u[f], sim.p.v[f])
    pb = bottom_pressure(sim, tank)
    ref = scheme.rho0 * tank.g * tank.depth
    if tank.boundary == "repulsive":
        out["wall_load_error"] = wall_load(sim, tank.width) / ref - 1.0
    return out | {
        "v_max": float(speed.max()), "v_rms": float(np.sqrt(np.mean(speed**2))),
        "v_max_over_c": float(speed.max() / c_ref), "v_peak_over_c": peak[0] / c_ref,
        "p_bottom": pb, "p_bottom_error": pb / ref - 1.0,
        "surface_drop": top0 - float(np.max(sim.p.y[f])),
        "n_particles": particles.n, "n_steps": stats.n_steps,
        "wall_time_s": stats.wall_time_s, "particle_steps_per_s": stats.particle_steps_per_s}
