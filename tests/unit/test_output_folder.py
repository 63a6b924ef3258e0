"""A bad ``--out`` folder: refused before the run in one line, exit status 2, nothing made;
a write that fails during the run (a full disk) is one line too, leaves no partial file, and
the manifest records it."""

from __future__ import annotations

import collections
import errno
import json
from pathlib import Path

import pytest

import reference.atomic
import validation.output_folder as of
from reference.errors import OutputError
from validation.cli import main

ROOT = Path(__file__).resolve().parents[2]
SCENE = str(ROOT / "data" / "scenes" / "smooth_f4.toml")
SWEEP = str(ROOT / "data" / "sweeps" / "froude_smooth.toml")
# every command that writes into --out, at its cheapest (refused before it runs anyway)
COMMANDS = {
    "run": ["run", SCENE, "--method", "swe1d"],
    "compare": ["compare", SCENE, "--methods", "belanger,swe1d"],
    "dambreak": ["dambreak", "--a", "0.2", "--dx", "0.02", "--t-end", "0.01"],
    "report": ["report"],
    "sweep": ["sweep", SWEEP],
}


def _one_line_error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.startswith("hjump: error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_out_is_an_existing_file(capsys, tmp_path, command):
    f = tmp_path / "results"
    f.write_text("keep me", encoding="utf-8")
    assert main([*COMMANDS[command], "--out", str(f)]) == 2
    assert "is a file, not a folder" in _one_line_error(capsys)
    assert f.read_text(encoding="utf-8") == "keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


@pytest.mark.parametrize("command", ["run", "report"])
def test_out_under_a_file(capsys, tmp_path, command):
    f = tmp_path / "results"
    f.write_text("", encoding="utf-8")
    assert main([*COMMANDS[command], "--out", str(f / "sub" / "dir")]) == 2
    assert "no folder can be made under it" in _one_line_error(capsys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_a_full_disk_is_refused_before_the_run(capsys, tmp_path, monkeypatch):
    # a 200 kB file system: less than MIN_FREE_BYTES free
    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(of.shutil, "disk_usage", lambda p: usage(204800, 0, 204800))
    out = tmp_path / "out"
    assert main([*COMMANDS["run"], "--out", str(out)]) == 2
    err = _one_line_error(capsys)
    assert "200 kB free" in err and "needs about 1.0 MB" in err
    assert not out.exists()


def test_the_sph_estimate_counts_snapshots_and_checkpoints():
    base = of.sph_output_bytes(1000, 6.0, None, checkpoints=False)
    assert base == of.MIN_FREE_BYTES + of.SNAPSHOT_BYTES_PER_PARTICLE * 1000
    snaps = of.sph_output_bytes(1000, 6.0, 0.5, checkpoints=False)
    assert snaps == of.MIN_FREE_BYTES + 13 * of.SNAPSHOT_BYTES_PER_PARTICLE * 1000
    ck = of.sph_output_bytes(1000, 6.0, 0.5, checkpoints=True)
    assert ck - snaps == 2 * of.CHECKPOINT_BYTES_PER_PARTICLE * 1000


def test_an_sph_run_too_big_for_the_disk_is_refused(capsys, tmp_path, monkeypatch):
    # room for the summaries but not for the smooth flume's snapshots and checkpoints
    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(of.shutil, "disk_usage", lambda p: usage(2 << 20, 0, 2 << 20))
    out = tmp_path / "out"
    assert main(["run", SCENE, "--method", "sph", "--out", str(out)]) == 2
    assert "2.0 MB free on its disk, the run needs about" in _one_line_error(capsys)
    assert not out.exists()


def test_disk_full_during_the_run(capsys, tmp_path, monkeypatch):
    """The disk fills after the checks: the write that fails is named, its temporary file
    is gone, the results written before it stay whole, and the manifest says why."""
    commit = reference.atomic._commit
    failed = []

    def full_disk(tmp: Path, path: Path) -> None:
        if path.name != "manifest.json" and path.suffix == ".csv":
            failed.append(path.name)
            raise OSError(errno.ENOSPC, "No space left on device")
        commit(tmp, path)

    monkeypatch.setattr(reference.atomic, "_commit", full_disk)
    out = tmp_path / "out"
    assert main([*COMMANDS["run"], "--out", str(out)]) == 2
    err = _one_line_error(capsys)
    assert failed and f"cannot write {out / failed[0]}: No space left on device" in err
    names = [p.name for p in out.iterdir()]
    assert not [n for n in names if ".tmp-" in n] and failed[0] not in names
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    assert manifest["exit_status"] == 2 and "No space left on device" in manifest["error"]
    for name in names:  # whatever was written before the failure is a whole file
        if name.endswith(".json"):
            json.loads((out / name).read_text(encoding="utf-8"))


def test_output_error_names_the_file_and_what_to_do():
    e = of.output_error(OSError(errno.EROFS, "Read-only file system", "/r/x.csv"), "/r")
    assert isinstance(e, OutputError)
    assert str(e) == ("cannot write /r/x.csv: Read-only file system; choose a writable --out; "
                      "what was written before it is in /r")
    # an OSError that is not a write failure is said as it is
    assert str(of.output_error(OSError(errno.ENAMETOOLONG, "File name too long", "/a"), None)
               ) == "/a: File name too long"


def test_the_atomic_writer_names_the_destination(tmp_path, monkeypatch):
    def fail(fd: int) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(reference.atomic.os, "fsync", fail)
    with pytest.raises(OSError) as info:
        reference.atomic.atomic_write_text(tmp_path / "a.json", "{}")
    assert info.value.filename == str(tmp_path / "a.json")
    assert list(tmp_path.iterdir()) == []
