"""Turning exceptions into one-line messages a user can act on."""

import tomllib

from pydantic import ValidationError

from ..output import OutputExists


class UserError(Exception):
    """An error in what the user asked for; its text is the whole message."""


def describe(exc: BaseException) -> str | None:
    """The one-line message for a user error, or None for an internal error."""
    if isinstance(exc, (UserError, OutputExists)):
        return str(exc)
    if isinstance(exc, ValidationError):
        err = exc.errors()[0]
        where = ".".join(str(p) for p in err["loc"])
        msg = err["msg"].removeprefix("Value error, ")
        value = err.get("input")
        shown = "" if isinstance(value, dict) or value is None else f" (got {value!r})"
        return f"{where}: {msg}{shown}" if where else f"{msg}{shown}"
    if isinstance(exc, tomllib.TOMLDecodeError):
        return f"the configuration is not valid TOML: {exc}"
    if isinstance(exc, (FileNotFoundError, IsADirectoryError, PermissionError)):
        return f"{exc.strerror}: {exc.filename}"
    if isinstance(exc, UnicodeDecodeError):
        return "the configuration is not UTF-8 text"
    return None
