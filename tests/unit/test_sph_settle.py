"""Damped settling (:mod:`sph.engine.settle`): the drag, the copy, the start at rest."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.errors import InputError
from sph.engine.physics import FLUID
from sph.engine.settle import settle
from sph.engine.simulation import Simulation
from sph.scenarios.tank import HydrostaticTank


def _tank():
    # the repulsive-wall tank at dx = 0.05 m: its lattice start is far from equilibrium (the
    # bottom rows are thrown up at ~1.6 sqrt(gH) within 0.05 s), a hard case for the drag
    return HydrostaticTank(dx=0.05, boundary="repulsive").build()


def test_drag_removes_the_start_up_motion_and_the_input_is_untouched():
    particles, scheme, domain = _tank()
    before = {f: getattr(particles, f).copy() for f in ("x", "y", "u", "v", "rho")}
    t = 0.1  # s
    st = settle(particles, scheme, domain, t_settle=t, tau=0.02, threads=1)
    for f, a in before.items():  # settle works on a copy
        assert np.array_equal(getattr(particles, f), a), f
    # the same 0.1 s without drag, for comparison
    free = Simulation(particles.copy(), scheme, domain, threads=1)
    free.run(t)
    f = free.p.kind == FLUID
    v_free = float(np.max(np.hypot(free.p.u[f], free.p.v[f])))
    c = math.sqrt(9.81 * 0.5)
    # Undamped, the bottom rows fly at > 0.5 sqrt(gH) (measured 3.0 m/s = 1.4 sqrt(gH)). The
    # drag with tau = 0.02 s caps a speed at (driving acceleration) x tau, and the drive decays
    # as the water leaves the wall: measured 0.47 m/s at 0.1 s (0.15 at 0.3 s, against 1.0 m/s
    # undamped). A quarter of the free speed bounds it; without the drag the ratio is 1.
    assert v_free > 0.5 * c
    assert st.v_max < 0.25 * v_free
    assert st.n_steps > 100 and st.wall_time_s > 0.0
    # the returned state starts at rest, with the same particles (ids) and no fluid lost
    out = st.particles
    assert np.all(out.u == 0.0) and np.all(out.v == 0.0)
    assert sorted(out.ids.tolist()) == sorted(particles.ids.tolist())
    assert out.n_fluid == particles.n_fluid


@pytest.mark.parametrize(("t_settle", "tau"), [(0.0, 0.1), (1.0, 0.0), (math.nan, 0.1),
                                               (1.0, math.inf)])
def test_rejects_bad_times(t_settle, tau):
    particles, scheme, domain = _tank()
    with pytest.raises(InputError, match="positive time"):
        settle(particles, scheme, domain, t_settle, tau)


def test_standoff_falls_with_depth() -> None:
    """Still water stands off a repulsive line by more than the lattice's dx/2 and less than
    the force's reach 2h, the more the shallower (the bed pressure over A sets it).
    Measured: 2.22 and 1.48 dx under 4 and 16 rows."""
    from sph.engine.settle import standoff
    from sph.engine.simulation import Scheme

    s = Scheme(dx=0.05, c0=40.0, alpha=0.1, gravity=(0.0, -9.81))
    shallow, deep = standoff(0.2, s, threads=1), standoff(0.8, s, threads=1)
    assert 0.5 * s.dx < deep < shallow < 2.0 * s.h
    with pytest.raises(InputError, match="3 rows"):
        standoff(0.1, s)


@pytest.mark.slow  # 10 s
def test_the_coarse_strip_stands_in_for_deep_water(monkeypatch) -> None:
    """Water deeper than STRIP_ROWS rows is measured on a coarser strip, which gives the
    stand-off of the full strip in units of dx within 5 % (the flume's scheme: 1.75 and
    1.69 dx under 26 and 52 rows, 3 %). Measured here: under 24 rows 1.201 dx on the coarse
    strip against 1.199 dx on the full one."""
    import sph.engine.settle as st
    from sph.engine.simulation import Scheme

    s = Scheme(dx=0.05, c0=40.0, alpha=0.1, gravity=(0.0, -9.81))
    coarse = st.standoff(1.2, s, threads=1)  # 24 rows: on a strip of 16
    st._STANDOFFS.clear()
    monkeypatch.setattr(st, "STRIP_ROWS", 32)
    full = st.standoff(1.2, s, threads=1)
    assert coarse == pytest.approx(full, rel=0.05)
