"""A short Kelvin-Helmholtz run (McNally et al. 2012, the shipped scene at 64^2 to t = 0.5) with every
method, through `spsph run` and the real solver: it completes, its values stay finite, total momentum is
conserved, and the mode amplitude is written per frame, starting at the seeded 0.01 (issue 3).
Skipped only when SPSPH_SOLVER is unset (ctest sets it to the built solver)."""

from __future__ import annotations

import csv
import json
import os

import numpy as np
import pytest

from spsph import cli, frames, runfile, solver
from spsph.scene import load_scene

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="SPSPH_SOLVER is not set (ctest sets it to the built solver)")

END_TIME = 0.5
INITIAL_AMPLITUDE = load_scene("kelvin_helmholtz").reference["initial_amplitude"]  # 0.01
CHECKED_FIELDS = ("density", "pressure", "internal_energy", "velocity", "smoothing_length")


def methods() -> list[str]:
    return solver.list_methods() if solver.SOLVER_ENVIRONMENT in os.environ else []


def read_csv(path) -> list[dict]:
    with open(path, newline="") as source:
        return list(csv.DictReader(source))


@pytest.mark.parametrize("method", methods())
def test_short_kelvin_helmholtz_run(tmp_path, method):
    status = cli.main(["run", "kelvin_helmholtz", "--n", "64", "--end-time", str(END_TIME), "--method", method,
                       "--threads", "1", "--no-states", "--output-root", str(tmp_path)])
    run_dir = tmp_path / "kelvin_helmholtz" / method
    info = json.loads((run_dir / "run.json").read_text())
    assert status == 0 and info["outcome"] == "completed", info.get("message")

    entries = frames.read_pvd(run_dir)
    assert entries[-1].time == pytest.approx(END_TIME, rel=1e-9)
    last = frames.read_frame(entries[-1].path)
    for name in CHECKED_FIELDS:
        assert np.all(np.isfinite(last[name])), name

    # Momentum: pair forces are antisymmetric term by term, so sum m v changes only by round-off, ~1e-16
    # per pair and step. Measured |p(t) - p(0)| <= 2.5e-15 after ~240 steps (the shipped eta 1.6 and
    # Cullen-Dehnen switch), against sum m|v| = 0.68; 1e-12 of sum m|v| allows that 270-fold and catches any
    # asymmetric term (1e-4 or more).
    initial = runfile.read_run_file(run_dir / "run.h5")
    momentum_scale = float(np.sum(initial.mass * np.linalg.norm(initial.velocity, axis=1)))
    diagnostics = read_csv(run_dir / "diagnostics.csv")
    momentum = np.array([[float(row[f"momentum_{axis}"]) for axis in "xyz"] for row in diagnostics])
    assert np.all(np.isfinite(momentum)) and len(momentum) > 100
    assert np.max(np.abs(momentum - momentum[0])) <= 1e-12 * momentum_scale
    np.testing.assert_allclose(momentum[0], np.sum(initial.mass[:, None] * initial.velocity, axis=0),
                               rtol=1e-12, atol=1e-15)

    # Mode amplitude per frame. At t = 0 the particles sit on the scene's cell-centred lattice and V = m/rho
    # varies only from row to row, so discrete orthogonality gives M = 0.01 to round-off (measured
    # |M - 0.01| = 3.5e-18): 1e-12 relative.
    amplitudes = read_csv(run_dir / "metrics.csv")
    assert [float(row["time"]) for row in amplitudes] == pytest.approx([entry.time for entry in entries])
    assert float(amplitudes[0]["mode_amplitude"]) == pytest.approx(INITIAL_AMPLITUDE, rel=1e-12)
    assert all(np.isfinite(float(row["mode_amplitude"])) for row in amplitudes)
