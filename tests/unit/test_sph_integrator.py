"""Loop kernels of the time step against the NumPy expressions they replace (bit-identical)."""

from __future__ import annotations

import numpy as np
import pytest

from sph.engine.integrator import kick, kick_drift, predict, rate_maxima
from sph.engine.neighbours import permute
from sph.engine.physics import BOUNDARY, FLUID, INACTIVE, INFLOW, OUTFLOW


def _state(n: int = 500, seed: int = 4):
    rng = np.random.default_rng(seed)
    arrays = {k: rng.standard_normal(n) for k in ("x", "y", "u", "v", "ax", "ay", "drho",
                                                    "xu", "xv")}
    arrays["rho"] = 1000.0 + rng.standard_normal(n)
    arrays["kind"] = rng.choice(np.array([FLUID, BOUNDARY, INFLOW, OUTFLOW, INACTIVE],
                                         np.int8), n)
    return arrays


@pytest.mark.parametrize("period", [0.0, 0.7])
def test_kick_drift_matches_numpy(period: float) -> None:
    s = _state()
    half, dt, xmin = 1.3e-4, 2.6e-4, -0.2
    ref = {k: a.copy() for k, a in s.items()}
    ref["u"] += half * ref["ax"]
    ref["v"] += half * ref["ay"]
    ref["rho"] += half * ref["drho"]
    m = np.isin(ref["kind"], (FLUID, INFLOW, OUTFLOW))
    ref["x"][m] += dt * (ref["u"][m] + ref["xu"][m])
    ref["y"][m] += dt * (ref["v"][m] + ref["xv"][m])
    if period:
        ref["x"][m] = xmin + np.mod(ref["x"][m] - xmin, period)
    kick_drift(s["x"], s["y"], s["u"], s["v"], s["rho"], s["ax"], s["ay"], s["drho"], s["xu"],
               s["xv"], s["kind"], half, dt, xmin, period)
    for k in ("x", "y", "u", "v", "rho"):
        np.testing.assert_array_equal(s[k], ref[k], err_msg=k)
    assert np.any(~m) and np.all(s["x"][~m] == _state()["x"][~m])  # the others did not move
    if period:
        assert np.all((s["x"][m] >= xmin) & (s["x"][m] < xmin + period))


def test_predict_and_kick_match_numpy() -> None:
    s = _state()
    half = 1e-4
    out = [np.full(500, np.nan) for _ in range(3)]
    predict(s["u"], s["v"], s["rho"], s["ax"], s["ay"], s["drho"], half, *out)
    np.testing.assert_array_equal(out[0], s["u"] + half * s["ax"])
    np.testing.assert_array_equal(out[1], s["v"] + half * s["ay"])
    np.testing.assert_array_equal(out[2], s["rho"] + half * s["drho"])
    ref = (s["u"] + half * s["ax"], s["v"] + half * s["ay"], s["rho"] + half * s["drho"])
    kick(s["u"], s["v"], s["rho"], s["ax"], s["ay"], s["drho"], half)
    for got, want in zip((s["u"], s["v"], s["rho"]), ref, strict=True):
        np.testing.assert_array_equal(got, want)


def test_rate_maxima_and_permute() -> None:
    s = _state()
    visc = np.abs(s["xu"])
    a2, vm = rate_maxima(s["ax"], s["ay"], visc)
    assert a2 == np.max(s["ax"] ** 2 + s["ay"] ** 2) and vm == np.max(visc)
    # the first 300 entries take a[order] (order may point past them); the rest stay put
    order = np.random.default_rng(1).permutation(500)[:300]
    for group in ((s["x"], s["y"]), (s["kind"],), (np.arange(500, dtype=np.int64),)):
        want = [np.concatenate([a[order], a[300:]]) for a in group]
        permute(group, order, np.empty(500, group[0].dtype))
        for got, ref in zip(group, want, strict=True):
            np.testing.assert_array_equal(got, ref)
