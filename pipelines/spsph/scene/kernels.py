"""Kernel constants the builder needs: the support radius over h (the solver's, spsph-solver --describe), and
the eta <-> neighbour-count relation."""

from __future__ import annotations

import math

from ..solver import solver_description

UNIT_BALL_VOLUME = (2.0, math.pi, 4.0 * math.pi / 3.0)


def kernel_names() -> tuple[str, ...]:
    """The solver's kernels."""
    return solver_description().kernel_names


def support_over_h(kernel: str, dimension: int) -> float:
    """gamma_K: the kernel support radius in units of h (H = gamma_K h, as the solver declares it)."""
    return solver_description().support_over_h[kernel][dimension - 1]


def eta_from_neighbours(kernel: str, dimension: int, neighbours: float) -> float:
    """eta such that N = V_D (gamma_K eta)^D neighbours lie in the support (SWIFT's convention)."""
    return (neighbours / UNIT_BALL_VOLUME[dimension - 1]) ** (1.0 / dimension) / support_over_h(kernel, dimension)
