"""Analysis of runs: exact solutions and the metrics each scene is scored by."""

from __future__ import annotations

import csv
import os
from pathlib import Path

import numpy as np


def write_rows_csv(path: str | os.PathLike, rows: list[dict]) -> None:
    """Writes rows (dicts with the same keys, in order) as CSV atomically (path.tmp, then rename)."""
    if not rows:
        raise ValueError(f"{path}: no rows to write")
    target = Path(path)
    temporary = target.with_name(target.name + ".tmp")
    try:
        with open(temporary, "w", newline="") as out:
            writer = csv.DictWriter(out, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows({key: _format(value) for key, value in row.items()} for row in rows)
        os.replace(temporary, target)
    finally:
        temporary.unlink(missing_ok=True)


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
