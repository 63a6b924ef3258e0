"""MLS density filter (first-order corrected kernel) with a Shepard fallback (Numba).

Weakly compressible SPH densities develop particle-scale noise that the pressure (Tait EOS,
:mod:`sph.engine.physics`) amplifies. The source paper (Syamsuri & Bhimadi, eqs. 13-18), after
Colagrossi & Landrini (2003) and Dilts (1999), re-initialises the density every few steps with
a moving-least-squares (MLS) interpolation of first order. For particle ``a`` (``i`` here),
neighbours ``b`` (``j``), per unit depth, SI units:

- new density (eq. 13)     ``rho_i = sum_j rho_j W^MLS_ij m_j/rho_j = sum_j m_j W^MLS_ij``
- corrected kernel (eqs. 14, 15)
  ``W^MLS_ij = [beta_0 + beta_1x (x_i - x_j) + beta_1z (z_i - z_j)] W_ij``
- coefficients (eq. 16)    ``beta = A^{-1} (1, 0, 0)^T``
- moment matrix (eq. 17)   ``A = sum_j W_ij Atilde_ij m_j/rho_j``
- (eq. 18)                 ``Atilde_ij = p_ij p_ij^T``, ``p_ij = (1, x_i - x_j, z_i - z_j)``

with the paper's vertical ``z`` being this code's ``y``, offsets always ``x_i - x_j`` (the
paper's ``x_a - x_b``), and the sums including ``j = i`` (``W_ii = W(0)``, zero offsets).
All particles within the kernel support take part as neighbours, fluid and boundary alike.

Why it is exact for linear fields: by eqs. 16-17, ``sum_j V_j W^MLS_ij p_ij = A beta =
(1, 0, 0)^T`` (``V_j = m_j/rho_j``), i.e. the corrected kernel reproduces constants and has
zero first moments. Any linear ``f`` has ``f_j = f_i - grad f . (x_i - x_j, y_i - y_j)``, hence
``sum_j V_j f_j W^MLS_ij = f_i``. With ``f = rho`` and ``m_j = rho_j V_j``, eq. 13 returns
``rho_i`` itself wherever the density is linear: on a jittered lattice, and also next to a free
surface, where the support is only partly filled. The Shepard (zeroth-order) filter
``rho_i = sum_j m_j W_ij / sum_j V_j W_ij`` reproduces constants only; for a linear field it
is off by ``-grad rho . sum_j V_j W_ij r_ij / sum_j V_j W_ij``, the normalised first moment,
which is O(h) at a free surface and O(jitter) inside.

Implementation. :func:`mls_filter` (with the fallback) and :func:`shepard_filter` (Shepard
for every fluid particle, for comparison or as a cheaper option) share one neighbour pass,
:func:`_moments`, which accumulates the six distinct entries of the symmetric ``A`` and the
three sums ``M_k = sum_j m_j W_ij p_ij[k]``; since beta depends on ``i`` only, eq. 13 is
``rho_i = beta . M``, and the Shepard value is ``M_0 / A_00``. The offsets are taken in units
of ``h`` (``p_ij = (1, x_ij/h, y_ij/h)``), so that all entries of ``A`` are O(1): this rescales
``beta_1`` by ``h`` and leaves ``W^MLS`` unchanged. The 3x3 system is solved in closed form
(the first column of the adjugate over the determinant), without ``np.linalg``.

Singularity test. ``A`` is a sum of positive multiples of rank-1 matrices ``p p^T``: it is
symmetric positive semi-definite, and singular when the neighbours do not span the plane
(an isolated particle: rank 1; two particles, or any collinear set: rank 2). MLS is used only
where ``det A > DET_TOL * A_00 A_11 A_22``. The ratio ``det A / (A_00 A_11 A_22)`` is the
determinant of the unit-diagonal matrix ``C = D^(-1/2) A D^(-1/2)``, ``D = diag(A)``; it is
invariant under any rescaling of the coordinates or of all masses (units, h, the offset scaling
above), lies in (0, 1] for a regular ``A`` (Hadamard's inequality; 1 when the moments are
uncorrelated, as on a full isotropic support), and bounds the conditioning: the eigenvalues of
``C`` sum to 3, so ``det C <= (9/4) lambda_min`` and ``cond C <= 3 / lambda_min <= 6.75 / det
C``. What a small ``det C`` signals: the first-order part of the fit rests on a few
low-weight particles, or on none (an exactly collinear set gives ``det C`` ~ 1e-16, round-off),
and the round-off of the closed-form solve, ~ ``cond C`` eps, grows without bound. (A flattened
but non-degenerate neighbourhood is harmless in itself: eq. 13 is the value at node i of a
weighted least-squares linear fit, which is invariant under affine maps of the coordinates,
and so is ``det C`` under a stretch along x or y.) ``DET_TOL = 0.01`` caps ``cond C`` at 675,
i.e. the solve's relative round-off at ~1e-13. Measured ratios (square lattice, h = 1.3 dx,
Wendland / cubic): 1.0 inside, 0.73 / 0.70 on a flat free surface, 0.54 / 0.49 at a convex
right-angled corner, 0.73 / 0.70 for a film two rows thick, ~0.3 at worst in a random cloud
of lattice density: all of these use MLS by a wide margin. Fewer than three particles, a
single row of particles, or a line with one stray particle near the support edge (ratio
~1e-4..1e-3) fall back to Shepard. The test is written ``det > DET_TOL * product`` (no
division), so zero diagonals (an isolated particle) and NaN fall back too.

Boundary particles (kind :data:`sph.engine.physics.BOUNDARY`, dynamic boundary) are neighbours of
the fluid particles in the sums, but their own density is copied unchanged: it is the wall's
pressure source, evolved by the continuity equation, and the outer wall layers have a support
that is empty on the far side of the wall. Their ``used_shepard`` flag is 0. Repulsive wall
particles (:mod:`sph.engine.repulsive`) and parked ones are not neighbours: they carry no fluid
mass, so next to a repulsive wall the support is cut and the first-order MLS correction,
which reproduces a linear density from a one-sided support, is what keeps the filtered
density of the wall rows unbiased (Shepard's would read it low there).

The pair loop is that of :mod:`sph.engine.neighbours` / :func:`sph.engine.physics.interactions`:
arrays sorted by cell, ``prange`` over blocks of ``PAIR_BLOCK`` particles, one contiguous j-range
per stencil
row; each i writes only its own outputs, and ``rho_out`` must not alias ``rho`` (all new values
are computed from the old ones).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sph.engine.kernel import kernel_w
from sph.engine.neighbours import PAIR_BLOCK, cell_coords, stencil_range, stencil_reach
from sph.engine.physics import FLUID, SKIP_ALWAYS

DET_TOL: float = 0.01  # det A / (A_00 A_11 A_22) below this: Shepard (module docstring)


@njit(cache=True, inline="always", error_model="numpy")
def _moments(i: int, x: np.ndarray, y: np.ndarray, rho: np.ndarray, mass: np.ndarray,
             h: float, kernel: int, cell_start: np.ndarray, xmin: float, ymin: float,
             cell: float, ncx: int, ncy: int, kind: np.ndarray
             ) -> tuple[float, float, float, float, float, float, float, float, float]:
    """Sums over the neighbours j of particle i (self included), offsets ``s = r_ij / h``.

    Repulsive wall particles and parked ones (``SKIP_ALWAYS`` of :mod:`sph.engine.physics`) are not
    neighbours: they carry no fluid mass (the pair loop skips them likewise).

    Returns ``(a00, a01, a02, a11, a12, a22, m0, m1, m2)``: the six entries of the symmetric
    moment matrix ``A = sum_j V_j W_ij p p^T`` (eq. 17, ``p = (1, s_x, s_y)``, ``V_j = m_j /
    rho_j``; dimensionless, ``V_j W_ij`` being [m^2][1/m^2]) and ``M = sum_j m_j W_ij p``
    [kg/m^3] (so that eq. 13 reads ``rho_i = beta . M``).
    """
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    inv_h = 1.0 / h
    xi = x[i]
    yi = y[i]
    cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
    a00 = 0.0
    a01 = 0.0
    a02 = 0.0
    a11 = 0.0
    a12 = 0.0
    a22 = 0.0
    m0 = 0.0
    m1 = 0.0
    m2 = 0.0
    for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
        j0, j1 = stencil_range(cell_start, ccy, cx, ncx, 0, False, reach)  # a whole row
        for j in range(j0, j1):
            if (SKIP_ALWAYS >> kind[j]) & 1:
                continue
            rx = xi - x[j]
            ry = yi - y[j]
            r2 = rx * rx + ry * ry
            if r2 >= radius2:  # j == i is kept: the sums include the self term
                continue
            w = kernel_w(kernel, math.sqrt(r2), h)
            sx = rx * inv_h
            sy = ry * inv_h
            mw = mass[j] * w
            vw = mw / rho[j]
            a00 += vw
            a01 += vw * sx
            a02 += vw * sy
            a11 += vw * sx * sx
            a12 += vw * sx * sy
            a22 += vw * sy * sy
            m0 += mw
            m1 += mw * sx
            m2 += mw * sy
    return a00, a01, a02, a11, a12, a22, m0, m1, m2


@njit(cache=True, parallel=True, error_model="numpy")
def mls_filter(x: np.ndarray, y: np.ndarray, rho: np.ndarray, mass: np.ndarray, h: float,
               kernel: int, cell_start: np.ndarray, xmin: float, ymin: float, cell: float,
               ncx: int, ncy: int, kind: np.ndarray, rho_out: np.ndarray,
               used_shepard: np.ndarray) -> None:
    """MLS density re-initialisation (eqs. 13-18), Shepard where ``A`` is near singular.

    Parameters
    ----------
    x, y : ndarray of float64, shape (n,)
        Positions [m], sorted by cell (:meth:`sph.engine.neighbours.NeighbourSearch.sort`) with
        `cell_start` from that sort.
    rho : ndarray of float64, shape (n,)
        Densities before filtering [kg/m^3], > 0.
    mass : ndarray of float64, shape (n,)
        Particle masses [kg/m] (per unit depth), sorted like `x`; for the uniform mass of
        :class:`sph.engine.simulation.Scheme` pass ``np.full(n, mass)``.
    h : float
        Smoothing length [m]; the support radius is 2 h.
    kernel : int
        Kernel kind (:data:`sph.engine.kernel.WENDLAND_C2` or
        :data:`sph.engine.kernel.CUBIC_SPLINE`).
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.engine.neighbours` (cell side >= 2 h).
    kind : ndarray of int8, shape (n,)
        FLUID or BOUNDARY; boundary densities are copied unchanged (module docstring).
    rho_out : ndarray of float64, shape (n,)
        Written: filtered densities [kg/m^3] of all particles. Must not alias `rho`.
    used_shepard : ndarray of int8, shape (n,)
        Written: 1 where a fluid particle fell back to the Shepard filter (``det A <= DET_TOL
        A_00 A_11 A_22``), else 0 (MLS, or a boundary particle).
    """
    n = x.shape[0]
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            if kind[i] != FLUID:
                rho_out[i] = rho[i]
                used_shepard[i] = 0
                continue
            a00, a01, a02, a11, a12, a22, m0, m1, m2 = _moments(
                i, x, y, rho, mass, h, kernel, cell_start, xmin, ymin, cell, ncx, ncy, kind)
            # first column of adj(A) (A symmetric): beta = (c0, c1, c2) / det (eq. 16)
            c0 = a11 * a22 - a12 * a12
            c1 = a02 * a12 - a01 * a22
            c2 = a01 * a12 - a11 * a02
            det = a00 * c0 + a01 * c1 + a02 * c2
            if det > DET_TOL * (a00 * a11 * a22):
                rho_out[i] = (c0 * m0 + c1 * m1 + c2 * m2) / det  # eq. 13: beta . M
                used_shepard[i] = 0
            else:
                rho_out[i] = m0 / a00  # Shepard; a00 >= V_i W(0) > 0 (self term)
                used_shepard[i] = 1


@njit(cache=True, parallel=True, error_model="numpy")
def shepard_filter(x: np.ndarray, y: np.ndarray, rho: np.ndarray, mass: np.ndarray, h: float,
                   kernel: int, cell_start: np.ndarray, xmin: float, ymin: float, cell: float,
                   ncx: int, ncy: int, kind: np.ndarray, rho_out: np.ndarray) -> None:
    """Shepard (zeroth-order) density filter ``rho_i = sum_j m_j W_ij / sum_j V_j W_ij``.

    The fallback of :func:`mls_filter`, applied to every fluid particle (boundary densities
    copied unchanged); same arguments and sorting requirements as :func:`mls_filter`.
    Reproduces a uniform density exactly but a linear one only to first order (module
    docstring).
    """
    n = x.shape[0]
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            if kind[i] != FLUID:
                rho_out[i] = rho[i]
                continue
            a00, _, _, _, _, _, m0, _, _ = _moments(
                i, x, y, rho, mass, h, kernel, cell_start, xmin, ymin, cell, ncx, ncy, kind)
            rho_out[i] = m0 / a00
