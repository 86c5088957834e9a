"""Monte-Carlo robustness studies: many runs of one or more controllers under drawn uncertainty.

A study file is a run configuration (``config.Config``: the nominal plant, the controller's model, the
reference, the disturbance, the initial state, the simulation) with one more section, ``[uncertainty]``,
that says what varies from run to run and how. The draws change the plant's truth only; the controller
keeps its nominal model, and every controller of a study flies the same draws.

One module per concern:

- ``uncertainty``: the ``[uncertainty]`` schema and ``StudyConfig``;
- ``draws``: the draws of run i from ``(seed, i)`` alone, and ``perturbed`` runs;
- ``plan``: ``Plan`` (what a study is and what identifies its results) and its ``Chunks``;
- ``rows``, ``summary``: the table of runs and its statistics per controller;
- ``storage``: the study folder (manifest, verified chunks, lock, results);
- ``execution``: ``run_study``, chunk by chunk on threads or a Dask cluster.

The rendering of a summary (terminal and Markdown tables) is ``reports.montecarlo``'s, called by the
command line: nothing here imports ``reports``.
"""

from ..results.output import OutputExists
from .draws import DRAW_COLUMNS, DRAWS, LATE_DRAWS, draw, hardest, perturbed
from .execution import DASK_MISSING, SCHEDULER_TIMEOUT, run_study, simulate_chunk
from .plan import FORMAT, MAX_ROWS, Chunks, Plan
from .rows import chunk_rows, flatten, run_row
from .storage import DEFAULT_CHUNK_SIZE, RESULT_FILES, Folder, StudyFolderError, read_rows
from .summary import PERCENTILES, SUMMARY_DEFINITIONS, summarize
from .uncertainty import RANGES, SCALES, StudyConfig, UncertaintyConfig

__all__ = [
    "DASK_MISSING",
    "DEFAULT_CHUNK_SIZE",
    "DRAWS",
    "DRAW_COLUMNS",
    "FORMAT",
    "LATE_DRAWS",
    "MAX_ROWS",
    "PERCENTILES",
    "RANGES",
    "RESULT_FILES",
    "SCALES",
    "SCHEDULER_TIMEOUT",
    "SUMMARY_DEFINITIONS",
    "Chunks",
    "Folder",
    "OutputExists",
    "Plan",
    "StudyConfig",
    "StudyFolderError",
    "UncertaintyConfig",
    "chunk_rows",
    "draw",
    "flatten",
    "hardest",
    "perturbed",
    "read_rows",
    "run_row",
    "run_study",
    "simulate_chunk",
    "summarize",
]
