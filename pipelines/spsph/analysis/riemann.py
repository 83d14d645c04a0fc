"""Exact Riemann solver for the 1D Euler equations of an ideal gas (Toro 2009, 3rd ed., chapter 4).

Equation numbers refer to E. F. Toro, "Riemann Solvers and Numerical Methods for Fluid Dynamics",
3rd edition, Springer 2009. Vacuum (initial or generated) is not handled: it raises ValueError.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

State = tuple[float, float, float]  # (density, velocity, pressure)

_PRESSURE_TOLERANCE = 1e-12  # relative change of p* that ends the Newton iteration
_MAX_ITERATIONS = 100


@dataclass(frozen=True)
class StarState:
    """The star region between the left and right nonlinear waves."""

    pressure: float  # p*
    velocity: float  # u*
    density_left: float  # rho*_L
    density_right: float  # rho*_R


def sound_speed(state: State, gamma: float) -> float:
    """Ideal-gas sound speed a = sqrt(gamma p / rho) (Toro 2009, ch. 1)."""
    density, _, pressure = state
    return float(np.sqrt(gamma * pressure / density))


def _pressure_function(p: float, state: State, gamma: float) -> tuple[float, float]:
    """f_K(p) and f'_K(p) across wave K (Toro 2009, eqs. 4.6-4.8 and 4.37)."""
    density, _, pressure = state
    a = sound_speed(state, gamma)
    if p > pressure:
        a_k = 2.0 / ((gamma + 1.0) * density)  # A_K (4.8)
        b_k = (gamma - 1.0) / (gamma + 1.0) * pressure  # B_K (4.8)
        root = np.sqrt(a_k / (p + b_k))
        return (p - pressure) * root, root * (1.0 - 0.5 * (p - pressure) / (b_k + p))  # shock (4.6), (4.37)
    ratio = p / pressure
    value = 2.0 * a / (gamma - 1.0) * (ratio ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)  # rarefaction (4.6)
    return value, ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (density * a)  # rarefaction derivative (4.37)


def star_state(left: State, right: State, gamma: float) -> StarState:
    """p*, u*, rho*_L, rho*_R by Newton iteration on f(p) = f_L + f_R + du = 0 (Toro 2009, eq. 4.5)."""
    a_left, a_right = sound_speed(left, gamma), sound_speed(right, gamma)
    du = right[1] - left[1]
    if 2.0 * (a_left + a_right) / (gamma - 1.0) <= du:  # pressure positivity condition (4.40)
        raise ValueError("the initial data generate vacuum, which this solver does not handle")
    # PVRS guess p_PV, floored at a small positive pressure (Toro 2009, eqs. 4.47-4.48).
    p_guess = 0.5 * (left[2] + right[2]) - 0.125 * du * (left[0] + right[0]) * (a_left + a_right)
    p = max(p_guess, _PRESSURE_TOLERANCE * min(left[2], right[2]))
    for _ in range(_MAX_ITERATIONS):
        f_left, df_left = _pressure_function(p, left, gamma)
        f_right, df_right = _pressure_function(p, right, gamma)
        p_next = p - (f_left + f_right + du) / (df_left + df_right)  # Newton step (4.44)
        p_next = max(p_next, _PRESSURE_TOLERANCE * p)
        change = 2.0 * abs(p_next - p) / (p_next + p)  # relative pressure change (4.45)
        p = p_next
        if change < _PRESSURE_TOLERANCE:
            break
    else:
        raise RuntimeError("Newton iteration for p* did not converge")
    f_left, _ = _pressure_function(p, left, gamma)
    f_right, _ = _pressure_function(p, right, gamma)
    u = 0.5 * (left[1] + right[1]) + 0.5 * (f_right - f_left)  # u* (4.9)
    return StarState(p, u, _star_density(p, left, gamma), _star_density(p, right, gamma))


def _star_density(p: float, state: State, gamma: float) -> float:
    """rho*_K behind a shock (Toro 2009, eqs. 4.50, 4.57) or a rarefaction (4.53, 4.60)."""
    density, _, pressure = state
    ratio = p / pressure
    if p > pressure:
        g = (gamma - 1.0) / (gamma + 1.0)
        return density * (ratio + g) / (g * ratio + 1.0)
    return density * ratio ** (1.0 / gamma)


def shock_speed(star: StarState, state: State, gamma: float, side: int) -> float:
    """S_L (side = -1, Toro 2009, eq. 4.52) or S_R (side = +1, eq. 4.59) of a shock into `state`."""
    _, velocity, pressure = state
    a = sound_speed(state, gamma)
    factor = np.sqrt((gamma + 1.0) / (2.0 * gamma) * star.pressure / pressure + (gamma - 1.0) / (2.0 * gamma))
    return float(velocity + side * a * factor)


def sample(x: np.ndarray, t: float, left: State, right: State, x0: float,
           gamma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rho, u, p) at positions x and time t > 0 of the Riemann problem left | right at x0."""
    if t <= 0.0:
        raise ValueError(f"sample: time must be positive, got {t}")
    star = star_state(left, right, gamma)
    xi = (np.asarray(x, dtype=float) - x0) / t  # similarity variable S = x/t
    density = np.empty_like(xi)
    velocity = np.empty_like(xi)
    pressure = np.empty_like(xi)
    on_left = xi <= star.velocity  # left of the contact (Toro 2009, sec. 4.5, Fig. 4.14)
    for mask, state, star_density, side in ((on_left, left, star.density_left, -1),
                                            (~on_left, right, star.density_right, +1)):
        _sample_side(xi[mask], state, star, star_density, side, gamma,
                     density, velocity, pressure, mask)
    return density, velocity, pressure


def _sample_side(xi: np.ndarray, state: State, star: StarState, star_density: float, side: int,
                 gamma: float, density: np.ndarray, velocity: np.ndarray, pressure: np.ndarray,
                 mask: np.ndarray) -> None:
    """Fills the points of one side of the contact; side = -1 (left wave) or +1 (right wave)."""
    rho_k, u_k, p_k = state
    a_k = sound_speed(state, gamma)
    rho = np.full(xi.shape, star_density)
    u = np.full(xi.shape, star.velocity)
    p = np.full(xi.shape, star.pressure)
    if star.pressure > p_k:
        outside = side * xi >= side * shock_speed(star, state, gamma, side)  # beyond the shock
    else:
        a_star = a_k * (star.pressure / p_k) ** ((gamma - 1.0) / (2.0 * gamma))  # a*_K (4.54, 4.61)
        head = u_k + side * a_k  # S_HL, S_HR (4.55, 4.62)
        tail = star.velocity + side * a_star  # S_TL, S_TR (4.55, 4.62)
        outside = side * xi >= side * head
        fan = ~outside & (side * xi > side * tail)
        # Inside the fan (Toro 2009, eq. 4.56 left, 4.63 right).
        base = 2.0 / (gamma + 1.0) - side * (gamma - 1.0) / ((gamma + 1.0) * a_k) * (u_k - xi[fan])
        rho[fan] = rho_k * base ** (2.0 / (gamma - 1.0))
        u[fan] = 2.0 / (gamma + 1.0) * (-side * a_k + 0.5 * (gamma - 1.0) * u_k + xi[fan])
        p[fan] = p_k * base ** (2.0 * gamma / (gamma - 1.0))
    rho[outside], u[outside], p[outside] = rho_k, u_k, p_k
    density[mask], velocity[mask], pressure[mask] = rho, u, p
