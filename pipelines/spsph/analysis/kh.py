"""The Kelvin-Helmholtz test of McNally, Lyra & Passy (2012, ApJS 201, 18): the growth of the seeded mode
(McNally, Lyra & Passy 2012, ApJS 201, 18; as in SWIFT's KelvinHelmholtzGrowthRate_2D). The initial conditions are
the shipped scene pipelines/scenes/kelvin_helmholtz.toml.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from .. import frames
from . import write_rows_csv

METRICS_NAME = "metrics.csv"


def mode_amplitude(position: np.ndarray, velocity: np.ndarray, mass: np.ndarray, density: np.ndarray) -> float:
    """M = 2 sqrt((s/d)^2 + (c/d)^2) with V = m/rho (McNally et al. 2012, sec. 3.2 mode amplitude)."""
    x, y = position[:, 0], position[:, 1]
    volume = mass / density
    weight = np.where(y < 0.5, np.exp(-4.0 * np.pi * np.abs(y - 0.25)),
                      np.exp(-4.0 * np.pi * np.abs((1.0 - y) - 0.25)))
    s = np.sum(velocity[:, 1] * volume * np.sin(4.0 * np.pi * x) * weight)
    c = np.sum(velocity[:, 1] * volume * np.cos(4.0 * np.pi * x) * weight)
    d = np.sum(volume * weight)
    return float(2.0 * np.hypot(s / d, c / d))


def metrics_table(run_dir: str | os.PathLike) -> list[dict]:
    """time and mode_amplitude for every frame of a kelvin_helmholtz run."""
    return [{"time": time, "mode_amplitude": mode_amplitude(frame["position"], frame["velocity"], frame["mass"],
                                                            frame["density"])}
            for time, frame in frames.iter_frames(run_dir)]


def write_metrics_csv(run_dir: str | os.PathLike) -> list[dict]:
    """Writes <run_dir>/metrics.csv atomically and returns its rows."""
    rows = metrics_table(run_dir)
    write_rows_csv(Path(run_dir) / METRICS_NAME, rows)
    return rows
