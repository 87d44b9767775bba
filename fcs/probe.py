"""Probe-tip geometry (paper eq. 7).

The probe tip sits at ``xbar_B_m`` (body axes FRD, m) from the CG. With R the body-to-NED
rotation of the 3-2-1 Euler angles (phi, theta, psi) and omega_B = (p, q, r):

    x_P    = x + R xbar                                   (position, NED)
    xdot_P = xdot + Rdot xbar,      Rdot  = R [omega]x    (paper eq. 7)
    xddot_P = xddot + Rddot xbar,   Rddot = R ([omegadot]x + [omega]x [omega]x)

The last term, ``Rddot xbar``, is the probe acceleration due to attitude motion; the paper's
delta_R bounds ||(Rddot* - Rddot) xbar|| (eq. 13-16).

Shapes: vectors (3,), matrices (3, 3); SI units, radians.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

Vec = npt.NDArray[np.float64]
Mat = npt.NDArray[np.float64]


def rot_body_to_ned(euler_rad: npt.ArrayLike) -> Mat:
    """R (3, 3) taking body FRD vectors to NED, 3-2-1 Euler angles (phi, theta, psi)."""
    phi, theta, psi = (float(a) for a in np.asarray(euler_rad, dtype=float).reshape(3))
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    cp, sp = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
            [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
            [-st, sf * ct, cf * ct],
        ]
    )


def skew(w: npt.ArrayLike) -> Mat:
    """[w]x (3, 3): skew(w) @ v == cross(w, v)."""
    a, b, c = (float(x) for x in np.asarray(w, dtype=float).reshape(3))
    return np.array([[0.0, -c, b], [c, 0.0, -a], [-b, a, 0.0]])


def cross3(a: npt.ArrayLike, b: npt.ArrayLike) -> Vec:
    """a x b for 3-vectors (np.cross is slow for single small vectors)."""
    a0, a1, a2 = (float(x) for x in np.asarray(a, dtype=float).reshape(3))
    b0, b1, b2 = (float(x) for x in np.asarray(b, dtype=float).reshape(3))
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def rot_dot(euler_rad: npt.ArrayLike, omega_B_rad_s: npt.ArrayLike) -> Mat:
    """Rdot = R [omega]x (3, 3), omega the body rates (p, q, r)."""
    return rot_body_to_ned(euler_rad) @ skew(omega_B_rad_s)


def rot_ddot(
    euler_rad: npt.ArrayLike, omega_B_rad_s: npt.ArrayLike, omega_dot_B_rad_s2: npt.ArrayLike
) -> Mat:
    """Rddot = R ([omegadot]x + [omega]x^2) (3, 3)."""
    W = skew(omega_B_rad_s)
    return rot_body_to_ned(euler_rad) @ (skew(omega_dot_B_rad_s2) + W @ W)


def probe_position(p_N_m: npt.ArrayLike, euler_rad: npt.ArrayLike, xbar_B_m: npt.ArrayLike) -> Vec:
    """Probe-tip position NED (3,): x + R xbar."""
    xbar = np.asarray(xbar_B_m, dtype=float)
    out: Vec = np.asarray(p_N_m, dtype=float) + rot_body_to_ned(euler_rad) @ xbar
    return out


def probe_velocity(
    v_N_m_s: npt.ArrayLike,
    euler_rad: npt.ArrayLike,
    omega_B_rad_s: npt.ArrayLike,
    xbar_B_m: npt.ArrayLike,
) -> Vec:
    """Probe-tip velocity NED (3,): xdot + R [omega]x xbar (paper eq. 7)."""
    xbar = np.asarray(xbar_B_m, dtype=float)
    w_x_xbar = cross3(omega_B_rad_s, xbar)
    out: Vec = np.asarray(v_N_m_s, dtype=float) + rot_body_to_ned(euler_rad) @ w_x_xbar
    return out


def probe_rotational_acceleration(
    euler_rad: npt.ArrayLike,
    omega_B_rad_s: npt.ArrayLike,
    omega_dot_B_rad_s2: npt.ArrayLike,
    xbar_B_m: npt.ArrayLike,
) -> Vec:
    """Rddot xbar (3,), NED m/s^2: the probe acceleration caused by attitude motion."""
    xbar = np.asarray(xbar_B_m, dtype=float)
    out: Vec = rot_ddot(euler_rad, omega_B_rad_s, omega_dot_B_rad_s2) @ xbar
    return out


def euler_rate_matrix(euler_rad: npt.ArrayLike) -> Mat:
    """W (3, 3) with eta_dot = W omega, eta = (phi, theta, psi), 3-2-1 (singular at 90 deg)."""
    e = np.asarray(euler_rad, dtype=float).reshape(3)
    phi, theta = float(e[0]), float(e[1])
    cf, sf = math.cos(phi), math.sin(phi)
    ct, tt = math.cos(theta), math.tan(theta)
    return np.array(
        [
            [1.0, sf * tt, cf * tt],
            [0.0, cf, -sf],
            [0.0, sf / ct, cf / ct],
        ]
    )


def euler_rate_matrix_dot(euler_rad: npt.ArrayLike, eta_dot: npt.ArrayLike) -> Mat:
    """dW/dt (3, 3) for Euler-angle rates ``eta_dot`` = (phidot, thetadot, psidot)."""
    e = np.asarray(euler_rad, dtype=float).reshape(3)
    ed = np.asarray(eta_dot, dtype=float).reshape(3)
    phi, theta = float(e[0]), float(e[1])
    fd, td = float(ed[0]), float(ed[1])
    cf, sf = math.cos(phi), math.sin(phi)
    ct, st, tt = math.cos(theta), math.sin(theta), math.tan(theta)
    sec2 = 1.0 / (ct * ct)
    # d/dphi and d/dtheta of each entry of W, times phidot and thetadot
    return np.array(
        [
            [0.0, cf * tt * fd + sf * sec2 * td, -sf * tt * fd + cf * sec2 * td],
            [0.0, -sf * fd, -cf * fd],
            [0.0, cf / ct * fd + sf * st * sec2 * td, -sf / ct * fd + cf * st * sec2 * td],
        ]
    )
