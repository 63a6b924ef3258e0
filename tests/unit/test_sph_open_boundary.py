"""Open boundaries of the SPH flume: buffers, recycling pool, mass bookkeeping, controller."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.errors import HydraulicInputError
from sph.flume import Flume
from sph.open_boundary import OpenBoundaries, TailwaterController
from sph.physics import FLUID, INACTIVE, INFLOW, OUTFLOW
from sph.simulation import Simulation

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
    from sph.simulation import SimulationError

    sim = Simulation(setup.particles, setup.scheme, setup.domain, threads=1,
                     boundaries=[setup.open_boundaries])
    with pytest.raises(SimulationError, match="pool is empty"):
        sim.run(0.05)


def test_open_boundaries_validate():
    kw = dict(x_in=0.0, bed_in=0.0, y1=0.1, v1=1.0, dx=0.01, x_out=1.0, x_end=1.1, tailwater=0.5,
              park=(-1.0, 2.0), rho0=1000.0, c0=20.0, g=9.81)
    OpenBoundaries(**kw)
    with pytest.raises(HydraulicInputError, match="x_in < x_out < x_end"):
        OpenBoundaries(**{**kw, "x_end": 0.5})
    with pytest.raises(HydraulicInputError, match="v1"):
        OpenBoundaries(**{**kw, "v1": -1.0})
    with pytest.raises(HydraulicInputError, match="columns"):
        OpenBoundaries(**{**kw, "columns": 2})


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
    from sph.flume import summarise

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
