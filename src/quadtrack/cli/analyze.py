"""``quadtrack analyze CONFIG_OR_PRESET``: the describing-function analysis of a controller's attitude
channels under its vehicle's rotor lag and delay (quadtrack.studies.describing): the predicted limit
cycles, the outcome from the configured start and the critical lag and delay."""

import argparse
from pathlib import Path

from .. import config as cfg
from ..control.presets import PRESETS
from ..studies.describing import ATTITUDE, analyze, markdown
from .arguments import at_least
from .errors import UserError

VEHICLE = {"kind": "rigid_body", "vehicle": "paper"}
"""The plant a preset named alone is analysed on: the realistic paper vehicle (15 ms rotor lag, 0-15 N rotors)."""


def _channels(text: str) -> tuple:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    bad = [n for n in names if n not in ATTITUDE] or ([] if names else [text])
    if bad:
        raise argparse.ArgumentTypeError(f"{bad[0]!r} is not an attitude channel; choose among {', '.join(ATTITUDE)}")
    return names


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be a number of seconds in [0, 1], got {text!r}")
    return value


def register(sub):
    p = sub.add_parser(
        "analyze", help="describing-function analysis: predicted limit cycles, critical rotor lag and delay"
    )
    p.add_argument(
        "config",
        metavar="CONFIG_OR_PRESET",
        help="a configuration file, or a preset's name (flown on the realistic paper vehicle)",
    )
    p.add_argument("--tau-m", type=_seconds, metavar="S", help="the rotors' lag in seconds (default: the vehicle's)")
    p.add_argument("--delay", type=at_least(0), metavar="N", help="measurement delay in control periods")
    p.add_argument(
        "--channels", type=_channels, default=ATTITUDE, metavar="A,B", help="attitude channels (default phi,theta,psi)"
    )
    p.set_defaults(run=run)


def _config(args) -> cfg.Config:
    """The configuration analysed: the file's, or the preset's on ``VEHICLE``, with the options' lag and delay."""
    name = cfg.preset_name(args.config)
    if name in PRESETS:
        data = {"plant": dict(VEHICLE), "controller": {"name": name}}
    elif Path(args.config).suffix == ".toml" or Path(args.config).exists():
        data = cfg.read(args.config)
    else:
        close = cfg.closest(name, PRESETS)
        hint = f"did you mean {close!r}? " if close else ""
        raise UserError(
            f"{args.config!r} is neither a configuration file nor a preset; {hint}presets: {', '.join(PRESETS)}"
        )
    plant = dict(data.get("plant", {}))
    if args.tau_m is not None:
        plant["rotors"] = {**plant.get("rotors", {}), "tau_m": args.tau_m}
    if args.delay is not None:
        plant["sensors"] = {**plant.get("sensors", {}), "delay": args.delay}
    return cfg.Config.model_validate({**data, "plant": plant})


def run(args):
    config = _config(args)
    try:
        found = analyze(config, args.channels)
    except ValueError as exc:  # a controller or law the analysis does not cover
        raise UserError(f"{args.config}: {exc}") from None
    print(markdown(config, found), end="")
    return 0
