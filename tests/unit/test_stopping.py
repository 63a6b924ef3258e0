"""When a flume run has its answer (sph.measurement.stopping): the rules on synthetic series, then
the flume stopping on them at CI size."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.errors import InputError
from sph.measurement.stopping import (
    CONVERGED,
    FIXED,
    MIN_BATCHES,
    NOT_CONVERGED,
    NOT_SETTLED,
    SteadyStop,
    StopState,
    batch_means,
    settled,
    y2_converged,
)

DT = 0.01  # the flume samples every 0.1 sqrt(y1/g): 0.01 s at y1 = 0.1 m
RULE = SteadyStop.for_flume(0.1, 9.81, t_start=1.0)  # window 1.01 s, average 2.02 s
TARGET = 0.8


def _series(t_end: float, tailwater, toe=TARGET, y2=0.5, noise: float = 0.0, seed: int = 0):
    t = np.arange(0.0, t_end + DT / 2, DT)
    rng = np.random.default_rng(seed)
    tw = tailwater(t) if callable(tailwater) else np.full_like(t, tailwater)
    toes = toe(t) if callable(toe) else np.full_like(t, toe)
    y2s = (y2(t) if callable(y2) else np.full_like(t, y2)) * (1 + noise * rng.standard_normal(
        t.size))
    return t, toes, tw, y2s


def test_the_flume_rules_scale_with_the_inflow_time():
    r = SteadyStop.for_flume(0.1, 9.81, t_start=1.0)
    T = math.sqrt(0.1 / 9.81)
    assert r.window == pytest.approx(10 * T) and r.average == pytest.approx(20 * T)
    assert r.batch * 5 == pytest.approx(r.average) and r.toe_tol == 0.1
    assert r.t_min == pytest.approx(1.0 + 10 * T)


@pytest.mark.parametrize("kw", [{"window": 0.0}, {"average": -1.0}, {"batch": math.nan},
                                {"toe_tol": math.inf}, {"y2_tol": 0}, {"t_min": -1.0},
                                {"batch": 1.0}])
def test_bad_rules_are_refused(kw):
    args = {"window": 1.0, "average": 2.0, "batch": 0.5, "toe_tol": 0.1} | kw
    with pytest.raises(InputError):
        SteadyStop(**args)


def test_a_held_toe_with_a_still_tailwater_has_settled_only_after_t_min():
    t, toe, tw, y2 = _series(3.0, 0.45)
    assert settled(RULE, t, toe, tw, y2, TARGET)
    early = t <= RULE.t_min - 0.05  # the controller had not started: a held tailwater
    assert not settled(RULE, t[early], toe[early], tw[early], y2[early], TARGET)


def test_a_moving_tailwater_or_a_toe_off_target_has_not_settled():
    # 1 % per window: twice the 0.5 % the rule allows
    t, toe, tw, y2 = _series(3.0, lambda t: 0.45 * (1 + 0.01 * t / RULE.window))
    assert not settled(RULE, t, toe, tw, y2, TARGET)
    # 0.4 % per window: inside the rule
    t, toe, tw, y2 = _series(3.0, lambda t: 0.45 * (1 + 0.004 * t / RULE.window))
    assert settled(RULE, t, toe, tw, y2, TARGET)
    t, toe, tw, y2 = _series(3.0, 0.45, toe=TARGET + 1.5 * RULE.toe_tol)
    assert not settled(RULE, t, toe, tw, y2, TARGET)
    t, toe, tw, y2 = _series(3.0, 0.45, toe=math.nan)  # no toe: no jump to hold
    assert not settled(RULE, t, toe, tw, y2, TARGET)


def test_without_a_controller_the_y2_halves_decide():
    t, toe, tw, y2 = _series(3.0, 0.45, y2=0.5)
    assert settled(RULE, t, toe, tw, y2, None)
    t, toe, tw, y2 = _series(3.0, 0.45, y2=lambda t: 0.5 * (1 + 0.02 * t))
    assert not settled(RULE, t, toe, tw, y2, None)


def test_batch_means_match_a_brute_force_loop():
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 2.0 + DT / 2, DT)
    y = rng.standard_normal(t.size)
    y[5] = math.nan
    got = batch_means(t, y, 0.3, 1.95, 0.4)
    want = []
    for b in range(4):  # 1.65 s / 0.4 s: four whole batches
        lo, hi = 0.3 + 0.4 * b, 0.3 + 0.4 * (b + 1)
        vals = [v for ti, v in zip(t, y, strict=True)
                if lo - 1e-12 <= ti < hi - 1e-12 and math.isfinite(v)]
        want.append(sum(vals) / len(vals))
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_y2_converges_when_its_standard_error_is_small_and_it_does_not_drift():
    t0 = 1.0
    # 2 % sample noise, 40 samples a batch: the batch means scatter by ~0.3 %, their mean's
    # standard error ~0.15 %, well inside 1 %
    t, _, _, y2 = _series(t0 + RULE.average, 0.45, noise=0.02)
    ok, se = y2_converged(RULE, t, y2, t0)
    assert ok and 0 < se < RULE.y2_tol
    # 30 % sample noise: a standard error ~2 %, above 1 %
    t, _, _, y2 = _series(t0 + RULE.average, 0.45, noise=0.3)
    ok, se = y2_converged(RULE, t, y2, t0)
    assert not ok and se > RULE.y2_tol
    # a 4 % ramp over the window: small scatter about the trend, but the halves (and the mean
    # against the last value) differ by ~2 %; a 1 % ramp: by ~0.5 %, inside the tolerance
    t, _, _, y2 = _series(t0 + RULE.average, 0.45, y2=lambda t: 0.5 * (1 + 0.02 * t))
    assert not y2_converged(RULE, t, y2, t0)[0]
    t, _, _, y2 = _series(t0 + RULE.average, 0.45, y2=lambda t: 0.5 * (1 + 0.005 * t))
    assert y2_converged(RULE, t, y2, t0)[0]
    # too short a window: no decision, and no standard error yet
    ok, se = y2_converged(RULE, t, y2, t0 + 0.5 * RULE.average)
    assert not ok and math.isnan(se)


def test_a_run_settles_then_stops_once_converged():
    """The tailwater ramps by 10 % of its start a second until 2 s, then holds at 1.2 times
    it: settling passes once the window's drift, 0.1 (2 s - (t - window)) / 1.2, is down to
    0.5 %, and the run stops one averaging window later."""
    ramp_end, rate = 2.0, 0.1
    t, toe, tw, y2 = _series(10.0, lambda t: 0.45 * (1 + rate * np.minimum(t, ramp_end)),
                             noise=0.01)
    t_pass = ramp_end + RULE.window - RULE.drift_tol * (1 + rate * ramp_end) / rate
    state = StopState(RULE, TARGET, cap=10.0)
    started = stopped = None
    for k in range(2, t.size):
        start, stop = state.update(t[:k], toe[:k], tw[:k], y2[:k])
        if start:
            started = t[k - 1]
        if stop:
            stopped = t[k - 1]
            break
    assert started == pytest.approx(t_pass, abs=2 * DT)
    assert stopped == pytest.approx(started + RULE.average, abs=2 * DT)
    assert state.reason == CONVERGED and state.t_settled == started
    assert 0 < state.y2_standard_error < RULE.y2_tol


def test_a_run_that_never_settles_averages_the_last_window_and_says_so():
    cap = 6.0
    t, toe, tw, y2 = _series(cap, lambda t: 0.45 * (1 + 0.05 * t))
    state = StopState(RULE, TARGET, cap=cap)
    for k in range(2, t.size + 1):
        start, stop = state.update(t[:k], toe[:k], tw[:k], y2[:k])
        assert not stop  # an unsettled run is never called converged: it runs to the cap
        if start:
            assert t[k - 1] == pytest.approx(cap - RULE.average, abs=DT)
    assert state.reason == NOT_SETTLED and state.forced


def test_a_settled_run_whose_y2_wanders_runs_to_the_cap():
    cap = 8.0
    t, toe, tw, y2 = _series(cap, 0.45, noise=0.5)
    state = StopState(RULE, TARGET, cap=cap)
    assert not any(state.update(t[:k], toe[:k], tw[:k], y2[:k])[1]
                   for k in range(2, t.size + 1))
    assert state.reason == NOT_CONVERGED and state.y2_standard_error > RULE.y2_tol


# --- the flume, at CI size -------------------------------------------------------------------

@pytest.fixture(scope="module")
def small_flume():
    from sph.scenarios.flume import Flume

    return Flume(y1=0.1, v1=4.0 * math.sqrt(9.81 * 0.1), dx=0.1 / 4, hold_toe=True)


def test_the_flume_stops_when_its_rule_is_met(small_flume):
    """A rule every series meets at once (tolerances of 100 %, no settling delay): the run
    stops after one settling window and one averaging window of its own, well before the
    cap, and its summary averages that window."""
    from sph.scenarios.flume import run_flume

    easy = SteadyStop(window=0.05, average=0.1, batch=0.1 / MIN_BATCHES, toe_tol=10.0,
                      drift_tol=1.0, y2_tol=1.0)
    res = run_flume(small_flume, t_end=1.0, threads=1, steady=easy)
    s = res.summary
    assert s["stop_reason"] == CONVERGED
    assert s["t_end"] < 0.3 and s["t_cap"] == 1.0  # window + average + a sample or two
    assert s["average_window_s"] == pytest.approx(easy.average, abs=0.02)
    assert s["t_settled"] == pytest.approx(s["t_end"] - s["average_window_s"])
    assert res.series["t"][-1] == pytest.approx(s["t_end"], abs=0.02)


def test_the_flume_runs_to_its_cap_when_the_rule_is_never_met(small_flume):
    """Settling allowed only after the cap (t_min): the averaging starts at cap - average
    and the run ends at the cap, saying it had not settled. (A y2 tolerance cannot force
    this at CI size: y2 reads whole particle layers, so its batch means can be equal.)"""
    from sph.scenarios.flume import run_flume

    late = SteadyStop(window=0.05, average=0.1, batch=0.1 / MIN_BATCHES, toe_tol=10.0,
                      drift_tol=1.0, y2_tol=1.0, t_min=10.0)
    s = run_flume(small_flume, t_end=0.3, threads=1, steady=late).summary
    assert s["stop_reason"] == NOT_SETTLED and s["t_end"] == pytest.approx(0.3)
    assert s["average_window_s"] == pytest.approx(late.average, abs=0.02)
    fixed = run_flume(small_flume, t_end=0.2, average=0.1, threads=1).summary
    assert fixed["stop_reason"] == FIXED and fixed["t_end"] == pytest.approx(0.2)
