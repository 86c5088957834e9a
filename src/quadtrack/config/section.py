"""The base of every configuration section, and the number types its fields use."""

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

Real = Annotated[float, Field(strict=True)]
"""A number: an integer or a float, never a string or a boolean (and finite, see ``_Section``)."""
Count = Annotated[int, Field(strict=True)]
"""A whole number, never a float, a string or a boolean."""


class _Section(BaseModel):
    """A table of the configuration: an unknown key is refused, numbers must be finite, and an assigned
    value is validated like a read one."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, validate_assignment=True)
