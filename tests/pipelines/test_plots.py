"""Charts: each PNG must exist, have the expected layout and show data (not a blank canvas)."""

from __future__ import annotations

import matplotlib.image
import numpy as np

from conftest import point_data, scene_particles, write_frames
from spsph import plots
from spsph.analysis import sod, square


def image_stats(path) -> tuple[tuple[int, int], float, int]:
    """(height, width), fraction of non-white pixels, number of distinct colours."""
    pixels = matplotlib.image.imread(path)[:, :, :3]
    non_white = np.any(pixels < 0.98, axis=2)
    colours = np.unique((pixels.reshape(-1, 3) * 255).astype(np.uint8), axis=0)
    return pixels.shape[:2], float(non_white.mean()), len(colours)


def square_run(run_dir, times=(0.0, 0.5, 1.0)):
    """A run folder whose dense square shrinks a little each frame (so frames differ)."""
    particles = scene_particles("hydrostatic_square", n=32)
    written = []
    for time in times:
        position = particles.position.copy()
        dense = particles.material_id == 1
        position[dense, :2] *= 1.0 - 0.2 * time
        written.append((time, position, point_data(particles)))
    write_frames(run_dir, written)
    return run_dir


def test_first_last_frame_png_2d(tmp_path):
    run = square_run(tmp_path / "hydrostatic_square" / "ssph")
    out = tmp_path / "first_last.png"
    plots.first_last_frame_png(run, out)
    (height, width), covered, colours = image_stats(out)
    # Two square panels side by side; particles coloured by density cover a large share of each panel,
    # and the colour map plus antialiasing give far more than a handful of colours.
    assert width > 1.8 * height
    assert covered > 0.3 and colours > 50


def test_first_last_frame_png_1d_with_exact_solution(tmp_path):
    particles = scene_particles("sod_1d", n=50)
    data = point_data(particles)
    later = dict(data, density=sod.exact_density(particles.position[:, 0], 0.2))
    write_frames(tmp_path, [(0.0, particles.position, data), (0.2, particles.position, later)])
    out = tmp_path / "first_last.png"
    plots.first_last_frame_png(tmp_path, out, exact_density=sod.exact_density)
    (height, width), covered, colours = image_stats(out)
    assert width > 1.8 * height and covered > 0.01 and colours > 10


def test_figure1_png_has_a_row_per_method_and_a_column_per_time(tmp_path):
    runs = {method: square_run(tmp_path / method) for method in ("ssph", "spsph")}
    out = tmp_path / "figure1.png"
    plots.figure1_png(runs, out, times=(0.0, 0.5, 1.0))
    (height, width), covered, colours = image_stats(out)
    assert 1.2 < width / height < 1.8  # 3 columns x 2 rows of square panels plus a colour bar
    assert covered > 0.3 and colours > 50


def test_metrics_png(tmp_path):
    metrics = {}
    for method in ("ssph", "spsph"):
        run = square_run(tmp_path / method)
        metrics[method] = square.metrics_table(run)
    out = tmp_path / "metrics.png"
    plots.metrics_png(metrics, out)
    (height, width), covered, colours = image_stats(out)
    assert width > height and covered > 0.02 and colours > 10
