"""The named controllers, one record each (``Named``): everything that names, draws, builds, tunes and
documents a base controller. The presets (presets.py), the display names (reports/labels.py), the figure
colours (reports/figures.py), the tuning spaces and starts (studies/tuning.py), the list ``quadtrack reproduce``
flies and docs/controllers.md derive from ``CONTROLLERS``; a named controller assembled from existing
pieces is one more record there.

Every controller is an assembly (design.py) on the same cascade, plant, metrics and observer:

- ``ppstsmc``: the paper's method: funnel, terminal surface, exponential-gain super-twisting, observer.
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
- ``ppstsmc-lag``: the paper's method with the exponential gain capped (reaching.capped_exponential_super_twisting,
  kappa_max tuned per loop), for vehicles with lagging rotors (docs/lag-aware.md). Its default gains are its
  tuning on the realistic vehicle, ``quadtrack tune ppstsmc-lag --scenarios examples/realistic-tune.toml
  --runs 32 --evaluations 240 --population 12 --seed 0`` from its ``start`` (examples/realistic-tuned/).
- ``ppstsmc-lag-indi`` and ``se3-indi``: ``ppstsmc-lag`` and ``se3`` with the incremental (INDI) inner loop
  in the place of the attitude loop's observer (control/indi.py; its cutoff tuned, its actuator model
  ``INDI_ACTUATOR``), the second as in Tal and Karaman (IEEE TCST 2021). Their defaults and how they were
  found: docs/lag-aware.md, "The INDI inner loop".

Every controller runs the observer with its own tuned gain L, but in the attitude loops of the INDI ones
(``c`` is the slope of the surface, c3 of the terminal one; ``L`` the observer gain).

Gain sets (docs/tuning.md): every record has the two sets of ``GAIN_SETS``, each from one procedure with
one budget for all six (presets.ROTOR_BUDGET, presets.TILT_BUDGET). The defaults (``ROBUST``) come from
the robust CMA-ES tuning, ``quadtrack tune ppstsmc eerl ifpprl sta pid se3 --scenarios
examples/robust-tune.toml --runs 32 --evaluations 360 --population 12 --seed 0`` (starts +-0.3 m and
+-0.2 rad, mass and inertia +-25 %, the paper's disturbance's amplitude x0.5-1.5, frequency x0.5-2 and any
phase, [0, 15] N rotors, 10 s), started at the paper-tuned gains; the values are those of
examples/robust-tuned/<controller>.toml (ppstsmc's tuned with the robust funnel). The paper-tuned set
(``PAPER_TUNED``) comes from the earlier seeded search on the paper's two scenarios only (docs/tuning.md,
"The earlier search"), 3 x 3000 candidates per controller, seeds 0, 1, 2, the best kept. The robust
gains ask more than 15 N of the paper's scenarios' unlimited rotors. A set tuned for another vehicle is one
more entry of ``GAIN_SETS`` and of the records' ``gain_sets``.
"""

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import partial

from . import lqr
from .design import FunnelOptions, Indi, Loop, Surface
from .ranges import INDI_CUTOFF, KAPPA_MAX, REACHING, STA1, STA2, Range, space

ROBUST = "robust"
"""The gain set of the presets' defaults."""
PAPER_TUNED = "papertuned"
"""The paper-tuned gain set, flown by ``<base>-papertuned``."""
REALISTIC = "realistic"
"""The gain set tuned on lagging, delayed, windy vehicles, flown by ``<base>-realistic``."""
PROPOSED = "ppstsmc"
"""The paper's controller: its ablations come first, its runs are drawn on top."""


@dataclass(frozen=True)
class GainSet:
    """A tuned gain set: ``label`` follows a base's display name in brackets ("Proposed (paper-tuned)";
    "" for the default set), ``description`` says how it was tuned."""

    label: str
    description: str


GAIN_SETS = {
    ROBUST: GainSet(
        "",
        "the defaults: robust CMA-ES tuning over a distribution of starts, masses, inertias and "
        "disturbances on [0, 15] N rotors",
    ),
    PAPER_TUNED: GainSet("paper-tuned", "the earlier seeded search on the paper's two scenarios only"),
    REALISTIC: GainSet(
        "realistic-tuned",
        "robust CMA-ES tuning over lagging, delayed vehicles in wind with a weak rotor "
        "(examples/realistic-lag-tune.toml)",
    ),
}
"""Gain set -> its record. ``ROBUST`` is every base's default; every other set of a record is the
preset ``<base>-<set>``."""

ROBUST_FUNNEL = FunnelOptions(free_start=True, saturation_widening=True, recovery=True)
"""The funnel options of the proposed controller (docs/controller-math.md section 9; chosen by
measurement of the success envelope)."""

EERL_E_FLOOR = 1e-6
"""Floor on |e| in EERL's 1/|e| (m or rad): a numerical guard at e = 0, not a tuned gain."""


@dataclass(frozen=True)
class Named:
    """One named controller: every fact of it, in one place.

    ``loop`` builds one loop (design.Loop) from that loop's gains (a dict in the names of ``space``) and
    its three funnels; ``attitude`` names the inner loop's attitude errors (geometric.ATTITUDE_NAMES);
    ``space`` is the tuner's search space, loop -> gain -> Range; ``gain_sets`` the tuned gains, set (a
    key of ``GAIN_SETS``) -> loop -> gain -> value, ``ROBUST`` the default; ``ablations`` the
    ingredients (presets.ABLATIONS) it is also flown without, as ``<name>-<ingredient>``; ``label`` its
    display name and ``colour`` its colour in figures (``#RRGGBB``); ``reference`` where its law is from;
    ``start`` where the tuner starts (loop -> gain -> value; None: the paper-tuned set, else the default);
    ``inner_loop`` builds the inner loop where it is not ``loop`` (a controller whose loops differ, lqr);
    ``compared``: whether ``quadtrack reproduce`` and the envelope fly it beside the others by default
    (False for a controller the common tuning procedure cannot tune; its record says why).
    The loops' records name the compiled controller that flies them (design.Loop: the cascade).
    """

    name: str
    label: str
    colour: str
    description: str
    loop: Callable[[dict, tuple], Loop]
    space: dict
    gain_sets: dict
    ablations: tuple = ("observer",)
    attitude: str = "euler"
    reference: str = ""
    start: dict | None = None
    inner_loop: Callable | None = None
    compared: bool = True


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


def _ppstsmc_lag_loop(g, funnels):
    return Loop(
        "funnel",
        "capped_super_twisting",
        {"k": 1.0, "kp1": g["kp1"], "kp2": g["kp2"], "beta": 1.0, "kappa_max": g["kappa_max"]},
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


INDI_ACTUATOR = {"tau_m": 0.015, "delay": 0}
"""The actuator model of the INDI presets: the realistic paper vehicle's nominal rotor lag (model/vehicles.py)
and no delay beyond the control period (its sensors have none); a belief, not read from the plant."""


def _indi_loop(loop, g, funnels):
    """The attitude loop ``loop`` builds from the gains ``g``, with INDI of cutoff ``g["cutoff"]`` on the
    actuator model ``INDI_ACTUATOR`` in the place of its observer (L = 0)."""
    return replace(loop({**g, "L": 0.0}, funnels), indi=Indi(g["cutoff"], **INDI_ACTUATOR))


def _indi_space(sp: dict) -> dict:
    """The search space ``sp`` of a controller with its attitude loop's observer gain L replaced by the
    INDI cutoff."""
    inner = {g: r for g, r in sp["inner"].items() if g != "L"}
    return {"outer": sp["outer"], "inner": {"c": inner.pop("c"), "cutoff": INDI_CUTOFF, **inner}}


# --- the own gains of each search space, per loop (c and L are every controller's: ranges.space) ----
def _loop_record(kind, g, funnels):
    """A loop of a compiled controller of its own shape: its record ``kind`` from the gains by name."""
    return kind(**g, funnels=funnels)


def _ppstsmc_space(loop: str) -> dict:
    c4_hi = {"outer": 5.0, "inner": 20.0}[loop]
    return {
        "kp1": STA1[loop],
        "kp2": STA2[loop],
        "c1": Range(0.0, 2.0, False),
        "c4": Range(0.0, c4_hi, False),
        "a": Range(1.01, 1.99, False),
    }


def _ppstsmc_lag_space(loop: str) -> dict:
    return {**_ppstsmc_space(loop), "kappa_max": KAPPA_MAX}


def _eerl_space(loop: str) -> dict:
    return {
        "k": REACHING[loop],
        "delta0": Range(0.01, 0.999, False),
        "alpha": Range(1e-3, 100.0),
        "p": Range(0.25, 2.0, False),
    }


def _ifpprl_space(loop: str) -> dict:
    return {
        "k1": REACHING[loop],
        "k2": REACHING[loop],
        "k3": REACHING[loop],
        "a1": Range(0.1, 0.95, False),
        "a2": Range(1.05, 3.0, False),
    }


PPSTSMC = Named(
    "ppstsmc",
    "Proposed",
    "#D55E00",
    "prescribed-performance funnel, terminal surface, exponential-gain super-twisting, observer",
    _ppstsmc_loop,
    space(_ppstsmc_space("outer"), _ppstsmc_space("inner")),
    {
        ROBUST: {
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
        PAPER_TUNED: {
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
        REALISTIC: {
            "outer": {
                "c": 0.3000754745526612,
                "L": 26.07588683836999,
                "kp1": 0.7791666339567088,
                "kp2": 0.17300203019569654,
                "c1": 1.6337475869970908,
                "c4": 2.332536792913186,
                "a": 1.740148854822658,
            },
            "inner": {
                "c": 5.177799732667943,
                "L": 5.142503131919644,
                "kp1": 4.415958673356222,
                "kp2": 1.0001989499717556,
                "c1": 1.5000004801534528,
                "c4": 19.90166064593484,
                "a": 1.9712624035968105,
            },
        },
    },
    ablations=("funnel", "surface", "expgain", "observer", "freestart", "satwiden", "recovery", "antiwindup", "robust"),
    reference="the paper's method, derived in docs/controller-math.md",
)
_PPSTSMC_LAG_START = {loop: {**gains, "kappa_max": math.e} for loop, gains in PPSTSMC.gain_sets[PAPER_TUNED].items()}
PPSTSMC_LAG = Named(
    "ppstsmc-lag",
    "Proposed, lag-aware",
    "#BB5566",
    "prescribed-performance funnel, terminal surface, super-twisting with the exponential gain capped, observer",
    _ppstsmc_lag_loop,
    space(_ppstsmc_lag_space("outer"), _ppstsmc_lag_space("inner")),
    {
        ROBUST: {
            "outer": {
                "c": 0.7405232567951763,
                "L": 24.340130079448073,
                "kp1": 1.4908378872601544,
                "kp2": 1.5742294220863493,
                "c1": 1.2605450357704995,
                "c4": 3.3254238795348305,
                "a": 1.0931235197841833,
                "kappa_max": 2.2727582639927784,
            },
            "inner": {
                "c": 31.193407622147003,
                "L": 2.035679902214201,
                "kp1": 17.31977268234543,
                "kp2": 118.01404777194394,
                "c1": 1.998259329509103,
                "c4": 10.666891822154652,
                "a": 1.621005837579772,
                "kappa_max": 4.233376182238982,
            },
        },
        REALISTIC: {
            "outer": {
                "c": 0.3199040326463228,
                "L": 48.599501702812326,
                "kp1": 2.452423926919878,
                "kp2": 0.8555624026915508,
                "c1": 1.7803863232452752,
                "c4": 1.8780001004360019,
                "a": 1.0574388617044737,
                "kappa_max": 1.6666880212084112,
            },
            "inner": {
                "c": 2.9485944867005602,
                "L": 0.5164571027872964,
                "kp1": 35.68487630606693,
                "kp2": 202.10758726318983,
                "c1": 1.5409605805358393,
                "c4": 17.422629400932795,
                "a": 1.437787599437668,
                "kappa_max": 4.07169872068607,
            },
        },
    },
    ablations=("cap", "observer"),
    reference="the paper's method with a bounded gain (docs/lag-aware.md)",
    start=_PPSTSMC_LAG_START,
)
_INDI_CUTOFF_START = 50.0
"""Where the tuning of the INDI presets starts the cutoff (rad/s): about the rotors' bandwidth 1 / tau_m = 67 rad/s."""


def _indi_start(gains: dict) -> dict:
    """A start of the INDI presets' tuning: ``gains`` (its parent's realistic tuning) with the attitude
    loop's observer gain replaced by the cutoff ``_INDI_CUTOFF_START``."""
    inner = {g: v for g, v in gains["inner"].items() if g != "L"}
    return {"outer": dict(gains["outer"]), "inner": {"c": inner.pop("c"), "cutoff": _INDI_CUTOFF_START, **inner}}


PPSTSMC_LAG_INDI = Named(
    "ppstsmc-lag-indi",
    "Proposed, lag-aware, INDI",
    "#EE3377",
    "prescribed-performance funnel, terminal surface, super-twisting with the exponential gain capped, "
    "INDI attitude loop, position observer",
    _ppstsmc_lag_loop,
    _indi_space(PPSTSMC_LAG.space),
    {
        ROBUST: {
            "outer": {
                "c": 2.6276346347415696,
                "L": 27.054369068469935,
                "kp1": 1.603461283644455,
                "kp2": 0.12102088639523077,
                "c1": 1.4791356009331529,
                "c4": 3.9211398308146945,
                "a": 1.0978750387772311,
                "kappa_max": 2.653317349854613,
            },
            "inner": {
                "c": 7.353648864830611,
                "cutoff": 229.7947169848549,
                "kp1": 319.5506213838515,
                "kp2": 26.79185315068725,
                "c1": 1.9355893278654859,
                "c4": 10.981937993153668,
                "a": 1.415982891301737,
                "kappa_max": 1.817036366102985,
            },
        },
        REALISTIC: {
            "outer": {
                "c": 0.30027488478166275,
                "L": 37.42922884150826,
                "kp1": 0.9375864070478371,
                "kp2": 1.423648177862417,
                "c1": 1.6695840166453266,
                "c4": 4.283942420525066,
                "a": 1.9375036812374777,
                "kappa_max": 2.5074781279274694,
            },
            "inner": {
                "c": 11.255726854138635,
                "cutoff": 130.70893383823594,
                "kp1": 66.53573799736742,
                "kp2": 7.456302122599829,
                "c1": 0.7599113587937968,
                "c4": 0.021497373447678585,
                "a": 1.2045786806878265,
                "kappa_max": 1.113506295591527,
            },
        },
    },
    reference="the paper's method with a bounded gain and an INDI inner loop (Smeur, Chu and de Croon, JGCD 2016; "
    "docs/lag-aware.md)",
    start=_indi_start(PPSTSMC_LAG.gain_sets[ROBUST]),
    inner_loop=partial(_indi_loop, _ppstsmc_lag_loop),
)
EERL = Named(
    "eerl",
    "EERL",
    "#0072B2",
    "enhanced exponential reaching law on s = e' + c e (Mozayan et al. 2016), observer",
    _eerl_loop,
    space(_eerl_space("outer"), _eerl_space("inner")),
    {
        ROBUST: {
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
        PAPER_TUNED: {
            "outer": {"c": 6.34749, "L": 185.866, "k": 15.4096, "delta0": 0.231332, "alpha": 0.455, "p": 0.269404},
            "inner": {"c": 200.0, "L": 0.283017, "k": 50.8316, "delta0": 0.158258, "alpha": 100.0, "p": 1.84255},
        },
        REALISTIC: {
            "outer": {
                "c": 19.588246206779978,
                "L": 51.158717687933944,
                "k": 20.53988314557938,
                "delta0": 0.20785453765746223,
                "alpha": 0.016253391669508597,
                "p": 0.337162006306151,
            },
            "inner": {
                "c": 43.7009795552985,
                "L": 6.844453463799389,
                "k": 5.007919431779865,
                "delta0": 0.319423598935147,
                "alpha": 48.89470388155491,
                "p": 1.4141495573797545,
            },
        },
    },
    reference="Mozayan et al., IEEE Trans. Industrial Electronics 63(10):6148-6159, 2016 (docs/baselines.md)",
)
IFPPRL = Named(
    "ifpprl",
    "IFPRRL",
    "#009E73",
    "fixed-time double-power reaching law on s = e' + c e (ASSUMED form of IFPRRL), observer",
    _ifpprl_loop,
    space(_ifpprl_space("outer"), _ifpprl_space("inner")),
    {
        ROBUST: {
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
        PAPER_TUNED: {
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
        REALISTIC: {
            "outer": {
                "c": 3.375964695893341,
                "L": 17.808652975082303,
                "k1": 2.801761243359719,
                "k2": 0.08511921360921454,
                "k3": 0.12471662687149951,
                "a1": 0.8376535622248306,
                "a2": 1.0668977765185508,
            },
            "inner": {
                "c": 2.250722716800909,
                "L": 19.29402386682134,
                "k1": 0.06540587818235025,
                "k2": 4.713225738503176,
                "k3": 62.32506390744939,
                "a1": 0.6050323658854436,
                "a2": 1.3365648338553315,
            },
        },
    },
    reference="ASSUMED form: no source defines the name (docs/baselines.md)",
)
STA = Named(
    "sta",
    "STA",
    "#CC79A7",
    "classic super-twisting (Levant) on s = e' + c e, observer",
    _sta_loop,
    space({"k1": STA1["outer"], "k2": STA2["outer"]}, {"k1": STA1["inner"], "k2": STA2["inner"]}),
    {
        ROBUST: {
            "outer": {"c": 7.459804062929497, "L": 13.97373478391143, "k1": 4.824959637601792, "k2": 3.636785582140557},
            "inner": {
                "c": 31.89096244748671,
                "L": 1.9815550956973729,
                "k1": 126.02941179361443,
                "k2": 7913.308367194662,
            },
        },
        PAPER_TUNED: {
            "outer": {"c": 5.32308, "L": 39.0766, "k1": 5.37473, "k2": 9.90921},
            "inner": {"c": 85.4474, "L": 0.100506, "k1": 96.7608, "k2": 2493.87},
        },
        REALISTIC: {
            "outer": {
                "c": 3.151447624837827,
                "L": 7.980972003478528,
                "k1": 2.162665632650597,
                "k2": 2.5613132315041414,
            },
            "inner": {
                "c": 12.535634654203648,
                "L": 7.696070496777712,
                "k1": 44.53303106804746,
                "k2": 20.250378084552402,
            },
        },
    },
    reference="Levant's super-twisting algorithm (docs/baselines.md)",
)
PID = Named(
    "pid",
    "PID",
    "#E69F00",
    "cascaded PID with feed-forward (P on error, PI on velocity/rate), observer",
    _pid_loop,
    space({"kp": Range(0.3, 30.0), "ki": Range(1e-3, 100.0)}, {"kp": Range(2.0, 300.0), "ki": Range(0.1, 3000.0)}),
    {
        ROBUST: {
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
        PAPER_TUNED: {
            "outer": {"c": 2.74835, "L": 32.2801, "kp": 4.868, "ki": 31.9957},
            "inner": {"c": 66.3253, "L": 8.85633, "kp": 22.4577, "ki": 0.226412},
        },
        REALISTIC: {
            "outer": {
                "c": 1.6612367183418828,
                "L": 18.394641644783302,
                "kp": 6.3621082548386285,
                "ki": 0.01669388733197832,
            },
            "inner": {
                "c": 72.14422851371835,
                "L": 0.1031300121914282,
                "kp": 18.577863208818286,
                "ki": 249.25505338354188,
            },
        },
    },
    reference="the cascaded PID of flight stacks (docs/baselines.md)",
)
SE3 = Named(
    "se3",
    "SE(3)",
    "#56B4E9",
    "geometric SE(3) tracking (Lee, Leok, McClamroch 2010): PD + SO(3) law, observer",
    _se3_loop,
    space({"k": Range(0.1, 200.0)}, {"k": Range(4.0, 2.0e4)}),
    {
        ROBUST: {
            "outer": {"c": 7.946076490561484, "L": 122.42341437385004, "k": 23.81747101393304},
            "inner": {"c": 198.70762798052877, "L": 12.259355785888049, "k": 14718.7915755417},
        },
        PAPER_TUNED: {
            "outer": {"c": 5.88972, "L": 252.447, "k": 22.536},
            "inner": {"c": 54.1454, "L": 31.3998, "k": 1538.22},
        },
        REALISTIC: {
            "outer": {
                "c": 7.588301929899488,
                "L": 32.61136619596615,
                "k": 10.15359801346703,
            },
            "inner": {
                "c": 53.07948266050844,
                "L": 12.137036842993172,
                "k": 569.8148128962694,
            },
        },
    },
    attitude="geometric",
    reference="Lee, Leok, McClamroch, IEEE CDC 2010 (docs/baselines.md)",
)
_SE3_REALISTIC_VEHICLE = {
    "outer": {"c": 8.155683431119021, "L": 53.503621912858065, "k": 25.197554523620397},
    "inner": {"c": 80.80785863291011, "L": 19.949005336898548, "k": 1357.122264241765},
}
"""se3's tuning on the realistic vehicle (examples/realistic-tuned/se3.toml), where the tuning of ``se3-indi``
starts."""
SE3_INDI = Named(
    "se3-indi",
    "SE(3)+INDI",
    "#33BBEE",
    "geometric SE(3) tracking: PD + SO(3) law on an INDI attitude loop (Tal and Karaman 2021), position observer",
    _se3_loop,
    _indi_space(SE3.space),
    {
        ROBUST: {
            "outer": {"c": 6.880394820456399, "L": 71.76363725215914, "k": 23.30083194834786},
            "inner": {"c": 125.52235359909285, "cutoff": 55.387589549145716, "k": 3708.254988049877},
        },
        REALISTIC: {
            "outer": {"c": 6.6240490739956135, "L": 28.598371206200053, "k": 19.392206643393795},
            "inner": {"c": 110.79668867697339, "cutoff": 40.98791716581327, "k": 995.1457123680935},
        },
    },
    attitude="geometric",
    reference="Lee, Leok, McClamroch, IEEE CDC 2010, with INDI as in Tal and Karaman, IEEE TCST 29(3), 2021",
    start=_indi_start(_SE3_REALISTIC_VEHICLE),
    inner_loop=partial(_indi_loop, _se3_loop),
)

LQR = Named(
    "lqr",
    "LQR",
    "#999999",
    "LQR about hover of the belief with feed-forward, no integral action (control/lqr.py); hand-set weights, "
    "not compared: without integral action no weights of a 360-evaluation robust search hold the prescribed "
    "funnel under the disturbance (0/32 training scenarios)",
    partial(_loop_record, lqr.Translation),
    {
        "outer": {"q": Range(1.0, 1e5), "q_rate": Range(0.1, 1e4), "r": Range(1e-2, 1e2)},
        "inner": {
            "q": Range(0.1, 1e4),
            "q_rate": Range(1e-3, 1e2),
            "r": Range(10.0, 1e5),
            "q_yaw": Range(0.1, 1e4),
            "q_yaw_rate": Range(1e-3, 1e2),
            "r_yaw": Range(10.0, 1e5),
        },
    },
    {
        ROBUST: {
            "outer": {"q": 1e3, "q_rate": 100.0, "r": 1.0},
            "inner": {"q": 10.0, "q_rate": 0.1, "r": 2e3, "q_yaw": 100.0, "q_yaw_rate": 1.0, "r_yaw": 1e3},
        },
    },
    ablations=(),
    reference="the linear-quadratic regulator about hover (docs/architecture.md, the worked controller example)",
    inner_loop=partial(_loop_record, lqr.Rotation),
    compared=False,
)


def table(*records: Named) -> dict:
    """The records by name, in the order given (the order of the presets and of the docs)."""
    names = [r.name for r in records]
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise ValueError(f"controller name {repeated[0]!r} is given twice; every record needs its own name")
    return dict(zip(names, records))


CONTROLLERS = table(PPSTSMC, EERL, IFPPRL, STA, PID, SE3, PPSTSMC_LAG, PPSTSMC_LAG_INDI, SE3_INDI, LQR)
"""Base controller name -> its record."""


def split_name(name: str) -> tuple:
    """``(base, variant)`` of a controller name: the longest base of ``CONTROLLERS`` that ``name`` is or
    starts with followed by "-" (a base's own name may hold "-": ``ppstsmc-lag``), and what follows that
    "-" ("" for a base itself, or the name's first part and the rest when no base fits)."""
    fits = [b for b in CONTROLLERS if name == b or name.startswith(f"{b}-")]
    if not fits:
        base, _, variant = name.partition("-")
        return base, variant
    base = max(fits, key=len)
    return base, name[len(base) + 1 :]
