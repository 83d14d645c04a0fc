"""What the solver says of itself (`spsph-solver --describe`): its methods, kernels (gamma_K per dimension),
parameters (type, default, range, choices), per-particle fields and exit codes. The pipeline knows the solver
only through this: it keeps no list of its own.

describe(path) runs the given solver once per binary (keyed by its path and modification time); describe(None)
reads the checked-in snapshot solver_description.json, for a checkout whose solver is not built yet (a test
keeps the snapshot equal to the built solver's description).
"""

from __future__ import annotations

import json
import math
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path

SNAPSHOT = Path(__file__).resolve().with_name("solver_description.json")
_TYPES = {"float": float, "int": int, "string": str}


@dataclass(frozen=True)
class Range:
    """The values a number parameter accepts (None: an unbounded end)."""

    lower: float | None
    lower_open: bool
    upper: float | None
    upper_open: bool
    text: str  # as the solver says it: "> 0", "in (0, 1]", "0 or 1"

    def contains(self, value: float) -> bool:
        """Whether the solver accepts the value."""
        if not math.isfinite(value):
            return False
        above = self.lower is None or (value > self.lower if self.lower_open else value >= self.lower)
        below = self.upper is None or (value < self.upper if self.upper_open else value <= self.upper)
        return above and below


@dataclass(frozen=True)
class Parameter:
    """One solver parameter: its Python type, default, range (numbers) and choices (names)."""

    name: str
    type: type
    default: object
    help: str
    range: Range | None = None
    choices: tuple[str, ...] = ()


@dataclass(frozen=True)
class Field:
    """One per-particle field of the solver's field table."""

    name: str  # the point-data name (VTU, ParaView) and /Checkpoint dataset
    run_file_dataset: str  # its /PartType0 dataset, "" if none
    run_file_presence: str  # required, in_checkpoint or optional ("" if no /PartType0 dataset)
    vector: bool
    type: str  # float64, int32 or int64
    in_frames: bool
    in_checkpoint: bool


@dataclass(frozen=True)
class Method:
    """One registered method."""

    name: str
    description: str
    traits: dict[str, bool]
    output_fields: tuple[str, ...]


@dataclass(frozen=True)
class SolverDescription:
    """The parsed description; `raw` is the JSON as the solver printed it."""

    raw: dict
    methods: dict[str, Method]
    support_over_h: dict[str, tuple[float, float, float]]  # kernel name -> gamma_K in 1D, 2D, 3D
    parameters: dict[str, Parameter]
    fields: dict[str, Field]
    exit_codes: dict[int, str]  # code -> outcome

    @property
    def method_names(self) -> tuple[str, ...]:
        return tuple(self.methods)

    @property
    def kernel_names(self) -> tuple[str, ...]:
        return tuple(self.support_over_h)

    def choices(self, parameter: str) -> tuple[str, ...]:
        """The names a string parameter accepts."""
        return self.parameters[parameter].choices

    def default(self, parameter: str) -> object:
        return self.parameters[parameter].default


def parse(raw: dict) -> SolverDescription:
    """A SolverDescription from the JSON of --describe; ValueError if it lacks what the pipeline reads."""
    try:
        methods = {m["name"]: Method(m["name"], m["description"], dict(m["traits"]), tuple(m["output_fields"]))
                   for m in raw["methods"]}
        kernels = {k["name"]: tuple(float(g) for g in k["support_over_h"]) for k in raw["kernels"]}
        parameters = {}
        for p in raw["parameters"]:
            kind = _TYPES[p["type"]]
            bounds = p.get("range")
            parameters[p["name"]] = Parameter(
                p["name"], kind, p["default"], p["help"],
                None if bounds is None else Range(bounds["lower"], bounds["lower_open"], bounds["upper"],
                                                  bounds["upper_open"], bounds["text"]),
                tuple(choice["name"] for choice in p.get("choices", ())))
        fields = {f["name"]: Field(f["name"], f["run_file_dataset"], f["run_file_presence"], f["vector"], f["type"],
                                   f["in_frames"], f["in_checkpoint"]) for f in raw["fields"]}
        exit_codes = {int(e["code"]): e["outcome"] for e in raw["exit_codes"]}
    except (KeyError, TypeError) as error:
        raise ValueError(f"the solver's description lacks or misstates {error}") from error
    return SolverDescription(raw, methods, kernels, parameters, fields, exit_codes)


_CACHE: dict[tuple[str, int], SolverDescription] = {}


def describe(solver: str | os.PathLike | None) -> SolverDescription:
    """The description of the solver at `solver` (run once per path and modification time), or with None
    the checked-in snapshot. RuntimeError when the solver fails to describe itself."""
    if solver is None:
        return _snapshot()
    path = Path(solver)
    key = (str(path.resolve()), path.stat().st_mtime_ns)
    if key not in _CACHE:
        result = subprocess.run([os.fspath(path), "--describe"], capture_output=True, text=True, check=False)
        if result.returncode != 0:
            raise RuntimeError(f"{path} --describe failed (exit code {result.returncode}): "
                               f"{result.stderr.strip() or 'no description on stdout'}")
        try:
            _CACHE[key] = parse(json.loads(result.stdout))
        except ValueError as error:  # json.JSONDecodeError is a ValueError
            raise RuntimeError(f"{path} --describe printed no valid description: {error}") from error
    return _CACHE[key]


def _snapshot() -> SolverDescription:
    key = (str(SNAPSHOT), SNAPSHOT.stat().st_mtime_ns)
    if key not in _CACHE:
        _CACHE[key] = parse(json.loads(SNAPSHOT.read_text()))
    return _CACHE[key]
