"""End to end with the real solver: `spsph run` on a tiny hydrostatic square and Sod tube, every method,
and once with the ParaView state (pvpython under xvfb-run).

Skipped only when SPSPH_SOLVER is unset (ctest always sets it to the built spsph-solver).
"""

from __future__ import annotations

import json
import math
import os

import pytest

from spsph import cli, frames, solver
from spsph.analysis import sod, square

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="SPSPH_SOLVER is not set (ctest sets it to the built solver)")

# Point data the pipeline's metrics and charts read from every method's frames.
REQUIRED_POINT_DATA = ("density", "pressure", "velocity", "mass", "material_id")
SQUARE_INTERNAL_ENERGY = 2.5 / (5.0 / 3.0 - 1.0)  # sum m u = P V / (gamma - 1) over the unit box


def methods() -> list[str]:
    return solver.list_methods() if solver.SOLVER_ENVIRONMENT in os.environ else []


def test_the_description_lists_the_methods_of_list_methods():
    # Scenes are validated against the solver's description (--describe); it names the registry's methods,
    # in the registry's order, as --list-methods does.
    assert list(solver.solver_description().method_names) == solver.list_methods()


@pytest.mark.parametrize("method", methods())
def test_hydrostatic_square_n16(tmp_path, method):
    status = cli.main(["run", "hydrostatic_square", "--n", "16", "--end-time", "0.05", "--method", method,
                       "--output-root", str(tmp_path), "--threads", "2", "--no-states"])
    run_dir = tmp_path / "hydrostatic_square" / method
    info = json.loads((run_dir / "run.json").read_text())
    assert status == 0 and info["outcome"] == "completed", info.get("message")
    assert info["method"] == method and info["particles"] == 256

    entries = frames.read_pvd(run_dir)
    assert entries[0].time == 0.0
    assert entries[-1].time == pytest.approx(0.05, rel=1e-9)
    last = frames.read_frame(entries[-1].path)
    for name in REQUIRED_POINT_DATA:
        assert name in last, name
    assert len(last["density"]) == 256

    rows = square.metrics_table(run_dir)
    assert len(rows) == len(entries) and rows[0]["corner_fill"] == 1.0
    end = rows[-1]
    # t = 0.05 is a fifth of the square's sound-crossing time (0.5 / c_dense, c_dense = 1.02): the
    # particles nearest the edge (half a spacing, 0.031, inside) cannot have left by any plausible
    # spurious flow, and the kinetic energy of that flow stays far below 10 % of the internal energy;
    # a blown-up or static-garbage solver fails one of these.
    assert end["fraction_inside"] >= 0.95
    assert math.isfinite(end["kinetic_energy"]) and end["kinetic_energy"] < 0.1 * SQUARE_INTERNAL_ENERGY
    assert math.isfinite(end["isoperimetric_quotient"]) and math.isfinite(end["pressure_scatter"])
    assert (run_dir / "metrics.csv").is_file() and (run_dir / "first_last.png").stat().st_size > 10_000


@pytest.mark.parametrize("method", methods())
def test_sod_n_left_50(tmp_path, method):
    status = cli.main(["run", "sod_1d", "--n", "50", "--method", method, "--output-root", str(tmp_path),
                       "--threads", "2", "--no-states"])
    run_dir = tmp_path / "sod_1d" / method
    info = json.loads((run_dir / "run.json").read_text())
    assert status == 0 and info["outcome"] == "completed", info.get("message")
    entries = frames.read_pvd(run_dir)
    assert entries[-1].time == pytest.approx(0.2, rel=1e-9) and len(entries) == 11
    frame = frames.read_frame(entries[-1].path)
    error = sod.l1_density(frame, entries[-1].time)
    # docs/method.md: 1D grad-h SSPH converges at first order, L1 = 8.65e-3 at 100 particles in the left
    # half, so ~1.7e-2 at 50. An unchanged initial condition scores 0.157 (test_sod). 0.04 admits any
    # method within ~2.3x of that SSPH and rejects a solver that did not move the gas. A method with a
    # constant h (run.json smoothing_length, WCSPH: 0.074 measured) smooths the 1/8-density side over twice
    # its local spacing, which about doubles the widths of the contact and the shock: 0.1 for it still
    # rejects the unmoved gas (0.157).
    bound = 0.1 if info.get("smoothing_length") == "constant" else 0.04
    assert error < bound, f"L1(rho) = {error}"
    assert (run_dir / "metrics.csv").is_file() and (run_dir / "first_last.png").is_file()


def test_run_writes_the_paraview_state(tmp_path):
    status = cli.main(["run", "hydrostatic_square", "--n", "16", "--end-time", "0.02", "--method", "ssph",
                       "--output-root", str(tmp_path), "--threads", "2"])
    assert status == 0
    run_dir = tmp_path / "hydrostatic_square" / "ssph"
    assert (run_dir / "inspect.pvsm").stat().st_size > 1000
    assert "particles.pvd" in (run_dir / "inspect.pvsm").read_text()
