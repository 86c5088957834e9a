"""``quadtrack simulate CONFIG.toml``: one configured run."""

import sys
from pathlib import Path

from .. import config as cfg
from ..api import simulate_grid
from ..reports import bundle
from ..reports.tables import print_run
from ..results import saved
from ..results.output import claim, write_json
from . import results
from .arguments import input_file
from .errors import UserError
from .progress import Phases


def register(sub):
    p = sub.add_parser("simulate", help="simulate one run configured by a TOML file")
    p.add_argument(
        "config", metavar="CONFIG.toml", type=input_file, help="configuration (every field defaults to the paper)"
    )
    p.add_argument("--json", metavar="PATH", help="write the metrics as JSON (- : onto standard output)")
    results.add_options(p, "the saved run")
    p.set_defaults(run=run)


def run(args):
    results.check(args)
    data = cfg.read(args.config)
    if "uncertainty" in data:  # a study file: not one run
        raise UserError(
            f"{args.config}: has an [uncertainty] section, a Monte-Carlo study; run it with "
            f"quadtrack montecarlo {args.config} --runs N"
        )
    config = cfg.Config.model_validate(data)
    spec = cfg.build_spec(config)
    for warning in (
        cfg.funnel_feasibility(spec, config.simulation.duration),
        cfg.oscillation_feasibility(spec, config.simulation.dt),
    ):
        if warning:
            print(f"quadtrack: {warning}", file=sys.stderr)
    claim([args.json], args.force)  # before simulating, so a refused run costs nothing
    name, scenario = config.controller.name, Path(args.config).stem
    with Phases(args.quiet) as phases, bundle.staged(args.out, args.force) as stage:
        phases.expect(1)
        phases.step("simulating")
        study = simulate_grid({scenario: {name: config}}, record=stage is not None)
        outcome = study.runs[scenario][name]
        if not args.quiet:
            print_run(name, outcome.metrics, phases.console)
        if args.json:
            # the one run's metrics, with the settings, definitions and version that reproduce --json has
            about = {k: v for k, v in study.to_json().items() if k != "scenarios"}
            write_json(args.json, {"metrics": outcome.metrics, **about}, args.force)
        if stage is not None:
            runs = bundle.recorded(study, None if args.full_series else saved.SAVED_POINTS)
            phases.expect(bundle.steps(runs))
            bundle.write(
                stage,
                runs,
                study.to_json(),
                f"Run {scenario} ({name})",
                f"quadtrack simulate {args.config} --out {args.out}",
                paper_tables=False,
                exports=args.export,
                step=phases.step,
                workers=bundle.cpus(),
                formats=args.formats,
            )
    return 0
