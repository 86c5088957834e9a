"""A table whose fields depend on its ``kind``: one section class per kind, chosen when the table is read.

``by_kind(base, sections, default)`` is the annotation of such a table: the data's ``kind`` (``default``
when left out) names the section that validates it, every section a subclass of ``base``; an unknown kind
is refused like an unknown choice, and a saved configuration dumps the section's own fields.
"""

from typing import Annotated

from pydantic import BeforeValidator, SerializeAsAny

from .errors import _unknown
from .explain import _located
from .section import _Section


def choose(sections: dict, default: str, data):
    """``data`` validated by the section of its kind; anything but a table is left to the base's refusal."""
    if not isinstance(data, dict):
        return data
    kind = data.get("kind", default)
    if not isinstance(kind, str) or kind not in sections:
        raise _unknown(("kind",), list(sections), "choice", kind)
    section = sections[kind]
    with _located((), section):
        return section.model_validate(data)


def by_kind(base: type[_Section], sections: dict, default: str):
    """The annotation of a table of ``base`` chosen by kind among ``sections`` (kind -> section class)."""
    return Annotated[base, BeforeValidator(lambda data: choose(sections, default, data)), SerializeAsAny()]
