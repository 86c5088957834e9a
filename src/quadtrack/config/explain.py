"""pydantic's errors as one line: the first error of a refused configuration, located by its dotted path,
with the field's full admissible range taken from the model, and the valid names of an unknown key."""

from contextlib import contextmanager
from typing import Annotated, Literal, Union, get_args, get_origin

from pydantic import BaseModel, ValidationError

from .errors import _NO_VALUE, FieldError, _dotted, _num, _unknown
from .section import _Section

_PROBLEMS = {
    "greater_than": "out of range",
    "greater_than_equal": "out of range",
    "less_than": "out of range",
    "less_than_equal": "out of range",
    "finite_number": "not a finite number",
    "float_type": "not a number",
    "float_parsing": "not a number",
    "int_type": "not a whole number",
    "int_parsing": "not a whole number",
    "int_from_float": "not a whole number",
    "missing": "missing",
    "model_type": "not a table",
    "dict_type": "not a table",
    "model_attributes_type": "not a table",
    "list_type": "not an array",
    "tuple_type": "not an array",
    "too_long": "wrong number of elements",
    "too_short": "wrong number of elements",
    "string_type": "not a string",
    "literal_error": "unknown choice",
}


def explain(exc: ValidationError) -> str:
    """The one-line message of a refused configuration (its first error)."""
    return field_error(dict(exc.errors()[0]), _model_named(exc.title)).line()


def field_error(err: dict, model=None) -> FieldError:
    """A pydantic error entry as a FieldError; ``model`` (the validated class, if known) gives the
    field's full admissible range and the valid names of an unknown key."""
    loc, kind, ctx = tuple(err["loc"]), err["type"], err.get("ctx") or {}
    value = err.get("input", _NO_VALUE)
    if kind in ("value_error", "assertion_error"):
        cause = ctx.get("error")
        if isinstance(cause, FieldError):
            return cause.at(loc)
        return FieldError(loc, err["msg"].removeprefix("Value error, "))
    if kind == "extra_forbidden":
        parent, _ = _field_at(model, loc[:-1])
        names = list(parent.model_fields) if _is_model(parent) else []
        return _unknown(loc, names)
    ann, info = _field_at(model, loc)
    if kind == "literal_error":
        choices = list(get_args(ann)) if get_origin(ann) is Literal else []
        return _unknown(loc, choices, "choice", value)
    if kind == "missing" and loc and isinstance(loc[-1], int):  # an array too short
        parent, _ = _field_at(model, loc[:-1])
        return FieldError(loc[:-1], "wrong number of elements", value, _allowed("too_short", parent, None, "", ctx))
    if kind == "missing":
        value = _NO_VALUE
    name = str(loc[-1]) if loc and not isinstance(loc[-1], int) else _dotted(loc[-2:]) if loc else "value"
    return FieldError(loc, _PROBLEMS.get(kind, err["msg"].lower()), value, _allowed(kind, ann, info, name, ctx))


def _allowed(kind, ann, info, name, ctx) -> str | None:
    bounds = {}
    for meta in info.metadata if info is not None else ():
        for key in ("gt", "ge", "lt", "le"):
            if getattr(meta, key, None) is not None:
                bounds[key] = getattr(meta, key)
    if not bounds:
        bounds = {k: ctx[k] for k in ("gt", "ge", "lt", "le") if k in ctx}
    low = ("<", bounds["gt"]) if "gt" in bounds else ("<=", bounds["ge"]) if "ge" in bounds else None
    high = ("<", bounds["lt"]) if "lt" in bounds else ("<=", bounds["le"]) if "le" in bounds else None
    if low and high:
        return f"{_num(low[1])} {low[0]} {name} {high[0]} {_num(high[1])}"
    if low:
        return f"{name} {low[0].replace('<', '>')} {_num(low[1])}"
    if high:
        return f"{name} {high[0]} {_num(high[1])}"
    if kind in ("too_long", "too_short", "tuple_type") and get_origin(ann) is tuple:
        return f"{len(get_args(ann))} numbers"
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return "a table of keys"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return "an integer"
    if kind in ("finite_number", "float_type", "float_parsing"):
        return "a finite number"
    return None


def _strip(ann):
    """Optional[X] and Annotated[X, ...] -> X."""
    while True:
        origin = get_origin(ann)
        if origin is Annotated:
            ann = get_args(ann)[0]
        elif origin is Union:
            args = [a for a in get_args(ann) if a is not type(None)]
            if len(args) != 1:
                return ann
            ann = args[0]
        else:
            return ann


def _is_model(ann) -> bool:
    return isinstance(ann, type) and issubclass(ann, BaseModel)


def _field_at(model, loc):
    """(annotation, FieldInfo) of the field at ``loc`` below ``model``; (None, None) if not found."""
    ann, info = model, None
    for part in loc:
        ann = _strip(ann)
        origin, args = get_origin(ann), get_args(ann)
        if _is_model(ann) and part in ann.model_fields:
            info = ann.model_fields[part]
            ann = info.annotation
        elif origin is dict:
            ann, info = args[1], None
        elif origin in (list, tuple) and isinstance(part, int) and args:
            ann, info = (args[part] if origin is tuple and part < len(args) else args[0]), None
        else:
            return None, None
    return _strip(ann), info


def _model_named(title: str):
    """Our model class called ``title`` (a ValidationError knows only the name)."""
    todo, seen = [_Section], {}
    while todo:
        cls = todo.pop()
        seen[cls.__name__] = cls
        todo.extend(cls.__subclasses__())
    return seen.get(title)


@contextmanager
def _located(prefix, model):
    """Re-raise a ValidationError of ``model`` met inside a validator as a FieldError below ``prefix``."""
    try:
        yield
    except ValidationError as exc:
        raise field_error(exc.errors()[0], model).at(prefix) from None
