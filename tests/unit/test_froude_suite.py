"""Suite 1 of the report (validation.suites.froude): the scene per F1, the rows and their
errors, the reuse of the SPH default case, the chart's data and the plan. Fake SPH results:
no SPH run here."""

from __future__ import annotations

import math

import pytest

from reference.errors import InputError
from reference.hydraulics import belanger
from validation import report as rp
from validation.suites import froude as fs

G = 9.81


def fake_sph(f1: float, ppy: float = 5.0, y1: float = 0.12, y2: float = 0.5,
             el: float = 0.3) -> dict:
    """A sph_default-shaped result: measured inflow y1 (q = 0.1 V1 kept), y2, E_L/E1."""
    q = 0.1 * f1 * math.sqrt(G * 0.1)
    b = belanger(y1, q / y1, G)
    return {"particles_per_y1": ppy, "dx": 0.1 / ppy, "t_end": 3.0, "average": 1.0,
            "viscosity": "eddy",
            "summary": {"y1": y1, "y1_std": 0.01, "F1": b.F1, "F1_std": 0.1, "y2": y2,
                        "y2_std": 0.02, "EL_over_E1": el, "EL_over_E1_std": 0.1,
                        "x_toe": 0.9, "x_toe_std": 0.1, "tailwater": 0.48,
                        "tailwater_std": 0.01, "target_toe": 1.0, "steady": False,
                        "n_particles": 5000, "n_steps": 25000, "wall_time_s": 140.0,
                        "y2_belanger": b.y2, "EL_over_E1_belanger": b.EL_over_E1}}


def fake_swe1d(f1: float) -> dict:
    b = belanger(0.1, f1 * math.sqrt(G * 0.1), G)
    return {"y2": b.y2 * (1 - 5e-6), "EL_over_E1": b.EL_over_E1 + 2e-6, "wall_time_s": 0.1}


def test_froude_case_sets_the_inflow_and_a_long_enough_channel():
    case = fs.froude_case(8.0)
    sc = case.scene
    assert sc.inflow.y1 == pytest.approx(0.1)
    assert sc.froude == pytest.approx(8.0, rel=1e-12)
    # y2 = 1.082 m at F1 = 8: 9.6 y2 = 10.4 m, rounded up
    assert case.to_dict()["channel"]["length"] == pytest.approx(11.0)
    assert sc.control.kind == "tailgate" and sc.control.target_toe == pytest.approx(1.0)
    # at F1 = 2 the scene's own 6 m stays
    assert fs.froude_case(2.0).to_dict()["channel"]["length"] == pytest.approx(6.0)
    # F1 = 4 is the scene itself, up to its name and the SPH default case's key
    base = fs.froude_case(4.0).to_dict()
    assert base["inflow"]["v1"] == pytest.approx(4.0 * math.sqrt(G * 0.1), rel=1e-12)


@pytest.mark.parametrize("bad", [1.0, 0.5, float("nan"), float("inf"), "4"])
def test_froude_case_refuses_bad_f1(bad):
    with pytest.raises(InputError, match="F1"):
        fs.froude_case(bad)


def test_row_errors_against_both_belanger_references():
    row = fs.froude_row(4.0, fake_sph(4.0), fake_swe1d(4.0))
    nominal = belanger(0.1, 4.0 * math.sqrt(G * 0.1), G)
    assert row["sph_status"] == "ok" and row["swe1d_status"] == "ok"
    assert row["y2_belanger"] == pytest.approx(nominal.y2)
    measured = row["y2_belanger_measured"]
    assert measured < nominal.y2  # a thicker measured jet has a lower F1, a lower y2
    assert row["sph_y2_error_measured"] == pytest.approx(0.5 / measured - 1.0)
    assert row["sph_y2_error_nominal"] == pytest.approx(0.5 / nominal.y2 - 1.0)
    assert row["sph_EL_error_nominal"] == pytest.approx(0.3 - nominal.EL_over_E1)
    assert row["sph_EL_error_measured"] == pytest.approx(
        0.3 - row["EL_over_E1_belanger_measured"])
    assert row["swe1d_y2_error"] == pytest.approx(-5e-6, rel=1e-6)
    assert row["swe1d_EL_error"] == pytest.approx(2e-6, rel=1e-6)
    assert row["sph_y2_std"] == 0.02 and row["n_particles"] == 5000


def test_failed_and_missing_runs_stay_in_the_table():
    row = fs.froude_row(8.0, {"particles_per_y1": 5.0, "error": "sph: density ... off",
                              "wall_time_s": 12.0}, {"error": "swe1d: depth ..."})
    assert row["sph_status"] == "failed" and row["sph_message"] == "sph: density ... off"
    assert row["sph_wall_time_s"] == 12.0 and row.get("sph_y2") is None
    assert row["swe1d_status"] == "failed" and row["swe1d_message"] == "swe1d: depth ..."
    assert fs.froude_row(6.0, None, None)["sph_status"] == "not run"


def test_a_jump_at_the_gate_is_flagged():
    sd = fake_sph(6.0)
    sd["summary"]["x_toe"] = 0.17  # measured at F1 = 6, 5 per y1, for a 1.0 m target
    row = fs.froude_row(6.0, sd, None)
    assert "drowned" in row["sph_note"] and "0.17 m" in row["sph_note"]
    assert "sph_note" not in fs.froude_row(6.0, fake_sph(6.0), None)  # toe 0.9 m
    assert "toe at the gate (0.17 m)" in fs.headline({"rows": [row], "particles_per_y1": 5})[1]


def test_suite_reuses_the_sph_default_point_at_the_same_resolution():
    calls = []

    def run_sph(f1, ppy, t_end, average, threads=None, progress=None):
        calls.append((f1, ppy, t_end, average))
        return fake_sph(f1, ppy)

    sd = fake_sph(4.0, 5.0)
    res = fs.froude_suite([2.0, 8.0], 5.0, {"2": 3.0, "8": 0.3}, {"2": 1.0, "8": 0.1},
                          sph_default=sd, run_sph=run_sph, run_swe1d=fake_swe1d)
    assert calls == [(2.0, 5.0, 3.0, 1.0), (8.0, 5.0, 0.3, 0.1)]
    assert [r["F1"] for r in res["rows"]] == [2.0, 4.0, 8.0]
    assert [r["sph_source"] for r in res["rows"]] == ["ran", "sph_default", "ran"]
    # another resolution: F1 = 4 runs (when asked for) and the default case is not used
    calls.clear()
    res = fs.froude_suite([4.0], 10.0, {"4": 4.0}, {"4": 1.5}, sph_default=sd,
                          run_sph=run_sph, run_swe1d=fake_swe1d)
    assert calls == [(4.0, 10.0, 4.0, 1.5)]
    assert [r["sph_source"] for r in res["rows"]] == ["ran"]
    assert not fs.reusable(sd | {"viscosity": "sps"}, 5.0)
    assert not fs.reusable(sd | {"viscosity": "artificial"}, 5.0)


def test_chart_data_and_chart(tmp_path):
    rows = [fs.froude_row(2.0, fake_sph(2.0, y1=0.1, y2=0.22, el=0.12), fake_swe1d(2.0)),
            fs.froude_row(8.0, {"error": "sph: blew up"}, fake_swe1d(8.0))]
    d = fs.chart_data(rows)
    assert d["sph"]["F1"] == [2.0] and d["sph"]["y2"] == [pytest.approx(2.2)]
    assert d["sph_failed"] == [(8.0, "sph: blew up")]
    short = fs.froude_row(6.0, fake_sph(6.0) | {"t_end": 0.3}, None)
    d2 = fs.chart_data([short])
    assert d2["sph"]["F1"] == [] and d2["sph_short"]["F1"] == [6.0]  # start-up, not a jump
    assert d["swe1d"]["F1"] == [2.0, 8.0]
    # Belanger's curve: y2/y1 = (sqrt(1 + 8 F1^2) - 1) / 2
    i = d["belanger"]["F1"].index(pytest.approx(4.0))
    assert d["belanger"]["y2"][i] == pytest.approx(0.5 * (math.sqrt(129.0) - 1.0))
    res = rp.json_ready({"rows": rows, "particles_per_y1": 5.0})
    png = fs.plot_froude_suite(res, tmp_path / "f.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    label, text = fs.headline(res)
    assert "F1 = 8: SPH failed (sph: blew up)" in text and "|" not in text
    page = "\n".join(fs.html_section(res, "f.png"))
    assert "sph: blew up" in page and "<img src='f.png'" in page


def test_plan_quick_and_full():
    for name, froudes, ppy in (("quick", [2.0, 8.0], 5.0), ("full", [2.0, 4.0, 6.0, 8.0],
                                                            10.0)):
        plan = {s.name: s for s in rp.suite_plan(name)}
        s = plan["froude_sph"]
        assert s.params["froudes"] == froudes and s.params["particles_per_y1"] == ppy
        assert s.needs == ("sph_default",)
        # the F1 = 4 point is reused only if sph_default runs at the suite's resolution
        assert plan["sph_default"].params["particles_per_y1"] == ppy
        assert set(s.params["t_end"]) >= {f"{f:g}" for f in froudes if f != 4.0}
        names = list(plan)
        assert names.index("sph_default") < names.index("froude_sph")


def test_report_runs_both_suites_from_the_plan(monkeypatch):
    """The plan's wiring (parameters, needs, the reuse of sph_default) with fake runners."""
    from validation.suites import accuracy as acc

    ran = []

    def run_sph(f1, ppy, t_end, average, threads=None, progress=None):
        ran.append((f1, ppy))
        return fake_sph(f1, ppy) | {"t_end": t_end, "average": average}

    monkeypatch.setattr(rp, "sph_default", lambda **kw: fake_sph(4.0, kw["particles_per_y1"]))
    monkeypatch.setattr(fs, "run_sph_point", run_sph)
    monkeypatch.setattr(fs, "run_swe1d_point", fake_swe1d)
    monkeypatch.setattr(acc, "swe1d_ladder", lambda cells: [])
    monkeypatch.setattr(acc, "clawpack_ladder", lambda cells: [])
    monkeypatch.setattr(rp.suite, "warm_up", lambda: None)
    data = rp.run_suites("quick", names=["froude_sph", "accuracy_speed"])
    assert list(data["suite_runs"]) == ["sph_default", "froude_sph", "accuracy_speed"]
    assert sorted(ran) == [(2.0, 5.0), (4.0, 3.0), (8.0, 5.0)]  # F1 = 4 at 5 per y1 reused
    rows = data["froude_sph"]["rows"]
    assert [(r["F1"], r["sph_source"], r["t_end"]) for r in rows] == [
        (2.0, "ran", 3.0), (4.0, "sph_default", 3.0), (8.0, "ran", 0.3)]
    assert data["suite_runs"]["froude_sph"]["params"]["needs"] == {
        "sph_default": data["suite_runs"]["sph_default"]["key"]}


@pytest.mark.parametrize("exc, words", [
    ("health", "density of particle 7 is 30 % off"),
    ("measure", "drowned at the gate")])
def test_a_failed_run_is_a_failed_point(monkeypatch, exc, words):
    import sph.scenarios.flume
    from sph.engine.simulation import SimulationError

    def boom(*a, **k):
        if exc == "health":
            raise SimulationError("sph: density of particle 7 is 30 % off rho0")
        # measured at F1 = 8, 5 per y1, 3 s: summarise's Belanger of a subcritical inflow
        raise InputError("no jump: inflow is subcritical (F1 = 0.79495 <= 1)")

    monkeypatch.setattr(sph.scenarios.flume, "run_flume", boom)
    res = fs.run_sph_point(8.0, 5.0, 3.0, 1.0)
    assert words in res["error"] and res["wall_time_s"] >= 0.0 and "summary" not in res
    row = fs.froude_row(8.0, res, None)
    assert row["sph_status"] == "failed" and words in row["sph_message"]
