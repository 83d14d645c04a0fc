"""The error of a run against its scene's [reference] (kind and keys: spsph.scene.reference_kinds;
what each kind measures: SCENES.md "[reference]"). Every error is a non-negative number, 0 for a run
that matches its reference; `spsph compare` charts it against cost."""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import frames
from ..particles import Particles
from ..scene import Scene
from . import kh, riemann, square


class ReferenceError(ValueError):
    """A scene that cannot be scored (no reference kind), or a run whose frames the reference cannot use."""


@dataclass(frozen=True)
class Score:
    """A run's error against its reference, at `time`, and what the number is."""

    error: float
    time: float
    quantity: str


ErrorFunction = Callable[[dict, frames.Frame, float, Particles, Scene], float]


def reference_time(scene: Scene) -> float:
    """The time the reference is scored at: reference.time, else the scene's end time."""
    return float(scene.reference.get("time", scene.parameters["end_time"]))


def score_run(scene: Scene, particles: Particles, run_dir: str | os.PathLike) -> Score:
    """The run's error against the scene's reference at reference_time (the frame there, within 1e-6
    relative). Raises ReferenceError when the scene has no reference kind or the run has no such frame."""
    kind = scene.reference.get("kind")
    if kind is None:
        raise ReferenceError(f"scene {scene.name} ({scene.file}): its [reference] has no kind, so it cannot be "
                             f"compared (SCENES.md, [reference])")
    measure = KINDS[kind]
    time = reference_time(scene)
    if kind == "martin_moyce":  # every frame: the surge front over time
        return Score(_martin_moyce(scene.reference, list(frames.read_pvd(run_dir)), particles, scene), time,
                     ERROR_QUANTITIES[kind])
    entries = frames.read_pvd(run_dir)
    entry = frames.nearest_frame(entries, time)
    if abs(entry.time - time) > 1e-6 * max(1.0, abs(time)):
        raise ReferenceError(f"{run_dir}: no frame at the reference time t = {time:g} (last frame at "
                             f"t = {entries[-1].time:g})")
    return Score(float(measure(scene.reference, frames.read_frame(entry.path), entry.time, particles, scene)),
                 entry.time, ERROR_QUANTITIES[kind])


def _exact_riemann(reference: dict, frame: frames.Frame, time: float, particles: Particles, scene: Scene) -> float:
    """Mean |rho_i - rho_exact(x_i, t)| over particles in [0, mirror] (Toro 2009 exact solution; the
    periodic double tube is mirrored about `mirror`)."""
    x = frame["position"][:, 0]
    mirror = float(reference.get("mirror", scene.domain.upper[0]))
    inside = (x >= scene.domain.lower[0]) & (x <= mirror)
    left, right = tuple(reference["left"]), tuple(reference["right"])
    if time == 0.0:
        exact = np.where(x[inside] < reference["interface"], left[0], right[0])
    else:
        exact = riemann.sample(x[inside], time, left, right, reference["interface"], reference["gamma"])[0]
    return float(np.mean(np.abs(frame["density"][inside] - exact)))


def _mcnally_kh(reference: dict, frame: frames.Frame, time: float, particles: Particles, scene: Scene) -> float:
    """|M(t) - M_ref| / M_ref with the McNally et al. 2012 mode amplitude M (analysis.kh)."""
    amplitude = kh.mode_amplitude(frame["position"], frame["velocity"], frame["mass"], frame["density"])
    target = reference["amplitude_at_1_5"]
    return abs(amplitude - target) / target


def _initial_state(reference: dict, frame: frames.Frame, time: float, particles: Particles, scene: Scene) -> float:
    """The square metric `error_metric` (analysis.square), e.g. std(P)/mean(P), 0 in exact equilibrium."""
    name = reference["error_metric"]
    if name not in square.METRIC_NAMES:
        raise ReferenceError(f"reference.error_metric: expected one of {', '.join(square.METRIC_NAMES)}, got {name!r}")
    bulk = np.average(particles.velocity[:, :2], axis=0, weights=particles.mass)
    value = float(square.frame_metrics(frame, time, (float(bulk[0]), float(bulk[1])))[name])
    return abs(1.0 - value) if name in ("fraction_inside",) else value


def gresho_vphi(r: np.ndarray) -> np.ndarray:
    """v_phi(r) = 5r (r < 0.2), 2 - 5r (0.2 <= r < 0.4), 0 beyond (Gresho & Chan 1990)."""
    return np.where(r < 0.2, 5.0 * r, np.where(r < 0.4, 2.0 - 5.0 * r, 0.0))


def _gresho_vphi(reference: dict, frame: frames.Frame, time: float, particles: Particles, scene: Scene) -> float:
    """Mass-weighted mean |v_phi,i - v_phi(r_i)| about the domain centre."""
    centre = 0.5 * (scene.domain.lower + scene.domain.upper)
    xy = frame["position"][:, :2] - centre[:2]
    r = np.hypot(xy[:, 0], xy[:, 1])
    v = frame["velocity"][:, :2]
    v_phi = (xy[:, 0] * v[:, 1] - xy[:, 1] * v[:, 0]) / np.maximum(r, 1e-300)
    return float(np.average(np.abs(v_phi - gresho_vphi(r)), weights=frame["mass"]))


def _sedov_radius(reference: dict, frame: frames.Frame, time: float, particles: Particles, scene: Scene) -> float:
    """|R_peak - R(t)| / R(t), R = xi0 (E t^2 / rho0)^(1/(D+2)) (Sedov 1959); R_peak: the centre of the
    radial bin (one initial spacing wide) of highest mean density."""
    dimension = scene.dimension
    exact = reference["xi0"] * (reference["energy"] * time ** 2 / reference.get("density", 1.0)) ** (
        1.0 / (dimension + 2))
    centre = 0.5 * (scene.domain.lower + scene.domain.upper)
    r = np.linalg.norm(frame["position"][:, :dimension] - centre[:dimension], axis=1)
    width = float(np.median(particles.smoothing_length)) / 1.2348  # ~ the initial spacing (h = eta dx)
    bins = np.floor(r / width).astype(int)
    sums = np.bincount(bins, weights=frame["density"])
    counts = np.bincount(bins)
    mean = np.where(counts > 0, sums / np.maximum(counts, 1), 0.0)
    peak = (int(np.argmax(mean)) + 0.5) * width
    return abs(peak - exact) / exact


def _fluid(frame: frames.Frame, particles: Particles, scene: Scene) -> np.ndarray:
    """Particles of the scene's [[region]]s (not walls, not the atmosphere), by particle id."""
    fluid_regions = [index for index, name in enumerate(particles.region_names)
                     if name in {region.name for region in scene.regions}]
    fluid_ids = particles.particle_id[np.isin(particles.region_id, fluid_regions)]
    return np.isin(np.rint(frame["particle_id"]).astype(np.int64), fluid_ids)


def _hydrostatic_column(reference: dict, frame: frames.Frame, time: float, particles: Particles,
                        scene: Scene) -> float:
    """Mean |P - rho0 g (H - y)| / (rho0 g H) over the water (hydrostatic balance)."""
    fluid = _fluid(frame, particles, scene)
    height, weight = reference["height"], reference["rho0"] * reference["g"]
    vertical = frame["position"][fluid, scene.dimension - 1]
    exact = weight * (height - vertical)
    return float(np.mean(np.abs(frame["pressure"][fluid] - exact)) / (weight * height))


def monaghan_rates(state: np.ndarray) -> np.ndarray:
    """(dA/dt, da/dt) = (A^2 (a^4 - 1)/(a^4 + 1), -a A) of the elliptical drop (Monaghan 1994; docs/method.md, reference values)."""
    stretch, a = state
    return np.array([stretch ** 2 * (a ** 4 - 1.0) / (a ** 4 + 1.0), -a * stretch])


def monaghan_state(a0: float, times: np.ndarray, steps_per_unit: float = 2e6) -> np.ndarray:
    """Rows (A, a) at each of `times` of monaghan_rates from A(0) = a0, a(0) = 1 (docs/method.md, reference values: "Elliptical
    drop"), by classical RK4 with steps of at most 1/steps_per_unit."""
    result = []
    state, now = np.array([a0, 1.0]), 0.0
    for target in np.atleast_1d(np.asarray(times, dtype=float)):
        count = max(1, math.ceil((target - now) * steps_per_unit))
        dt = (target - now) / count
        for _ in range(count):
            k1 = monaghan_rates(state)
            k2 = monaghan_rates(state + 0.5 * dt * k1)
            k3 = monaghan_rates(state + 0.5 * dt * k2)
            k4 = monaghan_rates(state + dt * k3)
            state = state + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        now = target
        result.append(state.copy())
    return np.array(result)


def monaghan_semi_axis(a0: float, times: np.ndarray, steps_per_unit: float = 2e6) -> np.ndarray:
    """a(t) of the elliptical drop (monaghan_state)."""
    return monaghan_state(a0, times, steps_per_unit)[:, 1]


def _monaghan_ellipse(reference: dict, frame: frames.Frame, time: float, particles: Particles,
                      scene: Scene) -> float:
    """|a - a(t)| / a(t), a = sqrt(<x^2>(t) / <x^2>(0)) over the drop (a uniform ellipse has <x^2> = a^2 / 4;
    the largest |x| of the particle centres sits half a spacing inside the surface, 2 % low at 40/radius)."""
    fluid = _fluid(frame, particles, scene)
    exact = float(monaghan_semi_axis(reference["a0"], np.array([time]))[0])
    start = np.isin(particles.particle_id, np.rint(frame["particle_id"][fluid]).astype(np.int64))
    measured = math.sqrt(float(np.mean(frame["position"][fluid, 0] ** 2)) /
                         float(np.mean(particles.position[start, 0] ** 2)))
    return abs(measured - exact) / exact


def _martin_moyce(reference: dict, entries: list[frames.FrameEntry], particles: Particles, scene: Scene) -> float:
    """Mean |Z/a - (Z/a)_MM| / (Z/a)_MM over the Martin & Moyce (1952) points with T = t sqrt(2 g / a)
    inside the run, Z the largest x of the water (the surge front), measured per frame and interpolated."""
    a, g = reference["a"], reference.get("g", 9.81)
    times, fronts = [], []
    for entry in entries:
        frame = frames.read_frame(entry.path)
        fluid = _fluid(frame, particles, scene)
        times.append(entry.time * math.sqrt(2.0 * g / a))
        fronts.append(float(np.max(frame["position"][fluid, 0]) - scene.domain.lower[0]) / a)
    data = np.array(reference["surge_front"], dtype=float)
    inside = data[:, 0] <= times[-1]
    if not np.any(inside):
        raise ReferenceError(f"the run ends at T = {times[-1]:.3g}, before the first Martin & Moyce point "
                             f"(T = {data[0, 0]:g})")
    measured = np.interp(data[inside, 0], times, fronts)
    return float(np.mean(np.abs(measured - data[inside, 1]) / data[inside, 1]))


KINDS: dict[str, ErrorFunction] = {
    "exact_riemann": _exact_riemann,
    "mcnally_kh": _mcnally_kh,
    "initial_state": _initial_state,
    "gresho_vphi": _gresho_vphi,
    "sedov_radius": _sedov_radius,
    "hydrostatic_column": _hydrostatic_column,
    "monaghan_ellipse": _monaghan_ellipse,
    "martin_moyce": _martin_moyce,  # reads every frame (score_run)
}
ERROR_QUANTITIES = {
    "exact_riemann": "L1(density) vs the exact Riemann solution",
    "mcnally_kh": "|M - M_ref| / M_ref (McNally mode amplitude)",
    "initial_state": "square metric vs the initial state",
    "gresho_vphi": "mean |v_phi - v_phi,exact|",
    "sedov_radius": "|R - R_Sedov| / R_Sedov",
    "hydrostatic_column": "mean |P - P_hydrostatic| / (rho0 g H)",
    "monaghan_ellipse": "|a - a_ODE| / a_ODE",
    "martin_moyce": "mean relative error of the surge front Z/a",
}
