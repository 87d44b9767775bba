"""Rigid-body 6-DoF equations of motion: flat earth, NED, Euler angles 3-2-1, body axes FRD,
full Ixz coupling (docs/uh60.md §3.5; the Gamma = Ixx Izz - Ixz^2 form of J-GenHel ``eqnmot.jl``,
Stevens & Lewis, *Aircraft Control and Simulation*, eqs. 1.7-18 to 1.7-25).

State (first 12 entries of the plant's x, ``plant_sim.uh60.states``):

====  =========  ===========================================
0-2   u v w      CG velocity relative to earth, body axes (m/s)
3-5   p q r      body rates (rad/s)
6-8   phi theta psi  Euler angles (rad)
9-11  X Y Z      NED position (m)
====  =========  ===========================================

Forces ``F_B`` (N) and moments ``M_B`` (N m, about the CG) are the external loads in body
axes *without* gravity, which is added here (g = 9.80665 m/s^2, flat earth).
Ixz is the product ``integral x z dm`` (positive for a nose-down principal axis), so the
inertia tensor is [[Ixx, 0, -Ixz], [0, Iyy, 0], [-Ixz, 0, Izz]].

Rotations: this module holds the plant's rotation forms (docs/frames.md, "Rotations"), one
expansion of C_NB (:func:`dcm_sc`, from the angles' sines and cosines) and the forms built on
it: :func:`c_body_to_ned` (a new matrix), :func:`c_body_to_ned_into` (into the caller's, the
plant's kernels), :func:`ned_to_body`, :func:`body_to_ned` and the inverse
:func:`euler_from_dcm`. tests/test_kinematics.py checks them against an independent
reference rotation.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

G0 = 9.80665


@njit(cache=True)
def c_body_to_ned(phi: float, theta: float, psi: float) -> np.ndarray:
    """Direction-cosine matrix C_NB: v_N = C_NB @ v_B (3-2-1 Euler angles)."""
    c = np.empty((3, 3))
    (c[0, 0], c[0, 1], c[0, 2], c[1, 0], c[1, 1], c[1, 2], c[2, 0], c[2, 1],
     c[2, 2]) = dcm_sc(math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                       math.sin(psi), math.cos(psi))  # fmt: skip
    return c


@njit(cache=True)
def c_body_to_ned_into(phi: float, theta: float, psi: float, c: np.ndarray) -> None:
    """C_NB (v_N = C_NB v_B, 3-2-1 Euler angles) into ``c`` (3, 3), without allocating."""
    (c[0, 0], c[0, 1], c[0, 2], c[1, 0], c[1, 1], c[1, 2], c[2, 0], c[2, 1],
     c[2, 2]) = dcm_sc(math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                       math.sin(psi), math.cos(psi))  # fmt: skip


@njit(cache=True, inline="always")
def dcm_sc(sf: float, cf: float, st: float, ct: float, sp: float, cp: float) -> tuple[float, ...]:
    """C_NB's entries c00, c01, ..., c22 (row by row) from the sines and cosines of
    phi, theta, psi."""
    return (ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp,
            ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp,
            -st, sf * ct, cf * ct)  # fmt: skip


@njit(cache=True)
def ned_to_body(v_N: np.ndarray, phi: float, theta: float, psi: float) -> np.ndarray:
    """v_B = C_NB^T v_N."""
    c = c_body_to_ned(phi, theta, psi)
    out = np.empty(3)
    for i in range(3):
        out[i] = c[0, i] * v_N[0] + c[1, i] * v_N[1] + c[2, i] * v_N[2]
    return out


@njit(cache=True)
def body_to_ned(v_B: np.ndarray, phi: float, theta: float, psi: float) -> np.ndarray:
    """v_N = C_NB v_B."""
    c = c_body_to_ned(phi, theta, psi)
    out = np.empty(3)
    for i in range(3):
        out[i] = c[i, 0] * v_B[0] + c[i, 1] * v_B[1] + c[i, 2] * v_B[2]
    return out


@njit(cache=True)
def euler_from_dcm(c: np.ndarray) -> tuple[float, float, float]:
    """(phi, theta, psi) of C_NB (theta in [-pi/2, pi/2], psi in (-pi, pi])."""
    theta = -math.asin(min(1.0, max(-1.0, c[2, 0])))
    phi = math.atan2(c[2, 1], c[2, 2])
    psi = math.atan2(c[1, 0], c[0, 0])
    return phi, theta, psi


@njit(cache=True)
def rigid_body_deriv(
    x: np.ndarray,
    F_B: np.ndarray,
    M_B: np.ndarray,
    mass: float,
    ixx: float,
    iyy: float,
    izz: float,
    ixz: float,
    xdot: np.ndarray,
) -> None:
    """Fill ``xdot[0:12]`` from state ``x[0:12]``, loads (no gravity) and mass properties."""
    phi, theta, psi = x[6], x[7], x[8]
    rigid_body_deriv_sc(x, F_B[0], F_B[1], F_B[2], M_B[0], M_B[1], M_B[2], mass, ixx, iyy,
                        izz, ixz, math.sin(phi), math.cos(phi), math.sin(theta),
                        math.cos(theta), math.sin(psi), math.cos(psi), xdot)  # fmt: skip


@njit(cache=True, inline="always")
def rigid_body_deriv_sc(
    x: np.ndarray,
    Fx: float,
    Fy: float,
    Fz: float,
    L: float,
    M: float,
    N: float,
    mass: float,
    ixx: float,
    iyy: float,
    izz: float,
    ixz: float,
    sf: float,
    cf: float,
    st: float,
    ct: float,
    sp: float,
    cp: float,
    xdot: np.ndarray,
) -> None:
    """``rigid_body_deriv`` on scalar loads, with the sines and cosines of the Euler angles
    of ``x`` given (``sf`` = sin(phi), ...)."""
    u, v, w = x[0], x[1], x[2]
    p, q, r = x[3], x[4], x[5]
    xdot[0] = Fx / mass - G0 * st - q * w + r * v
    xdot[1] = Fy / mass + G0 * ct * sf - r * u + p * w
    xdot[2] = Fz / mass + G0 * ct * cf - p * v + q * u
    gam = ixx * izz - ixz * ixz
    xdot[3] = (izz * L + ixz * N + ixz * (ixx - iyy + izz) * p * q
               - (izz * izz - iyy * izz + ixz * ixz) * q * r) / gam  # fmt: skip
    xdot[4] = (M + (izz - ixx) * p * r - ixz * (p * p - r * r)) / iyy
    xdot[5] = (ixx * N + ixz * L - ixz * (ixx - iyy + izz) * q * r
               + (ixx * ixx - ixx * iyy + ixz * ixz) * p * q) / gam  # fmt: skip
    tt = st / ct
    xdot[6] = p + (q * sf + r * cf) * tt
    xdot[7] = q * cf - r * sf
    xdot[8] = (q * sf + r * cf) / ct
    xdot[9] = u * ct * cp + v * (sf * st * cp - cf * sp) + w * (cf * st * cp + sf * sp)
    xdot[10] = u * ct * sp + v * (sf * st * sp + cf * cp) + w * (cf * st * sp - sf * cp)
    xdot[11] = -u * st + v * sf * ct + w * cf * ct
