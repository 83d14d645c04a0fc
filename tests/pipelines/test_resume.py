"""`spsph run <scene> --resume`: a run killed mid-way and resumed, and a completed run continued to a later end
time, end bit for bit where the uninterrupted run does, with nothing built again."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from spsph import cli, solver

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="needs the built solver (ctest sets SPSPH_SOLVER)")
SCENE = ["hydrostatic_square", "--method", "ssph", "--threads", "1", "--no-states"]


def run_dir(root: Path) -> Path:
    return root / "hydrostatic_square" / "ssph"


def final_state(folder: Path) -> tuple[dict, str, list[str]]:
    """The last checkpoint's datasets, diagnostics.csv and the frame files of a run folder."""
    last = sorted(folder.glob("checkpoint_*.h5"))[-1]
    with h5py.File(last) as checkpoint:
        datasets = {f"{group}/{name}": checkpoint[group][name][()] for group in ("PartType0", "Checkpoint")
                    for name in checkpoint[group]}
    frames = sorted(path.name for path in folder.glob("particles_*.vtu"))
    return datasets, (folder / "diagnostics.csv").read_text(), frames


def assert_same_end(resumed: Path, uninterrupted: Path) -> None:
    datasets, diagnostics, frames = final_state(resumed)
    expected_datasets, expected_diagnostics, expected_frames = final_state(uninterrupted)
    assert sorted(datasets) == sorted(expected_datasets)
    for name, values in datasets.items():
        assert np.array_equal(values, expected_datasets[name]), name  # bit for bit
    assert diagnostics == expected_diagnostics and frames == expected_frames
    for frame in frames:
        assert (resumed / frame).read_bytes() == (uninterrupted / frame).read_bytes(), frame


def test_a_killed_run_resumes_to_the_uninterrupted_end(tmp_path):
    # 48^2 to t = 1.5 takes seconds; it is killed (the pipeline and the solver, SIGKILL) once its first
    # checkpoint (every 0.1) is on disk, long before its end.
    options = ["--n", "48", "--end-time", "1.5", "--output-interval", "0.25", "--set", "scene.checkpoint_interval=0.1"]
    command = [sys.executable, "-c", "import sys; from spsph import cli; sys.exit(cli.main(sys.argv[1:]))", "run",
               *SCENE, *options, "--output-root", str(tmp_path / "killed")]
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    folder = run_dir(tmp_path / "killed")
    deadline = time.monotonic() + 120
    while not list(folder.glob("checkpoint_*.h5")) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    assert '"outcome": "running"' in (folder / "run.json").read_text(), "the run ended before it was killed"
    run_file = (folder / "run.h5").read_bytes()

    assert cli.main(["run", *SCENE, "--resume", "--output-root", str(tmp_path / "killed")]) == 0
    assert (folder / "run.h5").read_bytes() == run_file  # not built again
    assert cli.main(["run", *SCENE, *options, "--output-root", str(tmp_path / "whole")]) == 0
    assert_same_end(folder, run_dir(tmp_path / "whole"))


def test_a_completed_run_continues_to_a_later_end_time(tmp_path, capsys):
    options = ["--n", "16", "--output-interval", "0.05"]
    assert cli.main(["run", *SCENE, *options, "--end-time", "0.1", "--output-root", str(tmp_path / "raised")]) == 0
    assert cli.main(["run", *SCENE, "--resume", "--output-root", str(tmp_path / "raised")]) == 0
    assert "nothing to resume" in capsys.readouterr().out
    assert cli.main(["run", *SCENE, "--resume", "--end-time", "0.2", "--output-root", str(tmp_path / "raised")]) == 0
    assert cli.main(["run", *SCENE, *options, "--end-time", "0.2", "--output-root", str(tmp_path / "whole")]) == 0
    assert_same_end(run_dir(tmp_path / "raised"), run_dir(tmp_path / "whole"))


def test_resume_refuses_what_would_need_a_new_run_file(tmp_path, capsys):
    assert cli.main(["run", *SCENE, "--resume", "--output-root", str(tmp_path)]) == 2
    assert "no run file and checkpoint to resume" in capsys.readouterr().err
    assert cli.main(["run", *SCENE, "--resume", "--n", "32", "--output-root", str(tmp_path)]) == 2
    assert "--n cannot apply" in capsys.readouterr().err
