"""The recorder: one row of a run's time series (layout R_*, columns ``layout.REC_COLUMNS``)."""

from ..core.jit import jit
from ..core.layout import (
    DG_ATT,
    DG_DHAT,
    DG_RHO,
    DG_S,
    N_OBSERVABLE,
    R_D,
    R_DHAT,
    R_E,
    R_F,
    R_REF,
    R_RHO,
    R_S,
    R_STATE,
    R_T,
    R_U,
)
from .monitor import true_error


@jit
def record(row, t, meas, r, diag, u, f, d):
    """Write the sample at time t: the true measurement's observables, the references (x, y, z, psi and
    the controller's phi_d, theta_d), the inputs ``u`` the rotors were commanded and the thrusts ``f`` they
    produced, the true disturbances ``d``, the controller's d_hat, s and funnel, and the true errors."""
    row[R_T] = t
    for i in range(N_OBSERVABLE):
        row[R_STATE + i] = meas[i]
    for i in range(4):
        row[R_REF + i] = r[i, 0]
        row[R_U + i] = u[i]
        row[R_F + i] = f[i]
    row[R_REF + 4] = diag[DG_ATT]
    row[R_REF + 5] = diag[DG_ATT + 1]
    for c in range(6):
        row[R_D + c] = d[c]
        row[R_DHAT + c] = diag[DG_DHAT + c]
        row[R_S + c] = diag[DG_S + c]
        row[R_E + c] = true_error(meas, r, diag, c)
        row[R_RHO + c] = diag[DG_RHO + c]
