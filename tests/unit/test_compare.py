"""``hjump compare``: one scene with several methods, differences from the references."""

from __future__ import annotations

import csv
import json
import tomllib
from pathlib import Path

import pytest

from reference.errors import InputError
from reference.hydraulics import belanger, jump_length
from reference.scene import case_from_dict
from validation.cli import main
from validation.compare import compare_case, format_compare, parse_methods, reference_values
from validation.run_scene import run_case

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
CELLS = 60  # a coarse 1D grid: the comparison's mechanics, in well under a second


def _small_dict() -> dict:
    with open(SCENES / "smooth_f4.toml", "rb") as fh:
        d = tomllib.load(fh)
    d["numerics"]["swe1d"]["cells"] = CELLS
    return d


def _small_scene(tmp_path: Path) -> Path:
    text = (SCENES / "smooth_f4.toml").read_text(encoding="utf-8")
    assert "cells = 400" in text
    path = tmp_path / "smooth_small.toml"
    path.write_text(text.replace("cells = 400", f"cells = {CELLS}"), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def comparison():
    case = case_from_dict(_small_dict())
    return case, compare_case(case, ["belanger", "swe1d"])


def test_parse_methods():
    assert parse_methods(None) == ["belanger", "swe1d", "sph"]
    assert parse_methods("swe1d, belanger") == ["swe1d", "belanger"]  # order kept
    for bad in ("belanger,foo", "swe1d,swe1d", ","):
        with pytest.raises(InputError):
            parse_methods(bad)


def test_differences_match_separate_runs(comparison):
    case, res = comparison
    assert list(res["methods"]) == ["belanger", "swe1d"] and res["reference"] == "belanger"
    # the same case run on its own gives the same answer (the 1D model is deterministic)
    alone = run_case(case, "swe1d")
    got = res["methods"]["swe1d"]
    for key in ("y2", "x_toe", "EL_over_E1", "tailwater"):
        assert got[key] == pytest.approx(alone[key], rel=1e-12), key
    b = belanger(case.scene.y1, case.scene.v1, case.scene.fluid.g)
    d = res["differences"]["swe1d"]
    assert d["y2"]["abs"] == pytest.approx(got["y2"] - b.y2, rel=1e-12)
    assert d["y2"]["rel"] == pytest.approx((got["y2"] - b.y2) / b.y2, rel=1e-12)
    assert d["EL_over_E1"]["rel"] == pytest.approx(got["EL_over_E1"] / b.EL_over_E1 - 1.0,
                                                   rel=1e-9)
    assert d["x_toe"]["abs"] == pytest.approx(got["x_toe"] - case.scene.control.target_toe,
                                              rel=1e-12)
    assert "jump_length" not in d  # the 1D model captures a sharp shock: no length
    # docs/swe1d.md: steady y2 within 5e-6 of Belanger on a frictionless bed (4.8e-6 measured
    # at 60 cells)
    assert abs(d["y2"]["rel"]) < 1e-5
    # Belanger against itself: exactly zero, a check of the bookkeeping
    assert all(v["abs"] == 0.0 for v in res["differences"]["belanger"].values())


def test_reference_values(comparison):
    case, res = comparison
    refs = res["reference_values"]
    assert refs == reference_values(case)
    assert refs["jump_length"]["value"] == pytest.approx(float(jump_length(0.1, 4.0)))
    assert refs["x_toe"]["value"] == case.scene.control.target_toe
    assert "Belanger" in refs["y2"]["source"] and "Silvester" in refs["jump_length"]["source"]


def test_table(comparison):
    _, res = comparison
    text = format_compare(res)
    lines = text.splitlines()
    assert "belanger" in lines[1] and "swe1d" in lines[1] and "reference" in lines[1]
    y2_row = next(ln for ln in lines if ln.startswith("downstream depth y2"))
    assert f"{res['methods']['swe1d']['y2']:.4f}" in y2_row
    diff_row = next(ln for ln in lines if ln.startswith("downstream depth y2 vs ref"))
    assert f"{100 * res['differences']['swe1d']['y2']['rel']:+.3g} %" in diff_row
    assert "failed" not in text


def test_table_shows_sph_spread():
    """An SPH answer's `_std` keys appear as +- (synthetic numbers: only the formatting)."""
    res = {"scene": "s", "reference": "belanger", "reference_values": {},
           "differences": {},
           "methods": {"sph": {"y2": 0.525, "y2_std": 0.012, "x_toe": 1.07, "x_toe_std": 0.0}}}
    row = next(ln for ln in format_compare(res).splitlines() if ln.startswith("downstream"))
    assert "0.5250 +- 0.0120" in row
    toe = next(ln for ln in format_compare(res).splitlines() if ln.startswith("toe"))
    assert "+-" not in toe  # a zero spread is not shown


def test_cli_json_has_run_keys(capsys, tmp_path):
    scene = _small_scene(tmp_path)
    assert main(["compare", str(scene), "--methods", "belanger,swe1d", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res) >= {"methods", "reference", "differences"}
    for m in ("belanger", "swe1d"):
        assert main(["run", str(scene), "--method", m, "--json"]) == 0
        run = json.loads(capsys.readouterr().out)
        assert set(res["methods"][m]) == set(run), m  # the keys of `hjump run --json`


def test_cli_out_files(capsys, tmp_path):
    out = tmp_path / "cmp"
    assert main(["compare", str(_small_scene(tmp_path)), "--methods", "swe1d,belanger",
                 "--out", str(out)]) == 0
    assert "swe1d" in capsys.readouterr().out
    for m in ("belanger", "swe1d"):
        assert (out / m / f"summary_{m}.json").is_file()
    saved = json.loads((out / "compare.json").read_text(encoding="utf-8"))
    assert list(saved["methods"]) == ["swe1d", "belanger"]
    rows = list(csv.DictReader((out / "compare.csv").open(encoding="utf-8")))
    assert [r["method"] for r in rows] == ["swe1d", "belanger", "reference"]
    assert float(rows[0]["y2"]) == pytest.approx(saved["methods"]["swe1d"]["y2"], rel=1e-7)


def test_refused_method_is_recorded(capsys):
    # the 1D model has a flat bed: it refuses the triangular one; Belanger still answers
    assert main(["compare", str(SCENES / "triangular_f4.toml"), "--methods",
                 "belanger,swe1d", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res["methods"]["swe1d"]) == {"error"}
    assert "flat bed" in res["methods"]["swe1d"]["error"]
    assert "swe1d" not in res["differences"] and "y2" in res["methods"]["belanger"]
    assert main(["compare", str(SCENES / "triangular_f4.toml"), "--methods",
                 "belanger,swe1d"]) == 0
    text = capsys.readouterr().out
    assert "failed" in text and "swe1d failed:" in text


def test_all_failed_exits_2(capsys):
    # the reservoir case has no prescribed inflow: neither Belanger nor the 1D model runs it
    assert main(["compare", str(SCENES / "lopez2010.toml"), "--methods",
                 "belanger,swe1d"]) == 2
    cap = capsys.readouterr()
    assert "belanger failed:" in cap.out and "swe1d failed:" in cap.out
    assert cap.err.count("\n") == 1 and "every method failed" in cap.err


def test_unknown_method_one_line(capsys):
    assert main(["compare", str(SCENES / "smooth_f4.toml"), "--methods", "belanger,foo"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'foo'" in err and "Traceback" not in err
