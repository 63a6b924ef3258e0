"""Checks of the repulsive-force wall particles :mod:`sph.engine.repulsive` (Monaghan & Kos 1999).

Reference. The force f_a = sum_k n_k R(y_ak) P(x_ak) is recomputed with O(n^2) NumPy pair
matrices from the formulas of the :mod:`sph.engine.repulsive` docstring (R, P, A, the Q_MIN floor,
the 2h cut), on small random sets; the loop runs on the arrays sorted by
:meth:`sph.engine.neighbours.NeighbourSearch.sort` (kind and normals permuted by the same call) and
is compared with the reference permuted by the returned permutation.

Tolerances. Reference and loop evaluate each pair term with the same operations in the same
order (no fast-math), and differ only in the summation order of <= ~10 terms per particle, so
they agree to a few eps of the *sum of the term magnitudes* M_a = sum_k R P. ``RTOL = 1e-12``
(~5e3 eps) of M_a is far above that and far below any formula error (a wrong factor, sign,
cut or missing neighbour changes a force by O(1e-3 .. 1) of M_a).
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from reference.errors import InputError
from sph.engine import physics as ph
from sph.engine import repulsive as rp
from sph.engine.neighbours import CellGrid, NeighbourSearch

RTOL = 1.0e-12  # of the summed term magnitudes; see the module docstring
DX = 0.02
H = 1.3 * DX  # smoothing length [m]
DB = 0.5 * DX  # wall particle spacing [m]
C0 = 20.0  # speed of sound [m/s]
A = 0.01 * C0**2 / H  # [m/s^2]


# --- helpers -----------------------------------------------------------------------------------


def ref_forces(x, y, kind, bnx, bny, db: float, h: float = H, c0: float = C0,
               period: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(fx, fy, mag)``: the force per unit mass on every particle and M_a = sum_k R P."""
    rx = x[:, None] - x[None, :]
    if period > 0.0:
        rx = rx - period * np.round(rx / period)
    ry = y[:, None] - y[None, :]
    nx = np.where(kind == rp.REPULSIVE, bnx, 0.0)[None, :]
    ny = np.where(kind == rp.REPULSIVE, bny, 0.0)[None, :]
    yn = rx * nx + ry * ny
    xt = np.abs(ry * nx - rx * ny)
    q = yn / (2.0 * h)
    a = 0.01 * c0 * c0 / h
    pair = ((kind[:, None] == ph.FLUID) & (kind[None, :] == rp.REPULSIVE)
            & (rx * rx + ry * ry < (2.0 * h) ** 2) & (q > 0.0) & (q < 1.0) & (xt < db))
    r = a * (1.0 - q) / np.sqrt(np.maximum(np.where(pair, q, 1.0), rp.Q_MIN))
    p = 0.5 * (1.0 + np.cos(math.pi * xt / db))
    t = np.where(pair, r * p, 0.0)
    return (t * nx).sum(axis=1), (t * ny).sum(axis=1), t.sum(axis=1)


def build(xf, yf, walls, extra_boundary: int = 0, seed: int = 0):
    """Fluid points, wall lines ``[(x, y, nx, ny), ...]`` and a few BOUNDARY particles (with
    NaN normals: they must never be read) as particle arrays ``x, y, kind, bnx, bny``."""
    rng = np.random.default_rng(seed)
    xw = np.concatenate([w[0] for w in walls])
    yw = np.concatenate([w[1] for w in walls])
    nxw = np.concatenate([w[2] for w in walls])
    nyw = np.concatenate([w[3] for w in walls])
    nf = len(xf)
    xb = rng.uniform(xw.min(), xw.max(), extra_boundary)
    yb = rng.uniform(yw.min() - 0.02, yw.min(), extra_boundary)
    x = np.concatenate([np.asarray(xf, float), xw, xb])
    y = np.concatenate([np.asarray(yf, float), yw, yb])
    kind = np.concatenate([np.full(nf, ph.FLUID), np.full(xw.size, rp.REPULSIVE),
                           np.full(extra_boundary, ph.BOUNDARY)]).astype(np.int8)
    bnx = np.concatenate([np.full(nf, np.nan), nxw, np.full(extra_boundary, np.nan)])
    bny = np.concatenate([np.full(nf, np.nan), nyw, np.full(extra_boundary, np.nan)])
    return x, y, kind, bnx, bny


def run(x, y, kind, bnx, bny, db: float, grid: CellGrid | None = None, period: float = 0.0,
        base: float = 0.0):
    """Sort copies, add the forces to ``ax = ay = base`` and return them in the *input* order,
    with the permutation and the sorted arrays."""
    x, y, kind, bnx, bny = (a.copy() for a in (x, y, kind, bnx, bny))
    if grid is None:
        grid = CellGrid.covering(x.min(), x.max(), y.min(), y.max(), 2.0 * H)
    s = NeighbourSearch(grid, x.size)
    perm = s.sort(x, y, kind, bnx, bny).copy()
    ax = np.full(x.size, base)
    ay = np.full(x.size, base)
    rp.repulsive_forces(x, y, kind, bnx, bny, db, H, C0, period, s.cell_start, grid.xmin,
                        grid.ymin, grid.cell, grid.ncx, grid.ncy, ax, ay)
    out_x = np.empty_like(ax)
    out_y = np.empty_like(ay)
    out_x[perm] = ax
    out_y[perm] = ay
    return out_x, out_y


def fluid_near_line(x0, y0, x1, y1, n: int, seed: int, dmin=-0.02, dmax=3.2 * H):
    """Random points at tangential fraction s in [-0.05, 1.05] and normal offset d in
    [dmin, dmax] [m] (left of the direction) of the segment: in front, behind and beyond 2h."""
    rng = np.random.default_rng(seed)
    s = rng.uniform(-0.05, 1.05, n)
    d = rng.uniform(dmin, dmax, n)
    L = math.hypot(x1 - x0, y1 - y0)
    tx, ty = (x1 - x0) / L, (y1 - y0) / L
    return x0 + s * (x1 - x0) - d * ty, y0 + s * (y1 - y0) + d * tx


def assert_matches(fx, fy, ref) -> None:
    rx, ry, mag = ref
    tol = RTOL * mag
    assert np.all(np.abs(fx - rx) <= tol), np.abs(fx - rx).max()
    assert np.all(np.abs(fy - ry) <= tol), np.abs(fy - ry).max()


# --- brute-force reference ---------------------------------------------------------------------


@pytest.mark.parametrize("case", ["straight", "slanted", "two_sided"])
def test_matches_bruteforce(case: str) -> None:
    """Random fluid in front of / behind / beyond 2h of wall lines, plus BOUNDARY particles
    with NaN normals; the loop equals the pair-matrix reference to RTOL of M_a, many pairs are
    active, and non-FLUID accelerations are left untouched (ax = ay = 7 stay 7 exactly)."""
    if case == "straight":
        segs = [(0.0, 0.0, 0.6, 0.0, +1)]
    elif case == "slanted":
        segs = [(0.0, 0.0, 0.36, 0.48, +1)]  # length 0.6 = 60 db
    else:  # a wall pushing up and, above it, a lid pushing down
        segs = [(0.0, 0.0, 0.6, 0.0, +1), (0.0, 0.09, 0.6, 0.09, -1)]
    walls = [rp.wall_line(a, b, c, d, DB, side) for a, b, c, d, side in segs]
    xs, ys = [], []
    for k, (a, b, c, d, side) in enumerate(segs):
        xf, yf = fluid_near_line(a, b, c, d, 150, seed=k + 1)
        if side < 0:  # fluid on the right of the direction
            xf, yf = fluid_near_line(c, d, a, b, 150, seed=k + 1)
        xs.append(xf)
        ys.append(yf)
    x, y, kind, bnx, bny = build(np.concatenate(xs), np.concatenate(ys), walls,
                                 extra_boundary=20)
    fx, fy = run(x, y, kind, bnx, bny, DB, base=7.0)
    ref = ref_forces(x, y, kind, bnx, bny, DB)
    fluid = kind == ph.FLUID
    assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))
    assert_matches(fx[fluid] - 7.0, fy[fluid] - 7.0, tuple(r[fluid] for r in ref))
    assert np.all(fx[~fluid] == 7.0) and np.all(fy[~fluid] == 7.0)
    assert np.count_nonzero(ref[2][fluid] > 0.0) > 60  # the comparison is not vacuous


def test_matches_bruteforce_periodic() -> None:
    """Periodic x (grid tiling [0, L) with ncx = 8): particles near x = 0 feel the wall
    particles near x = L across the seam (nearest image), as in the reference."""
    ncx = 8
    cell = 2.0 * H
    period = ncx * cell
    grid = CellGrid(0.0, -cell, cell, ncx, 5)
    m = round(period / DB)
    wall = (np.arange(m) * (period / m), np.zeros(m), np.zeros(m), np.ones(m))
    rng = np.random.default_rng(7)
    xf = np.concatenate([rng.uniform(0.0, period, 200), period - np.array([0.2, 0.5, 0.9]) * DB])
    yf = np.concatenate([rng.uniform(-0.01, 2.5 * H, 200), np.array([0.2, 0.5, 0.9]) * H])
    x, y, kind, bnx, bny = build(xf, yf, [wall])
    fx, fy = run(x, y, kind, bnx, bny, period / m, grid=grid, period=period)
    ref = ref_forces(x, y, kind, bnx, bny, period / m, period=period)
    assert_matches(fx, fy, ref)
    # a particle in (L - db, L) shares P with the particle at L - db and the image of x = 0
    seam = (kind == ph.FLUID) & (x > period - DB) & (y > 0.0) & (y < H)
    assert np.any(seam) and np.all(fy[seam] > 0.0)
    # without the periodic image the seam particles would lose their right neighbour's share
    ref_open = ref_forces(x, y, kind, bnx, bny, period / m)
    assert np.any(np.abs(ref_open[1][seam] - ref[1][seam]) > 1e-3 * ref[2][seam])


# --- direction, support, the wall singularity --------------------------------------------------


@pytest.mark.parametrize("seg", [(-0.2, 0.0, 0.2, 0.0), (0.0, 0.0, 0.36, 0.48),
                                 (0.3, 0.4, 0.0, 0.0)])
def test_direction_support_and_bound(seg) -> None:
    """Along n, pushing away from the wall, for 0 < y < 2h; exactly zero for y >= 2h and for a
    particle behind the wall line (y < 0: not pulled further out), and on it (y = 0, exact
    only for the axis-aligned wall: on a slanted line the positions' round-off decides the
    side); finite as y -> 0+, where the floor q >= Q_MIN gives R <= A / sqrt(Q_MIN) = 100 A
    = c0^2 / h."""
    walls = [rp.wall_line(*seg, DB, +1)]
    nx, ny = walls[0][2][0], walls[0][3][0]
    tx, ty = ny, -nx
    xm, ym = 0.5 * (seg[0] + seg[2]), 0.5 * (seg[1] + seg[3])
    d = [1e-12, 1e-6, 0.01 * H, 0.3 * H, H, 1.7 * H, 1.99 * H, 2.0 * H, 2.01 * H, 3.0 * H,
         -1e-9, -1e-6, -0.5 * H]
    d = np.array(d + [1e-300, 0.0, -1e-300] if seg[1] == seg[3] else d)
    xf = xm + 0.3 * DB * tx + d * nx
    yf = ym + 0.3 * DB * ty + d * ny
    x, y, kind, bnx, bny = build(xf, yf, walls)
    fx, fy = run(x, y, kind, bnx, bny, DB)
    fx, fy = fx[: d.size], fy[: d.size]
    assert np.all(np.isfinite(fx)) and np.all(np.isfinite(fy))
    fn = fx * nx + fy * ny
    ft = fx * tx + fy * ty
    front = (d > 0.0) & (d < 2.0 * H)
    assert np.all(fn[front] > 0.0)
    assert np.all(np.abs(ft) <= 1e-12 * np.abs(fn) + 1e-300)  # along n to round-off
    assert np.all(fx[~front] == 0.0) and np.all(fy[~front] == 0.0)
    assert np.all(fn <= C0**2 / H)
    # at y -> 0+ the floor applies: R = A (1 - q) / sqrt(Q_MIN), and sum_k P = 1
    floor = (d > 0.0) & (d < 2.0 * H * rp.Q_MIN)
    assert np.count_nonzero(floor) >= 2
    for k in np.flatnonzero(floor):
        q = d[k] / (2.0 * H)
        np.testing.assert_allclose(fn[k], A * (1.0 - q) / math.sqrt(rp.Q_MIN), rtol=1e-12)
    # above the floor, R(y) = A (1 - q) / sqrt(q) exactly (the partition of unity holds here)
    for k in np.flatnonzero((d >= 0.01 * H) & (d <= H)):
        q = d[k] / (2.0 * H)
        np.testing.assert_allclose(fn[k], A * (1.0 - q) / math.sqrt(q), rtol=1e-12)


# --- smoothing: constant force parallel to the wall --------------------------------------------


@pytest.mark.parametrize("seg", [(0.0, 0.0, 0.6, 0.0), (0.0, 0.0, 0.36, 0.48)])
def test_force_constant_parallel_to_wall(seg) -> None:
    """A particle at fixed y between interior wall particles: sum_k P(x - k db) = 1 exactly
    (cos(pi s/db) + cos(pi (db - s)/db) = 0), so |f| = R(y) to round-off (1e-12; the
    positions carry ~1e-16 m, i.e. 1e-14 of db) over 3 spacings, for y^2 + db^2 < 4h^2. A
    kernel told a spacing 10 % off (1.1 db) ripples by > 1 %: the check can fail."""
    xw, yw, nxw, nyw = rp.wall_line(*seg, DB, +1)
    nx, ny = nxw[0], nyw[0]
    tx, ty = ny, -nx
    s = np.linspace(0.0, 3.0 * DB, 61)
    for yd in (0.05 * H, 0.5 * H, H, 1.5 * H, 1.9 * H):
        assert yd**2 + DB**2 < 4.0 * H**2
        x0, y0 = xw[30], yw[30]  # interior wall particle
        xf = x0 + s * tx + yd * nx
        yf = y0 + s * ty + yd * ny
        x, y, kind, bnx, bny = build(xf, yf, [(xw, yw, nxw, nyw)])
        fx, fy = run(x, y, kind, bnx, bny, DB)
        fx, fy = fx[: s.size], fy[: s.size]
        q = yd / (2.0 * H)
        r = A * (1.0 - q) / math.sqrt(q)
        np.testing.assert_allclose(fx * nx + fy * ny, r, rtol=1e-12, atol=0.0)
        np.testing.assert_allclose(fx * tx + fy * ty, 0.0, atol=1e-12 * r)
        gx, gy = run(x, y, kind, bnx, bny, 1.1 * DB)
        g = (gx * nx + gy * ny)[: s.size]
        assert (g.max() - g.min()) / g.mean() > 1e-2


def test_partition_of_unity_direct() -> None:
    """sum_k P(x - k db) = 1 to round-off at arbitrary x (the scalar P of the kernel)."""
    rng = np.random.default_rng(5)
    for xv in rng.uniform(-3.0, 3.0, 50) * DB:
        tot = sum(rp.wall_p(xv - k * DB, DB) for k in range(-6, 7))
        assert abs(tot - 1.0) <= 1e-13


# --- wall_line ---------------------------------------------------------------------------------


@pytest.mark.parametrize("seg, db", [((0.0, 0.0, 1.0, 0.0), 0.1), ((0.1, 0.2, 0.47, -0.3), 0.03),
                                     ((2.0, 1.0, 2.0, 0.0), 0.07), ((0.0, 0.0, 0.05, 0.0), 1.0)])
def test_wall_line_geometry(seg, db: float) -> None:
    """End points exact, equal spacing L/m <= db with the fewest pieces m (L/(m-1) > db), unit
    normals perpendicular to the segment, to its left for +1 and to its right for -1."""
    x0, y0, x1, y1 = seg
    L = math.hypot(x1 - x0, y1 - y0)
    xs, ys, nx, ny = rp.wall_line(x0, y0, x1, y1, db)
    m = xs.size - 1
    assert (xs[0], ys[0], xs[-1], ys[-1]) == (x0, y0, x1, y1)
    gaps = np.hypot(np.diff(xs), np.diff(ys))
    np.testing.assert_allclose(gaps, L / m, rtol=1e-12)
    assert L / m <= db * (1.0 + 1e-9)
    assert m == 1 or L / (m - 1) > db
    np.testing.assert_allclose(np.hypot(nx, ny), 1.0, rtol=1e-15)
    tx, ty = (x1 - x0) / L, (y1 - y0) / L
    np.testing.assert_allclose(nx * tx + ny * ty, 0.0, atol=1e-15)
    np.testing.assert_allclose(tx * ny - ty * nx, 1.0, rtol=1e-15)  # left: +90 deg
    xs2, ys2, nx2, ny2 = rp.wall_line(x0, y0, x1, y1, db, normal_side=-1)
    np.testing.assert_array_equal(xs2, xs)
    np.testing.assert_array_equal(ys2, ys)
    np.testing.assert_array_equal(nx2, -nx)
    np.testing.assert_array_equal(ny2, -ny)


def test_wall_line_conventions_and_errors() -> None:
    """A bottom drawn left to right pushes up; an exact multiple of db gets no extra particle;
    bad input raises InputError; REPULSIVE is the kind sph.engine.physics skips."""
    xs, ys, nx, ny = rp.wall_line(0.0, 0.0, 1.0, 0.0, 0.1)
    assert xs.size == 11 and np.all(nx == 0.0) and np.all(ny == 1.0)
    assert rp.wall_line(0.0, 0.0, 0.3, 0.0, 0.1)[0].size == 4  # 0.3/0.1 = 2.9999999999999996
    assert rp.REPULSIVE == 2 and getattr(ph, "REPULSIVE", 2) == rp.REPULSIVE
    for args, kw in [((0.0, 0.0, 1.0, 0.0, 0.0), {}), ((0.0, 0.0, 1.0, 0.0, -0.1), {}),
                     ((0.0, 0.0, 0.0, 0.0, 0.1), {}), ((0.0, math.nan, 1.0, 0.0, 0.1), {}),
                     ((0.0, 0.0, 1.0, 0.0, math.inf), {}),
                     ((0.0, 0.0, 1.0, 0.0, 0.1), {"normal_side": 0}),
                     ((0.0, 0.0, 1.0, 0.0, 0.1), {"normal_side": True})]:
        with pytest.raises(InputError):
            rp.wall_line(*args, **kw)


# --- wall_polyline, offset_polyline ------------------------------------------------------------

# a flat approach, a 45-degree V (the triangular corrugation) and a flat tail [m]
V_BED = np.array([[0.0, 0.0], [0.3, 0.0], [0.336, -0.036], [0.372, 0.0], [0.6, 0.0]])


def test_wall_polyline_one_spacing_with_segment_normals_away_from_corners() -> None:
    """Arc-length samples at L/m <= db (ends exact, the fewest pieces); each normal is the
    segment's where the particle's arc lies on one segment, a unit blend within half a
    spacing of a corner. A straight polyline with collinear vertices gives wall_line's
    particles, so P(x) still sums to one along it."""
    x, y, nx, ny, sp = rp.wall_polyline(V_BED, DB)
    seg = np.hypot(*np.diff(V_BED, axis=0).T)
    total = float(seg.sum())
    m = x.size - 1
    assert sp == pytest.approx(total / m, rel=1e-15) and sp <= DB and total / (m - 1) > DB
    assert (x[0], y[0], x[-1], y[-1]) == (0.0, 0.0, 0.6, 0.0)
    np.testing.assert_allclose(np.hypot(nx, ny), 1.0, rtol=1e-15)
    s = np.arange(m + 1) * sp
    corners = np.cumsum(seg)[:-1]
    far = np.min(np.abs(s[:, None] - corners[None, :]), axis=1) >= 0.5 * sp
    flank = far & (x > 0.3) & (x < 0.336)
    np.testing.assert_allclose(nx[flank], math.sqrt(0.5), rtol=1e-12)  # down-slope: (1, 1)
    np.testing.assert_allclose(ny[flank], math.sqrt(0.5), rtol=1e-12)
    flat = far & ((x < 0.3) | (x > 0.372))
    assert np.all(nx[flat] == 0.0) and np.all(ny[flat] == 1.0)
    assert np.any(~far) and np.all(ny[~far] > math.sqrt(0.5) - 1e-12)  # blends of the two
    # the arc-length gaps are sp; a chord across a corner is shorter
    gaps = np.hypot(np.diff(x), np.diff(y))
    assert np.all(gaps <= sp * (1 + 1e-12)) and np.median(gaps) == pytest.approx(sp)
    straight = np.array([[0.0, 0.0], [0.21, 0.0], [0.6, 0.0]])
    xa, ya, nxa, nya, spa = rp.wall_polyline(straight, DB)
    xb, yb, nxb, nyb = rp.wall_line(0.0, 0.0, 0.6, 0.0, DB)
    np.testing.assert_allclose(xa, xb, rtol=0, atol=1e-15)
    assert spa == pytest.approx(float(np.diff(xb)[0]), rel=1e-12)
    np.testing.assert_array_equal(nya, nyb)


def test_offset_polyline_keeps_each_segment_a_distance_behind_its_face() -> None:
    """Every moved segment lies `d` behind its own face (its mid-point is d from the face's
    line, on the side away from the normal); interior vertices are mitre points, so a
    90-degree corner moves by d sqrt(2); bad input raises."""
    d = 0.013
    moved = rp.offset_polyline(V_BED, d)
    for a, b, a2, b2 in zip(V_BED[:-1], V_BED[1:], moved[:-1], moved[1:], strict=True):
        t = (b - a) / np.hypot(*(b - a))
        n = np.array([-t[1], t[0]])
        mid = 0.5 * (a2 + b2)
        assert float(np.dot(mid - a, n)) == pytest.approx(-d, rel=1e-12)
        e = b2 - a2
        assert e[0] * t[1] - e[1] * t[0] == pytest.approx(0.0, abs=1e-15)  # parallel
    box = np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]])  # a side wall meeting the floor
    got = rp.offset_polyline(box, d)
    np.testing.assert_allclose(got[1], [-d, -d], rtol=1e-12)
    assert np.hypot(*(got[1] - box[1])) == pytest.approx(d * math.sqrt(2.0))
    with pytest.raises(InputError):
        rp.offset_polyline(np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0]]), d)
    with pytest.raises(InputError):
        rp.offset_polyline(np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]), d)
    with pytest.raises(InputError):
        rp.wall_polyline(V_BED, 0.0)


# --- NUMBA_DISABLE_JIT -------------------------------------------------------------------------

_JIT_SCRIPT = r"""
import json
import numba
import numpy as np
from sph.engine import physics as ph
from sph.engine import repulsive as rp
from sph.engine.neighbours import CellGrid, NeighbourSearch

def case():
    rng = np.random.default_rng(11)
    h, db, c0 = 0.026, 0.01, 20.0
    xw, yw, nxw, nyw = rp.wall_line(0.0, 0.0, 0.3, 0.12, db, +1)
    nf = 120
    s = rng.uniform(-0.05, 1.05, nf)
    d = rng.uniform(-0.01, 0.07, nf)
    t = np.array([0.3, 0.12]) / np.hypot(0.3, 0.12)
    x = np.concatenate([s * 0.3 - d * t[1], xw])
    y = np.concatenate([s * 0.12 + d * t[0], yw])
    kind = np.concatenate([np.full(nf, ph.FLUID), np.full(xw.size, rp.REPULSIVE)])
    kind = kind.astype(np.int8)
    bnx = np.concatenate([np.zeros(nf), nxw])
    bny = np.concatenate([np.zeros(nf), nyw])
    grid = CellGrid.covering(x.min(), x.max(), y.min(), y.max(), 2.0 * h)
    srch = NeighbourSearch(grid, x.size)
    srch.sort(x, y, kind, bnx, bny)
    ax = np.zeros(x.size)
    ay = np.full(x.size, -9.81)
    rp.repulsive_forces(x, y, kind, bnx, bny, db, h, c0, 0.0, srch.cell_start, grid.xmin,
                        grid.ymin, grid.cell, grid.ncx, grid.ncy, ax, ay)
    return {"ax": ax.tolist(), "ay": ay.tolist(), "disabled": bool(numba.config.DISABLE_JIT)}

if __name__ == "__main__":
    print(json.dumps(case()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernel")
def test_disable_jit_matches(plain_and_jit) -> None:
    """The same slanted-wall case as plain Python (NUMBA_DISABLE_JIT=1) and compiled. Same
    operations in the same order (no fast-math), so ~1 ulp agreement is expected; 1e-12 of the
    largest |a| is >= 1e3 above that and far below a real difference (O(1e-2) or more)."""
    plain, jit = plain_and_jit(_JIT_SCRIPT, "case")
    assert plain["disabled"] and not jit["disabled"]
    for k in ("ax", "ay"):
        a, b = np.asarray(plain[k]), np.asarray(jit[k])
        scale = np.abs(b).max()
        assert scale > 0.0, k
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * scale, err_msg=k)
    assert np.count_nonzero(np.asarray(jit["ax"]) != 0.0) > 20
