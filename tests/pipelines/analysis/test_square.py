"""Hydrostatic-square metrics on synthetic particle sets whose answers are known."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from conftest import point_data, scene_particles, write_frames
from spsph.analysis import square

EQUAL_AREA_RADIUS = 0.5 / np.sqrt(np.pi)  # a disc with the square's area 1/4


def lattice_with(n: int, dense_of_xy) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) seeded-lattice positions of the hydrostatic square and a dense mask from dense_of_xy."""
    xy = scene_particles("hydrostatic_square", n=n).position[:, :2]
    return xy, dense_of_xy(xy)


def square_mask(xy):
    return np.all(np.abs(xy) <= 0.25, axis=1)


def disc_mask(xy):
    return np.hypot(xy[:, 0], xy[:, 1]) <= EQUAL_AREA_RADIUS


def test_isoperimetric_quotient_of_a_square():
    # pi/4 = 0.785 for a sharp square. The one-spacing smoothing rounds the corners over ~1 spacing,
    # which raises the quotient by ~0.04 at 64^2 and ~0.02 at 128^2; allow 0.05 at 64^2 and check that
    # the bias shrinks with resolution.
    q64 = square.isoperimetric_quotient(*lattice_with(64, square_mask))
    q128 = square.isoperimetric_quotient(*lattice_with(128, square_mask))
    assert np.pi / 4 <= q64 <= np.pi / 4 + 0.05
    assert np.pi / 4 <= q128 < q64


def test_isoperimetric_quotient_of_a_disc():
    # 1 for a circle; the lattice staircase left after smoothing costs < 1 % at 64^2: allow 0.02.
    assert square.isoperimetric_quotient(*lattice_with(64, disc_mask)) == pytest.approx(1.0, abs=0.02)


def test_isoperimetric_quotient_subtracts_holes():
    # Annulus 0.15 < r <= 0.35: 4 pi A / L^2 = (r2 - r1) / (r2 + r1) = 0.4. The hole must subtract its
    # area and add its length; tolerance 0.01 as for the disc.
    def annulus(xy):
        radius = np.hypot(xy[:, 0], xy[:, 1])
        return (radius <= 0.35) & (radius > 0.15)

    assert square.isoperimetric_quotient(*lattice_with(64, annulus)) == pytest.approx(0.4, abs=0.01)


def test_corner_ratio_is_1_for_the_lattice_square_and_0_for_a_disc():
    # On the 64^2 lattice the corner boxes hold 4 x 3 x 3 particles and the central box 12 x 12:
    # 36 / (4 x 0.05^2 x 144 / 0.04) = 1 exactly; the equal-area disc (r = 0.282) misses every corner
    # lattice point (the nearest is at r = 0.298).
    assert square.corner_density_ratio(*lattice_with(64, square_mask)) == 1.0
    assert square.corner_density_ratio(*lattice_with(64, disc_mask)) == 0.0


def test_fraction_inside():
    xy, dense = lattice_with(64, square_mask)
    assert square.fraction_inside(xy, dense) == 1.0
    shifted = xy.copy()
    shifted[dense, 0] += 0.1  # 6 of the square's 32 columns (x > 0.15) leave it
    assert square.fraction_inside(shifted, dense) == 26 / 32


def test_pressure_scatter_and_kinetic_energy():
    assert square.pressure_scatter(np.full(10, 2.5)) == 0.0
    assert square.pressure_scatter(np.array([1.0, 3.0])) == pytest.approx(0.5, rel=1e-15)
    mass = np.array([1.0, 2.0])
    velocity = np.array([[1.0, 0.0, 0.0], [2.0, 1.0, 0.0]])
    assert square.kinetic_energy(mass, velocity) == pytest.approx(0.5 * 1.0 + 0.5 * 2.0 * 5.0, rel=1e-15)
    assert square.kinetic_energy(mass, velocity, bulk_velocity=(1.0, 0.0)) == pytest.approx(2.0, rel=1e-15)


def test_metrics_table_normalises_the_corner_fill_and_writes_csv(tmp_path):
    particles = scene_particles("hydrostatic_square", n=64)
    disc = particles.position.copy()
    # Frame at t = 1: the dense particles rearranged into the equal-area disc (a stand-in for SSPH's
    # rounding): take the ambient and dense positions of the disc-masked lattice.
    xy, disc_dense = lattice_with(64, disc_mask)
    disc[:, :2] = xy
    material = disc_dense.astype(np.int32)
    data_disc = point_data(particles)
    data_disc["material_id"] = material
    write_frames(tmp_path, [(0.0, particles.position, point_data(particles)), (1.0, disc, data_disc)])
    rows = square.write_metrics_csv(tmp_path)
    assert [row["time"] for row in rows] == [0.0, 1.0]
    assert rows[0]["corner_fill"] == 1.0 and rows[1]["corner_fill"] == 0.0
    assert rows[0]["fraction_inside"] == 1.0 and rows[1]["fraction_inside"] < 1.0
    assert rows[1]["isoperimetric_quotient"] == pytest.approx(1.0, abs=0.02)
    assert rows[0]["pressure_scatter"] == pytest.approx(0.0, abs=1e-15)
    with open(tmp_path / "metrics.csv", newline="") as source:
        table = list(csv.DictReader(source))
    assert list(table[0]) == ["time", *square.METRIC_NAMES]
    assert float(table[1]["corner_fill"]) == 0.0
    assert not (tmp_path / "metrics.csv.tmp").exists()


def test_bulk_drift_is_removed(tmp_path):
    # A Galilean-boosted square (SWIFT's variant, v = (142.3, -31.4)) moved ballistically and wrapped must
    # score as the resting one: positions agree to ~1e-13 after the wrap, so the metrics to 1e-9.
    bulk = (142.3, -31.4)
    resting = scene_particles("hydrostatic_square", n=32)
    moving = scene_particles("hydrostatic_square", n=32,
                             overrides={"region.1.velocity": list(bulk), "region.2.velocity": list(bulk)})
    frames_written = []
    for time in (0.0, 0.7):
        position = moving.position.copy()
        position[:, :2] = np.mod(position[:, :2] + np.array(bulk) * time + 0.5, 1.0) - 0.5
        frames_written.append((time, position, point_data(moving)))
    write_frames(tmp_path / "moving", frames_written)
    write_frames(tmp_path / "resting", [(time, resting.position, point_data(resting)) for time in (0.0, 0.7)])
    boosted = square.metrics_table(tmp_path / "moving", bulk_velocity=bulk)
    reference = square.metrics_table(tmp_path / "resting")
    for row, expected in zip(boosted, reference):
        for name in square.METRIC_NAMES:
            assert row[name] == pytest.approx(expected[name], rel=1e-9, abs=1e-12), name
    assert boosted[1]["fraction_inside"] == 1.0 and boosted[1]["kinetic_energy"] == pytest.approx(0.0, abs=1e-9)
