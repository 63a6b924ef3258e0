"""Loop kernels of the kick-drift-kick step (Numba): in place, parallel, no temporaries.

:meth:`sph.engine.simulation.Simulation.run` used NumPy expressions for the kicks and the drift
(``p.u += half * ax`` and a masked drift); each made temporaries and ran on one thread, 6 %
of a step at two threads. These kernels do the same arithmetic in the same order (results are
bit-identical), one pass per stage, ``prange`` over particles (each i writes only its own
entries).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from sph.engine.physics import is_water


@njit(cache=True, parallel=True, error_model="numpy")
def kick_drift(x: np.ndarray, y: np.ndarray, u: np.ndarray, v: np.ndarray, rho: np.ndarray,
               ax: np.ndarray, ay: np.ndarray, drho: np.ndarray, xu: np.ndarray,
               xv: np.ndarray, kind: np.ndarray, half: float, dt: float, xmin: float,
               period_x: float) -> None:
    """Half kick of u, v, rho (all particles), then the drift of the moving ones, in place.

    Parameters
    ----------
    x, y, u, v, rho : ndarray of float64, shape (n,)
        State: positions [m], velocities [m/s], densities [kg/m^3]; updated.
    ax, ay, drho : ndarray of float64, shape (n,)
        Rates [m/s^2], [kg/m^3/s] (zero acceleration for non-fluid particles).
    xu, xv : ndarray of float64, shape (n,)
        XSPH velocity corrections [m/s].
    kind : ndarray of int8, shape (n,)
        FLUID, INFLOW and OUTFLOW particles move; the others stay put.
    half, dt : float
        dt/2 and dt [s].
    xmin, period_x : float
        Periodic x on [xmin, xmin + period_x) when period_x > 0 [m] (positions wrapped).
    """
    for i in prange(x.shape[0]):
        u[i] += half * ax[i]
        v[i] += half * ay[i]
        rho[i] += half * drho[i]
        if is_water(kind[i]):
            x[i] += dt * (u[i] + xu[i])
            y[i] += dt * (v[i] + xv[i])
            if period_x > 0.0:
                x[i] = xmin + (x[i] - xmin) % period_x


@njit(cache=True, parallel=True, error_model="numpy")
def predict(u: np.ndarray, v: np.ndarray, rho: np.ndarray, ax: np.ndarray, ay: np.ndarray,
            drho: np.ndarray, half: float, u_out: np.ndarray, v_out: np.ndarray,
            rho_out: np.ndarray) -> None:
    """The end-of-step estimate u + half ax (likewise v, rho) into the ``*_out`` arrays."""
    for i in prange(u.shape[0]):
        u_out[i] = u[i] + half * ax[i]
        v_out[i] = v[i] + half * ay[i]
        rho_out[i] = rho[i] + half * drho[i]


@njit(cache=True, parallel=True, error_model="numpy")
def kick(u: np.ndarray, v: np.ndarray, rho: np.ndarray, ax: np.ndarray, ay: np.ndarray,
         drho: np.ndarray, half: float) -> None:
    """The closing half kick of u, v, rho, in place."""
    for i in prange(u.shape[0]):
        u[i] += half * ax[i]
        v[i] += half * ay[i]
        rho[i] += half * drho[i]


@njit(cache=True, error_model="numpy")
def rate_maxima(ax: np.ndarray, ay: np.ndarray, visc: np.ndarray) -> tuple[float, float]:
    """max_i (ax^2 + ay^2) [m^2/s^4] and max_i visc [m/s] (serial: a reduction over n)."""
    a2 = 0.0
    vm = 0.0
    for i in range(ax.shape[0]):
        a2 = max(a2, ax[i] * ax[i] + ay[i] * ay[i])
        vm = max(vm, visc[i])
    return a2, vm
