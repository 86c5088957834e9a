"""Tuning a controller's gains with the shared CMA-ES procedure, on a tiny budget (a notebook-style
script: its ``# %%`` cells run one by one in Jupyter or VS Code).

    python examples/tune_gains.py [OUT_FOLDER]   (the folder is not used: nothing is written)

``quadtrack.studies.tuning.tune`` is what ``quadtrack tune`` runs (docs/tuning.md): CMA-ES from the paper-tuned
gains, every candidate flying every training scenario in one parallel batch, success inside the budget
(rotor thrust in [0, 15] N, tilt at most 0.6 rad) as a constraint, mean error + CVaR as the objective.
Here 24 candidates on 8 scenarios drawn from examples/robust-tune.toml, then a held-out test.
"""

# %% the training scenarios: 8 draws of examples/robust-tune.toml; held out: 20 of another distribution
from pathlib import Path

from quadtrack import config
from quadtrack.montecarlo import StudyConfig
from quadtrack.studies.scenario_sets import drawn_set
from quadtrack.studies.tuning import START, Evaluator, dimension, tune

here = Path(__file__).resolve().parent
train = drawn_set(StudyConfig.model_validate(config.read(here / "robust-tune.toml")), runs=8, seed=0)
held_out = train.after(StudyConfig.model_validate(config.read(here / "robust-tune-held-out.toml")), 20)

# %% the search: 24 candidates of the PID's gains, 12 a generation, seed 0
result = tune("pid", train, evaluations=24, population=12, seed=0)
print(f"pid: {dimension('pid')} gains, training scenarios passed {result.score.passed}/{result.score.scenarios}")
for loop, gains in result.gains.items():
    print(f"  {loop}: " + ", ".join(f"{g}={v:.4g}" for g, v in gains.items()))

# %% the held-out test: the tuned gains against the start's (the paper-tuned gains)
tuned, start = Evaluator("pid", held_out)([result.gains, START["pid"]])
for label, s in (("tuned", tuned), ("paper-tuned", start)):
    print(f"  held-out, {label} gains: success {s.passed}/{s.scenarios}, mean error {s.mean_error:.4f}")
