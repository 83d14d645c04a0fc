"""`spsph main`, the README's main job: the seed's hydrostatic square at 64^2 with every method the solver
lists, to t = 8 with frames every 0.1, the methods side by side. Writes runs/hydrostatic_square/<method>/
(frames, metrics.csv, first_last.png, the ParaView state), then figure1.png (the seed's Figure 1: rows
methods, columns t = 0, 1, 8), metrics.png, metrics_summary.csv and a table of the metrics at t = 4 and 8.
It ends with a small comparison (spsph compare) of the same scene: every method at COMPARE_RESOLUTIONS to
t = COMPARE_END_TIME, into runs/hydrostatic_square/compare/ (compare.csv, error_vs_cost.png,
convergence.png, report.md)."""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

from . import plots, runs, solver, tables
from .studies import compare
from .analysis import row_at, square, write_rows_csv
from .view import ParaViewError

SCENE = "hydrostatic_square"
RESOLUTION = 64
END_TIME = 8.0
OUTPUT_INTERVAL = 0.1
COMPARE_RESOLUTIONS = (16, 32, 48)  # the closing comparison: ~20 s on 2 cores
COMPARE_END_TIME = 2.0
FIGURE_TIME = 1.0  # the seed's Figure 1 shows t = 0, 1 and the end
SUMMARY_COLUMNS: list[tables.Column] = [
    ("method", "method"), ("time", "t"), ("pressure_scatter", "std(P)/mean(P)"),
    ("fraction_inside", "inside"), ("corner_fill", "corner fill"), ("isoperimetric_quotient", "4 pi A/L^2"),
    ("kinetic_energy", "E_kin"), ("outcome", "outcome"), ("wall_time_s", "wall s")]


@dataclass(frozen=True)
class MainOptions:
    """What `spsph main` runs (the defaults are the README's main job)."""

    output_root: Path = Path("runs")
    resolution: int = RESOLUTION
    end_time: float = END_TIME
    threads: int | None = None  # solver threads per run; None: runs.threads_per_run
    extra_solver_arguments: tuple[str, ...] = ()
    write_states: bool = True
    compare_resolutions: tuple[int, ...] = COMPARE_RESOLUTIONS  # empty: no closing comparison


def main_job(options: MainOptions) -> int:
    """Runs the main job; 0 when every method completed and every output was written, else 1."""
    solver_path = solver.find_solver()
    methods = solver.list_methods(solver_path)
    threads = options.threads or runs.threads_per_run(len(methods))
    scene_options = runs.SceneOptions(n=options.resolution, end_time=options.end_time,
                                      output_interval=OUTPUT_INTERVAL)
    prepared = []
    for method in methods:
        scene, particles = runs.load_scene(SCENE, replace(scene_options, method=method))
        prepared.append(runs.prepare_run(scene, particles, runs.default_run_dir(options.output_root, particles),
                                         ["--threads", str(threads), *options.extra_solver_arguments]))
    print(f"spsph main: {SCENE} at {options.resolution}^2 to t = {options.end_time:g} with "
          f"{', '.join(methods)}, side by side ({threads} thread{'s' if threads > 1 else ''} each)", flush=True)
    failed_states: list[str] = []

    def finished(result: runs.RunResult) -> None:
        print("\n".join(runs.summary_lines(result)), flush=True)
        if options.write_states and result.has_frames:
            failed_states.extend(_write_states(result))

    results = dict(zip(methods, runs.run_side_by_side(prepared, solver_path, len(methods), finished)))
    scene_dir = options.output_root / SCENE
    with_frames = {method: result for method, result in results.items() if result.metrics}
    if with_frames:
        plots.figure1_png({method: result.run_dir for method, result in with_frames.items()},
                          scene_dir / "figure1.png", times=(0.0, min(FIGURE_TIME, options.end_time),
                                                           options.end_time))
        plots.metrics_png({method: result.metrics for method, result in with_frames.items()},
                          scene_dir / "metrics.png")
        print(f"written: {scene_dir / 'figure1.png'}, {scene_dir / 'metrics.png'}")
    summary = [_summary_row(method, result, time) for time in (options.end_time / 2, options.end_time)
               for method, result in results.items()]
    write_rows_csv(scene_dir / "metrics_summary.csv", summary)
    print(f"\nmetrics at t = {options.end_time / 2:g} and {options.end_time:g} "
          f"({options.resolution}^2, seeded lattice):")
    print(tables.text_table(summary, SUMMARY_COLUMNS))
    print(f"written: {scene_dir / 'metrics_summary.csv'}")
    incomplete = [method for method, result in results.items() if result.exit_code != 0]
    if incomplete:
        print(f"spsph main: did not complete: {', '.join(incomplete)}", file=sys.stderr)
    if failed_states:
        print(f"spsph main: no ParaView state for: {', '.join(failed_states)}", file=sys.stderr)
    compared = 0
    if options.compare_resolutions:
        print(f"\nspsph main: comparison of {', '.join(methods)} at n = "
              f"{', '.join(map(str, options.compare_resolutions))} to t = {COMPARE_END_TIME:g}", flush=True)
        compared, rows = compare.compare(compare.CompareOptions(
            scene=SCENE, methods=tuple(methods), resolutions=options.compare_resolutions,
            end_time=COMPARE_END_TIME, out_dir=scene_dir / "compare",
            solver_arguments=options.extra_solver_arguments))
        print("\n".join(compare.winners_text(rows)))
    return 1 if incomplete or failed_states or compared else 0


def _write_states(result: runs.RunResult) -> list[str]:
    """The ParaView state of one run (inspect.pvsm); returns [run folder] when it could not be written."""
    try:
        written = runs.write_paraview_states(result)
    except ParaViewError as error:
        print(f"spsph main: ParaView state of {result.run_dir} not written: {error}", file=sys.stderr)
        return [str(result.run_dir)]
    print(f"  written: {', '.join(str(path) for path in written)}", flush=True)
    return []


def _summary_row(method: str, result: runs.RunResult, time: float) -> dict:
    row = {"method": method, "outcome": result.info.get("outcome", "unknown"),
           "wall_time_s": float(result.info.get("wall_time_s", float("nan")))}
    return {**row, **row_at(result.metrics, time, square.METRIC_NAMES)}
