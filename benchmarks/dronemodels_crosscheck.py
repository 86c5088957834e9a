"""quadtrack's rigid body against drone-models' first-principles dynamics on the same rotor commands, for the
four identified Crazyflies: the largest gaps over 2 s of each command sequence, in every configuration of
``quadtrack.adapters.dronemodels.crosscheck`` (the table of docs/vehicles.md).

    python benchmarks/dronemodels_crosscheck.py [--vehicles cf21B_500 ...] [--cases instant lag ...]

Needs ``pip install 'quadtrack[dronemodels]'`` (drone-models 0.1.0). Both start from rest, level, and take
the same rotor speeds each 5 ms control period, integrated with RK4 at 1 ms.
"""

import argparse

from quadtrack.adapters import dronemodels


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vehicles", nargs="+", default=list(dronemodels.NAMES), choices=dronemodels.NAMES)
    parser.add_argument("--cases", nargs="+", default=list(dronemodels.CASES), choices=dronemodels.CASES)
    args = parser.parse_args()
    columns = ("position (m)", "velocity (m/s)", "R entries", "body rates (rad/s)", "tilt reached (rad)")
    print("| vehicle | case | sequence | " + " | ".join(columns) + " |")
    print("|---|---|---|---:|---:|---:|---:|---:|")
    for name in args.vehicles:
        for case in args.cases:
            for sequence, g in dronemodels.crosscheck(name, case).items():
                cells = [f"{g[k]:.2g}" for k in ("position", "velocity", "rotation", "rates")]
                print(f"| `{name}` | {case} | {sequence} | " + " | ".join(cells) + f" | {g['tilt']:.2f} |", flush=True)


if __name__ == "__main__":
    main()
