#!/usr/bin/python3
"""Thin atmospheres with individual time steps against the global step (issue 25): each case of the
free-surface study's thin plan (SPSPH) run again from the study's own run file with --time-steps individual,
scored by the study's metric (spsph.studies.free_surfaces.rescore), beside the study's global row.

    /usr/bin/python3 tests/bench/free_surfaces_time_steps.py STUDY_ROOT OUT_ROOT [--cases water_column/0.001,...]
        [--csv docs/data/free_surfaces_time_steps.csv]

STUDY_ROOT is a folder `spsph free-surfaces STUDY_ROOT --plan thin --methods spsph` wrote (its CSV and run
folders); OUT_ROOT gets the individual runs in the same layout. One run each, one thread: the wall times of the
two columns come from different sittings, the steps and particle updates are exact.
"""
import argparse
import csv
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "pipelines"))

from spsph.analysis import write_rows_csv  # noqa: E402
from spsph.studies import free_surfaces  # noqa: E402

CASES = ("water_column/0.001", "water_column/1e-06", "elliptical_drop/0.001", "gas_disc/0.001", "gas_disc/1e-06",
         "rayleigh_taylor/0.001", "rayleigh_taylor/1e-06")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("study", type=Path)
    parser.add_argument("out", type=Path)
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--solver", default=os.environ.get("SPSPH_SOLVER", str(REPO / "build" / "spsph-solver")))
    parser.add_argument("--skip-runs", action="store_true", help="score the runs already in OUT")
    parser.add_argument("--csv", type=Path)
    args = parser.parse_args()
    wanted = args.cases.split(",")
    study_rows = [r for r in csv.DictReader((args.study / free_surfaces.CSV_NAME).open())
                  if r["plan"] == "thin" and r["method"] == "spsph" and r["case"] in wanted]
    args.out.mkdir(parents=True, exist_ok=True)
    for row in study_rows:
        folder = args.out / "thin" / row["case"] / "spsph"
        if not args.skip_runs:
            shutil.rmtree(folder, ignore_errors=True)
            folder.mkdir(parents=True)
            shutil.copy(args.study / "thin" / row["case"] / "spsph" / "run.h5", folder / "run.h5")
            subprocess.run([args.solver, str(folder / "run.h5"), "--output", str(folder), "--time-steps",
                            "individual", "--threads", "1", "--quiet"], stderr=subprocess.DEVNULL, check=False)
    write_rows_csv(args.out / free_surfaces.CSV_NAME, study_rows, free_surfaces.CSV_COLUMNS)
    scored = free_surfaces.rescore(args.out)
    rows = []
    for before, after in zip(study_rows, scored):
        for label, row, folder in (("global", before, args.study), ("individual", after, args.out)):
            info = json.loads((folder / "thin" / row["case"] / "spsph" / "run.json").read_text())
            rows.append({"case": row["case"], "time_steps": label, "outcome": row["outcome"],
                         "failure": row["failure"], "time": row["time"], "steps": info["steps"],
                         "updates": info.get("particle_steps", int(info["steps"]) * int(row["particles"])),
                         "wall_time_s": float(row["wall_time_s"]), "error": row["error"]})
            print(f"{row['case']:24} {label:10} {row['outcome']:10} steps {info['steps']:>7} updates "
                  f"{rows[-1]['updates']:>11} wall {rows[-1]['wall_time_s']:8.1f} s error {row['error']}")
    if args.csv:
        write_rows_csv(args.csv, rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
