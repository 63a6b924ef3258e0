"""Speed of the 1D model (pytest-benchmark; no wall-clock thresholds in tests).

Run with ``python -m pytest tests/bench --benchmark-enable -n 0``; by default benchmarks run once
as plain tests. The case: steady jump, y1 = 0.1 m, F1 = 4, Belanger tailwater, 10 m, 400 cells,
started from a jump smeared over 10 cells so the scheme has to relax to its own shock.
The figure of merit is cell-updates per second (steps x cells / wall time of the time loop),
stored in ``extra_info``.
"""

from __future__ import annotations

import math
import statistics

import pytest

from reference.hydraulics import belanger, velocity_from_froude
from reference.swe1d import Boundary, Grid, Numerics, run
from validation.suites.swe1d import ramp_state

Y1, F1, LENGTH, CELLS = 0.1, 4.0, 10.0, 400


def _case():
    v1 = float(velocity_from_froude(F1, Y1))
    b = belanger(Y1, v1)
    grid = Grid(LENGTH, CELLS)
    state = ramp_state(grid, 0.25 * LENGTH, Y1, b.q, b.y2)
    return state, Boundary.inflow(Y1, b.q), Boundary.depth(b.y2)


def _swe1d(t_end: float, courant: float, stop_at_steady: bool):
    state, left, right = _case()
    return run(state, left, right, t_end=t_end, numerics=Numerics(courant=courant),
               stop_at_steady=stop_at_steady)


@pytest.mark.bench
def test_bench_swe1d_steady_jump(benchmark):
    rates: list[float] = []

    def go():
        res = _swe1d(600.0, 0.5, True)
        rates.append(res.cell_updates_per_s)
        return res

    _swe1d(1.0, 0.5, False)  # compile (cached after the first session)
    res = benchmark.pedantic(go, rounds=5, iterations=1)
    assert res.steady  # the benchmark measures a run that reaches the answer
    benchmark.extra_info["cell_updates_per_s"] = statistics.median(rates)
    benchmark.extra_info["n_steps"] = res.n_steps
    benchmark.extra_info["cells"] = CELLS


@pytest.mark.bench
def test_bench_swe1d_vs_pyclaw_same_case(benchmark):
    """Both codes run the same 20 s at Courant 0.9; the ratio of throughputs is recorded."""
    pytest.importorskip("clawpack")
    from reference.peers.pyclaw_jump import pyclaw_available, run_pyclaw_jump

    if not pyclaw_available():
        pytest.skip("clawpack does not import")
    v1 = float(velocity_from_froude(F1, Y1))
    y2 = belanger(Y1, v1).y2
    _swe1d(1.0, 0.9, False)
    ours: list[float] = []

    def go():
        res = _swe1d(20.0, 0.9, False)
        ours.append(res.cell_updates_per_s)
        return res

    res = benchmark.pedantic(go, rounds=5, iterations=1)
    peer = [run_pyclaw_jump(Y1, v1, y2, length=LENGTH, cells=CELLS, t_end=20.0, cfl=0.9)
            for _ in range(3)]
    peer_rate = statistics.median(p["cell_updates_per_s"] for p in peer)
    # same physics: both hold the jump at Belanger's depth
    assert math.isclose(res.state.h[-1], y2, rel_tol=1e-3)
    benchmark.extra_info["cell_updates_per_s"] = statistics.median(ours)
    benchmark.extra_info["pyclaw_cell_updates_per_s"] = peer_rate
    benchmark.extra_info["ratio_vs_pyclaw"] = statistics.median(ours) / peer_rate
