"""Contract tests that walk the registry: every record of every kind of piece (error transforms, reaching
laws, references, disturbances, attitude errors) is held to the same properties, so a piece added later
is covered without a new test. Each kind only says how its functions are called on a frozen input
(``CALLS``) and how a configuration chooses it (``_choose``)."""

import dataclasses
import math
import tempfile
from pathlib import Path
from typing import Annotated

import numpy as np
import pytest
from pydantic import Field, TypeAdapter, ValidationError

from quadtrack import config as C
from quadtrack.control import cascade, funnel, geometric, reaching
from quadtrack.control.cascade_slots import G_DMINUS, G_DPLUS, G_R0, N_GAIN
from quadtrack.control.funnel import TRANSFORMS
from quadtrack.control.geometric import ATTITUDES, collective_thrust
from quadtrack.control.presets import PRESETS, design
from quadtrack.control.reaching import LAWS
from quadtrack.core.layout import M_T_STATUS, N_DIST, N_MEAS, N_REF, N_STATE
from quadtrack.model import paper_plant
from quadtrack.model.dynamics import attitude_trig, rigid_body
from quadtrack.model.plants import N_PLANT_STATE, PLANTS, workspace
from quadtrack.scenario import disturbances, references
from quadtrack.scenario.disturbances import DISTURBANCES, sources
from quadtrack.scenario.references import REFERENCES
from quadtrack.simulation import registry
from quadtrack.simulation.kernel import Structure
from quadtrack.simulation.run import SimSettings, simulate

CASCADE_KINDS = {"attitude": ATTITUDES.kind, "outer_law": LAWS.kind, "inner_transform": TRANSFORMS.kind}
"""The cascade's own pieces, chosen by codes of its parameter row (``cascade.CP_*``)."""
DOC = Path(__file__).resolve().parents[1] / "docs" / "configuration.md"
TABLES = [t for t in registry.TABLES.values() if t.kind != registry.CONTROLLERS.kind]
"""The pieces' tables; the controllers are units of another contract (tests/test_controller_units.py)."""
RECORDS = [piece for table in TABLES for piece in table.pieces]
PARAMETERS = [(piece, p) for piece in RECORDS for p in piece.parameters]


def _id(value) -> str:
    if isinstance(value, tuple):  # (piece, parameter)
        return f"{value[0].name}.{value[1].name}"
    return getattr(value, "name", None) or value.kind


def inside(piece) -> list:
    """A frozen value inside the range of each parameter of ``piece``, a different one per slot."""
    values = []
    for i, p in enumerate(piece.parameters):
        low, high = p.bounds.get("gt", p.bounds.get("ge")), p.bounds.get("lt", p.bounds.get("le"))
        if low is not None and high is not None:
            values.append(0.5 * (low + high))
        elif low is not None:
            values.append(low + 0.5 + 0.1 * i)
        elif high is not None:
            values.append(high - 0.5 - 0.1 * i)
        else:
            values.append(0.3 + 0.1 * i)
    return values


# --- how each kind is called on its frozen input: call(function, parameter values) -> outputs ----------


def _gain_row(values) -> np.ndarray:
    g = np.zeros(N_GAIN)
    g[G_DPLUS], g[G_DMINUS] = 0.8, 1.3
    g[G_R0 : G_R0 + len(values)] = values
    return g


def _transform(fn, values):
    return fn(0.12, -0.3, 0.4, (1.0, -0.5, 0.25), _gain_row(values))


def _law(fn, values):
    # |s| = 2 lies beyond the cap of the capped exponential gain at its frozen parameters (below it, that
    # law is the paper's exponential one bit for bit)
    return fn(2.0, -0.2, _gain_row(values), 0.1)


def _reference(fn, values, t=1.3):
    p, out = np.zeros(N_REF), np.full((4, 3), -7.0)
    p[: len(values)] = values
    fn(t, p, out)
    return out


DISTURBANCE_TIMES = (0.65, 1.3, 2.5)
"""Where a disturbance is evaluated: a piece that is off at one of them (a step, a chirp) is on at another."""


def _disturbance(fn, values):
    row = np.zeros(N_DIST)
    row[: len(values)] = values
    return np.array([fn(t, row) for t in DISTURBANCE_TIMES])


def _frozen_state():
    return np.linspace(-0.3, 0.4, N_STATE)


def _attitude(fn, values):
    x = np.zeros(N_MEAS)
    paper_plant.observe(_frozen_state(), attitude_trig(-0.1, 0.2, 0.3), x)
    att = np.array([[0.1, 0.2, -0.1], [-0.05, 0.1, 0.3], [0.2, 0.0, 0.1]])
    out = np.full((3, 3), -7.0)
    fn(x, att, np.zeros(18), out)
    return out


def _plant(fn, values):
    ps, dist, d = np.zeros(N_PLANT_STATE), np.full((6, N_DIST), 0.1), np.full(6, 0.2)
    paper_plant.reset(_frozen_state(), ps)
    p = C.build_spec(C.Config.model_validate({"plant": {"rotor_max": 15.0}})).plant
    fn(
        ps,
        p,
        np.array([20.0, 0.01, -0.02, 0.005]),
        0.3,
        7,
        1e-3,
        2,
        rigid_body(p),
        0,
        dist,
        sources(dist),
        d,
        workspace(),
    )
    return np.concatenate([ps, d])


CALLS = {
    TRANSFORMS.kind: _transform,
    LAWS.kind: _law,
    REFERENCES.kind: _reference,
    DISTURBANCES.kind: _disturbance,
    ATTITUDES.kind: _attitude,
    PLANTS.kind: _plant,
}


def outputs(kind, fn, values) -> list:
    """The outputs of a call as a flat list: floats, and the flags (``ok``, ``inside``) as bools."""
    out = CALLS[kind](fn, values)
    items = out if isinstance(out, tuple) else [out]
    flat = []
    for item in items:
        flat += np.asarray(item, dtype=float).ravel().tolist() if isinstance(item, np.ndarray) else [item]
    return flat


def piece_outputs(piece) -> list:
    return outputs(piece.kind, piece.function, inside(piece))


def dispatch_outputs(table, code, values) -> list:
    return outputs(table.kind, lambda *args: table.dispatch(code, *args), values)


# --- the records themselves ------------------------------------------------------------------------


def test_the_registry_holds_every_kind_and_its_derived_names():
    assert list(registry.TABLES) == [
        "controller",
        "error transform",
        "reaching law",
        "reference",
        "disturbance",
        "attitude error",
        "plant",
    ]
    assert len(RECORDS) == 21  # the pieces; the controllers are held by tests/test_controller_units.py
    assert registry.CONTROLLERS.names == ("cascade", "lqr")
    assert PLANTS.names == ("paper", "rigid_body")
    assert funnel.TRANSFORM_NAMES == ("raw", "funnel")
    assert reaching.REACHING_NAMES == (
        "exp_super_twisting",
        "eerl",
        "ifpprl",
        "pi",
        "pd",
        "capped_super_twisting",
        "gsta",
    )
    assert reaching.PARAMETERS[5] == ("k", "kp1", "kp2", "beta", "kappa_max")
    assert reaching.PARAMETERS[6] == ("k1", "k2", "beta")
    assert reaching.PARAMETERS[1] == ("k", "delta0", "alpha", "p", "e_floor")
    assert references.REFERENCE_NAMES == ("paper", "hover", "circle", "figure_eight")
    assert references.DEFAULTS[2] == {
        "radius": 0.5,
        "omega": 0.5,
        "cx": 0.0,
        "cy": 0.0,
        "z0": 0.0,
        "vz": 0.0,
        "psi": 0.0,
    }
    assert disturbances.DISTURBANCE_NAMES == ("harmonic", "step", "chirp", "series")
    assert disturbances.PARAMETERS == (
        ("a", "b", "omega", "phase", "decay", "offset", "t_on"),
        ("amplitude", "t_on", "t_off"),
        ("amplitude", "f0", "f1", "duration", "t_on"),
        ("scale", "t_on"),
    )
    assert geometric.ATTITUDE_NAMES == ("euler", "geometric")
    assert set(C.LAW_PARAMS) == set(reaching.REACHING_NAMES) == set(C.LAW_RANGES)


@pytest.mark.parametrize("table", TABLES, ids=_id)
def test_names_and_codes_are_unique_and_codes_dense_in_order(table):
    assert [p.code for p in table.pieces] == list(range(len(table.pieces)))
    assert len(set(table.names)) == len(table.pieces) >= 1
    assert {p.kind for p in table.pieces} == {table.kind}


@pytest.mark.parametrize("piece", RECORDS, ids=_id)
def test_every_piece_has_a_one_line_doc(piece):
    assert piece.doc and piece.doc == piece.doc.strip() and "\n" not in piece.doc
    assert len(piece.doc) <= 100 and piece.doc[0].islower() and not piece.doc.endswith(".")


@pytest.mark.parametrize("piece", RECORDS, ids=_id)
def test_every_parameter_has_a_range_or_is_declared_free(piece):
    assert len(set(piece.names)) == len(piece.parameters)
    for p in piece.parameters:
        b = p.bounds
        assert bool(b) != p.free, f"{piece.name}.{p.name}: a range, or declared free, not both nor neither"
        assert not ("gt" in b and "ge" in b) and not ("lt" in b and "le" in b)
        low, high = b.get("gt", b.get("ge")), b.get("lt", b.get("le"))
        assert low is None or high is None or low < high


@pytest.mark.parametrize("piece", RECORDS, ids=_id)
def test_defaults_lie_in_their_range(piece):
    assert len(piece.defaults) in (0, len(piece.parameters))  # a kind has defaults for all or none
    for p in piece.parameters:
        if p.default is not None:
            number = TypeAdapter(Annotated[float, Field(allow_inf_nan=False, **p.bounds)])
            assert number.validate_python(p.default) == p.default
    if piece.kind in (REFERENCES.kind, DISTURBANCES.kind) and piece.parameters:
        assert piece.defaults


# --- the compiled dispatch ---------------------------------------------------------------------------


@pytest.mark.parametrize("piece", RECORDS, ids=_id)
def test_the_dispatch_runs_the_record_function_and_its_output_is_finite(piece):
    table = registry.table(piece.kind)
    expected = piece_outputs(piece)
    assert dispatch_outputs(table, piece.code, inside(piece)) == expected
    assert all(math.isfinite(v) for v in expected if not isinstance(v, bool)), expected
    assert all(v is True for v in expected if isinstance(v, bool))


@pytest.mark.parametrize("table", TABLES, ids=_id)
def test_the_pieces_of_a_kind_differ_on_the_frozen_input(table):
    """So that the test above could tell a dispatch that runs another piece of the kind."""
    seen = [piece_outputs(p) for p in table.pieces]
    assert all(seen[i] != seen[j] for i in range(len(seen)) for j in range(i))


@pytest.mark.parametrize("table", TABLES, ids=_id)
def test_an_unknown_code_gives_nan_not_another_piece(table):
    values = inside(max(table.pieces, key=lambda p: len(p.parameters)))
    for code in (len(table.pieces), len(table.pieces) + 5, -1):
        got = dispatch_outputs(table, code, values)
        assert got and all(math.isnan(v) for v in got if not isinstance(v, bool)), (code, got)
        assert all(v is True for v in got if isinstance(v, bool))  # the run goes on, to a non-finite state


@pytest.mark.parametrize("piece", DISTURBANCES.pieces, ids=_id)
def test_a_disturbance_peak_bounds_the_piece_on_its_configured_rows(piece):
    dist = C.build_spec(C.Config.model_validate(_choose(piece, dict(zip(piece.names, inside(piece)))))).dist
    t = np.linspace(0.0, 5.0, 2001)
    for row in dist:
        values = np.array([piece.function(s, row) for s in t])
        assert np.max(np.abs(values)) <= piece.peak(row)
        assert np.max(np.abs(values)) >= 0.5 * piece.peak(row)  # a bound, not a loose one


def test_an_unknown_attitude_code_gives_a_nan_collective_thrust():
    x = np.zeros(N_MEAS)
    paper_plant.observe(_frozen_state(), attitude_trig(-0.1, 0.2, 0.3), x)
    assert collective_thrust(0, 19.6, 0.1, -0.1, 0.2, x) == 19.6
    assert 0.0 < collective_thrust(1, 19.6, 0.1, -0.1, 0.2, x) < 19.6
    assert math.isnan(collective_thrust(len(ATTITUDES.pieces), 19.6, 0.1, -0.1, 0.2, x))


def _flown_with_unknown_code(preset, field):
    spec = C.build_spec(C.Config(controller={"name": preset}, disturbance={"kind": "paper"}))
    if field in registry.STRUCTURE_KINDS:
        bad = spec.structure._replace(**{field: len(registry.table(registry.STRUCTURE_KINDS[field]).pieces)})
        object.__setattr__(spec, "structure", bad)  # past any Python-side check: the kernel's own answer
    else:  # a code of the cascade's own pieces, in its parameter row
        spec.params[getattr(cascade, f"CP_{field.upper()}")] = len(registry.table(CASCADE_KINDS[field]).pieces)
    return simulate(spec, SimSettings(dt=1e-3, duration=0.05), record=False)


@pytest.mark.parametrize("field", [*Structure._fields, "outer_law"])
def test_a_run_with_an_unknown_code_ends_as_a_non_finite_state(field):
    result = _flown_with_unknown_code("sta", field)  # raw-error loops: NaN reaches the rotors
    assert result.status_name(0) == "non_finite_state"
    assert result.metrics[0, M_T_STATUS] <= 1e-3  # at the first step, or the next for the plant's disturbance


@pytest.mark.parametrize("field", ["reference", "attitude"])
def test_a_funnel_loop_with_an_unknown_code_stops_at_once(field):
    """A NaN error is outside every funnel (the funnel transform says so), so the run stops at t = 0."""
    result = _flown_with_unknown_code("ppstsmc", field)
    assert result.status_name(0) != "ok" and result.metrics[0, M_T_STATUS] == 0.0


# --- the Python-side check ---------------------------------------------------------------------------


@pytest.mark.parametrize("table", TABLES, ids=_id)
def test_the_python_check_refuses_an_unknown_code_listing_the_known_ones(table):
    for piece in table.pieces:
        registry.check_code(table.kind, piece.code)
        assert registry.by_code(table.kind, piece.code) is piece is registry.by_name(table.kind, piece.name)
    known = ", ".join(f"{p.code} {p.name}" for p in table.pieces)
    for code in (len(table.pieces), -1, np.int64(7 + len(table.pieces))):
        with pytest.raises(ValueError) as info:
            registry.check_code(table.kind, code)
        assert str(info.value) == f"unknown {table.kind} code {int(code)}; known: {known}"
    with pytest.raises(ValueError) as info:
        registry.by_name(table.kind, "nothing")
    assert str(info.value) == f"unknown {table.kind} 'nothing'; known: {', '.join(table.names)}"


def test_the_check_messages_word_for_word():
    with pytest.raises(ValueError, match=r"^unknown error transform code 7; known: 0 raw, 1 funnel$"):
        registry.check_code("error transform", 7)
    with pytest.raises(
        ValueError,
        match=r"^unknown kind of piece 'rotor'; known: controller, error transform, reaching law, "
        r"reference, disturbance, attitude error, plant$",
    ):
        registry.check_code("rotor", 0)
    with pytest.raises(
        ValueError,
        match=r"^Structure\.plant: unknown plant code 7; known: 0 paper, 1 rigid_body$",
    ):
        registry.check_structure(Structure(0, 7, 1, 0))
    registry.check_structure(Structure(controller=0, plant=1, reference=3, disturbance=0))


def test_every_field_of_the_structure_has_a_kind():
    assert set(registry.STRUCTURE_KINDS) == set(Structure._fields)
    assert set(registry.STRUCTURE_KINDS.values()) | set(CASCADE_KINDS.values()) == set(registry.TABLES)


def test_build_spec_checks_the_structure(monkeypatch):
    from quadtrack.config import build

    config, seen = C.Config(), []
    monkeypatch.setattr(build, "check_structure", seen.append)
    spec = build.build_spec(config)
    assert seen == [spec.structure]


# --- the configuration -----------------------------------------------------------------------------


def _series_file() -> str:
    path = Path(tempfile.mkdtemp()) / "series.csv"
    path.write_text("t,x,z\n0,0.1,-0.2\n0.5,0.4,0.3\n2,-0.3,0.0\n", encoding="utf-8")
    return str(path)


DISTURBANCE_KEYS = {"series": {"file": _series_file()}}
"""The keys a disturbance's section needs beyond its record's parameters."""


def _loops(values: dict) -> dict:
    return {"controller": {"outer": values, "inner": values}}


def _choose(piece, values) -> dict:
    """A configuration that flies ``piece`` with parameter ``values`` (by name)."""
    if piece.kind == TRANSFORMS.kind:
        return _loops({"transform": piece.name})
    if piece.kind == LAWS.kind:
        return _loops({"transform": "raw", "law": piece.name, "law_params": values})
    if piece.kind == REFERENCES.kind:  # started on the reference, inside every funnel whatever its parameters
        r = _reference(piece.function, list(values.values()), t=0.0)
        return {
            "reference": {"kind": piece.name, "params": values},
            "initial": {"position": list(r[:3, 0]), "attitude": [0.0, 0.0, float(r[3, 0])]},
        }
    if piece.kind == DISTURBANCES.kind:
        return {"disturbance": {"kind": piece.name, **values, **DISTURBANCE_KEYS.get(piece.name, {})}}
    if piece.kind == PLANTS.kind:
        return {"plant": {"kind": piece.name}}
    preset = next(n for n in PRESETS if design(n).attitude == piece.name)  # attitude errors: by the preset
    return {"controller": {"name": preset}}


def _parameter_path(piece, name) -> tuple:
    return {
        LAWS.kind: ("controller", "outer", "law_params", name),
        REFERENCES.kind: ("reference", "params", name),
        DISTURBANCES.kind: ("disturbance", name),
    }[piece.kind]


def _flown(piece, spec) -> tuple:
    """(code, parameter values) of ``piece``'s kind as ``spec`` flies them."""
    n, p, gains = len(piece.parameters), spec.params, cascade.gain_rows(spec.params)
    return {
        TRANSFORMS.kind: lambda: ((p[cascade.CP_OUTER_TRANSFORM], p[cascade.CP_INNER_TRANSFORM]), []),
        LAWS.kind: lambda: ((p[cascade.CP_OUTER_LAW], p[cascade.CP_INNER_LAW]), list(gains[0, G_R0 : G_R0 + n])),
        REFERENCES.kind: lambda: ((spec.structure.reference,) * 2, list(spec.ref[:n])),
        DISTURBANCES.kind: lambda: ((spec.structure.disturbance,) * 2, list(spec.dist[0, :n])),
        ATTITUDES.kind: lambda: ((p[cascade.CP_ATTITUDE],) * 2, []),
        PLANTS.kind: lambda: ((spec.structure.plant,) * 2, []),
    }[piece.kind]()


@pytest.mark.parametrize("piece", RECORDS, ids=_id)
def test_the_configuration_accepts_every_registered_name_and_flies_its_code_and_slots(piece):
    values = dict(zip(piece.names, inside(piece)))
    spec = C.build_spec(C.Config.model_validate(_choose(piece, values)))
    assert _flown(piece, spec) == ((piece.code, piece.code), list(values.values()))


def _allowed(p) -> str:
    """The range of ``p`` in the words of the one-line message."""
    b = p.bounds
    low = [f"{v:.6g} {'<' if k == 'gt' else '<='} " for k, v in b.items() if k in ("gt", "ge")]
    high = [f" {'<' if k == 'lt' else '<='} {v:.6g}" for k, v in b.items() if k in ("lt", "le")]
    if low and high:
        return f"{low[0]}{p.name}{high[0]}"
    if low:
        return f"{p.name} {'>' if 'gt' in b else '>='} {b.get('gt', b.get('ge')):.6g}"
    return f"{p.name}{high[0]}"


def _beyond(p) -> list:
    b = p.bounds
    return (
        ([b["gt"]] if "gt" in b else [])
        + ([b["ge"] - 1e-6] if "ge" in b else [])
        + ([b["lt"]] if "lt" in b else [])
        + ([b["le"] + 1e-6] if "le" in b else [])
    )


def refused(data) -> str:
    with pytest.raises(ValidationError) as info:
        C.Config.model_validate(data)
    return C.explain(info.value)


def _with(piece, parameter, value) -> dict:
    """A configuration flying ``piece`` inside its ranges, but for ``parameter`` = ``value``."""
    data = _choose(piece, dict(zip(piece.names, inside(piece))))
    for part in reversed(_parameter_path(piece, parameter.name)):
        value = {part: value}
    return C._merge(data, value)


@pytest.mark.parametrize("piece,parameter", PARAMETERS, ids=_id)
def test_the_configuration_refuses_a_value_beyond_every_range_in_one_line(piece, parameter):
    dotted = C._dotted(_parameter_path(piece, parameter.name))
    if parameter.free:
        assert refused(_with(piece, parameter, math.inf)) == (
            f"{dotted}: not a finite number (got inf; allowed a finite number)"
        )
        return
    beyond = _beyond(parameter)
    assert beyond
    for value in beyond:
        assert refused(_with(piece, parameter, float(value))) == (
            f"{dotted}: out of range (got {float(value)!r}; allowed {_allowed(parameter)})"
        )


def test_a_range_message_word_for_word():
    eerl = LAWS.by_name("eerl")
    assert refused(_with(eerl, eerl.parameters[1], 1.0)) == (
        "controller.outer.law_params.delta0: out of range (got 1.0; allowed 0 < delta0 < 1)"
    )
    harmonic = DISTURBANCES.by_name("harmonic")
    assert refused(_with(harmonic, harmonic.parameters[2], -1.0)) == (
        "disturbance.omega: out of range (got -1.0; allowed omega >= 0)"
    )


# --- the generated reference -------------------------------------------------------------------------


@pytest.mark.parametrize("piece", RECORDS, ids=_id)
def test_the_configuration_reference_lists_every_piece_and_parameter(piece):
    text = DOC.read_text(encoding="utf-8")
    section = text[text.index(f"\n### {piece.kind}\n") :]
    rows = [line for line in section.splitlines() if line.startswith(f"| {piece.code} | `{piece.name}` | ")]
    assert rows, f"docs/configuration.md has no row for the {piece.kind} {piece.name!r}"
    assert rows[0].startswith(f"| {piece.code} | `{piece.name}` | {piece.doc} | ")
    for p in piece.parameters:
        assert f"`{p.name}` " in rows[0].split(f"| {piece.doc} | ")[1]
    if not piece.parameters:
        assert rows[0].endswith(" | - |")


def test_the_records_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        LAWS.pieces[0].code = 3
