"""Filling: each shape and mesh format fills the right amount, masses integrate the density, the
atmosphere is a shell of the requested thickness, walls have the layers the kernel needs.

Fill tolerance (used throughout): a lattice cell is assigned by its centre, so every point of the
symmetric difference between the filled cells and the shape lies within half a cell diagonal,
sqrt(D) dx / 2, of the boundary. |count x dV - measure| is therefore at most the measure of that
strip, sqrt(D) dx P (P: perimeter, surface area, or the number of end points in 1D), up to
O(dx^2 / R) curvature terms. Boundary cells err with both signs, so the error is typically far
smaller; we also check it against 5 x sqrt(P / dx^(D-1)) dV, the spread of a sum of that many
independent cell-sized errors."""

from __future__ import annotations

import math
import textwrap
from pathlib import Path

import h5py
import meshio
import numpy as np
import pytest

from scene_text import gas_box
from spsph.scene import SceneError, build_particles, load_scene
from spsph.scene.geometry import uv_sphere
from spsph.scene.kernels import support_over_h
from spsph.scene.loader import SCENES_DIR, validate_scene


def load_scene_text(text: str):
    return validate_scene(SCENES_DIR / "dam_break.toml", text, {})

QUIET = {"report": lambda message: None}
GEOMETRY = SCENES_DIR / "geometry"


def scene_file(tmp_path: Path, dimension: int, body: str, spacing: float, boundary: str = "open",
               extra: str = "", lattice: str = "square") -> Path:
    text = gas_box("fill", dimension, spacing, boundary, lattice) + textwrap.dedent(body) + textwrap.dedent(extra)
    path = tmp_path / "scene.toml"
    path.write_text(text)
    return path


def region(shape: str, keys: str, density: float = 1.0, name: str = "body") -> str:
    return f'\n[[region]]\nname = "{name}"\nshape = "{shape}"\ndensity = {density}\npressure = 1.0\n{keys}\n'


def filled_measure(particles, name: str = "body") -> tuple[int, float]:
    mine = particles.region_id == particles.region_names.index(name)
    return int(np.count_nonzero(mine)), float(np.sum(particles.pseudo_mass[mine]))


def assert_fills(measure: float, boundary: float, dimension: int, spacing: float, filled: float,
                 independent: bool = True) -> None:
    """The fill tolerance of the module docstring. independent: the boundary is curved or oblique to the
    lattice, so boundary cells err independently (faces parallel to lattice planes err all one way)."""
    strip = math.sqrt(dimension) * spacing * boundary
    error = abs(filled - measure)
    assert error <= strip, f"fill error {error:.3g} exceeds the strip bound {strip:.3g}"
    if independent:
        spread = 5.0 * math.sqrt(boundary / spacing ** (dimension - 1)) * spacing**dimension
        assert error <= spread, f"fill error {error:.3g} exceeds 5 sigma of independent boundary errors {spread:.3g}"


SHAPES = [
    # dimension, shape, keys, exact measure, boundary measure
    (1, "box", "lower = [0.2137]\nupper = [0.7519]", 0.7519 - 0.2137, 2.0),
    (1, "ball", "center = [0.503]\nradius = 0.311", 0.622, 2.0),
    (2, "ball", "center = [0.503, 0.497]\nradius = 0.3", math.pi * 0.09, 2 * math.pi * 0.3),
    (2, "box", "lower = [-0.2, -0.1]\nupper = [0.2, 0.1]\nrotate = 30.0\ntranslate = [0.5, 0.5]", 0.08, 1.2),
    (2, "cylinder", "start = [0.2, 0.3]\nend = [0.8, 0.7]\nradius = 0.1",
     0.2 * math.hypot(0.6, 0.4), 2 * (0.2 + math.hypot(0.6, 0.4))),
    (2, "half_space", "point = [0.5, 0.5]\nnormal = [1.0, 2.0]", 0.5, math.hypot(1.0, 0.5)),
    (2, "polygon",
     "vertices = [[0.2, 0.2], [0.8, 0.25], [0.5, 0.85]]\nholes = [[[0.45, 0.4], [0.55, 0.4], [0.5, 0.5]]]",
     0.5 * 0.375 - 0.5 * 0.1 * 0.1, math.hypot(0.6, 0.05) + math.hypot(0.3, 0.6)
     + math.hypot(0.3, 0.65) + 0.1 + 2 * math.hypot(0.05, 0.1)),
    (3, "ball", "center = [0.503, 0.497, 0.51]\nradius = 0.3", 4 / 3 * math.pi * 0.027, 4 * math.pi * 0.09),
    (3, "cylinder", "start = [0.2, 0.3, 0.4]\nend = [0.8, 0.6, 0.5]\nradius = 0.15",
     math.pi * 0.0225 * math.sqrt(0.36 + 0.09 + 0.01),
     2 * math.pi * 0.15 * math.sqrt(0.46) + 2 * math.pi * 0.0225),
    (3, "box", "lower = [0.21, 0.33, 0.4]\nupper = [0.77, 0.6, 0.81]\nscale = 0.9", 0.56 * 0.27 * 0.41 * 0.729,
     2 * 0.81 * (0.56 * 0.27 + 0.27 * 0.41 + 0.56 * 0.41)),
]


@pytest.mark.parametrize("dimension, shape, keys, measure, boundary", SHAPES,
                         ids=[f"{s[0]}d-{s[1]}" for s in SHAPES])
def test_primitive_fills_its_measure(tmp_path, dimension, shape, keys, measure, boundary):
    spacing = {1: 1 / 200, 2: 1 / 100, 3: 1 / 40}[dimension]
    if shape == "box" and dimension == 3:
        keys += "\ntranslate = [0.02, 0.03, 0.04]"
    path = scene_file(tmp_path, dimension, region(shape, keys), spacing)
    scene = load_scene(path)
    assert scene.regions[0].shape.measure() in (None, pytest.approx(measure)) or shape == "half_space"
    particles = build_particles(scene, **QUIET)
    particles.validate()
    _, filled = filled_measure(particles)
    aligned = shape == "box" and "rotate" not in keys
    assert_fills(measure, boundary, dimension, spacing, filled, independent=not aligned)


def write_sphere(path: Path, radius: float = 0.3, center=(0.503, 0.497, 0.51), **kwargs) -> tuple[float, float]:
    """A closed UV sphere; returns its polyhedral volume and surface area."""
    vertices, faces = uv_sphere(12, 24)
    points = radius * vertices + np.asarray(center)
    meshio.write(path, meshio.Mesh(points, [("triangle", faces)]), **kwargs)
    a, b, c = (points[faces[:, i]] for i in range(3))
    volume = float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c)))) / 6.0
    area = float(np.sum(np.linalg.norm(np.cross(b - a, c - a), axis=1))) / 2.0
    return volume, area


FORMATS = {"stl": {}, "stl-ascii": {"file_format": "stl", "binary": False}, "obj": {}, "ply": {}, "vtu": {},
           "vtk": {}, "msh": {"file_format": "gmsh22", "binary": False}}


def test_every_mesh_format_fills_the_same_particles(tmp_path):
    """STL (binary, ASCII), OBJ, PLY, Gmsh .msh, .vtu and legacy .vtk of one sphere give identical particles,
    whose count x dV matches the polyhedral volume within the fill tolerance."""
    spacing = 1 / 40
    results = {}
    for label, kwargs in FORMATS.items():
        suffix = label.split("-")[0]
        file = f"sphere_{label}.{suffix}"
        volume, area = write_sphere(tmp_path / file, **kwargs)
        path = scene_file(tmp_path, 3, region("mesh", f'file = "{file}"'), spacing)
        particles = build_particles(load_scene(path), **QUIET)
        results[label] = particles.position
        _, filled = filled_measure(particles)
        assert_fills(volume, area, 3, spacing, filled)
    reference = results["stl"]
    for label, positions in results.items():
        assert np.array_equal(positions, reference), label


def test_tetrahedral_volume_mesh_fills_like_its_surface(tmp_path):
    """A Gmsh tetrahedral sphere: the boundary of the volume cells is used, and it fills its own volume."""
    import gmsh

    gmsh.initialize(["-noenv"])
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.occ.addSphere(0.503, 0.497, 0.51, 0.3)
        gmsh.model.occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.08)
        gmsh.model.mesh.generate(3)
        gmsh.write(str(tmp_path / "ball.msh"))
    finally:
        gmsh.finalize()
    mesh = meshio.read(tmp_path / "ball.msh")
    tetra = mesh.cells_dict["tetra"]
    p = mesh.points[tetra]
    edges = p[:, 1:] - p[:, :1]
    volume = float(np.sum(np.abs(np.einsum("ij,ij->i", edges[:, 0], np.cross(edges[:, 1], edges[:, 2]))))) / 6
    spacing = 1 / 40
    path = scene_file(tmp_path, 3, region("mesh", 'file = "ball.msh"'), spacing)
    particles = build_particles(load_scene(path), **QUIET)
    _, filled = filled_measure(particles)
    assert_fills(volume, 4 * math.pi * 0.09, 3, spacing, filled)


def test_ray_crossings_agree_with_the_solid_angle_winding_number(tmp_path):
    """The fast signed-ray count and the generalised winding number (two independent computations) agree on
    random points and on points placed exactly on vertices and edges (where the ray count defers)."""
    volume, _ = write_sphere(tmp_path / "s.stl")
    scene = load_scene(scene_file(tmp_path, 3, region("mesh", 'file = "s.stl"'), 0.1))
    shape = scene.regions[0].shape
    rng = np.random.default_rng(5)
    points = np.concatenate([rng.uniform(0.0, 1.0, (3000, 3)), shape.vertices + [0.0, 0.0, 0.01],
                             0.5 * (shape.vertices[shape.triangles[:, 0]] + shape.vertices[shape.triangles[:, 1]])
                             - [0.0, 0.0, 0.02]])
    assert np.array_equal(np.abs(shape.ray_winding_number(points)) > 0.5,
                          np.abs(shape.winding_number(points)) > 0.5)


def test_shipped_torus_fills_its_volume(tmp_path):
    volume_path = GEOMETRY / "torus.stl"
    mesh = meshio.read(volume_path)
    p = mesh.points[mesh.cells_dict["triangle"]]
    volume = float(np.sum(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])))) / 6.0
    area = float(np.sum(np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1))) / 2.0
    spacing = 1 / 48
    scene = load_scene("torus_3d").with_overrides({"resolution.spacing": spacing, "resolution.jitter.fraction": 0.0})
    particles = build_particles(scene, **QUIET)
    _, filled = filled_measure(particles, "torus")
    assert_fills(volume, area, 3, spacing, filled)


def test_polygon_and_gmsh_mesh_of_the_same_plate(tmp_path):
    """The shipped Gmsh plate (triangles, point in triangle) and the same outline as a polygon with a
    polygonal hole (even-odd) each fill their own exact area."""
    import sys

    sys.path.insert(0, str(GEOMETRY))
    import make_geometry

    mesh = meshio.read(GEOMETRY / "plate_with_hole.msh")
    tri = mesh.points[mesh.cells_dict["triangle"]][:, :, :2]
    mesh_area = float(np.sum(np.abs(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])))) / 2
    outline = np.array(make_geometry.PLATE_OUTLINE)
    angle = np.linspace(0, 2 * math.pi, 64, endpoint=False)
    cx, cy = make_geometry.HOLE_CENTER
    hole = np.stack([cx + make_geometry.HOLE_RADIUS * np.cos(angle), cy + make_geometry.HOLE_RADIUS * np.sin(angle)], 1)

    def shoelace(ring):
        return 0.5 * abs(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1]))

    def perimeter(ring):
        return float(np.sum(np.linalg.norm(ring - np.roll(ring, -1, axis=0), axis=1)))

    polygon_area = shoelace(outline) - shoelace(hole)
    boundary = perimeter(outline) + perimeter(hole)
    spacing = 1 / 128
    scene = load_scene("plate_with_hole_2d").with_overrides({"resolution.jitter.fraction": 0.0})
    _, mesh_filled = filled_measure(build_particles(scene, **QUIET), "plate")
    assert_fills(mesh_area, boundary, 2, spacing, mesh_filled, independent=False)  # straight edges on lattice axes
    vertices = ", ".join(f"[{x}, {y}]" for x, y in outline)
    holes = ", ".join(f"[{x:.15g}, {y:.15g}]" for x, y in hole)
    path = scene_file(tmp_path, 2, region("polygon", f"vertices = [{vertices}]\nholes = [[{holes}]]\n"
                                          "translate = [0.5, 0.5]"), spacing)
    _, polygon_filled = filled_measure(build_particles(load_scene(path), **QUIET))
    assert_fills(polygon_area, boundary, 2, spacing, polygon_filled, independent=False)


def test_polygon_edges_are_half_open():
    """Two polygons sharing an edge never both claim a point on it (even-odd with a half-open tie-break)."""
    from spsph.scene.geometry import PolygonShape, Transform

    left = PolygonShape(2, Transform.identity(), [np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)])
    right = PolygonShape(2, Transform.identity(), [np.array([[1, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0]], float)])
    on_edges = np.array([[1.0, 0.5, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.5, 1.0, 0.0], [1.0, 1.0, 0.0]])
    claims = left.contains(on_edges).astype(int) + right.contains(on_edges).astype(int)
    assert np.all(claims <= 1)
    assert left.contains(np.array([[0.5, 0.5, 0.0]]))[0] and not right.contains(np.array([[0.5, 0.5, 0.0]]))[0]


def test_later_regions_override_and_masses_follow_density():
    """Hydrostatic square at equal spacing: 1/4 of the particles dense, masses rho dV, sum = 0.75 + 4 x 0.25."""
    particles = build_particles(load_scene("hydrostatic_square"), **QUIET)
    dense = particles.material_id == 1
    assert particles.count == 64 * 64 and np.count_nonzero(dense) == 32 * 32
    assert particles.region_names == ["ambient", "dense_square"]
    assert np.all(np.abs(particles.position[dense, :2]).max(axis=1) <= 0.25 + 0.01 / 64 * 1.0001)
    assert particles.mass[dense] == pytest.approx(4.0 / 64**2)
    assert particles.mass[~dense] == pytest.approx(1.0 / 64**2)
    assert np.sum(particles.mass) == pytest.approx(1.75, rel=1e-12)
    assert particles.pseudo_mass == pytest.approx(1.0 / 64**2)  # Z = cell volume, so y = 1
    assert particles.smoothing_length == pytest.approx(1.2348 / 64)  # h = eta dx
    assert particles.internal_energy == pytest.approx(2.5 / ((5 / 3 - 1) * np.where(dense, 4.0, 1.0)))


def test_masses_integrate_an_expression_density():
    """Kelvin-Helmholtz: sum m = integral of rho = 1.5 exactly (the exponential layers cancel). The lattice sum is
    the midpoint rule in y; the profile has continuous first and jumping second derivatives, so the error is at
    most dy^2/24 x integral |rho''| = dy^2/24 x 8 rho_m / L (eight exponential flanks)."""
    spacing = 1 / 48
    particles = build_particles(load_scene("kelvin_helmholtz"), overrides={"resolution.spacing": spacing}, **QUIET)
    dy = spacing * math.sqrt(3) / 2
    assert abs(np.sum(particles.mass) - 1.5) <= dy**2 / 24 * 8 * 0.5 / 0.025
    assert particles.velocity[:, 1] == pytest.approx(0.01 * np.sin(4 * np.pi * particles.position[:, 0]), abs=1e-12)


def test_equal_masses_with_spacing_from_density():
    """Sod: 200 particles in [0, 0.5) and as many in [1.5, 2) at rho 1, the right state at spacing 8 x larger."""
    particles = build_particles(load_scene("sod_1d"), **QUIET)
    left = particles.region_id == 0
    assert np.count_nonzero(left & (particles.position[:, 0] < 0.5)) == 200
    assert np.count_nonzero(left) == 400 and np.count_nonzero(~left) == 50
    assert particles.mass == pytest.approx(0.0025, rel=1e-12)
    right = np.sort(particles.position[~left, 0])
    assert np.diff(right) == pytest.approx(0.02)
    assert particles.smoothing_length[~left] == pytest.approx(1.2348 * 0.02)


def test_equal_mass_square_halves_the_inner_spacing():
    """Saitoh & Makino's setup: the spacing is that of the densest region (rho 4); the ambient (rho 1) gets
    spacing x (4/1)^(1/2), twice as coarse, so all masses are 4 dx^2."""
    scene = load_scene("hydrostatic_square").with_overrides(
        {"resolution.density_jump": "equal_mass", "resolution.particles_per_unit_length": 32,
         "resolution.jitter.fraction": 0.0})
    particles = build_particles(scene, **QUIET)
    dense = particles.material_id == 1
    assert np.count_nonzero(dense) == 16 * 16 and np.count_nonzero(~dense) == 16 * 16 - 8 * 8
    assert particles.mass == pytest.approx(4.0 / 32**2)


@pytest.mark.parametrize("dimension, lattice, factor",
                         [(2, "hexagonal", math.sqrt(3) / 2), (3, "hcp", 1 / math.sqrt(2))])
def test_close_packed_lattices(tmp_path, dimension, lattice, factor):
    """Hexagonal/hcp: every point has its nearest neighbours at the spacing (across the periodic faces too)
    and the volume per point is sqrt(3)/2 a^2 or a^3/sqrt(2), up to the tiling adjustment."""
    spacing = 1 / 8
    path = scene_file(tmp_path, dimension, region("box", ""), spacing, boundary="periodic", lattice=lattice)
    particles = build_particles(load_scene(path), **QUIET)
    assert particles.pseudo_mass[0] == pytest.approx(factor * spacing**dimension, rel=0.1)
    assert particles.pseudo_mass[0] * particles.count == pytest.approx(1.0)
    offset = particles.position[:, None, :dimension] - particles.position[None, :, :dimension]
    offset -= np.round(offset)  # minimum image in the unit box
    distance = np.linalg.norm(offset, axis=2) + np.eye(particles.count)
    assert distance.min(axis=1) == pytest.approx(spacing, rel=0.1)
    expected_neighbours = 6 if dimension == 2 else 12
    assert np.all(np.sum(distance < 1.1 * spacing, axis=1) == expected_neighbours)


def test_jitter_is_seeded_and_bounded():
    base = load_scene("hydrostatic_square")
    exact = build_particles(base, overrides={"resolution.jitter.fraction": 0.0}, **QUIET)
    first = build_particles(base, **QUIET)
    again = build_particles(base, **QUIET)
    other = build_particles(base, overrides={"resolution.jitter.seed": 2}, **QUIET)
    assert np.array_equal(first.position, again.position)
    assert not np.array_equal(first.position, other.position)
    displacement = first.position - exact.position
    displacement -= np.round(displacement)  # periodic wrap
    assert np.abs(displacement).max() <= 0.01 / 64 * (1 + 1e-9)
    assert np.abs(displacement).max() > 0.009 / 64


def test_hydrostatic_pressure_of_a_water_column():
    """P = rho0 g (H - y) at each particle: the column integral is a midpoint sum at a quarter of the lattice
    step and the surface lies on a cell face, so with constant density it is exact up to round-off; we allow
    rho0 g dx / 100. The Tait density then follows from P."""
    from spsph.scene.preview import particle_pressure

    particles = build_particles(load_scene("water_column"), **QUIET)
    water = particles.region_id == 0
    pressure = particle_pressure(particles)[water]
    depth = 1.0 - particles.position[water, 1]
    assert pressure == pytest.approx(1000 * 9.81 * depth, abs=1000 * 9.81 * 0.025 / 100)
    stiffness = 1000 * 44.29**2 / 7
    assert particles.density[water] == pytest.approx(1000 * (1000 * 9.81 * depth / stiffness + 1) ** (1 / 7))


def test_atmosphere_is_a_shell_of_the_requested_thickness():
    """Droplet: atmosphere particles lie within thickness x h of the fluid and no further; every base-lattice
    point outside the fluid within that distance is filled; and the shell is far smaller than a filled box."""
    spacing = 0.04
    lines = []
    scene = load_scene("droplet_in_thin_atmosphere")
    particles = build_particles(scene, overrides={"resolution.spacing": spacing}, report=lines.append)
    fluid = particles.position[particles.region_id == 0, :2]
    air = particles.position[particles.region_id == particles.region_names.index("atmosphere"), :2]
    thickness = support_over_h("wendland_c2", 2)
    reach = thickness * 1.2348 * spacing

    def nearest(points):
        return np.sqrt(((points[:, None, :] - fluid[None, :, :]) ** 2).sum(-1)).min(axis=1)

    distance = nearest(air)
    assert distance.max() <= reach * (1 + 1e-9), "no atmosphere particle beyond the requested thickness"
    assert distance.max() >= reach - spacing, "the shell reaches the requested thickness"
    grid = (np.stack(np.meshgrid(np.arange(50), np.arange(50), indexing="ij"), -1).reshape(-1, 2) + 0.5) * spacing - 1.0
    outside = grid[np.hypot(grid[:, 0], grid[:, 1]) > 0.5]
    assert len(air) == np.count_nonzero(nearest(outside) <= reach * (1 + 1e-9))
    assert particles.density[particles.region_id == 1] == pytest.approx(1e-3 * particles.density.max(), rel=1e-9)
    assert any("atmosphere:" in line and "saved" in line for line in lines)
    assert len(air) < 0.2 * len(outside)


def test_domain_walls_have_the_kernel_support_in_layers():
    """Dam break: walls on the x faces and the floor, open top, ceil(gamma_K eta) planes each; the box grows
    to hold them."""
    particles = build_particles(load_scene("dam_break"), overrides={"resolution.spacing": 0.0057150}, **QUIET)
    particles.validate()
    planes = math.ceil(support_over_h("wendland_c2", 2) * 1.2348)
    assert planes == 3
    names = particles.region_names
    assert names == ["column", "wall:x_lower", "wall:x_upper", "wall:y_lower"]
    dx = 0.4572 / 80
    floor = particles.position[particles.region_id == 3]
    assert np.unique(np.round(floor[:, 1] / dx, 6)).tolist() == [-2.5, -1.5, -0.5]
    left = particles.position[particles.region_id == 1]
    assert np.unique(np.round(left[:, 0] / dx, 6)).tolist() == [-2.5, -1.5, -0.5]
    assert left[:, 1].max() < 0.17145 and left[:, 1].min() < 0  # up to the open top, down into the floor corner
    assert particles.box_lower[:2] == pytest.approx([-3 * dx, -3 * dx])
    assert particles.box_size[1] == pytest.approx(0.17145 + 3 * dx)


def test_wall_entries_keep_only_the_layers_next_to_the_fluid_side():
    """Water column: 0.1-thick wall boxes, of which only particles within 3 spacings of the open box remain."""
    particles = build_particles(load_scene("water_column"), **QUIET)
    bottom = particles.position[particles.region_id == particles.region_names.index("wall:bottom")]
    assert np.unique(np.round(bottom[:, 1], 9)).tolist() == [-0.0625, -0.0375, -0.0125]
    # The walls start at the nearest water particle's pressure, rho0 g (H - y), with the Tait density of that, as
    # the solver's extrapolation gives them: from the top row's (y = 0.9875, beside the walls above the water) to
    # the bottom row's (y = 0.0125).
    walls = particles.region_id != 0

    def tait(y):
        return 1000 * (1000 * 9.81 * (1.0 - y) / (1000 * 44.29**2 / 7) + 1) ** (1 / 7)

    assert particles.density[walls].min() == pytest.approx(tait(0.9875), rel=1e-9)
    assert particles.density[walls].max() == pytest.approx(tait(0.0125), rel=1e-9)
    assert np.all(particles.velocity[particles.region_id != 0] == 0.0)


def test_injected_point_sets(tmp_path):
    """HDF5 (run-file layout) and VTU point sets are injected with their fields; earlier regions' particles
    closer than one spacing to them are removed."""
    points = np.array([[0.5 + 0.05 * i, 0.5 + 0.05 * j, 0.0] for i in range(-2, 3) for j in range(-2, 3)])
    with h5py.File(tmp_path / "cloud.h5", "w") as h5:
        group = h5.create_group("PartType0")
        group["Coordinates"] = points
        group["Masses"] = np.full(len(points), 0.5)
        group["Density"] = np.full(len(points), 2.0)
        group["Velocities"] = np.tile([1.0, -1.0, 0.0], (len(points), 1))
        group["InternalEnergy"] = np.full(len(points), 3.0)
    meshio.write(tmp_path / "cloud.vtu", meshio.Mesh(points, [("vertex", np.arange(len(points))[:, None])],
                                                     point_data={"density": np.full(len(points), 2.0),
                                                                 "pressure": np.full(len(points), 4.0)}))
    for file in ("cloud.h5", "cloud.vtu"):
        body = region("box", "", name="ambient") + f'\n[[region]]\nname = "cloud"\nshape = "points"\nfile = "{file}"\n'
        particles = build_particles(load_scene(scene_file(tmp_path, 2, body, 0.02)), **QUIET)
        particles.validate()
        cloud = particles.region_id == 1
        assert np.count_nonzero(cloud) == 25
        assert particles.density[cloud] == pytest.approx(2.0)
        ambient = particles.position[~cloud, :2]
        gap = np.sqrt(((ambient[:, None, :] - points[None, :, :2]) ** 2).sum(-1)).min()
        assert gap > 0.02
        if file == "cloud.h5":
            assert particles.mass[cloud] == pytest.approx(0.5)
            assert particles.pseudo_mass[cloud] == pytest.approx(0.25)  # mass / density
            assert particles.velocity[cloud, 0] == pytest.approx(1.0)
            assert particles.internal_energy[cloud] == pytest.approx(3.0)
        else:
            assert particles.internal_energy[cloud] == pytest.approx(4.0 / (0.4 * 2.0))


def _closed_tank(extent: str, multiple: int = 1, spacing: float = 0.0057150) -> tuple:
    """The dam break in a tank walled on every face, with an ideal-gas atmosphere filling it (extent, spacing
    multiple)."""
    text = (SCENES_DIR / "dam_break.toml").read_text().replace("[domain]", '[domain]\nwall_material = "water"')
    text = text.replace('[[region]]\nname = "column"', '[[region]]\nname = "column"\nmaterial = "water"')
    text += ('\n[[material]]\nname = "air"\neos = "ideal_gas"\ngamma = 1.4\n\n[atmosphere]\nmaterial = "air"\n'
             f'density_ratio = 1e-3\npressure = 1121.0\nextent = "{extent}"\nspacing_multiple = {multiple}\n')
    scene = load_scene_text(text).with_overrides({"resolution.spacing": spacing, "domain.boundary": "wall"})
    lines = []
    return scene, build_particles(scene, report=lines.append), lines


def test_filled_atmosphere_takes_every_free_lattice_point():
    """extent = "fill": the atmosphere and the column together hold every base-lattice point of the tank (80 x 30
    at a/10), and the builder says how many particles the atmosphere has."""
    _, particles, lines = _closed_tank("fill")
    names = np.array(particles.region_names)[particles.region_id]
    inside = ~np.char.startswith(names.astype(str), "wall:")
    assert np.count_nonzero(inside) == 80 * 30
    air = names == "atmosphere"
    assert np.count_nonzero(air) == 80 * 30 - 10 * 20
    assert any(f"atmosphere: {np.count_nonzero(air):,} particles filling the box" in line for line in lines)


def test_coarse_atmosphere_tiles_the_tank_beyond_its_shell():
    """spacing_multiple = 2: within the thickness of the column the base lattice, beyond it blocks of 2 x 2 base
    points merged into one particle of 4 cell volumes at their centre. The atmosphere's volume is the tank's
    less the column's, exactly (no gap, no overlap); every coarse particle lies beyond the thickness, and the
    count says what it saved."""
    scene, coarse, lines = _closed_tank("fill", 2)
    _, fine, _ = _closed_tank("fill")
    dx = 0.4572 / 80

    def atmosphere(particles):
        return np.array(particles.region_names)[particles.region_id] == "atmosphere"

    volume = coarse.pseudo_mass[atmosphere(coarse)]
    assert float(np.sum(volume)) == pytest.approx(0.4572 * 0.17145 - 0.05715 * 0.1143, rel=1e-9)
    assert set(np.round(volume / dx**2, 9)) == {1.0, 4.0}
    big = coarse.position[atmosphere(coarse) & (coarse.pseudo_mass > 2 * dx**2), :2]
    column = coarse.position[coarse.region_id == 0, :2]
    reach = scene.atmosphere.thickness * 1.2348 * dx
    gap = np.sqrt(((big[:, None, :] - column[None, :, :]) ** 2).sum(-1)).min()
    assert gap > reach
    assert np.count_nonzero(atmosphere(coarse)) < 0.5 * np.count_nonzero(atmosphere(fine))
    assert any("coarser lattice beyond" in line and "saved" in line for line in lines)


def test_shell_with_a_coarse_lattice_is_an_error():
    with pytest.raises(SceneError, match="atmosphere.spacing_multiple"):
        load_scene("dam_break").with_overrides({"atmosphere.material": "water", "atmosphere.spacing_multiple": 2})


def test_gas_walls_take_the_adjacent_fluids_state():
    """Rayleigh-Taylor: the domain walls of an ideal gas (top and bottom) take the density and pressure of the
    nearest gas particle, heavy at the top and light at the bottom, so that their u is positive (the solver
    rejects u = 0, which the walls had before)."""
    particles = build_particles(load_scene("rayleigh_taylor"), overrides={"resolution.particles_per_unit_length": 32},
                                **QUIET)
    particles.validate()
    names = np.array(particles.region_names)[particles.region_id]
    top, bottom = names == "wall:y_upper", names == "wall:y_lower"
    assert particles.density[top] == pytest.approx(2.0) and particles.density[bottom] == pytest.approx(1.0)
    pressure = 0.4 * particles.density * particles.internal_energy
    assert np.all(pressure[top | bottom] > 1.5)
    heavy_top = pressure[names == "heavy"].min()
    assert pressure[top].max() == pytest.approx(heavy_top, rel=1e-9)


def test_gas_walls_without_a_positive_pressure_are_caught(tmp_path):
    """What the solver would reject (a gas wall particle with u <= 0) is a scene error naming the key."""
    with pytest.raises(SceneError, match="domain.wall_pressure"):
        load_scene("rayleigh_taylor").with_overrides({"domain.wall_pressure": 0.0})
    body = (region("box", "upper = [1.0, 0.8]", name="gas")
            + '\n[[wall]]\nname = "lid"\nshape = "box"\nlower = [0.0, 0.9]\nupper = [1.0, 1.0]\npressure = 0.0\n'
            + 'density = 1.0\n')
    scene_path = scene_file(tmp_path, 2, body, 0.05)
    with pytest.raises(SceneError, match=r"wall\[1\].pressure"):
        build_particles(load_scene(scene_path), **QUIET)
