"""``quadtrack plot RUN.npz [RUN.npz ...] --out DIR``: the figures of saved runs, without simulating.

Runs of the same scenario are overlaid, in the order given, as ``reproduce --out`` draws them; the
figures land in ``DIR/figures/<scenario>/``, the same paths as in a results folder.
"""

from ..config import unreadable
from ..reports import bundle
from ..results import saved
from .arguments import input_file
from .errors import UserError
from .progress import Phases
from .results import add_formats


def register(sub):
    p = sub.add_parser("plot", help="draw the figures of saved runs (.npz) again, without simulating")
    p.add_argument(
        "runs", metavar="RUN.npz", nargs="+", type=input_file, help="saved runs, e.g. DIR/runs/normal/ppstsmc.npz"
    )
    p.add_argument("--out", metavar="DIR", required=True, help="write DIR/figures/<scenario>/<figure>.<format>")
    add_formats(p)
    p.add_argument("--force", action="store_true", help="overwrite existing figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(run=run)


def run(args):
    groups, files = {}, {}
    for path in args.runs:
        try:
            run = saved.load(path)
        except ValueError as exc:
            raise UserError(str(exc)) from None
        except OSError as exc:  # missing, a folder, unreadable: worded as for a configuration file
            raise UserError(unreadable(path, exc)) from None
        group = groups.setdefault(run.scenario, [])
        if any(r.controller == run.controller for r in group):
            raise UserError(
                f"{path}: a second run of scenario {run.scenario!r} by {run.controller!r}; "
                f"give each scenario's controller once"
            )
        group.append(run)
        files.setdefault(run.scenario, []).append(path)
    with Phases(args.quiet) as phases, bundle.staged(args.out, args.force, bundle.FIGURE_ENTRIES) as stage:
        phases.expect(bundle.figure_count(groups))
        bundle.draw(stage, groups, files, phases.step, bundle.cpus(), args.formats)
    return 0
