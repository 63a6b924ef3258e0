"""Analytic hydraulics of a horizontal, frictionless, rectangular channel (per unit width, SI).

Everything here is the classical one-dimensional theory: continuity ``q = y v`` (m^2/s), the
specific energy ``E = y + v^2/(2 g)`` (m) and the momentum function (specific force per unit
width and weight) ``M = q^2/(g y) + y^2/2`` (m^2). A hydraulic jump conserves ``q`` and ``M`` and
dissipates energy, which gives Belanger's conjugate-depth relation

    y2 / y1 = (sqrt(1 + 8 F1^2) - 1) / 2,    F1 = v1 / sqrt(g y1).

The empirical length estimates (:func:`jump_length`, :func:`roller_length`) are laboratory
correlations for the classical jump (smooth horizontal bed, wide channel); each documents its
source and the Froude-number range it was fitted to.

All functions are vectorised: they accept floats or array-likes that broadcast together, return a
Python ``float`` when every argument is a scalar and an ``ndarray`` of the broadcast shape
otherwise. Physically meaningless input raises :class:`reference.errors.HydraulicInputError`
(a ``ValueError``) with a one-line message naming the quantity; nothing returns NaN silently.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from reference.errors import HydraulicInputError

__all__ = [
    "GRAVITY",
    "JUMP_LENGTH_METHODS",
    "ROLLER_LENGTH_METHODS",
    "JUMP_CLASSES",
    "BelangerJump",
    "belanger",
    "bore_speed",
    "classify_jump",
    "conjugate_depth_downstream",
    "conjugate_depth_upstream",
    "critical_depth",
    "efficiency",
    "froude_number",
    "head_loss",
    "jump_length",
    "momentum_function",
    "relative_loss",
    "roller_length",
    "specific_energy",
    "subcritical_depth",
    "subcritical_root",
    "velocity_from_froude",
]

GRAVITY: float = 9.81  # m/s^2

FloatOrArray = float | NDArray[np.float64]

# Jump classes against F1 (lower bound inclusive, upper exclusive), as in
# data/jump_classification.csv (Chow 1959 / USBR classification). The test suite checks these
# bounds against that file, so they are kept here rather than read at import time.
JUMP_CLASSES: tuple[tuple[float, float, str], ...] = (
    (1.0, 1.7, "undular"),
    (1.7, 2.5, "weak"),
    (2.5, 4.5, "oscillating"),
    (4.5, 9.0, "steady"),
    (9.0, float("inf"), "strong"),
)

# method -> (F1_min, F1_max) of the data each correlation was fitted to; see the docstrings.
JUMP_LENGTH_METHODS: dict[str, tuple[float, float]] = {
    "silvester": (2.0, 19.0),
    "usbr": (4.5, 13.0),
}
ROLLER_LENGTH_METHODS: dict[str, tuple[float, float]] = {
    "hager": (2.0, 16.0),
    "wang_chanson": (3.8, 10.0),
}


# --------------------------------------------------------------------------------------------
# input handling
# --------------------------------------------------------------------------------------------


def _as_float_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """Convert ``value`` to a float64 array, turning conversion failures into input errors."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise HydraulicInputError(f"{name} must be a real number or array, got {value!r}") from exc
    return arr


def _first_bad(arr: NDArray[np.float64], bad: NDArray[np.bool_]) -> str:
    """Describe the first offending element so the message stays one line for arrays too."""
    idx = int(np.flatnonzero(bad)[0])
    return f"{arr.reshape(-1)[idx]:g}{_where(idx, arr.shape)}"


def _where(flat_index: int, shape: tuple[int, ...]) -> str:
    """' (at index i of an array of shape s)' for arrays, '' for scalars."""
    if len(shape) == 0:
        return ""
    where = np.unravel_index(flat_index, shape)
    where_s = int(where[0]) if len(where) == 1 else tuple(int(i) for i in where)
    return f" (at index {where_s} of an array of shape {shape})"


def _positive(value: ArrayLike, name: str, what: str, unit: str) -> NDArray[np.float64]:
    arr = _as_float_array(value, name)
    bad = ~(np.isfinite(arr) & (arr > 0.0))
    if np.any(bad):
        raise HydraulicInputError(
            f"{name} must be a positive finite {what} in {unit}, got {_first_bad(arr, bad)}"
        )
    return arr


def _finite(value: ArrayLike, name: str, what: str, unit: str) -> NDArray[np.float64]:
    arr = _as_float_array(value, name)
    bad = ~np.isfinite(arr)
    if np.any(bad):
        raise HydraulicInputError(
            f"{name} must be a finite {what} in {unit}, got {_first_bad(arr, bad)}"
        )
    return arr


def _depth(value: ArrayLike, name: str) -> NDArray[np.float64]:
    return _positive(value, name, "depth", "m")


def _gravity(g: ArrayLike) -> NDArray[np.float64]:
    return _positive(g, "g", "gravitational acceleration", "m/s^2")


def _froude(value: ArrayLike, name: str) -> NDArray[np.float64]:
    arr = _as_float_array(value, name)
    bad = ~(np.isfinite(arr) & (arr >= 0.0))
    if np.any(bad):
        raise HydraulicInputError(
            f"{name} must be a non-negative finite Froude number, got {_first_bad(arr, bad)}"
        )
    return arr


def _supercritical(value: ArrayLike, name: str = "F1") -> NDArray[np.float64]:
    """Validate an inflow Froude number for a jump: finite and > 1."""
    arr = _froude(value, name)
    bad = arr <= 1.0
    if np.any(bad):
        raise HydraulicInputError(
            f"no jump: inflow is subcritical ({name} = {_first_bad(arr, bad)} <= 1); "
            "increase v1 or decrease y1"
        )
    return arr


def _all_scalar(*args: Any) -> bool:
    return all(np.ndim(a) == 0 for a in args)


def _out(result: NDArray[np.float64], scalar: bool) -> FloatOrArray:
    return float(result) if scalar else np.asarray(result, dtype=np.float64)


@contextmanager
def _no_fp_errors(context: str) -> Iterator[None]:
    """Turn numpy overflow/invalid operations into input errors instead of inf/NaN results.

    Inputs are validated before computing, so this only triggers for absurd magnitudes (e.g.
    depths near 1e300); underflow is harmless (the result is just tiny) and is ignored.
    """
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
            yield
    except FloatingPointError as exc:
        raise HydraulicInputError(
            f"{context}: input magnitudes overflow double precision ({exc}); rescale the inputs"
        ) from exc


def _depth_ratio(F: NDArray[np.float64]) -> NDArray[np.float64]:
    """Belanger ratio (sqrt(1+8F^2)-1)/2, written as 4F^2/(sqrt(1+8F^2)+1) to avoid cancellation."""
    F2 = F * F
    return 4.0 * F2 / (np.sqrt(1.0 + 8.0 * F2) + 1.0)


def _warn_range(kind: str, method: str, F1: NDArray[np.float64], lo: float, hi: float) -> None:
    outside = (F1 < lo) | (F1 > hi)
    if np.any(outside):
        warnings.warn(
            f"{kind}(method={method!r}) is fitted to {lo:g} <= F1 <= {hi:g}; "
            f"F1 = {_first_bad(F1, outside)} is outside that range, so the value is an "
            "extrapolation",
            UserWarning,
            stacklevel=3,
        )


# --------------------------------------------------------------------------------------------
# basic open-channel quantities
# --------------------------------------------------------------------------------------------


def froude_number(v: ArrayLike, y: ArrayLike, g: ArrayLike = GRAVITY) -> FloatOrArray:
    """Froude number ``F = |v| / sqrt(g y)``.

    Parameters
    ----------
    v : float or array_like
        Depth-averaged velocity in m/s (either sign; the magnitude is used).
    y : float or array_like
        Flow depth in m, > 0.
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    float or ndarray
        Dimensionless Froude number, broadcast shape of the inputs.

    Raises
    ------
    HydraulicInputError
        If ``v`` is not finite, or ``y`` or ``g`` is not positive and finite.
    """
    scalar = _all_scalar(v, y, g)
    v_a = _finite(v, "v", "velocity", "m/s")
    y_a = _depth(y, "y")
    g_a = _gravity(g)
    with _no_fp_errors("froude_number"):
        return _out(np.abs(v_a) / np.sqrt(g_a * y_a), scalar)


def velocity_from_froude(F: ArrayLike, y: ArrayLike, g: ArrayLike = GRAVITY) -> FloatOrArray:
    """Velocity ``v = F sqrt(g y)`` of a flow with Froude number ``F`` and depth ``y``.

    Parameters
    ----------
    F : float or array_like
        Froude number, >= 0 (dimensionless).
    y : float or array_like
        Flow depth in m, > 0.
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    float or ndarray
        Velocity magnitude in m/s, broadcast shape of the inputs.
    """
    scalar = _all_scalar(F, y, g)
    F_a = _froude(F, "F")
    y_a = _depth(y, "y")
    g_a = _gravity(g)
    with _no_fp_errors("velocity_from_froude"):
        return _out(F_a * np.sqrt(g_a * y_a), scalar)


def critical_depth(q: ArrayLike, g: ArrayLike = GRAVITY) -> FloatOrArray:
    """Critical depth ``y_c = (q^2 / g)^(1/3)`` (where the specific energy is minimal).

    Parameters
    ----------
    q : float or array_like
        Discharge per unit width in m^2/s, non-zero (either sign).
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    float or ndarray
        Critical depth in m.
    """
    scalar = _all_scalar(q, g)
    q_a = _finite(q, "q", "discharge per unit width", "m^2/s")
    if np.any(q_a == 0.0):
        # q = 0 would give y_c = 0, which is no flow at all rather than a critical state
        raise HydraulicInputError(
            "q must be a non-zero discharge per unit width in m^2/s, got "
            f"{_first_bad(q_a, q_a == 0.0)}"
        )
    g_a = _gravity(g)
    with _no_fp_errors("critical_depth"):
        return _out(np.cbrt(q_a * q_a / g_a), scalar)


def specific_energy(y: ArrayLike, q: ArrayLike, g: ArrayLike = GRAVITY) -> FloatOrArray:
    """Specific energy ``E = y + q^2 / (2 g y^2)`` (head above the bed).

    Parameters
    ----------
    y : float or array_like
        Flow depth in m, > 0.
    q : float or array_like
        Discharge per unit width in m^2/s (either sign).
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    float or ndarray
        Specific energy in m.
    """
    scalar = _all_scalar(y, q, g)
    y_a = _depth(y, "y")
    q_a = _finite(q, "q", "discharge per unit width", "m^2/s")
    g_a = _gravity(g)
    with _no_fp_errors("specific_energy"):
        return _out(y_a + q_a * q_a / (2.0 * g_a * y_a * y_a), scalar)


def momentum_function(y: ArrayLike, q: ArrayLike, g: ArrayLike = GRAVITY) -> FloatOrArray:
    """Momentum function ``M = q^2 / (g y) + y^2 / 2`` (specific force per unit width).

    ``M`` is conserved across a hydraulic jump on a horizontal frictionless bed.

    Parameters
    ----------
    y : float or array_like
        Flow depth in m, > 0.
    q : float or array_like
        Discharge per unit width in m^2/s (either sign).
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    float or ndarray
        Momentum function in m^2.
    """
    scalar = _all_scalar(y, q, g)
    y_a = _depth(y, "y")
    q_a = _finite(q, "q", "discharge per unit width", "m^2/s")
    g_a = _gravity(g)
    with _no_fp_errors("momentum_function"):
        return _out(q_a * q_a / (g_a * y_a) + 0.5 * y_a * y_a, scalar)


def subcritical_depth(m: ArrayLike, q: ArrayLike, g: ArrayLike = GRAVITY) -> FloatOrArray:
    """The subcritical depth whose momentum function is ``m``: the inverse of
    :func:`momentum_function` on its branch ``y >= y_c``.

    The root of ``q^2 / (g y) + y^2 / 2 = m`` with ``y >= y_c = (q^2/g)^(1/3)``. Downstream of
    a jump on a frictionless horizontal bed this is the depth that a stream carrying the
    momentum function ``m`` settles to once its velocity is uniform and its pressure
    hydrostatic; with ``m`` of the inflow it is Belanger's conjugate depth.

    Parameters
    ----------
    m : float or array_like
        Momentum function in m^2 (``M / g`` for a momentum flux M per unit width and density
        in m^3/s^2), at least the critical minimum ``1.5 y_c^2``.
    q : float or array_like
        Discharge per unit width in m^2/s (either sign; 0 gives ``sqrt(2 m)``).
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    float or ndarray
        Depth in m (broadcast shape of the inputs).

    Raises
    ------
    HydraulicInputError
        If an input is not finite or positive where required, or ``m`` is below the minimum
        ``1.5 y_c^2`` (no stream of discharge q carries so little momentum).
    """
    scalar = _all_scalar(m, q, g)
    m_a = _positive(m, "m", "momentum function", "m^2")
    q_a = _finite(q, "q", "discharge per unit width", "m^2/s")
    g_a = _gravity(g)
    m_a, q_a, g_a = np.broadcast_arrays(m_a, q_a, g_a)
    with _no_fp_errors("subcritical_depth"):
        k = q_a * q_a / g_a  # q^2 / g [m^3]
        m_min = 1.5 * np.cbrt(k) ** 2
        low = m_a < m_min * (1.0 - 1e-12)
        if np.any(low):
            i = int(np.flatnonzero(low.ravel())[0])
            raise HydraulicInputError(
                f"m = {m_a.ravel()[i]!r} m^2 is below the critical minimum 1.5 y_c^2 = "
                f"{m_min.ravel()[i]!r} m^2 for q = {q_a.ravel()[i]!r} m^2/s: no stream "
                f"carries it")
        if scalar:  # the outlet calls this every step: no array machinery on one value
            return subcritical_root(float(m_a), float(k))
        return np.vectorize(subcritical_root, otypes=[np.float64])(m_a, k)


def subcritical_root(m: float, k: float) -> float:
    """The root y >= (k)^(1/3) of ``k/y + y^2/2 = m`` [m] (k = q^2/g [m^3], m [m^2],
    m >= 1.5 k^(2/3) checked by the caller: no input checks, for a caller that runs it every
    step; :func:`subcritical_depth` is the checked form), by Newton from y = sqrt(2 m), above
    the root (k/y > 0): f is convex and increasing for y > y_c, so the iterates fall
    monotonically onto it; at the critical minimum (a double root) they converge linearly, to
    ~sqrt(eps)."""
    yc = k ** (1.0 / 3.0)
    y = math.sqrt(2.0 * m)
    for _ in range(200):
        fp = y - k / (y * y)
        if not fp > 0.0:
            break
        step = (k / y + 0.5 * y * y - m) / fp
        y = max(y - step, yc)
        if abs(step) <= 1e-14 * y:
            break
    return y


# --------------------------------------------------------------------------------------------
# the jump
# --------------------------------------------------------------------------------------------


def conjugate_depth_downstream(y1: ArrayLike, F1: ArrayLike) -> FloatOrArray:
    """Belanger sequent depth ``y2 = y1/2 (sqrt(1 + 8 F1^2) - 1)`` downstream of a jump.

    Parameters
    ----------
    y1 : float or array_like
        Supercritical inflow depth in m, > 0.
    F1 : float or array_like
        Inflow Froude number, > 1.

    Returns
    -------
    float or ndarray
        Subcritical sequent depth ``y2`` in m (> ``y1``).

    Raises
    ------
    HydraulicInputError
        If ``y1`` is not a positive finite depth or ``F1 <= 1`` (no jump forms).
    """
    scalar = _all_scalar(y1, F1)
    y1_a = _depth(y1, "y1")
    F1_a = _supercritical(F1, "F1")
    with _no_fp_errors("conjugate_depth_downstream"):
        return _out(y1_a * _depth_ratio(F1_a), scalar)


def conjugate_depth_upstream(y2: ArrayLike, F2: ArrayLike) -> FloatOrArray:
    """Sequent depth upstream of a jump, ``y1 = y2/2 (sqrt(1 + 8 F2^2) - 1)``.

    Belanger's relation is symmetric in the two states, so the same formula applied with the
    subcritical outflow Froude number ``F2`` gives the supercritical inflow depth.

    Parameters
    ----------
    y2 : float or array_like
        Subcritical outflow depth in m, > 0.
    F2 : float or array_like
        Outflow Froude number, 0 < F2 < 1.

    Returns
    -------
    float or ndarray
        Supercritical sequent depth ``y1`` in m (< ``y2``).

    Raises
    ------
    HydraulicInputError
        If ``y2`` is not a positive finite depth, ``F2 <= 0``, or ``F2 >= 1``.
    """
    scalar = _all_scalar(y2, F2)
    y2_a = _depth(y2, "y2")
    F2_a = _froude(F2, "F2")
    zero = F2_a == 0.0
    if np.any(zero):
        # F2 = 0 (still water downstream) would need an infinitely thin, infinitely fast inflow
        raise HydraulicInputError(
            f"F2 must be a positive Froude number, got {_first_bad(F2_a, zero)}; "
            "still water downstream has no conjugate inflow"
        )
    bad = F2_a >= 1.0
    if np.any(bad):
        raise HydraulicInputError(
            "no jump: inflow would have to be supercritical, but the outflow is not subcritical "
            f"(F2 = {_first_bad(F2_a, bad)} >= 1); decrease v2 or increase y2"
        )
    with _no_fp_errors("conjugate_depth_upstream"):
        return _out(y2_a * _depth_ratio(F2_a), scalar)


def head_loss(y1: ArrayLike, y2: ArrayLike) -> FloatOrArray:
    """Energy head dissipated in a jump, ``E_L = (y2 - y1)^3 / (4 y1 y2)``.

    Valid for a Belanger pair ``(y1, y2)``; it equals ``E1 - E2`` but avoids the cancellation of
    subtracting two nearly equal energies for weak jumps.

    Parameters
    ----------
    y1, y2 : float or array_like
        Sequent depths in m, ``0 < y1 < y2``.

    Returns
    -------
    float or ndarray
        Head loss in m (> 0).

    Raises
    ------
    HydraulicInputError
        If a depth is not positive and finite or ``y2 <= y1``.
    """
    scalar = _all_scalar(y1, y2)
    y1_a = _depth(y1, "y1")
    y2_a = _depth(y2, "y2")
    y1_b, y2_b = np.broadcast_arrays(y1_a, y2_a)
    bad = y2_b <= y1_b
    if np.any(bad):
        idx = int(np.flatnonzero(bad)[0])
        raise HydraulicInputError(
            f"y2 must exceed y1 (a jump raises the depth), got y1 = {y1_b.reshape(-1)[idx]:g}, "
            f"y2 = {y2_b.reshape(-1)[idx]:g}{_where(idx, y1_b.shape)}; "
            "swap them or give the sequent depth"
        )
    with _no_fp_errors("head_loss"):
        dy = y2_b - y1_b
        return _out(dy * dy * dy / (4.0 * y1_b * y2_b), scalar)


def relative_loss(F1: ArrayLike) -> FloatOrArray:
    """Fraction of the inflow specific energy dissipated, ``E_L / E1``, from ``F1`` alone.

    With ``r = y2/y1 = (sqrt(1 + 8 F1^2) - 1)/2`` and ``E1 = y1 (1 + F1^2/2)``,
    ``E_L / E1 = (r - 1)^3 / (4 r (1 + F1^2/2))``. ``r - 1`` is evaluated as
    ``4 (F1^2 - 1) / (sqrt(1 + 8 F1^2) + 3)`` so weak jumps keep full relative precision.

    Parameters
    ----------
    F1 : float or array_like
        Inflow Froude number, > 1.

    Returns
    -------
    float or ndarray
        Dimensionless ``E_L / E1`` in (0, 1).
    """
    scalar = _all_scalar(F1)
    F1_a = _supercritical(F1, "F1")
    with _no_fp_errors("relative_loss"):
        F2 = F1_a * F1_a
        s = np.sqrt(1.0 + 8.0 * F2)
        r = 4.0 * F2 / (s + 1.0)
        rm1 = 4.0 * (F1_a - 1.0) * (F1_a + 1.0) / (s + 3.0)
        return _out(rm1 * rm1 * rm1 / (4.0 * r * (1.0 + 0.5 * F2)), scalar)


def efficiency(F1: ArrayLike) -> FloatOrArray:
    """Jump efficiency ``E2 / E1 = 1 - E_L / E1`` (dimensionless), see :func:`relative_loss`.

    Parameters
    ----------
    F1 : float or array_like
        Inflow Froude number, > 1.

    Returns
    -------
    float or ndarray
        ``E2 / E1`` in (0, 1).
    """
    scalar = _all_scalar(F1)
    loss = np.asarray(relative_loss(F1), dtype=np.float64)
    return _out(1.0 - loss, scalar)


def bore_speed(
    h_ahead: ArrayLike,
    u_ahead: ArrayLike,
    h_behind: ArrayLike,
    g: ArrayLike = GRAVITY,
    *,
    direction: int = 1,
) -> FloatOrArray:
    """Lab-frame speed of a bore (moving hydraulic jump) from the Rankine–Hugoniot conditions.

    The bore advances into the still-undisturbed state ``(h_ahead, u_ahead)`` and leaves the
    deeper state of depth ``h_behind`` behind it. Mass and momentum conservation across the
    front give, for the flow speed relative to the front on the ahead side,

        (u_ahead - s)^2 = g h_behind (h_ahead + h_behind) / (2 h_ahead),

    so ``s = u_ahead + direction * sqrt(g h_behind (h_ahead + h_behind) / (2 h_ahead))``.

    Sign convention: ``x`` points downstream; all velocities, including the returned ``s``, are
    signed along ``+x``. ``direction=+1`` (default) is a bore whose front faces ``+x`` (the
    undisturbed water lies at larger ``x``, e.g. a dam-break bore running downstream);
    ``direction=-1`` is a bore whose front faces ``-x`` (undisturbed water upstream, e.g. a surge
    running upstream after a gate closes). Equivalently, a ``-x`` bore can be computed with
    ``direction=+1`` on the mirrored problem: ``-bore_speed(h_ahead, -u_ahead, h_behind)``.

    A stationary Belanger jump is a ``-x`` facing bore of zero speed:
    ``bore_speed(y1, v1, y2, direction=-1) == 0`` (equivalently
    ``bore_speed(y1, -v1, y2) == 0``) when ``y2`` is the sequent depth of ``(y1, v1)``.

    Parameters
    ----------
    h_ahead : float or array_like
        Depth of the undisturbed state the bore moves into, in m, > 0.
    u_ahead : float or array_like
        Velocity of that state in m/s (signed along +x).
    h_behind : float or array_like
        Depth behind the front in m, > ``h_ahead``.
    g : float or array_like, optional
        Gravitational acceleration in m/s^2, > 0.
    direction : {+1, -1}, keyword-only
        Which way the front faces / propagates relative to the water ahead.

    Returns
    -------
    float or ndarray
        Front speed ``s`` in m/s along +x.

    Raises
    ------
    HydraulicInputError
        For non-positive or non-finite depths, a non-finite velocity, ``g <= 0``,
        ``h_behind <= h_ahead`` (that would be a rarefaction, not a bore), or a ``direction``
        other than +1 / -1.
    """
    if direction not in (1, -1):
        raise HydraulicInputError(f"direction must be +1 or -1, got {direction!r}")
    scalar = _all_scalar(h_ahead, u_ahead, h_behind, g)
    ha = _depth(h_ahead, "h_ahead")
    ua = _finite(u_ahead, "u_ahead", "velocity", "m/s")
    hb = _depth(h_behind, "h_behind")
    g_a = _gravity(g)
    ha_b, hb_b = np.broadcast_arrays(ha, hb)
    bad = hb_b <= ha_b
    if np.any(bad):
        idx = int(np.flatnonzero(bad)[0])
        raise HydraulicInputError(
            f"h_behind must exceed h_ahead for a bore, got h_ahead = {ha_b.reshape(-1)[idx]:g}, "
            f"h_behind = {hb_b.reshape(-1)[idx]:g}{_where(idx, ha_b.shape)}; "
            "a depth drop is a rarefaction, not a bore"
        )
    with _no_fp_errors("bore_speed"):
        rel = np.sqrt(g_a * hb_b * (ha_b + hb_b) / (2.0 * ha_b))
        return _out(ua + direction * rel, scalar)


# --------------------------------------------------------------------------------------------
# empirical lengths and classification
# --------------------------------------------------------------------------------------------


def _check_method(method: str, methods: dict[str, tuple[float, float]], what: str) -> None:
    if method not in methods:
        raise HydraulicInputError(
            f"unknown {what} method {method!r}; valid methods are {', '.join(sorted(methods))}"
        )


def jump_length(y1: ArrayLike, F1: ArrayLike, method: str = "silvester") -> FloatOrArray:
    """Empirical length ``L_j`` of a classical hydraulic jump (toe to end of the surface rise).

    Parameters
    ----------
    y1 : float or array_like
        Inflow depth in m, > 0.
    F1 : float or array_like
        Inflow Froude number, > 1.
    method : {"silvester", "usbr"}
        Which correlation to use.

    Returns
    -------
    float or ndarray
        Jump length in m.

    Raises
    ------
    HydraulicInputError
        For an unknown method, a bad depth, or ``F1 <= 1``.

    Warns
    -----
    UserWarning
        If any ``F1`` lies outside the fitted range of the chosen method (the range is
        named in the message); the formula is then extrapolated.

    Notes
    -----
    ``"silvester"`` (default)
        Silvester, R. (1964). Hydraulic jump in all shapes of horizontal channels. *J. Hydraulics
        Division, ASCE* 90(HY1), 23-55: ``L_j / y1 = 9.75 (F1 - 1)^1.01`` for a rectangular
        channel, a fit to laboratory free-jump data (largely the USBR tests). The warning
        range ``2 <= F1 <= 19`` is the approximate span of those data, not a bound stated by
        Silvester; treat it as indicative.
    ``"usbr"``
        Peterka, A. J. (1958). *Hydraulic Design of Stilling Basins and Energy Dissipators*,
        USBR Engineering Monograph 25 (free-jump curve, basin I; reproduced in Chow 1959,
        *Open-Channel Hydraulics*, sec. 15-4): ``L_j ~= 6.1 y2`` over the flat part of the
        curve, ``4.5 <= F1 <= 13``; below ``F1 = 4.5`` the measured ``L_j / y2`` falls off
        (down to about 4 near ``F1 = 2``), so the formula overestimates weak jumps. Some
        textbooks round this to ``L_j ~= 6 y2`` for ``4 < F1 < 20``.

    The two estimates agree to a few per cent in the steady-jump range, e.g. ``F1 = 8`` gives
    ``L_j / y1 = 69.6`` (Silvester) and ``66.0`` (USBR). Jump lengths are inherently uncertain
    (the end of the jump is a judgement on a fluctuating surface), typically by +-10 %.
    """
    _check_method(method, JUMP_LENGTH_METHODS, "jump_length")
    scalar = _all_scalar(y1, F1)
    y1_a = _depth(y1, "y1")
    F1_a = _supercritical(F1, "F1")
    _warn_range("jump_length", method, F1_a, *JUMP_LENGTH_METHODS[method])
    with _no_fp_errors("jump_length"):
        if method == "silvester":
            length = 9.75 * y1_a * (F1_a - 1.0) ** 1.01
        else:  # "usbr"
            length = 6.1 * y1_a * _depth_ratio(F1_a)
    return _out(length, scalar)


def roller_length(y1: ArrayLike, F1: ArrayLike, method: str = "hager") -> FloatOrArray:
    """Empirical length ``L_r`` of the surface roller of a classical hydraulic jump.

    Parameters
    ----------
    y1 : float or array_like
        Inflow depth in m, > 0.
    F1 : float or array_like
        Inflow Froude number, > 1.
    method : {"hager", "wang_chanson"}
        Which correlation to use.

    Returns
    -------
    float or ndarray
        Roller length in m.

    Raises
    ------
    HydraulicInputError
        For an unknown method, a bad depth, or ``F1 <= 1``; for ``"hager"`` also where the fit
        is not positive, ``F1 <= 20 artanh(12/160) ~= 1.503`` (undular jumps have no roller,
        and a negative length must not leak into a domain size).

    Warns
    -----
    UserWarning
        If any ``F1`` lies outside the fitted range of the chosen method (the range is
        named in the message); the formula is then extrapolated.

    Notes
    -----
    ``"hager"`` (default)
        Hager, W. H., Bremen, R. & Kawagoshi, N. (1990). Classical hydraulic jump: length of
        roller. *J. Hydraulic Research* 28(5), 591-608: ``L_r / y1 = -12 + 160 tanh(F1 / 20)``
        for wide channels (``y1 / b < 0.1``); validity ``2 <= F1 <= 16`` as the fit is
        commonly quoted in later reviews of roller data.
    ``"wang_chanson"``
        Wang, H. & Chanson, H. (2016). Self-similarity and scale effects in physical modelling
        of hydraulic jump roller dynamics, air entrainment and turbulent scales. *Environmental
        Fluid Mechanics* 16: linear fit ``L_r / y1 = 6 (F1 - 1)`` to their roller data,
        ``3.8 <= F1 <= 10`` (the Froude numbers they tested).

    In their common range the two agree to about 10 %, e.g. ``F1 = 5``: ``L_r / y1 = 27.2``
    (Hager) and ``24`` (Wang & Chanson); roller lengths are shorter than jump lengths
    (:func:`jump_length`).
    """
    _check_method(method, ROLLER_LENGTH_METHODS, "roller_length")
    scalar = _all_scalar(y1, F1)
    y1_a = _depth(y1, "y1")
    F1_a = _supercritical(F1, "F1")
    _warn_range("roller_length", method, F1_a, *ROLLER_LENGTH_METHODS[method])
    with _no_fp_errors("roller_length"):
        if method == "hager":
            ratio = -12.0 + 160.0 * np.tanh(F1_a / 20.0)
            bad = ratio <= 0.0
            if np.any(bad):
                raise HydraulicInputError(
                    "roller_length(method='hager') is not positive for F1 <= 1.503 (undular "
                    f"jumps have no roller), got F1 = {_first_bad(F1_a, bad)}; use F1 >= 2"
                )
            length = y1_a * ratio
        else:  # "wang_chanson"
            length = 6.0 * y1_a * (F1_a - 1.0)
    return _out(length, scalar)


def classify_jump(F1: float) -> str:
    """Classical jump type for an inflow Froude number (smooth horizontal rectangular channel).

    Classes (Chow 1959 / USBR; ``data/jump_classification.csv``), lower bound inclusive:
    ``"undular"`` 1 < F1 < 1.7, ``"weak"`` 1.7-2.5, ``"oscillating"`` 2.5-4.5,
    ``"steady"`` 4.5-9, ``"strong"`` F1 >= 9.

    Parameters
    ----------
    F1 : float
        Inflow Froude number, scalar, > 1.

    Returns
    -------
    str
        One of ``"undular"``, ``"weak"``, ``"oscillating"``, ``"steady"``, ``"strong"``.

    Raises
    ------
    HydraulicInputError
        If ``F1`` is not a scalar, not finite, or ``F1 <= 1`` (no jump).
    """
    if np.ndim(F1) != 0:
        raise HydraulicInputError(
            f"F1 must be a scalar Froude number for classify_jump, got shape {np.shape(F1)}"
        )
    value = float(_supercritical(F1, "F1"))
    for lo, hi, name in JUMP_CLASSES:
        if lo <= value < hi:
            return name
    raise AssertionError("unreachable: JUMP_CLASSES covers (1, inf)")  # pragma: no cover


# --------------------------------------------------------------------------------------------
# scalar convenience
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BelangerJump:
    """Both states and the energy budget of a stationary hydraulic jump (per unit width, SI).

    Attributes
    ----------
    y1, v1, F1 : float
        Inflow depth (m), velocity (m/s) and Froude number.
    q : float
        Discharge per unit width, m^2/s (``y1 v1``; carries the sign of ``v1``).
    y2, v2, F2 : float
        Outflow (sequent) depth (m), velocity (m/s) and Froude number.
    E1, E2 : float
        Specific energies up- and downstream, m.
    EL : float
        Head loss ``(y2 - y1)^3 / (4 y1 y2)``, m.
    EL_over_E1 : float
        Relative loss ``EL / E1``.
    efficiency : float
        ``E2 / E1 = 1 - EL / E1``.
    """

    y1: float
    v1: float
    F1: float
    q: float
    y2: float
    v2: float
    F2: float
    E1: float
    E2: float
    EL: float
    EL_over_E1: float
    efficiency: float

    def to_dict(self) -> dict[str, float]:
        """Return the fields as a plain ``{name: float}`` dict (e.g. for JSON reports)."""
        return {k: float(v) for k, v in asdict(self).items()}


def belanger(y1: float, v1: float, g: float = GRAVITY) -> BelangerJump:
    """Solve a stationary hydraulic jump from its inflow state.

    Parameters
    ----------
    y1 : float
        Inflow depth in m, > 0.
    v1 : float
        Inflow velocity in m/s; its magnitude must give ``F1 > 1``.
    g : float, optional
        Gravitational acceleration in m/s^2, > 0.

    Returns
    -------
    BelangerJump
        Depths, velocities, Froude numbers and energies on both sides of the jump.

    Raises
    ------
    HydraulicInputError
        For non-scalar or invalid input, or a subcritical inflow (``F1 <= 1``).
    """
    for name, val in (("y1", y1), ("v1", v1), ("g", g)):
        if np.ndim(val) != 0:
            raise HydraulicInputError(
                f"{name} must be a scalar for belanger(), got shape {np.shape(val)}; "
                "use the vectorised functions for arrays"
            )
    y1_f = float(_depth(y1, "y1"))
    v1_f = float(_finite(v1, "v1", "velocity", "m/s"))
    g_f = float(_gravity(g))
    F1 = float(froude_number(v1_f, y1_f, g_f))
    if F1 <= 1.0:
        raise HydraulicInputError(
            f"no jump: inflow is subcritical (F1 = {F1:g} <= 1); increase v1 or decrease y1"
        )
    q = y1_f * v1_f
    y2 = float(conjugate_depth_downstream(y1_f, F1))
    v2 = q / y2
    F2 = float(froude_number(v2, y2, g_f))
    E1 = float(specific_energy(y1_f, q, g_f))
    E2 = float(specific_energy(y2, q, g_f))
    EL = float(head_loss(y1_f, y2))
    EL_over_E1 = EL / E1
    return BelangerJump(
        y1=y1_f,
        v1=v1_f,
        F1=F1,
        q=q,
        y2=y2,
        v2=v2,
        F2=F2,
        E1=E1,
        E2=E2,
        EL=EL,
        EL_over_E1=EL_over_E1,
        efficiency=1.0 - EL_over_E1,
    )
