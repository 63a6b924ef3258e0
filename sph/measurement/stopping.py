"""When a flume run has its answer: the jump settled, then y2's window mean converged.

A fixed simulated time either wastes flow (a smooth jump started from Belanger's tailwater
holds its toe within a second or two) or stops too soon (a corrugated bed's controller still
moving the tailwater after 6 s). :class:`SteadyStop` decides from the flume probe's series,
in two phases:

1. **Settling.** Every ``window`` seconds (from ``t_min`` on) the last window is checked. With
   the tailgate controller: the mean toe lies within ``toe_tol`` of the target and the
   tailwater moved by at most ``drift_tol`` of itself over the window (the controller has
   stopped searching). Without it: the half-window means of y2 differ by at most
   ``drift_tol`` (:func:`sph.measurement.jump_diagnostics.steady_window`). The time this first
   holds is ``t_settled``; the averaging window starts there.
2. **Averaging.** From ``t_settled + average`` on, at the end of every batch (``batch``
   seconds), the window's y2 is checked: the standard error of its mean from the batch means
   (at least 4 batches) at most ``y2_tol`` of the mean, and its two halves' means within
   ``y2_tol`` of each other: under a linear drift the halves differ by as much as the
   window's mean lags its last value, which the standard error does not see. Then the run
   stops.

The run also ends at its time cap; if it has not settled by ``cap - average`` the averaging
starts there anyway and the reason says so. The functions are pure (arrays in, decision
out), so the rules are tested without running SPH.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from reference.errors import InputError

# the summary's stop_reason values
CONVERGED = "converged"
NOT_SETTLED = "time cap: the jump had not settled (averaged over the last window anyway)"
NOT_CONVERGED = "time cap: y2's window mean had not converged to the tolerance"
FIXED = "fixed time"
MIN_BATCHES = 4  # batch means for a standard error


@dataclass(frozen=True)
class SteadyStop:
    """The rules of a run that stops when its answer has converged (module docstring).

    Attributes
    ----------
    window : float
        Settling check window [s], > 0.
    average : float
        Shortest averaging window [s], > 0.
    batch : float
        Batch length for y2's standard error [s], in (0, average / MIN_BATCHES].
    toe_tol : float
        Largest distance of the window's mean toe from the target [m], > 0.
    drift_tol : float
        Largest relative change of the tailwater over the settling window (of y2's
        half-window means without a controller), > 0.
    y2_tol : float
        Largest standard error of y2's window mean over the mean, > 0.
    t_min : float
        Earliest time [s] the settling check may pass (the controller's start plus one
        window: before it the tailwater is held, and a held tailwater reads as settled).
    """

    window: float
    average: float
    batch: float
    toe_tol: float
    drift_tol: float = 0.005
    y2_tol: float = 0.01
    t_min: float = 0.0

    def __post_init__(self) -> None:
        for name in ("window", "average", "batch", "toe_tol", "drift_tol", "y2_tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise InputError(f"steady stop: {name} = {v!r} must be > 0")
        if not (math.isfinite(self.t_min) and self.t_min >= 0):
            raise InputError(f"steady stop: t_min = {self.t_min!r} must be >= 0 s")
        if self.batch * MIN_BATCHES > self.average * (1 + 1e-9):
            raise InputError(
                f"steady stop: batch = {self.batch:g} s must be <= average / {MIN_BATCHES} = "
                f"{self.average / MIN_BATCHES:g} s (a standard error needs {MIN_BATCHES} "
                "batch means)")

    @classmethod
    def for_flume(cls, y1: float, g: float, t_start: float, average: float | None = None,
                  ) -> SteadyStop:
        """The flume's rules in units of T = sqrt(y1/g) (0.1 s at y1 = 0.1 m): settling
        window 10 T, averaging at least 20 T (or `average` [s]) in batches of a fifth of it,
        the toe within y1 of its target, from the controller's start `t_start` [s] plus one
        window. 0.5 % of tailwater drift per window: over a 20 T window the tailwater then
        moves by at most 1 %, the y2 tolerance."""
        scale = math.sqrt(y1 / g)
        avg = 20.0 * scale if average is None else float(average)
        return cls(window=10.0 * scale, average=avg, batch=avg / 5.0, toe_tol=y1,
                   t_min=t_start + 10.0 * scale)


def _window(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    return (t >= t0 - 1e-12) & (t <= t1 + 1e-12)


def settled(rule: SteadyStop, t: np.ndarray, toe: np.ndarray, tailwater: np.ndarray,
            y2: np.ndarray, target: float | None) -> bool:
    """Whether the jump has settled at the last sample (phase 1 of the module docstring).

    Parameters
    ----------
    rule : SteadyStop
        The rules.
    t : ndarray, shape (k,)
        Sample times [s], increasing.
    toe, tailwater, y2 : ndarray, shape (k,)
        Toe position [m] (NaN: no toe seen), the outlet's tailwater [m] and y2 [m].
    target : float or None
        The controller's toe target [m]; None: no controller (the y2 rule).
    """
    if t.size < 2 or t[-1] < rule.t_min - 1e-12 or t[-1] - t[0] < rule.window - 1e-12:
        return False
    w = _window(t, t[-1] - rule.window, t[-1])
    if target is None:
        from reference.measurement import steady_window

        # steady at the end = its last full window passes
        win = steady_window(t, y2, window=rule.window, rel_tol=rule.drift_tol)
        return bool(win.steady)
    toes = toe[w][np.isfinite(toe[w])]
    if toes.size < 0.5 * np.count_nonzero(w):  # no toe in most samples: no jump to hold
        return False
    tw = tailwater[w]
    drift = abs(float(tw[-1] - tw[0]))
    return bool(abs(float(np.mean(toes)) - target) <= rule.toe_tol
                and drift <= rule.drift_tol * abs(float(tw[-1])))


def batch_means(t: np.ndarray, y: np.ndarray, t0: float, t1: float, batch: float
                ) -> np.ndarray:
    """Means of the finite samples of y in consecutive batches [t0 + b batch, t0 + (b + 1)
    batch) [s] up to t1 [s] (a last, partial batch left out), shape (n_batches,); NaN for a
    batch without a finite sample."""
    n = int(math.floor((t1 - t0) / batch + 1e-9))
    out = np.full(n, np.nan)
    for b in range(n):
        lo = t0 + b * batch
        sel = (t >= lo - 1e-12) & (t < lo + batch - 1e-12) & np.isfinite(y)
        if np.any(sel):
            out[b] = float(np.mean(y[sel]))
    return out


def y2_converged(rule: SteadyStop, t: np.ndarray, y2: np.ndarray, t0: float
                 ) -> tuple[bool, float]:
    """Whether y2's mean over the window from t0 [s] to the last sample has converged
    (phase 2 of the module docstring); returns (converged, standard error / mean), the
    latter NaN with fewer than :data:`MIN_BATCHES` batches."""
    if t.size == 0 or t[-1] - t0 < rule.average - 1e-9:
        return False, math.nan
    bm = batch_means(t, y2, t0, float(t[-1]), rule.batch)
    bm = bm[np.isfinite(bm)]
    if bm.size < MIN_BATCHES:
        return False, math.nan
    mean = float(np.mean(bm))
    se = float(np.std(bm, ddof=1)) / math.sqrt(bm.size) / abs(mean)
    half = bm.size // 2
    drift = abs(float(np.mean(bm[half:]) - np.mean(bm[:half]))) / abs(mean)
    return bool(se <= rule.y2_tol and drift <= rule.y2_tol), se


@dataclass
class StopState:
    """A run's progress through the two phases (mutable; pickled with a checkpoint).

    Attributes
    ----------
    rule : SteadyStop
        The rules.
    target : float or None
        The controller's toe target [m] (None: no controller).
    cap : float
        The run's time cap [s].
    t_settled : float
        When the averaging window started [s] (NaN while settling).
    reason : str
        Why the run ended ('' while it runs): :data:`CONVERGED`, :data:`NOT_SETTLED` or
        :data:`NOT_CONVERGED`.
    y2_standard_error : float
        The last standard error of y2's window mean over the mean (NaN before one exists).
    """

    rule: SteadyStop
    target: float | None
    cap: float
    t_settled: float = math.nan
    reason: str = ""
    y2_standard_error: float = math.nan
    y2_mean: float = math.nan  # y2's window mean at the last check [m]
    forced: bool = False  # the averaging started at the cap's deadline, not settled

    def update(self, t: np.ndarray, toe: np.ndarray, tailwater: np.ndarray, y2: np.ndarray
               ) -> tuple[bool, bool]:
        """Feed the series so far (shape (k,) each, the last sample new); returns (start the
        averaging window now, stop the run now)."""
        now = float(t[-1])
        if math.isnan(self.t_settled):
            deadline = now >= self.cap - self.rule.average - 1e-9
            if settled(self.rule, t, toe, tailwater, y2, self.target) or deadline:
                self.t_settled = now
                self.forced = not settled(self.rule, t, toe, tailwater, y2, self.target)
                self.reason = NOT_SETTLED if self.forced else NOT_CONVERGED
                return True, False
            return False, False
        ok, se = y2_converged(self.rule, t, y2, self.t_settled)
        if math.isfinite(se):
            self.y2_standard_error = se
        win = _window(t, self.t_settled, now) & np.isfinite(y2)
        if np.any(win):
            self.y2_mean = float(np.mean(y2[win]))
        if ok and not self.forced:
            self.reason = CONVERGED
            return False, True
        return False, False

    def describe(self) -> str:
        """One line on where the run stands, for progress output, e.g. ``"averaging since
        3.10 s: y2 = 0.5121 m +- 0.62 %"``."""
        if math.isnan(self.t_settled):
            return "settling"
        phase = "averaging (not settled)" if self.forced else "averaging"
        line = f"{phase} since {self.t_settled:.2f} s"
        if math.isfinite(self.y2_mean):
            line += f": y2 = {self.y2_mean:.4f} m"
            if math.isfinite(self.y2_standard_error):
                line += f" +- {100 * self.y2_standard_error:.2f} %"
        return line
