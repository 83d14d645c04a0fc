"""The [reference] section of a scene: `kind` names the reference a run is scored against (`spsph
compare`), and each kind's keys are checked here for name and type. What each kind measures is in
spsph.analysis.references and SCENES.md ("[reference]")."""

from __future__ import annotations

import math
from typing import Any

from .errors import SceneError, closest

# Keys every kind accepts: where the reference comes from, what it is, the time it is scored at (default:
# the scene's end time) and the largest error still "in bounds" (default: any finite error).
COMMON_KEYS = {"kind": "string", "source": "string", "quantity": "string", "time": "nonnegative",
               "error_bound": "positive"}

# kind -> {key: type}; keys ending in "!" are required. Types: number, positive, nonnegative, string,
# numbers (an array of numbers), state (an array of 3 numbers: rho, v, P), pairs (an array of [a, b]),
# strings, table.
REFERENCE_KINDS: dict[str, dict[str, str]] = {
    "exact_riemann": {"left!": "state", "right!": "state", "gamma!": "positive", "interface!": "number",
                      "mirror": "number", "p_star": "positive", "u_star": "number", "rho_star_left": "positive",
                      "rho_star_right": "positive", "shock_position": "number", "contact_position": "number",
                      "rarefaction": "numbers", "ssph_l1_density": "table"},
    "mcnally_kh": {"initial_amplitude!": "positive", "tau_kh": "positive", "amplitude_at_1_5!": "positive"},
    "initial_state": {"error_metric!": "string", "metrics": "strings"},
    "gresho_vphi": {"v_phi": "string"},
    "sedov_radius": {"energy!": "positive", "xi0!": "positive", "density": "positive", "shock_radius": "string",
                     "peak_density_ratio": "positive"},
    "hydrostatic_column": {"rho0!": "positive", "g!": "positive", "height!": "positive", "pressure": "string"},
    "monaghan_ellipse": {"a0!": "positive", "semi_axis_x": "pairs", "central_pressure_over_rho": "pairs"},
    "martin_moyce": {"a!": "positive", "g": "positive", "surge_front!": "pairs"},
}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _check(kind_type: str, value: Any) -> str | None:
    """None when value has the type, else what was expected."""
    if kind_type == "string":
        return None if isinstance(value, str) else "a string"
    if kind_type == "strings":
        return None if isinstance(value, list) and all(isinstance(v, str) for v in value) else "an array of strings"
    if kind_type == "number":
        return None if _is_number(value) else "a finite number"
    if kind_type == "positive":
        return None if _is_number(value) and value > 0 else "a number > 0"
    if kind_type == "nonnegative":
        return None if _is_number(value) and value >= 0 else "a number >= 0"
    if kind_type == "numbers":
        return None if isinstance(value, list) and all(_is_number(v) for v in value) else "an array of numbers"
    if kind_type == "state":
        ok = isinstance(value, list) and len(value) == 3 and all(_is_number(v) for v in value)
        return None if ok and value[0] > 0 and value[2] > 0 else "[density > 0, velocity, pressure > 0]"
    if kind_type == "pairs":
        ok = isinstance(value, list) and value and all(
            isinstance(pair, list) and len(pair) == 2 and all(_is_number(v) for v in pair) for pair in value)
        return None if ok else "a non-empty array of [a, b] number pairs"
    if kind_type == "table":
        return None if isinstance(value, dict) else "a table"
    raise ValueError(f"unknown reference key type {kind_type!r}")


def validate_reference(file: str, reference: dict) -> None:
    """Raises SceneError naming reference.<key> when `kind` is unknown, a required key of the kind is
    missing, a key is not the kind's, or a value has the wrong type. A [reference] without `kind` is
    free-form (a description only; such a scene cannot be compared)."""
    if "kind" not in reference:
        return
    kind = reference["kind"]
    if kind not in REFERENCE_KINDS:
        suggestion = closest(str(kind), REFERENCE_KINDS)
        hint = f" (did you mean '{suggestion}'?)" if suggestion else ""
        raise SceneError(file, "reference.kind", f"expected one of {', '.join(REFERENCE_KINDS)}, got {kind!r}{hint}")
    declared = {key.rstrip("!"): kind_type for key, kind_type in REFERENCE_KINDS[kind].items()}
    allowed = {**COMMON_KEYS, **declared}
    for key in REFERENCE_KINDS[kind]:
        if key.endswith("!") and key[:-1] not in reference:
            raise SceneError(file, f"reference.{key[:-1]}", f"required for kind = \"{kind}\"")
    for key, value in reference.items():
        if key not in allowed:
            suggestion = closest(key, allowed)
            hint = f"; did you mean '{suggestion}'?" if suggestion else ""
            raise SceneError(file, f"reference.{key}", f"unknown key for kind = \"{kind}\"{hint} "
                                                       f"(valid keys: {', '.join(allowed)})")
        expected = _check(allowed[key], value)
        if expected is not None:
            raise SceneError(file, f"reference.{key}", f"expected {expected}, got {value!r}")
