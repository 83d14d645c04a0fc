"""Free surfaces and liquids: the elliptical drop, the water column, the dam break and the gas disc in a thin
atmosphere, run for every method with and without an atmosphere, scored against their references, and
every outcome (failures included) recorded as one CSV row (the stability map's data).

    from spsph.studies import liquids
    rows = liquids.run_matrix(output_root, cases=liquids.TEST_CASES)   # writes liquids.csv

`spsph liquids` runs the full set (run_study).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from .. import frames, runs, solver
from ..analysis import max_pressure_clamps, references, write_rows_csv
from ..plots import save_png
from ..scene import SCENES_DIR, build_particles, load_scene

SCENES = SCENES_DIR  # the shipped scenes
CSV_COLUMNS = ("case", "scene", "method", "atmosphere", "particles", "outcome", "failure", "message", "time",
               "steps", "pressure_clamps", "wall_crossings", "atmosphere_escaped", "metric", "value", "reference",
               "error", "tolerance", "within_tolerance", "central_pressure_over_rho", "central_pressure_reference",
               "wall_time_s")


# -- references ------------------------------------------------------------------------------------------

def elliptical_drop_reference(t_end: float) -> tuple[float, float]:
    """(a, p_c / rho) at t_end of Monaghan's (1994) drop with A(0) = 100: p_c / rho = 1/2 a^2 (A^2 - dA/dt)
    (Monaghan 1994; docs/method.md, reference values), from the ODE of references.monaghan_state."""
    state = references.monaghan_state(100.0, np.array([t_end]))[0]
    big_a, a = state
    return float(a), float(0.5 * a**2 * (big_a**2 - references.monaghan_rates(state)[0]))


# -- cases -----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Case:
    """One scene at one resolution and time, with or without a thin atmosphere."""

    name: str
    scene: str
    overrides: dict = field(default_factory=dict)
    atmosphere_ratio: float | None = None  # thin-atmosphere density ratio; None: vacuum (no atmosphere)
    atmosphere_pressure: float = 0.0


def scene_with_atmosphere(case: Case, folder: Path) -> Path:
    """The case's scene file, with an [atmosphere] table appended when it has one: an ideal gas (gamma 1.4)
    of density ratio epsilon at the case's near-zero pressure, a shell as thick as the kernel support."""
    source = (SCENES / f"{case.scene}.toml").read_text()
    if case.atmosphere_ratio is not None:
        source += ("\n[[material]]\nname = \"thin_air\"\neos = \"ideal_gas\"\ngamma = 1.4\n\n"
                   f"[atmosphere]\nmaterial = \"thin_air\"\ndensity_ratio = {case.atmosphere_ratio!r}\n"
                   f"pressure = {case.atmosphere_pressure!r}\n")
        source = _name_materials(source)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{case.scene}.toml"
    path.write_text(source)
    return path


def _name_materials(source: str) -> str:
    """Regions, walls and domain walls of a one-material scene name it once a second material is added."""
    first = re.search(r"\[\[material\]\]\s*\n\s*name\s*=\s*(\"[^\"]+\")", source)
    if first is None:
        return source
    material = first.group(1)
    source = re.sub(r"^(\[\[(?:region|wall)\]\])[^\n]*$", rf"\1\nmaterial = {material}", source, flags=re.M)
    return re.sub(r"^\[domain\][^\n]*$", f"[domain]\nwall_material = {material}", source, count=1, flags=re.M)


# -- failure detection and metrics -----------------------------------------------------------------------

def classify_failure(info: dict) -> str:
    """A short name for how a run ended: none, non_finite, invalid_state (a value the EoS rejects, such as a
    negative internal energy), smoothing_length, left_box, dt_floor, volume_weight, non_positive, no_run (bad
    input or crash) or other."""
    outcome = info.get("outcome")
    if outcome == "completed":
        return "none"
    message = str(info.get("message", ""))
    for key, name in (("not finite", "non_finite"), ("nan", "non_finite"), ("smoothing length", "smoothing_length"),
                      ("left the open box", "left_box"), ("time step", "dt_floor"),
                      ("volume weight", "volume_weight"), ("expected positive", "non_positive"),
                      ("invalid for the material's EoS", "invalid_state")):
        if key in message:
            return name
    return "no_run" if outcome == "no_run_json" else "other"


@dataclass
class Frames:
    """First and last frame of a run, with each particle's region name (by particle id)."""

    first: dict
    last: dict
    last_time: float
    region_of: dict  # particle id -> region name
    count: int = 2  # frames the run wrote (1: it stopped before its first output time)

    def regions(self, frame: dict) -> np.ndarray:
        return np.array([self.region_of[int(i)] for i in frame["particle_id"]])


def _frames(run_dir: Path, particles) -> Frames | None:
    try:
        entries = frames.read_pvd(run_dir)
    except (FileNotFoundError, ValueError):
        return None
    region_of = {int(pid): particles.region_names[int(rid)]
                 for pid, rid in zip(particles.particle_id, particles.region_id)}
    return Frames(frames.read_frame(entries[0].path), frames.read_frame(entries[-1].path), entries[-1].time,
                  region_of, len(entries))


def _fluid_mask(names: np.ndarray) -> np.ndarray:
    return np.array([not (n.startswith("wall:") or n == "atmosphere") for n in names])


def wall_crossings(fr: Frames, lower: np.ndarray, upper: np.ndarray) -> int:
    """Fluid particles outside the tank's inner faces [lower, upper] (x and the floor) in the last frame."""
    names = fr.regions(fr.last)
    fluid = fr.last["position"][_fluid_mask(names)]
    outside = (fluid[:, 0] < lower[0]) | (fluid[:, 0] > upper[0]) | (fluid[:, 1] < lower[1])
    return int(np.count_nonzero(outside))


def atmosphere_escaped(fr: Frames, spacing: float) -> float | None:
    """Fraction of atmosphere particles that moved more than 5 spacings from where they started, by the last
    frame; None where it cannot be measured: no atmosphere, or no frame after the first."""
    names_first = fr.regions(fr.first)
    names_last = fr.regions(fr.last)
    if not np.any(names_first == "atmosphere") or fr.count < 2:
        return None
    start = {int(i): r for i, r, n in zip(fr.first["particle_id"], fr.first["position"], names_first)
             if n == "atmosphere"}
    moved = [np.linalg.norm(r - start[int(i)]) > 5.0 * spacing
             for i, r, n in zip(fr.last["particle_id"], fr.last["position"], names_last) if n == "atmosphere"]
    return float(np.mean(moved)) if moved else 0.0


def elliptical_drop_metric(fr: Frames, _: dict) -> tuple[str, float, float]:
    """a(t) = a(0) sqrt(<x^2>(t) / <x^2>(0)) over the liquid (a uniform ellipse has <x^2> = a^2 / 4)."""
    x0 = fr.first["position"][_fluid_mask(fr.regions(fr.first)), 0]
    x1 = fr.last["position"][_fluid_mask(fr.regions(fr.last)), 0]
    value = math.sqrt(float(np.mean(x1**2)) / float(np.mean(x0**2)))
    return "semi_axis_a", value, elliptical_drop_reference(fr.last_time)[0]


def elliptical_drop_central_pressure(fr: Frames) -> tuple[float, float]:
    """(measured, Monaghan) p_c / rho at the last frame: the mean of P / (rho (1 - s^2)) over the liquid with
    s^2 = (x / a)^2 + (y a)^2 < 0.2^2, a the ODE's semi-axis; exact for the analytic field p = p_c (1 - s^2)
    (Monaghan 1994: p_c / rho = 1/2 a^2 (A^2 - dA/dt))."""
    a, reference = elliptical_drop_reference(fr.last_time)
    mask = _fluid_mask(fr.regions(fr.last))
    position = fr.last["position"][mask]
    s2 = (position[:, 0] / a) ** 2 + (position[:, 1] * a) ** 2
    inside = s2 < 0.2**2
    measured = fr.last["pressure"][mask][inside] / (fr.last["density"][mask][inside] * (1.0 - s2[inside]))
    return (float(np.mean(measured)) if measured.size else math.nan), reference


def elliptical_drop_area(fr: Frames) -> float:
    """sqrt(<x^2> <y^2>) at the last frame over its value at the first: 1 for an incompressible affine strain,
    > 1 where the discrete divergence misses part of the stretch."""
    def moment(frame: dict) -> float:
        position = frame["position"][_fluid_mask(fr.regions(frame))]
        return math.sqrt(float(np.mean(position[:, 0] ** 2)) * float(np.mean(position[:, 1] ** 2)))
    return moment(fr.last) / moment(fr.first)


def water_column_metric(fr: Frames, case_info: dict) -> tuple[str, float, float]:
    """Mean |P - rho0 g (H - y)| / (rho0 g H) of the liquid below its top three layers (reference 0)."""
    rho0, g, height, spacing = case_info["rho0"], case_info["g"], case_info["height"], case_info["spacing"]
    mask = _fluid_mask(fr.regions(fr.last))
    y = fr.last["position"][mask, 1]
    pressure = fr.last["pressure"][mask]
    deep = y < height - 3.0 * spacing
    error = np.mean(np.abs(pressure[deep] - rho0 * g * (height - y[deep]))) / (rho0 * g * height)
    return "hydrostatic_pressure_error", float(error), 0.0


def dam_break_metric(fr: Frames, case_info: dict) -> tuple[str, float, float]:
    """Surge front Z/a (the liquid's largest x over a) at the run's end against Martin & Moyce (1952),
    interpolated at T = t sqrt(2 g / a)."""
    a, g = case_info["a"], case_info["g"]
    mask = _fluid_mask(fr.regions(fr.last))
    front = float(np.max(fr.last["position"][mask, 0])) / a
    data = np.array(case_info["surge_front"])
    t_scaled = fr.last_time * math.sqrt(2.0 * g / a)
    return "surge_front_z_over_a", front, float(np.interp(t_scaled, data[:, 0], data[:, 1]))


def gas_disc_metric(fr: Frames, _: dict) -> tuple[str, float, float]:
    """RMS of rho / 1 - 1 over the disc's particles: 0 when the interface stays sharp and the disc at rest."""
    names = fr.regions(fr.last)
    density = fr.last["density"][names == "disc"]
    return "disc_density_rms_error", float(np.sqrt(np.mean((density - 1.0) ** 2))), 0.0


METRICS = {"elliptical_drop": elliptical_drop_metric, "water_column": water_column_metric,
           "dam_break": dam_break_metric, "gas_disc_in_thin_atmosphere": gas_disc_metric}
# Tolerance of each metric (relative error for the drop and the dam break, absolute for the others).
TOLERANCES = {"elliptical_drop": 0.01, "water_column": 0.05, "dam_break": 0.05, "gas_disc_in_thin_atmosphere": 0.1}


def _case_info(scene) -> dict:
    info = dict(scene.reference)
    if scene.gravity is not None:
        info["g"] = float(np.linalg.norm(scene.gravity))
    info["spacing"] = scene.resolution.spacing
    water = scene.materials[0].parameters
    info["rho0"] = water.get("rho0", 1.0)
    for region in scene.regions:
        bounds = region.shape.bounds()
        if bounds is not None and scene.name == "water_column":
            info["height"] = float(bounds[1][1])
    return info


def _atmosphere_label(particles) -> str:
    """"vacuum", or the atmosphere's median density over the other fluid's, to 3 digits (the [atmosphere]
    shell, or a region named atmosphere, as in the gas disc)."""
    names = np.array(particles.region_names)[particles.region_id]
    atmosphere = names == "atmosphere"
    fluid = _fluid_mask(names)
    if not np.any(atmosphere) or not np.any(fluid):
        return "vacuum"
    ratio = float(np.median(particles.density[atmosphere]) / np.median(particles.density[fluid]))
    return f"{ratio:.3g}"


def run_case(case: Case, method: str, output_root: Path, threads: int = 1) -> dict:
    """Builds, runs and scores one case with one method; never raises for a failing run."""
    folder = output_root / case.name / method
    scene = load_scene(scene_with_atmosphere(case, folder)).with_overrides({**case.overrides, "method.name": method})
    particles = build_particles(scene, report=lambda _: None)
    particles.parameters["threads"] = threads
    info = runs.execute(runs.prepare_run(scene, particles, folder), solver.find_solver()).info
    row = {"case": case.name, "scene": case.scene, "method": method,
           "atmosphere": _atmosphere_label(particles),
           "particles": particles.count, "outcome": info.get("outcome", "unknown"),
           "failure": classify_failure(info), "message": str(info.get("message", ""))[:200],
           "time": info.get("time", ""), "steps": info.get("steps", ""),
           "pressure_clamps": max_pressure_clamps(folder), "wall_time_s": info.get("wall_time_s", "")}
    fr = _frames(folder, particles)
    tolerance = TOLERANCES[case.scene]
    row.update(wall_crossings="", atmosphere_escaped="", metric="", value="", reference="", error="",
               tolerance=tolerance, within_tolerance=False, central_pressure_over_rho="",
               central_pressure_reference="")
    if fr is None:
        return row
    case_info = _case_info(scene)
    if scene.walls or any(face.kind == "wall" for face in scene.domain.faces):
        inner_lower = np.array(scene.domain.lower) if case.scene == "dam_break" else np.zeros(3)
        inner_upper = np.array(scene.domain.upper) if case.scene == "dam_break" else np.array([1.0, 1.0, 0.0])
        row["wall_crossings"] = wall_crossings(fr, inner_lower, inner_upper)
    escaped = atmosphere_escaped(fr, scene.resolution.spacing)
    row["atmosphere_escaped"] = "" if escaped is None else escaped
    if case.scene == "elliptical_drop":
        row["central_pressure_over_rho"], row["central_pressure_reference"] = elliptical_drop_central_pressure(fr)
    name, value, reference = METRICS[case.scene](fr, case_info)
    error = abs(value - reference) / abs(reference) if reference != 0.0 else abs(value)
    finite = math.isfinite(value)
    row.update(metric=name, value=value, reference=reference, error=error if finite else math.inf,
               within_tolerance=bool(finite and error <= tolerance and row["failure"] == "none"
                                     and not row["wall_crossings"]))
    return row


def run_matrix(output_root: Path, cases: tuple[Case, ...], methods: list[str] | None = None,
               threads: int = 1) -> list[dict]:
    """Every case with every method; rewrites <output_root>/liquids.csv (atomically) after each run, so that
    a long matrix leaves its finished rows behind; returns the rows."""
    methods = methods or solver.list_methods()
    output_root.mkdir(parents=True, exist_ok=True)
    rows: list[dict] = []
    for case in cases:
        for method in methods:
            rows.append(run_case(case, method, output_root, threads))
            write_csv(output_root / "liquids.csv", rows)
    return rows


def write_csv(target: Path, rows: list[dict], columns: tuple[str, ...] | list[str] = CSV_COLUMNS) -> None:
    """The rows as CSV (columns: the matrix's by default), written atomically (analysis.write_rows_csv)."""
    write_rows_csv(target, rows, columns)


def best(rows: list[dict], case: str) -> dict:
    """The completed row of a case with the smallest metric error."""
    candidates = [r for r in rows if r["case"] == case and r["failure"] == "none" and r["error"] != ""]
    return min(candidates, key=lambda r: r["error"])


# Tiny versions for the test suite (seconds each) and the fuller validation set. The atmosphere's pressure is
# 0.1 epsilon rho0 c0^2 (near zero: 1e-4 of the liquid's stiffness at epsilon = 1e-3), so that its sound speed
# stays 0.37 c0 whatever epsilon. The atmosphere cases write frames at a fifth or less of the earliest failure
# time seen, so that a run blown apart within a millisecond still leaves frames after its start, from which
# the escaped fraction is measured.
_DROP_ATMOSPHERE_PRESSURE = 0.1 * 1e-3 * 1.0 * 1400.0**2
_COLUMN = {"scene.output_interval": 0.25, "method.viscosity.alpha": 0.1}
TEST_CASES = (
    Case("elliptical_drop_vacuum", "elliptical_drop", {"resolution.spacing": 0.05}),
    Case("elliptical_drop_atmosphere_1e-3", "elliptical_drop",
         {"resolution.spacing": 0.1, "scene.output_interval": 5e-5}, 1e-3, _DROP_ATMOSPHERE_PRESSURE),
    Case("water_column_vacuum", "water_column", {"resolution.spacing": 0.1, "scene.end_time": 0.5, **_COLUMN}),
    Case("dam_break_vacuum", "dam_break",
         {"resolution.spacing": 0.0057, "scene.end_time": 0.05, "scene.output_interval": 0.025}),
    Case("gas_disc_1e-3", "gas_disc_in_thin_atmosphere",
         {"resolution.particles_per_unit_length": 24, "scene.end_time": 0.05, "scene.output_interval": 0.025}),
    Case("gas_disc_1e-6", "gas_disc_in_thin_atmosphere",
         {"resolution.particles_per_unit_length": 24, "define.contrast": 1e-6, "scene.end_time": 0.005,
          "scene.output_interval": 0.0025}),
)
_DAM = {"scene.end_time": 0.161, "scene.output_interval": 0.0161}  # T = t sqrt(2 g / a) = 3 at t = 0.161 s
VALIDATION_CASES = (
    Case("elliptical_drop_vacuum", "elliptical_drop", {"resolution.spacing": 0.025}),
    Case("elliptical_drop_atmosphere_1e-3", "elliptical_drop",
         {"resolution.spacing": 0.025, "scene.output_interval": 4e-5}, 1e-3, _DROP_ATMOSPHERE_PRESSURE),
    Case("water_column_vacuum", "water_column", {"resolution.spacing": 0.05, "scene.end_time": 1.0, **_COLUMN}),
    Case("water_column_atmosphere_1e-3", "water_column",
         {"resolution.spacing": 0.05, "scene.end_time": 1.0, **_COLUMN, "scene.output_interval": 0.001}, 1e-3,
         0.1 * 1e-3 * 1000.0 * 44.29**2),
    Case("dam_break_vacuum", "dam_break", {"resolution.spacing": 0.0028575, **_DAM}),
    Case("dam_break_vacuum_a40", "dam_break", {"resolution.spacing": 0.00142875, **_DAM}),  # resolution study
    Case("dam_break_atmosphere_1e-3", "dam_break",
         {"resolution.spacing": 0.0028575, **_DAM, "scene.output_interval": 0.0002}, 1e-3,
         0.1 * 1e-3 * 1000.0 * 15.0**2),
    # The same three liquids in a 1e-6 atmosphere (the lower contrast), at the same sizes and cadences.
    Case("elliptical_drop_atmosphere_1e-6", "elliptical_drop",
         {"resolution.spacing": 0.025, "scene.output_interval": 4e-5}, 1e-6, 0.1 * 1e-6 * 1.0 * 1400.0**2),
    Case("water_column_atmosphere_1e-6", "water_column",
         {"resolution.spacing": 0.05, "scene.end_time": 1.0, **_COLUMN, "scene.output_interval": 0.001}, 1e-6,
         0.1 * 1e-6 * 1000.0 * 44.29**2),
    Case("dam_break_atmosphere_1e-6", "dam_break",
         {"resolution.spacing": 0.0028575, **_DAM, "scene.output_interval": 0.0002}, 1e-6,
         0.1 * 1e-6 * 1000.0 * 15.0**2),
    Case("gas_disc_1e-3", "gas_disc_in_thin_atmosphere", {}),
    Case("gas_disc_1e-6", "gas_disc_in_thin_atmosphere", {"define.contrast": 1e-6, "scene.end_time": 0.02,
                                                          "scene.output_interval": 0.01}),
)


# The drop's error against the number of neighbours (WCSPH, 40 per radius): constant h on a lattice that the
# strain stretches 2x along y; alpha 0 isolates the kernel sums, alpha 0.1 adds PySPH's viscosity.
ETA_STUDY_ETAS = (1.2348, 1.6, 2.0, 2.5, 3.0)
ETA_STUDY_ALPHAS = (0.0, 0.01, 0.1)


def eta_study(output_root: Path, spacing: float = 0.025, method: str = "wcsph", threads: int = 1) -> list[dict]:
    """The elliptical drop at each eta and alpha of ETA_STUDY_*: a(0.0076) error, the area drift and p_c / rho;
    writes elliptical_drop_eta.csv and elliptical_drop_eta.png under output_root."""
    rows = []
    for alpha in ETA_STUDY_ALPHAS:
        for eta in ETA_STUDY_ETAS:
            case = Case(f"eta_study/alpha_{alpha:g}_eta_{eta:g}", "elliptical_drop",
                        {"resolution.spacing": spacing, "method.eta": eta, "method.viscosity.alpha": alpha})
            row = run_case(case, method, output_root, threads)
            folder = output_root / case.name / method
            scene = load_scene(folder / "elliptical_drop.toml").with_overrides({**case.overrides,
                                                                                "method.name": method})
            fr = _frames(folder, build_particles(scene, report=lambda _: None))
            rows.append({"eta": eta, "alpha": alpha, "outcome": row["outcome"], "a": row["value"],
                         "a_reference": row["reference"], "error": row["error"],
                         "area_ratio": elliptical_drop_area(fr) if fr is not None else "",
                         "central_pressure_over_rho": row["central_pressure_over_rho"],
                         "central_pressure_reference": row["central_pressure_reference"]})
    write_csv(output_root / "elliptical_drop_eta.csv", rows, list(rows[0]))
    _plot_eta_study(rows, output_root / "elliptical_drop_eta.png")
    return rows


def _plot_eta_study(rows: list[dict], target: Path) -> None:
    figure = Figure(figsize=(10, 4))
    left, right = figure.add_subplot(1, 2, 1), figure.add_subplot(1, 2, 2)
    for alpha in ETA_STUDY_ALPHAS:
        mine = [r for r in rows if r["alpha"] == alpha and r["error"] != ""]
        etas = [r["eta"] for r in mine]
        left.plot(etas, [100.0 * (r["a"] / r["a_reference"] - 1.0) for r in mine], "o-", label=f"alpha {alpha:g}")
        right.plot(etas, [r["central_pressure_over_rho"] for r in mine], "o-", label=f"alpha {alpha:g}")
    left.axhspan(-1.0, 1.0, color="0.9", label="1 % goal")
    left.set_xlabel("eta")
    left.set_ylabel("a(0.0076) / a_Monaghan - 1 [%]")
    left.legend()
    right.axhline(rows[0]["central_pressure_reference"], color="k", ls="--", label="Monaghan 1222")
    right.set_xlabel("eta")
    right.set_ylabel("p_c / rho at t = 0.0076")
    right.legend()
    figure.suptitle("Elliptical drop, WCSPH, 40 particles per radius")
    figure.tight_layout()
    save_png(figure, target)


# Martin & Moyce's (1952, Fig. 3) smaller column, a = 1.125 in (via PySPH's db_exp_data.py): (T, Z/a). The
# scene scores the a = 2.25 in series; the two differ by 4.2 % at T = 2.98 (the experiment's own spread).
MARTIN_MOYCE_SMALL_COLUMN = ((0.849, 1.245), (1.212, 1.443), (1.602, 1.884), (2.283, 2.689), (2.950, 3.728),
                             (3.598, 4.528), (3.905, 4.999), (4.592, 5.841), (4.961, 6.271), (5.316, 6.717))
# A published particle simulation of the same collapse, released at once as here: Koshizuka & Oka's MPS (1996,
# Nucl. Sci. Eng. 123, 421, their collapse figure; digitized in PySPH's db_exp_data.py, as the Martin & Moyce
# series are): (T, Z/a).
KOSHIZUKA_OKA_MPS = ((0.000, 1.002), (0.227, 1.019), (0.416, 1.091), (0.591, 1.205), (0.778, 1.351),
                     (0.958, 1.512), (1.095, 1.637), (1.226, 1.771), (1.381, 1.931), (1.536, 2.100),
                     (1.684, 2.268), (1.858, 2.480), (2.043, 2.707), (2.278, 3.004), (2.451, 3.251),
                     (2.604, 3.481), (2.752, 3.700), (2.943, 3.997))
# WCSPH's surge front against the wall condition and DualSPHysics' defaults (CaseDambreakVal2D: h = sqrt(2) dp,
# i.e. eta = 2 h / (gamma_K dp) = 1.49 for the Wendland C2; c0 = coefsound 20 x sqrt(g H) = 21.2 m/s), at
# a/20, a/40 and a/80, to T = 3.
DAM_STUDY_VARIANTS = {"scene": {}, "free_slip": {"method.wall_slip": "free_slip"},
                      "dualsphysics_defaults": {"method.eta": 1.49, "material.1.c0": 21.2}}
DAM_STUDY_SPACINGS = {"a/20": 0.0028575, "a/40": 0.00142875, "a/80": 0.000714375}
DAM_STUDY_COLUMNS = ("variant", "resolution", "outcome", "T", "z_over_a", "reference_2_25in", "error_2_25in",
                     "reference_1_125in", "error_1_125in", "largest_error_2_25in_to_T", "release_delay_T",
                     "release_delay_ms", "largest_error_after_delay", "largest_difference_from_mps",
                     "wall_crossings")


def front_curve_errors(times: np.ndarray, fronts: np.ndarray, data: np.ndarray) -> np.ndarray:
    """Relative error of the front Z/a at each of the data's (T, Z/a) points inside the run (linear in T)."""
    inside = data[(data[:, 0] >= times[0]) & (data[:, 0] <= times[-1])]
    return np.interp(inside[:, 0], times, fronts) / inside[:, 1] - 1.0


def release_delay(times: np.ndarray, fronts: np.ndarray, data: np.ndarray) -> tuple[float, float]:
    """The delay dT (in T) that, added to the run's times, best fits the data inside the run (least squares in
    relative error, scanned in steps of 0.001), and the largest relative error left at that delay: the fit of an
    experiment whose release took time to an instantaneous one. A diagnostic, never applied to the scores."""
    delays = np.arange(0.0, 0.5 + 5e-4, 0.001)
    misfit = [float(np.sum(front_curve_errors(times + d, fronts, data) ** 2)) for d in delays]
    best = float(delays[int(np.argmin(misfit))])
    return best, float(np.max(np.abs(front_curve_errors(times + best, fronts, data))))


def dam_break_fronts(run_dir: Path, case: Case, method: str) -> tuple[np.ndarray, np.ndarray]:
    """(T, Z/a) of every frame of a dam-break run, Z the largest x of the liquid."""
    scene = load_scene(run_dir / "dam_break.toml").with_overrides({**case.overrides, "method.name": method})
    particles = build_particles(scene, report=lambda _: None)
    region_of = {int(pid): particles.region_names[int(rid)]
                 for pid, rid in zip(particles.particle_id, particles.region_id)}
    a, g = scene.reference["a"], scene.reference["g"]
    times, fronts = [], []
    for entry in frames.read_pvd(run_dir):
        frame = frames.read_frame(entry.path)
        names = np.array([region_of[int(i)] for i in frame["particle_id"]])
        times.append(entry.time * math.sqrt(2.0 * g / a))
        fronts.append(float(np.max(frame["position"][_fluid_mask(names), 0]) - scene.domain.lower[0]) / a)
    return np.array(times), np.array(fronts)


def dam_break_study(output_root: Path, method: str = "wcsph", threads: int = 1) -> list[dict]:
    """WCSPH's dam break at each of DAM_STUDY_SPACINGS x DAM_STUDY_VARIANTS to T = 3: Z/a against both Martin &
    Moyce series; writes dam_break_study.csv and dam_break_front.png under output_root."""
    rows, curves = [], {}
    small = np.array(MARTIN_MOYCE_SMALL_COLUMN)
    mps = np.array(KOSHIZUKA_OKA_MPS)
    reference = load_scene("dam_break").reference
    large = np.array(reference["surge_front"])
    time_unit = math.sqrt(2.0 * reference["g"] / reference["a"])  # T per second
    for label, spacing in DAM_STUDY_SPACINGS.items():
        for variant, overrides in DAM_STUDY_VARIANTS.items():
            case = Case(f"dam_study/{variant}_{label.replace('/', '')}", "dam_break",  # frames every 0.03 in T
                        {"resolution.spacing": spacing, **_DAM, "scene.output_interval": 0.00161, **overrides})
            row = run_case(case, method, output_root, threads)
            result = {"variant": variant, "resolution": label, "outcome": row["outcome"],
                      "wall_crossings": row["wall_crossings"]}
            if row["value"] != "":
                times, fronts = curves[f"{variant}, {label}"] = dam_break_fronts(output_root / case.name / method,
                                                                                case, method)
                small_reference = float(np.interp(times[-1], small[:, 0], small[:, 1]))
                delay, left = release_delay(times, fronts, large)
                result.update(T=float(times[-1]), z_over_a=row["value"], reference_2_25in=row["reference"],
                              error_2_25in=row["error"], reference_1_125in=small_reference,
                              error_1_125in=abs(row["value"] - small_reference) / small_reference,
                              largest_error_2_25in_to_T=float(np.max(np.abs(front_curve_errors(times, fronts,
                                                                                               large)))),
                              release_delay_T=delay, release_delay_ms=1e3 * delay / time_unit,
                              largest_error_after_delay=left,
                              largest_difference_from_mps=float(np.max(np.abs(front_curve_errors(times, fronts,
                                                                                                 mps)))))
            rows.append(result)
    write_csv(output_root / "dam_break_study.csv", rows, DAM_STUDY_COLUMNS)
    plot_dam_break_study(curves, rows, (large, small, mps), output_root / "dam_break_front.png")
    return rows


def plot_dam_break_study(curves: dict, rows: list[dict], references: tuple, target: Path) -> None:
    """The study's fronts against both Martin & Moyce series (large, small) and Koshizuka & Oka's MPS (mps), and
    the finest scene run moved by its fitted release delay (thin black), which shows the hypothesis; the scores
    never use it."""
    large, small, mps = references
    figure = Figure(figsize=(6, 4.5))
    ax = figure.add_subplot()
    ax.plot(mps[:, 0], mps[:, 1], "x", color="0.4", label="Koshizuka & Oka MPS (1996)")
    for series, marker, name in ((large, "ks", "Martin & Moyce a = 2.25 in"), (small, "k^", "a = 1.125 in")):
        inside = series[:, 0] <= 3.2
        ax.plot(series[inside, 0], series[inside, 1], marker, label=name)
    colours = {variant: f"C{k}" for k, variant in enumerate(DAM_STUDY_VARIANTS)}
    for name, (times, fronts) in curves.items():
        ax.plot(times, fronts, {"a/20": ":", "a/40": "--", "a/80": "-"}[name.split(", ")[1]],
                color=colours[name.split(",")[0]], label=f"WCSPH {name}")
    finest = list(DAM_STUDY_SPACINGS)[-1]
    if f"scene, {finest}" in curves:  # the finest scene run has a front curve, so its row has the delay
        times, fronts = curves[f"scene, {finest}"]
        delay = next(r["release_delay_T"] for r in rows if r["variant"] == "scene" and r["resolution"] == finest)
        ax.plot(times + delay, fronts, "k-", linewidth=0.8, label=f"scene, {finest}, {delay:.3f} later (fitted)")
    ax.set_xlabel("T = t sqrt(2 g / a)")
    ax.set_ylabel("Z / a")
    ax.legend(fontsize=7)
    figure.tight_layout()
    save_png(figure, target)


def run_study(output_root: Path, quick: bool = False, studies_only: bool = False,
              report: Callable[[str], None] = print) -> None:
    """`spsph liquids`: the elliptical drop, the water column, the dam break and the gas disc in a thin
    atmosphere, with every method the solver lists, with and without an atmosphere, each scored against its
    reference: <out>/liquids.csv, one row per run (failures included; TEST_CASES when quick, else
    VALIDATION_CASES), one line per run on the terminal; then (unless quick) the drop's eta and alpha study
    (elliptical_drop_eta.csv, .png) and the dam break's resolution study (dam_break_study.csv,
    dam_break_front.png); with studies_only, those alone."""
    if not studies_only:
        for result in run_matrix(output_root, TEST_CASES if quick else VALIDATION_CASES):
            report(",".join(str(result[key]) for key in ("case", "method", "outcome", "failure", "value", "reference",
                                                         "error", "pressure_clamps", "wall_crossings",
                                                         "atmosphere_escaped")))
    if studies_only or not quick:
        for result in eta_study(output_root) + dam_break_study(output_root):
            report(str(result))
