"""Turning exceptions into one-line messages: a user error (exit 2) says what to change, an internal
error (exit 1) says how to report it, an interrupt (exit 130) says what was kept."""

import os
import re
import traceback

from ..results.output import OutputExists, written

REPORT = (
    "please report it with the command line, the configuration file and this message at the "
    "project's issue tracker (QUADTRACK_DEBUG=1 prints the traceback)"
)


class UserError(Exception):
    """An error in what the user asked for; its text is the whole message."""


def one_line(text) -> str:
    return re.sub(r"\s*\n\s*", " ", str(text)).strip()


def describe(exc: BaseException) -> str | None:
    """The one-line message for a user error, or None for an internal error."""
    from pydantic import ValidationError  # here: the command line imports no more than it needs at start-up

    from ..config import ConfigFileError, FieldError, explain

    if isinstance(exc, ValidationError):
        return one_line(explain(exc))
    if isinstance(exc, (UserError, OutputExists, ConfigFileError, FieldError)):
        return one_line(exc)
    if isinstance(exc, OSError):  # the file system refused: nothing the code can fix
        where = f": {exc.filename}" if exc.filename else ""
        return one_line(f"{exc.strerror or exc}{where}")
    return None


def internal(exc: BaseException) -> str:
    """The message of an internal error (with the traceback first when QUADTRACK_DEBUG is set)."""
    trace = "".join(traceback.format_exception(exc)) if os.environ.get("QUADTRACK_DEBUG") else ""
    return f"{trace}quadtrack: internal error: {type(exc).__name__}: {one_line(exc)}; {REPORT}"


def interrupted() -> str:
    """The message of an interrupted command: no partial file is left, and what was completed."""
    kept = written()
    what = "kept " + ", ".join(str(p) for p in kept) if kept else "no result was written"
    return f"quadtrack: interrupted; {what}; no partial file was left"
