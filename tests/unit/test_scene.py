"""Unit tests for reference.scene (the TOML case file -> frozen dataclasses).

Most checks are exact: the loader only copies, converts (int -> float) and multiplies, so a
scale-free file must give *bit-identical* numbers to the dimensional file written with the same
products, and the cache key must then be identical too. Where two spellings involve different
float operations (``q / y1`` against ``v1``) the comparison is to 4 ulp (``rel = 1e-15``).
"""

from __future__ import annotations

import copy
import json
import math
import re
import tomllib
from pathlib import Path
from typing import Any

import pytest

from reference import hydraulics as hy
from reference.bed import SMOOTH, Bed
from reference.errors import InputError
from reference.scene import (
    Case,
    Channel,
    Control,
    Fluid,
    Gate,
    Inflow,
    Reservoir,
    Scene,
    SphNumerics,
    Swe1dNumerics,
    case_from_dict,
    load_case,
)

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
EXAMPLES = sorted(SCENES.glob("*.toml"))
SRC = "scene.toml"
DELETE = object()

# Every key set, none at its default, so each one reaches the cache key. Canonical: it is what
# Case.to_dict() returns for it (test_base_dict_is_canonical).
BASE: dict[str, Any] = {
    "name": "base",
    "channel": {"length": 6.0, "bed_level": 0.25},
    "bed": {"shape": "triangular", "wavelength": 0.08, "amplitude": 0.036,
            "side_angle_deg": 45.0, "start": 0.5, "end": 5.7},
    "fluid": {"rho": 998.0, "nu": 1.0e-6, "g": 9.81},
    "control": {"kind": "tailgate", "depth": 0.45, "target_toe": 1.0},
    "inflow": {"y1": 0.1, "v1": 4.0},
    "gate": {"position": 0.0, "opening": 0.12},
    "numerics": {
        "sph": {"dx": 0.01, "viscosity": "sps", "boundary": "dynamic", "alpha": 0.02,
                "cfl": 0.25, "t_end": 30.0, "average": 10.0, "stop": "steady",
                "output_every": 0.5, "threads": 4, "eddy_coefficient": 0.08,
                "mls_every": 20, "wall_distance": "crest_envelope"},
        "swe1d": {"cells": 500, "courant": 0.6, "manning_n": 0.01},
    },
}

RESERVOIR: dict[str, Any] = {
    "name": "res",
    "channel": {"length": 115.0},
    "reservoir": {"length": 77.0, "depth": 10.0},
    "gate": {"opening": 1.0},
    "control": {"kind": "weir", "height": 1.0},
    "numerics": {"sph": {"dx": 0.2}},
}


def patched(base: dict[str, Any], **changes: Any) -> dict[str, Any]:
    """Deep copy of ``base`` with ``table__key=value`` changes (``DELETE`` removes the key)."""
    d = copy.deepcopy(base)
    for path, value in changes.items():
        *tables, key = path.split("__")
        node = d
        for t in tables:
            node = node.setdefault(t, {})
        if value is DELETE:
            node.pop(key, None)
        else:
            node[key] = value
    return d


def rejects(d: dict[str, Any], pattern: str) -> str:
    """Assert the loader rejects ``d`` with a message starting with the source, matching."""
    with pytest.raises(InputError) as info:
        case_from_dict(d, source=SRC)
    msg = str(info.value)
    assert msg.startswith(f"{SRC}: "), msg
    assert re.search(pattern, msg), f"{pattern!r} not in {msg!r}"
    return msg


# --------------------------------------------------------------------------------------------
# the example scenes
# --------------------------------------------------------------------------------------------


def test_all_example_scenes_are_there() -> None:
    assert {p.stem for p in EXAMPLES} >= {"smooth_f4", "triangular_f4", "trapezoidal_f4",
                                          "sinusoidal_f4", "lopez2010"}


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_scene_loads_and_round_trips(path: Path) -> None:
    case = load_case(path)
    assert case.scene.name == path.stem
    again = case_from_dict(case.to_dict(), source="round trip")
    assert again == case and again.key() == case.key()
    json.dumps(case.to_dict(), allow_nan=False)  # JSON-ready for reports


@pytest.mark.parametrize("shape", ["smooth", "triangular", "trapezoidal", "sinusoidal"])
def test_f4_scenes_are_the_papers_ratios(shape: str) -> None:
    case = load_case(SCENES / f"{shape}_f4.toml")
    sc = case.scene
    assert sc.froude == pytest.approx(4.0, rel=1e-14)
    assert sc.y1 == 0.1 and case.dx == pytest.approx(0.01, rel=1e-14)
    assert sc.channel.length == pytest.approx(6.0, rel=1e-14)
    assert sc.control.kind == "tailgate" and sc.tailwater_depth == sc.y2_belanger
    # the jump (toe + USBR length 6.1 y2) ends at least 3 y2 before the tailgate
    end_of_jump = sc.control.target_toe + 6.1 * sc.y2_belanger
    assert sc.channel.length - end_of_jump >= 3.0 * sc.y2_belanger
    if shape == "smooth":
        assert sc.bed == SMOOTH
        return
    bed = sc.bed
    assert bed.amplitude / sc.y1 == pytest.approx(0.36, rel=1e-14)
    assert bed.mean_depression() == pytest.approx(bed.amplitude / 2.0, rel=1e-12)
    assert bed.start < sc.control.target_toe < bed.end
    ratio = {"triangular": 2.0, "trapezoidal": 4.0, "sinusoidal": 2.0}[shape]
    assert bed.wavelength / bed.amplitude == pytest.approx(ratio, rel=1e-14)
    if shape == "triangular":
        assert bed.crest_width == 0.0
    if shape == "trapezoidal":
        assert bed.crest_width == pytest.approx(bed.amplitude, rel=1e-12)
        assert bed.trough_width == pytest.approx(bed.amplitude, rel=1e-12)


def test_lopez2010_matches_the_papers_particle_count() -> None:
    case = load_case(SCENES / "lopez2010.toml")
    sc = case.scene
    assert sc.reservoir == Reservoir(length=77.0, depth=10.0)
    assert sc.gate == Gate(position=0.0, opening=1.0)
    assert sc.control == Control(kind="weir", height=1.0)
    assert sc.channel.length == 115.0 and case.dx == 0.2
    # 22,000 particles of which 2,723 boundary (paper): 19,277 fluid; ours within 0.5 %
    n_fluid = round(sc.reservoir.length / case.dx) * round(sc.reservoir.depth / case.dx)
    assert n_fluid == 19_250
    assert abs(n_fluid / 19_277 - 1.0) < 5e-3


# --------------------------------------------------------------------------------------------
# the dict form, round trip, key
# --------------------------------------------------------------------------------------------


def test_base_dict_is_canonical() -> None:
    case = case_from_dict(BASE)
    assert case.to_dict() == BASE


def test_defaults_are_filled_in() -> None:
    case = case_from_dict({"name": "min", "channel": {"length": 5.0},
                           "inflow": {"y1": 0.1, "F1": 3.0}})
    sc = case.scene
    assert sc.bed == SMOOTH and sc.fluid == Fluid() and sc.gate is None
    assert sc.control == Control(kind="depth")
    assert sc.tailwater_depth == sc.y2_belanger == hy.belanger(sc.y1, sc.v1).y2
    assert case.sph == SphNumerics(particles_per_y1=10.0) and case.dx == pytest.approx(0.01)
    assert case.swe1d == Swe1dNumerics(cells=400, courant=0.5, manning_n=0.0)


def test_corrugations_default_from_the_gate_to_the_channel_end() -> None:
    d = patched(BASE, bed__start=DELETE, bed__end=DELETE, gate__position=0.3)
    bed = case_from_dict(d).scene.bed
    assert bed.start == 0.3
    assert bed.n_waves == math.floor((6.0 - 0.3) / 0.08) and bed.end <= 6.0
    assert 6.0 - bed.end < bed.wavelength


def test_key_is_stable() -> None:
    # A changed value here means every cached sweep result is invalidated: do that on purpose
    # (last: [numerics.sph] wall_distance, the mixing length's wall distance)
    assert case_from_dict(BASE).key() == (
        "9bcf3b8486a748cc92adac3200f7200d99a9195507148987b6b5792750ab08dc"
    )
    assert re.fullmatch(r"[0-9a-f]{64}", case_from_dict(BASE).key())


def test_key_ignores_int_versus_float_spelling() -> None:
    d = patched(BASE, channel__length=6, inflow__v1=4, numerics__sph__t_end=30)
    assert case_from_dict(d) == case_from_dict(BASE)
    assert case_from_dict(d).key() == case_from_dict(BASE).key()


def _leaves(d: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    out = []
    for k, v in d.items():
        out += _leaves(v, (*prefix, k)) if isinstance(v, dict) else [(*prefix, k)]
    return out


# How each leaf of BASE is changed to another valid value (generic: numbers x 1.01, ints + 1).
SPECIAL: dict[tuple[str, ...], dict[str, Any]] = {
    ("name",): {"name": "base2"},
    ("bed", "shape"): {"bed__shape": "trapezoidal"},
    ("bed", "end"): {"bed__end": 5.7 - 0.08},  # x 1.01 would be shortened back to 5.7
    ("gate", "position"): {"gate__position": 0.01},  # 0 x 1.01 = 0
    ("control", "kind"): {"control__kind": "depth", "control__target_toe": DELETE},
    ("numerics", "sph", "viscosity"): {"numerics__sph__viscosity": "artificial"},
    ("numerics", "sph", "boundary"): {"numerics__sph__boundary": "repulsive"},
    ("numerics", "sph", "stop"): {"numerics__sph__stop": "fixed"},
    # the bed distance is the mixing length's alone
    ("numerics", "sph", "wall_distance"): {"numerics__sph__wall_distance": "bed",
                                           "numerics__sph__viscosity": "mixing_length"},
}


@pytest.mark.parametrize("leaf", _leaves(BASE), ids=".".join)
def test_key_changes_with_every_value(leaf: tuple[str, ...]) -> None:
    if leaf in SPECIAL:
        changes = SPECIAL[leaf]
    else:
        node: Any = BASE
        for k in leaf:
            node = node[k]
        assert not isinstance(node, str | bool), f"add {leaf} to SPECIAL"
        changes = {"__".join(leaf): node + 1 if isinstance(node, int) else node * 1.01}
    base, other = case_from_dict(BASE), case_from_dict(patched(BASE, **changes))
    assert other != base
    assert other.key() != base.key()


def test_scale_free_inputs_give_the_same_case() -> None:
    y1, F1, g = 0.1, 4.0, 9.81
    scale_free = {"name": "sf", "channel": {"length_over_y1": 60.0},
                  "inflow": {"y1": y1, "F1": F1},
                  "bed": {"shape": "triangular", "tc_over_y1": 0.36, "s_over_tc": 2.0}}
    amplitude = 0.36 * y1
    dimensional = {"name": "sf", "channel": {"length": 60.0 * y1},
                   "inflow": {"y1": y1, "v1": F1 * math.sqrt(g * y1)},
                   "bed": {"shape": "triangular", "amplitude": amplitude,
                           "wavelength": 2.0 * amplitude}}
    a, b = case_from_dict(scale_free), case_from_dict(dimensional)
    assert a == b and a.key() == b.key()
    assert a.scene.froude == pytest.approx(F1, rel=1e-14)
    # the q spelling differs by a division: equal to round-off
    c = case_from_dict(patched(dimensional, inflow__v1=DELETE, inflow__q=y1 * b.scene.v1))
    assert c.scene.v1 == pytest.approx(b.scene.v1, rel=1e-15)
    # and the round-number file is the same scene to round-off (0.36 * 0.1 != 0.036 exactly)
    typed = case_from_dict(patched(dimensional, channel__length=6.0, bed__amplitude=0.036,
                                   bed__wavelength=0.072))
    assert typed.scene.bed.amplitude == pytest.approx(a.scene.bed.amplitude, rel=1e-15)
    assert typed.scene.bed.n_waves == a.scene.bed.n_waves


def test_scale_free_follows_y1() -> None:
    d = {"name": "sf", "channel": {"length_over_y1": 60.0}, "inflow": {"y1": 0.2, "F1": 4.0},
         "bed": {"shape": "sinusoidal", "tc_over_y1": 0.36, "s_over_tc": 2.0}}
    sc = case_from_dict(d).scene
    assert sc.channel.length == pytest.approx(12.0, rel=1e-15)
    assert sc.bed.amplitude == pytest.approx(0.072, rel=1e-15)
    assert sc.bed.wavelength == pytest.approx(0.144, rel=1e-15)
    assert case_from_dict(d).dx == pytest.approx(0.02, rel=1e-15)


# --------------------------------------------------------------------------------------------
# unknown keys and validation
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("base", "path", "allowed"),
    [
        (BASE, "colour", "name, channel, inflow, reservoir, bed"),
        (BASE, "channel__width", "length, length_over_y1, bed_level"),
        (BASE, "inflow__v2", "y1, v1, F1, q"),
        (RESERVOIR, "reservoir__width", "length, depth"),
        (BASE, "bed__amplitud", "shape, wavelength, s_over_tc, amplitude, tc_over_y1"),
        (BASE, "gate__lip", "position, opening"),
        (BASE, "control__tailwater", "kind, depth, height, target_toe"),
        (BASE, "fluid__temperature", "rho, nu, g"),
        (BASE, "numerics__fipy", "sph, swe1d"),
        (BASE, "numerics__sph__h", "dx, particles_per_y1, viscosity, boundary, alpha, cfl"),
        (BASE, "numerics__swe1d__cfl", "cells, courant, manning_n"),
    ],
)
def test_unknown_keys_are_rejected_with_the_allowed_ones(base: dict, path: str,
                                                         allowed: str) -> None:
    key = path.split("__")[-1]
    msg = rejects(patched(base, **{path: 1.0}), rf"unknown key '{key}'")
    table = ".".join(path.split("__")[:-1])
    assert (f"in [{table}]" if table else "at the top level") in msg
    assert f"allowed keys: {allowed}" in msg


BAD: list[tuple[dict[str, Any], dict[str, Any], str]] = [
    # top level and tables
    (BASE, {"name": DELETE}, r"name is required"),
    (BASE, {"name": " "}, r"name = ' ' must be a non-empty string"),
    (BASE, {"name": 3}, r"name = 3 must be a string"),
    (BASE, {"reservoir": {"length": 1.0, "depth": 1.0}}, r"exactly one of \[inflow\] .* both"),
    (BASE, {"inflow": DELETE}, r"exactly one of \[inflow\] .* neither"),
    (BASE, {"bed": 3}, r"\[bed\] must be a table, got int"),
    # channel
    (BASE, {"channel": DELETE}, r"\[channel\] is required"),
    (BASE, {"channel__length": -1}, r"\[channel\] length = -1 must be > 0 \(m\)"),
    (BASE, {"channel__length_over_y1": 60.0}, r"give exactly one of length, length_over_y1"),
    (BASE, {"channel__bed_level": "low"}, r"\[channel\] bed_level = 'low' must be a real"),
    # inflow
    (BASE, {"inflow__y1": DELETE}, r"\[inflow\] y1 \(m\) is required"),
    (BASE, {"inflow__y1": 0.0}, r"\[inflow\] y1 = 0 must be > 0 \(m\)"),
    (BASE, {"inflow__y1": math.inf}, r"\[inflow\] y1 = inf must be finite \(m\)"),
    (BASE, {"inflow__F1": 4.0}, r"\[inflow\] give exactly one of v1, F1, q, got v1, F1"),
    (BASE, {"inflow__v1": DELETE}, r"\[inflow\] give exactly one of v1, F1, q, got none"),
    (BASE, {"inflow__v1": DELETE, "inflow__F1": 0.8}, r"\[inflow\] F1 = 0.8 must be > 1"),
    (BASE, {"inflow__v1": 0.5}, r"\[inflow\] F1 = v1 / sqrt\(g y1\) = 0.504819 must be > 1"),
    (BASE, {"inflow__v1": DELETE, "inflow__q": -0.4}, r"\[inflow\] q = -0.4 must be > 0"),
    (BASE, {"inflow__v1": True}, r"\[inflow\] v1 = True must be a real number"),
    # reservoir
    (RESERVOIR, {"reservoir__depth": -10.0}, r"\[reservoir\] depth = -10 must be > 0 \(m\)"),
    (RESERVOIR, {"gate": DELETE}, r"\[reservoir\] needs a \[gate\]"),
    (RESERVOIR, {"gate__position": 2.0}, r"\[gate\] position = 2 m must be 0 with a \[reser"),
    (RESERVOIR, {"gate__opening": 10.0}, r"\[gate\] opening = 10 m must be < \[reservoir\] d"),
    (RESERVOIR, {"channel": {"length_over_y1": 100.0}},
     r"\[channel\] length_over_y1 needs an \[inflow\]"),
    (RESERVOIR, {"control": DELETE}, r"\[control\] kind = 'depth' needs depth \(m\) with a"),
    (RESERVOIR, {"numerics": DELETE}, r"\[numerics.sph\] dx \(m\) is required with a \[res"),
    (RESERVOIR, {"bed": {"shape": "triangular", "tc_over_y1": 0.3, "wavelength": 1.0}},
     r"\[bed\] tc_over_y1 needs an \[inflow\]"),
    # gate
    (BASE, {"gate__opening": 0.05}, r"\[gate\] opening = 0.05 m is smaller than \[inflow\] y1"),
    (BASE, {"gate__opening": DELETE}, r"\[gate\] opening \(m\) is required"),
    (BASE, {"gate__position": -0.1}, r"\[gate\] position = -0.1 must be >= 0 \(m\)"),
    (BASE, {"gate__position": 6.0}, r"\[gate\] position = 6 m must be < \[channel\] length"),
    # bed
    (BASE, {"bed__amplitude": -1}, r"^scene.toml: \[bed\] amplitude = -1 must be > 0 \(m\)$"),
    (BASE, {"bed__shape": DELETE}, r"\[bed\] shape is required"),
    (BASE, {"bed__shape": "wavy"}, r"\[bed\] shape = 'wavy' is not a bed shape"),
    (BASE, {"bed": {"shape": "smooth", "amplitude": 0.1}}, r"'smooth' takes no other keys"),
    (BASE, {"bed__shape": "sinusoidal"}, r"side_angle_deg applies only to triangular and"),
    (BASE, {"bed__tc_over_y1": 0.36}, r"\[bed\] give exactly one of amplitude, tc_over_y1"),
    (BASE, {"bed__wavelength": DELETE}, r"give exactly one of wavelength, s_over_tc, got none"),
    (BASE, {"bed__amplitude": DELETE, "bed__tc_over_y1": 0.0},
     r"\[bed\] tc_over_y1 = 0 must be > 0"),
    (BASE, {"bed__wavelength": DELETE, "bed__s_over_tc": -2.0},
     r"\[bed\] s_over_tc = -2 must be > 0"),
    (BASE, {"bed__wavelength": 0.06}, r"smallest wavelength for that angle is 0.072 m"),
    (BASE, {"bed__side_angle_deg": 95.0}, r"\[bed\] side_angle_deg = 95 must be < 90"),
    (BASE, {"bed__end": 6.5}, r"\[bed\] end = 6.5 m must be <= \[channel\] length = 6 m"),
    (BASE, {"bed__start": -0.5}, r"\[bed\] start = -0.5 m must be >= 0"),
    (BASE, {"bed__start": 5.65}, r"\[bed\] end - start = 0.05 m is shorter than one wa"),
    # control
    (BASE, {"control__kind": "sluice"}, r"\[control\] kind = 'sluice' is not one of"),
    (BASE, {"control__kind": "weir"}, r"\[control\] depth does not apply to kind = 'weir'"),
    (BASE, {"control": {"kind": "weir"}}, r"kind = 'weir' needs height"),
    (BASE, {"control": {"kind": "depth", "height": 0.3}}, r"height does not apply to kind ="),
    (BASE, {"control__target_toe": DELETE}, r"kind = 'tailgate' needs target_toe"),
    (BASE, {"control__depth": 0.2}, r"\[control\] depth = 0.2 m is not above the critical"),
    (BASE, {"control__depth": -0.2}, r"\[control\] depth = -0.2 must be > 0 \(m\)"),
    (BASE, {"control__target_toe": 7.0}, r"target_toe = 7 m must lie between the gate"),
    (patched(BASE, gate__position=0.5), {"control__target_toe": 0.4},
     r"target_toe = 0.4 m must lie between the gate \(x = 0.5 m\)"),
    # fluid
    (BASE, {"fluid__rho": 0.0}, r"\[fluid\] rho = 0 must be > 0 \(kg/m\^3\)"),
    (BASE, {"fluid__nu": -1e-6}, r"\[fluid\] nu = -1e-06 must be > 0 \(m\^2/s\)"),
    (BASE, {"fluid__g": "9.81"}, r"\[fluid\] g = '9.81' must be a real number"),
    # numerics
    (BASE, {"numerics__sph__particles_per_y1": 10.0}, r"give dx or particles_per_y1, not bo"),
    (BASE, {"numerics__sph__dx": DELETE, "numerics__sph__particles_per_y1": 0.5},
     r"\[numerics.sph\] particles_per_y1 = 0.5 must be >= 1"),
    (BASE, {"numerics__sph__dx": 0.0}, r"\[numerics.sph\] dx = 0 must be > 0 \(m\)"),
    (BASE, {"numerics__sph__dx": 0.05}, r"dx = 0.05 m exceeds \[bed\] amplitude = 0.036 m"),
    (BASE, {"numerics__sph__dx": 0.2, "bed": {"shape": "smooth"}},
     r"dx = 0.2 m exceeds \[inflow\] y1 = 0.1 m"),
    (BASE, {"numerics__sph__viscosity": "les"}, r"viscosity = 'les' is not one of 'artif"),
    (BASE, {"numerics__sph__boundary": "ghost"}, r"boundary = 'ghost' is not one of 'dyna"),
    (BASE, {"numerics__sph__stop": "never"}, r"stop = 'never' is not one of 'steady', 'fix"),
    (BASE, {"numerics__sph__stop": True}, r"stop = True is not one of 'steady'"),
    (BASE, {"numerics__sph__alpha": -0.01}, r"\[numerics.sph\] alpha = -0.01 must be >= 0"),
    (BASE, {"numerics__sph__eddy_coefficient": 0.0},
     r"\[numerics.sph\] eddy_coefficient = 0 must be > 0"),
    (BASE, {"numerics__sph__eddy_coefficient": "0.05"},
     r"\[numerics.sph\] eddy_coefficient = '0.05' must be a real number"),
    (BASE, {"numerics__sph__cfl": 1.5}, r"\[numerics.sph\] cfl = 1.5 must be <= 1"),
    (BASE, {"numerics__sph__t_end": 0.0}, r"\[numerics.sph\] t_end = 0 must be > 0 \(s\)"),
    (BASE, {"numerics__sph__average": 40.0}, r"average = 40 s must be <= t_end = 30 s"),
    (BASE, {"numerics__sph__output_every": -1.0}, r"output_every = -1 must be > 0 \(s\)"),
    (BASE, {"numerics__sph__threads": 0}, r"\[numerics.sph\] threads = 0 must be an integer >="),
    (BASE, {"numerics__sph__threads": 2.0}, r"\[numerics.sph\] threads = 2.0 must be an integ"),
    (BASE, {"numerics__swe1d__cells": 5}, r"\[numerics.swe1d\] cells = 5 must be an integer >="),
    (BASE, {"numerics__swe1d__cells": 400.0}, r"cells = 400.0 must be an integer"),
    (BASE, {"numerics__swe1d__courant": 0.0}, r"\[numerics.swe1d\] courant = 0 must be > 0"),
    (BASE, {"numerics__swe1d__manning_n": -0.01}, r"manning_n = -0.01 must be >= 0"),
    (BASE, {"numerics": {"sph": []}}, r"\[numerics.sph\] must be a table, got list"),
]


@pytest.mark.parametrize(("base", "changes", "pattern"), BAD,
                         ids=[f"{i:02d}-{next(iter(c))}" for i, (_, c, _) in enumerate(BAD)])
def test_each_bad_input_is_rejected_naming_table_and_key(base: dict, changes: dict,
                                                         pattern: str) -> None:
    rejects(patched(base, **changes), pattern)


def test_bad_inputs_are_bad_only_for_the_stated_reason() -> None:
    # the bases themselves are valid, so each BAD entry fails because of its change
    case_from_dict(BASE)
    case_from_dict(RESERVOIR)
    case_from_dict(patched(BASE, gate__position=0.5))


def test_load_case_errors_name_the_file(tmp_path: Path) -> None:
    missing = tmp_path / "none.toml"
    with pytest.raises(InputError, match=rf"^{re.escape(str(missing))}: cannot read"):
        load_case(missing)
    broken = tmp_path / "broken.toml"
    broken.write_text("name = \n")
    with pytest.raises(InputError, match=r"broken.toml: not valid TOML"):
        load_case(broken)
    bad = tmp_path / "scene.toml"
    bad.write_text((SCENES / "triangular_f4.toml").read_text().replace(
        "tc_over_y1 = 0.36", "tc_over_y1 = 0.36\nthickness = 1.0"))
    with pytest.raises(InputError, match=r"scene.toml: unknown key 'thickness' in \[b"):
        load_case(bad)


def test_toml_text_and_dict_agree(tmp_path: Path) -> None:
    text = (SCENES / "smooth_f4.toml").read_text()
    assert load_case(SCENES / "smooth_f4.toml") == case_from_dict(tomllib.loads(text))


# --------------------------------------------------------------------------------------------
# the dataclasses directly
# --------------------------------------------------------------------------------------------


def test_scene_properties_use_the_hydraulics_module() -> None:
    sc = case_from_dict(BASE).scene
    jump = hy.belanger(0.1, 4.0, 9.81)
    assert (sc.y1, sc.v1, sc.q) == (0.1, 4.0, 0.1 * 4.0)
    assert sc.froude == jump.F1 and sc.y2_belanger == jump.y2
    assert sc.tailwater_depth == 0.45  # the given control depth wins over y2
    assert sc.inflow is not None and sc.inflow.froude == jump.F1 and sc.inflow.q == 0.4


def test_reservoir_scene_has_no_prescribed_inflow() -> None:
    sc = case_from_dict(RESERVOIR).scene
    for prop in ("y1", "v1", "froude", "q", "y2_belanger", "tailwater_depth"):
        with pytest.raises(InputError, match="result of the run, not an input"):
            getattr(sc, prop)


def test_python_api_validates_like_the_loader() -> None:
    with pytest.raises(InputError, match=r"^\[channel\] length = 0 must be > 0 \(m\)"):
        Channel(0.0)
    with pytest.raises(InputError, match=r"give exactly one of \[inflow\]"):
        Scene("x", Channel(5.0))
    with pytest.raises(InputError, match=r"Inflow.g = 9.81 m/s\^2 differs from"):
        Scene("x", Channel(5.0), fluid=Fluid(g=9.80665), inflow=Inflow(0.1, 4.0))
    with pytest.raises(InputError, match=r"Scene.bed must be a Bed, got str"):
        Scene("x", Channel(5.0), bed="smooth", inflow=Inflow(0.1, 4.0))  # type: ignore[arg-type]
    with pytest.raises(InputError, match=r"\[bed\] end = 9 m must be <= \[channel\]"):
        Scene("x", Channel(5.0), bed=Bed("triangular", 2.0, 1.0, 45.0, 1.0, 9.0),
              inflow=Inflow(0.1, 4.0))
    sc = Scene("x", Channel(5), inflow=Inflow(0.1, 4))
    assert isinstance(sc.channel.length, float) and isinstance(sc.inflow.v1, float)
    # built in Python or loaded: the same Case
    loaded = case_from_dict({"name": "x", "channel": {"length": 5.0},
                             "inflow": {"y1": 0.1, "v1": 4.0}})
    assert Case(sc) == loaded and Case(sc).key() == loaded.key()
    with pytest.raises(InputError, match=r"Case.sph must be a SphNumerics, got dict"):
        Case(sc, sph={"dx": 0.01})  # type: ignore[arg-type]


def test_sph_numerics_resolution() -> None:
    assert SphNumerics().particles_per_y1 == 10.0 and SphNumerics().dx is None
    assert SphNumerics().resolve_dx(0.1) == pytest.approx(0.01, rel=1e-15)
    assert SphNumerics(particles_per_y1=20).resolve_dx(0.1) == pytest.approx(0.005, rel=1e-15)
    fixed = SphNumerics(dx=0.02)
    assert fixed.resolve_dx(123.0) == 0.02 and fixed.particles_per_y1 is None
    with pytest.raises(InputError, match=r"y1 = -1 must be > 0"):
        SphNumerics().resolve_dx(-1.0)


def test_jump_scene_maps_onto_the_1d_model() -> None:
    from reference.swe1d.jump import JumpScene

    case = case_from_dict(patched(BASE, bed={"shape": "smooth"}))
    js = case.jump_scene()
    assert js == JumpScene(y1=0.1, v1=4.0, tailwater=0.45, manning=0.01, length=6.0,
                           x_toe=1.0, g=9.81)
    smooth = load_case(SCENES / "smooth_f4.toml").jump_scene()
    assert smooth.tailwater is None and smooth.tailwater_depth == pytest.approx(0.5178908, 1e-6)
    with pytest.raises(InputError, match="flat bed, not shape = 'triangular'"):
        case_from_dict(BASE).jump_scene()
    with pytest.raises(InputError, match="not a weir"):
        case_from_dict(patched(BASE, bed={"shape": "smooth"},
                               control={"kind": "weir", "height": 0.3})).jump_scene()
    with pytest.raises(InputError, match="result of the run"):
        load_case(SCENES / "lopez2010.toml").jump_scene()


def _doc_blocks() -> list[str]:
    text = (Path(__file__).resolve().parents[2] / "docs" / "scenes.md").read_text()
    return re.findall(r"```toml\n(.*?)```", text, flags=re.S)[1:]  # [0] is the layout sketch


@pytest.mark.parametrize("i", range(len(_doc_blocks())))
def test_documented_examples_load(i: int) -> None:
    # complete files load as they are; fragments are merged onto the minimal inflow scene
    block = tomllib.loads(_doc_blocks()[i])
    if "name" not in block:
        base: dict[str, Any] = {"name": "doc", "channel": {"length": 5.0},
                                "inflow": {"y1": 0.1, "F1": 4.0}}
        if "reservoir" in block:
            base = {"name": "doc", "channel": {"length": 115.0}}
        block = {**base, **block}
    case_from_dict(block, source=f"docs/scenes.md block {i}")
