"""The paper-configuration suite's pure parts on fake runs (no SPH): the runs it asks for,
the side-by-side rows and their changes, the paper's claims and both tables, the HTML and
report.md lines, and its place in the report plans."""

from __future__ import annotations

from pathlib import Path

import pytest
from test_corrugated_suite import _fake_bed, _fake_result

from validation.defaults import PAPER_CONFIGURATION
from validation.report import suite_plan
from validation.suites import corrugated as cs
from validation.suites import paper as ps

# the paper's configuration on fake beds: y2 / rise / E_L/E1 per bed
PAPER_BEDS = {"smooth": (0.50, 2.0, 0.40), "triangular": (0.35, 0.5, 0.55),
              "trapezoidal": (0.36, 0.7, 0.53), "sinusoidal": (0.31, 0.6, 0.488)}


@pytest.fixture
def result(monkeypatch: pytest.MonkeyPatch) -> dict:
    calls = []

    def fake_run_bed(bed: str, **kw: object) -> dict:
        calls.append((bed, kw))
        y2, rise, el = PAPER_BEDS[bed]
        rec = _fake_bed(bed, y2, rise, el, 0.5, 0.05)
        rec |= {"target_toe": 1.0, "total_wall_time_s": 10.0}
        return rec

    monkeypatch.setattr(cs, "run_bed", fake_run_bed)
    corrugated = _fake_result()
    corrugated["params"]["start_tailwater"] = 0.8
    res = ps.paper_configuration_suite(corrugated)
    res["calls"] = calls
    return res


def test_runs_every_bed_in_the_paper_configuration_at_the_suites_settings(result) -> None:
    calls = dict(result["calls"])
    assert list(calls) == list(cs.BEDS)
    for bed, kw in calls.items():
        assert {k: kw[k] for k in PAPER_CONFIGURATION} == PAPER_CONFIGURATION
        assert kw["particles_per_y1"] == 5 and kw["t_end"] == 3.0 and kw["average"] == 1.0
        # the corrugated suite's controller start: Belanger's on the smooth bed only
        assert kw["start_tailwater"] == (1.0 if bed == "smooth" else 0.8)
    assert result["params"]["boundary"] == "repulsive"


def test_side_by_side_changes_from_each_configurations_own_smooth_bed(result) -> None:
    rows = {(r["configuration"], r["bed"]): r for r in result["rows"]}
    assert len(rows) == 8
    tri = rows[("paper", "triangular")]
    assert tri["y2_change"] == pytest.approx(-30.0)
    assert tri["rise_change"] == pytest.approx(-75.0)
    assert tri["EL_change"] == pytest.approx(37.5)
    assert rows[("ours", "triangular")]["y2_change"] == pytest.approx(-20.0)  # 0.40 / 0.50
    assert rows[("paper", "smooth")]["y2_change"] is None
    # the laboratory verdicts of the paper's configuration: -30 % lies on the band's edge
    claims = {(r["bed"], r["claim"]): r for r in result["claims"]}
    assert claims[("sinusoidal", "tailwater")]["change"] == pytest.approx(-38.0)
    assert claims[("sinusoidal", "tailwater")]["verdict"] == "does not agree"


def test_the_papers_energy_gain_claim(result) -> None:
    # [0]: the sinusoidal bed dissipates most; [1]: by about 22 % (12-32 %)
    paper, ours = result["paper_claims"][1], result["ours_paper_claims"][1]
    assert paper["quantity"] == ours["quantity"] == "EL_over_E1"
    assert paper["change"] == pytest.approx(22.0) and paper["verdict"] == "agrees"
    # ours (fake): 0.35 / 0.25 = +40 %, its scatter (+-14 %) reaches into the band
    assert ours["change"] == pytest.approx(40.0) and ours["verdict"] == "agrees"
    far = dict(result["beds"])
    far["sinusoidal"] = _fake_bed("sinusoidal", 0.31, 0.6, 0.60, 0.5, 0.05)
    assert ps.paper_verdicts(far)[1]["verdict"] == "does not agree"  # +50 +- 8 %
    assert len(result["paper_claims"]) == 2


def test_tables_html_and_markdown(result, tmp_path: Path) -> None:
    paths = ps.write_outputs(result, tmp_path)
    assert {p.name for p in paths} == {"paper_configuration.csv",
                                       "paper_configuration_claims.csv"}
    text = (tmp_path / "paper_configuration.csv").read_text().splitlines()
    assert text[0].startswith("configuration,bed,tailwater,y2") and len(text) == 9
    claims = (tmp_path / "paper_configuration_claims.csv").read_text()
    assert "does not agree" in claims and "ours" in claims and "paper" in claims
    page = "\n".join(ps.html_section(result))
    assert "repulsive lines" in page and "MLS every 30 steps" in page
    assert page.count("<tr>") == 1 + 8 + 1 + 9 + 2
    label, line = ps.markdown_line(result)
    assert "paper" in label and "triangular paper y2 -30 %" in line


def test_a_failed_run_is_a_row_not_a_crash(result) -> None:
    beds = dict(result["beds"], trapezoidal={"bed": "trapezoidal", "error": "sph: blew up"})
    rows = ps.side_by_side(beds, beds)
    bad = [r for r in rows if r["bed"] == "trapezoidal"]
    assert all(r["error"] == "sph: blew up" for r in bad)
    page = "\n".join(ps.html_section(dict(result, rows=rows)))
    assert "failed: sph: blew up" in page


def test_the_full_report_has_the_section_after_the_corrugated_suite() -> None:
    full = {s.name: s for s in suite_plan("full")}
    s = full["paper_configuration"]
    assert s.needs == ("corrugated",)
    assert list(full).index("corrugated") < list(full).index("paper_configuration")
    assert s.params["configuration"] == PAPER_CONFIGURATION
    assert "paper_configuration" not in {s.name for s in suite_plan("quick")}
