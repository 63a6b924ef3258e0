"""The report's accuracy suite: accuracy against speed on the default jump (smooth bed, y1 = 0.1 m,
F1 = 4).

- SPH: the flume of data/scenes/smooth_f4.toml (the eddy-viscosity closure, the tailgate holding
  the toe) at several particles per y1; the error of y2 (relative) and of E_L/E1 (absolute)
  against Belanger of the *measured* inflow (the report's verdict reference) and of the
  nominal inflow. The resolution of the report's ``sph_default`` is taken from it, not run
  again.
- the 1D model (:func:`reference.swe1d.jump.solve_jump_swe1d`, to its steady state) on a
  ladder of cell counts, against Belanger.
- peers where installed: Clawpack's PyClaw (:func:`reference.peers.pyclaw_jump.run_pyclaw_jump`,
  Roe + MC on the same frictionless jump, started from a step smeared over 1 m, 20 s) and
  PySPH (no flume case for it yet: listed as installed or not, never run).

Every point carries its wall time; :func:`plot_accuracy` draws error against wall time on
log-log axes, one panel for y2 and one for E_L/E1.
"""

from __future__ import annotations

import importlib.util
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from reference.atomic import atomic_savefig
from validation.defaults import FLUME_VISCOSITY

Y1 = 0.1  # the default jump's inflow depth [m]
F1 = 4.0
# errors are drawn on log axes: an exact (round-off) answer is drawn at this floor
ERROR_FLOOR = 1e-9
# quick: the sph_default result (5 per y1, 3 s) plus 3 per y1 (the flume's coarsest, about
# 30 s on one thread); full: 5, 10 (the full sph_default) and 20 per y1 for 4 s. 40 per y1 is
# left out: each doubling costs 8x (4x particles, 2x steps), and 10 per y1 took 2 400-2 700 s
# (docs/flume.md), so 20 per y1 is about 6 h and 40 per y1 about 2 days on one thread.
ACCURACY_SUITE: dict[str, dict[str, Any]] = {
    "quick": {"particles_per_y1": [3.0, 5.0], "t_end": 3.0, "average": 1.0,
              "cells": [50, 100, 200, 400, 800], "clawpack_cells": [50, 100, 200, 400]},
    "full": {"particles_per_y1": [5.0, 10.0, 20.0], "t_end": 4.0, "average": 1.5,
             "cells": [50, 100, 200, 400, 800, 1600],
             "clawpack_cells": [50, 100, 200, 400, 800, 1600]},
}


def _belanger() -> Any:
    from reference.hydraulics import belanger

    return belanger(Y1, F1 * math.sqrt(9.81 * Y1))


def _abs_or_none(v: float | None) -> float | None:
    return abs(v) if v is not None else None


def sph_row(sd: Mapping[str, Any], source: str = "ran") -> dict[str, Any]:
    """One SPH point as a row (a report ``sph_default`` or a
    :func:`validation.suites.froude.run_sph_point` result at F1 = 4).

    Returns
    -------
    dict
        ``method = "sph"``, ``resolution`` (particles per y1), ``status`` ("ok" or
        "failed"), ``message``, ``source``, ``wall_time_s``, ``n_particles``, ``n_steps``,
        ``y2``, ``y2_std``, ``y2_reference`` (Belanger, measured inflow), ``y2_error``
        (relative), ``y2_error_nominal``, ``EL_over_E1``, ``EL_reference``, ``EL_error``
        (absolute), ``EL_error_nominal``.
    """
    bel = _belanger()
    row: dict[str, Any] = {"method": "sph", "resolution": sd.get("particles_per_y1"),
                           "resolution_unit": "particles per y1", "source": source,
                           "t_end": sd.get("t_end")}
    if "error" in sd:
        return row | {"status": "failed", "message": sd["error"],
                      "wall_time_s": sd.get("wall_time_s")}
    s = sd["summary"]
    y2, yb = s.get("y2"), s.get("y2_belanger")
    el, elb = s.get("EL_over_E1"), s.get("EL_over_E1_belanger")
    return row | {
        "status": "ok", "message": None, "wall_time_s": s.get("wall_time_s"),
        "n_particles": s.get("n_particles"), "n_steps": s.get("n_steps"),
        "y2": y2, "y2_std": s.get("y2_std"), "y2_reference": yb,
        "y2_error": y2 / yb - 1.0 if y2 is not None and yb else None,
        "y2_error_nominal": y2 / bel.y2 - 1.0 if y2 is not None else None,
        "EL_over_E1": el, "EL_reference": elb,
        "EL_error": el - elb if el is not None and elb is not None else None,
        "EL_error_nominal": el - bel.EL_over_E1 if el is not None else None,
    }


def swe1d_ladder(cells: Sequence[int]) -> list[dict[str, Any]]:
    """The 1D model's steady default jump at each cell count, against Belanger.

    Parameters
    ----------
    cells : sequence of int
        Cell counts (channel 20 y2 = 10.4 m long).

    Returns
    -------
    list of dict
        ``method = "swe1d"``, ``resolution`` (cells), ``status``, ``wall_time_s``, ``y2``,
        ``y2_reference``, ``y2_error``, ``EL_over_E1``, ``EL_reference``, ``EL_error``,
        ``n_steps``; a failure gives ``status = "failed"`` and its ``message``.
    """
    from reference.errors import SolverError
    from reference.swe1d.jump import JumpScene, solve_jump_swe1d

    bel = _belanger()
    rows = []
    for n in cells:
        row: dict[str, Any] = {"method": "swe1d", "resolution": n, "resolution_unit": "cells",
                               "source": "ran"}
        t0 = time.perf_counter()
        try:
            sol = solve_jump_swe1d(JumpScene(Y1, bel.v1), cells=int(n))
        except SolverError as exc:
            rows.append(row | {"status": "failed", "message": str(exc),
                               "wall_time_s": time.perf_counter() - t0})
            continue
        rows.append(row | {"status": "ok", "message": None,
                           "wall_time_s": time.perf_counter() - t0, "n_steps": sol.n_steps,
                           "y2": sol.y2, "y2_reference": bel.y2,
                           "y2_error": sol.y2 / bel.y2 - 1.0, "EL_over_E1": sol.EL_over_E1,
                           "EL_reference": bel.EL_over_E1,
                           "EL_error": sol.EL_over_E1 - bel.EL_over_E1})
    return rows


def clawpack_ladder(cells: Sequence[int]) -> list[dict[str, Any]]:
    """PyClaw on the same jump (10 m, 20 s, CFL 0.9, step smeared over 1 m) per cell count;
    ``[]`` when Clawpack is not installed. y2 is PyClaw's ``y2_num`` (median depth of the
    last 20 % of cells), E_L/E1 from it with the inflow's q; wall time of its evolve calls."""
    from reference.hydraulics import specific_energy
    from reference.peers.pyclaw_jump import pyclaw_available, run_pyclaw_jump

    if not pyclaw_available():
        return []
    bel = _belanger()
    rows = []
    for n in cells:
        row: dict[str, Any] = {"method": "clawpack", "resolution": n,
                               "resolution_unit": "cells", "source": "ran"}
        try:
            out = run_pyclaw_jump(Y1, bel.v1, bel.y2, length=10.0, cells=int(n), t_end=20.0,
                                  cfl=0.9, step_width=1.0)
        except (ValueError, RuntimeError) as exc:
            rows.append(row | {"status": "failed", "message": str(exc)})
            continue
        y2 = float(out["y2_num"])
        el = 1.0 - float(specific_energy(y2, bel.q)) / bel.E1
        rows.append(row | {"status": "ok", "message": None,
                           "wall_time_s": float(out["wall_time_s"]),
                           "n_steps": int(out["n_steps"]), "y2": y2, "y2_reference": bel.y2,
                           "y2_error": y2 / bel.y2 - 1.0, "EL_over_E1": el,
                           "EL_reference": bel.EL_over_E1, "EL_error": el - bel.EL_over_E1})
    return rows


def peers_installed() -> dict[str, bool]:
    """Which optional peers import here: ``{"clawpack": ..., "pysph": ...}``."""
    from reference.peers.pyclaw_jump import pyclaw_available

    return {"clawpack": pyclaw_available(),
            "pysph": importlib.util.find_spec("pysph") is not None}


def accuracy_suite(particles_per_y1: Sequence[float], t_end: float, average: float,
                   cells: Sequence[int], clawpack_cells: Sequence[int],
                   sph_default: Mapping[str, Any] | None = None, threads: int | None = None,
                   progress: Callable[[str], Callable[..., None] | None] | None = None,
                   run_sph: Callable[..., dict[str, Any]] | None = None) -> dict[str, Any]:
    """The accuracy suite: error against wall time for SPH, the 1D model and the installed peers.

    Parameters
    ----------
    particles_per_y1 : sequence of float
        SPH resolutions; the one of ``sph_default`` (if given) is taken from it.
    t_end, average : float
        SPH simulated time and averaging window [s] of the points that run here.
    cells, clawpack_cells : sequence of int
        The 1D model's and PyClaw's cell counts.
    sph_default : mapping, optional
        The report's ``sph_default`` result.
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(label) -> a progress callback for that SPH run.
    run_sph : callable, optional
        run_sph(F1, particles_per_y1, t_end, average, threads=, progress=) (default
        :func:`validation.suites.froude.run_sph_point`; a fake in the unit tests).

    Returns
    -------
    dict
        ``rows`` (SPH, swe1d, clawpack rows; :func:`sph_row`, :func:`swe1d_ladder`,
        :func:`clawpack_ladder`), ``peers`` (:func:`peers_installed`),
        ``total_wall_time_s``.
    """
    if run_sph is None:
        from validation.suites.froude import run_sph_point as run_sph
    t0 = time.perf_counter()
    rows = []
    reuse = (sph_default.get("particles_per_y1") if sph_default is not None
             and sph_default.get("viscosity") == FLUME_VISCOSITY else None)
    for ppy in sorted(particles_per_y1):
        if ppy == reuse:
            rows.append(sph_row(sph_default, source="sph_default"))  # type: ignore[arg-type]
            continue
        cb = progress(f"accuracy SPH {ppy:g} per y1") if progress is not None else None
        rows.append(sph_row(run_sph(F1, ppy, t_end, average, threads=threads, progress=cb)))
    rows += swe1d_ladder(cells)
    rows += clawpack_ladder(clawpack_cells)
    return {"rows": rows, "peers": peers_installed(),
            "total_wall_time_s": time.perf_counter() - t0}


def chart_data(result: Mapping[str, Any]) -> dict[str, Any]:
    """The series of :func:`plot_accuracy`: per method, the points that ran.

    Returns
    -------
    dict
        ``series``: list of ``{method, label, wall, y2_error, EL_error, resolution,
        nominal}`` (absolute errors floored at ``ERROR_FLOOR``; lists; ``nominal``: the SPH
        errors against the nominal inflow, or None); ``floored``: whether any point sits on
        the floor; ``missing``: legend text of peers not installed (e.g. "PySPH: not
        installed"); ``failed``: ``[(method, resolution, message)]``.
    """
    labels = {"sph": "SPH (Belanger of the measured inflow)", "swe1d": "1D TVD-MacCormack",
              "clawpack": "Clawpack (PyClaw Roe + MC)"}
    rows = result["rows"]
    series, floored = [], False
    for m in ("sph", "swe1d", "clawpack"):
        ok = [r for r in rows if r["method"] == m and r["status"] == "ok"
              and r.get("wall_time_s") is not None and r.get("y2_error") is not None]
        if not ok:
            continue
        ys = [abs(r["y2_error"]) for r in ok]
        es = [abs(r["EL_error"]) for r in ok]
        floored = floored or min(ys + es) < ERROR_FLOOR
        nominal = None
        if m == "sph":
            nominal = {"y2_error": [max(abs(r["y2_error_nominal"]), ERROR_FLOOR) for r in ok],
                       "EL_error": [max(abs(r["EL_error_nominal"]), ERROR_FLOOR) for r in ok]}
        series.append({"method": m, "label": labels[m],
                       "wall": [r["wall_time_s"] for r in ok],
                       "y2_error": [max(v, ERROR_FLOOR) for v in ys],
                       "EL_error": [max(v, ERROR_FLOOR) for v in es],
                       "resolution": [r["resolution"] for r in ok], "nominal": nominal})
    peers = result.get("peers", {})
    missing = [f"{name}: not installed" for key, name in (("clawpack", "Clawpack"),
                                                           ("pysph", "PySPH"))
               if not peers.get(key)]
    if peers.get("pysph"):
        missing.append("PySPH: installed, no flume case for it yet (not run)")
    failed = [(r["method"], r["resolution"], r.get("message") or "") for r in rows
              if r["status"] == "failed"]
    return {"series": series, "floored": floored, "missing": missing, "failed": failed}


def plot_accuracy(result: Mapping[str, Any], path: str | Path) -> Path:
    """Error against wall time, log-log: abs(y2 / y2_ref - 1) and abs(E_L/E1 - ref), each
    point labelled with its resolution; peers that are not installed named in the legend.

    Parameters
    ----------
    result : mapping
        An :func:`accuracy_suite` result.
    path : str or Path
        The PNG to write.

    Returns
    -------
    Path
    """
    import matplotlib.ticker

    from validation.plots import pyplot

    plt = pyplot()

    d = chart_data(result)
    path = Path(path)
    style = {"sph": "bo-", "swe1d": "gs-", "clawpack": "m^-"}
    unit = {"sph": "/y1", "swe1d": "", "clawpack": ""}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, ylab in ((axes[0], "y2_error", "abs(y2 / y2_ref - 1)"),
                          (axes[1], "EL_error", "abs(E_L/E1 - ref)")):
        for s in d["series"]:
            ax.loglog(s["wall"], s[key], style[s["method"]], ms=5, label=s["label"])
            for w, e, n in zip(s["wall"], s[key], s["resolution"], strict=True):
                ax.annotate(f"{n:g}{unit[s['method']]}", (w, e), fontsize=6,
                            textcoords="offset points", xytext=(3, 3))
            if s["nominal"] is not None:
                ax.loglog(s["wall"], s["nominal"][key], "bo", mfc="none", ms=6,
                          label="SPH (Belanger of the nominal inflow)")
        for text in d["missing"]:
            ax.plot([], [], " ", label=text)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel(ylab)
        ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
        ax.legend(fontsize=6)
    axes[0].set_title("Default jump (F1 = 4): y2 error against cost", fontsize=10)
    axes[1].set_title("E_L/E1 error against cost", fontsize=10)
    notes = []
    if d["floored"]:
        notes.append(f"errors below {ERROR_FLOOR:g} drawn at {ERROR_FLOOR:g}")
    notes += [f"{m} at {n:g} failed: {msg[:90]}" for m, n, msg in d["failed"]]
    if notes:
        fig.text(0.01, 0.01, "; ".join(notes), fontsize=6)
    fig.tight_layout(rect=(0, 0.05 if notes else 0, 1, 1))
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


ACCURACY_KEYS = ["method", "resolution", "resolution_unit", "status", "source", "t_end",
                 "wall_time_s", "n_particles", "n_steps", "y2", "y2_std", "y2_reference",
                 "y2_error", "y2_error_nominal", "EL_over_E1", "EL_reference", "EL_error",
                 "EL_error_nominal", "message"]


def headline(result: Mapping[str, Any]) -> tuple[str, str]:
    """report.md's line: (suite label, each method's errors and wall times)."""
    parts = []
    rows = result["rows"]
    for m in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == m]
        if m != "sph":  # a grid ladder: its coarsest and finest grid
            mine = [mine[0], mine[-1]] if len(mine) > 1 else mine
        for r in mine:
            res = f"{m} {r['resolution']:g}{' per y1' if m == 'sph' else ' cells'}"
            if r["status"] != "ok" or r.get("y2_error") is None:
                parts.append(f"{res}: {r['status']}")
                continue
            parts.append(f"{res}: y2 {r['y2_error']:+.1e}, E_L/E1 {r['EL_error']:+.1e}, "
                         f"{r['wall_time_s']:.3g} s")
    missing = chart_data(result)["missing"]
    return ("accuracy vs speed (F1 = 4)", "; ".join(parts + missing).replace("|", "/"))


def html_section(result: Mapping[str, Any], chart: str | None) -> list[str]:
    """The report page's section: an explanation, the table, the chart."""
    import html

    from validation.tables import table_html

    missing = chart_data(result)["missing"]
    img = [f"<img src='{chart}' alt='accuracy against speed'>"] if chart else []
    return [
        "<h2>Accuracy against speed: the default jump (smooth bed, F1 = 4)</h2>",
        "<p>Error against Belanger and wall time of each method at several resolutions: "
        "SPH (particles per y1; its reference is Belanger of its measured inflow, the "
        "nominal inflow's errors beside it; the resolution of the SPH default case is that "
        "run, not run again), the 1D model (cells, run to its steady state) and Clawpack's "
        "PyClaw (cells, 20 s from a step smeared over 1 m; y2 its mean depth over the last "
        "20 % of cells). Errors: y2 relative, E_L/E1 absolute."
        + (" Peers: " + html.escape(", ".join(missing)) + "." if missing else "") + "</p>",
        "<div style='overflow-x:auto'>" + table_html(list(result["rows"]), ACCURACY_KEYS)
        + "</div>", *img]
