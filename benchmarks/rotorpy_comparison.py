"""Every tuned quadtrack controller and RotorPy's own SE3Control on RotorPy's vehicle matched to the paper's,
on one figure-eight, aerodynamics off and on: the RMS position error of each, measured alike.

    python benchmarks/rotorpy_comparison.py [--duration 20] [--controllers ppstsmc pid SE3Control ...]

Needs ``pip install 'quadtrack[crosscheck]'`` (rotorpy 3.0.0). The vehicle is
``quadtrack.adapters.rotorpy.paper_vehicle_params()`` flown by RotorPy's ``Multirotor`` (rotor lag always;
``aero`` switches parasitic drag, rotor drag and translational lift) in RotorPy's ``Environment`` at
1 kHz, the control rate of the presets. The reference is RotorPy's ``TwoDLissajous``: x = sin 0.8t,
y = 0.5 sin 1.6t, z = 0.5 m, yaw 0; every run starts on it (its position and velocity, level, rotors at
hover speed). The quadtrack presets fly with their tuned gains through ``adapters.rotorpy.Controller``,
which gives them the vehicle's mass, inertia, allocation, rotor limits and RotorPy's g = 9.81 as their
model. RotorPy's SE3Control reads the same parameters: its gains are accelerations per unit error (force
m (-kp e_x - kd e_v + ...), moment J (-kp_att e_R - kd_att e_w)), so its hummingbird gains carried over
unchanged are scaled by the mass and inertia ratios and give the paper's vehicle the hummingbird's
closed-loop error dynamics. Nothing is retuned for RotorPy.

The metric (``rms_position_error``): sqrt of the mean of |p - p_d|^2 over RotorPy's samples, one per
simulator step from t = 0 to the duration. A run that RotorPy stops early (the law gave up: NaN
commands; or RotorPy's own limits) has no figure; the table says when and why it stopped.
"""

import argparse
from dataclasses import dataclass

import numpy as np

from quadtrack.adapters import rotorpy as adapter
from quadtrack.control.controllers import CONTROLLERS as NAMED
from quadtrack.control.presets import PRESETS
from quadtrack.core.layout import CHANNELS, DG_E, DG_RHO, ST_FUNNEL_EXIT, ST_OK

SIM_RATE = 1000
"""RotorPy's simulator rate (Hz): the presets' control rate (dt = 1 ms)."""
FIGURE_EIGHT = {"A": 1.0, "B": 0.5, "a": 0.8, "b": 1.6, "height": 0.5}
"""RotorPy's TwoDLissajous parameters of the figure-eight."""
ROTORPY_SE3 = "SE3Control"
"""The name of RotorPy's own geometric controller in the table."""
CONTROLLERS = (*PRESETS, ROTORPY_SE3)
"""What the table can fly: every preset, and RotorPy's SE3Control."""
DEFAULT = (*(n for n, r in NAMED.items() if r.compared), ROTORPY_SE3)
"""The table's rows by default: every compared controller with its default gains, and SE3Control."""


@dataclass
class Flight:
    """One run: the controller, the plant, aerodynamics on or off, how the run ended, the time flown and
    the metric."""

    controller: str
    plant: str  # "RotorPy" or "quadtrack" (its rigid body)
    aero: bool
    exit: str
    t_end: float
    rms: float  # m; NaN when the run stopped early
    peak: float  # largest |p - p_d| over the flown part (m)
    why: str  # why the law gave up ("" when it did not)


def figure_eight():
    """RotorPy's trajectory object of the figure-eight."""
    from rotorpy.trajectories.lissajous_traj import TwoDLissajous

    return TwoDLissajous(**FIGURE_EIGHT)


def start_on(trajectory, quad_params: dict, gravity: float = adapter.ROTORPY_GRAVITY) -> dict:
    """RotorPy's initial state on ``trajectory`` at t = 0: its position and velocity, level, at rest in
    rotation, every rotor at hover speed sqrt(m g / (4 k_eta))."""
    flat = trajectory.update(0.0)
    hover = np.sqrt(quad_params["mass"] * gravity / (4.0 * quad_params["k_eta"]))
    return {
        "x": np.array(flat["x"], dtype=np.float64),
        "v": np.array(flat["x_dot"], dtype=np.float64),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, hover),
    }


def controller_for(name: str, quad_params: dict):
    """RotorPy's SE3Control for ``ROTORPY_SE3``, else the quadtrack preset ``name`` through the adapter."""
    if name == ROTORPY_SE3:
        from rotorpy.controllers.quadrotor_control import SE3Control

        return SE3Control(quad_params)
    return adapter.Controller(quad_params, name)


def rms_position_error(p, p_d, duration: float) -> tuple:
    """(RMS, peak) of |p - p_d| (m) over the samples of positions ``p`` and references ``p_d`` (n, 3),
    one per 1 / SIM_RATE from t = 0, up to ``duration``: sqrt(mean |e|^2) and max |e|; the RMS is NaN
    when the run stopped before ``duration``."""
    n = int(round(duration * SIM_RATE)) + 1  # the samples at k / SIM_RATE, k = 0..n-1
    e = np.linalg.norm(np.asarray(p)[:n] - np.asarray(p_d)[:n], axis=1)
    rms = float(np.sqrt(np.mean(e**2))) if len(e) == n else float("nan")
    return rms, float(e.max())


def fly_rotorpy(name: str, aero: bool, duration: float) -> Flight:
    """Fly controller ``name`` on RotorPy's Multirotor of the paper's vehicle along the figure-eight for
    ``duration`` s, in RotorPy's Environment at SIM_RATE."""
    from rotorpy.environments import Environment
    from rotorpy.vehicles.multirotor import Multirotor

    params = adapter.paper_vehicle_params()
    trajectory = figure_eight()
    vehicle = Multirotor(params, initial_state=start_on(trajectory, params), aero=aero)
    controller = controller_for(name, params)
    env = Environment(vehicle, controller, trajectory, sim_rate=SIM_RATE)
    result = env.run(t_final=duration, terminate=getattr(controller, "terminate", False))
    rms, peak = rms_position_error(result["state"]["x"], result["flat"]["x"], duration)
    t_end = float(result["time"][-1])
    return Flight(name, "RotorPy", aero, result["exit"].name, t_end, rms, peak, gave_up(controller))


def quadtrack_config(name: str, aero: bool, duration: float) -> dict:
    """quadtrack's configuration of the same flight: the paper's vehicle as RotorPy's (``plant_section``,
    the rigid body under g = 9.81), the figure-eight, started on it, control at SIM_RATE."""
    flat = figure_eight().update(0.0)
    return {
        # RotorPy's controller flies in the place of the configured one, which then only gives the funnels
        # the monitor holds the run to (every preset has the same ones)
        "controller": {"name": "pid" if name == ROTORPY_SE3 else name},
        "plant": adapter.plant_section(adapter.paper_vehicle_params(), aero=aero),
        "reference": {
            "kind": "figure_eight",
            "params": {"ax": FIGURE_EIGHT["A"], "by": FIGURE_EIGHT["B"], "omega": FIGURE_EIGHT["a"], "z0": 0.5},
        },
        "initial": {"position": tuple(flat["x"]), "attitude": (0.0, 0.0, 0.0), "velocity": tuple(flat["x_dot"])},
        "simulation": {"dt": 1.0 / SIM_RATE, "duration": duration},
    }


def fly_quadtrack(name: str, aero: bool, duration: float) -> Flight:
    """Fly controller ``name`` on quadtrack's rigid body of the same vehicle along the same figure-eight:
    a preset in the compiled kernel, RotorPy's SE3Control through ``adapters.rotorpy.RotorPyController``."""
    import quadtrack

    config = quadtrack.load_config(quadtrack_config(name, aero, duration))
    controller = None
    if name == ROTORPY_SE3:
        plant = config.model.resolve(config.plant)
        controller = adapter.RotorPyController(
            controller_for(name, adapter.paper_vehicle_params()), adapter.paper_vehicle_params(), plant.arm, plant.yaw()
        )
    run = quadtrack.simulate(config, controller=controller)
    s = run.series
    rms, peak = rms_position_error(
        np.column_stack((s["x"], s["y"], s["z"])), np.column_stack((s["x_d"], s["y_d"], s["z_d"])), duration
    )
    m = run.metrics
    why = "" if run.status == "ok" else run.status
    if m["funnel_exits"]:
        why += ", " + ", ".join(c for c, n in m["funnel_exits_per_channel"].items() if n)
    return Flight(name, "quadtrack", aero, run.status, float(m["valid_until"]), rms, peak, why)


def gave_up(controller) -> str:
    """Why a quadtrack controller gave up ("" if it did not, or for RotorPy's): its status, and for a funnel
    exit the channel whose error was furthest out of its funnel."""
    if not isinstance(controller, adapter.Controller) or controller.status == ST_OK:
        return ""
    why = controller.controller.status_name
    if controller.status == ST_FUNNEL_EXIT:
        d = controller.diagnostics
        why += f", {CHANNELS[int(np.argmax(np.abs(d[DG_E : DG_E + 6]) / d[DG_RHO : DG_RHO + 6]))]}"
    return why


def cell(f: Flight) -> str:
    """A table cell: the RMS in mm, or when and why the run stopped."""
    if np.isfinite(f.rms):
        return f"{1e3 * f.rms:.2f}"
    why = f.why or f.exit.lower()
    return f"stops at {f.t_end:.2f} s ({why})"


PLANTS = {"RotorPy": fly_rotorpy, "quadtrack": fly_quadtrack}
"""The simulators of the table, each the paper's vehicle (RotorPy's Multirotor, quadtrack's rigid body)."""


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=20.0)
    p.add_argument("--controllers", nargs="+", default=list(DEFAULT), choices=CONTROLLERS, metavar="PRESET")
    p.add_argument("--plants", nargs="+", default=list(PLANTS), choices=PLANTS)
    args = p.parse_args()
    print(f"figure-eight, {args.duration:g} s, {SIM_RATE} Hz; RMS position error (mm)")
    columns = [(plant, aero) for plant in args.plants for aero in (False, True)]
    print("| controller | " + " | ".join(f"{plant}, aero {'on' if aero else 'off'}" for plant, aero in columns) + " |")
    print("|---" * (len(columns) + 1) + "|")
    for name in args.controllers:
        cells = (cell(PLANTS[plant](name, aero, args.duration)) for plant, aero in columns)
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
