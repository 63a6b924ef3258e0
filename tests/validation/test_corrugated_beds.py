"""The four beds at 5 particles per y1 against the published direction of the corrugated-bed
findings (slow: four SPH flume runs, about 8 minutes of CPU on one thread).

The laboratory studies of data/corrugated_bed_findings.csv (Ead & Rajaratnam 2002; Izadjoo &
Shafai-Bejestan 2007; the Mashhad sinusoidal-bed study) find the tailwater that holds a jump
on a corrugated bed about 20 % lower than on a smooth bed at the same inflow. The direction
is checked, not the size: a corrugated bed's tailwater must lie below the smooth bed's by more
than the SPH scatter of the difference (the stds over the averaging window, propagated:
``validation.corrugated_suite.relative_change``), i.e. ``change + scatter < 0``. The tailwater
is the flume's steadiest measure: its std over the window was 2.1-4.4 % of the mean in the
quick-report runs (docs/validation.md, "Corrugated beds"), so the propagated scatter of the
change is about 5 %, a quarter of the published 20 %: a drop of that size would show.
"""

from __future__ import annotations

import pytest

from validation import corrugated_suite as cs

pytestmark = pytest.mark.slow

# measured (docs/validation.md, "Corrugated beds"; the quick report's runs, one thread): the
# tailwater change from the smooth bed and its propagated scatter
NOT_LOWER = {
    "triangular": pytest.mark.xfail(strict=True, reason="measured tailwater 0.4897 +- 0.0104 "
                                    "m vs smooth 0.4856 +- 0.0213 m: +0.9 +- 4.9 %"),
    "trapezoidal": pytest.mark.xfail(strict=True, reason="measured tailwater 0.4757 +- "
                                     "0.0146 m vs smooth 0.4856 +- 0.0213 m: -2.0 +- 5.2 %"),
    "sinusoidal": pytest.mark.xfail(strict=True, reason="measured tailwater 0.4895 +- 0.0108 "
                                    "m vs smooth 0.4856 +- 0.0213 m: +0.8 +- 4.9 %"),
}


@pytest.fixture(scope="module")
def suite() -> dict:
    s = cs.SETTINGS["quick"]
    return cs.corrugated_suite(**s, threads=1)


def test_every_bed_ran_and_kept_its_mass(suite: dict) -> None:
    for bed, rec in suite["beds"].items():
        assert "error" not in rec, f"{bed}: {rec.get('error')}"
        # the mass-balance target (tests/validation/test_sph_flume_accuracy.py)
        assert abs(rec["summary"]["mass_balance_error"]) < 0.005, bed


@pytest.mark.parametrize("bed", [pytest.param(b, marks=NOT_LOWER[b]) if b in NOT_LOWER
                                 else b for b in cs.CORRUGATED_BEDS])
def test_corrugated_tailwater_lower_than_smooth(suite: dict, bed: str) -> None:
    row = next(r for r in suite["claims"] if r["bed"] == bed and r["claim"] == "tailwater")
    assert row["change"] is not None
    assert row["change"] + row["change_std"] < 0.0, (
        f"{bed}: tailwater {row['value']:.4f} +- {row['value_std']:.4f} m vs smooth "
        f"{row['smooth']:.4f} +- {row['smooth_std']:.4f} m: {row['change']:+.1f} +- "
        f"{row['change_std']:.1f} %")
