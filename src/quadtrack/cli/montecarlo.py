"""``quadtrack montecarlo CONFIG.toml --runs N --seed S``: a Monte-Carlo robustness study
(quadtrack.montecarlo), in-process or on a Dask cluster, kept chunk by chunk so it can be resumed."""

import argparse
import sys
from pathlib import Path

from .. import config as cfg
from ..control.presets import PRESETS
from ..montecarlo import DASK_MISSING, DEFAULT_CHUNK_SIZE, Plan, StudyConfig, StudyFolderError, hardest, run_study
from ..reports.montecarlo import markdown_summary, print_summary
from ..results.output import counted, write_text
from .arguments import at_least, input_file, seed
from .errors import UserError
from .progress import console as make_console
from .progress import counting_bar


def _controllers(text: str) -> list:
    names = [n.strip() for n in text.split(",") if n.strip()]
    names = [cfg.preset_name(n) for n in names]
    unknown = [n for n in names if n not in PRESETS]
    if unknown or not names:
        name = unknown[0] if unknown else text
        close = cfg.closest(name, PRESETS)
        hint = f"did you mean {close!r}? " if close else ""
        raise argparse.ArgumentTypeError(f"unknown controller {name!r}; {hint}choose among {', '.join(PRESETS)}")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"a controller is listed twice in {text!r}")
    return names


def register(sub):
    p = sub.add_parser(
        "montecarlo",
        help="Monte-Carlo robustness study of one or more controllers under the "
        "uncertainty of a TOML file's [uncertainty] section",
    )
    p.add_argument(
        "config", metavar="CONFIG.toml", type=input_file, help="run configuration plus an [uncertainty] section"
    )
    p.add_argument(
        "--runs", type=at_least(1), required=True, help="number of drawn runs (each flown by every controller)"
    )
    p.add_argument("--seed", type=seed, required=True, help="seed of the draws; run i draws from (seed, i)")
    p.add_argument(
        "--controllers",
        type=_controllers,
        metavar="A,B",
        help="comma-separated presets flown over the same draws (default: the file's controller)",
    )
    p.add_argument(
        "--out",
        metavar="DIR",
        help="write runs.csv, runs.parquet, summary.json, summary.md here, and each chunk as it finishes (chunks/)",
    )
    p.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run the chunks on this Dask distributed scheduler (e.g. tcp://host:8786)",
    )
    p.add_argument("--resume", action="store_true", help="continue the interrupted study in --out")
    p.add_argument(
        "--chunk-size",
        type=at_least(1),
        metavar="K",
        help=f"runs per chunk (default {DEFAULT_CHUNK_SIZE}, or the resumed study's)",
    )
    p.add_argument("--force", action="store_true", help="start over in an --out folder that holds a study")
    p.add_argument("--quiet", action="store_true", help="print neither the summary nor a progress bar")
    p.set_defaults(run=run)


def run(args):
    if args.resume and not args.out:
        raise UserError("--resume needs the --out folder of the study to continue")
    if args.scheduler:
        _need_dask()
    study = StudyConfig.model_validate(cfg.read(args.config))
    names = args.controllers or [study.controller.name]
    plan = Plan({n: study.nominal(n) for n in names}, study.uncertainty, args.runs, args.seed)
    u = study.uncertainty
    worst = cfg.funnel_feasibility(
        hardest(cfg.build_spec(study.nominal()), u),
        study.simulation.duration,
        start_offset=(max(map(abs, u.initial_position)),) * 3,
        mass_scale=u.mass_scale[1],
    )
    if worst:
        print(f"quadtrack: {worst} (the study's worst start, mass, rotor ceiling and reference)", file=sys.stderr)
    for n in names:
        lag = cfg.oscillation_feasibility(cfg.build_spec(study.nominal(n)), study.simulation.dt)
        if lag:
            print(f"quadtrack: {n}: {lag} (the study's nominal vehicle)", file=sys.stderr)
    console = make_console()
    bar = counting_bar(console, args.quiet)
    task = bar.add_task(f"{counted(args.runs, 'run')} x {counted(len(names), 'controller')}", total=args.runs)
    try:
        with bar:
            summary = run_study(
                plan,
                args.chunk_size,
                args.out,
                args.resume,
                args.force,
                args.scheduler,
                on_chunk=lambda n: bar.advance(task, n),
            )
        if args.out:
            write_text(Path(args.out) / "summary.md", markdown_summary(summary), force=True)
    except StudyFolderError as exc:
        raise UserError(str(exc)) from None
    except KeyboardInterrupt:
        kept = f"; the finished chunks are kept in {args.out}, --resume continues" if args.out else ""
        print(f"quadtrack: interrupted{kept}", file=sys.stderr)
        return 130
    if not args.quiet:
        print_summary(summary, console)
    return 0


def _need_dask() -> None:
    """Refuse --scheduler before any work when dask.distributed cannot be imported."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise UserError(DASK_MISSING) from None
