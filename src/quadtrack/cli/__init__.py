"""The ``quadtrack`` command: one module per subcommand, each with ``register(subparsers)``.

User errors (bad configuration, bad arguments, missing files) end with exit status 2 and one line on
stderr; anything else is an internal error: exit 1 with a line that says how to report it. Ctrl-C
(SIGINT), SIGTERM and SIGHUP end with exit status 130 and one line, whenever they come: this module imports
only the standard library, and ``main`` imports the subcommands (numba, numpy, matplotlib, ...) once
its handlers are in place.
"""

import argparse
import signal
import sys
from contextlib import contextmanager

from .._version import __version__
from .errors import UserError, describe, internal, interrupted
from .progress import announcing

INTERRUPTED = 130
"""Exit status after Ctrl-C or a ``STOPPING`` signal."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own usage errors: one line, status 2
        raise UserError(f"{message}; see '{self.prog} --help'")


def parser() -> argparse.ArgumentParser:
    from . import (
        analyze,
        envelope,
        montecarlo,
        plot,
        reproduce,
        simulate,
        tune,
    )  # the heavy imports: after main's handlers

    p = _Parser(prog="quadtrack", description="Robust quadrotor trajectory-tracking control.")
    p.add_argument("--version", action="version", version=f"quadtrack {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for module in (reproduce, simulate, plot, tune, montecarlo, envelope, analyze):
        module.register(sub)
    return p


STOPPING = (signal.SIGTERM, signal.SIGHUP)
"""Signals handled as Ctrl-C (the same clean-up, message and status): a request to stop, and the
terminal or the caller going away."""


def _terminated(signum, frame):
    raise KeyboardInterrupt


@contextmanager
def _signals():
    """The ``STOPPING`` signals raise KeyboardInterrupt while the command runs (their previous handlers
    are restored after, for a command run in-process); SIGINT does already, unless it was ignored when
    Python started."""
    previous = {s: signal.signal(s, _terminated) for s in STOPPING}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


@contextmanager
def _held():
    """Ctrl-C and the ``STOPPING`` signals that come while the subcommands are imported are held until the
    imports end, then raised: a KeyboardInterrupt inside an extension module's initialisation leaves it
    half-loaded (numpy then refuses to load again), which would end in an ImportError, not status 130.
    A signal ignored when Python started stays ignored."""
    came = []
    held = [s for s in (signal.SIGINT, *STOPPING) if signal.getsignal(s) is not signal.SIG_IGN]
    previous = {s: signal.signal(s, lambda signum, frame: came.append(signum)) for s in held}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
    if came:
        raise KeyboardInterrupt


def main(argv=None) -> int:
    try:
        with _signals():
            with _held():
                p = parser()
            args = p.parse_args(argv)
            with announcing(getattr(args, "quiet", False)):  # as given: --json - makes a command quiet later
                return args.run(args) or 0
    except KeyboardInterrupt:
        print(interrupted(), file=sys.stderr)
        return INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - the one place that turns errors into messages
        message = describe(exc)
        if message is None:
            print(internal(exc), file=sys.stderr)
            return 1
        print(f"quadtrack: {message}", file=sys.stderr)
        return 2
