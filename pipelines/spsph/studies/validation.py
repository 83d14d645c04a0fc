"""`spsph validate`: the long validation runs, written to <output-root>/validation/ (issue 3's
reproduction of the seed's test and the Sod convergence of docs/method.md's reference values):

(a) square_table: the hydrostatic square at 128^2 to t = 8, every method, cubic spline and Wendland C4
    (both at the scene's eta = 1.2348, SWIFT's convention), metrics at t = 4 and 8;
(b) the same at 64^2 with a bulk velocity (142.3, -31.4), scored after removing the drift, to t = 4,
    beside the resting run;
(c) the exact lattice beside the seeded one, at 64^2;
(d) alpha_sweep: SPSPH's alpha_D for the summed and the integrated variant, 64^2 to t = 4;
(e) sod_convergence: L1(rho) at t = 0.2 over n_left = 100 ... 800 and the fitted order, every method.
Square and sweep runs write frames every plan.frame_interval (where the tables read them), not at the
scene's cadence. Every run goes
through one queue, two single-threaded solver processes at a time.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

from .. import plots, runs, solver, tables
from ..analysis import row_at, sod, square, write_rows_csv
from ..scene import load_scene as load_scene_file

SQUARE_SCENE = "hydrostatic_square"
SOD_SCENE = "sod_1d"
BULK_VELOCITY = (142.3, -31.4)  # SWIFT's moving square (a Galilean-invariance check)
MOVING_CASE = "moving (seeded)"
PARALLEL_RUNS = 2  # solver processes at a time, each with --threads 1
SQUARE_METRIC_COLUMNS: list[tables.Column] = [
    ("pressure_scatter", "std(P)/mean(P)"), ("fraction_inside", "inside"), ("corner_fill", "corner fill"),
    ("isoperimetric_quotient", "4 pi A/L^2"), ("kinetic_energy", "E_kin"), ("outcome", "outcome")]
# SWIFT on the same test (128^2, cubic spline, eta 1.2348, t = 4), as issue 3 quotes it.
SWIFT_REFERENCE = """For reference, SWIFT (128^2, cubic spline, eta = 1.2348, t = 4; issue 3):

| SWIFT scheme | lattice | std(P)/mean(P) | inside | corner fill |
| --- | --- | --- | --- | --- |
| density-energy | exact | 0.041 | 0.971 | 0.15 |
| pressure-energy | exact | 0.004 | 0.996 | 0.83 |
| density-energy | 0.01 dx jitter | 0.042 | 0.966 | 0.45 |
| pressure-energy | 0.01 dx jitter | 0.0042 | 0.986 | 1.04 |
"""


@dataclass(frozen=True)
class ValidationPlan:
    """Resolutions, end times and sweeps of one validation set."""

    name: str
    square_resolution: int  # (a)
    square_end_time: float  # (a) and (c)
    square_times: tuple[float, ...]  # where (a) and (c) are tabulated
    kernels: tuple[str, ...]  # (a)
    comparison_resolution: int  # (b) and (c)
    moving_end_time: float  # (b)
    sweep_resolution: int  # (d)
    sweep_end_time: float
    sweep: tuple[tuple[str, tuple[float, ...]], ...]  # (spsph_variant, alpha_D values)
    sod_resolutions: tuple[int, ...]  # (e): n_left
    frame_interval: float  # frames of (a)-(d): only at the times the tables read


FULL = ValidationPlan("full", 128, 8.0, (4.0, 8.0), ("cubic_spline", "wendland_c4"), 64, 4.0, 64, 4.0,
                      (("summed", (0.0, 0.01, 0.03, 0.1, 0.3, 1.0)), ("integrated", (0.0, 0.1, 1.0))),
                      (100, 200, 400, 800), 1.0)
QUICK = ValidationPlan("quick", 32, 0.4, (0.2, 0.4), ("cubic_spline", "wendland_c4"), 16, 0.1, 16, 0.2,
                       (("summed", (0.0, 0.1)), ("integrated", (0.1,))), (50, 100), 0.1)


@dataclass
class Case:
    """One validation run: the table it belongs to, its row labels and the times it is tabulated at."""

    table: str  # "square", "alpha_sweep" or "sod"
    labels: dict
    times: tuple[float, ...]
    run: runs.SceneRun | None = None
    result: runs.RunResult | None = field(default=None, repr=False)


def validate(output_root: Path, plan: ValidationPlan = FULL) -> int:
    """Runs the plan and writes the tables; 0 when every run completed."""
    solver_path = solver.find_solver()
    methods = solver.list_methods(solver_path)
    out = output_root / "validation"
    cases = _square_cases(plan, methods, out) + _sweep_cases(plan, out) + _sod_cases(plan, methods, out)
    print(f"spsph validate ({plan.name}): {len(cases)} runs, {PARALLEL_RUNS} at a time, into {out}", flush=True)
    done = 0

    def finished(result: runs.RunResult) -> None:
        nonlocal done
        done += 1
        info = result.info
        print(f"[{done}/{len(cases)}] {result.run_dir}: {info.get('outcome', 'unknown')}, "
              f"{float(info.get('wall_time_s', math.nan)):.3g} s" + (f" ({info['message']})" if info.get("message")
                                                                    else ""), flush=True)

    results = runs.run_side_by_side([case.run for case in cases], solver_path, PARALLEL_RUNS, finished)
    for case, result in zip(cases, results):
        case.result = result
    written = [*_write_square_table(plan, [c for c in cases if c.table == "square"], out),
               *_write_sweep_table(plan, [c for c in cases if c.table == "alpha_sweep"], out),
               *_write_sod_table([c for c in cases if c.table == "sod"], out)]
    print("written: " + ", ".join(str(path) for path in written))
    incomplete = [str(case.result.run_dir) for case in cases if case.result.exit_code != 0]
    if incomplete:
        print(f"spsph validate: did not complete: {', '.join(incomplete)}", file=sys.stderr)
    return 1 if incomplete else 0


# -- the runs ----------------------------------------------------------------------------------------

def _prepare(case: Case, scene: str, options: runs.SceneOptions, run_dir: Path) -> Case:
    loaded, particles = runs.load_scene(scene, options, report=_quiet)
    case.run = runs.prepare_run(loaded, particles, run_dir, ["--threads", "1"])
    return case


def _quiet(message: str) -> None:
    """The scene builder's report, not shown for the many validation runs."""


def bulk_velocity_overrides(scene: str, velocity: tuple[float, ...]) -> dict:
    """Every region of the scene moving with `velocity` (region.<k>.velocity for k = 1, 2, ...)."""
    count = len(load_scene_file(scene).regions)
    return {f"region.{number}.velocity": list(velocity) for number in range(1, count + 1)}


def _square_cases(plan: ValidationPlan, methods: list[str], out: Path) -> list[Case]:
    """(a), then (c) with the resting runs of (b), then (b), in the order of the table."""
    folder = out / "square"
    cases = []
    for kernel in plan.kernels:
        for method in methods:
            labels = {"case": "seeded", "n": plan.square_resolution, "method": method, "kernel": kernel}
            options = runs.SceneOptions(n=plan.square_resolution, method=method, kernel=kernel,
                                        end_time=plan.square_end_time, output_interval=plan.frame_interval)
            cases.append(_prepare(Case("square", labels, plan.square_times), SQUARE_SCENE, options,
                                  folder / f"seeded_{plan.square_resolution}_{method}_{kernel}"))
    n = plan.comparison_resolution
    for lattice, jitter in (("seeded", None), ("exact lattice", 0.0)):
        for method in methods:
            labels = {"case": lattice, "n": n, "method": method, "kernel": "cubic_spline"}
            options = runs.SceneOptions(n=n, method=method, kernel="cubic_spline", end_time=plan.square_end_time,
                                        jitter=jitter, output_interval=plan.frame_interval)
            times = tuple(sorted({plan.moving_end_time, *plan.square_times})) if jitter is None else plan.square_times
            cases.append(_prepare(Case("square", labels, times), SQUARE_SCENE, options,
                                  folder / f"{'seeded' if jitter is None else 'exact'}_{n}_{method}_cubic_spline"))
    moving = bulk_velocity_overrides(SQUARE_SCENE, BULK_VELOCITY)
    for method in methods:
        labels = {"case": MOVING_CASE, "n": n, "method": method, "kernel": "cubic_spline"}
        options = runs.SceneOptions(n=n, method=method, kernel="cubic_spline", end_time=plan.moving_end_time,
                                    output_interval=plan.frame_interval, overrides=moving)
        cases.append(_prepare(Case("square", labels, (plan.moving_end_time,)), SQUARE_SCENE, options,
                              folder / f"moving_{n}_{method}"))
    return cases


def _sweep_cases(plan: ValidationPlan, out: Path) -> list[Case]:
    cases = []
    for variant, alphas in plan.sweep:
        for alpha in alphas:
            labels = {"variant": variant, "alpha_D": alpha, "n": plan.sweep_resolution}
            options = runs.SceneOptions(n=plan.sweep_resolution, method="spsph", end_time=plan.sweep_end_time,
                                        output_interval=plan.frame_interval, overrides={"method.diffusion.alpha": alpha,
                                                   "method.diffusion.variant": variant})
            cases.append(_prepare(Case("alpha_sweep", labels, (plan.sweep_end_time,)), SQUARE_SCENE, options,
                                  out / "alpha_sweep" / f"{variant}_alpha_{alpha:g}"))
    return cases


def _sod_cases(plan: ValidationPlan, methods: list[str], out: Path) -> list[Case]:
    cases = []
    for method in methods:
        for n_left in plan.sod_resolutions:
            case = Case("sod", {"method": method, "n_left": n_left}, ())
            cases.append(_prepare(case, SOD_SCENE, runs.SceneOptions(n=n_left, method=method),
                                  out / "sod" / f"{method}_{n_left}"))
    return cases


# -- the tables --------------------------------------------------------------------------------------

def _tabulated(case: Case, names: tuple[str, ...]) -> list[dict]:
    """One row per tabulated time: the case's labels, t, the metrics there and the outcome."""
    outcome = case.result.info.get("outcome", "unknown")
    return [{**case.labels, **row_at(case.result.metrics, time, names), "outcome": outcome}
            for time in case.times]


def _write_tables(out: Path, name: str, rows: list[dict], columns: list[tables.Column], heading: str,
                  notes: str) -> list[Path]:
    """<out>/<name>.csv and <name>.md (heading, the table, notes)."""
    write_rows_csv(out / f"{name}.csv", rows)
    tables.write_text(out / f"{name}.md", f"# {heading}\n\n{tables.markdown_table(rows, columns)}\n\n{notes}")
    return [out / f"{name}.md", out / f"{name}.csv"]


def _write_square_table(plan: ValidationPlan, cases: list[Case], out: Path) -> list[Path]:
    rows = [row for case in cases for row in _tabulated(case, square.METRIC_NAMES)]
    for row in rows:
        row["note"] = "†" if row["case"] == MOVING_CASE else ""
    columns = [("case", "case"), ("note", ""), ("n", "n"), ("method", "method"), ("kernel", "kernel"),
               ("time", "t"), *SQUARE_METRIC_COLUMNS]
    n = plan.comparison_resolution
    notes = (f"Validation set '{plan.name}'. Seeded: every particle displaced by up to 0.01 spacing (fixed seed, "
             f"the scene's); exact lattice: no displacement. Both kernels at eta = 1.2348 (~15 neighbours with "
             f"the cubic spline, ~23 with Wendland C4). Corner fill is divided by its value at t = 0.\n\n"
             f"† moving: bulk velocity {BULK_VELOCITY} in every region, metrics after removing the drift, at "
             f"{n}^2 to t = {plan.moving_end_time:g}. The signal velocity depends only on relative velocities, "
             f"so the time step does not shrink with the bulk speed ({_step_ratio_text(cases, n)}). Compare "
             f"with the resting seeded {n}^2 rows at t = {plan.moving_end_time:g}.\n\n" + SWIFT_REFERENCE)
    return _write_tables(out, "square_table", rows, columns, "Hydrostatic square: metrics", notes)


def _step_ratio_text(cases: list[Case], n: int) -> str:
    """The measured steps per unit time of the moving runs over those of the resting seeded n^2 runs."""
    def rate(case: Case) -> float:
        steps = float(case.result.info.get("steps", math.nan))
        return steps / case.run.particles.parameters["end_time"]

    resting = {case.labels["method"]: case for case in cases
               if case.labels["case"] == "seeded" and case.labels["n"] == n}
    ratios = [f"{case.labels['method']} {rate(case) / rate(resting[case.labels['method']]):.3g}x"
              for case in cases if case.labels["case"] == MOVING_CASE and case.labels["method"] in resting]
    return "measured steps per unit time, moving over resting: " + ", ".join(ratios) if ratios else "not measured"


def _write_sweep_table(plan: ValidationPlan, cases: list[Case], out: Path) -> list[Path]:
    rows = [row for case in cases for row in _tabulated(case, square.METRIC_NAMES)]
    columns = [("variant", "spsph_variant"), ("alpha_D", "alpha_D"), ("n", "n"), ("time", "t"),
               *SQUARE_METRIC_COLUMNS]
    notes = (f"Validation set '{plan.name}'. SPSPH on the seeded hydrostatic square, cubic spline, "
             f"eta = 1.2348; D = alpha_D h c_s. std(P)/mean(P) over all particles.\n")
    return _write_tables(out, "alpha_sweep", rows, columns, "SPSPH diffusion sweep (hydrostatic square)", notes)


def _write_sod_table(cases: list[Case], out: Path) -> list[Path]:
    rows = []
    series: dict[str, tuple[list[float], list[float]]] = {}
    for case in cases:
        end_time = case.run.particles.parameters["end_time"]
        l1 = row_at(case.result.metrics, end_time, ("l1_density",))["l1_density"]
        rows.append({**case.labels, "time": end_time, "l1_density": l1,
                     "outcome": case.result.info.get("outcome", "unknown")})
        resolution, error = series.setdefault(case.labels["method"], ([], []))
        resolution.append(case.labels["n_left"])
        error.append(l1)
    orders = {method: _order(resolution, error) for method, (resolution, error) in series.items()}
    for row in rows:
        row["order"] = orders[row["method"]]
    write_rows_csv(out / "sod_convergence.csv", rows)
    reference = load_scene_file(SOD_SCENE).reference.get("ssph_l1_density", {})
    reference_series = (("1D grad-h SSPH (reference)", reference["particles_in_left_half"], reference["l1"])
                        if reference else None)
    plots.convergence_png(series, out / "sod_convergence.png", reference_series,
                          x_label="n_left (particles in [0, 0.5))", y_label="L1(density) at t = 0.2")
    resolutions = sorted({case.labels["n_left"] for case in cases})
    table_rows = [{"method": method, **{str(n): dict(zip(*series[method])).get(n, math.nan) for n in resolutions},
                   "order": orders[method]} for method in series]
    columns = [("method", "method"), *[(str(n), f"L1, n_left = {n}") for n in resolutions],
               ("order", "fitted order")]
    text = (f"# Sod shock tube: L1(density) at t = 0.2 and its order of convergence\n\n"
            f"{tables.markdown_table(table_rows, columns)}\n\nL1 over the particles in [0, 1] against the exact "
            f"Riemann solution; order p from the least-squares fit L1 ~ n_left^-p. A 1D grad-h SSPH (docs/method.md, "
            f"M4, alpha 1, beta 3): {_reference_text(reference)}.\n")
    tables.write_text(out / "sod_convergence.md", text)
    return [out / "sod_convergence.md", out / "sod_convergence.csv", out / "sod_convergence.png"]


def _order(resolution: list[float], error: list[float]) -> float:
    finite = [(n, e) for n, e in zip(resolution, error) if math.isfinite(e) and e > 0.0]
    return sod.convergence_order(*zip(*finite)) if len(finite) >= 2 else math.nan


def _reference_text(reference: dict) -> str:
    if not reference:
        return "none in the scene"
    return ", ".join(f"{e:g} at {n}" for n, e in zip(reference["particles_in_left_half"], reference["l1"]))
