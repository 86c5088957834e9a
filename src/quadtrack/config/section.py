"""The base of every configuration section, the number types its fields use, and the fields of a plug-in
piece's parameters."""

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field, create_model
from pydantic_core import PydanticUndefined

from ..core.piece import Parameter, Piece

Real = Annotated[float, Field(strict=True)]
"""A number: an integer or a float, never a string or a boolean (and finite, see ``_Section``)."""
Count = Annotated[int, Field(strict=True)]
"""A whole number, never a float, a string or a boolean."""


class _Section(BaseModel):
    """A table of the configuration: an unknown key is refused, numbers must be finite, and an assigned
    value is validated like a read one."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)


def parameter_field(p: Parameter):
    """The pydantic field of a piece's parameter: its bounds, its default (none: it must be given), its unit."""
    return Field(PydanticUndefined if p.default is None else p.default, description=p.unit or None, **p.bounds)


def parameters_model(piece: Piece) -> type[_Section]:
    """The model validating the parameters of ``piece``: one field per parameter, no other key."""
    fields = {p.name: (Real, parameter_field(p)) for p in piece.parameters}
    return create_model(f"{piece.name}_params", __base__=_Section, **fields)  # type: ignore[call-overload]
