"""Sod's shock tube with SSPH through `spsph run` and the real solver: L1(density) at t = 0.2 against the
exact Riemann solution and first-order convergence over n_left = 100, 200, 400 (docs/method.md, reference values).
Skipped only when SPSPH_SOLVER is unset (ctest sets it to the built solver)."""

from __future__ import annotations

import os

import pytest

from spsph import cli, solver
from spsph.analysis import row_at, sod

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ,
                                reason="SPSPH_SOLVER is not set (ctest sets it to the built solver)")

END_TIME = 0.2
RESOLUTIONS = (100, 200, 400)  # particles in the left state [0, 0.5)


def l1_at_end(tmp_path, n_left: int) -> float:
    root = tmp_path / str(n_left)
    status = cli.main(["run", "sod_1d", "--n", str(n_left), "--method", "ssph", "--end-time", str(END_TIME),
                       "--output-interval", str(END_TIME), "--threads", "1", "--no-states",
                       "--output-root", str(root)])
    assert status == 0
    rows = sod.metrics_table(root / "sod_1d" / "ssph")
    return row_at(rows, END_TIME, ("l1_density",))["l1_density"]


def test_ssph_l1_and_first_order_convergence(tmp_path):
    errors = [l1_at_end(tmp_path, n_left) for n_left in RESOLUTIONS]
    order = sod.convergence_order(RESOLUTIONS, errors)
    print(f"L1(rho) at t = {END_TIME}: {dict(zip(RESOLUTIONS, errors))}, fitted order {order:.3f}")
    # Issue 2's bound: at most 6e-3 at n_left = 200 (docs/method.md's 1D grad-h SSPH scores 4.55e-3; this
    # solver measured 4.59e-3). A sharper bound would track details of the viscosity, not correctness.
    assert errors[1] <= 6e-3
    # First order (shocks and the contact are captured at O(h)): measured 0.91 (100 -> 200) and 0.98
    # (200 -> 400), least-squares 0.95 (L1 = 8.64e-3, 4.59e-3, 2.33e-3); 0.8-1.2 admits that and rejects
    # a solver that stalls (order 0) or converges at a spurious rate.
    assert 0.8 <= order <= 1.2
