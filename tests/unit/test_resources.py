"""Resource limits (:mod:`sph.engine.resources`): a run too large for the machine is refused up
front.

The estimates are checked against the particles the builders make for every shipped scene
and for the dam break; the refusal is checked for a tiny spacing (on the real machine and
under a set limit), through the Python API and the command line, without building arrays and
without leaving an output folder.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from reference.errors import InputError
from reference.scene import case_from_dict, load_case
from sph.engine import resources
from sph.engine.resources import BYTES_PER_PARTICLE, ENV_LIMIT, GIB, check_memory, memory_limit
from sph.scenarios.dambreak import DamBreak
from sph.scenarios.flume import Flume, flume_from_case
from sph.scenarios.reservoir import reservoir_from_case
from validation.cli import EXIT_ERROR, main

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
# estimate / built particles, measured for the shipped scenes: 1.000 (lopez2010) to 1.127
# (triangular_f4); the flume's water is a step to the tailwater at the toe where the built
# surface rises over the roller. The bounds: never below (an upper bound, so a refusal is
# never late) and at most 1.2 (it refuses no run that would fit by more than 20 %).
FACTOR_MAX = 1.2


def _setup(case):
    if case.scene.reservoir is not None:
        return reservoir_from_case(case)
    return flume_from_case(case)


@pytest.fixture(autouse=True)
def _no_env_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(ENV_LIMIT, raising=False)


@pytest.mark.parametrize("path", sorted(SCENES.glob("*.toml")), ids=lambda p: p.stem)
def test_the_estimate_bounds_the_built_particles_of_each_shipped_scene(path: Path) -> None:
    built = _setup(load_case(path))
    estimate = built.particle_estimate().total
    n = built.build().particles.n
    assert n <= estimate <= FACTOR_MAX * n, (n, estimate, estimate / n)


@pytest.mark.parametrize(("boundary", "dx"), [("dynamic", 0.05), ("dynamic", 0.0125),
                                              ("repulsive", 0.05)])
def test_the_dam_break_estimate_counts_its_particles(boundary: str, dx: float) -> None:
    scene = DamBreak(a=1.0, dx=dx, boundary=boundary)
    # the repulsive column is settled with its gate: the largest set the run holds
    n = scene.build(gate=boundary == "repulsive")[0].n
    estimate = scene.particle_estimate().total
    if boundary == "dynamic":
        assert estimate == n  # the lattice counts are exact
    else:  # lines: their end points, rounding of the spacing
        assert n <= estimate <= n * 1.01, (n, estimate)


def test_shipped_scenes_pass_the_check_on_this_machine() -> None:
    for path in sorted(SCENES.glob("*.toml")):
        _setup(load_case(path)).check_resources()  # no error: about 10 MB each


def _tiny(dx: float) -> dict:
    d = load_case(SCENES / "smooth_f4.toml").to_dict()
    d["numerics"]["sph"].pop("particles_per_y1", None)
    d["numerics"]["sph"]["dx"] = dx
    return d


def test_a_tiny_dx_is_refused_on_this_machine_with_the_estimate() -> None:
    # 1e-6 m: about 2e12 particles, some 800 TiB: more than any machine holds
    case = case_from_dict(_tiny(1e-6))
    with pytest.raises(InputError) as info:
        flume_from_case(case)
    msg = str(info.value)
    assert "\n" not in msg
    m = re.search(r"about ([0-9.e+]+) particles at dx = 1e-06 m would need about ([0-9.e+]+) "
                  r"GiB", msg)
    assert m, msg
    n, gib = float(m.group(1)), float(m.group(2))
    assert n > 1e12 and gib == pytest.approx(n * BYTES_PER_PARTICLE / GIB, rel=1e-2)  # 3 digits
    assert "use dx >=" in msg and "particles per y1" in msg and ENV_LIMIT in msg


def test_the_refusal_names_a_spacing_that_fits(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(ENV_LIMIT, "1G")
    case = case_from_dict(_tiny(5e-4))  # about 8e6 particles, 3.2 GiB
    with pytest.raises(InputError, match=r"more than the limit of 1 GiB") as info:
        flume_from_case(case)
    dx_fit = float(re.search(r"use dx >= ([0-9.e+-]+) m", str(info.value)).group(1))
    assert dx_fit > 5e-4
    # the suggested spacing passes, and 10 % finer does not (it is the limit, rounded up)
    flume_from_case(case_from_dict(_tiny(dx_fit)))
    with pytest.raises(InputError):
        flume_from_case(case_from_dict(_tiny(0.9 * dx_fit)))


def test_nothing_is_built_before_the_refusal(monkeypatch: pytest.MonkeyPatch) -> None:
    def built(*args, **kwargs):
        raise AssertionError("the flume was built before the resource check")

    monkeypatch.setattr(Flume, "initial_surface", built)
    monkeypatch.setattr("sph.scenarios.flume.polyline_walls", built)
    fl = Flume(y1=0.1, v1=4.0, dx=1e-6)
    with pytest.raises(InputError, match=r"SPH flume: about"):
        fl.build()


def test_the_reservoir_and_the_dam_break_are_refused_too(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(ENV_LIMIT, "100K")  # 240 particles
    with pytest.raises(InputError, match=r"lopez2010.*shorter reservoir"):
        reservoir_from_case(load_case(SCENES / "lopez2010.toml"))
    with pytest.raises(InputError, match=r"SPH dam break: about 1\.48e\+03 particles.*"
                                                  r"narrower column --a"):
        DamBreak(a=1.0, dx=0.05).build()
    monkeypatch.setenv(ENV_LIMIT, "1G")
    DamBreak(a=1.0, dx=0.05).build()


@pytest.mark.parametrize("argv", [
    ["run", str(SCENES / "smooth_f4.toml"), "--method", "sph"],
    ["run", str(SCENES / "lopez2010.toml"), "--method", "sph"],
    ["dambreak", "--dx", "0.01"],
    ["jump", "--y1", "0.1", "--froude", "4", "--method", "sph", "--dx", "0.001"],
])
def test_the_command_line_refuses_with_one_line_and_no_output(
        argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    def ran(*args, **kwargs):
        raise AssertionError("a simulation started")

    monkeypatch.setattr("sph.engine.simulation.Simulation.run", ran)
    monkeypatch.setenv(ENV_LIMIT, "1M")
    out = tmp_path / "out"
    full = [*argv, "--out", str(out)] if argv[0] != "jump" else argv
    assert main(full) == EXIT_ERROR
    err = capsys.readouterr().err
    assert err.startswith("hjump: error: ") and err.count("\n") == 1, err
    assert "particles" in err and "GiB" in err, err
    assert "use --dx >=" in err or "use dx >=" in err, err
    assert not out.exists()


@pytest.mark.parametrize(("text", "value"), [("8G", 8 * GIB), ("8GiB", 8 * GIB),
                                              ("1.5e9", 1.5e9), ("512m", 512 * 1024.0**2)])
def test_the_limit_can_be_set(monkeypatch: pytest.MonkeyPatch, text: str, value: float) -> None:
    monkeypatch.setenv(ENV_LIMIT, text)
    assert memory_limit()[0] == value


@pytest.mark.parametrize("text", ["lots", "-1G", "0", "nan", "inf", "G"])
def test_a_bad_limit_is_refused_naming_the_variable(monkeypatch: pytest.MonkeyPatch,
                                                    text: str) -> None:
    monkeypatch.setenv(ENV_LIMIT, text)
    with pytest.raises(InputError, match=rf"^{ENV_LIMIT} = .* must be a positive"):
        memory_limit()


def test_the_default_limit_is_half_the_available_memory() -> None:
    avail = resources.available_memory()
    assert avail > 0
    limit, origin = memory_limit()
    assert limit == pytest.approx(0.5 * avail, rel=0.2)  # MemAvailable moves between reads
    assert "50 % of the" in origin


def test_spacing_for_inverts_the_estimate() -> None:
    est = resources.ParticleEstimate(area=4.0e6, line=3.0e3, dx=0.01)
    d = est.spacing_for(1.0e6)
    k = d / est.dx
    assert est.area / k**2 + est.line / k == pytest.approx(1.0e6, rel=1e-12)
    assert math.isinf(est.spacing_for(0.0))
    check_memory(resources.ParticleEstimate(area=1.0, line=0.0, dx=1.0), "one particle")
