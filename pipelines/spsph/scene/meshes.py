"""Mesh regions and injected point sets: reading with meshio (and h5py), watertightness and orientation
checks, the generalised winding number (3D) and point-in-triangle (2D) inside tests."""

from __future__ import annotations

import math
from pathlib import Path

import meshio
import numpy as np

from .errors import SceneError
from .geometry import Shape, Transform
from .neighbours import within_distance

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".msh", ".vtu", ".vtk")
POINT_SET_SUFFIXES = (".h5", ".hdf5", ".vtu", ".vtk")
_SURFACE_CELLS = ("triangle", "quad", "polygon")
_VOLUME_FACES = {  # local faces of each volume cell, outward for VTK/Gmsh node ordering
    "tetra": ((0, 2, 1), (0, 1, 3), (1, 2, 3), (0, 3, 2)),
    "hexahedron": ((0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)),
    "wedge": ((0, 2, 1), (3, 4, 5), (0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5)),
}
_ENTRIES_PER_CHUNK = 3_000_000


def read_mesh(path: Path, file: str, key: str) -> meshio.Mesh:
    """meshio.read with every failure (including the sys.exit of its legacy POLYDATA reader) as a SceneError."""
    if not path.is_file():
        raise SceneError(file, key, f"mesh file not found: {path} (paths are relative to the scene file)")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SceneError(file, key, f"unsupported mesh file type '{path.suffix}' ({path.name}); "
                                    f"expected one of {', '.join(MESH_SUFFIXES)}")
    try:
        return meshio.read(path)
    except SystemExit:  # meshio's STL and legacy VTK readers exit instead of raising
        if path.suffix.lower() == ".vtk" and _legacy_vtk_dataset(path) == "POLYDATA":
            reason = "meshio 7 cannot read legacy VTK POLYDATA: save it as .vtu or .stl (ParaView: File > Save Data)"
        else:
            reason = "meshio gave up: the file is truncated or malformed, or not in the format its suffix says"
        raise SceneError(file, key, f"cannot read mesh {path.name}: {reason}") from None
    except Exception as error:  # noqa: BLE001 - meshio raises many types for truncated or malformed files
        raise SceneError(file, key, f"cannot read mesh {path.name}: {type(error).__name__}: {error} "
                                    f"(is the file complete and in the format its suffix says?)") from None


def _legacy_vtk_dataset(path: Path) -> str:
    """The DATASET type named in a legacy VTK header (POLYDATA, UNSTRUCTURED_GRID, ...), or ''."""
    with path.open("rb") as stream:
        for line in stream.read(4096).splitlines()[:8]:
            words = line.decode("ascii", "replace").split()
            if len(words) >= 2 and words[0].upper() == "DATASET":
                return words[1].upper()
    return ""


def _triangulate(cells: list[tuple[str, np.ndarray]]) -> np.ndarray:
    """Fans every triangle/quad/polygon into triangles."""
    triangles = [np.zeros((0, 3), dtype=np.int64)]
    for _, data in cells:
        data = np.asarray(data, dtype=np.int64)
        for corner in range(1, data.shape[1] - 1):
            triangles.append(data[:, [0, corner, corner + 1]])
    return np.concatenate(triangles)


def _boundary_of_volume(mesh: meshio.Mesh) -> list[tuple[str, np.ndarray]]:
    """Faces of the volume cells that belong to one cell only: the closed boundary surface."""
    faces_by_size: dict[int, list[np.ndarray]] = {}
    for block in mesh.cells:
        for face in _VOLUME_FACES.get(block.type, ()):
            faces_by_size.setdefault(len(face), []).append(np.asarray(block.data)[:, face])
    boundary = []
    for size, groups in faces_by_size.items():
        faces = np.concatenate(groups)
        _, first, counts = np.unique(np.sort(faces, axis=1), axis=0, return_index=True, return_counts=True)
        boundary.append(("triangle" if size == 3 else "quad", faces[first[counts == 1]]))
    return boundary


def _weld(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merges coincident vertices (STL stores each triangle's corners apart) and drops unused ones."""
    extent = float(np.max(np.ptp(points, axis=0))) or 1.0
    rounded = np.round(points / (extent * 1e-9)).astype(np.int64)
    _, first, inverse = np.unique(rounded, axis=0, return_index=True, return_inverse=True)
    triangles = inverse.reshape(-1)[triangles]
    used, compact = np.unique(triangles, return_inverse=True)
    return points[first[used]], compact.reshape(triangles.shape)


class MeshShape(Shape):
    """A closed triangle surface (3D, winding number) or a planar triangle mesh (2D, point in triangle)."""

    kind = "mesh"

    def __init__(self, dimension: int, transform: Transform, vertices: np.ndarray, triangles: np.ndarray,
                 source: Path) -> None:
        super().__init__(dimension, transform)
        self.vertices = vertices
        self.triangles = triangles
        self.source = source

    @classmethod
    def load(cls, dimension: int, transform: Transform, path: Path, file: str, key: str) -> MeshShape:
        """Reads, triangulates, welds and checks a mesh for a region of this dimension."""
        mesh = read_mesh(path, file, key)
        if mesh.points.ndim != 2 or len(mesh.points) == 0:  # meshio reads some truncated files as no vertices
            raise SceneError(file, key, f"mesh {path.name} has no vertices (is the file complete?)")
        points = np.zeros((len(mesh.points), 3))
        points[:, : mesh.points.shape[1]] = mesh.points
        volume_cells = [block for block in mesh.cells if block.type in _VOLUME_FACES]
        surface_cells = [(block.type, block.data) for block in mesh.cells if block.type in _SURFACE_CELLS]
        found = sorted({block.type for block in mesh.cells}) or ["none"]
        if dimension == 3 and volume_cells:
            surface_cells = _boundary_of_volume(mesh)
        if not surface_cells:
            needed = "triangles, quads or polygons" if dimension == 2 else \
                "a closed surface (triangles/quads) or volume cells (tetra/hexahedron/wedge)"
            raise SceneError(file, key, f"mesh {path.name} has no {needed}; its cells are: {', '.join(found)}")
        if not np.all(np.isfinite(points)):
            raise SceneError(file, key, f"mesh {path.name} has non-finite vertex coordinates")
        vertices, triangles = _weld(points, _triangulate(surface_cells))
        shape = cls(dimension, transform, vertices, triangles, path)
        if dimension == 2:
            shape._check_planar(file, key)
        else:
            shape._check_closed(file, key)
        return shape

    def _check_planar(self, file: str, key: str) -> None:
        z = self.vertices[:, 2]
        if np.ptp(z) > 1e-9 * max(1.0, float(np.max(np.ptp(self.vertices[:, :2], axis=0)))):
            raise SceneError(file, key, f"a 2D scene needs a planar mesh in z = const; {self.source.name} spans "
                                        f"z in [{z.min():g}, {z.max():g}]")
        self.vertices = self.vertices.copy()
        self.vertices[:, 2] = 0.0
        if self._local_measure() <= 0.0:
            raise SceneError(file, key, f"mesh {self.source.name} is degenerate: its triangles have zero area")

    def _check_closed(self, file: str, key: str) -> None:
        """Watertight (every edge used by exactly two faces), consistently oriented, non-zero volume."""
        directed = np.concatenate([self.triangles[:, [0, 1]], self.triangles[:, [1, 2]], self.triangles[:, [2, 0]]])
        undirected, counts = np.unique(np.sort(directed, axis=1), axis=0, return_counts=True)
        open_edges = int(np.count_nonzero(counts == 1))
        non_manifold = int(np.count_nonzero(counts > 2))
        degenerate = int(np.count_nonzero(self._triangle_areas() <= 1e-14 * self._extent() ** 2))
        if open_edges or non_manifold:
            raise SceneError(file, key, f"mesh {self.source.name} is not watertight: {open_edges} open edges "
                                        f"(used by one face), {non_manifold} non-manifold edges (used by more "
                                        f"than two), {degenerate} degenerate faces, {len(undirected)} edges in "
                                        f"all; close the surface (e.g. fill holes in MeshLab or Gmsh)")
        _, directed_counts = np.unique(directed, axis=0, return_counts=True)
        flipped = int(np.count_nonzero(directed_counts > 1))
        if flipped:
            raise SceneError(file, key, f"mesh {self.source.name} is not consistently oriented: {flipped} edges "
                                        f"are traversed the same way by both of their faces; orient the faces "
                                        f"(e.g. MeshLab 'Re-Orient all faces coherently')")
        if abs(self._local_measure()) <= 1e-12 * self._extent() ** 3:
            raise SceneError(file, key, f"mesh {self.source.name} is degenerate: it encloses no volume "
                                        f"({degenerate} of {len(self.triangles)} faces have zero area)")

    def _extent(self) -> float:
        return float(np.max(np.ptp(self.vertices, axis=0))) or 1.0

    def _triangle_areas(self) -> np.ndarray:
        a, b, c = (self.vertices[self.triangles[:, i]] for i in range(3))
        return 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)

    def _contains_local(self, points: np.ndarray) -> np.ndarray:
        lower, upper = self._local_bounds()
        candidate = np.all((points[:, : self.dimension] >= lower[: self.dimension])
                           & (points[:, : self.dimension] <= upper[: self.dimension]), axis=1)
        inside = np.zeros(len(points), dtype=bool)
        chosen = np.flatnonzero(candidate)
        if self.dimension == 3:
            inside[chosen] = np.abs(self.ray_winding_number(points[chosen])) > 0.5
        else:
            inside[chosen] = self._in_triangles(points[chosen])
        return inside

    def winding_number(self, points: np.ndarray) -> np.ndarray:
        """Generalised winding number: sum of the signed solid angles of the triangles over 4 pi
        (Jacobson et al. 2013, ACM TOG 32(4) 33, eq. 5; solid angle of Van Oosterom & Strackee 1983, eq. 8)."""
        a0, b0, c0 = (self.vertices[self.triangles[:, i]] for i in range(3))
        total = np.zeros(len(points))
        chunk = max(1, _ENTRIES_PER_CHUNK // max(1, len(self.triangles)))
        for begin in range(0, len(points), chunk):
            p = points[begin:begin + chunk, None, :]
            a, b, c = a0 - p, b0 - p, c0 - p
            la, lb, lc = (np.sqrt(np.einsum("ijk,ijk->ij", v, v)) for v in (a, b, c))
            triple = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
            denominator = (la * lb * lc + np.einsum("ijk,ijk->ij", a, b) * lc
                           + np.einsum("ijk,ijk->ij", b, c) * la + np.einsum("ijk,ijk->ij", c, a) * lb)
            total[begin:begin + chunk] = np.sum(2.0 * np.arctan2(triple, denominator), axis=1)
        return total / (4.0 * math.pi)

    def _in_triangles(self, points: np.ndarray) -> np.ndarray:
        """Point in any triangle (closed, either orientation) of a planar mesh."""
        inside = np.zeros(len(points), dtype=bool)
        corners = self.vertices[self.triangles][:, :, :2]
        for point, triangle in _projected_pairs(points[:, :2], corners):
            s1, s2, s3, scale = _edge_functions(points[point, :2], corners[triangle])
            hit = ((s1 >= -scale) & (s2 >= -scale) & (s3 >= -scale)) | ((s1 <= scale) & (s2 <= scale) & (s3 <= scale))
            inside[point[hit]] = True
        return inside

    def ray_winding_number(self, points: np.ndarray) -> np.ndarray:
        """The winding number of a closed surface counted as signed crossings of the ray from each point
        towards +z (a crossing counts sign(n_z)); exact for watertight meshes and O(points x triangles per
        cell). Points whose ray grazes an edge or vertex, or that lie on the surface, get the solid-angle
        sum instead (winding_number), so no tie-break is needed."""
        corners = self.vertices[self.triangles]
        winding = np.zeros(len(points))
        ambiguous = np.zeros(len(points), dtype=bool)
        for point, triangle in _projected_pairs(points[:, :2], corners[:, :, :2]):
            tri = corners[triangle]
            s1, s2, s3, scale = _edge_functions(points[point, :2], tri[:, :, :2])
            area = s1 + s2 + s3  # twice the signed projected area
            strict = ((s1 > scale) & (s2 > scale) & (s3 > scale)) | ((s1 < -scale) & (s2 < -scale) & (s3 < -scale))
            covered = ((s1 >= -scale) & (s2 >= -scale) & (s3 >= -scale)) | \
                ((s1 <= scale) & (s2 <= scale) & (s3 <= scale))
            with np.errstate(invalid="ignore", divide="ignore"):
                height = (s1 * tri[:, 0, 2] + s2 * tri[:, 1, 2] + s3 * tri[:, 2, 2]) / area
            gap = height - points[point, 2]
            tolerance = 1e-9 * self._extent()
            ambiguous[point[covered & (~strict | (np.abs(gap) <= tolerance))]] = True
            crossing = strict & (gap > tolerance)
            np.add.at(winding, point[crossing], np.sign(area[crossing]))
        chosen = np.flatnonzero(ambiguous)
        winding[chosen] = self.winding_number(points[chosen])
        return winding

    def _local_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vertices.min(axis=0), self.vertices.max(axis=0)

    def _local_measure(self) -> float:
        a, b, c = (self.vertices[self.triangles[:, i]] for i in range(3))
        if self.dimension == 2:
            return float(np.sum(self._triangle_areas()))
        return abs(float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c)))) / 6.0)

    def _local_geometry(self) -> meshio.Mesh:
        return meshio.Mesh(self.vertices, [("triangle", self.triangles)])


def _edge_functions(points: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, ...]:
    """For pairs of 2D points (P, 2) and triangles (P, 3, 2): the edge functions of the edges b-c, c-a,
    a-b at the point (twice the signed areas of the sub-triangles; all of one sign inside) and a
    round-off scale below which a value counts as zero."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]

    def side(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
        return (q[:, 0] - p[:, 0]) * (r[:, 1] - p[:, 1]) - (q[:, 1] - p[:, 1]) * (r[:, 0] - p[:, 0])

    extent = np.max(np.abs(triangles - triangles.mean(axis=1, keepdims=True)), axis=(1, 2))
    return side(b, c, points), side(c, a, points), side(a, b, points), 1e-12 * np.maximum(extent, 1e-300) ** 2


def _projected_pairs(points: np.ndarray, triangles: np.ndarray):
    """Yields (point indices, triangle indices) of every point whose 2D position lies in the bounding box
    cell of a triangle's 2D projection, through a uniform grid, in chunks of bounded size."""
    if len(points) == 0 or len(triangles) == 0:
        return
    low, high = triangles.min(axis=1), triangles.max(axis=1)
    span = np.max(high - low, axis=1)
    cell = float(np.median(span[span > 0])) if np.any(span > 0) else 1.0
    origin = np.minimum(low.min(axis=0), points.min(axis=0))
    first = np.floor((low - origin) / cell).astype(np.int64)
    last = np.floor((high - origin) / cell).astype(np.int64)
    point_cells = np.floor((points - origin) / cell).astype(np.int64)
    columns = int(max(last[:, 1].max(), point_cells[:, 1].max())) + 1
    point_keys = point_cells[:, 0] * columns + point_cells[:, 1]
    order = np.argsort(point_keys, kind="stable")
    sorted_keys = point_keys[order]
    widths = last - first + 1
    per_triangle = widths[:, 0] * widths[:, 1]
    triangle = np.repeat(np.arange(len(triangles)), per_triangle)
    local = np.arange(len(triangle)) - np.repeat(np.cumsum(per_triangle) - per_triangle, per_triangle)
    cell_x = first[triangle, 0] + local // widths[triangle, 1]
    keys = cell_x * columns + first[triangle, 1] + local % widths[triangle, 1]
    start = np.searchsorted(sorted_keys, keys, side="left")
    counts = np.searchsorted(sorted_keys, keys, side="right") - start
    cumulative = np.cumsum(counts)
    begin = 0
    while begin < len(keys):
        base = cumulative[begin - 1] if begin > 0 else 0
        end = max(begin + 1, int(np.searchsorted(cumulative, base + _ENTRIES_PER_CHUNK, side="right")))
        chunk_counts = counts[begin:end]
        total = int(chunk_counts.sum())
        if total:
            pair = np.repeat(np.arange(begin, end), chunk_counts)
            offset = np.arange(total) - np.repeat(np.cumsum(chunk_counts) - chunk_counts, chunk_counts)
            yield order[start[pair] + offset], triangle[pair]
        begin = end


# Per-particle fields an injected point set may carry: field -> dataset names tried in order (HDF5: the run
# file's SWIFT/Gadget layout first, then plain names; VTU: the point-data names of the solver's output).
POINT_FIELDS: dict[str, tuple[str, ...]] = {
    "position": ("PartType0/Coordinates", "Coordinates", "position", "positions", "points"),
    "velocity": ("PartType0/Velocities", "Velocities", "velocity"),
    "mass": ("PartType0/Masses", "Masses", "mass"),
    "density": ("PartType0/Density", "Density", "density"),
    "pressure": ("pressure", "Pressure"),
    "internal_energy": ("PartType0/InternalEnergy", "InternalEnergy", "internal_energy"),
    "smoothing_length": ("PartType0/SmoothingLength", "SmoothingLength", "smoothing_length"),
    "pseudo_mass": ("PartType0/PseudoMass", "PseudoMass", "pseudo_mass"),
}


class PointSetShape(Shape):
    """Particles made elsewhere (HDF5 or VTU); its inside test is 'within exclusion_radius of one of them'."""

    kind = "points"

    def __init__(self, dimension: int, transform: Transform, local_positions: np.ndarray,
                 fields: dict[str, np.ndarray], source: Path, exclusion_radius: float) -> None:
        super().__init__(dimension, transform)
        self.positions = transform.forward(local_positions)
        self.positions[:, dimension:] = 0.0
        self.fields = fields
        self.source = source
        self.exclusion_radius = exclusion_radius

    @classmethod
    def load(cls, dimension: int, transform: Transform, path: Path, exclusion_radius: float, file: str,
             key: str) -> PointSetShape:
        """Reads positions and whatever per-particle fields the file has."""
        if not path.is_file():
            raise SceneError(file, key, f"point-set file not found: {path} (paths are relative to the scene file)")
        suffix = path.suffix.lower()
        if suffix not in POINT_SET_SUFFIXES:
            raise SceneError(file, key, f"unsupported point-set file type '{path.suffix}'; expected one of "
                                        f"{', '.join(POINT_SET_SUFFIXES)}")
        raw = _read_hdf5_points(path, file, key) if suffix in (".h5", ".hdf5") else _read_mesh_points(path, file, key)
        if "position" not in raw:
            raise SceneError(file, key, f"{path.name} has no positions; expected one of the datasets "
                                        f"{', '.join(POINT_FIELDS['position'])}")
        count = len(raw["position"])
        if count == 0:
            raise SceneError(file, key, f"{path.name} holds no points")
        fields: dict[str, np.ndarray] = {}
        for name, values in raw.items():
            values = np.asarray(values, dtype=float)
            vector = name in ("position", "velocity")
            if vector:
                values = values.reshape(count, -1) if values.size % count == 0 else values
                padded = np.zeros((count, 3))
                padded[:, : min(3, values.shape[1])] = values[:, :3]
                values = padded
            else:
                values = values.reshape(-1)
            if len(values) != count:
                raise SceneError(file, key, f"{path.name}: {name} has {len(values)} entries for {count} points")
            if not np.all(np.isfinite(values)):
                raise SceneError(file, key, f"{path.name}: {name} has non-finite values")
            fields[name] = values
        if np.any(fields["position"][:, dimension:] != 0.0):
            raise SceneError(file, key, f"{path.name}: a {dimension}D scene needs points whose coordinates "
                                        f"beyond axis {dimension} are 0")
        positions = fields.pop("position")
        return cls(dimension, transform, positions, fields, path, exclusion_radius)

    def contains(self, points: np.ndarray) -> np.ndarray:
        return within_distance(points, self.positions, self.exclusion_radius, self.dimension)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lower = self.positions.min(axis=0) - self.exclusion_radius
        upper = self.positions.max(axis=0) + self.exclusion_radius
        lower[self.dimension:] = upper[self.dimension:] = 0.0
        return lower, upper

    def measure(self) -> None:
        return None

    def geometry(self) -> meshio.Mesh:
        return meshio.Mesh(self.positions, [("vertex", np.arange(len(self.positions))[:, None])])


def _read_hdf5_points(path: Path, file: str, key: str) -> dict[str, np.ndarray]:
    import h5py

    try:
        with h5py.File(path, "r") as h5:
            result = {}
            for name, candidates in POINT_FIELDS.items():
                for candidate in candidates:
                    if candidate in h5 and isinstance(h5[candidate], h5py.Dataset):
                        result[name] = np.asarray(h5[candidate][()], dtype=float)
                        break
            return result
    except (OSError, ValueError, KeyError) as error:
        raise SceneError(file, key, f"cannot read HDF5 point set {path.name}: {error}") from None


def _read_mesh_points(path: Path, file: str, key: str) -> dict[str, np.ndarray]:
    mesh = read_mesh(path, file, key)
    result = {"position": mesh.points}
    for name, candidates in POINT_FIELDS.items():
        for candidate in candidates:
            if candidate in mesh.point_data:
                result[name] = mesh.point_data[candidate]
                break
    return result
