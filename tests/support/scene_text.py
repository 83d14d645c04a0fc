"""Scene text shared by the tests that write their own scenes (tests/pipelines/scene, tests/reliability): the
unit box of one ideal gas (gamma 1.4) that each test then fills with its regions."""

from __future__ import annotations

# The region that fills the box: the gas at rest at density 1 and pressure 1.
GAS_EVERYWHERE = """
[[region]]
name = "all"
shape = "box"
density = 1.0
pressure = 1.0
"""


def gas_box(name: str = "t", dimension: int = 2, spacing: float = 0.1, boundary: str = "periodic",
            lattice: str | None = None) -> str:
    """[scene] (to t = 1, frames every 0.1), [domain] (the unit box), [resolution] and the gas's [[material]],
    without regions."""
    lower = ", ".join(["0.0"] * dimension)
    upper = ", ".join(["1.0"] * dimension)
    lattice_line = f'lattice = "{lattice}"\n' if lattice else ""
    return f"""
[scene]
name = "{name}"
dimension = {dimension}
end_time = 1.0
output_interval = 0.1

[domain]
lower = [{lower}]
upper = [{upper}]
boundary = "{boundary}"

[resolution]
spacing = {spacing}
{lattice_line}
[[material]]
name = "gas"
eos = "ideal_gas"
gamma = 1.4
"""
