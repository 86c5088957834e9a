"""Dump every preset's runs on the paper's two scenarios, on the paper's model and on the realistic vehicle,
and compare two dumps: the check that a change left the presets' results bit-identical.

    PYTHONPATH=<tree>/src python tools/preset_dump.py before.json      # on the code before the change
    PYTHONPATH=<tree>/src python tools/preset_dump.py after.json       # on the code after it
    python tools/preset_dump.py --compare before.json after.json

A dump holds, per run, its status, its metrics and every 50th sample of every recorded series (as the
floats' hex, so the comparison is value for value). ``--skip WORD`` leaves out the presets whose name holds
WORD (those a change adds); ``--presets a,b`` dumps those only.
"""

import argparse
import json
import sys

import numpy as np

import quadtrack
from quadtrack.control.presets import PRESETS
from quadtrack.studies.paper import SCENARIOS, realistic_config, scenario_config

EVERY = 50
"""Every how many recorded samples the dump keeps."""


def dump(names: list) -> dict:
    """Run key ``<scenario>/<model>/<preset>`` -> its status, metrics and sampled series."""
    out = {}
    for scenario in SCENARIOS:
        for where, make in (("paper", scenario_config), ("realistic", realistic_config)):
            runs = quadtrack.simulate_many([make(scenario, n) for n in names], record=True)
            for name, run in zip(names, runs):
                samples = {k: [float(x).hex() for x in np.asarray(v)[::EVERY].ravel()] for k, v in run.series.items()}
                out[f"{scenario}/{where}/{name}"] = {"status": run.status, "metrics": run.metrics, "samples": samples}
    return out


def compare(a: dict, b: dict) -> list:
    """The run keys whose entries differ, or that only one dump has."""
    return sorted(set(a) ^ set(b)) + sorted(k for k in set(a) & set(b) if a[k] != b[k])


def main(argv=None) -> int:
    """Dump to a file, or compare two dumps (exit 1 when they differ)."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("files", nargs="+", help="the dump to write, or with --compare the two to compare")
    p.add_argument("--compare", action="store_true")
    p.add_argument("--skip", action="append", default=[], help="leave out presets whose name holds this")
    p.add_argument("--presets", help="comma-separated presets to dump (default: every preset)")
    args = p.parse_args(argv)
    if args.compare:
        first, second = (json.load(open(f, encoding="utf-8")) for f in args.files[:2])
        differ = compare(first, second)
        print(f"{len(first)} runs compared; {len(differ)} differ" + (f": {', '.join(differ[:10])}" if differ else ""))
        return 1 if differ else 0
    names = args.presets.split(",") if args.presets else [n for n in PRESETS if not any(w in n for w in args.skip)]
    with open(args.files[0], "w", encoding="utf-8") as f:
        json.dump(dump(names), f, sort_keys=True)
    print(f"{4 * len(names)} runs of {len(names)} presets written to {args.files[0]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
