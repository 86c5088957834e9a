"""The refusal of a configuration value, and the words of its one-line message:
``<field>: <problem> (got <value>; allowed <range>)``, the field as a dotted path."""

import difflib

_NO_VALUE = object()


class FieldError(ValueError):
    """A refused value: ``path`` (below the model that raises it), the problem, the value and the
    admissible range. pydantic keeps it as the cause of its error, so ``explain`` can locate it fully."""

    def __init__(self, path, problem: str, value=_NO_VALUE, allowed: str | None = None):
        self.path, self.problem, self.value, self.allowed = tuple(path), problem, value, allowed
        super().__init__(self.line())

    def at(self, prefix) -> "FieldError":
        """The same error, located below ``prefix``."""
        return FieldError(tuple(prefix) + self.path, self.problem, self.value, self.allowed)

    def line(self) -> str:
        notes = [f"got {_show(self.value)}"] if self.value is not _NO_VALUE else []
        notes += [f"allowed {self.allowed}"] if self.allowed else []
        where = _dotted(self.path)
        text = f"{where}: {self.problem}" if where else self.problem
        return f"{text} ({'; '.join(notes)})" if notes else text


def _dotted(path) -> str:
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _show(value) -> str:
    if isinstance(value, dict):
        return "a table"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _num(v) -> str:
    return f"{v:.6g}"


def closest(name, choices) -> str | None:
    """The one of ``choices`` closest to ``name``, or None; case is ignored, so ``PID`` finds ``pid``."""
    by_lower = {str(c).lower(): str(c) for c in choices}
    close = difflib.get_close_matches(str(name).lower(), list(by_lower), n=1)
    return by_lower[close[0]] if close else None


def _unknown(path, choices, what="key", given=_NO_VALUE) -> FieldError:
    """Refuse an unknown name (``given``, else the last element of ``path``), suggesting the closest
    of ``choices``."""
    close = closest(path[-1] if given is _NO_VALUE else given, choices)
    hint = f"; did you mean {close!r}?" if close else ""
    return FieldError(path, f"unknown {what}{hint}", given, ", ".join(map(str, choices)) or "none")
