"""``quadtrack envelope [CONFIG.toml] --out DIR``: success and error of controllers over a grid of start
offsets and mass scales (quadtrack.studies.envelope), as heat maps, a Markdown table and JSON."""

from pathlib import Path

from .. import config as cfg
from ..control.controllers import CONTROLLERS
from ..control.presets import ROTOR_BUDGET
from ..reports.envelope import write
from ..results.output import check_free, write_json, write_text
from ..studies.envelope import AXES, MASS_SCALES, envelope, markdown
from ..studies.paper import scenario_config
from .arguments import at_least, input_file
from .montecarlo import _controllers
from .progress import Phases
from .results import add_formats

DEFAULT_CONTROLLERS = ",".join(n for n, r in CONTROLLERS.items() if r.compared)


def register(sub):
    p = sub.add_parser(
        "envelope", help="success and error of controllers over a grid of start offsets and mass scales, as heat maps"
    )
    p.add_argument(
        "config",
        metavar="CONFIG.toml",
        nargs="?",
        type=input_file,
        help=f"nominal run (default: the paper's disturbed scenario on rotors of {list(ROTOR_BUDGET)} N)",
    )
    p.add_argument(
        "--controllers", type=_controllers, default=DEFAULT_CONTROLLERS, metavar="A,B", help="presets to fly"
    )
    p.add_argument("--points", type=at_least(2), default=13, help="values per start offset (default 13)")
    p.add_argument("--mass-points", type=at_least(2), default=5, help="values of the mass scale (default 5)")
    p.add_argument("--out", metavar="DIR", required=True, help="write envelope.json, envelope.md and the heat maps")
    add_formats(p)
    p.add_argument("--force", action="store_true", help="overwrite the files of an earlier envelope in --out")
    p.add_argument("--quiet", action="store_true", help="print neither the table nor a progress bar")
    p.set_defaults(run=run)


def _nominal(path, name: str) -> cfg.Config:
    if path is None:
        data = scenario_config("disturbed", name).model_dump()
        data["plant"] = {**data["plant"], "rotor_min": ROTOR_BUDGET[0], "rotor_max": ROTOR_BUDGET[1]}
        return cfg.Config.model_validate(data)
    data = cfg.read(path)
    data["controller"] = {**data.get("controller", {}), "name": name, "outer": {}, "inner": {}}
    return cfg.Config.model_validate(data)


def run(args):
    out = Path(args.out)
    figures = [f"{which}.{fmt}" for which in ("success", "error") for fmt in args.formats]
    for name in ("envelope.json", "envelope.md", *figures):
        check_free(out / name, args.force)
    configs = {n: _nominal(args.config, n) for n in args.controllers}
    cfg.shared_settings(configs.values())
    runs = len(configs) * len(AXES) * args.points * args.mass_points
    with Phases(args.quiet) as phases:
        phases.expect(2)
        phases.step(f"flying up to {runs} runs")
        env = envelope(configs, AXES, args.points, MASS_SCALES, args.mass_points)
        phases.step("drawing the heat maps")
        write(env, out, args.force, args.formats)
    table = markdown(env)
    write_json(out / "envelope.json", env.to_json(), args.force)
    write_text(
        out / "envelope.md",
        f"# Envelope\n\nSuccess share of the grid cells flown ({args.points} offsets x {args.mass_points} mass "
        f"scales in {list(MASS_SCALES)} per axis, each offset alone); median E of the successful runs.\n\n{table}",
        args.force,
    )
    if not args.quiet:
        phases.console.print(table, markup=False)
    return 0
