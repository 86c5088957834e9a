# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # A Monte-Carlo study with pandas
#
# A study is a run configuration plus an `[uncertainty]` section that says what each run draws.
# `quadtrack.api.montecarlo` flies every controller over the same draws and returns the summary; the
# table of runs (one row per run and controller: the draws, the status and every metric) is
# `runs.parquet` in the study's folder, which pandas reads. Here 32 runs of 5 s of
# `examples/montecarlo.toml` (the paper's disturbed scenario with the plant's mass and inertia +-20 %),
# flown by the proposed controller and PID.

# %%
import tempfile
from pathlib import Path

import pandas as pd

from quadtrack.api import montecarlo
from quadtrack.config import read
from quadtrack.montecarlo import Plan, StudyConfig

sections = read(Path("examples/montecarlo.toml"))
sections["simulation"] = {"duration": 5.0}
study = StudyConfig.model_validate(sections)
plan = Plan({name: study.nominal(name) for name in ("ppstsmc", "pid")}, study.uncertainty, runs=32, seed=1)
out = Path(tempfile.mkdtemp()) / "study"
summary = montecarlo(plan, out=out)

# %% [markdown]
# The share of runs that succeeded (no divergence, every error inside its funnel once it has closed) and
# that kept the rotor and tilt budget, then the spread of the x error:

# %%
runs = pd.read_parquet(out / "runs.parquet")
by = runs.groupby("controller")
print(by[["success", "within_budget"]].mean().to_string())
print(by["mean_abs_error_x"].quantile([0.05, 0.5, 0.95]).unstack().round(4).to_string())

# %% [markdown]
# Any column of the draws groups the metrics, here the peak tilt by the drawn mass:

# %%
runs["mass"] = pd.cut(runs["mass_scale"], [0.8, 0.9, 1.1, 1.2], labels=["light", "nominal", "heavy"])
print(runs.pivot_table("peak_tilt", "controller", "mass", observed=True).round(3).to_string())

# %% [markdown]
# The same study from the command line is `quadtrack montecarlo examples/montecarlo.toml --runs 32
# --seed 1 --controllers ppstsmc,pid --out study` (with `[simulation] duration = 5.0` in the file); it
# also writes `runs.csv`, `summary.json` and `summary.md`. Run i draws from `(seed, i)` alone, so the
# rows are the same whatever the chunk size, the thread count or a Dask cluster
# (`--scheduler tcp://host:8786`, or `scheduler=` here). The [Monte-Carlo results](../results/montecarlo.md)
# are studies of 1000 runs of 20 s.
