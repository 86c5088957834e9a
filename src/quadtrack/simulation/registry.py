"""Every plug-in piece, by kind: the registry tables of the piece modules gathered in one place.

``by_name`` and ``by_code`` look a piece up; ``check_code`` and ``check_structure`` refuse, at the Python
boundary, a code that no piece has (the compiled dispatch functions give NaN for it, since a compiled
kernel cannot raise reliably).
"""

from ..control.funnel import TRANSFORMS
from ..control.geometric import ATTITUDES
from ..control.modules import CONTROLLERS
from ..control.reaching import LAWS
from ..core.piece import Piece, Table
from ..model.plants import PLANTS
from ..scenario.disturbances import DISTURBANCES
from ..scenario.references import REFERENCES

TABLES = {table.kind: table for table in (CONTROLLERS, TRANSFORMS, LAWS, REFERENCES, DISTURBANCES, ATTITUDES, PLANTS)}
"""The table of every kind of piece, by kind."""

STRUCTURE_KINDS = {
    "controller": CONTROLLERS.kind,
    "plant": PLANTS.kind,
    "reference": REFERENCES.kind,
    "disturbance": DISTURBANCES.kind,
}
"""The kind of piece each field of ``simulation.kernel.Structure`` names by its code."""


def table(kind: str) -> Table:
    """The table of ``kind``; ValueError naming the known kinds if there is none."""
    if kind not in TABLES:
        raise ValueError(f"unknown kind of piece {kind!r}; known: {', '.join(TABLES)}")
    return TABLES[kind]


def by_name(kind: str, name: str) -> Piece:
    """The piece of ``kind`` called ``name``; ValueError naming the known ones if there is none."""
    return table(kind).by_name(name)


def by_code(kind: str, code: int) -> Piece:
    """The piece of ``kind`` with code ``code``; ValueError listing the known codes if there is none."""
    return table(kind).by_code(code)


def check_code(kind: str, code: int) -> None:
    """Refuse a code that no piece of ``kind`` has: ``ValueError("unknown reaching law code 7; known: 0
    exp_super_twisting, ...")``."""
    by_code(kind, code)


def check_structure(structure) -> None:
    """Refuse a ``simulation.kernel.Structure`` with a code that no piece has, or with a field whose kind
    is not registered (``STRUCTURE_KINDS``); the message names the field:
    ``ValueError("Structure.plant: unknown plant code 7; known: ...")``."""
    for field in structure._fields:
        if field not in STRUCTURE_KINDS:
            raise ValueError(f"Structure.{field}: no kind of piece registered for it in registry.STRUCTURE_KINDS")
        try:
            check_code(STRUCTURE_KINDS[field], getattr(structure, field))
        except ValueError as exc:
            raise ValueError(f"Structure.{field}: {exc}") from None
