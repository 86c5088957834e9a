"""A progress bar over the phases of a command (rich.progress).

It is drawn only when stdout is a terminal and --quiet is not given; the tables printed while it runs
go through its console, so they appear above the bar.
"""

import os
import sys
from contextlib import contextmanager

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

PIPED_WIDTH = 160
"""Characters a line when stdout is not a terminal and COLUMNS is not set: rich would assume 80 and
split the tables in more parts than a file needs."""


def console() -> Console:
    """A console for tables and bars: the terminal's width (or COLUMNS, which rich reads), else
    ``PIPED_WIDTH`` into a file or pipe."""
    c = Console()
    return c if c.is_terminal or os.environ.get("COLUMNS", "").isdigit() else Console(width=PIPED_WIDTH)


COMPILING = (
    "quadtrack: compiling the {} controller's kernel, once (about a minute on 2 cores); "
    "later runs load it from numba's cache"
)
"""What a command says on stderr before a batch compiles a controller's kernel (``announcing``)."""
COMPILED = "quadtrack: compiled the {} controller's kernel in {:.0f} s"
"""What it says after."""


@contextmanager
def announcing(quiet: bool):
    """Inside, a batch that compiles a controller's kernel (``kernel.will_compile``) says so on stderr before
    (``COMPILING``) and after (``COMPILED``) unless ``quiet``: a first run otherwise sits silent (and at 0 on
    its progress bar) while it compiles."""
    from ..simulation import kernel

    def say(name: str, seconds: float | None) -> None:
        text = COMPILING.format(name) if seconds is None else COMPILED.format(name, seconds)
        print(text, file=sys.stderr, flush=True)

    previous, kernel.announce = kernel.announce, None if quiet else say
    try:
        yield
    finally:
        kernel.announce = previous


def counting_bar(console: Console, quiet: bool) -> Progress:
    """The bar of a command that counts runs or evaluations: done of total, elapsed and remaining time;
    off when ``quiet`` or when ``console`` is not a terminal."""
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=console,
        transient=True,
        disable=quiet or not console.is_terminal,
    )


class Phases:
    """``with Phases(quiet) as p``: ``p.expect(n)`` adds n phases to the total, ``p.step(text)`` marks
    the previous phase done and names the next. ``p.console`` prints above the bar."""

    def __init__(self, quiet: bool):
        self.console = console()
        self._bar = Progress(
            TextColumn("{task.description:<40}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=self.console,
            transient=True,
            disable=quiet or not self.console.is_terminal,
        )
        self._task = self._bar.add_task("", total=0)
        self._started = False

    def __enter__(self):
        self._bar.start()
        return self

    def __exit__(self, *exc):
        self._bar.stop()
        return False

    def expect(self, n: int) -> None:
        self._bar.update(self._task, total=(self._bar.tasks[0].total or 0) + n)

    def step(self, description: str) -> None:
        self._bar.update(self._task, advance=1 if self._started else 0, description=description)
        self._started = True
