"""argparse types shared by the subcommands: a bad value is refused by argparse, in one line that
names the option (exit 2), before any work starts."""

import argparse

SEED_END = 2**63
"""Seeds lie in [0, 2**63): what numpy's generators and the kernel's int64 noise seeds take."""


def _whole(text: str, admissible, allowed: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = None
    if value is None or not admissible(value):
        raise argparse.ArgumentTypeError(f"must be a whole number {allowed}, got {text!r}")
    return value


def at_least(minimum: int):
    """An argparse type: a whole number >= ``minimum``."""
    return lambda text: _whole(text, lambda v: v >= minimum, f">= {minimum}")


def seed(text: str) -> int:
    """An argparse type: a seed, a whole number in [0, 2**63)."""
    return _whole(text, lambda v: 0 <= v < SEED_END, "in [0, 2**63)")


def input_file(text: str) -> str:
    """An argparse type: the path of an input file. A path ending in a separator names a folder, which
    the operating system's path handling would otherwise drop and read the file it names."""
    if text.endswith(("/", "\\")):
        raise argparse.ArgumentTypeError(
            f"{text}: ends in {text[-1]!r}, so it names a folder; give the file's path without it"
        )
    return text
