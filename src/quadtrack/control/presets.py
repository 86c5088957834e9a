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
  beta = 0), ``observer`` (L = 0), the robust funnel's options (``freestart``, ``satwiden``,
  ``recovery``, ``antiwindup``) or all four (``robust``: the seed's funnel). ``<baseline>-observer``
  drops the observer of a baseline alike.
- ``<base>-seedtuned``: a base controller with its seed-tuned gains instead of the robust ones.

Every controller runs the observer with its own tuned gain L; ``-observer`` measures its share.

Tuning (docs/tuning.md): every base controller has two gain sets in ``GAINS``, each from one procedure
with one budget for all six. The defaults (``ROBUST``) come from the robust CMA-ES tuning over a
distribution of starts, masses, disturbances on [0, 15] N rotors; the seed-tuned set (``SEED_TUNED``)
from the earlier seeded search on the seed's two scenarios only, under one shared budget: rotor
thrust within ``ROTOR_BUDGET`` (thrust-to-weight about 3; hover is 4.9 N a rotor), peak tilt at most
``TILT_BUDGET``, no divergence, and no funnel exit for the controllers that stop at one; among the
candidates inside the budget, the smallest sum of the seed's four mean errors (x, y, z, psi) over both
scenarios. The robust gains ask more than 15 N of the seed scenarios' unlimited rotors. Ablations keep
the proposed controller's default gains.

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

ROBUST = "robust"
"""The gain set of the presets' defaults: ``GAINS[ROBUST]``."""
SEED_TUNED = "seedtuned"
"""The seed-tuned gain set: ``GAINS[SEED_TUNED]``."""
SEED_TUNED_SUFFIX = f"-{SEED_TUNED}"
"""``<base>-seedtuned`` is the base controller with the seed-tuned gains: a gain set, not an ablation (no
ingredient is dropped), named alike for every base."""

GAINS = {
    ROBUST: {
        "ppstsmc": {
            "outer": {
                "c": 1.3577071725622665,
                "L": 140.22205425254398,
                "kp1": 1.674996890187776,
                "kp2": 0.5239396293160844,
                "c1": 1.668909511244047,
                "c4": 1.6816698765144635,
                "a": 1.019792143265288,
            },
            "inner": {
                "c": 14.850923575896543,
                "L": 0.1063157100232082,
                "kp1": 155.56028772228677,
                "kp2": 2385.3108292014253,
                "c1": 1.7863390570164808,
                "c4": 6.70686888978489,
                "a": 1.551944619541139,
            },
        },
        "eerl": {
            "outer": {
                "c": 10.215777515282902,
                "L": 143.7363010478885,
                "k": 33.92898337446086,
                "delta0": 0.21782630362386554,
                "alpha": 0.16094520724063452,
                "p": 0.31493160228773764,
            },
            "inner": {
                "c": 197.27160042455884,
                "L": 0.13179753644603928,
                "k": 124.8474494397574,
                "delta0": 0.1961022895423783,
                "alpha": 2.133642059867022,
                "p": 1.883248407193231,
            },
        },
        "ifpprl": {
            "outer": {
                "c": 7.597073762232332,
                "L": 36.56817439783745,
                "k1": 5.52000528423227,
                "k2": 0.07632787059854727,
                "k3": 0.5122953567935841,
                "a1": 0.511743418094207,
                "a2": 1.0869821879103703,
            },
            "inner": {
                "c": 25.34023399302995,
                "L": 101.6797745676407,
                "k1": 0.12172356040478004,
                "k2": 439.87181586422275,
                "k3": 382.6226205158357,
                "a1": 0.5879969651106745,
                "a2": 1.8233250243198302,
            },
        },
        "sta": {
            "outer": {"c": 7.459804062929497, "L": 13.97373478391143, "k1": 4.824959637601792, "k2": 3.636785582140557},
            "inner": {
                "c": 31.89096244748671,
                "L": 1.9815550956973729,
                "k1": 126.02941179361443,
                "k2": 7913.308367194662,
            },
        },
        "pid": {
            "outer": {
                "c": 5.103410713299247,
                "L": 298.595628843523,
                "kp": 5.529974201984897,
                "ki": 0.023790893051865342,
            },
            "inner": {
                "c": 177.29395524695693,
                "L": 50.67975505140603,
                "kp": 218.0925540063642,
                "ki": 8.450750143688808,
            },
        },
        "se3": {
            "outer": {"c": 7.946076490561484, "L": 122.42341437385004, "k": 23.81747101393304},
            "inner": {"c": 198.70762798052877, "L": 12.259355785888049, "k": 14718.7915755417},
        },
    },
    SEED_TUNED: {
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
            "inner": {
                "c": 29.2747,
                "L": 78.0845,
                "k1": 0.05,
                "k2": 15.6112,
                "k3": 3.5825,
                "a1": 0.754726,
                "a2": 1.75899,
            },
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
    },
}
"""The two tuned gain sets of each base controller, per loop: ``GAINS[gain set][controller][loop]``.
``c`` is the slope of the surface (c3 of the terminal one); ``L`` the observer gain.

- ``ROBUST``, the defaults: robust tuning (docs/tuning.md), the same CMA-ES procedure and budget for
  all six, ``quadtrack tune ppstsmc eerl ifpprl sta pid se3 --scenarios examples/robust-tune.toml --runs
  32 --evaluations 360 --population 12 --seed 0`` (the distribution of examples/robust-tune.toml: starts
  +-0.3 m and +-0.2 rad, mass and inertia +-25 %, the seed disturbance's amplitude x0.5-1.5, frequency
  x0.5-2 and any phase, [0, 15] N rotors, 10 s), started at the seed-tuned gains; the values are those
  of examples/robust-tuned/<controller>.toml (ppstsmc's tuned with the robust funnel);
- ``SEED_TUNED``: the earlier seeded search on the seed's two scenarios only (docs/tuning.md, "The
  earlier search"), 3 x 3000 candidates per controller, seeds 0, 1, 2, the best kept.
"""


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
    return build(name, GAINS[ROBUST][name])


def _seed_tuned(name: str) -> Design:
    base = build(name, GAINS[SEED_TUNED][name])
    return replace(base, name=f"{name}{SEED_TUNED_SUFFIX}", description=f"{base.description}; the seed-tuned gains")


def _ablation(name: str, ingredient: str) -> Design:
    return ablate(_base(name), ingredient)


PRESETS = {name: partial(_base, name) for name in KINDS}
PRESETS.update({f"{name}{SEED_TUNED_SUFFIX}": partial(_seed_tuned, name) for name in KINDS})
PRESETS.update({f"ppstsmc-{i}": partial(_ablation, "ppstsmc", i) for i in ABLATIONS})
PRESETS.update({f"{name}-observer": partial(_ablation, name, "observer") for name in KINDS if name != "ppstsmc"})
"""Controller name (the JSON key) -> function returning its Design. The bases fly the robust gains
(``GAINS[ROBUST]``), and so do their ablations; ``<base>-seedtuned`` flies ``GAINS[SEED_TUNED]``."""


def design(name: str) -> Design:
    """The preset named ``name``."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(PRESETS)}") from None
