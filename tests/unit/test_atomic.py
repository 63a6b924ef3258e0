"""Atomic outputs (reference.atomic) and the results manifest (validation.manifest)."""

from __future__ import annotations

import datetime
import json
import threading
import tomllib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from reference.atomic import (
    atomic_open,
    atomic_path,
    atomic_savefig,
    atomic_write_bytes,
    atomic_write_text,
    temp_name,
)
from reference.errors import SolverError
from reference.scene import load_case
from validation import cli
from validation.cli import main

SCENES = Path(__file__).resolve().parents[2] / "data" / "scenes"
MANIFEST_KEYS = {"manifest_version", "command", "argv", "cwd", "arguments", "scene",
                 "case_key", "versions", "machine", "started_utc", "finished_utc",
                 "wall_time_s", "exit_status", "error", "files"}


class Boom(RuntimeError):
    """The crash of a writer half-way through."""


def _listing(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


# --- reference.atomic ---------------------------------------------------------------------------

def test_write_text_and_bytes_replace_the_file(tmp_path):
    path = tmp_path / "summary.json"
    atomic_write_text(path, '{"y2": 1}')
    assert path.read_text(encoding="utf-8") == '{"y2": 1}'
    assert atomic_write_bytes(path, b"\x00\x01") == path
    assert path.read_bytes() == b"\x00\x01"
    assert _listing(tmp_path) == ["summary.json"]


@pytest.mark.parametrize("old", [None, "old,content\n"])
def test_atomic_open_crash_half_way_keeps_the_old_file(tmp_path, old):
    path = tmp_path / "series.csv"
    if old is not None:
        path.write_text(old, encoding="utf-8")
    with pytest.raises(Boom), atomic_open(path, "w", newline="", encoding="utf-8") as fh:
        fh.write("t,y2\n" * 1000)
        fh.flush()  # the bytes are on disk (in the temporary file) when it fails
        raise Boom
    if old is None:
        assert _listing(tmp_path) == []
    else:
        assert path.read_text(encoding="utf-8") == old
        assert _listing(tmp_path) == ["series.csv"]  # and no temporary file


def test_atomic_open_refuses_append():
    with pytest.raises(ValueError, match="mode"), atomic_open("x.csv", "a"):
        pass


def test_atomic_path_keeps_the_suffix_and_the_folder(tmp_path):
    dest = tmp_path / "particles_0003.vtu"
    with atomic_path(dest) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".vtu" and tmp.name.startswith(".")
        assert ".tmp-" in tmp.name and tmp != dest
        tmp.write_bytes(b"<VTKFile/>")
        assert not dest.exists()  # nothing at the destination until the block ends
    assert dest.read_bytes() == b"<VTKFile/>"
    assert _listing(tmp_path) == ["particles_0003.vtu"]
    # the text writers' temporary names do not end in the suffix (a *.json glob skips them)
    assert temp_name(tmp_path / "a.json").suffix != ".json"


def test_atomic_path_crash_half_way_keeps_the_old_file(tmp_path):
    dest = tmp_path / "fields.nc"
    dest.write_bytes(b"old")

    def writer(p: Path) -> None:  # a library that writes part of its file, then fails
        with open(p, "wb") as fh:
            fh.write(b"CDF\x01" + b"\x00" * 4096)
        raise Boom

    with pytest.raises(Boom), atomic_path(dest) as tmp:
        writer(tmp)
    assert dest.read_bytes() == b"old"
    assert _listing(tmp_path) == ["fields.nc"]


def test_atomic_path_writer_that_wrote_nothing_is_an_error(tmp_path):
    dest = tmp_path / "jump.png"
    dest.write_bytes(b"old")
    with pytest.raises(FileNotFoundError), atomic_path(dest):
        pass
    assert dest.read_bytes() == b"old"


def test_savefig_png_and_crash(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    path = atomic_savefig(fig, tmp_path / "jump.png", dpi=50)
    plt.close(fig)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # PNG, picked from the suffix

    class Broken:
        def savefig(self, fname: Path, **kwargs: object) -> None:
            Path(fname).write_bytes(b"\x89PNG half")
            raise Boom

    with pytest.raises(Boom):
        atomic_savefig(Broken(), path)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert _listing(tmp_path) == ["jump.png"]


def test_concurrent_reader_sees_old_or_new_never_part(tmp_path):
    """A reader polling the file while it is rewritten 200 times sees one whole version.

    1 MiB per version: far more than one write() of the buffered writer, so an in-place
    write would be seen half done.
    """
    path = tmp_path / "compare.json"
    versions = [bytes([c]) * (1 << 20) for c in b"AB"]
    atomic_write_bytes(path, versions[0])
    done = threading.Event()
    seen: list[bytes] = []

    def reader() -> None:
        while not done.is_set():
            data = path.read_bytes()
            if data not in versions:
                seen.append(data[:16] + b"... %d bytes" % len(data))
                return
            seen.append(data[:1])

    th = threading.Thread(target=reader)
    th.start()
    try:
        for i in range(200):
            atomic_write_bytes(path, versions[i % 2])
    finally:
        done.set()
        th.join()
    assert seen and all(s in (b"A", b"B") for s in seen), seen[-1]
    assert _listing(tmp_path) == ["compare.json"]


def test_snapshot_writer_crash_leaves_the_series_readable(tmp_path, monkeypatch):
    import meshio

    from sph.io.output import SnapshotWriter

    n = 4
    p = SimpleNamespace(n=n, x=np.arange(n, dtype=float), y=np.zeros(n), u=np.ones(n),
                        v=np.zeros(n), rho=np.full(n, 1000.0), kind=np.zeros(n, np.int8),
                        ids=np.arange(n))
    sim = SimpleNamespace(p=p, t=0.0, pressure=lambda: np.zeros(n))
    snaps = SnapshotWriter(tmp_path, "particles")
    snaps(sim)
    pvd = (tmp_path / "particles.pvd").read_text(encoding="utf-8")
    assert meshio.read(tmp_path / "particles_0000.vtu").points.shape == (n, 3)

    def half_write(self: meshio.Mesh, path: Path, *args: object, **kw: object) -> None:
        Path(path).write_bytes(b'<?xml version="1.0"?><VTKFile')
        raise Boom

    monkeypatch.setattr(meshio.Mesh, "write", half_write)
    sim.t = 0.1
    with pytest.raises(Boom):
        snaps(sim)
    assert _listing(tmp_path) == ["particles.pvd", "particles_0000.vtu"]
    assert (tmp_path / "particles.pvd").read_text(encoding="utf-8") == pvd


def test_netcdf_fields_written_atomically(tmp_path):
    from scipy.io import netcdf_file

    from validation.run_scene import _write_netcdf

    x, y = np.linspace(0, 1, 5), np.linspace(0, 0.2, 3)
    vort = np.arange(15, dtype=float).reshape(3, 5)
    _write_netcdf(tmp_path / "fields.nc", {"x": x, "y": y, "vorticity": vort})
    assert _listing(tmp_path) == ["fields.nc"]
    with netcdf_file(tmp_path / "fields.nc", "r", mmap=False) as nc:
        np.testing.assert_array_equal(nc.variables["vorticity"][:], vort)


# --- validation.manifest -----------------------------------------------------------------------

def _manifest(folder: Path) -> dict:
    return json.loads((folder / "manifest.json").read_text(encoding="utf-8"))


@pytest.mark.parametrize("method", ["belanger", "swe1d"])
def test_run_writes_the_manifest(tmp_path, capsys, method):
    scene = SCENES / "smooth_f4.toml"
    out = tmp_path / "out"
    argv = ["run", str(scene), "--method", method, "--out", str(out)]
    assert main(argv) == 0
    capsys.readouterr()
    m = _manifest(out)
    assert set(m) == MANIFEST_KEYS
    assert m["command"] == "run" and m["argv"] == ["hjump", *argv]
    assert m["exit_status"] == 0 and m["error"] is None
    assert m["arguments"]["method"] == method
    text = scene.read_text(encoding="utf-8")
    assert m["scene"]["toml"] == text  # the full scene, as it was read
    assert tomllib.loads(m["scene"]["toml"]) == tomllib.loads(text)
    assert m["case_key"] == load_case(scene).key()
    assert {"python", "hjump", "numpy", "numba", "scipy", "meshio", "matplotlib"} <= set(
        m["versions"])
    assert m["machine"]["cpu_count"] >= 1 and m["machine"]["platform"]
    t0, t1 = (datetime.datetime.fromisoformat(m[k]) for k in ("started_utc", "finished_utc"))
    assert t0.utcoffset() == datetime.timedelta(0) and t0 <= t1
    written = [f"summary_{method}.json"] + (["profile.csv", "profile.png"]
                                            if method == "swe1d" else [])
    assert m["files"] == {name: (out / name).stat().st_size for name in written}
    assert _listing(out) == sorted(["manifest.json", *written])


def test_compare_writes_the_manifest_also_when_every_method_fails(tmp_path, capsys):
    out = tmp_path / "cmp"
    scene = SCENES / "triangular_f4.toml"  # the 1D model has a flat bed: it refuses
    assert main(["compare", str(scene), "--methods", "swe1d", "--out", str(out)]) == 2
    capsys.readouterr()
    m = _manifest(out)
    assert m["command"] == "compare" and m["exit_status"] == 2
    assert "every method failed" in m["error"]
    assert m["scene"]["toml"] == scene.read_text(encoding="utf-8")
    assert "compare.json" in m["files"]


def test_rejected_input_creates_no_folder_and_keeps_an_existing_one(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[channel]\nlength = -1\n[inflow]\ny1 = 0.1\nF1 = 4\n',
                   encoding="utf-8")
    new = tmp_path / "new"
    assert main(["run", str(bad), "--method", "belanger", "--out", str(new)]) == 2
    assert main(["dambreak", "--threads", "0", "--out", str(new)]) == 2
    assert main(["report", "--quick", "--suite", "full", "--out", str(new)]) == 2
    assert main(["compare", str(bad), "--out", str(new)]) == 2
    assert not new.exists()
    # a folder with an earlier run: the rejected command leaves its files and manifest alone
    old = tmp_path / "old"
    assert main(["run", str(SCENES / "smooth_f4.toml"), "--method", "belanger",
                 "--out", str(old)]) == 0
    before = {p.name: p.read_bytes() for p in old.iterdir()}
    assert main(["run", str(bad), "--method", "belanger", "--out", str(old)]) == 2
    assert {p.name: p.read_bytes() for p in old.iterdir()} == before
    capsys.readouterr()


def test_jump_writes_nothing(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["jump", "--y1", "0.1", "--froude", "4"]) == 0
    capsys.readouterr()
    assert _listing(tmp_path) == []


@pytest.mark.parametrize("exc, status", [(SolverError("the run blew up"), 2), (Boom(), 1)])
def test_failure_after_output_is_recorded(tmp_path, monkeypatch, capsys, exc, status):
    """A command that wrote files and then failed: the manifest says so (1 = a crash)."""
    out = tmp_path / "out"

    def failing_run(args: object) -> int:
        out.mkdir()
        atomic_write_text(out / "series.csv", "t\n0\n")
        raise exc

    monkeypatch.setattr(cli, "_cmd_run", failing_run)
    argv = ["run", str(SCENES / "smooth_f4.toml"), "--method", "belanger", "--out", str(out)]
    if status == 1:
        with pytest.raises(Boom):
            main(argv)
    else:
        assert main(argv) == status
    capsys.readouterr()
    m = _manifest(out)
    assert m["exit_status"] == status and m["files"] == {"series.csv": 4}
    assert m["error"] == ("the run blew up" if status == 2 else None)
