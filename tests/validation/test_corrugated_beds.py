"""The four beds at 5 particles per y1 under one closure, against the corrugated-bed findings
(slow: the corrugated suite's quick settings, four SPH flume runs of 6 s, about 12 minutes of
CPU; on 2 threads, whose realisation the figures below are: the flow is chaotic, and another
thread count sums in another order and gives another realisation).

The laboratory studies of data/corrugated_bed_findings.csv (Ead & Rajaratnam 2002; Izadjoo &
Shafai-Bejestan 2007; the Mashhad sinusoidal-bed study) find, at the same inflow, the
tailwater that holds a jump on a corrugated bed about 20 % lower than on a smooth bed, the
jump 35-50 % shorter, more energy dissipated and an integrated bed shear about 10 times the
smooth bed's. The checks, each bed against the suite's own smooth bed under the same closure
(``validation.defaults.CORRUGATED_VISCOSITY``, the mixing length):

- y2 (the depth one y2 before the outlet, on the corrugated beds' short reach: docs/flume.md,
  "The corrugated beds' domain") 10-30 % below the smooth bed's: "about 20 %" of the studies
  with the +-10 points their rounding and their spread over beds and Froude numbers allow;
- the jump (to the end of the mean surface's rise) at least 25 % shorter: half the smallest
  published shortening (35 %) would still be a shortening that the length's scatter (the
  smooth bed's rise length moves by 0.1-0.3 m between closures, 10-25 %) cannot fake;
- E_L/E1 above the smooth bed's;
- the bed force as a shear coefficient eps > 1, and within 15 % of the momentum defect of
  the same window (eps from M1 - M2): the momentum balance closes. 15 %: the two measures
  differ by the bed particles' share of the water's pressure gradient (about 0.5 on the
  smooth bed at this resolution, docs/flume.md "Measuring"), 6 % of an eps of 8, plus the
  window's scatter of M1 - M2 (std 0.3-0.4 in eps units). On the short reach it closes for
  the trapezoidal bed only: a strict xfail carries the others' figures (the triangular
  bed's lies near the bound: within 15 % in a one-thread realisation).

Measured (docs/findings/2026-12-22-corrugated-domain-and-ladder.md, one realisation each,
short reach, 2 threads): y2 -17.5 / -18.7 / -16.6 % (triangular / trapezoidal / sinusoidal),
rise length -60 / -64 / -65 %, E_L/E1 +0.093 / +0.087 / +0.083, eps 5.89 / 7.18 / 5.45
against 7.22 / 7.68 / 6.88 from the momentum fluxes (23 / 7 / 26 % apart).

These are 1.8 particles across the corrugation depth, a coarse resolution: at 4 across it
the same beds give y2 -12.9 / -10.0 / -13.1 % and the triangular bed about -6 % at 8
(docs/flume.md, "With resolution the corrugated effect shrinks";
docs/findings/2026-12-22-corrugated-four-per-tc.md). The checks here pass on a resolution's
numerical drag, not on a converged answer; at 4 and 8 particles across t_c the runs take
40-120 minutes each, beyond this tier.
"""

from __future__ import annotations

import math

import pytest

from validation.suites import corrugated as cs

pytestmark = pytest.mark.slow

TAILWATER_BAND = (-30.0, -10.0)  # % change from the smooth bed (module docstring)
SHORTER_BY = -25.0  # % change of the jump length, at least
EPS_AGREEMENT = 0.15  # relative difference of eps and eps_momentum, at most


@pytest.fixture(scope="module")
def suite() -> dict:
    s = cs.SETTINGS["quick"]
    return cs.corrugated_suite(**s, threads=2)  # the realisation quoted above


def _claim(suite: dict, bed: str, claim: str) -> dict:
    return next(r for r in suite["claims"] if r["bed"] == bed and r["claim"] == claim)


def test_every_bed_ran_and_kept_its_mass(suite: dict) -> None:
    for bed, rec in suite["beds"].items():
        assert "error" not in rec, f"{bed}: {rec.get('error')}"
        # the mass-balance target of tests/validation/test_sph_flume_accuracy.py
        assert abs(rec["summary"]["mass_balance_error"]) < 0.005, bed


@pytest.mark.parametrize("bed", cs.CORRUGATED_BEDS)
def test_corrugated_tailwater_lower_than_smooth(suite: dict, bed: str) -> None:
    row = _claim(suite, bed, "tailwater")
    assert row["change"] is not None
    lo, hi = TAILWATER_BAND
    assert lo <= row["change"] <= hi, (
        f"{bed}: tailwater {row['value']:.4f} +- {row['value_std']:.4f} m vs smooth "
        f"{row['smooth']:.4f} +- {row['smooth_std']:.4f} m: {row['change']:+.1f} +- "
        f"{row['change_std']:.1f} %")


@pytest.mark.parametrize("bed", cs.CORRUGATED_BEDS)
def test_corrugated_jump_shorter_than_smooth(suite: dict, bed: str) -> None:
    row = _claim(suite, bed, "jump_length")
    assert row["change"] is not None, f"{bed}: no jump length ({row['reason']})"
    assert row["change"] <= SHORTER_BY, f"{bed}: {row['change']:+.1f} %"


@pytest.mark.parametrize("bed", cs.CORRUGATED_BEDS)
def test_corrugated_bed_dissipates_more(suite: dict, bed: str) -> None:
    row = _claim(suite, bed, "EL_over_E1")
    assert row["value"] > row["smooth"], f"{bed}: {row['value']:.3f} vs {row['smooth']:.3f}"


def _open_balance(bed: str, figure: str) -> object:
    return pytest.param(bed, marks=pytest.mark.xfail(strict=True, reason=(
        f"{bed}: {figure} on the short reach at 5 per y1 (31 % at 11 per y1, triangular): "
        "the two measures drift apart, docs/findings/"
        "2026-12-22-corrugated-domain-and-ladder.md")))


@pytest.mark.parametrize("bed", cs.CORRUGATED_BEDS)
def test_bed_shear_coefficient_above_one(suite: dict, bed: str) -> None:
    eps = float(suite["beds"][bed]["summary"]["eps"])
    assert math.isfinite(eps) and eps > 1.0, f"{bed}: eps = {eps:.2f}"


@pytest.mark.parametrize("bed", [
    _open_balance("triangular", "eps 5.89 from the bed force, 7.22 from M1 - M2 (23 %)"),
    "trapezoidal",
    _open_balance("sinusoidal", "eps 5.45 from the bed force, 6.88 from M1 - M2 (26 %)"),
])
def test_bed_shear_closes_the_momentum_balance(suite: dict, bed: str) -> None:
    s = suite["beds"][bed]["summary"]
    eps, eps_m = float(s["eps"]), float(s["eps_momentum"])
    assert abs(eps - eps_m) <= EPS_AGREEMENT * eps, (
        f"{bed}: eps {eps:.2f} from the bed force, {eps_m:.2f} from M1 - M2")
