"""The ``[disturbance]`` table: one section per kind, each derived from a disturbance record
(``quadtrack.scenario.disturbances``): its parameters are keys of the table, ranges and defaults from the record.
``kind = "none"`` and ``"paper"`` are rows of the harmonic piece; a time series reads its samples from a
CSV file (``config/series.py``). A new disturbance record is a new kind here without more code.
"""

from typing import Annotated, Any, ClassVar, Literal, cast, get_args

import numpy as np
from pydantic import BeforeValidator, Field, PrivateAttr, TypeAdapter, ValidationError, create_model, model_validator
from pydantic_core import PydanticUndefined

from ..core import layout as L
from ..core.piece import Parameter, Piece
from ..scenario.disturbances import DISTURBANCES, SERIES_D, SERIES_N, SERIES_T
from .errors import FieldError, _num
from .explain import field_error
from .section import Real, _Section, parameter_field
from .series import read_series

NAMED_ROWS = {"none": {}, "paper": {"a": 1.0, "b": 0.5, "omega": 1.0, "decay": 0.001}}
"""The named rows of the harmonic piece, as its parameters (the others at their default): ``"none"`` is zero,
``"paper"`` the paper's d_i = sin t + 0.5 cos t exp(-0.001 t)."""
PER_CHANNEL = "one number for every listed channel, or six: x, y, z, phi, theta, psi"
"""How a parameter of a section on listed channels is given."""


class DisturbanceConfig(_Section):
    """Additive channel disturbances d_x .. d_psi (m/s^2 on x, y, z; rad/s^2 on phi, theta, psi): one kind,
    its keys the parameters of its record (``quadtrack.scenario.disturbances``)."""

    piece: ClassVar[Piece]
    kind: str

    def parameters(self) -> list:
        """The record's parameters as given, in slot order."""
        return [getattr(self, p.name) for p in self.piece.parameters]

    def array(self) -> np.ndarray:
        """The disturbance rows of the six channels (layout ``(6, N_DIST)``)."""
        raise NotImplementedError


def _number(adapter: TypeAdapter, name: str, value, at: tuple) -> float:
    """``value`` as the parameter ``name`` admits it; FieldError at ``at`` (below the field) if not."""
    try:
        return adapter.validate_python(value)
    except ValidationError as exc:
        e = field_error({**exc.errors()[0], "loc": (name, *at)})
        raise FieldError(at, e.problem, e.value, e.allowed) from None


def per_channel(p: Parameter):
    """The type of a parameter given as one number or six (``PER_CHANNEL``), each in the record's range."""
    adapter = TypeAdapter(Annotated[Real, Field(allow_inf_nan=False, **p.bounds)])

    def check(value):
        if not isinstance(value, (list, tuple)):
            return _number(adapter, p.name, value, ())
        if len(value) != L.N_CHANNEL:
            raise FieldError((), "wrong number of elements", value, PER_CHANNEL)
        return tuple(_number(adapter, p.name, v, (i,)) for i, v in enumerate(value))

    return Annotated[float | tuple[float, ...], BeforeValidator(check)]


def _on(value, channel: int) -> float:
    """A parameter's value on one channel (``value`` one number or six)."""
    return value[channel] if isinstance(value, tuple) else value


class _OnChannels(DisturbanceConfig):
    """A piece's parameters on the listed channels, each one number or six (one per channel)."""

    channels: list[Literal[L.CHANNELS]] = Field(  # type: ignore[valid-type]
        default_factory=lambda: list(L.CHANNELS),  # type: ignore[valid-type]
        description="the channels it acts on",
    )

    def array(self) -> np.ndarray:
        d = np.zeros((6, L.N_DIST))
        row = self.parameters()
        for c in self.channels:
            i = L.CHANNELS.index(c)
            d[i, : len(row)] = [_on(v, i) for v in row]
        return d


class _HarmonicKinds(_OnChannels):
    """The named rows (``NAMED_ROWS``) are kinds of the harmonic piece too; their parameters may only be left
    at their defaults."""

    @model_validator(mode="after")
    def _used(self):
        if self.kind != self.piece.name:
            for p in self.piece.parameters:
                if getattr(self, p.name) != p.default:
                    raise FieldError(
                        (p.name,),
                        f"is not used by kind = {self.kind!r}",
                        getattr(self, p.name),
                        f"only with kind = {self.piece.name!r}",
                    )
        return self

    def parameters(self) -> list:
        if self.kind in NAMED_ROWS:
            return [NAMED_ROWS[self.kind].get(p.name, p.default) for p in self.piece.parameters]
        return super().parameters()


class _StepTimes(_OnChannels):
    """A step ends after it starts."""

    @model_validator(mode="after")
    def _order(self):
        for i in range(L.N_CHANNEL):
            t_on, t_off = _on(self.t_on, i), _on(self.t_off, i)  # type: ignore[attr-defined]
            if t_off > 0.0 and not t_off > t_on:
                raise FieldError(
                    ("t_off",),
                    "must be after t_on",
                    self.t_off,
                    f"t_off > t_on = {_num(t_on)}, or 0: no end",  # type: ignore[attr-defined]
                )
        return self


class _SeriesFile(DisturbanceConfig):
    """Samples read from a CSV file, on the channels its columns name."""

    file: str = Field(
        description="CSV file: a header naming the column t (s) and any of x, y, z, phi, theta, psi (or d_x .. "
        f"d_psi), then 2 to {L.N_KNOT} rows of numbers, t strictly increasing; a relative path is taken from "
        "the configuration file's folder"
    )
    _samples: tuple = PrivateAttr()

    @model_validator(mode="after")
    def _read(self):
        self._samples = read_series(self.file)
        return self

    def array(self) -> np.ndarray:
        t, values = self._samples
        n, head = len(t), self.parameters()
        d = np.zeros((6, L.N_DIST))
        for c, v in values.items():
            row = d[L.CHANNELS.index(c)]
            row[: len(head)] = head
            row[SERIES_N] = n
            row[SERIES_T : SERIES_T + n], row[SERIES_D : SERIES_D + n] = t, v
        return d


_BASES: dict[str, tuple[type[DisturbanceConfig], tuple[str, ...]]] = {
    "harmonic": (_HarmonicKinds, ("none", "paper", "harmonic")),
    "step": (_StepTimes, ("step",)),
    "series": (_SeriesFile, ("series",)),
}
"""The section base of a record that needs more than its parameters on the listed channels, and the kinds
it is chosen by (the record's name last); any other record gets ``_OnChannels``."""
_DOCS = {
    "none": "no disturbance",
    "paper": "the paper's sin t + 0.5 cos t exp(-0.001 t)",
}


def _field(p: Parameter, on_channels: bool):
    """A parameter's key: one number or six on listed channels (the range in its description), else one."""
    if not on_channels:
        return Real, parameter_field(p)
    default = PydanticUndefined if p.default is None else p.default
    return per_channel(p), Field(default, description=p.unit or None)


def piece_section(piece: Piece) -> type[DisturbanceConfig]:
    """The section of a disturbance record: its kinds, its parameters as keys with the record's ranges."""
    base, kinds = _BASES.get(piece.name, (_OnChannels, (piece.name,)))
    names = ", ".join(f'``kind = "{k}"`` {_DOCS.get(k, piece.doc)}' for k in kinds)
    if issubclass(base, _OnChannels):
        names += f"; each parameter {PER_CHANNEL}"
    fields: dict[str, Any] = {"kind": (Literal[kinds], kinds[0])}
    fields |= {p.name: _field(p, issubclass(base, _OnChannels)) for p in piece.parameters}
    section = cast(
        type[DisturbanceConfig],
        create_model(
            f"{piece.name.capitalize()}Disturbance",
            __base__=base,
            __doc__=f"{names} (the {piece.name} record).",
            **fields,
        ),
    )
    section.piece = piece
    return section


def _sections() -> dict:
    out: dict = {}
    for piece in DISTURBANCES.pieces:
        section = piece_section(piece)
        out.update(dict.fromkeys(get_args(section.model_fields["kind"].annotation), section))
    return out


DISTURBANCE_SECTIONS = _sections()
"""The section of every kind of ``[disturbance]``, by kind."""
