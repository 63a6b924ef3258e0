"""The reservoir release (sph.scenarios.reservoir): geometry, input errors, measuring rules, a
short run."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from reference.errors import InputError
from reference.hydraulics import belanger, critical_depth
from reference.measurement import first_rise
from reference.scene import case_from_dict, load_case
from sph.engine.particles import Particles
from sph.engine.physics import BOUNDARY, FLUID, INACTIVE
from sph.scenarios.reservoir import (
    WALL_LAYERS,
    ReservoirRelease,
    WeirOutlet,
    basin_columns,
    jump_speed,
    measure_jump,
    moving_jump,
    reservoir_from_case,
    run_reservoir,
)
from validation.datasets import DATA_DIR

# a scaled-down release (4 particles in the opening, 12 over the depth): 360 fluid particles,
# the mechanics of the full case in a few seconds of wall time
SMALL = dict(reservoir_length=1.5, depth=0.6, opening=0.2, basin_length=1.0, weir_height=0.1,
             dx=0.05, t_end=0.8, output_every=0.1)


def test_lopez_scene_geometry():
    r = reservoir_from_case(load_case(DATA_DIR / "scenes" / "lopez2010.toml"))
    assert (r.reservoir_length, r.depth, r.opening, r.basin_length, r.weir_height, r.dx) == (
        77.0, 10.0, 1.0, 115.0, 1.0, 0.2)
    assert r.viscosity == "sps" and r.t_end == 20.0 and r.output_every == 0.5
    # the Mach rule on Torricelli's speed sqrt(2 g H0) = 14.007 m/s
    assert r.c0 == pytest.approx(10.0 * math.sqrt(2 * 9.81 * 10.0), rel=1e-12)
    assert r.n_fluid == 385 * 50


def test_geometry_gate_weir_and_counts_against_the_lattice():
    r = ReservoirRelease(**SMALL)
    s = r.build()
    p = s.particles
    dx, k = r.dx, WALL_LAYERS
    f = p.kind == FLUID
    # the reservoir is the lattice: 30 x 12 cell centres in [-1.5, 0] x [0, 0.6]
    assert np.count_nonzero(f) == 30 * 12 == r.n_fluid
    assert p.x[f].min() == pytest.approx(-1.5 + dx / 2) and p.x[f].max() == pytest.approx(-dx / 2)
    assert p.y[f].max() == pytest.approx(0.6 - dx / 2)
    b = p.kind == BOUNDARY
    top = r.wall_top
    assert top == pytest.approx(0.7)  # 1.1 x 0.6 m rounded up to the lattice
    # the gate: 3 layers at x = (j + 1/2) dx from the lip (opening) to the top, nothing below
    gate = b & (p.x > 0) & (p.x < k * dx) & (p.y > 0)
    assert np.allclose(np.unique(p.x[gate].round(9)), (np.arange(k) + 0.5) * dx)
    assert p.y[gate].min() == pytest.approx(r.opening + dx / 2)
    assert np.count_nonzero(gate) == k * round((top - r.opening) / dx)
    assert not np.any(b & (p.x > 0) & (p.x < k * dx) & (p.y > 0) & (p.y < r.opening))
    # the weir: 3 layers behind its face at x = 1 m, crest at 0.1 m
    weir = b & (p.x > r.x_weir) & (p.y > 0)
    assert np.allclose(np.unique(p.x[weir].round(9)), r.x_weir + (np.arange(k) + 0.5) * dx)
    assert p.y[weir].max() == pytest.approx(r.weir_height - dx / 2)
    assert np.count_nonzero(weir) == k * round(r.weir_height / dx)
    # straight bed: 3 layers on the lattice under the reservoir and the basin
    bed = b & (p.y < 0) & (p.x > -r.reservoir_length) & (p.x < r.x_weir)
    assert np.count_nonzero(bed) == k * round((r.reservoir_length + r.basin_length) / dx)
    assert np.allclose(np.unique(p.y[bed].round(9)), -(np.arange(k)[::-1] + 0.5) * dx)
    back = b & (p.x < -r.reservoir_length) & (p.y > 0)
    assert np.count_nonzero(back) == k * round(top / dx)
    # removal line one spacing past the crest edge; parking point outside the domain
    assert r.x_remove == pytest.approx(r.x_weir + dx)
    assert s.outlet.park[0] < s.domain.xmin and s.outlet.park[1] > s.domain.ymax
    # hydrostatic start: the bottom fluid row at rho0 (1 + rho0 g (H - dx/2) / B)^(1/7)
    bottom = f & (p.y < dx)
    expect = 1000.0 * (1 + 1000.0 * 9.81 * (r.depth - dx / 2) / s.scheme.b) ** (1 / 7)
    assert np.allclose(p.rho[bottom], expect, rtol=1e-12)


@pytest.mark.parametrize(("weir", "basin", "removed"), [(0.1, 0.1, 0), (0.3, 0.3, 3 * 2)])
def test_basin_water_fills_the_lattice_to_the_weir(weir, basin, removed):
    """Still water in the basin: the lattice from the gate's upstream face (x = 0) to the weir
    and up to basin_depth, hydrostatic, less the particles a plate of the gate would hold
    (rows above the 0.2 m opening in its 3 dx); the walls' initial pressure follows it."""
    r = ReservoirRelease(**(SMALL | {"weir_height": weir, "basin_depth": basin}))
    s = r.build()
    p = s.particles
    dx = r.dx
    f = (p.kind == FLUID) & (p.x > 0)
    cols, rows = round(r.basin_length / dx), round(basin / dx)
    assert np.count_nonzero(f) == cols * rows - removed == r.n_basin
    assert np.count_nonzero(p.kind == FLUID) == r.n_fluid + r.n_basin
    assert p.x[f].min() == pytest.approx(dx / 2) and p.x[f].max() == pytest.approx(1.0 - dx / 2)
    assert p.y[f].max() == pytest.approx(basin - dx / 2)
    assert not np.any(f & (p.x < WALL_LAYERS * dx) & (p.y > r.opening))
    expect = 1000.0 * (1 + 1000.0 * 9.81 * (basin - p.y[f]) / s.scheme.b) ** (1 / 7)
    assert np.allclose(p.rho[f], expect, rtol=1e-12)
    # the bed under the basin starts at the pressure of the basin's water, not of a dry bed
    bed = (p.kind == BOUNDARY) & (p.y < 0) & (p.x > 0.1) & (p.x < 0.9)
    assert np.all(p.rho[bed] > 1000.0 * (1 + 1000.0 * 9.81 * basin / s.scheme.b) ** (1 / 7)
                  - 1e-9)


@pytest.mark.parametrize(("change", "match"), [
    ({"basin_depth": 0.15}, "must not exceed the weir height"),
    ({"basin_depth": -0.05}, "basin_depth = -0.05 must be >= 0"),
    ({"basin_depth": 0.07}, "basin_depth = 0.07 m is not a whole number"),
    ({"opening": 0.6}, "below the still-water depth"),
    ({"opening": 0.05}, "fewer than 2 particles"),
    ({"reservoir_length": 1.53}, "not a whole number of spacings"),
    ({"weir_height": 0.6}, "weir height"),
    ({"dx": -0.05}, r"dx must be finite and positive \(.*\), got -0.05"),
    ({"depth": math.nan}, r"depth must be finite and positive \(.*\), got nan"),
    ({"viscosity": "laminar"}, "viscosity = 'laminar'"),
    ({"viscosity": "eddy"}, "the 'eddy' and 'mixing_length' closures are the jump flume's"),
    ({"viscosity": "mixing_length"}, "closures are the jump flume's"),
    ({"output_every": 2.0}, "output_every"),
    ({"alpha": -1.0}, "alpha = -1.0 must be >= 0"),
])
def test_bad_input_is_a_one_line_error(change, match):
    with pytest.raises(InputError, match=match) as exc:
        ReservoirRelease(**(SMALL | change))
    assert "\n" not in str(exc.value)


def test_reservoir_from_case_refuses_what_it_does_not_model():
    base = {"name": "r", "channel": {"length": 2.0}, "reservoir": {"length": 2.0, "depth": 1.0},
            "gate": {"opening": 0.2}, "control": {"kind": "weir", "height": 0.1},
            "numerics": {"sph": {"dx": 0.05}}}
    assert reservoir_from_case(case_from_dict(base)).basin_length == 2.0
    wet = dict(base, reservoir={"length": 2.0, "depth": 1.0, "basin_depth": 0.1})
    assert reservoir_from_case(case_from_dict(wet)).basin_depth == 0.1
    assert case_from_dict(wet).key() != case_from_dict(base).key()
    for bad, match in (({"basin_depth": 0.15}, "needs a \\[control\\] weir at least as high"),
                       ({"basin_depth": -1.0}, "basin_depth")):
        with pytest.raises(InputError, match=match):
            case_from_dict(dict(base, reservoir={"length": 2.0, "depth": 1.0, **bad}))
    depth = dict(base, control={"kind": "depth", "depth": 0.3})
    with pytest.raises(InputError, match="kind = 'depth' is not modelled"):
        reservoir_from_case(case_from_dict(depth))
    with pytest.raises(InputError, match="needs a \\[reservoir\\]"):
        reservoir_from_case(load_case(DATA_DIR / "scenes" / "smooth_f4.toml"))


def test_basin_columns_against_brute_force():
    rng = np.random.default_rng(3)
    n = 500
    x = rng.uniform(-1.0, 11.0, n)
    u = rng.normal(2.0, 1.0, n)
    kind = rng.choice([FLUID, BOUNDARY, INACTIVE], n).astype(np.int8)
    edges = np.array([0.0, 1.0, 2.5, 4.0, 7.0, 10.0])
    dx = 0.1
    xc, d, q = basin_columns(x, u, kind, dx, edges)
    for k in range(edges.size - 1):
        sel = (kind == FLUID) & (x >= edges[k]) & (x < edges[k + 1])
        w = edges[k + 1] - edges[k]
        assert xc[k] == pytest.approx(0.5 * (edges[k] + edges[k + 1]))
        assert d[k] == pytest.approx(sel.sum() * dx * dx / w, rel=1e-12)
        assert q[k] == pytest.approx(u[sel].sum() * dx * dx / w, rel=1e-12)


def test_first_rise():
    xc = np.arange(10.0)
    d = np.array([1, 1, 1, 3, 3, 3, 3, 1, 1, 1], dtype=float)
    assert first_rise(xc, d, 2.0) == pytest.approx(2.5)  # halfway between columns 2 and 3
    assert math.isnan(first_rise(xc, d, 2.0, persist=5))  # 4 columns above: not a rise
    assert math.isnan(first_rise(xc, np.full(10, 3.0), 2.0))  # already above at the start


def test_measure_jump_recovers_a_synthetic_jump():
    # a stationary jump of y1 = 0.8 m, v1 = 10 m/s (q = 8 m^2/s) at x = 30 m, the sequent
    # depth reached over 3 m and held to the water front at 80 m, in 1 m columns
    y1, v1, g = 0.8, 10.0, 9.81
    y2 = belanger(y1, v1, g).y2
    xc = np.arange(0.5, 115.0, 1.0)
    d = np.where(xc < 30.0, y1, np.where(xc < 33.0, y1 + (y2 - y1) * (xc - 30.0) / 3.0, y2))
    d = np.where(xc < 80.0, d, 0.0)
    q = np.where(d > 0, y1 * v1, 0.0)
    m = measure_jump(xc, d, q, x_vc=1.6, x_stop=80.0, weir_height=1.0, g=g)
    yc = float(critical_depth(8.0, g))
    assert m["q_gate"] == pytest.approx(8.0) and m["y_c"] == pytest.approx(yc)
    assert m["x_toe"] == pytest.approx(30.0 + 3.0 * (yc - y1) / (y2 - y1), abs=0.5)  # 1 column
    assert (m["y1"], m["v1"]) == pytest.approx((y1, v1))
    assert m["F1"] == pytest.approx(v1 / math.sqrt(g * y1))
    assert m["y2_belanger"] == pytest.approx(y2) and m["y2"] == pytest.approx(y2)
    # no rise through y_c (the stream alone): no jump, and NaN rather than a guess
    none = measure_jump(xc, np.where(xc < 80.0, y1, 0.0), q, 1.6, 80.0, 1.0, g)
    assert math.isfinite(none["q_gate"]) and math.isnan(none["x_toe"]) and math.isnan(none["y2"])


def test_jump_speed_against_a_brute_force_fit():
    t = np.arange(0.0, 5.01, 0.5)
    rng = np.random.default_rng(1)
    x = 40.0 - 3.0 * t + rng.normal(0.0, 0.2, t.size)
    x[-1] = math.nan  # no jump at the last sample
    w = jump_speed(t, x, half_window=1.0)
    for i in range(t.size):
        sel = np.abs(t - t[i]) <= 1.0 + 1e-9
        if np.isfinite(x[sel]).all():
            a = np.vstack([t[sel], np.ones(sel.sum())]).T
            assert w[i] == pytest.approx(np.linalg.lstsq(a, x[sel], rcond=None)[0][0])
        else:
            assert math.isnan(w[i])
    assert np.isnan(w[-3:]).all() and np.isfinite(w[:-3]).all()


def test_moving_jump_frame():
    # a stationary jump (w = 0) gives Belanger's y2; a jump moving upstream at w < 0 sees a
    # faster stream, v1 - w, and a deeper sequent depth
    g = 9.81
    t = np.arange(0.0, 3.01, 0.5)
    s = {"t": t, "x_toe": np.full(t.size, 20.0), "y1": np.full(t.size, 0.8),
         "v1": np.full(t.size, 10.0)}
    m = moving_jump(s, g)
    assert np.allclose(m["w"], 0.0, atol=1e-9)
    assert np.allclose(m["y2_belanger_moving"], belanger(0.8, 10.0, g).y2)
    s["x_toe"] = 20.0 - 2.0 * t
    m = moving_jump(s, g)
    assert np.allclose(m["w"][1:-1], -2.0)
    assert np.allclose(m["y2_belanger_moving"][1:-1], belanger(0.8, 12.0, g).y2)


def test_weir_outlet_removes_and_counts():
    x = np.array([1.0, 2.0, 2.2, 2.5, 2.6])
    kind = np.array([FLUID, FLUID, FLUID, BOUNDARY, FLUID], np.int8)
    n = x.size
    p = Particles(x.copy(), np.ones(n), np.ones(n), np.ones(n), np.full(n, 1001.0), kind,
                  np.arange(n))
    sim = SimpleNamespace(p=p, s=SimpleNamespace(mass=2.0))
    w = WeirOutlet(x_remove=2.1, park=(-9.0, 9.0), rho0=1000.0)
    w.start(sim)
    w.after_drift(sim, 1e-3)
    assert w.n_passed == 2 and list(p.kind) == [FLUID, FLUID, INACTIVE, BOUNDARY, INACTIVE]
    assert p.x[2] == -9.0 and p.y[4] == 9.0 and p.u[2] == 0.0 and p.rho[4] == 1000.0
    mb = w.mass_balance(sim)
    assert mb["mass_initial"] == 8.0 and mb["mass_passed_weir"] == 4.0
    assert mb["mass_balance_error"] == 0.0


def test_short_run_conserves_mass_and_flows_under_the_gate():
    r = ReservoirRelease(**SMALL)
    k, dx = WALL_LAYERS, r.dx
    seen = {"inside_walls": 0, "basin_max": 0}

    def check(sim):  # every output: no fluid inside a plate, the bed or behind the back wall
        # ("inside": more than dx/2 behind a face; a particle pressed against a dynamic wall
        # may sit a fraction of a millimetre behind its face, measured 0.4 mm at the gate)
        p = sim.p
        f = p.kind == FLUID
        e = 0.5 * dx
        in_gate = f & (p.x > e) & (p.x < k * dx - e) & (p.y > r.opening + e)
        in_weir = f & (p.x > r.x_weir + e) & (p.x < r.x_weir + k * dx - e) & (
            p.y < r.weir_height - e)
        behind = f & ((p.x < -r.reservoir_length - e) | (p.y < -e))
        seen["inside_walls"] += int(np.count_nonzero(in_gate | in_weir | behind))
        seen["basin_max"] = max(seen["basin_max"], int(np.count_nonzero(f & (p.x > k * dx))))

    res = run_reservoir(r, threads=1, snapshots=check)
    s = res.summary
    # every particle is in the domain or has passed the weir: the bookkeeping is exact
    assert s["n_fluid"] + s["n_passed_weir"] == s["n_fluid0"] == 360
    assert s["mass_balance_error"] == 0.0
    # the water went under the gate, along the basin and over the weir (the stream, 2.5 m/s
    # at this scale, reaches the weir 1 m away in about 0.4 s), never through a wall
    assert s["n_passed_weir"] > 0
    assert seen["basin_max"] > 30 and seen["inside_walls"] == 0
    # measured every output_every: 9 samples from 0 to 0.8 s; the reservoir drains
    t = res.series["t"]
    assert t.size == 9 and t[-1] == pytest.approx(0.8)
    assert res.series["reservoir_level"][-1] < r.depth
    assert res.series["reservoir_level"][0] == pytest.approx(r.depth)
    # the basin starts dry: nothing against the weir at t = 0, water there once it arrives
    assert res.series["h_weir"][0] == 0.0 and np.nanmax(res.series["h_weir"]) > 0.0


def test_hjump_run_reservoir_scene(tmp_path, capsys):
    # the CLI path of data/scenes/lopez2010.toml on the scaled-down scene, 0.3 s
    import json

    from validation.cli import main

    scene = tmp_path / "tiny_reservoir.toml"
    scene.write_text('name = "tiny_reservoir"\n[channel]\nlength = 1.0\n[reservoir]\n'
                     'length = 1.5\ndepth = 0.6\n[gate]\nopening = 0.2\n[control]\n'
                     'kind = "weir"\nheight = 0.1\n[numerics.sph]\ndx = 0.05\n'
                     'viscosity = "sps"\nt_end = 0.3\noutput_every = 0.1\nthreads = 1\n',
                     encoding="utf-8")
    out = tmp_path / "out"
    assert main(["run", str(scene), "--method", "sph", "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    keys = {"method", "model", "y1", "v1", "F1", "y2", "y2_belanger", "x_toe", "n_particles",
            "n_steps", "wall_time_s", "mass_balance_error", "table", "dx", "c0"}
    assert keys <= set(res) and res["method"] == "sph" and res["model"] == "reservoir"
    assert res["mass_balance_error"] == 0.0 and res["n_steps"] > 100
    assert res["table"] == []  # 0.3 s reaches none of the paper's times (5, 10, 15, 20 s)
    for name in ("summary_sph.json", "series.csv", "table.csv", "surfaces.csv",
                 "particles.pvd", "lopez_y2.png"):
        assert (out / name).is_file(), name
    assert len((out / "series.csv").read_text(encoding="utf-8").splitlines()) == 1 + 4


def test_compare_table1_errors():
    from validation.suites.lopez import compare_table1, paper_table

    ref = paper_table()
    assert ref["t"] == [5.0, 10.0, 15.0, 20.0] and ref["y2_sph2"][1] == 3.53
    ours = [{"t": 10.0, "y1": 0.88, "v1": 10.05, "F1": 3.48, "x_front": 50.0, "y2": 3.6,
             "y2_belanger": 3.0, "w": -1.0, "y2_belanger_moving": 4.0}]
    rows = compare_table1(ours)
    assert [r["t"] for r in rows] == ref["t"]
    r = rows[1]
    assert r["y1_rel_error"] == pytest.approx(0.1) and r["F1_error"] == pytest.approx(-0.1)
    assert r["y2_rel_error_sph2"] == pytest.approx(3.6 / 3.53 - 1)
    assert r["y2_rel_error_own_belanger"] == pytest.approx(0.2)
    assert r["y2_rel_error_moving_belanger"] == pytest.approx(-0.1)
    assert math.isnan(rows[0]["y2"]) and math.isnan(rows[0]["y2_rel_error_sph1"])


def test_the_scenes_closure_and_mls_filter_reach_the_scheme() -> None:
    """[numerics.sph] viscosity becomes the viscous terms of sph.engine.closures (as in the flume)
    and mls_every the scheme's filter interval: none is dropped on the way."""
    from sph.engine.closures import closure_named

    d = load_case(DATA_DIR / "scenes" / "lopez2010.toml").to_dict()
    for visc in ("sps", "artificial"):
        d["numerics"]["sph"] |= {"viscosity": visc, "mls_every": 25}
        r = reservoir_from_case(case_from_dict(d))
        s = r.scheme()
        t = closure_named(visc, alpha=r.alpha, nu=r.nu).terms(0.0)
        assert (s.alpha, s.nu0, s.sps, s.mls_every) == (t.alpha, t.nu0, t.sps, 25)
