"""The report's Froude suite: the smooth bed at F1 = 2-8, SPH and the 1D model against Belanger.

Each point is data/scenes/smooth_f4.toml (y1 = 0.1 m, the tailgate holding the toe at 1 m)
with the inflow velocity set for the point's F1 (:func:`froude_case`), run with

- SPH: the flume of :mod:`sph.scenarios.flume` with the report's closure (``FLUME_VISCOSITY``, the
  eddy viscosity, as the report's SPH default case), measured over the last ``average``
  seconds: y2 and E_L/E1 (mean ± std), the measured inflow (y1, F1 midway between the gate
  and the toe), the toe, the tailwater;
- the 1D model (:func:`validation.run_scene.run_case`, the scene's tailgate and cells);
- Belanger for the scene's *nominal* inflow and for SPH's *measured* inflow.

The F1 = 4 point is the report's ``sph_default`` result when that suite ran at the same
resolution (:func:`reusable`): it is not run twice. A run that the health check stopped, or
whose measurement failed (a subcritical "inflow" under a drowned jump), is a row with
``sph_status = "failed"`` and the message.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from reference.atomic import atomic_savefig
from validation.compare import relative_error
from validation.datasets import DATA_DIR
from validation.defaults import FLUME_VISCOSITY

SCENE = DATA_DIR / "scenes" / "smooth_f4.toml"
FROUDES = (2.0, 4.0, 6.0, 8.0)
# Channel length for the 1D model [m]: the scene's 6 m at F1 = 4 is 1 m to the toe, the
# jump (USBR 6.1 y2) and 3.5 y2 downstream; the same ratios at other F1 (F1 = 8: 12 m).
LENGTH_OVER_Y2 = 9.6
# quick: 5 particles per y1 at F1 = 2 and 8 only (F1 = 4 is the report's sph_default);
# F1 = 8 is cut to 0.3 s: its flume (9.1 m, 27 500 particles, c0 = 79 m/s) costs about
# 370 s of one thread per simulated second at 5 particles per y1 (measured: 0.4 s in 145 s),
# so the quick point shows whether the start-up survives, not a steady jump (F1 = 2 for 3 s
# costs 15 s). full: 10 particles per y1 at every F1, 4 s averaged over 1.5 s (the
# sph_default full case's settings; at 5 per y1 and 3 s the F1 = 6 and 8 jumps drowned at
# the gate, docs/validation.md).
FROUDE_SUITE: dict[str, dict[str, Any]] = {
    "quick": {"froudes": [2.0, 8.0], "particles_per_y1": 5.0,
              "t_end": {"2": 3.0, "8": 0.3}, "average": {"2": 1.0, "8": 0.1}},
    "full": {"froudes": list(FROUDES), "particles_per_y1": 10.0,
             "t_end": {"2": 4.0, "4": 4.0, "6": 4.0, "8": 4.0},
             "average": {"2": 1.5, "4": 1.5, "6": 1.5, "8": 1.5}},
}


# a mean toe upstream of this fraction of its target: the jump has crept to the gate (F1 = 6
# at 5 per y1: 0.17 m for 1.0 m), the y1 section lies in the roller
DROWNED_TOE_FRACTION = 0.5
# a run shorter than this [s] measures its start-up, not a jump (the quick F1 = 8 point)
SHORT_RUN_S = 1.5


def _key(f1: float) -> str:
    return f"{f1:g}"


def froude_case(f1: float, base: Any = None) -> Any:
    """The smooth-bed scene at inflow Froude number ``f1`` (y1, the gate and the toe target
    as in data/scenes/smooth_f4.toml; v1 = F1 sqrt(g y1); the channel ``LENGTH_OVER_Y2`` y2
    long and at least the scene's).

    Parameters
    ----------
    f1 : float
        Inflow Froude number, > 1.
    base : reference.scene.Case, optional
        The case to change (default: smooth_f4.toml's).

    Returns
    -------
    reference.scene.Case

    Raises
    ------
    InputError
        For F1 <= 1 or not finite.
    """
    from reference.errors import InputError
    from reference.hydraulics import conjugate_depth_downstream
    from reference.scene import case_from_dict, load_case

    if not (isinstance(f1, int | float) and math.isfinite(f1) and f1 > 1.0):
        raise InputError(f"froude suite: F1 = {f1!r} must be a number > 1")
    case = load_case(SCENE) if base is None else base
    d = case.to_dict()
    y1, g = d["inflow"]["y1"], d["fluid"]["g"]
    d["inflow"] = {"y1": y1, "v1": f1 * math.sqrt(g * y1)}
    y2 = float(conjugate_depth_downstream(y1, f1))
    d["channel"]["length"] = max(d["channel"]["length"], math.ceil(LENGTH_OVER_Y2 * y2))
    d["name"] = f"{d['name']}_F{_key(f1)}"
    return case_from_dict(d, source=f"froude suite, F1 = {f1:g}")


def run_sph_point(f1: float, particles_per_y1: float, t_end: float, average: float,
                  threads: int | None = None,
                  progress: Callable[..., None] | None = None) -> dict[str, Any]:
    """One SPH point: the flume of :func:`froude_case` (the report's closure,
    :data:`validation.defaults.FLUME_VISCOSITY`) measured.

    Parameters
    ----------
    f1 : float
        Inflow Froude number.
    particles_per_y1 : float
        Resolution: dx = y1 / particles_per_y1 [m].
    t_end, average : float
        Simulated time and the averaging window at its end [s].
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s).

    Returns
    -------
    dict
        The shape of the report's ``sph_default`` result: ``dx, particles_per_y1, t_end,
        average, viscosity, scene`` and ``summary`` (the :class:`sph.scenarios.flume.FlumeRun`
        summary plus ``y1_injected``, ``F1_nominal``, ``target_toe``, ``y2_belanger_nominal``), or
        ``error`` (the health check's message, or why the measurement failed) and
        ``wall_time_s`` for a failed run.
    """
    from reference.errors import InputError, SolverError
    from sph.scenarios.flume import flume_from_case
    from validation.run_scene import run_sph_flume, with_sph_numerics

    case = with_sph_numerics(froude_case(f1), particles_per_y1=particles_per_y1,
                             viscosity=FLUME_VISCOSITY, t_end=t_end, average=average,
                             threads=threads, stop="fixed")
    sc = case.scene
    flume = flume_from_case(case)
    base = {"scene": sc.name, "dx": flume.dx, "particles_per_y1": particles_per_y1,
            "t_end": t_end, "average": average, "viscosity": FLUME_VISCOSITY, "c0": flume.c0}
    t0 = time.perf_counter()
    try:
        res = run_sph_flume(case, flume, progress=progress).result
    except SolverError as exc:
        return base | {"error": str(exc), "wall_time_s": time.perf_counter() - t0}
    except InputError as exc:
        # measured at F1 = 8, 5 per y1, 3 s: the run finished, the jump drowned at the gate
        # and the inflow read between gate and toe was subcritical (F1 = 0.79), so
        # sph.scenarios.flume.summarise's Belanger of it raised: a failed point, with what happened
        return base | {"error": f"the run reached t = {t_end:g} s but its measurement "
                                f"failed: {exc} (the stream read between the gate and the toe "
                                "is subcritical: the jump is drowned at the gate)",
                       "wall_time_s": time.perf_counter() - t0}
    s = dict(res.summary)
    s.update({"y1_injected": flume.y1_eff, "F1_nominal": sc.froude, "target_toe": flume.toe,
              "y2_belanger_nominal": sc.y2_belanger})
    return base | {"summary": s}


def run_swe1d_point(f1: float) -> dict[str, Any]:
    """The 1D model on :func:`froude_case` (``run_case(case, "swe1d")``); a failure gives
    ``{"error": message}``."""
    from reference.errors import InputError, SolverError
    from validation.run_scene import run_case

    try:
        return run_case(froude_case(f1), "swe1d")
    except (InputError, SolverError) as exc:
        return {"error": str(exc)}


def _sub(a: float | None, b: float | None) -> float | None:
    return a - b if a is not None and b is not None else None


def froude_row(f1: float, sph: Mapping[str, Any] | None, swe1d: Mapping[str, Any] | None,
               y1: float = 0.1, g: float = 9.81, source: str = "ran") -> dict[str, Any]:
    """One row of the suite's table: SPH, the 1D model and Belanger at one F1, with errors.

    Parameters
    ----------
    f1 : float
        Nominal inflow Froude number.
    sph : mapping or None
        A :func:`run_sph_point` (or report ``sph_default``) result; None: SPH not run here.
    swe1d : mapping or None
        A :func:`run_swe1d_point` result; None: not run.
    y1, g : float
        Nominal inflow depth [m] and gravity [m/s^2] (Belanger's nominal reference).
    source : str
        Where the SPH result came from ("ran", or the suite it was reused from).

    Returns
    -------
    dict
        ``F1``; ``y2_belanger``, ``EL_over_E1_belanger`` (nominal inflow); ``sph_status``
        ("ok", "failed", "not run"), ``sph_message``, ``sph_source``, the SPH settings
        (``particles_per_y1, dx, t_end, average``), ``sph_<q>`` and ``sph_<q>_std`` for q in
        y1, F1, y2, EL_over_E1, x_toe, tailwater, ``target_toe``, ``steady``,
        ``n_particles``, ``n_steps``, ``sph_wall_time_s``; Belanger of the measured inflow
        ``y2_belanger_measured``, ``EL_over_E1_belanger_measured``; errors
        ``sph_y2_error_measured``, ``sph_y2_error_nominal`` (relative), ``sph_EL_error_measured``,
        ``sph_EL_error_nominal`` (absolute); ``sph_note`` where the toe sits at the gate
        (mean toe below ``DROWNED_TOE_FRACTION`` of its target); ``swe1d_status``, ``swe1d_y2``,
        ``swe1d_EL_over_E1``, ``swe1d_y2_error`` (relative), ``swe1d_EL_error`` (absolute),
        ``swe1d_wall_time_s``. Missing values are None.
    """
    from reference.hydraulics import belanger

    b = belanger(y1, f1 * math.sqrt(g * y1), g)
    row: dict[str, Any] = {"F1": f1, "y2_belanger": b.y2, "EL_over_E1_belanger": b.EL_over_E1}
    if sph is None:
        row |= {"sph_status": "not run", "sph_message": None, "sph_source": None}
    else:
        row |= {k: sph.get(k) for k in ("particles_per_y1", "dx", "t_end", "average")}
        row["sph_source"] = source
        if "error" in sph:
            row |= {"sph_status": "failed", "sph_message": sph["error"],
                    "sph_wall_time_s": sph.get("wall_time_s")}
        else:
            s = sph["summary"]
            row |= {"sph_status": "ok", "sph_message": None}
            for q in ("y1", "F1", "y2", "EL_over_E1", "x_toe", "tailwater"):
                row[f"sph_{q}"] = s.get(q)
                row[f"sph_{q}_std"] = s.get(f"{q}_std")
            row |= {"target_toe": s.get("target_toe"), "steady": s.get("steady"),
                    "n_particles": s.get("n_particles"), "n_steps": s.get("n_steps"),
                    "sph_wall_time_s": s.get("wall_time_s"),
                    "y2_belanger_measured": s.get("y2_belanger"),
                    "EL_over_E1_belanger_measured": s.get("EL_over_E1_belanger")}
            toe, target = s.get("x_toe"), s.get("target_toe")
            if toe is not None and target and toe < DROWNED_TOE_FRACTION * target:
                row["sph_note"] = (
                    f"toe at {toe:.2f} m for a {target:g} m target: the jump sits at the gate "
                    "(drowned), so the 'measured inflow' is read inside the roller and the "
                    "errors against it mean nothing")
            row |= {"sph_y2_error_measured": relative_error(s.get("y2"), s.get("y2_belanger")),
                    "sph_y2_error_nominal": relative_error(s.get("y2"), b.y2),
                    "sph_EL_error_measured": _sub(s.get("EL_over_E1"),
                                                  s.get("EL_over_E1_belanger")),
                    "sph_EL_error_nominal": _sub(s.get("EL_over_E1"), b.EL_over_E1)}
    if swe1d is None:
        row["swe1d_status"] = "not run"
    elif "error" in swe1d:
        row |= {"swe1d_status": "failed", "swe1d_message": swe1d["error"]}
    else:
        row |= {"swe1d_status": "ok", "swe1d_y2": swe1d.get("y2"),
                "swe1d_EL_over_E1": swe1d.get("EL_over_E1"),
                "swe1d_y2_error": relative_error(swe1d.get("y2"), b.y2),
                "swe1d_EL_error": _sub(swe1d.get("EL_over_E1"), b.EL_over_E1),
                "swe1d_wall_time_s": swe1d.get("wall_time_s")}
    return row


def reusable(sd: Mapping[str, Any] | None, particles_per_y1: float) -> bool:
    """Whether a report ``sph_default`` result can stand for this suite's F1 = 4 point: same
    resolution and closure (:data:`validation.defaults.FLUME_VISCOSITY`; its scene is
    smooth_f4.toml, the F1 = 4 case)."""
    return (sd is not None and sd.get("particles_per_y1") == particles_per_y1
            and sd.get("viscosity") == FLUME_VISCOSITY)


def froude_suite(froudes: Sequence[float], particles_per_y1: float,
                 t_end: Mapping[str, float], average: Mapping[str, float],
                 sph_default: Mapping[str, Any] | None = None, threads: int | None = None,
                 progress: Callable[[str], Callable[..., None] | None] | None = None,
                 run_sph: Callable[..., dict[str, Any]] | None = None,
                 run_swe1d: Callable[[float], dict[str, Any]] | None = None
                 ) -> dict[str, Any]:
    """The Froude suite: SPH and the 1D model against Belanger over F1.

    Parameters
    ----------
    froudes : sequence of float
        The F1 at which SPH runs (the 1D model runs at these and at 4 when ``sph_default``
        is given).
    particles_per_y1 : float
        SPH resolution.
    t_end, average : mapping
        Per F1 (key ``f"{F1:g}"``): simulated time and averaging window [s].
    sph_default : mapping, optional
        The report's ``sph_default`` result: the F1 = 4 point where :func:`reusable`.
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(label) -> a progress callback for that SPH run.
    run_sph, run_swe1d : callable, optional
        The runners (default :func:`run_sph_point`, :func:`run_swe1d_point`; fakes in the
        unit tests).

    Returns
    -------
    dict
        ``rows``: :func:`froude_row` per F1, sorted; ``particles_per_y1``;
        ``total_wall_time_s``.
    """
    run_sph = run_sph_point if run_sph is None else run_sph
    run_swe1d = run_swe1d_point if run_swe1d is None else run_swe1d
    t0 = time.perf_counter()
    points: dict[float, tuple[Any, str]] = {}
    for f1 in froudes:
        k = _key(f1)
        if f1 == 4.0 and reusable(sph_default, particles_per_y1):
            continue
        cb = progress(f"froude F1 = {k}") if progress is not None else None
        points[float(f1)] = (run_sph(f1, particles_per_y1, t_end[k], average[k],
                                     threads=threads, progress=cb), "ran")
    if reusable(sph_default, particles_per_y1):
        points[4.0] = (sph_default, "sph_default")
    rows = []
    for f1 in sorted(points):
        sph, source = points[f1]
        rows.append(froude_row(f1, sph, run_swe1d(f1), source=source))
    return {"rows": rows, "particles_per_y1": particles_per_y1,
            "total_wall_time_s": time.perf_counter() - t0}


FROUDE_KEYS = ["F1", "sph_status", "sph_source", "particles_per_y1", "t_end", "sph_y1",
               "sph_F1", "sph_y2", "sph_y2_std", "y2_belanger_measured", "y2_belanger",
               "sph_y2_error_measured", "sph_y2_error_nominal", "sph_EL_over_E1",
               "sph_EL_over_E1_std", "EL_over_E1_belanger_measured", "EL_over_E1_belanger",
               "sph_EL_error_measured", "sph_EL_error_nominal", "sph_x_toe", "sph_x_toe_std",
               "sph_tailwater", "steady", "n_particles", "n_steps", "sph_wall_time_s",
               "swe1d_y2", "swe1d_y2_error", "swe1d_EL_over_E1", "swe1d_EL_error",
               "swe1d_wall_time_s"]


def _short(r: Mapping[str, Any]) -> bool:
    return r.get("sph_status") == "ok" and (r.get("t_end") or math.inf) < SHORT_RUN_S


def chart_data(rows: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """What :func:`plot_froude_suite` draws, from the rows (JSON copies welcome).

    Returns
    -------
    dict
        ``belanger``: ``{F1, y2, EL}`` over a fine F1 grid 1.5-8.5 (lists);
        ``sph``: ``{F1, y2, y2_std, EL, EL_std, y2_measured_ref, EL_measured_ref}`` of the
        rows that ran for at least ``SHORT_RUN_S``; ``sph_short``: ``{F1, y2, EL}`` of the
        shorter (start-up) runs; ``sph_failed``: ``[(F1, message)]``; ``swe1d``: ``{F1, y2,
        EL}``.
    """
    import numpy as np

    from reference.hydraulics import conjugate_depth_downstream, relative_loss

    f = np.linspace(1.5, 8.5, 71)
    y1 = 0.1
    ok = [r for r in rows if r.get("sph_status") == "ok" and not _short(r)]
    short = [r for r in rows if _short(r)]
    one_d = [r for r in rows if r.get("swe1d_status") == "ok"]
    return {
        "belanger": {"F1": f.tolist(),
                     "y2": (np.asarray(conjugate_depth_downstream(y1, f)) / y1).tolist(),
                     "EL": np.asarray(relative_loss(f)).tolist()},
        "sph": {"F1": [r["F1"] for r in ok],
                "y2": [r["sph_y2"] / y1 for r in ok],
                "y2_std": [(r.get("sph_y2_std") or 0.0) / y1 for r in ok],
                "EL": [r["sph_EL_over_E1"] for r in ok],
                "EL_std": [r.get("sph_EL_over_E1_std") or 0.0 for r in ok],
                "y2_measured_ref": [(r.get("y2_belanger_measured") or math.nan) / y1
                                    for r in ok],
                "EL_measured_ref": [r.get("EL_over_E1_belanger_measured") for r in ok]},
        "sph_short": {"F1": [r["F1"] for r in short], "y2": [r["sph_y2"] / y1 for r in short],
                      "EL": [r["sph_EL_over_E1"] for r in short]},
        "sph_failed": [(r["F1"], r.get("sph_message") or "") for r in rows
                       if r.get("sph_status") == "failed"],
        "swe1d": {"F1": [r["F1"] for r in one_d], "y2": [r["swe1d_y2"] / y1 for r in one_d],
                  "EL": [r["swe1d_EL_over_E1"] for r in one_d]},
    }


def plot_froude_suite(result: Mapping[str, Any], path: str | Path) -> Path:
    """Two panels against F1: y2 / y1 and E_L/E1, SPH (mean ± std, with Belanger of its
    measured inflow as open marks), the 1D model and Belanger's curves; failed SPH runs as
    red crosses on the axis, their messages in the caption.

    Parameters
    ----------
    result : mapping
        A :func:`froude_suite` result.
    path : str or Path
        The PNG to write.

    Returns
    -------
    Path
    """
    from validation.plots import pyplot

    plt = pyplot()

    d = chart_data(result["rows"])
    path = Path(path)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    b, s, w = d["belanger"], d["sph"], d["swe1d"]
    a1.plot(b["F1"], b["y2"], "k-", lw=1, label="Belanger (nominal inflow)")
    a2.plot(b["F1"], b["EL"], "k-", lw=1, label="Belanger (nominal inflow)")
    a1.plot(w["F1"], w["y2"], "gs", mfc="none", label="1D model")
    a2.plot(w["F1"], w["EL"], "gs", mfc="none", label="1D model")
    ppy = result.get("particles_per_y1")
    lab = f"SPH, {ppy:g} per y1 (mean ± std)" if ppy else "SPH (mean ± std)"
    a1.errorbar(s["F1"], s["y2"], yerr=s["y2_std"], fmt="bo", capsize=3, label=lab)
    a2.errorbar(s["F1"], s["EL"], yerr=s["EL_std"], fmt="bo", capsize=3, label=lab)
    a1.plot(s["F1"], s["y2_measured_ref"], "b^", mfc="none",
            label="Belanger of SPH's measured inflow")
    a2.plot(s["F1"], [math.nan if v is None else v for v in s["EL_measured_ref"]], "b^",
            mfc="none", label="Belanger of SPH's measured inflow")
    sh = d["sph_short"]
    if sh["F1"]:
        a1.plot(sh["F1"], sh["y2"], "o", color="0.5", mfc="none", ms=8,
                label=f"SPH start-up only (< {SHORT_RUN_S:g} s)")
        a2.plot(sh["F1"], sh["EL"], "o", color="0.5", mfc="none", ms=8,
                label=f"SPH start-up only (< {SHORT_RUN_S:g} s)")
    if d["sph_failed"]:
        ff = [f for f, _ in d["sph_failed"]]
        a1.plot(ff, [0.0] * len(ff), "rx", ms=10, clip_on=False, label="SPH failed")
        a2.plot(ff, [0.0] * len(ff), "rx", ms=10, clip_on=False, label="SPH failed")
        msgs = "; ".join(f"F1 = {f:g}: {m[:110]}" for f, m in d["sph_failed"])
        fig.text(0.01, 0.01, "SPH failed at " + msgs, fontsize=6, wrap=True)
    a1.set_ylabel("y2 / y1")
    a2.set_ylabel("E_L / E1")
    for ax in (a1, a2):
        ax.set_xlabel("F1 (nominal)")
        ax.set_ylim(bottom=0.0)
        ax.legend(fontsize=7)
    a1.set_title("Smooth bed: sequent depth", fontsize=10)
    a2.set_title("Smooth bed: relative energy loss", fontsize=10)
    fig.tight_layout(rect=(0, 0.06 if d["sph_failed"] else 0, 1, 1))
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def _pct(v: float | None, digits: int = 1) -> str:
    return "n/a" if v is None else f"{100 * v:+.{digits}f} %"


def headline(result: Mapping[str, Any]) -> tuple[str, str]:
    """report.md's line: (suite label, per-F1 errors of SPH and the 1D model)."""
    parts = []
    for r in result["rows"]:
        f = f"F1 = {r['F1']:g}: "
        if r["sph_status"] == "failed":
            sph = f"SPH failed ({(r.get('sph_message') or '')[:80]})"
        elif r["sph_status"] == "ok":
            sph = (f"SPH y2 {_pct(r.get('sph_y2_error_measured'))} (measured inflow), "
                   f"{_pct(r.get('sph_y2_error_nominal'))} (nominal), E_L/E1 "
                   f"{r['sph_EL_error_measured']:+.3f}" if r.get("sph_EL_error_measured")
                   is not None else "SPH: no measurement")
            if r.get("t_end") is not None:
                sph += f" ({r['t_end']:g} s{', start-up only' if _short(r) else ''})"
            if r.get("sph_note"):
                sph += f", toe at the gate ({r['sph_x_toe']:.2f} m)"
        else:
            sph = "SPH not run"
        one_d = (f"1D y2 {r['swe1d_y2_error']:+.1e}" if r.get("swe1d_status") == "ok"
                 else f"1D {r.get('swe1d_status')}")
        parts.append(f + sph + "; " + one_d)
    ppy = result.get("particles_per_y1")
    # a table cell of report.md: no pipes
    return (f"smooth bed F1 = 2-8, SPH ({ppy:g} per y1) and 1D vs Belanger",
            "; ".join(parts).replace("|", "/"))


def html_section(result: Mapping[str, Any], chart: str | None) -> list[str]:
    """The report page's section: an explanation, the table, the chart, failed runs."""
    import html

    from validation.tables import table_html

    rows = result["rows"]
    fails = [f"<p><b>SPH failed at F1 = {r['F1']:g}</b>: {html.escape(r['sph_message'] or '')}"
             "</p>" for r in rows if r["sph_status"] == "failed"]
    fails += [f"<p><b>F1 = {r['F1']:g}</b>: {html.escape(r['sph_note'])}</p>" for r in rows
              if r.get("sph_note")]
    short = [r for r in rows if _short(r)]
    fs = ", ".join(f"{r['F1']:g}" for r in short)
    ts = ", ".join(f"{r['t_end']:g} s" for r in short)
    note = (f"<p>F1 = {fs}: a start-up run only ({ts}; the quick report cannot "
            "afford more: its flume costs minutes per simulated second), so its figures are "
            "those of the initial state, not of a developed jump.</p>" if short else "")
    img = [f"<img src='{chart}' alt='SPH and 1D against Belanger over F1'>"] if chart else []
    return [
        "<h2>Smooth bed, F1 = 2-8: SPH and the 1D model against Belanger</h2>",
        "<p>data/scenes/smooth_f4.toml with v1 = F1 sqrt(g y1) (y1 = 0.1 m, the tailgate "
        "holding the toe at 1 m; SPH with the eddy-viscosity closure, each figure the mean ± std "
        "over the last <i>average</i> seconds). SPH's errors against Belanger of its "
        "<i>measured</i> inflow (y1, q / y1 midway between the gate and the toe) and of the "
        "nominal inflow; the 1D model against the nominal Belanger. The F1 = 4 point is the "
        "SPH default case above (not run again) where it ran at this resolution.</p>",
        note, "<div style='overflow-x:auto'>" + table_html(list(rows), FROUDE_KEYS) + "</div>",
        *img, *fails]
