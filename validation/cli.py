"""The ``hjump`` command line.

``hjump jump``   one jump: Belanger's analytic answer, the 1D model's or an SPH flume's.
``hjump run``    one scene file (TOML) with one method, its files under --out.
``hjump compare`` one scene file with several methods, side by side (validation.compare).
``hjump sweep``  a parameter sweep of scene files on Dask (validation.sweep).
``hjump report`` the main job: the SPH default case (smooth bed, F1 = 4) beside the 1D model
                 and Belanger, the Lopez et al. (2010) case and the verification suites,
                 written as JSON, CSV, PNG and an HTML page (``--suite quick|full``).

Errors in the input or a failed run end with a one-line message on stderr and exit status 2;
never a traceback, never NaN in the output.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from typing import Any, NoReturn

from reference.errors import InputError, OutputError, SolverError
from reference.hydraulics import GRAVITY, belanger, velocity_from_froude
from sph.io.checkpoint import RunInterrupted
from validation.output_folder import check_output_folder, output_error

EXIT_ERROR = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, not usage + message
        message = " ".join(message.splitlines())  # an argument may hold a line break
        self.exit(EXIT_ERROR, f"hjump: error: {message} (see '{self.prog} -h')\n")


class Progress:
    """A one-line progress display on stderr (only when stderr is a terminal)."""

    def __init__(self, label: str, enabled: bool | None = None) -> None:
        self.label = label
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.t0 = time.perf_counter()

    def __call__(self, t: float, t_end: float, steps: int, residual: float) -> None:
        if not self.enabled:
            return
        wall = time.perf_counter() - self.t0
        rate = steps / wall if wall > 0 else 0.0
        res = f"{residual:.1e}" if math.isfinite(residual) else "-"
        sys.stderr.write(f"\r{self.label}: t = {t:8.2f} s of <= {t_end:.0f} s, {steps} steps "
                         f"({rate:,.0f} steps/s), steady residual {res} 1/s   ")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def _finite_json(obj: Any) -> str:
    """JSON with NaN/inf refused: a non-finite number is a bug, not an answer."""
    return json.dumps(obj, allow_nan=False, indent=None)


# (subcommand, option) -> (lower bound, bound included, upper bound or None): the allowed
# range of each number option, checked before anything runs or any folder is made
_RANGES: dict[tuple[str, str], tuple[float, bool, float | None]] = {
    ("jump", "y1"): (0.0, False, None), ("jump", "froude"): (1.0, False, None),
    ("jump", "v1"): (0.0, False, None), ("jump", "tailwater"): (0.0, False, None),
    ("jump", "manning"): (0.0, True, None), ("jump", "length"): (0.0, False, None),
    ("jump", "dx"): (0.0, False, None), ("jump", "cells"): (10.0, True, None),
    ("jump", "courant"): (0.0, False, 1.0), ("jump", "t_max"): (0.0, False, None),
    ("jump", "t_end"): (0.0, False, None), ("run", "t_end"): (0.0, False, None),
    # the dam break's a, dx, t_end are checked by sph.scenarios.dambreak.DamBreak, --threads below
    ("dambreak", "snapshot_every"): (0.0, False, None), ("sweep", "workers"): (1.0, True, None),
}
_UNITS = {"y1": " m", "v1": " m/s", "tailwater": " m", "length": " m", "dx": " m",
          "t_max": " s", "a": " m", "t_end": " s", "snapshot_every": " s",
          "manning": " s/m^(1/3)"}


def check_ranges(args: argparse.Namespace) -> None:
    """Refuse a number option outside its range (:data:`_RANGES`), naming it and the range.

    Raises
    ------
    InputError
        ``--option = value must be ...`` for NaN, inf or a value out of range.
    """
    for dest in ("y1", "froude", "v1", "tailwater", "manning", "length", "dx", "cells",
                 "courant", "t_max", "a", "t_end", "threads", "snapshot_every", "workers"):
        value = getattr(args, dest, None)
        # argparse passes "--a=--" on as a list, not through type=float
        if value is not None and (isinstance(value, bool) or not isinstance(value, int | float)):
            raise InputError(f"--{dest.replace('_', '-')} = {value!r} is not a number")
    for (command, dest), (lo, inclusive, hi) in _RANGES.items():
        value = getattr(args, dest, None) if args.command == command else None
        if value is None:
            continue
        ok = math.isfinite(value) and (value >= lo if inclusive else value > lo) and (
            hi is None or value <= hi)
        if not ok:
            rng = f"{'>=' if inclusive else '>'} {lo:g}" + (f" and <= {hi:g}" if hi else "")
            name = "--froude (F1)" if dest == "froude" else f"--{dest.replace('_', '-')}"
            why = ": F1 <= 1 is a subcritical inflow, no jump" if dest == "froude" else ""
            raise InputError(f"{name} = {value!r} must be finite and "
                             f"{rng}{_UNITS.get(dest, '')}{why}")


def _inflow(args: argparse.Namespace) -> tuple[float, float]:
    if args.v1 is not None:
        f1 = args.v1 / math.sqrt(GRAVITY * args.y1)
        if not f1 > 1.0:
            raise InputError(
                f"--v1 = {args.v1!r} m/s with --y1 = {args.y1!r} m gives F1 = {f1:.3g}: the "
                f"inflow must be supercritical, --v1 > sqrt(g y1) = "
                f"{math.sqrt(GRAVITY * args.y1):.4g} m/s")
        return args.y1, args.v1
    if not (math.isfinite(args.y1) and args.y1 > 0):
        raise InputError(f"y1 must be a positive finite depth in m, got {args.y1}")
    if not (math.isfinite(args.froude) and args.froude > 0):
        raise InputError(f"F1 (--froude) must be a positive finite number, got "
                         f"{args.froude}")
    return args.y1, float(velocity_from_froude(args.froude, args.y1, GRAVITY))


def jump_result(args: argparse.Namespace) -> dict[str, Any]:
    """Run ``hjump jump`` and return its JSON-ready result."""
    t0 = time.perf_counter()
    y1, v1 = _inflow(args)
    if args.bed != "smooth" and args.method != "sph":
        raise InputError(f"--bed {args.bed} needs --method sph (Belanger and the 1D "
                         "model have a flat bed)")
    if args.method == "sph":
        return _jump_sph(args, y1, v1)
    for name in ("dx", "t_end", "stop"):
        if getattr(args, name) is not None:
            raise InputError(f"--{name.replace('_', '-')} needs --method sph")
    if args.method == "belanger":
        if args.tailwater is not None or args.manning:
            raise InputError(
                "--tailwater and --manning need --method swe1d (Belanger's relation is for a "
                "frictionless horizontal channel and gives the tailwater itself)"
            )
        b = belanger(y1, v1)
        return {"method": "belanger", "y1": b.y1, "v1": b.v1, "F1": b.F1, "q": b.q, "y2": b.y2,
                "y2_belanger": b.y2, "x_toe": None, "E1": b.E1, "E2": b.E2,
                "EL_over_E1": b.EL_over_E1, "efficiency": b.efficiency,
                "wall_time_s": time.perf_counter() - t0}
    from reference.swe1d.jump import JumpScene, solve_jump_swe1d
    from reference.swe1d.solver import Numerics

    scene = JumpScene(y1, v1, tailwater=args.tailwater, manning=args.manning,
                      length=args.length)
    progress = Progress("swe1d")
    try:
        sol = solve_jump_swe1d(scene, cells=args.cells, numerics=Numerics(courant=args.courant),
                               t_max=args.t_max, progress=progress)
    finally:
        progress.close()
    out = sol.to_dict(profile=args.profile)
    out["efficiency"] = 1.0 - sol.EL_over_E1
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def _jump_sph(args: argparse.Namespace, y1: float, v1: float) -> dict[str, Any]:
    """``hjump jump --method sph``: the default flume of that bed (data/scenes/<bed>_f4.toml
    with the inflow, tailwater and dx of the command line)."""
    from reference.scene import case_from_dict, load_case
    from validation.datasets import DATA_DIR
    from validation.run_scene import run_case

    for name in ("manning", "length", "t_max"):
        if getattr(args, name):
            raise InputError(f"--{name.replace('_', '-')} is for --method swe1d")
    base = load_case(DATA_DIR / "scenes" / f"{args.bed}_f4.toml").to_dict()
    base["inflow"] = {"y1": y1, "v1": v1}
    base["channel"] = {"length": max(60.0 * y1, base["channel"]["length"] * y1 / 0.1)}
    scale = y1 / 0.1  # the example scenes are at y1 = 0.1 m; keep their ratios
    bed = base.get("bed")
    if bed is not None:
        for key in ("wavelength", "amplitude", "start", "end"):
            if key in bed:
                bed[key] = bed[key] * scale
    base["gate"] = {"position": 0.0, "opening": y1}
    ctrl = base.setdefault("control", {})
    if args.tailwater is not None:
        base["control"] = {"kind": "depth", "depth": args.tailwater}
    elif "target_toe" in ctrl:
        ctrl["target_toe"] = ctrl["target_toe"] * scale
    sph = base["numerics"]["sph"]
    if args.dx is not None:
        sph.pop("particles_per_y1", None)
        sph["dx"] = args.dx
    case = _with_stop(case_from_dict(base, source=f"hjump jump --bed {args.bed}"), args)
    return run_case(case, "sph", progress=SimProgress("sph flume"))


_TABLE = [
    ("method", "method", "", "{}"), ("y1", "inflow depth y1", "m", "{:.4f}"),
    ("v1", "inflow velocity v1", "m/s", "{:.4f}"), ("F1", "Froude number F1", "", "{:.3f}"),
    ("q", "unit discharge q", "m2/s", "{:.4f}"), ("y2", "downstream depth y2", "m", "{:.4f}"),
    ("y2_belanger", "Belanger y2", "m", "{:.4f}"), ("x_toe", "jump toe x", "m", "{:.3f}"),
    ("E1", "specific energy E1", "m", "{:.4f}"), ("E2", "specific energy E2", "m", "{:.4f}"),
    ("EL_over_E1", "relative loss EL/E1", "", "{:.4f}"),
    ("tailwater", "tailwater", "m", "{:.4f}"), ("n_particles", "particles", "", "{}"),
    ("mass_balance_error", "mass balance error", "", "{:.2e}"), ("n_steps", "time steps", "", "{}"),
    ("wall_time_s", "wall time", "s", "{:.3f}"),
]


def format_table(res: dict[str, Any]) -> str:
    """A readable two-column table of a jump result."""
    rows = []
    for key, label, unit, fmt in _TABLE:
        if key not in res:
            continue
        val = "-" if res[key] is None else fmt.format(res[key])
        std = res.get(f"{key}_std")
        pm = f" +- {fmt.format(std)}" if std is not None else ""
        rows.append(f"  {label:<24} {val:>12}{pm} {unit}")
    if res.get("y2_belanger") and res["method"] != "belanger":
        err = 100.0 * (res["y2"] / res["y2_belanger"] - 1.0)
        rows.append(f"  {'y2 vs Belanger':<24} {err:>+12.5f} %")
    return "\n".join(rows)


def _cmd_jump(args: argparse.Namespace) -> int:
    res = jump_result(args)
    print(_finite_json(res) if args.json else format_table(res))
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from reference.scene import load_case
    from validation.run_scene import run_case

    case, resume = _resumed_case(args) if args.resume else (None, None)
    if case is None:
        if args.scene is None:
            raise InputError("run: give a SCENE file (or --resume DIR)")
        case = load_case(args.scene)
    if args.method is None:
        args.method = _default_method(case, args)
    if args.method == "sph":
        case = _with_stop(case, args)
    elif args.t_end is not None or args.stop is not None:
        raise InputError("--t-end and --stop are for --method sph")
    out = args.out if args.out else args.resume
    progress = SimProgress(f"{args.method} {case.scene.name}") if args.method == "sph" else (
        Progress(f"swe1d {case.scene.name}") if args.method == "swe1d" else None)
    try:
        res = run_case(case, args.method, out_dir=out, progress=progress,
                       checkpoint=_checkpoint_options(args) if out else None, resume=resume)
    finally:
        if progress is not None:
            progress.close()
    print(_finite_json(res) if args.json else format_table(res))
    return 0


def _default_method(case: Any, args: argparse.Namespace) -> str:
    """``hjump run`` without --method: SPH where an SPH-only option asks for it (--resume,
    --t-end, --stop, --checkpoint-*), else the cheapest method that represents the scene:
    the 1D model (a flat bed, an inflow and a fixed tailwater depth or Belanger's), else SPH;
    a choice made from the scene is said on stderr, with its reason."""
    if any(getattr(args, k, None) is not None for k in (
            "resume", "t_end", "stop", "checkpoint_every", "checkpoint_wall")):
        return "sph"
    try:
        case.jump_scene()
    except InputError as exc:
        method, why = "sph", f"the 1D model cannot represent the scene: {exc}"
    else:
        method, why = "swe1d", "the cheapest method that represents the scene; --method sph " \
            "runs the 2D flume"
    print(f"hjump run: --method {method} ({why})", file=sys.stderr)
    return method


def _with_stop(case: Any, args: argparse.Namespace) -> Any:
    """The case with the command line's --t-end and --stop in its [numerics.sph] (checked
    there, as a scene's own)."""
    from dataclasses import replace

    given = {k: getattr(args, k) for k in ("t_end", "stop") if getattr(args, k) is not None}
    if not given:
        return case
    if getattr(args, "resume", None):
        raise InputError("--t-end and --stop set up a new run; a resumed run keeps "
                         "its checkpoint's")
    return replace(case, sph=replace(case.sph, **given))


def _checkpoint_options(args: argparse.Namespace) -> dict[str, float | None]:
    """The checkpoint schedule given by --checkpoint-every / --checkpoint-wall: keys every_t
    and every_wall, present when given, None when 0 (off)."""
    out: dict[str, float | None] = {}
    for name, key in (("checkpoint_every", "every_t"), ("checkpoint_wall", "every_wall")):
        v = getattr(args, name)
        if v is None:
            continue
        if not (math.isfinite(v) and v >= 0):
            raise InputError(f"--{name.replace('_', '-')} = {v!r} must be >= 0 "
                             "(s; 0 = off)")
        out[key] = None if v == 0 else v
    return out


def _resumed_case(args: argparse.Namespace) -> tuple[Any, str]:
    """The case of the flume/reservoir checkpoint in --resume DIR (checked against SCENE)."""
    from reference.scene import load_case
    from sph.io.checkpoint import CHECKPOINT_FILE, load_checkpoint

    if args.method not in (None, "sph"):
        raise InputError(f"--resume continues an SPH run; --method is {args.method}")
    got = load_checkpoint(args.resume, ("flume", "reservoir"))
    case = got.extra.get("case")
    if case is None:
        raise InputError(f"--resume {args.resume}: {CHECKPOINT_FILE} holds no scene")
    if args.scene is not None:
        given = load_case(args.scene)
        if given.key() != case.key():
            raise InputError(
                f"--resume {args.resume}: the checkpoint is of another scene or numerics "
                f"(key {case.key()}) than {args.scene} (key {given.key()}); drop SCENE to "
                "resume the checkpoint's own")
    return case, args.resume


def _cmd_compare(args: argparse.Namespace) -> int:
    from reference.scene import load_case
    from validation.compare import (
        all_failed,
        compare_case,
        format_compare,
        parse_methods,
        write_compare,
    )

    methods = parse_methods(args.methods)
    case = load_case(args.scene)

    def progress(method: str) -> Progress | None:
        if method == "sph":
            return SimProgress(f"sph {case.scene.name}")
        return Progress(f"swe1d {case.scene.name}") if method == "swe1d" else None

    res = compare_case(case, methods, out_dir=args.out, progress=progress)
    if args.out:
        write_compare(res, args.out)
    print(_finite_json(res) if args.json else format_compare(res))
    if all_failed(res):  # some failing is an answer (a method refuses a bed); all is an error
        args.error_message = f"every method failed on {args.scene}"  # for the manifest
        sys.stderr.write(f"hjump: error: {args.error_message}\n")
        return EXIT_ERROR
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from validation.sweep import load_sweep, run_sweep

    sweep = load_sweep(args.sweep)
    out = args.out if args.out else f"out/sweeps/{sweep.name}"
    res = run_sweep(sweep, out, scheduler=args.scheduler, workers=args.workers,
                    retry_failed=args.retry_failed)
    print(res.summary_line())
    for p in res.paths:
        print(p)
    return res.exit_status()


def _cmd_report(args: argparse.Namespace) -> int:
    from pathlib import Path

    from validation.report import write_report

    if args.quick and args.suite not in (None, "quick"):
        raise InputError(f"--quick (deprecated: --suite quick) contradicts --suite "
                         f"{args.suite}")
    if args.quick:
        sys.stderr.write("hjump: --quick is deprecated; use --suite quick\n")
    suite_name = args.suite or "quick"
    progress = Progress("report", enabled=None)
    t0 = time.perf_counter()
    # each suite's start and end on stdout, flushed, also when it is a file or a pipe (the
    # files written follow, report.html last); the long runs' progress on a terminal's stderr
    paths = write_report(args.out, suite_name=suite_name, log=progress.enabled,
                         use_cache=not args.no_cache, status=sys.stdout)
    for p in paths:
        print(p)
    html_path = next(p for p in paths if p.name == "report.html")
    sys.stderr.write(f"hjump report ({suite_name}): {time.perf_counter() - t0:.1f} s; open "
                     f"{Path(html_path).resolve()}\n")
    return 0


class SimProgress(Progress):
    """Progress of an SPH run: simulated time, steps/s, the ETA (to the cap, for a run that
    stops when steady) and the run's ``note`` (a steady stop's phase and y2 so far).

    On a terminal one line is redrawn; when stderr is a file or a pipe a full line is
    written every :attr:`LINE_EVERY` seconds of wall time (a log of a long run shows it
    going, and a short run writes nothing)."""

    LINE_EVERY = 30.0  # s of wall time between lines when stderr is not a terminal
    first: tuple[float, int] | None = None  # (t [s], step) of the first call
    note: str = ""  # set by the runner before each call (sph.scenarios.flume.run_flume)

    def __init__(self, label: str, enabled: bool | None = None) -> None:
        super().__init__(label, enabled)
        self.lines = not self.enabled and enabled is None  # not a terminal: log lines
        self.last_line = 0.0

    def __call__(self, t: float, t_end: float, steps: int, wall: float) -> None:  # type: ignore[override]
        if not (self.enabled or self.lines):
            return
        if self.first is None:  # a resumed run starts at its checkpoint's t and step
            self.first = (t, steps)
        if self.lines and wall - self.last_line < self.LINE_EVERY:
            return
        t0, n0 = self.first
        rate = (steps - n0) / wall if wall > 0 else 0.0
        eta = wall * (t_end - t) / (t - t0) if t > t0 else math.inf
        eta_s = f"{eta:5.0f} s" if math.isfinite(eta) else "    -"
        if self.note:
            eta_s = f"<= {eta_s}; {self.note}"
        line = (f"{self.label}: t = {t:.3f}/{t_end:.3f} s, {steps} steps "
                f"({rate:,.0f} steps/s), ETA {eta_s}")
        if self.lines:
            self.last_line = wall
            sys.stderr.write(f"{line}\n")
        else:
            sys.stderr.write(f"\r{line}   ")
        sys.stderr.flush()


def _cmd_dambreak(args: argparse.Namespace) -> int:
    from sph.engine.simulation import Callback, SimulationError
    from sph.io.output import SnapshotWriter
    from sph.scenarios.dambreak import DamBreak, run_dambreak
    from validation.run_scene import solver_error
    from validation.suites.sph_engine import front_error

    if args.threads is not None and args.threads < 1:
        raise InputError(f"--threads must be >= 1, got {args.threads}")
    # repulsive walls: the column is settled behind a gate first (sph.scenarios.dambreak,
    # sph.engine.settle)
    from sph.io.checkpoint import Checkpointer

    schedule = _checkpoint_options(args)
    out_dir = args.out if args.out else args.resume
    scene = None
    callbacks = []
    if args.resume is None:
        scene = DamBreak(a=args.a, dx=args.dx if args.dx is not None else args.a / 20,
                         t_end=args.t_end, viscosity=args.viscosity, boundary=args.boundary,
                         mls_every=args.mls_every)
        scene.check_resources()  # refused before --out is created (no partial output)
        if args.out:
            callbacks.append(Callback(args.snapshot_every,
                                      SnapshotWriter(args.out, "dambreak")))
    ck = None
    if out_dir:  # default schedule: every tenth of the run and every 2 min of wall time
        ck = Checkpointer.from_schedule(out_dir, "dambreak", schedule)
    progress = SimProgress("sph dambreak")
    try:
        res = run_dambreak(scene, threads=args.threads, progress=progress, callbacks=callbacks,
                           checkpoint=ck, resume=args.resume,
                           t_end=args.t_end if args.resume else None)
    except SimulationError as exc:
        raise solver_error(exc, out_dir) from exc
    finally:
        progress.close()
    scene = res.scene
    out = res.to_dict()
    out["martin_moyce"] = {k: v for k, v in front_error(res.front, scene.a).items()
                           if k in ("mean_relative_error", "max_abs_relative_error", "n_points")}
    if out_dir:
        from pathlib import Path

        from reference.atomic import atomic_write_text

        atomic_write_text(Path(out_dir, "dambreak.json"), _finite_json(out))
    if args.json:
        print(_finite_json(out))
    else:
        mm = out["martin_moyce"]
        print(f"  particles {res.n_particles} ({res.n_fluid} fluid), {res.n_steps} steps to "
              f"t = {res.t_end:.3f} s in {res.wall_time_s:.1f} s "
              f"({res.particle_steps_per_s:,.0f} particle-steps/s, {res.threads} threads)")
        if mm["n_points"]:
            print(f"  surge front vs Martin & Moyce (1952): mean "
                  f"{100 * mm['mean_relative_error']:+.1f} %, max |"
                  f"{100 * mm['max_abs_relative_error']:.1f}| % over {mm['n_points']} points")
        else:
            print("  surge front: the run ends before Martin & Moyce's first point (T = 0.41)")
    return 0


def _checkpoint_arguments(p: argparse.ArgumentParser, every_default: str) -> None:
    p.add_argument("--resume", metavar="DIR",
                   help="continue the killed or stopped run whose checkpoint is in DIR")
    p.add_argument("--checkpoint-every", type=float, metavar="T",
                   help=f"checkpoint every T s of simulated time (default {every_default}; "
                        "0 = off; with --out or --resume)")
    p.add_argument("--checkpoint-wall", type=float, metavar="S",
                   help="checkpoint every S s of wall time (default 120; 0 = off)")


def _stop_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--t-end", type=float, metavar="T",
                   help="SPH: simulated time [s], the most with --stop steady (default: the "
                        "scene's, else 100 sqrt(y1/g), 10 s at y1 = 0.1 m)")
    p.add_argument("--stop", choices=["steady", "fixed"],
                   help="SPH: end once the jump is steady and y2's mean has converged to 1 %% "
                        "(steady, the default) or at --t-end (fixed)")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``hjump`` (subcommands jump, report)."""
    p = _Parser(prog="hjump", description="Hydraulic jumps: analytic, 1D shallow-water and SPH.")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    j = sub.add_parser("jump", help="one jump in a horizontal rectangular channel")
    j.add_argument("--y1", type=float, required=True, help="inflow depth [m]")
    g = j.add_mutually_exclusive_group(required=True)
    g.add_argument("--froude", type=float, help="inflow Froude number F1")
    g.add_argument("--v1", type=float, help="inflow velocity [m/s]")
    j.add_argument("--tailwater", type=float, help="downstream depth [m] (swe1d; default Belanger)")
    j.add_argument("--manning", type=float, default=0.0, help="Manning n [s/m^(1/3)] (swe1d)")
    j.add_argument("--length", type=float, help="channel length [m] (swe1d; default 20 y2)")
    j.add_argument("--method", choices=["belanger", "swe1d", "sph"], default="belanger")
    j.add_argument("--bed", choices=["smooth", "triangular", "trapezoidal", "sinusoidal"],
                   default="smooth", help="bed of the SPH flume (data/scenes/<bed>_f4.toml)")
    j.add_argument("--dx", type=float, help="SPH particle spacing [m] (default y1/10)")
    j.add_argument("--cells", type=int, default=400, help="cells of the 1D model")
    j.add_argument("--courant", type=float, default=0.5, help="Courant number of the 1D model")
    j.add_argument("--t-max", type=float, help="largest simulated time [s] (swe1d)")
    _stop_arguments(j)
    j.add_argument("--profile", action="store_true", help="add the depth profile (swe1d, --json)")
    j.add_argument("--json", action="store_true", help="print one JSON object")
    j.set_defaults(func=_cmd_jump)
    d = sub.add_parser("dambreak", help="SPH dam break against Martin & Moyce (1952)")
    d.add_argument("--a", type=float, default=1.0, help="column width [m] (height 2a)")
    d.add_argument("--dx", type=float, help="particle spacing [m] (default a/20; <= a/10)")
    d.add_argument("--t-end", type=float, help="simulated time [s] (default T = 3.4)")
    d.add_argument("--threads", type=int, help="Numba threads (default: all cores)")
    d.add_argument("--viscosity", choices=["artificial", "sps"], default="artificial")
    d.add_argument("--boundary", choices=["repulsive", "dynamic"], default="dynamic",
                   help="wall model: dynamic boundary particles or repulsive walls (Monaghan "
                        "& Kos 1999; the column is settled behind a gate first)")
    d.add_argument("--mls-every", type=int, default=0,
                   help="MLS density filter every this many steps (the source paper's; 0: off)")
    d.add_argument("--out", help="folder for VTU snapshots (ParaView: open dambreak.pvd)")
    d.add_argument("--snapshot-every", type=float, default=0.05, help="snapshot interval [s]")
    d.add_argument("--json", action="store_true", help="print one JSON object")
    _checkpoint_arguments(d, "the run's time, i.e. --t-end / 10")
    d.set_defaults(func=_cmd_dambreak)
    rn = sub.add_parser("run", help="one scene file (TOML) with one method")
    rn.add_argument("scene", nargs="?",
                    help="scene file, e.g. data/scenes/smooth_f4.toml (optional with --resume)")
    rn.add_argument("--method", choices=["belanger", "swe1d", "sph"], default=None,
                    help="default: sph with --resume, --t-end, --stop or --checkpoint-*; "
                    "else swe1d where the 1D model represents the scene (flat bed, fixed or "
                    "Belanger tailwater), else sph; stderr says which")
    rn.add_argument("--out", help="folder for summary JSON, CSV series, VTU snapshots, fields")
    rn.add_argument("--json", action="store_true", help="print one JSON object")
    _stop_arguments(rn)
    _checkpoint_arguments(rn, "the scene's t_end / 10")
    rn.set_defaults(func=_cmd_run)
    c = sub.add_parser("compare", help="one scene file with several methods, side by side")
    c.add_argument("scene", help="scene file, e.g. data/scenes/smooth_f4.toml")
    c.add_argument("--methods", help="comma-separated, in order (default belanger,swe1d,sph)")
    c.add_argument("--out", help="folder: <method>/ of each method, compare.json, compare.csv")
    c.add_argument("--json", action="store_true", help="print one JSON object")
    c.set_defaults(func=_cmd_compare)
    sw = sub.add_parser("sweep", help="a parameter sweep (SWEEP.toml) on Dask; see docs/sweeps.md")
    sw.add_argument("sweep", help="sweep file, e.g. data/sweeps/froude_smooth.toml")
    sw.add_argument("--scheduler", help="address of a running Dask scheduler (default: a "
                                        "LocalCluster)")
    sw.add_argument("--workers", type=int, help="LocalCluster worker processes, 1 thread each "
                                                "(default: the CPU count)")
    sw.add_argument("--out", help="output folder (default out/sweeps/<sweep name>)")
    sw.add_argument("--retry-failed", action="store_true",
                    help="run again the cases whose failure is stored")
    sw.set_defaults(func=_cmd_sweep)
    r = sub.add_parser("report", help="the main job: the SPH default case, the comparison "
                                      "and validation suites, as an HTML report")
    r.add_argument("--out", default="out", help="output folder (default ./out); results are "
                                                "cached in OUT/cache")
    r.add_argument("--suite", choices=["quick", "full"],
                   help="quick (default: minutes on 2 cores) or full (hours: 10 particles per "
                        "y1, the Lopez case at the paper's dx, the SPH dam break)")
    r.add_argument("--quick", action="store_true", help="deprecated: same as --suite quick")
    r.add_argument("--no-cache", action="store_true",
                   help="run every suite again instead of reusing OUT/cache")
    r.set_defaults(func=_cmd_report)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hjump`` console script; returns the exit status.

    run, compare, dambreak and report with an output folder also write its manifest.json
    (:mod:`validation.manifest`), with the exit status, when the command fails too.
    """
    args = build_parser().parse_args(argv)
    from validation.manifest import start_manifest

    manifest = start_manifest(args, sys.argv if argv is None else ["hjump", *argv])
    status = 1  # an exception escaped: Python's own exit status
    try:
        status = _dispatch(args)
        return status
    finally:
        if manifest is not None:
            manifest.finish(status, getattr(args, "error_message", None))


def _out_folder(args: argparse.Namespace) -> str | None:
    """The folder the command writes into: --out, or the --resume folder without it."""
    if getattr(args, "command", None) not in ("run", "compare", "dambreak", "sweep", "report"):
        return None
    return getattr(args, "out", None) or getattr(args, "resume", None)


def _dispatch(args: argparse.Namespace) -> int:
    """Run the subcommand; errors become one line on stderr and an exit status."""
    try:
        check_ranges(args)
        if getattr(args, "profile", False) and args.method != "swe1d":
            raise InputError("--profile needs --method swe1d")
        out = _out_folder(args)
        if out is not None:
            check_output_folder(out)
        try:
            return int(args.func(args))
        except BrokenPipeError:
            raise
        except OSError as exc:  # a write failed (disk full, folder gone read-only)
            raise output_error(exc, out) from exc
    except (InputError, SolverError, OutputError) as exc:
        args.error_message = " ".join(str(exc).splitlines())  # one line; for the manifest too
        sys.stderr.write(f"hjump: error: {args.error_message}\n")
        return EXIT_ERROR
    except BrokenPipeError:  # output piped into a reader that closed early (e.g. head)
        return 0
    except RunInterrupted as exc:  # SIGINT/SIGTERM during a run with checkpoints
        args.error_message = str(exc)  # for the manifest
        sys.stderr.write(f"\nhjump: {exc}; continue with: hjump {args.command} --resume "
                         f"{exc.path.parent}\n")
        return 128 + exc.signum
    except KeyboardInterrupt:
        sys.stderr.write("hjump: interrupted\n")
        return 130


if __name__ == "__main__":
    sys.exit(main())
