"""Still water over a repulsive bed of each shape (the source paper's walls, its eq. 20).

A periodic strip two corrugation wavelengths wide (s = 0.3 m, t_c = 0.1 m: 4 particles per
t_c at dx = 0.025 m, water 0.3 m over the crests) over one line of repulsive particles laid
along the bed (:func:`sph.engine.repulsive.wall_polyline`), settled as the repulsive tank is
(:mod:`sph.engine.settle`: 20 sqrt(H/g), tau = sqrt(H/g)), then run 1 s from rest. The bounds are
those the dynamic walls meet over a 45-degree bump and the repulsive tank meets
(tests/unit/test_sph_walls.py, tests/verification/test_sph_hydrostatic.py); measured
figures in each test.

The smooth bed meets them; the corrugated ones do not, and strict xfails carry their
figures: at a crest (a corner convex seen from the water) the flank's particles push the
water above the corner along the flank's normal, sideways over the crest, and the wall
force is no longer the gradient of a potential, so no water at rest balances it: the
settled water keeps a circulation at every crest (its fastest particles lie within 2h of
the crest edges) that the 1 s from rest pumps up. Dynamic walls over the same 45-degree
corners hold 3.7 % of sqrt(gH) (tests/unit/test_sph_walls.py). docs/sph.md, "Where it
fails".
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from reference.bed import Bed
from sph.engine.particles import Particles, hydrostatic_density
from sph.engine.physics import FLUID, REPULSIVE
from sph.engine.repulsive import wall_polyline
from sph.engine.settle import settle
from sph.engine.simulation import Callback, Domain, Scheme, Simulation
from sph.engine.walls import distance_to_polyline
from sph.scenarios.tank import ALPHA_REPULSIVE

G = 9.81
DX = 0.025
TC, S = 0.1, 0.3  # corrugation depth and wavelength [m]
WIDTH = 2 * S  # the periodic strip [m]
DEPTH = 0.3  # water over the crests [m]
SHAPES = ("smooth", "triangular", "trapezoidal", "sinusoidal")
# measured on the corrugated beds (module docstring): test -> shape -> figure
CRESTS_DRIVE_FLOW = {
    "weight": {"triangular": "vertical load -3.2 % of the weight",
               "trapezoidal": "vertical load +20 % of the weight",
               "sinusoidal": "horizontal load 3.9 % of the weight"},
    "still": {"triangular": "peak speed 54 % of sqrt(gH)",
              "trapezoidal": "peak speed 77 % of sqrt(gH)",
              "sinusoidal": "peak speed 32 % of sqrt(gH)"},
    "pressure": {"triangular": "interior pressure -6.1 % of the bed's",
                 "trapezoidal": "interior pressure +4.6 % of the bed's",
                 "sinusoidal": "interior pressure -5.8 % of the bed's"},
}


def _known_failure(request: pytest.FixtureRequest, check: str, shape: str) -> None:
    figure = CRESTS_DRIVE_FLOW[check].get(shape)
    if figure is not None:
        request.applymarker(pytest.mark.xfail(strict=True, reason=(
            f"{shape}: {figure}: repulsive crests drive the still water (module docstring)")))


def _bed(shape: str) -> Bed:
    if shape == "smooth":
        return Bed.smooth()
    return Bed(shape=shape, wavelength=S, amplitude=TC, start=0.0, end=WIDTH)


def _strip(shape: str) -> tuple[Particles, Scheme, Domain, np.ndarray]:
    """Water on the lattice at least 1.5 dx from the bed, over a periodic wall line."""
    bed = _bed(shape)
    pts = (np.array([[0.0, 0.0], [WIDTH, 0.0]]) if bed.is_smooth
           else np.asarray(bed.profile(0.0, WIDTH, 0.5 * DX)))
    x, y, nx, ny, spacing = wall_polyline(pts, 0.5 * DX)
    # the line's two ends are one particle of the periodic line: one arc, one normal
    n0 = np.array([nx[0] + nx[-1], ny[0] + ny[-1]])
    x, y, nx, ny = x[:-1], y[:-1], nx[:-1].copy(), ny[:-1].copy()
    nx[0], ny[0] = n0 / np.hypot(*n0)
    c0 = 10.0 * math.sqrt(2.0 * G * (DEPTH + TC))  # as sph.scenarios.tank.HydrostaticTank
    s = Scheme(dx=DX, c0=c0, alpha=ALPHA_REPULSIVE, delta=0.1, repulsive_spacing=spacing / DX,
               gravity=(0.0, -G))
    gx, gy = np.meshgrid((np.arange(round(WIDTH / DX)) + 0.5) * DX,
                         -TC + (np.arange(round((DEPTH + TC) / DX)) + 0.5) * DX)
    fx, fy = gx.ravel(), gy.ravel()
    ok = (fy > np.asarray(bed.elevation(fx))) & (distance_to_polyline(fx, fy, pts) >= 1.5 * DX)
    fx, fy = fx[ok], fy[ok]
    n, m = fx.size, x.size
    water = Particles(fx, fy, np.zeros(n), np.zeros(n),
                      hydrostatic_density(DEPTH - fy, s.rho0, c0, G),
                      np.full(n, FLUID, np.int8), np.arange(n, dtype=np.int64))
    wall = Particles(x, y, np.zeros(m), np.zeros(m), np.full(m, s.rho0),
                     np.full(m, REPULSIVE, np.int8), np.zeros(m, np.int64), nx, ny)
    dom = Domain(0.0, WIDTH, -TC - 2 * DX, 4.0 * DEPTH, bottom=float(np.min(y)) - DX,
                 period_x=WIDTH)
    return Particles.concat(water, wall), s, dom, np.column_stack([x, y])


@pytest.fixture(scope="module", params=[
    "smooth", *(pytest.param(b, marks=pytest.mark.slow) for b in SHAPES[1:])])  # 20 s each
def rest(request: pytest.FixtureRequest) -> dict:
    shape = request.param
    particles, s, dom, line = _strip(shape)
    unit = math.sqrt((DEPTH + TC) / G)
    st = settle(particles, s, dom, 20.0 * unit, unit, threads=1)
    peak = [0.0]

    def track(sim: Simulation) -> None:
        f = sim.p.kind == FLUID
        peak[0] = max(peak[0], float(np.max(np.hypot(sim.p.u[f], sim.p.v[f]))))

    sim = Simulation(st.particles, s, dom, callbacks=[Callback(0.05, track)], threads=1)
    sim.run(1.0)
    return {"shape": shape, "sim": sim, "line": line, "peak": peak[0], "n0": particles.n}


def test_the_bed_carries_the_weight(rest: dict, request: pytest.FixtureRequest) -> None:
    # The vertical force of the wall line on the water equals its weight up to the water's
    # mean acceleration, as in the flat repulsive tank (1 % there, measured +0.11 %); the
    # horizontal forces of the flanks cancel over whole wavelengths. Measured: smooth bed
    # within 1 % (the tank's +0.11 %); the corrugated beds in CRESTS_DRIVE_FLOW.
    _known_failure(request, "weight", rest["shape"])
    sim = rest["sim"]
    ax, ay = sim.repulsive_accelerations()
    f = sim.p.kind == FLUID
    weight = np.count_nonzero(f) * G
    assert abs(float(np.sum(ay[f])) / weight - 1.0) < 0.01, rest["shape"]
    assert abs(float(np.sum(ax[f]))) / weight < 0.01, rest["shape"]


def test_still_water_stays_still(rest: dict, request: pytest.FixtureRequest) -> None:
    # The largest speed sampled over 1 s from rest: the repulsive tank's bound (10 % of
    # sqrt(gH), measured 5.6 % there); the dynamic walls over a 45-degree bump meet 5 % at
    # the end of their run. Measured: the corrugated beds in CRESTS_DRIVE_FLOW.
    _known_failure(request, "still", rest["shape"])
    sim, shape = rest["sim"], rest["shape"]
    c = math.sqrt(G * (DEPTH + TC))
    assert rest["peak"] / c < 0.10, shape
    f = sim.p.kind == FLUID
    speed = np.hypot(sim.p.u[f], sim.p.v[f])
    assert float(np.max(speed)) / c < 0.05, shape


def test_no_water_behind_the_bed(rest: dict) -> None:
    # Even where the crests drive the water, none gets through the line: every fluid particle
    # lies above the wall line (a graph y(x) for these shapes) and none was lost.
    sim, shape = rest["sim"], rest["shape"]
    f = sim.p.kind == FLUID
    line = rest["line"]
    order = np.argsort(line[:, 0])
    wy = np.interp(sim.p.x[f], line[order, 0], line[order, 1], period=WIDTH)
    assert np.all(sim.p.y[f] > wy), shape
    assert np.count_nonzero(f) + np.count_nonzero(sim.p.kind == REPULSIVE) == rest["n0"]


def test_pressure_is_hydrostatic_away_from_the_bed(rest: dict,
                                                   request: pytest.FixtureRequest) -> None:
    # Farther than 2h from the wall line (out of reach of its force) and 2h below the
    # surface, the pressure follows rho0 g (eta - y), eta the top row plus dx/2: within 3 %
    # of the bed pressure rho0 g (DEPTH + t_c), the bound of the dynamic-wall tank's bottom
    # pressure (its measured -1.6 %). Measured: smooth bed -1.0 %; the corrugated beds in
    # CRESTS_DRIVE_FLOW.
    _known_failure(request, "pressure", rest["shape"])
    sim, shape = rest["sim"], rest["shape"]
    p = sim.pressure()
    f = sim.p.kind == FLUID
    eta = float(np.max(sim.p.y[f])) + 0.5 * DX
    d = distance_to_polyline(sim.p.x, sim.p.y, rest["line"])
    inner = f & (d > 2.0 * sim.s.h) & (sim.p.y < eta - 2.0 * sim.s.h)
    assert np.count_nonzero(inner) > 50
    ref = sim.s.rho0 * G * (eta - sim.p.y[inner])
    err = float(np.mean(p[inner] - ref)) / (sim.s.rho0 * G * (DEPTH + TC))
    assert abs(err) < 0.03, shape
