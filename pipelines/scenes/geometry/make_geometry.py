#!/usr/bin/python3
"""Writes the geometry files of the shipped mesh-driven scenes (run it from anywhere; deterministic):

    plate_with_hole.msh   2D Gmsh triangle mesh of a slotted plate with a circular hole (plate_with_hole_2d)
    torus.stl             closed, outward-oriented binary STL torus, R = 0.25, r = 0.1 (torus_3d)

Needs gmsh's Python API (Debian python3-gmsh) and meshio; run with /usr/bin/python3."""

from __future__ import annotations

import math
from pathlib import Path

import meshio
import numpy as np

HERE = Path(__file__).resolve().parent

# Plate outline (counter-clockwise) with a slot cut from the top edge, and a hole of this centre and radius.
PLATE_OUTLINE = [(-0.3, -0.3), (0.3, -0.3), (0.3, 0.3), (0.05, 0.3), (0.05, 0.1), (-0.05, 0.1), (-0.05, 0.3),
                 (-0.3, 0.3)]
HOLE_CENTER = (0.0, -0.1)
HOLE_RADIUS = 0.1
TORUS_MAJOR_RADIUS = 0.25
TORUS_MINOR_RADIUS = 0.1


def write_plate_with_hole(path: Path, mesh_size: float = 0.02) -> None:
    """Meshes the plane surface between the outline and the hole with Gmsh (MSH 4.1 ASCII)."""
    import gmsh

    gmsh.initialize(["-noenv"])
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("plate_with_hole")
        geo = gmsh.model.geo
        corners = [geo.addPoint(x, y, 0.0, mesh_size) for x, y in PLATE_OUTLINE]
        outline = [geo.addLine(corners[i], corners[(i + 1) % len(corners)]) for i in range(len(corners))]
        cx, cy = HOLE_CENTER
        centre = geo.addPoint(cx, cy, 0.0, mesh_size)
        rim = [geo.addPoint(cx + HOLE_RADIUS * math.cos(a), cy + HOLE_RADIUS * math.sin(a), 0.0, mesh_size)
               for a in (0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi)]
        arcs = [geo.addCircleArc(rim[i], centre, rim[(i + 1) % 4]) for i in range(4)]
        surface = geo.addPlaneSurface([geo.addCurveLoop(outline), geo.addCurveLoop(arcs)])
        geo.synchronize()
        group = gmsh.model.addPhysicalGroup(2, [surface])
        gmsh.model.setPhysicalName(2, group, "plate")
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 0)
        gmsh.model.mesh.generate(2)
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


def torus_surface(major: float, minor: float, around: int, across: int) -> tuple[np.ndarray, np.ndarray]:
    """A closed torus of 2 x around x across triangles, faces oriented outwards."""
    u = np.linspace(0.0, 2.0 * math.pi, around, endpoint=False)
    v = np.linspace(0.0, 2.0 * math.pi, across, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    ring = major + minor * np.cos(vv)
    points = np.stack([ring * np.cos(uu), ring * np.sin(uu), minor * np.sin(vv)], axis=-1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(around), np.arange(across), indexing="ij")
    a = i * across + j
    b = ((i + 1) % around) * across + j
    c = ((i + 1) % around) * across + (j + 1) % across
    d = i * across + (j + 1) % across
    triangles = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    return points, triangles


def write_torus(path: Path) -> None:
    points, triangles = torus_surface(TORUS_MAJOR_RADIUS, TORUS_MINOR_RADIUS, 48, 24)
    meshio.write(path, meshio.Mesh(points, [("triangle", triangles)]), file_format="stl", binary=True)


def main() -> None:
    write_plate_with_hole(HERE / "plate_with_hole.msh")
    write_torus(HERE / "torus.stl")
    print(f"wrote {HERE / 'plate_with_hole.msh'} and {HERE / 'torus.stl'}")


if __name__ == "__main__":
    main()
