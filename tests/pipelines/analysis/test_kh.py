"""McNally et al. (2012) Kelvin-Helmholtz: the shipped scene's initial conditions and the mode amplitude."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import point_data, scene_particles, write_frames
from spsph.analysis import kh
from spsph.scene import load_scene

INITIAL_AMPLITUDE = load_scene("kelvin_helmholtz").reference["initial_amplitude"]  # 0.01: v_y = 0.01 sin(4 pi x)


@pytest.mark.parametrize("n", [16, 64, 128])
def test_mode_amplitude_of_the_initial_condition_is_0_01(n):
    # On a cell-centred lattice sum sin^2(4 pi x_i) = n/2 and sum sin cos = 0 exactly for n > 4 (discrete
    # orthogonality), and V = m / rho = spacing^2 is uniform, so s/d = 0.005, c/d = 0, M = 0.01 to
    # round-off: 1e-12 relative.
    particles = scene_particles("kelvin_helmholtz", n=n)
    amplitude = kh.mode_amplitude(particles.position, particles.velocity, particles.mass, particles.density)
    assert INITIAL_AMPLITUDE == 0.01
    assert amplitude == pytest.approx(INITIAL_AMPLITUDE, rel=1e-12)


def test_initial_condition_profiles():
    particles = scene_particles("kelvin_helmholtz", n=64)
    particles.validate()
    y = particles.position[:, 1]
    outer = np.abs(y - 0.5) > 0.25
    # Each stripe stays on its side of the mean (rho_1 + rho_2) / 2 = 1.5. The lattice rows farthest from
    # the 0.025-wide layers (y = 1/128, 0.25 - 1/128 away) reach rho_1 = 1 and rho_2 = 2 to within
    # 0.5 e^{-(0.25 - 1/128)/0.025} = 3.1e-5: allow 4e-5.
    assert np.all((particles.density[outer] >= 1.0) & (particles.density[outer] <= 1.5))
    assert np.all((particles.density[~outer] >= 1.5) & (particles.density[~outer] <= 2.0))
    assert particles.density.min() == pytest.approx(1.0, abs=4e-5)
    assert particles.density.max() == pytest.approx(2.0, abs=4e-5)
    np.testing.assert_allclose(np.sign(particles.velocity[:, 0]), np.where(outer, 1.0, -1.0))
    np.testing.assert_allclose(particles.mass / particles.density, (1.0 / 64) ** 2, rtol=1e-14)
    gamma = particles.materials[0]["parameters"]["gamma"]
    pressure = (gamma - 1.0) * particles.density * particles.internal_energy
    np.testing.assert_allclose(pressure, 2.5, rtol=1e-14)
    np.testing.assert_allclose(particles.velocity[:, 1], 0.01 * np.sin(4 * np.pi * particles.position[:, 0]),
                               atol=1e-15)


def test_metrics_table_reads_the_amplitude_of_every_frame(tmp_path):
    particles = scene_particles("kelvin_helmholtz", n=32)
    doubled = particles.velocity.copy()
    doubled[:, 1] *= 2.0
    write_frames(tmp_path, [(0.0, particles.position, point_data(particles)),
                            (0.5, particles.position, point_data(particles, velocity=doubled))])
    rows = kh.write_metrics_csv(tmp_path)
    assert rows[0]["mode_amplitude"] == pytest.approx(0.01, rel=1e-12)
    assert rows[1]["mode_amplitude"] == pytest.approx(0.02, rel=1e-12)
    assert (tmp_path / "metrics.csv").is_file()
