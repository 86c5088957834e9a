"""``quadtrack tune CONTROLLER...``: tune gains by the shared budgeted search (quadtrack.tuning)."""

import sys

from ..metrics import TABLE_CHANNELS
from ..output import STDOUT, claim, write_json
from ..tuning import CANDIDATES, SPACES, dimension, tune
from .arguments import at_least, seed
from .errors import UserError


def register(sub):
    p = sub.add_parser("tune", help="tune controllers' gains by the shared budgeted search (docs/tuning.md)")
    p.add_argument(
        "controllers",
        nargs="+",
        choices=tuple(SPACES),
        metavar="CONTROLLER",
        help=f"one or more of {', '.join(SPACES)}",
    )
    p.add_argument(
        "--candidates", type=at_least(2), default=CANDIDATES, help=f"candidates per controller (default {CANDIDATES})"
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of the search (default 0)")
    p.add_argument("--batch", type=at_least(1), default=100, help="candidates per parallel batch (default 100)")
    p.add_argument("--json", metavar="PATH", help="write every controller's result as JSON (- : onto standard output)")
    p.add_argument("--force", action="store_true", help="overwrite an existing JSON file")
    p.set_defaults(run=run)


def run(args):
    claim([args.json], args.force)
    out = sys.stderr if args.json == STDOUT else sys.stdout  # --json -: the JSON alone on standard output
    results = {}
    for name in args.controllers:
        try:
            r = tune(name, args.candidates, args.seed, args.batch, report=lambda text: print(text, file=sys.stderr))
        except RuntimeError as exc:  # no candidate inside the budget: a result the user can act on
            raise UserError(f"{exc}; try more --candidates or another --seed") from None
        results[name] = r.to_json()
        print(
            f"{name}: {dimension(name)} gains, {r.n_feasible}/{r.n_candidates} candidates inside the budget, "
            f"objective {r.best.objective:.5f}",
            file=out,
        )
        for loop, gains in r.best.gains.items():
            print(f"  {loop}: " + ", ".join(f"{g}={v:.4g}" for g, v in gains.items()), file=out)
        for scenario, m in r.best.metrics.items():
            errors = " ".join(f"{c}={m['mean_abs_error'][c]:.4f}" for c in TABLE_CHANNELS)
            print(
                f"  {scenario}: mean |e| {errors}; rotor thrust {m['min_rotor_thrust']:.2f}.."
                f"{m['peak_rotor_thrust']:.2f} N; peak tilt {m['peak_tilt']:.3f} rad",
                file=out,
            )
    if args.json:
        write_json(args.json, results, args.force)
    return 0
