"""A reservoir released under a sluice gate into a basin closed by a weir (SI, per unit width).

The validation case of the source paper (Syamsuri & Bhimadi, sections "Initial Condition and
Boundary Condition" and "Results and Discussion", Table 1), the set-up of Lopez, Marivela &
Garrote (2010, J. Hydraul. Res. 48 Extra Issue, 142-158)::

    x = -L_r .. 0            reservoir: still water of depth H0 at rest, hydrostatic density
    x = 0 .. 3 dx            the gate: a plate of dynamic boundary particles from the opening a
                             up to above the water (the gate is open from t = 0)
    x = 0 .. L_b             the basin, bed at y = 0: dry at t = 0, or still water of depth
                             h_b <= P (``basin_depth``) held by the weir
    x = L_b .. L_b + 3 dx    a weir plate of height P (sharp-crested: 3 dx thick)
    x > L_b + dx             water that has passed the weir's crest edge: removed (kind
                             INACTIVE, parked outside the grid) and counted

All walls are dynamic boundary particles (Crespo et al. 2007) in three layers
(:func:`sph.engine.walls.polyline_walls`): the back wall, the bed and the weir's upstream face are
one polyline, so the corners are filled; the gate is a second one. A plate three layers thick is
a two-sided wall: the kernel support 2h = 2.6 dx does not reach through it. Their pressure is
extrapolated from the fluid (Adami et al. 2012) by default: with the continuity density of
the engine's dynamic walls the stream slows down along the bed (``ReservoirRelease``).

Speed of sound: the Mach rule c0 = 10 max|v| with max|v| = sqrt(2 g H0), Torricelli's speed of
the water leaving a reservoir of depth H0 (the fastest the flow can get: it falls at most H0).

Mass balance: every particle has the same mass, so ``initial = in the domain + passed over the
weir`` holds exactly unless a particle is lost some other way; :meth:`WeirOutlet.mass_balance`
reports the difference.

Measuring the jump (:func:`measure_jump`, every ``output_every`` seconds) on the clear-water
depth of basin columns ``BIN_DX`` spacings wide (fluid volume over column width, as the flume
does: spray and the roller's air do not raise it):

- the gate discharge q_g: the mean volume flux of the first ``Q_COLUMNS`` columns downstream
  of the vena contracta, which lies about one opening downstream of a sharp-edged gate
  (Henderson 1966, Open Channel Flow); the search starts at x_vc = gate plate +
  ``VENA_CONTRACTA`` openings;
- the toe (the paper's jump front X_in): the first x downstream of x_vc where the depth rises
  through the critical depth y_c = (q_g^2/g)^(1/3) of that discharge and stays above it for
  ``TOE_PERSIST`` columns. y_c needs no y1 or y2 (the rule is not circular), lies inside every
  jump (y1 < y_c < y2) and is where a stationary jump turns the stream subcritical;
- y1: the minimum depth of the columns between x_vc and the toe (the supercritical stream
  after the vena contracta thickens downstream by friction), v1 the column's volume flux over
  y1 (the depth-averaged velocity), F1 = v1 / sqrt(g y1), and Belanger's y2 of that (y1, F1),
  as the paper's Table 1 does (absolute v1, the jump's own motion ignored; :func:`moving_jump`
  adds the toe speed w and Belanger's y2 of the relative inflow v1 - w);
- y2: the largest mean depth over a window ``Y2_WINDOW`` Belanger-y2 long lying inside the
  reach from the toe to one jump length downstream (``Y2_REACH`` x Belanger's y2, the USBR
  jump length ~6 y2), cut at the water front and ``WEIR_CLEARANCE`` weir heights before the
  weir (its draw-down). Downstream of a stationary roller this is the mean depth of the
  subcritical pool; on the moving bore before the weir is reached, the mean depth of its head.

Where the rule finds no toe (the stream supercritical throughout, :func:`froude_minimum`
> 1), y1, F1 and y2 are NaN: a measurement, not an error.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from reference.checks import positive
from reference.errors import InputError
from reference.hydraulics import belanger, critical_depth
from reference.measurement import first_rise, time_statistics
from sph.engine.closures import closure_named
from sph.engine.particles import Particles, fluid_block
from sph.engine.physics import FLUID, INACTIVE
from sph.engine.resources import ParticleEstimate, check_memory
from sph.engine.simulation import Callback, Domain, Scheme, Simulation
from sph.engine.walls import polyline_walls
from sph.io.checkpoint import advance, restore
from sph.measurement.jump_diagnostics import free_surface

if TYPE_CHECKING:
    from reference.scene import Case
    from sph.io.checkpoint import Checkpointer

WALL_LAYERS = 3  # boundary layers (3 dx >= the support 2h = 2.6 dx)
VISCOSITY_MODELS = ("artificial", "sps")
BIN_DX = 5  # measuring columns are 5 dx wide (1 m at dx = 0.2 m): the depth of a 1-dx
# column steps by dx (25 % of y1 = 0.8 m at dx = 0.2 m), of a 5-dx column by dx/5
VENA_CONTRACTA = 1.0  # the stream is measured from this many openings past the gate plate
Q_COLUMNS = 3  # the gate discharge: mean flux of the first 3 columns of the stream (one column
# scatters by +-10 %: 6.6-7.9 m^2/s between outputs at dx = 0.2 m)
Y2_WINDOW = 1.0  # y2 window length in units of Belanger's y2
Y2_REACH = 6.0  # y2 is searched this many Belanger y2 downstream of the toe (jump length)
WEIR_CLEARANCE = 3.0  # y2 window stops this many weir heights before the weir (draw-down)
TABLE_TIMES = (5.0, 10.0, 15.0, 20.0)  # the paper's Table 1 and Fig. 5 [s]
BORE_WINDOW = 1.0  # s: the toe speed is fitted over +-1 s (5 outputs at 0.5 s)
STEADY_FROM = 10.0  # "The steady condition is reached after 10 seconds" (paper, Fig. 4) [s]
NU_WATER = 1.0e-6


@dataclass(frozen=True)
class ReservoirRelease:
    """Scene and numerics of the reservoir release (module docstring).

    Attributes
    ----------
    reservoir_length : float
        Length of the still water upstream of the gate [m].
    depth : float
        Still-water depth H0 [m].
    opening : float
        Gate opening a above the bed [m], < depth.
    basin_length : float
        Basin from the gate (x = 0) to the weir's upstream face [m].
    weir_height : float
        Weir crest height P above the bed [m].
    basin_depth : float
        Still water in the basin at t = 0 [m], 0 (dry, the default) to P: the level the weir
        holds once the basin has filled. Not given by the paper; with a dry basin no jump can
        form (docs/flume.md, "The reservoir release").
    dx : float
        Particle spacing [m]; every length above must be a whole number of spacings (the
        lattice then fills the reservoir and meets the walls exactly), the opening at least
        2 dx and the weir at least one.
    t_end : float
        Simulated time [s].
    output_every : float
        Interval of the measurements (and snapshots) [s].
    viscosity : str
        "sps" (laminar nu + the SPS closure, the paper's SPH2) or "artificial" (SPH1).
    alpha, delta, cfl : float
        Artificial viscosity, density diffusion and Courant factor (:class:`Scheme`).
    eps_xsph : float
        XSPH coefficient. 0 by default: with the paper's 0.5 the flume's jumps stopped with
        particles clumped under the roller (docs/flume.md, "Where it fails").
    c0_factor : float
        c0 over Torricelli's speed sqrt(2 g H0) (the Mach rule: 10).
    max_density_error : float
        Health bound on |rho/rho0 - 1| (0.3, as the flume: single particles torn from a jet
        reach 10-20 % while the flow is sound).
    wall_pressure : str
        "extrapolated" (Adami et al. 2012; :mod:`sph.engine.wall_pressure`, the default) or
        "continuity" (the engine's dynamic boundary particles). With continuity walls the
        stream decelerates along the bed (measured at dx = 0.2 m: bottom-row speed 12 m/s at
        1 s, 4.6 m/s at 4 s; the water body reaches the weir only after 20 s); with
        extrapolated walls it keeps 12 m/s over the 40 m it has covered at 4 s (dx = 0.25 m).
    wall_viscosity : float
        Factor on the artificial and laminar viscosity of fluid-wall pairs (0: free slip
        for them).
    density_diffusion : str
        "molteni" (Molteni & Colagrossi 2009) or "fourtakas" (Fourtakas et al. 2019, the
        hydrostatic part taken off) (:class:`Scheme`).
    wall_delta : float
        Factor on the density diffusion of fluid-wall pairs (:class:`Scheme`).
    mls_every : int
        MLS density filter (the paper's eqs. 13-18) every this many steps; 0: off.
    nu, rho0, g : float
        Kinematic viscosity [m^2/s], density [kg/m^3], gravity [m/s^2].
    """

    reservoir_length: float = 77.0
    depth: float = 10.0
    opening: float = 1.0
    basin_length: float = 115.0
    weir_height: float = 1.0
    basin_depth: float = 0.0
    dx: float = 0.2
    t_end: float = 20.0
    output_every: float = 0.5
    viscosity: str = "sps"
    alpha: float = 0.01
    delta: float = 0.1
    cfl: float = 0.2
    eps_xsph: float = 0.0
    c0_factor: float = 10.0
    max_density_error: float = 0.3
    wall_pressure: str = "extrapolated"
    wall_viscosity: float = 1.0
    density_diffusion: str = "molteni"
    wall_delta: float = 1.0
    mls_every: int = 0
    nu: float = NU_WATER
    rho0: float = 1000.0
    g: float = 9.81

    def __post_init__(self) -> None:
        for name in ("reservoir_length", "depth", "opening", "basin_length", "weir_height",
                     "dx", "t_end", "output_every", "cfl", "c0_factor", "max_density_error",
                     "nu", "rho0", "g"):
            positive(getattr(self, name), f"reservoir release: {name}",
                     "a scene value in SI units")
        for name in ("alpha", "delta", "eps_xsph", "wall_viscosity", "wall_delta",
                     "basin_depth"):
            val = getattr(self, name)
            if not (isinstance(val, int | float) and math.isfinite(val) and val >= 0):
                raise InputError(f"reservoir release: {name} = {val!r} must be >= 0")
        if self.viscosity not in VISCOSITY_MODELS:
            raise InputError(f"reservoir release: viscosity = {self.viscosity!r} must "
                             f"be one of {', '.join(VISCOSITY_MODELS)} (the 'eddy' and "
                             "'mixing_length' closures are the jump flume's)")
        if self.opening >= self.depth:
            raise InputError(
                f"reservoir release: gate opening {self.opening} m must be below the still-water "
                f"depth {self.depth} m, or the gate holds no water back")
        for name in ("reservoir_length", "depth", "opening", "basin_length", "weir_height",
                     "basin_depth"):
            n = getattr(self, name) / self.dx
            if abs(n - round(n)) > 1e-6 * max(1.0, n):
                raise InputError(
                    f"reservoir release: {name} = {getattr(self, name)} m is not a whole number "
                    f"of spacings dx = {self.dx} m ({n:.4g}); choose a dx that divides it "
                    "(e.g. 0.25, 0.2, 0.1 m for the Lopez case)")
        if round(self.opening / self.dx) < 2:
            raise InputError(
                f"reservoir release: dx = {self.dx} m leaves fewer than 2 particles in the gate "
                f"opening {self.opening} m; use dx <= {self.opening / 2:g} m")
        if self.weir_height >= self.depth:
            raise InputError(
                f"reservoir release: weir height {self.weir_height} m must be below the "
                f"still-water depth {self.depth} m, or no water can pass it")
        if self.basin_depth > self.weir_height:
            raise InputError(
                f"reservoir release: basin depth {self.basin_depth} m must not exceed the weir "
                f"height {self.weir_height} m: still water above the crest would spill at t = 0")
        if self.output_every > self.t_end:
            raise InputError(
                f"reservoir release: output_every = {self.output_every} s exceeds t_end = "
                f"{self.t_end} s")

    # -- derived quantities ------------------------------------------------------------------
    @property
    def v_max(self) -> float:
        """Torricelli's speed sqrt(2 g H0) [m/s], the largest the release can reach."""
        return math.sqrt(2.0 * self.g * self.depth)

    @property
    def c0(self) -> float:
        """Speed of sound [m/s]: c0_factor x Torricelli's speed."""
        return self.c0_factor * self.v_max

    @property
    def plate(self) -> float:
        """Thickness of the gate and weir plates [m] (WALL_LAYERS spacings)."""
        return WALL_LAYERS * self.dx

    @property
    def x_weir(self) -> float:
        """Weir's upstream face [m]."""
        return self.basin_length

    @property
    def x_remove(self) -> float:
        """Water past this x, one spacing behind the weir's upstream face, has passed the
        weir [m]. The nappe of a sharp-crested weir springs from the upstream edge of the
        crest; the plate behind is only as thick as the walls need. Removing the water only
        past the plate's downstream face let a particle falling down that face cross the
        bed (measured in the scaled-down test case with extrapolated walls)."""
        return self.basin_length + self.dx

    @property
    def wall_top(self) -> float:
        """Top of the back wall and the gate [m]: the still water plus 10 %, on the lattice."""
        return math.ceil(round(1.1 * self.depth / self.dx, 6)) * self.dx

    @property
    def n_fluid(self) -> int:
        """Fluid particles of the lattice reservoir."""
        return round(self.reservoir_length / self.dx) * round(self.depth / self.dx)

    @property
    def n_basin(self) -> int:
        """Fluid particles of the basin's still water: the lattice from the gate's upstream face
        to the weir, less the rows of the gate plate above the opening."""
        cols, rows = round(self.basin_length / self.dx), round(self.basin_depth / self.dx)
        under_gate = min(rows, round(self.opening / self.dx))
        return cols * rows - WALL_LAYERS * (rows - under_gate)

    def scheme(self) -> Scheme:
        """The WCSPH scheme of this scene (its viscous terms from :mod:`sph.engine.closures`)."""
        terms = closure_named(self.viscosity, alpha=self.alpha, nu=self.nu).terms(0.0)
        return Scheme(dx=self.dx, c0=self.c0, alpha=terms.alpha, nu0=terms.nu0,
                      sps=terms.sps, delta=self.delta, mls_every=self.mls_every,
                      eps_xsph=self.eps_xsph, cfl=self.cfl,
                      max_density_error=self.max_density_error, rho0=self.rho0,
                      wall_pressure=self.wall_pressure, wall_viscosity=self.wall_viscosity,
                      density_diffusion=self.density_diffusion, wall_delta=self.wall_delta,
                      gravity=(0.0, -self.g))

    def domain(self) -> Domain:
        """Box the fluid must stay in [m]: the walls plus room for the splash at the weir
        (a 14 m/s jet thrown up rises v^2/2g = H0: the domain reaches 2 H0 above the wall
        tops)."""
        pad = (WALL_LAYERS + 1) * self.dx
        return Domain(xmin=-self.reservoir_length - pad, xmax=self.x_remove + pad,
                      ymin=-pad, ymax=self.wall_top + 2.0 * self.depth, bottom=-0.5 * self.dx)

    # -- building ----------------------------------------------------------------------------
    def particle_estimate(self) -> ParticleEstimate:
        """Particles :meth:`build` will make, from the geometry (no arrays): the lattice
        reservoir (exact) and ``WALL_LAYERS`` layers along the back wall, the bed, the weir
        face and the gate. Removed water is parked, not appended, so there is no pool."""
        dx, top = self.dx, self.wall_top
        outline = top + self.reservoir_length + self.basin_length + self.weir_height
        corners = 2 * WALL_LAYERS * WALL_LAYERS  # the two wedge fills behind the bed's ends
        line = WALL_LAYERS * (outline + (top - self.opening)) / dx + corners
        return ParticleEstimate(area=float(self.n_fluid + self.n_basin), line=line, dx=dx)

    def check_resources(self, what: str = "SPH reservoir release") -> None:
        """Refuse (InputError) a release whose particles would not fit in memory."""
        check_memory(self.particle_estimate(), what, lambda d: (
            f"use dx >= {d:.2g} m (a divisor of the lengths) or a shorter reservoir "
            f"({self.reservoir_length:g} m) or basin ({self.basin_length:g} m)"))

    def build(self) -> ReservoirSetup:
        """Particles (water, walls), scheme, domain and the weir outlet.

        Raises
        ------
        InputError
            If the particles would not fit in memory (:meth:`check_resources`).
        """
        self.check_resources()
        s = self.scheme()
        dx, top, lr = self.dx, self.wall_top, self.reservoir_length
        water = fluid_block(-lr, 0.0, lr, self.depth, dx, s.rho0, s.c0, self.g)
        if self.basin_depth > 0.0:
            basin = fluid_block(0.0, 0.0, self.basin_length, self.basin_depth, dx, s.rho0, s.c0,
                                self.g)
            # not inside the gate plate (0 < x < 3 dx above the opening)
            water = Particles.concat(water, basin.subset(
                ~((basin.x < self.plate) & (basin.y > self.opening))))

        def still(x: np.ndarray) -> np.ndarray:  # surface over the walls at t = 0
            return np.where(x < 0.0, self.depth, self.basin_depth)

        # back wall, bed, weir face: fluid on the left of (-L, top) -> (-L, 0) -> (L_b, 0) ->
        # (L_b, P), i.e. inside; the layers lie behind the faces (x < -L, y < 0, x > L_b)
        outline = np.array([[-lr, top], [-lr, 0.0], [self.x_weir, 0.0],
                            [self.x_weir, self.weir_height]])
        walls = polyline_walls(outline, dx, s.rho0, layers=WALL_LAYERS, side=+1,
                               surface=still, c0=s.c0, g=self.g)
        # the gate: upstream face at x = 0 from the top down to the lip at the opening, fluid
        # on the right of the downward direction (x < 0); the plate fills 0 < x < 3 dx
        gate_line = np.array([[0.0, top], [0.0, self.opening]])
        gate = polyline_walls(gate_line, dx, s.rho0, layers=WALL_LAYERS, side=-1,
                              surface=lambda x: np.full(np.shape(x), self.depth), c0=s.c0,
                              g=self.g)
        particles = Particles.concat(water, walls, gate)
        dom = self.domain()
        # left of and above the domain by more than the simulation's grid margin (4 h):
        # clamped into the grid's corner cell, which no fluid particle's stencil reaches
        park = (dom.xmin - 8.0 * s.h, dom.ymax + 8.0 * s.h)
        outlet = WeirOutlet(x_remove=self.x_remove, park=park, rho0=s.rho0)
        return ReservoirSetup(self, particles, s, dom, outlet, outline, gate_line,
                              n_walls=walls.n, n_gate=gate.n)


@dataclass
class WeirOutlet:
    """Removes the water that has passed the weir (a :class:`sph.engine.simulation.StepBoundary`).

    A FLUID particle whose x exceeds ``x_remove`` (one spacing past the weir face) is set
    INACTIVE and parked at ``park`` (skipped by every pair loop, as the flume's pool is), and
    counted.

    Attributes
    ----------
    x_remove : float
        Removal line [m].
    park : tuple of float
        Parking point [m], outside the domain.
    rho0 : float
        Density given to parked particles [kg/m^3].
    n_passed : int
        Particles removed so far.
    n_fluid0 : int
        Fluid particles at the start (set by :meth:`start`).
    """

    x_remove: float
    park: tuple[float, float]
    rho0: float
    n_passed: int = 0
    n_fluid0: int = -1

    def start(self, sim: Simulation) -> None:
        """Record the initial fluid count (called once, before the first step)."""
        self.n_fluid0 = int(np.count_nonzero(sim.p.kind == FLUID))

    def after_drift(self, sim: Simulation, dt: float) -> None:
        """Remove the fluid particles past the weir after the drift by dt [s]."""
        p = sim.p
        gone = (p.kind == FLUID) & (p.x > self.x_remove)
        if gone.any():
            self.n_passed += int(np.count_nonzero(gone))
            p.kind[gone] = INACTIVE
            p.x[gone] = self.park[0]
            p.y[gone] = self.park[1]
            p.u[gone] = 0.0
            p.v[gone] = 0.0
            p.rho[gone] = self.rho0

    def mass_balance(self, sim: Simulation) -> dict[str, float]:
        """Mass bookkeeping [kg/m]: initial, in the domain, passed over the weir, and the
        relative error (initial - in domain - passed) / initial (exactly 0 unless a particle
        is lost some other way)."""
        m = sim.s.mass
        n_now = int(np.count_nonzero(sim.p.kind == FLUID))
        return {"mass_initial": m * self.n_fluid0, "mass_in_domain": m * n_now,
                "mass_passed_weir": m * self.n_passed,
                "mass_balance_error": (self.n_fluid0 - n_now - self.n_passed)
                / max(self.n_fluid0, 1)}


@dataclass
class ReservoirSetup:
    """A built reservoir release: what :class:`Simulation` needs, plus the geometry."""

    release: ReservoirRelease
    particles: Particles
    scheme: Scheme
    domain: Domain
    outlet: WeirOutlet
    outline: np.ndarray  # (4, 2) back wall - bed - weir face polyline [m]
    gate_line: np.ndarray  # (2, 2) gate face polyline [m]
    n_walls: int = 0
    n_gate: int = 0


# --- measuring ------------------------------------------------------------------------------


def basin_columns(x: np.ndarray, u: np.ndarray, kind: np.ndarray, dx: float,
                  edges: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clear-water depth and volume flux of the columns ``[edges[k], edges[k+1])``.

    Parameters
    ----------
    x, u : ndarray, shape (n,)
        Particle x [m] and horizontal velocity [m/s].
    kind : ndarray of int, shape (n,)
        Particle kinds; FLUID particles count.
    dx : float
        Spacing [m]; each fluid particle stands for dx^2 of water.
    edges : ndarray, shape (m + 1,)
        Column edges [m], increasing.

    Returns
    -------
    xc, depth, q : ndarray, shape (m,)
        Column centres [m], depth = count dx^2 / width [m], unit discharge = dx^2 sum u /
        width [m^2/s] (so q / depth is the mean u of the column's particles).
    """
    f = kind == FLUID
    width = np.diff(edges)
    k = np.searchsorted(edges, x[f], side="right") - 1
    ok = (k >= 0) & (k < width.size)
    counts = np.bincount(k[ok], minlength=width.size).astype(float)
    flux = np.bincount(k[ok], weights=u[f][ok], minlength=width.size)
    xc = 0.5 * (edges[:-1] + edges[1:])
    return xc, counts * dx * dx / width, flux * dx * dx / width


def _window_max_mean(xc: np.ndarray, depth: np.ndarray, lo: float, hi: float,
                     length: float) -> float:
    """Largest mean depth over windows of ``length`` [m] (whole columns) inside [lo, hi]."""
    sel = (xc >= lo) & (xc <= hi)
    d = depth[sel]
    if d.size == 0:
        return math.nan
    width = float(xc[1] - xc[0]) if xc.size > 1 else length
    k = max(1, min(d.size, round(length / width)))
    means = np.convolve(d, np.full(k, 1.0 / k), mode="valid")
    return float(np.max(means))


def measure_jump(xc: np.ndarray, depth: np.ndarray, q: np.ndarray, x_vc: float,
                 x_stop: float, weir_height: float, g: float) -> dict[str, float]:
    """The jump in one basin depth profile (rules of the module docstring).

    Parameters
    ----------
    xc, depth, q : ndarray, shape (m,)
        Column centres [m], clear-water depths [m] and unit discharges [m^2/s]
        (:func:`basin_columns`) over the basin.
    x_vc : float
        Start of the supercritical stream (the vena contracta) [m].
    x_stop : float
        End of the reach that may hold the jump [m] (the weir face, or the water front).
    weir_height : float
        Weir height [m] (the y2 window keeps WEIR_CLEARANCE of them off the weir).
    g : float
        Gravity [m/s^2].

    Returns
    -------
    dict
        ``q_gate, y_c, x_toe, y1, x1, v1, F1, y2, y2_belanger`` (SI); NaN where the rule
        finds nothing (no jump yet, or the jump at the gate).
    """
    nan = math.nan
    out = {"q_gate": nan, "y_c": nan, "x_toe": nan, "y1": nan, "x1": nan, "v1": nan,
           "F1": nan, "y2": nan, "y2_belanger": nan}
    reach = (xc >= x_vc) & (xc <= x_stop)
    if np.count_nonzero(reach) < 2:
        return out
    xr, dr, qr = xc[reach], depth[reach], q[reach]
    qg = float(np.mean(qr[:Q_COLUMNS]))
    if not (dr[0] > 0 and qg > 0):
        return out
    out["q_gate"] = qg
    yc = float(critical_depth(qg, g))
    out["y_c"] = yc
    toe = first_rise(xr, dr, yc)
    if not math.isfinite(toe):
        return out
    out["x_toe"] = toe
    up = (xr < toe) & (dr > 0)
    if not up.any():
        return out
    i = int(np.flatnonzero(up)[np.argmin(dr[up])])
    y1 = float(dr[i])
    v1 = float(qr[i] / y1)
    out.update(y1=y1, x1=float(xr[i]), v1=v1)
    if not v1 > 0:
        return out
    f1 = v1 / math.sqrt(g * y1)
    out["F1"] = f1
    if f1 <= 1.0:
        return out
    y2b = belanger(y1, v1, g).y2
    out["y2_belanger"] = y2b
    hi = min(toe + Y2_REACH * y2b, x_stop, xc[-1] + 0.5 * (xc[1] - xc[0]) - WEIR_CLEARANCE
             * weir_height)
    out["y2"] = _window_max_mean(xc, depth, toe, hi, Y2_WINDOW * y2b)
    return out


def froude_minimum(xc: np.ndarray, depth: np.ndarray, q: np.ndarray, x_vc: float, dx: float,
                   g: float) -> dict[str, float]:
    """Smallest local Froude number U / sqrt(g d) of the basin columns past ``x_vc`` that
    hold at least one particle layer (d >= dx), and where it is: above 1, the stream is
    supercritical everywhere and holds no jump.

    Parameters
    ----------
    xc, depth, q : ndarray, shape (m,)
        Column centres [m], depths [m], unit discharges [m^2/s] (:func:`basin_columns`).
    x_vc : float
        Start of the stream [m].
    dx : float
        Spacing [m].
    g : float
        Gravity [m/s^2].

    Returns
    -------
    dict
        ``froude_min`` and ``x_froude_min`` [m] (NaN without such a column).
    """
    sel = (xc >= x_vc) & (depth >= dx)
    if not sel.any():
        return {"froude_min": math.nan, "x_froude_min": math.nan}
    fr = q[sel] / depth[sel] / np.sqrt(g * depth[sel])
    i = int(np.argmin(fr))
    return {"froude_min": float(fr[i]), "x_froude_min": float(xc[sel][i])}


class ReservoirProbe:
    """Callback: measures the basin every output and keeps the surface at TABLE_TIMES."""

    def __init__(self, setup: ReservoirSetup) -> None:
        r = setup.release
        self.setup = setup
        w = BIN_DX * r.dx
        self.edges = np.arange(0.0, r.x_weir + 0.5 * w, w)
        self.edges[-1] = r.x_weir  # the last column ends at the weir face
        self.x_vc = r.plate + VENA_CONTRACTA * r.opening
        self.rows: list[dict[str, float]] = []
        self.depths: list[np.ndarray] = []
        self.surfaces: list[dict[str, Any]] = []
        # the surface in columns of one spacing, from the back wall to the weir
        self.surface_edges = np.arange(-r.reservoir_length, r.x_weir + 0.5 * r.dx, r.dx)

    def __call__(self, sim: Simulation) -> None:
        r = self.setup.release
        p = sim.p
        f = p.kind == FLUID
        xc, d, q = basin_columns(p.x, p.u, p.kind, r.dx, self.edges)
        basin = f & (p.x > 0.0)
        tip = float(np.max(p.x[basin])) + 0.5 * r.dx if basin.any() else 0.0
        m = measure_jump(xc, d, q, self.x_vc, min(tip, r.x_weir), r.weir_height, r.g)
        m.update(froude_minimum(xc, d, q, self.x_vc, r.dx, r.g))
        # front of the coherent water: where the depth falls below one particle layer for
        # good (with continuity walls the first water out runs ahead as a thinner film)
        past = xc >= self.x_vc
        m["x_body"] = first_rise(xc[past], -d[past], -r.dx)
        n_res = int(np.count_nonzero(f & (p.x < 0.0)))
        outlet = self.setup.outlet
        # the clear-water depth against the weir (the last column ends at its face)
        m["h_weir"] = float(d[-1]) if d.size else math.nan
        self.rows.append({"t": sim.t, **m, "x_tip": min(tip, r.x_weir),
                          "reservoir_level": n_res * r.dx * r.dx / r.reservoir_length,
                          "n_fluid": float(np.count_nonzero(f)),
                          "n_passed": float(outlet.n_passed)})
        self.depths.append(d)
        if any(abs(sim.t - tt) < 1e-9 for tt in TABLE_TIMES):
            eta = free_surface(p.x, p.y, p.kind, r.dx, self.surface_edges, h=sim.s.h)
            self.surfaces.append({"t": sim.t, "eta": eta})


# --- running --------------------------------------------------------------------------------


@dataclass
class ReservoirResult:
    """A reservoir run's answer (SI units).

    Attributes
    ----------
    release : ReservoirRelease
        The scene.
    series : dict of str to ndarray, shape (k,)
        Every ``output_every``: t, q_gate, y_c, x_toe, y1, x1, v1, F1, y2, y2_belanger,
        froude_min, x_froude_min (:func:`froude_minimum`), x_body (front of the water at
        least one particle layer deep), x_tip (the foremost fluid particle), h_weir (the
        clear-water depth of the column against the weir), reservoir_level (mean depth of
        the reservoir), n_fluid, n_passed; and w,
        F1_moving, y2_belanger_moving (:func:`moving_jump`).
    table : list of dict
        At the paper's times (5, 10, 15, 20 s, those the run reaches): t, y1, v1, F1,
        x_front (the toe), y2, y2_belanger, w (toe speed), y2_belanger_moving
        (:func:`moving_jump`).
    depth : dict
        ``x`` column centres (m,), ``t`` (k,), ``depth`` (k, m): the basin depth profiles.
    surfaces : list of dict
        ``{"t", "eta"}`` at the table times, eta on ``surface_x`` (free surface, NaN: dry).
    surface_x : ndarray
        Column centres of the surfaces [m].
    summary : dict
        JSON-ready summary (module docstring; y1, F1, y2 averaged over the steady part).
    """

    release: ReservoirRelease
    series: dict[str, np.ndarray]
    table: list[dict[str, float]]
    depth: dict[str, np.ndarray]
    surfaces: list[dict[str, Any]]
    surface_x: np.ndarray
    summary: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (arrays as lists; NaN stays NaN: callers clean it for JSON)."""
        return {**self.summary, "table": self.table,
                "series": {k: v.tolist() for k, v in self.series.items()},
                "depth_profiles": {"x": self.depth["x"].tolist(),
                                   "t": self.depth["t"].tolist(),
                                   "depth": self.depth["depth"].tolist()},
                "surfaces": {"x": self.surface_x.tolist(),
                             "profiles": [{"t": s["t"], "eta": s["eta"].tolist()}
                                          for s in self.surfaces]}}


def run_reservoir(release: ReservoirRelease, threads: int | None = None,
                  progress: Callable[..., None] | None = None,
                  snapshots: Callable[[Simulation], None] | None = None,
                  checkpoint: Checkpointer | None = None,
                  resume: str | Path | None = None) -> ReservoirResult:
    """Run the release to ``t_end`` and measure the jump every ``output_every``.

    Parameters
    ----------
    release : ReservoirRelease
        The scene (ignored with `resume`: the checkpoint's runs).
    threads : int, optional
        Numba threads (with `resume`, default: the checkpoint's).
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s) of :meth:`Simulation.run`.
    snapshots : callable, optional
        A callback fn(sim) (e.g. :class:`sph.io.output.SnapshotWriter`) fired every output.
    checkpoint : Checkpointer, optional
        Writes checkpoints on its schedules, on SIGINT/SIGTERM and at the end.
    resume : str or Path, optional
        A folder holding a reservoir checkpoint: continue that run.

    Returns
    -------
    ReservoirResult

    Raises
    ------
    sph.engine.simulation.SimulationError
        When the run fails its health check.
    """
    if resume is not None:
        got = restore(resume, "reservoir", threads)
        sim, release = got.sim, got.state["release"]
        setup, probe = got.state["setup"], got.state["probe"]
    else:
        setup = release.build()
        probe = ReservoirProbe(setup)
        callbacks = [Callback(release.output_every, probe)]
        if snapshots is not None:
            callbacks.append(Callback(release.output_every, snapshots))
        sim = Simulation(setup.particles, setup.scheme, setup.domain, callbacks=callbacks,
                         threads=threads, boundaries=[setup.outlet])
    advance(sim, release.t_end, progress, checkpoint,
            {"release": release, "setup": setup, "probe": probe})
    stats = sim.stats
    series = {k: np.array([row[k] for row in probe.rows]) for k in probe.rows[0]}
    series.update(moving_jump(series, release.g))
    table = table_rows(series)
    summary = summarise(release, series)
    summary.update(setup.outlet.mass_balance(sim))
    summary.update({
        "n_particles": setup.particles.n, "n_fluid0": setup.outlet.n_fluid0,
        "n_boundary": setup.n_walls + setup.n_gate,
        "n_fluid": int(np.count_nonzero(sim.p.kind == FLUID)),
        "n_passed_weir": setup.outlet.n_passed, "n_steps": stats.n_steps,
        "t_end": release.t_end, "wall_time_s": stats.wall_time_s,
        "particle_steps_per_s": stats.particle_steps_per_s, "threads": sim.threads,
        "dx": release.dx, "c0": release.c0, "viscosity": release.viscosity,
        "reservoir_length": release.reservoir_length, "depth": release.depth,
        "opening": release.opening, "basin_length": release.basin_length,
        "weir_height": release.weir_height,
    })
    depth = {"x": 0.5 * (probe.edges[:-1] + probe.edges[1:]), "t": series["t"],
             "depth": np.array(probe.depths)}
    sx = 0.5 * (probe.surface_edges[:-1] + probe.surface_edges[1:])
    return ReservoirResult(release, series, table, depth, probe.surfaces, sx, summary)


def jump_speed(t: np.ndarray, x_toe: np.ndarray, half_window: float = BORE_WINDOW
               ) -> np.ndarray:
    """Speed of the toe [m/s]: the least-squares slope of x_toe(t) over [t - w, t + w].

    Parameters
    ----------
    t, x_toe : ndarray, shape (k,)
        Sample times [s] (increasing) and toe positions [m] (NaN: no jump).
    half_window : float
        w [s].

    Returns
    -------
    ndarray, shape (k,)
        Signed speed along +x; NaN unless the window holds at least 3 samples, all finite.
    """
    out = np.full(t.shape, np.nan)
    for i in range(t.size):
        sel = np.abs(t - t[i]) <= half_window + 1e-9
        if np.count_nonzero(sel) >= 3 and np.all(np.isfinite(x_toe[sel])):
            out[i] = np.polyfit(t[sel], x_toe[sel], 1)[0]
    return out


def moving_jump(series: dict[str, np.ndarray], g: float) -> dict[str, np.ndarray]:
    """Toe speed w and Belanger's y2 in the frame of the moving jump.

    A jump moving at w sees the stream arrive at v1 - w: F1_rel = (v1 - w) / sqrt(g y1) and
    y2 = y1/2 (sqrt(1 + 8 F1_rel^2) - 1) (the paper's Table 1 uses the absolute v1).

    Returns
    -------
    dict
        ``w`` [m/s], ``F1_moving``, ``y2_belanger_moving`` [m], shape (k,) each (NaN where
        the toe speed is unknown or F1_rel <= 1).
    """
    w = jump_speed(series["t"], series["x_toe"])
    y1 = series["y1"]
    with np.errstate(invalid="ignore", divide="ignore"):
        fr = (series["v1"] - w) / np.sqrt(g * y1)
        y2 = np.where(fr > 1.0, 0.5 * y1 * (np.sqrt(1.0 + 8.0 * fr * fr) - 1.0), np.nan)
    return {"w": w, "F1_moving": np.where(fr > 1.0, fr, np.nan), "y2_belanger_moving": y2}


def table_rows(series: dict[str, np.ndarray]) -> list[dict[str, float]]:
    """Rows of the series at TABLE_TIMES (those sampled): t, y1, v1, F1, x_front (the toe),
    y2, y2_belanger, w, y2_belanger_moving."""
    rows = []
    for tt in TABLE_TIMES:
        hit = np.flatnonzero(np.abs(series["t"] - tt) < 1e-9)
        if hit.size:
            i = int(hit[0])
            row = {"t": tt, "x_front": float(series["x_toe"][i])}
            for key in ("y1", "v1", "F1", "y2", "y2_belanger", "w", "y2_belanger_moving"):
                row[key] = float(series[key][i])
            rows.append(row)
    return rows


def summarise(release: ReservoirRelease, series: dict[str, np.ndarray]) -> dict[str, Any]:
    """Means (+- std) of the measured series over the steady part of the run.

    The paper finds y2 steady after 10 s (its Fig. 4); the window is [10 s, t_end], or the
    second half of a run shorter than 20 s.
    """
    t = series["t"]
    t0 = STEADY_FROM if release.t_end >= 2.0 * STEADY_FROM else 0.5 * release.t_end
    out: dict[str, Any] = {"average_from_s": t0}
    for key in ("y1", "v1", "F1", "y2", "y2_belanger", "x_toe", "q_gate", "w",
                "y2_belanger_moving"):
        vals = series[key]
        sel = (t >= t0 - 1e-9) & np.isfinite(vals)
        if np.count_nonzero(sel) >= 2:
            st = time_statistics(t[sel], vals[sel], t0)
            out[key], out[f"{key}_std"] = st.mean, st.std
        else:
            out[key], out[f"{key}_std"] = math.nan, math.nan
    out["q"] = out["q_gate"]
    out["jump_found_fraction"] = float(np.mean(np.isfinite(series["x_toe"][t >= t0 - 1e-9])))
    return out


def reservoir_from_case(case: Case, **overrides: Any) -> ReservoirRelease:
    """The reservoir release of a case file's scene and ``[numerics.sph]`` (overrides win).

    Raises
    ------
    InputError
        For a scene without a [reservoir], another control than a weir, a corrugated bed or
        repulsive boundaries (not modelled here).
    """
    sc = case.scene
    num = case.sph
    if sc.reservoir is None or sc.gate is None:
        raise InputError(f"scene {sc.name!r}: the reservoir release needs a "
                         "[reservoir] and a [gate]")
    if sc.control.kind != "weir" or sc.control.height is None:
        raise InputError(
            f"scene {sc.name!r}: the SPH reservoir release ends in a weir; [control] kind = "
            f"{sc.control.kind!r} is not modelled with a [reservoir]: use kind = 'weir'")
    if not sc.bed.is_smooth:
        raise InputError(f"scene {sc.name!r}: the SPH reservoir release has a smooth "
                         "bed; remove [bed] or use an [inflow] scene")
    if num.boundary != "dynamic":
        raise InputError(
            f"scene {sc.name!r}: [numerics.sph] boundary = {num.boundary!r}: the reservoir "
            "release uses dynamic boundary particles")
    kw: dict[str, Any] = dict(
        reservoir_length=sc.reservoir.length, depth=sc.reservoir.depth,
        opening=sc.gate.opening, basin_length=sc.channel.length,
        weir_height=sc.control.height, basin_depth=sc.reservoir.basin_depth, dx=case.dx,
        viscosity=num.viscosity, mls_every=num.mls_every,
        alpha=num.alpha, cfl=num.cfl, nu=sc.fluid.nu, rho0=sc.fluid.rho, g=sc.fluid.g)
    if num.t_end is not None:
        kw["t_end"] = num.t_end
    if num.output_every is not None:
        kw["output_every"] = num.output_every
    kw.update(overrides)
    release = ReservoirRelease(**kw)
    # refused here, before a caller creates its output folder (build checks again)
    release.check_resources(f"SPH reservoir release of scene {sc.name!r}")
    return release
