"""``hjump run SCENE.toml``: one scene, one method, the measured jump and its files.

Methods: ``belanger`` (analytic, smooth bed), ``swe1d`` (the 1D model; smooth bed, depth or
tailgate control; with ``out`` its steady profile as ``profile.csv`` and ``profile.png``) and
``sph`` (the flume of :mod:`sph.scenarios.flume`; a ``[reservoir]`` scene runs
the reservoir release of :mod:`sph.scenarios.reservoir` instead). Every answer carries its wall
time and, for SPH, each measured quantity its ``_std`` (fluctuation over the averaging
window). With ``out`` the run writes ``summary.json``; SPH also writes ``series.csv`` (time
series), ``profile.csv`` (time-averaged surface), ``fields.nc`` (vorticity and velocity on a
grid at the end, NetCDF 3), ``particles.pvd`` + VTU snapshots (ParaView) and ``jump.png``.
"""

from __future__ import annotations

import csv
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from reference.atomic import atomic_open, atomic_path, atomic_savefig, atomic_write_text
from reference.errors import InputError, SolverError
from reference.hydraulics import belanger
from reference.scene import Case
from validation.output_folder import check_free_space, sph_output_bytes

METHODS = ("belanger", "swe1d", "sph")


def _clean(obj: Any) -> Any:
    """JSON-ready copy: numpy scalars to Python, NaN/inf to None (never NaN in output)."""
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _common(case: Case) -> dict[str, Any]:
    sc = case.scene
    return {"scene": sc.name, "bed": sc.bed.shape, "key": case.key()}


def run_belanger(case: Case) -> dict[str, Any]:
    """Belanger's conjugate depth and loss for the scene's inflow (smooth horizontal bed)."""
    t0 = time.perf_counter()
    sc = case.scene
    b = belanger(sc.y1, sc.v1, sc.fluid.g)
    return {**_common(case), "method": "belanger", "y1": b.y1, "v1": b.v1, "F1": b.F1,
            "q": b.q, "y2": b.y2, "y2_belanger": b.y2, "x_toe": None, "E1": b.E1, "E2": b.E2,
            "EL_over_E1": b.EL_over_E1, "efficiency": b.efficiency, "tailwater": b.y2,
            "wall_time_s": time.perf_counter() - t0}


def run_swe1d(case: Case, progress: Callable[..., None] | None = None,
              out_dir: str | Path | None = None) -> dict[str, Any]:
    """The 1D model's steady jump of the scene (smooth bed; depth or tailgate control); with
    `out_dir`, its profile as ``profile.csv`` and ``profile.png`` there."""
    from reference.swe1d.jump import solve_jump_swe1d
    from reference.swe1d.solver import Numerics

    t0 = time.perf_counter()
    sol = solve_jump_swe1d(case.jump_scene(), cells=case.swe1d.cells,
                           numerics=Numerics(courant=case.swe1d.courant), progress=progress)
    out = {**_common(case), **sol.to_dict()}
    out["efficiency"] = 1.0 - sol.EL_over_E1
    out["wall_time_s"] = time.perf_counter() - t0
    if out_dir is not None:
        _write_swe1d_files(Path(out_dir), sol.profile, {**out, "g": case.scene.fluid.g})
    return out


def _write_swe1d_files(out: Path, profile: dict[str, list[float]],
                       summary: dict[str, Any]) -> None:
    """``profile.csv`` (x, bed, depth, surface, discharge, velocity, Froude number at the
    cell centres) and ``profile.png`` of a steady 1D run."""
    from validation.plots import plot_profile_1d

    out.mkdir(parents=True, exist_ok=True)
    x, z, h, q = (np.asarray(profile[k], dtype=float) for k in ("x", "z", "h", "q"))
    g = float(summary["g"])
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(h > 0.0, q / h, 0.0)
        froude = np.where(h > 0.0, np.abs(u) / np.sqrt(g * h), 0.0)
    with atomic_open(out / "profile.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["x_m", "bed_m", "depth_m", "surface_m", "q_m2_s", "u_m_s", "froude"])
        for row in zip(x, z, h, z + h, q, u, froude, strict=True):
            w.writerow([f"{v:.9g}" for v in row])
    plot_profile_1d(out / "profile.png", profile, summary,
                    title=f"{summary.get('scene', '')}: 1D model, {x.size} cells")


def _checkpointer(case: Case, kind: str, out_dir: str | Path | None,
                  schedule: dict[str, float | None] | None) -> Any:
    """A :class:`sph.io.checkpoint.Checkpointer` in `out_dir` on `schedule` (keys every_t,
    every_wall of the CLI; :meth:`~sph.io.checkpoint.Checkpointer.from_schedule`), or None
    without `out_dir` or `schedule`."""
    if out_dir is None or schedule is None:
        return None
    from sph.io.checkpoint import Checkpointer

    ck = Checkpointer.from_schedule(out_dir, kind, schedule,
                                    meta={"key": case.key(), "scene": case.scene.name})
    ck.extra = {"case": case}
    return ck


def _check_room(out_dir: str | Path, n_particles: float, t_end: float,
                snapshot_every: float | None, checkpoint: dict[str, float | None] | None,
                ) -> None:
    """Refuse an SPH run whose snapshots and checkpoints would not fit in `out_dir`."""
    check_free_space(out_dir, sph_output_bytes(n_particles, t_end, snapshot_every,
                                               checkpoint is not None))


def solver_error(exc: Exception, out_dir: str | Path | None) -> SolverError:
    """The SolverError of a failed SPH run; its last state saved under `out_dir`."""
    state = getattr(exc, "state", None)
    if out_dir is not None and state is not None:
        from sph.io.output import write_failed_state

        return SolverError(f"{exc}; last state: {write_failed_state(exc, out_dir)}")
    return SolverError(str(exc))


@dataclass(frozen=True)
class SphRun:
    """One SPH flume run of :func:`run_sph_flume`.

    Attributes
    ----------
    case : reference.scene.Case
        The case that ran (its ``[numerics.sph]`` gave resolution, closure and times).
    flume : sph.scenarios.flume.Flume
        The flume that ran.
    result : sph.scenarios.flume.FlumeRun
        Its series, time-mean profile, summary and final fields.
    wall_time_s : float
        Wall time of the build and the run [s].
    """

    case: Case
    flume: Any
    result: Any
    wall_time_s: float


def with_sph_numerics(case: Case, **changes: Any) -> Case:
    """The case with its ``[numerics.sph]`` changed, checked as a scene's own would be.

    ``particles_per_y1`` replaces a scene's ``dx`` (and ``dx`` a ``particles_per_y1``).

    Raises
    ------
    InputError
        For a value the scene file would refuse (:class:`reference.scene.SphNumerics`).
    """
    from dataclasses import replace

    if "particles_per_y1" in changes:
        changes.setdefault("dx", None)
    elif "dx" in changes:
        changes.setdefault("particles_per_y1", None)
    return replace(case, sph=replace(case.sph, **changes))


def run_sph_flume(case: Case, flume: Any = None, *, out_dir: str | Path | None = None,
                  progress: Callable[..., None] | None = None,
                  checkpoint: dict[str, float | None] | None = None,
                  resume: str | Path | None = None,
                  snapshots: Callable[[Any], None] | None = None,
                  snapshot_every: float | None = None,
                  fields: bool | None = None) -> SphRun:
    """Run the SPH flume of a case: the one path of the CLI, the report and every suite.

    Resolution, closure, walls, times, the stopping rule and threads come from the case's
    ``[numerics.sph]`` (:func:`with_sph_numerics` changes them).

    Parameters
    ----------
    case : reference.scene.Case
        A scene with an ``[inflow]``.
    flume : sph.scenarios.flume.Flume, optional
        The flume to run (default ``sph.scenarios.flume.flume_from_case(case)``); a caller that
        changes what the scene does not hold (the inflow speed of a Froude ladder, the
        controller's first tailwater) passes it.
    out_dir : str or Path, optional
        Checked for room first (:mod:`validation.output_folder`); VTU snapshots every
        ``output_every`` (unless `snapshots` is given), checkpoints on `checkpoint`'s
        schedule and the state of a failed run go there.
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s).
    checkpoint : dict, optional
        Checkpoint schedule (keys every_t, every_wall [s]); needs `out_dir`.
    resume : str or Path, optional
        A folder whose checkpoint the run continues.
    snapshots, snapshot_every
        A callback fn(sim) and its interval [s] instead of the VTU writer (a probe).
    fields : bool, optional
        Keep the final fields (default: with `out_dir`).

    Returns
    -------
    SphRun

    Raises
    ------
    SolverError
        The health check stopped the run (its message; with `out_dir` the last state is
        saved there).
    InputError
        For a case or settings the flume refuses.
    OutputError
        Too little room in `out_dir`.
    """
    from sph.engine.simulation import SimulationError
    from sph.io.output import SnapshotWriter
    from sph.scenarios.flume import flume_from_case, run_flume, run_times, snapshot_interval

    t0 = time.perf_counter()
    num = case.sph
    if flume is None:
        flume = flume_from_case(case)
    steady = num.stop == "steady"
    if out_dir is not None:
        t_end, _ = run_times(flume, num.t_end, num.average, steady)
        _check_room(out_dir, flume.particle_estimate().total, t_end,
                    snapshot_interval(flume, num.output_every), checkpoint)
        if snapshots is None:
            snapshots, snapshot_every = SnapshotWriter(out_dir, "particles"), num.output_every
    try:
        res = run_flume(flume, t_end=num.t_end, average=num.average, threads=num.threads,
                        progress=progress, snapshots=snapshots, snapshot_every=snapshot_every,
                        fields=out_dir is not None if fields is None else fields,
                        checkpoint=_checkpointer(case, "flume", out_dir, checkpoint),
                        resume=resume, steady=steady)
    except SimulationError as exc:
        raise solver_error(exc, out_dir) from exc
    return SphRun(case, flume, res, time.perf_counter() - t0)


def run_sph(case: Case, out_dir: str | Path | None = None,
            progress: Callable[..., None] | None = None,
            checkpoint: dict[str, float | None] | None = None,
            resume: str | Path | None = None) -> dict[str, Any]:
    """The SPH flume of the scene (:func:`run_sph_flume`), measured; files under `out_dir`.

    A scene with a ``[reservoir]`` runs the reservoir release instead (:func:`run_sph_reservoir`).
    `checkpoint` (a schedule: keys every_t, every_wall [s], None = off) writes checkpoints into
    `out_dir`; `resume` continues the run whose checkpoint is in that folder
    (:mod:`sph.io.checkpoint`).
    """
    if case.scene.reservoir is not None:
        return run_sph_reservoir(case, out_dir, progress, checkpoint, resume)
    run = run_sph_flume(case, out_dir=out_dir, progress=progress, checkpoint=checkpoint,
                        resume=resume)
    out = {**_common(case), "method": "sph", **run.result.summary}
    out["wall_time_s"] = run.wall_time_s
    if out_dir is not None:
        _write_sph_files(Path(out_dir), run.result, out)
    return out


def run_sph_reservoir(case: Case, out_dir: str | Path | None = None,
                      progress: Callable[..., None] | None = None,
                      checkpoint: dict[str, float | None] | None = None,
                      resume: str | Path | None = None) -> dict[str, Any]:
    """The reservoir release of a ``[reservoir]`` scene (:mod:`sph.scenarios.reservoir`), measured.

    Returns the summary of :func:`sph.scenarios.reservoir.run_reservoir` (y1, v1, F1, y2,
    y2_belanger, x_toe with ``_std``, averaged over the steady part; mass balance; costs) plus
    ``table``:
    ``[{t, y1, v1, F1, x_front, y2, y2_belanger}, ...]`` at 5, 10, 15, 20 s. With ``out_dir``
    also ``series.csv``, ``surfaces.csv``, ``table.csv``, VTU snapshots every
    ``output_every`` (``particles.pvd``) and the PNGs of :func:`validation.suites.lopez.plot_lopez`.
    """
    from sph.engine.simulation import SimulationError
    from sph.io.output import SnapshotWriter
    from sph.scenarios.reservoir import reservoir_from_case, run_reservoir

    t0 = time.perf_counter()
    release = reservoir_from_case(case)
    if out_dir is not None:
        _check_room(out_dir, release.particle_estimate().total, release.t_end,
                    release.output_every, checkpoint)
    snaps = SnapshotWriter(out_dir, "particles") if out_dir is not None else None
    try:
        res = run_reservoir(release, threads=case.sph.threads, progress=progress,
                            snapshots=snaps,
                            checkpoint=_checkpointer(case, "reservoir", out_dir, checkpoint),
                            resume=resume)
    except SimulationError as exc:
        raise solver_error(exc, out_dir) from exc
    out = {**_common(case), "method": "sph", "model": "reservoir", **res.summary,
           "table": res.table}
    out["wall_time_s"] = time.perf_counter() - t0
    if out_dir is not None:
        _write_reservoir_files(Path(out_dir), res)
    return out


def _write_reservoir_files(out: Path, res: Any) -> None:
    from validation.suites.lopez import plot_lopez, suite_data

    out.mkdir(parents=True, exist_ok=True)

    def fmt(v: float) -> str:
        return f"{v:.6g}" if math.isfinite(v) else ""

    keys = list(res.series)
    with atomic_open(out / "series.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(keys)
        for row in zip(*(res.series[k] for k in keys), strict=True):
            w.writerow([fmt(float(v)) for v in row])
    with atomic_open(out / "table.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        cols = ["t", "y1", "v1", "F1", "x_front", "y2", "y2_belanger", "w",
                "y2_belanger_moving"]
        w.writerow(cols)
        for row in res.table:
            w.writerow([fmt(float(row[c])) for c in cols])
    with atomic_open(out / "surfaces.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["x_m"] + [f"eta_t{s['t']:g}_m" for s in res.surfaces])
        for i, x in enumerate(res.surface_x):
            w.writerow([fmt(float(x))] + [fmt(float(s["eta"][i])) for s in res.surfaces])
    plot_lopez(suite_data(res), out)


def run_case(case: Case, method: str, out_dir: str | Path | None = None,
             progress: Callable[..., None] | None = None,
             checkpoint: dict[str, float | None] | None = None,
             resume: str | Path | None = None) -> dict[str, Any]:
    """Run one method on a case; returns the JSON-ready summary (also written to out_dir).

    `checkpoint` and `resume` apply to SPH (:func:`run_sph`)."""
    if method not in METHODS:
        raise InputError(f"method {method!r} must be one of {', '.join(METHODS)}")
    if method == "belanger":
        if case.scene.inflow is None:
            raise InputError(f"scene {case.scene.name!r}: Belanger needs an [inflow]")
        res = run_belanger(case)
    elif method == "swe1d":
        res = run_swe1d(case, progress, out_dir)
    else:
        res = run_sph(case, out_dir, progress, checkpoint, resume)
    res = _clean(res)
    if out_dir is not None:
        path = Path(out_dir)
        path.mkdir(parents=True, exist_ok=True)
        atomic_write_text(path / f"summary_{method}.json",
                          json.dumps(res, indent=1, allow_nan=False))
    return res


def _write_sph_files(out: Path, res: Any, summary: dict[str, Any]) -> None:
    out.mkdir(parents=True, exist_ok=True)
    keys = list(res.series)
    with atomic_open(out / "series.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([f"{k}" for k in keys])
        for row in zip(*(res.series[k] for k in keys), strict=True):
            w.writerow([f"{v:.6g}" for v in row])
    with atomic_open(out / "profile.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(["x_m", "eta_mean_m", "bed_m", "q_m2_s", "momentum_m3_s2", "beta"])
        cols = [res.profile[k] for k in ("x", "eta", "bed", "q", "momentum", "beta")]
        for row in zip(*cols, strict=True):
            w.writerow(["" if not math.isfinite(v) else f"{v:.6g}" for v in row])
    if res.fields:
        _write_netcdf(out / "fields.nc", res.fields)
    _plot_jump(out / "jump.png", res, summary)


def _write_netcdf(path: Path, fields: dict[str, np.ndarray]) -> None:
    """Gridded fields as NetCDF 3 (scipy.io; opens in ParaView, xarray, ncview)."""
    from scipy.io import netcdf_file

    with atomic_path(path) as tmp, netcdf_file(tmp, "w") as nc:  # closed before the rename
        nc.title = "hjump SPH flume: fields at the end of the run (SI units)"
        nc.createDimension("x", fields["x"].size)
        nc.createDimension("y", fields["y"].size)
        for name in ("x", "y"):
            var = nc.createVariable(name, "f8", (name,))
            var[:] = fields[name]
            var.units = "m"
        for name, unit in (("vorticity", "1/s"), ("u", "m/s"), ("v", "m/s")):
            if name in fields:
                var = nc.createVariable(name, "f8", ("y", "x"))
                data = np.asarray(fields[name], dtype=float)
                var[:] = np.where(np.isfinite(data), data, -9999.0)
                var.units = unit
                var._FillValue = -9999.0


def _plot_jump(path: Path, res: Any, summary: dict[str, Any]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(2, 1, figsize=(9, 6), constrained_layout=True)
    pr = res.profile
    ax.fill_between(pr["x"], pr["bed"], np.nanmin(pr["bed"]) - 0.02, color="0.6", lw=0)
    ax.plot(pr["x"], pr["eta"], "b-", label="SPH surface (time mean)")
    yb = summary.get("y2_belanger")
    if yb:
        ax.axhline(yb, color="k", ls="--", lw=0.8, label=f"Belanger y2 = {yb:.3f} m")
    if summary.get("x_toe") is not None:
        ax.axvline(summary["x_toe"], color="r", lw=0.8, label="toe (mean)")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("level [m]")
    ax.legend(fontsize=8)
    t = res.series["t"]
    bx.plot(t, res.series["y2"], label="y2 [m]")
    bx.plot(t, res.series["tailwater"], label="tailwater [m]")
    bx.plot(t, res.series["x_toe"] / 10.0, label="toe x / 10 [m]")
    bx.axvspan(t[-1] - summary["average_window_s"], t[-1], color="0.9", label="averaged")
    bx.set_xlabel("t [s]")
    bx.legend(fontsize=8)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
