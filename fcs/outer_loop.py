"""Outer loop: position/closure PD with acceleration feed-forward, inverted to attitude.

References: the paper (Jayarathne, Paternain, Mishra), eqs. 2-5 and 7-8.

Both laws command the CG acceleration (NED, m/s^2)

    xddot_c = xddot* + K_D edot + K_P e                                   (eqs. 3, 8)

and differ only in the error they feed back:

* standard (eq. 3):  e = (x* - x_D*) - (x - x_D), the CG's closure with the drogue;
* probe-aware (eq. 8): e = (x_P* - x_D*) - (x_P - x_D), the probe tip's closure, with
  x_P = x + R xbar and xdot_P = xdot + Rdot xbar (eq. 7; ``fcs.probe``).

The horizontal components are turned into attitude commands by inverting the outer-loop
model (eq. 2)  Xddot = -g (tan(Th) cos psi + tan(Ph)/cos(Th) sin psi),
Yddot = -g (tan(Th) sin psi - tan(Ph)/cos(Th) cos psi),  Th = theta - theta_bar,
Ph = phi - phi_bar. Rotating into heading axes, a_fwd = Xddot cos psi + Yddot sin psi =
-g tan Th and a_lat = -Xddot sin psi + Yddot cos psi = g tan Ph / cos Th, so exactly

    theta_c = -atan(a_fwd / g) + theta_bar
    phi_c   =  atan(a_lat / sqrt(g^2 + a_fwd^2)) + phi_bar                  (eq. 4)

(The paper prints the square root with ``Xddot sin psi + Yddot cos psi``; the exact inverse
of its eq. 2 has a_fwd there, as above. The two agree to second order near psi = 0.)
Zddot_c goes to the inner loop's vertical channel unchanged; psidot_c = psidot* (eq. 5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

Vec = npt.NDArray[np.float64]
Vec3 = tuple[float, float, float]

G_M_S2 = 9.80665  # standard gravity (ISO 80000-3); the plant's ISA uses the same value


@dataclass(frozen=True, slots=True)
class OuterCommand:
    """What the outer loop sends to the inner loop (rad, m/s^2, rad/s) and what it used."""

    phi_c_rad: float
    theta_c_rad: float
    zddot_c_m_s2: float
    psidot_c_rad_s: float
    a_c_N_m_s2: tuple[float, float, float]  # commanded CG acceleration, after limits


def commanded_acceleration(
    a_ref_N_m_s2: npt.ArrayLike,
    e_m: npt.ArrayLike,
    e_dot_m_s: npt.ArrayLike,
    kp: npt.ArrayLike,
    kd: npt.ArrayLike,
) -> Vec:
    """xddot_c = xddot* + K_D edot + K_P e (eqs. 3, 8); kp, kd the diagonals (3,)."""
    out: Vec = (
        np.asarray(a_ref_N_m_s2, dtype=float)
        + np.asarray(kd, dtype=float) * np.asarray(e_dot_m_s, dtype=float)
        + np.asarray(kp, dtype=float) * np.asarray(e_m, dtype=float)
    )
    return out


def closure_error(
    c_ref_N_m: npt.ArrayLike,
    c_ref_dot_N_m_s: npt.ArrayLike,
    p_N_m: npt.ArrayLike,
    v_N_m_s: npt.ArrayLike,
    p_D_N_m: npt.ArrayLike,
    v_D_N_m_s: npt.ArrayLike,
) -> tuple[Vec, Vec]:
    """(e, edot): desired closure minus actual closure (eq. 10) and its rate.

    ``p``/``v`` are the controlled point (CG for eq. 3, probe tip for eq. 8); ``c_ref`` is the
    desired closure of that point with the planned drogue, x* - x_D* (or x_P* - x_D*).
    """
    e = np.asarray(c_ref_N_m, dtype=float) - (
        np.asarray(p_N_m, dtype=float) - np.asarray(p_D_N_m, dtype=float)
    )
    e_dot = np.asarray(c_ref_dot_N_m_s, dtype=float) - (
        np.asarray(v_N_m_s, dtype=float) - np.asarray(v_D_N_m_s, dtype=float)
    )
    return e, e_dot


def closure_error_t(
    c: tuple[float, float, float],
    c_dot: tuple[float, float, float],
    p: tuple[float, float, float],
    v: tuple[float, float, float],
    p_D: tuple[float, float, float],
    v_D: tuple[float, float, float],
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """:func:`closure_error` on tuples of floats, the FCS step's form (the same operations in
    the same order: equal to the bit, tested)."""
    e = (c[0] - (p[0] - p_D[0]), c[1] - (p[1] - p_D[1]), c[2] - (p[2] - p_D[2]))
    e_dot = (
        c_dot[0] - (v[0] - v_D[0]),
        c_dot[1] - (v[1] - v_D[1]),
        c_dot[2] - (v[2] - v_D[2]),
    )
    return e, e_dot


def attitude_from_acceleration(
    ax_N_m_s2: float,
    ay_N_m_s2: float,
    psi_rad: float,
    theta_bar_rad: float = 0.0,
    phi_bar_rad: float = 0.0,
    g: float = G_M_S2,
) -> tuple[float, float]:
    """(theta_c, phi_c) realising horizontal NED acceleration (ax, ay) per eq. 2 (eq. 4)."""
    c, s = math.cos(psi_rad), math.sin(psi_rad)
    a_fwd = ax_N_m_s2 * c + ay_N_m_s2 * s
    a_lat = -ax_N_m_s2 * s + ay_N_m_s2 * c
    theta_c = -math.atan(a_fwd / g) + theta_bar_rad
    phi_c = math.atan(a_lat / math.sqrt(g * g + a_fwd * a_fwd)) + phi_bar_rad
    return theta_c, phi_c


def acceleration_from_attitude(
    theta_rad: float,
    phi_rad: float,
    psi_rad: float,
    theta_bar_rad: float = 0.0,
    phi_bar_rad: float = 0.0,
    g: float = G_M_S2,
) -> tuple[float, float]:
    """The outer-loop model (eq. 2): horizontal NED acceleration (Xddot, Yddot)."""
    th = theta_rad - theta_bar_rad
    ph = phi_rad - phi_bar_rad
    t_th = math.tan(th)
    t_ph = math.tan(ph) / math.cos(th)
    c, s = math.cos(psi_rad), math.sin(psi_rad)
    return -g * (t_th * c + t_ph * s), -g * (t_th * s - t_ph * c)


def outer_command(
    a_ref_N_m_s2: npt.ArrayLike,
    e_m: npt.ArrayLike,
    e_dot_m_s: npt.ArrayLike,
    kp: npt.ArrayLike,
    kd: npt.ArrayLike,
    psi_c_rad: float,
    psidot_ref_rad_s: float,
    theta_bar_rad: float,
    phi_bar_rad: float,
    max_tilt_rad: float = math.radians(20.0),
    max_zddot_m_s2: float = 5.0,
    g: float = G_M_S2,
) -> OuterCommand:
    """The whole outer loop for one step: eqs. 3/8 -> 4, with authority limits.

    The horizontal acceleration is limited to what a tilt of ``max_tilt_rad`` realises
    (g tan(max_tilt)) by scaling the vector, so its direction is kept; Zddot_c is clipped
    to +-max_zddot. Within the limits the result is eq. 4 exactly.
    """
    return outer_command_xyz(
        _xyz(a_ref_N_m_s2), _xyz(e_m), _xyz(e_dot_m_s), _xyz(kp), _xyz(kd), float(psi_c_rad),
        float(psidot_ref_rad_s), theta_bar_rad, phi_bar_rad, max_tilt_rad, max_zddot_m_s2, g,
    )  # fmt: skip


def outer_command_xyz(
    a_ref: Vec3,
    e: Vec3,
    e_dot: Vec3,
    kp: Vec3,
    kd: Vec3,
    psi_c_rad: float,
    psidot_ref_rad_s: float,
    theta_bar_rad: float,
    phi_bar_rad: float,
    max_tilt_rad: float,
    max_zddot_m_s2: float,
    g: float = G_M_S2,
) -> OuterCommand:
    """:func:`outer_command` on tuples of floats (the FCS step's form, no conversions).

    Eqs. 3/8 in scalars: commanded_acceleration's elementwise sum, the same numbers."""
    a0 = a_ref[0] + kd[0] * e_dot[0] + kp[0] * e[0]
    a1 = a_ref[1] + kd[1] * e_dot[1] + kp[1] * e[1]
    a2 = a_ref[2] + kd[2] * e_dot[2] + kp[2] * e[2]
    a_h_max = g * math.tan(max_tilt_rad)
    a_h = math.hypot(a0, a1)
    if a_h > a_h_max:
        k = a_h_max / a_h
        a0 *= k
        a1 *= k
    a2 = min(max(a2, -max_zddot_m_s2), max_zddot_m_s2)
    theta_c, phi_c = attitude_from_acceleration(a0, a1, psi_c_rad, theta_bar_rad, phi_bar_rad, g)
    return OuterCommand(phi_c, theta_c, a2, psidot_ref_rad_s, (a0, a1, a2))


def _xyz(v: Any) -> tuple[float, float, float]:
    """The three components of a 3-vector (tuple, list or array (3,)) as floats."""
    a, b, c = v
    return float(a), float(b), float(c)
