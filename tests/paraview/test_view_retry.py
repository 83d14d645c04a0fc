"""spsph.view.run_paraview retries a ParaView process once when it aborts (bad X server connection), then fails
loudly. A stand-in executable plays ParaView: it aborts on its first N calls, then succeeds."""

from __future__ import annotations

from pathlib import Path

import pytest

from spsph.view import ParaViewError, run_paraview  # pipelines/ is on sys.path: conftest.py


def flaky_executable(tmp_path: Path, aborts: int) -> str:
    """A script that exits 134 on its first `aborts` calls and prints 'wrote: x.png' afterwards."""
    script = tmp_path / "fake_pvbatch"
    calls = tmp_path / "calls"
    script.write_text(f"""#!/bin/sh
echo call >> {calls}
if [ "$(wc -l < {calls})" -le {aborts} ]; then echo 'bad X server connection' >&2; exit 134; fi
echo 'wrote: x.png'
""")
    script.chmod(0o755)
    return str(script)


def test_one_abort_is_retried(tmp_path: Path, capsys) -> None:
    result = run_paraview(flaky_executable(tmp_path, aborts=1), tmp_path / "script.py", [], xvfb=False)
    assert result.returncode == 0 and "wrote: x.png" in result.stdout
    assert "retrying once" in capsys.readouterr().err
    assert (tmp_path / "calls").read_text().count("call") == 2


def test_two_aborts_fail_loudly(tmp_path: Path) -> None:
    with pytest.raises(ParaViewError, match="exit status 134 again after a retry(.|\n)*bad X server connection"):
        run_paraview(flaky_executable(tmp_path, aborts=2), tmp_path / "script.py", [], xvfb=False)
    assert (tmp_path / "calls").read_text().count("call") == 2
