"""The controller, the plant and the reference of a configuration as objects stepped from Python.

They call the compiled units of the kernel (``simulation/entry.py``), so a Python loop of
``Plant.step`` and ``Controller.step`` is the kernel's run, bit for bit; the same ``Controller`` can be
handed measurements from another simulator or a vehicle. Arrays follow ``quadtrack.core.layout``: a
measurement is (N_MEAS,) (``measurement`` builds one), a reference (4, 3), rotor thrusts (4,).
"""

import math
import os

import numpy as np

from .config import Config, build_spec, load
from .control.modules import MODULES, N_CCFG, N_CMEMORY
from .control.presets import PRESETS
from .core.layout import (
    DG_COMMAND,
    MS_EULER,
    MS_EULER_RATE,
    MS_POS,
    MS_VEL,
    N_DIAG,
    N_MEAS,
    N_STATE,
    ST_OK,
    STATUS_NAMES,
)
from .core.validation import NONFINITE_INPUT, finite_array, finite_number, real_array, refuse_nonfinite
from .model.plants import N_PLANT_STATE, PL_PAPER
from .simulation import entry
from .simulation.kernel import CODE_REFERENCE
from .simulation.stepped import world


def as_config(config) -> Config:
    """A ``Config`` from a ``Config``, a dict of sections, a TOML path or a controller preset's name."""
    if isinstance(config, Config):
        return config
    if isinstance(config, dict):
        return Config.model_validate(config)
    if isinstance(config, str) and config in PRESETS:
        return Config.model_validate({"controller": {"name": config}})
    if not isinstance(config, str | os.PathLike):
        raise TypeError(
            "config must be a Config, a dict of sections, a TOML file's path or a preset's name, "
            f"got {type(config).__name__}"
        )
    return load(config)


def measurement(
    position=(0.0, 0.0, 0.0), attitude=(0.0, 0.0, 0.0), velocity=(0.0, 0.0, 0.0), rates=(0.0, 0.0, 0.0)
) -> np.ndarray:
    """The measurement (layout MS_*) of a vehicle at ``position`` (m) with ZYX Euler angles ``attitude``
    (phi, theta, psi; rad), ``velocity`` (m/s) and Euler-angle ``rates`` (rad/s): the rotation matrix
    and body rates derived as the paper's plant does."""
    x = np.zeros(N_STATE)
    x[MS_POS : MS_POS + 3], x[MS_EULER : MS_EULER + 3] = position, attitude
    x[MS_VEL : MS_VEL + 3], x[MS_EULER_RATE : MS_EULER_RATE + 3] = velocity, rates
    out = np.zeros(N_MEAS)
    entry.plant_reset(PL_PAPER, x, np.zeros(N_PLANT_STATE), out)
    return out


class Controller:
    """The controller of a configuration (or a preset's name), stepped one control period at a time.

    ``reset(measurement, t=0.0)`` starts it; ``step(t, measurement, reference)`` returns the rotor
    thrust commands (4,) for that instant and advances ``state`` (layout CS_*) by the configuration's
    control period ``dt``. After each step ``diagnostics`` (layout DG_*) holds s, d_hat, the funnel and
    the attitude references, and ``status`` is ST_OK or why the law gave up (the thrusts are then NaN).
    ``command`` is what it hands the vehicle on its ``interface`` (``[controller] interface``): the rotor
    thrusts, or the collective thrust (N) and the attitude (rad) or the body rates (rad/s) a flight stack
    takes from an offboard computer; the thrusts ``step`` returns are then those of the vehicle firmware's
    model (``control/firmware.py``), what the simulation flies.
    ``code`` is its compiled controller (``control/modules.py``) and ``params`` its parameter row.
    """

    def __init__(self, config="ppstsmc"):
        self.config = as_config(config)
        spec = build_spec(self.config)
        self.dt = self.config.simulation.dt
        self.code = spec.structure.controller
        self.interface = self.config.controller.interface
        self.params = spec.params
        # a controller that holds no funnel of its own reports the prescribed one, as in the kernel
        self._funnel = None if MODULES[self.code].REPORTS_FUNNEL else spec.funnel
        self.settings = np.zeros(N_CCFG)
        entry.controller_setup(self.code, self.params, spec.model, self.dt, self.settings)
        self.state = np.zeros(N_CMEMORY)
        self.diagnostics = np.full(N_DIAG, math.nan)
        self.status = ST_OK
        self._f = np.full(4, math.nan)

    @property
    def status_name(self) -> str:
        """The name of ``status`` (``layout.STATUS_NAMES``)."""
        return STATUS_NAMES[self.status]

    @property
    def command(self) -> np.ndarray:
        """The last step's command on ``interface`` (4,): rotor thrusts (N); (T, phi, theta, psi) in N and rad;
        or (T, p, q, r) in N and rad/s. NaN before the first step and after a law gave up."""
        if self.status != ST_OK:
            return np.full(4, math.nan)
        if self.interface == "rotors":
            return self._f.copy()
        return self.diagnostics[DG_COMMAND : DG_COMMAND + 4].copy()

    def reset(self, measurement, t: float = 0.0) -> None:
        """Start at time t for a vehicle measured ``measurement``: integrals at 0, command filter on the
        measured roll and pitch, observers at rest (d_hat = 0)."""
        meas = finite_array("measurement", measurement, (N_MEAS,))
        entry.controller_reset(self.code, self.params, self.settings, self.state, meas, finite_number("t", t))
        self.status = ST_OK

    def step(self, t: float, measurement, reference) -> np.ndarray:
        """Rotor thrust commands (N) at time t for ``measurement`` (N_MEAS,) and ``reference`` (4, 3)."""
        meas, ref = real_array("measurement", measurement, (N_MEAS,)), real_array("reference", reference, (4, 3))
        code = entry.controller_step(
            self.code,
            self.params,
            self.settings,
            self.state,
            finite_number("t", t),
            meas,
            ref,
            self._f,
            self.diagnostics,
        )
        if code == NONFINITE_INPUT:
            refuse_nonfinite(measurement=meas, reference=ref)
        if self._funnel is not None:
            entry.monitor_prescribe(t, self._funnel, self.diagnostics)
        self.status = int(code)
        return self._f.copy() if self.status == ST_OK else np.full(4, math.nan)


class Plant:
    """The plant of a configuration (its vehicle, rotor limits and disturbance), one control period at
    a time on its own clock t = k dt: ``reset()`` and ``step(thrusts)`` return the true measurement
    (layout MS_*). It steps as the kernel does (``simulation/step.py``), without the monitor's funnels:
    after each step ``status`` is ST_OK, or ``non_finite_state`` / ``state_limit`` when the state left
    the monitor's sanity limits, and a plant so stopped steps no further until ``reset()``."""

    def __init__(self, config=None):
        self.config = as_config(Config() if config is None else config)
        self._spec = build_spec(self.config)
        settings = self.config.simulation.settings()
        self.dt = settings.dt
        self._world = world(self._spec, settings)
        self._vehicle = entry.run_vehicle(self._world.delay, False)
        self._idle = entry.run_unjudged()
        self.state, self.measurement = self._vehicle.ps, self._vehicle.meas
        self.thrusts, self.inputs = self._vehicle.f, self._vehicle.u  # what the rotors gave; the U asked of them
        self.disturbance = self._vehicle.d  # the channel disturbances now (carried from step to step)
        self.k = 0  # control steps since the reset
        self.reset()

    @property
    def t(self) -> float:
        """The plant's time, k dt (a product, as in the kernel, not a sum that drifts)."""
        return self.k * self.dt

    def reset(self) -> np.ndarray:
        """Back to the configured initial state at t = 0; returns its measurement."""
        entry.run_start(self._world, self._vehicle, self._spec.x0)
        self.k, self.status = 0, ST_OK
        return self.measurement.copy()

    @property
    def status_name(self) -> str:
        """The name of ``status`` (``layout.STATUS_NAMES``)."""
        return STATUS_NAMES[self.status]

    def step(self, thrusts) -> np.ndarray:
        """Apply the rotor thrust commands ``thrusts`` (4,) at the plant's time t for one control period;
        returns the measurement at t + dt. The rotors clip the commands to the plant's limits
        (``thrusts`` and ``inputs`` say what they gave)."""
        f_cmd = finite_array("thrusts", thrusts, (4,))
        if self.status != ST_OK:
            raise RuntimeError(f"the plant stopped at t = {self.t:g} s ({self.status_name}); reset() it first")
        code = entry.run_act(
            self._world, self._vehicle, self._idle, self.k, self.k + 1, _NO_REFERENCE, f_cmd, _NO_DIAG, ST_OK
        )
        if code != ST_OK:
            raise ValueError(f"thrusts {f_cmd} ask the rotors for non-finite inputs; give 4 finite rotor thrusts (N)")
        self.k += 1
        self.status = int(entry.monitor_status(self.measurement))
        return self.measurement.copy()


_NO_REFERENCE, _NO_DIAG = np.zeros((4, 3)), np.full(N_DIAG, np.nan)
"""What ``Plant.step`` hands the step for a controller's reference and diagnostics (unused without the monitor)."""


class Reference:
    """The reference trajectory of a configuration: ``reference(t)`` is (4, 3), rows x, y, z, psi and
    columns value, rate, acceleration."""

    def __init__(self, config=None):
        self.config = as_config(Config() if config is None else config)
        spec = build_spec(self.config)
        self._code, self._params = spec.structure[CODE_REFERENCE], spec.ref

    def __call__(self, t: float) -> np.ndarray:
        out = np.zeros((4, 3))
        entry.reference_at(self._code, finite_number("t", t), self._params, out)
        return out
