"""``quadtrack.Plant.step`` and ``quadtrack.Reference`` called from Python: microseconds a call, with the
checks of their arguments (``quadtrack.validation``) and without them (the compiled entry points called
directly with the same arrays), all in this invocation.

    python benchmarks/plant_step.py [--calls 20000] [--repeat 5]

Goal: the checks cost at most 0.2 x of a call (Plant.step checked / unchecked <= 1.2).
"""

import argparse

import numpy as np
from controller_step import per_call


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=20_000)
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    import numba

    import quadtrack
    from quadtrack.simulation import entry
    from quadtrack.simulation.kernel import CODE_DISTURBANCE, CODE_PLANT

    numba.set_num_threads(1)
    config = quadtrack.load_config({"disturbance": {"kind": "seed"}})
    plant, reference = quadtrack.Plant(config), quadtrack.Reference(config)
    hover = np.full(4, config.plant.mass * config.plant.gravity / 4)
    s = plant._spec
    code, dist = s.structure[CODE_PLANT], s.structure[CODE_DISTURBANCE]

    def unchecked(k):  # Plant.step's body without its argument check
        entry.plant_actuate(code, plant.state, s.plant, hover, plant.thrusts, plant.inputs)
        entry.plant_advance(
            code, plant.state, plant.inputs, plant.t, plant.dt, plant.substeps, s.plant, s.seed, dist, s.dist,
            plant.disturbance, plant.measurement,
        )  # fmt: skip
        plant.k += 1
        return plant.measurement.copy()

    timings = {}
    for name, f in (("checked", lambda k: plant.step(hover)), ("unchecked", unchecked)):
        plant.reset()
        f(0)  # compiled on the first call
        timings[name] = per_call(f, args.calls, args.repeat)
    checked, timing = timings["checked"], timings["unchecked"]
    plant.reset()
    listed = per_call(lambda k: plant.step([1.0, 1.0, 1.0, 1.0]), args.calls, args.repeat)
    ref = per_call(lambda k: reference(k * 1e-3), args.calls, args.repeat)
    print(f"Plant.step from Python: {checked * 1e6:.2f} us a call (a list of thrusts: {listed * 1e6:.2f} us)")
    print(
        f"the same without the check: {timing * 1e6:.2f} us; checked / unchecked {checked / timing:.3f} (goal <= 1.2)"
    )
    print(f"Reference(t): {ref * 1e6:.2f} us a call")


if __name__ == "__main__":
    main()
