"""``quadtrack.Plant.step`` called from Python: microseconds a call, with the checks of its argument and
its status (``quadtrack.core.validation``, ``entry.monitor_status``) and without them (the compiled step it
wraps called directly with the same arrays), all in this invocation.

    python benchmarks/plant_step.py [--calls 1000] [--repeat 30]

Each repeat starts from the reset plant and steps it ``calls`` times at hover (1 s at the paper's dt,
well before its disturbance drives it out of its limits); the figure is the fastest repeat's.
"""

import argparse
import time

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np


def fastest(plant, step, calls: int, repeat: int) -> float:
    """Seconds per call of ``step()`` over ``calls`` calls from the reset ``plant``, the fastest repeat."""
    times = []
    for _ in range(repeat):
        plant.reset()
        t0 = time.perf_counter()
        for _ in range(calls):
            step()
        times.append((time.perf_counter() - t0) / calls)
    return min(times)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=1000)
    p.add_argument("--repeat", type=int, default=30)
    args = p.parse_args()
    import numba

    import quadtrack
    from quadtrack.core.layout import ST_OK
    from quadtrack.objects import _NO_DIAG, _NO_REFERENCE
    from quadtrack.simulation import entry

    numba.set_num_threads(1)
    plant = quadtrack.Plant(quadtrack.load_config({"disturbance": {"kind": baseline.paper_kind()}}))
    hover = np.full(4, plant.config.plant.mass * plant.config.plant.gravity / 4)

    def unchecked():  # Plant.step's body without the checks
        entry.run_act(
            plant._world, plant._vehicle, plant._idle, plant.k, plant.k + 1, _NO_REFERENCE, hover, _NO_DIAG, ST_OK
        )
        plant.k += 1
        return plant.measurement.copy()

    timings = {}
    for name, step in (("checked", lambda: plant.step(hover)), ("unchecked", unchecked)):
        fastest(plant, step, 2, 1)  # compiled on the first call
        timings[name] = fastest(plant, step, args.calls, args.repeat)
    checked, bare = timings["checked"], timings["unchecked"]
    print(f"Plant.step from Python: {checked * 1e6:.2f} us a call; without the checks {bare * 1e6:.2f} us "
          f"({checked / bare:.2f} x)")  # fmt: skip


if __name__ == "__main__":
    main()
