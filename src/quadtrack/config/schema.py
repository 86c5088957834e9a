"""The schema of a configuration: one pydantic model per table, every field with its admissible range.

The choices, ranges and defaults of the plug-in pieces (error transforms, reaching laws, references,
disturbances) come from their registry records (``quadtrack.simulation.registry``); ``Config`` checks on validation
that the kernel can run it (``build.check_rates``, ``build.check_initial_funnel``).
"""

import dataclasses
import math
from dataclasses import asdict, replace
from typing import Any, Literal

import numpy as np
from pydantic import Field, create_model, field_validator, model_validator

from ..control.cascade_slots import (
    C_FILTER_WN,
    C_FIRMWARE,
    C_INTERFACE,
    C_MIXER,
    C_TILT_MAX,
    C_UZ_MIN,
    N_CTRL,
    N_INDI_DELAY,
)
from ..control.design import Design, Funnel, FunnelOptions, Indi, Loop, Surface
from ..control.firmware import INTERFACES, default_gains
from ..control.funnel import TRANSFORMS
from ..control.modules import CASCADE
from ..control.presets import COMMAND_FILTER_WN, PRESETS, design
from ..control.reaching import LAWS
from ..core import layout as L
from ..model.allocation import MIXERS
from ..model.vehicles import VEHICLES, default_mixer, thrust_range
from ..scenario.references import REFERENCES
from ..simulation.monitor import POSITION_LIMIT, RATE_LIMIT, TILT_LIMIT, VELOCITY_LIMIT
from ..simulation.run import SimSettings
from .build import build_spec, check_initial_funnel, check_rates
from .disturbance import DISTURBANCE_SECTIONS, DisturbanceConfig
from .errors import FieldError, _num, _unknown
from .explain import _located
from .kinds import by_kind
from .plant import PLANT_SECTIONS, PaperPlantConfig, PlantConfig, Triple
from .renamed import preset_name, renamed
from .section import Count, Real, _Section, parameters_model

MAX_PLANT_STEPS = 10**8
"""Most plant steps (duration / dt x substeps) a run may take, about two minutes of compute."""
DT_MIN = 1e-6
"""Shortest control period (s). A 1 MHz control rate is beyond any flight controller; the bound also keeps
the step count duration / dt <= 3.6e9 exact (a subnormal dt such as 5e-324 made it overflow), and at
MAX_PLANT_STEPS it still admits runs of 100 s."""


class ModelConfig(_Section):
    """The controller's belief about the plant; a field left out takes the plant's value (and the
    resolved limits follow the plant's rule: rotor_max alone sets rotor_min = 0). A plant without a rotor
    limit gives the belief its vehicle's rotor range (0 to 15 N for the paper's): every controller fits its rotor
    commands into a finite range (``[controller] mixer``)."""

    mass: Real | None = Field(None, gt=0)
    gravity: Real | None = Field(None, gt=0)
    ix: Real | None = Field(None, gt=0)
    iy: Real | None = Field(None, gt=0)
    iz: Real | None = Field(None, gt=0)
    arm: Real | None = Field(None, gt=0)
    yaw_coefficient: Real | None = Field(None, gt=0)
    rotor_min: Real | None = Field(
        None,
        description="defaults to the plant's (its vehicle's when the plant has none), or to 0 when only a "
        "rotor_max is given",
    )
    rotor_max: Real | None = Field(
        None, gt=0, description="defaults to the plant's (its vehicle's when the plant has none)"
    )

    def resolve(self, plant: PlantConfig) -> PaperPlantConfig:
        """The believed plant: the paper's kind with the plant's values (its thrust limits and yaw coefficient
        as the plant's rotors give them; a limit the plant does not have, its vehicle's), the fields given
        here overriding them."""
        values = plant.model_dump(include=set(PlantConfig.model_fields) - {"kind"})
        lo, hi = plant.thrust_limits()
        vehicle_lo, vehicle_hi = thrust_range(plant.vehicle)
        values.update(
            rotor_min=vehicle_lo if math.isinf(lo) else lo,
            rotor_max=vehicle_hi if math.isinf(hi) else hi,
            yaw_coefficient=plant.yaw(),
        )
        given = {k: v for k, v in self.model_dump().items() if v is not None}
        values.update(given)
        if math.isinf(hi) and "rotor_max" not in given and values["rotor_min"] >= values["rotor_max"]:
            values["rotor_max"] = None  # a floor above the vehicle's ceiling: no ceiling rather than none below it
        return PaperPlantConfig(**values)


class FunnelConfig(_Section):
    """rho(t) = (rho0 - rhoinf) exp(-kappa t) + rhoinf; the error must stay in (-delta_plus rho, delta_minus rho)."""

    rho0: Real = Field(gt=0)
    rhoinf: Real = Field(gt=0)
    kappa: Real = Field(gt=0)
    delta_plus: Real = Field(1.0, gt=0)
    delta_minus: Real = Field(1.0, gt=0)

    @model_validator(mode="after")
    def _order(self):
        if not self.rho0 > self.rhoinf:
            raise FieldError(
                ("rho0",), "must be greater than rhoinf", self.rho0, f"rho0 > rhoinf = {_num(self.rhoinf)}"
            )
        return self


class SurfaceConfig(_Section):
    """s = lam' + [1 + c1 ln(c2 cosh lam)] [c3 lam + c4 sig^a(lam)] (controller-math section 4)."""

    c1: Real = Field(ge=0)
    c2: Real = Field(ge=1, description="c2 >= 1 keeps the gain 1 + c1 ln(c2 cosh lam) >= 1")
    c3: Real = Field(gt=0)
    c4: Real = Field(ge=0)
    a: Real = Field(gt=1, lt=2, description="1 < a < 2 keeps |lam|^(a-1) bounded at 0")


_OPTIONS = FunnelOptions()


class FunnelOptionsConfig(_Section):
    """Options of the funnel transform, each off unless the preset sets it (docs/controller-math.md
    section 9); a loop on the raw error ignores them."""

    free_start: bool = Field(
        _OPTIONS.free_start,
        description="open the funnel from the first error (roll, pitch: against the first attitude command), "
        "so every start is admitted",
    )
    saturation_widening: bool = Field(
        _OPTIONS.saturation_widening,
        description="widen the bound while the realised input differs from the commanded one",
    )
    recovery: bool = Field(
        _OPTIONS.recovery, description="re-open a bound the error has used up instead of ending the run"
    )
    margin: Real = Field(_OPTIONS.margin, gt=0, lt=1, description="share |e| / bound of a funnel opened from the error")
    saturation_rate: Real = Field(
        _OPTIONS.saturation_rate, gt=0, description="rate k of the widening's auxiliary system (1/s)"
    )
    recovery_share: Real = Field(
        _OPTIONS.recovery_share, gt=0, lt=1, description="share |e| / bound at which the funnel is re-opened"
    )
    width_decay: Real = Field(
        _OPTIONS.width_decay, gt=0, description="the width added at an opening decays at width_decay x kappa"
    )
    clip: Real = Field(
        _OPTIONS.clip,
        ge=0,
        lt=1,
        description="share |e| / bound beyond which the transform continues linearly, its gain held (0: off)",
    )

    @model_validator(mode="after")
    def _shares(self):
        if not self.recovery_share > self.margin:
            raise FieldError(
                ("recovery_share",),
                "must be above margin (a re-opened funnel would be used up at once)",
                self.recovery_share,
                f"margin = {_num(self.margin)} < recovery_share < 1",
            )
        return self


class IndiConfig(_Section):
    """The incremental (INDI) inner loop of the attitude loop (docs/lag-aware.md): off unless the preset
    or ``cutoff`` switches it on; a loop with it flies no observer (``observer_gain = 0``)."""

    cutoff: Real = Field(
        0.0,
        ge=0,
        description="cutoff wn of the second-order Butterworth low-pass on the rates and torques (rad/s); 0: off",
    )
    tau_m: Real = Field(0.0, ge=0, description="the believed first-order rotor lag of the actuator model (s)")
    delay: Count = Field(
        0, ge=0, le=N_INDI_DELAY, description="the believed delay of the actuator model (control periods)"
    )


class FirmwareConfig(_Section):
    """The vehicle firmware's loops that fly the attitude on the ``attitude`` and ``ctbr`` interfaces
    (``control/firmware.py``): gains in angular accelerations per unit error, each one left out derived
    from the rotor lag of the plant's vehicle preset (``firmware.default_gains``)."""

    attitude_gain: Real | None = Field(
        None, gt=0, description="k_att: body-rate setpoint per rad of attitude error (1/s)"
    )
    rate_gain: Real | None = Field(None, gt=0, description="k_rate: angular acceleration per rad/s of rate error (1/s)")
    rate_integral: Real | None = Field(None, ge=0, description="k_int: the rate error's integral gain (1/s^2)")

    def gains(self, vehicle: str) -> tuple:
        """(k_att, k_rate, k_int) on the vehicle preset ``vehicle``."""
        derived = default_gains(VEHICLES[vehicle]["rotors"]["tau_m"])  # type: ignore[index]
        given = (self.attitude_gain, self.rate_gain, self.rate_integral)
        return tuple(d if g is None else g for g, d in zip(given, derived))


LAW_RANGES = {law.name: {p.name: Field(**p.bounds) for p in law.parameters} for law in LAWS.pieces}
"""Admissible range of every reaching-law parameter, from the laws' registry records (``reaching.LAWS``)."""
LAW_PARAMS = {law.name: parameters_model(law) for law in LAWS.pieces}
"""One model per reaching law, validating its ``law_params``."""
REF_PARAMS = {ref.name: parameters_model(ref) for ref in REFERENCES.pieces}
"""One model per reference, validating its ``params``."""


class LoopConfig(_Section):
    """One loop: error transform, reaching law and its parameters, surface, funnels, observer gain."""

    transform: Literal[TRANSFORMS.names]  # type: ignore[valid-type, name-defined]
    law: Literal[LAWS.names]  # type: ignore[valid-type, name-defined]
    law_params: dict  # checked against the law's model in LAW_PARAMS
    surface: SurfaceConfig
    funnel: dict[str, FunnelConfig]
    observer_gain: Real = Field(ge=0, description="L of the observer; 0 switches it off")
    funnel_options: FunnelOptionsConfig = Field(default_factory=FunnelOptionsConfig)
    antiwindup: bool = Field(
        False,
        description="the reaching law's integral holds while it would push the command further beyond "
        "what the rotors, the tilt bound or the u_z floor let through (conditional integration)",
    )
    indi: IndiConfig = Field(
        default_factory=IndiConfig,
        description="the incremental (INDI) attitude loop, in the place of the observer (inner loop only)",
    )

    @model_validator(mode="after")
    def _law_params(self):
        params = LAW_PARAMS[self.law]  # one per law: tests/test_config_errors.py checks LAW_RANGES
        with _located(("law_params",), params):
            params.model_validate(self.law_params)
        return self

    @model_validator(mode="after")
    def _one_estimate(self):
        if self.indi.cutoff > 0 and self.observer_gain != 0:
            raise FieldError(
                ("observer_gain",),
                "must be 0 with indi (INDI estimates the disturbance itself: one, not both, per loop)",
                self.observer_gain,
                "0 while indi.cutoff > 0",
            )
        return self


class ControllerConfig(_Section):
    """A preset by name; ``outer`` and ``inner`` override any of its loop fields (merged key by key;
    changing a loop's ``law`` drops the preset's ``law_params``, so the new law's must be given)."""

    name: str = Field("ppstsmc", description="a preset (below)")
    filter_wn: Real = Field(COMMAND_FILTER_WN, gt=0, description="attitude command-filter bandwidth (rad/s)")
    uz_min: Real = Field(0.1, gt=0, description="floor on u_z at the thrust extraction (N)")
    tilt_max: Real = Field(
        1.2,
        gt=0,
        lt=math.pi / 2,
        description="bound on the commanded tilt acos(cos phi_d cos theta_d) (rad); "
        "a steeper command keeps its direction",
    )
    mixer: Literal[MIXERS] | None = Field(  # type: ignore[valid-type]
        None,
        description="rotor thrusts beyond the belief's range: 'clip' each rotor alone, or 'prioritised' "
        "(roll and pitch first, collective thrust second, yaw last); defaults to the vehicle's",
    )
    interface: Literal[INTERFACES] = Field(  # type: ignore[valid-type]
        "rotors",
        description="what the vehicle is handed: 'rotors' (thrusts from the preset's inner loop), 'attitude' "
        "(collective thrust + attitude) or 'ctbr' (collective thrust + body rates), the firmware's loops "
        "(below) flying the attitude",
    )
    firmware: FirmwareConfig = Field(default_factory=FirmwareConfig)
    outer: dict = Field(default_factory=dict)
    inner: dict = Field(default_factory=dict)

    @field_validator("name", mode="before")
    @classmethod
    def _known(cls, v):
        v = preset_name(v)
        if v not in PRESETS:
            raise _unknown((), list(PRESETS), "controller", v)
        return v

    @model_validator(mode="after")
    def _loops(self):
        if self.design().code != CASCADE and self.interface != "rotors":
            raise FieldError(
                ("interface",),
                f"must be 'rotors' for controller {self.name} (it has no outer loop to hand on)",
                self.interface,
                "rotors",
            )
        return self

    def design(self) -> Design:
        base = design(self.name)
        if not self.outer and not self.inner:  # the merge would rebuild the preset's own (tests/test_config.py)
            return base
        return merged(base, self.outer, self.inner)

    def array(self, vehicle: str) -> np.ndarray:
        """The loop settings (layout C_*) on the plant's ``vehicle`` (its mixer unless one is given)."""
        c = np.zeros(N_CTRL)
        c[C_FILTER_WN], c[C_UZ_MIN], c[C_TILT_MAX] = self.filter_wn, self.uz_min, self.tilt_max
        c[C_MIXER] = MIXERS.index(self.mixer or default_mixer(vehicle))
        c[C_INTERFACE] = INTERFACES.index(self.interface)
        c[C_FIRMWARE : C_FIRMWARE + 3] = self.firmware.gains(vehicle)
        return c


def merged(base: Design, outer: dict, inner: dict) -> Design:
    """The design ``base`` with the loop overrides ``outer`` and ``inner`` (a ``[controller.outer]`` and
    ``[controller.inner]`` table) merged in and validated."""
    build = _loop if base.code == CASCADE else _own_loop
    loops = (
        build(base.outer, outer, ("x", "y", "z"), "outer"),
        build(base.inner, inner, ("phi", "theta", "psi"), "inner"),
    )
    try:
        return replace(base, outer=loops[0], inner=loops[1])
    except ValueError as exc:  # the loops do not fit the preset's structure
        raise FieldError((), str(exc)) from None


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _loop_dict(base, override: dict, channels, where: str) -> dict:
    """The preset loop as a dict of the configuration's names (its funnels by channel), its overrides'
    funnel channels checked."""
    funnels = override.get("funnel")
    for key in funnels if isinstance(funnels, dict) else ():
        if key not in channels:
            raise _unknown((where, "funnel", key), channels, "channel of this loop")
    d = asdict(base)
    d["funnel"] = dict(zip(channels, d.pop("funnels")))
    return d


_OWN_LOOP_MODELS: dict = {}


def _own_loop_model(kind: type) -> type[_Section]:
    """The configuration model of a loop record of another compiled controller than the cascade (a
    dataclass of positive numbers and its funnels, such as lqr.Translation), made once per record."""
    if kind not in _OWN_LOOP_MODELS:
        fields: dict[str, Any] = {f.name: (Real, Field(gt=0)) for f in dataclasses.fields(kind) if f.name != "funnels"}
        fields["funnel"] = (dict[str, FunnelConfig], ...)
        _OWN_LOOP_MODELS[kind] = create_model(f"{kind.__name__}Config", __base__=_Section, **fields)
    return _OWN_LOOP_MODELS[kind]


def _own_loop(base, override: dict, channels, where: str):
    """The preset loop of another compiled controller than the cascade with the user's overrides merged
    in and validated."""
    model = _own_loop_model(type(base))
    with _located((where,), model):
        merged = model.model_validate(_merge(_loop_dict(base, override, channels, where), override))
    values = merged.model_dump()
    rows = values.pop("funnel")
    funnels = tuple(Funnel(**rows[c]) for c in channels)
    return type(base)(**values, funnels=funnels)


def _loop(base: Loop, override: dict, channels, where: str) -> Loop:
    """The preset loop with the user's overrides merged in and validated."""
    d = _loop_dict(base, override, channels, where)
    if override.get("law", base.law) != base.law:
        d["law_params"] = {}
    with _located((where,), LoopConfig):
        merged = LoopConfig.model_validate(_merge(d, override))
    return Loop(
        transform=merged.transform,
        law=merged.law,
        law_params=dict(merged.law_params),
        surface=Surface(**merged.surface.model_dump()),
        funnels=tuple(Funnel(**merged.funnel[c].model_dump()) for c in channels),
        observer_gain=merged.observer_gain,
        funnel_options=FunnelOptions(**merged.funnel_options.model_dump()),
        antiwindup=merged.antiwindup,
        indi=Indi(**merged.indi.model_dump()),
    )


class ReferenceConfig(_Section):
    """Reference trajectory by kind with its parameters (see quadtrack.scenario.references); a parameter left
    out takes its default in references.DEFAULTS (a circle of radius 0.5 m, a figure-eight of 1 m by
    0.5 m, both about the origin at 0.5 rad/s; positions and yaw 0)."""

    kind: Literal[REFERENCES.names] = "paper"  # type: ignore[valid-type, name-defined]
    params: dict[str, Real] = Field(default_factory=dict)

    @model_validator(mode="before")
    @classmethod
    def _defaults(cls, data):
        # filled in before validation, so that the saved configuration shows the parameters flown
        if not isinstance(data, dict) or not isinstance(data.get("params", {}), dict):
            return data
        kind = data.get("kind", cls.model_fields["kind"].default)
        if kind not in REFERENCES.names:
            return data
        return {**data, "params": {**REFERENCES.by_name(kind).defaults, **data.get("params", {})}}

    @model_validator(mode="after")
    def _params(self):
        names = REFERENCES.by_name(self.kind).names
        for key in self.params:
            if key not in names:
                raise _unknown(("params", key), names, f"parameter of reference {self.kind!r}")
        with _located(("params",), REF_PARAMS[self.kind]):
            REF_PARAMS[self.kind].model_validate(self.params)
        return self

    def array(self) -> np.ndarray:
        names = REFERENCES.by_name(self.kind).names
        r = np.zeros(L.N_REF)
        for i, name in enumerate(names):
            r[i] = self.params[name]
        return r


class InitialConfig(_Section):
    """Initial state: position (m), attitude phi, theta, psi (rad), velocity (m/s), Euler rates (rad/s),
    each inside the kernel's physical sanity limits."""

    position: Triple = Field((0.2, -0.2, 0.0), description="x, y, z (m)")
    attitude: Triple = Field((0.0, 0.0, 0.2), description="phi, theta, psi (rad)")
    velocity: Triple = Field((0.0, 0.0, 0.0), description="m/s")
    rates: Triple = Field((0.0, 0.0, 0.0), description="phi', theta', psi' (rad/s)")

    @model_validator(mode="after")
    def _sane(self):
        limits = {
            "position": (POSITION_LIMIT,) * 3,
            "attitude": (TILT_LIMIT, TILT_LIMIT, math.inf),
            "velocity": (VELOCITY_LIMIT,) * 3,
            "rates": (RATE_LIMIT,) * 3,
        }
        for name, bounds in limits.items():
            for i, (v, bound) in enumerate(zip(getattr(self, name), bounds)):
                if not abs(v) < bound:
                    raise FieldError((name, i), "beyond the physical sanity limit", v, f"|{name}[{i}]| < {_num(bound)}")
        return self

    def array(self) -> np.ndarray:
        return np.array([*self.position, *self.attitude, *self.velocity, *self.rates], dtype=float)


class SimulationConfig(_Section):
    """Control period dt (s; the plant takes ``substeps`` RK4 steps per period), duration (s), a whole
    number of periods, and one recorded sample every ``record_every`` control steps."""

    dt: Real = Field(
        1e-3,
        ge=DT_MIN,
        le=0.1,
        description="control period (s); at least 1e-6 s (1 MHz, beyond any "
        "flight controller), which also keeps duration / dt a countable number of steps",
    )
    duration: Real = Field(20.0, gt=0, le=3600.0, description="s, a whole number of periods")
    substeps: Count = Field(1, ge=1, le=100, description="RK4 plant steps per control period")
    record_every: Count = Field(1, ge=1, description="control steps per recorded sample")

    @model_validator(mode="after")
    def _steps(self):
        if self.dt > self.duration:
            raise FieldError(("dt",), "longer than the run", self.dt, f"dt <= duration = {_num(self.duration)}")
        n = self.duration / self.dt
        if abs(n - round(n)) > 1e-6:
            raise FieldError(
                ("duration",),
                "not a whole number of control periods",
                self.duration,
                f"a multiple of dt = {_num(self.dt)}, e.g. {_num(round(n) * self.dt)}",
            )
        if round(n) * self.substeps > MAX_PLANT_STEPS:
            raise FieldError(
                ("dt",),
                "too many plant steps",
                self.dt,
                f"duration / dt x substeps <= {MAX_PLANT_STEPS:.0e}, "
                f"so dt >= {_num(self.duration * self.substeps / MAX_PLANT_STEPS)}",
            )
        if self.record_every > round(n):
            raise FieldError(
                ("record_every",),
                "longer than the run",
                self.record_every,
                f"1 <= record_every <= duration / dt = {round(n)}",
            )
        return self

    def settings(self) -> SimSettings:
        return SimSettings(dt=self.dt, duration=self.duration, n_sub=self.substeps, record_every=self.record_every)


class Config(_Section):
    """One configured run."""

    plant: by_kind(PlantConfig, PLANT_SECTIONS, "paper") = Field(  # type: ignore[valid-type]
        default_factory=lambda: PaperPlantConfig.model_validate({})
    )
    model: ModelConfig = Field(default_factory=ModelConfig)
    controller: ControllerConfig = Field(default_factory=ControllerConfig)
    reference: ReferenceConfig = Field(default_factory=ReferenceConfig)
    disturbance: by_kind(DisturbanceConfig, DISTURBANCE_SECTIONS, "none") = Field(  # type: ignore[valid-type]
        default_factory=lambda: DISTURBANCE_SECTIONS["none"]()
    )
    initial: InitialConfig = Field(default_factory=InitialConfig)
    simulation: SimulationConfig = Field(default_factory=SimulationConfig)

    @model_validator(mode="before")
    @classmethod
    def _renamed(cls, data):
        return renamed(data)

    @model_validator(mode="after")
    def _consistent(self):
        with _located(("model",), PaperPlantConfig):
            self.model.resolve(self.plant)
        check_rates(self.controller, self.simulation.dt)
        check_initial_funnel(build_spec(self))
        return self


def with_overrides(config: Config, **sections) -> Config:
    """A copy with whole sections replaced by dicts (validated again)."""
    data = config.model_dump()
    data.update(sections)
    return Config(**data)
