"""Property-based tests (hypothesis) of the ``hjump`` command line: bad arguments and bad scene
files give exit status 2 and exactly one stderr line ``hjump: error: ...``, no traceback, and
no ``--out`` folder (no partial output).

Only validation runs: the functions that would start a computation (``run_case``,
``compare_case``, ``run_sweep``, ``write_report``, ``run_dambreak``, the 1D solver) are replaced
for the module by stand-ins that fail the test, so an input that passes validation is
reported as a missing check instead of starting a simulation. ``TRIED`` counts the generated
command lines; the module prints the total at the end (docs/scenes.md quotes it).
"""

from __future__ import annotations

import copy
import functools
import itertools
import json
import math
import re
import tomllib
from collections import Counter
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from fuzz_report import report_fuzz_count
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from validation.cli import EXIT_ERROR, main

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
TRIED: Counter[str] = Counter()
TRACEBACKS: Counter[str] = Counter()
FUZZ = settings(max_examples=100, deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
_serial = itertools.count()

# number options: (subcommand, option) -> (lower bound, bound allowed, upper bound or None)
NUMBER_OPTIONS: dict[tuple[str, str], tuple[float, bool, float | None]] = {
    ("jump", "--y1"): (0.0, False, None), ("jump", "--froude"): (1.0, False, None),
    ("jump", "--tailwater"): (0.0, False, None), ("jump", "--manning"): (0.0, True, None),
    ("jump", "--length"): (0.0, False, None), ("jump", "--dx"): (0.0, False, None),
    ("jump", "--courant"): (0.0, False, 1.0), ("jump", "--t-max"): (0.0, False, None),
    ("jump", "--cells"): (10.0, True, None),
    ("dambreak", "--a"): (0.0, False, None), ("dambreak", "--dx"): (0.0, False, None),
    ("dambreak", "--t-end"): (0.0, False, None), ("dambreak", "--threads"): (1.0, True, None),
    ("dambreak", "--snapshot-every"): (0.0, False, None),
}
INTEGER_OPTIONS = {"--cells", "--threads"}
VALID = {"jump": ["jump", "--y1", "0.1", "--froude", "4"], "dambreak": ["dambreak"]}
NOT_A_NUMBER = st.sampled_from(["abc", "", "1,5", "0x10", "--", "one", "1e", "nan(", "4 m"])


class _Ran(AssertionError):
    """Validation let the input through: a computation would have started."""


def _refuse(*args: Any, **kwargs: Any) -> Any:
    raise _Ran("validation passed: the command would start a computation")


@pytest.fixture(scope="module", autouse=True)
def _no_computation(request: pytest.FixtureRequest) -> Iterator[None]:
    # import the modules that bind these names at import time first: imported while patched,
    # validation.compare would keep the stand-in for run_case after this module (and a later
    # test's compare would refuse to run)
    import validation.compare  # noqa: F401

    with pytest.MonkeyPatch.context() as mp:
        for target in ("validation.run_scene.run_case", "validation.compare.compare_case",
                       "validation.sweep.run_sweep", "validation.report.write_report",
                       "sph.scenarios.dambreak.run_dambreak",
                       "reference.swe1d.jump.solve_jump_swe1d"):
            mp.setattr(target, _refuse)
        # the manifest reads 8 packages' metadata per call (26 ms, 3/4 of a refused command):
        # read once here, the manifest is not what these tests check
        import validation.manifest as manifest

        mp.setattr(manifest, "software_versions", functools.cache(manifest.software_versions))
        yield
    report_fuzz_count(request, "test_fuzz_cli", "command lines", TRIED, TRACEBACKS)


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("fuzz_cli")


def refused(capsys: pytest.CaptureFixture[str], argv: list[str], out: Path | None,
            kind: str) -> str:
    """Run ``main(argv)``; it must exit 2 with one ``hjump: error:`` line and no ``out``."""
    TRIED[kind] += 1
    capsys.readouterr()  # drop what an earlier example left
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse errors leave through the parser's one-line error()
        code = exc.code
    except _Ran:
        raise
    except Exception:  # a traceback for the user: counted, and the test fails with it
        TRACEBACKS[kind] += 1
        raise
    err = capsys.readouterr().err
    assert code == EXIT_ERROR, (argv, code, err)
    assert err.startswith("hjump: error: ") and err.endswith("\n"), (argv, err)
    assert err.count("\n") == 1, (argv, err)
    assert "Traceback" not in err
    if out is not None:
        assert not out.exists(), f"{argv}: left {out}"
    return err


def _number_text(lo: float, lo_ok: bool, hi: float | None, integer: bool) -> st.SearchStrategy:
    """Text of a number outside [lo, hi] (or not a number at all)."""
    bad: list[st.SearchStrategy] = [NOT_A_NUMBER]
    if integer:
        bad += [st.integers(max_value=math.ceil(lo) - 1).map(str),
                st.floats(allow_nan=False, allow_infinity=False).map(repr)]
    else:
        bad += [st.sampled_from(["nan", "inf", "-inf", "1e400", "-1e400", "NaN"]),
                st.floats(max_value=lo, exclude_max=lo_ok, allow_nan=False,
                          allow_infinity=False).map(repr)]
        if hi is not None:
            bad.append(st.floats(min_value=hi, exclude_min=True, allow_nan=False,
                                 allow_infinity=False).map(repr))
    return st.one_of(bad)


@st.composite
def bad_number_option(draw: st.DrawFn) -> tuple[list[str], str]:
    command, option = draw(st.sampled_from(sorted(NUMBER_OPTIONS)))
    lo, lo_ok, hi = NUMBER_OPTIONS[(command, option)]
    value = draw(_number_text(lo, lo_ok, hi, option in INTEGER_OPTIONS))
    argv = [a for a in VALID[command]]
    if option in argv:  # replace the valid value (jump --y1, --froude)
        i = argv.index(option)
        del argv[i:i + 2]
    if command == "jump" and option != "--froude" and draw(st.booleans()):
        argv[argv.index("--froude"):argv.index("--froude") + 2] = ["--v1", "3.0"]
    argv += [f"{option}={value}"]  # '=' so that a value starting with '-' is a value
    return argv, option


@FUZZ
@given(bad_number_option())
def test_a_number_option_out_of_range_is_refused(capsys, work: Path, case: tuple) -> None:
    argv, option = case
    out = work / f"out{next(_serial)}"
    if argv[0] == "dambreak":
        argv = [*argv, "--out", str(out)]
    err = refused(capsys, argv, out, "number option")
    # the option is named: --t-end as --t-end or t_end, --froude as --froude or F1
    names = {option, option.lstrip("-"), option.lstrip("-").replace("-", "_")}
    if option == "--froude":
        names.add("F1")
    assert any(n in err for n in names), (argv, err)


@FUZZ
@given(st.sampled_from(["--method", "--bed"]), st.text(max_size=10))
def test_a_choice_option_outside_its_choices_is_refused(capsys, option: str, value: str) -> None:
    if value in ("belanger", "swe1d", "sph", "smooth", "triangular", "trapezoidal",
                 "sinusoidal"):
        value += "x"
    err = refused(capsys, [*VALID["jump"], f"{option}={value}"], None, "choice option")
    assert option in err, err


@FUZZ
@given(st.floats(1e-9, 1.0), st.floats(1e-3, 10.0))
def test_a_subcritical_jump_on_the_command_line_is_refused(capsys, froude: float,
                                                           y1: float) -> None:
    v1 = froude * math.sqrt(9.81 * y1)
    err = refused(capsys, ["jump", f"--y1={y1!r}", f"--v1={v1!r}"], None, "subcritical jump")
    assert "--v1" in err and "supercritical" in err, err


@FUZZ
@given(st.floats(1.0 + 1e-6, 100.0), st.sampled_from([None, "repulsive"]))
def test_a_dam_break_spacing_too_coarse_is_refused(capsys, work: Path, factor: float,
                                                   boundary: str | None) -> None:
    out = work / f"out{next(_serial)}"
    argv = ["dambreak", "--a=0.5", f"--dx={factor * 0.05!r}", "--out", str(out)]
    if boundary:
        argv += ["--boundary", boundary]
    err = refused(capsys, argv, out, "dam break dx")
    assert "dx" in err and "a/10" in err, err


# --- scene files ------------------------------------------------------------------------------


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if v != v else ("inf" if v == math.inf else "-inf" if v == -math.inf
                                     else repr(v))
    if isinstance(v, int):
        return str(v)
    if isinstance(v, str):
        # a TOML basic string: JSON's escapes, and DEL (raw in JSON) escaped too
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_toml_key(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def _toml_key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k, ensure_ascii=False)


def to_toml(d: dict[str, Any]) -> str:
    """A TOML text of ``d`` (top-level keys first, tables as inline tables)."""
    return "".join(f"{_toml_key(k)} = {_toml_value(v)}\n" for k, v in d.items())


def _raw(path: Path) -> dict[str, Any]:
    with open(path, "rb") as fh:
        return tomllib.load(fh)


BASES = {p.stem: _raw(p) for p in sorted(SCENES.glob("*.toml"))}
for _d in BASES.values():  # the copies are written elsewhere: a profile file by absolute path
    if "file" in _d.get("bed", {}):
        _d["bed"]["file"] = str((SCENES / _d["bed"]["file"]).resolve())
# (table, key) with a number, and the values that break it; reused by every base that has it
SCENE_NUMBERS = [("channel", "length"), ("channel", "length_over_y1"), ("inflow", "y1"),
                 ("inflow", "F1"), ("reservoir", "length"), ("reservoir", "depth"),
                 ("bed", "tc_over_y1"), ("bed", "s_over_tc"), ("bed", "start"),
                 ("gate", "opening"), ("gate", "position"), ("control", "target_toe"),
                 ("control", "height"), ("numerics", "particles_per_y1"),
                 ("numerics", "dx"), ("numerics", "t_end")]


@st.composite
def bad_scene(draw: st.DrawFn) -> tuple[dict[str, Any], str]:
    """A shipped scene broken in one way, and the key the message must name."""
    name = draw(st.sampled_from(sorted(BASES)))
    d = copy.deepcopy(BASES[name])
    how = draw(st.sampled_from(["value", "missing", "unknown", "physics"]))
    if how == "value":
        present = [(t, k) for t, k in SCENE_NUMBERS
                   if k in (d.get(t, {}) if t != "numerics" else d["numerics"]["sph"])]
        table, key = draw(st.sampled_from(present))
        node = d[table] if table != "numerics" else d["numerics"]["sph"]
        bad = [math.nan, math.inf, -math.inf, -1.0, "1.0", True, [1.0], 10**400]
        if key not in ("start", "position"):  # 0 is allowed there
            bad.append(0.0)
        node[key] = draw(st.one_of(st.sampled_from(bad), st.text(max_size=6)))
        return d, key
    if how == "missing":
        # (a gate is optional with an inflow)
        table = draw(st.sampled_from(["name", "channel"] + (["inflow"] if "inflow" in d else
                                                            ["reservoir", "gate"])))
        del d[table]
        return d, table
    if how == "unknown":
        key = draw(st.from_regex(r"[a-z][a-z_]{0,10}", fullmatch=True))
        table = draw(st.sampled_from(["channel", "gate", "control"]))
        d[table][key + "_x"] = 1.0  # no allowed key ends in _x
        return d, key + "_x"
    if "inflow" in d:  # a physical mistake: a gate above the water or a drowned one
        if draw(st.booleans()):
            d["gate"]["opening"] = d["inflow"]["y1"] * draw(st.floats(1.7, 50.0))
            return d, "opening"
        d["control"] = {"kind": "depth", "depth": draw(st.floats(0.53, 5.0))}  # y2 0.518 m
        return d, "depth"
    d["control"] = {"kind": "weir", "height": draw(st.floats(10.0, 50.0))}  # still water 10 m
    return d, "height"


@FUZZ
@given(bad_scene(), st.sampled_from(["run", "compare"]), st.sampled_from(["belanger", "swe1d",
                                                                         "sph"]))
def test_a_bad_scene_file_is_refused_without_output(capsys, work: Path, case: tuple,
                                                    command: str, method: str) -> None:
    d, key = case
    n = next(_serial)
    scene = work / f"scene{n}.toml"
    scene.write_text(to_toml(d), encoding="utf-8")
    out = work / f"out{n}"
    argv = [command, str(scene), "--out", str(out)]
    argv += ["--method", method] if command == "run" else ["--methods", method]
    err = refused(capsys, argv, out, "bad scene file")
    assert key in err, (d, err)


@FUZZ
@given(st.sampled_from(["run", "compare", "sweep"]),
       st.one_of(st.binary(max_size=64), st.sampled_from([b"", b"name = ", b"[[x]]\n",
                                                          b"\xff\xfe", b"name = 'x'\n"])))
def test_a_scene_or_sweep_file_that_is_not_one_is_refused(capsys, work: Path, command: str,
                                                          content: bytes) -> None:
    n = next(_serial)
    path = work / f"garbage{n}.toml"
    path.write_bytes(content)
    out = work / f"out{n}"
    refused(capsys, [command, str(path), "--out", str(out)], out, "garbage file")


@FUZZ
@given(st.sampled_from(["run", "compare", "sweep"]), st.text(min_size=1, max_size=20).filter(
    lambda s: "\x00" not in s and not s.startswith("-")))
def test_a_missing_file_is_refused(capsys, work: Path, command: str, name: str) -> None:
    n = next(_serial)
    out = work / f"out{n}"
    refused(capsys, [command, str(work / "missing" / name), "--out", str(out)], out,
            "missing file")


@FUZZ
@given(st.one_of(st.integers(max_value=0).map(str), NOT_A_NUMBER, st.just("1.5")))
def test_sweep_workers_must_be_a_positive_integer(capsys, work: Path, workers: str) -> None:
    n = next(_serial)
    out = work / f"out{n}"
    sweep = Path(__file__).resolve().parents[2] / "data" / "sweeps" / "froude_smooth.toml"
    err = refused(capsys, ["sweep", str(sweep), f"--workers={workers}", "--out", str(out)],
                  out, "sweep workers")
    assert "--workers" in err, err


@FUZZ
@given(st.one_of(st.text(max_size=8).map(lambda s: ["--suite", s + "?"]),
                 st.just(["--quick", "--suite", "full"]),
                 st.text(max_size=8).map(lambda s: [f"--{s}bogus"])))
def test_bad_report_options_are_refused(capsys, work: Path, extra: list[str]) -> None:
    n = next(_serial)
    out = work / f"out{n}"
    refused(capsys, ["report", "--out", str(out), *extra], out, "report option")


@FUZZ
@given(st.floats(1.0 + 1e-6, 10.0), st.sampled_from(["swe1d", "sph"]),
       st.sampled_from(["smooth", "triangular"]))
def test_a_tailwater_that_drowns_the_gate_is_refused(capsys, factor: float, method: str,
                                                     bed: str) -> None:
    from reference.hydraulics import belanger

    y2 = belanger(0.1, 4.0 * math.sqrt(9.81 * 0.1)).y2
    argv = [*VALID["jump"], "--method", method, f"--tailwater={factor * y2!r}"]
    if method == "sph":
        argv += ["--bed", bed]
    err = refused(capsys, argv, None, "drowning tailwater")
    assert "tailwater" in err or "[control] depth" in err, err
