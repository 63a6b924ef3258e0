"""Shared charts of an SPH flume run (the report's default case; the same picture as
``hjump run --out``'s ``jump.png``).

The functions take plain mappings of arrays or lists (a :class:`sph.scenarios.flume.FlumeRun`'s
``profile`` and ``series``, or their JSON copies, where ``None`` stands for a missing
value), so a cached result draws the same chart as a fresh one.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from reference.atomic import atomic_savefig

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def pyplot() -> Any:
    """``matplotlib.pyplot`` with the file-only Agg backend (charts are written, never shown)."""
    return plt


def as_array(values: Sequence[Any] | np.ndarray) -> np.ndarray:
    """A float array of a list that may hold ``None`` (JSON's missing value), NaN there.

    Parameters
    ----------
    values : sequence of float or None, shape (n,)

    Returns
    -------
    numpy.ndarray, shape (n,)
    """
    return np.array([math.nan if v is None else float(v) for v in values], dtype=float)


def plot_flume(path: str | Path, profile: Mapping[str, Any], series: Mapping[str, Any],
               summary: Mapping[str, Any], title: str | None = None) -> Path:
    """Two panels: the time-averaged surface over the bed, and y2, toe, tailwater against t.

    Parameters
    ----------
    path : str or Path
        The PNG to write.
    profile : mapping
        ``x`` [m], ``eta`` (time-mean surface level [m], missing where no water), ``bed``
        [m]; each shape (m,).
    series : mapping
        ``t`` [s], ``y2`` [m], ``x_toe`` [m], ``tailwater`` [m]; each shape (k,).
    summary : mapping
        The run's summary: ``y1``, ``y2``, ``y2_belanger`` (Belanger's y2 of the measured
        inflow), ``x_toe``, ``average_window_s`` and optionally ``target_toe`` [m, s];
        missing or ``None`` entries are not drawn.
    title : str, optional
        Title over the top panel.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    x, eta, bed = (as_array(profile[k]) for k in ("x", "eta", "bed"))
    fig, (ax, bx, cx) = plt.subplots(3, 1, figsize=(9, 8), constrained_layout=True)
    low = float(np.nanmin(bed)) - 0.02 if bed.size else -0.02
    ax.fill_between(x, bed, low, color="0.6", lw=0, label="bed")
    ax.plot(x, eta, "b-", lw=1.2, label="SPH surface (time mean)")
    y1, yb, y2 = summary.get("y1"), summary.get("y2_belanger"), summary.get("y2")
    if y1 is not None:
        ax.axhline(y1, color="k", ls=":", lw=0.8, label=f"measured y1 = {y1:.4f} m")
    if yb is not None:
        ax.axhline(yb, color="k", ls="--", lw=0.8, label=f"Belanger y2 = {yb:.4f} m")
    if y2 is not None:
        ax.axhline(y2, color="b", ls="-.", lw=0.8, label=f"SPH y2 = {y2:.4f} m")
    if summary.get("x_toe") is not None:
        ax.axvline(summary["x_toe"], color="r", lw=0.8,
                   label=f"toe (mean) {summary['x_toe']:.2f} m")
    ax.set_xlabel("x [m] (gate at 0)")
    ax.set_ylabel("level [m]")
    ax.legend(fontsize=7, loc="center right", ncol=2)
    if title:
        ax.set_title(title, fontsize=10)

    t = as_array(series["t"])
    window = summary.get("average_window_s")
    for axis in (bx, cx):
        if window and t.size:
            axis.axvspan(t[-1] - window, t[-1], color="0.9", label="averaged")
    bx.plot(t, as_array(series["y2"]), "b-", lw=1, label="y2 [m]")
    bx.plot(t, as_array(series["tailwater"]), "g-", lw=1, label="tailwater (outlet) [m]")
    if yb is not None:
        bx.axhline(yb, color="k", ls="--", lw=0.8, label="Belanger y2")
    bx.set_ylabel("depth [m]")
    bx.legend(fontsize=7, loc="lower right")
    cx.plot(t, as_array(series["x_toe"]), "r-", lw=1, label="toe x [m]")
    if summary.get("target_toe") is not None:
        cx.axhline(summary["target_toe"], color="k", ls="--", lw=0.8, label="toe target")
    cx.set_xlabel("t [s]")
    cx.set_ylabel("toe x [m]")
    cx.legend(fontsize=7, loc="lower right")
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_profile_1d(path: str | Path, profile: Mapping[str, Any], summary: Mapping[str, Any],
                    title: str | None = None) -> Path:
    """The 1D model's steady profile: water surface over the bed, and the Froude number.

    Parameters
    ----------
    path : str or Path
        The PNG to write.
    profile : mapping
        ``x`` [m], ``z`` (bed level [m]), ``h`` (depth [m]), ``q`` (unit discharge
        [m^2/s]) at the cell centres; each shape (m,).
    summary : mapping
        ``y1``, ``y2``, ``y2_belanger``, ``x_toe`` [m] and ``g`` [m/s^2] where known; missing
        or ``None`` entries are not drawn.
    title : str, optional
        Title over the top panel.

    Returns
    -------
    Path
        ``path``.
    """
    path = Path(path)
    x, z, h, q = (as_array(profile[k]) for k in ("x", "z", "h", "q"))
    g = float(summary.get("g") or 9.81)
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 6), sharex=True, constrained_layout=True)
    low = float(np.nanmin(z)) - 0.02 if z.size else -0.02
    ax.fill_between(x, z, low, color="0.6", lw=0, label="bed")
    ax.plot(x, z + h, "b-", lw=1.2, label="1D surface (steady)")
    for key, style, name in (("y1", ":", "y1"), ("y2_belanger", "--", "Belanger y2"),
                             ("y2", "-.", "1D y2")):
        if summary.get(key) is not None:
            ax.axhline(float(summary[key]), color="k", ls=style, lw=0.8,
                       label=f"{name} = {float(summary[key]):.4f} m")
    if summary.get("x_toe") is not None:
        ax.axvline(float(summary["x_toe"]), color="r", lw=0.8,
                   label=f"jump {float(summary['x_toe']):.2f} m")
    ax.set_ylabel("level [m]")
    ax.legend(fontsize=7, loc="center right")
    if title:
        ax.set_title(title, fontsize=10)
    with np.errstate(divide="ignore", invalid="ignore"):
        froude = np.abs(q) / np.sqrt(g * h ** 3)
    bx.plot(x, froude, "g-", lw=1, label="Froude number")
    bx.axhline(1.0, color="k", ls="--", lw=0.8, label="critical")
    bx.set_xlabel("x [m]")
    bx.set_ylabel("F")
    bx.legend(fontsize=7, loc="upper right")
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path
