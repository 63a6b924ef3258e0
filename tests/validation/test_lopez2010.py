"""The source paper's validation case: the Lopez et al. (2010) reservoir release (slow).

data/scenes/lopez2010.toml run to 20 s (sph.scenarios.reservoir, validation.suites.lopez) and
compared
with the source paper's Table 1 (data/lopez2010_table1.csv). Tolerances come from the paper's
own scatter: once its jump is steady (t >= 10 s, its Fig. 4), its SPH2 y2 lies -4.1 %, +0.3 %
and +1.2 % from Belanger's y2 of its y1, F1, and its two SPH models within 1 % of each other;
so y2 within 5 % of SPH2 (and of Belanger's y2 of our own y1, F1) is the paper's agreement.
Its F1 spans 3.36-3.60 over 5-20 s: F1 within 0.25 of the table.

Measured with this module's settings (dx = 0.2 m, 22,476 particles, 40 min on one thread;
docs/flume.md, "The reservoir release"): the stream reaches the weir at 9.5 s (the paper:
"after 10 sec") and has y = 0.81-0.82 m, v = 10.1 m/s, F = 3.5-3.6 just upstream of it at 15
and 20 s, the paper's y1, v1, F1; but it rides over the weir and no jump forms, so y1, F1
(which the jump defines) and y2 are not measured: those tests are strict expected failures.
"""

from __future__ import annotations

import math

import pytest

from validation.suites.lopez import lopez_suite

pytestmark = pytest.mark.slow
DX = 0.2  # m, the paper's spacing
NO_JUMP = pytest.mark.xfail(strict=True, reason=(
    "measured at dx = 0.2 m: no jump at 5, 10, 15, 20 s (the stream, F = 3.5-4.7, rides over "
    "the weir; the local Froude number is below 1 only in the last 1 m column at the weir "
    "face), so y1, F1 and y2 are NaN (docs/flume.md)"))


@pytest.fixture(scope="module")
def lopez():
    return lopez_suite(dx=DX, t_end=20.0, threads=None)


def test_mass_balance_is_exact(lopez):
    # every particle is in the domain or counted over the weir (equal particle masses)
    s = lopez["summary"]
    assert s["mass_balance_error"] == 0.0
    assert s["n_fluid"] + s["n_passed_weir"] == s["n_fluid0"]
    assert s["n_passed_weir"] > 0


def test_stream_reaches_the_weir_when_the_paper_says(lopez):
    # "After 10 sec, the wave arrives in front of the weir" (paper, Fig. 5 discussion); its
    # profiles are 5 s apart, so the arrival lies in (5, 10] s: the first water over the weir
    # within (5, 10.5] s (one output of 0.5 s of slack)
    t = lopez["series"]["t"]
    passed = lopez["series"]["n_passed"]
    first = next(ti for ti, n in zip(t, passed, strict=True) if n > 0)
    assert 5.0 < first <= 10.5


@NO_JUMP
def test_a_jump_at_every_table_time(lopez):
    for row in lopez["rows"]:
        assert math.isfinite(row["x_front"]), row["t"]


@NO_JUMP
def test_y2_against_the_papers_sph2(lopez):
    for row in lopez["rows"]:
        if row["t"] >= 10.0:  # the paper's steady part
            assert abs(row["y2_rel_error_sph2"]) < 0.05, row


@NO_JUMP
def test_y2_against_belanger_of_our_stream(lopez):
    for row in lopez["rows"]:
        if row["t"] >= 10.0:
            assert abs(row["y2_rel_error_own_belanger"]) < 0.05, row


@NO_JUMP
def test_froude_number_against_table1(lopez):
    for row in lopez["rows"]:
        if row["t"] >= 10.0:
            assert abs(row["F1_error"]) < 0.25, row
