"""Open boundaries of the SPH flume: buffers, recycling pool, mass bookkeeping, controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.errors import InputError
from sph.engine.physics import FLUID, INACTIVE, INFLOW, OUTFLOW
from sph.engine.simulation import Simulation
from sph.scenarios.flume import Flume, FlumeProbe
from sph.scenarios.open_boundary import OUTLET_WINDOW, OpenBoundaries, TailwaterController

Y1 = 0.1
V1 = 4.0 * math.sqrt(9.81 * Y1)


@pytest.fixture(scope="module")
def short_run():
    """A coarse F1 = 4 flume (4 particles per y1) run for 0.15 s."""
    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4)
    setup = fl.build()
    n0 = setup.particles.n
    kinds0 = {k: int(np.count_nonzero(setup.particles.kind == k))
              for k in (FLUID, INFLOW, OUTFLOW, INACTIVE)}
    sim = Simulation(setup.particles, setup.scheme, setup.domain, threads=1,
                     boundaries=[setup.open_boundaries])
    sim.run(0.15)
    return fl, setup, sim, n0, kinds0


def test_array_size_is_fixed_and_buffer_refilled(short_run):
    fl, setup, sim, n0, kinds0 = short_run
    p = sim.p
    assert p.n == n0
    # the inflow buffer keeps its columns x rows (one column may be in transit)
    n_buf = int(np.count_nonzero(p.kind == INFLOW))
    rows = setup.open_boundaries.rows
    assert kinds0[INFLOW] - rows <= n_buf <= kinds0[INFLOW] + rows
    # ids unique: no particle duplicated by the recycling
    assert np.unique(p.ids).size == p.n


def test_inflow_discharge_and_mass_balance(short_run):
    fl, setup, sim, n0, kinds0 = short_run
    mb = setup.open_boundaries.mass_balance(sim)
    # particles are conserved: any nonzero balance error is a lost particle
    assert mb["mass_balance_error"] == 0.0
    # counted inflow vs rho0 q t: within one column (rows particles) of the prescribed flux
    column = sim.s.mass * setup.open_boundaries.rows
    assert abs(mb["mass_in"] - sim.s.rho0 * fl.q * sim.t) <= column * (1 + 1e-9)
    assert mb["mass_in"] > 10 * column  # the test saw a real flux (0.15 s * V1 / dx columns)
    assert mb["mass_out"] > 0.0


def test_buffers_keep_imposed_velocity(short_run):
    fl, setup, sim, n0, kinds0 = short_run
    p = sim.p
    buf = p.kind == INFLOW
    assert np.all(p.u[buf] == fl.v1) and np.all(p.v[buf] == 0.0)
    out = p.kind == OUTFLOW
    assert np.allclose(p.u[out], setup.open_boundaries.u_out) and np.all(p.v[out] == 0.0)
    # outflow particles are all inside [x_out, x_end)
    assert np.all(p.x[out] >= fl.x_out - 1e-12) and np.all(p.x[out] < fl.x_end)
    # pooled particles sit at the parking point
    pool = p.kind == INACTIVE
    assert np.all(p.x[pool] == setup.open_boundaries.park[0])


def test_pool_exhaustion_is_a_clear_error():
    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4, pool_fraction=1e-3)
    setup = fl.build()
    # almost no pool and an outlet that lets nothing out: the pool empties in a few columns
    setup.open_boundaries.tailwater = 10.0  # u_out = 0: nothing leaves
    pool = np.flatnonzero(setup.particles.kind == INACTIVE)
    setup.particles.kind[pool[: pool.size - 2]] = FLUID  # leave 2 (< rows) in the pool
    setup.particles.x[pool[: pool.size - 2]] = 0.5 * fl.x_out
    setup.particles.y[pool[: pool.size - 2]] = 2.0 * fl.tailwater_depth
    from sph.engine.simulation import SimulationError

    sim = Simulation(setup.particles, setup.scheme, setup.domain, threads=1,
                     boundaries=[setup.open_boundaries])
    with pytest.raises(SimulationError, match="pool is empty"):
        sim.run(0.05)


def test_open_boundaries_validate():
    kw = dict(x_in=0.0, bed_in=0.0, y1=0.1, v1=1.0, dx=0.01, x_out=1.0, x_end=1.1, tailwater=0.5,
              park=(-1.0, 2.0), rho0=1000.0, c0=20.0, g=9.81)
    OpenBoundaries(**kw)
    with pytest.raises(InputError, match="x_in < x_out < x_end"):
        OpenBoundaries(**{**kw, "x_end": 0.5})
    with pytest.raises(InputError, match="v1"):
        OpenBoundaries(**{**kw, "v1": -1.0})
    with pytest.raises(InputError, match="columns"):
        OpenBoundaries(**{**kw, "columns": 2})
    with pytest.raises(InputError, match="outlet_depth"):
        OpenBoundaries(**{**kw, "outlet_depth": "level"})
    with pytest.raises(InputError, match="outlet_depth"):
        Flume(y1=Y1, v1=V1, dx=Y1 / 4, outlet_depth="level")


def _plant(ctrl: TailwaterController, y_c: float, x0: float, t_end: float, dt: float = 0.01,
           k: float = 2.0) -> tuple[float, float]:
    """A toe that moves at k (y_c - y_t): downstream when the tailwater is too low."""
    x, t = x0, 0.0
    while t < t_end:
        y_t = ctrl.update(t, x)
        x += k * (y_c - y_t) * dt
        t += dt
    return x, ctrl.y_t


def test_controller_holds_the_toe_on_a_model_plant():
    ob = OpenBoundaries(x_in=0.0, bed_in=0.0, y1=0.1, v1=1.0, dx=0.01, x_out=1.0, x_end=1.1,
                        tailwater=0.5, park=(-1.0, 2.0), rho0=1000.0, c0=20.0, g=9.81)
    # the conjugate depth the plant needs (0.45) differs from the start (0.5): the integral
    # term must find it; the toe must come back to the target
    ctrl = TailwaterController(ob, x_target=1.0, y_t0=0.5, kp=0.1, t_i=1.0)
    x, y_t = _plant(ctrl, y_c=0.45, x0=1.3, t_end=60.0)
    assert abs(x - 1.0) < 1e-3
    assert abs(y_t - 0.45) < 1e-3
    assert ob.tailwater == y_t
    # NaN toe (no jump seen) holds the last tailwater
    assert ctrl.update(61.0, math.nan) == y_t


def test_controller_clips_without_windup():
    ob = OpenBoundaries(x_in=0.0, bed_in=0.0, y1=0.1, v1=1.0, dx=0.01, x_out=1.0, x_end=1.1,
                        tailwater=0.5, park=(-1.0, 2.0), rho0=1000.0, c0=20.0, g=9.81)
    ctrl = TailwaterController(ob, x_target=1.0, y_t0=0.5, y_max=0.55)
    for t in np.arange(0.0, 10.0, 0.1):
        ctrl.update(float(t), 5.0)  # far downstream: wants more tailwater than allowed
    assert ctrl.y_t == 0.55
    # once the toe is back on target the tailwater leaves the bound at once (no wound-up
    # integral holding it there)
    assert ctrl.update(10.1, 1.0) < 0.55


def test_summarise_drowned_jump_has_no_belanger_reference() -> None:
    """A y1 section read inside a drowned jump (subcritical: the F1 = 8 flume at 5 per y1
    ended so) gives a warning and no Belanger figures, not an exception after the run."""
    from sph.scenarios.flume import summarise

    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4)
    t = np.linspace(0.0, 2.0, 41)
    ones = np.ones_like(t)
    for y1, drowned in ((Y1, False), (0.8 * fl.q ** (2 / 3) / fl.g ** (1 / 3) * 1.3, True)):
        series = {k: ones * v for k, v in (("t", 1.0), ("y1", y1), ("y2", 0.4),
                                          ("x_toe", 0.5), ("E1", 0.9), ("E2", 0.5),
                                          ("EL_over_E1", 0.3), ("tailwater", 0.4),
                                          ("q2", fl.q), ("x_end", 1.5))}
        series["t"] = t
        out = summarise(fl, series, 1.0, 2.0)
        assert ("y2_belanger" not in out) == drowned
        assert ("warning" in out) == drowned
        assert (out["F1"] <= 1.0) == drowned


def test_section_momentum_of_the_initial_uniform_tailwater() -> None:
    """At the start the y2 section holds the tailwater on the particle lattice with a uniform
    u and a hydrostatic density: beta is 1 to round-off, and the depth of the uniform stream
    with the band's momentum flux and discharge is the tailwater to within half a row (the
    lattice holds it in whole rows of dx)."""
    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4)
    setup = fl.build()
    sim = Simulation(setup.particles, setup.scheme, setup.domain, threads=1,
                     boundaries=[setup.open_boundaries])
    got = FlumeProbe(setup, None).section_momentum(sim)
    assert got["beta2"] == pytest.approx(1.0, abs=1e-12)
    assert abs(got["y2_momentum"] - fl.tailwater_depth) < 0.5 * fl.dx
    # the momentum flux of that stream: q^2/d + g d^2/2 within the same half row
    assert got["M2"] == pytest.approx(fl.q ** 2 / fl.tailwater_depth
                                      + 0.5 * fl.g * fl.tailwater_depth ** 2, rel=0.05)


def _outlet_window(fl: Flume):
    """The built flume's particles, its outlet and the FLUID particles of its outlet window."""
    setup = fl.build()
    p, ob = setup.particles, setup.open_boundaries
    w = OUTLET_WINDOW * fl.dx
    sel = (p.kind == FLUID) & (p.x >= ob.x_out - w) & (p.x < ob.x_out)
    return p, ob, sel, w


def test_outlet_momentum_depth_of_a_uniform_stream_and_of_a_wall_jet() -> None:
    """The outlet's momentum depth: on the initial tailwater (lattice, uniform u, hydrostatic
    density) it is the tailwater to within half a row, like the surface level; with the same
    discharge carried by a near-bed jet (momentum coefficient > 1) it is deeper than the
    surface (the far field's depth for that momentum), so the outlet drains faster until the
    momentum reaching it is that of a uniform stream y_t deep; the "surface" law ignores the
    profile."""
    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4)  # the default law
    p, ob, sel, w = _outlet_window(fl)
    assert sel.sum() >= 3 * round(fl.tailwater_depth / fl.dx)
    y_t = fl.tailwater_depth
    u_uni = ob.outlet_velocity(p.x, p.y, p.kind, p.u, p.rho)
    assert abs(ob.h_momentum - y_t) < 0.5 * fl.dx and abs(ob.h_out - y_t) < 0.5 * fl.dx
    # a linear profile with the same discharge: u = 2 u0 (1 - y/d) (beta = 4/3)
    d = float(p.y[sel].max()) + 0.5 * fl.dx
    u = p.u.copy()
    u[sel] = 2.0 * p.u[sel] * (1.0 - p.y[sel] / d)
    assert np.sum(u[sel]) == pytest.approx(np.sum(p.u[sel]), rel=0.05)
    h_uni = ob.h_momentum
    u_jet = ob.outlet_velocity(p.x, p.y, p.kind, u, p.rho)
    # first order: the extra flux (beta - 1) q^2/d over dM/dy = g y - q^2/y^2 (linearising
    # the momentum function; the second-order term is ~3 % of the rise here: 15 %)
    f = u[sel] / p.u[sel]
    beta = np.mean(f * f) / np.mean(f) ** 2
    q = fl.q
    rise = (beta - 1.0) * q * q / d / (fl.g * h_uni - q * q / h_uni ** 2)
    assert ob.h_momentum - h_uni == pytest.approx(rise, rel=0.15)
    assert u_jet > u_uni  # the invariant: a deeper outlet drains faster
    surface = Flume(y1=Y1, v1=V1, dx=Y1 / 4, outlet_depth="surface")
    p2, ob2, _, _ = _outlet_window(surface)
    got = ob2.outlet_velocity(p2.x, p2.y, p2.kind, u, p2.rho)
    law = (ob2.discharge / y_t - 2.0 * math.sqrt(fl.g * y_t)
           + 2.0 * math.sqrt(fl.g * ob2.h_out))
    assert got == pytest.approx(law, rel=1e-14) and math.isnan(ob2.h_momentum)


def test_outlet_momentum_depth_of_too_little_momentum_is_critical() -> None:
    """A window carrying less momentum than a critical stream (water nearly at rest with a
    tension, as behind a surge) reads the critical depth of its discharge, and an empty
    window 0 (the outlet then drains at the slowest rate)."""
    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4, outlet_depth="momentum")
    _, ob, _, w = _outlet_window(fl)
    u = np.full(10, 1.0)
    rho = np.full(10, 0.995 * ob.rho0)  # a tension: p < 0
    q = 10 * fl.dx ** 2 * ob.rho0 / rho[0] / w
    assert ob.momentum_depth(u, rho) == pytest.approx((q * q / fl.g) ** (1 / 3), rel=1e-12)
    assert ob.momentum_depth(u[:0], rho[:0]) == 0.0


def test_corrugated_flume_reach_is_half_the_smooth_jump_length():
    """A corrugated bed's outlet sits CORRUGATED_REACH L_j + y2 past the toe, a smooth (or
    profiled) bed's L_j + y2 past it, and an explicit reach_down wins over both."""
    from reference.bed import Bed
    from sph.scenarios.flume import CORRUGATED_REACH

    smooth = Flume(y1=Y1, v1=V1, dx=Y1 / 4)
    bed = Bed(shape="triangular", wavelength=0.072, amplitude=0.036, start=0.5, end=5.0)
    rough = Flume(y1=Y1, v1=V1, dx=Y1 / 4, bed=bed)
    dx = smooth.dx
    assert smooth.x_out == pytest.approx(smooth.toe + smooth.jump_len + smooth.y2_belanger,
                                         abs=dx)
    assert rough.x_out == pytest.approx(
        rough.toe + CORRUGATED_REACH * rough.jump_len + rough.y2_belanger, abs=dx)
    assert rough.x_out < smooth.x_out - 0.4 * smooth.jump_len
    fixed = Flume(y1=Y1, v1=V1, dx=Y1 / 4, bed=bed, reach_down=1.0)
    assert fixed.x_out == pytest.approx(fixed.toe + 1.0, abs=dx)


def test_one_pass_kernels_match_the_numpy_masks():
    """after_drift's one-pass kernels against the rules written as NumPy masks
    (tests/unit/sph_reference.py), bitwise, over a run that converts, spawns and parks."""
    import copy
    from dataclasses import replace

    from sph_reference import ref_after_drift

    fl = replace(Flume(y1=Y1, v1=V1, dx=Y1 / 4), tailwater=0.45)
    runs = []
    for ref in (False, True):
        setup = fl.build()
        outflow0 = int(np.count_nonzero(setup.particles.kind == OUTFLOW))
        ob = copy.deepcopy(setup.open_boundaries)
        if ref:
            ob.after_drift = lambda sim, dt, ob=ob: ref_after_drift(ob, sim, dt)
        sim = Simulation(setup.particles, setup.scheme, setup.domain, threads=1,
                         boundaries=[ob])
        sim.run(0.1)
        runs.append((sim.p, ob))
    (p, ob), (q, rb) = runs
    parked = rb.n_out - (int(np.count_nonzero(q.kind == OUTFLOW)) - outflow0)
    assert rb.n_in > 0 and rb.n_out > 0 and parked > 0
    assert (ob.n_in, ob.n_out, ob.u_out, ob.h_out) == (rb.n_in, rb.n_out, rb.u_out, rb.h_out)
    for name in ("x", "y", "u", "v", "rho", "kind"):
        assert np.array_equal(getattr(p, name), getattr(q, name)), name


def test_outlet_window_kernel_matches_numpy() -> None:
    """The outlet's one-pass kernel (column tops, sums of V u and V (u^2 + p/rho)) against
    NumPy's masks, ufunc.at and sums over the same particles, with empty columns."""
    from sph.engine.physics import equation_of_state
    from sph.scenarios.open_boundary import outlet_window

    rng = np.random.default_rng(11)
    dx, x0, n = 0.02, 3.0, 200
    x = x0 + rng.uniform(-2 * dx, OUTLET_WINDOW * dx, n)
    x[(x > x0 + dx) & (x < x0 + 2 * dx)] += dx  # column 1 empty
    y = rng.uniform(0.0, 0.5, n)
    u = rng.normal(0.8, 0.3, n)
    rho = rng.uniform(995.0, 1010.0, n)
    sel = np.flatnonzero((x >= x0) & (x < x0 + OUTLET_WINDOW * dx))
    mass, rho0, b = 0.4, 1000.0, 3.0e5
    top = np.empty(OUTLET_WINDOW)
    q, m = outlet_window(x, y, u, rho, sel, x0, dx, top, mass, rho0, b)
    want = np.full(OUTLET_WINDOW, -np.inf)
    np.maximum.at(want, np.minimum(((x[sel] - x0) / dx).astype(int), OUTLET_WINDOW - 1),
                  y[sel])
    np.testing.assert_array_equal(top, want)
    assert top[1] == -np.inf and np.all(np.isfinite(top[[0, 2, 3]]))
    p = np.empty(sel.size)
    equation_of_state(rho[sel], p, rho0, b)
    vol = mass / rho[sel]
    # sequential sums against NumPy's pairwise ones: equal to round-off
    assert q == pytest.approx(float(np.sum(vol * u[sel])), rel=1e-12)
    assert m == pytest.approx(float(np.sum(vol * (u[sel] ** 2 + p / rho[sel]))), rel=1e-12)
