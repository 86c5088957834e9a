"""quadtrack's rigid-body plant against RotorPy's Multirotor (rotorpy 3.0.0), both fed the same rotor
thrust commands: the paper's vehicle (``adapters.rotorpy.paper_vehicle_params``) swung through attitude
excursions of 0.6 rad on all three axes for 5 s. Skipped without rotorpy."""

import numpy as np
import pytest

import quadtrack
from quadtrack.adapters import rotorpy as adapter
from quadtrack.core.layout import MS_EULER, MS_EULER_RATE, MS_OMEGA, MS_POS, MS_R, MS_VEL
from quadtrack.model.allocation import mixer

pytest.importorskip("rotorpy")
from rotorpy.vehicles.multirotor import Multirotor  # noqa: E402

PARAMS = adapter.paper_vehicle_params()
DT, SUBSTEPS, DURATION = 0.005, 5, 5.0  # quadtrack: RK4 at 1 ms, commands held over 5 ms
AMPLITUDE, FREQUENCIES = 0.6, np.array([1.1, 1.7, 0.7])  # rad, rad/s of phi, theta, psi
TIGHT = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12}
"""RotorPy's integrator at a tolerance far below the differences looked for (its default is RK45 at
rtol 1e-3)."""


class InstantRotors(Multirotor):
    """RotorPy's Multirotor with rotors that reach their commanded speed at once (its own lag has no
    tau_m = 0): each step starts with the rotors at the clipped command, so their lag term is zero."""

    def step(self, state, control, t_step):
        cmd = np.clip(self.get_cmd_motor_speeds(state, control), self.rotor_speed_min, self.rotor_speed_max)
        return super().step({**state, "rotor_speeds": cmd}, control, t_step)


def _swing(measurement, t):
    """Rotor thrusts swinging the attitude along eta_d = 0.6 sin(w t) (w per axis, ``FREQUENCIES``): a PD on
    the Euler angles with the feed-forward J eta_d'', thrust m g / (cos phi cos theta)."""
    eta, rate = measurement[MS_EULER : MS_EULER + 3], measurement[MS_EULER_RATE : MS_EULER_RATE + 3]
    w = FREQUENCIES
    e = AMPLITUDE * np.sin(w * t) - eta
    de = AMPLITUDE * w * np.cos(w * t) - rate
    inertia = np.array([PARAMS["Ixx"], PARAMS["Iyy"], PARAMS["Izz"]])
    torque = inertia * (-AMPLITUDE * w * w * np.sin(w * t) + 100.0 * e + 20.0 * de)
    thrust = PARAMS["mass"] * adapter.ROTORPY_GRAVITY / max(0.3, measurement[MS_R + 8])
    return np.linalg.solve(mixer(0.2, 0.2), (thrust, *torque))


def _gaps(lag: bool, aero: bool) -> dict:
    """Largest differences over the run between quadtrack's rigid body and RotorPy's Multirotor of the paper
    vehicle fed the same thrusts (those ``_swing`` computes from quadtrack's measurement), both under
    RotorPy's g = 9.81: position (m), velocity (m/s), rotation matrix entries, body rates (rad/s); and
    the largest tilt and position reached."""
    section = adapter.plant_section(PARAMS, aero=aero)
    if not lag:
        section["rotors"]["tau_m"] = 0.0
    plant = quadtrack.Plant({"plant": section, "simulation": {"dt": DT, "substeps": SUBSTEPS, "duration": DURATION}})
    vehicle = (Multirotor if lag else InstantRotors)(
        PARAMS, control_abstraction="cmd_motor_thrusts", aero=aero, integrator_kwargs=TIGHT
    )
    measurement, state = plant.reset(), None
    gaps = dict.fromkeys(("position", "velocity", "rotation", "rates", "tilt", "reach"), 0.0)
    for k in range(round(DURATION / DT)):
        f = _swing(measurement, k * DT)
        if state is None:  # quadtrack's rotors start at their first command
            state = adapter.state_of(measurement, np.sqrt(np.clip(f, 0.0, None) / PARAMS["k_eta"]))
        measurement = plant.step(f)
        state = vehicle.step(state, {"cmd_motor_thrusts": f}, DT)
        theirs = adapter.measurement_of(state)
        for name, at, n in (("position", MS_POS, 3), ("velocity", MS_VEL, 3), ("rotation", MS_R, 9)):
            gaps[name] = max(gaps[name], np.abs(measurement[at : at + n] - theirs[at : at + n]).max())
        gaps["rates"] = max(gaps["rates"], np.abs(measurement[MS_OMEGA : MS_OMEGA + 3] - state["w"]).max())
        gaps["tilt"] = max(gaps["tilt"], np.arccos(measurement[MS_R + 8]))
        gaps["reach"] = max(gaps["reach"], np.abs(measurement[MS_POS : MS_POS + 3]).max())
    return gaps


@pytest.mark.parametrize(
    ("lag", "aero", "position", "angle"),
    [
        (False, False, 1e-9, 1e-10),  # measured 2.1e-11 m, 4.5e-13
        (False, True, 1e-9, 1e-10),  # 5.5e-11 m, 1.4e-11
        (True, True, 1e-6, 1e-7),  # 7.1e-9 m, 2.1e-10 (rotor lag alone: 5.0e-7 m, 1.3e-8)
    ],
    ids=["instant-rotors-no-aero-1e-9m", "instant-rotors-aero-1e-9m", "rotor-lag-aero-1e-6m"],
)
def test_the_rigid_body_plant_moves_as_rotorpys_multirotor_fed_the_same_thrusts(lag, aero, position, angle):
    """Instant rotors (a Multirotor subclass) and no aerodynamics: the two plants agree to integration
    tolerance, 1e-9 m and 1e-10 in R over 5 s (quadtrack RK4 at 1 ms, RotorPy DOP853 at rtol 1e-10);
    with RotorPy's aerodynamics (the paper's vehicle's coefficients) the same; with the paper's vehicle's
    15 ms rotor lag as well to 1e-6 m and 1e-7 (quadtrack puts the lag's exact solution into its RK4
    stages, RotorPy integrates it as a state). The swing reaches tilts of 0.6 rad and more and tens
    of metres, so the checks cover the whole wrench, not a hover."""
    g = _gaps(lag, aero)
    assert g["tilt"] > 0.6 and g["reach"] > 10.0
    assert g["position"] < position and g["velocity"] < position
    assert g["rotation"] < angle and g["rates"] < 10 * angle
