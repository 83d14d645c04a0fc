#!/usr/bin/python3
"""Times whole runs of the seed's square test (default 128^2 to t = 4, M4 cubic, eta = 1.2348, CFL 0.1,
2 threads) and prints the median wall time and particle-steps per second over several runs, with the
square's metrics at the end time (pressure scatter, fraction of dense particles inside, corner fill), so
that a change made for speed shows at once whether it changed the result. The runs are deterministic
for any thread count, so the metrics are the same in every repeat.

    /usr/bin/python3 tests/bench/square_run.py [--n 128] [--end-time 4] [--repeats 3] [--methods ssph,disph,spsph]
        [--csv docs/data/bench_square.csv]

With --output-interval DT every run also writes a frame every DT (the scene's cadence is 0.1), and the
script prints the share of the wall time spent on output: the median of (wall with frames - wall without) /
wall with frames, from pairs of runs taken back to back.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "pipelines"))

from spsph import runfile  # noqa: E402
from spsph.analysis import write_rows_csv  # noqa: E402
from spsph.analysis import square  # noqa: E402
from spsph.scene import build_particles, load_scene  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=128)
    parser.add_argument("--end-time", type=float, default=4.0)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--methods", default="ssph,disph,spsph")
    parser.add_argument("--solver", default=os.environ.get("SPSPH_SOLVER", str(REPO / "build" / "spsph-solver")))
    parser.add_argument("--output-interval", type=float, default=0.0,
                        help="also time runs with a frame every this much time; print output's share")
    parser.add_argument("--csv", type=Path, help="also write one row per method to this CSV (for docs/)")
    args = parser.parse_args()
    rows = []

    with tempfile.TemporaryDirectory(prefix="spsph-bench-") as scratch:
        run_file = Path(scratch) / "square.h5"
        overrides = {"resolution.particles_per_unit_length": args.n, "scene.end_time": args.end_time,
                     "scene.output_interval": args.end_time, "method.kernel": "cubic_spline", "method.eta": 1.2348}
        runfile.write_run_file(run_file, build_particles(load_scene("hydrostatic_square"), overrides=overrides,
                                                         report=lambda *_: None))
        print(f"square test {args.n}^2 to t = {args.end_time}, cubic spline, eta 1.2348, CFL 0.1, "
              f"{args.threads} threads, median of {args.repeats}")
        print(f"{'method':8} {'wall [s]':>10} {'steps':>7} {'particle-steps/s':>18} {'std(P)/P':>9} "
              f"{'inside':>7} {'corner':>7}  all wall times [s]")
        for method in args.methods.split(","):
            walls, rates, steps, metrics, output_shares = [], [], 0, {}, []
            for repeat in range(args.repeats):
                out = Path(scratch) / f"{method}_{repeat}"
                command = [args.solver, str(run_file), "--method", method, "--cfl", "0.1", "--threads",
                           str(args.threads), "--quiet"]
                subprocess.run(command + ["--output", str(out)], check=True)
                info = json.loads((out / "run.json").read_text())
                if args.output_interval > 0.0:
                    framed = Path(scratch) / f"{method}_{repeat}_frames"
                    subprocess.run(command + ["--output", str(framed), "--output-interval",
                                              repr(args.output_interval)], check=True)
                    with_frames = json.loads((framed / "run.json").read_text())["wall_time_s"]
                    output_shares.append((with_frames - info["wall_time_s"]) / with_frames)
                walls.append(info["wall_time_s"])
                rates.append(info["particle_steps_per_second"])
                steps = info["steps"]
                metrics = square.metrics_table(out)[-1]
            print(f"{method:8} {statistics.median(walls):10.1f} {steps:7d} {statistics.median(rates):18.3e} "
                  f"{metrics['pressure_scatter']:9.4f} {100 * metrics['fraction_inside']:6.2f}% "
                  f"{metrics['corner_fill']:7.2f}  " + " ".join(f"{w:.1f}" for w in walls), flush=True)
            if output_shares:
                print(f"{'':8} output every {args.output_interval}: {100 * statistics.median(output_shares):.1f} % "
                      "of the wall time (" + ", ".join(f"{100 * x:.1f}" for x in output_shares) + ")", flush=True)
            rows.append({"method": method, "n": args.n, "end_time": args.end_time, "threads": args.threads,
                         "repeats": args.repeats, "wall_time_s": statistics.median(walls),
                         "wall_times_s": " ".join(f"{w:.2f}" for w in walls), "steps": steps,
                         "particle_steps_per_second": statistics.median(rates),
                         "pressure_scatter": metrics["pressure_scatter"],
                         "fraction_inside": metrics["fraction_inside"], "corner_fill": metrics["corner_fill"],
                         "output_interval": args.output_interval,
                         "output_share": statistics.median(output_shares) if output_shares else float("nan")})
    if args.csv:
        write_rows_csv(args.csv, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
