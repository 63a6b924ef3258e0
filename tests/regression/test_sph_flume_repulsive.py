"""The SPH flume with repulsive walls (the source paper's bed and gate) at CI size.

Checks what must hold at any resolution: the wall lines and their spacing, the start at the
water's rest height over them (against the lattice placed as on dynamic walls, which the
walls throw up), and that no water gets behind a wall line in runs of fuzzed corrugated
scenes in the paper's configuration.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from reference.errors import InputError
from reference.scene import load_case
from sph.engine.physics import BOUNDARY, FLUID, REPULSIVE
from sph.engine.simulation import Simulation
from sph.scenarios import flume as flume_module
from sph.scenarios.flume import Flume, FlumeProbe, flume_from_case, run_flume
from validation.datasets import DATA_DIR
from validation.defaults import PAPER_CONFIGURATION

Y1 = 0.1
V1 = 4.0 * math.sqrt(9.81 * Y1)
SCENES = DATA_DIR / "scenes"


def _flume(bed: str | None, dx: float = Y1 / 4, **kw: object) -> Flume:
    if bed is None:
        return Flume(y1=Y1, v1=V1, dx=dx, boundary="repulsive", **kw)  # type: ignore[arg-type]
    return flume_from_case(load_case(SCENES / f"paper_{bed}_f4.toml"), dx=dx, **kw)


def _line_gaps(x: np.ndarray, y: np.ndarray, ids: np.ndarray) -> np.ndarray:
    order = np.argsort(ids)  # the order the line was laid in, along its arc
    return np.hypot(np.diff(x[order]), np.diff(y[order]))


@pytest.mark.parametrize("bed", [None, pytest.param("triangular", marks=pytest.mark.slow)])
def test_walls_are_lines_at_the_schemes_spacing(bed: str | None) -> None:
    fl = _flume(bed)
    setup = fl.build(threads=1)
    p, s = setup.particles, setup.scheme
    assert not np.any(p.kind == BOUNDARY)
    wall = p.kind == REPULSIVE
    spacing = s.repulsive_spacing * s.dx
    assert 0.45 * fl.dx < spacing <= 0.5 * fl.dx * (1 + 1e-9)
    np.testing.assert_allclose(np.hypot(p.nx[wall], p.ny[wall]), 1.0, rtol=1e-12)
    mask = FlumeProbe(setup, None).bed_particles(SimpleNamespace(p=p))
    gate = wall & ~mask
    # the gate: a vertical line on x = 0 facing downstream, a spacing apart, its lip above
    # the stream's top row by more than the reach of P (one spacing)
    assert np.all(p.x[gate] == 0.0) and np.all(p.nx[gate] == pytest.approx(1.0))
    np.testing.assert_allclose(np.diff(np.sort(p.y[gate])), spacing, rtol=1e-9)
    top_row = float(np.max(setup.open_boundaries.rows_y))
    assert np.min(p.y[gate]) - top_row > spacing
    # the bed: one line at that arc-length spacing (chords shorter only across a corner)
    gaps = _line_gaps(p.x[mask], p.y[mask], p.ids[mask])
    assert np.median(gaps) == pytest.approx(spacing, rel=1e-9)
    assert np.all(gaps <= spacing * (1 + 1e-9))
    # the water under the tailwater has its lowest row dx/2 above the bed's face, as on
    # dynamic walls: the line lies standoff(y_t) - dx/2 behind the face
    lo, hi = setup.standoffs
    assert 0.5 * fl.dx < hi < lo < 2.0 * s.h
    if bed is None:
        deep = (p.kind == FLUID) & (p.x > fl.x_out - fl.y2_belanger) & (p.x < fl.x_out)
        assert np.min(p.y[deep]) == pytest.approx(0.5 * fl.dx, abs=1e-9)
        assert np.max(p.y[mask]) == pytest.approx(0.5 * fl.dx - hi, abs=1e-9)


def _bottom_row_lift(fl: Flume, setup: flume_module.FlumeSetup) -> float:
    """Mean vertical acceleration [m/s^2] of the lowest fluid row under the tailwater at the
    first force evaluation (gravity included): 0 for water at rest on its walls."""
    sim = Simulation(setup.particles, setup.scheme, setup.domain, threads=1,
                     boundaries=[setup.open_boundaries], eddy=setup.eddy)
    sim._sort()
    sim._rates(sim.p.u, sim.p.v, sim.p.rho)
    p = sim.p
    deep = (p.kind == FLUID) & (p.x > fl.toe + fl.jump_len) & (p.x < fl.x_out)
    row = deep & (p.y < float(np.min(p.y[deep])) + 0.5 * fl.dx)
    return float(np.mean(sim.ay[row]))


def test_the_water_starts_at_its_rest_height(monkeypatch: pytest.MonkeyPatch) -> None:
    """Built at the measured stand-off, the lowest row under the tailwater starts near
    equilibrium; on a wall line at the bed's face (the lattice as on dynamic walls), R(dx/2)
    throws it up at many g. Measured: +1.2 g and +72 g (smooth bed, 4 per y1)."""
    fl = _flume(None)
    g = fl.g
    rest = _bottom_row_lift(fl, fl.build(threads=1))
    monkeypatch.setattr(flume_module, "standoff", lambda depth, s, threads=None: 0.5 * s.dx)
    naive = _bottom_row_lift(fl, fl.build(threads=1))
    assert abs(rest) < 3.0 * g
    assert naive > 10.0 * g and naive > 5.0 * abs(rest)


def test_repulsive_flume_refuses_wall_pressure_extrapolation() -> None:
    with pytest.raises(InputError, match="extrapolated"):
        Flume(y1=Y1, v1=V1, dx=Y1 / 4, boundary="repulsive", wall_pressure="extrapolated")
    with pytest.raises(InputError, match="boundary"):
        Flume(y1=Y1, v1=V1, dx=Y1 / 4, boundary="ghost")


def _behind_the_bed(p: object, mask: np.ndarray, x_end: float) -> int:
    """Fluid particles below the bed's wall line, up to the end of the outflow buffer, where
    the line is a graph y(x) (flanks of 45 degrees; past it the line's end is moved back
    along its flank's normal)."""
    order = np.argsort(p.ids[mask])
    wx, wy = p.x[mask][order], p.y[mask][order]
    keep = wx <= x_end
    wx, wy = wx[keep], wy[keep]
    f = (p.kind == FLUID) & (p.x > wx[0]) & (p.x < wx[-1])
    return int(np.count_nonzero(p.y[f] <= np.interp(p.x[f], wx, wy)))


# 10-17 s each: all under slow (the default run's 5-minute budget); the still-water and
# wall-line tests above check the repulsive bed by default
@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_no_water_gets_behind_a_repulsive_bed(seed: int) -> None:
    """Fuzzed corrugated scenes in the paper's configuration (bed shape, F1 in [2.5, 6], the
    toe target in [0.6, 1.2] m; 0.15 s at 5 particles per y1, the coarsest the scenes accept:
    dx <= s/3): the run passes its health check, keeps its mass, and no fluid particle lies
    behind the bed's wall line at any sample. Measured: none in these and in seeds 4-6 over
    0.3 s. Below the scenes' limit it can fail: at 4 per y1 (t_c = 1.44 dx) seed 2's
    sinusoidal bed let a particle 0.27 dx through the line near a crest at 0.09 s, at
    1.8 m/s (docs/sph.md, "Where it fails")."""
    rng = np.random.default_rng(seed)
    bed = ("triangular", "trapezoidal", "sinusoidal")[seed % 3]
    f1 = float(rng.uniform(2.5, 6.0))
    fl = _flume(bed, dx=Y1 / 5, v1=f1 * math.sqrt(9.81 * Y1),
                x_toe=float(rng.uniform(0.6, 1.2)),
                mls_every=int(PAPER_CONFIGURATION["mls_every"]),
                viscosity=str(PAPER_CONFIGURATION["viscosity"]))
    assert fl.boundary == PAPER_CONFIGURATION["boundary"]
    setup = fl.build(threads=1)
    crossed: list[int] = []
    probe = FlumeProbe(setup, None)

    def check(sim: Simulation) -> None:
        crossed.append(_behind_the_bed(sim.p, probe.bed_particles(sim), fl.x_end))

    res = run_flume(fl, t_end=0.15, average=0.05, threads=1,
                    snapshots=check, snapshot_every=0.01)
    assert abs(res.summary["mass_balance_error"]) < 1e-12  # round-off of the sums only
    assert len(crossed) >= 10 and max(crossed) == 0, crossed
