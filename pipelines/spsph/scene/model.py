"""The validated scene: plain dataclasses that the builder reads (the loader makes them)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .expressions import Expression
from .geometry import Shape


@dataclass(frozen=True)
class Field:
    """A scalar field: a constant or an expression of x, y, z."""

    key: str  # where it was given, for messages, e.g. "region[2].density"
    constant: float | None = None
    expression: Expression | None = None

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        if self.expression is not None:
            return self.expression.evaluate(points)
        return np.full(len(points), float(self.constant))

    @property
    def text(self) -> str:
        return self.expression.source if self.expression is not None else repr(self.constant)


@dataclass(frozen=True)
class Fields:
    """Initial fields of a region or wall; None where the scene gives none."""

    density: Field | None
    pressure: Field | None
    internal_energy: Field | None
    velocity: tuple[Field, ...] | None


@dataclass(frozen=True)
class Material:
    name: str
    eos: str
    parameters: dict[str, float]

    def as_dict(self) -> dict:
        """The form the run file stores: {"name", "eos", "parameters"}."""
        return {"name": self.name, "eos": self.eos, "parameters": dict(self.parameters)}


@dataclass(frozen=True)
class Region:
    """A [[region]] (fluid) or [[wall]] (boundary particles) entry."""

    key: str  # "region[2]" or "wall[1]"
    name: str
    material_id: int
    shape: Shape
    fields: Fields
    clip: bool = False
    layers: int | None = None  # walls only: thickness in lattice planes (None: from the kernel support)


@dataclass(frozen=True)
class Face:
    """One face of the domain box: axis, side (0 lower, 1 upper) and its boundary kind."""

    axis: int
    side: int
    kind: str  # "periodic" | "open" | "wall"

    @property
    def name(self) -> str:
        return f"{'xyz'[self.axis]}_{('lower', 'upper')[self.side]}"


@dataclass(frozen=True)
class Domain:
    lower: np.ndarray  # (3,)
    upper: np.ndarray  # (3,)
    faces: tuple[Face, ...]
    wall_layers: int | None
    wall_material_id: int
    wall_density: float | None
    wall_pressure: float | None = None  # None: the atmosphere's pressure (liquids), from the adjacent fluid (gases)

    @property
    def size(self) -> np.ndarray:
        return self.upper - self.lower

    @property
    def periodic(self) -> np.ndarray:
        """(3,) bools; axes beyond the dimension count as periodic (as in the run file's default)."""
        result = np.ones(3, dtype=bool)
        for face in self.faces:
            result[face.axis] = face.kind == "periodic"
        return result


@dataclass(frozen=True)
class Resolution:
    spacing: float
    lattice: str
    density_jump: str  # "equal_spacing" | "equal_mass"
    reference_density: float | None
    jitter_fraction: float
    jitter_seed: int
    max_particles: float


@dataclass(frozen=True)
class Atmosphere:
    density_ratio: float | None
    density: float | None
    pressure: float
    thickness: float  # in smoothing lengths
    material_id: int
    extent: str = "shell"  # "shell": within thickness of the fluid; "fill": every free lattice point of the box
    spacing_multiple: int = 1  # fill: beyond thickness, a lattice this many times coarser


@dataclass(frozen=True)
class Scene:
    """A loaded, validated scene. raw is the TOML table after overrides; text the file's text. The loader's
    scenes (loader.LoadedScene) also take more overrides (with_overrides)."""

    path: Path
    file: str
    text: str
    raw: dict
    overrides: dict
    name: str
    description: str
    dimension: int
    length_unit: str | None
    domain: Domain
    resolution: Resolution
    materials: tuple[Material, ...]
    regions: tuple[Region, ...]
    walls: tuple[Region, ...]
    gravity: np.ndarray | None  # (3,)
    atmosphere: Atmosphere | None
    parameters: dict  # solver /Parameters
    reference: dict = field(default_factory=dict)
