"""The HDF5 run file the solver reads (SWIFT/Gadget layout plus our additions; contract "Run file").

Besides the contract's datasets and attributes, the pipeline stores what it needs for exact round trips
and the solver may ignore: /PartType0/RegionIDs (int32) and the /Provenance attributes scene_name and
region_names; and /PartType0/ParticleKind (int32, 1 = fixed wall particle), which the solver reads.
"""

from __future__ import annotations

import os
from pathlib import Path

import h5py
import numpy as np

from . import __version__
from .files import atomic_path
from .particles import Particles
from .solver import solver_description

# The pipeline's own /PartType0 dataset (the solver ignores it): dataset -> (Particles field, dtype).
_PIPELINE_DATASETS = {"RegionIDs": ("region_id", np.int32)}
# /PartType0 datasets the pipeline derives rather than stores in Particles.
_DERIVED_DATASETS = ("ParticleKind",)
# Datasets a file without them gets defaults for (contract: MaterialIDs default 0); the others are required.
_OPTIONAL_DATASETS = ("MaterialIDs", "RegionIDs")
# The contract's default material for files without /Materials (solver option --gamma, default 5/3).
_DEFAULT_MATERIAL = {"name": "gas", "eos": "ideal_gas", "parameters": {"gamma": 5.0 / 3.0}}


def particle_datasets() -> dict[str, tuple[str, type]]:
    """/PartType0 dataset -> (Particles field, dtype): the solver's field table (--describe) and RegionIDs."""
    datasets = {field.run_file_dataset: (name, np.dtype(field.type).type)
                for name, field in solver_description().fields.items()
                if field.run_file_dataset and field.run_file_dataset not in _DERIVED_DATASETS}
    return {**datasets, **_PIPELINE_DATASETS}


def write_run_file(path: str | os.PathLike, particles: Particles) -> None:
    """Validates `particles` and writes them to `path` atomically (files.atomic_path)."""
    particles.validate()
    with atomic_path(path) as temporary:
        with h5py.File(temporary, "w") as out:
            _write_header(out, particles)
            group = out.create_group("PartType0")
            for dataset, (name, dtype) in particle_datasets().items():
                group.create_dataset(dataset, data=np.asarray(getattr(particles, name), dtype=dtype))
            group.create_dataset("ParticleKind", data=particle_kind(particles))
            materials = out.create_group("Materials")
            for index, material in enumerate(particles.materials):
                entry = materials.create_group(str(index))
                entry.attrs["name"] = material["name"]
                entry.attrs["eos"] = material["eos"]
                for key, value in material["parameters"].items():
                    entry.attrs[key] = np.float64(value)
            parameters = out.create_group("Parameters")
            for name, value in particles.parameters.items():
                parameters.attrs[name] = _parameter_value(name, value)
            provenance = out.create_group("Provenance")
            provenance.attrs["scene"] = particles.scene_text
            provenance.attrs["code_version"] = f"spsph-pipeline {__version__}"
            provenance.attrs["scene_name"] = particles.scene_name
            provenance.attrs["region_names"] = list(particles.region_names)


def particle_kind(particles: Particles) -> np.ndarray:
    """/PartType0/ParticleKind: 1 for wall particles (the builder's regions named wall:<name>), else 0."""
    is_wall = np.array([name.startswith("wall:") for name in particles.region_names], dtype=bool)
    return is_wall[np.asarray(particles.region_id)].astype(np.int32) if particles.count else \
        np.zeros(0, dtype=np.int32)


def read_run_file(path: str | os.PathLike) -> Particles:
    """Reads a run file (or the run-file part of a checkpoint) back into Particles."""
    with h5py.File(path, "r") as source:
        header = _require(source, "Header", path).attrs
        group = _require(source, "PartType0", path)
        n = int(np.asarray(header["NumPart_Total"])[0]) if "NumPart_Total" in header else None
        fields: dict[str, np.ndarray] = {}
        for dataset, (name, dtype) in particle_datasets().items():
            if dataset in group:
                fields[name] = _read_dataset(group[dataset], dtype, name in ("position", "velocity"))
            elif dataset in _OPTIONAL_DATASETS:
                fields[name] = None
            else:
                raise ValueError(f"{path}: /PartType0/{dataset} is missing")
        count = fields["mass"].shape[0]
        if n is not None and n != count:
            raise ValueError(f"{path}: /Header NumPart_Total[0] = {n} but /PartType0/Masses has {count} rows")
        for name in ("material_id", "region_id"):
            if fields[name] is None:
                fields[name] = np.zeros(count, dtype=np.int32)

        materials = [_read_material(source["Materials"][key]) for key in
                     sorted(source["Materials"], key=int)] if "Materials" in source else [_DEFAULT_MATERIAL]
        parameters = {name: _decode(value) for name, value in source["Parameters"].attrs.items()} \
            if "Parameters" in source else {}
        provenance = source["Provenance"].attrs if "Provenance" in source else {}
        region_names = [_decode(name) for name in provenance["region_names"]] \
            if "region_names" in provenance else ["all"]
        return Particles(
            dimension=int(header.get("Dimension", 3)),
            box_lower=np.asarray(header.get("BoxOrigin", np.zeros(3)), dtype=np.float64),
            box_size=np.asarray(header["BoxSize"], dtype=np.float64),
            periodic=np.asarray(header.get("Periodic", np.ones(3)), dtype=int) != 0,
            region_names=region_names,
            materials=materials,
            parameters=parameters,
            scene_name=_decode(provenance.get("scene_name", Path(path).stem)),
            scene_text=_decode(provenance.get("scene", "")),
            **fields,
        )


def _write_header(out: h5py.File, particles: Particles) -> None:
    header = out.create_group("Header")
    header.attrs["BoxSize"] = np.asarray(particles.box_size, dtype=np.float64)
    header.attrs["Dimension"] = np.int32(particles.dimension)
    header.attrs["Time"] = np.float64(particles.parameters.get("start_time", 0.0))
    header.attrs["NumPart_Total"] = np.array([particles.count, 0, 0, 0, 0, 0], dtype=np.int64)
    header.attrs["BoxOrigin"] = np.asarray(particles.box_lower, dtype=np.float64)
    header.attrs["Periodic"] = np.asarray(particles.periodic, dtype=np.int32)


def _parameter_value(name: str, value: object) -> object:
    kind = solver_description().parameters[name].type
    if kind is str:
        return str(value)
    if kind is int:
        return np.int32(value)
    return np.float64(value)


def _read_dataset(dataset: h5py.Dataset, dtype: type, vector: bool) -> np.ndarray:
    values = np.asarray(dataset[()], dtype=dtype)
    if not vector and values.ndim == 2 and values.shape[1] == 1:
        values = values[:, 0]
    return values


def _read_material(group: h5py.Group) -> dict:
    attributes = {key: _decode(value) for key, value in group.attrs.items()}
    return {
        "name": attributes.pop("name"),
        "eos": attributes.pop("eos"),
        "parameters": {key: float(value) for key, value in attributes.items()},
    }


def _require(source: h5py.File, name: str, path: str | os.PathLike) -> h5py.Group:
    if name not in source:
        raise ValueError(f"{path}: group /{name} is missing")
    return source[name]


def _decode(value: object) -> object:
    """HDF5 attribute -> str, int or float (fixed-length strings come back as bytes)."""
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value
