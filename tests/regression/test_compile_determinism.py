"""What the compiled loops' rounding depends on, and what it does not.

Numba compiles each kernel in the first process that finds no cache (a fresh clone, CI, a
new Numba) and later processes load the cached machine code. Measured 2026-12-21 (dam break
a = 0.2 m, dx = 0.02 m): two fresh compilations under different Python hash seeds give the
same numbers to the last bit, and so do two runs from one cache, but a fresh compilation and
a cached load of the pair loop (``sph.engine.physics.interactions``, the only kernel whose cache
changed the result) differ in the last bit within 0.01 s of simulated time. Without LLVM's
``reassoc`` flag the two agree, but the dam break then runs x0.70 and the flume x0.77, so
the flag stays (sph.engine.kernel.FASTMATH) and the difference is documented (docs/sph.md,
"Reproducibility"); the last test below records it and fails once it disappears.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

# slow: two fresh compilations of the solver in subprocesses (about 3 minutes on 2 cores)
pytestmark = [pytest.mark.slow,
              pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") != "0",
                                 reason="the compiled code is what is under test")]

# dam breaks with artificial viscosity and with SPS: between them every term of the pair
# loop and of the SPS stress; 0.1 s (about 1 000 steps) brought the last-bit difference of
# a cached pair loop to the energy budget's digits by t = 0.01 s
SCRIPT = """
import json
from sph.scenarios.dambreak import DamBreak, run_dambreak
out = {}
for visc in ("artificial", "sps"):
    r = run_dambreak(DamBreak(a=0.2, dx=0.02, t_end=0.1, viscosity=visc), threads=2)
    out[visc] = [r.n_steps, r.front, r.energy]
print(json.dumps(out))
"""


def _run(seed: int, cache: Path) -> dict:
    env = dict(os.environ, PYTHONHASHSEED=str(seed), NUMBA_CACHE_DIR=str(cache),
               NUMBA_NUM_THREADS="2")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    got = subprocess.run([sys.executable, "-c", SCRIPT], cwd=ROOT, env=env, text=True,
                         capture_output=True, timeout=1800)
    assert got.returncode == 0, got.stderr
    return json.loads(got.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, dict]:
    a = tmp_path_factory.mktemp("cache_a")
    b = tmp_path_factory.mktemp("cache_b")
    out = {"fresh_1": _run(1, a)}  # compiles everything and fills cache a
    assert any(a.rglob("*.nbc")), "nothing was cached: the comparisons would be void"
    out["cached_1"] = _run(2, a)
    out["cached_2"] = _run(3, a)
    out["fresh_2"] = _run(4, b)
    return out


def _same(x: dict, y: dict) -> None:
    for visc in ("artificial", "sps"):
        assert x[visc][0] == y[visc][0], f"{visc}: step counts differ"
        # exact: json round-trips every float; any difference is the compilation's rounding
        assert x[visc] == y[visc], f"{visc}: the two runs round differently"


def test_two_fresh_compilations_give_identical_runs(runs):
    _same(runs["fresh_1"], runs["fresh_2"])


def test_two_runs_from_one_cache_are_identical(runs):
    _same(runs["cached_1"], runs["cached_2"])


@pytest.mark.xfail(strict=True, reason="with reassoc a cached pair loop rounds differently "
                   "from a freshly compiled one (module docstring); strict: a Numba or "
                   "kernel change that removes the difference shows up here")
def test_a_cached_pair_loop_rounds_like_a_fresh_one(runs):
    _same(runs["fresh_1"], runs["cached_1"])
