"""Equations of state a scene can name: their parameters, presets, P(rho, u) and its inverses.

The solver accepts all four (src/eos/eos.hpp); Tillotson presets are resolved here into numbers."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class EosParameter:
    """One EoS parameter: default (None = required), unit and the check its value must pass."""

    name: str
    default: float | None
    unit: str
    doc: str
    check: Callable[[float], bool]
    expected: str


def _positive(value: float) -> bool:
    return value > 0.0


def _non_negative(value: float) -> bool:
    return value >= 0.0


def _above_one(value: float) -> bool:
    return value > 1.0


def _any(value: float) -> bool:
    return True


_POSITIVE = "a positive number"
_ABOVE_ONE = "a number > 1"

# eos name -> its parameters, in the order SCENES.md lists them.
EOS_PARAMETERS: dict[str, tuple[EosParameter, ...]] = {
    "ideal_gas": (
        EosParameter("gamma", 5.0 / 3.0, "-", "adiabatic index; P = (gamma - 1) rho u", _above_one, _ABOVE_ONE),
    ),
    "tait": (
        EosParameter("rho0", None, "density", "rest density", _positive, _POSITIVE),
        EosParameter("c0", None, "velocity", "sound speed at rest; B = rho0 c0^2 / gamma", _positive, _POSITIVE),
        EosParameter("gamma", 7.0, "-", "exponent", _above_one, _ABOVE_ONE),
        EosParameter("background_pressure", 0.0, "pressure", "added to P", _any, "a number"),
    ),
    "stiffened_gas": (
        EosParameter("gamma", None, "-", "adiabatic index", _above_one, _ABOVE_ONE),
        EosParameter("p_inf", 0.0, "pressure", "stiffening pressure; P = (gamma - 1) rho u - gamma p_inf",
                     _non_negative, "a number >= 0"),
        EosParameter("rho0", 0.0, "density", "rest density, the default density of its regions (0: none)",
                     _non_negative, "a number >= 0"),
    ),
    "tillotson": (
        EosParameter("rho0", None, "density", "reference density", _positive, _POSITIVE),
        EosParameter("a", None, "-", "a", _positive, _POSITIVE),
        EosParameter("b", None, "-", "b", _non_negative, "a number >= 0"),
        EosParameter("A", None, "pressure", "bulk modulus A", _positive, _POSITIVE),
        EosParameter("B", None, "pressure", "nonlinear modulus B", _any, "a number"),
        EosParameter("u0", None, "energy/mass", "reference specific energy", _positive, _POSITIVE),
        EosParameter("u_iv", None, "energy/mass", "incipient vaporisation energy", _positive, _POSITIVE),
        EosParameter("u_cv", None, "energy/mass", "complete vaporisation energy (> u_iv)", _positive, _POSITIVE),
        EosParameter("alpha", None, "-", "expanded-state alpha", _non_negative, "a number >= 0"),
        EosParameter("beta", None, "-", "expanded-state beta", _non_negative, "a number >= 0"),
        EosParameter("p_min", 0.0, "pressure", "pressure floor", _any, "a number"),
    ),
}

# Tillotson presets in SI units (SWIFT eos_tillotson.h; docs/method.md "Tillotson EoS").
TILLOTSON_PRESETS: dict[str, dict[str, float]] = {
    "iron": {"rho0": 7800.0, "a": 0.5, "b": 1.5, "A": 1.28e11, "B": 1.05e11, "u0": 9.5e6, "u_iv": 2.4e6,
             "u_cv": 8.67e6, "alpha": 5.0, "beta": 5.0},
    "granite": {"rho0": 2680.0, "a": 0.5, "b": 1.3, "A": 1.8e10, "B": 1.8e10, "u0": 1.6e7, "u_iv": 3.5e6,
                "u_cv": 1.8e7, "alpha": 5.0, "beta": 5.0},
    "basalt": {"rho0": 2700.0, "a": 0.5, "b": 1.5, "A": 2.67e10, "B": 2.67e10, "u0": 4.87e8, "u_iv": 4.72e6,
               "u_cv": 1.82e7, "alpha": 5.0, "beta": 5.0},
    "water": {"rho0": 998.0, "a": 0.7, "b": 0.15, "A": 2.18e9, "B": 1.325e10, "u0": 7.0e6, "u_iv": 4.19e5,
              "u_cv": 2.69e6, "alpha": 10.0, "beta": 5.0},
}
PRESETS: dict[str, dict[str, dict[str, float]]] = {"tillotson": TILLOTSON_PRESETS}

SOLVER_SUPPORTED_EOS = ("ideal_gas", "tait", "stiffened_gas", "tillotson")


def rest_density(parameters: dict[str, float]) -> float | None:
    """The density a region of this material has when its scene gives none, or None."""
    value = parameters.get("rho0", 0.0)
    return value if value > 0.0 else None


def is_barotropic(eos: str) -> bool:
    """True when P depends on rho only, so that a given pressure fixes the density."""
    return eos == "tait"


def requires_thermal_state(eos: str) -> bool:
    """True when a region must give pressure or internal_energy (gases have no cold state)."""
    return eos in ("ideal_gas", "stiffened_gas")


def pressure(eos: str, p: dict[str, float], density: np.ndarray, energy: np.ndarray) -> np.ndarray:
    """P(rho, u) for one material."""
    if eos == "ideal_gas":
        return (p["gamma"] - 1.0) * density * energy  # ideal gas
    if eos == "tait":
        return _tait_pressure(p, density)
    if eos == "stiffened_gas":
        # P = (gamma - 1) rho u - gamma p_inf  (Harlow & Amsden 1971; Saurel & Abgrall 1999, eq. 2)
        return (p["gamma"] - 1.0) * density * energy - p["gamma"] * p["p_inf"]
    return _tillotson_pressure(p, density, energy)


def tait_density(p: dict[str, float], pressure_value: np.ndarray) -> np.ndarray:
    """rho(P) of the Tait EoS (its pressure law inverted); NaN where P is below -B."""
    stiffness = p["rho0"] * p["c0"] ** 2 / p["gamma"]
    ratio = (pressure_value - p["background_pressure"]) / stiffness + 1.0
    with np.errstate(invalid="ignore"):
        return p["rho0"] * np.power(ratio, 1.0 / p["gamma"])


def internal_energy_from_pressure(eos: str, p: dict[str, float], density: np.ndarray,
                                  pressure_value: np.ndarray) -> np.ndarray:
    """u(rho, P); NaN where no u >= 0 gives that pressure. Barotropic materials carry u = 0."""
    if eos == "ideal_gas":
        return pressure_value / ((p["gamma"] - 1.0) * density)
    if eos == "tait":
        return np.zeros_like(density)
    if eos == "stiffened_gas":
        return (pressure_value + p["gamma"] * p["p_inf"]) / ((p["gamma"] - 1.0) * density)
    return _tillotson_energy(p, density, pressure_value)


def _tait_pressure(p: dict[str, float], density: np.ndarray) -> np.ndarray:
    # P = B [(rho/rho0)^gamma - 1] + P_b, B = rho0 c0^2 / gamma  (Monaghan 1994, J. Comput. Phys. 110, eq. 3.1)
    stiffness = p["rho0"] * p["c0"] ** 2 / p["gamma"]
    return stiffness * (np.power(density / p["rho0"], p["gamma"]) - 1.0) + p["background_pressure"]


def _tillotson_pressure(p: dict[str, float], density: np.ndarray, energy: np.ndarray) -> np.ndarray:
    # Tillotson 1962 as in SWIFT eos_tillotson.h: compressed P_c, expanded P_e, linear blend between u_iv, u_cv
    eta = density / p["rho0"]
    mu = eta - 1.0
    nu = 1.0 / eta - 1.0
    w = energy / (p["u0"] * eta**2) + 1.0
    compressed = (p["a"] + p["b"] / w) * density * energy + p["A"] * mu + p["B"] * mu**2
    expanded = p["a"] * density * energy + (p["b"] * density * energy / w
                                            + p["A"] * mu * np.exp(-p["beta"] * nu)) * np.exp(-p["alpha"] * nu**2)
    blend = ((energy - p["u_iv"]) * expanded + (p["u_cv"] - energy) * compressed) / (p["u_cv"] - p["u_iv"])
    result = np.where((eta >= 1.0) | (energy < p["u_iv"]), compressed,
                      np.where(energy > p["u_cv"], expanded, blend))
    return np.maximum(result, p["p_min"])


def _tillotson_energy(p: dict[str, float], density: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Inverts P(rho, u) in u by bisection (P grows with u in every branch); NaN where P(rho, 0) > target."""
    low = np.zeros_like(density)
    high = np.full_like(density, p["u_cv"])
    for _ in range(200):
        short = _tillotson_pressure(p, density, high) < target
        if not np.any(short):
            break
        high = np.where(short, 2.0 * high, high)
    for _ in range(100):
        middle = 0.5 * (low + high)
        below = _tillotson_pressure(p, density, middle) < target
        low = np.where(below, middle, low)
        high = np.where(below, high, middle)
    energy = 0.5 * (low + high)
    reachable = _tillotson_pressure(p, density, np.zeros_like(density)) <= target * (1.0 + 1e-12) + 1e-300
    return np.where(reachable, energy, np.nan)
