"""Checkpoints and resume (sph.io.checkpoint): a run stopped by a signal or killed with
SIGKILL continues from its last checkpoint to the same result, bitwise, as an uninterrupted run
with the same thread count (the step is deterministic: gather-only pair loops; docs/sph.md).
Also: a checkpoint that cannot be trusted is refused with one line, and a failed run's last
state is saved where ParaView reads it."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import meshio
import numba
import numpy as np
import pytest
from test_cli_run import _tiny_scene

from reference.errors import InputError
from sph.engine.simulation import Callback
from sph.io import checkpoint as ckm
from sph.io.checkpoint import Checkpointer, RunInterrupted, load_checkpoint
from sph.scenarios.dambreak import DamBreak, run_dambreak
from sph.scenarios.flume import Flume, run_flume
from validation.cli import main

ROOT = Path(__file__).resolve().parents[2]
# a = 0.2 m at a/10: 200 fluid particles, about 8000 steps a simulated second (1 thread)
TINY = DamBreak(a=0.2, dx=0.02, t_end=0.3)
DAMBREAK_ARGS = ["dambreak", "--a", "0.2", "--dx", "0.02", "--threads", "1", "--json"]


class StopAt:
    """A callback that asks the run's checkpointer for a stop at t_stop [s], as SIGTERM's
    handler would (it only sets this flag); module level, so it pickles with the run."""

    def __init__(self, t_stop: float) -> None:
        self.t_stop = t_stop

    def __call__(self, sim) -> None:
        if sim.t >= self.t_stop and sim.checkpointer is not None:
            sim.checkpointer.stop_signal = signal.SIGTERM


def test_stopped_dambreak_resumes_bitwise(tmp_path):
    full = run_dambreak(TINY, threads=1)
    ck = Checkpointer(tmp_path, "dambreak", every_t=None, every_wall=None)
    with pytest.raises(RunInterrupted) as err:
        run_dambreak(TINY, threads=1, checkpoint=ck, callbacks=[Callback(0.01, StopAt(0.12))])
    assert err.value.signum == signal.SIGTERM and 0.12 <= err.value.t < 0.13
    info = json.loads((tmp_path / ckm.CHECKPOINT_INFO).read_text())
    assert info["kind"] == "dambreak" and not info["finished"] and info["t"] == err.value.t
    res = run_dambreak(None, threads=1, resume=tmp_path)
    assert res.n_steps == full.n_steps and res.t_end == full.t_end
    assert res.front == full.front  # every sample, exactly
    assert res.energy == full.energy


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs 2 Numba threads")
@pytest.mark.parametrize("viscosity", ["artificial", "sps"])
def test_resume_on_another_thread_count_is_bitwise_too(tmp_path, viscosity):
    """Stopped at 2 threads, resumed at 1: the same result. Every pair loop gathers into its
    own particle (no atomics, no per-thread partial sums) and the reductions are maxima or
    serial sums, so the thread count does not change the arithmetic (measured: dam breaks
    with artificial/SPS viscosity, repulsive walls, cubic kernel, and the flume, 1 against
    2 threads, all bitwise equal; docs/sph.md)."""
    scene = DamBreak(a=0.2, dx=0.02, t_end=0.2, viscosity=viscosity)
    full = run_dambreak(scene, threads=2)
    ck = Checkpointer(tmp_path, "dambreak", every_t=None, every_wall=None)
    with pytest.raises(RunInterrupted):
        run_dambreak(scene, threads=2, checkpoint=ck, callbacks=[Callback(0.01, StopAt(0.1))])
    res = run_dambreak(None, threads=1, resume=tmp_path)
    assert res.threads == 1 and res.front == full.front and res.energy == full.energy


def test_checkpoint_schedules_do_not_change_the_run(tmp_path):
    """A checkpoint is written after the step that passes its time, never by shortening a
    step: the run with a checkpoint every 0.02 s (15 of them) takes the same steps."""
    full = run_dambreak(TINY, threads=1)
    ck = Checkpointer(tmp_path, "dambreak", every_t=0.02, every_wall=None)
    res = run_dambreak(TINY, threads=1, checkpoint=ck)
    assert ck.n_written == 15  # 14 on the schedule (0.02 ... 0.28) and the final one
    assert res.front == full.front and res.n_steps == full.n_steps
    got = load_checkpoint(tmp_path, "dambreak")
    assert got.header["finished"] and got.sim.t == res.t_end


def test_resume_extends_a_finished_run(tmp_path):
    """A finished run's checkpoint continues to a later t_end like a run made that long, but
    not bitwise: the first run's last step landed on its t_end = 0.3 s, the longer run's on
    the sampler's 0.3000000000000001 s (0.01 added 30 times), a 1-ulp difference in t that
    the following steps carry. 1e-9 m on the front (2e-10 measured) bounds that."""
    longer = run_dambreak(DamBreak(a=0.2, dx=0.02, t_end=0.4), threads=1)
    run_dambreak(TINY, threads=1, checkpoint=Checkpointer(tmp_path, "dambreak"))
    res = run_dambreak(None, threads=1, resume=tmp_path, t_end=0.4)
    assert len(res.front) == len(longer.front) and abs(res.n_steps - longer.n_steps) <= 2
    np.testing.assert_allclose(np.array(res.front), np.array(longer.front), rtol=0, atol=1e-9)
    assert res.front[:30] == longer.front[:30]  # before 0.3 s nothing differs


def test_stopped_flume_resumes_bitwise(tmp_path):
    """The flume's whole state comes back: open boundaries, recycling pool, the tailwater
    controller's integral, the probe's series and averaging sums."""
    fl = Flume(y1=0.1, v1=4.0 * math.sqrt(9.81 * 0.1), dx=0.025, hold_toe=True)
    # both runs carry the stop callback (callbacks set where steps land); only one stops
    full = run_flume(fl, t_end=0.4, average=0.2, threads=1, snapshots=StopAt(0.15),
                     snapshot_every=0.01)
    ck = Checkpointer(tmp_path, "flume", every_t=None, every_wall=None)
    with pytest.raises(RunInterrupted):
        run_flume(fl, t_end=0.4, average=0.2, threads=1, checkpoint=ck,
                  snapshots=StopAt(0.15), snapshot_every=0.01)
    res = run_flume(None, threads=1, resume=tmp_path)
    for k in full.series:
        np.testing.assert_array_equal(res.series[k], full.series[k], err_msg=k)
    for k, v in full.summary.items():
        if k not in ("wall_time_s", "particle_steps_per_s"):
            assert res.summary[k] == v or (v != v and res.summary[k] != res.summary[k]), k
    np.testing.assert_array_equal(res.profile["eta"], full.profile["eta"])


def _spawn(args: list[str]) -> subprocess.Popen:
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
    return subprocess.Popen([sys.executable, "-m", "validation.cli", *args], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _wait_for_checkpoint(proc: subprocess.Popen, folder: Path) -> dict:
    """The first checkpoint's info, once written (a hang guard only: 600 s covers a cold
    Numba compile on a loaded CI machine)."""
    info = folder / ckm.CHECKPOINT_INFO
    deadline = time.monotonic() + 600.0
    while time.monotonic() < deadline:
        if info.is_file():
            return json.loads(info.read_text())
        if proc.poll() is not None:
            pytest.fail(f"the run ended before its first checkpoint: {proc.stderr.read()}")
        time.sleep(0.02)
    proc.kill()
    pytest.fail("no checkpoint within 600 s")


def test_sigkill_then_resume_gives_the_uninterrupted_result(tmp_path):
    """A real SIGKILL of a child process (no handler runs), then --resume in a new process.

    Every run here is a child process that loads the kernels from Numba's cache, which a
    short run fills first: a process that compiles the pair loop itself rounds it
    differently in the last bit (tests/regression/test_compile_determinism.py), and a
    killed child that compiled while this process had loaded the cache, or the reverse,
    failed the exact comparison on a fresh clone (1 ulp in the front at 0.04 s).
    """
    warm = _spawn([*DAMBREAK_ARGS, "--t-end", "0.001"])
    _, warm_err = warm.communicate(timeout=900)
    assert warm.returncode == 0, warm_err
    out = tmp_path / "run"
    # 2 s of simulated time is about 16 000 steps: far from done at the first checkpoint
    proc = _spawn([*DAMBREAK_ARGS, "--t-end", "2.0", "--out", str(out),
                   "--checkpoint-every", "0.02", "--checkpoint-wall", "0"])
    first = _wait_for_checkpoint(proc, out)
    proc.send_signal(signal.SIGKILL)
    proc.communicate()
    assert proc.returncode == -signal.SIGKILL
    left = json.loads((out / ckm.CHECKPOINT_INFO).read_text())
    assert not left["finished"] and left["t"] >= first["t"]
    resumed = _spawn(["dambreak", "--resume", str(out), "--threads", "1", "--json"])
    stdout, stderr = resumed.communicate(timeout=900)
    assert resumed.returncode == 0, stderr
    got = json.loads(stdout)
    # the reference writes snapshots too: their times are where steps land
    reference = _spawn([*DAMBREAK_ARGS, "--t-end", "2.0", "--out", str(tmp_path / "ref")])
    ref_out, ref_err = reference.communicate(timeout=900)
    assert reference.returncode == 0, ref_err
    ref = json.loads(ref_out)
    assert got["n_steps"] == ref["n_steps"] and got["t_end"] == ref["t_end"]
    assert got["front"] == ref["front"] and got["energy"] == ref["energy"]
    # the resumed run wrote the summary and went on with the snapshots of the killed one
    assert json.loads((out / "dambreak.json").read_text())["front"] == ref["front"]
    pvd = (out / "dambreak.pvd").read_text()
    assert pvd.count("<DataSet") == len(list(out.glob("dambreak_*.vtu"))) == 41


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_sigint_and_sigterm_stop_cleanly_with_a_checkpoint(tmp_path, sig):
    out = tmp_path / "run"
    proc = _spawn([*DAMBREAK_ARGS, "--t-end", "2.0", "--out", str(out),
                   "--checkpoint-every", "0.02", "--checkpoint-wall", "0"])
    _wait_for_checkpoint(proc, out)
    proc.send_signal(sig)
    _, stderr = proc.communicate(timeout=600)
    assert proc.returncode == 128 + sig
    lines = [ln for ln in stderr.replace("\r", "\n").splitlines() if ln.startswith("hjump")]
    assert len(lines) == 1 and "Traceback" not in stderr
    assert f"hjump dambreak --resume {out}" in lines[0] and signal.Signals(sig).name in lines[0]
    got = load_checkpoint(out, "dambreak")
    assert not got.header["finished"] and 0.0 < got.sim.t < 2.0
    assert f"t = {got.sim.t:.4g} s" in lines[0]


def test_untrustworthy_checkpoints_are_refused(tmp_path, monkeypatch):
    with pytest.raises(InputError, match="no checkpoint.pkl"):
        load_checkpoint(tmp_path, "dambreak")
    ck = Checkpointer(tmp_path, "dambreak", every_t=None, every_wall=None)
    run_dambreak(DamBreak(a=0.2, dx=0.02, t_end=0.01), threads=1, checkpoint=ck)
    with pytest.raises(InputError, match="of a dambreak run, not a flume run"):
        load_checkpoint(tmp_path, "flume")
    monkeypatch.setattr(ckm, "software_version", lambda: "9.9")
    with pytest.raises(InputError, match="written by hjump .* this is 9.9"):
        load_checkpoint(tmp_path, "dambreak")
    monkeypatch.undo()
    data = ck.path.read_bytes()
    ck.path.write_bytes(data[: len(data) // 2])  # what a crash mid-write would leave
    with pytest.raises(InputError, match="unreadable"):
        load_checkpoint(tmp_path, "dambreak")
    with pytest.raises(InputError, match="every_t"):
        Checkpointer(tmp_path, "dambreak", every_t=-1.0)


def test_cli_resume_errors_are_one_line(tmp_path, capsys):
    assert main(["dambreak", "--resume", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no checkpoint.pkl" in err
    assert main(["run", "--resume", str(tmp_path), "--method", "swe1d"]) == 2
    assert "--resume continues an SPH run" in capsys.readouterr().err
    assert main(["dambreak", "--a", "0.2", "--dx", "0.02", "--checkpoint-wall", "-1",
                 "--out", str(tmp_path / "x")]) == 2
    assert "--checkpoint-wall = -1.0 must be >= 0" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_run_scene_resume_checks_the_scene(tmp_path, capsys):
    """``hjump run SCENE --out D`` then ``hjump run --resume D`` (the checkpoint carries its
    case); another scene against that checkpoint is refused."""
    scene = _tiny_scene(tmp_path)
    out = tmp_path / "run"
    assert main(["run", str(scene), "--method", "sph", "--out", str(out), "--json"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert load_checkpoint(out, "flume").header["finished"]
    assert main(["run", "--resume", str(out), "--json"]) == 0  # finished: measured again
    again = json.loads(capsys.readouterr().out)
    assert again["y2"] == first["y2"] and again["n_steps"] == first["n_steps"]
    manifest = json.loads((out / "manifest.json").read_text())  # written by the resume
    assert manifest["arguments"]["resume"] == str(out) and manifest["exit_status"] == 0
    assert manifest["case_key"] == first["key"] and manifest["scene"]["name"] == first["scene"]
    other = tmp_path / "longer.toml"
    other.write_text(scene.read_text().replace("t_end = 0.12", "t_end = 0.2"))
    assert main(["run", str(other), "--resume", str(out)]) == 2
    assert "another scene or numerics" in capsys.readouterr().err


def test_failed_run_saves_its_last_state(tmp_path, capsys):
    """A run made to blow up (CFL 1.0, five times the default, and no artificial viscosity:
    the stability map's CFL blow-ups start at 0.6, docs/validation.md; this one fails its
    density check at step 20) exits with one line naming the saved state, which meshio reads
    back with every particle."""
    scene = _tiny_scene(tmp_path)
    text = scene.read_text().replace("[numerics.sph]", "[numerics.sph]\ncfl = 1.0\nalpha = 0.0",
                                     1)
    scene.write_text(text)
    out = tmp_path / "run"
    assert main(["run", str(scene), "--method", "sph", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("hjump: error: sph:")
    path = out / "failed_state.vtu"
    assert f"last state: {path}" in err
    mesh = meshio.read(path)
    n = mesh.points.shape[0]
    assert n > 100 and mesh.point_data["density"].shape == (n,)
    assert set(np.unique(mesh.point_data["kind"])) >= {0, 1}
    info = json.loads((out / "failed_state.json").read_text())
    assert info["n_particles"] == n and 0.0 < info["t"] < 0.12 and info["message"] in err
