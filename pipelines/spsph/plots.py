"""Charts of runs (matplotlib, Agg canvas; no pyplot, so no global figure state)."""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from . import frames
from .files import atomic_path

ExactDensity = Callable[[np.ndarray, float], np.ndarray]  # rho_exact(x, t) for 1D runs
PANEL_INCHES = 4.0
# Metrics whose growth spans decades: drawn on a log axis when all their values are positive.
_LOG_METRICS = ("pressure_scatter", "kinetic_energy", "l1_density")


def first_last_frame_png(run_dir: str | os.PathLike, out_png: str | os.PathLike,
                         exact_density: ExactDensity | None = None) -> None:
    """The first and last frame side by side, coloured by density (1D: density against x)."""
    entries = frames.read_pvd(run_dir)
    shown = [entries[0], entries[-1]]
    loaded = [frames.read_frame(entry.path) for entry in shown]
    figure = Figure(figsize=(2 * PANEL_INCHES + 1.0, PANEL_INCHES), layout="constrained")
    axes = figure.subplots(1, 2, squeeze=False)[0]
    norm = _density_norm(loaded)
    for ax, entry, frame in zip(axes, shown, loaded):
        image = _draw_frame(ax, frame, entry.time, norm, exact_density)
        ax.set_title(f"t = {entry.time:.4g}")
    if image is not None:
        figure.colorbar(image, ax=list(axes), label="density")
    run = Path(run_dir).resolve()
    figure.suptitle(f"{run.parent.name} / {run.name}")
    save_png(figure, out_png)


def figure1_png(runs: dict[str, str | os.PathLike], out_png: str | os.PathLike,
                times: Sequence[float] = (0.0, 1.0, 8.0)) -> None:
    """Rows: methods; columns: the frames nearest `times`; coloured by density (as the seed's Figure 1)."""
    if not runs:
        raise ValueError("figure1_png: no runs given")
    panels = []
    for method, run_dir in runs.items():
        entries = frames.read_pvd(run_dir)
        row = [frames.nearest_frame(entries, time) for time in times]
        panels.append([(method, entry, frames.read_frame(entry.path)) for entry in row])
    figure = Figure(figsize=(len(times) * PANEL_INCHES + 1.0, len(runs) * PANEL_INCHES), layout="constrained")
    axes = figure.subplots(len(runs), len(times), squeeze=False)
    norm = _density_norm([frame for row in panels for _, _, frame in row])
    image = None
    for axes_row, row in zip(axes, panels):
        for ax, (method, entry, frame) in zip(axes_row, row):
            image = _draw_frame(ax, frame, entry.time, norm, None)
            ax.set_title(f"{method.upper()}, t = {entry.time:.4g}")
    if image is not None:
        figure.colorbar(image, ax=axes.ravel().tolist(), label="density", shrink=0.8)
    save_png(figure, out_png)


def metrics_png(metrics: dict[str, list[dict]], out_png: str | os.PathLike) -> None:
    """Each metric against time, one panel per metric, one line per method."""
    if not metrics or not any(metrics.values()):
        raise ValueError("metrics_png: no metrics given")
    names = [name for name in next(rows for rows in metrics.values() if rows)[0] if name != "time"]
    columns = min(3, len(names))
    rows_of_panels = math.ceil(len(names) / columns)
    figure = Figure(figsize=(columns * PANEL_INCHES, rows_of_panels * 0.75 * PANEL_INCHES), layout="constrained")
    axes = figure.subplots(rows_of_panels, columns, squeeze=False).ravel()
    for ax, name in zip(axes, names):
        values_seen = []
        for method, rows in metrics.items():
            time = [row["time"] for row in rows]
            values = [row[name] for row in rows]
            values_seen.extend(values)
            ax.plot(time, values, marker=".", label=method)
        if name in _LOG_METRICS and values_seen and min(values_seen) > 0.0:
            ax.set_yscale("log")
        ax.set_xlabel("t")
        ax.set_title(name.replace("_", " "))
        ax.grid(alpha=0.3)
    axes[0].legend()
    for ax in axes[len(names):]:
        ax.set_visible(False)
    save_png(figure, out_png)


def convergence_png(series: dict[str, tuple[Sequence[float], Sequence[float]]], out_png: str | os.PathLike,
                    reference: tuple[str, Sequence[float], Sequence[float]] | None = None,
                    x_label: str = "n", y_label: str = "L1") -> None:
    """Error against resolution on log-log axes, one line per series, with an optional reference (label,
    n, error) drawn as open circles and a first-order slope through the first point of the first series."""
    if not series:
        raise ValueError("convergence_png: no series given")
    figure = Figure(figsize=(1.5 * PANEL_INCHES, PANEL_INCHES), layout="constrained")
    ax = figure.add_subplot()
    for label, (resolution, error) in series.items():
        ax.loglog(resolution, error, marker="o", label=label)
    if reference is not None:
        label, resolution, error = reference
        ax.loglog(resolution, error, linestyle="none", marker="o", markerfacecolor="none", markersize=10,
                  color="black", label=label)
    resolution, error = next(iter(series.values()))
    if len(resolution) and np.isfinite(error[0]):
        n = np.asarray(resolution, dtype=float)
        ax.loglog(n, error[0] * n[0] / n, linestyle=":", color="gray", label="first order")
    ax.set_xlabel(x_label)
    ax.set_ylabel(y_label)
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    save_png(figure, out_png)


def _density_norm(loaded: list[frames.Frame]) -> Normalize:
    values = np.concatenate([frame["density"] for frame in loaded])
    return Normalize(vmin=float(values.min()), vmax=float(values.max()))


def _draw_frame(ax, frame: frames.Frame, time: float, norm: Normalize, exact_density: ExactDensity | None):
    """Draws one frame; returns the scatter to build a colour bar from (None in 1D)."""
    position, density = frame["position"], frame["density"]
    if frames.frame_dimension(frame) == 1:
        order = np.argsort(position[:, 0])
        ax.plot(position[order, 0], density[order], ".", markersize=3, label="particles")
        if exact_density is not None:
            x = np.linspace(position[:, 0].min(), position[:, 0].max(), 2000)
            ax.plot(x, exact_density(x, time), "-", color="black", linewidth=1, label="exact")
            ax.legend()
        ax.set_xlabel("x")
        ax.set_ylabel("density")
        ax.set_ylim(0.0, 1.1 * norm.vmax)
        return None
    points_per_particle = 0.9 * PANEL_INCHES * 72.0 / math.sqrt(len(density))
    image = ax.scatter(position[:, 0], position[:, 1], c=density, norm=norm, cmap="viridis",
                       s=points_per_particle ** 2, marker="s", linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return image


def save_png(figure: Figure, out_png: str | os.PathLike) -> None:
    """Saves as PNG atomically (files.atomic_path)."""
    with atomic_path(out_png) as temporary:
        figure.savefig(temporary, format="png", dpi=100)
