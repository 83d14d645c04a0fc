"""Interrupted runs lose nothing: real solver processes killed with SIGKILL at seeded random moments, each
resumed with --restart from its last complete checkpoint, end bit-identical to an uninterrupted run at the
same thread count; SIGTERM writes a checkpoint and a valid .pvd before exiting with 5."""

from __future__ import annotations

import json
import random
import shutil
import signal
import subprocess
import time
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import numpy as np
import pytest

from run_files import SOLVER, checkpoint_arrays, run_solver, square_run_file

EXIT_INTERRUPTED = 5
# A 16 x 16 square (256 particles) to t = 0.25: a few hundred steps, about a second per run on one core.
# Frames every 0.01 and checkpoints every 0.02, so that a kill falls between checkpoints most of the time.
COMMON = ["--end-time", "0.25", "--output-interval", "0.01", "--checkpoint-interval", "0.02", "--threads", "2",
          "--diffusion-alpha", "0.1"]
# (method, number of SIGKILLs in its chain): 5 kills across the three methods.
KILL_CHAINS = [("ssph", 2), ("disph", 2), ("spsph", 1)]
SEED = 2026


def complete_checkpoints(out: Path) -> list[Path]:
    """Checkpoints that were renamed into place (a kill may leave a .tmp beside them), oldest first."""
    return sorted(p for p in out.glob("checkpoint_*.h5"))


@pytest.fixture(scope="module")
def run_file(tmp_path_factory) -> Path:
    return square_run_file(tmp_path_factory.mktemp("ic") / "run.h5", n=16, jitter=0.1)


def reference(run_file: Path, method: str, folder: Path) -> Path:
    out = folder / f"reference_{method}"
    result = run_solver(str(run_file), "--output", str(out), "--method", method, *COMMON)
    assert result.returncode == 0, result.stderr
    return out


def final_state_is_identical(out: Path, ref: Path) -> None:
    final = complete_checkpoints(ref)[-1]
    resumed = out / final.name
    assert resumed.exists(), f"{final.name} missing after the resumed runs: {sorted(p.name for p in out.iterdir())}"
    expected, got = checkpoint_arrays(final), checkpoint_arrays(resumed)
    assert expected.keys() == got.keys()
    for name, value in expected.items():
        assert np.array_equal(value, got[name]), f"{name} differs after the interrupted runs"
    # Every diagnostics row and the whole frame index, to the last digit.
    assert (out / "diagnostics.csv").read_text() == (ref / "diagnostics.csv").read_text()
    assert (out / "particles.pvd").read_text() == (ref / "particles.pvd").read_text()
    last_frame = sorted(ref.glob("particles_*.vtu"))[-1]
    assert (out / last_frame.name).read_bytes() == last_frame.read_bytes()
    assert json.loads((out / "run.json").read_text())["outcome"] == "completed"
    assert not list(out.glob("*.tmp*")), "temporary files left behind"


def start(arguments: list[str]) -> subprocess.Popen:
    return subprocess.Popen([SOLVER, "--quiet", *arguments], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True)


def kill_chain(run_file: Path, out: Path, method: str, kills: int, wall: float, rng: random.Random) -> int:
    """Runs to the end with up to `kills` SIGKILLs at random moments, each resumed from the last checkpoint;
    returns how many kills landed."""
    killed = 0
    arguments = [str(run_file), "--output", str(out), "--method", method, *COMMON]
    while True:
        process = start(arguments)
        if killed < kills:
            # A random moment: 1 to 3 checkpoints into this attempt (so that there is one to resume from),
            # then a random fraction of a checkpoint interval (about wall / 12).
            target = len(complete_checkpoints(out)) + rng.randint(1, 3)
            deadline = time.time() + 120
            while len(complete_checkpoints(out)) < target and process.poll() is None and time.time() < deadline:
                time.sleep(0.002)
            time.sleep(rng.uniform(0.0, wall / 12))
            if process.poll() is None:
                process.send_signal(signal.SIGKILL)
                process.communicate(timeout=60)
                assert process.returncode == -signal.SIGKILL
                killed += 1
                checkpoints = complete_checkpoints(out)
                assert checkpoints, "a checkpoint was written before the kill"
                arguments = [str(checkpoints[-1]), "--restart", "--output", str(out), "--method", method, *COMMON]
                continue
        _, stderr = process.communicate(timeout=300)
        assert process.returncode == 0, stderr
        return killed


@pytest.mark.parametrize("method,kills", KILL_CHAINS)
def test_sigkill_at_random_moments_then_restart_is_bit_identical(run_file: Path, tmp_path: Path, method: str,
                                                                 kills: int) -> None:
    ref = reference(run_file, method, tmp_path)
    wall = json.loads((ref / "run.json").read_text())["wall_time_s"]
    rng = random.Random(f"{SEED}-{method}")
    out = tmp_path / "killed"
    # A chain whose run ends before all its kills land (on a loaded machine the watcher can be descheduled
    # for longer than this 0.3 s run lasts) proves nothing: it is started again from scratch, up to 5 times.
    for chain in range(5):
        shutil.rmtree(out, ignore_errors=True)
        killed = kill_chain(run_file, out, method, kills, wall, rng)
        if killed == kills:
            break
    assert killed == kills, f"only {killed} of {kills} kills landed before the run ended ({chain + 1} chains)"
    final_state_is_identical(out, ref)


def test_sigterm_writes_a_checkpoint_and_a_valid_index_then_resumes_identically(run_file: Path,
                                                                                tmp_path: Path) -> None:
    ref = reference(run_file, "ssph", tmp_path)
    out = tmp_path / "terminated"
    # As for the kill chains: a run that ends before the signal is sent (the watcher descheduled on a loaded
    # machine for the rest of this 0.3 s run) proves nothing, so it is started again, up to 5 times.
    for _ in range(5):
        shutil.rmtree(out, ignore_errors=True)
        process = start([str(run_file), "--output", str(out), "--method", "ssph", *COMMON])
        deadline = time.time() + 120
        while not (out / "particles_000003.vtu").exists() and process.poll() is None and time.time() < deadline:
            time.sleep(0.005)
        if process.poll() is None:
            break
        process.communicate(timeout=120)
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == EXIT_INTERRUPTED, stderr
    assert "signal 15" in stderr
    info = json.loads((out / "run.json").read_text())
    assert info["outcome"] == "interrupted" and info["time"] < 0.25
    checkpoint = complete_checkpoints(out)[-1]
    assert checkpoint.name == f"checkpoint_{info['steps']:09d}.h5", "the checkpoint is of the step it stopped at"
    listed = [d.get("file") for d in ElementTree.parse(out / "particles.pvd").getroot().iter("DataSet")]
    assert listed == sorted(p.name for p in out.glob("particles_*.vtu")) and len(listed) >= 4
    for name in listed:
        assert (out / name).read_bytes().rstrip().endswith(b"</VTKFile>")
    resumed = run_solver(str(checkpoint), "--restart", "--output", str(out), "--method", "ssph", *COMMON)
    assert resumed.returncode == 0, resumed.stderr
    final_state_is_identical(out, ref)
