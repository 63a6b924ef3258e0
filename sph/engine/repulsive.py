"""Repulsive-force boundary particles (Monaghan & Kos 1999) for 2D WCSPH (Numba).

The source paper (Syamsuri & Bhimadi, eq. 20) models the gate and the bed by lines of
boundary particles that push fluid particles away with the force per unit mass

    f_ak = n_k R(y) P(x)                                                   (eq. 20)

where n_k is the unit normal of boundary particle k (pointing from the wall into the fluid),
y = (r_a - r_k) . n_k is the normal and x = |(r_a - r_k) . t_k| the tangential distance
(t_k = n_k rotated by -90 deg). The forms used here are those of Monaghan & Kos (1999),
"Solitary waves on a Cretan beach", J. Waterway, Port, Coastal, Ocean Eng. 125(3), 145-154,
as restated in Monaghan (2005), "Smoothed particle hydrodynamics", Rep. Prog. Phys. 68,
1703-1759, sec. 5.13 (the primary texts were not at hand to re-check them; R and A are as
commonly quoted, P is corrected, see below):

- R(y) = A q^(-1/2) (1 - q),  q = y / (2h),  for 0 < q < 1 (else 0)           [m/s^2]
- A = 0.01 c0^2 / h                                                              [m/s^2]
- P(x) = (1 + cos(pi x / db)) / 2  for x < db (else 0)                           [-]

with h the smoothing length [m], c0 the speed of sound [m/s] and db the boundary particle
spacing [m]. For equally spaced particles on a straight wall, sum_k P(x - k db) = 1 exactly:
a fluid particle at tangential offset s in [0, db) from one particle has only it and the
next one (offset db - s) in the support, and cos(pi s/db) + cos(pi (db - s)/db) = 0. So a
fluid particle moving parallel to the wall at fixed y feels the constant force n R(y), the
design goal stated with eq. 20: the wall is smooth, not corrugated on the scale of db as with
central forces. The form (1 + cos(2 pi x/db))/2 on x < db, as sometimes quoted, does *not*
have this property (the two shares sum to 1 + cos(2 pi s/db), a 100 % ripple); its 2 pi
fits a particle spacing of db/2, so with db the spacing the pi form on |x| < db is used: the
raised cosine whose copies shifted by db sum to one.

Choices made here (not fixed by the papers):

- Support: a pair counts only when |r_a - r_k| < 2h as well (the cell stencil finds no more),
  so R P is cut where x^2 + y^2 >= 4h^2. The partition of unity above is therefore exact for
  y^2 + db^2 < 4h^2, i.e. everywhere near the wall when db is the usual dx/2 .. dx and
  h >= 1.2 dx; farther out R(y) <= A (1 - q) / sqrt(q) is already small.
- Near the wall q^(-1/2) diverges (integrably). q is floored at ``Q_MIN = 1e-4`` (y = 2e-4 h),
  which bounds R by A (1 - Q_MIN) / sqrt(Q_MIN) < 100 A = c0^2 / h: finite for y -> 0+. The
  floor lowers the wall potential int_0^2h R dy = (8/3) A h by 0.02 A h (0.75 %) only.
- A particle at or behind the wall line (y <= 0) gets no force from that boundary particle:
  it is not pulled further out, nor shot back by an arbitrary impulse. Such a particle has
  left the fluid domain; the solver's health check reports it.

Only FLUID particles are pushed, only by REPULSIVE particles; the force is added to their
accelerations in place. The pair loop is the one of :mod:`sph.engine.physics` (particles sorted by
cell, ``prange`` over blocks of ``PAIR_BLOCK``, one contiguous j-range per stencil row,
nearest periodic image in x when ``period_x > 0``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from reference.errors import InputError
from sph.engine.neighbours import (
    PAIR_BLOCK,
    cell_coords,
    nearest_image,
    stencil_parts,
    stencil_range,
    stencil_reach,
)
from sph.engine.physics import FLUID

REPULSIVE: int = 2  # particle kind of the repulsive wall particles (= sph.engine.physics.REPULSIVE)
A_COEF = 0.01  # A = A_COEF c0^2 / h (Monaghan & Kos 1999; Monaghan 2005 sec. 5.13)
Q_MIN = 1.0e-4  # floor of q = y/(2h) in q^(-1/2): R <= A / sqrt(Q_MIN) = 100 A


@njit(cache=True, inline="always", error_model="numpy")
def wall_r(yn: float, h: float, a: float) -> float:
    """R(y) = A q^(-1/2) (1 - q), q = y/(2h), for 0 < q < 1 [m/s^2]; 0 for y <= 0 or q >= 1.

    q is floored at ``Q_MIN`` inside q^(-1/2) (module docstring), so the result is finite.
    """
    q = yn / (2.0 * h)
    if not (q > 0.0 and q < 1.0):  # also 0 for NaN
        return 0.0
    return a * (1.0 - q) / math.sqrt(max(q, Q_MIN))


@njit(cache=True, inline="always", error_model="numpy")
def wall_p(xt: float, db: float) -> float:
    """P(x) = (1 + cos(pi x/db))/2 for |x| < db, else 0 [-] (sums to 1 over a row at db)."""
    xa = abs(xt)
    if not xa < db:
        return 0.0
    return 0.5 * (1.0 + math.cos(math.pi * xa / db))


@njit(cache=True, parallel=True, error_model="numpy")
def repulsive_forces(x: np.ndarray, y: np.ndarray, kind: np.ndarray, bnx: np.ndarray,
                     bny: np.ndarray, db: float, h: float, c0: float, period_x: float,
                     cell_start: np.ndarray, xmin: float, ymin: float, cell: float, ncx: int,
                     ncy: int, ax: np.ndarray, ay: np.ndarray) -> None:
    """Add the repulsive wall force per unit mass to the fluid accelerations (in place).

    Parameters
    ----------
    x, y : ndarray of float64, shape (n,)
        Positions [m], *sorted by cell* with `cell_start` (:meth:`NeighbourSearch.sort`,
        which must permute `kind`, `bnx`, `bny` with the same call).
    kind : ndarray of int8, shape (n,)
        Particle kind: FLUID particles are pushed, REPULSIVE particles push, others neither.
    bnx, bny : ndarray of float64, shape (n,)
        Unit wall normal [-] of the REPULSIVE particles, pointing into the fluid (any value
        for other kinds; not read).
    db : float
        Boundary particle spacing [m], > 0: the half-width of P, which must equal the
        actual spacing of the wall particles for the force to be smooth along the wall.
    h, c0 : float
        Smoothing length [m] and speed of sound [m/s]; A = 0.01 c0^2 / h.
    period_x : float
        Period [m] of a periodic x direction (0 = none); the grid must then tile
        [xmin, xmin + period_x) exactly with ncx >= 3 cells (as in :mod:`sph.engine.physics`).
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.engine.neighbours` (any cell side: the stencil reaches
        ceil(2h / cell) cells to each side).
    ax, ay : ndarray of float64, shape (n,)
        Accelerations [m/s^2]; sum_k n_k R(y) P(x) over REPULSIVE k with |r_a - r_k| < 2h is
        added for every FLUID particle a; other entries are left unchanged.
    """
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    a_coef = A_COEF * c0 * c0 / h
    periodic = period_x > 0.0
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            if kind[i] != FLUID:
                continue
            xi = x[i]
            yi = y[i]
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            f_x = 0.0
            f_y = 0.0
            for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
                for k in range(stencil_parts(periodic, reach)):
                    j0, j1 = stencil_range(cell_start, ccy, cx, ncx, k, periodic, reach)
                    for j in range(j0, j1):
                        if kind[j] != REPULSIVE:
                            continue
                        rx = nearest_image(xi - x[j], period_x)
                        ry = yi - y[j]
                        if rx * rx + ry * ry >= radius2:
                            continue
                        nxj = bnx[j]
                        nyj = bny[j]
                        yn = rx * nxj + ry * nyj  # normal distance, > 0 in front of the wall
                        xt = ry * nxj - rx * nyj  # tangential offset (sign irrelevant)
                        fr = wall_r(yn, h, a_coef) * wall_p(xt, db)
                        f_x += fr * nxj
                        f_y += fr * nyj
            ax[i] += f_x
            ay[i] += f_y


def wall_line(x0: float, y0: float, x1: float, y1: float, db: float,
              normal_side: int = +1) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Repulsive particles on the segment (x0, y0) -> (x1, y1), both ends included.

    Parameters
    ----------
    x0, y0, x1, y1 : float
        End points [m]; distinct.
    db : float
        Largest spacing [m], > 0. The segment of length L is cut into
        ``m = max(1, ceil(L/db - 1e-9))`` equal pieces, so the spacing is L/m <= db (to a
        relative 1e-9, so that an exact multiple of db is not given an extra particle by
        round-off). Pass L/m as `db` to :func:`repulsive_forces` (or choose L a multiple
        of db), as P sums to one only for the true spacing.
    normal_side : {+1, -1}
        The normal is the segment direction rotated by +90 deg (to its left) times
        `normal_side`. A bottom drawn left to right with +1 has the normal (0, 1).

    Returns
    -------
    x, y, nx, ny : ndarray of float64, shape (m + 1,)
        Positions [m] from (x0, y0) to (x1, y1) (end points exact) and the unit normal [-]
        (the same for every particle).

    Raises
    ------
    InputError
        On non-finite input, db <= 0, coincident end points or normal_side not +-1.
    """
    for name, v in (("x0", x0), ("y0", y0), ("x1", x1), ("y1", y1), ("db", db)):
        if not isinstance(v, int | float | np.floating | np.integer) or not math.isfinite(v):
            raise InputError(f"wall_line: {name} = {v!r} must be a finite number [m]")
    if db <= 0.0:
        raise InputError(f"wall_line: db = {db!r} m must be > 0")
    if isinstance(normal_side, bool) or normal_side not in (1, -1):
        raise InputError(f"wall_line: normal_side = {normal_side!r} must be +1 or -1")
    dx = float(x1) - float(x0)
    dy = float(y1) - float(y0)
    length = math.hypot(dx, dy)
    if length == 0.0:
        raise InputError(
            f"wall_line: the end points ({x0!r}, {y0!r}) and ({x1!r}, {y1!r}) coincide"
        )
    m = max(1, math.ceil(length / db - 1.0e-9))
    s = np.arange(m + 1, dtype=np.float64) / m
    xs = x0 + s * dx
    ys = y0 + s * dy
    xs[-1] = x1
    ys[-1] = y1
    tx, ty = dx / length, dy / length
    nx = np.full(m + 1, -ty * normal_side)
    ny = np.full(m + 1, tx * normal_side)
    return xs, ys, nx, ny


def offset_polyline(points: np.ndarray, distance: float, normal_side: int = +1) -> np.ndarray:
    """The polyline moved by `distance` [m] against its normal (behind the wall face).

    Each segment is moved along minus its normal (the normal as in :func:`wall_line`: the
    direction of travel rotated by +90 deg, times `normal_side`); the moved segments of two
    neighbours meet at the mitre point ``v - distance (n_a + n_b) / (1 + n_a . n_b)``, so the
    moved line keeps the vertices' angles and every segment stays `distance` from its face.

    Parameters
    ----------
    points : ndarray, shape (m, 2)
        Vertices [m], m >= 2, no two consecutive ones equal, no reversal (turning angle
        below 180 deg).
    distance : float
        Offset [m], >= 0.
    normal_side : {+1, -1}
        Side of the fluid, as in :func:`wall_line`.

    Returns
    -------
    ndarray, shape (m, 2)
        The moved vertices [m].
    """
    pts = np.asarray(points, dtype=np.float64)
    seg = np.diff(pts, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    if pts.ndim != 2 or pts.shape[0] < 2 or pts.shape[1] != 2 or np.any(length == 0.0):
        raise InputError("offset_polyline: points must be (m >= 2, 2) with distinct "
                         "consecutive vertices")
    n = normal_side * np.stack([-seg[:, 1], seg[:, 0]], axis=1) / length[:, None]
    shift = np.empty_like(pts)
    shift[0], shift[-1] = n[0], n[-1]
    dot = np.sum(n[:-1] * n[1:], axis=1)
    if np.any(dot <= -1.0 + 1e-9):
        raise InputError("offset_polyline: the polyline turns back on itself")
    shift[1:-1] = (n[:-1] + n[1:]) / (1.0 + dot)[:, None]
    return pts - distance * shift


def wall_polyline(points: np.ndarray, db: float, normal_side: int = +1
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float]:
    """Repulsive particles at one spacing along a polyline (corners included), with normals.

    :func:`repulsive_forces` takes one spacing for every wall particle, and its P(x) sums to
    one along a wall only at that spacing; so the whole line is sampled by arc length at
    ``L / m`` (``m = ceil(L / db)``, L the polyline's length), both ends included, rather
    than each segment at its own spacing. A particle's normal is the mean of the segments'
    normals over the arc ``[s - L/(2m), s + L/(2m)]`` it stands for (weighted by length):
    the segment's normal away from the vertices, a blend within half a spacing of one.

    Parameters
    ----------
    points : ndarray, shape (m, 2)
        Vertices [m], consecutive ones distinct.
    db : float
        Largest spacing [m], > 0.
    normal_side : {+1, -1}
        Side of the fluid, as in :func:`wall_line`.

    Returns
    -------
    x, y, nx, ny : ndarray of float64, shape (k,)
        Positions [m] and unit normals [-] into the fluid.
    spacing : float
        The arc-length spacing L/m [m] to pass to :func:`repulsive_forces`.
    """
    pts = np.asarray(points, dtype=np.float64)
    if not (math.isfinite(db) and db > 0.0):
        raise InputError(f"wall_polyline: db = {db!r} m must be > 0")
    seg = np.diff(pts, axis=0)
    length = np.hypot(seg[:, 0], seg[:, 1])
    if pts.ndim != 2 or pts.shape[0] < 2 or np.any(length == 0.0) \
            or not np.all(np.isfinite(pts)):
        raise InputError("wall_polyline: points must be finite, (m >= 2, 2), with "
                         "distinct consecutive vertices")
    cum = np.concatenate([[0.0], np.cumsum(length)])
    total = float(cum[-1])
    m = max(1, math.ceil(total / db - 1.0e-9))
    spacing = total / m
    s = np.arange(m + 1) * spacing
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, length.size - 1)
    t = (s - cum[k]) / length[k]
    x = pts[k, 0] + t * seg[k, 0]
    y = pts[k, 1] + t * seg[k, 1]
    x[-1], y[-1] = pts[-1]
    n = normal_side * np.stack([-seg[:, 1], seg[:, 0]], axis=1) / length[:, None]
    lo = np.clip(s - 0.5 * spacing, 0.0, total)
    hi = np.clip(s + 0.5 * spacing, 0.0, total)
    # the normal integrated along the arc is piecewise linear between the vertices
    big_n = np.concatenate([[[0.0, 0.0]], np.cumsum(n * length[:, None], axis=0)])
    nx = np.interp(hi, cum, big_n[:, 0]) - np.interp(lo, cum, big_n[:, 0])
    ny = np.interp(hi, cum, big_n[:, 1]) - np.interp(lo, cum, big_n[:, 1])
    norm = np.hypot(nx, ny)
    return x, y, nx / norm, ny / norm, spacing
