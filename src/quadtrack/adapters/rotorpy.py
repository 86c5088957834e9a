"""quadtrack's controllers flown in RotorPy (rotorpy 3.0.0), and the paper's vehicle as RotorPy's parameters.

RotorPy (``pip install 'quadtrack[crosscheck]'``) is a Python quadrotor simulator of its own: a rigid
body with rotor lag, rotor drag, parasitic drag and translational lift. This module joins it to
quadtrack without importing it (it only speaks RotorPy's dictionaries):

- ``paper_vehicle_params()`` (``vehicle_params(name)``): RotorPy's ``quad_params`` of the paper's vehicle
  (quadtrack's vehicle presets, ``model/vehicles.py``), rotor r1..r4 of RotorPy the paper's F1..F4;
- ``plant_section(quad_params)``: RotorPy's vehicle as quadtrack's ``[plant]`` section (the rigid body);
- ``measurement_of(state, psi_prev)`` and ``reference_of(flat_output)``: RotorPy's state and flat outputs
  as quadtrack's measurement (layout MS_*) and reference rows; ``state_of`` and ``flat_output_of`` the
  other way;
- ``Controller(quad_params, controller)``: any quadtrack controller as a RotorPy controller,
  ``update(t, state, flat_output) -> control dict``; ``RotorPyController(controller, quad_params, arm,
  yaw_coefficient)`` a RotorPy controller as a quadtrack one (``quadtrack.simulate(config, controller=...)``).
"""

import math
from typing import Any

import numpy as np

from .. import objects as units
from ..core.layout import DG_ATT, MS_EULER, MS_EULER_RATE, MS_OMEGA, MS_POS, MS_R, MS_VEL, N_MEAS, ST_OK
from ..model import rotation
from ..model.allocation import mixer
from ..model.vehicles import VEHICLES
from ..model.wrench import ROTOR_DIR, ROTOR_X, ROTOR_Y

ROTORPY_GRAVITY = 9.81
"""RotorPy's gravity (m/s^2), hard-coded in its Multirotor and SE3Control (the paper uses 9.8)."""
HUMMINGBIRD_ATTITUDE_GAINS = {"kp_att": 544.0, "kd_att": 46.64, "k_w": 1.0, "k_v": 10.0}
"""RotorPy's hummingbird gains of its attitude loops (SE3Control's, and the Multirotor's own loops of the
higher control abstractions). RotorPy multiplies them by the inertia (moment = J (-kp_att e_R - kd_att
e_w)), so carried over unchanged to another vehicle they are scaled by the inertia ratio and give it the
hummingbird's closed-loop attitude error dynamics."""


def vehicle_params(vehicle: str = "paper") -> dict:
    """RotorPy's ``quad_params`` of quadtrack's vehicle preset ``vehicle`` (``model/vehicles.py``): its
    mass, inertia, rotors (k_eta, k_m, speed limits, lag tau_m) and aerodynamics, in the paper's + layout
    of quadtrack's rigid body (``model/wrench.py``): RotorPy's rotor r_i is quadtrack's F_i, at (+L, 0, 0),
    (0, -L, 0), (-L, 0, 0), (0, +L, 0) (body frame, x forward, z up) with reaction torques of sign -1, +1,
    -1, +1 about body z, so RotorPy's
    allocation f_to_TM is quadtrack's U = A F with k = k_m / k_eta. RotorPy's attitude gains are the
    hummingbird's (``HUMMINGBIRD_ATTITUDE_GAINS``)."""
    v: dict[str, Any] = VEHICLES[vehicle]
    arm, rotors, aero = v["arm"], v["rotors"], v["aero"]
    c_dx, c_dy, c_dz = aero["c_d"]
    return {
        "mass": v["mass"],
        "Ixx": v["ix"],
        "Iyy": v["iy"],
        "Izz": v["iz"],
        "Ixy": 0.0,
        "Iyz": 0.0,
        "Ixz": 0.0,
        "num_rotors": 4,
        "rotor_pos": {f"r{i + 1}": np.array([arm * ROTOR_X[i], arm * ROTOR_Y[i], 0.0]) for i in range(4)},
        "rotor_directions": np.array(ROTOR_DIR),
        "rI": np.zeros(3),
        "k_eta": rotors["k_eta"],
        "k_m": rotors["k_m"],
        "rotor_speed_min": rotors["speed_min"],
        "rotor_speed_max": rotors["speed_max"],
        "tau_m": rotors["tau_m"],
        "motor_noise_std": 0.0,
        "c_Dx": c_dx,
        "c_Dy": c_dy,
        "c_Dz": c_dz,
        "k_d": aero["k_d"],
        "k_z": aero["k_z"],
        "k_flap": aero["k_flap"],
        "k_h": aero["k_h"],
        **HUMMINGBIRD_ATTITUDE_GAINS,
    }


def paper_vehicle_params() -> dict:
    """RotorPy's ``quad_params`` of the paper's vehicle (``vehicle_params("paper")``): m = 2 kg, the paper's
    inertia, arm 0.2 m and allocation, k_eta = 1e-5, k_m = 2e-6, rotor speeds 0..1224.7 rad/s (0..15 N a
    rotor), quadtrack's stated rotor lag and aerodynamics of the paper's vehicle."""
    return vehicle_params("paper")


def plant_section(quad_params: dict, gravity: float = ROTORPY_GRAVITY, aero: bool = True) -> dict:
    """quadtrack's ``[plant]`` section of RotorPy's four-rotor vehicle ``quad_params``: the rigid body
    with its mass, principal inertia, arm (the distance of rotor r1 to the centre of mass), rotors and,
    with ``aero``, aerodynamics (without: every coefficient 0, as RotorPy's ``aero=False``), under
    RotorPy's gravity unless given. For quadtrack's rigid-body plant of the same vehicle, and for a
    controller's model of it."""
    coefficients = ("c_Dx", "c_Dy", "c_Dz", "k_d", "k_z", "k_flap", "k_h")
    c_dx, c_dy, c_dz, k_d, k_z, k_flap, k_h = (quad_params[c] if aero else 0.0 for c in coefficients)
    return {
        "kind": "rigid_body",
        "mass": quad_params["mass"],
        "gravity": gravity,
        "ix": quad_params["Ixx"],
        "iy": quad_params["Iyy"],
        "iz": quad_params["Izz"],
        "arm": float(np.linalg.norm(quad_params["rotor_pos"]["r1"])),
        "rotors": {
            "k_eta": quad_params["k_eta"],
            "k_m": quad_params["k_m"],
            "speed_min": quad_params["rotor_speed_min"],
            "speed_max": quad_params["rotor_speed_max"],
            "tau_m": quad_params["tau_m"],
        },
        "aero": {"c_d": (c_dx, c_dy, c_dz), "k_d": k_d, "k_z": k_z, "k_flap": k_flap, "k_h": k_h},
    }


def allocation(quad_params: dict) -> np.ndarray:
    """RotorPy's allocation f_to_TM (4 x 4): collective thrust and body moments (N, N m) from the rotor
    thrusts, built as RotorPy builds it (all rotors along body z)."""
    pos = np.array([quad_params["rotor_pos"][k] for k in quad_params["rotor_pos"]], dtype=np.float64)
    moments = np.cross(pos, (0.0, 0.0, 1.0))[:, :2].T
    k = quad_params["k_m"] / quad_params["k_eta"]
    return np.vstack((np.ones(len(pos)), moments, k * np.asarray(quad_params["rotor_directions"], dtype=np.float64)))


def quaternion_of_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """The unit quaternion (i, j, k, w), scalar last as in RotorPy, of R = Rz(psi) Ry(theta) Rx(phi)."""
    w, x, y, z = rotation.quaternion_from_euler(phi, theta, psi)
    return np.array([x, y, z, w])


def measurement_of(state: dict, psi_prev: float = 0.0) -> np.ndarray:
    """quadtrack's measurement (layout MS_*) of RotorPy's ``state`` (x, v, q scalar last, w body rates),
    as quadtrack's rigid body hands it out (``model/rotation.py``): R of the quaternion (normalised), its
    ZYX Euler angles with psi unwrapped to within pi of ``psi_prev``, the Euler-angle rates
    W(eta)^-1 omega, the body rates omega."""
    x, y, z, w = (float(c) for c in np.asarray(state["q"], dtype=np.float64) / np.linalg.norm(state["q"]))
    r = rotation.rotation_from_quaternion(w, x, y, z)
    phi, theta, psi = rotation.euler_from_rotation(r)
    p, q, rz = (float(c) for c in state["w"])
    out = np.zeros(N_MEAS)
    out[MS_POS : MS_POS + 3] = state["x"]
    out[MS_EULER : MS_EULER + 3] = phi, theta, rotation.unwrap(psi_prev, psi)
    out[MS_VEL : MS_VEL + 3] = state["v"]
    out[MS_EULER_RATE : MS_EULER_RATE + 3] = rotation.euler_rates(phi, theta, p, q, rz)
    out[MS_OMEGA : MS_OMEGA + 3] = p, q, rz
    out[MS_R : MS_R + 9] = r
    return out


def state_of(measurement, rotor_speeds=None) -> dict:
    """RotorPy's state of a vehicle measured ``measurement`` (layout MS_*): position, velocity, the
    quaternion of its Euler angles, its body rates, no wind, and ``rotor_speeds`` (rad/s) when given (a
    measurement does not hold them; RotorPy's vehicle needs them, its controllers do not)."""
    m = np.asarray(measurement, dtype=np.float64)
    state = {
        "x": m[MS_POS : MS_POS + 3].copy(),
        "v": m[MS_VEL : MS_VEL + 3].copy(),
        "q": quaternion_of_euler(*m[MS_EULER : MS_EULER + 3]),
        "w": m[MS_OMEGA : MS_OMEGA + 3].copy(),
        "wind": np.zeros(3),
    }
    if rotor_speeds is not None:
        state["rotor_speeds"] = np.array(rotor_speeds, dtype=np.float64)
    return state


def flat_output_of(reference) -> dict:
    """RotorPy's flat outputs of quadtrack's ``reference`` (4, 3): position, velocity, acceleration, yaw
    and its two rates (a reference has no jerk or snap: ``x_dddot`` and ``x_ddddot`` are left out)."""
    r = np.asarray(reference, dtype=np.float64)
    return {
        "x": r[:3, 0].copy(),
        "x_dot": r[:3, 1].copy(),
        "x_ddot": r[:3, 2].copy(),
        "yaw": float(r[3, 0]),
        "yaw_dot": float(r[3, 1]),
        "yaw_ddot": float(r[3, 2]),
    }


def reference_of(flat_output: dict) -> np.ndarray:
    """quadtrack's reference (4, 3) of RotorPy's ``flat_output``: rows x, y, z, psi; columns value, rate,
    acceleration (``x``, ``x_dot``, ``x_ddot``; ``yaw``, ``yaw_dot``, ``yaw_ddot``, 0 when absent)."""
    out = np.zeros((4, 3))
    for j, key in enumerate(("x", "x_dot", "x_ddot")):
        out[:3, j] = flat_output[key]
    out[3] = flat_output["yaw"], flat_output.get("yaw_dot", 0.0), flat_output.get("yaw_ddot", 0.0)
    return out


class Controller:
    """A quadtrack controller as a RotorPy controller, ``update(t, state, flat_output) -> control dict``.

    ``controller`` is a ``quadtrack.Controller`` or what it takes (a preset's name, a configuration); a
    name or a configuration is given the vehicle ``quad_params`` as its model (``plant_section``), as
    RotorPy's own controllers read their vehicle from ``quad_params``. The controller steps at its own
    control period dt, one call of RotorPy's simulator at a time: at the first call and every dt after
    it (the command is held in between), so the simulator must run at a whole multiple of 1/dt (at
    1 kHz for the presets' dt = 1 ms; RotorPy's ``Environment`` runs at 100 Hz unless given
    ``sim_rate``), else ``update`` raises ValueError. A call at a time before the previous one starts a
    new run (the controller is reset).

    The controller's rotor thrusts (its own rotor order and allocation) become the wrench U it means,
    which RotorPy's allocation of ``quad_params`` turns into RotorPy's rotor thrusts: for
    ``paper_vehicle_params()`` the identity. The control dict holds ``cmd_motor_thrusts`` (N),
    ``cmd_motor_speeds`` (rad/s, sign(f) sqrt(|f| / k_eta), as RotorPy converts thrusts), and
    ``cmd_thrust`` and ``cmd_moment`` (N, N m): the control abstractions cmd_motor_speeds,
    cmd_motor_thrusts and cmd_ctbm; and ``cmd_q``, the attitude the inner loop tracks (phi_d, theta_d,
    psi_d), which RotorPy's ``Environment`` records. When the law gives up (``status`` not ST_OK) the
    commands are NaN; ``terminate`` is then the exit status for RotorPy's ``Environment.run(terminate=...)``.
    """

    def __init__(self, quad_params: dict, controller="ppstsmc"):
        if not isinstance(controller, units.Controller):
            config = units.as_config(controller).model_dump()
            controller = units.Controller({**config, "plant": plant_section(quad_params)})
        self.controller = controller
        self.dt = controller.dt
        model = controller.config.model.resolve(controller.config.plant)
        self._wrench = mixer(model.arm, model.yaw())  # U from the controller's rotor thrusts
        self._to_rotors = np.linalg.inv(allocation(quad_params))  # RotorPy's rotor thrusts from U
        self.k_eta = quad_params["k_eta"]
        self._t_step = math.nan  # time of the last controller step (NaN: none yet)
        self._psi = 0.0
        self._command: dict = {}

    @property
    def status(self) -> int:
        """The wrapped controller's status (layout ST_*)."""
        return self.controller.status

    @property
    def diagnostics(self) -> np.ndarray:
        """The wrapped controller's diagnostics of its last step (layout DG_*)."""
        return self.controller.diagnostics

    def update(self, t: float, state: dict, flat_output: dict) -> dict:
        """RotorPy's controller call: the command at time t for ``state`` and ``flat_output``."""
        t = float(t)
        fresh = not t >= self._t_step  # the first call, or a new run
        due = fresh or t - self._t_step >= self.dt * (1.0 - 1e-6)
        if not due:
            return self._command
        if not fresh and abs(t - self._t_step - self.dt) > 1e-6 * self.dt:
            raise ValueError(
                f"RotorPy called the controller {t - self._t_step:.6g} s after its last step, not its control "
                f"period dt = {self.dt:g} s: run the simulator at a whole multiple of {1.0 / self.dt:g} Hz "
                "(Environment(..., sim_rate=...))"
            )
        meas = measurement_of(state, 0.0 if fresh else self._psi)
        self._psi = meas[MS_EULER + 2]
        if fresh:
            self.controller.reset(meas, t)
        u = self._wrench @ self.controller.step(t, meas, reference_of(flat_output))  # NaN once the law gave up
        f = self._to_rotors @ u
        self._t_step = t
        self._command = {
            "cmd_motor_thrusts": f,
            "cmd_motor_speeds": np.sign(f) * np.sqrt(np.abs(f) / self.k_eta),
            "cmd_thrust": u[0],
            "cmd_moment": u[1:],
            "cmd_q": quaternion_of_euler(*self.diagnostics[DG_ATT : DG_ATT + 3]),
        }
        return self._command

    def terminate(self, t: float, state: dict):
        """For ``Environment.run(terminate=controller.terminate)``: RotorPy's exit status for NaN commands
        once the law has given up, else None (the run goes on)."""
        if self.status == ST_OK:
            return None
        from rotorpy.simulate import ExitStatus

        return ExitStatus.NAN_VALUE


class RotorPyController:
    """A RotorPy controller (``update(t, state, flat_output) -> control dict``, such as RotorPy's
    ``SE3Control(quad_params)``) as a quadtrack controller: ``reset(measurement, t)`` and
    ``step(t, measurement, reference) -> rotor thrusts``, flown by ``quadtrack.simulate(config,
    controller=...)`` at the configuration's control period.

    The measurement becomes RotorPy's state (``state_of``, no rotor speeds), the reference its flat
    outputs (``flat_output_of``); the control dict's ``cmd_motor_thrusts`` (RotorPy's rotor order, the
    allocation of ``quad_params``) become the wrench U they produce and then quadtrack's rotor thrusts
    F = A^-1 U (the paper's layout at the plant's arm and yaw coefficient ``arm``, ``yaw_coefficient``;
    for ``paper_vehicle_params()`` the identity)."""

    def __init__(self, controller, quad_params: dict, arm: float, yaw_coefficient: float):
        self.controller = controller
        self._to_thrusts = np.linalg.solve(mixer(arm, yaw_coefficient), allocation(quad_params))

    def reset(self, measurement, t: float = 0.0) -> None:
        """Nothing: RotorPy's controller interface has no reset (a controller object serves one run)."""

    def step(self, t: float, measurement, reference) -> np.ndarray:
        """Rotor thrusts (N) at time t: the RotorPy controller's ``cmd_motor_thrusts`` in quadtrack's order."""
        command = self.controller.update(t, state_of(measurement), flat_output_of(reference))
        return self._to_thrusts @ np.asarray(command["cmd_motor_thrusts"], dtype=np.float64)
