"""Checks of the MLS density filter and its Shepard fallback (:mod:`sph.engine.mls`).

References. :func:`ref_filter` recomputes eqs. 13-18 of the source paper by brute force: O(n^2)
NumPy pair matrices, the moment matrix ``A`` in physical offsets (not scaled by h) and
``np.linalg.solve`` per particle, with the kernels written out from the :mod:`sph.engine.kernel`
docstring. The compiled filter gathers over the 3x3 cell stencil, with offsets in units of h
and Cramer's rule. Exactness properties (linear fields, uniform density) are checked against
the analytic field itself.

Tolerances. The filtered density is ``beta . M`` with ``beta = A^{-1} e_1``: its round-off is
about ``cond(C) k eps`` relative (k <= ~60 summed terms, ``cond(C) <= 6.75 / DET_TOL = 675``
where MLS is used; ``C`` is ``A`` scaled to unit diagonal), ~1e-11; observed <= 1e-15.
``RTOL = 1e-10`` is above that bound and far below any formula error: a missed neighbour
changes a density by ~1e-2 relative, a wrong sign of the first-order terms or a dropped self
term by >= 1e-3 on these sets; the Shepard deficiency tested below is >= 1e-4 relative.
"""

from __future__ import annotations

import math
from pathlib import Path

import numba
import numpy as np
import pytest
from sph_reference import ref_w

from sph.engine.kernel import CUBIC_SPLINE, WENDLAND_C2
from sph.engine.mls import DET_TOL, mls_filter, shepard_filter
from sph.engine.neighbours import CellGrid, NeighbourSearch
from sph.engine.physics import BOUNDARY, FLUID, INACTIVE, REPULSIVE

ROOT = Path(__file__).resolve().parents[2]
RTOL = 1.0e-10  # relative to rho; see the module docstring
KINDS = {"wendland": WENDLAND_C2, "cubic": CUBIC_SPLINE}

DX = 0.02  # lattice spacing [m]
H = 1.3 * DX  # smoothing length [m]
RHO0 = 1000.0  # [kg/m^3]


# --- helpers -----------------------------------------------------------------------------------




def ref_filter(x: np.ndarray, y: np.ndarray, rho: np.ndarray, mass: np.ndarray,
               kind: np.ndarray, h: float, kernel: int
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Brute-force eqs. 13-18 (any particle order).

    Returns the MLS-with-fallback densities [kg/m^3], the Shepard densities [kg/m^3], the
    fallback flags and the ratios ``det A / prod diag A`` (NaN for boundary particles).
    """
    n = x.size
    rx = x[:, None] - x[None, :]  # x_i - x_j
    ry = y[:, None] - y[None, :]
    w = ref_w(kernel, np.hypot(rx, ry), h)
    vol = mass / rho
    rho_mls = rho.copy()
    rho_shep = rho.copy()
    flag = np.zeros(n, dtype=np.int8)
    ratio = np.full(n, np.nan)
    for i in np.flatnonzero(kind == FLUID):
        p = np.stack([np.ones(n), rx[i], ry[i]])  # (3, n): p_ij of eq. 18
        a = (p * (vol * w[i])) @ p.T  # eq. 17
        rho_shep[i] = np.sum(mass * w[i]) / np.sum(vol * w[i])
        ratio[i] = np.linalg.det(a) / np.prod(np.diag(a)) if np.all(np.diag(a) > 0) else 0.0
        if ratio[i] > DET_TOL:
            beta = np.linalg.solve(a, np.array([1.0, 0.0, 0.0]))  # eq. 16
            rho_mls[i] = np.sum(mass * (beta @ p) * w[i])  # eqs. 13, 15
        else:
            rho_mls[i] = rho_shep[i]
            flag[i] = 1
    return rho_mls, rho_shep, flag, ratio


def run_filters(x: np.ndarray, y: np.ndarray, rho: np.ndarray, mass: np.ndarray,
                kind: np.ndarray, h: float = H, kernel: int = WENDLAND_C2
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sort copies by cell, run mls_filter and shepard_filter; results in the input order.

    Returns (MLS densities, Shepard densities, fallback flags).
    """
    xs, ys, rs, ms, ks = (np.array(a) for a in (x, y, rho, mass, kind))
    pad = 2.0 * h
    g = CellGrid.covering(xs.min() - pad, xs.max() + pad, ys.min() - pad, ys.max() + pad,
                          2.0 * h)
    search = NeighbourSearch(g, xs.size)
    perm = search.sort(xs, ys, rs, ms, ks).copy()
    out = np.full(xs.size, np.nan)
    shep = np.full(xs.size, np.nan)
    flag = np.full(xs.size, -1, dtype=np.int8)
    args = (xs, ys, rs, ms, h, kernel, search.cell_start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy,
            ks)
    mls_filter(*args, out, flag)
    shepard_filter(*args, shep)
    res = []
    for a in (out, shep, flag):
        b = np.empty_like(a)
        b[perm] = a  # sorted[k] = original[perm[k]]
        res.append(b)
    return res[0], res[1], res[2]


def lattice(nx: int, ny: int, jitter: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A block of nx x ny particles of spacing DX, each moved by up to +-jitter DX per axis."""
    gx, gy = np.meshgrid(np.arange(nx) * DX, np.arange(ny) * DX)
    rng = np.random.default_rng(seed)
    x = gx.ravel() + rng.uniform(-jitter, jitter, gx.size) * DX
    y = gy.ravel() + rng.uniform(-jitter, jitter, gy.size) * DX
    return x, y


def line_and_stray() -> tuple[np.ndarray, np.ndarray]:
    """Three particles 0.5 h apart on a tilted line and one at 1.95 h from the middle one,
    perpendicular to the line [m]. The end particles are 2.01 h from the stray one, so they
    see an exactly collinear set (det A / prod diag A ~ 1e-16: round-off); the middle one sees
    the stray one with weight ~1e-6 W(0), ratio 2e-4 (Wendland) / 3e-3 (cubic) < DET_TOL; the
    stray one sees a pair. All four fall back."""
    d = np.array([1.0, 0.4]) / math.hypot(1.0, 0.4)
    t = np.array([-0.5, 0.0, 0.5, 0.0]) * H
    s = np.array([0.0, 0.0, 0.0, 1.95]) * H
    return t * d[0] - s * d[1], t * d[1] + s * d[0]


def linear_rho(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """rho0 (1 + a x + b y), a = 0.8 /m, b = -0.5 /m: +-15 % over a 0.3 m block [kg/m^3]."""
    return RHO0 * (1.0 + 0.8 * x - 0.5 * y)


def first_moment_error(x: np.ndarray, y: np.ndarray, rho: np.ndarray, mass: np.ndarray,
                       kernel: int) -> np.ndarray:
    """Shepard's exact error for the linear field: -grad rho . sum V W r_ij / sum V W."""
    rx = x[:, None] - x[None, :]
    ry = y[:, None] - y[None, :]
    vw = ref_w(kernel, np.hypot(rx, ry), H) * (mass / rho)[None, :]
    m0 = vw.sum(axis=1)
    return -RHO0 * (0.8 * (vw * rx).sum(axis=1) - 0.5 * (vw * ry).sum(axis=1)) / m0


# --- tests -------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(KINDS))
@pytest.mark.parametrize("seed", [1, 2])
def test_matches_brute_force(name: str, seed: int) -> None:
    """Random cloud (about lattice density, ~20 % boundary particles, varied masses and
    densities) plus sparse clusters (an isolated particle, a pair, a collinear triple, a line
    with a stray particle): the compiled filter equals the O(n^2) np.linalg.solve reference to
    round-off (RTOL), flags included; both branches and both kinds occur."""
    kernel = KINDS[name]
    rng = np.random.default_rng(seed)
    n = 120
    x = rng.uniform(0.0, 8.0 * H, n)
    y = rng.uniform(0.0, 8.0 * H, n)
    far = 20.0 * H  # more than 2h from the cloud and from each other
    lx, ly = line_and_stray()
    cx = np.concatenate([[0.0, 0.0, 0.5, 0.0, 0.6, 1.2], lx / H])
    cy = np.concatenate([[0.0, 0.0, 0.0, 0.0, 0.3, 0.6], ly / H])
    off = np.array([0, 1, 1, 2, 2, 2, 3, 3, 3, 3]) * 5.0 * H
    x = np.concatenate([x, far + off + cx * H])
    y = np.concatenate([y, far + cy * H])
    m = RHO0 * DX * DX * rng.uniform(0.9, 1.1, x.size)
    rho = RHO0 * (1.0 + 0.02 * rng.standard_normal(x.size))
    kind = np.where(rng.uniform(size=x.size) < 0.2, BOUNDARY, FLUID).astype(np.int8)
    kind[n:] = FLUID
    out, shep, flag = run_filters(x, y, rho, m, kind, kernel=kernel)
    ref, ref_shep, ref_flag, ratio = ref_filter(x, y, rho, m, kind, H, kernel)
    fluid = kind == FLUID
    # no particle so close to the threshold that round-off could flip the branch
    assert np.all(np.abs(ratio[fluid] - DET_TOL) > 1e-6)
    np.testing.assert_array_equal(flag, ref_flag)
    assert flag[fluid].sum() >= 4 and (flag[fluid] == 0).sum() > 50
    assert np.all(flag[n:] == 1)  # the sparse clusters all fall back
    np.testing.assert_allclose(out, ref, rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(shep, ref_shep, rtol=RTOL, atol=0.0)
    # boundary densities are copied bit for bit, unflagged
    assert np.array_equal(out[~fluid], rho[~fluid]) and np.all(flag[~fluid] == 0)
    # the filter does something: MLS differs from the input and from Shepard by >> RTOL
    assert np.max(np.abs(out - rho)[fluid] / rho[fluid]) > 1e-3
    assert np.max(np.abs(out - shep)[fluid] / rho[fluid]) > 1e-4


@pytest.mark.parametrize("name", list(KINDS))
def test_repulsive_and_parked_particles_are_not_neighbours(name: str) -> None:
    """A lattice block on a repulsive wall line (spacing DX/2, DX/2 below the lowest row) with
    parked particles among the fluid: both filters give the densities of the block alone (to
    round-off: the cell grid, and so the order of the sums, differs) and leave the wall and
    parked densities as they were. Counted as neighbours, the wall line's mass would raise
    the bottom row's densities by 17-34 % (both kernels); the check asks for 10 %."""
    kernel = KINDS[name]
    x, y = lattice(10, 6, 0.1, 3)
    rho = linear_rho(x, y)
    m = RHO0 * DX * DX * np.ones(x.size)
    kind = np.full(x.size, FLUID, np.int8)
    wx = np.arange(-4, 40) * 0.5 * DX
    wy = np.full(wx.size, -0.5 * DX)
    px, py = x[::7] + 0.1 * DX, y[::7]  # parked particles, placed where they would count
    xa = np.concatenate([x, wx, px])
    ya = np.concatenate([y, wy, py])
    ra = np.concatenate([rho, np.full(wx.size + px.size, 1.7 * RHO0)])
    ma = np.concatenate([m, np.full(wx.size + px.size, RHO0 * DX * DX)])
    ka = np.concatenate([kind, np.full(wx.size, REPULSIVE, np.int8),
                         np.full(px.size, INACTIVE, np.int8)])
    out, shep, flag = run_filters(xa, ya, ra, ma, ka, kernel=kernel)
    alone, shep_alone, flag_alone = run_filters(x, y, rho, m, kind, kernel=kernel)
    n = x.size
    assert np.allclose(out[:n], alone, rtol=RTOL, atol=0.0)
    assert np.allclose(shep[:n], shep_alone, rtol=RTOL, atol=0.0)
    assert np.array_equal(flag[:n], flag_alone)
    assert np.array_equal(out[n:], ra[n:]) and np.all(flag[n:] == 0)
    # the check can fail: with the wall counted the bottom row reads far above its density
    counted = ka.copy()
    counted[counted == REPULSIVE] = FLUID
    with_wall, _, _ = run_filters(xa, ya, ra, ma, counted, kernel=kernel)
    bottom = y < 0.5 * DX
    assert np.all(with_wall[:n][bottom] > 1.1 * alone[bottom])


@pytest.mark.parametrize("name", list(KINDS))
def test_linear_field_reproduced_by_mls_not_shepard(name: str) -> None:
    """Jittered lattice (+-0.25 dx), rho = rho0 (1 + a x + b y), m_j = rho_j dx^2: eqs. 16-17
    make sum_j V_j W^MLS_ij p_ij = e_1, so MLS returns rho_i to round-off at every particle
    (interior and edges: all use MLS). Shepard's error is exactly the normalised first moment
    times the gradient (matched to round-off), which the jitter makes nonzero inside: >= 1e-4
    relative somewhere in the interior (observed 2e-3), i.e. >= 1e11 x round-off."""
    kernel = KINDS[name]
    x, y = lattice(16, 16, 0.25, seed=3)
    rho = linear_rho(x, y)
    m = rho * DX * DX
    kind = np.zeros(x.size, dtype=np.int8)
    out, shep, flag = run_filters(x, y, rho, m, kind, kernel=kernel)
    assert np.all(flag == 0)
    np.testing.assert_allclose(out, rho, rtol=RTOL, atol=0.0)
    interior = (x > 3 * H) & (x < 15 * DX - 3 * H) & (y > 3 * H) & (y < 15 * DX - 3 * H)
    assert interior.sum() > 20
    err = shep - rho
    np.testing.assert_allclose(err, first_moment_error(x, y, rho, m, kernel), rtol=0.0,
                               atol=RTOL * RHO0)
    assert np.max(np.abs(err[interior])) > 1e-4 * RHO0


@pytest.mark.parametrize("name", list(KINDS))
def test_uniform_density_stays_uniform(name: str) -> None:
    """rho = rho0 and m = rho0 dx^2 on a jittered block: both filters return rho0 to round-off
    at every particle, surface and corners included (MLS reproduces constants; Shepard is a
    ratio of two sums that differ by the factor rho0). The plain summation sum_j m_j W_ij
    does not (support deficiency, > 20 % low at the corners), so the block edges do test
    incomplete supports."""
    kernel = KINDS[name]
    x, y = lattice(12, 10, 0.3, seed=4)
    rho = np.full(x.size, RHO0)
    m = np.full(x.size, RHO0 * DX * DX)
    kind = np.zeros(x.size, dtype=np.int8)
    out, shep, flag = run_filters(x, y, rho, m, kind, kernel=kernel)
    assert np.all(flag == 0)
    np.testing.assert_allclose(out, RHO0, rtol=RTOL, atol=0.0)
    np.testing.assert_allclose(shep, RHO0, rtol=RTOL, atol=0.0)
    w = ref_w(kernel, np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]), H)
    plain = (w * m[None, :]).sum(axis=1)
    assert plain.min() < 0.8 * RHO0


@pytest.mark.parametrize("name", list(KINDS))
def test_free_surface_mls_exact_shepard_deficient(name: str) -> None:
    """Regular block (no jitter) with a linear density: on the top row the support is half
    empty. MLS stays exact there (flag 0, RTOL); Shepard is off by its first-moment error
    (matched to round-off), which is O(h |grad rho|): > 0.1 h rho0 |b| (b = -0.5 /m) on every
    top-row particle away from the corners (the normalised vertical moment of the half support
    is 0.21 h for Wendland, 0.25 h for the cubic spline: ~3e-3 relative), of the sign that the
    known deficiency predicts (neighbours all below, density rising downwards: too high).
    On the lattice the interior Shepard error vanishes by symmetry (< RTOL), so the
    deficiency is the surface's."""
    kernel = KINDS[name]
    nx, ny = 16, 10
    x, y = lattice(nx, ny, 0.0, seed=0)
    rho = linear_rho(x, y)
    m = rho * DX * DX
    kind = np.zeros(x.size, dtype=np.int8)
    out, shep, flag = run_filters(x, y, rho, m, kind, kernel=kernel)
    assert np.all(flag == 0)
    np.testing.assert_allclose(out, rho, rtol=RTOL, atol=0.0)
    top = np.isclose(y, (ny - 1) * DX) & (x > 2 * H) & (x < (nx - 1) * DX - 2 * H)
    interior = (x > 2 * H) & (x < (nx - 1) * DX - 2 * H) & (y > 2 * H) & (y < (ny - 1) * DX
                                                                             - 2 * H)
    assert top.sum() >= 8 and interior.sum() >= 20
    err = shep - rho
    np.testing.assert_allclose(err, first_moment_error(x, y, rho, m, kernel), rtol=0.0,
                               atol=RTOL * RHO0)
    assert np.all(err[top] > 0.1 * H * RHO0 * 0.5)
    assert np.max(np.abs(err[interior])) < RTOL * RHO0


@pytest.mark.parametrize("name", list(KINDS))
def test_degenerate_neighbourhoods_fall_back(name: str) -> None:
    """An isolated particle (A of rank 1), two particles (rank 2), three collinear (rank 2) and
    a line with a stray low-weight particle (:func:`line_and_stray`) fall back to Shepard: flag
    set, finite values equal to the Shepard formula; an isolated particle keeps its density."""
    kernel = KINDS[name]
    m0 = RHO0 * DX * DX
    cases = {
        "single": (np.array([0.0]), np.array([0.0])),
        "pair": (np.array([0.0, 0.9 * H]), np.array([0.0, 0.3 * H])),
        "collinear": (np.array([0.0, 0.6, 1.2]) * H, np.array([0.0, 0.3, 0.6]) * H),
        "line_and_stray": line_and_stray(),
    }
    for label, (x, y) in cases.items():
        rho = RHO0 * (1.0 + 0.01 * np.arange(x.size))
        m = np.full(x.size, m0)
        kind = np.zeros(x.size, dtype=np.int8)
        out, shep, flag = run_filters(x, y, rho, m, kind, kernel=kernel)
        assert np.all(flag == 1), label
        assert np.all(np.isfinite(out)), label
        _, ref_shep, _, _ = ref_filter(x, y, rho, m, kind, H, kernel)
        np.testing.assert_allclose(out, ref_shep, rtol=RTOL, atol=0.0, err_msg=label)
        np.testing.assert_allclose(shep, ref_shep, rtol=RTOL, atol=0.0, err_msg=label)
    x, y = cases["single"]
    out, _, _ = run_filters(x, y, np.array([1003.0]), np.array([m0]), np.zeros(1, np.int8),
                            kernel=kernel)
    assert out[0] == pytest.approx(1003.0, rel=1e-14)


@pytest.mark.parametrize("name", list(KINDS))
@pytest.mark.parametrize("squash", [1.0, 1e-4])
def test_three_particles_use_mls(name: str, squash: float) -> None:
    """A triangle of side 0.8 h, and the same triangle squashed to height 1e-4 of that: MLS is
    used (flag 0) and returns every input density unchanged (to RTOL), whatever the densities.
    With three particles the first-order fit interpolates them, and its value at a node is the
    node's own; the fit is affine invariant, and so is the unit-diagonal ratio det C for a
    squash along y, so the flattened triangle is as well conditioned as the regular one. The
    fallback test is a conditioning test, not a shape test (it must not reject these)."""
    kernel = KINDS[name]
    side = 0.8 * H
    x = np.array([0.0, side, 0.5 * side])
    y = np.array([0.0, 0.0, 0.5 * math.sqrt(3.0) * side * squash])
    rho = RHO0 * np.array([1.0, 1.013, 0.978])
    out, shep, flag = run_filters(x, y, rho, np.full(3, RHO0 * DX * DX), np.zeros(3, np.int8),
                                  kernel=kernel)
    assert np.all(flag == 0)
    np.testing.assert_allclose(out, rho, rtol=RTOL, atol=0.0)
    assert np.max(np.abs(shep - rho)) > 1e-3 * RHO0  # Shepard does smooth them


_RUN_SCRIPT = r"""
import json
import numpy as np
from sph.engine import mls
from sph.engine.kernel import CUBIC_SPLINE, WENDLAND_C2
from sph.engine.neighbours import CellGrid, NeighbourSearch


def cases():
    res = {"kernel": type(mls.mls_filter).__name__}
    h = 0.026
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(0.0, 0.15, 70), [0.5, 0.6, 0.6 + 0.9 * h]])
    y = np.concatenate([rng.uniform(0.0, 0.15, 70), [0.5, 0.5, 0.5]])
    rho = 1000.0 * (1.0 + 0.02 * rng.standard_normal(x.size))
    m = 0.4 * rng.uniform(0.9, 1.1, x.size)
    kind = (rng.uniform(size=x.size) < 0.2).astype(np.int8)
    kind[70:] = 0
    g = CellGrid.covering(-0.1, 0.8, -0.1, 0.6, 2.0 * h)
    ns = NeighbourSearch(g, x.size)
    ns.sort(x, y, rho, m, kind)
    for name, kernel in (("wendland", WENDLAND_C2), ("cubic", CUBIC_SPLINE)):
        out = np.zeros(x.size)
        shep = np.zeros(x.size)
        flag = np.zeros(x.size, dtype=np.int8)
        args = (x, y, rho, m, h, kernel, ns.cell_start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy,
                kind)
        mls.mls_filter(*args, out, flag)
        mls.shepard_filter(*args, shep)
        res[name] = {"out": out.tolist(), "shep": shep.tolist(), "flag": flag.tolist()}
    return res


if __name__ == "__main__":
    print(json.dumps(cases()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernels")
def test_disable_jit_gives_same_results(plain_and_jit) -> None:
    """The filters run as plain Python (NUMBA_DISABLE_JIT=1) and compiled on a small random
    set with sparse particles (both branches): same flags, densities equal to 1e-13 relative.
    Both paths evaluate the same formulas in the same order without fast-math; the compiled
    code may still contract or reorder a few operations (LLVM), so they agree to a few ulp
    (observed 7e-16). The bound is >= 100 x that and far below any real discrepancy (a
    branch or term that differs: >= 1e-4, module docstring)."""
    plain, jit = plain_and_jit(_RUN_SCRIPT, "cases")
    assert plain["kernel"] == "function" and jit["kernel"] != "function"
    for name in KINDS:
        a, b = plain[name], jit[name]
        assert a["flag"] == b["flag"], name
        assert 1 in b["flag"] and b["flag"].count(0) > 30, name
        np.testing.assert_allclose(a["out"], b["out"], rtol=1e-13, atol=0.0)
        np.testing.assert_allclose(a["shep"], b["shep"], rtol=1e-13, atol=0.0)
