"""The report end to end (quick sizes): every file is written, JSON is finite, HTML links work,
the stability maps show where each method fails, report.md has a line per suite, the SPH
default case, the comparison and the Lopez case carry their numbers and references, and a
second report reuses every cached suite.

The quick report at its real sizes takes minutes (README), so the tests that build it are
marked ``report`` and deselected by default (``pytest -m report`` runs them); the default run
has its plan end to end at tiny sizes (test_report_tiny.py). The cache and option tests at the
end run by default."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import re
import shutil
import time
from pathlib import Path
from typing import Any

import pytest

from validation import report as rp
from validation.cli import main
from validation.datasets import lopez2010_table1
from validation.defaults import FLUME_VISCOSITY

_BUILT: dict[str, Any] = {}


def _run(argv: list[str]) -> tuple[int, list[str]]:
    """Run ``hjump``; its exit status and the paths it printed (the suites' ``[report]``
    start and end lines left out)."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(argv)
    return rc, [ln for ln in buf.getvalue().splitlines() if not ln.startswith("[report] ")]


def quick_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[str]]:
    """Build the quick report once per test session (the browser test opens the same one):
    its folder and the paths ``hjump report`` printed."""
    if "out" not in _BUILT:
        out = tmp_path_factory.mktemp("quick_report")
        t0 = time.perf_counter()
        rc, listed = _run(["report", "--out", str(out), "--suite", "quick"])
        assert rc == 0
        # not asserted (no wall-clock thresholds): printed for the CI log, -s shows it
        print(f"\nquick report built in {time.perf_counter() - t0:.1f} s")
        _BUILT.update(out=out, listed=listed)
    return _BUILT["out"], _BUILT["listed"]


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[str]]:
    return quick_report(tmp_path_factory)


@pytest.fixture(scope="module")
def data(report) -> dict[str, Any]:
    return json.loads((report[0] / "report.json").read_text())  # allow_nan=False on write


@pytest.mark.report
def test_report_quick(report, data):
    out, listed = report
    assert listed[-1].endswith("report.html")  # the page to open, last
    for p in listed:
        assert Path(p).is_relative_to(out) and Path(p).stat().st_size > 0
    dc = data["default_case"]
    # the default case: 1D y2 at Belanger's within the verification tolerance (1e-4)
    assert abs(dc["swe1d"]["y2"] / dc["belanger"]["y2"] - 1) < 1e-4
    assert dc["swe1d"]["wall_time_s"] > 0 and dc["belanger"]["wall_time_s"] >= 0
    # the failure map contains both outcomes: the report shows where the scheme fails
    statuses = {r["status"] for r in data["courant_map"]}
    assert "steady" in statuses and "failed" in statuses
    page = (out / "report.html").read_text()
    for img in re.findall(r"src='([^']+)'", page):
        assert (out / img).exists()
    with (out / "froude_sweep.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [float(r["F1"]) for r in rows] == [2.0, 4.0, 6.0, 8.0]
    # a fresh folder: every suite ran, none came from a cache, each stored its result
    runs = data["suite_runs"]
    assert set(runs) >= {"sph_default", "compare_default", "lopez", "default_case"}
    assert not any(r["cached"] for r in runs.values())
    for name, r in runs.items():
        assert (out / "cache" / r["cache_file"]).exists(), name
        assert r["cache_file"] == f"{name}-{r['key']}.json"
    # the footer: software and machine
    env = data["environment"]
    assert set(env["versions"]) >= {"python", "numpy", "numba", "scipy", "matplotlib",
                                    "meshio", "dask"}
    assert env["machine"]["cpu_count"] >= 1
    assert "os.cpu_count()" in page and f"numba {env['versions']['numba']}" in page


@pytest.mark.report
def test_sph_default(report, data):
    out, _ = report
    sd = data["sph_default"]
    assert "error" not in sd, sd.get("error")
    assert sd["particles_per_y1"] == rp.SPH_DEFAULT["quick"]["particles_per_y1"]
    assert sd["viscosity"] == FLUME_VISCOSITY == "eddy"
    s = sd["summary"]
    # each measured figure a finite mean with a finite spread, each reference finite
    for key in ("y1", "F1", "y2", "EL_over_E1", "x_toe", "tailwater"):
        assert math.isfinite(s[key]) and math.isfinite(s[f"{key}_std"]), key
        assert s[f"{key}_std"] >= 0, key
    for key in ("y2_belanger", "EL_over_E1_belanger", "target_toe", "y1_injected"):
        assert math.isfinite(s[key]) and s[key] > 0, key
    # the differences are those of the numbers shown (not recomputed elsewhere)
    assert s["y2_rel_error"] == pytest.approx(s["y2"] / s["y2_belanger"] - 1, rel=1e-12)
    assert s["toe_error"] == pytest.approx(s["x_toe"] - s["target_toe"], abs=1e-12)
    # a jump in the flume: the tailgate holds the toe downstream of the gate, and the depth
    # measured downstream is a subcritical one, above the measured inflow
    assert 0 < s["x_toe"] < sd["profile"]["x"][-1]
    assert s["y2"] > 2 * s["y1"]
    # the run's own bookkeeping: the mass balance target of the flume tests (0.5 %)
    assert abs(s["mass_balance_error"]) < rp.MASS_TARGET
    assert isinstance(s["steady"], bool) and s["n_steps"] > 0 and s["n_particles"] > 0
    series = sd["series"]
    assert len({len(v) for v in series.values()}) == 1
    # sampled every 0.2 sqrt(y1/g) to the end of the run: the last sample within one interval
    assert series["t"][-1] == pytest.approx(sd["t_end"], abs=0.2 * math.sqrt(0.1 / 9.81))
    with (out / "sph_default.csv").open() as f:
        rows = {r["quantity"]: r for r in csv.DictReader(f)}
    assert float(rows["y2"]["value"]) == s["y2"]
    assert rows["y2"]["reference"].startswith("Belanger") and rows["y2"]["verdict"]
    page = (out / "report.html").read_text()
    assert "sph_default.png" in page
    # y2 with its spread and Belanger's value in the page's table
    assert f"{s['y2']:.4f} ± {s['y2_std']:.4f}" in page and f"{s['y2_belanger']:.4f}" in page


@pytest.mark.report
def test_compare_default(report, data):
    out, _ = report
    cmp = data["compare_default"]
    assert list(cmp["methods"]) == ["belanger", "swe1d", "sph"]
    sph = cmp["methods"]["sph"]
    s = data["sph_default"]["summary"]
    # the SPH column is the sph_default run itself, not a second run
    assert sph["y2"] == s["y2"] and sph["wall_time_s"] == s["wall_time_s"]
    # Belanger against its own reference: zero by construction
    assert abs(cmp["differences"]["belanger"]["y2"]["rel"]) < 1e-12
    # the 1D model's y2 within its verification tolerance (1e-4) of Belanger
    assert abs(cmp["differences"]["swe1d"]["y2"]["rel"]) < 1e-4
    assert cmp["differences"]["sph"]["y2"]["rel"] == pytest.approx(
        sph["y2"] / cmp["reference_values"]["y2"]["value"] - 1, rel=1e-12)
    with (out / "compare.csv").open() as f:
        methods = [r["method"] for r in csv.DictReader(f)]
    assert methods == ["belanger", "swe1d", "sph", "reference"]
    assert json.loads((out / "compare.json").read_text())["methods"]["sph"]["y2"] == s["y2"]


@pytest.mark.report
def test_lopez(report, data):
    out, _ = report
    lz = data["lopez"]
    quick = rp.lopez_quick()
    assert lz["dx"] == quick["dx"] and lz["t_end"] == quick["t_end"]
    paper = lopez2010_table1()
    rows = rp.lopez_rows(lz)
    assert [r["t"] for r in rows] == paper["t_s"].tolist()
    # the run reaches every table time up to its end, and no later one
    assert [r["t"] for r in lz["table"]] == [t for t in paper["t_s"] if t <= lz["t_end"]]
    for i, r in enumerate(rows):
        assert r["y2_paper_sph1"] == paper["y2_sph1_m"][i]
        assert r["y2_paper_sph2"] == paper["y2_sph2_m"][i]
        if r["status"] == "measured":  # ours finite, the errors those of the numbers shown
            for key in ("y1", "v1", "F1", "y2", "y2_belanger"):
                assert math.isfinite(r[key]), (r["t"], key)
            assert r["y2_rel_error_sph1"] == pytest.approx(
                r["y2"] / r["y2_paper_sph1"] - 1, rel=1e-12)
            assert r["y2_rel_error_sph2"] == pytest.approx(
                r["y2"] / r["y2_paper_sph2"] - 1, rel=1e-12)
        else:  # not reached, or no jump found: nothing of ours, no error
            assert r["status"] == ("not reached" if r["t"] > lz["t_end"] else "no jump found")
            assert r["y2"] is None and r["y2_rel_error_sph1"] is None
    with (out / "lopez.csv").open() as f:
        assert [r["status"] for r in csv.DictReader(f)] == [r["status"] for r in rows]
    page = (out / "report.html").read_text()
    assert (out / "lopez_y2.png").exists() and "lopez_y2.png" in page
    for r in rows:  # each row's status is in the page's table
        assert f"<td>{r['status']}</td>" in page


@pytest.mark.report
def test_report_stability_maps(report, data):
    out, _ = report
    sph = data["sph_stability"]
    by = {(r["study"], r["x"], r["y"]): r for r in sph}
    cfl_alpha = next(r["study"] for r in sph if r["study"].startswith("CFL x alpha"))
    # the default scheme (CFL 0.2, alpha 0.01) finishes, and nothing is wrong with it
    default = by[(cfl_alpha, 0.2, 0.01)]
    assert default["status"] == "stable" and default["undetected"] is None
    # CFL 2 is ten times the default's step: measured to blow up within 10 steps (a/10, a/20)
    # and the health check must say so in one line
    for alpha in (0.0, 0.01, 0.1):
        r = by[(cfl_alpha, 2.0, alpha)]
        assert r["status"] == "blew up" and r["reason"].startswith("sph: ")
        assert "\n" not in r["reason"]
    # without any density filter the noise is 7-9x the default's (docs/validation.md)
    assert by[("density filter", "none", "")]["status"] == "noisy"
    sw = data["swe1d_stability"]
    # Courant > 1: the adaptive dt refuses it, and a fixed dt must fail or be flagged
    for r in sw:
        if r["courant"] > 1.0:
            if r["dt_mode"] == "adaptive":
                assert r["status"] == "refused"
            else:
                assert r["status"] == "blew up" or r["undetected"], r
    # the default 1D scheme (TVD, Cr 0.5) holds F1 = 2-8 (the verification suite's range)
    for f in (2.0, 4.0, 8.0):
        r = next(r for r in sw if r["study"] == "TVD, adaptive dt" and r["F1"] == f
                 and r["courant"] == 0.5)
        assert r["status"] == "stable", r
    page = (out / "report.html").read_text()
    assert "sph_stability.png" in page and "swe1d_stability.png" in page
    for name in ("sph_stability.csv", "swe1d_stability.csv"):
        with (out / name).open() as f:
            assert len(list(csv.DictReader(f))) == len(data[name[:-4]])


@pytest.mark.report
def test_report_markdown(report, data):
    out, _ = report
    md = (out / "report.md").read_text()
    rows = [line for line in md.splitlines() if line.startswith("| ") and "---" not in line]
    names = [r.split("|")[1].strip() for r in rows[1:]]
    for suite in ("SPH default case", "default scene, each method", "Lopez", "default case",
                  "Stoker", "bump", "lake at rest", "Gharangik", "SPH stability map",
                  "1D stability map"):
        assert any(n.startswith(suite) for n in names), (suite, names)
    dc = data["default_case"]
    # the headline y2 is the JSON's, to the 5 decimals printed
    assert f"{dc['swe1d']['y2']:.5f}" in md
    assert f"{data['sph_default']['summary']['y2']:.4f}" in md


@pytest.mark.report
def test_report_reuses_cache(report, data, tmp_path, monkeypatch):
    """A second quick report over the first one's cache runs nothing: every suite is read
    back, with the same numbers, and the report says "cached" for each."""
    out, _ = report
    # the same code as the first report's: pinned, since the tree may be edited while the
    # tests run (that a code change invalidates: test_source_hash_sees_a_code_change)
    assert len(data["source_hash"]) == 64  # a sha256 went into the keys
    monkeypatch.setattr(rp, "source_hash", lambda *a, **k: data["source_hash"])
    shutil.copytree(out / "cache", tmp_path / "cache")
    def stamps() -> dict[str, tuple[int, int]]:
        return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns)
                for p in (tmp_path / "cache").iterdir()}

    before = stamps()
    rc, listed = _run(["report", "--out", str(tmp_path), "--suite", "quick"])
    assert rc == 0 and listed[-1].endswith("report.html")
    again = json.loads((tmp_path / "report.json").read_text())
    runs = again["suite_runs"]
    assert runs.keys() == data["suite_runs"].keys()
    assert all(r["cached"] for r in runs.values()), runs
    for name, r in runs.items():
        assert again[name] == data[name], name
        assert r["key"] == data["suite_runs"][name]["key"]
    # nothing rewritten in the cache
    assert stamps() == before
    page = (tmp_path / "report.html").read_text()
    assert page.count("<td>cached (") == len(runs)
    md = (tmp_path / "report.md").read_text()
    assert sum(line.split("|")[2].strip() == "cached" for line in md.splitlines()
               if line.startswith("| ") and line.count("|") == 4) == len(runs)


def test_cache_key_depends_on_everything():
    base = rp.cache_key("stoker", {"cells": [50, 100]}, "0.1.0", "abc")
    assert base == rp.cache_key("stoker", {"cells": [50, 100]}, "0.1.0", "abc")
    assert len({base, rp.cache_key("stoker", {"cells": [50, 200]}, "0.1.0", "abc"),
                rp.cache_key("bump_shock", {"cells": [50, 100]}, "0.1.0", "abc"),
                rp.cache_key("stoker", {"cells": [50, 100]}, "0.1.1", "abc"),
                rp.cache_key("stoker", {"cells": [50, 100]}, "0.1.0", "abd")}) == 5


def test_source_hash_sees_a_code_change(tmp_path):
    (tmp_path / "sph").mkdir()
    src = tmp_path / "sph" / "a.py"
    src.write_text("x = 1\n")
    (tmp_path / "sph" / "notes.txt").write_text("not code")
    h0 = rp.source_hash(tmp_path, ("sph",))
    (tmp_path / "sph" / "notes.txt").write_text("still not code")
    assert rp.source_hash(tmp_path, ("sph",)) == h0
    src.write_text("x = 2\n")
    assert rp.source_hash(tmp_path, ("sph",)) != h0


def test_run_suites_cache_and_no_cache(tmp_path):
    """One cheap suite: stored, reused, rerun with use_cache=False, rerun when damaged."""
    first = rp.run_suites("quick", cache_dir=tmp_path, names=["lake_at_rest"])
    run = first["suite_runs"]["lake_at_rest"]
    assert list(first["suite_runs"]) == ["lake_at_rest"] and not run["cached"]
    path = tmp_path / run["cache_file"]
    second = rp.run_suites("quick", cache_dir=tmp_path, names=["lake_at_rest"])
    assert second["suite_runs"]["lake_at_rest"]["cached"]
    assert second["lake_at_rest"] == first["lake_at_rest"]
    inode = path.stat().st_ino
    forced = rp.run_suites("quick", cache_dir=tmp_path, names=["lake_at_rest"],
                           use_cache=False)
    assert not forced["suite_runs"]["lake_at_rest"]["cached"]
    assert path.stat().st_ino != inode  # stored again (a new file renamed over the old)
    path.write_text("{not json")  # an interrupted write: run again, no traceback
    damaged = rp.run_suites("quick", cache_dir=tmp_path, names=["lake_at_rest"])
    assert not damaged["suite_runs"]["lake_at_rest"]["cached"]
    assert json.loads(path.read_text())["key"] == run["key"]


def test_report_suite_option_errors(capsys):
    # a contradiction and an unknown suite: one line, exit status 2
    assert main(["report", "--quick", "--suite", "full"]) == 2
    with pytest.raises(SystemExit) as exc:  # argparse's choices: the parser's one-line error
        main(["report", "--suite", "huge"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "contradicts" in err and "huge" in err
    assert "Traceback" not in err
