"""UH-60 empennage: all-moving stabilator on the GenHel schedule, swept fin, rotor-wake
downwash/sidewash and tail dynamic-pressure loss (docs/uh60.md §2.6, §3.4; J-GenHel
``stabSched.jl`` and ``GenHel.jl`` "HORIZONTAL TAIL" / "VERTICAL TAIL"; tables in
``genhel_tables.json`` "empennage" and "rotor_interference").

Local flow at a tail point (body axes, air-relative, m/s), as in the source:

    u_l = u sqrt(q_loss) + dvx_wake + (omega x r)_x
    v_l = (v - u sigma) [sqrt(q_loss) for the tail rotor only] + (omega x r)_y
    w_l = (w - u eps) sqrt(q_loss) + dvz_wake + (omega x r)_z

with the downwash eps(alpha_f) and sidewash sigma(psi_f = -beta_f) in rad, looked up on
the fuselage flow angles *without* interference. The stabilator uses the horizontal
q-loss (vs alpha_f) and the downwash, the fin the vertical q-loss (vs psi_f) and the
sidewash (not on u, w), the tail rotor both washes and the vertical q-loss.

Surface frame: rotation by incidence i (stabilator schedule; + trailing edge down) and
dihedral phi (0 stabilator, -90 deg fin): lift and drag from the +-90 deg tables.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.uh60.airframe_data import grid_cell, interp1, p_index, row_at

_BIAS, _MIN, _MAX = p_index("ST_BIAS"), p_index("ST_MIN"), p_index("ST_MAX")
_VG, _V0, _VSPAN = p_index("ST_VG"), p_index("ST_V0"), p_index("ST_VSPAN")
_C0, _CSPAN, _CG, _CB = p_index("ST_C0"), p_index("ST_CSPAN"), p_index("ST_CG"), p_index("ST_CB")
_C1, _C1S = p_index("ST_C1"), p_index("ST_C1SPAN")
_C2, _C2S = p_index("ST_C2"), p_index("ST_C2SPAN")
_QG, _AYG, _AY0, _AYS, _AYL = (p_index("ST_QG"), p_index("ST_AYG"), p_index("ST_AY0"),
                               p_index("ST_AYSPAN"), p_index("ST_AYLIM"))  # fmt: skip
_R2D = 180.0 / math.pi
N_OUT_SURF = 6


@njit(cache=True, inline="always")
def _clamp(x: float, lo: float, hi: float) -> float:
    return min(max(x, lo), hi)


@njit(cache=True, inline="always")
def stabilator_deg(
    coll_pct: float, veq_kt: float, ay_g: float, q_rad_s: float, P: np.ndarray
) -> float:
    """GenHel stabilator schedule (deg, + trailing edge down), in its source units:
    i = bias + CollSched + VSched + kq q[deg/s] + kay min(Veq - 30, 30) clamp(ay, +-0.13),
    clamped to the travel. Equivalent airspeed in kt, collective stick in %."""
    ay = _clamp(ay_g, -P[_AYL], P[_AYL])
    st_ay = P[_AYG] * min(veq_kt - P[_AY0], P[_AYS]) * ay
    st_q = P[_QG] * _R2D * q_rad_s
    vs = P[_VG] * _clamp(veq_kt - P[_V0], 0.0, P[_VSPAN])
    pr50 = _clamp(veq_kt - P[_C0], 0.0, P[_CSPAN])
    c1 = _clamp(P[_C1] - coll_pct, 0.0, P[_C1S])
    c2 = _clamp(P[_C2] - coll_pct, 0.0, P[_C2S])
    cs = -pr50 * (P[_CG] * (c1 + c2) + P[_CB])
    return _clamp(P[_BIAS] + cs + vs + st_q + st_ay, P[_MIN], P[_MAX])


@njit(cache=True)
def tail_flow(
    v_B: np.ndarray,
    w_B: np.ndarray,
    r: np.ndarray,
    alf_f: float,
    psi_f: float,
    dvx: float,
    dvz: float,
    which: int,
    qloss_h_alpha: np.ndarray,
    qloss_h: np.ndarray,
    qloss_v_psi: np.ndarray,
    qloss_v: np.ndarray,
    dw_alpha: np.ndarray,
    dw_eps: np.ndarray,
    sw_psi: np.ndarray,
    sw_sig: np.ndarray,
    out: np.ndarray,
) -> None:
    """Local flow ``out[0:3]`` at arm ``r`` for ``which`` = 0 stabilator, 1 fin,
    2 tail rotor (see the module docstring). ``v_B`` air-relative body velocity at the
    point before wash, ``w_B`` body rates, (dvx, dvz) wake increments."""
    qf_h, qf_v, eps, sig = tail_washes(alf_f, psi_f, qloss_h_alpha, qloss_h, qloss_v_psi,
                                       qloss_v, dw_alpha, dw_eps, sw_psi, sw_sig)  # fmt: skip
    qf = qf_h if which == 0 else qf_v
    out[0], out[1], out[2] = tail_flow_sc(v_B[0], v_B[1], v_B[2], w_B[0], w_B[1], w_B[2],
                                          r[0], r[1], r[2], qf, eps, sig, dvx, dvz,
                                          which)  # fmt: skip


@njit(cache=True, inline="always")
def tail_washes(
    alf_f: float,
    psi_f: float,
    qloss_h_alpha: np.ndarray,
    qloss_h: np.ndarray,
    qloss_v_psi: np.ndarray,
    qloss_v: np.ndarray,
    dw_alpha: np.ndarray,
    dw_eps: np.ndarray,
    sw_psi: np.ndarray,
    sw_sig: np.ndarray,
) -> tuple[float, float, float, float]:
    """(sqrt of the horizontal q-loss, sqrt of the vertical q-loss, downwash eps, sidewash
    sigma) on the fuselage flow angles, the lookups :func:`tail_flow` uses."""
    qf_h = math.sqrt(interp1(qloss_h_alpha, qloss_h, alf_f))
    qf_v = math.sqrt(interp1(qloss_v_psi, qloss_v, psi_f))
    eps = interp1(dw_alpha, dw_eps, alf_f)
    sig = interp1(sw_psi, sw_sig, psi_f)
    return qf_h, qf_v, eps, sig


@njit(cache=True, inline="always")
def tail_flow_sc(
    u: float,
    v: float,
    w: float,
    p: float,
    q: float,
    rr: float,
    rx: float,
    ry: float,
    rz: float,
    qf: float,
    eps: float,
    sig: float,
    dvx: float,
    dvz: float,
    which: int,
) -> tuple[float, float, float]:
    """:func:`tail_flow` on scalars, its lookups given (``qf`` the square root of the
    surface's q-loss, :func:`tail_washes`); returns the local flow (u, v, w)."""
    if which == 0:
        ul = u * qf + dvx
        vl = v
        wl = (w - u * eps) * qf + dvz
    elif which == 1:
        ul = u * qf + dvx
        vl = v - u * sig
        wl = w * qf + dvz
    else:
        ul = u * qf + dvx
        vl = (v - u * sig) * qf
        wl = (w - u * eps) * qf + dvz
    return ul + q * rz - rr * ry, vl - p * rz + rr * rx, wl + p * ry - q * rx


@njit(cache=True)
def surface_loads(
    v_l: np.ndarray,
    incidence: float,
    dihedral: float,
    area: float,
    emp_alpha: np.ndarray,
    emp_cl: np.ndarray,
    emp_cd: np.ndarray,
    row: int,
    rho: float,
    r: np.ndarray,
    out: np.ndarray,
) -> None:
    """Lift and drag of one tail surface (``row`` of the tables) for local flow ``v_l``
    (body axes); ``out``: 0-2 force (N, body), 3-5 moment about the CG (N m)."""
    res = surface_loads_sc(v_l[0], v_l[1], v_l[2], incidence, dihedral, area, emp_alpha,
                           emp_cl, emp_cd, row, rho, r[0], r[1], r[2])  # fmt: skip
    for i in range(6):
        out[i] = res[i]


@njit(cache=True, inline="always")
def surface_loads_sc(
    vlx: float,
    vly: float,
    vlz: float,
    incidence: float,
    dihedral: float,
    area: float,
    emp_alpha: np.ndarray,
    emp_cl: np.ndarray,
    emp_cd: np.ndarray,
    row: int,
    rho: float,
    rx: float,
    ry: float,
    rz: float,
) -> tuple[float, ...]:
    """:func:`surface_loads` on scalars (local flow, arm); returns (force, moment)."""
    ct, st = math.cos(incidence), math.sin(incidence)
    cf, sf = math.cos(dihedral), math.sin(dihedral)
    # T = [[ct, st sf, -st cf], [0, cf, sf], [st, -sf ct, cf ct]]
    ut = ct * vlx + st * sf * vly - st * cf * vlz
    vt = cf * vly + sf * vlz
    wt = st * vlx - sf * ct * vly + cf * ct * vlz
    v2 = ut * ut + vt * vt + wt * wt
    vtot = math.sqrt(v2)
    vxz = math.sqrt(ut * ut + wt * wt)
    if vtot < 1e-6 or vxz < 1e-6:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    qt = 0.5 * rho * v2
    alf = math.atan2(wt, ut)
    sa, ca = wt / vxz, ut / vxz
    sb, cb = vt / vtot, vxz / vtot
    i, t = grid_cell(emp_alpha, alf)  # one search for both tables (interp1_row's values)
    lift = qt * area * row_at(emp_cl, row, i, t)
    drag = qt * area * row_at(emp_cd, row, i, t)
    # Tw2t [-D, 0, -L]
    a = -cb * ca * drag + cb * sa * lift
    b = -sb * ca * drag + sb * sa * lift
    c = -sa * drag - ca * lift
    # T^T
    fx = ct * a + st * c
    fy = st * sf * a + cf * b - sf * ct * c
    fz = -st * cf * a + sf * b + cf * ct * c
    return fx, fy, fz, ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
