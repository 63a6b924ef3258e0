"""NumPy reference kernels shared by the SPH kernel tests (from the sph.engine.kernel docstrings,
written independently of the Numba code; checked by finite differences in
test_sph_physics.py::test_reference_kernel_derivative)."""

from __future__ import annotations

import math

import numpy as np

from sph.engine.kernel import WENDLAND_C2


def ref_w(kind: int, r: np.ndarray, h: float) -> np.ndarray:
    """Kernel value W(r, h) [1/m^2], Wendland C2 or cubic spline, support q = r/h < 2."""
    q = r / h
    if kind == WENDLAND_C2:
        f = (1.0 - q / 2.0) ** 4 * (2.0 * q + 1.0)
        a = 7.0 / (4.0 * math.pi * h * h)
    else:
        f = np.where(q < 1.0, 1.0 - 1.5 * q**2 + 0.75 * q**3, 0.25 * np.abs(2.0 - q) ** 3)
        a = 10.0 / (7.0 * math.pi * h * h)
    return np.where(q < 2.0, a * f, 0.0)


def ref_dwdr(kind: int, r: np.ndarray, h: float) -> np.ndarray:
    """dW/dr [1/m^3], differentiated by hand: Wendland f' = -5 q (1 - q/2)^3; cubic
    f' = -3 q + 9/4 q^2 (q < 1), -3/4 (2 - q)^2 (1 <= q < 2); times alpha_D / h."""
    q = r / h
    if kind == WENDLAND_C2:
        fp = -5.0 * q * (1.0 - q / 2.0) ** 3
        a = 7.0 / (4.0 * math.pi * h * h)
    else:
        fp = np.where(q < 1.0, -3.0 * q + 2.25 * q**2, -0.75 * (2.0 - q) ** 2)
        a = 10.0 / (7.0 * math.pi * h * h)
    return np.where(q < 2.0, a * fp / h, 0.0)


def ref_after_drift(ob, sim, dt: float) -> None:
    """:meth:`sph.scenarios.open_boundary.OpenBoundaries.after_drift` written with NumPy masks (the
    module docstring's rules, one mask per rule), for the one-pass kernels' check."""
    from sph.engine.physics import BOUNDARY, FLUID, GAMMA, INACTIVE, INFLOW, OUTFLOW

    def hydrostatic_density(depth: np.ndarray, rho0: float, c0: float, g: float) -> np.ndarray:
        # element by element with the scalar pow the kernels use: NumPy's array power takes
        # a SIMD path on AVX-512 machines that differs from it in the last bit (5 % of depths)
        b = c0 * c0 * rho0 / GAMMA
        return np.array([rho0 * (1.0 + rho0 * g * max(float(d), 0.0) / b) ** (1.0 / GAMMA)
                         for d in depth])

    p = sim.p
    kind = p.kind
    buf = kind == INFLOW
    p.u[buf] = ob.v1
    p.v[buf] = 0.0
    ob.x_rear += ob.v1 * dt
    enter = buf & (p.x >= ob.x_in)
    ob.n_in += int(np.count_nonzero(enter))
    kind[enter] = FLUID
    held = (buf & ~enter) | ((kind == BOUNDARY) & (p.x < ob.x_in))
    top = ob.bed_in + ob.rows * ob.dx
    p.rho[held] = hydrostatic_density(top - p.y[held], ob.rho0, ob.c0, ob.g)
    while ob.x_rear - ob.dx >= ob.x_in - (ob.columns - 0.5) * ob.dx - 1e-9 * ob.dx:
        ob._spawn_column(sim, ob.x_rear - ob.dx)
        ob.x_rear -= ob.dx
    leave = (kind == FLUID) & (p.x >= ob.x_out)
    ob.n_out += int(np.count_nonzero(leave))
    kind[leave] = OUTFLOW
    ob.u_out = ob.outlet_velocity(p.x, p.y, kind, p.u, p.rho)
    wall = (kind == BOUNDARY) & (p.x >= ob.x_out)
    p.rho[wall] = hydrostatic_density(ob.h_out - p.y[wall], ob.rho0, ob.c0, ob.g)
    out = kind == OUTFLOW
    p.u[out] = ob.u_out
    p.v[out] = 0.0
    gone = out & (p.x >= ob.x_end)
    kind[gone] = INACTIVE
    p.x[gone], p.y[gone] = ob.park
    p.u[gone] = 0.0
    p.v[gone] = 0.0
    p.rho[gone] = ob.rho0
