"""Viscous closures of the SPH flume: what each closure puts into the scheme, in one place.

A closure is a small frozen object that turns a flume's inflow (its unit discharge q) into the
viscous terms of the WCSPH scheme (:class:`ViscousTerms`: the artificial-viscosity coefficient,
a uniform laminar viscosity, the SPS stress, a per-particle eddy viscosity). The flume, the
scene files and the report name them; the dam break and the reservoir release (which take
"artificial" and "sps" only) get their terms here too:

- ``"artificial"`` (:class:`Artificial`): Monaghan's artificial viscosity alone.
- ``"sps"`` (:class:`LaminarSPS`): water's laminar viscosity with the SPS (Smagorinsky)
  stress of Dalrymple & Rogers (2006), no artificial viscosity (the source paper's SPH2).
- ``"eddy"`` (:class:`UniformEddy`): the artificial viscosity plus one uniform eddy viscosity
  ``c q`` for the whole flow.
- ``"mixing_length"`` (:class:`MixingLength`): the artificial viscosity plus Prandtl's
  mixing-length eddy viscosity per particle,

  .. math:: \\nu_t = \\ell_m^2 |S|, \\qquad \\ell_m = \\min(\\kappa d, \\lambda H),
            \\qquad |S| = \\sqrt{2 S_{ij} S_{ij}},

  d the particle's distance from the bed (on a corrugated bed, from the bed or from the
  plane of its crests, whichever is nearer: below), H the local flow depth (the water volume
  of its column over the column's width) and kappa = 0.41 (von Karman). The outer limit
  lambda is 0.09 in a boundary layer of thickness H (Escudier's value, as used by Launder &
  Spalding 1972, "Mathematical Models of Turbulence"); with it the smooth bed's wall jet did
  not mix out (F1 = 4, 5 particles per y1: beta2 = 1.11, y2 8.8 % below Belanger), so
  lambda = 0.27 (:data:`SMOOTH_BED_LAMBDA`) is taken from the smooth bed at F1 = 4
  (0.18: -3.5 %, 0.27: -2.3 % over the same window; docs/flume.md). It is the closure's one
  fitted coefficient; every other bed and Froude number is a prediction. The eddy viscosity
  follows the shear: large in the roller's shear layer (l_m ~ lambda y2), small in the
  supercritical stream, whose depth y1 caps l_m at lambda y1 and whose uniform velocity has
  little shear. It is lagged by one
  step (the velocity gradient the pair loop summed in the previous force evaluation, carried
  through the sort with its particle), so it costs no extra neighbour pass.

On a corrugated bed the stream skims over the crests: with s/t_c = 2-4, the corrugations of
the source paper are closely spaced grooves ("d-type" roughness, Perry, Schofield & Joubert
1969, J. Fluid Mech. 37:383), whose cavities hold stable vortices, and the outer flow sees
the plane of the crests as its wall. d is therefore measured to the nearer of the bed and the
crest envelope (the highest bed level within half a wavelength, :func:`crest_envelope`):
in the stream above the crests the mixing length grows from the crest plane, inside a trough
from the trough's walls. Measured from the bed alone, the mixing length over a trough is
kappa t_c at the stream's bottom, and the eddy viscosity it gave there (l_m^2 |S| with the
shear smeared over the kernel, 0.01-0.04 m^2/s) braked the supercritical stream until the
jump drowned at the gate (docs/flume.md). On a smooth bed the two distances are the same.
``MixingLength(wall_distance="bed")`` keeps the bed's distance alone: from 0.8 of Belanger's
tailwater it holds the jump at 1.8 and 4 particles across t_c, with a corrugated effect that
changes little between the two, where the envelope's shrinks (docs/flume.md, "With
resolution the corrugated effect shrinks").

The per-particle field lives in :class:`MixingLengthField`, which the simulation asks after
every force evaluation (:meth:`MixingLengthField.update`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, prange
from scipy.spatial import cKDTree

from reference.errors import InputError
from reference.scene import SPH_VISCOSITIES, WALL_DISTANCES

KARMAN = 0.41  # von Karman's constant
ESCUDIER = 0.09  # outer mixing-length limit over the layer thickness (Launder & Spalding 1972)
SMOOTH_BED_LAMBDA = 0.27  # the outer limit the smooth bed at F1 = 4 asks for (module docstring)
CLOSURES = SPH_VISCOSITIES  # the names scene files use: "artificial", "sps", "eddy", ...


class ViscousTerms(NamedTuple):
    """The viscous terms a closure sets in :class:`sph.engine.simulation.Scheme`.

    Attributes
    ----------
    alpha : float
        Artificial-viscosity coefficient.
    nu0 : float
        Uniform laminar (or eddy) viscosity [m^2/s].
    sps : bool
        Add the SPS stress (:mod:`sph.engine.sps`).
    mixing_length : bool
        Add a per-particle mixing-length eddy viscosity (:class:`MixingLengthField`).
    """

    alpha: float
    nu0: float
    sps: bool
    mixing_length: bool


@dataclass(frozen=True)
class Artificial:
    """Monaghan's artificial viscosity alone."""

    alpha: float = 0.01
    name: str = "artificial"

    def terms(self, q: float) -> ViscousTerms:
        """Viscous terms for a flume of unit discharge `q` [m^2/s] (unused here)."""
        return ViscousTerms(self.alpha, 0.0, False, False)


@dataclass(frozen=True)
class LaminarSPS:
    """Water's laminar viscosity `nu` [m^2/s] with the SPS stress, no artificial viscosity."""

    nu: float = 1.0e-6
    name: str = "sps"

    def terms(self, q: float) -> ViscousTerms:
        """Viscous terms (`q` unused)."""
        return ViscousTerms(0.0, self.nu, True, False)


@dataclass(frozen=True)
class UniformEddy:
    """The artificial viscosity plus one eddy viscosity ``coefficient q`` [m^2/s]."""

    alpha: float = 0.01
    coefficient: float = 0.05
    name: str = "eddy"

    def terms(self, q: float) -> ViscousTerms:
        """Viscous terms for unit discharge `q` [m^2/s]: nu0 = coefficient q."""
        return ViscousTerms(self.alpha, self.coefficient * q, False, False)


@dataclass(frozen=True)
class MixingLength:
    """The artificial viscosity plus the mixing-length eddy viscosity (module docstring).

    Attributes
    ----------
    alpha : float
        Artificial-viscosity coefficient.
    nu : float
        Water's laminar viscosity [m^2/s], added to nu_t.
    kappa, lam : float
        Wall and outer constants of the mixing length, l_m = min(kappa d, lam H).
    wall_distance : str
        What d is measured to on a corrugated bed: "crest_envelope" (the nearer of the bed
        and its crest envelope, the module docstring's d-type reading) or "bed" (the bed
        alone, Prandtl's wall distance). The same on a smooth bed.
    """

    alpha: float = 0.01
    nu: float = 1.0e-6
    kappa: float = KARMAN
    lam: float = SMOOTH_BED_LAMBDA
    wall_distance: str = WALL_DISTANCES[0]
    name: str = "mixing_length"

    def __post_init__(self) -> None:
        for key in ("kappa", "lam"):
            val = getattr(self, key)
            if not (isinstance(val, int | float) and math.isfinite(val) and val > 0):
                raise InputError(f"mixing length: {key} = {val!r} must be a positive "
                                 "number")
        if self.wall_distance not in WALL_DISTANCES:
            raise InputError(f"mixing length: wall_distance = {self.wall_distance!r} must be "
                             f"one of {', '.join(WALL_DISTANCES)}")

    def terms(self, q: float) -> ViscousTerms:
        """Viscous terms (`q` unused: the eddy viscosity is per particle)."""
        return ViscousTerms(self.alpha, self.nu, False, True)


Closure = Artificial | LaminarSPS | UniformEddy | MixingLength


def closure_named(name: str, *, alpha: float = 0.01, nu: float = 1.0e-6,
                  eddy_coefficient: float = 0.05,
                  wall_distance: str = WALL_DISTANCES[0]) -> Closure:
    """The closure called `name` (:data:`CLOSURES`) with the given coefficients.

    Raises
    ------
    InputError
        For an unknown name.
    """
    if name == "artificial":
        return Artificial(alpha)
    if name == "sps":
        return LaminarSPS(nu)
    if name == "eddy":
        return UniformEddy(alpha, eddy_coefficient)
    if name == "mixing_length":
        return MixingLength(alpha, nu, wall_distance=wall_distance)
    raise InputError(f"viscosity = {name!r} must be one of {', '.join(CLOSURES)}")


# --- the per-particle field -------------------------------------------------------------------


@njit(cache=True, inline="always", error_model="numpy")
def strain_rate(gxx: float, gxy: float, gyx: float, gyy: float) -> float:
    """|S| = sqrt(2 S_ij S_ij) [1/s] of a 2D velocity gradient (du/dx, du/dy, dv/dx, dv/dy)."""
    return math.sqrt(2.0 * (gxx * gxx + gyy * gyy) + (gxy + gyx) * (gxy + gyx))


@njit(cache=True, inline="always", error_model="numpy")
def bilinear(grid: np.ndarray, x0: float, y0: float, step: float, x: float, y: float) -> float:
    """Bilinear interpolation of `grid` (shape (ny, nx), node (j, i) at (x0 + i step,
    y0 + j step)) at (x, y), clamped to the grid's edges."""
    ny, nx = grid.shape
    fx = min(max((x - x0) / step, 0.0), nx - 1.0)
    fy = min(max((y - y0) / step, 0.0), ny - 1.0)
    i = min(int(fx), nx - 2)
    j = min(int(fy), ny - 2)
    sx = fx - i
    sy = fy - j
    return ((1.0 - sy) * ((1.0 - sx) * grid[j, i] + sx * grid[j, i + 1])
            + sy * ((1.0 - sx) * grid[j + 1, i] + sx * grid[j + 1, i + 1]))


@njit(cache=True, error_model="numpy")
def column_depths(x: np.ndarray, rho: np.ndarray, kind: np.ndarray, mass: float,
                  x0: float, width: float, depth: np.ndarray) -> None:
    """Water depth [m] of each column ``[x0 + k width, x0 + (k + 1) width)`` into `depth`
    (shape (m,)): the volume m/rho of its FLUID, INFLOW and OUTFLOW particles over `width`
    (a serial pass: the sums over columns would race in parallel)."""
    m = depth.shape[0]
    depth[:] = 0.0
    for i in range(x.shape[0]):
        k = kind[i]
        if k == 0 or k == 3 or k == 4:  # FLUID, INFLOW, OUTFLOW (sph.engine.physics)
            c = int(math.floor((x[i] - x0) / width))
            if 0 <= c < m:
                depth[c] += mass / rho[i]
    for c in range(m):
        depth[c] /= width


@njit(cache=True, parallel=True, error_model="numpy")
def mixing_length_viscosity(x: np.ndarray, y: np.ndarray, kind: np.ndarray,
                            vgrad: np.ndarray, depth: np.ndarray, x0: float, width: float,
                            dist: np.ndarray, gx0: float, gy0: float, step: float,
                            kappa: float, lam: float, nu0: float, out: np.ndarray) -> None:
    """Per-particle viscosity nu0 + l_m^2 |S| [m^2/s] into `out` (shape (n,)).

    Parameters
    ----------
    x, y : ndarray, shape (n,)
        Positions [m].
    kind : ndarray of int8, shape (n,)
        Particle kinds; only FLUID particles (kind 0) get an eddy viscosity.
    vgrad : ndarray, shape (n, 4)
        Velocity gradient du/dx, du/dy, dv/dx, dv/dy [1/s].
    depth, x0, width
        Column depths H [m] (:func:`column_depths`) and their columns.
    dist, gx0, gy0, step
        Distance from the bed [m] on a grid (:func:`bilinear`).
    kappa, lam : float
        l_m = min(kappa d, lam H).
    nu0 : float
        Laminar viscosity [m^2/s].
    out : ndarray, shape (n,)
        Written.
    """
    m = depth.shape[0]
    for i in prange(x.shape[0]):
        if kind[i] != 0:
            out[i] = nu0
            continue
        c = min(max(int(math.floor((x[i] - x0) / width)), 0), m - 1)
        d = bilinear(dist, gx0, gy0, step, x[i], y[i])
        lm = min(kappa * d, lam * depth[c])
        s = strain_rate(vgrad[i, 0], vgrad[i, 1], vgrad[i, 2], vgrad[i, 3])
        out[i] = nu0 + lm * lm * s


def distance_grid(bed: np.ndarray, x0: float, x1: float, y0: float, y1: float,
                  step: float) -> np.ndarray:
    """Distance [m] from the polyline `bed` (shape (k, 2)) at the nodes of a grid of spacing
    `step` [m] covering [x0, x1] x [y0, y1], shape (ny, nx).

    The polyline is resampled every step / 8 and the nearest sample is taken (a k-d tree), so
    a node's distance is within step / 16 of the exact one.
    """
    pts = np.asarray(bed, dtype=float)
    seg = np.diff(pts, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    dense = [pts[:1]]
    for a, e, ln in zip(pts[:-1], seg, lengths, strict=True):
        k = max(1, math.ceil(ln / (step / 8.0)))
        s = (np.arange(1, k + 1) / k)[:, None]
        dense.append(a + s * e)
    tree = cKDTree(np.concatenate(dense))
    gx = x0 + step * np.arange(math.ceil((x1 - x0) / step) + 1)
    gy = y0 + step * np.arange(math.ceil((y1 - y0) / step) + 1)
    xx, yy = np.meshgrid(gx, gy, indexing="xy")
    d, _ = tree.query(np.column_stack([xx.ravel(), yy.ravel()]))
    return d.reshape(xx.shape)


def crest_envelope(bed: np.ndarray, wavelength: float) -> np.ndarray:
    """The crest envelope of a corrugated bed polyline: the bed, resampled every wavelength /
    64 (its own vertices kept), with each point raised to the highest bed level within half a
    `wavelength` [m] along x (the polyline itself for 0). Within half a wavelength of the
    polyline's ends the window is cut short (the flume's bed runs past its fluid there).

    Parameters
    ----------
    bed : ndarray, shape (k, 2)
        Bed vertices [m], x increasing.
    wavelength : float
        Corrugation wavelength [m], >= 0.

    Returns
    -------
    ndarray, shape (m, 2)
        The envelope's vertices, m >= k.
    """
    pts = np.asarray(bed, dtype=float)
    if not wavelength > 0.0:
        return pts.copy()
    step = wavelength / 64.0
    x = np.union1d(pts[:, 0], np.arange(pts[0, 0], pts[-1, 0], step))
    z = np.interp(x, pts[:, 0], pts[:, 1])
    lo = np.searchsorted(x, x - 0.5 * wavelength, side="left")
    hi = np.searchsorted(x, x + 0.5 * wavelength, side="right")
    top = np.array([z[a:b].max() for a, b in zip(lo, hi, strict=True)])
    return np.column_stack([x, top])


class MixingLengthField:
    """The per-particle mixing-length viscosity of a flume (:class:`MixingLength`).

    Parameters
    ----------
    closure : MixingLength
        The closure's constants.
    bed : ndarray, shape (k, 2)
        Bed polyline [m] (the face the fluid sees).
    wavelength : float
        Corrugation wavelength [m] (0 for a bed without corrugations): d is measured to the
        nearer of the bed and its crest envelope (:func:`crest_envelope`), unless the
        closure's ``wall_distance`` is "bed".
    x0, x1 : float
        Extent along the channel [m] (columns of `width` and the distance grid).
    y_top : float
        Highest level the fluid reaches [m]; the distance grid stops where kappa d exceeds
        lam times this depth (l_m no longer depends on d there).
    width : float
        Column width [m] for the depth H (the particle spacing).
    """

    def __init__(self, closure: MixingLength, bed: np.ndarray, x0: float, x1: float,
                 y_top: float, width: float, wavelength: float = 0.0) -> None:
        self.closure = closure
        pts = np.asarray(bed, dtype=float)
        zmin, zmax = float(pts[:, 1].min()), float(pts[:, 1].max())
        reach = closure.lam * (y_top - zmin) / closure.kappa + width
        self.step = 0.5 * width
        self.gx0, self.gy0 = float(x0), zmin
        self.dist = distance_grid(pts, x0, x1, zmin, zmax + reach, self.step)
        if wavelength > 0.0 and closure.wall_distance == "crest_envelope":
            env = distance_grid(crest_envelope(pts, wavelength), x0, x1, zmin, zmax + reach,
                                self.step)
            np.minimum(self.dist, env, out=self.dist)
        self.x0 = float(x0)
        self.width = float(width)
        self.depth = np.zeros(max(1, math.ceil((x1 - x0) / width)))

    def update(self, x: np.ndarray, y: np.ndarray, rho: np.ndarray, kind: np.ndarray,
               vgrad: np.ndarray, mass: float, out: np.ndarray) -> None:
        """Write every particle's viscosity [m^2/s] into `out` (shape (n,)) from the state and
        the velocity gradient `vgrad` (shape (n, 4)) of the same (sorted) order."""
        c = self.closure
        column_depths(x, rho, kind, mass, self.x0, self.width, self.depth)
        mixing_length_viscosity(x, y, kind, vgrad, self.depth, self.x0, self.width, self.dist,
                                self.gx0, self.gy0, self.step, c.kappa, c.lam, c.nu, out)
