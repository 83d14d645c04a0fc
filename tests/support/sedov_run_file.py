"""The 2D Sedov blast as SWIFT's examples/HydroTests/SedovBlast_2D sets it up, written as a SWIFT-layout HDF5
run file: an n x n square lattice in the periodic unit box with a particle at its centre (0.5, 0.5), rho 1,
P 1e-6 (gamma 5/3), and the energy E shared by the `inject` particles nearest the centre. Issue 25's benchmark
case (128^2, E = 1 in 21 particles, to t = 0.05); the tests use it smaller."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

GAMMA = 5.0 / 3.0
COLD_PRESSURE = 1e-6
XI0 = 1.15379  # Sedov-Taylor, 2D, gamma 5/3 (Sedov 1959; docs/method.md, reference values)


def sedov_run_file(path: Path, n: int = 128, inject: int = 21, energy: float = 1.0) -> Path:
    """Writes the blast at n x n to `path` (the solver's defaults fill what SWIFT's files leave out)."""
    dx = 1.0 / n
    centres = np.arange(n) * dx  # n even: 0.5 is a lattice point
    x, y = (axis.ravel() for axis in np.meshgrid(centres, centres, indexing="ij"))
    count = x.size
    order = np.argsort(np.hypot(x - 0.5, y - 0.5), kind="stable")
    mass = np.full(count, dx * dx)
    u = np.full(count, COLD_PRESSURE / (GAMMA - 1.0))
    u[order[:inject]] = energy / (inject * mass[0])
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs["Dimension"] = 2
        header.attrs["BoxSize"] = [1.0, 1.0, 1.0]
        header.attrs["NumPart_Total"] = [count, 0, 0, 0, 0, 0]
        header.attrs["NumPart_Total_HighWord"] = [0, 0, 0, 0, 0, 0]
        header.attrs["Flag_Entropy_ICs"] = [0, 0, 0, 0, 0, 0]
        header.attrs["Time"] = 0.0
        part = f.create_group("PartType0")
        part["Coordinates"] = np.column_stack([x, y, np.zeros(count)])
        part["Velocities"] = np.zeros((count, 3))
        part["Masses"] = mass
        part["SmoothingLength"] = np.full(count, 1.2348 * dx)
        part["InternalEnergy"] = u
        part["ParticleIDs"] = np.arange(1, count + 1, dtype=np.uint64)
    return path


def shock_radius(position: np.ndarray, density: np.ndarray, bins: int = 160, reach: float = 0.4) -> float:
    """The shock's radius: where the azimuthally averaged density (radial bins of reach / bins) falls, on the
    outer flank of its peak, through half-way between the peak and the ambient density 1 (linear between bins).
    The peak itself sits behind the front by about a smoothing length; the flank's midpoint is where the
    smoothed jump is centred."""
    r = np.hypot(position[:, 0] - 0.5, position[:, 1] - 0.5)
    edges = np.linspace(0.0, reach, bins + 1)
    centre = 0.5 * (edges[1:] + edges[:-1])
    index = np.digitize(r, edges) - 1
    inside = (index >= 0) & (index < bins)
    sums = np.bincount(index[inside], weights=density[inside], minlength=bins)
    counts = np.bincount(index[inside], minlength=bins)
    profile = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
    k = int(np.nanargmax(profile))
    half = 0.5 * (1.0 + profile[k])
    j = k
    while j + 1 < bins and profile[j + 1] > half:
        j += 1
    if j + 1 >= bins:
        return float("nan")
    return float(centre[j] + (centre[j + 1] - centre[j]) * (profile[j] - half) / (profile[j] - profile[j + 1]))


def sedov_taylor_radius(time: float, energy: float = 1.0, density: float = 1.0) -> float:
    """R = xi0 (E t^2 / rho)^(1/4) in 2D (Sedov 1959)."""
    return XI0 * (energy * time * time / density) ** 0.25
