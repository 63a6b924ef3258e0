"""Implicit FiPy cross-check of a steady hydraulic jump (1D shallow water, optional extra).

The 1D shallow-water equations per unit width on a flat bed,

.. math::

    h_t + q_x = 0, \\qquad
    q_t + \\left(\\frac{q^2}{h} + \\frac{g h^2}{2}\\right)_x = -g h S_f, \\qquad
    S_f = \\frac{n^2 q |q|}{h^{10/3}},

are marched in pseudo-time to a steady state with FiPy (https://pypi.org/project/fipy/).
This is an *independent* implementation of the steady jump, deliberately different from the
explicit TVD-MacCormack solver in :mod:`reference.swe1d`:

* fully implicit backward Euler in pseudo-time with huge steps (default CFL 1e6, i.e. close
  to a Newton iteration on the steady equations);
* the face fluxes Newton-linearised about the current iterate (coefficients refreshed every
  sweep), both equations solved as one coupled 2N x 2N sparse system (``eq_h & eq_q``) by
  FiPy's SciPy sparse-LU solver, several sweeps per step;
* a first-order conservative Lax-Friedrichs/Rusanov flux written with FiPy terms:
  central-difference convection terms for the physical flux plus a ``DiffusionTerm`` with face
  coefficient ``a dx / 2``; ``a = v1 + sqrt(g y1)`` everywhere by default (the largest wave
  speed of the jump's states), or the local ``max(|u| + sqrt(g h))`` of the two neighbour
  cells with ``global_speed=False``.

Boundary conditions: at ``x = 0`` (supercritical inflow) both ``h = y1`` and ``q = y1 v1`` are
imposed as face values; at ``x = L`` (subcritical outflow) ``h = y2`` is imposed and ``q`` has
zero face gradient (FiPy then convects the cell value out through the face).

FiPy is imported lazily, so this module imports without it; :func:`solve_steady_jump_fipy`
raises :class:`ImportError` when it is missing.
"""

from __future__ import annotations

import importlib.util
import time

import numpy as np

from reference.errors import HydraulicInputError
from reference.hydraulics import momentum_function

__all__ = ["fipy_available", "solve_steady_jump_fipy"]

_INSTALL_HINT = "FiPy is not installed; install the optional extra with: pip install 'hjump[fipy]'"


def fipy_available() -> bool:
    """Return whether FiPy can be imported.

    Returns
    -------
    bool
        ``True`` when the ``fipy`` package is importable (it is not imported here).
    """
    return importlib.util.find_spec("fipy") is not None


def _check_inputs(y1: float, v1: float, y2: float, length: float, cells: int, g: float,
                  manning: float, t_end: float, tol: float) -> None:
    if not (y1 > 0.0 and y2 > 0.0):
        raise HydraulicInputError(f"depths must be positive (got y1={y1} m, y2={y2} m)")
    if not y2 > y1:
        raise HydraulicInputError(f"tailwater y2={y2} m must exceed the inflow depth y1={y1} m")
    if not v1 > np.sqrt(g * y1):
        raise HydraulicInputError(
            f"inflow must be supercritical: v1={v1} m/s <= sqrt(g y1)={np.sqrt(g * y1):.4g} m/s"
        )
    if not (length > 0.0 and cells >= 10):
        raise HydraulicInputError(f"need length > 0 m and cells >= 10 (got {length}, {cells})")
    if not (g > 0.0 and manning >= 0.0 and t_end > 0.0 and tol > 0.0):
        raise HydraulicInputError("g, t_end and tol must be positive and manning non-negative")


def solve_steady_jump_fipy(
    y1: float,
    v1: float,
    y2: float,
    length: float = 10.0,
    cells: int = 400,
    x_toe: float | None = None,
    manning: float = 0.0,
    dt: float | None = None,
    t_end: float = float("inf"),
    g: float = 9.81,
    tol: float = 1e-6,
    *,
    cfl: float = 1e6,
    cfl_start: float | None = None,
    dt_growth: float = 1.5,
    max_sweeps: int = 20,
    max_steps: int = 400,
    sweep_tol: float = 1e-10,
    global_speed: bool = True,
) -> dict:
    """March the 1D shallow-water equations implicitly with FiPy to a steady hydraulic jump.

    Parameters
    ----------
    y1 : float
        Supercritical inflow depth imposed at ``x = 0`` (m).
    v1 : float
        Inflow velocity (m/s); must exceed ``sqrt(g y1)``. The inflow unit discharge is
        ``q1 = y1 v1`` (m^2/s).
    y2 : float
        Subcritical tailwater depth imposed at ``x = length`` (m); the Belanger conjugate depth
        gives a (neutrally) stationary jump on a frictionless flat bed.
    length : float, optional
        Channel length ``L`` (m).
    cells : int, optional
        Number of uniform cells ``N``; ``dx = length / cells`` (m).
    x_toe : float or None, optional
        Position of the initial Belanger step (m); ``None`` means ``length / 2``.
    manning : float, optional
        Manning coefficient ``n`` (s/m^(1/3)); 0 means frictionless. Friction is implemented
        but **not validated**: in the tests recorded in ``docs/fipy.md`` (n = 0.003 to 0.01) it
        did not reach a steady interior jump; check ``converged``.
    dt : float or None, optional
        Pseudo-time step (s). ``None`` means ``cfl * dx / (v1 + sqrt(g y1))``.
    t_end : float, optional
        Maximum pseudo-time (s); the march stops earlier once converged. Unbounded by default:
        with the default CFL 1e6 one step is ~5000 s of pseudo-time, so a physical-looking
        cap such as 60 s would stop the march after one step; `max_steps` bounds the work.
    g : float, optional
        Gravitational acceleration (m/s^2).
    tol : float, optional
        Tolerance on the normalised residual of the discrete steady equations,
        ``max(|R_h| L / q1, |R_q| L / F1)`` with ``R`` the flux divergence plus friction
        (recomputed with NumPy from the face fluxes, independently of FiPy's assembly) and
        ``F1 = q1^2/y1 + g y1^2/2`` (dimensionless).
    cfl : float, optional
        Courant number used when `dt` is ``None`` (dimensionless).
    cfl_start : float or None, optional
        Courant number of the first step (dimensionless), after which the step grows by
        `dt_growth`; ``None`` starts at `dt`.
    dt_growth : float, optional
        Factor by which the step grows after each accepted step, up to `dt` (dimensionless).
    max_sweeps : int, optional
        Maximum nonlinear sweeps per time step; a step that needs more is rejected and halved.
    max_steps : int, optional
        Maximum number of time steps, accepted plus rejected.
    sweep_tol : float, optional
        A time step's sweeps stop when the max change of ``h`` per sweep, relative to `y2`,
        falls below this (dimensionless).
    global_speed : bool, optional
        ``True``: one diffusivity ``dx (v1 + c1) / 2`` on every face (global Lax-Friedrichs
        speed), so each step is a plain Newton iteration and any step size works.
        ``False``: local Rusanov speeds ``max(|u| + c)`` of the two neighbours, frozen over a
        step (sharper jump, but the lag limits how large a step pays off).

    Returns
    -------
    dict
        ``x`` : numpy.ndarray, shape (N,)
            Cell centres (m).
        ``h``, ``q`` : numpy.ndarray, shape (N,)
            Depth (m) and unit discharge (m^2/s) at the last step.
        ``x_toe`` : float
            Where ``h`` first crosses ``(y1 + y2) / 2``, linearly interpolated (m).
        ``y1_num``, ``y2_num`` : float
            Medians of ``h`` over the first / last 20 % of cells (m).
        ``q1_num``, ``q2_num`` : float
            Medians of ``q`` over the same cells (m^2/s).
        ``M1_num``, ``M2_num`` : float
            Momentum function (m^2) from the upstream / downstream medians.
        ``q_spread`` : float
            ``(max q - min q) / q1`` over all cells (dimensionless).
        ``jump_cells`` : int
            Cells with ``h`` strictly between ``y1 + 5 %`` and ``y2 - 5 %`` of ``(y2 - y1)``.
        ``n_steps``, ``n_sweeps``, ``n_rejected`` : int
            Accepted time steps, nonlinear sweeps (linear solves) in total, rejected steps.
        ``dt``, ``cfl``, ``t`` : float
            Largest (target) time step (s), its Courant number ``dt (v1 + c1) / dx`` and the
            final pseudo-time (s).
        ``residual`` : float
            Last normalised steady residual (see `tol`).
        ``residual_history`` : numpy.ndarray, shape (n_steps,)
            Residual after every step.
        ``wall_time_s`` : float
            Wall-clock time of the march, excluding imports (s).
        ``converged`` : bool
            Whether ``residual < tol`` was reached before `t_end` with finite, positive depths.

    Raises
    ------
    ImportError
        If FiPy is not installed.
    reference.errors.HydraulicInputError
        For physically meaningless input.
    """
    _check_inputs(y1, v1, y2, length, cells, g, manning, t_end, tol)
    try:
        import fipy
    except ImportError as exc:  # pragma: no cover - exercised only without fipy
        raise ImportError(_INSTALL_HINT) from exc

    q1 = y1 * v1
    c1 = np.sqrt(g * y1)
    dx = length / cells
    if dt is None:
        dt = cfl * dx / (v1 + c1)
    cfl_used = dt * (v1 + c1) / dx
    if x_toe is None:
        x_toe = 0.5 * length
    flux_scale = q1**2 / y1 + 0.5 * g * y1**2

    mesh = fipy.Grid1D(nx=cells, dx=dx)
    x = np.asarray(mesh.cellCenters[0])
    h = fipy.CellVariable(mesh=mesh, name="h", value=np.where(x < x_toe, y1, y2), hasOld=True)
    q = fipy.CellVariable(mesh=mesh, name="q", value=q1, hasOld=True)
    h.constrain(y1, mesh.facesLeft)
    q.constrain(q1, mesh.facesLeft)
    h.constrain(y2, mesh.facesRight)
    q.faceGrad.constrain(0.0, mesh.facesRight)

    # Lagged coefficients, refreshed from the current iterate before every sweep. The face
    # momentum flux F = q_f^2/h_f + g h_f^2/2 is Newton-linearised about the iterate (k):
    # F ~ 2 u q_f + (g h_f - u^2) h_f - g h_f^2/2 with u = q_f/h_f and h_f, q_f taken at (k) in
    # the coefficients and the last term; q^2/h is homogeneous of degree one, so only the
    # pressure leaves an explicit remainder.
    nf = mesh.numberOfFaces
    c_qq = fipy.FaceVariable(mesh=mesh, rank=1, value=np.zeros((1, nf)))
    c_qh = fipy.FaceVariable(mesh=mesh, rank=1, value=np.zeros((1, nf)))
    p_rem = fipy.FaceVariable(mesh=mesh, rank=1, value=np.zeros((1, nf)))
    d_face = fipy.FaceVariable(mesh=mesh, value=0.0)
    # Friction source S = g n^2 q|q| / h^(7/3), Newton-linearised about (k):
    # S ~ 2 k q - (7/3) (S^k / h^k) h + (4/3) S^k with k = g n^2 |q^k| / (h^k)^(7/3).
    fr_q = fipy.CellVariable(mesh=mesh, value=0.0)
    fr_h = fipy.CellVariable(mesh=mesh, value=0.0)
    fr_0 = fipy.CellVariable(mesh=mesh, value=0.0)

    eq_h = (fipy.TransientTerm(var=h)
            + fipy.CentralDifferenceConvectionTerm(coeff=(1.0,), var=q)
            - fipy.DiffusionTerm(coeff=d_face, var=h) == 0)
    eq_q = (fipy.TransientTerm(var=q)
            + fipy.CentralDifferenceConvectionTerm(coeff=c_qq, var=q)
            + fipy.CentralDifferenceConvectionTerm(coeff=c_qh, var=h)
            - p_rem.divergence
            - fipy.DiffusionTerm(coeff=d_face, var=q)
            + fipy.ImplicitSourceTerm(coeff=fr_q, var=q)
            + fipy.ImplicitSourceTerm(coeff=fr_h, var=h)
            + fr_0 == 0)
    eq = eq_h & eq_q
    # FiPy's default LU solver skips the solve when the initial residual is below 1e-5 of the
    # right-hand side norm. With large pseudo-time steps that silently freezes the iterate and
    # fakes convergence (seen: "residual 0" at CFL 1000), so ask for a near-exact solve.
    solver = fipy.LinearLUSolver(tolerance=1e-13, criterion="RHS", iterations=3)

    def face_values(hv: np.ndarray, qv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # The face values FiPy's central convection terms use: arithmetic means inside; at a
        # value-constrained boundary face the mean of cell and imposed value; at the
        # gradient-constrained outflow face (q) the cell value.
        hf = np.empty(cells + 1)
        qf = np.empty(cells + 1)
        hf[1:-1] = 0.5 * (hv[:-1] + hv[1:])
        qf[1:-1] = 0.5 * (qv[:-1] + qv[1:])
        hf[0], qf[0] = 0.5 * (hv[0] + y1), 0.5 * (qv[0] + q1)
        hf[-1], qf[-1] = 0.5 * (hv[-1] + y2), qv[-1]
        return hf, qf

    def rusanov_diffusivity(hv: np.ndarray, qv: np.ndarray) -> np.ndarray:
        if global_speed:
            return np.full(cells + 1, 0.5 * dx * (v1 + c1))
        a_cell = np.abs(qv / hv) + np.sqrt(g * hv)
        a_face = np.concatenate(([a_cell[0]], np.maximum(a_cell[:-1], a_cell[1:]), [a_cell[-1]]))
        return 0.5 * dx * a_face

    def refresh() -> None:
        hv = np.asarray(h.value)
        qv = np.asarray(q.value)
        hf, qf = face_values(hv, qv)
        uf = qf / hf
        c_qq.setValue(2.0 * uf[None, :])
        c_qh.setValue((g * hf - uf**2)[None, :])
        p_rem.setValue(0.5 * g * hf[None, :] ** 2)
        if manning > 0.0:
            k = g * manning**2 * np.abs(qv) / hv ** (7.0 / 3.0)
            fr_q.setValue(2.0 * k)
            fr_h.setValue(-7.0 / 3.0 * k * qv / hv)
            fr_0.setValue(4.0 / 3.0 * k * qv)

    # Pseudo-time step: start at CFL `cfl_start`, grow by `dt_growth` per accepted step up to
    # `dt`; a step whose sweeps give a non-positive/non-finite depth or do not converge is
    # rejected, the state restored and the step halved.
    dt_min = 1e-3 * dx / (v1 + c1)
    step = dt if cfl_start is None else min(dt, cfl_start * dx / (v1 + c1))

    def steady_residual(hv: np.ndarray, qv: np.ndarray) -> float:
        # Residual of the discrete steady equations recomputed here with NumPy from the face
        # fluxes the FiPy terms represent: an independent check of what FiPy assembled.
        hf, qf = face_values(hv, qv)
        d_f = rusanov_diffusivity(hv, qv)
        dh = np.concatenate(([2.0 * (hv[0] - y1)], np.diff(hv), [2.0 * (y2 - hv[-1])])) / dx
        dq = np.concatenate(([2.0 * (qv[0] - q1)], np.diff(qv), [0.0])) / dx
        f_h = qf - d_f * dh
        f_q = qf**2 / hf + 0.5 * g * hf**2 - d_f * dq
        src = g * manning**2 * qv * np.abs(qv) / hv ** (7.0 / 3.0)
        r_h = np.diff(f_h) / dx
        r_q = np.diff(f_q) / dx + src
        return float(max(np.max(np.abs(r_h)) * length / q1,
                         np.max(np.abs(r_q)) * length / flux_scale))

    t = 0.0
    n_steps = 0
    n_sweeps = 0
    n_rejected = 0
    residual = np.inf
    history: list[float] = []
    healthy = True
    t0 = time.perf_counter()
    while t < t_end * (1.0 - 1e-12) and n_steps + n_rejected < max_steps:
        step = min(step, t_end - t)
        h.updateOld()
        q.updateOld()
        h_old = np.array(h.old.value)
        q_old = np.array(q.old.value)
        # The Rusanov diffusivity (a max() of wave speeds, not differentiable) is frozen at the
        # start of the step, so the sweeps are a plain Newton iteration on a smooth problem;
        # at a steady state old and new states coincide, so the frozen value is consistent.
        d_face.setValue(rusanov_diffusivity(h_old, q_old))
        ok = False
        for _ in range(max_sweeps):
            h_prev = np.array(h.value)
            refresh()
            eq.sweep(dt=step, solver=solver)
            n_sweeps += 1
            hv = np.asarray(h.value)
            qv = np.asarray(q.value)
            if not (np.all(np.isfinite(hv)) and np.all(hv > 0.0) and np.all(np.isfinite(qv))):
                break
            if np.max(np.abs(hv - h_prev)) < sweep_tol * y2:
                ok = True
                break
        if not ok:
            n_rejected += 1
            h.setValue(h_old)
            q.setValue(q_old)
            step *= 0.5
            if step < dt_min:
                healthy = False
                break
            continue
        t += step
        n_steps += 1
        # Converged means the discrete *steady* equations hold (diffusivity from the new state),
        # not merely a small change per step: with huge steps dU/dt is small by construction.
        residual = steady_residual(np.asarray(h.value), np.asarray(q.value))
        history.append(residual)
        if residual < tol:
            break
        step = min(dt, step * dt_growth)
    wall = time.perf_counter() - t0

    hv = np.array(h.value)
    qv = np.array(q.value)
    n20 = max(1, cells // 5)
    y1_num = float(np.median(hv[:n20]))
    y2_num = float(np.median(hv[-n20:]))
    q1_num = float(np.median(qv[:n20]))
    q2_num = float(np.median(qv[-n20:]))
    return {
        "x": x,
        "h": hv,
        "q": qv,
        "x_toe": _crossing(x, hv, 0.5 * (y1 + y2)),
        "y1_num": y1_num,
        "y2_num": y2_num,
        "q1_num": q1_num,
        "q2_num": q2_num,
        "M1_num": float(momentum_function(y1_num, q1_num, g)),
        "M2_num": float(momentum_function(y2_num, q2_num, g)),
        "q_spread": float((np.max(qv) - np.min(qv)) / q1) if healthy else float("nan"),
        "jump_cells": int(np.count_nonzero((hv > y1 + 0.05 * (y2 - y1))
                                           & (hv < y2 - 0.05 * (y2 - y1)))),
        "n_steps": n_steps,
        "n_sweeps": n_sweeps,
        "dt": float(dt),
        "cfl": float(cfl_used),
        "n_rejected": n_rejected,
        "t": float(t),
        "residual": float(residual),
        "residual_history": np.asarray(history),
        "wall_time_s": wall,
        "converged": bool(healthy and residual < tol),
    }


def _crossing(x: np.ndarray, h: np.ndarray, level: float) -> float:
    """First position (m) where `h` (shape (N,)) rises through `level` (m); NaN if none."""
    above = np.nonzero(np.isfinite(h) & (h >= level))[0]
    if above.size == 0 or above[0] == 0:
        return float("nan")
    i = above[0]
    return float(x[i - 1] + (level - h[i - 1]) * (x[i] - x[i - 1]) / (h[i] - h[i - 1]))
