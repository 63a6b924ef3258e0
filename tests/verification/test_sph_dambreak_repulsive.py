"""Dam break with repulsive walls (Monaghan & Kos 1999): a small column against Martin & Moyce."""

from __future__ import annotations

import pytest

from reference.errors import InputError
from sph.engine.physics import FLUID, REPULSIVE
from sph.scenarios.dambreak import DamBreak, run_dambreak
from validation.suites.sph_engine import front_error


def test_repulsive_dambreak_front_against_martin_moyce():
    # a = 0.2 m at a/10 (200 fluid particles, ~6 s): the column is settled behind a repulsive
    # gate (6 sqrt(2a/g), tau = sqrt(2a/g)), the gate removed, the column released.
    scene = DamBreak(a=0.2, dx=0.02, boundary="repulsive")
    res = run_dambreak(scene, threads=1)
    assert res.n_fluid == 200 and res.settle_wall_time_s > 0.0
    # the settled column stands off the walls and the gate (Z0 measured 0.889: a stand-off of
    # ~1.6 dx at the gate, less the half spacing front_position adds), and was released at rest
    z0 = res.front[0][1] / scene.a
    assert 0.8 < z0 < 1.0
    err = front_error(res.front, scene.a)
    assert err["n_points"] == 15
    # Measured mean +9.6 %, max 22 % (a/20: +9.1 %, 20.6 %; a/40 in docs/sph.md), as with
    # dynamic walls (+10.5 %, 17.8 % at a/20): SPH runs ahead of the experiment (instant gate,
    # frictionless bed). Bounds of the dynamic-wall validation test: mean in (0, +20 %); a
    # front behind the data or twice the usual lead means a wrong wall. The largest error
    # (early, where Z is small and the stand-off counts most) within 30 %.
    assert 0.0 < err["mean_relative_error"] < 0.20
    assert err["max_abs_relative_error"] < 0.30


def test_repulsive_dambreak_initial_state_drops_the_gate():
    # the released state holds the column and the box walls only: no gate particle (which
    # would stop the flow at x = a) and no fluid particle lost while settling
    scene = DamBreak(a=0.2, dx=0.02, boundary="repulsive", settle_time=0.5)
    p, _, _, wall = scene.initial_state(threads=1)
    bare, _, _ = scene.build()
    gated, _, _ = scene.build(gate=True)
    assert gated.n > bare.n == p.n and wall > 0.0
    assert (p.ids < bare.n).all()  # the gate is appended last: ids from bare.n on
    assert (p.kind == FLUID).sum() == 200 and (p.kind == REPULSIVE).sum() == bare.n - 200
    assert not ((p.kind == REPULSIVE) & (abs(p.x - scene.a) < 1e-9) & (p.y > 0.0)).any()
    assert (p.u == 0.0).all() and (p.v == 0.0).all()


def test_repulsive_dambreak_with_sps_and_mls_against_martin_moyce():
    # The source paper's combination: repulsive walls, laminar viscosity with the SPS stress
    # (no artificial viscosity) and the MLS filter (every 30 steps), same column as above.
    # Repulsive walls exert no shear, and the pair loop, the SPS stress and the MLS filter
    # skip their particles (they carry no fluid mass), so the run is the free-slip one of the
    # artificial viscosity with another closure: the same bounds apply. Measured: mean
    # +11.6 %, max 23.3 %, released at Z0 = 0.879 (the artificial viscosity's: +9.6 %, 22.3 %,
    # 0.889).
    scene = DamBreak(a=0.2, dx=0.02, boundary="repulsive", viscosity="sps", mls_every=30)
    res = run_dambreak(scene, threads=1)
    assert res.n_fluid == 200
    err = front_error(res.front, scene.a)
    assert err["n_points"] == 15
    assert 0.0 < err["mean_relative_error"] < 0.20
    assert err["max_abs_relative_error"] < 0.30


def test_repulsive_dambreak_rejects_bad_input():
    with pytest.raises(InputError, match="boundary"):
        DamBreak(boundary="ghost")
    with pytest.raises(InputError, match="gate"):
        DamBreak().build(gate=True)
