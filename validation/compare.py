"""``hjump compare SCENE.toml``: one scene with several methods, side by side.

Each method runs through :func:`validation.run_scene.run_case` (so its answer has the keys of
``hjump run --json``). A method that refuses the scene or fails (a
:class:`~reference.errors.InputError` or :class:`~reference.errors.SolverError`, e.g.
the 1D model on a corrugated bed) is recorded as ``{"error": "<message>"}`` and the others go
on. The differences are taken against one reference per quantity (see :data:`QUANTITIES`):
Belanger's answer for the scene's nominal inflow (``y2``, ``E_L/E1``, the tailwater), the
scene's inflow itself (``y1``, ``F1``), the tailgate's toe target (toe position) and
Silvester's (1964) jump-length correlation (jump length). The Belanger reference is computed
from the scene whether or not ``belanger`` is among the methods.

Documented in ``docs/compare.md``.
"""

from __future__ import annotations

import csv
import json
import math
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from reference.atomic import atomic_open, atomic_write_text
from reference.errors import InputError, SolverError
from reference.hydraulics import belanger, jump_length
from reference.scene import Case
from validation.run_scene import METHODS, run_case

__all__ = ["QUANTITIES", "REFERENCE", "compare_case", "differences", "format_compare",
           "parse_methods", "reference_values", "write_compare"]

REFERENCE = "belanger"

# (key in the run_case answer, label, unit, format): the rows of the table, in order
QUANTITIES: tuple[tuple[str, str, str, str], ...] = (
    ("y1", "inflow depth y1", "m", "{:.4f}"),
    ("F1", "Froude number F1", "-", "{:.3f}"),
    ("y2", "downstream depth y2", "m", "{:.4f}"),
    ("x_toe", "toe position", "m", "{:.3f}"),
    ("jump_length", "jump length", "m", "{:.3f}"),
    ("EL_over_E1", "relative loss E_L/E1", "-", "{:.4f}"),
    ("tailwater", "required tailwater", "m", "{:.4f}"),
    ("wall_time_s", "wall time", "s", "{:.3f}"),
)


def parse_methods(text: str | None) -> list[str]:
    """The ``--methods`` list: comma-separated names from :data:`METHODS`, in the given order.

    Parameters
    ----------
    text : str or None
        e.g. ``"belanger,swe1d"``; None or empty selects all three.

    Returns
    -------
    list of str

    Raises
    ------
    InputError
        For an unknown or repeated name.
    """
    if not text:
        return list(METHODS)
    names = [n.strip() for n in text.split(",") if n.strip()]
    for n in names:
        if n not in METHODS:
            raise InputError(f"--methods: unknown method {n!r}; use a comma-separated "
                             f"list of {', '.join(METHODS)}")
    if len(set(names)) != len(names):
        raise InputError(f"--methods {text!r} names a method twice")
    if not names:
        raise InputError("--methods is empty; give e.g. belanger,swe1d")
    return names


def reference_values(case: Case) -> dict[str, dict[str, Any]]:
    """The reference of each compared quantity, from the scene alone.

    Parameters
    ----------
    case : Case
        The scene (an inflow scene; a reservoir scene has no prescribed inflow and gets none).

    Returns
    -------
    dict
        ``{quantity: {"value": float, "source": str}}`` for ``y1, F1`` (the scene's inflow),
        ``y2, EL_over_E1, tailwater`` (Belanger for the inflow, smooth horizontal bed;
        the tailwater that holds a free jump there is y2), ``x_toe`` (the tailgate's
        ``target_toe``, when the control is a tailgate) and ``jump_length`` (Silvester 1964,
        ``L_j = 9.75 y1 (F1 - 1)^1.01``). Values in SI units [m] or dimensionless.
    """
    sc = case.scene
    if sc.inflow is None:
        return {}
    b = belanger(sc.y1, sc.v1, sc.fluid.g)
    bel = "Belanger (scene inflow, smooth bed)"
    out: dict[str, dict[str, Any]] = {
        "y1": {"value": sc.y1, "source": "scene inflow"},
        "F1": {"value": b.F1, "source": "scene inflow"},
        "y2": {"value": b.y2, "source": bel},
        "EL_over_E1": {"value": b.EL_over_E1, "source": bel},
        "tailwater": {"value": b.y2, "source": bel},
    }
    if sc.control.target_toe is not None:
        out["x_toe"] = {"value": sc.control.target_toe, "source": "tailgate target_toe"}
    with warnings.catch_warnings():  # outside 2 <= F1 <= 19 it extrapolates; the label says so
        warnings.simplefilter("ignore", UserWarning)
        lj = float(jump_length(sc.y1, b.F1, "silvester"))
    out["jump_length"] = {"value": lj, "source": "Silvester (1964) correlation"}
    return out


def relative_error(value: float | None, reference: float | None) -> float | None:
    """``value / reference - 1``, or None where either is missing or not finite or the
    reference is zero: the one relative difference of the comparisons and the suites."""
    ok = (value is not None and reference is not None and math.isfinite(value)
          and math.isfinite(reference) and reference != 0)
    return value / reference - 1.0 if ok else None


def differences(res: dict[str, Any], refs: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """``{quantity: {abs, rel, reference}}`` of one method's answer `res` against `refs`
    (:func:`reference_values`), for every quantity both have (``rel`` None for a zero
    reference)."""
    out: dict[str, Any] = {}
    for key, ref in refs.items():
        val = res.get(key)
        if val is None or ref["value"] is None:
            continue
        d = float(val) - float(ref["value"])
        out[key] = {"abs": d, "rel": d / ref["value"] if ref["value"] != 0 else None,
                    "reference": ref["source"]}
    return out


def compare_case(case: Case, methods: Sequence[str] = METHODS,
                 out_dir: str | Path | None = None,
                 progress: Callable[[str], Any] | None = None) -> dict[str, Any]:
    """Run a case with each method and compare them with the references.

    Parameters
    ----------
    case : Case
        The scene and its numerics.
    methods : sequence of str
        Method names from :data:`validation.run_scene.METHODS`, run in this order.
    out_dir : str or Path, optional
        Each method writes its files under ``out_dir/<method>/`` (:func:`run_case`); this
        function does not write ``compare.json`` (see :func:`write_compare`).
    progress : callable, optional
        ``progress(method) -> callback or None``: the progress callback handed to
        :func:`run_case`; if the callback has a ``close()`` it is called after the run.

    Returns
    -------
    dict
        ``{"scene": name, "methods": {method: run_case answer | {"error": message}},
        "reference": "belanger", "reference_values": {quantity: {"value", "source"}},
        "differences": {method: {quantity: {"abs", "rel", "reference"}}}}``; differences
        (method - reference, ``rel`` = abs / reference) for every method that ran and every
        quantity both sides have (Belanger's own are zero by construction: a check).

    Raises
    ------
    InputError
        For an unknown method name (failures of a method are recorded, not raised).
    """
    for m in methods:
        if m not in METHODS:
            raise InputError(f"method {m!r} must be one of {', '.join(METHODS)}")
    results: dict[str, Any] = {}
    for m in methods:
        cb = progress(m) if progress is not None else None
        sub = Path(out_dir) / m if out_dir is not None else None
        try:
            results[m] = run_case(case, m, out_dir=sub, progress=cb)
        except (InputError, SolverError) as exc:
            results[m] = {"error": str(exc)}
        finally:
            if cb is not None and hasattr(cb, "close"):
                cb.close()
    refs = reference_values(case)
    diffs = {m: differences(r, refs) for m, r in results.items() if "error" not in r}
    return {"scene": case.scene.name, "methods": results, "reference": REFERENCE,
            "reference_values": refs, "differences": diffs}


def all_failed(comparison: dict[str, Any]) -> bool:
    """True when every method of a :func:`compare_case` answer failed."""
    return all("error" in r for r in comparison["methods"].values())


def _fmt(fmt: str, value: Any, std: Any = None) -> str:
    if value is None:
        return "-"
    text = fmt.format(value)
    if std is not None and std != 0.0:
        text += f" +- {fmt.format(std)}"
    return text


def _pct(d: dict[str, Any] | None, key: str) -> str:
    if d is None or key not in d:
        return "-"
    rel = d[key]["rel"]
    return f"{100.0 * rel:+.3g} %" if rel is not None else f"{d[key]['abs']:+.4g}"


def format_compare(comparison: dict[str, Any]) -> str:
    """The side-by-side table of a :func:`compare_case` answer (plain text, one column a method).

    Values of SPH carry ``+- std`` (their fluctuation over the averaging window) from the
    ``_std`` keys; a failed method's column reads ``failed`` and its message follows the table.
    Below the values, the relative difference of each method from the reference, with the
    reference named in the last column; rows no method has are left out.
    """
    methods = list(comparison["methods"])
    res = comparison["methods"]
    refs = comparison["reference_values"]
    cells: list[list[str]] = [["quantity", "unit", *methods, "reference", "source"]]
    for key, label, unit, fmt in QUANTITIES:
        row = [label, unit]
        for m in methods:
            r = res[m]
            row.append("failed" if "error" in r else _fmt(fmt, r.get(key), r.get(f"{key}_std")))
        ref = refs.get(key)
        row += [fmt.format(ref["value"]), ref["source"]] if ref else ["-", ""]
        cells.append(row)
    diff_rows = []
    for key, label, _, _ in QUANTITIES:
        if key not in refs:
            continue
        vals = [_pct(comparison["differences"].get(m), key) for m in methods]
        if any(v != "-" for v in vals):
            diff_rows.append([f"{label} vs ref", "", *vals, "", refs[key]["source"]])
    widths = [max(len(r[i]) for r in cells + diff_rows) for i in range(len(cells[0]))]

    def line(r: list[str]) -> str:
        return "  ".join(c.ljust(w) if i < 2 or i == len(r) - 1 else c.rjust(w)
                         for i, (c, w) in enumerate(zip(r, widths, strict=True))).rstrip()

    out = [f"scene {comparison['scene']}: {', '.join(methods)}", line(cells[0]),
           "  ".join("-" * w for w in widths)]
    out += [line(r) for r in cells[1:]]
    if diff_rows:
        out.append("relative difference (method - reference) / reference:")
        out += [line(r) for r in diff_rows]
    for m in methods:
        if "error" in res[m]:
            out.append(f"{m} failed: {res[m]['error']}")
    return "\n".join(out)


_CSV_KEYS = ("y1", "F1", "y2", "x_toe", "jump_length", "EL_over_E1", "tailwater")


def write_compare(comparison: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Write ``compare.json`` (the :func:`compare_case` answer) and ``compare.csv``.

    ``compare.csv`` has one row per method plus a ``reference`` row: each quantity of
    :data:`QUANTITIES` with its ``_std`` (empty where the method has none), the wall time,
    ``rel_<quantity>`` (relative difference from the reference) and ``error``.

    Returns
    -------
    list of Path
        The two files.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    jpath, cpath = out / "compare.json", out / "compare.csv"
    atomic_write_text(jpath, json.dumps(comparison, indent=1, allow_nan=False))
    cols = ["method"]
    for k in _CSV_KEYS:
        cols += [k, f"{k}_std"]
    cols += ["wall_time_s", *(f"rel_{k}" for k in _CSV_KEYS), "error"]

    def num(v: Any) -> str:
        return "" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.8g}"

    with atomic_open(cpath, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for m, r in comparison["methods"].items():
            d = comparison["differences"].get(m, {})
            row = [m]
            for k in _CSV_KEYS:
                row += [num(r.get(k)), num(r.get(f"{k}_std"))]
            row += [num(r.get("wall_time_s")), *(num(d[k]["rel"]) if k in d else ""
                                                 for k in _CSV_KEYS), r.get("error", "")]
            w.writerow(row)
        refs = comparison["reference_values"]
        row = ["reference"]
        for k in _CSV_KEYS:
            row += [num(refs[k]["value"]) if k in refs else "", ""]
        w.writerow(row + [""] * (1 + len(_CSV_KEYS)) + [""])
    return [jpath, cpath]
