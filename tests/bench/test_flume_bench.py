"""Speed of the SPH flume (pytest-benchmark; no wall-clock thresholds).

Run with ``python -m pytest tests/bench --benchmark-enable -n 0``. Case: the smooth flume at
F1 = 4, y1 = 0.1 m (``Flume(y1=0.1, v1=4 sqrt(g y1))``) at 10 and 20 particles per y1, with
each closure of :mod:`sph.engine.closures`, 100 steps after a short warm start, open boundaries
included (a step as :func:`sph.scenarios.flume.run_flume` takes it, without the probes); figure of
merit particle-steps per second of the active particles (the recycling pool's parked ones, which
every loop skips, not counted), with all threads. Without ``--benchmark-enable`` each case runs
once at 4 particles per y1 for 5 steps: the path is checked, not timed.
"""

from __future__ import annotations

import math
import statistics

import numba
import numpy as np
import pytest

from reference.scene import SPH_VISCOSITIES
from sph.engine.physics import INACTIVE
from sph.engine.simulation import Simulation
from sph.scenarios.flume import Flume

Y1 = 0.1
V1 = 4.0 * math.sqrt(9.81 * Y1)


def _sim(per_y1: float, viscosity: str) -> Simulation:
    setup = Flume(y1=Y1, v1=V1, dx=Y1 / per_y1, viscosity=viscosity).build()
    return Simulation(setup.particles, setup.scheme, setup.domain,
                      threads=numba.config.NUMBA_NUM_THREADS,
                      boundaries=[setup.open_boundaries], eddy=setup.eddy)


@pytest.mark.bench
@pytest.mark.parametrize("viscosity", SPH_VISCOSITIES)
@pytest.mark.parametrize("per_y1", [10, 20])
def test_bench_flume_steps(benchmark, per_y1, viscosity):
    timed = not benchmark.disabled
    sim = _sim(per_y1 if timed else 4, viscosity)
    sim.run(1e-3)  # compile, and the first steps' transient
    warm = sim.stats.n_steps
    steps = 100 if timed else 5
    rates: list[float] = []

    def go():
        n0, w0 = sim.stats.n_steps, sim.stats.wall_time_s
        active = int(np.count_nonzero(sim.p.kind != INACTIVE))
        sim.run(sim.t + steps * sim._dt())
        rates.append(active * (sim.stats.n_steps - n0) / (sim.stats.wall_time_s - w0))

    benchmark.pedantic(go, rounds=3 if timed else 1, iterations=1)
    assert sim.stats.n_steps - warm >= steps // 2  # dt varies little over the rounds
    assert math.isfinite(sim.p.rho.sum())
    benchmark.extra_info["particle_steps_per_s"] = statistics.median(rates)
    benchmark.extra_info["threads"] = sim.threads
    benchmark.extra_info["n_particles"] = sim.p.n
    benchmark.extra_info["n_active"] = int(np.count_nonzero(sim.p.kind != INACTIVE))
