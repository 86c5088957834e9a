"""A controller of one's own, flown on quadtrack's plant, monitor and metrics without editing the package.

An LQR on the paper's model linearised about hover (not a sliding-mode controller): per axis the hover
dynamics are x'' = g theta, y'' = -g phi, z'' = dU1 / m, phi'' = U2 / Ix, theta'' = U3 / Iy,
psi'' = U4 / Iz. scipy's continuous Riccati solver gives the gain K; the law is U = U_ff - K e on the
12 errors (position, attitude against the attitude that gives the reference's acceleration, velocity,
rates), with U_ff = (m (g + z_d''), 0, 0, 0), and the paper's allocation turns U into rotor thrusts.

    python examples/lqr_controller.py

It prints the LQR's metrics beside the proposed controller's on the paper's disturbed scenario. The weights are
chosen by hand to stay inside the 15 N rotor budget, not tuned by the search the presets had; with no
integral action the LQR keeps a steady error under the paper's disturbance.
"""

import numpy as np
from scipy.linalg import solve_continuous_are

import quadtrack
from quadtrack.core.layout import MS_EULER, MS_EULER_RATE, MS_POS, MS_VEL
from quadtrack.model.allocation import mixer


class HoverLQR:
    """LQR about hover: the ``reset``/``step`` contract of ``quadtrack.simulate(config, controller=...)``."""

    def __init__(self, config, q=(1e3, 1e3, 1e3, 10, 10, 100, 100, 100, 100, 0.1, 0.1, 1), r=(1.0, 2e3, 2e3, 1e3)):
        p = config.model.resolve(config.plant)  # the controller's belief, as every controller gets
        self.mass, self.g = p.mass, p.gravity
        a, b = np.zeros((12, 12)), np.zeros((12, 4))
        a[0:6, 6:12] = np.eye(6)
        a[6, 4], a[7, 3] = self.g, -self.g  # x'' = g theta, y'' = -g phi
        b[8, 0], b[9, 1], b[10, 2], b[11, 3] = 1 / p.mass, 1 / p.ix, 1 / p.iy, 1 / p.iz
        q, r = np.diag(q), np.diag(r)
        self.k = np.linalg.solve(r, b.T @ solve_continuous_are(a, b, q, r))
        yaw = p.arm if p.yaw_coefficient is None else p.yaw_coefficient
        self.allocation = np.linalg.inv(mixer(p.arm, yaw))  # F = A^-1 U

    def reset(self, measurement, t):
        pass  # no internal state

    def step(self, t, measurement, reference):
        m = measurement
        psi = m[MS_EULER + 2]
        c, s = np.cos(psi), np.sin(psi)
        # the attitude that gives the reference's horizontal acceleration, in the heading frame
        ax, ay = reference[0, 2], reference[1, 2]
        theta_ff, phi_ff = (c * ax + s * ay) / self.g, -(-s * ax + c * ay) / self.g
        e = np.empty(12)
        dp = m[MS_POS : MS_POS + 3] - reference[:3, 0]
        dv = m[MS_VEL : MS_VEL + 3] - reference[:3, 1]
        e[0], e[1], e[2] = c * dp[0] + s * dp[1], -s * dp[0] + c * dp[1], dp[2]  # heading frame
        e[6], e[7], e[8] = c * dv[0] + s * dv[1], -s * dv[0] + c * dv[1], dv[2]
        e[3], e[4], e[5] = m[MS_EULER] - phi_ff, m[MS_EULER + 1] - theta_ff, psi - reference[3, 0]
        e[9:12] = m[MS_EULER_RATE : MS_EULER_RATE + 3] - (0.0, 0.0, reference[3, 1])
        u = -self.k @ e
        u[0] += self.mass * (self.g + reference[2, 2])
        return self.allocation @ u


def main():
    config = quadtrack.load_config({"disturbance": {"kind": "paper"}})
    lqr = quadtrack.simulate(config, controller=HoverLQR(config))
    proposed = quadtrack.simulate(config)
    print(f"{'':10} {'status':8} {'mean |e| x, y, z (m)':28} {'psi (rad)':10} {'peak F (N)':10}")
    for name, run in (("LQR", lqr), ("ppstsmc", proposed)):
        e = run.metrics["mean_abs_error"]
        print(
            f"{name:10} {run.status:8} {e['x']:.4f}  {e['y']:.4f}  {e['z']:.4f}        {e['psi']:.4f}     "
            f"{run.metrics['peak_rotor_thrust']:.2f}"
        )


if __name__ == "__main__":
    main()
