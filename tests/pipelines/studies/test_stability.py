"""`spsph stability` with the real solver on a small map: the seed's printed anti-diffusion sign is recorded
as unstable with the solver's cause (not a crash of the tool), the default SPSPH stays in bounds, and the
map and CSV are written. Skipped only when SPSPH_SOLVER is unset (ctest sets it to the built solver)."""

from __future__ import annotations

import csv
import math
import os

import numpy as np
import pytest
from matplotlib import image

from spsph import cli, solver
from spsph.studies import stability
from spsph.scene import load_scene

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="SPSPH_SOLVER is not set (ctest sets it to the built solver)")
PRINTED = "spsph:spsph_variant=printed_sign;diffusion_alpha=1"


@pytest.fixture(scope="module")
def small_map(tmp_path_factory):
    out = tmp_path_factory.mktemp("stability")
    status = cli.main(["stability", "--contrasts", "4", "--interfaces", "contact,thin_atmosphere",
                       "--methods", f"spsph,{PRINTED}", "--n", "24", "--end-time", "0.3", "--jobs", "2",
                       "--out", str(out)])
    with open(out / stability.CSV_NAME, newline="") as source:
        return status, out, list(csv.DictReader(source))


def test_printed_sign_is_recorded_as_unstable_with_its_cause(small_map):
    status, _, rows = small_map
    assert status == 0  # the tool worked; the failures are results
    printed = [row for row in rows if "printed_sign" in row["method"]]
    assert len(printed) == 2
    for row in printed:
        # The anti-diffusion drives Z through zero (growth ~ alpha_D c / h per unit time, ~25 here): the
        # solver stops with exit code 3 naming the particle and the quantity.
        assert row["outcome"] == stability.UNSTABLE, row
        assert row["exit_code"] == "3"
        assert "particle" in row["cause"] and "at t =" in row["cause"], row["cause"]


def test_default_spsph_stays_in_bounds_on_the_contact(small_map):
    _, _, rows = small_map
    [row] = [row for row in rows if row["method"] == "spsph" and row["interface"] == "contact"]
    assert row["outcome"] == stability.IN_BOUNDS, row
    assert int(row["pressure_clamps"]) == 0 and float(row["crossing_fraction"]) <= stability.CROSSING_LIMIT
    assert math.isfinite(float(row["disc_density_change"]))


def test_map_and_report_are_written(small_map):
    _, out, rows = small_map
    pixels = image.imread(out / stability.MAP_NAME)
    # two outcome colours, labels, legend: far more than the few colours of a blank figure
    assert len(np.unique(pixels.reshape(-1, pixels.shape[2]), axis=0)) > 50
    report = (out / stability.REPORT_NAME).read_text()
    assert f"]({stability.MAP_NAME})" in report and "printed_sign" in report
    # the scenes are written in the scene format and load like any other
    for interface in ("contact", "thin_atmosphere"):
        scene = load_scene(out / "scenes" / f"{interface}_4.toml")
        assert scene.regions[-1].name == "disc"


def test_entries_parse():
    entry = stability.parse_entry(PRINTED)
    assert entry.method == "spsph"
    assert entry.solver_arguments() == ["--spsph-variant", "printed_sign", "--diffusion-alpha", "1"]
    with pytest.raises(ValueError, match="METHOD"):
        stability.parse_entry("spsph:diffusion_alpha")
