"""Filling a validated scene with particles: lattices per region, later regions override earlier ones,
fields and masses, hydrostatic pressure, the thin atmosphere shell and the wall layers."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from . import eos as eos_module
from .errors import SceneError
from .kernels import support_over_h
from .lattice import Lattice
from .meshes import PointSetShape
from .model import Face, Fields, Region, Scene
from .neighbours import nearest_index, periodic_images, within_distance

# Bytes per particle while filling: the Particles arrays (~104 B) plus lattice indices, positions, masks
# and field temporaries (measured peak ~3x the arrays); used only for the printed estimate.
BYTES_PER_PARTICLE = 400
_DRAWS_PER_CHUNK = 1 << 20


@dataclass
class _Group:
    """Particles of one region, atmosphere or wall, before they are concatenated."""

    name: str
    material_id: int
    position: np.ndarray  # (N, 3), on the unperturbed lattice
    volume: np.ndarray  # (N,) the particle's cell volume: mass = density x volume, Z = volume
    density: np.ndarray
    velocity: np.ndarray
    internal_energy: np.ndarray
    mass: np.ndarray | None = None  # None: density x volume
    smoothing_length: np.ndarray | None = None  # None: eta x volume^(1/D)
    lattice: Lattice | None = None  # the lattice the particles sit on; None: injected or wall (never jittered)
    lattice_index: np.ndarray | None = None  # (N,) linear index in that lattice (x-major)


def build_particles(scene: Scene, force: bool = False, overrides: dict | None = None,
                    report: Callable[[str], None] = print):
    """The initial particles of a scene (spsph.particles.Particles). overrides: dotted scene keys, e.g.
    {"resolution.spacing": 0.01, "method.name": "spsph"}. Refuses (SceneError) when the estimated count
    exceeds resolution.max_particles, unless force."""
    if overrides:
        scene = scene.with_overrides(overrides)
    return _Builder(scene, report).build(force)


class _Builder:
    def __init__(self, scene: Scene, report: Callable[[str], None]) -> None:
        self.scene = scene
        self.report = report
        self.d = scene.dimension
        self.domain = scene.domain
        self.eta = scene.parameters["eta"]
        self.base = Lattice.tiling(scene.resolution.lattice, self.d, scene.domain.lower, scene.domain.size,
                                   scene.resolution.spacing)
        self.support = support_over_h(scene.parameters["kernel"], self.d) * self.eta * self.base.local_spacing
        self.bounds = [region.shape.bounds() for region in scene.regions]

    # -- driver --------------------------------------------------------------------------------------

    def build(self, force: bool):
        scene = self.scene
        self._report_tiling()
        for material in scene.materials:
            if material.eos not in eos_module.SOLVER_SUPPORTED_EOS:
                self.report(f"  note: material '{material.name}' uses eos '{material.eos}', which the solver does "
                            f"not accept yet (it accepts {', '.join(eos_module.SOLVER_SUPPORTED_EOS)})")
        lattices = self._region_lattices()
        self._check_estimate(lattices, force)
        fluid = self._fill_regions(lattices)
        groups = list(fluid)
        names = [region.name for region in scene.regions]
        if scene.atmosphere is not None:
            groups += self._atmosphere(fluid)
            names.append("atmosphere")
        wall_groups = self._walls(fluid, groups)
        groups += wall_groups
        names += [group.name for group in wall_groups]
        return self._assemble(groups, names)

    def _report_tiling(self) -> None:
        lattice = self.base
        counts = " x ".join(str(c) for c in lattice.counts[: self.d])
        self.report(f"{self.scene.name}: {lattice.kind} lattice, spacing {lattice.spacing:g}, {counts} planes")
        nominal = lattice.nominal_step
        for axis in range(self.d):
            if abs(lattice.step[axis] / nominal[axis] - 1.0) > 1e-9:
                self.report(f"  plane step along {'xyz'[axis]} adjusted from {nominal[axis]:.6g} to "
                            f"{lattice.step[axis]:.6g} so that whole planes tile the box")

    def _region_density(self, index: int) -> float:
        """A region's representative density for equal_mass spacing: its constant, its mean over the base
        lattice where it is an expression, or the material's rest density."""
        region = self.scene.regions[index]
        material = self.scene.materials[region.material_id]
        field = region.fields.density
        if field is not None and field.constant is not None:
            return field.constant
        if field is not None:
            first, last = self.base.window(*self.bounds[index]) if self.bounds[index] else \
                (np.zeros(3, np.int64), self.base.counts)
            points = self.base.positions(self.base.indices(first, last))
            inside = points[region.shape.contains(points)]
            values = field.evaluate(inside) if len(inside) else field.evaluate(points[:1])
            return float(np.mean(values))
        rest = eos_module.rest_density(material.parameters)
        return rest if rest is not None else 1.0

    def _region_lattices(self) -> list[Lattice | None]:
        """The lattice of each region (None for point sets): shared, or per density for equal_mass."""
        scene = self.scene
        filled = [not isinstance(region.shape, PointSetShape) for region in scene.regions]
        if scene.resolution.density_jump == "equal_spacing":
            return [self.base if f else None for f in filled]
        densities = {i: self._region_density(i) for i, f in enumerate(filled) if f}
        reference = scene.resolution.reference_density or max(densities.values(), default=1.0)
        lattices: list[Lattice | None] = []
        by_spacing: dict[float, Lattice] = {round(scene.resolution.spacing, 12): self.base}
        for index, region in enumerate(scene.regions):
            if not filled[index]:
                lattices.append(None)
                continue
            spacing = scene.resolution.spacing * (reference / densities[index]) ** (1.0 / self.d)
            key = round(spacing, 12)
            if key not in by_spacing:
                by_spacing[key] = Lattice.tiling(scene.resolution.lattice, self.d, self.domain.lower,
                                                 self.domain.size, spacing)
            lattices.append(by_spacing[key])
            self.report(f"  region '{region.name}': density {densities[index]:g} -> spacing {spacing:.6g} "
                        f"(equal masses at reference density {reference:g})")
        return lattices

    def _window(self, lattice: Lattice, index: int) -> tuple[np.ndarray, np.ndarray]:
        bounds = self.bounds[index]
        if bounds is None:
            return np.zeros(3, dtype=np.int64), lattice.counts.copy()
        return lattice.window(*bounds)

    def _check_estimate(self, lattices: list[Lattice | None], force: bool) -> None:
        """Prints the estimated count and memory; refuses above resolution.max_particles unless force."""
        scene = self.scene
        estimate = 0
        for lattice in {id(l): l for l in lattices if l is not None}.values():
            users = [i for i, l in enumerate(lattices) if l is lattice]
            windows = [self._window(lattice, i) for i in users]
            first = np.min([w[0] for w in windows], axis=0)
            last = np.max([w[1] for w in windows], axis=0)
            estimate += lattice.count(first, last)
        estimate += sum(len(r.shape.positions) for r in scene.regions if isinstance(r.shape, PointSetShape))
        if scene.atmosphere is not None:
            bounded = [b for b in self.bounds if b is not None]
            reach = scene.atmosphere.thickness * self.eta * self.base.local_spacing
            if len(bounded) == len(self.bounds) and scene.atmosphere.extent == "shell":
                lower = np.min([b[0] for b in bounded], axis=0) - reach
                upper = np.max([b[1] for b in bounded], axis=0) + reach
                estimate += self.base.count(*self.base.window(lower, upper))
            else:
                estimate += self.base.count(np.zeros(3, np.int64), self.base.counts)
        layers = self._domain_wall_planes()
        for face in self.domain.faces:
            if face.kind == "wall":
                cross_section = self.base.count(np.zeros(3, np.int64), self.base.counts) // self.base.counts[face.axis]
                estimate += layers[face.axis] * cross_section
        for wall in scene.walls:
            bounds = wall.shape.bounds()
            estimate += self.base.count(*self.base.window(*bounds)) if bounds else \
                self.base.count(np.zeros(3, np.int64), self.base.counts)
        megabytes = estimate * BYTES_PER_PARTICLE / 1e6
        limit = scene.resolution.max_particles
        self.report(f"{scene.name}: at most {estimate:,} particles (lattice points in the regions' bounds), "
                    f"~{megabytes:.0f} MB while filling (limit {limit:.3g} particles)")
        if estimate > limit and not force:
            raise SceneError(scene.file, "resolution.max_particles",
                             f"the estimated {estimate:,} particles (~{megabytes:.0f} MB) exceed the limit "
                             f"{limit:.3g}; coarsen resolution.spacing, raise resolution.max_particles, "
                             f"or force it (--force)")

    # -- regions -------------------------------------------------------------------------------------

    def _owner(self, positions: np.ndarray, first_region: int) -> np.ndarray:
        """Index of the last region from first_region on that contains each point, or -1."""
        owner = np.full(len(positions), -1, dtype=np.int64)
        for index in range(len(self.scene.regions) - 1, first_region - 1, -1):
            free = np.flatnonzero(owner < 0)
            if free.size == 0:
                break
            bounds = self.bounds[index]
            if bounds is not None:
                lower, upper = bounds
                near = np.all((positions[free, : self.d] >= lower[: self.d] - 1e-12)
                              & (positions[free, : self.d] <= upper[: self.d] + 1e-12), axis=1)
                free = free[near]
            owner[free[self.scene.regions[index].shape.contains(positions[free])]] = index
        return owner

    def _fill_regions(self, lattices: list[Lattice | None]) -> list[_Group]:
        scene = self.scene
        kept: dict[int, np.ndarray] = {}
        kept_index: dict[int, np.ndarray] = {}
        injected_kept: dict[int, np.ndarray] = {}
        done: set[int] = set()
        for index, lattice in enumerate(lattices):
            if lattice is None:
                positions = scene.regions[index].shape.positions
                injected_kept[index] = self._owner(positions, index + 1) < 0
                kept[index] = positions[injected_kept[index]]
                continue
            if id(lattice) in done:
                continue
            done.add(id(lattice))
            users = [i for i, l in enumerate(lattices) if l is lattice]
            windows = [self._window(lattice, i) for i in users]
            first = np.min([w[0] for w in windows], axis=0)
            last = np.max([w[1] for w in windows], axis=0)
            indices = lattice.indices(first, last)
            positions = lattice.positions(indices)
            owner = self._owner(positions, min(users))
            for i in users:
                kept[i] = positions[owner == i]
                kept_index[i] = lattice.linear_index(indices[owner == i])
        weight = self._column_weight(kept) if scene.gravity is not None else None
        groups = []
        for index, region in enumerate(scene.regions):
            positions = kept[index]
            if len(positions) == 0:
                raise self._empty_region_error(index, lattices[index])
            groups.append(self._region_group(region, positions, lattices[index], kept_index.get(index),
                                             injected_kept.get(index), weight))
            measure = region.shape.measure()
            filled = float(np.sum(groups[-1].volume))
            against = f" (shape's own {('length', 'area', 'volume')[self.d - 1]} {measure:.6g})" if measure else ""
            self.report(f"  region '{region.name}': {len(positions):,} particles filling {filled:.6g}{against}")
        return groups

    def _empty_region_error(self, index: int, lattice: Lattice | None) -> SceneError:
        region = self.scene.regions[index]
        if lattice is None:
            reason = "every injected point lies inside later regions"
        else:
            positions = lattice.positions(lattice.indices(*self._window(lattice, index)))
            if np.any(region.shape.contains(positions)):
                reason = "later regions override all of it (they come later in the file and cover it)"
            else:
                reason = (f"no lattice point falls inside its shape: it is thinner than the spacing "
                          f"{lattice.local_spacing:.4g} or lies outside the box")
        return SceneError(self.scene.file, region.key, f"region '{region.name}' receives no particles: {reason}")

    def _region_group(self, region: Region, positions: np.ndarray, lattice: Lattice | None,
                      lattice_index: np.ndarray | None, injected_kept: np.ndarray | None,
                      weight: Callable[[np.ndarray], np.ndarray] | None) -> _Group:
        """Evaluates the fields of a lattice region, or of an injected point set (lattice None)."""
        file_fields: dict[str, np.ndarray] = {}
        if injected_kept is not None:
            file_fields = {name: values[injected_kept] for name, values in region.shape.fields.items()}
        n = len(positions)
        volume = self._point_volume(file_fields, n) if lattice is None else np.full(n, lattice.cell_volume)
        density, energy, velocity = self._state(region.key, region.material_id, region.fields, positions,
                                                file_fields, weight)
        return _Group(region.name, region.material_id, positions, volume, density, velocity, energy,
                      mass=file_fields.get("mass"), smoothing_length=file_fields.get("smoothing_length"),
                      lattice=lattice, lattice_index=lattice_index)

    def _point_volume(self, fields: dict[str, np.ndarray], n: int) -> np.ndarray:
        """Injected particles' volume: their pseudo_mass, else mass/density, else the lattice cell volume."""
        if "pseudo_mass" in fields:
            return fields["pseudo_mass"]
        if "mass" in fields and "density" in fields:
            return fields["mass"] / fields["density"]
        return np.full(n, self.base.cell_volume)

    def _state(self, key: str, material_id: int, fields: Fields, positions: np.ndarray,
               file_fields: dict[str, np.ndarray], weight: Callable[[np.ndarray], np.ndarray] | None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """density, internal energy and velocity of particles of one region (or wall)."""
        scene = self.scene
        material = scene.materials[material_id]
        n = len(positions)
        density = self._evaluate(fields.density, positions, key, "density", positive=True)
        if density is None:
            density = file_fields.get("density")
        if density is None and not eos_module.is_barotropic(material.eos):
            rest = eos_module.rest_density(material.parameters)
            density = np.full(n, rest)
        velocity = np.zeros((n, 3))
        if fields.velocity is not None:
            for axis, component in enumerate(fields.velocity):
                velocity[:, axis] = self._evaluate(component, positions, key, f"velocity[{axis + 1}]")
        elif "velocity" in file_fields:
            velocity = file_fields["velocity"]
        energy = self._evaluate(fields.internal_energy, positions, key, "internal_energy")
        pressure = self._evaluate(fields.pressure, positions, key, "pressure")
        if energy is None and pressure is None:
            energy = file_fields.get("internal_energy")
            pressure = None if energy is not None else file_fields.get("pressure")
        if energy is None and pressure is None:
            if material.eos == "tillotson":
                energy = np.zeros(n)
            else:
                surface = scene.atmosphere.pressure if scene.atmosphere is not None else 0.0
                pressure = np.full(n, surface)
        if energy is not None:
            if np.any(energy < 0.0):
                raise self._field_error(key, "internal_energy", positions, energy < 0.0, "negative values")
            if density is None:
                density = np.full(n, material.parameters["rho0"])
            return density, energy, velocity
        if weight is not None:
            pressure = pressure + weight(positions)
        if density is None:
            density = eos_module.tait_density(material.parameters, pressure)
            bad = ~(np.isfinite(density) & (density > 0.0))
            if np.any(bad):
                raise self._field_error(key, "pressure", positions, bad,
                                        f"pressures below what the Tait material '{material.name}' can hold")
        energy = eos_module.internal_energy_from_pressure(material.eos, material.parameters, density, pressure)
        bad = ~(np.isfinite(energy) & (energy >= 0.0))
        if np.any(bad):
            raise self._field_error(key, "pressure", positions, bad,
                                    f"pressures that material '{material.name}' ({material.eos}) cannot reach "
                                    f"with an internal energy >= 0")
        return density, energy, velocity

    def _evaluate(self, field, positions: np.ndarray, key: str, name: str, positive: bool = False
                  ) -> np.ndarray | None:
        if field is None:
            return None
        values = field.evaluate(positions)
        bad = ~np.isfinite(values) | ((values <= 0.0) if positive else False)
        if np.any(bad):
            what = "non-positive or non-finite values" if positive else "non-finite values"
            raise self._field_error(key, name, positions, bad, f"{what} (from {field.text})")
        return values

    def _field_error(self, key: str, name: str, positions: np.ndarray, bad: np.ndarray, what: str) -> SceneError:
        first = positions[np.flatnonzero(bad)[0], : self.d]
        return SceneError(self.scene.file, f"{key}.{name}",
                          f"{what} at {int(np.count_nonzero(bad))} of {len(bad)} particles, first at "
                          f"({', '.join(f'{c:g}' for c in first)})")

    # -- gravity ---------------------------------------------------------------------------------------

    def _column_weight(self, kept: dict[int, np.ndarray]) -> Callable[[np.ndarray], np.ndarray]:
        """P_hydro(x) = |g| * integral of rho along the column above x, up to the box face
        (hydrostatic balance dP/ds = -rho g; densities sampled at a quarter of the lattice step)."""
        scene = self.scene
        axis = int(np.flatnonzero(scene.gravity)[0])
        g = float(scene.gravity[axis])
        up = -1.0 if g > 0.0 else 1.0
        top = self.domain.upper[axis] if up > 0 else self.domain.lower[axis]
        height = float(self.domain.size[axis])
        step = self.base.step[axis] / 4.0
        samples = int(math.ceil(height / step))
        step = height / samples
        horizontal = [a for a in range(self.d) if a != axis]

        def column_keys(points: np.ndarray) -> np.ndarray:
            """One integer per column: the horizontal coordinates snapped to the sampling step."""
            cells = np.round((points[:, horizontal] - self.domain.lower[horizontal]) / step).astype(np.int64)
            key = np.zeros(len(points), dtype=np.int64)
            for k in range(len(horizontal)):
                key = key * (int(round(self.domain.size[horizontal[k]] / step)) + 3) + cells[:, k] + 1
            return key

        every = np.concatenate([p for p in kept.values() if len(p)])
        columns, first = np.unique(column_keys(every), return_index=True)
        depth = (np.arange(samples) + 0.5) * step
        sample_points = np.repeat(every[first], samples, axis=0)
        sample_points[:, axis] = np.tile(top - up * depth, len(columns))
        density = self._density_field(sample_points).reshape(len(columns), samples)
        cumulative = np.concatenate([np.zeros((len(columns), 1)), np.cumsum(density * step, axis=1)], axis=1)

        def weight(points: np.ndarray) -> np.ndarray:
            column = np.searchsorted(columns, column_keys(points))
            position = np.clip((top - points[:, axis]) * up / step, 0.0, samples - 1e-9)
            below = np.floor(position).astype(np.int64)
            return abs(g) * (cumulative[column, below] + (position - below) * density[column, below] * step)

        return weight

    def _density_field(self, points: np.ndarray) -> np.ndarray:
        """The density the regions give at arbitrary points (0 where no region; point sets count as empty)."""
        owner = self._owner(points, 0)
        result = np.zeros(len(points))
        for index, region in enumerate(self.scene.regions):
            mine = owner == index
            if not np.any(mine) or isinstance(region.shape, PointSetShape):
                continue
            field = region.fields.density
            rest = eos_module.rest_density(self.scene.materials[region.material_id].parameters)
            result[mine] = field.evaluate(points[mine]) if field is not None else (rest or 0.0)
        return result

    # -- atmosphere ------------------------------------------------------------------------------------

    def _atmosphere(self, fluid: list[_Group]) -> list[_Group]:
        """The thin atmosphere: base-lattice points outside the fluid and walls within thickness smoothing lengths
        of the fluid (extent "shell"), or every such point of the box (extent "fill"), where, with a spacing
        multiple k > 1, each block of k^D base points that lies wholly beyond the thickness becomes one particle
        at the block's centre (a coarse lattice that tiles the rest of the box without gaps or overlaps)."""
        scene = self.scene
        atmosphere = scene.atmosphere
        reach = atmosphere.thickness * self.eta * self.base.local_spacing
        fluid_positions = np.concatenate([g.position for g in fluid])
        periodic = self.domain.periodic
        if atmosphere.extent == "fill":
            indices = self.base.indices(np.zeros(3, dtype=np.int64), self.base.counts)
        else:
            lower = fluid_positions.min(axis=0) - reach
            upper = fluid_positions.max(axis=0) + reach
            for axis in range(self.d):
                if periodic[axis] and (lower[axis] < self.domain.lower[axis]
                                       or upper[axis] > self.domain.upper[axis]):
                    lower[axis], upper[axis] = self.domain.lower[axis], self.domain.upper[axis]
            indices = self.base.indices(*self.base.window(lower, upper))
        candidates = self.base.positions(indices)
        free = (self._owner(candidates, 0) < 0) & ~self._in_later_walls(candidates, -1)
        reference = periodic_images(fluid_positions, reach, self.domain.lower, self.domain.size, periodic)
        near = within_distance(candidates, reference, reach, self.d)
        keep = free & near if atmosphere.extent == "shell" else free
        coarse = np.zeros(len(candidates), dtype=bool)
        multiple = atmosphere.spacing_multiple
        if multiple > 1:
            coarse = self._coarse_blocks(indices, free & ~near, multiple)
        fine = keep & ~coarse
        if not np.any(fine | coarse):
            raise SceneError(scene.file, "atmosphere", "no lattice point lies outside the fluid within the "
                                                       "atmosphere's thickness (the fluid fills the box)")
        fluid_density = max(float(np.max(g.density)) for g in fluid)
        density = atmosphere.density if atmosphere.density is not None else atmosphere.density_ratio * fluid_density
        material = scene.materials[atmosphere.material_id]

        def state(n: int) -> np.ndarray:
            energy = eos_module.internal_energy_from_pressure(material.eos, material.parameters, np.full(n, density),
                                                              np.full(n, atmosphere.pressure))
            if not np.all(np.isfinite(energy) & (energy >= 0.0)):
                raise SceneError(scene.file, "atmosphere.pressure",
                                 f"material '{material.name}' cannot hold pressure {atmosphere.pressure:g} at "
                                 f"density {density:g} with an internal energy >= 0")
            return energy

        groups = []
        n_fine = int(np.count_nonzero(fine))
        if n_fine:
            groups.append(_Group("atmosphere", atmosphere.material_id, candidates[fine],
                                 np.full(n_fine, self.base.cell_volume), np.full(n_fine, density), np.zeros((n_fine, 3)),
                                 state(n_fine), lattice=self.base, lattice_index=self.base.linear_index(indices[fine])))
        n_coarse = 0
        if np.any(coarse):
            block = self._block_keys(indices[coarse], multiple)
            _, first, inverse = np.unique(block, return_index=True, return_inverse=True)
            n_coarse = len(first)
            centre = np.zeros((n_coarse, 3))
            np.add.at(centre, inverse, candidates[coarse])
            centre /= multiple ** self.d
            volume = np.full(n_coarse, self.base.cell_volume * multiple ** self.d)
            groups.append(_Group("atmosphere", atmosphere.material_id, centre, volume, np.full(n_coarse, density),
                                 np.zeros((n_coarse, 3)), state(n_coarse)))
        fluid_volume = sum(float(np.sum(g.volume)) for g in fluid)
        box_volume = float(np.prod(self.domain.size[: self.d]))
        filled_box = int(round((box_volume - fluid_volume) / self.base.cell_volume))
        n = n_fine + n_coarse
        if atmosphere.extent == "shell":
            filled_box = max(filled_box, n)
            self.report(f"  atmosphere: {n:,} particles within {atmosphere.thickness:g} h = {reach:.4g} of the fluid, "
                        f"density {density:g}; filling the rest of the box would take {filled_box:,} "
                        f"({filled_box - n:,} saved, {100.0 * (filled_box - n) / filled_box:.0f}%)")
        elif multiple > 1:
            self.report(f"  atmosphere: {n:,} particles filling the box, density {density:g}: {n_fine:,} on the base "
                        f"lattice within {atmosphere.thickness:g} h = {reach:.4g} of the fluid, {n_coarse:,} on a "
                        f"{multiple}x coarser lattice beyond; the base lattice alone would take {filled_box:,} "
                        f"({filled_box - n:,} saved, {100.0 * (filled_box - n) / max(filled_box, 1):.0f}%)")
        else:
            self.report(f"  atmosphere: {n:,} particles filling the box, density {density:g}")
        return groups

    def _block_keys(self, indices: np.ndarray, multiple: int) -> np.ndarray:
        """One integer per block of multiple^D base-lattice points (lattice indices floor-divided)."""
        blocks = indices[:, : self.d] // multiple
        counts = self.base.counts[: self.d] // multiple + 1
        return np.ravel_multi_index(tuple(blocks.T), tuple(int(c) for c in counts))

    def _coarse_blocks(self, indices: np.ndarray, available: np.ndarray, multiple: int) -> np.ndarray:
        """Points (of indices) whose whole block of multiple^D base points is available (and within the box)."""
        keys = self._block_keys(indices, multiple)
        unique, inverse = np.unique(keys, return_inverse=True)
        total = np.bincount(inverse, minlength=len(unique))
        good = np.bincount(inverse, weights=available.astype(float), minlength=len(unique))
        complete = (total == multiple ** self.d) & (good == total)
        return complete[inverse] & available

    # -- walls -----------------------------------------------------------------------------------------

    def _domain_wall_planes(self) -> np.ndarray:
        """Lattice planes of wall particles per axis: domain.wall_layers, or enough to cover the kernel support."""
        planes = np.zeros(3, dtype=np.int64)
        for axis in range(self.d):
            planes[axis] = self.domain.wall_layers or int(math.ceil(self.support / self.base.step[axis] - 1e-9))
        return planes

    def _walls(self, fluid: list[_Group], filled: list[_Group]) -> list[_Group]:
        """[[wall]] entries (the layers of their shapes next to the rest of the box) and domain walls (planes
        beyond walled faces), on the base lattice continued beyond the non-periodic faces. Walls of a gas without
        a density or pressure of their own take them from the nearest of the filled particles (regions and
        atmosphere); a gas needs them, having no cold state."""
        scene = self.scene
        walled_faces = [face for face in self.domain.faces if face.kind == "wall"]
        if not walled_faces and not scene.walls:
            return []
        self._check_wall_overlap(fluid)
        planes = self._domain_wall_planes()
        entry_planes = max([w.layers or int(planes.max()) for w in scene.walls], default=0)
        first = np.zeros(3, dtype=np.int64)
        last = self.base.counts.copy()
        for face in self.domain.faces:
            if face.kind != "periodic":
                extension = max(planes[face.axis] if face.kind == "wall" else 0, entry_planes)
                if face.side == 0:
                    first[face.axis] = -extension
                else:
                    last[face.axis] = self.base.counts[face.axis] + extension
        self._filled = filled
        groups = [self._wall_entry(index, first, last) for index in range(len(scene.walls))]
        return groups + [self._domain_wall(face, walled_faces, planes) for face in walled_faces]

    def _adjacent_state(self, positions: np.ndarray, material_id: int) -> tuple[np.ndarray, np.ndarray]:
        """(density, pressure) of the nearest filled particle to each position (the pressure through that particle's
        own EoS), for walls of a gas (material_id) that the scene gives no state."""
        every = np.concatenate([g.position for g in self._filled])
        density = np.concatenate([g.density for g in self._filled])
        pressure = np.concatenate([eos_module.pressure(self.scene.materials[g.material_id].eos,
                                                       self.scene.materials[g.material_id].parameters, g.density,
                                                       g.internal_energy) for g in self._filled])
        depth = (int(self._domain_wall_planes().max()) + 1) * float(self.base.step[: self.d].max())
        nearest = nearest_index(positions, every, self.d, depth + self.support)
        return density[nearest], pressure[nearest]

    def _in_later_walls(self, positions: np.ndarray, index: int) -> np.ndarray:
        """Points that a [[wall]] after entry index (all entries: index -1) contains."""
        inside = np.zeros(len(positions), dtype=bool)
        for wall in self.scene.walls[index + 1:]:
            inside |= wall.shape.contains(positions)
        return inside

    def _wall_entry(self, index: int, first: np.ndarray, last: np.ndarray) -> _Group:
        """Lattice points inside the wall's shape (and no later wall's) within its layers of the open box."""
        wall = self.scene.walls[index]
        bounds = wall.shape.bounds()
        window = self.base.window(*bounds, first, last) if bounds is not None else (first, last)
        positions = self.base.positions(self.base.indices(*window))
        positions = positions[wall.shape.contains(positions) & ~self._in_later_walls(positions, index)]
        if not isinstance(wall.shape, PointSetShape):
            layers = wall.layers or int(math.ceil(self.support / self.base.local_spacing - 1e-9))
            depth = layers * self.base.local_spacing
            near = self.base.window(bounds[0] - depth, bounds[1] + depth) if bounds is not None else \
                (np.zeros(3, np.int64), self.base.counts)
            open_points = self.base.positions(self.base.indices(*near))
            open_points = open_points[~self._in_later_walls(open_points, -1)]
            reference = periodic_images(open_points, depth, self.domain.lower, self.domain.size, self.domain.periodic)
            positions = positions[within_distance(positions, reference, depth * (1 + 1e-9), self.d)]
        if len(positions) == 0:
            raise SceneError(self.scene.file, wall.key, f"wall '{wall.name}' receives no particles: no lattice "
                                                        f"point inside it lies within its layers of the open box")
        material = self.scene.materials[wall.material_id]
        fields = wall.fields
        if eos_module.requires_thermal_state(material.eos) and fields.pressure is None \
                and fields.internal_energy is None:
            density, pressure = self._adjacent_state(positions, wall.material_id)
            if fields.density is not None:
                density = self._evaluate(fields.density, positions, wall.key, "density", positive=True)
            velocity = np.zeros((len(positions), 3))
            if fields.velocity is not None:
                for axis, component in enumerate(fields.velocity):
                    velocity[:, axis] = self._evaluate(component, positions, wall.key, f"velocity[{axis + 1}]")
            energy = self._gas_wall_energy(material, density, pressure, f"{wall.key}.pressure")
        elif eos_module.is_barotropic(material.eos) and fields.pressure is None and fields.density is None:
            # A liquid's walls start at the adjacent fluid's pressure (hydrostatic), as the solver's extrapolation
            # (Adami et al. 2012) will give them, so that its first pass already sees them so.
            density = self._tait_wall_density(material, positions, wall.material_id)
            energy = np.zeros(len(positions))
            velocity = np.zeros((len(positions), 3))
            if fields.velocity is not None:
                for axis, component in enumerate(fields.velocity):
                    velocity[:, axis] = self._evaluate(component, positions, wall.key, f"velocity[{axis + 1}]")
        else:
            density, energy, velocity = self._state(wall.key, wall.material_id, fields, positions, {}, None)
            if eos_module.requires_thermal_state(material.eos):
                self._gas_wall_energy(material, density, eos_module.pressure(material.eos, material.parameters,
                                                                             density, energy), f"{wall.key}.pressure")
        return _Group(f"wall:{wall.name}", wall.material_id, positions, np.full(len(positions), self.base.cell_volume),
                      density, velocity, energy)

    def _tait_wall_density(self, material, positions: np.ndarray, material_id: int) -> np.ndarray:
        """The Tait density of the nearest filled particle's pressure, rho0 where the material cannot hold that
        pressure (beside a Tait atmosphere of a tiny density, whose own P is near -B)."""
        _, pressure = self._adjacent_state(positions, material_id)
        density = eos_module.tait_density(material.parameters, pressure)
        bad = ~(np.isfinite(density) & (density > 0.0))
        density[bad] = material.parameters["rho0"]
        return density

    def _gas_wall_energy(self, material, density: np.ndarray, pressure: np.ndarray, key: str) -> np.ndarray:
        """u of wall particles of a gas at (density, pressure); a SceneError (key) where it would not be > 0, which
        the solver rejects."""
        energy = eos_module.internal_energy_from_pressure(material.eos, material.parameters, density, pressure)
        bad = ~(np.isfinite(energy) & (energy > 0.0))
        if np.any(bad):
            raise SceneError(self.scene.file, key,
                             f"{int(np.count_nonzero(bad))} wall particles of the gas '{material.name}' would have "
                             f"internal energy <= 0 (pressure {float(np.min(pressure)):g}): a gas wall needs a "
                             f"pressure > 0; give one here, or let the walls take the adjacent fluid's state by "
                             f"leaving it out")
        return energy

    def _domain_wall(self, face: Face, walled_faces: list[Face], planes: np.ndarray) -> _Group:
        """planes[axis] lattice planes beyond a walled face; a corner belongs to the first walled face listed."""
        first = np.zeros(3, dtype=np.int64)
        last = self.base.counts.copy()
        if face.side == 0:
            first[face.axis], last[face.axis] = -planes[face.axis], 0
        else:
            first[face.axis] = self.base.counts[face.axis]
            last[face.axis] = self.base.counts[face.axis] + planes[face.axis]
        for later in walled_faces[walled_faces.index(face) + 1:]:
            if later.axis != face.axis:
                if later.side == 0:
                    first[later.axis] = -planes[later.axis]
                else:
                    last[later.axis] = self.base.counts[later.axis] + planes[later.axis]
        positions = self.base.positions(self.base.indices(first, last))
        positions = positions[~self._in_later_walls(positions, -1)]
        material = self.scene.materials[self.domain.wall_material_id]
        n = len(positions)
        density = np.full(n, self.domain.wall_density or eos_module.rest_density(material.parameters) or 0.0)
        if eos_module.requires_thermal_state(material.eos):
            adjacent_density, adjacent_pressure = self._adjacent_state(positions, self.domain.wall_material_id)
            if self.domain.wall_density is None:
                density = adjacent_density
            pressure = np.full(n, self.domain.wall_pressure) if self.domain.wall_pressure is not None \
                else adjacent_pressure
            energy = self._gas_wall_energy(material, density, pressure, "domain.wall_pressure")
        elif eos_module.is_barotropic(material.eos) and self.domain.wall_density is None:
            # A liquid's walls start at domain.wall_pressure, else at the adjacent fluid's (hydrostatic), as the
            # solver's extrapolation (Adami et al. 2012) will give them; the density follows from the pressure.
            if self.domain.wall_pressure is not None:
                density = eos_module.tait_density(material.parameters, np.full(n, self.domain.wall_pressure))
                if not np.all(np.isfinite(density) & (density > 0.0)):
                    raise SceneError(self.scene.file, "domain.wall_pressure",
                                     f"{self.domain.wall_pressure:g} is below what the Tait material "
                                     f"'{material.name}' can hold")
            else:
                density = self._tait_wall_density(material, positions, self.domain.wall_material_id)
            energy = np.zeros(n)
        else:
            pressure = np.full(n, self.domain.wall_pressure if self.domain.wall_pressure is not None else 0.0)
            energy = eos_module.internal_energy_from_pressure(material.eos, material.parameters, density, pressure)
        return _Group(f"wall:{face.name}", self.domain.wall_material_id, positions,
                      np.full(n, self.base.cell_volume), density, np.zeros((n, 3)), energy)

    def _check_wall_overlap(self, fluid: list[_Group]) -> None:
        for wall in self.scene.walls:
            for group, region in zip(fluid, self.scene.regions):
                inside = wall.shape.contains(group.position)
                if np.any(inside):
                    first = group.position[np.flatnonzero(inside)[0], : self.d]
                    raise SceneError(self.scene.file, wall.key,
                                     f"wall '{wall.name}' overlaps fluid: {int(np.count_nonzero(inside))} particles "
                                     f"of region '{region.name}' lie inside it (first at "
                                     f"({', '.join(f'{c:g}' for c in first)})); shrink one of them")

    # -- output ----------------------------------------------------------------------------------------

    def _assemble(self, groups: list[_Group], names: list[str]):
        from spsph.particles import Particles  # the pipeline's; imported late so the scene package stands alone

        scene = self.scene
        lattices = [self.base] + [g.lattice for g in groups if g.lattice is not None and g.lattice is not self.base]
        lattices = list({id(lattice): lattice for lattice in lattices}.values())
        displacement = self._jitter(groups, lattices)
        order = self._particle_order(groups, lattices)
        moved = np.any(displacement != 0.0, axis=1)
        position = self._wrap(np.concatenate([g.position for g in groups]) + displacement, moved)[order]
        volume = np.concatenate([g.volume for g in groups])[order]
        density = np.concatenate([g.density for g in groups])[order]
        mass = np.concatenate([g.mass if g.mass is not None else g.density * g.volume for g in groups])[order]
        smoothing = np.concatenate([g.smoothing_length if g.smoothing_length is not None
                                    else self.eta * g.volume ** (1.0 / self.d) for g in groups])[order]
        lower, size = self._box(position)
        region_id = np.concatenate([np.full(len(g.density), names.index(g.name), dtype=np.int32) for g in groups])
        material_id = np.concatenate([np.full(len(g.density), g.material_id, dtype=np.int32) for g in groups])
        particles = Particles(
            dimension=self.d, box_lower=lower, box_size=size, periodic=self.domain.periodic.copy(),
            position=position, velocity=np.concatenate([g.velocity for g in groups])[order], mass=mass,
            internal_energy=np.concatenate([g.internal_energy for g in groups])[order], smoothing_length=smoothing,
            pseudo_mass=volume, density=density, material_id=material_id[order],
            particle_id=np.arange(len(density), dtype=np.int64), region_id=region_id[order],
            region_names=list(names), materials=[m.as_dict() for m in scene.materials],
            parameters=dict(scene.parameters), scene_name=scene.name, scene_text=self._scene_text())
        self.report(f"{scene.name}: {particles.count:,} particles in all, total mass {float(np.sum(mass)):.6g}")
        return particles

    def _particle_order(self, groups: list[_Group], lattices: list[Lattice]) -> np.ndarray:
        """Lattice-filled fluid first, in the x-major order of the base-lattice cell each particle lies in (one
        lattice: its own order; several: still spatially ordered, so neighbours are close in memory), then
        injected point sets, the atmosphere and walls, each in the order it was made."""
        rank = {id(lattice): number for number, lattice in enumerate(lattices)}
        group_key, cell_key, rank_key, index_key = [], [], [], []
        for number, group in enumerate(groups):
            n = len(group.density)
            on_lattice = group.lattice is not None and group.name != "atmosphere"
            group_key.append(np.full(n, 0 if on_lattice else 1 + number))
            cell_key.append(self._base_cell(group.position) if on_lattice else np.zeros(n, dtype=np.int64))
            rank_key.append(np.full(n, rank[id(group.lattice)] if on_lattice else 0))
            index_key.append(group.lattice_index if on_lattice else np.arange(n))
        keys = [np.concatenate(k) for k in (index_key, rank_key, cell_key, group_key)]
        return np.lexsort(keys)

    def _base_cell(self, position: np.ndarray) -> np.ndarray:
        """Linear index of the base-lattice cell that contains each (unperturbed) position."""
        d = self.d
        cells = np.floor((position[:, :d] - self.base.lower[:d]) / self.base.step[:d]).astype(np.int64)
        cells = np.clip(cells, 0, self.base.counts[:d] - 1)
        return self.base.linear_index(cells)

    def _jitter(self, groups: list[_Group], lattices: list[Lattice]) -> np.ndarray:
        """Seeded displacement of up to fraction x local spacing per axis, uniform. A lattice point's
        displacement depends only on the seed and its place in the lattice (numpy default_rng(seed), one
        draw per point in x-major order; further lattices of equal_mass use seed [seed, k]), not on which
        region claims it or how the regions are ordered."""
        displacement = np.zeros((sum(len(g.density) for g in groups), 3))
        resolution = self.scene.resolution
        if resolution.jitter_fraction == 0.0:
            return displacement
        offsets = np.cumsum([0] + [len(g.density) for g in groups])
        for number, lattice in enumerate(lattices):
            users = [k for k, g in enumerate(groups) if g.lattice is lattice]
            if not users:
                continue
            wanted = np.concatenate([groups[k].lattice_index for k in users])
            seed = resolution.jitter_seed if number == 0 else [resolution.jitter_seed, number]
            draws = _uniform_draws(np.random.default_rng(seed), lattice, wanted)
            step = resolution.jitter_fraction * lattice.local_spacing
            start = 0
            for k in users:
                n = len(groups[k].density)
                displacement[offsets[k]:offsets[k] + n, : self.d] = step * draws[start:start + n]
                start += n
        return displacement

    def _wrap(self, position: np.ndarray, moved: np.ndarray) -> np.ndarray:
        """Periodic axes wrap into [lower, upper); on the others, jittered particles stay inside the box."""
        lower, upper, size = self.domain.lower, self.domain.upper, self.domain.size
        for axis in range(self.d):
            if self.domain.periodic[axis]:
                position[:, axis] = np.mod(position[:, axis] - lower[axis], size[axis]) + lower[axis]
                position[:, axis] = np.where(position[:, axis] >= upper[axis], lower[axis], position[:, axis])
            else:
                clipped = np.clip(position[:, axis], lower[axis], upper[axis])
                position[:, axis] = np.where(moved, clipped, position[:, axis])
        return position


    def _box(self, position: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The domain, grown on non-periodic axes to hold wall particles outside it (by whole lattice planes)."""
        lower = self.domain.lower.copy()
        upper = self.domain.upper.copy()
        for axis in range(self.d):
            if not self.domain.periodic[axis]:
                half = 0.5 * self.base.step[axis]
                lower[axis] = min(lower[axis], float(position[:, axis].min()) - half)
                upper[axis] = max(upper[axis], float(position[:, axis].max()) + half)
        size = upper - lower
        size[self.d:] = 1.0
        lower[self.d:] = 0.0
        return lower, size

    def _scene_text(self) -> str:
        if not self.scene.overrides:
            return self.scene.text
        lines = "".join(f"#   {key} = {value!r}\n" for key, value in self.scene.overrides.items())
        return f"{self.scene.text.rstrip()}\n\n# built with overrides:\n{lines}"


def _uniform_draws(rng: np.random.Generator, lattice: Lattice, wanted: np.ndarray) -> np.ndarray:
    """U(-1, 1) per axis for the lattice points `wanted` (linear indices), as if one (points, D) array were
    drawn for the whole lattice in index order; drawn in chunks, so memory stays bounded."""
    total = lattice.count(np.zeros(3, dtype=np.int64), lattice.counts)
    order = np.argsort(wanted, kind="stable")
    ordered = wanted[order]
    result = np.empty((len(wanted), lattice.dimension))
    for begin in range(0, total, _DRAWS_PER_CHUNK):
        end = min(total, begin + _DRAWS_PER_CHUNK)
        draws = rng.uniform(-1.0, 1.0, (end - begin, lattice.dimension))
        low, high = np.searchsorted(ordered, [begin, end])
        result[order[low:high]] = draws[ordered[low:high] - begin]
        if high == len(ordered):
            break
    return result
