"""Each way a run can go wrong is caught in the step it happens: non-finite values, h outside [h_min, h_max],
dt below its floor, a particle leaving an open box. The solver exits with 3, names the particle, the quantity
and the time, and leaves the last good frame and checkpoint intact (the checkpoint still restarts)."""

from __future__ import annotations

import json
import re
import shutil
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import h5py
import numpy as np
import pytest

from run_files import run_solver, square_run_file

EXIT_UNSTABLE = 3


def assert_last_good_outputs_intact(out: Path, failed_at: float, scratch: Path) -> None:
    """Frames: exactly those of the .pvd, complete, all before the failure; the last checkpoint restarts."""
    info = json.loads((out / "run.json").read_text())
    assert info["outcome"] == "unstable" and info["message"]
    datasets = list(ElementTree.parse(out / "particles.pvd").getroot().iter("DataSet"))
    assert [d.get("file") for d in datasets] == sorted(p.name for p in out.glob("particles_*.vtu"))
    assert datasets and float(datasets[-1].get("timestep")) < failed_at
    for d in datasets:
        assert (out / d.get("file")).read_bytes().rstrip().endswith(b"</VTKFile>")
    assert not list(out.glob("*.tmp*"))
    checkpoint = sorted(out.glob("checkpoint_*.h5"))[-1]
    with h5py.File(checkpoint, "r") as f:
        assert f["Header"].attrs["Time"] < failed_at
    # Restarting the last checkpoint with its own time as the end: it reads back whole and runs no step.
    check = run_solver(str(checkpoint), "--restart", "--output", str(scratch), "--end-time", "0")
    assert check.returncode == 0, check.stderr


def failure(stderr: str) -> tuple[int, str, float, int]:
    """The particle id, the text between it and ' at t = ', the time and the step of an instability message."""
    match = re.search(r"particle (\d+): (.*) at t = ([0-9.e+-]+) \(step (\d+)\)", stderr)
    assert match, f"the message does not name particle, quantity, time and step: {stderr}"
    return int(match[1]), match[2], float(match[3]), int(match[4])


def steps_done(out: Path) -> int:
    return int(np.genfromtxt(out / "diagnostics.csv", delimiter=",", names=True)["step"][-1])


@pytest.fixture
def open_box(tmp_path: Path) -> Path:
    """A square of gas in a box with open faces: it expands, so edge particles leave and their h grows."""
    return square_run_file(tmp_path / "open.h5", n=16, periodic=False, end_time=0.5, output_interval=0.01)


def test_a_particle_leaving_an_open_box(open_box: Path, tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = run_solver(str(open_box), "--output", str(out), "--checkpoint-interval", "0.02")
    assert result.returncode == EXIT_UNSTABLE, result.stderr
    particle, quantity, time, step = failure(result.stderr)
    assert "left the open box" in quantity and quantity.startswith("position[")
    # Within one step: the last step in the diagnostics is the one before the failing step.
    assert steps_done(out) == step - 1
    with h5py.File(open_box) as f:
        ids = f["PartType0/ParticleIDs"][()]
    assert particle in ids
    assert_last_good_outputs_intact(out, time, tmp_path / "check")


def test_smoothing_length_above_h_max(open_box: Path, tmp_path: Path) -> None:
    # h starts at 0.115 at the open edges and grows as the gas thins: 0.13 is crossed some steps in.
    out = tmp_path / "out"
    result = run_solver(str(open_box), "--output", str(out), "--checkpoint-interval", "0.01", "--h-max", "0.13")
    assert result.returncode == EXIT_UNSTABLE, result.stderr
    particle, quantity, time, step = failure(result.stderr)
    assert "smoothing length" in quantity and "h_max] = [1e-06, 0.13]" in quantity
    assert float(re.search(r"\(h = ([0-9.e+-]+)\)", quantity)[1]) > 0.13
    assert steps_done(out) == step - 1 and step > 1
    assert_last_good_outputs_intact(out, time, tmp_path / "check")


def first_run(tmp_path: Path) -> tuple[Path, Path]:
    """A good run to t = 0.02 with a checkpoint at its end; returns its folder and checkpoint."""
    out = tmp_path / "out"
    result = run_solver(str(square_run_file(tmp_path / "run.h5", n=16, end_time=0.02)), "--output", str(out))
    assert result.returncode == 0, result.stderr
    return out, sorted(out.glob("checkpoint_*.h5"))[-1]


def test_non_finite_pressure_is_caught_in_its_step(tmp_path: Path) -> None:
    out, checkpoint = first_run(tmp_path)
    edited = tmp_path / "hot.h5"
    shutil.copy(checkpoint, edited)
    with h5py.File(edited, "r+") as f:
        energy = f["PartType0/InternalEnergy"]
        density = f["Checkpoint/density"][()]
        hot = int(np.argmax(density))  # in the dense square: (gamma - 1) rho u overflows to inf
        values = energy[()]
        values[hot] = 1e308
        energy[...] = values
        step = int(f["Checkpoint"].attrs["step"])
    result = run_solver(str(edited), "--restart", "--output", str(out), "--end-time", "0.05")
    assert result.returncode == EXIT_UNSTABLE, result.stderr
    particle, quantity, time, failed_step = failure(result.stderr)
    assert "not finite" in quantity
    assert failed_step == step + 1, "caught in the first step after the overflow"
    assert_last_good_outputs_intact(out, time, tmp_path / "check")


def test_time_step_below_its_floor(tmp_path: Path) -> None:
    out, checkpoint = first_run(tmp_path)
    restart = tmp_path / "restart.h5"
    shutil.copy(checkpoint, restart)
    # The run's own dt is about 4e-3 here: a floor of 0.01 is crossed at the first step.
    result = run_solver(str(restart), "--restart", "--output", str(out), "--end-time", "0.05", "--dt-min", "0.01")
    assert result.returncode == EXIT_UNSTABLE, result.stderr
    particle, quantity, time, step = failure(result.stderr)
    assert "time step dt = " in quantity and "floor dt_min = 0.01" in quantity and "sound speed" in quantity
    assert step == steps_done(out) + 1
    assert_last_good_outputs_intact(out, 0.0200001, tmp_path / "check")
