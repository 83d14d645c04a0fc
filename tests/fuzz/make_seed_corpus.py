#!/usr/bin/python3
"""Writes the seed corpus of the fuzz targets (tests/fuzz/corpus/<target>/seed_*): small run files in our
layout, SWIFT's and a checkpoint's (run_file), and typical command lines (parameters). Beside them: inputs the
fuzzer found that add coverage (fuzzed_*, kept by libFuzzer -merge=1) and the run files on which libhdf5 itself
crashes (crash_hdf5_*: the solver must exit 2 on them, tests/reliability/bad_inputs.py).

    /usr/bin/python3 tests/fuzz/make_seed_corpus.py [SPSPH_SOLVER]   # the solver writes the checkpoint seed
"""

import subprocess
import sys
import tempfile
from pathlib import Path

import h5py
import numpy as np

CORPUS = Path(__file__).resolve().parent / "corpus"


def run_file(path: Path, dimension: int, n: int, swift: bool = False, extras: bool = True) -> None:
    count = n ** dimension
    grid = np.stack(np.meshgrid(*[(np.arange(n) + 0.5) / n] * dimension, indexing="ij"), -1).reshape(count, dimension)
    pos = np.zeros((count, 3))
    pos[:, :dimension] = grid
    with h5py.File(path, "w") as f:
        header = f.create_group("Header")
        header.attrs["Dimension"] = dimension
        header.attrs["BoxSize"] = [1.0, 1.0, 1.0]
        header.attrs["NumPart_Total"] = [count, 0, 0, 0, 0, 0]
        part = f.create_group("PartType0")
        part.create_dataset("Coordinates", data=pos, dtype="d")
        part.create_dataset("Velocities", data=np.zeros((count, 3)), dtype="f" if swift else "d")
        part.create_dataset("Masses", data=np.full(count, 1.0 / count), dtype="f" if swift else "d")
        part.create_dataset("InternalEnergy", data=np.full(count, 1.5))
        part.create_dataset("ParticleIDs", data=np.arange(1, count + 1), dtype="L" if swift else "i8")
        if swift:
            header.attrs["NumPart_Total_HighWord"] = [0, 0, 0, 0, 0, 0]
            part.create_dataset("SmoothingLength", data=np.full((count, 1), 1.0 / n), dtype="f")
            return
        header.attrs["Periodic"] = [1, 0, 1]
        header.attrs["BoxOrigin"] = [0.0, 0.0, 0.0]
        if extras:
            part["MaterialIDs"] = np.zeros(count, dtype=np.int32)
            part["PseudoMass"] = np.full(count, 1.0 / count)
            material = f.create_group("Materials").create_group("0")
            material.attrs["name"] = "gas"
            material.attrs["eos"] = "ideal_gas"
            material.attrs["gamma"] = 1.4
            params = f.create_group("Parameters")
            params.attrs["end_time"] = 0.02
            params.attrs["output_interval"] = 0.01
            params.attrs["method"] = "spsph"
            params.attrs["grad_h"] = 1
            f.create_group("Provenance").attrs["scene"] = "[scene]\nname = 'seed'\n"


COMMAND_LINES = {
    "seed_plain": ["run.h5"],
    "seed_options": ["run.h5", "--output", "out", "--method", "disph", "--end-time", "0.5", "--cfl", "0.2",
                     "--threads", "2", "--quiet"],
    "seed_restart": ["checkpoint_000000010.h5", "--restart", "--checkpoint-interval", "0.1", "--h-max", "0.3",
                     "--h-min", "1e-5", "--dt-min", "1e-12"],
    "seed_variants": ["run.h5", "--spsph-variant", "integrated", "--diffusion-alpha", "0.1", "--viscosity-switch",
                      "none", "--grad-h", "0", "--kernel", "wendland_c4", "--gamma", "1.4"],
    "seed_help": ["--help"],
}


def main() -> None:
    (CORPUS / "run_file").mkdir(parents=True, exist_ok=True)
    (CORPUS / "parameters").mkdir(parents=True, exist_ok=True)
    run_file(CORPUS / "run_file" / "seed_ours_2d.h5", 2, 4)
    run_file(CORPUS / "run_file" / "seed_swift_3d.h5", 3, 2, swift=True)
    run_file(CORPUS / "run_file" / "seed_plain_1d.h5", 1, 8, extras=False)
    if len(sys.argv) > 1:
        with tempfile.TemporaryDirectory() as folder:
            subprocess.run([sys.argv[1], "--quiet", str(CORPUS / "run_file" / "seed_ours_2d.h5"), "--output", folder],
                           check=True)
            checkpoint = sorted(Path(folder).glob("checkpoint_*.h5"))[-1]
            (CORPUS / "run_file" / "seed_checkpoint_2d.h5").write_bytes(checkpoint.read_bytes())
    for name, arguments in COMMAND_LINES.items():
        (CORPUS / "parameters" / name).write_text("\n".join(arguments))


if __name__ == "__main__":
    main()
