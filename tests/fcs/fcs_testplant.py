"""A rigid-body test plant whose force model *is* the FCS's quasi-static linear model.

State: p_N (3), v_B (3, earth = air: no wind), omega_B (3), euler (3). Dynamics:
    vdot_B = A_uvw dxi + B_uvw du,  omegadot = A_pqr dxi + B_pqr du   (the schedule's model)
    etadot = W(eta) omega,  pdot_N = R(eta) v_B                          (exact kinematics)
so the inner loop's inversion is exact on it by construction (Zddot = R_3 (vdot_B + omega x
v_B) holds identically). Not a helicopter: a fixture for the control-law tests.
"""

from __future__ import annotations

import math

import numpy as np

from fcs.probe import euler_rate_matrix, rot_body_to_ned
from fcs.schedule import Schedule

G = 9.80665
U0 = 56.58  # m/s, the scenario's 110 kt
THETA0 = 0.03  # rad, a plausible 110 kt trim pitch (docs/uh60.md §4.1 order of magnitude)


def helicopter_like_model(
    speed_m_s: float = U0, theta0: float = THETA0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A, B, x_trim, u_trim of a stable-ish 8-state model with the right kinematic and
    gravity couplings (so that eq. 2 holds to first order) and a diagonal-dominant B."""
    u0 = speed_m_s
    w0 = u0 * math.tan(theta0)  # level flight: Zdot = -u0 sin(theta0) + w0 cos(theta0) = 0
    A = np.zeros((8, 8))
    # u v w p q r phi theta
    A[0, 0] = -0.02
    A[0, 4] = -w0
    A[0, 7] = -G * math.cos(theta0)
    A[1, 1] = -0.1
    A[1, 3] = w0
    A[1, 5] = -u0
    A[1, 6] = G * math.cos(theta0)
    A[2, 2] = -0.7
    A[2, 4] = u0
    A[2, 7] = -G * math.sin(theta0)
    A[3, 3], A[3, 4] = -3.0, 0.5
    A[4, 3], A[4, 4] = -0.2, -1.0
    A[5, 5] = -0.4
    A[3, 1], A[5, 1] = -0.05, 0.03
    A[6, 3], A[6, 5] = 1.0, math.tan(theta0)
    A[7, 4] = 1.0
    B = np.zeros((8, 4))
    # lat lon col ped (per % stick)
    B[3, 0], B[4, 1], B[5, 3] = 0.03, 0.02, 0.015
    B[2, 2] = -0.12  # collective up -> w decreases (climb)
    B[3, 2], B[4, 2], B[5, 2] = 0.002, 0.003, 0.004  # cross couplings
    B[0, 1] = -0.05
    x_trim = np.array([u0, 0.0, w0, 0.0, 0.0, 0.0, 0.0, theta0])
    u_trim = np.array([50.0, 45.0, 55.0, 50.0])
    return A, B, x_trim, u_trim


def constant_schedule(speeds_kt: tuple[float, ...] = (0.0, 160.0)) -> Schedule:
    """The same model at every grid speed (so the schedule does not vary in the test)."""
    A, B, x, u = helicopter_like_model()
    n = len(speeds_kt)
    return Schedule(speeds_kt, [A] * n, [B] * n, [x] * n, [u] * n)


class LinearPlant:
    def __init__(
        self,
        A: np.ndarray,
        B: np.ndarray,
        x_trim: np.ndarray,
        u_trim: np.ndarray,
        p_N: np.ndarray,
        psi: float = 0.0,
    ) -> None:
        self.A, self.B, self.x_trim, self.u_trim = A, B, x_trim, u_trim
        self.x = np.zeros(12)
        self.x[0:3] = p_N
        self.x[3:6] = x_trim[0:3]
        self.x[9:12] = [x_trim[6], x_trim[7], psi]

    def deriv(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        v_B, omega, eta = x[3:6], x[6:9], x[9:12]
        xi = np.concatenate((v_B, omega, eta[:2]))
        xd = self.A @ (xi - self.x_trim) + self.B @ (u - self.u_trim)
        out = np.empty(12)
        out[0:3] = rot_body_to_ned(eta) @ v_B
        out[3:6] = xd[0:3]
        out[6:9] = xd[3:6]
        out[9:12] = euler_rate_matrix(eta) @ omega
        return out

    def step(self, u: np.ndarray, dt: float) -> None:
        x = self.x
        k1 = self.deriv(x, u)
        k2 = self.deriv(x + 0.5 * dt * k1, u)
        k3 = self.deriv(x + 0.5 * dt * k2, u)
        k4 = self.deriv(x + dt * k3, u)
        self.x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)

    @property
    def p_N(self) -> np.ndarray:
        return self.x[0:3]

    @property
    def v_N(self) -> np.ndarray:
        return rot_body_to_ned(self.x[9:12]) @ self.x[3:6]

    def a_N(self, u: np.ndarray) -> np.ndarray:
        d = self.deriv(self.x, u)
        eta, v_B, omega = self.x[9:12], self.x[3:6], self.x[6:9]
        return rot_body_to_ned(eta) @ (d[3:6] + np.cross(omega, v_B))
