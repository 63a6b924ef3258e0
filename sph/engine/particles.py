"""Particle sets: fluid blocks and boundary walls on a lattice of spacing dx (SI, per unit depth).

Mass and smoothing length always follow from dx (:func:`sph.engine.kernel.particle_mass`,
:func:`sph.engine.kernel.smoothing_length`); never set them by hand (a known trap when refining).

Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007) continue the fluid
lattice into the walls: ``layers`` rows behind each wall face, corners filled, so a fluid
particle next to a wall sees a full kernel support (2h = 2.6 dx needs three layers).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from reference.errors import InputError
from sph.engine.physics import BOUNDARY, FLUID, GAMMA, REPULSIVE


@dataclass
class Particles:
    """Structure-of-arrays particle set.

    Attributes
    ----------
    x, y : ndarray, shape (n,)
        Positions [m].
    u, v : ndarray, shape (n,)
        Velocities [m/s].
    rho : ndarray, shape (n,)
        Densities [kg/m^3].
    kind : ndarray of int8, shape (n,)
        FLUID (0), BOUNDARY (1) or REPULSIVE (2) (:mod:`sph.engine.physics`).
    ids : ndarray of int64, shape (n,)
        Stable particle ids (arrays are reordered by cell during a run).
    nx, ny : ndarray, shape (n,)
        Wall normal of repulsive boundary particles (zero for the others).
    """

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    kind: np.ndarray
    ids: np.ndarray
    nx: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ny: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        if self.nx.shape[0] != self.x.shape[0]:
            self.nx = np.zeros(self.x.shape[0])
            self.ny = np.zeros(self.x.shape[0])

    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.x.shape[0])

    @property
    def n_fluid(self) -> int:
        """Number of fluid particles."""
        return int(np.count_nonzero(self.kind == FLUID))

    def copy(self) -> Particles:
        """Deep copy (a Simulation advances its particles in place)."""
        return self.subset(np.ones(self.n, dtype=bool))

    def subset(self, keep: np.ndarray) -> Particles:
        """Copy of the particles where the boolean mask ``keep`` (shape (n,)) is true; ids are
        kept (they name particles across runs)."""
        keep = np.asarray(keep, dtype=bool)
        if keep.shape != (self.n,):
            raise InputError(f"subset: mask of shape {keep.shape}, expected ({self.n},)")
        return Particles(**{f: getattr(self, f)[keep].copy() for f in
                            ("x", "y", "u", "v", "rho", "kind", "ids", "nx", "ny")})

    @classmethod
    def concat(cls, *parts: Particles) -> Particles:
        """Join particle sets; ids are renumbered 0..n-1."""
        cat = {f: np.concatenate([getattr(p, f) for p in parts]) for f in
               ("x", "y", "u", "v", "rho", "kind", "nx", "ny")}
        return cls(**cat, ids=np.arange(cat["x"].shape[0], dtype=np.int64))


def hydrostatic_density(depth: np.ndarray, rho0: float, c0: float, g: float) -> np.ndarray:
    """Density [kg/m^3] whose Tait pressure equals rho0 g depth (depth [m] below the surface)."""
    b = c0 * c0 * rho0 / GAMMA
    return rho0 * (1.0 + rho0 * g * np.maximum(depth, 0.0) / b) ** (1.0 / GAMMA)


def _check_dx(dx: float) -> float:
    if not (np.isfinite(dx) and dx > 0):
        raise InputError(f"dx must be a positive finite spacing in m, got {dx}")
    return float(dx)


def fluid_block(x0: float, y0: float, width: float, height: float, dx: float, rho0: float,
                c0: float, g: float, surface: float | None = None) -> Particles:
    """Fluid particles filling [x0, x0+width] x [y0, y0+height] on a lattice of spacing dx.

    Particles sit at cell centres (x0 + (i + 1/2) dx, ...). Densities are hydrostatic below
    ``surface`` (default y0 + height) so the block starts in equilibrium under gravity.
    """
    dx = _check_dx(dx)
    nx = int(round(width / dx))
    ny = int(round(height / dx))
    if nx < 1 or ny < 1:
        raise InputError(f"a fluid block of {width} m x {height} m holds no particle "
                         f"at dx = {dx} m")
    xs = x0 + (np.arange(nx) + 0.5) * dx
    ys = y0 + (np.arange(ny) + 0.5) * dx
    xx, yy = np.meshgrid(xs, ys, indexing="xy")
    x, y = xx.ravel(), yy.ravel()
    top = y0 + height if surface is None else surface
    rho = hydrostatic_density(top - y, rho0, c0, g)
    n = x.shape[0]
    return Particles(x, y, np.zeros(n), np.zeros(n), rho, np.full(n, FLUID, np.int8),
                     np.arange(n, dtype=np.int64))


def box_walls(x0: float, x1: float, y0: float, y1: float, dx: float, rho0: float, c0: float,
              g: float, layers: int = 3,
              surface: Callable[[np.ndarray], np.ndarray] | None = None) -> Particles:
    """Dynamic boundary particles of an open-topped box: bottom at y0, walls at x0 and x1.

    The fluid lattice (cell centres from x0, y0) is continued ``layers`` rows into the bottom
    and both side walls, up to y1. ``surface(x)`` gives the initial free-surface level over
    each boundary particle for a hydrostatic initial density (default: rho0).
    """
    dx = _check_dx(dx)
    if layers < 1:
        raise InputError(f"layers must be >= 1, got {layers}")
    nx = int(round((x1 - x0) / dx))
    ny = int(round((y1 - y0) / dx))
    i = np.arange(-layers, nx + layers)
    j = np.arange(-layers, ny)
    ii, jj = np.meshgrid(i, j, indexing="xy")
    keep = ~((ii >= 0) & (ii < nx) & (jj >= 0))
    x = x0 + (ii[keep] + 0.5) * dx
    y = y0 + (jj[keep] + 0.5) * dx
    n = x.shape[0]
    if surface is None:
        rho = np.full(n, rho0)
    else:
        rho = hydrostatic_density(np.asarray(surface(x)) - y, rho0, c0, g)
    return Particles(x, y, np.zeros(n), np.zeros(n), rho, np.full(n, BOUNDARY, np.int8),
                     np.arange(n, dtype=np.int64))


def repulsive_line(x0: float, y0: float, x1: float, y1: float, dx: float, rho0: float,
                   spacing: float = 0.5, normal_side: int = +1) -> Particles:
    """Repulsive-force wall particles (Monaghan & Kos 1999) on the segment (x0, y0) -> (x1, y1).

    Spacing ``spacing * dx`` (:func:`sph.engine.repulsive.wall_line`, whose `normal_side` convention
    applies: +1 puts the normal to the left of the direction of travel). Density rho0 (unused).
    """
    from sph.engine.repulsive import wall_line  # the force kernel's module builds its lines

    x, y, nx, ny = wall_line(x0, y0, x1, y1, spacing * _check_dx(dx), normal_side=normal_side)
    n = x.shape[0]
    return Particles(x, y, np.zeros(n), np.zeros(n), np.full(n, rho0),
                     np.full(n, REPULSIVE, np.int8), np.arange(n, dtype=np.int64), nx, ny)


def repulsive_polyline(points: np.ndarray, dx: float, rho0: float, spacing: float = 0.5,
                       normal_side: int = +1) -> tuple[Particles, float]:
    """Repulsive-force wall particles along a polyline at one arc-length spacing.

    :func:`sph.engine.repulsive.wall_polyline` with the largest spacing ``spacing * dx``; returns
    the particles (density rho0, unused) and the spacing the line got [m], which the scheme's
    ``repulsive_spacing`` must be set to (over dx).
    """
    from sph.engine.repulsive import wall_polyline  # the force kernel's module builds its lines

    x, y, nx, ny, db = wall_polyline(points, spacing * _check_dx(dx), normal_side=normal_side)
    n = x.shape[0]
    return Particles(x, y, np.zeros(n), np.zeros(n), np.full(n, rho0),
                     np.full(n, REPULSIVE, np.int8), np.arange(n, dtype=np.int64), nx,
                     ny), db


def repulsive_box(x0: float, x1: float, y0: float, y1: float, dx: float, rho0: float,
                  spacing: float = 0.5) -> Particles:
    """Repulsive-force wall particles (Monaghan & Kos 1999) of an open-topped box.

    Lines along the bottom y = y0 and the side walls x = x0, x1 up to y1, with spacing
    ``spacing * dx`` and unit normals into the box. Their density stays rho0 (unused).
    """
    return Particles.concat(repulsive_line(x0, y0, x1, y0, dx, rho0, spacing),
                            repulsive_line(x0, y1, x0, y0, dx, rho0, spacing),
                            repulsive_line(x1, y0, x1, y1, dx, rho0, spacing))
