# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       format_name: percent
# ---

# %% [markdown]
# # Reproduce the paper in ten lines
#
# The paper compares its proposed controller with EERL and IFPRRL on two scenarios: the paper's
# trajectory without disturbance ("normal") and with its disturbance on all six channels ("disturbed").
# `quadtrack.simulate` flies one configuration; every field left out takes the paper's value, so a
# scenario is a dict of the sections that differ. The rotors give 0 to 15 N, the budget every preset was
# tuned under.

# %%
import quadtrack

rotors = {"rotor_min": 0.0, "rotor_max": 15.0}  # N, the tuning budget (the paper's state no limit)
for scenario, disturbance in (("normal", "none"), ("disturbed", "paper")):
    for name in ("ppstsmc", "eerl", "ifpprl"):
        config = {"plant": rotors, "controller": {"name": name}, "disturbance": {"kind": disturbance}}
        run = quadtrack.simulate(config, record=False)
        e = run.metrics["mean_abs_error"]
        print(f"{scenario:9} {name:7} {run.status}  x {e['x']:.4f}  y {e['y']:.4f}  z {e['z']:.4f}  psi {e['psi']:.4f}")

# %% [markdown]
# These are the "Proposed", "EERL" and "IFPRRL" rows of [the paper's tables](../results/paper.md), which
# `quadtrack reproduce` prints for every preset with the rise times, thrusts, funnel use and the verdict
# on the paper's claim. Add `"-papertuned"` to a name (`"ppstsmc-papertuned"`) for the gains tuned on these
# two scenarios only.
#
# A run keeps its time series unless `record=False`; `run.to_pandas()` gives them as a data frame
# indexed by time, here the proposed controller's largest z error in the disturbed scenario after the
# funnel has closed (t > 5 s):

# %%
run = quadtrack.simulate({"plant": rotors, "disturbance": {"kind": "paper"}})
frame = run.to_pandas()
late = frame[frame.index > 5.0]
print(f"{len(frame)} samples; largest |e_z| after 5 s: {late['e_z'].abs().max():.4f} m")
