"""The report: the SPH default case, its comparison with the 1D model and Belanger, the
source paper's validation case, the 1D verification suites and the stability maps, as JSON,
CSV, PNG, HTML and Markdown.

``hjump report [--suite quick|full] --out DIR`` writes

- ``report.json``: every number below, with wall times, the suites' cache status and the
  software and machine;
- ``*.csv``: one table per suite (opens in any spreadsheet);
- ``*.png``: the charts; ``report.html``: one page with tables and charts;
- ``report.md``: the headline numbers of each suite (docs/validation.md lists them);
- ``cache/<suite>-<hash>.json``: each suite's result, reused by the next report whose suite
  parameters, package version and source code (sph/, reference/, validation/, data/) are the
  same (:func:`cache_key`).
"""

from __future__ import annotations

import hashlib
import html
import importlib.metadata
import inspect
import json
import math
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from reference.atomic import atomic_write_text
from validation.datasets import DATA_DIR
from validation.defaults import FLUME_VISCOSITY, PAPER_CONFIGURATION
from validation.suites import accuracy as accuracy_suite
from validation.suites import froude as froude_suite
from validation.suites import sph_engine as sph_suite
from validation.suites import stability
from validation.suites import swe1d as suite
from validation.tables import plus_minus, table_html, write_csv

SUITES = ("quick", "full")
ROOT = Path(__file__).resolve().parent.parent
# the code and data a suite's answer depends on: a change to any of them invalidates the cache
SOURCE_DIRS = ("sph", "reference", "validation", "data")

SPH_DEFAULT_SCENE = DATA_DIR / "scenes" / "smooth_f4.toml"
# the SPH default case per report suite: particles per y1, simulated time and the averaging
# window at its end [s]; quick measured at 142-149 s on one thread (docs/validation.md)
SPH_DEFAULT = {"quick": {"particles_per_y1": 5, "t_end": 3.0, "average": 1.0},
               "full": {"particles_per_y1": 10, "t_end": 4.0, "average": 1.5}}
# the accuracy targets for the flume (tests/validation/test_sph_flume_accuracy.py)
Y2_TARGET = 0.03  # |y2 / y2_Belanger - 1|
EL_TARGET = 0.03  # |E_L/E1 - Belanger's|, absolute
MASS_TARGET = 0.005  # |mass balance error|
LOPEZ_FULL = {"dx": 0.2, "t_end": 20.0}  # the paper's spacing and duration


def _log(enabled: bool, msg: str) -> None:
    if enabled:
        sys.stderr.write(msg + "\n")
        sys.stderr.flush()


def json_ready(obj: Any) -> Any:
    """A JSON round-trip copy: numpy to Python, tuples to lists, NaN and inf to None.

    A fresh result goes through it before it is used, so a report drawn from a fresh run and
    one drawn from the cache see the same data.
    """
    def clean(o: Any) -> Any:
        if isinstance(o, dict):
            return {str(k): clean(v) for k, v in o.items()}
        if isinstance(o, list | tuple):
            return [clean(v) for v in o]
        if isinstance(o, np.ndarray):
            return clean(o.tolist())
        if isinstance(o, np.generic):
            o = o.item()
        if isinstance(o, float) and not math.isfinite(o):
            return None
        return o

    return json.loads(json.dumps(clean(obj), allow_nan=False))


# --- the suites ------------------------------------------------------------------------------

class _SimLog:
    """Progress of a long SPH run as a log line every ``every`` seconds of wall time."""

    def __init__(self, label: str, enabled: bool, every: float = 30.0) -> None:
        self.label, self.enabled, self.every = label, enabled, every
        self.last = 0.0

    def __call__(self, t: float, t_end: float, steps: int, wall: float) -> None:
        if not self.enabled or wall - self.last < self.every:
            return
        self.last = wall
        eta = wall * (t_end - t) / t if t > 0 else math.inf
        eta_s = f"{eta:.0f} s" if math.isfinite(eta) else "-"
        _log(True, f"report:   {self.label}: t = {t:.2f} of {t_end:.2f} s, {steps} steps, "
                   f"{wall:.0f} s so far, ETA {eta_s}")


def sph_default(particles_per_y1: float = 5.0, t_end: float = 3.0, average: float = 1.0,
                viscosity: str = FLUME_VISCOSITY, threads: int | None = None,
                progress: Callable[..., None] | None = None,
                fields: bool = False) -> dict[str, Any]:
    """The SPH default case: data/scenes/smooth_f4.toml (y1 = 0.1 m, F1 = 4, the tailgate
    holding the toe at 1 m) in the flume of :mod:`sph.scenarios.flume`, against Belanger.

    Parameters
    ----------
    particles_per_y1 : float
        Resolution: dx = y1 / particles_per_y1 [m] (5: dx = 0.02 m).
    t_end, average : float
        Simulated time and the averaging window at its end [s].
    viscosity : str
        "eddy" (the default case's, :data:`validation.defaults.FLUME_VISCOSITY`),
        "artificial" or "sps".
    threads : int, optional
        Numba threads (default: Numba's, NUMBA_NUM_THREADS).
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s) of :meth:`sph.engine.simulation.Simulation.run`.
    fields : bool
        Also the vorticity: the high-vorticity area over the window and the final field
        (``fields``, :class:`validation.suites.corrugated.VorticityProbe`), so that the
        corrugated-bed suite reuses this run as its smooth bed.

    Returns
    -------
    dict
        ``summary``: the :class:`sph.scenarios.flume.FlumeRun` summary (each measured quantity with
        ``_std``; ``y2_belanger``, ``EL_over_E1_belanger`` of the *measured* inflow) plus
        ``y1_injected``, ``F1_nominal``, ``target_toe`` [m] and the differences
        ``y2_rel_error``, ``EL_over_E1_error`` (absolute), ``toe_error`` [m],
        ``tailwater_rel_error``, ``y2_momentum_rel_error`` (the momentum depth against
        Belanger for the injected stream); ``profile``: the time-mean surface ``x, eta, bed`` [m],
        shape (m,) each; ``series``: ``t, y1, y2, x_toe, tailwater, EL_over_E1``, shape (k,)
        each; ``scene``, ``case_key``. A run the health check stopped gives ``{"error":
        message, ...}`` instead of the measurements.
    """
    from reference.errors import SolverError
    from reference.scene import load_case
    from sph.scenarios.flume import flume_from_case
    from validation.compare import relative_error as rel
    from validation.run_scene import run_sph_flume, with_sph_numerics

    case = with_sph_numerics(load_case(SPH_DEFAULT_SCENE), particles_per_y1=particles_per_y1,
                             viscosity=viscosity, t_end=t_end, average=average,
                             threads=threads, stop="fixed")
    sc = case.scene
    flume = flume_from_case(case)
    base = {"scene": sc.name, "case_key": case.key(), "dx": flume.dx,
            "particles_per_y1": particles_per_y1, "t_end": t_end, "average": average,
            "viscosity": viscosity}
    t0 = time.perf_counter()
    probe, kw = None, {}
    if fields:
        from validation.suites.corrugated import vorticity_probe

        probe, kw = vorticity_probe(flume, t_end, average)
    try:
        res = run_sph_flume(case, flume, progress=progress, **kw).result
    except SolverError as exc:
        return base | {"error": str(exc), "wall_time_s": time.perf_counter() - t0}
    s = dict(res.summary)
    s.update({
        "y1_injected": flume.y1_eff, "F1_nominal": sc.froude, "target_toe": flume.toe,
        "y2_belanger_nominal": sc.y2_belanger,
        "y2_rel_error": rel(s.get("y2"), s.get("y2_belanger")),
        "EL_over_E1_error": (s["EL_over_E1"] - s["EL_over_E1_belanger"]
                             if s.get("EL_over_E1_belanger") is not None else None),
        "toe_error": s["x_toe"] - flume.toe if s.get("x_toe") is not None else None,
        "tailwater_rel_error": rel(s.get("tailwater"), s.get("y2_belanger")),
        "y2_momentum_rel_error": rel(s.get("y2_momentum"), sc.y2_belanger),
        "total_wall_time_s": time.perf_counter() - t0,
    })
    keys = ("t", "y1", "y2", "x_toe", "tailwater", "EL_over_E1")
    return base | {"summary": s, "profile": dict(res.profile),
                   "series": {k: res.series[k] for k in keys}} | (
        {"fields": probe.result(res.fields)} if probe is not None else {})


def compare_default(sph: dict[str, Any]) -> dict[str, Any]:
    """Belanger, the 1D model and the SPH default case on the same scene, side by side.

    Belanger and the 1D model run through :func:`validation.run_scene.run_case`; the SPH
    column is the :func:`sph_default` result already computed (not run again).

    Parameters
    ----------
    sph : dict
        A :func:`sph_default` result.

    Returns
    -------
    dict
        The shape of :func:`validation.compare.compare_case`'s answer: ``scene``,
        ``methods: {belanger, swe1d, sph}``, ``reference``, ``reference_values`` (from the
        scene's nominal inflow) and ``differences: {method: {quantity: {abs, rel,
        reference}}}``; plus ``sph_settings`` (dx, t_end, average, viscosity).
    """
    from reference.errors import InputError, SolverError
    from reference.scene import load_case
    from validation.compare import REFERENCE, differences, reference_values
    from validation.run_scene import run_case

    case = load_case(SPH_DEFAULT_SCENE)
    methods: dict[str, Any] = {}
    for m in ("belanger", "swe1d"):
        try:
            methods[m] = run_case(case, m)
        except (InputError, SolverError) as exc:
            methods[m] = {"error": str(exc)}
    if "error" in sph:
        methods["sph"] = {"error": sph["error"]}
    else:
        methods["sph"] = {"scene": sph["scene"], "method": "sph", **sph["summary"]}
    refs = reference_values(case)
    diffs = {m: differences(r, refs) for m, r in methods.items() if "error" not in r}
    return {"scene": case.scene.name, "methods": methods, "reference": REFERENCE,
            "reference_values": refs, "differences": diffs,
            "sph_settings": {k: sph.get(k) for k in ("dx", "particles_per_y1", "t_end",
                                                      "average", "viscosity")}}


def lopez(dx: float, t_end: float, log: bool = False) -> dict[str, Any]:
    """The Lopez et al. (2010) reservoir release (:func:`validation.suites.lopez.lopez_suite`)
    at spacing ``dx`` [m] to ``t_end`` [s]; its progress is logged where the suite takes a
    ``progress`` callback."""
    from validation.suites.lopez import lopez_suite

    kw: dict[str, Any] = {"dx": dx, "t_end": t_end}
    if "progress" in inspect.signature(lopez_suite).parameters:
        kw["progress"] = _SimLog("lopez", log)
    return lopez_suite(**kw)


def lopez_quick() -> dict[str, float]:
    """The quick report's Lopez settings: the suite's own quick spacing, 10 s of the 20 s
    (measured: the 20 s at that spacing cost 140 s of CPU on one thread, over the ~2 min a
    quick suite may take)."""
    from validation.suites.lopez import QUICK_DX

    return {"dx": QUICK_DX, "t_end": 10.0}


def corrugated_settings(suite_name: str) -> dict[str, Any]:
    """The corrugated-bed suite's parameters (:data:`validation.suites.corrugated.SETTINGS`)."""
    from validation.suites.corrugated import SETTINGS

    return dict(SETTINGS[suite_name])


def corrugated_run(params: dict[str, Any], smooth: dict[str, Any], log: bool) -> dict[str, Any]:
    """The corrugated-bed suite (:func:`validation.suites.corrugated.corrugated_suite`) with
    ``smooth`` (the ``sph_default`` result) as its smooth bed where the settings match."""
    from validation.suites.corrugated import corrugated_suite

    return corrugated_suite(**{k: v for k, v in params.items() if k != "needs"}, smooth=smooth,
                            progress=lambda label: _SimLog(label, log),
                            log=lambda m: _log(log, "report:   " + m))


def paper_run(corrugated: dict[str, Any], log: bool) -> dict[str, Any]:
    """The four beds in the source paper's configuration beside the corrugated suite's
    (:func:`validation.suites.paper.paper_configuration_suite`)."""
    from validation.suites.paper import paper_configuration_suite

    return paper_configuration_suite(corrugated,
                                     progress=lambda label: _SimLog(label, log),
                                     log=lambda m: _log(log, "report:   " + m))


def _paper_html(result: dict[str, Any]) -> list[str]:
    from validation.suites.paper import html_section

    return html_section(result)


def _corrugated_html(result: dict[str, Any], charts: dict[str, Path]) -> list[str]:
    from validation.suites.corrugated import html_section

    return html_section(result, charts)


@dataclass(frozen=True)
class Suite:
    """One suite of the report: its name, its parameters (they key the cache) and how to
    run it, ``run(params, results so far)``; ``needs`` names the suites it reads."""

    name: str
    params: dict[str, Any]
    run: Callable[[dict[str, Any], dict[str, Any]], Any]
    needs: tuple[str, ...] = ()
    compiled_1d: bool = False  # loads the 1D model's compiled code (warm_up first)


def suite_plan(suite_name: str = "quick", log: bool = False) -> list[Suite]:
    """The suites of a report, in the order they run.

    Parameters
    ----------
    suite_name : str
        "quick" (minutes on 2 cores) or "full" (an hour or more: 10 particles per y1, the
        Lopez case at the paper's dx, the SPH dam break and still-water tank).
    log : bool
        Progress lines on stderr from the long runs.

    Returns
    -------
    list of Suite
    """
    if suite_name not in SUITES:
        from reference.errors import InputError

        raise InputError(f"report suite {suite_name!r} must be one of "
                         f"{', '.join(SUITES)}")
    quick = suite_name == "quick"
    stoker_cells = [50, 100, 200] if quick else [100, 200, 400, 800]

    def one_d(name: str, params: dict[str, Any], fn: Callable[..., Any]) -> Suite:
        return Suite(name, params, lambda p, _: fn(**p), compiled_1d=True)

    plan = [
        one_d("default_case", {}, suite.default_case),
        one_d("lake_at_rest", {}, suite.lake_at_rest),
        one_d("stoker", {"cells": stoker_cells}, lambda cells: suite.stoker(tuple(cells))),
        one_d("stoker_plain_maccormack", {"cells": stoker_cells, "tvd": "none"},
              lambda cells, tvd: suite.stoker(tuple(cells), tvd=tvd)),
        one_d("bump_shock", {"cells": [100, 200] if quick else [100, 200, 400]},
              lambda cells: suite.bump_shock(tuple(cells))),
        one_d("froude_sweep", {"cells": 200 if quick else 400}, suite.froude_sweep),
        one_d("gharangik_test4", {"cells": 200 if quick else 400}, suite.gharangik_test4),
        one_d("courant_map", {"froudes": [4.0] if quick else [2.0, 4.0, 8.0],
                              "courants": [0.5, 0.9] if quick else [0.3, 0.5, 0.7, 0.9],
                              "cells": 100 if quick else 200},
              lambda froudes, courants, cells: suite.courant_map(
                  froudes=tuple(froudes), courants=tuple(courants), cells=cells)),
        # where each method fails: the quick SPH map is at a/10 (about 30 s), the full at a/20
        Suite("sph_stability", {"quick": quick}, lambda p, _: stability.sph_stability_map(
            quick=p["quick"], log=lambda m: _log(log, "report:   " + m))),
        one_d("swe1d_stability", {"quick": quick}, stability.swe1d_stability_map),
        Suite("sph_default", {"scene": SPH_DEFAULT_SCENE.name, **SPH_DEFAULT[suite_name],
                              "viscosity": FLUME_VISCOSITY},
              lambda p, _: sph_default(**{k: v for k, v in p.items() if k != "scene"},
                                       progress=_SimLog("sph_default", log),
                                       fields=True)),  # the corrugated suite's smooth bed
        Suite("compare_default", {"scene": SPH_DEFAULT_SCENE.name},
              lambda p, done: compare_default(done["sph_default"]), needs=("sph_default",),
              compiled_1d=True),
        # the Froude suite: SPH and 1D over F1 = 2-8; its F1 = 4 point is sph_default's (not rerun)
        Suite("froude_sph", froude_suite.FROUDE_SUITE[suite_name],
              lambda p, done: froude_suite.froude_suite(
                  **{k: v for k, v in p.items() if k != "needs"},
                  sph_default=done["sph_default"],
                  progress=lambda label: _SimLog(label, log)),
              needs=("sph_default",), compiled_1d=True),
        # the accuracy suite: error against wall time (SPH resolutions, 1D cells, Clawpack)
        Suite("accuracy_speed", accuracy_suite.ACCURACY_SUITE[suite_name],
              lambda p, done: accuracy_suite.accuracy_suite(
                  **{k: v for k, v in p.items() if k != "needs"},
                  sph_default=done["sph_default"],
                  progress=lambda label: _SimLog(label, log)),
              needs=("sph_default",), compiled_1d=True),
        # the corrugated suite: the four beds; the smooth bed is sph_default's where settings match
        Suite("corrugated", corrugated_settings(suite_name),
              lambda p, done: corrugated_run(p, done["sph_default"], log),
              needs=("sph_default",)),
        Suite("lopez", lopez_quick() if quick else dict(LOPEZ_FULL),
              lambda p, _: lopez(p["dx"], p["t_end"], log=log)),
    ]
    if not quick:  # the SPH engine checks take minutes; the quick report skips them
        # the paper's configuration on the four beds at the corrugated suite's settings
        plan.append(Suite("paper_configuration",
                          corrugated_settings(suite_name) | {"configuration":
                                                             dict(PAPER_CONFIGURATION)},
                          lambda p, done: paper_run(done["corrugated"], log),
                          needs=("corrugated",)))
        # both wall methods: the tank, and the dam break (repulsive at a/20, also with the
        # source paper's SPS and MLS)
        plan += [Suite("sph_hydrostatic", {"dx": 0.05, "boundaries": ["dynamic", "repulsive"]},
                       lambda p, _: sph_suite.hydrostatic(
                           dx=p["dx"], boundaries=tuple(p.get("boundaries", ("dynamic",))))),
                 Suite("sph_dambreak", {"dx_over_a": [1 / 20, 1 / 40],
                                        "repulsive_dx_over_a": [1 / 20]},
                       lambda p, _: sph_suite.dambreak(
                           tuple(p["dx_over_a"]),
                           repulsive=tuple(p.get("repulsive_dx_over_a", ()))))]
    return plan


# --- the cache -------------------------------------------------------------------------------

def package_version() -> str:
    """The installed hjump version ("unknown" when it is not installed)."""
    try:
        return importlib.metadata.version("hjump")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def source_hash(root: Path = ROOT, dirs: Sequence[str] = SOURCE_DIRS) -> str:
    """sha256 over the Python sources of sph/, reference/, validation/ and every file of
    data/ (relative path and content, in sorted order): any edit changes it."""
    h = hashlib.sha256()
    for d in dirs:
        base = root / d
        files = base.rglob("*") if d == "data" else base.rglob("*.py")
        for p in sorted(f for f in files if f.is_file() and "__pycache__" not in f.parts):
            h.update(p.relative_to(root).as_posix().encode() + b"\0")
            h.update(p.read_bytes() + b"\0")
    return h.hexdigest()


def cache_key(name: str, params: dict[str, Any], version: str, source: str) -> str:
    """The cache key of a suite: 16 hex digits of sha256 over its name, parameters (canonical
    JSON), the package version and :func:`source_hash`."""
    text = json.dumps({"suite": name, "params": params, "version": version, "source": source},
                      sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _read_cache(path: Path, key: str) -> dict[str, Any] | None:
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # missing or damaged (an interrupted write): run the suite again
    return entry if isinstance(entry, dict) and entry.get("key") == key else None


def _write_cache(path: Path, entry: dict[str, Any]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(entry, allow_nan=False))  # never half a cache entry


def run_suites(suite_name: str = "quick", log: bool = False,
               cache_dir: str | Path | None = None, use_cache: bool = True,
               names: Sequence[str] | None = None,
               status: TextIO | None = None) -> dict[str, Any]:
    """Run the report's suites (or reuse their cached results); return JSON-ready data.

    Parameters
    ----------
    suite_name : str
        "quick" or "full" (:func:`suite_plan`).
    log : bool
        Progress lines on stderr: each suite's start and end, the long runs' progress.
    cache_dir : str or Path, optional
        Where each suite's result is stored as ``<suite>-<key>.json`` (:func:`cache_key`);
        None: nothing is cached.
    use_cache : bool
        False: run every suite again (the results are still stored).
    names : sequence of str, optional
        Only these suites (and those they need); default all of the plan.
    status : text stream, optional
        Where each suite's start and end go as one flushed line each, whether or not the
        stream is a terminal: ``[report] NAME: start``, ``[report] NAME: done in T s``, or
        ``[report] NAME: cached (...)`` alone (``hjump report``: stdout). None: those lines
        go to stderr with the progress, where ``log`` is on.

    Returns
    -------
    dict
        ``{suite name: its result}`` plus ``suite_runs: {name: {key, cached, wall_time_s,
        created, params, cache_file}}`` (``wall_time_s`` of the run that made the result)
        ``suite``, ``version`` and ``source_hash`` (what the keys were made of; empty
        without a cache).
    """
    plan = suite_plan(suite_name, log=log)
    if names is not None:
        unknown = set(names) - {s.name for s in plan}
        if unknown:
            from reference.errors import InputError

            raise InputError(f"unknown report suite(s) {', '.join(sorted(unknown))}")
        wanted = set(names)
        for s in reversed(plan):
            if s.name in wanted:
                wanted.update(s.needs)
        plan = [s for s in plan if s.name in wanted]
    cache = Path(cache_dir) if cache_dir is not None else None
    version, source = package_version(), source_hash() if cache is not None else ""
    out: dict[str, Any] = {}
    runs: dict[str, Any] = {}
    warm = False

    def say(msg: str) -> None:  # a suite's start or end
        if status is None:
            _log(log, "report: " + msg)
        else:
            status.write(f"[report] {msg}\n")
            status.flush()  # seen as it happens, also in a file or a pipe

    for s in plan:
        params = dict(s.params)
        if s.needs:  # a suite that reads another is stale when that one is
            params["needs"] = {n: runs[n]["key"] for n in s.needs}
        key = cache_key(s.name, params, version, source)
        path = cache / f"{s.name}-{key}.json" if cache is not None else None
        entry = _read_cache(path, key) if path is not None and use_cache else None
        cached = entry is not None
        if entry is not None:
            say(f"{s.name}: cached ({entry['cache_file']}, ran in "
                f"{entry['wall_time_s']:.1f} s on {entry['created']})")
        else:
            if s.compiled_1d and not warm:
                suite.warm_up()  # load the compiled code first: the timings are of the solving
                warm = True
            say(f"{s.name}: start")
            t0 = time.perf_counter()
            result = json_ready(s.run(params, out))
            wall = time.perf_counter() - t0
            say(f"{s.name}: done in {wall:.1f} s")
            entry = {"suite": s.name, "key": key, "params": params, "version": version,
                     "created": time.strftime("%Y-%m-%d %H:%M:%S"), "wall_time_s": wall,
                     "cache_file": path.name if path is not None else None,
                     "result": result}
            if path is not None:
                _write_cache(path, entry)
        out[s.name] = entry["result"]
        runs[s.name] = {"key": key, "cached": cached, "params": params,
                        "wall_time_s": entry["wall_time_s"], "created": entry["created"],
                        "cache_file": entry["cache_file"]}
    out["suite_runs"] = runs
    out["suite"] = suite_name
    out["version"], out["source_hash"] = version, source
    return out
def environment() -> dict[str, Any]:
    """The software versions and the machine the report ran on (its footer).

    Returns
    -------
    dict
        ``versions: {python, hjump, numpy, numba, scipy, matplotlib, meshio, dask}`` ("not
        installed" where absent) and ``machine: {platform, machine, processor, cpu_count,
        cpus_usable, numba_threads}`` (processor: /proc/cpuinfo's model name where there is
        one).
    """
    from numba import config as numba_config

    from validation.manifest import machine_info, software_versions

    return {"versions": software_versions(),
            "machine": machine_info() | {"numba_threads": int(numba_config.NUMBA_NUM_THREADS)}}


def write_report(out_dir: str | Path, suite_name: str = "quick", log: bool = False,
                 use_cache: bool = True, status: TextIO | None = None) -> list[Path]:
    """Run the suites (or reuse ``out_dir/cache``) and write the report files.

    Parameters
    ----------
    out_dir : str or Path
        Output folder (created); the cache is its ``cache/``.
    suite_name : str
        "quick" or "full" (:func:`suite_plan`).
    log : bool
        Progress on stderr.
    use_cache : bool
        False runs every suite again (``hjump report --no-cache``).
    status : text stream, optional
        Each suite's start and end, a flushed line each (:func:`run_suites`).

    Returns
    -------
    list of Path
        The files written, ``report.html`` last.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    data = run_suites(suite_name, log=log, cache_dir=out / "cache", use_cache=use_cache,
                      status=status)
    data["total_wall_time_s"] = time.perf_counter() - t0
    data["environment"] = environment() | {"source_hash": data["source_hash"]}
    paths = [out / "report.json"]
    atomic_write_text(paths[0], json.dumps(data, allow_nan=False, indent=1))
    for name in ("froude_sweep", "stoker", "stoker_plain_maccormack", "bump_shock",
                 "courant_map"):
        paths.append(write_csv(out / f"{name}.csv", data[name]))
    paths.append(write_csv(out / "gharangik_test4.csv", data["gharangik_test4"]["runs"]))
    for name in ("sph_stability", "swe1d_stability"):
        paths.append(write_csv(out / f"{name}.csv", data[name]))
    paths.append(write_csv(out / "sph_default.csv", sph_verdicts(data["sph_default"])))
    from validation.compare import write_compare

    paths += write_compare(data["compare_default"], out)  # compare.json, compare.csv
    paths.append(write_csv(out / "lopez.csv", lopez_rows(data["lopez"])))
    for name in ("froude_sph", "accuracy_speed"):  # suites 1 and 4
        if name in data:
            paths.append(write_csv(out / f"{name}.csv", data[name]["rows"]))
    charts = {
        "profile": suite.plot_profile(data["default_case"], out / "profile.png"),
        "froude": suite.plot_froude_sweep(data["froude_sweep"], out / "froude_sweep.png"),
        "stoker": suite.plot_stoker(data["stoker"], data["stoker_plain_maccormack"],
                               out / "stoker.png"),
        "gharangik": suite.plot_gharangik(data["gharangik_test4"], out / "gharangik_test4.png"),
        "courant": suite.plot_courant(data["courant_map"], out / "courant_map.png"),
        "sph_stability": stability.plot_stability_map(
            data["sph_stability"], out / "sph_stability.png", label=stability.sph_label,
            title="SPH dam break (a = 1 m, 1 s): where it fails (cell text: pressure noise / "
                  "the default's)"),
        "swe1d_stability": stability.plot_stability_map(
            data["swe1d_stability"], out / "swe1d_stability.png", label=stability.swe1d_label,
            title="1D model, steady jump: where it fails (cell text: largest over-/undershoot)"),
    }
    sd = data["sph_default"]
    if "error" not in sd:
        from validation.plots import plot_flume

        s = sd["summary"]
        charts["sph_default"] = plot_flume(
            out / "sph_default.png", sd["profile"], sd["series"], s,
            title=f"SPH default case ({sd['scene']}, {sd['particles_per_y1']:g} particles per "
                  f"y1, {sd['viscosity']} viscosity): y2 {_pct(s['y2_rel_error'], 1)} vs "
                  "Belanger of the measured inflow")
    from validation.suites.lopez import plot_lopez

    for p in plot_lopez(data["lopez"], out):
        charts[p.stem] = p
    if "froude_sph" in data:
        charts["froude_sph"] = froude_suite.plot_froude_suite(data["froude_sph"],
                                                              out / "froude_sph.png")
    if "accuracy_speed" in data:
        charts["accuracy_speed"] = accuracy_suite.plot_accuracy(data["accuracy_speed"],
                                                                out / "accuracy_speed.png")
    if "corrugated" in data:  # corrugated.csv, corrugated_claims.csv and 4 charts
        from validation.suites.corrugated import write_outputs

        more, corrugated_charts = write_outputs(data["corrugated"], out)
        paths += more
        charts.update(corrugated_charts)
    if "paper_configuration" in data:  # paper_configuration.csv and its claims
        from validation.suites.paper import write_outputs as paper_outputs

        paths += paper_outputs(data["paper_configuration"], out)
    if "sph_dambreak" in data:
        charts["dambreak"] = sph_suite.plot_dambreak(data["sph_dambreak"], out / "sph_dambreak.png")
    paths += list(charts.values())
    paths.append(_write_markdown(data, out / "report.md"))
    paths.append(_write_html(data, charts, out / "report.html"))
    return paths


# --- the SPH default case, the comparison and the Lopez case in tables ----------------------

def _num(v: Any, fmt: str = "{:.4g}") -> str:
    return "-" if v is None else fmt.format(v)


def sph_verdicts(sd: dict[str, Any]) -> list[dict[str, Any]]:
    """The SPH default case as rows: each measured quantity with its std, its reference, the
    difference and, where the flume has a target, whether it meets it.

    Parameters
    ----------
    sd : dict
        A :func:`sph_default` result.

    Returns
    -------
    list of dict
        ``{quantity, unit, value, std, reference, reference_value, difference,
        difference_unit, target, verdict}``; a failed run gives one row with its message.
    """
    if "error" in sd:
        return [{"quantity": "run", "verdict": "failed", "reference": sd["error"]}]
    s = sd["summary"]

    def row(q: str, unit: str, key: str, ref: str, ref_val: Any, diff: Any, diff_unit: str,
            target: str = "", ok: bool | None = None) -> dict[str, Any]:
        return {"quantity": q, "unit": unit, "value": s.get(key), "std": s.get(f"{key}_std"),
                "reference": ref, "reference_value": ref_val, "difference": diff,
                "difference_unit": diff_unit, "target": target,
                "verdict": "" if ok is None else ("meets" if ok else "misses")}

    def within(v: Any, tol: float) -> bool | None:
        return None if v is None else abs(v) <= tol

    y1_in = s["y1_injected"]
    bel = "Belanger, measured inflow"
    f1_diff = s["F1"] - s["F1_nominal"] if s.get("F1") is not None else None
    y1_diff = s["y1"] / y1_in - 1.0 if s.get("y1") is not None else None
    return [
        row("y1 (mid supercritical reach)", "m", "y1", "injected stream (rows x dx)", y1_in,
            y1_diff, "rel"),
        row("F1", "-", "F1", "scene F1", s["F1_nominal"], f1_diff, "abs"),
        row("y2", "m", "y2", bel, s.get("y2_belanger"), s.get("y2_rel_error"), "rel",
            f"|diff| <= {100 * Y2_TARGET:g} %", within(s.get("y2_rel_error"), Y2_TARGET)),
        # what the section's flow settles to once its velocity profile is uniform (no verdict:
        # on the frictionless bed this checks the momentum balance from the gate, not the
        # depth; docs/flume.md "Measuring")
        row("y2 from the momentum flux at the y2 section", "m", "y2_momentum",
            "Belanger, injected stream", s.get("y2_belanger_nominal"),
            s.get("y2_momentum_rel_error"), "rel"),
        row("momentum coefficient beta at the y2 section", "-", "beta2",
            "uniform velocity profile", 1.0,
            s["beta2"] - 1.0 if s.get("beta2") is not None else None, "abs"),
        row("E_L/E1", "-", "EL_over_E1", bel, s.get("EL_over_E1_belanger"),
            s.get("EL_over_E1_error"), "abs", f"|diff| <= {EL_TARGET:g}",
            within(s.get("EL_over_E1_error"), EL_TARGET)),
        row("toe x", "m", "x_toe", "tailgate target", s["target_toe"], s.get("toe_error"),
            "abs m", f"std < y1 = {y1_in:g} m",
            None if s.get("x_toe_std") is None else s["x_toe_std"] < y1_in),
        row("tailwater (outlet)", "m", "tailwater", bel, s.get("y2_belanger"),
            s.get("tailwater_rel_error"), "rel"),
        {"quantity": "steady", "unit": "", "value": s.get("steady"), "std": None,
         "reference": "y2 over the window's halves within 2 %", "reference_value": None,
         "difference": None, "difference_unit": "", "target": "steady",
         "verdict": "meets" if s.get("steady") else "misses"},
        {"quantity": "mass balance error", "unit": "-", "value": s.get("mass_balance_error"),
         "std": None, "reference": "in - out - storage, over in", "reference_value": 0.0,
         "difference": s.get("mass_balance_error"), "difference_unit": "rel",
         "target": f"|diff| < {100 * MASS_TARGET:g} %",
         "verdict": "meets" if within(s.get("mass_balance_error"), MASS_TARGET) else "misses"},
    ]


def _diff_text(r: dict[str, Any]) -> str:
    d = r.get("difference")
    if d is None:
        return "-"
    unit = r.get("difference_unit")
    if unit == "rel":
        return f"{100 * d:+.2f} %"
    return f"{d:+.4f}" + (" m" if unit == "abs m" else "")


def _sph_default_html(sd: dict[str, Any], charts: dict[str, Path]) -> list[str]:
    head = ["<h2>SPH default case: smooth bed, y1 = 0.1 m, F1 = 4 (data/scenes/smooth_f4.toml)"
            "</h2>"]
    if "error" in sd:
        return head + [f"<p><b>The run failed</b>: {html.escape(sd['error'])}</p>"]
    s = sd["summary"]
    def value(r: dict[str, Any]) -> str:
        v = r["value"]
        if isinstance(v, bool):
            return html.escape(str(v))
        return plus_minus(v, r["std"], "{:.2e}" if r["quantity"].startswith("mass") else "{:.4f}")

    rows = "".join(
        f"<tr><td style='text-align:left'>{html.escape(r['quantity'])}</td>"
        f"<td>{value(r)}</td><td>{html.escape(r['unit'])}</td>"
        f"<td style='text-align:left'>{html.escape(r['reference'])}</td>"
        f"<td>{_num(r['reference_value'], '{:.4f}')}</td><td>{_diff_text(r)}</td>"
        f"<td>{html.escape(r['target'])}</td><td>{r['verdict']}</td></tr>"
        for r in sph_verdicts(sd))
    return head + [
        f"<p>The flume of sph.scenarios.flume at {sd['particles_per_y1']:g} particles per y1 (dx = "
        f"{sd['dx']:g} m), {sd['viscosity']} viscosity, the tailwater controller holding the "
        f"toe at {s['target_toe']:g} m; {sd['t_end']:g} s of flow, each figure the mean ± std "
        f"over the last {sd['average']:g} s. Belanger's y2 and E_L/E1 are those of the "
        "<i>measured</i> inflow (y1 and q / y1 midway between the gate and the toe); for the "
        f"scene's nominal inflow y2 = {s['y2_belanger_nominal']:.4f} m. Targets: the issue's "
        "(tests/validation/test_sph_flume_accuracy.py).</p>",
        "<table><tr><th>quantity</th><th>SPH (mean ± std)</th><th>unit</th><th>reference</th>"
        "<th>value</th><th>difference</th><th>target</th><th>verdict</th></tr>"
        f"{rows}</table>",
        f"<p>{s['n_particles']} particles ({s['n_fluid']} fluid), {s['n_steps']} steps, "
        f"{s['wall_time_s']:.1f} s wall on {s['threads']} thread(s) "
        f"({s['particle_steps_per_s']:,.0f} particle-steps/s); inflow counted "
        f"{_pct(s.get('inflow_error'), 2)} from rho0 q t.</p>",
        f"<img src='{charts['sph_default'].name}' alt='SPH default case: surface and series'>",
    ]


def _compare_html(cmp: dict[str, Any]) -> list[str]:
    from validation.compare import QUANTITIES

    methods = list(cmp["methods"])
    res, refs, diffs = cmp["methods"], cmp["reference_values"], cmp["differences"]
    head = "".join(f"<th>{html.escape(m)}</th>" for m in methods)
    body = []
    for key, label, unit, fmt in QUANTITIES:
        cells = []
        for m in methods:
            r = res[m]
            cells.append("failed" if "error" in r else plus_minus(r.get(key), r.get(f"{key}_std")
                                                           or None, fmt))
        ref = refs.get(key)
        body.append(f"<tr><td style='text-align:left'>{html.escape(label)} [{unit}]</td>"
                    + "".join(f"<td>{c}</td>" for c in cells)
                    + f"<td>{fmt.format(ref['value']) if ref else '-'}</td>"
                    f"<td style='text-align:left'>{html.escape(ref['source']) if ref else ''}"
                    "</td></tr>")
    for key, label, _, _ in QUANTITIES:
        if key not in refs:
            continue
        vals = []
        for m in methods:
            d = diffs.get(m, {}).get(key)
            vals.append("-" if d is None else (f"{100 * d['rel']:+.3g} %" if d["rel"] is not None
                                               else f"{d['abs']:+.4g}"))
        if any(v != "-" for v in vals):
            body.append(f"<tr><td style='text-align:left'>{html.escape(label)} vs ref</td>"
                        + "".join(f"<td>{v}</td>" for v in vals)
                        + f"<td></td><td style='text-align:left'>"
                        f"{html.escape(refs[key]['source'])}</td></tr>")
    fails = [f"<p>{html.escape(m)} failed: {html.escape(r['error'])}</p>"
             for m, r in res.items() if "error" in r]
    st = cmp["sph_settings"]
    return [
        "<h2>The default scene with each method</h2>",
        f"<p>{html.escape(cmp['scene'])}: Belanger and the 1D model (hjump run) beside the SPH "
        f"default case above ({st['particles_per_y1']:g} particles per y1, {st['t_end']:g} s, "
        "not run again). References as <code>hjump compare</code> (docs/compare.md): the "
        "scene's nominal inflow; SPH's own Belanger reference (its measured inflow) is in the "
        "table above. Also in compare.json and compare.csv.</p>",
        f"<table><tr><th>quantity</th>{head}<th>reference</th><th>source</th></tr>"
        f"{''.join(body)}</table>", *fails]


LOPEZ_KEYS = ["t", "status", "y1", "y1_paper", "v1", "v1_paper", "F1", "F1_paper", "y2",
              "y2_paper_sph1", "y2_paper_sph2", "y2_paper_analytic", "y2_belanger",
              "y2_rel_error_sph1", "y2_rel_error_sph2", "y2_rel_error_analytic",
              "y2_rel_error_own_belanger"]


def lopez_rows(lz: dict[str, Any]) -> list[dict[str, Any]]:
    """The Lopez result's rows against the paper's Table 1, each with a ``status``:
    "measured", "no jump found" (the run reached the time, the probes found no jump) or
    "not reached" (after ``t_end``)."""
    reached = {round(r["t"], 9) for r in lz["table"]}
    out = []
    for r in lz["rows"]:
        if round(r["t"], 9) not in reached:
            status = "not reached"
        else:
            status = "measured" if r.get("y2") is not None else "no jump found"
        out.append(r | {"status": status})
    return out


def _lopez_html(lz: dict[str, Any], charts: dict[str, Path]) -> list[str]:
    s = lz["summary"]
    rows = lopez_rows(lz)
    short = (f" (shorter than the paper's 20 s to keep the quick report in minutes; "
             f"{sum(r['status'] == 'not reached' for r in rows)} of the table's times are not "
             "reached)" if lz["t_end"] < 20 else "")
    missing = [r["t"] for r in rows if r["status"] == "no jump found"]
    note = (f"<p><b>No jump found</b> at t = {', '.join(f'{t:g}' for t in missing)} s: the "
            "run reached these times but its probes found no jump (jump found in "
            f"{100 * (s.get('jump_found_fraction') or 0):.0f} % of the samples of the steady "
            "part), so there is nothing of ours to compare there.</p>" if missing else "")
    imgs = [f"<img src='{charts[n].name}' alt='{n}'>" for n in ("lopez_y2", "lopez_profiles")
            if n in charts]
    return [
        "<h2>The source paper's validation case: the Lopez et al. (2010) reservoir release</h2>",
        f"<p>data/scenes/lopez2010.toml (SPH2, SPS viscosity) at dx = {lz['dx']:g} m (the "
        f"paper's: 0.2 m), {lz['t_end']:g} s of flow{short}; {s.get('n_particles', '-')} "
        f"particles, {s.get('n_steps', '-')} steps, {lz['total_wall_time_s']:.0f} s. Against "
        "the source paper's Table 1 (its reproduction of Lopez et al.): its SPH1 (artificial "
        "viscosity), SPH2 (SPS) and analytic (Belanger of its y1, F1) y2; errors relative; "
        "y2_belanger is Belanger's y2 of our y1, F1.</p>", note,
        table_html(rows, LOPEZ_KEYS), *imgs,
        "<p>Data: " + html.escape(" ".join(lz["citation"][:2])) + "</p>",
    ]


def _runs_html(data: dict[str, Any]) -> list[str]:
    rows = []
    for name, r in data["suite_runs"].items():
        params = ", ".join(f"{k} = {v}" for k, v in r["params"].items() if k != "needs")
        status = (f"cached ({r['created']})" if r["cached"] else "ran")
        rows.append(f"<tr><td style='text-align:left'>{html.escape(name)}</td>"
                    f"<td style='text-align:left'>{html.escape(params)}</td>"
                    f"<td>{html.escape(status)}</td><td>{r['wall_time_s']:.1f}</td></tr>")
    n = sum(r["cached"] for r in data["suite_runs"].values())
    return [f"<h2>Suites ({html.escape(data['suite'])}): {n} of {len(data['suite_runs'])} "
            "cached</h2>",
            "<p>A cached suite is reused from cache/ because its parameters, the package "
            "version and the source (sph/, reference/, validation/, data/) are unchanged; "
            "<code>hjump report --no-cache</code> runs it again. Wall time: of the run that "
            "made the result.</p>",
            "<table><tr><th>suite</th><th>parameters</th><th>status</th><th>wall time [s]</th>"
            f"</tr>{''.join(rows)}</table>"]


def _footer_html(env: dict[str, Any]) -> list[str]:
    v, m = env["versions"], env["machine"]
    soft = ", ".join(f"{k} {html.escape(str(x))}" for k, x in v.items())
    return ["<footer><hr><p><b>Software</b>: " + soft + ".</p>",
            f"<p><b>Machine</b>: {html.escape(m['platform'])} ({html.escape(m['machine'])}), "
            f"{html.escape(m['processor'])}; os.cpu_count() = {m['cpu_count']}, usable CPUs "
            f"{m['cpus_usable']}, Numba threads {m['numba_threads']}.</p>",
            f"<p><b>Source</b>: sha256 {html.escape(env.get('source_hash') or '-')} of sph/, "
            "reference/, validation/ and data/ (the cache key's).</p></footer>"]
def _write_html(data: dict[str, Any], charts: dict[str, Path], path: Path) -> Path:
    dc = data["default_case"]
    keys = ["method", "y1", "v1", "F1", "q", "y2", "x_toe", "E1", "E2", "EL_over_E1",
            "wall_time_s"]
    gc = data["gharangik_test4"]
    lake = data["lake_at_rest"]
    n_cached = sum(r["cached"] for r in data["suite_runs"].values())
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>hjump report</title>",
        "<style>body{font-family:sans-serif;max-width:60em;margin:2em auto}"
        "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #ccc;"
        "padding:2px 6px;text-align:right}img{max-width:100%}</style></head><body>",
        "<h1>hjump report: the SPH default case, the 1D model and analytic references</h1>",
        f"<p>Suite <b>{html.escape(data['suite'])}</b>; this report took "
        f"{data['total_wall_time_s']:.1f} s ({n_cached} of {len(data['suite_runs'])} suites "
        "reused from the cache, see the table at the end). Every number here is in "
        "report.json.</p>",
        *_sph_default_html(data["sph_default"], charts),
        *_compare_html(data["compare_default"]),
        *(froude_suite.html_section(data["froude_sph"], charts["froude_sph"].name)
          if "froude_sph" in data else []),
        *(accuracy_suite.html_section(data["accuracy_speed"], charts["accuracy_speed"].name)
          if "accuracy_speed" in data else []),
        *(_corrugated_html(data["corrugated"], charts) if "corrugated" in data else []),
        *(_paper_html(data["paper_configuration"]) if "paper_configuration" in data else []),
        *_lopez_html(data["lopez"], charts),
        "<h2>1D model and Belanger: default case, y1 = 0.1 m, F1 = 4</h2>",
        table_html([dc["belanger"], dc["swe1d"]], keys),
        f"<img src='{charts['profile'].name}'>",
        "<h2>Steady jumps, F1 = 2-8, against Belanger</h2>",
        "<p>Started from a jump smeared over 10 cells at Belanger's tailwater (frictionless "
        "bed); y2 read six cells downstream of the captured shock.</p>",
        table_html(data["froude_sweep"], ["F1", "status", "y2_error", "EL_over_E1",
                                           "EL_over_E1_belanger", "momentum_mismatch",
                                           "toe_drift_cells", "undershoot", "n_steps",
                                           "wall_time_s"]),
        f"<img src='{charts['froude'].name}'>",
        "<h2>Where the scheme fails: Courant number, F1 and the TVD term</h2>",
        table_html(data["courant_map"], ["tvd", "F1", "courant", "status", "undershoot",
                                          "y2_error", "wall_time_s"]),
        f"<img src='{charts['courant'].name}'>",
        "<h2>Stoker wet dam break (L1 error and order)</h2>",
        table_html(data["stoker"], ["cells", "dx", "l1_relative", "order", "total_variation",
                                     "total_variation_exact", "wall_time_s"]),
        "<p>Plain MacCormack (TVD term off):</p>",
        table_html(data["stoker_plain_maccormack"], ["cells", "dx", "status", "l1_relative",
                                                      "order", "total_variation", "message"]),
        f"<img src='{charts['stoker'].name}'>",
        "<h2>Transcritical flow over a bump with a shock (SWASHES)</h2>",
        table_html(data["bump_shock"], ["cells", "dx", "x_shock", "x_shock_exact",
                                         "error_cells", "h_max_error_smooth", "wall_time_s"]),
        "<h2>Lake at rest over a sinusoidal bed</h2>",
        f"<p>max |eta - eta0| = {lake['eta_error']:.2e} m, max |q| = {lake['q_max']:.2e} "
        f"m<sup>2</sup>/s after {lake['t_end']} s ({lake['n_steps']} steps).</p>",
        "<h2>Gharangik &amp; Chaudhry (1991) Test 4</h2>",
        f"<p>Measured toe between x = {gc['measured_toe'][0]} and {gc['measured_toe'][1]} m. "
        "Manning n for this test is not confirmed (flume range 0.008-0.011), so the model is "
        "run across the range.</p>",
        table_html(gc["runs"], ["manning", "x_toe", "rms_m", "rms_outside_jump_m", "max_abs_m",
                                 "y2", "wall_time_s"]),
        f"<img src='{charts['gharangik'].name}'>",
        "<p>Data: " + html.escape(" ".join(gc["citation"][:2])) + "</p>",
    ]
    if "sph_dambreak" in data:
        rows = [{"walls": r.get("walls", "dynamic"), "dx_over_a": r["dx_over_a"],
                 "n_particles": r["n_particles"],
                 "n_steps": r["n_steps"], "mean_front_error": r["front_error"][
                     "mean_relative_error"],
                 "max_front_error": r["front_error"]["max_abs_relative_error"],
                 "unaccounted_energy": r["energy_budget"]["unaccounted"]
                 / r["energy_budget"]["potential_released"],
                 "particle_steps_per_s": r["particle_steps_per_s"],
                 "wall_time_s": r["wall_time_s"]} for r in data["sph_dambreak"]]
        hs = data["sph_hydrostatic"]
        parts += [
            "<h2>SPH engine: dam break against Martin &amp; Moyce (1952)</h2>",
            table_html(rows, list(rows[0])),
            f"<img src='{charts['dambreak'].name}'>",
            "<h2>SPH engine: still water (1 m x 0.5 m, dx = 0.05 m, 2 s)</h2>",
            f"<p>max speed {100 * hs['v_max_over_c']:.1f} % of sqrt(gH); bottom pressure "
            f"{100 * hs['p_bottom_error']:+.1f} % of rho0 g H; {hs['wall_time_s']:.1f} s.</p>",
            *sph_suite.repulsive_tank_html(hs),
        ]
    parts += _stability_html(data, charts)
    parts += _runs_html(data)
    parts += _footer_html(data["environment"])
    parts.append("</body></html>")
    atomic_write_text(path, "\n".join(parts))
    return path


SPH_STABILITY_KEYS = ["study", "setting", "status", "noise_ratio", "energy_growth",
                      "caught_late_s", "penetration_dx", "front_mean_error", "front_shift",
                      "v_max", "n_particles", "wall_time_s"]
SWE1D_STABILITY_KEYS = ["study", "setting", "status", "undershoot", "overshoot", "y2_error",
                        "courant_realised", "n_steps", "wall_time_s"]


def _stability_table(rows: list[dict[str, Any]], keys: list[str]) -> str:
    """A stability map as a table: the numbers, then what went wrong (left-aligned)."""
    def fmt(v: Any) -> str:
        if v is None:
            return ""
        return f"{v:.4g}" if isinstance(v, float) else html.escape(str(v))

    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = []
    for r in rows:
        setting = f"{r['x_name']} = {r['x']}" + (f", {r['y_name']} = {r['y']}"
                                                 if r["y_name"] else "")
        cells = (r | {"setting": setting}).get
        body.append("<tr>" + "".join(f"<td style='white-space:nowrap'>{fmt(cells(k))}</td>"
                                     for k in keys) + "</tr>")
        msg = r.get("undetected") or (r["reason"] if r["status"] != "stable" else "")
        if msg:  # on a row of its own, under the numbers of its run
            body.append(f"<tr><td colspan='{len(keys)}' style='text-align:left;color:#444'>"
                        f"{html.escape(r['status'])}: {html.escape(msg)}</td></tr>")
    return (f"<div style='overflow-x:auto'><table><tr>{head}</tr>{''.join(body)}</table>"
            "</div>")


def _stability_html(data: dict[str, Any], charts: dict[str, Path]) -> list[str]:
    sph, sw = data["sph_stability"], data["swe1d_stability"]
    shift = sph[0]["front_shift_dx"] if sph else None
    shift_txt = f"{100 * shift:+.1f} %" if shift is not None else "n/a"
    return [
        "<h2>Where each method fails: SPH stability map</h2>",
        "<p>Dam break (a = 1 m, tank 5a, t = 1 s, past the impact on the far wall) around the "
        "default scheme (CFL 0.2, alpha 0.01, c0 = 10 x the Ritter speed 2 sqrt(2ga), "
        "delta-SPH 0.1, no MLS). <b>blew up</b>: stopped by the health check (its message "
        "below); <b>noisy</b>: finished with a median particle-scale pressure noise more "
        f"than {stability.SPH_NOISE_FACTOR:g}x the default's at the same dx; <b>not caught</b>: "
        "the health check let it finish although it is broken (fluid inside a wall, growing "
        "mechanical energy: column undetected). The front's own change from a/10 to a/20 "
        f"(default scheme) is {shift_txt}: front_shift beyond that is a different answer.</p>",
        f"<img src='{charts['sph_stability'].name}'>",
        _stability_table(sph, SPH_STABILITY_KEYS),
        "<h2>Where each method fails: 1D stability map</h2>",
        "<p>Frictionless steady jump (y1 = 0.1 m, Belanger's tailwater) over the Courant "
        "number and F1, TVD on and off (plain MacCormack), with the adaptive dt (which "
        "refuses Courant &gt; 1) and a fixed dt set from the initial state. <b>noisy</b>: "
        "over- or undershoot beyond "
        f"{100 * stability.SWE1D_OSCILLATION_LIMIT:g} %, or no steady state; <b>not "
        "caught</b>: finished although run past Courant 1.</p>",
        f"<img src='{charts['swe1d_stability'].name}'>",
        _stability_table(sw, SWE1D_STABILITY_KEYS),
    ]


def _pct(v: float | None, digits: int = 2) -> str:
    return "n/a" if v is None else f"{100 * v:+.{digits}f} %"


def _counts(rows: list[dict[str, Any]]) -> str:
    n = {s: sum(r["status"] == s for r in rows) for s in stability.STATUSES}
    return f"{len(rows)} runs: " + ", ".join(f"{v} {k}" for k, v in n.items() if v)


def _write_markdown(data: dict[str, Any], path: Path) -> Path:
    """report.md: one headline line (or a few) per suite, errors against each reference."""
    dc = data["default_case"]
    sw, bel = dc["swe1d"], dc["belanger"]
    runs = data["suite_runs"]
    n_cached = sum(r["cached"] for r in runs.values())
    lines = ["# hjump report: headline numbers", "",
             f"Suite {data['suite']}; total wall time {data['total_wall_time_s']:.1f} s "
             f"({n_cached} of {len(runs)} suites cached); the figures and every number "
             "behind them are in report.html and report.json.", "",
             "| suite | headline |", "|---|---|"]

    def add(name: str, text: str) -> None:
        lines.append(f"| {name} | {text} |")

    sd = data["sph_default"]
    if "error" in sd:
        add("SPH default case", f"failed: {sd['error']}")
    else:
        s = sd["summary"]
        add(f"SPH default case ({sd['particles_per_y1']:g} particles per y1, {sd['t_end']:g} s)",
            f"y2 = {plus_minus(s['y2'], s['y2_std'])} m vs Belanger "
            f"{_num(s['y2_belanger'], '{:.4f}')} "
            f"m of the measured inflow ({_pct(s['y2_rel_error'], 1)}); E_L/E1 "
            f"{plus_minus(s['EL_over_E1'], s['EL_over_E1_std'])} vs "
            f"{_num(s['EL_over_E1_belanger'], '{:.4f}')}; toe "
            f"{plus_minus(s['x_toe'], s['x_toe_std'], '{:.3f}')} m vs {s['target_toe']:g} m; "
            f"y2 from the momentum flux "
            f"{plus_minus(s.get('y2_momentum'), s.get('y2_momentum_std'))} m "
            f"vs {_num(s['y2_belanger_nominal'], '{:.4f}')} m of the injected stream "
            f"({_pct(s.get('y2_momentum_rel_error'), 1)}; beta "
            f"{_num(s.get('beta2'), '{:.2f}')}); steady {s['steady']}; mass balance "
            f"{_num(s['mass_balance_error'], '{:.1e}')}; {s['wall_time_s']:.0f} s")
    cmp = data["compare_default"]
    y2d = {m: d["y2"]["rel"] for m, d in cmp["differences"].items() if "y2" in d}
    add("default scene, each method (y2 vs Belanger, nominal inflow)",
        ", ".join(f"{m} {_pct(v, 2)}" for m, v in y2d.items()) or "no method ran")
    lz = data["lopez"]
    lrows = lopez_rows(lz)
    add(f"Lopez et al. (2010), dx = {lz['dx']:g} m, {lz['t_end']:g} s",
        "; ".join(f"t = {r['t']:g} s: y2 {r['y2']:.3f} m vs SPH1 "
                  f"{_pct(r['y2_rel_error_sph1'], 0)}, SPH2 "
                  f"{_pct(r['y2_rel_error_sph2'], 0)}, analytic "
                  f"{_pct(r['y2_rel_error_analytic'], 0)}" if r["status"] == "measured"
                  else f"t = {r['t']:g} s: {r['status']}" for r in lrows))
    for name, mod in (("froude_sph", froude_suite), ("accuracy_speed", accuracy_suite)):
        if name in data:  # suites 1 and 4
            add(*mod.headline(data[name]))
    if "corrugated" in data:
        from validation.suites.corrugated import markdown_line

        add(*markdown_line(data["corrugated"]))
    if "paper_configuration" in data:
        from validation.suites.paper import markdown_line as paper_line

        add(*paper_line(data["paper_configuration"]))

    add("default case (y1 = 0.1 m, F1 = 4)",
        f"1D y2 = {sw['y2']:.5f} m vs Belanger {bel['y2']:.5f} m "
        f"({_pct(sw['y2'] / bel['y2'] - 1, 4)}), E_L/E1 {sw['EL_over_E1']:.4f} vs "
        f"{bel['EL_over_E1']:.4f}; 1D {sw['wall_time_s']:.2f} s")
    steady = [r for r in data["froude_sweep"] if r.get("status") == "steady"]
    if steady:
        worst = max(steady, key=lambda r: abs(r["y2_error"]))
        add("steady jumps F1 = 2-8 vs Belanger",
            f"{len(steady)}/{len(data['froude_sweep'])} steady; largest abs(y2 error) "
            f"{_pct(worst['y2_error'], 4)} (F1 = {worst['F1']:g}); largest momentum defect "
            f"{max(r['momentum_mismatch'] for r in steady):.1e}")
    st = [r for r in data["stoker"] if r["status"] == "ok"]
    if st:
        add("Stoker dam break (TVD)",
            f"L1 error {100 * st[-1]['l1_relative']:.2f} % at {st[-1]['cells']} cells, "
            f"observed order {st[-1].get('order', float('nan')):.2f}")
    plain = data["stoker_plain_maccormack"]
    add("Stoker, plain MacCormack",
        f"{sum(r['status'] != 'ok' for r in plain)} of {len(plain)} grids failed")
    bs = data["bump_shock"][-1]
    add("bump with shock (SWASHES)",
        f"shock {bs['error_m']:+.3f} m ({bs['error_cells']:+.1f} cells) from exact at "
        f"{bs['cells']} cells")
    lake = data["lake_at_rest"]
    add("lake at rest", f"max abs(eta - eta0) {lake['eta_error']:.1e} m, max abs(q) "
        f"{lake['q_max']:.1e} m^2/s")
    gc = data["gharangik_test4"]
    best = min(gc["runs"], key=lambda r: r["rms_m"])
    add("Gharangik & Chaudhry (1991) Test 4",
        f"RMS depth error {100 * best['rms_m']:.1f} cm (n = {best['manning']}), toe "
        f"{best['x_toe']:.2f} m vs measured {gc['measured_toe'][0]}-{gc['measured_toe'][1]} m")
    cm = data["courant_map"]
    add("1D Courant map (steady jump)",
        ", ".join(f"{sum(r['status'] == s for r in cm)} {s}"
                  for s in dict.fromkeys(r["status"] for r in cm)))
    if "sph_dambreak" in data:
        for r in data["sph_dambreak"]:
            fe = r["front_error"]
            add(f"SPH dam break a/{round(1 / r['dx_over_a'])}, {r.get('walls', 'dynamic')} "
                "walls, vs Martin & Moyce",
                f"front mean {_pct(fe['mean_relative_error'], 1)}, max "
                f"{100 * fe['max_abs_relative_error']:.1f} %; {r['wall_time_s']:.1f} s")
        hs = data["sph_hydrostatic"]
        add("SPH still water", f"max speed {100 * hs['v_max_over_c']:.1f} % of sqrt(gH), "
            f"bottom pressure {_pct(hs['p_bottom_error'], 1)}")
        if "repulsive" in hs:
            rt = hs["repulsive"]
            add("SPH still water, repulsive walls (settled)",
                f"peak speed {100 * rt['v_peak_over_c']:.1f} % of sqrt(gH), bottom pressure "
                f"{_pct(rt['p_bottom_error'], 1)}, wall load {_pct(rt['wall_load_error'], 2)}")
    sph = data["sph_stability"]
    add("SPH stability map", _counts(sph))
    add("1D stability map", _counts(data["swe1d_stability"]))
    broken = [r for r in sph + data["swe1d_stability"] if r.get("undetected")]
    if broken:
        lines += ["", "## Broken runs the tool did not stop", ""]
        lines += [f"- {r['study']}, {r['x_name']} = {r['x']}"
                  + (f", {r['y_name']} = {r['y']}" if r["y_name"] else "")
                  + f": {r['undetected']}" for r in broken]
    env = data["environment"]
    lines += ["", "## Suites", "", "| suite | status | wall time of its run [s] |", "|---|---|---|"]
    lines += [f"| {n} | {'cached' if r['cached'] else 'ran'} | {r['wall_time_s']:.1f} |"
              for n, r in runs.items()]
    mach = env["machine"]
    lines += ["", "Software: " + ", ".join(f"{k} {v}" for k, v in env["versions"].items())
              + f". Machine: {mach['platform']}, {mach['processor']}, os.cpu_count() = "
              f"{mach['cpu_count']}, Numba threads {mach['numba_threads']}."]
    atomic_write_text(path, "\n".join(lines) + "\n")
    return path
