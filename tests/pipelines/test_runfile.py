"""Run files: exact round trips and the contract's HDF5 layout (names, dtypes, attributes)."""

from __future__ import annotations

import dataclasses

import h5py
import numpy as np
import pytest

from conftest import scene_particles
from spsph.solver import solver_description
from spsph.runfile import read_run_file, write_run_file

CONTRACT_DATASETS = {  # /PartType0 dataset -> (dtype, per-particle shape)
    "Coordinates": (np.float64, (3,)), "Velocities": (np.float64, (3,)), "Masses": (np.float64, ()),
    "InternalEnergy": (np.float64, ()), "SmoothingLength": (np.float64, ()), "ParticleIDs": (np.int64, ()),
    "Density": (np.float64, ()), "PseudoMass": (np.float64, ()), "MaterialIDs": (np.int32, ()),
}


@pytest.fixture(params=["hydrostatic_square", "sod_1d", "kelvin_helmholtz"])
def particles(request):
    return scene_particles(request.param, n=16)


def test_round_trip_is_exact(tmp_path, particles):
    # Everything is stored as float64/int64/int32 of the same values: the round trip is bit for bit.
    path = tmp_path / "run.h5"
    write_run_file(path, particles)
    back = read_run_file(path)
    for field in dataclasses.fields(particles):
        original, read = getattr(particles, field.name), getattr(back, field.name)
        if isinstance(original, np.ndarray):
            np.testing.assert_array_equal(read, original, err_msg=field.name)
            assert read.dtype == original.dtype, field.name
        else:
            assert read == original, field.name
    assert not (tmp_path / "run.h5.tmp").exists()


def test_layout_matches_the_contract(tmp_path):
    particles = scene_particles("hydrostatic_square", n=16, method="spsph")
    path = tmp_path / "run.h5"
    write_run_file(path, particles)
    n = particles.count
    with h5py.File(path, "r") as run:
        header = run["Header"].attrs
        np.testing.assert_array_equal(header["BoxSize"], [1.0, 1.0, 1.0])
        assert header["BoxSize"].dtype == np.float64
        assert header["Dimension"] == 2 and np.issubdtype(header["Dimension"].dtype, np.integer)
        assert header["Time"] == 0.0
        np.testing.assert_array_equal(header["NumPart_Total"], [n, 0, 0, 0, 0, 0])
        assert np.issubdtype(header["NumPart_Total"].dtype, np.integer)
        np.testing.assert_array_equal(header["BoxOrigin"], [-0.5, -0.5, 0.0])
        np.testing.assert_array_equal(header["Periodic"], [1, 1, 1])
        assert np.issubdtype(header["Periodic"].dtype, np.integer)

        group = run["PartType0"]
        for name, (dtype, shape) in CONTRACT_DATASETS.items():
            assert group[name].dtype == dtype, name
            assert group[name].shape == (n, *shape), name
        assert np.all(group["Coordinates"][:, 2] == 0.0)  # 2D: the z column is 0

        assert sorted(run["Materials"]) == ["0", "1"]
        for key, name in (("0", "ambient"), ("1", "dense")):
            attributes = run["Materials"][key].attrs
            assert attributes["name"] == name and attributes["eos"] == "ideal_gas"
            assert attributes["gamma"] == pytest.approx(5.0 / 3.0, rel=1e-15)
            assert attributes["gamma"].dtype == np.float64

        parameters = run["Parameters"].attrs
        assert parameters["method"] == "spsph" and parameters["kernel"] == "cubic_spline"
        assert parameters["end_time"] == 4.0 and parameters["output_interval"] == 0.1
        assert parameters["eta"] == 1.2348
        assert set(parameters) <= set(solver_description().parameters)

        provenance = run["Provenance"].attrs
        assert "hydrostatic_square" in provenance["scene"]
        assert provenance["code_version"].startswith("spsph-pipeline")


def test_integer_parameters_are_stored_as_integers(tmp_path):
    particles = scene_particles("sod_1d", n=8)
    particles.parameters.update(grad_h=0, threads=2, viscosity_alpha=1)
    write_run_file(tmp_path / "run.h5", particles)
    with h5py.File(tmp_path / "run.h5", "r") as run:
        attributes = run["Parameters"].attrs
        assert attributes["grad_h"].dtype == np.int32 and attributes["threads"] == 2
        assert attributes["viscosity_alpha"].dtype == np.float64
        assert attributes["viscosity_switch"] == "none"


def test_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    path = tmp_path / "run.h5"
    write_run_file(path, scene_particles("sod_1d", n=8))
    broken = scene_particles("sod_1d", n=8)
    broken.parameters["no_such_parameter"] = 1.0
    with pytest.raises(ValueError, match="no_such_parameter"):
        write_run_file(path, broken)
    assert read_run_file(path).count == 8 + 2 + 8
    assert not (tmp_path / "run.h5.tmp").exists()


@pytest.mark.parametrize("field, value, message", [
    ("mass", lambda p: p.mass[:-1], "mass: expected shape"),
    ("density", lambda p: np.where(np.arange(p.count) == 3, np.nan, p.density), "density: contains non-finite"),
    ("smoothing_length", lambda p: -p.smoothing_length, "smoothing_length: every value must be positive"),
    ("material_id", lambda p: p.material_id + 5, "material_id: values must lie in"),
    ("material_id", lambda p: p.material_id.astype(np.int64), "material_id: expected shape"),
    ("particle_id", lambda p: np.zeros(p.count, np.int64), "particle_id: values must be unique"),
    ("position", lambda p: p.position + [[0.0, 0.0, 0.1]], "position: components beyond dimension"),
    ("position", lambda p: p.position + [[0.6, 0.0, 0.0]], "position: .* outside the box"),
    ("parameters", lambda p: {"method": 3}, "parameters.method: expected str"),
    ("parameters", lambda p: {"threads": 1.5}, "parameters.threads: expected int"),
])
def test_validate_names_the_bad_field(field, value, message):
    particles = scene_particles("hydrostatic_square", n=8)
    setattr(particles, field, value(particles))
    with pytest.raises(ValueError, match=message):
        particles.validate()


def test_reads_a_swift_style_file_with_contract_defaults(tmp_path):
    # SWIFT's ICs have no BoxOrigin, Periodic, MaterialIDs, /Materials, /Parameters, /Provenance.
    path = tmp_path / "swift.h5"
    n = 4
    with h5py.File(path, "w") as out:
        header = out.create_group("Header")
        header.attrs["BoxSize"] = [1.0, 1.0, 1.0]
        header.attrs["Dimension"] = 1
        header.attrs["NumPart_Total"] = [n, 0, 0, 0, 0, 0]
        group = out.create_group("PartType0")
        group["Coordinates"] = np.column_stack([np.arange(n) / n, np.zeros(n), np.zeros(n)]).astype(np.float32)
        group["Velocities"] = np.zeros((n, 3))
        for name in ("Masses", "InternalEnergy", "SmoothingLength", "Density", "PseudoMass"):
            group[name] = np.ones((n, 1))
        group["ParticleIDs"] = np.arange(1, n + 1)
    particles = read_run_file(path)
    particles.validate()
    np.testing.assert_array_equal(particles.box_lower, 0.0)
    assert particles.periodic.all() and particles.mass.shape == (n,)
    assert particles.materials[0]["parameters"]["gamma"] == pytest.approx(5.0 / 3.0)
    np.testing.assert_array_equal(particles.material_id, 0)
