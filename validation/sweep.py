"""``hjump sweep SWEEP.toml``: a parameter sweep of scene files, run as independent cases on Dask.

A sweep file names one or more base scene files, the methods, fixed settings (``[set]``) and
the varied keys (``[vary]``, dotted keys into the scene's TOML dict, each with a list of
values); the sweep is the Cartesian product of the bases and the varied values, each point
run with each method. Every (case, method) is one Dask task (:func:`run_task`) on a
``distributed.LocalCluster`` (worker processes with one thread each and ``NUMBA_NUM_THREADS=1``)
or on an existing cluster (``scheduler``).

Results are stored by the client, one file per task, at ``<out>/cases/<key>-<method>.json``
(written to a temporary file and renamed, so a file is either complete or absent), where
``key`` is :meth:`reference.scene.Case.key` of the case *as the method sees it*: the numerics
of the other methods are reset to their defaults (:func:`method_case`), so sweeping the SPH
resolution runs the 1D model and Belanger once. A rerun skips every stored task; an
interrupted sweep resumes with the tasks that have no file. A failure the method reports
(:class:`~reference.errors.InputError`: it refuses the scene;
:class:`~reference.errors.SolverError`: the run failed its health check) is stored like a
result and not run again, since the same input gives the same failure (``retry_failed`` runs
them again, e.g. after a code change); any other exception (a bug, a worker that died) is
reported but not stored, so the next run retries it. ``<out>/sweep.json`` and
``<out>/sweep.csv`` collect one row per point x method, the varied keys as columns.

File format and examples: ``docs/sweeps.md``, ``data/sweeps/*.toml``.
"""

from __future__ import annotations

import copy
import csv
import datetime
import itertools
import json
import math
import os
import signal
import socket
import sys
import threading
import time
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, TextIO

from reference.atomic import atomic_open, atomic_write_text
from reference.errors import InputError, SolverError
from reference.scene import Case, SphNumerics, Swe1dNumerics, case_from_dict, load_case
from validation.run_scene import METHODS, run_case

__all__ = ["RESULT_COLUMNS", "Sweep", "SweepPoint", "SweepRun", "apply_key", "load_sweep",
           "method_case", "run_sweep", "run_task", "stored_results", "sweep_from_dict"]

TOP_KEYS = ("name", "base", "methods", "set", "vary")
# Keys of one table of which a scene file gives exactly one (docs/scenes.md): setting one of
# them drops the others, so "inflow.F1" can be varied on a base that gives v1.
ALTERNATIVES: dict[str, tuple[tuple[str, ...], ...]] = {
    "channel": (("length", "length_over_y1"),),
    "inflow": (("v1", "F1", "q"),),
    "bed": (("amplitude", "tc_over_y1"), ("wavelength", "s_over_tc")),
    "numerics.sph": (("dx", "particles_per_y1"),),
}
# The columns of sweep.csv after the varied keys, method, key and status.
RESULT_COLUMNS: tuple[str, ...] = (
    "y1", "F1", "y2", "y2_std", "y2_belanger", "x_toe", "x_toe_std", "jump_length",
    "EL_over_E1", "EL_over_E1_std", "tailwater", "tailwater_std", "steady", "n_particles",
    "cells", "wall_time_s", "error",
)


# --------------------------------------------------------------------------------------------
# the sweep file
# --------------------------------------------------------------------------------------------


def _canon(value: Any) -> str:
    return json.dumps(value, sort_keys=True, separators=(",", ":"))


def _flatten(where: str, table: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"inflow": {"F1": [..]}}`` and ``{"inflow.F1": [..]}`` both give ``inflow.F1``."""
    out: dict[str, Any] = {}
    for k, v in table.items():
        path = f"{prefix}.{k}" if prefix else k
        if any(not part.strip() for part in path.split(".")):
            raise InputError(f"[{where}] key {path!r} has an empty part; write "
                             "dotted keys like \"inflow.F1\"")
        if isinstance(v, dict):
            out.update(_flatten(where, v, path))
        else:
            out[path] = v
    return out


def apply_key(d: dict[str, Any], dotted: str, value: Any) -> None:
    """Set a dotted key of a TOML-shaped case dict in place.

    Parameters
    ----------
    d : dict
        The case dict (a parsed scene file), modified in place.
    dotted : str
        e.g. ``"inflow.F1"`` or ``"numerics.sph.particles_per_y1"``; missing tables are
        created. A dict ``value`` replaces the whole table at that path.
    value : Any
        The TOML value.

    Notes
    -----
    Setting one key of a group the scene file takes exactly one of (:data:`ALTERNATIVES`, e.g.
    ``inflow.F1`` with ``v1`` and ``q``) removes the others; ``bed.shape = "smooth"`` makes the
    bed table ``{shape = "smooth"}`` (a smooth bed takes no other keys).

    Raises
    ------
    InputError
        If a part of the path on the way is not a table.
    """
    parts = dotted.split(".")
    node = d
    for i, part in enumerate(parts[:-1]):
        nxt = node.setdefault(part, {})
        if not isinstance(nxt, dict):
            raise InputError(f"key {dotted!r}: {'.'.join(parts[:i + 1])} is a value, "
                             "not a table")
        node = nxt
    leaf = parts[-1]
    table = ".".join(parts[:-1])
    for group in ALTERNATIVES.get(table, ()):
        if leaf in group:
            for other in group:
                node.pop(other, None)
    if table == "bed" and leaf == "shape" and value == "smooth":
        node.clear()
    node[leaf] = copy.deepcopy(value)


@dataclass(frozen=True)
class SweepPoint:
    """One case x method of a sweep.

    Attributes
    ----------
    values : dict
        The varied keys and their values at this point (``"base"`` first when the sweep has
        several base files).
    method : str
        One of :data:`validation.run_scene.METHODS`.
    case : Case
        The case as the method sees it (:func:`method_case`).
    key : str
        ``case.key()``: 64 hex characters.
    """

    values: dict[str, Any]
    method: str
    case: Case
    key: str

    @property
    def filename(self) -> str:
        """Name of the result file, ``<key>-<method>.json``."""
        return f"{self.key}-{self.method}.json"

    def label(self) -> str:
        """Short text for progress lines: the method and the varied values."""
        vals = " ".join(f"{k}={_short(v)}" for k, v in self.values.items())
        return f"{self.method} {vals}".strip()


def _short(v: Any) -> str:
    return _canon(v) if isinstance(v, dict) else str(v)


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file.

    Attributes
    ----------
    name : str
        Sweep name (default: the file stem).
    source : str
        Where it came from (the file name), for messages.
    methods : tuple of str
        Methods run at every point, in order.
    axes : tuple of str
        Column names of the varied quantities: ``"base"`` when several base files, then the
        ``[vary]`` keys in file order.
    points : tuple of SweepPoint
        Every point x method, in sweep order (methods innermost).
    """

    name: str
    source: str
    methods: tuple[str, ...]
    axes: tuple[str, ...]
    points: tuple[SweepPoint, ...] = field(repr=False)

    @property
    def n_points(self) -> int:
        """Number of cases (points of the parameter space), before the methods."""
        return len(self.points) // max(len(self.methods), 1)

    def tasks(self) -> dict[tuple[str, str], SweepPoint]:
        """The distinct (key, method) tasks, first point of each."""
        out: dict[tuple[str, str], SweepPoint] = {}
        for p in self.points:
            out.setdefault((p.key, p.method), p)
        return out


def method_case(case: Case, method: str) -> Case:
    """The case as ``method`` sees it: the other methods' numerics reset to their defaults.

    Two cases that differ only in numerics a method does not read then have one key for it.
    Where the defaults do not validate with the scene (a reservoir needs an SPH ``dx``; a
    coarse default spacing against a shallow corrugation), the case is kept as it is.

    Parameters
    ----------
    case : Case
    method : str
        One of :data:`validation.run_scene.METHODS`.

    Returns
    -------
    Case
    """
    try:
        return replace(case, sph=case.sph if method == "sph" else SphNumerics(),
                       swe1d=case.swe1d if method == "swe1d" else Swe1dNumerics())
    except InputError:
        return case


def load_sweep(path: str | Path) -> Sweep:
    """Read and expand a sweep file (TOML); every case is built and validated here.

    Parameters
    ----------
    path : str or Path
        The sweep file; ``base`` paths are relative to its folder.

    Returns
    -------
    Sweep

    Raises
    ------
    InputError
        If the file cannot be read or parsed, has an unknown key, a bad value, or any point
        of the sweep is not a valid case (the message starts with the file and names the
        point and the key).
    """
    source = str(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except OSError as exc:
        raise InputError(f"{source}: cannot read the sweep file ({exc.strerror})"
                         ) from exc
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{source}: not valid TOML: {exc}") from exc
    except UnicodeDecodeError as exc:  # TOML is UTF-8 text
        raise InputError(f"{source}: not valid TOML: not UTF-8 text (byte "
                         f"{exc.start})") from exc
    return sweep_from_dict(data, source=source, root=Path(path).parent,
                           default_name=Path(path).stem)


def sweep_from_dict(d: dict[str, Any], source: str = "<dict>", root: str | Path = ".",
                    default_name: str = "sweep") -> Sweep:
    """Build a :class:`Sweep` from a parsed sweep file.

    Parameters
    ----------
    d : dict
        Keys ``name`` (str, optional), ``base`` (scene file or non-empty list of them),
        ``methods`` (non-empty list from METHODS), ``set`` (table of dotted keys -> value,
        optional), ``vary`` (table of dotted keys -> non-empty list of distinct values,
        optional). See ``docs/sweeps.md``.
    source : str
        Prefix of error messages.
    root : str or Path
        Folder the ``base`` paths are relative to.
    default_name : str
        Name when ``d`` has none.

    Returns
    -------
    Sweep

    Raises
    ------
    InputError
        ``"<source>: ..."`` naming the key.
    """
    try:
        return _build(d, source, Path(root), default_name)
    except InputError as exc:
        msg = str(exc)
        raise InputError(msg if msg.startswith(source) else f"{source}: {msg}"
                         ) from exc


def _build(d: dict[str, Any], source: str, root: Path, default_name: str) -> Sweep:
    unknown = [k for k in d if k not in TOP_KEYS]
    if unknown:
        raise InputError(
            f"unknown key{'s' if len(unknown) > 1 else ''} {', '.join(repr(k) for k in unknown)}"
            f" at the top level; allowed keys: {', '.join(TOP_KEYS)}")
    name = d.get("name", default_name)
    if not isinstance(name, str) or not name.strip() or "/" in name:
        raise InputError(f"name = {name!r} must be a non-empty string without '/'")
    bases = _bases(d.get("base"))
    methods = d.get("methods")
    if not isinstance(methods, list) or not methods:
        raise InputError(f"methods = {methods!r} must be a non-empty list, e.g. "
                         f"[\"belanger\", \"swe1d\"] (of {', '.join(METHODS)})")
    for m in methods:
        if m not in METHODS:
            raise InputError(f"methods: {m!r} is not one of {', '.join(METHODS)}")
    if len(set(methods)) != len(methods):
        raise InputError(f"methods = {methods!r} names a method twice")
    fixed = _table(d, "set")
    vary = _table(d, "vary")
    for k, values in vary.items():
        if not isinstance(values, list) or not values:
            raise InputError(f"[vary] {k} = {values!r} must be a non-empty list of "
                             "values")
        canon = [_canon(v) for v in values]
        if len(set(canon)) != len(canon):
            raise InputError(f"[vary] {k} = {values!r} repeats a value")
        if any(isinstance(v, list) for v in values):
            raise InputError(f"[vary] {k}: a value may be a number, string, boolean "
                             "or table, not a list")
    for k in fixed:
        if isinstance(fixed[k], list):
            raise InputError(f"[set] {k} = {fixed[k]!r}: a list is not a scene value "
                             "(lists of values to sweep go in [vary])")
    keys = list(fixed) + list(vary)
    for a, b in itertools.permutations(keys, 2):
        if a == b or b.startswith(a + "."):
            raise InputError(
                f"key {b!r} {'is given twice' if a == b else f'lies inside {a!r}'} in "
                "[set] / [vary]; give each scene key once")

    raw_bases = []
    for b in bases:
        path = root / b
        load_case(path)  # the base itself must be a valid case (its own messages)
        with open(path, "rb") as fh:
            raw_bases.append(tomllib.load(fh))
    axes = (("base",) if len(bases) > 1 else ()) + tuple(vary)
    points = []
    for bi, combo in itertools.product(range(len(bases)),
                                       itertools.product(*vary.values())):
        values = dict(zip(vary, combo, strict=True))
        case_dict = copy.deepcopy(raw_bases[bi])
        for k, v in fixed.items():
            apply_key(case_dict, k, v)
        for k, v in values.items():
            apply_key(case_dict, k, v)
        if len(bases) > 1:
            values = {"base": bases[bi], **values}
        where = ", ".join(f"{k} = {_short(v)}" for k, v in values.items() if k != "base")
        case = case_from_dict(case_dict, source=f"{source}: case {where or '(no [vary])'} "
                                                f"on base {bases[bi]}")
        for m in methods:
            mc = method_case(case, m)
            points.append(SweepPoint(values=values, method=m, case=mc, key=mc.key()))
    return Sweep(name=name, source=source, methods=tuple(methods), axes=axes,
                 points=tuple(points))


def _bases(base: Any) -> list[str]:
    items = base if isinstance(base, list) else [base]
    if not items or not all(isinstance(b, str) and b.strip() for b in items):
        raise InputError(f"base = {base!r} must be a scene file (a path relative to "
                         "the sweep file) or a non-empty list of them")
    if len(set(items)) != len(items):
        raise InputError(f"base = {base!r} names a file twice")
    return items


def _table(d: dict[str, Any], name: str) -> dict[str, Any]:
    raw = d.get(name, {})
    if not isinstance(raw, dict):
        raise InputError(f"{name} must be a table ([{name}]), got {raw!r}")
    return _flatten(name, raw)


# --------------------------------------------------------------------------------------------
# running
# --------------------------------------------------------------------------------------------


def run_task(case: Case, method: str) -> dict[str, Any]:
    """One sweep task, as run on a Dask worker: the method's answer or its reported failure.

    Parameters
    ----------
    case : Case
    method : str

    Returns
    -------
    dict
        ``{"status": "ok", "result": run_case answer}`` or ``{"status": "failed", "error":
        message, "error_type": "InputError" | "SolverError"}``, with ``"worker":
        {"host", "pid", "NUMBA_NUM_THREADS"}`` (where it ran). Other exceptions propagate
        (the client does not store them).
    """
    worker = {"host": socket.gethostname(), "pid": os.getpid(),
              "NUMBA_NUM_THREADS": os.environ.get("NUMBA_NUM_THREADS")}
    try:
        return {"status": "ok", "result": run_case(case, method), "worker": worker}
    except (InputError, SolverError) as exc:
        return {"status": "failed", "error": str(exc), "error_type": type(exc).__name__,
                "worker": worker}


def _write_atomic(path: Path, obj: dict[str, Any]) -> None:
    """JSON through :func:`reference.atomic.atomic_write_text`: a reader sees the whole file or
    none."""
    atomic_write_text(path, json.dumps(obj, indent=1, allow_nan=False))


def _read_stored(path: Path) -> dict[str, Any] | None:
    try:
        obj = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None  # absent or unreadable: run it (again)
    return obj if isinstance(obj, dict) and obj.get("status") in ("ok", "failed") else None


@dataclass
class SweepRun:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    name : str
        The sweep's name.
    n_tasks : int
        Distinct (case, method) tasks of the sweep.
    n_run : int
        Tasks computed by this call (including those that failed).
    n_skipped : int
        Tasks found stored and not run.
    n_failed : int
        Tasks whose stored answer is a failure (after this call).
    n_crashed : int
        Tasks that raised an unexpected exception in this call (not stored; rerun next time).
    rows : list of dict
        One per point x method: ``values, method, key, status, result, error``.
    paths : list of Path
        ``sweep.json`` and ``sweep.csv``.
    """

    name: str
    n_tasks: int
    n_run: int = 0
    n_skipped: int = 0
    n_failed: int = 0
    n_crashed: int = 0
    rows: list[dict[str, Any]] = field(default_factory=list)
    paths: list[Path] = field(default_factory=list)

    def summary_line(self) -> str:
        """One line: tasks, run, skipped, failed, crashed."""
        line = (f"sweep {self.name}: {self.n_tasks} tasks, {self.n_run} run, {self.n_skipped} "
                f"skipped, {self.n_failed} failed")
        return line + (f", {self.n_crashed} crashed (not stored; rerun to retry)"
                       if self.n_crashed else "")

    def exit_status(self) -> int:
        """0, or 2 when a task crashed (the sweep is incomplete) or every task failed."""
        return 2 if self.n_crashed or self.n_failed == self.n_tasks else 0


def _check_cluster(scheduler: str | None, workers: int | None) -> None:
    if scheduler is not None and workers is not None:
        raise InputError("--workers sets the LocalCluster; an existing cluster "
                         "(--scheduler) has its own workers")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int)
                                or workers < 1):
        raise InputError(f"--workers = {workers!r} must be an integer >= 1")


def _client(scheduler: str | None, workers: int | None, n_pending: int) -> tuple[Any, Any]:
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            return Client(scheduler, timeout="20s"), None
        except (OSError, TimeoutError) as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler!r}: "
                             f"{exc}") from exc
    n = workers if workers is not None else (os.cpu_count() or 1)
    # Ctrl-C reaches the whole process group: the worker processes inherit an ignored SIGINT,
    # so only the client stops (keeping what finished) and closes them, without tracebacks
    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        # processes with one thread each, and one Numba thread: a task is one core
        cluster = LocalCluster(n_workers=min(n, n_pending), threads_per_worker=1,
                               processes=True, dashboard_address=None,
                               env={"NUMBA_NUM_THREADS": "1"})
    finally:
        if main:
            signal.signal(signal.SIGINT, old)
    return Client(cluster), cluster


def run_sweep(sweep: Sweep, out_dir: str | Path, scheduler: str | None = None,
              workers: int | None = None, retry_failed: bool = False,
              log: TextIO | None = None) -> SweepRun:
    """Run the tasks of a sweep that are not stored yet; write sweep.json and sweep.csv.

    Parameters
    ----------
    sweep : Sweep
    out_dir : str or Path
        Output folder: ``cases/`` (one JSON per task), ``sweep.json``, ``sweep.csv``.
    scheduler : str, optional
        Address of a running Dask scheduler (e.g. ``tcp://host:8786``); its workers need
        this package installed, not the output folder (the client writes the files).
        Default: a LocalCluster.
    workers : int, optional
        LocalCluster worker processes (1 thread each); default the CPU count, never more
        than the tasks to run. No cluster is started when nothing is left to run.
    retry_failed : bool
        Run the tasks whose stored answer is a failure again.
    log : text stream, optional
        Progress lines (default stderr).

    Returns
    -------
    SweepRun

    Raises
    ------
    InputError
        For a bad ``workers``, ``workers`` with ``scheduler``, or an unreachable scheduler.
    """
    _check_cluster(scheduler, workers)
    log = sys.stderr if log is None else log
    out = Path(out_dir)
    cases_dir = out / "cases"
    cases_dir.mkdir(parents=True, exist_ok=True)
    tasks = sweep.tasks()
    stored: dict[tuple[str, str], dict[str, Any]] = {}
    pending: list[tuple[tuple[str, str], SweepPoint]] = []
    for tk, p in tasks.items():
        obj = _read_stored(cases_dir / p.filename)
        if obj is not None and not (retry_failed and obj["status"] == "failed"):
            stored[tk] = obj
        else:
            pending.append((tk, p))
    run = SweepRun(name=sweep.name, n_tasks=len(tasks), n_skipped=len(stored))
    crashed: dict[tuple[str, str], str] = {}
    _say(log, f"sweep {sweep.name}: {sweep.n_points} cases x {len(sweep.methods)} methods = "
              f"{len(tasks)} tasks; {len(stored)} stored (skipped), {len(pending)} to run")
    if pending:
        _compute(sweep, pending, stored, crashed, run, cases_dir, scheduler, workers, log)
    run.n_crashed = len(crashed)
    run.n_failed = sum(1 for o in stored.values() if o["status"] == "failed")
    run.rows = _rows(sweep, stored, crashed)
    run.paths = _write_tables(sweep, run, out)
    _say(log, run.summary_line())
    return run


def _compute(sweep: Sweep, pending: list[tuple[tuple[str, str], SweepPoint]],
             stored: dict[tuple[str, str], dict[str, Any]], crashed: dict[tuple[str, str], str],
             run: SweepRun, cases_dir: Path, scheduler: str | None, workers: int | None,
             log: TextIO) -> None:
    from distributed import as_completed

    client, cluster = _client(scheduler, workers, len(pending))
    futures: dict[Any, tuple[tuple[str, str], SweepPoint]] = {}
    try:
        where = (f"scheduler {scheduler}" if cluster is None else
                 f"LocalCluster of {len(cluster.workers)} workers")
        _say(log, f"sweep {sweep.name}: running {len(pending)} tasks on {where}")
        futures = {client.submit(run_task, p.case, p.method, pure=False): (tk, p)
                   for tk, p in pending}
        failed = sum(1 for o in stored.values() if o["status"] == "failed")
        t0 = time.perf_counter()
        for fut in as_completed(futures):
            tk, p = futures[fut]
            run.n_run += 1
            try:
                obj = fut.result()
            except Exception as exc:  # noqa: BLE001 - any crash: report, do not store
                crashed[tk] = f"{type(exc).__name__}: {exc}"
                status = f"CRASHED ({crashed[tk]})"
            else:
                obj.update(key=p.key, method=p.method, case=p.case.to_dict(),
                           finished=datetime.datetime.now(datetime.UTC).isoformat())
                _write_atomic(cases_dir / p.filename, obj)
                stored[tk] = obj
                failed += obj["status"] == "failed"
                status = ("ok" if obj["status"] == "ok" else
                          f"failed: {obj['error']}")
            _say(log, f"[{run.n_run}/{len(pending)}] {p.label()}: {status} "
                      f"({time.perf_counter() - t0:.1f} s; {failed} failed, "
                      f"{len(crashed)} crashed)")
    except BaseException:  # interrupted: what finished is stored; drop the rest
        for fut in futures:
            fut.cancel()
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _say(log: TextIO, text: str) -> None:
    log.write(text + "\n")
    log.flush()


def _rows(sweep: Sweep, stored: dict[tuple[str, str], dict[str, Any]],
          crashed: dict[tuple[str, str], str]) -> list[dict[str, Any]]:
    rows = []
    for p in sweep.points:
        tk = (p.key, p.method)
        obj = stored.get(tk)
        if obj is not None:
            status, result, error = obj["status"], obj.get("result"), obj.get("error")
        elif tk in crashed:
            status, result, error = "crashed", None, crashed[tk]
        else:
            status, result, error = "missing", None, None
        rows.append({"values": p.values, "method": p.method, "key": p.key, "status": status,
                     "result": result, "error": error})
    return rows


def _cell(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, dict):
        return _canon(v)
    if isinstance(v, float):
        return "" if not math.isfinite(v) else f"{v:.8g}"
    return str(v)


def _write_tables(sweep: Sweep, run: SweepRun, out: Path) -> list[Path]:
    jpath, cpath = out / "sweep.json", out / "sweep.csv"
    _write_atomic(jpath, {
        "name": sweep.name, "sweep_file": sweep.source, "axes": list(sweep.axes),
        "methods": list(sweep.methods), "n_cases": sweep.n_points, "n_tasks": run.n_tasks,
        "n_run": run.n_run, "n_skipped": run.n_skipped, "n_failed": run.n_failed,
        "n_crashed": run.n_crashed, "rows": run.rows})
    with atomic_open(cpath, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([*sweep.axes, "method", "key", "status", *RESULT_COLUMNS])
        for r in run.rows:
            res = r["result"] or {}
            w.writerow([*(_cell(r["values"][a]) for a in sweep.axes), r["method"], r["key"],
                        r["status"], *(_cell(r["error"] if c == "error" else res.get(c))
                                       for c in RESULT_COLUMNS)])
    return [jpath, cpath]


def stored_results(out_dir: str | Path) -> Iterable[Path]:
    """The result files under ``out_dir/cases`` (for inspection and tests)."""
    return sorted(Path(out_dir, "cases").glob("*.json"))
