"""``hjump dambreak``: the JSON contract, snapshots for ParaView, one-line errors."""

from __future__ import annotations

import json

import meshio
import pytest

from validation.cli import main

KEYS = {"n_particles", "n_fluid", "n_steps", "t_end", "wall_time_s", "particle_steps_per_s",
        "threads", "front"}


def test_dambreak_json_and_snapshots(tmp_path, capsys):
    # a short run of a small column: a = 0.2 m at a/10, 0.02 s (T = 0.2)
    argv = ["dambreak", "--a", "0.2", "--dx", "0.02", "--t-end", "0.02", "--threads", "1",
            "--out", str(tmp_path), "--snapshot-every", "0.01", "--json"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    assert KEYS <= set(res)
    assert res["threads"] == 1 and res["n_fluid"] == 10 * 20
    assert res["t_end"] == pytest.approx(0.02)
    times = [t for t, _ in res["front"]]
    assert times[0] == 0.0 and times[-1] == pytest.approx(0.02)
    assert max(b - a for a, b in zip(times, times[1:], strict=False)) <= 0.01 + 1e-12
    # the front starts at the column's face and moves out
    assert res["front"][0][1] == pytest.approx(0.2)
    assert res["front"][-1][1] > 0.2
    snaps = sorted(tmp_path.glob("dambreak_*.vtu"))
    assert len(snaps) == 3  # t = 0, 0.01, 0.02
    mesh = meshio.read(snaps[-1])
    assert mesh.points.shape == (res["n_particles"], 3)
    assert {"velocity", "density", "pressure", "kind", "id"} <= set(mesh.point_data)
    assert (tmp_path / "dambreak.pvd").read_text().count("<DataSet") == 3
    assert json.loads((tmp_path / "dambreak.json").read_text())["n_steps"] == res["n_steps"]
    # T = 0.2 is before Martin & Moyce's first point (0.41): no comparison, and no NaN for it
    assert res["martin_moyce"]["n_points"] == 0
    assert res["martin_moyce"]["mean_relative_error"] is None


def test_dambreak_table_output(capsys):
    assert main(["dambreak", "--a", "0.2", "--dx", "0.02", "--t-end", "0.02",
                 "--threads", "1"]) == 0
    out = capsys.readouterr().out
    assert "particle-steps/s" in out and "before Martin & Moyce" in out


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["dambreak", "--dx", "0.2"], "too coarse"),
        (["dambreak", "--a", "-1"], "a must be"),
        (["dambreak", "--threads", "0"], "threads"),
        (["dambreak", "--t-end", "-1"], "t_end"),
        (["dambreak", "--mls-every", "-1"], "mls_every"),
    ],
)
def test_dambreak_bad_input(capsys, argv, needle):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("hjump: error:") and needle in err
    assert len(err.strip().splitlines()) == 1


def test_dambreak_boundary_option_reaches_the_scene(monkeypatch, capsys):
    # --boundary selects the wall model of the scene (the repulsive run itself, settling and
    # all, is tested in tests/verification/test_sph_dambreak_repulsive.py); stubbed run
    import sph.scenarios.dambreak as db

    seen = []

    def fake_run(scene, threads=None, progress=None, callbacks=None, checkpoint=None,
                 resume=None, t_end=None):
        seen.append(scene)
        return db.DamBreakResult(scene, 1, 1, 1, 0.02, 0.0, 0.0, 1, [(0.0, 0.2), (0.02, 0.21)],
                                 settle_wall_time_s=1.5)

    monkeypatch.setattr(db, "run_dambreak", fake_run)
    for boundary in ("repulsive", "dynamic"):
        assert main(["dambreak", "--a", "0.2", "--dx", "0.02", "--t-end", "0.02", "--boundary",
                     boundary, "--json"]) == 0
        res = json.loads(capsys.readouterr().out)
        assert seen[-1].boundary == boundary and res["boundary"] == boundary
    assert res["settle_wall_time_s"] == 1.5
