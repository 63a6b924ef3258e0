"""A command's output folder: checked before the run, its write failures said in one line.

Every command that writes into ``--out`` (``run``, ``compare``, ``dambreak``, ``sweep``,
``report``) goes through here: :func:`check_output_folder` before anything runs (the path
is a folder or can become one, it is writable, and its file system has room for what the
run will write, :func:`sph_output_bytes`), and :func:`output_error` turns an ``OSError``
raised while writing (a full disk, a folder made read-only) into one
:class:`~reference.errors.OutputError` line. The writers themselves are atomic
(:mod:`reference.atomic`): a write that fails leaves no partial file.

Nothing here creates the folder: a command refused before it runs leaves the file system as
it was (:mod:`validation.manifest`).
"""

from __future__ import annotations

import errno
import math
import os
import shutil
from pathlib import Path

from reference.errors import OutputError

__all__ = ["CHECKPOINT_BYTES_PER_PARTICLE", "MIN_FREE_BYTES", "SNAPSHOT_BYTES_PER_PARTICLE",
           "check_free_space", "check_output_folder", "output_error", "sph_output_bytes"]

#: room every output folder needs: summaries, CSV series, PNG charts, the manifest [bytes]
MIN_FREE_BYTES = 1 << 20
#: a flume checkpoint per particle: 1 099 330 bytes for 2 239 particles (smooth_f4 at 3 per
#: y1), rounded up; the whole simulation is pickled (arrays, neighbour cells, probe series)
CHECKPOINT_BYTES_PER_PARTICLE = 500
#: one VTU snapshot per particle: 43 872 bytes for 2 239 particles (same run), rounded up
SNAPSHOT_BYTES_PER_PARTICLE = 20


def _kib(n: float) -> str:
    return f"{n / 1024:.0f} kB" if n < 1 << 20 else f"{n / (1 << 20):.1f} MB"


def _existing_ancestor(folder: Path) -> Path:
    """The deepest part of ``folder`` that exists (``folder`` itself when it does)."""
    p = folder.absolute()
    while not p.exists():
        p = p.parent
    return p


def check_output_folder(folder: str | Path, need_bytes: float = MIN_FREE_BYTES) -> Path:
    """Refuse an output folder the command could not write, before it runs.

    Parameters
    ----------
    folder : str or Path
        The ``--out`` folder (need not exist yet).
    need_bytes : float
        What the command will write at most [bytes] (:func:`sph_output_bytes` for an SPH
        run; :data:`MIN_FREE_BYTES` otherwise).

    Returns
    -------
    Path
        ``folder``.

    Raises
    ------
    OutputError
        ``folder`` is a file; a part of its path is a file; the nearest existing folder is
        not writable; or its file system has less than ``need_bytes`` free.
    """
    path = Path(folder)
    if str(folder) == "":
        raise OutputError("--out: give a folder name")
    if path.exists() and not path.is_dir():
        raise OutputError(f"--out {folder}: is a file, not a folder; give a folder name")
    base = _existing_ancestor(path)
    if not base.is_dir():
        raise OutputError(f"--out {folder}: {base} is a file, so no folder can be made under it")
    if not os.access(base, os.W_OK | os.X_OK):
        raise OutputError(f"--out {folder}: {base} is not writable")
    check_free_space(path, need_bytes)
    return path


def check_free_space(folder: str | Path, need_bytes: float) -> None:
    """Refuse a run whose output would not fit on the file system of ``folder``.

    Raises
    ------
    OutputError
        Fewer than ``need_bytes`` bytes free where ``folder`` is (or would be made).
    """
    free = shutil.disk_usage(_existing_ancestor(Path(folder))).free
    if free < need_bytes:
        raise OutputError(f"--out {folder}: {_kib(free)} free on its disk, the run needs about "
                          f"{_kib(need_bytes)}; free some space or choose another folder")


def sph_output_bytes(n_particles: float, t_end: float, snapshot_every: float | None,
                     checkpoints: bool) -> float:
    """What an SPH run writes at most [bytes]: its VTU snapshots, a checkpoint twice over
    (the atomic rewrite holds the old one and the new one at once) and :data:`MIN_FREE_BYTES`.

    Parameters
    ----------
    n_particles : float
        Particles (an estimate, e.g. :meth:`sph.scenarios.flume.Flume.particle_estimate`).
    t_end : float
        Simulated time [s].
    snapshot_every : float or None
        Snapshot interval [s]; None or <= 0: the first snapshot only.
    checkpoints : bool
        Whether checkpoints are written.
    """
    n_snap = 1 + (math.floor(t_end / snapshot_every) if snapshot_every and snapshot_every > 0
                  and math.isfinite(t_end) else 0)
    ck = 2 * CHECKPOINT_BYTES_PER_PARTICLE * n_particles if checkpoints else 0.0
    return MIN_FREE_BYTES + n_snap * SNAPSHOT_BYTES_PER_PARTICLE * n_particles + ck


def output_error(exc: OSError, folder: str | Path | None) -> OutputError:
    """The one-line :class:`OutputError` of an ``OSError`` raised while writing results.

    Parameters
    ----------
    exc : OSError
        What the writer raised (its ``filename`` names the file, where the OS gave one).
    folder : str or Path, optional
        The command's output folder, for the message.
    """
    where = exc.filename or folder or "the output folder"
    why = exc.strerror or str(exc)
    hint = {errno.ENOSPC: "free some space or choose another --out",
            errno.EDQUOT: "free some space or choose another --out",
            errno.EFBIG: "choose another --out",
            errno.EROFS: "choose a writable --out", errno.EACCES: "choose a writable --out",
            }.get(exc.errno or 0)
    if hint is None:  # not a write failure as such (a file gone, a name too long)
        return OutputError(f"{where}: {why}")
    done = f"; what was written before it is in {folder}" if folder is not None else ""
    return OutputError(f"cannot write {where}: {why}; {hint}{done}")
