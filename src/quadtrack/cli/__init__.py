"""The ``quadtrack`` command: one module per subcommand, each with ``register(subparsers)``.

User errors (bad configuration, bad arguments, missing files) end with exit status 2 and one line on
stderr; anything else is an internal error: exit 1 with a line that says how to report it.
"""

import argparse
import sys

from .. import __version__
from . import montecarlo, plot, reproduce, simulate, tune
from .errors import UserError, describe, internal, interrupted

COMMANDS = (reproduce, simulate, plot, tune, montecarlo)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors: one line, status 2
        raise UserError(f"{message}; see '{self.prog} --help'")


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="quadtrack", description="Robust quadrotor trajectory-tracking control.")
    p.add_argument("--version", action="version", version=f"quadtrack {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in COMMANDS:
        module.register(sub)
    return p


def main(argv=None) -> int:
    try:
        args = parser().parse_args(argv)
        return args.run(args) or 0
    except KeyboardInterrupt:
        print(interrupted(), file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the one place that turns errors into messages
        message = describe(exc)
        if message is None:
            print(internal(exc), file=sys.stderr)
            return 1
        print(f"quadtrack: {message}", file=sys.stderr)
        return 2
