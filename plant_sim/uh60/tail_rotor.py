"""UH-60 tail rotor: Bailey-type closed-form thrust and torque with cant, delta3, tip loss,
fin blockage and one dynamic-inflow state (docs/uh60.md §2.4, §3.3; GenHel as ported in
J-GenHel ``GenHel.jl``; Bailey, NACA Report 716, 1941, for the coefficients).

Frames: the tail-rotor frame T is the body frame rotated about x by (90 deg - cant), so
that the thrust acts along -z_T = (0, cos(cant), -sin(cant)) in body axes: to the right
and up. Velocities are normalised by Omega_TR R_TR.

State: ``lam`` = induced inflow (normalised, + along the thrust's wake, i.e. +z_T).
Blade pitch (rad): theta = theta_cmd + bias - T * coning_per_thrust * tan(delta3), solved
in closed form with the thrust, which is linear in theta. The steady induced inflow (for
the inflow lag) comes from Newton iterations on the momentum/blade-element balance
2 lam V = G (mu_z - lam) B31 + ...; the lag is lam_dot = (lam_ss - lam) / tau with
tau = (4 / (3 pi)) / (Omega_TR V_T).

``tail_rotor(v_T_B, omega_B, theta_cmd, lam, omega_tr, v_blk, rho, P, out)``: ``v_T_B`` is
the local air-relative velocity at the hub in body axes (interference, q-loss and wash
already applied by the caller, ``omega x r`` included), ``v_blk`` the speed (m/s) used for
the blockage blend. ``out`` (>= 10): 0-2 force (N, body), 3-5 moment about the CG (N m,
body), 6 shaft torque Q_TR (N m), 7 thrust T (N), 8 lam_dot (1/s), 9 effective pitch (rad).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.uh60.airframe_data import p_index

_X, _R, _NB, _C = p_index("TR_X"), p_index("TR_R"), p_index("TR_NB"), p_index("TR_CHORD")
_CANT, _TW = p_index("TR_CANT"), p_index("TR_TWIST")
_TD3, _A0 = p_index("TR_TAND3"), p_index("TR_A0")
_B, _D0, _D1, _D2 = p_index("TR_B"), p_index("TR_D0"), p_index("TR_D1"), p_index("TR_D2")
_IB, _BIAS, _CON = p_index("TR_IB"), p_index("TR_BIAS"), p_index("TR_CONING")
_BLK0, _BLKV, _CD = p_index("TR_BLK0"), p_index("TR_BLK_V"), p_index("TR_CD")

N_OUT_TR = 10


@njit(cache=True, inline="always")
def blockage(v: float, blk0: float, v_blk: float) -> float:
    """Fin blockage factor: blk0 at rest, rising quadratically to 1 at v_blk and above."""
    if v >= v_blk:
        return 1.0
    return (1.0 - blk0) * (v / v_blk) ** 2 + blk0


@njit(cache=True)
def tail_rotor(
    v_T_B: np.ndarray,
    theta_cmd: float,
    lam: float,
    omega_tr: float,
    v_blk: float,
    rho: float,
    P: np.ndarray,
    out: np.ndarray,
) -> None:
    (out[0], out[1], out[2], out[3], out[4], out[5], out[6], out[7], out[8],
     out[9]) = tail_rotor_sc(v_T_B[0], v_T_B[1], v_T_B[2], theta_cmd, lam, omega_tr, v_blk, rho,
                             P)  # fmt: skip


@njit(cache=True, inline="always")
def tail_rotor_sc(
    vx: float,
    vy: float,
    vz: float,
    theta_cmd: float,
    lam: float,
    omega_tr: float,
    v_blk: float,
    rho: float,
    P: np.ndarray,
) -> tuple[float, ...]:
    """:func:`tail_rotor` on the components of ``v_T_B``; returns ``out[0:10]``."""
    R = P[_R]
    nb = P[_NB]
    c = P[_C]
    a0 = P[_A0]
    B = P[_B]
    tw = P[_TW]
    # body -> tail-rotor frame (rotation about x by gam = 90 deg - cant)
    gam = 0.5 * math.pi - P[_CANT]
    cg, sg = math.cos(gam), math.sin(gam)
    ut = vx
    vt = cg * vy + sg * vz
    wt = -sg * vy + cg * vz
    vtip = omega_tr * R
    mux = ut / vtip
    muy = vt / vtip
    muz = wt / vtip
    mu2 = mux * mux + muy * muy
    # Bailey coefficients (tip loss B), thrust
    S1 = 0.5 * B
    S2 = S1 * B
    S3 = S2 * S2
    S4 = 0.5 * S2
    S5 = B**3 / 3.0
    bt31 = S2 + 0.25 * mu2
    bt32 = S5 + S1 * mu2
    bt33 = S3 + S4 * mu2
    gtr = a0 * nb * c / (2.0 * math.pi * R)
    s7 = math.pi * (omega_tr * R * R) ** 2
    blk = blockage(v_blk, P[_BLK0], P[_BLKV])
    kk = P[_CON] * P[_TD3] * rho * s7 * blk  # rad of pitch per unit CT
    th_c = theta_cmd + P[_BIAS]
    # thrust with the current inflow state, pitch solved with the delta3 feedback
    lam_net = muz - lam
    th = (th_c - kk * gtr * (lam_net * bt31 + tw * bt33)) / (1.0 + kk * gtr * bt32)
    ct = gtr * (lam_net * bt31 + th * bt32 + tw * bt33)
    T = ct * rho * s7 * blk
    # steady induced inflow: f(l) = 2 l V (1 + kk G B32) - G((muz - l) B31 + th_c B32 + tw B33)
    ls = lam
    if ls < 1e-4:
        ls = 1e-4
    kf = 1.0 + kk * gtr * bt32
    for _ in range(8):
        d = muz - ls
        V = math.sqrt(mu2 + d * d)
        if V < 1e-6:
            V = 1e-6
        f = 2.0 * ls * V * kf - gtr * (d * bt31 + th_c * bt32 + tw * bt33)
        df = 2.0 * kf * (V + ls * (ls - muz) / V) + gtr * bt31
        step = f / df
        ls -= step
        if abs(step) < 1e-10:
            break
    vt_ss = math.sqrt(mu2 + (muz - ls) ** 2)
    if vt_ss < 1e-4:
        vt_ss = 1e-4
    tau = (4.0 / (3.0 * math.pi)) / (omega_tr * vt_ss)
    lam_dot = (ls - lam) / tau
    # torque (Bailey), with the current inflow
    gam_l = rho * a0 * c * R**4 / P[_IB]
    g2 = gam_l * gam_l
    B2 = B * B
    B3 = B * B2
    B4 = B2 * B2
    B5 = B2 * B3
    B6 = B3 * B3
    B7 = B3 * B4
    B8 = B4 * B4
    B9 = B4 * B5
    B10 = B5 * B5
    B11 = B5 * B6
    B12 = B6 * B6
    S10 = B2 / 1296.0
    S11 = (8.0 / 3.0) * B
    S12 = B9 / 864.0
    S13 = 2.0 * B2
    S14 = B10 / 1080.0
    S15 = (8.0 / 9.0) * B2
    S16 = B10 / 2304.0
    S17 = (4.0 / 3.0) * B3
    S18 = B11 / 1440.0
    S19 = B4 / 2.0
    S20 = B12 / 3600.0
    S25 = -0.25 + 1.0 / B2 + 0.5 / B4
    S26 = B4 / 162.0 - B5 / 81.0 + B6 / 144.0
    S27 = (4.0 / 3.0) / B * (1.0 + 1.0 / B2)
    S28 = B5 / 108.0 - B6 / 54.0 + B7 / 96.0
    S29 = 1.0 + 1.0 / B2
    S30 = (B6 / 135.0) * (1.0 - 2.0 * B) + B8 / 120.0
    S31 = 0.25 + (8.0 / 9.0) / B2
    S32 = B6 / 288.0 - B7 / 144.0 + B8 / 256.0
    S33 = 1.0 / 3.0 + (4.0 / 3.0) / B
    S34 = B7 / 180.0 - B8 / 90.0 + B9 / 160.0
    S35 = B8 / 450.0 - B9 / 225.0 + B10 / 400.0
    bt41 = S2 + (1.25 + S10 * g2) * mu2
    bt42 = S5 + (S11 + S12 * g2) * mu2
    bt43 = S3 + (S13 + S14 * g2) * mu2
    bt44 = (S15 + S16 * g2) * mu2
    bt45 = (S17 + S18 * g2) * mu2
    bt46 = (S19 + S20 * g2) * mu2
    bt51 = 0.25 * (1.0 + mu2)
    bt52 = 1.0 / 3.0
    bt53 = bt51
    bt54 = 0.2 + mu2 / 6.0
    bt55 = 0.5 + (S25 + S26 * g2) * mu2
    bt56 = 2.0 / 3.0 + (S27 + S28 * g2) * mu2
    bt57 = 0.5 + (S29 + S30 * g2) * mu2
    bt58 = 0.25 + (S31 + S32 * g2) * mu2
    bt59 = 0.4 + (S33 + S34 * g2) * mu2
    bt510 = 1.0 / 6.0 + (0.625 + S35 * g2) * mu2
    d0, d1, d2 = P[_D0], P[_D1], P[_D2]
    sig = nb * c / (math.pi * R)
    L = lam_net
    cq = (((d2 * bt55 - a0 * bt41) * L * L
           + (d2 * bt56 - a0 * bt42) * th * L
           + (d2 * bt57 - a0 * bt43) * tw * L
           + (d2 * bt58 - a0 * bt44) * th * th
           + (d2 * bt59 - a0 * bt45) * tw * th
           + (d2 * bt510 - a0 * bt46) * tw * tw
           + d0 * bt51 + d1 * (bt52 * L + bt53 * th + bt54 * tw)) * 0.5 * sig)  # fmt: skip
    Q = cq * rho * s7 * R
    D = 0.5 * P[_CD] * rho * ut * ut
    # loads in body axes: T^T [-D, 0, -T] and T^T [0, 0, -Q]
    fx = -D
    fy = -sg * (-T)
    fz = cg * (-T)
    mlx = 0.0
    mly = -sg * (-Q)
    mlz = cg * (-Q)
    x, y, z = P[_X], P[_X + 1], P[_X + 2]
    return (fx, fy, fz, y * fz - z * fy + mlx, z * fx - x * fz + mly, x * fy - y * fx + mlz, Q,
            T, lam_dot, th)  # fmt: skip
