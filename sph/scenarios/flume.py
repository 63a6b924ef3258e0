"""The hydraulic-jump flume in SPH: bed, gate, open ends, a jump in place (SI, per unit width).

The flume is no larger than the jump needs (the domain is sized from the inflow, Belanger's
y2 and the jump length, not from a laboratory channel's length)::

    x = -c dx .. 0          inflow buffer under the gate lip (c columns, depth y1, velocity V1)
    x = 0                   inlet section = gate (a plate of boundary particles above y1)
    x = 0 .. x_toe          supercritical reach (default max(8 y1, y2))
    x_toe .. x_toe + L_j    the jump (L_j: Silvester's length, reference.hydraulics)
    .. x_out                a downstream reach of one y2 where y2 is measured
    x_out .. x_end          outflow buffer (4 dx >= 2h), velocity q / y_t

The bed is a polyline of dynamic boundary particles (:func:`sph.engine.walls.polyline_walls`), or
a line of repulsive ones (the source paper's walls; :meth:`Flume.build`): the smooth upstream
bed at z = 0 and, where the scene has one, the corrugated segment whose crests are level with
it (the source paper's set-up). The run starts from the 1D model's solution
(:func:`reference.swe1d.jump.solve_jump_swe1d`, the jump already in place at x_toe on the
smooth bed) filled down to the local bed, with u = q / local depth and hydrostatic density,
so SPH reaches its steady state in fewer flow-through times.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np
from scipy.interpolate import griddata
from scipy.ndimage import median_filter

from reference import measurement as jm
from reference.bed import SHAPES
from reference.errors import InputError
from reference.hydraulics import (
    belanger,
    conjugate_depth_downstream,
    froude_number,
    jump_length,
    roller_length,
)
from reference.scene import WALL_DISTANCES
from reference.swe1d.jump import JumpScene, solve_jump_swe1d
from sph.engine.closures import CLOSURES, Closure, MixingLength, MixingLengthField, closure_named
from sph.engine.particles import Particles, hydrostatic_density, repulsive_line, repulsive_polyline
from sph.engine.physics import BOUNDARY, FLUID, INACTIVE, INFLOW, OUTFLOW, REPULSIVE
from sph.engine.repulsive import offset_polyline
from sph.engine.resources import ParticleEstimate, bed_extras, check_memory
from sph.engine.settle import standoff
from sph.engine.simulation import Callback, Domain, Scheme, Simulation
from sph.engine.walls import distance_to_polyline, polyline_walls
from sph.io.checkpoint import advance, restore
from sph.measurement import jump_diagnostics as jd
from sph.measurement.stopping import FIXED, SteadyStop, StopState
from sph.scenarios.open_boundary import OUTLET_DEPTHS, OpenBoundaries, TailwaterController

if TYPE_CHECKING:
    from reference.scene import Case
    from sph.io.checkpoint import Checkpointer

BUFFER_COLUMNS = 4  # inflow buffer width in dx (>= 3 covers 2h = 2.6 dx)
OUTFLOW_COLUMNS = 4  # outflow buffer length in dx
WALL_LAYERS = 3
# Toe-to-outlet reach on a corrugated bed, in Silvester's smooth-bed jump lengths (plus y2).
# The mean surface's rise ends within 0.35 m (0.12 L_j) of the toe at 5 and 11 particles per
# y1 (docs/flume.md, "The corrugated beds' domain"): with half of L_j the y2 section (one y2
# before the outlet) lies 1.1 m, three rise lengths, past it. The bed's drag goes on lowering
# the surface past the jump, so a longer reach adds the friction loss of more channel to the
# outlet's tailwater, not to the jump's y2; y2 moved by 1.5 % (5 per y1, inside its 3.8 %
# std) and 0.1 % (11 per y1) from the full reach, for a third fewer particles
CORRUGATED_REACH = 0.5
CORRUGATED_SHAPES = tuple(s for s in SHAPES if s != "smooth")
VISCOSITIES = CLOSURES  # Flume.viscosity (sph.engine.closures)
BOUNDARIES = ("dynamic", "repulsive")  # Flume.boundary
EDDY_ON_A_BED = (
    "flume: viscosity = 'eddy' on a corrugated or profiled bed is not validated: at 10 "
    "particles per y1 it braked the stream over the troughs and drove the jump to the gate "
    "(docs/flume.md, 'The eddy-viscosity closure'); the corrugated scenes use 'sps' or "
    "'artificial'")


class BedShape(Protocol):
    """What the flume needs of a bed (:class:`reference.bed.Bed` provides it)."""

    def elevation(self, x: np.ndarray) -> np.ndarray: ...

    def profile(self, x0: float, x1: float, max_spacing: float) -> np.ndarray: ...


@dataclass(frozen=True)
class Flume:
    """A jump flume for SPH: inflow, tailwater, bed and numerics.

    Attributes
    ----------
    y1, v1 : float
        Inflow depth [m] and velocity [m/s] (supercritical).
    dx : float
        Particle spacing [m]; y1 is rounded to a whole number of rows.
    tailwater : float or None
        Tailwater depth y_t [m] held at the outlet; None: Belanger's y2.
    bed : BedShape or None
        Corrugated bed (elevation relative to the upstream bed, crests at 0); None: smooth.
    x_toe : float or None
        Initial (and, with ``hold_toe``, target) toe position [m]; default max(8 y1, y2).
    reach_down : float or None
        Toe to outlet [m]; default L_j + y2 on a smooth or profiled bed,
        ``CORRUGATED_REACH`` L_j + y2 on a corrugated one (L_j: Silvester's smooth-bed
        length), where the jump is shorter and y2 is measured just past it.
    hold_toe : bool
        Run the tailwater controller (:class:`TailwaterController`) to hold the toe at x_toe.
    c0_over_v1 : float
        Speed of sound over V1 (the Mach rule: V1 is the largest speed in the flume).
    alpha, delta, cfl : float
        Artificial viscosity, density diffusion and Courant factor (:class:`Scheme`).
    eps_xsph : float
        XSPH coefficient (paper eq. 9 uses 0.5). Off by default in the flume: with 0.5,
        every run at 5 and 10 particles per y1 stopped at t = 1.3-2.4 s with particles
        clumped near the bed under the roller (docs/flume.md); with 0 the same run went to
        3 s with densities within 1.7 % of rho0.
    mls_every : int
        MLS density filter (paper eqs. 13-18) every this many steps; 0 = off.
    wall_pressure : str
        "continuity" (the engine's dynamic boundaries) or "extrapolated" (Adami et al. 2012;
        :mod:`sph.engine.wall_pressure`). Under the supercritical stream the continuity density of
        the bed drifts (+2.7 % in 0.3 s at 5 particles per y1) and lifts the stream; the
        extrapolated wall does not drift, but let a particle through the bed under the toe
        at t = 0.34 s in the same flume, so it is not the default.
    wall_viscosity : float
        Factor on the artificial and laminar viscosity of fluid-wall pairs
        (:class:`Scheme`; the SPS stress is not scaled). 0 by default: a free-slip bed, the
        frictionless channel of Belanger's balance. With 1 the
        wall term (alpha h c0 / 8 ~ 650 times water's viscosity at 10 particles per y1)
        slowed the bottom rows of the 4 m/s stream to 2.6 m/s within 1 m (docs/flume.md).
    density_diffusion, wall_delta : str, float
        Form of the density diffusion and its factor across fluid-wall pairs
        (:class:`Scheme`). Fourtakas et al. (2019) between water particles only by default:
        across the wall (``wall_delta = 1``, either form) the term acted as a drag on the
        supercritical stream (its bottom row at 0.6 m/s instead of 4 m/s after 0.8 s at 10
        particles per y1), the jet left the bed and the toe crept to the gate; Molteni's
        form without the walls is truncated at the bed (bottom pressure -9.4 % in the
        still-water tank, docs/sph.md).
    control_gain, control_time, control_start : float
        Tailwater controller (:class:`TailwaterController`): proportional gain [m of
        tailwater per m of toe error], integral time and start [both in sqrt(y1/g), 0.1 s
        at y1 = 0.1 m]. Until ``control_start`` the tailwater stays at its start value
        while the initial roller collapses and reforms (fed back, that transient set the
        loop swinging: the toe read 1.34 m for a 1.0 m target at t = 0.5 s).
    max_density_error : float
        Health bound on |rho/rho0 - 1| of fluid particles. 0.3 (700-1300 kg/m^3 for water,
        the bounds outside which DualSPHysics drops particles by default): in the roller
        single particles torn from the jet reach -11 to -17 % (measured at 5 particles per
        y1) while the flow is sound; a blow-up goes far beyond.
    viscosity : str
        The closure (:mod:`sph.engine.closures`): "artificial", "sps" (laminar nu + SPS turbulence,
        alpha then 0), "eddy" (the artificial viscosity plus a uniform eddy viscosity
        ``eddy_coefficient * q``, free-slip at the bed with ``wall_viscosity = 0``: the
        closure that mixes the wall jet under the roller, docs/flume.md) or "mixing_length"
        (the artificial viscosity plus nu_t = l_m^2 |S| per particle, l_m = min(0.41 d,
        0.27 H), the 0.27 taken from the smooth bed at F1 = 4: :mod:`sph.engine.closures`).
    eddy_coefficient : float
        Eddy viscosity over the inflow's unit discharge, nu_t / (y1 V1) (scale-free under
        Froude similarity), for ``viscosity = "eddy"``; 0.05 gives nu_t = 0.0198 m^2/s at
        y1 = 0.1 m, F1 = 4.
    closure_spec : Closure or None
        A closure object (:mod:`sph.engine.closures`) with coefficients of its own; it replaces the
        one that ``viscosity``, ``alpha``, ``nu`` and ``eddy_coefficient`` name, and
        ``viscosity`` is set to its name.
    nu, rho0, g : float
        Kinematic viscosity [m^2/s], density [kg/m^3], gravity [m/s^2].
    pool_fraction : float
        Recycling pool size as a fraction of the initial fluid particles.
    outlet_depth : str
        What the outlet condition holds at the tailwater y_t (:mod:`sph.scenarios.open_boundary`):
        "momentum" (the default: the momentum depth of the water reaching the outlet, so
        that the outlet holds the momentum flux of a uniform stream y_t deep, the far field
        of a frictionless channel) or "surface" (its surface level, the earlier law;
        measured against each other in docs/flume.md, "Where it fails").
    boundary : str
        The bed and the gate as "dynamic" boundary particles (``WALL_LAYERS`` layers behind
        the face, Crespo et al. 2007) or as lines of "repulsive" ones (Monaghan & Kos 1999,
        the source paper's eq. 20; :meth:`build` says where the lines lie). Repulsive walls
        exert no shear and carry no wall pressure ("continuity" only).
    """

    y1: float
    v1: float
    dx: float
    tailwater: float | None = None
    bed: BedShape | None = None
    x_toe: float | None = None
    reach_down: float | None = None
    hold_toe: bool = False
    c0_over_v1: float = 10.0
    alpha: float = 0.01
    delta: float = 0.1
    cfl: float = 0.2
    eps_xsph: float = 0.0
    mls_every: int = 0
    max_density_error: float = 0.3
    wall_pressure: str = "continuity"
    wall_viscosity: float = 0.0
    density_diffusion: str = "fourtakas"
    wall_delta: float = 0.0
    control_gain: float = 0.1
    control_time: float = 40.0
    control_start: float = 10.0
    viscosity: str = "artificial"
    eddy_coefficient: float = 0.05
    nu: float = 1.0e-6
    rho0: float = 1000.0
    g: float = 9.81
    pool_fraction: float = 0.3
    outlet_depth: str = "momentum"
    closure_spec: Closure | None = None
    boundary: str = "dynamic"

    def __post_init__(self) -> None:
        if self.closure_spec is not None:
            object.__setattr__(self, "viscosity", self.closure_spec.name)
        for name in ("y1", "v1", "dx", "c0_over_v1", "cfl", "nu", "rho0", "g"):
            val = getattr(self, name)
            if not (isinstance(val, int | float) and math.isfinite(val) and val > 0):
                raise InputError(f"flume: {name} = {val!r} must be a positive number")
        if self.froude <= 1.0:
            raise InputError(f"flume: F1 = {self.froude:.3g} must be > 1 for a jump")
        if self.dx > self.y1 / 3.0:
            raise InputError(
                f"flume: dx = {self.dx} m leaves fewer than 3 particles over y1 = {self.y1} m")
        if self.tailwater is not None and not self.tailwater > self.y1:
            raise InputError(
                f"flume: tailwater = {self.tailwater!r} m must exceed y1 = {self.y1} m")
        for name in ("wall_viscosity", "wall_delta", "control_start"):
            val = getattr(self, name)
            if not (isinstance(val, int | float) and math.isfinite(val) and val >= 0):
                raise InputError(f"flume: {name} = {val!r} must be a number >= 0")
        for name in ("control_gain", "control_time", "eddy_coefficient"):
            val = getattr(self, name)
            if not (isinstance(val, int | float) and math.isfinite(val) and val > 0):
                raise InputError(f"flume: {name} = {val!r} must be a positive number")
        if self.viscosity not in VISCOSITIES:
            raise InputError(f"flume: viscosity = {self.viscosity!r} must be one of "
                             f"{', '.join(VISCOSITIES)}")
        if self.viscosity == "eddy" and self.bed is not None:
            warnings.warn(EDDY_ON_A_BED, UserWarning, stacklevel=3)
        if self.outlet_depth not in OUTLET_DEPTHS:
            raise InputError(f"flume: outlet_depth = {self.outlet_depth!r} must be one "
                             f"of {', '.join(OUTLET_DEPTHS)}")
        if not (0.0 < self.pool_fraction <= 5.0):
            raise InputError(f"flume: pool_fraction = {self.pool_fraction} not in (0, 5]")
        if self.boundary not in BOUNDARIES:
            raise InputError(f"flume: boundary = {self.boundary!r} must be one of "
                             f"{', '.join(BOUNDARIES)}")
        if self.boundary == "repulsive" and self.wall_pressure != "continuity":
            raise InputError("flume: wall_pressure = 'extrapolated' needs dynamic "
                             "boundary particles (repulsive walls carry no pressure)")
        self.scheme()  # the scheme's own checks (mls_every, ...)

    # -- derived quantities ------------------------------------------------------------------
    @property
    def rows(self) -> int:
        """Particle rows of the inflow stream (y1 / dx rounded)."""
        return max(3, round(self.y1 / self.dx))

    @property
    def y1_eff(self) -> float:
        """The inflow depth the lattice injects, rows dx [m]."""
        return self.rows * self.dx

    @property
    def q(self) -> float:
        """Unit discharge y1_eff V1 [m^2/s]."""
        return self.y1_eff * self.v1

    @property
    def closure(self) -> Closure:
        """The closure object of ``viscosity`` with this flume's coefficients (or
        ``closure_spec``)."""
        if self.closure_spec is not None:
            return self.closure_spec
        return closure_named(self.viscosity, alpha=self.alpha, nu=self.nu,
                             eddy_coefficient=self.eddy_coefficient)

    @property
    def laminar_viscosity(self) -> float:
        """The scheme's laminar (uniform) viscosity [m^2/s]: water's ``nu`` with SPS and the
        mixing length (which adds its eddy viscosity per particle), the eddy viscosity
        ``eddy_coefficient * q`` with "eddy", 0 with "artificial"."""
        return self.closure.terms(self.q).nu0

    @property
    def froude(self) -> float:
        """Inflow Froude number of (y1, V1)."""
        return float(froude_number(self.v1, self.y1, self.g))

    @property
    def y2_belanger(self) -> float:
        """Belanger's conjugate depth of the injected stream [m]."""
        f1 = float(froude_number(self.v1, self.y1_eff, self.g))
        return float(conjugate_depth_downstream(self.y1_eff, f1))

    @property
    def tailwater_depth(self) -> float:
        """Tailwater depth held at the outlet [m]."""
        return self.tailwater if self.tailwater is not None else self.y2_belanger

    @property
    def toe(self) -> float:
        """Initial/target toe position [m]."""
        if self.x_toe is not None:
            return self.x_toe
        return max(8.0 * self.y1, self.y2_belanger)

    @property
    def jump_len(self) -> float:
        """Silvester's jump length of the inflow [m]."""
        return float(jump_length(self.y1_eff, self.froude))

    @property
    def x_out(self) -> float:
        """Outlet section [m] (a multiple of dx, so the lattice fills the reach exactly)."""
        reach = self.reach_down
        if reach is None:
            corrugated = getattr(self.bed, "shape", "smooth") in CORRUGATED_SHAPES
            reach = (CORRUGATED_REACH if corrugated else 1.0) * self.jump_len + self.y2_belanger
        return math.ceil((self.toe + reach) / self.dx) * self.dx

    @property
    def x_end(self) -> float:
        """End of the outflow buffer [m]."""
        return self.x_out + OUTFLOW_COLUMNS * self.dx

    @property
    def c0(self) -> float:
        """Speed of sound [m/s]."""
        return self.c0_over_v1 * self.v1

    def bed_z(self, x: np.ndarray) -> np.ndarray:
        """Bed elevation [m] (0 upstream, corrugations below), shape of x."""
        x = np.asarray(x, dtype=float)
        return np.zeros_like(x) if self.bed is None else np.asarray(self.bed.elevation(x))

    def scheme(self) -> Scheme:
        """The WCSPH scheme of this flume (its viscous terms from :attr:`closure`)."""
        terms = self.closure.terms(self.q)
        return Scheme(dx=self.dx, c0=self.c0, alpha=terms.alpha, eps_xsph=self.eps_xsph,
                      delta=self.delta, nu0=terms.nu0, sps=terms.sps, cfl=self.cfl,
                      mls_every=self.mls_every, max_density_error=self.max_density_error,
                      wall_pressure=self.wall_pressure, wall_viscosity=self.wall_viscosity,
                      density_diffusion=self.density_diffusion, wall_delta=self.wall_delta,
                      rho0=self.rho0, gravity=(0.0, -self.g))

    # -- building ----------------------------------------------------------------------------
    def initial_surface(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial surface level [m] (upstream bed = 0) on a grid x [m], shape (m,) each.

        The 1D model's steady jump (:func:`solve_jump_swe1d`, the toe at x_toe, the tailwater
        downstream) gives the levels on both sides; its shock is one cell wide, and a
        vertical face of y2 - y1 collapses upstream like a dam break when SPH starts from
        it, so the rise is spread over Hager's roller length L_r with a raised cosine (a
        starting shape only, not a measured profile).
        """
        scene = JumpScene(y1=self.y1_eff, v1=self.v1, length=self.x_end, x_toe=self.toe,
                          g=self.g)
        cells = max(100, min(2000, round(self.x_end / (0.5 * self.dx))))
        sol = solve_jump_swe1d(scene, cells=cells)
        x = np.asarray(sol.profile["x"])
        h = np.asarray(sol.profile["h"])
        y_up = float(np.interp(0.5 * sol.x_toe, x, h))
        y_down = self.tailwater_depth  # the 1D jump is Belanger's; the outlet holds y_t
        lr = float(roller_length(self.y1_eff, self.froude))
        # shifted so that the toe the probes measure (the depth crossing y1 + f (y2 - y1),
        # f = jm.TOE_FRACTION) starts at x_toe: the controller then starts without an error
        s0 = math.acos(1.0 - 2.0 * jm.TOE_FRACTION) / math.pi
        s = np.clip((x - sol.x_toe) / lr + s0, 0.0, 1.0)
        return x, y_up + (y_down - y_up) * 0.5 * (1.0 - np.cos(np.pi * s))

    def particle_estimate(self) -> ParticleEstimate:
        """Particles :meth:`build` will make, estimated from the geometry (no arrays).

        Water: y1 from the gate to the toe, the tailwater from there to the end of the
        outflow buffer (a step at the toe: the initial surface rises over the roller, so
        this overestimates), plus the water below the crests of a corrugated bed; the
        recycling pool (``pool_fraction`` of it, at least 20 inflow rows) and the inflow
        buffer; the bed's and the gate's ``WALL_LAYERS`` layers (one line at the repulsive
        spacing with repulsive walls). Measured against
        :meth:`build` for the shipped scenes: docs/scenes.md.
        """
        dx, yt, y1 = self.dx, self.tailwater_depth, self.y1_eff
        toe = min(max(self.toe, 0.0), self.x_end)
        x0 = -(BUFFER_COLUMNS + 2 * WALL_LAYERS) * dx
        x1 = self.x_end + 2 * WALL_LAYERS * dx
        below_crest, extra_wall = bed_extras(self.bed, 0.0, self.x_end)
        water = (toe * y1 + (self.x_end - toe) * yt + below_crest) / dx / dx
        pool = max(self.pool_fraction * water, 20.0 * self.rows)
        top = 2.0 * yt + y1  # the gate plate's top (build)
        per_length = (WALL_LAYERS / dx if self.boundary == "dynamic"
                      else 1.0 / (self.scheme().repulsive_spacing * dx))
        walls = per_length * ((x1 - x0) + extra_wall + (top - y1))
        return ParticleEstimate(area=water + pool + BUFFER_COLUMNS * self.rows, line=walls,
                                dx=dx)

    def check_resources(self, what: str = "SPH flume") -> None:
        """Refuse (InputError) a flume whose particles would not fit in memory."""
        check_memory(self.particle_estimate(), what, lambda d: (
            f"use dx >= {d:.2g} m ({self.y1 / d:.3g} particles per y1 or fewer; the flume's "
            f"length, {self.x_end:.3g} m, follows from the jump, and a toe target nearer the "
            "gate shortens it)"))

    def build(self, threads: int | None = None) -> FlumeSetup:
        """Particles, scheme, domain and open boundaries of the flume, the jump in place.

        With repulsive walls the water is placed where it stands at rest over them. Still
        water stands off a repulsive wall by a height that falls with the bed pressure
        (:func:`sph.engine.settle.standoff`; on the F1 = 4 flume 2.4 dx under y1 and 1.7 dx under
        y2, against dx/2 for the lattice on dynamic walls). So the bed's wall line is the
        bed polyline moved back by ``standoff(y_t) - dx/2`` (:func:`sph.engine.repulsive.
        offset_polyline`): under the tailwater the lowest row stands dx/2 above the bed's
        face, as on dynamic walls, and the bed, its corrugations and every depth measure
        keep their datum. The shallower stream stands higher by ``lift = standoff(y1) -
        standoff(y_t)``: the inflow rows and the water of the initial surface are raised by
        it (the latter blended to zero between the depths y1 and y_t), and the gate's lip,
        a vertical line at x = 0 facing downstream, is at ``y1 + lift + dx/2``, a spacing
        above the stream's top row, out of reach of its P(x). Both lines are sampled at one
        spacing (:func:`sph.engine.repulsive.wall_polyline`; the gate's top is moved to a whole
        number of them), which the scheme's ``repulsive_spacing`` is set to.

        Parameters
        ----------
        threads : int, optional
            Numba threads of the stand-off measurement (repulsive walls).

        Raises
        ------
        InputError
            If the particles would not fit in memory (:meth:`check_resources`).
        """
        self.check_resources()
        s = self.scheme()
        dx = self.dx
        x0 = -(BUFFER_COLUMNS + 2 * WALL_LAYERS) * dx
        x1 = self.x_end + 2 * WALL_LAYERS * dx
        if self.bed is None:
            bed_pts = np.array([[x0, 0.0], [x1, 0.0]])
        else:
            bed_pts = np.asarray(self.bed.profile(x0, x1, 0.5 * dx), dtype=float)
        xs, eta_1d = self.initial_surface()
        top = 2.0 * self.tailwater_depth + self.y1_eff  # gate plate and domain top

        def surface(x: np.ndarray) -> np.ndarray:
            return np.interp(x, xs, eta_1d, left=self.y1_eff, right=eta_1d[-1])

        lift = 0.0  # rise of the supercritical stream over its dynamic-wall rows [m]
        standoffs = None
        zmin = float(np.min(bed_pts[:, 1]))
        if self.boundary == "dynamic":
            bed = polyline_walls(bed_pts, dx, s.rho0, layers=WALL_LAYERS, side=+1,
                                 surface=surface, c0=s.c0, g=self.g)
            # the gate: a plate behind x = 0 from the lip at y1 to the top (fluid downstream)
            gate = polyline_walls(np.array([[0.0, top], [0.0, self.y1_eff]]), dx, s.rho0,
                                  layers=WALL_LAYERS, side=+1)
            bottom = zmin - dx  # the health check's floor: a spacing below the bed's face
        else:
            y_t = max(3, round(self.tailwater_depth / dx)) * dx
            standoffs = (standoff(self.y1_eff, s, threads), standoff(y_t, s, threads))
            lift = max(standoffs[0] - standoffs[1], 0.0)
            bed, spacing = repulsive_polyline(
                offset_polyline(bed_pts, standoffs[1] - 0.5 * dx), dx, s.rho0,
                s.repulsive_spacing)
            s = replace(s, repulsive_spacing=spacing / dx)
            lip = self.y1_eff + lift + 0.5 * dx
            top = lip + math.ceil((top - lip) / spacing) * spacing
            gate = repulsive_line(0.0, top, 0.0, lip, dx, s.rho0, s.repulsive_spacing)
            bottom = float(np.min(bed.y)) - dx  # a spacing below the wall line
        # fluid: the lattice from the inlet to the end of the outflow buffer, under the surface
        ncol = round(self.x_end / dx)
        nrow = math.ceil((top - zmin) / dx)
        gx = (np.arange(ncol) + 0.5) * dx
        gy = zmin + (np.arange(nrow) + 0.5) * dx
        xx, yy = (a.ravel() for a in np.meshgrid(gx, gy, indexing="xy"))
        eta = surface(xx)
        zb = self.bed_z(xx)
        keep = (yy < eta) & (yy > zb)
        xx, yy, eta, zb = xx[keep], yy[keep], eta[keep], zb[keep]
        if self.bed is not None:  # no particle closer than dx/2 to a sloping bed
            ok = distance_to_polyline(xx, yy, bed_pts) >= 0.5 * dx - 1e-9
            xx, yy, eta, zb = xx[ok], yy[ok], eta[ok], zb[ok]
        n_f = xx.shape[0]
        u = self.q / np.maximum(eta - zb, self.y1_eff)
        kind = np.where(xx >= self.x_out, OUTFLOW, FLUID).astype(np.int8)
        u = np.where(kind == OUTFLOW, self.q / self.tailwater_depth, u)
        rho = hydrostatic_density(eta - yy, s.rho0, s.c0, self.g)
        if lift > 0.0:  # the stream's rest height over repulsive walls, blended out by y_t
            span = max(self.tailwater_depth - self.y1_eff, dx)
            yy = yy + lift * np.clip((self.tailwater_depth - (eta - zb)) / span, 0.0, 1.0)
        water = Particles(xx, yy, u, np.zeros(n_f), rho, kind, np.zeros(n_f, np.int64))
        # domain and parking point
        domain = Domain(xmin=x0, xmax=x1, ymin=zmin - (WALL_LAYERS + 1) * dx,
                        ymax=top + 4.0 * self.tailwater_depth, bottom=bottom)
        # left of and above the domain by more than the simulation's cell-grid margin (4 h):
        # clamped into the grid's corner cell, which no fluid particle's stencil reaches
        park = (domain.xmin - 8.0 * s.h, domain.ymax + 8.0 * s.h)
        ob = OpenBoundaries(x_in=0.0, bed_in=lift, y1=self.y1_eff, v1=self.v1, dx=dx,
                            x_out=self.x_out, x_end=self.x_end,
                            tailwater=self.tailwater_depth, park=park, rho0=s.rho0,
                            c0=s.c0, g=self.g, columns=BUFFER_COLUMNS,
                            outlet_depth=self.outlet_depth)
        bx, by, brho = ob.buffer_particles()
        nb = bx.shape[0]
        buffer = Particles(bx, by, np.full(nb, self.v1), np.zeros(nb), brho,
                           np.full(nb, INFLOW, np.int8), np.zeros(nb, np.int64))
        n_pool = max(int(self.pool_fraction * n_f), 20 * self.rows)
        pool = Particles(np.full(n_pool, park[0]), np.full(n_pool, park[1]), np.zeros(n_pool),
                         np.zeros(n_pool), np.full(n_pool, s.rho0),
                         np.full(n_pool, INACTIVE, np.int8), np.zeros(n_pool, np.int64))
        particles = Particles.concat(water, buffer, bed, gate, pool)
        closure = self.closure
        eddy = None
        if isinstance(closure, MixingLength):
            eddy = MixingLengthField(closure, bed_pts, x0, x1, top, dx,
                                     float(getattr(self.bed, "wavelength", 0.0) or 0.0))
        return FlumeSetup(self, particles, s, domain, ob, bed_pts, eddy, standoffs)


@dataclass
class FlumeSetup:
    """A built flume: what :class:`sph.engine.simulation.Simulation` needs, plus the geometry.

    ``standoffs``: with repulsive walls, the rest heights [m] of the lowest row over a
    repulsive bed under y1 and under the tailwater (:meth:`Flume.build`); None otherwise.
    """

    flume: Flume
    particles: Particles
    scheme: Scheme
    domain: Domain
    open_boundaries: OpenBoundaries
    bed_points: np.ndarray
    eddy: MixingLengthField | None = None
    standoffs: tuple[float, float] | None = None


# --- running and measuring -------------------------------------------------------------------

SAMPLE_EVERY_Y1 = 0.2  # sampling interval in units of sqrt(y1/g): 0.02 s at y1 = 0.1 m
STEADY_REL_TOL = 0.02  # steady: the means of y2 over the two halves of the window within 2 %


@dataclass
class FlumeRun:
    """A flume run's answer: time series, time-averaged measures with +-std, costs.

    ``series`` maps names to arrays of shape (k,) sampled every ``sample_every`` [s]:
    t, x_toe, x_end, y1, y2, E1, E2, EL_over_E1, tailwater, h_out, q2, n_fluid, and the
    momentum balance between the y1 and y2 sections: M1, M2 (momentum fluxes, per unit width
    and density) [m^3/s^2] and bed_force (the drag of the water between them on the bed)
    [N/m] (:meth:`FlumeProbe.section_momentum`, :meth:`FlumeProbe.bed_drag`).
    ``summary`` holds the JSON-ready answer (SI units; each SPH quantity with a ``_std``).
    ``profile`` holds, per column of width dx (centres ``x`` [m]), the window means of the
    free surface ``eta`` [m] (NaN where never wet), the bed ``bed`` [m], the discharge ``q``
    [m^2/s], the momentum flux ``momentum`` [m^3/s^2] and the momentum coefficient ``beta``
    (:func:`sph.measurement.jump_diagnostics.column_fluxes`): where beta is well above 1 the
    velocity profile is not uniform and the depth is below the one Belanger's balance gives; and
    ``u_surface`` [m/s], the mean horizontal velocity of the surface layer (the fluid within
    1.5 dx below the instantaneous surface,
    :func:`sph.measurement.jump_diagnostics.surface_velocity`;
    NaN where never sampled), negative in the roller's reverse flow.
    ``depth_history`` is the clear-water depth [m] of every column (centres
    ``profile["x"]``) at every sample, shape (k, m): the measurements can be re-read from it.
    """

    flume: Flume
    series: dict[str, np.ndarray]
    summary: dict[str, float | int | bool | str | None]
    profile: dict[str, np.ndarray]
    fields: dict[str, np.ndarray]
    depth_history: np.ndarray | None = None


class FlumeProbe:
    """Callback: measures the jump every sample and (optionally) drives the controller."""

    # window sums of jd.column_fluxes and their sample count (class defaults: a probe
    # restored from a checkpoint written before they existed has none yet)
    flux_sums: dict[str, np.ndarray] | None = None
    flux_n: int = 0
    # the same for the window's surface-layer velocity per column (sums and sample counts),
    # the window's samples of the surface and of that velocity (the batch spread of the mean
    # lengths) and the ids of the bed's boundary particles (found at the first sample)
    us_sum: np.ndarray | None = None
    us_n: np.ndarray | None = None
    window_eta: list[np.ndarray] | None = None
    window_us: list[np.ndarray] | None = None
    bed_ids: np.ndarray | None = None
    stop: StopState | None = None  # a run that stops when converged (sph.measurement.stopping)

    def __init__(self, setup: FlumeSetup, controller: TailwaterController | None) -> None:
        self.setup = setup
        self.controller = controller
        fl = setup.flume
        self.edges = np.arange(0.0, fl.x_out + 0.5 * fl.dx, fl.dx)
        self.x1 = 0.5 * fl.toe  # mid supercritical reach (while no toe is seen)
        self.x2 = fl.x_out - fl.y2_belanger  # one y2 upstream of the outlet
        self.rows: list[dict[str, float]] = []
        self.eta_sum = np.zeros(self.edges.size - 1)
        self.eta_n = np.zeros(self.edges.size - 1)
        self.average_from = math.inf
        # the rise must last one y1 (not TOE_PERSIST = 3 columns): at 10 particles per y1 a
        # blob of roller water falling back onto the jet met 3 columns and read as the toe
        self.persist = max(jm.TOE_PERSIST, round(fl.y1_eff / fl.dx))
        self.depths: list[np.ndarray] = []  # clear-water depth per column, every sample
        self.xc = 0.5 * (self.edges[:-1] + self.edges[1:])  # column centres [m]
        # mean bed level of each column (0 on the smooth bed, below 0 over corrugations)
        sub = self.xc[:, None] + fl.dx * (np.arange(8)[None, :] / 8.0 - 0.4375)
        self.bed_mean = np.mean(fl.bed_z(sub), axis=1)

    def volume_depth(self, sim: Simulation) -> tuple[np.ndarray, np.ndarray]:
        """Clear-water depth per column above the crest level [m]: the fluid particles'
        volume in the column (count x dx^2, over the column width dx) plus the mean bed
        level. Spray and the air of the roller do not raise it, unlike the free surface
        (a splash upstream of the roller read as the toe; a surface toe then ran away)."""
        p = sim.p
        fl = self.setup.flume
        f = p.kind == FLUID
        k = np.floor((p.x[f] - self.edges[0]) / fl.dx).astype(np.int64)
        k = k[(k >= 0) & (k < self.bed_mean.size)]
        counts = np.bincount(k, minlength=self.bed_mean.size)
        return self.xc, counts * fl.dx + self.bed_mean

    def __call__(self, sim: Simulation) -> None:
        fl = self.setup.flume
        p = sim.p
        prof = jd.depth_profile(p.x, p.y, p.kind, fl.dx, self.edges, fl.bed_z, datum=0.0,
                                h=sim.s.h)
        # the jump is measured on the clear-water depth (volume_depth); the toe threshold
        # y1 + 0.2 (y2 - y1) uses fixed depths (the injected y1 and the outlet's initial
        # tailwater): with the controller's current y_t the threshold fell as y_t fell, the
        # toe read further upstream, and the loop ran away
        xc, dvol = self.volume_depth(sim)
        pres = sim.pressure()  # for the section's momentum and the window's flux sums
        loc = jm.locate_jump(xc, dvol, fl.y1_eff, fl.tailwater_depth, persist=self.persist)
        self.depths.append(dvol)  # a new array each sample (volume_depth)
        flow = jd.section_flow(p.x, p.y, p.u, p.kind, sim.s.mass, self.x2, fl.dx, fl.bed_z,
                               rho=p.rho, width=fl.y2_belanger, datum=0.0, h=sim.s.h)
        # y1 midway between the gate and the toe: the stream that reaches the jump (a fixed
        # section ends up inside the roller when the toe moves upstream of it)
        x1 = 0.5 * min(loc.x_toe, fl.toe) if math.isfinite(loc.x_toe) else self.x1
        # depths at the y1 and y2 sections: running medians over one y1 either side (a
        # column's count is +-1 particle, +-dx; blobs of roller water falling onto the jet
        # are outliers a mean would keep)
        dmed = median_filter(dvol, size=2 * self.persist + 1, mode="nearest")
        x1 = max(x1, 2.0 * fl.dx)
        m = jd.jump_measures((xc, dmed), x1, self.x2, fl.q, g=fl.g)
        if self.controller is not None:
            self.controller.update(sim.t, loc.x_toe)
        ob = self.setup.open_boundaries
        self.rows.append({
            "t": sim.t, "x_toe": loc.x_toe, "x_end": loc.x_end, "y1": m.y1, "y2": m.y2,
            "E1": m.E1, "E2": m.E2, "EL_over_E1": m.EL_over_E1, "tailwater": ob.tailwater,
            "h_out": ob.h_out, "q2": float(np.atleast_1d(flow["discharge"])[0]),
            "n_fluid": float(np.count_nonzero(p.kind == FLUID)),
            "M1": self.band_momentum(sim, pres, x1, fl.y1_eff),
            "bed_force": self.bed_drag(sim, pres, x1, self.x2),
        } | self.section_momentum(sim, pres))
        if self.stop is not None:
            start, done = self.stop.update(*(np.array([r[k] for r in self.rows]) for k in
                                             ("t", "x_toe", "tailwater", "y2")))
            if start:
                self.average_from = sim.t
            sim.stop_requested = sim.stop_requested or done
        if sim.t >= self.average_from:
            ok = np.isfinite(prof.eta)
            self.eta_sum[ok] += prof.eta[ok]
            self.eta_n[ok] += 1
            self._add_fluxes(sim, pres)
            self._add_surface(sim, prof.eta)

    def section_momentum(self, sim: Simulation, pres: np.ndarray | None = None
                         ) -> dict[str, float]:
        """The momentum balance at the y2 section (a band one y2 wide around it, as for q2):
        ``M2``, the momentum flux with SPH's pressure per unit width and density
        [m^3/s^2] (:func:`sph.measurement.jump_diagnostics.column_fluxes`), ``beta2``, the momentum
        coefficient (1 for a uniform velocity profile), and ``y2_momentum`` [m], the depth of
        the uniform, hydrostatic stream with that M and the band's discharge
        (:func:`sph.measurement.jump_diagnostics.uniform_stream_depth`): what the section's flow
        settles to downstream on a frictionless bed once its profile is uniform. NaN when the band
        holds no forward flow or carries less than a critical stream's momentum (a surge
        passing). `pres`: the particles' pressures [Pa], shape (n,) (default: computed)."""
        fl = self.setup.flume
        p = sim.p
        half = 0.5 * fl.y2_belanger
        band = np.array([self.x2 - half, self.x2 + half])
        pres = sim.pressure() if pres is None else pres
        cf = jd.column_fluxes(p.x, p.u, pres, p.rho, p.kind, sim.s.mass, band)
        mom, q, d = (float(cf[k][0]) for k in ("momentum", "discharge", "volume_depth"))
        out = {"M2": mom, "beta2": math.nan, "y2_momentum": math.nan}
        if q > 0.0 and d > 0.0:
            out["beta2"] = float(cf["momentum_u"][0]) * d / (q * q)
            out["y2_momentum"] = jd.uniform_stream_depth(mom, q, fl.g)
        return out

    def _add_fluxes(self, sim: Simulation, pres: np.ndarray) -> None:
        p = sim.p
        fl = jd.column_fluxes(p.x, p.u, pres, p.rho, p.kind, sim.s.mass, self.edges)
        if self.flux_sums is None:
            self.flux_sums = {k: np.zeros_like(v) for k, v in fl.items()}
        for k, v in fl.items():
            self.flux_sums[k] += v
        self.flux_n += 1

    def flux_profile(self) -> dict[str, np.ndarray]:
        """Window means per column: ``q`` [m^2/s], ``momentum`` (momentum flux with the
        pressure, per unit width and density) [m^3/s^2] and ``beta`` (momentum coefficient,
        1 for a uniform velocity profile). All NaN without a sample in the window; else
        ``momentum`` is NaN in a column that was never wet and ``beta`` where q = 0."""
        m = self.xc.size
        if not self.flux_n or self.flux_sums is None:
            return {k: np.full(m, np.nan) for k in ("q", "momentum", "beta")}
        mean = {k: v / self.flux_n for k, v in self.flux_sums.items()}
        q = mean["discharge"]
        with np.errstate(invalid="ignore", divide="ignore"):
            beta = np.where(q != 0.0, mean["momentum_u"] * mean["volume_depth"] / q ** 2,
                            np.nan)
        return {"q": q, "momentum": np.where(mean["volume_depth"] > 0, mean["momentum"],
                                             np.nan), "beta": beta}

    def band_momentum(self, sim: Simulation, pres: np.ndarray, x: float, width: float
                      ) -> float:
        """Momentum flux with the pressure, per unit width and density [m^3/s^2], of the
        fluid in a band `width` [m] wide centred on the section `x` [m] (cut at the inlet,
        x = 0), as ``M2`` of :meth:`section_momentum`; the y1 section's ``M1`` uses a band
        one y1 wide. `pres`: the particles' pressures [Pa], shape (n,)."""
        p = sim.p
        band = np.array([max(x - 0.5 * width, 0.0), x + 0.5 * width])
        cf = jd.column_fluxes(p.x, p.u, pres, p.rho, p.kind, sim.s.mass, band)
        return float(cf["momentum"][0])

    def bed_particles(self, sim: Simulation) -> np.ndarray:
        """Mask of the bed's boundary particles in the simulation's (sorted) arrays, shape (n,).

        The flume's BOUNDARY (or REPULSIVE) particles are the bed's (layers behind the bed
        polyline, ``setup.bed_points``, or one line up to 1.3 dx behind it) and the gate
        plate's (behind x = 0, from the lip at y1 up, or on x = 0 from above y1): a wall
        particle belongs to the bed when it lies nearer the bed polyline than the gate's face
        (the ray x = 0, y >= y1). The nearest bed particle is at most 1.3 dx behind the bed,
        the nearest gate particle at most dx/2 behind the gate and at least y1 >= 3 dx above
        the bed, so the rule has a margin of dx or more either way. Found once (wall
        particles neither move nor change their ids) and kept as ids.
        """
        p = sim.p
        wall = (p.kind == BOUNDARY) | (p.kind == REPULSIVE)
        if self.bed_ids is None:
            fl = self.setup.flume
            b = np.flatnonzero(wall)
            d_bed = distance_to_polyline(p.x[b], p.y[b], self.setup.bed_points)
            d_gate = np.hypot(p.x[b], np.maximum(fl.y1_eff - p.y[b], 0.0))
            self.bed_ids = np.sort(p.ids[b[d_bed < d_gate]])
        return wall & np.isin(p.ids, self.bed_ids)

    def bed_drag(self, sim: Simulation, pres: np.ndarray, x_lo: float, x_hi: float) -> float:
        """Drag [N/m] of the water between the sections `x_lo` and `x_hi` [m] on the bed.

        Minus the x-force the bed's boundary particles (:meth:`bed_particles`) exert on the
        FLUID particles with ``x_lo <= x < x_hi``, from the solver's own pair terms
        (:func:`sph.measurement.jump_diagnostics.wall_force`: pressure, and the artificial and
        laminar viscosity scaled by the scheme's ``wall_viscosity``; the SPS stress of a wall pair,
        with ``sps`` on, is not included). With repulsive walls, minus the x-force of the
        wall lines on that water (:meth:`Simulation.repulsive_accelerations`): no shear, so
        on a corrugated bed the form drag of the flanks alone. Positive when the bed holds
        the water back. NaN when no fluid lies between the sections. `pres`: pressures
        [Pa], shape (n,).

        On a flat bed it is not zero even when free-slip: the bed particles carry a share
        of the pressure gradient of the first rows of water (their part of each kernel's
        second moment), so a bed pressure rising by dp between the sections gives a drag
        dp delta, delta = 0.217 dx at h = 1.3 dx (tests/unit/test_jump_diagnostics.py::
        test_wall_force_on_a_flat_bed; 20.9 N/m against 22.3 on the initial state of the
        F1 = 4 flume at 4 particles per y1, 8.4 against 8.9 at 10). The water-water pair
        forces across the two sections lack the same share, so it is no loss of the
        jump's momentum: the momentum fluxes of
        :func:`sph.measurement.jump_diagnostics.column_fluxes`
        (each particle's own pressure) do not see it, and in a steady window
        ``eps_momentum`` should fall short of ``eps`` by about 2 delta (y2 - y1) / y1^2 on a
        smooth bed (0.46 at 4 particles per y1, F1 = 4; not yet measured).
        """
        p, s = sim.p, sim.s
        reach = 2.0 * s.h
        f = (p.kind == FLUID) & (p.x >= x_lo) & (p.x < x_hi)
        if not np.any(f):
            return math.nan
        if sim.repulsive:
            # the walls' force on this water is the repulsive force alone (the pair loop
            # skips repulsive particles); the gate's reaches 2h < x_lo from x = 0
            ax, _ = sim.repulsive_accelerations()
            return -s.mass * float(np.sum(ax[f]))
        b = self.bed_particles(sim) & (p.x >= x_lo - reach) & (p.x < x_hi + reach)
        nu_p = getattr(sim, "nu_p", None)
        # a per-particle viscosity (the mixing-length closure) when the simulation has one
        per_particle = (getattr(sim, "eddy", None) is not None and nu_p is not None
                        and nu_p.shape[0] == p.n)
        nu = nu_p[f] if per_particle else s.nu0
        fx, _ = jd.wall_force(
            {"x": p.x[f], "y": p.y[f], "u": p.u[f], "v": p.v[f], "rho": p.rho[f],
             "p": pres[f]},
            {"x": p.x[b], "y": p.y[b], "u": p.u[b], "v": p.v[b], "rho": p.rho[b],
             "p": pres[b]},
            s.mass, s.h, c0=s.c0, alpha=s.alpha, nu=nu, wall_viscosity=s.wall_viscosity,
            kernel=sim.kernel)
        return -fx

    def _add_surface(self, sim: Simulation, eta: np.ndarray) -> None:
        p = sim.p
        m = self.xc.size
        us = jd.surface_velocity(p.x, p.y, p.u, p.kind, self.edges, eta,
                                 jd.SURFACE_BAND_DX * self.setup.flume.dx)
        if self.us_sum is None or self.us_n is None:
            self.us_sum, self.us_n = np.zeros(m), np.zeros(m)
        if self.window_eta is None or self.window_us is None:
            self.window_eta, self.window_us = [], []
        ok = np.isfinite(us)
        self.us_sum[ok] += us[ok]
        self.us_n[ok] += 1
        self.window_eta.append(np.array(eta, dtype=float))
        self.window_us.append(us)

    def surface_profile(self) -> dict[str, np.ndarray]:
        """Window means per column: ``eta`` [m], the free surface (NaN where never wet), and
        ``u_surface`` [m/s], the surface-layer velocity (NaN where never sampled)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            eta = np.where(self.eta_n > 0, self.eta_sum / np.maximum(self.eta_n, 1), np.nan)
        us = np.full(self.xc.size, np.nan)
        if self.us_sum is not None and self.us_n is not None:
            np.divide(self.us_sum, self.us_n, out=us, where=self.us_n > 0)
        return {"eta": eta, "u_surface": us}

    def surface_batches(self) -> dict[str, np.ndarray] | None:
        """The window's samples in floor(sqrt N) consecutive batches (as
        :func:`sph.measurement.jump_diagnostics.time_statistics` batches a series): the batch means
        of ``eta`` and ``u_surface`` per column, shape (n_batches, m) each (NaN where a column
        has no sample in a batch); None with fewer than 4 samples (2 batches)."""
        if not self.window_eta or not self.window_us:
            return None
        n = len(self.window_eta)
        nb = math.isqrt(n)
        if nb < 2:
            return None
        return {k: _batch_means(np.array(v), nb)
                for k, v in (("eta", self.window_eta), ("u_surface", self.window_us))}


def run_times(flume: Flume, t_end: float | None, average: float | None,
              steady: bool | SteadyStop = False) -> tuple[float, float]:
    """The simulated time and the averaging window [s] of :func:`run_flume`, defaults filled.

    Without ``t_end``: 60 sqrt(y1/g) plus the window (with `steady` the cap, and 100
    sqrt(y1/g) without a window either). Without ``average``: 40 sqrt(y1/g), with `steady`
    20 sqrt(y1/g) or the :class:`SteadyStop`'s own. Checked by the caller.
    """
    scale = math.sqrt(flume.y1 / flume.g)
    if steady and t_end is None:  # the cap: the fixed run's default length
        t_end = 100.0 * scale if average is None else 60.0 * scale + float(average)
    if average is None:
        average = steady.average if isinstance(steady, SteadyStop) else (
            (20.0 if steady else 40.0) * scale)
    average = float(average)
    return (60.0 * scale + average if t_end is None else float(t_end)), average


def snapshot_interval(flume: Flume, snapshot_every: float | None) -> float:
    """The interval [s] between :func:`run_flume`'s snapshots: ``snapshot_every``, by default
    every tenth sample (2 sqrt(y1/g))."""
    return snapshot_every or 10 * SAMPLE_EVERY_Y1 * math.sqrt(flume.y1 / flume.g)


def run_flume(flume: Flume, t_end: float | None = None, average: float | None = None,
              threads: int | None = None, progress: Callable[..., None] | None = None,
              snapshots: Callable[[Simulation], None] | None = None,
              snapshot_every: float | None = None, fields: bool = False,
              checkpoint: Checkpointer | None = None,
              resume: str | Path | None = None,
              steady: bool | SteadyStop = False) -> FlumeRun:
    """Run the flume to t_end [s] and measure the jump, averaged over the last `average` [s]
    (or, with `steady`, until the jump has settled and y2's mean has converged).

    Parameters
    ----------
    flume : Flume
        The flume.
    t_end : float, optional
        Simulated time [s] (with `steady`: the most); default 60 sqrt(y1/g) (6.1 s at
        y1 = 0.1 m) plus `average`.
    average : float, optional
        Averaging window at the end of the run [s]; default 40 sqrt(y1/g) (4.0 s at
        y1 = 0.1 m). With `steady`: the shortest window, default 20 sqrt(y1/g).
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s) of :meth:`Simulation.run`. With `steady`, an
        object with a ``note`` attribute gets the stop's state line
        (:meth:`sph.measurement.stopping.StopState.describe`) there before each call.
    snapshots : callable, optional
        A callback fn(sim) (e.g. :class:`sph.io.output.SnapshotWriter`) fired every
        `snapshot_every` seconds.
    fields : bool
        Also return the vorticity and velocity on a grid of spacing dx at the end
        (:func:`sph.measurement.jump_diagnostics.vorticity_grid`).
    checkpoint : Checkpointer, optional
        Writes checkpoints on its schedules, on SIGINT/SIGTERM and at the end.
    resume : str or Path, optional
        A folder holding a flume checkpoint: continue that run (its flume, t_end, average and
        snapshot writer; `flume`, `t_end`, `average`, `snapshots` are then ignored; `threads`
        None keeps the checkpoint's).
    steady : bool or SteadyStop
        Stop once the jump has settled and y2's window mean has converged
        (:meth:`sph.measurement.stopping.SteadyStop.for_flume`: the toe within y1 of its target and
        the tailwater drifting by <= 0.5 % over 10 sqrt(y1/g), then y2's standard error <= 1 %),
        with `t_end` as the cap (default 100 sqrt(y1/g)); the summary's ``stop_reason`` says
        how the run ended. A :class:`~sph.measurement.stopping.SteadyStop` sets other rules.

    Returns
    -------
    FlumeRun
    """
    if resume is not None:
        got = restore(resume, "flume", threads)
        sim, st = got.sim, got.state
        return _advance_flume(sim, st["flume"], st["setup"], st["probe"], st["t_end"],
                              st["average"], progress, fields, checkpoint)
    scale = math.sqrt(flume.y1 / flume.g)
    t_end, average = run_times(flume, t_end, average, steady)
    if not (math.isfinite(t_end) and t_end > 0 and 0 < average < t_end):
        raise InputError(f"flume run: need 0 < average ({average} s) < t_end ({t_end} s)")
    setup = flume.build(threads)
    ob = setup.open_boundaries
    controller = None
    if flume.hold_toe:
        yt = flume.tailwater_depth
        controller = TailwaterController(ob, x_target=flume.toe, y_t0=yt,
                                         kp=flume.control_gain,
                                         t_i=flume.control_time * scale,
                                         t_start=flume.control_start * scale,
                                         y_min=1.2 * flume.y1_eff, y_max=1.5 * yt)
    probe = FlumeProbe(setup, controller)
    if steady:
        rule = steady if isinstance(steady, SteadyStop) else SteadyStop.for_flume(
            flume.y1_eff, flume.g, flume.control_start * scale if flume.hold_toe else 0.0,
            average)
        probe.stop = StopState(rule, flume.toe if flume.hold_toe else None, t_end)
    else:
        probe.average_from = t_end - average
    callbacks = [Callback(SAMPLE_EVERY_Y1 * scale, probe)]
    if snapshots is not None:
        callbacks.append(Callback(snapshot_interval(flume, snapshot_every), snapshots))
    sim = Simulation(setup.particles, setup.scheme, setup.domain, callbacks=callbacks,
                     threads=threads, boundaries=[ob], eddy=setup.eddy)
    return _advance_flume(sim, flume, setup, probe, t_end, average, progress, fields,
                          checkpoint)


def _advance_flume(sim: Simulation, flume: Flume, setup: FlumeSetup, probe: FlumeProbe,
                   t_end: float, average: float, progress: Callable[..., None] | None,
                   fields: bool, checkpoint: Checkpointer | None) -> FlumeRun:
    """Run a built (or restored) flume simulation to t_end and measure it."""
    ob = setup.open_boundaries
    stop = probe.stop
    if stop is not None and progress is not None and hasattr(progress, "note"):
        shown = progress

        def progress(t: float, t_end: float, n: int, wall: float) -> None:
            shown.note = stop.describe()
            shown(t, t_end, n, wall)

    advance(sim, t_end, progress, checkpoint, {"flume": flume, "setup": setup, "probe": probe,
                                               "t_end": t_end, "average": average})
    stats = sim.stats
    # rows sampled before a restored run gained a measure (an older checkpoint) read NaN
    series = {k: np.array([r.get(k, math.nan) for r in probe.rows]) for k in probe.rows[-1]}
    profile = {"x": probe.xc} | probe.surface_profile()
    # the window: the last `average` seconds of a fixed-time run, or from the settling time
    # to the stop of a steady one
    t0 = probe.average_from if math.isfinite(probe.average_from) else sim.t - average
    summary = summarise(flume, series, t0, sim.t, profile, probe.surface_batches(),
                        reach_end=probe.x2)
    summary.update({
        "stop_reason": stop.reason if stop is not None else FIXED,
        "t_settled": stop.t_settled if stop is not None else None,
        "y2_standard_error": stop.y2_standard_error if stop is not None else None,
        "t_cap": t_end})
    summary.update(ob.mass_balance(sim))
    n_active = int(np.count_nonzero(sim.p.kind != INACTIVE))
    summary.update({
        "n_particles": n_active, "n_fluid": int(np.count_nonzero(sim.p.kind == FLUID)),
        "n_pool": sim.p.n - n_active, "n_steps": stats.n_steps, "t_end": sim.t,
        "average_window_s": sim.t - t0, "wall_time_s": stats.wall_time_s,
        "particle_steps_per_s": stats.particle_steps_per_s, "threads": sim.threads,
        "dx": flume.dx, "particles_per_y1": flume.y1_eff / flume.dx, "c0": flume.c0,
        "viscosity": flume.viscosity, "laminar_viscosity": flume.laminar_viscosity,
        "wall_distance": getattr(flume.closure, "wall_distance", None),
        "controller": flume.hold_toe, "boundary": flume.boundary,
        "mls_every": flume.mls_every,
        "standoff_y1_dx": (None if setup.standoffs is None
                           else setup.standoffs[0] / flume.dx),
        "standoff_tailwater_dx": (None if setup.standoffs is None
                                  else setup.standoffs[1] / flume.dx),
    })
    grids = final_fields(sim, flume, setup) if fields else {}
    return FlumeRun(flume, series, summary,
                    profile | {"bed": flume.bed_z(probe.xc)} | probe.flux_profile(), grids,
                    np.array(probe.depths))


def final_fields(sim: Simulation, flume: Flume, setup: FlumeSetup) -> dict[str, np.ndarray]:
    """Vorticity [1/s] and velocity [m/s] on a grid of spacing dx, shape (ny, nx) each."""
    p = sim.p
    zmin = float(np.min(setup.bed_points[:, 1]))
    xg = np.arange(0.5 * flume.dx, flume.x_out, flume.dx)
    yg = np.arange(zmin + 0.5 * flume.dx, 1.5 * flume.tailwater_depth, flume.dx)
    omega = jd.vorticity_grid(p.x, p.y, p.u, p.v, p.rho, p.kind, sim.s.mass, sim.s.h, xg, yg)
    # velocity: linear interpolation of the fluid particles' values at the wet nodes
    wet = np.isfinite(omega)
    xx, yy = np.meshgrid(xg, yg, indexing="xy")
    u_g = np.full(omega.shape, np.nan)
    v_g = np.full(omega.shape, np.nan)
    f = p.kind == FLUID
    if np.any(wet) and np.count_nonzero(f) > 3:
        pts = np.column_stack([p.x[f], p.y[f]])
        u_g[wet] = griddata(pts, p.u[f], (xx[wet], yy[wet]), method="linear")
        v_g[wet] = griddata(pts, p.v[f], (xx[wet], yy[wet]), method="linear")
    return {"x": xg, "y": yg, "vorticity": omega, "u": u_g, "v": v_g}


JUMP_LENGTH_DEFINITION = (
    "time-averaged surface: from the mean toe to the first x from which the window-mean "
    f"surface stays within {100 * jm.LEVEL_BAND:g} % of y2 with |slope| <= {jm.LEVEL_SLOPE:g} "
    f"(least squares over {jm.LEVEL_BASE_Y2:g} y2) up to the y2 section")
RISE_LENGTH_DEFINITION = (
    "time-averaged surface: from the mean toe to the first x where the window-mean depth "
    f"reaches {100 * (1 - jm.LEVEL_BAND):g} % of its largest value downstream of the toe "
    "(the end of the rise; it needs no level tail, which a corrugated bed's drag does not "
    "leave)")
ROLLER_LENGTH_DEFINITION = (
    "time-averaged surface velocity: from the mean toe to the surface stagnation point, where "
    f"the window-mean u of the fluid within {jd.SURFACE_BAND_DX:g} dx below the surface turns "
    "positive for good up to the y2 section")


def summarise(flume: Flume, series: dict[str, np.ndarray], t0: float, t1: float,
              profile: dict[str, np.ndarray] | None = None,
              batches: dict[str, np.ndarray] | None = None,
              reach_end: float | None = None) -> dict[str, float | int | bool | str | None]:
    """Time averages (+- std) of the measured series over [t0, t1] [s] and derived figures.

    Parameters
    ----------
    flume : Flume
        The flume.
    series : dict of ndarray, shape (k,) each
        The probe's series (:class:`FlumeRun`); a series an older checkpoint lacks is left
        out of the summary.
    t0, t1 : float
        Averaging window [s].
    profile : dict of ndarray, shape (m,) each, optional
        Window means per column: ``x`` [m], ``eta`` [m], ``u_surface`` [m/s]
        (:meth:`FlumeProbe.surface_profile`), for the lengths of the mean jump; without it
        they are NaN with a reason.
    batches : dict of ndarray, shape (n_batches, m) each, optional
        Batch means of ``eta`` and ``u_surface`` (:meth:`FlumeProbe.surface_batches`): the
        ``_std`` of those lengths is their spread over the batches (NaN without).
    reach_end : float, optional
        End [m] of the reach the lengths are measured in (default: the whole profile). The
        flume's is the y2 section: downstream of it the outlet draws the mean surface down
        (by 1.1 % of y2 with a slope of -0.012 to -0.018 over the last y2 in the CI-size
        flume), which is no part of the jump.

    Returns
    -------
    dict
        Means and ``_std`` of the series, and: ``jump_length`` [m] (Hager's L_j on the mean
        surface, :func:`sph.measurement.jump_diagnostics.levelling_point`, with
        ``jump_length_definition`` and ``jump_length_reason``, '' when found),
        ``rise_length`` [m] (toe to the end of the mean surface's rise,
        :func:`sph.measurement.jump_diagnostics.rise_end`: found also where the surface never levels
        out, on a corrugated bed; with its ``_definition`` and ``_reason``),
        ``jump_length_instantaneous`` [m] (the time mean of x_end - x_toe of each sample,
        x_end where the depth first reaches 0.95 y2), ``roller_length`` [m] (toe to the
        surface stagnation point of the mean flow, :func:`sph.measurement.jump_diagnostics.
        stagnation_point`, with ``roller_length_definition`` and ``roller_length_reason``),
        ``bed_force`` [N/m] (the bed's drag between the y1 and y2 sections), and the bed
        shear coefficient three ways, each over rho0 g y1^2 / 2 with the measured y1:
        ``eps`` from ``bed_force``, ``eps_momentum`` from rho0 (M1 - M2), and
        ``eps_momentum_defect`` = 1 - Y^2 + 2 F1^2 (1 - 1/Y), Y = y2 / y1 (Belanger's balance
        with a bed shear force, Rajaratnam 1965, from the depths alone; d eps / d y2 is
        -2 Y / y1 + 2 F1^2 / (Y^2 y1), -93 per m at y1 = 0.1 m, F1 = 4, so a quarter row of
        y2 at 4 particles per y1 moves it by 0.6). ``eps`` includes the bed particles' share
        of the water's pressure gradient, which is no momentum loss
        (:meth:`FlumeProbe.bed_drag`).
    """
    t = series["t"]
    out: dict[str, float | int | bool | str | None] = {}
    for key in ("y1", "y2", "x_toe", "E1", "E2", "EL_over_E1", "tailwater", "q2",
                "y2_momentum", "beta2", "M2", "M1", "bed_force"):
        if key not in series:  # a run restored from a checkpoint older than the measure
            continue
        st = jm.time_statistics(t, series[key], t0, t1)
        out[key] = st.mean
        out[f"{key}_std"] = st.std
        if key in ("y2", "x_toe"):
            out[f"{key}_sem"] = st.sem
    length = series["x_end"] - series["x_toe"]
    st = jm.time_statistics(t, length, t0, t1)
    out["jump_length_instantaneous"], out["jump_length_instantaneous_std"] = st.mean, st.std
    out.update(_mean_lengths(out, profile, batches, reach_end))
    q = flume.q
    y1 = float(out["y1"])  # type: ignore[arg-type]
    if y1 > 0:
        v1 = q / y1
        f1_mean = v1 / math.sqrt(flume.g * y1)
        out.update({"v1": v1, "F1": f1_mean})
        if f1_mean > 1.0:
            ref = belanger(y1, v1, flume.g)
            out.update({"y2_belanger": ref.y2, "EL_over_E1_belanger": ref.EL_over_E1})
        else:
            # the y1 section lies in a drowned jump (the toe crept to the gate: F1 = 8 at 5
            # per y1, docs/validation.md): no conjugate depth to compare with
            out.update({"warning": f"the stream read at the y1 section is subcritical "
                                   f"(F1 = {f1_mean:.2f}): the jump has drowned at the gate; "
                                   f"no Belanger reference"})
    f1 = series["y1"]
    with np.errstate(invalid="ignore", divide="ignore"):
        froude = q / f1 / np.sqrt(flume.g * f1)
    st = jm.time_statistics(t, froude, t0, t1)
    out["F1_std"] = st.std
    out["efficiency"] = 1.0 - float(out["EL_over_E1"])  # type: ignore[arg-type]
    out["q"] = q
    win = jm.steady_window(t, series["y2"], window=0.5 * (t1 - t0), rel_tol=STEADY_REL_TOL)
    out["steady"] = bool(win.steady and win.t_start <= t0 + 1e-9)
    out["steady_from_s"] = win.t_start if win.steady else None
    in_window = (t >= t0) & (t <= t1)
    toe = series["x_toe"][in_window]
    out["toe_missing_fraction"] = float(np.mean(~np.isfinite(toe))) if toe.size else 1.0
    out.update(_shear_coefficients(flume, out, series, t0, t1))
    return out


def _batch_means(samples: np.ndarray, n_batches: int) -> np.ndarray:
    """Means over `n_batches` consecutive batches of the rows of `samples` (shape (N, m)),
    column by column over the finite entries (NaN where a batch has none), shape
    (n_batches, m)."""
    out = np.full((n_batches, samples.shape[1]), np.nan)
    for b, rows in enumerate(np.array_split(np.arange(samples.shape[0]), n_batches)):
        a = samples[rows]
        ok = np.isfinite(a)
        n = ok.sum(axis=0)
        np.divide(np.where(ok, a, 0.0).sum(axis=0), n, out=out[b], where=n > 0)
    return out


def _mean_lengths(out: dict[str, float | int | bool | str | None],
                  profile: dict[str, np.ndarray] | None,
                  batches: dict[str, np.ndarray] | None,
                  reach_end: float | None) -> dict[str, float | str]:
    """Jump and roller length of the window-mean flow (:func:`summarise`), with the spread of
    each over the batch means (std, NaN with fewer than 2 batches giving one)."""
    x_toe = float(out.get("x_toe", math.nan))  # type: ignore[arg-type]
    y2 = float(out.get("y2", math.nan))  # type: ignore[arg-type]
    res: dict[str, float | str] = {"jump_length_definition": JUMP_LENGTH_DEFINITION,
                                   "rise_length_definition": RISE_LENGTH_DEFINITION,
                                   "roller_length_definition": ROLLER_LENGTH_DEFINITION}
    x = np.asarray(profile["x"]) if profile is not None else np.zeros(0)
    keep = x <= (math.inf if reach_end is None else reach_end)

    def jump(eta: np.ndarray) -> jm.MeanLength:
        # depths above the upstream bed (the crest level on a corrugated bed), as y2's
        return jm.levelling_point(x[keep], eta[keep], 0.0, x_toe, y2)

    def rise(eta: np.ndarray) -> jm.MeanLength:
        return jm.rise_end(x[keep], eta[keep], 0.0, x_toe)

    def roller(us: np.ndarray) -> jm.MeanLength:
        return jm.stagnation_point(x[keep], us[keep], x_toe)

    for key, measure, field in (("jump_length", jump, "eta"), ("rise_length", rise, "eta"),
                                ("roller_length", roller, "u_surface")):
        if profile is None or field not in profile:
            mean = jm.MeanLength(math.nan, math.nan, False, "no time-averaged profile")
        else:
            mean = measure(profile[field])
        spread = math.nan
        if batches is not None and field in batches and profile is not None:
            vals = np.array([measure(row).length for row in batches[field]])
            vals = vals[np.isfinite(vals)]
            if vals.size >= 2:
                spread = float(np.std(vals, ddof=1))
        res.update({key: mean.length, f"{key}_std": spread, f"{key}_reason": mean.reason})
    return res


def _shear_coefficients(flume: Flume, out: dict[str, float | int | bool | str | None],
                        series: dict[str, np.ndarray], t0: float,
                        t1: float) -> dict[str, float]:
    """The bed shear coefficient eps = F / (rho0 g y1^2 / 2) (:func:`summarise`) from the
    bed force, from the momentum fluxes and from Belanger's balance of the depths."""
    nan = math.nan
    y1 = float(out.get("y1", nan))  # type: ignore[arg-type]
    y2 = float(out.get("y2", nan))  # type: ignore[arg-type]
    f1 = float(out.get("F1", nan))  # type: ignore[arg-type]
    res = dict.fromkeys(("eps", "eps_std", "eps_momentum", "eps_momentum_std",
                         "eps_momentum_defect"), nan)
    if not y1 > 0.0:
        return res
    norm = 0.5 * flume.rho0 * flume.g * y1 * y1  # [N/m]
    if "bed_force" in out:
        res["eps"] = float(out["bed_force"]) / norm  # type: ignore[arg-type]
        res["eps_std"] = float(out["bed_force_std"]) / norm  # type: ignore[arg-type]
    if "M1" in series and "M2" in series:
        st = jm.time_statistics(series["t"], series["M1"] - series["M2"], t0, t1)
        res["eps_momentum"] = flume.rho0 * st.mean / norm
        res["eps_momentum_std"] = flume.rho0 * st.std / norm
    if y2 > 0.0 and math.isfinite(f1):
        ratio = y2 / y1
        res["eps_momentum_defect"] = 1.0 - ratio ** 2 + 2.0 * f1 ** 2 * (1.0 - 1.0 / ratio)
    return res


def flume_from_case(case: Case, **overrides: object) -> Flume:
    """The SPH flume of a case file's scene and ``[numerics.sph]`` (keyword overrides win).

    The flume's x = 0 is the gate (or the inflow section); the scene's toe target and bed
    are shifted to it. The SPH domain is sized from the jump (module docstring), not from
    ``[channel] length``: a laboratory channel's full length is not needed to hold the jump.

    Raises
    ------
    InputError
        For what the flume does not model: a reservoir scene (:mod:`sph.scenarios.reservoir` runs
        it) and a weir control (not yet; docs/flume.md).
    """
    from dataclasses import replace

    sc = case.scene
    num = case.sph
    if sc.inflow is None:
        raise InputError(
            f"scene {sc.name!r}: the SPH flume needs an [inflow]; a [reservoir] scene (Lopez "
            "et al. 2010) runs as a reservoir release: sph.scenarios.reservoir.reservoir_from_case")
    if sc.control.kind == "weir":
        raise InputError(
            f"scene {sc.name!r}: [control] kind = 'weir' is not run by the SPH flume yet; use "
            "'depth' or 'tailgate'")
    x0 = sc.gate.position if sc.gate is not None else 0.0
    bed = None
    if not sc.bed.is_smooth:
        bed = replace(sc.bed, start=sc.bed.start - x0, end=sc.bed.end - x0)
    target = sc.control.target_toe
    kw: dict[str, object] = dict(
        y1=sc.inflow.y1, v1=sc.inflow.v1, dx=num.resolve_dx(sc.inflow.y1),
        tailwater=sc.control.depth, bed=bed,
        x_toe=None if target is None else target - x0,
        hold_toe=sc.control.kind == "tailgate", alpha=num.alpha, cfl=num.cfl,
        viscosity=num.viscosity, eddy_coefficient=num.eddy_coefficient, nu=sc.fluid.nu,
        rho0=sc.fluid.rho, g=sc.fluid.g, boundary=num.boundary, mls_every=num.mls_every)
    kw.update(overrides)
    if num.wall_distance != WALL_DISTANCES[0] and "closure_spec" not in overrides:
        # the mixing length's other wall distance: a closure object of the flume's own
        # (overridden) viscosity and coefficients
        kw["closure_spec"] = closure_named(str(kw["viscosity"]), alpha=float(kw["alpha"]),
                                           nu=float(kw["nu"]),
                                           wall_distance=num.wall_distance)
    flume = Flume(**kw)  # type: ignore[arg-type]
    # refused here, before a caller creates its output folder (build checks again)
    flume.check_resources(f"SPH flume of scene {sc.name!r}")
    return flume
