"""Measuring a hydraulic jump, whatever computed it: depth profiles and time series in, the
toe, the jump's end and lengths, steadiness and uncertainty out (data only; no plotting).

The SPH flume and reservoir release (:mod:`sph.scenarios.flume`, :mod:`sph.scenarios.reservoir`,
whose particle work, the free surface and the fluxes, is :mod:`sph.measurement.jump_diagnostics`),
the 1D model
(:mod:`reference.swe1d`) and the PyClaw peer measure with these functions. Inputs are plain
arrays, SI units: column (or cell) centres ``x`` [m], increasing, and depths [m] (NaN where a
column holds no water); times ``t`` [s] and a sampled series. Bad input raises
:class:`reference.errors.InputError` naming the argument; a jump that is absent from
the data (a measurement, not an input error) gives NaN plus a flag or a reason, never an
exception.

Choices (each is a keyword argument with the default below):

* Toe (:func:`toe_position`): the most upstream interpolated x where the depth rises through
  ``y1 + TOE_FRACTION (y2 - y1)``, ``TOE_FRACTION = 0.2``, and stays above it for ``TOE_PERSIST
  = 3`` valid columns, with a column below it upstream (the supercritical inflow; optionally
  checked against the critical depth). 0.2 sits near the start of the rise (the lab toe) yet
  ``0.2 (y2 - y1) >= 0.2 y1`` (``y2 >= 2 y1`` for ``F1 >= 1.75``), i.e. >= 2 dx at ``y1 = 10 dx``:
  four times the +-dx/2 quantisation of an SPH surface. ``reference.peers.pyclaw_jump`` uses 0.5
  (the mid-depth crossing, :func:`first_rise` with ``persist = 1``); pass ``fraction=0.5`` to
  compare toe positions with it. The crossing itself is :func:`first_rise`.
* Jump end (:func:`jump_end`): the first x downstream of the toe where the depth reaches
  ``END_FRACTION y2 = 0.95 y2``; ``roller_length = x_end - x_toe`` (surface-profile roller
  length, cf. :func:`reference.hydraulics.roller_length`). That is a per-state measure: a
  roller crest reaches 0.95 y2 long before the surface levels out.
* A captured shock (:func:`locate_shock`): a shock-capturing 1D model smears the jump over two
  or three cells and the roller has no length; its toe is where the free surface crosses the
  mean of the levels two cells either side of the steepest rise (linear interpolation, so it
  moves continuously with the shock); :func:`momentum_mismatch` is the Rankine-Hugoniot check.
* Lengths of the time-averaged jump, as the literature measures them: the jump length
  (:func:`levelling_point`) from the mean toe to the first x from which the mean surface
  stays within ``LEVEL_BAND = 2 %`` of y2 with a slope below ``LEVEL_SLOPE = 0.02`` (fitted
  over y2/2) up to the end of the reach; the end of the rise (:func:`rise_end`); the roller
  length (:func:`stagnation_point`) from the mean toe to the surface stagnation point (Hager,
  Bremen & Kawagoshi 1990), where the mean velocity of the surface layer turns from reverse to
  forward for good.
* Steady state (:func:`steady_window`): drift of a trailing window = difference of the means of
  its two halves; the state is steady from the start of the earliest window after which *every*
  full trailing window has ``|mean_2 - mean_1| <= max(rel_tol |mean|, abs_tol)``.
* Uncertainty (:func:`time_statistics`): mean +- std over the steady window, and the standard
  error from non-overlapping batch means (``floor(sqrt N)`` batches), never below the iid value
  ``std / sqrt(N)``; ``n_eff = (std / sem)^2``. NaN samples are dropped and counted.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from reference.checks import finite_array, increasing_array, real_scalar
from reference.errors import InputError
from reference.hydraulics import GRAVITY, critical_depth, momentum_function

__all__ = [
    "END_FRACTION", "TOE_FRACTION", "TOE_PERSIST", "JumpLocation", "MeanLength",
    "ShockLocation", "SteadyWindow", "TimeStatistics", "first_rise", "jump_end",
    "levelling_point", "local_slope", "locate_jump", "locate_shock", "momentum_mismatch",
    "rise_end", "stagnation_point", "steady_window", "time_average", "time_statistics",
    "toe_position", "valid_columns",
]

TOE_FRACTION: float = 0.2  # toe at y1 + 0.2 (y2 - y1) (module docstring)
TOE_PERSIST: int = 3  # valid columns the depth must stay above the toe threshold
END_FRACTION: float = 0.95  # jump end where the depth reaches 0.95 y2
MIN_HALF_SAMPLES: int = 3  # finite samples each half-window needs in steady_window
LEVEL_BAND: float = 0.02  # levelled: mean depth within 2 % of y2 (levelling_point) ...
LEVEL_SLOPE: float = 0.02  # ... and |mean surface slope| <= 0.02 ...
LEVEL_BASE_Y2: float = 0.5  # ... the slope fitted over y2 / 2


# --- input checks (reference.checks) ----------------------------------------------------


def valid_columns(x_centres: ArrayLike, depth_: ArrayLike) -> tuple[NDArray[np.float64],
                                                                 NDArray[np.float64]]:
    """Valid (finite-depth) columns of a profile, x increasing."""
    xc = increasing_array(x_centres, "x_centres")
    d = np.asarray(depth_, dtype=np.float64)
    if d.shape != xc.shape:
        raise InputError(f"depth must have the shape of x_centres {xc.shape}, got "
                         f"{d.shape}")
    ok = np.isfinite(d)
    return xc[ok], d[ok]


def _rise_start(depth: NDArray[np.float64], level: float, persist: int) -> int:
    """Index of the first column of the first run of at least ``persist`` columns at or above
    ``level``; -1 if there is none."""
    above = (depth >= level).astype(np.int8)
    step = np.diff(np.concatenate(([0], above, [0])))
    starts = np.flatnonzero(step == 1)
    ends = np.flatnonzero(step == -1)  # runs above the level: [starts[r], ends[r])
    runs = starts[ends - starts >= persist]
    return int(runs[0]) if runs.size else -1


def _crossing(x: NDArray[np.float64], depth: NDArray[np.float64], i: int, level: float) -> float:
    """x where the depth crosses ``level`` between columns i - 1 and i (linear)."""
    return float(x[i - 1] + (level - depth[i - 1]) * (x[i] - x[i - 1])
                 / (depth[i] - depth[i - 1]))


def first_rise(x: ArrayLike, depth: ArrayLike, level: float, persist: int = TOE_PERSIST
               ) -> float:
    """First x where the depth rises through ``level`` and stays at or above it for
    ``persist`` columns, interpolated linearly; NaN if it never does or the first column is
    already above (the rise lies upstream of the window).

    Parameters
    ----------
    x, depth : array_like, shape (m,)
        Column or cell centres [m] (increasing) and depths [m].
    level : float
        Depth threshold [m].
    persist : int
        Columns the depth must stay at or above ``level`` (1: the plain crossing).

    Returns
    -------
    float
        x [m] of the rise, or NaN.
    """
    xa, d = np.asarray(x, dtype=np.float64), np.asarray(depth, dtype=np.float64)
    i = _rise_start(d, level, persist)
    return _crossing(xa, d, i, level) if i > 0 else math.nan


def _find_toe(x_centres: ArrayLike, depth_: ArrayLike, y1: float, y2: float, fraction: float,
              persist: int, q: float | None, g: float) -> tuple[float, str]:
    """Toe position [m] (NaN if none) and the reason when there is none ('' otherwise)."""
    if not 0.0 < fraction < 1.0:
        raise InputError(f"fraction must lie in (0, 1), got {fraction!r}")
    if isinstance(persist, bool) or not isinstance(persist, numbers.Integral) or persist < 1:
        raise InputError(f"persist must be an integer >= 1, got {persist!r}")
    xv, dv = valid_columns(x_centres, depth_)
    if not (math.isfinite(y1) and math.isfinite(y2) and 0.0 < y1 < y2):
        return math.nan, f"no jump: need finite 0 < y1 < y2, got y1 = {y1!r}, y2 = {y2!r}"
    if xv.size < 2:
        return math.nan, "fewer than 2 columns hold water"
    level = y1 + fraction * (y2 - y1)
    i = _rise_start(dv, level, persist)
    if i < 0:
        return math.nan, (f"the depth never stays above y1 + {fraction:g} (y2 - y1) = "
                          f"{level:.4g} m for {persist} columns: no jump in the window")
    if i == 0:
        return math.nan, ("the depth at the upstream end already exceeds the toe level: the "
                          "toe lies upstream of the window, or the jump is drowned")
    if q is not None and not np.any(dv[:i] < float(critical_depth(q, g))):
        return math.nan, "no supercritical inflow upstream of the rise (depth >= critical)"
    return _crossing(xv, dv, i, level), ""


def toe_position(x_centres: ArrayLike, depth: ArrayLike, y1: float, y2: float, *,
                 fraction: float = TOE_FRACTION, persist: int = TOE_PERSIST,
                 q: float | None = None, g: float = GRAVITY) -> float:
    """Jump toe: the most upstream rise of the depth through ``y1 + fraction (y2 - y1)``.

    Parameters
    ----------
    x_centres : array_like, shape (m,)
        Column centres [m], strictly increasing.
    depth : array_like, shape (m,)
        Depths [m]; NaN columns (no water) are skipped.
    y1, y2 : float
        Inflow and sequent depth [m] (measured or Belanger).
    fraction : float, optional
        Toe level as a fraction of the rise, in (0, 1); default 0.2 (module docstring).
    persist : int, optional
        The depth must stay at or above the level for this many consecutive valid columns
        (so a single splash column upstream is not a toe); default 3.
    q, g : float, optional
        If ``q`` [m^2/s] is given, some column upstream of the rise must also be below the
        critical depth ``(q^2/g)^(1/3)``.

    Returns
    -------
    float
        ``x_toe`` [m], linearly interpolated between the last column below the level and the
        first above it; NaN if there is no jump in the window (:func:`locate_jump` says why).
    """
    return _find_toe(x_centres, depth, y1, y2, fraction, persist, q, g)[0]


def jump_end(x_centres: ArrayLike, depth: ArrayLike, y2: float, x_toe: float, *,
             fraction: float = END_FRACTION) -> float:
    """End of the surface rise: first x > ``x_toe`` where the depth reaches ``fraction y2``.

    Parameters
    ----------
    x_centres, depth : array_like, shape (m,)
        Column centres [m] (increasing) and depths [m] (NaN skipped).
    y2 : float
        Sequent depth [m].
    x_toe : float
        Toe position [m] (:func:`toe_position`).
    fraction : float, optional
        Default 0.95.

    Returns
    -------
    float
        ``x_end`` [m], interpolated between the last valid column below the level and the first
        at or above it; NaN if ``x_toe`` or ``y2`` is NaN or the level is not reached.
    """
    if not 0.0 < fraction <= 1.0:
        raise InputError(f"fraction must lie in (0, 1], got {fraction!r}")
    xv, dv = valid_columns(x_centres, depth)
    if not (math.isfinite(x_toe) and math.isfinite(y2) and y2 > 0.0):
        return math.nan
    level = fraction * y2
    hit = np.flatnonzero((xv > x_toe) & (dv >= level))
    if hit.size == 0:
        return math.nan
    i = int(hit[0])
    if i == 0 or dv[i - 1] >= level:
        return float(xv[i])
    return float(xv[i - 1] + (level - dv[i - 1]) * (xv[i] - xv[i - 1]) / (dv[i] - dv[i - 1]))


@dataclass(frozen=True)
class JumpLocation:
    """Where the jump is in a depth profile.

    Attributes
    ----------
    x_toe, x_end : float
        Toe and end of the surface rise [m]; NaN when not found.
    roller_length : float
        ``x_end - x_toe`` [m] (surface-profile roller length); NaN unless both are found.
    toe_found, end_found : bool
        Flags.
    reason : str
        Why something was not found ('' when both were).
    """

    x_toe: float
    x_end: float
    roller_length: float
    toe_found: bool
    end_found: bool
    reason: str


def locate_jump(x_centres: ArrayLike, depth: ArrayLike, y1: float, y2: float, *,
                toe_fraction: float = TOE_FRACTION, end_fraction: float = END_FRACTION,
                persist: int = TOE_PERSIST, q: float | None = None,
                g: float = GRAVITY) -> JumpLocation:
    """Toe, end and roller length with flags (:func:`toe_position`, :func:`jump_end`).

    Never raises for a missing jump (only for malformed arguments); see :class:`JumpLocation`.
    """
    x_toe, reason = _find_toe(x_centres, depth, y1, y2, toe_fraction, persist, q, g)
    x_end = jump_end(x_centres, depth, y2, x_toe, fraction=end_fraction)
    if math.isfinite(x_toe) and not math.isfinite(x_end):
        reason = f"the depth never reaches {end_fraction:g} y2 downstream of the toe"
    return JumpLocation(x_toe=x_toe, x_end=x_end, roller_length=x_end - x_toe,
                        toe_found=math.isfinite(x_toe), end_found=math.isfinite(x_end),
                        reason=reason)


# --- captured shocks (1D) ----------------------------------------------------------------


@dataclass(frozen=True)
class ShockLocation:
    """A captured shock (the 1D model's jump) found on a profile.

    Attributes
    ----------
    x_toe : float
        Shock position [m].
    index : int
        Cell i of the steepest rise (between cells i and i+1).
    y_up, y_down : float
        Sequent depths [m]: depth ``width`` cells upstream of the rise and downstream of it.
    rise : float
        Free-surface rise across the jump [m].
    """

    x_toe: float
    index: int
    y_up: float
    y_down: float
    rise: float


def locate_shock(x: np.ndarray, h: np.ndarray, z: np.ndarray | None = None, width: int = 6,
                toe_width: int = 2, min_ratio: float = 1.05) -> ShockLocation | None:
    """Find the captured shock on a 1D profile (the steepest rise), or None if there is none.

    Parameters
    ----------
    x, h : ndarray, shape (n,)
        Cell centres [m] and depths [m].
    z : ndarray, shape (n,), optional
        Bed level [m] (default flat); the rise is measured on eta = h + z so a bed step is not
        mistaken for a jump.
    width : int
        Cells on each side of the steepest rise skipped before the sequent depths are read
        (the captured shock and its relaxation span about six cells at y2 within 0.01 %).
    toe_width : int
        Half-width (cells) of the window whose mid-level crossing is the toe: narrow, so a
        sloping free surface beside the shock (a bump's lee side) does not shift it.
    min_ratio : float
        Smallest y_down/y_up that counts as a jump.

    Returns
    -------
    ShockLocation or None
    """
    eta = h if z is None else h + z
    d = np.diff(eta)
    if d.size == 0:
        return None
    i = int(np.argmax(d))
    iu = max(i - width, 0)
    idn = min(i + 1 + width, h.size - 1)
    y_up, y_down = float(h[iu]), float(h[idn])
    if not (d[i] > 0 and y_down > min_ratio * y_up):
        return None
    tu = max(i - toe_width + 1, 0)
    td = min(i + toe_width, h.size - 1)
    mid = 0.5 * (eta[tu] + eta[td])
    above = np.nonzero(eta[tu:td + 1] >= mid)[0]
    j = max(tu + int(above[0]), tu + 1)
    e0, e1 = eta[j - 1], eta[j]
    frac = 0.5 if e1 == e0 else float(np.clip((mid - e0) / (e1 - e0), 0.0, 1.0))
    x_toe = float(x[j - 1] + frac * (x[j] - x[j - 1]))
    return ShockLocation(x_toe, i, y_up, y_down, float(eta[idn] - eta[iu]))


def momentum_mismatch(y_up: float, y_down: float, q: float, g: float = GRAVITY) -> float:
    """Relative Rankine-Hugoniot defect |M(y_down) - M(y_up)| / M(y_up) (dimensionless)."""
    m_up = float(momentum_function(y_up, q, g))
    return abs(float(momentum_function(y_down, q, g)) - m_up) / m_up


# --- lengths of the time-averaged jump --------------------------------------------------


@dataclass(frozen=True)
class MeanLength:
    """A length measured on a time-averaged profile, from the toe to an end point.

    Attributes
    ----------
    x_end : float
        End point [m]; NaN when not found.
    length : float
        ``x_end - x_toe`` [m]; NaN when not found.
    found : bool
        Whether the end point was found.
    reason : str
        Why not ('' when found).
    """

    x_end: float
    length: float
    found: bool
    reason: str


def _not_found(reason: str) -> MeanLength:
    return MeanLength(math.nan, math.nan, False, reason)


def _mean_profile(x: ArrayLike, values: ArrayLike, name: str
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Columns of a window-mean profile that hold a value (NaN: no sample), x increasing."""
    xc = increasing_array(x, "x")
    v = np.asarray(values, dtype=np.float64)
    if v.shape != xc.shape:
        raise InputError(f"{name} must have the shape of x {xc.shape}, got {v.shape}")
    if np.any(np.isinf(v)):
        raise InputError(f"{name} has an infinite entry (NaN marks a column without "
                         "samples)")
    ok = np.isfinite(v)
    return xc[ok], v[ok]


def local_slope(x: ArrayLike, z: ArrayLike, base: float) -> NDArray[np.float64]:
    """Slope dz/dx of the least-squares line through the points within ``base / 2`` of each x.

    Parameters
    ----------
    x : array_like, shape (m,)
        Abscissae [m], strictly increasing (gaps allowed).
    z : array_like, shape (m,)
        Values [m], finite.
    base : float
        Width of the fitting window [m], centred on each point (one-sided at the ends).

    Returns
    -------
    ndarray, shape (m,)
        Slopes [-]; exact for a straight line; NaN where the window holds fewer than 2 points.
    """
    xa = increasing_array(x, "x")
    za = finite_array(z, "z", xa.size)
    half = 0.5 * real_scalar(base, "base", "fitting window in m", positive=True)
    # a hair wider than base/2: points exactly base/2 away on a uniform grid are in
    reach = half * (1.0 + 1e-9)
    xm = xa - xa.mean()  # centred: the window sums below then lose few digits

    def csum(a: NDArray[np.float64]) -> NDArray[np.float64]:
        return np.concatenate(([0.0], np.cumsum(a)))

    s1, sx, sz, sxx, sxz = (csum(a) for a in (np.ones_like(xm), xm, za, xm * xm, xm * za))
    lo = np.searchsorted(xa, xa - reach, side="left")
    hi = np.searchsorted(xa, xa + reach, side="right")
    n = s1[hi] - s1[lo]
    mx = (sx[hi] - sx[lo]) / n
    var = (sxx[hi] - sxx[lo]) - n * mx * mx
    cov = (sxz[hi] - sxz[lo]) - mx * (sz[hi] - sz[lo])
    out = np.full(xa.size, np.nan)
    ok = (n >= 2) & (var > 0.0)
    out[ok] = cov[ok] / var[ok]
    return out


def rise_end(x: ArrayLike, eta: ArrayLike, datum: ArrayLike, x_toe: float, *,
             band: float = LEVEL_BAND) -> MeanLength:
    """End of the rise of the time-averaged surface: the first x past the toe where the mean
    depth ``eta - datum`` reaches ``(1 - band)`` of its largest value downstream of the toe.

    Unlike :func:`levelling_point` it needs no level tail: on a corrugated bed the bed's drag
    goes on past the jump and the mean surface falls gently towards the outlet (slopes of
    -0.02 to -0.03 measured at 5 particles per y1), so it never levels out, while its rise
    still ends. On a smooth bed with a level tail the two agree to within the band's width
    of the tail (the rise end reads the first column within 2 % of the maximum).

    Parameters
    ----------
    x, eta : array_like, shape (m,)
        Column centres [m] (strictly increasing) and the mean surface [m] (NaN skipped).
    datum : float or array_like, shape (m,)
        Level the depth is measured from [m].
    x_toe : float
        Mean toe position [m].
    band : float, optional
        Relative depth band, in (0, 1).

    Returns
    -------
    MeanLength
        ``x_end`` (interpolated between columns), ``length = x_end - x_toe``; NaN with the
        reason when the toe is missing or no column past it is wet.
    """
    xc = increasing_array(x, "x")
    dat = np.broadcast_to(np.asarray(datum, dtype=np.float64), xc.shape) \
        if np.ndim(datum) == 0 else np.asarray(datum, dtype=np.float64)
    if dat.shape != xc.shape:
        raise InputError(f"datum must be a level in m or an array of the shape of x "
                         f"{xc.shape}")
    b = real_scalar(band, "band", "relative depth band", positive=True)
    if not b < 1.0:
        raise InputError(f"band must lie in (0, 1), got {band!r}")
    _mean_profile(xc, eta, "eta")  # shape and no infinities; NaN: a column never wet
    d = np.asarray(eta, dtype=np.float64) - dat
    if not math.isfinite(x_toe):
        return _not_found("no toe")
    past = (xc > x_toe) & np.isfinite(d)
    if not np.any(past):
        return _not_found("no wet column downstream of the toe")
    xs, ds = xc[past], d[past]
    level = (1.0 - b) * float(np.max(ds))
    i = int(np.flatnonzero(ds >= level)[0])
    if i == 0:
        xe = float(xs[0])
    else:
        xe = float(xs[i - 1] + (level - ds[i - 1]) * (xs[i] - xs[i - 1]) / (ds[i] - ds[i - 1]))
    return MeanLength(xe, xe - x_toe, True, "")


def levelling_point(x: ArrayLike, eta: ArrayLike, datum: ArrayLike, x_toe: float, y2: float,
                    *, band: float = LEVEL_BAND, max_slope: float = LEVEL_SLOPE,
                    slope_base: float | None = None) -> MeanLength:
    """End of the jump on the time-averaged surface: where it has levelled out at y2.

    The end is the first x past the toe from which, for every column up to the end of the
    profile (the end of the measuring reach), the mean depth ``d = eta - datum`` stays
    within ``band y2`` of y2 **and** the mean surface slope stays within ``max_slope``: the
    levelness ``g = max(|d - y2| / (band y2), |s| / max_slope)`` is <= 1 from there on.
    ``s`` is the slope of the least-squares line over ``slope_base`` (:func:`local_slope`).
    The point is interpolated linearly in g between the last column with g > 1 and the next
    one. A crest that overshoots y2 by more than the band and comes back is therefore not the
    end (the instantaneous end, :func:`jump_end`, takes the first column reaching 0.95 y2,
    which a roller crest reaches long before the surface levels out).

    Thresholds (module constants): ``LEVEL_BAND = 0.02`` and ``LEVEL_SLOPE = 0.02``, the
    slope fitted over ``LEVEL_BASE_Y2 y2 = y2 / 2``. The mean slope across a jump at F1 = 4
    is (y2 - y1) / L_j = 0.14 (Silvester's L_j): 0.02 is a seventh of it. On a tail that
    approaches y2 exponentially with an e-folding length w, the deficit is 2 % of y2 where
    the slope is 0.02 y2 / w, so the two tests bind equally for w = y2, a sixth of a jump at
    F1 = 4 (L_j ~ 6 y2): the band stops a flat surface at the wrong level (a crest plateau),
    the slope a surface still rising inside the band. Fitting over y2/2 (n = y2 / (2 dx)
    columns) damps the noise of a mean of N samples quantised at +-dx/2 to a slope std of
    1 / (n^1.5 sqrt N): 0.009 at 4 particles per y1 over 13 samples (n = 10), 0.0005 at 10
    per y1 over 200 (n = 26); it delays the end by up to y2/4.

    Parameters
    ----------
    x : array_like, shape (m,)
        Column centres [m], strictly increasing.
    eta : array_like, shape (m,)
        Time-averaged surface elevation [m]; NaN columns (never wet) are skipped.
    datum : float or array_like, shape (m,)
        Level [m] the depth is measured from (that of y2: the crest level on a corrugated
        bed, the bed on a smooth one).
    x_toe : float
        Mean toe position [m].
    y2 : float
        Downstream depth [m] the surface levels out at (e.g. the mean depth at the y2
        section).
    band : float, optional
        Relative depth band, in (0, 1).
    max_slope : float, optional
        Slope bound [-], > 0.
    slope_base : float, optional
        Width [m] of the slope fit; default ``LEVEL_BASE_Y2 * y2``.

    Returns
    -------
    MeanLength
        ``x_end`` the levelling point, ``length = x_end - x_toe`` (Hager's jump length
        measured on the mean surface); NaN with the reason when the surface never levels
        out before the end of the profile, or ``x_toe``/``y2`` are missing.
    """
    xc = increasing_array(x, "x")
    dat = np.broadcast_to(np.asarray(datum, dtype=np.float64), xc.shape) \
        if np.ndim(datum) == 0 else np.asarray(datum, dtype=np.float64)
    if dat.shape != xc.shape or not np.all(np.isfinite(dat)):
        raise InputError(f"datum must be a finite level in m or an array of the "
                         f"shape of x {xc.shape}")
    b = real_scalar(band, "band", "relative depth band", positive=True)
    if b >= 1.0:
        raise InputError(f"band must lie in (0, 1), got {b!r}")
    s_max = real_scalar(max_slope, "max_slope", "slope bound", positive=True)
    eta_a = np.asarray(eta, dtype=np.float64)
    if eta_a.shape != xc.shape:
        raise InputError(f"eta must have the shape of x {xc.shape}, got {eta_a.shape}")
    xv, dv = _mean_profile(xc, eta_a - dat, "eta")
    if not (math.isfinite(x_toe) and math.isfinite(y2) and y2 > 0.0):
        return _not_found(f"no toe or y2 to measure from (x_toe = {x_toe!r}, y2 = {y2!r})")
    base = LEVEL_BASE_Y2 * y2 if slope_base is None else real_scalar(
        slope_base, "slope_base", "slope fitting window in m", positive=True)
    if xv.size < 2:
        return _not_found("fewer than 2 columns of the mean surface hold water")
    slope = local_slope(xv, dv, base)
    with np.errstate(invalid="ignore"):
        g = np.maximum(np.abs(dv - y2) / (b * y2), np.abs(slope) / s_max)
    g = np.where(np.isfinite(g), g, np.inf)  # no slope (an isolated column): not level
    past = np.flatnonzero(xv > x_toe)
    if past.size == 0:
        return _not_found("no column of the mean surface downstream of the toe")
    bad = past[g[past] > 1.0]
    if bad.size == 0:
        return _not_found("the mean surface is level from the toe on: no rise to measure")
    f = int(bad[-1])
    if f == xv.size - 1:
        what = (f"its depth {dv[f]:.4g} m against y2 = {y2:.4g} m (band {b:g} y2)"
                if abs(dv[f] - y2) > b * y2 else
                f"its slope {slope[f]:.3g} (bound {s_max:g})")
        return _not_found(f"the mean surface has not levelled out at the end of the reach "
                          f"(x = {xv[f]:.4g} m): {what}")
    g0, g1 = g[f], g[f + 1]
    frac = (g0 - 1.0) / (g0 - g1) if math.isfinite(g0) else 1.0
    x_end = float(xv[f] + frac * (xv[f + 1] - xv[f]))
    return MeanLength(x_end, x_end - float(x_toe), True, "")


def stagnation_point(x: ArrayLike, u_surface: ArrayLike, x_toe: float) -> MeanLength:
    """End of the roller: the surface stagnation point of the time-averaged flow.

    Hager, Bremen & Kawagoshi (1990) end the roller where the mean surface velocity changes
    sign. Going downstream from the toe, the mean surface-layer velocity (:func:`surface_
    velocity`, averaged over the window) is negative in the roller's reverse flow and
    positive beyond it; the end is the last change from <= 0 to > 0, after which it stays
    positive up to the end of the profile (so that a mean near zero flickering in sign at
    the stagnation point gives one answer), linearly interpolated to u = 0.

    Parameters
    ----------
    x : array_like, shape (m,)
        Column centres [m], strictly increasing.
    u_surface : array_like, shape (m,)
        Window-mean surface velocity [m/s]; NaN columns (no sample) are skipped.
    x_toe : float
        Mean toe position [m].

    Returns
    -------
    MeanLength
        ``x_end`` the stagnation point, ``length = x_end - x_toe`` (the roller length L_r);
        NaN with the reason when there is no reverse flow past the toe, or it reaches the
        end of the profile.
    """
    xv, uv = _mean_profile(x, u_surface, "u_surface")
    if not math.isfinite(x_toe):
        return _not_found(f"no toe to measure from (x_toe = {x_toe!r})")
    past = np.flatnonzero(xv >= x_toe)
    back = past[uv[past] <= 0.0]
    if back.size == 0:
        return _not_found("no reverse surface flow (mean u <= 0) downstream of the toe: no "
                          "roller in the mean flow")
    n = int(back[-1])
    if n == xv.size - 1:
        return _not_found(f"the mean surface flow is still reversed at the end of the reach "
                          f"(x = {xv[n]:.4g} m, u = {uv[n]:.3g} m/s)")
    u0, u1 = uv[n], uv[n + 1]
    x_end = float(xv[n] + (-u0) / (u1 - u0) * (xv[n + 1] - xv[n]))
    return MeanLength(x_end, x_end - float(x_toe), True, "")


# --- time series: steadiness and uncertainty ------------------------------------------


def _series(t: ArrayLike, series: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    ta = increasing_array(t, "t")
    s = np.asarray(series, dtype=np.float64)
    if s.shape != ta.shape:
        raise InputError(f"series must have the shape of t {ta.shape}, got {s.shape}")
    if np.any(np.isinf(s)):
        raise InputError("series has an infinite sample (use NaN for a missing one)")
    return ta, s


@dataclass(frozen=True)
class SteadyWindow:
    """Result of :func:`steady_window`.

    Attributes
    ----------
    t_start : float
        Earliest time [s] from which the series is steady (a sample time); NaN if never.
    steady : bool
        Whether a steady start was found.
    reason : str
        Why not ('' when steady).
    drift : ndarray, shape (N,)
        ``|mean_2 - mean_1|`` of the trailing window ending at each sample (NaN where no full
        window ends there, or a half has too few finite samples).
    tolerance : ndarray, shape (N,)
        ``max(rel_tol |mean|, abs_tol)`` of that window.
    """

    t_start: float
    steady: bool
    reason: str
    drift: NDArray[np.float64]
    tolerance: NDArray[np.float64]


def steady_window(t: ArrayLike, series: ArrayLike, window: float, rel_tol: float, *,
                  abs_tol: float = 0.0, max_missing: float = 0.5) -> SteadyWindow:
    """Earliest start of the steady state of a time series.

    Rule. The trailing window ending at sample ``e`` is ``[t_e - window, t_e]``, split by time
    into the halves ``[t_e - window, t_e - window/2)`` and ``[t_e - window/2, t_e]``. It passes
    if both halves hold at least 3 finite samples, at most ``max_missing`` of its samples are
    NaN, and the means of its halves differ by ``|m_2 - m_1| <= max(rel_tol |m|, abs_tol)``
    (m: the window mean): the running mean drifts by less than ``rel_tol`` over half a window.
    The series is steady from the first sample of the earliest window such that it and every
    later full window pass (a later failure, e.g. the jump starting to move, resets it).
    Choose ``rel_tol`` above the noise of the half-means, ``~2 std / (|m| sqrt(n_eff / 2))``,
    and ``abs_tol`` for series whose mean may be ~0 (a toe position near x = 0).

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing (spacing may vary; means are sample means).
    series : array_like, shape (N,)
        Samples; NaN marks a missing one (e.g. no toe found in that state).
    window : float
        Window length [s], > 0.
    rel_tol : float
        Relative drift bound, >= 0.
    abs_tol : float, optional
        Absolute drift bound [units of the series], >= 0.
    max_missing : float, optional
        Largest NaN fraction of a passing window, in [0, 1).

    Returns
    -------
    SteadyWindow
        ``t_start`` NaN and ``steady=False`` (with a reason) when the series is not steady at
        its end or shorter than a window.
    """
    ta, s = _series(t, series)
    w = real_scalar(window, "window", "window length in s", positive=True)
    rt = real_scalar(rel_tol, "rel_tol", "relative drift bound")
    at = real_scalar(abs_tol, "abs_tol", "absolute drift bound")
    mm = real_scalar(max_missing, "max_missing", "NaN fraction")
    if rt < 0.0 or at < 0.0 or not 0.0 <= mm < 1.0:
        raise InputError(f"need rel_tol >= 0, abs_tol >= 0 and 0 <= max_missing < 1, "
                         f"got {rt!r}, {at!r}, {mm!r}")
    n = ta.size
    ok = np.isfinite(s)
    csum = np.concatenate(([0.0], np.cumsum(np.where(ok, s, 0.0))))
    cnt = np.concatenate(([0], np.cumsum(ok)))
    lo = np.searchsorted(ta, ta - w, side="left")
    mid = np.searchsorted(ta, ta - 0.5 * w, side="left")
    hi = np.arange(1, n + 1)
    full = ta - w >= ta[0] - 1e-12 * w  # a whole window of data ends here
    n1 = cnt[mid] - cnt[lo]
    n2 = cnt[hi] - cnt[mid]
    enough = full & (n1 >= MIN_HALF_SAMPLES) & (n2 >= MIN_HALF_SAMPLES) & (
        (hi - lo) - (n1 + n2) <= mm * (hi - lo))
    drift = np.full(n, np.nan)
    tol = np.full(n, np.nan)
    e = np.flatnonzero(enough)
    m1 = (csum[mid[e]] - csum[lo[e]]) / n1[e]
    m2 = (csum[hi[e]] - csum[mid[e]]) / n2[e]
    mean = (csum[hi[e]] - csum[lo[e]]) / (n1[e] + n2[e])
    drift[e] = np.abs(m2 - m1)
    tol[e] = np.maximum(rt * np.abs(mean), at)
    passed = enough.copy()
    passed[e] = drift[e] <= tol[e]
    ends = np.flatnonzero(full)
    if ends.size == 0:
        return SteadyWindow(math.nan, False, "the series is shorter than one window", drift, tol)
    if not passed[-1]:
        why = ("the last window has too many missing samples" if not enough[-1] else
               f"not steady at the end: drift {drift[-1]:.3g} > tolerance {tol[-1]:.3g}")
        return SteadyWindow(math.nan, False, why, drift, tol)
    failed = ends[~passed[ends]]
    first = ends[0] if failed.size == 0 else failed[-1] + 1
    return SteadyWindow(float(ta[lo[first]]), True, "", drift, tol)


@dataclass(frozen=True)
class TimeStatistics:
    """Time average of a series over ``[t0, t1]`` with its uncertainty.

    Attributes
    ----------
    mean, std : float
        Mean and sample standard deviation (ddof = 1) of the finite samples: quote an SPH
        number as ``mean +- std`` (its fluctuation).
    sem : float
        Standard error of the mean from batch means (NaN for fewer than 4 samples).
    n, n_missing : int
        Finite and NaN samples in the window.
    n_eff : float
        Effective number of independent samples, ``(std / sem)^2 <= n``.
    t0, t1 : float
        The window [s].
    """

    mean: float
    std: float
    sem: float
    n: int
    n_missing: int
    n_eff: float
    t0: float
    t1: float

    def __str__(self) -> str:
        return f"{self.mean:.6g} +- {self.std:.2g} (sem {self.sem:.2g}, n_eff {self.n_eff:.0f})"


def time_statistics(t: ArrayLike, series: ArrayLike, t0: float,
                    t1: float | None = None) -> TimeStatistics:
    """Mean, std and batch-means standard error of the samples with ``t0 <= t <= t1``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Sample times [s], strictly increasing.
    series : array_like, shape (N,)
        Samples; NaN samples are dropped (and counted in ``n_missing``): the estimate then
        assumes that missing samples are not correlated with the value.
    t0 : float
        Window start [s] (e.g. :attr:`SteadyWindow.t_start`); finite.
    t1 : float, optional
        Window end [s]; default the last sample.

    Returns
    -------
    TimeStatistics
        The N finite samples, in time order, are cut into ``B = floor(sqrt(N))`` consecutive
        batches of ``b = N // B`` samples (the earliest ``N - B b`` dropped: nearest the
        transient); ``sem = max(std(batch means, ddof=1) / sqrt(B), std / sqrt(N))``: batch
        means absorb autocorrelation shorter than a batch, and the floor keeps an
        anti-correlated or unlucky split from claiming ``n_eff > N``. NaN fields when no (or,
        for ``std``, one; for ``sem``, fewer than 4) finite samples are in the window.
    """
    ta, s = _series(t, series)
    a = real_scalar(t0, "t0", "window start in s")
    b = float(ta[-1]) if t1 is None else real_scalar(t1, "t1", "window end in s")
    if b < a:
        raise InputError(f"t1 = {b!r} s must not precede t0 = {a!r} s")
    sel = s[(ta >= a) & (ta <= b)]
    vals = sel[np.isfinite(sel)]
    n = int(vals.size)
    missing = int(sel.size - n)
    nan = math.nan
    if n == 0:
        return TimeStatistics(nan, nan, nan, 0, missing, nan, a, b)
    mean = float(vals.mean())
    if n == 1:
        return TimeStatistics(mean, nan, nan, 1, missing, nan, a, b)
    std = float(vals.std(ddof=1))
    if n < 4:
        return TimeStatistics(mean, std, nan, n, missing, nan, a, b)
    nb = math.isqrt(n)
    size = n // nb
    batches = vals[n - nb * size:].reshape(nb, size).mean(axis=1)
    sem = max(float(batches.std(ddof=1)) / math.sqrt(nb), std / math.sqrt(n))
    n_eff = (std / sem) ** 2 if sem > 0.0 else float(n)
    return TimeStatistics(mean, std, sem, n, missing, n_eff, a, b)


def time_average(t: ArrayLike, series: ArrayLike, t0: float,
                 t1: float | None = None) -> tuple[float, float]:
    """``(mean, std)`` of the finite samples with ``t0 <= t <= t1``; see :func:`time_statistics`
    (which also gives the standard error and the effective sample size)."""
    st = time_statistics(t, series, t0, t1)
    return st.mean, st.std
