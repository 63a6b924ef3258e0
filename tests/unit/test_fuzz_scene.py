"""Property-based tests (hypothesis) of the scene format: bad input always gets a clear answer.

Each test starts from a valid scene (the shipped ``data/scenes/*.toml`` as written, scale-free
keys and all, and their canonical ``Case.to_dict()`` forms) and breaks it in one way: a wrong
type, a missing or unknown key, a value outside its range, NaN/inf, a huge integer, or one of
the physical mistakes (a gate above the water, corrugations deeper than the flow, a spacing
too coarse for the corrugation, a subcritical inflow, a tailwater that drowns the gate). Each
must raise :class:`InputError` (anything else is a traceback for the user) whose
message is one line, starts with the source, names the key and the allowed range. Only the
loader's validation runs: no simulation. ``TRIED`` counts the generated inputs; the module
prints the total at the end (docs/scenes.md quotes it).
"""

from __future__ import annotations

import copy
import math
import re
import tomllib
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
from fuzz_report import report_fuzz_count
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reference.errors import InputError
from reference.scene import (
    _KEYS,
    GATE_CONTRACTION_MIN,
    MIN_PARTICLES_PER_WAVELENGTH,
    case_from_dict,
)

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
SRC = "fuzz.toml"
TRIED: Counter[str] = Counter()
TRACEBACKS: Counter[str] = Counter()  # inputs that raised anything but InputError
# a modest budget per property: the module runs in seconds (validation only)
FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _bases() -> dict[str, dict[str, Any]]:
    out = {}
    for path in sorted(SCENES.glob("*.toml")):
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
        out[path.stem] = raw
        out[f"{path.stem}/canonical"] = case_from_dict(raw, base_dir=SCENES).to_dict()
    return out


BASES = _bases()
INFLOW_BASES = sorted(k for k, v in BASES.items() if "inflow" in v)
RAW_CORRUGATED = sorted(k for k, v in BASES.items() if "/" not in k
                        and v.get("bed", {}).get("shape") in ("triangular", "trapezoidal",
                                                               "sinusoidal"))

# numeric keys: path -> (lower bound, bound allowed, upper bound or None, upper allowed); None
# as the lower bound: any finite number
NUMERIC: dict[tuple[str, ...], tuple[float | None, bool, float | None, bool]] = {
    ("channel", "length"): (0.0, False, None, False),
    ("channel", "length_over_y1"): (0.0, False, None, False),
    ("channel", "bed_level"): (None, False, None, False),
    ("inflow", "y1"): (0.0, False, None, False),
    ("inflow", "v1"): (0.0, False, None, False),
    ("inflow", "F1"): (1.0, False, None, False),
    ("inflow", "q"): (0.0, False, None, False),
    ("reservoir", "length"): (0.0, False, None, False),
    ("reservoir", "depth"): (0.0, False, None, False),
    ("reservoir", "basin_depth"): (0.0, True, None, False),
    ("bed", "wavelength"): (0.0, False, None, False),
    ("bed", "s_over_tc"): (0.0, False, None, False),
    ("bed", "amplitude"): (0.0, False, None, False),
    ("bed", "tc_over_y1"): (0.0, False, None, False),
    ("bed", "side_angle_deg"): (0.0, False, 90.0, False),
    ("bed", "start"): (0.0, True, None, False),
    ("bed", "offset"): (None, False, None, False),
    ("gate", "position"): (0.0, True, None, False),
    ("gate", "opening"): (0.0, False, None, False),
    ("control", "depth"): (0.0, False, None, False),
    ("control", "height"): (0.0, False, None, False),
    ("control", "target_toe"): (0.0, False, None, False),
    ("fluid", "rho"): (0.0, False, None, False),
    ("fluid", "nu"): (0.0, False, None, False),
    ("fluid", "g"): (0.0, False, None, False),
    ("numerics", "sph", "dx"): (0.0, False, None, False),
    ("numerics", "sph", "particles_per_y1"): (1.0, True, None, False),
    ("numerics", "sph", "alpha"): (0.0, True, None, False),
    ("numerics", "sph", "cfl"): (0.0, False, 1.0, True),
    ("numerics", "sph", "t_end"): (0.0, False, None, False),
    ("numerics", "sph", "average"): (0.0, False, None, False),
    ("numerics", "sph", "output_every"): (0.0, False, None, False),
    ("numerics", "swe1d", "courant"): (0.0, False, 1.0, True),
    ("numerics", "swe1d", "manning_n"): (0.0, True, None, False),
}
INTEGER = {("numerics", "sph", "threads"): 1, ("numerics", "sph", "mls_every"): 0,
           ("numerics", "swe1d", "cells"): 10}
CHOICE = {("bed", "shape"), ("control", "kind"), ("numerics", "sph", "viscosity"),
          ("numerics", "sph", "boundary")}
# required keys (or one of a group); deleting any present one must be refused
REQUIRED = {("name",), ("channel",), ("channel", "length"), ("channel", "length_over_y1"),
            ("inflow",), ("inflow", "y1"), ("inflow", "v1"), ("inflow", "F1"), ("inflow", "q"),
            ("reservoir",), ("reservoir", "length"), ("reservoir", "depth"),
            ("bed", "shape"), ("bed", "amplitude"), ("bed", "tc_over_y1"),
            ("bed", "wavelength"), ("bed", "s_over_tc"), ("bed", "file"), ("bed", "points"),
            ("gate", "opening"), ("control", "target_toe"), ("control", "height")}
# a reservoir scene needs its gate, its dx and its control depth or weir
REQUIRED_RESERVOIR = {("gate",), ("numerics", "sph", "dx"), ("control",)}

NON_NUMBERS = st.one_of(st.text(max_size=12), st.booleans(), st.none(),
                        st.lists(st.floats(allow_nan=False), max_size=3),
                        st.dictionaries(st.text(max_size=4), st.integers(), max_size=2))
NON_FINITE = st.sampled_from([math.nan, math.inf, -math.inf, 10**400, -(10**400)])


def _get(d: dict[str, Any], path: tuple[str, ...]) -> Any:
    for k in path:
        d = d[k]
    return d


def _has(d: dict[str, Any], path: tuple[str, ...]) -> bool:
    for k in path:
        if not isinstance(d, dict) or k not in d:
            return False
        d = d[k]
    return True


def _set(d: dict[str, Any], path: tuple[str, ...], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(d)
    node = out
    for k in path[:-1]:
        node = node.setdefault(k, {})
    node[path[-1]] = value
    return out


def _delete(d: dict[str, Any], path: tuple[str, ...]) -> dict[str, Any]:
    out = copy.deepcopy(d)
    node = out
    for k in path[:-1]:
        node = node[k]
    del node[path[-1]]
    return out


def _word(key: str, msg: str) -> bool:
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(key)}(?![A-Za-z0-9_])", msg) is not None


# the message states what is allowed: a bound, a list of choices or keys, or the type
RANGE = re.compile(r"[<>]|not one of|allowed|use |must be a (real number|string|table|"
                   r"integer|non-empty)|must be finite|is required|give exactly one|needs|"
                   r"applies only|takes no|goes with")


def rejected(d: Any, kind: str) -> str:
    """The one-line message of the InputError that ``d`` must raise."""
    TRIED[kind] += 1
    try:
        case_from_dict(d, source=SRC, base_dir=SCENES)
    except InputError as exc:
        msg = str(exc)
    except Exception:  # a traceback for the user: counted, and the test fails with it
        TRACEBACKS[kind] += 1
        raise
    else:
        pytest.fail(f"accepted: {d!r}")
    assert "\n" not in msg and "\r" not in msg, msg
    assert msg.startswith(f"{SRC}: "), msg
    assert RANGE.search(msg), f"no allowed range stated: {msg}"
    return msg


@pytest.fixture(scope="module", autouse=True)
def _report_count(request: pytest.FixtureRequest):
    yield
    report_fuzz_count(request, "test_fuzz_scene", "inputs", TRIED, TRACEBACKS)


def test_the_bases_are_valid() -> None:
    # so every rejection below is due to the one change made
    assert len(BASES) == 22  # the eleven shipped scenes, as written and canonical
    for d in BASES.values():
        case_from_dict(d, base_dir=SCENES)


@st.composite
def numeric_mutation(draw: st.DrawFn) -> tuple[dict[str, Any], tuple[str, ...], Any]:
    name = draw(st.sampled_from(sorted(BASES)))
    base = BASES[name]
    path = draw(st.sampled_from(sorted(p for p in NUMERIC if _has(base, p))))
    lo, lo_ok, hi, hi_ok = NUMERIC[path]
    bad = [NON_NUMBERS, NON_FINITE]
    if lo is not None:
        below = st.floats(max_value=lo, exclude_max=lo_ok, allow_nan=False,
                          allow_infinity=False)
        bad += [below, st.integers(max_value=math.ceil(lo) - (1 if lo_ok else 0))]
    if hi is not None:
        bad.append(st.floats(min_value=hi, exclude_min=hi_ok, allow_nan=False,
                             allow_infinity=False))
    return base, path, draw(st.one_of(bad))


@FUZZ
@given(numeric_mutation())
def test_a_numeric_key_outside_its_range_is_refused(case: tuple) -> None:
    base, path, value = case
    msg = rejected(_set(base, path, value), "out-of-range or wrong-type number")
    assert _word(path[-1], msg), msg


@FUZZ
@given(st.sampled_from(sorted(BASES)), st.data())
def test_an_integer_key_must_be_an_integer_in_range(name: str, data: st.DataObject) -> None:
    path = data.draw(st.sampled_from(sorted(INTEGER)))
    value = data.draw(st.one_of(st.integers(max_value=INTEGER[path] - 1), NON_NUMBERS,
                                st.floats(), st.just(10.0)))
    msg = rejected(_set(BASES[name], path, value), "bad integer")
    assert _word(path[-1], msg), msg


@FUZZ
@given(st.sampled_from(sorted(BASES)), st.data())
def test_a_choice_key_outside_its_choices_is_refused(name: str, data: st.DataObject) -> None:
    base = BASES[name]
    path = data.draw(st.sampled_from(sorted(p for p in CHOICE if _has(base, p))))
    value = data.draw(st.one_of(st.text(max_size=10), NON_NUMBERS, st.integers()).filter(
        lambda v: v not in ("smooth", "triangular", "trapezoidal", "sinusoidal", "profile",
                            "depth", "tailgate", "weir", "artificial", "sps", "dynamic",
                            "repulsive")))
    msg = rejected(_set(base, path, value), "bad choice")
    assert _word(path[-1], msg) or "shape" in msg, msg


@FUZZ
@given(st.sampled_from(sorted(BASES)), st.data())
def test_a_missing_required_key_is_refused(name: str, data: st.DataObject) -> None:
    base = BASES[name]
    required = REQUIRED | (REQUIRED_RESERVOIR if "reservoir" in base else set())
    path = data.draw(st.sampled_from(sorted(p for p in required if _has(base, p))))
    msg = rejected(_delete(base, path), "missing key")
    assert _word(path[-1], msg) or path == ("control",) and "depth" in msg, msg


@FUZZ
@given(st.sampled_from(sorted(BASES)), st.data())
def test_an_unknown_key_is_refused_with_the_allowed_ones(name: str, data: st.DataObject) -> None:
    base = BASES[name]
    tables = [()] + [tuple(t.split(".")) for t in _KEYS if t and _has(base, tuple(t.split(".")))]
    table = data.draw(st.sampled_from(tables))
    allowed = _KEYS[".".join(table)]
    key = data.draw(st.text(min_size=1, max_size=16).filter(lambda k: k not in allowed))
    msg = rejected(_set(base, (*table, key), 1.0), "unknown key")
    assert repr(key) in msg and "allowed keys:" in msg, msg


@FUZZ
@given(st.sampled_from(sorted(BASES)), st.data())
def test_a_table_of_the_wrong_type_is_refused(name: str, data: st.DataObject) -> None:
    base = BASES[name]
    path = data.draw(st.sampled_from(sorted(
        [p for p in ((k,) for k in base) if isinstance(_get(base, p), dict)]
        + [p for p in (("numerics", "sph"), ("numerics", "swe1d")) if _has(base, p)])))
    value = data.draw(st.one_of(st.integers(), st.floats(), st.text(max_size=8),
                                st.lists(st.integers(), max_size=3), st.booleans()))
    msg = rejected(_set(base, path, value), "table of the wrong type")
    assert _word(path[-1], msg), msg


@FUZZ
@given(st.one_of(st.integers(), st.text(max_size=8), st.lists(st.integers(), max_size=3),
                 st.none()))
def test_a_case_that_is_not_a_table_is_refused(value: Any) -> None:
    rejected(value, "not a table")


# --- the physical mistakes -------------------------------------------------------------------


@FUZZ
@given(st.sampled_from(INFLOW_BASES), st.floats(1.0 + 1e-6, 100.0))
def test_a_gate_above_the_water_is_refused(name: str, factor: float) -> None:
    base = BASES[name]
    y1 = base["inflow"]["y1"]
    msg = rejected(_set(base, ("gate", "opening"), factor * y1 / GATE_CONTRACTION_MIN),
                   "gate above the water")
    assert "[gate] opening" in msg and "above the water" in msg and "<=" in msg, msg


@FUZZ
@given(st.floats(1.0, 10.0))
def test_a_gate_above_the_still_water_is_refused(factor: float) -> None:
    base = BASES["lopez2010"]
    msg = rejected(_set(base, ("gate", "opening"), factor * base["reservoir"]["depth"]),
                   "gate above the water")
    assert "[gate] opening" in msg and "must be <" in msg, msg


@FUZZ
@given(st.sampled_from(RAW_CORRUGATED), st.floats(1.0, 10.0, exclude_min=True))
def test_corrugations_deeper_than_the_flow_are_refused(name: str, tc_over_y1: float) -> None:
    msg = rejected(_set(BASES[name], ("bed", "tc_over_y1"), tc_over_y1),
                   "corrugations deeper than the flow")
    assert "[bed] amplitude" in msg and "deeper than the flow" in msg and "<= y1" in msg, msg


@FUZZ
@given(st.sampled_from(RAW_CORRUGATED), st.floats(1e-9, 1.0))
def test_a_spacing_too_coarse_for_the_corrugation_is_refused(name: str, frac: float) -> None:
    base = BASES[name]
    y1 = base["inflow"]["y1"]
    amplitude = base["bed"]["tc_over_y1"] * y1
    finest_bad = min(amplitude, base["bed"]["s_over_tc"] * amplitude
                     / MIN_PARTICLES_PER_WAVELENGTH)
    # a spacing between the largest the bed allows and y1 (coarser still is the y1 check)
    dx = finest_bad + frac * (y1 - finest_bad)
    d = _set(base, ("numerics", "sph", "dx"), dx)
    del d["numerics"]["sph"]["particles_per_y1"]
    msg = rejected(d, "dx too coarse for the corrugation")
    assert "[numerics.sph] dx" in msg and ("amplitude" in msg or "wavelength" in msg), msg
    assert "use dx <=" in msg or "less than one particle deep" in msg, msg


@FUZZ
@given(st.sampled_from(INFLOW_BASES), st.sampled_from(["v1", "F1", "q"]),
       st.floats(1e-9, 1.0))
def test_an_inflow_that_is_not_supercritical_is_refused(name: str, key: str,
                                                        froude: float) -> None:
    base = BASES[name]
    y1, g = base["inflow"]["y1"], base.get("fluid", {}).get("g", 9.81)
    c = math.sqrt(g * y1)
    value = {"v1": froude * c, "F1": froude, "q": froude * c * y1}[key]
    d = copy.deepcopy(base)
    d["inflow"] = {"y1": y1, key: value}
    msg = rejected(d, "subcritical inflow")
    assert "F1" in msg and "> 1" in msg, msg


@FUZZ
@given(st.sampled_from(INFLOW_BASES), st.floats(1.0 + 1e-9, 10.0),
       st.sampled_from(["depth", "tailgate", "weir"]))
def test_a_tailwater_that_drowns_the_gate_is_refused(name: str, factor: float,
                                                     kind: str) -> None:
    base = BASES[name]
    case = case_from_dict(base, base_dir=SCENES)
    y2 = case.scene.y2_belanger
    control: dict[str, Any] = {"kind": kind}
    if kind == "weir":
        control["height"] = factor * y2
    else:
        control["depth"] = factor * y2
        if kind == "tailgate":
            control["target_toe"] = 1.0
    msg = rejected(_set(base, ("control",), control), "tailwater drowns the gate")
    key = "height" if kind == "weir" else "depth"
    assert f"[control] {key}" in msg and "drowns the gate" in msg, msg
    assert f"{y2:.6g}" in msg, msg  # the bound, Belanger's y2


@FUZZ
@given(st.floats(1.0, 5.0), st.sampled_from(["depth", "height"]))
def test_a_tailwater_above_the_reservoir_is_refused(factor: float, key: str) -> None:
    base = BASES["lopez2010"]
    level = factor * base["reservoir"]["depth"]
    control = {"kind": "weir", "height": level} if key == "height" else {"kind": "depth",
                                                                          "depth": level}
    msg = rejected(_set(base, ("control",), control), "tailwater drowns the gate")
    assert f"[control] {key}" in msg and "[reservoir] depth" in msg, msg


# --- anything the loader accepts is finite ----------------------------------------------------


@FUZZ
@given(st.sampled_from(["smooth_f4", "triangular_f4"]), st.floats(1e-300, 1e300),
       st.floats(1e-300, 1e300), st.one_of(st.just(9.81), st.floats(1e-300, 1e300)))
def test_an_accepted_case_has_finite_derived_values(name: str, y1: float, v1: float,
                                                    g: float) -> None:
    # extreme but finite magnitudes, the rest of the scene scaled with y1 (scale-free keys, a
    # gate as wide as y1, Belanger's tailwater): accepted or refused cleanly, never inf/NaN
    d = copy.deepcopy(BASES[name])
    d["inflow"] = {"y1": y1, "v1": v1}
    d["channel"] = {"length_over_y1": 60.0}
    d["gate"] = {"opening": y1}
    d["control"] = {"kind": "depth"}
    d["fluid"] = {"g": g}
    d.get("bed", {}).pop("start", None)
    TRIED["extreme magnitudes"] += 1
    try:
        case = case_from_dict(d, source=SRC, base_dir=SCENES)
    except InputError as exc:
        msg = str(exc)
        assert "\n" not in msg and msg.startswith(f"{SRC}: "), msg
        assert _word("y1", msg) or _word("v1", msg), msg
        return
    sc = case.scene
    for value in (sc.froude, sc.q, sc.y2_belanger, sc.tailwater_depth, case.dx):
        assert math.isfinite(value)
    assert len(case.key()) == 64  # canonical JSON refuses NaN/inf


@FUZZ
@given(st.text(max_size=200))
def test_any_text_as_a_scene_file_is_refused_cleanly(tmp_path_factory: pytest.TempPathFactory,
                                                      text: str) -> None:
    from reference.scene import load_case

    path = tmp_path_factory.mktemp("toml") / "fuzz.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    TRIED["arbitrary text"] += 1
    with pytest.raises(InputError) as info:
        load_case(path)
    msg = str(info.value)
    assert "\n" not in msg and msg.startswith(str(path)), msg
