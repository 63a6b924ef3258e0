"""``hjump run SCENE.toml`` and ``hjump jump --method sph``: contract, files, errors."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import pytest

from validation.cli import main

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
JUMP_KEYS = {"method", "y1", "v1", "F1", "q", "y2", "y2_belanger", "x_toe", "E1", "E2",
             "EL_over_E1", "wall_time_s"}
SPH_KEYS = JUMP_KEYS | {"bed", "n_particles", "n_steps", "tailwater", "mass_balance_error"}


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def _tiny_scene(tmp_path: Path, bed: str = "smooth") -> Path:
    """An example scene at 4 particles per y1 and 0.12 s: the mechanics, not the accuracy."""
    text = (SCENES / f"{bed}_f4.toml").read_text(encoding="utf-8")
    text = text.replace("particles_per_y1 = 10.0", "particles_per_y1 = 4.0\nt_end = 0.12\n"
                        "average = 0.06\nthreads = 1")
    text = text.replace('viscosity = "sps"', 'viscosity = "artificial"')
    path = tmp_path / f"{bed}_tiny.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("method", ["belanger", "swe1d"])
def test_run_reference_methods(capsys, method):
    res = _json(capsys, ["run", str(SCENES / "smooth_f4.toml"), "--method", method, "--json"])
    assert JUMP_KEYS <= set(res)
    assert res["method"] == method and res["bed"] == "smooth"
    # F1 = 4 at y1 = 0.1 m: y2 = 0.517891 m (Belanger); the 1D model's steady jump on a
    # frictionless bed reproduces it to its steady-state tolerance (docs/swe1d.md: < 5e-6)
    assert res["y2"] == pytest.approx(0.517891, rel=1e-5)


def test_run_swe1d_refuses_corrugated_bed(capsys):
    assert main(["run", str(SCENES / "triangular_f4.toml"), "--method", "swe1d"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "flat bed" in err and "Traceback" not in err


def test_run_bad_scene_is_one_line(capsys, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[channel]\nlength = -1\n[inflow]\ny1 = 0.1\nF1 = 4\n',
                   encoding="utf-8")
    assert main(["run", str(bad), "--method", "belanger"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "[channel] length" in err


def test_run_sph_contract_and_files(capsys, tmp_path):
    out = tmp_path / "out"
    res = _json(capsys, ["run", str(_tiny_scene(tmp_path)), "--method", "sph", "--out",
                         str(out), "--json"])
    assert SPH_KEYS <= set(res)
    for key in ("y1", "y2", "x_toe", "EL_over_E1", "tailwater", "E1", "E2", "F1"):
        assert f"{key}_std" in res, key
    # particles are conserved by the recycling: the bookkeeping error is exactly zero
    assert res["mass_balance_error"] == 0.0
    assert res["n_particles"] > 1000 and res["n_steps"] > 100
    # the energy figures are consistent with each other (E1 - E2 equals the loss)
    if res["E1"] is not None and res["E2"] is not None:
        assert res["EL_over_E1"] == pytest.approx(1.0 - res["E2"] / res["E1"], abs=0.05)
    for name in ("summary_sph.json", "series.csv", "profile.csv", "fields.nc", "jump.png",
                 "particles.pvd"):
        assert (out / name).is_file(), name
    rows = list(csv.DictReader((out / "series.csv").open(encoding="utf-8")))
    assert len(rows) >= 5 and {"t", "x_toe", "y2", "tailwater"} <= set(rows[0])
    from scipy.io import netcdf_file

    with netcdf_file(out / "fields.nc", "r", mmap=False) as nc:
        om = nc.variables["vorticity"][:]
        assert om.shape == (nc.variables["y"].shape[0], nc.variables["x"].shape[0])
        assert math.isfinite(float(om.max()))


def test_jump_sph_refuses_swe1d_options(capsys):
    assert main(["jump", "--y1", "0.1", "--froude", "4", "--method", "sph", "--manning",
                 "0.01"]) == 2
    assert "--manning is for --method swe1d" in capsys.readouterr().err
    assert main(["jump", "--y1", "0.1", "--froude", "4", "--bed", "triangular"]) == 2
    assert "needs --method sph" in capsys.readouterr().err


def test_run_sph_stops_at_a_fixed_time_or_says_why_it_stopped(capsys, tmp_path):
    from sph.measurement.stopping import FIXED, NOT_SETTLED

    scene = str(_tiny_scene(tmp_path))
    res = _json(capsys, ["run", scene, "--stop", "fixed", "--t-end", "0.1", "--json"])
    assert res["stop_reason"] == FIXED and res["t_end"] == pytest.approx(0.1)
    assert res["average_window_s"] == pytest.approx(0.06)
    # the default stops when steady; 0.12 s cannot settle (the tailgate has not started), so
    # it averages the scene's last 0.06 s as a fixed run would, and says so
    res = _json(capsys, ["run", scene, "--method", "sph", "--json"])
    assert res["stop_reason"] == NOT_SETTLED and res["t_end"] == pytest.approx(0.12)
    assert res["average_window_s"] == pytest.approx(0.06, abs=0.01)


@pytest.mark.parametrize("argv, message", [
    (["run", str(SCENES / "smooth_f4.toml"), "--method", "swe1d", "--t-end", "1"],
     "--t-end and --stop are for --method sph"),
    (["jump", "--y1", "0.1", "--froude", "4", "--stop", "fixed"], "--stop needs --method sph"),
    (["run", str(SCENES / "smooth_f4.toml"), "--t-end", "nan"], "--t-end"),
    (["run", str(SCENES / "smooth_f4.toml"), "--t-end", "-1"], "--t-end"),
])
def test_stop_options_are_checked_in_one_line(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err and "Traceback" not in err


def test_a_cap_shorter_than_the_scene_average_is_refused(capsys, tmp_path):
    assert main(["run", str(_tiny_scene(tmp_path)), "--t-end", "0.05"]) == 2
    err = capsys.readouterr().err
    assert "average = 0.06 s must be <= t_end = 0.05 s" in err


def test_run_without_method_takes_the_cheapest_that_represents_the_scene(capsys,
                                                                          monkeypatch):
    """No --method: the 1D model for a flat-bed scene, SPH where the 1D model refuses the scene
    (a corrugated bed) or where an SPH-only option is given; stderr says which, and why."""
    assert main(["run", str(SCENES / "smooth_f4.toml"), "--json"]) == 0
    got = capsys.readouterr()
    assert json.loads(got.out)["method"] == "swe1d"
    assert got.err.startswith("hjump run: --method swe1d (the cheapest")
    # a corrugated bed: the method the run gets (the run itself replaced: minutes of SPH)
    import validation.run_scene as rs

    monkeypatch.setattr(rs, "run_case", lambda case, method, **kw: {"method": method})
    assert main(["run", str(SCENES / "triangular_f4.toml"), "--json"]) == 0
    got = capsys.readouterr()
    assert json.loads(got.out) == {"method": "sph"}
    assert got.err.startswith("hjump run: --method sph (the 1D model cannot represent the "
                              "scene: ") and "flat bed" in got.err
    # an SPH-only option picks SPH without a word: the one line is the option's own error
    assert main(["run", str(SCENES / "smooth_f4.toml"), "--t-end", "-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--t-end" in err


def test_run_swe1d_writes_its_profile(tmp_path, capsys):
    """``--method swe1d --out D``: profile.csv (one row a cell) and profile.png beside the
    summary; the profile is supercritical upstream of the jump and subcritical past it, and
    ten cells or more from the jump its discharge is the inflow's (measured 2e-7 there; the
    captured shock's own cells deviate by up to 40 %, docs/swe1d.md)."""
    out = tmp_path / "d"
    res = _json(capsys, ["run", str(SCENES / "smooth_f4.toml"), "--method", "swe1d", "--out",
                         str(out), "--json"])
    with open(out / "profile.csv", newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == res["cells"]
    x = [float(r["x_m"]) for r in rows]
    assert all(b > a for a, b in zip(x[:-1], x[1:], strict=True))
    dx = x[1] - x[0]
    for r in rows:
        h, q = float(r["depth_m"]), float(r["q_m2_s"])
        assert float(r["surface_m"]) == pytest.approx(float(r["bed_m"]) + h)
        assert float(r["u_m_s"]) == pytest.approx(q / h)
        assert float(r["froude"]) == pytest.approx(abs(q / h) / math.sqrt(9.81 * h), rel=1e-6)
        if abs(float(r["x_m"]) - res["x_toe"]) > 10 * dx:
            assert q == pytest.approx(res["q"], rel=1e-5)
    up = [float(r["froude"]) for r in rows if float(r["x_m"]) < res["x_toe"] - 0.1]
    down = [float(r["froude"]) for r in rows if float(r["x_m"]) > res["x_toe"] + 0.1]
    assert up and down and min(up) > 1.0 and max(down) < 1.0
    assert (out / "profile.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((out / "summary_swe1d.json").read_text())["y2"] == res["y2"]


def test_run_the_papers_configuration(capsys, tmp_path):
    """A paper_<bed>_f4.toml scene runs through ``hjump run`` with its repulsive bed and gate,
    SPS and MLS (at 5 particles per y1, the fewest the wavelength allows, and 0.12 s), and
    says so in its summary."""
    text = (SCENES / "paper_triangular_f4.toml").read_text(encoding="utf-8")
    text = text.replace("particles_per_y1 = 10.0", "particles_per_y1 = 5.0\nt_end = 0.12\n"
                        "average = 0.06\nthreads = 1\nstop = \"fixed\"")
    path = tmp_path / "paper_tiny.toml"
    path.write_text(text, encoding="utf-8")
    res = _json(capsys, ["run", str(path), "--method", "sph", "--json"])
    s = res["summary"] if "summary" in res else res
    assert s["boundary"] == "repulsive" and s["mls_every"] == 30 and s["viscosity"] == "sps"
    assert 0.5 < s["standoff_tailwater_dx"] < s["standoff_y1_dx"] < 2.6
    assert abs(s["mass_balance_error"]) < 1e-12  # no particle lost (round-off of the sums)
