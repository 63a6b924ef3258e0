"""2D SPH smoothing kernels: Wendland C2 and the cubic spline, as Numba pointwise functions.

Layers (as in :mod:`reference.swe1d.kernels`): pointwise ``@njit`` functions of scalars
(``*_w``, ``*_dwdr``, :func:`kernel_w`, :func:`kernel_dwdr`, :func:`grad_factor`) that the
particle loops inline, one compiled loop (:func:`_lattice_sum`), and plain-Python helpers that
validate input and derive the discretisation parameters (:func:`smoothing_length`,
:func:`particle_mass`, :func:`kernel_kind`, :func:`lattice_density_ratio`).

Both kernels are radial, ``W(r, h) = alpha_D f(q)`` with ``q = r / h``, support ``q < 2`` and
``alpha_D`` [1/m^2] chosen so that ``int W dA = 1`` over the plane (2D; per unit depth):

* Wendland C2 (Wendland 1995; the source paper's eq. 8): ``f = (1 - q/2)^4 (2q + 1)``,
  ``alpha_D = 7 / (4 pi h^2)``;
* cubic spline M4 (Monaghan & Lattanzio 1985): ``f = 1 - 3/2 q^2 + 3/4 q^3`` for ``q < 1`` and
  ``1/4 (2 - q)^3`` for ``1 <= q < 2``, ``alpha_D = 10 / (7 pi h^2)``.

Normalisation: ``2 pi int_0^2 f(q) q dq = 2 pi * 2/7`` (Wendland: substitute ``s = q/2``, Beta
integrals ``B(2,5) = 1/30`` and ``B(3,5) = 1/105``) and ``2 pi * 7/20`` (cubic: ``0.275 +
0.075``), whence the ``alpha_D`` above; ``tests/unit/test_sph_kernel.py`` checks it by quadrature.

Arguments are ``r >= 0`` [m] (a particle distance) and ``h > 0`` [m]; the functions do not
validate them (they sit in the inner particle loops). A NaN distance propagates to the result,
so a solver's health check still sees it.
"""

from __future__ import annotations

import math
import numbers

from numba import njit

from reference.checks import positive, real_scalar
from reference.errors import InputError

# Kernel kinds (ints so that the compiled particle loops can branch on them).
WENDLAND_C2: int = 0
CUBIC_SPLINE: int = 1
KERNELS: dict[str, int] = {"wendland": WENDLAND_C2, "cubic": CUBIC_SPLINE}

SUPPORT: float = 2.0  # kernel support radius in units of h (both kernels)
H_OVER_DX_DEFAULT: float = 1.3  # PySPH's default; Wendland lattice bias ~1 % (see below)
H_OVER_DX_MIN: float = 1.0  # below this a particle has too few neighbours for consistency
H_OVER_DX_MAX: float = 2.5  # above this the neighbour count (and cost) grows without benefit
_LATTICE_H_OVER_DX_MAX: float = 10.0  # lattice_density_ratio costs ~ (4 h/dx)^2 evaluations

_ALPHA_WENDLAND = 7.0 / (4.0 * math.pi)  # alpha_D h^2
_ALPHA_CUBIC = 10.0 / (7.0 * math.pi)  # alpha_D h^2

# LLVM fast-math without the no-NaN/no-inf assumptions: NaN must survive to the health check.
# "reassoc" lets LLVM vectorise the neighbour sums (without it the dam break ran x0.70, the
# flume x0.77: docs/findings/2026-12-21-sph-compile-reproducibility.md), at a price: the pair
# loop a process compiles and the one it loads
# from Numba's cache round differently in the last bit, so the first run after an install and
# the later ones differ by rounding (tests/regression/test_compile_determinism.py, docs/sph.md).
FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}


# --- pointwise ---------------------------------------------------------------------------------


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def wendland_w(r: float, h: float) -> float:
    """2D Wendland C2 kernel value.

    Parameters
    ----------
    r : float
        Distance between the particles [m], ``r >= 0``.
    h : float
        Smoothing length [m], ``h > 0``.

    Returns
    -------
    float
        ``W = 7/(4 pi h^2) (1 - q/2)^4 (2q + 1)`` for ``q = r/h < 2``, else 0 [1/m^2].
    """
    q = r / h
    if q >= SUPPORT:  # written this way round so that a NaN distance gives NaN, not 0
        return 0.0
    t = 1.0 - 0.5 * q
    t2 = t * t
    return _ALPHA_WENDLAND / (h * h) * (t2 * t2) * (2.0 * q + 1.0)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def wendland_dwdr(r: float, h: float) -> float:
    """Radial derivative of the 2D Wendland C2 kernel.

    Parameters
    ----------
    r : float
        Distance [m], ``r >= 0``.
    h : float
        Smoothing length [m], ``h > 0``.

    Returns
    -------
    float
        ``dW/dr = 7/(4 pi h^3) (-5 q) (1 - q/2)^3`` for ``q < 2``, else 0 [1/m^3]; ``<= 0``.
    """
    q = r / h
    if q >= SUPPORT:
        return 0.0
    t = 1.0 - 0.5 * q
    return _ALPHA_WENDLAND / (h * h * h) * (-5.0 * q) * (t * t * t)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def cubic_w(r: float, h: float) -> float:
    """2D cubic spline (M4) kernel value.

    Parameters
    ----------
    r : float
        Distance [m], ``r >= 0``.
    h : float
        Smoothing length [m], ``h > 0``.

    Returns
    -------
    float
        ``10/(7 pi h^2)`` times ``1 - 3/2 q^2 + 3/4 q^3`` (``q < 1``) or ``(2 - q)^3 / 4``
        (``1 <= q < 2``), else 0 [1/m^2].
    """
    q = r / h
    if q >= SUPPORT:
        return 0.0
    a = _ALPHA_CUBIC / (h * h)
    if q < 1.0:
        return a * (1.0 - q * q * (1.5 - 0.75 * q))
    t = 2.0 - q
    return a * 0.25 * (t * t * t)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def cubic_dwdr(r: float, h: float) -> float:
    """Radial derivative of the 2D cubic spline (M4) kernel.

    Parameters
    ----------
    r : float
        Distance [m], ``r >= 0``.
    h : float
        Smoothing length [m], ``h > 0``.

    Returns
    -------
    float
        ``10/(7 pi h^3)`` times ``-3 q + 9/4 q^2`` (``q < 1``) or ``-3/4 (2 - q)^2``
        (``1 <= q < 2``), else 0 [1/m^3]; ``<= 0``.
    """
    q = r / h
    if q >= SUPPORT:
        return 0.0
    a = _ALPHA_CUBIC / (h * h * h)
    if q < 1.0:
        return a * q * (2.25 * q - 3.0)
    t = 2.0 - q
    return a * (-0.75) * (t * t)


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def kernel_w(kind: int, r: float, h: float) -> float:
    """Kernel value for ``kind`` (:data:`WENDLAND_C2` or :data:`CUBIC_SPLINE`) [1/m^2].

    An unknown ``kind`` gives NaN (no exception in the inner loop; the health check sees it).
    """
    if kind == WENDLAND_C2:
        return wendland_w(r, h)
    if kind == CUBIC_SPLINE:
        return cubic_w(r, h)
    return math.nan


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def kernel_dwdr(kind: int, r: float, h: float) -> float:
    """Radial kernel derivative ``dW/dr`` for ``kind`` [1/m^3]; NaN for an unknown ``kind``."""
    if kind == WENDLAND_C2:
        return wendland_dwdr(r, h)
    if kind == CUBIC_SPLINE:
        return cubic_dwdr(r, h)
    return math.nan


@njit(cache=True, fastmath=FASTMATH, error_model="numpy")
def grad_factor(kind: int, r: float, h: float) -> float:
    """Gradient factor ``F = (dW/dr) / r`` so that ``grad_i W_ij = (x_i - x_j) F``.

    Parameters
    ----------
    kind : int
        :data:`WENDLAND_C2` or :data:`CUBIC_SPLINE` (anything else gives NaN).
    r : float
        Distance ``|x_i - x_j|`` [m], ``r >= 0``.
    h : float
        Smoothing length [m], ``h > 0``.

    Returns
    -------
    float
        ``F`` [1/m^4], ``<= 0``. Evaluated without dividing by ``r`` (``dW/dr`` is ``q`` times
        a polynomial inside ``q < 1``), so it tends to the finite limit ``-5 alpha_D / h^2``
        (Wendland) or ``-3 alpha_D / h^2`` (cubic) as ``r -> 0``. At ``r = 0`` exactly it is 0:
        the self term has no gradient.
    """
    if r == 0.0:
        return 0.0
    q = r / h
    if kind == WENDLAND_C2:
        if q >= SUPPORT:
            return 0.0
        t = 1.0 - 0.5 * q
        return _ALPHA_WENDLAND / (h * h * h * h) * (-5.0) * (t * t * t)
    if kind == CUBIC_SPLINE:
        if q >= SUPPORT:
            return 0.0
        a = _ALPHA_CUBIC / (h * h * h * h)
        if q < 1.0:
            return a * (2.25 * q - 3.0)
        t = 2.0 - q
        return a * (-0.75) * (t * t) / q  # q >= 1 here: no division by a small number
    return math.nan


# --- loops -------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def _lattice_sum(kind: int, h_over_dx: float) -> float:
    """``sum_j W(|x_j|, h) dx^2`` over the square lattice ``x_j = dx (i, j)``, with ``dx = 1``.

    The sum is scale-free (``W h^2`` depends on ``r/h`` only), so ``dx = 1`` loses nothing; the
    lattice is truncated at the support, where every omitted term is exactly zero.
    """
    n = int(math.ceil(SUPPORT * h_over_dx))
    total = 0.0
    for i in range(-n, n + 1):
        for j in range(-n, n + 1):
            total += kernel_w(kind, math.sqrt(float(i * i + j * j)), h_over_dx)
    return total


# --- validated helpers -------------------------------------------------------------------------


def smoothing_length(dx: float, h_over_dx: float = H_OVER_DX_DEFAULT) -> float:
    """Smoothing length from the particle spacing, ``h = h_over_dx * dx``.

    Always derive ``h`` (and the mass, :func:`particle_mass`) from ``dx``: changing one without
    the others is a classic SPH setup error.

    Parameters
    ----------
    dx : float
        Initial particle spacing [m], finite and positive.
    h_over_dx : float, optional
        Ratio ``h / dx`` [-], in ``[1.0, 2.5]``; default :data:`H_OVER_DX_DEFAULT` (1.3).

    Returns
    -------
    float
        ``h`` [m].

    Raises
    ------
    InputError
        If ``dx`` is not a finite positive length or ``h_over_dx`` is outside ``[1.0, 2.5]``.
    """
    dx_f = positive(dx, "particle spacing dx", "a length in m")
    ratio = real_scalar(h_over_dx, "h_over_dx", "smoothing length over particle spacing")
    if not H_OVER_DX_MIN <= ratio <= H_OVER_DX_MAX:
        raise InputError(
            f"h_over_dx (smoothing length over particle spacing) must be in "
            f"[{H_OVER_DX_MIN}, {H_OVER_DX_MAX}], got {ratio!r}"
        )
    h = ratio * dx_f
    if not math.isfinite(h):
        raise InputError(f"particle spacing dx = {dx_f!r} m overflows h = h_over_dx dx")
    return h


def particle_mass(dx: float, rho0: float) -> float:
    """Mass of a 2D particle per unit depth, ``m = rho0 dx^2``.

    Parameters
    ----------
    dx : float
        Initial particle spacing [m], finite and positive.
    rho0 : float
        Reference density [kg/m^3], finite and positive.

    Returns
    -------
    float
        ``m`` [kg/m] (mass per metre of depth in the 2D model).

    Raises
    ------
    InputError
        If ``dx`` or ``rho0`` is not finite and positive, or ``m`` overflows.
    """
    dx_f = positive(dx, "particle spacing dx", "a length in m")
    rho_f = positive(rho0, "reference density rho0", "in kg/m^3")
    m = rho_f * dx_f * dx_f
    if not math.isfinite(m) or m == 0.0:
        raise InputError(
            f"particle mass rho0 dx^2 (rho0 = {rho_f!r} kg/m^3, dx = {dx_f!r} m) is not a "
            "representable positive number; rescale dx or rho0"
        )
    return m


def kernel_kind(name: str) -> int:
    """Kernel kind for a name in :data:`KERNELS` (case and surrounding blanks ignored).

    Raises
    ------
    InputError
        If ``name`` is not a kernel name; the message lists the valid names.
    """
    valid = ", ".join(repr(k) for k in KERNELS)
    if not isinstance(name, str) or name.strip().lower() not in KERNELS:
        raise InputError(f"kernel must be one of {valid}, got {name!r}")
    return KERNELS[name.strip().lower()]


def lattice_density_ratio(kind: int, h_over_dx: float) -> float:
    """Summation density of an infinite uniform square lattice relative to ``rho0``.

    ``sum_j W(|x_i - x_j|, h) dx^2`` (self term included), i.e. ``rho_i / rho0`` for particles
    of mass ``rho0 dx^2`` on the lattice. It differs from 1 because the lattice sum is only a
    quadrature of ``int W dA = 1``; by Poisson summation the excess is ``sum_{k != 0}
    W_hat(2 pi k / dx)``. For Wendland C2 (positive definite, ``W_hat > 0``) the excess is
    positive: about 1.05 % at ``h/dx = 1.3``, falling as ``h/dx`` grows. The cubic spline's
    excess is smaller in this range and changes sign.

    Parameters
    ----------
    kind : int
        :data:`WENDLAND_C2` or :data:`CUBIC_SPLINE`.
    h_over_dx : float
        Ratio ``h / dx`` [-], in ``(0, 10]``.

    Returns
    -------
    float
        ``rho / rho0`` [-].

    Raises
    ------
    InputError
        If ``kind`` is unknown or ``h_over_dx`` is outside ``(0, 10]``.
    """
    if isinstance(kind, bool) or not isinstance(kind, numbers.Integral) or (
        int(kind) not in KERNELS.values()
    ):
        raise InputError(
            f"kernel kind must be one of {sorted(KERNELS.values())} ({KERNELS}), got {kind!r}"
        )
    ratio = positive(h_over_dx, "h_over_dx", "smoothing length over particle spacing")
    if ratio > _LATTICE_H_OVER_DX_MAX:
        raise InputError(
            f"h_over_dx must be at most {_LATTICE_H_OVER_DX_MAX} here, got {ratio!r}"
        )
    return float(_lattice_sum(int(kind), ratio))
