"""The issue's accuracy targets for the SPH flume (slow: 614 s alone on 2 idle cores).

Smooth bed, F1 = 4, 10 particles per y1 (data/scenes/smooth_f4.toml as shipped: the
eddy-viscosity closure), the tailwater controller holding the toe: y2 within 3 % of
Belanger's conjugate depth of the *measured* inflow (y1, V1 at the middle of the
supercritical reach: the stream that reaches the jump) and of the injected stream; E_L/E1
within 3 points of Belanger's; the toe within one y1 (its std over the averaging window);
mass balance error < 0.5 %. The 3 % and 3 points are the issue's targets (a 2D model of a
frictionless smooth bed should meet Belanger's momentum balance to its measurement error: the
surface is read to +-dx/2 = +-1 % of y2 at 10 particles per y1, the time average scatters by
its y2_sem).
"""

from __future__ import annotations

import pytest

from reference.scene import load_case
from sph.scenarios.flume import flume_from_case, run_flume
from validation.datasets import DATA_DIR

pytestmark = pytest.mark.slow
# Met since the eddy-viscosity closure (2026-12-21; docs/flume.md, "The eddy-viscosity
# closure"): with the artificial viscosity alone the wall jet under the roller did not mix out
# (beta2 1.7), the section's depth read 10-15 % low, the toe swung by 0.2 m under the
# controller and roller water thickened the measured inflow (y1 0.143 m). With the closure the
# 8 s run at 10 per y1 read, over 2.5-4 s: y2 -2.3 %, E_L/E1 +1.2 points, toe std 0.03 m,
# y1 0.100 m; over 4-8 s: y2 -2.9 %. The y2 margin is thin at this resolution: the full
# report's accuracy suite (same 4 s / 1.5 s window) read -2.8, -2.2 and -0.86 % at 5, 10 and
# 20 per y1, so the shortfall closes with resolution, slowly below 10 per y1 (docs/flume.md).


@pytest.fixture(scope="module")
def smooth10():
    case = load_case(DATA_DIR / "scenes" / "smooth_f4.toml")
    fl = flume_from_case(case)
    assert fl.viscosity == "eddy"
    return run_flume(fl, t_end=4.0, average=1.5, threads=2)


def test_y2_matches_belanger(smooth10):
    s = smooth10.summary
    assert s["y2"] == pytest.approx(s["y2_belanger"], rel=0.03)


def test_y2_matches_belanger_for_the_injected_stream(smooth10):
    # the measured inflow could be thickened by roller water (as it was before the closure,
    # which lowered Belanger's y2 for it): the injected stream's y2 is the firmer reference
    assert smooth10.summary["y2"] == pytest.approx(smooth10.flume.y2_belanger, rel=0.03)


def test_the_wall_jet_mixes_out_at_the_y2_section(smooth10):
    # the closure's mechanism: a uniform velocity profile at the y2 section (beta2 1.0006 in
    # the 8 s run; 1.5-1.9 with the artificial viscosity alone). The bound lies below the
    # 1.07 of half the eddy viscosity at 5 per y1, which left y2 5 % low (docs/flume.md)
    assert smooth10.summary["beta2"] < 1.05


def test_loss_matches_belanger(smooth10):
    s = smooth10.summary
    assert abs(s["EL_over_E1"] - s["EL_over_E1_belanger"]) < 0.03


def test_toe_holds_within_one_y1(smooth10):
    s = smooth10.summary
    assert s["x_toe_std"] < smooth10.flume.y1


def test_mass_balance(smooth10):
    assert abs(smooth10.summary["mass_balance_error"]) < 0.005
