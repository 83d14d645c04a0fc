#!/usr/bin/python3
"""Cost per particle-step and peak memory per particle against particle count, in 2D and 3D.

A periodic unit box of ideal gas (gamma 5/3, rho = 1, P = 1) on a jittered cubic lattice with small random
velocities, so that every pass does the work of a running test; cubic spline, eta = 1.2348, CFL 0.1.
Each size runs twice, for S and 2S steps (end times of that many first time steps; frames only at the start
and the end; S at least --steps and at least --particle-steps / N, so that small runs are long enough to
time), and the cost per particle-step is the difference of the two wall times over S N particle-steps:
set-up, the first passes and the output cancel. Peak memory is the largest resident set
of the solver process (run.json's peak_resident_bytes, libraries and output included) divided by N.

    /usr/bin/python3 tests/bench/scaling.py [--dims 2,3] [--counts 1e4,1e5,1e6] [--steps 5] [--repeats 3]
        [--csv docs/data/bench_scaling.csv]
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "pipelines"))

from spsph import runfile  # noqa: E402
from spsph.analysis import write_rows_csv  # noqa: E402
from spsph.particles import Particles  # noqa: E402

GAMMA = 5.0 / 3.0
ETA = 1.2348


def lattice_box(dimension: int, count: int, seed: int = 1) -> tuple[Particles, float]:
    """About `count` particles (n^D with n = round(count^(1/D))); returns them and the first time step."""
    n = max(4, round(count ** (1.0 / dimension)))
    spacing = 1.0 / n
    axes = [(np.arange(n) + 0.5) * spacing] * dimension
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, dimension)
    total = grid.shape[0]
    rng = np.random.default_rng(seed)
    position = np.zeros((total, 3))
    position[:, :dimension] = np.mod(grid + rng.uniform(-0.05, 0.05, grid.shape) * spacing, 1.0)
    velocity = np.zeros((total, 3))
    velocity[:, :dimension] = rng.uniform(-1e-3, 1e-3, (total, dimension))
    mass = np.full(total, spacing**dimension)
    energy = np.full(total, 1.0 / (GAMMA - 1.0))  # P = (gamma - 1) rho u = 1
    h = np.full(total, ETA * spacing)
    sound_speed = math.sqrt(GAMMA)
    gamma_kernel = {2: 1.778002, 3: 1.825742}[dimension]
    first_step = 0.1 * 2.0 * gamma_kernel * ETA * spacing / (2.0 * sound_speed)  # dt = 2 C H / v_sig
    particles = Particles(
        dimension=dimension, box_lower=np.zeros(3), box_size=np.ones(3), periodic=np.array([True, True, True]),
        position=position, velocity=velocity, mass=mass, internal_energy=energy, smoothing_length=h,
        pseudo_mass=mass.copy(), density=np.ones(total), material_id=np.zeros(total, dtype=np.int32),
        particle_id=np.arange(total, dtype=np.int64), region_id=np.zeros(total, dtype=np.int32),
        region_names=["gas"], materials=[{"name": "gas", "eos": "ideal_gas", "parameters": {"gamma": GAMMA}}],
        parameters={"kernel": "cubic_spline", "eta": ETA, "cfl": 0.1}, scene_name="scaling_benchmark")
    return particles, first_step


def run_once(solver: str, run_file: Path, out: Path, method: str, end_time: float, threads: int) -> tuple[dict, int]:
    """Runs the solver; returns run.json and the peak resident set of the solver in bytes.

    The peak is the solver's own (run.json's peak_resident_bytes, VmHWM): the ru_maxrss of os.wait4 would
    include this script's resident set, which the child holds between fork and exec."""
    status = subprocess.run([solver, str(run_file), "--output", str(out), "--method", method, "--end-time",
                             repr(end_time), "--output-interval", repr(end_time), "--threads", str(threads),
                             "--quiet"]).returncode
    if status != 0:
        raise SystemExit(f"solver failed on {run_file} with status {status}")
    info = json.loads((out / "run.json").read_text())
    return info, int(info["peak_resident_bytes"])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dims", default="2,3")
    parser.add_argument("--counts", default="1e4,1e5,1e6")
    parser.add_argument("--steps", type=int, default=5, help="at least this many steps S")
    parser.add_argument("--particle-steps", type=float, default=1e7, help="and at least this many S N")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--method", default="ssph")
    parser.add_argument("--solver", default=os.environ.get("SPSPH_SOLVER", str(REPO / "build" / "spsph-solver")))
    parser.add_argument("--csv", type=Path, help="also write one row per size to this CSV (for docs/)")
    args = parser.parse_args()
    rows = []

    print(f"{args.method}, cubic spline, eta {ETA}, S >= {args.steps} steps and S N >= {args.particle_steps:g}, "
          f"{args.threads} threads, median of {args.repeats}")
    print(f"{'dim':>3} {'N':>9} {'steps':>6} {'us per particle-step':>21} {'peak bytes/particle':>20}  runs [us]")
    with tempfile.TemporaryDirectory(prefix="spsph-scaling-") as scratch:
        for dimension in (int(d) for d in args.dims.split(",")):
            for count in (int(float(c)) for c in args.counts.split(",")):
                particles, first_step = lattice_box(dimension, count)
                step_count = max(args.steps, math.ceil(args.particle_steps / particles.count))
                run_file = Path(scratch) / f"box_{dimension}d_{count}.h5"
                runfile.write_run_file(run_file, particles)
                costs, peaks, steps = [], [], 0
                for repeat in range(args.repeats):
                    runs = []
                    for multiple in (1, 2):
                        out = Path(scratch) / f"out_{dimension}_{count}_{repeat}_{multiple}"
                        runs.append(run_once(args.solver, run_file, out, args.method,
                                             multiple * step_count * first_step, args.threads))
                    (short, _), (long, peak) = runs
                    steps = long["steps"] - short["steps"]
                    costs.append(1e6 * (long["wall_time_s"] - short["wall_time_s"]) / (steps * particles.count))
                    peaks.append(peak / particles.count)
                print(f"{dimension:3d} {particles.count:9d} {steps:6d} {statistics.median(costs):21.3f} "
                      f"{statistics.median(peaks):20.0f}  " + " ".join(f"{c:.3f}" for c in costs), flush=True)
                run_file.unlink()
                rows.append({"method": args.method, "dimension": dimension, "particles": particles.count,
                             "steps": steps, "threads": args.threads, "repeats": args.repeats,
                             "us_per_particle_step": statistics.median(costs),
                             "runs_us": " ".join(f"{c:.3f}" for c in costs),
                             "peak_bytes_per_particle": statistics.median(peaks)})
    if args.csv:
        write_rows_csv(args.csv, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
