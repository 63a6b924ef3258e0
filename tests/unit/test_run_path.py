"""One run path for the SPH flume: the CLI, the report's default case and the suites all
reach ``validation.run_scene.run_sph_flume`` with their settings in the case's
``[numerics.sph]``, checked by the scene's own rules."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import validation.run_scene as rs
from reference.errors import InputError, SolverError
from reference.scene import load_case
from sph.engine.simulation import SimulationError
from validation import report
from validation.suites import corrugated as corrugated_suite
from validation.suites import froude as froude_suite

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"


def test_with_sph_numerics_replaces_the_spacing_rule():
    case = load_case(SCENES / "smooth_f4.toml")
    five = rs.with_sph_numerics(case, particles_per_y1=5, stop="fixed")
    assert five.sph.particles_per_y1 == 5 and five.sph.dx is None
    assert five.sph.resolve_dx(five.scene.y1) == five.scene.y1 / 5
    by_dx = rs.with_sph_numerics(five, dx=0.02)
    assert by_dx.sph.dx == 0.02 and by_dx.sph.particles_per_y1 is None
    assert five.key() != case.key()  # the key names the numerics that ran


def test_suite_settings_pass_the_scene_checks():
    # 3 per y1 is 2.2 particles per wavelength of the corrugated beds: the scene file's rule
    with pytest.raises(InputError, match="too coarse for \\[bed\\] wavelength"):
        corrugated_suite.run_bed("triangular", particles_per_y1=3, t_end=0.2, average=0.1)
    with pytest.raises(InputError, match="average"):
        rs.with_sph_numerics(load_case(SCENES / "smooth_f4.toml"), t_end=1.0, average=2.0)


def test_a_stopped_run_is_a_solver_error(monkeypatch):
    def blow_up(*a: Any, **k: Any) -> None:
        raise SimulationError("sph: NaN/inf in particle 7 (test)")

    monkeypatch.setattr("sph.scenarios.flume.run_flume", blow_up)
    case = rs.with_sph_numerics(load_case(SCENES / "smooth_f4.toml"), particles_per_y1=3,
                                t_end=0.1, average=0.05, stop="fixed")
    with pytest.raises(SolverError, match="NaN/inf in particle 7"):
        rs.run_sph_flume(case)


@pytest.mark.parametrize("caller", ["sph_default", "froude_point", "corrugated_bed"])
def test_every_suite_runs_through_the_one_path(monkeypatch, caller):
    seen: list[Any] = []

    def fake(case: Any, flume: Any = None, **kw: Any) -> None:
        seen.append((case, flume, kw))
        raise SolverError("stopped by the test")

    monkeypatch.setattr(rs, "run_sph_flume", fake)
    if caller == "sph_default":
        res = report.sph_default(particles_per_y1=4, t_end=0.3, average=0.1, threads=1)
    elif caller == "froude_point":
        res = froude_suite.run_sph_point(3.0, 4, 0.3, 0.1, threads=1)
    else:
        res = corrugated_suite.run_bed("sinusoidal", 5, t_end=0.3, average=0.1,
                                       viscosity="mixing_length", f1=3.0, fields=False,
                                       threads=1)
    assert res["error"] == "stopped by the test"
    (case, flume, _), = seen
    num = case.sph
    assert (num.t_end, num.average, num.threads, num.stop) == (0.3, 0.1, 1, "fixed")
    assert flume.dx == pytest.approx(case.scene.y1 / num.particles_per_y1)
    if caller == "corrugated_bed":  # what the scene does not hold is the flume's
        assert num.viscosity == "mixing_length"
        assert flume.v1 == pytest.approx(3.0 * (9.81 * case.scene.y1) ** 0.5, rel=1e-3)
        assert flume.tailwater == pytest.approx(0.8 * flume.y2_belanger)
