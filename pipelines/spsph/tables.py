"""Tables of results: aligned text for the terminal, markdown for reports."""

from __future__ import annotations

import math
import os
from collections.abc import Sequence

from .files import atomic_path

Column = tuple[str, str]  # (row key, heading)


def format_cell(value: object) -> str:
    """Floats to 4 significant digits (NaN as '-'), the rest as str."""
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def text_table(rows: Sequence[dict], columns: Sequence[Column]) -> str:
    """Left-aligned columns separated by two spaces, a heading line first."""
    cells = [[format_cell(row[key]) for key, _ in columns] for row in rows]
    widths = [max(len(heading), *(len(line[index]) for line in cells)) if cells else len(heading)
              for index, (_, heading) in enumerate(columns)]
    lines = ["  ".join(heading.ljust(width) for (_, heading), width in zip(columns, widths))]
    lines += ["  ".join(cell.ljust(width) for cell, width in zip(line, widths)) for line in cells]
    return "\n".join(line.rstrip() for line in lines)


def markdown_table(rows: Sequence[dict], columns: Sequence[Column]) -> str:
    """A GitHub-flavoured markdown table."""
    lines = ["| " + " | ".join(heading for _, heading in columns) + " |",
             "|" + "|".join(" --- " for _ in columns) + "|"]
    lines += ["| " + " | ".join(format_cell(row[key]) for key, _ in columns) + " |" for row in rows]
    return "\n".join(lines)


def write_text(path: str | os.PathLike, text: str) -> None:
    """Writes text atomically (files.atomic_path)."""
    with atomic_path(path) as temporary:
        temporary.write_text(text, encoding="utf-8")
