"""Brute-force NumPy checks of the loop kernels of :mod:`reference.swe1d.kernels`.

Every loop kernel is compared with an independent, vectorised NumPy re-implementation written
from the mathematical definition in the docstrings (one-sided MacCormack stages, Davis' TVD term
on (eta, q) or on the Roe waves, point-implicit Manning friction, ghost-cell boundary states),
on small random states with two ghost cells per side (interior cells 2 .. n-3).

Tolerances. The kernels and the references evaluate the same formulas, but in a different order
(NumPy slices vs. scalar loops, ``np.linalg.solve`` vs. closed-form Roe strengths, cbrt vs. pow)
and the kernels are compiled with LLVM fast-math (reassociation, FMA contraction, reciprocal
division), so results differ by a few ulp of the largest *summand* of each expression, not of
the result. Hence ``RTOL = 1e-12`` (about 4500 eps) is applied relative to the result *and*,
as an absolute floor, to the size of the terms that are summed (``scale``). A wrong index, sign,
coefficient or average shows up at >= 1e-3 relative on these O(1) random states, nine orders of
magnitude above the tolerance.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

from reference.swe1d import kernels as k

G = 9.81
EPS = float(np.finfo(np.float64).eps)
RTOL = 1.0e-12  # round-off bound, see the module docstring
ROOT = Path(__file__).resolve().parents[2]
SENTINEL = 12345.0  # value put in outputs a kernel must not write
SEEDS = range(6)
SWEEPS = [True, False]
COURANTS = [0.2, 0.6, 0.95]  # target max Courant number; interface values span all tvd_c branches
NU_FLOORS = [0.0, 0.3, 0.8]
prop = settings(deadline=None, max_examples=300)


# --- helpers -----------------------------------------------------------------------------------


def assert_roundoff(actual, expected, scale, rtol: float = RTOL) -> None:
    """|actual - expected| <= rtol (|expected| + scale), scale = size of the summed terms."""
    np.testing.assert_allclose(actual, expected, rtol=rtol, atol=rtol * scale)


def random_state(rng: np.random.Generator, n: int | None = None):
    """Random (h, q, z) with ghosts: h in [0.05, 2] m, q in [-2, 2] m^2/s, z in [-0.5, 0.5] m."""
    n = int(rng.integers(12, 41)) if n is None else n
    h = rng.uniform(0.05, 2.0, n)
    q = rng.uniform(-2.0, 2.0, n)
    z = rng.uniform(-0.5, 0.5, n)
    return h, q, z


def speeds(h, q):
    return np.abs(q / h) + np.sqrt(G * h)


def dtdx_for(h, q, courant: float) -> float:
    """dt/dx of the adaptive step at max Courant number ``courant`` (as in advance)."""
    return courant / float(np.max(speeds(h, q)))


# one-sided differences and two-cell means, evaluated on the interior cells 2 .. n-3
def d_fwd(a):
    return a[3:-1] - a[2:-2]  # a_{i+1} - a_i


def d_bwd(a):
    return a[2:-2] - a[1:-3]  # a_i - a_{i-1}


def m_fwd(a):
    return 0.5 * (a[3:-1] + a[2:-2])


def m_bwd(a):
    return 0.5 * (a[2:-2] + a[1:-3])


def ref_stage(h, q, z, dtdx: float, forward: bool):
    """One-sided stage U - dt/dx (D F(U) + S(U)), F = (q, q^2/h + g h^2/2),
    S = (0, g hbar D z): the well-balanced bed source with the two-cell mean depth."""
    d, m = (d_fwd, m_fwd) if forward else (d_bwd, m_bwd)
    flux = q * q / h + 0.5 * G * h * h
    h1 = h[2:-2] - dtdx * d(q)
    q1 = q[2:-2] - dtdx * (d(flux) + G * m(h) * d(z))
    return h1, q1


def stage_scales(h, q, z, dtdx: float):
    """Sizes of the terms summed in a stage (for the absolute round-off floor)."""
    flux = np.abs(q * q / h) + 0.5 * G * h * h
    sh = np.max(h) + 2.0 * dtdx * np.max(np.abs(q))
    sq = np.max(np.abs(q)) + dtdx * (2.0 * np.max(flux) + G * np.max(h) * np.ptp(z))
    return sh, sq


def ref_tvd_c(cr):
    """C(Cr) = Cr (1 - Cr) for Cr <= 1/2, else min(1/4, (1 - Cr^2)/2)."""
    cr = np.asarray(cr, dtype=float)
    return np.where(cr <= 0.5, cr * (1.0 - cr), np.minimum(0.25, 0.5 * (1.0 - cr * cr)))


def ref_davis_g(r, c):
    """G(r) = C/2 (1 - phi(r)), phi(r) = max(0, min(2 r, 1))."""
    return 0.5 * c * (1.0 - np.clip(2.0 * np.asarray(r, dtype=float), 0.0, 1.0))


def ref_tvd_componentwise(h, q, z, dtdx: float):
    """Interfaces i+1/2, i = 1 .. n-3: D = [G(r+_i) + G(r-_{i+1})] dU_{i+1/2}, dU on (eta, q)."""
    n = h.size
    du = np.stack([np.diff(h + z), np.diff(q)])  # dU[:, k] is the jump at k+1/2
    i = np.arange(1, n - 2)
    norm = np.sum(du[:, i] ** 2, axis=0)
    r_plus = np.sum(du[:, i - 1] * du[:, i], axis=0) / norm
    r_minus = np.sum(du[:, i] * du[:, i + 1], axis=0) / norm
    u = q / h
    cr = (np.abs(0.5 * (u[i] + u[i + 1])) + np.sqrt(G * 0.5 * (h[i] + h[i + 1]))) * dtdx
    c = ref_tvd_c(cr)
    gsum = ref_davis_g(r_plus, c) + ref_davis_g(r_minus, c)
    return gsum * du[0, i], gsum * du[1, i], cr


def ref_roe(h, q, z):
    """Roe waves at every interface k+1/2 (k = 0 .. n-2): strengths alpha (n-1, 2) solving
    R alpha = (d eta, dq) with R = [[1, 1], [u~ - c~, u~ + c~]], and eigenvalues (n-1, 2)."""
    sh = np.sqrt(h)
    u = q / h
    ut = (sh[:-1] * u[:-1] + sh[1:] * u[1:]) / (sh[:-1] + sh[1:])
    ct = np.sqrt(G * 0.5 * (h[:-1] + h[1:]))
    lam = np.stack([ut - ct, ut + ct], axis=-1)
    rmat = np.empty((h.size - 1, 2, 2))
    rmat[:, 0, :] = 1.0
    rmat[:, 1, :] = lam
    rhs = np.stack([np.diff(h + z), np.diff(q)], axis=-1)
    alpha = np.linalg.solve(rmat, rhs[..., None])[..., 0]
    return alpha, lam


def ref_tvd_characteristic(h, q, z, dtdx: float, nu_floor: float):
    """D_{i+1/2} = sum_k [G(r+_k) + G(r-_k)] alpha_k e_k, C at max(|lambda_k| dt/dx, nu_floor)."""
    n = h.size
    alpha, lam = ref_roe(h, q, z)
    i = np.arange(1, n - 2)
    a0 = alpha[i]
    c = ref_tvd_c(np.maximum(np.abs(lam[i]) * dtdx, nu_floor))
    gk = ref_davis_g(alpha[i - 1] / a0, c) + ref_davis_g(alpha[i + 1] / a0, c)
    w = gk * a0
    return w.sum(axis=1), (w * lam[i]).sum(axis=1), alpha, lam


def ref_rating(kind: int, h, zb: float, p0: float, p1: float):
    """Weir: Cd 2/3 sqrt(2g) max(h + z - crest, 0)^1.5; gate: Cd a sqrt(2 g h)."""
    if kind == k.WEIR:
        head = max(h + zb - p0, 0.0)
        return p1 * 2.0 / 3.0 * math.sqrt(2.0 * G) * head**1.5
    return p1 * p0 * math.sqrt(2.0 * G * h)


def invariant(h: float, q: float, s: float) -> float:
    """Riemann invariant u + s 2 sqrt(g h) (s = +1 leaves through the right, -1 the left)."""
    return q / h + s * 2.0 * math.sqrt(G * h)


# --- pointwise functions -----------------------------------------------------------------------


@pytest.mark.parametrize("cr0", [0.5, 1.0 / math.sqrt(2.0)])
def test_tvd_c_is_continuous_at_branch_switches(cr0: float) -> None:
    # C is Lipschitz with constant <= 1.5 on (0, 1]; a jump at a switch would be >= 1e-2.
    d = 1.0e-7
    c0 = k.tvd_c(cr0)
    assert c0 == pytest.approx(0.25, abs=4 * EPS)
    for cr in (cr0 - d, cr0 + d):
        assert abs(k.tvd_c(cr) - c0) <= 1.5 * d + 4 * EPS


@prop
@given(st.floats(min_value=0.0, max_value=1.0, exclude_min=True))
def test_tvd_c_definition_and_stability(cr: float) -> None:
    c = k.tvd_c(cr)
    # the documented formula; a few eps for the fast-math contraction of 1 - Cr^2
    assert c == pytest.approx(float(ref_tvd_c(cr)), rel=4 * EPS, abs=4 * EPS)
    assert c >= 0.0
    # von Neumann stability at the grid frequency: Cr^2 + 2 C <= 1 (4 eps of round-off) ...
    assert cr * cr + 2.0 * c <= 1.0 + 4 * EPS
    # ... and above 1/sqrt(2) C is the largest stable value, Cr^2 + 2 C = 1
    if cr > 1.0 / math.sqrt(2.0):
        assert cr * cr + 2.0 * c == pytest.approx(1.0, abs=4 * EPS)


@prop
@given(st.floats(min_value=-1e6, max_value=1e6), st.floats(min_value=0.0, max_value=0.25))
def test_davis_g_definition(r: float, c: float) -> None:
    got = k.davis_g(r, c)
    # 0.5 c (1 - phi) has two roundings in either order: 2 eps relative
    assert got == pytest.approx(float(ref_davis_g(r, c)), rel=2 * EPS, abs=1e-300)
    if r <= 0.0:
        assert got == 0.5 * c  # limiter fully on (extremum): phi = 0
    if r >= 0.5:
        assert got == 0.0  # smooth region: no dissipation


@prop
@given(st.floats(min_value=0.05, max_value=2.0), st.floats(min_value=-2.0, max_value=2.0),
       st.floats(min_value=0.0, max_value=0.05), st.floats(min_value=1e-4, max_value=1.0))
def test_friction_factor_solves_point_implicit_manning(h: float, q: float, n: float,
                                                        dt: float) -> None:
    f = k.friction_factor(h, q, n, G, dt)
    # h^(7/3) via cbrt instead of pow; with afn fast-math pow is good to a few ulp -> 1e-12
    ref = 1.0 + dt * G * n * n * abs(q) / (h * h * np.cbrt(h))
    assert f == pytest.approx(ref, rel=RTOL)
    assert k.friction_factor(h, -q, n, G, dt) == f
    # q_new = q / f solves q_new = q - dt g n^2 |q| q_new / h^(7/3) (implicit in q_new)
    q_new = q / f
    resid = q_new - q + dt * G * n * n * abs(q) * q_new / (h * h * np.cbrt(h))
    assert abs(resid) <= RTOL * (abs(q) + abs(q) * (f - 1.0))


def cell_arrays(h: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sqrt(h) and u = q/h per cell, as max_speed hands them to the other kernels."""
    return np.sqrt(h), q / h


# --- predictor / corrector ---------------------------------------------------------------------


@pytest.mark.parametrize("courant", COURANTS)
@pytest.mark.parametrize("forward", SWEEPS)
@pytest.mark.parametrize("seed", SEEDS)
def test_predictor(seed: int, forward: bool, courant: float) -> None:
    rng = np.random.default_rng([1, seed])
    h, q, z = random_state(rng)
    dtdx = dtdx_for(h, q, courant)
    inputs = (h.copy(), q.copy(), z.copy())
    hp = np.full_like(h, SENTINEL)
    qp = np.full_like(h, SENTINEL)
    k.predictor(h, q, z, cell_arrays(h, q)[1], hp, qp, dtdx, G, forward)
    h1, q1 = ref_stage(h, q, z, dtdx, forward)
    sh, sq = stage_scales(h, q, z, dtdx)
    assert_roundoff(hp[2:-2], h1, sh)
    assert_roundoff(qp[2:-2], q1, sq)
    assert np.all(hp[[0, 1, -2, -1]] == SENTINEL) and np.all(qp[[0, 1, -2, -1]] == SENTINEL)
    for a, b in zip((h, q, z), inputs, strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("courant", COURANTS)
@pytest.mark.parametrize("forward", SWEEPS)
@pytest.mark.parametrize("seed", SEEDS)
def test_corrector(seed: int, forward: bool, courant: float) -> None:
    rng = np.random.default_rng([2, seed])
    h, q, z = random_state(rng)
    n = h.size
    # any predicted state, ghosts included (in advance they come from apply_boundary)
    hp = rng.uniform(0.05, 2.0, n)
    qp = rng.uniform(-2.0, 2.0, n)
    dtdx = dtdx_for(hp, qp, courant)
    # TVD interface terms D_{i+1/2} in dh[i]; the corrector adds D_{i+1/2} - D_{i-1/2}
    dh = rng.uniform(-0.1, 0.1, n)
    dq = rng.uniform(-0.1, 0.1, n)
    hn, qn = h.copy(), q.copy()  # updated in place
    k.corrector(hn, qn, z, hp, qp, np.zeros(n), dh, dq, dtdx, G, forward)
    # U^c = U^n - dt/dx (D F(U^p) + S(U^p)) with the difference opposite to the predictor's,
    # U^{n+1} = (U^p + U^c)/2 + D_{i+1/2} - D_{i-1/2}
    hc, qc = ref_stage(hp, qp, z, dtdx, not forward)
    hc += h[2:-2] - hp[2:-2]
    qc += q[2:-2] - qp[2:-2]
    sh, sq = stage_scales(hp, qp, z, dtdx)
    sh += np.max(h)
    sq += np.max(np.abs(q))
    assert_roundoff(hn[2:-2], 0.5 * (hp[2:-2] + hc) + (dh[2:-2] - dh[1:-3]), sh)
    assert_roundoff(qn[2:-2], 0.5 * (qp[2:-2] + qc) + (dq[2:-2] - dq[1:-3]), sq)
    # ghosts untouched
    np.testing.assert_array_equal(hn[[0, 1, -2, -1]], h[[0, 1, -2, -1]])
    np.testing.assert_array_equal(qn[[0, 1, -2, -1]], q[[0, 1, -2, -1]])


@pytest.mark.parametrize("seed", SEEDS)
def test_corrector_tvd_term_is_conservative(seed: int) -> None:
    # with a still predicted state equal to U^n, only D changes U: the interior total changes
    # by the two outermost interface terms (telescoping sum), to round-off
    rng = np.random.default_rng([7, seed])
    n = int(rng.integers(12, 41))
    h = rng.uniform(0.5, 1.0, n)
    q = np.zeros(n)
    z = 1.0 - h  # lake at rest: the stages alone change nothing
    dh, dq = rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n)
    hn, qn = h.copy(), q.copy()
    k.corrector(hn, qn, z, h.copy(), q.copy(), np.zeros(n), dh, dq, 0.3, G, True)
    assert np.sum(hn - h) == pytest.approx(dh[n - 3] - dh[1], abs=RTOL * n * 8.0)
    assert np.sum(qn - q) == pytest.approx(dq[n - 3] - dq[1], abs=RTOL * n * 8.0)


@pytest.mark.parametrize("forward", SWEEPS)
def test_stages_keep_lake_at_rest(forward: bool) -> None:
    # The bed source cancels the hydrostatic flux difference (module docstring): over a rough
    # random bed with eta = const and q = 0 both stages return the rest state. The residual is
    # the round-off of g hbar (dh + dz) ~ g h eps, times dt/dx.
    rng = np.random.default_rng(3)
    n = 30
    z = rng.uniform(-0.5, 0.5, n)
    h = 1.0 - z
    q = np.zeros(n)
    hp, qp = np.zeros(n), np.zeros(n)
    hp[:] = h
    k.predictor(h, q, z, cell_arrays(h, q)[1], hp, qp, 0.3, G, forward)
    hn, qn = h.copy(), q.copy()
    k.corrector(hn, qn, z, hp, qp, np.zeros(n), np.zeros(n), np.zeros(n), 0.3, G, forward)
    tol = 100 * EPS * G * np.max(h)
    assert np.max(np.abs(qp[2:-2])) <= tol and np.max(np.abs(qn[2:-2])) <= tol
    # h is untouched up to the rounding of the fast-math reassociated (h^p + h - 0)/2: 2 ulp
    np.testing.assert_allclose(hn[2:-2], h[2:-2], rtol=2 * EPS, atol=0.0)


# --- TVD terms ---------------------------------------------------------------------------------


@pytest.mark.parametrize("courant", COURANTS)
@pytest.mark.parametrize("seed", SEEDS)
def test_tvd_fluxes_componentwise(seed: int, courant: float) -> None:
    rng = np.random.default_rng([4, seed])
    h, q, z = random_state(rng)
    dtdx = dtdx_for(h, q, courant)
    dh = np.full_like(h, SENTINEL)
    dq = np.full_like(h, SENTINEL)
    k.tvd_fluxes(h, q, z, *cell_arrays(h, q), dh, dq, dtdx, G)
    ref_h, ref_q, _ = ref_tvd_componentwise(h, q, z, dtdx)
    # |D| <= 2 * C/2 * |dU| <= 0.25 |dU|; errors are a few ulp of the jumps
    scale = np.max(np.abs(np.diff(h + z))) + np.max(np.abs(np.diff(q)))
    assert_roundoff(dh[1:-2], ref_h, scale)
    assert_roundoff(dq[1:-2], ref_q, scale)
    assert dh[0] == dh[-2] == dh[-1] == SENTINEL and dq[0] == dq[-2] == dq[-1] == SENTINEL


def test_tvd_cases_cover_all_branches() -> None:
    # Guard of the two TVD tests above: the random states reach every branch of C(Cr) and of
    # the limiter phi(r), so a wrong branch cannot go unnoticed.
    crs, rs = [], []
    for seed in SEEDS:
        for courant in COURANTS:
            rng = np.random.default_rng([4, seed])
            h, q, z = random_state(rng)
            crs.append(ref_tvd_componentwise(h, q, z, dtdx_for(h, q, courant))[2])
            alpha, _ = ref_roe(h, q, z)
            rs.append((alpha[:-2] / alpha[1:-1]).ravel())
    cr = np.concatenate(crs)
    r = np.concatenate(rs)
    assert np.any(cr <= 0.5) and np.any((cr > 0.5) & (cr < 2**-0.5)) and np.any(cr > 2**-0.5)
    assert np.any(r < 0.0) and np.any((r > 0.0) & (r < 0.5)) and np.any(r > 0.5)


@pytest.mark.parametrize("nu_floor", NU_FLOORS)
@pytest.mark.parametrize("courant", COURANTS)
@pytest.mark.parametrize("seed", SEEDS)
def test_tvd_fluxes_characteristic(seed: int, courant: float, nu_floor: float) -> None:
    rng = np.random.default_rng([5, seed])
    h, q, z = random_state(rng)
    n = h.size
    dtdx = dtdx_for(h, q, courant)
    dh = np.full(n, SENTINEL)
    dq = np.full(n, SENTINEL)
    waves = np.full((6, n), SENTINEL)
    k.tvd_fluxes_characteristic(h, q, z, *cell_arrays(h, q), dh, dq, waves, dtdx, G, nu_floor)
    ref_h, ref_q, alpha, lam = ref_tvd_characteristic(h, q, z, dtdx, nu_floor)
    if nu_floor > 0.0:  # the floor is active somewhere, so dropping it would be seen
        assert np.any(np.abs(lam[1:-1]) * dtdx < nu_floor)
    # strengths scale like |dU| (1 + |lambda|)/c~; the 2x2 solve loses ~cond(R) ulp of them
    sa = np.max(np.abs(alpha))
    sl = np.max(np.abs(lam))
    assert_roundoff(waves[0:2, : n - 1], alpha.T, sa * (1.0 + sl))
    assert_roundoff(waves[2:4, : n - 1], lam.T, sl)
    # rows 4-5 are the inverse strengths the limiter ratios use (0 where alpha vanishes)
    assert_roundoff(waves[4:6, : n - 1] * waves[0:2, : n - 1], np.ones((2, n - 1)), 1.0)
    assert np.all(waves[:, n - 1] == SENTINEL)
    assert_roundoff(dh[1:-2], ref_h, sa * (1.0 + sl))
    assert_roundoff(dq[1:-2], ref_q, sa * (1.0 + sl) * sl)
    assert dh[0] == dh[-2] == dh[-1] == SENTINEL and dq[0] == dq[-2] == dq[-1] == SENTINEL


@pytest.mark.parametrize("seed", SEEDS)
def test_roe_waves_reconstruct_jump(seed: int) -> None:
    # sum_k alpha_k e_k = (d eta, dq): the decomposition the characteristic term relies on
    rng = np.random.default_rng([6, seed])
    h, q, z = random_state(rng)
    n = h.size
    waves = np.zeros((6, n))
    k.tvd_fluxes_characteristic(h, q, z, *cell_arrays(h, q), np.zeros(n), np.zeros(n), waves,
                                0.01, G, 0.0)
    a1, a2, l1, l2 = waves[:4, : n - 1]
    scale = np.max(np.abs(waves[:2])) * (1.0 + np.max(np.abs(waves[2:4])))
    assert_roundoff(a1 + a2, np.diff(h + z), scale)
    assert_roundoff(a1 * l1 + a2 * l2, np.diff(q), scale)


# --- friction, max_speed, steady_residual --------------------------------------------------------


@pytest.mark.parametrize("seed", SEEDS)
def test_apply_friction(seed: int) -> None:
    rng = np.random.default_rng([8, seed])
    h, q, _ = random_state(rng)
    n = h.size
    manning = np.where(rng.random(n) < 0.3, 0.0, rng.uniform(0.0, 0.05, n))
    manning[[0, 1, -2, -1]] = 0.03  # ghosts have friction too, but must not be touched
    dt = float(rng.uniform(1e-3, 0.5))
    h0, q0 = h.copy(), q.copy()
    k.apply_friction(h, q, manning, G, dt)
    mi = manning[2:-2]
    h73 = h0[2:-2] ** 2 * np.cbrt(h0[2:-2])  # h^(7/3) by another route than pow
    ref = q0[2:-2] / (1.0 + dt * G * mi * mi * np.abs(q0[2:-2]) / h73)
    assert_roundoff(q[2:-2], ref, 0.0)
    np.testing.assert_array_equal(q[2:-2][mi == 0.0], q0[2:-2][mi == 0.0])
    np.testing.assert_array_equal(q[[0, 1, -2, -1]], q0[[0, 1, -2, -1]])
    np.testing.assert_array_equal(h, h0)


@pytest.mark.parametrize("seed", SEEDS)
def test_max_speed_healthy(seed: int) -> None:
    rng = np.random.default_rng([9, seed])
    h, q, _ = random_state(rng)
    sh, u = np.zeros(h.size), np.zeros(h.size)
    smax, code = k.max_speed(h, q, G, sh, u)
    assert code == 0
    # over all cells, ghosts included; one division, one sqrt, one add: a few ulp
    assert smax == pytest.approx(float(np.max(speeds(h, q))), rel=RTOL)
    # the per-cell values it hands on to the other kernels
    np.testing.assert_allclose(sh, np.sqrt(h), rtol=RTOL)
    np.testing.assert_allclose(u, q / h, rtol=RTOL)


@pytest.mark.parametrize("bad", ["zero", "negative", "dry", "nan_h", "nan_q", "inf_q", "inf_h"])
@pytest.mark.parametrize("seed", range(3))
def test_max_speed_reports_first_bad_cell(seed: int, bad: str) -> None:
    rng = np.random.default_rng([10, seed])
    h, q, _ = random_state(rng)
    n = h.size
    m = int(rng.integers(0, n - 1)) if seed else 0
    value = {"zero": 0.0, "negative": -0.1, "dry": k.H_DRY, "nan_h": math.nan,
             "inf_h": math.inf}
    if bad in value:
        h[m] = value[bad]
    else:
        q[m] = math.nan if bad == "nan_q" else math.inf
    h[m + 1] = -1.0  # a later bad cell must not be the one reported
    smax, code = k.max_speed(h, q, G, np.zeros(h.size), np.zeros(h.size))
    assert code == -(m + 1)
    # the speed returned is the maximum over the cells before the bad one (0 if none)
    expect = float(np.max(speeds(h[:m], q[:m]))) if m else 0.0
    assert smax == pytest.approx(expect, rel=RTOL)


def test_max_speed_just_wet_is_healthy() -> None:
    h = np.full(12, 1.0)
    h[5] = 2.0 * k.H_DRY
    _, code = k.max_speed(h, np.zeros(12), G, np.zeros(12), np.zeros(12))
    assert code == 0


@pytest.mark.parametrize("seed", SEEDS)
def test_steady_residual_against_numpy(seed: int) -> None:
    rng = np.random.default_rng([11, seed])
    n = int(rng.integers(12, 41))
    h_old = rng.uniform(0.0, 2.0, n)
    h_old[3] = 0.0  # a dry cell: judged at the floor
    q_old = rng.uniform(-2.0, 2.0, n)
    h = h_old + rng.normal(0.0, 1e-3, n)
    q = q_old + rng.normal(0.0, 1e-3, n)
    h[[0, 1, -2, -1]] += 100.0  # ghosts differ most; they must be ignored
    span, floor = 0.37, 1e-3
    hs = np.maximum(h_old, floor)
    qs = np.maximum(np.abs(q_old), hs * np.sqrt(G * hs))
    ref = np.max(np.maximum(np.abs(h - h_old) / hs, np.abs(q - q_old) / qs)[2:-2]) / span
    assert k.steady_residual(h, q, h_old, q_old, span, floor, G) == pytest.approx(ref,
                                                                                   rel=1e-12)
    assert k.steady_residual(h, q, h, q, span, floor, G) == 0.0


def test_steady_residual_judges_a_thin_flow_at_its_own_depth() -> None:
    """A 1 mm sheet beside a 1 m pool, changing by 1e-6 m/s: 1e-3 /s of its own depth, which a
    residual scaled by the deepest cell (1e-6 /s) would call steady at the default 1e-6."""
    h_old = np.r_[np.full(12, 1.0), np.full(12, 1e-3)]
    q_old = np.zeros(24)
    h = h_old.copy()
    h[14:-2] += 1e-6
    assert k.steady_residual(h, q_old, h_old, q_old, 1.0, 1e-3, G) == pytest.approx(1e-3)


# --- boundaries --------------------------------------------------------------------------------


def _layout(n: int, side: int):
    """(boundary cell, ghost indices (near, far), outward sign, other side's ghosts)."""
    if side == 0:
        return 2, [1, 0], -1.0, [n - 2, n - 1]
    return n - 3, [n - 2, n - 1], 1.0, [0, 1]


def _apply(h, q, z, side: int, kind: int, par):
    """Run apply_boundary on copies; check it touched only its own ghosts; return copies."""
    h1, q1, z1 = h.copy(), q.copy(), z.copy()
    k.apply_boundary(h1, q1, z1, side, kind, np.asarray(par, dtype=float), G)
    _, ghosts, _, other = _layout(h.size, side)
    keep = np.setdiff1d(np.arange(h.size), ghosts)
    np.testing.assert_array_equal(h1[keep], h[keep])
    np.testing.assert_array_equal(q1[keep], q[keep])
    np.testing.assert_array_equal(z1, z)
    assert set(other) <= set(keep)
    return h1, q1


def _subcritical_cell(rng, h, q, b: int, fr_lo: float = -0.8, fr_hi: float = 0.8) -> None:
    """Make cell b subcritical (|Fr| < 0.8), as the characteristic boundaries require."""
    h[b] = rng.uniform(0.1, 2.0)
    q[b] = h[b] * rng.uniform(fr_lo, fr_hi) * math.sqrt(G * h[b])


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("seed", SEEDS)
def test_boundary_transmissive(seed: int, side: int) -> None:
    h, q, z = random_state(np.random.default_rng([12, seed]))
    b, ghosts, _, _ = _layout(h.size, side)
    h1, q1 = _apply(h, q, z, side, k.TRANSMISSIVE, [0.0] * 4)
    assert np.all(h1[ghosts] == h[b]) and np.all(q1[ghosts] == q[b])


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("seed", SEEDS)
def test_boundary_wall(seed: int, side: int) -> None:
    h, q, z = random_state(np.random.default_rng([13, seed]))
    n = h.size
    h1, q1 = _apply(h, q, z, side, k.WALL, [0.0] * 4)
    # mirror about the wall face: h even, q odd, over the two-cell stencil on each side
    face = 1.5 if side == 0 else n - 2.5
    ghosts = np.array([0, 1] if side == 0 else [n - 2, n - 1])
    images = (2.0 * face - ghosts).astype(int)
    np.testing.assert_array_equal(h1[ghosts], h[images])
    np.testing.assert_array_equal(q1[ghosts], -q[images])


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("seed", SEEDS)
def test_boundary_inflow_hq(seed: int, side: int) -> None:
    rng = np.random.default_rng([14, seed])
    h, q, z = random_state(rng)
    _, ghosts, _, _ = _layout(h.size, side)
    hbc, qbc = rng.uniform(0.05, 2.0), rng.uniform(-2.0, 2.0)
    h1, q1 = _apply(h, q, z, side, k.INFLOW_HQ, [hbc, qbc, 0.0, 0.0])
    assert np.all(h1[ghosts] == hbc) and np.all(q1[ghosts] == qbc)


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("seed", SEEDS)
def test_boundary_depth(seed: int, side: int) -> None:
    rng = np.random.default_rng([15, seed])
    h, q, z = random_state(rng)
    b, ghosts, s, _ = _layout(h.size, side)
    _subcritical_cell(rng, h, q, b)
    hbc = rng.uniform(0.05, 2.0)
    h1, q1 = _apply(h, q, z, side, k.DEPTH, [hbc, 0.0, 0.0, 0.0])
    assert np.all(h1[ghosts] == hbc)
    assert q1[ghosts[0]] == q1[ghosts[1]]
    # the outgoing invariant u + s 2 sqrt(g h) is carried from the boundary cell to the ghosts
    r_b = invariant(h[b], q[b], s)
    scale = abs(q[b] / h[b]) + 2.0 * math.sqrt(G * h[b]) + 2.0 * math.sqrt(G * hbc)
    assert invariant(h1[ghosts[0]], q1[ghosts[0]], s) == pytest.approx(r_b, abs=RTOL * scale)


def _ref_discharge_depth(qbc: float, target: float, s: float) -> float | None:
    """Subcritical root h > h_c = (q^2/g)^(1/3) of q/h + s 2 sqrt(g h) = target, or None.

    On the subcritical branch the left-hand side is strictly monotone (its derivative
    -q/h^2 + s g/c vanishes only at h_c), so the root is unique when it exists.
    """
    def f(hh: float) -> float:
        return invariant(hh, qbc, s) - target

    lo = (qbc * qbc / G) ** (1.0 / 3.0)
    hi = 2.0 * lo + 1.0
    while s * f(hi) < 0.0:  # f -> s infinity as h -> infinity
        hi *= 2.0
    if s * f(lo) >= 0.0:
        return None
    return brentq(f, lo, hi, xtol=1e-15, rtol=4 * EPS)


@pytest.mark.parametrize("side", [0, 1])
@pytest.mark.parametrize("seed", range(12))
def test_boundary_discharge(seed: int, side: int) -> None:
    rng = np.random.default_rng([16, seed])
    h, q, z = random_state(rng)
    b, ghosts, s, _ = _layout(h.size, side)
    for _ in range(1000):  # draw a boundary cell and q_bc for which a subcritical state exists
        _subcritical_cell(rng, h, q, b)
        qbc = q[b] * rng.uniform(0.5, 1.5) + rng.uniform(-0.2, 0.2)
        target = invariant(h[b], q[b], s)
        h_ref = _ref_discharge_depth(qbc, target, s)
        if h_ref is not None and abs(qbc) > 1e-3:
            break
    else:
        pytest.fail("no admissible draw")
    h1, q1 = _apply(h, q, z, side, k.DISCHARGE, [0.0, qbc, 0.0, 0.0])
    hg, qg = h1[ghosts[0]], q1[ghosts[0]]
    assert np.all(q1[ghosts] == qbc) and h1[ghosts[1]] == hg
    # Newton converged (1e-14 relative step) onto the outgoing invariant ...
    scale = abs(target) + abs(qbc / hg) + 2.0 * math.sqrt(G * hg)
    assert invariant(hg, qg, s) == pytest.approx(target, abs=RTOL * scale)
    # ... on the subcritical root (the supercritical one would be a different state)
    assert abs(qg / hg) < math.sqrt(G * hg)
    assert hg == pytest.approx(h_ref, rel=1e-11)  # the residual bound divided by |f'| ~ 0.1


def _rating_case(rng, kind: int, critical: bool):
    """Random right boundary cell and rating parameters in the wanted regime, plus the
    reference quantities (R, critical depth R^2/9g, zero-discharge depth R^2/4g)."""
    for _ in range(1000):
        h, q, z = random_state(rng)
        b = h.size - 3
        _subcritical_cell(rng, h, q, b, fr_lo=-0.3, fr_hi=0.8)
        if kind == k.WEIR:
            par = [0.0, 0.0, z[b] + h[b] * rng.uniform(-0.5, 1.0), rng.uniform(0.5, 0.8)]
        else:
            par = [0.0, 0.0, h[b] * rng.uniform(0.05, 1.5), rng.uniform(0.5, 0.8)]
        riem = invariant(h[b], q[b], 1.0)
        hc, h0 = riem * riem / (9.0 * G), riem * riem / (4.0 * G)
        # the characteristic allows at most hc (R - 2 sqrt(g hc)) = hc sqrt(g hc)
        is_crit = hc * math.sqrt(G * hc) <= ref_rating(kind, hc, z[b], par[2], par[3])
        if is_crit == critical:
            return h, q, z, b, par, riem, hc, h0
    pytest.fail("no admissible draw")


@pytest.mark.parametrize("kind", [k.WEIR, k.GATE])
@pytest.mark.parametrize("seed", range(10))
def test_boundary_rating_subcritical(seed: int, kind: int) -> None:
    rng = np.random.default_rng([17, kind, seed])
    h, q, z, b, par, riem, hc, h0 = _rating_case(rng, kind, critical=False)
    h1, q1 = _apply(h, q, z, 1, kind, par)
    hg, qg = h1[-2], q1[-2]
    assert h1[-1] == hg and q1[-1] == qg
    assert hc <= hg <= h0
    # on the rating curve ...
    assert qg == pytest.approx(ref_rating(kind, hg, z[b], par[2], par[3]), rel=RTOL, abs=1e-300)
    # ... and on the outgoing characteristic (60 bisections: width (R^2/g)(5/36)/2^60)
    scale = abs(riem) + abs(qg / hg) + 2.0 * math.sqrt(G * hg)
    assert invariant(hg, qg, 1.0) == pytest.approx(riem, abs=RTOL * scale)
    # unique root of h (R - 2 sqrt(gh)) = Q(h) on [hc, h0] (left side falls, Q rises)
    h_ref = brentq(lambda x: x * (riem - 2.0 * math.sqrt(G * x))
                   - ref_rating(kind, x, z[b], par[2], par[3]), hc, h0, xtol=1e-15, rtol=4 * EPS)
    assert hg == pytest.approx(h_ref, rel=1e-11)


def test_boundary_weir_above_water_is_closed() -> None:
    # crest above every admissible surface: Q = 0, the ghost is at rest at h = R^2/(4g)
    h, q, z = random_state(np.random.default_rng(18))
    b = h.size - 3
    h[b], q[b] = 0.5, 0.3
    riem = invariant(h[b], q[b], 1.0)
    h1, q1 = _apply(h, q, z, 1, k.WEIR, [0.0, 0.0, z[b] + 10.0, 0.611])
    assert np.all(q1[-2:] == 0.0)
    assert h1[-2] == pytest.approx(riem * riem / (4.0 * G), rel=RTOL)


@pytest.mark.parametrize("kind", [k.WEIR, k.GATE])
@pytest.mark.parametrize("seed", range(6))
def test_boundary_rating_critical_depth(seed: int, kind: int) -> None:
    # The control passes more than the characteristic allows: the depth is the critical depth
    # R^2/(9g) of the outgoing characteristic (rating_depth's docstring) and the control passes
    # at least the critical discharge hc sqrt(g hc).
    rng = np.random.default_rng([19, kind, seed])
    h, q, z, b, par, riem, hc, h0 = _rating_case(rng, kind, critical=True)
    h1, q1 = _apply(h, q, z, 1, kind, par)
    assert np.all(h1[-2:] == pytest.approx(hc, rel=RTOL))
    assert q1[-1] == q1[-2] >= hc * math.sqrt(G * hc) * (1.0 - RTOL)


# the critical branch: the ghost is critical and keeps the outgoing invariant
@pytest.mark.parametrize("kind", [k.WEIR, k.GATE])
def test_boundary_rating_critical_ghost_is_critical(kind: int) -> None:
    rng = np.random.default_rng([20, kind])
    h, q, z, b, par, riem, hc, h0 = _rating_case(rng, kind, critical=True)
    h1, q1 = _apply(h, q, z, 1, kind, par)
    hg, qg = h1[-2], q1[-2]
    assert qg / (hg * math.sqrt(G * hg)) == pytest.approx(1.0, rel=1e-9)  # Fr = 1
    assert invariant(hg, qg, 1.0) == pytest.approx(riem, rel=1e-9)


# --- the compiled time loop with and without JIT -----------------------------------------------

_RUN_SCRIPT = textwrap.dedent('''
    import json
    import math

    import numpy as np

    from reference.swe1d import Boundary, Grid, Numerics, belanger_step, run, still_water
    from reference.swe1d import kernels


    def cases():
        """Three 20-cell runs of 20 full steps (+ a half step to land on t_end)."""
        g = 9.81
        grid = Grid(length=2.0, cells=20)
        out = {"advance": type(kernels.advance).__name__}
        lake = still_water(grid, eta=0.5, bed=lambda x: 0.1 + 0.1 * np.sin(np.pi * x))
        y1, f1 = 0.1, 3.0
        qj = y1 * f1 * math.sqrt(g * y1)
        y2 = 0.5 * y1 * (math.sqrt(1.0 + 8.0 * f1 * f1) - 1.0)
        step = belanger_step(grid, x_toe=1.0, y1=y1, q=qj, y2=y2, manning=0.012)
        gate = Boundary.gate(qj / (0.61 * math.sqrt(2.0 * g * y2)), 0.61)
        runs = {
            "lake": (lake, Boundary.wall(), Boundary.wall(), 0.02, "characteristic"),
            "jump_char": (step, Boundary.inflow(y1, qj), Boundary.depth(y2), 0.01,
                          "characteristic"),
            "jump_comp": (step, Boundary.inflow(y1, qj), gate, 0.01, "componentwise"),
        }
        for name, (state, left, right, dt, tvd) in runs.items():
            res = run(state, left, right, t_end=20.5 * dt, numerics=Numerics(dt=dt, tvd=tvd),
                      stop_at_steady=False)
            out[name] = {"h": res.state.h.tolist(), "q": res.state.q.tolist(),
                         "eta": res.state.eta.tolist(), "t": res.state.t,
                         "steps": res.n_steps}
        return out


    if __name__ == "__main__":
        print(json.dumps(cases()))
''')


def test_runs_agree_without_jit(plain_and_jit) -> None:
    """The kernels run as plain Python (NUMBA_DISABLE_JIT=1) and give the compiled result.

    Catches code that only works compiled (numba-only semantics, typed-int branching, a kernel
    relying on uninitialised scratch) and any drift between the two paths.
    """
    plain, jit = plain_and_jit(_RUN_SCRIPT, "cases")
    assert plain["advance"] == "function" and jit["advance"] != "function"
    for name in ("lake", "jump_char", "jump_comp"):
        a, b = plain[name], jit[name]
        assert a["steps"] == b["steps"] == 21 and a["t"] == b["t"]
        # 21 steps of round-off (fast-math vs strict IEEE, ~1e-16 per operation) through a
        # stable scheme whose limiter is Lipschitz: 1e-10 leaves orders of magnitude of margin
        qs = max(np.max(np.abs(b["q"])), 1e-3)
        np.testing.assert_allclose(a["h"], b["h"], rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(a["q"], b["q"], rtol=1e-10, atol=1e-10 * qs)
    # the lake stays at rest (well-balanced), with JIT and without: round-off ~ g h dt/dx eps
    for res in (plain["lake"], jit["lake"]):
        assert np.max(np.abs(res["q"])) < 1e-13
        assert np.ptp(res["eta"]) < 1e-13
    # the jump runs did something (not a trivial comparison)
    assert np.ptp(np.array(jit["jump_char"]["h"])) > 0.2
