"""Property tests (hypothesis, budget: the ``ci`` profile of conftest.py, documented in
docs/bad-inputs.md): random admissible configurations run without an exception and give finite
results only; random inadmissible ones are refused naming the field; random bytes and random TOML as
a configuration file get a clean answer from the command line."""

import contextlib
import io
import json
import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_config_errors import LEAVES, _bounds, _models, nested, refused

from quadtrack import config as C
from quadtrack.api import simulate_grid
from quadtrack.cli import main
from quadtrack.control.cascade_slots import N_INDI_DELAY
from quadtrack.control.design import Indi
from quadtrack.control.presets import PRESETS, design
from quadtrack.core.layout import CHANNELS, STATUS_NAMES
from quadtrack.scenario.references import PARAMETERS as REF_PARAMETERS
from quadtrack.scenario.references import REFERENCE_NAMES, reference

DTS = (5e-4, 1e-3, 2e-3)


def real(low, high):
    return st.floats(low, high, allow_nan=False, allow_infinity=False)


def within(info) -> st.SearchStrategy:
    """A float inside a law parameter's bounds, kept to moderate magnitudes."""
    bounds = _bounds(info)
    low = bounds.get("ge", bounds.get("gt"))
    high = bounds.get("le", bounds.get("lt"))
    low = 0.0 if low is None else low
    margin = 1e-3 * max(1.0, abs(low))
    if high is None:
        return real(low + margin, low + 20.0)
    return real(low + margin, high - 1e-3 * max(1.0, abs(high)))


@st.composite
def law_override(draw):
    law = draw(st.sampled_from(sorted(C.LAW_PARAMS)))
    params = {p: draw(within(f)) for p, f in C.LAW_PARAMS[law].model_fields.items()}
    return {"law": law, "law_params": params}


@st.composite
def funnel(draw):
    rho0 = draw(real(0.3, 3.0))
    return {
        "rho0": rho0,
        "rhoinf": draw(real(0.01, 0.9)) * rho0,
        "kappa": draw(real(0.1, 5.0)),
        "delta_plus": draw(real(0.5, 2.0)),
        "delta_minus": draw(real(0.5, 2.0)),
    }


@st.composite
def loop_override(draw, channels, dt, euler, indi=None):
    """A loop's overrides; ``indi``: for an attitude loop, whether its preset flies INDI (None: an outer
    loop). An attitude loop flies INDI at times (with no observer: one estimate per loop), or is drawn
    out of it."""
    loop = {"funnel": {c: draw(funnel()) for c in channels}, "observer_gain": draw(real(0.0, 0.9 / dt))}
    on = indi is not None and draw(st.booleans())
    if on or indi:
        loop["indi"] = {
            "cutoff": draw(real(5.0, 300.0)) if on else 0.0,
            "tau_m": draw(real(0.0, 0.05)),
            "delay": draw(st.integers(0, N_INDI_DELAY)),
        }
    if on:
        loop["observer_gain"] = 0.0
    if draw(st.booleans()):
        loop.update(draw(law_override()))
    if euler and draw(st.booleans()):
        loop["transform"] = draw(st.sampled_from(["raw", "funnel"]))
    if draw(st.booleans()):
        loop["surface"] = {
            "c1": draw(real(0.0, 2.0)),
            "c2": draw(real(1.0, 3.0)),
            "c3": draw(real(0.5, 20.0)),
            "c4": draw(real(0.0, 5.0)),
            "a": draw(real(1.05, 1.95)),
        }
    return loop


@st.composite
def reference_config(draw):
    kind = draw(st.sampled_from(REFERENCE_NAMES))
    return {"kind": kind, "params": {p: draw(real(-2.0, 2.0)) for p in REF_PARAMETERS[REFERENCE_NAMES.index(kind)]}}


@st.composite
def disturbance_config(draw):
    kind = draw(st.sampled_from(["none", "paper", "harmonic"]))
    d = {"kind": kind, "channels": draw(st.lists(st.sampled_from(CHANNELS), unique=True))}
    if kind == "harmonic":
        d.update(
            a=draw(real(-5, 5)),
            b=draw(real(-5, 5)),
            omega=draw(real(0, 5)),
            phase=draw(real(-3, 3)),
            decay=draw(real(0, 1)),
            offset=draw(real(-3, 3)),
            t_on=draw(real(0, 1)),
        )
    return d


def _start(draw, ref, funnels, index, row):
    """A start strictly inside the funnel: -delta+ rho0 < e(0) < delta- rho0."""
    f = funnels[index]
    frac = draw(real(-0.9, 0.9))
    return ref[row, 0] + frac * f["rho0"] * (f["delta_minus"] if frac > 0 else f["delta_plus"])


@st.composite
def admissible(draw):
    """A configuration inside every admissible range, runs of 0.2 to 1 s."""
    name = draw(st.sampled_from(sorted(PRESETS)))
    euler = design(name).attitude == "euler"
    dt = draw(st.sampled_from(DTS))
    sim = {
        "dt": dt,
        "duration": draw(st.integers(round(0.2 / dt), round(1.0 / dt))) * dt,
        "substeps": draw(st.integers(1, 3)),
        "record_every": draw(st.integers(1, 5)),
    }
    plant = {
        "mass": draw(real(0.5, 5.0)),
        "ix": draw(real(1e-3, 2e-2)),
        "iy": draw(real(1e-3, 2e-2)),
        "iz": draw(real(2e-3, 4e-2)),
        "arm": draw(real(0.1, 0.4)),
    }
    if draw(st.booleans()):
        plant.update(rotor_min=draw(real(0.0, 1.0)), rotor_max=draw(real(5.0, 50.0)))
    model = {k: plant[k] * draw(real(0.8, 1.25)) for k in ("mass", "ix", "iy", "iz") if draw(st.booleans())}
    controller = {
        "name": name,
        "filter_wn": draw(real(5.0, 0.45 / dt)),
        "uz_min": draw(real(0.01, 2.0)),
        "tilt_max": draw(real(0.1, 1.5)),
        "outer": draw(loop_override(("x", "y", "z"), dt, euler)),
        "inner": draw(
            loop_override(("phi", "theta", "psi"), dt, euler, getattr(design(name).inner, "indi", Indi()).on)
        ),
    }
    ref = draw(reference_config())
    r = np.zeros((4, 3))
    reference(REFERENCE_NAMES.index(ref["kind"]), 0.0, C.ReferenceConfig(**ref).array(), r)
    outer, inner = controller["outer"]["funnel"], controller["inner"]["funnel"]
    initial = {
        "position": [_start(draw, r, outer, c, i) for i, c in enumerate(("x", "y", "z"))],
        "attitude": [draw(real(-0.5, 0.5)), draw(real(-0.5, 0.5)), _start(draw, r, inner, "psi", 3)],
        "velocity": [draw(real(-2.0, 2.0)) for _ in range(3)],
        "rates": [draw(real(-2.0, 2.0)) for _ in range(3)],
    }
    return {
        "plant": plant,
        "model": model,
        "controller": controller,
        "reference": ref,
        "disturbance": draw(disturbance_config()),
        "initial": initial,
        "simulation": sim,
    }


def _finite_or_null(value) -> bool:
    if isinstance(value, dict):
        return all(_finite_or_null(v) for v in value.values())
    if isinstance(value, (list, tuple)):
        return all(_finite_or_null(v) for v in value)
    return not isinstance(value, float) or math.isfinite(value)


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(admissible())
def test_admissible_configurations_run_and_give_finite_results(data):
    cfg = C.Config.model_validate(data)
    study = simulate_grid({"s": {"c": cfg}}, record=True)
    outcome = study.runs["s"]["c"]
    m = outcome.metrics
    json.dumps(study.to_json(), allow_nan=False)
    assert _finite_or_null(study.to_json())
    if m["status"] == "ok":
        assert not m["diverged"] and m["status_time"] is None
        assert m["valid_until"] == cfg.simulation.duration or math.isclose(m["valid_until"], cfg.simulation.duration)
    else:  # a stopped run says when, and its metrics end there
        assert m["status"] in STATUS_NAMES and m["diverged"]
        assert 0.0 <= m["status_time"] <= cfg.simulation.duration + 1e-9
        assert m["valid_until"] <= m["status_time"] + 1e-9
    for column, values in outcome.series.items():
        assert np.all(np.isfinite(values)), column


def _beyond(leaf) -> st.SearchStrategy:
    """Numbers just or far beyond one of the leaf's bounds."""
    b, options = leaf.bounds, []
    if leaf.integer:
        if "ge" in b:
            options.append(st.integers(max_value=int(b["ge"]) - 1))
        if "le" in b:
            options.append(st.integers(min_value=int(b["le"]) + 1))
        return st.one_of(options)
    if "gt" in b:
        options.append(st.floats(max_value=b["gt"], allow_nan=False, allow_infinity=False))
    if "ge" in b:
        options.append(st.floats(max_value=b["ge"], exclude_max=True, allow_nan=False, allow_infinity=False))
    if "lt" in b:
        options.append(st.floats(min_value=b["lt"], allow_nan=False, allow_infinity=False))
    if "le" in b:
        options.append(st.floats(min_value=b["le"], exclude_min=True, allow_nan=False, allow_infinity=False))
    return st.one_of(options)


NOT_NUMBERS = st.one_of(
    st.just(math.nan),
    st.just(math.inf),
    st.just(-math.inf),
    st.text(max_size=8),
    st.booleans(),
    st.lists(st.integers(), max_size=2),
    st.none(),
)


@st.composite
def inadmissible(draw):
    leaf = draw(st.sampled_from(LEAVES))
    value = draw(st.one_of(_beyond(leaf), NOT_NUMBERS) if leaf.bounds else NOT_NUMBERS)
    return leaf, value


@given(inadmissible())
def test_inadmissible_values_are_refused_naming_the_field(case):
    leaf, value = case
    if value is None and leaf.dotted.startswith(("plant.yaw", "plant.rotor", "model.")):
        return  # None means "not given" for optional fields
    assert refused(leaf.config(value)).startswith(f"{leaf.dotted}: ")


MODELS = _models()


@given(st.sampled_from(MODELS), st.text(min_size=1, max_size=12))
def test_unknown_keys_are_refused_at_every_level(where, key):
    path, model = where
    if key in model.model_fields:
        return
    assert refused(nested(path, {key: 1.0})).startswith(f"{C._dotted(path + (key,))}: unknown key")


def _answer(tmp_path, content: bytes):
    path = tmp_path / "random.toml"
    path.write_bytes(content)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(["simulate", str(path), "--quiet"])
    return status, err.getvalue()


def _clean(status, err):
    assert status in (0, 2), err
    if status == 2:
        assert err.count("\n") == 1 and err.startswith("quadtrack: ") and "Traceback" not in err, err


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=300))
def test_random_bytes_as_a_configuration_file_are_answered_cleanly(tmp_path, content):
    _clean(*_answer(tmp_path, content))


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf") if math.isinf(value) else repr(value)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return "{" + ", ".join(f"{json.dumps(k, ensure_ascii=False)} = {_toml(v)}" for k, v in value.items()) + "}"


NAMES = sorted(
    {str(p) for leaf in LEAVES for p in leaf.path}
    | {"kind", "name", "law", "transform", "params", "channels", "outer", "inner"}
)
KEYS = st.one_of(st.sampled_from(NAMES), st.text(min_size=1, max_size=6))
SCALARS = st.one_of(
    st.floats(),
    st.integers(-(10**6), 10**6),
    st.text(max_size=6),
    st.booleans(),
    st.sampled_from(REFERENCE_NAMES + tuple(PRESETS) + tuple(C.LAW_PARAMS)),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=3), st.dictionaries(KEYS, inner, max_size=3)),
    max_leaves=8,
)
SECTIONS = st.dictionaries(st.one_of(st.sampled_from(list(C.Config.model_fields)), KEYS), VALUES, max_size=4)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(SECTIONS)
def test_random_toml_as_a_configuration_file_is_answered_cleanly(tmp_path, document):
    text = "\n".join(f"{json.dumps(k, ensure_ascii=False)} = {_toml(v)}" for k, v in document.items())
    _clean(*_answer(tmp_path, text.encode("utf-8")))
