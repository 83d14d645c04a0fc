"""Free surfaces and liquids, small versions: every method on the elliptical drop, the water column, the dam
break and the gas disc in a thin atmosphere; the best method is scored, every failure is a recorded row."""

from __future__ import annotations

import csv
import math
import os

import numpy as np
import pytest

from spsph import frames, solver
from spsph.studies import liquids
from spsph.scene import build_particles, load_scene

pytestmark = pytest.mark.skipif(solver.SOLVER_ENVIRONMENT not in os.environ, reason="needs the built solver")


@pytest.mark.parametrize("message, expected", [
    ("particle 5174: velocity = -nan (not finite) at t = 9.9e-06 (step 1)", "non_finite"),
    ("particle 5662: internal_energy = -6886083.4 (invalid for the material's EoS) at t = 0", "invalid_state"),
    ("particle 400: position[0] = 1.45 (left the open box) at t = 0.00024", "left_box"),
    ("particle 851: time step dt = 1.8e-19 fell below the floor dt_min = 7.6e-12", "dt_floor"),
    ("particle 400: smoothing length iteration left [h_min, h_max] = [1.2e-06, 1.6]", "smoothing_length"),
    ("something the classes do not name", "other"),
])
def test_failures_are_classified_from_the_solvers_message(message, expected):
    # The solver's own messages (as written in liquids_validation.csv) map to their failure class.
    assert liquids.classify_failure({"outcome": "unstable", "message": message}) == expected
    assert liquids.classify_failure({"outcome": "completed", "message": ""}) == "none"


def test_monaghan_reference_matches_references_md():
    # docs/method.md (RK4): a = 0.69482, p_c/rho = 3066 at t = 0.0038; a = 0.51427, p_c/rho = 1222 at 0.0076.
    # Printed to 5 digits (a) and 4 digits (p_c): half a unit of the last digit.
    a, pressure = liquids.elliptical_drop_reference(0.0038)
    assert a == pytest.approx(0.69482, abs=5e-6) and pressure == pytest.approx(3066.0, abs=0.5)
    a, pressure = liquids.elliptical_drop_reference(0.0076)
    assert a == pytest.approx(0.51427, abs=5e-6) and pressure == pytest.approx(1222.0, abs=0.5)


@pytest.fixture(scope="module")
def matrix(tmp_path_factory):
    root = tmp_path_factory.mktemp("liquids")
    rows = liquids.run_matrix(root, liquids.TEST_CASES)
    return root, rows


def test_every_case_and_method_is_a_recorded_row(matrix):
    root, rows = matrix
    methods = solver.list_methods()
    with open(root / "liquids.csv") as stream:
        written = list(csv.DictReader(stream))
    assert len(written) == len(rows) == len(liquids.TEST_CASES) * len(methods)
    assert {(r["case"], r["method"]) for r in written} == {(c.name, m) for c in liquids.TEST_CASES for m in methods}
    for row in rows:
        # The solver never crashed or refused the input: each run ended completed or detected as unstable,
        # and an unstable run has a named failure and the solver's message.
        assert row["outcome"] in ("completed", "unstable"), row
        if row["outcome"] == "unstable":
            assert row["failure"] not in ("none", "other", "no_run") and row["message"], row
        else:
            assert row["failure"] == "none"


def test_disph_pressure_clamp_is_detected_on_liquids(matrix):
    # DISPH needs P > 0; a Tait liquid at rest has P = 0 at its surface, so DISPH's clamp fires: the count is
    # data, whatever the run's outcome.
    _, rows = matrix
    disph = [r for r in rows if r["method"] == "disph" and r["scene"] in ("elliptical_drop", "water_column")]
    assert disph and all(r["pressure_clamps"] > 0 for r in disph)


def _best(rows, case):
    return liquids.best(rows, case)


def test_elliptical_drop_best_method(matrix):
    best = _best(matrix[1], "elliptical_drop_vacuum")
    # At 20 particles per radius (the scene's eta 3, alpha 0.01) the best method (WCSPH) is 0.54 % off
    # Monaghan's a(0.0076) = 0.514: the 1 % goal holds already here. A smaller eta fails it (the
    # stretched lattice: 4.4 % at eta 1.6, 40/radius), so does alpha 0.1's viscosity at 20/radius (1.1 %),
    # and the summation methods' surface tension (SSPH, SPSPH 27-28 %).
    assert best["method"] == "wcsph" and best["error"] < 0.01, best
    # p_c / rho: measured 1092 against 1222 (11 % low). The weakly compressible pressure still rings
    # acoustically (period 2 R / c0 = 1.4 ms, five periods in the run) and 20/radius resolves the centre with
    # a few particles: 0.2 admits that, and rejects a drop without pressure (0) or SSPH's tension (-3e4).
    assert best["central_pressure_over_rho"] == pytest.approx(best["central_pressure_reference"], rel=0.2), best


def test_water_column_best_method(matrix):
    best = _best(matrix[1], "water_column_vacuum")
    # After 0.5 s at 10 particles per metre the best (WCSPH, 3 %) has settled to rho0 g (H - y) within 5 % of
    # the bottom pressure on average; a column without gravity in the wall pressure is 5-7 % off at this time
    # in the finer unit test, and an unsettled or collapsed one 50 % or more. No particle crossed a wall.
    assert best["error"] < 0.05 and best["wall_crossings"] == 0, best


def test_dam_break_best_method(matrix):
    best = _best(matrix[1], "dam_break_vacuum")
    # Surge front at T = 0.93 (t = 0.05 s) at a / 10: best (WCSPH) 4 % off Martin & Moyce's 1.28; 0.08 allows
    # the experiments' own scatter (~5 %) and the coarse front, and rejects a column that did not move
    # (Z/a = 1, 22 % off) and the summation methods' surge (1.62-1.76, 27-38 % off in the runs so far).
    assert best["error"] < 0.08 and best["wall_crossings"] == 0, best


def test_dam_break_front_follows_a_published_simulation(tmp_path):
    # Code to code: WCSPH's surge front at a/20 (the scene, no-slip floor) against Koshizuka & Oka's MPS
    # (1996) at each of its points with 0 < T <= 1.5, where the lead over Martin & Moyce forms (14 % at T =
    # 1.22 in the study). Within 7 %: the front is the largest particle centre, half a spacing (a/40, 1.3-2.5 %
    # of Z here) inside the surface; a/20 lags the resolved front by its numerical viscosity (the study's
    # a/20 to a/40 step moves it 1.5-3.3 % of Z here); the MPS curve is read off a figure (~1 %). Measured
    # 5.2 %. A column that did not move is 48 % behind at T = 1.38.
    case = liquids.Case("dam_break_to_T1.5", "dam_break", {"resolution.spacing": 0.0028575, "scene.end_time": 0.081,
                                                          "scene.output_interval": 0.00161})
    row = liquids.run_case(case, "wcsph", tmp_path, threads=2)
    assert row["outcome"] == "completed" and row["wall_crossings"] == 0, row
    times, fronts = liquids.dam_break_fronts(tmp_path / case.name / "wcsph", case, "wcsph")
    mps = np.array(liquids.KOSHIZUKA_OKA_MPS)
    differences = liquids.front_curve_errors(times, fronts, mps[mps[:, 0] > 0.0])
    assert differences.size == 8 and np.max(np.abs(differences)) < 0.07, differences


@pytest.mark.parametrize("case", ["gas_disc_1e-3", "gas_disc_1e-6"])
def test_gas_disc_stays_sharp_for_the_best_method(matrix, case):
    rows = [r for r in matrix[1] if r["case"] == case]
    best = _best(matrix[1], case)
    # The disc's density stays within 2 % RMS of 1 for the best method (measured 0.5-0.8 %); a smeared
    # interface (SSPH: 13-14 %, and at 1e-6 it goes non-finite) fails, and SPSPH is among those that hold it.
    assert best["error"] < 0.02, best
    spsph = next(r for r in rows if r["method"] == "spsph")
    assert spsph["failure"] == "none" and spsph["error"] < 0.02, spsph
    assert all(math.isfinite(r["error"]) for r in rows if r["failure"] == "none")


def test_drop_measures_are_exact_for_monaghans_ellipse():
    # A lattice disc strained affinely to Monaghan's a(0.0076) with his pressure field p = p_c (1 - s^2):
    # the semi-axis, area and central-pressure measures recover the exact values to round-off (1e-12), and a
    # drop 1 % too wide reads 1 % (the measures can fail).
    grid = np.arange(-1.0, 1.0 + 1e-9, 0.05)
    x, y = (g.ravel() for g in np.meshgrid(grid, grid))
    keep = x**2 + y**2 <= 1.0
    x, y = x[keep], y[keep]
    ids = np.arange(x.size)
    a, pc = liquids.elliptical_drop_reference(0.0076)

    def frame(sx, sy, pressure):
        return {"particle_id": ids, "position": np.column_stack([sx * x, sy * y, 0.0 * x]),
                "pressure": pressure, "density": np.ones_like(x)}

    exact = frame(a, 1.0 / a, pc * (1.0 - x**2 - y**2))
    fr = liquids.Frames(frame(1.0, 1.0, 0.0 * x), exact, 0.0076, {int(i): "drop" for i in ids})
    _, value, reference = liquids.elliptical_drop_metric(fr, {})
    assert value == pytest.approx(reference, rel=1e-12)
    assert liquids.elliptical_drop_area(fr) == pytest.approx(1.0, rel=1e-12)
    measured, pressure_reference = liquids.elliptical_drop_central_pressure(fr)
    assert measured == pytest.approx(pressure_reference, rel=1e-12)
    wide = liquids.Frames(fr.first, frame(1.01 * a, 1.0 / a, exact["pressure"]), 0.0076, fr.region_of)
    assert liquids.elliptical_drop_metric(wide, {})[1] / reference == pytest.approx(1.01, rel=1e-12)


def test_wall_runs_write_particle_kind(matrix):
    # A run with walls writes particle_kind, 1 for exactly the scene's wall particles (their regions are named
    # "wall:..."), so that a view can hide the walls, which share the liquid's material.
    root, _ = matrix
    run_dir = root / "dam_break_vacuum" / "wcsph"
    entries = frames.read_pvd(run_dir)
    frame = frames.read_frame(entries[-1].path)
    assert "particle_kind" in frame
    case = next(c for c in liquids.TEST_CASES if c.name == "dam_break_vacuum")
    scene = load_scene(run_dir / "dam_break.toml").with_overrides({**case.overrides, "method.name": "wcsph"})
    particles = build_particles(scene, report=lambda _: None)
    wall_ids = {int(pid) for pid, rid in zip(particles.particle_id, particles.region_id)
                if particles.region_names[int(rid)].startswith("wall:")}
    expected = np.array([1 if int(pid) in wall_ids else 0 for pid in frame["particle_id"]])
    assert wall_ids and np.array_equal(frame["particle_kind"], expected)


def test_atmosphere_escaped_counts_moved_particles_and_is_blank_where_unmeasurable():
    # Four atmosphere particles, one liquid one: two of the atmosphere's move 6 spacings (more than the 5 that
    # count as escaped), one moves 4, one stays; the liquid's move does not count. A run with one frame only,
    # or a scene without atmosphere, has nothing to measure: None, not 0.
    ids = np.arange(5)
    start = np.zeros((5, 3))
    start[:, 0] = np.arange(5.0)
    moved = start.copy()
    moved[[0, 1], 1] += 6.0
    moved[2, 1] += 4.0
    moved[4, 1] += 100.0
    region_of = {0: "atmosphere", 1: "atmosphere", 2: "atmosphere", 3: "atmosphere", 4: "drop"}
    fr = liquids.Frames({"particle_id": ids, "position": start}, {"particle_id": ids, "position": moved}, 1.0,
                        region_of)
    assert liquids.atmosphere_escaped(fr, spacing=1.0) == pytest.approx(0.5)
    assert liquids.atmosphere_escaped(liquids.Frames(fr.first, fr.first, 0.0, region_of, count=1), 1.0) is None
    vacuum = {i: "drop" for i in range(5)}
    assert liquids.atmosphere_escaped(liquids.Frames(fr.first, fr.last, 1.0, vacuum), 1.0) is None


def test_blown_off_atmosphere_is_measured_before_the_run_stops(matrix):
    # The drop in a 1e-3 atmosphere in an open box: SSPH and SPSPH throw a particle out of the box within
    # 0.3-3 ms (measured 0.58 and 1.6 ms); their frames every 0.05 ms let the escaped fraction be measured (0.04-0.47
    # so far), where frames at the scene's 0.4 ms left only the first and read 0. WCSPH goes non-finite at the
    # contact within its first 5 steps (t = 8.8e-5 s, measured): its delta-SPH diffusion now acts within one
    # material only, and the same run with wcsph_delta = 0 fails the same way; with the diffusion across the
    # contact it too left the box (at 2.9 ms). Its one frame after the start has nothing escaped yet: 0, not blank.
    # DISPH stops at t = 0: blank.
    rows = {r["method"]: r for r in matrix[1] if r["case"] == "elliptical_drop_atmosphere_1e-3"}
    for method in ("ssph", "spsph"):
        row = rows[method]
        assert row["failure"] == "left_box" and 0.0 < row["atmosphere_escaped"] <= 1.0, row
    assert rows["wcsph"]["failure"] == "non_finite" and rows["wcsph"]["atmosphere_escaped"] == 0.0, rows["wcsph"]
    assert rows["disph"]["atmosphere_escaped"] == "", rows["disph"]
    assert all(r["atmosphere_escaped"] == "" for r in matrix[1] if r["atmosphere"] == "vacuum")


def test_release_delay_recovers_a_known_delay():
    # A front curve Z(T) = 1 + 0.5 T^2 / (1 + 0.3 T) run 0.2 ahead of data sampled from the same law (the data's
    # release 0.2 late): the fit finds 0.2 to its scan step (0.001) and leaves < 0.1 % (the linear
    # interpolation between frames 0.03 apart); without the delay the curve errs by more than 5 %.
    def law(t):
        return 1.0 + 0.5 * t**2 / (1.0 + 0.3 * t)

    times = np.arange(0.0, 3.0 + 1e-9, 0.03)
    data = np.array([(t, law(t - 0.2)) for t in (0.832, 1.219, 1.997, 2.547)])
    delay, left = liquids.release_delay(times, law(times), data)
    assert delay == pytest.approx(0.2, abs=1e-3) and left < 1e-3
    assert np.max(np.abs(liquids.front_curve_errors(times, law(times), data))) > 0.05
