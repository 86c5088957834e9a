"""Draws of any numeric field of the plant's section (``[uncertainty.plant]``) and of one weak rotor
(``[uncertainty] weak_rotor``).

A drawable field is named by its path in the ``[plant]`` section, ``"rotors.tau_m"``, ``"sensors.delay"``,
``"wind.mean"``, ``"aero.c_d"``: a number (one draw), a whole number (a whole draw, both ends included) or a
tuple of numbers (one draw per component, from the same range). A run's drawn values replace the plant
section's, and its truth row is built from the section again (``PlantConfig.array``), so every value the
section derives from a field (a thrust limit from a speed limit, the turbulence from ``w20``) follows it.
The controller's belief keeps the nominal plant.
"""

import typing

import numpy as np
from pydantic import BaseModel, ValidationError

from ..config import FieldError
from ..config.plant import PLANT_SECTIONS, PlantConfig
from ..core import layout as L

PREFIX = "plant."
"""The table columns of the plant's draws are ``plant.<path>`` (``plant.<path>[k]`` per component)."""
WEAK_ROTOR, WEAK_ROTOR_FACTOR = "weak_rotor", "weak_rotor_factor"
"""The columns of the weak rotor's draw: which rotor (1-4) and the factor on its efficiency."""


def _fields(model: type[BaseModel], prefix: str = ""):
    for name, info in model.model_fields.items():
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            yield from _fields(ann, f"{prefix}{name}.")
        elif ann in (int, float) or (typing.get_origin(ann) is tuple and typing.get_args(ann)):
            yield f"{prefix}{name}", ann


def _drawable(section: type[PlantConfig]) -> dict:
    out = {}
    for path, ann in _fields(section):
        args = typing.get_args(ann) if typing.get_origin(ann) is tuple else ()
        out[path] = (len(args) if args else 1, ann is int)
    return out


DRAWABLE = {path: shape for section in PLANT_SECTIONS.values() for path, shape in _drawable(section).items()}
"""Every drawable field of a plant section: path -> (components, whole number); a path has the same shape
in every section that has it."""


def columns(paths) -> list:
    """The table columns of the draws of ``paths`` (in draw order)."""
    out = []
    for path in paths:
        n = DRAWABLE[path][0]
        out += [f"{PREFIX}{path}"] if n == 1 else [f"{PREFIX}{path}[{k}]" for k in range(n)]
    return out


def _set(data: dict, path: str, value) -> dict:
    head, _, rest = path.partition(".")
    return {**data, head: _set(data[head], rest, value) if rest else value}


def with_values(plant: PlantConfig, values: dict) -> PlantConfig:
    """``plant`` with the fields ``values`` (path -> number or tuple) replaced, validated as read."""
    data = plant.model_dump()
    for path, value in values.items():
        data = _set(data, path, value)
    return type(plant).model_validate(data)


def _value(drawn, whole: bool):
    """A field's value from its drawn components."""
    v = [int(round(x)) if whole else float(x) for x in drawn]
    return v[0] if len(v) == 1 else tuple(v)


def components(spec, n: int) -> list:
    """The (low, high) of each of a field's ``n`` components: one range for all, or one range each."""
    return [tuple(r) for r in spec] if spec and isinstance(spec[0], (list, tuple)) else [tuple(spec)] * n


def check(plant: PlantConfig, ranges: dict, weak_rotor: tuple) -> None:
    """Refuse (FieldError) a path that is not a drawable field of ``plant``'s section, and a range whose
    ends the section refuses."""
    fields = _drawable(type(plant))
    for path, spec in ranges.items():
        where = ("uncertainty", "plant", path)
        if path not in fields:
            raise FieldError(where, f"is not a numeric field of kind = {plant.kind!r}", spec, ", ".join(fields))
        n, whole = fields[path]
        each = components(spec, n)
        if len(each) != n:
            raise FieldError(where, f"a range for each of {len(each)} components", spec, f"one range, or {n}")
        if whole and not all(float(v).is_integer() for r in each for v in r):
            raise FieldError(where, "a whole-number field", spec, "whole-number ends")
        for end in (0, 1):
            try:
                with_values(plant, {path: _value([r[end] for r in each], whole)})
            except ValidationError as e:
                takes = f"what [plant] {path} takes ({e.errors()[0]['msg']})"
                raise FieldError(where, "an end the plant refuses", spec, takes) from None
    if tuple(weak_rotor) != (1.0, 1.0) and "rotors.efficiency" not in fields:
        raise FieldError(("uncertainty", "weak_rotor"), "the plant has no rotors", weak_rotor, "kind = 'rigid_body'")


def draw_fields(rng: np.random.Generator, ranges: dict) -> list:
    """One run's draws of the fields ``ranges`` (path -> its range, or a range per component), in the order
    of ``columns``."""
    out: list = []
    for path, spec in ranges.items():
        n, whole = DRAWABLE[path]
        lo, hi = np.array(components(spec, n), dtype=float).T
        drawn = rng.integers(lo.astype(int), hi.astype(int) + 1).astype(float) if whole else rng.uniform(lo, hi)
        out.extend(np.atleast_1d(drawn))
    return out


def paths(draws: dict) -> list:
    """The plant fields ``draws`` hold, in draw order."""
    out: list = []
    for c in draws:
        path = c[len(PREFIX) :].partition("[")[0] if c.startswith(PREFIX) else None
        if path and path not in out:
            out.append(path)
    return out


def truth(plant: PlantConfig, draws: dict, j: int) -> tuple[np.ndarray, np.ndarray]:
    """The truth row of run j of ``draws`` and its sensors' noise (``SensorsConfig.sigma``): the plant's
    section with the drawn fields, its weak rotor's efficiency multiplied by the drawn factor."""
    values = {path: _value([draws[c][j] for c in columns([path])], DRAWABLE[path][1]) for path in paths(draws)}
    section = with_values(plant, values) if values else plant
    p = section.array()
    if WEAK_ROTOR in draws:
        p[L.P_EFF + int(draws[WEAK_ROTOR][j]) - 1] *= draws[WEAK_ROTOR_FACTOR][j]
    return p, section.sensors.sigma()
