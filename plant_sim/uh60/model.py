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
M = I - d f / d xdot_prev, so that A = M^-1 F and B = M^-1 G (uh60.md §1, "Linearise").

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

import numpy as np
from numba import njit

from plant_sim.atmosphere import isa
from plant_sim.uh60 import states as S  # noqa: N812
from plant_sim.uh60.airframe_data import (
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
from plant_sim.uh60.controls import blade_angles
from plant_sim.uh60.empennage import stabilator_deg, surface_loads, tail_flow
from plant_sim.uh60.engine import engine_deriv
from plant_sim.uh60.fuselage import fuselage_loads, wake_interference
from plant_sim.uh60.main_rotor import N_OUT, main_rotor_kernel
from plant_sim.uh60.rigid_body import G0, c_body_to_ned, rigid_body_deriv
from plant_sim.uh60.rotor_data import G_R, RotorData, load_rotor
from plant_sim.uh60.tail_rotor import tail_rotor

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


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def uh60_deriv(x, u, wind_N, xdot_prev, rho, a_sound, xdot_out, diag_out, *packed):
    """Fill ``xdot_out`` (28,) and ``diag_out`` (N_DIAG,) (module docstring).
    ``packed`` = (airframe pack, rotor pack), ``UH60Model.packed``."""
    af = packed[0]
    rt = packed[1]
    P = af[0]
    ctrl_k, ctrl_mix, ctrl_swash, ctrl_bias = af[1], af[2], af[3], af[4]
    fus_alpha, fus_beta, fus_abs_beta = af[5], af[6], af[7]
    fus_tab_alpha, fus_tab_abs_beta, fus_tab_beta = af[8], af[9], af[10]
    emp_alpha, emp_cl, emp_cd, emp_area, emp_dih = af[11], af[12], af[13], af[14], af[15]
    if_chi, if_a1f, if_k = af[16], af[17], af[18]
    qh_a, qh, qv_p, qv = af[19], af[20], af[21], af[22]
    dw_a, dw_e, sw_p, sw_s = af[23], af[24], af[25], af[26]

    ub, vb, wb = x[S.IU], x[S.IV], x[S.IW]
    p, q, r = x[S.IP], x[S.IQ], x[S.IR]
    phi, theta, psi = x[S.IPHI], x[S.ITHETA], x[S.IPSI]
    omega = x[S.IOMEGA]

    # 2. wind -> body axes (C_NB^T w_N) at the three points
    C = c_body_to_ned(phi, theta, psi)
    wB = np.empty((3, 3))
    for k in range(3):
        for i in range(3):
            wB[k, i] = C[0, i] * wind_N[k, 0] + C[1, i] * wind_N[k, 1] + C[2, i] * wind_N[k, 2]

    # 3. controls
    th = np.empty(4)
    blade_angles(u, P, ctrl_k, ctrl_mix, ctrl_swash, ctrl_bias, th)

    # 4. main rotor
    hx, hy, hz = P[_HUB], P[_HUB + 1], P[_HUB + 2]
    tau = P[P_SHAFT_TILT]
    ct_, st_ = math.cos(tau), math.sin(tau)
    wrx, wry, wrz = _cross(p, q, r, hx, hy, hz)
    vhx = ub + wrx - wB[S.WIND_HUB, 0]
    vhy = vb + wry - wB[S.WIND_HUB, 1]
    vhz = wb + wrz - wB[S.WIND_HUB, 2]
    du, dv, dw = xdot_prev[S.IU], xdot_prev[S.IV], xdot_prev[S.IW]
    dp, dq, dr = xdot_prev[S.IP], xdot_prev[S.IQ], xdot_prev[S.IR]
    cvx, cvy, cvz = _cross(p, q, r, ub, vb, wb)
    ax_, ay_, az_ = _cross(dp, dq, dr, hx, hy, hz)
    bx_, by_, bz_ = _cross(p, q, r, wrx, wry, wrz)
    gx = -G0 * math.sin(theta)
    gy = G0 * math.cos(theta) * math.sin(phi)
    gz = G0 * math.cos(theta) * math.cos(phi)
    accx = du + cvx + ax_ + bx_ - gx
    accy = dv + cvy + ay_ + by_ - gy
    accz = dw + cvz + az_ + bz_ - gz
    # body -> shaft: x_S = c x_B + s z_B, z_S = -s x_B + c z_B (shaft tilted forward)
    v_S = np.empty(3)
    w_S = np.empty(3)
    wd_S = np.empty(3)
    a_S = np.empty(3)
    v_S[0] = ct_ * vhx + st_ * vhz
    v_S[1] = vhy
    v_S[2] = -st_ * vhx + ct_ * vhz
    w_S[0] = ct_ * p + st_ * r
    w_S[1] = q
    w_S[2] = -st_ * p + ct_ * r
    wd_S[0] = ct_ * dp + st_ * dr
    wd_S[1] = dq
    wd_S[2] = -st_ * dp + ct_ * dr
    a_S[0] = ct_ * accx + st_ * accz
    a_S[1] = accy
    a_S[2] = -st_ * accx + ct_ * accz
    mr = np.empty(N_OUT)
    main_rotor_kernel(x[12:16], x[16:20], x[20:23], x[S.IAZ], omega, xdot_prev[S.IOMEGA],
                      v_S, w_S, wd_S, a_S, th[0], th[1], th[2], rho, a_sound, mr, *rt)  # fmt: skip
    # shaft -> body, moments to the CG
    fx = ct_ * mr[0] - st_ * mr[2]
    fy = mr[1]
    fz = st_ * mr[0] + ct_ * mr[2]
    mx = ct_ * mr[3] - st_ * mr[5]
    my = mr[4]
    mz = st_ * mr[3] + ct_ * mr[5]
    tx, ty, tz = _cross(hx, hy, hz, fx, fy, fz)
    Fx, Fy, Fz = fx, fy, fz
    Mx, My, Mz = mx + tx, my + ty, mz + tz

    # interference (wake skew from the lambda0 state, shifted by a1f)
    v_tip = omega * rt[0][G_R]
    lam0 = x[S.IL0]
    wk = np.empty(4)
    wake_interference(v_S[0] / v_tip, v_S[2] / v_tip, lam0, mr[22], v_tip, if_chi, if_a1f,
                      if_k, wk)  # fmt: skip
    # fuselage flow angles without interference (for the tail tables and the TR blockage)
    fux = ub - wB[S.WIND_FUS, 0]
    fuy = vb - wB[S.WIND_FUS, 1]
    fuz = wb - wB[S.WIND_FUS, 2]
    alf_f = math.atan2(fuz, abs(fux))
    bet_f = math.atan2(fuy, math.sqrt(fux * fux + fuz * fuz))
    psi_f = -bet_f

    # 5. tail rotor
    w_B = np.empty(3)
    w_B[0] = p
    w_B[1] = q
    w_B[2] = r
    vt_air = np.empty(3)
    vt_air[0] = ub - wB[S.WIND_TAIL, 0]
    vt_air[1] = vb - wB[S.WIND_TAIL, 1]
    vt_air[2] = wb - wB[S.WIND_TAIL, 2]
    v_loc = np.empty(3)
    tail_flow(vt_air, w_B, P[_TR : _TR + 3], alf_f, psi_f, wk[0], wk[1], 2, qh_a, qh, qv_p,
              qv, dw_a, dw_e, sw_p, sw_s, v_loc)  # fmt: skip
    gear = P[_GEAR]
    omega_tr = gear * omega
    tro = np.empty(10)
    v_blk = math.sqrt(vt_air[0] * vt_air[0] + vt_air[2] * vt_air[2])
    tail_rotor(v_loc, th[3], x[S.ILTR], omega_tr, v_blk, rho, P, tro)
    Fx += tro[0]
    Fy += tro[1]
    Fz += tro[2]
    Mx += tro[3]
    My += tro[4]
    Mz += tro[5]

    # 6. engine
    eng = np.empty(6)
    engine_deriv(omega, x[S.IFUEL], x[S.IQENG], mr[6], gear * tro[6], u[S.UTHR], P, eng)

    # 7. fuselage
    v_f = np.empty(3)
    frx, fry, frz = _cross(p, q, r, P[_FUS], P[_FUS + 1], P[_FUS + 2])
    v_f[0] = fux + frx + wk[0]
    v_f[1] = fuy + fry
    v_f[2] = fuz + frz + wk[1]
    fo = np.empty(9)
    fuselage_loads(v_f, rho, P, fus_alpha, fus_beta, fus_abs_beta, fus_tab_alpha,
                   fus_tab_abs_beta, fus_tab_beta, fo)  # fmt: skip
    Fx += fo[0]
    Fy += fo[1]
    Fz += fo[2]
    Mx += fo[3]
    My += fo[4]
    Mz += fo[5]

    # 8. empennage: stabilator schedule (source units: kt, %, g, rad/s), then the surfaces
    vtot = math.sqrt(fux * fux + fuy * fuy + fuz * fuz)
    veq = vtot * math.sqrt(rho / P[_RHO_SL])
    ay_g = (dv + r * ub - p * wb) / G0 - math.cos(theta) * math.sin(phi)
    stab = stabilator_deg(u[S.UCOL], veq / _KT, ay_g, q, P) * (math.pi / 180.0)
    so = np.empty(6)
    tail_flow(vt_air, w_B, P[_HT : _HT + 3], alf_f, psi_f, wk[2], wk[3], 0, qh_a, qh, qv_p,
              qv, dw_a, dw_e, sw_p, sw_s, v_loc)  # fmt: skip
    surface_loads(v_loc, stab, emp_dih[0], emp_area[0], emp_alpha, emp_cl, emp_cd, 0, rho,
                  P[_HT : _HT + 3], so)  # fmt: skip
    Fx += so[0]
    Fy += so[1]
    Fz += so[2]
    Mx += so[3]
    My += so[4]
    Mz += so[5]
    tail_flow(vt_air, w_B, P[_VT : _VT + 3], alf_f, psi_f, wk[2], wk[3], 1, qh_a, qh, qv_p,
              qv, dw_a, dw_e, sw_p, sw_s, v_loc)  # fmt: skip
    surface_loads(v_loc, 0.0, emp_dih[1], emp_area[1], emp_alpha, emp_cl, emp_cd, 1, rho,
                  P[_VT : _VT + 3], so)  # fmt: skip
    Fx += so[0]
    Fy += so[1]
    Fz += so[2]
    Mx += so[3]
    My += so[4]
    Mz += so[5]

    # 9. rigid body
    F = np.empty(3)
    M = np.empty(3)
    F[0] = Fx
    F[1] = Fy
    F[2] = Fz
    M[0] = Mx
    M[1] = My
    M[2] = Mz
    rigid_body_deriv(x, F, M, P[P_MASS], P[P_IXX], P[P_IYY], P[P_IZZ], P[P_IXZ], xdot_out)
    for i in range(4):
        xdot_out[S.IB0 + i] = x[S.IB0D + i]
        xdot_out[S.IB0D + i] = mr[7 + i]
    xdot_out[S.IL0] = mr[11]
    xdot_out[S.IL1S] = mr[12]
    xdot_out[S.IL1C] = mr[13]
    xdot_out[S.ILTR] = tro[8]
    xdot_out[S.IOMEGA] = eng[0]
    xdot_out[S.IFUEL] = eng[1]
    xdot_out[S.IQENG] = eng[2]
    xdot_out[S.IAZ] = omega

    diag_out[D_POWER] = (mr[6] + gear * tro[6]) * omega
    diag_out[D_POWER_MR] = mr[21]
    diag_out[D_POWER_TR] = tro[6] * omega_tr
    diag_out[D_STAB] = stab
    diag_out[D_THETA0] = th[0]
    diag_out[D_THETA1C] = th[1]
    diag_out[D_THETA1S] = th[2]
    diag_out[D_THETA_TR] = th[3]
    diag_out[D_THETA_TR_EFF] = tro[9]
    diag_out[D_CT] = mr[14]
    diag_out[D_THRUST] = mr[20]
    diag_out[D_THRUST_TR] = tro[7]
    diag_out[D_Q_MR] = mr[6]
    diag_out[D_Q_TR] = tro[6]
    diag_out[D_CHI] = mr[17]
    diag_out[D_MU] = mr[18]
    diag_out[D_A1F] = mr[22]
    diag_out[D_VEQ] = veq
    diag_out[D_ALPHA_F] = alf_f
    diag_out[D_BETA_F] = bet_f
    diag_out[D_AY_G] = ay_g
    diag_out[D_P_ENGINE] = eng[3]
    diag_out[D_FUEL] = eng[4]
    diag_out[D_LAMBDA0] = lam0


@dataclass(frozen=True)
class UH60Model:
    """The UH-60 plant: data plus the packed tuple for :func:`uh60_deriv`."""

    airframe: Airframe
    rotor: RotorData
    packed: tuple

    @classmethod
    def load(cls, weight_lb: float | None = None, path: str | None = None) -> UH60Model:
        af = load_airframe(path, weight_lb=weight_lb)
        rt = load_rotor()
        return cls(airframe=af, rotor=rt, packed=(pack_airframe(af, rt), rt.packed))

    @property
    def omega_ref(self) -> float:
        return self.rotor.omega_nominal_rad_s

    @property
    def mass_kg(self) -> float:
        """Rigid-body mass (airframe without the blades, see the module docstring)."""
        return float(self.packed[0][0][P_MASS])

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
