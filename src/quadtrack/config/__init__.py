"""Validated configuration of one run, read from TOML; every field defaults to the paper.

Sections: ``[plant]`` (the truth), ``[model]`` (the controller's belief; a key left out takes the
plant's value, so model mismatch is one line), ``[controller]`` (a preset by name, with any gain
overridden), ``[reference]``, ``[disturbance]``, ``[initial]`` and ``[simulation]``.
``build_spec(config)`` turns it into the kernel's ``RunSpec``.

Every field is checked against its admissible range, and numbers must be finite numbers (not strings,
booleans, NaN or infinities; TOML has ``nan`` and ``inf`` literals). A refused configuration raises
pydantic's ``ValidationError``; ``explain`` turns it into one line naming the field (dotted path), the
value and the range: ``<field>: <problem> (got <value>; allowed <range>)``. An unknown key is refused
with the closest valid name suggested, at every level, the controller overrides included.

The modules, one concern each: ``section`` (the base of every table), ``errors`` (the refusal and its
words), ``explain`` (pydantic's errors as one line), ``schema`` (the tables), ``build`` (the kernel's
view and the checks that need it), ``feasibility`` (whether the prescribed funnel can be kept on the
rotors, a warning) and ``files`` (reading a TOML file). Their names are re-exported here.
"""

from .build import (
    FILTER_STEP_LIMIT,
    OBSERVER_STEP_LIMIT,
    build_spec,
    check_initial_funnel,
    check_rates,
    shared_settings,
)
from .disturbance import DISTURBANCE_SECTIONS

# private helpers that other modules and the tests import from here
from .errors import (
    FieldError,
    _dotted,  # noqa: F401
    closest,
)
from .explain import _is_model, _strip, explain, field_error  # noqa: F401
from .feasibility import funnel_feasibility, oscillation_feasibility
from .files import MAX_FILE_BYTES, ConfigFileError, dumps, load, read, unreadable
from .plant import (
    PLANT_SECTIONS,
    AeroConfig,
    PaperPlantConfig,
    PlantConfig,
    RigidBodyPlantConfig,
    RotorsConfig,
    SensorsConfig,
    WindConfig,
)
from .renamed import preset_name
from .schema import (
    DT_MIN,
    LAW_PARAMS,
    LAW_RANGES,
    MAX_PLANT_STEPS,
    REF_PARAMS,
    Config,
    ControllerConfig,
    DisturbanceConfig,
    FirmwareConfig,
    FunnelConfig,
    IndiConfig,
    InitialConfig,
    LoopConfig,
    ModelConfig,
    ReferenceConfig,
    SimulationConfig,
    SurfaceConfig,
    _merge,  # noqa: F401
    with_overrides,
)
from .section import (
    Count,
    Real,
    _Section,  # noqa: F401
    parameter_field,
    parameters_model,
)

__all__ = [
    "DISTURBANCE_SECTIONS",
    "DT_MIN",
    "FILTER_STEP_LIMIT",
    "LAW_PARAMS",
    "LAW_RANGES",
    "MAX_FILE_BYTES",
    "MAX_PLANT_STEPS",
    "OBSERVER_STEP_LIMIT",
    "PLANT_SECTIONS",
    "REF_PARAMS",
    "AeroConfig",
    "Config",
    "ConfigFileError",
    "ControllerConfig",
    "Count",
    "DisturbanceConfig",
    "FieldError",
    "FirmwareConfig",
    "FunnelConfig",
    "IndiConfig",
    "InitialConfig",
    "LoopConfig",
    "ModelConfig",
    "PaperPlantConfig",
    "PlantConfig",
    "Real",
    "ReferenceConfig",
    "RigidBodyPlantConfig",
    "RotorsConfig",
    "SensorsConfig",
    "SimulationConfig",
    "SurfaceConfig",
    "WindConfig",
    "preset_name",
    "build_spec",
    "check_initial_funnel",
    "check_rates",
    "closest",
    "dumps",
    "explain",
    "field_error",
    "funnel_feasibility",
    "oscillation_feasibility",
    "load",
    "parameter_field",
    "parameters_model",
    "read",
    "shared_settings",
    "unreadable",
    "with_overrides",
]
