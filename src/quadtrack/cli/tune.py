"""``quadtrack tune CONTROLLER... [--scenarios FILE.toml]``: tune gains by the shared CMA-ES procedure
(quadtrack.studies.tuning) on the paper's scenarios or on scenarios drawn from a study file, and test the
result on held-out scenarios.

With ``--out DIR`` the folder keeps, per controller, the state of its search (``<name>.state.json``:
a rerun continues it) and a configuration that ``quadtrack simulate`` flies as it is
(``<name>.toml``: the training file's nominal run with the tuned gains), and for the whole command
``summary.json`` and ``report.md``.
"""

import sys
from pathlib import Path

from .. import config as cfg
from ..config import Config, build_spec
from ..control.controllers import CONTROLLERS
from ..control.presets import build
from ..model.vehicles import VEHICLES
from ..montecarlo import StudyConfig
from ..results.output import STDOUT, claim, write_json, write_text
from ..simulation.metrics import run_metrics
from ..simulation.run import simulate
from ..studies.scenario_sets import ScenarioSet, pooled, seed_set, vehicle_study
from ..studies.tuning import (
    EVALUATIONS,
    POPULATION,
    SCENARIO_RUNS,
    SPACES,
    START,
    Evaluator,
    StateMismatch,
    overrides,
    tune,
)
from .arguments import at_least, input_file, seed
from .errors import UserError
from .progress import console as make_console
from .progress import counting_bar

HELD_OUT_RUNS = 100
"""Default number of held-out scenarios."""
CMA_MISSING = "quadtrack tune needs cma (CMA-ES), which is not installed: pip install 'quadtrack[tune]'"


def register(sub):
    p = sub.add_parser("tune", help="tune controllers' gains by the shared CMA-ES procedure (docs/tuning.md)")
    p.add_argument(
        "controllers",
        nargs="+",
        choices=tuple(SPACES),
        metavar="CONTROLLER",
        help=f"one or more of {', '.join(SPACES)}",
    )
    p.add_argument(
        "--scenarios",
        metavar="FILE.toml",
        nargs="+",
        type=input_file,
        help="study file(s) whose [uncertainty] the training scenarios are drawn from, pooled (e.g. one file "
        "per reference; they must share [simulation]; default: the paper's two scenarios)",
    )
    p.add_argument(
        "--vehicle",
        choices=tuple(VEHICLES),
        metavar="NAME",
        help="tune on the scenarios of vehicle preset NAME (studies.scenario_sets.vehicle_study: its rigid body, "
        f"rotor lag drawn around its own, noise, delay; one of {', '.join(VEHICLES)}); instead of --scenarios",
    )
    p.add_argument(
        "--runs",
        type=at_least(1),
        default=SCENARIO_RUNS,
        help=f"training scenarios drawn from each --scenarios file (default {SCENARIO_RUNS})",
    )
    p.add_argument(
        "--evaluations",
        type=at_least(2),
        default=EVALUATIONS,
        help=f"candidates per controller, a multiple of --population (default {EVALUATIONS})",
    )
    p.add_argument(
        "--population", type=at_least(2), default=POPULATION, help=f"candidates per generation (default {POPULATION})"
    )
    p.add_argument("--seed", type=seed, default=0, help="seed of the search and of the draws (default 0)")
    p.add_argument(
        "--held-out",
        metavar="FILE.toml",
        nargs="+",
        type=input_file,
        help="study file(s) of the held-out test scenarios, pooled (default: the --scenarios files; drawn at run "
        "indices the training did not use)",
    )
    p.add_argument(
        "--held-out-runs",
        type=at_least(1),
        default=HELD_OUT_RUNS,
        help=f"held-out scenarios from each --held-out file (default {HELD_OUT_RUNS})",
    )
    p.add_argument("--out", metavar="DIR", help="keep the searches' state and write the results here (rerun: resume)")
    p.add_argument("--json", metavar="PATH", help="write the summary as JSON (- : onto standard output)")
    p.add_argument("--force", action="store_true", help="start over the searches in --out; overwrite --json")
    p.add_argument("--quiet", action="store_true", help="print neither the results nor a progress bar")
    p.set_defaults(run=run)


def _study(path) -> StudyConfig:
    return StudyConfig.model_validate(cfg.read(path))


def _studies(paths, single: str, prefix: str = "") -> dict:
    """Label -> study of the files ``paths``: ``single`` for one file (the names of earlier tunings), else
    ``prefix`` and each file's stem (made unique by its position)."""
    if len(paths) == 1:
        return {single: _study(paths[0])}
    stems = [Path(p).stem for p in paths]
    return {
        prefix + (s if stems.count(s) == 1 else f"{s}.{i}"): _study(p) for i, (s, p) in enumerate(zip(stems, paths))
    }


def _scenario_sets(args) -> tuple:
    """The training set (the pooled --scenarios files, the --vehicle's scenarios, or the paper's two) and the
    held-out set (the pooled --held-out files, by default the training's studies, at run indices after the
    training's; None without either)."""
    train = seed_set()
    if args.scenarios and args.vehicle:
        raise UserError("--vehicle and --scenarios: give one (a study file names its own vehicle in [plant])")
    studies = _studies(args.scenarios, "train") if args.scenarios else None
    if args.vehicle:
        studies = {"train": vehicle_study(args.vehicle)}
    if studies:
        train = _sharing("--scenarios", lambda: pooled(studies, args.runs, args.seed))
    tests = _studies(args.held_out, "held-out", "held-out:") if args.held_out else None
    if tests is None and studies:
        one = len(studies) == 1
        tests = {("held-out" if one else f"held-out:{k}"): v for k, v in studies.items()}
    if tests is None:
        return train, None
    return train, _sharing("--held-out", lambda: train.after_each(tests, args.held_out_runs))


def _sharing(option: str, make):
    """``make()``, refused in one line when the files of ``option`` do not share [simulation]."""
    try:
        return make()
    except ValueError:
        raise UserError(
            f"{option}: the files must share their [simulation] settings (one batch flies them all)"
        ) from None


def run(args):
    try:
        import cma  # noqa: F401
    except ImportError:
        raise UserError(CMA_MISSING) from None
    if args.evaluations % args.population:
        raise UserError(
            f"--evaluations ({args.evaluations}) must be a multiple of --population ({args.population}), "
            f"e.g. {args.evaluations - args.evaluations % args.population or args.population}"
        )
    out = Path(args.out) if args.out else None
    kept = [] if out is None else [*(_state(out, n) for n in args.controllers), out / "summary.json", out / "report.md"]
    claim(kept, True)  # rewritten by every rerun (the searches resume), but never through a planted link
    claim([args.json], args.force)
    train, test = _scenario_sets(args)
    for name in args.controllers:  # every draw inside every funnel, before any work
        train.check(name)
        if test is not None:
            test.check(name)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    console = make_console()
    if args.json == STDOUT:  # the JSON alone on standard output
        console.file = sys.stderr
    bar = counting_bar(console, args.quiet)
    results = {}
    with bar:
        task = bar.add_task(
            f"tuning {len(args.controllers)} controller(s) on {len(train)} scenario(s)",
            total=args.evaluations * len(args.controllers),
        )
        for name in args.controllers:
            results[name] = _tune_one(name, train, test, args, out, lambda n: bar.advance(task, n))
            if not args.quiet:
                _print(console, results[name])
    summary = {
        "controllers": results,
        "budget": {
            "evaluations": args.evaluations,
            "population": args.population,
            "seed": args.seed,
            "scenarios": len(train),
            "held_out": len(test) if test is not None else 0,
        },
        "training": train.manifest(),
        "held_out": test.manifest() if test is not None else None,
    }
    if out is not None:
        write_json(out / "summary.json", summary, force=True)
        write_text(out / "report.md", markdown(summary), force=True)
    if args.json:
        write_json(args.json, summary, args.force)
    return 0


def _state(out: Path, name: str) -> Path:
    """The state file of the search of controller ``name`` in the folder ``out``."""
    return out / f"{name}.state.json"


def _tune_one(name: str, train: ScenarioSet, test: ScenarioSet | None, args, out, advance) -> dict:
    state = _state(out, name) if out is not None else None
    if state is not None and args.force:
        state.unlink(missing_ok=True)
    try:
        r = tune(name, train, args.evaluations, args.population, args.seed, state, advance)
    except StateMismatch as exc:
        raise UserError(f"{exc}; --force starts it over") from None
    result = r.to_json()
    data = train.parts[0].study.nominal(name).model_dump()
    data["controller"] = {**data["controller"], **overrides(build(CONTROLLERS[name], r.gains))}
    config = Config.model_validate(data)  # the run that `quadtrack simulate <name>.toml` flies
    settings = config.simulation.settings()
    flown = simulate(build_spec(config), settings, record=False)
    result["toml_run"] = run_metrics(flown.metrics[0], int(flown.status[0]), settings.dt)
    if out is not None:
        write_text(out / f"{name}.toml", _toml_header(name, args) + cfg.dumps(data), force=True)
    if test is not None:
        tuned, start = Evaluator(name, test)([r.gains, START[name]])
        result["held_out"] = {"tuned": vars(tuned), "start": vars(start)}
    return result


def _toml_header(name: str, args) -> str:
    source = "the paper's two scenarios"
    if args.scenarios:
        source = f"--scenarios {' '.join(args.scenarios)} --runs {args.runs}"
    if args.vehicle:
        source = f"--vehicle {args.vehicle} --runs {args.runs}"
    return (
        f"# {name} tuned by quadtrack tune on {source}, {args.evaluations} evaluations "
        f"(population {args.population}), seed {args.seed}.\n# quadtrack simulate flies it as it is.\n\n"
    )


def _share(s: dict) -> str:
    return f"{s['passed']}/{s['scenarios']}"


def _num(v) -> str:
    return "-" if v is None else f"{v:.4f}"


HEADERS = (
    "Controller",
    "train passed",
    "train J",
    "held-out success (tuned)",
    "mean E",
    "CVaR E",
    "held-out success (start)",
    "mean E",
    "CVaR E",
)


def _row(r: dict) -> list:
    row = [r["controller"], _share(r["score"]), f"{r['score']['objective']:.4f}"]
    for which in ("tuned", "start"):
        s = r.get("held_out", {}).get(which)
        row += [_share(s), _num(s["mean_error"]), _num(s["cvar_error"])] if s else ["-", "-", "-"]
    return row


def markdown(summary: dict) -> str:
    """The summary as a Markdown table and its definitions."""
    b = summary["budget"]
    lines = [
        "# Robust tuning",
        "",
        f"CMA-ES, {b['evaluations']} evaluations (population {b['population']}) per controller, seed {b['seed']}, "
        f"{b['scenarios']} training scenario(s), {b['held_out']} held-out scenario(s).",
        "",
        "| " + " | ".join(HEADERS) + " |",
        "|" + "---|" * len(HEADERS),
    ]
    lines += ["| " + " | ".join(_row(r)) + " |" for r in summary["controllers"].values()]
    lines += [
        "",
        "E: sum of the mean |e| of x, y, z (m) and psi (rad) of a run; mean and CVaR (mean of the worst 20 %) "
        "over the scenarios passed (a success inside the rotor and tilt budget). J: the tuning objective "
        "(docs/tuning.md). Start: the gains the search starts from, the paper-tuned ones (tuned on the "
        "paper's scenarios).",
    ]
    return "\n".join(lines) + "\n"


def _print(console, r: dict) -> None:
    s = r["score"]
    console.print(
        f"{r['controller']}: {r['evaluations']} evaluations, training scenarios passed {_share(s)}, "
        f"objective {s['objective']:.5f}" + (f" (first failure {s['reason']})" if s["reason"] else "")
    )
    for loop, table in r["overrides"].items():
        flat = {
            f"{k}.{sub}" if isinstance(v, dict) else k: x
            for k, v in table.items()
            for sub, x in (v.items() if isinstance(v, dict) else [(None, v)])
        }
        console.print(f"  [controller.{loop}] " + ", ".join(f"{k}={v:.6g}" for k, v in flat.items()), markup=False)
    if "held_out" in r:
        for which, h in r["held_out"].items():
            console.print(
                f"  held-out ({which} gains): success {_share(h)}, mean E {_num(h['mean_error'])}, "
                f"CVaR E {_num(h['cvar_error'])}"
            )
