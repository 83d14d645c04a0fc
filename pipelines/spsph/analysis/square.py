"""Metrics of the hydrostatic square (Saitoh & Makino 2013, sec. 4.2; docs/method.md, reference values).

The box is the periodic [-0.5, 0.5)^2; the dense material (material_id 1) starts in |x|, |y| <= 0.25 at
the same pressure as the ambient gas, so in the exact solution nothing moves. Positions are first
moved back by the known bulk velocity times t and wrapped into the box, so that a Galilean-boosted
run is scored like a resting one.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .. import frames
from . import write_rows_csv

BOX_LOWER = np.array([-0.5, -0.5])
BOX_SIZE = np.array([1.0, 1.0])
SQUARE_HALF_WIDTH = 0.25
DENSE_MATERIAL = 1
CORNER_BOX_WIDTH = 0.05  # the four boxes [0.2, 0.25]^2 and mirror images at the square's inner corners
CENTRAL_BOX_HALF_WIDTH = 0.1  # the 0.2 x 0.2 box that sets the reference number density
METRICS_NAME = "metrics.csv"
METRIC_NAMES = ("pressure_scatter", "fraction_inside", "corner_fill", "isoperimetric_quotient",
                "kinetic_energy")


def drift_corrected_positions(position: np.ndarray, time: float,
                              bulk_velocity: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """(N, 2) positions x - v_bulk t, wrapped periodically into [-0.5, 0.5)^2."""
    xy = np.asarray(position, dtype=float)[:, :2] - np.asarray(bulk_velocity, dtype=float) * time
    return BOX_LOWER + np.mod(xy - BOX_LOWER, BOX_SIZE)


def pressure_scatter(pressure: np.ndarray) -> float:
    """sigma_P / mean(P) over all particles (0 in hydrostatic equilibrium)."""
    return float(np.std(pressure) / np.mean(pressure))


def fraction_inside(xy: np.ndarray, dense: np.ndarray) -> float:
    """Fraction of the dense particles still inside the initial square |x|, |y| <= 0.25."""
    inside = np.all(np.abs(xy[dense]) <= SQUARE_HALF_WIDTH, axis=1)
    return float(np.mean(inside))


def corner_density_ratio(xy: np.ndarray, dense: np.ndarray) -> float:
    """Dense particles in the four corner boxes / (4 x 0.05^2 x their number density in the central box).

    1 for an undisturbed lattice; NaN when the central box holds no dense particle.
    """
    ax, ay = np.abs(xy[dense, 0]), np.abs(xy[dense, 1])
    inner = SQUARE_HALF_WIDTH - CORNER_BOX_WIDTH
    in_corners = np.count_nonzero((ax >= inner) & (ax <= SQUARE_HALF_WIDTH) &
                                  (ay >= inner) & (ay <= SQUARE_HALF_WIDTH))
    in_centre = np.count_nonzero((ax <= CENTRAL_BOX_HALF_WIDTH) & (ay <= CENTRAL_BOX_HALF_WIDTH))
    if in_centre == 0:
        return float("nan")
    central_number_density = in_centre / (2.0 * CENTRAL_BOX_HALF_WIDTH) ** 2
    return float(in_corners / (4.0 * CORNER_BOX_WIDTH ** 2 * central_number_density))


def isoperimetric_quotient(xy: np.ndarray, dense: np.ndarray, spacing: float | None = None) -> float:
    """4 pi A / L^2 of the outline of the dense material (pi/4 = 0.785 for a square, 1 for a disc).

    The dense fraction is deposited on a periodic grid of the particle spacing (cloud in cell),
    smoothed with a Gaussian of one spacing, and its 0.5 contour measured (holes subtract from A).
    The smoothing removes the lattice staircase along curved outlines but rounds sharp corners by
    about one spacing: an exact square of 64^2-lattice particles reads 0.83, of 128^2 reads 0.81.
    NaN when there is no dense material.
    """
    if spacing is None:
        spacing = float(np.sqrt(np.prod(BOX_SIZE) / len(xy)))
    cells = np.maximum(np.rint(BOX_SIZE / spacing).astype(int), 4)
    kernel = _gaussian_filter(cells, spacing)
    total = _convolve(_cloud_in_cell(xy, np.ones(len(xy)), cells), kernel)
    dense_fraction = _convolve(_cloud_in_cell(xy, dense.astype(float), cells), kernel) / np.maximum(total, 1e-12)
    centres = [BOX_LOWER[a] + (np.arange(cells[a]) + 0.5) * BOX_SIZE[a] / cells[a] for a in range(2)]
    contours = Figure().add_subplot().contourf(centres[0], centres[1], dense_fraction.T, levels=[0.5, 1.5])
    area, length = 0.0, 0.0
    for path in contours.collections[0].get_paths():
        for polygon in path.to_polygons(closed_only=True):
            x, y = polygon[:, 0], polygon[:, 1]
            area += 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))  # shoelace; holes wind the other way
            length += float(np.sum(np.hypot(np.diff(x), np.diff(y))))
    return 4.0 * np.pi * abs(area) / length ** 2 if length > 0.0 else float("nan")


def kinetic_energy(mass: np.ndarray, velocity: np.ndarray,
                   bulk_velocity: tuple[float, float] = (0.0, 0.0)) -> float:
    """sum_i m_i |v_i - v_bulk|^2 / 2: the kinetic energy in the frame moving with the bulk flow."""
    relative = np.asarray(velocity, dtype=float)[:, :2] - np.asarray(bulk_velocity, dtype=float)
    return float(0.5 * np.sum(mass * np.sum(relative ** 2, axis=1)))


def frame_metrics(frame: frames.Frame, time: float, bulk_velocity: tuple[float, float] = (0.0, 0.0)) -> dict:
    """The metrics of one frame; corner_fill is the raw corner_density_ratio (not yet normalised)."""
    xy = drift_corrected_positions(frame["position"], time, bulk_velocity)
    dense = np.rint(frame["material_id"]).astype(int) == DENSE_MATERIAL
    return {
        "time": time,
        "pressure_scatter": pressure_scatter(frame["pressure"]),
        "fraction_inside": fraction_inside(xy, dense),
        "corner_fill": corner_density_ratio(xy, dense),
        "isoperimetric_quotient": isoperimetric_quotient(xy, dense),
        "kinetic_energy": kinetic_energy(frame["mass"], frame["velocity"], bulk_velocity),
    }


def metrics_table(run_dir: str | os.PathLike, bulk_velocity: tuple[float, float] = (0.0, 0.0)) -> list[dict]:
    """frame_metrics of every frame, with corner_fill divided by its value in the first frame."""
    rows = [frame_metrics(frame, time, bulk_velocity) for time, frame in frames.iter_frames(run_dir)]
    initial_corner_ratio = rows[0]["corner_fill"]
    for row in rows:
        row["corner_fill"] /= initial_corner_ratio
    return rows


def write_metrics_csv(run_dir: str | os.PathLike, bulk_velocity: tuple[float, float] = (0.0, 0.0)) -> list[dict]:
    """Writes <run_dir>/metrics.csv (time and METRIC_NAMES) atomically and returns its rows."""
    rows = metrics_table(run_dir, bulk_velocity)
    write_rows_csv(Path(run_dir) / METRICS_NAME, rows)
    return rows


def _cloud_in_cell(xy: np.ndarray, weight: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Bilinear deposit of `weight` onto a periodic grid of cell-centred nodes."""
    grid = np.zeros(tuple(cells))
    scaled = (xy - BOX_LOWER) / BOX_SIZE * cells - 0.5
    lower = np.floor(scaled).astype(int)
    offset = scaled - lower
    for shift_x, weight_x in ((0, 1.0 - offset[:, 0]), (1, offset[:, 0])):
        for shift_y, weight_y in ((0, 1.0 - offset[:, 1]), (1, offset[:, 1])):
            np.add.at(grid, ((lower[:, 0] + shift_x) % cells[0], (lower[:, 1] + shift_y) % cells[1]),
                      weight * weight_x * weight_y)
    return grid


def _convolve(grid: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Periodic convolution of `grid` with a filter given by its Fourier transform."""
    return np.real(np.fft.ifft2(np.fft.fft2(grid) * kernel))


def _gaussian_filter(cells: np.ndarray, sigma: float) -> np.ndarray:
    """Fourier transform of a periodic Gaussian of standard deviation sigma on the grid."""
    kx = np.fft.fftfreq(cells[0], d=BOX_SIZE[0] / cells[0])
    ky = np.fft.fftfreq(cells[1], d=BOX_SIZE[1] / cells[1])
    return np.exp(-2.0 * np.pi ** 2 * sigma ** 2 * (kx[:, None] ** 2 + ky[None, :] ** 2))
