"""PyClaw (Clawpack) peer for the 1D steady hydraulic jump, used as a speed reference.

The case is the same "steady jump" that our own 1D shallow-water solver runs: the
1D shallow-water equations per unit width on a flat frictionless bed,

.. math::

    h_t + (hu)_x = 0, \\qquad (hu)_t + (h u^2 + g h^2 / 2)_x = 0,

on :math:`[0, L]` with a supercritical inflow state imposed at :math:`x = 0`, a
subcritical tailwater depth imposed at :math:`x = L`, and a Belanger step at
:math:`x = L/2` as the initial condition.  PyClaw's classic (Lax-Wendroff-LeVeque)
wave-propagation solver is used with the Roe Riemann solver with entropy fix
(``riemann.shallow_roe_with_efix_1D``, Fortran kernels), second order with the MC
limiter, and variable time steps at a desired Courant number.

Clawpack is an optional extra (``pip install 'hjump[clawpack]'``, which needs a
Fortran compiler to build); it is imported lazily so that the rest of the package
never depends on it.

Boundary conditions (ghost cells, both layers):

* inflow, ``x = 0``: ``h = y1``, ``hu = y1 * v1`` (both imposed: supercritical);
* outflow, ``x = L``: ``h = y2`` imposed; by default the velocity comes from the
  outgoing Riemann invariant :math:`u + 2\\sqrt{g h}` carried from the last interior
  cell, ``u_g = u_N + 2 (sqrt(g h_N) - sqrt(g y2))`` (``outflow_bc="characteristic"``),
  or, with ``outflow_bc="extrapolate"``, the discharge ``hu`` is copied from the last
  interior cell (zeroth-order extrapolation).

The run is to a fixed end time ``t_end`` (no convergence-triggered stop, so that the
work per run is deterministic for timing); ``steady_residual`` in the result reports
how steady the solution is at ``t_end``.
"""

from __future__ import annotations

import logging
import math
import os
import sys
import tempfile
import time
from typing import Any

import numpy as np

from reference.measurement import first_rise

__all__ = ["pyclaw_available", "run_pyclaw_jump"]

_INSTALL_HINT = "PyClaw (clawpack) is not installed: pip install 'hjump[clawpack]' (needs gfortran)"

#: Loggers that ``clawpack.pyclaw``'s ``log.config`` configures at import time.
_PYCLAW_LOGGERS = ("", "pyclaw", "pyclaw.controller", "pyclaw.solver", "pyclaw.fileio",
                   "f2py", "data")

#: Length of the final window used for ``steady_residual``, s.
_STEADY_WINDOW_S = 1.0


def pyclaw_available() -> bool:
    """Tell whether PyClaw and the Riemann solvers of Clawpack can be imported.

    Returns
    -------
    bool
        ``True`` if ``clawpack.pyclaw`` and
        ``clawpack.riemann.shallow_roe_with_efix_1D`` import, else ``False``.
    """
    try:
        _import_pyclaw()
    except ImportError:
        return False
    return True


def _import_pyclaw() -> tuple[Any, Any]:
    """Import ``clawpack.pyclaw`` and ``clawpack.riemann`` quietly.

    Importing ``clawpack.pyclaw`` runs ``logging.config.fileConfig`` on its bundled
    ``log.config``, which (a) opens ``pyclaw.log`` for writing in the current working
    directory, (b) replaces the root logger's handlers with an INFO console handler
    on stdout and (c) gives the ``pyclaw.*`` loggers INFO console handlers on stdout.
    To keep runs free of side effects, the first import happens with a throw-away
    working directory, the root logger's level and handlers are restored, file
    handlers are swapped for :class:`logging.NullHandler` (in place, because
    ``pyclaw.Controller`` addresses its console handler by index), and the remaining
    pyclaw console handlers are raised to WARNING.

    Returns
    -------
    tuple
        The modules ``(clawpack.pyclaw, clawpack.riemann)``.

    Raises
    ------
    ImportError
        If clawpack (or its compiled Roe solver) is not installed.
    """
    if "clawpack.pyclaw" not in sys.modules:
        root = logging.getLogger()
        root_level, root_handlers = root.level, list(root.handlers)
        cwd = os.getcwd()
        with tempfile.TemporaryDirectory(prefix="hjump-pyclaw-") as scratch:
            os.chdir(scratch)
            try:
                from clawpack import pyclaw  # noqa: F401
            except ImportError as exc:
                raise ImportError(_INSTALL_HINT) from exc
            finally:
                os.chdir(cwd)
                _quiet_pyclaw_logging()
                root.setLevel(root_level)
                root.handlers[:] = root_handlers
    try:
        from clawpack import pyclaw, riemann
        from clawpack.riemann import shallow_roe_with_efix_1D  # noqa: F401
    except ImportError as exc:
        raise ImportError(_INSTALL_HINT) from exc
    return pyclaw, riemann


def _quiet_pyclaw_logging() -> None:
    """Close pyclaw's file handlers and keep its console handlers below WARNING quiet."""
    for name in _PYCLAW_LOGGERS:
        handlers = logging.getLogger(name).handlers
        for i, handler in enumerate(handlers):
            if isinstance(handler, logging.FileHandler):
                handler.close()
                handlers[i] = logging.NullHandler()
            elif isinstance(handler, logging.StreamHandler):
                handler.setLevel(logging.WARNING)


def run_pyclaw_jump(y1: float, v1: float, y2: float, length: float = 10.0, cells: int = 400,
                    t_end: float = 20.0, cfl: float = 0.9, g: float = 9.81, *,
                    outflow_bc: str = "characteristic",
                    step_width: float = 0.0) -> dict[str, Any]:
    """Run the steady hydraulic jump with PyClaw and time the evolution.

    Parameters
    ----------
    y1 : float
        Supercritical inflow depth imposed at ``x = 0``, m.
    v1 : float
        Inflow velocity at ``x = 0``, m/s (inflow discharge ``y1 * v1``, m^2/s).
    y2 : float
        Tailwater depth imposed at ``x = length``, m (Belanger conjugate of ``y1``
        for a steady jump).
    length : float, optional
        Channel length ``L``, m.  The initial step sits at ``L / 2``.
    cells : int, optional
        Number of finite-volume cells.
    t_end : float, optional
        Simulated end time, s (fixed; no convergence-triggered stop).
    cfl : float, optional
        Desired Courant number (PyClaw ``cfl_desired``), in ``(0, 1]``;
        ``cfl_max`` is 1.0, above which a step is rejected and retaken.
    g : float, optional
        Gravitational acceleration, m/s^2.
    outflow_bc : {"characteristic", "extrapolate"}, optional
        How the outflow ghost cells get their discharge once ``h = y2`` is set:
        from the outgoing Riemann invariant ``u + 2 sqrt(g h)`` of the last interior
        cell, or by copying the last interior cell's ``hu``.
    step_width : float, optional
        Width, m, over which the initial depth ramps linearly from ``y1`` to ``y2``
        around ``L / 2`` (discharge ``y1 * v1`` everywhere).  ``0`` (default) is the
        sharp Belanger step, a stationary shock between two cells that the Roe
        solver holds to round-off; a positive width starts off equilibrium, so
        the run has to relax to the steady jump.

    Returns
    -------
    dict
        ``x`` (cell centres, m), ``h`` (depth, m), ``q`` (unit discharge ``hu``,
        m^2/s) as :class:`numpy.ndarray`; ``t`` (final time, s); ``n_steps``
        (accepted time steps, from ``solver.status["numsteps"]``; the evolve is
        split at ``t_end - 1 s`` for the residual, which can shorten one step);
        ``n_rejected``
        (steps retaken because the Courant number exceeded ``cfl_max``);
        ``cell_updates`` (``n_steps * cells``); ``wall_time_s`` (wall-clock time of
        the evolve calls only, s); ``cell_updates_per_s`` (1/s); ``cfl_max_seen``;
        ``x_toe`` (first crossing of ``h = (y1 + y2) / 2``, m); ``y2_num`` (median
        depth of the last 20 % of cells, m); ``steady_residual`` (max ``|h(t_end) -
        h(t_end - 1 s)|``, m, ``nan`` if ``t_end <= 1 s``); ``stop`` (``"t_end"``).

    Raises
    ------
    ImportError
        If clawpack is not installed.
    ValueError
        On non-physical or inconsistent parameters.
    """
    if min(y1, y2, length, g, t_end) <= 0.0 or cells < 4:
        raise ValueError("y1, y2, length, g and t_end must be > 0 and cells >= 4")
    if step_width < 0.0:
        raise ValueError(f"step_width must be >= 0, got {step_width}")
    if not 0.0 < cfl <= 1.0:
        raise ValueError(f"cfl must lie in (0, 1], got {cfl}")
    if outflow_bc not in ("characteristic", "extrapolate"):
        raise ValueError(
            f"outflow_bc must be 'characteristic' or 'extrapolate', got {outflow_bc!r}")

    pyclaw, riemann = _import_pyclaw()
    q1 = y1 * v1
    sqrt_g_y2 = math.sqrt(g * y2)

    def inflow(state: Any, dim: Any, t: float, qbc: np.ndarray, auxbc: np.ndarray,
               num_ghost: int) -> None:
        qbc[0, :num_ghost] = y1
        qbc[1, :num_ghost] = q1

    def outflow(state: Any, dim: Any, t: float, qbc: np.ndarray, auxbc: np.ndarray,
                num_ghost: int) -> None:
        h_in, q_in = qbc[0, -num_ghost - 1], qbc[1, -num_ghost - 1]
        if outflow_bc == "characteristic":
            u_ghost = q_in / h_in + 2.0 * (math.sqrt(g * h_in) - sqrt_g_y2)
            q_ghost = y2 * u_ghost
        else:
            q_ghost = q_in
        qbc[0, -num_ghost:] = y2
        qbc[1, -num_ghost:] = q_ghost

    solver = pyclaw.ClawSolver1D(riemann.shallow_roe_with_efix_1D)
    solver.kernel_language = "Fortran"
    solver.order = 2
    solver.limiters = pyclaw.limiters.tvd.MC
    solver.cfl_desired = cfl
    solver.cfl_max = 1.0
    solver.bc_lower[0] = pyclaw.BC.custom
    solver.bc_upper[0] = pyclaw.BC.custom
    solver.user_bc_lower = inflow
    solver.user_bc_upper = outflow
    attempts = [0]

    def count_attempt(solver: Any, state: Any) -> None:
        attempts[0] += 1

    solver.before_step = count_attempt  # counts accepted and rejected steps

    domain = pyclaw.Domain(pyclaw.Dimension(0.0, length, cells, name="x"))
    state = pyclaw.State(domain, 2)
    state.problem_data["grav"] = g
    x = np.array(state.grid.x.centers, dtype=float)
    if step_width > 0.0:
        ramp = np.clip((x - 0.5 * length) / step_width + 0.5, 0.0, 1.0)
        state.q[0, :] = y1 + (y2 - y1) * ramp
    else:
        state.q[0, :] = np.where(x < 0.5 * length, y1, y2)
    state.q[1, :] = q1  # Belanger step: same discharge on both sides
    solution = pyclaw.Solution(state, domain)

    # Start at the desired Courant number so that the first step is not rejected.
    dx = length / cells
    u0 = state.q[1] / state.q[0]
    smax = float(np.max(np.abs(u0) + np.sqrt(g * state.q[0])))
    solver.dt_initial = cfl * dx / smax
    solver.dt = solver.dt_initial
    solver.max_steps = max(10_000, int(50 * t_end * smax / (cfl * dx)))
    solver.setup(solution)

    window = _STEADY_WINDOW_S if t_end > _STEADY_WINDOW_S else 0.0
    start = time.perf_counter()
    if window:
        solver.evolve_to_time(solution, t_end - window)
        h_prev = np.array(solution.state.q[0], copy=True)
    status = solver.evolve_to_time(solution, t_end)
    wall = time.perf_counter() - start

    h = np.array(solution.state.q[0], dtype=float)
    q = np.array(solution.state.q[1], dtype=float)
    n_steps = int(status["numsteps"])
    cell_updates = n_steps * cells
    tail = h[int(0.8 * cells):]
    return {
        "x": x,
        "h": h,
        "q": q,
        "t": float(solution.t),
        "n_steps": n_steps,
        "n_rejected": attempts[0] - n_steps,
        "cell_updates": cell_updates,
        "wall_time_s": wall,
        "cell_updates_per_s": cell_updates / wall if wall > 0.0 else math.inf,
        "cfl_max_seen": float(status["cflmax"]),
        "x_toe": first_rise(x, h, 0.5 * (y1 + y2), persist=1),
        "y2_num": float(np.median(tail)),
        "steady_residual": float(np.max(np.abs(h - h_prev))) if window else math.nan,
        "stop": "t_end",
    }
