"""The health checks that close the stability maps' "not caught" cells (docs/validation.md):
the SPH energy-growth check of closed systems, the CFL factor in every SPH message, and the 1D
Courant check of a fixed time step."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.errors import SolverError
from reference.swe1d import Boundary, Grid, Numerics, State, run, still_water
from reference.swe1d import kernels as k
from reference.swe1d.solver import _failure
from sph.engine import simulation as sm
from sph.engine.particles import Particles, box_walls, fluid_block
from sph.engine.physics import FLUID, GAMMA
from sph.engine.simulation import Callback, Domain, Scheme, Simulation, SimulationError
from sph.scenarios.dambreak import DamBreak, run_dambreak
from sph.scenarios.poiseuille import Poiseuille
from sph.scenarios.tank import HydrostaticTank

G = 9.81


def _tiny_dambreak(cfl: float = 0.2) -> tuple[Particles, Scheme, Domain]:
    # a = 0.2 m column at a/10 (200 fluid particles); 0.2 s is T = 2.0, about 1500 steps
    scene = DamBreak(a=0.2, dx=0.02, t_end=0.2, cfl=cfl)
    particles, scheme, domain, _ = scene.initial_state(threads=1)
    return particles, scheme, domain


def _energy_above_lowest(p: Particles, s: Scheme) -> float:
    """Brute force, particle by particle: m (g (y - y_min) + |v|^2 / 2 + e(rho)) summed."""
    f = np.flatnonzero(p.kind == FLUID)
    y_min = min(float(p.y[i]) for i in f)
    total = 0.0
    for i in f:
        r = p.rho[i] / s.rho0
        e = s.b / s.rho0 * (r ** (GAMMA - 1) / (GAMMA - 1) + 1 / r - GAMMA / (GAMMA - 1))
        total += s.mass * (-s.gravity[1] * (p.y[i] - y_min) + 0.5 * (p.u[i] ** 2 + p.v[i] ** 2)
                           + e)
    return total


def test_a_healthy_closed_run_passes_the_energy_check():
    particles, scheme, domain = _tiny_dambreak()
    start = particles.copy()
    sim = Simulation(particles, scheme, domain, threads=1)
    assert sim.check_energy and sim.energy_check_off_reason() is None
    sim.run(0.2)  # raises SimulationError if the check fires
    # the check ran, on the scale it documents (the initial energy above the lowest state)
    assert sim._e_scale == pytest.approx(_energy_above_lowest(start, scheme), rel=1e-9)
    # The default scheme only loses energy: measured rise 0 here (and at most 1e-4 of the
    # scale, checked every step, in the finished dam breaks at CFL <= 0.4, docs/validation.md);
    # a tenth of the tolerance (5e-4 of the scale) bounds that.
    assert sim.stats.energy_rise_max <= 0.1 * sm.ENERGY_GROWTH_TOLERANCE * sim._e_scale


def _booster(factor: float):
    def boost(sim: Simulation) -> None:  # a driving the closed tank does not have
        f = sim.fluid
        sim.p.u[f] *= factor
        sim.p.v[f] *= factor
    return boost


def test_energy_injected_into_a_closed_tank_is_stopped_and_the_message_names_the_cfl():
    # +2 % speed every 0.01 s: +4 % kinetic energy per 0.01 s; measured to pass the 0.5 %
    # tolerance at t = 0.065 s (step 500) of the 0.2 s
    particles, scheme, domain = _tiny_dambreak()
    sim = Simulation(particles.copy(), scheme, domain, threads=1,
                     callbacks=[Callback(0.01, _booster(1.02))])
    with pytest.raises(SimulationError) as info:
        sim.run(0.2)
    msg = str(info.value)
    assert msg.startswith("sph: mechanical energy rose") and "\n" not in msg
    assert "lower the CFL factor (now 0.2" in msg
    assert 0.0 < info.value.t < 0.2 and info.value.state is not None
    # the same run with the check switched off finishes: the energy check is what stopped it
    free = Simulation(particles.copy(), scheme, domain, threads=1, check_energy=False,
                      callbacks=[Callback(0.01, _booster(1.02))])
    free.run(0.2)
    assert free.t == pytest.approx(0.2)


def test_the_stability_maps_uncaught_dam_break_is_now_stopped():
    # a = 1 m at a/10, CFL 0.5: finished with the mechanical energy up 6-12 % before the energy
    # check (docs/validation.md); now measured to stop at t = 0.66 s, step 950, the energy up
    # 4.8 % (the energy check; a density error would do too: both name the CFL)
    with pytest.raises(SimulationError, match=r"lower the CFL factor \(now 0\.5"):
        run_dambreak(DamBreak(a=1.0, dx=0.1, t_end=1.0, cfl=0.5), threads=1)


class _Inflow:
    """A do-nothing step boundary: its presence alone turns the automatic check off."""

    def start(self, sim: Simulation) -> None:
        pass

    def after_drift(self, sim: Simulation, dt: float) -> None:
        pass


def test_energy_check_is_automatic_only_for_closed_undriven_systems():
    particles, scheme, domain = _tiny_dambreak()
    assert Simulation(particles, scheme, domain).check_energy
    opened = Simulation(particles, scheme, domain, boundaries=[_Inflow()])
    assert not opened.check_energy and "boundaries" in opened.energy_check_off_reason()
    # Poiseuille flow: the body force along the periodic x drives it (kinetic energy grows
    # from rest, and the x-potential jumps at each wrap)
    driven = Simulation(*Poiseuille().build())
    assert not driven.check_energy and "periodic" in driven.energy_check_off_reason()
    rep = Simulation(*HydrostaticTank(dx=0.05, boundary="repulsive").build())
    assert not rep.check_energy and "repulsive" in rep.energy_check_off_reason()
    # an explicit choice wins
    assert Simulation(*Poiseuille().build(), check_energy=True).check_energy
    assert not Simulation(particles, scheme, domain, check_energy=False).check_energy


def _small_tank(cfl: float = 0.3) -> Simulation:
    dx = 0.05
    s = Scheme(dx=dx, c0=25.0, cfl=cfl)
    water = fluid_block(0.0, 0.0, 0.4, 0.3, dx, s.rho0, s.c0, G)
    walls = box_walls(0.0, 0.4, 0.0, 0.5, dx, s.rho0, s.c0, G, layers=3,
                      surface=lambda x: np.full_like(x, 0.3))
    # ymin below the bed's face, so that a particle can cross the bottom inside the domain
    dom = Domain(-0.5 * dx, 0.4 + 0.5 * dx, -0.5, 1.0, bottom=-0.5 * dx)
    return Simulation(Particles.concat(water, walls), s, dom, threads=1)


def _break(sim: Simulation, what: str) -> tuple[float, float]:
    """Spoil the first fluid particle one way; return (dt, dt0) for _check."""
    p = sim.p
    i = int(np.flatnonzero(p.kind == FLUID)[0])
    if what == "nan":
        p.u[i] = math.nan
    elif what == "domain":
        p.x[i] = sim.domain.xmax + 0.1
    elif what == "bottom":
        p.y[i] = sim.domain.bottom - 0.01
    elif what == "density":
        p.rho[i] = 1.2 * sim.s.rho0
    elif what == "dt":
        return 1e-9, 1e-4
    return 1e-4, 1e-4


@pytest.mark.parametrize("what", ["nan", "domain", "bottom", "density", "dt"])
def test_every_health_message_names_the_cfl_first_when_early(what):
    lower = "lower the CFL factor (now 0.3, e.g. to 0.15)"
    early = _small_tank()
    with pytest.raises(SimulationError) as info:
        early._check(*_break(early, what))
    msg = str(info.value)
    assert msg.startswith("sph: ") and "\n" not in msg

    def cfl_first(m: str) -> bool:  # the advice follows "; " or ": "
        return f"; {lower}" in m or f": {lower}" in m

    # within the first EARLY_STEPS steps the CFL factor is the first advice
    assert cfl_first(msg), msg
    late = _small_tank()
    late.stats.n_steps = 10 * sm.EARLY_STEPS
    with pytest.raises(SimulationError) as info:
        late._check(*_break(late, what))
    msg = str(info.value)
    assert lower in msg, msg
    # later on it comes after the check's own advice, except for NaN and a collapsed dt,
    # which are the time step's doing at any time
    assert cfl_first(msg) == (what in ("nan", "dt")), msg


# --- 1D -----------------------------------------------------------------------------------


def test_fixed_dt_above_courant_1_is_stopped_at_the_fastest_cell():
    grid = Grid(10.0, 100)
    q = np.zeros(grid.cells)
    q[30] = 0.5  # one fast cell, so the fastest cell is unique
    state = State(grid, 0.0, 1.0, q)
    speed = np.abs(state.q / state.h) + np.sqrt(G * state.h)  # brute force: |u| + c per cell
    dt = 1.05 * grid.dx / float(np.max(speed))
    with pytest.raises(SolverError) as info:
        run(state, Boundary.wall(), Boundary.wall(), 1.0, Numerics(dt=dt))
    msg = str(info.value)
    assert "\n" not in msg
    assert "Courant number 1.050 > 1 (5 % over)" in msg and "Numerics.dt below" in msg
    assert f"x = {grid.x[int(np.argmax(speed))]:.4g} m, t = 0 s" in msg
    assert "(now 0.5)" not in msg  # the unused adaptive target is not quoted


def test_courant_exactly_1_runs():
    # the lake at rest at Courant 1 (fixed dt = dx / c, and the adaptive dt at courant = 1):
    # the check's slack (1e-12) covers the round-off of dt c / dx
    grid = Grid(10.0, 50)
    lake = still_water(grid, 1.0)
    dt = grid.dx / math.sqrt(G)
    for numerics in (Numerics(dt=dt), Numerics(courant=1.0)):
        # 99.5 dt: 100 steps, the last one half (no round-off sliver of a 101st)
        res = run(lake, Boundary.wall(), Boundary.wall(), 99.5 * dt, numerics,
                  stop_at_steady=False)
        assert res.n_steps == 100


def test_a_fixed_dt_failure_quotes_the_step_not_the_adaptive_courant():
    state = still_water(Grid(10.0, 50), 1.0)
    msg = str(_failure(k.FAIL_DEPTH, state, 3.0, Numerics(dt=0.02), 0.83, 0.024))
    assert "fixed time step (now dt = 0.02 s, Courant number 0.83" in msg
    assert "Courant number (now" not in msg
    adaptive = str(_failure(k.FAIL_NAN, state, 3.0, Numerics(courant=0.7), 0.7, 0.02))
    assert "lower the Courant number (now 0.7)" in adaptive
