"""Sub-Particle-Scale (SPS) turbulence closure for 2D WCSPH (Dalrymple & Rogers 2006), Numba.

The source paper (Syamsuri & Bhimadi) adds the SPS stress to the momentum equation as the last
term of its eq. 12, ``D v_a/Dt += sum_b m_b (tau_b/rho_b^2 + tau_a/rho_a^2) . grad_a W_ab``,
with the stress tensor modelled by an eddy viscosity after Dalrymple & Rogers (2006, Coastal
Engineering 53, 141-147, eqs. 9-11). Per particle i, in 2D, SI units, with the index
convention ``(grad v)^{ab} = d v^a / d x^b`` (a: velocity component, b: derivative direction):

- velocity gradient (first-order SPH difference form)
  ``(grad v)_i^{ab} = sum_j (m_j/rho_j) (v_j^a - v_i^a) (grad_i W_ij)^b``,
  with ``grad_i W_ij = (r_i - r_j) F(r_ij)`` (:func:`sph.engine.kernel.grad_factor`);
- strain rate ``S^{ab} = ((grad v)^{ab} + (grad v)^{ba}) / 2``,
  ``|S| = sqrt(2 S^{ab} S^{ab})`` (summed over a, b);
- Smagorinsky eddy viscosity ``nu_t = (Cs dx)^2 |S|`` [m^2/s], filter width = particle
  spacing ``dx``, ``Cs = 0.12`` (:data:`CS_SMAGORINSKY`);
- SPS stress over density (Favre-averaged; the isotropic part through Yoshizawa's
  ``k = C_I dx^2 |S|^2`` with Blin's ``C_I = 0.0066``, :data:`CI_BLIN`)::

      tau^{ab}/rho = 2 nu_t S^{ab} - (2/3) nu_t S^{cc} delta^{ab}
                     - (2/3) C_I dx^2 |S|^2 delta^{ab}                [m^2/s^2]

  This is Dalrymple & Rogers (2006) eq. 9 written with the dimensionally consistent factor
  ``nu_t`` on the trace term (their printed ``(2/3) S_kk`` lacks it; the form with ``nu_t`` is
  the one of DualSPHysics, Crespo et al. 2015), i.e. ``2 nu_t`` times the deviatoric strain
  rate minus ``(2/3) k``;
- momentum source (source paper eq. 12), only for FLUID i::

      a_i^a += sum_j m_j ((tau/rho)_i^{ab} / rho_i + (tau/rho)_j^{ab} / rho_j) (grad_i W_ij)^b

  (``tau_i/rho_i^2 = (tau/rho)_i / rho_i``). The pair term is antisymmetric in (i, j), so on
  a fluid-only set ``sum_i m a_i = 0``.

Boundary particles (kind 1, dynamic boundary) carry zero SPS stress and eddy viscosity: their
velocity is zero (they are not moved), so no sub-particle motion is resolved there. They still
enter the sums as neighbours: with their (zero) velocity in a fluid particle's velocity
gradient (the wall shear), and through the fluid particle's own ``tau_i`` in its source.

The pair loops are those of :mod:`sph.engine.physics` (arrays sorted by cell with
:class:`sph.engine.neighbours.NeighbourSearch`, ``prange`` over blocks of ``PAIR_BLOCK`` particles,
nearest periodic image when ``period_x > 0``); each i writes only its own outputs. As there,
each FLUID i first lists its neighbours without branches
(:func:`sph.engine.neighbours.find_neighbours`;
repulsive and parked particles are skipped, as by every pair loop), then gathers their state
into contiguous rows and sums the pair terms over them with no branch, which LLVM vectorises
(the Wendland kernel written out; the cubic spline through
:func:`sph.engine.kernel.grad_factor`). Stresses must be computed for all particles before the
source (:func:`add_sps_acceleration`) gathers them: by :func:`sps_stress`, or, as the
solver does, from the velocity gradient that :func:`sph.engine.physics.interactions` sums over its
own neighbour list (`vgrad`) with :func:`sps_stress_from_gradient`, which saves one of the
two neighbour searches (the SPS dam break about 1.3x faster; docs/sph.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sph.engine.kernel import FASTMATH
from sph.engine.neighbours import (
    PAIR_BLOCK,
    cell_coords,
    find_neighbours,
    list_capacity,
    nearest_image,
    stencil_reach,
)
from sph.engine.physics import (
    FLUID,
    N_ROWS,
    ROW_F,
    SKIP_ALWAYS,
    gather_neighbours,
    pair_grad_factors,
    store_gradient,
)

CS_SMAGORINSKY: float = 0.12  # Smagorinsky constant (Dalrymple & Rogers 2006)
CI_BLIN: float = 0.0066  # isotropic-part constant of Blin et al. (2002)


@njit(cache=True, inline="always", error_model="numpy")
def _gather_stress(nbr: np.ndarray, m: int, xi: float, yi: float, work: np.ndarray,
                   period_x: float, buf: np.ndarray) -> None:
    """Rows of `buf` for i's neighbours ``nbr[:m]``: 0, 1 rx, ry; 2-4 tau_j/rho_j^2 (the
    packed columns 2-4 of `work`)."""
    for t in range(m):
        j = nbr[t]
        buf[0, t] = nearest_image(xi - work[j, 0], period_x)
        buf[1, t] = yi - work[j, 1]
        buf[2, t] = work[j, 2]
        buf[3, t] = work[j, 3]
        buf[4, t] = work[j, 4]


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def stress_from_gradient(gxx: float, gxy: float, gyx: float, gyy: float, lsq: float,
                         ksq: float) -> tuple[float, float, float, float]:
    """tau/rho (xx, xy, yy) [m^2/s^2] and nu_t [m^2/s] from a velocity gradient [1/s]
    (module docstring); ``lsq = (Cs dx)^2``, ``ksq = (2/3) C_I dx^2`` [m^2]."""
    sxy = 0.5 * (gxy + gyx)
    s_mod = math.sqrt(2.0 * (gxx * gxx + gyy * gyy + 2.0 * sxy * sxy))
    nut = lsq * s_mod
    iso = (2.0 / 3.0) * nut * (gxx + gyy) + ksq * s_mod * s_mod
    return 2.0 * nut * gxx - iso, 2.0 * nut * sxy, 2.0 * nut * gyy - iso, nut


@njit(cache=True, parallel=True, error_model="numpy")
def sps_stress_from_gradient(vgrad: np.ndarray, kind: np.ndarray, dx: float, cs: float,
                             ci: float, txx: np.ndarray, txy: np.ndarray, tyy: np.ndarray,
                             nu_t: np.ndarray) -> None:
    """:func:`sps_stress` from velocity gradients already summed (the `vgrad` output of
    :func:`sph.engine.physics.interactions`, shape (n, 4): du/dx, du/dy, dv/dx, dv/dy [1/s]).

    The same result as :func:`sps_stress` up to round-off, without its neighbour search
    (pointwise; outputs and parameters as there).
    """
    lsq = (cs * dx) ** 2
    ksq = (2.0 / 3.0) * ci * dx * dx
    for i in prange(kind.shape[0]):
        if kind[i] != FLUID:
            txx[i] = 0.0
            txy[i] = 0.0
            tyy[i] = 0.0
            nu_t[i] = 0.0
            continue
        txx[i], txy[i], tyy[i], nu_t[i] = stress_from_gradient(
            vgrad[i, 0], vgrad[i, 1], vgrad[i, 2], vgrad[i, 3], lsq, ksq)


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def stress_pair_sums(buf: np.ndarray, m: int, axx: float, axy: float, ayy: float,
                     mass: float) -> tuple[float, float]:
    """The SPS source of i from its gathered neighbours: rows 0, 1 rx, ry, 2-4 tau_j/rho_j^2
    (xx, xy, yy), ``ROW_F`` F of `buf` and i's own tau_i/rho_i^2 components; returns a_x, a_y
    [m/s^2]."""
    a_x = 0.0
    a_y = 0.0
    for t in range(m):
        rx = buf[0, t]
        ry = buf[1, t]
        f = buf[ROW_F, t] * mass
        sxy = axy + buf[3, t]
        a_x += ((axx + buf[2, t]) * rx + sxy * ry) * f
        a_y += (sxy * rx + (ayy + buf[4, t]) * ry) * f
    return a_x, a_y


@njit(cache=True, parallel=True, error_model="numpy")
def sps_stress(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, rho: np.ndarray,
               kind: np.ndarray, mass: float, h: float, kernel: int, dx: float, cs: float,
               ci: float, period_x: float, cell_start: np.ndarray, xmin: float, ymin: float,
               cell: float, ncx: int, ncy: int, txx: np.ndarray, txy: np.ndarray,
               tyy: np.ndarray, nu_t: np.ndarray, work: np.ndarray) -> None:
    """SPS stress over density and eddy viscosity of every particle (arrays sorted by cell).

    Parameters
    ----------
    x, y, u, v, rho : ndarray of float64, shape (n,)
        Positions [m], velocities [m/s], densities [kg/m^3], sorted by cell.
    kind : ndarray of int8, shape (n,)
        FLUID (0) or BOUNDARY (1) (or the other kinds of :mod:`sph.engine.physics`: only FLUID
        particles carry a stress; REPULSIVE and INACTIVE neighbours are skipped).
    mass, h : float
        Particle mass [kg/m] and smoothing length [m].
    kernel : int
        Kernel kind (:mod:`sph.engine.kernel`).
    dx : float
        Particle spacing [m], the filter width of the Smagorinsky model.
    cs, ci : float
        Smagorinsky constant (:data:`CS_SMAGORINSKY`) and the isotropic-part constant
        (:data:`CI_BLIN`) [-].
    period_x : float
        Period [m] of a periodic x direction (0 = none); as in
        :func:`sph.engine.physics.interactions`.
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.engine.neighbours` (any cell side: the stencil reaches
        ceil(2h / cell) cells to each side).
    txx, txy, tyy : ndarray of float64, shape (n,)
        Written: components of ``tau/rho`` [m^2/s^2] (module docstring); 0 for BOUNDARY.
    nu_t : ndarray of float64, shape (n,)
        Written: eddy viscosity ``(cs dx)^2 |S|`` [m^2/s]; 0 for BOUNDARY.
    work : ndarray of float64, shape (>= n, >= 7)
        Scratch: each particle's state packed in one row as in
        :func:`sph.engine.physics.interactions` (whose `work` may be passed).
    """
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    periodic = period_x > 0.0
    cap = list_capacity(cell_start, reach)
    for i in prange(n):  # the layout of sph.engine.physics.interactions' rows (no pressure term)
        work[i, 0] = x[i]
        work[i, 1] = y[i]
        work[i, 2] = u[i]
        work[i, 3] = v[i]
        work[i, 4] = rho[i]
        work[i, 5] = 0.0
        work[i, 6] = mass / rho[i]
    vgrad = np.empty((n, 4))
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        nbr = np.empty(cap, np.int64)  # one per work item: no sharing between threads
        buf = np.empty((N_ROWS, cap))
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            fluid = kind[i] == FLUID
            m = 0
            if fluid:
                xi = x[i]
                yi = y[i]
                cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
                m = find_neighbours(nbr, i, xi, yi, cx, cy, work, kind, SKIP_ALWAYS, radius2,
                                    cell_start, ncx, ncy, period_x, periodic, reach)
                gather_neighbours(nbr, m, xi, yi, u[i], v[i], work, kind, period_x, 0.0, 0.0,
                                  1.0, buf)
            store_gradient(vgrad, i, fluid, buf, m, kernel, h)
    sps_stress_from_gradient(vgrad, kind, dx, cs, ci, txx, txy, tyy, nu_t)


@njit(cache=True, parallel=True, error_model="numpy")
def add_sps_acceleration(x: np.ndarray, y: np.ndarray, rho: np.ndarray, kind: np.ndarray,
                         mass: float, h: float, kernel: int, period_x: float,
                         cell_start: np.ndarray, xmin: float, ymin: float, cell: float,
                         ncx: int, ncy: int, txx: np.ndarray, txy: np.ndarray, tyy: np.ndarray,
                         ax: np.ndarray, ay: np.ndarray, work: np.ndarray) -> None:
    """Add the SPS momentum source to the acceleration of the FLUID particles, in place.

    ``a_i += sum_j m ((tau/rho)_i / rho_i + (tau/rho)_j / rho_j) . grad_i W_ij`` (module
    docstring); BOUNDARY entries of `ax`, `ay` are left unchanged.

    Parameters
    ----------
    x, y, rho : ndarray of float64, shape (n,)
        Positions [m] and densities [kg/m^3], sorted by cell.
    kind : ndarray of int8, shape (n,)
        FLUID (0) or BOUNDARY (1) (REPULSIVE and INACTIVE neighbours are skipped).
    mass, h : float
        Particle mass [kg/m] and smoothing length [m].
    kernel : int
        Kernel kind (:mod:`sph.engine.kernel`).
    period_x : float
        Period [m] of a periodic x direction (0 = none).
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.engine.neighbours` (any cell side: the stencil reaches
        ceil(2h / cell) cells to each side).
    txx, txy, tyy : ndarray of float64, shape (n,)
        ``tau/rho`` [m^2/s^2] of every particle (:func:`sps_stress`; 0 for BOUNDARY).
    ax, ay : ndarray of float64, shape (n,)
        Accelerations [m/s^2]; the source is added for FLUID particles.
    work : ndarray of float64, shape (>= n, >= 5)
        Scratch: each particle's x, y and tau/rho^2 (xx, xy, yy) packed in one row.
    """
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    periodic = period_x > 0.0
    cap = list_capacity(cell_start, reach)
    for i in prange(n):
        inv_rho = 1.0 / rho[i]
        work[i, 0] = x[i]
        work[i, 1] = y[i]
        work[i, 2] = txx[i] * inv_rho  # tau / rho^2 [m^5/(kg s^2)]
        work[i, 3] = txy[i] * inv_rho
        work[i, 4] = tyy[i] * inv_rho
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        nbr = np.empty(cap, np.int64)
        buf = np.empty((N_ROWS, cap))
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            if kind[i] != FLUID:
                continue
            xi = x[i]
            yi = y[i]
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            m = find_neighbours(nbr, i, xi, yi, cx, cy, work, kind, SKIP_ALWAYS, radius2,
                                cell_start, ncx, ncy, period_x, periodic, reach)
            _gather_stress(nbr, m, xi, yi, work, period_x, buf)
            pair_grad_factors(buf, m, kernel, h)
            a_x, a_y = stress_pair_sums(buf, m, work[i, 2], work[i, 3], work[i, 4], mass)
            ax[i] += a_x
            ay[i] += a_y
