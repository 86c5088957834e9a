"""Tuning a controller's gains with the shared budgeted search, on a tiny budget (a notebook-style script:
its ``# %%`` cells run one by one in Jupyter or VS Code).

    python examples/tune_gains.py [OUT_FOLDER]   (the folder is not used: nothing is written)

``quadtrack.tuning.tune`` is what ``quadtrack tune`` runs (docs/tuning.md): a Latin hypercube, then
Gaussian steps around the best candidate inside the budget (rotor thrust in [0, 15] N, tilt at most
0.6 rad), every candidate flying both seed scenarios (20 s at 1 kHz) in one parallel batch. Here 24
candidates instead of the published 3000, so the result falls short of the preset's.
"""

# %% the search: 24 candidates of the PID's 8 gains, seed 0
from quadtrack.control.presets import GAINS
from quadtrack.tuning import Evaluator, dimension, tune

result = tune("pid", 24, seed=0, batch=12, report=print)
print(f"pid: {dimension('pid')} gains, {result.n_feasible}/{result.n_candidates} candidates inside the budget")

# %% the best candidate's gains and errors, against the preset's (tuned with 3000 candidates)
for loop, gains in result.best.gains.items():
    print(f"  {loop}: " + ", ".join(f"{g}={v:.4g}" for g, v in gains.items()))
published = Evaluator("pid")([GAINS["pid"]])[0]
print(
    f"objective (sum of the seed's mean errors over both scenarios): {result.best.objective:.5f} with 24 "
    f"candidates, {published.objective:.5f} for the preset"
)
for scenario, m in result.best.metrics.items():
    print(
        f"  {scenario}: mean |e_z| {m['mean_abs_error']['z']:.4f} m, peak rotor thrust "
        f"{m['peak_rotor_thrust']:.2f} N, peak tilt {m['peak_tilt']:.3f} rad"
    )
