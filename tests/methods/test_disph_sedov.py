"""DISPH on the 2D Sedov blast (issue 25): its density for an ideal gas is the mass density sum_j m_j W_ij(h_i),
which the viscosity's rho_ij reads. The pressure-energy closure rho = m P_bar / ((gamma - 1) m u) counts the hot
neighbours inside P_bar: for the cold particles just ahead of the shock it reached 4.9e4 at 64^2 (1.7e6 at
128^2), made the viscosity's pi_ij ~ 1 / rho_ij vanish there, and took 269 steps against SSPH's 195."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import h5py
import numpy as np

from sedov_run_file import sedov_run_file, sedov_taylor_radius, shock_radius

SOLVER = os.environ.get("SPSPH_SOLVER", "")
ARGUMENTS = ["--end-time", "0.05", "--output-interval", "0.05", "--viscosity-alpha", "0.8", "--viscosity-switch",
             "none", "--threads", "2", "--quiet"]


def run(run_file: Path, out: Path, method: str) -> tuple[dict, np.ndarray, np.ndarray]:
    result = subprocess.run([SOLVER, str(run_file), "--output", str(out), "--method", method, *ARGUMENTS],
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr
    with h5py.File(sorted(out.glob("checkpoint_*.h5"))[-1], "r") as f:
        return (json.loads((out / "run.json").read_text()), f["PartType0/Coordinates"][()],
                f["Checkpoint/density"][()])


def test_disph_density_ahead_of_a_blast_is_a_mass_density(tmp_path: Path) -> None:
    blast = sedov_run_file(tmp_path / "sedov.h5", n=64, inject=9)
    disph, position, density = run(blast, tmp_path / "disph", "disph")
    ssph, _, _ = run(blast, tmp_path / "ssph", "ssph")
    # Measured: peak 4.49 (SSPH 3.55; a gamma 5/3 shock compresses 4x, SPH overshoots it); the closure gave 4.9e4.
    # 10 fails anything that counts hot neighbours in the density.
    assert density.max() < 10.0
    # The viscosity now acts at the front: 202 steps against SSPH's 195 (the closure: 269, 1.38x). 1.15x.
    assert disph["steps"] < 1.15 * ssph["steps"]
    # Shock radius (sedov_run_file.shock_radius): -1.01 % measured at 64^2 (SSPH -0.74 %); 2 %: twice that.
    assert abs(shock_radius(position, density) / sedov_taylor_radius(0.05) - 1.0) < 0.02
