"""The particle set a scene produces and a run file stores (contract: /tmp/spec/contract.md, "Run file")."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# The solver's parameter table (src/core/config.hpp, for_each_parameter): name -> Python type of the value.
SOLVER_PARAMETER_TYPES: dict[str, type] = {
    "method": str,
    "kernel": str,
    "eta": float,
    "cfl": float,
    "start_time": float,
    "end_time": float,
    "output_interval": float,
    "checkpoint_interval": float,
    "viscosity_alpha": float,
    "viscosity_beta": float,
    "viscosity_switch": str,
    "diffusion_alpha": float,
    "spsph_variant": str,
    "diffusion_cfl": float,
    "h_tolerance": float,
    "h_min": float,
    "h_max": float,
    "dt_min": float,
    "grad_h": int,
    "threads": int,
    "gravity_x": float,
    "gravity_y": float,
    "gravity_z": float,
    "wcsph_delta": float,
    "wall_slip": str,
    "acceleration_cfl": float,
    "viscous_cfl": float,
    "mass_calibration": str,
    "pseudo_mass_start": str,
}

# Per-particle scalar fields that must be finite and strictly positive.
_POSITIVE_FIELDS = ("mass", "smoothing_length", "pseudo_mass", "density")


@dataclass
class Particles:
    """Initial conditions of one run: particles, box, materials and solver parameters."""

    dimension: int
    box_lower: np.ndarray  # (3,) lower corner
    box_size: np.ndarray  # (3,) edge lengths
    periodic: np.ndarray  # (3,) bool
    position: np.ndarray  # (N, 3); unused components are 0
    velocity: np.ndarray  # (N, 3)
    mass: np.ndarray  # (N,)
    internal_energy: np.ndarray  # (N,) specific internal energy u
    smoothing_length: np.ndarray  # (N,) h
    pseudo_mass: np.ndarray  # (N,) SPSPH's Z
    density: np.ndarray  # (N,) physical density rho
    material_id: np.ndarray  # (N,) int32, index into materials
    particle_id: np.ndarray  # (N,) int64, unique
    region_id: np.ndarray  # (N,) int32, index into region_names
    region_names: list[str]
    materials: list[dict]  # {"name": str, "eos": str, "parameters": {name: float}}
    parameters: dict  # solver /Parameters, names as in SOLVER_PARAMETER_TYPES
    scene_name: str
    scene_text: str = field(default="")

    @property
    def count(self) -> int:
        """Number of particles."""
        return int(np.shape(self.position)[0])

    def validate(self) -> None:
        """Raises ValueError naming the first field whose shape, type or values are wrong."""
        if self.dimension not in (1, 2, 3):
            raise ValueError(f"dimension: expected 1, 2 or 3, got {self.dimension!r}")
        for name in ("box_lower", "box_size"):
            _check_array(name, getattr(self, name), (3,))
        if np.any(np.asarray(self.box_size) <= 0.0):
            raise ValueError(f"box_size: every edge must be positive, got {self.box_size}")
        periodic = np.asarray(self.periodic)
        if periodic.shape != (3,) or periodic.dtype != np.bool_:
            raise ValueError(f"periodic: expected 3 bools, got {self.periodic!r}")

        n = self.count
        for name in ("position", "velocity"):
            values = _check_array(name, getattr(self, name), (n, 3))
            if np.any(values[:, self.dimension:] != 0.0):
                raise ValueError(f"{name}: components beyond dimension {self.dimension} must be 0")
        for name in ("mass", "internal_energy", "smoothing_length", "pseudo_mass", "density"):
            _check_array(name, getattr(self, name), (n,))
        for name in _POSITIVE_FIELDS:
            if np.any(np.asarray(getattr(self, name)) <= 0.0):
                raise ValueError(f"{name}: every value must be positive")
        if np.any(np.asarray(self.internal_energy) < 0.0):
            raise ValueError("internal_energy: every value must be >= 0")
        self._validate_inside_box()

        _check_ids("material_id", self.material_id, n, np.int32, len(self.materials))
        _check_ids("region_id", self.region_id, n, np.int32, len(self.region_names))
        _check_ids("particle_id", self.particle_id, n, np.int64, None)
        if np.unique(self.particle_id).size != n:
            raise ValueError("particle_id: values must be unique")

        if not all(isinstance(name, str) and name for name in self.region_names):
            raise ValueError(f"region_names: expected non-empty strings, got {self.region_names!r}")
        for index, material in enumerate(self.materials):
            _check_material(index, material)
        _check_parameters(self.parameters)
        if not isinstance(self.scene_name, str) or not self.scene_name:
            raise ValueError(f"scene_name: expected a non-empty string, got {self.scene_name!r}")
        if not isinstance(self.scene_text, str):
            raise ValueError("scene_text: expected a string")

    def _validate_inside_box(self) -> None:
        """Periodic axes are half-open [lower, lower + size), others closed."""
        lower = np.asarray(self.box_lower, dtype=float)
        upper = lower + np.asarray(self.box_size, dtype=float)
        position = np.asarray(self.position, dtype=float)
        for axis in range(self.dimension):
            x = position[:, axis]
            outside = (x < lower[axis]) | ((x >= upper[axis]) if self.periodic[axis] else (x > upper[axis]))
            if np.any(outside):
                raise ValueError(f"position: {int(np.count_nonzero(outside))} particles lie outside the box "
                                 f"along axis {axis} ([{lower[axis]}, {upper[axis]}))")


def _check_array(name: str, values: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    array = np.asarray(values)
    if array.shape != shape:
        raise ValueError(f"{name}: expected shape {shape}, got {array.shape}")
    if not np.issubdtype(array.dtype, np.number) or np.issubdtype(array.dtype, np.complexfloating):
        raise ValueError(f"{name}: expected real numbers, got dtype {array.dtype}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: contains non-finite values")
    return array


def _check_ids(name: str, values: np.ndarray, n: int, dtype: type, bound: int | None) -> None:
    array = np.asarray(values)
    if array.shape != (n,) or array.dtype != dtype:
        raise ValueError(f"{name}: expected shape ({n},) and dtype {np.dtype(dtype)}, "
                         f"got {array.shape} {array.dtype}")
    if bound is not None and n > 0 and (array.min() < 0 or array.max() >= bound):
        raise ValueError(f"{name}: values must lie in [0, {bound}), got [{array.min()}, {array.max()}]")


def _check_material(index: int, material: dict) -> None:
    where = f"materials[{index}]"
    if set(material) != {"name", "eos", "parameters"}:
        raise ValueError(f"{where}: expected keys name, eos, parameters, got {sorted(material)}")
    for key in ("name", "eos"):
        if not isinstance(material[key], str) or not material[key]:
            raise ValueError(f"{where}.{key}: expected a non-empty string, got {material[key]!r}")
    for key, value in material["parameters"].items():
        if not _is_real(value) or not math.isfinite(value):
            raise ValueError(f"{where}.parameters.{key}: expected a finite number, got {value!r}")


def _check_parameters(parameters: dict) -> None:
    for name, value in parameters.items():
        if name not in SOLVER_PARAMETER_TYPES:
            raise ValueError(f"parameters.{name}: unknown solver parameter; valid: "
                             f"{', '.join(SOLVER_PARAMETER_TYPES)}")
        expected = SOLVER_PARAMETER_TYPES[name]
        if expected is str:
            valid = isinstance(value, str) and bool(value)
        elif expected is int:
            valid = isinstance(value, (int, np.integer)) and not isinstance(value, bool)
        else:
            valid = _is_real(value) and math.isfinite(value)
        if not valid:
            raise ValueError(f"parameters.{name}: expected {expected.__name__}, got {value!r}")


def _is_real(value: object) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
