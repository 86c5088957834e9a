"""A Monte-Carlo robustness study from Python, with small run counts (a notebook-style script: its
``# %%`` cells run one by one in Jupyter or VS Code).

    python examples/montecarlo_study.py [OUT_FOLDER]

The same steps as ``quadtrack montecarlo examples/montecarlo.toml --runs 16 --seed 1 --controllers
ppstsmc,pid --out OUT_FOLDER/study``: the study file (a run configuration and its ``[uncertainty]``: the
plant's mass and inertia +-20 %), one nominal configuration per controller, a ``Plan`` of the runs and
``quadtrack.api.montecarlo`` (``montecarlo.run_study``), which flies every controller over the same draws
and writes runs.csv, runs.parquet and summary.json; its summary shows itself in Jupyter. The runs are 5 s
here instead of 20 s.
"""

import sys
import tempfile
from pathlib import Path

from quadtrack.api import montecarlo
from quadtrack.config import read
from quadtrack.montecarlo import Plan, StudyConfig, read_rows

# %% the study: examples/montecarlo.toml, 5 s runs
sections = read(Path(__file__).resolve().parent / "montecarlo.toml")
study = StudyConfig.model_validate({**sections, "simulation": {"duration": 5.0}})
plan = Plan({name: study.nominal(name) for name in ("ppstsmc", "pid")}, study.uncertainty, runs=16, seed=1)

# %% the runs, kept chunk by chunk in the folder
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="quadtrack-"))
summary = montecarlo(plan, chunk_size=8, out=out / "study", force=True)  # in Jupyter, `summary` shows itself
print(f"{len(read_rows(out / 'study'))} rows (runs x controllers) in {out / 'study'}")

# %% the summary: success rate and the mean errors' spread over the draws
for name, s in summary["controllers"].items():
    z = s["metrics"]["mean_abs_error_z"]
    print(
        f"{name:8} success {s['success_rate']:.0%}, diverged {s['diverged']}; mean |e_z| median {z['median']:.4f} m "
        f"(5-95 %: {z['p5']:.4f}..{z['p95']:.4f})"
    )
