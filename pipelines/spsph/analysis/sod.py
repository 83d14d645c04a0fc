"""The Sod shock tube of the shipped scene sod_1d, its L1 density error and its order of convergence
(Toro 2009, Table 4.3; docs/method.md, reference values).

The periodic box [0, 2) holds the left state in [0, 0.5) and [1.5, 2) and the right state in
[0.5, 1.5): two Riemann problems, mirror images about x = 1. Their waves first meet when the two
shocks collide at x = 1, t = 0.5 / 1.75216 = 0.285; until then the exact solution on [0, 1] is that of
the single problem at x = 0.5, and on [1, 2) its mirror image.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .. import frames
from . import riemann, write_rows_csv

LEFT_STATE: riemann.State = (1.0, 0.0, 1.0)  # (rho, v, P)
RIGHT_STATE: riemann.State = (0.125, 0.0, 0.1)
GAMMA = 1.4
INTERFACE = 0.5
MIRROR = 1.0  # the box [0, 2) is symmetric about x = 1
METRICS_NAME = "metrics.csv"


def exact_solution(x: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rho, v, P) of the periodic double shock tube at positions x in [0, 2) and time t >= 0."""
    x = np.asarray(x, dtype=float)
    mirrored = x > MIRROR
    distance = np.where(mirrored, 2.0 * MIRROR - x, x)  # the problem at 1.5 is that at 0.5 reflected
    if t == 0.0:
        left = distance < INTERFACE
        density = np.where(left, LEFT_STATE[0], RIGHT_STATE[0])
        velocity = np.zeros_like(x)
        pressure = np.where(left, LEFT_STATE[2], RIGHT_STATE[2])
    else:
        density, velocity, pressure = riemann.sample(distance, t, LEFT_STATE, RIGHT_STATE, INTERFACE, GAMMA)
    return density, np.where(mirrored, -velocity, velocity), pressure


def exact_density(x: np.ndarray, t: float) -> np.ndarray:
    """rho of the exact solution (for plots)."""
    return exact_solution(x, t)[0]


def l1_density(frame: frames.Frame, t: float) -> float:
    """Mean over particles with 0 <= x <= 1 of |rho_i - rho_exact(x_i, t)|."""
    x = frame["position"][:, 0]
    inside = (x >= 0.0) & (x <= 1.0)
    if not np.any(inside):
        raise ValueError("l1_density: no particle lies in 0 <= x <= 1")
    return float(np.mean(np.abs(frame["density"][inside] - exact_density(x[inside], t))))


def metrics_table(run_dir: str | os.PathLike) -> list[dict]:
    """time and l1_density for every frame of a sod_1d run."""
    return [{"time": time, "l1_density": l1_density(frame, time)} for time, frame in frames.iter_frames(run_dir)]


def write_metrics_csv(run_dir: str | os.PathLike) -> list[dict]:
    """Writes <run_dir>/metrics.csv atomically and returns its rows."""
    rows = metrics_table(run_dir)
    write_rows_csv(Path(run_dir) / METRICS_NAME, rows)
    return rows


def convergence_order(resolutions: Sequence[float], errors: Sequence[float]) -> float:
    """p of the least-squares fit log L1 = c - p log n (first order: p = 1)."""
    if len(resolutions) < 2 or len(resolutions) != len(errors):
        raise ValueError(f"convergence_order: expected two or more (n, L1) pairs, got {len(resolutions)} n "
                         f"and {len(errors)} L1")
    slope, _ = np.polyfit(np.log(resolutions), np.log(errors), 1)
    return float(-slope)
