"""Sub-Particle-Scale (SPS) turbulence closure for 2D WCSPH (Dalrymple & Rogers 2006), Numba.

The source paper (Syamsuri & Bhimadi) adds the SPS stress to the momentum equation as the last
term of its eq. 12, ``D v_a/Dt += sum_b m_b (tau_b/rho_b^2 + tau_a/rho_a^2) . grad_a W_ab``,
with the stress tensor modelled by an eddy viscosity after Dalrymple & Rogers (2006, Coastal
Engineering 53, 141-147, eqs. 9-11). Per particle i, in 2D, SI units, with the index
convention ``(grad v)^{ab} = d v^a / d x^b`` (a: velocity component, b: derivative direction):

- velocity gradient (first-order SPH difference form)
  ``(grad v)_i^{ab} = sum_j (m_j/rho_j) (v_j^a - v_i^a) (grad_i W_ij)^b``,
  with ``grad_i W_ij = (r_i - r_j) F(r_ij)`` (:func:`sph.kernel.grad_factor`);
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

The pair loops are those of :mod:`sph.physics` (arrays sorted by cell with
:class:`sph.neighbours.NeighbourSearch`, ``prange`` over blocks of ``PAIR_BLOCK`` particles,
one contiguous j-range per stencil row, nearest periodic image when ``period_x > 0``); each i
writes only its own outputs. Stresses must be computed (:func:`sps_stress`) for all particles
before the source (:func:`add_sps_acceleration`) gathers them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from sph.kernel import grad_factor
from sph.neighbours import (
    PAIR_BLOCK,
    cell_coords,
    nearest_image,
    stencil_parts,
    stencil_range,
    stencil_reach,
)
from sph.physics import FLUID

CS_SMAGORINSKY: float = 0.12  # Smagorinsky constant (Dalrymple & Rogers 2006)
CI_BLIN: float = 0.0066  # isotropic-part constant of Blin et al. (2002)


@njit(cache=True, parallel=True, error_model="numpy")
def sps_stress(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, rho: np.ndarray,
               kind: np.ndarray, mass: float, h: float, kernel: int, dx: float, cs: float,
               ci: float, period_x: float, cell_start: np.ndarray, xmin: float, ymin: float,
               cell: float, ncx: int, ncy: int, txx: np.ndarray, txy: np.ndarray,
               tyy: np.ndarray, nu_t: np.ndarray) -> None:
    """SPS stress over density and eddy viscosity of every particle (arrays sorted by cell).

    Parameters
    ----------
    x, y, u, v, rho : ndarray of float64, shape (n,)
        Positions [m], velocities [m/s], densities [kg/m^3], sorted by cell.
    kind : ndarray of int8, shape (n,)
        FLUID (0) or BOUNDARY (1).
    mass, h : float
        Particle mass [kg/m] and smoothing length [m].
    kernel : int
        Kernel kind (:mod:`sph.kernel`).
    dx : float
        Particle spacing [m], the filter width of the Smagorinsky model.
    cs, ci : float
        Smagorinsky constant (:data:`CS_SMAGORINSKY`) and the isotropic-part constant
        (:data:`CI_BLIN`) [-].
    period_x : float
        Period [m] of a periodic x direction (0 = none); as in :func:`sph.physics.interactions`.
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.neighbours` (any cell side: the stencil reaches
        ceil(2h / cell) cells to each side).
    txx, txy, tyy : ndarray of float64, shape (n,)
        Written: components of ``tau/rho`` [m^2/s^2] (module docstring); 0 for BOUNDARY.
    nu_t : ndarray of float64, shape (n,)
        Written: eddy viscosity ``(cs dx)^2 |S|`` [m^2/s]; 0 for BOUNDARY.
    """
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    periodic = period_x > 0.0
    lsq = (cs * dx) ** 2
    ksq = (2.0 / 3.0) * ci * dx * dx
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            if kind[i] != FLUID:
                txx[i] = 0.0
                txy[i] = 0.0
                tyy[i] = 0.0
                nu_t[i] = 0.0
                continue
            xi = x[i]
            yi = y[i]
            ui = u[i]
            vi = v[i]
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            gxx = 0.0  # du/dx
            gxy = 0.0  # du/dy
            gyx = 0.0  # dv/dx
            gyy = 0.0  # dv/dy
            for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
                for k in range(stencil_parts(periodic, reach)):
                    j0, j1 = stencil_range(cell_start, ccy, cx, ncx, k, periodic, reach)
                    for j in range(j0, j1):
                        rx = nearest_image(xi - x[j], period_x)
                        ry = yi - y[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= radius2 or j == i:
                            continue
                        f = grad_factor(kernel, math.sqrt(r2), h) * (mass / rho[j])
                        du = u[j] - ui
                        dv = v[j] - vi
                        gxx += du * rx * f
                        gxy += du * ry * f
                        gyx += dv * rx * f
                        gyy += dv * ry * f
            sxy = 0.5 * (gxy + gyx)
            s_mod = math.sqrt(2.0 * (gxx * gxx + gyy * gyy + 2.0 * sxy * sxy))
            nut = lsq * s_mod
            iso = (2.0 / 3.0) * nut * (gxx + gyy) + ksq * s_mod * s_mod
            txx[i] = 2.0 * nut * gxx - iso
            txy[i] = 2.0 * nut * sxy
            tyy[i] = 2.0 * nut * gyy - iso
            nu_t[i] = nut


@njit(cache=True, parallel=True, error_model="numpy")
def add_sps_acceleration(x: np.ndarray, y: np.ndarray, rho: np.ndarray, kind: np.ndarray,
                         mass: float, h: float, kernel: int, period_x: float,
                         cell_start: np.ndarray, xmin: float, ymin: float, cell: float,
                         ncx: int, ncy: int, txx: np.ndarray, txy: np.ndarray, tyy: np.ndarray,
                         ax: np.ndarray, ay: np.ndarray) -> None:
    """Add the SPS momentum source to the acceleration of the FLUID particles, in place.

    ``a_i += sum_j m ((tau/rho)_i / rho_i + (tau/rho)_j / rho_j) . grad_i W_ij`` (module
    docstring); BOUNDARY entries of `ax`, `ay` are left unchanged.

    Parameters
    ----------
    x, y, rho : ndarray of float64, shape (n,)
        Positions [m] and densities [kg/m^3], sorted by cell.
    kind : ndarray of int8, shape (n,)
        FLUID (0) or BOUNDARY (1).
    mass, h : float
        Particle mass [kg/m] and smoothing length [m].
    kernel : int
        Kernel kind (:mod:`sph.kernel`).
    period_x : float
        Period [m] of a periodic x direction (0 = none).
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.neighbours` (any cell side: the stencil reaches
        ceil(2h / cell) cells to each side).
    txx, txy, tyy : ndarray of float64, shape (n,)
        ``tau/rho`` [m^2/s^2] of every particle (:func:`sps_stress`; 0 for BOUNDARY).
    ax, ay : ndarray of float64, shape (n,)
        Accelerations [m/s^2]; the source is added for FLUID particles.
    """
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    periodic = period_x > 0.0
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            if kind[i] != FLUID:
                continue
            xi = x[i]
            yi = y[i]
            inv_rhoi = 1.0 / rho[i]
            axx = txx[i] * inv_rhoi  # tau_i / rho_i^2 [m^5/(kg s^2)]
            axy = txy[i] * inv_rhoi
            ayy = tyy[i] * inv_rhoi
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            a_x = 0.0
            a_y = 0.0
            for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
                for k in range(stencil_parts(periodic, reach)):
                    j0, j1 = stencil_range(cell_start, ccy, cx, ncx, k, periodic, reach)
                    for j in range(j0, j1):
                        rx = nearest_image(xi - x[j], period_x)
                        ry = yi - y[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= radius2 or j == i:
                            continue
                        f = grad_factor(kernel, math.sqrt(r2), h) * mass
                        inv_rhoj = 1.0 / rho[j]
                        sxx = axx + txx[j] * inv_rhoj
                        sxy = axy + txy[j] * inv_rhoj
                        syy = ayy + tyy[j] * inv_rhoj
                        a_x += (sxx * rx + sxy * ry) * f
                        a_y += (sxy * rx + syy * ry) * f
            ax[i] += a_x
            ay[i] += a_y
