"""Checkpoints: a run's whole state on disk, so a killed run can be resumed.

A :class:`Checkpointer` is attached to a :class:`sph.engine.simulation.Simulation`
(``sim.checkpointer``); after every step the simulation asks it whether a checkpoint is due
(a simulated-time schedule, ``every_t``, and a wall-time schedule, ``every_wall``) and whether
a stop was requested (SIGINT or SIGTERM while :meth:`Checkpointer.signals` is active). The
schedules never change the time step: a checkpoint is written at the end of the first step
past its time, so a run with checkpoints follows the same trajectory as one without.

What is saved is the simulation object itself (particles, the rates of the last force
evaluation the next kick uses, the time, step count and statistics, the health check's
running state) together with the callbacks and boundaries it holds (probes, controllers,
snapshot writers), and whatever the runner adds (``state``: e.g. the flume set-up and the
averaging window), pickled in one piece so shared references stay shared. Resuming loads it
and calls ``run`` again; with the same thread count the step is deterministic (gather-only pair
loops, order-fixed reductions), so a resumed run is bitwise identical to an uninterrupted one
(tests/unit/test_checkpoint.py checks it, including after a real SIGKILL).

The file is written atomically (temporary file in the same folder, fsync, rename) so a kill
during the write leaves the previous checkpoint intact. Next to it ``checkpoint.json`` says,
in plain text, what the checkpoint holds (time, step, kind, software version). The format is
Python's pickle: load checkpoints you wrote yourself only (a pickle can run code), and with
the same hjump version (a different version is refused, since the classes may have changed).
"""

from __future__ import annotations

import contextlib
import json
import math
import pickle
import signal
import time
from collections.abc import Iterator
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import TYPE_CHECKING, Any

from reference.atomic import atomic_write_bytes
from reference.errors import InputError

if TYPE_CHECKING:
    from sph.engine.simulation import Simulation

#: File names inside a run's checkpoint folder.
CHECKPOINT_FILE = "checkpoint.pkl"
CHECKPOINT_INFO = "checkpoint.json"
#: The command line's default schedule: a tenth of the run, and 2 minutes of wall time.
DEFAULT_FRACTION = 0.1
DEFAULT_WALL = 120.0
_MAGIC = "hjump-checkpoint"
_FORMAT = 1


def software_version() -> str:
    """The installed hjump version ("unknown" when run from a tree that is not installed)."""
    try:
        return metadata.version("hjump")
    except metadata.PackageNotFoundError:
        return "unknown"


class RunInterrupted(Exception):  # noqa: N818 (not an error: a requested stop)
    """A run stopped by SIGINT/SIGTERM after writing its checkpoint.

    ``signum`` is the signal, ``path`` the checkpoint written, ``t`` the simulated time [s].
    """

    def __init__(self, signum: int, path: Path, t: float) -> None:
        name = signal.Signals(signum).name
        super().__init__(f"stopped by {name} at t = {t:.4g} s; checkpoint {path}")
        self.signum = signum
        self.path = path
        self.t = t


@dataclass
class Checkpointer:
    """Writes ``folder/checkpoint.pkl`` on a simulated-time and a wall-time schedule.

    Parameters
    ----------
    folder : str or Path
        Where the checkpoint goes (created on the first write).
    kind : str
        What runs: "dambreak", "flume" or "reservoir" (checked on resume).
    every_t : float, optional
        Simulated-time interval [s] (None: no simulated-time schedule).
    every_wall : float, optional
        Wall-time interval [s] (None: no wall-time schedule).
    every_fraction : float, optional
        With `every_t` None: every this fraction of the run's end time (the runner calls
        :meth:`resolve` with it).
    meta : dict, optional
        JSON-ready facts stored in the header (e.g. the case key), checked on resume by the
        caller.
    """

    folder: Path
    kind: str
    every_t: float | None = None
    every_wall: float | None = 120.0
    every_fraction: float | None = None
    meta: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        self.folder = Path(self.folder)
        for name in ("every_t", "every_wall", "every_fraction"):
            v = getattr(self, name)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise InputError(f"checkpoint {name} = {v!r} must be > 0 (s) or unset")
        self.state: dict[str, Any] = {}  # the runner's objects saved along with the simulation
        self.extra: dict[str, Any] = {}  # the caller's (e.g. the case a CLI run came from)
        self.next_t = math.nan  # set from the simulation's time on the first step
        self.last_wall = time.monotonic()
        self.stop_signal = 0  # the signal that asked for a stop (0: none)
        self.n_written = 0

    @classmethod
    def from_schedule(cls, folder: str | Path, kind: str, schedule: dict[str, float | None],
                      meta: dict[str, Any] | None = None) -> Checkpointer:
        """A checkpointer on the command line's schedule: keys ``every_t`` and ``every_wall``
        [s] when given (None = off); a key left out takes its default, every
        :data:`DEFAULT_FRACTION` of the run and every :data:`DEFAULT_WALL` s of wall time."""
        return cls(folder, kind, every_t=schedule.get("every_t"),
                   every_wall=schedule.get("every_wall", DEFAULT_WALL),
                   every_fraction=None if "every_t" in schedule else DEFAULT_FRACTION,
                   meta=meta)

    def resolve(self, t_end: float) -> None:
        """Turn `every_fraction` into `every_t` for a run ending at t_end [s]."""
        if self.every_t is None and self.every_fraction is not None:
            self.every_t = self.every_fraction * t_end

    @property
    def path(self) -> Path:
        """The checkpoint file."""
        return self.folder / CHECKPOINT_FILE

    def due(self, t: float) -> bool:
        """Whether a checkpoint is due after a step ending at simulated time t [s]."""
        if self.every_t is not None:
            if math.isnan(self.next_t):
                self.next_t = t + self.every_t
            elif t >= self.next_t:
                return True
        return self.every_wall is not None and time.monotonic() - self.last_wall >= self.every_wall

    def write(self, sim: Simulation, finished: bool = False) -> Path:
        """Save the simulation and ``state`` now; returns the checkpoint's path."""
        header = {"format": _MAGIC, "version": _FORMAT, "hjump": software_version(),
                  "kind": self.kind, "t": sim.t, "n_steps": sim.stats.n_steps,
                  "threads": sim.threads, "finished": finished,
                  "written": datetime.now(UTC).isoformat(timespec="seconds"),
                  **(self.meta or {})}
        self.folder.mkdir(parents=True, exist_ok=True)
        try:
            data = pickle.dumps({"header": header, "sim": sim, "state": self.state,
                                 "extra": self.extra}, protocol=pickle.HIGHEST_PROTOCOL)
        except (AttributeError, TypeError, pickle.PicklingError) as exc:
            raise InputError(
                f"checkpoint: the run's state cannot be saved ({exc}); every callback and "
                "boundary of a checkpointed run must pickle (a module-level class or "
                "function, not a closure or lambda)") from exc
        atomic_write_bytes(self.path, data)
        atomic_write_bytes(self.folder / CHECKPOINT_INFO,
                      (json.dumps({**header, "bytes": len(data)}, indent=1) + "\n").encode())
        if self.every_t is not None:
            while self.next_t <= sim.t:
                self.next_t += self.every_t
        self.last_wall = time.monotonic()
        self.n_written += 1
        return self.path

    def after_step(self, sim: Simulation) -> bool:
        """Write when due or when a stop was asked for; raise :class:`RunInterrupted` on the
        latter. Returns whether a checkpoint was written."""
        if self.stop_signal:
            path = self.write(sim)
            raise RunInterrupted(self.stop_signal, path, sim.t)
        if self.due(sim.t):
            self.write(sim)
            return True
        return False

    @contextlib.contextmanager
    def signals(self) -> Iterator[None]:
        """SIGINT and SIGTERM ask for a stop at the end of the current step (main thread
        only; elsewhere the handlers stay as they are)."""
        if not _main_thread():
            yield
            return

        def ask(signum: int, _frame: object) -> None:
            self.stop_signal = signum

        old = {s: signal.signal(s, ask) for s in (signal.SIGINT, signal.SIGTERM)}
        try:
            yield
        finally:
            for s, h in old.items():
                signal.signal(s, h)


def _main_thread() -> bool:
    import threading

    return threading.current_thread() is threading.main_thread()


@dataclass
class Restored:
    """A loaded checkpoint: its header, the simulation, the runner's ``state`` and the
    caller's ``extra``."""

    header: dict[str, Any]
    sim: Simulation
    state: dict[str, Any]
    extra: dict[str, Any]


def load_checkpoint(folder: str | Path, kind: str | tuple[str, ...]) -> Restored:
    """Read ``folder/checkpoint.pkl`` written by a :class:`Checkpointer` of this `kind` (or
    of one of these kinds).

    Raises
    ------
    InputError
        When there is no checkpoint, it is unreadable (truncated, not a checkpoint), of
        another kind, or written by another hjump version.
    """
    path = Path(folder) / CHECKPOINT_FILE
    if not path.is_file():
        raise InputError(f"--resume {folder}: no {CHECKPOINT_FILE} there (a run "
                         f"writes one when given --out)")
    try:
        with open(path, "rb") as fh:
            obj = pickle.load(fh)  # noqa: S301 (the user's own checkpoint; module docstring)
        header = obj["header"]
        sim, state, extra = obj["sim"], obj["state"], obj["extra"]
    except Exception as exc:  # noqa: BLE001 (any failure means the same to the user)
        raise InputError(f"--resume {folder}: {CHECKPOINT_FILE} is unreadable "
                         f"({type(exc).__name__}: {exc})") from exc
    if not isinstance(header, dict) or header.get("format") != _MAGIC:
        raise InputError(f"--resume {folder}: {CHECKPOINT_FILE} is not an hjump "
                         "checkpoint")
    if header.get("version") != _FORMAT or header.get("hjump") != software_version():
        raise InputError(
            f"--resume {folder}: the checkpoint was written by hjump {header.get('hjump')} "
            f"(format {header.get('version')}), this is {software_version()} (format "
            f"{_FORMAT}); rerun from the start")
    kinds = (kind,) if isinstance(kind, str) else kind
    if header.get("kind") not in kinds:
        raise InputError(f"--resume {folder}: the checkpoint is of a "
                         f"{header.get('kind')} run, not a {' or '.join(kinds)} run")
    return Restored(header, sim, state, extra)


def restore(folder: str | Path, kind: str, threads: int | None) -> Restored:
    """:func:`load_checkpoint`, then the thread count set (None: the checkpoint's)."""
    got = load_checkpoint(folder, kind)
    if threads is not None:
        got.sim.threads = threads
    return got


def advance(sim: Simulation, t_end: float, progress: Any,
            checkpoint: Checkpointer | None, state: dict[str, Any]) -> None:
    """Run `sim` to t_end [s] (nothing to do if it is there already, e.g. a finished run
    resumed), with `checkpoint` attached and saving `state` (the runner's objects) on its
    schedules, on SIGINT/SIGTERM and at the end."""
    if checkpoint is not None:
        checkpoint.state = state
        checkpoint.resolve(t_end)
        sim.checkpointer = checkpoint
    if sim.t < t_end - 1e-12 and not getattr(sim, "stop_requested", False):
        sim.run(t_end, progress=progress)
    if checkpoint is not None:
        checkpoint.write(sim, finished=True)
