"""Wall pressure extrapolated from the fluid (Adami, Hu & Adams 2012) for dynamic boundaries.

Dynamic boundary particles (Crespo et al. 2007) evolve their density by the continuity
equation. Under a fast stream that density drifts: in the jump flume (V1 = 4 m/s over the bed,
5 particles per y1) bed particles reached +2.7 % in 0.3 s, i.e. a wall pressure of 4.5 kPa
under a stream whose bed pressure is 1 kPa, and the stream rode on that cushion, thickening by
a third before the toe. Adami, Hu & Adams (2012, J. Comput. Phys. 231, 7057-7075, eq. 27)
give the wall particle w the pressure of its fluid neighbours f instead, a Shepard average
corrected by the hydrostatic difference between them::

    p_w = (sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf) / sum_f W_wf,  r_wf = r_w - r_f

(the walls here are fixed, a_w = 0; g is the body force, e.g. (0, -9.81) m/s^2, so a wall
below the fluid gets the larger pressure). The wall density follows from the Tait equation of
state, rho_w = rho0 (1 + p_w / B)^(1/7). p_w is floored at 0: a wall does not pull the fluid
onto itself (a negative Shepard average occurs only under a tensile fluid). A wall particle
with no fluid neighbour gets p_w = 0, rho_w = rho0.

"Fluid" means every moving water kind (FLUID, INFLOW, OUTFLOW): the buffers of the open
boundaries are water too.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from sph.engine.kernel import kernel_w
from sph.engine.neighbours import (
    PAIR_BLOCK,
    cell_coords,
    nearest_image,
    stencil_parts,
    stencil_range,
    stencil_reach,
)
from sph.engine.physics import BOUNDARY, GAMMA, is_water


@njit(cache=True, parallel=True, error_model="numpy")
def extrapolate_wall_pressure(x: np.ndarray, y: np.ndarray, rho: np.ndarray, p: np.ndarray,
                              kind: np.ndarray, h: float, kernel: int, gx: float, gy: float,
                              rho0: float, b: float, period_x: float,
                              cell_start: np.ndarray, xmin: float, ymin: float, cell: float,
                              ncx: int, ncy: int, p_wall: np.ndarray,
                              rho_wall: np.ndarray) -> None:
    """Pressure and density of every BOUNDARY particle from its water neighbours.

    Parameters
    ----------
    x, y, rho, p : ndarray of float64, shape (n,)
        Positions [m] (sorted by cell), densities [kg/m^3] and pressures [Pa] of all particles
        (the water values are read).
    kind : ndarray of int8, shape (n,)
        Particle kinds (:mod:`sph.engine.physics`).
    h : float
        Smoothing length [m].
    kernel : int
        Kernel kind (:mod:`sph.engine.kernel`).
    gx, gy : float
        Body force per unit mass [m/s^2].
    rho0, b : float
        Reference density [kg/m^3] and Tait stiffness B [Pa].
    period_x : float
        Period of a periodic x direction [m] (0 = none).
    cell_start, xmin, ymin, cell, ncx, ncy
        The cell list of :mod:`sph.engine.neighbours`.
    p_wall, rho_wall : ndarray of float64, shape (n,)
        Written for BOUNDARY particles: the extrapolated pressure [Pa] (>= 0) and the density
        [kg/m^3] of that pressure; other entries are left unchanged.
    """
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    periodic = period_x > 0.0
    for blk in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(blk * PAIR_BLOCK, min(n, (blk + 1) * PAIR_BLOCK)):
            if kind[i] != BOUNDARY:
                continue
            xi = x[i]
            yi = y[i]
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            sw = 0.0
            spw = 0.0
            sgr = 0.0
            for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
                for k in range(stencil_parts(periodic, reach)):
                    j0, j1 = stencil_range(cell_start, ccy, cx, ncx, k, periodic, reach)
                    for j in range(j0, j1):
                        if not is_water(kind[j]):
                            continue
                        rx = nearest_image(xi - x[j], period_x)  # r_wf = r_w - r_f
                        ry = yi - y[j]
                        r2 = rx * rx + ry * ry
                        if r2 >= radius2:
                            continue
                        w = kernel_w(kernel, np.sqrt(r2), h)
                        sw += w
                        spw += p[j] * w
                        sgr += rho[j] * (gx * rx + gy * ry) * w
            pw = (spw + sgr) / sw if sw > 0.0 else 0.0
            pw = max(pw, 0.0)
            p_wall[i] = pw
            rho_wall[i] = rho0 * (1.0 + pw / b) ** (1.0 / GAMMA)
