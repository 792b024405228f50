"""The tables a sweep or a study writes (``sweep.csv``, ``pareto.csv``, …), read back as
DataFrames (or dicts of columns without pandas)."""

from __future__ import annotations

import csv
import pathlib
from typing import Dict, Optional

import numpy as np

try:
    import pandas as _pd
except ImportError:  # pragma: no cover
    _pd = None


def read_table(path: "str | pathlib.Path"):
    """A CSV table: numeric columns as float64 (correctly rounded, so btcs's numbers come back
    bit for bit), the others as strings."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    if not rows:
        return _pd.DataFrame() if _pd is not None else {}
    header, body = rows[0], rows[1:]
    columns: Dict[str, object] = {}
    for k, name in enumerate(header):
        cells = [r[k] if k < len(r) else "" for r in body]
        try:
            columns[name] = np.array([float(c) if c != "" else np.nan for c in cells], dtype=np.float64)
        except ValueError:
            columns[name] = cells
    return _pd.DataFrame(columns) if _pd is not None else columns


class Tables(dict):
    """The CSV tables of a sweep or study directory by name (``"pareto"`` for ``pareto.csv``);
    ``out`` is the directory, or ``None`` when it was a temporary one (already removed)."""

    out: Optional[pathlib.Path]

    def __init__(self, out: pathlib.Path, keep: bool) -> None:
        super().__init__((p.stem, read_table(p)) for p in sorted(out.glob("*.csv")))
        self.out = out if keep else None

    def __repr__(self) -> str:
        return f"<btcs.Tables {sorted(self)} in {self.out or '(temporary directory)'}>"
