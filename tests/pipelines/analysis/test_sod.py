"""The periodic double Sod tube: its exact solution, the shipped scene at --n n_left and the L1 density error."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import scene_particles
from spsph.analysis import sod


def test_exact_solution_is_mirror_symmetric_about_x_1():
    # The box [0, 2) is symmetric about x = 1: rho, P even, v odd; exact to round-off.
    x = np.linspace(0.0, 0.999, 300)
    rho, v, p = sod.exact_solution(x, 0.2)
    rho_m, v_m, p_m = sod.exact_solution(2.0 - x - 1e-12, 0.2)
    np.testing.assert_allclose(rho_m, rho, rtol=1e-9)
    np.testing.assert_allclose(v_m, -v, atol=1e-9)
    np.testing.assert_allclose(p_m, p, rtol=1e-9)


def test_exact_solution_at_t_0_is_the_initial_condition():
    rho, v, p = sod.exact_solution(np.array([0.1, 0.6, 1.4, 1.6]), 0.0)
    np.testing.assert_array_equal(rho, [1.0, 0.125, 0.125, 1.0])
    np.testing.assert_array_equal(p, [1.0, 0.1, 0.1, 1.0])
    np.testing.assert_array_equal(v, 0.0)


@pytest.mark.parametrize("n_left", [8, 200])
def test_scene_has_equal_masses_and_the_two_states(n_left):
    particles = scene_particles("sod_1d", n=n_left)
    particles.validate()
    assert particles.count == 2 * n_left + n_left // 4
    np.testing.assert_allclose(particles.mass, 0.5 / n_left, rtol=1e-12)  # equal masses (n_left % 4 == 0)
    x = particles.position[:, 0]
    right = (x > 0.5) & (x < 1.5)
    np.testing.assert_array_equal(particles.density[right], 0.125)
    np.testing.assert_array_equal(particles.density[~right], 1.0)
    pressure = 0.4 * particles.density * particles.internal_energy
    np.testing.assert_allclose(pressure[right], 0.1, rtol=1e-14)
    np.testing.assert_allclose(pressure[~right], 1.0, rtol=1e-14)
    # pseudo_mass is the local spacing, so y = sum Z W ~ 1; h = eta x spacing.
    np.testing.assert_allclose(particles.mass / particles.pseudo_mass, particles.density, rtol=1e-14)
    np.testing.assert_allclose(particles.smoothing_length, 1.2348 * particles.pseudo_mass, rtol=1e-14)
    assert particles.parameters["end_time"] == 0.2 and particles.parameters["output_interval"] == 0.02


def test_scene_with_n_left_not_a_multiple_of_4_keeps_the_density_exact():
    # 1 / (8 x 0.01) = 12.5 right-state spacings do not tile [0.5, 1.5): the scene takes whole planes and
    # adjusts the right state's spacing and masses so that its density stays 0.125.
    particles = scene_particles("sod_1d", n=50)
    x = particles.position[:, 0]
    right = (x > 0.5) & (x < 1.5)
    assert np.count_nonzero(~right) == 100
    np.testing.assert_allclose(particles.mass[right] / particles.pseudo_mass[right], 0.125, rtol=1e-14)


def test_l1_density_is_zero_for_the_exact_solution_and_large_for_the_initial_condition():
    particles = scene_particles("sod_1d", n=100)
    x = particles.position[:, 0]
    exact = {"position": particles.position, "density": sod.exact_density(x, 0.2)}
    assert sod.l1_density(exact, 0.2) == 0.0
    initial = {"position": particles.position, "density": particles.density}
    # An SPH solution at this resolution scores ~1e-2 (docs/method.md: 8.65e-3 for SSPH); doing nothing
    # scores an order of magnitude worse, which is what lets the end-to-end bound tell them apart.
    assert sod.l1_density(initial, 0.2) > 0.1
