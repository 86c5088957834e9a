"""A progress bar over the phases of a command (rich.progress).

It is drawn only when stdout is a terminal and --quiet is not given; the tables printed while it runs
go through its console, so they appear above the bar.
"""

from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

PIPED_WIDTH = 160
"""Characters a line when stdout is not a terminal: rich would assume 80 and wrap the tables."""


def console() -> Console:
    """A console for tables and bars: the terminal's width, or ``PIPED_WIDTH`` into a file or pipe."""
    c = Console()
    return c if c.is_terminal else Console(width=PIPED_WIDTH)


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
