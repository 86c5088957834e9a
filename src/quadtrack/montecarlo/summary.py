"""Statistics of a study's table per controller: success and budget rates, divergences, statuses, and
the mean, median and percentiles of every figure. The table is read a column at a time, so the
memory is a few columns of the table whatever the number of runs."""

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc

from .._version import __version__
from ..control.presets import ROTOR_BUDGET, TILT_BUDGET
from ..core import layout as L
from ..simulation.metrics import DEFINITIONS

PERCENTILES = (5, 95)
SUMMARY_SKIP = {"run", "noise_seed", "success", "within_budget", "diverged", "status"}
"""Columns that are not figures of merit (identifiers and flags)."""


def summarize(schema: pa.Schema, column, plan) -> dict:
    """Per controller of ``plan``: the success rate (``metrics.succeeded``), the divergence
    count, and for every numeric column its mean, median and 5th / 95th percentile (numpy's linear
    interpolation) over the runs that did not diverge and have a value.

    Parameters
    ----------
    schema : pyarrow.Schema
        The table's schema (its numeric columns are the figures).
    column : callable
        ``column(name)`` reads one column of the table (a pyarrow array), one at a time.
    plan : Plan
        The study (its controllers, runs, seed, uncertainty and settings go into the summary).

    Returns
    -------
    dict
        JSON-ready: per controller, then the study's description, definitions and version.
    """
    numeric = [
        f.name
        for f in schema
        if f.name not in SUMMARY_SKIP and (pa.types.is_integer(f.type) or pa.types.is_floating(f.type))
    ]
    controller, diverged = column("controller"), column("diverged").to_numpy(zero_copy_only=False)
    out = {}
    for name in plan.controllers:
        mine = pc.equal(controller, name).to_numpy(zero_copy_only=False)
        kept = mine & ~diverged
        n = int(mine.sum())
        out[name] = {
            "runs": n,
            "success_rate": _count(column("success"), mine) / n,
            "within_budget_rate": _count(column("within_budget"), mine) / n,
            "diverged": n - int(kept.sum()),
            "statuses": _statuses(column("status"), mine),
            "metrics": {col: _spread(column(col), kept) for col in numeric},
        }
    return {
        "controllers": out,
        "runs": plan.runs,
        "seed": plan.seed,
        "uncertainty": plan.uncertainty.model_dump(),
        "simulation": next(iter(plan.configs.values())).simulation.model_dump(),
        "definitions": {**DEFINITIONS, **SUMMARY_DEFINITIONS},
        "version": __version__,
    }


def _spread(values, kept) -> dict:
    """Mean, median, 5th and 95th percentile and count of the finite ``values`` of the runs ``kept``."""
    v = values.filter(pa.array(kept)).drop_null().to_numpy(zero_copy_only=False).astype(float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"mean": None, "median": None, "p5": None, "p95": None, "n": 0}
    lo, hi = np.percentile(v, PERCENTILES)
    return {"mean": float(v.mean()), "median": float(np.median(v)), "p5": float(lo), "p95": float(hi), "n": int(v.size)}


def _statuses(status, mine) -> dict:
    """Status -> count over the runs ``mine``, in the order of their first run, as the table lists them."""
    names, first, counts = np.unique(
        status.filter(pa.array(mine)).to_numpy(zero_copy_only=False), return_index=True, return_counts=True
    )
    return {str(names[k]): int(counts[k]) for k in np.argsort(first)}


def _count(flags, mask) -> int:
    return int(flags.to_numpy(zero_copy_only=False)[mask].sum())


SUMMARY_DEFINITIONS = {
    "success_rate": "share of runs that did not diverge and kept every error inside its prescribed funnel once "
    f"it had closed (rho <= {L.FUNNEL_CLOSED:g} rhoinf); re-opened or widened funnels do not count",
    "within_budget_rate": f"share of runs that did not diverge and kept every rotor thrust in {list(ROTOR_BUDGET)} N "
    f"and the peak tilt at most {TILT_BUDGET} rad (the tuning budget)",
    "statistics": "mean, median, 5th and 95th percentile over the runs that did not diverge and have the "
    "figure (max rise: the runs in which every channel rose; summary.json gives each count n)",
    "funnel_worst_max": "max over the channels and the run of |e| / funnel bound (< 1 inside); often set "
    "at t = 0 by the initial error",
    "funnel_worst_late_max": f"max over the channels of |e| / funnel bound once each funnel has closed "
    f"(rho <= {L.FUNNEL_CLOSED:g} rhoinf): how much of the prescribed steady-state band "
    "the error uses",
}
