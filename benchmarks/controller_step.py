"""``quadtrack.Controller.step`` called from Python: microseconds a call, against the compiled entry point
it wraps and against one step of the batch kernel, all in this invocation.

    python benchmarks/controller_step.py [--calls 20000] [--repeat 5]

Goal: under 20 us a call. The kernel's figure is a whole control step (plant, monitor and
controller) inside one compiled run, so the ratio says what calling from Python costs over compiled code.
"""

import argparse
import time

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np


def per_call(f, calls: int, repeat: int) -> float:
    """Median over ``repeat`` of the seconds per call of ``f(k)`` for k in range(calls)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for k in range(calls):
            f(k)
        times.append((time.perf_counter() - t0) / calls)
    return float(np.median(times))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--calls", type=int, default=20_000)
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args()
    import numba

    import quadtrack
    from quadtrack.config import build_spec
    from quadtrack.simulation import entry
    from quadtrack.simulation.run import simulate

    numba.set_num_threads(1)
    config = quadtrack.load_config({"disturbance": {"kind": baseline.paper_kind()}})
    controller, reference = quadtrack.Controller(config), quadtrack.Reference(config)
    meas = quadtrack.Plant(config).reset()
    r = reference(0.0)
    controller.reset(meas)
    dt = config.simulation.dt
    wrapped = per_call(lambda k: controller.step(k * dt, meas, r), args.calls, args.repeat)
    f = np.zeros(4)
    c = controller
    raw = per_call(
        lambda k: entry.controller_step(c.code, c.params, c.settings, c.state, k * dt, meas, r, f, c.diagnostics),
        args.calls,
        args.repeat,
    )
    spec, settings = build_spec(config), config.simulation.settings()
    simulate(spec, settings, record=False)
    kernel = per_call(lambda k: simulate(spec, settings, record=False), 1, args.repeat) / settings.n_steps
    print(
        f"Controller.step from Python: {wrapped * 1e6:.2f} us a call (goal < 20 us: "
        f"{'met' if wrapped < 20e-6 else 'NOT met'})"
    )
    print(
        f"compiled entry point called from Python: {raw * 1e6:.2f} us ({wrapped / raw:.2f} x faster than the wrapper)"
    )
    print(
        f"one whole control step inside the kernel: {kernel * 1e9:.0f} ns; Controller.step / kernel step "
        f"{wrapped / kernel:.0f} x"
    )


if __name__ == "__main__":
    main()
