"""Smoke test: pvbatch opens a run's particles.pvd, renders its last frame, and the image is not blank."""

from __future__ import annotations

import re
from pathlib import Path

from conftest import TESTS_DIR, make_synthetic_run, non_background_fraction, read_rgb, run_paraview

# The smoke view has no text or legend, so a blank render (data not found: exit status 0 all the same) has zero
# non-background pixels. 1000 pixels is about 110 unoccluded 3x3-pixel points: fewer than any run shows.
MIN_PARTICLE_PIXELS = 1000


def test_pvd_renders_particles(tmp_path: Path, pytestconfig) -> None:
    given = pytestconfig.getoption("run_dir")
    run_dir = Path(given) if given else make_synthetic_run("interface", tmp_path / "run")
    png = tmp_path / "smoke.png"
    result = run_paraview("pvbatch", TESTS_DIR / "smoke_render.py", str(run_dir), str(png))
    assert result.returncode == 0, result.stdout + result.stderr
    pixels = non_background_fraction(png) * read_rgb(png).shape[0] * read_rgb(png).shape[1]
    assert pixels > MIN_PARTICLE_PIXELS, f"{png}: only {pixels:.0f} non-background pixels"
    if not given:
        times = re.search(r"times: \[(.*)\]", result.stdout)
        assert times and [float(t) for t in times.group(1).split(",")] == [0.0, 0.5, 1.0], result.stdout
