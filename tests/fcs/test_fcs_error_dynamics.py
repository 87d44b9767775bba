"""The paper's error dynamics (eq. 13) and guarantee (eq. 16), checked numerically.

With perfect inversion (a point-mass CG obeying eq. 12, xddot = xddot_c) and the probe-aware
law (eq. 8) using the true, time-varying attitude, the probe error e = (x_P* - x_D*) -
(x_P - x_D) must follow  eddot = -K_D edot - K_P e + (xddot_D - xddot_D*) + (Rddot* - Rddot) xbar
exactly. We fly the closed loop (law + point mass) and, independently, integrate that linear
ODE with the same disturbance; the trajectories agree. The trajectory also respects the
eq. 16 bound built from its own disturbance sizes.
"""

from __future__ import annotations

import numpy as np

from fcs.bound import docking_bound
from fcs.outer_loop import closure_error, commanded_acceleration
from fcs.probe import (
    euler_rate_matrix,
    probe_position,
    probe_rotational_acceleration,
    probe_velocity,
)

KP = np.array([0.41, 0.37, 35.0])
KD = np.array([0.75, 0.75, 8.8])
XBAR = np.array([9.4, 0.8, -0.1])
VT = 56.58


def attitude(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A prescribed attitude history (rad) with analytic Euler rates and accelerations."""
    a = np.array([0.05, 0.03, 0.02])
    w = np.array([1.3, 0.9, 0.4])
    b = np.array([0.0, 0.04, 0.1])
    eta = b + a * np.sin(w * t)
    eta_d = a * w * np.cos(w * t)
    eta_dd = -a * w * w * np.sin(w * t)
    return eta, eta_d, eta_dd


def body_rates(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    eta, eta_d, _ = attitude(t)
    omega = np.linalg.solve(euler_rate_matrix(eta), eta_d)
    h = 1e-5
    om = [
        np.linalg.solve(euler_rate_matrix(attitude(s)[0]), attitude(s)[1]) for s in (t - h, t + h)
    ]
    return eta, omega, (om[1] - om[0]) / (2 * h)


def drogue(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    amp, w = np.array([0.2, 0.5, 0.4]), np.array([1.05, 1.46, 0.8])
    p = np.array([VT * t + 5.0, 0.0, -1000.0]) + amp * np.sin(w * t)
    v = np.array([VT, 0.0, 0.0]) + amp * w * np.cos(w * t)
    a = -amp * w * w * np.sin(w * t)
    return p, v, a


def c_ref(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth desired closure (any C2 function will do for eq. 13)."""
    s = np.array([-5.0 + 0.5 * t, 0.1 * np.sin(0.3 * t), 0.0])
    sd = np.array([0.5, 0.03 * np.cos(0.3 * t), 0.0])
    sdd = np.array([0.0, -0.009 * np.sin(0.3 * t), 0.0])
    return s, sd, sdd


def accel_cmd(t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p, v = x[0:3], x[3:6]
    eta, omega, _ = body_rates(t)
    pD, vD, _ = drogue(t)
    c, cd, cdd = c_ref(t)
    e, ed = closure_error(
        c, cd, probe_position(p, eta, XBAR), probe_velocity(v, eta, omega, XBAR), pD, vD
    )
    # planned attitude Psi* constant -> Rddot* = 0, planned drogue acceleration 0
    return commanded_acceleration(cdd, e, ed, KP, KD), e, ed


def disturbance(t: float) -> np.ndarray:
    eta, omega, omega_dot = body_rates(t)
    _, _, aD = drogue(t)
    return aD - probe_rotational_acceleration(eta, omega, omega_dot, XBAR)


def rk4(f, x: np.ndarray, t: float, h: float) -> np.ndarray:
    k1 = f(t, x)
    k2 = f(t + h / 2, x + h / 2 * k1)
    k3 = f(t + h / 2, x + h / 2 * k2)
    k4 = f(t + h, x + h * k3)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def test_error_follows_eq13_and_stays_within_bound() -> None:
    def plant(t: float, x: np.ndarray) -> np.ndarray:  # point mass, eq. 12
        return np.concatenate((x[3:6], accel_cmd(t, x)[0]))

    def err(t: float, E: np.ndarray) -> np.ndarray:  # eq. 13
        return np.concatenate((E[3:6], -KD * E[3:6] - KP * E[0:3] + disturbance(t)))

    # start 0.3 m off in every axis from the desired closure, at the CG velocity that makes
    # the probe velocity error zero
    pD, vD, _ = drogue(0.0)
    eta, omega, _ = body_rates(0.0)
    c, cd, _ = c_ref(0.0)
    pP = pD + c - 0.3
    p0 = pP - (probe_position(np.zeros(3), eta, XBAR))
    v0 = vD + cd - (probe_velocity(np.zeros(3), eta, omega, XBAR))
    x = np.concatenate((p0, v0))
    _, e0, ed0 = accel_cmd(0.0, x)
    E = np.concatenate((e0, ed0))
    h, n = 0.005, 3000  # 15 s
    e_max_dev = 0.0
    e_norm = []
    for k in range(n):
        t = k * h
        x = rk4(plant, x, t, h)
        E = rk4(err, E, t, h)
        _, e, _ = accel_cmd(t + h, x)
        e_max_dev = max(e_max_dev, float(np.abs(e - E[0:3]).max()))
        e_norm.append(float(np.linalg.norm(e)))
    # Both are RK4 integrations (h = 5 ms, local error ~ h^5 |x^(5)| ~ 1e-11) of the same
    # ODE written two ways; omegadot by central difference (error ~ 1e-10) enters only the
    # reference side: agreement to 1e-6 m is integration and differencing error, far below
    # the 0.1 m scale of e.
    assert e_max_dev < 1e-6
    ts = np.arange(0.0, n * h, 0.05)
    delta_D = max(float(np.linalg.norm(drogue(t)[2])) for t in ts)  # planned xddot_D* = 0
    delta_R = max(
        float(np.linalg.norm(probe_rotational_acceleration(*body_rates(t), XBAR))) for t in ts
    )  # planned Rddot* = 0
    b = docking_bound(KP, KD, delta_D, delta_R)
    assert max(e_norm) < b.e_norm_bound_m
