"""The slots of the cascade's own arrays (``control/cascade.py`` and its pieces): the per-channel gain
rows, the loop settings, the settings its ``setup`` computes and the state it carries.

Module-level integers are compile-time constants for numba."""

from ..core.layout import N_CHANNEL, N_PLANT
from .firmware import N_FW, N_FW_STATE

# --- per-channel controller gains: one row per channel ---------------------------------------
G_RHO0, G_RHOINF, G_KAPPA, G_DPLUS, G_DMINUS = 0, 1, 2, 3, 4  # funnel, section 3
G_C1, G_C2, G_C3, G_C4, G_A = 5, 6, 7, 8, 9  # sliding surface, section 4
G_R0 = 10  # first of the reaching law's slots, section 5 (meaning per law: control/reaching.py)
N_REACH = 6
G_LOBS = G_R0 + N_REACH  # observer gain L, section 7 (0 switches the observer off exactly)
# funnel options (control/funnel.py, docs/controller-math.md section 9); 0 switches each off exactly
G_START = G_LOBS + 1  # share |e(0)| / rho(0) of a funnel opened from the first error (0: rho(0) = rho0)
G_KCHI = G_START + 1  # rate k of the saturation-aware widening's auxiliary system (1/s)
G_RECOVER = G_KCHI + 1  # share |e| / bound at which the funnel is re-opened from the error
G_REOPEN = G_RECOVER + 1  # share |e| / bound of a funnel re-opened from the error
G_WDECAY = G_REOPEN + 1  # decay rate of the width added at the start or at a recovery (1/s)
G_HOLD = G_WDECAY + 1  # 1: the law's integral holds while it would push further into saturation (anti-windup)
G_CLIP = G_HOLD + 1  # share of delta at which the funnel transform's alpha = e / rho is clipped (0: no clip)
# the incremental (INDI) inner loop (control/indi.py), the attitude channels only; a cutoff of 0 switches it off
G_INDI_WN = G_CLIP + 1  # cutoff (natural frequency) of its second-order Butterworth low-pass (rad/s)
G_INDI_TAU = G_INDI_WN + 1  # the believed rotor lag tau_m of its actuator model (s)
G_INDI_DELAY = G_INDI_TAU + 1  # the believed delay of its actuator model (control periods, at most N_INDI_DELAY)
N_GAIN = G_INDI_DELAY + 1
N_INDI_DELAY = 10  # the longest delay (control periods) the actuator model's delay line holds

# --- loop-level controller settings ----------------------------------------------------------
C_FILTER_WN = 0  # command-filter natural frequency for phi_d, theta_d (rad/s)
C_UZ_MIN = 1  # floor on the vertical virtual input u_z before the thrust extraction (N)
C_TILT_MAX = 2  # bound on the commanded tilt acos(cos phi_d cos theta_d) (rad)
C_MIXER = 3  # the rotor mixing's code (model/allocation.py MIXERS: 0 clip, 1 prioritised)
C_INTERFACE = 4  # what the vehicle is handed (control/firmware.py INTERFACES: 0 rotors, 1 attitude, 2 ctbr)
C_FIRMWARE = 5  # the firmware's gains k_att, k_rate, k_int (control/firmware.py)
N_CTRL = C_FIRMWARE + 3

# --- the cascade controller's settings as its step reads them (control/cascade.setup) ----------
K_CTRL = 0  # the N_CTRL loop settings above
K_MODEL = K_CTRL + N_CTRL  # the belief's N_PLANT physical parameters
K_BODY = K_MODEL + N_PLANT  # the belief's dynamics.rigid_body constants (8)
K_GIN = K_BODY + 8  # input gains 1/m, 1/I of the six channels
K_DT = K_GIN + 6  # control period (s): the controller's states are stepped by Euler over it
K_TAN_TILT = K_DT + 1  # tan of the commanded tilt's bound C_TILT_MAX
K_INDI = K_TAN_TILT + 1  # per attitude channel, the INDI filter's step (a00, a01, a10, a11, b0, b1), the lag's decay
N_KINDI = 7
K_FW = K_INDI + 3 * N_KINDI  # the firmware's parameters (control/firmware.py, layout FW_*)
N_KCFG = K_FW + N_FW

# --- the cascade controller's state: everything it carries from one step to the next -------------
CS_ZLAW = 0  # reaching-law states of the six channels (super-twisting integral, PI integrator)
CS_ZOBS = CS_ZLAW + N_CHANNEL  # disturbance-observer states z of the six channels
CS_FILTER = CS_ZOBS + N_CHANNEL  # command filter: phi_d, phi_d', theta_d, theta_d'
CS_T0 = CS_FILTER + 4  # time of the reset: the funnels run on t - t0
CS_WIDE = CS_T0 + 1  # width added to each funnel when it was opened from the error, at time CS_TWIDE
CS_TWIDE = CS_WIDE + N_CHANNEL  # time (on the funnels' clock t - t0) at which each width CS_WIDE was added
CS_CHI = CS_TWIDE + N_CHANNEL  # saturation-aware widening: chi1 of the six channels, then chi2
CS_DU = CS_CHI + 2 * N_CHANNEL  # the last step's G (u_realised - u_commanded) of the six channels
CS_OPENED = CS_DU + N_CHANNEL  # 1 once the first step has opened the funnels, else 0
# per attitude channel, the INDI loop's state (control/indi.py): the low-pass of the body rate (value, rate),
# the low-pass of the actuator model's torque (value, rate), the model's torque, its delay line (newest first)
CS_INDI = CS_OPENED + 1
SI_RATE, SI_TORQUE, SI_ACT, SI_LINE = 0, 2, 4, 5
N_SINDI = SI_LINE + N_INDI_DELAY
CS_FW = CS_INDI + 3 * N_SINDI  # the firmware's rate-loop integrals (control/firmware.py)
N_CSTATE = CS_FW + N_FW_STATE
