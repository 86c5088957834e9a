"""``quadtrack reproduce``: the paper's two scenarios for every controller, tables beside the paper's, then
the same on the realistic paper vehicle (``scenarios.REALISTIC_PLANT``)."""

from ..api import simulate_grid
from ..config import Config
from ..control import controllers as named
from ..control.presets import ROTOR_BUDGET
from ..reports import bundle
from ..reports.tables import print_study, study_claims
from ..results import saved
from ..results.output import claim, counted, write_json
from ..studies.paper import PAPER_TABLES, REALISTIC, SCENARIOS, realistic_config, scenario_config
from . import results
from .progress import Phases


def _flown() -> tuple:
    """The presets in table order: the bases (those in the paper's tables first, each part by name), then
    each other gain set's bases in that order, then the ablations: the proposed controller's, then each
    baseline's by name."""
    records = {n: r for n, r in named.CONTROLLERS.items() if r.compared}
    seed = {n for table in PAPER_TABLES.values() for n in table}
    bases = sorted(records, key=lambda n: (n not in seed, n))
    sets = dict.fromkeys(s for r in records.values() for s in r.gain_sets if s != named.ROBUST)
    ablated = sorted(records, key=lambda n: (n != named.PROPOSED, n))
    return (
        *bases,
        *(f"{n}-{s}" for s in sets for n in bases if s in records[n].gain_sets),
        *(f"{n}-{i}" for n in ablated for i in records[n].ablations),
    )


CONTROLLERS = _flown()
"""Controllers that ``reproduce`` flies, in table order: every preset (``presets.PRESETS``), the paper's
three and what users would pick instead with the robust default gains, the same six with the paper-tuned
gains, the ablations of the proposed controller, then every baseline without its observer."""


def register(sub):
    p = sub.add_parser("reproduce", help="run the paper's normal and disturbed scenarios and print its two tables")
    p.add_argument("--json", metavar="PATH", help="write the results as JSON (- : onto standard output)")
    results.add_options(p, "saved runs")
    p.set_defaults(run=run)


def reproduced() -> dict:
    """What ``reproduce`` flies on the paper's model: {scenario: {controller: Config}} for the paper's scenarios,
    on rotors limited to the tuning budget (``presets.ROTOR_BUDGET``; the paper's state no limit): the rotors
    every controller was tuned for, with either gain set."""
    base = Config(plant={"rotor_min": ROTOR_BUDGET[0], "rotor_max": ROTOR_BUDGET[1]})
    return {s: {c: scenario_config(s, c, base) for c in CONTROLLERS} for s in SCENARIOS}


def realistic() -> dict:
    """The paper's scenarios on the realistic paper vehicle: {"<scenario>-realistic": {controller: Config}}."""
    return {f"{s}-{REALISTIC}": {c: realistic_config(s, c) for c in CONTROLLERS} for s in SCENARIOS}


def run(args):
    results.check(args)
    claim([args.json], args.force)  # before simulating, so a refused run costs nothing
    configs = {**reproduced(), **realistic()}
    with Phases(args.quiet) as phases, bundle.staged(args.out, args.force) as stage:
        phases.expect(1)
        phases.step(f"simulating {counted(sum(map(len, configs.values())), 'run')}")
        study = simulate_grid(configs, record=stage is not None)
        if not args.quiet:
            print_study(study, phases.console)
        data = {**study.to_json(), "paper_claim": study_claims(study.results())}
        if args.json:
            write_json(args.json, data, args.force)
        if stage is not None:
            runs = bundle.recorded(study, None if args.full_series else saved.SAVED_POINTS)
            phases.expect(bundle.steps(runs))
            bundle.write(
                stage,
                runs,
                data,
                "Reproduction of the paper's scenarios",
                f"quadtrack reproduce --out {args.out}",
                paper_tables=True,
                exports=args.export,
                step=phases.step,
                workers=bundle.cpus(),
                formats=args.formats,
            )
    return 0
