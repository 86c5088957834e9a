"""The options of the commands that write a results folder (``reproduce``, ``simulate``)."""

import argparse
from pathlib import Path

from ..reports.bundle import ENTRIES
from ..reports.figures import DEFAULT_FORMATS, FORMATS
from ..results.output import STDOUT
from ..results.saved import EXPORTS, SAVED_POINTS
from .errors import UserError


def add_options(p, what: str) -> None:
    """--out, --formats, --full-series, --export, --force and --quiet; ``what`` names the runs ("saved
    runs", "the saved run")."""
    p.add_argument(
        "--out",
        metavar="DIR",
        help=f"write figures, tables, {what}, results.json and the HTML/Markdown report here",
    )
    add_formats(p)
    p.add_argument(
        "--full-series",
        action="store_true",
        help=f"save every recorded sample (default: about {SAVED_POINTS} per run, what the figures show)",
    )
    p.add_argument(
        "--export",
        metavar="FORMATS",
        type=export_kinds,
        default=(),
        help=f"also save each run as {' and/or '.join(EXPORTS[1:])} (comma-separated), beside the .npz",
    )
    p.add_argument("--force", action="store_true", help="overwrite existing result files")
    p.add_argument("--quiet", action="store_true", help="print neither the tables nor a progress bar")


def check(args) -> None:
    """Refuse, before any work, options that would do nothing (the exports are written into the --out
    folder only) or that cannot both be written (--json where the --out folder goes). ``--json -`` writes the
    JSON onto standard output and implies --quiet."""
    if args.export and not args.out:
        raise UserError(
            f"--export {','.join(args.export)} needs --out DIR: the exports are written beside "
            f"the saved runs, in DIR/runs/"
        )
    if args.json == STDOUT:
        args.quiet = True  # the JSON is the output: no table or bar may mix into it
    elif args.json and args.out:
        json_path, out = Path(args.json).absolute(), Path(args.out).absolute()
        inside = json_path.relative_to(out).parts[0] if out in json_path.parents else None
        if json_path == out or json_path in out.parents or inside in ENTRIES:
            raise UserError(
                f"--json {args.json} and --out {args.out} overlap (the folder holds "
                f"{', '.join(ENTRIES)}); write the JSON file outside the results folder"
            )


def add_formats(p) -> None:
    """--formats: the files each figure is written as."""
    p.add_argument(
        "--formats",
        metavar="FORMATS",
        type=figure_formats,
        default=DEFAULT_FORMATS,
        help=f"write each figure as {' and/or '.join(FORMATS)} (comma-separated; default {','.join(DEFAULT_FORMATS)})",
    )


def figure_formats(text: str) -> tuple:
    """``png,svg`` -> ("png", "svg"), each checked against the figure formats, none twice."""
    kinds = tuple(dict.fromkeys(k.strip() for k in text.split(",") if k.strip()))
    if not kinds or any(k not in FORMATS for k in kinds):
        bad = next((k for k in kinds if k not in FORMATS), text)
        raise argparse.ArgumentTypeError(f"{bad!r} is not a figure format; choose from {', '.join(FORMATS)}")
    return kinds


def export_kinds(text: str) -> tuple:
    """``csv,mat`` -> ("csv", "mat"), each checked against the export formats."""
    kinds = tuple(k.strip() for k in text.split(",") if k.strip())
    for k in kinds:
        if k not in EXPORTS[1:]:
            raise argparse.ArgumentTypeError(f"{k!r} is not an export format; choose from {', '.join(EXPORTS[1:])}")
    return kinds
