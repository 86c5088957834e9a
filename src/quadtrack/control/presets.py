"""The presets: every named controller (controllers.py) as the designs it is flown as, with the shared
budget and performance specification.

From each record of ``controllers.CONTROLLERS`` (``presets``):

- ``<base>``: the base controller with its default gains (the ``ROBUST`` set);
- ``<base>-<set>``: the base with another of its gain sets, e.g. ``<base>-papertuned`` with the paper-tuned
  gains: a gain set, not an ablation (no ingredient is dropped), named alike for every base;
- ``<base>-<ingredient>``: the base with its default gains and exactly one ingredient dropped
  (``ABLATIONS``; the record names those it offers): ``funnel`` (raw error), ``surface`` (linear,
  c1 = c4 = 0), ``expgain`` (constant-gain super-twisting, beta = 0), ``observer`` (L = 0), ``cap`` (the
  paper's uncapped exponential gain), the robust
  funnel's options (``freestart``, ``satwiden``, ``recovery``, ``antiwindup``) or all four (``robust``:
  the paper's funnel). Every base offers ``observer``, which measures the observer's share.

Budget (docs/tuning.md): every gain set is tuned under one shared budget: rotor thrust within
``ROTOR_BUDGET`` (thrust-to-weight about 3; hover is 4.9 N a rotor), peak tilt at most ``TILT_BUDGET``, no
divergence, and no funnel exit for the controllers that stop at one; among the candidates inside the
budget, the smallest sum of the paper's four mean errors (x, y, z, psi).

The funnel of every preset is the same performance specification (``PAPER_FUNNELS_*``): controllers
that do not transform their error are monitored against it.
"""

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial

from .controllers import CONTROLLERS, GAIN_SETS, PAPER_TUNED, ROBUST, Named
from .design import Design, Funnel, FunnelOptions, Loop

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


# Funnels: rho0 well above the paper's initial errors (0.2 m, -0.2 m, -0.5 m, 0.2 rad), rhoinf 0.02.
PAPER_FUNNELS_OUTER = (Funnel(0.7, 0.02, 0.9), Funnel(0.7, 0.02, 0.9), Funnel(1.8, 0.02, 0.9))
PAPER_FUNNELS_INNER = (Funnel(0.5, 0.05, 0.9), Funnel(0.5, 0.05, 0.9), Funnel(0.5, 0.02, 1.3))

PAPER_TUNED_SUFFIX = f"-{PAPER_TUNED}"
"""``<base>-papertuned`` is the base controller with the paper-tuned gains."""

COMMAND_FILTER_WN = 57.0
"""Bandwidth (rad/s) of the attitude command filter, part of the cascade every controller shares (not tuned)."""


def build(named: Named, gains: dict) -> Design:
    """The base controller of the record ``named`` with the gains ``{"outer": {...}, "inner": {...}}``."""
    return Design(
        named.name,
        named.loop(gains["outer"], PAPER_FUNNELS_OUTER),
        (named.inner_loop or named.loop)(gains["inner"], PAPER_FUNNELS_INNER),
        named.description,
        named.attitude,
    )


@dataclass(frozen=True)
class Ablation:
    """One ingredient a preset can drop: what replaces it, the change of one loop, and the colour of the
    ablation in figures (None: its base's colour dashed, as ``observer``, or a spare colour)."""

    what: str
    change: Callable[[Loop], Loop]
    colour: str | None = None


ABLATIONS = {
    "funnel": Ablation("raw error instead of the funnel transform", lambda lp: replace(lp, transform="raw"), "#332288"),
    "surface": Ablation(
        "linear surface instead of the terminal one (c1 = c4 = 0)",
        lambda lp: replace(lp, surface=replace(lp.surface, c1=0.0, c4=0.0)),
        "#882255",
    ),
    "expgain": Ablation(
        "constant-gain super-twisting instead of the exponential gain (beta = 0)",
        lambda lp: replace(lp, law_params={**lp.law_params, "beta": 0.0}),
        "#999933",
    ),
    "observer": Ablation("no disturbance observer (L = 0)", lambda lp: replace(lp, observer_gain=0.0)),
    "cap": Ablation(
        "the paper's uncapped exponential gain instead of the capped one",
        lambda lp: replace(
            lp, law="exp_super_twisting", law_params={k: v for k, v in lp.law_params.items() if k != "kappa_max"}
        ),
        "#DDCC77",
    ),
    "freestart": Ablation(
        "the funnel starts at rho0 (no opening from the first error)",
        lambda lp: replace(lp, funnel_options=replace(lp.funnel_options, free_start=False)),
    ),
    "satwiden": Ablation(
        "no saturation-aware widening of the funnel",
        lambda lp: replace(lp, funnel_options=replace(lp.funnel_options, saturation_widening=False)),
    ),
    "recovery": Ablation(
        "no recovery: a funnel exit ends the run",
        lambda lp: replace(lp, funnel_options=replace(lp.funnel_options, recovery=False)),
    ),
    "antiwindup": Ablation("the law's integral runs on under saturation", lambda lp: replace(lp, antiwindup=False)),
    "robust": Ablation(
        "the paper's funnel: fixed start, no widening, no recovery, no anti-windup",
        lambda lp: replace(lp, funnel_options=FunnelOptions(), antiwindup=False),
    ),
}
"""Ingredient -> its Ablation. ``ablate`` applies its change to both loops."""


def ablate(base: Design, ingredient: str) -> Design:
    """``base`` with one ingredient dropped in both loops, named ``<base>-<ingredient>``."""
    ablation = ABLATIONS[ingredient]
    return replace(
        base,
        name=f"{base.name}-{ingredient}",
        description=f"{base.description}; {ablation.what}",
        outer=ablation.change(base.outer),
        inner=ablation.change(base.inner),
    )


def _gain_set(named: Named, gain_set: str) -> Design:
    d = build(named, named.gain_sets[gain_set])
    if gain_set == ROBUST:
        return d
    return replace(
        d, name=f"{named.name}-{gain_set}", description=f"{d.description}; the {GAIN_SETS[gain_set].label} gains"
    )


def _ablation(named: Named, ingredient: str) -> Design:
    return ablate(_gain_set(named, ROBUST), ingredient)


def presets(controllers: dict) -> dict:
    """Preset name -> function returning its Design, for the records ``controllers`` (name -> Named):
    every base, then every base's other gain sets, then every base's ablations, each in the table's order."""
    made = [(name, partial(_gain_set, r, ROBUST)) for name, r in controllers.items()]
    made += [(f"{n}-{s}", partial(_gain_set, r, s)) for n, r in controllers.items() for s in r.gain_sets if s != ROBUST]
    made += [(f"{n}-{i}", partial(_ablation, r, i)) for n, r in controllers.items() for i in r.ablations]
    names = [name for name, _ in made]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"preset {repeated[0]!r} is made twice: a gain set and an ablation share its name")
    return dict(made)


PRESETS = presets(CONTROLLERS)
"""Controller name (the JSON key) -> function returning its Design. The bases fly the robust gains,
and so do their ablations; ``<base>-papertuned`` flies the paper-tuned ones."""


def design(name: str) -> Design:
    """The preset named ``name``."""
    try:
        return PRESETS[name]()
    except KeyError:
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(PRESETS)}") from None
