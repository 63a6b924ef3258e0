"""Wall pressure extrapolated from the fluid (Adami et al. 2012): brute force and hydrostatics."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from sph.engine.kernel import WENDLAND_C2
from sph.engine.neighbours import CellGrid, NeighbourSearch
from sph.engine.physics import BOUNDARY, FLUID, GAMMA, INACTIVE, INFLOW
from sph.engine.wall_pressure import extrapolate_wall_pressure
from tests.unit.sph_reference import ref_w

H = 0.026
RHO0 = 1000.0
B = 40.0**2 * RHO0 / GAMMA
G = (0.0, -9.81)


def _run(x, y, rho, p, kind):
    """Sort copies by cell, run the kernel, return (p_wall, rho_wall) in input order."""
    xs, ys, rs, ps, ks = (np.array(a) for a in (x, y, rho, p, kind))
    g = CellGrid.covering(xs.min() - 2 * H, xs.max() + 2 * H, ys.min() - 2 * H,
                          ys.max() + 2 * H, 2.0 * H)
    ns = NeighbourSearch(g, xs.size)
    perm = ns.sort(xs, ys, rs, ps, ks).copy()
    pw = np.full(xs.size, np.nan)
    rw = np.full(xs.size, np.nan)
    extrapolate_wall_pressure(xs, ys, rs, ps, ks, H, WENDLAND_C2, G[0], G[1], RHO0, B, 0.0,
                              ns.cell_start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy, pw, rw)
    out = []
    for a in (pw, rw):
        b = np.empty_like(a)
        b[perm] = a
        out.append(b)
    return out


def _reference(x, y, rho, p, kind):
    """eq. 27 of Adami et al. (2012) by brute force over all pairs."""
    pw = np.full(x.size, np.nan)
    water = np.isin(kind, (FLUID, INFLOW, 4))
    for i in np.flatnonzero(kind == BOUNDARY):
        rx = x[i] - x[water]
        ry = y[i] - y[water]
        w = ref_w(WENDLAND_C2, np.hypot(rx, ry), H)
        sw = w.sum()
        val = (np.sum(p[water] * w) + np.sum(rho[water] * (G[0] * rx + G[1] * ry) * w)) / sw \
            if sw > 0 else 0.0
        pw[i] = max(val, 0.0)
    return pw


def test_matches_brute_force():
    rng = np.random.default_rng(3)
    n = 200
    x = rng.uniform(0.0, 0.2, n)
    y = rng.uniform(-0.03, 0.15, n)
    kind = np.where(y < 0.0, BOUNDARY, FLUID).astype(np.int8)
    kind[rng.uniform(size=n) < 0.05] = INACTIVE  # ignored as neighbours
    kind[(kind == FLUID) & (rng.uniform(size=n) < 0.1)] = INFLOW  # water too
    rho = RHO0 * (1 + 0.01 * rng.standard_normal(n))
    p = B * ((rho / RHO0) ** GAMMA - 1.0)
    pw, rw = _run(x, y, rho, p, kind)
    ref = _reference(x, y, rho, p, kind)
    wall = kind == BOUNDARY
    np.testing.assert_allclose(pw[wall], ref[wall], rtol=1e-12, atol=1e-9)
    # density from the Tait equation of state of that pressure
    np.testing.assert_allclose(rw[wall], RHO0 * (1 + pw[wall] / B) ** (1 / GAMMA), rtol=1e-14)
    assert np.all(np.isnan(pw[~wall]))  # other particles untouched


def test_hydrostatic_column_gives_hydrostatic_wall_pressure():
    """Fluid at rest with p = rho0 g (H - y) over a wall row below it: the Shepard average of
    a linear field plus the hydrostatic correction is exact for the linear part, so the wall
    gets rho0 g (H - y_w) to the density variation's share (p/B ~ 2e-3: 0.2 %)."""
    dx = H / 1.3
    xs = (np.arange(20) + 0.5) * dx
    ys = (np.arange(12) + 0.5) * dx
    xx, yy = (a.ravel() for a in np.meshgrid(xs, ys))
    depth = 12 * dx
    p = RHO0 * 9.81 * (depth - yy)
    rho = RHO0 * (1 + p / B) ** (1 / GAMMA)
    wx = xs
    wy = np.full(wx.size, -0.5 * dx)
    x = np.concatenate([xx, wx])
    y = np.concatenate([yy, wy])
    kind = np.concatenate([np.full(xx.size, FLUID), np.full(wx.size, BOUNDARY)]).astype(np.int8)
    pw, _ = _run(x, y, np.concatenate([rho, np.full(wx.size, RHO0)]),
                 np.concatenate([p, np.zeros(wx.size)]), kind)
    inner = slice(xx.size + 3, x.size - 3)  # away from the column's side edges
    exact = RHO0 * 9.81 * (depth + 0.5 * dx)
    np.testing.assert_allclose(pw[inner], exact, rtol=3e-3)


def test_lonely_wall_particle_gets_zero_pressure():
    x = np.array([0.0, 1.0])
    y = np.array([0.0, 1.0])
    kind = np.array([BOUNDARY, FLUID], np.int8)
    pw, rw = _run(x, y, np.full(2, RHO0), np.array([0.0, 500.0]), kind)
    assert pw[0] == 0.0 and rw[0] == RHO0


_SCRIPT = """
import json
import numpy as np
from sph.engine import wall_pressure as wp
from sph.engine.neighbours import CellGrid, NeighbourSearch
rng = np.random.default_rng(1)
n = 80
x = rng.uniform(0, 0.15, n); y = rng.uniform(-0.03, 0.1, n)
kind = np.where(y < 0, 1, 0).astype(np.int8)
rho = 1000 * (1 + 0.01 * rng.standard_normal(n)); p = 228571.4 * ((rho / 1000) ** 7 - 1)
h = 0.026
g = CellGrid.covering(-0.1, 0.3, -0.1, 0.2, 2 * h)
ns = NeighbourSearch(g, n); ns.sort(x, y, rho, p, kind)
pw = np.zeros(n); rw = np.zeros(n)
wp.extrapolate_wall_pressure(x, y, rho, p, kind, h, 0, 0.0, -9.81, 1000.0, 228571.4, 0.0,
                             ns.cell_start, g.xmin, g.ymin, g.cell, g.ncx, g.ncy, pw, rw)
def cases():
    return {"kernel": type(wp.extrapolate_wall_pressure).__name__, "pw": pw.tolist()}
if __name__ == "__main__":
    print(json.dumps(cases()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernel")
def test_disable_jit_gives_same_results(plain_and_jit):
    plain, jit = plain_and_jit(_SCRIPT, "cases")
    assert plain["kernel"] == "function" and jit["kernel"] != "function"
    np.testing.assert_allclose(plain["pw"], jit["pw"], rtol=1e-12, atol=1e-9)
