"""Tiny run files for the reliability tests: a periodic 2D box of gas with a dense square (a few hundred
particles, so that every solver run takes well under a second)."""

from __future__ import annotations

import json
import os
import subprocess
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import h5py
import numpy as np

SOLVER = os.environ.get("SPSPH_SOLVER", "")
GAMMA = 5.0 / 3.0


def square_run_file(path: Path, n: int = 16, jitter: float = 0.05, periodic: bool = True,
                    end_time: float = 0.05, output_interval: float = 0.01) -> Path:
    """The hydrostatic square (METHOD.md section 3) at n x n in our layout, with a seeded jitter."""
    dx = 1.0 / n
    centres = (np.arange(n) + 0.5) * dx
    x, y = (a.ravel() for a in np.meshgrid(centres, centres, indexing="ij"))
    dense = (np.abs(x - 0.5) <= 0.25) & (np.abs(y - 0.5) <= 0.25)
    rng = np.random.default_rng(7)
    x = x + jitter * dx * rng.uniform(-1, 1, x.size)
    y = y + jitter * dx * rng.uniform(-1, 1, y.size)
    rho = np.where(dense, 4.0, 1.0)
    count = x.size
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs["Dimension"] = 2
        header.attrs["BoxSize"] = [1.0, 1.0, 1.0]
        header.attrs["NumPart_Total"] = [count, 0, 0, 0, 0, 0]
        header.attrs["Periodic"] = [1, 1, 1] if periodic else [0, 0, 0]
        part = f.create_group("PartType0")
        part["Coordinates"] = np.column_stack([x, y, np.zeros(count)])
        part["Velocities"] = np.zeros((count, 3))
        part["Masses"] = rho * dx * dx
        part["InternalEnergy"] = 2.5 / ((GAMMA - 1) * rho)
        part["ParticleIDs"] = np.arange(1, count + 1, dtype=np.int64)
        material = f.create_group("Materials").create_group("0")
        material.attrs["name"] = "gas"
        material.attrs["eos"] = "ideal_gas"
        material.attrs["gamma"] = GAMMA
        params = f.create_group("Parameters")
        params.attrs["end_time"] = end_time
        params.attrs["output_interval"] = output_interval
    return path


def run_solver(*args: str, timeout: float = 300, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([SOLVER, "--quiet", *args], capture_output=True, text=True, timeout=timeout, **kwargs)


def assert_nothing_looks_complete(out: Path) -> None:
    """After a failed run: no temporary file is left, the .pvd (if any) is valid XML and lists only complete
    frames that exist, and run.json (if any) does not say the run completed."""
    if not out.exists():
        return
    names = sorted(p.name for p in out.iterdir())
    assert not [n for n in names if ".tmp" in n], f"temporary files left behind: {names}"
    pvd = out / "particles.pvd"
    listed = []
    if pvd.exists():
        listed = [d.get("file") for d in ElementTree.parse(pvd).getroot().iter("DataSet")]
        for name in listed:
            frame = out / name
            assert frame.exists(), f"{name} is listed in particles.pvd but missing"
            assert frame.read_bytes().rstrip().endswith(b"</VTKFile>"), f"{name} is truncated"
    frames = [n for n in names if n.startswith("particles_") and n.endswith(".vtu")]
    assert sorted(frames) == sorted(listed), f"frames {frames} are not exactly those of the .pvd {listed}"
    run_json = out / "run.json"
    if run_json.exists():
        assert json.loads(run_json.read_text())["outcome"] != "completed"


def checkpoint_arrays(path: Path) -> dict:
    """Every dataset of an HDF5 file, by name."""
    arrays = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda name, obj: arrays.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
    return arrays
