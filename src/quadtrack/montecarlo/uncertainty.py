"""The uncertainty schema of a study file: ``[uncertainty]`` (what varies from run to run and how) and
``StudyConfig``, a run configuration with that section."""

import math

import numpy as np
from pydantic import Field, model_validator

from ..config import DISTURBANCE_SECTIONS, Config, FieldError, Real, _Section
from ..scenario.disturbances import DIST_HARMONIC
from ..simulation.monitor import TILT_LIMIT
from . import plant_draws

Range = tuple[Real, Real]
"""A closed interval [low, high] of a uniform draw; low = high fixes the value."""

NOMINAL, NO_OFFSET = (1.0, 1.0), (0.0, 0.0)
HARMONIC_KINDS = tuple(k for k, s in DISTURBANCE_SECTIONS.items() if s.piece.code == DIST_HARMONIC and k != "none")
"""The ``[disturbance]`` kinds whose harmonic parameters the disturbance draws vary."""


class UncertaintyConfig(_Section):
    """What varies between the runs of a study, each drawn uniformly and independently per run.

    mass_scale: the plant's mass is multiplied by a draw from this range; inertia_scale: each of
    ix, iy, iz by its own draw. disturbance_amplitude_scale multiplies the disturbance's a, b and
    offset, disturbance_frequency_scale its omega, and disturbance_phase (rad) is added to its phase,
    one draw per run for every disturbed channel. initial_position (m) and initial_attitude (rad) are
    offsets added to each coordinate of the initial position and of (phi, theta, psi), one draw per
    coordinate. rotor_limit_scale multiplies the rotors' thrust ceiling (the paper's plant's rotor_max; the
    rigid body's k_eta speed_max^2, as if speed_max were multiplied by its square root); the controller's
    belief keeps the nominal limits, as it keeps the nominal mass. reference_amplitude_scale multiplies
    the reference's excursion from its start and reference_speed_scale its clock, on every reference
    kind (references.reference). noise_* are the standard deviations of white Gaussian noise on the state the controller
    measures (position m, attitude rad, velocity m/s, Euler rates rad/s), drawn anew at every control step.
    weak_rotor: one rotor drawn at random (each alike) has its efficiency multiplied by a draw from this
    range (rigid body). plant: any numeric field of the ``[plant]`` section by its path (``"rotors.tau_m"``,
    ``"sensors.delay"``, ``"wind.mean"``, ``"aero.c_d"``) -> its range: one draw per run, per component
    of a tuple (from one range, or a range per component), a whole number for a whole-number field
    (``plant_draws``); they replace the section's values, and the belief keeps the nominal ones.
    """

    mass_scale: Range = NOMINAL
    inertia_scale: Range = NOMINAL
    disturbance_amplitude_scale: Range = NOMINAL
    disturbance_frequency_scale: Range = NOMINAL
    disturbance_phase: Range = NO_OFFSET
    initial_position: Range = NO_OFFSET
    initial_attitude: Range = NO_OFFSET
    rotor_limit_scale: Range = NOMINAL
    reference_amplitude_scale: Range = NOMINAL
    reference_speed_scale: Range = NOMINAL
    noise_position: Real = Field(0.0, ge=0)
    noise_attitude: Real = Field(0.0, ge=0)
    noise_velocity: Real = Field(0.0, ge=0)
    noise_rates: Real = Field(0.0, ge=0)
    weak_rotor: Range = NOMINAL
    plant: dict[str, Range | list[Range]] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _ranges(self):
        for name in RANGES:
            lo, hi = getattr(self, name)
            if not lo <= hi:
                raise FieldError((name,), "low end above high end", [lo, hi], "[low, high] with low <= high")
            if name in SCALES and not lo > 0:
                raise FieldError((name,), "a scale must be positive", [lo, hi], "0 < low <= high")
        for path, spec in self.plant.items():
            if not all(lo <= hi for lo, hi in plant_draws.components(spec, 1)):
                raise FieldError(("plant", path), "low end above high end", spec, "[low, high] with low <= high")
        lo, hi = self.weak_rotor
        if not 0 <= lo <= hi <= 1:
            raise FieldError(("weak_rotor",), "not an efficiency factor", [lo, hi], "0 <= low <= high <= 1")
        lo, hi = self.initial_attitude
        if not max(-lo, hi) < TILT_LIMIT:
            raise FieldError(
                ("initial_attitude",), "tilts the vehicle over", [lo, hi], f"|offset| < {TILT_LIMIT:.6g} rad"
            )
        return self

    def sigma(self) -> np.ndarray:
        """Noise standard deviations in the state layout (``layout.N_NOISE`` slots)."""
        return np.repeat([self.noise_position, self.noise_attitude, self.noise_velocity, self.noise_rates], 3)


RANGES = (
    "mass_scale",
    "inertia_scale",
    "disturbance_amplitude_scale",
    "disturbance_frequency_scale",
    "disturbance_phase",
    "initial_position",
    "initial_attitude",
    "rotor_limit_scale",
    "reference_amplitude_scale",
    "reference_speed_scale",
)
SCALES = (
    "mass_scale",
    "inertia_scale",
    "disturbance_amplitude_scale",
    "disturbance_frequency_scale",
    "rotor_limit_scale",
    "reference_amplitude_scale",
    "reference_speed_scale",
)


class StudyConfig(Config):
    """A study file: a run configuration and its ``[uncertainty]``."""

    uncertainty: UncertaintyConfig = Field(default_factory=UncertaintyConfig)

    @model_validator(mode="after")
    def _uncertainty_applies(self):
        u = self.uncertainty
        if self.disturbance.kind not in HARMONIC_KINDS:
            for name in ("disturbance_amplitude_scale", "disturbance_frequency_scale", "disturbance_phase"):
                if getattr(u, name) != UncertaintyConfig.model_fields[name].default:
                    raise FieldError(
                        ("uncertainty", name),
                        "there is no disturbance to vary"
                        if self.disturbance.kind == "none"
                        else f"varies the harmonic disturbance, not kind = {self.disturbance.kind!r}",
                        getattr(u, name),
                        f"only with [disturbance] kind = {' or '.join(map(repr, HARMONIC_KINDS))}",
                    )
        plant_draws.check(self.plant, u.plant, u.weak_rotor)
        if u.rotor_limit_scale != NOMINAL:
            floor, ceiling = self.plant.thrust_limits()
            if not math.isfinite(ceiling):
                raise FieldError(
                    ("uncertainty", "rotor_limit_scale"),
                    "the rotors have no thrust limit to scale",
                    u.rotor_limit_scale,
                    "only with [plant] rotor_max or kind = 'rigid_body'",
                )
            if not u.rotor_limit_scale[0] * ceiling > floor:
                raise FieldError(
                    ("uncertainty", "rotor_limit_scale"),
                    "puts the thrust ceiling at or below the floor",
                    u.rotor_limit_scale,
                    f"low end > {floor / ceiling:.6g} (floor {floor:.6g} N / ceiling {ceiling:.6g} N)",
                )
        return self

    def nominal(self, controller: str | None = None) -> Config:
        """The run configuration without the uncertainty, flown by ``controller`` (default: the file's
        controller, with its gain overrides; another preset flies with its own gains)."""
        data = self.model_dump(exclude={"uncertainty"})
        if controller is not None and controller != self.controller.name:
            data["controller"] = {**data["controller"], "name": controller, "outer": {}, "inner": {}}
        return Config(**data)
