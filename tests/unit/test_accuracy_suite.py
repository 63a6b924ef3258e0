"""Suite 4 of the report (validation.suites.accuracy): SPH rows from (fake) flume results, the
1D ladder, the chart's data with missing peers, and the plan."""

from __future__ import annotations

import math

import pytest

from reference.hydraulics import belanger
from validation import report as rp
from validation.suites import accuracy as acc

BEL = belanger(0.1, 4.0 * math.sqrt(9.81 * 0.1))


def fake_sph(ppy: float, y2: float = 0.47, el: float = 0.26, wall: float = 140.0) -> dict:
    return {"particles_per_y1": ppy, "viscosity": "eddy", "t_end": 3.0,
            "summary": {"y2": y2, "y2_std": 0.03, "y2_belanger": 0.4576, "EL_over_E1": el,
                        "EL_over_E1_belanger": 0.258, "wall_time_s": wall,
                        "n_particles": 5302, "n_steps": 25130}}


def test_sph_row_errors():
    r = acc.sph_row(fake_sph(5.0), source="sph_default")
    assert r["status"] == "ok" and r["source"] == "sph_default" and r["resolution"] == 5.0
    assert r["y2_error"] == pytest.approx(0.47 / 0.4576 - 1.0)
    assert r["y2_error_nominal"] == pytest.approx(0.47 / BEL.y2 - 1.0)
    assert r["EL_error"] == pytest.approx(0.26 - 0.258)
    assert r["EL_error_nominal"] == pytest.approx(0.26 - BEL.EL_over_E1)
    f = acc.sph_row({"particles_per_y1": 20.0, "error": "sph: left the domain",
                     "wall_time_s": 3.0})
    assert f["status"] == "failed" and f["message"] == "sph: left the domain"


def test_swe1d_ladder_against_belanger():
    rows = acc.swe1d_ladder([50, 100])
    assert [r["resolution"] for r in rows] == [50, 100]
    for r in rows:
        assert r["status"] == "ok" and r["wall_time_s"] > 0
        # measured: -4.6e-6 at 50-1600 cells (the steady state's own tolerance, not the grid)
        assert abs(r["y2_error"]) < 1e-4 and abs(r["EL_error"]) < 1e-4


def test_suite_reuses_sph_default_and_names_missing_peers(tmp_path, monkeypatch):
    calls = []

    def run_sph(f1, ppy, t_end, average, threads=None, progress=None):
        calls.append((f1, ppy, t_end, average))
        return fake_sph(ppy, y2=0.48, wall=30.0)

    monkeypatch.setattr(acc, "peers_installed", lambda: {"clawpack": False, "pysph": False})
    res = acc.accuracy_suite([3.0, 5.0], 3.0, 1.0, cells=[50], clawpack_cells=[],
                             sph_default=fake_sph(5.0), run_sph=run_sph)
    assert calls == [(4.0, 3.0, 3.0, 1.0)]
    assert [(r["method"], r["resolution"], r["source"]) for r in res["rows"]] == [
        ("sph", 3.0, "ran"), ("sph", 5.0, "sph_default"), ("swe1d", 50, "ran")]
    res = rp.json_ready(res)
    d = acc.chart_data(res)
    assert d["missing"] == ["Clawpack: not installed", "PySPH: not installed"]
    sph = next(s for s in d["series"] if s["method"] == "sph")
    assert sph["wall"] == [30.0, 140.0] and sph["resolution"] == [3.0, 5.0]
    assert sph["nominal"]["y2_error"][1] == pytest.approx(abs(0.47 / BEL.y2 - 1.0))
    png = acc.plot_accuracy(res, tmp_path / "a.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    label, text = acc.headline(res)
    assert "PySPH: not installed" in text and "|" not in text
    assert "Clawpack: not installed" in "\n".join(acc.html_section(res, "a.png"))


def test_chart_data_floors_exact_answers_and_lists_failures():
    rows = [{"method": "clawpack", "resolution": 50, "status": "ok", "wall_time_s": 0.2,
             "y2_error": 0.0, "EL_error": -3e-7},
            {"method": "sph", "resolution": 20.0, "status": "failed", "message": "blew up"}]
    d = acc.chart_data({"rows": rows, "peers": {"clawpack": True, "pysph": True}})
    (claw,) = d["series"]
    assert claw["y2_error"] == [acc.ERROR_FLOOR] and claw["EL_error"] == [3e-7]
    assert d["floored"] and d["failed"] == [("sph", 20.0, "blew up")]
    assert d["missing"] == ["PySPH: installed, no flume case for it yet (not run)"]


def test_plan_quick_and_full():
    quick = {s.name: s for s in rp.suite_plan("quick")}
    q = quick["accuracy_speed"].params
    # quick: what sph_default computes plus one cheap point
    assert quick["sph_default"].params["particles_per_y1"] in q["particles_per_y1"]
    assert len(q["particles_per_y1"]) <= 2
    assert quick["accuracy_speed"].needs == ("sph_default",)
    full = {s.name: s for s in rp.suite_plan("full")}
    f = full["accuracy_speed"].params
    assert f["particles_per_y1"] == [5.0, 10.0, 20.0]  # 40 per y1 left out (days)
    assert full["sph_default"].params["particles_per_y1"] in f["particles_per_y1"]
    assert min(f["cells"]) == 50 and max(f["cells"]) == 1600
