"""Every shipped liquid scene, run for real at a tiny size through `spsph run`, which writes the ParaView states and
chooses their views from the run's data; the state is loaded in pvbatch (report_state.py) and its free_surfaces
view must draw the liquid's particles and its surface, counted in pixels (a state whose data are not found renders
blank with exit status 0, so the exit status proves nothing).

Which views a run gets (paraview/make_state.py, default_views): free_surfaces for a liquid (a Tait, stiffened-gas or
Tillotson material), an atmosphere (the run file's region 'atmosphere') or walls; interfaces for two or more
materials; diagnostics always.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import h5py
import numpy as np
import pytest

from conftest import TESTS_DIR, changed_pixels, colour_fraction, make_run, run_paraview

FREE_SURFACE_LINE_COLOUR = [0.85, 0.0, 0.85]  # paraview/spsph_views/style.py
PRESSURE_VIEW = "free surfaces: pressure"
SHEPARD_VIEW = "free surfaces: Shepard sum"
EXPECTED = {  # scene -> (layouts, material names the free_surfaces view hides)
    "elliptical_drop": (["diagnostics", "free_surfaces"], set()),  # a Tait liquid in vacuum, no walls
    "water_column": (["diagnostics", "free_surfaces"], set()),  # walls
    "dam_break": (["diagnostics", "free_surfaces"], set()),  # walls
    "droplet_in_thin_atmosphere": (["diagnostics", "free_surfaces", "interfaces"], {"air"}),  # [atmosphere]
    "gas_disc_in_thin_atmosphere": (["diagnostics", "free_surfaces", "interfaces"], {"atmosphere"}),  # its region
    "liquid_ball_3d": (["diagnostics", "free_surfaces"], set()),  # 3D, in vacuum
    "water_column_in_air": (["diagnostics", "free_surfaces", "interfaces"], {"air"}),  # walls and [atmosphere]
    "dam_break_in_air": (["diagnostics", "free_surfaces", "interfaces"], {"air"}),
    "elliptical_drop_in_air": (["diagnostics", "free_surfaces", "interfaces"], {"air"}),  # periodic, [atmosphere]
}
# 2D: the particles are discs of radius GaussianRadius under a parallel camera, so N discs cover at most
# N pi r^2 / (pixel size)^2 pixels. Measured 0.81-1.11 of it: less where the glyph arrows and the surface line are
# drawn over the discs or the flow has pushed them together, more from the anti-aliased rims. Half of it is far
# above what a view without particles changes (0 pixels) and below every measured case.
MIN_COVERED_OF_DISC_AREA = 0.5
# 3D: perspective and occlusion leave no simple disc count; the clipped half of the ball covers 5.3 % of the view
# (measured), a view without particles 0.
MIN_COVERED_FRACTION_3D = 0.02
# The free surface line, 2.5 pixels wide around the liquid: 0.17-1.4 % of the Shepard-sum view (measured; the
# least is the 3D ball's ring, 460 pixels); nothing else in the view has its colour (magenta is in neither the
# Viridis nor the Cool to Warm map), so a view without the line has none of it.
MIN_SURFACE_LINE_FRACTION = 0.001


@pytest.fixture(scope="module")
def run(liquid_scene: str, tmp_path_factory) -> SimpleNamespace:
    root = tmp_path_factory.mktemp(liquid_scene)
    run_dir = make_run(liquid_scene, root / "run", states=True)
    out_dir = root / "inspected"
    result = run_paraview("pvbatch", TESTS_DIR / "report_state.py", str(run_dir / "inspect.pvsm"), str(run_dir),
                          str(out_dir))
    assert result.returncode == 0, f"report_state.py:\n{result.stdout}\n{result.stderr}"
    report = json.loads((out_dir / "pipeline.json").read_text())
    return SimpleNamespace(scene=liquid_scene, run_dir=run_dir, report=report,
                           views={view["name"]: view for view in report["views"]})


def shown_liquid_count(run_dir: Path, hidden_materials: set[str]) -> int:
    """Fluid particles (ParticleKind 0) of the run file whose material is not one of hidden_materials."""
    with h5py.File(run_dir / "run.h5", "r") as run_file:
        names = {int(key): str(group.attrs["name"]) for key, group in run_file["Materials"].items()}
        material = run_file["PartType0/MaterialIDs"][()]
        kind = run_file["PartType0/ParticleKind"][()]
    assert hidden_materials <= set(names.values()), names
    hidden = [key for key, name in names.items() if name in hidden_materials]
    return int(np.count_nonzero((kind == 0) & ~np.isin(material, hidden)))


def test_views_chosen_from_the_run(run) -> None:
    assert run.report["layouts"] == EXPECTED[run.scene][0]


def test_free_surface_view_shows_the_liquid(run) -> None:
    """The pressure view shows every fluid particle of the liquid (atmosphere and walls hidden; in 3D the half below
    the clip), and they cover the pixels their discs should."""
    view = run.views[PRESSURE_VIEW]
    liquid = shown_liquid_count(run.run_dir, EXPECTED[run.scene][1])
    covered = changed_pixels(Path(view["png"]), Path(view["png_without_particles"]))
    width, height = view["view_size"]
    if view["parallel_projection"]:
        assert view["particle_points"] == liquid
        disc_pixels = math.pi * (view["gaussian_radius"] * height / (2.0 * view["parallel_scale"])) ** 2
        assert covered >= MIN_COVERED_OF_DISC_AREA * liquid * disc_pixels, \
            f"{run.scene}: {covered} pixels for {liquid} discs of {disc_pixels:.1f} pixels ({view['png']})"
    else:  # 3D: the clip keeps the half below the middle
        assert 0.3 * liquid < view["particle_points"] < 0.7 * liquid, (view["particle_points"], liquid)
        assert covered >= MIN_COVERED_FRACTION_3D * width * height, f"{run.scene}: {covered} pixels ({view['png']})"


def test_free_surface_is_drawn(run) -> None:
    """The Shepard sum's contour 1/2 exists and its line is drawn (in 3D also the iso-surface)."""
    contours = [source for source in run.report["sources"]
                if source["xml_name"] == "Contour" and source["name"].startswith("free surface")]
    assert contours and all(source["points"] > 0 for source in contours), contours
    fraction = colour_fraction(Path(run.views[SHEPARD_VIEW]["png"]), FREE_SURFACE_LINE_COLOUR)
    assert fraction > MIN_SURFACE_LINE_FRACTION, f"{run.scene}: surface line on {fraction:.2%} of the view"
