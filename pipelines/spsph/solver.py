"""Finding and running the C++ solver (contract "Solver command line")."""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
from collections.abc import Sequence
from pathlib import Path

from . import description

SOLVER_ENVIRONMENT = "SPSPH_SOLVER"
REPOSITORY_ROOT = Path(__file__).resolve().parents[2]  # pipelines/spsph/solver.py -> repository
DEFAULT_SOLVER = REPOSITORY_ROOT / "build" / "spsph-solver"
RUN_JSON = "run.json"
PVD_NAME = "particles.pvd"  # the frame index (frames.PVD_NAME; repeated to keep this module free of VTK)


class SolverNotFoundError(FileNotFoundError):
    """The solver executable is missing."""


def find_solver() -> Path:
    """$SPSPH_SOLVER if set, else <repository>/build/spsph-solver; raises SolverNotFoundError."""
    configured = os.environ.get(SOLVER_ENVIRONMENT)
    if configured:
        path = Path(configured)
        if not (path.is_file() and os.access(path, os.X_OK)):
            raise SolverNotFoundError(f"{SOLVER_ENVIRONMENT}={configured} is not an executable file")
        return path
    if not (DEFAULT_SOLVER.is_file() and os.access(DEFAULT_SOLVER, os.X_OK)):
        raise SolverNotFoundError(
            f"the solver {DEFAULT_SOLVER} is missing: build it with "
            f"'cmake -S {REPOSITORY_ROOT} -B {REPOSITORY_ROOT / 'build'} && "
            f"cmake --build {REPOSITORY_ROOT / 'build'} -j', or set {SOLVER_ENVIRONMENT} to its path")
    return DEFAULT_SOLVER


def solver_description(solver: Path | None = None) -> description.SolverDescription:
    """What `solver` says of itself (--describe), else find_solver()'s, else (no solver built yet) the checked-in
    snapshot of the description."""
    if solver is None:
        try:
            solver = find_solver()
        except SolverNotFoundError:
            return description.describe(None)
    return description.describe(solver)


def list_methods(solver: Path | None = None) -> list[str]:
    """The method names the solver knows (`spsph-solver --list-methods`, one per line)."""
    solver = solver or find_solver()
    result = subprocess.run([os.fspath(solver), "--list-methods"], capture_output=True, text=True, check=False)
    methods = [line.strip() for line in result.stdout.splitlines() if line.strip()]
    if result.returncode != 0 or not methods:
        raise RuntimeError(f"{solver} --list-methods failed (exit code {result.returncode}): "
                           f"{result.stderr.strip() or 'no method names on stdout'}")
    return methods


def run(run_file: str | os.PathLike, out_dir: str | os.PathLike, extra_args: Sequence[str] = (),
        progress: bool = True, solver: Path | None = None, log_file: Path | None = None) -> tuple[int, dict]:
    """Runs the solver on `run_file` into `out_dir`; returns (exit code, run.json contents).

    With log_file, the solver's stdout and stderr go to that file (for runs side by side); else with
    progress, straight to the terminal; else they are captured. A fresh run (no --restart) first removes
    the folder's old run.json and particles.pvd.
    When the solver writes no run.json (bad input), the dict has outcome "no_run_json" and a message.
    Ctrl-C reaches the solver too (same process group): it is left to checkpoint and exit.
    """
    exit_code, info, _ = run_with_time_limit(run_file, out_dir, extra_args, None, progress, solver, log_file)
    return exit_code, info


def run_with_time_limit(run_file: str | os.PathLike, out_dir: str | os.PathLike, extra_args: Sequence[str],
                        time_limit: float | None, progress: bool = True, solver: Path | None = None,
                        log_file: Path | None = None) -> tuple[int, dict, bool]:
    """run, with a wall-time limit [s] (None: none): a solver still running after time_limit seconds is sent
    SIGTERM, on which it checkpoints, writes run.json (outcome "interrupted") and exits. Returns (exit code,
    run.json contents, whether the limit stopped it)."""
    solver = solver or find_solver()
    output = Path(out_dir)
    output.mkdir(parents=True, exist_ok=True)
    run_json = output / RUN_JSON
    if "--restart" not in extra_args:  # a fresh run: never mistake a previous run's outcome or frames
        run_json.unlink(missing_ok=True)
        (output / PVD_NAME).unlink(missing_ok=True)
    command = [os.fspath(solver), "--output", os.fspath(output), *extra_args, os.fspath(run_file)]
    stopped = False
    with contextlib.ExitStack() as stack:
        if log_file is not None:
            stream = stack.enter_context(open(log_file, "w"))
            errors_stream = subprocess.STDOUT
        else:
            stream = errors_stream = None if progress else subprocess.PIPE
        process = stack.enter_context(subprocess.Popen(command, stdout=stream, stderr=errors_stream, text=True))
        try:
            try:
                _, errors = process.communicate(timeout=time_limit)
            except subprocess.TimeoutExpired:
                stopped = True
                process.send_signal(signal.SIGTERM)
                _, errors = process.communicate()
        except KeyboardInterrupt:
            _, errors = process.communicate()
    if run_json.is_file():
        return process.returncode, json.loads(run_json.read_text()), stopped
    meaning = solver_description(solver).exit_codes.get(process.returncode, "unexpected exit code")
    if log_file is not None:
        errors = Path(log_file).read_text(errors="replace")
        where = f"see {log_file}"
    else:
        where = "see the solver's messages above"
    message = (errors or "").strip() or f"{where} ({meaning})"
    return process.returncode, {"outcome": "no_run_json", "message": message}, stopped
