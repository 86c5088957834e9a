"""quadtrack: robust quadrotor trajectory-tracking control, reproducible and compiled.

The Python API (``docs/python-api.md``): ``load_config``, ``simulate``, ``simulate_many`` and ``Run``
(``quadtrack.api``); ``Controller``, ``Plant``, ``Reference`` and ``measurement`` for stepping the
units one control period at a time (``quadtrack.objects``). They load on first use, so ``import
quadtrack`` stays cheap.
"""

from typing import TYPE_CHECKING

from ._version import __version__

_WHERE = {
    "load_config": "api",
    "simulate": "api",
    "simulate_many": "api",
    "Run": "api",
    "Controller": "objects",
    "Plant": "objects",
    "Reference": "objects",
    "measurement": "objects",
}
__all__ = [
    "Controller",
    "Plant",
    "Reference",
    "Run",
    "__version__",
    "load_config",
    "measurement",
    "simulate",
    "simulate_many",
]

if TYPE_CHECKING:
    from .api import Run, load_config, simulate, simulate_many
    from .objects import Controller, Plant, Reference, measurement


def __getattr__(name: str):
    if name in _WHERE:
        import importlib

        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module 'quadtrack' has no attribute {name!r}")
