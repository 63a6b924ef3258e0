"""Measuring a hydraulic jump from SPH particle states: free surface, depth profiles, fluxes,
vorticity, bed shear and wall forces (data only; no plotting).

Inputs are plain arrays of one particle state, SI units, per unit width (2D): positions
``x, y`` [m], velocities ``u, v`` [m/s], densities ``rho`` [kg/m^3] (float64, shape (n,)),
``kind`` (integer, shape (n,); only :data:`sph.engine.physics.FLUID` particles count as water), the
particle ``mass`` [kg/m] (a scalar or shape (n,)), the spacing ``dx`` [m], the smoothing length
``h`` [m] (default :func:`sph.engine.kernel.smoothing_length` of ``dx``) and the bed ``bed_z``: a
vectorised callable ``z = bed_z(x)`` of absolute elevation [m], a constant level [m], or a pair
``(xb, zb)`` of node arrays (piecewise linear, constant beyond the end nodes). Bad input raises
:class:`reference.errors.InputError` naming the argument; a jump that is absent from
the data (a measurement, not an input error) gives NaN plus a flag, never an exception.

Choices (each is a keyword argument with the default below):

* Free surface (:func:`free_surface`): per column ``[x_edges[k], x_edges[k+1])`` the highest
  fluid particle plus ``dx/2`` (a particle stands for a ``dx x dx`` cell), after dropping spray:
  particles with fewer than ``MIN_NEIGHBOURS = 5`` fluid neighbours within ``2h``. Lattice
  counts at the project's ``h = 1.3 dx``: interior 20, flat surface 12, film two rows thick 9,
  convex right-angled corner 7, one-particle filament 4, a droplet of k particles <= k - 1. So
  5 keeps all coherent water (at least two rows thick, corners included) and drops droplets of
  up to 5 particles and single-file jets; it uses no threshold on y, unlike a percentile, so a
  real surface peak survives. Scale it with ``h/dx`` (about 11 at ``h = 2 dx``). A detached blob
  of >= 6 particles still counts; ``max_gap`` (off by default) also drops anything above the
  first vertical gap wider than ``max_gap`` in a column (water must be continuous from its
  lowest particle); off by default because an aerated roller has such gaps.
* Depth datum: ``datum="local"`` measures from ``bed_z`` at the column centre (smooth beds);
  ``"crest"`` (profiles only) or an explicit level [m] measures from the crest level of a
  corrugated bed, the usual convention for jumps on corrugated beds (Ead & Rajaratnam 2002):
  the water between the corrugations then counts as bed roughness, not depth. Specific energies
  are measured from the same datum (:func:`jump_measures`).
* Toe, jump end, the lengths of the time-averaged jump, steadiness and uncertainty are
  measured on the profiles and series built here by :mod:`reference.measurement` (the same
  functions measure the 1D model and the PyClaw peer); this module keeps the particle work.
* Surface velocity (:func:`surface_velocity`): the mean velocity of the surface layer,
  ``SURFACE_BAND_DX = 1.5`` dx thick, whose sign change is the roller's end
  (:func:`reference.measurement.stagnation_point`).
* Bed force (:func:`wall_force`): the force of wall particles on fluid particles from the
  solver's own pair terms (pressure, and the viscous terms scaled by ``wall_viscosity``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from reference.checks import finite_array, increasing_array, real_scalar
from reference.errors import InputError
from reference.hydraulics import (
    GRAVITY,
    belanger,
    froude_number,
    specific_energy,
    subcritical_root,
)
from reference.measurement import (
    SteadyWindow,
    TimeStatistics,
    steady_window,
    time_statistics,
    valid_columns,
)
from sph.engine.kernel import (
    _ALPHA_CUBIC,
    _ALPHA_WENDLAND,
    CUBIC_SPLINE,
    WENDLAND_C2,
    grad_factor,
    kernel_w,
    smoothing_length,
)
from sph.engine.neighbours import CellGrid, NeighbourSearch
from sph.engine.physics import FLUID

__all__ = [
    "DepthProfile",
    "JumpMeasures",
    "SpecificEnergySeries",
    "bed_shear_stress",
    "crest_level",
    "depth",
    "depth_profile",
    "free_surface",
    "jump_measures",
    "section_flow",
    "surface_velocity",
    "vorticity_grid",
    "wall_force",
]

MIN_NEIGHBOURS: int = 5  # spray filter: fewer fluid neighbours within 2h = spray (docstring)
SHEPARD_MIN: float = 0.5  # grid points with sum_j V_j W below this are not water
DET_TOL: float = 0.01  # |det M| / (M_00 M_11) below this: gradient undefined (NaN)
BAND_DX: float = 1.0  # bed-shear band: the first particle row (rows centred at dx/2, 3dx/2)
NU_WATER: float = 1.0e-6  # kinematic viscosity of water at 20 C [m^2/s]
SURFACE_BAND_DX: float = 1.5  # surface layer: within 1.5 dx below the surface

BedLike = Callable[[NDArray[np.float64]], ArrayLike] | float | tuple[ArrayLike, ArrayLike]
Datum = str | float


# --- input handling ----------------------------------------------------------------------------


def _kind(kind: ArrayLike, n: int) -> NDArray[np.bool_]:
    """Mask of the FLUID particles."""
    k = np.asarray(kind)
    if k.ndim != 1 or k.shape[0] != n or not np.issubdtype(k.dtype, np.integer):
        raise InputError(f"kind must be a 1D integer array with {n} entries (FLUID = "
                         f"{FLUID}), got {k.dtype} {k.shape}")
    return k == FLUID


def _per_particle(value: ArrayLike, name: str, what: str, n: int) -> NDArray[np.float64]:
    """A positive scalar broadcast to (n,), or a positive array of shape (n,)."""
    if np.ndim(value) == 0:
        return np.full(n, real_scalar(value, name, what, positive=True))
    a = finite_array(value, name, n)
    if np.any(a <= 0.0):
        raise InputError(f"{name} must be positive ({what}), got {a.min()!r}")
    return a


def _edges(x_edges: ArrayLike, name: str = "x_edges") -> NDArray[np.float64]:
    e = finite_array(x_edges, name)
    if e.size < 2 or np.any(np.diff(e) <= 0.0):
        raise InputError(f"{name} must hold >= 2 strictly increasing column edges [m]")
    return e


def _state(x: ArrayLike, y: ArrayLike, u: ArrayLike, v: ArrayLike, rho: ArrayLike,
           kind: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64], NDArray[np.bool_]]:
    """Validated particle state: x, y, u, v, rho as float arrays of one length, fluid mask."""
    xa = finite_array(x, "x")
    n = xa.size
    return (xa, finite_array(y, "y", n), finite_array(u, "u", n), finite_array(v, "v", n),
            _per_particle(rho, "rho", "density in kg/m^3", n), _kind(kind, n))


def _smoothing(h: float | None, dx: float) -> float:
    return smoothing_length(dx) if h is None else real_scalar(h, "h", "smoothing length in m",
                                                          positive=True)


def _bed_function(bed_z: BedLike) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """Normalise the bed to a vectorised ``z(x)`` that checks its own output."""
    if callable(bed_z):
        def call(x: NDArray[np.float64]) -> NDArray[np.float64]:
            try:
                z = np.asarray(bed_z(x), dtype=np.float64)
                z = np.broadcast_to(z, x.shape).copy()  # a constant-returning callable is fine
            except (TypeError, ValueError) as exc:
                raise InputError(f"bed_z(x) must return elevations [m] of the shape "
                                 f"of x {x.shape}: {exc}") from exc
            if not np.all(np.isfinite(z)):
                raise InputError("bed_z(x) returned a non-finite elevation")
            return z
        return call
    if isinstance(bed_z, tuple | list) and len(bed_z) == 2:
        xb = finite_array(bed_z[0], "bed_z[0] (bed node x)")
        zb = finite_array(bed_z[1], "bed_z[1] (bed node z)", xb.size)
        if xb.size < 2 or np.any(np.diff(xb) <= 0.0):
            raise InputError("bed_z[0] (bed node x) must hold >= 2 increasing values")
        return lambda x: np.interp(x, xb, zb)
    if isinstance(bed_z, numbers.Real) and not isinstance(bed_z, bool):
        z0 = real_scalar(bed_z, "bed_z", "a constant bed elevation in m")
        return lambda x: np.full(np.shape(x), z0)
    raise InputError(f"bed_z must be a callable z(x), a level in m or a pair (xb, zb) "
                     f"of arrays, got {bed_z!r}")


def crest_level(bed_z: BedLike, x_lo: float, x_hi: float, dx: float) -> float:
    """Crest level of a (corrugated) bed: its highest elevation over ``[x_lo, x_hi]``.

    Parameters
    ----------
    bed_z : callable, float or (xb, zb)
        The bed (module docstring).
    x_lo, x_hi : float
        Reach [m], ``x_lo < x_hi``; for a horizontal channel with level crests any reach of
        at least one corrugation wavelength gives the crest level.
    dx : float
        Particle spacing [m]; a callable is sampled at spacing ``<= dx/16`` (so a crest of
        slope ``s`` on either side is missed by at most ``s dx / 32``); for node arrays the
        nodes inside the reach are included, which makes the result exact.

    Returns
    -------
    float
        ``max z`` [m].
    """
    lo = real_scalar(x_lo, "x_lo", "reach start in m")
    hi = real_scalar(x_hi, "x_hi", "reach end in m")
    step = real_scalar(dx, "dx", "particle spacing in m", positive=True) / 16.0
    if hi <= lo:
        raise InputError(f"crest_level: x_hi = {hi!r} must exceed x_lo = {lo!r}")
    xs = np.linspace(lo, hi, int(math.ceil((hi - lo) / step)) + 1)
    if isinstance(bed_z, tuple | list) and len(bed_z) == 2:
        xb = np.asarray(bed_z[0], dtype=np.float64)
        xs = np.concatenate([xs, xb[(xb > lo) & (xb < hi)]])
    return float(np.max(_bed_function(bed_z)(xs)))


def _datum_levels(bed: Callable[[NDArray[np.float64]], NDArray[np.float64]], bed_z: BedLike,
                  xc: NDArray[np.float64], datum: Datum, x_lo: float, x_hi: float, dx: float,
                  allow_crest: bool) -> NDArray[np.float64]:
    """Datum elevation [m] at the column centres ``xc``."""
    if isinstance(datum, str):
        if datum == "local":
            return bed(xc)
        if datum == "crest" and allow_crest:
            return np.full(xc.shape, crest_level(bed_z, x_lo, x_hi, dx))
        valid = "'local', 'crest' or a level in m" if allow_crest else "'local' or a level in m"
        hint = "" if allow_crest else " (pass crest_level(bed_z, x_lo, x_hi, dx) for the crest)"
        raise InputError(f"datum must be {valid}, got {datum!r}{hint}")
    return np.full(xc.shape, real_scalar(datum, "datum", "a datum elevation in m"))


# --- free surface and depth --------------------------------------------------------------------


def _surface_particles(x: NDArray[np.float64], y: NDArray[np.float64],
                       fluid: NDArray[np.bool_], h: float, min_neighbours: int,
                       x_lo: float, x_hi: float) -> tuple[NDArray[np.float64],
                                                          NDArray[np.float64]]:
    """Fluid particles that may define the surface in ``[x_lo, x_hi)``: spray removed."""
    radius = 2.0 * h
    # neighbours of the edge columns lie up to 2h outside them
    sel = fluid & (x >= x_lo - radius) & (x < x_hi + radius)
    xs = x[sel].copy()
    ys = y[sel].copy()
    if min_neighbours <= 0 or xs.size == 0:
        return xs, ys
    # a cell a hair above the radius: exact counts (sph.engine.neighbours docstring, round-off)
    grid = CellGrid.covering(float(xs.min()), float(xs.max()), float(ys.min()),
                             float(ys.max()), radius * (1.0 + 1e-9))
    search = NeighbourSearch(grid, xs.size)
    search.sort(xs, ys)
    keep = search.neighbour_counts(xs, ys, radius) >= min_neighbours
    return xs[keep], ys[keep]


def _column_tops(xs: NDArray[np.float64], ys: NDArray[np.float64], edges: NDArray[np.float64],
                 max_gap: float | None) -> NDArray[np.float64]:
    """Highest particle y per column (NaN if empty), optionally below the first gap."""
    m = edges.size - 1
    col = np.searchsorted(edges, xs, side="right") - 1
    inside = (col >= 0) & (col < m)  # half-open columns: x == x_edges[-1] is outside
    col = col[inside]
    yy = ys[inside]
    if max_gap is not None and col.size:
        order = np.lexsort((yy, col))
        col = col[order]
        yy = yy[order]
        first = np.ones(col.size, dtype=bool)
        first[1:] = col[1:] != col[:-1]
        gap = np.zeros(col.size, dtype=bool)
        gap[1:] = ~first[1:] & (np.diff(yy) > max_gap)
        breaks = np.cumsum(gap)
        start = np.maximum.accumulate(np.where(first, np.arange(col.size), 0))
        below = breaks == breaks[start]  # no gap between the column's lowest particle and it
        col = col[below]
        yy = yy[below]
    top = np.full(m, -np.inf)
    np.maximum.at(top, col, yy)
    top[np.isneginf(top)] = np.nan
    return top


def free_surface(x: ArrayLike, y: ArrayLike, kind: ArrayLike, dx: float, x_edges: ArrayLike, *,
                 h: float | None = None, min_neighbours: int = MIN_NEIGHBOURS,
                 max_gap: float | None = None) -> NDArray[np.float64]:
    """Free-surface elevation per column, by a column scan of the fluid particles.

    Parameters
    ----------
    x, y : array_like of float, shape (n,)
        Particle positions [m].
    kind : array_like of int, shape (n,)
        Particle kinds; only FLUID particles count.
    dx : float
        Particle spacing [m]; the surface lies ``dx/2`` above the top particle's centre.
    x_edges : array_like of float, shape (m + 1,)
        Column edges [m], strictly increasing; column k is ``[x_edges[k], x_edges[k+1])``.
        Columns at least ``dx`` wide, so that every column holds a particle column.
    h : float, optional
        Smoothing length [m] of the spray filter radius ``2h``; default ``1.3 dx``.
    min_neighbours : int, optional
        Particles with fewer fluid neighbours within ``2h`` are spray and ignored (module
        docstring); 0 disables the filter.
    max_gap : float, optional
        If given [m], ignore everything above the first vertical gap wider than this between
        successive fluid particles of a column (e.g. ``2.5 dx``); default off.

    Returns
    -------
    ndarray of float64, shape (m,)
        ``eta`` [m]: highest retained fluid ``y`` in the column plus ``dx/2``; NaN for a column
        without (retained) fluid.

    Notes
    -----
    On a lattice filled with the particles whose centres lie below a surface ``eta(x)``, the
    top particle of a lattice column is within ``[eta - dx, eta)``, so the estimate is within
    ``[-dx/2, +dx/2)`` of the largest ``eta(x_i)`` of the column's lattice columns ``x_i``.
    """
    xa = finite_array(x, "x")
    n = xa.size
    ya = finite_array(y, "y", n)
    fluid = _kind(kind, n)
    dx_f = real_scalar(dx, "dx", "particle spacing in m", positive=True)
    edges = _edges(x_edges)
    h_f = _smoothing(h, dx_f)
    if isinstance(min_neighbours, bool) or not isinstance(min_neighbours, numbers.Integral):
        raise InputError(f"min_neighbours must be an integer, got {min_neighbours!r}")
    gap = None if max_gap is None else real_scalar(max_gap, "max_gap", "a length in m",
                                                positive=True)
    xs, ys = _surface_particles(xa, ya, fluid, h_f, int(min_neighbours), float(edges[0]),
                                float(edges[-1]))
    return _column_tops(xs, ys, edges, gap) + 0.5 * dx_f


@dataclass(frozen=True)
class DepthProfile:
    """Free surface and depth per column.

    Attributes
    ----------
    x : ndarray, shape (m,)
        Column centres [m].
    eta : ndarray, shape (m,)
        Free-surface elevation [m] (NaN for an empty column).
    datum : ndarray, shape (m,)
        Elevation the depth is measured from [m] (local bed or crest level).
    depth : ndarray, shape (m,)
        ``eta - datum`` [m] (NaN for an empty column).
    """

    x: NDArray[np.float64]
    eta: NDArray[np.float64]
    datum: NDArray[np.float64]
    depth: NDArray[np.float64]

    def at(self, x: float) -> float:
        """Depth [m] at ``x`` [m], linear between the non-empty columns; NaN outside them."""
        ok = np.isfinite(self.depth)
        if not ok.any() or not self.x[ok][0] <= x <= self.x[ok][-1]:
            return math.nan
        return float(np.interp(x, self.x[ok], self.depth[ok]))


def depth_profile(x: ArrayLike, y: ArrayLike, kind: ArrayLike, dx: float, x_edges: ArrayLike,
                  bed_z: BedLike, *, datum: Datum = "local", h: float | None = None,
                  min_neighbours: int = MIN_NEIGHBOURS,
                  max_gap: float | None = None) -> DepthProfile:
    """Depth profile ``eta - datum`` at the column centres.

    Parameters
    ----------
    x, y, kind, dx, x_edges, h, min_neighbours, max_gap
        As for :func:`free_surface`.
    bed_z : callable, float or (xb, zb)
        Bed elevation [m] (module docstring).
    datum : {"local", "crest"} or float, optional
        ``"local"``: ``bed_z`` at the column centre; ``"crest"``: :func:`crest_level` over
        ``[x_edges[0], x_edges[-1]]`` (corrugated beds); a float: that level [m].

    Returns
    -------
    DepthProfile
        Column centres, surface, datum and depth, each of shape (m,).
    """
    eta = free_surface(x, y, kind, dx, x_edges, h=h, min_neighbours=min_neighbours,
                       max_gap=max_gap)
    edges = np.asarray(x_edges, dtype=np.float64)
    xc = 0.5 * (edges[:-1] + edges[1:])
    base = _datum_levels(_bed_function(bed_z), bed_z, xc, datum, float(edges[0]),
                         float(edges[-1]), float(dx), allow_crest=True)
    return DepthProfile(x=xc, eta=eta, datum=base, depth=eta - base)


def depth(x: ArrayLike, y: ArrayLike, kind: ArrayLike, dx: float, x_edges: ArrayLike,
          bed_z: BedLike, *, datum: Datum = "local", h: float | None = None,
          min_neighbours: int = MIN_NEIGHBOURS, max_gap: float | None = None
          ) -> NDArray[np.float64]:
    """Flow depth [m] per column, ``free_surface - datum``, shape (m,); see :func:`depth_profile`.
    """
    return depth_profile(x, y, kind, dx, x_edges, bed_z, datum=datum, h=h,
                         min_neighbours=min_neighbours, max_gap=max_gap).depth


# --- discharge through a section ---------------------------------------------------------------


def section_flow(x: ArrayLike, y: ArrayLike, u: ArrayLike, kind: ArrayLike, mass: ArrayLike,
                 x_section: ArrayLike, dx: float, bed_z: BedLike, *, rho: ArrayLike | None = None,
                 width: float | None = None, datum: Datum = "local", h: float | None = None,
                 min_neighbours: int = MIN_NEIGHBOURS, max_gap: float | None = None
                 ) -> dict[str, Any]:
    """Depth, depth-averaged velocity and discharge through vertical sections.

    The fluid particles of the slab ``[x_s - width/2, x_s + width/2)`` carry the flow: the
    discharge per unit width is the slab's volume flux ``q = sum_j V_j u_j / width`` (``V_j =
    m_j / rho_j``; all fluid particles of the slab, spray included: it is water), the column
    integral of ``u`` dy discretised by the particles. The depth is the slab's free surface
    (:func:`free_surface`, spray filtered) minus the datum, and the mean velocity ``q / depth``.
    On a lattice with ``width = dx`` the slab holds exactly one particle column, and a uniform
    ``u`` over a depth that is a multiple of dx gives ``q = u depth`` exactly.

    Parameters
    ----------
    x, y, u : array_like of float, shape (n,)
        Positions [m] and horizontal velocities [m/s].
    kind : array_like of int, shape (n,)
        Particle kinds; only FLUID particles count.
    mass : float or array_like, shape (n,)
        Particle mass [kg/m].
    x_section : float or array_like, shape (k,)
        Section positions [m].
    dx : float
        Particle spacing [m].
    bed_z : callable, float or (xb, zb)
        Bed elevation [m].
    rho : array_like, shape (n,), optional
        Densities [kg/m^3]; if omitted every particle has its lattice volume ``dx^2``.
    width : float, optional
        Slab width [m], default ``dx``.
    datum : "local" or float, optional
        Depth datum: the bed at the section, or a level [m] (e.g. :func:`crest_level`).
    h, min_neighbours, max_gap
        Spray filter of the surface, as for :func:`free_surface`.

    Returns
    -------
    dict
        ``depth`` [m], ``mean_velocity`` [m/s] (NaN unless depth > 0), ``discharge`` [m^2/s],
        ``eta`` [m], ``volume_depth`` (clear-water depth ``sum V_j / width``) [m],
        ``n_particles``: floats (ints) for a scalar ``x_section``, else arrays of shape (k,).
        A slab without fluid gives NaN (0 particles).
    """
    xa = finite_array(x, "x")
    n = xa.size
    ya = finite_array(y, "y", n)
    ua = finite_array(u, "u", n)
    fluid = _kind(kind, n)
    m = _per_particle(mass, "mass", "particle mass in kg/m", n)
    dx_f = real_scalar(dx, "dx", "particle spacing in m", positive=True)
    vol = np.full(n, dx_f * dx_f) if rho is None else m / _per_particle(
        rho, "rho", "density in kg/m^3", n)
    w = dx_f if width is None else real_scalar(width, "width", "slab width in m", positive=True)
    scalar = np.ndim(x_section) == 0
    xs = np.atleast_1d(finite_array(np.atleast_1d(x_section), "x_section"))
    bed = _bed_function(bed_z)
    base = _datum_levels(bed, bed_z, xs, datum, 0.0, 0.0, dx_f, allow_crest=False)
    lo = float(xs.min()) - 0.5 * w
    hi = float(xs.max()) + 0.5 * w
    if isinstance(min_neighbours, bool) or not isinstance(min_neighbours, numbers.Integral):
        raise InputError(f"min_neighbours must be an integer, got {min_neighbours!r}")
    gap = None if max_gap is None else real_scalar(max_gap, "max_gap", "a length in m",
                                                positive=True)
    sx, sy = _surface_particles(xa, ya, fluid, _smoothing(h, dx_f), int(min_neighbours), lo, hi)
    out = {key: np.full(xs.size, np.nan) for key in
           ("depth", "mean_velocity", "discharge", "eta", "volume_depth")}
    count = np.zeros(xs.size, dtype=np.int64)
    for k, xk in enumerate(xs):
        edges = np.array([xk - 0.5 * w, xk + 0.5 * w])
        in_slab = fluid & (xa >= edges[0]) & (xa < edges[1])
        count[k] = int(in_slab.sum())
        if count[k] == 0:
            continue
        eta = float(_column_tops(sx, sy, edges, gap)[0]) + 0.5 * dx_f
        q = float(np.sum(vol[in_slab] * ua[in_slab])) / w
        d = eta - base[k]
        out["eta"][k] = eta
        out["depth"][k] = d
        out["discharge"][k] = q
        out["volume_depth"][k] = float(np.sum(vol[in_slab])) / w
        if d > 0.0:
            out["mean_velocity"][k] = q / d
    if scalar:
        res: dict[str, Any] = {key: float(val[0]) for key, val in out.items()}
        res["n_particles"] = int(count[0])
        return res
    res = dict(out)
    res["n_particles"] = count
    return res


def column_fluxes(x: ArrayLike, u: ArrayLike, p: ArrayLike, rho: ArrayLike, kind: ArrayLike,
                  mass: ArrayLike, x_edges: ArrayLike) -> dict[str, NDArray[np.float64]]:
    """Discharge and momentum flux of each vertical column (the fluid particles in it).

    Column k holds the FLUID particles with ``x_edges[k] <= x < x_edges[k+1]`` (width w_k).
    With ``V_j = m_j / rho_j`` the sums discretise the column integrals:

    - ``volume_depth = sum V_j / w`` [m] (the clear-water depth of the column's fluid, from
      the particles' volumes; :meth:`sph.scenarios.flume.FlumeProbe.volume_depth` counts dx^2 each
      and adds the bed level instead),
    - ``discharge q = sum V_j u_j / w`` [m^2/s],
    - ``momentum_u = sum V_j u_j^2 / w`` [m^3/s^2] (the flux of momentum carried by the flow),
    - ``momentum = momentum_u + sum V_j p_j / (rho_j w)`` [m^3/s^2]: the momentum flux with
      the pressure force per unit width and density, the quantity Belanger's balance
      conserves on a frictionless bed (``q^2 / y + g y^2 / 2`` for a uniform stream over a
      hydrostatic pressure).

    The momentum coefficient of a column is ``momentum_u volume_depth / q^2`` (1 for a
    uniform profile). On a lattice of spacing dx, n rows deep (depth d = n dx), with uniform u
    and the hydrostatic p = rho g (d - y_j), the sums give ``u^2 d + g d^2 / 2`` exactly.

    Parameters
    ----------
    x, u, p, rho : array_like of float, shape (n,)
        Positions [m], horizontal velocities [m/s], pressures [Pa], densities [kg/m^3].
    kind : array_like of int, shape (n,)
        Particle kinds; only FLUID particles count.
    mass : float or array_like, shape (n,)
        Particle mass [kg/m].
    x_edges : array_like of float, shape (m + 1,)
        Column edges [m], increasing.

    Returns
    -------
    dict
        ``volume_depth``, ``discharge``, ``momentum_u``, ``momentum``: arrays of shape (m,)
        (0 for an empty column).
    """
    xa = finite_array(x, "x")
    n = xa.size
    ua = finite_array(u, "u", n)
    pa = finite_array(p, "p", n)
    ra = _per_particle(rho, "rho", "density in kg/m^3", n)
    fluid = _kind(kind, n)
    m = _per_particle(mass, "mass", "particle mass in kg/m", n)
    edges = _edges(x_edges)
    k = np.searchsorted(edges, xa, side="right") - 1
    ok = fluid & (k >= 0) & (k < edges.size - 1)
    k = k[ok]
    vol = m[ok] / ra[ok]
    width = np.diff(edges)
    mc = edges.size - 1

    def column_sum(w: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.bincount(k, weights=w, minlength=mc) / width

    mom_u = column_sum(vol * ua[ok] ** 2)
    return {"volume_depth": column_sum(vol), "discharge": column_sum(vol * ua[ok]),
            "momentum_u": mom_u, "momentum": mom_u + column_sum(vol * pa[ok] / ra[ok])}


# --- toe and end of the jump -------------------------------------------------------------------


def uniform_stream_depth(momentum: float, discharge: float, g: float = GRAVITY) -> float:
    """Depth [m] of the uniform, hydrostatic stream that carries the momentum flux `momentum`
    (per unit width and density, as :func:`column_fluxes` gives it) [m^3/s^2] and the
    discharge `discharge` [m^2/s]: :func:`reference.hydraulics.subcritical_depth` of M / g.
    NaN where no stream carries it (M below the critical stream's 1.5 g y_c^2, or not finite:
    a surge passing, water flowing back)."""
    m = momentum / g
    k = discharge * discharge / g
    if not m >= 1.5 * k ** (2.0 / 3.0) or not m > 0.0:
        return math.nan
    # the checks of subcritical_depth are made above (the outlet calls this every step, where
    # the checked form cost 0.5 ms a call); the same root to the last bit
    return subcritical_root(m, k)


# --- energy budget -----------------------------------------------------------------------------


@dataclass(frozen=True)
class JumpMeasures:
    """Conjugate states and energy budget of a measured jump (SI, per unit width).

    Depths and specific energies are measured from the profile's datum (the local bed; the crest
    level on a corrugated bed). ``y2_belanger``/``EL_belanger`` are Belanger's sequent depth and
    head loss for the measured inflow (:func:`reference.hydraulics.belanger`; NaN if
    ``F1 <= 1``); ``valid`` is False (all NaN) when a depth or q was missing.
    """

    x1: float
    x2: float
    q1: float
    q2: float
    y1: float
    V1: float
    F1: float
    y2: float
    V2: float
    F2: float
    E1: float
    E2: float
    EL: float
    EL_over_E1: float
    efficiency: float
    y2_belanger: float
    EL_belanger: float
    valid: bool

    def to_dict(self) -> dict[str, float | bool]:
        """The fields as a plain dict (e.g. for JSON reports)."""
        return dict(asdict(self))


def jump_measures(profile: DepthProfile | tuple[ArrayLike, ArrayLike], y1_section: float,
                  y2_section: float, q: float | tuple[float, float],
                  g: float = GRAVITY) -> JumpMeasures:
    """y1, V1, F1, y2, E1, E2, E_L = E1 - E2, E_L/E1 and E2/E1 of a measured jump.

    Parameters
    ----------
    profile : DepthProfile or (x_centres, depth)
        Depth profile [m] (:func:`depth_profile`).
    y1_section, y2_section : float
        Sections [m] up- and downstream of the jump, ``y1_section < y2_section``; the depth
        there is interpolated linearly between the profile's columns.
    q : float or (q1, q2)
        Discharge per unit width [m^2/s] (e.g. :func:`section_flow`), one for both sections
        or one per section.
    g : float, optional
        Gravity [m/s^2].

    Returns
    -------
    JumpMeasures
        ``E = specific_energy(y, q, g)`` (:mod:`reference.hydraulics`), ``V = q / y``,
        ``F = froude_number(V, y, g)``; NaN throughout (``valid=False``) if a depth is missing
        or not positive, or q is NaN.
    """
    if isinstance(profile, DepthProfile):
        xc, d = profile.x, profile.depth
    else:
        try:
            xc, d = profile
        except (TypeError, ValueError) as exc:
            raise InputError("profile must be a DepthProfile or (x_centres, depth)"
                             ) from exc
    xv, dv = valid_columns(xc, d)
    x1 = real_scalar(y1_section, "y1_section", "upstream section in m")
    x2 = real_scalar(y2_section, "y2_section", "downstream section in m")
    if x2 <= x1:
        raise InputError(f"y2_section = {x2!r} m must lie downstream of y1_section = "
                         f"{x1!r} m")
    g_f = real_scalar(g, "g", "gravity in m/s^2", positive=True)
    qs = np.atleast_1d(np.asarray(q, dtype=np.float64))
    if qs.shape not in ((1,), (2,)):
        raise InputError(f"q must be a discharge in m^2/s or a pair (q1, q2), got {q!r}")
    q1 = float(qs[0])
    q2 = float(qs[-1])

    def at(xs: float) -> float:
        if xv.size == 0 or not xv[0] <= xs <= xv[-1]:
            return math.nan
        return float(np.interp(xs, xv, dv))

    y1 = at(x1)
    y2 = at(x2)
    nan = math.nan
    if not (y1 > 0.0 and y2 > 0.0 and math.isfinite(q1) and math.isfinite(q2)):
        return JumpMeasures(x1, x2, q1, q2, y1, nan, nan, y2, nan, nan, nan, nan, nan, nan, nan,
                            nan, nan, False)
    v1 = q1 / y1
    v2 = q2 / y2
    f1 = float(froude_number(v1, y1, g_f))
    f2 = float(froude_number(v2, y2, g_f))
    e1 = float(specific_energy(y1, q1, g_f))
    e2 = float(specific_energy(y2, q2, g_f))
    y2b = elb = nan
    if f1 > 1.0:
        ref = belanger(y1, v1, g_f)
        y2b, elb = ref.y2, ref.EL
    return JumpMeasures(x1=x1, x2=x2, q1=q1, q2=q2, y1=y1, V1=v1, F1=f1, y2=y2, V2=v2, F2=f2,
                        E1=e1, E2=e2, EL=e1 - e2, EL_over_E1=(e1 - e2) / e1,
                        efficiency=e2 / e1, y2_belanger=y2b, EL_belanger=elb, valid=True)


# --- vorticity on a grid -----------------------------------------------------------------------

_NSUM = 15  # accumulated sums per grid node (see _vorticity_scatter)


@njit(cache=True, error_model="numpy")
def _vorticity_scatter(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray,
                       vol: np.ndarray, xg: np.ndarray, yg: np.ndarray, h: float, kernel: int,
                       sums: np.ndarray) -> None:
    """Add each particle's kernel terms to the grid nodes within 2h (serial: no write races).

    With ``d = r_j - r`` (particle minus node), ``V = vol_j``, ``W = W(|d|)`` and ``G =
    grad_r W(r - r_j) = -d F`` (F = :func:`sph.engine.kernel.grad_factor`), ``sums[k, i]`` receives
    ``[V W, V W d_x, V W d_y, V W u, V W v, V G_x, V G_y, V G_x d_x, V G_x d_y, V G_y d_x,
    V G_y d_y, V G_x u, V G_y u, V G_x v, V G_y v]``. ``xg``, ``yg`` increasing; ``sums``
    (ny, nx, 15) accumulates (zero it first).
    """
    radius = 2.0 * h
    r2max = radius * radius
    for j in range(x.shape[0]):
        xj = x[j]
        yj = y[j]
        # nodes at distance exactly 2h contribute 0, so 'left' on both ends is exact
        i0 = np.searchsorted(xg, xj - radius)
        i1 = np.searchsorted(xg, xj + radius)
        k0 = np.searchsorted(yg, yj - radius)
        k1 = np.searchsorted(yg, yj + radius)
        vj = vol[j]
        uj = u[j]
        wj = v[j]
        for k in range(k0, k1):
            dy = yj - yg[k]
            for i in range(i0, i1):
                dx = xj - xg[i]
                r2 = dx * dx + dy * dy
                if r2 >= r2max:
                    continue
                r = math.sqrt(r2)
                w = vj * kernel_w(kernel, r, h)
                f = vj * grad_factor(kernel, r, h)
                gx = -dx * f
                gy = -dy * f
                s = sums[k, i]
                s[0] += w
                s[1] += w * dx
                s[2] += w * dy
                s[3] += w * uj
                s[4] += w * wj
                s[5] += gx
                s[6] += gy
                s[7] += gx * dx
                s[8] += gx * dy
                s[9] += gy * dx
                s[10] += gy * dy
                s[11] += gx * uj
                s[12] += gy * uj
                s[13] += gx * wj
                s[14] += gy * wj


@njit(cache=True, error_model="numpy")
def _vorticity_finish(sums: np.ndarray, shepard_min: float, det_tol: float,
                      omega: np.ndarray, shepard: np.ndarray) -> None:
    """Corrected gradients and vorticity per node from the sums of :func:`_vorticity_scatter`.

    ``grad f = M^{-1} S_f`` with ``S_f = sum V G (f_j - fbar)`` and ``M = sum V G (d -
    dbar)^T`` (``fbar``, ``dbar`` Shepard means): exact for linear f (see :func:`vorticity_grid`).
    """
    ny, nx = omega.shape
    for k in range(ny):
        for i in range(nx):
            s = sums[k, i]
            s0 = s[0]
            shepard[k, i] = s0
            if not s0 >= shepard_min:
                omega[k, i] = math.nan
                continue
            dbx = s[1] / s0
            dby = s[2] / s0
            ubar = s[3] / s0
            vbar = s[4] / s0
            m00 = s[7] - s[5] * dbx
            m01 = s[8] - s[5] * dby
            m10 = s[9] - s[6] * dbx
            m11 = s[10] - s[6] * dby
            det = m00 * m11 - m01 * m10
            if not (m00 > 0.0 and m11 > 0.0 and abs(det) > det_tol * m00 * m11):
                omega[k, i] = math.nan  # particles (nearly) collinear: no 2D gradient
                continue
            su0 = s[11] - ubar * s[5]
            su1 = s[12] - ubar * s[6]
            sv0 = s[13] - vbar * s[5]
            sv1 = s[14] - vbar * s[6]
            du_dy = (m00 * su1 - m10 * su0) / det  # second row of M^{-1} S_u
            dv_dx = (m11 * sv0 - m01 * sv1) / det  # first row of M^{-1} S_v
            omega[k, i] = dv_dx - du_dy


def vorticity_grid(x: ArrayLike, y: ArrayLike, u: ArrayLike, v: ArrayLike, rho: ArrayLike,
                   kind: ArrayLike, mass: ArrayLike, h: float, xg: ArrayLike, yg: ArrayLike, *,
                   kernel: int = WENDLAND_C2, shepard_min: float = SHEPARD_MIN,
                   return_shepard: bool = False
                   ) -> NDArray[np.float64] | tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Vorticity ``omega = dv/dx - du/dy`` of the fluid particles, interpolated onto a grid.

    At a grid node ``r`` with the fluid neighbours ``j`` (``|r - r_j| < 2h``), volumes
    ``V_j = m_j / rho_j``, offsets ``d_j = r_j - r`` and ``G_j = grad_r W(r - r_j)`` (the kernel
    of :mod:`sph.engine.kernel`), each velocity component f has the first-order corrected SPH
    gradient

        ``grad f = M^{-1} sum_j V_j G_j (f_j - fbar)``,  ``M = sum_j V_j G_j (d_j - dbar)^T``,

    where ``fbar = sum V W f / sum V W`` and ``dbar = sum V W d / sum V W`` are Shepard means.
    For a linear field ``f_j = f(r) + d_j . grad f`` the Shepard mean is ``fbar = f(r) + dbar .
    grad f``, so ``sum V G (f_j - fbar) = M grad f`` exactly, for any particle arrangement,
    including a truncated support at the free surface or a wall (the uncorrected sum is off by
    O(1) there): a solid-body rotation gives ``2 Omega`` and a shear ``u = S y`` gives ``-S`` to
    round-off. In the bulk of a lattice ``M`` is the identity to ~2 % (``h = 1.3 dx``).

    Parameters
    ----------
    x, y, u, v, rho : array_like of float, shape (n,)
        Positions [m], velocities [m/s], densities [kg/m^3].
    kind : array_like of int, shape (n,)
        Particle kinds; only FLUID particles enter the sums (walls are not water).
    mass : float or array_like, shape (n,)
        Particle mass [kg/m].
    h : float
        Smoothing length [m].
    xg, yg : array_like of float, shapes (nx,), (ny,)
        Grid coordinates [m], strictly increasing (need not be uniform).
    kernel : int, optional
        :data:`sph.engine.kernel.WENDLAND_C2` (default) or :data:`sph.engine.kernel.CUBIC_SPLINE`.
    shepard_min : float, optional
        Nodes with ``sum_j V_j W < shepard_min`` are not in the water and get NaN. The
        default 0.5 is the value at a flat free surface: on a lattice the sum falls through 0.5
        within 0.01 dx of ``dx/2`` above the top row (both kernels, ``h = 1.3 dx``).
    return_shepard : bool, optional
        Also return the Shepard sums (ny, nx).

    Returns
    -------
    ndarray of float64, shape (ny, nx)
        ``omega`` [1/s], NaN where there is no water, or where the neighbours are nearly
        collinear (``|det M| <= 0.01 M_00 M_11``). With ``return_shepard``: ``(omega, shepard)``.

    Notes
    -----
    A serial Numba loop over the particles scatters 15 kernel sums into the nodes within 2h
    (cost ~ n (4h / grid spacing)^2); the velocities are shifted by their mean first (the
    gradient is shift-invariant) so that ``f_j - fbar`` does not cancel a large mean flow.
    """
    xa, ya, ua, va, rho_a, fluid = _state(x, y, u, v, rho, kind)
    n = xa.size
    m = _per_particle(mass, "mass", "particle mass in kg/m", n)
    h_f = real_scalar(h, "h", "smoothing length in m", positive=True)
    xga = increasing_array(xg, "xg")
    yga = increasing_array(yg, "yg")
    smin = real_scalar(shepard_min, "shepard_min", "Shepard sum threshold", positive=True)
    if kernel not in (0, 1) or isinstance(kernel, bool):
        raise InputError(f"kernel must be WENDLAND_C2 (0) or CUBIC_SPLINE (1), got "
                         f"{kernel!r}")
    uf = ua[fluid]
    vf = va[fluid]
    if uf.size:
        uf = uf - uf.mean()
        vf = vf - vf.mean()
    sums = np.zeros((yga.size, xga.size, _NSUM))
    _vorticity_scatter(xa[fluid], ya[fluid], uf, vf, (m / rho_a)[fluid], xga, yga, h_f,
                       int(kernel), sums)
    omega = np.empty((yga.size, xga.size))
    shep = np.empty((yga.size, xga.size))
    _vorticity_finish(sums, smin, DET_TOL, omega, shep)
    return (omega, shep) if return_shepard else omega


# --- bed shear stress --------------------------------------------------------------------------


def bed_shear_stress(x: ArrayLike, y: ArrayLike, u: ArrayLike, v: ArrayLike, rho: ArrayLike,
                     kind: ArrayLike, dx: float, x_edges: ArrayLike, bed_z: BedLike, *,
                     nu: float = NU_WATER, nu_t: ArrayLike = 0.0, band: float | None = None
                     ) -> dict[str, NDArray[np.float64]]:
    """Bed shear stress from the near-bed fluid velocity, binned along x.

    Each fluid particle at normal distance ``0 < d < band`` from the bed gives ``tau_j = rho_j
    (nu + nu_t,j) u_t,j / d_j``, the wall gradient of a linear profile with no slip at the bed
    face; ``u_t = (u + s v) / sqrt(1 + s^2)`` is the velocity along the local bed tangent
    ``(1, s) / sqrt(1 + s^2)``, ``s = dz/dx`` (positive downstream, +x), and ``d = (y - z(x))
    / sqrt(1 + s^2)`` treats the bed as locally planar, which fails within ~d of a kink of a
    corrugated bed. The bin value is the mean of the ``tau_j`` of the particles in
    ``[x_edges[k], x_edges[k+1])``.

    This is a crude laminar estimate at SPH resolution: ``d ~ dx/2`` is far coarser than a
    turbulent viscous sublayer, so it underestimates a turbulent wall stress unless ``nu_t``
    (e.g. the SPS eddy viscosity) carries it; it is exact for a laminar linear (Couette-like)
    near-bed profile.

    Parameters
    ----------
    x, y, u, v, rho : array_like of float, shape (n,)
        Positions [m], velocities [m/s], densities [kg/m^3].
    kind : array_like of int, shape (n,)
        Particle kinds; only FLUID particles count.
    dx : float
        Particle spacing [m].
    x_edges : array_like, shape (m + 1,)
        Bin edges [m], strictly increasing.
    bed_z : callable, float or (xb, zb)
        Bed elevation [m] (the actual bed, not a crest datum).
    nu : float, optional
        Kinematic viscosity [m^2/s], default 1e-6 (water).
    nu_t : float or array_like, shape (n,), optional
        Eddy viscosity [m^2/s] per particle, default 0.
    band : float, optional
        Band thickness [m], default ``dx``: the first particle row (centred at ``dx/2``; the
        second row, centred at ``1.5 dx``, would sit on a 1.5 dx band edge on a lattice).

    Returns
    -------
    dict
        ``x`` bin centres [m], ``tau`` [Pa] (NaN for an empty bin), ``count`` (particles per
        bin), each of shape (m,).
    """
    xa, ya, ua, va, rho_a, fluid = _state(x, y, u, v, rho, kind)
    n = xa.size
    dx_f = real_scalar(dx, "dx", "particle spacing in m", positive=True)
    edges = _edges(x_edges)
    nu_f = real_scalar(nu, "nu", "kinematic viscosity in m^2/s")
    if nu_f < 0.0:
        raise InputError(f"nu must be >= 0 (kinematic viscosity in m^2/s), got {nu_f!r}")
    nut = np.full(n, real_scalar(nu_t, "nu_t", "eddy viscosity in m^2/s")) if np.ndim(nu_t) == 0 \
        else finite_array(nu_t, "nu_t", n)
    b = BAND_DX * dx_f if band is None else real_scalar(band, "band", "a length in m",
                                                        positive=True)
    bed = _bed_function(bed_z)
    e = 1e-3 * dx_f  # exact slope on straight pieces more than e from a kink
    xs = xa[fluid]
    slope = (bed(xs + e) - bed(xs - e)) / (2.0 * e)
    norm = np.sqrt(1.0 + slope * slope)
    d = (ya[fluid] - bed(xs)) / norm
    ut = (ua[fluid] + slope * va[fluid]) / norm
    col = np.searchsorted(edges, xs, side="right") - 1
    m = edges.size - 1
    use = (d > 0.0) & (d < b) & (col >= 0) & (col < m)
    tau_j = rho_a[fluid][use] * (nu_f + nut[fluid][use]) * ut[use] / d[use]
    count = np.bincount(col[use], minlength=m)
    total = np.bincount(col[use], weights=tau_j, minlength=m)
    tau = np.full(m, np.nan)
    np.divide(total, count, out=tau, where=count > 0)
    return {"x": 0.5 * (edges[:-1] + edges[1:]), "tau": tau, "count": count}


# --- time series -------------------------------------------------------------------------------


# --- specific energy at a section over time ----------------------------------------------------


class SpecificEnergySeries:
    """Depth, discharge and specific energy at one section, from successive particle states.

    Each :meth:`add` measures the section with :func:`section_flow` and appends ``E =
    specific_energy(depth, q, g)`` [m] (:mod:`reference.hydraulics`), measured from the datum
    (the local bed, or the crest level of a corrugated bed passed as a float); a state with no
    water at the section (or a surface at or below the datum) gives NaN, which
    :func:`steady_window` and :func:`time_statistics` handle.

    Parameters
    ----------
    x_section : float
        Section [m].
    dx : float
        Particle spacing [m].
    bed_z : callable, float or (xb, zb)
        Bed elevation [m].
    g : float, optional
        Gravity [m/s^2].
    **section_kw
        Passed to :func:`section_flow` (``width``, ``datum`` ("local" or a level), ``h``,
        ``min_neighbours``, ``max_gap``).
    """

    _FIELDS = ("depth", "discharge", "mean_velocity", "energy")

    def __init__(self, x_section: float, dx: float, bed_z: BedLike, g: float = GRAVITY,
                 **section_kw: Any) -> None:
        self.x_section = real_scalar(x_section, "x_section", "section position in m")
        self.dx = real_scalar(dx, "dx", "particle spacing in m", positive=True)
        self.bed_z = bed_z
        _bed_function(bed_z)  # validate now rather than at the first state
        self.g = real_scalar(g, "g", "gravity in m/s^2", positive=True)
        self.section_kw = section_kw
        self._t: list[float] = []
        self._v: dict[str, list[float]] = {k: [] for k in self._FIELDS}

    def add(self, t: float, x: ArrayLike, y: ArrayLike, u: ArrayLike, kind: ArrayLike,
            mass: ArrayLike, rho: ArrayLike | None = None) -> float:
        """Measure one state at time ``t`` [s] (later than the previous one); returns E [m]."""
        tf = real_scalar(t, "t", "time in s")
        if self._t and tf <= self._t[-1]:
            raise InputError(f"t = {tf!r} s must be later than the previous state "
                             f"({self._t[-1]!r} s)")
        f = section_flow(x, y, u, kind, mass, self.x_section, self.dx, self.bed_z, rho=rho,
                         **self.section_kw)
        d, q = f["depth"], f["discharge"]
        e = float(specific_energy(d, q, self.g)) if d > 0.0 and math.isfinite(q) else math.nan
        self._t.append(tf)
        for key, val in zip(self._FIELDS, (d, q, f["mean_velocity"], e), strict=True):
            self._v[key].append(val)
        return e

    def __len__(self) -> int:
        return len(self._t)

    @property
    def t(self) -> NDArray[np.float64]:
        """Sample times [s], shape (N,)."""
        return np.asarray(self._t, dtype=np.float64)

    def values(self, quantity: str = "energy") -> NDArray[np.float64]:
        """Series of ``quantity`` ("depth" [m], "discharge" [m^2/s], "mean_velocity" [m/s],
        "energy" [m]), shape (N,)."""
        if quantity not in self._v:
            raise InputError(f"quantity must be one of {self._FIELDS}, got {quantity!r}")
        return np.asarray(self._v[quantity], dtype=np.float64)

    def steady(self, window: float, rel_tol: float, quantity: str = "energy",
               **kw: Any) -> SteadyWindow:
        """:func:`steady_window` of one quantity."""
        return steady_window(self.t, self.values(quantity), window, rel_tol, **kw)

    def statistics(self, t0: float, t1: float | None = None) -> dict[str, TimeStatistics]:
        """:func:`time_statistics` of every quantity over ``[t0, t1]``."""
        return {k: time_statistics(self.t, self.values(k), t0, t1) for k in self._FIELDS}


# --- lengths of the time-averaged jump; force of the bed on the water --------------------------


def surface_velocity(x: ArrayLike, y: ArrayLike, u: ArrayLike, kind: ArrayLike,
                     x_edges: ArrayLike, eta: ArrayLike, band: float) -> NDArray[np.float64]:
    """Mean horizontal velocity of the surface layer of each column, in one binning pass.

    Column k holds the FLUID particles with ``x_edges[k] <= x < x_edges[k+1]``; its surface
    layer the ones with ``eta_k - band < y <= eta_k``, ``eta_k`` the column's free surface
    (:func:`free_surface`: the top particle + dx/2). With ``band = 1.5 dx`` that is the top
    particle row (0.5 dx below the surface on a lattice; the second row, 1.5 dx below, is
    just outside) and about half the next in a disordered flow.

    Parameters
    ----------
    x, y, u : array_like of float, shape (n,)
        Positions [m] and horizontal velocities [m/s].
    kind : array_like of int, shape (n,)
        Particle kinds; only FLUID particles count.
    x_edges : array_like, shape (m + 1,)
        Column edges [m], increasing.
    eta : array_like, shape (m,)
        Surface elevation of each column [m]; NaN: no surface (the column gives NaN).
    band : float
        Layer thickness [m] below the surface.

    Returns
    -------
    ndarray, shape (m,)
        Mean u [m/s] of each column's surface layer; NaN where it holds no particle.
    """
    xa = finite_array(x, "x")
    n = xa.size
    ya = finite_array(y, "y", n)
    ua = finite_array(u, "u", n)
    fluid = _kind(kind, n)
    edges = _edges(x_edges)
    m = edges.size - 1
    surf = np.asarray(eta, dtype=np.float64)
    if surf.shape != (m,):
        raise InputError(f"eta must have one entry per column ({m}), got shape "
                         f"{surf.shape}")
    w = real_scalar(band, "band", "surface layer thickness in m", positive=True)
    k = np.searchsorted(edges, xa, side="right") - 1
    ok = fluid & (k >= 0) & (k < m)
    k = k[ok]
    top = surf[k]
    with np.errstate(invalid="ignore"):  # NaN surface: no layer
        keep = (ya[ok] <= top) & (ya[ok] > top - w)
    count = np.bincount(k[keep], minlength=m)
    total = np.bincount(k[keep], weights=ua[ok][keep], minlength=m)
    out = np.full(m, np.nan)
    np.divide(total, count, out=out, where=count > 0)
    return out


def _grad_factors(kernel: int, r: NDArray[np.float64], h: float) -> NDArray[np.float64]:
    """F(r) = (dW/dr) / r [1/m^4] of :func:`sph.engine.kernel.grad_factor`, vectorised (0 at r = 0
    and outside the support 2h)."""
    q = r / h
    if kernel == WENDLAND_C2:
        t = np.clip(1.0 - 0.5 * q, 0.0, None)
        f = -5.0 * _ALPHA_WENDLAND / h ** 4 * t ** 3
    elif kernel == CUBIC_SPLINE:
        with np.errstate(divide="ignore", invalid="ignore"):
            f = _ALPHA_CUBIC / h ** 4 * np.where(
                q < 1.0, -3.0 + 2.25 * q, -0.75 * np.clip(2.0 - q, 0.0, None) ** 2 / q)
    else:
        raise InputError(f"kernel must be WENDLAND_C2 ({WENDLAND_C2}) or "
                         f"CUBIC_SPLINE ({CUBIC_SPLINE}), got {kernel!r}")
    return np.where((r > 0.0) & (q < 2.0), f, 0.0)


def wall_force(fluid: dict[str, ArrayLike], wall: dict[str, ArrayLike], mass: float, h: float,
               *, c0: float = 0.0, alpha: float = 0.0, nu: ArrayLike = 0.0,
               wall_viscosity: float = 0.0, kernel: int = WENDLAND_C2
               ) -> tuple[float, float]:
    """Force [N/m] the wall particles exert on a set of fluid particles, by the solver's terms.

    The pair terms of :func:`sph.engine.physics.interactions` for a fluid particle i and a wall
    particle j within ``2h`` (``r_ij = r_i - r_j``, ``v_ij = v_i - v_j``, ``grad_i W_ij =
    r_ij F(r_ij)``, one mass m for all), summed over all such pairs::

        f_ij = -m^2 (p_i/rho_i^2 + p_j/rho_j^2) grad_i W_ij                     pressure
               + w m^2 alpha c0 min(mu_ij, 0) 2/(rho_i + rho_j) grad_i W_ij     artificial
               + w m^2 4 nu_i r_ij.grad_i W_ij / ((rho_i + rho_j)(r^2 + eta^2)) v_ij   laminar

    with ``mu_ij = h v_ij.r_ij / (r^2 + eta^2)``, ``eta^2 = 0.01 h^2`` and ``w`` the
    scheme's ``wall_viscosity``. Every term is antisymmetric in (i, j): called with the roles
    swapped (and one viscosity) it gives minus the force, that of the fluid on the walls.
    The drag of the water on the walls is minus the returned force. Pairs are found with
    :class:`scipy.spatial.cKDTree` (``sparse_distance_matrix``), O(n log n).

    Parameters
    ----------
    fluid, wall : dict of array_like
        The two particle sets: ``x, y, u, v, rho, p`` (positions [m], velocities [m/s],
        densities [kg/m^3], pressures [Pa]), arrays of shape (n_f,) and (n_w,).
    mass : float
        Particle mass [kg/m].
    h : float
        Smoothing length [m].
    c0, alpha : float, optional
        Speed of sound [m/s] and artificial-viscosity coefficient of the scheme.
    nu : float or array_like, shape (n_f,), optional
        Laminar kinematic viscosity [m^2/s] of each fluid particle (the solver uses the fluid
        particle's own across a wall pair).
    wall_viscosity : float, optional
        Factor on the viscous terms of fluid-wall pairs (0: a free-slip wall).
    kernel : int, optional
        :data:`sph.engine.kernel.WENDLAND_C2` or :data:`sph.engine.kernel.CUBIC_SPLINE`.

    Returns
    -------
    (float, float)
        ``(F_x, F_y)`` [N/m], the force on the fluid set.
    """
    sets = []
    for name, d in (("fluid", fluid), ("wall", wall)):
        try:
            xa = finite_array(d["x"], f"{name}['x']")
            n = xa.size
            arrs = [xa] + [finite_array(d[k], f"{name}[{k!r}]", n) for k in ("y", "u", "v")]
            arrs.append(_per_particle(d["rho"], f"{name}['rho']", "density in kg/m^3", n))
            arrs.append(finite_array(d["p"], f"{name}['p']", n))
        except (KeyError, TypeError) as exc:
            raise InputError(f"{name} must map x, y, u, v, rho, p to arrays") from exc
        sets.append(arrs)
    (xf, yf, uf, vf, rf, pf), (xw, yw, uw, vw, rw, pw) = sets
    m = real_scalar(mass, "mass", "particle mass in kg/m", positive=True)
    hh = real_scalar(h, "h", "smoothing length in m", positive=True)
    c = real_scalar(c0, "c0", "speed of sound in m/s")
    a = real_scalar(alpha, "alpha", "artificial viscosity coefficient")
    wv = real_scalar(wall_viscosity, "wall_viscosity", "factor on the wall's viscous terms")
    nu_f = np.full(xf.size, real_scalar(nu, "nu", "kinematic viscosity in m^2/s")) \
        if np.ndim(nu) == 0 else finite_array(nu, "nu", xf.size)
    if min(c, a, wv) < 0.0 or np.any(nu_f < 0.0):
        raise InputError("c0, alpha, nu and wall_viscosity must be >= 0")
    if xf.size == 0 or xw.size == 0:
        return 0.0, 0.0
    pairs = cKDTree(np.column_stack([xf, yf])).sparse_distance_matrix(
        cKDTree(np.column_stack([xw, yw])), 2.0 * hh, output_type="ndarray")
    i = pairs["i"].astype(np.int64)
    j = pairs["j"].astype(np.int64)
    rx = xf[i] - xw[j]
    ry = yf[i] - yw[j]
    vx = uf[i] - uw[j]
    vy = vf[i] - vw[j]
    r2 = rx * rx + ry * ry
    f = _grad_factors(kernel, np.sqrt(r2), hh)
    inv_r2 = 1.0 / (r2 + 0.01 * hh * hh)
    inv_rhobar = 2.0 / (rf[i] + rw[j])
    mu = hh * (vx * rx + vy * ry) * inv_r2
    # per unit m^2: the pressure and artificial terms act along r_ij, the laminar along v_ij
    along_r = (-(pf[i] / rf[i] ** 2 + pw[j] / rw[j] ** 2)
               + wv * a * c * np.minimum(mu, 0.0) * inv_rhobar) * f
    lam = wv * 2.0 * nu_f[i] * r2 * f * inv_r2 * inv_rhobar
    fx = m * m * float(np.sum(along_r * rx + lam * vx))
    fy = m * m * float(np.sum(along_r * ry + lam * vy))
    return fx, fy
