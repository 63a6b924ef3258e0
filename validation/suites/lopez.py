"""The source paper's validation case in SPH: the Lopez et al. (2010) reservoir release.

:func:`lopez_suite` runs ``data/scenes/lopez2010.toml`` (:mod:`sph.scenarios.reservoir`),
optionally at a coarser spacing and a shorter time for a quick report, and compares y1, v1, F1 and
y2 at
5, 10, 15 and 20 s with the source paper's Table 1 (``data/lopez2010_table1.csv``: its SPH1
and SPH2 columns and Belanger's y2 of its y1, F1). :func:`plot_lopez` draws y2(t) with the
paper's points and the free-surface profiles at the table times (the paper's Figs. 4 and 5).
Everything returned is JSON-ready (NaN where a measurement found nothing; callers clean it).
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from reference.atomic import atomic_savefig
from reference.scene import load_case
from sph.scenarios.reservoir import ReservoirResult, reservoir_from_case, run_reservoir
from validation.datasets import DATA_DIR, lopez2010_table1

SCENE = DATA_DIR / "scenes" / "lopez2010.toml"
QUICK_DX = 0.5  # m: 2 particles in the 1 m opening; 20 s in about 7 min on one shared thread


def _rel(a: float, b: float) -> float:
    return a / b - 1.0 if (math.isfinite(a) and math.isfinite(b) and b != 0) else math.nan


def paper_table() -> dict[str, list[float]]:
    """The source paper's Table 1 as lists: t, y1, v1, F1, y2_analytic, y2_sph1, y2_sph2."""
    d = lopez2010_table1()
    return {"t": d["t_s"].tolist(), "y1": d["y1_m"].tolist(), "v1": d["v1_m_s"].tolist(),
            "F1": d["F1"].tolist(), "y2_analytic": d["y2_analytic_m"].tolist(),
            "y2_sph1": d["y2_sph1_m"].tolist(), "y2_sph2": d["y2_sph2_m"].tolist()}


def compare_table1(table: list[dict[str, float]]) -> list[dict[str, float]]:
    """Our per-time table against the paper's Table 1.

    Parameters
    ----------
    table : list of dict
        ``ReservoirResult.table``: rows {t, y1, v1, F1, x_front, y2, y2_belanger} [SI].

    Returns
    -------
    list of dict
        One row per paper time: ours, the paper's, and the errors: relative for y1, v1, y2
        (``y2_rel_error_sph1``, ``_sph2``, ``_analytic`` against the paper's columns,
        ``y2_rel_error_own_belanger`` against Belanger's y2 of our y1, F1,
        ``y2_rel_error_moving_belanger`` against it in the frame of the moving jump),
        absolute for F1 (``F1_error``). A time the run did not reach gives NaN for ours.
    """
    ref = paper_table()
    ours = {round(r["t"], 9): r for r in table}
    rows = []
    nan = math.nan
    for i, t in enumerate(ref["t"]):
        r = ours.get(round(t, 9), {})
        y1, v1, f1, y2 = (float(r.get(k, nan)) for k in ("y1", "v1", "F1", "y2"))
        yb = float(r.get("y2_belanger", nan))
        ym = float(r.get("y2_belanger_moving", nan))
        rows.append({
            "t": t, "y1": y1, "y1_paper": ref["y1"][i], "y1_rel_error": _rel(y1, ref["y1"][i]),
            "v1": v1, "v1_paper": ref["v1"][i], "v1_rel_error": _rel(v1, ref["v1"][i]),
            "F1": f1, "F1_paper": ref["F1"][i], "F1_error": f1 - ref["F1"][i],
            "x_front": float(r.get("x_front", nan)), "w": float(r.get("w", nan)),
            "y2": y2, "y2_belanger": yb, "y2_belanger_moving": ym,
            "y2_paper_sph1": ref["y2_sph1"][i], "y2_paper_sph2": ref["y2_sph2"][i],
            "y2_paper_analytic": ref["y2_analytic"][i],
            "y2_rel_error_sph1": _rel(y2, ref["y2_sph1"][i]),
            "y2_rel_error_sph2": _rel(y2, ref["y2_sph2"][i]),
            "y2_rel_error_analytic": _rel(y2, ref["y2_analytic"][i]),
            "y2_rel_error_own_belanger": _rel(y2, yb),
            "y2_rel_error_moving_belanger": _rel(y2, ym),
        })
    return rows


def suite_data(res: ReservoirResult) -> dict[str, Any]:
    """The JSON-ready data of a run for the report and :func:`plot_lopez`."""
    keys = ("t", "y1", "v1", "F1", "y2", "y2_belanger", "y2_belanger_moving", "w", "x_toe",
            "x_body", "x_tip", "h_weir", "q_gate", "froude_min", "reservoir_level", "n_passed")
    d = res.to_dict()
    return {"summary": {k: v for k, v in res.summary.items()}, "table": res.table,
            "rows": compare_table1(res.table),
            "series": {k: res.series[k].tolist() for k in keys},
            "surfaces": d["surfaces"], "paper": paper_table(),
            "geometry": {"reservoir_length": res.release.reservoir_length,
                         "depth": res.release.depth, "opening": res.release.opening,
                         "basin_length": res.release.basin_length,
                         "weir_height": res.release.weir_height, "plate": res.release.plate},
            "citation": list(lopez2010_table1().citation)}


def lopez_suite(dx: float = QUICK_DX, t_end: float = 20.0, threads: int | None = None,
                viscosity: str | None = None) -> dict[str, Any]:
    """Run the Lopez et al. (2010) case and compare it with the paper's Table 1.

    Parameters
    ----------
    dx : float
        Particle spacing [m]; the scene's 0.2 m is the paper's (40 min on one thread, measured);
        the default 0.5 m (2 particles in the opening, 4,380 particles) is the quick
        report's (the stream flows; its depth is 1-2 particles). Must divide
        the geometry (0.5, 0.25, 0.2, 0.1 m do).
    t_end : float
        Simulated time [s] (the paper's 20 s; a shorter run compares the times it reaches).
    threads : int, optional
        Numba threads.
    viscosity : str, optional
        "sps" (the scene's, the paper's SPH2) or "artificial" (SPH1).

    Returns
    -------
    dict
        :func:`suite_data` plus ``dx``, ``t_end`` and ``total_wall_time_s``.
    """
    t0 = time.perf_counter()
    over: dict[str, Any] = {"dx": dx, "t_end": t_end}
    if viscosity is not None:
        over["viscosity"] = viscosity
    release = reservoir_from_case(load_case(SCENE), **over)
    res = run_reservoir(release, threads=threads)
    return suite_data(res) | {"dx": dx, "t_end": t_end,
                              "total_wall_time_s": time.perf_counter() - t0}


def plot_lopez(data: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """PNGs of a :func:`lopez_suite` result: y2(t) and the free-surface profiles.

    ``lopez_y2.png``: our y2(t), Belanger's y2 of our y1, F1, and the paper's SPH1, SPH2 and
    analytic points (its Fig. 4 / Table 1). ``lopez_profiles.png``: the free surface from the
    back wall to the weir at 5, 10, 15, 20 s with the toe (the paper's Fig. 5).

    Returns
    -------
    list of Path
        The files written.
    """
    from validation.plots import pyplot

    plt = pyplot()

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    s = data["series"]
    ref = data["paper"]
    t = np.asarray(s["t"], dtype=float)

    def arr(key: str) -> np.ndarray:
        return np.array([math.nan if v is None else v for v in s[key]], dtype=float)

    fig, ax = plt.subplots(figsize=(7, 4), constrained_layout=True)
    ax.plot(t, arr("y2"), "b.-", label="y2, this SPH")
    ax.plot(t, arr("y2_belanger"), "c--", lw=0.9, label="Belanger y2 of our y1, F1")
    ax.plot(t, arr("y2_belanger_moving"), "g:", lw=0.9, label="Belanger, moving-jump frame")
    ax.plot(ref["t"], ref["y2_sph1"], "rs", mfc="none", label="paper SPH1 (artificial)")
    ax.plot(ref["t"], ref["y2_sph2"], "r^", mfc="none", label="paper SPH2 (SPS)")
    ax.plot(ref["t"], ref["y2_analytic"], "kx", label="paper Belanger")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("y2 [m]")
    ax.set_title(f"Lopez et al. (2010) case, dx = {data['summary'].get('dx')} m")
    ax.legend(fontsize=8)
    p = out / "lopez_y2.png"
    atomic_savefig(fig, p, dpi=110)
    plt.close(fig)
    paths.append(p)

    geo = data["geometry"]
    prof = data["surfaces"]["profiles"]
    if prof:
        x = np.asarray(data["surfaces"]["x"], dtype=float)
        fig, axs = plt.subplots(len(prof), 1, figsize=(10, 2.0 * len(prof)), sharex=True,
                                constrained_layout=True, squeeze=False)
        toe = dict(zip(t.round(9), arr("x_toe"), strict=True))
        for ax, pr in zip(axs[:, 0], prof, strict=True):
            eta = np.array([math.nan if v is None else v for v in pr["eta"]], dtype=float)
            ax.fill_between(x, 0.0, np.where(np.isfinite(eta), eta, 0.0), color="#9cc3e6",
                            lw=0)
            ax.plot(x, eta, "b-", lw=0.8)
            lo, top = geo["opening"], 1.1 * geo["depth"]
            ax.fill_between([0.0, geo["plate"]], lo, top, color="0.3")
            ax.fill_between([geo["basin_length"], geo["basin_length"] + geo["plate"]], 0.0,
                            geo["weir_height"], color="0.3")
            xt = toe.get(round(pr["t"], 9), math.nan)
            if math.isfinite(xt):
                ax.axvline(xt, color="r", lw=0.8, label=f"toe {xt:.1f} m")
                ax.legend(fontsize=7, loc="upper right")
            ax.set_ylabel("level [m]")
            ax.set_title(f"t = {pr['t']:g} s", fontsize=9)
        axs[-1, 0].set_xlabel("x [m] (gate at 0, weir at "
                              f"{geo['basin_length']:g} m)")
        p = out / "lopez_profiles.png"
        atomic_savefig(fig, p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths
