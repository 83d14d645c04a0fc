"""Every shipped scene parses, builds (at a coarse resolution, to stay fast) and previews; the reference page
documents every key; the geometry files are what make_geometry.py writes."""

from __future__ import annotations

import json
import re
import sys

import meshio
import numpy as np
import pytest

from spsph.scene import SCENES_DIR, build_particles, load_scene, shipped_scenes, write_preview
from spsph.scene.eos import EOS_PARAMETERS, TILLOTSON_PRESETS
from spsph.scene.loader import SECTION_KEYS, SHAPE_KEYS

QUIET = {"report": lambda message: None}
REQUIRED_SCENES = {"hydrostatic_square", "sod_1d", "kelvin_helmholtz", "gresho_chan", "sedov_2d", "water_column",
                   "dam_break", "elliptical_drop", "droplet_in_thin_atmosphere", "plate_with_hole_2d", "torus_3d"}
POINT_DATA = ("density", "pressure", "internal_energy", "velocity", "mass", "smoothing_length", "pseudo_mass",
              "material_id", "region_id", "particle_id")


def test_the_required_scenes_are_shipped():
    assert REQUIRED_SCENES <= set(shipped_scenes())


def coarse(scene) -> dict:
    """A spacing giving ~20 particles along the longest axis (12 in 3D, 200 in 1D)."""
    extent = float(np.max(scene.domain.size[: scene.dimension]))
    return {"resolution.spacing": extent / {1: 200, 2: 20, 3: 12}[scene.dimension]}


@pytest.mark.parametrize("name", sorted(shipped_scenes()))
def test_shipped_scene_builds_and_previews(tmp_path, name):
    scene = load_scene(name)
    assert scene.name == name
    particles = build_particles(scene, overrides=coarse(scene), **QUIET)
    particles.validate()
    assert particles.scene_name == name and "[scene]" in particles.scene_text
    written = write_preview(scene, particles, tmp_path)
    preview = meshio.read(tmp_path / "particles.vtu")
    assert len(preview.points) == particles.count
    assert set(POINT_DATA) <= set(preview.point_data)
    assert np.array_equal(preview.point_data["region_id"], particles.region_id)
    legend = json.loads((tmp_path / "legend.json").read_text())
    assert [entry["name"] for entry in legend["regions"]] == particles.region_names
    assert sum(entry["particles"] for entry in legend["regions"]) == particles.count
    for entry in legend["regions"]:
        if entry["shape"] in ("mesh", "polygon", "box", "ball", "cylinder", "points"):
            geometry = meshio.read(tmp_path / entry["geometry"])
            assert len(geometry.points) > 0 and tmp_path / entry["geometry"] in written


def test_scenes_the_solver_runs_today_use_only_ideal_gas():
    """The solver accepts only ideal_gas for now; the liquid scenes wait for the Tait issue."""
    liquids = {"water_column", "dam_break", "elliptical_drop", "droplet_in_thin_atmosphere"}
    for name in REQUIRED_SCENES - liquids:
        assert {m.eos for m in load_scene(name).materials} == {"ideal_gas"}, name
    for name in liquids:
        assert "tait" in {m.eos for m in load_scene(name).materials}, name


def test_hydrostatic_square_is_the_seeds_setup():
    scene = load_scene("hydrostatic_square")
    assert [m.name for m in scene.materials] == ["ambient", "dense"]
    assert scene.resolution.spacing == 1 / 64 and scene.resolution.jitter_fraction == 0.01
    assert scene.parameters["end_time"] == 4.0 and scene.parameters["output_interval"] == 0.1
    assert scene.parameters["kernel"] == "cubic_spline" and scene.parameters["eta"] == 1.2348
    assert scene.materials[1].parameters["gamma"] == pytest.approx(5 / 3)


def test_reference_page_documents_every_key():
    """SCENES.md has a row for every key of every table, every EoS parameter and every preset."""
    page = (SCENES_DIR.parent / "SCENES.md").read_text()
    rows = set(re.findall(r"^\| `([^`]+)`", page, flags=re.MULTILINE))
    expected = set()
    for section, keys in SECTION_KEYS.items():
        expected |= {f"{section}.{key}" if section else key for key in keys}
    expected |= {f"region.{key}" for keys in SHAPE_KEYS.values() for key in keys}
    expected |= {f"material.{spec.name}" for specs in EOS_PARAMETERS.values() for spec in specs}
    missing = sorted(expected - rows)
    assert not missing, f"SCENES.md lacks rows for {missing}"
    for preset in TILLOTSON_PRESETS:
        assert f"`{preset}`" in page


def test_geometry_files_are_what_the_script_writes(tmp_path):
    sys.path.insert(0, str(SCENES_DIR / "geometry"))
    import make_geometry

    make_geometry.write_torus(tmp_path / "torus.stl")
    assert (tmp_path / "torus.stl").read_bytes() == (SCENES_DIR / "geometry" / "torus.stl").read_bytes()
    make_geometry.write_plate_with_hole(tmp_path / "plate.msh")
    fresh = meshio.read(tmp_path / "plate.msh")
    shipped = meshio.read(SCENES_DIR / "geometry" / "plate_with_hole.msh")
    assert np.array_equal(fresh.points, shipped.points)
    assert np.array_equal(fresh.cells_dict["triangle"], shipped.cells_dict["triangle"])
