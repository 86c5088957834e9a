"""Vehicle presets: the physical parameters of a named vehicle, with their sources.

Each preset gives the ``[plant]`` fields it sets (mass, inertia, arm) and its ``rotors`` and ``aero``
tables; a configuration's own values override them. Wind and sensors are not the vehicle's and have no
preset. RotorPy's vehicles, PX4's iris and drone-models' Crazyflies are X frames; here every vehicle flies in the
paper's + layout with the same arm (the same vehicle with its body axes turned 45 degrees about z; their
inertias are symmetric in x and y to 1 %, but the Crazyflie 2.1 Brushless's, whose 12 % asymmetry becomes a
product of inertia the + frame drops), so every controller's allocation fits every vehicle. The four
Crazyflies identified from flight data (``cf2x_L250``, ``cf2x_P250``, ``cf2x_T350``, ``cf21B_500``) are
converted from drone-models (``model/identified.py``; docs/vehicles.md).
"""

from .identified import IDENTIFIED

PAPER = {
    "mass": 2.0,
    "ix": 0.0021,
    "iy": 0.0021,
    "iz": 0.0036,
    "arm": 0.2,
    "rotors": {
        "k_eta": 1e-5,  # hover at 700 rad/s for 2 kg
        "k_m": 2e-6,  # the paper's yaw-row coefficient k = L: k_m = L k_eta
        "speed_min": 0.0,
        "speed_max": 1224.7,  # 15 N per rotor
        "tau_m": 0.015,  # between RotorPy's hummingbird (5 ms, 0.5 kg) and PX4's iris (12.5 ms up, 25 ms down, 1.5 kg)
    },
    "aero": {
        # RotorPy's hummingbird scaled to 2 kg: the airframe's drag by its area (mass ratio 4 to the 2/3, 2.52),
        # the rotors' forces by their thrust at hover (k w_hover x 4, w_hover 469 -> 700 rad/s)
        "c_d": (0.0126, 0.0126, 0.0252),
        "k_d": 3.19e-4,
        "k_z": 6.22e-4,
        "k_flap": 0.0,
        "k_h": 1.36e-2,
    },
}
"""The paper's vehicle (its mass, inertia, arm and allocation) on the full plant; its rotor lag and
aerodynamic coefficients are stated here, not the paper's (the comments give the reasoning)."""

HUMMINGBIRD = {
    "mass": 0.5,
    "ix": 3.65e-3,
    "iy": 3.68e-3,
    "iz": 7.03e-3,
    "arm": 0.17,
    "rotors": {"k_eta": 5.57e-6, "k_m": 1.36e-7, "speed_min": 0.0, "speed_max": 1500.0, "tau_m": 0.005},
    "aero": {"c_d": (0.005, 0.005, 0.01), "k_d": 1.19e-4, "k_z": 2.32e-4, "k_flap": 0.0, "k_h": 3.39e-3},
}
"""The AscTec Hummingbird: RotorPy 3.0.0, ``rotorpy/vehicles/hummingbird_params.py``."""

CRAZYFLIE = {
    "mass": 0.03,
    "ix": 1.43e-5,
    "iy": 1.43e-5,
    "iz": 2.89e-5,
    "arm": 0.043,
    "rotors": {"k_eta": 2.3e-8, "k_m": 7.8e-10, "speed_min": 0.0, "speed_max": 2500.0, "tau_m": 0.072},
    "aero": {"c_d": (0.0, 0.0, 0.0), "k_d": 10.2506e-7, "k_z": 7.553e-7, "k_flap": 0.0, "k_h": 0.0},
}
"""The Bitcraze Crazyflie 2.0: RotorPy 3.0.0, ``rotorpy/vehicles/crazyflie_params.py`` (Forster 2015;
Eschmann et al. 2024 for tau_m)."""

IRIS = {
    "mass": 1.5,
    "ix": 0.029125,
    "iy": 0.029125,
    "iz": 0.055225,
    "arm": 0.247,  # the hubs' mean distance from the centre (front 0.256 m at (0.13, +-0.22), back 0.239 m)
    "rotors": {
        "k_eta": 5.84e-6,  # motorConstant
        "k_m": 3.504e-7,  # momentConstant 0.06 m times motorConstant
        "speed_min": 0.0,
        "speed_max": 1100.0,  # maxRotVelocity
        "tau_m": 0.0125,  # timeConstantUp (the lag here has one constant; PX4's slows down in 25 ms)
    },
    # rotorDragCoefficient is RotorPy's in-plane rotor drag k_d (-|w| k v_perp); the model has no axial rotor
    # drag, no airframe drag, no translational lift, and its rolling moment (1e-6, along v_perp) is not
    # RotorPy's flapping moment (across it), so those are zero
    "aero": {"c_d": (0.0, 0.0, 0.0), "k_d": 1.75e-4, "k_z": 0.0, "k_flap": 0.0, "k_h": 0.0},
}
"""The 3DR Iris of PX4's Gazebo simulation: PX4-SITL_gazebo-classic, ``models/iris/iris.sdf.jinja`` (base
link inertial, rotor joint poses, the ``gazebo_motor_model`` plugins' parameters) and
``src/gazebo_motor_model.cpp`` (thrust motorConstant w^2, reaction torque momentConstant times the thrust,
rotor drag). Its X frame with unequal front and back arms is flown in the + layout with their mean arm, and
its thrust's fall with the inflow along the rotor axis (to zero at 25 m/s) is not modelled."""

VEHICLES = {"paper": PAPER, "hummingbird": HUMMINGBIRD, "crazyflie": CRAZYFLIE, "iris": IRIS, **IDENTIFIED}
"""The presets by name."""


def default_mixer(name: str) -> str:
    """The rotor mixing (``allocation.MIXERS``) controllers of vehicle ``name`` default to: ``clip`` on the
    paper's (each rotor clipped alone: the reproduction's, as the paper has no rotor limit and its yaw
    costs a rotor what roll does), ``prioritised`` on every other, as their flight stacks mix."""
    return "clip" if name == "paper" else "prioritised"


def thrust_range(name: str) -> tuple[float, float]:
    """The rotor thrust range (N) of vehicle ``name``: k_eta w_min^2 to k_eta w_max^2 of its ``rotors``
    (the paper's: 0 to 15 N, 14.9989 at 1224.7 rad/s). The belief of a plant without rotor limits holds this
    range (``config.ModelConfig.resolve``), so every controller clips its commands to a finite one."""
    r: dict = VEHICLES[name]["rotors"]  # type: ignore[assignment]
    return r["k_eta"] * r["speed_min"] ** 2, r["k_eta"] * r["speed_max"] ** 2
