"""The ``hjump`` command line: the JSON contract, the table, and one-line errors."""

from __future__ import annotations

import json
import math

import pytest

from reference.hydraulics import conjugate_depth_downstream
from validation.cli import main

CONTRACT = {"method", "y1", "v1", "F1", "q", "y2", "y2_belanger", "x_toe", "E1", "E2",
            "EL_over_E1", "wall_time_s"}


def _json(capsys, argv):
    assert main(argv) == 0
    out = capsys.readouterr().out
    return json.loads(out)


def _finite(obj):
    if isinstance(obj, dict):
        return all(_finite(v) for v in obj.values())
    if isinstance(obj, list):
        return all(_finite(v) for v in obj)
    return not isinstance(obj, float) or math.isfinite(obj)


def test_belanger_json_contract(capsys):
    res = _json(capsys, ["jump", "--y1", "0.1", "--froude", "4", "--json"])
    assert CONTRACT <= set(res)
    assert res["method"] == "belanger" and res["x_toe"] is None
    # y1 = 0.1 m, F1 = 4: y2 = 0.517891 m, E1 = 0.9 m, dE/E1 = 0.3914 (numerics notes)
    assert res["y2"] == pytest.approx(0.517891, abs=1e-6)
    assert res["E1"] == pytest.approx(0.9, rel=1e-12)
    assert res["EL_over_E1"] == pytest.approx(0.3914, abs=5e-5)


def test_v1_and_froude_inputs_agree(capsys):
    a = _json(capsys, ["jump", "--y1", "0.1", "--froude", "4", "--json"])
    b = _json(capsys, ["jump", "--y1", "0.1", "--v1", str(a["v1"]), "--json"])
    assert b["y2"] == pytest.approx(a["y2"], rel=1e-12)


def test_swe1d_json_contract_and_profile(capsys):
    res = _json(capsys, ["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d",
                         "--cells", "200", "--json", "--profile"])
    assert CONTRACT <= set(res)
    assert res["method"] == "swe1d"
    assert _finite(res)
    # at Belanger's tailwater the 1D steady jump reproduces y2 (verification: < 1e-4)
    assert res["y2"] == pytest.approx(res["y2_belanger"], rel=1e-4)
    assert 0 < res["x_toe"] < res["length"]
    prof = res["profile"]
    assert len(prof["x"]) == len(prof["h"]) == len(prof["z"]) == 200


def test_table_output(capsys):
    assert main(["jump", "--y1", "0.1", "--froude", "4"]) == 0
    out = capsys.readouterr().out
    assert "Belanger y2" in out and "0.5179" in out


def test_swe1d_with_friction_and_tailwater(capsys):
    # Gharangik & Chaudhry Test 4 inflow; with friction a tailwater below Belanger holds the
    # jump inside the flume
    y2b = float(conjugate_depth_downstream(0.043, 2.737 / math.sqrt(9.81 * 0.043)))
    res = _json(capsys, ["jump", "--y1", "0.043", "--v1", "2.737", "--tailwater", "0.222",
                         "--manning", "0.0095", "--length", "13.695", "--method", "swe1d",
                         "--cells", "200", "--json"])
    assert res["tailwater"] == 0.222 < y2b
    assert 0.5 < res["x_toe"] < 5.0


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["jump", "--y1", "-0.1", "--froude", "4"], "y1"),
        (["jump", "--y1", "0.1", "--froude", "0.8"], "subcritical"),
        (["jump", "--y1", "0.1", "--froude", "nan"], "F1"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "sph2"], "--method"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d", "--tailwater", "0.6"],
         "drowns"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d", "--tailwater", "0.1"],
         "critical"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d", "--tailwater", "0.5"],
         "swept out"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d", "--t-max", "0.5"],
         "no steady state"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d", "--cells", "3"], "cells"),
        (["jump", "--y1", "0.1", "--froude", "4", "--method", "swe1d", "--courant", "1.5"],
         "courant"),
        (["jump", "--y1", "0.1", "--froude", "4", "--tailwater", "0.4"], "swe1d"),
        (["jump", "--y1", "0.1", "--froude", "4", "--profile"], "swe1d"),
        (["jump", "--y1", "0.1"], "required"),
    ],
)
def test_bad_input_exits_nonzero_with_one_line(capsys, argv, needle):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse errors exit through the parser
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("hjump: error:")
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


def test_no_command_gives_one_line_with_the_right_help_hint(capsys):
    try:
        code = main([])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith("hjump: error:") and "(see 'hjump -h')" in err
    assert len(err.strip().splitlines()) == 1


def test_sph_progress_writes_lines_to_a_log_file(monkeypatch):
    """stderr not a terminal (a log file): a full line every LINE_EVERY s of wall time, with
    the steady stop's note; a run shorter than that writes nothing."""
    import io

    from validation.cli import SimProgress

    log = io.StringIO()  # isatty() is False
    monkeypatch.setattr("sys.stderr", log)
    p = SimProgress("sph flume")
    every = SimProgress.LINE_EVERY
    p(0.0, 10.0, 0, 0.0)
    p(0.5, 10.0, 100, 0.5 * every)
    assert log.getvalue() == ""
    p.note = "averaging since 2.44 s: y2 = 0.5031 m +- 0.16 %"
    p(2.0, 10.0, 400, 1.1 * every)
    p(2.1, 10.0, 420, 1.5 * every)  # within LINE_EVERY of the last line: nothing
    p(4.0, 10.0, 800, 2.2 * every)
    lines = log.getvalue().splitlines()
    assert len(lines) == 2 and "\r" not in log.getvalue()
    assert lines[0].startswith("sph flume: t = 2.000/10.000 s, 400 steps")
    assert lines[0].endswith("y2 = 0.5031 m +- 0.16 %") and "ETA <=" in lines[0]
