"""Tests of the 2D SPH smoothing kernels in :mod:`sph.engine.kernel`.

Tolerances are stated next to each check. The kernels are piecewise polynomials compiled with
LLVM fast-math (reassociation, FMA contraction, reciprocal division), so two algebraically equal
evaluations differ by a few ulp: "round-off" bounds are ``1e-12`` relative (about 4500 eps).
Quadratures of the polynomial pieces are exact to ~1e-15. A wrong normalisation constant,
exponent, sign or branch shows up at >= 1e-3, many orders of magnitude above every tolerance.
"""

from __future__ import annotations

import math
import os
import textwrap
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import j0

from reference.errors import InputError
from sph.engine import kernel as k

ROOT = Path(__file__).resolve().parents[2]
KINDS = [k.WENDLAND_C2, k.CUBIC_SPLINE]
HS = [1.0e-3, 0.013, 1.0, 7.5]  # m: lab spacing to coarse prototype runs
ALPHA = {k.WENDLAND_C2: 7.0 / (4.0 * math.pi), k.CUBIC_SPLINE: 10.0 / (7.0 * math.pi)}
RTOL = 1.0e-12  # round-off, see the module docstring
QUAD = {"epsabs": 0.0, "epsrel": 1.0e-13, "limit": 200}


def _w(kind: int):
    return np.vectorize(lambda r, h: k.kernel_w(kind, r, h), otypes=[float])


def _dwdr(kind: int):
    return np.vectorize(lambda r, h: k.kernel_dwdr(kind, r, h), otypes=[float])


def _grad(kind: int):
    return np.vectorize(lambda r, h: k.grad_factor(kind, r, h), otypes=[float])


def _radial(f, h: float) -> float:
    """int_0^{2h} f(r) dr, split at the cubic's joint r = h (harmless for Wendland)."""
    return quad(f, 0.0, h, **QUAD)[0] + quad(f, h, k.SUPPORT * h, **QUAD)[0]


# --- API ---------------------------------------------------------------------------------------


def test_constants() -> None:
    assert (k.WENDLAND_C2, k.CUBIC_SPLINE) == (0, 1)
    assert k.KERNELS == {"wendland": 0, "cubic": 1}
    assert k.SUPPORT == 2.0 and k.H_OVER_DX_DEFAULT == 1.3


@pytest.mark.parametrize("kind", KINDS)
def test_dispatch_matches_direct(kind: int) -> None:
    direct_w = {k.WENDLAND_C2: k.wendland_w, k.CUBIC_SPLINE: k.cubic_w}[kind]
    direct_d = {k.WENDLAND_C2: k.wendland_dwdr, k.CUBIC_SPLINE: k.cubic_dwdr}[kind]
    for r in np.linspace(0.0, 3.0, 61):
        assert k.kernel_w(kind, r, 1.1) == direct_w(r, 1.1)  # same code path: exactly equal
        assert k.kernel_dwdr(kind, r, 1.1) == direct_d(r, 1.1)


def test_unknown_kind_and_nan_distance_give_nan() -> None:
    """No exception inside the particle loops: NaN reaches the solver's health check."""
    for f in (k.kernel_w, k.kernel_dwdr, k.grad_factor):
        assert math.isnan(f(7, 0.5, 1.0))
        for kind in KINDS:
            assert math.isnan(f(kind, math.nan, 1.0))


# --- normalisation and moments -----------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h", HS)
def test_normalisation(kind: int, h: float) -> None:
    """int W dA = 2 pi int_0^{2h} W r dr = 1; quad is exact to ~1e-15 on polynomial pieces."""
    total = 2.0 * math.pi * _radial(lambda r: k.kernel_w(kind, r, h) * r, h)
    assert total == pytest.approx(1.0, abs=1e-10)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h", HS)
def test_first_gradient_moment_radial(kind: int, h: float) -> None:
    """int x_a dW/dx_b dA = -delta_ab (integration by parts against int W dA = 1).

    With dW/dx_b = W'(r) x_b / r and int x_a x_b g(r) dA = delta_ab/2 int r^2 g(r) dA (2D
    isotropy), the diagonal moment is 1/2 int_0^{2h} r W'(r) 2 pi r dr = pi int r^2 W' dr.
    """
    moment = math.pi * _radial(lambda r: r * r * k.kernel_dwdr(kind, r, h), h)
    assert moment == pytest.approx(-1.0, abs=1e-10)  # quadrature accuracy, as above


@pytest.mark.parametrize("kind", KINDS)
def test_gradient_moments_cartesian(kind: int) -> None:
    """Zeroth moment int grad W dA = 0 and first moment -delta_ab on a 2D midpoint grid.

    The grid (spacing d = h/40) is shifted by (0.3 d, -0.17 d) so that no symmetry makes the sums
    vanish identically. The midpoint sum of a compactly supported function errs by the Fourier
    transform at the grid's reciprocal lattice (Poisson summation); grad W of these C2 kernels
    has a transform decaying like |k|^-4, so the error is ~(d/h)^4 = 3.9e-7 (measured: <= 7e-8
    at d = h/40, falling ~16x per halving of d). Tolerance (d/h)^4 on h * zeroth moment
    (made dimensionless) and on the first moment.
    """
    h, n = 0.7, 40
    d = h / n
    ax = (np.arange(-2 * n - 1, 2 * n + 1) + 0.5 + 0.3) * d
    ay = (np.arange(-2 * n - 1, 2 * n + 1) + 0.5 - 0.17) * d
    x, y = np.meshgrid(ax, ay, indexing="ij")
    f = _grad(kind)(np.hypot(x, y), h)
    gx, gy = x * f, y * f  # grad W relative to the origin
    area = d * d
    tol = (d / h) ** 4
    assert abs(gx.sum() * area * h) < tol and abs(gy.sum() * area * h) < tol
    m = np.array([[(x * gx).sum(), (x * gy).sum()], [(y * gx).sum(), (y * gy).sum()]]) * area
    np.testing.assert_allclose(m, -np.eye(2), rtol=0.0, atol=tol)


# --- pointwise shape ---------------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h", [0.013, 1.0])
def test_dwdr_is_derivative_of_w(kind: int, h: float) -> None:
    """Central differences with step s = 1e-5 h.

    Error: truncation s^2/6 |W'''| <= ~2e-10 and round-off ~eps W / s ~ 2e-11, both in units of
    alpha_D / h^3 (the scale of dW/dr, alpha_D = alpha h^-2); tolerance 1e-8 of that scale. q
    starts at 0.01 so that r - s stays positive (the formulas are not even in r).
    """
    s = 1.0e-5 * h
    r = np.linspace(0.01, 2.2, 2191) * h
    w = _w(kind)
    fd = (w(r + s, h) - w(r - s, h)) / (2.0 * s)
    scale = ALPHA[kind] / h**3
    np.testing.assert_allclose(_dwdr(kind)(r, h), fd, rtol=0.0, atol=1e-8 * scale)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h", HS)
def test_compact_support_positive_monotone(kind: int, h: float) -> None:
    w, dw = _w(kind), _dwdr(kind)
    # exactly zero at and beyond r = 2h, positive just inside
    out = np.array([2.0, np.nextafter(2.0, 3.0), 2.5, 3.0, 1.0e6]) * h
    assert np.all(w(out, h) == 0.0) and np.all(dw(out, h) == 0.0)
    assert np.all(_grad(kind)(out, h) == 0.0)
    assert w((2.0 - 1e-3) * h, h) > 0.0
    # W >= 0 and non-increasing, dW/dr <= 0. Exact comparisons: neighbouring samples differ by
    # >= ~1e-8 relative (W ~ 1 - c q^2 near q = 0 with dq = 1e-4), far above round-off
    r = np.linspace(0.0, 3.0, 30001) * h
    wr = w(r, h)
    assert np.all(wr >= 0.0)
    assert np.all(np.diff(wr) <= 0.0)
    assert np.all(dw(r, h) <= 0.0)
    assert k.kernel_w(kind, 0.0, h) == pytest.approx(
        ALPHA[kind] / h**2, rel=RTOL)  # f(0) = 1 for both
    assert k.kernel_dwdr(kind, 0.0, h) == 0.0  # smooth peak


@pytest.mark.parametrize("h", HS)
def test_cubic_joint_continuity(h: float) -> None:
    """The cubic spline is C2 across q = 1: W, W' and W'' agree from both sides."""
    a2, a3, a4 = ALPHA[k.CUBIC_SPLINE] / h**2, ALPHA[k.CUBIC_SPLINE] / h**3, ALPHA[1] / h**4
    lo, hi = np.nextafter(h, 0.0), h  # last r of the inner branch, first of the outer one
    # both branches give f(1) = 1/4 and f'(1) = -3/4 at the joint (round-off)
    for r in (lo, hi):
        assert k.cubic_w(r, h) == pytest.approx(0.25 * a2, rel=1e-13)
        assert k.cubic_dwdr(r, h) == pytest.approx(-0.75 * a3, rel=1e-13)
    # one-sided differences of W' with step s: error s/2 |W'''| <= 2.25 s alpha_D/h^4
    # (|f'''| = 4.5 inside, 1.5 outside); both sides must give f''(1) = 3/2
    s = 1.0e-6 * h
    left = (k.cubic_dwdr(lo, h) - k.cubic_dwdr(lo - s, h)) / s
    right = (k.cubic_dwdr(hi + s, h) - k.cubic_dwdr(hi, h)) / s
    for d2 in (left, right):
        assert d2 == pytest.approx(1.5 * a4, abs=1e-5 * a4)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h", HS)
def test_grad_factor(kind: int, h: float) -> None:
    r = np.linspace(1e-3, 2.5, 2500) * h
    np.testing.assert_allclose(_grad(kind)(r, h), _dwdr(kind)(r, h) / r, rtol=RTOL, atol=0.0)
    # finite limit as r -> 0: -5 alpha_D / h^2 (Wendland), -3 alpha_D / h^2 (cubic)
    limit = {k.WENDLAND_C2: -5.0, k.CUBIC_SPLINE: -3.0}[kind] * ALPHA[kind] / h**4
    for r0, rel in ((1e-8 * h, 2e-8), (1e-300, RTOL), (5e-324, RTOL)):  # 5e-324: subnormal
        # F(q) - F(0) = O(q) relative (1.5 q Wendland, 0.75 q cubic), below rel
        value = k.grad_factor(kind, r0, h)
        assert math.isfinite(value) and value == pytest.approx(limit, rel=rel)
    assert k.grad_factor(kind, 0.0, h) == 0.0  # the self term has no gradient


# --- lattice density ---------------------------------------------------------------------------


def _brute_lattice(kind: int, h_over_dx: float, n: int = 20) -> float:
    """Independent NumPy re-implementation of the lattice sum, from the kernel formulas."""
    i = np.arange(-n, n + 1, dtype=float)
    q = np.hypot(*np.meshgrid(i, i, indexing="ij")).ravel() / h_over_dx
    if kind == k.WENDLAND_C2:
        f = np.where(q < 2.0, np.clip(1.0 - q / 2.0, 0.0, None) ** 4 * (2.0 * q + 1.0), 0.0)
    else:
        inner = 1.0 - 1.5 * q**2 + 0.75 * q**3
        outer = 0.25 * np.clip(2.0 - q, 0.0, None) ** 3
        f = np.where(q < 1.0, inner, np.where(q < 2.0, outer, 0.0))
    return float(np.sort(f).sum() * ALPHA[kind] / h_over_dx**2)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("h_over_dx", [1.0, 1.2, 1.3, 1.5, 2.0, 2.5, 4.0])
def test_lattice_matches_brute_force(kind: int, h_over_dx: float) -> None:
    # a 41 x 41 lattice covers the support (radius <= 8 dx here) with room to spare; the two
    # sums differ only in summation order and fast-math: round-off of ~300 terms of size <= 1
    ratio = k.lattice_density_ratio(kind, h_over_dx)
    assert ratio == pytest.approx(_brute_lattice(kind, h_over_dx), rel=1e-13)


def test_lattice_bias_wendland_default(record_property) -> None:
    """The notes' ~1 % bias, measured: 1.0473 % at h/dx = 1.3 (1.80 % at 1.2, 0.51 % at 1.5)."""
    bias = {x: k.lattice_density_ratio(k.WENDLAND_C2, x) - 1.0 for x in (1.2, 1.3, 1.5)}
    record_property("wendland_lattice_bias", bias)
    print(f"Wendland C2 lattice density bias: {bias}")
    assert bias[1.3] == pytest.approx(0.010473152, abs=1e-8)  # pinned; verified below
    assert bias[1.2] == pytest.approx(0.017951743, abs=1e-8)
    assert bias[1.5] == pytest.approx(0.005142341, abs=1e-8)


@pytest.mark.parametrize("kind", KINDS)
def test_lattice_bias_poisson_summation(kind: int) -> None:
    """Independent route: sum_j W(x_j) dx^2 - 1 = sum_{k != 0} W_hat(2 pi k / dx) (Poisson).

    W_hat(kappa) = 2 pi int_0^{2h} W(r) J0(kappa r) r dr by quadrature, summed over |k_i| <= K
    = 20 (dx = 1, h = 1.3). W_hat decays like C kappa^-5 with C ~ 20 (measured), so the omitted
    shells add ~C / (3 (2 pi)^4 K^3) ~ 5e-7; tolerance 2e-6. Wendland C2 is positive definite
    (Wendland 1995): every W_hat > 0, which is why its bias is positive.
    """
    h, kmax = 1.3, 20
    i = np.arange(-kmax, kmax + 1)
    k2 = np.add.outer(i * i, i * i).ravel()
    shells, counts = np.unique(k2[k2 > 0], return_counts=True)
    opts = {"epsabs": 1e-15, "epsrel": 1e-12, "limit": 400}

    def w_hat(kappa: float) -> float:
        f = lambda r: k.kernel_w(kind, r, h) * j0(kappa * r) * r  # noqa: E731
        return 2.0 * math.pi * (quad(f, 0.0, h, **opts)[0] + quad(f, h, 2.0 * h, **opts)[0])

    terms = np.array([w_hat(2.0 * math.pi * math.sqrt(s)) for s in shells])
    excess = float(np.sum(counts * terms))
    assert k.lattice_density_ratio(kind, h) - 1.0 == pytest.approx(excess, abs=2e-6)
    if kind == k.WENDLAND_C2:
        assert np.all(terms > 0.0)


def test_lattice_bias_trend() -> None:
    """Expected trend: the bias falls as h/dx grows, like (h/dx)^-5 for Wendland.

    By Poisson summation the excess is sum_{k != 0} W_hat(2 pi k h/dx) (W_hat of the unit-h
    kernel): positive and decreasing for Wendland C2 (positive definite, W_hat decreasing over
    this range), ~(h/dx)^-5 asymptotically. The M4 spline is not positive definite, its transform
    changes sign, so its bias oscillates about 0: checked only to stay small and to vanish.
    """
    grid = np.arange(1.0, 2.5 + 1e-9, 0.01)
    wend = np.array([k.lattice_density_ratio(k.WENDLAND_C2, x) - 1.0 for x in grid])
    assert np.all(wend > 0.0) and np.all(np.diff(wend) < 0.0)  # steps >= 1e-6, round-off 1e-15
    # doubling h/dx from 3 to 6 divides the excess by ~2^5 = 32 (measured 32.1)
    b3, b6 = (k.lattice_density_ratio(k.WENDLAND_C2, x) - 1.0 for x in (3.0, 6.0))
    assert 20.0 < b3 / b6 < 50.0
    cubic = np.array([k.lattice_density_ratio(k.CUBIC_SPLINE, x) - 1.0 for x in grid])
    assert np.max(np.abs(cubic)) < 4e-3  # measured max 3.5e-3 at h/dx ~ 1.5
    assert cubic.min() < 0.0 < cubic.max()  # sign changes: no monotone trend
    assert abs(k.lattice_density_ratio(k.CUBIC_SPLINE, 6.0) - 1.0) < 1e-5  # vanishes too


# --- validated helpers -------------------------------------------------------------------------


def test_smoothing_length_and_mass_values() -> None:
    assert k.smoothing_length(0.01) == pytest.approx(0.013, rel=1e-15)
    assert k.smoothing_length(0.02, 1.0) == 0.02 and k.smoothing_length(0.02, 2.5) == 0.05
    assert k.particle_mass(0.01, 1000.0) == pytest.approx(0.1, rel=1e-15)  # kg per m depth
    assert k.kernel_kind("wendland") == k.WENDLAND_C2 and k.kernel_kind("cubic") == 1
    assert k.kernel_kind(" Wendland ") == 0


@pytest.mark.parametrize("dx", [0.0, -0.01, math.nan, math.inf, "0.01", None, True])
def test_smoothing_length_rejects_dx(dx) -> None:
    with pytest.raises(InputError, match="dx"):
        k.smoothing_length(dx)


@pytest.mark.parametrize("ratio", [0.99, 2.51, 0.0, -1.3, math.nan, math.inf, "1.3"])
def test_smoothing_length_rejects_ratio(ratio) -> None:
    with pytest.raises(InputError, match="h_over_dx"):
        k.smoothing_length(0.01, ratio)


@pytest.mark.parametrize(
    ("dx", "rho0", "name"),
    [(0.0, 1000.0, "dx"), (math.nan, 1000.0, "dx"), (0.01, 0.0, "rho0"),
     (0.01, -1000.0, "rho0"), (0.01, math.inf, "rho0"), (1e200, 1e200, "particle mass"),
     (1e-200, 1e-200, "particle mass")],
)
def test_particle_mass_rejects(dx, rho0, name: str) -> None:
    with pytest.raises(InputError, match=name):
        k.particle_mass(dx, rho0)


@pytest.mark.parametrize("name", ["gaussian", "", "Wendland C2", 0, None])
def test_kernel_kind_rejects(name) -> None:
    with pytest.raises(InputError, match="kernel") as info:
        k.kernel_kind(name)
    assert "'wendland'" in str(info.value) and "'cubic'" in str(info.value)


@pytest.mark.parametrize(("kind", "ratio"), [(2, 1.3), (-1, 1.3), (1.0, 1.3), (True, 1.3),
                                             (0, 0.0), (0, math.nan), (0, 10.5)])
def test_lattice_density_ratio_rejects(kind, ratio) -> None:
    with pytest.raises(InputError, match="kind" if ratio == 1.3 else "h_over_dx"):
        k.lattice_density_ratio(kind, ratio)


def test_errors_are_value_errors() -> None:
    assert issubclass(InputError, ValueError)


# --- pure Python path --------------------------------------------------------------------------


_RUN_SCRIPT = textwrap.dedent('''
    import json
    import numpy as np
    from sph.engine import kernel as k

    def cases():
        out = {"jit": hasattr(k.wendland_w, "py_func")}
        rs = [float(r) for r in np.linspace(0.0, 2.2, 45)] + [1.0, 1e-300, 2.0]
        for name in ("wendland_w", "wendland_dwdr", "cubic_w", "cubic_dwdr"):
            f = getattr(k, name)
            out[name] = [f(r * h, h) for h in (0.013, 1.0) for r in rs]
        for name in ("kernel_w", "kernel_dwdr", "grad_factor"):
            f = getattr(k, name)
            out[name] = [f(kind, r * 0.7, 0.7) for kind in (0, 1) for r in rs]
        out["lattice"] = [k.lattice_density_ratio(kind, x) for kind in (0, 1)
                          for x in (1.2, 1.3, 1.5)]
        return out

    if __name__ == "__main__":
        print(json.dumps(cases()))
''')


@pytest.mark.skipif(os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0"),
                    reason="compares against the compiled path, which NUMBA_DISABLE_JIT turns off")
def test_pointwise_agree_without_jit(plain_and_jit) -> None:
    """NUMBA_DISABLE_JIT=1 (plain Python) gives the compiled values to round-off.

    Catches numba-only semantics and drift between the paths; fast-math reassociation and FMA
    change results by a few ulp, hence RTOL (plus an absolute floor of 1e-12 of the kernel's
    scale alpha_D / h^k for values that cancel to ~0).
    """
    plain, jit = plain_and_jit(_RUN_SCRIPT, "cases")
    assert plain.pop("jit") is False and jit.pop("jit") is True
    assert plain.keys() == jit.keys()
    for name, values in jit.items():
        a, b = np.array(plain[name]), np.array(values)
        atol = 1e-12 * np.max(np.abs(b))
        np.testing.assert_allclose(a, b, rtol=RTOL, atol=atol, err_msg=name)
