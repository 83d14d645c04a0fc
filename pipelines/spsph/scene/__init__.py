"""Geometry-driven scenes: a TOML scene format (SCENES.md) that builds initial particles from primitives,
meshes and injected point sets, validated with errors that name the file, the key and what was expected.

    scene = load_scene("hydrostatic_square")            # or a path to a .toml file
    particles = build_particles(scene, overrides={"resolution.spacing": 1 / 32})
    write_preview(scene, particles, "runs/hydrostatic_square/preview")
"""

from .builder import build_particles
from .errors import SceneError
from .loader import SCENES_DIR, load_scene, shipped_scenes
from .model import Scene
from .preview import write_preview

__all__ = ["SCENES_DIR", "Scene", "SceneError", "build_particles", "load_scene", "shipped_scenes", "write_preview"]
