"""Validated configuration of one run, read from TOML; every field defaults to the seed.

Sections: ``[plant]`` (the truth), ``[model]`` (the controller's belief; a key left out takes the
plant's value, so model mismatch is one line), ``[controller]`` (a preset by name, with any gain
overridden), ``[reference]``, ``[disturbance]``, ``[initial]`` and ``[simulation]``.
``build(config)`` turns it into the kernel's ``RunSpec`` and ``SimSettings``.
"""

import math
import tomllib
from dataclasses import asdict
from typing import Literal, Optional

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from . import layout as L
from .control.design import Design, Funnel, Loop, Surface
from .control.funnel import TRANSFORM_NAMES
from .control.presets import COMMAND_FILTER_WN, PRESETS, design
from .control.reaching import PARAMETERS as LAW_PARAMETERS
from .control.reaching import REACHING_NAMES
from .references import PARAMETERS as REF_PARAMETERS
from .references import REFERENCE_NAMES
from .simulation.kernel import Structure
from .simulation.run import RunSpec, SimSettings


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)


Positive = Field(gt=0)


class PlantConfig(_Section):
    """Physical parameters (seed values). Rotor limits: none unless given."""

    mass: float = Field(2.0, gt=0)
    gravity: float = Field(9.8, gt=0)
    ix: float = Field(0.0021, gt=0)
    iy: float = Field(0.0021, gt=0)
    iz: float = Field(0.0036, gt=0)
    arm: float = Field(0.2, gt=0)
    yaw_coefficient: Optional[float] = Field(None, gt=0, description="defaults to arm, as in the seed")
    rotor_min: Optional[float] = None
    rotor_max: Optional[float] = Field(None, gt=0)

    @model_validator(mode="after")
    def _limits(self):
        if self.rotor_min is not None and self.rotor_max is not None and self.rotor_min >= self.rotor_max:
            raise ValueError(f"rotor_min ({self.rotor_min}) must be below rotor_max ({self.rotor_max})")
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
    """The controller's belief about the plant; a field left out takes the plant's value."""

    mass: Optional[float] = Field(None, gt=0)
    gravity: Optional[float] = Field(None, gt=0)
    ix: Optional[float] = Field(None, gt=0)
    iy: Optional[float] = Field(None, gt=0)
    iz: Optional[float] = Field(None, gt=0)
    arm: Optional[float] = Field(None, gt=0)
    yaw_coefficient: Optional[float] = Field(None, gt=0)
    rotor_min: Optional[float] = None
    rotor_max: Optional[float] = Field(None, gt=0)

    def resolve(self, plant: PlantConfig) -> PlantConfig:
        values = plant.model_dump()
        values.update({k: v for k, v in self.model_dump().items() if v is not None})
        return PlantConfig(**values)


class FunnelConfig(_Section):
    """rho(t) = (rho0 - rhoinf) exp(-kappa t) + rhoinf; the error must stay in (-delta_plus rho, delta_minus rho)."""

    rho0: float = Field(gt=0)
    rhoinf: float = Field(gt=0)
    kappa: float = Field(gt=0)
    delta_plus: float = Field(1.0, gt=0)
    delta_minus: float = Field(1.0, gt=0)

    @model_validator(mode="after")
    def _order(self):
        if not self.rho0 > self.rhoinf:
            raise ValueError(f"rho0 ({self.rho0}) must be greater than rhoinf ({self.rhoinf})")
        return self


class SurfaceConfig(_Section):
    """s = lam' + [1 + c1 ln(c2 cosh lam)] [c3 lam + c4 sig^a(lam)] (controller-math section 4)."""

    c1: float = Field(ge=0)
    c2: float = Field(ge=1, description="c2 >= 1 keeps the gain 1 + c1 ln(c2 cosh lam) >= 1")
    c3: float = Field(gt=0)
    c4: float = Field(ge=0)
    a: float = Field(gt=1, lt=2)


class LoopConfig(_Section):
    """One loop: error transform, reaching law and its parameters, surface, funnels, observer gain."""

    transform: Literal[TRANSFORM_NAMES]  # type: ignore[valid-type]
    law: Literal[REACHING_NAMES]  # type: ignore[valid-type]
    law_params: dict[str, float]
    surface: SurfaceConfig
    funnel: dict[str, FunnelConfig]
    observer_gain: float = Field(ge=0, description="L of the observer; 0 switches it off")

    @model_validator(mode="after")
    def _law_params(self):
        names = LAW_PARAMETERS[REACHING_NAMES.index(self.law)]
        for key in self.law_params:
            if key not in names:
                raise ValueError(f"law_params.{key}: not a parameter of {self.law!r} (it takes {', '.join(names)})")
        for key in names:
            if key not in self.law_params:
                raise ValueError(f"law_params.{key}: missing, {self.law!r} needs {', '.join(names)}")
            if not math.isfinite(self.law_params[key]):
                raise ValueError(f"law_params.{key}: must be a finite number")
        return self


class ControllerConfig(_Section):
    """A preset by name; ``outer`` and ``inner`` override any of its loop fields."""

    name: str = "ppstsmc"
    filter_wn: float = Field(COMMAND_FILTER_WN, gt=0, description="attitude command-filter bandwidth (rad/s)")
    uz_min: float = Field(0.1, gt=0, description="floor on u_z at the thrust extraction (N)")
    tilt_max: float = Field(1.2, gt=0, lt=math.pi / 2, description="bound on commanded roll and pitch (rad)")
    outer: dict = Field(default_factory=dict)
    inner: dict = Field(default_factory=dict)

    @field_validator("name")
    @classmethod
    def _known(cls, v):
        if v not in PRESETS:
            raise ValueError(f"unknown controller {v!r}; choose one of {', '.join(PRESETS)}")
        return v

    def design(self) -> Design:
        base = design(self.name)
        return Design(self.name, _loop(base.outer, self.outer, ("x", "y", "z")),
                      _loop(base.inner, self.inner, ("phi", "theta", "psi")), base.description)

    def array(self) -> np.ndarray:
        c = np.zeros(L.N_CTRL)
        c[L.C_FILTER_WN], c[L.C_UZ_MIN], c[L.C_TILT_MAX] = self.filter_wn, self.uz_min, self.tilt_max
        return c


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _loop(base: Loop, override: dict, channels) -> Loop:
    """The preset loop with the user's overrides merged in and validated."""
    d = asdict(base)
    d["funnel"] = dict(zip(channels, d.pop("funnels")))
    merged = LoopConfig(**_merge(d, override))
    unknown = set(merged.funnel) - set(channels)
    if unknown:
        raise ValueError(f"funnel.{sorted(unknown)[0]}: not a channel of this loop ({', '.join(channels)})")
    return Loop(
        transform=merged.transform, law=merged.law, law_params=dict(merged.law_params),
        surface=Surface(**merged.surface.model_dump()),
        funnels=tuple(Funnel(**merged.funnel[c].model_dump()) for c in channels),
        observer_gain=merged.observer_gain,
    )


class ReferenceConfig(_Section):
    """Reference trajectory by kind with its parameters (see quadtrack.references)."""

    kind: Literal[REFERENCE_NAMES] = "seed"  # type: ignore[valid-type]
    params: dict[str, float] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _params(self):
        names = REF_PARAMETERS[REFERENCE_NAMES.index(self.kind)]
        for key in self.params:
            if key not in names:
                allowed = ", ".join(names) if names else "no parameters"
                raise ValueError(f"params.{key}: not a parameter of reference {self.kind!r} ({allowed})")
        return self

    def array(self) -> np.ndarray:
        names = REF_PARAMETERS[REFERENCE_NAMES.index(self.kind)]
        r = np.zeros(L.N_REF)
        for i, name in enumerate(names):
            r[i] = self.params.get(name, 0.0)
        return r


class DisturbanceConfig(_Section):
    """Additive channel disturbances: d_i = [a sin(w t + phase) + b cos(w t + phase) exp(-decay t) + offset],
    from t_on, on the listed channels. ``kind = "seed"`` is the seed's sin t + 0.5 cos t exp(-0.001 t);
    ``"none"`` is zero; ``"harmonic"`` takes the fields as given."""

    kind: Literal["none", "seed", "harmonic"] = "none"
    channels: list[Literal[L.CHANNELS]] = Field(default_factory=lambda: list(L.CHANNELS))  # type: ignore[valid-type]
    a: float = 0.0
    b: float = 0.0
    omega: float = Field(0.0, ge=0)
    phase: float = 0.0
    decay: float = Field(0.0, ge=0)
    offset: float = 0.0
    t_on: float = Field(0.0, ge=0)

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


class InitialConfig(_Section):
    """Initial state: position (m), attitude phi, theta, psi (rad), velocity (m/s), Euler rates (rad/s)."""

    position: tuple[float, float, float] = (0.2, -0.2, 0.0)
    attitude: tuple[float, float, float] = (0.0, 0.0, 0.2)
    velocity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rates: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @field_validator("attitude")
    @classmethod
    def _tilt(cls, v):
        if abs(v[0]) >= math.pi / 2 or abs(v[1]) >= math.pi / 2:
            raise ValueError("roll and pitch must lie in (-pi/2, pi/2)")
        return v

    def array(self) -> np.ndarray:
        return np.array([*self.position, *self.attitude, *self.velocity, *self.rates], dtype=float)


class SimulationConfig(_Section):
    """Control period dt (s; the plant takes ``substeps`` RK4 steps per period), duration (s), and
    one recorded sample every ``record_every`` control steps."""

    dt: float = Field(1e-3, gt=0, le=0.1)
    duration: float = Field(20.0, gt=0, le=3600.0)
    substeps: int = Field(1, ge=1, le=100)
    record_every: int = Field(1, ge=1)

    @model_validator(mode="after")
    def _steps(self):
        if self.dt > self.duration:
            raise ValueError(f"dt ({self.dt}) must not exceed duration ({self.duration})")
        n = self.duration / self.dt
        if abs(n - round(n)) > 1e-6 * n:
            raise ValueError(f"duration ({self.duration}) must be a whole number of control periods dt ({self.dt})")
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
        spec = build_spec(self)
        check_initial_funnel(spec)
        return self


def build_spec(config: Config) -> RunSpec:
    """The kernel's view of a configuration."""
    d = config.controller.design()
    structure = Structure(*d.codes(), reference=REFERENCE_NAMES.index(config.reference.kind), disturbance=0)
    return RunSpec(
        structure=structure, plant=config.plant.array(), model=config.model.resolve(config.plant).array(),
        gains=d.gain_rows(), ctrl=config.controller.array(), ref=config.reference.array(),
        dist=config.disturbance.array(), x0=config.initial.array(),
    )


def check_initial_funnel(spec: RunSpec) -> None:
    """Refuse a start outside a funnel: -delta+ rho0 < e(0) < delta- rho0 on x, y, z and psi
    (phi and theta start on their command by construction of the command filter)."""
    from .references import reference as ref_fn

    r = np.zeros((4, 3))
    ref_fn(spec.structure.reference, 0.0, spec.ref, r)
    for c, row in zip((0, 1, 2, 5), (0, 1, 2, 3)):
        g = spec.gains[c]
        e0 = spec.x0[c] - r[row, 0]
        lo, hi = -g[L.G_DPLUS] * g[L.G_RHO0], g[L.G_DMINUS] * g[L.G_RHO0]
        if not lo < e0 < hi:
            name = L.CHANNELS[c]
            loop = "outer" if c < 3 else "inner"
            raise ValueError(
                f"initial error on {name} is {e0:.4g}, outside its funnel ({lo:.4g}, {hi:.4g}) at t = 0: "
                f"raise controller.{loop}.funnel.{name}.rho0 or move the initial state")


def load(path) -> Config:
    """Read and validate a TOML configuration file."""
    with open(path, "rb") as f:
        return Config(**tomllib.load(f))


def with_overrides(config: Config, **sections) -> Config:
    """A copy with whole sections replaced by dicts (validated again)."""
    data = config.model_dump()
    data.update(sections)
    return Config(**data)
