"""Tables of the report and its suites: CSV files and HTML tables of rows of results."""

from __future__ import annotations

import csv
import html
import math
from pathlib import Path
from typing import Any

from reference.atomic import atomic_open

__all__ = ["finite", "plus_minus", "table_html", "write_csv"]


def write_csv(path: Path, rows: list[dict[str, Any]]) -> Path:
    """``rows`` as a CSV table at ``path`` (atomically): one column per scalar key, in the order
    the keys first appear; nested values (dicts, lists) left out. Returns ``path``."""
    keys: list[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys and not isinstance(r[k], dict | list)]
    with atomic_open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    return path


def table_html(rows: list[dict[str, Any]], keys: list[str]) -> str:
    """An HTML table of ``rows`` with the columns ``keys``: floats to 4 significant digits, None
    as "-", text escaped."""
    def fmt(v: Any) -> str:
        if v is None:
            return "-"
        if isinstance(v, float):
            return f"{v:.4g}"
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(k)}</th>" for k in keys)
    body = "".join("<tr>" + "".join(f"<td>{fmt(r.get(k, ''))}</td>" for k in keys) + "</tr>"
                   for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>"


def finite(*vals: Any) -> bool:
    """Whether every value is a finite real number (None, a bool, text or NaN is not): the
    test a table cell or a result field passes before it is formatted or compared."""
    return all(isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
               for v in vals)


def plus_minus(value: Any, std: Any, fmt: str = "{:.4f}") -> str:
    """``value ± std`` in `fmt`; "-" for a missing or non-finite value, the value alone for a
    missing or non-finite std."""
    if not finite(value):
        return "-"
    return fmt.format(value) + (f" ± {fmt.format(std)}" if finite(std) else "")
