"""The run file a scene writes is what the C++ solver reads: its first frame (t = 0, written before any
step) holds the scene's particles exactly. Skipped only when SPSPH_SOLVER is unset (ctest sets it)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from spsph import frames, runs, solver

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="SPSPH_SOLVER is not set (ctest sets it to the built solver)")

# Ideal-gas scenes (the solver's only EoS today) in 1D, 2D (lattice, expressions, a Gmsh mesh) and 3D (an
# STL mesh), at resolutions of a few hundred particles; one step of 1e-6 keeps each run under a second.
SCENES = [("sod_1d", 50), ("hydrostatic_square", 16), ("kelvin_helmholtz", 16), ("plate_with_hole_2d", 16),
          ("torus_3d", 8)]
TINY_END_TIME = 1e-6


@pytest.mark.parametrize("name, n", SCENES)
def test_first_frame_holds_the_scene_particles(tmp_path, name, n):
    options = runs.SceneOptions(n=n, method="ssph", end_time=TINY_END_TIME, output_interval=TINY_END_TIME)
    scene, particles = runs.load_scene(name, options, report=lambda message: None)
    run = runs.prepare_run(scene, particles, tmp_path, ["--threads", "1", "--quiet"])
    exit_code, info = solver.run(run.run_file, run.run_dir, run.solver_arguments, progress=False)
    assert exit_code == 0 and info["outcome"] == "completed", info.get("message")
    assert info["particles"] == particles.count
    first = frames.read_pvd(tmp_path)[0]
    assert first.time == 0.0
    frame = frames.read_frame(first.path)
    order = np.argsort(frame["particle_id"])  # the solver may store the particles in another order
    expected = np.argsort(particles.particle_id)
    # Everything travels as float64 (run file and VTU), and nothing has moved at t = 0: bit for bit.
    np.testing.assert_array_equal(frame["particle_id"][order], particles.particle_id[expected])
    np.testing.assert_array_equal(frame["position"][order], particles.position[expected])
    np.testing.assert_array_equal(frame["mass"][order], particles.mass[expected])
    np.testing.assert_array_equal(frame["velocity"][order], particles.velocity[expected])
    np.testing.assert_array_equal(frame["internal_energy"][order], particles.internal_energy[expected])
    np.testing.assert_array_equal(frame["material_id"][order], particles.material_id[expected])
