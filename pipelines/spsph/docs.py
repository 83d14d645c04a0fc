"""`spsph docs`: the tables of docs/*.md regenerated from the CSVs the studies write, so that a page cannot
drift from its data.

The pages are docs/*.md and the README. A generated table in a page is a block whose opening comment names its
CSV (relative to the page's folder) and how to lay it out; everything up to the closing comment is rewritten:

    <!-- table data/square_table.csv
    columns: method | kernel | time:g=t | pressure_scatter:.4f=std(P)/mean(P) | fraction_inside:.2%=inside
    where: kernel=cubic_spline | time=4,8
    -->
    | ... |
    <!-- end table -->

- `columns:` one entry per column, `key[:format][=heading]`; format is a Python format spec (`.4f`, `.3g`,
  `.1%`), applied to values that read as numbers.
- `pivot:` instead of columns, a wide table: `rows=KEY | columns=KEY | value=KEY[:format]`, optionally
  `| head=HEADING` for the first column, and `| when=KEY=VALUE | else=KEY`: a row where KEY is not VALUE
  shows its `else` column instead of the value (a failed run's cause instead of its error); rows and
  columns in order of first appearance.
- `where:` filters, `key=v1,v2` (numbers compare as numbers), joined by `|` (all must hold).

`spsph docs --collect RUNS` first copies the studies' outputs from a runs folder into docs/ (COLLECTED
lists which file comes from where), then regenerates every table; `--check` regenerates nothing and fails
if a page is not what its CSVs give (a test runs it). A page can instead leave its tables to its study
(`<!-- table:NAME -->` ... `<!-- end -->`, rendered by the study's render_tables from its CSV under
docs/data/): docs/free_surfaces.md, from data/free_surfaces.csv. A `<!-- describe parameters -->` (or `exit_codes`) ...
`<!-- end describe -->` block is the solver's own description (`spsph-solver --describe`), so that no page
keeps a copy of the parameter table.
"""

from __future__ import annotations

import csv
import math
import re
import shutil
from dataclasses import dataclass
from pathlib import Path

from .tables import write_text

REPOSITORY_ROOT = Path(__file__).resolve().parents[2]
DOCS_DIR = REPOSITORY_ROOT / "docs"

# docs/<destination> <- <runs root>/<source>: what `spsph docs --collect` copies (each study's command is
# named in the page that shows its output).
COLLECTED: dict[str, str] = {
    "data/square_table.csv": "validation/square_table.csv",
    "data/alpha_sweep.csv": "validation/alpha_sweep.csv",
    "data/sod_convergence.csv": "validation/sod_convergence.csv",
    "figures/sod_convergence.png": "validation/sod_convergence.png",
    "data/stability.csv": "stability/stability.csv",
    "figures/stability_map.png": "stability/stability_map.png",
    "data/main_metrics_summary.csv": "hydrostatic_square/metrics_summary.csv",
    "figures/figure1.png": "hydrostatic_square/figure1.png",
    "figures/metrics.png": "hydrostatic_square/metrics.png",
    "data/compare_hydrostatic_square.csv": "hydrostatic_square/compare/compare.csv",
    "data/compare_sod_1d.csv": "compare/sod_1d/compare.csv",
    "figures/compare_sod_error_vs_cost.png": "compare/sod_1d/error_vs_cost.png",
    "figures/compare_sod_convergence.png": "compare/sod_1d/convergence.png",
    "data/compare_kelvin_helmholtz.csv": "compare/kelvin_helmholtz/compare.csv",
    "data/elliptical_drop_eta.csv": "liquids/elliptical_drop_eta.csv",
    "figures/elliptical_drop_eta.png": "liquids/elliptical_drop_eta.png",
    "data/dam_break_study.csv": "liquids/dam_break_study.csv",
    "figures/dam_break_front.png": "liquids/dam_break_front.png",
}

_BLOCK = re.compile(r"(<!-- table (?P<source>\S+)\n(?P<spec>.*?)-->\n)(?P<body>.*?)(<!-- end table -->)", re.S)


class DocsError(ValueError):
    """A table block that cannot be rendered: names the page, the CSV and what is wrong."""


class MissingDataError(DocsError):
    """A block's CSV does not exist yet (its study has not been run and collected)."""


@dataclass(frozen=True)
class ColumnSpec:
    key: str
    format: str
    heading: str


def _column(text: str) -> ColumnSpec:
    key_format, _, heading = text.strip().partition("=")
    key, _, number_format = key_format.strip().partition(":")
    return ColumnSpec(key.strip(), number_format.strip(), heading.strip() or key.strip())


def _number(value: str) -> float | None:
    try:
        return float(value)
    except (TypeError, ValueError):
        return None


def format_value(value: str, number_format: str) -> str:
    """A CSV cell as the table shows it: numbers through the format spec (NaN and empty as '-')."""
    if value is None or value == "":
        return "-"
    number = _number(value)
    if number is None or not number_format:
        return value
    if math.isnan(number):
        return "-"
    return format(number, number_format)


def _matches(row: dict, key: str, wanted: list[str]) -> bool:
    value = row.get(key, "")
    number = _number(value)
    for option in wanted:
        option_number = _number(option)
        if number is not None and option_number is not None:
            if math.isclose(number, option_number, rel_tol=1e-9, abs_tol=1e-12):
                return True
        elif value == option:
            return True
    return False


def _parse_spec(spec: str, where_label: str) -> dict[str, str]:
    fields: dict[str, str] = {}
    for line in spec.strip().splitlines():
        name, separator, value = line.partition(":")
        if not separator or name.strip() not in ("columns", "pivot", "where"):
            raise DocsError(f"{where_label}: expected lines 'columns: ...', 'pivot: ...' or 'where: ...', "
                            f"got {line.strip()!r}")
        fields[name.strip()] = value.strip()
    if ("columns" in fields) == ("pivot" in fields):
        raise DocsError(f"{where_label}: give exactly one of 'columns:' and 'pivot:'")
    return fields


def render_table(source: str, spec: str, folder: Path = DOCS_DIR, page: str = "page") -> str:
    """The markdown table a block asks for (without the closing comment); source is relative to folder."""
    label = f"{page}: table {source}"
    fields = _parse_spec(spec, label)
    path = folder / source
    if not path.is_file():
        raise MissingDataError(f"{label}: {path} does not exist (run the study named beside it, then "
                        "`spsph docs --collect <runs folder>`)")
    with open(path, newline="") as stream:
        reader = csv.DictReader(stream)
        header = reader.fieldnames or []
        rows = list(reader)

    def known(key: str) -> str:
        if key not in header:
            raise DocsError(f"{label}: column {key!r} is not in {path.name} (its columns: {', '.join(header)})")
        return key

    for condition in filter(None, (part.strip() for part in fields.get("where", "").split("|"))):
        key, separator, values = condition.partition("=")
        if not separator:
            raise DocsError(f"{label}: where entry {condition!r} is not key=value[,value]")
        key = known(key.strip())
        wanted = [value.strip() for value in values.split(",")]
        rows = [row for row in rows if _matches(row, key, wanted)]
    if not rows:
        raise DocsError(f"{label}: no row of {path.name} matches the block's 'where'")

    if "columns" in fields:
        columns = [_column(text) for text in fields["columns"].split("|")]
        for column in columns:
            known(column.key)
        lines = ["| " + " | ".join(column.heading for column in columns) + " |",
                 "|" + "|".join("---" for _ in columns) + "|"]
        lines += ["| " + " | ".join(format_value(row[column.key], column.format) for column in columns) + " |"
                  for row in rows]
        return "\n".join(lines) + "\n"

    parts = dict(part.strip().partition("=")[::2] for part in fields["pivot"].split("|"))
    for needed in ("rows", "columns", "value"):
        if needed not in parts:
            raise DocsError(f"{label}: pivot needs rows=, columns= and value= (got {fields['pivot']!r})")
    row_key, column_key = known(parts["rows"].strip()), known(parts["columns"].strip())
    value = _column(parts["value"])
    known(value.key)
    row_names = list(dict.fromkeys(row[row_key] for row in rows))
    column_names = list(dict.fromkeys(row[column_key] for row in rows))
    condition_key, _, condition_value = parts.get("when", "").partition("=")
    otherwise = parts.get("else", "").strip()
    if bool(condition_key.strip()) != bool(otherwise):
        raise DocsError(f"{label}: pivot's when=KEY=VALUE and else=KEY go together")
    if otherwise:
        known(condition_key.strip())
        known(otherwise)

    def cell(row: dict) -> str:
        if otherwise and row[condition_key.strip()] != condition_value.strip():
            return row[otherwise] or "-"
        return format_value(row[value.key], value.format)

    cells = {(row[row_key], row[column_key]): cell(row) for row in rows}
    head = parts.get("head", row_key).strip() or row_key
    lines = ["| " + " | ".join([head, *column_names]) + " |",
             "|" + "|".join("---" for _ in range(len(column_names) + 1)) + "|"]
    lines += ["| " + " | ".join([name, *(cells.get((name, column), "") for column in column_names)]) + " |"
              for name in row_names]
    return "\n".join(lines) + "\n"


def regenerate_text(text: str, folder: Path = DOCS_DIR, page: str = "page",
                    missing: list[str] | None = None) -> str:
    """The page with every table block rewritten from its CSV (sources relative to folder). With a `missing`
    list, a block whose CSV does not exist is left as it is and its message appended there; without, it
    raises MissingDataError."""
    def replace(match: re.Match) -> str:
        try:
            table = render_table(match.group("source"), match.group("spec"), folder, page)
        except MissingDataError as error:
            if missing is None:
                raise
            missing.append(str(error))
            return match.group(0)
        return match.group(1) + table + match.group(5)

    text = _BLOCK.sub(replace, text)
    text = _DESCRIBED.sub(lambda match: match.group(1) + render_described(match.group("what")) + match.group(3),
                          text)
    study = _study_pages().get(page)
    if study is not None:
        source, render = study
        path = folder / source
        if not path.is_file():
            error = MissingDataError(f"{page}: {path} does not exist (run the study the page names, with --docs)")
            if missing is None:
                raise error
            missing.append(str(error))
            return text
        with open(path, newline="") as stream:
            text = render(text, list(csv.DictReader(stream)))
    return text


_DESCRIBED = re.compile(r"(<!-- describe (?P<what>\w+) -->\n).*?(<!-- end describe -->)", re.S)


def render_described(what: str) -> str:
    """A table of the solver's own description (`spsph-solver --describe`, as the checked-in snapshot that a
    test keeps equal to the built solver's): `parameters` or `exit_codes`."""
    from . import description

    raw = description.describe(None).raw
    if what == "parameters":
        lines = ["| parameter | default | accepts | meaning |", "|---|---|---|---|"]
        for parameter in raw["parameters"]:
            choices = parameter.get("choices", [])
            accepts = ", ".join(c["name"] for c in choices) if choices else parameter.get("range", {}).get(
                "text", parameter["type"])
            meanings = "; ".join(f"{c['name']}: {c['meaning']}" for c in choices if c["meaning"])
            meaning = parameter["help"] + (f" ({meanings})" if meanings and parameter["name"] != "method" else "")
            cells = [f"`--{parameter['name'].replace('_', '-')}`", str(parameter["default"]), accepts, meaning]
            lines.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
        return "\n".join(lines) + "\n"
    if what == "exit_codes":
        lines = ["| code | outcome | meaning |", "|---|---|---|"]
        lines += [f"| {entry['code']} | {entry['outcome']} | {entry['meaning']} |" for entry in raw["exit_codes"]]
        return "\n".join(lines) + "\n"
    raise DocsError(f"<!-- describe {what} -->: expected 'parameters' or 'exit_codes'")


def _study_pages() -> dict:
    """Pages whose tables their study renders (its own cell formats): page name -> (CSV under docs/, renderer)."""
    from .studies import free_surfaces

    return {"free_surfaces.md": ("data/" + free_surfaces.CSV_NAME, free_surfaces.render_tables)}


def pages(docs_dir: Path = DOCS_DIR) -> list[Path]:
    """The pages with generated tables: docs/*.md and the README beside the docs folder."""
    readme = docs_dir.parent / "README.md"
    return sorted(docs_dir.glob("*.md")) + ([readme] if readme.is_file() else [])


def regenerate(docs_dir: Path = DOCS_DIR, check: bool = False, missing: list[str] | None = None) -> list[Path]:
    """Rewrites (or, with check, only compares) every page; returns the pages that differ. A missing CSV
    raises MissingDataError, or with a `missing` list (not with check) leaves its block and is listed there."""
    stale = []
    for page in pages(docs_dir):
        text = page.read_text()
        new = regenerate_text(text, page.parent, page.name, None if check else missing)
        if new != text:
            stale.append(page)
            if not check:
                write_text(page, new)
    return stale


def collect(runs_root: Path, docs_dir: Path = DOCS_DIR) -> tuple[list[Path], list[str]]:
    """Copies COLLECTED's sources that exist under runs_root into docs_dir; returns (copied, missing)."""
    copied, missing = [], []
    for destination, source in COLLECTED.items():
        origin = runs_root / source
        if not origin.is_file():
            missing.append(str(origin))
            continue
        target = docs_dir / destination
        target.parent.mkdir(parents=True, exist_ok=True)
        temporary = target.with_name(target.name + ".tmp")
        shutil.copyfile(origin, temporary)
        temporary.replace(target)
        copied.append(target)
    return copied, missing
