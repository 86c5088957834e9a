"""Why the proposed controller diverges on the realistic vehicle (docs/tuning.md, "Tuned on the realistic
vehicle"): the measurements behind that section, one subcommand each.

    python tools/lag_study.py sweep    # every controller and ablation against the rotor lag alone
    python tools/lag_study.py pieces   # ppstsmc-papertuned with one gain of one loop changed at a time
    python tools/lag_study.py margin   # phase margin of the linearised super-twisting loop against a lag
    python tools/lag_study.py flight   # ppstsmc-papertuned's yaw loop gains measured along a flight with 15 ms of lag

``sweep`` and ``pieces`` fly the paper's two scenarios (20 s) on the rigid body with the paper's vehicle's
rotors and no aerodynamics, with a rotor lag tau_m, and on the realistic vehicle (scenarios.REALISTIC_PLANT).
A cell is S (a success), the status of a run that stopped, or ok (it completed outside a funnel's band),
with E (the sum of the mean |e| of x, y, z in m and psi in rad) for a completed run.

``margin`` is the s-loop of a super-twisting law near a sliding amplitude |s| = sigma, linearised by its
equivalent gains (x = sqrt(sigma), beta = 1 the paper's exponential gain, beta = 0 Levant's law):

    a = kp1 k e^(beta x) / x,   b = kp2 k^2 e^(2 beta x) (1 + beta x) / x^2,
    L(p) = (a p + b) e^(-p T) / (p^2 (tau p + 1)),   T = dt / 2 (the zero-order hold of the 1 ms period),

the law's target s' = -kp1 Lambda1 + Lambda2 reached through a first-order input lag tau (a rotor's speed
lag acts on its thrust with the same time constant, small-signal). It ignores the funnel's gain r (the law
divides it out), the equivalent-control terms and the observer; the flights of ``sweep`` and ``pieces``
are the test of what it predicts.

``flight`` flies ppstsmc-papertuned on the paper's normal scenario (rigid body, 15 ms lag, no aerodynamics or noise)
with the compiled units from Python and, every 5 ms, differentiates the commanded U4 by the measured yaw
rate and yaw (central differences on copies of the controller's state): the local PD gains
Kd = -dU4/dpsi', Kp = -dU4/dpsi, the crossover and phase margin of (Kd p + Kp) / (Iz p^2) e^(-pT) /
(tau p + 1), and the yaw loop's s.
"""

import argparse
import math
from pathlib import Path

import numpy as np

import quadtrack
from quadtrack import config as cfg
from quadtrack.config import Config
from quadtrack.control.controllers import CONTROLLERS, PAPER_TUNED, ROBUST
from quadtrack.core import layout as L
from quadtrack.objects import Controller, Plant, Reference
from quadtrack.studies.paper import REALISTIC_PLANT, SCENARIOS, scenario_config

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
AERO_OFF = {"c_d": [0.0, 0.0, 0.0], "k_d": 0.0, "k_z": 0.0, "k_flap": 0.0, "k_h": 0.0}
LAGS = (0.0, 0.001, 0.002, 0.005, 0.010, 0.015, 0.025)
PAPER = {name: r.gain_sets[PAPER_TUNED] for name, r in CONTROLLERS.items()}
"""The paper-tuned gains: the gains this study explains (docs/tuning.md)."""
SWEPT = (
    "ppstsmc-papertuned",
    "ppstsmc",
    "ppstsmc-expgain",
    "ppstsmc-funnel",
    "ppstsmc-surface",
    "ppstsmc-observer",
    "ppstsmc-satwiden",
    "ppstsmc-recovery",
    "ppstsmc-antiwindup",
    "ppstsmc-robust",
    "eerl",
    "ifpprl",
    "sta",
    "pid",
    "se3",
    "eerl-papertuned",
    "ifpprl-papertuned",
    "sta-papertuned",
    "pid-papertuned",
    "se3-papertuned",
)
"""The paper-tuned controllers, and the presets and ablations (which build on the robust defaults)."""


def lagged(tau: float) -> dict:
    """The paper's vehicle as a rigid body with rotor lag tau (s) and no aerodynamics or noise."""
    return {"kind": "rigid_body", "vehicle": "paper", "rotors": {"tau_m": tau}, "aero": AERO_OFF}


def cell(run) -> str:
    m = run.metrics
    e = sum(m["mean_abs_error"][c] for c in ("x", "y", "z", "psi"))
    return ("S" if m["success"] else run.status) + (f" E{e:.3f}" if run.status == "ok" else "")


def table(plants: dict, columns: dict) -> str:
    """Rows plant x scenario, one column per (name, controller table of the configuration)."""
    keys = [(p, s, c) for p in plants for s in SCENARIOS for c in columns]
    configs = []
    for p, s, c in keys:
        base = scenario_config(s, "ppstsmc", Config.model_validate({"plant": plants[p]})).model_dump()
        base["controller"] = columns[c]
        configs.append(Config.model_validate(base))
    cells = dict(zip(keys, map(cell, quadtrack.simulate_many(configs))))
    lines = ["| plant | scenario | " + " | ".join(columns) + " |", "|---|---|" + "---|" * len(columns)]
    for p in plants:
        for s in SCENARIOS:
            lines.append(f"| {p} | {s} | " + " | ".join(cells[(p, s, c)] for c in columns) + " |")
    return "\n".join(lines)


def plants() -> dict:
    return {**{f"lag {1000 * t:g} ms": lagged(t) for t in LAGS}, "realistic": REALISTIC_PLANT}


def sweep() -> str:
    return table(plants(), {name: {"name": name} for name in SWEPT})


def _law(loop: str, **changed) -> dict:
    g = {**PAPER["ppstsmc"][loop], **changed}
    return {"law_params": {"k": 1.0, "kp1": g["kp1"], "kp2": g["kp2"], "beta": g.get("beta", 1.0)}}


def _surface(**changed) -> dict:
    g = PAPER["ppstsmc"]["inner"]
    return {"surface": {"c1": g["c1"], "c2": 1.0, "c3": g["c"], "c4": g["c4"], "a": g["a"], **changed}}


PIECES = {
    "paper-tuned": {},
    "inner beta 0": {"inner": _law("inner", beta=0.0)},
    "outer beta 0": {"outer": _law("outer", beta=0.0)},
    "inner kp2 1.045": {"inner": _law("inner", kp2=1.04505)},
    "inner kp2 10": {"inner": _law("inner", kp2=10.0)},
    "inner kp1 1": {"inner": _law("inner", kp1=1.0)},
    "inner c4 0": {"inner": _surface(c4=0.0)},
    "inner c1 c4 0": {"inner": _surface(c1=0.0, c4=0.0)},
    "inner L 0": {"inner": {"observer_gain": 0.0}},
}
"""ppstsmc-papertuned with one change of its gains (1.045: the inner kp2 the realistic-vehicle tuning found)."""


def pieces() -> str:
    """PIECES and the realistic-tuned gains on the lag alone, the lag with the noise or the aerodynamics
    of the realistic vehicle, and the realistic vehicle."""
    ps = {
        "lag 2 ms": lagged(0.002),
        "lag 15 ms": lagged(0.015),
        "lag 25 ms": lagged(0.025),
        "lag 15 ms + noise": {**lagged(0.015), "sensors": REALISTIC_PLANT["sensors"]},
        "lag 15 ms + aero": {"kind": "rigid_body", "vehicle": "paper"},
        "realistic": REALISTIC_PLANT,
    }
    columns = {name: {"name": "ppstsmc-papertuned", **change} for name, change in PIECES.items()}
    columns["realistic-tuned"] = cfg.load(EXAMPLES / "realistic-tuned" / "ppstsmc.toml").model_dump()["controller"]
    return table(ps, columns)


def phase_margin(kp1: float, kp2: float, beta: float, sigma: float, tau: float, dt: float = 1e-3) -> float:
    """Phase margin (deg) of the linearised loop at |s| = sigma (module docstring); |L| falls with w."""
    x = math.sqrt(sigma)
    a = kp1 * math.exp(beta * x) / x
    b = kp2 * math.exp(2.0 * beta * x) * (1.0 + beta * x) / x**2
    w = np.logspace(-2, 7, 200001)
    mag = np.sqrt((a * w) ** 2 + b**2) / (w**2 * np.sqrt(1.0 + (w * tau) ** 2))
    wc = w[np.argmax(mag < 1.0)]
    return math.degrees(math.atan2(a * wc, b) - math.atan(wc * tau) - wc * dt / 2.0)


SIGMAS = (0.01, 0.1, 0.38, 1.0, 3.0, 7.0, 15.0, 30.0, 60.0)
_PP, _STA, _RB = PAPER["ppstsmc"]["inner"], PAPER["sta"]["inner"], CONTROLLERS["ppstsmc"].gain_sets[ROBUST]["inner"]
LAWS = {
    "ppstsmc inner, paper-tuned (kp1 4.03, kp2 84.0)": (_PP["kp1"], _PP["kp2"], 1),
    f"ppstsmc inner, robust default (kp1 {_RB['kp1']:.4g}, kp2 {_RB['kp2']:.4g})": (_RB["kp1"], _RB["kp2"], 1),
    "ppstsmc inner, realistic-tuned (kp1 3.35, kp2 1.045)": (3.35245, 1.04505, 1),
    "ppstsmc-papertuned inner, beta 0": (_PP["kp1"], _PP["kp2"], 0),
    "sta inner, paper-tuned (k1 96.8, k2 2494)": (_STA["k1"], _STA["k2"], 0),
}


def margin() -> str:
    lines = []
    for tau in (0.0, 0.002, 0.015):
        lines += [
            "",
            f"rotor lag {1000 * tau:g} ms: phase margin (deg) at |s| =",
            "| law | " + " | ".join(f"{s:g}" for s in SIGMAS) + " |",
            "|---|" + "---:|" * len(SIGMAS),
        ]
        for name, (kp1, kp2, beta) in LAWS.items():
            pm = (phase_margin(kp1, kp2, beta, s, tau) for s in SIGMAS)
            lines.append(f"| {name} | " + " | ".join(f"{v:.1f}" for v in pm) + " |")
    return "\n".join(lines)


def _local_gains(ctrl: Controller, t: float, m: np.ndarray, r: np.ndarray, h: float = 1e-2) -> tuple:
    """-dU4/dpsi' and -dU4/dpsi at this step (central differences of h rad/s and h/10 rad)."""
    out = []
    for slots, d in (((L.MS_EULER_RATE + 2, L.MS_OMEGA + 2), h), ((L.MS_EULER + 2,), h / 10)):
        u4 = []
        for sign in (1.0, -1.0):
            probe = Controller(ctrl.config)
            probe.state = ctrl.state.copy()
            moved = m.copy()
            moved[list(slots)] += sign * d
            probe.step(t, moved, r)
            u4.append(probe.diagnostics[L.DG_U + 3])
        out.append(-(u4[0] - u4[1]) / (2.0 * d))
    return out[0], out[1]


def _pd_margin(kd: float, kp: float, inertia: float, tau: float, dt: float) -> tuple:
    """Crossover (rad/s) and phase margin (deg) of (kd p + kp) e^(-p dt/2) / (inertia p^2 (tau p + 1));
    NaN for kd <= 0 (no damping: the loop is unstable whatever the margin)."""
    if kd <= 0.0:
        return math.nan, math.nan
    w = np.logspace(-1, 5, 200001)
    p = 1j * w
    loop = (kd * p + kp) * np.exp(-p * dt / 2.0) / (inertia * p**2 * (tau * p + 1.0))
    k = int(np.argmax(np.abs(loop) < 1.0))
    return w[k], 180.0 + math.degrees(float(np.angle(loop[k])))


def flight(duration: float = 0.3, every: int = 5) -> str:
    config = scenario_config("normal", "ppstsmc-papertuned", Config.model_validate({"plant": lagged(0.015)}))
    plant, reference, ctrl = Plant(config), Reference(config), Controller(config)
    m = plant.reset()
    ctrl.reset(m, 0.0)
    lines = ["| t s | Kd N m s | Kp N m | crossover rad/s | margin deg | s (psi) |", "|---:|---:|---:|---:|---:|---:|"]
    for k in range(int(duration / config.simulation.dt)):
        t, r = plant.t, reference(plant.t)
        gains = _local_gains(ctrl, t, m, r) if k % every == 0 else None
        f = ctrl.step(t, m, r)
        if ctrl.status != 0 or not np.all(np.isfinite(m)):
            lines.append(f"| {t:.3f} | stopped: {ctrl.status_name} | | | | |")
            break
        if gains is not None:
            wc, pm = _pd_margin(*gains, config.plant.iz, 0.015, config.simulation.dt)
            s = ctrl.diagnostics[L.DG_S + 5]
            lines.append(f"| {t:.3f} | {gains[0]:.3f} | {gains[1]:.2f} | {wc:.0f} | {pm:.1f} | {s:.2f} |")
        m = plant.step(f)
    return "\n".join(lines)


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("sweep", "pieces", "margin", "flight"))
    print({"sweep": sweep, "pieces": pieces, "margin": margin, "flight": flight}[parser.parse_args().what]())
