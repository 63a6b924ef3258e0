"""The dam-break benchmark: a water column a wide and 2a high released in a dry tank.

Martin & Moyce (1952) measured the surge front x_front(t); in their scaling Z = x_front/a
against T = t sqrt(2 g / a). The tank here is 5a long and 3a high (the front reaches Z = 4.1
at T = 3.3, the last measured point, before meeting the far wall near Z = 5).

c0 follows the Mach-number rule c0 = 10 max|v| with max|v| the Ritter front speed
2 sqrt(g 2a) of the column (the fastest the flow gets before it hits the wall).

Walls are dynamic boundary particles, or repulsive walls (Monaghan & Kos 1999, paper eq. 20).
The hydrostatic lattice column is not in equilibrium with repulsive walls (:mod:`sph.engine.settle`:
released as it is, its bottom rows are thrown up by a wall force ~6x their load), so with them
the column is first settled at rest behind a repulsive gate at x = a, which is then removed:
the release at t = 0 is that of a column at rest, as in the experiment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from reference.errors import InputError
from sph.engine.closures import closure_named
from sph.engine.particles import Particles, box_walls, fluid_block, repulsive_box, repulsive_line
from sph.engine.physics import FLUID
from sph.engine.resources import ParticleEstimate, check_memory
from sph.engine.settle import settle
from sph.engine.simulation import Callback, Domain, Scheme, Simulation
from sph.io.checkpoint import advance, restore

if TYPE_CHECKING:
    from sph.io.checkpoint import Checkpointer

TANK_LENGTH = 5.0  # in units of a
VISCOSITY_MODELS = ("artificial", "sps")
BOUNDARIES = ("dynamic", "repulsive")
# Settling of the column behind the gate (repulsive walls), in units of sqrt(2a/g) (0.45 s for
# a = 1 m): the damping time of the tank (sph.scenarios.tank, one unit of sqrt(H/g) with H the water
# depth) and 6 units, enough to remove the start-up impulse of the walls (it decays as
# exp(-t/tau)); the column need not be as quiet as the still-water test, it is released.
SETTLE_TIME_REPULSIVE = 6.0
SETTLE_TAU = 1.0
NU_WATER = 1.0e-6  # m^2/s, kinematic viscosity of water at 20 C
TANK_HEIGHT = 3.0


@dataclass(frozen=True)
class DamBreak:
    """Scene and numerics of the dam break.

    Attributes
    ----------
    a : float
        Column width [m] (height 2a).
    dx : float
        Particle spacing [m]; must be at most a/10.
    t_end : float
        Simulated time [s]; default the time of Martin & Moyce's last point (T = 3.4).
    alpha, delta, cfl, kernel, h_over_dx
        Scheme settings (:class:`sph.engine.simulation.Scheme`).
    viscosity : str
        "artificial" (Monaghan, coefficient ``alpha``) or "sps" (laminar water viscosity
        1e-6 m^2/s plus the SPS closure of Dalrymple & Rogers 2006, no artificial viscosity).
    g : float
        Gravity [m/s^2].
    boundary : str
        "dynamic" (boundary particles, Crespo et al. 2007) or "repulsive" (Monaghan & Kos
        1999; the column settled behind a gate first). Repulsive walls exert no shear: with
        "sps" the wall is free-slip as with the artificial viscosity.
    settle_time, settle_tau : float
        Settling time and damping time constant with repulsive walls [units of sqrt(2a/g)].
    mls_every : int
        MLS density filter (paper eqs. 13-18, :mod:`sph.engine.mls`) every this many steps; 0: off.
    """

    a: float = 1.0
    dx: float = 0.05
    t_end: float | None = None
    alpha: float = 0.01
    delta: float = 0.1
    cfl: float = 0.2
    kernel: str = "wendland"
    h_over_dx: float = 1.3
    viscosity: str = "artificial"
    g: float = 9.81
    boundary: str = "dynamic"
    settle_time: float = SETTLE_TIME_REPULSIVE
    settle_tau: float = SETTLE_TAU
    mls_every: int = 0

    def __post_init__(self) -> None:
        if self.viscosity not in VISCOSITY_MODELS:
            raise InputError(f"viscosity must be one of {', '.join(VISCOSITY_MODELS)}, "
                             f"got {self.viscosity!r}")
        if self.boundary not in BOUNDARIES:
            raise InputError(f"boundary must be one of {', '.join(BOUNDARIES)}, got "
                             f"{self.boundary!r}")
        for name in ("settle_time", "settle_tau"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"{name} must be > 0 (units of sqrt(2a/g)), got {val}")
        if not (math.isfinite(self.a) and self.a > 0):
            raise InputError(f"a must be a positive column width in m, got {self.a}")
        if not (math.isfinite(self.dx) and self.dx > 0):
            raise InputError(f"dx must be a positive spacing in m, got {self.dx}")
        if self.dx > self.a / 10 * (1 + 1e-9):
            raise InputError(
                f"dx = {self.dx} m is too coarse for a = {self.a} m: use dx <= a/10 = "
                f"{self.a / 10:g} m (fewer than 10 particles across the column)")
        if self.t_end is not None and not (math.isfinite(self.t_end) and self.t_end > 0):
            raise InputError(f"t_end must be a positive time in s, got {self.t_end}")
        self.scheme()  # the scheme's own checks (mls_every, kernel, ...)

    @property
    def c0(self) -> float:
        """Speed of sound [m/s]: 10 x the Ritter front speed 2 sqrt(2 g a)."""
        return 10.0 * 2.0 * math.sqrt(2.0 * self.g * self.a)

    @property
    def end_time(self) -> float:
        """Simulated time [s]."""
        return self.t_end if self.t_end is not None else 3.4 * math.sqrt(self.a / (2 * self.g))

    def scheme(self) -> Scheme:
        """The WCSPH scheme of this scene (its viscous terms from :mod:`sph.engine.closures`)."""
        terms = closure_named(self.viscosity, alpha=self.alpha, nu=NU_WATER).terms(0.0)
        return Scheme(dx=self.dx, c0=self.c0, h_over_dx=self.h_over_dx, kernel=self.kernel,
                      alpha=terms.alpha, nu0=terms.nu0, sps=terms.sps,
                      delta=self.delta, cfl=self.cfl, mls_every=self.mls_every,
                      gravity=(0.0, -self.g))

    @property
    def settling(self) -> tuple[float, float]:
        """Settling time and damping time constant [s] (repulsive walls)."""
        unit = math.sqrt(2.0 * self.a / self.g)
        return self.settle_time * unit, self.settle_tau * unit

    def particle_estimate(self) -> ParticleEstimate:
        """Particles :meth:`build` makes, from the geometry (no arrays): the column's lattice
        and the tank's walls (``box_walls``: three layers, corners filled; or the repulsive
        lines at their spacing, the settling gate included)."""
        a, dx = self.a, self.dx
        column = float(round(a / dx)) * float(round(2 * a / dx))
        if self.boundary == "dynamic":
            layers = 3
            nx, ny = round(TANK_LENGTH * a / dx), round(TANK_HEIGHT * a / dx)
            walls = float((nx + 2 * layers) * (ny + layers) - nx * ny)
        else:
            # three walls and the gate, each line with both end points
            walls = ((TANK_LENGTH + 3 * TANK_HEIGHT) * a / (self.scheme().repulsive_spacing * dx)
                     + 4.0)
        return ParticleEstimate(area=column, line=walls, dx=dx)

    def check_resources(self, what: str = "SPH dam break") -> None:
        """Refuse (InputError) a dam break whose particles would not fit in memory."""
        check_memory(self.particle_estimate(), what, lambda d: (
            f"use --dx >= {d:.2g} m, or a narrower column --a (the tank is {TANK_LENGTH:g} a "
            f"x {TANK_HEIGHT:g} a; dx <= a/10)"))

    def build(self, gate: bool = False) -> tuple[Particles, Scheme, Domain]:
        """Particles (column + tank walls), scheme and domain.

        With ``gate`` (repulsive walls only) a repulsive gate at x = a, facing the column, is
        appended as the last particles (ids from n_without_gate on).

        Raises
        ------
        InputError
            If the particles would not fit in memory (:meth:`check_resources`).
        """
        self.check_resources()
        a, dx = self.a, self.dx
        s = self.scheme()
        col = fluid_block(0.0, 0.0, a, 2 * a, dx, s.rho0, s.c0, self.g)
        parts = [col]
        if self.boundary == "dynamic":
            if gate:
                raise InputError("the gate is a repulsive wall: boundary='repulsive'")
            parts.append(box_walls(0.0, TANK_LENGTH * a, 0.0, TANK_HEIGHT * a, dx, s.rho0, s.c0,
                                   self.g, layers=3,
                                   surface=lambda x: np.where(x < a, 2 * a, 0.0)))
        else:
            parts.append(repulsive_box(0.0, TANK_LENGTH * a, 0.0, TANK_HEIGHT * a, dx, s.rho0,
                                       s.repulsive_spacing))
            if gate:  # drawn upwards, so its normal (to the left) points to -x, at the column
                parts.append(repulsive_line(a, 0.0, a, TANK_HEIGHT * a, dx, s.rho0,
                                            s.repulsive_spacing))
        dom = Domain(xmin=-0.5 * dx, xmax=TANK_LENGTH * a + 0.5 * dx, ymin=-0.5 * dx,
                     ymax=TANK_HEIGHT * a + 2 * a, bottom=-0.5 * dx)
        return Particles.concat(*parts), s, dom

    def initial_state(self, threads: int | None = None) -> tuple[Particles, Scheme, Domain,
                                                                 float]:
        """The state released at t = 0 and the wall time of settling [s] (0: none).

        Dynamic walls: :meth:`build`. Repulsive walls: the column settled behind the gate
        (:func:`sph.engine.settle.settle`), the gate then removed.
        """
        if self.boundary == "dynamic":
            return *self.build(), 0.0
        without_gate = self.build()[0].n
        particles, scheme, domain = self.build(gate=True)
        t_settle, tau = self.settling
        st = settle(particles, scheme, domain, t_settle, tau, threads=threads)
        return (st.particles.subset(st.particles.ids < without_gate), scheme, domain,
                st.wall_time_s)


def front_position(sim: Simulation) -> float:
    """Surge front [m]: the largest x of a fluid particle plus half a spacing (the particle
    stands for a cell dx wide)."""
    f = sim.p.kind == FLUID
    return float(np.max(sim.p.x[f])) + 0.5 * sim.s.dx


@dataclass
class DamBreakResult:
    """Outcome of :func:`run_dambreak` (SI units)."""

    scene: DamBreak
    n_particles: int
    n_fluid: int
    n_steps: int
    t_end: float
    wall_time_s: float
    particle_steps_per_s: float
    threads: int
    front: list[tuple[float, float]]
    energy: list[dict[str, float]] = field(default_factory=list)
    settle_wall_time_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"a": self.scene.a, "dx": self.scene.dx, "boundary": self.scene.boundary,
                "settle_wall_time_s": self.settle_wall_time_s, "n_particles": self.n_particles,
                "n_fluid": self.n_fluid, "n_steps": self.n_steps, "t_end": self.t_end,
                "wall_time_s": self.wall_time_s,
                "particle_steps_per_s": self.particle_steps_per_s, "threads": self.threads,
                "front": [list(f) for f in self.front], "energy": self.energy}


class DamBreakSampler:
    """Callback: the surge front and the energy budget at every call (picklable, so it
    travels in a checkpoint)."""

    def __init__(self) -> None:
        self.front: list[tuple[float, float]] = []
        self.energy: list[dict[str, float]] = []

    def __call__(self, sim: Simulation) -> None:
        self.front.append((sim.t, front_position(sim)))
        self.energy.append({"t": sim.t, **sim.energies()})


def run_dambreak(scene: DamBreak, threads: int | None = None, sample_every: float = 0.01,
                 progress: Any = None, callbacks: list[Callback] | None = None,
                 checkpoint: Checkpointer | None = None, resume: str | Path | None = None,
                 t_end: float | None = None) -> DamBreakResult:
    """Run the dam break, sampling the front and the energy budget every ``sample_every`` s
    (after settling the column, with repulsive walls: :meth:`DamBreak.initial_state`).

    Parameters
    ----------
    scene : DamBreak
        The dam break (ignored with `resume`: the checkpoint's scene runs).
    threads : int, optional
        Numba threads (with `resume`, default: the checkpoint's).
    sample_every : float
        Sampling interval of the front and the energies [s].
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s) of :meth:`Simulation.run`.
    callbacks : list of Callback, optional
        More callbacks (e.g. snapshots); with `resume` the checkpoint's are kept instead.
    checkpoint : Checkpointer, optional
        Writes checkpoints on its schedules, on SIGINT/SIGTERM and at the end.
    resume : str or Path, optional
        A folder holding a dam-break checkpoint: continue that run.
    t_end : float, optional
        End time [s] (default: the scene's; with `resume` a later time extends the run).
    """
    if resume is not None:
        got = restore(resume, "dambreak", threads)
        sim, scene = got.sim, got.state["scene"]
        sampler, settle_wall = got.state["sampler"], got.state["settle_wall"]
    else:
        particles, scheme, domain, settle_wall = scene.initial_state(threads=threads)
        sampler = DamBreakSampler()
        sim = Simulation(particles, scheme, domain,
                         callbacks=[Callback(sample_every, sampler), *(callbacks or [])],
                         threads=threads)
    end = scene.end_time if t_end is None else float(t_end)
    advance(sim, end, progress, checkpoint,
            {"scene": scene, "sampler": sampler, "settle_wall": settle_wall})
    stats = sim.stats
    return DamBreakResult(scene, sim.p.n, sim.p.n_fluid, stats.n_steps, sim.t,
                          stats.wall_time_s, stats.particle_steps_per_s, sim.threads,
                          sampler.front, sampler.energy, settle_wall)
