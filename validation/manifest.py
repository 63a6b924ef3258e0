"""``manifest.json``: what produced a results folder (command, scene, software, machine, status).

``hjump run``, ``compare``, ``dambreak`` and ``report`` write ``OUT/manifest.json`` when they
are given an output folder (:func:`start_manifest` before the command, :meth:`Manifest.finish`
after it, from :func:`validation.cli.main`), also when the command fails, with its exit
status and error message. The manifest goes only into a folder that exists when the command
ends, and a failed command that changed nothing in a folder that was already there leaves it
alone: rejected input never creates a folder or a file, nor replaces the manifest of the
run whose files are there.

Keys: ``manifest_version``, ``command``, ``argv``, ``cwd``, ``arguments`` (every parsed
option: the dam break's parameters, ``null`` for a default), ``scene`` (``path``,
``resolved_path``, ``sha256`` and the full ``toml`` text, as read at the start; ``null``
without a scene file), ``case_key`` (:meth:`reference.scene.Case.key`; ``null`` when the scene
does not load), ``versions``, ``machine``, ``started_utc``, ``finished_utc``,
``wall_time_s``, ``exit_status``, ``error``, ``files`` (size in bytes of each file in the
folder at the end, by relative path; the manifest itself and temporary files left out).
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import importlib.metadata
import json
import os
import platform
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from reference.atomic import atomic_write_text

MANIFEST_NAME = "manifest.json"
MANIFEST_VERSION = 1
#: the subcommands whose ``--out`` folder gets a manifest (sweep keeps its own sweep.json)
COMMANDS = ("run", "compare", "dambreak", "report")
#: packages whose versions are recorded (also the report's footer)
PACKAGES = ("numpy", "numba", "scipy", "matplotlib", "meshio", "dask")


def software_versions() -> dict[str, str]:
    """Python's and the installed packages' versions ("not installed" where absent).

    Read from the package metadata, so nothing is imported (a Belanger run stays fast).

    Returns
    -------
    dict
        ``{python, hjump, numpy, numba, scipy, matplotlib, meshio, dask}``.
    """
    versions = {"python": platform.python_version()}
    for name in ("hjump", *PACKAGES):
        try:
            versions[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            versions[name] = "unknown" if name == "hjump" else "not installed"
    return versions


def machine_info() -> dict[str, Any]:
    """The machine: ``{platform, machine, processor, cpu_count, cpus_usable}``.

    ``processor`` is /proc/cpuinfo's model name where there is one; ``cpus_usable`` the CPUs
    this process may run on (None where the platform cannot tell).
    """
    cpu = None
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            cpu = next((ln.split(":", 1)[1].strip() for ln in fh
                        if ln.lower().startswith("model name")), None)
    except OSError:
        pass
    try:
        usable: int | None = len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        usable = None
    return {"platform": platform.platform(), "machine": platform.machine(),
            "processor": cpu or platform.processor() or "unknown",
            "cpu_count": os.cpu_count(), "cpus_usable": usable}


def utc_now() -> str:
    """The current time, UTC, ISO 8601 (e.g. ``2026-12-14T01:02:03.456789+00:00``)."""
    return datetime.datetime.now(datetime.UTC).isoformat()


def _scene_record(path: str) -> tuple[dict[str, Any], str | None]:
    """The scene file as read now and its case key (None when it does not load)."""
    rec: dict[str, Any] = {"path": path, "resolved_path": str(Path(path).resolve())}
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        return rec | {"sha256": None, "toml": None, "error": exc.strerror}, None
    rec |= {"sha256": hashlib.sha256(raw).hexdigest(),
            "toml": raw.decode("utf-8", errors="replace")}
    try:
        from reference.scene import load_case

        key: str | None = load_case(path).key()
    except Exception:  # noqa: BLE001 - the command itself reports a bad scene
        key = None
    return rec, key


def _checkpoint_record(folder: Path) -> tuple[dict[str, Any] | None, str | None]:
    """The scene of the checkpoint in `folder` (its ``checkpoint.json``), when there is one."""
    from sph.io.checkpoint import CHECKPOINT_INFO

    try:
        info = json.loads((folder / CHECKPOINT_INFO).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None, None
    if not isinstance(info, dict) or "scene" not in info:
        return None, None
    return ({"from_checkpoint": str(folder / CHECKPOINT_INFO), "name": info["scene"]},
            info.get("key"))


def _jsonable(v: Any) -> Any:
    if v is None or isinstance(v, bool | int | str):
        return v
    if isinstance(v, float):
        return v if v == v and abs(v) != float("inf") else str(v)  # JSON has no NaN/inf
    if isinstance(v, list | tuple):
        return [_jsonable(x) for x in v]
    return str(v)


def _files(folder: Path) -> dict[str, tuple[int, int]]:
    """(size, mtime_ns) of every file under ``folder`` but the manifest and temporaries."""
    found: dict[str, tuple[int, int]] = {}
    for root, _dirs, names in os.walk(folder):
        for name in names:
            if name == MANIFEST_NAME or (name.startswith(".") and ".tmp-" in name):
                continue
            p = Path(root, name)
            try:
                st = p.stat()
            except OSError:  # removed meanwhile
                continue
            found[p.relative_to(folder).as_posix()] = (st.st_size, st.st_mtime_ns)
    return found


@dataclass
class Manifest:
    """A manifest in the making: :func:`start_manifest` fills it, :meth:`finish` writes it.

    Attributes
    ----------
    folder : Path
        The command's output folder.
    data : dict
        The keys known at the start.
    existed : bool
        Whether ``folder`` was there before the command.
    before : dict
        ``(size, mtime_ns)`` by relative path of the files there before the command.
    t0 : float
        ``time.perf_counter()`` at the start [s].
    """

    folder: Path
    data: dict[str, Any]
    existed: bool
    before: dict[str, tuple[int, int]] = field(default_factory=dict)
    t0: float = field(default_factory=time.perf_counter)

    def finish(self, exit_status: int, error: str | None = None) -> Path | None:
        """Write ``folder/manifest.json`` (atomically) with the end time and exit status.

        Parameters
        ----------
        exit_status : int
            The command's exit status (0 success, 2 an error, 130 interrupted, 1 a crash).
        error : str, optional
            Its one-line error message.

        Returns
        -------
        Path or None
            The manifest, or None where none was written: the folder is not there, or the
            command failed without changing a folder that was already there. Writing
            errors are reported on stderr, never raised (the command's own status stands).
        """
        if not self.folder.is_dir():
            return None
        files = _files(self.folder)
        if exit_status != 0 and self.existed and files == self.before:
            return None  # rejected before any output: keep the folder as it was
        data = self.data | {
            "finished_utc": utc_now(), "wall_time_s": time.perf_counter() - self.t0,
            "exit_status": int(exit_status), "error": error,
            "files": {k: v[0] for k, v in sorted(files.items())}}
        path = self.folder / MANIFEST_NAME
        try:
            atomic_write_text(path, json.dumps(data, indent=1, allow_nan=False) + "\n")
        except OSError as exc:
            sys.stderr.write(f"hjump: warning: cannot write {path}: {exc.strerror}\n")
            return None
        return path


def start_manifest(args: argparse.Namespace, argv: Sequence[str]) -> Manifest | None:
    """Record the start of a command that writes into ``args.out`` (or ``args.resume``).

    Creates nothing: the folder is the command's to create.

    Parameters
    ----------
    args : argparse.Namespace
        The parsed command line (``command``, ``out``, ``scene``, ...).
    argv : sequence of str
        The command line as typed (``sys.argv``, or ``["hjump", *argv]`` of
        :func:`validation.cli.main`).

    Returns
    -------
    Manifest or None
        None for a command without an output folder.
    """
    command = getattr(args, "command", None)
    # run and dambreak write into --out, or into the --resume folder without one
    out = getattr(args, "out", None) or getattr(args, "resume", None)
    if command not in COMMANDS or not out:
        return None
    folder = Path(out)
    existed = folder.is_dir()
    arguments = {k: _jsonable(v) for k, v in sorted(vars(args).items())
                 if k not in ("func", "command") and not k.startswith("_")}
    scene_path = getattr(args, "scene", None)
    scene, key = _scene_record(str(scene_path)) if scene_path else (None, None)
    resume = getattr(args, "resume", None)
    if scene is None and resume:  # the case travels in the checkpoint: name and key from it
        scene, key = _checkpoint_record(Path(resume))
    data = {"manifest_version": MANIFEST_VERSION, "command": command,
            "argv": [str(a) for a in argv], "cwd": os.getcwd(), "arguments": arguments,
            "scene": scene, "case_key": key, "versions": software_versions(),
            "machine": machine_info() | {"NUMBA_NUM_THREADS":
                                         os.environ.get("NUMBA_NUM_THREADS")},
            "started_utc": utc_now()}
    return Manifest(folder, data, existed, _files(folder) if existed else {})
