"""What the pipeline knows of a scene beyond its file, keyed by the scene's name: the metrics its
[reference] scores it by, the exact density drawn beside 1D frames, and what `--n` sets."""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..particles import Particles
from . import kh, sod, square

MetricsWriter = Callable[[Path, Particles], list[dict]]  # (run folder, initial particles) -> metrics.csv rows
ExactDensity = Callable[[np.ndarray, float], np.ndarray]  # rho_exact(x, t)


def per_unit_length(n: int) -> dict:
    """--n N: N particles per unit length (N per side of a unit box)."""
    return {"resolution.particles_per_unit_length": n}


@dataclass(frozen=True)
class SceneAnalysis:
    """How runs of one scene are scored."""

    metric_names: tuple[str, ...]
    write_metrics: MetricsWriter
    exact_density: ExactDensity | None = None
    resolution_overrides: Callable[[int], dict] = per_unit_length  # --n N -> scene overrides


def square_metrics(run_dir: str | os.PathLike, particles: Particles) -> list[dict]:
    """Square metrics in the frame moving with the initial bulk velocity (momentum is conserved)."""
    bulk = np.average(particles.velocity[:, :2], axis=0, weights=particles.mass)
    return square.write_metrics_csv(run_dir, bulk_velocity=(float(bulk[0]), float(bulk[1])))


def sod_metrics(run_dir: str | os.PathLike, particles: Particles) -> list[dict]:
    """L1(rho) against the exact Riemann solution, per frame."""
    return sod.write_metrics_csv(run_dir)


def sod_resolution(n_left: int) -> dict:
    """--n N: N particles in the left state [0, 0.5) (the n of docs/method.md's Sod L1 values)."""
    return {"resolution.spacing": sod.INTERFACE / n_left}


def kh_metrics(run_dir: str | os.PathLike, particles: Particles) -> list[dict]:
    """The McNally mode amplitude, per frame."""
    return kh.write_metrics_csv(run_dir)


SCENE_ANALYSES: dict[str, SceneAnalysis] = {
    "hydrostatic_square": SceneAnalysis(square.METRIC_NAMES, square_metrics),
    "sod_1d": SceneAnalysis(("l1_density",), sod_metrics, sod.exact_density, sod_resolution),
    "kelvin_helmholtz": SceneAnalysis(("mode_amplitude",), kh_metrics),
}


def no_metrics(run_dir: str | os.PathLike, particles: Particles) -> list[dict]:
    """Scenes without metrics: frames and charts only."""
    return []


UNSCORED = SceneAnalysis((), no_metrics)


def analysis_for(scene_name: str) -> SceneAnalysis:
    """The scene's entry of SCENE_ANALYSES, or UNSCORED."""
    return SCENE_ANALYSES.get(scene_name, UNSCORED)
