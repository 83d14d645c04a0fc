"""The seed's hydrostatic square as a hand-written HDF5 run file, for the tests that drive the solver without
the pipeline (tests/app, tests/reliability): a rho 4 square in rho 1 gas at P = 2.5, gamma 5/3, n x n particles
on a jittered lattice in the unit box (Saitoh & Makino 2013, ApJ 768, 44, sec. 4.2).

Layouts: "ours" (the run-file contract: h, Z, material ids and two materials), "minimal" (only what the solver
requires, one material: the solver's defaults fill the rest) and "swift" (exactly as SWIFT's
examples/HydroTests/SquareTest_2D/makeIC*.py write it: float32 fields, (N, 1) columns, a 3D box).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

GAMMA = 5.0 / 3.0
PRESSURE = 2.5


def square_run_file(path: Path, n: int = 16, jitter: float = 0.01, layout: str = "ours", seed: int = 1,
                    periodic: bool = True, end_time: float = 0.1, output_interval: float = 0.05) -> Path:
    """Writes the square at n x n, each particle displaced by jitter * dx * U(-1, 1) per axis (seeded), in one
    of the layouts; `periodic`, end_time and output_interval go to the file (swift: neither)."""
    if layout not in ("ours", "minimal", "swift"):
        raise ValueError(f"layout {layout!r}: expected ours, minimal or swift")
    dx = 1.0 / n
    centres = (np.arange(n) + 0.5) * dx
    x, y = (axis.ravel() for axis in np.meshgrid(centres, centres, indexing="ij"))
    dense = (np.abs(x - 0.5) <= 0.25) & (np.abs(y - 0.5) <= 0.25)
    rng = np.random.default_rng(seed)
    x = (x + jitter * dx * rng.uniform(-1, 1, x.size)) % 1.0
    y = (y + jitter * dx * rng.uniform(-1, 1, y.size)) % 1.0
    rho = np.where(dense, 4.0, 1.0)
    count = x.size
    position = np.column_stack([x, y, np.zeros(count)])
    energy = PRESSURE / ((GAMMA - 1) * rho)
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs["Dimension"] = 2
        header.attrs["NumPart_Total"] = [count, 0, 0, 0, 0, 0]
        header.attrs["Time"] = 0.0
        part = f.create_group("PartType0")
        if layout == "swift":
            header.attrs["BoxSize"] = [1.0, 1.0, 0.2]
            header.attrs["NumPart_Total_HighWord"] = [0, 0, 0, 0, 0, 0]
            header.attrs["Flag_Entropy_ICs"] = [0, 0, 0, 0, 0, 0]
            part.create_dataset("Coordinates", data=position, dtype="d")
            part.create_dataset("Velocities", data=np.zeros((count, 3)), dtype="f")
            part.create_dataset("Masses", data=(rho * dx * dx).reshape(count, 1), dtype="f")
            part.create_dataset("SmoothingLength", data=np.full((count, 1), dx), dtype="f")
            part.create_dataset("InternalEnergy", data=energy.reshape(count, 1), dtype="f")
            part.create_dataset("ParticleIDs", data=np.arange(1, count + 1).reshape(count, 1), dtype="L")
            return path
        header.attrs["BoxSize"] = [1.0, 1.0, 1.0]
        header.attrs["Periodic"] = [1, 1, 1] if periodic else [0, 0, 0]
        part["Coordinates"] = position
        part["Velocities"] = np.zeros((count, 3))
        part["Masses"] = rho * dx * dx
        part["InternalEnergy"] = energy
        part["ParticleIDs"] = np.arange(1, count + 1, dtype=np.int64)
        materials = f.create_group("Materials")
        if layout == "ours":
            part["SmoothingLength"] = np.full(count, 1.2348 * dx)
            part["PseudoMass"] = np.full(count, dx * dx)
            part["MaterialIDs"] = dense.astype(np.int32)
        for k, name in enumerate(["ambient", "dense"] if layout == "ours" else ["gas"]):
            material = materials.create_group(str(k))
            material.attrs["name"] = name
            material.attrs["eos"] = "ideal_gas"
            material.attrs["gamma"] = GAMMA
        parameters = f.create_group("Parameters")
        parameters.attrs["end_time"] = end_time
        parameters.attrs["output_interval"] = output_interval
    return path
