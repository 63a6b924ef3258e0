"""``hjump sweep``: the sweep file, the case keys, and a sweep on a 2-worker Dask LocalCluster."""

from __future__ import annotations

import csv
import io
import json
import os
import tomllib
from pathlib import Path

import pytest

from reference.errors import InputError
from reference.scene import case_from_dict, load_case
from validation.cli import main
from validation.run_scene import run_case
from validation.sweep import (
    apply_key,
    load_sweep,
    method_case,
    run_sweep,
    stored_results,
    sweep_from_dict,
)

ROOT = Path(__file__).resolve().parents[2]
SCENES = ROOT / "data" / "scenes"
SMOOTH = str(SCENES / "smooth_f4.toml")
TRIANGULAR = str(SCENES / "triangular_f4.toml")


def _sweep(**over):
    d = {"base": SMOOTH, "methods": ["belanger", "swe1d"],
         "set": {"numerics.swe1d.cells": 60}, "vary": {"inflow.F1": [3.0, 5.0]}}
    d.update(over)
    return sweep_from_dict(d, source="s.toml")


# --------------------------------------------------------------------------------------------
# the sweep file
# --------------------------------------------------------------------------------------------


def test_expansion():
    sw = _sweep(base=[SMOOTH, TRIANGULAR])
    assert sw.axes == ("base", "inflow.F1") and sw.n_points == 4 and len(sw.points) == 8
    assert [p.method for p in sw.points[:2]] == ["belanger", "swe1d"]
    f1 = [(p.values["base"], p.values["inflow.F1"], p.case.scene.froude)
          for p in sw.points if p.method == "belanger"]
    assert [(b, v) for b, v, _ in f1] == [(SMOOTH, 3.0), (SMOOTH, 5.0), (TRIANGULAR, 3.0),
                                          (TRIANGULAR, 5.0)]
    for _, v, froude in f1:
        assert froude == pytest.approx(v, rel=1e-12)
    swe = [p for p in sw.points if p.method == "swe1d"]
    assert all(p.case.swe1d.cells == 60 for p in swe)  # [set] reaches every case
    assert {p.case.scene.bed.shape for p in swe} == {"smooth", "triangular"}


def test_nested_tables_are_dotted_keys():
    a = _sweep(vary={"inflow": {"F1": [3.0, 5.0]}}, set={"numerics": {"swe1d": {"cells": 60}}})
    b = _sweep()
    assert [p.key for p in a.points] == [p.key for p in b.points]


@pytest.mark.parametrize("over, words", [
    ({"bases": SMOOTH}, ["'bases'", "top level", "allowed keys"]),
    ({"vary": {"inflow.F2": [3.0]}}, ["'F2'", "[inflow]", "case inflow.F2 = 3.0 on base"]),
    ({"vary": {"inflow.F1": [0.5]}}, ["F1", "inflow.F1 = 0.5"]),
    ({"vary": {"inflow.F1": 4.0}}, ["[vary] inflow.F1", "list"]),
    ({"vary": {"inflow.F1": []}}, ["[vary] inflow.F1", "non-empty"]),
    ({"vary": {"inflow.F1": [4.0, 4.0]}}, ["repeats"]),
    ({"vary": {"inflow..F1": [4.0]}}, ["empty part"]),
    ({"vary": {"inflow.y1.x": [4.0]}}, ["inflow.y1 is a value"]),
    ({"set": {"numerics.swe1d.cells": [60, 80]}}, ["[set]", "[vary]"]),
    ({"set": {"numerics.swe1d.cells": 5}}, ["cells", ">= 10"]),
    ({"set": {"inflow.F1": 4.0}, "vary": {"inflow.F1": [3.0]}}, ["given twice"]),
    ({"vary": {"bed": [{"shape": "smooth"}], "bed.shape": ["smooth"]}}, ["inside 'bed'"]),
    ({"methods": []}, ["methods", "non-empty"]),
    ({"methods": ["swe1d", "clawpack"]}, ["'clawpack'"]),
    ({"methods": ["swe1d", "swe1d"]}, ["twice"]),
    ({"base": "nonexistent.toml"}, ["nonexistent.toml", "cannot read"]),
    ({"base": []}, ["base"]),
    ({"name": ""}, ["name"]),
])
def test_bad_sweep_files(over, words):
    with pytest.raises(InputError) as exc:
        _sweep(**over)
    msg = str(exc.value)
    assert msg.startswith("s.toml") and "\n" not in msg
    for w in words:
        assert w in msg, (w, msg)


def test_load_sweep_file_and_cli_error(tmp_path, capsys):
    path = tmp_path / "sw.toml"
    path.write_text(f'base = "{SMOOTH}"\nmethods = ["belanger"]\ncolour = 1\n', encoding="utf-8")
    with pytest.raises(InputError, match="'colour'"):
        load_sweep(path)
    assert main(["sweep", str(path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(path) in err and "'colour'" in err
    path.write_text(f'base = "{SMOOTH}"\nmethods = ["belanger"]\n', encoding="utf-8")
    assert main(["sweep", str(path), "--workers", "0", "--out", str(tmp_path / "o")]) == 2
    assert "--workers" in capsys.readouterr().err
    assert main(["sweep", str(path), "--workers", "2", "--scheduler", "tcp://localhost:1",
                 "--out", str(tmp_path / "o")]) == 2
    assert "--scheduler" in capsys.readouterr().err


def test_example_sweeps_load():
    fr = load_sweep(ROOT / "data" / "sweeps" / "froude_smooth.toml")
    assert fr.n_points == 7 and fr.methods == ("belanger", "swe1d")
    assert [p.case.scene.froude for p in fr.points[::2]] == pytest.approx(
        [2, 3, 4, 5, 6, 7, 8], rel=1e-12)
    beds = load_sweep(ROOT / "data" / "sweeps" / "beds_f4.toml")
    assert {p.case.scene.bed.shape for p in beds.points} == {
        "smooth", "triangular", "trapezoidal", "sinusoidal"}
    assert all(p.case.sph.particles_per_y1 == 5.0 for p in beds.points)


def test_apply_key_alternatives():
    with open(SCENES / "triangular_f4.toml", "rb") as fh:
        d = tomllib.load(fh)
    d["inflow"] = {"y1": 0.1, "v1": 3.0}
    apply_key(d, "inflow.F1", 5.0)  # F1 replaces v1 (a scene gives exactly one of them)
    assert d["inflow"] == {"y1": 0.1, "F1": 5.0}
    apply_key(d, "numerics.sph.dx", 0.02)
    assert "particles_per_y1" not in d["numerics"]["sph"]
    apply_key(d, "bed.shape", "smooth")  # a smooth bed takes no other keys
    assert d["bed"] == {"shape": "smooth"}
    apply_key(d, "fluid.g", 9.8)  # a missing table is created
    assert d["fluid"] == {"g": 9.8}
    assert case_from_dict(d).scene.froude == pytest.approx(5.0)


# --------------------------------------------------------------------------------------------
# keys
# --------------------------------------------------------------------------------------------


def test_keys():
    sw = _sweep(vary={"inflow.F1": [3.0, 5.0], "numerics.sph.particles_per_y1": [4.0, 5.0]},
                methods=["swe1d", "sph"])
    swe = [p for p in sw.points if p.method == "swe1d"]
    sph = [p for p in sw.points if p.method == "sph"]
    # different F1: different keys; SPH resolution: a different case for SPH only
    assert len({p.key for p in sph}) == 4
    assert len({p.key for p in swe}) == 2 and len(sw.tasks()) == 6
    # the same case, spelled differently (TOML int vs float, F1 set vs in the base file):
    # the same key, and the key of the base file's case as that method sees it
    same = _sweep(vary={"inflow.F1": [4]}, methods=["swe1d"])
    base = sweep_from_dict({"base": SMOOTH, "methods": ["swe1d"],
                            "set": {"numerics.swe1d.cells": 60}}, source="t.toml")
    assert same.points[0].key == base.points[0].key
    with open(SMOOTH, "rb") as fh:
        d = tomllib.load(fh)
    d["numerics"]["swe1d"]["cells"] = 60
    assert same.points[0].key == method_case(case_from_dict(d), "swe1d").key()
    assert _sweep().points[1].key != same.points[0].key


def test_method_case():
    case = load_case(SCENES / "smooth_f4.toml")
    swe = method_case(case, "swe1d")
    assert swe.swe1d == case.swe1d and swe.sph.viscosity == "artificial"  # SPH reset
    assert method_case(case, "sph").sph == case.sph
    # a reservoir scene needs its SPH dx: the case is kept as it is
    res = load_case(SCENES / "lopez2010.toml")
    assert method_case(res, "belanger") == res


# --------------------------------------------------------------------------------------------
# a sweep on a LocalCluster of 2 workers (dask.distributed): run, rerun, resume
# --------------------------------------------------------------------------------------------


def _mtimes(out: Path) -> dict[str, int]:
    return {p.name: p.stat().st_mtime_ns for p in stored_results(out)}


def test_sweep_on_local_cluster(tmp_path, capsys):
    """8 tasks: belanger + swe1d (60 cells) on the smooth and triangular beds at F1 = 3, 5;
    the 1D model refuses the triangular bed (2 stored failures). Then a rerun that runs
    nothing and a resume after losing 2 results, with the failures retried."""
    sweep_file = tmp_path / "sw.toml"
    sweep_file.write_text(
        f'name = "tiny"\nbase = ["{SMOOTH}", "{TRIANGULAR}"]\n'
        'methods = ["belanger", "swe1d"]\n[set]\n"numerics.swe1d.cells" = 60\n'
        '[vary]\n"inflow.F1" = [3.0, 5.0]\n', encoding="utf-8")
    sw = load_sweep(sweep_file)
    out = tmp_path / "out"
    log = io.StringIO()
    run = run_sweep(sw, out, workers=2, log=log)
    assert (run.n_tasks, run.n_run, run.n_skipped, run.n_failed, run.n_crashed) == (8, 8, 0, 2,
                                                                                     0)
    assert run.exit_status() == 0
    assert "LocalCluster of 2 workers" in log.getvalue() and "[8/8]" in log.getvalue()
    files = list(stored_results(out))
    assert sorted(f.name for f in files) == sorted(p.filename for p in sw.points)
    stored = {f.name: json.loads(f.read_text(encoding="utf-8")) for f in files}
    assert all(o["worker"]["pid"] != os.getpid() for o in stored.values())  # ran on workers
    assert {o["worker"]["NUMBA_NUM_THREADS"] for o in stored.values()} == {"1"}
    failed = [o for o in stored.values() if o["status"] == "failed"]
    assert len(failed) == 2 and all(o["method"] == "swe1d" and "flat bed" in o["error"]
                                    for o in failed)
    # a stored result is the answer of its own case: rerun one here and compare
    p = next(p for p in sw.points if p.method == "swe1d" and p.case.scene.bed.is_smooth)
    here = run_case(p.case, "swe1d")
    got = stored[p.filename]["result"]
    assert got["y2"] == pytest.approx(here["y2"], rel=1e-12)
    assert got["F1"] == pytest.approx(p.values["inflow.F1"], rel=1e-12)
    assert stored[p.filename]["case"] == p.case.to_dict()
    rows = list(csv.DictReader((out / "sweep.csv").open(encoding="utf-8")))
    assert len(rows) == 8 and {"base", "inflow.F1", "method", "key", "status"} <= set(rows[0])
    assert sorted(r["status"] for r in rows).count("ok") == 6
    summary = json.loads((out / "sweep.json").read_text(encoding="utf-8"))
    assert summary["axes"] == ["base", "inflow.F1"] and len(summary["rows"]) == 8

    # rerun through the CLI: nothing is run, no file is touched
    before = _mtimes(out)
    assert main(["sweep", str(sweep_file), "--workers", "2", "--out", str(out)]) == 0
    cap = capsys.readouterr()
    assert "8 tasks, 0 run, 8 skipped, 2 failed" in cap.out
    assert _mtimes(out) == before

    # an interrupted sweep: two results lost; resume with the failures retried
    lost = sorted(n for n, o in stored.items() if o["status"] == "ok")[:2]
    for n in lost:
        (out / "cases" / n).unlink()
    failed_names = {n for n, o in stored.items() if o["status"] == "failed"}
    run = run_sweep(sw, out, workers=2, retry_failed=True, log=io.StringIO())
    assert (run.n_run, run.n_skipped, run.n_failed) == (4, 4, 2)
    after = _mtimes(out)
    assert set(after) == set(before)
    changed = {n for n in after if after[n] != before[n]}
    assert changed == set(lost) | failed_names  # only those were recomputed
