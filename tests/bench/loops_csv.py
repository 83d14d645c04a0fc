#!/usr/bin/python3
"""Runs build/spsph-bench (the loop benchmarks) and writes its aggregates as one CSV row per benchmark and
aggregate, for docs/benchmarks.md: Google Benchmark's own CSV reporter refuses benchmarks whose counters differ
(pairs/s for the passes, particle-steps/s for whole steps, frames/s for output), so this reads its JSON.

    /usr/bin/python3 tests/bench/loops_csv.py [--bench build/spsph-bench] [--repetitions 5] --csv docs/data/bench_loops.csv
"""
import argparse
import json
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1].parent
sys.path.insert(0, str(REPO / "pipelines"))

from spsph.analysis import write_rows_csv  # noqa: E402

COUNTERS = ("pairs/s", "particle-steps/s", "frames/s")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bench", type=Path, default=REPO / "build" / "spsph-bench")
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--csv", type=Path, required=True)
    args = parser.parse_args()
    command = [str(args.bench), f"--benchmark_repetitions={args.repetitions}",
               "--benchmark_report_aggregates_only=true", "--benchmark_format=json"]
    report = json.loads(subprocess.run(command, capture_output=True, text=True, check=True).stdout)
    rows = [{"name": entry["run_name"], "aggregate_name": entry.get("aggregate_name", ""),
             "real_time": entry["real_time"], "cpu_time": entry["cpu_time"], "time_unit": entry["time_unit"],
             **{counter: entry.get(counter, "") for counter in COUNTERS}}
            for entry in report["benchmarks"]]
    write_rows_csv(args.csv, rows)
    for row in rows:
        if row["aggregate_name"] == "median":
            print(f"{row['name']:40} {row['real_time']:10.3f} {row['time_unit']}  "
                  + "  ".join(f"{c}={row[c]:.3g}" for c in COUNTERS if row[c] != ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
