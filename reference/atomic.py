"""Atomic file output: a reader sees the old file or the whole new one, never half of it.

Every writer goes to a temporary file in the destination's folder (same file system, so the
rename is atomic), flushes it to disk (``os.fsync``) and then renames it over the destination
(``os.replace``). A writer that raises leaves the destination as it was and removes its
temporary file; an ``OSError`` it raises names the destination (``filename``). Only a
process killed mid-write (SIGKILL, power loss) can leave a temporary file behind; its name
starts with a dot and contains ``.tmp-``, so it is never mistaken for a result.

Used by sph (VTU snapshots, checkpoints) and validation (summaries, CSV, NetCDF, figures, the
report); it lives in reference, the bottom layer, so that every layer can write through it.

``atomic_write_text`` / ``atomic_write_bytes`` / ``atomic_open`` name the temporary file
``.<name>.tmp-<pid>-<random>`` (no result suffix, so a ``*.json`` glob never matches a leftover).
``atomic_path`` and ``atomic_savefig`` keep the suffix (``.<stem>.tmp-<pid>-<random><suffix>``)
because meshio, matplotlib and ``scipy.io.netcdf_file`` pick the format from it.
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

__all__ = ["atomic_open", "atomic_path", "atomic_savefig", "atomic_write_bytes",
           "atomic_write_text", "temp_name"]


def temp_name(path: str | Path, keep_suffix: bool = False) -> Path:
    """A fresh temporary name beside ``path`` (pid + 32 random bits: unique per writer).

    Parameters
    ----------
    path : str or Path
        The destination.
    keep_suffix : bool
        End the name with the destination's suffix (for writers that pick the format
        from it).

    Returns
    -------
    Path
        ``.<name>.tmp-<pid>-<hex>`` or, with ``keep_suffix``, ``.<stem>.tmp-<pid>-<hex><suffix>``.
    """
    p = Path(path)
    tag = f"tmp-{os.getpid()}-{secrets.token_hex(4)}"
    name = f".{p.stem}.{tag}{p.suffix}" if keep_suffix else f".{p.name}.{tag}"
    return p.with_name(name)


def _fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _fsync_dir(folder: Path) -> None:
    """Make the rename itself durable; not every platform lets a folder be opened."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


@contextlib.contextmanager
def _replacing(tmp: Path, dest: Path) -> Iterator[None]:
    """The block that writes ``tmp`` and renames it over ``dest``: ``tmp`` is removed
    whatever happens, and an ``OSError`` raised without a file name (a ``write`` on a full
    disk) names ``dest``, so that the message says which result could not be written."""
    try:
        yield
    except OSError as exc:
        if exc.filename is None:
            exc.filename = str(dest)
        raise
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _commit(tmp: Path, path: Path) -> None:
    os.replace(tmp, path)
    _fsync_dir(path.parent)


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path (same folder, same suffix) to write; renamed over ``path`` on success.

    For writers that take a file name (``meshio.write``, ``fig.savefig``,
    ``scipy.io.netcdf_file``). The writer must have closed the file when the block ends.
    On an exception the temporary file is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : str or Path
        The destination; its folder must exist.

    Yields
    ------
    Path
        Where to write.

    Examples
    --------
    >>> with atomic_path(out / "particles_0000.vtu") as tmp:  # doctest: +SKIP
    ...     mesh.write(tmp)
    """
    dest = Path(path)
    tmp = temp_name(dest, keep_suffix=True)
    with _replacing(tmp, dest):
        yield tmp
        _fsync_file(tmp)  # FileNotFoundError if the writer wrote nothing: not a success
        _commit(tmp, dest)


@contextlib.contextmanager
def atomic_open(path: str | Path, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
    """``open(path, mode)`` that replaces ``path`` only when the block ends without an error.

    Parameters
    ----------
    path : str or Path
        The destination; its folder must exist.
    mode : str
        "w" (text) or "wb" (binary); appending cannot be atomic this way.
    **kwargs
        Passed to :func:`open` (``encoding``, ``newline``, ...).

    Yields
    ------
    file object
        Open on the temporary file.

    Raises
    ------
    ValueError
        For a mode other than "w", "wt" or "wb".
    """
    if mode not in ("w", "wt", "wb"):
        raise ValueError(f"atomic_open writes a whole file: mode must be 'w' or 'wb', got {mode!r}")
    dest = Path(path)
    tmp = temp_name(dest)
    with _replacing(tmp, dest):
        # "x": never reuse an existing file; permissions follow the umask like open(path, "w")
        with open(tmp, mode.replace("w", "x"), **kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        _commit(tmp, dest)


def atomic_write_bytes(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_open`); returns ``path``."""
    with atomic_open(path, "wb") as fh:
        fh.write(data)
    return Path(path)


def atomic_write_text(path: str | Path, text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_open`); returns ``path``."""
    with atomic_open(path, "w", encoding=encoding) as fh:
        fh.write(text)
    return Path(path)


def atomic_savefig(fig: Any, path: str | Path, **kwargs: Any) -> Path:
    """``fig.savefig(path, **kwargs)`` through :func:`atomic_path` (the format from the suffix).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        Anything with a ``savefig(fname, **kwargs)`` method (not imported here: sph does
        not need matplotlib).
    path : str or Path
        The destination, e.g. ``out/jump.png``.
    **kwargs
        Passed to ``savefig`` (``dpi``, ...).

    Returns
    -------
    Path
        ``path``.
    """
    with atomic_path(path) as tmp:
        fig.savefig(tmp, **kwargs)
    return Path(path)
