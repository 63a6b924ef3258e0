"""Unit tests for reference.bed (corrugated bed shapes).

Tolerances: elevations are O(1) m in the hand-computed cases and come from one interpolation or
one cosine, so they agree to a few ulp; ``TOL = 1e-12`` m leaves a factor ~1000 of headroom and
is still 10 orders of magnitude below any geometric mistake (a misplaced corner moves an
elevation by O(t_c)). Quadratures use scipy's adaptive ``quad`` with ``epsrel = 1e-12`` and the
corners as break points, so its error is negligible against the ``1e-10`` relative check.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from reference.bed import SMOOTH, Bed
from reference.errors import InputError

TOL = 1e-12
ROOT2 = math.sqrt(2.0)


def tri(s: float = 2.0, t: float = 1.0, theta: float = 45.0, start: float = 3.0,
        end: float = 9.0) -> Bed:
    return Bed("triangular", s, t, theta, start, end)


def trap(s: float = 4.0, t: float = 1.0, theta: float = 45.0, start: float = 3.0,
         end: float = 15.0) -> Bed:
    return Bed("trapezoidal", s, t, theta, start, end)


def sine(s: float = 2.0, t: float = 1.0, start: float = 3.0, end: float = 9.0) -> Bed:
    return Bed("sinusoidal", s, t, start=start, end=end)


CORRUGATED = {
    "triangular": tri(),
    "triangular_crest": tri(s=3.0, end=12.0),
    "triangular_60deg": tri(theta=60.0),
    "trapezoidal": trap(),
    "trapezoidal_30deg": trap(s=5.0, theta=30.0, end=13.0),
    "sinusoidal": sine(),
    # the laboratory sizes of data/scenes (t_c = 0.036 m), where round-off is relative to mm
    "triangular_lab": Bed("triangular", 0.072, 0.036, 45.0, 0.5, 6.0),
    "trapezoidal_lab": Bed("trapezoidal", 0.144, 0.036, 45.0, 0.5, 6.0),
    "sinusoidal_lab": Bed("sinusoidal", 0.072, 0.036, start=0.5, end=6.0),
}


# --------------------------------------------------------------------------------------------
# elevation against hand-computed values
# --------------------------------------------------------------------------------------------


def _check(bed: Bed, phase_z: list[tuple[float, float]], wave: int = 1) -> None:
    """Elevation at ``start + wave s + phase`` equals the hand value, in every listed wave."""
    x = np.array([bed.start + wave * bed.wavelength + p for p, _ in phase_z])
    want = np.array([z for _, z in phase_z])
    np.testing.assert_allclose(bed.elevation(x), want, rtol=0.0, atol=TOL)


def test_triangular_without_crest_is_a_chain_of_45_degree_vees() -> None:
    # t = 1, 45 degrees: base 2 = s, so the sides meet at crest level, slope exactly 1
    bed = tri()
    assert bed.crest_width == 0.0 and bed.side_run == pytest.approx(1.0, abs=TOL)
    pts = [(0.0, 0.0), (0.25, -0.25), (0.5, -0.5), (1.0, -1.0), (1.5, -0.5), (1.9, -0.1)]
    for wave in (0, 1, 2):
        _check(bed, pts, wave)
    assert bed.elevation(9.0) == pytest.approx(0.0, abs=TOL)


def test_triangular_with_crest_splits_the_crest_on_both_sides() -> None:
    # s = 3 > base 2: crest 1, i.e. flat 0.5 at each end of the wave, V in [0.5, 2.5]
    bed = tri(s=3.0, end=12.0)
    assert bed.crest_width == pytest.approx(1.0, abs=TOL)
    _check(bed, [(0.25, 0.0), (0.5, 0.0), (1.0, -0.5), (1.5, -1.0), (2.0, -0.5), (2.5, 0.0),
                 (2.75, 0.0)])


def test_triangular_side_angle_sets_the_slope() -> None:
    # 60 degrees, t = 1: half-base 1/tan(60) = 1/sqrt(3); crest (2 - 2/sqrt(3)) / 2 per side
    bed = tri(theta=60.0)
    half_crest = 1.0 - 1.0 / math.sqrt(3.0)
    _check(bed, [(half_crest, 0.0), (half_crest + 0.5 / math.sqrt(3.0), -0.5), (1.0, -1.0)])


def test_trapezoidal_flat_trough_and_crest_share_the_rest() -> None:
    # s = 4, t = 1, 45 degrees: sides run 1 each, crest = trough = (4 - 2) / 2 = 1
    bed = trap()
    assert (bed.crest_width, bed.trough_width) == pytest.approx((1.0, 1.0), abs=TOL)
    _check(bed, [(0.25, 0.0), (0.5, 0.0), (1.0, -0.5), (1.5, -1.0), (2.0, -1.0), (2.5, -1.0),
                 (3.0, -0.5), (3.5, 0.0), (3.75, 0.0)])


def test_sinusoidal_crest_at_start_trough_at_half_wave() -> None:
    bed = sine()
    _check(bed, [(0.0, 0.0), (0.25, -0.5 * (1.0 - ROOT2 / 2.0)), (0.5, -0.5), (1.0, -1.0),
                 (1.5, -0.5)], wave=0)
    _check(bed, [(0.5, -0.5), (1.0, -1.0)], wave=2)


@pytest.mark.parametrize("name", sorted(CORRUGATED))
def test_elevation_zero_outside_and_bounded_inside(name: str) -> None:
    bed = CORRUGATED[name]
    s, t = bed.wavelength, bed.amplitude
    outside = np.array([bed.start - 10 * s, bed.start - 1e-9 * s, bed.end + 1e-9 * s,
                        bed.end + 3.3 * s])
    assert np.all(bed.elevation(outside) == 0.0)
    x = np.linspace(bed.start, bed.end, 10_001)
    z = bed.elevation(x)
    assert z.min() >= -t - TOL and z.max() <= TOL
    assert z.min() == pytest.approx(-t, abs=1e-3 * t)  # the troughs are reached
    # periodic: one wavelength later is the same elevation
    inner = x[x < bed.end - s]
    np.testing.assert_allclose(bed.elevation(inner + s), bed.elevation(inner), atol=1e-9 * t)


def test_elevation_is_vectorised_and_keeps_the_shape() -> None:
    bed = tri()
    x = np.array([[3.0, 3.5], [4.0, 100.0]])
    z = bed.elevation(x)
    assert z.shape == (2, 2)
    np.testing.assert_allclose(z, [[0.0, -0.5], [-1.0, 0.0]], atol=TOL)
    assert bed.elevation(4.0).shape == ()


def test_elevation_rejects_nan() -> None:
    with pytest.raises(InputError, match="NaN or inf"):
        tri().elevation([3.0, float("nan")])


def test_smooth_bed_is_flat_and_canonical() -> None:
    assert Bed.smooth() == SMOOTH == Bed()
    assert np.all(SMOOTH.elevation(np.linspace(-5, 5, 11)) == 0.0)
    assert SMOOTH.n_waves == 0 and SMOOTH.mean_depression() == 0.0
    assert SMOOTH.area_per_wavelength == 0.0
    np.testing.assert_array_equal(SMOOTH.profile(-1.0, 2.0, 0.1), [[-1.0, 0.0], [2.0, 0.0]])


# --------------------------------------------------------------------------------------------
# integer number of wavelengths
# --------------------------------------------------------------------------------------------


def test_end_is_shortened_to_the_last_full_wavelength() -> None:
    bed = tri(start=3.0, end=10.9)  # 3.95 waves of s = 2
    assert bed.n_waves == 3 and bed.end == 9.0
    assert dataclasses.replace(bed) == bed  # idempotent: rebuilding changes nothing


def test_round_off_does_not_drop_a_wave() -> None:
    # 0.57 / 0.19 = 2.9999999999999996 in binary; that is three waves, not two
    bed = Bed("triangular", 0.19, 0.095, 45.0, 0.0, 0.57)
    assert bed.n_waves == 3 and bed.end == 0.57


def test_segment_shorter_than_one_wave_is_rejected() -> None:
    with pytest.raises(InputError, match=r"\[bed\] end - start = 1.5 m is shorter"):
        tri(start=0.0, end=1.5)


# --------------------------------------------------------------------------------------------
# validation
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"shape": "square"}, r"\[bed\] shape = 'square' is not a bed shape"),
        ({"amplitude": -1.0}, r"\[bed\] amplitude = -1 must be > 0 \(m\)"),
        ({"amplitude": 0.0}, r"\[bed\] amplitude = 0 must be > 0 \(m\)"),
        ({"wavelength": float("nan")}, r"\[bed\] wavelength = nan must be finite \(m\)"),
        ({"wavelength": "2"}, r"\[bed\] wavelength = '2' must be a real number \(m\)"),
        ({"amplitude": True}, r"\[bed\] amplitude = True must be a real number"),
        ({"side_angle_deg": 90.0}, r"\[bed\] side_angle_deg = 90 must be < 90 \(degrees\)"),
        ({"side_angle_deg": 0.0}, r"\[bed\] side_angle_deg = 0 must be > 0 \(degrees\)"),
        ({"start": 9.0, "end": 3.0}, r"\[bed\] start = 9 m must be < end = 3 m"),
        ({"start": float("inf")}, r"\[bed\] start = inf must be finite"),
    ],
)
def test_bad_sizes_are_rejected_naming_the_key(kwargs: dict, message: str) -> None:
    args = {"shape": "triangular", "wavelength": 2.0, "amplitude": 1.0, "start": 3.0,
            "end": 9.0, **kwargs}
    with pytest.raises(InputError, match=message):
        Bed(**args)


def test_triangular_wavelength_shorter_than_its_base_names_the_smallest() -> None:
    # 45 degrees, t = 1: base 2 m; 30 degrees: base 2 / tan(30) = 3.4641 m
    with pytest.raises(InputError, match=r"smallest wavelength for that angle is 2 m"):
        tri(s=1.9, end=12.0)
    with pytest.raises(InputError, match=r"smallest wavelength .* is 3.4641 m"):
        tri(s=3.0, theta=30.0, end=12.0)
    # exactly the base is allowed although tan(pi/4) = 1 - 1 ulp makes the base 2 + 1 ulp
    assert tri(s=2.0).crest_width == 0.0


@pytest.mark.parametrize("s", [2.0, 1.5])
def test_trapezoidal_needs_room_for_crest_and_trough(s: float) -> None:
    with pytest.raises(InputError, match=r"needs a wavelength > .* = 2 m"):
        trap(s=s, end=15.0)


def test_side_angle_only_for_angled_shapes() -> None:
    with pytest.raises(InputError, match="side_angle_deg = 30 applies only to"):
        Bed("sinusoidal", 2.0, 1.0, 30.0, 0.0, 4.0)
    with pytest.raises(InputError, match="side_angle_deg = 30 applies only to"):
        Bed("smooth", side_angle_deg=30.0)


def test_smooth_bed_takes_no_sizes() -> None:
    with pytest.raises(InputError, match="shape = 'smooth' takes no wavelength"):
        Bed("smooth", wavelength=1.0)


def test_ints_are_stored_as_floats() -> None:
    bed = Bed("triangular", 2, 1, 45, 3, 9)
    assert bed == tri() and all(isinstance(getattr(bed, f), float)
                                for f in ("wavelength", "amplitude", "start", "end"))


# --------------------------------------------------------------------------------------------
# profile
# --------------------------------------------------------------------------------------------


def _ranges(bed: Bed) -> list[tuple[float, float]]:
    s = bed.wavelength
    return [(bed.start - 2 * s, bed.end + 2 * s),        # whole segment and flat reaches
            (bed.start + 0.3 * s, bed.start + 2.61 * s),  # starts and ends mid-wave
            (bed.start + s, bed.start + 2 * s),           # exactly one wave, ends on corners
            (bed.end - 0.7 * s, bed.end + s),             # leaves the segment
            (bed.end + s, bed.end + 3 * s)]               # entirely flat


def _corners(bed: Bed) -> np.ndarray:
    """All kinks of a straight-sided bed: where the slope changes, by brute force on a grid."""
    p, z = bed._cell()
    x = (bed.start + np.arange(bed.n_waves)[:, None] * bed.wavelength + p[None, :]).ravel()
    x = np.unique(np.round(x, 12))
    h = 1e-7 * bed.wavelength
    slope_l = (bed.elevation(x) - bed.elevation(x - h)) / h
    slope_r = (bed.elevation(x + h) - bed.elevation(x)) / h
    return x[np.abs(slope_r - slope_l) > 1e-3]


@pytest.mark.parametrize("name", sorted(CORRUGATED))
def test_profile_vertices_lie_on_the_bed(name: str) -> None:
    bed = CORRUGATED[name]
    spacing = bed.wavelength / 7.3
    for x0, x1 in _ranges(bed):
        pts = bed.profile(x0, x1, spacing)
        assert pts.ndim == 2 and pts.shape[1] == 2
        assert pts[0, 0] == x0 and pts[-1, 0] == x1
        np.testing.assert_allclose(pts[:, 1], bed.elevation(pts[:, 0]), rtol=0.0,
                                   atol=TOL * max(1.0, bed.amplitude))
        seg = np.hypot(*np.diff(pts, axis=0).T)
        assert np.all(np.diff(pts[:, 0]) > 0.0)
        assert seg.min() > 1e-9 * bed.wavelength  # polyline_walls rejects zero-length segments


@pytest.mark.parametrize("name", [n for n in sorted(CORRUGATED) if "sinusoidal" not in n])
def test_straight_profiles_are_exact_and_hold_every_corner(name: str) -> None:
    bed = CORRUGATED[name]
    corners = _corners(bed)
    assert corners.size >= 2 * bed.n_waves  # the brute-force corner finder found something
    for x0, x1 in _ranges(bed):
        pts = bed.profile(x0, x1, 1e-3)
        inside = corners[(corners > x0) & (corners < x1)]
        gap = np.min(np.abs(pts[:, 0][None, :] - inside[:, None]), axis=1, initial=np.inf)
        assert np.all(gap <= TOL * max(1.0, abs(x1)))
        # the polyline *is* the bed: linear interpolation reproduces it everywhere
        x = np.linspace(x0, x1, 7_919)
        np.testing.assert_allclose(np.interp(x, pts[:, 0], pts[:, 1]), bed.elevation(x),
                                   rtol=0.0, atol=1e-9 * bed.amplitude)
        # and nothing but corners: every interior vertex is a kink (flat reaches are one segment)
        interior = pts[1:-1, 0]
        gap = np.min(np.abs(interior[:, None] - corners[None, :]), axis=1, initial=np.inf)
        assert np.all(gap <= TOL * max(1.0, abs(x1)))


@pytest.mark.parametrize("name", ["sinusoidal", "sinusoidal_lab"])
@pytest.mark.parametrize("spacing_per_s", [0.5, 0.1, 0.0137])
def test_sinusoid_chords_bounded_and_close_to_the_curve(name: str, spacing_per_s: float) -> None:
    bed = CORRUGATED[name]
    spacing = spacing_per_s * bed.wavelength
    pts = bed.profile(bed.start - bed.wavelength, bed.end + bed.wavelength, spacing)
    chords = np.hypot(*np.diff(pts, axis=0).T)
    on_sine = (pts[:-1, 0] >= bed.start) & (pts[1:, 0] <= bed.end)
    assert chords[on_sine].max() <= spacing
    assert np.sum(~on_sine) == 2  # the flat reaches either side are one segment each
    # crests and troughs are vertices
    x_trough = bed.start + (np.arange(bed.n_waves) + 0.5) * bed.wavelength
    assert np.min(np.abs(pts[:, 0][None, :] - x_trough[:, None]), axis=1).max() < TOL
    # chord sag <= h^2 kappa_max / 8 with kappa_max = t (2 pi / s)^2 / 2 and h <= spacing
    kappa = 0.5 * bed.amplitude * (2.0 * np.pi / bed.wavelength) ** 2
    x = np.linspace(bed.start, bed.end, 20_011)
    err = np.abs(np.interp(x, pts[:, 0], pts[:, 1]) - bed.elevation(x))
    assert err.max() <= kappa * spacing**2 / 8.0 * (1.0 + 1e-9)
    # not oversampled: within a factor 2 (+ rounding to even) of the fewest chords allowed
    n_min = bed.wavelength * math.hypot(1.0, math.pi * bed.amplitude / bed.wavelength) / spacing
    assert bed.sinusoid_segments(spacing) <= max(2, 2 * math.ceil(n_min / 2) + 2)


def test_profile_rejects_bad_ranges() -> None:
    with pytest.raises(InputError, match="x0 = 2 m must be < x1 = 1 m"):
        tri().profile(2.0, 1.0, 0.1)
    with pytest.raises(InputError, match="max_spacing = 0 must be > 0"):
        sine().profile(0.0, 1.0, 0.0)
    with pytest.raises(InputError, match="x1 = nan must be finite"):
        tri().profile(0.0, float("nan"), 0.1)


@pytest.mark.parametrize("name", sorted(CORRUGATED))
def test_profiles_build_sph_walls(name: str) -> None:
    # the consumer: sph.engine.walls.polyline_walls rejects degenerate polylines
    from sph.engine.walls import polyline_walls

    bed = CORRUGATED[name]
    dx = bed.amplitude / 4.0
    walls = polyline_walls(bed.profile(bed.start - bed.wavelength, bed.start + 3 * bed.wavelength,
                                       dx), dx, 1000.0)
    assert walls.x.size > 0


# --------------------------------------------------------------------------------------------
# areas
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(CORRUGATED))
def test_area_per_wavelength_by_quadrature(name: str) -> None:
    bed = CORRUGATED[name]
    s = bed.wavelength
    a, b = bed.start + s, bed.start + 2 * s
    breaks = None if bed.shape == "sinusoidal" else list(a + bed._cell()[0][1:-1])
    area, _ = quad(lambda x: -float(bed.elevation(x)), a, b, points=breaks, epsabs=0.0,
                   epsrel=1e-13, limit=200)
    assert bed.area_per_wavelength == pytest.approx(area, rel=1e-10)
    assert bed.mean_depression() == pytest.approx(area / s, rel=1e-10)
    # the whole segment through the exact polyline (trapezoid rule is exact on straight pieces;
    # for the sinusoid it is the trapezoid rule of a periodic function, exact for 1 - cos)
    pts = bed.profile(bed.start - s, bed.end + s, s / 64)
    total = -np.sum(0.5 * (pts[1:, 1] + pts[:-1, 1]) * np.diff(pts[:, 0]))
    assert total == pytest.approx(bed.n_waves * bed.area_per_wavelength, rel=1e-10)


def test_hand_computed_areas() -> None:
    # triangle s = 2 t: t^2; with crest the V area stays t^2 (= t b / 2 with b = 2 t)
    assert tri().area_per_wavelength == pytest.approx(1.0, rel=1e-14)
    assert tri(s=3.0, end=12.0).area_per_wavelength == pytest.approx(1.0, rel=1e-14)
    # trapezoid s = 4 t at 45 deg: trough 1 + one side run 1 -> 2 t^2; sinusoid: t s / 2
    assert trap().area_per_wavelength == pytest.approx(2.0, rel=1e-14)
    assert sine().area_per_wavelength == pytest.approx(1.0, rel=1e-14)
    # the example scenes' three beds (s = 2, 4, 2 t_c) all hold t_c / 2 on average
    for name in ("triangular_lab", "trapezoidal_lab", "sinusoidal_lab"):
        assert CORRUGATED[name].mean_depression() == pytest.approx(0.018, rel=1e-12)


@pytest.mark.parametrize("start", [-1.2943390558065285e307, -1.0e5])
def test_a_segment_of_too_many_waves_is_refused(start: float) -> None:
    """A start far upstream (found by the scene fuzzing: the wave count overflowed to inf and
    math.floor raised OverflowError) is refused with a message naming start and end."""
    with pytest.raises(InputError,
                       match=r"start = .* end = .* must hold <= 1e\+06 wavelengths"):
        Bed(shape="triangular", wavelength=0.072, amplitude=0.036, start=start, end=6.0)
