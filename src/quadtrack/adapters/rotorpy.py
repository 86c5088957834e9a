"""quadtrack's controllers flown in RotorPy (rotorpy 3.0.0), and the seed vehicle as RotorPy's parameters.

RotorPy (``pip install 'quadtrack[crosscheck]'``) is a Python quadrotor simulator of its own: a rigid
body with rotor lag, rotor drag, parasitic drag and translational lift. This module joins it to
quadtrack without importing it (it only speaks RotorPy's dictionaries):

- ``seed_vehicle_params()``: RotorPy's ``quad_params`` of the seed vehicle (m = 2 kg, L = 0.2 m, the
  seed's inertia and allocation: rotor r1..r4 of RotorPy is the seed's F1..F4, ``SEED_ROTORS``);
- ``plant_section(quad_params)``: the same vehicle as quadtrack's ``[plant]`` section;
- ``measurement_of(state, psi_prev)`` and ``reference_of(flat_output)``: RotorPy's state and flat outputs
  as quadtrack's measurement (layout MS_*) and reference rows;
- ``Controller(quad_params, controller)``: any quadtrack controller as a RotorPy controller,
  ``update(t, state, flat_output) -> control dict``.
"""

import math

import numpy as np

from .. import units
from ..layout import DG_ATT, MS_EULER, MS_EULER_RATE, MS_OMEGA, MS_POS, MS_R, MS_VEL, N_MEAS, ST_OK
from ..model.allocation import mixer

# The seed vehicle (seed paper; quadtrack's [plant] defaults) and how RotorPy writes it.
_ARM = 0.2
K_ETA = 1e-5
"""Rotor thrust coefficient (N/(rad/s)^2): hover of 2 kg at about 700 rad/s."""
ROTOR_SPEED_MAX = math.sqrt(15.0 / K_ETA)
"""Top rotor speed (rad/s): the shared rotor budget's 15 N (control.presets.ROTOR_BUDGET)."""
SEED_ROTORS = {
    # seed rotor F1..F4 -> RotorPy rotor r1..r4: position (body frame: x forward, z up) and direction
    # (sign of the reaction torque about body z); RotorPy's f_to_TM is then the seed's allocation.
    "r1": ((_ARM, 0.0, 0.0), -1.0),
    "r2": ((0.0, -_ARM, 0.0), 1.0),
    "r3": ((-_ARM, 0.0, 0.0), -1.0),
    "r4": ((0.0, _ARM, 0.0), 1.0),
}
SEED_ROTOR_AERO = {
    # PLACEHOLDER until /work/notes/seed-vehicle.md: RotorPy's hummingbird values
    "tau_m": 0.005,
    "c_Dx": 0.5e-2,
    "c_Dy": 0.5e-2,
    "c_Dz": 1e-2,
    "k_d": 1.19e-4,
    "k_z": 2.32e-4,
    "k_h": 3.39e-3,
    "k_flap": 0.0,
}
"""Rotor lag (s) and aerodynamic coefficients of the seed vehicle, RotorPy's names and units; the same
numbers as quadtrack's rigid-body plant of the seed vehicle."""
HUMMINGBIRD_ATTITUDE_GAINS = {"kp_att": 544.0, "kd_att": 46.64, "k_w": 1.0, "k_v": 10.0}
"""RotorPy's hummingbird gains for its attitude loops (SE3Control, and the Multirotor's own loops of the
higher control abstractions). RotorPy multiplies them by the inertia (moment = J (-kp_att e_R -
kd_att e_w)), so carried over unchanged they give the seed vehicle the hummingbird's closed-loop attitude
error dynamics: the gains as torques are scaled by the inertia ratio."""


def seed_vehicle_params() -> dict:
    """RotorPy's ``quad_params`` of the seed vehicle: mass, inertia, the seed's rotor layout and
    directions (``SEED_ROTORS``), k_eta = 1e-5, k_m = L k_eta (the seed's yaw row), rotor speeds
    0..1224.7 rad/s (0..15 N a rotor), rotor lag and aerodynamics (``SEED_ROTOR_AERO``)."""
    p = units.as_config("ppstsmc").plant
    return {
        "mass": p.mass,
        "Ixx": p.ix,
        "Iyy": p.iy,
        "Izz": p.iz,
        "Ixy": 0.0,
        "Iyz": 0.0,
        "Ixz": 0.0,
        "num_rotors": 4,
        "rotor_radius": 0.1,
        "rotor_pos": {name: np.array(pos) for name, (pos, _) in SEED_ROTORS.items()},
        "rotor_directions": np.array([d for _, d in SEED_ROTORS.values()]),
        "rI": np.zeros(3),
        "k_eta": K_ETA,
        "k_m": _ARM * K_ETA,
        "rotor_speed_min": 0.0,
        "rotor_speed_max": ROTOR_SPEED_MAX,
        "motor_noise_std": 0.0,
        **SEED_ROTOR_AERO,
        **HUMMINGBIRD_ATTITUDE_GAINS,
    }


ROTORPY_GRAVITY = 9.81
"""RotorPy's gravity (m/s^2), hard-coded in its Multirotor and SE3Control (the seed uses 9.8)."""


def plant_section(quad_params: dict, gravity: float = ROTORPY_GRAVITY) -> dict:
    """quadtrack's ``[plant]`` section of the four-rotor vehicle ``quad_params``: mass, the principal
    inertia, the arm (distance of rotor r1 to the centre of mass), the yaw coefficient k_m / k_eta, rotor
    thrust limits k_eta w^2 at RotorPy's speed limits, and RotorPy's gravity."""
    k_eta = quad_params["k_eta"]
    return {
        "mass": quad_params["mass"],
        "gravity": gravity,
        "ix": quad_params["Ixx"],
        "iy": quad_params["Iyy"],
        "iz": quad_params["Izz"],
        "arm": float(np.linalg.norm(quad_params["rotor_pos"]["r1"])),
        "yaw_coefficient": quad_params["k_m"] / k_eta,
        "rotor_min": k_eta * quad_params["rotor_speed_min"] ** 2,
        "rotor_max": k_eta * quad_params["rotor_speed_max"] ** 2,
    }


def allocation(quad_params: dict) -> np.ndarray:
    """RotorPy's allocation f_to_TM (4 x 4): collective thrust and body moments (N, N m) from the rotor
    thrusts, built as RotorPy builds it (all rotors along body z)."""
    pos = np.array([quad_params["rotor_pos"][k] for k in quad_params["rotor_pos"]], dtype=np.float64)
    moments = np.cross(pos, (0.0, 0.0, 1.0))[:, :2].T
    k = quad_params["k_m"] / quad_params["k_eta"]
    return np.vstack((np.ones(len(pos)), moments, k * np.asarray(quad_params["rotor_directions"], dtype=np.float64)))


def rotation_of_quaternion(q) -> np.ndarray:
    """The rotation matrix (body to world) of the unit quaternion ``q`` = (i, j, k, w), scalar last as
    in RotorPy (normalised first)."""
    x, y, z, w = np.asarray(q, dtype=np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)],
            [2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)],
            [2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)],
        ]
    )


def quaternion_of_euler(phi: float, theta: float, psi: float) -> np.ndarray:
    """The unit quaternion (i, j, k, w), scalar last as in RotorPy, of R = Rz(psi) Ry(theta) Rx(phi)."""
    cx, sx = math.cos(0.5 * phi), math.sin(0.5 * phi)
    cy, sy = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cz, sz = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return np.array(
        [
            sx * cy * cz - cx * sy * sz,
            cx * sy * cz + sx * cy * sz,
            cx * cy * sz - sx * sy * cz,
            cx * cy * cz + sx * sy * sz,
        ]
    )


def measurement_of(state: dict, psi_prev: float = 0.0) -> np.ndarray:
    """quadtrack's measurement (layout MS_*) of RotorPy's ``state`` (x, v, q scalar last, w body rates).

    The ZYX Euler angles of R = Rz(psi) Ry(theta) Rx(phi) are phi = atan2(R21, R22),
    theta = -asin(R20), psi = atan2(R10, R00), with psi unwrapped to within pi of ``psi_prev``; their
    rates are W(eta)^-1 omega (omega = W(eta) eta' for body rates omega)."""
    r = rotation_of_quaternion(state["q"])
    phi = math.atan2(r[2, 1], r[2, 2])
    theta = -math.asin(min(1.0, max(-1.0, r[2, 0])))
    psi = math.atan2(r[1, 0], r[0, 0])
    psi += 2.0 * math.pi * round((psi_prev - psi) / (2.0 * math.pi))
    p, q, w = (float(v) for v in state["w"])
    cf, sf, ct = math.cos(phi), math.sin(phi), math.cos(theta)
    spin = (q * sf + w * cf) / ct  # psi' from omega = W(eta) eta'
    out = np.zeros(N_MEAS)
    out[MS_POS : MS_POS + 3] = state["x"]
    out[MS_EULER : MS_EULER + 3] = phi, theta, psi
    out[MS_VEL : MS_VEL + 3] = state["v"]
    out[MS_EULER_RATE : MS_EULER_RATE + 3] = p + spin * math.sin(theta), q * cf - w * sf, spin
    out[MS_OMEGA : MS_OMEGA + 3] = p, q, w
    out[MS_R : MS_R + 9] = r.ravel()
    return out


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
    ``seed_vehicle_params()`` the identity. The control dict holds ``cmd_motor_thrusts`` (N),
    ``cmd_motor_speeds`` (rad/s, sign(f) sqrt(|f| / k_eta), as RotorPy converts thrusts), and
    ``cmd_thrust`` and ``cmd_moment`` (N, N m): the control abstractions cmd_motor_speeds,
    cmd_motor_thrusts and cmd_ctbm; and ``cmd_q``, the attitude the inner loop tracks (phi_d, theta_d,
    psi_d), which RotorPy's ``Environment`` records. When the law gives up (``status`` not ST_OK) the commands are NaN;
    ``terminate`` is then the exit status for RotorPy's ``Environment.run(terminate=...)``.
    """

    def __init__(self, quad_params: dict, controller="ppstsmc"):
        if not isinstance(controller, units.Controller):
            config = units.as_config(controller).model_dump()
            controller = units.Controller({**config, "plant": plant_section(quad_params)})
        self.controller = controller
        self.dt = controller.dt
        model = controller.config.model.resolve(controller.config.plant)
        kyaw = model.arm if model.yaw_coefficient is None else model.yaw_coefficient
        self._wrench = mixer(model.arm, kyaw)  # U from the controller's rotor thrusts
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
