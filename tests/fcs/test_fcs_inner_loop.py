"""Inner loop (scheduled LDI, fcs/inner_loop.py) on known linear models: exact inversion on
random models (property test), stick directions, tracking of the command models on a plant
whose forces are the model itself, saturation and anti-windup, the heave compensator's
frequency response."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from fcs_testplant import LinearPlant, helicopter_like_model
from hypothesis import given, settings
from hypothesis import strategies as st

from fcs.inner_loop import (
    InnerCommand,
    InnerState,
    heave_compensator,
    inner_reset,
    inner_step,
)
from fcs.params import InnerLoopParams
from fcs.probe import euler_rate_matrix, euler_rate_matrix_dot, rot_body_to_ned
from fcs.schedule import ScheduledModel

P = InnerLoopParams()
INF = float("inf")


def _model(A: np.ndarray, B: np.ndarray, x: np.ndarray, u: np.ndarray) -> ScheduledModel:
    return ScheduledModel(110.0, A, B, x, u)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_exact_inversion_on_random_linear_models(seed: int) -> None:
    """Applying the law's sticks to the very model it inverts gives exactly the desired
    body angular acceleration and vertical acceleration."""
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(8, 8))
    B = rng.normal(size=(8, 4))
    B[3:6, [0, 1, 3]] += 3.0 * np.eye(3)  # keep the 4 x 4 control map well conditioned
    B[2, 2] -= 3.0
    x_trim = np.concatenate(
        (rng.normal(size=3) * [20, 2, 2], np.zeros(3), rng.normal(size=2) * 0.1)
    )
    u_trim = rng.uniform(20, 80, size=4)
    model = _model(A, B, x_trim, u_trim)
    eta = rng.uniform(-0.5, 0.5, size=3)
    omega = rng.normal(size=3) * 0.2
    v_B = x_trim[0:3] + rng.normal(size=3)
    v_N = rot_body_to_ned(eta) @ v_B
    state = inner_reset(eta, omega, v_N)
    cmd = InnerCommand(*rng.uniform(-0.3, 0.3, size=2), rng.normal(), rng.normal() * 0.1)
    out, _ = inner_step(state, cmd, eta, omega, v_B, v_N, model, P, 0.01, -INF, INF)
    xi = np.concatenate((v_B, omega, eta[:2]))
    xd = A @ (xi - x_trim) + B @ (out.u_pct - u_trim)
    R = rot_body_to_ned(eta)
    zdd = R[2] @ (xd[0:3] + np.cross(omega, v_B))
    eta_dd = (
        euler_rate_matrix(eta) @ xd[3:6]
        + euler_rate_matrix_dot(eta, euler_rate_matrix(eta) @ omega) @ omega
    )
    # a 4 x 4 solve with condition number <~ 1e3: residual ~ 1e3 * 1e-16 * |rhs| << 1e-9
    scale = 1.0 + float(np.abs(out.eta_ddot_des_rad_s2).max()) + abs(out.zddot_des_m_s2)
    assert np.allclose(xd[3:6], out.omega_dot_des_rad_s2, atol=1e-9 * scale)
    assert math.isclose(zdd, out.zddot_des_m_s2, abs_tol=1e-9 * scale)
    assert np.allclose(eta_dd, out.eta_ddot_des_rad_s2, atol=1e-9 * scale)


def _first_stick(cmd: InnerCommand) -> np.ndarray:
    A, B, x, u = helicopter_like_model()
    eta = np.array([x[6], x[7], 0.0])
    v_N = rot_body_to_ned(eta) @ x[0:3]
    state = inner_reset(eta, np.zeros(3), v_N)
    out, _ = inner_step(state, cmd, eta, np.zeros(3), x[0:3], v_N, _model(A, B, x, u), P, 0.01)
    return out.u_pct - u


def test_stick_directions() -> None:
    """Right roll -> right lateral stick (B_p,lat > 0); nose up -> aft... per the model's
    sign: pitch-up needs +lon (B_q,lon > 0); descend (Zddot > 0) -> collective down
    (B_w,col < 0); right yaw rate -> +pedal (B_r,ped > 0)."""
    th0 = helicopter_like_model()[2][7]
    d = _first_stick(InnerCommand(0.1, th0, 0.0, 0.0))
    assert d[0] > 0 and abs(d[0]) > abs(d[1])
    d = _first_stick(InnerCommand(0.0, th0 + 0.1, 0.0, 0.0))
    assert d[1] > 0 and abs(d[1]) > abs(d[0])
    d = _first_stick(InnerCommand(0.0, th0, 1.0, 0.0))
    assert d[2] < 0
    d = _first_stick(InnerCommand(0.0, th0, 0.0, 0.1))
    assert d[3] > 0


def test_tracking_on_the_model_plant() -> None:
    """On a plant whose forces are the inverted model, roll, pitch, yaw rate and vertical
    speed follow their command models (the error dynamics are the designed ones)."""
    A, B, x, u = helicopter_like_model()
    plant = LinearPlant(A, B, x, u, np.zeros(3))
    model = _model(A, B, x, u)
    dt = 0.005
    eta = plant.x[9:12]
    state = inner_reset(eta, plant.x[6:9], plant.v_N)
    cmd = InnerCommand(0.15, x[7] - 0.05, 0.5, 0.05)
    n = int(4.0 / dt)
    for _ in range(n):
        out, state = inner_step(state, cmd, plant.x[9:12], plant.x[6:9], plant.x[3:6],
                                plant.v_N, model, P, dt)  # fmt: skip
        plant.step(out.u_pct, dt)
    phi, theta = plant.x[9], plant.x[10]
    psidot = (euler_rate_matrix(plant.x[9:12]) @ plant.x[6:9])[2]
    # after 4 s (12 time constants of the 3 rad/s command model), attitude is on command;
    # the discrete (semi-implicit, 200 Hz) loop leaves errors of order dt * rates ~ 1e-3 rad
    assert abs(phi - 0.15) < 2e-3
    assert abs(theta - (x[7] - 0.05)) < 2e-3
    assert abs(psidot - 0.05) < 2e-3
    # vertical speed follows its model: Zdot_m = integral of Zddot_c = 0.5 * 4 s = 2 m/s
    assert abs(state.zdot_m - 2.0) < 1e-9 + 0.5 * dt
    assert abs(plant.v_N[2] - state.zdot_m) < 0.02
    assert not out.saturated


def test_saturation_freezes_integrators() -> None:
    A, B, x, u = helicopter_like_model()
    eta = np.array([x[6], x[7], 0.0])
    v_N = rot_body_to_ned(eta) @ x[0:3]
    state = InnerState(phi_m=0.0, theta_m=x[7], int_phi=0.01)
    out, new = inner_step(state, InnerCommand(1.5, x[7], 0.0, 0.0), eta, np.zeros(3), x[0:3],
                          v_N, _model(A, B, x, u), P, 0.01)  # fmt: skip
    assert out.saturated
    assert np.all((out.u_pct >= 0.0) & (out.u_pct <= 100.0))
    assert new.int_phi == state.int_phi


def _compensator_response(p: InnerLoopParams, w: float, dt: float = 0.01) -> complex:
    """Steady-state complex gain of the discrete heave compensator at w rad/s (a sine run
    through it for 40 periods, the last 10 fitted)."""
    n = int(40 * 2 * math.pi / w / dt)
    t = np.arange(n) * dt
    x = np.sin(w * t)
    y = np.empty(n)
    s1 = s2 = 0.0
    for k in range(n):
        y[k], s1, s2 = heave_compensator(float(x[k]), s1, s2, p, dt)
    m = t >= t[-1] - 10 * 2 * math.pi / w
    X = np.column_stack((np.sin(w * t[m]), np.cos(w * t[m])))
    a, b = np.linalg.lstsq(X, y[m], rcond=None)[0]
    return complex(a, b)


def test_heave_compensator_is_the_designed_dipole() -> None:
    """Near the analytic C(jw) well below the mode (1 at DC); at the mode frequency (Tustin
    pre-warped there) exactly C(jw) = zeta_p / zeta_f; bypassed when wn = 0."""
    p = InnerLoopParams()
    w = p.heave_mode_wn_rad_s

    def analytic(v: float) -> complex:
        s = 1j * v
        return (s * s + 2 * p.heave_mode_zeta * w * s + w * w) / (
            s * s + 2 * p.heave_comp_zeta * w * s + w * w
        )

    # at 0.5 rad/s the Tustin frequency warping is ~1e-5 relative; the fit leaves ~1e-4
    assert abs(_compensator_response(p, 0.5) - analytic(0.5)) < 2e-3
    g = _compensator_response(p, w)
    # pre-warping makes the discrete filter's gain at w the analytic one; the fit over a
    # sampled sine leaves ~1e-3
    assert abs(g - p.heave_mode_zeta / p.heave_comp_zeta) < 5e-3
    off = dataclasses.replace(p, heave_mode_wn_rad_s=0.0)
    assert heave_compensator(1.7, 0.0, 0.0, off, 0.01) == (1.7, 0.0, 0.0)
