"""Cell-linked-list neighbour search for 2D SPH.

The plane is covered by a uniform grid of square cells of side ``cell`` [m]; a search of
interaction radius ``radius`` (the kernel support, e.g. 2 h) visits ``reach =
ceil(radius / cell)`` cells on each side of a particle's own (:func:`stencil_reach`). Every
step the particles are binned by a counting sort (O(N)) and *all* particle arrays are
reordered by cell, so the particles of cell ``c`` are the contiguous slice
``cell_start[c]:cell_start[c + 1]``. Cells are numbered row-major, ``c = cx + ncx * cy``, so
nearby particles also lie nearby in memory and the pair loops read mostly cached data. Any
neighbour of a particle (distance < radius) lies in the (2 reach + 1) x (2 reach + 1) block
of cells around its own. The solver uses cells of side h for its support 2h (reach 2, 5 x 5
cells): the candidates cover 25 h^2 instead of the 36 h^2 of 2h cells (reach 1, 3 x 3), for
a support of 4 pi h^2 = 12.6 h^2.

Three layers: :func:`cell_coords` / :func:`cell_index` (scalars), the loop kernels
:func:`bin_particles` and :func:`neighbour_counts` over plain arrays writing into preallocated
outputs, and :class:`NeighbourSearch`, the Python wrapper that owns the grid and the reusable
work arrays and validates input. Positions x, y are in metres, arrays have shape (n,).

Canonical pair loop
-------------------
Solver kernels that sum over neighbour pairs must use this loop (as :func:`neighbour_counts`
does), on arrays sorted by :meth:`NeighbourSearch.sort` *with the positions of that sort*
(sort again whenever particles have moved)::

    r2max = radius * radius
    reach = stencil_reach(radius, cell)
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):    # blocks of consecutive i
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):   # sorted order
            xi = x[i]
            yi = y[i]
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            acc = 0.0
            for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):  # stencil rows
                for k in range(stencil_parts(periodic, reach)):  # 1 (2 reach + 1 if periodic)
                    j0, j1 = stencil_range(cell_start, ccy, cx, ncx, k, periodic, reach)
                    for j in range(j0, j1):
                        if j == i:
                            continue
                        dx = nearest_image(xi - x[j], period_x)
                        dy = yi - y[j]
                        r2 = dx * dx + dy * dy
                        if r2 < r2max:
                            acc += ...        # pair term (i, j)
            out[i] = acc                      # i writes only its own outputs

Without periodicity the 2 reach + 1 cells of a stencil row are consecutive in sorted order, so
:func:`stencil_range` gives one contiguous j-range per row; with a periodic x direction it
gives the cells one by one, wrapped, and :func:`nearest_image` folds the separation.

Each i gathers from its neighbours and writes only its own outputs, so the parallel loop has
no write races (each pair is visited twice, once from each side: twice the arithmetic of a
symmetric scatter, but neither atomics nor per-thread buffers). The cell of i is recomputed
from its sorted position with :func:`cell_coords`, the function that binned it, so it is the
same cell (use it rather than re-deriving the formula: it is also safe for NaN and huge x).

Why blocks: ``for i in prange(n)`` with the same body is equally correct, but Numba compiles
a prange body less well than a plain ``range`` loop nested inside it. Measured on one thread
(50k particles, below): 8.9 vs 7.3 ms for :func:`neighbour_counts`, 13.4 vs 9.8 ms for a
density-like Wendland sum. Numba splits the prange range statically among the threads, so
the block size only needs to be small enough to give each thread several blocks.

Particles outside the grid are clamped into the border cells. The solver's health check
removes or flags such particles separately; clamping keeps the search correct for them too
(clamping is monotone and 1-Lipschitz, so two particles in adjacent cells before clamping are in
the same or adjacent cells after it), only slower, because they pile up in few cells.

Round-off. Cell indices come from ``floor((x - xmin) / cell)``, which is monotone in x but
rounds: for ``radius == reach * cell`` a pair closer than the radius by less than about
``4 eps max(ncx, ncy)`` of it (1e-12 relative for a 1000-cell grid) can be binned two cells
apart and missed. Compactly supported SPH kernels and their gradients vanish there to
round-off, so this is harmless; take ``cell`` a little larger than the radius if exact
counts matter.

Performance (measured, numba 0.68, one AMD EPYC core, warm; 50k particles on a lattice of
spacing dx, radius = cell = 2.6 dx: 20 neighbours among 61 candidates per particle):
:meth:`NeighbourSearch.sort` of x, y 0.6 ms (binning 0.4 ms, each further array ~0.07 ms),
:func:`neighbour_counts` 7.3 ms (2.4 ns per candidate), the same as a serial ``@njit`` loop.
Merging the three cells of a stencil row into one range (they are contiguous in memory)
made the bare count 5.4 ms, but a density-like sum gained nothing (13.0 vs 13.4 ms): the pair
arithmetic, not the loop overhead, dominates real kernels. (These figures are for cells of 2h;
the solver's cells of h cut the candidates per particle from 61 to about 42: docs/sph.md.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from reference.errors import InputError

MAX_CELLS = 1 << 26  # 67 M cells: counts + cell_start would need 1 GiB; a larger grid is a typo
PAIR_BLOCK = 512  # particles per parallel work item of the pair loops (module docstring)

# --- grid --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class CellGrid:
    """Uniform grid of square cells of side `cell` [m].

    The grid covers ``[xmin, xmin + ncx*cell) x [ymin, ymin + ncy*cell)``; cell ``(cx, cy)``
    has the flat index ``cx + ncx * cy``.

    Parameters
    ----------
    xmin, ymin : float
        Lower-left corner [m].
    cell : float
        Cell side [m], > 0. A search of radius r visits ``ceil(r / cell)`` cells to each side
        of a particle's own (:func:`stencil_reach`).
    ncx, ncy : int
        Number of cells along x and y, >= 1.
    """

    xmin: float
    ymin: float
    cell: float
    ncx: int
    ncy: int

    def __post_init__(self) -> None:
        for name in ("xmin", "ymin", "cell"):
            v = getattr(self, name)
            if not isinstance(v, int | float | np.floating | np.integer) or not math.isfinite(v):
                raise InputError(f"CellGrid: {name} = {v!r} must be a finite number [m]")
            object.__setattr__(self, name, float(v))
        if self.cell <= 0.0:
            raise InputError(
                f"CellGrid: cell = {self.cell!r} m must be > 0 (use the kernel support radius)"
            )
        for name in ("ncx", "ncy"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
                raise InputError(f"CellGrid: {name} = {v!r} must be an integer >= 1")
            object.__setattr__(self, name, int(v))
        if self.ncx * self.ncy > MAX_CELLS:
            raise InputError(
                f"CellGrid: {self.ncx} x {self.ncy} cells exceed {MAX_CELLS}; increase cell "
                f"(= {self.cell!r} m) or shrink the domain"
            )

    @classmethod
    def covering(cls, xmin: float, xmax: float, ymin: float, ymax: float,
                 cell: float) -> CellGrid:
        """Grid whose cells cover the box [xmin, xmax] x [ymin, ymax] [m], plus a margin.

        One extra cell on each side keeps particles that stray slightly out of the box (splash,
        boundary layers) in their true cell instead of clamping them.

        Raises
        ------
        InputError
            If a bound or `cell` is not finite, ``cell <= 0``, ``xmax < xmin`` or
            ``ymax < ymin``, or the grid would have more than ``MAX_CELLS`` cells.
        """
        for name, v in (("xmin", xmin), ("xmax", xmax), ("ymin", ymin), ("ymax", ymax),
                        ("cell", cell)):
            if not isinstance(v, int | float | np.floating | np.integer) or not math.isfinite(v):
                raise InputError(f"CellGrid.covering: {name} = {v!r} must be finite [m]")
        if cell <= 0.0:
            raise InputError(
                f"CellGrid.covering: cell = {cell!r} m must be > 0 (use the kernel support radius)"
            )
        if xmax < xmin or ymax < ymin:
            raise InputError(
                f"CellGrid.covering: empty box x in [{xmin!r}, {xmax!r}], y in [{ymin!r}, "
                f"{ymax!r}]; swap the bounds"
            )
        # floor(L/cell) + 1 cells cover [min, max] (max included), plus one margin cell a side
        fx = math.floor((xmax - xmin) / cell) + 3.0
        fy = math.floor((ymax - ymin) / cell) + 3.0
        if fx * fy > MAX_CELLS:
            raise InputError(
                f"CellGrid.covering: {fx:.0f} x {fy:.0f} cells exceed {MAX_CELLS}; increase "
                f"cell (= {cell!r} m) or shrink the domain"
            )
        return cls(float(xmin) - cell, float(ymin) - cell, float(cell), int(fx), int(fy))

    @property
    def ncell(self) -> int:
        """Number of cells, ``ncx * ncy``."""
        return self.ncx * self.ncy


# --- pointwise ---------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def cell_coords(x: float, y: float, xmin: float, ymin: float, cell: float, ncx: int,
                ncy: int) -> tuple[int, int]:
    """Cell ``(cx, cy)`` of the point (x, y) [m], clamped into ``0..ncx-1``, ``0..ncy-1``.

    Points outside the grid go to the nearest border cell (see the module docstring); NaN goes
    to cell 0 rather than to an out-of-range index (the wrapper rejects NaN beforehand).
    """
    fx = (x - xmin) / cell
    fy = (y - ymin) / cell
    # `not f >= 0` is also true for NaN; int() truncates, which is floor for f >= 0
    if not fx >= 0.0:
        cx = 0
    elif fx >= ncx:
        cx = ncx - 1
    else:
        cx = int(fx)
    if not fy >= 0.0:
        cy = 0
    elif fy >= ncy:
        cy = ncy - 1
    else:
        cy = int(fy)
    return cx, cy


@njit(cache=True, error_model="numpy")
def cell_index(x: float, y: float, xmin: float, ymin: float, cell: float, ncx: int,
               ncy: int) -> int:
    """Flat index ``cx + ncx * cy`` of the (clamped) cell of the point (x, y) [m].

    Particles outside the grid are clamped into the border cells: the solver's health check
    removes or flags them separately; clamping keeps the search correct for them too, only
    slower (they crowd the border cells).
    """
    cx, cy = cell_coords(x, y, xmin, ymin, cell, ncx, ncy)
    return cx + ncx * cy


# --- loop kernels ------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def first_nonfinite(x: np.ndarray, y: np.ndarray) -> int:
    """Index of the first particle with a NaN or infinite coordinate, or -1 if there is none."""
    for i in range(x.shape[0]):
        if not (math.isfinite(x[i]) and math.isfinite(y[i])):
            return i
    return -1


@njit(cache=True, parallel=True, error_model="numpy")
def permute(arrays: tuple[np.ndarray, ...], order: np.ndarray, tmp: np.ndarray) -> None:
    """Reorder each array of `arrays` in place, ``a[k] <- a[order[k]]`` for k < order.size.

    Parameters
    ----------
    arrays : tuple of ndarray, all of one dtype, shape (>= order.size,)
        Permuted in place; none may overlap another or `tmp`.
    order : ndarray of int64, shape (n,)
        The permutation (``NeighbourSearch.order``).
    tmp : ndarray of the arrays' dtype, shape (>= n,)
        Scratch.

    Notes
    -----
    One call for all arrays of a dtype, both passes parallel: a gather per array followed by
    a NumPy copy back cost 0.38 ms a step on the dam break at a/80 (2 threads), this 0.12 ms.
    """
    n = order.shape[0]
    # indexed, not `for a in arrays`: with prange inside, Numba 0.6x then writes to copies
    # (the arrays came back unchanged; tests/unit/test_sph_neighbours.py)
    for t in range(len(arrays)):
        a = arrays[t]
        for k in prange(n):
            tmp[k] = a[order[k]]
        for k in prange(n):
            a[k] = tmp[k]


@njit(cache=True, parallel=True, error_model="numpy")
def bin_particles(x: np.ndarray, y: np.ndarray, xmin: float, ymin: float, cell: float,
                  ncx: int, ncy: int, cell_of: np.ndarray, counts: np.ndarray,
                  cell_start: np.ndarray, order: np.ndarray) -> None:
    """Stable counting sort of particles by cell.

    Parameters
    ----------
    x, y : ndarray of float64, shape (n,)
        Positions [m].
    xmin, ymin, cell, ncx, ncy
        The grid (:class:`CellGrid`).
    cell_of : ndarray of int64, shape (n,)
        Output: flat cell index of each particle (clamped, :func:`cell_index`).
    counts : ndarray of int64, shape (ncx*ncy,)
        Output: number of particles per cell.
    cell_start : ndarray of int64, shape (ncx*ncy + 1,)
        Output: prefix sums of `counts`, ``cell_start[0] = 0``, ``cell_start[-1] = n``.
    order : ndarray of int64, shape (n,)
        Output: permutation such that the particles of cell c are
        ``order[cell_start[c]:cell_start[c + 1]]``, in ascending original index (stable).
    """
    n = x.shape[0]
    ncell = ncx * ncy
    for c in range(ncell):
        counts[c] = 0
    for i in prange(n):  # the cells in parallel, the counts (a histogram) serially
        cell_of[i] = cell_index(x[i], y[i], xmin, ymin, cell, ncx, ncy)
    for i in range(n):
        counts[cell_of[i]] += 1
    # cell_start[c + 1] first holds the *start* of cell c, serves as its write cursor in the
    # scatter and ends as its end (= start of c + 1): a stable scatter with no cursor array
    cell_start[0] = 0
    acc = 0
    for c in range(ncell):
        cell_start[c + 1] = acc
        acc += counts[c]
    for i in range(n):
        c = cell_of[i]
        k = cell_start[c + 1]
        order[k] = i
        cell_start[c + 1] = k + 1


@njit(cache=True, parallel=True, error_model="numpy")
def neighbour_counts(x: np.ndarray, y: np.ndarray, radius: float, cell_start: np.ndarray,
                     xmin: float, ymin: float, cell: float, ncx: int, ncy: int,
                     out_counts: np.ndarray) -> None:
    """Number of neighbours j != i with ``|r_i - r_j| < radius`` of each particle.

    The canonical pair loop of the module docstring, parallel over i.

    Parameters
    ----------
    x, y : ndarray of float64, shape (n,)
        Positions [m], *already sorted by cell* with `cell_start` from :func:`bin_particles`.
    radius : float
        Interaction radius [m], ``radius > 0`` (checked by the wrapper, not here); the
        stencil reaches ``ceil(radius / cell)`` cells to each side.
    cell_start : ndarray of int64, shape (ncx*ncy + 1,)
        Start of each cell's particles in the sorted arrays.
    xmin, ymin, cell, ncx, ncy
        The grid (:class:`CellGrid`).
    out_counts : ndarray of int64, shape (n,)
        Output: neighbour count of each particle.
    """
    n = x.shape[0]
    r2max = radius * radius
    reach = stencil_reach(radius, cell)
    for b in prange((n + PAIR_BLOCK - 1) // PAIR_BLOCK):
        for i in range(b * PAIR_BLOCK, min(n, (b + 1) * PAIR_BLOCK)):
            xi = x[i]
            yi = y[i]
            cx, cy = cell_coords(xi, yi, xmin, ymin, cell, ncx, ncy)
            cnt = 0
            for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
                j0, j1 = stencil_range(cell_start, ccy, cx, ncx, 0, False, reach)
                for j in range(j0, j1):
                    if j == i:
                        continue
                    dx = xi - x[j]
                    dy = yi - y[j]
                    # add the comparison instead of branching on it: true for ~1/3 of
                    # the candidates at random, the branch mispredicts (11.3 -> 8.8 ms)
                    cnt += dx * dx + dy * dy < r2max
            out_counts[i] = cnt


@njit(cache=True, inline="always", error_model="numpy")
def stencil_reach(radius: float, cell: float) -> int:
    """Cells on each side of a particle's own that a search of `radius` [m] visits (>= 1).

    ``ceil(radius / cell)``: every point within `radius` of a particle lies in the
    ``(2 reach + 1)`` x ``(2 reach + 1)`` block of cells around the particle's cell.
    """
    return max(int(math.ceil(radius / cell)), 1)


@njit(cache=True, inline="always", error_model="numpy")
def stencil_range(cell_start: np.ndarray, ccy: int, cx: int, ncx: int, k: int,
                  periodic: bool, reach: int) -> tuple[int, int]:
    """Sorted-index range [j0, j1) of part ``k`` of stencil row ``ccy`` around column ``cx``.

    Without periodicity the ``2 reach + 1`` cells of a row are consecutive in sorted order,
    so part 0 is the whole row (clipped at the grid edge); in a periodic x direction part
    ``k = 0 .. 2 reach`` is the single cell ``cx + k - reach``, wrapped (the grid must have
    ``ncx >= 2 reach + 1`` so that no cell is visited twice). Loop
    ``for k in range(stencil_parts(periodic, reach))``.
    """
    row = ncx * ccy
    if not periodic:
        return (cell_start[row + max(cx - reach, 0)],
                cell_start[row + min(cx + reach, ncx - 1) + 1])
    c = row + (cx + k - reach) % ncx
    return cell_start[c], cell_start[c + 1]


@njit(cache=True, inline="always", error_model="numpy")
def stencil_parts(periodic: bool, reach: int) -> int:
    """Number of j-ranges per stencil row: 1 (whole row) or ``2 reach + 1`` (periodic)."""
    return 2 * reach + 1 if periodic else 1


@njit(cache=True, inline="always", error_model="numpy")
def nearest_image(rx: float, period_x: float) -> float:
    """x separation [m] folded to the nearest periodic image (unchanged if period_x <= 0)."""
    if period_x > 0.0:
        if rx > 0.5 * period_x:
            return rx - period_x
        if rx < -0.5 * period_x:
            return rx + period_x
    return rx


# --- wrapper -----------------------------------------------------------------------------------


class CellList(NamedTuple):
    """A sorted cell list as the pair loops take it (one argument instead of six).

    Attributes
    ----------
    cell_start : ndarray of int64, shape (ncx ncy + 1,)
        Particles of cell c are ``cell_start[c]:cell_start[c + 1]`` of the sorted arrays.
    xmin, ymin : float
        Lower-left corner of the grid [m].
    cell : float
        Cell side [m].
    ncx, ncy : int
        Cells along x and y.
    """

    cell_start: np.ndarray
    xmin: float
    ymin: float
    cell: float
    ncx: int
    ncy: int


class NeighbourSearch:
    """Owns the grid and reusable work arrays of the cell-linked-list search.

    :meth:`sort` reorders particle arrays by cell in place (returning the permutation) and
    leaves ``cell_start`` valid for the sorted arrays, for the pair loops (module docstring).
    All work arrays are allocated here, sized for `n_max` particles; per-dtype scratch buffers
    for the permutation are allocated on first use and reused.

    Parameters
    ----------
    grid : CellGrid
        The grid; its cell must be >= every search radius used with it.
    n_max : int
        Largest number of particles that will be sorted (>= 1).

    Attributes
    ----------
    grid : CellGrid
    n_max : int
    n : int
        Number of particles of the last :meth:`sort` (0 before the first).
    cell_start : ndarray of int64, shape (grid.ncell + 1,)
        Particles of cell c are ``cell_start[c]:cell_start[c + 1]`` of the sorted arrays.
    counts : ndarray of int64, shape (grid.ncell,)
        Particles per cell.
    order : ndarray of int64, shape (n_max,)
        ``order[:n]`` is the permutation of the last sort: sorted[k] = original[order[k]].
    cell_of : ndarray of int64, shape (n_max,)
        Cell of each particle, by *original* index, of the last sort.

    Notes
    -----
    The sort costs about a tenth of one neighbour-count pass (module docstring); it should
    be redone every step, whenever particles have moved.
    """

    def __init__(self, grid: CellGrid, n_max: int) -> None:
        if not isinstance(grid, CellGrid):
            raise InputError(f"NeighbourSearch: grid must be a CellGrid, got {grid!r}")
        if isinstance(n_max, bool) or not isinstance(n_max, int | np.integer) or n_max < 1:
            raise InputError(f"NeighbourSearch: n_max = {n_max!r} must be an int >= 1")
        self.grid = grid
        self.n_max = int(n_max)
        self.n = 0
        self.cell_of = np.zeros(self.n_max, dtype=np.int64)
        self.order = np.zeros(self.n_max, dtype=np.int64)
        self.counts = np.zeros(grid.ncell, dtype=np.int64)
        self.cell_start = np.zeros(grid.ncell + 1, dtype=np.int64)
        self._scratch: dict[np.dtype, np.ndarray] = {}
        self._plan: tuple | None = None  # the arrays of the last sort, checked and grouped

    def cells(self) -> CellList:
        """The cell list of the last :meth:`sort`, typed as the pair loops compile it."""
        g = self.grid
        return CellList(self.cell_start, float(g.xmin), float(g.ymin), float(g.cell),
                        int(g.ncx), int(g.ncy))

    def _check_positions(self, x: np.ndarray, y: np.ndarray) -> int:
        for name, a in (("x", x), ("y", y)):
            if not isinstance(a, np.ndarray) or a.ndim != 1 or a.dtype != np.float64:
                raise InputError(
                    f"NeighbourSearch: {name} must be a 1D float64 array of positions [m], got "
                    f"{type(a).__name__} {getattr(a, 'dtype', '')} {getattr(a, 'shape', '')}"
                )
        n = x.shape[0]
        if y.shape[0] != n:
            raise InputError(
                f"NeighbourSearch: x has {n} particles but y has {y.shape[0]}"
            )
        if n > self.n_max:
            raise InputError(
                f"NeighbourSearch: {n} particles exceed n_max = {self.n_max}; create the search "
                f"with a larger n_max"
            )
        return n

    def _make_plan(self, arrays: tuple[np.ndarray, ...]
                   ) -> tuple[tuple[np.ndarray, ...], int, list[tuple[tuple[np.ndarray, ...],
                                                                    np.ndarray]]]:
        """Validate the arrays of a sort and group them for :func:`permute`.

        Returns (the arrays, n, [(arrays of one dtype and contiguity, scratch), ...]): the
        step loop sorts the same arrays every step, so this runs once for them (the checks
        cost 0.14 ms a call, 2.5 % of a dam-break step at a/80).
        """
        x, y, *others = arrays
        n = self._check_positions(x, y)
        for k, a in enumerate(others):
            if not isinstance(a, np.ndarray) or a.ndim != 1 or a.shape[0] != n:
                raise InputError(
                    f"NeighbourSearch.sort: extra array {k} must be 1D with {n} entries, got "
                    f"{type(a).__name__} {getattr(a, 'shape', '')}"
                )
            if a.dtype.hasobject:
                raise InputError(
                    f"NeighbourSearch.sort: extra array {k} has dtype object; use a numeric dtype"
                )
        for k, a in enumerate(arrays):
            if not a.flags.writeable:
                raise InputError(
                    f"NeighbourSearch.sort: array {k} (x, y, extras...) is read-only; pass a "
                    f"writeable copy"
                )
        if len({id(a) for a in arrays}) != len(arrays):
            raise InputError("NeighbourSearch.sort: the same array was passed twice")
        # one call per (dtype, contiguity): Numba indexes only tuples of one array type
        by_type: dict[tuple[np.dtype, bool], list[np.ndarray]] = {}
        for a in arrays:
            by_type.setdefault((a.dtype, a.flags.c_contiguous), []).append(a)
        groups = []
        for (dtype, _), group in by_type.items():
            buf = self._scratch.get(dtype)
            if buf is None:
                buf = self._scratch[dtype] = np.empty(self.n_max, dtype=dtype)
            groups.append((tuple(group), buf))
        return arrays, n, groups

    def sort(self, x: np.ndarray, y: np.ndarray, *others: np.ndarray) -> np.ndarray:
        """Bin the particles and reorder x, y and every array in `others` by cell, in place.

        Parameters
        ----------
        x, y : ndarray of float64, shape (n,)
            Positions [m], n <= n_max; permuted in place.
        *others : ndarray, shape (n,)
            Further particle arrays (any dtype but object: velocity components, density,
            mass, ids, flags), permuted in place with the same permutation. Arrays must not
            overlap each other or x, y. Shapes, dtypes and flags are checked when the set of
            arrays differs from the last call's (a step loop passes the same ones every step);
            the positions are checked for NaN on every call.

        Returns
        -------
        ndarray of int64, shape (n,)
            The permutation: ``sorted[k] = original[perm[k]]``. A view of ``self.order``,
            overwritten by the next sort (copy it to keep it).

        Raises
        ------
        InputError
            On a NaN or infinite position (naming the first such particle), mismatched shapes,
            read-only arrays, or n > n_max.
        """
        arrays = (x, y, *others)
        plan = self._plan
        if plan is None or len(plan[0]) != len(arrays) or any(
                a is not b for a, b in zip(plan[0], arrays, strict=True)):
            plan = self._plan = self._make_plan(arrays)
        _, n, groups = plan
        bad = first_nonfinite(x, y)
        if bad >= 0:
            raise InputError(
                f"NeighbourSearch.sort: particle {bad} has a non-finite position "
                f"(x = {x[bad]!r}, y = {y[bad]!r}); the run has blown up (reduce the time "
                f"step) or the initial condition is wrong"
            )
        g = self.grid
        order = self.order[:n]
        bin_particles(x, y, g.xmin, g.ymin, g.cell, g.ncx, g.ncy, self.cell_of[:n],
                      self.counts, self.cell_start, order)
        for group, buf in groups:
            permute(group, order, buf)  # parallel; np.take ran on one thread
        self.n = n
        return order

    def neighbour_counts(self, x: np.ndarray, y: np.ndarray, radius: float,
                         out: np.ndarray | None = None) -> np.ndarray:
        """Number of neighbours within `radius` [m] of each particle (j != i, strict ``<``).

        Parameters
        ----------
        x, y : ndarray of float64, shape (n,)
            Positions [m] as left by the last :meth:`sort` (same n, not moved since).
        radius : float
            Interaction radius [m], ``radius > 0`` (any radius: the stencil reaches
            ``ceil(radius / cell)`` cells to each side).
        out : ndarray of int64, shape (n,), optional
            Output array (allocated if not given).

        Returns
        -------
        ndarray of int64, shape (n,)
            The counts, in sorted order.
        """
        n = self._check_positions(x, y)
        g = self.grid
        if not isinstance(radius, int | float | np.floating | np.integer) or not (
            0.0 < radius < math.inf
        ):
            raise InputError(
                f"NeighbourSearch: radius = {radius!r} m must be a finite number > 0"
            )
        if n != self.n:
            raise InputError(
                f"NeighbourSearch: {n} particles but the last sort had {self.n}; call sort() "
                f"on these arrays first"
            )
        if out is None:
            out = np.empty(n, dtype=np.int64)
        elif out.shape != (n,) or out.dtype != np.int64:
            raise InputError(
                f"NeighbourSearch: out must be int64 of shape ({n},), got {out.dtype} {out.shape}"
            )
        neighbour_counts(x, y, float(radius), self.cell_start, g.xmin, g.ymin, g.cell, g.ncx,
                         g.ncy, out)
        return out


@njit(cache=True, inline="always", error_model="numpy")
def neighbour_list(nbr: np.ndarray, i: int, xi: float, yi: float, cx: int, cy: int,
                   work: np.ndarray, kind: np.ndarray, skip: int, radius2: float,
                   cell_start: np.ndarray, ncx: int, ncy: int, period_x: float,
                   periodic: bool, reach: int) -> int:
    """Pass 1 of the pair loops (:func:`sph.engine.physics.interactions`): the neighbours j of
    i into ``nbr[:m]``; returns m.

    Without branches: about half of the candidates of the stencil lie outside the support,
    and a branch on each mispredicts often. j is kept if ``|r_ij|^2 < radius2``, j != i and
    bit ``kind[j]`` of the mask `skip` is clear. Positions from the packed rows of pass 2
    (`work` columns 0 and 1); reading them from the x, y arrays instead measured 4-11 %
    faster in the loop alone on a spread-out dam-break state but 9 % slower over whole steps
    of the benchmark (docs/sph.md).
    """
    m = 0
    for ccy in range(max(cy - reach, 0), min(cy + reach + 1, ncy)):
        for k in range(stencil_parts(periodic, reach)):
            j0, j1 = stencil_range(cell_start, ccy, cx, ncx, k, periodic, reach)
            for j in range(j0, j1):
                rx = nearest_image(xi - work[j, 0], period_x)
                ry = yi - work[j, 1]
                nbr[m] = j
                m += ((rx * rx + ry * ry < radius2) & (j != i)
                      & (((skip >> kind[j]) & 1) == 0))
    return m


@njit(cache=True, error_model="numpy")
def list_capacity(cell_start: np.ndarray, reach: int) -> int:
    """A bound on any particle's neighbour count: its candidates lie in (2 reach + 1)^2 cells,
    so that many times the fullest cell's count (a serial loop: an array expression inside a
    parallel kernel would be a parallel region of its own)."""
    fullest = 0
    for c in range(cell_start.shape[0] - 1):
        fullest = max(fullest, cell_start[c + 1] - cell_start[c])
    return (2 * reach + 1) ** 2 * fullest


@njit(cache=True, inline="always", error_model="numpy")
def find_neighbours(nbr: np.ndarray, i: int, xi: float, yi: float, cx: int, cy: int,
                    work: np.ndarray, kind: np.ndarray, skip: int, radius2: float,
                    cell_start: np.ndarray, ncx: int, ncy: int, period_x: float,
                    periodic: bool, reach: int) -> int:
    """:func:`neighbour_list`, with the solver's own grid (cells of h: reach 2, not periodic)
    passed as constants: the inlined stencil loop compiles tighter (the pair loop -4 to -7 %,
    docs/sph.md)."""
    if reach == 2 and not periodic:
        return neighbour_list(nbr, i, xi, yi, cx, cy, work, kind, skip, radius2,
                              cell_start, ncx, ncy, period_x, False, 2)
    return neighbour_list(nbr, i, xi, yi, cx, cy, work, kind, skip, radius2,
                          cell_start, ncx, ncy, period_x, periodic, reach)
