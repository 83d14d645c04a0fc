"""Kernel constants the builder needs: support radius over h, and the eta <-> neighbour-count relation."""

from __future__ import annotations

import math

KERNELS = ("cubic_spline", "wendland_c2", "wendland_c4")

# H / h = gamma_K for dimensions 1, 2, 3 (SWIFT kernel_hydro.h; REFERENCES.md "Kernels")
SUPPORT_OVER_H: dict[str, tuple[float, float, float]] = {
    "cubic_spline": (1.732051, 1.778002, 1.825742),
    "wendland_c2": (1.620185, 1.897367, 1.936492),
    "wendland_c4": (1.936492, 2.171239, 2.207940),
}

UNIT_BALL_VOLUME = (2.0, math.pi, 4.0 * math.pi / 3.0)


def support_over_h(kernel: str, dimension: int) -> float:
    """gamma_K: the kernel support radius in units of h."""
    return SUPPORT_OVER_H[kernel][dimension - 1]


def eta_from_neighbours(kernel: str, dimension: int, neighbours: float) -> float:
    """eta such that N = V_D (gamma_K eta)^D neighbours lie in the support (SWIFT's convention)."""
    return (neighbours / UNIT_BALL_VOLUME[dimension - 1]) ** (1.0 / dimension) / support_over_h(kernel, dimension)
