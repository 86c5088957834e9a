"""The kernel's view of a configuration (``build_spec``), and the checks that need it: the initial error
inside its funnel (which evaluates the compiled reference) and the control period against the Euler
steps of the controller's states."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..control import cascade
from ..control.cascade_slots import G_DMINUS, G_DPLUS, G_RHO0, G_START
from ..control.funnel import TR_FUNNEL
from ..control.modules import CASCADE, param_row
from ..core import layout as L
from ..model.plants import PLANTS
from ..scenario.references import REFERENCES
from ..simulation.entry import reference_at
from ..simulation.kernel import Structure
from ..simulation.registry import check_structure
from ..simulation.run import RunSpec, SimSettings
from .errors import FieldError, _num

if TYPE_CHECKING:
    from .schema import Config, ControllerConfig

OBSERVER_STEP_LIMIT = 1.0
"""The observer z' = -L z + ... is stepped by Euler: L dt < 1 keeps its discrete pole 1 - L dt positive."""
FILTER_STEP_LIMIT = 0.5
"""The command filter is stepped by semi-implicit Euler: its discrete poles have product 1 - 2 wn dt,
so wn dt < 0.5 keeps both positive (no ringing at the control rate, like the continuous filter)."""


def check_rates(controller: ControllerConfig, dt: float) -> None:
    """Refuse controller states that the control period dt cannot step stably by Euler: the observer
    needs L dt < 1, the saturation-aware widening k dt < 1, the command filter wn dt < 0.5
    (``OBSERVER_STEP_LIMIT``, ``FILTER_STEP_LIMIT``)."""
    d = controller.design()
    if d.code != CASCADE:
        return  # the observer, the widening and the command filter are the cascade's
    for where, loop in (("outer", d.outer), ("inner", d.inner)):
        if not loop.observer_gain * dt < OBSERVER_STEP_LIMIT:
            raise FieldError(
                ("controller", where, "observer_gain"),
                "too large for the control period",
                loop.observer_gain,
                f"L dt < {_num(OBSERVER_STEP_LIMIT)}, so L < {_num(OBSERVER_STEP_LIMIT / dt)} at dt = {_num(dt)}",
            )
        options = loop.funnel_options
        if options.saturation_widening and not options.saturation_rate * dt < OBSERVER_STEP_LIMIT:
            raise FieldError(
                ("controller", where, "funnel_options", "saturation_rate"),
                "too large for the control period",
                options.saturation_rate,
                f"k dt < {_num(OBSERVER_STEP_LIMIT)}, so k < {_num(OBSERVER_STEP_LIMIT / dt)} at dt = {_num(dt)}",
            )
    if not controller.filter_wn * dt < FILTER_STEP_LIMIT:
        raise FieldError(
            ("controller", "filter_wn"),
            "too large for the control period",
            controller.filter_wn,
            f"wn dt < {_num(FILTER_STEP_LIMIT)}, so filter_wn < {_num(FILTER_STEP_LIMIT / dt)} at dt = {_num(dt)}",
        )


def build_spec(config: Config) -> RunSpec:
    """The kernel's view of a configuration; ValueError if a piece code of its structure is unknown."""
    d = config.controller.design()
    structure = Structure(
        controller=d.code,
        plant=PLANTS.by_name(config.plant.kind).code,
        reference=REFERENCES.by_name(config.reference.kind).code,
        disturbance=config.disturbance.piece.code,
    )
    check_structure(structure)
    model = config.model.resolve(config.plant).belief()
    return RunSpec(
        structure=structure,
        plant=config.plant.array(),
        model=model,
        params=param_row(d.params(config.controller.array(config.plant.vehicle), model)),
        funnel=d.funnel_rows(),
        ref=config.reference.array(),
        dist=config.disturbance.array(),
        x0=config.initial.array(),
        noise=config.plant.sensors.sigma(),
    )


def shared_settings(configs) -> SimSettings:
    """The simulation settings every configuration of ``configs`` shares (one compiled batch runs them
    all with one step and duration); ValueError when they differ."""
    configs = list(configs)
    if len({tuple(c.simulation.model_dump().items()) for c in configs}) != 1:
        raise ValueError("all runs of a study must share the [simulation] settings")
    return configs[0].simulation.settings()


def check_initial_funnel(spec: RunSpec) -> None:
    """Refuse a start outside a funnel that the law needs and that cannot open from the error:
    -delta+ rho0 < e(0) < delta- rho0 on x, y, z and psi of a loop on the funnel transform without
    the ``free_start`` option (phi and theta start on their command by construction of the command
    filter; a loop on the raw error is only monitored against its funnel)."""
    if spec.structure.controller != CASCADE:
        return  # only the cascade's funnel transform needs its funnel
    r = np.zeros((4, 3))
    reference_at(spec.structure.reference, 0.0, spec.ref, r)
    p, gains = spec.params, cascade.gain_rows(spec.params)
    transforms = (p[cascade.CP_OUTER_TRANSFORM],) * 3 + (p[cascade.CP_INNER_TRANSFORM],) * 3
    for c, row in zip((0, 1, 2, 5), (0, 1, 2, 3)):
        g = gains[c]
        if transforms[c] != TR_FUNNEL or g[G_START] > 0.0:
            continue
        x0, x_d = spec.x0[c], r[row, 0]
        lo, hi = -g[G_DPLUS] * g[G_RHO0], g[G_DMINUS] * g[G_RHO0]
        if not lo < x0 - x_d < hi:
            name = L.CHANNELS[c]
            field = ("initial", "position", c) if c < 3 else ("initial", "attitude", 2)
            loop = "outer" if c < 3 else "inner"
            raise FieldError(
                field,
                f"initial error on {name} outside its funnel at t = 0",
                float(x0),
                f"{_num(x_d + lo)} < {name}(0) < {_num(x_d + hi)}, i.e. -delta_plus rho0 < "
                f"{name}(0) - {name}_d(0) < delta_minus rho0 of controller.{loop}.funnel.{name}",
            )
