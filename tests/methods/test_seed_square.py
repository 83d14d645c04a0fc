"""The seed's hydrostatic square (docs/method.md "The seed's test"): the shipped scene at 64^2 on the seeded
lattice (0.01 spacing, fixed seed), default kernel and parameters, to t = 4, through `spsph run` and the
real solver. SSPH must fail the way the seed says (its square rounds off); DISPH and SPSPH must hold it.
Each method is a separate ctest test (about 25 s of CPU each). Skipped only when SPSPH_SOLVER is unset."""

from __future__ import annotations

import os

import pytest

from spsph import cli, runfile, solver
from spsph.analysis import row_at, square

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="SPSPH_SOLVER is not set (ctest sets it to the built solver)")

END_TIME = 4.0


def metrics_at_end(tmp_path, method: str) -> dict:
    """The square's metrics at t = 4 (frames every 1)."""
    status = cli.main(["run", "hydrostatic_square", "--n", "64", "--end-time", str(END_TIME), "--method", method,
                       "--output-interval", "1", "--threads", "1", "--no-states", "--output-root", str(tmp_path)])
    run_dir = tmp_path / "hydrostatic_square" / method
    assert status == 0
    parameters = runfile.read_run_file(run_dir / "run.h5").parameters
    assert parameters["kernel"] == "cubic_spline" and parameters["eta"] == 1.2348  # the scene's defaults
    assert "diffusion_alpha" not in parameters  # the solver's default alpha_D
    row = row_at(square.metrics_table(run_dir), END_TIME, square.METRIC_NAMES)
    print(f"{method} at t = {END_TIME:g}: " + ", ".join(f"{name} {row[name]:.4g}" for name in square.METRIC_NAMES))
    return row


def test_ssph_loses_the_corners(tmp_path):
    # The seed: SSPH's spurious surface tension at the contact rounds the square off. Measured at t = 4:
    # corner fill 0.073 (the dense corners empty; std(P)/mean(P) 0.058, 4 pi A/L^2 0.98: nearly a disc).
    # 0.5 is the bound, far from both that and an intact square (~0.9-1), so a change that hides
    # the failure (or breaks the run) is caught.
    assert metrics_at_end(tmp_path, "ssph")["corner_fill"] < 0.5


@pytest.mark.parametrize("method", ["disph", "spsph"])
def test_method_holds_the_square(tmp_path, method):
    row = metrics_at_end(tmp_path, method)
    # The bounds. Measured at t = 4: DISPH std(P)/mean(P) 0.0051, inside 0.986, corner 0.91;
    # SPSPH 0.0065, 0.980, 0.90. The pressure scatter of a held square is set by the 0.01-spacing
    # seeding (SSPH's pressure blip at the contact reaches 0.06); 0.02 leaves room for kernel and
    # time-step details, not for a blip. Fraction inside: the edge rows (124 of the 1024 dense particles)
    # sit half a spacing inside the edge and the settling flow moves a few across, so 0.97, not 1.
    # Corner fill 0.7: an intact corner reads ~0.9-1, a rounded one < 0.5.
    assert row["pressure_scatter"] <= 0.02
    assert row["fraction_inside"] >= 0.97
    assert row["corner_fill"] >= 0.7
