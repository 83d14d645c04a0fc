"""spsph docs: the generated tables of docs/ and the README are what their CSVs give, and the generator fails
loudly on a block it cannot render."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from spsph import docs

SAMPLE = """case,method,outcome,failure,error
drop,ssph,completed,none,0.1002
drop,disph,unstable,dt_floor,1.0
column,ssph,completed,none,0.0138
"""


def _page(folder: Path, block: str) -> Path:
    (folder / "data").mkdir(parents=True, exist_ok=True)
    (folder / "data" / "sample.csv").write_text(SAMPLE)
    page = folder / "page.md"
    page.write_text(f"Intro.\n\n<!-- table data/sample.csv\n{block}\n-->\nstale\n<!-- end table -->\n\nAfter.\n")
    return page


def test_the_committed_pages_are_what_their_csvs_give():
    # A page edited by hand, or a CSV rewritten by a study without `spsph docs`, fails here.
    assert docs.regenerate(check=True) == []


def test_a_changed_csv_value_makes_the_check_fail(tmp_path):
    copy = tmp_path / "repository"
    shutil.copytree(docs.DOCS_DIR, copy / "docs")
    shutil.copy(docs.REPOSITORY_ROOT / "README.md", copy / "README.md")
    assert docs.regenerate(copy / "docs", check=True) == []
    csv_path = copy / "docs" / "data" / "dam_break_study.csv"
    lines = csv_path.read_text().splitlines()
    header = lines[0].split(",")
    row = lines[1].split(",")
    row[header.index("error_2_25in")] = "0.5"  # 5.5 % -> 50 %
    csv_path.write_text("\n".join([lines[0], ",".join(row), *lines[2:]]) + "\n")
    assert copy / "docs" / "liquids.md" in docs.regenerate(copy / "docs", check=True)


def test_columns_and_formats(tmp_path):
    page = _page(tmp_path, "columns: case | method | error:.1%=error\nwhere: method=ssph")
    docs.regenerate_text(page.read_text(), tmp_path, "page.md")
    text = docs.regenerate_text(page.read_text(), tmp_path, "page.md")
    assert "| case | method | error |\n|---|---|---|\n| drop | ssph | 10.0% |\n| column | ssph | 1.4% |\n" in text
    assert "stale" not in text and text.startswith("Intro.") and text.endswith("After.\n")


def test_pivot_shows_the_failure_of_a_failed_run(tmp_path):
    page = _page(tmp_path, "pivot: rows=case | columns=method | value=error:.3g | when=outcome=completed | "
                 "else=failure | head=case")
    text = docs.regenerate_text(page.read_text(), tmp_path, "page.md")
    assert "| case | ssph | disph |\n|---|---|---|\n| drop | 0.1 | dt_floor |\n| column | 0.0138 |  |\n" in text


@pytest.mark.parametrize("block, expected", [
    ("columns: case | speed", "column 'speed' is not in sample.csv"),
    ("columns: case\nwhere: method=wcsph", "no row of sample.csv matches"),
    ("rows: case", "expected lines 'columns: ...'"),
    ("pivot: rows=case | value=error", "pivot needs rows=, columns= and value="),
])
def test_a_block_that_cannot_be_rendered_names_the_page_and_the_problem(tmp_path, block, expected):
    page = _page(tmp_path, block)
    with pytest.raises(docs.DocsError, match="page.md: table data/sample.csv") as error:
        docs.regenerate_text(page.read_text(), tmp_path, "page.md")
    assert expected in str(error.value)


def test_a_missing_csv_says_which_study_to_run(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("<!-- table data/absent.csv\ncolumns: a\n-->\n<!-- end table -->\n")
    with pytest.raises(docs.DocsError, match="does not exist .run the study named beside it"):
        docs.regenerate_text(page.read_text(), tmp_path, "page.md")


def test_collect_copies_what_the_studies_wrote(tmp_path):
    runs = tmp_path / "runs"
    (runs / "validation").mkdir(parents=True)
    (runs / "validation" / "square_table.csv").write_text("a\n1\n")
    copied, missing = docs.collect(runs, tmp_path / "docs")
    assert copied == [tmp_path / "docs" / "data" / "square_table.csv"]
    assert (tmp_path / "docs" / "data" / "square_table.csv").read_text() == "a\n1\n"
    assert str(runs / "validation" / "alpha_sweep.csv") in missing


def test_the_parameter_table_is_the_solvers_description():
    # docs/solver.md keeps no copy of the parameters: every one the solver declares is a row, with its default
    # and its accepted range or choices, and a pipe inside a formula is escaped so the row keeps its 4 cells.
    from spsph import description

    table = docs.render_described("parameters")
    rows = {line.split(" | ")[0].strip("| `") for line in table.splitlines()[2:]}
    assert rows == {"--" + name.replace("_", "-") for name in description.describe(None).parameters}
    assert all(line.replace("\\|", "").count("|") == 5 for line in table.splitlines()), table
    with pytest.raises(docs.DocsError, match="expected 'parameters' or 'exit_codes'"):
        docs.render_described("kernels")
