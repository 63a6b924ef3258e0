"""The source paper's SPH configuration beside ours on the four beds (the report's section).

The source paper runs its flume with the bed and the gate as lines of repulsive particles (its
eq. 20), the laminar viscosity with the SPS stress and the MLS density filter
(:data:`validation.defaults.PAPER_CONFIGURATION`). This suite runs the four beds in that
configuration at the corrugated suite's settings (resolution, time, window, controller
start) and sets them beside the corrugated suite's own runs (dynamic walls, the mixing-length
closure): per bed and configuration the required tailwater, y2, the rise length, E_L/E1,
eps, the mean toe against its target and the wall time, and each configuration's verdicts
against the laboratory findings (:func:`validation.suites.corrugated.claim_rows`) and the
paper's own claims: the sinusoidal bed dissipates most (:func:`validation.suites.corrugated.
paper_claims`) and by about 22 % more than the smooth bed for F1 < 5 (its Fig. 6 and text;
read with the +-10 points the corrugated suite allows the studies' "about 20 %").
"""

from __future__ import annotations

import html
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from validation.defaults import PAPER_CONFIGURATION
from validation.suites import corrugated as cs
from validation.tables import write_csv

PAPER_EL_GAIN = 22.0  # % more E_L/E1 on the sinusoidal bed than the smooth one, F1 < 5
PAPER_EL_BAND = (PAPER_EL_GAIN - 10.0, PAPER_EL_GAIN + 10.0)  # module docstring
ROW_KEYS = ["configuration", "bed", "tailwater", "y2", "y2_std", "y2_change", "rise_length",
            "rise_change", "EL_over_E1", "EL_over_E1_std", "EL_change", "eps", "eps_std",
            "x_toe", "x_toe_std", "target_toe", "n_particles", "wall_time_s", "error"]


def paper_configuration_suite(corrugated: Mapping[str, Any], threads: int | None = None,
                              progress: Callable[[str], Callable[..., None] | None] | None
                              = None, log: Callable[[str], None] | None = None
                              ) -> dict[str, Any]:
    """Run the four beds in the paper's configuration at the corrugated suite's settings.

    Parameters
    ----------
    corrugated : mapping
        A :func:`validation.suites.corrugated.corrugated_suite` result: its ``params`` set
        the runs, its ``beds`` and ``claims`` are "ours" in the comparison (its JSON form,
        as the report cache keeps it, will do: the bands are read afresh).
    threads : int, optional
        Numba threads.
    progress : callable, optional
        progress(label) -> a progress callback for the run of that label.
    log : callable, optional
        log(message) for one line per run.

    Returns
    -------
    dict
        ``params`` (the settings and the configuration), ``beds`` ({bed: run_bed record}),
        ``claims`` and ``paper_claims`` of the paper's configuration, ``ours_claims`` and
        ``ours_paper_claims`` of the corrugated suite, ``rows`` (:func:`side_by_side`) and
        ``total_wall_time_s``.
    """
    t0 = time.perf_counter()
    p = corrugated["params"]
    say = log or (lambda m: None)
    beds: dict[str, Any] = {}
    for bed in cs.BEDS:
        say(f"paper configuration: {bed} ...")
        beds[bed] = cs.run_bed(
            bed, particles_per_y1=p["particles_per_y1"], t_end=p["t_end"],
            average=p["average"], fields=True, threads=threads,
            progress=progress(f"paper {bed}") if progress else None,
            start_tailwater=cs.start_tailwater_for(bed, p.get("start_tailwater", 1.0)),
            **PAPER_CONFIGURATION)  # type: ignore[arg-type]
        say(f"paper configuration: {bed} done in {beds[bed]['total_wall_time_s']:.0f} s")
    return {"params": {k: p[k] for k in ("particles_per_y1", "t_end", "average")}
            | {"start_tailwater": p.get("start_tailwater", 1.0)} | dict(PAPER_CONFIGURATION),
            "beds": beds, "claims": cs.claim_rows(beds, cs.published_ranges()),
            "paper_claims": paper_verdicts(beds),
            "ours_claims": corrugated["claims"],
            "ours_paper_claims": paper_verdicts(corrugated["beds"]),
            "rows": side_by_side(corrugated["beds"], beds),
            "ours_viscosity": p.get("viscosity"),
            "total_wall_time_s": time.perf_counter() - t0}


def paper_verdicts(beds: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The paper's claims on `beds`: the sinusoidal bed dissipates most
    (:func:`validation.suites.corrugated.paper_claims`' first) and E_L/E1 about 22 % above
    the smooth bed's there (``PAPER_EL_BAND``, :func:`validation.suites.corrugated.verdict`
    with the scatter of the change)."""
    out = cs.paper_claims(beds)[:1]
    sm, sn = beds.get("smooth"), beds.get("sinusoidal")
    ch = sc = None
    if sm and sn and "error" not in sm and "error" not in sn:
        ch, sc = cs.relative_change(sn["summary"].get("EL_over_E1"),
                                    sn["summary"].get("EL_over_E1_std"),
                                    sm["summary"].get("EL_over_E1"),
                                    sm["summary"].get("EL_over_E1_std"))
    vd, why = cs.verdict(ch, sc, PAPER_EL_BAND)
    out.append({"claim": "E_L/E1 about 22 % above the smooth bed's on the sinusoidal bed "
                "(F1 < 5)", "source": "source paper, Fig. 6 and its text",
                "quantity": "EL_over_E1", "change": ch, "change_std": sc, "verdict": vd,
                "reason": why})
    return out


def _row(config: str, bed: str, rec: Mapping[str, Any], smooth: Mapping[str, Any] | None
         ) -> dict[str, Any]:
    row: dict[str, Any] = {"configuration": config, "bed": bed}
    if "error" in rec:
        return row | {"error": rec["error"]}
    s = rec["summary"]
    row |= {k: s.get(k) for k in ("tailwater", "y2", "y2_std", "rise_length", "EL_over_E1",
                                  "EL_over_E1_std", "eps", "eps_std", "x_toe", "x_toe_std",
                                  "n_particles", "wall_time_s")}
    row["target_toe"] = rec.get("target_toe")
    ok = smooth is not None and "error" not in smooth and bed != "smooth"
    for key, name in (("y2", "y2_change"), ("rise_length", "rise_change"),
                      ("EL_over_E1", "EL_change")):
        row[name] = (cs.relative_change(s.get(key), None, smooth["summary"].get(key), None)[0]
                     if ok else None)  # type: ignore[index]
    return row


def side_by_side(ours: Mapping[str, Mapping[str, Any]],
                 paper: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per bed and configuration (:data:`ROW_KEYS`): the figures and the changes
    (%) of y2, the rise length and E_L/E1 from that configuration's own smooth bed."""
    rows = []
    for bed in cs.BEDS:
        for config, beds in (("paper", paper), ("ours", ours)):
            if bed in beds:
                rows.append(_row(config, bed, beds[bed], beds.get("smooth")))
    return rows


def write_outputs(result: Mapping[str, Any], out: str | Path) -> list[Path]:
    """``paper_configuration.csv`` (the side-by-side rows) and
    ``paper_configuration_claims.csv`` (both configurations' verdicts)."""
    out = Path(out)
    claims = [{"configuration": c, **r} for c, key in (("paper", "claims"),
                                                       ("ours", "ours_claims"))
              for r in result[key]]
    claims += [{"configuration": c, "bed": "sinusoidal", **r}
               for c, key in (("paper", "paper_claims"), ("ours", "ours_paper_claims"))
               for r in result[key]]
    return [write_csv(out / "paper_configuration.csv",
                      [{k: r.get(k) for k in ROW_KEYS} for r in result["rows"]]),
            write_csv(out / "paper_configuration_claims.csv", claims)]


def _f(v: Any, fmt: str) -> str:
    return "-" if v is None or (isinstance(v, float) and v != v) else format(v, fmt)


def html_section(result: Mapping[str, Any]) -> list[str]:
    """The report's "The source paper's configuration" section: the side-by-side table and
    the verdicts of both configurations."""
    p, e = result["params"], html.escape
    out = ["<h2>The source paper's configuration beside ours (four beds, F1 = 4)</h2>",
           f"<p>Paper: bed and gate as repulsive lines (its eq. 20), viscosity "
           f"{e(str(p['viscosity']))}, MLS every {p['mls_every']} steps; ours: dynamic "
           f"boundary particles, closure {e(str(result.get('ours_viscosity')))}, no MLS. "
           f"Both at {p['particles_per_y1']:g} particles per y1, {p['t_end']:g} s, the last "
           f"{p['average']:g} s averaged; changes from each configuration's own smooth bed. "
           "docs/flume.md, \"The source paper's configuration\".</p>",
           "<table><tr><th>bed</th><th>config</th><th>tailwater [m]</th><th>y2 [m]</th>"
           "<th>y2 change</th><th>rise length [m]</th><th>rise change</th><th>E_L/E1</th>"
           "<th>E_L/E1 change</th><th>eps</th><th>mean toe [m] (target)</th>"
           "<th>particles</th><th>wall [s]</th></tr>"]
    for r in result["rows"]:
        if r.get("error"):
            out.append(f"<tr><td>{e(r['bed'])}</td><td>{e(r['configuration'])}</td>"
                       f"<td colspan=11>failed: {e(str(r['error']))}</td></tr>")
            continue
        out.append(
            f"<tr><td>{e(r['bed'])}</td><td>{e(r['configuration'])}</td>"
            f"<td>{_f(r['tailwater'], '.3f')}</td>"
            f"<td>{_f(r['y2'], '.3f')} ± {_f(r['y2_std'], '.3f')}</td>"
            f"<td>{_f(r['y2_change'], '+.1f')} %</td><td>{_f(r['rise_length'], '.2f')}</td>"
            f"<td>{_f(r['rise_change'], '+.0f')} %</td>"
            f"<td>{_f(r['EL_over_E1'], '.3f')} ± {_f(r['EL_over_E1_std'], '.3f')}</td>"
            f"<td>{_f(r['EL_change'], '+.1f')} %</td>"
            f"<td>{_f(r['eps'], '.1f')} ± {_f(r['eps_std'], '.1f')}</td>"
            f"<td>{_f(r['x_toe'], '.2f')} ({_f(r['target_toe'], '.2f')})</td>"
            f"<td>{_f(r['n_particles'], 'd')}</td><td>{_f(r['wall_time_s'], '.0f')}</td></tr>")
    out.append("</table>")
    out.append("<table><tr><th>claim</th><th>bed</th><th>paper's configuration</th>"
               "<th>ours</th></tr>")
    ours = {(r["bed"], r["claim"]): r for r in result["ours_claims"]}
    for r in result["claims"]:
        o = ours.get((r["bed"], r["claim"]), {})
        out.append(f"<tr><td>{e(r['claim'])} (laboratory)</td><td>{e(r['bed'])}</td>"
                   f"<td>{_f(r['change'], '+.0f')} %: {e(r['verdict'])}</td>"
                   f"<td>{_f(o.get('change'), '+.0f')} %: {e(str(o.get('verdict', '-')))}</td>"
                   "</tr>")
    for r, o in zip(result["paper_claims"], result["ours_paper_claims"], strict=True):
        out.append(f"<tr><td>{e(r['claim'])} (source paper)</td><td>sinusoidal</td>"
                   f"<td>{e(r['verdict'])}</td><td>{e(o['verdict'])}</td></tr>")
    out.append("</table>")
    return out


def markdown_line(result: Mapping[str, Any]) -> tuple[str, str]:
    """report.md's row: (suite label, headline) with the y2 changes and the paper's claims."""
    bits = []
    for r in result["rows"]:
        if r["bed"] != "smooth" and r.get("y2_change") is not None:
            bits.append(f"{r['bed']} {r['configuration']} y2 {r['y2_change']:+.0f} %")
    for r, o in zip(result["paper_claims"], result["ours_paper_claims"], strict=True):
        bits.append(f"{r['claim']}: paper's configuration {r['verdict']}, ours {o['verdict']}")
    return ("source paper's configuration beside ours", "; ".join(bits))
