"""SPH dam break against Martin & Moyce (1952)."""

from __future__ import annotations

import pytest

from validation.suites import sph_engine as sph_suite


def test_dambreak_front_against_martin_moyce():
    # a/20 (800 fluid particles). SPH fronts run ahead of the experiment by about 10 %: the
    # gate is removed instantly and the bed is frictionless (numerics notes; the same offset
    # is reported for other WCSPH codes). Measured here: mean +10.2 %, max 17 %.
    # Bounds: mean within [0, +20 %] (a front behind the data, or more than twice the usual
    # lead, means the solver is wrong), and the first point (T = 0.41, before the lead builds
    # up) within 5 % of Z = 1.11.
    (row,) = sph_suite.dambreak((1 / 20,), threads=1)
    err = row["front_error"]
    assert err["n_points"] == 15
    assert 0.0 < err["mean_relative_error"] < 0.20
    assert abs(err["Z_sph_at_measured"][0] / err["Z_measured"][0] - 1) < 0.05
    # front sampled at least every 0.01 s (CLI contract)
    times = [f[0] for f in row["front"]]
    assert max(b - a for a, b in zip(times, times[1:], strict=False)) <= 0.01 + 1e-9
    # energy budget: kinetic energy, viscous dissipation and elastic (compression) energy
    # account for the potential energy released to within 15 % (measured: 9.3 % at a/20,
    # 8.0 % at a/40, 6.7 % at a/80 unaccounted; the elastic share is only -0.1 %, so the rest
    # is the untracked dissipation of the density diffusion, XSPH and the time stepping,
    # shrinking with dx)
    b = row["energy_budget"]
    assert 0 <= b["unaccounted"] < 0.15 * b["potential_released"]
    assert abs(b["elastic_gained"]) < 0.01 * b["potential_released"]  # weakly compressible


def test_dambreak_with_sps_turbulence():
    # laminar + SPS instead of artificial viscosity (the paper's SPH2 model): the front keeps
    # the same lead over the experiment (measured mean +10.8 %, max 17.5 % at a/20); the same
    # bounds as the artificial-viscosity run, for the same reasons
    from sph.scenarios.dambreak import DamBreak, run_dambreak

    res = run_dambreak(DamBreak(dx=1 / 20, viscosity="sps"), threads=1)
    err = sph_suite.front_error(res.front, 1.0)
    assert 0.0 < err["mean_relative_error"] < 0.20


@pytest.mark.slow
def test_dambreak_front_converges_with_resolution():
    # The SPH front converges to its own (inviscid, instant-gate) solution: the change between
    # a/20 and a/40 must exceed the change between a/40 and a/80.
    rows = sph_suite.dambreak((1 / 20, 1 / 40, 1 / 80), threads=None)
    z = [r["front_error"]["Z_sph_at_measured"] for r in rows]
    d1 = max(abs(a - b) for a, b in zip(z[0], z[1], strict=True))
    d2 = max(abs(a - b) for a, b in zip(z[1], z[2], strict=True))
    assert d2 < d1
