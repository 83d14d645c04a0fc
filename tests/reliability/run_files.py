"""Tiny run files for the reliability tests: a periodic 2D box of gas with a dense square (a few hundred
particles, so that every solver run takes well under a second)."""

from __future__ import annotations

import json
import os
import subprocess
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import h5py
from square_run_file import square_run_file as shared_square_run_file

SOLVER = os.environ.get("SPSPH_SOLVER", "")


def square_run_file(path: Path, n: int = 16, jitter: float = 0.05, periodic: bool = True,
                    end_time: float = 0.05, output_interval: float = 0.01) -> Path:
    """The hydrostatic square at n x n with what the solver requires alone and a seeded jitter (tests/support)."""
    return shared_square_run_file(path, n=n, jitter=jitter, layout="minimal", seed=7, periodic=periodic,
                                  end_time=end_time, output_interval=output_interval)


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
