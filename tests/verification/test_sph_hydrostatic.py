"""Still water stays still: the hydrostatic tank with dynamic boundary particles."""

from __future__ import annotations

import math

from sph.scenarios.tank import HydrostaticTank, run_tank


def test_tank_at_rest_for_two_seconds():
    # 1 m x 0.5 m of water, dx = 0.05 m (10 particles over the depth), 2 s of simulated time.
    tank = HydrostaticTank(dx=0.05)
    r = run_tank(tank, t_end=2.0, threads=1)
    assert r["n_steps"] > 1000
    # Velocity noise: measured max 1.0 % of sqrt(g H) at this resolution (3.7 % at dx = 0.025,
    # where the dynamic boundary's layering noise is larger relative to the flow scale). 5 % of
    # sqrt(g H) bounds both and is a tenth of what a leaking or sloshing tank would show (the
    # first sloshing mode driven by a 1 % surface error reaches ~ 0.1 sqrt(g H)).
    assert r["v_max_over_c"] < 0.05
    # Bottom pressure within 3 % of rho0 g H. Measured -1.6 % (dx = 0.05) and -2.4 %
    # (dx = 0.025): the dynamic boundary's effective wall lies within about dx/2 of the lattice
    # face the pressure is extrapolated to (5 % of H at this resolution, an upper bound), and
    # the Wendland lattice bias at h/dx = 1.3 is 1.05 % (sph.engine.kernel.lattice_density_ratio).
    # 3 % keeps the measured error with margin and fails for a missing gravity or EOS error.
    assert abs(r["p_bottom_error"]) < 0.03
    # the free surface neither drops (leak through the bottom) nor rises by a particle spacing
    assert abs(r["surface_drop"]) < 0.5 * tank.dx
    assert math.isfinite(r["particle_steps_per_s"])


def test_tank_with_mls_filter_is_quieter():
    # The MLS filter (paper eqs. 13-18, every 20 steps, no density diffusion) removes most of
    # the velocity noise: measured max speed 0.18 % of sqrt(gH) against 1.0 % with delta-SPH.
    # Its bottom pressure is +3.9 % (the filter's Shepard fallback near the free surface and
    # the wall corners shifts the density field): 5 % bounds it.
    plain = run_tank(HydrostaticTank(dx=0.05), t_end=2.0, threads=1)
    mls = run_tank(HydrostaticTank(dx=0.05, mls_every=20, delta=0.0), t_end=2.0, threads=1)
    assert mls["v_max_over_c"] < 0.5 * plain["v_max_over_c"]
    assert abs(mls["p_bottom_error"]) < 0.05


def test_repulsive_tank_at_rest_for_two_seconds():
    # The same tank with repulsive walls (Monaghan & Kos 1999, paper eq. 20, A = 0.01 c0^2/h),
    # settled first with velocity damping (sph.engine.settle: 20 sqrt(H/g) = 4.5 s, tau =
    # sqrt(H/g)), then 2 s from rest. alpha = 0.1 (sph.scenarios.tank: the walls exert no viscous
    # force).
    tank = HydrostaticTank(dx=0.05, boundary="repulsive")
    r = run_tank(tank, t_end=2.0, threads=1)
    assert r["n_steps"] > 1000
    c = math.sqrt(tank.g * tank.depth)
    # Velocity. Measured: largest speed sampled every 0.05 s over the 2 s 5.6 % of sqrt(gH)
    # (4.7 % at dx = 0.025), 0.5 % at t = 2 s (1.7 %), v_rms 0.17 % (0.43 %). No settling
    # throws the water up at 1.6 sqrt(gH) (next test); a sloshing tank shows ~0.1 sqrt(gH)
    # everywhere. 10 % (peak), 5 % (end) and 2 % (rms) bound the measurements with margin for
    # the chaotic particle noise and fail for both. (alpha = 0.01 passes here, peak 4.3 %, but
    # lets a circulation along the side walls grow: 6 % by 4 s, 19 % within 2 s at 0.025.)
    assert r["v_peak_over_c"] < 0.10
    assert r["v_max_over_c"] < 0.05
    assert r["v_rms"] / c < 0.02
    # At rest the walls carry the weight: their vertical force on the fluid per unit bed
    # length equals rho0 g H up to the fluid's mean vertical acceleration (measured +0.11 %,
    # -0.01 % at dx = 0.025). 1 % fails for a leak or a bouncing column (+-50 % and more).
    assert abs(r["wall_load_error"]) < 0.01
    # The pressure of the lowest row, extrapolated half a spacing down, is below rho0 g H:
    # the wall force reaches 2h = 2.6 dx into the water and carries part of the weight of the
    # second row directly (its share at the settled stand-off, ~1.4 dx for the lowest row: up
    # to ~15 % of the load). Measured -9.4 % (-10.1 % at dx = 0.025). Bounds (-20 %, 0): a
    # missing gravity or EOS error, or a lowest row pressed onto the wall, falls outside.
    assert -0.20 < r["p_bottom_error"] < 0.0
    # The water stands off the walls (~1.4 dx at the bed to 2h near the surface, where the
    # pressure vanishes), so settling narrows it and raises the surface: measured 3.0 dx
    # (2.7 dx at dx = 0.025; the stand-off scales with h). After that the surface holds
    # still, as in the dynamic-boundary test: within half a spacing over the 2 s.
    assert 0.0 < r["settle_rise"] < 4.0 * tank.dx
    assert abs(r["surface_drop"]) < 0.5 * tank.dx


def test_repulsive_tank_needs_settling():
    # The check above can fail: from the hydrostatic lattice (no settling) the wall force at
    # dx/2 (~270 m/s^2) exceeds the cut pressure support (~150 m/s^2) and throws the bottom
    # rows up: measured peak 1.6 sqrt(gH) within 0.05 s, and the wall load swings from +143 %
    # to -96 % of the weight within 0.25 s.
    tank = HydrostaticTank(dx=0.05, boundary="repulsive", settle_time=0.0)
    r = run_tank(tank, t_end=0.25, threads=1)
    assert "settle_rise" not in r
    assert r["v_peak_over_c"] > 0.3
    assert abs(r["wall_load_error"]) > 0.1
