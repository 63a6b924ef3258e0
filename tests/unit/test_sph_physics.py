"""Brute-force NumPy checks of the WCSPH loop kernels in :mod:`sph.engine.physics`.

References. Every rate is recomputed from the formulas of the :mod:`sph.engine.physics` docstring
with O(n^2) NumPy pair matrices (``r_ij = x_i - x_j``, ``grad_i W_ij = r_ij (dW/dr)/r``), with the
kernels written out from the :mod:`sph.engine.kernel` docstring (not by calling them), on small
random particle sets sorted by :meth:`sph.engine.neighbours.NeighbourSearch.sort`. The compiled loop
gathers
the same pair terms over the 3x3 cell stencil.

Tolerances. The reference and the loop evaluate the same formulas, but in a different order
(pair matrices summed by NumPy's pairwise summation vs. a running sum over the stencil), with
algebraically rearranged factors (``grad_factor`` avoids the division by ``r``; the diffusion
term uses ``r^2 F`` instead of ``r_ji . grad_i W``), and the loop is compiled with LLVM fast-math
(reassociation, FMA contraction, reciprocal division). Each pair term therefore differs by a few
ulp and each sum by ``O(k eps)`` of the *sum of the magnitudes* of its terms (k ~ 40 neighbours;
cancellation in the sum can make the relative error of the result itself large, hence the
magnitude-based bound). ``RTOL = 1e-10`` (~5e5 eps) of that magnitude is far above round-off
(observed <= ~1e-14) and far below any formula error (a wrong factor, sign, branch, missing
term or neighbour changes a result by O(1) of its magnitude; a single missed neighbour among
~20 by >= 1e-3).
"""

from __future__ import annotations

import math
from pathlib import Path

import numba
import numpy as np
import pytest
from sph_reference import ref_dwdr, ref_w

from sph.engine import physics as ph
from sph.engine.kernel import CUBIC_SPLINE, WENDLAND_C2
from sph.engine.neighbours import CellGrid, NeighbourSearch

ROOT = Path(__file__).resolve().parents[2]
EPS = float(np.finfo(np.float64).eps)
RTOL = 1.0e-10  # of the summed term magnitudes; see the module docstring
KINDS = {"wendland": WENDLAND_C2, "cubic": CUBIC_SPLINE}

# a lab-scale scene: spacing 2 cm, h = 1.3 dx, water, c0 = 15 m/s
DX = 0.02
H = 1.3 * DX
RHO0 = 1000.0
C0 = 15.0
B = C0 * C0 * RHO0 / 7.0
MASS = RHO0 * DX * DX
ALPHA = 0.1
EPS_XSPH = 0.5
GRAV = (0.3, -9.81)  # gx != 0 so that a swapped or dropped component shows

OUTPUTS = ("drho", "ax", "ay", "xu", "xv", "visc_max", "power_visc")


# --- references --------------------------------------------------------------------------------






def ref_pressure(rho: np.ndarray, rho0: float, b: float) -> np.ndarray:
    """Tait EOS, gamma = 7, with numpy's pow."""
    return b * ((rho / rho0) ** 7.0 - 1.0)


def ref_interactions(x, y, u, v, rho, kind, *, kernel: int, delta: float, alpha: float = ALPHA,
                     gx: float = GRAV[0], gy: float = GRAV[1], h: float = H,
                     mass: float = MASS, c0: float = C0, eps: float = EPS_XSPH,
                     b: float = B, nu0: float = 0.0, period: float = 0.0,
                     wall_visc: float = 1.0, wall_delta: float = 1.0,
                     hydro: tuple[float, float] = (0.0, 0.0),
                     nu_p: np.ndarray | None = None) -> tuple[dict, dict]:
    """All outputs of :func:`sph.engine.physics.interactions` from pair matrices (`nu_p`: the
    per-particle viscosity, nu_ij = (nu_i + nu_j) / 2, nu_i across a wall).

    Pairs of two BOUNDARY particles are left out, as in the loop (and DualSPHysics): between
    them v_ij = 0 in a run, so only density diffusion would act, between wall particles.

    Returns ``(out, scale)``: the outputs and, per output, the sum over j of the magnitudes of
    the pair terms (the yardstick for round-off, module docstring).
    """
    n = x.shape[0]
    rx = x[:, None] - x[None, :]
    if period > 0.0:  # nearest periodic image
        rx = rx - period * np.round(rx / period)
    ry = y[:, None] - y[None, :]
    r2 = rx * rx + ry * ry
    bnd = kind == ph.BOUNDARY
    nb = (r2 < (2.0 * h) ** 2) & ~np.eye(n, dtype=bool) & ~(bnd[:, None] & bnd[None, :])
    r = np.sqrt(np.where(nb, r2, 1.0))  # no 0/0 on the diagonal
    fgrad = np.where(nb, ref_dwdr(kernel, r, h) / r, 0.0)  # grad_i W_ij = r_ij fgrad
    gwx, gwy = rx * fgrad, ry * fgrad
    w = np.where(nb, ref_w(kernel, r, h), 0.0)
    vx = u[:, None] - u[None, :]
    vy = v[:, None] - v[None, :]
    rho_i, rho_j = rho[:, None], rho[None, :]
    rhobar = 0.5 * (rho_i + rho_j)
    eta2 = 0.01 * h * h

    # continuity + delta-SPH diffusion, r_ji = -r_ij
    cont = mass * (vx * gwx + vy * gwy)
    # Fourtakas et al. (2019): the hydrostatic rho0 g . (r_j - r_i) / c0^2 taken off
    dyn = rho_j - rho_i + hydro[0] * rx + hydro[1] * ry
    diff = delta * h * c0 * 2.0 * dyn * (-(rx * gwx + ry * gwy)) / (r2 + eta2) \
        * (mass / rho_j)
    diff = np.where(bnd[:, None] | bnd[None, :], wall_delta * diff, diff)  # fluid-wall pairs
    # momentum: pressure and Monaghan viscosity
    p = ref_pressure(rho, RHO0, b)
    pr2 = p / rho**2
    pcoef = mass * (pr2[:, None] + pr2[None, :])
    vr = vx * rx + vy * ry
    mu = h * vr / (r2 + eta2)
    pi_ij = np.where(nb & (vr < 0.0), -alpha * c0 * mu / rhobar, 0.0)
    pi_ij = np.where(bnd[None, :], wall_visc * pi_ij, pi_ij)  # fluid-wall pairs scaled
    apx, apy = -pcoef * gwx, -pcoef * gwy
    avx, avy = -mass * pi_ij * gwx, -mass * pi_ij * gwy
    # laminar viscosity (Lo & Shao 2002): m 4 nu0 r.gradW / ((rho_i + rho_j)(r^2 + eta^2)) v_ij
    nu_ij = np.full((n, n), nu0) if nu_p is None else np.where(
        bnd[None, :], nu_p[:, None], 0.5 * (nu_p[:, None] + nu_p[None, :]))
    lam = np.where(nb, mass * 4.0 * nu_ij * (rx * gwx + ry * gwy) / ((rho_i + rho_j)
                                                                    * (r2 + eta2)), 0.0)
    lam = np.where(bnd[None, :], wall_visc * lam, lam)  # scaled across fluid-wall pairs too
    avx, avy = avx + lam * vx, avy + lam * vy
    # XSPH
    xw = -eps * mass / rhobar * w
    fluid = kind == ph.FLUID
    av_x, av_y = avx.sum(1), avy.sum(1)
    out = {
        "drho": (cont + diff).sum(1),
        "ax": np.where(fluid, apx.sum(1) + av_x + gx, 0.0),
        "ay": np.where(fluid, apy.sum(1) + av_y + gy, 0.0),
        "xu": np.where(fluid, (xw * vx).sum(1), 0.0),
        "xv": np.where(fluid, (xw * vy).sum(1), 0.0),
        "visc_max": np.where(nb, np.abs(mu), 0.0).max(1),
        "power_visc": np.where(fluid, mass * (u * av_x + v * av_y), 0.0),
    }
    sx = np.abs(avx).sum(1)
    sy = np.abs(avy).sum(1)
    scale = {
        "drho": (np.abs(cont) + np.abs(diff)).sum(1),
        "ax": np.abs(apx).sum(1) + sx + abs(gx),
        "ay": np.abs(apy).sum(1) + sy + abs(gy),
        "xu": np.abs(xw * vx).sum(1),
        "xv": np.abs(xw * vy).sum(1),
        "visc_max": out["visc_max"],
        "power_visc": mass * (np.abs(u) * sx + np.abs(v) * sy),
    }
    return out, scale


# --- the code under test, called as Simulation._rates calls it --------------------------------


def search_for(x: np.ndarray, y: np.ndarray, h: float, cell_factor: float = 0.5
               ) -> NeighbourSearch:
    """A cell list of side cell_factor * 2h covering the particles (the solver's: 0.5)."""
    g = CellGrid.covering(float(x.min()), float(x.max()), float(y.min()), float(y.max()),
                          cell_factor * 2.0 * h)
    return NeighbourSearch(g, x.shape[0])


def run_interactions(ns: NeighbourSearch, x, y, u, v, rho, kind, *, kernel: int,
                     delta: float, alpha: float = ALPHA, gx: float = GRAV[0],
                     gy: float = GRAV[1], h: float = H, mass: float = MASS,
                     nu0: float = 0.0, period: float = 0.0, fn=None,
                     wall_visc: float = 1.0, wall_delta: float = 1.0,
                     hydro: tuple[float, float] = (0.0, 0.0),
                     nu_p: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Outputs of interactions on arrays already sorted by ``ns``; outputs start as NaN so that
    an entry the kernel fails to write shows. pr2 and vol are the reference's (the EOS and
    pressure_terms are tested separately), so both sides see the same inputs."""
    fn = ph.interactions if fn is None else fn
    n = x.shape[0]
    pr2 = ref_pressure(rho, RHO0, B) / rho**2
    vol = mass / rho
    out = {k: np.full(n, np.nan) for k in OUTPUTS}
    par = ph.pair_params(mass=mass, h=h, kernel=kernel, c0=C0, alpha=alpha, delta=delta,
                         eps_xsph=EPS_XSPH, nu0=nu0, period_x=period, gx=gx, gy=gy,
                         wall_visc=wall_visc, wall_delta=wall_delta, hydro_x=hydro[0],
                         hydro_y=hydro[1], per_particle_nu=nu_p is not None)
    nu = np.zeros(n) if nu_p is None else nu_p
    fn(ph.PairInputs(x, y, u, v, rho, pr2, vol, kind, nu), par, ns.cells(),
       ph.PairOutputs(out["drho"], out["ax"], out["ay"], out["xu"], out["xv"], out["visc_max"],
                      out["power_visc"], np.zeros((0, 4)), np.full((n, 8), np.nan)))
    return out


def random_set(n: int, seed: int, boundary_frac: float = 0.3):
    """n particles, uniform in a square of side sqrt(n) dx (spacing-like density), velocities
    ~ N(0, 0.5 m/s), densities within +-2 % of rho0, a random subset BOUNDARY."""
    rng = np.random.default_rng(seed)
    side = math.sqrt(n) * DX
    x = rng.uniform(0.0, side, n)
    y = rng.uniform(0.0, side, n)
    u = rng.normal(0.0, 0.5, n)
    v = rng.normal(0.0, 0.5, n)
    rho = RHO0 * (1.0 + rng.uniform(-0.02, 0.02, n))
    kind = np.where(rng.random(n) < boundary_frac, ph.BOUNDARY, ph.FLUID).astype(np.int8)
    return x, y, u, v, rho, kind


def lattice(nx: int, ny: int, dx: float = DX) -> tuple[np.ndarray, np.ndarray]:
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="xy")
    return (i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx


def assert_matches(got: dict, ref: dict, scale: dict, rtol: float = RTOL) -> None:
    for k in OUTPUTS:
        assert np.all(np.isfinite(got[k])), k
        err = np.abs(got[k] - ref[k])
        bound = rtol * scale[k] + 1e-300
        worst = int(np.argmax(err / bound))
        assert np.all(err <= bound), (
            f"{k}[{worst}]: got {got[k][worst]!r}, reference {ref[k][worst]!r}, "
            f"|diff| = {err[worst]:.3g} > {bound[worst]:.3g}")


# --- the references themselves -----------------------------------------------------------------


@pytest.mark.parametrize("kernel", KINDS.values())
def test_reference_kernel_derivative(kernel: int) -> None:
    """ref_dwdr is the derivative of ref_w (central differences, step 1e-6 h: truncation
    ~1e-12 h^2 W''' plus round-off ~eps W / 1e-6 ~ 1e-10 of max|W'|; 1e-7 bounds both), and
    ref_w is continuous at the cubic joint and vanishes at the support edge."""
    r = np.linspace(0.01, 1.99, 397) * H
    r = r[np.abs(r / H - 1.0) > 1e-3]  # the cubic's W'' jumps at q = 1
    step = 1e-6 * H
    fd = (ref_w(kernel, r + step, H) - ref_w(kernel, r - step, H)) / (2.0 * step)
    scale = np.max(np.abs(ref_dwdr(kernel, r, H)))
    np.testing.assert_allclose(fd, ref_dwdr(kernel, r, H), rtol=0, atol=1e-7 * scale)
    assert ref_w(kernel, np.array([2.0 * H]), H)[0] == 0.0
    assert ref_w(kernel, np.array([2.0 * H * (1 - 1e-9)]), H)[0] < 1e-20 / H**2


# --- equation of state -------------------------------------------------------------------------


def test_tait_pressure_and_equation_of_state() -> None:
    """p = B((rho/rho0)^7 - 1). Repeated squaring vs pow: <= ~5 roundings of r^7, so the error
    is bounded by 16 eps B r^7 (absolute: the subtraction of 1 cancels up to all digits near
    rho0, so a relative bound would be meaningless there)."""
    rng = np.random.default_rng(1)
    rho = RHO0 * np.concatenate([1.0 + rng.uniform(-0.05, 0.05, 500), [1.0, 0.9, 1.1, 2.0]])
    p = np.full(rho.shape, np.nan)
    ph.equation_of_state(rho, p, RHO0, B)
    ref = ref_pressure(rho, RHO0, B)
    atol = 16.0 * EPS * B * (rho / RHO0) ** 7
    assert np.all(np.abs(p - ref) <= atol)
    assert p[-4] == 0.0  # rho = rho0 exactly: no pressure
    assert np.all(np.sign(p) == np.sign(rho - RHO0))  # tension below rho0
    for r_, p_ in zip(rho[::50], p[::50], strict=True):
        assert ph.tait_pressure(float(r_), RHO0, B) == p_
    # dp/drho at rho0 is c0^2 (B = c0^2 rho0 / gamma): central difference, e = 1e-4, so the
    # truncation is (gamma-1)(gamma-2)/6 e^2 = 5e-8 relative; round-off ~eps B/(e rho0 c0^2)
    e = 1e-4
    pp = np.empty(2)
    ph.equation_of_state(np.array([RHO0 * (1 + e), RHO0 * (1 - e)]), pp, RHO0, B)
    assert (pp[0] - pp[1]) / (2 * e * RHO0) == pytest.approx(C0 * C0, rel=1e-6)
    assert ph.GAMMA == 7.0


def test_pressure_terms() -> None:
    """p/rho^2 and m/rho: the same IEEE operations, no fast-math: <= 1 ulp (2 eps bound)."""
    rng = np.random.default_rng(2)
    rho = RHO0 * (1.0 + rng.uniform(-0.02, 0.02, 300))
    p = ref_pressure(rho, RHO0, B)
    pr2 = np.full(rho.shape, np.nan)
    vol = np.full(rho.shape, np.nan)
    ph.pressure_terms(rho, p, MASS, pr2, vol)
    np.testing.assert_allclose(pr2, p / rho**2, rtol=2 * EPS, atol=0)
    np.testing.assert_allclose(vol, MASS / rho, rtol=2 * EPS, atol=0)


# --- interactions vs the pair-matrix reference -------------------------------------------------


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
@pytest.mark.parametrize("delta", [0.0, 0.1], ids=["nodelta", "delta"])
# cells of 2h (a 3 x 3 stencil), wider, of h (5 x 5: the solver's) and of 0.6 h (7 x 7)
@pytest.mark.parametrize(("n", "seed", "cell_factor"), [(30, 11, 1.0), (90, 12, 1.37),
                                                        (200, 13, 0.5), (200, 14, 0.3)])
def test_interactions_match_reference(kernel: int, delta: float, n: int, seed: int,
                                      cell_factor: float) -> None:
    """All outputs of every particle to round-off (RTOL of the term magnitudes), fluid and
    boundary (boundary: ax = ay = xu = xv = power = 0 exactly, drho and visc_max computed).
    The reference runs on the *unsorted* arrays and is permuted with the sort's permutation."""
    x0, y0, u0, v0, rho0, kind0 = random_set(n, seed)
    ref, scale = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=kernel, delta=delta)
    x, y, u, v, rho, kind = (a.copy() for a in (x0, y0, u0, v0, rho0, kind0))
    ns = search_for(x, y, H, cell_factor)
    perm = ns.sort(x, y, u, v, rho, kind).copy()
    assert np.any(perm != np.arange(n))  # the sort did reorder
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=delta)
    ref = {k: a[perm] for k, a in ref.items()}
    scale = {k: a[perm] for k, a in scale.items()}
    assert_matches(got, ref, scale)
    bnd = kind == ph.BOUNDARY
    assert 0 < bnd.sum() < n
    for k in ("ax", "ay", "xu", "xv", "power_visc"):
        assert np.all(got[k][bnd] == 0.0), k
    # a boundary particle sees fluid neighbours only: drho and visc_max are computed iff it has
    # one (every boundary particle of these sets does)
    near_fluid = (np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) < 2.0 * H) \
        @ (kind == ph.FLUID) > 0
    assert np.all(near_fluid[bnd])
    assert np.all(got["drho"][bnd] != 0.0) and np.all(got["visc_max"][bnd] > 0.0)
    # a real test: nearly every particle has neighbours, and some pairs approach
    nbr = (scale["drho"] > 0).sum()
    assert nbr >= 0.9 * n and np.abs(got["power_visc"]).max() > 0.0


def check_options_against_reference(seed: int, kernel_name: str = "wendland",
                                    **options) -> tuple[dict, dict, np.ndarray]:
    """The compiled loop with the given options (wall_visc, wall_delta, hydro) on a random set
    against the pair-matrix reference with the same options (delta = 0.1, Wendland unless
    said); returns the reference's outputs and scales and the kinds, in the set's original
    order."""
    x0, y0, u0, v0, rho0, kind0 = random_set(120, seed)
    kernel = KINDS[kernel_name]
    ref, scale = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=kernel, delta=0.1,
                                  **options)
    x, y, u, v, rho, kind = (a.copy() for a in (x0, y0, u0, v0, rho0, kind0))
    ns = search_for(x, y, H, 1.0)
    perm = ns.sort(x, y, u, v, rho, kind).copy()
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1, **options)
    assert_matches(got, {k: a[perm] for k, a in ref.items()},
                   {k: a[perm] for k, a in scale.items()})
    return ref, scale, kind0


@pytest.mark.parametrize("nu0", [0.0, 2e-2])
@pytest.mark.parametrize("wall_visc", [0.0, 0.3])
def test_wall_viscosity_factor_matches_reference(wall_visc: float, nu0: float) -> None:
    """The artificial and laminar viscosity of fluid-wall pairs scaled by wall_visc (0: free
    slip for both), against the pair-matrix reference; it changes the fluid accelerations
    near the walls."""
    ref, _, kind0 = check_options_against_reference(11, wall_visc=wall_visc, nu0=nu0)
    x0, y0, u0, v0, rho0, _ = random_set(120, 11)
    full, _ = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=KINDS["wendland"],
                               delta=0.1, nu0=nu0)
    assert np.max(np.abs(ref["power_visc"] - full["power_visc"])) > 0.0
    if nu0 > 0.0:  # the laminar wall term alone is scaled too, on both kernels' paths
        for name in KINDS:
            lam, _, _ = check_options_against_reference(11, name, wall_visc=wall_visc,
                                                        nu0=nu0, alpha=0.0)
            lam_full, _ = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=KINDS[name],
                                           delta=0.1, nu0=nu0, alpha=0.0)
            assert np.max(np.abs(lam["ax"] - lam_full["ax"])) > 0.0


@pytest.mark.parametrize("name", sorted(KINDS))
@pytest.mark.parametrize("wall_visc", [0.0, 0.3])
def test_per_particle_viscosity_matches_reference(name: str, wall_visc: float) -> None:
    """A per-particle viscosity (the mixing-length closure's, sph.engine.closures) enters the
    laminar term as nu_ij = (nu_i + nu_j) / 2, and nu_i (times wall_visc) across a wall, on both
    kernels' paths, against the pair-matrix reference; a uniform nu_p is the scheme's nu0."""
    x0, y0, u0, v0, rho0, kind0 = random_set(120, 13)
    nu_p0 = np.random.default_rng(5).uniform(0.0, 2e-2, x0.size)
    kernel = KINDS[name]
    ref, scale = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=kernel, delta=0.1,
                                  alpha=0.0, wall_visc=wall_visc, nu_p=nu_p0)
    x, y, u, v, rho, kind = (a.copy() for a in (x0, y0, u0, v0, rho0, kind0))
    ns = search_for(x, y, H, 1.0)
    perm = ns.sort(x, y, u, v, rho, kind).copy()
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1, alpha=0.0,
                           wall_visc=wall_visc, nu_p=nu_p0[perm].copy())
    assert_matches(got, {k: a[perm] for k, a in ref.items()},
                   {k: a[perm] for k, a in scale.items()})
    # the field matters: a uniform viscosity of the same mean gives other accelerations
    flat, _ = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=kernel, delta=0.1,
                               alpha=0.0, wall_visc=wall_visc, nu0=float(nu_p0.mean()))
    assert np.max(np.abs(flat["ax"] - ref["ax"])) > 1e-3 * np.max(scale["ax"])
    uniform = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1, alpha=0.0,
                               wall_visc=wall_visc, nu_p=np.full(x.size, 2e-2))
    same = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1, alpha=0.0,
                            wall_visc=wall_visc, nu0=2e-2)
    # the two are separate compilations of the pair loop: under "reassoc" a compiled and a
    # cached one round differently in the last bit (sph.engine.kernel; findings
    # 2026-12-21-sph-compile-reproducibility), so equal to a few ulp, not bitwise
    for k in OUTPUTS:
        np.testing.assert_allclose(uniform[k], same[k], rtol=1e-13,
                                   atol=1e-13 * float(np.max(np.abs(same[k]))))


@pytest.mark.parametrize("wall_delta", [0.0, 0.3])
def test_wall_density_diffusion_factor_matches_reference(wall_delta: float) -> None:
    """Density diffusion of fluid-wall pairs scaled by wall_delta (default 1), for the
    fluid and the wall particles, against the pair-matrix reference; it changes d rho/dt of
    both kinds near the walls and nothing else."""
    ref, scale, kind0 = check_options_against_reference(12, wall_delta=wall_delta)
    x0, y0, u0, v0, rho0, _ = random_set(120, 12)
    off, _ = ref_interactions(x0, y0, u0, v0, rho0, kind0, kernel=KINDS["wendland"],
                              delta=0.1)
    changed = np.abs(ref["drho"] - off["drho"]) > 1e-9 * scale["drho"]
    bnd = kind0 == ph.BOUNDARY
    assert np.any(changed & bnd) and np.any(changed & ~bnd)
    assert np.array_equal(ref["ax"], off["ax"])


def test_fourtakas_diffusion_matches_reference() -> None:
    """The Fourtakas et al. (2019) form (hydrostatic part taken off, first order in p/B)
    against the pair-matrix reference, with both gravity components non-zero."""
    check_options_against_reference(13, hydro=(RHO0 * GRAV[0] / C0**2, RHO0 * GRAV[1] / C0**2))


def test_fourtakas_diffusion_vanishes_in_water_at_rest() -> None:
    """A column at rest with the linear hydrostatic density rho0 (1 + g (H - y) / c0^2): the
    Fourtakas form gives d rho/dt = 0 everywhere (round-off), the truncated rows at the top
    and bottom included; Molteni's does not (its truncated rows drift: the reason for the
    correction)."""
    x, y = lattice(10, 12)
    n = x.size
    depth = 12 * DX
    g = 9.81
    rho = RHO0 * (1.0 + g * (depth - y) / C0**2)
    kind = np.full(n, ph.FLUID, np.int8)
    u = np.zeros(n)
    v = np.zeros(n)
    ns = search_for(x, y, H)
    ns.sort(x, y, u, v, rho, kind)
    hydro = (0.0, -RHO0 * g / C0**2)
    kw = dict(kernel=WENDLAND_C2, delta=0.1, gx=0.0, gy=-g)
    four = run_interactions(ns, x, y, u, v, rho, kind, hydro=hydro, **kw)
    molt = run_interactions(ns, x, y, u, v, rho, kind, **kw)
    _, scale = ref_interactions(x, y, u, v, rho, kind, gx=0.0, gy=-g, kernel=WENDLAND_C2,
                                delta=0.1)
    assert np.max(np.abs(four["drho"])) <= RTOL * np.max(scale["drho"])
    assert np.max(np.abs(molt["drho"])) > 1e3 * RTOL * np.max(scale["drho"])


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
def test_boundary_boundary_pairs_are_skipped(kernel: int) -> None:
    """Two boundary particles within reach of each other, with different densities and
    velocities, and no fluid nearby: no continuity, no diffusion and no viscous-dt entry between
    them (drho = visc_max = 0 exactly). The same pair with one of them FLUID interacts."""
    x = np.array([0.0, 0.8 * H, 20.0 * H])
    y = np.array([0.0, 0.3 * H, 0.0])
    u = np.array([0.3, -0.2, 0.0])
    v = np.array([0.1, 0.4, 0.0])
    rho = np.array([RHO0, 1.02 * RHO0, RHO0])
    for kinds, interacting in (((ph.BOUNDARY, ph.BOUNDARY), False),
                               ((ph.BOUNDARY, ph.FLUID), True)):
        kind = np.array([*kinds, ph.FLUID], np.int8)
        xs, ys, us, vs, rs = (a.copy() for a in (x, y, u, v, rho))
        ns = search_for(xs, ys, H)
        ns.sort(xs, ys, us, vs, rs, kind)
        got = run_interactions(ns, xs, ys, us, vs, rs, kind, kernel=kernel, delta=0.1)
        pair = xs < 10.0 * H
        assert np.all((got["drho"][pair] != 0.0) == interacting)
        assert np.all((got["visc_max"][pair] > 0.0) == interacting)


def test_interactions_unsorted_arrays_would_be_wrong() -> None:
    """The check above can fail: on arrays *not* sorted by the cell list, neighbours are
    missed and the outputs differ from the reference by far more than RTOL."""
    x, y, u, v, rho, kind = random_set(120, 21)
    ref, scale = ref_interactions(x, y, u, v, rho, kind, kernel=WENDLAND_C2, delta=0.1)
    ns = search_for(x, y, H)
    xs, ys = x.copy(), y.copy()
    ns.sort(xs, ys)  # cell_start of the sorted order, arrays left unsorted
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=WENDLAND_C2, delta=0.1)
    with pytest.raises(AssertionError):
        assert_matches(got, ref, scale)


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
def test_interactions_isolated_and_pair(kernel: int) -> None:
    """A particle with no neighbour gets drho = 0, a = g, no XSPH, visc_max = 0; a head-on pair
    at r = h gets equal and opposite pressure + viscous forces along the line of centres."""
    x = np.array([0.0, 10.0 * H, 10.0 * H + H])
    y = np.array([0.0, 0.0, 0.0])
    u = np.array([1.0, 0.5, -0.5])  # the pair approaches at 1 m/s
    v = np.zeros(3)
    rho = np.array([RHO0, 1.01 * RHO0, 1.01 * RHO0])
    kind = np.zeros(3, np.int8)
    ns = search_for(x, y, H)
    ns.sort(x, y, u, v, rho, kind)
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1)
    lone = int(np.argmin(x))
    assert got["drho"][lone] == 0.0 and got["visc_max"][lone] == 0.0
    assert (got["ax"][lone], got["ay"][lone]) == GRAV
    assert got["xu"][lone] == 0.0 and got["power_visc"][lone] == 0.0
    left, right = (int(i) for i in np.argsort(x)[1:])
    # repulsive pressure and decelerating viscosity: left pushed to -x, right to +x
    assert got["ax"][left] - GRAV[0] < 0.0 < got["ax"][right] - GRAV[0]
    assert got["ax"][left] - GRAV[0] == pytest.approx(-(got["ax"][right] - GRAV[0]), rel=1e-13)
    assert got["ay"][left] == GRAV[1] and got["ay"][right] == GRAV[1]  # no transverse force
    # approaching pair: dissipation, compression (drho > 0), XSPH slows both
    assert got["power_visc"][left] < 0.0 and got["power_visc"][right] < 0.0
    assert got["drho"][left] > 0.0 and got["drho"][right] > 0.0
    assert got["xu"][left] < 0.0 < got["xu"][right]
    # |mu| = h |v_ij . r_ij| / (r^2 + eta^2) = h * 1 m/s * h / (1.01 h^2)
    assert got["visc_max"][left] == pytest.approx(1.0 / 1.01, rel=1e-13)


# --- physical properties -----------------------------------------------------------------------


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
@pytest.mark.parametrize("h_over_dx", [1.3, 1.7])
def test_uniform_lattice_at_rest(kernel: int, h_over_dx: float) -> None:
    """Uniform density and pressure, no motion, full lattice: an interior particle (support
    inside the lattice) feels no pressure gradient, a = g to lattice-symmetry round-off (the
    lattice coordinates (i + 1/2) dx are symmetric only to an ulp, so the pair terms cancel to
    ~k eps of their magnitude; RTOL bounds it), and drho = XSPH = visc_max = 0 exactly (every
    term has a factor v_ij = 0 or rho_j - rho_i = 0). Edge particles are pushed outwards
    (pressure is repulsive)."""
    h = h_over_dx * DX
    x, y = lattice(16, 14)
    n = x.size
    u = np.zeros(n)
    v = np.zeros(n)
    rho = np.full(n, 1.01 * RHO0)
    kind = np.zeros(n, np.int8)
    ns = search_for(x, y, h)
    ns.sort(x, y, u, v, rho, kind)
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1, h=h)
    _, scale = ref_interactions(x, y, u, v, rho, kind, kernel=kernel, delta=0.1, h=h)
    for k in ("drho", "xu", "xv", "visc_max", "power_visc"):
        assert np.all(got[k] == 0.0), k
    margin = 2.0 * h
    inner = ((x > x.min() + margin) & (x < x.max() - margin) & (y > y.min() + margin)
             & (y < y.max() - margin))
    assert inner.sum() >= 20
    for k, g in (("ax", GRAV[0]), ("ay", GRAV[1])):
        assert np.all(np.abs(got[k][inner] - g) <= RTOL * scale[k][inner]), k
    # the pressure terms are large (so the cancellation is a real test): |sum| >> |g|
    assert np.all(scale["ax"][inner] > 10.0 * abs(GRAV[1]))
    left = x == x.min()
    right = x == x.max()
    assert np.all(got["ax"][left] < GRAV[0]) and np.all(got["ax"][right] > GRAV[0])


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
@pytest.mark.parametrize("seed", [31, 32])
def test_momentum_conservation_fluid_only(kernel: int, seed: int) -> None:
    """Fluid-only set: the pressure and viscous pair forces are antisymmetric (r_ij odd,
    everything else symmetric in i, j), so sum_i m (a_i - g) = 0, and so is the XSPH momentum
    sum_i m xu_i (m/rhobar W symmetric, v_ij odd). Bound: each a_i carries round-off
    ~k eps of its term magnitudes, so the total is bounded by RTOL times their sum."""
    x, y, u, v, rho, kind = random_set(150, seed, boundary_frac=0.0)
    ns = search_for(x, y, H)
    ns.sort(x, y, u, v, rho, kind)
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1)
    _, scale = ref_interactions(x, y, u, v, rho, kind, kernel=kernel, delta=0.1)
    for k, g in (("ax", GRAV[0]), ("ay", GRAV[1])):
        total = MASS * np.sum(got[k] - g)
        assert abs(total) <= RTOL * MASS * scale[k].sum(), k
        assert np.abs(got[k] - g).sum() > 1e3 * RTOL * scale[k].sum()  # not trivially 0
    for k in ("xu", "xv"):
        assert abs(MASS * got[k].sum()) <= RTOL * MASS * scale[k].sum(), k
    # viscosity only dissipates: the total viscous power sum_pairs m^2 alpha c0 h
    # (v_ij.r_ij)^2 / ((r^2 + eta^2) rhobar) F is <= 0 (per particle it may have either sign)
    assert got["power_visc"].sum() < 0.0


def test_momentum_not_conserved_with_boundary() -> None:
    """The momentum check can fail: boundary particles exert forces but feel none, so with a
    boundary subset sum_i m (a_i - g) over the fluid is far from zero."""
    x, y, u, v, rho, kind = random_set(150, 31, boundary_frac=0.3)
    ns = search_for(x, y, H)
    ns.sort(x, y, u, v, rho, kind)
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=WENDLAND_C2, delta=0.1)
    _, scale = ref_interactions(x, y, u, v, rho, kind, kernel=WENDLAND_C2, delta=0.1)
    f = kind == ph.FLUID
    assert abs(MASS * np.sum(got["ax"][f] - GRAV[0])) > 1e3 * RTOL * MASS * scale["ax"].sum()


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
def test_density_diffusion_conserves_volume_weighted_sum(kernel: int) -> None:
    """With all velocities zero, drho is the diffusion term alone,
    D_i = 2 delta h c0 sum_j (rho_j - rho_i) psi_ij V_j with psi_ij = -r^2 F/(r^2 + eta^2)
    symmetric and >= 0, V_j = m/rho_j. Then sum_i V_i D_i = 2 delta h c0 sum_ij V_i V_j
    (rho_j - rho_i) psi_ij = 0 (antisymmetric summand), for any set, boundary included;
    the plain sum_i D_i is not zero (so that is not asserted; it is checked to be nonzero
    to show the weighting matters). The term is diffusive: a denser particle loses density
    and its neighbours gain it."""
    x, y, _, _, rho, kind = random_set(120, 41)
    n = x.size
    u = np.zeros(n)
    v = np.zeros(n)
    ns = search_for(x, y, H)
    ns.sort(x, y, u, v, rho, kind)
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1)
    _, scale = ref_interactions(x, y, u, v, rho, kind, kernel=kernel, delta=0.1)
    d = got["drho"]
    vol = MASS / rho
    assert abs(np.sum(vol * d)) <= RTOL * np.sum(vol * scale["drho"])
    assert abs(np.sum(d)) > 1e3 * RTOL * np.sum(scale["drho"])
    off = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.0)
    assert np.all(off["drho"] == 0.0)
    # diffusion sign: raise the density of one particle that has neighbours
    rho2 = np.full(n, RHO0)
    i = int(np.argmax(scale["drho"] > 0))
    rho2[i] = 1.01 * RHO0
    got2 = run_interactions(ns, x, y, u, v, rho2, kind, kernel=kernel, delta=0.1)
    nbr = np.hypot(x - x[i], y - y[i]) < 2.0 * H
    nbr[i] = False
    if kind[i] == ph.BOUNDARY:  # boundary-boundary pairs are skipped
        nbr &= kind != ph.BOUNDARY
    assert nbr.any()
    assert got2["drho"][i] < 0.0 and np.all(got2["drho"][nbr] > 0.0)
    assert np.all(got2["drho"][~nbr & (np.arange(n) != i)] == 0.0)


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
def test_viscosity_only_on_approaching_pairs(kernel: int) -> None:
    """rho = rho0 exactly (p = 0) and g = 0, so a is the viscous acceleration alone. Flipping
    every velocity turns approaching pairs into receding ones and back: with the switch,
    a(v) - a(-v) is the *unswitched* viscous sum over all pairs and a(v) + a(-v) the sum over
    approaching minus receding pairs (both from the reference, RTOL). Without the switch
    a(v) = -a(-v) would hold instead, which is checked to be false. Odd outputs flip sign
    and even ones stay, exactly (IEEE rounding is sign-symmetric; same compiled code)."""
    x, y, u, v, _, _ = random_set(120, 51, boundary_frac=0.0)
    n = x.size
    rho = np.full(n, RHO0)
    kind = np.zeros(n, np.int8)
    ns = search_for(x, y, H)
    ns.sort(x, y, u, v, rho, kind)
    kw = {"kernel": kernel, "delta": 0.1, "gx": 0.0, "gy": 0.0}
    fwd = run_interactions(ns, x, y, u, v, rho, kind, **kw)
    bwd = run_interactions(ns, x, y, -u, -v, rho, kind, **kw)
    # the unswitched viscous sum from pair matrices
    rx = x[:, None] - x[None, :]
    ry = y[:, None] - y[None, :]
    r2 = rx * rx + ry * ry
    nb = (r2 < 4.0 * H * H) & ~np.eye(n, dtype=bool)
    r = np.sqrt(np.where(nb, r2, 1.0))
    fgrad = np.where(nb, ref_dwdr(kernel, r, H) / r, 0.0)
    vr = (u[:, None] - u[None, :]) * rx + (v[:, None] - v[None, :]) * ry
    mu = H * vr / (r2 + 0.01 * H * H)
    # a_visc_i = -sum m Pi_ij grad_i W, Pi_ij = -alpha c0 mu / rhobar (rhobar = rho0)
    term = MASS * ALPHA * C0 * mu / RHO0 * fgrad
    app = nb & (vr < 0.0)
    for k, rc in (("ax", rx), ("ay", ry)):
        t = term * rc
        mag = np.abs(t).sum(1)
        assert np.all(np.abs((fwd[k] - bwd[k]) - t.sum(1)) <= RTOL * mag), k
        signed = np.where(app, t, -t).sum(1)
        assert np.all(np.abs((fwd[k] + bwd[k]) - signed) <= RTOL * mag), k
        assert np.max(np.abs(fwd[k] + bwd[k])) > 1e3 * RTOL * mag.max()  # switch matters
    assert np.array_equal(fwd["visc_max"], bwd["visc_max"])
    for k in ("xu", "xv", "drho"):  # rho = rho0: no diffusion, drho is odd in v
        assert np.array_equal(fwd[k], -bwd[k]), k


@pytest.mark.parametrize("kernel", KINDS.values(), ids=KINDS.keys())
def test_receding_pair_has_no_viscosity(kernel: int) -> None:
    """Two particles at p = 0 moving apart: no force at all (a = g, power = 0); moving
    together: equal and opposite decelerating forces."""
    x = np.array([0.0, 0.9 * H])
    y = np.array([0.0, 0.4 * H])
    rho = np.full(2, RHO0)
    kind = np.zeros(2, np.int8)
    u0 = np.array([-0.3, 0.2])
    v0 = np.array([0.1, 0.4])  # v_ij . r_ij = (-0.5)(-0.9 H) + (-0.3)(-0.4 H) > 0: receding
    ns = search_for(x, y, H)
    ns.sort(x, y, u0, v0, rho, kind)
    rec = run_interactions(ns, x, y, u0, v0, rho, kind, kernel=kernel, delta=0.0)
    assert np.all(rec["ax"] == GRAV[0]) and np.all(rec["ay"] == GRAV[1])
    assert np.all(rec["power_visc"] == 0.0) and np.all(rec["visc_max"] > 0.0)
    app = run_interactions(ns, x, y, -u0, -v0, rho, kind, kernel=kernel, delta=0.0)
    fx = MASS * (app["ax"] - GRAV[0])
    fy = MASS * (app["ay"] - GRAV[1])
    assert fx[0] == pytest.approx(-fx[1], rel=1e-13) and fy[0] == pytest.approx(-fy[1], rel=1e-13)
    assert np.sum(app["power_visc"]) < 0.0
    # the force is along r_ij and opposes the approach of the pair
    du, dv = -u0[0] + u0[1], -v0[0] + v0[1]  # v_0 - v_1 in the approaching run
    assert fx[0] * du + fy[0] * dv < 0.0
    assert fx[0] * (y[0] - y[1]) - fy[0] * (x[0] - x[1]) == pytest.approx(0.0, abs=1e-12 * abs(
        fx[0] * H))


# --- plain-Python path, a whole run ------------------------------------------------------------

_RUN_SCRIPT = """
import json
import numpy as np
from sph.engine import physics
from sph.engine.particles import Particles, box_walls, fluid_block
from sph.engine.simulation import Domain, Scheme, Simulation


def tank():
    dx, g, depth = 0.05, 9.81, 0.3
    s = Scheme(dx=dx, c0=25.0, alpha=0.02, delta=0.1, gravity=(0.0, -g))
    fluid = fluid_block(0.0, 0.0, 0.4, depth, dx, s.rho0, s.c0, g)
    fluid.u[:] = 0.05 * np.sin(7.0 * fluid.x)  # a little motion, so every term is exercised
    fluid.v[:] = 0.05 * np.cos(5.0 * fluid.y)
    walls = box_walls(0.0, 0.4, 0.0, 0.5, dx, s.rho0, s.c0, g, layers=3,
                      surface=lambda x: np.full_like(x, depth))
    p = Particles.concat(fluid, walls)
    x0 = {i: (a, b) for i, a, b in zip(p.ids.tolist(), p.x.tolist(), p.y.tolist())}
    rho_init = dict(zip(p.ids.tolist(), p.rho.tolist()))
    dom = Domain(xmin=-0.5 * dx, xmax=0.4 + 0.5 * dx, ymin=-0.5 * dx, ymax=1.0,
                 bottom=-0.5 * dx)
    sim = Simulation(p, s, dom)  # n < PAIR_BLOCK: one work item, thread count irrelevant
    st = sim.run(0.011)
    o = np.argsort(sim.p.ids)
    q = sim.p
    return {"kernel": type(physics.interactions).__name__, "n_steps": st.n_steps, "t": sim.t,
            "n_fluid": q.n_fluid, "ids": q.ids[o].tolist(), "x": q.x[o].tolist(),
            "y": q.y[o].tolist(), "u": q.u[o].tolist(), "v": q.v[o].tolist(),
            "rho": q.rho[o].tolist(), "x0": [x0[i][0] for i in q.ids[o].tolist()],
            "y0": [x0[i][1] for i in q.ids[o].tolist()],
            "rho_init": [rho_init[i] for i in q.ids[o].tolist()]}


if __name__ == "__main__":
    print(json.dumps(tank()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernels")
def test_disable_jit_tank_run_matches(plain_and_jit) -> None:
    """A ~20-step run of a small hydrostatic tank (48 fluid, ~100 wall particles, a small
    velocity field so that viscosity, XSPH and continuity all act) as plain Python
    (NUMBA_DISABLE_JIT=1) and compiled: same steps, positions, velocities and densities to
    round-off. The compiled pair loop uses fast-math (reassociation, FMA, reciprocals), so
    each rate differs by ~1e-15 relative of its term magnitudes; over 20 leapfrog steps (stable,
    CFL-limited: no exponential growth) that stays ~1e-15..1e-14 relative (observed: 3e-17 m in
    y, 2e-16 m/s in v, 0 in rho). Bounds: 1e-11 of dx for positions, of the largest density
    change for densities and of the largest speed for velocities: >= 1e3 above the observed
    differences, and far below the motion itself (checked: particles move ~1e-2 dx, densities
    change by ~2 kg/m^3), so a real discrepancy (a branch, term or sort order that differs
    between the two paths) fails."""
    plain, jit = plain_and_jit(_RUN_SCRIPT, "tank")
    assert plain["kernel"] == "function" and jit["kernel"] != "function"
    assert plain["n_steps"] == jit["n_steps"] and 15 <= jit["n_steps"] <= 30
    assert plain["t"] == pytest.approx(jit["t"], rel=1e-12)
    assert plain["ids"] == jit["ids"] and jit["n_fluid"] == 48
    dx = 0.05
    a = {k: np.asarray(plain[k]) for k in ("x", "y", "u", "v", "rho")}
    b = {k: np.asarray(jit[k]) for k in ("x", "y", "u", "v", "rho", "x0", "y0", "rho_init")}
    moved = np.hypot(b["x"] - b["x0"], b["y"] - b["y0"])
    assert moved.max() > 1e-3 * dx
    np.testing.assert_allclose(a["x"], b["x"], rtol=0, atol=1e-11 * dx)
    np.testing.assert_allclose(a["y"], b["y"], rtol=0, atol=1e-11 * dx)
    drho = np.abs(b["rho"] - b["rho_init"]).max()
    assert drho > 0.0
    np.testing.assert_allclose(a["rho"], b["rho"], rtol=0, atol=1e-11 * drho)
    vmax = np.hypot(b["u"], b["v"]).max()
    np.testing.assert_allclose(a["u"], b["u"], rtol=0, atol=1e-11 * vmax)
    np.testing.assert_allclose(a["v"], b["v"], rtol=0, atol=1e-11 * vmax)


@pytest.mark.parametrize("kernel", [WENDLAND_C2, CUBIC_SPLINE])
def test_interactions_laminar_viscosity_and_periodic_x(kernel: int) -> None:
    # laminar viscosity on, x periodic: particles near x = 0 and x = L interact through the
    # nearest image. The grid tiles the period exactly (as Simulation builds it for a periodic
    # domain); same round-off yardstick as the other comparisons.
    x, y, u, v, rho, kind = random_set(120, seed=41)
    period = float(x.max()) + 0.5 * DX  # the images of the edge particles are within reach
    ncx = int(period // (2.0 * H))
    assert ncx >= 3
    g0 = CellGrid.covering(0.0, period, float(y.min()), float(y.max()), 2.0 * H)
    ns = NeighbourSearch(CellGrid(0.0, g0.ymin, period / ncx, ncx, g0.ncy), x.shape[0])
    ref, scale = ref_interactions(x, y, u, v, rho, kind, kernel=kernel, delta=0.1, nu0=1e-3,
                                  period=period)
    perm = ns.sort(x, y, u, v, rho, kind).copy()
    got = run_interactions(ns, x, y, u, v, rho, kind, kernel=kernel, delta=0.1, nu0=1e-3,
                           period=period)
    for key in OUTPUTS:
        np.testing.assert_allclose(got[key], ref[key][perm], rtol=0,
                                   atol=1e-10 * float(np.max(scale[key])) + 1e-300)
    # the periodic images matter: without them the answer differs
    ref_open, _ = ref_interactions(*(a[np.argsort(perm)] for a in (x, y, u, v, rho, kind)),
                                   kernel=kernel, delta=0.1, nu0=1e-3)
    assert not np.allclose(ref_open["ax"][perm], got["ax"])


# --- one compiled pair loop --------------------------------------------------------------------


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="counts compiled signatures")
def test_every_closure_runs_the_one_compiled_pair_loop() -> None:
    """The flume with each closure (a few steps at 4 particles per y1) and this module's
    brute-force checks call the pair loop with one argument type: the closures differ in
    :class:`sph.engine.physics.PairParams`' values, not its types. Each further compiled copy
    costs 45-55 s of compile on this machine kind (measured cold), which the default test run
    paid five times before."""
    from reference.scene import SPH_VISCOSITIES
    from sph.engine.simulation import Simulation
    from sph.scenarios.flume import Flume

    for viscosity in SPH_VISCOSITIES:
        setup = Flume(y1=0.1, v1=4.0 * math.sqrt(9.81 * 0.1), dx=0.1 / 4,
                      viscosity=viscosity).build()
        sim = Simulation(setup.particles, setup.scheme, setup.domain,
                         boundaries=[setup.open_boundaries], eddy=setup.eddy)
        sim.run(3 * sim._dt())
        assert sim.stats.n_steps >= 2, viscosity
    assert len(ph.interactions.signatures) == 1, ph.interactions.signatures
