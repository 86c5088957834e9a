"""Batch throughput of the realistic vehicle against the paper's plant, in one process.

    python benchmarks/realistic_plant.py [--runs 400] [--repeat 3] [--threads 2] [--baseline REV [--rounds 2]]

The paper's disturbed scenario flown by PID with its paper-tuned gains (the controller that completes it on
every plant, so every run lasts its 20 s; the robust defaults' PID diverges on the realistic vehicle) at
1 kHz control with 2 plant sub-steps per period, the plant's mass and inertia drawn within +-20 %, on:
the paper's plant; the rigid body of the realistic paper vehicle (rotor lag, speed limits,
aerodynamics, sensor noise: ``scenarios.REALISTIC_PLANT``); the same with Dryden wind and a weakened rotor
(``examples/montecarlo-realistic.toml``'s plant); and the paper's plant with the realistic vehicle's sensor
noise, which separates the plant's cost from the noise's. Each figure is the median of ``--repeat``
timings of one compiled batch call, in wall time and in the process's CPU time (control steps per CPU
second: on a loaded machine the threads wait for a core, which wall time counts and CPU time does not, so
the CPU figure times the threads is what a quiet machine gives if the threads scale); the ratios to the
paper plant are measured in the same process, so the machine's load cancels in them. With ``--baseline REV``
the same figures are measured alternately on this tree and on REV (child processes, ``baseline.py``), and
the ratios this tree / REV printed per case. Floor: 1.5 M control steps/s on 2 threads for the realistic
vehicle, judged only when every run lasted its 20 s.
"""

import argparse
import json
import time
from dataclasses import replace

import baseline  # benchmarks/baseline.py, beside this script
import numpy as np

FLOOR = 1.5e6


def controller() -> str:
    """PID's paper-tuned gains: ``pid-papertuned``, or ``pid`` in a tree from before the robust defaults (a
    ``--baseline`` revision), where those were its defaults: the same controller either way."""
    from quadtrack.control.presets import PRESETS

    return "pid-papertuned" if "pid-papertuned" in PRESETS else "pid"


def plants() -> dict:
    REALISTIC_PLANT = baseline.paper().REALISTIC_PLANT

    windy = {
        **REALISTIC_PLANT,
        "rotors": {"efficiency": [0.8, 1.0, 1.0, 1.0]},
        "wind": {"mean": [2.0, 0.0, 0.0], "w20": 7.7, "altitude": 10.0, "airspeed": 5.0},
    }
    return {
        "paper plant": {},
        "paper plant + the sensor noise": {"sensors": REALISTIC_PLANT["sensors"]},
        "realistic vehicle": REALISTIC_PLANT,
        "realistic + Dryden, weak rotor": windy,
    }


def specs(plant: dict, n: int):
    """``n`` runs of the paper's disturbed scenario by paper-tuned PID on ``plant``, 2 sub-steps, mass and
    inertia drawn."""
    from quadtrack.config import Config, build_spec

    L = baseline.layout()
    scenario_config = baseline.paper().scenario_config

    base = Config.model_validate({"plant": plant, "simulation": {"substeps": 2}})
    config = scenario_config("disturbed", controller(), base)
    spec = build_spec(config)
    rng = np.random.default_rng(1)
    out = []
    for i, (mass, inertia) in enumerate(rng.uniform(0.8, 1.2, size=(n, 2))):
        p = spec.plant.copy()
        p[L.P_MASS] *= mass
        p[[L.P_IX, L.P_IY, L.P_IZ]] *= inertia
        out.append(replace(spec, plant=p, seed=i + 1))
    return out, config.simulation.settings()


def measure(runs: int, repeat: int, threads: int) -> dict:
    """{case: control steps per second of wall time and of CPU time, the statuses}, each the median of
    ``repeat`` timings of one batch call."""
    import numba

    from quadtrack.simulation.run import simulate_batch

    numba.set_num_threads(threads)
    rates = {}
    for name, plant in plants().items():
        batch, settings = specs(plant, runs)
        simulate_batch(batch[:2], settings)  # load or compile the kernel
        times, cpu = [], []
        for _ in range(repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            result = simulate_batch(batch, settings)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        steps = settings.n_steps * runs
        statuses = sorted({result.status_name(i) for i in range(runs)})
        rates[name] = {
            "rate": steps / float(np.median(times)),
            "cpu": steps / float(np.median(cpu)),
            "statuses": statuses,
        }
    return rates


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=400, help="runs per batch (default 400)")
    p.add_argument("--repeat", type=int, default=3, help="timings per figure, the median is kept (default 3)")
    p.add_argument("--threads", type=int, default=2, help="numba threads (default 2)")
    p.add_argument("--baseline", default=None, help="revision to compare with (default: none)")
    p.add_argument("--rounds", type=int, default=2, help="alternate rounds of the two trees (default 2)")
    p.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--warmup-only", action="store_true", help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        print(
            json.dumps(
                measure(2, 1, args.threads) if args.warmup_only else measure(args.runs, args.repeat, args.threads)
            )
        )
        return
    print(f"{args.runs} runs x 20 s at 1 kHz, 2 plant sub-steps, {args.threads} threads:")
    if args.baseline is None:
        _print(measure(args.runs, args.repeat, args.threads))
        return
    from baseline import compare, median

    pairs = compare(
        __file__,
        ["--runs", str(args.runs), "--repeat", str(args.repeat), "--threads", str(args.threads)],
        args.baseline,
        args.rounds,
    )
    here = {
        name: {**r, **{q: median([a[name][q] for a, _ in pairs]) for q in ("rate", "cpu")}}
        for name, r in pairs[0][0].items()
    }
    base = {
        name: {**r, **{q: median([b[name][q] for _, b in pairs]) for q in ("rate", "cpu")}}
        for name, r in pairs[0][1].items()
    }
    print(f"this tree (median of {args.rounds} rounds):")
    _print(here)
    print(f"baseline {args.baseline}:")
    _print(base)
    for name in here:
        for q, label in (("rate", "wall"), ("cpu", "CPU ")):
            ratios = [a[name][q] / b[name][q] for a, b in pairs]
            print(
                f"  {name:32s} {label} this tree / baseline {median(ratios):.3f} "
                f"(rounds: {', '.join(f'{r:.3f}' for r in ratios)}; higher is better)"
            )


def _print(rates: dict) -> None:
    seed, seed_cpu = rates["paper plant"]["rate"], rates["paper plant"]["cpu"]
    for name, r in rates.items():
        realistic = name.startswith("realistic")
        verdict = (
            "not judged: a run stopped early" if r["statuses"] != ["ok"] else "met" if r["rate"] >= FLOOR else "NOT met"
        )
        floor = f" (floor 1.5 M: {verdict})" if realistic else ""
        print(
            f"  {name:32s} {r['rate'] / 1e6:6.2f} M control steps/s, {r['rate'] / seed:5.2f} x the paper's plant; "
            f"per CPU second {r['cpu'] / 1e6:5.2f} M, {r['cpu'] / seed_cpu:5.2f} x; "
            f"statuses {', '.join(r['statuses'])}{floor}"
        )


if __name__ == "__main__":
    main()
