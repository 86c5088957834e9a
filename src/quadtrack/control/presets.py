"""The named controllers, with their default gains: the one documented place for every gain.

Tuning (``docs/tuning.md``): every controller is tuned for the seed's two scenarios under one shared
budget: rotor thrust within [0, 15] N (thrust-to-weight about 3; hover is 4.9 N a rotor), peak tilt
at most 0.6 rad, no divergence and no funnel exit in either scenario. Among gain sets inside the
budget, the one with the smallest sum of the seed's four mean errors over both scenarios was kept.

The funnel of every preset is the same performance specification (``SEED_FUNNELS_*``): controllers
that do not transform their error are monitored against it.
"""

from .design import Design, Funnel, Loop, Surface

ROTOR_BUDGET = (0.0, 15.0)
"""Rotor thrust budget (N) shared by every tuned controller."""
TILT_BUDGET = 0.6
"""Peak tilt budget (rad) shared by every tuned controller."""

# Funnels: rho0 well above the seed's initial errors (0.2 m, -0.2 m, -0.5 m, 0.2 rad), rhoinf 0.02.
SEED_FUNNELS_OUTER = (Funnel(0.7, 0.02, 0.9), Funnel(0.7, 0.02, 0.9), Funnel(1.8, 0.02, 0.9))
SEED_FUNNELS_INNER = (Funnel(0.5, 0.05, 0.9), Funnel(0.5, 0.05, 0.9), Funnel(0.5, 0.02, 1.3))

COMMAND_FILTER_WN = 57.0
"""Bandwidth (rad/s) of the attitude command filter, about 20 times the outer loop's c3."""


def ppstsmc() -> Design:
    """The seed's prescribed-performance super-twisting SMC with the disturbance observer, both loops."""
    return Design(
        name="ppstsmc",
        description="prescribed-performance funnel, terminal surface, exponential-gain super-twisting, observer",
        outer=Loop(
            transform="funnel", law="exp_super_twisting",
            law_params={"k": 0.45, "kp1": 2.0, "kp2": 4.8, "beta": 1.0},
            surface=Surface(c1=0.5, c2=1.0, c3=2.8, c4=0.5, a=1.5),
            funnels=SEED_FUNNELS_OUTER, observer_gain=28.0,
        ),
        inner=Loop(
            transform="funnel", law="exp_super_twisting",
            law_params={"k": 0.9, "kp1": 13.0, "kp2": 34.0, "beta": 1.0},
            surface=Surface(c1=0.5, c2=1.0, c3=13.0, c4=3.7, a=1.5),
            funnels=SEED_FUNNELS_INNER, observer_gain=56.0,
        ),
    )


PRESETS = {"ppstsmc": ppstsmc}
"""Controller name (the JSON key) -> function returning its Design."""


def design(name: str) -> Design:
    """The preset named ``name``."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(PRESETS)}") from None
