"""Checks of the jump diagnostics (:mod:`sph.measurement.jump_diagnostics`) on synthetic particle
sets.

Particle sets. Lattices of spacing DX with particles at ``((i + 1/2) DX, (k + 1/2) DX)``, kept
where the centre lies above the bed and below a known surface ``eta(x)`` (step, linear ramp,
tanh jump), on a flat or a corrugated (triangular) bed, carrying known velocity fields.

Tolerances. (i) Surface: the top particle of a lattice column lies in ``[eta - DX, eta)``, so
top + DX/2 is within ``[-DX/2, +DX/2)`` of ``eta`` at that lattice column: the bound DX/2 is
the lattice quantisation itself (without the +DX/2 half of the columns would be off by more);
a surface at a multiple of DX is exact. (ii) Discharge: a column of n particles has ``n DX``
within DX/2 of its depth, so a uniform u gives q within ``u DX/2`` (exact for depths that are
multiples of DX). (iii) Vorticity, bed shear, linear-field gradients: exact in exact arithmetic
for any particle arrangement, so round-off bounds: sums of ~40 terms with ``|M^-1| <= ~10``,
i.e. ~1e-13 relative; 1e-9 is far above that and far below any formula error (an uncorrected
gradient at the surface is off by O(1)). (iv) Toe/end positions from analytic profiles: the
linear-interpolation bound ``max|d''| dx^2 / 8 / min|d'|`` over the bracketing columns,
computed in the test. (v) Statistics: seeded samples, bounds of several standard errors.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest
from sph_reference import ref_dwdr, ref_w

from reference import measurement as jm
from reference.errors import InputError
from reference.hydraulics import belanger
from sph.engine.kernel import CUBIC_SPLINE, WENDLAND_C2
from sph.engine.physics import BOUNDARY, FLUID
from sph.measurement import jump_diagnostics as jd

DX = 0.01  # lattice spacing [m]
H = 1.3 * DX  # smoothing length [m]
RHO0 = 1000.0  # [kg/m^3]
MASS = RHO0 * DX * DX  # [kg/m]
G = 9.81
KINDS = {"wendland": WENDLAND_C2, "cubic": CUBIC_SPLINE}


# --- helpers -----------------------------------------------------------------------------------


def flat(x: np.ndarray) -> np.ndarray:
    return np.zeros_like(x)


def lattice(eta, bed=flat, nx: int = 60, dx: float = DX, y_lo: float = 0.0
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Fluid particles of the lattice ``((i+1/2) dx, (k+1/2) dx)`` with bed < y < eta."""
    xi = (np.arange(nx) + 0.5) * dx
    k = np.arange(math.floor(y_lo / dx) - 1, math.ceil(float(np.max(eta(xi))) / dx) + 1)
    gx, gy = np.meshgrid(xi, (k + 0.5) * dx)
    keep = (gy > bed(gx)) & (gy < eta(gx))
    x = gx[keep]
    y = gy[keep]
    return x, y, np.full(x.size, FLUID, dtype=np.int8)


def columns(nx: int, width: int = 1, dx: float = DX) -> np.ndarray:
    """Column edges on the lattice lines (between particle columns), `width` columns each."""
    return np.arange(0, nx + 1, width) * dx


def tanh_profile(y1: float, y2: float, x0: float, ell: float):
    """(depth, d', d'') of ``y1 + (y2 - y1)(1 + tanh((x - x0)/ell)) / 2``."""
    a = 0.5 * (y2 - y1)

    def d(x):
        return y1 + a * (1.0 + np.tanh((x - x0) / ell))

    def d1(x):
        return a / ell / np.cosh((x - x0) / ell) ** 2

    def d2(x):
        s = (x - x0) / ell
        return -2.0 * a / ell**2 * np.tanh(s) / np.cosh(s) ** 2

    return d, d1, d2


def triangle_bed(amp: float, wavelength: float):
    """Corrugated bed of 45-degree-ish triangles: 0 in the troughs, `amp` at the crests."""
    def z(x):
        s = np.mod(np.asarray(x, dtype=float) / wavelength, 1.0)
        return amp * (1.0 - np.abs(2.0 * s - 1.0))
    return z


def interp_bound(d1, d2, a: float, b: float) -> float:
    """Crossing-position error bound of linear interpolation on [a, b]."""
    s = np.linspace(a, b, 401)
    return float(np.max(np.abs(d2(s))) * (b - a) ** 2 / 8.0 / np.min(np.abs(d1(s))))


# --- free surface and depth --------------------------------------------------------------------


@pytest.mark.parametrize("width", [1, 4])
def test_step_surface_exact(width: int) -> None:
    # a film two rows thick (2 DX) stepping up to 12 DX: both levels are multiples of DX, so
    # top + DX/2 is the surface exactly; the step's convex corner (7 neighbours) and the film
    # (9) survive the spray filter
    nx = 60
    def eta(x):
        return np.where(x < 0.3, 2 * DX, 12 * DX)
    x, y, kind = lattice(eta, nx=nx)
    edges = columns(nx, width)
    got = jd.free_surface(x, y, kind, DX, edges)
    xc = 0.5 * (edges[1:] + edges[:-1])
    # a column straddling the step holds particles of the high side: its max is 12 DX
    want = np.where(edges[1:] <= 0.3 + 1e-12, 2 * DX, 12 * DX)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(jd.depth(x, y, kind, DX, edges, 0.0), want, atol=1e-12)
    prof = jd.depth_profile(x, y, kind, DX, edges, -0.5)
    np.testing.assert_allclose(prof.x, xc)
    np.testing.assert_allclose(prof.depth, want + 0.5, atol=1e-12)
    mid = 0.5 * (xc[1] + xc[2])
    assert prof.at(mid) == pytest.approx(0.5 * (prof.depth[1] + prof.depth[2]), rel=1e-14)
    assert math.isnan(prof.at(float(xc[0]) - 1e-3))  # outside the columns


@pytest.mark.parametrize("shape", ["ramp", "tanh"])
def test_smooth_surface_within_half_spacing(shape: str) -> None:
    nx = 80
    if shape == "ramp":
        def eta(x):
            return 0.031 + 0.37 * x
    else:
        eta = tanh_profile(0.043, 0.21, 0.4, 0.07)[0]
    x, y, kind = lattice(eta, nx=nx)
    for width in (1, 3):
        edges = columns(nx, width)
        got = jd.free_surface(x, y, kind, DX, edges)
        # the largest eta(x_i) of the column's lattice columns (see the module docstring)
        xi = (np.arange(nx) + 0.5) * DX
        want = np.array([eta(xi[(xi >= a) & (xi < b)]).max()
                         for a, b in zip(edges[:-1], edges[1:], strict=True)])
        err = got - want
        assert np.all(err >= -0.5 * DX - 1e-12) and np.all(err < 0.5 * DX + 1e-12)
        assert err.min() < -0.2 * DX and err.max() > 0.2 * DX  # both signs: not a bias
        assert np.abs(err).mean() < 0.35 * DX  # ~DX/4 for a uniform quantisation error


def test_corrugated_bed_depth_and_datums() -> None:
    amp, lam, nx = 0.04, 0.08, 64
    bed = triangle_bed(amp, lam)
    def eta(x):
        return np.full_like(x, 0.125)
    x, y, kind = lattice(eta, bed=bed, nx=nx)
    assert np.any(y < amp)  # water between the corrugations
    edges = columns(nx, 2)
    xc = 0.5 * (edges[1:] + edges[:-1])
    surf = 0.125 + 0.5 * DX - DX * (0.125 / DX - math.floor(0.125 / DX) + 0.5)  # top row + DX/2
    local = jd.depth_profile(x, y, kind, DX, edges, bed)
    np.testing.assert_allclose(local.eta, surf, atol=1e-12)
    np.testing.assert_allclose(local.depth, surf - bed(xc), atol=1e-12)
    crest = jd.depth_profile(x, y, kind, DX, edges, bed, datum="crest")
    # the callable is sampled at DX/16: a 45-degree-ish crest (slope 1) is missed by <= DX/32
    assert np.all(crest.datum <= amp + 1e-15) and np.all(crest.datum >= amp - DX / 32)
    # node arrays give the crest exactly, and the same local depths as the callable
    xb = np.arange(0.0, nx * DX + lam, lam / 2)
    nodes = (xb, bed(xb))
    np.testing.assert_allclose(jd.crest_level(nodes, 0.0, nx * DX, DX), amp, rtol=1e-14)
    np.testing.assert_allclose(jd.depth(x, y, kind, DX, edges, nodes, datum="crest"),
                               surf - amp, atol=1e-12)
    np.testing.assert_allclose(jd.depth(x, y, kind, DX, edges, nodes), local.depth, atol=1e-12)
    np.testing.assert_allclose(jd.depth(x, y, kind, DX, edges, bed, datum=0.01), surf - 0.01,
                               atol=1e-12)


def test_spray_ignored_and_blob_needs_max_gap() -> None:
    nx = 60
    def eta(x):
        return np.full_like(x, 0.1)
    x, y, kind = lattice(eta, nx=nx)
    edges = columns(nx, 1)
    base = jd.free_surface(x, y, kind, DX, edges)
    np.testing.assert_allclose(base, 0.1, atol=1e-12)
    spray = [(0.205, 0.2)]  # single droplet (0 neighbours)
    spray += [(0.305, 0.18), (0.315, 0.18)]  # a pair (1 each)
    spray += [(0.405 + k * DX, 0.25) for k in range(5)]  # a single-file jet (<= 4 each)
    sx, sy = (np.array(c) for c in zip(*spray, strict=True))
    xa = np.concatenate([x, sx])
    ya = np.concatenate([y, sy])
    ka = np.concatenate([kind, np.full(sx.size, FLUID, dtype=np.int8)])
    np.testing.assert_allclose(jd.free_surface(xa, ya, ka, DX, edges), 0.1, atol=1e-12)
    # without the filter the spray columns jump up (the filter is what removes them)
    raw = jd.free_surface(xa, ya, ka, DX, edges, min_neighbours=0)
    assert np.count_nonzero(raw > 0.1 + 1e-9) == 8
    # a detached 3x3 blob passes the neighbour filter (documented); max_gap removes it
    bx, by = np.meshgrid(0.505 + DX * np.arange(3), 0.2 + DX * np.arange(3))
    xb = np.concatenate([x, bx.ravel()])
    yb = np.concatenate([y, by.ravel()])
    kb = np.concatenate([kind, np.full(9, FLUID, dtype=np.int8)])
    with_blob = jd.free_surface(xb, yb, kb, DX, edges)
    np.testing.assert_allclose(with_blob[50:53], 0.2 + 2.5 * DX, atol=1e-12)
    np.testing.assert_allclose(jd.free_surface(xb, yb, kb, DX, edges, max_gap=2.5 * DX), 0.1,
                               atol=1e-12)
    # boundary particles never count as water
    kw = kb.copy()
    kw[-9:] = BOUNDARY
    np.testing.assert_allclose(jd.free_surface(xb, yb, kw, DX, edges), 0.1, atol=1e-12)


@pytest.mark.parametrize("seed", [1, 2])
def test_free_surface_matches_brute_force(seed: int) -> None:
    # a sparse random cloud (about 6 neighbours within 2h on average, so the spray rule bites
    # often) against O(n^2) NumPy neighbour counts and a per-column max
    rng = np.random.default_rng(seed)
    n = 60
    x = rng.uniform(0.0, 0.2, n)
    y = rng.uniform(0.0, 0.1, n)
    kind = np.where(rng.uniform(size=n) < 0.15, BOUNDARY, FLUID).astype(np.int8)
    edges = np.linspace(-0.01, 0.21, 12)
    got = jd.free_surface(x, y, kind, DX, edges)
    f = kind == FLUID
    xf, yf = x[f], y[f]
    r = np.hypot(xf[:, None] - xf[None, :], yf[:, None] - yf[None, :])
    counts = (r < 2.0 * H).sum(axis=1) - 1
    keep = counts >= jd.MIN_NEIGHBOURS
    assert 0 < keep.sum() < keep.size
    want = np.full(edges.size - 1, np.nan)
    for c in range(edges.size - 1):
        inside = keep & (xf >= edges[c]) & (xf < edges[c + 1])
        if inside.any():
            want[c] = yf[inside].max() + 0.5 * DX
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-15)


def test_empty_columns_are_nan() -> None:
    def eta(x):
        return np.full_like(x, 0.05)
    x, y, kind = lattice(eta, nx=20)
    got = jd.free_surface(x, y, kind, DX, np.array([-0.1, -0.05, 0.0, 0.1, 0.2, 0.3]))
    assert np.isnan(got[[0, 1, 4]]).all()
    np.testing.assert_allclose(got[2:4], 0.05, atol=1e-12)


# --- section flow ------------------------------------------------------------------------------


def test_column_fluxes_hydrostatic_lattice_exact() -> None:
    """A uniform stream n rows deep over a hydrostatic pressure: q = U d and the momentum flux
    U^2 d + g d^2 / 2 exactly (module docstring), beta = 1; wall particles do not count."""
    dx, n_rows, ucol, g, rho0 = 0.01, 12, 3.2, 9.81, 1000.0
    xs = (np.arange(30) + 0.5) * dx
    ys = (np.arange(n_rows) + 0.5) * dx
    x, y = (a.ravel() for a in np.meshgrid(xs, ys))
    d = n_rows * dx
    p = rho0 * g * (d - y)
    kind = np.full(x.size, FLUID)
    # a row of wall particles under the bed with a large pressure: must be left out
    x = np.concatenate([x, xs])
    p = np.concatenate([p, np.full(xs.size, 1e6)])
    kind = np.concatenate([kind, np.full(xs.size, BOUNDARY)])
    u = np.full(x.size, ucol)
    out = jd.column_fluxes(x, u, p, rho0, kind, rho0 * dx * dx, np.arange(31) * dx)
    np.testing.assert_allclose(out["volume_depth"], d, rtol=1e-12)
    np.testing.assert_allclose(out["discharge"], ucol * d, rtol=1e-12)
    np.testing.assert_allclose(out["momentum_u"], ucol ** 2 * d, rtol=1e-12)
    np.testing.assert_allclose(out["momentum"], ucol ** 2 * d + 0.5 * g * d * d, rtol=1e-12)


def test_column_fluxes_against_loop() -> None:
    """Random particles in uneven columns, per-particle masses and densities: the sums equal a
    plain loop over the columns; particles outside the edges are dropped."""
    rng = np.random.default_rng(8)
    n = 400
    x = rng.uniform(-0.1, 1.1, n)
    u = rng.normal(1.0, 0.5, n)
    p = rng.uniform(0.0, 3000.0, n)
    rho = rng.uniform(990.0, 1010.0, n)
    mass = rng.uniform(0.09, 0.11, n)
    kind = np.where(rng.random(n) < 0.2, BOUNDARY, FLUID)
    edges = np.sort(np.concatenate([[0.0, 1.0], rng.uniform(0.0, 1.0, 6)]))
    out = jd.column_fluxes(x, u, p, rho, kind, mass, edges)
    for k in range(edges.size - 1):
        sel = (kind == FLUID) & (x >= edges[k]) & (x < edges[k + 1])
        w = edges[k + 1] - edges[k]
        vol = mass[sel] / rho[sel]
        assert out["volume_depth"][k] == pytest.approx(vol.sum() / w, rel=1e-12)
        assert out["discharge"][k] == pytest.approx((vol * u[sel]).sum() / w, rel=1e-12)
        mom = (vol * (u[sel] ** 2 + p[sel] / rho[sel])).sum() / w
        assert out["momentum"][k] == pytest.approx(mom, rel=1e-12)


@pytest.mark.parametrize("bad", [{"rho": 0.0}, {"x_edges": [0.0, 0.0]}, {"u": [1.0]},
                                 {"mass": -1.0}])
def test_column_fluxes_rejects_bad_input(bad: dict) -> None:
    args = {"x": [0.5, 0.6], "u": [1.0, 2.0], "p": [0.0, 0.0], "rho": 1000.0,
            "kind": [FLUID, FLUID], "mass": 0.1, "x_edges": [0.0, 1.0]} | bad
    with pytest.raises(InputError):
        jd.column_fluxes(**args)


def test_section_flow_uniform_velocity_exact() -> None:
    # u = Q / depth in each column and depths that are multiples of DX: q = Q exactly
    nx, q_true = 60, 0.042
    def eta(x):
        return np.where(x < 0.3, 4 * DX, 17 * DX)
    x, y, kind = lattice(eta, nx=nx)
    u = q_true / eta(x)
    xs = (np.array([3, 29, 30, 55]) + 0.5) * DX  # column centres: the slab is one column
    res = jd.section_flow(x, y, u, kind, MASS, xs, DX, 0.0)
    np.testing.assert_allclose(res["discharge"], q_true, rtol=1e-12)
    np.testing.assert_allclose(res["depth"], eta(xs), rtol=1e-12)
    np.testing.assert_allclose(res["mean_velocity"], q_true / eta(xs), rtol=1e-12)
    np.testing.assert_allclose(res["volume_depth"], eta(xs), rtol=1e-12)
    np.testing.assert_array_equal(res["n_particles"], np.round(eta(xs) / DX).astype(int))
    # densities: V = m / rho, so a 2 % denser state carries 2 % less volume
    rho = np.full(x.size, 1.02 * RHO0)
    one = jd.section_flow(x, y, u, kind, np.full(x.size, MASS), float(xs[0]), DX, 0.0, rho=rho)
    assert isinstance(one["discharge"], float) and one["n_particles"] == 4
    assert one["discharge"] == pytest.approx(q_true / 1.02, rel=1e-12)
    # a wider slab (3 columns) averages: still exact inside a plateau
    wide = jd.section_flow(x, y, u, kind, MASS, float(xs[3]), DX, 0.0, width=3 * DX)
    assert wide["discharge"] == pytest.approx(q_true, rel=1e-12)


def test_section_flow_tanh_within_lattice_bound() -> None:
    nx, q_true = 80, 0.05
    eta = tanh_profile(0.033, 0.15, 0.4, 0.06)[0]
    x, y, kind = lattice(eta, nx=nx)
    u = q_true / eta(x)
    xs = (np.arange(nx) + 0.5) * DX
    res = jd.section_flow(x, y, u, kind, MASS, xs, DX, 0.0)
    err_q = np.abs(res["discharge"] - q_true)
    assert np.all(err_q <= q_true / eta(xs) * 0.5 * DX + 1e-15)  # u DX / 2 (module docstring)
    assert err_q.max() > 0.2 * q_true / eta(xs).max() * DX  # the bound is not vacuous
    assert np.all(np.abs(res["depth"] - eta(xs)) <= 0.5 * DX + 1e-12)


def test_section_flow_corrugated_bed_counts_cavity_water() -> None:
    amp, lam, nx, u0 = 0.04, 0.08, 64, 0.7
    bed = triangle_bed(amp, lam)
    def eta(x):
        return np.full_like(x, 0.13)
    x, y, kind = lattice(eta, bed=bed, nx=nx)
    u = np.full(x.size, u0)
    xs = (np.arange(nx) + 0.5) * DX
    crest = jd.crest_level(bed, 0.0, nx * DX, DX)
    res = jd.section_flow(x, y, u, kind, MASS, xs, DX, bed, datum=crest)
    np.testing.assert_allclose(res["depth"], 0.13 - crest, atol=1e-12)  # 0.13 = 13 DX
    # q includes the water below the crest: u times the local column height, within u DX
    assert np.all(np.abs(res["discharge"] - u0 * (0.13 - bed(xs))) <= u0 * DX + 1e-12)
    np.testing.assert_allclose(res["mean_velocity"], res["discharge"] / res["depth"])
    assert res["discharge"].max() - res["discharge"].min() > 0.5 * u0 * amp
    with pytest.raises(InputError, match="crest_level"):
        jd.section_flow(x, y, u, kind, MASS, 0.1, DX, bed, datum="crest")


def test_section_flow_empty_slab_is_nan() -> None:
    def eta(x):
        return np.full_like(x, 0.05)
    x, y, kind = lattice(eta, nx=20)
    res = jd.section_flow(x, y, np.ones_like(x), kind, MASS, 1.0, DX, 0.0)
    assert res["n_particles"] == 0 and math.isnan(res["discharge"]) and math.isnan(res["depth"])


# --- toe and end -------------------------------------------------------------------------------


@pytest.mark.parametrize("fraction", [jm.TOE_FRACTION, 0.5])
def test_toe_and_end_of_tanh_profile(fraction: float) -> None:
    y1, y2, x0, ell = 0.02, 0.11, 1.3, 0.08
    d, d1, d2 = tanh_profile(y1, y2, x0, ell)
    xc = np.arange(0.0, 3.0, 0.013) + 0.004
    dep = d(xc)
    s_toe = math.atanh(2.0 * fraction - 1.0)
    want = x0 + ell * s_toe
    got = jm.toe_position(xc, dep, y1, y2, fraction=fraction)
    i = np.searchsorted(xc, want)
    assert abs(got - want) <= interp_bound(d1, d2, xc[i - 1], xc[i]) + 1e-12
    assert abs(got - want) < 0.01 * ell
    level = jm.END_FRACTION * y2
    want_end = x0 + ell * math.atanh(2.0 * (level - y1) / (y2 - y1) - 1.0)
    loc = jm.locate_jump(xc, dep, y1, y2, toe_fraction=fraction)
    i = np.searchsorted(xc, want_end)
    assert loc.toe_found and loc.end_found and loc.reason == ""
    assert loc.x_toe == got
    assert abs(loc.x_end - want_end) <= interp_bound(d1, d2, xc[i - 1], xc[i]) + 1e-12
    assert loc.roller_length == pytest.approx(loc.x_end - loc.x_toe)
    # missing columns (NaN) are skipped, not read as a jump
    holes = dep.copy()
    holes[5:40:3] = np.nan
    assert jm.toe_position(xc, holes, y1, y2, fraction=fraction) == got


def test_toe_ignores_short_splash_and_checks_supercritical() -> None:
    y1, y2 = 0.02, 0.1
    xc = np.arange(40) * 0.01
    dep = np.where(xc < 0.25, y1, y2)
    dep[5] = 0.09  # one splash column upstream
    x_step = jm.toe_position(xc, dep, y1, y2)
    level = y1 + jm.TOE_FRACTION * (y2 - y1)
    assert x_step == pytest.approx(0.24 + (level - y1) / (y2 - y1) * 0.01, rel=1e-12)
    # persist = 1 takes the splash for the toe
    assert jm.toe_position(xc, dep, y1, y2, persist=1) < 0.05
    # a discharge whose critical depth is below y1: the inflow is not supercritical
    q_sub = math.sqrt(G * (0.5 * y1) ** 3)  # y_c = y1 / 2
    loc = jm.locate_jump(xc, dep, y1, y2, q=q_sub)
    assert not loc.toe_found and "supercritical" in loc.reason
    q_sup = math.sqrt(G * (2.0 * y1) ** 3)  # y_c = 2 y1
    assert jm.toe_position(xc, dep, y1, y2, q=q_sup) == x_step


@pytest.mark.parametrize("case", ["flat", "upstream", "no_rise", "nan", "no_end", "empty"])
def test_no_jump_gives_nan_and_flag(case: str) -> None:
    xc = np.arange(50) * 0.01
    y1, y2 = 0.02, 0.1
    dep = np.where(xc < 0.25, y1, y2)
    if case == "flat":
        dep = np.full(xc.size, y1)
    elif case == "upstream":
        dep = np.full(xc.size, y2)
    elif case == "no_rise":
        y2 = 0.01  # y2 <= y1: nothing to locate
    elif case == "nan":
        y1 = math.nan
    elif case == "no_end":
        dep = np.where(xc < 0.25, y1, 0.9 * y2)
    else:
        dep = np.full(xc.size, np.nan)
    loc = jm.locate_jump(xc, dep, y1, y2)
    assert math.isnan(loc.x_end) and math.isnan(loc.roller_length) and not loc.end_found
    assert loc.reason
    if case == "no_end":
        assert loc.toe_found and math.isfinite(loc.x_toe) and "0.95" in loc.reason
    else:
        assert not loc.toe_found and math.isnan(loc.x_toe)
        assert math.isnan(jm.toe_position(xc, dep, y1, y2))
    if case == "upstream":
        assert "upstream" in loc.reason
    if case == "flat":
        assert "never" in loc.reason


def test_toe_from_particles_within_quantisation_bound() -> None:
    # end to end: lattice jump -> depth profile -> toe. The estimated depth is within DX/2 of
    # the truth per column, so (monotone profile) the estimated crossing lies in
    # [x(level - DX/2) - DX, x(level + DX/2) + DX], x(.) the inverse of the true profile
    y1, y2, x0, ell, nx = 0.03, 0.16, 0.5, 0.06, 100
    d = tanh_profile(y1, y2, x0, ell)[0]
    x, y, kind = lattice(d, nx=nx)
    prof = jd.depth_profile(x, y, kind, DX, columns(nx), 0.0)
    loc = jm.locate_jump(prof.x, prof.depth, y1, y2)
    level = y1 + jm.TOE_FRACTION * (y2 - y1)

    def x_of(level_: float) -> float:
        return x0 + ell * math.atanh(2.0 * (level_ - y1) / (y2 - y1) - 1.0)

    assert x_of(level - 0.5 * DX) - DX <= loc.x_toe <= x_of(level + 0.5 * DX) + DX
    end = jm.END_FRACTION * y2
    assert x_of(end - 0.5 * DX) - DX <= loc.x_end <= x_of(min(end + 0.5 * DX, y2 - 1e-9)) + DX


# --- energy budget -----------------------------------------------------------------------------


def test_jump_measures_belanger_profile() -> None:
    y1, v1 = 0.025, 2.2
    ref = belanger(y1, v1, G)
    q = y1 * v1
    d = tanh_profile(y1, ref.y2, 1.0, 0.03)[0]
    xc = np.arange(0.0, 2.0, 0.01) + 0.005
    prof = jd.DepthProfile(x=xc, eta=d(xc), datum=np.zeros_like(xc), depth=d(xc))
    m = jd.jump_measures(prof, 0.3, 1.8, q, G)  # 23 ell from the toe: tanh = +-1 to 1e-19
    assert m.valid
    assert m.y1 == pytest.approx(y1, rel=1e-14) and m.y2 == pytest.approx(ref.y2, rel=1e-14)
    assert m.V1 == pytest.approx(v1, rel=1e-14) and m.F1 == pytest.approx(ref.F1, rel=1e-13)
    assert m.E1 == pytest.approx(y1 + q**2 / (2 * G * y1**2), rel=1e-14)
    assert m.E2 == pytest.approx(ref.y2 + q**2 / (2 * G * ref.y2**2), rel=1e-14)
    # Belanger's head loss (y2 - y1)^3 / (4 y1 y2): an independent formula for E1 - E2
    assert m.EL == pytest.approx(ref.EL, rel=1e-10)
    assert m.EL_over_E1 == pytest.approx(ref.EL_over_E1, rel=1e-10)
    assert m.efficiency == pytest.approx(ref.efficiency, rel=1e-10)
    assert m.y2_belanger == pytest.approx(ref.y2, rel=1e-12)
    assert m.EL_belanger == pytest.approx(ref.EL, rel=1e-12)
    assert m.to_dict()["F1"] == m.F1
    # one discharge per section
    m2 = jd.jump_measures((xc, d(xc)), 0.3, 1.8, (q, 0.9 * q), G)
    assert m2.q2 == pytest.approx(0.9 * q) and m2.V2 == pytest.approx(0.9 * q / ref.y2)
    assert m2.E1 == m.E1 and m2.E2 < m.E2


def test_jump_measures_missing_data_is_invalid_not_an_error() -> None:
    xc = np.arange(10) * 0.1
    dep = np.full(10, 0.05)
    dep[8:] = np.nan
    m = jd.jump_measures((xc, dep), 0.1, 0.85, 0.01)  # y2 section beyond the water
    assert not m.valid and math.isnan(m.E2) and math.isnan(m.EL) and m.y1 == 0.05
    assert not jd.jump_measures((xc, dep), 0.1, 0.5, math.nan).valid
    with pytest.raises(InputError, match="y2_section"):
        jd.jump_measures((xc, dep), 0.5, 0.1, 0.01)


# --- vorticity ---------------------------------------------------------------------------------


def ref_vorticity(x, y, u, v, vol, xg, yg, h, kernel, shepard_min=jd.SHEPARD_MIN):
    """Brute-force vorticity at every node: pair matrices and np.linalg.solve per node."""
    gx_, gy_ = np.meshgrid(xg, yg)
    px = gx_.ravel()[:, None]
    py = gy_.ravel()[:, None]
    rx = px - x[None, :]  # r - r_j
    ry = py - y[None, :]
    r = np.hypot(rx, ry)
    w = ref_w(kernel, r, h)
    fac = np.divide(ref_dwdr(kernel, r, h), r, out=np.zeros_like(r), where=r > 0)
    gradx = rx * fac  # grad_r W(r - r_j)
    grady = ry * fac
    shep = (vol * w).sum(axis=1)
    om = np.full(px.shape[0], np.nan)
    for a in np.flatnonzero(shep >= shepard_min):
        wa = vol * w[a]
        s0 = wa.sum()
        off = np.stack([-rx[a], -ry[a]])  # d_j = r_j - r
        dbar = (off * wa).sum(axis=1) / s0
        gmat = np.stack([vol * gradx[a], vol * grady[a]])  # (2, n)
        mmat = gmat @ (off - dbar[:, None]).T
        gu = np.linalg.solve(mmat, gmat @ (u - (wa * u).sum() / s0))
        gv = np.linalg.solve(mmat, gmat @ (v - (wa * v).sum() / s0))
        om[a] = gv[0] - gu[1]
    return om.reshape(gx_.shape), shep.reshape(gx_.shape)


def random_cloud(n: int, seed: int):
    """Jittered lattice block (+-0.3 DX) with a few boundary particles and varied densities."""
    rng = np.random.default_rng(seed)
    side = int(math.ceil(math.sqrt(n)))
    gx, gy = np.meshgrid(np.arange(side) * DX, np.arange(side) * DX)
    x = gx.ravel()[:n] + rng.uniform(-0.3, 0.3, n) * DX
    y = gy.ravel()[:n] + rng.uniform(-0.3, 0.3, n) * DX
    rho = RHO0 * (1.0 + rng.uniform(-0.02, 0.02, n))
    kind = np.where(rng.uniform(size=n) < 0.1, BOUNDARY, FLUID).astype(np.int8)
    u = rng.normal(0.0, 0.3, n)
    v = rng.normal(0.0, 0.3, n)
    return x, y, u, v, rho, kind


@pytest.mark.parametrize("name", list(KINDS))
@pytest.mark.parametrize("seed", [3, 4])
def test_vorticity_matches_brute_force(name: str, seed: int) -> None:
    x, y, u, v, rho, kind = random_cloud(64, seed)
    xg = np.linspace(-0.03, 0.1, 11)
    yg = np.linspace(-0.03, 0.1, 9)
    om, shep = jd.vorticity_grid(x, y, u, v, rho, kind, MASS, H, xg, yg, kernel=KINDS[name],
                                 return_shepard=True)
    f = kind == FLUID
    want, wshep = ref_vorticity(x[f], y[f], u[f], v[f], MASS / rho[f], xg, yg, H, KINDS[name])
    np.testing.assert_allclose(shep, wshep, rtol=1e-12, atol=1e-14)
    np.testing.assert_array_equal(np.isnan(om), np.isnan(want))
    assert np.isnan(om).any() and np.isfinite(om).sum() > 20  # water and dry nodes
    scale = float(np.nanmax(np.abs(want)))
    np.testing.assert_allclose(om, want, rtol=0, atol=1e-9 * scale)


@pytest.mark.parametrize("name", list(KINDS))
def test_vorticity_solid_body_rotation_exact(name: str) -> None:
    # a free-surface block rotating rigidly: omega = 2 Omega at every water node, including the
    # nodes near the surface and the sides where the support is truncated
    omega0, xc, yc = 1.7, 0.11, 0.05
    def eta(x):
        return np.full_like(x, 0.12)
    x, y, kind = lattice(eta, nx=30)
    u = -omega0 * (y - yc)
    v = omega0 * (x - xc)
    xg = np.linspace(-0.04, 0.34, 39)
    yg = np.arange(-0.04, 0.2001, 0.0025)
    om, shep = jd.vorticity_grid(x, y, u, v, np.full(x.size, RHO0), kind, MASS, H, xg, yg,
                                 kernel=KINDS[name], return_shepard=True)
    water = np.isfinite(om)
    np.testing.assert_array_equal(water, shep >= jd.SHEPARD_MIN)
    np.testing.assert_allclose(om[water], 2.0 * omega0, rtol=1e-10)
    gx, gy = np.meshgrid(xg, yg)
    # away from the sides the Shepard sum crosses 0.5 within 0.1 DX of the surfaces (DX/2
    # outside the outer rows): the water nodes are those inside the water, truncated supports
    # near the surfaces included
    mid = (gx > 0.05) & (gx < 0.25)
    inside = mid & (gy > y.min() - 0.4 * DX) & (gy < y.max() + 0.4 * DX)
    assert np.all(water[inside]) and np.any(inside & (gy > y.max()))
    assert not np.any(water[mid & ((gy > y.max() + 0.6 * DX) | (gy < y.min() - 0.6 * DX))])
    assert 0.99 < np.max(shep) < 1.03  # ~1 in the bulk (Wendland lattice excess ~1 %)


def test_vorticity_linear_fields_on_disordered_particles() -> None:
    # any linear field is exact on any arrangement: shear with a large mean flow, and a
    # general linear field (omega = c - b), on a jittered cloud with varied densities
    x, y, _, _, rho, kind = random_cloud(144, 7)
    xg = np.linspace(0.0, 0.11, 12)
    yg = np.linspace(0.0, 0.11, 12)
    shear = 3.1
    u = 5.0 + shear * y
    v = np.full(x.size, -0.4)
    om = jd.vorticity_grid(x, y, u, v, rho, kind, MASS, H, xg, yg)
    water = np.isfinite(om)
    assert water.sum() > 100
    np.testing.assert_allclose(om[water], -shear, rtol=1e-9)
    a, b, c, dd = 0.7, -1.9, 2.3, 0.4
    om2 = jd.vorticity_grid(x, y, a * x + b * y, c * x + dd * y, rho, kind, np.full(x.size, MASS),
                            H, xg, yg)
    np.testing.assert_allclose(om2[np.isfinite(om2)], c - b, rtol=1e-9)


def test_vorticity_nonlinear_field_converges() -> None:
    # u = U sin(k y): omega = -U k cos(k y); the corrected gradient is second-order accurate
    # in the bulk of a lattice, so the interior error falls ~4x when h halves
    errs = []
    for dx in (0.02, 0.01):
        h = 1.3 * dx
        def eta(x):
            return np.full_like(x, 0.4)
        x, y, kind = lattice(eta, nx=int(round(0.4 / dx)), dx=dx)
        k = 2.0 * math.pi / 0.4
        xg = np.linspace(0.1, 0.3, 9)
        yg = np.linspace(0.1, 0.3, 9)
        om = jd.vorticity_grid(x, y, np.sin(k * y), np.zeros_like(y), np.full(x.size, RHO0),
                               kind, RHO0 * dx * dx, h, xg, yg)
        errs.append(np.max(np.abs(om + k * np.cos(k * yg)[:, None])))
    assert errs[1] < 0.05 * k and errs[0] / errs[1] > 3.0


_JIT_SCRIPT = """
import json
import numpy as np
from sph.measurement import jump_diagnostics as jd


def run():
    rng = np.random.default_rng(11)
    n, dx = 40, 0.01
    gx, gy = np.meshgrid(np.arange(7) * dx, np.arange(6) * dx)
    x = gx.ravel()[:n] + rng.uniform(-0.3, 0.3, n) * dx
    y = gy.ravel()[:n] + rng.uniform(-0.3, 0.3, n) * dx
    u = rng.normal(0.0, 0.3, n)
    v = rng.normal(0.0, 0.3, n)
    rho = 1000.0 * (1.0 + rng.uniform(-0.02, 0.02, n))
    kind = np.zeros(n, dtype=np.int8)
    xg = np.linspace(-0.02, 0.08, 8)
    yg = np.linspace(-0.02, 0.07, 7)
    om, sh = jd.vorticity_grid(x, y, u, v, rho, kind, 0.1, 0.013, xg, yg, return_shepard=True)
    eta = jd.free_surface(x, y, kind, dx, np.linspace(-0.01, 0.07, 5))
    return {"kernel": type(jd._vorticity_scatter).__name__, "omega": om.ravel().tolist(),
            "shepard": sh.ravel().tolist(), "eta": eta.tolist()}


if __name__ == "__main__":
    print(json.dumps(run()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernels")
def test_disable_jit_gives_same_results(plain_and_jit) -> None:
    # the same small case as plain Python (NUMBA_DISABLE_JIT=1) and compiled: the loops are
    # serial and evaluate the same expressions in the same order; the kernels use fast-math
    # (FMA, reassociation), so allow ~1e-12 of the scale
    plain, jit = plain_and_jit(_JIT_SCRIPT, "run")
    assert plain["kernel"] == "function" and jit["kernel"] != "function"
    for key in ("omega", "shepard", "eta"):
        a = np.asarray(plain[key], dtype=float)
        b = np.asarray(jit[key], dtype=float)
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b))
        assert np.isfinite(b).sum() > 3
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.nanmax(np.abs(b)))


# --- bed shear stress --------------------------------------------------------------------------


@pytest.mark.parametrize("slope", [0.0, 0.5])
def test_bed_shear_linear_profile_exact(slope: float) -> None:
    # u_t = gamma d along the bed: every particle of the band gives rho nu gamma exactly
    z0, gamma, nu, nx = 0.02, 40.0, 1.0e-6, 50
    def bed(x):
        return z0 + slope * x
    def eta(x):
        return bed(x) + 0.1
    x, y, kind = lattice(eta, bed=bed, nx=nx, y_lo=z0)
    norm = math.sqrt(1.0 + slope * slope)
    d = (y - bed(x)) / norm
    u = gamma * d / norm
    v = gamma * d * slope / norm
    rho = np.full(x.size, RHO0)
    edges = columns(nx, 5)
    res = jd.bed_shear_stress(x, y, u, v, rho, kind, DX, edges, bed, nu=nu)
    np.testing.assert_allclose(res["tau"], RHO0 * nu * gamma, rtol=1e-9)
    in_band = (d > 0) & (d < DX)
    want = np.histogram(x[in_band], bins=edges)[0]
    np.testing.assert_array_equal(res["count"], want)
    assert want.min() >= 1
    # eddy viscosity per particle, reversed flow, boundary particles ignored
    nut = np.full(x.size, 3.0e-6)
    kind2 = kind.copy()
    kind2[d > 5 * DX] = BOUNDARY  # far from the band: must not matter either way
    res2 = jd.bed_shear_stress(x, y, -u, -v, rho, kind2, DX, edges, bed, nu=nu, nu_t=nut)
    np.testing.assert_allclose(res2["tau"], -RHO0 * (nu + 3.0e-6) * gamma, rtol=1e-9)


def test_bed_shear_band_and_empty_bins() -> None:
    def eta(x):
        return np.full_like(x, 0.05)
    x, y, kind = lattice(eta, nx=20)
    u = np.where(y < DX, 1e-3, 1.0)  # the second row moves fast: it must be outside the band
    rho = np.full(x.size, RHO0)
    kind[(y < DX) & (x < 0.05)] = BOUNDARY  # first row of the first 5 columns is wall
    edges = np.array([0.0, 0.05, 0.1, 0.2, 0.3])
    res = jd.bed_shear_stress(x, y, u, np.zeros_like(u), rho, kind, DX, edges, 0.0)
    assert math.isnan(res["tau"][0]) and res["count"][0] == 0  # wall and fast row only
    np.testing.assert_allclose(res["tau"][1:3], RHO0 * 1e-6 * 1e-3 / (0.5 * DX), rtol=1e-12)
    assert math.isnan(res["tau"][3])  # no particles at all
    wide = jd.bed_shear_stress(x, y, u, np.zeros_like(u), rho, kind, DX, edges, 0.0,
                               band=2 * DX)
    assert wide["tau"][1] > 100 * res["tau"][1]


# --- steady state and time averages ------------------------------------------------------------


def ref_steady(t, s, window, rel_tol, abs_tol=0.0, max_missing=0.5):
    """The rule of steady_window, written as a plain loop over window ends."""
    ok = []
    starts = []
    for e in range(t.size):
        if t[e] - window < t[0] - 1e-12 * window:
            continue
        win = (t >= t[e] - window) & (t <= t[e])
        h1 = win & (t < t[e] - 0.5 * window)
        h2 = win & (t >= t[e] - 0.5 * window)
        a = s[h1][np.isfinite(s[h1])]
        b = s[h2][np.isfinite(s[h2])]
        good = (a.size >= 3 and b.size >= 3
                and np.count_nonzero(~np.isfinite(s[win])) <= max_missing * win.sum())
        if good:
            m = np.concatenate([a, b]).mean()
            good = abs(b.mean() - a.mean()) <= max(rel_tol * abs(m), abs_tol)
        ok.append(good)
        starts.append(t[win][0])
    if not ok or not ok[-1]:
        return math.nan
    k = len(ok) - 1
    while k > 0 and ok[k - 1]:
        k -= 1
    return starts[k]


@pytest.mark.parametrize("with_nan", [False, True])
def test_steady_window_relaxation(with_nan: bool) -> None:
    t = np.linspace(0.0, 20.0, 401)
    s = 3.0 * (1.0 - np.exp(-t / 1.5)) + 0.01 * np.sin(7.0 * t)
    if with_nan:
        s = s.copy()
        s[np.random.default_rng(0).uniform(size=t.size) < 0.2] = np.nan
    sw = jm.steady_window(t, s, 4.0, 2e-3)
    want = ref_steady(t, s, 4.0, 2e-3)
    assert sw.steady and sw.reason == "" and sw.t_start == want
    # the drift of the exponential alone, e^{-t/1.5}(...) ~ 2e-3 * 3, bounds t_start
    assert 5.0 < sw.t_start < 12.0
    finite = np.isfinite(sw.drift)
    assert np.all(sw.drift[finite][-10:] <= sw.tolerance[finite][-10:])


def test_steady_window_resets_after_late_change_and_flags_failure() -> None:
    t = np.linspace(0.0, 30.0, 601)
    s = np.where(t < 18.0, 1.0, 1.2)
    sw = jm.steady_window(t, s, 3.0, 1e-3)
    assert sw.steady and sw.t_start >= 18.0 - 1e-12
    assert sw.t_start == ref_steady(t, s, 3.0, 1e-3)
    ramp = jm.steady_window(t, 1.0 + 0.1 * t, 3.0, 1e-3)
    assert not ramp.steady and math.isnan(ramp.t_start) and "not steady" in ramp.reason
    short = jm.steady_window(t[:20], s[:20], 3.0, 1e-3)
    assert not short.steady and "shorter" in short.reason
    holes = s.copy()
    holes[-70:] = np.nan
    gone = jm.steady_window(t, holes, 3.0, 1e-3)
    assert not gone.steady and "missing" in gone.reason
    # a series around zero: only an absolute bound can accept it
    wiggle = 1e-4 * np.sin(5.0 * t)
    assert not jm.steady_window(t, wiggle, 3.0, 1e-2).steady
    assert jm.steady_window(t, wiggle, 3.0, 1e-2, abs_tol=1e-3).t_start == 0.0


def ar1(n: int, phi: float, sigma: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    e = rng.normal(0.0, sigma * math.sqrt(1.0 - phi * phi), n)
    x = np.empty(n)
    x[0] = rng.normal(0.0, sigma)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + e[i]
    return x


def test_time_statistics_white_and_correlated_noise() -> None:
    n = 40000
    t = np.arange(n) * 0.01
    white = 5.0 + np.random.default_rng(1).normal(0.0, 2.0, n)
    st = jm.time_statistics(t, white, 0.0)
    assert st.n == n and st.n_missing == 0
    assert abs(st.mean - 5.0) < 4.0 * 2.0 / math.sqrt(n)
    assert st.std == pytest.approx(2.0, rel=0.03)
    assert st.sem == pytest.approx(2.0 / math.sqrt(n), rel=0.2) and 0.7 * n <= st.n_eff <= n
    # AR(1), phi = 0.9: n_eff = n (1 - phi) / (1 + phi) = n / 19; 200 batches of 200 samples
    # (20 correlation times each) estimate it to ~5 % (+ a few % batch-size bias)
    phi = 0.9
    red = ar1(n, phi, 1.0, 2)
    sc = jm.time_statistics(t, red, 0.0)
    want_sem = math.sqrt((1 + phi) / (1 - phi) / n)
    assert sc.sem == pytest.approx(want_sem, rel=0.25)
    assert sc.n_eff == pytest.approx(n / 19.0, rel=0.35)
    # the iid formula would claim a 4x smaller error
    assert sc.sem > 3.0 * sc.std / math.sqrt(n)
    assert "+-" in str(sc)


def test_time_statistics_window_nans_and_small_samples() -> None:
    t = np.arange(10.0)
    s = np.array([9.0, 9.0, 1.0, np.nan, 2.0, 3.0, np.nan, 4.0, 5.0, 6.0])
    st = jm.time_statistics(t, s, 2.0, 9.0)
    assert st.n == 6 and st.n_missing == 2
    assert st.mean == pytest.approx(3.5) and st.std == pytest.approx(np.std([1, 2, 3, 4, 5, 6],
                                                                            ddof=1))
    assert math.isfinite(st.sem) and st.sem >= st.std / math.sqrt(6)
    assert jm.time_average(t, s, 2.0, 9.0) == (st.mean, st.std)
    few = jm.time_statistics(t, s, 7.0, 8.0)
    assert few.n == 2 and math.isfinite(few.std) and math.isnan(few.sem)
    none = jm.time_statistics(t, s, 6.0, 6.5)
    assert none.n == 0 and none.n_missing == 1 and math.isnan(none.mean)
    with pytest.raises(InputError, match="t0"):
        jm.time_statistics(t, s, math.nan)
    with pytest.raises(InputError, match="t1"):
        jm.time_statistics(t, s, 5.0, 2.0)


# --- specific energy series --------------------------------------------------------------------


def test_specific_energy_series() -> None:
    nx = 20
    series = jd.SpecificEnergySeries((10 + 0.5) * DX, DX, 0.0, G)
    times = [0.0, 0.1, 0.2, 0.3]
    depths = [6 * DX, 8 * DX, 8 * DX, 8 * DX]
    qs = [0.02, 0.03, 0.031, 0.029]
    for tk, dk, qk in zip(times, depths, qs, strict=True):
        def eta(x, dk=dk):
            return np.full_like(x, dk)
        x, y, kind = lattice(eta, nx=nx)
        e = series.add(tk, x, y, np.full(x.size, qk / dk), kind, MASS)
        assert e == pytest.approx(dk + qk**2 / (2 * G * dk**2), rel=1e-12)
    assert len(series) == 4
    np.testing.assert_allclose(series.values("depth"), depths, rtol=1e-12)
    np.testing.assert_allclose(series.values("discharge"), qs, rtol=1e-12)
    st = series.statistics(0.1)
    assert st["discharge"].n == 3 and st["discharge"].mean == pytest.approx(0.03)
    # a state with no water at the section: NaN, counted as missing
    x, y, kind = lattice(lambda x: np.where(x < 0.05, 0.05, 0.0), nx=nx)
    assert math.isnan(series.add(0.4, x, y, np.ones_like(x), kind, MASS))
    assert series.statistics(0.1)["energy"].n_missing == 1
    with pytest.raises(InputError, match="later"):
        series.add(0.4, x, y, np.ones_like(x), kind, MASS)
    with pytest.raises(InputError, match="quantity"):
        series.values("froude")


# --- input errors ------------------------------------------------------------------------------


def test_bad_input_names_the_argument() -> None:
    def eta(x):
        return np.full_like(x, 0.05)
    x, y, kind = lattice(eta, nx=10)
    edges = columns(10)
    cases = [
        (lambda: jd.free_surface(x, y[:-1], kind, DX, edges), "y"),
        (lambda: jd.free_surface(x, y, kind.astype(float), DX, edges), "kind"),
        (lambda: jd.free_surface(x, y, kind, -DX, edges), "dx"),
        (lambda: jd.free_surface(x, y, kind, DX, edges[::-1]), "x_edges"),
        (lambda: jd.free_surface(np.where(x > 0.05, np.nan, x), y, kind, DX, edges), "x"),
        (lambda: jd.depth(x, y, kind, DX, edges, 0.0, datum="bed"), "datum"),
        (lambda: jd.depth(x, y, kind, DX, edges, lambda z: np.zeros(3)), "bed_z"),
        (lambda: jd.depth(x, y, kind, DX, edges, "flat"), "bed_z"),
        (lambda: jd.section_flow(x, y, y, kind, -1.0, 0.05, DX, 0.0), "mass"),
        (lambda: jd.section_flow(x, y, y, kind, MASS, 0.05, DX, 0.0, rho=np.zeros(x.size)),
         "rho"),
        (lambda: jd.vorticity_grid(x, y, y, y, y + 1, kind, MASS, H, edges, edges[::-1]), "yg"),
        (lambda: jd.vorticity_grid(x, y, y, y, y + 1, kind, MASS, 0.0, edges, edges), "h"),
        (lambda: jm.toe_position(edges[:-1], np.ones(3), 0.01, 0.1), "depth"),
        (lambda: jm.toe_position(edges, edges, 0.01, 0.1, fraction=1.5), "fraction"),
        (lambda: jm.steady_window(edges, edges[:-1], 1.0, 0.1), "series"),
        (lambda: jm.steady_window(edges, edges, -1.0, 0.1), "window"),
        (lambda: jd.bed_shear_stress(x, y, y, y, y + 1, kind, DX, edges, 0.0, nu=-1.0), "nu"),
    ]
    for call, name in cases:
        with pytest.raises(InputError, match=name):
            call()


def test_uniform_stream_depth_of_a_momentum_flux() -> None:
    """The uniform stream's depth for a momentum flux M (per unit width and density) and a
    discharge: M = g m with m the momentum function, so the inverse of g * momentum_function;
    NaN (not an error) where no stream carries M: below the critical minimum, or not finite."""
    from reference.hydraulics import critical_depth, momentum_function

    g, q = 9.81, 0.4
    for y in (0.3, 0.5, 1.0):
        assert jd.uniform_stream_depth(g * momentum_function(y, q, g), q, g) == pytest.approx(
            y, rel=1e-10)
    yc = critical_depth(q, g)
    assert math.isnan(jd.uniform_stream_depth(0.99 * 1.5 * g * yc * yc, q, g))
    assert math.isnan(jd.uniform_stream_depth(math.nan, q, g))
    assert math.isnan(jd.uniform_stream_depth(0.0, 0.0, g))


# --- lengths of the time-averaged jump ---------------------------------------------------------
# Levelling points and stagnation points of analytic profiles: where the band test binds, the
# end is a linear interpolation of the depth between the bracketing columns, so the bound is
# interp_bound (as for the toe); where the answer is exact in exact arithmetic (a kink on a
# column centre, a linear velocity), 1e-9 m is far above round-off and far below a column.


def test_local_slope_is_exact_for_lines_and_centred_parabolas() -> None:
    """The least-squares slope is exact for a straight line (with gaps in x), and over a window
    centred on x it is exact for a parabola too (its even part has no covariance with x)."""
    rng = np.random.default_rng(3)
    x = np.sort(rng.choice(np.arange(300) * 0.01, 200, replace=False))
    np.testing.assert_allclose(jm.local_slope(x, 0.3 * x + 1.0, 0.1), 0.3, rtol=1e-9)
    xu = np.arange(300) * 0.01
    s = jm.local_slope(xu, 2.0 * xu ** 2 - xu, 0.1)
    inner = (xu >= 0.05) & (xu <= xu[-1] - 0.05)  # windows symmetric about x
    np.testing.assert_allclose(s[inner], 4.0 * xu[inner] - 1.0, rtol=0, atol=1e-9)
    # an isolated point has no slope
    assert np.isnan(jm.local_slope(np.array([0.0, 1.0, 1.01]), np.zeros(3), 0.1)[0])


@pytest.mark.parametrize("bed", ["flat", "corrugated"])
def test_levelling_point_of_a_tanh_rise(bed: str) -> None:
    """A tanh rise from y1 to y2 levels out where its deficit y2 - d falls to LEVEL_BAND y2,
    x0 + ell atanh(1 - 2 band y2 / (y2 - y1)), once its slope there is below the bound; the
    depth is measured from the datum (an array over a corrugated bed) and columns without
    water are skipped."""
    y1, y2, x0, ell = 0.1, 0.5, 2.0, 1.5
    d, d1, d2 = tanh_profile(y1, y2, x0, ell)
    xc = np.arange(0.0, 7.0, 0.01) + 0.004
    datum = np.zeros_like(xc) if bed == "flat" else triangle_bed(0.03, 0.2)(xc) - 0.03
    eta = d(xc) + datum
    eta[10:60:7] = np.nan
    want = x0 + ell * math.atanh(1.0 - 2.0 * jm.LEVEL_BAND * y2 / (y2 - y1))
    # the band binds: the fitted slope (a weighted mean of d' over its window) stays below
    # the bound from one window upstream of the answer on
    half = 0.5 * jm.LEVEL_BASE_Y2 * y2
    assert np.max(d1(np.linspace(want - half - 0.01, xc[-1], 2001))) < jm.LEVEL_SLOPE
    x_toe = x0 - ell
    got = jm.levelling_point(xc, eta, datum, x_toe, y2)
    i = np.searchsorted(xc, want)
    assert got.found and got.reason == ""
    assert abs(got.x_end - want) <= interp_bound(d1, d2, xc[i - 1], xc[i]) + 1e-12
    assert got.length == pytest.approx(got.x_end - x_toe, abs=1e-12)


def test_levelling_point_passes_a_crest_overshoot() -> None:
    """A rise that overshoots y2 by 6 % in a crest and decays back: the end is where the crest
    has come back within the band for good (the root of d = (1 + band) y2 past the crest),
    not the first entry into the band on the rise nor the first 0.95 y2 (jump_end)."""
    from scipy.optimize import brentq

    y1, y2, x0, ell = 0.1, 0.5, 1.0, 0.2
    a, amp, xb, sig = 0.5 * (y2 - y1), 0.06 * y2, 2.0, 2.0

    def d(x):
        return y1 + a * (1.0 + np.tanh((x - x0) / ell)) + amp * np.exp(-((x - xb) / sig) ** 2)

    def d1(x):
        s, b = (x - x0) / ell, (x - xb) / sig
        return a / ell / np.cosh(s) ** 2 - 2.0 * amp * b / sig * np.exp(-b * b)

    def d2(x):
        s, b = (x - x0) / ell, (x - xb) / sig
        return (-2.0 * a / ell ** 2 * np.tanh(s) / np.cosh(s) ** 2
                + amp * (4.0 * b * b - 2.0) / sig ** 2 * np.exp(-b * b))

    xc = np.arange(0.0, 9.0, 0.01) + 0.004
    want = brentq(lambda x: d(x) - (1.0 + jm.LEVEL_BAND) * y2, xb, 8.0, xtol=1e-14)
    half = 0.5 * jm.LEVEL_BASE_Y2 * y2
    assert np.max(np.abs(d1(np.linspace(want - half - 0.01, xc[-1], 2001)))) < jm.LEVEL_SLOPE
    got = jm.levelling_point(xc, d(xc), 0.0, x0, y2)
    i = np.searchsorted(xc, want)
    assert got.found
    assert abs(got.x_end - want) <= interp_bound(d1, d2, xc[i - 1], xc[i]) + 1e-12
    # the instantaneous end takes the rise to the crest
    assert jm.jump_end(xc, d(xc), y2, x0) < xb < got.x_end


def test_levelling_point_where_the_slope_bound_binds() -> None:
    """A ramp of slope 2 max_slope that reaches y2 at a kink on a column centre, flat beyond:
    within the band for band y2 / (2 max_slope) upstream of the kink, but there the fitted
    slope exceeds the bound; over a window centred on the kink it is exactly the bound (the
    ramp half holds half the window's second moment), so the end is the kink."""
    y2, s_max, dx = 0.5, jm.LEVEL_SLOPE, 0.01
    xc = (np.arange(600) + 0.5) * dx
    xk = xc[300]
    d = np.where(xc < xk, y2 + 2.0 * s_max * (xc - xk), y2)
    assert np.count_nonzero((xc < xk) & (np.abs(d - y2) <= jm.LEVEL_BAND * y2)) >= 20
    got = jm.levelling_point(xc, d, 0.0, 0.5, y2, max_slope=s_max)
    assert got.found and abs(got.x_end - xk) < 1e-9
    # the slope binds, not the band: a 4 times tighter band gives the same end
    assert jm.levelling_point(xc, d, 0.0, 0.5, y2, band=0.005).x_end == pytest.approx(
        got.x_end, abs=1e-9)


@pytest.mark.parametrize("case", ["still rising", "wrong level", "no toe", "no rise"])
def test_levelling_point_never_reached_is_nan_with_reason(case: str) -> None:
    y1, y2 = 0.1, 0.5
    xc = np.arange(0.0, 6.0, 0.01) + 0.005
    d, _, _ = tanh_profile(y1, y2, 2.0, 0.3)
    x_toe, eta, words = 1.7, d(xc), "not levelled"
    if case == "still rising":
        eta = tanh_profile(y1, y2, 5.6, 0.3)[0](xc)
    elif case == "wrong level":
        eta = tanh_profile(y1, 1.05 * y2, 2.0, 0.3)[0](xc)
        words = "depth"
    elif case == "no toe":
        x_toe, words = math.nan, "no toe"
    else:
        eta, words = np.full_like(xc, y2), "level from the toe"
    got = jm.levelling_point(xc, eta, 0.0, x_toe, y2)
    assert not got.found and math.isnan(got.x_end) and math.isnan(got.length)
    assert words in got.reason


def test_levelling_point_rejects_bad_input() -> None:
    xc = np.arange(10) * 0.1
    eta = np.full(10, 0.5)
    for kw, name in ((dict(band=1.0), "band"), (dict(max_slope=0.0), "max_slope"),
                     (dict(slope_base=-1.0), "slope_base")):
        with pytest.raises(InputError, match=name):
            jm.levelling_point(xc, eta, 0.0, 0.2, 0.5, **kw)
    with pytest.raises(InputError, match="eta"):
        jm.levelling_point(xc, eta[:-1], 0.0, 0.2, 0.5)
    with pytest.raises(InputError, match="datum"):
        jm.levelling_point(xc, eta, np.zeros(3), 0.2, 0.5)
    bad = eta.copy()
    bad[3] = np.inf
    with pytest.raises(InputError, match="infinite"):
        jm.levelling_point(xc, bad, 0.0, 0.2, 0.5)


def test_stagnation_point_of_a_linear_reverse_flow() -> None:
    """Forward jet upstream of the toe, then u = a (x - x_s) (reverse flow turning forward):
    the stagnation point is x_s exactly, also across columns without samples."""
    xc = np.arange(0.0, 4.0, 0.02) + 0.01
    x_toe, xs = 1.03, 1.8
    u = np.where(xc < x_toe, 3.0, 0.8 * (xc - xs))
    got = jm.stagnation_point(xc, u, x_toe)
    assert got.found and abs(got.x_end - xs) < 1e-9
    assert got.length == pytest.approx(xs - x_toe, abs=1e-9)
    holes = u.copy()
    holes[(xc > xs - 0.05) & (xc < xs + 0.05)] = np.nan
    assert abs(jm.stagnation_point(xc, holes, x_toe).x_end - xs) < 1e-9


def test_stagnation_point_takes_the_last_turn_to_forward_flow() -> None:
    """A mean flickering in sign around the stagnation point: the end is the last change to
    forward flow (after it u stays > 0), interpolated to u = 0."""
    xc = np.arange(12) * 0.1
    u = np.array([2.0, -0.5, -0.4, -0.2, 0.02, -0.01, 0.03, 0.2, 0.3, 0.3, 0.3, 0.3])
    got = jm.stagnation_point(xc, u, 0.05)
    assert got.x_end == pytest.approx(0.5 + 0.01 / 0.04 * 0.1, abs=1e-12)


@pytest.mark.parametrize("case", ["no roller", "roller upstream", "reversed to the end"])
def test_stagnation_point_missing_is_nan_with_reason(case: str) -> None:
    xc = np.arange(50) * 0.1
    u = np.full(50, 0.5)
    x_toe, words = 1.0, "no reverse"
    if case == "roller upstream":
        u[3:8] = -0.3  # reverse flow only upstream of the toe
    elif case == "reversed to the end":
        u[12:] = -0.1
        words = "still reversed"
    got = jm.stagnation_point(xc, u, x_toe)
    assert not got.found and math.isnan(got.length) and words in got.reason
    assert "no toe" in jm.stagnation_point(xc, u, math.nan).reason


@pytest.mark.parametrize("rows", [1, 2])
def test_surface_velocity_of_the_top_rows(rows: int) -> None:
    """On a lattice under a sloping surface with u = 2 y + x, the layer of thickness
    (rows + 0.2) dx below the column's surface (top particle + dx/2) holds the top `rows`
    particles, whose mean u is known; spray above the surface, other kinds and columns
    without a surface do not count."""
    def eta_fn(x):
        return 0.05 + 0.3 * x

    x, y, kind = lattice(eta_fn, nx=40)
    u = 2.0 * y + x
    edges = columns(40)
    eta = jd.free_surface(x, y, kind, DX, edges)
    top = eta - 0.5 * DX
    xc = 0.5 * (edges[:-1] + edges[1:])
    want = 2.0 * (top - 0.5 * (rows - 1) * DX) + xc
    # a boundary particle in column 3's layer, and a droplet just above column 5's surface
    # (spray that the surface scan dropped)
    xs = np.concatenate([x, [xc[3], xc[5]]])
    ys = np.concatenate([y, [top[3], eta[5] + 0.3 * DX]])
    us = np.concatenate([u, [99.0, 99.0]])
    ks = np.concatenate([kind, np.array([BOUNDARY, FLUID], dtype=np.int8)])
    eta[7] = np.nan
    got = jd.surface_velocity(xs, ys, us, ks, edges, eta, (rows + 0.2) * DX)
    ok = np.arange(40) != 7
    np.testing.assert_allclose(got[ok], want[ok], rtol=0, atol=1e-12)
    assert np.isnan(got[7])


# --- force of the bed on the water -------------------------------------------------------------


def _particle_set(n: int, x0: float, x1: float, y0: float, y1: float,
                  rng: np.random.Generator, moving: bool = True) -> dict[str, np.ndarray]:
    """Random particles in a box: velocities ~ N(0, 1 m/s), densities within 2 % of rho0,
    pressures 0-5 kPa."""
    return {"x": rng.uniform(x0, x1, n), "y": rng.uniform(y0, y1, n),
            "u": rng.normal(0.0, 1.0, n) * moving, "v": rng.normal(0.0, 1.0, n) * moving,
            "rho": RHO0 * (1.0 + rng.uniform(-0.02, 0.02, n)), "p": rng.uniform(0.0, 5e3, n)}


def ref_wall_force(f: dict, w: dict, kernel: int, c0: float, alpha: float, nu: np.ndarray,
                   wv: float) -> tuple[np.ndarray, float]:
    """Brute force over all (fluid, wall) pairs, in the notation of sph.engine.physics' docstring:
    a_i = -sum_j m (p_i/rho_i^2 + p_j/rho_j^2 + w Pi_ij) grad_i W_ij + w laminar, with
    Pi_ij = -alpha c0 mu_ij / rhobar_ij for mu_ij < 0; force = m a_i. Returns the force
    (F_x, F_y) [N/m] and the sum of the magnitudes of its pair terms (a round-off scale)."""
    rx = f["x"][:, None] - w["x"][None, :]
    ry = f["y"][:, None] - w["y"][None, :]
    vx = f["u"][:, None] - w["u"][None, :]
    vy = f["v"][:, None] - w["v"][None, :]
    r = np.hypot(rx, ry)
    inside = (r < 2.0 * H) & (r > 0.0)
    dwdr = ref_dwdr(kernel, np.where(inside, r, H), H)
    gx = np.where(inside, dwdr * rx / np.where(inside, r, 1.0), 0.0)
    gy = np.where(inside, dwdr * ry / np.where(inside, r, 1.0), 0.0)
    ri, rj = f["rho"][:, None], w["rho"][None, :]
    eta2 = 0.01 * H * H
    mu = H * (vx * rx + vy * ry) / (r ** 2 + eta2)
    pi = np.where(mu < 0.0, -alpha * c0 * mu / (0.5 * (ri + rj)), 0.0)
    press = f["p"][:, None] / ri ** 2 + w["p"][None, :] / rj ** 2
    coef = -MASS * MASS * (press + wv * pi)
    lam = wv * MASS * MASS * 4.0 * nu[:, None] * (rx * gx + ry * gy) / ((ri + rj) * (
        r ** 2 + eta2))
    fx = coef * gx + lam * vx
    fy = coef * gy + lam * vy
    return np.array([fx.sum(), fy.sum()]), float(np.abs(fx).sum() + np.abs(fy).sum())


@pytest.mark.parametrize("name", ["wendland", "cubic"])
@pytest.mark.parametrize("seed", [0, 1])
def test_wall_force_matches_brute_force(name: str, seed: int) -> None:
    """Every term against the O(n^2) double loop (viscous terms on, a moving wall, per-particle
    viscosity); 1e-12 of the summed term magnitudes is round-off of a few thousand terms."""
    rng = np.random.default_rng(seed)
    f = _particle_set(60, 0.0, 6 * H, 0.0, 4 * H, rng)
    w = _particle_set(80, -H, 7 * H, -3 * H, 0.5 * H, rng)
    nu = rng.uniform(0.0, 1e-3, 60)
    kw = dict(c0=20.0, alpha=0.05, nu=nu, wall_viscosity=0.7, kernel=KINDS[name])
    want, scale = ref_wall_force(f, w, KINDS[name], 20.0, 0.05, nu, 0.7)
    got = jd.wall_force(f, w, MASS, H, **kw)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * scale)
    # the pairs are there: every fluid particle has wall neighbours in some of them
    assert scale > 0.0


def test_wall_force_is_antisymmetric() -> None:
    """The same pair terms with the roles swapped give minus the force: what the bed exerts
    on the water is minus what the water exerts on the bed (each term has a factor r_ij or
    v_ij and a coefficient symmetric in i, j)."""
    rng = np.random.default_rng(5)
    f = _particle_set(50, 0.0, 5 * H, 0.0, 3 * H, rng)
    w = _particle_set(70, -H, 6 * H, -3 * H, 0.5 * H, rng)
    kw = dict(c0=20.0, alpha=0.05, nu=4e-4, wall_viscosity=0.6)
    on_water = np.array(jd.wall_force(f, w, MASS, H, **kw))
    on_bed = np.array(jd.wall_force(w, f, MASS, H, **kw))
    _, scale = ref_wall_force(f, w, WENDLAND_C2, 20.0, 0.05, np.full(50, 4e-4), 0.6)
    np.testing.assert_allclose(on_bed, -on_water, rtol=0, atol=1e-12 * scale)
    assert np.max(np.abs(on_water)) > 1e-6 * scale  # not trivially zero


def _flat_bed(nx: int, depth_rows: int) -> tuple[dict, dict]:
    """A fluid lattice nx columns by depth_rows rows on a flat bed of 3 layers that reaches 5
    columns (> 2h) beyond it on both sides, hydrostatic pressure (the walls' extended), at
    rest, rho0."""
    fx, fy = np.meshgrid((np.arange(nx) + 0.5) * DX, (np.arange(depth_rows) + 0.5) * DX)
    bx, by = np.meshgrid((np.arange(-5, nx + 5) + 0.5) * DX, -(np.arange(3) + 0.5) * DX)
    top = depth_rows * DX

    def state(x, y):
        x, y = x.ravel(), y.ravel()
        return {"x": x, "y": y, "u": np.zeros_like(x), "v": np.zeros_like(x),
                "rho": np.full(x.size, RHO0), "p": RHO0 * G * (top - y)}

    return state(fx, fy), state(bx, by)


def test_wall_force_on_a_flat_bed() -> None:
    """Flat bed, hydrostatic lattice: no horizontal force by symmetry, an upward one. A
    pressure that rises along the bed (p += G x) gives a drag G V sum_i phi_i on a free-slip
    bed, phi_i = -sum_j V_j (x_i - x_j)^2 F_ij (the bed's share of i's kernel moment): the
    p_j term of the pair sum, expanded about x_i, is exact for a linear p. A stream over the
    bed is free-slip without wall viscosity; with it the bed holds the water back, linearly
    in the factor."""
    f, w = _flat_bed(20, 8)
    fx, fy = jd.wall_force(f, w, MASS, H)
    assert abs(fx) <= 1e-12 * abs(fy) and fy > 0.0
    grad = 2e3  # [Pa/m]
    f["p"] = f["p"] + grad * f["x"]
    w["p"] = w["p"] + grad * w["x"]
    rx = f["x"][:, None] - w["x"][None, :]
    r = np.hypot(rx, f["y"][:, None] - w["y"][None, :])
    dwdr = ref_dwdr(WENDLAND_C2, r, H)
    phi = -(DX * DX) * np.sum(rx ** 2 * dwdr / r, axis=1)
    want = -grad * DX * DX * np.sum(phi)
    fx, _ = jd.wall_force(f, w, MASS, H)
    assert fx < 0.0 and fx == pytest.approx(want, rel=1e-10)
    # the drag per unit pressure rise over the window: an effective depth of 0.217 dx at
    # h = 1.3 dx (first row 0.212, second 0.005)
    assert -fx / (grad * 20 * DX) / DX == pytest.approx(0.2171, abs=1e-3)
    f, w = _flat_bed(20, 8)
    f["u"] = np.full(f["x"].size, 1.5)
    visc = dict(c0=20.0, alpha=0.05, nu=1e-3)
    assert abs(jd.wall_force(f, w, MASS, H, **visc)[0]) <= 1e-12 * abs(fy)
    drag = [jd.wall_force(f, w, MASS, H, wall_viscosity=k, **visc)[0] for k in (0.5, 1.0)]
    assert drag[1] < 0.0 and drag[1] == pytest.approx(2.0 * drag[0], rel=1e-10)


def test_wall_force_is_the_solvers_force_on_the_water() -> None:
    """The solver's own accelerations: the fluid-fluid pair terms cancel in sum_i m a_i, so
    sum_i m (a_i - g) over the fluid is the walls' force on it (pressure, artificial and
    laminar viscosity with a wall factor, Wendland C2). 1e-9 of it: far above the round-off
    of the cancelling pair terms (~1e-16 of ~1e5 N/m of their magnitudes) and far below a
    missing or mis-scaled term (O(1))."""
    from sph.engine.particles import Particles
    from sph.engine.simulation import Domain, Scheme, Simulation

    rng = np.random.default_rng(11)
    fxy = np.meshgrid((np.arange(20) + 0.5) * DX, (np.arange(8) + 0.5) * DX)
    fx = fxy[0].ravel() + rng.uniform(-0.2, 0.2, 160) * DX
    fy = fxy[1].ravel() + rng.uniform(-0.2, 0.2, 160) * DX
    bxy = np.meshgrid((np.arange(-4, 24) + 0.5) * DX, -(np.arange(3) + 0.5) * DX)
    nb = bxy[0].size
    x = np.concatenate([fx, bxy[0].ravel()])
    y = np.concatenate([fy, bxy[1].ravel()])
    n = x.size
    u = np.concatenate([rng.normal(1.0, 0.5, 160), np.zeros(nb)])
    v = np.concatenate([rng.normal(0.0, 0.5, 160), np.zeros(nb)])
    rho = RHO0 * (1.0 + rng.uniform(-0.01, 0.01, n))
    kind = np.concatenate([np.full(160, FLUID), np.full(nb, BOUNDARY)]).astype(np.int8)
    scheme = Scheme(dx=DX, c0=20.0, alpha=0.05, nu0=1e-3, eps_xsph=0.0, wall_viscosity=0.6,
                    gravity=(0.0, -G), rho0=RHO0)
    sim = Simulation(Particles(x, y, u, v, rho, kind, np.arange(n)), scheme,
                     Domain(xmin=-0.1, xmax=0.35, ymin=-0.1, ymax=0.3, bottom=0.0), threads=1,
                     check_energy=False)
    sim._sort()  # one force evaluation of the current state, as a step does
    sim._rates(sim.p.u, sim.p.v, sim.p.rho)
    p = sim.p
    pres = sim.pressure()
    f, b = p.kind == FLUID, p.kind == BOUNDARY
    want = scheme.mass * np.array([np.sum(sim.ax[f] - scheme.gravity[0]),
                                   np.sum(sim.ay[f] - scheme.gravity[1])])

    def pick(sel):
        return {"x": p.x[sel], "y": p.y[sel], "u": p.u[sel], "v": p.v[sel], "rho": p.rho[sel],
                "p": pres[sel]}

    got = jd.wall_force(pick(f), pick(b), scheme.mass, scheme.h, c0=scheme.c0,
                        alpha=scheme.alpha, nu=scheme.nu0,
                        wall_viscosity=scheme.wall_viscosity)
    np.testing.assert_allclose(got, want, rtol=1e-9)
    # and the wall factor matters here: without it the force differs by far more
    free = jd.wall_force(pick(f), pick(b), scheme.mass, scheme.h, c0=scheme.c0,
                         alpha=scheme.alpha, nu=scheme.nu0)
    assert abs(free[0] - want[0]) > 1e-3 * abs(want[0])


def test_wall_force_rejects_bad_input() -> None:
    f, w = _flat_bed(4, 3)
    with pytest.raises(InputError, match="fluid"):
        jd.wall_force({"x": f["x"]}, w, MASS, H)
    with pytest.raises(InputError, match="wall\\['y'\\]"):
        jd.wall_force(f, w | {"y": w["y"][:-1]}, MASS, H)
    with pytest.raises(InputError, match=">= 0"):
        jd.wall_force(f, w, MASS, H, wall_viscosity=-1.0)
    with pytest.raises(InputError, match="kernel"):
        jd.wall_force(f, w, MASS, H, kernel=7)
    assert jd.wall_force({k: v[:0] for k, v in f.items()}, w, MASS, H) == (0.0, 0.0)


def test_rise_end_on_a_falling_tail_and_on_a_level_one() -> None:
    """The end of the rise is where the mean depth reaches 98 % of its largest value: on a
    tanh rise to a level tail, at the analytic point; on a rise followed by a falling tail
    (a corrugated bed's drag), still found, where the levelling point is not."""
    x = np.linspace(0.0, 4.0, 801)
    y1, y2, x0, w = 0.1, 0.5, 1.0, 0.3
    rise = y1 + (y2 - y1) * 0.5 * (1.0 + np.tanh((x - x0) / w))
    # the depth reaches 0.98 y2 where tanh = 2 (0.98 y2 - y1) / (y2 - y1) - 1 (the tail's
    # maximum is y2 to 1e-8 at x = 4 m, 10 w past the rise)
    xe = x0 + w * np.arctanh(2.0 * (0.98 * y2 - y1) / (y2 - y1) - 1.0)
    got = jm.rise_end(x, rise, 0.0, 0.5)
    assert got.found and got.x_end == pytest.approx(xe, abs=2 * (x[1] - x[0]))
    assert got.length == pytest.approx(got.x_end - 0.5)
    falling = rise - 0.025 * np.clip(x - 2.0, 0.0, None)  # slope -0.025 past x = 2 m
    assert not jm.levelling_point(x, falling, 0.0, 0.5, float(falling[-1])).found
    got_f = jm.rise_end(x, falling, 0.0, 0.5)
    assert got_f.found and got_f.x_end == pytest.approx(xe, abs=0.05)
    assert not jm.rise_end(x, rise, 0.0, math.nan).found
    assert jm.rise_end(x, np.full_like(x, np.nan), 0.0, 0.5).reason
    with pytest.raises(InputError):
        jm.rise_end(x, rise, 0.0, 0.5, band=1.5)
