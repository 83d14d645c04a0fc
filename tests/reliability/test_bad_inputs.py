"""Every entry of the bad-input catalogue (bad_inputs.py): the documented exit code, a message naming the
file (or option), the key or dataset and what was expected, and no output left looking complete."""

from __future__ import annotations

import contextlib
import io
import resource
import signal
from pathlib import Path

import pytest

from bad_inputs import CASES, Case
from run_files import SOLVER, assert_nothing_looks_complete, run_solver
from spsph import cli


def test_the_catalogue_covers_every_category() -> None:
    categories = {case.category for case in CASES}
    for required in ["malformed TOML", "truncated TOML", "unknown key", "misspelt key", "wrong type", "wrong unit",
                     "impossible value", "geometry", "empty region", "missing dataset", "mis-shaped dataset",
                     "NaN/Inf", "duplicate ids", "zero particles", "truncated HDF5", "command line",
                     "output folder not writable", "disk full"]:
        assert required in categories, required
    assert len(CASES) >= 30
    assert len({case.name for case in CASES}) == len(CASES)


def limit_file_size(limit: int):
    """For preexec_fn: files may not grow past `limit` bytes, and writing past it fails with EFBIG instead
    of killing the process (SIGXFSZ ignored), as on a full disk."""
    def apply() -> None:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def run_case(case: Case, folder: Path) -> tuple[int, str, str, Path]:
    arguments = case.build(folder)
    file = arguments[0] if arguments else ""
    out = folder / "out"
    if case.tool == "scene":
        stderr = io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()):
            code = cli.main(["preview", *arguments, "--out", str(out)])
        return code, stderr.getvalue(), file, out
    if not SOLVER:
        pytest.fail("SPSPH_SOLVER is not set (ctest sets it)")
    extra = ["--output", str(out)] if case.solver_output else []
    preexec = limit_file_size(case.file_size_limit) if case.file_size_limit else None
    result = run_solver(*arguments, *extra, preexec_fn=preexec, cwd=folder)
    return result.returncode, result.stderr, file, out


@pytest.mark.parametrize("case", CASES, ids=[case.name for case in CASES])
def test_bad_input(case: Case, tmp_path: Path) -> None:
    code, message, file, out = run_case(case, tmp_path)
    assert code == case.exit_code, f"{case.name}: exit {code}, expected {case.exit_code}; message: {message}"
    for fragment in case.expected:
        text = fragment.replace("{file}", file)
        assert text in message, f"{case.name}: '{text}' not in the message: {message}"
    assert "Traceback" not in message and "terminate called" not in message
    assert_nothing_looks_complete(out)
    if case.tool == "scene" or case.exit_code == 2:
        assert not (out / "particles.pvd").exists() and not (out / "particles.vtu").exists()
