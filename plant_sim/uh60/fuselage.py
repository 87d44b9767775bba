"""UH-60 fuselage aerodynamics from the GenHel tables, with rotor-wake interference
(docs/uh60.md §2.5, §2.6, §3.4; J-GenHel ``GenHel.jl`` "ROTOR INTERFERENCE" and "FUSELAGE";
tables in ``genhel_tables.json`` "fuselage" and "rotor_interference", converted to SI
by ``airframe_data``).

Conventions of the source, kept: alpha = atan(w / |u|) of the local fuselage flow,
beta = atan(v / |V_xz|), the sideslip tables are indexed by psi = -beta; wind-axis
forces -q [CD, CY, CL] and moments q [CR, -CM, CN] are rotated to body axes; the moment
of the force about the CG is added.

Interference (``wake_interference``): the velocity increments at the fuselage and at
the tail are K * lambda0 * Omega R with K(chi, a1f) from the GenHel "EK" tables, where
chi = atan2(mu_x, |lambda0 - mu_z|) + a1f is the wake skew shifted by the longitudinal
flapping a1f (+ = disc tilted aft), both in shaft axes. Increments (body axes, m/s,
added to the air-relative velocity): fuselage (+kx_f, 0, -kz_f) lambda0 Omega R, tail
(+kx_t, 0, -kz_t) lambda0 Omega R (the flow at the fuselage gets a downward component
relative to the air, i.e. the body moves up relative to the wash).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.uh60.airframe_data import grid_cell, interp2_k4_sc, p_index, row_at

_FX = p_index("FUS_X")
N_OUT_FUS = 9


@njit(cache=True)
def wake_interference(
    mu_x: float,
    mu_z: float,
    lam0: float,
    a1f: float,
    v_tip: float,
    if_chi: np.ndarray,
    if_a1f: np.ndarray,
    if_k: np.ndarray,
    out: np.ndarray,
) -> None:
    """Fill ``out[0:4]`` = (dvx_fus, dvz_fus, dvx_tail, dvz_tail) in m/s."""
    out[0], out[1], out[2], out[3] = wake_interference_sc(mu_x, mu_z, lam0, a1f, v_tip, if_chi,
                                                          if_a1f, if_k)  # fmt: skip


@njit(cache=True, inline="always")
def wake_interference_sc(
    mu_x: float,
    mu_z: float,
    lam0: float,
    a1f: float,
    v_tip: float,
    if_chi: np.ndarray,
    if_a1f: np.ndarray,
    if_k: np.ndarray,
) -> tuple[float, float, float, float]:
    """:func:`wake_interference`, returning (dvx_fus, dvz_fus, dvx_tail, dvz_tail) (m/s)."""
    chi = math.atan2(mu_x, abs(lam0 - mu_z)) + a1f
    kx_f, kz_f, kx_t, kz_t = interp2_k4_sc(if_a1f, if_chi, if_k, a1f, chi)
    s = lam0 * v_tip
    return kx_f * s, -kz_f * s, kx_t * s, -kz_t * s


@njit(cache=True)
def fuselage_loads(
    v_B: np.ndarray,
    rho: float,
    P: np.ndarray,
    fus_alpha: np.ndarray,
    fus_beta: np.ndarray,
    fus_abs_beta: np.ndarray,
    fus_tab_alpha: np.ndarray,
    fus_tab_abs_beta: np.ndarray,
    fus_tab_beta: np.ndarray,
    out: np.ndarray,
) -> None:
    """Loads of the fuselage for local air-relative velocity ``v_B`` (m/s, body axes, at
    the fuselage reference, interference included). ``out``: 0-2 force (N, body),
    3-5 moment about the CG (N m), 6 alpha (rad), 7 beta (rad), 8 dynamic pressure (Pa)."""
    fo = fuselage_loads_sc(v_B[0], v_B[1], v_B[2], rho, P, fus_alpha, fus_beta, fus_abs_beta,
                           fus_tab_alpha, fus_tab_abs_beta, fus_tab_beta)  # fmt: skip
    for i in range(9):
        out[i] = fo[i]


@njit(cache=True, inline="always")
def fuselage_loads_sc(
    vx: float,
    vy: float,
    vz: float,
    rho: float,
    P: np.ndarray,
    fus_alpha: np.ndarray,
    fus_beta: np.ndarray,
    fus_abs_beta: np.ndarray,
    fus_tab_alpha: np.ndarray,
    fus_tab_abs_beta: np.ndarray,
    fus_tab_beta: np.ndarray,
) -> tuple[float, ...]:
    """:func:`fuselage_loads` on the velocity's components; returns ``out`` as a tuple."""
    avx = abs(vx)
    if avx < 1e-6:
        avx = 1e-6
    alf = math.atan(vz / avx)
    fv = vx * vx + vz * vz
    if fv < 1e-6:
        fv = 1e-6
    rv = 1.0 / math.sqrt(fv)
    ca = vx * rv
    sa = vz * rv
    bet = math.atan(vy * rv)
    sb = math.sin(bet)
    cb = math.cos(bet)
    psi = -bet
    q = 0.5 * rho * (vy * vy + fv)
    # one search per grid, shared by its table's rows (the values of interp1_row)
    ia, ta = grid_cell(fus_alpha, alf)
    ib, tb = grid_cell(fus_abs_beta, abs(psi))
    ip, tp = grid_cell(fus_beta, psi)
    cd = row_at(fus_tab_alpha, 0, ia, ta) + row_at(fus_tab_abs_beta, 0, ib, tb)
    cl = row_at(fus_tab_alpha, 1, ia, ta) + row_at(fus_tab_beta, 0, ip, tp)
    cm = row_at(fus_tab_alpha, 2, ia, ta) + row_at(fus_tab_abs_beta, 1, ib, tb)
    cy = row_at(fus_tab_beta, 1, ip, tp)
    cr = row_at(fus_tab_beta, 2, ip, tp)
    cn = row_at(fus_tab_beta, 3, ip, tp)
    # wind -> body: Tbw = [[ca cb, ca sb, -sa], [sb, -cb, 0], [sa cb, sa sb, ca]]
    a, b, c = -q * cd, -q * cy, -q * cl
    fx = ca * cb * a + ca * sb * b - sa * c
    fy = sb * a - cb * b
    fz = sa * cb * a + sa * sb * b + ca * c
    a, b, c = q * cr, -q * cm, q * cn
    mx = ca * cb * a + ca * sb * b - sa * c
    my = sb * a - cb * b
    mz = sa * cb * a + sa * sb * b + ca * c
    x, y, z = P[_FX], P[_FX + 1], P[_FX + 2]
    return (fx, fy, fz, mx + y * fz - z * fy, my + z * fx - x * fz, mz + x * fy - y * fx, alf,
            bet, q)  # fmt: skip
