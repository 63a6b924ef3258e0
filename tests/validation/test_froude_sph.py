"""Suite 1 as a test: the SPH flume on the smooth bed at F1 = 2, 4, 6, 8, 5 particles per y1
(the quick report's resolution), 3 s averaged over the last 1 s (the quick SPH default
case's window), against Belanger's y2 for the *measured* inflow.

Slow: about 30 minutes on one thread (F1 = 2: 15 s, 4: 110-145 s, 6: 7.5 min, 8: 17 min;
docs/validation.md, "Suite 1").

Two checks per F1:

- the issue's target, y2 within 3 % of Belanger (tests/validation/test_sph_flume_accuracy.py);
  strict xfail where the measured run misses it, naming the figure, so the marker goes the
  day it is met;
- a regression bound of 10 %: the runs at 5 particles per y1 that hold a jump lie within
  7 % (F1 = 2: -6.6 %; F1 = 4, the report's SPH default case: +3.0 % in two earlier runs,
  +0.35 % on 2026-12-13 after changes under sph/),
  and a run on one thread repeats exactly on the same code (the quick report's two runs gave
  the same digits, as did F1 = 2 here), so 10 % leaves only a change of the scheme to trip
  it. F1 = 6 and 8 are not held (the toe creeps to the gate, at F1 = 8 until the stream read
  upstream of it is subcritical): strict xfail here too, with the measured figures.
"""

from __future__ import annotations

import pytest

from validation.suites.froude import run_sph_point

pytestmark = pytest.mark.slow

PPY, T_END, AVERAGE = 5.0, 3.0, 1.0
Y2_TARGET = 0.03  # the issue's
Y2_REGRESSION = 0.10  # measured scatter at 5 per y1 (module docstring)

_runs: dict[float, dict] = {}


def run(f1: float) -> dict:
    if f1 not in _runs:
        # one thread: the measured figures below are one-thread runs, which repeat exactly
        _runs[f1] = run_sph_point(f1, PPY, T_END, AVERAGE, threads=1)
    return _runs[f1]


def y2_error(res: dict) -> float:
    assert "error" not in res, res.get("error")
    s = res["summary"]
    return s["y2"] / s["y2_belanger"] - 1.0


# Since the eddy-viscosity closure (2026-12-21; validation.defaults.FLUME_VISCOSITY) F1 = 2
# meets the target (it missed by -6.6 % with the artificial viscosity alone: XPASSed, marker
# removed) and F1 = 4 misses it by a hair at this resolution and window; the F1 = 6 and 8
# reasons are the artificial viscosity's figures (2026-12-13): with the closure both still
# fail the target and the regression bound, their new figures not recorded
MISSES = {
    4.0: "measured with the eddy closure: y2 -3.01 % against Belanger of the measured inflow "
         "(5 per y1, the last 1 s of 3 s; at 10 per y1 -2.3 % over 2.5-4 s and -2.9 % over "
         "4-8 s, tests/validation/test_sph_flume_accuracy.py)",
    6.0: "measured: the toe crept to the gate (0.17 +- 0.10 m for a 1.0 m target), the "
         "inflow read inside the roller (y1 0.295 m, F1 1.19): y2 0.738 m is +100 % against "
         "Belanger of that inflow (-7.7 % against the nominal 0.800 m)",
    8.0: "measured: the run reached 3 s (50 093 steps, 1 014 s on one thread) but the jump "
         "drowned at the gate: the inflow read between the gate and the toe was subcritical "
         "(F1 = 0.79), so there is no Belanger reference and the point is a failed run",
}
# beyond the regression bound as well: the jump is not held, not a scatter of its y2
BEYOND = {6.0: MISSES[6.0], 8.0: MISSES[8.0]}


@pytest.mark.parametrize("f1", [
    pytest.param(f, marks=pytest.mark.xfail(strict=True, reason=MISSES[f]))
    if f in MISSES else f for f in (2.0, 4.0, 6.0, 8.0)])
def test_y2_meets_the_target(f1):
    assert abs(y2_error(run(f1))) <= Y2_TARGET


@pytest.mark.parametrize("f1", [
    pytest.param(f, marks=pytest.mark.xfail(strict=True, reason=BEYOND[f]))
    if f in BEYOND else f for f in (2.0, 4.0, 6.0, 8.0)])
def test_y2_within_the_measured_scatter(f1):
    res = run(f1)
    assert abs(y2_error(res)) <= Y2_REGRESSION
    assert abs(res["summary"]["mass_balance_error"]) < 0.005
