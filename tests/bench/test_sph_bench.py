"""Speed of the SPH engine (pytest-benchmark; no wall-clock thresholds).

Run with ``python -m pytest tests/bench --benchmark-enable -n 0``. Case: the dam break at a/80
(12 800 fluid + boundary = 15 458 particles) and at a/125 (35 393, inside the 20-50k range of
the engine's speed target), 100 steps from a warm start; figure of merit particle-steps per
second, with 1 thread and with all threads.
"""

from __future__ import annotations

import statistics

import numba
import pytest

from sph.engine.simulation import Simulation
from sph.scenarios.dambreak import DamBreak


def _sim(threads: int, per_a: int) -> Simulation:
    particles, scheme, domain = DamBreak(dx=1 / per_a).build()
    return Simulation(particles, scheme, domain, threads=threads)


@pytest.mark.bench
@pytest.mark.parametrize("per_a", [80, 125])
@pytest.mark.parametrize("threads", [1, numba.config.NUMBA_NUM_THREADS])
def test_bench_sph_dambreak_steps(benchmark, threads, per_a):
    sim = _sim(threads, per_a)
    sim.run(1e-4)  # compile and settle
    warm = sim.stats.n_steps
    rates: list[float] = []

    def go():
        n0, w0 = sim.stats.n_steps, sim.stats.wall_time_s
        # about 100 steps at the current step size (dt_min, the first steps', is 4x smaller
        # at a/125: the column's initial pressure transient)
        sim.run(sim.t + 100 * sim._dt())
        rates.append(sim.p.n * (sim.stats.n_steps - n0) / (sim.stats.wall_time_s - w0))

    benchmark.pedantic(go, rounds=3, iterations=1)
    # dt varies little over a few hundred steps: each round takes about 100
    assert sim.stats.n_steps - warm >= 50
    benchmark.extra_info["particle_steps_per_s"] = statistics.median(rates)
    benchmark.extra_info["threads"] = sim.threads
    benchmark.extra_info["n_particles"] = sim.p.n
