"""The method-independent jump measurement (reference.measurement): the shared crossing rule
against a brute-force scan, and the one rule used by the SPH toe, the reservoir and PyClaw."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference import measurement as jm


def _brute_first_rise(x, d, level, persist):
    """Scan column by column: the first i > 0 with d[i..i+persist-1] >= level, d[i-1] < level."""
    n = len(d)
    for i in range(n):
        if all(d[j] >= level for j in range(i, min(i + persist, n))) and i + persist <= n and (
                i == 0 or d[i - 1] < level):
            if i == 0:
                return math.nan
            return x[i - 1] + (level - d[i - 1]) * (x[i] - x[i - 1]) / (d[i] - d[i - 1])
    return math.nan


@pytest.mark.parametrize("seed", range(20))
def test_first_rise_matches_a_brute_force_scan(seed):
    rng = np.random.default_rng(seed)
    x = np.cumsum(rng.uniform(0.5, 1.5, 30))
    d = rng.uniform(0.0, 1.0, 30)
    for persist in (1, 2, 3):
        got = jm.first_rise(x, d, 0.6, persist)
        want = _brute_first_rise(x, d, 0.6, persist)
        assert (math.isnan(got) and math.isnan(want)) or got == pytest.approx(want, rel=1e-12)


def test_the_toe_is_the_first_rise_of_its_level():
    x = np.linspace(0.05, 2.95, 30)
    d = np.where(x < 1.23, 0.1, 0.5)
    level = 0.1 + jm.TOE_FRACTION * 0.4
    assert jm.toe_position(x, d, 0.1, 0.5) == jm.first_rise(x, d, level, jm.TOE_PERSIST)
    # PyClaw's mid-depth toe is the same rule with fraction 0.5 and no persistence
    assert jm.toe_position(x, d, 0.1, 0.5, fraction=0.5, persist=1) == jm.first_rise(
        x, d, 0.3, 1)


def test_a_shock_is_found_on_a_captured_profile():
    x = np.linspace(0.0, 10.0, 101)
    h = np.where(x < 4.02, 0.1, 0.5179)
    s = jm.locate_shock(x, h)
    assert s is not None and s.x_toe == pytest.approx(4.05, abs=0.1)
    assert (s.y_up, s.y_down) == (0.1, 0.5179)
    assert jm.locate_shock(x, np.full(101, 0.3)) is None  # level water: no jump
