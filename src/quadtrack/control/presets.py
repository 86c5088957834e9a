"""The named controllers, with their default gains: the one documented place for every gain.

Every controller is an assembly (design.py) on the same cascade, plant, metrics and observer:

- ``ppstsmc``: the seed's method: funnel, terminal surface, exponential-gain super-twisting, observer.
- ``eerl``: enhanced exponential reaching law (Mozayan et al., IEEE TIE 63(10), 2016) on s = e' + c e.
- ``ifpprl``: improved fixed-time power reaching law, ASSUMED FORM (no source defines the name; see
  reaching.fixed_time_power and docs/baselines.md) on s = e' + c e.
- ``sta``: Levant's classic super-twisting algorithm on s = e' + c e (the exponential-gain law with
  beta = 0 and k = 1, so k1 = kp1, k2 = kp2).
- ``pid``: the cascaded PID of flight stacks with feed-forward: s = e' + c e and the ``pi`` law, which
  is the PID on e with Kd = c + kp, Kp = kp c + ki, Ki = ki c (reaching.proportional_integral).
- ``se3``: the geometric tracking controller of Lee, Leok, McClamroch (CDC 2010): outer loop the PD
  with feed-forward e'' = -c e' - k e (k_x = m k, k_v = m c; reaching.error_feedback), attitude loop
  the SO(3) law with k_R = k, k_Omega = c normalised by J (control/geometric.py).
- ``ppstsmc-<ingredient>``: the proposed controller with exactly one ingredient dropped (``ABLATIONS``):
  ``funnel`` (raw error), ``surface`` (linear, c1 = c4 = 0), ``expgain`` (constant-gain super-twisting,
  beta = 0), ``observer`` (L = 0). ``<baseline>-observer`` drops the observer of a baseline alike.

Every controller runs the observer with its own tuned gain L; ``-observer`` measures its share.

Tuning (docs/tuning.md): every base controller's gains come from the same seeded search (the one
before quadtrack.tuning's CMA-ES) with the same number of candidates, under one shared budget in
both seed scenarios: rotor thrust within ``ROTOR_BUDGET`` (thrust-to-weight about 3; hover is 4.9 N
a rotor), peak tilt at most ``TILT_BUDGET``, no divergence, and no funnel exit for the controllers
that stop at one. Among the candidates inside the budget, the one with the smallest sum of the
seed's four mean errors (x, y, z, psi) over both scenarios is kept in ``GAINS``. Ablations keep the
proposed controller's gains.

The funnel of every preset is the same performance specification (``SEED_FUNNELS_*``): controllers
that do not transform their error are monitored against it.
"""

from dataclasses import replace
from functools import partial

from .design import Design, Funnel, FunnelOptions, Loop, Surface

ROTOR_BUDGET = (0.0, 15.0)
"""Rotor thrust budget (N) shared by every tuned controller."""
TILT_BUDGET = 0.6
"""Peak tilt budget (rad) shared by every tuned controller."""


def budget_breach(m: dict) -> str:
    """What of the shared budget a run's metrics ``m`` break ("" when none): rotor thrust outside
    ``ROTOR_BUDGET`` or peak tilt above ``TILT_BUDGET``."""
    if not ROTOR_BUDGET[0] <= m["min_rotor_thrust"] <= m["peak_rotor_thrust"] <= ROTOR_BUDGET[1]:
        return f"rotor thrust outside {ROTOR_BUDGET} N"
    if m["peak_tilt"] > TILT_BUDGET:
        return f"peak tilt above {TILT_BUDGET} rad"
    return ""


# Funnels: rho0 well above the seed's initial errors (0.2 m, -0.2 m, -0.5 m, 0.2 rad), rhoinf 0.02.
SEED_FUNNELS_OUTER = (Funnel(0.7, 0.02, 0.9), Funnel(0.7, 0.02, 0.9), Funnel(1.8, 0.02, 0.9))
SEED_FUNNELS_INNER = (Funnel(0.5, 0.05, 0.9), Funnel(0.5, 0.05, 0.9), Funnel(0.5, 0.02, 1.3))

COMMAND_FILTER_WN = 57.0
"""Bandwidth (rad/s) of the attitude command filter, part of the cascade every controller shares (not tuned)."""

ROBUST_FUNNEL = FunnelOptions(free_start=True, saturation_widening=True, recovery=True)
"""The funnel options of the proposed controller (docs/controller-math.md section 9; chosen by
measurement on issue 11's envelope, docs/robust-funnel.md)."""

EERL_E_FLOOR = 1e-6
"""Floor on |e| in EERL's 1/|e| (m or rad): a numerical guard at e = 0, not a tuned gain."""


# --- one loop of each controller from that loop's gains (the names the tuner searches) --------------
def _ppstsmc_loop(g, funnels):
    return Loop(
        "funnel",
        "exp_super_twisting",
        {"k": 1.0, "kp1": g["kp1"], "kp2": g["kp2"], "beta": 1.0},
        Surface(c1=g["c1"], c2=1.0, c3=g["c"], c4=g["c4"], a=g["a"]),
        funnels,
        g["L"],
        ROBUST_FUNNEL,
        antiwindup=True,
    )


def _eerl_loop(g, funnels):
    params = {"k": g["k"], "delta0": g["delta0"], "alpha": g["alpha"], "p": g["p"], "e_floor": EERL_E_FLOOR}
    return Loop("raw", "eerl", params, Surface(c3=g["c"]), funnels, g["L"])


def _ifpprl_loop(g, funnels):
    params = {name: g[name] for name in ("k1", "k2", "k3", "a1", "a2")}
    return Loop("raw", "ifpprl", params, Surface(c3=g["c"]), funnels, g["L"])


def _sta_loop(g, funnels):
    return Loop(
        "raw",
        "exp_super_twisting",
        {"k": 1.0, "kp1": g["k1"], "kp2": g["k2"], "beta": 0.0},
        Surface(c3=g["c"]),
        funnels,
        g["L"],
    )


def _pid_loop(g, funnels):
    return Loop("raw", "pi", {"kp": g["kp"], "ki": g["ki"]}, Surface(c3=g["c"]), funnels, g["L"])


def _se3_loop(g, funnels):
    return Loop("raw", "pd", {"k": g["k"]}, Surface(c3=g["c"]), funnels, g["L"])


KINDS = {
    "ppstsmc": (
        _ppstsmc_loop,
        "euler",
        "prescribed-performance funnel, terminal surface, exponential-gain super-twisting, observer",
    ),
    "eerl": (_eerl_loop, "euler", "enhanced exponential reaching law on s = e' + c e (Mozayan et al. 2016), observer"),
    "ifpprl": (
        _ifpprl_loop,
        "euler",
        "fixed-time double-power reaching law on s = e' + c e (ASSUMED form of IFPRRL), observer",
    ),
    "sta": (_sta_loop, "euler", "classic super-twisting (Levant) on s = e' + c e, observer"),
    "pid": (_pid_loop, "euler", "cascaded PID with feed-forward (P on error, PI on velocity/rate), observer"),
    "se3": (_se3_loop, "geometric", "geometric SE(3) tracking (Lee, Leok, McClamroch 2010): PD + SO(3) law, observer"),
}
"""Base controller -> (loop builder from that loop's gains, attitude errors, description)."""

GAINS = {
    "ppstsmc": {
        "outer": {
            "c": 0.59839,
            "L": 41.9417,
            "kp1": 1.31834,
            "kp2": 2.01046,
            "c1": 0.894285,
            "c4": 1.93756,
            "a": 1.01769,
        },
        "inner": {
            "c": 3.08462,
            "L": 0.157987,
            "kp1": 4.03166,
            "kp2": 84.0161,
            "c1": 1.78483,
            "c4": 19.8824,
            "a": 1.79121,
        },
    },
    "eerl": {
        "outer": {"c": 6.34749, "L": 185.866, "k": 15.4096, "delta0": 0.231332, "alpha": 0.455, "p": 0.269404},
        "inner": {"c": 200.0, "L": 0.283017, "k": 50.8316, "delta0": 0.158258, "alpha": 100.0, "p": 1.84255},
    },
    "ifpprl": {
        "outer": {
            "c": 5.84079,
            "L": 300.0,
            "k1": 4.40568,
            "k2": 0.453994,
            "k3": 0.0177685,
            "a1": 0.436084,
            "a2": 1.19416,
        },
        "inner": {"c": 29.2747, "L": 78.0845, "k1": 0.05, "k2": 15.6112, "k3": 3.5825, "a1": 0.754726, "a2": 1.75899},
    },
    "sta": {
        "outer": {"c": 5.32308, "L": 39.0766, "k1": 5.37473, "k2": 9.90921},
        "inner": {"c": 85.4474, "L": 0.100506, "k1": 96.7608, "k2": 2493.87},
    },
    "pid": {
        "outer": {"c": 2.74835, "L": 32.2801, "kp": 4.868, "ki": 31.9957},
        "inner": {"c": 66.3253, "L": 8.85633, "kp": 22.4577, "ki": 0.226412},
    },
    "se3": {
        "outer": {"c": 5.88972, "L": 252.447, "k": 22.536},
        "inner": {"c": 54.1454, "L": 31.3998, "k": 1538.22},
    },
}
"""Tuned default gains of each base controller, per loop (docs/tuning.md gives the search and result).
``c`` is the slope of the surface (c3 of the terminal one); ``L`` the observer gain."""


def build(name: str, gains: dict) -> Design:
    """The base controller ``name`` with the gains ``{"outer": {...}, "inner": {...}}``."""
    loop, attitude, description = KINDS[name]
    return Design(
        name, loop(gains["outer"], SEED_FUNNELS_OUTER), loop(gains["inner"], SEED_FUNNELS_INNER), description, attitude
    )


ABLATIONS = {
    "funnel": ("raw error instead of the funnel transform", lambda lp: replace(lp, transform="raw")),
    "surface": (
        "linear surface instead of the terminal one (c1 = c4 = 0)",
        lambda lp: replace(lp, surface=replace(lp.surface, c1=0.0, c4=0.0)),
    ),
    "expgain": (
        "constant-gain super-twisting instead of the exponential gain (beta = 0)",
        lambda lp: replace(lp, law_params={**lp.law_params, "beta": 0.0}),
    ),
    "observer": ("no disturbance observer (L = 0)", lambda lp: replace(lp, observer_gain=0.0)),
    "freestart": (
        "the funnel starts at rho0 (no opening from the first error)",
        lambda lp: replace(lp, funnel_options=replace(lp.funnel_options, free_start=False)),
    ),
    "satwiden": (
        "no saturation-aware widening of the funnel",
        lambda lp: replace(lp, funnel_options=replace(lp.funnel_options, saturation_widening=False)),
    ),
    "recovery": (
        "no recovery: a funnel exit ends the run",
        lambda lp: replace(lp, funnel_options=replace(lp.funnel_options, recovery=False)),
    ),
    "antiwindup": ("the law's integral runs on under saturation", lambda lp: replace(lp, antiwindup=False)),
    "robust": (
        "the seed's funnel: fixed start, no widening, no recovery, no anti-windup",
        lambda lp: replace(lp, funnel_options=FunnelOptions(), antiwindup=False),
    ),
}
"""Ingredient -> (what replaces it, the change of one loop). ``ablate`` applies it to both loops."""


def ablate(base: Design, ingredient: str) -> Design:
    """``base`` with one ingredient dropped in both loops, named ``<base>-<ingredient>``."""
    what, change = ABLATIONS[ingredient]
    return replace(
        base,
        name=f"{base.name}-{ingredient}",
        description=f"{base.description}; {what}",
        outer=change(base.outer),
        inner=change(base.inner),
    )


def _base(name: str) -> Design:
    return build(name, GAINS[name])


def _ablation(name: str, ingredient: str) -> Design:
    return ablate(_base(name), ingredient)


PRESETS = {name: partial(_base, name) for name in KINDS}
PRESETS.update({f"ppstsmc-{i}": partial(_ablation, "ppstsmc", i) for i in ABLATIONS})
PRESETS.update({f"{name}-observer": partial(_ablation, name, "observer") for name in KINDS if name != "ppstsmc"})
"""Controller name (the JSON key) -> function returning its Design."""


def design(name: str) -> Design:
    """The preset named ``name``."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(PRESETS)}") from None
