"""The 'diagnostics' layout: line charts of diagnostics.csv against time (energies, kinetic energy alone, the
relative change of the total energy, momentum components)."""

from __future__ import annotations

import csv

from paraview import simple

from . import style
from .run_info import RunInfo

NAME = "diagnostics"
ENERGIES = ["kinetic_energy", "internal_energy", "total_energy"]
MOMENTA = ["momentum_x", "momentum_y", "momentum_z"]
SERIES_COLOURS = ["0.122", "0.467", "0.706"], ["1.000", "0.498", "0.055"], ["0.173", "0.627", "0.173"]
ENERGY_CHANGE = "relative_total_energy_change"
CHART_WIDTH = 500  # a 2 x 2 grid of charts fits the 1280 x 1024 Xvfb screen
CHART_HEIGHT = 360


def first_total_energy(run: RunInfo) -> float | None:
    """total_energy in the first row of diagnostics.csv, or None when the file has no rows yet."""
    with run.diagnostics_path.open(newline="") as table:
        for row in csv.DictReader(table):
            return float(row["total_energy"])
    return None


def line_chart(table, name: str, chart_title: str, axis_title: str, series: list[str]):
    """One XYChartView plotting `series` of `table` against its time column."""
    chart = style.create_chart_view(name, chart_title, axis_title, CHART_WIDTH, CHART_HEIGHT)
    display = simple.Show(table, chart, "XYChartRepresentation")
    display.UseIndexForXAxis = 0
    display.XArrayName = "time"
    display.SeriesVisibility = series
    display.SeriesColor = [item for name, colour in zip(series, SERIES_COLOURS) for item in (name, *colour)]
    display.SeriesLineThickness = [item for name in series for item in (name, "2")]
    return chart


def build(run: RunInfo):
    """Create the CSV reader and the charts of the diagnostics layout; return the layout."""
    if not run.diagnostics_path.is_file():
        raise ValueError(f"{run.diagnostics_path}: missing (the diagnostics view charts it)")
    table = simple.CSVReader(registrationName="diagnostics.csv", FileName=[str(run.diagnostics_path)])
    table.HaveHeaders = 1
    table.DetectNumericColumns = 1
    charts = [line_chart(table, "diagnostics: energies", "energies", "energy", ENERGIES),
              line_chart(table, "diagnostics: kinetic energy", "kinetic energy", "energy", ["kinetic_energy"])]
    energy_at_start = first_total_energy(run)
    if energy_at_start:
        change = simple.Calculator(registrationName="relative total energy change", Input=table)
        change.AttributeType = "Row Data"
        change.ResultArrayName = ENERGY_CHANGE
        change.Function = f"(total_energy - {energy_at_start!r}) / {abs(energy_at_start)!r}"
        charts.append(line_chart(change, "diagnostics: energy change", "total energy conservation",
                                 "(E - E(0)) / |E(0)|", [ENERGY_CHANGE]))
    charts.append(line_chart(table, "diagnostics: momentum", "momentum", "momentum", MOMENTA))
    return style.layout_of(NAME, charts, columns=2, width=CHART_WIDTH, height=CHART_HEIGHT)
