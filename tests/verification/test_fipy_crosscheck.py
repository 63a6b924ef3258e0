"""Implicit FiPy cross-check of the steady hydraulic jump (optional extra ``hjump[fipy]``).

Skipped when FiPy is not installed. Tolerance reasoning, used throughout:

The FiPy model is a conservative finite-volume scheme, so at a discrete steady state the
numerical flux is the same on every face. In the uniform far fields the numerical flux equals
the physical flux, hence ``q`` and the momentum function ``M = q^2/(g h) + h^2/2`` (momentum
flux / g) are the same upstream and downstream *independently of the scheme's order*: the
first-order error only shapes the jump's interior profile and its position, not the conjugate
states. What limits the far-field agreement is the steady residual: the solver stops at a
normalised residual ``max|R| L / F1 < tol = 1e-6``, and the flux can drift across the domain by
at most ``L max|R|``, i.e. ``|dM| / M <= 1e-6``. For the default case
``dM/dy2 = y2 (1 - F2^2)`` turns that into ``|dy2| / y2 <~ 0.7e-6``. Measured: ``|dy2|/y2`` and
``|dM|/M`` of 1e-14 to 1e-9 for F1 = 2, 4, 8 (docs/fipy.md). The tests allow 1e-5, ten times
the bound, which still fails for any non-conservative or wrongly posed formulation (those miss
Belanger by O(1 %)).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("fipy")

from reference.hydraulics import momentum_function  # noqa: E402
from reference.peers.fipy_jump import fipy_available, solve_steady_jump_fipy  # noqa: E402

G = 9.81
Y1 = 0.1
L = 10.0
CELLS = 400
REL_TOL = 1e-5  # 10 x the bound set by the steady residual tol = 1e-6 (module docstring)


def belanger(y1: float, f1: float) -> float:
    """Conjugate depth (m) of a jump with inflow depth `y1` (m) and Froude number `f1`."""
    return 0.5 * y1 * (np.sqrt(1.0 + 8.0 * f1**2) - 1.0)


def _run(f1: float, **kw):
    v1 = f1 * np.sqrt(G * Y1)
    y2 = belanger(Y1, f1)
    return solve_steady_jump_fipy(Y1, v1, y2, length=L, cells=CELLS, g=G, **kw), v1, y2


@pytest.fixture(scope="module")
def default_jump():
    return _run(4.0)


def test_fipy_available():
    assert fipy_available()


@pytest.mark.parametrize("f1", [2.0, 4.0, 8.0])
def test_conjugate_depth_and_momentum_function(f1):
    res, v1, y2 = _run(f1)
    assert res["converged"], f"no steady state: residual {res['residual']:.2e}"
    q1 = Y1 * v1
    m1 = float(momentum_function(Y1, q1, G))
    # Upstream is supercritical and fully imposed: it must stay at the inflow state.
    assert res["y1_num"] == pytest.approx(Y1, rel=REL_TOL)
    # Tailwater read from the last 20 % of cells vs Belanger (see module docstring).
    assert res["y2_num"] == pytest.approx(y2, rel=REL_TOL)
    # Rankine-Hugoniot: same discharge and momentum function on both sides.
    assert res["q1_num"] == pytest.approx(q1, rel=REL_TOL)
    assert res["q2_num"] == pytest.approx(q1, rel=REL_TOL)
    assert res["M1_num"] == pytest.approx(m1, rel=REL_TOL)
    assert res["M2_num"] == pytest.approx(m1, rel=REL_TOL)


def test_discharge_uniform_away_from_jump(default_jump):
    res, v1, _ = default_jump
    q1 = Y1 * v1
    away = np.abs(res["x"] - res["x_toe"]) > 1.0
    # Away from the jump q is uniform to the residual bound. Inside the jump the cell q is NOT
    # q1 for this scheme: the Lax-Friedrichs diffusion a dx/2 h_x carries part of the mass
    # flux (measured up to +50 % of q1 in the jump cells), so only the far fields are checked.
    assert np.ptp(res["q"][away]) / q1 < REL_TOL


def test_toe_stays_put_and_jump_is_sharp(default_jump):
    res, _, _ = default_jump
    dx = L / CELLS
    # Neutral stability: nothing restores the toe, it moves only while the initial sharp step
    # relaxes into the scheme's discrete profile (an O(dx) shift: measured -1.3 to -1.8 dx on
    # 100 to 1600 cells). Four cells is generous yet catches a jump that wanders off.
    assert abs(res["x_toe"] - 0.5 * L) < 4.0 * dx
    # First-order monotone scheme: a stationary jump spreads over a handful of cells
    # (measured 8 between the 5 % and 95 % levels with the global speed).
    assert 1 <= res["jump_cells"] <= 12


def test_large_pseudo_time_steps_converge_in_few_steps(default_jump):
    res, _, _ = default_jump
    # The point of the implicit march: CFL 1e6 steps, a few Newton sweeps each (measured 2
    # steps, 10 to 11 sweeps); an explicit march needs ~4500 steps at CFL 0.9.
    assert res["cfl"] > 1e5
    assert res["n_steps"] <= 5
    assert res["n_sweeps"] <= 40


def test_local_speed_variant_agrees():
    res, v1, y2 = _run(4.0, global_speed=False, cfl=1e4)
    assert res["converged"]
    assert res["y2_num"] == pytest.approx(y2, rel=REL_TOL)
    assert res["M2_num"] == pytest.approx(res["M1_num"], rel=REL_TOL)


def test_missing_fipy_message(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "fipy", None)  # makes ``import fipy`` raise ImportError
    with pytest.raises(ImportError, match=r"pip install 'hjump\[fipy\]'"):
        solve_steady_jump_fipy(Y1, 4.0 * np.sqrt(G * Y1), belanger(Y1, 4.0))
