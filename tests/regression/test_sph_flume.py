"""The SPH flume at CI size (4 particles per y1, well under a second of flow): mechanics.

Accuracy targets (y2 within 3 % of Belanger at 10 particles per y1) are in
tests/validation/test_sph_flume.py (slow); these runs check what must hold at any resolution:
conservation, the bookkeeping, the consistency of the measured energies, and that every bed
shape builds and runs.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from reference.errors import InputError
from reference.scene import load_case
from sph.engine.physics import BOUNDARY, FLUID
from sph.scenarios.flume import Flume, flume_from_case, run_flume
from validation.datasets import DATA_DIR

Y1 = 0.1
V1 = 4.0 * math.sqrt(9.81 * Y1)


@pytest.fixture(scope="module")
def smooth_run():
    return run_flume(Flume(y1=Y1, v1=V1, dx=Y1 / 4, hold_toe=True), t_end=0.5, average=0.25,
                     threads=1)


def test_mass_is_conserved_and_inflow_is_prescribed(smooth_run):
    s = smooth_run.summary
    assert s["mass_balance_error"] == 0.0  # particles are conserved: nonzero = a lost particle
    # the buffer injects whole columns: within one column of rho0 q t over 0.5 s
    # (V1 t / dx = 79 columns, so one column is 1.3 %)
    assert abs(s["inflow_error"]) <= 1.0 / (V1 * 0.5 / (Y1 / 4)) + 1e-9
    assert s["mass_out"] > 0.0


def test_measured_energies_are_consistent(smooth_run):
    ser = smooth_run.series
    ok = np.isfinite(ser["E1"]) & np.isfinite(ser["E2"])
    assert ok.mean() > 0.9  # both sections are wet in (nearly) every sample
    # E_L/E1 is 1 - E2/E1 sample by sample; on average E1 > E2 (a jump loses energy) and the
    # loss lies in (0, 1)
    np.testing.assert_allclose(ser["EL_over_E1"][ok], 1.0 - ser["E2"][ok] / ser["E1"][ok],
                               rtol=1e-12)
    assert np.all(ser["EL_over_E1"][ok] < 1.0)
    s = smooth_run.summary
    assert 0.0 < s["EL_over_E1"] < 1.0 and s["E1"] > s["E2"]
    assert s["efficiency"] == pytest.approx(1.0 - s["EL_over_E1"])


def test_jump_is_found_and_every_number_has_an_error_bar(smooth_run):
    ser = smooth_run.series
    assert np.mean(np.isfinite(ser["x_toe"])) > 0.9
    s = smooth_run.summary
    for key in ("y1", "y2", "x_toe", "EL_over_E1", "tailwater", "F1",
                "jump_length_instantaneous", "bed_force", "M1", "eps", "eps_momentum"):
        assert math.isfinite(s[f"{key}_std"]) and s[f"{key}_std"] >= 0.0, key
    # the stream reaching the toe is still supercritical; at 4 particles per y1 it thickens
    # by a third before the toe (docs/flume.md: where the flume fails), so F1 is not checked
    # against the injected 4 here
    assert s["F1"] > 1.0


def test_momentum_depth_at_the_y2_section(smooth_run):
    """Per sample at the y2 section: beta >= 1 (Cauchy-Schwarz on the column sums: a
    formula slip breaks it), the momentum depth is subcritical (above y_c), and the summary
    carries both with their spread."""
    ser, s, fl = smooth_run.series, smooth_run.summary, smooth_run.flume
    ok = np.isfinite(ser["beta2"])
    assert ok.mean() > 0.9
    assert np.all(ser["beta2"][ok] >= 1.0 - 1e-12)
    ym = ser["y2_momentum"][np.isfinite(ser["y2_momentum"])]
    assert ym.size > 0.9 * ok.size and np.all(ym >= (fl.q ** 2 / fl.g) ** (1 / 3) - 1e-12)
    for key in ("y2_momentum", "beta2", "M2"):
        assert math.isfinite(s[key]) and math.isfinite(s[f"{key}_std"]), key


def test_flux_profile_of_the_supercritical_stream(smooth_run):
    """The window-mean discharge, momentum flux and momentum coefficient per column
    (FlumeRun.profile) over the supercritical reach (2 dx to half-way to the toe) are those of
    the injected stream: q = q_in, M = q V1 + g y1^2 / 2, beta = 1."""
    pr, fl = smooth_run.profile, smooth_run.flume
    x = pr["x"]
    reach = (x > 2 * fl.dx) & (x < 0.5 * smooth_run.summary["x_toe"])
    assert reach.sum() >= 10
    # a column holds y1/dx = 4 particle rows, +-1 per sample: its q is +-25 % per sample, the
    # mean over ~13 samples and the reach's columns +-1.5 % (2 standard errors: 3 %)
    assert abs(np.mean(pr["q"][reach]) / fl.q - 1.0) < 0.03
    # the pressure of the top rows is low where the kernel is truncated at the free surface
    # (measured -3.1 % on M at 4 per y1): 5 %
    m_in = fl.q * fl.v1 + 0.5 * fl.g * fl.y1_eff ** 2
    assert abs(np.mean(pr["momentum"][reach]) / m_in - 1.0) < 0.05
    # a uniform stream has beta = 1; measured 1.002-1.004 (the bottom rows are slower)
    assert np.all(np.abs(pr["beta"][reach] - 1.0) < 0.02)


def test_lengths_of_the_time_averaged_jump(smooth_run):
    """Jump and roller length from the window-mean flow: each is a positive length ending
    inside the measuring reach (toe to the y2 section) or NaN with its reason, never both
    or neither; their spreads likewise. The surface-layer velocity is sampled wherever the
    surface is (the top particle of a column lies in its layer), so the two profiles are
    NaN in the same columns, and it runs forward over the supercritical reach."""
    s, pr, fl = smooth_run.summary, smooth_run.profile, smooth_run.flume
    x2 = fl.x_out - fl.y2_belanger
    for key in ("jump_length", "roller_length"):
        assert isinstance(s[f"{key}_definition"], str) and s[f"{key}_definition"]
        val, why = s[key], s[f"{key}_reason"]
        assert math.isfinite(val) != bool(why), (key, val, why)
        if math.isfinite(val):
            assert 0.0 < val <= x2 - s["x_toe"], key
        assert math.isnan(s[f"{key}_std"]) or s[f"{key}_std"] >= 0.0, key
    assert math.isfinite(s["jump_length_instantaneous"])
    np.testing.assert_array_equal(np.isfinite(pr["u_surface"]), np.isfinite(pr["eta"]))
    reach = (pr["x"] > 2 * fl.dx) & (pr["x"] < 0.5 * s["x_toe"])
    assert reach.sum() >= 10 and np.all(pr["u_surface"][reach] > 0.0)


def _bed_moment_depth(dx: float, h: float) -> float:
    """dx sum_k phi_k [m]: the bed's share of the kernel moment -sum_j V_j (x_i - x_j)^2
    F_ij of the fluid rows k on a flat lattice bed (three layers), summed over the rows."""
    from sph.engine.kernel import WENDLAND_C2, grad_factor

    total = 0.0
    for k in range(3):  # rows beyond the second have no bed neighbour (2h = 2.6 dx)
        for layer in range(3):
            ry = (k + 0.5 + layer + 0.5) * dx
            for c in range(-3, 4):
                rx = c * dx
                total -= dx * dx * rx * rx * grad_factor(WENDLAND_C2, math.hypot(rx, ry), h)
    return dx * total


def test_bed_force_and_shear_coefficients(smooth_run):
    """The bed's drag between the y1 and y2 sections and eps three ways. The bed is flat and
    free-slip (wall_viscosity 0), so in the continuum it takes no horizontal force; the
    dynamic boundary's pair sums give it one all the same: the bed particles carry a share
    of the pressure gradient of the first rows of water, so a pressure rising along the bed
    pushes them back off the bed particles downstream harder than off those upstream
    (tests/unit/test_jump_diagnostics.py::test_wall_force_on_a_flat_bed): rho0 g (y2 - y1)
    delta with delta = dx sum_k phi_k (0.22 dx at h = 1.3 dx). So eps > 0 here. The drag is
    within a factor 2 of that lattice figure: the figure neglects the disorder of the
    particles at the bed (only on a regular lattice does the p_i term cancel) and the
    transient of a 0.25 s window, whose per-sample spread is 29 % of the mean (measured:
    1.29 times the figure)."""
    s, ser, fl = smooth_run.summary, smooth_run.series, smooth_run.flume
    norm = 0.5 * fl.rho0 * fl.g * s["y1"] ** 2
    assert s["eps"] == pytest.approx(s["bed_force"] / norm, rel=1e-12)
    assert s["eps_std"] == pytest.approx(s["bed_force_std"] / norm, rel=1e-12)
    scheme = fl.scheme()
    lattice = fl.rho0 * fl.g * (s["y2"] - s["y1"]) * _bed_moment_depth(fl.dx, scheme.h)
    assert s["eps"] > 0.0 and 0.5 < s["bed_force"] / lattice < 2.0
    # M1 is the injected stream's momentum flux q V1 + g y1^2 / 2, low by the truncated
    # pressure of its top rows (as the flux profile: -3.1 % at 4 per y1): 5 %
    m_in = fl.q * fl.v1 + 0.5 * fl.g * fl.y1_eff ** 2
    assert abs(s["M1"] / m_in - 1.0) < 0.05
    # the momentum balance and Belanger's relation: finite (their sign and size are not
    # known in the first half second: M1 - M2 swings by several times eps)
    for key in ("eps_momentum", "eps_momentum_std", "eps_momentum_defect"):
        assert math.isfinite(s[key]), key
    ratio = s["y2"] / s["y1"]
    assert s["eps_momentum_defect"] == pytest.approx(
        1.0 - ratio ** 2 + 2.0 * s["F1"] ** 2 * (1.0 - 1.0 / ratio), rel=1e-12)
    assert np.mean(np.isfinite(ser["bed_force"])) > 0.9


@pytest.mark.parametrize("bed", [None, "triangular"])
def test_bed_particles_are_the_beds_not_the_gates(bed):
    """The probe's bed particles are exactly the boundary particles of the bed polyline
    (polyline_walls of setup.bed_points, as build lays them), none of the gate plate's."""
    from types import SimpleNamespace

    from sph.engine.walls import polyline_walls
    from sph.scenarios.flume import WALL_LAYERS, FlumeProbe

    if bed is None:
        fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4)
    else:
        fl = flume_from_case(load_case(DATA_DIR / "scenes" / f"{bed}_f4.toml"), dx=Y1 / 4,
                             viscosity="artificial")
    setup = fl.build()
    p = setup.particles
    mask = FlumeProbe(setup, None).bed_particles(SimpleNamespace(p=p))
    ref = polyline_walls(setup.bed_points, fl.dx, fl.rho0, layers=WALL_LAYERS, side=+1)
    got = np.column_stack([p.x[mask], p.y[mask]])
    want = np.column_stack([ref.x, ref.y])
    assert got.shape == want.shape
    np.testing.assert_array_equal(got[np.lexsort(got.T)], want[np.lexsort(want.T)])
    assert np.count_nonzero((p.kind == BOUNDARY) & ~mask) > 0  # the gate is there


def test_a_probe_from_an_older_checkpoint_still_measures():
    """A probe restored from a checkpoint written before the surface velocity, the bed force
    and M1 were measured (no such attributes, rows without those keys): the run goes on,
    the early rows read NaN, and the window's later samples give the new measures."""
    from sph.engine.simulation import Callback, Simulation
    from sph.scenarios.flume import SAMPLE_EVERY_Y1, FlumeProbe, _advance_flume

    fl = Flume(y1=Y1, v1=V1, dx=Y1 / 4)
    setup = fl.build()
    probe = FlumeProbe(setup, None)
    probe.average_from = 0.04
    sim = Simulation(setup.particles, setup.scheme, setup.domain,
                     callbacks=[Callback(SAMPLE_EVERY_Y1 * math.sqrt(Y1 / fl.g), probe)],
                     threads=1, boundaries=[setup.open_boundaries])
    sim.run(0.06)
    for name in ("us_sum", "us_n", "window_eta", "window_us", "bed_ids"):
        probe.__dict__.pop(name, None)
    for row in probe.rows:
        for key in ("M1", "bed_force"):
            row.pop(key)
    n_old = len(probe.rows)
    res = _advance_flume(sim, fl, setup, probe, 0.12, 0.08, None, False, None)
    ser, s = res.series, res.summary
    assert np.all(np.isnan(ser["bed_force"][:n_old]))
    assert np.all(np.isfinite(ser["bed_force"][n_old:])) and len(ser["t"]) > n_old
    assert math.isfinite(s["bed_force"]) and math.isfinite(s["eps"])
    assert np.any(np.isfinite(res.profile["u_surface"]))
    for key in ("jump_length", "roller_length"):
        assert math.isfinite(s[key]) != bool(s[f"{key}_reason"]), key


@pytest.mark.parametrize("bed", ["triangular", "trapezoidal", "sinusoidal"])
def test_corrugated_beds_build_and_run(bed):
    case = load_case(DATA_DIR / "scenes" / f"{bed}_f4.toml")
    fl = flume_from_case(case, dx=Y1 / 4, viscosity="artificial")
    setup = fl.build()
    p = setup.particles
    # no fluid particle starts inside the bed: all lie above the bed line
    f = p.kind == FLUID
    assert np.all(p.y[f] > fl.bed_z(p.x[f]))
    # the bed's boundary particles follow the corrugation (some lie below the crest level
    # by more than the three layers of a flat bed would)
    b = p.kind == BOUNDARY
    assert p.y[b].min() < -3 * fl.dx - 0.5 * case.scene.bed.amplitude
    res = run_flume(fl, t_end=0.1, average=0.05, threads=1)
    assert res.summary["mass_balance_error"] == 0.0
    assert np.mean(np.isfinite(res.series["x_toe"])) > 0.5  # the jump is seen on the bed


def test_viscosity_models_give_their_schemes():
    # "eddy": the artificial viscosity stays (the jet's shocks), plus a uniform laminar
    # viscosity eddy_coefficient * q, free-slip at the bed; "sps": water's nu, alpha off
    base = dict(y1=Y1, v1=V1, dx=Y1 / 4)
    eddy = Flume(**base, viscosity="eddy", eddy_coefficient=0.05)
    s = eddy.scheme()
    assert s.nu0 == pytest.approx(0.05 * Y1 * V1) and s.alpha == eddy.alpha > 0.0
    assert not s.sps and s.wall_viscosity == 0.0
    sps = Flume(**base, viscosity="sps").scheme()
    assert sps.nu0 == 1.0e-6 and sps.alpha == 0.0 and sps.sps
    art = Flume(**base).scheme()
    assert art.nu0 == 0.0 and not art.sps
    # from a scene file: the coefficient is read from [numerics.sph]
    case = load_case(DATA_DIR / "scenes" / "smooth_f4.toml")
    fl = flume_from_case(case, viscosity="eddy", dx=Y1 / 4)
    assert fl.scheme().nu0 == pytest.approx(case.sph.eddy_coefficient * fl.q)
    for bad in (0.0, -0.1, math.nan, "0.05"):
        with pytest.raises(InputError, match="eddy_coefficient"):
            Flume(**base, viscosity="eddy", eddy_coefficient=bad)
    with pytest.raises(InputError, match="viscosity = 'les' must be one of"):
        Flume(**base, viscosity="les")


def test_eddy_closure_on_a_corrugated_bed_warns():
    # measured: on the triangular and trapezoidal beds the closure drowned the jump, so a
    # user who asks for it there is told so (and still gets the run)
    case = load_case(DATA_DIR / "scenes" / "triangular_f4.toml")
    with pytest.warns(UserWarning, match="not validated"):
        fl = flume_from_case(case, viscosity="eddy", dx=Y1 / 4)
    assert fl.viscosity == "eddy"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        flume_from_case(case, viscosity="artificial", dx=Y1 / 4)
        Flume(y1=Y1, v1=V1, dx=Y1 / 4, viscosity="eddy")  # smooth bed: no warning
