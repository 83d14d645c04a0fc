"""The 'free_surfaces' layout: the atmosphere hidden by a threshold on material_id and the walls by one on
particle_kind, the liquid by pressure with velocity glyphs, and the SPH interpolator's Shepard sum as free-surface
indicator with its iso-line 1/2."""

from __future__ import annotations

from paraview import simple

from . import style
from .run_info import RunInfo
from .sampling import SHEPARD_SUM, iso_line, sph_plane

NAME = "free_surfaces"
SURFACE_SHEPARD_SUM = 0.5  # a flat surface cuts the kernel's support in half: the sum there is 1/2
GLYPHS_SHOWN = 400  # about this many arrows: readable at the layout's size


def liquid_id_ranges(material_ids: list[int], atmosphere_ids: set[int]) -> list[tuple[int, int]]:
    """Runs of consecutive present ids that are not atmosphere, each one Threshold 'Between' range."""
    ranges: list[tuple[int, int]] = []
    continues_range = False
    for material in sorted(material_ids):
        if material in atmosphere_ids:
            continues_range = False
        elif continues_range:
            ranges[-1] = (ranges[-1][0], material)
        else:
            ranges.append((material, material))
            continues_range = True
    return ranges


def integer_range(name: str, source, array: str, low: int, high: int):
    """Threshold keeping the points whose integer point array `array` lies in [low, high]."""
    threshold = simple.Threshold(registrationName=name, Input=source)
    threshold.Scalars = ["POINTS", array]
    threshold.ThresholdMethod = "Between"
    threshold.LowerThreshold = low - 0.5
    threshold.UpperThreshold = high + 0.5
    return threshold


def hide_atmosphere(reader, run: RunInfo, atmosphere_ids: set[int]):
    """The liquid: particles whose material_id is not an atmosphere id, by Threshold(s) on material_id."""
    ranges = liquid_id_ranges(list(run.material_counts), atmosphere_ids)
    if not ranges:
        raise ValueError(f"{run.run_dir}: every material {sorted(run.material_counts)} is atmosphere")
    thresholds = [integer_range(f"liquid: material_id {low}..{high}", reader, "material_id", low, high)
                  for low, high in ranges]
    if len(thresholds) == 1:
        return thresholds[0]
    return simple.AppendDatasets(registrationName="liquid", Input=thresholds)


def hide_walls(source):
    """The fluid particles (particle_kind 0): the walls (1) share the liquid's material id."""
    return integer_range("fluid: particle_kind 0", source, "particle_kind", 0, 0)


def build(reader, run: RunInfo, atmosphere_ids: set[int]):
    """Create the pipeline and the two views of the free-surfaces layout; return the layout."""
    if run.dimension < 2:
        raise ValueError(f"{run.run_dir}: the free_surfaces view needs a 2D or 3D run")
    liquid_and_walls = hide_atmosphere(reader, run, atmosphere_ids)
    liquid = hide_walls(liquid_and_walls) if run.wall_count else liquid_and_walls
    # The Shepard sum keeps the walls: they fill the kernel at a wall, so the sum stays near 1 there and its
    # iso-line 1/2 follows the free surface alone.
    shepard = sph_plane("liquid and walls Shepard sum (SPH interpolated)", liquid_and_walls, run, center=run.center)
    surface = iso_line(f"free surface (Shepard sum {SURFACE_SHEPARD_SUM})", shepard, SHEPARD_SUM,
                       SURFACE_SHEPARD_SUM)
    glyphs = simple.Glyph(registrationName="velocity glyphs", Input=liquid, GlyphType="Arrow")
    glyphs.OrientationArray = ["POINTS", "velocity"]
    glyphs.ScaleArray = ["POINTS", "velocity"]
    # The fastest particle's arrow is three particle spacings long.
    glyphs.ScaleFactor = 3.0 * run.particle_spacing / run.max_speed if run.max_speed > 0 else run.particle_spacing
    glyphs.GlyphMode = "Every Nth Point"
    liquid_count = sum(count for material, count in run.material_counts.items()
                       if material not in atmosphere_ids) - run.wall_count
    glyphs.Stride = max(1, liquid_count // GLYPHS_SHOWN)

    pressure_view = style.create_render_view("free surfaces: pressure", run)
    style.colour_by(style.show_particles(liquid, pressure_view, run), pressure_view, "pressure", "pressure",
                    preset="Cool to Warm")
    glyph_display = simple.Show(glyphs, pressure_view, "GeometryRepresentation")
    glyph_display.ColorArrayName = ["POINTS", ""]
    glyph_display.AmbientColor = style.GLYPH_COLOUR
    glyph_display.DiffuseColor = style.GLYPH_COLOUR
    glyph_display.Position = [0.0, 0.0, 2e-3]
    style.show_line(surface, pressure_view, style.FREE_SURFACE_LINE_COLOUR)
    style.annotate_time(reader, pressure_view)
    hidden = ",".join(str(material) for material in sorted(atmosphere_ids)) or "none"
    walls = ", walls hidden" if run.wall_count else ""
    style.title(pressure_view, f"pressure, velocity (atmosphere {hidden} hidden{walls})")

    shepard_view = style.create_render_view("free surfaces: Shepard sum", run)
    shepard_display = simple.Show(shepard, shepard_view, "GeometryRepresentation")
    # 0 outside, ~1 inside: a fixed range keeps frames comparable.
    style.colour_by(shepard_display, shepard_view, SHEPARD_SUM, "Shepard sum", value_range=(0.0, 1.2))
    style.show_line(surface, shepard_view, style.FREE_SURFACE_LINE_COLOUR)
    style.title(shepard_view, f"Shepard sum; line: {SURFACE_SHEPARD_SUM} = free surface")
    return style.layout_of(NAME, [pressure_view, shepard_view], columns=2)
