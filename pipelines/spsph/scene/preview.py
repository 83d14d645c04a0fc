"""The preview: particles and region geometry as VTU files for ParaView, without running anything."""

from __future__ import annotations

import json
import re
from pathlib import Path

import meshio
import numpy as np

from . import eos as eos_module
from .model import Scene


def particle_pressure(particles) -> np.ndarray:
    """P of every particle from its material's EoS."""
    pressure = np.zeros(particles.count)
    for material_id, material in enumerate(particles.materials):
        mine = particles.material_id == material_id
        pressure[mine] = eos_module.pressure(material["eos"], material["parameters"], particles.density[mine],
                                             particles.internal_energy[mine])
    return pressure


def _file_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def write_preview(scene: Scene, particles, out_dir: str | Path) -> list[Path]:
    """Writes particles.vtu (one vertex per particle with every field, material_id and region_id), one
    region_<k>_<name>.vtu per region or wall that has a geometry (mesh, polygon, box, ball, cylinder,
    point set), and legend.json naming the region and material ids. Returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    point_data = {
        "density": particles.density, "pressure": particle_pressure(particles),
        "internal_energy": particles.internal_energy, "velocity": particles.velocity, "mass": particles.mass,
        "smoothing_length": particles.smoothing_length, "pseudo_mass": particles.pseudo_mass,
        "material_id": particles.material_id.astype(np.int32), "region_id": particles.region_id.astype(np.int32),
        "particle_id": particles.particle_id.astype(np.int64),
    }
    cells = [("vertex", np.arange(particles.count, dtype=np.int64)[:, None])]
    written = [out / "particles.vtu"]
    meshio.write(written[0], meshio.Mesh(particles.position, cells, point_data=point_data), binary=True,
                 compression="zlib")
    legend_regions = []
    entries = [(region, "region") for region in scene.regions] + [(wall, "wall") for wall in scene.walls]
    for number, (entry, section) in enumerate(entries):
        name = entry.name if section == "region" else f"wall:{entry.name}"
        region_id = particles.region_names.index(name)
        geometry = entry.shape.geometry()
        geometry_file = None
        if geometry is not None:
            path = out / f"region_{number:02d}_{_file_name(name)}.vtu"
            points = np.zeros((len(geometry.points), 3))
            points[:, : geometry.points.shape[1]] = geometry.points
            meshio.write(path, meshio.Mesh(points, geometry.cells), binary=True, compression="zlib")
            written.append(path)
            geometry_file = path.name
        legend_regions.append({"region_id": region_id, "name": name, "shape": entry.shape.kind,
                               "particles": int(np.count_nonzero(particles.region_id == region_id)),
                               "geometry": geometry_file})
    for region_id, name in enumerate(particles.region_names):
        if name not in [entry["name"] for entry in legend_regions]:
            legend_regions.append({"region_id": region_id, "name": name, "shape": None,
                                   "particles": int(np.count_nonzero(particles.region_id == region_id)),
                                   "geometry": None})
    legend = {"scene": scene.name, "dimension": particles.dimension, "particles": particles.count,
              "regions": sorted(legend_regions, key=lambda entry: entry["region_id"]),
              "materials": [{"material_id": i, **m} for i, m in enumerate(particles.materials)]}
    written.append(out / "legend.json")
    written[-1].write_text(json.dumps(legend, indent=2) + "\n", encoding="utf-8")
    return written
