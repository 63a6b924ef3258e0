"""The quick report's plan end to end at tiny sizes (tests/regression/tiny_report.py), in the
default test run: ``hjump report`` runs every suite of the quick plan in its order, prints a
start and an end line per suite on stdout (not a terminal here) and the files it wrote, and
writes the JSON, CSV, PNG, Markdown and HTML of every suite; a second report over its cache
runs nothing, and prints each suite's line through a pipe as it happens.

The numbers are judged at the quick report's real sizes (test_report.py, marker ``report``);
here only the 1D default case, whose parameters the tiny plan keeps, is held to its reference.
"""

from __future__ import annotations

import csv
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from tiny_report import QUICK_SIZE, TINY_QUICK, tiny_quick_plan, tiny_quick_report

from validation import report as rp

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PLAN = [s.name for s in tiny_quick_plan(rp.suite_plan)("quick")]


def _no_nan(token: str) -> Any:
    raise ValueError(f"non-finite number {token} in report.json")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str, dict[str, Any]]:
    out, stdout = tiny_quick_report(tmp_path_factory)
    # json.loads reads NaN and Infinity unless told not to: the report must not hold any
    data = json.loads((out / "report.json").read_text(), parse_constant=_no_nan)
    return out, stdout, data


def test_tiny_plan_covers_every_suite():
    """A suite added to the quick plan gets a tiny size here or is named as cheap at its quick
    size: otherwise the default test run would run it at the quick report's size."""
    quick = {s.name: s for s in rp.suite_plan("quick")}
    assert set(quick) == set(TINY_QUICK) | {"sph_stability"} | QUICK_SIZE
    tiny = {s.name: s for s in tiny_quick_plan(rp.suite_plan)("quick")}
    assert list(tiny) == list(quick)  # every suite, in its order
    for name, s in quick.items():  # the parameters the suite's function reads, each kept
        assert set(s.params) <= set(tiny[name].params), name


def test_status_lines_on_stdout(tiny):
    """One start and one end line per suite, in the plan's order, before the files."""
    _, stdout, data = tiny
    lines = stdout.splitlines()
    status = [ln for ln in lines if ln.startswith("[report] ")]
    assert status == lines[:len(status)]  # all before the paths
    parsed = [re.fullmatch(r"\[report\] (\w+): (start|done in (\d+\.\d) s)", ln)
              for ln in status]
    assert all(parsed), status
    assert [(m.group(1), m.group(2)[:4]) for m in parsed] == [
        (name, kind) for name in PLAN for kind in ("star", "done")]
    for m in parsed[1::2]:
        # printed to 0.1 s: within half of that of the wall time report.json keeps
        wall = data["suite_runs"][m.group(1)]["wall_time_s"]
        assert abs(float(m.group(3)) - wall) <= 0.05 + 1e-9, (m.group(0), wall)


def test_every_file_is_written(tiny):
    out, stdout, data = tiny
    listed = [Path(ln) for ln in stdout.splitlines() if not ln.startswith("[report] ")]
    assert listed[-1].name == "report.html"  # the page to open, last
    for p in listed:
        assert p.is_relative_to(out) and p.stat().st_size > 0, p
    names = {p.name for p in listed}
    csvs = ["sph_default", "compare", "lopez", "froude_sph", "accuracy_speed", "froude_sweep",
            "stoker", "stoker_plain_maccormack", "bump_shock", "courant_map",
            "gharangik_test4", "sph_stability", "swe1d_stability", "corrugated",
            "corrugated_claims"]
    # docs/validation.md's lists but lopez_profiles: its first profile is at 5 s, past the
    # tiny Lopez run's 0.5 s (the chart is left out, as is each profile not reached)
    pngs = ["sph_default", "froude_sph", "accuracy_speed", "lopez_y2", "profile",
            "froude_sweep", "stoker", "gharangik_test4", "courant_map", "sph_stability",
            "swe1d_stability", "corrugated_ratios", "corrugated_energy",
            "corrugated_energy_history", "corrugated_vorticity"]
    expected = {"report.json", "report.md", "report.html", "compare.json"}
    expected |= {f"{n}.csv" for n in csvs} | {f"{n}.png" for n in pngs}
    assert expected <= names, sorted(expected - names)
    assert data["lopez"]["surfaces"]["profiles"] == [] and "lopez_profiles.png" not in names
    for name in ("sph_stability", "swe1d_stability"):
        with (out / f"{name}.csv").open() as f:
            assert len(list(csv.DictReader(f))) == len(data[name]) > 0, name
    with (out / "froude_sweep.csv").open() as f:  # the tiny plan keeps the F1 values
        assert [float(r["F1"]) for r in csv.DictReader(f)] == [2.0, 4.0, 6.0, 8.0]


def test_every_suite_ran_and_is_cached(tiny):
    out, _, data = tiny
    runs = data["suite_runs"]
    assert list(runs) == PLAN and data["suite"] == "quick"
    assert not any(r["cached"] for r in runs.values())  # a fresh folder
    for name, r in runs.items():
        assert r["cache_file"] == f"{name}-{r['key']}.json"
        assert json.loads((out / "cache" / r["cache_file"]).read_text())["key"] == r["key"]
    # the SPH runs of the tiny plan ran (no failure caught into the result)
    assert "error" not in data["sph_default"], data["sph_default"].get("error")
    assert data["sph_default"]["particles_per_y1"] == 3
    assert data["lopez"]["dx"] == 0.5 and data["lopez"]["t_end"] == 0.5
    # the 1D default case keeps the quick parameters: y2 at Belanger's within the
    # verification tolerance (1e-4, tests/verification/test_swe1d_verification.py)
    dc = data["default_case"]
    assert abs(dc["swe1d"]["y2"] / dc["belanger"]["y2"] - 1) < 1e-4


def test_pages_have_every_suite(tiny):
    out, stdout, data = tiny
    page = (out / "report.html").read_text(encoding="utf-8")
    images = re.findall(r"<img[^>]*src='([^']+)'", page)
    charts = {Path(ln).name for ln in stdout.splitlines() if ln.endswith(".png")}
    assert sorted(images) == sorted(charts), (images, charts)  # each chart written, shown once
    for name in PLAN:  # the suites table: a row per suite, which ran
        assert re.search(f"<tr><td style='text-align:left'>{name}</td>"
                         "<td style='text-align:left'>[^<]*</td><td>ran</td>", page), name
    env = data["environment"]
    assert "os.cpu_count()" in page and f"numba {env['versions']['numba']}" in page
    md = (out / "report.md").read_text(encoding="utf-8")
    names = [r.split("|")[1].strip() for r in md.splitlines()
             if r.startswith("| ") and "---" not in r][1:]
    for suite in ("SPH default case", "default scene, each method", "Lopez", "default case",
                  "Stoker", "bump", "lake at rest", "Gharangik", "SPH stability map",
                  "1D stability map"):
        assert any(n.startswith(suite) for n in names), (suite, names)


def test_rerun_reads_the_cache_through_a_pipe(tiny, tmp_path):
    """``hjump report`` in a subprocess, stdout and stderr into one pipe, over a copy of the
    tiny report's cache: every suite is read back, the same, and each suite's line comes
    through the pipe before the run's last stderr line (stdout to a pipe is block-buffered:
    without a flush per line they would all come at exit, after it)."""
    out, _, data = tiny
    shutil.copytree(out / "cache", tmp_path / "cache")
    script = (
        "import sys\n"
        "from tiny_report import tiny_quick_plan\n"
        "from validation import report as rp\n"
        "from validation.cli import main\n"
        "rp.suite_plan = tiny_quick_plan(rp.suite_plan)\n"
        # the first report's code: the tree may be edited while the tests run
        f"rp.source_hash = lambda *a, **k: {data['source_hash']!r}\n"
        "sys.exit(main(sys.argv[1:]))\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(HERE), str(ROOT), os.environ.get("PYTHONPATH", "")]))
    env.pop("PYTHONUNBUFFERED", None)  # set, it would unbuffer stdout: the flush is the test
    proc = subprocess.run([sys.executable, "-c", script, "report", "--out", str(tmp_path),
                           "--suite", "quick"], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=300, check=False)
    assert proc.returncode == 0, proc.stdout
    lines = proc.stdout.splitlines()
    last_err = next(i for i, ln in enumerate(lines) if ln.startswith("hjump report (quick): "))
    cached = [i for i, ln in enumerate(lines) if ln.startswith("[report] ")]
    assert [lines[i].split(":")[0] for i in cached] == [f"[report] {n}" for n in PLAN]
    assert all(": cached (" in lines[i] for i in cached), proc.stdout
    assert max(cached) < last_err, proc.stdout
    again = json.loads((tmp_path / "report.json").read_text())
    assert all(r["cached"] for r in again["suite_runs"].values())
    for name in PLAN:
        assert again[name] == data[name], name
