"""Bed shapes of a corrugated channel bed (per unit width, SI units).

The corrugations are *depressions*: their crests are level with the upstream bed (source paper,
after Ead & Rajaratnam 2002: "the crests of corrugations are at the same level as the upstream
bed"), so the elevation relative to the upstream bed is ``z_b(x)`` in ``[-t_c, 0]`` inside the
corrugated segment ``[start, end]`` and ``0`` outside it. Every wavelength ``s`` is one periodic
cell that begins and ends at crest level, with the trough in its middle:

``triangular``
    A symmetric V of depth ``t_c`` whose sides make the angle ``theta`` with the horizontal, so
    its base is ``b = 2 t_c / tan(theta)``. If ``s > b`` the remainder ``s - b`` is flat crest,
    half of it on each side of the V; ``s < b`` is impossible (the sides could not reach the
    depth ``t_c``) and is rejected with the smallest wavelength for that angle.
``trapezoidal``
    Sides at ``theta`` (horizontal run ``a = t_c / tan(theta)`` each), a flat trough and a flat
    crest; the length ``s - 2 a`` left over by the sides is split equally between crest and
    trough (``w = (s - 2 a) / 2`` each). It needs ``s > 2 a``.
``sinusoidal``
    ``z_b = -t_c / 2 (1 - cos(2 pi (x - start) / s))``: crests at ``start + k s``, troughs at
    half-wavelengths. ``side_angle_deg`` does not apply (its maximum slope is ``pi t_c / s``).
``smooth``
    The flat bed, ``z_b = 0`` everywhere (:meth:`Bed.smooth`, :data:`SMOOTH`).

The segment holds an integer number of wavelengths (:attr:`Bed.n_waves`): if ``(end - start)
/ s`` is not an integer (to a relative 1e-9), ``end`` is shortened to the last full wavelength,
so the bed leaves the segment at crest level and joins the downstream bed without a step.

``profile``
    An arbitrary bed or structure profile (an end sill, baffle blocks, a drop), a polyline read
    from a file by :mod:`reference.geometry_import` or given as points: :class:`ProfileBed`.
    Its elevations are relative to the upstream bed like the others, but may lie above it
    (structures) as well as below; outside the profile the bed is flat at ``z = 0``.

Bad input raises :class:`reference.errors.HydraulicInputError` with a message that names the
``[bed]`` key, e.g. ``[bed] amplitude = -1 must be > 0 (m)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from reference.errors import HydraulicInputError

__all__ = ["ANGLED_SHAPES", "PROFILE", "SHAPES", "SMOOTH", "Bed", "ProfileBed", "checked_profile",
           "validated_real"]

SHAPES: tuple[str, ...] = ("smooth", "triangular", "trapezoidal", "sinusoidal")
ANGLED_SHAPES: tuple[str, ...] = ("triangular", "trapezoidal")  # shapes that use side_angle_deg
DEFAULT_SIDE_ANGLE_DEG = 45.0
PROFILE = "profile"  # the shape of a ProfileBed (not a Bed shape: it has no wavelength)

# (end - start) / s within this relative distance of an integer counts as that integer, so a
# segment typed as 0.57 m for three 0.19 m waves is not shortened by a round-off.
_WAVE_TOL = 1e-9
# a segment of more corrugations than this is a typo, not a flume (and its count overflows)
MAX_WAVES = 1.0e6
# A flat crest or trough narrower than this fraction of s is treated as absent: a triangle with
# s = 2 t_c at 45 degrees would otherwise keep a 1e-16 m crest from tan(pi/4) = 1 - 1 ulp.
_FLAT_TOL = 1e-6
# Profile vertices closer than this fraction of s are merged (well above round-off of
# start + k s + phase, far below any real feature, which is >= _FLAT_TOL s).
_MERGE_TOL = 1e-9
# |cross product| / (|a| |b|) below which three profile vertices count as collinear.
_COLLINEAR_TOL = 1e-12


def _fmt(value: Any) -> str:
    """Value as it appears in a message: floats to 6 significant digits, strings quoted."""
    if isinstance(value, float):
        return f"{value:.6g}"
    return repr(value) if isinstance(value, str) else str(value)


def validated_real(
    where: str,
    key: str,
    value: Any,
    unit: str = "",
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> float:
    """Check that ``value`` is a finite real number within bounds and return it as a float.

    Shared by the bed and scene dataclasses so every message has one form,
    ``"[bed] amplitude = -1 must be > 0 (m)"``.

    Parameters
    ----------
    where : str
        The table, as printed (``"[bed]"``), or ``""`` for a top-level key.
    key : str
        The key (field) name.
    value : Any
        The value to check; ``bool`` is rejected although it is an ``int`` in Python.
    unit : str
        Unit for the message (``"m"``, ``"m/s"``); ``""`` for a dimensionless number.
    gt, ge, lt, le : float, optional
        Strict / inclusive lower and upper bounds.

    Returns
    -------
    float
        ``float(value)``, so ints from TOML compare and hash like the equal float.

    Raises
    ------
    HydraulicInputError
        If ``value`` is not a real number, not finite, or outside a bound.
    """
    name = f"{where} {key}" if where else key
    unit_s = f" ({unit})" if unit else ""
    # the allowed range, for the messages that do not state a violated bound
    bounds = " and ".join(f"{op} {b:g}" for b, op in ((gt, ">"), (ge, ">="), (lt, "<"),
                                                       (le, "<=")) if b is not None)
    allowed = f"; allowed: {bounds}" if bounds else ""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        shown = repr(value)
        shown = shown if len(shown) <= 60 else shown[:57] + "..."  # keep the message one line
        raise HydraulicInputError(f"{name} = {shown} must be a real number{unit_s}{allowed}")
    try:
        v = float(value)
    except OverflowError:  # a TOML integer beyond the float range (10**400)
        v = math.inf if value > 0 else -math.inf
    if not math.isfinite(v):
        raise HydraulicInputError(f"{name} = {_fmt(v)} must be finite{unit_s}{allowed}")
    checks = ((gt, ">", lambda b: v > b), (ge, ">=", lambda b: v >= b),
              (lt, "<", lambda b: v < b), (le, "<=", lambda b: v <= b))
    for bound, op, ok in checks:
        if bound is not None and not ok(bound):
            both = allowed if " and " in bounds else ""  # a two-sided range: state it whole
            raise HydraulicInputError(f"{name} = {_fmt(v)} must be {op} {bound:g}{unit_s}{both}")
    return v


@dataclass(frozen=True)
class Bed:
    """Shape of the channel bed relative to the upstream bed level (SI, per unit width).

    Attributes
    ----------
    shape : {"smooth", "triangular", "trapezoidal", "sinusoidal"}
        Corrugation shape (see the module docstring for the geometry of each).
    wavelength : float
        Corrugation wavelength ``s`` [m], > 0; 0 for the smooth bed.
    amplitude : float
        Corrugation depth ``t_c`` below the crest [m], > 0; 0 for the smooth bed.
    side_angle_deg : float
        Side slope ``theta`` of triangular and trapezoidal corrugations [degrees], in (0, 90);
        must stay at the default 45 for the other shapes, which it does not describe (so
        equal geometries compare and hash equal).
    start, end : float
        Absolute x range [m] of the corrugated segment, ``start < end``; ``end`` is shortened
        to ``start + n_waves s`` on construction. Both 0 for the smooth bed.

    Raises
    ------
    HydraulicInputError
        For an unknown shape, non-finite or non-positive sizes, ``start >= end``, a segment
        shorter than one wavelength, or a wavelength too short for the side angle.
    """

    shape: str = "smooth"
    wavelength: float = 0.0
    amplitude: float = 0.0
    side_angle_deg: float = DEFAULT_SIDE_ANGLE_DEG
    start: float = 0.0
    end: float = 0.0

    def __post_init__(self) -> None:
        if not isinstance(self.shape, str) or self.shape not in SHAPES:
            raise HydraulicInputError(
                f"[bed] shape = {self.shape!r} is not a bed shape; use one of {', '.join(SHAPES)}"
            )
        for key, unit in (("wavelength", "m"), ("amplitude", "m"), ("start", "m"), ("end", "m"),
                          ("side_angle_deg", "degrees")):
            object.__setattr__(self, key, validated_real("[bed]", key, getattr(self, key), unit))
        if self.shape not in ANGLED_SHAPES and self.side_angle_deg != DEFAULT_SIDE_ANGLE_DEG:
            raise HydraulicInputError(
                f"[bed] side_angle_deg = {_fmt(self.side_angle_deg)} applies only to "
                f"{' and '.join(ANGLED_SHAPES)} beds, not to shape = {self.shape!r}; remove it"
            )
        if self.shape == "smooth":
            given = [k for k in ("wavelength", "amplitude", "start", "end") if getattr(self, k)]
            if given:
                raise HydraulicInputError(
                    f"[bed] shape = 'smooth' takes no {', '.join(given)}; remove "
                    f"{'it' if len(given) == 1 else 'them'} or choose a corrugated shape"
                )
            return
        validated_real("[bed]", "wavelength", self.wavelength, "m", gt=0.0)
        validated_real("[bed]", "amplitude", self.amplitude, "m", gt=0.0)
        if self.shape in ANGLED_SHAPES:
            validated_real("[bed]", "side_angle_deg", self.side_angle_deg, "degrees",
                           gt=0.0, lt=90.0)
        if not self.start < self.end:
            raise HydraulicInputError(
                f"[bed] start = {_fmt(self.start)} m must be < end = {_fmt(self.end)} m"
            )
        self._check_wavelength()
        s = self.wavelength
        ratio = (self.end - self.start) / s
        if not ratio <= MAX_WAVES:  # also inf: (end - start) / s overflows
            raise HydraulicInputError(
                f"[bed] start = {_fmt(self.start)} m to end = {_fmt(self.end)} m must hold <= "
                f"{MAX_WAVES:.0e} wavelengths of {_fmt(s)} m; check start and end"
            )
        n = math.floor(ratio + _WAVE_TOL * max(1.0, ratio))
        if n < 1:
            raise HydraulicInputError(
                f"[bed] end - start = {_fmt(self.end - self.start)} m is shorter than one "
                f"wavelength = {_fmt(s)} m; lengthen the segment or shorten the wavelength"
            )
        if abs(ratio - n) > _WAVE_TOL * max(1.0, ratio):
            # shortened to the last full wavelength (documented behaviour, see the module doc)
            object.__setattr__(self, "end", self.start + n * s)

    def _check_wavelength(self) -> None:
        """Reject a wavelength shorter than the sloped sides of an angled shape need."""
        if self.shape not in ANGLED_SHAPES:
            return
        run = self.amplitude / math.tan(math.radians(self.side_angle_deg))
        if self.shape == "triangular" and self.wavelength < 2.0 * run * (1.0 - _FLAT_TOL):
            raise HydraulicInputError(
                f"[bed] wavelength = {_fmt(self.wavelength)} m is shorter than the base "
                f"2 amplitude / tan(side_angle_deg) = {_fmt(2.0 * run)} m of a triangular "
                f"corrugation {_fmt(self.amplitude)} m deep with "
                f"{_fmt(self.side_angle_deg)}-degree sides; the smallest wavelength for that "
                f"angle is {_fmt(2.0 * run)} m"
            )
        if self.shape == "trapezoidal" and self.wavelength <= 2.0 * run * (1.0 + _FLAT_TOL):
            raise HydraulicInputError(
                f"[bed] wavelength = {_fmt(self.wavelength)} m leaves no flat crest and trough: "
                f"a trapezoidal corrugation {_fmt(self.amplitude)} m deep with "
                f"{_fmt(self.side_angle_deg)}-degree sides needs a wavelength > "
                f"2 amplitude / tan(side_angle_deg) = {_fmt(2.0 * run)} m (equal to it is the "
                "triangular shape)"
            )

    # ----------------------------------------------------------------------------------------
    # construction and derived sizes
    # ----------------------------------------------------------------------------------------

    @classmethod
    def smooth(cls) -> Bed:
        """The flat bed (``z_b = 0`` everywhere)."""
        return cls()

    @property
    def is_smooth(self) -> bool:
        """True for the flat bed."""
        return self.shape == "smooth"

    @property
    def n_waves(self) -> int:
        """Number of whole wavelengths in ``[start, end]`` (0 for the smooth bed)."""
        if self.is_smooth:
            return 0
        return round((self.end - self.start) / self.wavelength)

    @property
    def side_run(self) -> float:
        """Horizontal run [m] of one sloped side: ``t_c / tan(theta)`` (angled shapes), else 0.

        For a triangular bed without flat crest this is ``s / 2`` (the sides then set the
        wavelength to within the 1e-6 relative tolerance used for "no crest").
        """
        if self.shape == "triangular":
            return 0.5 * (self.wavelength - self.crest_width)
        if self.shape == "trapezoidal":
            return self.amplitude / math.tan(math.radians(self.side_angle_deg))
        return 0.0

    @property
    def crest_width(self) -> float:
        """Width [m] of the flat crest in one wavelength (0 for sinusoidal and smooth beds)."""
        if self.shape == "triangular":
            base = 2.0 * self.amplitude / math.tan(math.radians(self.side_angle_deg))
            crest = self.wavelength - base
            return crest if crest > _FLAT_TOL * self.wavelength else 0.0
        if self.shape == "trapezoidal":
            return 0.5 * (self.wavelength - 2.0 * self.side_run)
        return 0.0

    @property
    def trough_width(self) -> float:
        """Width [m] of the flat trough in one wavelength (trapezoidal only, else 0)."""
        return self.crest_width if self.shape == "trapezoidal" else 0.0

    @property
    def area_per_wavelength(self) -> float:
        """Cross-section area [m^2] of one depression (below crest level, per unit width).

        Triangular ``t_c (s - c) / 2``, trapezoidal ``t_c (w + a)``, sinusoidal ``t_c s / 2``,
        smooth 0 (``c`` crest width, ``w`` trough width, ``a`` side run). Times ``n_waves`` it
        is the water volume per unit width the corrugations hold below the upstream bed level.
        """
        t = self.amplitude
        if self.shape == "triangular":
            return 0.5 * t * (self.wavelength - self.crest_width)
        if self.shape == "trapezoidal":
            return t * (self.trough_width + self.side_run)
        if self.shape == "sinusoidal":
            return 0.5 * t * self.wavelength
        return 0.0

    def mean_depression(self) -> float:
        """Mean of ``-z_b`` over one wavelength [m] (0 for the smooth bed).

        Returns
        -------
        float
            ``area_per_wavelength / s``; ``t_c / 2`` for the sinusoid, for the triangle
            without crest, and for the trapezoid with ``s = 2 a + 2 t_c`` (45 degrees: 4 t_c).
        """
        if self.is_smooth:
            return 0.0
        return self.area_per_wavelength / self.wavelength

    def _cell(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Corner phases in [0, s] and their elevations [m] of one wavelength (linear shapes)."""
        s, t = self.wavelength, self.amplitude
        c = self.crest_width
        if self.shape == "triangular":
            if c == 0.0:
                return np.array([0.0, 0.5 * s, s]), np.array([0.0, -t, 0.0])
            return (np.array([0.0, 0.5 * c, 0.5 * s, s - 0.5 * c, s]),
                    np.array([0.0, 0.0, -t, 0.0, 0.0]))
        a, w = self.side_run, self.trough_width
        return (np.array([0.0, 0.5 * c, 0.5 * c + a, 0.5 * c + a + w, s - 0.5 * c, s]),
                np.array([0.0, 0.0, -t, -t, 0.0, 0.0]))

    # ----------------------------------------------------------------------------------------
    # geometry
    # ----------------------------------------------------------------------------------------

    def elevation(self, x: ArrayLike) -> NDArray[np.float64]:
        """Bed elevation ``z_b(x)`` relative to the upstream bed [m].

        Parameters
        ----------
        x : array_like
            Absolute positions [m], any shape, finite.

        Returns
        -------
        ndarray
            Elevations in ``[-t_c, 0]``, same shape as ``x``; 0 outside ``[start, end]``.

        Raises
        ------
        HydraulicInputError
            If ``x`` holds NaN or inf.
        """
        xa = np.asarray(x, dtype=np.float64)
        if not np.all(np.isfinite(xa)):
            raise HydraulicInputError("Bed.elevation: x (positions in m) contains NaN or inf")
        z = np.zeros(xa.shape)
        if self.is_smooth:
            return z
        inside = (xa >= self.start) & (xa <= self.end)
        phase = np.mod(xa[inside] - self.start, self.wavelength)
        if self.shape == "sinusoidal":
            arg = (2.0 * np.pi / self.wavelength) * phase
            z[inside] = 0.5 * self.amplitude * (np.cos(arg) - 1.0)  # crest: +0.0, not -0.0
        else:
            p, zc = self._cell()
            z[inside] = np.interp(phase, p, zc)
        return z

    def sinusoid_segments(self, max_spacing: float) -> int:
        """Even number of equal-x chords per wavelength that keeps every chord <= max_spacing.

        A chord over ``dx`` is at most the arc over it, ``<= dx sqrt(1 + (pi t_c / s)^2)``
        (``pi t_c / s`` is the steepest slope), so ``n = ceil(s sqrt(1 + (pi t_c/s)^2) /
        max_spacing)``, rounded up to even so the trough is a vertex.

        Parameters
        ----------
        max_spacing : float
            Largest chord length [m], > 0.

        Returns
        -------
        int
            Chords per wavelength, even, >= 2.
        """
        validated_real("Bed.profile:", "max_spacing", max_spacing, "m", gt=0.0)
        s = self.wavelength
        arc_bound = s * math.hypot(1.0, math.pi * self.amplitude / s)
        n = max(2, math.ceil(arc_bound / max_spacing))
        return n + (n % 2)

    def profile(self, x0: float, x1: float, max_spacing: float) -> NDArray[np.float64]:
        """Polyline of the bed face from ``x0`` to ``x1``, e.g. for
        ``sph.engine.walls.polyline_walls``.

        Parameters
        ----------
        x0, x1 : float
            Absolute x range [m], ``x0 < x1``; may extend beyond ``[start, end]`` (flat there).
        max_spacing : float
            Largest chord length [m] of the sampled sinusoid, > 0 (typically the particle
            spacing); straight shapes are exact and not subdivided.

        Returns
        -------
        ndarray, shape (m, 2)
            Vertices ``(x, z)``: absolute x [m], z relative to the upstream bed [m], x strictly
            increasing, first ``x0``, last ``x1``. Every corner of a triangular or trapezoidal
            bed inside ``(x0, x1)`` is a vertex (with its exact elevation, 0 or ``-t_c``);
            collinear vertices are dropped, so a flat reach is one segment. The sinusoid is
            sampled on the grid ``start + k s / n`` (crests and troughs included), see
            :meth:`sinusoid_segments`. No two vertices are closer than ``1e-9 s``.

        Raises
        ------
        HydraulicInputError
            For non-finite ``x0``, ``x1``, ``x0 >= x1`` or ``max_spacing <= 0``.
        """
        x0 = validated_real("Bed.profile:", "x0", x0, "m")
        x1 = validated_real("Bed.profile:", "x1", x1, "m")
        if not x0 < x1:
            raise HydraulicInputError(f"Bed.profile: x0 = {_fmt(x0)} m must be < x1 = {_fmt(x1)} m")
        if self.shape == "sinusoidal":
            n = self.sinusoid_segments(max_spacing)
        else:
            validated_real("Bed.profile:", "max_spacing", max_spacing, "m", gt=0.0)
        ends = np.array([[x0, 0.0], [x1, 0.0]])
        ends[:, 1] = self.elevation(ends[:, 0])
        lo, hi = max(x0, self.start), min(x1, self.end)
        if self.is_smooth or not lo < hi:
            return ends
        s = self.wavelength
        if self.shape == "sinusoidal":
            phase = np.arange(n + 1) * (s / n)
            zc = 0.5 * self.amplitude * (np.cos(2.0 * np.pi * np.arange(n + 1) / n) - 1.0)
        else:
            phase, zc = self._cell()
        k0 = max(0, math.floor((lo - self.start) / s))
        k1 = min(self.n_waves, math.ceil((hi - self.start) / s))
        k = np.arange(k0, k1)
        xs = (self.start + k[:, None] * s + phase[None, :]).ravel()
        zs = np.broadcast_to(zc, (k.size, zc.size)).ravel()
        tol = _MERGE_TOL * s
        keep = (xs > x0 + tol) & (xs < x1 - tol)
        pts = np.concatenate([ends[:1], np.column_stack([xs[keep], zs[keep]]), ends[1:]])
        pts = pts[np.argsort(pts[:, 0], kind="stable")]
        # merge the copies of a wave boundary (phase s of wave k, phase 0 of wave k + 1)
        pts = pts[np.concatenate([[True], np.diff(pts[:, 0]) > tol])]
        if self.shape != "sinusoidal":
            pts = _drop_collinear(pts)
        return pts


def _drop_collinear(pts: NDArray[np.float64]) -> NDArray[np.float64]:
    """Remove interior vertices that lie on the straight line through their neighbours."""
    if pts.shape[0] < 3:
        return pts
    a = pts[1:-1] - pts[:-2]
    b = pts[2:] - pts[1:-1]
    cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
    straight = cross <= _COLLINEAR_TOL * np.hypot(*a.T) * np.hypot(*b.T)
    return pts[np.concatenate([[True], ~straight, [True]])]


SMOOTH: Bed = Bed.smooth()


# --------------------------------------------------------------------------------------------
# an arbitrary profile (end sill, baffle blocks, drop) given as a polyline
# --------------------------------------------------------------------------------------------

# Profile vertices closer than this fraction of the profile's size (its larger x or z extent)
# are one vertex, and x values that close are one x (a vertical face): far below any drawn
# feature, far above the round-off of CAD coordinates (~1e-16 relative).
_PROFILE_TOL = 1e-9
# The largest |end - (start + length)| accepted when a profile bed is moved [fraction of size]:
# start and end are shifted by the same x0, which costs a few ulp of the absolute positions.
_SHIFT_TOL = 1e-9


def checked_profile(points: ArrayLike, curved: ArrayLike | None = None,
                    where: str = "[bed] points") -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Validate and normalise a bed profile polyline.

    A profile is a polyline ``(x, z)`` along the bed surface, x downstream, z up [m]. It must be
    a function of x except at vertical faces: x never decreases along it (a decrease is an
    overhang) and a vertical face runs one way (up or down; up and back down at one x is a wall
    of zero thickness).

    Normalisation: a polyline that runs from downstream to upstream (last x < first x) is
    reversed; z within ``1e-9`` of the profile's size of 0 is set to 0 (the upstream bed
    level); x values that close to the previous one are set equal to it (an exactly vertical
    face); repeated vertices are dropped; an interior vertex between
    two straight (not ``curved``) collinear segments is dropped, so a flat reach is one segment.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Vertices ``(x, z)`` [m], in order along the surface, n >= 2, finite.
    curved : array_like of bool, shape (n - 1,), optional
        True for a segment that is a chord of a curved edge (resampled by
        :meth:`ProfileBed.profile`); default all False (straight segments, kept exact).
    where : str
        Prefix of the error messages (the key or file the points come from).

    Returns
    -------
    points : ndarray, shape (m, 2)
        The normalised vertices, x non-decreasing, no two consecutive vertices equal.
    curved : ndarray of bool, shape (m - 1,)
        The flag of each remaining segment.

    Raises
    ------
    HydraulicInputError
        For a wrong shape, fewer than 2 vertices, NaN/inf, an overhang, a zero-thickness wall,
        or a profile with no extent along x.
    """
    try:
        pts = np.array(points, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise HydraulicInputError(f"{where}: must be a list of (x, z) pairs in m") from exc
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise HydraulicInputError(
            f"{where}: must be a list of (x, z) pairs in m, got an array of shape {pts.shape}")
    if pts.shape[0] < 2:
        raise HydraulicInputError(f"{where}: needs at least 2 points (x, z), got {pts.shape[0]}")
    if not np.all(np.isfinite(pts)):
        raise HydraulicInputError(f"{where}: contains NaN or inf")
    nseg = pts.shape[0] - 1
    if curved is None:
        flags = np.zeros(nseg, dtype=bool)
    else:
        raw = np.asarray(curved)
        if raw.shape != (nseg,) or (raw.size and raw.dtype != np.bool_):
            raise HydraulicInputError(
                f"{where}: curved must hold one boolean per segment ({nseg}), got {raw.tolist()!r}")
        flags = raw.astype(bool)
    if pts[-1, 0] < pts[0, 0]:  # written downstream to upstream
        pts, flags = pts[::-1].copy(), flags[::-1].copy()
    size = max(float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1])))
    tol = _PROFILE_TOL * size
    pts[np.abs(pts[:, 1]) <= tol, 1] = 0.0  # on the upstream bed level (e.g. a sampled arc's end)
    for i in range(1, pts.shape[0]):
        step = pts[i, 0] - pts[i - 1, 0]
        if step < -tol:
            raise HydraulicInputError(
                f"{where}: x decreases from ({_fmt(pts[i - 1, 0])}, {_fmt(pts[i - 1, 1])}) to "
                f"({_fmt(pts[i, 0])}, {_fmt(pts[i, 1])}) m (point {i}): an overhang; the bed "
                "must be a function of x, with vertical faces (equal x) allowed"
            )
        if step <= tol:
            pts[i, 0] = pts[i - 1, 0]
    keep = np.concatenate([[True], np.any(np.abs(np.diff(pts, axis=0)) > tol, axis=1)])
    # a dropped vertex i removes segment i - 1; the segment leaving the kept vertex remains
    seg_keep = keep[1:]
    pts, flags = pts[keep], flags[seg_keep]
    if pts.shape[0] < 2 or not pts[-1, 0] - pts[0, 0] > tol:
        raise HydraulicInputError(f"{where}: the profile has no length along x (all x equal)")
    d = np.diff(pts, axis=0)
    vertical = d[:, 0] == 0.0
    turn = np.flatnonzero(vertical[:-1] & vertical[1:] & (d[:-1, 1] * d[1:, 1] < 0.0))
    if turn.size:
        j = turn[0] + 1
        raise HydraulicInputError(
            f"{where}: the face at x = {_fmt(pts[j, 0])} m goes to z = {_fmt(pts[j, 1])} m and "
            "back: a wall of zero thickness has no inside (give it a thickness)"
        )
    # drop interior vertices between collinear straight segments (same direction), all in one
    # pass: the segments left on either side of a kept vertex keep their directions
    if pts.shape[0] > 2:
        a, b = d[:-1], d[1:]
        cross = np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])
        dot = np.sum(a * b, axis=1)
        straight = ((cross <= _COLLINEAR_TOL * np.hypot(*a.T) * np.hypot(*b.T)) & (dot > 0.0)
                    & ~flags[:-1] & ~flags[1:])
        keep = np.concatenate([[True], ~straight, [True]])
        # a segment survives where it starts at a kept vertex (it then reaches the next one)
        pts, flags = pts[keep], flags[keep[:-1]]
    return pts, flags


@dataclass(frozen=True)
class ProfileBed:
    """A bed or structure profile of any shape, relative to the upstream bed (SI, per width).

    The bed is the polyline ``points`` between ``start`` (its first x) and ``end`` (its last x)
    and flat at ``z = 0`` outside it; where the profile begins or ends away from ``z = 0``
    the bed has a vertical face there. Vertical faces (equal x) are allowed, overhangs are not
    (:func:`checked_profile`). Read one from a file with :meth:`from_file`
    (:func:`reference.geometry_import.read_profile`: .csv, or .geo/.msh/.step with gmsh).

    Attributes
    ----------
    points : tuple of (float, float)
        Vertices ``(x, z)`` [m], absolute x, normalised by :func:`checked_profile`; any
        ``(n, 2)`` array-like is accepted and stored as a tuple of tuples.
    curved : tuple of bool
        Per segment, True for a chord of a curved edge (resampled to the requested spacing by
        :meth:`profile`); ``()`` (the default) when all segments are straight.
    start, end : float or None
        First and last x of the profile [m]. None: taken from ``points``. A given ``start``
        moves the profile as a whole (``points`` are shifted by ``start - points[0][0]``), so
        ``dataclasses.replace(bed, start=bed.start - x0, end=bed.end - x0)`` shifts it by
        ``-x0``; ``end`` must then be ``start + (length of the profile)``.

    Raises
    ------
    HydraulicInputError
        For an invalid profile (see :func:`checked_profile`), a flat one (use the smooth bed),
        or an ``end`` that does not match ``start`` plus the profile's length.
    """

    points: tuple[tuple[float, float], ...]
    curved: tuple[bool, ...] = ()
    start: float | None = None
    end: float | None = None

    def __post_init__(self) -> None:
        curved = None if len(self.curved) == 0 else self.curved
        pts, flags = checked_profile(self.points, curved)
        size = max(float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1])))
        if self.start is not None:
            start = validated_real("[bed]", "start", self.start, "m")
            pts[:, 0] += start - pts[0, 0]
            pts[0, 0] = start  # exactly where it was asked to be
        if self.end is not None:
            end = validated_real("[bed]", "end", self.end, "m")
            if abs(end - pts[-1, 0]) > _SHIFT_TOL * max(size, abs(end)):
                raise HydraulicInputError(
                    f"[bed] end = {_fmt(end)} m must be start + profile length = "
                    f"{_fmt(pts[-1, 0])} m: a profile bed moves as a whole (set start only)"
                )
        if not np.any(pts[:, 1] != 0.0):
            raise HydraulicInputError(
                "[bed] the profile is flat (z = 0 everywhere): use shape = 'smooth'")
        object.__setattr__(self, "points", tuple((float(x), float(z)) for x, z in pts))
        object.__setattr__(self, "curved",
                           tuple(bool(c) for c in flags) if flags.any() else ())
        object.__setattr__(self, "start", float(pts[0, 0]))
        object.__setattr__(self, "end", float(pts[-1, 0]))

    @classmethod
    def from_file(cls, path: str | Path, offset: float = 0.0, group: str | None = None,
                  name: str | None = None) -> ProfileBed:
        """The profile of a file, its x shifted by ``offset`` (channel x = file x + offset).

        Parameters
        ----------
        path : str or path-like
            A ``.csv`` (columns x, z), or ``.geo``, ``.msh``, ``.step``/``.stp`` (needs gmsh);
            see :func:`reference.geometry_import.read_profile` for which curve is the bed.
        offset : float
            Shift [m] added to the file's x.
        group : str, optional
            Physical group of the bed curves (gmsh formats); default "bed" if present.
        name : str, optional
            How the file is named in error messages (default: the path).

        Returns
        -------
        ProfileBed
        """
        from reference.geometry_import import read_profile  # gmsh only loads for its formats

        offset = validated_real("[bed]", "offset", offset, "m")
        pts, curved = read_profile(path, group=group, name=name)
        return cls(points=pts, curved=tuple(curved), start=float(pts[0, 0]) + offset)

    # ----------------------------------------------------------------------------------------

    @property
    def shape(self) -> str:
        """``"profile"`` (the ``[bed] shape`` of a profile bed)."""
        return PROFILE

    @property
    def is_smooth(self) -> bool:
        """False: a profile bed is never the flat bed (a flat profile is rejected)."""
        return False

    @property
    def height(self) -> float:
        """Highest point of the profile above the upstream bed [m] (>= 0)."""
        return max(0.0, max(z for _, z in self.points))

    @property
    def depth(self) -> float:
        """Lowest point of the profile below the upstream bed [m] (>= 0)."""
        return max(0.0, -min(z for _, z in self.points))

    @property
    def relief(self) -> float:
        """``height + depth`` [m]: the vertical extent of the bed including the flat z = 0."""
        return self.height + self.depth

    def _padded(self) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """The points with the faces down/up to the flat bed z = 0 at both ends, and flags."""
        pts = np.array(self.points, dtype=np.float64)
        flags = (np.array(self.curved, dtype=bool) if self.curved
                 else np.zeros(pts.shape[0] - 1, dtype=bool))
        if pts[0, 1] != 0.0:
            pts = np.vstack([[pts[0, 0], 0.0], pts])
            flags = np.concatenate([[False], flags])
        if pts[-1, 1] != 0.0:
            pts = np.vstack([pts, [pts[-1, 0], 0.0]])
            flags = np.concatenate([flags, [False]])
        return pts, flags

    def _runs(self) -> tuple[NDArray[np.float64], ...]:
        """Distinct x of the padded profile and, per x, the first, last and largest z."""
        pts, _ = self._padded()
        xs = pts[:, 0]
        first = np.concatenate([[True], xs[1:] != xs[:-1]])
        starts = np.flatnonzero(first)
        ends = np.concatenate([starts[1:], [xs.size]]) - 1
        zmax = np.maximum.reduceat(pts[:, 1], starts)
        return xs[starts], pts[starts, 1], pts[ends, 1], zmax

    def elevation(self, x: ArrayLike) -> NDArray[np.float64]:
        """Bed elevation ``z_b(x)`` relative to the upstream bed [m], the upper surface.

        Linear between vertices; at a vertical face the top of the face (the larger z, so a
        point on the face is not below the bed); 0 outside ``[start, end]``.

        Parameters
        ----------
        x : array_like
            Absolute positions [m], any shape, finite.

        Returns
        -------
        ndarray
            Elevations [m], same shape as ``x``.

        Raises
        ------
        HydraulicInputError
            If ``x`` holds NaN or inf.
        """
        xa = np.asarray(x, dtype=np.float64)
        if not np.all(np.isfinite(xa)):
            raise HydraulicInputError(
                "ProfileBed.elevation: x (positions in m) contains NaN or inf")
        ux, zl, zr, zmax = self._runs()
        flat = xa.ravel()
        z = np.zeros(flat.shape)
        inside = (flat >= ux[0]) & (flat <= ux[-1])
        xi = flat[inside]
        k = np.clip(np.searchsorted(ux, xi, side="right") - 1, 0, ux.size - 2)
        f = (xi - ux[k]) / (ux[k + 1] - ux[k])
        zi = zr[k] + f * (zl[k + 1] - zr[k])
        at = np.searchsorted(ux, xi)
        hit = (at < ux.size) & (ux[np.minimum(at, ux.size - 1)] == xi)
        zi[hit] = zmax[at[hit]]
        z[inside] = zi
        return z.reshape(xa.shape)

    def profile(self, x0: float, x1: float, max_spacing: float) -> NDArray[np.float64]:
        """Polyline of the bed face from ``x0`` to ``x1``, e.g. for
        ``sph.engine.walls.polyline_walls``.

        Parameters
        ----------
        x0, x1 : float
            Absolute x range [m], ``x0 < x1``; may extend beyond ``[start, end]`` (flat there).
        max_spacing : float
            Largest chord [m] of a curved edge, > 0 (typically the particle spacing). Each run
            of curved chords is resampled at equal arc length with ``ceil(arc / max_spacing)``
            chords (no finer than it was read). Straight segments are exact and not
            subdivided: ``polyline_walls`` spaces the particles along each segment itself, and
            pieces shorter than its spacing would each get a particle.

        Returns
        -------
        ndarray, shape (m, 2)
            Vertices ``(x, z)`` [m]: first ``x0``, last ``x1``, x non-decreasing (a vertical
            face is two vertices with equal x), every corner of the profile inside
            ``(x0, x1)`` exact, including the faces to ``z = 0`` at its ends. At ``x0`` the
            elevation just downstream of it, at ``x1`` the one just upstream of it.

        Raises
        ------
        HydraulicInputError
            For non-finite ``x0``, ``x1``, ``x0 >= x1`` or ``max_spacing <= 0``.
        """
        x0 = validated_real("ProfileBed.profile:", "x0", x0, "m")
        x1 = validated_real("ProfileBed.profile:", "x1", x1, "m")
        if not x0 < x1:
            raise HydraulicInputError(
                f"ProfileBed.profile: x0 = {_fmt(x0)} m must be < x1 = {_fmt(x1)} m")
        ds = validated_real("ProfileBed.profile:", "max_spacing", max_spacing, "m", gt=0.0)
        pts, flags = self._padded()
        # the flat bed beyond the profile, so that x0 and x1 always fall on the polyline
        if x0 < pts[0, 0]:
            pts = np.vstack([[x0, 0.0], pts])
            flags = np.concatenate([[False], flags])
        if x1 > pts[-1, 0]:
            pts = np.vstack([pts, [x1, 0.0]])
            flags = np.concatenate([flags, [False]])
        xs = pts[:, 0]
        i = int(np.searchsorted(xs, x0, side="right"))  # first vertex downstream of x0
        j = int(np.searchsorted(xs, x1, side="left")) - 1  # last vertex upstream of x1

        def on_segment(k: int, x: float) -> NDArray[np.float64]:
            a, b = pts[k], pts[k + 1]
            return np.array([x, a[1] + (x - a[0]) / (b[0] - a[0]) * (b[1] - a[1])])

        head = pts[i - 1] if xs[i - 1] == x0 else on_segment(i - 1, x0)
        tail = pts[j + 1] if xs[j + 1] == x1 else on_segment(j, x1)
        out = np.vstack([head, pts[i:j + 1], tail])
        fl = np.concatenate([[flags[i - 1]], flags[i:j], [flags[j]]]) if j >= i else flags[i - 1:i]
        return _resample_curved(out, fl, ds)


def _resample_curved(pts: NDArray[np.float64], flags: NDArray[np.bool_],
                     ds: float) -> NDArray[np.float64]:
    """Replace each run of curved chords by equal-arc chords no longer than ``ds``."""
    if not flags.any():
        return pts
    out: list[NDArray[np.float64]] = [pts[:1]]
    k, n = 0, flags.size
    while k < n:
        m = k
        while m < n and flags[m] == flags[k]:
            m += 1
        run = pts[k:m + 1]  # segments k .. m-1, all curved or all straight
        s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(run, axis=0).T))])
        chords = max(1, math.ceil(s[-1] / ds - 1e-9))
        if flags[k] and chords < m - k:  # coarser than read: equal arcs; else keep as read
            t = s[-1] * np.arange(1, chords + 1) / chords
            new = np.column_stack([np.interp(t, s, run[:, 0]), np.interp(t, s, run[:, 1])])
            new[-1] = run[-1]  # the corner at the end of the run exactly
            out.append(new)
        else:
            out.append(run[1:])
        k = m
    return np.vstack(out)
