"""``quadtrack reproduce``: the seed's two scenarios for every controller, tables beside the seed's."""

from ..output import write_json
from ..reports.tables import print_study
from ..scenarios import SCENARIOS, scenario_config
from ..study import run_study

CONTROLLERS = ("ppstsmc",)
"""Controllers that ``reproduce`` flies, in table order."""


def register(sub):
    p = sub.add_parser("reproduce", help="run the seed's normal and disturbed scenarios and print its two tables")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON")
    p.add_argument("--out", metavar="DIR", help="write tables and results into this folder")
    p.add_argument("--force", action="store_true", help="overwrite existing result files")
    p.set_defaults(run=run)


def run(args):
    configs = {s: {c: scenario_config(s, c) for c in CONTROLLERS} for s in SCENARIOS}
    study = run_study(configs, record=bool(args.out))
    print_study(study)
    if args.json:
        write_json(args.json, study.to_json(), args.force)
    if args.out:
        from pathlib import Path

        write_json(Path(args.out) / "results.json", study.to_json(), args.force)
    return 0
