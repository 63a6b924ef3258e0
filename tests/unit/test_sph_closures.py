"""The viscous closures (sph.engine.closures): names to terms, and the mixing-length field's kernels
against brute-force NumPy versions."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from reference.errors import InputError
from sph.engine import closures as cl
from sph.engine import physics as ph
from sph.engine.simulation import Simulation
from sph.engine.walls import distance_to_polyline
from sph.scenarios.flume import Flume, run_flume


def test_closure_names_give_their_terms() -> None:
    """Each name sets the terms its docstring says; an unknown name is refused."""
    q = 0.4
    assert cl.closure_named("artificial", alpha=0.02).terms(q) == (0.02, 0.0, False, False)
    assert cl.closure_named("sps", nu=1e-6).terms(q) == (0.0, 1e-6, True, False)
    assert cl.closure_named("eddy", eddy_coefficient=0.05).terms(q) == (0.01, 0.05 * q, False,
                                                                         False)
    assert cl.closure_named("mixing_length").terms(q) == (0.01, 1e-6, False, True)
    assert set(cl.CLOSURES) == {"artificial", "sps", "eddy", "mixing_length"}
    with pytest.raises(InputError, match="must be one of"):
        cl.closure_named("k-epsilon")
    with pytest.raises(InputError, match="kappa"):
        cl.MixingLength(kappa=-0.41)


def test_strain_rate_of_shear_and_strain() -> None:
    """|S| = sqrt(2 S_ij S_ij): gamma for simple shear u = gamma y, 2 a for the pure strain
    (a x, -a y), 0 for a rigid rotation."""
    assert cl.strain_rate(0.0, 3.0, 0.0, 0.0) == pytest.approx(3.0, rel=1e-15)
    assert cl.strain_rate(1.5, 0.0, 0.0, -1.5) == pytest.approx(3.0, rel=1e-15)
    assert cl.strain_rate(0.0, 2.0, -2.0, 0.0) == 0.0


def test_column_depths_match_bincount() -> None:
    """The water volume m/rho per column over its width, water kinds only."""
    rng = np.random.default_rng(3)
    n, width, x0 = 500, 0.02, -0.1
    x = rng.uniform(-0.15, 1.0, n)
    rho = rng.uniform(990.0, 1010.0, n)
    kind = rng.choice(np.array([ph.FLUID, ph.BOUNDARY, ph.INFLOW, ph.OUTFLOW, ph.INACTIVE],
                               np.int8), n)
    mass = 0.4
    depth = np.full(40, np.nan)
    cl.column_depths(x, rho, kind, mass, x0, width, depth)
    water = np.isin(kind, (ph.FLUID, ph.INFLOW, ph.OUTFLOW))
    col = np.floor((x - x0) / width).astype(int)
    ok = water & (col >= 0) & (col < 40)
    ref = np.bincount(col[ok], weights=mass / rho[ok], minlength=40) / width
    np.testing.assert_allclose(depth, ref, rtol=1e-12, atol=0.0)
    assert np.count_nonzero(ref) > 30  # the set fills the columns


def test_distance_grid_against_exact_distance() -> None:
    """Within step / 16 of the exact distance to the polyline (its resampling, docstring)."""
    bed = np.array([[0.0, 0.0], [0.3, 0.0], [0.34, -0.04], [0.38, -0.04], [0.42, 0.0],
                    [1.0, 0.0]])
    step = 0.01
    d = cl.distance_grid(bed, 0.0, 1.0, -0.05, 0.2, step)
    gx = step * np.arange(d.shape[1])
    gy = -0.05 + step * np.arange(d.shape[0])
    xx, yy = np.meshgrid(gx, gy, indexing="xy")
    exact = distance_to_polyline(xx.ravel(), yy.ravel(), bed).reshape(xx.shape)
    assert np.max(np.abs(d - exact)) <= step / 16.0
    assert d.shape == (26, 101)


def test_mixing_length_viscosity_matches_numpy() -> None:
    """nu0 + min(kappa d, lam H)^2 |S| per FLUID particle, nu0 for the others, with d
    interpolated bilinearly (clamped at the grid's edges) and H of the particle's column."""
    rng = np.random.default_rng(8)
    n = 400
    x = rng.uniform(-0.05, 1.05, n)  # some outside the grid and the columns: clamped
    y = rng.uniform(-0.02, 0.6, n)
    kind = rng.choice(np.array([ph.FLUID, ph.FLUID, ph.BOUNDARY, ph.OUTFLOW], np.int8), n)
    vgrad = rng.normal(0.0, 5.0, (n, 4))
    depth = rng.uniform(0.1, 0.5, 50)
    x0, width = 0.0, 0.02
    step, gx0, gy0 = 0.01, 0.0, 0.0
    dist = rng.uniform(0.0, 0.3, (31, 101))
    kappa, lam, nu0 = 0.41, 0.09, 1e-6
    out = np.full(n, np.nan)
    cl.mixing_length_viscosity(x, y, kind, vgrad, depth, x0, width, dist, gx0, gy0, step,
                               kappa, lam, nu0, out)
    interp = RegularGridInterpolator((gy0 + step * np.arange(31), gx0 + step * np.arange(101)),
                                     dist)
    d = interp(np.column_stack([np.clip(y, 0.0, 0.3), np.clip(x, 0.0, 1.0)]))
    col = np.clip(np.floor((x - x0) / width).astype(int), 0, 49)
    lm = np.minimum(kappa * d, lam * depth[col])
    gxx, gxy, gyx, gyy = vgrad.T
    s = np.sqrt(2.0 * (gxx ** 2 + gyy ** 2) + (gxy + gyx) ** 2)
    ref = np.where(kind == ph.FLUID, nu0 + lm ** 2 * s, nu0)
    np.testing.assert_allclose(out, ref, rtol=1e-12, atol=0.0)
    fluid = kind == ph.FLUID
    assert np.any(kappa * d[fluid] < lam * depth[col][fluid])  # both limits are exercised
    assert np.any(kappa * d[fluid] > lam * depth[col][fluid])


@pytest.fixture(scope="module")
def small_flume() -> Flume:
    """The smallest flume the checks allow: 3 particles per y1, F1 = 4, y1 = 0.05 m."""
    y1 = 0.05
    return Flume(y1=y1, v1=4.0 * math.sqrt(9.81 * y1), dx=y1 / 3, viscosity="mixing_length",
                 hold_toe=True)


def test_mixing_length_flume_runs_and_the_viscosity_follows_its_particles(
        small_flume: Flume) -> None:
    """A short mixing-length flume run: the per-particle viscosity is finite, above water's
    in the roller (where the shear is) and nu0 for the walls; it is the field of the final
    state (the last evaluation's gradient and predicted density); and the sort carries it
    with its particle."""
    setup = small_flume.build()
    assert setup.eddy is not None and setup.scheme.nu0 == small_flume.nu
    sim = Simulation(setup.particles, setup.scheme, setup.domain,
                     boundaries=[setup.open_boundaries], eddy=setup.eddy, threads=1)
    sim.p.ids[:] = np.arange(sim.p.n)
    sim.run(0.05)
    fluid = sim.p.kind == ph.FLUID
    assert np.all(np.isfinite(sim.nu_p))
    assert np.all(sim.nu_p[sim.p.kind == ph.BOUNDARY] == small_flume.nu)
    assert np.max(sim.nu_p[fluid]) > 100.0 * small_flume.nu
    again = np.empty_like(sim.nu_p)
    # the last evaluation's state: positions after the drift, the predicted density
    setup.eddy.update(sim.p.x, sim.p.y, sim.rho_pred, sim.p.kind, sim.vgrad, sim.s.mass,
                      again)
    np.testing.assert_array_equal(again, sim.nu_p)
    by_id = dict(zip(sim.p.ids.tolist(), sim.nu_p.tolist(), strict=True))
    sim.p.x[fluid] += 0.3 * small_flume.dx  # moves particles across cells: a new order
    sim._sort()
    assert [by_id[i] for i in sim.p.ids.tolist()] == sim.nu_p.tolist()


def test_mixing_length_flume_summary(small_flume: Flume) -> None:
    """run_flume with the mixing length reports its closure and a finite y2."""
    res = run_flume(small_flume, t_end=0.1, average=0.05, threads=1)
    assert res.summary["viscosity"] == "mixing_length"
    assert math.isfinite(float(res.summary["y2"]))


def test_crest_envelope_of_a_corrugated_bed() -> None:
    """Every vertex of a V-shaped corrugated segment rises to the crest level within half a
    wavelength; a flat approach stays; a wavelength of 0 leaves the bed as it is."""
    s, tc = 0.072, 0.036
    xs = 0.2 + (s / 6.0) * np.arange(-22, 42)  # vertices at the crests
    z = np.where(xs < 0.2, 0.0, -tc * (1.0 - np.abs(((xs - 0.2) % s) / (0.5 * s) - 1.0)))
    bed = np.column_stack([xs, z])
    env = cl.crest_envelope(bed, s)
    inner = env[:, 0] <= xs[-1] - 0.5 * s  # the window is cut short at the polyline's end
    # the crests' z is 0 to round-off of the modulo (1e-16 m)
    assert np.all(np.abs(env[inner, 1]) < 1e-12) and np.any(bed[:, 1] < -0.9 * tc)
    assert np.all(np.isin(bed[:, 0], env[:, 0]))  # the bed's vertices are kept
    np.testing.assert_array_equal(cl.crest_envelope(bed, 0.0), bed)


def test_mixing_length_distance_is_to_the_nearer_of_bed_and_crests() -> None:
    """Above a trough the distance is to the crest plane (the outer flow's wall over d-type
    roughness); inside it, to the nearer of the trough's walls and the crest plane; without a
    wavelength, to the bed alone."""
    s, tc = 0.072, 0.036
    bed = np.array([[0.0, 0.0], [0.2, 0.0], [0.2 + s / 2, -tc], [0.2 + s, 0.0], [1.0, 0.0]])
    closure = cl.MixingLength()
    with_env = cl.MixingLengthField(closure, bed, 0.0, 1.0, 0.3, 0.01, wavelength=s)
    bare = cl.MixingLengthField(closure, bed, 0.0, 1.0, 0.3, 0.01)

    def at(field: cl.MixingLengthField, x: float, y: float) -> float:
        return cl.bilinear(field.dist, field.gx0, field.gy0, field.step, x, y)

    xt = 0.2 + s / 2  # the trough's bottom
    # bilinear between nodes of the distance: within half a step of the exact distance (the
    # bare distance has a ridge above the trough's bottom, where the two flanks meet)
    tol = 0.5 * with_env.step
    assert at(with_env, xt, 0.02) == pytest.approx(0.02, abs=tol)
    assert at(bare, xt, 0.02) == pytest.approx((0.02 + tc) / math.sqrt(2.0), abs=tol)
    # 0.01 m below the crest plane over the trough's bottom: 0.01 to the plane, nearer than
    # the 45-degree walls (0.026 / sqrt(2) = 0.018 m)
    assert at(with_env, xt, -0.01) == pytest.approx(0.01, abs=tol)
    assert at(bare, xt, -0.01) == pytest.approx(0.026 / math.sqrt(2.0), abs=tol)
    # wall_distance = "bed": the bed alone, whatever the wavelength
    bed_only = cl.MixingLengthField(cl.MixingLength(wall_distance="bed"), bed, 0.0, 1.0, 0.3,
                                    0.01, wavelength=s)
    np.testing.assert_array_equal(bed_only.dist, bare.dist)
    with pytest.raises(InputError, match="wall_distance"):
        cl.MixingLength(wall_distance="crests")


def test_flume_closure_from_name_or_object(small_flume: Flume) -> None:
    """The flume's viscous terms come from its closure: by name with the flume's own
    coefficients, or an object with coefficients of its own, whose name the flume takes."""
    from dataclasses import replace

    eddy = replace(small_flume, viscosity="eddy", eddy_coefficient=0.05)
    assert eddy.scheme().nu0 == pytest.approx(0.05 * eddy.q, rel=1e-15)
    assert eddy.build().eddy is None
    sps = replace(small_flume, viscosity="sps")
    assert sps.scheme().alpha == 0.0 and sps.scheme().sps
    own = replace(small_flume, viscosity="artificial", closure_spec=cl.MixingLength(lam=0.2))
    assert own.viscosity == "mixing_length" and own.closure.lam == 0.2
    assert own.build().eddy.closure.lam == 0.2
    assert small_flume.closure == cl.MixingLength(alpha=small_flume.alpha, nu=small_flume.nu)


def test_flume_gives_its_field_the_closures_wall_distance() -> None:
    """On a corrugated flume the crest envelope shortens the distance over the troughs (never
    lengthens it); ``wall_distance="bed"`` keeps the bed's distance alone."""
    from dataclasses import replace

    from reference.scene import load_case
    from sph.scenarios.flume import flume_from_case

    case = load_case(Path(__file__).resolve().parents[2] / "data" / "scenes"
                     / "triangular_f4.toml")
    flume = flume_from_case(case, dx=0.02, viscosity="mixing_length")
    envelope = flume.build().eddy
    bed = replace(flume, closure_spec=cl.MixingLength(wall_distance="bed")).build().eddy
    assert envelope.dist.shape == bed.dist.shape
    assert np.all(envelope.dist <= bed.dist + 1e-15)
    # over the troughs the crest plane is nearer than the trough's walls: a corrugation depth
    # t_c = 0.036 m deep leaves nodes whose distances differ by more than a grid step
    assert np.max(bed.dist - envelope.dist) > 2.0 * envelope.step


def test_scene_key_wall_distance_reaches_the_flume() -> None:
    """``[numerics.sph] wall_distance = "bed"`` gives the flume the bed-distance mixing
    length (and its summary's key); another closure refuses it in one line."""
    from reference.errors import HydraulicInputError
    from reference.scene import case_from_dict
    from sph.scenarios.flume import flume_from_case

    base = {"name": "w", "channel": {"length": 3.0}, "inflow": {"y1": 0.1, "F1": 4.0},
            "control": {"kind": "tailgate", "target_toe": 1.0}}
    num = {"sph": {"particles_per_y1": 3, "viscosity": "mixing_length",
                   "wall_distance": "bed"}}
    flume = flume_from_case(case_from_dict(base | {"numerics": num}))
    assert isinstance(flume.closure, cl.MixingLength)
    assert flume.closure.wall_distance == "bed" and flume.viscosity == "mixing_length"
    default = flume_from_case(case_from_dict(base | {"numerics": {"sph": {
        "particles_per_y1": 3, "viscosity": "mixing_length"}}}))
    assert default.closure.wall_distance == "crest_envelope"
    # the two cases differ in that key alone: the cache key tells them apart
    assert case_from_dict(base | {"numerics": num}).key() != case_from_dict(base | {
        "numerics": {"sph": {"particles_per_y1": 3, "viscosity": "mixing_length"}}}).key()
    with pytest.raises(HydraulicInputError, match="wall_distance = 'bed' is the mixing"):
        case_from_dict(base | {"numerics": {"sph": {"viscosity": "eddy",
                                                    "wall_distance": "bed"}}})
    with pytest.raises(HydraulicInputError, match="wall_distance"):
        case_from_dict(base | {"numerics": {"sph": {"viscosity": "mixing_length",
                                                    "wall_distance": "crests"}}})
