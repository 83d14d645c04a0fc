"""The catalogue of bad inputs (README "Reliability"): one entry per mistake a user can make.

Each Case builds its input in a fresh folder and says which tool reads it, the documented exit code
(2 bad input, 4 output error) and the fragments the message must contain: the file (or the option), the
key or dataset, and what was expected. test_bad_inputs.py runs every case and also checks that no output
is left looking complete.
"""

from __future__ import annotations

import struct
import textwrap
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from run_files import square_run_file
from scene_text import GAS_EVERYWHERE, gas_box

EXIT_BAD_INPUT = 2
# Run files on which libhdf5 1.10 itself crashes (SIGSEGV), found by tests/fuzz: the solver must say so, not crash.
FUZZ_CRASHES = Path(__file__).resolve().parents[1] / "fuzz" / "corpus" / "run_file"
EXIT_OUTPUT_ERROR = 4


@dataclass(frozen=True)
class Case:
    name: str
    category: str
    tool: str  # "scene": spsph preview <scene>; "solver": spsph-solver <arguments>
    build: Callable[[Path], list[str]]  # writes the input under the folder; returns the arguments
    expected: tuple[str, ...]  # fragments of the message; "{file}" stands for the input's path
    exit_code: int = EXIT_BAD_INPUT
    file_size_limit: int | None = None  # RLIMIT_FSIZE of the solver (disk full), bytes
    solver_output: bool = True  # append --output <folder>/out
    options: dict = field(default_factory=dict)


# ---------------------------------------------------------------------------------------------------------
# Scenes (TOML)
# ---------------------------------------------------------------------------------------------------------

SCENE = gas_box("bad") + GAS_EVERYWHERE

SCENE_3D = gas_box("bad3d", dimension=3, spacing=0.125) + """
[[region]]
name = "ambient"
shape = "box"
density = 1.0
pressure = 1.0

[[region]]
name = "body"
shape = "mesh"
file = "body.stl"
density = 2.0
pressure = 1.0
"""


def scene(text: str, replace: tuple[str, str] | None = None, base: str = SCENE) -> Callable[[Path], list[str]]:
    """A scene file: `text` (or the base with one replacement) written as scene.toml."""
    def build(folder: Path) -> list[str]:
        body = text if text else base
        if replace:
            assert replace[0] in body, replace
            body = body.replace(*replace)
        path = folder / "scene.toml"
        path.write_text(textwrap.dedent(body))
        return [str(path)]
    return build


def truncated_scene(folder: Path) -> list[str]:
    path = folder / "scene.toml"
    text = textwrap.dedent(SCENE).encode()
    path.write_bytes(text[: text.index(b"[resolution]") + len(b"[resolu")])  # cut inside a table header
    return [str(path)]


def cube_triangles(offset: float = 0.0) -> list[tuple]:
    """The 12 outward triangles of the cube [0.3, 0.7]^3 (+ offset)."""
    lo, hi = 0.3 + offset, 0.7 + offset
    v = [(x, y, z) for x in (lo, hi) for y in (lo, hi) for z in (lo, hi)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return [tri for a, b, c, d in quads for tri in ((v[a], v[b], v[c]), (v[a], v[c], v[d]))]


def ascii_stl(triangles: list[tuple]) -> str:
    lines = ["solid body"]
    for tri in triangles:
        lines += ["  facet normal 0 0 0", "    outer loop"]
        lines += [f"      vertex {x} {y} {z}" for x, y, z in tri]
        lines += ["    endloop", "  endfacet"]
    return "\n".join(lines + ["endsolid body", ""])


def binary_stl(triangles: list[tuple]) -> bytes:
    data = b"\0" * 80 + struct.pack("<I", len(triangles))
    for tri in triangles:
        data += struct.pack("<12fH", 0, 0, 0, *[c for vertex in tri for c in vertex], 0)
    return data


def mesh_scene(mesh: bytes | str) -> Callable[[Path], list[str]]:
    def build(folder: Path) -> list[str]:
        target = folder / "body.stl"
        target.write_bytes(mesh if isinstance(mesh, bytes) else mesh.encode())
        path = folder / "scene.toml"
        path.write_text(textwrap.dedent(SCENE_3D))
        return [str(path)]
    return build


SCENE_CASES = [
    Case("toml_malformed", "malformed TOML", "scene", scene("", ("spacing = 0.1", "spacing = [0.1")),
         ("{file}", "not valid TOML")),
    Case("toml_truncated", "truncated TOML", "scene", truncated_scene, ("{file}", "not valid TOML")),
    Case("toml_misspelt_key", "misspelt key", "scene", scene("", ("spacing = 0.1", "spaceing = 0.1")),
         ("{file}", "resolution.spaceing", "did you mean 'spacing'")),
    Case("toml_misspelt_section", "misspelt key", "scene", scene("", ("[domain]", "[domian]")),
         ("{file}", "domian", "domain")),
    Case("toml_unknown_key", "unknown key", "scene", scene("", ("gamma = 1.4", "gamma = 1.4\ncolour = 3")),
         ("{file}", "colour", "unknown key")),
    Case("toml_wrong_type_dimension", "wrong type", "scene", scene("", ("dimension = 2", 'dimension = "two"')),
         ("{file}", "scene.dimension")),
    Case("toml_wrong_type_vector", "wrong type", "scene", scene("", ("upper = [1.0, 1.0]", "upper = 1.0")),
         ("{file}", "domain.upper", "array of 2 numbers")),
    Case("toml_unknown_unit", "wrong unit", "scene",
         scene("", ('name = "bad"', 'name = "bad"\nlength_unit = "parsec"')), ("{file}", "scene.length_unit")),
    Case("toml_negative_density", "impossible value", "scene", scene("", ("density = 1.0", "density = -1.0")),
         ("{file}", "region[1]", "density")),
    Case("toml_zero_spacing", "impossible value", "scene", scene("", ("spacing = 0.1", "spacing = 0.0")),
         ("{file}", "resolution.spacing", "> 0")),
    Case("toml_gamma_one", "impossible value", "scene", scene("", ("gamma = 1.4", "gamma = 1.0")),
         ("{file}", "material[1]", "gamma")),
    Case("toml_end_before_start", "impossible value", "scene",
         scene("", ("end_time = 1.0", "start_time = 2.0\nend_time = 1.0")), ("{file}", "scene.end_time")),
    Case("toml_inverted_domain", "impossible value", "scene", scene("", ("upper = [1.0, 1.0]", "upper = [1.0, -1.0]")),
         ("{file}", "domain.upper")),
    Case("toml_empty_region", "empty region", "scene",
         scene("", ('name = "all"\nshape = "box"', 'name = "all"\nshape = "box"\nlower = [0.5, 0.5]\n'
                    'upper = [0.51, 0.51]')), ("{file}", "region[1]", "receives no particles")),
    Case("mesh_not_closed", "geometry", "scene", mesh_scene(ascii_stl(cube_triangles()[:-2])),
         ("{file}", "region[2].file", "not watertight")),
    Case("mesh_outside_box", "geometry", "scene", mesh_scene(ascii_stl(cube_triangles(offset=5.0))),
         ("{file}", "region[2].shape", "lies entirely outside the domain")),
    Case("mesh_truncated", "geometry", "scene", mesh_scene(binary_stl(cube_triangles())[:300]),
         ("{file}", "region[2].file", "body.stl")),
    Case("mesh_unreadable", "geometry", "scene", mesh_scene(b"\x89PNG\r\n\x1a\n" + bytes(range(256)) * 4),
         ("{file}", "region[2].file", "body.stl")),
    Case("mesh_missing", "geometry", "scene",
         scene("", ('file = "body.stl"', 'file = "nowhere.stl"'), base=SCENE_3D),
         ("{file}", "region[2].file", "mesh file not found")),
]


# ---------------------------------------------------------------------------------------------------------
# Run files (HDF5)
# ---------------------------------------------------------------------------------------------------------

def run_file(edit: Callable[[h5py.File], None] | None = None, *extra: str) -> Callable[[Path], list[str]]:
    """The tiny square run file, edited in place, with extra solver arguments."""
    def build(folder: Path) -> list[str]:
        path = square_run_file(folder / "run.h5")
        if edit:
            with h5py.File(path, "r+") as f:
                edit(f)
        return [str(path), *extra]
    return build


def replace_dataset(name: str, change: Callable[[np.ndarray], np.ndarray]) -> Callable[[h5py.File], None]:
    def edit(f: h5py.File) -> None:
        values = change(f["PartType0"][name][()].copy())
        del f["PartType0"][name]
        f["PartType0"][name] = values
    return edit


def with_value(index: tuple, value) -> Callable[[np.ndarray], np.ndarray]:
    def change(a: np.ndarray) -> np.ndarray:
        a[index] = value
        return a
    return change


def set_attribute(group: str, name: str, value) -> Callable[[h5py.File], None]:
    def edit(f: h5py.File) -> None:
        f[group].attrs[name] = value
    return edit


def zero_particles(f: h5py.File) -> None:
    for name in list(f["PartType0"].keys()):
        shape = f["PartType0"][name].shape
        dtype = f["PartType0"][name].dtype
        del f["PartType0"][name]
        f["PartType0"].create_dataset(name, shape=(0,) + shape[1:], dtype=dtype)
    f["Header"].attrs["NumPart_Total"] = [0, 0, 0, 0, 0, 0]


def truncated_hdf5(folder: Path) -> list[str]:
    path = square_run_file(folder / "run.h5")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return [str(path)]


def written(name: str, data: bytes) -> Callable[[Path], list[str]]:
    def build(folder: Path) -> list[str]:
        path = folder / name
        path.write_bytes(data)
        return [str(path)]
    return build


RUN_FILE_CASES = [
    Case("h5_missing_masses", "missing dataset", "solver",
         run_file(lambda f: f["PartType0"].__delitem__("Masses")), ("{file}", "/PartType0/Masses", "missing dataset")),
    Case("h5_missing_header", "missing dataset", "solver", run_file(lambda f: f.__delitem__("Header")),
         ("{file}", "/Header", "missing group")),
    Case("h5_coordinates_misshaped", "mis-shaped dataset", "solver",
         run_file(replace_dataset("Coordinates", lambda a: np.tile(a, (1, 2)))),
         ("{file}", "/PartType0/Coordinates", "shape (256, 6)", "expected")),
    Case("h5_masses_short", "mis-shaped dataset", "solver", run_file(replace_dataset("Masses", lambda a: a[:-1])),
         ("{file}", "/PartType0/Masses", "255 rows, expected 256")),
    Case("h5_masses_text", "wrong type", "solver",
         run_file(replace_dataset("Masses", lambda a: np.array([b"heavy"] * a.size))),
         ("{file}", "/PartType0/Masses", "expected numbers")),
    Case("h5_nan_internal_energy", "NaN/Inf", "solver",
         run_file(replace_dataset("InternalEnergy", with_value((9,), np.nan))),
         ("{file}", "/PartType0/InternalEnergy", "particle 9", "non-finite")),
    Case("h5_inf_velocity", "NaN/Inf", "solver", run_file(replace_dataset("Velocities", with_value((4, 1), np.inf))),
         ("{file}", "/PartType0/Velocities", "particle 4", "non-finite")),
    Case("h5_inf_parameter", "NaN/Inf", "solver", run_file(set_attribute("Parameters", "cfl", np.inf)),
         ("{file}", "/Parameters", "cfl", "not finite")),
    Case("h5_duplicate_ids", "duplicate ids", "solver", run_file(replace_dataset("ParticleIDs", with_value((20,), 3))),
         ("{file}", "/PartType0/ParticleIDs", "share the id 3", "unique")),
    Case("h5_zero_particles", "zero particles", "solver", run_file(zero_particles),
         ("{file}", "/PartType0/Coordinates", "no particles")),
    Case("h5_truncated", "truncated HDF5", "solver", truncated_hdf5, ("{file}",)),
    Case("h5_empty_file", "truncated HDF5", "solver", written("run.h5", b""), ("{file}", "not an HDF5 file")),
    Case("h5_not_hdf5", "truncated HDF5", "solver", written("run.h5", b"[scene]\nname = 'oops'\n"),
         ("{file}", "not an HDF5 file")),
    Case("h5_negative_density_mass", "impossible value", "solver",
         run_file(replace_dataset("Masses", with_value((2,), -0.5))), ("{file}", "/PartType0/Masses", "> 0")),
    Case("h5_negative_energy", "impossible value", "solver",
         run_file(replace_dataset("InternalEnergy", with_value((2,), -1.0))),
         ("{file}", "/PartType0/InternalEnergy", ">= 0")),
    Case("h5_zero_box", "impossible value", "solver", run_file(set_attribute("Header", "BoxSize", [1.0, 0.0, 1.0])),
         ("{file}", "BoxSize", "y side is 0", "> 0")),
    Case("h5_gamma_one", "impossible value", "solver", run_file(set_attribute("Materials/0", "gamma", 1.0)),
         ("{file}", "gamma must be > 1")),
    Case("h5_end_before_start", "impossible value", "solver",
         run_file(set_attribute("Parameters", "start_time", 2.0)), ("{file}", "end_time", "after the start time")),
    Case("h5_unknown_parameter", "misspelt key", "solver", run_file(set_attribute("Parameters", "end_tme", 1.0)),
         ("{file}", "/Parameters", "end_tme", "unknown parameter", "did you mean end_time")),
    Case("h5_parameter_wrong_type", "wrong type", "solver",
         run_file(set_attribute("Parameters", "output_interval", "often")),
         ("{file}", "/Parameters", "output_interval", "expected a number")),
    Case("h5_unknown_eos", "wrong type", "solver", run_file(set_attribute("Materials/0", "eos", "ideal_gaz")),
         ("{file}", "unknown eos 'ideal_gaz'", "ideal_gas")),
    Case("h5_dimension_four", "impossible value", "solver", run_file(set_attribute("Header", "Dimension", 4)),
         ("{file}", "Dimension", "from 1 to 3")),
    Case("h5_count_mismatch", "mis-shaped dataset", "solver",
         run_file(set_attribute("Header", "NumPart_Total", [300, 0, 0, 0, 0, 0])), ("{file}", "NumPart_Total", "300")),
    Case("h5_bad_material_id", "impossible value", "solver",
         run_file(lambda f: f["PartType0"].create_dataset("MaterialIDs", data=np.full(256, 2, dtype=np.int32))),
         ("{file}", "/PartType0/MaterialIDs", "material 2", "expected 0 to 0")),
    *[Case(f"h5_{path.stem}", "truncated HDF5", "solver", written("run.h5", path.read_bytes()),
           ("{file}", "the HDF5 library crashed reading this file", "corrupt or truncated"))
      for path in sorted(FUZZ_CRASHES.glob("crash_hdf5_*.h5"))],
    Case("h5_missing_file", "command line", "solver", lambda folder: [str(folder / "nowhere.h5")],
         ("{file}", "no such file")),
]


# ---------------------------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------------------------

CLI_CASES = [
    Case("cli_unknown_option", "command line", "solver", run_file(None, "--no-such-option", "1"),
         ("--no-such-option", "unknown option")),
    Case("cli_misspelt_option", "command line", "solver", run_file(None, "--end-tim", "1"),
         ("--end-tim", "did you mean --end-time")),
    Case("cli_single_dash", "command line", "solver", run_file(None, "-end-time", "1"), ("-end-time", "unknown option")),
    Case("cli_missing_value", "command line", "solver", run_file(None, "--end-time"),
         ("--end-time", "needs a value")),
    Case("cli_missing_run_file", "command line", "solver", lambda folder: [], ("missing argument", "run file")),
    Case("cli_two_run_files", "command line", "solver", run_file(None, "other.h5"), ("other.h5", "only one run file")),
    Case("cli_not_a_number", "wrong type", "solver", run_file(None, "--cfl", "fast"), ("--cfl", "'fast'")),
    Case("cli_nan_number", "NaN/Inf", "solver", run_file(None, "--end-time", "nan"),
         ("--end-time", "finite number", "'nan'")),
    Case("cli_integer_expected", "wrong type", "solver", run_file(None, "--threads", "1.5"),
         ("--threads", "an integer")),
    Case("cli_negative_cfl", "impossible value", "solver", run_file(None, "--cfl", "-0.1"),
         ("{file}", "parameter cfl", "--cfl", "expected in (0, 1]")),
    Case("cli_end_before_start", "impossible value", "solver", run_file(None, "--end-time", "-1"),
         ("{file}", "parameter end_time", "after the start time")),
    Case("cli_negative_checkpoint_interval", "impossible value", "solver",
         run_file(None, "--checkpoint-interval", "-0.1"), ("{file}", "checkpoint_interval", ">= 0")),
    Case("cli_unknown_method", "misspelt key", "solver", run_file(None, "--method", "sphs"),
         ("{file}", "unknown method 'sphs'", "ssph, disph, spsph")),
    Case("cli_misspelt_variant", "misspelt key", "solver", run_file(None, "--spsph-variant", "sumed"),
         ("{file}", "spsph_variant", "did you mean 'summed'")),
    Case("cli_restart_not_checkpoint", "command line", "solver", run_file(None, "--restart"),
         ("{file}", "--restart needs a checkpoint")),
    Case("cli_output_under_a_file", "output folder not writable", "solver",
         lambda folder: [*run_file()(folder), "--output", str(_regular_file(folder) / "out")],
         ("--output", "plain_file/out", "cannot create the output folder"), exit_code=EXIT_OUTPUT_ERROR,
         solver_output=False),
    Case("cli_disk_full_frame", "disk full", "solver", run_file(None, "--end-time", "0.03"),
         ("particles_000000.vtu", "cannot write", "File too large"), exit_code=EXIT_OUTPUT_ERROR,
         file_size_limit=8192),
]


def _regular_file(folder: Path) -> Path:
    path = folder / "plain_file"
    path.write_text("a file where the output folder's parent should be\n")
    return path


CASES = SCENE_CASES + RUN_FILE_CASES + CLI_CASES
