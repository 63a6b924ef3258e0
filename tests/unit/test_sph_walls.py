"""Dynamic boundary particles along polylines (sph.engine.walls)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.errors import InputError
from sph.engine.particles import Particles, fluid_block, hydrostatic_density
from sph.engine.physics import BOUNDARY, FLUID
from sph.engine.simulation import Domain, Scheme, Simulation
from sph.engine.walls import distance_to_polyline, polyline_walls

DX = 0.05
RHO0 = 1000.0
G = 9.81
# L-shape: floor from x = 0 to 1, then a wall up to y = 0.6; fluid above-left (concave corner)
L_SHAPE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.6]])
# tank 1.0 m wide with a 0.1 m high 45-degree triangle in the middle of the floor; walled
# from the top of the left wall down, along the floor and up the right wall (fluid on the left)
TANK = np.array([[0.0, 0.75], [0.0, 0.0], [0.4, 0.0], [0.5, 0.1], [0.6, 0.0], [1.0, 0.0],
                 [1.0, 0.75]])
APEX = np.array([0.5, 0.1])


def _min_separation(p: Particles) -> float:
    r = np.hypot(p.x[:, None] - p.x[None, :], p.y[:, None] - p.y[None, :])
    np.fill_diagonal(r, np.inf)
    return float(r.min())


def _sample_face(points: np.ndarray, per_segment: int = 200) -> np.ndarray:
    f = np.linspace(0.0, 1.0, per_segment + 1)[:, None]
    return np.concatenate([a + f * (b - a) for a, b in zip(points[:-1], points[1:],
                                                           strict=True)])


def _support_counts(p: Particles, s: np.ndarray, radius: float) -> np.ndarray:
    r = np.hypot(s[:, 0, None] - p.x[None, :], s[:, 1, None] - p.y[None, :])
    return np.sum(r < radius, axis=1)


def _tank_bed(x: np.ndarray) -> np.ndarray:
    return np.maximum(0.1 - np.abs(np.asarray(x) - 0.5), 0.0)


def test_straight_wall_layers_spacing_and_normals():
    dx = 0.1
    w = polyline_walls(np.array([[0.0, 0.0], [1.0, 0.0]]), dx, RHO0)
    assert np.all(w.kind == BOUNDARY)
    assert np.array_equal(w.ids, np.arange(w.n))
    assert np.all(w.u == 0) and np.all(w.v == 0) and np.all(w.rho == RHO0)
    for k in range(3):
        row = np.isclose(w.y, -(k + 0.5) * dx, atol=1e-12)
        xs = np.sort(w.x[row])
        # 1 m / 0.1 m: ten particles at the cell centres (m + 1/2) dx, as the fluid lattice
        np.testing.assert_allclose(xs, (np.arange(10) + 0.5) * dx, rtol=0, atol=1e-12)
    assert w.n == 30  # nothing off the three rows
    np.testing.assert_allclose(w.nx, 0.0, atol=1e-15)
    np.testing.assert_allclose(w.ny, 1.0)
    m = polyline_walls(np.array([[0.0, 0.0], [1.0, 0.0]]), dx, RHO0, side=-1)
    np.testing.assert_allclose(np.sort(m.y), np.sort(-w.y), atol=1e-12)
    np.testing.assert_allclose(m.ny, -1.0)
    # reversing the direction of travel with side=-1 gives the original wall back
    r = polyline_walls(np.array([[1.0, 0.0], [0.0, 0.0]]), dx, RHO0, side=-1)
    np.testing.assert_allclose(np.sort(r.y), np.sort(w.y), atol=1e-12)
    np.testing.assert_allclose(r.ny, 1.0)


def test_spacing_never_exceeds_dx_for_non_multiple_length():
    w = polyline_walls(np.array([[0.0, 0.0], [1.03, 0.0]]), DX, RHO0, layers=1)
    gaps = np.diff(np.sort(w.x))
    assert gaps.max() <= DX + 1e-12
    np.testing.assert_allclose(gaps, gaps[0], rtol=1e-9)  # uniform


@pytest.mark.parametrize("points,fluid_side_check", [
    (L_SHAPE, lambda x, y: (x > 1.0) | (y < 0.0)),
    (TANK, lambda x, y: (x < 0.0) | (x > 1.0) | (y < _tank_bed(x))),
])
def test_corners_separation_depth_and_coverage(points, fluid_side_check):
    layers = 3
    w = polyline_walls(points, DX, RHO0, layers=layers)
    # de-duplication rule: nobody closer than dx/2 to another particle
    assert _min_separation(w) >= 0.5 * DX
    # every particle between the first and the last layer behind the face (1e-9 dx: rounding)
    d = distance_to_polyline(w.x, w.y, points)
    tol = 1e-9 * DX
    assert d.min() >= 0.5 * DX - tol
    assert d.max() <= (layers - 0.5) * DX + tol
    assert np.all(fluid_side_check(w.x, w.y))  # behind the face, never in the fluid
    # normals are unit vectors into the fluid: a step of the particle's depth d along the
    # normal lands exactly on the face (on a segment, or on the vertex of a corner arc)
    np.testing.assert_allclose(np.hypot(w.nx, w.ny), 1.0)
    foot = distance_to_polyline(w.x + d * w.nx, w.y + d * w.ny, points)
    assert foot.max() < 1e-9
    # coverage: a point of a straight face (away from its open ends) has 10 boundary particles
    # within 2h = 2.6 dx (5 + 4 + 1 over the three rows, measured below). Where the face
    # turns towards the fluid the wall material fills more of the disc, so 8 (80 % of the
    # straight-wall count) must hold everywhere except next to a convex (crest) corner.
    radius = 2.6 * DX
    straight = polyline_walls(np.array([[0.0, 0.0], [1.0, 0.0]]), DX, RHO0)
    ss = np.column_stack([np.linspace(radius, 1.0 - radius, 301), np.zeros(301)])
    assert _support_counts(straight, ss, radius).min() == 10
    s = _sample_face(points)
    open_end = np.minimum(np.hypot(*(s - points[0]).T), np.hypot(*(s - points[-1]).T))
    s = s[open_end >= radius]  # an open end has only half a wall beyond it
    counts = _support_counts(w, s, radius)
    near_crest = np.hypot(*(s - APEX).T) < DX if points is TANK else np.zeros(len(s), bool)
    assert counts[~near_crest].min() >= 8
    if near_crest.any():
        # at the 90-degree crest the wall fills a quarter of the disc instead of a half, so
        # half the straight count (5) is the geometric expectation; measured 6
        assert counts[near_crest].min() >= 5


def test_hydrostatic_density_with_surface():
    c0 = 10.0 * math.sqrt(2.0 * G * 0.5)
    w = polyline_walls(TANK, DX, RHO0, surface=lambda x: np.full_like(x, 0.5), c0=c0, g=G)
    np.testing.assert_allclose(w.rho, hydrostatic_density(0.5 - w.y, RHO0, c0, G), rtol=1e-14)
    assert w.rho.max() > w.rho.min() * 1.0005  # the density varies with depth (not all rho0)
    # deepest particles carry the largest density
    assert w.rho[np.argmin(w.y)] == pytest.approx(w.rho.max())


@pytest.mark.parametrize("kwargs,word", [
    ({"points": np.array([[0.0, 0.0]])}, "at least 2"),
    ({"points": np.array([[0.0, 0.0], [np.nan, 1.0]])}, "NaN"),
    ({"points": np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]])}, "zero length"),
    ({"dx": 0.0}, "dx"),
    ({"dx": -0.1}, "dx"),
    ({"layers": 0}, "layers"),
    ({"side": 0}, "side"),
    ({"surface": lambda x: x, "c0": 0.0}, "c0"),
    ({"points": np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]])}, "reverses"),
])
def test_invalid_input_names_the_quantity(kwargs, word):
    args = {"points": L_SHAPE, "dx": DX, "rho0": RHO0} | kwargs
    with pytest.raises(InputError, match=word):
        polyline_walls(**args)


def _fluid_above_bed(points: np.ndarray, width: float, depth: float, dx: float,
                     scheme: Scheme) -> Particles:
    """Lattice fluid over the tank with the bed face ``points``: drops particles below the
    bed or closer than dx/2 to the face."""
    f = fluid_block(0.0, 0.0, width, depth, dx, scheme.rho0, scheme.c0, G)
    # 1e-9 dx: the lattice rows next to a wall sit at exactly dx/2 and must stay
    near = distance_to_polyline(f.x, f.y, points) < 0.5 * dx * (1.0 - 1e-9)
    ok = (f.y > _tank_bed(f.x)) & ~near
    idx = np.flatnonzero(ok)
    return Particles(f.x[idx], f.y[idx], f.u[idx], f.v[idx], f.rho[idx], f.kind[idx],
                     np.arange(idx.size, dtype=np.int64))


def test_still_water_over_triangular_bump():
    depth, width = 0.5, 1.0
    c0 = 10.0 * math.sqrt(2.0 * G * depth)  # as sph.scenarios.tank.HydrostaticTank
    s = Scheme(dx=DX, c0=c0, kernel="wendland", alpha=0.01, delta=0.1, gravity=(0.0, -G))
    water = _fluid_above_bed(TANK, width, depth, DX, s)
    walls = polyline_walls(TANK, DX, s.rho0, surface=lambda x: np.full_like(x, depth),
                           c0=c0, g=G)
    dom = Domain(-0.5 * DX, width + 0.5 * DX, -0.5 * DX, 3.0 * depth, bottom=-0.5 * DX)
    sim = Simulation(Particles.concat(water, walls), s, dom, threads=1)
    stats = sim.run(1.0)  # raises SimulationError on a failed health check
    assert stats.n_steps > 500
    f = sim.p.kind == FLUID
    assert np.count_nonzero(f) == water.n
    v_max = float(np.max(np.hypot(sim.p.u[f], sim.p.v[f])))
    # The flat tank (tests/verification/test_sph_hydrostatic.py) measures 1 % of sqrt(g H)
    # at this dx; the bump's corners and arc-sampled rows are less regular than the lattice,
    # so 5 % (a half of the ~0.1 sqrt(g H) of a tank sloshing from a 1 % surface error).
    # Measured (dx = 0.05, 1 s): 3.7 % with the rows sampled piece by piece on the lattice
    # (5.1 % when the whole offset curve was sampled at one spacing, rows off the lattice).
    assert v_max / math.sqrt(G * depth) < 0.05
    # no fluid particle got into the bed (behind the face)
    assert np.all(sim.p.y[f] > _tank_bed(sim.p.x[f]))
