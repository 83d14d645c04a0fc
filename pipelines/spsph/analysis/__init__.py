"""Analysis of runs: exact solutions and the metrics each scene is scored by."""

from __future__ import annotations

import csv
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..files import atomic_path


def write_rows_csv(path: str | os.PathLike, rows: list[dict], columns: Sequence[str] | None = None) -> None:
    """Writes rows (dicts with the same keys, in order) as CSV atomically (files.atomic_path); the columns are
    the first row's keys unless given (then the rows may be none)."""
    if not rows and columns is None:
        raise ValueError(f"{path}: no rows to write")
    with atomic_path(path) as temporary, open(temporary, "w", newline="") as out:
        writer = csv.DictWriter(out, fieldnames=list(columns if columns is not None else rows[0]))
        writer.writeheader()
        writer.writerows({key: _format(value) for key, value in row.items()} for row in rows)


def max_pressure_clamps(run_dir: str | os.PathLike) -> int:
    """The most particles whose pressure the solver clamped in one step (diagnostics.csv pressure_clamps), 0
    without a diagnostics file."""
    path = Path(run_dir) / "diagnostics.csv"
    if not path.is_file():
        return 0
    with open(path, newline="") as source:
        values = [float(row.get("pressure_clamps") or 0) for row in csv.DictReader(source)]
    return int(max(values, default=0))


def _format(value: object) -> object:
    """Floats with every digit (repr), the rest as they are."""
    return repr(float(value)) if isinstance(value, (float, np.floating)) else value


def row_at(rows: list[dict], time: float, names: tuple[str, ...]) -> dict:
    """The metrics row of the frame at `time` (within 1e-6 relative), or NaN for each name when the run
    has no frame there (it stopped earlier, or frames fall elsewhere)."""
    for row in rows:
        if abs(row["time"] - time) <= 1e-6 * max(1.0, abs(time)):
            return row
    return {"time": time, **{name: float("nan") for name in names}}
