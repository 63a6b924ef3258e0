"""Verification and validation suite of the 1D shallow-water model.

Each function runs one check and returns plain data (dicts and lists, JSON-ready); the tests
assert on them with small sizes and the report runs them at full size and plots them. Every
row carries its wall time so accuracy can be set against cost.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from reference import exact
from reference.atomic import atomic_savefig
from reference.errors import SolverError
from reference.hydraulics import (
    GRAVITY,
    belanger,
    froude_number,
    jump_length,
    specific_energy,
    velocity_from_froude,
)
from reference.measurement import locate_shock, momentum_mismatch
from reference.swe1d import Boundary, Grid, Numerics, State, dam_break, run, still_water
from reference.swe1d.jump import JumpScene, solve_jump_swe1d
from validation.datasets import load

# The default case of the report and the README: y1 = 0.1 m, F1 = 4 on a smooth bed.
DEFAULT_Y1 = 0.1
DEFAULT_F1 = 4.0


def warm_up() -> None:
    """Run every compiled 1D path once on a tiny grid (Numba loads its cached machine code on
    first call, 0.3-0.7 s, which would otherwise be billed to the first case timed)."""
    grid = Grid(1.0, 10)
    for tvd in ("characteristic", "componentwise", "none"):
        run(dam_break(grid, 0.5, 1.0, 0.5), Boundary.transmissive(), Boundary.depth(0.5),
            t_end=0.01, numerics=Numerics(tvd=tvd), stop_at_steady=False)


def default_case(cells: int = 400) -> dict[str, Any]:
    """Belanger and the 1D model on the default smooth-bed jump (y1 = 0.1 m, F1 = 4)."""
    v1 = float(velocity_from_froude(DEFAULT_F1, DEFAULT_Y1))
    t0 = time.perf_counter()
    b = belanger(DEFAULT_Y1, v1)
    t_bel = time.perf_counter() - t0
    sol = solve_jump_swe1d(JumpScene(DEFAULT_Y1, v1), cells=cells)
    bel = b.to_dict() | {"method": "belanger", "wall_time_s": t_bel, "x_toe": None}
    return {"belanger": bel, "swe1d": sol.to_dict(profile=True)}


def ramp_state(grid: Grid, x_toe: float, y1: float, q: float, y2: float,
               width_cells: int = 10) -> State:
    """A jump smeared linearly over ``width_cells`` cells: not a discrete steady state, so the
    scheme has to find its own shock profile (unlike the exact Belanger step)."""
    w = width_cells * grid.dx
    h = y1 + (y2 - y1) * np.clip((grid.x - x_toe + 0.5 * w) / w, 0.0, 1.0)
    return State(grid, 0.0, h, q)


def steady_jump(F1: float, y1: float = DEFAULT_Y1, cells: int = 400, courant: float = 0.5,
                tvd: str = "characteristic", t_max: float | None = None) -> dict[str, Any]:
    """A frictionless jump at Belanger's tailwater started from a smeared step.

    Returns y2 and EL/E1 against Belanger, the Rankine-Hugoniot defect, the toe drift from
    the initial position (in cells), the discharge defect away from the jump, and cost.
    """
    v1 = float(velocity_from_froude(F1, y1))
    b = belanger(y1, v1)
    length = 20.0 * b.y2
    grid = Grid(length, cells)
    x0 = 0.25 * length
    state = ramp_state(grid, x0, y1, b.q, b.y2)
    t_max = t_max if t_max is not None else 100.0 * length / math.sqrt(GRAVITY * b.y2)
    row: dict[str, Any] = {"F1": F1, "cells": cells, "courant": courant, "tvd": tvd,
                           "y2_belanger": b.y2, "EL_over_E1_belanger": b.EL_over_E1}
    t0 = time.perf_counter()
    try:
        res = run(state, Boundary.inflow(y1, b.q), Boundary.depth(b.y2), t_end=t_max,
                  numerics=Numerics(courant=courant, tvd=tvd))
    except SolverError as exc:
        return row | {"status": "failed", "message": str(exc),
                      "wall_time_s": time.perf_counter() - t0}
    wall = time.perf_counter() - t0
    st = res.state
    jump = locate_shock(grid.x, st.h)
    if jump is None:
        return row | {"status": "no jump", "wall_time_s": wall}
    e1 = b.E1
    e2 = float(specific_energy(jump.y_down, b.q))
    away = np.abs(grid.x - jump.x_toe) > 10 * grid.dx
    undershoot = max(0.0, 1.0 - float(st.h.min()) / y1)
    overshoot = max(0.0, float(st.h.max()) / b.y2 - 1.0)
    return row | {
        "status": "steady" if res.steady else "not steady",
        "y2": jump.y_down, "y2_error": jump.y_down / b.y2 - 1.0,
        "EL_over_E1": (e1 - e2) / e1,
        "momentum_mismatch": momentum_mismatch(jump.y_up, jump.y_down, b.q),
        "toe_drift_cells": (jump.x_toe - x0) / grid.dx,
        "q_defect": float(np.max(np.abs(st.q[away] / b.q - 1.0))),
        "undershoot": undershoot, "overshoot": overshoot,
        "residual": res.residual, "t_end": st.t, "n_steps": res.n_steps, "wall_time_s": wall,
    }


def froude_sweep(froudes: tuple[float, ...] = (2.0, 4.0, 6.0, 8.0), cells: int = 400,
                 courant: float = 0.5) -> list[dict[str, Any]]:
    """:func:`steady_jump` over a range of F1."""
    return [steady_jump(f, cells=cells, courant=courant) for f in froudes]


def courant_map(froudes: tuple[float, ...] = (2.0, 4.0, 8.0),
                courants: tuple[float, ...] = (0.3, 0.5, 0.7, 0.9),
                forms: tuple[str, ...] = ("characteristic", "componentwise", "none"),
                cells: int = 200, t_max_transits: float = 60.0) -> list[dict[str, Any]]:
    """Where the scheme holds a steady jump and where it fails: F1 x Courant x TVD form.

    A row's ``status`` is steady, not steady (noisy limit cycle), or failed (blow-up);
    ``undershoot`` measures the oscillation below y1.
    """
    rows = []
    for form in forms:
        for f in froudes:
            y2 = belanger(DEFAULT_Y1, float(velocity_from_froude(f, DEFAULT_Y1))).y2
            t_max = t_max_transits * 20.0 * y2 / math.sqrt(GRAVITY * y2)
            for cr in courants:
                r = steady_jump(f, cells=cells, courant=cr, tvd=form, t_max=t_max)
                rows.append({k: r.get(k) for k in ("F1", "courant", "tvd", "status", "undershoot",
                                                    "y2_error", "n_steps", "wall_time_s")})
    return rows


def stoker(cells_list: tuple[int, ...] = (100, 200, 400, 800), tvd: str = "characteristic",
           courant: float = 0.5) -> list[dict[str, Any]]:
    """Wet dam break against Stoker's exact solution (SWASHES' case: L = 10 m, dam at 5 m,
    h_l = 0.005 m, h_r = 0.001 m, t = 6 s): relative L1 error of h, observed order."""
    length, x_dam, hl, hr, t_end = 10.0, 5.0, 0.005, 0.001, 6.0
    rows: list[dict[str, Any]] = []
    for n in cells_list:
        grid = Grid(length, n)
        t0 = time.perf_counter()
        try:
            res = run(dam_break(grid, x_dam, hl, hr), Boundary.transmissive(),
                      Boundary.transmissive(), t_end=t_end, stop_at_steady=False,
                      numerics=Numerics(courant=courant, tvd=tvd))
        except SolverError as exc:
            rows.append({"cells": n, "dx": grid.dx, "status": "failed", "message": str(exc),
                         "wall_time_s": time.perf_counter() - t0})
            continue
        wall = time.perf_counter() - t0
        h_ex, _ = exact.stoker_dam_break(grid.x, t_end, hl, hr, x0=x_dam)
        l1 = float(np.sum(np.abs(res.state.h - h_ex)) / np.sum(h_ex))
        tv = float(np.sum(np.abs(np.diff(res.state.h))))
        rows.append({"cells": n, "dx": grid.dx, "status": "ok", "l1_relative": l1,
                     "total_variation": tv,
                     "total_variation_exact": hl - hr,  # the exact profile is monotone
                     "n_steps": res.n_steps, "wall_time_s": wall})
    ok = [r for r in rows if r["status"] == "ok"]
    for a, b in zip(ok, ok[1:], strict=False):
        b["order"] = math.log(a["l1_relative"] / b["l1_relative"]) / math.log(a["dx"] / b["dx"])
    return rows


def bump_shock(cells_list: tuple[int, ...] = (100, 200, 400)) -> list[dict[str, Any]]:
    """Transcritical flow with a shock over a bump (SWASHES; q = 0.18 m^2/s, h_out = 0.33 m):
    shock position against the exact one, in metres and cells."""
    rows = []
    for n in cells_list:
        grid = Grid(25.0, n)
        z = exact.bump_bed(grid.x)
        h0 = np.maximum(0.33 - z, 0.05)
        t0 = time.perf_counter()
        res = run(State(grid, z, h0, 0.18), Boundary.discharge(0.18), Boundary.depth(0.33),
                  t_end=3000.0)
        wall = time.perf_counter() - t0
        h_ex, x_shock = exact.transcritical_bump_with_shock(grid.x)
        jump = locate_shock(grid.x, res.state.h, res.state.z)
        x_num = jump.x_toe if jump is not None else math.nan
        smooth = np.abs(grid.x - x_shock) > 3 * grid.dx
        rows.append({"cells": n, "dx": grid.dx, "x_shock": x_num, "x_shock_exact": x_shock,
                     "error_m": x_num - x_shock, "error_cells": (x_num - x_shock) / grid.dx,
                     "h_max_error_smooth": float(np.max(np.abs(res.state.h - h_ex)[smooth])),
                     "steady": res.steady, "n_steps": res.n_steps, "wall_time_s": wall})
    return rows


def lake_at_rest(cells: int = 200, t_end: float = 10.0) -> dict[str, Any]:
    """Still water over a sinusoidal (corrugated-like) bed between walls: max |eta - eta0|, |q|."""
    grid = Grid(25.0, cells)
    bed = 0.2 * np.sin(2 * np.pi * grid.x / 2.5) + 0.2
    t0 = time.perf_counter()
    res = run(still_water(grid, 1.0, bed), Boundary.wall(), Boundary.wall(), t_end=t_end,
              stop_at_steady=False)
    st = res.state
    return {"cells": cells, "t_end": t_end, "eta_error": float(np.max(np.abs(st.eta - 1.0))),
            "q_max": float(np.max(np.abs(st.q))), "n_steps": res.n_steps,
            "wall_time_s": time.perf_counter() - t0}


# Gharangik & Chaudhry (1991) Test 4: flume data in data/gharangik_chaudhry_1991_test4.csv.
GC_X0 = 0.305  # m, upstream boundary (the gate)
GC_X1 = 14.0  # m, downstream end
GC_Y1, GC_V1, GC_TAILWATER = 0.043, 2.737, 0.222
GC_MANNING = (0.008, 0.011)  # range reported for the flume; the test's own value is unconfirmed


def gharangik_test4(manning: tuple[float, ...] = (GC_MANNING[0], 0.0095, GC_MANNING[1]),
                    cells: int = 400) -> dict[str, Any]:
    """The measured jump profile of G&C (1991) Test 4 against the 1D model.

    Runs the model at each Manning n of the reported range and returns, per n, the RMS depth
    error at the gauges, the toe position, and the profile; ``measured_toe`` brackets the toe
    between the last gauge still near y1 and the first well inside the jump.
    """
    data = load("gharangik_chaudhry_1991_test4.csv")
    xm, hm = data["x_m"], data["h_m"]
    # the gauges are 0.3 m apart: the toe lies between the pair with the steepest rise
    rise = int(np.argmax(np.diff(hm))) + 1
    # a 1D model has no roller: compare outside the measured jump (toe + Silvester's length)
    lj = float(jump_length(GC_Y1, float(froude_number(GC_V1, GC_Y1))))
    outside = (xm < xm[rise - 1]) | (xm > xm[rise - 1] + lj)
    runs = []
    for n in manning:
        scene = JumpScene(GC_Y1, GC_V1, tailwater=GC_TAILWATER, manning=n,
                          length=GC_X1 - GC_X0, x_toe=3.0 - GC_X0)
        sol = solve_jump_swe1d(scene, cells=cells)
        x = np.asarray(sol.profile["x"]) + GC_X0
        h = np.asarray(sol.profile["h"])
        h_at = np.interp(xm, x, h)
        runs.append({"manning": n, "x_toe": sol.x_toe + GC_X0,
                     "rms_m": float(np.sqrt(np.mean((h_at - hm) ** 2))),
                     "rms_outside_jump_m": float(np.sqrt(np.mean((h_at - hm)[outside] ** 2))),
                     "max_abs_m": float(np.max(np.abs(h_at - hm))), "y2": sol.y2,
                     "wall_time_s": sol.wall_time_s, "n_steps": sol.n_steps,
                     "profile": {"x": x.tolist(), "h": h.tolist()}})
    return {"measured": {"x": xm.tolist(), "h": hm.tolist()},
            "measured_toe": [float(xm[rise - 1]), float(xm[rise])],
            "jump_length_m": lj, "citation": list(data.citation), "runs": runs}


# --- charts -----------------------------------------------------------------------------------


def plot_profile(data: dict[str, Any], path: Path) -> Path:
    """The default case's 1D profile against Belanger's depths (PNG at ``path``)."""
    from validation.plots import pyplot

    plt = pyplot()
    sw, bel = data["swe1d"], data["belanger"]
    fig, ax = plt.subplots(figsize=(8, 3.5))
    ax.plot(sw["profile"]["x"], sw["profile"]["h"], "b-", lw=1.5, label="1D TVD-MacCormack")
    ax.axhline(bel["y1"], color="k", ls=":", lw=1, label="y1 (inflow)")
    ax.axhline(bel["y2"], color="r", ls="--", lw=1, label="Belanger y2")
    ax.axvline(sw["x_toe"], color="g", ls="-.", lw=1, label=f"toe x = {sw['x_toe']:.2f} m")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("depth h [m]")
    err = 100 * (sw["y2"] / bel["y2"] - 1)
    ax.set_title(f"Smooth bed, y1 = {bel['y1']} m, F1 = {bel['F1']:.2f}: y2 {err:+.4f} % vs "
                 f"Belanger, {sw['wall_time_s']:.2f} s", fontsize=10)
    ax.legend(fontsize=8, loc="center right")
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_froude_sweep(rows: list[dict[str, Any]], path: Path) -> Path:
    """The 1D steady jumps over F1: errors against Belanger and the cost (PNG)."""
    from validation.plots import pyplot

    plt = pyplot()
    ok = [r for r in rows if r.get("status") == "steady"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.5))
    f = [r["F1"] for r in ok]
    a1.semilogy(f, [max(abs(r["y2_error"]), 1e-12) for r in ok], "o-", label="|y2/y2_B - 1|")
    a1.semilogy(f, [max(r["momentum_mismatch"], 1e-12) for r in ok], "s--",
                label="momentum defect")
    a1.set_xlabel("F1")
    a1.set_ylabel("relative error")
    a1.legend(fontsize=8)
    a1.set_title("1D model vs Belanger", fontsize=10)
    a2.plot([r["wall_time_s"] for r in ok], [abs(r["toe_drift_cells"]) for r in ok], "o")
    for r in ok:
        a2.annotate(f"F1={r['F1']:g}", (r["wall_time_s"], abs(r["toe_drift_cells"])), fontsize=8)
    a2.set_xlabel("wall time to steady state [s]")
    a2.set_ylabel("|toe drift| [cells]")
    a2.set_title("cost vs jump stationarity", fontsize=10)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_stoker(tvd: list[dict[str, Any]], plain: list[dict[str, Any]], path: Path) -> Path:
    """Stoker's dam break: convergence and accuracy against cost (PNG)."""
    from matplotlib.ticker import NullFormatter

    from validation.plots import pyplot

    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.5))
    for rows, lab in ((tvd, "TVD (characteristic)"), (plain, "plain MacCormack")):
        failed = sum(r["status"] != "ok" for r in rows)
        rows = [r for r in rows if r["status"] == "ok"]
        if failed:
            lab += f" (failed at {failed} of {failed + len(rows)} grids)"
        if not rows:  # a legend entry that says so, with nothing to draw
            a1.plot([], [], "x", color="tab:red", label=lab)
            continue
        a1.loglog([r["dx"] for r in rows], [r["l1_relative"] for r in rows], "o-", label=lab)
        a2.loglog([r["wall_time_s"] for r in rows], [r["l1_relative"] for r in rows], "o-",
                  label=lab)
    dx = [r["dx"] for r in tvd]
    a1.loglog(dx, [tvd[0]["l1_relative"] * d / dx[0] for d in dx], "k:", label="order 1")
    a1.set_xlabel("dx [m]")
    a1.set_ylabel("relative L1 error of h")
    a1.set_title("Stoker wet dam break: convergence", fontsize=10)
    a1.legend(fontsize=8)
    a2.set_xlabel("wall time [s]")
    a2.set_ylabel("relative L1 error of h")
    a2.set_title("accuracy vs cost", fontsize=10)
    for ax in (a1, a2):  # minor-tick labels on the log x axes overlap
        ax.xaxis.set_minor_formatter(NullFormatter())
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_gharangik(gc: dict[str, Any], path: Path) -> Path:
    """Gharangik & Chaudhry (1991) Test 4: the 1D profiles against the measured depths (PNG)."""
    from validation.plots import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for r in gc["runs"]:
        ax.plot(r["profile"]["x"], r["profile"]["h"], lw=1.2,
                label=f"1D, n = {r['manning']}: toe {r['x_toe']:.2f} m, RMS "
                      f"{100 * r['rms_m']:.1f} cm")
    ax.plot(gc["measured"]["x"], gc["measured"]["h"], "ko", ms=4, label="measured (G&C 1991)")
    ax.axvspan(*gc["measured_toe"], color="0.85", label="measured toe bracket")
    ax.set_xlim(0, 5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("depth h [m]")
    ax.set_title("Gharangik & Chaudhry (1991) Test 4", fontsize=10)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_courant(rows: list[dict[str, Any]], path: Path) -> Path:
    """The 1D Courant map: where the scheme holds a steady jump (PNG)."""
    from validation.plots import pyplot

    plt = pyplot()
    forms = sorted({r["tvd"] for r in rows})
    colours = {"steady": "tab:green", "not steady": "tab:orange", "failed": "tab:red",
               "no jump": "tab:gray"}
    fig, axes = plt.subplots(1, len(forms), figsize=(3.3 * len(forms), 3.2), squeeze=False)
    for ax, form in zip(axes[0], forms, strict=True):
        for r in (r for r in rows if r["tvd"] == form):
            ax.scatter(r["courant"], r["F1"], s=260, marker="s", color=colours[r["status"]])
            if (r.get("undershoot") or 0.0) >= 0.005:
                ax.annotate(f"{100 * r['undershoot']:.0f}%", (r["courant"], r["F1"]),
                            ha="center", va="center", fontsize=7)
        ax.set_title(form, fontsize=10)
        ax.set_xlabel("Courant number")
        ax.set_ylabel("F1")
    handles = [plt.Line2D([], [], marker="s", ls="", color=c, label=k) for k, c in colours.items()]
    fig.legend(handles=handles, fontsize=8, loc="upper right", ncol=4)
    fig.suptitle("Holding a steady jump: where the scheme fails (label: undershoot below y1)",
                 fontsize=10, y=0.02, va="bottom")
    fig.tight_layout(rect=(0, 0.06, 1, 0.9))
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path
