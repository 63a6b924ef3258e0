"""PyClaw (Clawpack) peer of the 1D steady hydraulic jump: correctness and speed.

Skipped unless the optional extra is installed (``pip install 'hjump[clawpack]'``,
which needs gfortran).  The default case: y1 = 0.1 m, F1 = 4, y2 = Belanger conjugate
depth (0.517891 m), L = 10 m, 400 cells (dx = 0.025 m), CFL 0.9, t_end = 20 s.

Tolerances come from what the peer gives here (Clawpack 5.14, Roe + entropy fix, MC):

* Sharp Belanger step at L/2 (a cell face): the Roe solver resolves a stationary
  shock with one wave of speed zero, so the step is held to round-off (measured:
  y2_num error 0, toe at L/2 exactly, steady residual 0, |q/q1 - 1| ~ 3e-16).
  Tolerances 1e-9 leave room for compiler and platform differences only.
* Initial step smeared linearly over 1 m (40 cells): the run must relax to the
  jump.  Measured at t_end = 20 s: y2_num error < 1e-4 %, toe 0.87 cells upstream
  of L/2 (one intermediate shock cell), residual max|h(20 s) - h(19 s)| = 5.6e-4 m
  (1.1e-8 m by 40 s).  Tolerances: 0.1 % on y2, 2 cells on the toe, 2e-3 m on
  the residual, 0.5 % on the discharge away from the jump.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("clawpack")

from reference.peers.pyclaw_jump import pyclaw_available, run_pyclaw_jump  # noqa: E402

if not pyclaw_available():
    pytest.skip("clawpack is installed but clawpack.pyclaw / riemann do not import",
                allow_module_level=True)

G = 9.81
Y1 = 0.1
F1 = 4.0
V1 = F1 * math.sqrt(G * Y1)
Y2 = 0.5 * Y1 * (math.sqrt(1.0 + 8.0 * F1**2) - 1.0)
LENGTH = 10.0
CELLS = 400
DX = LENGTH / CELLS

REPO_ROOT = Path(__file__).resolve().parents[2]


def _run(**kwargs: Any) -> dict[str, Any]:
    """Run the default steady-jump case with PyClaw, overriding ``kwargs``."""
    params: dict[str, Any] = {"length": LENGTH, "cells": CELLS, "t_end": 20.0, "cfl": 0.9, "g": G}
    params.update(kwargs)
    return run_pyclaw_jump(Y1, V1, Y2, **params)


def test_belanger_depth_of_default_case() -> None:
    """The default tailwater is the Belanger conjugate depth of y1 = 0.1 m, F1 = 4."""
    assert Y2 == pytest.approx(0.517891, abs=1e-6)
    assert V1 == pytest.approx(3.9618, abs=1e-4)


def test_pyclaw_holds_sharp_steady_jump() -> None:
    """The sharp Belanger step at L/2 stays put, with the Belanger tailwater."""
    out = _run()
    assert out["stop"] == "t_end"
    assert out["t"] == pytest.approx(20.0)
    assert out["x"].shape == out["h"].shape == out["q"].shape == (CELLS,)
    assert out["n_steps"] > 0
    assert out["n_rejected"] == 0
    assert out["cell_updates"] == out["n_steps"] * CELLS
    assert out["cfl_max_seen"] <= 0.9 + 1e-9
    # dt ~ CFL dx / (v1 + sqrt(g y1)): a lower bound on the step count of a 20 s run.
    assert out["n_steps"] >= 20.0 * (V1 + math.sqrt(G * Y1)) / (0.9 * DX)
    assert out["y2_num"] == pytest.approx(Y2, rel=1e-9)
    assert abs(out["x_toe"] - 0.5 * LENGTH) <= 1e-9
    assert out["steady_residual"] <= 1e-9
    np.testing.assert_allclose(out["q"], Y1 * V1, rtol=1e-9)


@pytest.mark.parametrize("outflow_bc", ["characteristic", "extrapolate"])
def test_pyclaw_relaxes_to_steady_jump(outflow_bc: str) -> None:
    """A step smeared over 1 m relaxes to a jump at L/2 with the Belanger tailwater."""
    out = _run(step_width=1.0, outflow_bc=outflow_bc)
    assert out["y2_num"] == pytest.approx(Y2, rel=1e-3)
    assert abs(out["x_toe"] - 0.5 * LENGTH) <= 2.0 * DX
    assert out["steady_residual"] < 2e-3
    far = np.abs(out["x"] - out["x_toe"]) > 0.1 * LENGTH
    np.testing.assert_allclose(out["q"][far], Y1 * V1, rtol=5e-3)
    np.testing.assert_allclose(out["h"][out["x"] < 0.4 * LENGTH], Y1, rtol=1e-6)


def test_pyclaw_peer_is_silent_and_writes_no_files(tmp_path: Path) -> None:
    """Importing PyClaw and running the peer prints nothing and leaves no pyclaw.log."""
    code = (
        "from reference.peers.pyclaw_jump import run_pyclaw_jump\n"
        f"run_pyclaw_jump({Y1}, {V1}, {Y2}, cells=50, t_end=0.5)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True,
        timeout=120, check=False, env={**os.environ, "PYTHONPATH": str(REPO_ROOT)},
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_run_pyclaw_jump_rejects_bad_input() -> None:
    """Non-physical parameters are refused before PyClaw is set up."""
    with pytest.raises(ValueError):
        run_pyclaw_jump(Y1, V1, Y2, cfl=1.5)
    with pytest.raises(ValueError):
        run_pyclaw_jump(-Y1, V1, Y2)
    with pytest.raises(ValueError):
        run_pyclaw_jump(Y1, V1, Y2, outflow_bc="wall")


@pytest.mark.bench
def test_bench_pyclaw_steady_jump(benchmark: Any) -> None:
    """Time the default 400-cell, 20 s steady-jump run (evolve plus setup)."""
    runs: list[dict[str, Any]] = []

    def run() -> dict[str, Any]:
        out = _run()
        runs.append(out)
        return out

    benchmark.pedantic(run, rounds=3, iterations=1)
    rates = [r["cell_updates_per_s"] for r in runs]
    best = runs[int(np.argmax(rates))]
    benchmark.extra_info["cell_updates_per_s"] = float(np.median(rates))
    benchmark.extra_info["cell_updates_per_s_best"] = float(max(rates))
    benchmark.extra_info["evolve_wall_time_s_median"] = float(
        np.median([r["wall_time_s"] for r in runs]))
    benchmark.extra_info["n_steps"] = best["n_steps"]
    benchmark.extra_info["cells"] = CELLS
    benchmark.extra_info["solver"] = "pyclaw classic, roe+efix, MC, cfl 0.9"
    assert best["y2_num"] == pytest.approx(Y2, rel=1e-3)
