"""The plant kernels as they were before their speed-ups (algebraic rewrites, hoisted
invariants, the fdlibm arc tangent of ``plant_sim.trig``): the reference the tests hold the
current kernels to (equal to ~1e-12 relative; ``test_kernel_speedups.py``). Same
arithmetic, line for line, as the original code; not used by the plant."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.hose import (
    _A,
    _CP,
    _CPS,
    _CT,
    _E,
    _ED,
    _EPS,
    _ETH,
    _L,
    _M,
    _P,
    _Q,
    _SPS,
    _ST,
    _T,
    _TA,
    _TB,
    _TC,
    _TD,
    _V,
    DG_A_DR,
    DG_F_DR,
    DG_SLACK,
    DG_T,
    DG_TMIN,
    HP_CB,
    HP_CF,
    HP_CN,
    HP_CN_MODE,
    HP_D,
    HP_DR_AREA,
    HP_DR_AX,
    HP_DR_AXMODE,
    HP_DR_CD,
    HP_DR_CNA,
    HP_DR_MASS,
    HP_DR_NAREA,
    HP_EI,
    HP_G,
    HP_MASS_MODE,
    HP_REEL_K,
    HP_REEL_KD,
    HP_REEL_L10,
    HP_REEL_M,
    HP_REEL_ON,
    HP_REEL_T0,
    HP_RHO_LIN,
    cf_ro_kamman,
    cn_ro_kamman,
)
from plant_sim.uh60.interp import bilinear, uniform1_cell, uniform2_cell
from plant_sim.uh60.main_rotor import _K_PP, _MINV0, _MINV1, _R2D, yawed_alpha_transform
from plant_sim.uh60.rotor_data import (
    G_ACL1,
    G_ACL2,
    G_ACL3,
    G_ACL4,
    G_AF0,
    G_AFD,
    G_AMAX,
    G_AS0,
    G_ASD,
    G_C,
    G_DCD,
    G_DSP,
    G_DT_K0,
    G_DT_K1,
    G_DT_KMAX,
    G_DT_KMIN,
    G_DT_ON,
    G_DT_RHO0,
    G_E,
    G_IB,
    G_M1,
    G_M2,
    G_MS0,
    G_MSD,
    G_R,
    G_RHO1,
    G_RHO2,
    G_TD3,
    KT_M_S,
)


@njit(cache=True, fastmath=False, inline="always")
def _section_cl_cd(alpha_y: float, cg: float, mach: float, a1: float, a2: float, a3: float,
                   a4: float, amax: float, ms0: float, msd: float, as0: float, asd: float,
                   af0: float, afd: float, dcd: float, ncl0: int, ncl1: int, ncd0: int,
                   ncd1: int, nclf: int, ncdf: int, cl_s: np.ndarray, cd_s: np.ndarray,
                   cl_f: np.ndarray, cd_f: np.ndarray) -> tuple[float, float]:  # fmt: skip
    """(CL, CD + delta CD) as :func:`section_coeffs`, the blade-element loop's form: the table
    cells and the bilinear/linear interpolation written out, the table sizes passed in
    (tested to the bit against ``section_coeffs``)."""
    at = yawed_alpha_transform(alpha_y, cg, a1, a2, a3, a4)
    m = min(max(mach, 0.0), 1.0)
    if abs(at) <= amax:
        i0, i1, tx, ty = uniform2_cell(ms0, msd, ncl0, as0, asd, ncl1, m, at)
        cl = bilinear(cl_s[i0, i1], cl_s[i0, i1 + 1], cl_s[i0 + 1, i1],
                      cl_s[i0 + 1, i1 + 1], tx, ty)  # fmt: skip
    else:
        i0, tx, side = uniform1_cell(af0, afd, nclf, at)
        if side < 0:
            cl = cl_f[0]
        elif side > 0:
            cl = cl_f[nclf - 1]
        else:
            cl = cl_f[i0] + tx * (cl_f[i0 + 1] - cl_f[i0])
    if abs(alpha_y) <= amax:
        i0, i1, tx, ty = uniform2_cell(ms0, msd, ncd0, as0, asd, ncd1, m, alpha_y)
        cd = bilinear(cd_s[i0, i1], cd_s[i0, i1 + 1], cd_s[i0 + 1, i1],
                      cd_s[i0 + 1, i1 + 1], tx, ty)  # fmt: skip
    else:
        i0, tx, side = uniform1_cell(af0, afd, ncdf, alpha_y)
        if side < 0:
            cd = cd_f[0]
        elif side > 0:
            cd = cd_f[ncdf - 1]
        else:
            cd = cd_f[i0] + tx * (cd_f[i0 + 1] - cd_f[i0])
    return cl, cd + dcd


@njit(cache=True, fastmath=False, error_model="numpy")
def main_rotor_loads_ref(b0: float, b1c: float, b1s: float, bd: float, db0: float, db1c: float,
                     db1s: float, dbd: float, l0: float, l1s: float, l1c: float, psi1: float,
                     omega: float, omega_dot: float, vx: float, vy: float, vz: float,
                     wx: float, wy: float, wz: float, dwx: float, dwy: float, dwz: float,
                     ax: float, ay: float, az: float, theta0: float, theta1c: float,
                     theta1s: float, rho: float, a_sound: float,
                     geom: np.ndarray, seg_r: np.ndarray, seg_dr: np.ndarray,
                     seg_twist: np.ndarray, seg_dt_mode: np.ndarray, cl_s: np.ndarray,
                     cd_s: np.ndarray, cl_f: np.ndarray, cd_f: np.ndarray,
                     seg_lift: np.ndarray) -> tuple[float, ...]:  # fmt: skip
    """``plant_sim.uh60.main_rotor.main_rotor_loads`` before its speed-up (one tan and
    one C-library atan2 per blade element)."""
    R = geom[G_R]
    chord = geom[G_C]
    e = geom[G_E]
    i_beta = geom[G_IB]
    rho1 = geom[G_RHO1]
    rho2 = geom[G_RHO2]
    m1 = geom[G_M1]
    m2 = geom[G_M2]
    dsp = geom[G_DSP]
    td3 = geom[G_TD3]
    a1 = geom[G_ACL1]
    a2 = geom[G_ACL2]
    a3 = geom[G_ACL3]
    a4 = geom[G_ACL4]
    amax = geom[G_AMAX]
    ms0 = geom[G_MS0]
    msd = geom[G_MSD]
    as0 = geom[G_AS0]
    asd = geom[G_ASD]
    af0 = geom[G_AF0]
    afd = geom[G_AFD]
    dcd = geom[G_DCD]
    nseg = seg_r.shape[0]
    ncl0, ncl1 = cl_s.shape
    ncd0, ncd1 = cd_s.shape
    nclf = cl_f.shape[0]
    ncdf = cd_f.shape[0]

    OR = omega * R
    if OR < 1e-3:
        OR = 1e-3
    inv_or = 1.0 / OR
    om2 = omega * omega

    # totals: aerodynamic (FA, MA) and all (F, M) loads on the airframe, about the hub
    FAx = 0.0
    FAy = 0.0
    FAz = 0.0
    MAx = 0.0
    MAy = 0.0
    MAz = 0.0
    Fx = 0.0
    Fy = 0.0
    Fz = 0.0
    Mx = 0.0
    My = 0.0
    Mz = 0.0
    # MBC flap accelerations
    q0 = 0.0
    q1c = 0.0
    q1s = 0.0
    qd = 0.0
    # --- Pitt-Peters geometry in wind axes (inputs only) ---
    mux = vx * inv_or
    muy = vy * inv_or
    muz = vz * inv_or
    mu = math.sqrt(mux * mux + muy * muy)
    if mu > 1e-9:
        cw = mux / mu
        sw = muy / mu
    else:
        cw = 1.0
        sw = 0.0
    ln = l0 - muz
    vt = math.sqrt(mu * mu + ln * ln)
    if vt < 1e-6:
        vt = 1e-6
    vm = (mu * mu + ln * (ln + l0)) / vt
    if vm < 1e-6:
        vm = 1e-6
    chi = math.atan2(mu, ln)
    X = math.tan(0.5 * min(chi, 0.5 * math.pi))
    if mu <= 1e-9:
        # no in-plane flow: the wind direction is undefined, so drop the O(mu) skew coupling
        # too (X ~ mu/lambda < 1e-7) and the inflow stays exactly axisymmetric
        X = 0.0
    # shaft -> wind: [l0, l1s, l1c] and the forcing [CT, -CL, -CM]
    l1s_w = l1s * cw + l1c * sw
    l1c_w = l1c * cw - l1s * sw
    # Lt^-1 for the (0, 2) block [[1/2, -kX], [kX, 2(1-X^2)]] and the (1, 1) entry
    kx = _K_PP * X
    det = (1.0 - X * X) + kx * kx
    i00 = 2.0 * (1.0 - X * X) / det
    i02 = kx / det
    i20 = -kx / det
    i22 = 0.5 / det
    i11 = 1.0 / (2.0 * (1.0 + X * X))
    # thrust in equilibrium with the inflow state (the steady Pitt-Peters relation)
    g0 = vt * (i00 * l0 + i02 * l1c_w)
    area_q = rho * math.pi * R * R * OR * OR
    if area_q < 1e-12:
        area_q = 1e-12

    # --- elastic (dynamic) twist, GenHel: tip twist = K(Veq) x blade load, the load taken
    # from the inflow state (filtered by the inflow dynamics, as GenHel filters it) ---
    th_dt_tip = 0.0
    if geom[G_DT_ON] > 0.0:
        veq_kt = math.sqrt(vx * vx + vy * vy + vz * vz) * math.sqrt(rho / geom[G_DT_RHO0]) / KT_M_S
        kdt = geom[G_DT_K0] + geom[G_DT_K1] * veq_kt
        kdt = min(max(kdt, geom[G_DT_KMIN]), geom[G_DT_KMAX])  # rad per N
        th_dt_tip = kdt * g0 * area_q / 4.0

    half_rho_c = 0.5 * rho * chord * OR * OR * R  # x (nondim velocity)^2 x d(r/R) -> N

    # blade azimuths psi1 + i pi/2 by exact quarter-turn rotations; swashplate phase likewise
    cps_next = math.cos(psi1)
    sps_next = math.sin(psi1)
    cdsp = math.cos(dsp)
    sdsp = math.sin(dsp)
    for ib in range(4):
        cps = cps_next
        sps = sps_next
        cps_next = -sps
        sps_next = cps
        sgn = 1.0 if ib % 2 == 0 else -1.0
        bet = b0 + b1c * cps + b1s * sps + bd * sgn
        dbet = db0 + db1c * cps + db1s * sps + dbd * sgn + omega * (-b1c * sps + b1s * cps)
        cb = math.cos(bet)
        sb = math.sin(bet)
        # unit vectors in S
        erx = -cps
        ery = sps
        etx = sps
        ety = cps
        ebx = cb * erx
        eby = cb * ery
        ebz = -sb
        enx = -sb * erx
        eny = -sb * ery
        enz = -cb
        cpd = cps * cdsp - sps * sdsp  # cos(psi + dsp)
        spd = sps * cdsp + cps * sdsp  # sin(psi + dsp)
        theta_b = theta0 + theta1c * cpd + theta1s * spd - td3 * bet
        lam_h = l1c * cps + l1s * sps  # harmonic inflow per unit in-plane radius (of R)

        # --- aerodynamics over the segments ---
        m_flap_a = 0.0
        for j in range(nseg):
            rr = seg_r[j] * R  # span position from the shaft (m), unflapped
            rh = rr - e  # distance from the hinge along the blade
            xin = e + rh * cb  # in-plane distance from the shaft
            px = e * erx + rh * ebx
            py = e * ery + rh * eby
            pz = rh * ebz
            # element velocity relative to the air
            Vx = vx + (wy * pz - wz * py) + xin * omega * etx + rh * dbet * enx
            Vy = vy + (wz * px - wx * pz) + xin * omega * ety + rh * dbet * eny
            Vz = vz + (wx * py - wy * px) + rh * dbet * enz
            lam_loc = (l0 + lam_h * xin / R) * OR
            # air relative to the element W = lam_loc z - V, in blade components (of Omega R)
            Wx = -Vx
            Wy = -Vy
            Wz = lam_loc - Vz
            ut = -(Wx * etx + Wy * ety) * inv_or
            up = (Wx * enx + Wy * eny + Wz * enz) * inv_or
            ur = (Wx * ebx + Wy * eby + Wz * ebz) * inv_or
            utr2 = ut * ut + ur * ur
            utr = math.sqrt(utr2)
            if utr < 1e-9:
                utr = 1e-9
            cg = abs(ut) / utr
            utot = math.sqrt(utr2 + up * up)
            th = theta_b + seg_twist[j] + th_dt_tip * seg_dt_mode[j]
            tth = math.tan(th)
            alpha_y = _R2D * math.atan2((ut * tth + up) * cg, ut - up * tth * cg * cg)
            mach = math.sqrt(ut * ut + up * up) * OR / a_sound
            # section coefficients: _section_cl_cd, inlined at numba's IR level (no table
            # handed to a helper per element, interp.uniform1_cell's note)
            cl, cd = _section_cl_cd(alpha_y, cg, mach, a1, a2, a3, a4, amax, ms0, msd, as0,
                                    asd, af0, afd, dcd, ncl0, ncl1, ncd0, ncd1, nclf, ncdf,
                                    cl_s, cd_s, cl_f, cd_f)  # fmt: skip
            cl = cl * seg_lift[j]  # tip loss: no lift outboard of B R (rotor_data)
            k = half_rho_c * seg_dr[j] * utot
            sgn_ut = 1.0 if ut >= 0.0 else -1.0
            f_n = k * (cl * sgn_ut * utr + cd * up)  # along e_n (up)
            f_d = k * (cd * ut - cl * up * cg)  # in-plane drag, along -e_t
            f_r = k * (cd - cl * up * sgn_ut / utr) * ur  # along e_b
            dFx = f_n * enx - f_d * etx + f_r * ebx
            dFy = f_n * eny - f_d * ety + f_r * eby
            dFz = f_n * enz + f_r * ebz
            FAx += dFx
            FAy += dFy
            FAz += dFz
            MAx += py * dFz - pz * dFy
            MAy += pz * dFx - px * dFz
            MAz += px * dFy - py * dFx
            m_flap_a += rh * f_n

        # --- inertia: two lumped masses (exact for the moments m_b, S_beta, I_beta) ---
        m_flap_i = 0.0
        # accelerations without the beta_ddot term, per mass (a' = acc_S + ...)
        a1x = 0.0
        a1y = 0.0
        a1z = 0.0
        a2x = 0.0
        a2y = 0.0
        a2z = 0.0
        for kk in range(2):
            rk = rho1 if kk == 0 else rho2
            mk = m1 if kk == 0 else m2
            xin = e + rk * cb
            px = e * erx + rk * ebx
            py = e * ery + rk * eby
            pz = rk * ebz
            # relative velocity (rotating with the airframe)
            vrx = xin * omega * etx + rk * dbet * enx
            vry = xin * omega * ety + rk * dbet * eny
            vrz = rk * dbet * enz
            # relative acceleration without beta_ddot
            c_t = xin * omega_dot - 2.0 * rk * sb * dbet * omega
            arx = -xin * om2 * erx + c_t * etx - rk * dbet * dbet * ebx
            ary = -xin * om2 * ery + c_t * ety - rk * dbet * dbet * eby
            arz = -rk * dbet * dbet * ebz
            # w x p, w x (w x p), wdot x p, 2 w x v_rel
            wpx = wy * pz - wz * py
            wpy = wz * px - wx * pz
            wpz = wx * py - wy * px
            cx = (
                ax
                + (dwy * pz - dwz * py)
                + (wy * wpz - wz * wpy)
                + 2.0 * (wy * vrz - wz * vry)
                + arx
            )
            cy = (
                ay
                + (dwz * px - dwx * pz)
                + (wz * wpx - wx * wpz)
                + 2.0 * (wz * vrx - wx * vrz)
                + ary
            )
            cz = (
                az
                + (dwx * py - dwy * px)
                + (wx * wpy - wy * wpx)
                + 2.0 * (wx * vry - wy * vrx)
                + arz
            )
            m_flap_i -= mk * rk * (cx * enx + cy * eny + cz * enz)
            if kk == 0:
                a1x = cx
                a1y = cy
                a1z = cz
            else:
                a2x = cx
                a2y = cy
                a2z = cz
        bdd = (m_flap_a + m_flap_i) / i_beta

        # inertial loads on the hub: -m (a' + rho beta_ddot e_n), moments about the hub
        for kk in range(2):
            rk = rho1 if kk == 0 else rho2
            mk = m1 if kk == 0 else m2
            px = e * erx + rk * ebx
            py = e * ery + rk * eby
            pz = rk * ebz
            if kk == 0:
                cx = a1x
                cy = a1y
                cz = a1z
            else:
                cx = a2x
                cy = a2y
                cz = a2z
            dFx = -mk * (cx + rk * bdd * enx)
            dFy = -mk * (cy + rk * bdd * eny)
            dFz = -mk * (cz + rk * bdd * enz)
            Fx += dFx
            Fy += dFy
            Fz += dFz
            Mx += py * dFz - pz * dFy
            My += pz * dFx - px * dFz
            Mz += px * dFy - py * dFx

        # MBC: remove the azimuth-derivative terms, then the 4-blade inverse transform
        bdd_c = (
            bdd
            - 2.0 * omega * (-db1c * sps + db1s * cps)
            + om2 * (b1c * cps + b1s * sps)
            - omega_dot * (-b1c * sps + b1s * cps)
        )
        q0 += 0.25 * bdd_c
        q1c += 0.5 * bdd_c * cps
        q1s += 0.5 * bdd_c * sps
        qd += 0.25 * bdd_c * sgn

    Fx += FAx
    Fy += FAy
    Fz += FAz
    Mx += MAx
    My += MAy
    Mz += MAz

    # --- rotor coefficients (aerodynamic loads only) ---
    thrust = -FAz
    ct = thrust / area_q
    c_l = MAx / (area_q * R)
    c_m = MAy / (area_q * R)
    q_aero = MAz

    # --- Pitt-Peters rates: forcing [CT, -CL, -CM] rotated to wind axes ---
    fs = -c_l
    fc = -c_m
    fs_w = fs * cw + fc * sw
    fc_w = fc * cw - fs * sw
    g1 = vm * i11 * l1s_w
    g2 = vm * (i20 * l0 + i22 * l1c_w)
    ld0 = omega * _MINV0 * (ct - g0)
    ld1s_w = omega * _MINV1 * (fs_w - g1)
    ld1c_w = omega * _MINV1 * (fc_w - g2)
    # wind -> shaft
    ld1s = ld1s_w * cw - ld1c_w * sw
    ld1c = ld1c_w * cw + ld1s_w * sw

    return (Fx, Fy, Fz, Mx, My, Mz, q_aero, q0, q1c, q1s, qd, ld0, ld1s, ld1c, ct, c_l,
            c_m, chi, mu, muz, thrust, q_aero * omega, -b1c)  # fmt: skip


@njit(cache=True)
def _link_vectors_ref(
    i: int, th: float, ps: float, e: np.ndarray, eth: np.ndarray, eps: np.ndarray, work1: np.ndarray
) -> None:
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    work1[_CT, i] = ct
    work1[_ST, i] = st
    work1[_CPS, i] = cp
    work1[_SPS, i] = sp
    e[0] = ct * cp
    e[1] = sp
    e[2] = -st * cp
    eth[0] = -st * cp
    eth[1] = 0.0
    eth[2] = -ct * cp
    eps[0] = -ct * sp
    eps[1] = cp
    eps[2] = st * sp


@njit(cache=True)
def _kinematics_ref(
    xh: np.ndarray,
    tow_p_N: np.ndarray,
    tow_v_N: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    work3: np.ndarray,
    work1: np.ndarray,
) -> None:
    """Unit vectors, their rates, node positions and velocities into the work arrays."""
    n = lengths.shape[0]
    reel = hp[HP_REEL_ON] > 0.5
    E = work3[_E]
    ED = work3[_ED]
    P = work3[_P]
    V = work3[_V]
    ETH = work3[_ETH]
    EPS = work3[_EPS]
    L = work1[_L]
    for k in range(3):
        P[0, k] = tow_p_N[k]
        V[0, k] = tow_v_N[k]
    for i in range(n):
        _link_vectors_ref(i, xh[i], xh[n + i], E[i], ETH[i], EPS[i], work1)
        thd = xh[2 * n + i]
        psd = xh[3 * n + i]
        li = lengths[i]
        ld = 0.0
        if i == 0:
            li = xh[4 * n]
            if reel:
                ld = xh[4 * n + 1]
        L[i] = li
        for k in range(3):
            ED[i, k] = ETH[i, k] * thd + EPS[i, k] * psd
            P[i + 1, k] = P[i, k] - li * E[i, k]
            V[i + 1, k] = V[i, k] - ld * E[i, k] - li * ED[i, k]


@njit(cache=True)
def _thomas_ref(
    a: np.ndarray,
    b: np.ndarray,
    c: np.ndarray,
    d: np.ndarray,
    cp: np.ndarray,
    x: np.ndarray,
    n: int,
) -> None:
    """Solve the tridiagonal system a_i x_{i-1} + b_i x_i + c_i x_{i+1} = d_i (in place)."""
    cp[0] = c[0] / b[0]
    x[0] = d[0] / b[0]
    for i in range(1, n):
        den = b[i] - a[i] * cp[i - 1]
        cp[i] = c[i] / den
        x[i] = (d[i] - a[i] * x[i - 1]) / den
    for i in range(n - 2, -1, -1):
        x[i] -= cp[i] * x[i + 1]


@njit(cache=True)
def hose_deriv_ref(
    xh: np.ndarray,
    tow_p_N: np.ndarray,
    tow_v_N: np.ndarray,
    tow_a_N: np.ndarray,
    wind_mid_N: np.ndarray,
    wind_drogue_N: np.ndarray,
    f_contact_N: np.ndarray,
    rho: float,
    nu: float,
    xh_dot_out: np.ndarray,
    diag_out: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    work3: np.ndarray,
    work1: np.ndarray,
) -> None:
    """``plant_sim.hose.hose_deriv`` before its speed-up (a quotient per use of 1/l, 1/m)."""
    _kinematics_ref(xh, tow_p_N, tow_v_N, lengths, hp, work3, work1)
    _dynamics_ref(
        xh,
        tow_a_N,
        wind_mid_N,
        wind_drogue_N,
        f_contact_N,
        rho,
        nu,
        xh_dot_out,
        diag_out,
        lengths,
        hp,
        work3,
        work1,
    )


@njit(cache=True)
def _dynamics_ref(
    xh: np.ndarray,
    tow_a_N: np.ndarray,
    wind_mid_N: np.ndarray,
    wind_drogue_N: np.ndarray,
    f_contact_N: np.ndarray,
    rho: float,
    nu: float,
    xh_dot_out: np.ndarray,
    diag_out: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    work3: np.ndarray,
    work1: np.ndarray,
) -> None:
    n = lengths.shape[0]
    E = work3[_E]
    ED = work3[_ED]
    V = work3[_V]
    Q = work3[_Q]
    A = work3[_A]
    ETH = work3[_ETH]
    EPS = work3[_EPS]
    M = work1[_M]
    L = work1[_L]
    ta = work1[_TA]
    tb = work1[_TB]
    tc = work1[_TC]
    td = work1[_TD]
    cp = work1[_CP]
    T = work1[_T]

    rho_h = hp[HP_RHO_LIN]
    d = hp[HP_D]
    g = hp[HP_G]
    reel = hp[HP_REEL_ON] > 0.5
    ld1 = xh[4 * n + 1] if reel else 0.0

    # ---- node masses (index 1..N) ----
    if hp[HP_MASS_MODE] < 0.5:
        for i in range(1, n):
            M[i] = 0.5 * rho_h * (L[i - 1] + L[i])
        M[n] = 0.5 * rho_h * L[n - 1] + hp[HP_DR_MASS]
    else:
        for i in range(1, n + 1):
            M[i] = rho_h * L[i - 1]
        M[n] += hp[HP_DR_MASS]

    # ---- external loads Q: gravity ----
    for i in range(n + 1):
        Q[i, 0] = 0.0
        Q[i, 1] = 0.0
        Q[i, 2] = M[i] * g if i > 0 else 0.0

    # ---- per-link aerodynamics (cross-flow + skin friction), half to each end node ----
    cn_formula = hp[HP_CN_MODE] > 0.5
    r_h = 0.5 * d
    for i in range(n):
        vr0 = wind_mid_N[i, 0] - 0.5 * (V[i, 0] + V[i + 1, 0])
        vr1 = wind_mid_N[i, 1] - 0.5 * (V[i, 1] + V[i + 1, 1])
        vr2 = wind_mid_N[i, 2] - 0.5 * (V[i, 2] + V[i + 1, 2])
        vt = vr0 * E[i, 0] + vr1 * E[i, 1] + vr2 * E[i, 2]
        vn0 = vr0 - vt * E[i, 0]
        vn1 = vr1 - vt * E[i, 1]
        vn2 = vr2 - vt * E[i, 2]
        vn = math.sqrt(vn0 * vn0 + vn1 * vn1 + vn2 * vn2)
        if cn_formula:
            vmag = math.sqrt(vr0 * vr0 + vr1 * vr1 + vr2 * vr2)
            cn = cn_ro_kamman(vmag * d / nu)  # RflySim: Re on the full |v_rel|
            ref = math.pi * r_h * vmag * vmag / (nu * max(vn, 1e-9))  # Re_f = (pi r/nu)|v|/sin a
            cf = cf_ro_kamman(ref)
        else:
            cn = hp[HP_CN]
            cf = hp[HP_CF]
        kn = 0.5 * rho * d * L[i] * cn * vn
        kt = 0.5 * rho * math.pi * d * L[i] * cf * abs(vt)
        f0 = kn * vn0 + kt * vt * E[i, 0]
        f1 = kn * vn1 + kt * vt * E[i, 1]
        f2 = kn * vn2 + kt * vt * E[i, 2]
        if i > 0:
            Q[i, 0] += 0.5 * f0
            Q[i, 1] += 0.5 * f1
            Q[i, 2] += 0.5 * f2
        Q[i + 1, 0] += 0.5 * f0
        Q[i + 1, 1] += 0.5 * f1
        Q[i + 1, 2] += 0.5 * f2

    # ---- bending spring-damper at joints 1..N-1 (momentum-consistent couples, §3.5) ----
    ei_b = hp[HP_EI]
    c_b = hp[HP_CB]
    if ei_b > 0.0 or c_b > 0.0:
        for j in range(1, n):
            a_ = E[j - 1]  # link j (above node j)
            b_ = E[j]  # link j+1 (below node j)
            c = a_[0] * b_[0] + a_[1] * b_[1] + a_[2] * b_[2]
            bx = a_[1] * b_[2] - a_[2] * b_[1]
            by = a_[2] * b_[0] - a_[0] * b_[2]
            bz = a_[0] * b_[1] - a_[1] * b_[0]
            s = math.sqrt(bx * bx + by * by + bz * bz)
            beta = math.atan2(s, c)
            ratio = beta / s if s > 1e-12 else 1.0
            kb = ei_b / (0.5 * (L[j - 1] + L[j]))
            # spring moment on link j: kb * beta * b_hat = kb * (beta/s) * b
            mx = kb * ratio * bx
            my = kb * ratio * by
            mz = kb * ratio * bz
            if c_b > 0.0:
                # damping on the relative angular velocity of the two links, perpendicular to
                # their mean direction (omega_k = e_k x e_k')
                w0x = a_[1] * ED[j - 1, 2] - a_[2] * ED[j - 1, 1]
                w0y = a_[2] * ED[j - 1, 0] - a_[0] * ED[j - 1, 2]
                w0z = a_[0] * ED[j - 1, 1] - a_[1] * ED[j - 1, 0]
                w1x = b_[1] * ED[j, 2] - b_[2] * ED[j, 1]
                w1y = b_[2] * ED[j, 0] - b_[0] * ED[j, 2]
                w1z = b_[0] * ED[j, 1] - b_[1] * ED[j, 0]
                rx = w1x - w0x
                ry = w1y - w0y
                rz = w1z - w0z
                mdx = a_[0] + b_[0]
                mdy = a_[1] + b_[1]
                mdz = a_[2] + b_[2]
                mm = math.sqrt(mdx * mdx + mdy * mdy + mdz * mdz)
                mdx /= mm
                mdy /= mm
                mdz /= mm
                rp = rx * mdx + ry * mdy + rz * mdz
                mx += c_b * (rx - rp * mdx)
                my += c_b * (ry - rp * mdy)
                mz += c_b * (rz - rp * mdz)
            # link j carries moment M, link j+1 carries -M: force on node j-1 = (M x e_j)/l_j and
            # on node j+1 = (M x e_j+1)/l_j+1 (both toward straight); node j balances them
            fa0 = (my * a_[2] - mz * a_[1]) / L[j - 1]
            fa1 = (mz * a_[0] - mx * a_[2]) / L[j - 1]
            fa2 = (mx * a_[1] - my * a_[0]) / L[j - 1]
            fb0 = (my * b_[2] - mz * b_[1]) / L[j]
            fb1 = (mz * b_[0] - mx * b_[2]) / L[j]
            fb2 = (mx * b_[1] - my * b_[0]) / L[j]
            if j - 1 > 0:
                Q[j - 1, 0] += fa0
                Q[j - 1, 1] += fa1
                Q[j - 1, 2] += fa2
            Q[j + 1, 0] += fb0
            Q[j + 1, 1] += fb1
            Q[j + 1, 2] += fb2
            Q[j, 0] -= fa0 + fb0
            Q[j, 1] -= fa1 + fb1
            Q[j, 2] -= fa2 + fb2

    # ---- drogue: drag along the relative wind + normal force (§3.6) + contact ----
    vr0 = wind_drogue_N[0] - V[n, 0]
    vr1 = wind_drogue_N[1] - V[n, 1]
    vr2 = wind_drogue_N[2] - V[n, 2]
    vmag = math.sqrt(vr0 * vr0 + vr1 * vr1 + vr2 * vr2)
    qd = 0.5 * rho * vmag
    fd0 = qd * hp[HP_DR_CD] * hp[HP_DR_AREA] * vr0
    fd1 = qd * hp[HP_DR_CD] * hp[HP_DR_AREA] * vr1
    fd2 = qd * hp[HP_DR_CD] * hp[HP_DR_AREA] * vr2
    cna = hp[HP_DR_CNA]
    if cna != 0.0 and vmag > 1e-9:
        if hp[HP_DR_AXMODE] < 0.5:
            ax0, ax1, ax2 = E[n - 1, 0], E[n - 1, 1], E[n - 1, 2]
        else:
            ax0, ax1, ax2 = hp[HP_DR_AX], hp[HP_DR_AX + 1], hp[HP_DR_AX + 2]
        u0, u1, u2 = vr0 / vmag, vr1 / vmag, vr2 / vmag
        au = ax0 * u0 + ax1 * u1 + ax2 * u2
        # component of the (forward) drogue axis normal to the relative wind: sin(alpha) long,
        # in the plane (axis, v_rel), on the side the cross-flow pushes
        n0 = ax0 - au * u0
        n1 = ax1 - au * u1
        n2 = ax2 - au * u2
        sa = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if sa > 1e-12:
            alpha = math.atan2(sa, -au)  # angle between the aft axis and v_rel
            fn = 0.5 * rho * vmag * vmag * hp[HP_DR_NAREA] * cna * alpha / sa
            fd0 += fn * n0
            fd1 += fn * n1
            fd2 += fn * n2
    Q[n, 0] += fd0 + f_contact_N[0]
    Q[n, 1] += fd1 + f_contact_N[1]
    Q[n, 2] += fd2 + f_contact_N[2]

    # ---- tridiagonal tension system (§3.2) ----
    for i in range(n):  # row i <-> link i+1
        e = E[i]
        edsq = ED[i, 0] ** 2 + ED[i, 1] ** 2 + ED[i, 2] ** 2
        mi = M[i + 1]
        if i + 1 < n:
            cnext = e[0] * E[i + 1, 0] + e[1] * E[i + 1, 1] + e[2] * E[i + 1, 2]
            tc[i] = -cnext / mi
        else:
            tc[i] = 0.0
        eq_i = e[0] * Q[i + 1, 0] + e[1] * Q[i + 1, 1] + e[2] * Q[i + 1, 2]
        if i == 0:
            ta[i] = 0.0
            tb[i] = 1.0 / mi
            ea0 = e[0] * tow_a_N[0] + e[1] * tow_a_N[1] + e[2] * tow_a_N[2]
            td[i] = ea0 - eq_i / mi + L[0] * edsq
        else:
            mp = M[i]
            cprev = e[0] * E[i - 1, 0] + e[1] * E[i - 1, 1] + e[2] * E[i - 1, 2]
            ta[i] = -cprev / mp
            tb[i] = 1.0 / mp + 1.0 / mi
            eqp = e[0] * Q[i, 0] + e[1] * Q[i, 1] + e[2] * Q[i, 2]
            td[i] = L[i] * edsq + eqp / mp - eq_i / mi

    l1dd = 0.0
    l1_rate = 0.0
    if reel:
        l1 = xh[4 * n]
        l10 = hp[HP_REEL_L10]
        treel = hp[HP_REEL_T0] * (l1 / l10) ** hp[HP_REEL_K]
        mr = hp[HP_REEL_M]
        kd = hp[HP_REEL_KD]
        locked = l1 >= l10 and ld1 >= 0.0
        if locked:
            _thomas_ref(ta, tb, tc, td, cp, T, n)
            if T[0] - treel - kd * ld1 <= 0.0:
                locked = False  # the reel takes hose in
        if not locked:
            tb[0] += 1.0 / mr
            td[0] += (treel + kd * ld1) / mr
            _thomas_ref(ta, tb, tc, td, cp, T, n)
            l1dd = (T[0] - treel - kd * ld1) / mr
            l1_rate = ld1
        else:
            l1dd = -ld1 / 0.01  # latched: any residual pay-out rate decays in 10 ms
            ld1 = 0.0
    else:
        _thomas_ref(ta, tb, tc, td, cp, T, n)

    # ---- node accelerations ----
    for k in range(3):
        A[0, k] = tow_a_N[k]
    for i in range(1, n + 1):
        tnext = T[i] if i < n else 0.0
        for k in range(3):
            en = E[i, k] if i < n else 0.0
            A[i, k] = (T[i - 1] * E[i - 1, k] - tnext * en + Q[i, k]) / M[i]

    # ---- angle accelerations (§3.3) ----
    for i in range(n):
        thd = xh[2 * n + i]
        psd = xh[3 * n + i]
        ct, st = work1[_CT, i], work1[_ST, i]
        cps, sps = work1[_CPS, i], work1[_SPS, i]
        # d/dt e_th = e_thth thd + e_thps psd ; d/dt e_ps = e_thps thd + e_psps psd
        e_thth0, e_thth2 = -ct * cps, st * cps
        e_thps0, e_thps2 = st * sps, ct * sps
        li = L[i]
        ldi = ld1 if i == 0 else 0.0
        bsum = 0.0
        bps = 0.0
        dth0 = e_thth0 * thd + e_thps0 * psd
        dth2 = e_thth2 * thd + e_thps2 * psd
        # e_psps = -e
        dps0 = e_thps0 * thd - E[i, 0] * psd
        dps1 = -E[i, 1] * psd
        dps2 = e_thps2 * thd - E[i, 2] * psd
        for k in range(3):
            dthk = dth0 if k == 0 else (0.0 if k == 1 else dth2)
            dpsk = dps0 if k == 0 else (dps1 if k == 1 else dps2)
            bk = (A[i, k] - A[i + 1, k]) - 2.0 * ldi * ED[i, k] - li * (dthk * thd + dpsk * psd)
            bsum += ETH[i, k] * bk
            bps += EPS[i, k] * bk
        xh_dot_out[i] = thd
        xh_dot_out[n + i] = psd
        xh_dot_out[2 * n + i] = bsum / (li * cps * cps)
        xh_dot_out[3 * n + i] = bps / li
    xh_dot_out[4 * n] = l1_rate
    xh_dot_out[4 * n + 1] = l1dd

    # ---- diagnostics ----
    tmin = T[0]
    for i in range(n):
        if T[i] < tmin:
            tmin = T[i]
        diag_out[DG_T + i] = T[i]
    for k in range(3):
        diag_out[DG_A_DR + k] = A[n, k]
    diag_out[DG_SLACK] = 1.0 if tmin < 0.0 else 0.0
    diag_out[DG_TMIN] = tmin
    diag_out[DG_F_DR] = fd0
    diag_out[DG_F_DR + 1] = fd1
    diag_out[DG_F_DR + 2] = fd2


@njit(cache=True)
def hose_deriv_after_nodes_ref(
    xh: np.ndarray,
    tow_p_N: np.ndarray,
    tow_v_N: np.ndarray,
    tow_a_N: np.ndarray,
    wind_mid_N: np.ndarray,
    wind_drogue_N: np.ndarray,
    f_contact_N: np.ndarray,
    rho: float,
    nu: float,
    xh_dot_out: np.ndarray,
    diag_out: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    work3: np.ndarray,
    work1: np.ndarray,
) -> None:
    """``plant_sim.hose.hose_deriv_after_nodes`` before its speed-up."""
    _dynamics_ref(
        xh,
        tow_a_N,
        wind_mid_N,
        wind_drogue_N,
        f_contact_N,
        rho,
        nu,
        xh_dot_out,
        diag_out,
        lengths,
        hp,
        work3,
        work1,
    )
