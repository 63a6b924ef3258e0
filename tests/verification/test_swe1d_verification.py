"""Verification of the 1D TVD-MacCormack model against exact solutions.

Each tolerance below states where it comes from; the measured values (400 cells unless said)
are in docs/swe1d.md.
"""

from __future__ import annotations

import pytest

from validation.suites import swe1d as suite


def test_lake_at_rest_over_sinusoidal_bed_to_round_off():
    # The bed-slope term uses the same one-sided difference and mean depth as the flux, and
    # the TVD term acts on eta, so still water is an exact discrete steady state: only
    # round-off (1e-16 per operation on O(1) values, a few hundred steps) may appear.
    r = suite.lake_at_rest(cells=200, t_end=10.0)
    assert r["n_steps"] > 100
    assert r["eta_error"] < 1e-12
    assert r["q_max"] < 1e-12


def test_stoker_l1_error_decreases_at_first_order():
    # For a solution with a shock the L1 error of a TVD scheme converges at first order at best
    # (the shock is smeared over a fixed number of cells); we measured orders 1.15, 1.00, 0.95.
    # Requiring >= 0.8 on each refinement allows the asymptotic order 1 minus the rarefaction
    # corners' influence at coarse grids, and fails for a scheme stuck at half order.
    rows = suite.stoker((100, 200, 400))
    assert all(r["status"] == "ok" for r in rows)
    errs = [r["l1_relative"] for r in rows]
    assert errs[0] > errs[1] > errs[2]
    assert all(r["order"] >= 0.8 for r in rows[1:])
    # absolute accuracy at 400 cells: measured 0.18 % relative L1; 0.5 % is the level at which
    # the middle state or the shock speed would be visibly wrong
    assert errs[2] < 5e-3


def test_stoker_tvd_scheme_adds_no_oscillation():
    # The exact profile is monotone, so its total variation is h_l - h_r; a TVD scheme may not
    # exceed it beyond round-off accumulation (measured excess 0.03-0.07 %: the limiter's
    # clipping at the fan corners); 0.2 % catches any real over/undershoot (a 1 % wiggle
    # alone adds 2 % of h_r).
    for r in suite.stoker((100, 400)):
        assert r["total_variation"] <= r["total_variation_exact"] * 1.002


def test_plain_maccormack_fails_on_the_dam_break():
    # Without the TVD term the scheme oscillates at the shock into a thin layer and the depth
    # goes negative: the suite must report that, not hide it.
    rows = suite.stoker((100, 200), tvd="none")
    assert all(r["status"] == "failed" for r in rows)
    assert all("non-positive" in r["message"] for r in rows)


def test_transcritical_bump_shock_position():
    # A captured stationary shock is located to within a cell (the shock spans ~2 cells and
    # the toe is interpolated); measured 0.13, -0.06, 0.12 cells at 100, 200, 400 cells.
    rows = suite.bump_shock((100, 200, 400))
    for r in rows:
        assert r["steady"]
        assert abs(r["error_cells"]) < 1.0
    assert abs(rows[-1]["error_m"]) < abs(rows[0]["error_m"])


@pytest.mark.parametrize("froude", [2.0, 4.0, 6.0, 8.0])
def test_steady_jump_holds_rankine_hugoniot_and_stays_put(froude):
    r = suite.steady_jump(froude, cells=400)
    assert r["status"] == "steady"
    # steady-state tolerance 1e-6 /s on max|dU|/U: measured y2 and momentum defects 1e-6-1e-5;
    # 1e-4 is ten times the largest seen and far below the 1 % a smeared read would give
    assert abs(r["y2_error"]) < 1e-4
    assert r["momentum_mismatch"] < 1e-4
    # discharge uniform away from the jump (conservation): measured < 2e-7
    assert r["q_defect"] < 1e-5
    # neutrally stable jump at Belanger's tailwater: it may shift while the smeared start
    # relaxes (measured 0.2-1 cells) but must not travel
    assert abs(r["toe_drift_cells"]) < 2.0
    # no oscillation: undershoot below y1 under 1 % (measured < 1e-4)
    assert r["undershoot"] < 0.01
    # energy loss matches Belanger's through y2
    assert abs(r["EL_over_E1"] - r["EL_over_E1_belanger"]) < 1e-4


def test_plain_maccormack_cannot_hold_a_strong_jump():
    # The failure the TVD term exists for: at F1 = 4 plain MacCormack blows up.
    r = suite.steady_jump(4.0, cells=200, tvd="none", t_max=20.0)
    assert r["status"] == "failed"


def test_high_courant_number_failure_is_reported():
    # At Cr = 0.9 and F1 = 8 the dissipation allowed by linear stability is too small: the
    # run blows up and the suite says so (docs/swe1d.md, Courant map).
    r = suite.steady_jump(8.0, cells=200, courant=0.9, t_max=60.0)
    assert r["status"] == "failed"
    assert "Courant" in r["message"]  # the message says what to change
