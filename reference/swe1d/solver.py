"""Python layer of the 1D shallow-water solver: grid, boundaries, numerics, initial states, run.

A run is composed explicitly::

    grid = Grid(length=10.0, cells=400)
    state = belanger_step(grid, x_toe=2.5, y1=0.1, q=0.396, y2=0.518)
    result = run(state, left=Boundary.inflow(0.1, 0.396), right=Boundary.depth(0.518))

The compiled time loop lives in :mod:`reference.swe1d.kernels`; this module unpacks the
dataclasses into plain arrays, calls the loop in chunks (progress between chunks) and turns
failure codes into :class:`~reference.errors.SolverError` messages that say what to change.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from reference.checks import positive
from reference.errors import InputError, SolverError
from reference.swe1d import kernels as k

GRAVITY = 9.81  # m/s^2
NGHOST = 2
DRY_FRACTION = 1.0e-3  # a cell thinner than this times the deepest is dry for the steady check

_KINDS = {
    "transmissive": k.TRANSMISSIVE,
    "wall": k.WALL,
    "inflow": k.INFLOW_HQ,
    "depth": k.DEPTH,
    "discharge": k.DISCHARGE,
    "weir": k.WEIR,
    "gate": k.GATE,
}

_TVD = {"none": k.TVD_NONE, "componentwise": k.TVD_COMPONENTWISE,
        "characteristic": k.TVD_CHARACTERISTIC}


@dataclass(frozen=True)
class Grid:
    """Uniform 1D grid of finite-volume cells.

    Parameters
    ----------
    length : float
        Channel length [m].
    cells : int
        Number of cells (>= 10).
    x0 : float
        Position of the upstream end [m].
    """

    length: float
    cells: int
    x0: float = 0.0

    def __post_init__(self) -> None:
        positive(self.length, "length", "a channel length in m")
        if int(self.cells) != self.cells or self.cells < 10:
            raise InputError(f"cells must be an integer >= 10, got {self.cells}")
        if not math.isfinite(self.x0):
            raise InputError(f"x0 must be finite, got {self.x0}")

    @property
    def dx(self) -> float:
        """Cell size [m]."""
        return self.length / self.cells

    @property
    def x(self) -> np.ndarray:
        """Cell centres [m], shape (cells,)."""
        return self.x0 + (np.arange(self.cells) + 0.5) * self.dx


@dataclass(frozen=True)
class Boundary:
    """A boundary condition; build it with the class methods.

    Attributes
    ----------
    kind : str
        One of transmissive, wall, inflow, depth, discharge, weir, gate.
    h, q : float
        Imposed depth [m] and unit discharge [m^2/s] where the kind uses them.
    p0, p1 : float
        Rating parameters: weir crest level [m] and coefficient; gate opening [m] and
        contraction/discharge coefficient.
    """

    kind: str
    h: float = 0.0
    q: float = 0.0
    p0: float = 0.0
    p1: float = 0.0

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise InputError(
                f"boundary kind must be one of {', '.join(_KINDS)}, got {self.kind!r}"
            )

    @classmethod
    def transmissive(cls) -> Boundary:
        """Zero-gradient (waves leave freely as long as they are not reflected)."""
        return cls("transmissive")

    @classmethod
    def wall(cls) -> Boundary:
        """Reflective solid wall."""
        return cls("wall")

    @classmethod
    def inflow(cls, h: float, q: float) -> Boundary:
        """Supercritical inflow: depth h [m] and unit discharge q [m^2/s] both imposed."""
        return cls("inflow", h=positive(h, "inflow depth", "in m"), q=float(q))

    @classmethod
    def depth(cls, h: float) -> Boundary:
        """Subcritical boundary with imposed depth h [m] (tailwater)."""
        return cls("depth", h=positive(h, "tailwater depth", "in m"))

    @classmethod
    def discharge(cls, q: float) -> Boundary:
        """Subcritical boundary with imposed unit discharge q [m^2/s]."""
        return cls("discharge", q=float(q))

    @classmethod
    def weir(cls, crest: float, cd: float = 0.611) -> Boundary:
        """Sharp-crested weir at the downstream end: q = cd 2/3 sqrt(2g) (eta - crest)^1.5.

        ``crest`` is the crest level [m] above the datum; cd = 0.611 is Rehbock's coefficient
        for a low head over a high weir (Chow 1959, sec. 14-3).
        """
        return cls("weir", p0=float(crest),
                   p1=positive(cd, "weir coefficient", "a discharge coefficient"))

    @classmethod
    def gate(cls, opening: float, cd: float = 0.61) -> Boundary:
        """Free-flowing underflow tailgate: q = cd a sqrt(2 g h), opening a [m]."""
        return cls("gate", p0=positive(opening, "gate opening", "in m"),
                   p1=positive(cd, "gate coefficient", "a contraction coefficient"))

    def as_arrays(self) -> tuple[int, np.ndarray]:
        """Kind code and parameter vector (h, q, p0, p1) for the compiled kernels."""
        return _KINDS[self.kind], np.array([self.h, self.q, self.p0, self.p1], dtype=np.float64)


@dataclass(frozen=True)
class Numerics:
    """Numerical settings of the 1D scheme.

    Attributes
    ----------
    courant : float
        Target Courant number of the adaptive dt (0 < Cr <= 0.9 by default; up to 1 allowed).
    tvd : str
        Form of the TVD dissipation term: "characteristic" (Roe-decomposed, default),
        "componentwise" (one limiter on (eta, q)), or "none" for plain MacCormack (oscillates
        at jumps).
    dt : float or None
        Fixed time step [s]; None selects the adaptive one. A fixed dt must keep the Courant
        number dt max(|u| + c) / dx at or below 1: :func:`run` checks it every step and stops
        with a :class:`~reference.errors.SolverError` (the scheme is explicit).
    steady_tol : float
        Steady-state tolerance [1/s] on every cell's change rate over two steps relative to
        its own depth and discharge (:func:`reference.swe1d.kernels.steady_residual`).
    check_every : int
        Steps between steady-state checks.
    chunk_steps : int
        Steps per compiled call (progress is reported between chunks).
    dt_min : float
        A step below this [s] aborts the run.
    nu_floor : float
        Entropy fix of the characteristic TVD term: each wave's Courant number is floored at
        this value when its dissipation coefficient is computed, so a wave with speed near
        zero (a stationary shock, a transcritical rarefaction) still gets dissipation.
        0.3 was the smallest floor that held F1 = 2-8 jumps without undershoot at Cr = 0.5
        (docs/swe1d.md).
    """

    courant: float = 0.5
    tvd: str = "characteristic"
    dt: float | None = None
    steady_tol: float = 1.0e-6
    check_every: int = 50
    chunk_steps: int = 5000
    dt_min: float = 1.0e-9
    nu_floor: float = 0.3

    def __post_init__(self) -> None:
        if self.tvd not in _TVD:
            raise InputError(f"tvd must be one of {', '.join(_TVD)}, got {self.tvd!r}")
        if not (0.0 < self.courant <= 1.0):
            raise InputError(f"courant must be in (0, 1], got {self.courant}")
        if self.dt is not None:
            positive(self.dt, "dt", "a time step in s")
        positive(self.steady_tol, "steady_tol", "a relative tolerance")
        if not 0.0 <= self.nu_floor < 1.0:
            raise InputError(f"nu_floor must be in [0, 1), got {self.nu_floor}")
        if self.check_every < 3:
            raise InputError(f"check_every must be >= 3, got {self.check_every}")


@dataclass
class State:
    """Solution on a grid at time t (interior cells only; ghosts are added by the run).

    Attributes
    ----------
    grid : Grid
    z : ndarray, shape (cells,)
        Bed level [m].
    h : ndarray, shape (cells,)
        Depth [m].
    q : ndarray, shape (cells,)
        Unit discharge [m^2/s].
    manning : ndarray, shape (cells,)
        Manning coefficient [s/m^(1/3)] per cell.
    t : float
        Time [s].
    """

    grid: Grid
    z: np.ndarray
    h: np.ndarray
    q: np.ndarray
    manning: np.ndarray = field(default_factory=lambda: np.zeros(0))
    t: float = 0.0

    def __post_init__(self) -> None:
        n = self.grid.cells
        self.z = np.broadcast_to(np.asarray(self.z, dtype=np.float64), (n,)).copy()
        self.h = np.broadcast_to(np.asarray(self.h, dtype=np.float64), (n,)).copy()
        self.q = np.broadcast_to(np.asarray(self.q, dtype=np.float64), (n,)).copy()
        man = np.asarray(self.manning, dtype=np.float64)
        self.manning = np.zeros(n) if man.size == 0 else np.broadcast_to(man, (n,)).copy()
        for name, arr in (("bed z", self.z), ("depth h", self.h), ("discharge q", self.q),
                          ("manning", self.manning)):
            if not np.all(np.isfinite(arr)):
                raise InputError(f"initial {name} contains NaN or inf")
        if np.any(self.h <= 0.0):
            i = int(np.argmin(self.h))
            raise InputError(
                f"initial depth h must be positive everywhere (the 1D model is wet-only); "
                f"h = {self.h[i]:.4g} m at x = {self.grid.x[i]:.4g} m"
            )
        if np.any(self.manning < 0.0):
            raise InputError("manning must be >= 0")

    @property
    def x(self) -> np.ndarray:
        """Cell centres [m], shape (cells,)."""
        return self.grid.x

    @property
    def eta(self) -> np.ndarray:
        """Free-surface level h + z [m], shape (cells,)."""
        return self.h + self.z


BedLike = float | np.ndarray | Callable[[np.ndarray], np.ndarray]


def _bed(grid: Grid, bed: BedLike) -> np.ndarray:
    if callable(bed):
        return np.asarray(bed(grid.x), dtype=np.float64)
    return np.broadcast_to(np.asarray(bed, dtype=np.float64), (grid.cells,)).copy()


def still_water(grid: Grid, eta: float, bed: BedLike = 0.0, manning: float = 0.0) -> State:
    """Water at rest with free surface eta [m] over the bed (lake at rest)."""
    z = _bed(grid, bed)
    return State(grid, z, eta - z, 0.0, manning)


def dam_break(grid: Grid, x_dam: float, h_left: float, h_right: float, bed: BedLike = 0.0,
              manning: float = 0.0) -> State:
    """Still water with depth h_left [m] for x < x_dam [m] and h_right [m] beyond."""
    positive(h_left, "h_left", "a depth in m")
    positive(h_right, "h_right", "a depth in m")
    h = np.where(grid.x < x_dam, h_left, h_right)
    return State(grid, _bed(grid, bed), h, 0.0, manning)


def belanger_step(grid: Grid, x_toe: float, y1: float, q: float, y2: float,
                  bed: BedLike = 0.0, manning: float = 0.0) -> State:
    """A jump already in place: depth y1 upstream of x_toe [m], y2 downstream, uniform q."""
    positive(y1, "y1", "a depth in m")
    positive(y2, "y2", "a depth in m")
    if not grid.x0 < x_toe < grid.x0 + grid.length:
        raise InputError(f"x_toe = {x_toe} m lies outside the channel")
    h = np.where(grid.x < x_toe, y1, y2)
    return State(grid, _bed(grid, bed), h, q, manning)


@dataclass(frozen=True)
class RunResult:
    """Outcome of :func:`run`.

    Attributes
    ----------
    state : State
        Final solution.
    steady : bool
        A steady state was detected (else the run stopped at t_end).
    residual : float
        Last steady-state residual, the largest cell change rate relative to the cell's own
        scales [1/s] (:func:`reference.swe1d.kernels.steady_residual`; inf if never checked).
    n_steps : int
        Time steps taken.
    wall_time_s : float
        Wall-clock time of the time loop [s] (compilation excluded once cached).
    cell_updates_per_s : float
        n_steps * cells / wall_time_s.
    stopped : bool
        The progress callback asked to stop.
    """

    state: State
    steady: bool
    residual: float
    n_steps: int
    wall_time_s: float
    cell_updates_per_s: float
    stopped: bool = False


def _padded(a: np.ndarray, left: int, right: int) -> np.ndarray:
    """Interior array with NGHOST ghost entries each side; ghosts copy (or mirror) the edge."""
    out = np.empty(a.shape[0] + 2 * NGHOST)
    out[NGHOST:-NGHOST] = a
    out[:NGHOST] = a[0] if left != k.WALL else a[1::-1]
    out[-NGHOST:] = a[-1] if right != k.WALL else a[:-3:-1]
    return out


def _failure(code: int, state: State, x_bad: float, numerics: Numerics, courant: float,
             dt_limit: float) -> SolverError:
    """The one-line error of a failed run; ``courant`` is the Courant number of the last step
    (of the refused one for FAIL_COURANT) and ``dt_limit`` = dx / max(|u| + c) then [s]."""
    where = f"at x = {x_bad:.4g} m, t = {state.t:.4g} s"
    scheme = ""
    if numerics.tvd == "none":
        scheme = " (plain MacCormack oscillates at jumps: use the TVD scheme)"
    if code == k.FAIL_COURANT:
        # enough digits to show the excess, however small
        digits = max(3, 1 - math.floor(math.log10(courant - 1.0))) if courant > 1.0 else 3
        over = (f"{100 * (courant - 1):.2g} % over" if courant < 2.0
                else f"{courant:.3g} times the limit")
        return SolverError(
            f"swe1d: the fixed time step dt = {numerics.dt:.4g} s gives Courant number "
            f"{courant:.{digits}f} > 1 ({over}) {where} (fastest cell){scheme}; set Numerics.dt "
            f"below {dt_limit:.4g} s (dx / max(|u| + c) now), or dt = None for the adaptive "
            "step")
    if code == k.FAIL_DT:
        return SolverError(f"swe1d: time step collapsed below {numerics.dt_min} s {where}; "
                           "the flow is running dry or blowing up: check the boundary depths")
    what = "depth became non-positive" if code == k.FAIL_DEPTH else "solution became NaN/inf"
    if numerics.dt is None:
        lower = f"lower the Courant number (now {numerics.courant:g})"
    else:  # the adaptive target is unused: quote the step and the Courant number it gave
        lower = (f"lower the fixed time step (now dt = {numerics.dt:.4g} s, Courant number "
                 f"{courant:.3g} at the last step)")
    return SolverError(f"swe1d: {what} {where}{scheme}; {lower} or check that the boundaries "
                       "suit the flow")


def run(state: State, left: Boundary, right: Boundary, t_end: float,
        numerics: Numerics | None = None, stop_at_steady: bool = True, g: float = GRAVITY,
        progress: Callable[[tuple[np.ndarray, np.ndarray], float, float, int, float], bool]
        | None = None) -> RunResult:
    """Advance a state in time with the TVD-MacCormack scheme.

    Parameters
    ----------
    state : State
        Initial state; not modified.
    left, right : Boundary
        Upstream and downstream boundary conditions (weir/gate only on the right).
    t_end : float
        Largest simulated time [s].
    numerics : Numerics, optional
        Scheme settings (defaults: Cr = 0.5, characteristic TVD).
    stop_at_steady : bool
        Stop as soon as a steady state is detected.
    g : float
        Gravity [m/s^2].
    progress : callable, optional
        Called between chunks as progress(state_arrays, t, t_end, n_steps, residual) with
        ``state_arrays = (h, q)`` views of the interior (read-only use); returning True
        stops the run there (``stopped`` is then set on the result).

    Returns
    -------
    RunResult

    Raises
    ------
    SolverError
        If the depth turns non-positive or NaN, dt collapses, or a fixed dt gives a Courant
        number dt max(|u| + c) / dx above 1 (checked every step); the state at failure is in
        the exception's ``state`` attribute.
    """
    numerics = numerics or Numerics()
    positive(t_end, "t_end", "a time in s")
    if left.kind in ("weir", "gate"):
        raise InputError("weir and gate controls are downstream (right) boundaries")
    grid = state.grid
    lk, lpar = left.as_arrays()
    rk, rpar = right.as_arrays()
    kinds = np.array([lk, rk], dtype=np.int64)
    h = _padded(state.h, lk, rk)
    q = _padded(state.q, lk, rk)
    z = _padded(state.z, lk, rk)
    man = _padded(state.manning, lk, rk)
    work = np.zeros((15, h.shape[0]))
    out = np.zeros(7)
    # cells thinner than this fraction of the deepest count as dry in the steady residual
    h_floor = DRY_FRACTION * float(np.max(state.h))
    check = numerics.check_every if stop_at_steady else 0
    dt_fixed = numerics.dt or 0.0
    t = state.t
    steps = 0
    residual = math.inf
    status = k.OK_STEPS
    wall = 0.0
    stopped = False
    courant = 0.0  # Courant number of the last step, for the failure message
    while True:
        t0 = time.perf_counter()
        status = k.advance(h, q, z, man, kinds, lpar, rpar, work, grid.dx, g, numerics.courant,
                           _TVD[numerics.tvd], t, t_end, steps, numerics.chunk_steps, dt_fixed,
                           numerics.dt_min, check, numerics.steady_tol, numerics.nu_floor,
                           h_floor, out)
        wall += time.perf_counter() - t0
        t = float(out[0])
        steps += int(out[1])
        if math.isfinite(out[3]):
            residual = float(out[3])
        if out[6] > 0.0:  # 0: no step in this call (kept from the chunk before)
            courant = float(out[6])
        if status != k.OK_STEPS:
            break
        if progress is not None and progress((h[NGHOST:-NGHOST], q[NGHOST:-NGHOST]), t, t_end,
                                             steps, residual):
            stopped = True
            break
    sl = slice(NGHOST, -NGHOST)
    if status < 0:
        ib = min(max(int(out[4]) - NGHOST, 0), grid.cells - 1)
        # bypass State's validation: the failed state is exactly what went wrong
        failed = State.__new__(State)
        failed.grid, failed.z, failed.h, failed.q = grid, state.z, h[sl].copy(), q[sl].copy()
        failed.manning, failed.t = state.manning, t
        dt_limit = grid.dx / float(out[5]) if out[5] > 0 else math.inf
        err = _failure(status, failed, float(grid.x[ib]), numerics, courant, dt_limit)
        err.state = failed  # type: ignore[attr-defined]
        raise err
    final = State(grid, state.z, h[sl].copy(), q[sl].copy(), state.manning, t)
    ups = steps * grid.cells / wall if wall > 0 else math.inf
    if progress is not None and not stopped:
        progress((final.h, final.q), t, t_end, steps, residual)
    return RunResult(final, status == k.OK_STEADY, residual, steps, wall, ups, stopped)
