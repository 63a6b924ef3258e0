"""Reading the project's data files (``data/*.csv``), citation lines included."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

DATA_DIR = Path(__file__).resolve().parent.parent / "data"


@dataclass(frozen=True)
class Dataset:
    """A CSV data set: its '#' header lines (citation, provenance) and numeric columns."""

    name: str
    citation: tuple[str, ...]
    columns: dict[str, np.ndarray]

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]


def load(name: str, data_dir: Path = DATA_DIR) -> Dataset:
    """Load ``data_dir/name`` (a CSV with '#' comment lines before the header).

    Numeric columns become float arrays, others stay as arrays of str.
    """
    path = data_dir / name
    lines = path.read_text(encoding="utf-8").splitlines()
    citation = tuple(ln.lstrip("# ").rstrip() for ln in lines if ln.startswith("#"))
    rows = list(csv.reader(ln for ln in lines if ln.strip() and not ln.startswith("#")))
    header, body = rows[0], rows[1:]
    cols: dict[str, np.ndarray] = {}
    for j, key in enumerate(header):
        raw = [r[j] if j < len(r) else "" for r in body]
        try:
            cols[key] = np.array([float(v) if v != "" else np.nan for v in raw])
        except ValueError:
            cols[key] = np.array(raw)
    return Dataset(name, citation, cols)


LOPEZ_TABLE1 = "lopez2010_table1.csv"


def lopez2010_table1(data_dir: Path = DATA_DIR) -> Dataset:
    """The source paper's Table 1 (the Lopez et al. 2010 reservoir case as reproduced there).

    Columns (floats, shape (4,)): ``t_s`` [s], ``y1_m`` [m], ``v1_m_s`` [m/s], ``F1``,
    ``y2_analytic_m`` (Belanger) [m], ``y2_sph1_m`` (artificial viscosity) [m],
    ``y2_sph2_m`` (SPS) [m]; the citation and the notes on the t = 5 s row in ``citation``.
    """
    return load(LOPEZ_TABLE1, data_dir)


CORRUGATED_FINDINGS = "corrugated_bed_findings.csv"


def corrugated_bed_findings(data_dir: Path = DATA_DIR) -> Dataset:
    """Published effects of corrugated and rough beds on the jump, relative to a smooth bed.

    One row per study (``study``: ER02, IZ07, IZsec, TOK, MSH, SIM, SHK; the citations in
    ``citation``). The change columns ``tailwater_or_conjugate_depth_change_pct``,
    ``jump_length_change_pct`` and ``energy_dissipation_change`` are text as the studies
    state them ("-20 (conjugate depth)", "about -35", "'appreciably smaller'");
    ``F1_min``, ``F1_max``, ``n_tests`` are floats (NaN where not given); ``status`` says
    whether a row is from the study's abstract or a later paper's summary ("secondary").
    :func:`validation.suites.corrugated.published_ranges` reads the numbers out of the text.
    """
    path = data_dir / CORRUGATED_FINDINGS
    if not path.is_file():
        from reference.errors import InputError

        raise InputError(f"corrugated-bed findings not found at {path} (a copy of "
                         "../shared/data/corrugated_bed_findings.csv)")
    return load(CORRUGATED_FINDINGS, data_dir)
