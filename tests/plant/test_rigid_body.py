"""Rigid-body invariants and frame round trips (plant_sim.uh60.rigid_body).

Closed forms: torque-free rotation conserves the kinetic energy and the inertial angular
momentum (Euler's equations; Goldstein, Classical Mechanics, ch. 5); free fall with no
forces gives d(v_N)/dt = (0, 0, g); direction-cosine matrices are orthonormal and
v_B = C^T v_N inverts v_N = C v_B (Stevens & Lewis, ch. 1).
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from plant_sim.uh60.rigid_body import (
    G0,
    body_to_ned,
    c_body_to_ned,
    euler_from_dcm,
    ned_to_body,
    rigid_body_deriv,
)

# the [JGH] inertias in SI (docs/uh60.md §2.1)
IXX, IYY, IZZ, IXZ = 6316.8, 52215.3, 49888.7, 2551.6
MASS = 7257.5
I_B = np.array([[IXX, 0.0, -IXZ], [0.0, IYY, 0.0], [-IXZ, 0.0, IZZ]])

angle = st.floats(-3.0, 3.0)
pitch = st.floats(-1.4, 1.4)
vec = st.lists(st.floats(-100.0, 100.0), min_size=3, max_size=3)


def _rk4(x, F, M, dt, n):
    k = [np.zeros(12) for _ in range(4)]
    for _ in range(n):
        rigid_body_deriv(x, F, M, MASS, IXX, IYY, IZZ, IXZ, k[0])
        rigid_body_deriv(x + 0.5 * dt * k[0], F, M, MASS, IXX, IYY, IZZ, IXZ, k[1])
        rigid_body_deriv(x + 0.5 * dt * k[1], F, M, MASS, IXX, IYY, IZZ, IXZ, k[2])
        rigid_body_deriv(x + dt * k[2], F, M, MASS, IXX, IYY, IZZ, IXZ, k[3])
        x = x + dt / 6.0 * (k[0] + 2 * k[1] + 2 * k[2] + k[3])
    return x


def test_torque_free_motion_conserves_energy_and_momentum():
    # weightless body: cancel gravity with an equal and opposite force along the attitude
    x = np.zeros(12)
    x[3:6] = [0.8, 0.3, -0.5]  # rad/s, tumbling about all axes (Ixz coupled)
    x[6:9] = [0.1, 0.2, 0.3]
    w0 = x[3:6].copy()
    h0_N = c_body_to_ned(*x[6:9]) @ (I_B @ w0)
    e0 = 0.5 * w0 @ I_B @ w0
    dt, n = 0.002, 2000  # 4 s
    for _ in range(n):
        g_B = ned_to_body(np.array([0.0, 0.0, G0 * MASS]), *x[6:9])
        x = _rk4(x, -g_B, np.zeros(3), dt, 1)
    w = x[3:6]
    h_N = c_body_to_ned(*x[6:9]) @ (I_B @ w)
    # RK4 at dt = 2 ms on rates below 1 rad/s: global error ~ (w dt)^4 t, far below 1e-6;
    # 1e-6 relative leaves room for the Euler-angle kinematics near the start attitude
    assert abs(0.5 * w @ I_B @ w - e0) / e0 < 1e-6
    assert np.allclose(h_N, h0_N, rtol=1e-6, atol=1e-6 * np.linalg.norm(h0_N))


def test_free_fall():
    x = np.zeros(12)
    x[0] = 10.0
    x[6:9] = [0.2, -0.1, 1.0]
    xd = np.zeros(12)
    rigid_body_deriv(x, np.zeros(3), np.zeros(3), MASS, IXX, IYY, IZZ, IXZ, xd)
    a_N = body_to_ned(xd[0:3], *x[6:9])  # no rotation: d v_N/dt = C dv_B/dt
    assert np.allclose(a_N, [0.0, 0.0, G0], atol=1e-12)
    # after 2 s from rest at altitude, Z grows by g t^2 / 2 (RK4 exact for a quadratic)
    x = np.zeros(12)
    x2 = _rk4(x, np.zeros(3), np.zeros(3), 0.01, 200)
    assert math.isclose(x2[11], 0.5 * G0 * 4.0, rel_tol=1e-12)
    assert math.isclose(x2[2], G0 * 2.0, rel_tol=1e-12)


@settings(max_examples=60, deadline=None)
@given(angle, pitch, angle, vec)
def test_frame_round_trip(phi, theta, psi, v):
    v = np.array(v)
    # orthonormal matrices: round trip exact to round-off (|v| <= 173, 1e-12 relative)
    assert np.allclose(ned_to_body(body_to_ned(v, phi, theta, psi), phi, theta, psi), v,
                       atol=1e-10)  # fmt: skip
    c = c_body_to_ned(phi, theta, psi)
    assert np.allclose(c @ c.T, np.eye(3), atol=1e-12)
    assert math.isclose(np.linalg.det(c), 1.0, abs_tol=1e-12)


@settings(max_examples=60, deadline=None)
@given(angle, pitch, angle)
def test_euler_round_trip(phi, theta, psi):
    p2, t2, s2 = euler_from_dcm(c_body_to_ned(phi, theta, psi))
    # angles recovered modulo 2 pi; |theta| <= 1.4 rad keeps away from the gimbal lock,
    # where asin loses digits (1e-9 rad is ample)
    wrap = lambda a: (a + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    assert abs(wrap(p2 - phi)) < 1e-9
    assert abs(t2 - theta) < 1e-9
    assert abs(wrap(s2 - psi)) < 1e-9
