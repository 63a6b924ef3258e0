"""The quick report's plan at tiny sizes, and that report built once per test session.

Every suite of ``suite_plan("quick")`` runs, in its order, through the same code as the
quick report (``hjump report`` -> ``write_report`` -> ``run_suites`` -> each suite's function),
but at sizes that run in seconds: the SPH flume runs at 3 particles per y1 for 0.4 s (the
tiny full plan's corrugated size, tests/regression/test_report_full.py), the 1D suites on their
coarsest grids, the SPH stability map for 0.05 s of its dam breaks, the Lopez release at its
coarsest dx (0.5 m) for 0.5 s. The results are not judged against references at these sizes:
the files, sections and bookkeeping are (tests/regression/test_report_tiny.py); the numbers
are judged at the quick report's real sizes (tests/regression/test_report.py, marker
``report``).
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
from pathlib import Path
from typing import Any

import pytest

from validation import report as rp
from validation.cli import main
from validation.suites import stability

# the suites run at their quick parameters: no size parameter, a few seconds in all (the 1D
# default case and lake at rest, the comparison, which reads sph_default and runs the 1D model
# once, and the 1D stability map: 80 runs on 100 cells)
QUICK_SIZE = {"default_case", "lake_at_rest", "compare_default", "swe1d_stability"}
# per suite: the parameters that replace the quick plan's (merged over them, so the keys the
# suite's function takes stay the same)
TINY_SPH = {"particles_per_y1": 3, "t_end": 0.4, "average": 0.2}
# the corrugated scenes refuse fewer than 3 particles per wavelength (dx <= 0.024 m at
# s = 0.072 m, reference.scene): 5 per y1, the coarsest round figure they accept, for less time
TINY_CORRUGATED = {"particles_per_y1": 5, "t_end": 0.12, "average": 0.06}
TINY_QUICK: dict[str, dict[str, Any]] = {
    "stoker": {"cells": [50, 100]},
    "stoker_plain_maccormack": {"cells": [50, 100]},
    "bump_shock": {"cells": [100]},
    "froude_sweep": {"cells": 100},
    "gharangik_test4": {"cells": 100},
    "courant_map": {"cells": 50},
    "sph_default": TINY_SPH,
    # one SPH point run here, F1 = 2 (F1 = 8's deeper tailwater has 4x the particles); the
    # F1 = 4 point is sph_default's
    "froude_sph": {"froudes": [2.0], "particles_per_y1": 3.0, "t_end": {"2": 0.4},
                   "average": {"2": 0.2}},
    # the SPH point is sph_default's (3 per y1, reused: the flume refuses fewer than 3 per y1)
    "accuracy_speed": {"particles_per_y1": [3.0], "t_end": 0.4, "average": 0.2,
                       "cells": [50, 100], "clawpack_cells": [50]},
    "corrugated": TINY_CORRUGATED,
    # no Table 1 time (5, 10, 15, 20 s) reached, no profile chart: the rows "not reached"
    "lopez": {"dx": 0.5, "t_end": 0.5},
}
# the SPH stability map takes only ``quick`` from its parameters: the tiny one adds its
# simulated time per dam break (the quick map's is stability.SPH_T_END = 1 s)
TINY_SPH_STABILITY_T_END = 0.05


def _sph_stability(p: dict[str, Any], _: dict[str, Any]) -> Any:
    return stability.sph_stability_map(quick=p["quick"], t_end=p["t_end"])


def tiny_quick_plan(original):
    """``suite_plan`` with the quick plan's suites at the sizes above (``original`` is the
    real :func:`validation.report.suite_plan`)."""
    def plan(suite_name: str = "quick", log: bool = False) -> list[rp.Suite]:
        assert suite_name == "quick"
        out = []
        for s in original("quick", log=log):
            if s.name == "sph_stability":
                s = dataclasses.replace(s, params=s.params | {"t_end": TINY_SPH_STABILITY_T_END},
                                        run=_sph_stability)
            elif s.name in TINY_QUICK:
                s = dataclasses.replace(s, params=s.params | TINY_QUICK[s.name])
            out.append(s)
        return out
    return plan


_BUILT: dict[str, Any] = {}


def tiny_quick_report(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """``hjump report --suite quick`` with the tiny plan, once per test session: its folder
    and what it printed on stdout (captured in a StringIO: not a terminal)."""
    if "out" not in _BUILT:
        out = tmp_path_factory.mktemp("tiny_quick_report")
        buf = io.StringIO()
        with pytest.MonkeyPatch.context() as mp, contextlib.redirect_stdout(buf):
            mp.setattr(rp, "suite_plan", tiny_quick_plan(rp.suite_plan))
            rc = main(["report", "--out", str(out), "--suite", "quick"])
        assert rc == 0, buf.getvalue()
        _BUILT.update(out=out, stdout=buf.getvalue())
    return _BUILT["out"], _BUILT["stdout"]
