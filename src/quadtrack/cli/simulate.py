"""``quadtrack simulate CONFIG.toml``: one configured run."""

from .. import config as cfg
from ..output import write_json
from ..reports.tables import print_run
from ..study import run_study
from .errors import UserError


def register(sub):
    p = sub.add_parser("simulate", help="simulate one run configured by a TOML file")
    p.add_argument("config", metavar="CONFIG.toml", help="configuration (every field defaults to the seed)")
    p.add_argument("--json", metavar="PATH", help="write the metrics as JSON")
    p.add_argument("--force", action="store_true", help="overwrite existing result files")
    p.set_defaults(run=run)


def run(args):
    try:
        config = cfg.load(args.config)
    except IsADirectoryError:
        raise UserError(f"{args.config} is a folder, not a configuration file") from None
    study = run_study({"run": {config.controller.name: config}}, record=False)
    outcome = study.runs["run"][config.controller.name]
    print_run(config.controller.name, outcome.metrics)
    if args.json:
        write_json(args.json, {"metrics": outcome.metrics, "settings": study.settings}, args.force)
    return 0
