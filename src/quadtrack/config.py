"""Validated configuration of one run, read from TOML; every field defaults to the seed.

Sections: ``[plant]`` (the truth), ``[model]`` (the controller's belief; a key left out takes the
plant's value, so model mismatch is one line), ``[controller]`` (a preset by name, with any gain
overridden), ``[reference]``, ``[disturbance]``, ``[initial]`` and ``[simulation]``.
``build_spec(config)`` turns it into the kernel's ``RunSpec``.

Every field is checked against its admissible range, and numbers must be finite numbers (not strings,
booleans, NaN or infinities; TOML has ``nan`` and ``inf`` literals). A refused configuration raises
pydantic's ``ValidationError``; ``explain`` turns it into one line naming the field (dotted path), the
value and the range: ``<field>: <problem> (got <value>; allowed <range>)``. An unknown key is refused
with the closest valid name suggested, at every level, the controller overrides included.
"""

import difflib
import math
import tomllib
from contextlib import contextmanager
from dataclasses import asdict, replace
from pathlib import Path
from typing import Annotated, Literal, Optional, Union, get_args, get_origin

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, create_model, field_validator, model_validator

from . import layout as L
from .control.design import Design, Funnel, Loop, Surface
from .control.funnel import TRANSFORM_NAMES
from .control.presets import COMMAND_FILTER_WN, PRESETS, design
from .control.reaching import REACHING_NAMES
from .references import DEFAULTS as REF_DEFAULTS
from .references import PARAMETERS as REF_PARAMETERS
from .references import REFERENCE_NAMES
from .simulation.kernel import POSITION_LIMIT, RATE_LIMIT, TILT_LIMIT, VELOCITY_LIMIT, Structure, reference_at
from .simulation.run import RunSpec, SimSettings

Real = Annotated[float, Field(strict=True)]
"""A number: an integer or a float, never a string or a boolean (and finite, see ``_Section``)."""
Count = Annotated[int, Field(strict=True)]
"""A whole number, never a float, a string or a boolean."""

MAX_PLANT_STEPS = 10**8
"""Most plant steps (duration / dt x substeps) a run may take, about two minutes of compute."""
OBSERVER_STEP_LIMIT = 1.0
"""The observer z' = -L z + ... is stepped by Euler: L dt < 1 keeps its discrete pole 1 - L dt positive."""
FILTER_STEP_LIMIT = 0.5
"""The command filter is stepped by semi-implicit Euler: its discrete poles have product 1 - 2 wn dt,
so wn dt < 0.5 keeps both positive (no ringing at the control rate, like the continuous filter)."""

_NO_VALUE = object()


class FieldError(ValueError):
    """A refused value: ``path`` (below the model that raises it), the problem, the value and the
    admissible range. pydantic keeps it as the cause of its error, so ``explain`` can locate it fully."""

    def __init__(self, path, problem: str, value=_NO_VALUE, allowed: str | None = None):
        self.path, self.problem, self.value, self.allowed = tuple(path), problem, value, allowed
        super().__init__(self.line())

    def at(self, prefix) -> "FieldError":
        """The same error, located below ``prefix``."""
        return FieldError(tuple(prefix) + self.path, self.problem, self.value, self.allowed)

    def line(self) -> str:
        notes = [f"got {_show(self.value)}"] if self.value is not _NO_VALUE else []
        notes += [f"allowed {self.allowed}"] if self.allowed else []
        where = _dotted(self.path)
        text = f"{where}: {self.problem}" if where else self.problem
        return f"{text} ({'; '.join(notes)})" if notes else text


class ConfigFileError(Exception):
    """A configuration file that cannot be read as TOML (missing, a folder, unreadable, not UTF-8, ...)."""


def _dotted(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _show(value) -> str:
    if isinstance(value, dict):
        return "a table"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _num(v) -> str:
    return f"{v:.6g}"


def closest(name, choices) -> str | None:
    """The one of ``choices`` closest to ``name``, or None; case is ignored, so ``PID`` finds ``pid``."""
    by_lower = {str(c).lower(): str(c) for c in choices}
    close = difflib.get_close_matches(str(name).lower(), list(by_lower), n=1)
    return by_lower[close[0]] if close else None


def _unknown(path, choices, what="key", given=_NO_VALUE) -> FieldError:
    """Refuse an unknown name (``given``, else the last element of ``path``), suggesting the closest
    of ``choices``."""
    close = closest(path[-1] if given is _NO_VALUE else given, choices)
    hint = f"; did you mean {close!r}?" if close else ""
    return FieldError(path, f"unknown {what}{hint}", given, ", ".join(map(str, choices)) or "none")


@contextmanager
def _located(prefix, model):
    """Re-raise a ValidationError of ``model`` met inside a validator as a FieldError below ``prefix``."""
    try:
        yield
    except ValidationError as exc:
        raise field_error(exc.errors()[0], model).at(prefix) from None


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)


class PlantConfig(_Section):
    """Physical parameters (seed values). Rotor limits: none unless given; rotor_max alone also sets
    rotor_min = 0."""

    mass: Real = Field(2.0, gt=0, description="kg")
    gravity: Real = Field(9.8, gt=0, description="m/s^2")
    ix: Real = Field(0.0021, gt=0, description="moment of inertia about the body x axis (kg m^2)")
    iy: Real = Field(0.0021, gt=0, description="about the body y axis (kg m^2)")
    iz: Real = Field(0.0036, gt=0, description="about the body z axis (kg m^2)")
    arm: Real = Field(0.2, gt=0, description="L, rotor to centre of mass (m)")
    yaw_coefficient: Optional[Real] = Field(None, gt=0, description="coefficient of the allocation's yaw row "
                                            "U4 = k (F4 + F2 - F1 - F3) (m); defaults to arm, as in the seed")
    rotor_min: Optional[Real] = Field(None, description="rotor thrust floor (N); 0 when only rotor_max is given "
                                      "(rotors cannot push), else unbounded unless given")
    rotor_max: Optional[Real] = Field(None, gt=0, description="rotor thrust ceiling (N); unbounded unless given")

    @model_validator(mode="before")
    @classmethod
    def _rotor_floor(cls, data):
        # filled in before validation, so that the saved configuration shows the floor that was flown
        if isinstance(data, dict) and data.get("rotor_max") is not None and data.get("rotor_min") is None:
            data = {**data, "rotor_min": 0.0}
        return data

    @model_validator(mode="after")
    def _limits(self):
        if self.rotor_min is not None and self.rotor_max is not None and self.rotor_min >= self.rotor_max:
            raise FieldError(("rotor_min",), "must be below rotor_max", self.rotor_min,
                             f"rotor_min < rotor_max = {_num(self.rotor_max)}")
        return self

    def array(self) -> np.ndarray:
        p = np.zeros(L.N_PLANT)
        p[L.P_MASS], p[L.P_GRAV], p[L.P_IX], p[L.P_IY], p[L.P_IZ] = self.mass, self.gravity, self.ix, self.iy, self.iz
        p[L.P_ARM] = self.arm
        p[L.P_KYAW] = self.arm if self.yaw_coefficient is None else self.yaw_coefficient
        p[L.P_FMIN] = -math.inf if self.rotor_min is None else self.rotor_min
        p[L.P_FMAX] = math.inf if self.rotor_max is None else self.rotor_max
        return p


class ModelConfig(_Section):
    """The controller's belief about the plant; a field left out takes the plant's value (and the
    resolved limits follow the plant's rule: rotor_max alone sets rotor_min = 0)."""

    mass: Optional[Real] = Field(None, gt=0)
    gravity: Optional[Real] = Field(None, gt=0)
    ix: Optional[Real] = Field(None, gt=0)
    iy: Optional[Real] = Field(None, gt=0)
    iz: Optional[Real] = Field(None, gt=0)
    arm: Optional[Real] = Field(None, gt=0)
    yaw_coefficient: Optional[Real] = Field(None, gt=0)
    rotor_min: Optional[Real] = Field(None, description="defaults to the plant's, or to 0 when only a rotor_max "
                                      "is given")
    rotor_max: Optional[Real] = Field(None, gt=0)

    def resolve(self, plant: PlantConfig) -> PlantConfig:
        values = plant.model_dump()
        values.update({k: v for k, v in self.model_dump().items() if v is not None})
        return PlantConfig(**values)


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
            raise FieldError(("rho0",), "must be greater than rhoinf", self.rho0,
                             f"rho0 > rhoinf = {_num(self.rhoinf)}")
        return self


class SurfaceConfig(_Section):
    """s = lam' + [1 + c1 ln(c2 cosh lam)] [c3 lam + c4 sig^a(lam)] (controller-math section 4)."""

    c1: Real = Field(ge=0)
    c2: Real = Field(ge=1, description="c2 >= 1 keeps the gain 1 + c1 ln(c2 cosh lam) >= 1")
    c3: Real = Field(gt=0)
    c4: Real = Field(ge=0)
    a: Real = Field(gt=1, lt=2, description="1 < a < 2 keeps |lam|^(a-1) bounded at 0")


LAW_RANGES = {
    "exp_super_twisting": {"k": Field(gt=0), "kp1": Field(gt=0), "kp2": Field(gt=0), "beta": Field(ge=0)},
    "eerl": {"k": Field(gt=0), "delta0": Field(gt=0, lt=1), "alpha": Field(gt=0), "p": Field(gt=0),
             "e_floor": Field(gt=0)},
    "ifpprl": {"k1": Field(gt=0), "k2": Field(gt=0), "k3": Field(ge=0), "a1": Field(gt=0, lt=1),
               "a2": Field(gt=1)},
    "pi": {"kp": Field(gt=0), "ki": Field(ge=0)},
    "pd": {"k": Field(gt=0)},
}
"""Admissible range of every reaching-law parameter (names as reaching.PARAMETERS): gains positive
(beta = 0, k3 = 0 and ki = 0 switch a term off); EERL's 0 < delta0 < 1 (Mozayan et al.); the fixed-time
law's exponents 0 < a1 < 1 < a2."""

LAW_PARAMS = {
    law: create_model(f"{law}_params", __base__=_Section, **{p: (Real, f) for p, f in ranges.items()})
    for law, ranges in LAW_RANGES.items()
}
"""One model per reaching law, validating its ``law_params``."""


class LoopConfig(_Section):
    """One loop: error transform, reaching law and its parameters, surface, funnels, observer gain."""

    transform: Literal[TRANSFORM_NAMES]  # type: ignore[valid-type]
    law: Literal[REACHING_NAMES]  # type: ignore[valid-type]
    law_params: dict  # checked against the law's model in LAW_PARAMS
    surface: SurfaceConfig
    funnel: dict[str, FunnelConfig]
    observer_gain: Real = Field(ge=0, description="L of the observer; 0 switches it off")

    @model_validator(mode="after")
    def _law_params(self):
        params = LAW_PARAMS[self.law]  # one per law: tests/test_config_errors.py checks LAW_RANGES
        with _located(("law_params",), params):
            params.model_validate(self.law_params)
        return self


class ControllerConfig(_Section):
    """A preset by name; ``outer`` and ``inner`` override any of its loop fields (merged key by key;
    changing a loop's ``law`` drops the preset's ``law_params``, so the new law's must be given)."""

    name: str = Field("ppstsmc", description="a preset (below)")
    filter_wn: Real = Field(COMMAND_FILTER_WN, gt=0, description="attitude command-filter bandwidth (rad/s)")
    uz_min: Real = Field(0.1, gt=0, description="floor on u_z at the thrust extraction (N)")
    tilt_max: Real = Field(1.2, gt=0, lt=math.pi / 2,
                           description="bound on the commanded tilt acos(cos phi_d cos theta_d) (rad); "
                                       "a steeper command keeps its direction")
    outer: dict = Field(default_factory=dict)
    inner: dict = Field(default_factory=dict)

    @field_validator("name")
    @classmethod
    def _known(cls, v):
        if v not in PRESETS:
            raise _unknown((), list(PRESETS), "controller", v)
        return v

    @model_validator(mode="after")
    def _loops(self):
        self.design()
        return self

    def design(self) -> Design:
        base = design(self.name)
        outer = _loop(base.outer, self.outer, ("x", "y", "z"), "outer")
        inner = _loop(base.inner, self.inner, ("phi", "theta", "psi"), "inner")
        try:
            return replace(base, outer=outer, inner=inner)
        except ValueError as exc:  # the loops do not fit the preset's structure
            raise FieldError((), str(exc)) from None

    def array(self) -> np.ndarray:
        c = np.zeros(L.N_CTRL)
        c[L.C_FILTER_WN], c[L.C_UZ_MIN], c[L.C_TILT_MAX] = self.filter_wn, self.uz_min, self.tilt_max
        return c


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _loop(base: Loop, override: dict, channels, where: str) -> Loop:
    """The preset loop with the user's overrides merged in and validated."""
    funnels = override.get("funnel")
    for key in funnels if isinstance(funnels, dict) else ():
        if key not in channels:
            raise _unknown((where, "funnel", key), channels, "channel of this loop")
    d = asdict(base)
    d["funnel"] = dict(zip(channels, d.pop("funnels")))
    if override.get("law", base.law) != base.law:
        d["law_params"] = {}
    with _located((where,), LoopConfig):
        merged = LoopConfig.model_validate(_merge(d, override))
    return Loop(
        transform=merged.transform, law=merged.law, law_params=dict(merged.law_params),
        surface=Surface(**merged.surface.model_dump()),
        funnels=tuple(Funnel(**merged.funnel[c].model_dump()) for c in channels),
        observer_gain=merged.observer_gain,
    )


class ReferenceConfig(_Section):
    """Reference trajectory by kind with its parameters (see quadtrack.references); a parameter left
    out takes its default in references.DEFAULTS (a circle of radius 0.5 m, a figure-eight of 1 m by
    0.5 m, both about the origin at 0.5 rad/s; positions and yaw 0)."""

    kind: Literal[REFERENCE_NAMES] = "seed"  # type: ignore[valid-type]
    params: dict[str, Real] = Field(default_factory=dict)

    @model_validator(mode="before")
    @classmethod
    def _defaults(cls, data):
        # filled in before validation, so that the saved configuration shows the parameters flown
        if not isinstance(data, dict) or not isinstance(data.get("params", {}), dict):
            return data
        kind = data.get("kind", cls.model_fields["kind"].default)
        if kind not in REFERENCE_NAMES:
            return data
        return {**data, "params": {**REF_DEFAULTS[REFERENCE_NAMES.index(kind)], **data.get("params", {})}}

    @model_validator(mode="after")
    def _params(self):
        names = REF_PARAMETERS[REFERENCE_NAMES.index(self.kind)]
        for key in self.params:
            if key not in names:
                raise _unknown(("params", key), names, f"parameter of reference {self.kind!r}")
        return self

    def array(self) -> np.ndarray:
        names = REF_PARAMETERS[REFERENCE_NAMES.index(self.kind)]
        r = np.zeros(L.N_REF)
        for i, name in enumerate(names):
            r[i] = self.params[name]
        return r


class DisturbanceConfig(_Section):
    """Additive channel disturbances: d_i = [a sin(w t + phase) + b cos(w t + phase) exp(-decay t) + offset],
    from t_on, on the listed channels. ``kind = "seed"`` is the seed's sin t + 0.5 cos t exp(-0.001 t);
    ``"none"`` is zero; ``"harmonic"`` takes the fields as given."""

    kind: Literal["none", "seed", "harmonic"] = "none"
    channels: list[Literal[L.CHANNELS]] = Field(default_factory=lambda: list(L.CHANNELS),  # type: ignore[valid-type]
                                                description="the channels it acts on")
    a: Real = Field(0.0, description="m/s^2 on x, y, z; rad/s^2 on phi, theta, psi (as b and offset)")
    b: Real = 0.0
    omega: Real = Field(0.0, ge=0, description="rad/s")
    phase: Real = Field(0.0, description="rad")
    decay: Real = Field(0.0, ge=0, description="1/s")
    offset: Real = 0.0
    t_on: Real = Field(0.0, ge=0, description="s")

    @model_validator(mode="after")
    def _used(self):
        if self.kind != "harmonic":
            for name in ("a", "b", "omega", "phase", "decay", "offset", "t_on"):
                if getattr(self, name) != DisturbanceConfig.model_fields[name].default:
                    raise FieldError((name,), f"is not used by kind = {self.kind!r}", getattr(self, name),
                                     "only with kind = 'harmonic'")
        return self

    def array(self) -> np.ndarray:
        d = np.zeros((6, L.N_DIST))
        if self.kind == "none":
            return d
        row = [self.a, self.b, self.omega, self.phase, self.decay, self.offset, self.t_on]
        if self.kind == "seed":
            row = [1.0, 0.5, 1.0, 0.0, 0.001, 0.0, 0.0]
        for c in self.channels:
            d[L.CHANNELS.index(c)] = row
        return d


Triple = tuple[Real, Real, Real]


class InitialConfig(_Section):
    """Initial state: position (m), attitude phi, theta, psi (rad), velocity (m/s), Euler rates (rad/s),
    each inside the kernel's physical sanity limits."""

    position: Triple = Field((0.2, -0.2, 0.0), description="x, y, z (m)")
    attitude: Triple = Field((0.0, 0.0, 0.2), description="phi, theta, psi (rad)")
    velocity: Triple = Field((0.0, 0.0, 0.0), description="m/s")
    rates: Triple = Field((0.0, 0.0, 0.0), description="phi', theta', psi' (rad/s)")

    @model_validator(mode="after")
    def _sane(self):
        limits = {"position": (POSITION_LIMIT,) * 3, "attitude": (TILT_LIMIT, TILT_LIMIT, math.inf),
                  "velocity": (VELOCITY_LIMIT,) * 3, "rates": (RATE_LIMIT,) * 3}
        for name, bounds in limits.items():
            for i, (v, bound) in enumerate(zip(getattr(self, name), bounds)):
                if not abs(v) < bound:
                    raise FieldError((name, i), "beyond the physical sanity limit", v,
                                     f"|{name}[{i}]| < {_num(bound)}")
        return self

    def array(self) -> np.ndarray:
        return np.array([*self.position, *self.attitude, *self.velocity, *self.rates], dtype=float)


class SimulationConfig(_Section):
    """Control period dt (s; the plant takes ``substeps`` RK4 steps per period), duration (s), a whole
    number of periods, and one recorded sample every ``record_every`` control steps."""

    dt: Real = Field(1e-3, gt=0, le=0.1, description="control period (s)")
    duration: Real = Field(20.0, gt=0, le=3600.0, description="s, a whole number of periods")
    substeps: Count = Field(1, ge=1, le=100, description="RK4 plant steps per control period")
    record_every: Count = Field(1, ge=1, description="control steps per recorded sample")

    @model_validator(mode="after")
    def _steps(self):
        if self.dt > self.duration:
            raise FieldError(("dt",), "longer than the run", self.dt, f"dt <= duration = {_num(self.duration)}")
        n = self.duration / self.dt
        if abs(n - round(n)) > 1e-6:
            raise FieldError(("duration",), "not a whole number of control periods", self.duration,
                             f"a multiple of dt = {_num(self.dt)}, e.g. {_num(round(n) * self.dt)}")
        if round(n) * self.substeps > MAX_PLANT_STEPS:
            raise FieldError(("dt",), "too many plant steps", self.dt,
                             f"duration / dt x substeps <= {MAX_PLANT_STEPS:.0e}, "
                             f"so dt >= {_num(self.duration * self.substeps / MAX_PLANT_STEPS)}")
        if self.record_every > round(n):
            raise FieldError(("record_every",), "longer than the run", self.record_every,
                             f"1 <= record_every <= duration / dt = {round(n)}")
        return self

    def settings(self) -> SimSettings:
        return SimSettings(dt=self.dt, duration=self.duration, n_sub=self.substeps, record_every=self.record_every)


class Config(_Section):
    """One configured run."""

    plant: PlantConfig = Field(default_factory=PlantConfig)
    model: ModelConfig = Field(default_factory=ModelConfig)
    controller: ControllerConfig = Field(default_factory=ControllerConfig)
    reference: ReferenceConfig = Field(default_factory=ReferenceConfig)
    disturbance: DisturbanceConfig = Field(default_factory=DisturbanceConfig)
    initial: InitialConfig = Field(default_factory=InitialConfig)
    simulation: SimulationConfig = Field(default_factory=SimulationConfig)

    @model_validator(mode="after")
    def _consistent(self):
        with _located(("model",), PlantConfig):
            self.model.resolve(self.plant)
        check_rates(self.controller, self.simulation.dt)
        check_initial_funnel(build_spec(self))
        return self


def check_rates(controller: ControllerConfig, dt: float) -> None:
    """Refuse controller states that the control period dt cannot step stably by Euler: the observer
    needs L dt < 1, the command filter wn dt < 0.5 (``OBSERVER_STEP_LIMIT``, ``FILTER_STEP_LIMIT``)."""
    d = controller.design()
    for where, loop in (("outer", d.outer), ("inner", d.inner)):
        if not loop.observer_gain * dt < OBSERVER_STEP_LIMIT:
            raise FieldError(("controller", where, "observer_gain"), "too large for the control period",
                             loop.observer_gain, f"L dt < {_num(OBSERVER_STEP_LIMIT)}, so L < "
                             f"{_num(OBSERVER_STEP_LIMIT / dt)} at dt = {_num(dt)}")
    if not controller.filter_wn * dt < FILTER_STEP_LIMIT:
        raise FieldError(("controller", "filter_wn"), "too large for the control period", controller.filter_wn,
                         f"wn dt < {_num(FILTER_STEP_LIMIT)}, so filter_wn < {_num(FILTER_STEP_LIMIT / dt)} "
                         f"at dt = {_num(dt)}")


def build_spec(config: Config) -> RunSpec:
    """The kernel's view of a configuration."""
    d = config.controller.design()
    structure = Structure(**d.codes(), reference=REFERENCE_NAMES.index(config.reference.kind), disturbance=0)
    return RunSpec(
        structure=structure, plant=config.plant.array(), model=config.model.resolve(config.plant).array(),
        gains=d.gain_rows(), ctrl=config.controller.array(), ref=config.reference.array(),
        dist=config.disturbance.array(), x0=config.initial.array(),
    )


def shared_settings(configs) -> SimSettings:
    """The simulation settings every configuration of ``configs`` shares (one compiled batch runs them
    all with one step and duration); ValueError when they differ."""
    configs = list(configs)
    if len({tuple(c.simulation.model_dump().items()) for c in configs}) != 1:
        raise ValueError("all runs of a study must share the [simulation] settings")
    return configs[0].simulation.settings()


def check_initial_funnel(spec: RunSpec) -> None:
    """Refuse a start outside a funnel: -delta+ rho0 < e(0) < delta- rho0 on x, y, z and psi
    (phi and theta start on their command by construction of the command filter)."""
    r = np.zeros((4, 3))
    reference_at(spec.structure.reference, 0.0, spec.ref, r)
    for c, row in zip((0, 1, 2, 5), (0, 1, 2, 3)):
        g = spec.gains[c]
        x0, x_d = spec.x0[c], r[row, 0]
        lo, hi = -g[L.G_DPLUS] * g[L.G_RHO0], g[L.G_DMINUS] * g[L.G_RHO0]
        if not lo < x0 - x_d < hi:
            name = L.CHANNELS[c]
            field = ("initial", "position", c) if c < 3 else ("initial", "attitude", 2)
            loop = "outer" if c < 3 else "inner"
            raise FieldError(field, f"initial error on {name} outside its funnel at t = 0", float(x0),
                             f"{_num(x_d + lo)} < {name}(0) < {_num(x_d + hi)}, i.e. -delta_plus rho0 < "
                             f"{name}(0) - {name}_d(0) < delta_minus rho0 of controller.{loop}.funnel.{name}")


# --- one-line explanations of a refused configuration -------------------------------------------

_PROBLEMS = {
    "greater_than": "out of range", "greater_than_equal": "out of range", "less_than": "out of range",
    "less_than_equal": "out of range", "finite_number": "not a finite number", "float_type": "not a number",
    "float_parsing": "not a number", "int_type": "not a whole number", "int_parsing": "not a whole number",
    "int_from_float": "not a whole number", "missing": "missing", "model_type": "not a table",
    "dict_type": "not a table", "model_attributes_type": "not a table", "list_type": "not an array",
    "tuple_type": "not an array", "too_long": "wrong number of elements",
    "too_short": "wrong number of elements", "string_type": "not a string", "literal_error": "unknown choice",
}


def explain(exc: ValidationError) -> str:
    """The one-line message of a refused configuration (its first error)."""
    return field_error(exc.errors()[0], _model_named(exc.title)).line()


def field_error(err: dict, model=None) -> FieldError:
    """A pydantic error entry as a FieldError; ``model`` (the validated class, if known) gives the
    field's full admissible range and the valid names of an unknown key."""
    loc, kind, ctx = tuple(err["loc"]), err["type"], err.get("ctx") or {}
    value = err.get("input", _NO_VALUE)
    if kind in ("value_error", "assertion_error"):
        cause = ctx.get("error")
        if isinstance(cause, FieldError):
            return cause.at(loc)
        return FieldError(loc, err["msg"].removeprefix("Value error, "))
    if kind == "extra_forbidden":
        parent, _ = _field_at(model, loc[:-1])
        names = list(parent.model_fields) if _is_model(parent) else []
        return _unknown(loc, names)
    ann, info = _field_at(model, loc)
    if kind == "literal_error":
        choices = list(get_args(ann)) if get_origin(ann) is Literal else []
        return _unknown(loc, choices, "choice", value)
    if kind == "missing" and loc and isinstance(loc[-1], int):  # an array too short
        parent, _ = _field_at(model, loc[:-1])
        return FieldError(loc[:-1], "wrong number of elements", value, _allowed("too_short", parent, None, "", ctx))
    if kind == "missing":
        value = _NO_VALUE
    name = str(loc[-1]) if loc and not isinstance(loc[-1], int) else _dotted(loc[-2:]) if loc else "value"
    return FieldError(loc, _PROBLEMS.get(kind, err["msg"].lower()), value, _allowed(kind, ann, info, name, ctx))


def _allowed(kind, ann, info, name, ctx) -> str | None:
    bounds = {}
    for meta in info.metadata if info is not None else ():
        for key in ("gt", "ge", "lt", "le"):
            if getattr(meta, key, None) is not None:
                bounds[key] = getattr(meta, key)
    if not bounds:
        bounds = {k: ctx[k] for k in ("gt", "ge", "lt", "le") if k in ctx}
    low = ("<", bounds["gt"]) if "gt" in bounds else ("<=", bounds["ge"]) if "ge" in bounds else None
    high = ("<", bounds["lt"]) if "lt" in bounds else ("<=", bounds["le"]) if "le" in bounds else None
    if low and high:
        return f"{_num(low[1])} {low[0]} {name} {high[0]} {_num(high[1])}"
    if low:
        return f"{name} {low[0].replace('<', '>')} {_num(low[1])}"
    if high:
        return f"{name} {high[0]} {_num(high[1])}"
    if kind in ("too_long", "too_short", "tuple_type") and get_origin(ann) is tuple:
        return f"{len(get_args(ann))} numbers"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return "a table of keys"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return "an integer"
    if kind in ("finite_number", "float_type", "float_parsing"):
        return "a finite number"
    return None


def _strip(ann):
    """Optional[X] and Annotated[X, ...] -> X."""
    while True:
        origin = get_origin(ann)
        if origin is Annotated:
            ann = get_args(ann)[0]
        elif origin is Union:
            args = [a for a in get_args(ann) if a is not type(None)]
            if len(args) != 1:
                return ann
            ann = args[0]
        else:
            return ann


def _is_model(ann) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def _field_at(model, loc):
    """(annotation, FieldInfo) of the field at ``loc`` below ``model``; (None, None) if not found."""
    ann, info = model, None
    for part in loc:
        ann = _strip(ann)
        origin, args = get_origin(ann), get_args(ann)
        if _is_model(ann) and part in ann.model_fields:
            info = ann.model_fields[part]
            ann = info.annotation
        elif origin is dict:
            ann, info = args[1], None
        elif origin in (list, tuple) and isinstance(part, int) and args:
            ann, info = (args[part] if origin is tuple and part < len(args) else args[0]), None
        else:
            return None, None
    return _strip(ann), info


def _model_named(title: str):
    """Our model class called ``title`` (a ValidationError knows only the name)."""
    todo, seen = [_Section], {}
    while todo:
        cls = todo.pop()
        seen[cls.__name__] = cls
        todo.extend(cls.__subclasses__())
    return seen.get(title)


# --- reading a file ------------------------------------------------------------------------------

MAX_FILE_BYTES = 1 << 20
"""Largest configuration file read (1 MiB); anything bigger is not a configuration."""


def load(path) -> Config:
    """Read and validate a TOML configuration file (ConfigFileError if it cannot be read as TOML)."""
    return Config.model_validate(read(path))


def read(path) -> dict:
    """The tables of a TOML configuration file, not yet validated (ConfigFileError if it cannot be
    read as TOML); commands whose files carry more sections than ``Config`` take theirs out first."""
    path = Path(path)
    try:
        if path.is_dir():
            raise ConfigFileError(f"{path}: is a folder, not a configuration file")
        if path.exists() and not path.is_file():
            raise ConfigFileError(f"{path}: not a regular file")
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
        if len(raw) > MAX_FILE_BYTES:
            raise ConfigFileError(f"{path}: too large for a configuration file (more than {MAX_FILE_BYTES} bytes)")
        data = tomllib.loads(raw.decode("utf-8"))
    except OSError as exc:
        raise ConfigFileError(unreadable(path, exc)) from None
    except UnicodeDecodeError as exc:
        raise ConfigFileError(f"{path}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigFileError(f"{path}: not valid TOML: {exc}") from None
    except RecursionError:
        raise ConfigFileError(f"{path}: not valid TOML: nested too deeply") from None
    return data


def unreadable(path, exc: OSError) -> str:
    """Why the input file ``path`` cannot be read, in the same words for every command's inputs."""
    if isinstance(exc, FileNotFoundError):
        return f"{path}: no such file"
    if isinstance(exc, IsADirectoryError):
        return f"{path}: is a folder, not a file"
    if isinstance(exc, PermissionError):
        return f"{path}: not readable (permission denied)"
    return f"{path}: cannot be read ({exc.strerror or exc})"


def with_overrides(config: Config, **sections) -> Config:
    """A copy with whole sections replaced by dicts (validated again)."""
    data = config.model_dump()
    data.update(sections)
    return Config(**data)
