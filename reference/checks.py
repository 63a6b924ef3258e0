"""Input checks shared by every package: one rule per kind of quantity.

A real scalar (finite; positive where a length, a time, a density or a coefficient must be),
a finite 1D array (of a given length), a strictly increasing one. Each raises the error class
its caller names (:class:`reference.errors.InputError` unless said; the analytic references
raise :class:`reference.errors.HydraulicInputError`, its subclass for what a scene says) with
one line that names the quantity, says what it is and shows the value.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike, NDArray

from reference.errors import InputError

__all__ = ["finite_array", "increasing_array", "positive", "real_scalar"]


def real_scalar(value: object, name: str, what: str, *, positive: bool = False,
                error: type[InputError] = InputError) -> float:
    """``value`` as a finite float (positive with ``positive``); ``what`` says what it is
    (a unit or a meaning), ``error`` is the class raised. A 0-d NumPy array of numbers (what
    NumPy's reductions and the analytic references return) counts as its number."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{name} must be a real number ({what}), got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (positive and v <= 0.0):
        req = "finite and positive" if positive else "finite"
        raise error(f"{name} must be {req} ({what}), got {v!r}")
    return v


def positive(value: object, name: str, what: str,
             error: type[InputError] = InputError) -> float:
    """``value`` as a finite, positive float (:func:`real_scalar` with ``positive``)."""
    return real_scalar(value, name, what, positive=True, error=error)


def finite_array(value: ArrayLike, name: str, n: int | None = None) -> NDArray[np.float64]:
    """``value`` as a finite 1D float64 array (of length ``n`` if given)."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a numeric array, got {value!r}") from exc
    if a.ndim != 1:
        raise InputError(f"{name} must be a 1D array, got shape {a.shape}")
    if n is not None and a.shape[0] != n:
        raise InputError(f"{name} must have {n} entries (one per particle), got "
                         f"{a.shape[0]}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise InputError(f"{name} has a non-finite entry at index {bad[0]} "
                         f"({a[bad[0]]!r})")
    return a


def increasing_array(value: ArrayLike, name: str) -> NDArray[np.float64]:
    """``value`` as a non-empty, strictly increasing finite 1D float64 array."""
    a = finite_array(value, name)
    if a.size < 1 or np.any(np.diff(a) <= 0.0):
        raise InputError(f"{name} must be non-empty and strictly increasing [m]")
    return a
