"""The stability maps' measurements and classification: synthetic inputs against brute-force
or exact answers, plus one tiny real run of each method."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sph.engine.kernel import WENDLAND_C2, lattice_density_ratio, wendland_w
from validation.suites import stability as ss


def _lattice(n: int, dx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="xy")
    return (i.ravel() + 0.5) * dx, (j.ravel() + 0.5) * dx, i.ravel(), j.ravel()


def _noise_brute(x, y, p, h, dx, interior=0.9):
    """O(n^2) Shepard average with the compiled kernel, particle by particle."""
    res = []
    for a in range(x.size):
        w = np.array([wendland_w(math.hypot(x[a] - x[b], y[a] - y[b]), h)
                      for b in range(x.size)])
        if w.sum() * dx * dx >= interior:
            res.append(p[a] - np.dot(w, p) / w.sum())
    return math.sqrt(np.mean(np.square(res))) if res else 0.0


def test_wendland_weights_match_the_compiled_kernel():
    h = 0.013
    r = np.linspace(0.0, 2.5 * h, 41)
    want = np.array([wendland_w(float(v), h) for v in r])
    assert np.allclose(ss.wendland_weights(r, h), want, rtol=1e-12, atol=0.0)


def test_pressure_noise_matches_brute_force_on_random_points():
    rng = np.random.default_rng(3)
    dx = 0.01
    x, y, _, _ = _lattice(12, dx)
    x = x + rng.uniform(-0.2, 0.2, x.size) * dx
    y = y + rng.uniform(-0.2, 0.2, y.size) * dx
    p = rng.normal(0.0, 100.0, x.size) + 5e3 * y
    h = 1.3 * dx
    assert ss.pressure_noise(x, y, p, h, dx) == pytest.approx(_noise_brute(x, y, p, h, dx),
                                                              rel=1e-10)


def test_pressure_noise_is_zero_for_a_linear_field_and_sees_a_checkerboard():
    dx = 0.01
    h = 1.3 * dx
    x, y, i, j = _lattice(14, dx)
    # a hydrostatic (linear) field: the Shepard average is exact where the support is full
    # (the lattice kernel sum, 1.0105) ...
    lin = 1e4 * (0.2 - y) + 300.0 * x
    full = lattice_density_ratio(WENDLAND_C2, 1.3) * (1 - 1e-9)
    assert ss.pressure_noise(x, y, lin, h, dx, interior=full) < 1e-9 * 1e4
    # (that cut leaves particles to measure: a checkerboard there is not silent)
    assert ss.pressure_noise(x, y, (-1.0) ** np.arange(x.size), h, dx, interior=full) > 0.1
    # ... and, with the default cut (0.9: the outer ring of the support may be missing), off
    # by the gradient times the centroid shift, a small part of the change over one spacing
    grad_dx = math.hypot(1e4, 300.0) * dx
    got = ss.pressure_noise(x, y, lin, h, dx)
    assert got == pytest.approx(_noise_brute(x, y, lin, h, dx), rel=1e-9)
    assert got < 0.01 * grad_dx
    # a checkerboard of +-100 Pa is all noise: about 100 Pa (less the in-phase share the
    # average keeps); brute force gives the exact figure
    chk = 100.0 * (-1.0) ** (i + j)
    got = ss.pressure_noise(x, y, chk, h, dx)
    assert got == pytest.approx(_noise_brute(x, y, chk, h, dx), rel=1e-10)
    assert 50.0 < got < 150.0


def test_largest_rise_and_penetration():
    assert ss._largest_rise([5.0, 4.0, 3.0, 2.0]) == 0.0  # monotone decay: no rise
    assert ss._largest_rise([5.0, 2.0, 3.5, 1.0, 1.5]) == pytest.approx(1.5)
    x = np.array([0.5, 4.9, 5.1])
    y = np.array([0.2, -0.05, 0.3])
    assert ss._first_rise([0.0, 0.1, 0.2, 0.3, 0.4], [5.0, 2.0, 2.5, 3.5, 1.0], 1.0) == 0.3
    assert ss._first_rise([0.0, 0.1], [5.0, 4.0], 1.0) is None
    assert ss._wall_penetration(x, y, 5.0) == pytest.approx(0.1)
    assert ss._wall_penetration(x[:1], y[:1], 5.0) < 0


def _sph_row(**kw):
    row = {"error": None, "noise_median": 0.1, "penetration_dx": 0.0, "energy_growth": 0.0}
    return row | kw


def test_classify_sph():
    assert ss.classify_sph(_sph_row(error="sph: NaN"), 0.1)["status"] == "blew up"
    late = ss.classify_sph(_sph_row(error="sph: NaN", t_failed=0.8, t_energy_rise=0.3), 0.1)
    assert late["caught_late_s"] == pytest.approx(0.5)
    assert ss.classify_sph(_sph_row(), 0.1)["status"] == "stable"
    just_below = _sph_row(noise_median=0.1 * ss.SPH_NOISE_FACTOR * 0.99)
    assert ss.classify_sph(just_below, 0.1)["status"] == "stable"
    above = ss.classify_sph(_sph_row(noise_median=0.1 * ss.SPH_NOISE_FACTOR * 1.01), 0.1)
    assert above["status"] == "noisy" and above["noise_ratio"] > ss.SPH_NOISE_FACTOR
    grew = ss.classify_sph(_sph_row(energy_growth=2 * ss.SPH_ENERGY_GROWTH_LIMIT), 0.1)
    assert grew["status"] == "not caught" and "energy" in grew["undetected"]
    inside = ss.classify_sph(_sph_row(penetration_dx=0.4), 0.1)
    assert inside["status"] == "not caught" and "inside a wall" in inside["undetected"]


def _sw_row(**kw):
    row = {"refused": False, "error": None, "undershoot": 0.0, "overshoot": 0.0,
           "steady": True, "courant_realised": None, "jump_found": True}
    return row | kw


def test_classify_swe1d():
    assert ss.classify_swe1d(_sw_row(refused=True, error="courant"))["status"] == "refused"
    assert ss.classify_swe1d(_sw_row(error="swe1d: NaN"))["status"] == "blew up"
    assert ss.classify_swe1d(_sw_row())["status"] == "stable"
    lim = ss.SWE1D_OSCILLATION_LIMIT
    assert ss.classify_swe1d(_sw_row(undershoot=1.01 * lim))["status"] == "noisy"
    assert ss.classify_swe1d(_sw_row(overshoot=0.99 * lim))["status"] == "stable"
    assert ss.classify_swe1d(_sw_row(steady=False))["status"] == "noisy"
    past = ss.classify_swe1d(_sw_row(courant_realised=1.1))
    assert past["status"] == "not caught" and "1.1" in past["undetected"]
    assert ss.classify_swe1d(_sw_row(courant_realised=1.0))["status"] == "stable"


def test_message_kind_groups_runs_failing_the_same_way():
    a = "sph: density of particle 19 at (4.96, 0.107) m is 1182.0 kg/m^3 at t = 0.843 s"
    b = "sph: density of particle 7 at (1.5, 2e-3) m is 900.5 kg/m^3 at t = 1.2 s"
    assert ss._message_kind(a) == ss._message_kind(b)
    assert ss._message_kind(a) != ss._message_kind("sph: NaN/inf in particle 3")


def test_plot_stability_map(tmp_path):
    import matplotlib.image

    rows = [{"study": "s", "x_name": "CFL", "x": c, "y_name": "alpha", "y": a}
            | ss.classify_sph(_sph_row(noise_median=n, error=e), 0.1)
            for c, a, n, e in ((0.2, 0.0, 0.1, None), (0.4, 0.0, 0.5, None),
                               (2.0, 0.0, 0.1, "sph: NaN at t = 0.1 s"),
                               (2.0, 0.1, 0.1, "sph: NaN at t = 0.2 s"))]
    rows.append({"study": "t", "x_name": "dx", "x": "a/10", "y_name": "", "y": ""}
                | ss.classify_sph(_sph_row(energy_growth=0.5), 0.1))
    path = ss.plot_stability_map(rows, tmp_path / "map.png", title="t", label=ss.sph_label)
    img = matplotlib.image.imread(path)
    assert img.shape[0] > 200 and img.shape[1] > 400


def test_one_tiny_sph_run_each_way():
    # a = 0.2 m at a/10 for 0.2 s (T = 2.0): about a second
    ok = ss.sph_run(dx_over_a=0.1, a=0.2, t_end=0.2)
    assert ok["error"] is None and ok["n_steps"] > 0
    # the default scheme loses energy (closed tank): no rise at the sampling of the map
    assert ok["energy_growth"] <= ss.SPH_ENERGY_GROWTH_LIMIT
    # the front runs ahead of Martin & Moyce by +6.5 % (a/10) to +12 % (a/40) at a = 1 m
    # (docs/sph.md, docs/validation.md); 25 % bounds that at this smaller, coarser size
    assert abs(ok["front_mean_error"]) < 0.25
    # CFL 2: ten times the default step, blows up within the first 10 steps (measured); an
    # early failure names the CFL factor first
    bad = ss.sph_run(dx_over_a=0.1, a=0.2, t_end=0.2, cfl=2.0)
    assert bad["error"].startswith("sph: ") and "\n" not in bad["error"]
    assert "; lower the CFL factor (now 2" in bad["error"]
    assert ss.classify_sph(bad, ok["noise_median"])["status"] == "blew up"


def test_one_tiny_swe1d_run_each_way():
    ok = ss.swe1d_run(4.0, 0.5, cells=100)
    assert ss.classify_swe1d(ok)["status"] == "stable"
    refused = ss.swe1d_run(4.0, 1.1, cells=100)
    assert ss.classify_swe1d(refused)["status"] == "refused"
    assert "courant" in refused["error"]
    # past Courant 1 with a fixed dt the solver stops the run (it used to finish: the map's
    # "not caught" cells, docs/validation.md), at the first step, saying by how much
    past = ss.swe1d_run(2.0, 1.1, tvd="none", fixed_dt=True, cells=100)
    assert ss.classify_swe1d(past)["status"] == "blew up"
    assert "Courant number 1.100 > 1 (10 % over)" in past["error"] and "t = 0 s" in past["error"]
    # the quiet case: a fixed dt at Courant 1 of the initial state that the TVD F1 = 4 run
    # pushed to 1.01 (a "steady" result 3-5 % over y2, 200 cells); measured here 1.00085
    # after 0.13 s
    edge = ss.swe1d_run(4.0, 1.0, fixed_dt=True, cells=100)
    assert ss.classify_swe1d(edge)["status"] == "blew up"
    assert "Courant number 1.0" in edge["error"] and "Numerics.dt below" in edge["error"]
