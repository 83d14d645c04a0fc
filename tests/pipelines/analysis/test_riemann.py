"""The exact Riemann solver against published values (Toro 2009, Table 4.3; docs/method.md, reference values)."""

from __future__ import annotations

import numpy as np
import pytest

from spsph.analysis import riemann

SOD_LEFT, SOD_RIGHT, SOD_GAMMA = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 1.4
# docs/method.md gives 5 significant figures: rounding alone is up to 0.5e-5 / 0.26557 = 1.9e-5 relative,
# so 1e-4 checks every printed digit but the last, with margin. The solver itself iterates p* to 1e-12.
REFERENCE_RTOL = 1e-4


def test_sod_star_state_matches_references():
    star = riemann.star_state(SOD_LEFT, SOD_RIGHT, SOD_GAMMA)
    assert star.pressure == pytest.approx(0.30313, rel=REFERENCE_RTOL)
    assert star.velocity == pytest.approx(0.92745, rel=REFERENCE_RTOL)
    assert star.density_left == pytest.approx(0.42632, rel=REFERENCE_RTOL)
    assert star.density_right == pytest.approx(0.26557, rel=REFERENCE_RTOL)
    assert riemann.shock_speed(star, SOD_RIGHT, SOD_GAMMA, +1) == pytest.approx(1.75216, rel=REFERENCE_RTOL)


@pytest.mark.parametrize("left, right, pressure, velocity", [
    ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.00189, 0.0),  # Toro test 2: two strong rarefactions
    ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 460.894, 19.5975),  # test 3: strong shock
    ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 46.0950, -6.19633),  # test 4: the mirror of a strong shock
    ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950), 1691.64, 8.68975),  # test 5: two shocks
])
def test_toro_table_4_3(left, right, pressure, velocity):
    # Toro prints 6 significant figures (p* = 0.00189 only 3) and truncates in places (1691.647 -> 1691.64):
    # 1e-5 relative covers the truncation of the last digit; test 2 gets 3e-3 (its 3 digits) and u* = 0.
    star = riemann.star_state(left, right, 1.4)
    rtol = 3e-3 if pressure < 0.01 else 1e-5
    assert star.pressure == pytest.approx(pressure, rel=rtol)
    assert star.velocity == pytest.approx(velocity, rel=1e-5, abs=1e-12)


def test_sod_wave_pattern_at_t_0_2():
    # docs/method.md's positions at t = 0.2 (4 decimals): rarefaction 0.2634-0.4859, contact 0.6855,
    # shock 0.8504. Sampling 1e-3 either side of each checks the states with room for the rounding.
    t, x0 = 0.2, 0.5
    eps = 1e-3
    x = np.array([0.2634 - eps, 0.2634 + eps, 0.4859 - eps, 0.4859 + eps,
                  0.6855 - eps, 0.6855 + eps, 0.8504 - eps, 0.8504 + eps])
    rho, u, p = riemann.sample(x, t, SOD_LEFT, SOD_RIGHT, x0, SOD_GAMMA)
    assert rho[0] == 1.0 and u[0] == 0.0 and p[0] == 1.0  # undisturbed left state
    assert 0.42632 < rho[1] < 1.0 and 0.0 < u[1] < 0.92745  # head of the fan
    assert rho[2] > 0.42632 and u[2] < 0.92745  # tail of the fan, still inside it
    assert rho[3] == pytest.approx(0.42632, rel=REFERENCE_RTOL) and rho[4] == rho[3]  # left star state
    assert rho[5] == pytest.approx(0.26557, rel=REFERENCE_RTOL) and rho[6] == rho[5]  # right star state
    np.testing.assert_allclose(p[3:7], 0.30313, rtol=REFERENCE_RTOL)
    assert rho[7] == 0.125 and u[7] == 0.0 and p[7] == 0.1  # undisturbed right state


def test_rarefaction_fan_is_continuous_and_isentropic():
    # Inside the fan the flow is isentropic (p / rho^gamma = p_L / rho_L^gamma) and the Riemann
    # invariant u + 2a/(gamma-1) is constant: both hold to round-off (1e-12).
    x = np.linspace(0.27, 0.48, 50)
    rho, u, p = riemann.sample(x, 0.2, SOD_LEFT, SOD_RIGHT, 0.5, SOD_GAMMA)
    np.testing.assert_allclose(p / rho ** SOD_GAMMA, 1.0, rtol=1e-12)
    invariant = u + 2.0 * np.sqrt(SOD_GAMMA * p / rho) / (SOD_GAMMA - 1.0)
    np.testing.assert_allclose(invariant, 2.0 * np.sqrt(SOD_GAMMA) / (SOD_GAMMA - 1.0), rtol=1e-12)
    assert np.all(np.diff(rho) < 0.0) and np.all(np.diff(u) > 0.0)


def test_mirrored_problem_gives_the_mirrored_solution():
    # Swapping the states and reflecting x and u must give the same solution, to round-off.
    x = np.linspace(0.0, 1.0, 201)
    rho, u, p = riemann.sample(x, 0.2, SOD_LEFT, SOD_RIGHT, 0.5, SOD_GAMMA)
    mirror_left, mirror_right = (SOD_RIGHT[0], -SOD_RIGHT[1], SOD_RIGHT[2]), (SOD_LEFT[0], -SOD_LEFT[1], SOD_LEFT[2])
    rho_m, u_m, p_m = riemann.sample(1.0 - x, 0.2, mirror_left, mirror_right, 0.5, SOD_GAMMA)
    np.testing.assert_allclose(rho_m, rho, rtol=1e-12)
    np.testing.assert_allclose(-u_m, u, atol=1e-12)
    np.testing.assert_allclose(p_m, p, rtol=1e-12)


def test_shock_satisfies_rankine_hugoniot():
    # Mass and momentum fluxes across the right shock in its frame must balance (to 1e-12).
    star = riemann.star_state(SOD_LEFT, SOD_RIGHT, SOD_GAMMA)
    s = riemann.shock_speed(star, SOD_RIGHT, SOD_GAMMA, +1)
    rho_r, u_r, p_r = SOD_RIGHT
    mass_ahead, mass_behind = rho_r * (u_r - s), star.density_right * (star.velocity - s)
    assert mass_behind == pytest.approx(mass_ahead, rel=1e-12)
    momentum_ahead = rho_r * (u_r - s) ** 2 + p_r
    momentum_behind = star.density_right * (star.velocity - s) ** 2 + star.pressure
    assert momentum_behind == pytest.approx(momentum_ahead, rel=1e-12)


def test_vacuum_generation_and_non_positive_time_are_errors():
    with pytest.raises(ValueError, match="vacuum"):
        riemann.star_state((1.0, -10.0, 0.4), (1.0, 10.0, 0.4), 1.4)
    with pytest.raises(ValueError, match="time must be positive"):
        riemann.sample(np.zeros(1), 0.0, SOD_LEFT, SOD_RIGHT, 0.5, SOD_GAMMA)
