"""Verification and validation suite of the SPH engine: hydrostatic tank and dam break.

Each function runs one check and returns JSON-ready data with its wall time; the tests assert
on it at small sizes and the report runs it at full size.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from reference.atomic import atomic_savefig
from sph.scenarios.dambreak import DamBreak, run_dambreak
from sph.scenarios.tank import HydrostaticTank, run_tank
from validation.datasets import load
from validation.defaults import PAPER_CONFIGURATION


def martin_moyce_front() -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """Measured surge front of Martin & Moyce (1952): T = t sqrt(2g/a), Z = x/a, citation."""
    d = load("martin_moyce_1952.csv")
    sel = d["dataset"] == "table_front"
    return d["time_nd"][sel], d["value_nd"][sel], d.citation


def front_error(front: list[tuple[float, float]] | list[list[float]], a: float,
                g: float = 9.81) -> dict[str, Any]:
    """SPH surge front against Martin & Moyce at their measured times.

    Returns the mean and max relative error of Z (positive: SPH ahead) over the measured points
    the run covers, and the SPH curve in Martin & Moyce's scaling.
    """
    tm, zm, _ = martin_moyce_front()
    t = np.array([f[0] for f in front])
    x = np.array([f[1] for f in front])
    big_t = t * math.sqrt(2 * g / a)
    z = x / a
    covered = tm <= big_t[-1]
    z_at = np.interp(tm[covered], big_t, z)
    rel = z_at / zm[covered] - 1.0
    some = bool(covered.any())  # a run shorter than T = 0.41 covers no measured point
    return {"T": big_t.tolist(), "Z": z.tolist(), "T_measured": tm[covered].tolist(),
            "Z_measured": zm[covered].tolist(), "Z_sph_at_measured": z_at.tolist(),
            "mean_relative_error": float(np.mean(rel)) if some else None,
            "max_abs_relative_error": float(np.max(np.abs(rel))) if some else None,
            "n_points": int(covered.sum())}


# the dam break's wall configurations: dynamic walls; repulsive walls with the artificial
# viscosity; and the source paper's combination, repulsive walls with SPS and the MLS filter
# (validation.defaults.PAPER_CONFIGURATION)
WALLS = {"dynamic": {"boundary": "dynamic"},
         "repulsive": {"boundary": "repulsive"},
         "repulsive, SPS, MLS": dict(PAPER_CONFIGURATION)}


def dambreak(dx_over_a: tuple[float, ...] = (1 / 20, 1 / 40), a: float = 1.0,
             threads: int | None = 1, repulsive: tuple[float, ...] = ()
             ) -> list[dict[str, Any]]:
    """Dam break at several resolutions: front error against Martin & Moyce, energy budget.

    Dynamic walls at every ``dx_over_a``; at every ``repulsive`` resolution also the two
    repulsive configurations of :data:`WALLS`. Each row names its ``walls``.
    """
    runs = [("dynamic", r) for r in dx_over_a]
    runs += [(w, r) for r in repulsive for w in WALLS if w != "dynamic"]
    rows = []
    for walls, r in runs:
        t0 = time.perf_counter()
        res = run_dambreak(DamBreak(a=a, dx=r * a, **WALLS[walls]), threads=threads)
        err = front_error(res.front, a)
        e0 = res.energy[0]
        e1 = res.energy[-1]
        released = (e0["potential"] - e1["potential"])
        elastic = e1["elastic"] - e0["elastic"]
        budget = {  # J/m, per unit depth
            "potential_released": released, "kinetic": e1["kinetic"],
            "dissipated_viscous": e1["dissipated"], "elastic_gained": elastic,
            "unaccounted": released - e1["kinetic"] - e1["dissipated"] - elastic,
        }
        rows.append(res.to_dict() | {"dx_over_a": r, "walls": walls, "front_error": err,
                                     "energy_budget": budget,
                                     "total_wall_time_s": time.perf_counter() - t0})
    return rows


TANK_KEYS = ("v_max_over_c", "v_peak_over_c", "p_bottom_error", "surface_drop",
             "wall_load_error", "settle_rise", "settle_wall_time_s", "wall_time_s")


def hydrostatic(dx: float = 0.025, t_end: float = 2.0, threads: int | None = 1,
                boundaries: tuple[str, ...] = ("dynamic",)) -> dict[str, Any]:
    """Still water for t_end: velocity noise and bottom pressure.

    The first boundary's figures at the top level (``run_tank``'s keys, ``dx``, ``t_end``);
    each further one's (:data:`TANK_KEYS`, with repulsive walls after settling) under its
    name.
    """
    out: dict[str, Any] = {}
    for i, b in enumerate(boundaries):
        r = run_tank(HydrostaticTank(dx=dx, boundary=b), t_end=t_end, threads=threads)
        if i == 0:
            out |= r | {"dx": dx, "t_end": t_end, "boundary": b}
        else:
            out[b] = {k: r.get(k) for k in TANK_KEYS}
    return out


# --- charts -----------------------------------------------------------------------------------


def plot_dambreak(rows: list[dict[str, Any]], path: Path) -> Path:
    """The SPH dam break's surge front against Martin & Moyce (1952) (PNG)."""
    from validation.plots import pyplot

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for r in rows:
        fe = r["front_error"]
        ax.plot(fe["T"], fe["Z"], lw=1.3,
                label=f"SPH {r.get('walls', 'dynamic')}, a/{round(1 / r['dx_over_a'])}: "
                      f"{r['n_particles']} particles, "
                      f"{r['wall_time_s']:.0f} s, mean {100 * fe['mean_relative_error']:+.0f} %")
    fe = rows[0]["front_error"]
    ax.plot(fe["T_measured"], fe["Z_measured"], "ko", ms=4, label="Martin & Moyce (1952)")
    ax.set_xlabel("T = t sqrt(2g/a)")
    ax.set_ylabel("Z = x_front / a")
    ax.set_title("Dam break: surge front", fontsize=10)
    ax.legend(fontsize=7)
    fig.tight_layout()
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def repulsive_tank_html(hs: dict[str, Any]) -> list[str]:
    """The still-water tank with repulsive walls beside the dynamic one (when it ran)."""
    rt = hs.get("repulsive")
    if not rt:
        return []
    return [f"<p>With repulsive walls (settled {rt['settle_wall_time_s']:.1f} s of wall time "
            f"first): largest speed sampled {100 * rt['v_peak_over_c']:.1f} % of sqrt(gH), "
            f"{100 * rt['v_max_over_c']:.1f} % at the end; bottom pressure (lowest row) "
            f"{100 * rt['p_bottom_error']:+.1f} % of rho0 g H, the walls' load "
            f"{100 * rt['wall_load_error']:+.2f} % of the weight; the stand-off raised the "
            f"surface by {rt['settle_rise'] / hs['dx']:.1f} dx while settling "
            f"(docs/sph.md, \"Which wall where\"); {rt['wall_time_s']:.1f} s.</p>"]
