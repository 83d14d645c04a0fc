"""Individual time steps (time_steps = individual) end to end, on the 2D Sedov blast in SWIFT's layout
(tests/support/sedov_run_file.py): the same bits for any thread count and across restarts (a checkpoint of a
block's end, and one that SIGTERM writes within a block), conservation, and what they save against a global
step."""

from __future__ import annotations

import csv
import json
import signal
import subprocess
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from run_files import SOLVER, checkpoint_arrays
from sedov_run_file import sedov_run_file, sedov_taylor_radius, shock_radius

# 64 x 64 to t = 0.05 (a third of a second per run); SWIFT's Sedov parameters (issue 25's benchmark).
COMMON = ["--end-time", "0.05", "--output-interval", "0.01", "--viscosity-alpha", "0.8", "--viscosity-switch",
          "none", "--quiet"]


@pytest.fixture(scope="module")
def blast(tmp_path_factory) -> Path:
    return sedov_run_file(tmp_path_factory.mktemp("ic") / "sedov.h5", n=64, inject=9)


def run(run_file: Path, out: Path, *arguments: str) -> Path:
    result = subprocess.run([SOLVER, str(run_file), "--output", str(out), *COMMON, *arguments],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    return out


def final_checkpoint(out: Path) -> Path:
    return sorted(out.glob("checkpoint_*.h5"))[-1]


def assert_identical(out: Path, ref: Path) -> None:
    expected, got = checkpoint_arrays(final_checkpoint(ref)), checkpoint_arrays(final_checkpoint(out))
    assert expected.keys() == got.keys()
    for name, value in expected.items():
        assert np.array_equal(value, got[name]), f"{name} differs"
    assert (out / "diagnostics.csv").read_text() == (ref / "diagnostics.csv").read_text()


def energy_and_momentum(out: Path) -> tuple[float, float, float]:
    """Relative change of the total energy from the first diagnostics row to the last (both synchronised
    states), the largest |total momentum| component at the end, and sum m |v| for scale."""
    rows = list(csv.DictReader((out / "diagnostics.csv").open()))
    first, last = float(rows[0]["total_energy"]), float(rows[-1]["total_energy"])
    with h5py.File(final_checkpoint(out), "r") as f:
        m = f["PartType0/Masses"][()]
        v = f["PartType0/Velocities"][()]
    return (last - first) / first, float(np.abs((m[:, None] * v).sum(axis=0)).max()), float(
        (m * np.linalg.norm(v, axis=1)).sum())


def radius(out: Path) -> float:
    with h5py.File(final_checkpoint(out), "r") as f:
        return shock_radius(f["PartType0/Coordinates"][()], f["Checkpoint/density"][()])


@pytest.fixture(scope="module")
def individual(blast, tmp_path_factory) -> Path:
    return run(blast, tmp_path_factory.mktemp("individual") / "out", "--time-steps", "individual", "--threads",
               "2", "--checkpoint-interval", "0.02")


@pytest.fixture(scope="module")
def global_step(blast, tmp_path_factory) -> Path:
    return run(blast, tmp_path_factory.mktemp("global") / "out", "--time-steps", "global", "--threads", "2")


def test_the_same_bits_for_one_thread_and_two(blast, individual, tmp_path) -> None:
    one = run(blast, tmp_path / "one", "--time-steps", "individual", "--threads", "1", "--checkpoint-interval",
              "0.02")
    assert_identical(one, individual)


def test_a_restart_from_a_blocks_end_is_bit_identical(blast, individual, tmp_path) -> None:
    # Checkpoints at t = 0.02 and 0.04 are written at frames, where a block of individual steps ends.
    first = sorted(individual.glob("checkpoint_*.h5"))[0]
    with h5py.File(first, "r") as f:
        assert abs(float(f["Header"].attrs["Time"]) - 0.02) < 1e-12
        assert int(f["Checkpoint"].attrs["in_block"]) == 0
    resumed = tmp_path / "resumed_from_first"
    subprocess.run(["cp", "-r", str(individual), str(resumed)], check=True)
    for later in sorted(resumed.glob("checkpoint_*.h5"))[1:]:
        later.unlink()
    run(first, resumed, "--restart", "--time-steps", "individual", "--threads", "2", "--checkpoint-interval",
        "0.02")
    assert_identical(resumed, individual)


# Frames every 0.05 (one block for the whole run) so that a signal lands within a block.
ONE_BLOCK = ["--time-steps", "individual", "--threads", "2", "--output-interval", "0.05"]


@pytest.fixture(scope="module")
def terminated(blast, tmp_path_factory) -> Path:
    """A run stopped by SIGTERM within its block: its folder, with the checkpoint the signal wrote."""
    out = tmp_path_factory.mktemp("terminated") / "out"
    # A run that ends before the signal is sent (the watcher descheduled on a loaded machine) proves nothing:
    # it is started again, up to 5 times, waiting a little less each time.
    for attempt in range(5):
        subprocess.run(["rm", "-rf", str(out)], check=True)
        process = subprocess.Popen([SOLVER, str(blast), "--output", str(out), *COMMON, *ONE_BLOCK],
                                   stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 60
        while not (out / "diagnostics.csv").exists() and process.poll() is None and time.time() < deadline:
            time.sleep(0.002)
        time.sleep(0.05 / (attempt + 1))
        if process.poll() is None:
            break
        process.communicate(timeout=60)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == 5, stderr
    with h5py.File(final_checkpoint(out), "r") as f:
        assert int(f["Checkpoint"].attrs["in_block"]) == 1, "the signal landed within the block"
    return out


def test_sigterm_within_a_block_checkpoints_it_and_the_restart_is_bit_identical(blast, terminated,
                                                                                tmp_path) -> None:
    ref = run(blast, tmp_path / "ref", *ONE_BLOCK)
    out = tmp_path / "resumed"
    subprocess.run(["cp", "-r", str(terminated), str(out)], check=True)
    run(final_checkpoint(out), out, "--restart", *ONE_BLOCK)
    assert_identical(out, ref)


def test_a_global_run_refuses_a_checkpoint_within_a_block(terminated) -> None:
    # Continuing a block's half steps with one global step would silently mix the two integrators.
    result = subprocess.run([SOLVER, str(final_checkpoint(terminated)), "--restart", "--output",
                             str(terminated / "refused"), *COMMON, "--time-steps", "global"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stderr
    assert "within a block of individual time steps" in result.stderr


def test_energy_and_momentum_are_conserved(individual, global_step) -> None:
    energy, momentum, scale = energy_and_momentum(individual)
    # Measured +2.3e-3 at 64^2 (+2.8e-3 at 128^2, against -7.5e-4 and -3.9e-4 with a global step): individual
    # steps break the pairwise time symmetry of the energy exchange, an error first order in the CFL number
    # (+1.5e-3 at CFL 0.05). 4e-3 fails a doubling of it (docs/benchmarks.md, issue 25's goal of 1e-3 is missed).
    assert abs(energy) < 4e-3
    global_energy, global_momentum, _ = energy_and_momentum(global_step)
    assert abs(global_energy) < 1.5e-3  # measured -7.5e-4: the integrator's own error at this resolution
    # Momentum: an inactive neighbour takes its side of a pair's force at its own step, so individual steps
    # conserve momentum only to the step's error: 1.7e-7 of sum m |v| at 128^2 (SSPH; bench
    # individual_steps.py), 1e-16 here, where the 64^2 blast keeps the lattice's symmetry. A global step: round-off.
    assert momentum < 1e-6 * scale
    assert global_momentum < 1e-12 * scale


def test_the_shock_is_where_the_global_step_puts_it(individual, global_step) -> None:
    # The flank's midpoint (sedov_run_file.shock_radius), measured 0.2561 in both at 64^2 (Sedov-Taylor 0.2580:
    # -0.7 %, the resolution's smoothing). Within 0.3 % of each other: a tenth of a spacing (1/64 / 0.256 = 6 %).
    exact = sedov_taylor_radius(0.05)
    assert abs(radius(individual) / radius(global_step) - 1.0) < 3e-3
    assert abs(radius(individual) / exact - 1.0) < 0.015  # -0.72 % measured; 1.5 %: twice that


def test_fewer_updates_in_several_bins(individual, global_step) -> None:
    info = json.loads((individual / "run.json").read_text())
    reference = json.loads((global_step / "run.json").read_text())
    bins = {int(b): count for b, count in info["updates_per_bin_this_run"].items()}
    assert info["time_steps"] == "individual" and reference["time_steps"] == "global"
    assert len(bins) >= 5, bins  # 8 bins measured (0 to 7): the cold gas steps up to 128x longer
    assert sum(bins.values()) == info["particle_steps"]
    # Measured 137,319 updates against 798,720 (0.17): at most 0.3 of the global step's.
    assert info["particle_steps"] < 0.3 * reference["particle_steps"]
    assert info["wake_ups_this_run"] > 0  # the limiter woke particles as the shock reached them
    rows = list(csv.DictReader((individual / "diagnostics.csv").open()))
    active = [int(float(r["active"])) for r in rows]
    assert min(active) < 0.1 * max(active) and max(active) == 64 * 64
