"""Render a run's ParaView state to PNG headlessly: pvbatch under xvfb-run on paraview/render_state.py."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from typing import Sequence

REPO_ROOT = Path(__file__).resolve().parents[2]
PARAVIEW_DIR = REPO_ROOT / "paraview"
STATE_NAME = "inspect.pvsm"
VIEWS_FOLDER = "views"
# This ParaView renders only through X (GLX); Xvfb provides it on a headless machine.
# -noreset: by default Xvfb resets when its last client disconnects, and a ParaView process that connects during
# the reset aborts with "bad X server connection" (6 of 10 back-to-back pvbatch runs on a loaded machine; none
# of 10 with -noreset).
XVFB_RUN = ("xvfb-run", "-a", "-s", "-screen 0 1280x1024x24 -noreset")
# "bad X server connection" aborts (SIGABRT): exit status 134 through xvfb-run's shell, -6 from subprocess.
BAD_X_CONNECTION = 134
ABORTED = (BAD_X_CONNECTION, -signal.SIGABRT)
LOG_TAIL_LINES = 40


def paraview_environment() -> dict[str, str]:
    """This process's environment with Python unbuffered: pvpython and pvbatch 5.11 exit after a render without
    flushing Python's stdout when it is a pipe, so the scripts' "wrote: PATH" lines were lost (a fresh Debian 12,
    where nothing else had set PYTHONUNBUFFERED)."""
    return {**os.environ, "PYTHONUNBUFFERED": "1"}


class ParaViewError(RuntimeError):
    """A ParaView process failed; the message holds its command, exit status and the end of its output."""


def run_paraview(executable: str, script: Path, arguments: Sequence[str], xvfb: bool = True,
                 timeout_s: float = 600.0, check: bool = True) -> subprocess.CompletedProcess[str]:
    """Run `executable script arguments` (pvpython or pvbatch), under xvfb-run unless xvfb is False (for callers
    that already hold a display, such as the tests under one xvfb-run). Retries once when it aborts (exit 134).
    A non-zero exit status raises ParaViewError unless check is False (the caller then reads it)."""
    command = [executable, str(script), *arguments]
    if xvfb:
        command = [*XVFB_RUN, *command]
    for attempt in (1, 2):
        try:
            result = subprocess.run(command, capture_output=True, text=True, timeout=timeout_s, check=False,
                                    env=paraview_environment())
        except FileNotFoundError as error:
            raise ParaViewError(f"{error.filename}: not found; `pipelines/bootstrap setup` installs ParaView "
                                "and xvfb") from None
        except subprocess.TimeoutExpired:
            raise ParaViewError(f"{' '.join(command)}: no result after {timeout_s:.0f} s") from None
        if result.returncode not in ABORTED or attempt == 2:
            break
        print(f"spsph: {executable} aborted (exit {result.returncode}, bad X server connection?); retrying once",
              file=sys.stderr)
    if check and result.returncode != 0:
        output = (result.stdout + result.stderr).strip().splitlines()
        again = " again after a retry" if result.returncode in ABORTED else ""
        raise ParaViewError(f"{' '.join(command)} failed with exit status {result.returncode}{again}:\n"
                            + "\n".join(output[-LOG_TAIL_LINES:]))
    return result


def written_files(result: subprocess.CompletedProcess[str]) -> list[Path]:
    """The paths a paraview/ script reported with 'wrote: PATH' lines."""
    prefix = "wrote: "
    return [Path(line[len(prefix):]) for line in result.stdout.splitlines() if line.startswith(prefix)]


def render_views(run_dir: Path, frames: bool = False, time: str = "last", scale: float = 1.0,
                 out_dir: Path | None = None, xvfb: bool = True, timeout_s: float = 600.0) -> list[Path]:
    """Render every layout of <run_dir>/inspect.pvsm to <run_dir>/views/<layout>.png at `time` (first, last or a
    physical time), and with frames=True also <run_dir>/views/<layout>/frame_%06d.png at every frame.
    The data are looked up in run_dir, so a moved run folder renders. Returns the PNG paths written."""
    run_dir = Path(run_dir).resolve()
    state = run_dir / STATE_NAME
    if not state.is_file():
        raise FileNotFoundError(f"{state}: no ParaView state; spsph writes it after a run (states.write_states)")
    arguments = [str(state), str(out_dir or run_dir / VIEWS_FOLDER), "--data-directory", str(run_dir),
                 "--time", time, "--scale", repr(scale)]
    if frames:
        arguments.append("--frames")
    result = run_paraview("pvbatch", PARAVIEW_DIR / "render_state.py", arguments, xvfb=xvfb, timeout_s=timeout_s)
    return written_files(result)
