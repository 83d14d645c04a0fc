"""Lattices that tile the box: square/cubic and hexagonal/hcp, addressed by integer plane indices so that
a window of the box (a region's bounds, or wall layers just outside it) can be generated on its own."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

LATTICE_KINDS = {1: ("square",), 2: ("square", "hexagonal"), 3: ("cubic", "hcp")}
# Names accepted for the other dimension's lattice of the same family.
LATTICE_SYNONYMS = {"cubic": "square", "hcp": "hexagonal"}


def canonical_lattice(kind: str, dimension: int) -> str:
    """The lattice name of this dimension for kind (square <-> cubic, hexagonal <-> hcp)."""
    family = LATTICE_SYNONYMS.get(kind, kind)
    if dimension == 3:
        return {"square": "cubic", "hexagonal": "hcp"}[family]
    return family


# Plane spacing along each axis over the nearest-neighbour distance a.
_PLANE_SPACING = {
    "square": (1.0, 1.0, 1.0),
    "cubic": (1.0, 1.0, 1.0),
    "hexagonal": (1.0, math.sqrt(3.0) / 2.0, 1.0),
    "hcp": (1.0, math.sqrt(3.0) / 2.0, math.sqrt(2.0 / 3.0)),
}
# Axes whose plane count must be even so that the stacking repeats across a periodic box.
_EVEN_AXES = {"square": (), "cubic": (), "hexagonal": (1,), "hcp": (1, 2)}


def cell_volume_factor(kind: str, dimension: int) -> float:
    """Volume per lattice point over a^D (1 square/cubic, sqrt(3)/2 hexagonal, 1/sqrt(2) hcp)."""
    return float(np.prod(_PLANE_SPACING[kind][:dimension]))


@dataclass(frozen=True)
class Lattice:
    """Points lower + (index + offset) * step, offset in (0, 1) per axis; counts planes tile the box exactly."""

    kind: str
    dimension: int
    spacing: float  # requested nearest-neighbour distance
    lower: np.ndarray  # (3,)
    step: np.ndarray  # (3,) plane spacing per axis after tiling
    counts: np.ndarray  # (3,) planes per axis inside the box (1 beyond the dimension)

    @classmethod
    def tiling(cls, kind: str, dimension: int, lower: np.ndarray, size: np.ndarray, spacing: float) -> Lattice:
        """The lattice of nearest-neighbour distance ~spacing whose planes tile the box [lower, lower + size)."""
        counts = np.ones(3, dtype=np.int64)
        step = np.ones(3)
        for axis in range(dimension):
            nominal = spacing * _PLANE_SPACING[kind][axis]
            count = max(1, int(round(size[axis] / nominal)))
            if axis in _EVEN_AXES[kind]:
                count = max(2, 2 * int(round(size[axis] / (2.0 * nominal))))
            counts[axis] = count
            step[axis] = size[axis] / count
        return cls(kind, dimension, spacing, np.asarray(lower, dtype=float).copy(), step, counts)

    @property
    def nominal_step(self) -> np.ndarray:
        """Plane spacing per axis before tiling adjusted it."""
        return self.spacing * np.asarray(_PLANE_SPACING[self.kind])

    @property
    def cell_volume(self) -> float:
        """Volume (area, length) per lattice point."""
        return float(np.prod(self.step[: self.dimension]))

    @property
    def local_spacing(self) -> float:
        """cell_volume^(1/D): the spacing h is set from."""
        return self.cell_volume ** (1.0 / self.dimension)

    def window(self, lower: np.ndarray, upper: np.ndarray, first_limit: np.ndarray | None = None,
               last_limit: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Index range [first, last) of the planes that may hold points in [lower, upper], within the
        limits (default: the box's planes [0, counts); wall layers use limits beyond it)."""
        first_limit = np.zeros(3, dtype=np.int64) if first_limit is None else first_limit
        last_limit = self.counts if last_limit is None else last_limit
        first = first_limit.copy()
        last = last_limit.copy()
        for axis in range(self.dimension):
            low = math.floor((lower[axis] - self.lower[axis]) / self.step[axis]) - 1
            high = math.ceil((upper[axis] - self.lower[axis]) / self.step[axis]) + 1
            first[axis] = min(max(low, first_limit[axis]), last_limit[axis])
            last[axis] = max(min(high, last_limit[axis]), first[axis])
        return first, last

    def count(self, first: np.ndarray, last: np.ndarray) -> int:
        """Number of points in an index window."""
        return int(np.prod(np.maximum(last - first, 0)[: self.dimension]))

    def indices(self, first: np.ndarray, last: np.ndarray) -> np.ndarray:
        """Every (i, j, k) in [first, last) as an (N, 3) int array (unused axes 0)."""
        ranges = [np.arange(first[axis], last[axis]) if axis < self.dimension else np.zeros(1, dtype=np.int64)
                  for axis in range(3)]
        grid = np.meshgrid(*ranges, indexing="ij")
        return np.stack([g.ravel() for g in grid], axis=1).astype(np.int64)

    def linear_index(self, indices: np.ndarray) -> np.ndarray:
        """x-major position of in-box indices in the whole lattice (the order of indices(0, counts))."""
        d = self.dimension
        return np.ravel_multi_index(tuple(indices[:, :d].T), tuple(int(c) for c in self.counts[:d]))

    def positions(self, indices: np.ndarray) -> np.ndarray:
        """Positions of lattice indices (N, 3); indices may lie outside [0, counts) (wall layers)."""
        offset = np.full(indices.shape, 0.5)
        if self.kind in ("hexagonal", "hcp"):
            # rows alternate by half a spacing; B layers of hcp sit over the triangle centres (a/2, a sqrt(3)/6)
            layer_b = indices[:, 2] % 2 if self.kind == "hcp" else 0
            offset[:, 0] = 0.25 + 0.5 * ((indices[:, 1] + layer_b) % 2)
            offset[:, 1] = 0.5 + layer_b / 3.0
        positions = self.lower + (indices + offset) * self.step
        positions[:, self.dimension:] = 0.0
        return positions
