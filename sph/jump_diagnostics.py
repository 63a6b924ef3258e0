"""Measuring a hydraulic jump from SPH particle states (data only; no plotting).

Inputs are plain arrays of one particle state, SI units, per unit width (2D): positions
``x, y`` [m], velocities ``u, v`` [m/s], densities ``rho`` [kg/m^3] (float64, shape (n,)),
``kind`` (integer, shape (n,); only :data:`sph.physics.FLUID` particles count as water), the
particle ``mass`` [kg/m] (a scalar or shape (n,)), the spacing ``dx`` [m], the smoothing length
``h`` [m] (default :func:`sph.kernel.smoothing_length` of ``dx``) and the bed ``bed_z``: a
vectorised callable ``z = bed_z(x)`` of absolute elevation [m], a constant level [m], or a pair
``(xb, zb)`` of node arrays (piecewise linear, constant beyond the end nodes). Bad input raises
:class:`reference.errors.HydraulicInputError` naming the argument; a jump that is absent from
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
* Toe (:func:`toe_position`): the most upstream interpolated x where the depth rises through
  ``y1 + TOE_FRACTION (y2 - y1)``, ``TOE_FRACTION = 0.2``, and stays above it for ``TOE_PERSIST
  = 3`` valid columns, with a column below it upstream (the supercritical inflow; optionally
  checked against the critical depth). 0.2 sits near the start of the rise (the lab toe) yet
  ``0.2 (y2 - y1) >= 0.2 y1`` (``y2 >= 2 y1`` for ``F1 >= 1.75``), i.e. >= 2 dx at ``y1 = 10 dx``:
  four times the +-dx/2 quantisation of the surface. ``reference.pyclaw_jump`` uses 0.5 (the
  mid-depth crossing); pass ``fraction=0.5`` to compare toe positions with it.
* Jump end (:func:`jump_end`): the first x downstream of the toe where the depth reaches
  ``END_FRACTION y2 = 0.95 y2``; ``roller_length = x_end - x_toe`` (surface-profile roller
  length, cf. :func:`reference.hydraulics.roller_length`). That is a per-state measure: a
  roller crest reaches 0.95 y2 long before the surface levels out.
* Lengths of the time-averaged jump, as the literature measures them: the jump length
  (:func:`levelling_point`) from the mean toe to the first x from which the mean surface
  stays within ``LEVEL_BAND = 2 %`` of y2 with a slope below ``LEVEL_SLOPE = 0.02`` (fitted
  over y2/2) up to the end of the reach; the roller length (:func:`stagnation_point`) from the
  mean toe to the surface stagnation point (Hager, Bremen & Kawagoshi 1990), where the mean
  velocity of the surface layer (:func:`surface_velocity`, ``SURFACE_BAND_DX = 1.5`` dx thick)
  turns from reverse to forward for good.
* Bed force (:func:`wall_force`): the force of wall particles on fluid particles from the
  solver's own pair terms (pressure, and the viscous terms scaled by ``wall_viscosity``).
* Steady state (:func:`steady_window`): drift of a trailing window = difference of the means of
  its two halves; the state is steady from the start of the earliest window after which *every*
  full trailing window has ``|mean_2 - mean_1| <= max(rel_tol |mean|, abs_tol)``.
* Uncertainty (:func:`time_statistics`): mean +- std over the steady window, and the standard
  error from non-overlapping batch means (``floor(sqrt N)`` batches), never below the iid value
  ``std / sqrt(N)``; ``n_eff = (std / sem)^2``. NaN samples are dropped and counted.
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

from reference.errors import HydraulicInputError
from reference.hydraulics import (
    GRAVITY,
    belanger,
    critical_depth,
    froude_number,
    specific_energy,
    subcritical_root,
)
from sph.kernel import (
    _ALPHA_CUBIC,
    _ALPHA_WENDLAND,
    CUBIC_SPLINE,
    WENDLAND_C2,
    grad_factor,
    kernel_w,
    smoothing_length,
)
from sph.neighbours import CellGrid, NeighbourSearch
from sph.physics import FLUID

__all__ = [
    "DepthProfile",
    "JumpLocation",
    "JumpMeasures",
    "MeanLength",
    "SpecificEnergySeries",
    "SteadyWindow",
    "TimeStatistics",
    "bed_shear_stress",
    "crest_level",
    "depth",
    "depth_profile",
    "free_surface",
    "jump_end",
    "jump_measures",
    "levelling_point",
    "rise_end",
    "local_slope",
    "locate_jump",
    "section_flow",
    "stagnation_point",
    "steady_window",
    "surface_velocity",
    "time_average",
    "time_statistics",
    "toe_position",
    "vorticity_grid",
    "wall_force",
]

MIN_NEIGHBOURS: int = 5  # spray filter: fewer fluid neighbours within 2h = spray (docstring)
TOE_FRACTION: float = 0.2  # toe at y1 + 0.2 (y2 - y1) (module docstring)
TOE_PERSIST: int = 3  # valid columns the depth must stay above the toe threshold
END_FRACTION: float = 0.95  # jump end where the depth reaches 0.95 y2
SHEPARD_MIN: float = 0.5  # grid points with sum_j V_j W below this are not water
DET_TOL: float = 0.01  # |det M| / (M_00 M_11) below this: gradient undefined (NaN)
BAND_DX: float = 1.0  # bed-shear band: the first particle row (rows centred at dx/2, 3dx/2)
NU_WATER: float = 1.0e-6  # kinematic viscosity of water at 20 C [m^2/s]
MIN_HALF_SAMPLES: int = 3  # finite samples each half-window needs in steady_window
LEVEL_BAND: float = 0.02  # levelled: mean depth within 2 % of y2 (levelling_point) ...
LEVEL_SLOPE: float = 0.02  # ... and |mean surface slope| <= 0.02 ...
LEVEL_BASE_Y2: float = 0.5  # ... the slope fitted over y2 / 2
SURFACE_BAND_DX: float = 1.5  # surface layer: within 1.5 dx below the surface

BedLike = Callable[[NDArray[np.float64]], ArrayLike] | float | tuple[ArrayLike, ArrayLike]
Datum = str | float


# --- input handling ----------------------------------------------------------------------------


def _array(value: ArrayLike, name: str, n: int | None = None) -> NDArray[np.float64]:
    """``value`` as a finite 1D float64 array (of length ``n`` if given)."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise HydraulicInputError(f"{name} must be a numeric array, got {value!r}") from exc
    if a.ndim != 1:
        raise HydraulicInputError(f"{name} must be a 1D array, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise HydraulicInputError(f"{name} must have {n} entries (one per particle), got "
                                  f"{a.shape[0]}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise HydraulicInputError(f"{name} has a non-finite entry at index {bad[0]} "
                                  f"({a[bad[0]]!r})")
    return a


def _kind(kind: ArrayLike, n: int) -> NDArray[np.bool_]:
    """Mask of the FLUID particles."""
    k = np.asarray(kind)
    if k.ndim != 1 or k.shape[0] != n or not np.issubdtype(k.dtype, np.integer):
        raise HydraulicInputError(f"kind must be a 1D integer array with {n} entries (FLUID = "
                                  f"{FLUID}), got {k.dtype} {k.shape}")
    return k == FLUID


def _scalar(value: object, name: str, what: str, *, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise HydraulicInputError(f"{name} must be a real number ({what}), got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0.0):
        req = "finite and positive" if positive else "finite"
        raise HydraulicInputError(f"{name} must be {req} ({what}), got {v!r}")
    return v


def _per_particle(value: ArrayLike, name: str, what: str, n: int) -> NDArray[np.float64]:
    """A positive scalar broadcast to (n,), or a positive array of shape (n,)."""
    if np.ndim(value) == 0:
        return np.full(n, _scalar(value, name, what, positive=True))
    a = _array(value, name, n)
    if np.any(a <= 0.0):
        raise HydraulicInputError(f"{name} must be positive ({what}), got {a.min()!r}")
    return a


def _edges(x_edges: ArrayLike, name: str = "x_edges") -> NDArray[np.float64]:
    e = _array(x_edges, name)
    if e.size < 2 or np.any(np.diff(e) <= 0.0):
        raise HydraulicInputError(f"{name} must hold >= 2 strictly increasing column edges [m]")
    return e


def _increasing(value: ArrayLike, name: str) -> NDArray[np.float64]:
    a = _array(value, name)
    if a.size < 1 or np.any(np.diff(a) <= 0.0):
        raise HydraulicInputError(f"{name} must be non-empty and strictly increasing [m]")
    return a


def _state(x: ArrayLike, y: ArrayLike, u: ArrayLike, v: ArrayLike, rho: ArrayLike,
           kind: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64], NDArray[np.float64],
                                     NDArray[np.float64], NDArray[np.bool_]]:
    """Validated particle state: x, y, u, v, rho as float arrays of one length, fluid mask."""
    xa = _array(x, "x")
    n = xa.size
    return (xa, _array(y, "y", n), _array(u, "u", n), _array(v, "v", n),
            _per_particle(rho, "rho", "density in kg/m^3", n), _kind(kind, n))


def _smoothing(h: float | None, dx: float) -> float:
    return smoothing_length(dx) if h is None else _scalar(h, "h", "smoothing length in m",
                                                          positive=True)


def _bed_function(bed_z: BedLike) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
    """Normalise the bed to a vectorised ``z(x)`` that checks its own output."""
    if callable(bed_z):
        def call(x: NDArray[np.float64]) -> NDArray[np.float64]:
            try:
                z = np.asarray(bed_z(x), dtype=np.float64)
                z = np.broadcast_to(z, x.shape).copy()  # a constant-returning callable is fine
            except (TypeError, ValueError) as exc:
                raise HydraulicInputError(f"bed_z(x) must return elevations [m] of the shape "
                                          f"of x {x.shape}: {exc}") from exc
            if not np.all(np.isfinite(z)):
                raise HydraulicInputError("bed_z(x) returned a non-finite elevation")
            return z
        return call
    if isinstance(bed_z, tuple | list) and len(bed_z) == 2:
        xb = _array(bed_z[0], "bed_z[0] (bed node x)")
        zb = _array(bed_z[1], "bed_z[1] (bed node z)", xb.size)
        if xb.size < 2 or np.any(np.diff(xb) <= 0.0):
            raise HydraulicInputError("bed_z[0] (bed node x) must hold >= 2 increasing values")
        return lambda x: np.interp(x, xb, zb)
    if isinstance(bed_z, numbers.Real) and not isinstance(bed_z, bool):
        z0 = _scalar(bed_z, "bed_z", "a constant bed elevation in m")
        return lambda x: np.full(np.shape(x), z0)
    raise HydraulicInputError(f"bed_z must be a callable z(x), a level in m or a pair (xb, zb) "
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
    lo = _scalar(x_lo, "x_lo", "reach start in m")
    hi = _scalar(x_hi, "x_hi", "reach end in m")
    step = _scalar(dx, "dx", "particle spacing in m", positive=True) / 16.0
    if hi <= lo:
        raise HydraulicInputError(f"crest_level: x_hi = {hi!r} must exceed x_lo = {lo!r}")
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
        raise HydraulicInputError(f"datum must be {valid}, got {datum!r}{hint}")
    return np.full(xc.shape, _scalar(datum, "datum", "a datum elevation in m"))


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
    # a cell a hair above the radius: exact counts (sph.neighbours docstring, round-off)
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
    xa = _array(x, "x")
    n = xa.size
    ya = _array(y, "y", n)
    fluid = _kind(kind, n)
    dx_f = _scalar(dx, "dx", "particle spacing in m", positive=True)
    edges = _edges(x_edges)
    h_f = _smoothing(h, dx_f)
    if isinstance(min_neighbours, bool) or not isinstance(min_neighbours, numbers.Integral):
        raise HydraulicInputError(f"min_neighbours must be an integer, got {min_neighbours!r}")
    gap = None if max_gap is None else _scalar(max_gap, "max_gap", "a length in m",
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
    xa = _array(x, "x")
    n = xa.size
    ya = _array(y, "y", n)
    ua = _array(u, "u", n)
    fluid = _kind(kind, n)
    m = _per_particle(mass, "mass", "particle mass in kg/m", n)
    dx_f = _scalar(dx, "dx", "particle spacing in m", positive=True)
    vol = np.full(n, dx_f * dx_f) if rho is None else m / _per_particle(
        rho, "rho", "density in kg/m^3", n)
    w = dx_f if width is None else _scalar(width, "width", "slab width in m", positive=True)
    scalar = np.ndim(x_section) == 0
    xs = np.atleast_1d(_array(np.atleast_1d(x_section), "x_section"))
    bed = _bed_function(bed_z)
    base = _datum_levels(bed, bed_z, xs, datum, 0.0, 0.0, dx_f, allow_crest=False)
    lo = float(xs.min()) - 0.5 * w
    hi = float(xs.max()) + 0.5 * w
    if isinstance(min_neighbours, bool) or not isinstance(min_neighbours, numbers.Integral):
        raise HydraulicInputError(f"min_neighbours must be an integer, got {min_neighbours!r}")
    gap = None if max_gap is None else _scalar(max_gap, "max_gap", "a length in m",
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
      the particles' volumes; :meth:`sph.flume.FlumeProbe.volume_depth` counts dx^2 each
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
    xa = _array(x, "x")
    n = xa.size
    ua = _array(u, "u", n)
    pa = _array(p, "p", n)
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


def _profile_xy(x_centres: ArrayLike, depth_: ArrayLike) -> tuple[NDArray[np.float64],
                                                                 NDArray[np.float64]]:
    """Valid (finite-depth) columns of a profile, x increasing."""
    xc = _increasing(x_centres, "x_centres")
    d = np.asarray(depth_, dtype=np.float64)
    if d.shape != xc.shape:
        raise HydraulicInputError(f"depth must have the shape of x_centres {xc.shape}, got "
                                  f"{d.shape}")
    ok = np.isfinite(d)
    return xc[ok], d[ok]


def _find_toe(x_centres: ArrayLike, depth_: ArrayLike, y1: float, y2: float, fraction: float,
              persist: int, q: float | None, g: float) -> tuple[float, str]:
    """Toe position [m] (NaN if none) and the reason when there is none ('' otherwise)."""
    if not 0.0 < fraction < 1.0:
        raise HydraulicInputError(f"fraction must lie in (0, 1), got {fraction!r}")
    if isinstance(persist, bool) or not isinstance(persist, numbers.Integral) or persist < 1:
        raise HydraulicInputError(f"persist must be an integer >= 1, got {persist!r}")
    xv, dv = _profile_xy(x_centres, depth_)
    if not (math.isfinite(y1) and math.isfinite(y2) and 0.0 < y1 < y2):
        return math.nan, f"no jump: need finite 0 < y1 < y2, got y1 = {y1!r}, y2 = {y2!r}"
    if xv.size < 2:
        return math.nan, "fewer than 2 columns hold water"
    level = y1 + fraction * (y2 - y1)
    above = (dv >= level).astype(np.int8)
    step = np.diff(np.concatenate(([0], above, [0])))
    starts = np.flatnonzero(step == 1)
    ends = np.flatnonzero(step == -1)  # runs above the level: [starts[r], ends[r])
    runs = starts[ends - starts >= persist]
    if runs.size == 0:
        return math.nan, (f"the depth never stays above y1 + {fraction:g} (y2 - y1) = "
                          f"{level:.4g} m for {persist} columns: no jump in the window")
    i = int(runs[0])
    if i == 0:
        return math.nan, ("the depth at the upstream end already exceeds the toe level: the "
                          "toe lies upstream of the window, or the jump is drowned")
    if q is not None and not np.any(dv[:i] < float(critical_depth(q, g))):
        return math.nan, "no supercritical inflow upstream of the rise (depth >= critical)"
    x_toe = xv[i - 1] + (level - dv[i - 1]) * (xv[i] - xv[i - 1]) / (dv[i] - dv[i - 1])
    return float(x_toe), ""


def toe_position(x_centres: ArrayLike, depth: ArrayLike, y1: float, y2: float, *,
                 fraction: float = TOE_FRACTION, persist: int = TOE_PERSIST,
                 q: float | None = None, g: float = GRAVITY) -> float:
    """Jump toe: the most upstream rise of the depth through ``y1 + fraction (y2 - y1)``.

    Parameters
    ----------
    x_centres : array_like, shape (m,)
        Column centres [m], strictly increasing.
    depth : array_like, shape (m,)
        Depths [m]; NaN columns (no water) are skipped.
    y1, y2 : float
        Inflow and sequent depth [m] (measured or Belanger).
    fraction : float, optional
        Toe level as a fraction of the rise, in (0, 1); default 0.2 (module docstring).
    persist : int, optional
        The depth must stay at or above the level for this many consecutive valid columns
        (so a single splash column upstream is not a toe); default 3.
    q, g : float, optional
        If ``q`` [m^2/s] is given, some column upstream of the rise must also be below the
        critical depth ``(q^2/g)^(1/3)``.

    Returns
    -------
    float
        ``x_toe`` [m], linearly interpolated between the last column below the level and the
        first above it; NaN if there is no jump in the window (:func:`locate_jump` says why).
    """
    return _find_toe(x_centres, depth, y1, y2, fraction, persist, q, g)[0]


def jump_end(x_centres: ArrayLike, depth: ArrayLike, y2: float, x_toe: float, *,
             fraction: float = END_FRACTION) -> float:
    """End of the surface rise: first x > ``x_toe`` where the depth reaches ``fraction y2``.

    Parameters
    ----------
    x_centres, depth : array_like, shape (m,)
        Column centres [m] (increasing) and depths [m] (NaN skipped).
    y2 : float
        Sequent depth [m].
    x_toe : float
        Toe position [m] (:func:`toe_position`).
    fraction : float, optional
        Default 0.95.

    Returns
    -------
    float
        ``x_end`` [m], interpolated between the last valid column below the level and the first
        at or above it; NaN if ``x_toe`` or ``y2`` is NaN or the level is not reached.
    """
    if not 0.0 < fraction <= 1.0:
        raise HydraulicInputError(f"fraction must lie in (0, 1], got {fraction!r}")
    xv, dv = _profile_xy(x_centres, depth)
    if not (math.isfinite(x_toe) and math.isfinite(y2) and y2 > 0.0):
        return math.nan
    level = fraction * y2
    hit = np.flatnonzero((xv > x_toe) & (dv >= level))
    if hit.size == 0:
        return math.nan
    i = int(hit[0])
    if i == 0 or dv[i - 1] >= level:
        return float(xv[i])
    return float(xv[i - 1] + (level - dv[i - 1]) * (xv[i] - xv[i - 1]) / (dv[i] - dv[i - 1]))


@dataclass(frozen=True)
class JumpLocation:
    """Where the jump is in a depth profile.

    Attributes
    ----------
    x_toe, x_end : float
        Toe and end of the surface rise [m]; NaN when not found.
    roller_length : float
        ``x_end - x_toe`` [m] (surface-profile roller length); NaN unless both are found.
    toe_found, end_found : bool
        Flags.
    reason : str
        Why something was not found ('' when both were).
    """

    x_toe: float
    x_end: float
    roller_length: float
    toe_found: bool
    end_found: bool
    reason: str


def locate_jump(x_centres: ArrayLike, depth: ArrayLike, y1: float, y2: float, *,
                toe_fraction: float = TOE_FRACTION, end_fraction: float = END_FRACTION,
                persist: int = TOE_PERSIST, q: float | None = None,
                g: float = GRAVITY) -> JumpLocation:
    """Toe, end and roller length with flags (:func:`toe_position`, :func:`jump_end`).

    Never raises for a missing jump (only for malformed arguments); see :class:`JumpLocation`.
    """
    x_toe, reason = _find_toe(x_centres, depth, y1, y2, toe_fraction, persist, q, g)
    x_end = jump_end(x_centres, depth, y2, x_toe, fraction=end_fraction)
    if math.isfinite(x_toe) and not math.isfinite(x_end):
        reason = f"the depth never reaches {end_fraction:g} y2 downstream of the toe"
    return JumpLocation(x_toe=x_toe, x_end=x_end, roller_length=x_end - x_toe,
                        toe_found=math.isfinite(x_toe), end_found=math.isfinite(x_end),
                        reason=reason)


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
            raise HydraulicInputError("profile must be a DepthProfile or (x_centres, depth)"
                                      ) from exc
    xv, dv = _profile_xy(xc, d)
    x1 = _scalar(y1_section, "y1_section", "upstream section in m")
    x2 = _scalar(y2_section, "y2_section", "downstream section in m")
    if x2 <= x1:
        raise HydraulicInputError(f"y2_section = {x2!r} m must lie downstream of y1_section = "
                                  f"{x1!r} m")
    g_f = _scalar(g, "g", "gravity in m/s^2", positive=True)
    qs = np.atleast_1d(np.asarray(q, dtype=np.float64))
    if qs.shape not in ((1,), (2,)):
        raise HydraulicInputError(f"q must be a discharge in m^2/s or a pair (q1, q2), got {q!r}")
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
    grad_r W(r - r_j) = -d F`` (F = :func:`sph.kernel.grad_factor`), ``sums[k, i]`` receives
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
    of :mod:`sph.kernel`), each velocity component f has the first-order corrected SPH gradient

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
        :data:`sph.kernel.WENDLAND_C2` (default) or :data:`sph.kernel.CUBIC_SPLINE`.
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
    h_f = _scalar(h, "h", "smoothing length in m", positive=True)
    xga = _increasing(xg, "xg")
    yga = _increasing(yg, "yg")
    smin = _scalar(shepard_min, "shepard_min", "Shepard sum threshold", positive=True)
    if kernel not in (0, 1) or isinstance(kernel, bool):
        raise HydraulicInputError(f"kernel must be WENDLAND_C2 (0) or CUBIC_SPLINE (1), got "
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
    dx_f = _scalar(dx, "dx", "particle spacing in m", positive=True)
    edges = _edges(x_edges)
    nu_f = _scalar(nu, "nu", "kinematic viscosity in m^2/s")
    if nu_f < 0.0:
        raise HydraulicInputError(f"nu must be >= 0 (kinematic viscosity in m^2/s), got {nu_f!r}")
    nut = np.full(n, _scalar(nu_t, "nu_t", "eddy viscosity in m^2/s")) if np.ndim(nu_t) == 0 \
        else _array(nu_t, "nu_t", n)
    b = BAND_DX * dx_f if band is None else _scalar(band, "band", "a length in m", positive=True)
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


def _series(t: ArrayLike, series: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    ta = _increasing(t, "t")
    s = np.asarray(series, dtype=np.float64)
    if s.shape != ta.shape:
        raise HydraulicInputError(f"series must have the shape of t {ta.shape}, got {s.shape}")
    if np.any(np.isinf(s)):
        raise HydraulicInputError("series has an infinite sample (use NaN for a missing one)")
    return ta, s


@dataclass(frozen=True)
class SteadyWindow:
    """Result of :func:`steady_window`.

    Attributes
    ----------
    t_start : float
        Earliest time [s] from which the series is steady (a sample time); NaN if never.
    steady : bool
        Whether a steady start was found.
    reason : str
        Why not ('' when steady).
    drift : ndarray, shape (N,)
        ``|mean_2 - mean_1|`` of the trailing window ending at each sample (NaN where no full
        window ends there, or a half has too few finite samples).
    tolerance : ndarray, shape (N,)
        ``max(rel_tol |mean|, abs_tol)`` of that window.
    """

    t_start: float
    steady: bool
    reason: str
    drift: NDArray[np.float64]
    tolerance: NDArray[np.float64]


def steady_window(t: ArrayLike, series: ArrayLike, window: float, rel_tol: float, *,
                  abs_tol: float = 0.0, max_missing: float = 0.5) -> SteadyWindow:
    """Earliest start of the steady state of a time series.

    Rule. The trailing window ending at sample ``e`` is ``[t_e - window, t_e]``, split by time
    into the halves ``[t_e - window, t_e - window/2)`` and ``[t_e - window/2, t_e]``. It passes
    if both halves hold at least 3 finite samples, at most ``max_missing`` of its samples are
    NaN, and the means of its halves differ by ``|m_2 - m_1| <= max(rel_tol |m|, abs_tol)``
    (m: the window mean): the running mean drifts by less than ``rel_tol`` over half a window.
    The series is steady from the first sample of the earliest window such that it and every
    later full window pass (a later failure, e.g. the jump starting to move, resets it).
    Choose ``rel_tol`` above the noise of the half-means, ``~2 std / (|m| sqrt(n_eff / 2))``,
    and ``abs_tol`` for series whose mean may be ~0 (a toe position near x = 0).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing (spacing may vary; means are sample means).
    series : array_like, shape (N,)
        Samples; NaN marks a missing one (e.g. no toe found in that state).
    window : float
        Window length [s], > 0.
    rel_tol : float
        Relative drift bound, >= 0.
    abs_tol : float, optional
        Absolute drift bound [units of the series], >= 0.
    max_missing : float, optional
        Largest NaN fraction of a passing window, in [0, 1).

    Returns
    -------
    SteadyWindow
        ``t_start`` NaN and ``steady=False`` (with a reason) when the series is not steady at
        its end or shorter than a window.
    """
    ta, s = _series(t, series)
    w = _scalar(window, "window", "window length in s", positive=True)
    rt = _scalar(rel_tol, "rel_tol", "relative drift bound")
    at = _scalar(abs_tol, "abs_tol", "absolute drift bound")
    mm = _scalar(max_missing, "max_missing", "NaN fraction")
    if rt < 0.0 or at < 0.0 or not 0.0 <= mm < 1.0:
        raise HydraulicInputError(f"need rel_tol >= 0, abs_tol >= 0 and 0 <= max_missing < 1, "
                                  f"got {rt!r}, {at!r}, {mm!r}")
    n = ta.size
    ok = np.isfinite(s)
    csum = np.concatenate(([0.0], np.cumsum(np.where(ok, s, 0.0))))
    cnt = np.concatenate(([0], np.cumsum(ok)))
    lo = np.searchsorted(ta, ta - w, side="left")
    mid = np.searchsorted(ta, ta - 0.5 * w, side="left")
    hi = np.arange(1, n + 1)
    full = ta - w >= ta[0] - 1e-12 * w  # a whole window of data ends here
    n1 = cnt[mid] - cnt[lo]
    n2 = cnt[hi] - cnt[mid]
    enough = full & (n1 >= MIN_HALF_SAMPLES) & (n2 >= MIN_HALF_SAMPLES) & (
        (hi - lo) - (n1 + n2) <= mm * (hi - lo))
    drift = np.full(n, np.nan)
    tol = np.full(n, np.nan)
    e = np.flatnonzero(enough)
    m1 = (csum[mid[e]] - csum[lo[e]]) / n1[e]
    m2 = (csum[hi[e]] - csum[mid[e]]) / n2[e]
    mean = (csum[hi[e]] - csum[lo[e]]) / (n1[e] + n2[e])
    drift[e] = np.abs(m2 - m1)
    tol[e] = np.maximum(rt * np.abs(mean), at)
    passed = enough.copy()
    passed[e] = drift[e] <= tol[e]
    ends = np.flatnonzero(full)
    if ends.size == 0:
        return SteadyWindow(math.nan, False, "the series is shorter than one window", drift, tol)
    if not passed[-1]:
        why = ("the last window has too many missing samples" if not enough[-1] else
               f"not steady at the end: drift {drift[-1]:.3g} > tolerance {tol[-1]:.3g}")
        return SteadyWindow(math.nan, False, why, drift, tol)
    failed = ends[~passed[ends]]
    first = ends[0] if failed.size == 0 else failed[-1] + 1
    return SteadyWindow(float(ta[lo[first]]), True, "", drift, tol)


@dataclass(frozen=True)
class TimeStatistics:
    """Time average of a series over ``[t0, t1]`` with its uncertainty.

    Attributes
    ----------
    mean, std : float
        Mean and sample standard deviation (ddof = 1) of the finite samples: quote an SPH
        number as ``mean +- std`` (its fluctuation).
    sem : float
        Standard error of the mean from batch means (NaN for fewer than 4 samples).
    n, n_missing : int
        Finite and NaN samples in the window.
    n_eff : float
        Effective number of independent samples, ``(std / sem)^2 <= n``.
    t0, t1 : float
        The window [s].
    """

    mean: float
    std: float
    sem: float
    n: int
    n_missing: int
    n_eff: float
    t0: float
    t1: float

    def __str__(self) -> str:
        return f"{self.mean:.6g} +- {self.std:.2g} (sem {self.sem:.2g}, n_eff {self.n_eff:.0f})"


def time_statistics(t: ArrayLike, series: ArrayLike, t0: float,
                    t1: float | None = None) -> TimeStatistics:
    """Mean, std and batch-means standard error of the samples with ``t0 <= t <= t1``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing.
    series : array_like, shape (N,)
        Samples; NaN samples are dropped (and counted in ``n_missing``): the estimate then
        assumes that missing samples are not correlated with the value.
    t0 : float
        Window start [s] (e.g. :attr:`SteadyWindow.t_start`); finite.
    t1 : float, optional
        Window end [s]; default the last sample.

    Returns
    -------
    TimeStatistics
        The N finite samples, in time order, are cut into ``B = floor(sqrt(N))`` consecutive
        batches of ``b = N // B`` samples (the earliest ``N - B b`` dropped: nearest the
        transient); ``sem = max(std(batch means, ddof=1) / sqrt(B), std / sqrt(N))``: batch
        means absorb autocorrelation shorter than a batch, and the floor keeps an
        anti-correlated or unlucky split from claiming ``n_eff > N``. NaN fields when no (or,
        for ``std``, one; for ``sem``, fewer than 4) finite samples are in the window.
    """
    ta, s = _series(t, series)
    a = _scalar(t0, "t0", "window start in s")
    b = float(ta[-1]) if t1 is None else _scalar(t1, "t1", "window end in s")
    if b < a:
        raise HydraulicInputError(f"t1 = {b!r} s must not precede t0 = {a!r} s")
    sel = s[(ta >= a) & (ta <= b)]
    vals = sel[np.isfinite(sel)]
    n = int(vals.size)
    missing = int(sel.size - n)
    nan = math.nan
    if n == 0:
        return TimeStatistics(nan, nan, nan, 0, missing, nan, a, b)
    mean = float(vals.mean())
    if n == 1:
        return TimeStatistics(mean, nan, nan, 1, missing, nan, a, b)
    std = float(vals.std(ddof=1))
    if n < 4:
        return TimeStatistics(mean, std, nan, n, missing, nan, a, b)
    nb = math.isqrt(n)
    size = n // nb
    batches = vals[n - nb * size:].reshape(nb, size).mean(axis=1)
    sem = max(float(batches.std(ddof=1)) / math.sqrt(nb), std / math.sqrt(n))
    n_eff = (std / sem) ** 2 if sem > 0.0 else float(n)
    return TimeStatistics(mean, std, sem, n, missing, n_eff, a, b)


def time_average(t: ArrayLike, series: ArrayLike, t0: float,
                 t1: float | None = None) -> tuple[float, float]:
    """``(mean, std)`` of the finite samples with ``t0 <= t <= t1``; see :func:`time_statistics`
    (which also gives the standard error and the effective sample size)."""
    st = time_statistics(t, series, t0, t1)
    return st.mean, st.std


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
        self.x_section = _scalar(x_section, "x_section", "section position in m")
        self.dx = _scalar(dx, "dx", "particle spacing in m", positive=True)
        self.bed_z = bed_z
        _bed_function(bed_z)  # validate now rather than at the first state
        self.g = _scalar(g, "g", "gravity in m/s^2", positive=True)
        self.section_kw = section_kw
        self._t: list[float] = []
        self._v: dict[str, list[float]] = {k: [] for k in self._FIELDS}

    def add(self, t: float, x: ArrayLike, y: ArrayLike, u: ArrayLike, kind: ArrayLike,
            mass: ArrayLike, rho: ArrayLike | None = None) -> float:
        """Measure one state at time ``t`` [s] (later than the previous one); returns E [m]."""
        tf = _scalar(t, "t", "time in s")
        if self._t and tf <= self._t[-1]:
            raise HydraulicInputError(f"t = {tf!r} s must be later than the previous state "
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
            raise HydraulicInputError(f"quantity must be one of {self._FIELDS}, got {quantity!r}")
        return np.asarray(self._v[quantity], dtype=np.float64)

    def steady(self, window: float, rel_tol: float, quantity: str = "energy",
               **kw: Any) -> SteadyWindow:
        """:func:`steady_window` of one quantity."""
        return steady_window(self.t, self.values(quantity), window, rel_tol, **kw)

    def statistics(self, t0: float, t1: float | None = None) -> dict[str, TimeStatistics]:
        """:func:`time_statistics` of every quantity over ``[t0, t1]``."""
        return {k: time_statistics(self.t, self.values(k), t0, t1) for k in self._FIELDS}


# --- lengths of the time-averaged jump; force of the bed on the water --------------------------


@dataclass(frozen=True)
class MeanLength:
    """A length measured on a time-averaged profile, from the toe to an end point.

    Attributes
    ----------
    x_end : float
        End point [m]; NaN when not found.
    length : float
        ``x_end - x_toe`` [m]; NaN when not found.
    found : bool
        Whether the end point was found.
    reason : str
        Why not ('' when found).
    """

    x_end: float
    length: float
    found: bool
    reason: str


def _not_found(reason: str) -> MeanLength:
    return MeanLength(math.nan, math.nan, False, reason)


def _mean_profile(x: ArrayLike, values: ArrayLike, name: str
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Columns of a window-mean profile that hold a value (NaN: no sample), x increasing."""
    xc = _increasing(x, "x")
    v = np.asarray(values, dtype=np.float64)
    if v.shape != xc.shape:
        raise HydraulicInputError(f"{name} must have the shape of x {xc.shape}, got {v.shape}")
    if np.any(np.isinf(v)):
        raise HydraulicInputError(f"{name} has an infinite entry (NaN marks a column without "
                                  "samples)")
    ok = np.isfinite(v)
    return xc[ok], v[ok]


def local_slope(x: ArrayLike, z: ArrayLike, base: float) -> NDArray[np.float64]:
    """Slope dz/dx of the least-squares line through the points within ``base / 2`` of each x.

    Parameters
    ----------
    x : array_like, shape (m,)
        Abscissae [m], strictly increasing (gaps allowed).
    z : array_like, shape (m,)
        Values [m], finite.
    base : float
        Width of the fitting window [m], centred on each point (one-sided at the ends).

    Returns
    -------
    ndarray, shape (m,)
        Slopes [-]; exact for a straight line; NaN where the window holds fewer than 2 points.
    """
    xa = _increasing(x, "x")
    za = _array(z, "z", xa.size)
    half = 0.5 * _scalar(base, "base", "fitting window in m", positive=True)
    # a hair wider than base/2: points exactly base/2 away on a uniform grid are in
    reach = half * (1.0 + 1e-9)
    xm = xa - xa.mean()  # centred: the window sums below then lose few digits

    def csum(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate(([0.0], np.cumsum(a)))

    s1, sx, sz, sxx, sxz = (csum(a) for a in (np.ones_like(xm), xm, za, xm * xm, xm * za))
    lo = np.searchsorted(xa, xa - reach, side="left")
    hi = np.searchsorted(xa, xa + reach, side="right")
    n = s1[hi] - s1[lo]
    mx = (sx[hi] - sx[lo]) / n
    var = (sxx[hi] - sxx[lo]) - n * mx * mx
    cov = (sxz[hi] - sxz[lo]) - mx * (sz[hi] - sz[lo])
    out = np.full(xa.size, np.nan)
    ok = (n >= 2) & (var > 0.0)
    out[ok] = cov[ok] / var[ok]
    return out


def rise_end(x: ArrayLike, eta: ArrayLike, datum: ArrayLike, x_toe: float, *,
             band: float = LEVEL_BAND) -> MeanLength:
    """End of the rise of the time-averaged surface: the first x past the toe where the mean
    depth ``eta - datum`` reaches ``(1 - band)`` of its largest value downstream of the toe.

    Unlike :func:`levelling_point` it needs no level tail: on a corrugated bed the bed's drag
    goes on past the jump and the mean surface falls gently towards the outlet (slopes of
    -0.02 to -0.03 measured at 5 particles per y1), so it never levels out, while its rise
    still ends. On a smooth bed with a level tail the two agree to within the band's width
    of the tail (the rise end reads the first column within 2 % of the maximum).

    Parameters
    ----------
    x, eta : array_like, shape (m,)
        Column centres [m] (strictly increasing) and the mean surface [m] (NaN skipped).
    datum : float or array_like, shape (m,)
        Level the depth is measured from [m].
    x_toe : float
        Mean toe position [m].
    band : float, optional
        Relative depth band, in (0, 1).

    Returns
    -------
    MeanLength
        ``x_end`` (interpolated between columns), ``length = x_end - x_toe``; NaN with the
        reason when the toe is missing or no column past it is wet.
    """
    xc = _increasing(x, "x")
    dat = np.broadcast_to(np.asarray(datum, dtype=np.float64), xc.shape) \
        if np.ndim(datum) == 0 else np.asarray(datum, dtype=np.float64)
    if dat.shape != xc.shape:
        raise HydraulicInputError(f"datum must be a level in m or an array of the shape of x "
                                  f"{xc.shape}")
    b = _scalar(band, "band", "relative depth band", positive=True)
    if not b < 1.0:
        raise HydraulicInputError(f"band must lie in (0, 1), got {band!r}")
    _mean_profile(xc, eta, "eta")  # shape and no infinities; NaN: a column never wet
    d = np.asarray(eta, dtype=np.float64) - dat
    if not math.isfinite(x_toe):
        return _not_found("no toe")
    past = (xc > x_toe) & np.isfinite(d)
    if not np.any(past):
        return _not_found("no wet column downstream of the toe")
    xs, ds = xc[past], d[past]
    level = (1.0 - b) * float(np.max(ds))
    i = int(np.flatnonzero(ds >= level)[0])
    if i == 0:
        xe = float(xs[0])
    else:
        xe = float(xs[i - 1] + (level - ds[i - 1]) * (xs[i] - xs[i - 1]) / (ds[i] - ds[i - 1]))
    return MeanLength(xe, xe - x_toe, True, "")


def levelling_point(x: ArrayLike, eta: ArrayLike, datum: ArrayLike, x_toe: float, y2: float,
                    *, band: float = LEVEL_BAND, max_slope: float = LEVEL_SLOPE,
                    slope_base: float | None = None) -> MeanLength:
    """End of the jump on the time-averaged surface: where it has levelled out at y2.

    The end is the first x past the toe from which, for every column up to the end of the
    profile (the end of the measuring reach), the mean depth ``d = eta - datum`` stays
    within ``band y2`` of y2 **and** the mean surface slope stays within ``max_slope``: the
    levelness ``g = max(|d - y2| / (band y2), |s| / max_slope)`` is <= 1 from there on.
    ``s`` is the slope of the least-squares line over ``slope_base`` (:func:`local_slope`).
    The point is interpolated linearly in g between the last column with g > 1 and the next
    one. A crest that overshoots y2 by more than the band and comes back is therefore not the
    end (the instantaneous end, :func:`jump_end`, takes the first column reaching 0.95 y2,
    which a roller crest reaches long before the surface levels out).

    Thresholds (module constants): ``LEVEL_BAND = 0.02`` and ``LEVEL_SLOPE = 0.02``, the
    slope fitted over ``LEVEL_BASE_Y2 y2 = y2 / 2``. The mean slope across a jump at F1 = 4
    is (y2 - y1) / L_j = 0.14 (Silvester's L_j): 0.02 is a seventh of it. On a tail that
    approaches y2 exponentially with an e-folding length w, the deficit is 2 % of y2 where
    the slope is 0.02 y2 / w, so the two tests bind equally for w = y2, a sixth of a jump at
    F1 = 4 (L_j ~ 6 y2): the band stops a flat surface at the wrong level (a crest plateau),
    the slope a surface still rising inside the band. Fitting over y2/2 (n = y2 / (2 dx)
    columns) damps the noise of a mean of N samples quantised at +-dx/2 to a slope std of
    1 / (n^1.5 sqrt N): 0.009 at 4 particles per y1 over 13 samples (n = 10), 0.0005 at 10
    per y1 over 200 (n = 26); it delays the end by up to y2/4.

    Parameters
    ----------
    x : array_like, shape (m,)
        Column centres [m], strictly increasing.
    eta : array_like, shape (m,)
        Time-averaged surface elevation [m]; NaN columns (never wet) are skipped.
    datum : float or array_like, shape (m,)
        Level [m] the depth is measured from (that of y2: the crest level on a corrugated
        bed, the bed on a smooth one).
    x_toe : float
        Mean toe position [m].
    y2 : float
        Downstream depth [m] the surface levels out at (e.g. the mean depth at the y2
        section).
    band : float, optional
        Relative depth band, in (0, 1).
    max_slope : float, optional
        Slope bound [-], > 0.
    slope_base : float, optional
        Width [m] of the slope fit; default ``LEVEL_BASE_Y2 * y2``.

    Returns
    -------
    MeanLength
        ``x_end`` the levelling point, ``length = x_end - x_toe`` (Hager's jump length
        measured on the mean surface); NaN with the reason when the surface never levels
        out before the end of the profile, or ``x_toe``/``y2`` are missing.
    """
    xc = _increasing(x, "x")
    dat = np.broadcast_to(np.asarray(datum, dtype=np.float64), xc.shape) \
        if np.ndim(datum) == 0 else np.asarray(datum, dtype=np.float64)
    if dat.shape != xc.shape or not np.all(np.isfinite(dat)):
        raise HydraulicInputError(f"datum must be a finite level in m or an array of the "
                                  f"shape of x {xc.shape}")
    b = _scalar(band, "band", "relative depth band", positive=True)
    if b >= 1.0:
        raise HydraulicInputError(f"band must lie in (0, 1), got {b!r}")
    s_max = _scalar(max_slope, "max_slope", "slope bound", positive=True)
    eta_a = np.asarray(eta, dtype=np.float64)
    if eta_a.shape != xc.shape:
        raise HydraulicInputError(f"eta must have the shape of x {xc.shape}, got {eta_a.shape}")
    xv, dv = _mean_profile(xc, eta_a - dat, "eta")
    if not (math.isfinite(x_toe) and math.isfinite(y2) and y2 > 0.0):
        return _not_found(f"no toe or y2 to measure from (x_toe = {x_toe!r}, y2 = {y2!r})")
    base = LEVEL_BASE_Y2 * y2 if slope_base is None else _scalar(
        slope_base, "slope_base", "slope fitting window in m", positive=True)
    if xv.size < 2:
        return _not_found("fewer than 2 columns of the mean surface hold water")
    slope = local_slope(xv, dv, base)
    with np.errstate(invalid="ignore"):
        g = np.maximum(np.abs(dv - y2) / (b * y2), np.abs(slope) / s_max)
    g = np.where(np.isfinite(g), g, np.inf)  # no slope (an isolated column): not level
    past = np.flatnonzero(xv > x_toe)
    if past.size == 0:
        return _not_found("no column of the mean surface downstream of the toe")
    bad = past[g[past] > 1.0]
    if bad.size == 0:
        return _not_found("the mean surface is level from the toe on: no rise to measure")
    f = int(bad[-1])
    if f == xv.size - 1:
        what = (f"its depth {dv[f]:.4g} m against y2 = {y2:.4g} m (band {b:g} y2)"
                if abs(dv[f] - y2) > b * y2 else
                f"its slope {slope[f]:.3g} (bound {s_max:g})")
        return _not_found(f"the mean surface has not levelled out at the end of the reach "
                          f"(x = {xv[f]:.4g} m): {what}")
    g0, g1 = g[f], g[f + 1]
    frac = (g0 - 1.0) / (g0 - g1) if math.isfinite(g0) else 1.0
    x_end = float(xv[f] + frac * (xv[f + 1] - xv[f]))
    return MeanLength(x_end, x_end - float(x_toe), True, "")


def stagnation_point(x: ArrayLike, u_surface: ArrayLike, x_toe: float) -> MeanLength:
    """End of the roller: the surface stagnation point of the time-averaged flow.

    Hager, Bremen & Kawagoshi (1990) end the roller where the mean surface velocity changes
    sign. Going downstream from the toe, the mean surface-layer velocity (:func:`surface_
    velocity`, averaged over the window) is negative in the roller's reverse flow and
    positive beyond it; the end is the last change from <= 0 to > 0, after which it stays
    positive up to the end of the profile (so that a mean near zero flickering in sign at
    the stagnation point gives one answer), linearly interpolated to u = 0.

    Parameters
    ----------
    x : array_like, shape (m,)
        Column centres [m], strictly increasing.
    u_surface : array_like, shape (m,)
        Window-mean surface velocity [m/s]; NaN columns (no sample) are skipped.
    x_toe : float
        Mean toe position [m].

    Returns
    -------
    MeanLength
        ``x_end`` the stagnation point, ``length = x_end - x_toe`` (the roller length L_r);
        NaN with the reason when there is no reverse flow past the toe, or it reaches the
        end of the profile.
    """
    xv, uv = _mean_profile(x, u_surface, "u_surface")
    if not math.isfinite(x_toe):
        return _not_found(f"no toe to measure from (x_toe = {x_toe!r})")
    past = np.flatnonzero(xv >= x_toe)
    back = past[uv[past] <= 0.0]
    if back.size == 0:
        return _not_found("no reverse surface flow (mean u <= 0) downstream of the toe: no "
                          "roller in the mean flow")
    n = int(back[-1])
    if n == xv.size - 1:
        return _not_found(f"the mean surface flow is still reversed at the end of the reach "
                          f"(x = {xv[n]:.4g} m, u = {uv[n]:.3g} m/s)")
    u0, u1 = uv[n], uv[n + 1]
    x_end = float(xv[n] + (-u0) / (u1 - u0) * (xv[n + 1] - xv[n]))
    return MeanLength(x_end, x_end - float(x_toe), True, "")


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
    xa = _array(x, "x")
    n = xa.size
    ya = _array(y, "y", n)
    ua = _array(u, "u", n)
    fluid = _kind(kind, n)
    edges = _edges(x_edges)
    m = edges.size - 1
    surf = np.asarray(eta, dtype=np.float64)
    if surf.shape != (m,):
        raise HydraulicInputError(f"eta must have one entry per column ({m}), got shape "
                                  f"{surf.shape}")
    w = _scalar(band, "band", "surface layer thickness in m", positive=True)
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
    """F(r) = (dW/dr) / r [1/m^4] of :func:`sph.kernel.grad_factor`, vectorised (0 at r = 0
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
        raise HydraulicInputError(f"kernel must be WENDLAND_C2 ({WENDLAND_C2}) or "
                                  f"CUBIC_SPLINE ({CUBIC_SPLINE}), got {kernel!r}")
    return np.where((r > 0.0) & (q < 2.0), f, 0.0)


def wall_force(fluid: dict[str, ArrayLike], wall: dict[str, ArrayLike], mass: float, h: float,
               *, c0: float = 0.0, alpha: float = 0.0, nu: ArrayLike = 0.0,
               wall_viscosity: float = 0.0, kernel: int = WENDLAND_C2
               ) -> tuple[float, float]:
    """Force [N/m] the wall particles exert on a set of fluid particles, by the solver's terms.

    The pair terms of :func:`sph.physics.interactions` for a fluid particle i and a wall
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
        :data:`sph.kernel.WENDLAND_C2` or :data:`sph.kernel.CUBIC_SPLINE`.

    Returns
    -------
    (float, float)
        ``(F_x, F_y)`` [N/m], the force on the fluid set.
    """
    sets = []
    for name, d in (("fluid", fluid), ("wall", wall)):
        try:
            xa = _array(d["x"], f"{name}['x']")
            n = xa.size
            arrs = [xa] + [_array(d[k], f"{name}[{k!r}]", n) for k in ("y", "u", "v")]
            arrs.append(_per_particle(d["rho"], f"{name}['rho']", "density in kg/m^3", n))
            arrs.append(_array(d["p"], f"{name}['p']", n))
        except (KeyError, TypeError) as exc:
            raise HydraulicInputError(f"{name} must map x, y, u, v, rho, p to arrays") from exc
        sets.append(arrs)
    (xf, yf, uf, vf, rf, pf), (xw, yw, uw, vw, rw, pw) = sets
    m = _scalar(mass, "mass", "particle mass in kg/m", positive=True)
    hh = _scalar(h, "h", "smoothing length in m", positive=True)
    c = _scalar(c0, "c0", "speed of sound in m/s")
    a = _scalar(alpha, "alpha", "artificial viscosity coefficient")
    wv = _scalar(wall_viscosity, "wall_viscosity", "factor on the wall's viscous terms")
    nu_f = np.full(xf.size, _scalar(nu, "nu", "kinematic viscosity in m^2/s")) \
        if np.ndim(nu) == 0 else _array(nu, "nu", xf.size)
    if min(c, a, wv) < 0.0 or np.any(nu_f < 0.0):
        raise HydraulicInputError("c0, alpha, nu and wall_viscosity must be >= 0")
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
