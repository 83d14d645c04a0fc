"""Region shapes: an inside test, bounds, measure (length, area or volume) and a preview geometry, each
under an optional scale -> rotate -> translate transform (applied to queries as its inverse)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import meshio
import numpy as np

_PAIRS_PER_CHUNK = 4_000_000


@dataclass(frozen=True)
class Transform:
    """x_scene = R (s * x_shape) + t."""

    scale: np.ndarray  # (3,)
    rotation: np.ndarray  # (3, 3)
    translation: np.ndarray  # (3,)

    @classmethod
    def identity(cls) -> Transform:
        return cls(np.ones(3), np.eye(3), np.zeros(3))

    @classmethod
    def from_angles(cls, scale: np.ndarray, degrees: np.ndarray, translation: np.ndarray) -> Transform:
        """Rotation by degrees about x, then y, then z (a 2D scene gives only the angle about z)."""
        rx, ry, rz = np.radians(degrees)
        about_x = np.array([[1, 0, 0], [0, math.cos(rx), -math.sin(rx)], [0, math.sin(rx), math.cos(rx)]])
        about_y = np.array([[math.cos(ry), 0, math.sin(ry)], [0, 1, 0], [-math.sin(ry), 0, math.cos(ry)]])
        about_z = np.array([[math.cos(rz), -math.sin(rz), 0], [math.sin(rz), math.cos(rz), 0], [0, 0, 1]])
        return cls(np.asarray(scale, float), about_z @ about_y @ about_x, np.asarray(translation, float))

    def forward(self, points: np.ndarray) -> np.ndarray:
        return (points * self.scale) @ self.rotation.T + self.translation

    def inverse(self, points: np.ndarray) -> np.ndarray:
        return ((points - self.translation) @ self.rotation) / self.scale

    def measure_factor(self, dimension: int) -> float:
        """How the transform scales lengths, areas or volumes."""
        return float(np.prod(self.scale[:dimension]))

    def box_bounds(self, lower: np.ndarray, upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Axis-aligned bounds of the transformed box [lower, upper]."""
        corners = np.array([[lower[0] if i == 0 else upper[0], lower[1] if j == 0 else upper[1],
                             lower[2] if k == 0 else upper[2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        moved = self.forward(corners)
        return moved.min(axis=0), moved.max(axis=0)


class Shape:
    """Base of every region shape; points are (N, 3) with zeros beyond the dimension."""

    kind = "shape"

    def __init__(self, dimension: int, transform: Transform) -> None:
        self.dimension = dimension
        self.transform = transform

    def contains(self, points: np.ndarray) -> np.ndarray:
        """Boolean mask of the points inside the shape."""
        local = self.transform.inverse(points)
        local[:, self.dimension:] = 0.0
        return self._contains_local(local)

    def bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Axis-aligned bounds in the scene, or None when unbounded."""
        local = self._local_bounds()
        if local is None:
            return None
        lower, upper = self.transform.box_bounds(*local)
        lower[self.dimension:] = 0.0
        upper[self.dimension:] = 0.0
        return lower, upper

    def measure(self) -> float | None:
        """Length, area or volume in the scene, or None when unbounded."""
        local = self._local_measure()
        return None if local is None else local * self.transform.measure_factor(self.dimension)

    def geometry(self) -> meshio.Mesh | None:
        """The outline or surface for the preview, in scene coordinates, or None."""
        local = self._local_geometry()
        if local is None:
            return None
        return meshio.Mesh(self.transform.forward(local.points), local.cells)

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _local_bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        raise NotImplementedError

    def _local_measure(self) -> float | None:
        raise NotImplementedError

    def _local_geometry(self) -> meshio.Mesh | None:
        raise NotImplementedError


class BoxShape(Shape):
    """Half-open box lower <= x < upper on every axis (the convention of the periodic box)."""

    kind = "box"

    def __init__(self, dimension: int, transform: Transform, lower: np.ndarray, upper: np.ndarray) -> None:
        super().__init__(dimension, transform)
        self.lower = lower
        self.upper = upper

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        d = self.dimension
        return np.all((points[:, :d] >= self.lower[:d]) & (points[:, :d] < self.upper[:d]), axis=1)

    def _local_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.lower, self.upper

    def _local_measure(self) -> float:
        return float(np.prod((self.upper - self.lower)[: self.dimension]))

    def _local_geometry(self) -> meshio.Mesh:
        (x0, y0, z0), (x1, y1, z1) = self.lower, self.upper
        if self.dimension == 1:
            return meshio.Mesh(np.array([[x0, 0, 0], [x1, 0, 0]], float), [("line", np.array([[0, 1]]))])
        if self.dimension == 2:
            points = np.array([[x0, y0, 0], [x1, y0, 0], [x1, y1, 0], [x0, y1, 0]], float)
            return meshio.Mesh(points, [("quad", np.array([[0, 1, 2, 3]]))])
        points = np.array([[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                           [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], float)
        return meshio.Mesh(points, [("hexahedron", np.arange(8)[None, :])])


class BallShape(Shape):
    """Closed ball |x - center| <= radius (an interval in 1D, a disc in 2D)."""

    kind = "ball"

    def __init__(self, dimension: int, transform: Transform, center: np.ndarray, radius: float) -> None:
        super().__init__(dimension, transform)
        self.center = center
        self.radius = radius

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        return np.sum((points - self.center) ** 2, axis=1) <= self.radius**2

    def _local_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.center - self.radius, self.center + self.radius

    def _local_measure(self) -> float:
        return (2.0 * self.radius, math.pi * self.radius**2, 4.0 / 3.0 * math.pi * self.radius**3)[self.dimension - 1]

    def _local_geometry(self) -> meshio.Mesh:
        if self.dimension == 1:
            points = np.array([self.center - [self.radius, 0, 0], self.center + [self.radius, 0, 0]])
            return meshio.Mesh(points, [("line", np.array([[0, 1]]))])
        if self.dimension == 2:
            angle = np.linspace(0.0, 2.0 * math.pi, 128, endpoint=False)
            ring = np.stack([np.cos(angle), np.sin(angle), np.zeros_like(angle)], axis=1)
            return _ring_lines([self.center + self.radius * ring])
        vertices, faces = uv_sphere(16, 32)
        return meshio.Mesh(self.center + self.radius * vertices, [("triangle", faces)])


class CylinderShape(Shape):
    """Closed cylinder of radius around the segment start -> end (a rotated rectangle in 2D)."""

    kind = "cylinder"

    def __init__(self, dimension: int, transform: Transform, start: np.ndarray, end: np.ndarray,
                 radius: float) -> None:
        super().__init__(dimension, transform)
        self.start = start
        self.end = end
        self.radius = radius
        self.length = float(np.linalg.norm(end - start))
        self.axis = (end - start) / self.length

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        relative = points - self.start
        along = relative @ self.axis
        across = relative - np.outer(along, self.axis)
        return (along >= 0.0) & (along <= self.length) & (np.sum(across**2, axis=1) <= self.radius**2)

    def _local_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """The end discs reach radius x sqrt(1 - axis_a^2) beyond the ends along axis a."""
        ends = np.stack([self.start, self.end])
        reach = self.radius * np.sqrt(np.clip(1.0 - self.axis**2, 0.0, 1.0))
        reach[self.dimension:] = 0.0
        return ends.min(axis=0) - reach, ends.max(axis=0) + reach

    def _local_measure(self) -> float:
        if self.dimension == 2:
            return 2.0 * self.radius * self.length
        return math.pi * self.radius**2 * self.length

    def _local_geometry(self) -> meshio.Mesh:
        normal, binormal = _perpendiculars(self.axis, self.dimension)
        if self.dimension == 2:
            corners = [self.start - self.radius * normal, self.end - self.radius * normal,
                       self.end + self.radius * normal, self.start + self.radius * normal]
            return meshio.Mesh(np.array(corners), [("quad", np.array([[0, 1, 2, 3]]))])
        angle = np.linspace(0.0, 2.0 * math.pi, 48, endpoint=False)
        ring = self.radius * (np.outer(np.cos(angle), normal) + np.outer(np.sin(angle), binormal))
        n = len(angle)
        points = np.concatenate([self.start + ring, self.end + ring, [self.start, self.end]])
        following = (np.arange(n) + 1) % n
        side = np.concatenate([np.stack([np.arange(n), following, following + n], axis=1),
                               np.stack([np.arange(n), following + n, np.arange(n) + n], axis=1)])
        caps = np.concatenate([np.stack([np.full(n, 2 * n), following, np.arange(n)], axis=1),
                               np.stack([np.full(n, 2 * n + 1), np.arange(n) + n, following + n], axis=1)])
        return meshio.Mesh(points, [("triangle", np.concatenate([side, caps]))])


class HalfSpaceShape(Shape):
    """Closed half-space (x - point) . normal <= 0: the side the normal points away from."""

    kind = "half_space"

    def __init__(self, dimension: int, transform: Transform, point: np.ndarray, normal: np.ndarray) -> None:
        super().__init__(dimension, transform)
        self.point = point
        self.normal = normal / np.linalg.norm(normal)

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        return (points - self.point) @ self.normal <= 0.0

    def _local_bounds(self) -> None:
        return None

    def _local_measure(self) -> None:
        return None

    def _local_geometry(self) -> None:
        return None


class PolygonShape(Shape):
    """2D polygon with holes: even-odd rule over every ring, half-open on edges (lower-left edges inside)."""

    kind = "polygon"

    def __init__(self, dimension: int, transform: Transform, rings: list[np.ndarray]) -> None:
        super().__init__(dimension, transform)
        self.rings = rings  # each (M, 3) with z = 0; the first is the outline, the others holes

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        starts = np.concatenate(self.rings)
        ends = np.concatenate([np.roll(ring, -1, axis=0) for ring in self.rings])
        keep = starts[:, 1] != ends[:, 1]  # horizontal edges never cross a horizontal ray
        starts, ends = starts[keep], ends[keep]
        crossings = np.zeros(len(points), dtype=np.int64)
        chunk = max(1, _PAIRS_PER_CHUNK // max(1, len(starts)))
        for begin in range(0, len(points), chunk):
            px = points[begin:begin + chunk, 0:1]
            py = points[begin:begin + chunk, 1:2]
            spans = (starts[:, 1] > py) != (ends[:, 1] > py)
            crossing_x = starts[:, 0] + (py - starts[:, 1]) * (ends[:, 0] - starts[:, 0]) / (ends[:, 1] - starts[:, 1])
            crossings[begin:begin + chunk] = np.count_nonzero(spans & (px < crossing_x), axis=1)
        return crossings % 2 == 1

    def _local_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        every = np.concatenate(self.rings)
        return every.min(axis=0), every.max(axis=0)

    def _local_measure(self) -> float:
        outline = abs(_signed_area(self.rings[0]))
        return outline - sum(abs(_signed_area(ring)) for ring in self.rings[1:])

    def _local_geometry(self) -> meshio.Mesh:
        return _ring_lines(self.rings)


def _signed_area(ring: np.ndarray) -> float:
    """Shoelace formula."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _ring_lines(rings: list[np.ndarray]) -> meshio.Mesh:
    """Closed polylines as line cells."""
    points = np.concatenate(rings)
    lines = []
    offset = 0
    for ring in rings:
        index = np.arange(len(ring)) + offset
        lines.append(np.stack([index, np.roll(index, -1)], axis=1))
        offset += len(ring)
    return meshio.Mesh(points, [("line", np.concatenate(lines))])


def _perpendiculars(axis: np.ndarray, dimension: int) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to axis (and to each other)."""
    if dimension == 2:
        return np.array([-axis[1], axis[0], 0.0]), np.zeros(3)
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    normal = np.cross(axis, helper)
    normal /= np.linalg.norm(normal)
    return normal, np.cross(axis, normal)


def uv_sphere(latitudes: int, longitudes: int) -> tuple[np.ndarray, np.ndarray]:
    """A closed, outward-oriented unit sphere of triangles (poles plus latitude rings)."""
    theta = np.linspace(0.0, math.pi, latitudes + 1)[1:-1]
    phi = np.linspace(0.0, 2.0 * math.pi, longitudes, endpoint=False)
    ring_points = np.stack([np.outer(np.sin(theta), np.cos(phi)).ravel(),
                            np.outer(np.sin(theta), np.sin(phi)).ravel(),
                            np.repeat(np.cos(theta), longitudes)], axis=1)
    vertices = np.concatenate([[[0.0, 0.0, 1.0]], ring_points, [[0.0, 0.0, -1.0]]])
    south = len(vertices) - 1
    faces = []
    for j in range(longitudes):
        following = (j + 1) % longitudes
        faces.append([0, 1 + j, 1 + following])
        last = 1 + (latitudes - 2) * longitudes
        faces.append([south, last + following, last + j])
        for i in range(latitudes - 2):
            a, b = 1 + i * longitudes + j, 1 + i * longitudes + following
            c, d = a + longitudes, b + longitudes
            faces.extend([[a, c, d], [a, d, b]])
    return vertices, np.array(faces, dtype=np.int64)
