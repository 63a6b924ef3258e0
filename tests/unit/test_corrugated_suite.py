"""The corrugated-bed suite's pure parts: changes and their scatter, the verdicts (including
the inconclusive case), reading the published findings, the report plan, and the tables,
charts and HTML drawn from small fake results (no SPH run)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from reference.errors import InputError
from validation.datasets import Dataset, corrugated_bed_findings
from validation.report import json_ready, suite_plan
from validation.suites import corrugated as cs

# --- changes and verdicts --------------------------------------------------------------------

def test_relative_change_and_its_scatter() -> None:
    ch, sc = cs.relative_change(0.4, 0.02, 0.5, 0.01)
    assert ch == pytest.approx(-20.0)
    # 100 * 0.8 * hypot(0.05, 0.02)
    assert sc == pytest.approx(80.0 * math.hypot(0.05, 0.02))
    assert cs.relative_change(0.4, None, 0.5, None) == (pytest.approx(-20.0), 0.0)
    assert cs.relative_change(None, 0.1, 0.5, 0.1) == (None, None)
    assert cs.relative_change(0.4, 0.1, 0.0, 0.1) == (None, None)
    assert cs.relative_change(float("nan"), 0.1, 0.5, 0.1) == (None, None)


def test_absolute_change() -> None:
    d, s = cs.absolute_change(0.30, 0.03, 0.26, 0.04)
    assert d == pytest.approx(0.04)
    assert s == pytest.approx(0.05)
    assert cs.absolute_change(None, 0.1, 0.2, 0.1) == (None, None)


@pytest.mark.parametrize(("change", "scatter", "band", "expected"), [
    (-20.0, 3.0, (-25.0, -15.0), "agrees"),
    (-12.0, 4.0, (-25.0, -15.0), "agrees"),          # -12 - 4 reaches into the band
    (-8.0, 2.0, (-25.0, -15.0), "does not agree"),   # lower, but not by 15-25 %
    (+10.0, 2.0, (-25.0, -15.0), "does not agree"),  # the wrong way
    (-3.0, 5.0, (-25.0, -15.0), "inconclusive"),     # scatter larger than the difference
    (-3.0, 3.0, (-25.0, -15.0), "inconclusive"),     # equal counts as inconclusive
    (+5.0, 1.0, (0.0, math.inf), "agrees"),          # a direction only
    (-5.0, 1.0, (0.0, math.inf), "does not agree"),
    (None, 1.0, (0.0, math.inf), "inconclusive"),
])
def test_verdict(change: float | None, scatter: float, band: tuple[float, float],
                 expected: str) -> None:
    v, reason = cs.verdict(change, scatter, band)
    assert v == expected
    assert v in cs.VERDICTS and reason


def test_verdict_without_scatter_judges_the_value() -> None:
    assert cs.verdict(-20.0, None, (-25.0, -15.0))[0] == "agrees"
    assert cs.verdict(0.0, None, (-25.0, -15.0))[0] == "inconclusive"


def test_extreme_verdict() -> None:
    vals = {"smooth": (0.25, 0.02), "triangular": (0.27, 0.02), "sinusoidal": (0.40, 0.03)}
    assert cs.extreme_verdict(vals, "sinusoidal", highest=True)[0] == "agrees"
    assert cs.extreme_verdict(vals, "smooth", highest=False)[0] == "inconclusive"  # 0.27: close
    v, reason = cs.extreme_verdict(vals, "smooth", highest=True)
    assert v == "does not agree" and "sinusoidal" in reason
    wide = {"smooth": (0.25, 0.2), "sinusoidal": (0.30, 0.2)}
    assert cs.extreme_verdict(wide, "sinusoidal", highest=True)[0] == "inconclusive"
    assert cs.extreme_verdict({"smooth": (0.3, 0.1)}, "sinusoidal", True)[0] == "inconclusive"


# --- the published findings ------------------------------------------------------------------

@pytest.mark.parametrize(("text", "numbers"), [
    ("-20 (conjugate depth)", [-20.0]),
    ("about -20 at F1=12 (tailwater)", [-20.0]),
    ("about -50 (length about half)", [-50.0]),
    ("'appreciably smaller' (no number in abstract)", []),
    ("+6% energy dissipation rate", [6.0]),
    ("-35", [-35.0]),
    ("", []),
])
def test_published_numbers(text: str, numbers: list[float]) -> None:
    assert cs.published_numbers(text) == numbers


def test_findings_are_read_with_their_citations() -> None:
    d = corrugated_bed_findings()
    assert "ER02" in list(d["study"])
    assert any("Ead" in c and "Rajaratnam" in c for c in d.citation)
    r = cs.published_ranges(d)
    # IZ07, IZsec and MSH all say -20 %: one figure, read as -20 +- 5 points
    assert r["tailwater"]["band"] == [-25.0, -15.0]
    assert {v["study"] for v in r["tailwater"]["values"]} == {"IZ07", "IZsec", "MSH"}
    assert "ER02" in {v["study"] for v in r["tailwater"]["qualitative"]}
    # ER02, IZ07, IZsec -50; TOK, MSH -35: the studies' own range
    assert r["jump_length"]["band"] == [-50.0, -35.0]
    assert r["energy"]["band"][0] == 0.0 and math.isinf(r["energy"]["band"][1])
    # strip roughness (SIM) is not a corrugated bed: left out
    studies = {v["study"] for c in ("tailwater", "jump_length") for v in r[c]["values"]}
    assert "SIM" not in studies
    assert r["citation"] == list(d.citation)


def test_findings_without_numbers_are_an_error(tmp_path: Path) -> None:
    cols = {k: np.array(v) for k, v in {
        "study": ["X"], "bed_type": ["corrugated"], "status": ["abstract"],
        "tailwater_or_conjugate_depth_change_pct": ["smaller"],
        "jump_length_change_pct": ["-40"], "energy_dissipation_change": [""]}.items()}
    with pytest.raises(InputError, match="tailwater"):
        cs.published_ranges(Dataset("fake", ("fake",), cols))
    with pytest.raises(InputError, match="not found"):
        corrugated_bed_findings(tmp_path)


# --- the plan --------------------------------------------------------------------------------

def test_plan_has_the_corrugated_suite_after_sph_default() -> None:
    for name in ("quick", "full"):
        plan = {s.name: s for s in suite_plan(name)}
        s = plan["corrugated"]
        assert s.needs == ("sph_default",)
        assert list(plan).index("sph_default") < list(plan).index("corrugated")
        # the same resolution as sph_default, but all four beds with the mixing length over a
        # longer window: sph_default's smooth bed (the eddy closure) is not reused
        sd = plan["sph_default"].params
        assert sd["particles_per_y1"] == s.params["particles_per_y1"]
        assert sd["viscosity"] == "eddy" and s.params["viscosity"] == "mixing_length"
        assert not cs.params_match({"scene": "smooth_f4", "summary": {}, **sd}, s.params)
    quick = {s.name: s for s in suite_plan("quick")}["corrugated"].params
    full = {s.name: s for s in suite_plan("full")}["corrugated"].params
    assert quick == {"particles_per_y1": 5, "t_end": 6.0, "average": 3.0,
                     "viscosity": "mixing_length"}
    assert "ladder" not in quick
    assert full["particles_per_y1"] == 10 and full["t_end"] == 6.0 and full["average"] == 3.0
    assert 4.0 in full["ladder"]["F1"] and len(full["ladder"]["F1"]) >= 2


# --- fake results ----------------------------------------------------------------------------

def _fake_bed(bed: str, tailwater: float, jump: float, el: float, e2: float,
              area: float, source: str = "ran") -> dict:
    t = np.linspace(0.0, 3.0, 31)
    summary = {"tailwater": tailwater, "tailwater_std": 0.01, "y2": tailwater,
               "y2_std": 0.02, "EL_over_E1": el, "EL_over_E1_std": 0.02,
               "jump_length": jump, "jump_length_std": 0.05, "rise_length": jump,
               "rise_length_std": 0.05, "x_toe": 0.9, "x_toe_std": 0.1,
               "y1": 0.12, "y1_std": 0.01, "F1": 3.0, "F1_std": 0.3, "E1": 0.9, "E1_std": 0.05,
               "E2": e2, "E2_std": 0.005, "y2_belanger": 0.45, "EL_over_E1_belanger": 0.25,
               "steady": False, "mass_balance_error": 0.0, "wall_time_s": 100.0,
               "n_particles": 5000, "q": 0.396}
    series = {k: list(np.full(t.size, 0.1 if k == "y1" else 0.5)) for k in cs.SERIES_KEYS}
    series["t"] = list(t)
    series["E1"], series["E2"] = list(np.full(t.size, 0.9)), list(np.full(t.size, e2))
    x, y = np.linspace(0.01, 2.0, 20), np.linspace(0.01, 0.6, 6)
    om = np.sin(x)[None, :] * np.cos(y)[:, None] * 10.0
    om[-1, :5] = np.nan
    return {"bed": bed, "source": source, "summary": summary, "series": series,
            "vorticity": {"threshold": 6.2, "area_mean": area, "area_std": 0.002,
                          "x": list(x), "y": list(y), "vorticity": om.tolist()}}


def _fake_result(ladder: bool = False) -> dict:
    beds = {"smooth": _fake_bed("smooth", 0.50, 2.0, 0.25, 0.53, 0.05, "sph_default"),
            "triangular": _fake_bed("triangular", 0.40, 1.2, 0.30, 0.52, 0.06),
            "trapezoidal": _fake_bed("trapezoidal", 0.495, 1.95, 0.26, 0.525, 0.05),
            "sinusoidal": _fake_bed("sinusoidal", 0.41, 1.1, 0.35, 0.50, 0.08)}
    ranges = cs.published_ranges()
    rows = [{"bed": b, "F1_nominal": f, "F1": f - 0.8, "F1_std": 0.3,
             "EL_over_E1": 0.2 + 0.05 * f, "EL_over_E1_std": 0.05,
             "EL_over_E1_belanger": 0.1 + 0.06 * f} for f in (3.0, 4.0) for b in cs.BEDS]
    if ladder:
        rows.append({"bed": "sinusoidal", "F1_nominal": 6.0, "error": "sph: blew up"})
    return json_ready({"params": {"particles_per_y1": 5, "t_end": 3.0, "average": 1.0,
                                  "viscosity": "artificial", "ladder": None},
                       "beds": beds, "claims": cs.claim_rows(beds, ranges),
                       "paper_claims": cs.paper_claims(beds), "findings": ranges,
                       "ladder": rows if ladder else []})


def test_claim_rows_on_fake_beds() -> None:
    res = _fake_result()
    rows = {(r["bed"], r["claim"]): r for r in res["claims"]}
    assert len(rows) == 9
    tri = rows[("triangular", "tailwater")]
    assert tri["change"] == pytest.approx(-20.0)
    assert tri["verdict"] == "agrees"
    assert rows[("triangular", "jump_length")]["change"] == pytest.approx(-40.0)
    assert rows[("triangular", "jump_length")]["verdict"] == "agrees"
    # -1 % with a 2.5 % scatter: the difference is inside the scatter
    assert rows[("trapezoidal", "tailwater")]["verdict"] == "inconclusive"
    el = rows[("sinusoidal", "EL_over_E1")]
    assert el["change_abs"] == pytest.approx(0.10)
    assert el["verdict"] == "agrees"
    assert "IZ07" in tri["published"]


def test_claim_rows_with_a_failed_bed_and_without_smooth() -> None:
    res = _fake_result()
    beds = dict(res["beds"])
    beds["sinusoidal"] = {"bed": "sinusoidal", "error": "sph: density off"}
    rows = cs.claim_rows(beds, cs.published_ranges())
    bad = [r for r in rows if r["bed"] == "sinusoidal"]
    assert bad and all(r["verdict"] == "inconclusive" for r in bad)
    assert cs.claim_rows({"triangular": beds["triangular"]}, cs.published_ranges()) == []
    claims = cs.paper_claims(beds)
    assert all(c["verdict"] == "inconclusive" for c in claims)


def test_paper_claims_on_fake_beds() -> None:
    res = _fake_result()
    by = {c["source"]: c for c in res["paper_claims"]}
    assert by["Fig. 6 and Summary"]["verdict"] == "agrees"  # 0.35 vs at most 0.30
    assert by["Fig. 7"]["verdict"] == "agrees"  # E2 0.50 vs at least 0.52
    assert by["Fig. 8"]["verdict"] == "agrees"  # area 0.08 vs at most 0.06


def test_specific_energy_series() -> None:
    e1, e2 = cs.specific_energy_series({"y1": [0.1, None, -1.0], "y2": [0.5, 0.5, 0.5]},
                                       q=0.396, g=9.81)
    assert e1[0] == pytest.approx(0.1 + 0.396 ** 2 / (2 * 9.81 * 0.01))
    assert math.isnan(e1[1]) and math.isnan(e1[2])
    assert e2 == pytest.approx(np.full(3, 0.5 + 0.396 ** 2 / (2 * 9.81 * 0.25)))


def test_high_vorticity_threshold() -> None:
    # F1 = 4, y1 = 0.1 m: y2 = 0.5179 m, V1 = 3.962 m/s, V2 = 0.765 m/s
    v1 = 4.0 * math.sqrt(9.81 * 0.1)
    assert cs.high_vorticity_threshold(0.1, v1) == pytest.approx(6.17, abs=0.01)


def test_record_keeps_the_momentum_diagnostics() -> None:
    # a bed's record carries every summary quantity the report's SPH table shows, the
    # momentum depth and coefficient at the y2 section included, and drops the rest
    from types import SimpleNamespace

    flume = SimpleNamespace(g=9.81, toe=1.0, y1_eff=0.1, y2_belanger=0.518, dx=0.02)
    summary = {"q": 0.396, "y2": 0.45, "y2_std": 0.04, "y2_momentum": 0.51,
               "y2_momentum_std": 0.03, "beta2": 1.6, "beta2_std": 0.2, "M2": 1.6,
               "M2_std": 0.05, "h_out_internal": 0.3}
    series = {k: [0.1, 0.2] for k in cs.SERIES_KEYS}
    rec = cs._record("smooth", "smooth_f4", 4.0, flume, {}, summary, series, None, "ran")
    for k in ("y2", "y2_momentum", "beta2", "M2"):
        assert rec["summary"][k] == summary[k] and rec["summary"][f"{k}_std"] == summary[f"{k}_std"]
    assert "h_out_internal" not in rec["summary"]


def test_params_match() -> None:
    p = {"particles_per_y1": 5, "t_end": 3.0, "average": 1.0, "viscosity": "artificial"}
    sd = {"scene": "smooth_f4", "summary": {}, **p}
    assert cs.params_match(sd, p)
    assert not cs.params_match(sd | {"t_end": 4.0}, p)
    assert not cs.params_match(sd | {"viscosity": "sps"}, p)
    assert not cs.params_match(sd | {"error": "blew up"}, p)
    assert not cs.params_match(None, p)


def test_tables_charts_and_html(tmp_path: Path) -> None:
    res = _fake_result(ladder=True)
    paths, charts = cs.write_outputs(res, tmp_path)
    names = {p.name for p in paths}
    assert names == {"corrugated.csv", "corrugated_claims.csv", "corrugated_ladder.csv"}
    for p in charts.values():
        assert p.is_file() and p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert set(charts) == {"corrugated_ratios", "corrugated_energy",
                           "corrugated_energy_history", "corrugated_vorticity"}
    text = (tmp_path / "corrugated.csv").read_text()
    assert text.splitlines()[0].startswith("bed,source,tailwater,tailwater_std")
    assert len(text.splitlines()) == 5
    claims = (tmp_path / "corrugated_claims.csv").read_text()
    assert "inconclusive" in claims and "agrees" in claims
    page = "\n".join(cs.html_section(res, charts))
    for n in charts:
        assert f"src='{n}.png'" in page
    assert "Ead" in page and "Syamsuri" in page and "F1 ladder" in page
    assert "sph: blew up" in page
    # 5 per y1 is 1.8 particles across t_c = 0.36 y1: the page says its verdicts overstate
    assert "Coarse resolution: 1.8 particles across the corrugation depth" in page
    fine = dict(res, params=dict(res["params"], particles_per_y1=22))
    assert "Coarse resolution" not in "\n".join(cs.html_section(fine, charts))
    label, line = cs.markdown_line(res)
    assert "corrugated" in label and "triangular tailwater -20" in line


def test_bad_input_is_a_clear_error() -> None:
    with pytest.raises(InputError, match="must be one of"):
        cs.run_bed("wavy")
    with pytest.raises(InputError, match="average"):
        cs.run_bed("smooth", t_end=1.0, average=2.0)
    with pytest.raises(InputError, match="particles"):
        cs.run_bed("smooth", particles_per_y1=2.0)


def test_the_controller_starts_below_belanger_on_corrugated_beds_only() -> None:
    """A corrugated bed's controller starts from CORRUGATED_START_TAILWATER of Belanger's y2,
    the smooth bed's from Belanger's own; a result that started elsewhere is not reused as the
    smooth bed."""
    from validation.defaults import CORRUGATED_START_TAILWATER

    assert 0.0 < CORRUGATED_START_TAILWATER < 1.0
    assert cs.start_tailwater_for("smooth", CORRUGATED_START_TAILWATER) == 1.0
    assert (cs.start_tailwater_for("triangular", CORRUGATED_START_TAILWATER)
            == CORRUGATED_START_TAILWATER)
    _, fl = cs._flume("sinusoidal", 5, "mixing_length", start_tailwater=0.8)
    _, plain = cs._flume("sinusoidal", 5, "mixing_length")
    assert fl.tailwater_depth == pytest.approx(0.8 * plain.tailwater_depth, rel=1e-12)
    sd = {"scene": "smooth_f4", "summary": {}, "particles_per_y1": 5, "t_end": 6.0,
          "average": 3.0, "viscosity": "mixing_length"}
    same = {"particles_per_y1": 5, "t_end": 6.0, "average": 3.0, "viscosity": "mixing_length"}
    assert cs.params_match(sd, same | {"start_tailwater": 1.0})
    assert not cs.params_match(sd, same | {"start_tailwater": 0.8})
