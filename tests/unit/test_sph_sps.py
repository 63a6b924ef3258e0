"""Checks of the SPS turbulence closure :mod:`sph.engine.sps` (Dalrymple & Rogers 2006).

References. The velocity gradient, strain rate, eddy viscosity, SPS stress and momentum source
are recomputed from the formulas of the :mod:`sph.engine.sps` docstring with O(n^2) NumPy pair
matrices (``grad_i W_ij = r_ij (dW/dr)/r``, kernel derivatives written out by hand from the
:mod:`sph.engine.kernel` docstring), on small random sets sorted by
:meth:`sph.engine.neighbours.NeighbourSearch.sort`.

Tolerances. Reference and loop evaluate the same formulas in a different summation order
(NumPy pairwise sums vs. a running sum over the cell stencil) with rearranged factors
(``grad_factor`` avoids dividing by ``r``), so every sum differs by ``O(k eps)`` of the *sum of
the magnitudes* of its terms (k ~ 20-40 neighbours). ``RTOL = 1e-10`` (~5e5 eps) of that
magnitude is far above round-off and far below a formula error (a wrong factor, sign, index,
missing term or neighbour changes a result by O(1e-3 .. 1) of its magnitude). The stress is a
quadratic function of the gradient, ``|tau/rho| <~ (Cs^2 + C_I) dx^2 G^2`` for a gradient
bounded by its term-magnitude sum G, so its round-off is bounded by
``RTOL * 4 (Cs^2 + C_I) dx^2 G^2`` (and ``nu_t``'s by ``RTOL * 2 (Cs dx)^2 G``).
"""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
import pytest
from sph_reference import ref_dwdr

from sph.engine import physics as ph
from sph.engine import sps
from sph.engine.kernel import CUBIC_SPLINE, WENDLAND_C2
from sph.engine.neighbours import CellGrid, NeighbourSearch

ROOT = Path(__file__).resolve().parents[2]
RTOL = 1.0e-10  # of the summed term magnitudes; see the module docstring
KINDS = {"wendland": WENDLAND_C2, "cubic": CUBIC_SPLINE}

DX = 0.02
H = 1.3 * DX
RHO0 = 1000.0
MASS = RHO0 * DX * DX
CS = sps.CS_SMAGORINSKY
CI = sps.CI_BLIN


# --- references --------------------------------------------------------------------------------




def pair_grad(x, y, kernel: int, h: float, period: float):
    """``(rx, ry, gwx, gwy)``: r_ij and grad_i W_ij as (n, n) matrices (nearest image)."""
    n = x.shape[0]
    rx = x[:, None] - x[None, :]
    if period > 0.0:
        rx = rx - period * np.round(rx / period)
    ry = y[:, None] - y[None, :]
    r2 = rx * rx + ry * ry
    nb = (r2 < (2.0 * h) ** 2) & ~np.eye(n, dtype=bool)
    r = np.sqrt(np.where(nb, r2, 1.0))
    fgrad = np.where(nb, ref_dwdr(kernel, r, h) / r, 0.0)
    return rx, ry, rx * fgrad, ry * fgrad


def ref_stress(x, y, u, v, rho, kind, *, kernel: int, h: float = H, mass: float = MASS,
               dx: float = DX, period: float = 0.0) -> dict:
    """tau/rho, nu_t, |S|, the gradient and its term-magnitude scale G, from pair matrices."""
    _, _, gwx, gwy = pair_grad(x, y, kernel, h, period)
    vol = (mass / rho)[None, :]
    du = u[None, :] - u[:, None]  # v_j - v_i
    dv = v[None, :] - v[:, None]
    terms = {"xx": vol * du * gwx, "xy": vol * du * gwy, "yx": vol * dv * gwx,
             "yy": vol * dv * gwy}
    g = {k: t.sum(1) for k, t in terms.items()}  # g["xy"] = du/dy
    scale = np.max([np.abs(t).sum(1) for t in terms.values()], axis=0)
    s = {"xx": g["xx"], "yy": g["yy"], "xy": 0.5 * (g["xy"] + g["yx"])}
    s_mod = np.sqrt(2.0 * (s["xx"] ** 2 + s["yy"] ** 2 + 2.0 * s["xy"] ** 2))
    nut = (CS * dx) ** 2 * s_mod
    iso = 2.0 / 3.0 * nut * (s["xx"] + s["yy"]) + 2.0 / 3.0 * CI * dx * dx * s_mod**2
    fluid = kind == ph.FLUID
    out = {"txx": 2.0 * nut * s["xx"] - iso, "txy": 2.0 * nut * s["xy"],
           "tyy": 2.0 * nut * s["yy"] - iso, "nu_t": nut}
    out = {k: np.where(fluid, a, 0.0) for k, a in out.items()}
    out.update(grad=g, scale=scale, s_mod=s_mod)
    return out


def ref_acc(x, y, rho, kind, txx, txy, tyy, *, kernel: int, h: float = H,
            mass: float = MASS, period: float = 0.0) -> tuple[np.ndarray, ...]:
    """SPS source (ax, ay) and the term-magnitude sums (scale_x, scale_y)."""
    _, _, gwx, gwy = pair_grad(x, y, kernel, h, period)
    sxx = (txx / rho)[:, None] + (txx / rho)[None, :]
    sxy = (txy / rho)[:, None] + (txy / rho)[None, :]
    syy = (tyy / rho)[:, None] + (tyy / rho)[None, :]
    tx = mass * (sxx * gwx + sxy * gwy)
    ty = mass * (sxy * gwx + syy * gwy)
    fluid = kind == ph.FLUID
    return (np.where(fluid, tx.sum(1), 0.0), np.where(fluid, ty.sum(1), 0.0),
            np.abs(tx).sum(1), np.abs(ty).sum(1))


# --- helpers -----------------------------------------------------------------------------------


def sort_set(grid: CellGrid, x, y, *others) -> NeighbourSearch:
    search = NeighbourSearch(grid, x.shape[0])
    search.sort(x, y, *others)
    return search


def run_compiled(search: NeighbourSearch, x, y, u, v, rho, kind, *, kernel: int,
                 period: float = 0.0, h: float = H, ax0=None, ay0=None) -> dict:
    g = search.grid
    n = x.shape[0]
    txx, txy, tyy, nut = (np.full(n, np.nan) for _ in range(4))
    sps.sps_stress(x, y, u, v, rho, kind, MASS, h, kernel, DX, CS, CI, period,
                   search.cell_start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy, txx, txy, tyy, nut,
                   np.full((n, 8), np.nan))
    ax = np.zeros(n) if ax0 is None else ax0.copy()
    ay = np.zeros(n) if ay0 is None else ay0.copy()
    sps.add_sps_acceleration(x, y, rho, kind, MASS, h, kernel, period, search.cell_start,
                             g.xmin, g.ymin, g.cell, g.ncx, g.ncy, txx, txy, tyy, ax, ay,
                             np.full((n, 8), np.nan))
    return {"txx": txx, "txy": txy, "tyy": tyy, "nu_t": nut, "ax": ax, "ay": ay}


def random_set(seed: int, n: int = 150, side: float = 0.22, boundary: bool = True):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, side, n)
    y = rng.uniform(0.0, side, n)
    u = rng.normal(0.0, 0.5, n)
    v = rng.normal(0.0, 0.5, n)
    rho = RHO0 * (1.0 + 0.02 * rng.standard_normal(n))
    kind = np.where(rng.uniform(size=n) < (0.25 if boundary else 0.0), ph.BOUNDARY,
                    ph.FLUID).astype(np.int8)
    return x, y, u, v, rho, kind


def lattice(nx: int, ny: int):
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return (i.ravel() + 0.5) * DX, (j.ravel() + 0.5) * DX, i.ravel(), j.ravel()


def check_stress(res: dict, ref: dict) -> None:
    g = ref["scale"]
    tol_t = RTOL * 4.0 * (CS**2 + CI) * DX * DX * g * g + 1e-300
    for k in ("txx", "txy", "tyy"):
        assert np.all(np.abs(res[k] - ref[k]) <= tol_t), k
    tol_n = RTOL * 2.0 * (CS * DX) ** 2 * g + 1e-300
    assert np.all(np.abs(res["nu_t"] - ref["nu_t"]) <= tol_n)


def check_acc(res: dict, ref: tuple, a0x=0.0, a0y=0.0) -> None:
    ax, ay, scx, scy = ref
    np.testing.assert_array_less(np.abs(res["ax"] - a0x - ax), RTOL * scx + 1e-300)
    np.testing.assert_array_less(np.abs(res["ay"] - a0y - ay), RTOL * scy + 1e-300)


# --- tests -------------------------------------------------------------------------------------






@pytest.mark.parametrize("name", sorted(KINDS))
@pytest.mark.parametrize("seed", [1, 2])
def test_matches_brute_force(name: str, seed: int) -> None:
    """Stress, eddy viscosity and source against the O(n^2) reference; boundary particles have
    zero stress and an unchanged acceleration."""
    kernel = KINDS[name]
    x, y, u, v, rho, kind = random_set(seed)
    grid = CellGrid.covering(0.0, 0.22, 0.0, 0.22, 2.0 * H)
    search = sort_set(grid, x, y, u, v, rho, kind)
    rng = np.random.default_rng(seed + 100)
    a0x, a0y = rng.normal(size=x.shape[0]), rng.normal(size=x.shape[0])
    res = run_compiled(search, x, y, u, v, rho, kind, kernel=kernel, ax0=a0x, ay0=a0y)
    ref = ref_stress(x, y, u, v, rho, kind, kernel=kernel)
    check_stress(res, ref)
    fluid = kind == ph.FLUID
    assert np.all(res["nu_t"][fluid] > 0.0) and np.all(res["nu_t"][~fluid] == 0.0)
    for k in ("txx", "txy", "tyy"):
        assert np.all(res[k][~fluid] == 0.0)
        assert np.abs(res[k][fluid]).max() > 0.0
    # the source from the compiled stress (isolates the second loop)
    acc = ref_acc(x, y, rho, kind, res["txx"], res["txy"], res["tyy"], kernel=kernel)
    check_acc(res, acc, a0x, a0y)
    assert np.all(res["ax"][~fluid] == a0x[~fluid]) and np.all(res["ay"][~fluid] == a0y[~fluid])
    assert np.abs(acc[0][fluid]).max() > 0.0


@pytest.mark.parametrize("name", sorted(KINDS))
@pytest.mark.parametrize("period", [0.0, 0.22])
def test_gradient_from_the_pair_loop(name: str, period: float) -> None:
    """The solver's path: interactions sums the velocity gradient over its own neighbour list
    (`vgrad`), sps_stress_from_gradient turns it into the stress. Gradient and stress against
    the O(n^2) reference (wall particles: 0), and the same as sps_stress to round-off."""
    kernel = KINDS[name]
    x, y, u, v, rho, kind = random_set(7)
    grid = CellGrid(0.0, 0.0, 0.22 / 8, 8, 8) if period else CellGrid.covering(
        0.0, 0.22, 0.0, 0.22, 2.0 * H)
    search = sort_set(grid, x, y, u, v, rho, kind)
    n = x.shape[0]
    vgrad = np.full((n, 4), np.nan)
    out = [np.full(n, np.nan) for _ in range(7)]
    par = ph.pair_params(mass=MASS, h=H, kernel=kernel, c0=30.0, alpha=0.01, delta=0.1,
                         eps_xsph=0.5, period_x=period, gy=-9.81, gradient=True)
    ph.interactions(ph.PairInputs(x, y, u, v, rho, np.zeros(n), MASS / rho, kind, np.zeros(n)),
                    par, search.cells(), ph.PairOutputs(*out, vgrad, np.zeros((n, 8))))
    ref = ref_stress(x, y, u, v, rho, kind, kernel=kernel, period=period)
    fluid = kind == ph.FLUID
    assert np.all(vgrad[~fluid] == 0.0)
    for col, k in enumerate(("xx", "xy", "yx", "yy")):
        err = np.abs(vgrad[fluid, col] - ref["grad"][k][fluid])
        assert np.all(err <= RTOL * ref["scale"][fluid] + 1e-300), k
    res = {k: np.full(n, np.nan) for k in ("txx", "txy", "tyy", "nu_t")}
    sps.sps_stress_from_gradient(vgrad, kind, DX, CS, CI, res["txx"], res["txy"], res["tyy"],
                                 res["nu_t"])
    check_stress(res, ref)
    direct = run_compiled(search, x, y, u, v, rho, kind, kernel=kernel, period=period)
    for k in res:
        np.testing.assert_allclose(res[k], direct[k], rtol=1e-9,
                                   atol=1e-12 * np.abs(direct[k]).max())


@pytest.mark.parametrize("skipped", [ph.REPULSIVE, ph.INACTIVE])
def test_skips_repulsive_and_parked_neighbours(skipped: int) -> None:
    """Repulsive wall and parked particles take no part in the sums, as in every pair loop:
    the result on a set with some turned into them equals the reference on the set without
    them (which differs from the reference that keeps them)."""
    x, y, u, v, rho, kind = random_set(4, boundary=False)
    kind[::7] = skipped
    grid = CellGrid.covering(0.0, 0.22, 0.0, 0.22, 2.0 * H)
    search = sort_set(grid, x, y, u, v, rho, kind)
    res = run_compiled(search, x, y, u, v, rho, kind, kernel=WENDLAND_C2)
    keep = kind != skipped
    sub = [a[keep] for a in (x, y, u, v, rho, kind)]
    ref = ref_stress(*sub, kernel=WENDLAND_C2)
    picked = {k: a[keep] for k, a in res.items()}
    check_stress(picked, ref)
    acc = ref_acc(*sub[:2], sub[4], sub[5], picked["txx"], picked["txy"], picked["tyy"],
                  kernel=WENDLAND_C2)
    check_acc(picked, acc, np.zeros(keep.sum()), np.zeros(keep.sum()))
    # the kept-in reference (skipped kinds carry no stress but count in the gradient) differs
    full = ref_stress(x, y, u, v, rho, np.where(keep, kind, ph.BOUNDARY).astype(np.int8),
                      kernel=WENDLAND_C2)
    assert np.abs(full["txx"][keep] - ref["txx"]).max() > 1e-3 * np.abs(ref["txx"]).max()


@pytest.mark.parametrize("name", sorted(KINDS))
def test_uniform_velocity_gives_zero(name: str) -> None:
    """v_j - v_i = 0 exactly, so the gradient, stress and source are exactly 0 (whole set, on a
    lattice with a perturbed interior, fluid and boundary)."""
    x, y, ii, jj = lattice(12, 12)
    rng = np.random.default_rng(5)
    x += 0.1 * DX * rng.standard_normal(x.shape[0])
    y += 0.1 * DX * rng.standard_normal(x.shape[0])
    n = x.shape[0]
    u = np.full(n, 0.7)
    v = np.full(n, -0.3)
    rho = RHO0 * (1.0 + 0.01 * rng.standard_normal(n))
    kind = np.where(jj < 2, ph.BOUNDARY, ph.FLUID).astype(np.int8)
    grid = CellGrid.covering(-DX, 13 * DX, -DX, 13 * DX, 2.0 * H)
    search = sort_set(grid, x, y, u, v, rho, kind)
    res = run_compiled(search, x, y, u, v, rho, kind, kernel=KINDS[name])
    for k, a in res.items():
        assert np.all(a == 0.0), k


def lattice_gradient_sum(kernel: int, h_over_dx: float) -> float:
    """L = -sum_{j != 0} dx^2 y_j^2 F(r_j) over the infinite unit lattice (dx = 1): the SPH
    gradient of a linear field on a lattice of volume dx^2 is L times the exact gradient."""
    k = np.arange(-5, 6, dtype=float)
    i, j = (a.ravel() for a in np.meshgrid(k, k))
    m = (i != 0) | (j != 0)
    r = np.hypot(i[m], j[m])
    return float(-(j[m] ** 2 * ref_dwdr(kernel, r, h_over_dx) / r).sum())


@pytest.mark.parametrize("name", sorted(KINDS))
def test_linear_shear_lattice(name: str) -> None:
    """u = gamma y on a 20 x 20 lattice with rho = rho0 (V_j = dx^2). For interior particles
    (full support inside the lattice) the SPH du/dy is gamma L, L the lattice sum of
    :func:`lattice_gradient_sum` (a quadrature of -int y^2 F dA = int W dA = 1; its bias at
    h/dx = 1.3 is measured as -2.6 % for Wendland, +1.05 % for the cubic spline, so
    |L - 1| < 0.04 is asserted); du/dx, dv/dx, dv/dy vanish by lattice symmetry. Hence
    |S| = |gamma| L, nu_t = (Cs dx)^2 |gamma| L, tau_xy/rho = (Cs dx)^2 gamma |gamma| L^2,
    tau_xx/rho = tau_yy/rho = -(2/3) C_I dx^2 gamma^2 L^2, all to round-off (1e-12 relative:
    ~200 terms of similar size). Where the stress is uniform over i's whole support (>= 6 dx
    from the edge) the source, the divergence of a uniform stress, vanishes to round-off of
    its term magnitudes."""
    kernel = KINDS[name]
    gamma = -3.0  # 1/s; negative so that a sign error in |S| or tau_xy shows
    nx = 20
    x, y, ii, jj = lattice(nx, nx)
    n = x.shape[0]
    u = gamma * y
    v = np.zeros(n)
    rho = np.full(n, RHO0)
    kind = np.full(n, ph.FLUID, dtype=np.int8)
    grid = CellGrid.covering(0.0, nx * DX, 0.0, nx * DX, 2.0 * H)
    search = sort_set(grid, x, y, u, v, rho, kind, ii, jj)
    res = run_compiled(search, x, y, u, v, rho, kind, kernel=kernel)
    lsum = lattice_gradient_sum(kernel, H / DX)
    assert abs(lsum - 1.0) < 0.04
    assert abs(lsum - 1.0) > 1e-3  # the lattice bias is real, so the comparison below is sharp
    inner = (np.minimum(ii, jj) >= 3) & (np.maximum(ii, jj) <= nx - 4)
    s_mod = abs(gamma) * lsum
    rel = 1e-12
    np.testing.assert_allclose(res["nu_t"][inner], (CS * DX) ** 2 * s_mod, rtol=rel)
    np.testing.assert_allclose(res["txy"][inner], (CS * DX) ** 2 * gamma * s_mod * lsum,
                               rtol=rel)
    iso = -2.0 / 3.0 * CI * DX * DX * s_mod**2
    np.testing.assert_allclose(res["txx"][inner], iso, rtol=rel)
    np.testing.assert_allclose(res["tyy"][inner], iso, rtol=rel)
    # the reference sees the same: the recovered gradient is gamma L
    ref = ref_stress(x, y, u, v, rho, kind, kernel=kernel)
    np.testing.assert_allclose(ref["grad"]["xy"][inner], gamma * lsum, rtol=rel)
    # uniform stress deep inside: zero divergence
    deep = (np.minimum(ii, jj) >= 6) & (np.maximum(ii, jj) <= nx - 7)
    acc = ref_acc(x, y, rho, kind, res["txx"], res["txy"], res["tyy"], kernel=kernel)
    assert np.all(np.abs(res["ax"][deep]) <= RTOL * acc[2][deep])
    assert np.all(np.abs(res["ay"][deep]) <= RTOL * acc[3][deep])
    assert np.abs(res["ax"][~inner]).max() > 1e3 * RTOL * acc[2].max()  # edges feel it


@pytest.mark.parametrize("name", sorted(KINDS))
def test_momentum_conservation(name: str) -> None:
    """Fluid-only set: sum_i m a_i = 0 (pair terms antisymmetric), to round-off of the summed
    magnitudes, while the individual accelerations are O(1) of that magnitude."""
    x, y, u, v, rho, kind = random_set(7, boundary=False)
    grid = CellGrid.covering(0.0, 0.22, 0.0, 0.22, 2.0 * H)
    search = sort_set(grid, x, y, u, v, rho, kind)
    res = run_compiled(search, x, y, u, v, rho, kind, kernel=KINDS[name])
    acc = ref_acc(x, y, rho, kind, res["txx"], res["txy"], res["tyy"], kernel=KINDS[name])
    for a, sc in ((res["ax"], acc[2]), (res["ay"], acc[3])):
        assert abs(MASS * a.sum()) <= RTOL * MASS * sc.sum()
        assert np.abs(a).max() > 1e-3 * sc.max()


@pytest.mark.parametrize("name", sorted(KINDS))
def test_periodic_x(name: str) -> None:
    """Periodic x (period 0.3 m, 5 cells of 0.06 m >= 2h): the loops use the nearest image, as
    the reference does; pairs that interact only across the seam exist and matter."""
    kernel = KINDS[name]
    period = 0.3
    rng = np.random.default_rng(11)
    n = 200
    x = rng.uniform(0.0, period, n)
    y = rng.uniform(0.0, 0.2, n)
    u = rng.normal(0.0, 0.5, n)
    v = rng.normal(0.0, 0.5, n)
    rho = RHO0 * (1.0 + 0.02 * rng.standard_normal(n))
    kind = np.where(y < 0.03, ph.BOUNDARY, ph.FLUID).astype(np.int8)
    cell = period / 5
    grid = CellGrid(0.0, -cell, cell, 5, 6)
    search = sort_set(grid, x, y, u, v, rho, kind)
    res = run_compiled(search, x, y, u, v, rho, kind, kernel=kernel, period=period)
    ref = ref_stress(x, y, u, v, rho, kind, kernel=kernel, period=period)
    check_stress(res, ref)
    acc = ref_acc(x, y, rho, kind, res["txx"], res["txy"], res["tyy"], kernel=kernel,
                  period=period)
    check_acc(res, acc)
    # the seam matters: the non-periodic reference differs by far more than the tolerance
    flat = ref_stress(x, y, u, v, rho, kind, kernel=kernel)
    seam = np.abs(flat["txy"] - ref["txy"]) > 1e-3 * np.abs(ref["txy"]).max()
    assert seam.sum() >= 5


_JIT_SCRIPT = r"""
import json
import numba
import numpy as np
from sph.engine import physics as ph
from sph.engine import sps
from sph.engine.kernel import WENDLAND_C2
from sph.engine.neighbours import CellGrid, NeighbourSearch

def case():
    rng = np.random.default_rng(3)
    n = 60
    x = rng.uniform(0.0, 0.3, n)
    y = rng.uniform(0.0, 0.12, n)
    u = rng.normal(0.0, 0.5, n)
    v = rng.normal(0.0, 0.5, n)
    rho = 1000.0 * (1.0 + 0.02 * rng.standard_normal(n))
    kind = np.where(y < 0.02, ph.BOUNDARY, ph.FLUID).astype(np.int8)
    grid = CellGrid(0.0, -0.06, 0.06, 5, 4)
    s = NeighbourSearch(grid, n)
    s.sort(x, y, u, v, rho, kind)
    out = {k: np.zeros(n) for k in ("txx", "txy", "tyy", "nu_t", "ax", "ay")}
    h, m = 0.026, 1000.0 * 0.02 ** 2
    sps.sps_stress(x, y, u, v, rho, kind, m, h, WENDLAND_C2, 0.02, sps.CS_SMAGORINSKY,
                   sps.CI_BLIN, 0.3, s.cell_start, grid.xmin, grid.ymin, grid.cell, grid.ncx,
                   grid.ncy, out["txx"], out["txy"], out["tyy"], out["nu_t"], np.zeros((n, 8)))
    sps.add_sps_acceleration(x, y, rho, kind, m, h, WENDLAND_C2, 0.3, s.cell_start, grid.xmin,
                             grid.ymin, grid.cell, grid.ncx, grid.ncy, out["txx"], out["txy"],
                             out["tyy"], out["ax"], out["ay"], np.zeros((n, 8)))
    res = {k: a.tolist() for k, a in out.items()}
    res["disabled"] = bool(numba.config.DISABLE_JIT)
    return res

if __name__ == "__main__":
    print(json.dumps(case()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernels")
def test_disable_jit_matches(plain_and_jit) -> None:
    """The same small periodic case as plain Python (NUMBA_DISABLE_JIT=1) and compiled. Same
    formulas and summation order (no fast-math), so agreement to ~1 ulp is expected; the bound
    1e-12 of each output's largest value is >= 1e3 above that and far below any real
    difference (a branch or term taken differently changes values by O(1e-2) or more)."""
    plain, jit = plain_and_jit(_JIT_SCRIPT, "case")
    assert plain["disabled"] and not jit["disabled"]
    for k in ("txx", "txy", "tyy", "nu_t", "ax", "ay"):
        a, b = np.asarray(plain[k]), np.asarray(jit[k])
        scale = np.abs(b).max()
        assert scale > 0.0, k
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * scale, err_msg=k)


def test_a_run_without_the_gradient_buffer_allocates_it() -> None:
    """A Simulation restored from a checkpoint written before the fused SPS loop has no
    ``vgrad`` in its state: it falls back to the empty class default, and the first force
    evaluation allocates it; the run is then the same as one whose buffer was allocated (and
    left in its state) before it started."""
    from sph.engine.simulation import Simulation
    from sph.scenarios.dambreak import DamBreak

    runs = []
    for drop in (False, True):
        parts, scheme, dom = DamBreak(a=0.2, dx=0.02, viscosity="sps").build()
        sim = Simulation(parts, scheme, dom, threads=1)
        if drop:
            assert "vgrad" not in sim.__dict__ and sim.vgrad.shape == (0, 4)
        else:
            sim.vgrad = np.zeros((sim.p.n, 4))
        sim.run(0.005)
        assert sim.vgrad.shape == (sim.p.n, 4)
        runs.append((sim.stats.n_steps, sim.p.x.copy(), sim.p.u.copy(), sim.nu_t.copy()))
    assert runs[0][0] == runs[1][0] > 0
    for a, b in zip(runs[0][1:], runs[1][1:], strict=True):
        np.testing.assert_array_equal(a, b)
    assert np.any(runs[1][3] > 0.0)  # the SPS stress was on: eddy viscosity somewhere
