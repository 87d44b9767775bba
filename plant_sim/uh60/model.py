"""The UH-60 plant, wired in one place: ``uh60_deriv`` (numba) and ``UH60Model`` (Python).

Order of evaluation inside :func:`uh60_deriv` (each block returns loads or derivatives;
only the integrator advances the state):

1. atmosphere: ``rho``, ``a_sound`` are inputs (ISA at the caller's altitude,
   ``plant_sim.atmosphere.isa``);
2. wind: the air velocity (NED) at the hub, the fuselage reference and the tail
   (rows ``states.WIND_HUB/FUS/TAIL`` of ``wind_N``) rotated to body axes;
3. controls: stick % -> blade angles (``controls.blade_angles``);
4. main rotor: body -> shaft axes (3 deg forward tilt), hub velocity relative to the air
   (v + omega x r_hub - wind), hub specific force (inertial acceleration minus gravity),
   ``main_rotor.main_rotor_kernel``; its loads are transferred back to body axes and to the
   CG; wake skew and a1f feed the interference;
5. tail rotor: local flow with the fuselage wake increment, sidewash, downwash and
   vertical q-loss, ``tail_rotor.tail_rotor``;
6. engine: rotor-speed, governor and engine-torque derivatives from the main-rotor and
   (geared) tail-rotor torques, ``engine.engine_deriv``;
7. fuselage: tables with the rotor-wake increment, ``fuselage.fuselage_loads``; the local
   flow includes omega x r at the fuselage reference (J-GenHel omits it: a small extra
   rate damping, zero in trim);
8. empennage: scheduled stabilator and fin with washes and q-loss, ``empennage``; the
   schedule's lateral-acceleration term uses the lateral specific force at the CG from
   ``xdot_prev`` (dv/dt + r u - p w)/g - cos(theta) sin(phi) (J-GenHel reads du/dt there);
9. rigid body: sum of loads, 6-DoF derivatives, ``rigid_body.rigid_body_deriv``.

Acceleration-dependent loads (J-GenHel style): the rotor's inertial hub loads and flap
equations need the airframe's linear and angular accelerations and dOmega/dt, which are
part of the derivative being computed. They are taken from ``xdot_prev`` (28,), a
state derivative supplied by the caller: entries 0-5 (du..dr), 1 (dv, for the stabilator's
lateral-acceleration term) and 24 (dOmega). The integrator passes the previous stage's
derivative (:mod:`plant_sim.integrator`); trim passes the target derivative (zero); the
linearizer perturbs ``xdot_prev`` to build the implicit mass matrix
M = I - d f / d xdot_prev, so that A = M^-1 F and B = M^-1 G (docs/uh60.md §1, "Linearise").

State and input layout: ``plant_sim.uh60.states`` (28 entries, index 27 = blade-1 azimuth,
d psi/dt = Omega). Inputs u (5,) in percent (lat, lon, col, ped, throttle).

The rigid body carries the airframe mass without the blades, about the blade-less CG, since
the rotor kernel applies the blades' inertial and gravity shears at the hub
(``airframe_data.pack_airframe``); position X, Y, Z is that point.

``diag_out`` (``N_DIAG``), SI:

== ============ =====================================================================
0  D_POWER      power required, (Q_MR + gear Q_TR) Omega (W)
1  D_POWER_MR   main-rotor aerodynamic power Q_MR Omega (W)
2  D_POWER_TR   tail-rotor power Q_TR Omega_TR (W)
3  D_STAB       stabilator incidence (rad, + trailing edge down)
4  D_THETA0     collective theta0 (rad, root; before twist)
5  D_THETA1C    lateral cyclic theta1c (rad, before the swashplate phase)
6  D_THETA1S    longitudinal cyclic theta1s (rad)
7  D_THETA_TR   tail-rotor collective command (rad, before bias and delta3)
8  D_THETA_TR_EFF  tail-rotor effective pitch (rad, bias and delta3 included)
9  D_CT         main-rotor aerodynamic CT
10 D_THRUST     main-rotor aerodynamic thrust (N)
11 D_THRUST_TR  tail-rotor thrust (N)
12 D_Q_MR       main-rotor aerodynamic torque (N m)
13 D_Q_TR       tail-rotor torque (N m, at the tail-rotor shaft)
14 D_CHI        wake skew chi (rad, kernel)
15 D_MU         advance ratio mu
16 D_A1F        longitudinal flapping a1f (rad, + aft)
17 D_VEQ        equivalent airspeed at the fuselage (m/s)
18 D_ALPHA_F    fuselage angle of attack (rad, without interference)
19 D_BETA_F     fuselage sideslip (rad, without interference)
20 D_AY_G       lateral specific force at the CG (g), from xdot_prev
21 D_P_ENGINE   engine power Q_e Omega (W)
22 D_FUEL       fuel flow delivered (kg/s)
23 D_LAMBDA0    lambda0 (copy of the state)
== ============ =====================================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from plant_sim.atmosphere import isa
from plant_sim.uh60 import states as S
from plant_sim.uh60.airframe_data import (
    AF_CTRL_BIAS,
    AF_CTRL_K,
    AF_CTRL_MIX,
    AF_CTRL_SWASH,
    AF_DW_ALPHA,
    AF_DW_EPS,
    AF_EMP_ALPHA,
    AF_EMP_AREA,
    AF_EMP_CD,
    AF_EMP_CL,
    AF_EMP_DIHEDRAL,
    AF_FUS_ABS_BETA,
    AF_FUS_ALPHA,
    AF_FUS_BETA,
    AF_FUS_TAB_ABS_BETA,
    AF_FUS_TAB_ALPHA,
    AF_FUS_TAB_BETA,
    AF_IF_A1F,
    AF_IF_CHI,
    AF_IF_K,
    AF_P,
    AF_QLOSS_H,
    AF_QLOSS_H_ALPHA,
    AF_QLOSS_V,
    AF_QLOSS_V_PSI,
    AF_SW_PSI,
    AF_SW_SIG,
    P_IXX,
    P_IXZ,
    P_IYY,
    P_IZZ,
    P_MASS,
    P_SHAFT_TILT,
    Airframe,
    load_airframe,
    p_index,
    pack_airframe,
)
from plant_sim.uh60.controls import blade_angles_s
from plant_sim.uh60.empennage import stabilator_deg, surface_loads_sc, tail_flow_sc, tail_washes
from plant_sim.uh60.engine import engine_deriv_sc
from plant_sim.uh60.fuselage import fuselage_loads_sc, wake_interference_sc
from plant_sim.uh60.main_rotor import main_rotor_loads
from plant_sim.uh60.pba import PBAParams
from plant_sim.uh60.rigid_body import G0, dcm_sc, rigid_body_deriv_sc
from plant_sim.uh60.rotor_data import G_R, RotorData, load_rotor
from plant_sim.uh60.tail_rotor import tail_rotor_sc

(D_POWER, D_POWER_MR, D_POWER_TR, D_STAB, D_THETA0, D_THETA1C, D_THETA1S, D_THETA_TR,
 D_THETA_TR_EFF, D_CT, D_THRUST, D_THRUST_TR, D_Q_MR, D_Q_TR, D_CHI, D_MU, D_A1F, D_VEQ,
 D_ALPHA_F, D_BETA_F, D_AY_G, D_P_ENGINE, D_FUEL, D_LAMBDA0) = range(24)  # fmt: skip
N_DIAG = 24
DIAG_NAMES = (
    "power_W", "power_mr_W", "power_tr_W", "stab_rad", "theta0_rad", "theta1c_rad",
    "theta1s_rad", "theta_tr_rad", "theta_tr_eff_rad", "ct", "thrust_N", "thrust_tr_N",
    "q_mr_Nm", "q_tr_Nm", "chi_rad", "mu", "a1f_rad", "veq_m_s", "alpha_f_rad", "beta_f_rad",
    "ay_g", "p_engine_W", "fuel_kg_s", "lambda0",
)  # fmt: skip

_HUB = p_index("HUB_X")
_FUS = p_index("FUS_X")
_TR = p_index("TR_X")
_HT = p_index("HT_X")
_VT = p_index("VT_X")
_GEAR = p_index("TR_GEAR")
_RHO_SL = p_index("RHO_SL")
_KT = 1852.0 / 3600.0


@njit(cache=True, inline="always")
def _cross(
    a0: float, a1: float, a2: float, b0: float, b1: float, b2: float
) -> tuple[float, float, float]:
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, inline="always")
def _ned_to_body(c00: float, c01: float, c02: float, c10: float, c11: float, c12: float,
                 c20: float, c21: float, c22: float, w_N: np.ndarray,
                 k: int) -> tuple[float, float, float]:  # fmt: skip
    """C_NB^T w_N[k] (C_NB's entries row by row)."""
    w0, w1, w2 = w_N[k, 0], w_N[k, 1], w_N[k, 2]
    return (c00 * w0 + c10 * w1 + c20 * w2, c01 * w0 + c11 * w1 + c21 * w2,
            c02 * w0 + c12 * w1 + c22 * w2)  # fmt: skip


@njit(cache=True, error_model="numpy")
def uh60_deriv(
    x: np.ndarray,
    u: np.ndarray,
    wind_N: np.ndarray,
    xdot_prev: np.ndarray,
    rho: float,
    a_sound: float,
    xdot_out: np.ndarray,
    diag_out: np.ndarray,
    *packed: tuple[np.ndarray, ...],
) -> None:
    """Fill ``xdot_out`` (28,) and ``diag_out`` (N_DIAG,) (module docstring).
    ``packed`` = (airframe pack, rotor pack), ``UH60Model.packed``.

    No array is allocated or sliced here: the subsystems are called in their scalar forms
    (``*_sc``, the same arithmetic as the array forms the tests call)."""
    af = packed[0]
    rt = packed[1]
    P = af[AF_P]
    ctrl_k, ctrl_mix = af[AF_CTRL_K], af[AF_CTRL_MIX]
    ctrl_swash, ctrl_bias = af[AF_CTRL_SWASH], af[AF_CTRL_BIAS]
    fus_alpha, fus_beta, fus_abs_beta = af[AF_FUS_ALPHA], af[AF_FUS_BETA], af[AF_FUS_ABS_BETA]
    fus_tab_alpha, fus_tab_abs_beta = af[AF_FUS_TAB_ALPHA], af[AF_FUS_TAB_ABS_BETA]
    fus_tab_beta = af[AF_FUS_TAB_BETA]
    emp_alpha, emp_cl, emp_cd = af[AF_EMP_ALPHA], af[AF_EMP_CL], af[AF_EMP_CD]
    emp_area, emp_dih = af[AF_EMP_AREA], af[AF_EMP_DIHEDRAL]
    if_chi, if_a1f, if_k = af[AF_IF_CHI], af[AF_IF_A1F], af[AF_IF_K]
    qh_a, qh = af[AF_QLOSS_H_ALPHA], af[AF_QLOSS_H]
    qv_p, qv = af[AF_QLOSS_V_PSI], af[AF_QLOSS_V]
    dw_a, dw_e, sw_p, sw_s = af[AF_DW_ALPHA], af[AF_DW_EPS], af[AF_SW_PSI], af[AF_SW_SIG]

    ub, vb, wb = x[S.IU], x[S.IV], x[S.IW]
    p, q, r = x[S.IP], x[S.IQ], x[S.IR]
    phi, theta, psi = x[S.IPHI], x[S.ITHETA], x[S.IPSI]
    omega = x[S.IOMEGA]
    sf, cf = math.sin(phi), math.cos(phi)
    st, ct = math.sin(theta), math.cos(theta)
    sp, cp = math.sin(psi), math.cos(psi)

    # 2. wind -> body axes (C_NB^T w_N) at the three points
    c00, c01, c02, c10, c11, c12, c20, c21, c22 = dcm_sc(sf, cf, st, ct, sp, cp)
    whx, why, whz = _ned_to_body(c00, c01, c02, c10, c11, c12, c20, c21, c22, wind_N,
                                 S.WIND_HUB)  # fmt: skip
    wfx, wfy, wfz = _ned_to_body(c00, c01, c02, c10, c11, c12, c20, c21, c22, wind_N,
                                 S.WIND_FUS)  # fmt: skip
    wtx, wty, wtz = _ned_to_body(c00, c01, c02, c10, c11, c12, c20, c21, c22, wind_N,
                                 S.WIND_TAIL)  # fmt: skip

    # 3. controls
    th0, th1c, th1s, th_tr = blade_angles_s(u, P, ctrl_k, ctrl_mix, ctrl_swash, ctrl_bias)

    # 4. main rotor
    hx, hy, hz = P[_HUB], P[_HUB + 1], P[_HUB + 2]
    tau = P[P_SHAFT_TILT]
    ct_, st_ = math.cos(tau), math.sin(tau)
    wrx, wry, wrz = _cross(p, q, r, hx, hy, hz)
    vhx = ub + wrx - whx
    vhy = vb + wry - why
    vhz = wb + wrz - whz
    du, dv, dw = xdot_prev[S.IU], xdot_prev[S.IV], xdot_prev[S.IW]
    dp, dq, dr = xdot_prev[S.IP], xdot_prev[S.IQ], xdot_prev[S.IR]
    cvx, cvy, cvz = _cross(p, q, r, ub, vb, wb)
    ax_, ay_, az_ = _cross(dp, dq, dr, hx, hy, hz)
    bx_, by_, bz_ = _cross(p, q, r, wrx, wry, wrz)
    gx = -G0 * st
    gy = G0 * ct * sf
    gz = G0 * ct * cf
    accx = du + cvx + ax_ + bx_ - gx
    accy = dv + cvy + ay_ + by_ - gy
    accz = dw + cvz + az_ + bz_ - gz
    # body -> shaft: x_S = c x_B + s z_B, z_S = -s x_B + c z_B (shaft tilted forward)
    vsx = ct_ * vhx + st_ * vhz
    vsz = -st_ * vhx + ct_ * vhz
    (mr_fx, mr_fy, mr_fz, mr_mx, mr_my, mr_mz, q_mr, bdd0, bdd1c, bdd1s, bddd, ld0, ld1s, ld1c,
     ct_mr, _cl, _cm, chi, mu, _muz, thrust, p_mr, a1f) = main_rotor_loads(
        x[S.IB0], x[S.IB0 + 1], x[S.IB0 + 2], x[S.IB0 + 3],
        x[S.IB0D], x[S.IB0D + 1], x[S.IB0D + 2], x[S.IB0D + 3],
        x[S.IL0], x[S.IL1S], x[S.IL1C], x[S.IAZ], omega, xdot_prev[S.IOMEGA],
        vsx, vhy, vsz, ct_ * p + st_ * r, q, -st_ * p + ct_ * r,
        ct_ * dp + st_ * dr, dq, -st_ * dp + ct_ * dr,
        ct_ * accx + st_ * accz, accy, -st_ * accx + ct_ * accz,
        th0, th1c, th1s, rho, a_sound, *rt)  # fmt: skip
    # shaft -> body, moments to the CG
    fx = ct_ * mr_fx - st_ * mr_fz
    fy = mr_fy
    fz = st_ * mr_fx + ct_ * mr_fz
    mx = ct_ * mr_mx - st_ * mr_mz
    my = mr_my
    mz = st_ * mr_mx + ct_ * mr_mz
    tx, ty, tz = _cross(hx, hy, hz, fx, fy, fz)
    Fx, Fy, Fz = fx, fy, fz
    Mx, My, Mz = mx + tx, my + ty, mz + tz

    # interference (wake skew from the lambda0 state, shifted by a1f)
    v_tip = omega * rt[0][G_R]
    lam0 = x[S.IL0]
    wk0, wk1, wk2, wk3 = wake_interference_sc(vsx / v_tip, vsz / v_tip, lam0, a1f, v_tip,
                                              if_chi, if_a1f, if_k)  # fmt: skip
    # fuselage flow angles without interference (for the tail tables and the TR blockage)
    fux = ub - wfx
    fuy = vb - wfy
    fuz = wb - wfz
    alf_f = math.atan2(fuz, abs(fux))
    bet_f = math.atan2(fuy, math.sqrt(fux * fux + fuz * fuz))
    psi_f = -bet_f
    # the tail tables on the fuselage flow angles, shared by the three tail points
    qf_h, qf_v, eps, sig = tail_washes(alf_f, psi_f, qh_a, qh, qv_p, qv, dw_a, dw_e, sw_p, sw_s)

    # 5. tail rotor
    vtx = ub - wtx
    vty = vb - wty
    vtz = wb - wtz
    lx, ly, lz = tail_flow_sc(vtx, vty, vtz, p, q, r, P[_TR], P[_TR + 1], P[_TR + 2], qf_v, eps,
                              sig, wk0, wk1, 2)  # fmt: skip
    gear = P[_GEAR]
    omega_tr = gear * omega
    v_blk = math.sqrt(vtx * vtx + vtz * vtz)
    (tr_fx, tr_fy, tr_fz, tr_mx, tr_my, tr_mz, q_tr, thrust_tr, lam_tr_dot,
     th_tr_eff) = tail_rotor_sc(lx, ly, lz, th_tr, x[S.ILTR], omega_tr, v_blk, rho, P)  # fmt: skip
    Fx += tr_fx
    Fy += tr_fy
    Fz += tr_fz
    Mx += tr_mx
    My += tr_my
    Mz += tr_mz

    # 6. engine
    om_dot, wf_dot, qe_dot, p_eng, fuel, _q_load = engine_deriv_sc(
        omega, x[S.IFUEL], x[S.IQENG], q_mr, gear * q_tr, u[S.UTHR], P
    )

    # 7. fuselage
    frx, fry, frz = _cross(p, q, r, P[_FUS], P[_FUS + 1], P[_FUS + 2])
    fo = fuselage_loads_sc(fux + frx + wk0, fuy + fry, fuz + frz + wk1, rho, P, fus_alpha,
                           fus_beta, fus_abs_beta, fus_tab_alpha, fus_tab_abs_beta,
                           fus_tab_beta)  # fmt: skip
    Fx += fo[0]
    Fy += fo[1]
    Fz += fo[2]
    Mx += fo[3]
    My += fo[4]
    Mz += fo[5]

    # 8. empennage: stabilator schedule (source units: kt, %, g, rad/s), then the surfaces
    vtot = math.sqrt(fux * fux + fuy * fuy + fuz * fuz)
    veq = vtot * math.sqrt(rho / P[_RHO_SL])
    ay_g = (dv + r * ub - p * wb) / G0 - ct * sf
    stab = stabilator_deg(u[S.UCOL], veq / _KT, ay_g, q, P) * (math.pi / 180.0)
    lx, ly, lz = tail_flow_sc(vtx, vty, vtz, p, q, r, P[_HT], P[_HT + 1], P[_HT + 2], qf_h, eps,
                              sig, wk2, wk3, 0)  # fmt: skip
    so = surface_loads_sc(lx, ly, lz, stab, emp_dih[0], emp_area[0], emp_alpha, emp_cl, emp_cd,
                          0, rho, P[_HT], P[_HT + 1], P[_HT + 2])  # fmt: skip
    Fx += so[0]
    Fy += so[1]
    Fz += so[2]
    Mx += so[3]
    My += so[4]
    Mz += so[5]
    lx, ly, lz = tail_flow_sc(vtx, vty, vtz, p, q, r, P[_VT], P[_VT + 1], P[_VT + 2], qf_v, eps,
                              sig, wk2, wk3, 1)  # fmt: skip
    so = surface_loads_sc(lx, ly, lz, 0.0, emp_dih[1], emp_area[1], emp_alpha, emp_cl, emp_cd,
                          1, rho, P[_VT], P[_VT + 1], P[_VT + 2])  # fmt: skip
    Fx += so[0]
    Fy += so[1]
    Fz += so[2]
    Mx += so[3]
    My += so[4]
    Mz += so[5]

    # 9. rigid body
    rigid_body_deriv_sc(x, Fx, Fy, Fz, Mx, My, Mz, P[P_MASS], P[P_IXX], P[P_IYY], P[P_IZZ],
                        P[P_IXZ], sf, cf, st, ct, sp, cp, xdot_out)  # fmt: skip
    for i in range(4):
        xdot_out[S.IB0 + i] = x[S.IB0D + i]
    xdot_out[S.IB0D] = bdd0
    xdot_out[S.IB0D + 1] = bdd1c
    xdot_out[S.IB0D + 2] = bdd1s
    xdot_out[S.IB0D + 3] = bddd
    xdot_out[S.IL0] = ld0
    xdot_out[S.IL1S] = ld1s
    xdot_out[S.IL1C] = ld1c
    xdot_out[S.ILTR] = lam_tr_dot
    xdot_out[S.IOMEGA] = om_dot
    xdot_out[S.IFUEL] = wf_dot
    xdot_out[S.IQENG] = qe_dot
    xdot_out[S.IAZ] = omega

    diag_out[D_POWER] = (q_mr + gear * q_tr) * omega
    diag_out[D_POWER_MR] = p_mr
    diag_out[D_POWER_TR] = q_tr * omega_tr
    diag_out[D_STAB] = stab
    diag_out[D_THETA0] = th0
    diag_out[D_THETA1C] = th1c
    diag_out[D_THETA1S] = th1s
    diag_out[D_THETA_TR] = th_tr
    diag_out[D_THETA_TR_EFF] = th_tr_eff
    diag_out[D_CT] = ct_mr
    diag_out[D_THRUST] = thrust
    diag_out[D_THRUST_TR] = thrust_tr
    diag_out[D_Q_MR] = q_mr
    diag_out[D_Q_TR] = q_tr
    diag_out[D_CHI] = chi
    diag_out[D_MU] = mu
    diag_out[D_A1F] = a1f
    diag_out[D_VEQ] = veq
    diag_out[D_ALPHA_F] = alf_f
    diag_out[D_BETA_F] = bet_f
    diag_out[D_AY_G] = ay_g
    diag_out[D_P_ENGINE] = p_eng
    diag_out[D_FUEL] = fuel
    diag_out[D_LAMBDA0] = lam0


@dataclass(frozen=True)
class UH60Model:
    """The UH-60 plant: data plus the packed tuple for :func:`uh60_deriv`."""

    airframe: Airframe
    rotor: RotorData
    packed: tuple[tuple[np.ndarray, ...], tuple[Any, ...]]  # (airframe pack, rotor pack)

    @classmethod
    def load(
        cls,
        weight_lb: float | None = None,
        path: str | None = None,
        *,
        fs_cg_in: float | None = None,
        wl_cg_in: float | None = None,
        pba: bool | None = None,
    ) -> UH60Model:
        """The shipped data (or ``path``), with the overrides of ``load_airframe``."""
        af = load_airframe(path, weight_lb=weight_lb, fs_cg_in=fs_cg_in, wl_cg_in=wl_cg_in,
                           pba=pba)  # fmt: skip
        rt = load_rotor()
        return cls(airframe=af, rotor=rt, packed=(pack_airframe(af, rt), rt.packed))

    @property
    def pba(self) -> PBAParams:
        """The pitch-bias actuator's data (``pba.enabled``: in the control path)."""
        return self.airframe.params.pba

    @property
    def omega_ref(self) -> float:
        return self.rotor.omega_nominal_rad_s

    @property
    def mass_kg(self) -> float:
        """Rigid-body mass (airframe without the blades, see the module docstring)."""
        return float(self.packed[0][AF_P][P_MASS])

    def deriv(
        self,
        x: np.ndarray,
        u: np.ndarray,
        wind_N: np.ndarray | None = None,
        xdot_prev: np.ndarray | None = None,
        alt_m: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """(xdot, diag) at state ``x`` and inputs ``u``; ISA at ``alt_m`` (default -Z)."""
        x = np.ascontiguousarray(x, dtype=np.float64)
        u = np.ascontiguousarray(u, dtype=np.float64)
        wind = np.zeros((3, 3)) if wind_N is None else np.ascontiguousarray(wind_N, np.float64)
        xp = np.zeros(S.N_X) if xdot_prev is None else np.ascontiguousarray(xdot_prev, np.float64)
        h = -x[S.IZ] if alt_m is None else alt_m
        rho, _, _, a, _ = isa(float(h))
        xd = np.zeros(S.N_X)
        dg = np.zeros(N_DIAG)
        uh60_deriv(x, u, wind, xp, rho, a, xd, dg, *self.packed)
        return xd, dg
