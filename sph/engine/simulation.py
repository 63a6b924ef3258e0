"""A WCSPH run, composed explicitly: particles + scheme + domain -> Simulation -> run().

Time stepping is kick-drift-kick leapfrog with one force evaluation per step (second order
for the conservative forces; Monaghan 2005)::

    v_half = v + dt/2 a(t)          rho_half = rho + dt/2 drho(t)
    x(t+dt) = x + dt (v_half + v_xsph)
    a(t+dt), drho(t+dt) from (x(t+dt), v_half + dt/2 a(t), rho_half + dt/2 drho(t))
    v(t+dt) = v_half + dt/2 a(t+dt) rho(t+dt) = rho_half + dt/2 drho(t+dt)

with the variable step of DualSPHysics (Crespo et al. 2015):
dt = CFL min(min_i sqrt(h/|a_i|), h / (c0 + max_ij |h v_ij.r_ij/(r_ij^2 + eta^2)|)).

The health check is always on: NaN, particles leaving the domain or crossing the bottom,
density outside rho0 (1 +/- max_density_error), dt collapse, and in a closed system the
mechanical energy rising above its running minimum (``check_energy``; docs/sph.md). A failing
run raises :class:`SimulationError` with what, where, when and what to change (every message
names the CFL factor), and keeps its last state.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numba
import numpy as np

from reference.errors import InputError
from sph.engine.integrator import kick, kick_drift, predict, rate_maxima
from sph.engine.kernel import kernel_kind, particle_mass, smoothing_length
from sph.engine.mls import mls_filter
from sph.engine.neighbours import CellGrid, NeighbourSearch, stencil_reach
from sph.engine.particles import Particles
from sph.engine.physics import (
    BOUNDARY,
    FLUID,
    GAMMA,
    INACTIVE,
    REPULSIVE,
    PairInputs,
    PairOutputs,
    PairParams,
    equation_of_state,
    interactions,
    pair_params,
    pressure_terms,
)
from sph.engine.repulsive import repulsive_forces
from sph.engine.sps import CI_BLIN, CS_SMAGORINSKY, add_sps_acceleration, sps_stress_from_gradient
from sph.engine.wall_pressure import extrapolate_wall_pressure

if TYPE_CHECKING:
    from sph.engine.closures import MixingLengthField
    from sph.io.checkpoint import Checkpointer

#: The energy check's tolerance: the mechanical energy of a closed system
#: (:meth:`Simulation._mechanical_energy`) may rise above its running minimum by this fraction
#: of the energy the fluid held at the start above its lowest state (potential energy above
#: the lowest fluid particle, plus kinetic and elastic). Measured every step
#: (docs/validation.md): finished dam breaks at CFL <= 0.4 (a/10, a/20; alpha 0-0.1, c0 5-20x,
#: delta 0 or MLS too) and the still-water tanks rise by 0-1.2e-4 of it, 5e-4 with extrapolated
#: wall pressure; the broken dam breaks (CFL 0.5-0.6) by 0.69-24 %. 0.5 % is 10x above every
#: healthy rise and below every broken one (and below the stability map's own flag, 1 % of the
#: energy a dam break can release: this scale is 1.19-1.22x that).
ENERGY_GROWTH_TOLERANCE = 0.005
#: Steps between evaluations of the energy check: measured cost 0.12-0.42 % of the steps' time
#: (dam breaks at a/40-a/10, one thread); 50 steps are 0.015-0.04 s of a dam break at a/10.
ENERGY_CHECK_EVERY = 50
#: A failure within this many steps of the start is put down to the time step first (the CFL
#: blow-ups of the stability map (CFL 0.6-2.0) fail within 10-250 steps; docs/validation.md).
EARLY_STEPS = 500
#: Side of the neighbour-search cells over h. Cells of h (a 5 x 5 stencil for the support 2h)
#: leave fewer candidates outside the support than cells of 2h (3 x 3): pass 1 of the pair
#: loop scans ~42 instead of ~61 per particle (docs/sph.md: the pair loop -6 to -8 %).
CELL_OVER_H = 1.0


class SimulationError(RuntimeError):
    """A run that failed its health check; ``state`` holds the particles at failure."""

    def __init__(self, message: str, state: Particles | None = None, t: float = math.nan):
        super().__init__(message)
        self.state = state
        self.t = t


@dataclass(frozen=True)
class Scheme:
    """Numerical settings of the WCSPH scheme.

    Attributes
    ----------
    dx : float
        Particle spacing [m]; h and the particle mass follow from it.
    c0 : float
        Speed of sound [m/s] (>= 10 max|v| of the scene keeps density errors near 1 %).
    h_over_dx : float
        Smoothing length over spacing.
    kernel : str
        "wendland" (C2) or "cubic".
    rho0 : float
        Reference density [kg/m^3].
    alpha : float
        Artificial viscosity coefficient.
    delta : float
        Density diffusion coefficient (Molteni & Colagrossi 2009); 0 switches it off.
    eps_xsph : float
        XSPH coefficient.
    nu0 : float
        Laminar kinematic viscosity [m^2/s] (0 = off); adds the viscous dt limit
        0.125 h^2 / nu0.
    sps : bool
        Add the SPS turbulence closure (Dalrymple & Rogers 2006; :mod:`sph.engine.sps`) with
        Smagorinsky Cs = 0.12 and Blin C_I = 0.0066, filter width dx.
    repulsive_spacing : float
        Spacing of repulsive wall particles in units of dx (the P(x) smoothing of Monaghan &
        Kos 1999 uses it).
    mls_every : int
        Apply the MLS density filter (paper eqs. 13-18, :mod:`sph.engine.mls`) every this many
        steps; 0 = off (the default relies on density diffusion instead).
    cfl : float
        Courant factor of the variable dt.
    gravity : tuple of float
        (gx, gy) [m/s^2].
    max_density_error : float
        Health bound on |rho/rho0 - 1| for fluid particles.
    wall_pressure : str
        "continuity": dynamic boundary particles evolve their density by continuity
        (Crespo et al. 2007); "extrapolated": their pressure is that of the fluid around them
        plus the hydrostatic difference (Adami et al. 2012; :mod:`sph.engine.wall_pressure`), which
        does not drift under a fast stream.
    wall_viscosity : float
        Factor on the viscous terms (artificial and laminar) between fluid and wall
        particles (1: unchanged; 0 makes the walls free-slip for them: the bed of Belanger's
        frictionless channel).
    density_diffusion : str
        Form of the density diffusion (coefficient ``delta``): "molteni" (Molteni &
        Colagrossi 2009) or "fourtakas" (Fourtakas et al. 2019: the hydrostatic part of the
        density difference, from ``gravity``, is taken off, so water at rest does not
        diffuse where the kernel is truncated; to first order in p/B).
    wall_delta : float
        Factor on the density diffusion between fluid and wall particles (1: as between
        fluid particles; 0: none, the walls' density follows continuity alone).
    """

    dx: float
    c0: float
    h_over_dx: float = 1.3
    kernel: str = "wendland"
    rho0: float = 1000.0
    alpha: float = 0.01
    delta: float = 0.1
    eps_xsph: float = 0.5
    nu0: float = 0.0
    sps: bool = False
    mls_every: int = 0
    repulsive_spacing: float = 0.5
    cfl: float = 0.2
    gravity: tuple[float, float] = (0.0, -9.81)
    max_density_error: float = 0.1
    wall_pressure: str = "continuity"
    wall_viscosity: float = 1.0
    density_diffusion: str = "molteni"
    wall_delta: float = 1.0

    def __post_init__(self) -> None:
        for name in ("c0", "rho0", "cfl", "max_density_error"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val > 0):
                raise InputError(f"{name} must be a positive finite number, got {val}")
        for name in ("alpha", "delta", "eps_xsph", "nu0", "wall_viscosity", "wall_delta"):
            val = getattr(self, name)
            if not (math.isfinite(val) and val >= 0):
                raise InputError(f"{name} must be >= 0, got {val}")
        kernel_kind(self.kernel)
        if self.density_diffusion not in ("molteni", "fourtakas"):
            raise InputError(f"density_diffusion must be 'molteni' or 'fourtakas', "
                             f"got {self.density_diffusion!r}")
        if self.wall_pressure not in ("continuity", "extrapolated"):
            raise InputError(f"wall_pressure must be 'continuity' or 'extrapolated', "
                             f"got {self.wall_pressure!r}")
        smoothing_length(self.dx, self.h_over_dx)
        if int(self.mls_every) != self.mls_every or self.mls_every < 0:
            raise InputError(f"mls_every must be an integer >= 0, got {self.mls_every}")

    @property
    def h(self) -> float:
        """Smoothing length [m]."""
        return smoothing_length(self.dx, self.h_over_dx)

    @property
    def mass(self) -> float:
        """Particle mass per unit depth [kg/m]."""
        return particle_mass(self.dx, self.rho0)

    @property
    def b(self) -> float:
        """Tait stiffness c0^2 rho0 / gamma [Pa]."""
        return self.c0 * self.c0 * self.rho0 / GAMMA


@dataclass(frozen=True)
class Domain:
    """Box that fluid particles must stay in [m]; the bottom is the lowest wall face.

    With ``period_x`` > 0 the x direction is periodic on [xmin, xmin + period_x).
    """

    xmin: float
    xmax: float
    ymin: float
    ymax: float
    bottom: float
    period_x: float = 0.0

    @property
    def periodic(self) -> bool:
        """Whether x is periodic with period xmax - xmin."""
        return self.period_x > 0.0


@dataclass
class Callback:
    """fn(sim) called every ``every`` seconds of simulated time (and at the start)."""

    every: float
    fn: Callable[[Simulation], None]
    next_t: float = 0.0


class StepBoundary(Protocol):
    """A boundary condition applied every step after the drift (e.g. open boundaries).

    ``start(sim)`` is called once before the first step; ``after_drift(sim, dt)`` after the
    positions moved by dt [s] and before the particles are re-sorted, so it may change
    kinds, positions, velocities and densities (not the array sizes).
    """

    def start(self, sim: Simulation) -> None: ...

    def after_drift(self, sim: Simulation, dt: float) -> None: ...


@dataclass
class RunStats:
    """Cost of a run."""

    n_steps: int = 0
    wall_time_s: float = 0.0
    particle_steps_per_s: float = 0.0
    dt_min: float = math.inf
    dt_max: float = 0.0
    energy_dissipated: float = 0.0
    energy_rise_max: float = 0.0  # largest rise of the mechanical energy over its minimum, J/m


class Simulation:
    """Particles advanced in time by a :class:`Scheme` inside a :class:`Domain`.

    Parameters
    ----------
    particles, scheme, domain
        The state, the numerics and the box.
    callbacks : list of Callback, optional
        Called on their schedules.
    threads : int, optional
        Numba threads for this run (default: all).
    boundaries : list of StepBoundary, optional
        Applied every step (open boundaries: inflow, outflow).
    eddy : MixingLengthField, optional
        A per-particle eddy viscosity (:mod:`sph.engine.closures`), updated after every force
        evaluation from the velocity gradient that evaluation summed, and used, lagged by one
        step, in the next evaluation's laminar term instead of the scheme's uniform ``nu0``.
    check_energy : bool or None
        Stop the run when the mechanical energy (kinetic + potential + elastic of the fluid,
        :meth:`energies`, plus the dynamic walls' elastic energy), evaluated every
        :data:`ENERGY_CHECK_EVERY` steps, rises above its running minimum by more than
        :data:`ENERGY_GROWTH_TOLERANCE` of the energy the fluid held above its lowest state at
        the start (``stats.energy_rise_max`` keeps the largest rise seen). None (default) = on
        where energy cannot legitimately grow: off with step
        boundaries (they bring fluid and its energy in), with repulsive walls (the energy
        stored in their repulsion is not counted) and with a body force along a periodic x
        (it drives the flow, and the wrap makes x-potential energy jump). Set False when a
        callback drives the flow.
    """

    # SPS: the velocity gradient the pair loop sums, shape (n, 4) [1/s]; empty until the
    # first SPS force evaluation allocates it (a class default, so that a run restored from a
    # checkpoint written before the fused SPS loop gets it the same way)
    vgrad: np.ndarray = np.zeros((0, 4))
    # a per-particle eddy viscosity (sph.engine.closures.MixingLengthField) and the viscosity it
    # writes, shape (n,) [m^2/s] (class defaults: a run restored from an older checkpoint)
    eddy: MixingLengthField | None = None
    nu_p: np.ndarray = np.zeros(0)

    def __init__(self, particles: Particles, scheme: Scheme, domain: Domain,
                 callbacks: list[Callback] | None = None, threads: int | None = None,
                 boundaries: list[StepBoundary] | None = None,
                 check_energy: bool | None = None,
                 eddy: MixingLengthField | None = None) -> None:
        self.p = particles
        self.s = scheme
        self.domain = domain
        self.callbacks = list(callbacks or [])
        self.boundaries = list(boundaries or [])
        self.t = 0.0
        # set by a callback that has the run's answer (sph.measurement.stopping): run() returns
        # after the step in which it was set
        self.stop_requested = False
        if threads is not None and threads < 1:
            raise InputError(f"threads must be >= 1, got {threads}")
        # applied around each run() and restored after it (Numba's setting is process-wide)
        self.threads = (numba.get_num_threads() if threads is None
                        else min(threads, numba.config.NUMBA_NUM_THREADS))
        self.kernel = kernel_kind(scheme.kernel)
        # rho0 g / c0^2 of the Fourtakas et al. (2019) density diffusion (0: Molteni's)
        k = scheme.rho0 / scheme.c0**2 if scheme.density_diffusion == "fourtakas" else 0.0
        self.hydro = (k * scheme.gravity[0], k * scheme.gravity[1])
        h = scheme.h
        margin = 4.0 * h
        self.repulsive = bool(np.any(particles.kind == REPULSIVE))
        self.extrapolate_walls = scheme.wall_pressure == "extrapolated"
        if domain.periodic and scheme.mls_every:
            raise InputError("the MLS density filter does not handle periodic domains "
                             "yet: set mls_every = 0 there")
        cell = CELL_OVER_H * h
        if domain.periodic:
            # cells tile the period exactly (no margin) so the stencil can wrap; no cell may
            # appear twice in a stencil row: at least 2 reach + 1 cells
            ncx = int(domain.period_x // cell)
            need = 2 * stencil_reach(2.0 * h, domain.period_x / max(ncx, 1)) + 1
            if ncx < need:
                raise InputError(f"period_x = {domain.period_x} m must hold at least "
                                 f"{need} cells of {cell:.3g} m (= 2.5 times the kernel "
                                 f"support 2h = {2 * h:.3g} m)")
            full = CellGrid.covering(domain.xmin, domain.xmax, domain.ymin - margin,
                                     domain.ymax + margin, cell)
            self.grid = CellGrid(domain.xmin, full.ymin, domain.period_x / ncx, ncx, full.ncy)
        else:
            self.grid = CellGrid.covering(domain.xmin - margin, domain.xmax + margin,
                                          domain.ymin - margin, domain.ymax + margin, cell)
        self.search = NeighbourSearch(self.grid, particles.n)
        n = particles.n
        self.p_arr = np.zeros(n)
        self.pr2 = np.zeros(n)
        self.vol = np.zeros(n)
        self.drho = np.zeros(n)
        self.ax = np.zeros(n)
        self.ay = np.zeros(n)
        self.xu = np.zeros(n)
        self.xv = np.zeros(n)
        self.visc = np.zeros(n)
        self.power = np.zeros(n)
        self.work = np.zeros((n, 8))  # the pair loop's packed neighbour state
        self.u_pred = np.zeros(n)  # end-of-step estimates the second force evaluation uses
        self.v_pred = np.zeros(n)
        self.rho_pred = np.zeros(n)
        self.fluid = particles.kind == FLUID
        self.tau = np.zeros((3, n))  # SPS stress over density: xx, xy, yy [m^2/s^2]
        self.nu_t = np.zeros(n)  # SPS eddy viscosity [m^2/s]
        self.eddy = eddy
        if eddy is not None:  # the first evaluation sees nu0 alone (no gradient yet)
            self.nu_p = np.full(n, scheme.nu0)
        self.masses = np.full(n, scheme.mass)  # the MLS filter takes per-particle masses
        self.rho_filtered = np.zeros(n)
        self.used_shepard = np.zeros(n, np.int8)
        self.stats = RunStats()
        self._rates_ready = False
        off = self.energy_check_off_reason()
        self.check_energy = off is None if check_energy is None else bool(check_energy)
        self._e_min = math.inf  # running minimum of the mechanical energy [J/m] ...
        self._t_e_min = 0.0  # ... and when it was reached [s]
        self._e_scale = math.nan  # energy above the lowest state at the first check [J/m]
        self._dt0 = math.nan  # the first step's dt [s]: the dt-collapse check's reference
        #: a :class:`sph.io.checkpoint.Checkpointer` asked after every step (not pickled with the
        #: simulation: a resumed run attaches its own)
        self.checkpointer: Checkpointer | None = None

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["checkpointer"] = None
        return state

    # -- one force evaluation ---------------------------------------------------------------
    def _sort(self) -> None:
        p = self.p
        # the lagged per-particle viscosity travels with its particle
        extra = (self.nu_p,) if self.eddy is not None else ()
        self.search.sort(p.x, p.y, p.u, p.v, p.rho, p.kind, p.ids, p.nx, p.ny, self.ax,
                         self.ay, self.drho, *extra)
        self.fluid = p.kind == FLUID

    def _pair_params(self, gradient: bool, per_particle_nu: bool) -> PairParams:
        """The pair loop's constants of this scheme and domain."""
        s = self.s
        return pair_params(mass=s.mass, h=s.h, kernel=self.kernel, c0=s.c0, alpha=s.alpha,
                           delta=s.delta, eps_xsph=s.eps_xsph, nu0=s.nu0,
                           period_x=self.domain.period_x, gx=s.gravity[0], gy=s.gravity[1],
                           wall_visc=s.wall_viscosity, wall_delta=s.wall_delta,
                           hydro_x=self.hydro[0], hydro_y=self.hydro[1], gradient=gradient,
                           per_particle_nu=per_particle_nu)

    def _rates(self, u: np.ndarray, v: np.ndarray, rho: np.ndarray) -> None:
        s, p, g = self.s, self.p, self.grid
        equation_of_state(rho, self.p_arr, s.rho0, s.b)
        wall = p.kind == BOUNDARY if self.extrapolate_walls else None
        if wall is not None:
            # wall pressure and density from the fluid (written into this step's arrays and
            # the state, so the walls' own continuity rate below is never used)
            extrapolate_wall_pressure(p.x, p.y, rho, self.p_arr, p.kind, s.h, self.kernel,
                                      s.gravity[0], s.gravity[1], s.rho0, s.b,
                                      self.domain.period_x, self.search.cell_start, g.xmin,
                                      g.ymin, g.cell, g.ncx, g.ncy, self.p_arr, rho)
            p.rho[wall] = rho[wall]
        pressure_terms(rho, self.p_arr, s.mass, self.pr2, self.vol)
        eddy = self.eddy
        gradient = s.sps or eddy is not None
        if gradient and self.vgrad.shape[0] != p.n:
            self.vgrad = np.zeros((p.n, 4))
        interactions(PairInputs(p.x, p.y, u, v, rho, self.pr2, self.vol, p.kind, self.nu_p),
                     self._pair_params(gradient, eddy is not None), self.search.cells(),
                     PairOutputs(self.drho, self.ax, self.ay, self.xu, self.xv, self.visc,
                                 self.power, self.vgrad, self.work))
        if eddy is not None:
            eddy.update(p.x, p.y, rho, p.kind, self.vgrad, s.mass, self.nu_p)
        if self.repulsive:
            self._add_repulsive(self.ax, self.ay)
        if wall is not None:
            self.drho[wall] = 0.0
        if s.sps:
            txx, txy, tyy = self.tau
            period = self.domain.period_x
            sps_stress_from_gradient(self.vgrad, p.kind, s.dx, CS_SMAGORINSKY, CI_BLIN, txx,
                                     txy, tyy, self.nu_t)
            add_sps_acceleration(p.x, p.y, rho, p.kind, s.mass, s.h, self.kernel, period,
                                 self.search.cell_start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy,
                                 txx, txy, tyy, self.ax, self.ay, self.work)

    def _filter_density(self) -> None:
        """MLS density filter on the current (sorted) state; Shepard where MLS is singular."""
        s, p, g = self.s, self.p, self.grid
        mls_filter(p.x, p.y, p.rho, self.masses, s.h, self.kernel, self.search.cell_start,
                   g.xmin, g.ymin, g.cell, g.ncx, g.ncy, p.kind, self.rho_filtered,
                   self.used_shepard)
        p.rho[:] = self.rho_filtered

    def repulsive_accelerations(self) -> tuple[np.ndarray, np.ndarray]:
        """Acceleration [m/s^2] of every particle from the repulsive walls alone, shape (n,)
        each (zero for other kinds and without repulsive walls).

        On the current state with the cell list of the last sort (as :meth:`_rates` uses it);
        times the particle mass, minus its sum is the fluid's load on the walls.
        """
        ax = np.zeros(self.p.n)
        ay = np.zeros(self.p.n)
        if self.repulsive:
            self._add_repulsive(ax, ay)
        return ax, ay

    def _add_repulsive(self, ax: np.ndarray, ay: np.ndarray) -> None:
        """Add the repulsive walls' force per unit mass to `ax`, `ay` [m/s^2] (in place)."""
        p, s, g = self.p, self.s, self.grid
        repulsive_forces(p.x, p.y, p.kind, p.nx, p.ny, s.repulsive_spacing * s.dx, s.h, s.c0,
                         self.domain.period_x, self.search.cell_start, g.xmin, g.ymin, g.cell,
                         g.ncx, g.ncy, ax, ay)

    def pressure(self) -> np.ndarray:
        """Pressure of every particle [Pa] at the current state."""
        out = np.empty(self.p.n)
        equation_of_state(self.p.rho, out, self.s.rho0, self.s.b)
        return out

    def _dt(self) -> float:
        s = self.s
        a2, vmax = rate_maxima(self.ax, self.ay, self.visc)
        amax = math.sqrt(a2)
        dt_f = math.sqrt(s.h / amax) if amax > 0 else math.inf
        dt_cv = s.h / (s.c0 + vmax)
        # the laminar viscous limit needs no CFL factor: 0.125 h^2/nu already includes one
        nu = float(np.max(self.nu_p)) if self.eddy is not None else s.nu0
        nu += float(np.max(self.nu_t)) if s.sps else 0.0
        dt_nu = 0.125 * s.h * s.h / nu if nu > 0 else math.inf
        return min(s.cfl * min(dt_f, dt_cv), dt_nu)

    # -- health -------------------------------------------------------------------------------
    def energy_check_off_reason(self) -> str | None:
        """Why the automatic energy check (``check_energy=None``) is off here; None if on."""
        if self.boundaries:
            return "step boundaries bring fluid and energy in"
        if self.repulsive:
            return "repulsive walls store energy that energies() does not count"
        if self.domain.periodic and self.s.gravity[0] != 0.0:
            return "a body force along the periodic x drives the flow"
        return None

    def _advice(self, other: str, cfl_first: bool) -> str:
        """What to change: ``other`` and lowering the CFL factor, the latter first if asked."""
        cfl = f"lower the CFL factor (now {self.s.cfl:g}, e.g. to {0.5 * self.s.cfl:.3g})"
        return f"{cfl}, or {other}" if cfl_first else f"{other}, or {cfl}"

    def _check(self, dt: float, dt0: float, energy: bool = False) -> None:
        p, d, s = self.p, self.domain, self.s
        f = self.fluid
        where = f"at t = {self.t:.4g} s (step {self.stats.n_steps})"
        # a blow-up within the first steps is the time step's doing: name the CFL first
        early = self.stats.n_steps < EARLY_STEPS
        bad = ~(np.isfinite(p.x) & np.isfinite(p.y) & np.isfinite(p.u) & np.isfinite(p.v)
                & np.isfinite(p.rho))
        if bad.any():
            i = int(np.argmax(bad))
            raise SimulationError(f"sph: NaN/inf in particle {p.ids[i]} {where}; "
                                  + self._advice(f"raise c0 (now {s.c0:.4g} m/s)", True),
                                  p, self.t)
        out = f & ((p.x < d.xmin) | (p.x > d.xmax) | (p.y > d.ymax) | (p.y < d.ymin))
        if out.any():
            i = int(np.argmax(out))
            raise SimulationError(
                f"sph: fluid particle {p.ids[i]} left the domain at ({p.x[i]:.3g}, {p.y[i]:.3g}) m "
                f"{where}; " + self._advice("enlarge the domain", early), p, self.t)
        through = f & (p.y < d.bottom)
        if through.any():
            i = int(np.argmax(through))
            raise SimulationError(
                f"sph: fluid particle {p.ids[i]} crossed the bottom wall at x = {p.x[i]:.3g} m "
                f"{where}; " + self._advice(f"raise c0 (now {s.c0:.4g} m/s) or add boundary "
                                            "layers", early), p, self.t)
        err = np.abs(p.rho[f] / s.rho0 - 1.0)
        if err.size and err.max() > s.max_density_error:
            i = int(np.flatnonzero(f)[np.argmax(err)])
            raise SimulationError(
                f"sph: density of particle {p.ids[i]} at ({p.x[i]:.3g}, {p.y[i]:.3g}) m is "
                f"{p.rho[i]:.1f} kg/m^3, {100 * err.max():.0f} % off rho0 {where}; "
                + self._advice(f"raise c0 (now {s.c0:.4g} m/s) or add viscosity", early),
                p, self.t)
        if dt < 1.0e-3 * dt0:
            raise SimulationError(f"sph: time step collapsed to {dt:.3g} s (from {dt0:.3g} s) "
                                  f"{where}; the flow is blowing up: "
                                  + self._advice("add viscosity", True), p, self.t)
        if energy and self.check_energy:
            self._check_energy(where)

    def _elastic_energy(self, which: np.ndarray) -> float:
        """Elastic energy sum_i m e(rho_i) [J/m] of the particles selected by ``which``."""
        s = self.s
        r = self.p.rho[which] / s.rho0
        e = s.b / s.rho0 * (r ** (GAMMA - 1.0) / (GAMMA - 1.0) + 1.0 / r - GAMMA / (GAMMA - 1.0))
        return s.mass * float(np.sum(e))

    def _mechanical_energy(self) -> float:
        """What the energy check conserves [J/m]: kinetic + potential + elastic energy of the
        fluid (:meth:`energies`) plus the elastic energy of the dynamic wall particles (with
        ``wall_pressure="continuity"``).

        The walls' share matters: where the flow strikes a wall, the wall particles' density
        (continuity) stores energy and gives it back a few steps later; without it the fluid's
        energy rose by up to 2.3 % of the check's scale, step by step, in healthy dam breaks
        (with it: at most 1e-4; docs/validation.md)."""
        e = self.energies()
        # extrapolated wall pressure makes the walls' density a function of the fluid's, not a
        # store (counting it: a 3.5e-3 rise in a healthy dam break at a/10, without: 5e-5)
        walls = (0.0 if self.extrapolate_walls
                 else self._elastic_energy(self.p.kind == BOUNDARY))
        return e["kinetic"] + e["potential"] + e["elastic"] + walls

    def _check_energy(self, where: str) -> None:
        """Stop a closed system whose mechanical energy rose above its running minimum by more
        than ENERGY_GROWTH_TOLERANCE of its initial energy above the lowest state."""
        p, s, f = self.p, self.s, self.fluid
        e = self._mechanical_energy()
        if not math.isfinite(self._e_scale):
            # energy above the lowest state: the fluid's potential energy above its lowest
            # particle (along gravity), plus its kinetic and elastic energy
            gx, gy = s.gravity
            pe = -s.mass * (gx * p.x[f] + gy * p.y[f])
            lowest = float(np.min(pe)) if pe.size else 0.0
            ke = 0.5 * s.mass * float(np.sum(p.u[f] ** 2 + p.v[f] ** 2))
            self._e_scale = (float(np.sum(pe)) - pe.size * lowest + ke
                             + self._elastic_energy(f))
        if e < self._e_min:
            self._e_min, self._t_e_min = e, self.t
        rise = e - self._e_min
        self.stats.energy_rise_max = max(self.stats.energy_rise_max, rise)
        limit = ENERGY_GROWTH_TOLERANCE * self._e_scale
        if self._e_scale > 0.0 and rise > limit:
            speed = np.hypot(p.u, p.v)
            i = int(np.flatnonzero(f)[np.argmax(speed[f])])
            raise SimulationError(
                f"sph: mechanical energy rose {rise:.3g} J/m above its minimum (at t = "
                f"{self._t_e_min:.4g} s), {100 * rise / self._e_scale:.3g} % of the "
                f"{self._e_scale:.3g} J/m the fluid held above its lowest state (limit "
                f"{100 * ENERGY_GROWTH_TOLERANCE:g} %) {where}, fastest particle {p.ids[i]} at "
                f"({p.x[i]:.3g}, {p.y[i]:.3g}) m at {speed[i]:.3g} m/s; nothing drives this "
                f"closed system, so the scheme made the energy: "
                + self._advice(f"raise c0 (now {s.c0:.4g} m/s)", True)
                + " (Simulation(check_energy=False) if a callback does drive it)", p, self.t)

    # -- the loop -----------------------------------------------------------------------------
    def _fire_callbacks(self) -> None:
        for cb in self.callbacks:
            if self.t >= cb.next_t - 1e-12:
                cb.fn(self)
                cb.next_t += cb.every

    def run(self, t_end: float, progress: Callable[[float, float, int, float], None]
            | None = None, check_every: int = 10) -> RunStats:
        """Advance to t_end [s] (or until a callback sets ``stop_requested``); callbacks fire
        on their schedules; returns the run's stats."""
        if not (math.isfinite(t_end) and t_end > self.t):
            raise InputError(f"t_end must be after the current time {self.t} s")
        previous = numba.get_num_threads()
        numba.set_num_threads(self.threads)
        guard = (self.checkpointer.signals() if self.checkpointer is not None
                 else contextlib.nullcontext())
        try:
            with guard:
                return self._run(t_end, progress, check_every)
        finally:
            numba.set_num_threads(previous)

    def _run(self, t_end: float, progress: Callable[[float, float, int, float], None] | None,
             check_every: int) -> RunStats:
        p, st = self.p, self.stats
        wall0 = time.perf_counter()
        if not self._rates_ready:
            for bc in self.boundaries:
                bc.start(self)
            self._sort()
            self._rates(p.u, p.v, p.rho)
            self._rates_ready = True
        if math.isnan(self._dt0):  # a resumed run keeps the reference of its start
            self._dt0 = self._dt()
            if self.check_energy:  # the reference state: the scale and the first minimum
                self._check_energy(f"at t = {self.t:.4g} s (step {st.n_steps})")
        dt0 = self._dt0
        self._fire_callbacks()
        last_report = mark = wall0
        n0 = st.n_steps
        ck = self.checkpointer
        if progress is not None:  # where this run starts (a resumed run: at its checkpoint)
            progress(self.t, t_end, st.n_steps, 0.0)
        while self.t < t_end - 1e-12 and not getattr(self, "stop_requested", False):
            # land exactly on t_end and on the callbacks' times (outputs at their schedule)
            stop = min([t_end] + [cb.next_t for cb in self.callbacks if cb.next_t > self.t])
            dt_cfl = self._dt()
            dt = min(dt_cfl, stop - self.t)
            half = 0.5 * dt
            # kick all (boundary and buffer particles have zero acceleration), drift the fluid
            # and the open-boundary buffers (XSPH is zero for the latter)
            kick_drift(p.x, p.y, p.u, p.v, p.rho, self.ax, self.ay, self.drho, self.xu,
                       self.xv, p.kind, half, dt, self.domain.xmin, self.domain.period_x)
            for bc in self.boundaries:
                try:
                    bc.after_drift(self, dt)
                except RuntimeError as err:  # e.g. the recycling pool ran out
                    raise SimulationError(str(err), p, self.t) from err
            self._sort()
            predict(p.u, p.v, p.rho, self.ax, self.ay, self.drho, half, self.u_pred,
                    self.v_pred, self.rho_pred)
            self._rates(self.u_pred, self.v_pred, self.rho_pred)
            kick(p.u, p.v, p.rho, self.ax, self.ay, self.drho, half)
            self.t += dt
            st.n_steps += 1
            st.dt_min = min(st.dt_min, dt)
            st.dt_max = max(st.dt_max, dt)
            st.energy_dissipated -= dt * float(np.sum(self.power))
            if self.s.mls_every and st.n_steps % self.s.mls_every == 0:
                self._filter_density()
            energy = self.check_energy and st.n_steps % ENERGY_CHECK_EVERY == 0
            if energy or st.n_steps % check_every == 0:
                self._check(dt_cfl, dt0, energy)
            self._fire_callbacks()
            now = time.perf_counter()
            if ck is not None:
                # the wall time so far goes into the checkpoint's stats
                st.wall_time_s += now - mark
                mark = now
                ck.after_step(self)
            if progress is not None and now - last_report > 0.5:
                progress(self.t, t_end, st.n_steps, now - wall0)
                last_report = now
        self._check(dt0, dt0, energy=True)
        st.wall_time_s += time.perf_counter() - mark
        steps = st.n_steps - n0
        n_active = p.n - int(np.count_nonzero(p.kind == INACTIVE))  # the pool costs nothing
        st.particle_steps_per_s = n_active * steps / max(time.perf_counter() - wall0, 1e-12)
        if progress is not None:
            progress(self.t, t_end, st.n_steps, time.perf_counter() - wall0)
        return st

    # -- diagnostics --------------------------------------------------------------------------
    def energies(self) -> dict[str, float]:
        """Energies of the fluid per unit depth [J/m]: kinetic, potential, elastic, and the
        viscous dissipation so far.

        The elastic (compression) energy of the Tait fluid is sum_i m e(rho_i) with
        e(rho) = B/rho0 ((rho/rho0)^(gamma-1)/(gamma-1) + rho0/rho - gamma/(gamma-1)), the
        integral of p/rho^2 d rho from rho0 (zero at rest density).
        """
        p, s = self.p, self.s
        f = self.fluid
        ke = 0.5 * s.mass * float(np.sum(p.u[f] ** 2 + p.v[f] ** 2))
        pe = -s.mass * (s.gravity[1] * float(np.sum(p.y[f])) + s.gravity[0]
                        * float(np.sum(p.x[f])))
        r = p.rho[f] / s.rho0
        e = s.b / s.rho0 * (r ** (GAMMA - 1.0) / (GAMMA - 1.0) + 1.0 / r - GAMMA / (GAMMA - 1.0))
        return {"kinetic": ke, "potential": pe, "elastic": s.mass * float(np.sum(e)),
                "dissipated": self.stats.energy_dissipated}
