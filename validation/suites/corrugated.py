"""Corrugated beds: the four beds of the source paper at the same inflow, against the smooth bed
and the published findings.

The source paper (Syamsuri & Bhimadi, "Meshfree method to predict the effect of corrugated bed
on hydraulic jump characteristic especially energy dissipation", sections "The energy
dissipation of the jump" and "Summary") runs smooth, triangular, trapezoidal and sinusoidal
beds and claims that corrugations raise E_L/E1 (its Fig. 6; about 22 % more on the sinusoidal
bed than on the smooth one for F1 < 5, under 2.5 % for F1 > 5), that the specific energy
downstream is lowest on the sinusoidal bed (Fig. 7), that its high-vorticity area is the
largest (Fig. 8) and that "the sinusoidal bed has the highest energy dissipation". The
laboratory studies of ``data/corrugated_bed_findings.csv`` report the tailwater about 20 %
lower and the jump 35-50 % shorter on corrugated beds.

:func:`corrugated_suite` runs the scenes ``data/scenes/<bed>_f4.toml`` (y1 = 0.1 m, F1 = 4,
the tailgate controller holding the toe at 1 m) in the SPH flume (:mod:`sph.scenarios.flume`) with
the same numerics, measures per bed the tailwater that holds the jump, y2, E_L/E1, the jump
length, the toe (each mean +- std over the averaging window), the specific energy at a section
upstream and downstream of the jump over time, and the vorticity field, and compares the
corrugated beds with the smooth one (:func:`claim_rows`, :func:`paper_claims`). The smooth
bed at the report's settings *is* the report's ``sph_default`` suite: its result is reused
(:func:`from_sph_default`), not run again.

Verdicts (:func:`verdict`): a change is *inconclusive* when its SPH scatter (the std over the
averaging window, propagated to the change) is at least as large as the change itself; else it
*agrees* when change +- scatter overlaps the published range and *does not agree* when not.
"""

from __future__ import annotations

import html
import math
import re
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from reference.atomic import atomic_savefig
from validation.datasets import DATA_DIR, corrugated_bed_findings
from validation.defaults import CORRUGATED_START_TAILWATER, CORRUGATED_VISCOSITY
from validation.plots import pyplot
from validation.tables import finite, plus_minus, write_csv

plt = pyplot()

BEDS = ("smooth", "triangular", "trapezoidal", "sinusoidal")
CORRUGATED_BEDS = BEDS[1:]
SCENES_DIR = DATA_DIR / "scenes"
PAPER = ("Syamsuri & Bhimadi, 'Meshfree method to predict the effect of corrugated bed on "
         "hydraulic jump characteristic especially energy dissipation' (the source paper), "
         "Figs. 6-8 and Summary")
# the report's settings: quick = the sph_default quick case's resolution, full = the
# sph_default full case's, plus the F1 ladder of the E_L/E1-F1 chart (Fig. 6 analogue), all
# four beds at the quick resolution: at 10 particles per y1 one F1 = 6 run alone would take
# hours on one thread (4.5x the particle-steps of F1 = 4). 6 s of flow, the last 3 s
# averaged: the tailgate controller (integral time 4 s) moves the corrugated beds' tailwater
# 8-10 % from its start, which 3 s did not cover. The closure is the mixing length for every
# bed (validation.defaults): sph_default's smooth bed, run with the eddy closure, is then not
# this suite's, which runs its own
SETTINGS: dict[str, dict[str, Any]] = {
    "quick": {"particles_per_y1": 5, "t_end": 6.0, "average": 3.0,
              "viscosity": CORRUGATED_VISCOSITY},
    "full": {"particles_per_y1": 10, "t_end": 6.0, "average": 3.0,
             "viscosity": CORRUGATED_VISCOSITY,
             "ladder": {"F1": [3.0, 4.0, 5.0, 6.0], "particles_per_y1": 5, "t_end": 6.0,
                        "average": 3.0}},
}
# a single published figure stated as "about X" (or one rounded number) is read as the band
# X +- 5 percentage points: the studies round (IZ07 and MSH give "-20" / "about -20" over 42
# tests and 7 beds), and 15-25 % is what rounds to "about 20 %"
ROUNDING_PP = 5.0
# particles across the corrugation depth at which the triangular bed's corrugated effect had
# nearly gone (docs/flume.md, "With resolution the corrugated effect shrinks"): below it the
# report says its verdicts are a coarse resolution's
RESOLVED_PER_TC = 7.9  # 22 per y1: 7.92 across t_c = 0.36 y1
# the claims of the findings table that the suite checks, with the column they are read from
CLAIMS = {
    "tailwater": ("tailwater_or_conjugate_depth_change_pct", "tailwater (conjugate depth y2)",
                  "%"),
    "jump_length": ("jump_length_change_pct", "jump length", "%"),
}
VERDICTS = ("agrees", "does not agree", "inconclusive")
SERIES_KEYS = ("t", "y1", "y2", "x_toe", "tailwater", "EL_over_E1")
SUMMARY_KEYS = ("tailwater", "y2", "EL_over_E1", "jump_length", "rise_length",
                "roller_length", "eps", "eps_momentum", "x_toe", "y1", "F1", "E1", "E2", "q2",
                "y2_momentum", "beta2", "M2")
VORTICITY_EVERY_Y1 = 1.0  # high-vorticity area sampled every sqrt(y1/g) (0.1 s at y1 = 0.1 m)


# --- published findings ----------------------------------------------------------------------

_NUMBER = re.compile(r"(?<![\w=.])[+-]?\d+(?:\.\d+)?")


def published_numbers(text: str) -> list[float]:
    """The percentages a findings cell states, e.g. ``"about -20 at F1=12 (tailwater)"`` ->
    ``[-20.0]``; text in parentheses and numbers after ``=`` (conditions such as F1=12) are
    not figures of the change. Qualitative cells ("'appreciably smaller'") give ``[]``."""
    if not isinstance(text, str):
        return []
    bare = re.sub(r"\([^)]*\)", " ", text)
    bare = re.sub(r"\bat\b.*", " ", bare)  # "about -20 at F1=12": the condition, not a figure
    return [float(m) for m in _NUMBER.findall(bare)]


def published_ranges(data: Any = None) -> dict[str, Any]:
    """The published changes of the corrugated-bed studies as bands to compare with.

    Parameters
    ----------
    data : validation.datasets.Dataset, optional
        The findings table (default :func:`validation.datasets.corrugated_bed_findings`).

    Returns
    -------
    dict
        Per claim (``tailwater``, ``jump_length``): ``band`` [lo, hi] in % change from the
        smooth bed, ``values`` (``study``, ``value``, ``text``, ``status`` of each corrugated
        row that states a number), ``qualitative`` (the rows that state it in words) and
        ``basis``; ``energy``: the figures stated for energy dissipation (direction only:
        band (0, inf)); ``citation``: the table's header lines.
        Rows whose ``bed_type`` is not a corrugated bed (strip roughness) are left out.

    Raises
    ------
    reference.errors.InputError
        If a claim has no number in any corrugated row.
    """
    from reference.errors import InputError

    d = corrugated_bed_findings() if data is None else data
    corr = [i for i, b in enumerate(d["bed_type"]) if "corrugated" in str(b)]
    out: dict[str, Any] = {"citation": list(d.citation)}
    for claim, (col, label, _) in CLAIMS.items():
        vals, words = [], []
        for i in corr:
            text = str(d[col][i])
            nums = published_numbers(text)
            entry = {"study": str(d["study"][i]), "text": text, "status": str(d["status"][i])}
            if nums:
                vals += [entry | {"value": v} for v in nums]
            elif text.strip():
                words.append(entry)
        if not vals:
            raise InputError(f"findings: no number for the {label} in any corrugated "
                             "row")
        lo, hi = min(v["value"] for v in vals), max(v["value"] for v in vals)
        if lo == hi:
            lo, hi = lo - ROUNDING_PP, hi + ROUNDING_PP
            basis = (f"one figure ({vals[0]['value']:+g} %) +- {ROUNDING_PP:g} points "
                     "(the studies round)")
        else:
            basis = "the range of the studies' figures"
        out[claim] = {"band": [lo, hi], "values": vals, "qualitative": words, "basis": basis}
    energy = [{"study": str(d["study"][i]), "text": str(d["energy_dissipation_change"][i]),
               "status": str(d["status"][i])}
              for i in corr if str(d["energy_dissipation_change"][i]).strip()]
    out["energy"] = {"band": [0.0, math.inf], "values": energy,
                     "basis": "direction only: E_L/E1 higher than on the smooth bed (the source "
                              "paper's Fig. 6; TOK +6 % in the findings; the paper's own SPH "
                              "about +22 % on the sinusoidal bed for F1 < 5)"}
    return out


# --- pure comparisons ------------------------------------------------------------------------

def relative_change(value: float | None, value_std: float | None, ref: float | None,
                    ref_std: float | None) -> tuple[float | None, float | None]:
    """Change of ``value`` from ``ref`` in percent, and its scatter.

    The scatter propagates the two stds (independent runs) to the ratio:
    ``100 |value/ref| sqrt((s_v/value)^2 + (s_r/ref)^2)``; a missing std counts as 0.

    Returns
    -------
    (change, scatter) : float or None each
        None where a value is missing or ``ref`` (or ``value``, for the scatter) is 0.
    """
    if not finite(value, ref) or ref == 0:
        return None, None
    ratio = value / ref  # type: ignore[operator]
    sv = value_std if finite(value_std) else 0.0
    sr = ref_std if finite(ref_std) else 0.0
    if value == 0:
        return 100.0 * (ratio - 1.0), None
    scatter = 100.0 * abs(ratio) * math.hypot(sv / value, sr / ref)  # type: ignore[operator]
    return 100.0 * (ratio - 1.0), scatter


def absolute_change(value: float | None, value_std: float | None, ref: float | None,
                    ref_std: float | None) -> tuple[float | None, float | None]:
    """``value - ref`` and its scatter ``hypot(s_v, s_r)`` (a missing std counts as 0)."""
    if not finite(value, ref):
        return None, None
    sv = value_std if finite(value_std) else 0.0
    sr = ref_std if finite(ref_std) else 0.0
    return value - ref, math.hypot(sv, sr)  # type: ignore[operator]


def verdict(change: float | None, scatter: float | None,
            band: Sequence[float]) -> tuple[str, str]:
    """Does a measured change agree with a published band?

    Parameters
    ----------
    change, scatter : float or None
        The measured change and its scatter (same unit as ``band``).
    band : (lo, hi)
        The published range (``inf`` allowed: a direction only).

    Returns
    -------
    (verdict, reason) : str, str
        ``inconclusive`` when there is no measurement or ``scatter >= |change|`` (the SPH
        scatter is larger than the difference from the smooth bed); otherwise ``agrees`` when
        ``[change - scatter, change + scatter]`` overlaps ``band``, ``does not agree`` when not.
    """
    lo, hi = float(band[0]), float(band[1])
    if not finite(change):
        return "inconclusive", "no measurement"
    s = scatter if finite(scatter) else 0.0
    if s >= abs(change):  # type: ignore[arg-type]
        return "inconclusive", f"scatter {s:.3g} >= |change| {abs(change):.3g}"  # type: ignore[arg-type]
    if change + s >= lo and change - s <= hi:  # type: ignore[operator]
        return "agrees", f"{change:+.3g} +- {s:.3g} overlaps [{lo:g}, {hi:g}]"
    return "does not agree", f"{change:+.3g} +- {s:.3g} outside [{lo:g}, {hi:g}]"


def extreme_verdict(values: Mapping[str, tuple[float | None, float | None]], bed: str,
                    highest: bool) -> tuple[str, str]:
    """Is ``bed``'s value the highest (or lowest) of all beds, beyond the scatter?

    Parameters
    ----------
    values : mapping bed -> (mean, std)
        One entry per bed (std None: no scatter known, counted as 0).
    bed : str
        The bed the claim is about.
    highest : bool
        True: the claim is "highest"; False: "lowest".

    Returns
    -------
    (verdict, reason)
        ``does not agree`` if another bed beats ``bed`` by more than the combined scatter
        (hypot of the stds), ``agrees`` if ``bed`` beats every other by more than it,
        ``inconclusive`` otherwise (or when ``bed`` has no value).
    """
    m0, s0 = values.get(bed, (None, None))
    if not finite(m0):
        return "inconclusive", f"no value for the {bed} bed"
    sign = 1.0 if highest else -1.0
    beaten, unclear = [], []
    for other, (m, s) in values.items():
        if other == bed or not finite(m):
            continue
        d = sign * (m0 - m)  # type: ignore[operator]
        sc = math.hypot(s0 if finite(s0) else 0.0, s if finite(s) else 0.0)
        if d < -sc:
            beaten.append(f"{other} {m:.4g} vs {m0:.4g} (scatter {sc:.2g})")
        elif d <= sc:
            unclear.append(f"{other} {m:.4g} vs {m0:.4g} (scatter {sc:.2g})")
    word = "higher" if highest else "lower"
    if beaten:
        return "does not agree", f"{word} on: " + "; ".join(beaten)
    if unclear:
        return "inconclusive", "within the scatter: " + "; ".join(unclear)
    return "agrees", f"{bed} {m0:.4g} {word} than every other bed beyond the scatter"


# --- running the beds ------------------------------------------------------------------------

def specific_energy_series(series: Mapping[str, Any], q: float,
                           g: float = 9.81) -> tuple[np.ndarray, np.ndarray]:
    """E1(t), E2(t) = y + q^2/(2 g y^2) [m] at the y1 and y2 sections from the depth series.

    The flume's probe measures E1 and E2 this way, from the clear-water depths above the crest
    level and the prescribed q (docs/flume.md, "Measuring"); recomputing them from ``y1`` and
    ``y2`` lets a result without E1/E2 series (the report's ``sph_default``) draw the same
    history. Missing depths (None, NaN, <= 0) give NaN. Shapes (k,) each.
    """
    out = []
    for key in ("y1", "y2"):
        y = np.array([math.nan if v is None else float(v) for v in series[key]], dtype=float)
        with np.errstate(invalid="ignore", divide="ignore"):
            e = np.where(y > 0, y + q * q / (2.0 * g * y * y), np.nan)
        out.append(e)
    return out[0], out[1]


def high_vorticity_threshold(y1: float, v1: float, g: float = 9.81) -> float:
    """The vorticity [1/s] above which a node counts as 'high vorticity': the jump's mean
    shear (V1 - V2) / y2 with Belanger's y2 of the nominal inflow (6.2 1/s at y1 = 0.1 m,
    F1 = 4), the same for every bed at the same inflow."""
    f1 = v1 / math.sqrt(g * y1)
    y2 = 0.5 * y1 * (math.sqrt(1.0 + 8.0 * f1 * f1) - 1.0)
    return (v1 - v1 * y1 / y2) / y2


class VorticityProbe:
    """Callback fn(sim) for :func:`sph.scenarios.flume.run_flume`'s ``snapshots``: the area of
    |omega| > ``threshold`` [m^2 per m width] at each call from ``t_from`` [s] on, on the grid of
    :func:`sph.scenarios.flume.final_fields` (spacing dx, from the lowest bed point to 1.5 y_t)."""

    def __init__(self, flume: Any, t_from: float, threshold: float) -> None:
        self.flume, self.t_from, self.threshold = flume, float(t_from), float(threshold)
        fl = flume
        xs = np.arange(0.0, fl.x_end, 0.5 * fl.dx)
        zmin = min(0.0, float(np.min(fl.bed_z(xs))))
        self.xg = np.arange(0.5 * fl.dx, fl.x_out, fl.dx)
        self.yg = np.arange(zmin + 0.5 * fl.dx, 1.5 * fl.tailwater_depth, fl.dx)
        self.t: list[float] = []
        self.area: list[float] = []

    def __call__(self, sim: Any) -> None:
        if sim.t < self.t_from:
            return
        from sph.measurement.jump_diagnostics import vorticity_grid

        p = sim.p
        om = vorticity_grid(p.x, p.y, p.u, p.v, p.rho, p.kind, sim.s.mass, sim.s.h, self.xg,
                            self.yg)
        with np.errstate(invalid="ignore"):
            n = int(np.count_nonzero(np.abs(om) > self.threshold))
        self.t.append(float(sim.t))
        self.area.append(n * self.flume.dx ** 2)

    def result(self, fields: Mapping[str, np.ndarray] | None) -> dict[str, Any]:
        """JSON-ready: the sampled areas, their mean and std, and the final field (rounded to
        1e-3 1/s, NaN where dry) with its grid ``x``, ``y`` [m], shape (ny, nx)."""
        a = np.asarray(self.area, dtype=float)
        out: dict[str, Any] = {
            "threshold": self.threshold, "area_t": self.t, "area": a.tolist(),
            "area_mean": float(a.mean()) if a.size else None,
            "area_std": float(a.std()) if a.size > 1 else None}
        if fields:
            om = np.asarray(fields["vorticity"], dtype=float)
            out |= {"x": np.asarray(fields["x"]).tolist(), "y": np.asarray(fields["y"]).tolist(),
                    "vorticity": np.round(om, 3).tolist()}
        return out


def vorticity_probe(flume: Any, t_end: float, average: float
                    ) -> tuple[VorticityProbe, dict[str, Any]]:
    """A :class:`VorticityProbe` over the averaging window of a run to ``t_end`` [s] and the
    keywords that make :func:`sph.scenarios.flume.run_flume` call it and keep the final field."""
    probe = VorticityProbe(flume, t_end - average,
                           high_vorticity_threshold(flume.y1_eff, flume.v1, flume.g))
    return probe, {"snapshots": probe, "fields": True,
                   "snapshot_every": VORTICITY_EVERY_Y1 * math.sqrt(flume.y1 / flume.g)}


def _record(bed: str, scene: str, f1: float, flume: Any, params: Mapping[str, Any],
            summary: Mapping[str, Any], series: Mapping[str, Any],
            vorticity: dict[str, Any] | None, source: str) -> dict[str, Any]:
    s = {k: summary.get(k) for k in summary if any(
        k == b or k == f"{b}_std" for b in SUMMARY_KEYS)}
    for k in ("y2_belanger", "EL_over_E1_belanger", "steady", "mass_balance_error",
              "inflow_error", "wall_time_s", "n_particles", "n_fluid", "n_steps",
              "toe_missing_fraction", "q", "v1", "threads"):
        s[k] = summary.get(k)
    e1, e2 = specific_energy_series(series, float(summary["q"]), flume.g)
    ser = {k: list(series[k]) for k in SERIES_KEYS} | {"E1": e1.tolist(), "E2": e2.tolist()}
    return {"bed": bed, "scene": scene, "F1_nominal": f1, "source": source,
            "target_toe": flume.toe, "y1_injected": flume.y1_eff,
            "y2_belanger_nominal": flume.y2_belanger, **dict(params), "dx": flume.dx,
            "summary": s, "series": ser, "vorticity": vorticity}


def _flume(bed: str, particles_per_y1: float, viscosity: str, f1: float | None = None,
           start_tailwater: float = 1.0, boundary: str = "dynamic",
           mls_every: int = 0) -> tuple[Any, Any]:
    """The case of a bed's scene with the suite's numerics (fixed runs) and its flume: the
    inflow speed of ``f1`` and the controller's first tailwater are the flume's, not the
    scene's."""
    from reference.scene import load_case
    from sph.scenarios.flume import flume_from_case
    from validation.run_scene import with_sph_numerics

    path = SCENES_DIR / f"{bed}_f4.toml"
    if bed not in BEDS:
        from reference.errors import InputError

        raise InputError(f"bed {bed!r} must be one of {', '.join(BEDS)}")
    case = with_sph_numerics(load_case(path), particles_per_y1=particles_per_y1,
                             viscosity=viscosity, boundary=boundary, mls_every=mls_every,
                             stop="fixed")
    sc = case.scene
    kw: dict[str, Any] = {}
    if f1 is not None:
        kw["v1"] = f1 * math.sqrt(sc.fluid.g * sc.y1)
    flume = flume_from_case(case, **kw)
    if start_tailwater != 1.0:  # the controller's first tailwater, a fraction of Belanger's
        from dataclasses import replace

        flume = replace(flume, tailwater=start_tailwater * flume.y2_belanger)
    return case, flume


def run_bed(bed: str, particles_per_y1: float = 5.0, t_end: float = 3.0, average: float = 1.0,
            viscosity: str = CORRUGATED_VISCOSITY, f1: float | None = None, fields: bool = True,
            threads: int | None = None, progress: Callable[..., None] | None = None,
            start_tailwater: float = CORRUGATED_START_TAILWATER, boundary: str = "dynamic",
            mls_every: int = 0) -> dict[str, Any]:
    """Run one bed's scene (``data/scenes/<bed>_f4.toml``) in the SPH flume.

    Parameters
    ----------
    bed : str
        One of :data:`BEDS`.
    particles_per_y1 : float
        Resolution, dx = y1 / particles_per_y1 [m].
    t_end, average : float
        Simulated time and the averaging window at its end [s].
    viscosity : str
        A closure name of :mod:`sph.engine.closures`: "mixing_length" (the report's,
        :data:`validation.defaults.CORRUGATED_VISCOSITY`), "artificial", "sps" or "eddy".
    f1 : float, optional
        Inflow Froude number instead of the scene's (V1 = F1 sqrt(g y1), y1 kept).
    fields : bool
        Sample the high-vorticity area over the window (:class:`VorticityProbe`) and keep the
        final vorticity field.
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(t, t_end, n_steps, wall_s) of the simulation.
    start_tailwater : float
        The tailgate controller's first tailwater over Belanger's y2 of the injected stream
        (:data:`validation.defaults.CORRUGATED_START_TAILWATER`).
    boundary, mls_every
        The bed's and gate's walls ("dynamic" or "repulsive") and the MLS filter's interval
        (0: off) of :class:`sph.scenarios.flume.Flume`; the source paper's configuration is
        :data:`validation.defaults.PAPER_CONFIGURATION`.

    Returns
    -------
    dict
        ``bed, scene, F1_nominal, source ("ran"), target_toe, y1_injected,
        y2_belanger_nominal`` [m], the parameters, ``summary`` (each measure with its
        ``_std``), ``series`` (``t, y1, y2, x_toe, tailwater, EL_over_E1, E1, E2``, shape (k,)
        each), ``vorticity`` (:meth:`VorticityProbe.result`, or None) and
        ``total_wall_time_s``; a run the health check stopped (or one the flume refused
        during the run): ``{"bed", ..., "error": message}``.
    """
    from reference.errors import InputError, SolverError
    from validation.run_scene import run_sph_flume, with_sph_numerics

    if not (finite(t_end, average) and 0 < average < t_end):
        raise InputError(f"corrugated bed run: need 0 < average ({average!r} s) < "
                         f"t_end ({t_end!r} s)")
    case, flume = _flume(bed, particles_per_y1, viscosity, f1, start_tailwater, boundary,
                         mls_every)
    case = with_sph_numerics(case, t_end=t_end, average=average, threads=threads)
    sc = case.scene
    f1_nom = float(f1) if f1 is not None else float(sc.froude)
    params = {"particles_per_y1": particles_per_y1, "t_end": t_end, "average": average,
              "viscosity": viscosity, "start_tailwater": start_tailwater,
              "boundary": boundary, "mls_every": mls_every}
    t0 = time.perf_counter()
    probe = None
    kw: dict[str, Any] = {}
    if fields:
        probe, kw = vorticity_probe(flume, t_end, average)
    try:
        res = run_sph_flume(case, flume, progress=progress, **kw).result
    except (SolverError, InputError) as exc:  # one failed run, not the suite
        return {"bed": bed, "scene": sc.name, "F1_nominal": f1_nom, **params,
                "error": str(exc), "total_wall_time_s": time.perf_counter() - t0}
    vort = probe.result(res.fields) if probe is not None else None
    rec = _record(bed, sc.name, f1_nom, flume, params, res.summary,
                  {k: res.series[k].tolist() for k in SERIES_KEYS}, vort, "ran")
    rec["total_wall_time_s"] = time.perf_counter() - t0
    return rec


def sph_default_params(sd: Mapping[str, Any]) -> dict[str, Any]:
    """The settings of a report ``sph_default`` result, in :data:`SETTINGS`' keys."""
    return {k: sd.get(k) for k in ("particles_per_y1", "t_end", "average", "viscosity")}


def params_match(sd: Mapping[str, Any] | None, params: Mapping[str, Any]) -> bool:
    """Whether an ``sph_default`` result ran the smooth bed at these settings (numbers
    compared as floats) and succeeded: then it is the smooth bed of this suite."""
    if not sd or "error" in sd or sd.get("scene") != "smooth_f4" or "summary" not in sd:
        return False
    mine = sph_default_params(sd)
    if not math.isclose(float(params.get("start_tailwater", 1.0)), 1.0):
        return False  # sph_default's controller starts at Belanger's tailwater
    for k in ("particles_per_y1", "t_end", "average"):
        if not finite(mine[k]) or not math.isclose(float(mine[k]), float(params[k])):
            return False
    return mine["viscosity"] == params["viscosity"]


def from_sph_default(sd: Mapping[str, Any]) -> dict[str, Any]:
    """The smooth bed's record (:func:`run_bed`'s shape) from a report ``sph_default`` result;
    its ``fields`` (when the report ran it with ``fields=True``) become ``vorticity``."""
    _, flume = _flume("smooth", float(sd["particles_per_y1"]), str(sd["viscosity"]))
    s = sd["summary"]
    rec = _record("smooth", str(sd["scene"]), float(s.get("F1_nominal") or 4.0), flume,
                  sph_default_params(sd), s, sd["series"], sd.get("fields"), "sph_default")
    rec["total_wall_time_s"] = s.get("total_wall_time_s")
    return rec


def _values(beds: Mapping[str, Any], key: str) -> dict[str, tuple[Any, Any]]:
    return {b: (r["summary"].get(key), r["summary"].get(f"{key}_std"))
            for b, r in beds.items() if "error" not in r}


def claim_rows(beds: Mapping[str, Mapping[str, Any]],
               ranges: Mapping[str, Any]) -> list[dict[str, Any]]:
    """Each corrugated bed against the smooth one, beside the published range.

    Parameters
    ----------
    beds : mapping bed -> record
        :func:`run_bed` records; ``smooth`` must be among them (else no rows).
    ranges : mapping
        :func:`published_ranges`.

    Returns
    -------
    list of dict
        Per corrugated bed and claim (tailwater, jump length: relative change in %; E_L/E1:
        absolute change and relative change in %): ``bed, claim, smooth, smooth_std, value,
        value_std, change, change_std, unit, band_lo, band_hi, published, verdict, reason``.
    """
    sm = beds.get("smooth")
    if sm is None or "error" in sm:
        return []
    rows = []
    for bed in CORRUGATED_BEDS:
        rec = beds.get(bed)
        if rec is None:
            continue
        # the jump length as the end of the mean surface's rise: on a corrugated bed the
        # surface falls on past the jump under the bed's drag and never levels out
        # (sph.scenarios.flume.summarise), so the levelling point is not found there. The tailwater
        # claim is read as the conjugate depth y2 just past the jump (the studies' "tailwater
        # or conjugate depth"): the outlet's tailwater adds the friction loss of the reach
        # between the jump and the outlet, which depends on the flume's length
        for claim, key in (("tailwater", "y2"), ("jump_length", "rise_length"),
                           ("EL_over_E1", "EL_over_E1")):
            r0, s0 = sm["summary"].get(key), sm["summary"].get(f"{key}_std")
            ok = "error" not in rec
            v, sv = (rec["summary"].get(key), rec["summary"].get(f"{key}_std")) if ok else (
                None, None)
            ch, sc = relative_change(v, sv, r0, s0)
            rng = ranges["energy"] if claim == "EL_over_E1" else ranges[claim]
            vd, why = verdict(ch, sc, rng["band"]) if ok else ("inconclusive", rec["error"])
            published = "; ".join(f"{e['study']}: {e['text']}" + (
                " (secondary)" if e["status"] == "secondary" else "") for e in rng["values"])
            row = {"bed": bed, "claim": claim, "smooth": r0, "smooth_std": s0, "value": v,
                   "value_std": sv, "change": ch, "change_std": sc, "unit": "%",
                   "band_lo": rng["band"][0], "band_hi": rng["band"][1],
                   "published": published, "basis": rng["basis"], "verdict": vd,
                   "reason": why}
            if claim == "EL_over_E1":
                row["change_abs"], row["change_abs_std"] = absolute_change(v, sv, r0, s0)
            rows.append(row)
    return rows


def paper_claims(beds: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The source paper's claims about the sinusoidal bed, each with a verdict.

    Returns
    -------
    list of dict
        ``claim, source, quantity, values ({bed: [mean, std]}), verdict, reason`` for: E_L/E1
        highest on the sinusoidal bed (Fig. 6, Summary); the specific energy downstream of
        the jump, E2, lowest on it (Fig. 7); its high-vorticity area the largest (Fig. 8).
    """
    ok = {b: r for b, r in beds.items() if "error" not in r}
    vort = {b: ((r.get("vorticity") or {}).get("area_mean"),
                (r.get("vorticity") or {}).get("area_std")) for b, r in ok.items()}
    items = [
        ("the sinusoidal bed dissipates most: E_L/E1 highest", "Fig. 6 and Summary",
         "EL_over_E1", _values(ok, "EL_over_E1"), True),
        ("specific energy downstream of the jump lowest on the sinusoidal bed", "Fig. 7",
         "E2 [m]", _values(ok, "E2"), False),
        ("high-vorticity area largest on the sinusoidal bed", "Fig. 8",
         "area of |omega| > (V1 - V2)/y2 [m^2/m]", vort, True),
    ]
    rows = []
    for claim, src, qty, vals, highest in items:
        vd, why = extreme_verdict(vals, "sinusoidal", highest)
        rows.append({"claim": claim, "source": src, "quantity": qty,
                     "values": {b: list(v) for b, v in vals.items()}, "verdict": vd,
                     "reason": why})
    return rows


def corrugated_suite(particles_per_y1: float = 5.0, t_end: float = 3.0, average: float = 1.0,
                     viscosity: str = CORRUGATED_VISCOSITY, ladder: Mapping[str, Any] | None = None,
                     smooth: Mapping[str, Any] | None = None, threads: int | None = None,
                     progress: Callable[[str], Callable[..., None] | None] | None = None,
                     log: Callable[[str], None] | None = None,
                     start_tailwater: float = CORRUGATED_START_TAILWATER) -> dict[str, Any]:
    """Run the four beds at the same inflow and controller target; compare with the smooth bed
    and the published findings.

    Parameters
    ----------
    particles_per_y1, t_end, average, viscosity, start_tailwater
        As :func:`run_bed`, for the four beds at the scenes' F1 = 4.
    ladder : mapping, optional
        ``{"F1": [...], "particles_per_y1", "t_end", "average"}``: every bed at each F1 too
        (the E_L/E1-F1 chart, the paper's Fig. 6); None: no ladder.
    smooth : mapping, optional
        A report ``sph_default`` result: used as the smooth bed when it ran these settings
        (:func:`params_match`), otherwise the smooth bed is run.
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(label) -> a progress callback for the run of that label.
    log : callable, optional
        log(message) for one line per run.

    Returns
    -------
    dict
        ``params``, ``beds`` ({bed: :func:`run_bed` record}), ``claims``
        (:func:`claim_rows`), ``paper_claims`` (:func:`paper_claims`), ``findings``
        (:func:`published_ranges`), ``ladder`` (list of per-run rows, empty without one),
        ``total_wall_time_s``.
    """
    t0 = time.perf_counter()
    params = {"particles_per_y1": particles_per_y1, "t_end": t_end, "average": average,
              "viscosity": viscosity, "start_tailwater": start_tailwater}
    say = log or (lambda m: None)
    ranges = published_ranges()
    beds: dict[str, Any] = {}
    for bed in BEDS:
        bed_params = params | {"start_tailwater": start_tailwater_for(bed,
                                                                      start_tailwater)}
        if bed == "smooth" and params_match(smooth, bed_params):
            beds[bed] = from_sph_default(smooth)  # type: ignore[arg-type]
            say("corrugated: smooth bed = the sph_default result (not run again)")
            continue
        say(f"corrugated: {bed} ...")
        beds[bed] = run_bed(bed, threads=threads, fields=True,
                            progress=progress(bed) if progress else None, **bed_params)
        say(f"corrugated: {bed} done in {beds[bed]['total_wall_time_s']:.0f} s")
    rows: list[dict[str, Any]] = []
    if ladder:
        lp = {k: ladder[k] for k in ("particles_per_y1", "t_end", "average")}
        for f1 in ladder["F1"]:
            for bed in BEDS:
                say(f"corrugated ladder: {bed}, F1 = {f1:g} ...")
                rec = run_bed(bed, f1=float(f1), fields=False, threads=threads,
                              viscosity=viscosity,
                              start_tailwater=start_tailwater_for(bed, start_tailwater),
                              progress=progress(f"{bed} F1 {f1:g}") if progress else None,
                              **lp)
                rows.append(ladder_row(rec))
    return {"params": params | {"ladder": dict(ladder) if ladder else None},
            "beds": beds, "claims": claim_rows(beds, ranges), "paper_claims": paper_claims(beds),
            "findings": ranges, "ladder": rows, "total_wall_time_s": time.perf_counter() - t0}


def start_tailwater_for(bed: str, start_tailwater: float) -> float:
    """The controller's first tailwater over Belanger's y2 for `bed`: Belanger's own on the
    smooth bed, whose frictionless jump needs about that (started at 0.8 the smooth jump was
    swept to 2.1 m and the loop overshot to 0.59 m within 6 s, docs/flume.md);
    `start_tailwater` on a corrugated bed, whose drag lowers the tailwater it needs."""
    return 1.0 if bed == "smooth" else float(start_tailwater)


def ladder_row(rec: Mapping[str, Any]) -> dict[str, Any]:
    """One run of the F1 ladder as a flat row (E_L/E1 and its Belanger value at the measured
    F1, steady flag, cost); a failed run keeps its message in ``error``."""
    row = {"bed": rec["bed"], "F1_nominal": rec["F1_nominal"],
           "particles_per_y1": rec.get("particles_per_y1")}
    if "error" in rec:
        return row | {"error": rec["error"]}
    s = rec["summary"]
    return row | {k: s.get(k) for k in ("F1", "F1_std", "EL_over_E1", "EL_over_E1_std",
                                        "EL_over_E1_belanger", "y2", "y2_std", "tailwater",
                                        "tailwater_std", "steady", "wall_time_s",
                                        "n_particles")}


# --- tables ----------------------------------------------------------------------------------

BED_KEYS = ["bed", "source", "tailwater", "tailwater_std", "y2", "y2_std", "y2_belanger",
            "EL_over_E1", "EL_over_E1_std", "EL_over_E1_belanger", "jump_length",
            "jump_length_std", "rise_length", "rise_length_std", "roller_length", "eps",
            "eps_momentum", "x_toe", "x_toe_std", "y1", "y1_std", "F1", "F1_std", "E1",
            "E2", "E2_std", "vorticity_area", "vorticity_area_std", "steady",
            "mass_balance_error", "wall_time_s", "n_particles"]
CLAIM_KEYS = ["bed", "claim", "smooth", "smooth_std", "value", "value_std", "change",
              "change_std", "change_abs", "change_abs_std", "band_lo", "band_hi", "verdict",
              "reason", "published"]


def bed_rows(result: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One flat row per bed (:data:`BED_KEYS`; a failed run: ``bed`` and ``error``)."""
    out = []
    for bed, r in result["beds"].items():
        if "error" in r:
            out.append({"bed": bed, "error": r["error"]})
            continue
        v = r.get("vorticity") or {}
        out.append({"bed": bed, "source": r["source"], **{
            k: r["summary"].get(k) for k in BED_KEYS if k in r["summary"]},
            "vorticity_area": v.get("area_mean"), "vorticity_area_std": v.get("area_std")})
    return out


# --- charts ----------------------------------------------------------------------------------

def _arr(values: Sequence[Any]) -> np.ndarray:
    return np.array([math.nan if v is None else float(v) for v in values], dtype=float)


def plot_ratios(result: Mapping[str, Any], path: str | Path) -> Path:
    """Conjugate depth y2 and jump length of each corrugated bed relative to the smooth bed
    [%], with the propagated scatter as error bars and the published ranges shaded."""
    path = Path(path)
    rows = result["claims"]
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.8), constrained_layout=True)
    for ax, claim, label in zip(axes, ("tailwater", "jump_length", "EL_over_E1"),
                                ("tailwater (conjugate depth y2)", "jump length", "E_L/E1"),
                                strict=True):
        sel = [r for r in rows if r["claim"] == claim]
        lo, hi = (sel[0]["band_lo"], sel[0]["band_hi"]) if sel else (None, None)
        x = np.arange(len(sel))
        ch = _arr([r["change"] for r in sel])
        er = _arr([r["change_std"] for r in sel])
        colours = {"agrees": "tab:green", "does not agree": "tab:red",
                   "inconclusive": "tab:gray"}
        for i, r in enumerate(sel):
            ax.errorbar(x[i], ch[i], yerr=None if math.isnan(er[i]) else er[i], fmt="o",
                        color=colours[r["verdict"]], capsize=4)
            ax.annotate(r["verdict"], (x[i], ch[i]), textcoords="offset points",
                        xytext=(6, 4), fontsize=7)
        ax.axhline(0.0, color="k", lw=0.8)
        if finite(lo):  # shaded after the points: an open band ends at the axis' top
            y0, y1 = ax.get_ylim()
            top = hi if finite(hi) else max(y1, lo + 10.0)
            ax.axhspan(lo, top, color="tab:green", alpha=0.18,
                       label="published" if finite(hi) else "published: higher")
            ax.set_ylim(min(y0, lo - 2.0), max(y1, top + 2.0) if finite(hi) else y1)
        ax.set_xticks(x, [r["bed"] for r in sel])
        ax.set_xlim(-0.5, max(len(sel), 1) - 0.5)
        ax.set_ylabel(f"{label}: change from smooth [%]")
        ax.set_title(label, fontsize=10)
        ax.legend(fontsize=7, loc="best")
    fig.suptitle("Corrugated beds vs the smooth bed (SPH mean, bars: scatter over the window); "
                 "shaded: published range", fontsize=10)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_energy(result: Mapping[str, Any], path: str | Path) -> Path:
    """E_L/E1 by bed (mean +- std, Belanger's of each measured inflow beside it); with an F1
    ladder, also E_L/E1 against the measured F1 per bed with Belanger's curve (Fig. 6
    analogue)."""
    path = Path(path)
    ladder = [r for r in result.get("ladder") or [] if "error" not in r]
    ncol = 2 if ladder else 1
    fig, axes = plt.subplots(1, ncol, figsize=(5.5 * ncol, 3.8), constrained_layout=True,
                             squeeze=False)
    ax = axes[0][0]
    beds = [(b, r) for b, r in result["beds"].items() if "error" not in r]
    x = np.arange(len(beds))
    el = _arr([r["summary"].get("EL_over_E1") for _, r in beds])
    es = _arr([r["summary"].get("EL_over_E1_std") for _, r in beds])
    eb = _arr([r["summary"].get("EL_over_E1_belanger") for _, r in beds])
    ax.errorbar(x, el, yerr=np.nan_to_num(es), fmt="o", capsize=4, label="SPH")
    ax.plot(x, eb, "k_", ms=18, mew=2, label="Belanger, measured inflow")
    ax.set_xticks(x, [b for b, _ in beds])
    ax.set_ylabel("E_L/E1")
    ax.set_title("E_L/E1 by bed, F1 = 4 (nominal)", fontsize=10)
    ax.legend(fontsize=7)
    if ladder:
        bx = axes[0][1]
        for bed in BEDS:
            sel = [r for r in ladder if r["bed"] == bed]
            if sel:
                bx.errorbar(_arr([r["F1"] for r in sel]), _arr([r["EL_over_E1"] for r in sel]),
                            xerr=np.nan_to_num(_arr([r["F1_std"] for r in sel])),
                            yerr=np.nan_to_num(_arr([r["EL_over_E1_std"] for r in sel])),
                            fmt="o", capsize=3, label=bed)
        f = np.linspace(1.5, 7.0, 100)
        y2 = 0.5 * (np.sqrt(1 + 8 * f * f) - 1)  # over y1
        e1 = 1 + 0.5 * f * f
        e2 = y2 + 0.5 * f * f / (y2 * y2)
        bx.plot(f, (e1 - e2) / e1, "k--", lw=1, label="Belanger (smooth, frictionless)")
        bx.set_xlabel("measured F1")
        bx.set_ylabel("E_L/E1")
        bx.set_title("E_L/E1 against F1 by bed (paper's Fig. 6 analogue)", fontsize=10)
        bx.legend(fontsize=7)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_energy_history(result: Mapping[str, Any], path: str | Path) -> Path:
    """Specific energy E1(t) upstream (midway between the gate and the toe) and E2(t)
    downstream (one y2 before the outlet) of the jump, one line per bed (Fig. 7 analogue)."""
    path = Path(path)
    fig, axes = plt.subplots(2, 1, figsize=(9, 6), constrained_layout=True, sharex=True)
    window = result["params"]["average"]
    for bed, r in result["beds"].items():
        if "error" in r:
            continue
        t = _arr(r["series"]["t"])
        axes[0].plot(t, _arr(r["series"]["E1"]), lw=0.9, label=bed)
        axes[1].plot(t, _arr(r["series"]["E2"]), lw=0.9, label=bed)
        tend = t[-1] if t.size else None
    for ax, lab in zip(axes, ("E1 upstream of the jump [m]", "E2 downstream of the jump [m]"),
                       strict=True):
        if tend is not None:
            ax.axvspan(tend - window, tend, color="0.9", label="averaged")
        ax.set_ylabel(lab)
        ax.legend(fontsize=7, ncol=5, loc="upper right")
    axes[1].set_xlabel("t [s]")
    axes[0].set_title("Specific energy E = y + q^2/(2 g y^2) from the crest level "
                      "(paper's Fig. 7 analogue)", fontsize=10)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def plot_vorticity(result: Mapping[str, Any], path: str | Path) -> Path:
    """The vorticity field of each bed at the end of the run, with the high-vorticity contour
    |omega| = (V1 - V2)/y2 (Fig. 8 analogue)."""
    path = Path(path)
    beds = [(b, r["vorticity"]) for b, r in result["beds"].items()
            if "error" not in r and r.get("vorticity") and r["vorticity"].get("vorticity")]
    n = max(len(beds), 1)
    fig, axes = plt.subplots(n, 1, figsize=(10, 1.9 * n + 0.8), constrained_layout=True,
                             squeeze=False)
    im = None
    for ax, (bed, v) in zip(axes[:, 0], beds, strict=False):
        om = np.array([[math.nan if c is None else c for c in row] for row in v["vorticity"]],
                      dtype=float)
        thr = float(v["threshold"])
        lim = 4.0 * thr
        im = ax.pcolormesh(v["x"], v["y"], np.clip(om, -lim, lim), cmap="RdBu_r",
                           vmin=-lim, vmax=lim, shading="nearest")
        with np.errstate(invalid="ignore"):
            ax.contour(v["x"], v["y"], np.nan_to_num(np.abs(om)), levels=[thr], colors="k",
                       linewidths=0.5)
        area = v.get("area_mean")
        ax.set_title(f"{bed}: area |omega| > {thr:.1f} 1/s = "
                     + (f"{area:.3f} m^2/m (window mean)" if area is not None else "-"),
                     fontsize=9)
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
    axes[-1, 0].set_xlabel("x [m] (gate at 0)")
    if im is not None:
        fig.colorbar(im, ax=axes[:, 0].tolist(), label="vorticity [1/s] (clipped)", shrink=0.8)
    atomic_savefig(fig, path, dpi=110)
    plt.close(fig)
    return path


def write_outputs(result: Mapping[str, Any], out: str | Path
                  ) -> tuple[list[Path], dict[str, Path]]:
    """The suite's CSV tables and PNG charts in ``out``.

    Returns
    -------
    (csv paths, charts)
        ``corrugated.csv`` (per bed), ``corrugated_claims.csv`` (the findings and the paper's
        claims), ``corrugated_ladder.csv`` (full suite); charts ``corrugated_ratios``,
        ``corrugated_energy``, ``corrugated_energy_history``, ``corrugated_vorticity``.
    """
    out = Path(out)
    claims = [{k: r.get(k) for k in CLAIM_KEYS} for r in result["claims"]]
    claims += [{"bed": "sinusoidal", "claim": f"{r['claim']} (paper {r['source']})",
                "verdict": r["verdict"], "reason": r["reason"]} for r in result["paper_claims"]]
    paths = [write_csv(out / "corrugated.csv", bed_rows(result)),
             write_csv(out / "corrugated_claims.csv", claims)]
    if result.get("ladder"):
        paths.append(write_csv(out / "corrugated_ladder.csv", result["ladder"]))
    charts = {"corrugated_ratios": plot_ratios(result, out / "corrugated_ratios.png"),
              "corrugated_energy": plot_energy(result, out / "corrugated_energy.png"),
              "corrugated_energy_history": plot_energy_history(
                  result, out / "corrugated_energy_history.png"),
              "corrugated_vorticity": plot_vorticity(result, out / "corrugated_vorticity.png")}
    return paths, charts


# --- report text -----------------------------------------------------------------------------

def change_text(change: float | None, scatter: float | None) -> str:
    """A change in % with its scatter, e.g. "-2.0 ± 5.2 %"; "-" without a measurement."""
    if not finite(change):
        return "-"
    return f"{change:+.1f}" + (f" ± {scatter:.1f}" if finite(scatter) else "") + " %"


def band_text(lo: float | None, hi: float | None) -> str:
    """A published band as text; an open end (inf, None after JSON) as "higher"/"lower"."""
    if finite(lo) and finite(hi):
        return f"{lo:+g} to {hi:+g} %"
    if finite(lo):
        return f"above {lo:+g} % (higher)"
    return "-" if not finite(hi) else f"below {hi:+g} % (lower)"


def _resolution_warning(particles_per_y1: float) -> list[str]:
    """A paragraph for runs that resolve the corrugation depth t_c with fewer than
    ``RESOLVED_PER_TC`` particles: the effect they show shrinks with resolution."""
    from reference.scene import load_case

    sc = load_case(SCENES_DIR / "triangular_f4.toml").scene
    per_tc = particles_per_y1 * sc.bed.amplitude / sc.y1
    if per_tc >= RESOLVED_PER_TC:
        return []
    return [f"<p><b>Coarse resolution: {per_tc:.1f} particles across the corrugation depth "
            "t_c.</b> The corrugated effect shrinks as t_c is resolved: y2 against the smooth "
            "bed's from -17.5 / -18.7 / -16.6 % (triangular / trapezoidal / sinusoidal) at "
            "1.8 particles across t_c to -12.9 / -10.0 / -13.1 % at 4, and about -6 % on the "
            "triangular bed at 8, where the tailwater that holds the jump is the smooth bed's "
            "(docs/flume.md, \"With resolution the corrugated effect shrinks\"): the changes "
            "and verdicts below are this resolution's and overstate the effect.</p>"]


def html_section(result: Mapping[str, Any], charts: Mapping[str, Path]) -> list[str]:
    """The report's "Corrugated beds" section: per-bed table, the comparison with the smooth
    bed and the findings, the paper's claims, the charts and the citations."""
    p = result["params"]
    e = html.escape
    head = ["<h2>Corrugated beds: smooth, triangular, trapezoidal, sinusoidal (F1 = 4)</h2>",
            f"<p>data/scenes/&lt;bed&gt;_f4.toml at {p['particles_per_y1']:g} particles per y1, "
            f"closure {e(str(p['viscosity']))} on every bed, {p['t_end']:g} s, each figure the "
            f"mean ± std over the last {p['average']:g} s; the same inflow (y1 = 0.1 m, F1 = 4) "
            "and the tailgate holding the toe at 1 m on every bed, its controller starting "
            f"from {p.get('start_tailwater', 1.0):g} of Belanger's y2 on the corrugated beds "
            "and from Belanger's on the smooth bed. Depths from the crest level. The smooth "
            "bed is the SPH default case above where the settings match (column source). The "
            "tailwater is the outlet depth the controller needed to hold the jump, y2 the mean "
            "depth one y2 before the outlet, the conjugate depth the tailwater claim compares "
            "(the outlet's tailwater adds the friction loss of the reach past the jump on a "
            "corrugated bed, whose flume reaches 0.5 L_j + y2 past the toe); the jump length is "
            "the end of the time-averaged surface's rise; eps is the bed's drag over "
            "rho g y1²/2, from the bed force and from the momentum defect M1 - M2.</p>"]
    head += _resolution_warning(float(p["particles_per_y1"]))
    rows = []
    for r in bed_rows(result):
        if "error" in r:
            rows.append(f"<tr><td>{e(r['bed'])}</td><td colspan='13' style='text-align:left'>"
                        f"failed: {e(r['error'])}</td></tr>")
            continue
        rows.append(
            f"<tr><td>{e(r['bed'])}</td><td>{e(str(r['source']))}</td>"
            f"<td>{plus_minus(r['tailwater'], r['tailwater_std'])}</td>"
            f"<td>{plus_minus(r['y2'], r['y2_std'])}</td>"
            f"<td>{plus_minus(r['EL_over_E1'], r['EL_over_E1_std'], '{:.3f}')}</td>"
            f"<td>{plus_minus(r.get('rise_length'), r.get('rise_length_std'), '{:.2f}')}</td>"
            f"<td>{plus_minus(r.get('roller_length'), None, '{:.2f}')}</td>"
            f"<td>{plus_minus(r.get('eps'), None, '{:.2f}')} / "
            f"{plus_minus(r.get('eps_momentum'), None, '{:.2f}')}</td>"
            f"<td>{plus_minus(r['x_toe'], r['x_toe_std'], '{:.2f}')}</td>"
            f"<td>{plus_minus(r['y1'], r['y1_std'])} / "
            f"{plus_minus(r['F1'], r['F1_std'], '{:.2f}')}</td>"
            f"<td>{plus_minus(r.get('vorticity_area'), r.get('vorticity_area_std'), '{:.3f}')}</td>"
            f"<td>{r['steady']}</td><td>{plus_minus(r['mass_balance_error'], None, '{:.1e}')}</td>"
            f"<td>{plus_minus(r['wall_time_s'], None, '{:.0f}')} / {r['n_particles']}</td></tr>")
    table = ("<table><tr><th>bed</th><th>source</th><th>tailwater [m]</th><th>y2 [m]</th>"
             "<th>E_L/E1</th><th>jump length [m]</th><th>roller [m]</th><th>eps (bed force "
             "/ momentum)</th><th>toe [m]</th><th>y1 [m] / F1 "
             "(measured)</th><th>high-vorticity area [m²/m]</th><th>steady</th>"
             "<th>mass balance</th><th>wall [s] / particles</th></tr>" + "".join(rows)
             + "</table>")
    crow = "".join(
        f"<tr><td>{e(r['bed'])}</td><td>{e(r['claim'])}</td>"
        f"<td>{change_text(r['change'], r['change_std'])}</td>"
        f"<td>{band_text(r['band_lo'], r['band_hi'])}</td><td><b>{e(r['verdict'])}</b></td>"
        f"<td style='text-align:left'>{e(r['published'])}</td></tr>" for r in result["claims"])
    ctable = ("<table><tr><th>bed</th><th>quantity</th><th>change from smooth (± scatter)</th>"
              "<th>published range</th><th>verdict</th><th>published (findings table)</th>"
              f"</tr>{crow}</table>")
    prow = "".join(
        f"<tr><td style='text-align:left'>{e(r['claim'])}</td><td>{e(r['source'])}</td>"
        f"<td><b>{e(r['verdict'])}</b></td><td style='text-align:left'>{e(r['reason'])}</td>"
        "</tr>" for r in result["paper_claims"])
    ptable = ("<table><tr><th>the source paper's claim</th><th>where</th><th>verdict</th>"
              f"<th>numbers</th></tr>{prow}</table>")
    f = result["findings"]
    note = (f"<p>Verdict: <i>inconclusive</i> when the SPH scatter (the stds over the window, "
            "propagated to the change) is at least the change; else <i>agrees</i> when change ± "
            "scatter overlaps the published range, <i>does not agree</i> when not. Published "
            f"ranges: tailwater {e(f['tailwater']['basis'])}; jump length "
            f"{e(f['jump_length']['basis'])}; E_L/E1 {e(f['energy']['basis'])}. One run per "
            "bed: the scatter is the fluctuation within the window and leaves out the "
            "run-to-run spread, which for the jump length can be larger (docs/validation.md, "
            "\"Corrugated beds\").</p>")
    imgs = [f"<img src='{charts[n].name}' alt='{n}'>" for n in (
        "corrugated_ratios", "corrugated_energy", "corrugated_energy_history",
        "corrugated_vorticity") if n in charts]
    lad = ""
    if result.get("ladder"):
        keys = ["bed", "F1_nominal", "F1", "EL_over_E1", "EL_over_E1_std",
                "EL_over_E1_belanger", "steady", "wall_time_s", "error"]
        def cell(v: Any) -> str:
            if v is None:
                return "-"
            return f"{v:.4g}" if isinstance(v, float) else e(str(v))

        body = "".join("<tr>" + "".join(f"<td>{cell(r.get(k))}</td>" for k in keys) + "</tr>"
                       for r in result["ladder"])
        lad = ("<p>F1 ladder (E_L/E1 against F1):</p><table><tr>"
               + "".join(f"<th>{k}</th>" for k in keys) + f"</tr>{body}</table>")
    cites = "<p>Data: " + e(" ".join(f["citation"])) + f" Claims: {e(PAPER)}.</p>"
    return head + [table, ctable, note, ptable, lad, *imgs, cites]


def markdown_line(result: Mapping[str, Any]) -> tuple[str, str]:
    """report.md's row: (suite label, headline) with each claim's change and verdict."""
    p = result["params"]
    bits = []
    for r in result["claims"]:
        if r["claim"] == "EL_over_E1":
            continue
        ch = "-" if r["change"] is None else f"{r['change']:+.0f} ± {r['change_std'] or 0:.0f} %"
        bits.append(f"{r['bed']} {r['claim'].replace('_', ' ')} {ch} ({r['verdict']})")
    for r in result["paper_claims"][:1]:
        bits.append(f"sinusoidal dissipates most: {r['verdict']}")
    return (f"corrugated beds ({p['particles_per_y1']:g} particles per y1, {p['t_end']:g} s)",
            "; ".join(bits) + " (published: tailwater about -20 %, jump length -35 to -50 %)")
