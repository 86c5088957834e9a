"""The Python doors refuse what they cannot fly: every case of ``API_CASES`` raises a TypeError or
ValueError (a RuntimeError for an environment stepped before its reset) in one line naming the argument,
within ``BOUND`` seconds, and changes no state; the property tests hand each door arrays with NaN,
infinity, complex numbers, wrong shapes and dtypes and find a clean refusal or a finite result. The
table of cases is in docs/bad-inputs.md (written by ``tests/test_cli.py::test_bad_inputs_table``)."""

import math
import time

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import quadtrack
from quadtrack.core.layout import N_DIAG, N_MEAS, ST_OK, STATUS_NAMES

gym = pytest.importorskip("gymnasium")

from quadtrack.envs import TrackingEnv, TrackingVectorEnv  # noqa: E402

BOUND = 5.0
"""Seconds of CPU within which each case is refused."""

SHORT = {"simulation": {"duration": 0.02}}
"""A configuration of a few steps, for the cases that fly a controller of one's own from Python."""

_made: dict = {}


def _one(kind: str):
    """One object of each kind, made once for every case (a Controller, a Plant, an environment...)."""
    makers = {
        "controller": lambda: quadtrack.Controller("pid"),
        "plant": quadtrack.Plant,
        "rigid": lambda: quadtrack.Plant({"plant": {"kind": "rigid_body", "vehicle": "hummingbird"}}),
        "reference": quadtrack.Reference,
        "env": TrackingEnv,
        "vector": lambda: TrackingVectorEnv(2),
        "run": lambda: quadtrack.simulate(SHORT),
    }
    if kind not in _made:
        _made[kind] = makers[kind]()
    return _made[kind]


def _meas(**changes):
    m = quadtrack.measurement()
    for i, v in changes.items():
        m = m.astype(v.dtype if isinstance(v, np.ndarray) else type(v))
        m[int(i[1:])] = v
    return m


def _step(meas=None, ref=None, t=0.0):
    """Controller.step with the hover measurement and the reference at 0 unless given."""
    return lambda: _one("controller").step(
        t, quadtrack.measurement() if meas is None else meas, _one("reference")(0.0) if ref is None else ref
    )


class _Own:
    """A controller of one's own that hovers and reports ``status``, ``diagnostics`` and ``thrusts``
    as given (the contract of ``simulation/stepped.py``)."""

    def __init__(self, thrusts=(4.9, 4.9, 4.9, 4.9), **attributes):
        self.thrusts = thrusts
        self.__dict__.update(attributes)

    def reset(self, measurement, t):
        pass

    def step(self, t, measurement, reference):
        return self.thrusts


def _stopped_plant():
    plant = quadtrack.Plant()  # the paper's plant, without rotor limits
    plant.step([1e80] * 4)
    assert plant.status_name == "state_limit"
    plant.step(np.zeros(4))


def _fly(controller):
    return lambda: quadtrack.simulate(SHORT, controller=controller)


def _env_step(action, kind="env"):
    def call():
        env = _one(kind)
        env.reset(seed=0)
        env.step(action)

    return call


_NAN_REF = np.zeros((4, 3))
_NAN_REF[2, 0] = math.nan

API_CASES = [
    # (what, the call, the exception, text its message holds)
    ("Controller.step: NaN in the measurement", _step(_meas(i3=math.nan)), ValueError, "measurement must be finite"),
    ("Controller.step: +inf in the measurement", _step(_meas(i0=math.inf)), ValueError, "measurement must be finite"),
    ("Controller.step: -inf in the reference", _step(ref=np.full((4, 3), -math.inf)), ValueError, "reference must"),
    ("Controller.step: NaN in the reference", _step(ref=_NAN_REF), ValueError, "reference must be finite"),
    (
        "Controller.step: a complex measurement",
        _step(_meas(i0=np.complex128(1 + 1j))),
        TypeError,
        "measurement must be real",
    ),
    (
        "Controller.step: a measurement of strings",
        _step(np.array(["0"] * N_MEAS)),
        TypeError,
        "measurement must be real",
    ),
    (
        "Controller.step: a measurement of booleans",
        _step(np.zeros(N_MEAS, bool)),
        TypeError,
        "measurement must be real",
    ),
    (
        "Controller.step: a short measurement",
        _step(np.zeros(5)),
        ValueError,
        f"measurement must have shape ({N_MEAS},)",
    ),
    ("Controller.step: a ragged reference", _step(ref=[[0.0], [0.0, 1.0]]), TypeError, "reference must be an array"),
    (
        "Controller.step: a reference of the wrong shape",
        _step(ref=np.zeros(12)),
        ValueError,
        "reference must have shape (4, 3)",
    ),
    ("Controller.step: t = NaN", _step(t=math.nan), ValueError, "t must be finite"),
    ("Controller.step: t a string", _step(t="0.1"), TypeError, "t must be a real number"),
    ("Controller.step: t complex", _step(t=1j), TypeError, "t must be a real number"),
    (
        "Controller.reset: NaN in the measurement",
        lambda: _one("controller").reset(_meas(i1=math.nan)),
        ValueError,
        "measurement must be finite",
    ),
    (
        "Controller.reset: t = inf",
        lambda: _one("controller").reset(quadtrack.measurement(), math.inf),
        ValueError,
        "t must be finite",
    ),
    (
        "Plant.step: NaN thrusts (paper plant)",
        lambda: _one("plant").step([math.nan] * 4),
        ValueError,
        "thrusts must be finite",
    ),
    (
        "Plant.step: infinite thrusts (rigid body)",
        lambda: _one("rigid").step([math.inf] * 4),
        ValueError,
        "thrusts must be finite",
    ),
    ("Plant.step: complex thrusts", lambda: _one("plant").step(np.ones(4, complex)), TypeError, "thrusts must be real"),
    (
        "Plant.step: a plant stopped by thrusts of 1e80 N",
        _stopped_plant,
        RuntimeError,
        "the plant stopped at t = 0.001 s",
    ),
    ("Plant.step: three thrusts", lambda: _one("plant").step(np.ones(3)), ValueError, "thrusts must have shape (4,)"),
    ("Reference(t): t = NaN", lambda: _one("reference")(math.nan), ValueError, "t must be finite"),
    ("Reference(t): t a list", lambda: _one("reference")([0.0, 1.0]), TypeError, "t must be a real number"),
    ("simulate: a configuration that is a number", lambda: quadtrack.simulate(3), TypeError, "config must be a Config"),
    (
        "simulate_many: a controller factory that is not a function",
        lambda: quadtrack.simulate_many([SHORT], controller=3),
        TypeError,
        "controller must be a function",
    ),
    (
        "simulate: a controller without step",
        lambda: quadtrack.simulate(SHORT, controller=object()),
        TypeError,
        "controller must have",
    ),
    (
        "simulate: record a string",
        lambda: quadtrack.simulate(SHORT, record="no"),
        TypeError,
        "record must be True or False",
    ),
    ("own controller: status 999", _fly(_Own(status=999)), ValueError, "controller.status must be a known status code"),
    ("own controller: status -1", _fly(_Own(status=-1)), ValueError, "controller.status must be a known status code"),
    ("own controller: status a string", _fly(_Own(status="ok")), TypeError, "controller.status must be a status code"),
    (
        "own controller: diagnostics too short",
        _fly(_Own(diagnostics=np.zeros(3))),
        ValueError,
        "controller.diagnostics must",
    ),
    ("own controller: complex thrusts", _fly(_Own(np.ones(4, complex))), TypeError, "controller.step's return"),
    (
        "own controller: three thrusts",
        _fly(_Own((1.0, 2.0, 3.0))),
        ValueError,
        "controller.step's return (4 rotor thrusts)",
    ),
    (
        "Run.save: a stem starting with '.'",
        lambda: _one("run").save(".hidden"),
        ValueError,
        "stem: '.hidden' would choose",
    ),
    ("Run.save: a 200-character stem", lambda: _one("run").save("r" * 200), ValueError, "stem: 'rrr"),
    ("Run.save: a stem that is a number", lambda: _one("run").save(3), TypeError, "stem must be a path"),
    ("Run.save: an unknown kind", lambda: _one("run").save("run", kinds=("pdf",)), ValueError, "kinds must be"),
    (
        "Run.save: force a string",
        lambda: _one("run").save("run", force="yes"),
        TypeError,
        "force must be True or False",
    ),
    (
        "TrackingEnv: step before reset",
        lambda: TrackingEnv().step(np.zeros(4, np.float32)),
        RuntimeError,
        "step() before reset()",
    ),
    (
        "TrackingVectorEnv: step before reset",
        lambda: TrackingVectorEnv(2).step(np.zeros((2, 4), np.float32)),
        RuntimeError,
        "step() before reset()",
    ),
    ("TrackingVectorEnv: num_envs = 2.0", lambda: TrackingVectorEnv(2.0), TypeError, "num_envs must be a whole number"),
    ("TrackingVectorEnv: num_envs = '4'", lambda: TrackingVectorEnv("4"), TypeError, "num_envs must be a whole number"),
    ("TrackingVectorEnv: num_envs = 0", lambda: TrackingVectorEnv(0), ValueError, "num_envs out of range"),
    ("TrackingVectorEnv: num_envs = 10**9", lambda: TrackingVectorEnv(10**9), ValueError, "num_envs out of range"),
    (
        "TrackingEnv: yaw_weight = NaN",
        lambda: TrackingEnv(yaw_weight=math.nan),
        ValueError,
        "yaw_weight must be finite",
    ),
    (
        "TrackingEnv: effort_weight = inf",
        lambda: TrackingEnv(effort_weight=math.inf),
        ValueError,
        "effort_weight must be finite",
    ),
    (
        "TrackingVectorEnv: divergence_penalty = -inf",
        lambda: TrackingVectorEnv(2, divergence_penalty=-math.inf),
        ValueError,
        "divergence_penalty must be finite",
    ),
    (
        "TrackingEnv: a weight given as a string",
        lambda: TrackingEnv(yaw_weight="1"),
        TypeError,
        "yaw_weight must be a real",
    ),
    (
        "TrackingEnv: an empty rotor range",
        lambda: TrackingEnv({"plant": {"rotor_min": 20.0}}),
        ValueError,
        "the rotor range [20, 15] N of the actions is empty",
    ),
    ("TrackingEnv: reset with seed -1", lambda: TrackingEnv().reset(seed=-1), ValueError, "seed out of range"),
    ("TrackingEnv: reset with seed 2**64", lambda: TrackingEnv().reset(seed=2**64), ValueError, "seed out of range"),
    (
        "TrackingEnv: reset with seed 1.5",
        lambda: TrackingEnv().reset(seed=1.5),
        TypeError,
        "seed must be a whole number",
    ),
    ("TrackingEnv: a NaN action", _env_step(np.full(4, math.nan, np.float32)), ValueError, "actions must be finite"),
    ("TrackingEnv: an action beyond float32", _env_step(np.full(4, 1e39)), ValueError, "actions must be finite"),
    ("TrackingEnv: a complex action", _env_step(np.ones(4, complex)), TypeError, "actions must be real"),
    (
        "TrackingVectorEnv: actions of one vehicle",
        _env_step(np.zeros(4), "vector"),
        ValueError,
        "actions must have shape (2, 4)",
    ),
    (
        "TrackingEnv.action_of: NaN thrusts",
        lambda: _one("env").action_of([math.nan] * 4),
        ValueError,
        "thrusts must be finite",
    ),
]
"""The bad arguments of the Python API and what each gets."""


def warm_up() -> None:
    """One good call of every door, so that the cases' time excludes numba's first compilation (or
    cache load) of the entry points they reach."""
    c, r = _one("controller"), _one("reference")(0.0)
    c.reset(quadtrack.measurement())
    c.step(0.0, quadtrack.measurement(), r)
    for kind in ("plant", "rigid"):
        _one(kind).reset()
        _one(kind).step(np.full(4, 4.9))
        _one(kind).reset()
    quadtrack.simulate(SHORT, controller=_Own())
    _one("run")
    for kind, action in (("env", np.zeros(4, np.float32)), ("vector", np.zeros((2, 4), np.float32))):
        _one(kind).reset(seed=0)
        _one(kind).step(action)


@pytest.fixture(scope="module")
def warm():
    warm_up()


def _state_of(what: str):
    """The state a refused call must leave as it was: the controller's memory, the plant's state."""
    if what.startswith("Controller."):
        c = _one("controller")
        return c.state.copy(), c.status
    if what.startswith("Plant."):
        return tuple(_one(k).state.copy() for k in ("plant", "rigid"))
    return None


def refusal(what, call, kind, expected) -> str:
    """Run ``call`` and check it raises ``kind`` (exactly) in one line holding ``expected`` within
    ``BOUND`` s, leaving the controller's and the plant's state as they were; returns the message."""
    before = _state_of(what)
    started = time.process_time()
    with pytest.raises(Exception) as caught:  # noqa: B017, PT011 - the type is checked exactly below
        call()
    took = time.process_time() - started
    message = str(caught.value)
    assert type(caught.value) is kind, (what, type(caught.value), message)
    assert expected in message and "\n" not in message, (what, message)
    assert took < BOUND, (what, took)
    after = _state_of(what)
    if before is not None:
        for b, a in zip(before, after):
            np.testing.assert_array_equal(a, b, err_msg=what)
    return message


@pytest.mark.parametrize(("what", "call", "kind", "expected"), API_CASES, ids=[c[0] for c in API_CASES])
def test_a_bad_argument_is_refused_in_one_line_naming_it(what, call, kind, expected, tmp_path, monkeypatch, warm):
    monkeypatch.chdir(tmp_path)
    refusal(what, call, kind, expected)
    assert list(tmp_path.iterdir()) == []  # Run.save refused before writing anything


def test_a_refused_step_changes_nothing_and_the_next_good_one_is_the_same():
    """A NaN measurement refused between two good steps: the thrusts after it are those of a
    controller that never saw it (bit for bit), and its status stays ok."""
    ref, meas = quadtrack.Reference()(0.0), quadtrack.measurement(position=(0.01, 0.0, 0.0))
    a, b = quadtrack.Controller("ppstsmc"), quadtrack.Controller("ppstsmc")
    a.reset(meas)
    b.reset(meas)
    a.step(0.0, meas, ref)
    b.step(0.0, meas, ref)
    with pytest.raises(ValueError, match="measurement must be finite"):
        a.step(a.dt, _meas(i2=math.nan), ref)
    assert a.status == ST_OK
    np.testing.assert_array_equal(a.step(a.dt, meas, ref), b.step(b.dt, meas, ref))


# --- property tests: every door, arrays of any dtype, shape and values -------------------------------

DTYPES = st.sampled_from(
    [np.float64, np.float32, np.int64, np.int8, np.uint16, np.complex128, np.bool_, np.dtype("U3"), np.dtype("O")]
)
VALUES = st.floats(allow_nan=True, allow_infinity=True, width=64) | st.floats(-1e3, 1e3)


def hostile(shape):
    """Arrays of any dtype, ``shape`` or a shape near it, with NaN, infinity and huge values mixed in."""
    shapes = st.sampled_from([shape, (), (0,), (shape[0] + 1,), (*shape, 1), shape[::-1]]) | hnp.array_shapes()

    def build(dtype, shape):
        if np.dtype(dtype).kind in "UO":
            return st.just(np.full(shape, "1", dtype=dtype))
        return hnp.arrays(np.float64, shape, elements=VALUES).map(
            lambda a: _cast(a, dtype) if np.dtype(dtype).kind != "c" else a * (1 + 1j)
        )

    return st.tuples(DTYPES, shapes).flatmap(lambda ds: build(*ds))


def _cast(a, dtype):
    with np.errstate(invalid="ignore", over="ignore"):
        return (
            np.nan_to_num(a, nan=0.0, posinf=1e3, neginf=-1e3).astype(dtype)
            if np.dtype(dtype).kind in "iub"
            else a.astype(dtype)
        )


def _valid(a, shape) -> bool:
    """Whether ``a`` is what the door takes: real numbers (not bool), of ``shape``, all finite."""
    a = np.asarray(a)
    return a.dtype.kind in "fiu" and a.shape == shape and bool(np.isfinite(a.astype(np.float64)).all())


def _clean(call, valid: bool):
    """``call()`` either refuses (TypeError or ValueError, one line) or, given a valid argument, returns
    finite numbers; an invalid argument is never accepted."""
    try:
        out = call()
    except (TypeError, ValueError) as exc:
        assert "\n" not in str(exc)
        assert not valid, f"a valid argument refused: {exc}"
        return None
    assert valid, "an invalid argument accepted"
    return out


@given(meas=hostile((N_MEAS,)), ref=hostile((4, 3)))
def test_controller_step_refuses_or_returns_finite_thrusts(meas, ref):
    c = _one("controller")
    c.reset(quadtrack.measurement())
    valid = _valid(meas, (N_MEAS,)) and _valid(ref, (4, 3))
    before = c.state.copy()
    out = _clean(lambda: c.step(0.0, meas, ref), valid)
    if out is None:
        np.testing.assert_array_equal(c.state, before)  # a refusal touches nothing
    elif c.status == ST_OK:
        assert np.isfinite(out).all()
    else:
        assert np.isnan(out).all() and c.status_name in STATUS_NAMES


@given(meas=hostile((N_MEAS,)), t=VALUES)
def test_controller_reset_refuses_or_starts(meas, t):
    c = _one("controller")
    _clean(lambda: c.reset(meas, t), _valid(meas, (N_MEAS,)) and math.isfinite(t))


@given(thrusts=hostile((4,)), kind=st.sampled_from(["plant", "rigid"]))
def test_plant_step_refuses_or_stays_finite(thrusts, kind):
    plant = _one(kind)
    plant.reset()
    out = _clean(lambda: plant.step(thrusts), _valid(thrusts, (4,)))
    if out is not None and plant.status == ST_OK:
        assert np.isfinite(out).all() and np.isfinite(plant.state).all()
    elif out is not None:  # thrusts that drive the state beyond the monitor's limits stop the plant
        assert plant.status_name in ("non_finite_state", "state_limit")
        with pytest.raises(RuntimeError, match="the plant stopped at t = 0.001 s"):
            plant.step(np.zeros(4))


@given(t=VALUES | st.complex_numbers() | st.text(max_size=3) | st.booleans())
def test_reference_refuses_or_is_finite(t):
    valid = isinstance(t, float) and math.isfinite(t)
    out = _clean(lambda: _one("reference")(t), valid)
    if out is not None:
        assert np.isfinite(out).all()


@given(action=hostile((4,)))
def test_env_step_refuses_or_rewards_finitely(action):
    env = _one("env")
    env.reset(seed=0)
    with np.errstate(over="ignore"):
        valid = _valid(action, (4,)) and np.isfinite(np.asarray(action).astype(np.float32)).all()
    out = _clean(lambda: env.step(action), valid)
    if out is not None:
        assert math.isfinite(out[1]) and np.isfinite(out[0]).all()


@given(actions=hostile((2, 4)))
def test_vector_env_step_refuses_or_rewards_finitely(actions):
    env = _one("vector")
    env.reset(seed=0)
    with np.errstate(over="ignore"):
        valid = _valid(actions, (2, 4)) and np.isfinite(np.asarray(actions).astype(np.float32)).all()
    out = _clean(lambda: env.step(actions), valid)
    if out is not None:
        assert np.isfinite(out[1]).all() and np.isfinite(out[0]).all()


@given(weights=st.tuples(VALUES, VALUES, VALUES))
def test_env_weights_refused_unless_finite(weights):
    yaw, effort, penalty = weights
    _clean(lambda: TrackingEnv(yaw_weight=yaw, effort_weight=effort, divergence_penalty=penalty),
           all(map(math.isfinite, weights)))  # fmt: skip


@given(
    thrusts=hostile((4,)),
    diagnostics=st.none() | hostile((N_DIAG,)),
    status=st.integers(-3, len(STATUS_NAMES) + 3) | st.sampled_from([None, 1.0, "ok", True]),
)
def test_an_own_controllers_returns_are_checked_against_its_contract(thrusts, diagnostics, status):
    """What a controller of one's own returns: thrusts (4,) of real numbers (NaN or inf end the run as
    non-finite, a run's outcome), diagnostics (N_DIAG,) of real numbers (NaN: not reported) and a known
    status code; anything else is refused before the step goes on."""
    own = _Own(thrusts)
    if diagnostics is not None:
        own.diagnostics = diagnostics
    if status is not None:
        own.status = status

    def real(a, shape):
        return np.asarray(a).dtype.kind in "fiu" and np.shape(a) == shape

    valid = real(thrusts, (4,)) and (diagnostics is None or real(diagnostics, (N_DIAG,)))
    valid = valid and (status is None or (type(status) is int and 0 <= status < len(STATUS_NAMES)))
    run = _clean(_fly(own), valid)
    if run is not None:
        assert run.status in STATUS_NAMES
        assert run.status != "ok" or status in (None, ST_OK)
