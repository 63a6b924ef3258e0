"""WCSPH physics: Tait equation of state and the particle interactions (Numba).

Formulation of the source paper (Syamsuri & Bhimadi, eqs. 5-10), per unit depth, SI units:

- continuity   d rho_i/dt = sum_j m_j v_ij . grad_i W_ij                       (eq. 6)
- momentum     d v_i/dt   = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij + g
                                                                                 (eqs. 5, 7)
- artificial viscosity (Monaghan 1992): Pi_ij = -alpha cbar_ij mu_ij / rhobar_ij when
  v_ij . r_ij < 0, mu_ij = h v_ij . r_ij / (r_ij^2 + eta^2), eta^2 = 0.01 h^2
- Tait EOS     p = B ((rho/rho0)^gamma - 1), B = c0^2 rho0 / gamma, gamma = 7     (eq. 10)
- XSPH         dx_i/dt = v_i - eps sum_j (m_j / rhobar_ij) v_ij W_ij, eps = 0.5    (eq. 9)
- optional laminar viscosity (Lo & Shao 2002, the form of DualSPHysics):
  d v_i/dt += sum_j m_j 4 nu_ij r_ij . grad_i W_ij / ((rho_i + rho_j)(r_ij^2 + eta^2)) v_ij,
  nu_ij = nu0, or the mean (nu_i + nu_j) / 2 of per-particle viscosities (an eddy viscosity
  that varies in space, :mod:`sph.engine.closures`); across a fluid-wall pair nu_ij = nu_i
- optional density diffusion (Molteni & Colagrossi 2009), delta-SPH:
  d rho_i/dt += delta h c0 sum_j 2 (rho_j - rho_i) r_ji . grad_i W_ij / (r_ij^2 + eta^2) m_j/rho_j
  (r_ji = r_j - r_i: diffusive, a denser neighbour raises rho_i), or the form of Fourtakas
  et al. (2019) with the hydrostatic part of rho_j - rho_i taken off (first order in p/B);
  fluid-wall pairs optionally left out (``wall_delta``)

The pair loop follows :mod:`sph.engine.neighbours`: particles sorted by cell, each particle i
gathers over the cell stencil (one contiguous range of j per stencil row) and writes
only its own outputs, so ``prange`` over blocks of i has no write races. Boundary particles
(kind 1, dynamic boundary of Crespo et al. 2007) take part in the sums of their fluid
neighbours and evolve their density from those, but are not moved; pairs of two boundary
particles are skipped (v_ij = 0 between them, so only density diffusion between wall particles
would act; DualSPHysics does the same). Repulsive wall particles (kind 2,
:mod:`sph.engine.repulsive`)
are skipped here; their force is added separately.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from sph.engine.kernel import _ALPHA_WENDLAND, FASTMATH, WENDLAND_C2, grad_factor, kernel_w
from sph.engine.neighbours import (
    PAIR_BLOCK,
    CellList,
    cell_coords,
    find_neighbours,
    list_capacity,
    nearest_image,
    stencil_reach,
)

FLUID = 0
BOUNDARY = 1
REPULSIVE = 2  # wall particles of sph.engine.repulsive: they only push, take no part in the sums
INFLOW = 3  # open-boundary buffer particles: neighbours like fluid, velocity imposed (not moved
OUTFLOW = 4  # by their acceleration, which is written as zero, like a boundary particle's)
INACTIVE = 5  # parked particles of the recycling pool: skipped entirely
GAMMA = 7.0
N_ROWS = 12  # rows of the gathered-neighbour buffer (gather_neighbours)
ROW_F = 10  # its row of kernel-gradient factors (pair_grad_factors)
ROW_NU = 11  # its row of pair viscosities nu_ij (gather_neighbours)


@njit(cache=True, inline="always", error_model="numpy")
def is_water(kind: int) -> bool:
    """FLUID, INFLOW or OUTFLOW: the kinds that are water and move (buffers included)."""
    return kind == FLUID or kind == INFLOW or kind == OUTFLOW
SKIP_ALWAYS = (1 << REPULSIVE) | (1 << INACTIVE)  # bit k set: the pair loop skips kind k
SKIP_BOUNDARY = 1 << BOUNDARY


@njit(cache=True, inline="always", error_model="numpy")
def tait_pressure(rho: float, rho0: float, b: float) -> float:
    """Tait pressure B((rho/rho0)^7 - 1) [Pa] (the power by repeated squaring, not pow)."""
    r = rho / rho0
    r2 = r * r
    r4 = r2 * r2
    return b * (r4 * r2 * r - 1.0)


@njit(cache=True, error_model="numpy")
def equation_of_state(rho: np.ndarray, p: np.ndarray, rho0: float, b: float) -> None:
    """Pressure of every particle from its density, into ``p`` (shape (n,))."""
    for i in range(rho.shape[0]):
        p[i] = tait_pressure(rho[i], rho0, b)


@njit(cache=True, error_model="numpy")
def pressure_terms(rho: np.ndarray, p: np.ndarray, mass: float, pr2: np.ndarray,
                   vol: np.ndarray) -> None:
    """Per-particle p/rho^2 [Pa m^6/kg^2] and volume m/rho [m^2] (saves divisions per pair)."""
    for i in range(rho.shape[0]):
        pr2[i] = p[i] / (rho[i] * rho[i])
        vol[i] = mass / rho[i]


@njit(cache=True, inline="always", error_model="numpy")
def gather_neighbours(nbr: np.ndarray, m: int, xi: float, yi: float, ui: float, vi: float,
                      work: np.ndarray, kind: np.ndarray, period_x: float, dc_i: float,
                      dc_wall: float, wall_visc: float, buf: np.ndarray, nu_i: float = 0.0
                      ) -> None:
    """The state of i's m neighbours ``nbr[:m]`` relative to i, one contiguous row per
    quantity of ``buf`` (shape (``N_ROWS``, >= m)): rx, ry, vx, vy (v_i - v_j), rho_j,
    p_j/rho_j^2, m_j/rho_j, the pair's density-diffusion coefficient and its wall-viscosity
    factor (row 9 is the pair sums' scratch, row ``ROW_F`` the kernel-gradient factors of
    :func:`pair_grad_factors`), and in row ``ROW_NU`` the pair viscosity [m^2/s] with the
    wall factor applied: ``(nu_i + nu_j) / 2`` from `nu_i` and column 7 of `work`, or
    ``wall_visc nu_i`` across a wall (a wall particle carries no viscosity of its own).

    The indirect loads and the kind-dependent choices happen here, once per pair, so that the
    pair terms (:func:`wendland_pair_sums`) run over plain arrays with no branch, which LLVM
    vectorises (docs/sph.md: the pair loop 1.3x faster).
    """
    for t in range(m):
        j = nbr[t]
        buf[0, t] = nearest_image(xi - work[j, 0], period_x)
        buf[1, t] = yi - work[j, 1]
        buf[2, t] = ui - work[j, 2]
        buf[3, t] = vi - work[j, 3]
        buf[4, t] = work[j, 4]
        buf[5, t] = work[j, 5]
        buf[6, t] = work[j, 6]
        wall = kind[j] == BOUNDARY
        buf[7, t] = dc_wall if wall else dc_i
        buf[8, t] = wall_visc if wall else 1.0
        buf[ROW_NU, t] = wall_visc * nu_i if wall else 0.5 * (nu_i + work[j, 7])


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def wendland_pair_sums(buf: np.ndarray, m: int, fluid: bool, rhoi: float, pri: float,
                       mass: float, h: float, c0: float, alpha: float, eps_xsph: float,
                       eta2: float, hydro_x: float, hydro_y: float
                       ) -> tuple[float, float, float, float, float, float, float, float]:
    """The pair sums of :func:`interactions` over the gathered neighbours (Wendland C2).

    The same terms as the general loop, with the kernel written out: inside the support
    (every listed neighbour, r < 2h) grad_i W = r_ij F, F = -5 alpha_D t^3 / h^4 and
    W = alpha_D t^4 (2q + 1) / h^2, t = 1 - q/2 (:mod:`sph.engine.kernel`). At r = 0 (two particles
    at one point) F is its finite limit instead of 0, but every term it enters is multiplied
    by r_ij or |r_ij|^2 = 0 there, so the sums are the same. The laminar term takes each
    pair's viscosity from row ``ROW_NU`` (:func:`gather_neighbours`).

    Returns
    -------
    tuple of float
        d rho/dt, ax, ay (pressure), avx, avy (viscous), XSPH u, v, max |mu|.
    """
    inv_h = 1.0 / h
    fc = -5.0 * _ALPHA_WENDLAND * inv_h ** 4
    wc = _ALPHA_WENDLAND * inv_h * inv_h
    d_rho = 0.0
    a_x = 0.0
    a_y = 0.0
    avx = 0.0
    avy = 0.0
    x_u = 0.0
    x_v = 0.0
    if not fluid:  # a wall or buffer particle: its density rate only
        for t in range(m):
            rx = buf[0, t]
            ry = buf[1, t]
            r2 = rx * rx + ry * ry
            tt = 1.0 - 0.5 * math.sqrt(r2) * inv_h
            f = fc * tt * tt * tt
            vdotr = buf[2, t] * rx + buf[3, t] * ry
            inv_r2 = 1.0 / (r2 + eta2)
            drho_ji = buf[4, t] - rhoi + hydro_x * rx + hydro_y * ry
            d_rho += mass * vdotr * f - buf[7, t] * drho_ji * r2 * f * inv_r2 * buf[6, t]
            buf[9, t] = abs(h * vdotr * inv_r2)
        return d_rho, a_x, a_y, avx, avy, x_u, x_v, _row_max(buf, 9, m)
    av = mass * alpha * c0
    lam_c = 2.0 * mass
    xc = eps_xsph * wc * mass
    for t in range(m):
        rx = buf[0, t]
        ry = buf[1, t]
        vx = buf[2, t]
        vy = buf[3, t]
        rhoj = buf[4, t]
        r2 = rx * rx + ry * ry
        q = math.sqrt(r2) * inv_h
        tt = 1.0 - 0.5 * q
        t3 = tt * tt * tt
        f = fc * t3
        vdotr = vx * rx + vy * ry
        inv_r2 = 1.0 / (r2 + eta2)
        drho_ji = rhoj - rhoi + hydro_x * rx + hydro_y * ry
        d_rho += mass * vdotr * f - buf[7, t] * drho_ji * r2 * f * inv_r2 * buf[6, t]
        mu = h * vdotr * inv_r2
        buf[9, t] = abs(mu)
        pij = mass * (pri + buf[5, t]) * f
        a_x -= pij * rx
        a_y -= pij * ry
        inv_rhobar = 2.0 / (rhoi + rhoj)
        visc = av * (mu if mu < 0.0 else 0.0) * inv_rhobar * f * buf[8, t]
        # 0 without laminar viscosity; across a wall pair scaled as the artificial term
        lam = lam_c * buf[ROW_NU, t] * r2 * f * inv_r2 * inv_rhobar
        avx += visc * rx + lam * vx
        avy += visc * ry + lam * vy
        w = xc * t3 * tt * (2.0 * q + 1.0) * inv_rhobar
        x_u -= w * vx
        x_v -= w * vy
    return d_rho, a_x, a_y, avx, avy, x_u, x_v, _row_max(buf, 9, m)


@njit(cache=True, inline="always", error_model="numpy")
def _row_max(buf: np.ndarray, row: int, m: int) -> float:
    """max(0, buf[row, :m]) by a select, apart from the pair sums: a max() inside them kept
    LLVM from vectorising the whole loop (Numba's max handles NaN with a branch)."""
    out = 0.0
    for t in range(m):
        a = buf[row, t]
        out = a if a > out else out
    return out


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def pair_grad_factors(buf: np.ndarray, m: int, kernel: int, h: float) -> None:
    """Row ``ROW_F`` of `buf` := F(r_ij) [1/m^4] of each gathered neighbour (rows 0, 1: rx,
    ry; grad_i W_ij = r_ij F, :func:`sph.engine.kernel.grad_factor`; every listed j has r < 2h).

    The Wendland C2 factor is written out, ``F = -5 alpha_D t^3 / h^4``, t = 1 - q/2, so the
    loop vectorises; at r = 0 it is the finite limit instead of 0, which every sum using it
    multiplies by r_ij = 0.
    """
    if kernel == WENDLAND_C2:
        inv_h = 1.0 / h
        fc = -5.0 * _ALPHA_WENDLAND * inv_h ** 4
        for t in range(m):
            rx = buf[0, t]
            ry = buf[1, t]
            tt = 1.0 - 0.5 * math.sqrt(rx * rx + ry * ry) * inv_h
            buf[ROW_F, t] = fc * tt * tt * tt
        return
    for t in range(m):
        rx = buf[0, t]
        ry = buf[1, t]
        buf[ROW_F, t] = grad_factor(kernel, math.sqrt(rx * rx + ry * ry), h)


@njit(cache=True, inline="always", fastmath=FASTMATH, error_model="numpy")
def velocity_gradient(buf: np.ndarray, m: int) -> tuple[float, float, float, float]:
    """Velocity gradient of i from its gathered neighbours (first-order SPH difference form):
    ``(grad v)^{ab} = sum_j (m_j/rho_j) (v_j^a - v_i^a) (grad_i W_ij)^b``.

    Uses rows 0, 1 (rx, ry), 2, 3 (v_i - v_j), 6 (m_j/rho_j), 8 (the wall-viscosity factor)
    and ``ROW_F`` (:func:`pair_grad_factors`) of `buf`. A wall neighbour counts with the
    factor the viscous terms give it: on a free-slip wall (factor 0) its zero velocity is
    not a shear, and the difference form stays exact for a uniform stream without it.
    Returns du/dx, du/dy, dv/dx, dv/dy [1/s].
    """
    gxx = 0.0
    gxy = 0.0
    gyx = 0.0
    gyy = 0.0
    for t in range(m):
        f = buf[ROW_F, t] * buf[6, t] * buf[8, t]
        du = buf[2, t] * f  # (u_i - u_j) F m_j/rho_j: the sums below take its negative
        dv = buf[3, t] * f
        gxx -= du * buf[0, t]
        gxy -= du * buf[1, t]
        gyx -= dv * buf[0, t]
        gyy -= dv * buf[1, t]
    return gxx, gxy, gyx, gyy


@njit(cache=True, inline="always", error_model="numpy")
def store_gradient(vgrad: np.ndarray, i: int, fluid: bool, buf: np.ndarray, m: int,
                   kernel: int, h: float) -> None:
    """Row i of `vgrad` := i's velocity gradient from its gathered neighbours (FLUID), else 0."""
    if not fluid:
        vgrad[i, :] = 0.0
        return
    pair_grad_factors(buf, m, kernel, h)
    gxx, gxy, gyx, gyy = velocity_gradient(buf, m)
    vgrad[i, 0] = gxx
    vgrad[i, 1] = gxy
    vgrad[i, 2] = gyx
    vgrad[i, 3] = gyy


@njit(cache=True, inline="always", error_model="numpy")
def store_rates(i: int, fluid: bool, d_rho: float, vmax: float, a_x: float, a_y: float,
                x_u: float, x_v: float, power: float, drho: np.ndarray, visc_max: np.ndarray,
                ax: np.ndarray, ay: np.ndarray, xu: np.ndarray, xv: np.ndarray,
                power_visc: np.ndarray) -> None:
    """Write particle i's rates; a particle that is not FLUID is not accelerated (its
    acceleration, XSPH correction and viscous power are written as zero)."""
    drho[i] = d_rho
    visc_max[i] = vmax
    ax[i] = a_x if fluid else 0.0
    ay[i] = a_y if fluid else 0.0
    xu[i] = x_u if fluid else 0.0
    xv[i] = x_v if fluid else 0.0
    power_visc[i] = power if fluid else 0.0


class PairInputs(NamedTuple):
    """What the pair loop reads: the particles' state, arrays of shape (n,) sorted by cell.

    Attributes
    ----------
    x, y, u, v, rho : ndarray of float64
        Positions [m], velocities [m/s], densities [kg/m^3].
    pr2, vol : ndarray of float64
        p/rho^2 and m/rho per particle (:func:`pressure_terms`).
    kind : ndarray of int8
        FLUID (accelerated), BOUNDARY, INFLOW or OUTFLOW (neighbours; density evolves,
        acceleration written as zero; a BOUNDARY particle sums over its non-BOUNDARY
        neighbours only), REPULSIVE or INACTIVE (skipped; all outputs of an INACTIVE
        particle are zero).
    nu : ndarray of float64
        Per-particle kinematic viscosity [m^2/s] (laminar plus eddy, :mod:`sph.engine.closures`),
        read only when :attr:`PairParams.per_particle_nu` (any 1D float64 array otherwise):
        nu_ij = (nu_i + nu_j) / 2 between water particles, nu_i across a fluid-wall pair
        (times `wall_visc`).
    """

    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    rho: np.ndarray
    pr2: np.ndarray
    vol: np.ndarray
    kind: np.ndarray
    nu: np.ndarray


class PairParams(NamedTuple):
    """The scheme's constants of the pair loop; build it with :func:`pair_params`, which fixes
    every field's type, so that the loop compiles once for every caller and closure.

    Attributes
    ----------
    mass, h : float
        Particle mass [kg/m] and smoothing length [m].
    kernel : int
        Kernel kind (:mod:`sph.engine.kernel`).
    c0, alpha, delta, eps_xsph : float
        Speed of sound [m/s], artificial viscosity, density diffusion (0 = off) and XSPH
        coefficients.
    nu0 : float
        Laminar kinematic viscosity [m^2/s] (0 = off), Lo & Shao (2002) form:
        a_i += sum_j m_j 4 nu_ij r_ij . grad_i W_ij / ((rho_i + rho_j)(r_ij^2 + eta^2)) v_ij,
        nu_ij = nu0 unless `per_particle_nu`.
    period_x : float
        Period [m] of a periodic x direction (0 = none). The grid must then tile
        [xmin, xmin + period_x) exactly with ncx >= 3 cells, and distances use the nearest
        periodic image.
    gx, gy : float
        Body force per unit mass (gravity, or a driving force) [m/s^2].
    wall_visc : float
        Factor on the artificial and laminar viscosity of fluid-wall pairs (1: as between
        fluid particles; 0: a free-slip wall as far as the viscous terms go).
    wall_delta : float
        Factor on the density diffusion of fluid-wall pairs, for the fluid and for the wall
        particle (1: as between fluid particles; 0: the walls' density follows continuity
        alone). In the flume, 1 with the Molteni-Colagrossi form slowed a 4 m/s stream over
        the bed to 0.6 m/s in its bottom row within 0.8 s (docs/flume.md).
    hydro_x, hydro_y : float
        rho0 g / c0^2 [kg/m^4] along x and y (g the gravity vector): the hydrostatic density
        difference rho0 g . (r_j - r_i) / c0^2 is taken off rho_j - rho_i in the diffusion
        (Fourtakas et al. 2019, to first order in p/B), so that water at rest does not
        diffuse, also where the kernel is truncated (free surface, walls left out). 0 and 0:
        Molteni & Colagrossi (2009).
    gradient : bool
        Write the velocity gradient (:attr:`PairOutputs.vgrad`).
    per_particle_nu : bool
        Take each pair's viscosity from :attr:`PairInputs.nu` instead of `nu0`.
    """

    mass: float
    h: float
    kernel: int
    c0: float
    alpha: float
    delta: float
    eps_xsph: float
    nu0: float
    period_x: float
    gx: float
    gy: float
    wall_visc: float
    wall_delta: float
    hydro_x: float
    hydro_y: float
    gradient: bool
    per_particle_nu: bool


def pair_params(*, mass: float, h: float, kernel: int, c0: float, alpha: float, delta: float,
                eps_xsph: float, nu0: float = 0.0, period_x: float = 0.0, gx: float = 0.0,
                gy: float = 0.0, wall_visc: float = 1.0, wall_delta: float = 1.0,
                hydro_x: float = 0.0, hydro_y: float = 0.0, gradient: bool = False,
                per_particle_nu: bool = False) -> PairParams:
    """:class:`PairParams` with every field cast to its one type (float, int, bool): an int
    where a float belongs, or a NumPy scalar, would otherwise compile another copy of the
    pair loop (about 45 s each)."""
    f = float
    return PairParams(f(mass), f(h), int(kernel), f(c0), f(alpha), f(delta), f(eps_xsph),
                      f(nu0), f(period_x), f(gx), f(gy), f(wall_visc), f(wall_delta),
                      f(hydro_x), f(hydro_y), bool(gradient), bool(per_particle_nu))


class PairOutputs(NamedTuple):
    """What the pair loop writes, preallocated by the caller (shape (n,) unless said).

    Attributes
    ----------
    drho, ax, ay : ndarray of float64
        d rho/dt [kg/m^3/s], acceleration [m/s^2] (zero for particles that are not FLUID).
    xu, xv : ndarray of float64
        XSPH velocity correction [m/s].
    visc_max : ndarray of float64
        max_j |h v_ij . r_ij / (r_ij^2 + eta^2)| [m/s], for the viscous dt limit.
    power_visc : ndarray of float64
        m_i v_i . (viscous acceleration) [W/m], for the energy budget.
    vgrad : ndarray of float64, shape (n, 4)
        Written when :attr:`PairParams.gradient` (any 2D float64 array otherwise): the
        velocity gradient du/dx, du/dy, dv/dx, dv/dy [1/s] of each FLUID particle over the
        same neighbours (:func:`velocity_gradient`; 0 for the other kinds), for the SPS and
        mixing-length closures, which then need no neighbour search of their own.
    work : ndarray of float64, shape (>= n, 8)
        Scratch: each particle's x, y, u, v, rho, p/rho^2, m/rho and viscosity packed in one
        row (64 bytes, one cache line), so that a neighbour's state is read from one line
        rather than from eight arrays (docs/sph.md: the pair loop 9-14 % faster).
    """

    drho: np.ndarray
    ax: np.ndarray
    ay: np.ndarray
    xu: np.ndarray
    xv: np.ndarray
    visc_max: np.ndarray
    power_visc: np.ndarray
    vgrad: np.ndarray
    work: np.ndarray


@njit(cache=True, parallel=True, fastmath=FASTMATH, error_model="numpy")
def interactions(inp: PairInputs, par: PairParams, cells: CellList, out: PairOutputs) -> None:
    """Rates of change of every particle (arrays sorted by cell), written into `out`.

    One compiled signature serves every caller: the closures differ in :class:`PairParams`'
    values (``gradient``, ``per_particle_nu``), not in the arguments' types.

    Parameters
    ----------
    inp : PairInputs
        The particles' state.
    par : PairParams
        The scheme's constants (:func:`pair_params`).
    cells : CellList
        The cell list of :mod:`sph.engine.neighbours` for the sorted arrays (any cell side:
        the stencil reaches ceil(2h / cell) cells to each side).
    out : PairOutputs
        Written.
    """
    x, y, u, v, rho, pr2, vol, kind, nu_p = inp
    (mass, h, kernel, c0, alpha, delta, eps_xsph, nu0, period_x, gx, gy, wall_visc, wall_delta,
     hydro_x, hydro_y, gradient, per_particle_nu) = par
    cell_start, xmin, ymin, cell, ncx, ncy = cells
    drho, ax, ay, xu, xv, visc_max, power_visc, vgrad, work = out
    n = x.shape[0]
    radius2 = (2.0 * h) ** 2
    reach = stencil_reach(2.0 * h, cell)
    eta2 = 0.01 * h * h
    dcoef = delta * h * c0 * 2.0
    dcoef_wall = dcoef * wall_delta
    periodic = period_x > 0.0
    cap = list_capacity(cell_start, reach)
    # the neighbours' state row by row (parameter `work`); i's own is read from the arrays
    for i in prange(n):
        work[i, 0] = x[i]
        work[i, 1] = y[i]
        work[i, 2] = u[i]
        work[i, 3] = v[i]
        work[i, 4] = rho[i]
        work[i, 5] = pr2[i]
        work[i, 6] = vol[i]
        work[i, 7] = nu_p[i] if per_particle_nu else nu0
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        # one per work item: no sharing between threads
        nbr = np.empty(cap, np.int64)
        buf = np.empty((N_ROWS, cap))  # the gathered neighbours
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            xi = x[i]
            yi = y[i]
            ui = u[i]
            vi = v[i]
            rhoi = rho[i]
            pri = pr2[i]
            fluid = kind[i] == FLUID
            if kind[i] == INACTIVE:
                drho[i] = 0.0
                visc_max[i] = 0.0
                ax[i] = 0.0
                ay[i] = 0.0
                xu[i] = 0.0
                xv[i] = 0.0
                power_visc[i] = 0.0
                if gradient:
                    vgrad[i, :] = 0.0
                continue
            # kinds of j that i skips, as a bit mask: repulsive and inactive always, boundary
            # too for a boundary i (between two boundary particles v_ij = 0: only density
            # diffusion would act, between wall particles; DualSPHysics skips the pair)
            skip = SKIP_ALWAYS | (SKIP_BOUNDARY if kind[i] == BOUNDARY else 0)
            # density diffusion of i's pairs: a wall i has fluid neighbours only
            dc_i = dcoef_wall if kind[i] == BOUNDARY else dcoef
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            # pass 1: the neighbour list
            m = find_neighbours(nbr, i, xi, yi, cx, cy, work, kind, skip, radius2,
                                cell_start, ncx, ncy, period_x, periodic, reach)
            if kernel == WENDLAND_C2:
                # pass 2: gather the neighbours, then the pair sums over plain arrays
                gather_neighbours(nbr, m, xi, yi, ui, vi, work, kind, period_x, dc_i,
                                  dcoef_wall, wall_visc, buf, work[i, 7])
                d_rho, a_x, a_y, avx, avy, x_u, x_v, vmax = wendland_pair_sums(
                    buf, m, fluid, rhoi, pri, mass, h, c0, alpha, eps_xsph, eta2,
                    hydro_x, hydro_y)
                store_rates(i, fluid, d_rho, vmax, a_x + avx + gx, a_y + avy + gy, x_u, x_v,
                            mass * (ui * avx + vi * avy), drho, visc_max, ax, ay, xu, xv,
                            power_visc)
                if gradient:
                    store_gradient(vgrad, i, fluid, buf, m, kernel, h)
                continue
            # pass 2, any kernel: the pair terms (rx, ry recomputed: cheaper than storing them)
            d_rho = 0.0
            a_x = 0.0
            a_y = 0.0
            x_u = 0.0
            x_v = 0.0
            vmax = 0.0
            avx = 0.0
            avy = 0.0
            for t in range(m):
                j = nbr[t]
                rx = nearest_image(xi - work[j, 0], period_x)
                ry = yi - work[j, 1]
                r2 = rx * rx + ry * ry
                r = math.sqrt(r2)
                f = grad_factor(kernel, r, h)  # grad_i W_ij = r_ij f, f <= 0
                vx = ui - work[j, 2]
                vy = vi - work[j, 3]
                vdotr = vx * rx + vy * ry
                d_rho += mass * vdotr * f
                inv_r2 = 1.0 / (r2 + eta2)
                # density diffusion (f < 0: a denser neighbour raises rho_i); without a branch
                # on dc > 0, which cost more (~4 %) than the term: dc = 0 adds exactly 0
                dc = dcoef_wall if kind[j] == BOUNDARY else dc_i
                drho_ji = work[j, 4] - rhoi + hydro_x * rx + hydro_y * ry  # dynamic part
                d_rho -= dc * drho_ji * r2 * f * inv_r2 * work[j, 6]
                mu = h * vdotr * inv_r2
                vmax = max(vmax, abs(mu))
                if fluid:
                    pij = mass * (pri + work[j, 5]) * f
                    a_x -= pij * rx
                    a_y -= pij * ry
                    inv_rhobar = 2.0 / (rhoi + work[j, 4])
                    # viscosity on approaching pairs (mu < 0) only; min() instead of a branch
                    # on the sign of v_ij . r_ij, which is random in a still fluid
                    visc = mass * alpha * c0 * min(mu, 0.0) * inv_rhobar * f  # -Pi_ij m f
                    wall = kind[j] == BOUNDARY
                    wf = wall_visc if wall else 1.0
                    avx += visc * wf * rx
                    avy += visc * wf * ry
                    # laminar (1/(rho_i + rho_j) = inv_rhobar / 2), as gather_neighbours'
                    nu_ij = wall_visc * work[i, 7] if wall else 0.5 * (work[i, 7] + work[j, 7])
                    if nu_ij > 0.0:
                        lam = 2.0 * mass * nu_ij * r2 * f * inv_r2 * inv_rhobar
                        avx += lam * vx
                        avy += lam * vy
                    w = eps_xsph * kernel_w(kernel, r, h) * mass * inv_rhobar
                    x_u -= w * vx
                    x_v -= w * vy
            store_rates(i, fluid, d_rho, vmax, a_x + avx + gx, a_y + avy + gy, x_u, x_v,
                        mass * (ui * avx + vi * avy), drho, visc_max, ax, ay, xu, xv,
                        power_visc)
            if gradient:
                if fluid:  # the general kernel's path gathers only for the gradient
                    gather_neighbours(nbr, m, xi, yi, ui, vi, work, kind, period_x, dc_i,
                                      dcoef_wall, wall_visc, buf, work[i, 7])
                store_gradient(vgrad, i, fluid, buf, m, kernel, h)
