"""The Crazyflies of drone-models (0.1.0) as quadtrack vehicles, and its first-principles dynamics beside
quadtrack's rigid body.

drone-models (``pip install 'quadtrack[dronemodels]'``, MIT licence) ships four Crazyflie parameter sets
identified from flight data and a first-principles quadrotor model (``drone_models.first_principles``):
rigid body, thrust and torque as quadratic polynomials of the rotor speed in RPM, a rotor lag with separate
spin-up and spin-down laws, the propellers' gyroscopic torque and a drag linear in the body-frame velocity.
This module reads its parameters without importing it and maps them to quadtrack's vehicle record
(``vehicle_record``; the shipped presets are ``model/identified.py``, written by
``tools/dronemodels_vehicles.py``), the other way for a cross-check (``model_params``), and integrates its
dynamics (``trajectory``, in a fresh interpreter with ``fresh``: drone-models refuses to be imported after
SciPy unless SciPy was imported in its array-API mode).

Frames: drone-models flies an X frame (rotors at (+-L, +-L, 0)); quadtrack the paper's + frame of the same
vehicle, its body axes turned by -45 degrees about z (``TURN``): quadtrack's rotor F_i is drone-models'
rotor i, with the same spin directions, and the hub distance is L sqrt(2).
"""

import importlib.metadata
import importlib.util
import math
import pickle
import subprocess
import sys
import tomllib
import warnings
from pathlib import Path
from typing import Any

import numpy as np

VERSION = "0.1.0"
"""The drone-models version the presets were converted from."""
NAMES = ("cf2x_L250", "cf2x_P250", "cf2x_T350", "cf21B_500")
"""The identified vehicles (``drone_models.drones.available_drones``)."""
RPM = 2.0 * math.pi / 60.0
"""rad/s per RPM."""
TURN = np.array([[1.0, 1.0, 0.0], [-1.0, 1.0, 0.0], [0.0, 0.0, math.sqrt(2.0)]]) / math.sqrt(2.0)
"""S = Rz(-pi/4): drone-models' body coordinates S v of a vector v in quadtrack's body coordinates (its
x axis points at rotor F1, drone-models' at the middle of rotors 1 and 4)."""


def installed_version() -> str:
    """The installed drone-models' version (``importlib.metadata``; PackageNotFoundError when absent)."""
    return importlib.metadata.version("drone_models")


def parameters(name: str) -> dict:
    """The physical parameters of the identified vehicle ``name`` (one of ``NAMES``) in the installed
    drone-models: its ``data/params.toml`` section merged with the first-principles model's own (as
    ``drone_models.core.load_params`` merges them), read without importing the package."""
    if name not in NAMES:
        raise ValueError(f"drone-models vehicle {name!r} is not one of {', '.join(NAMES)}")
    spec = importlib.util.find_spec("drone_models")
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError("drone-models is not installed: pip install 'quadtrack[dronemodels]'")
    root = Path(next(iter(spec.submodule_search_locations)))
    merged: dict = {}
    for part in ("data", "first_principles"):
        with open(root / part / "params.toml", "rb") as f:
            merged |= tomllib.load(f)[name]
    return merged


def _speed_at(curve, value: float) -> float:
    """The positive rotor speed (RPM) at which the polynomial ``curve`` (a + b r + c r^2) is ``value``."""
    a, b, c = curve
    return (-b + math.sqrt(b * b - 4.0 * c * (a - value))) / (2.0 * c)


def _poly(curve, r: float) -> float:
    a, b, c = curve
    return a + b * r + c * r * r


def vehicle_record(params: dict) -> dict:
    """quadtrack's vehicle record (``model/vehicles.py``) of drone-models' parameters ``params``
    (``parameters(name)``), matched at hover (each rotor m g / 4 under the source's gravity, at the speed
    r_h of its thrust curve): k_eta = f_h / w_h^2 and k_m = tau(r_h) / w_h^2 (the curves' linear terms
    cannot be held by k w^2: they are exact at hover only), speed limits at the source's thrust limits
    (thrust_min, thrust_max), tau_m the inverse mean of the spin-up and spin-down rates at hover, the
    inertia's diagonal in the + frame (its product of inertia dropped), the hub distance L sqrt(2), and
    the drag matrix D as rotor drag at hover, k_d = -D_xx / (4 w_h), k_z = -D_zz / (4 w_h) (linear in the
    airspeed, as D; no airframe drag, flapping or translational lift)."""
    mass, g = params["mass"], -params["gravity_vec"][2]
    f_h = mass * g / 4.0
    r_h = _speed_at(params["rpm2thrust"], f_h)
    w_h = r_h * RPM
    k_eta = f_h / w_h**2
    up1, up2, down1, down2 = params["rotor_dyn_coef"]
    rate = 0.5 * (up1 + 2.0 * up2 * r_h + down1 + 2.0 * down2 * r_h)  # d(r')/d(r_cmd - r) at hover
    j = params["J"]  # about quadtrack's x axis (1, -1, 0) / sqrt(2) and y axis (1, 1, 0) / sqrt(2)
    drag = np.diag(params["drag_matrix"])
    return {
        "mass": mass,
        "ix": 0.5 * (j[0][0] + j[1][1]) - j[0][1],
        "iy": 0.5 * (j[0][0] + j[1][1]) + j[0][1],
        "iz": j[2][2],
        "arm": params["L"] * math.sqrt(2.0),
        "rotors": {
            "k_eta": k_eta,
            "k_m": _poly(params["rpm2torque"], r_h) / w_h**2,
            "speed_min": math.sqrt(params["thrust_min"] / k_eta),
            "speed_max": math.sqrt(params["thrust_max"] / k_eta),
            "tau_m": 1.0 / rate,
        },
        "aero": {
            "c_d": (0.0, 0.0, 0.0),
            "k_d": float(-drag[0] / (4.0 * w_h)),
            "k_z": float(-drag[2] / (4.0 * w_h)),
            "k_flap": 0.0,
            "k_h": 0.0,
        },
    }


def model_params(section: dict, drag=None) -> dict:
    """drone-models' first-principles parameters (its keyword arguments, X frame) of the vehicle of
    quadtrack's rigid-body ``[plant]`` section ``section`` (all its fields given): thrust k_eta w^2 and
    torque k_m w^2 as RPM polynomials without constant or linear term, the lag 1 / tau_m up and down,
    inertia S J S^T, L = arm / sqrt(2), no propeller inertia, and the drag matrix ``drag`` (3 x 3; zero
    without). The model quadtrack's rigid body is, for a cross-check at instant rotors or with the lag."""
    rotors = section["rotors"]
    inertia = TURN @ np.diag([section["ix"], section["iy"], section["iz"]]) @ TURN.T
    rate = 1.0 / rotors["tau_m"] if rotors["tau_m"] > 0.0 else 0.0
    return {
        "mass": section["mass"],
        "L": section["arm"] / math.sqrt(2.0),
        "prop_inertia": 0.0,
        "gravity_vec": [0.0, 0.0, -section["gravity"]],
        "J": inertia.tolist(),
        "rpm2thrust": [0.0, 0.0, rotors["k_eta"] * RPM**2],
        "rpm2torque": [0.0, 0.0, rotors["k_m"] * RPM**2],
        "mixing_matrix": [[-1.0, -1.0, 1.0, 1.0], [-1.0, 1.0, 1.0, -1.0], [-1.0, 1.0, -1.0, 1.0]],
        "drag_matrix": np.zeros((3, 3)).tolist() if drag is None else np.asarray(drag, dtype=np.float64).tolist(),
        "rotor_dyn_coef": [rate, 0.0, rate, 0.0],
    }


def start_of(measurement) -> np.ndarray:
    """drone-models' state (position, quaternion x, y, z, w, velocity, body rates; 13) of the vehicle whose
    quadtrack measurement (layout MS_*) is ``measurement``: R S^T, its body rates S omega."""
    from ..core.layout import MS_OMEGA, MS_POS, MS_R, MS_VEL

    m = np.asarray(measurement, dtype=np.float64)
    r = m[MS_R : MS_R + 9].reshape(3, 3) @ TURN.T
    w = 0.5 * math.sqrt(max(0.0, 1.0 + np.trace(r)))  # the state starts near level: w far from 0
    q = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / (4.0 * w)
    return np.concatenate((m[MS_POS : MS_POS + 3], q, [w], m[MS_VEL : MS_VEL + 3], TURN @ m[MS_OMEGA : MS_OMEGA + 3]))


def _quaternion_rate(quaternion, omega) -> np.ndarray:
    """q' = q (omega, 0) / 2 of the quaternion (x, y, z, w) for the body rates omega. drone-models' own
    quat_dot (0.1.0) is the scalar-first formula applied to its scalar-last quaternion, not this
    derivative: its model's docstring says to integrate the body rates instead."""
    x, y, z, w = quaternion
    p, q, r = omega
    return 0.5 * np.array(
        [w * p + y * r - z * q, w * q + z * p - x * r, w * r + x * q - y * p, -(x * p + y * q + z * r)]
    )


def _rk4(f, y, h):
    k1 = f(y)
    k2 = f(y + 0.5 * h * k1)
    k3 = f(y + 0.5 * h * k2)
    k4 = f(y + h * k3)
    y = y + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    y[3:7] /= np.linalg.norm(y[3:7])
    return y


def trajectory(params: dict, start, rpm, dt: float, substeps: int, lag: bool) -> np.ndarray:
    """drone-models' first-principles model of ``params`` from the state ``start`` (``start_of``) under the
    rotor speed commands ``rpm`` (n, 4; RPM), each held for dt and integrated with ``substeps`` RK4 steps
    (the quaternion renormalised after each, as quadtrack's rigid body does; its rate from the body
    rates, ``_quaternion_rate``); with ``lag`` the rotor speeds are states that start at the first
    command, without they are the commands. Returns the states (n + 1, 13) at the periods' ends (the
    first the start). Imports drone-models (see ``fresh``)."""
    from drone_models.first_principles import dynamics

    kwargs: dict[str, Any] = {k: np.asarray(v, dtype=np.float64) for k, v in params.items()}
    kwargs["J_inv"] = np.linalg.inv(kwargs["J"])
    cmd = np.asarray(rpm, dtype=np.float64)
    y = np.concatenate((np.asarray(start, dtype=np.float64), cmd[0]))
    out = [y[:13].copy()]
    for u in cmd:

        def f(s, u=u):
            rotor = s[13:] if lag else None
            d = dynamics(s[:3], s[3:7], s[7:10], s[10:13], u, rotor, **kwargs)
            return np.concatenate((d[0], _quaternion_rate(s[3:7], s[10:13]), *d[2:4], d[4] if lag else np.zeros(4)))

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "rotor velocity not provided": the instant rotors meant
            for _ in range(substeps):
                y = _rk4(f, y, dt / substeps)
        out.append(y[:13].copy())
    return np.array(out)


def fresh(calls: list) -> list:
    """``trajectory(**kwargs)`` of each of ``calls`` (a list of keyword dictionaries), run in a fresh
    interpreter that imports drone-models first (it raises RuntimeError once SciPy was imported without
    its array-API mode, as the rest of quadtrack imports it)."""
    code = (
        "import drone_models, pickle, sys\n"
        "from quadtrack.adapters.dronemodels import trajectory\n"
        "sys.stdout.buffer.write(pickle.dumps([trajectory(**c) for c in pickle.loads(sys.stdin.buffer.read())]))\n"
    )
    done = subprocess.run([sys.executable, "-c", code], input=pickle.dumps(calls), capture_output=True, check=False)
    if done.returncode:
        raise RuntimeError(f"drone-models' trajectory failed: {done.stderr.decode()[-2000:]}")
    return pickle.loads(done.stdout)


CASES = ("instant", "lag", "drag", "identified", "identified-drag")
"""The cross-check's configurations: quadtrack's rigid body of the preset against drone-models'
first-principles model of the same vehicle (``model_params``) with instant rotors and no drag; with the
preset's rotor lag; with the lag, the preset's rotor drag and drone-models' identified drag matrix; against
drone-models' own identified model (``parameters``: its thrust and torque curves, spin-up and spin-down
laws, propeller inertia and inertia), drag off on both; and that with the drag on both (the conversion's
whole loss)."""
SEQUENCES = ("hover", "step", "random")
"""The rotor command sequences (``commands``)."""


def section_of(name: str, case: str) -> dict:
    """quadtrack's ``[plant]`` section of the identified vehicle ``name`` for the cross-check's ``case``
    (``CASES``): the preset, under drone-models' gravity 9.81, its lag and aerodynamics off as the case
    says."""
    from ..model.identified import IDENTIFIED

    preset: dict[str, Any] = IDENTIFIED[name]
    section: dict[str, Any] = {
        "kind": "rigid_body",
        "gravity": 9.81,
        **{k: v for k, v in preset.items() if k not in ("rotors", "aero")},
    }
    section["rotors"] = {**preset["rotors"], "tau_m": 0.0 if case == "instant" else preset["rotors"]["tau_m"]}
    aero = case.endswith("drag")
    section["aero"] = (
        {**preset["aero"]} if aero else {"c_d": (0.0, 0.0, 0.0), "k_d": 0.0, "k_z": 0.0, "k_flap": 0.0, "k_h": 0.0}
    )
    return section


def commands(section: dict, sequence: str, dt: float, duration: float, seed: int = 0) -> np.ndarray:
    """Rotor thrust commands (n, 4; N; quadtrack's rotor order) of ``sequence`` (``SEQUENCES``) for the
    vehicle ``section``, one a control period dt for ``duration``, as a wrench U = (m g c, J alpha): hover
    (c = 1, alpha = 0); a step at 0.5 s to c = 1.1, alpha = (0.4, -0.3, 1.0) rad/s^2; random c in
    0.9..1.1 and alpha in -3..3 rad/s^2 per axis, drawn every 0.1 s (``seed``)."""
    from ..model.allocation import mixer

    n = round(duration / dt)
    t = np.arange(n) * dt
    c, alpha = np.ones(n), np.zeros((n, 3))
    if sequence == "step":
        c[t >= 0.5], alpha[t >= 0.5] = 1.1, (0.4, -0.3, 1.0)
    elif sequence == "random":
        held = np.minimum((t / 0.1).astype(int), round(duration / 0.1) - 1)
        rng = np.random.default_rng(seed)
        c, alpha = rng.uniform(0.9, 1.1, held.max() + 1)[held], rng.uniform(-3.0, 3.0, (held.max() + 1, 3))[held]
    elif sequence != "hover":
        raise ValueError(f"sequence {sequence!r} is not one of {', '.join(SEQUENCES)}")
    inertia = np.array([section["ix"], section["iy"], section["iz"]])
    u = np.column_stack((section["mass"] * section["gravity"] * c, alpha * inertia))
    yaw = section["rotors"]["k_m"] / section["rotors"]["k_eta"]
    return np.linalg.solve(mixer(section["arm"], yaw), u.T).T


def _quadtrack_flight(section: dict, thrusts, dt: float, substeps: int):
    """quadtrack's rigid body of ``section`` from rest, level at the origin, under ``thrusts``: the
    measurements (n + 1, layout MS_*) at the periods' ends, the first the start."""
    from .. import objects

    plant = objects.Plant(
        {
            "plant": section,
            "simulation": {"dt": dt, "substeps": substeps, "duration": len(thrusts) * dt},
            "initial": {"position": (0.0, 0.0, 0.0), "attitude": (0.0, 0.0, 0.0)},
        }
    )
    out = [plant.reset()]
    out += [plant.step(f) for f in thrusts]
    return np.array(out)


FIRST_PRINCIPLES = ("mass", "L", "prop_inertia", "gravity_vec", "J", "rpm2thrust", "rpm2torque", "mixing_matrix")
"""The first-principles model's parameters beside the drag matrix and the rotor law (its keyword arguments
but for J_inv, which ``trajectory`` computes)."""


def _their_params(name: str, case: str, section: dict) -> dict:
    """drone-models' parameters the cross-check's ``case`` flies for the identified vehicle ``name``."""
    source = parameters(name)
    drag = source["drag_matrix"] if case.endswith("drag") else np.zeros((3, 3)).tolist()
    if case.startswith("identified"):
        return {
            **{k: source[k] for k in FIRST_PRINCIPLES},
            "drag_matrix": drag,
            "rotor_dyn_coef": source["rotor_dyn_coef"],
        }
    return model_params(section, drag=drag)


def _rotation(quaternion) -> np.ndarray:
    x, y, z, w = quaternion
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def _gap(ours: np.ndarray, theirs: np.ndarray) -> dict:
    """The largest differences over a flight between quadtrack's measurements ``ours`` (layout MS_*) and
    drone-models' states ``theirs`` (``trajectory``), in quadtrack's body frame, and the flight's reach."""
    from ..core.layout import MS_OMEGA, MS_POS, MS_R, MS_VEL

    r_ours = ours[:, MS_R : MS_R + 9].reshape(-1, 3, 3)
    r_theirs = np.array([_rotation(q) for q in theirs[:, 3:7]]) @ TURN
    return {
        "position": float(np.abs(ours[:, MS_POS : MS_POS + 3] - theirs[:, :3]).max()),
        "velocity": float(np.abs(ours[:, MS_VEL : MS_VEL + 3] - theirs[:, 7:10]).max()),
        "rotation": float(np.abs(r_ours - r_theirs).max()),
        "rates": float(np.abs(ours[:, MS_OMEGA : MS_OMEGA + 3] - theirs[:, 10:13] @ TURN).max()),
        "tilt": float(np.arccos(np.clip(r_ours[:, 2, 2], -1.0, 1.0)).max()),
        "travel": float(np.abs(ours[:, MS_POS : MS_POS + 3]).max()),
    }


def crosscheck(name: str, case: str, dt: float = 0.005, substeps: int = 5, duration: float = 2.0) -> dict:
    """The gaps (``_gap``: position, velocity m, m/s; rotation matrix entries; body rates rad/s; and the
    largest tilt and travel) between quadtrack's rigid body of the identified vehicle ``name`` and
    drone-models' first-principles model in the configuration ``case`` (``CASES``), by sequence
    (``SEQUENCES``): both from rest, level, fed the same rotor speed commands (the thrust commands within
    the preset's limits, w = sqrt(f / k_eta)), held over each control period dt and integrated with
    ``substeps`` RK4 steps, for ``duration``. drone-models runs in a fresh interpreter (``fresh``)."""
    if case not in CASES:
        raise ValueError(f"case {case!r} is not one of {', '.join(CASES)}")
    section = section_of(name, case)
    rotors = section["rotors"]
    params, lag = _their_params(name, case, section), case != "instant"
    limits = (rotors["k_eta"] * rotors["speed_min"] ** 2, rotors["k_eta"] * rotors["speed_max"] ** 2)
    ours, calls = {}, []
    for sequence in SEQUENCES:
        thrusts = np.clip(commands(section, sequence, dt, duration), *limits)
        ours[sequence] = _quadtrack_flight(section, thrusts, dt, substeps)
        rpm = np.sqrt(thrusts / rotors["k_eta"]) / RPM
        calls.append({"params": params, "start": start_of(ours[sequence][0]), "rpm": rpm, "dt": dt})
        calls[-1] |= {"substeps": substeps, "lag": lag}
    return {s: _gap(ours[s], theirs) for s, theirs in zip(SEQUENCES, fresh(calls))}
