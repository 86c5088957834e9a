"""A controller as an assembly of pieces: per loop, an error transform, the surface, a reaching law and
the observer gain; per channel, the funnel. ``Design.gain_rows`` packs it into the kernel's rows.

The funnel parameters are kept by every design, also by those that do not transform their error: the
kernel then uses them only to monitor funnel exits, so every controller is judged against the same
prescribed performance.
"""

from dataclasses import asdict, dataclass
from typing import ClassVar

import numpy as np

from ..core.layout import N_FUNNEL
from .cascade_slots import (
    G_A,
    G_C1,
    G_C2,
    G_C3,
    G_C4,
    G_CLIP,
    G_DMINUS,
    G_DPLUS,
    G_HOLD,
    G_INDI_DELAY,
    G_INDI_TAU,
    G_INDI_WN,
    G_KAPPA,
    G_KCHI,
    G_LOBS,
    G_R0,
    G_RECOVER,
    G_REOPEN,
    G_RHO0,
    G_RHOINF,
    G_START,
    G_WDECAY,
    N_GAIN,
    N_INDI_DELAY,
)
from .funnel import TRANSFORM_NAMES
from .geometric import ATTITUDE_NAMES
from .modules import CONTROLLERS, MODULES
from .reaching import PARAMETERS, REACHING_NAMES


@dataclass(frozen=True)
class Funnel:
    """rho(t) = (rho0 - rhoinf) exp(-kappa t) + rhoinf; -delta_plus rho < e < delta_minus rho."""

    rho0: float
    rhoinf: float
    kappa: float
    delta_plus: float = 1.0
    delta_minus: float = 1.0


@dataclass(frozen=True)
class FunnelOptions:
    """Options of the funnel transform (docs/controller-math.md section 9), each off by default; a loop
    on the raw error has no funnel to open or widen and ignores them.

    - ``free_start``: the funnel admits every start: at the first step it is widened so that the error
      takes the share ``margin`` of it (roll and pitch: their error against the first attitude command),
      the added width decaying at ``width_decay`` kappa.
    - ``saturation_widening``: the bound widens by |chi1| of chi1' = chi2 - k chi1,
      chi2' = -k chi2 + G (u_realised - u_commanded), k = ``saturation_rate``, while the realised input
      differs from the commanded one (rotor limits, tilt bound, u_z floor), and returns after.
    - ``recovery``: a bound the error has used up to the share ``recovery_share`` is re-opened from the
      error (to the share ``margin``) instead of ending the run; each re-opening is counted.
    - ``clip``: beyond the share ``clip`` of the funnel (0 < clip < 1) the transform's lambda continues
      linearly in alpha = e / rho, so its gain stops growing towards the edge (funnel._clipped); 0: off.
    """

    free_start: bool = False
    saturation_widening: bool = False
    recovery: bool = False
    margin: float = 0.5
    saturation_rate: float = 2.0
    recovery_share: float = 0.9
    width_decay: float = 2.0
    clip: float = 0.0

    def slots(self, kappa: float) -> tuple:
        """The values of the gain-row slots G_START, G_KCHI, G_RECOVER, G_REOPEN, G_WDECAY for a funnel
        of rate kappa (0 in the first three switches an option off)."""
        return (
            self.margin if self.free_start else 0.0,
            self.saturation_rate if self.saturation_widening else 0.0,
            self.recovery_share if self.recovery else 0.0,
            self.margin,
            self.width_decay * kappa,
        )


@dataclass(frozen=True)
class Surface:
    """s = lam' + [1 + c1 ln(c2 cosh lam)] [c3 lam + c4 sig^a(lam)]; c1 = c4 = 0 is linear."""

    c1: float = 0.0
    c2: float = 1.0
    c3: float = 1.0
    c4: float = 0.0
    a: float = 1.5


@dataclass(frozen=True)
class Indi:
    """The incremental (INDI) inner loop of an attitude loop (control/indi.py): the cutoff wn (rad/s) of
    its second-order Butterworth low-pass on the body rates and on its actuator model, and that model, the
    controller's belief of its rotors: a first-order lag ``tau_m`` (s) after a ``delay`` of whole control
    periods. ``cutoff = 0`` (the default) switches it off."""

    cutoff: float = 0.0
    tau_m: float = 0.0
    delay: int = 0

    def __post_init__(self):
        if not (self.cutoff >= 0.0 and self.tau_m >= 0.0):
            raise ValueError(f"indi cutoff and tau_m must be >= 0, got {self.cutoff} and {self.tau_m}")
        if self.delay != int(self.delay) or not 0 <= self.delay <= N_INDI_DELAY:
            raise ValueError(f"indi delay must be a whole number of periods in [0, {N_INDI_DELAY}], got {self.delay}")

    @property
    def on(self) -> bool:
        """Whether the loop flies INDI."""
        return self.cutoff > 0.0


@dataclass(frozen=True)
class Loop:
    """One loop (outer: x, y, z; inner: phi, theta, psi) of a design."""

    transform: str  # a name of funnel.TRANSFORM_NAMES
    law: str  # a name of reaching.REACHING_NAMES
    law_params: dict  # slot name -> value, names from reaching.PARAMETERS
    surface: Surface
    funnels: tuple  # three Funnel, one per channel
    observer_gain: float = 0.0  # L; 0 switches the observer off
    funnel_options: FunnelOptions = FunnelOptions()  # the kernel uses them with the funnel transform only
    antiwindup: bool = False  # the law's integral holds while it would push further into saturation
    indi: Indi = Indi()  # the incremental inner loop, in the place of the observer (attitude loop only)
    MODULE: ClassVar[str] = "cascade"  # the compiled controller that flies it (modules.CONTROLLERS)

    def __post_init__(self):
        if self.indi.on and self.observer_gain != 0.0:
            raise ValueError(
                "observer_gain must be 0 in a loop with indi: INDI estimates the disturbance itself, "
                "so a loop flies one of them, not both"
            )

    def gains(self) -> dict:
        """The tuned values by their configuration names (``[controller.outer]``, ``[controller.inner]``);
        with INDI on, its settings (its cutoff is tuned)."""
        gains = {
            "law_params": dict(self.law_params),
            "surface": asdict(self.surface),
            "observer_gain": self.observer_gain,
        }
        return {**gains, "indi": asdict(self.indi)} if self.indi.on else gains

    def codes(self):
        return TRANSFORM_NAMES.index(self.transform), REACHING_NAMES.index(self.law)

    def rows(self) -> np.ndarray:
        names = PARAMETERS[self.codes()[1]]
        unknown = set(self.law_params) - set(names)
        if unknown:
            raise ValueError(f"reaching law {self.law!r} has no parameter {sorted(unknown)[0]!r}; it takes {names}")
        missing = set(names) - set(self.law_params)
        if missing:
            raise ValueError(f"reaching law {self.law!r} needs parameter {sorted(missing)[0]!r}")
        rows = np.zeros((3, N_GAIN))
        for c, fn in enumerate(self.funnels):
            rows[c, [G_RHO0, G_RHOINF, G_KAPPA, G_DPLUS, G_DMINUS]] = (
                fn.rho0,
                fn.rhoinf,
                fn.kappa,
                fn.delta_plus,
                fn.delta_minus,
            )
            sf = self.surface
            rows[c, [G_C1, G_C2, G_C3, G_C4, G_A]] = sf.c1, sf.c2, sf.c3, sf.c4, sf.a
            for i, name in enumerate(names):
                rows[c, G_R0 + i] = self.law_params[name]
            rows[c, G_LOBS] = self.observer_gain
            rows[c, G_HOLD] = 1.0 if self.antiwindup else 0.0
            rows[c, G_CLIP] = self.funnel_options.clip
            rows[c, [G_INDI_WN, G_INDI_TAU, G_INDI_DELAY]] = self.indi.cutoff, self.indi.tau_m, self.indi.delay
            rows[c, [G_START, G_KCHI, G_RECOVER, G_REOPEN, G_WDECAY]] = self.funnel_options.slots(fn.kappa)
        return rows


@dataclass(frozen=True)
class Design:
    """A two-loop controller: its name, its outer and inner loop, and the attitude errors its inner
    loop acts on (a name of geometric.ATTITUDE_NAMES: per-channel Euler errors or Lee's SO(3) errors).
    The loops are ``Loop`` for the cascade, or the loop records of another compiled controller (such as
    lqr.Translation and lqr.Rotation); their ``MODULE`` names the controller that flies the design."""

    name: str
    outer: Loop
    inner: Loop
    description: str = ""
    attitude: str = "euler"

    def __post_init__(self):
        if self.attitude not in ATTITUDE_NAMES:
            raise ValueError(f"attitude must be one of {', '.join(ATTITUDE_NAMES)}, not {self.attitude!r}")
        if self.outer.MODULE != self.inner.MODULE:
            raise ValueError(f"the outer loop is {self.outer.MODULE}'s and the inner loop {self.inner.MODULE}'s")
        if getattr(self.outer, "indi", Indi()).on:
            raise ValueError("indi is a piece of the attitude (inner) loop; the outer loop has none")
        if self.attitude == "geometric" and self.inner.transform != "raw":
            raise ValueError(
                "geometric attitude errors need the raw transform in the inner loop "
                "(the funnel is defined on the Euler-angle errors)"
            )

    @property
    def module(self) -> str:
        """The name of the compiled controller that flies it (a record of modules.CONTROLLERS)."""
        return self.outer.MODULE

    def gain_rows(self) -> np.ndarray:
        """The six channels' gain rows (6, N_GAIN), outer loop first."""
        return np.vstack([self.outer.rows(), self.inner.rows()])

    def codes(self) -> dict:
        """The codes of the cascade's pieces by name, in the order of its parameter row (``cascade.CP_*``)."""
        (ot, ol), (it, il) = self.outer.codes(), self.inner.codes()
        attitude = ATTITUDE_NAMES.index(self.attitude)
        return {"outer_transform": ot, "outer_law": ol, "inner_transform": it, "inner_law": il, "attitude": attitude}

    @property
    def code(self) -> int:
        """The code of the compiled controller that flies it (its record in modules.CONTROLLERS)."""
        return CONTROLLERS.by_name(self.module).code

    def params(self, ctrl, model) -> np.ndarray:
        """Its compiled controller's parameter row (that module's ``row``), with the cascade's loop settings
        ``ctrl`` (layout C_*) on the belief ``model`` (layout P_*)."""
        return MODULES[self.code].row(self, ctrl, model)

    def funnel_rows(self) -> np.ndarray:
        """The prescribed funnel (6, N_FUNNEL) of its six channels, outer loop first: what the monitor
        judges the run against."""
        rows = np.zeros((6, N_FUNNEL))
        for c, fn in enumerate(self.outer.funnels + self.inner.funnels):
            rows[c] = fn.rho0, fn.rhoinf, fn.kappa, fn.delta_plus, fn.delta_minus
        return rows
