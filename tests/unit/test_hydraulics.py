"""Unit tests for reference.hydraulics (analytic rectangular-channel hydraulics).

Tolerances are stated next to each check. ``EPS`` is double-precision machine epsilon; "round-off"
bounds are a small multiple of it times the size of the quantities involved, far below what any
wrong coefficient or sign in a formula would produce (those show up at >= 1e-3 relative).
"""

from __future__ import annotations

import csv
import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from reference import hydraulics as hy
from reference.errors import InputError

EPS = float(np.finfo(np.float64).eps)
G = hy.GRAVITY
DATA = Path(__file__).resolve().parents[2] / "data" / "jump_classification.csv"

# Ranges of the identity tests, as asked: weak to very strong jumps, lab to prototype depths.
froudes = st.floats(min_value=1.01, max_value=20.0, allow_nan=False, allow_infinity=False)
depths = st.floats(min_value=0.01, max_value=5.0, allow_nan=False, allow_infinity=False)
prop = settings(deadline=None, max_examples=200)


def _jump(y1: float, F1: float) -> tuple[float, float, float]:
    """(q, y2, v1) of the Belanger jump with inflow depth y1 and Froude number F1."""
    v1 = hy.velocity_from_froude(F1, y1)
    return y1 * v1, hy.conjugate_depth_downstream(y1, F1), v1


def _read_table() -> list[dict[str, float | str | None]]:
    """Rows of data/jump_classification.csv ('#' lines are comments; empty cell -> None)."""
    with DATA.open(newline="") as fh:
        lines = [ln for ln in fh if ln.strip() and not ln.lstrip().startswith("#")]
    rows = []
    for rec in csv.DictReader(lines):
        row: dict[str, float | str | None] = {}
        for key, val in rec.items():
            if key in ("jump_type", "source"):
                row[key] = val
            else:
                row[key] = float(val) if val.strip() else None
        rows.append(row)
    return rows


TABLE = _read_table()
JUMP_ROWS = [r for r in TABLE if r["jump_type"] != "no jump"]


def _cls(row: dict[str, float | str | None]) -> str:
    """Short class name: first word of e.g. 'steady (stable; well balanced)'."""
    return str(row["jump_type"]).split()[0]


def _ratio(F1: float) -> float:
    """Belanger y2/y1; at the table's F1 = 1 bound use the continuous limit (ratio -> 1)."""
    return hy.conjugate_depth_downstream(1.0, max(F1, 1.0 + 1e-12))


def _loss_pct(F1: float) -> float:
    """100 E_L/E1; the limit at F1 = 1 is 0 (no jump, no loss)."""
    return 0.0 if F1 <= 1.0 else 100.0 * hy.relative_loss(F1)


# --------------------------------------------------------------------------------------------
# known values
# --------------------------------------------------------------------------------------------


def test_known_belanger_jump_y1_0p1_F1_4() -> None:
    jump = hy.belanger(0.1, hy.velocity_from_froude(4.0, 0.1))
    # y2 = 0.05 (sqrt(129) - 1) = 0.517891 (quoted to 6 significant digits -> rel 1e-6)
    assert jump.y2 == pytest.approx(0.517891, rel=1e-6)
    # E1 = y1 (1 + F1^2/2) = 0.9 exactly in real arithmetic; a few flops of round-off
    assert jump.E1 == pytest.approx(0.9, rel=8 * EPS)
    # dE/E1 = 0.3914 quoted to 4 decimals -> half a unit in the last place
    assert jump.EL_over_E1 == pytest.approx(0.3914, abs=5e-5)
    assert hy.relative_loss(4.0) == pytest.approx(0.3914, abs=5e-5)
    assert jump.F1 == pytest.approx(4.0, rel=4 * EPS)  # v -> F round trip, a few flops
    assert jump.F2 < 1.0 < jump.F1


def test_known_basic_quantities() -> None:
    # Hand-computed values; each formula is a handful of flops, so rel 1e-14 is pure round-off.
    assert hy.froude_number(2.0, 0.5, g=8.0) == pytest.approx(1.0, rel=1e-14)
    assert hy.froude_number(-2.0, 0.5, g=8.0) == pytest.approx(1.0, rel=1e-14)  # |v|
    assert hy.velocity_from_froude(2.0, 0.4, g=10.0) == pytest.approx(4.0, rel=1e-14)
    assert hy.critical_depth(np.sqrt(8.0 * 10.0), g=10.0) == pytest.approx(2.0, rel=1e-14)
    assert hy.specific_energy(0.5, 1.0, g=2.0) == pytest.approx(0.5 + 1.0, rel=1e-14)
    assert hy.momentum_function(0.5, 1.0, g=2.0) == pytest.approx(1.0 + 0.125, rel=1e-14)
    assert hy.head_loss(1.0, 3.0) == pytest.approx(8.0 / 12.0, rel=1e-14)


def test_critical_depth_minimises_specific_energy() -> None:
    # E(y) has its minimum 1.5 y_c at y_c; F = 1 there (both exact; round-off only).
    q = 0.7
    yc = hy.critical_depth(q)
    assert hy.specific_energy(yc, q) == pytest.approx(1.5 * yc, rel=1e-14)
    assert hy.froude_number(q / yc, yc) == pytest.approx(1.0, rel=1e-14)
    ys = yc * np.array([0.9, 0.99, 1.01, 1.1])
    assert np.all(hy.specific_energy(ys, q) > hy.specific_energy(yc, q))


# --------------------------------------------------------------------------------------------
# identities (hypothesis)
# --------------------------------------------------------------------------------------------


@prop
@given(F1=froudes, y1=depths)
def test_momentum_function_conserved_across_jump(F1: float, y1: float) -> None:
    q, y2, _ = _jump(y1, F1)
    # Both sides are O(10) flops of same-sign terms: error ~ 10 EPS; 1e-12 leaves a wide margin
    # yet a wrong Belanger coefficient would break it at >= 1e-3.
    assert hy.momentum_function(y2, q) == pytest.approx(hy.momentum_function(y1, q), rel=1e-12)


@prop
@given(F1=froudes, y1=depths)
def test_subcritical_depth_of_the_inflow_momentum_is_belanger(F1: float, y1: float) -> None:
    """The inverse of the momentum function on its subcritical branch, fed the inflow's
    momentum, gives Belanger's conjugate depth (an independent formula); Newton stops at
    1e-14 relative steps, so 1e-10 is round-off with margin (a wrong branch is off by O(1))."""
    q, y2, _ = _jump(y1, F1)
    assert hy.subcritical_depth(hy.momentum_function(y1, q), q) == pytest.approx(y2, rel=1e-10)


def test_subcritical_depth_inverts_the_momentum_function_and_rejects_too_little() -> None:
    q = 0.4
    yc = float(hy.critical_depth(q))
    y = np.array([1.001, 1.5, 3.0, 20.0]) * yc
    got = hy.subcritical_depth(hy.momentum_function(y, q), q)
    np.testing.assert_allclose(got, y, rtol=1e-10)
    # the minimum 1.5 y_c^2 (critical flow) gives y_c; the double root converges only
    # linearly, so to ~sqrt(eps)
    assert hy.subcritical_depth(1.5 * yc * yc, q) == pytest.approx(yc, rel=1e-6)
    assert hy.subcritical_depth(2.0, 0.0) == pytest.approx(2.0)  # still water: m = y^2/2
    with pytest.raises(InputError, match="below the critical minimum"):
        hy.subcritical_depth(1.4 * yc * yc, q)
    with pytest.raises(InputError, match="momentum function"):
        hy.subcritical_depth(float("nan"), q)


@prop
@given(F1=froudes, y1=depths)
def test_energy_difference_equals_head_loss(F1: float, y1: float) -> None:
    q, y2, _ = _jump(y1, F1)
    e1, e2 = hy.specific_energy(y1, q), hy.specific_energy(y2, q)
    # E1 - E2 cancels (E_L/E1 ~ 4e-7 at F1 = 1.01), so its error is absolute, ~ EPS * E1:
    # compare with an absolute tolerance of 64 EPS E1.
    assert e1 - e2 == pytest.approx(hy.head_loss(y1, y2), abs=64 * EPS * e1)


@prop
@given(F1=froudes, y1=depths)
def test_upstream_inverts_downstream(F1: float, y1: float) -> None:
    q, y2, _ = _jump(y1, F1)
    F2 = hy.froude_number(q / y2, y2)
    assert F2 < 1.0
    # y1 -> y2 -> F2 -> y1 is ~20 well-conditioned flops: rel 1e-12 is round-off with margin.
    assert hy.conjugate_depth_upstream(y2, F2) == pytest.approx(y1, rel=1e-12)


@prop
@given(F1=froudes, y1=depths)
def test_relative_loss_matches_depth_based_loss(F1: float, y1: float) -> None:
    q, y2, _ = _jump(y1, F1)
    from_depths = hy.head_loss(y1, y2) / hy.specific_energy(y1, q)
    # head_loss cubes y2 - y1, amplifying y2's round-off by 3 y2/(y2 - y1) <= ~230 at F1 = 1.01
    # -> ~5e-14 relative; rel 1e-11 covers it, a formula slip would be >= 1e-3.
    assert hy.relative_loss(F1) == pytest.approx(from_depths, rel=1e-11)


@prop
@given(F1=froudes)
def test_efficiency_plus_relative_loss_is_one(F1: float) -> None:
    # 1 - x + x: one rounding of the subtraction and one of the sum -> 2 EPS.
    assert hy.efficiency(F1) + hy.relative_loss(F1) == pytest.approx(1.0, abs=2 * EPS)


@prop
@given(F1=froudes, y1=depths)
def test_stationary_jump_is_bore_of_zero_speed(F1: float, y1: float) -> None:
    _, y2, v1 = _jump(y1, F1)
    # s = u_ahead + sqrt(...) cancels two numbers of size v1: absolute error ~ a few EPS v1.
    tol = 64 * EPS * v1
    # the jump's inflow, mirrored into a +x bore ...
    assert hy.bore_speed(y1, -v1, y2) == pytest.approx(0.0, abs=tol)
    # ... and directly as a bore facing upstream
    assert hy.bore_speed(y1, v1, y2, direction=-1) == pytest.approx(0.0, abs=tol)


@prop
@given(
    h_ahead=depths,
    ratio=st.floats(min_value=1.01, max_value=10.0),
    u_ahead=st.floats(min_value=-5.0, max_value=5.0),
    direction=st.sampled_from([1, -1]),
)
def test_bore_speed_satisfies_rankine_hugoniot(
    h_ahead: float, ratio: float, u_ahead: float, direction: int
) -> None:
    # Independent check of bore_speed: with u_behind fixed by the mass jump condition,
    # the momentum jump condition s [h u] = [h u^2 + g h^2/2] must hold.
    h_behind = ratio * h_ahead
    s = hy.bore_speed(h_ahead, u_ahead, h_behind, direction=direction)
    u_behind = (s * (h_behind - h_ahead) + h_ahead * u_ahead) / h_behind
    lhs = s * (h_behind * u_behind - h_ahead * u_ahead)
    rhs = (h_behind * u_behind**2 + 0.5 * G * h_behind**2) - (
        h_ahead * u_ahead**2 + 0.5 * G * h_ahead**2
    )
    # residual of differences of O(g h_behind^2 + h u^2) terms: round-off relative to that scale
    scale = G * h_behind**2 + h_behind * (u_behind**2 + u_ahead**2) + abs(s) * h_behind * 10
    assert lhs == pytest.approx(rhs, abs=1e-12 * scale)
    # a bore outruns long waves ahead of it (Lax entropy condition): |s - u_a| > sqrt(g h_a)
    assert abs(s - u_ahead) > math.sqrt(G * h_ahead)


def test_bore_into_still_water_known_value() -> None:
    # h_a = 1, h_b = 2, g = 9.81, still water: s = sqrt(9.81 * 2 * 3 / 2) = sqrt(29.43);
    # a couple of flops -> rel 1e-14.
    assert hy.bore_speed(1.0, 0.0, 2.0) == pytest.approx(math.sqrt(29.43), rel=1e-14)
    assert hy.bore_speed(1.0, 0.0, 2.0, direction=-1) == pytest.approx(-math.sqrt(29.43), rel=1e-14)


# --------------------------------------------------------------------------------------------
# published table: data/jump_classification.csv
# --------------------------------------------------------------------------------------------


def test_table_classes_match_module_bounds() -> None:
    # The module hard-codes the class bounds; they must be the table's.
    table = [(r["F1_min"], r["F1_max"], _cls(r)) for r in JUMP_ROWS]
    module = [(lo, None if math.isinf(hi) else hi, name) for lo, hi, name in hy.JUMP_CLASSES]
    assert table == module


def _depth_ratio_cases() -> list[tuple[str, float, float]]:
    cases = []
    for r in JUMP_ROWS:
        for fk, yk in (("F1_min", "y2_over_y1_min"), ("F1_max", "y2_over_y1_max")):
            if r[fk] is not None and r[yk] is not None:
                cases.append((_cls(r), float(r[fk]), float(r[yk])))
    return cases


# Belanger at the table's bounds: F1 = 1 -> 1.000, 1.7 -> 1.956, 2.5 -> 3.071, 4.5 -> 5.884,
# 9.0 -> 12.238. The table rounds to one decimal, so agreement within 0.05 (half a unit in the
# last place) is all it can show. Its "12.0" at F1 = 9 is 0.24 off: that entry is rounded to
# two significant figures (12.238 -> 12), not to one decimal, and is checked at that precision.
DEPTH_RATIO_CASES = _depth_ratio_cases()
ONE_DECIMAL = [c for c in DEPTH_RATIO_CASES if c[1] != 9.0]
TWO_SIG_FIG = [c for c in DEPTH_RATIO_CASES if c[1] == 9.0]


def test_table_depth_ratio_cases_present() -> None:
    # guard against the parametrisations below silently becoming empty
    assert len(ONE_DECIMAL) == 7 and len(TWO_SIG_FIG) == 2


@pytest.mark.parametrize(("cls", "F1", "tabulated"), ONE_DECIMAL)
def test_table_depth_ratio_one_decimal(cls: str, F1: float, tabulated: float) -> None:
    assert _ratio(F1) == pytest.approx(tabulated, abs=0.05 + 1e-9), cls


@pytest.mark.parametrize(("cls", "F1", "tabulated"), TWO_SIG_FIG)
def test_table_depth_ratio_two_significant_figures(cls: str, F1: float, tabulated: float) -> None:
    # 12.238 rounds to 12 at two significant figures: half a unit there is 0.5.
    assert _ratio(F1) == pytest.approx(tabulated, abs=0.5), cls
    # ... and it really is outside one-decimal rounding (documents the table's coarser entry)
    assert abs(_ratio(F1) - tabulated) > 0.05


def _loss_cases() -> list[tuple[str, float, float]]:
    cases = []
    for r in JUMP_ROWS:
        for fk, ek in (
            ("F1_min", "energy_dissipated_min_pct"),
            ("F1_max", "energy_dissipated_max_pct"),
        ):
            if r[fk] is not None and r[ek] is not None:
                cases.append((_cls(r), float(r[fk]), float(r[ek])))
    return cases


# Belanger 100 E_L/E1 at the bounds: F1 = 1 -> 0, 1.7 -> 4.6, 2.5 -> 17.5, 4.5 -> 44.5,
# 9 -> 69.9. The table's percentages are multiples of 5, i.e. rounded to the nearest 5 %,
# so +-2.5 points is the precision it carries. At F1 = 2.5 it says 15 % where Belanger gives
# 17.52 % (2.52 points: just beyond that rounding). That bound is a rough band edge shared by
# the weak and oscillating rows; it is checked within one table step (5 points) instead.
LOSS_CASES = _loss_cases()
LOSS_ROUNDED = [c for c in LOSS_CASES if c[1] != 2.5]
LOSS_ROUGH = [c for c in LOSS_CASES if c[1] == 2.5]


def test_table_loss_cases_present() -> None:
    assert len(LOSS_ROUNDED) == 7 and len(LOSS_ROUGH) == 2


@pytest.mark.parametrize(("cls", "F1", "pct"), LOSS_ROUNDED)
def test_table_energy_loss_within_rounding(cls: str, F1: float, pct: float) -> None:
    assert _loss_pct(F1) == pytest.approx(pct, abs=2.5), cls


@pytest.mark.parametrize(("cls", "F1", "pct"), LOSS_ROUGH)
def test_table_energy_loss_rough_band_edge(cls: str, F1: float, pct: float) -> None:
    assert _loss_pct(F1) == pytest.approx(pct, abs=5.0), cls
    assert abs(_loss_pct(F1) - pct) > 2.5  # the documented disagreement


def test_relative_loss_monotonic_and_within_union_band() -> None:
    # E_L/E1 increases with F1 and stays in the table's overall band [0, 85] % over the
    # F1 range its classes describe (the "strong" row's 85 % is reached near F1 = 17.9).
    F1 = np.linspace(1.0 + 1e-6, 17.0, 4001)
    pct = 100.0 * hy.relative_loss(F1)
    assert np.all(np.diff(pct) > 0.0)
    lo = min(float(r["energy_dissipated_min_pct"]) for r in JUMP_ROWS)
    hi = max(float(r["energy_dissipated_max_pct"]) for r in JUMP_ROWS)
    assert (lo, hi) == (0.0, 85.0)
    assert np.all((pct >= lo) & (pct <= hi))
    # strong jumps (F1 >= 9) dissipate at least the table's 70 % within its 5 % rounding
    assert 100.0 * hy.relative_loss(9.0) >= 70.0 - 2.5


@pytest.mark.parametrize("row", JUMP_ROWS, ids=_cls)
def test_classify_jump_mid_range(row: dict[str, float | str | None]) -> None:
    lo = float(row["F1_min"])
    hi = row["F1_max"]
    mid = 2.0 * lo if hi is None else 0.5 * (lo + float(hi))
    assert hy.classify_jump(mid) == _cls(row)


def test_classify_jump_bounds_inclusive_below() -> None:
    assert hy.classify_jump(1.0 + 1e-9) == "undular"
    assert hy.classify_jump(1.7) == "weak"
    assert hy.classify_jump(4.5) == "steady"
    assert hy.classify_jump(9.0) == "strong"
    assert hy.classify_jump(1e6) == "strong"


# --------------------------------------------------------------------------------------------
# empirical lengths
# --------------------------------------------------------------------------------------------


def test_jump_length_known_values() -> None:
    # Formulas evaluated by hand; a few flops -> rel 1e-13.
    assert hy.jump_length(0.1, 5.0) == pytest.approx(0.1 * 9.75 * 4.0**1.01, rel=1e-13)
    y2 = 0.05 * (math.sqrt(1.0 + 8.0 * 25.0) - 1.0)
    assert hy.jump_length(0.1, 5.0, method="usbr") == pytest.approx(6.1 * y2, rel=1e-13)
    # the two published estimates agree to ~5 % in the steady range (both fit USBR-type data)
    assert hy.jump_length(1.0, 8.0) == pytest.approx(hy.jump_length(1.0, 8.0, "usbr"), rel=0.1)


def test_roller_length_known_values() -> None:
    hager = 0.1 * (-12.0 + 160.0 * math.tanh(0.25))
    assert hy.roller_length(0.1, 5.0) == pytest.approx(hager, rel=1e-13)
    assert hy.roller_length(0.1, 5.0, method="wang_chanson") == pytest.approx(2.4, rel=1e-13)
    # roller shorter than the jump (a physical ordering, not a round-off check)
    assert hy.roller_length(0.1, 5.0) < hy.jump_length(0.1, 5.0)


@pytest.mark.parametrize(
    ("func", "method", "inside", "outside", "range_text"),
    [
        (hy.jump_length, "silvester", 5.0, 25.0, "2 <= F1 <= 19"),
        (hy.jump_length, "usbr", 6.0, 3.0, "4.5 <= F1 <= 13"),
        (hy.roller_length, "hager", 5.0, 18.0, "2 <= F1 <= 16"),
        (hy.roller_length, "wang_chanson", 5.0, 12.0, "3.8 <= F1 <= 10"),
    ],
)
def test_length_range_warnings(func, method, inside, outside, range_text) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inside the range: no warning at all
        func(0.1, inside, method=method)
    with pytest.warns(UserWarning, match=range_text.replace(".", r"\.")):
        func(0.1, outside, method=method)
    with pytest.warns(UserWarning, match="outside"):
        func(0.1, np.array([inside, outside]), method=method)


@pytest.mark.parametrize("func", [hy.jump_length, hy.roller_length])
def test_length_unknown_method_lists_valid(func) -> None:
    with pytest.raises(InputError, match="valid methods") as info:
        func(0.1, 5.0, method="nope")
    valid = hy.JUMP_LENGTH_METHODS if func is hy.jump_length else hy.ROLLER_LENGTH_METHODS
    assert all(name in str(info.value) for name in valid)


def test_hager_roller_not_positive_raises() -> None:
    with pytest.raises(InputError, match="F1"), pytest.warns(UserWarning):
        hy.roller_length(0.1, 1.2)


# --------------------------------------------------------------------------------------------
# errors
# --------------------------------------------------------------------------------------------

NAN = float("nan")
INF = float("inf")

ERROR_CASES = [
    ("froude v nan", lambda: hy.froude_number(NAN, 1.0), "v"),
    ("froude y negative", lambda: hy.froude_number(1.0, -0.1), "y"),
    ("froude y zero", lambda: hy.froude_number(1.0, 0.0), "y"),
    ("froude y inf", lambda: hy.froude_number(1.0, INF), "y"),
    ("froude g zero", lambda: hy.froude_number(1.0, 1.0, g=0.0), "g"),
    ("froude g negative", lambda: hy.froude_number(1.0, 1.0, g=-9.81), "g"),
    ("vel F negative", lambda: hy.velocity_from_froude(-1.0, 1.0), "F"),
    ("vel F nan", lambda: hy.velocity_from_froude(NAN, 1.0), "F"),
    ("critical q zero", lambda: hy.critical_depth(0.0), "q"),
    ("critical q nan", lambda: hy.critical_depth(NAN), "q"),
    ("energy y nan", lambda: hy.specific_energy(NAN, 1.0), "y"),
    ("energy q inf", lambda: hy.specific_energy(1.0, INF), "q"),
    ("momentum y negative", lambda: hy.momentum_function(-1.0, 1.0), "y"),
    ("down F1 subcritical", lambda: hy.conjugate_depth_downstream(0.1, 0.8), "F1"),
    ("down F1 critical", lambda: hy.conjugate_depth_downstream(0.1, 1.0), "F1"),
    ("down F1 nan", lambda: hy.conjugate_depth_downstream(0.1, NAN), "F1"),
    ("down y1 negative", lambda: hy.conjugate_depth_downstream(-0.1, 4.0), "y1"),
    ("up F2 supercritical", lambda: hy.conjugate_depth_upstream(1.0, 1.2), "F2"),
    ("up F2 critical", lambda: hy.conjugate_depth_upstream(1.0, 1.0), "F2"),
    ("up F2 zero", lambda: hy.conjugate_depth_upstream(1.0, 0.0), "F2"),
    ("up y2 zero", lambda: hy.conjugate_depth_upstream(0.0, 0.5), "y2"),
    ("loss y2 <= y1", lambda: hy.head_loss(1.0, 0.5), "y2"),
    ("loss y2 == y1", lambda: hy.head_loss(1.0, 1.0), "y2"),
    ("loss y1 nan", lambda: hy.head_loss(NAN, 1.0), "y1"),
    ("relative_loss F1", lambda: hy.relative_loss(0.9), "F1"),
    ("efficiency F1", lambda: hy.efficiency(1.0), "F1"),
    ("bore h_behind <= h_ahead", lambda: hy.bore_speed(1.0, 0.0, 0.5), "h_behind"),
    ("bore u nan", lambda: hy.bore_speed(1.0, NAN, 2.0), "u_ahead"),
    ("bore h_ahead zero", lambda: hy.bore_speed(0.0, 0.0, 2.0), "h_ahead"),
    ("bore g", lambda: hy.bore_speed(1.0, 0.0, 2.0, g=-1.0), "g"),
    ("bore direction", lambda: hy.bore_speed(1.0, 0.0, 2.0, direction=0), "direction"),
    ("jump_length F1", lambda: hy.jump_length(0.1, 0.5), "F1"),
    ("jump_length y1", lambda: hy.jump_length(-0.1, 5.0), "y1"),
    ("roller_length F1", lambda: hy.roller_length(0.1, 1.0), "F1"),
    ("classify F1 subcritical", lambda: hy.classify_jump(0.8), "F1"),
    ("classify F1 nan", lambda: hy.classify_jump(NAN), "F1"),
    ("classify array", lambda: hy.classify_jump(np.array([2.0, 3.0])), "F1"),
    ("belanger subcritical", lambda: hy.belanger(1.0, 1.0), "F1"),
    ("belanger v1 nan", lambda: hy.belanger(0.1, NAN), "v1"),
    ("belanger y1 negative", lambda: hy.belanger(-0.1, 5.0), "y1"),
    ("belanger g", lambda: hy.belanger(0.1, 5.0, g=0.0), "g"),
    ("belanger array", lambda: hy.belanger(np.array([0.1, 0.2]), 5.0), "y1"),
    ("not a number", lambda: hy.froude_number("fast", 1.0), "v"),
    ("overflow", lambda: hy.froude_number(1e300, 1e-300), "froude_number"),
]


@pytest.mark.parametrize(("label", "call", "name"), ERROR_CASES, ids=[c[0] for c in ERROR_CASES])
def test_bad_input_raises_named_error(label, call, name) -> None:
    with pytest.raises(InputError) as info:
        call()
    msg = str(info.value)
    assert name in msg, msg
    assert "\n" not in msg  # one-line message for the CLI
    assert isinstance(info.value, ValueError)


def test_messages_match_documented_wording() -> None:
    with pytest.raises(InputError) as info:
        hy.conjugate_depth_downstream(-0.1, 4.0)
    assert str(info.value) == "y1 must be a positive finite depth in m, got -0.1"
    with pytest.raises(InputError) as info:
        hy.conjugate_depth_downstream(0.1, 0.8)
    assert str(info.value) == (
        "no jump: inflow is subcritical (F1 = 0.8 <= 1); increase v1 or decrease y1"
    )
    with pytest.raises(InputError, match="inflow would have to be supercritical"):
        hy.conjugate_depth_upstream(1.0, 1.5)


ARRAY_ERROR_CASES = [
    ("y1 array", lambda: hy.conjugate_depth_downstream(np.array([0.1, -0.2, 0.3]), 4.0), "y1"),
    ("F1 array", lambda: hy.conjugate_depth_downstream(0.1, np.array([2.0, 3.0, 0.9])), "F1"),
    ("F1 nan", lambda: hy.relative_loss(np.array([[2.0, 3.0], [NAN, 4.0]])), "F1"),
    ("v nan", lambda: hy.froude_number(np.array([1.0, NAN]), 1.0), "v"),
    ("F2 array", lambda: hy.conjugate_depth_upstream(1.0, np.array([0.3, 1.1])), "F2"),
    ("y2 array", lambda: hy.head_loss(np.array([1.0, 1.0]), np.array([2.0, 0.5])), "y2"),
    ("bore array", lambda: hy.bore_speed(1.0, 0.0, np.array([2.0, 1.0])), "h_behind"),
    ("g array", lambda: hy.specific_energy(1.0, 1.0, g=np.array([9.81, 0.0])), "g"),
]


@pytest.mark.parametrize(
    ("label", "call", "name"), ARRAY_ERROR_CASES, ids=[c[0] for c in ARRAY_ERROR_CASES]
)
def test_one_bad_element_in_array_raises(label, call, name) -> None:
    with pytest.raises(InputError, match="index") as info:
        call()
    assert name in str(info.value)


# --------------------------------------------------------------------------------------------
# vectorisation and return types
# --------------------------------------------------------------------------------------------

F_GRID = np.array([[1.5, 2.0, 3.0], [4.0, 8.0, 12.0]])  # Froude-like / discharge-like values
Y_GRID = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])  # depths, all below F_GRID

# (name, f(x, y)) with x from F_GRID and y from Y_GRID; f is called with both arrays or both
# scalars.
VECTOR_CASES = [
    ("froude_number", lambda x, y: hy.froude_number(x, y)),
    ("velocity_from_froude", lambda x, y: hy.velocity_from_froude(x, y)),
    ("critical_depth", lambda x, y: hy.critical_depth(x)),
    ("specific_energy", lambda x, y: hy.specific_energy(y, x)),
    ("momentum_function", lambda x, y: hy.momentum_function(y, x)),
    ("conjugate_depth_downstream", lambda x, y: hy.conjugate_depth_downstream(y, x)),
    ("conjugate_depth_upstream", lambda x, y: hy.conjugate_depth_upstream(y, x / 20.0)),
    ("head_loss", lambda x, y: hy.head_loss(y, x)),
    ("relative_loss", lambda x, y: hy.relative_loss(x)),
    ("efficiency", lambda x, y: hy.efficiency(x)),
    ("bore_speed", lambda x, y: hy.bore_speed(y, 0.0, x)),
    ("jump_length", lambda x, y: hy.jump_length(y, x + 1.0)),
    ("jump_length usbr", lambda x, y: hy.jump_length(y, x + 1.0, method="usbr")),
    ("roller_length", lambda x, y: hy.roller_length(y, x + 1.0)),
    ("roller_length wang", lambda x, y: hy.roller_length(y, x + 1.0, method="wang_chanson")),
]


@pytest.mark.filterwarnings("ignore::UserWarning")  # range warnings are not under test here
@pytest.mark.parametrize(("label", "func"), VECTOR_CASES, ids=[c[0] for c in VECTOR_CASES])
def test_array_in_array_out_scalar_in_float_out(label, func) -> None:
    out = func(F_GRID, Y_GRID)
    assert isinstance(out, np.ndarray) and out.shape == F_GRID.shape
    assert out.dtype == np.float64 and np.all(np.isfinite(out))
    pairs = zip(F_GRID.ravel(), Y_GRID.ravel(), strict=True)
    scalars = [func(float(x), float(y)) for x, y in pairs]
    assert all(type(v) is float for v in scalars)
    # element-wise the same as scalar evaluation: same flops in the same order, so bit-identical
    assert np.array_equal(out.ravel(), np.array(scalars))


def test_broadcasting_and_zero_d_arrays() -> None:
    y1 = np.array([0.1, 0.2, 0.4])[:, None]
    F1 = np.array([2.0, 4.0])[None, :]
    assert hy.conjugate_depth_downstream(y1, F1).shape == (3, 2)
    assert type(hy.froude_number(np.float64(1.0), np.array(0.1))) is float
    assert hy.froude_number([1.0, 2.0], 0.1).shape == (2,)  # lists count as arrays


# --------------------------------------------------------------------------------------------
# BelangerJump
# --------------------------------------------------------------------------------------------


def test_belanger_dataclass_consistent_and_frozen() -> None:
    jump = hy.belanger(0.05, 3.5)
    d = jump.to_dict()
    assert list(d) == [f.name for f in dataclasses.fields(hy.BelangerJump)]
    assert all(type(v) is float for v in d.values())
    # internal consistency, each a few flops from the fields -> round-off tolerances
    assert jump.q == pytest.approx(jump.y2 * jump.v2, rel=4 * EPS)
    assert jump.efficiency + jump.EL_over_E1 == pytest.approx(1.0, abs=2 * EPS)
    assert jump.E1 - jump.E2 == pytest.approx(jump.EL, abs=64 * EPS * jump.E1)
    assert jump.EL_over_E1 == pytest.approx(hy.relative_loss(jump.F1), rel=1e-12)
    assert jump.efficiency == pytest.approx(hy.efficiency(jump.F1), rel=1e-12)
    with pytest.raises(dataclasses.FrozenInstanceError):
        jump.y2 = 1.0  # type: ignore[misc]


def test_belanger_negative_velocity_is_mirror_image() -> None:
    # flow in -x: same depths and energies, velocities change sign (exact: only signs differ)
    a, b = hy.belanger(0.1, 4.0), hy.belanger(0.1, -4.0)
    assert (b.y2, b.F1, b.F2, b.E1, b.EL) == (a.y2, a.F1, a.F2, a.E1, a.EL)
    assert (b.v1, b.v2, b.q) == (-a.v1, -a.v2, -a.q)


def test_belanger_respects_g() -> None:
    # same depth and velocity under weaker gravity -> larger F1 -> deeper y2
    earth, moon = hy.belanger(0.1, 4.0), hy.belanger(0.1, 4.0, g=1.62)
    assert moon.F1 == pytest.approx(earth.F1 * math.sqrt(G / 1.62), rel=4 * EPS)
    assert moon.y2 > earth.y2
