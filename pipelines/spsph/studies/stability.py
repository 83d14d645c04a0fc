"""`spsph stability`: where each method stays in bounds. A dense ideal-gas disc (radius 0.25, density
`contrast`, P = 1, gamma 5/3) meets, across its surface, either
- contact: a light gas of density 1 at the same pressure, filling a periodic box (a contact discontinuity);
- thin_atmosphere: a shell of light gas (density 1, P = 1, one kernel support thick; SCENES.md
  [atmosphere]) in an open domain: a free surface with a thin atmosphere;
- vacuum: nothing, in an open domain: a free surface in vacuum.
Each scene is written in the scene format (<out>/scenes/) and built like any other. Every (contrast,
interface, method entry) runs to a short end time at a small resolution, and is judged by, in order:
the solver's exit code 3 and its message (non-finite values, h out of range, the time-step floor);
DISPH's pressure clamps (diagnostics.csv pressure_clamps); light particles that crossed into the disc or
(contact) dense particles that left it, beyond 2 spacings; (free surfaces) gas blown off: a particle of the
expanding gas (the atmosphere, or in vacuum the disc) beyond where free expansion can take it, its start
plus 1.1 x 2 c / (gamma - 1) x t (the escape speed of a gas into vacuum, Landau & Lifshitz, Fluid
Mechanics, sec. 99); (contact) the dense disc's density departing from its initial value by more than 50%
on average (metric out of bounds). An ideal gas is not held by vacuum: in vacuum the disc expands, and the
thin atmosphere, at the disc's pressure, expands outwards and uncovers the surface within ~0.05 (recorded
as atmosphere_coverage: the fraction of 16 angular sectors with atmosphere within two shell thicknesses);
that is physics, and only the failures above count.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from .. import frames, runs, solver, tables
from ..analysis import max_pressure_clamps, write_rows_csv
from ..plots import save_png
from ..runs import RunRecord

CONTRASTS = (1.0, 4.0, 10.0, 100.0, 1e3, 1e6)
INTERFACES = ("contact", "thin_atmosphere", "vacuum")
ALPHA_D_VALUES = (0.1, 1.0)  # SPSPH's diffusion coefficient alpha_D beside the default (solver default 0)
RESOLUTION = 32  # particles per unit length: the disc has ~200 particles; the full map runs in minutes
END_TIME = 0.5  # ~2.5 sound-crossing times of the light gas over the disc radius (c = 1.29)
RADIUS = 0.25
PRESSURE = 1.0
OPEN_HALF_WIDTH = 3.0  # open domains: room for gas expanding at up to 2 c / (gamma - 1) = 3.9 until END_TIME
CROSSING_SPACINGS = 2.0
CROSSING_LIMIT = 0.01  # of the disc's particles
SECTORS = 16
ESCAPE_MARGIN = 1.1  # on the free-expansion speed 2 c / (gamma - 1)
DENSITY_LIMIT = 0.5  # mean |rho / rho_0 - 1| of the disc
IN_BOUNDS, UNSTABLE, OUT_OF_BOUNDS, FAILED = "in bounds", "unstable", "out of bounds", "failed"
OUTCOME_COLOURS = {IN_BOUNDS: "#4daf4a", OUT_OF_BOUNDS: "#ff7f00", UNSTABLE: "#e41a1c", FAILED: "#999999"}
CSV_NAME = "stability.csv"
MAP_NAME = "stability_map.png"
REPORT_NAME = "stability.md"


def scene_text(contrast: float, interface: str, resolution: int, end_time: float) -> str:
    """The scene file of one cell of the map."""
    if interface not in INTERFACES:
        raise ValueError(f"interface {interface!r}: expected one of {', '.join(INTERFACES)}")
    name = f"stability_{interface}_{contrast:g}".replace("+", "")
    periodic = interface == "contact"
    half = 0.5 if periodic else OPEN_HALF_WIDTH
    lines = [
        f"# spsph stability: a disc of density {contrast:g} at P = {PRESSURE:g}, interface: {interface}",
        "[scene]", f'name = "{name}"', f'description = "stability map cell: {interface}, contrast {contrast:g}"',
        "dimension = 2", f"end_time = {end_time!r}", f"output_interval = {end_time!r}", "",
        "[domain]", f"lower = [{-half!r}, {-half!r}]", f"upper = [{half!r}, {half!r}]",
        f'boundary = "{"periodic" if periodic else "open"}"', "",
        "[resolution]", f"particles_per_unit_length = {resolution}", 'lattice = "square"',
        'density_jump = "equal_spacing"', "jitter = { fraction = 0.01, seed = 1 }", "",
        "[[material]]", 'name = "light"', 'eos = "ideal_gas"', "gamma = 1.6666666666666667", "",
        "[[material]]", 'name = "dense"', 'eos = "ideal_gas"', "gamma = 1.6666666666666667", "",
    ]
    if periodic:
        lines += ["[[region]]", 'name = "light"', 'material = "light"', 'shape = "box"', "density = 1.0",
                  f"pressure = {PRESSURE!r}", "velocity = [0.0, 0.0]", ""]
    lines += ["[[region]]", 'name = "disc"', 'material = "dense"', 'shape = "ball"', "center = [0.0, 0.0]",
              f"radius = {RADIUS!r}", f"density = {contrast!r}", f"pressure = {PRESSURE!r}",
              "velocity = [0.0, 0.0]", ""]
    if interface == "thin_atmosphere":
        lines += ["[atmosphere]", 'material = "light"', "density = 1.0", f"pressure = {PRESSURE!r}", ""]
    lines += ["[method]", 'name = "ssph"', 'kernel = "cubic_spline"', "eta = 1.2348",
              'viscosity = { alpha = 1.0, switch = "balsara" }', ""]
    return "\n".join(lines)


@dataclass(frozen=True)
class Entry:
    """A method with solver parameters: 'spsph:diffusion_alpha=0.1;spsph_variant=printed_sign'."""

    method: str
    settings: tuple[tuple[str, str], ...] = ()

    @property
    def label(self) -> str:
        """The method and its settings for the map: 'spsph printed_sign alpha_D=1'."""
        names = {"diffusion_alpha": "alpha_D="}
        return " ".join([self.method, *(v if k == "spsph_variant" else f"{names.get(k, k + '=')}{v}"
                                        for k, v in self.settings)])

    def solver_arguments(self) -> list[str]:
        return [word for name, value in self.settings for word in (f"--{name.replace('_', '-')}", value)]


PRINTED_SIGN = Entry("spsph", (("spsph_variant", "printed_sign"), ("diffusion_alpha", "1")))


def parse_entry(text: str) -> Entry:
    """'METHOD[:NAME=VALUE[;NAME=VALUE...]]' -> Entry; raises ValueError naming the text."""
    method, _, rest = text.partition(":")
    settings = []
    for item in filter(None, (part.strip() for part in rest.split(";"))):
        name, separator, value = item.partition("=")
        if not separator or not name.strip() or not value.strip():
            raise ValueError(f"--methods entry {text!r}: expected METHOD[:NAME=VALUE[;NAME=VALUE]], e.g. "
                             "spsph:diffusion_alpha=0.1")
        settings.append((name.strip(), value.strip()))
    if not method.strip():
        raise ValueError(f"--methods entry {text!r}: no method name")
    return Entry(method.strip(), tuple(settings))


def default_entries(methods: Sequence[str]) -> list[Entry]:
    """Every method the solver lists, plus SPSPH at each ALPHA_D_VALUES and, to show a failure the map must
    catch, the seed's printed anti-diffusion sign at alpha_D = 1."""
    entries = [Entry(method) for method in methods]
    if "spsph" in methods:
        entries += [Entry("spsph", (("diffusion_alpha", f"{alpha:g}"),)) for alpha in ALPHA_D_VALUES]
        entries.append(PRINTED_SIGN)
    return entries


@dataclass(frozen=True)
class StabilityOptions:
    contrasts: tuple[float, ...] = CONTRASTS
    interfaces: tuple[str, ...] = INTERFACES
    entries: tuple[str, ...] = ()  # empty: default_entries
    resolution: int = RESOLUTION
    end_time: float = END_TIME
    jobs: int | None = None
    out_dir: Path = Path("runs") / "stability"


@dataclass
class Cell:
    contrast: float
    interface: str
    entry: Entry
    run: runs.SceneRun | None = None
    row: dict = field(default_factory=dict)


def stability(options: StabilityOptions, report: Callable[[str], None] = print) -> tuple[int, list[dict]]:
    """Runs the map and writes stability.csv, stability_map.png and stability.md; returns (0 when every run
    ended in bounds or as a recorded failure, i.e. the tool itself worked; the rows)."""
    solver_path = solver.find_solver()
    known = solver.list_methods(solver_path)
    entries = [parse_entry(text) for text in options.entries] or default_entries(known)
    unknown = sorted({entry.method for entry in entries} - set(known))
    if unknown:
        raise ValueError(f"--methods: {', '.join(unknown)} not known to the solver (it lists {', '.join(known)})")
    for interface in options.interfaces:
        if interface not in INTERFACES:
            raise ValueError(f"--interfaces: {interface!r} is not one of {', '.join(INTERFACES)}")
    out = options.out_dir
    (out / "scenes").mkdir(parents=True, exist_ok=True)
    cells = [Cell(contrast, interface, entry) for interface in options.interfaces for contrast in options.contrasts
             for entry in entries]
    for cell in cells:
        cell.run = _prepare(cell, options, out)
    jobs = options.jobs or os.cpu_count() or 1
    report(f"spsph stability: {len(cells)} runs ({len(options.contrasts)} contrasts x {len(options.interfaces)} "
           f"interfaces x {len(entries)} methods) at n = {options.resolution} to t = {options.end_time:g}, "
           f"{jobs} at a time, into {out}")
    def finished(index: int, record: RunRecord, done: int) -> None:
        cell = cells[index]
        cell.row = judge(cell, record)
        report(f"[{done}/{len(cells)}] {cell.interface} contrast {cell.contrast:g} {cell.entry.label}: "
               f"{cell.row['outcome']}" + (f" ({cell.row['cause']})" if cell.row["cause"] else ""))

    runs.run_all([cell.run for cell in cells], solver_path, jobs, finished)
    rows = [cell.row for cell in cells]
    write_rows_csv(out / CSV_NAME, rows)
    stability_map_png(rows, out / MAP_NAME)
    tables.write_text(out / REPORT_NAME, report_text(rows, options))
    report(f"written: {out / CSV_NAME}, {out / MAP_NAME}, {out / REPORT_NAME}")
    return 0, rows


def _prepare(cell: Cell, options: StabilityOptions, out: Path) -> runs.SceneRun:
    text = scene_text(cell.contrast, cell.interface, options.resolution, options.end_time)
    scene_file = out / "scenes" / f"{cell.interface}_{cell.contrast:g}.toml"
    if not scene_file.is_file() or scene_file.read_text() != text:
        tables.write_text(scene_file, text)
    scene, particles = runs.load_scene(scene_file, runs.SceneOptions(method=cell.entry.method),
                                       report=lambda message: None)
    folder = "_".join([cell.interface, f"{cell.contrast:g}", cell.entry.method,
                       *(f"{k}-{v}" for k, v in cell.entry.settings)])
    return runs.prepare_run(scene, particles, out / "runs" / folder,
                            ["--threads", "1", *cell.entry.solver_arguments()])


def judge(cell: Cell, record: RunRecord) -> dict:
    """The CSV row of one run: outcome, cause and the measured quantities behind them."""
    run = cell.run
    particles = run.particles
    dense_id = next(index for index, material in enumerate(particles.materials) if material["name"] == "dense")
    row = {"interface": cell.interface, "contrast": cell.contrast, "method": cell.entry.label,
           "particles": particles.count, "outcome": IN_BOUNDS, "cause": "", "exit_code": record.exit_code,
           "steps": float(record.info.get("steps", math.nan)), "wall_time_s": record.wall_time_s,
           "pressure_clamps": max_pressure_clamps(run.run_dir), "crossing_fraction": math.nan,
           "atmosphere_coverage": math.nan, "disc_density_change": math.nan}
    if record.exit_code == 3:
        row["outcome"], row["cause"] = UNSTABLE, str(record.info.get("message", "exit code 3"))
        return row
    if record.exit_code != 0:
        row["outcome"] = FAILED
        row["cause"] = f"exit code {record.exit_code}: {record.info.get('message', '')}"
        return row
    last = frames.read_frame(frames.read_pvd(run.run_dir)[-1].path)
    spacing = float(np.median(particles.smoothing_length)) / float(particles.parameters.get("eta", 1.2348))
    xy = last["position"][:, :2]
    radius = np.hypot(xy[:, 0], xy[:, 1])
    material = np.rint(last["material_id"]).astype(int)
    dense = material == dense_id
    initial_dense = particles.material_id == dense_id
    margin = CROSSING_SPACINGS * spacing
    crossed = np.count_nonzero(~dense & (radius < RADIUS - margin))
    if cell.interface == "contact":
        crossed += np.count_nonzero(dense & (radius > RADIUS + margin))
    row["crossing_fraction"] = crossed / max(1, np.count_nonzero(dense))
    initial_density = particles.density[initial_dense]
    order = np.argsort(particles.particle_id[initial_dense])
    ids = np.rint(last["particle_id"][dense]).astype(np.int64)
    start = np.interp(ids, particles.particle_id[initial_dense][order], initial_density[order])
    row["disc_density_change"] = float(np.mean(np.abs(last["density"][dense] / start - 1.0)))
    causes = []
    if not np.all(np.isfinite(last["density"])) or not np.all(np.isfinite(last["velocity"])):
        causes.append("non-finite values in the last frame")
    if row["pressure_clamps"] > 0:
        causes.append(f"pressure clamped ({row['pressure_clamps']} particles in one step)")
    if row["crossing_fraction"] > CROSSING_LIMIT:
        causes.append(f"particles crossing the interface ({row['crossing_fraction']:.1%} of the disc)")
    if cell.interface != "contact":
        expanding = ~initial_dense if cell.interface == "thin_atmosphere" else initial_dense
        start_radius = np.hypot(particles.position[expanding, 0], particles.position[expanding, 1])
        gamma = particles.materials[particles.material_id[expanding][0]]["parameters"]["gamma"]
        sound_speed = np.sqrt(gamma * (gamma - 1.0) * particles.internal_energy[expanding])
        escape_speed = 2.0 * sound_speed / (gamma - 1.0)
        reach = np.max(start_radius + ESCAPE_MARGIN * escape_speed * particles.parameters["end_time"])
        moving = ~dense if cell.interface == "thin_atmosphere" else dense
        escaped = np.count_nonzero(radius[moving] > reach)
        if escaped:
            causes.append(f"gas blown off ({escaped} particles beyond free expansion, r > {reach:.3g})")
    if cell.interface == "thin_atmosphere":
        shell = np.max(np.hypot(particles.position[~initial_dense, 0], particles.position[~initial_dense, 1])) - RADIUS
        near = ~dense & (radius < RADIUS + 2.0 * shell)
        angle = np.arctan2(xy[near, 1], xy[near, 0])
        sectors = np.unique(np.floor((angle + np.pi) / (2 * np.pi) * SECTORS).astype(int) % SECTORS)
        row["atmosphere_coverage"] = len(sectors) / SECTORS
    if cell.interface == "contact" and row["disc_density_change"] > DENSITY_LIMIT:
        causes.append(f"disc density off by {row['disc_density_change']:.0%} (metric out of bounds)")
    if causes:
        row["outcome"], row["cause"] = OUT_OF_BOUNDS, "; ".join(causes)
    return row


def stability_map_png(rows: Sequence[dict], out_png: Path) -> None:
    """One panel per interface type: methods (rows) x contrasts (columns), coloured by outcome, each cell
    labelled with the first word of its cause."""
    interfaces = list(dict.fromkeys(row["interface"] for row in rows))
    methods = list(dict.fromkeys(row["method"] for row in rows))
    contrasts = sorted({row["contrast"] for row in rows})
    outcomes = list(OUTCOME_COLOURS)
    figure = Figure(figsize=(4.2 * len(interfaces) + 1.5, 0.55 * len(methods) + 2.0), layout="constrained")
    axes = figure.subplots(1, len(interfaces), squeeze=False)[0]
    colours = ListedColormap([OUTCOME_COLOURS[outcome] for outcome in outcomes])
    for ax, interface in zip(axes, interfaces):
        grid = np.full((len(methods), len(contrasts)), np.nan)
        for row in rows:
            if row["interface"] != interface:
                continue
            m, c = methods.index(row["method"]), contrasts.index(row["contrast"])
            grid[m, c] = outcomes.index(row["outcome"])
            ax.text(c, m, _short_cause(row), ha="center", va="center", fontsize=6)
        ax.imshow(grid, cmap=colours, vmin=-0.5, vmax=len(outcomes) - 0.5, aspect="auto")
        ax.set_xticks(range(len(contrasts)), [f"{c:g}" for c in contrasts])
        ax.set_yticks(range(len(methods)), methods if ax is axes[0] else [""] * len(methods))
        ax.set_xlabel("density contrast")
        ax.set_title(interface.replace("_", " "))
    handles = [Patch(color=OUTCOME_COLOURS[outcome], label=outcome) for outcome in outcomes]
    axes[-1].legend(handles=handles, loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8)
    save_png(figure, out_png)


def _short_cause(row: dict) -> str:
    cause = row["cause"]
    if not cause:
        return ""
    for key, short in (("not finite", "NaN"), ("smoothing length", "h"), ("time step", "dt"),
                       ("volume weight", "x<=0"), ("pressure clamped", "clamp"), ("crossing", "cross"),
                       ("blown off", "blown"), ("density off", "rho"), ("expected positive", "<=0")):
        if key in cause:
            return short
    return cause.split()[0][:6]


def report_text(rows: Sequence[dict], options: StabilityOptions) -> str:
    columns = [("interface", "interface"), ("contrast", "contrast"), ("method", "method"), ("outcome", "outcome"),
               ("cause", "cause"), ("pressure_clamps", "clamps"), ("crossing_fraction", "crossed"),
               ("atmosphere_coverage", "atm. coverage"), ("disc_density_change", "mean |rho/rho0-1|"),
               ("steps", "steps"), ("wall_time_s", "wall s")]
    return "\n".join([f"# Stability map (n = {options.resolution}, t = {options.end_time:g})", "",
                      f"![stability map]({MAP_NAME})", "", (__doc__ or "").split("\n", 1)[1].strip(), "",
                      tables.markdown_table(rows, columns), ""])
