"""Named slots of the flat float arrays that the compiled core reads.

The compiled kernel takes plain ``float64`` arrays; this module is the one place that says which slot
holds which quantity. Python code builds and reads the arrays through these names only, so a slot
moves in one line. Module-level integers are compile-time constants for numba.
"""

# --- state vector (paper model, controller-math section 1) -------------------------------------
X, Y, Z, PHI, THETA, PSI = 0, 1, 2, 3, 4, 5
VX, VY, VZ, DPHI, DTHETA, DPSI = 6, 7, 8, 9, 10, 11
N_STATE = 12
STATE_NAMES = ("x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "dphi", "dtheta", "dpsi")

# --- measurement: what a plant hands out and every controller reads (never plant slots) ----------
# The first 12 slots are the observables in the paper's state's order, so noise acts on them alike.
MS_POS, MS_EULER, MS_VEL, MS_EULER_RATE = 0, 3, 6, 9  # position, ZYX Euler angles, velocity, Euler rates
MS_OMEGA = 12  # body rates (the paper's plant identifies them with the Euler-angle rates)
MS_R = 15  # rotation matrix body -> world, row-major: R[i, k] at MS_R + 3 i + k
N_OBSERVABLE = 12
N_MEAS = MS_R + 9

# --- channels: outer loop x, y, z; inner loop phi, theta, psi -------------------------------
CHANNELS = ("x", "y", "z", "phi", "theta", "psi")
N_CHANNEL = 6

# --- physical parameters (the plant's truth and the controller's belief share this layout) ----
P_MASS, P_GRAV, P_IX, P_IY, P_IZ, P_ARM, P_KYAW, P_FMIN, P_FMAX = range(9)
N_PLANT = 9

# --- the truth's further parameters: the first N_PLANT slots as above, then rotors, aerodynamics, wind
# and sensors (model/rigid_body.py reads them; the paper's plant reads the first N_PLANT only) -------------
P_KETA = N_PLANT  # rotor thrust coefficient k_eta (N/(rad/s)^2): thrust k_eta w^2, reaction torque k_yaw k_eta w^2
P_TAU_M = P_KETA + 1  # rotor speed time constant (s); 0: instant rotors
P_EFF = P_TAU_M + 1  # the four rotors' efficiencies: the fraction of k_eta w^2 (and k_m w^2) each gives
P_CD = P_EFF + 4  # parasitic drag c_Dx, c_Dy, c_Dz (N/(m/s)^2)
P_KD, P_KZ, P_KFLAP, P_KH = P_CD + 3, P_CD + 4, P_CD + 5, P_CD + 6  # rotor drag, inflow, flapping, lift
P_WIND = P_KH + 1  # mean wind (world, m/s)
P_GUST_SIGMA = P_WIND + 3  # Dryden intensities sigma_u, sigma_v, sigma_w (m/s; along world x, y, z)
P_GUST_LENGTH = P_GUST_SIGMA + 3  # Dryden scale lengths L_u, L_v, L_w (m)
P_AIRSPEED = P_GUST_LENGTH + 3  # the airspeed V of Dryden's frozen field (m/s)
P_DELAY = P_AIRSPEED + 1  # measurement delay in whole control periods (any plant)
N_TRUTH = P_DELAY + 1

# --- the prescribed funnel the monitor judges every controller against: one row per channel -------
# rho(t) = (rho0 - rhoinf) exp(-kappa t) + rhoinf, -delta_plus rho < e < delta_minus rho (controller-math section 3)
FN_RHO0, FN_RHOINF, FN_KAPPA, FN_DPLUS, FN_DMINUS = 0, 1, 2, 3, 4
N_FUNNEL = 5

# --- a controller's diagnostics of one step (for the monitor, the metrics and the recorder) -------
DG_S = 0  # sliding variables s of the six channels
DG_DHAT = DG_S + N_CHANNEL  # disturbance estimates d_hat
DG_RHO = DG_DHAT + N_CHANNEL  # funnel bounds rho(t) of the six channels
DG_E = DG_RHO + N_CHANNEL  # the errors the controller acted on (from the measurement)
DG_ATT = DG_E + N_CHANNEL  # the inner loop's references phi_d, theta_d, psi_d at this step
DG_U = DG_ATT + 3  # commanded U1..U4
DG_LIMITED = DG_U + 4  # 1 when the thrust extraction was limited (u_z floor, tilt bound), else 0
DG_BOUND = DG_LIMITED + 1  # the funnel bound each channel's law used: rho(t) and its widening
DG_REOPEN = DG_BOUND + N_CHANNEL  # 1 for a channel whose funnel was re-opened at this step, else 0
DG_SATURATED = DG_REOPEN + N_CHANNEL  # 1 when a rotor thrust command was clipped to the belief's range, else 0
DG_COMMAND = DG_SATURATED + 1  # what the controller hands the vehicle (control/firmware.py INTERFACES): (T, attitude)
# or (T, body rates) through a firmware interface, NaN for rotor thrusts (the step's own output)
N_DIAG = DG_COMMAND + 4

# --- reference parameters (meaning per kind: references.py), then the scaling every kind shares --------
RP_LOG_AMPLITUDE = 8  # ln of the factor on the reference's excursion from its start (0: as the kind gives it)
RP_LOG_SPEED = 9  # ln of the factor on the reference's clock (0: as the kind gives it)
N_REF = 10

# --- disturbance: one row per channel (meaning per kind: disturbances.py) ---------------------
N_KNOT = 256  # most samples per channel of a disturbance time series (disturbances.series)
N_DIST = 3 + 2 * N_KNOT  # the longest row: a time series' 3 header slots, then its times and values

# --- simulation settings (shared by every run of a batch) -------------------------------------
S_DT, S_NSTEP, S_NSUB, S_REC_EVERY = 0, 1, 2, 3
N_SIM = 4

# --- measurement noise on the fed-back state: one standard deviation per state slot (X .. DPSI) --
N_NOISE = N_STATE

# --- recorded time series columns -------------------------------------------------------------
REC_COLUMNS = (
    ("t",)
    + STATE_NAMES
    + ("x_d", "y_d", "z_d", "psi_d", "phi_d", "theta_d")
    + ("U1", "U2", "U3", "U4", "F1", "F2", "F3", "F4")
    + tuple("d_" + c for c in CHANNELS)
    + tuple("d_hat_" + c for c in CHANNELS)
    + tuple("s_" + c for c in CHANNELS)
    + tuple("e_" + c for c in CHANNELS)
    + tuple("rho_" + c for c in CHANNELS)
)
R_T = 0
R_STATE = 1
R_REF = R_STATE + N_STATE  # x_d, y_d, z_d, psi_d, then the filtered phi_d, theta_d
R_U = R_REF + 6
R_F = R_U + 4
R_D = R_F + 4
R_DHAT = R_D + N_CHANNEL
R_S = R_DHAT + N_CHANNEL
R_E = R_S + N_CHANNEL
R_RHO = R_E + N_CHANNEL
N_REC = R_RHO + N_CHANNEL

# --- per-run metrics computed on the fly in the kernel ----------------------------------------
# Per channel c (0..5): sum |e|, |e(0)|, first time |e| <= 0.9|e0|, first time |e| <= 0.1|e0|,
# last time |e| > 0.05|e0|, funnel exits, worst |e|/bound, the same once the funnel has closed.
# Then run-wide figures.
FUNNEL_CLOSED = 1.5
"""A funnel has closed once rho(t) <= FUNNEL_CLOSED rhoinf: the late part of a run, after the transient."""

M_SUM_ABS_E = 0
M_E0 = M_SUM_ABS_E + N_CHANNEL
M_T10 = M_E0 + N_CHANNEL
M_T90 = M_T10 + N_CHANNEL
M_TSETTLE = M_T90 + N_CHANNEL
M_FUNNEL_EXITS = M_TSETTLE + N_CHANNEL
M_FUNNEL_WORST = M_FUNNEL_EXITS + N_CHANNEL
M_FUNNEL_LATE = M_FUNNEL_WORST + N_CHANNEL  # the same once the funnel has closed (rho <= FUNNEL_CLOSED rhoinf)
M_TV_U = M_FUNNEL_LATE + N_CHANNEL  # total variation of U1..U4
M_PEAK_F = M_TV_U + 4
M_MIN_F = M_PEAK_F + 1
M_PEAK_TILT = M_MIN_F + 1
M_LIMITED_STEPS = M_PEAK_TILT + 1  # control steps with a limited thrust extraction (u_z floor, tilt bound)
M_SAT_STEPS = M_LIMITED_STEPS + 1  # control steps with a rotor at a thrust limit of the plant
M_N_SAMPLES = M_SAT_STEPS + 1
M_T_END = M_N_SAMPLES + 1  # time of the last valid sample
M_T_STATUS = M_T_END + 1  # time the status was raised (NaN when the run ended normally)
M_T_LIMITED = M_T_STATUS + 1  # first time the thrust extraction was limited (NaN if never)
M_RECOVERIES = M_T_LIMITED + 1  # funnel re-openings (recoveries) per channel
M_T_RECOVER_FIRST = M_RECOVERIES + N_CHANNEL  # first and last time of a recovery (NaN if none)
M_T_RECOVER_LAST = M_T_RECOVER_FIRST + 1
M_WIDENED_STEPS = M_T_RECOVER_LAST + 1  # control steps with a law's bound wider than the prescribed funnel (monitor)
M_CMD_SAT_STEPS = M_WIDENED_STEPS + 1  # control steps at which the controller clipped a rotor command (DG_SATURATED)
N_METRIC = M_CMD_SAT_STEPS + 1

# --- run status -------------------------------------------------------------------------------
ST_OK, ST_NONFINITE, ST_STATE_LIMIT, ST_FUNNEL_EXIT, ST_GAIN_OVERFLOW = 0, 1, 2, 3, 4
STATUS_NAMES = ("ok", "non_finite_state", "state_limit", "funnel_exit", "gain_overflow")
STATUS_TEXT = (
    "completed",
    "the state or a command became non-finite",
    "the state left its physical sanity limits",
    "a tracking error left its prescribed-performance funnel",
    "the exponential super-twisting gain was about to overflow",
)
