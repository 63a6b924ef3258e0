"""The full report's plan end to end at tiny sizes: the suites only the full report runs (the
corrugated F1 ladder, the source paper's configuration on the four beds, the SPH still-water
tank and dam break) and the files and sections they
add are written, so a full report does not fail at its end after hours of runs.

Marked ``report`` (``pytest -m report``, run before a change to the report is closed): its 15
SPH runs take about 100 s on 2 idle cores, a third of the 5-minute budget of the default
run, which keeps the quick plan end to end at tiny sizes (test_report_tiny.py) and the full
suites' tables and sections on canned results (test_paper_suite.py, test_corrugated_suite.py).

The suites shared with the quick report are those of the tiny quick plan and are read from the
tiny quick report's cache (built once per session by tests/regression/tiny_report.py), so this
costs the full-only runs only: the corrugated suite at 5 particles per y1 for 0.12 s with a
one-point ladder (and the paper's configuration at its settings), the tank at dx = 0.0625 m
(2 s, both wall methods), the dam break at a/10 (dynamic, repulsive, repulsive with SPS and
MLS).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
import re
import shutil
from pathlib import Path
from typing import Any

import pytest
from tiny_report import TINY_QUICK, tiny_quick_plan, tiny_quick_report

from validation import report as rp

pytestmark = pytest.mark.report

# the full-only parts at sizes that run in seconds (results not judged: the files are)
TINY_CORRUGATED = TINY_QUICK["corrugated"] | {"ladder": {"F1": [4.0]} | TINY_QUICK["corrugated"]}
# both wall methods at the coarsest sizes their scenes accept: the tank at 8 rows, the dam
# break at a/10 (and its repulsive configurations at a/10)
TINY = {"sph_dambreak": {"dx_over_a": [0.1], "repulsive_dx_over_a": [0.1]},
        "sph_hydrostatic": {"dx": 0.0625, "boundaries": ["dynamic", "repulsive"]}}


def tiny_full_plan(original):
    def plan(suite_name: str = "quick", log: bool = False) -> list[rp.Suite]:
        assert suite_name == "full"
        # the shared suites as the tiny quick report ran them (its cache holds them)
        quick = {s.name: s for s in tiny_quick_plan(original)("quick", log=log)}
        out = []
        for s in original("full", log=log):
            if s.name == "corrugated":
                s = dataclasses.replace(s, params=s.params | TINY_CORRUGATED)
            elif s.name in TINY:
                s = dataclasses.replace(s, params=TINY[s.name])
            else:
                s = quick.get(s.name, s)
            out.append(s)
        return out
    return plan


@pytest.fixture(scope="module")
def full_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    quick_out, _ = tiny_quick_report(tmp_path_factory)
    quick_hash = json.loads((quick_out / "report.json").read_text())["source_hash"]
    out = tmp_path_factory.mktemp("full_report")
    shutil.copytree(quick_out / "cache", out / "cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(rp, "suite_plan", tiny_full_plan(rp.suite_plan))
        # the quick report's code: the tree may be edited while the tests run, which would
        # make the shared suites run again (that a code change does: test_report.py)
        mp.setattr(rp, "source_hash", lambda *a, **k: quick_hash)
        paths = rp.write_report(out, "full")
    assert paths[-1].name == "report.html"
    return out, json.loads((out / "report.json").read_text())


def test_full_plan_has_the_full_only_suites():
    names = [s.name for s in rp.suite_plan("full")]
    assert {"sph_hydrostatic", "sph_dambreak", "paper_configuration"} <= set(names)
    assert "ladder" in {s.name: s for s in rp.suite_plan("full")}["corrugated"].params
    # the tiny plan keeps every suite of the full one, in its order
    assert [s.name for s in tiny_full_plan(rp.suite_plan)("full")] == names


def test_shared_suites_come_from_the_quick_cache(full_report):
    _, data = full_report
    runs = data["suite_runs"]
    assert data["suite"] == "full"
    ran = {n for n, r in runs.items() if not r["cached"]}
    assert ran == {"corrugated", "paper_configuration", "sph_hydrostatic", "sph_dambreak"}


def test_full_only_files_are_written(full_report):
    out, data = full_report
    for name in ("sph_dambreak.png", "corrugated_ladder.csv", "paper_configuration.csv",
                 "paper_configuration_claims.csv", "report.md", "report.html"):
        assert (out / name).stat().st_size > 0, name
    with open(out / "corrugated_ladder.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    # one ladder point per bed
    assert sorted(r["bed"] for r in rows) == sorted(
        {r["bed"] for r in data["corrugated"]["ladder"]})
    assert len(rows) == len(data["corrugated"]["ladder"]) == 4


def test_full_only_sections_are_in_the_pages(full_report):
    out, data = full_report
    html = (out / "report.html").read_text(encoding="utf-8")
    md = (out / "report.md").read_text(encoding="utf-8")
    images = set(re.findall(r"""<img[^>]*src=['"]([^'"]+)['"]""", html))
    assert "sph_dambreak.png" in images
    for img in images:
        assert (out / img).is_file(), img  # every image the page names exists
    assert "Suite full" in md
    # the paper's configuration beside ours: a row per bed and configuration, both verdicts
    assert "The source paper's configuration beside ours" in html
    assert "source paper's configuration beside ours" in md
    rows = data["paper_configuration"]["rows"]
    assert sorted((r["configuration"], r["bed"]) for r in rows) == sorted(
        (c, b) for c in ("paper", "ours") for b in ("smooth", "triangular", "trapezoidal",
                                                     "sinusoidal"))
    assert data["paper_configuration"]["params"]["boundary"] == "repulsive"
    # the tank and the dam break have a headline line each, with their numbers
    dam = [ln for ln in md.splitlines() if "dam break" in ln.lower() and "SPH" in ln]
    assert dam, md
    hs = data["sph_hydrostatic"]
    assert hs["dx"] == 0.0625 and math.isfinite(hs["v_max_over_c"])
    assert math.isfinite(hs["repulsive"]["wall_load_error"])
    assert "With repulsive walls" in html and "repulsive walls (settled)" in md
    assert [(r["walls"], r["dx_over_a"]) for r in data["sph_dambreak"]] == [
        ("dynamic", 0.1), ("repulsive", 0.1), ("repulsive, SPS, MLS", 0.1)]
    assert sum("dam break" in ln.lower() and "repulsive" in ln for ln in md.splitlines()) == 2
