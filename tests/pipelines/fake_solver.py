"""A stand-in for spsph-solver with the contract's command line, for testing the pipeline's plumbing.

It does no SPH: every frame holds the run file's particles moved ballistically (x + v t, wrapped into
the periodic box), with the run file's density and the ideal-gas pressure. Options: --output DIR,
--describe and --list-methods (the real solver's description, from the snapshot that
tests/app/test_describe.py keeps equal to it), --<parameter> VALUE (end-time and output-interval are
honoured, others ignored).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import vtu_frames  # noqa: E402  (found next to this script)

DESCRIPTION = Path(__file__).resolve().parents[2] / "pipelines" / "spsph" / "solver_description.json"


def main(argv: list[str]) -> int:
    if "--describe" in argv:
        print(DESCRIPTION.read_text(), end="")
        return 0
    if "--list-methods" in argv:
        print("\n".join(method["name"] for method in json.loads(DESCRIPTION.read_text())["methods"]))
        return 0
    options: dict[str, str] = {}
    arguments = list(argv)
    while len(arguments) > 1:
        name = arguments.pop(0).lstrip("-").replace("-", "_")
        options[name] = arguments.pop(0)
    if len(arguments) != 1:
        print("fake_solver: expected [--option VALUE]... RUN_FILE", file=sys.stderr)
        return 2
    output = Path(options.pop("output", "spsph_output"))
    output.mkdir(parents=True, exist_ok=True)
    with h5py.File(arguments[0], "r") as run:
        header = run["Header"].attrs
        lower, size = np.asarray(header["BoxOrigin"]), np.asarray(header["BoxSize"])
        dimension = int(header["Dimension"])
        particles = {name: run["PartType0"][name][()] for name in run["PartType0"]}
        parameters = {key: value for key, value in run["Parameters"].attrs.items()}
        gamma = {int(key): float(group.attrs["gamma"]) for key, group in run["Materials"].items()}
    end_time = float(options.get("end_time", parameters["end_time"]))
    interval = float(options.get("output_interval", parameters["output_interval"]))
    count = int(round(end_time / interval))
    times = [min(index * interval, end_time) for index in range(count + 1)]
    if times[-1] < end_time:
        times.append(end_time)
    material = particles["MaterialIDs"]
    gamma_of_particle = np.array([gamma[int(m)] for m in material])
    density = particles["Density"]
    pressure = (gamma_of_particle - 1.0) * density * particles["InternalEnergy"]
    # Every frame field the run file holds a dataset for (the description's field table), and the pressure.
    fields = json.loads(DESCRIPTION.read_text())["fields"]
    stored = {field["name"]: particles[field["run_file_dataset"]] for field in fields
              if field["in_frames"] and field["run_file_dataset"] in particles}
    types = {field["name"]: np.dtype(field["type"]) for field in fields}
    for index, time in enumerate(times):
        position = particles["Coordinates"] + particles["Velocities"] * time
        position[:, :dimension] = lower[:dimension] + np.mod(position[:, :dimension] - lower[:dimension],
                                                            size[:dimension])
        point_data = {name: values.astype(types[name]) for name, values in stored.items()}
        vtu_frames.write_frame(output / f"particles_{index:06d}.vtu", position, {**point_data, "pressure": pressure},
                               time)
        vtu_frames.write_pvd(output, times[:index + 1])
    info = {"scene": "fake", "run_file": arguments[0], "method": options.get("method", parameters["method"]),
            "parameters": {key: (value if isinstance(value, str) else float(value)) for key, value in
                           parameters.items()},
            "code_version": "fake_solver", "wall_time_s": 0.0, "steps": count, "particles": len(density),
            "particle_steps": count * len(density), "outcome": "completed", "message": "",
            "peak_resident_bytes": 1 << 20,
            "argv": argv}  # not in the contract: lets tests check what the pipeline passed
    (output / "run.json").write_text(json.dumps(info, indent=1))
    print(f"fake_solver: {len(times)} frames in {output}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
