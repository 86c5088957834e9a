"""Older spellings of the configuration, still read with a FutureWarning.

The paper's plant, vehicle, reference and disturbance were named ``"seed"``, and its gain set
``seedtuned``; "seed" now means a random seed only, and the paper's things are named ``"paper"``.
"""

import warnings

OLD_VALUES = (("plant", "kind"), ("plant", "vehicle"), ("reference", "kind"), ("disturbance", "kind"))
"""The (section, key) whose value ``"seed"`` is now ``"paper"``."""
OLD_SUFFIX, SUFFIX = "-seedtuned", "-papertuned"
"""A preset with the gains tuned on the paper's scenarios: its old and its current suffix."""


def preset_name(name):
    """The current name of the preset ``name`` (``<base>-seedtuned`` is ``<base>-papertuned``)."""
    if isinstance(name, str) and name.endswith(OLD_SUFFIX):
        new = name[: -len(OLD_SUFFIX)] + SUFFIX
        warnings.warn(f"controller {name!r} is now {new!r}", FutureWarning, stacklevel=3)
        return new
    return name


def renamed(data):
    """``data`` (a configuration's tables) in the current spellings."""
    if not isinstance(data, dict):
        return data
    out = dict(data)
    for section, key in OLD_VALUES:
        table = out.get(section)
        if isinstance(table, dict) and table.get(key) == "seed":
            warnings.warn(f'{section}.{key} = "seed" is now "paper"', FutureWarning, stacklevel=3)
            out[section] = {**table, key: "paper"}
    controller = out.get("controller")
    if isinstance(controller, dict) and "name" in controller:
        out["controller"] = {**controller, "name": preset_name(controller["name"])}
    return out
