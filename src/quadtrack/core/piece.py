"""The registry record of a plug-in piece, and the table of every piece of one kind.

A piece is one compiled function of a kind (error transform, reaching law, reference, disturbance,
inner-loop attitude error); the kernel chooses it by an integer code through one dispatch function per
kind. Its record, kept beside the function, is the one place that names it: the code tables, the
configuration's choices, parameter ranges and defaults, and docs/configuration.md are derived from the
records. ``quadtrack.simulation.registry`` gathers the tables of every kind.
"""

import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from types import ModuleType

from .jit import jit


@dataclass(frozen=True)
class Parameter:
    """One parameter of a piece, in slot order.

    The admissible range is given as pydantic's bounds: ``gt`` / ``ge`` a strict / inclusive lower bound,
    ``lt`` / ``le`` a strict / inclusive upper one. A parameter without a bound is ``free`` (any finite
    number), and must say so. ``default`` is the value a parameter left out takes (None: it must be given);
    ``unit`` is its unit or a short note.
    """

    name: str
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    default: float | None = None
    free: bool = False
    unit: str = ""

    @property
    def bounds(self) -> dict:
        """The bounds that are set, as keyword arguments of pydantic's ``Field``."""
        return {k: getattr(self, k) for k in ("gt", "ge", "lt", "le") if getattr(self, k) is not None}


@dataclass(frozen=True)
class Piece:
    """One plug-in piece: its kind, its name and code (unique in its kind, codes 0 .. n-1), the compiled
    function (the one the kind's ``Table.dispatch`` runs), a one-line doc, its parameters in slot order,
    for a kind made of several functions (a plant) the module that holds all of them, and for a disturbance
    ``peak(row)``: an upper bound of |d| over t >= 0 for a channel's row (Python)."""

    kind: str
    name: str
    code: int
    function: Callable
    doc: str
    parameters: tuple[Parameter, ...] = ()
    module: ModuleType | None = None  # a kind of several functions (a plant): the module that holds them
    peak: Callable | None = None  # a disturbance: an upper bound of |d| for a row

    @property
    def names(self) -> tuple[str, ...]:
        """The parameter names, in slot order."""
        return tuple(p.name for p in self.parameters)

    @property
    def defaults(self) -> dict:
        """The parameters that have a default, with it, in slot order."""
        return {p.name: p.default for p in self.parameters if p.default is not None}


@dataclass(frozen=True)
class Table:
    """Every piece of one kind, listed in code order, and ``unknown``: the compiled function, with the
    pieces' signature, that gives NaN outputs for a code no piece has. ``dispatch(code, *args)`` is derived
    from them: the compiled function that runs the piece of a given code, so that adding a piece is its
    function and its record, nothing else."""

    kind: str
    pieces: tuple[Piece, ...]
    unknown: Callable
    dispatch: Callable = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        object.__setattr__(self, "dispatch", dispatcher({p.code: p.function for p in self.pieces}, self.unknown))

    @property
    def names(self) -> tuple[str, ...]:
        """The names of the pieces, indexed by their code."""
        return tuple(p.name for p in self.pieces)

    def by_name(self, name: str) -> Piece:
        """The piece called ``name``; ValueError naming the known ones if there is none."""
        for piece in self.pieces:
            if piece.name == name:
                return piece
        raise ValueError(f"unknown {self.kind} {name!r}; known: {', '.join(self.names)}")

    def by_code(self, code: int) -> Piece:
        """The piece of code ``code``; ValueError listing the known codes if there is none."""
        for piece in self.pieces:
            if piece.code == code:
                return piece
        known = ", ".join(f"{p.code} {p.name}" for p in self.pieces)
        raise ValueError(f"unknown {self.kind} code {code}; known: {known}")


def dispatcher(functions: dict, unknown: Callable) -> Callable:
    """The compiled ``dispatch(code, a, b, ...)`` over ``functions`` (code -> compiled function, all with
    the signature of ``unknown``): ``if code == 0: return functions[0](a, b, ...)`` for every code, else
    ``unknown(a, b, ...)``, written out as Python source and compiled like a hand-written one (numba needs
    the branches spelled out: a tuple of compiled functions as values would keep the kernel out of its
    cache)."""
    args = ", ".join(inspect.signature(getattr(unknown, "py_func", unknown)).parameters)
    scope = {"unknown": unknown, **{f"piece_{code}": fn for code, fn in functions.items()}}
    lines = [f"def dispatch(code, {args}):"]
    lines += [f"    if code == {code}:\n        return piece_{code}({args})" for code in functions]
    lines.append(f"    return unknown({args})")
    exec("\n".join(lines), scope)  # noqa: S102 - source built above from the records' codes only
    return jit(scope["dispatch"])
