"""Brute-force NumPy checks of the cell-linked-list neighbour search :mod:`sph.engine.neighbours`.

References. Neighbour counts come from an O(n^2) NumPy distance matrix (n <= 2000) that
evaluates ``dx*dx + dy*dy < radius*radius`` with ``dx = x_i - x_j``: the same IEEE operations, in
the same order, as :func:`sph.engine.neighbours.neighbour_counts` (compiled without fast-math), so
the counts must agree *exactly*, pairs at exactly the radius included (both sides exclude them).
Cells come from ``floor((x - xmin) / cell)`` clipped to the grid, the formula the docstrings
define, so they too must agree exactly; the geometric containment check allows a few ulp of the
grid extent for the rounding of that formula (see :func:`test_bin_particles_invariants`).

Round-off caveat (module docstring of :mod:`sph.engine.neighbours`): with ``radius == k cell`` a
pair closer than the radius by ~1e-15 relative can be binned two cells apart. The random-input
property test therefore keeps ``radius`` away from whole multiples of ``cell`` by 1e-9;
``radius == cell`` is tested on lattices, where exact-radius pairs are the point of the test.
"""

from __future__ import annotations

from pathlib import Path

import numba
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from reference.errors import InputError
from sph.engine import neighbours as nb
from sph.engine.neighbours import CellGrid, NeighbourSearch

ROOT = Path(__file__).resolve().parents[2]
EPS = float(np.finfo(np.float64).eps)
SENTINEL = -7  # value put in outputs a kernel must overwrite


# --- references --------------------------------------------------------------------------------


def brute_counts(x: np.ndarray, y: np.ndarray, radius: float) -> np.ndarray:
    """Neighbours j != i with |r_i - r_j| < radius, from the full distance matrix."""
    dx = x[:, None] - x[None, :]
    dy = y[:, None] - y[None, :]
    near = dx * dx + dy * dy < radius * radius
    np.fill_diagonal(near, False)
    return near.sum(axis=1)


def ref_cells(x: np.ndarray, y: np.ndarray, g: CellGrid) -> tuple[np.ndarray, np.ndarray]:
    """Clamped cell coordinates (cx, cy) by the documented formula."""
    cx = np.clip(np.floor((x - g.xmin) / g.cell), 0, g.ncx - 1).astype(np.int64)
    cy = np.clip(np.floor((y - g.ymin) / g.cell), 0, g.ncy - 1).astype(np.int64)
    return cx, cy


def search_counts(x: np.ndarray, y: np.ndarray, radius: float,
                  g: CellGrid) -> tuple[np.ndarray, np.ndarray]:
    """Sort copies of x, y and count neighbours; returns (counts in sorted order, permutation)."""
    xs, ys = x.copy(), y.copy()
    ns = NeighbourSearch(g, x.size)
    perm = ns.sort(xs, ys).copy()
    np.testing.assert_array_equal(xs, x[perm])
    np.testing.assert_array_equal(ys, y[perm])
    return ns.neighbour_counts(xs, ys, radius), perm


def assert_counts_match(x: np.ndarray, y: np.ndarray, radius: float, g: CellGrid) -> np.ndarray:
    counts, perm = search_counts(x, y, radius, g)
    ref = brute_counts(x, y, radius)
    np.testing.assert_array_equal(counts, ref[perm])
    return ref


# --- neighbour counts against brute force ------------------------------------------------------


# cell = radius (reach 1), a wider cell, the solver's cell = radius / 2 (reach 2) and a finer
# one (reach 4: ceil(1 / 0.3))
@pytest.mark.parametrize("cell_factor", [1.0, 1.7, 0.5, 0.3])
def test_counts_uniform(cell_factor: float) -> None:
    rng = np.random.default_rng(1)
    n, radius = 1500, 0.05
    x, y = rng.uniform(0.0, 1.0, n), rng.uniform(-0.5, 0.3, n)
    g = CellGrid.covering(0.0, 1.0, -0.5, 0.3, radius * cell_factor)
    ref = assert_counts_match(x, y, radius, g)
    # the set is not trivial: n pi r^2 / area = 14.7 neighbours on average, less near the edges
    assert 12.0 < ref.mean() < 15.0


def test_counts_clustered() -> None:
    """Dense blobs (tens of particles per cell) next to near-empty cells."""
    rng = np.random.default_rng(2)
    centres = np.array([[0.2, 0.3], [0.7, 0.7], [0.72, 0.2]])
    pts = np.concatenate([c + 0.02 * rng.standard_normal((600, 2)) for c in centres]
                         + [rng.uniform(0.0, 1.0, (200, 2))])
    x, y = pts[:, 0].copy(), pts[:, 1].copy()
    radius = 0.03
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, radius)
    ref = assert_counts_match(x, y, radius, g)
    assert ref.max() > 100


@pytest.mark.parametrize("cell", [0.1, 0.125, 0.3])
def test_counts_on_cell_edges(cell: float) -> None:
    """Lattice of spacing cell/2 with radius = cell: half the particles lie on cell edges and
    every axis pair two spacings apart is at (about, for cell = 0.1; exactly, for 0.125) the
    radius. The interior count of a square lattice with r < 2 spacings is 8 (the 3x3 block).
    """
    k = np.arange(21)
    gx, gy = np.meshgrid(k * (cell / 2), k * (cell / 2))
    x, y = gx.ravel(), gy.ravel()
    g = CellGrid.covering(0.0, float(x.max()), 0.0, float(y.max()), cell)
    assert np.count_nonzero((x - g.xmin) / cell == np.floor((x - g.xmin) / cell)) > x.size // 3
    ref = assert_counts_match(x, y, cell, g)
    interior = (k[:, None] > 1) & (k[:, None] < 19) & (k[None, :] > 1) & (k[None, :] < 19)
    if cell == 0.125:  # exact arithmetic: the (2, 0) pairs sit exactly on the radius
        assert np.all(ref[interior.ravel()] == 8)


def test_exact_radius_excluded() -> None:
    """Distance exactly = radius is not a neighbour (strict <); one ulp closer is."""
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.5)
    x = np.array([0.25, 0.75, 0.25])
    y = np.array([0.25, 0.25, 0.75])
    counts, _ = search_counts(x, y, 0.5, g)
    np.testing.assert_array_equal(counts, [0, 0, 0])
    x[1] = np.nextafter(0.75, 0.0)
    counts, perm = search_counts(x, y, 0.5, g)
    np.testing.assert_array_equal(counts, np.array([1, 1, 0])[perm])


@settings(max_examples=60, deadline=None)
@given(
    pts=st.lists(st.tuples(st.floats(-0.6, 1.6), st.floats(-0.6, 1.6)), min_size=1,
                 max_size=150),
    cell=st.floats(0.05, 0.6),
    frac=st.floats(0.01, 2.5),
)
def test_counts_property(pts: list[tuple[float, float]], cell: float, frac: float) -> None:
    """Arbitrary small sets, partly outside the grid (clamped), any radius up to 2.5 cells."""
    assume(abs(frac - round(frac)) > 1e-9)  # radius = k cell: the round-off caveat above
    xy = np.array(pts, dtype=np.float64)
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, cell)
    assert_counts_match(xy[:, 0].copy(), xy[:, 1].copy(), cell * frac, g)


def test_counts_outside_grid_clamped_and_found() -> None:
    """Clusters beyond the one-cell margin (and a few far-off particles) are clamped into
    border cells and still find exactly their neighbours, and nothing spurious."""
    rng = np.random.default_rng(3)
    radius = 0.1
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, radius)  # grid spans [-0.1, 1.1)^2
    parts = [
        rng.uniform(0.0, 1.0, (400, 2)),
        np.array([-0.5, 0.5]) + 0.03 * rng.standard_normal((40, 2)),  # left of the grid
        np.array([2.0, 2.0]) + 0.03 * rng.standard_normal((40, 2)),  # beyond a corner
        np.array([0.5, -3.0]) + 0.03 * rng.standard_normal((40, 2)),  # below
        np.array([[1e6, 0.5], [-1e6, 0.5], [0.5, 1e150], [-1e150, -1e150]]),
        np.array([[-0.11, 0.2], [-0.05, 0.2], [-0.2, 0.2]]),  # straddling the grid edge
    ]
    pts = np.concatenate(parts)
    x, y = pts[:, 0].copy(), pts[:, 1].copy()
    ref = assert_counts_match(x, y, radius, g)
    cx, cy = ref_cells(x, y, g)
    assert np.all(cx[x < g.xmin] == 0) and np.all(cx[x >= g.xmin + g.ncx * g.cell] == g.ncx - 1)
    assert np.all(cy[y < g.ymin] == 0) and np.all(cy[y >= g.ymin + g.ncy * g.cell] == g.ncy - 1)
    assert ref[400:440].min() > 0 and ref[-3] == 2  # the outside particles do have neighbours


def test_counts_one_thread_equals_parallel() -> None:
    rng = np.random.default_rng(4)
    x, y = rng.uniform(0.0, 1.0, 3000), rng.uniform(0.0, 1.0, 3000)
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.04)
    ns = NeighbourSearch(g, x.size)
    ns.sort(x, y)
    many = ns.neighbour_counts(x, y, 0.04)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = ns.neighbour_counts(x, y, 0.04)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(one, many)


# --- binning -----------------------------------------------------------------------------------


def test_cell_index_scalars() -> None:
    args = (0.0, -1.0, 0.5, 4, 3)  # xmin, ymin, cell, ncx, ncy: x in [0, 2), y in [-1, 0.5)
    assert nb.cell_index(0.0, -1.0, *args) == 0
    assert nb.cell_index(0.74, -0.2, *args) == 1 + 4 * 1
    assert nb.cell_index(1.99, 0.49, *args) == 3 + 4 * 2
    assert nb.cell_index(-5.0, 100.0, *args) == 0 + 4 * 2  # clamped
    assert nb.cell_index(2.0, -1.0 - 1e-12, *args) == 3  # upper edge is outside -> clamped
    assert nb.cell_index(np.inf, -np.inf, *args) == 3
    assert nb.cell_index(np.nan, np.nan, *args) == 0  # never an out-of-range index
    assert nb.cell_coords(1.2, 0.1, *args) == (2, 2)


def test_bin_particles_invariants() -> None:
    rng = np.random.default_rng(5)
    g = CellGrid.covering(-1.0, 2.0, 0.0, 1.0, 0.07)
    n = 3000
    # uniform, plus duplicates of existing points (ties inside a cell), plus outside points
    x = np.concatenate([rng.uniform(-1.0, 2.0, n - 300), np.full(100, 0.5),
                        rng.uniform(-3.0, 4.0, 200)])
    y = np.concatenate([rng.uniform(0.0, 1.0, n - 300), np.full(100, 0.25),
                        rng.uniform(-2.0, 3.0, 200)])
    cell_of = np.full(n, SENTINEL, np.int64)
    counts = np.full(g.ncell, SENTINEL, np.int64)
    cell_start = np.full(g.ncell + 1, SENTINEL, np.int64)
    order = np.full(n, SENTINEL, np.int64)
    nb.bin_particles(x, y, g.xmin, g.ymin, g.cell, g.ncx, g.ncy, cell_of, counts, cell_start,
                     order)
    cx, cy = ref_cells(x, y, g)
    np.testing.assert_array_equal(cell_of, cx + g.ncx * cy)
    assert counts.sum() == n and counts.min() >= 0
    assert cell_start[0] == 0 and cell_start[-1] == n
    np.testing.assert_array_equal(np.diff(cell_start), counts)  # prefix sums, so monotone
    np.testing.assert_array_equal(np.sort(order), np.arange(n))  # a permutation
    # stable counting sort == NumPy's stable argsort by cell (ascending index within a cell)
    np.testing.assert_array_equal(order, np.argsort(cell_of, kind="stable"))
    for c in (int(cell_of[0]), int(cell_of[n - 150]), int(cell_of[n - 250])):
        members = order[cell_start[c]:cell_start[c + 1]]
        assert members.size > 0 and np.all(cell_of[members] == c)
        assert np.all(np.diff(members) > 0)
    # geometric containment of the particles inside the grid. floor((x - xmin)/cell) carries
    # two roundings (~1 ulp each of a value <= ncx), so a particle within ~2 ulp of the grid
    # extent of an edge may be on either side: tol = 4 eps * extent covers it
    inside = ((x >= g.xmin) & (x < g.xmin + g.ncx * g.cell) & (y >= g.ymin)
              & (y < g.ymin + g.ncy * g.cell))
    tol = 4.0 * EPS * max(abs(g.xmin), abs(g.xmin + g.ncx * g.cell), abs(g.ymin),
                          abs(g.ymin + g.ncy * g.cell))
    kx, ky = cell_of % g.ncx, cell_of // g.ncx
    assert np.all(x[inside] >= g.xmin + kx[inside] * g.cell - tol)
    assert np.all(x[inside] < g.xmin + (kx[inside] + 1) * g.cell + tol)
    assert np.all(y[inside] >= g.ymin + ky[inside] * g.cell - tol)
    assert np.all(y[inside] < g.ymin + (ky[inside] + 1) * g.cell + tol)
    assert np.all(kx[x < g.xmin] == 0) and np.all(ky[y >= g.ymin + g.ncy * g.cell] == g.ncy - 1)


def test_covering_grid_geometry() -> None:
    g = CellGrid.covering(0.0, 1.0, 2.0, 2.45, 0.1)
    assert (g.xmin, g.ymin, g.cell) == (-0.1, 1.9, 0.1)
    assert (g.ncx, g.ncy) == (13, 7)  # floor(L/cell) + 1 cells, plus one margin a side
    # the box and a margin of (almost) one cell on each side are inside the grid
    assert g.xmin + g.ncx * g.cell > 1.0 + 0.1 - 1e-12
    assert g.ymin + g.ncy * g.cell > 2.45 + 0.05
    assert CellGrid.covering(0.0, 0.0, 0.0, 0.0, 1.0).ncell == 9


# --- sort --------------------------------------------------------------------------------------


def test_sort_permutes_all_arrays_consistently() -> None:
    rng = np.random.default_rng(6)
    n = 2000
    x0, y0 = rng.uniform(0.0, 3.0, n), rng.uniform(0.0, 1.0, n)
    vel0 = rng.standard_normal((n, 2))
    g = CellGrid.covering(0.0, 3.0, 0.0, 1.0, 0.05)
    ns = NeighbourSearch(g, n + 10)
    x, y, vel = x0.copy(), y0.copy(), vel0.copy()
    ids = np.arange(n, dtype=np.int32)
    x32 = x0.astype(np.float32)
    flag = x0 > 1.5
    perm = ns.sort(x, y, ids, x32, flag, vel[:, 0], vel[:, 1]).copy()
    np.testing.assert_array_equal(np.sort(perm), np.arange(n))
    np.testing.assert_array_equal(ids, perm)
    for got, orig in ((x, x0), (y, y0), (x32, x0.astype(np.float32)), (flag, x0 > 1.5),
                      (vel, vel0)):
        np.testing.assert_array_equal(got, orig[perm])
    assert ids.dtype == np.int32 and flag.dtype == np.bool_  # permuted in place, not replaced
    # sorted by cell, and cell_start describes the sorted arrays
    cx, cy = ref_cells(x, y, g)
    c = cx + g.ncx * cy
    assert np.all(np.diff(c) >= 0)
    np.testing.assert_array_equal(ns.cell_start, np.searchsorted(c, np.arange(g.ncell + 1)))
    assert ns.n == n
    # stability: sorting sorted arrays is the identity and leaves them unchanged
    x1 = x.copy()
    np.testing.assert_array_equal(ns.sort(x, y, ids), np.arange(n))
    np.testing.assert_array_equal(x, x1)
    np.testing.assert_array_equal(ids, perm)


def test_sort_reuse_with_fewer_particles() -> None:
    """The same search serves a changing particle count (n <= n_max) without stale data."""
    rng = np.random.default_rng(7)
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.06)
    ns = NeighbourSearch(g, 1200)
    for n in (1200, 500, 1):
        x, y = rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 1.0, n)
        ref = brute_counts(x, y, 0.06)
        perm = ns.sort(x, y)
        assert perm.shape == (n,) and ns.cell_start[-1] == n
        np.testing.assert_array_equal(ns.neighbour_counts(x, y, 0.06), ref[perm])


# --- validation --------------------------------------------------------------------------------


@pytest.mark.parametrize("cell", [0.0, -0.1, np.nan, np.inf])
def test_bad_cell_size(cell: float) -> None:
    with pytest.raises(InputError, match="cell"):
        CellGrid.covering(0.0, 1.0, 0.0, 1.0, cell)
    with pytest.raises(InputError, match="cell"):
        CellGrid(0.0, 0.0, cell, 10, 10)


@pytest.mark.parametrize(("bounds", "what"), [
    ((np.nan, 1.0, 0.0, 1.0), "xmin"),
    ((0.0, np.inf, 0.0, 1.0), "xmax"),
    ((0.0, 1.0, 1.0, 0.0), "swap"),
    ((0.0, 1e6, 0.0, 1e6), "cells exceed"),
])
def test_bad_grid_bounds(bounds: tuple[float, float, float, float], what: str) -> None:
    with pytest.raises(InputError, match=what):
        CellGrid.covering(*bounds, 1e-3 if what == "cells exceed" else 0.1)


def test_bad_grid_and_search_sizes() -> None:
    with pytest.raises(InputError, match="ncx"):
        CellGrid(0.0, 0.0, 0.1, 0, 10)
    with pytest.raises(InputError, match="ncy"):
        CellGrid(0.0, 0.0, 0.1, 10, 2.5)
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.1)
    with pytest.raises(InputError, match="n_max"):
        NeighbourSearch(g, 0)
    ns = NeighbourSearch(g, 5)
    with pytest.raises(InputError, match="n_max"):
        ns.sort(np.zeros(6), np.zeros(6))


@pytest.mark.parametrize("radius", [0.0, -0.05, np.nan, np.inf])
def test_bad_radius(radius: float) -> None:
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.1)
    ns = NeighbourSearch(g, 10)
    x, y = np.linspace(0.0, 1.0, 10), np.linspace(0.0, 1.0, 10)
    ns.sort(x, y)
    with pytest.raises(InputError, match="radius"):
        ns.neighbour_counts(x, y, radius)
    assert ns.neighbour_counts(x, y, 0.1).shape == (10,)  # = cell is allowed


@pytest.mark.parametrize(("bad", "value", "coord"), [(7, np.nan, "x"), (3, np.inf, "y"),
                                                      (0, -np.inf, "x")])
def test_nonfinite_position_names_particle(bad: int, value: float, coord: str) -> None:
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.1)
    ns = NeighbourSearch(g, 20)
    rng = np.random.default_rng(8)
    x, y = rng.uniform(0.0, 1.0, 20), rng.uniform(0.0, 1.0, 20)
    (x if coord == "x" else y)[bad] = value
    (x if coord == "x" else y)[bad + 5] = np.nan  # a later one: the first is named
    x0, y0 = x.copy(), y.copy()
    with pytest.raises(InputError, match=rf"particle {bad} has a non-finite position"):
        ns.sort(x, y)
    np.testing.assert_array_equal(x, x0)  # nothing was permuted
    np.testing.assert_array_equal(y, y0)
    assert nb.first_nonfinite(x0, y0) == bad
    assert nb.first_nonfinite(np.zeros(4), np.ones(4)) == -1


def test_bad_arrays() -> None:
    g = CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.1)
    ns = NeighbourSearch(g, 10)
    x, y = np.linspace(0.0, 1.0, 10), np.linspace(0.0, 1.0, 10)
    with pytest.raises(InputError, match="x has 10 particles but y has 9"):
        ns.sort(x, y[:9])
    with pytest.raises(InputError, match="float64"):
        ns.sort(x.astype(np.float32), y)
    with pytest.raises(InputError, match="extra array 1"):
        ns.sort(x, y, np.zeros(10), np.zeros(9))
    with pytest.raises(InputError, match="extra array 0"):
        ns.sort(x, y, np.zeros((10, 2)))
    with pytest.raises(InputError, match="object"):
        ns.sort(x, y, np.empty(10, dtype=object))
    ro = np.zeros(10)
    ro.flags.writeable = False
    with pytest.raises(InputError, match="read-only"):
        ns.sort(x, y, ro)
    with pytest.raises(InputError, match="twice"):
        ns.sort(x, y, x)
    with pytest.raises(InputError, match="sort"):
        ns.neighbour_counts(x, y, 0.1)  # never sorted
    ns.sort(x, y)
    with pytest.raises(InputError, match="out"):
        ns.neighbour_counts(x, y, 0.1, out=np.zeros(10))


# --- plain-Python path -------------------------------------------------------------------------

_RUN_SCRIPT = """
import json
import numpy as np
from sph.engine import neighbours as nb


def cases():
    rng = np.random.default_rng(9)
    x = np.concatenate([rng.uniform(0.0, 1.0, 250), [-0.4, -0.35, 1.5, 0.5]])
    y = np.concatenate([rng.uniform(0.0, 1.0, 250), [0.5, 0.52, 1.5, -2.0]])
    ids = np.arange(x.size)
    g = nb.CellGrid.covering(0.0, 1.0, 0.0, 1.0, 0.1)
    ns = nb.NeighbourSearch(g, x.size)
    perm = ns.sort(x, y, ids)
    counts = ns.neighbour_counts(x, y, 0.09)
    return {"kernel": type(nb.neighbour_counts).__name__, "perm": perm.tolist(),
            "ids": ids.tolist(), "counts": counts.tolist(), "cell_start": ns.cell_start.tolist(),
            "x": x.tolist()}


if __name__ == "__main__":
    print(json.dumps(cases()))
"""


@pytest.mark.skipif(numba.config.DISABLE_JIT, reason="compares with the compiled kernels")
def test_disable_jit_gives_identical_results(plain_and_jit) -> None:
    """The kernels run as plain Python (NUMBA_DISABLE_JIT=1) and give the compiled result
    exactly (integer outputs; positions are only permuted)."""
    plain, jit = plain_and_jit(_RUN_SCRIPT, "cases")
    assert plain["kernel"] == "function" and jit["kernel"] != "function"
    for key in ("perm", "ids", "counts", "cell_start", "x"):
        assert plain[key] == jit[key], key
    assert sum(jit["counts"]) > 0
