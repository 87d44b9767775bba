"""Probe geometry (paper eq. 7): rotation conventions and finite-difference checks of the
probe velocity and of the attitude-induced probe acceleration Rddot xbar."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fcs.probe import (
    euler_rate_matrix,
    euler_rate_matrix_dot,
    probe_position,
    probe_rotational_acceleration,
    probe_velocity,
    rot_body_to_ned,
    rot_dot,
)

angle = st.floats(-1.2, 1.2)
small = st.floats(-0.5, 0.5)


def test_rotation_conventions() -> None:
    # identity at zero; yaw 90 deg maps body x (nose) to East; pitch up maps nose to -Down
    assert np.allclose(rot_body_to_ned([0, 0, 0]), np.eye(3))
    assert np.allclose(rot_body_to_ned([0, 0, math.pi / 2]) @ [1, 0, 0], [0, 1, 0])
    assert np.allclose(rot_body_to_ned([0, 0.3, 0]) @ [1, 0, 0], [math.cos(0.3), 0, -math.sin(0.3)])
    # roll right maps body y (right wing) toward +Down
    assert rot_body_to_ned([0.2, 0, 0])[2, 1] > 0


@given(angle, angle, st.floats(-3.0, 3.0))
def test_rotation_orthonormal(phi: float, theta: float, psi: float) -> None:
    R = rot_body_to_ned([phi, theta, psi])
    # orthonormality holds to rounding: 1e-12 is ~1e4 ulps of products of unit numbers
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert math.isclose(np.linalg.det(R), 1.0, abs_tol=1e-12)


def _trajectory(c: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Euler angles and CG position as quadratics in t; omega from eta_dot = W omega."""
    eta = c[0] + c[1] * t + c[2] * t * t
    eta_dot = c[1] + 2 * c[2] * t
    p = c[3] + c[4] * t + c[5] * t * t
    v = c[4] + 2 * c[5] * t
    omega = np.linalg.solve(euler_rate_matrix(eta), eta_dot)
    return eta, omega, p, v


@settings(max_examples=60)
@given(
    st.lists(small, min_size=18, max_size=18), st.lists(st.floats(-10, 10), min_size=3, max_size=3)
)
def test_probe_velocity_matches_finite_difference(coeffs: list[float], xbar: list[float]) -> None:
    c = np.array(coeffs).reshape(6, 3)
    xb = np.array(xbar)
    t, h = 0.3, 1e-5
    eta, omega, p, v = _trajectory(c, t)
    xp = [probe_position(_trajectory(c, s)[2], _trajectory(c, s)[0], xb) for s in (t - h, t + h)]
    fd = (xp[1] - xp[0]) / (2 * h)
    # central difference: truncation ~ h^2 * |x'''| ~ 1e-10 * 10, rounding ~ 1e-16 * 10 / h
    # ~ 1e-10; 1e-7 leaves margin for the largest coefficients
    assert np.allclose(probe_velocity(v, eta, omega, xb), fd, atol=1e-7)


@settings(max_examples=60)
@given(
    st.lists(small, min_size=18, max_size=18), st.lists(st.floats(-10, 10), min_size=3, max_size=3)
)
def test_rotational_acceleration_matches_finite_difference(
    coeffs: list[float], xbar: list[float]
) -> None:
    c = np.array(coeffs).reshape(6, 3)
    xb = np.array(xbar)
    t, h = 0.3, 1e-4
    eta, omega, _, _ = _trajectory(c, t)
    om = [_trajectory(c, s)[1] for s in (t - h, t + h)]
    omega_dot = (om[1] - om[0]) / (2 * h)
    Rx = [rot_body_to_ned(_trajectory(c, s)[0]) @ xb for s in (t - h, t, t + h)]
    fd = (Rx[2] - 2 * Rx[1] + Rx[0]) / (h * h)
    # second difference: truncation ~ h^2 |x''''| ~ 1e-8 * 10, rounding ~ 1e-16 * 10 / h^2
    # ~ 1e-7; omega_dot's own error ~ h^2; tolerance 1e-5 m/s^2
    assert np.allclose(probe_rotational_acceleration(eta, omega, omega_dot, xb), fd, atol=1e-5)


@settings(max_examples=40)
@given(st.lists(small, min_size=18, max_size=18))
def test_euler_rate_matrix_dot(coeffs: list[float]) -> None:
    c = np.array(coeffs).reshape(6, 3)
    t, h = 0.3, 1e-6
    eta = c[0] + c[1] * t + c[2] * t * t
    eta_dot = c[1] + 2 * c[2] * t
    Wf = [euler_rate_matrix(c[0] + c[1] * s + c[2] * s * s) for s in (t - h, t + h)]
    # central difference of smooth trig functions of bounded arguments: error << 1e-6
    assert np.allclose(euler_rate_matrix_dot(eta, eta_dot), (Wf[1] - Wf[0]) / (2 * h), atol=1e-6)


def test_rot_dot_is_R_skew_omega() -> None:
    eta, omega = np.array([0.1, -0.2, 1.0]), np.array([0.3, -0.1, 0.2])
    v = np.array([1.0, 2.0, 3.0])
    assert np.allclose(rot_dot(eta, omega) @ v, rot_body_to_ned(eta) @ np.cross(omega, v))
