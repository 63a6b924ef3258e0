"""Gharangik & Chaudhry (1991) Test 4: the 1D model against a measured jump profile."""

from __future__ import annotations

from validation.suites import swe1d as suite


def test_measured_toe_inside_the_model_band_of_the_manning_range():
    # Manning n of this test is only known as the flume's range 0.008-0.011 (data file), so the
    # model gives a band of toe positions; the measured toe (bracketed by gauges 0.3 m apart)
    # must overlap it. More friction raises the supercritical depth faster and the
    # subcritical depth upstream of the tailgate, so the jump forms further upstream: the band
    # is ordered.
    r = suite.gharangik_test4(manning=suite.GC_MANNING, cells=200)
    lo, hi = r["measured_toe"]
    toes = {run["manning"]: run["x_toe"] for run in r["runs"]}
    assert toes[0.011] < toes[0.008]
    assert toes[0.011] <= hi and toes[0.008] >= lo


def test_depths_outside_the_roller_within_gauge_and_surface_scatter():
    # A 1D model has no roller, so depths are compared outside the measured jump length.
    # Mid-range n = 0.0095: measured RMS 1.6 mm outside the jump. Allowed 5 mm: point-gauge
    # accuracy 0.3 mm plus surface fluctuations of a few mm in a turbulent tailwater
    # (G&C 1991 report the tailwater to 1 mm). The whole-profile RMS (about 2 cm) is dominated
    # by the roller and is only reported.
    r = suite.gharangik_test4(manning=(0.0095,), cells=400)
    run = r["runs"][0]
    assert run["rms_outside_jump_m"] < 5e-3
    lo, hi = r["measured_toe"]
    assert lo - 0.3 < run["x_toe"] < hi + 0.3
