"""Comparing controllers on one scenario (a notebook-style script: its ``# %%`` cells run one by one in
Jupyter or VS Code, where each ``Run`` shows itself: status, metrics, a figure of its errors).

    python examples/compare_controllers.py [OUT_FOLDER]

Every preset flies the paper's disturbed scenario for 5 s in one parallel batch (``simulate_many``); the
table gives the mean errors, the rotor thrust extremes and the peak tilt, and the tracking figure of the
proposed controller and the PID goes to OUT_FOLDER.
"""

import sys
import tempfile
from pathlib import Path

import quadtrack
from quadtrack.control.controllers import CONTROLLERS

# %% the scenario and the controllers: every base preset, the same configuration otherwise
SCENARIO = {"disturbance": {"kind": "paper"}, "simulation": {"duration": 5.0}}
runs = quadtrack.simulate_many([{**SCENARIO, "controller": {"name": name}} for name in CONTROLLERS], record=True)

# %% the table
print(f"{'controller':10} {'status':7} {'mean |e| x':>10} {'y':>7} {'z':>7} {'psi':>7} {'thrust (N)':>13} {'tilt':>6}")
for run in runs:
    m, e = run.metrics, run.metrics["mean_abs_error"]
    print(
        f"{run.controller:10} {run.status:7} {e['x']:10.4f} {e['y']:7.4f} {e['z']:7.4f} {e['psi']:7.4f} "
        f"{m['min_rotor_thrust']:6.2f}..{m['peak_rotor_thrust']:5.2f} {m['peak_tilt']:6.3f}"
    )
best = min(runs, key=lambda r: sum(r.metrics["mean_abs_error"][c] for c in ("x", "y", "z")))
print(f"smallest sum of the position errors: {best.controller}")

# %% one run in detail (in a notebook, this cell shows the run itself)
runs[0]  # noqa: B018 - a notebook shows the last expression of a cell

# %% figures of two of them
out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp(prefix="quadtrack-"))
for run in (r for r in runs if r.controller in ("ppstsmc", "pid")):
    paths = run.plot(out / run.controller, names=("tracking",), force=True)
    print(f"{run.controller}: " + ", ".join(str(p) for p in paths))
