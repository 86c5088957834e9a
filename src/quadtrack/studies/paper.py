"""The paper's two scenarios and the paper's published tables.

The paper gives the trajectory, the disturbance and the parameters, but no initial state, duration or
step. Chosen here: 20 s at 1 ms, starting at rest at (0.2, -0.2, 0) m with attitude (0, 0, 0.2) rad,
so that x, y, z and psi all start off the reference. ``normal`` has no disturbance; ``disturbed`` has
the paper's d_i = sin t + 0.5 cos t exp(-0.001 t) on all six channels.
"""

from ..config import Config

SCENARIOS = {
    "normal": {"disturbance": {"kind": "none"}},
    "disturbed": {"disturbance": {"kind": "paper"}},
}
"""Scenario name -> configuration sections that differ from the defaults."""

REALISTIC_PLANT = {
    "kind": "rigid_body",
    "vehicle": "paper",
    "sensors": {"noise_position": 0.002, "noise_attitude": 0.001, "noise_velocity": 0.01, "noise_rates": 0.004},
}
"""The realistic paper vehicle: the paper's vehicle as a rigid body with its rotor lag (15 ms), speed limits
(15 N a rotor) and aerodynamics (``model/vehicles.py``), and the noise of a state estimate (2 mm, 1 mrad,
1 cm/s; 0.004 rad/s, PX4's iris gyro density 1.9e-4 rad/s/sqrt(Hz) over the 500 Hz band of 1 kHz)."""
REALISTIC = "realistic"
"""The suffix of a paper scenario flown on the realistic vehicle: ``normal-realistic``, ``disturbed-realistic``."""

PAPER_TABLES = {
    "normal": {
        "eerl": {"x": 0.0036, "y": 0.0039, "z": 0.0201, "psi": 0.0236, "min": 0.64, "max": 1.95},
        "ifpprl": {"x": 0.0035, "y": 0.0050, "z": 0.0262, "psi": 0.0295, "min": 0.63, "max": 2.21},
        "ppstsmc": {"x": 0.0018, "y": 0.0011, "z": 0.0045, "psi": 0.0080, "min": 0.18, "max": 0.58},
    },
    "disturbed": {
        "eerl": {"x": 0.0565, "y": 0.0567, "z": 0.0675, "psi": 0.0585, "min": 1.26, "max": 2.71},
        "ifpprl": {"x": 0.1482, "y": 0.0635, "z": 0.1226, "psi": 0.0391, "min": 1.28, "max": 3.35},
        "ppstsmc": {"x": 0.0047, "y": 0.0103, "z": 0.0061, "psi": 0.0110, "min": 0.24, "max": 0.70},
    },
}
"""The paper's two tables: average |e| (m, rad) per channel and min/max rise time (s), per method."""


def realistic_config(name: str, controller: str = "ppstsmc") -> Config:
    """A paper scenario flown by a named controller on the realistic paper vehicle (``REALISTIC_PLANT``)."""
    return scenario_config(name, controller, Config.model_validate({"plant": REALISTIC_PLANT}))


def scenario_config(name: str, controller: str = "ppstsmc", base: Config | None = None) -> Config:
    """The configuration of a paper scenario flown by a named controller."""
    if name not in SCENARIOS:
        raise ValueError(f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}")
    data = (base or Config()).model_dump()
    data.update(SCENARIOS[name])
    data["controller"] = {**data["controller"], "name": controller, "outer": {}, "inner": {}}
    return Config(**data)
