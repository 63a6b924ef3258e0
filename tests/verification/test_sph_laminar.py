"""Laminar viscosity against the transient plane-Poiseuille solution (Morris et al. 1997)."""

from __future__ import annotations

import numpy as np
import pytest

from sph.scenarios.poiseuille import Poiseuille, poiseuille_profile, run_poiseuille


def test_series_solution_is_right():
    # t = 0: at rest; t -> inf: the parabola F y (L - y) / (2 nu), u_max = F L^2/(8 nu)
    s = Poiseuille()
    y = np.linspace(0.0, s.width, 41)
    assert np.max(np.abs(poiseuille_profile(y, 0.0, s.width, s.nu, s.force))) < 1e-3 * s.u_max
    steady = poiseuille_profile(np.array([0.5 * s.width]), 100.0, s.width, s.nu, s.force)
    assert abs(steady[0] / s.u_max - 1.0) < 1e-12


def test_poiseuille_transient_profile():
    # dx = L/20. Measured: max error 7 %, 12 %, 15 % of u_max at t = 0.1, 0.3, 1.0 s (L^2/nu =
    # 1 s), the SPH flow running faster: with dynamic boundary particles the effective no-slip
    # wall lies about 0.7 dx outside the boundary face, which widens the channel by 7 % and
    # the steady centre-line speed by 15 % (docs/sph.md). The bound of 20 % is that known
    # offset plus margin; the shape is checked separately, the offset's shrinking with dx
    # in the slow test below.
    r = run_poiseuille(Poiseuille(), times=(0.1, 1.0), threads=1)
    for row in r:
        assert row["max_error_over_umax"] < 0.20
        u, ue = np.array(row["u"]), np.array(row["u_exact"])
        # the profile is the right shape: symmetric and single-peaked, correlated with exact
        assert np.corrcoef(u, ue)[0, 1] > 0.99
        assert abs(u[0] - u[-1]) < 0.05 * u.max()
    # and it is still developing at 0.1 s (the transient, not just the steady state)
    assert max(r[0]["u"]) < 0.8 * max(r[1]["u"])


@pytest.mark.slow  # a convergence study (9 s): the profile tests above run by default
def test_poiseuille_wall_offset_shrinks_with_resolution():
    # L/20: 15.4 % fast at t = 1 s; L/40: 9.5 % (measured): the error must fall with dx
    coarse = run_poiseuille(Poiseuille(dx=1e-3 / 20), times=(1.0,), threads=1)[0]
    fine = run_poiseuille(Poiseuille(dx=1e-3 / 40), times=(1.0,), threads=1)[0]
    assert fine["max_error_over_umax"] < 0.8 * coarse["max_error_over_umax"]


def test_sps_closure_vanishes_in_laminar_flow():
    # At Re = 0.0125 the Smagorinsky eddy viscosity (0.12 dx)^2 |S| ~ 2e-12 m^2/s is six
    # orders below nu = 1e-6: with the SPS closure on, the profile must equal the laminar one
    # (to 1e-4 u_max: the closure's own contribution plus round-off through 190 steps).
    lam = run_poiseuille(Poiseuille(), times=(0.1,), threads=1)[0]
    sps = run_poiseuille(Poiseuille(sps=True), times=(0.1,), threads=1)[0]
    diff = np.max(np.abs(np.array(lam["u"]) - np.array(sps["u"])))
    assert diff < 1e-4 * Poiseuille().u_max
    assert sps["n_steps"] == lam["n_steps"]


def test_free_slip_plates_accelerate_the_whole_gap():
    # With the viscous terms of fluid-wall pairs off (wall_viscosity = 0, the flume's bed) the
    # plates exert no shear: the body force accelerates every layer alike, u(y, t) = F t
    # (the no-slip profile at the same t is the transient parabola, zero at the walls).
    # Measured: u / (F t) = 1.0000 in every layer, the no-slip wall rows 0.17. The bound, 1 %,
    # leaves room for the pressure noise of a different machine's rounding; a tenth of the
    # no-slip wall drag (a lag of 0.08 in the wall rows) would exceed it.
    s = Poiseuille(wall_viscosity=0.0)
    row = run_poiseuille(s, times=(0.1,), threads=1)[0]
    u = np.array(row["u"])
    ft = s.force * row["t"]
    assert np.max(np.abs(u / ft - 1.0)) < 0.01, f"u / (F t) = {u / ft}"
    noslip = np.array(run_poiseuille(Poiseuille(), times=(0.1,), threads=1)[0]["u"])
    assert noslip[0] < 0.5 * ft and noslip[-1] < 0.5 * ft
