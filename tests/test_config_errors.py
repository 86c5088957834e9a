"""Every field of the configuration is checked: each bound, each type, NaN and infinities, unknown keys
at every level with the closest name suggested, and the cross-field rules (funnel at t = 0, Euler
step limits, whole number of steps). The catalogue of fields is walked from the models themselves, so
a field added later is covered without a new test."""

import math
from typing import get_args, get_origin

import numpy as np
import pytest
from pydantic import BaseModel, ValidationError

from quadtrack import config as C
from quadtrack.control.presets import PRESETS, design
from quadtrack.control.reaching import PARAMETERS, REACHING_NAMES
from quadtrack.core import layout as L
from quadtrack.scenario.disturbances import DISTURBANCES
from quadtrack.scenario.references import DEFAULTS, REFERENCE_NAMES, reference

HARMONIC = DISTURBANCES.by_name("harmonic")
LOOP_CHANNELS = {"outer": ("x", "y", "z"), "inner": ("phi", "theta", "psi")}


def nested(path, value) -> dict:
    """{"a": {"b": value}} for path ("a", "b")."""
    for part in reversed(path):
        value = {part: value}
    return value


def inside(info) -> float:
    """A value inside the bounds of a field (a law parameter)."""
    b = _bounds(info)
    low = b.get("gt", b.get("ge"))
    high = b.get("lt", b.get("le"))
    if low is not None and high is not None:
        return 0.5 * (low + high)
    return (low if low is not None else 0.0) + 0.5


def _bounds(info) -> dict:
    return {
        k: getattr(m, k) for m in info.metadata for k in ("gt", "ge", "lt", "le") if getattr(m, k, None) is not None
    }


def valid_law_params(law: str) -> dict:
    return {p: inside(f) for p, f in C.LAW_PARAMS[law].model_fields.items()}


class Leaf(BaseModel):
    """A number of the configuration: its path, its bounds and the settings it needs (a law's other
    parameters), and whether it is an integer."""

    path: tuple
    bounds: dict
    base: dict = {}
    integer: bool = False
    length: int = 3  # of the tuple an element belongs to

    def config(self, value) -> dict:
        if isinstance(self.path[-1], int):  # an element of a tuple, the others at 0 (inside every tuple's range)
            elements = [0.0] * self.length
            elements[self.path[-1]] = value
            return C._merge(self.base, nested(self.path[:-1], elements))
        return C._merge(self.base, nested(self.path, value))

    @property
    def dotted(self) -> str:
        return C._dotted(self.path)


def _walk(model, prefix, base=None):
    for name, info in model.model_fields.items():
        ann = C._strip(info.annotation)
        path = prefix + (name,)
        if C._is_model(ann):
            yield from _walk(ann, path, base)
        elif ann in (float, int):
            yield Leaf(path=path, bounds=_bounds(info), base=base or {}, integer=ann is int)
        elif get_origin(ann) is tuple:
            elements = get_args(ann)
            for i, element in enumerate(elements):
                bounds = {k: v for f in get_args(element)[1:] for k, v in _bounds(f).items()}
                yield Leaf(path=path + (i,), bounds=bounds, base=base or {}, length=len(elements))


def leaves() -> list:
    """Every number of a configuration, the loop overrides and every law's parameters included."""
    out = list(_walk(C.Config, ()))
    for loop, channels in LOOP_CHANNELS.items():
        out += _walk(C.SurfaceConfig, ("controller", loop, "surface"))
        for c in channels:
            out += _walk(C.FunnelConfig, ("controller", loop, "funnel", c))
        info = C.LoopConfig.model_fields["observer_gain"]
        out.append(Leaf(path=("controller", loop, "observer_gain"), bounds=_bounds(info)))
        for law in C.LAW_PARAMS:
            base = {"controller": {loop: {"transform": "raw", "law": law, "law_params": valid_law_params(law)}}}
            out += _walk(C.LAW_PARAMS[law], ("controller", loop, "law_params"), base)
    return out


LEAVES = leaves()


def refused(data) -> str:
    with pytest.raises(ValidationError) as info:
        C.Config.model_validate(data)
    return C.explain(info.value)


def outside(leaf: Leaf) -> list:
    """Values just beyond each bound of ``leaf``."""
    eps = lambda v: 1e-6 * max(1.0, abs(v))  # noqa: E731
    b, values = leaf.bounds, []
    if "gt" in b:
        values.append(b["gt"])
    if "ge" in b:
        values.append(b["ge"] - (1 if leaf.integer else eps(b["ge"])))
    if "lt" in b:
        values.append(b["lt"])
    if "le" in b:
        values.append(b["le"] + (1 if leaf.integer else eps(b["le"])))
    return [int(v) if leaf.integer else float(v) for v in values]


def test_the_catalogue_covers_the_configuration():
    paths = {leaf.dotted for leaf in LEAVES}
    assert len(LEAVES) > 100
    for expected in (
        "plant.mass",
        "simulation.dt",
        "initial.position[0]",
        "controller.outer.surface.a",
        "controller.inner.funnel.psi.rho0",
        "controller.outer.law_params.beta",
        "controller.inner.law_params.delta0",
        "controller.outer.observer_gain",
    ):
        assert expected in paths


def test_every_reaching_law_has_parameter_ranges_named_as_the_law():
    assert set(C.LAW_RANGES) == set(REACHING_NAMES)
    for law, names in zip(REACHING_NAMES, PARAMETERS):
        assert tuple(C.LAW_RANGES[law]) == names
        for p, info in C.LAW_PARAMS[law].model_fields.items():
            assert _bounds(info), f"{law}.{p} has no range"


# Numbers deliberately free: the rotor floors, the disturbance parameters its registry record declares free
# (phases, offsets and amplitudes, any sign), the psi of the initial attitude (any angle; its funnel bounds
# it), positions and rates bounded only by sanity limits.
FREE = (
    {"plant.rotor_min", "model.rotor_min"}
    | {f"plant.wind.mean[{i}]" for i in range(3)}
    | {f"disturbance.{p.name}" for p in HARMONIC.parameters if p.free}
)


def test_every_number_has_a_range_or_is_declared_free():
    for leaf in LEAVES:
        if leaf.dotted in FREE or leaf.path[0] == "initial":
            continue
        assert leaf.bounds, f"{leaf.dotted} has no admissible range"


@pytest.mark.parametrize("leaf", [leaf for leaf in LEAVES if leaf.bounds], ids=lambda leaf: leaf.dotted)
def test_values_beyond_a_bound_are_refused_naming_field_value_and_range(leaf):
    for value in outside(leaf):
        message = refused(leaf.config(value))
        assert message.startswith(f"{leaf.dotted}: out of range (got {value!r}; allowed ")


@pytest.mark.parametrize("leaf", LEAVES, ids=lambda leaf: leaf.dotted)
def test_non_numbers_nan_and_infinities_are_refused(leaf):
    bad = [float("nan"), float("inf"), -float("inf"), "1.0", True, [1.0]] + ([1.5] if leaf.integer else [])
    for value in bad:
        message = refused(leaf.config(value))
        assert message.startswith(f"{leaf.dotted}: not a "), (value, message)
        assert "allowed" in message


def _models():
    """(path, model) of every table a configuration can have, the overrides included."""
    out = [((), C.Config)] + [((name,), C._strip(f.annotation)) for name, f in C.Config.model_fields.items()]
    for loop, channels in LOOP_CHANNELS.items():
        out += [(("controller", loop), C.LoopConfig), (("controller", loop, "surface"), C.SurfaceConfig)]
        out += [(("controller", loop, "funnel", channels[0]), C.FunnelConfig)]
        out += [(("controller", loop, "law_params"), C.LAW_PARAMS["exp_super_twisting"])]
    return out


@pytest.mark.parametrize("path,model", _models(), ids=lambda v: C._dotted(v) if isinstance(v, tuple) else "")
def test_unknown_keys_are_refused_with_the_closest_name_at_every_level(path, model):
    message = refused(nested(path, {"qqqq": 1.0}))
    assert message.startswith(f"{C._dotted(path + ('qqqq',))}: unknown key (allowed ")
    for name in model.model_fields:
        typo = name + "_"
        message = refused(nested(path, {typo: 1.0}))
        assert message.startswith(f"{C._dotted(path + (typo,))}: unknown key; did you mean {name!r}?"), message


def test_unknown_choices_suggest_the_closest():
    assert refused({"controller": {"name": "ppstsmcc"}}).startswith(
        "controller.name: unknown controller; did you mean 'ppstsmc'? (got 'ppstsmcc'; allowed "
    )
    assert refused({"controller": {"name": "PID"}}).startswith(  # case is ignored when matching
        "controller.name: unknown controller; did you mean 'pid'? (got 'PID'; allowed "
    )
    assert refused({"controller": {"outer": {"law": "super_twisting"}}}).startswith(
        "controller.outer.law: unknown choice; did you mean 'exp_super_twisting'?"
    )
    assert refused({"reference": {"kind": "circel"}}).startswith(
        "reference.kind: unknown choice; did you mean 'circle'?"
    )
    assert refused({"reference": {"kind": "circle", "params": {"radus": 1.0}}}).startswith(
        "reference.params.radus: unknown parameter of reference 'circle'; did you mean 'radius'?"
    )
    assert refused({"controller": {"inner": {"funnel": {"ps": {"rho0": 1.0}}}}}).startswith(
        "controller.inner.funnel.ps: unknown channel of this loop; did you mean 'psi'? (allowed phi, theta, psi)"
    )


def test_cross_field_rules_name_the_field_and_the_range():
    assert refused({"plant": {"rotor_min": 5.0, "rotor_max": 2.0}}) == (
        "plant.rotor_min: must be below rotor_max (got 5.0; allowed rotor_min < rotor_max = 2)"
    )
    assert refused({"controller": {"outer": {"funnel": {"y": {"rho0": 0.01}}}}}) == (
        "controller.outer.funnel.y.rho0: must be greater than rhoinf (got 0.01; allowed rho0 > rhoinf = 0.02)"
    )
    assert refused({"simulation": {"dt": 0.05, "duration": 0.01}}) == (
        "simulation.dt: longer than the run (got 0.05; allowed dt <= duration = 0.01)"
    )
    assert refused({"simulation": {"duration": 1.0005}}) == (
        "simulation.duration: not a whole number of control periods (got 1.0005; allowed a multiple of "
        "dt = 0.001, e.g. 1)"
    )
    assert refused({"simulation": {"dt": 1e-6, "duration": 200.0}}) == (
        "simulation.dt: too many plant steps (got 1e-06; allowed duration / dt x substeps <= 1e+08, so dt >= 2e-06)"
    )
    assert refused({"simulation": {"record_every": 20001}}).startswith(
        "simulation.record_every: longer than the run (got 20001; allowed 1 <= record_every <= duration / dt = 20000)"
    )
    assert refused({"disturbance": {"kind": "paper", "a": 2.0}}) == (
        "disturbance.a: is not used by kind = 'paper' (got 2.0; allowed only with kind = 'harmonic')"
    )
    assert refused({"initial": {"position": [0.0, 0.0]}}) == (
        "initial.position: wrong number of elements (got [0.0, 0.0]; allowed 3 numbers)"
    )
    assert refused({"initial": {"attitude": [1.6, 0.0, 0.0]}}) == (
        "initial.attitude[0]: beyond the physical sanity limit (got 1.6; allowed |attitude[0]| < 1.5708)"
    )


@pytest.mark.parametrize("dt", [5e-324, 1e-320, 1e-300, 1e-7, 0.0, -1e-3])
def test_subnormal_and_absurd_steps_are_refused_by_their_range(dt):
    """A step below DT_MIN is refused before the step count duration / dt is formed (it overflowed)."""
    assert C.DT_MIN == 1e-6
    assert refused({"simulation": {"dt": dt}}) == (
        f"simulation.dt: out of range (got {dt!r}; allowed 1e-06 <= dt <= 0.1)"
    )
    assert refused({"simulation": {"dt": dt, "duration": 1e-300}}).startswith("simulation.dt: out of range")
    C.Config.model_validate({"simulation": {"dt": C.DT_MIN, "duration": 1.0}})  # the bound itself is admissible


def test_a_changed_law_needs_its_own_parameters():
    assert refused({"controller": {"inner": {"law": "eerl"}}}) == (
        "controller.inner.law_params.k: missing (allowed k > 0)"
    )
    params = valid_law_params("eerl")
    cfg = C.Config.model_validate({"controller": {"inner": {"law": "eerl", "law_params": params}}})
    assert cfg.controller.design().inner.law_params == params


@pytest.mark.parametrize("loop", ["outer", "inner"])
def test_observer_gain_must_keep_its_euler_step_stable(loop):
    dt = 0.002
    ok = {"simulation": {"dt": dt}, "controller": {loop: {"observer_gain": 0.99 / dt}}}
    C.Config.model_validate(ok)
    message = refused(C._merge(ok, {"controller": {loop: {"observer_gain": 1.0 / dt}}}))
    assert message == (
        f"controller.{loop}.observer_gain: too large for the control period (got 500.0; "
        f"allowed L dt < 1, so L < 500 at dt = 0.002)"
    )


def test_command_filter_must_not_ring_at_the_control_rate():
    C.Config.model_validate(
        {
            "simulation": {"dt": 0.005},
            "controller": {"filter_wn": 99.0, "outer": {"observer_gain": 10.0}, "inner": {"observer_gain": 10.0}},
        }
    )
    message = refused({"simulation": {"dt": 0.005}, "controller": {"filter_wn": 100.0}})
    assert message.startswith("controller.filter_wn: too large for the control period (got 100.0; allowed wn dt < 0.5")


@pytest.mark.parametrize(
    "channel,field,index", [("x", "position", 0), ("y", "position", 1), ("z", "position", 2), ("psi", "attitude", 2)]
)
def test_the_initial_error_must_start_inside_its_funnel(channel, field, index):
    """-delta+ rho0 < e(0) < delta- rho0, with the paper's reference x_d(0) = y_d(0) = psi_d(0) = 0,
    z_d(0) = 0.5, and the deltas of each side."""
    loop = "inner" if channel == "psi" else "outer"
    funnel = {"rho0": 1.0, "rhoinf": 0.02, "kappa": 1.0, "delta_plus": 0.5, "delta_minus": 2.0}
    ref = 0.5 if channel == "z" else 0.0
    # the paper's funnel: one that opens from the error (free_start) admits every start, and so does a
    # loop on the raw error, which is only monitored against its funnel
    base = {"controller": {"name": "ppstsmc-robust", loop: {"funnel": {channel: funnel}}}}
    start = list(C.InitialConfig().model_dump()[field])

    def with_error(e):
        start[index] = ref + e
        return C._merge(base, {"initial": {field: list(start)}})

    for e in (-0.49, 1.99):
        C.Config.model_validate(with_error(e))
    for e in (-0.5, 2.0):
        message = refused(with_error(e))
        assert message.startswith(
            f"initial.{field}[{index}]: initial error on {channel} outside its funnel "
            f"at t = 0 (got {ref + e!r}; allowed {ref - 0.5:.6g} < {channel}(0) < "
            f"{ref + 2.0:.6g}"
        )
        assert f"controller.{loop}.funnel.{channel}" in message
        for name in ("ppstsmc", "pid"):
            C.Config.model_validate(C._merge(with_error(e), {"controller": {"name": name}}))


def test_tables_and_arrays_of_the_wrong_kind_are_refused():
    assert refused({"plant": 3}) == "plant: not a table (got 3; allowed a table of keys)"
    assert refused({"controller": {"outer": "fast"}}) == (
        "controller.outer: not a table (got 'fast'; allowed a table of keys)"
    )
    assert refused({"controller": {"outer": {"surface": 1}}}) == (
        "controller.outer.surface: not a table (got 1; allowed a table of keys)"
    )
    assert refused({"disturbance": {"kind": "harmonic", "channels": ["x", "w"]}}).startswith(
        "disturbance.channels[1]: unknown choice (got 'w'; allowed x, y, z, phi, theta, psi)"
    )


def test_a_loop_that_does_not_fit_its_preset_is_refused_in_one_line():
    geometric = [n for n in PRESETS if design(n).attitude == "geometric"]
    assert geometric
    for name in geometric:
        message = refused({"controller": {"name": name, "inner": {"transform": "funnel"}}})
        assert message.startswith("controller: geometric attitude errors need the raw transform"), message
        assert "\n" not in message


def test_every_preset_validates_with_its_defaults():
    for name in PRESETS:
        cfg = C.Config.model_validate({"controller": {"name": name}})
        assert cfg.controller.design().name == design(name).name


def test_explain_copes_with_models_it_does_not_know():
    class Foreign(BaseModel):
        n: int = 1

    with pytest.raises(ValidationError) as info:
        Foreign.model_validate({"n": "many"})
    assert C.explain(info.value) == "n: not a whole number (got 'many'; allowed an integer)"


def _file(tmp_path, data: bytes, name="c.toml"):
    path = tmp_path / name
    path.write_bytes(data)
    return path


def test_files_that_are_not_configurations_are_refused_in_one_line(tmp_path):
    cases = [
        (tmp_path / "missing.toml", "no such file"),
        (tmp_path, "is a folder, not a configuration file"),
        (_file(tmp_path, b"mass = \xff\xfe\n", "latin.toml"), "not UTF-8 text (byte 0xff at offset 7)"),
        (_file(tmp_path, b"[plant\nmass = 1\n", "broken.toml"), "not valid TOML: "),
        (_file(tmp_path, b"# " + b"x" * C.MAX_FILE_BYTES, "huge.toml"), "too large for a configuration file"),
        ("/dev/null", "not a regular file"),
    ]
    for path, problem in cases:
        with pytest.raises(C.ConfigFileError) as info:
            C.load(path)
        assert str(info.value).startswith(f"{path}: ") and problem in str(info.value)
        assert "\n" not in str(info.value)


def test_toml_nan_and_inf_literals_are_refused(tmp_path):
    for literal in ("nan", "inf", "-inf", "+nan"):
        with pytest.raises(ValidationError) as info:
            C.load(_file(tmp_path, f"[plant]\nmass = {literal}\n".encode()))
        assert C.explain(info.value).startswith(f"plant.mass: not a finite number (got {float(literal)!r}")


@pytest.mark.skipif(
    not hasattr(__import__("os"), "geteuid") or __import__("os").geteuid() == 0,
    reason="root reads files whatever their mode",
)
def test_an_unreadable_file_is_refused(tmp_path):
    path = _file(tmp_path, b"")
    path.chmod(0)
    with pytest.raises(C.ConfigFileError, match="not readable"):
        C.load(path)


def test_defaults_and_the_example_file_are_admissible():
    from pathlib import Path

    C.Config()
    examples = Path(__file__).parents[1] / "examples"
    assert C.load(examples / "model_mismatch.toml").model.mass == 2.2


# --- what a configuration leaves out ---------------------------------------------------------------


def test_rotor_max_alone_sets_a_zero_floor():
    """Rotors cannot push: a ceiling without a floor gets the floor 0, in the plant and in the model."""
    plant_only = C.Config(plant={"rotor_max": 15.0})
    spec = C.build_spec(plant_only)
    assert spec.plant[L.P_FMIN] == 0.0 and spec.model[L.P_FMIN] == 0.0
    assert plant_only.model_dump()["plant"]["rotor_min"] == 0.0  # a saved configuration shows it
    spec = C.build_spec(C.Config(model={"rotor_max": 15.0}))
    assert spec.plant[L.P_FMIN] == -math.inf and spec.model[L.P_FMIN] == 0.0
    assert C.Config(plant={"rotor_min": -1.0, "rotor_max": 15.0}).plant.rotor_min == -1.0
    assert C.build_spec(C.Config()).plant[L.P_FMIN] == -math.inf  # no limit unless one is given


@pytest.mark.parametrize("kind", ["circle", "figure_eight"])
def test_a_moving_reference_without_parameters_moves(kind):
    """The defaults draw a path, not a point, and the default start is inside its funnels (accepted)."""
    config = C.Config(reference={"kind": kind})
    spec = C.build_spec(config)
    out, path = np.zeros((4, 3)), []
    for t in np.linspace(0.0, 4 * math.pi / config.reference.params["omega"], 200):  # two laps
        reference(spec.structure.reference, t, spec.ref, out)
        path.append(out[:3, 0].copy())
    extent = np.ptp(np.array(path), axis=0)
    assert extent[0] > 0.9 and extent[1] > 0.9 and extent[2] == 0.0
    assert config.model_dump()["reference"]["params"] == DEFAULTS[REFERENCE_NAMES.index(kind)]
    # a parameter given replaces its default only
    given = C.Config(reference={"kind": kind, "params": {"omega": 0.25}}).reference.params
    assert given == {**DEFAULTS[REFERENCE_NAMES.index(kind)], "omega": 0.25}
