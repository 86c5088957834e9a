"""Every named controller on every vehicle preset: the rigid body of the vehicle (its rotor lag, limits and
aerodynamics), the controller's model the vehicle's own parameters, state-estimate noise, the paper's
trajectory and the figure-eight, each run with the vehicle's rotor mixing and with the other one. Prints
the Markdown tables of docs/vehicles.md: the default gains, or with ``--gains realistic`` the gain sets
tuned on the lagging, noisy seed vehicle; with ``--interface attitude`` or ``ctbr`` each controller's outer
loop hands the vehicle's firmware model collective thrust and an attitude or body rates (docs/interfaces.md).

    python tools/vehicle_table.py
    python tools/vehicle_table.py --gains realistic
    python tools/vehicle_table.py --interface ctbr --mixing own
"""

import argparse

import numpy as np

from quadtrack.api import simulate_many
from quadtrack.control.controllers import CONTROLLERS, ROBUST
from quadtrack.control.firmware import INTERFACES
from quadtrack.control.modules import CASCADE
from quadtrack.control.presets import design
from quadtrack.model.allocation import MIXERS
from quadtrack.model.vehicles import VEHICLES, default_mixer
from quadtrack.reports.labels import label

NOISE = {"noise_position": 0.002, "noise_attitude": 0.001, "noise_velocity": 0.01, "noise_rates": 0.004}
"""The state-estimate noise of examples/realistic-tune.toml (standard deviations: m, rad, m/s, rad/s)."""
REFERENCES = ("paper", "figure_eight")
GAIN_SETS = tuple(sorted({s for r in CONTROLLERS.values() for s in r.gain_sets} - {ROBUST}))
"""The gain sets beside the defaults (the robust set)."""
MIXING_HEADING = {True: "the vehicle's", False: "the other"}
SHORT = {"state_limit": "limit", "nonfinite": "NaN", "funnel_exit": "funnel", "gain_overflow": "gain"}


def config(vehicle: str, reference: str, controller: str, chosen: str, interface: str = "rotors") -> dict:
    """One run of the table."""
    return {
        "controller": {"name": controller, "mixer": chosen, "interface": interface},
        "reference": {"kind": reference},
        "plant": {"kind": "rigid_body", "vehicle": vehicle, "sensors": NOISE},
    }


def cell(run) -> str:
    """The mean |e| of x, y, z in mm of a run that succeeded (``12``) or of one that completed outside its
    funnel (``out 12``), or how and when the run ended."""
    if run.status == "ok":
        e = run.metrics["mean_abs_error"]
        mm = f"{1e3 * np.mean([e['x'], e['y'], e['z']]):.0f}"
        return f"**{mm}**" if run.metrics["success"] else f"out {mm}"
    return f"{SHORT.get(run.status, run.status)} {run.metrics['status_time']:.2f} s"


def tables(controllers: tuple, vehicles: tuple, interface: str = "rotors", mixings=(True, False)) -> str:
    """The table of each mixing (``mixings``: the vehicle's own, the other): one row per vehicle and
    trajectory, one column per controller."""
    chosen = {
        (v, own): default_mixer(v) if own else MIXERS[1 - MIXERS.index(default_mixer(v))]
        for v in vehicles
        for own in mixings
    }
    keys = [(v, r, c, chosen[v, own]) for own in mixings for v in vehicles for r in REFERENCES for c in controllers]
    runs = dict(zip(keys, simulate_many([config(*k, interface) for k in keys])))
    lines = []
    for own in mixings:
        lines += [f"Rotor mixing: {MIXING_HEADING[own]}.", ""]
        lines.append("| vehicle | mixing | trajectory | " + " | ".join(f"`{label(c)}`" for c in controllers) + " |")
        lines.append("|---|---|---|" + "---:|" * len(controllers))
        flown = succeeded = 0
        for v in vehicles:
            for r in REFERENCES:
                row = [runs[v, r, c, chosen[v, own]] for c in controllers]
                flown += sum(run.status == "ok" for run in row)
                succeeded += sum(bool(run.metrics["success"]) for run in row)
                lines.append(f"| `{v}` | {chosen[v, own]} | {r} | " + " | ".join(cell(run) for run in row) + " |")
        total = len(vehicles) * len(REFERENCES) * len(controllers)
        lines += ["", f"Succeeded: {succeeded} of {total}; completed: {flown}.", ""]
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--controllers", nargs="+", default=tuple(CONTROLLERS), choices=tuple(CONTROLLERS))
    parser.add_argument("--gains", choices=GAIN_SETS, help="a gain set of each controller that has it")
    parser.add_argument("--vehicles", nargs="+", default=tuple(VEHICLES), choices=tuple(VEHICLES))
    parser.add_argument("--interface", default="rotors", choices=INTERFACES, help="what the vehicle is handed")
    parser.add_argument("--mixing", default="both", choices=("both", "own"), help="the vehicle's mixing alone, or both")
    args = parser.parse_args()
    names = tuple(
        f"{c}-{args.gains}" if args.gains else c
        for c in args.controllers
        if args.gains is None or args.gains in CONTROLLERS[c].gain_sets
    )
    if args.interface != "rotors":  # a controller without an outer loop to hand on flies rotors only
        names = tuple(n for n in names if design(n).code == CASCADE)
    mixings = (True,) if args.mixing == "own" else (True, False)
    print(tables(names, tuple(args.vehicles), args.interface, mixings))


if __name__ == "__main__":
    main()
