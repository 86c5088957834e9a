"""The ``[plant]`` table: one section per plant record (``model/plants.py``), chosen by ``kind``.

``PlantConfig`` holds what every plant has (its vehicle preset, mass, inertia, arm and sensors) and the
contract a section keeps: its rotors' thrust limits, the yaw row of its allocation, and its own slots of
the truth row. Each plant's section adds its own keys: the paper's plant its instant rotors' limits, the rigid
body its ``rotors``, ``aero`` and ``wind`` tables. A new plant is one more section in ``PLANT_SECTIONS``;
a key of another plant's section is refused naming the kinds that use it.
"""

import math
import warnings
from typing import Annotated, ClassVar, Literal

import numpy as np
from pydantic import Field, model_validator

from ..core import layout as L
from ..model.plants import PLANTS
from ..model.vehicles import VEHICLES
from .errors import FieldError, _num
from .explain import _located
from .section import Count, Real, _Section

Triple = tuple[Real, Real, Real]
Fraction = Annotated[Real, Field(ge=0, le=1)]
NonNegative = Annotated[Real, Field(ge=0)]
FEET = 0.3048
"""m per foot: MIL-F-8785C gives its turbulence scales in feet."""


class RotorsConfig(_Section):
    """The rigid body's rotors (``model/rotors.py``): speed lag, thrust and torque coefficients, speed
    limits (the thrust limits k_eta w^2 follow), efficiencies; a field left out takes the vehicle's."""

    k_eta: Real = Field(gt=0, description="thrust coefficient (N/(rad/s)^2)")
    k_m: Real = Field(gt=0, description="reaction-torque coefficient (N m/(rad/s)^2)")
    speed_min: Real = Field(ge=0, description="rad/s")
    speed_max: Real = Field(gt=0, description="rad/s")
    tau_m: Real = Field(ge=0, le=1, description="rotor speed time constant (s); 0: instant rotors")
    efficiency: tuple[Fraction, Fraction, Fraction, Fraction] = Field(
        (1.0, 1.0, 1.0, 1.0), description="fraction of its thrust and torque each rotor gives (0 failed, 1 nominal)"
    )

    @model_validator(mode="after")
    def _limits(self):
        if self.speed_min >= self.speed_max:
            raise FieldError(
                ("speed_min",), "must be below speed_max", self.speed_min, f"speed_min < {_num(self.speed_max)}"
            )
        return self


class AeroConfig(_Section):
    """Aerodynamics in RotorPy's form (``model/wrench.py``); each coefficient may be zero."""

    c_d: tuple[NonNegative, NonNegative, NonNegative] = Field(description="parasitic drag c_Dx, c_Dy, c_Dz (N/(m/s)^2)")
    k_d: Real = Field(ge=0, description="rotor drag in the rotor plane (N/(rad/s)/(m/s))")
    k_z: Real = Field(ge=0, description="rotor drag along its axis (induced inflow; N/(rad/s)/(m/s))")
    k_flap: Real = Field(ge=0, description="flapping moment (N m/(rad/s)/(m/s))")
    k_h: Real = Field(ge=0, description="translational lift (N/(m/s)^2)")


class WindConfig(_Section):
    """A constant wind plus Dryden turbulence (MIL-F-8785C low altitude, ``model/wind.py``): sigma_w =
    0.1 w20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4, L_w = h, L_u = L_v = h / (0.177 +
    0.000823 h)^1.2 (h in feet), along world x, y, z; drawn per run from the run's seed."""

    mean: Triple = Field((0.0, 0.0, 0.0), description="mean wind (world, m/s)")
    w20: Real = Field(0.0, ge=0, le=40, description="wind speed at 20 ft (m/s) setting the turbulence; 0: none")
    altitude: Real = Field(10.0, ge=3.048, le=304.8, description="m, within the model's 10 to 1000 ft")
    airspeed: Real = Field(5.0, gt=0, description="airspeed V of the frozen turbulence field (m/s)")

    def array(self, p: np.ndarray) -> None:
        h = self.altitude / FEET
        base = 0.177 + 0.000823 * h
        sigma_w = 0.1 * self.w20
        p[L.P_WIND : L.P_WIND + 3] = self.mean
        p[L.P_GUST_SIGMA : L.P_GUST_SIGMA + 3] = (sigma_w / base**0.4, sigma_w / base**0.4, sigma_w)
        p[L.P_GUST_LENGTH : L.P_GUST_LENGTH + 3] = (h / base**1.2 * FEET, h / base**1.2 * FEET, h * FEET)
        p[L.P_AIRSPEED] = self.airspeed


class SensorsConfig(_Section):
    """What the controller measures: white noise on the observables (standard deviations) and a delay of
    whole control periods (``simulation/sensors.py``); any plant."""

    noise_position: Real = Field(0.0, ge=0, description="m")
    noise_attitude: Real = Field(0.0, ge=0, description="rad")
    noise_velocity: Real = Field(0.0, ge=0, description="m/s")
    noise_rates: Real = Field(0.0, ge=0, description="Euler-angle rates (rad/s)")
    delay: Count = Field(0, ge=0, le=100, description="control periods")

    def sigma(self) -> np.ndarray:
        """Noise standard deviations in the state layout (``layout.N_NOISE`` slots)."""
        return np.repeat([self.noise_position, self.noise_attitude, self.noise_velocity, self.noise_rates], 3)


class PlantConfig(_Section):
    """The fields every plant has: a vehicle preset (``model/vehicles.py``) and the values overriding the
    preset's; ``sensors`` applies to any plant."""

    TABLES: ClassVar[tuple[str, ...]] = ("sensors",)
    """The section's tables (a vehicle preset fills the ones it has key by key)."""
    OLD_TABLES: ClassVar[tuple[str, ...]] = ()
    """Tables an older configuration of this kind carries that the section no longer has."""
    kind: str
    vehicle: Literal[tuple(VEHICLES)] = "paper"  # type: ignore[valid-type]
    mass: Real = Field(gt=0, description="kg")
    gravity: Real = Field(9.8, gt=0, description="m/s^2")
    ix: Real = Field(gt=0, description="moment of inertia about the body x axis (kg m^2)")
    iy: Real = Field(gt=0, description="about the body y axis (kg m^2)")
    iz: Real = Field(gt=0, description="about the body z axis (kg m^2)")
    arm: Real = Field(gt=0, description="L, rotor to centre of mass (m)")
    sensors: SensorsConfig = Field(default_factory=SensorsConfig)

    @model_validator(mode="before")
    @classmethod
    def _vehicle(cls, data):
        # filled in before validation, so that the saved configuration shows the values flown
        if not isinstance(data, dict):
            return data
        data = _not_used(cls, data)
        preset = {k: v for k, v in VEHICLES.get(data.get("vehicle", "paper"), {}).items() if k in cls.model_fields}
        data = {**preset, **data}
        for table in cls.TABLES:
            if isinstance(data.get(table), dict) and table in preset:
                data[table] = {**preset[table], **data[table]}
        return data

    def thrust_limits(self) -> tuple[float, float]:
        """The rotors' thrust floor and ceiling (N)."""
        raise NotImplementedError

    def yaw(self) -> float:
        """The yaw-row coefficient k of the allocation (m)."""
        raise NotImplementedError

    def fill(self, p: np.ndarray) -> None:
        """The plant's own slots of the truth row ``p`` (none unless the section has some)."""

    def array(self) -> np.ndarray:
        """The truth row (layout ``N_TRUTH``)."""
        p = np.zeros(L.N_TRUTH)
        p[L.P_MASS], p[L.P_GRAV], p[L.P_IX], p[L.P_IY], p[L.P_IZ] = self.mass, self.gravity, self.ix, self.iy, self.iz
        p[L.P_ARM], p[L.P_KYAW] = self.arm, self.yaw()
        p[L.P_FMIN], p[L.P_FMAX] = self.thrust_limits()
        self.fill(p)
        p[L.P_DELAY] = self.sensors.delay
        return p

    def belief(self) -> np.ndarray:
        """The row a controller believing this plant holds (layout ``N_PLANT``)."""
        return self.array()[: L.N_PLANT]


class PaperPlantConfig(PlantConfig):
    """kind = "paper": the paper's model, its rotors instant and clipped to their thrust limits (none unless
    given; rotor_max alone also sets rotor_min = 0)."""

    OLD_TABLES: ClassVar[tuple[str, ...]] = ("rotors", "aero", "wind")
    """The rigid body's tables, which an older configuration of the paper's plant carries: checked, then left
    out (a warning)."""
    kind: Literal["paper"] = "paper"
    yaw_coefficient: Real | None = Field(
        None,
        gt=0,
        description="coefficient of the allocation's yaw row U4 = k (F4 + F2 - F1 - F3) (m); defaults to arm, "
        "as in the paper",
    )
    rotor_min: Real | None = Field(
        None,
        description="rotor thrust floor (N); 0 when only rotor_max is given (rotors cannot push), else unbounded "
        "unless given",
    )
    rotor_max: Real | None = Field(None, gt=0, description="rotor thrust ceiling (N); unbounded unless given")

    @model_validator(mode="before")
    @classmethod
    def _old_tables(cls, data):
        if not isinstance(data, dict) or not any(t in data for t in cls.OLD_TABLES):
            return data
        with _located((), RigidBodyPlantConfig):
            RigidBodyPlantConfig.model_validate({**_common(data), "kind": "rigid_body"})
        old = [t for t in cls.OLD_TABLES if t in data]
        warnings.warn(
            f"plant.{', plant.'.join(old)}: not used by kind = 'paper' (left out; the rigid body's tables)",
            DeprecationWarning,
            stacklevel=2,
        )
        return {k: v for k, v in data.items() if k not in cls.OLD_TABLES}

    @model_validator(mode="before")
    @classmethod
    def _floor(cls, data):
        if isinstance(data, dict) and data.get("rotor_max") is not None and data.get("rotor_min") is None:
            data = {**data, "rotor_min": 0.0}
        return data

    @model_validator(mode="after")
    def _limits(self):
        if self.rotor_min is not None and self.rotor_max is not None and self.rotor_min >= self.rotor_max:
            raise FieldError(
                ("rotor_min",),
                "must be below rotor_max",
                self.rotor_min,
                f"rotor_min < rotor_max = {_num(self.rotor_max)}",
            )
        return self

    def thrust_limits(self) -> tuple[float, float]:
        lo = -math.inf if self.rotor_min is None else self.rotor_min
        return lo, math.inf if self.rotor_max is None else self.rotor_max

    def yaw(self) -> float:
        return self.arm if self.yaw_coefficient is None else self.yaw_coefficient


class RigidBodyPlantConfig(PlantConfig):
    """kind = "rigid_body": the rigid body with the ``rotors`` (its thrust limits k_eta w^2 from the speed
    limits, its yaw row k_m / k_eta), ``aero`` and ``wind`` tables."""

    TABLES: ClassVar[tuple[str, ...]] = ("rotors", "aero", "wind", "sensors")
    kind: Literal["rigid_body"] = "rigid_body"
    rotors: RotorsConfig
    aero: AeroConfig
    wind: WindConfig = Field(default_factory=WindConfig)

    def thrust_limits(self) -> tuple[float, float]:
        r = self.rotors
        return r.k_eta * r.speed_min**2, r.k_eta * r.speed_max**2

    def yaw(self) -> float:
        return self.rotors.k_m / self.rotors.k_eta

    def fill(self, p: np.ndarray) -> None:
        r, a = self.rotors, self.aero
        p[L.P_KETA], p[L.P_TAU_M] = r.k_eta, r.tau_m
        p[L.P_EFF : L.P_EFF + 4] = r.efficiency
        p[L.P_CD : L.P_CD + 3] = a.c_d
        p[L.P_KD], p[L.P_KZ], p[L.P_KFLAP], p[L.P_KH] = a.k_d, a.k_z, a.k_flap, a.k_h
        self.wind.array(p)


PLANT_SECTIONS: dict[str, type[PlantConfig]] = {
    s.model_fields["kind"].default: s for s in (PaperPlantConfig, RigidBodyPlantConfig)
}
"""The section of every plant record, by its kind (a test ties them to ``model.plants.PLANTS``)."""
PLANT_KINDS = tuple(PLANTS.names)


def _common(data: dict) -> dict:
    """``data`` without the paper's section's own keys."""
    return {k: v for k, v in data.items() if k in PlantConfig.model_fields or k not in PaperPlantConfig.model_fields}


def _not_used(section: type[PlantConfig], data: dict) -> dict:
    """``data`` without the keys of other plants' sections left out (None); FieldError naming the kinds that
    use a key of another plant's section that is given."""
    out = {}
    for key, value in data.items():
        kinds = [k for k, s in PLANT_SECTIONS.items() if key in s.model_fields]
        if key in section.model_fields or key in section.OLD_TABLES or not kinds:
            out[key] = value
        elif value is not None:
            raise FieldError(
                (key,),
                f"is not used by kind = {data.get('kind', section.model_fields['kind'].default)!r}",
                value,
                f"only with kind = {' or '.join(map(repr, kinds))}",
            )
    return out
