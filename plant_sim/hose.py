"""Hose and drogue: Ro–Kamman N-link model with ball joints and lumped masses.

References: docs/drogue.md §3.1–3.7 (Ro & Kamman, JGCD 33(1) 2010, as coded in RflySim/RflySimAAR);
bending in the momentum-consistent form of docs/drogue.md §3.5; drogue loads §3.6; reel §3.7.

Frame: inertial flat-earth NED (x north, y east, z down), SI. The tow point (node 0) moves with
the tanker; its position, velocity and acceleration are inputs. Node i = 0..N, node N is the
drogue. Link i (1..N) joins node i-1 (forward/up) and node i (aft/down); its unit vector
points from node i toward node i-1:

    e_i = [cos th_i cos psi_i, sin psi_i, -sin th_i cos psi_i]      (th > 0: descends aft)

Link tensions are not states: they are solved at every derivative call from the tridiagonal
system of docs/drogue.md §3.2 (Thomas algorithm, O(N)); the angle accelerations follow from §3.3.

State ``xh`` (size 4N + 2):

==========  ==========================================================
idx         meaning
==========  ==========================================================
0..N-1      th_i    link elevation (rad), link 1 at the tow point
N..2N-1     psi_i   link azimuth (rad)
2N..3N-1    th_i'   (rad/s)
3N..4N-1    psi_i'  (rad/s)
4N          l_1     first-link length (m); constant unless the reel is on
4N+1        l_1'    its rate (m/s); 0 unless the reel is on
==========  ==========================================================

Inputs of :func:`hose_deriv`: tow point p, v, a (NED, (3,)), the air velocity at each link
midpoint ``wind_mid_N`` (N, 3) and at the drogue ``wind_drogue_N`` (3,) (the caller evaluates
the wind field at the points :func:`hose_nodes` gives), a contact force on the drogue node
``f_contact_N`` (3,), air density ``rho`` and kinematic viscosity ``nu``.

Outputs: ``xh_dot_out`` (4N + 2) and ``diag_out`` (size ``N_DIAG_BASE + N``):

=========  =====================================================
idx        meaning
=========  =====================================================
0..2       drogue acceleration, NED (m/s^2)
3          slack flag: 1.0 if any link tension is negative
4          minimum link tension (N)
5..7       drogue aerodynamic force, NED (N)
8..8+N-1   link tensions T_1 (tow point) .. T_N (drogue) (N)
=========  =====================================================

Kernels (numba, ``cache=True``, no allocation)::

    hose_nodes(xh, tow_p_N, tow_v_N, p_out (N+1, 3), v_out (N+1, 3), *packed)
    hose_deriv(xh, tow_p_N, tow_v_N, tow_a_N, wind_mid_N (N, 3), wind_drogue_N (3,),
               f_contact_N (3,), rho, nu, xh_dot_out, diag_out, *packed)
    hose_deriv_after_nodes(same arguments)   # reuses hose_nodes' kinematics (same xh)

``packed`` = (lengths (N,), hp (N_HP,), work3 (8, N+1, 3), work1 (12, N+1)), built by
:func:`pack`: nominal link lengths (tow point first; the first one is overridden by the
state's l_1), the ``HP_*`` parameter vector below (``Scenario.hose_hp`` fills it), and scratch
arrays (one set per concurrent caller). Per derivative call the plant does: hose_nodes ->
wind at the link midpoints (p[i] + p[i+1]) / 2 and at p[N] -> hose_deriv.

Not modelled: slack. A negative tension (the rigid links carrying compression) is only
flagged (``diag_out[DG_SLACK]``); the slack-hose whip model of docs/drogue.md §3.7 is not here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from plant_sim.trig import atan2_over_y

G0 = 9.80665  # m/s^2, standard gravity (ICAO Doc 7488)

# ---- hp (float parameter vector) indices ----
HP_RHO_LIN = 0  # hose linear density (kg/m)
HP_D = 1  # hose outer diameter (m)
HP_EI = 2  # bending stiffness EI (N m^2)
HP_CB = 3  # bending damping coefficient at a joint (N m s/rad)
HP_DR_MASS = 4  # drogue mass (kg)
HP_DR_AREA = 5  # drogue drag reference area pi D^2/4 (m^2)
HP_DR_CD = 6  # drogue drag coefficient (on HP_DR_AREA)
HP_DR_CNA = 7  # drogue normal-force slope (1/rad), on HP_DR_NAREA
HP_DR_NAREA = 8  # drogue normal-force reference area (m^2)
HP_DR_AXMODE = 9  # 0: drogue axis = last link; 1: fixed axis HP_DR_AX..+2 (forward unit)
HP_DR_AX = 10  # 10, 11, 12: fixed drogue axis (unit, pointing forward/upstream), NED
HP_CN_MODE = 13  # 0: constant C_n / C_f; 1: Ro–Kamman Reynolds-number formulas (§3.4)
HP_CN = 14  # constant cross-flow drag coefficient
HP_CF = 15  # constant skin-friction coefficient
HP_MASS_MODE = 16  # 0: m_i = rho_h (l_i + l_i+1)/2 (drogue node rho_h l_N/2 + M); 1: rho_h l_i
HP_REEL_ON = 17  # 0: first link locked; 1: reel law of §3.7
HP_REEL_T0 = 18  # reel reference force T_0 (N)
HP_REEL_K = 19  # reel exponent k
HP_REEL_KD = 20  # reel damping (N s/m)
HP_REEL_M = 21  # reel equivalent mass (kg)
HP_REEL_L10 = 22  # reel lock length l_1,0 (m)
HP_G = 23  # gravity (m/s^2)
N_HP = 24

# ---- diag indices ----
DG_A_DR = 0
DG_SLACK = 3
DG_TMIN = 4
DG_F_DR = 5
DG_T = 8
N_DIAG_BASE = 8

# work3 slots
_E, _ED, _P, _V, _Q, _A, _ETH, _EPS = range(8)
# work1 slots
_M, _L, _TA, _TB, _TC, _TD, _CP, _T, _CT, _ST, _CPS, _SPS = range(12)


def n_state(n_links: int) -> int:
    """Length of the hose state vector for ``n_links`` links."""
    return 4 * n_links + 2


def n_diag(n_links: int) -> int:
    return N_DIAG_BASE + n_links


def pack(
    lengths: np.ndarray, hp: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The ``packed`` tuple of :func:`hose_deriv`: lengths, hp and fresh scratch arrays."""
    lengths = np.ascontiguousarray(lengths, dtype=np.float64)
    hp = np.ascontiguousarray(hp, dtype=np.float64)
    if hp.shape != (N_HP,):
        raise ValueError(f"hp must have {N_HP} entries")
    n = lengths.shape[0]
    return lengths, hp, np.zeros((8, n + 1, 3)), np.zeros((12, n + 1))


@njit(cache=True)
def cn_ro_kamman(re: float) -> float:
    """Cross-flow drag coefficient C_n(Re_d) of docs/drogue.md §3.4 (RflySim 'C' block)."""
    if re < 0.01:
        re = 0.01
    if re <= 1.0:
        return float(10.0 * re**-0.801)
    if re <= 180.0:
        return float(10.0 * re**-0.4083)
    if re <= 4.0e5:
        return 1.2
    if re <= 4.0e6:
        return float(0.002128 * re**0.3522)
    return 0.45


@njit(cache=True)
def cf_ro_kamman(re: float) -> float:
    """Skin-friction coefficient C_f(Re_f) of docs/drogue.md §3.4."""
    if re < 1.0:
        re = 1.0
    if re <= 1.0e4:
        return float(4.6409 * re**-0.6667)
    if re <= 1.0e10:
        return float(0.0464 * re**-0.1667)
    return 0.001


@njit(cache=True)
def _link_vectors(
    i: int, th: float, ps: float, E: np.ndarray, ETH: np.ndarray, EPS: np.ndarray, work1: np.ndarray
) -> None:
    """Link i's unit vectors into row i of E, ETH, EPS (rows written in place: a row view
    handed over per link would cost its reference count, plant_sim.borrow)."""
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    work1[_CT, i] = ct
    work1[_ST, i] = st
    work1[_CPS, i] = cp
    work1[_SPS, i] = sp
    E[i, 0] = ct * cp
    E[i, 1] = sp
    E[i, 2] = -st * cp
    ETH[i, 0] = -st * cp
    ETH[i, 1] = 0.0
    ETH[i, 2] = -ct * cp
    EPS[i, 0] = -ct * sp
    EPS[i, 1] = cp
    EPS[i, 2] = st * sp


@njit(cache=True)
def _kinematics(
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
        _link_vectors(i, xh[i], xh[n + i], E, ETH, EPS, work1)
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
def hose_nodes(
    xh: np.ndarray,
    tow_p_N: np.ndarray,
    tow_v_N: np.ndarray,
    p_out: np.ndarray,
    v_out: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    work3: np.ndarray,
    work1: np.ndarray,
) -> None:
    """Node positions ``p_out`` and velocities ``v_out`` (N+1, 3), NED, node 0 = tow point,
    node N = drogue. Link i's midpoint is (p_out[i-1] + p_out[i]) / 2."""
    _kinematics(xh, tow_p_N, tow_v_N, lengths, hp, work3, work1)
    n = lengths.shape[0]
    P = work3[_P]
    V = work3[_V]
    for i in range(n + 1):
        for k in range(3):
            p_out[i, k] = P[i, k]
            v_out[i, k] = V[i, k]


@njit(cache=True)
def _thomas(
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
def hose_deriv(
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
    """Time derivative of the hose state (see the module docstring for all layouts)."""
    _kinematics(xh, tow_p_N, tow_v_N, lengths, hp, work3, work1)
    _dynamics(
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
def hose_deriv_after_nodes(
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
    """As :func:`hose_deriv`, but reuses the kinematics that :func:`hose_nodes` has just left
    in ``work3``/``work1`` for the SAME ``xh``, tow point and packed arrays (saves about a
    third of the cost). tow_p_N, tow_v_N are unused here (kept for the same signature)."""
    _dynamics(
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
def _dynamics(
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
    inv_lb = 1.0
    if ei_b > 0.0 or c_b > 0.0:
        # Two passes over the joints: the moments (A's rows 1..N-1 hold them until the node
        # accelerations overwrite A), then the forces they put on the nodes. Each joint's
        # moment is a long chain of dependent operations (the bend's polynomial, the damping's
        # square root and quotient) independent of the other joints', which the processor
        # overlaps once the node updates are out of the loop (docs/performance.md, "Plant
        # step"); the same operations on the same values as one pass.
        for j in range(1, n):
            # a_ = E[j - 1]: link j (above node j); b_ = E[j]: link j+1 (below node j),
            # indexed in place (no row views: plant_sim.borrow)
            c = E[j - 1, 0] * E[j, 0] + E[j - 1, 1] * E[j, 1] + E[j - 1, 2] * E[j, 2]
            bx = E[j - 1, 1] * E[j, 2] - E[j - 1, 2] * E[j, 1]
            by = E[j - 1, 2] * E[j, 0] - E[j - 1, 0] * E[j, 2]
            bz = E[j - 1, 0] * E[j, 1] - E[j - 1, 1] * E[j, 0]
            # beta / sin(beta), beta = atan2(s, c) the joint's bend, s = |b|
            ratio = atan2_over_y(bx * bx + by * by + bz * bz, c)
            kb = ei_b / (0.5 * (L[j - 1] + L[j]))
            # spring moment on link j: kb * beta * b_hat = kb * (beta/s) * b
            mx = kb * ratio * bx
            my = kb * ratio * by
            mz = kb * ratio * bz
            if c_b > 0.0:
                # damping on the relative angular velocity of the two links, perpendicular to
                # their mean direction (omega_k = e_k x e_k')
                w0x = E[j - 1, 1] * ED[j - 1, 2] - E[j - 1, 2] * ED[j - 1, 1]
                w0y = E[j - 1, 2] * ED[j - 1, 0] - E[j - 1, 0] * ED[j - 1, 2]
                w0z = E[j - 1, 0] * ED[j - 1, 1] - E[j - 1, 1] * ED[j - 1, 0]
                w1x = E[j, 1] * ED[j, 2] - E[j, 2] * ED[j, 1]
                w1y = E[j, 2] * ED[j, 0] - E[j, 0] * ED[j, 2]
                w1z = E[j, 0] * ED[j, 1] - E[j, 1] * ED[j, 0]
                rx = w1x - w0x
                ry = w1y - w0y
                rz = w1z - w0z
                mdx = E[j - 1, 0] + E[j, 0]
                mdy = E[j - 1, 1] + E[j, 1]
                mdz = E[j - 1, 2] + E[j, 2]
                inv_mm = 1.0 / math.sqrt(mdx * mdx + mdy * mdy + mdz * mdz)
                mdx *= inv_mm
                mdy *= inv_mm
                mdz *= inv_mm
                rp = rx * mdx + ry * mdy + rz * mdz
                mx += c_b * (rx - rp * mdx)
                my += c_b * (ry - rp * mdy)
                mz += c_b * (rz - rp * mdz)
            A[j, 0] = mx
            A[j, 1] = my
            A[j, 2] = mz
        for j in range(1, n):
            mx = A[j, 0]
            my = A[j, 1]
            mz = A[j, 2]
            inv_la = inv_lb if j > 1 else 1.0 / L[0]
            inv_lb = 1.0 / L[j]
            # link j carries moment M, link j+1 carries -M: force on node j-1 = (M x e_j)/l_j and
            # on node j+1 = (M x e_j+1)/l_j+1 (both toward straight); node j balances them
            fa0 = (my * E[j - 1, 2] - mz * E[j - 1, 1]) * inv_la
            fa1 = (mz * E[j - 1, 0] - mx * E[j - 1, 2]) * inv_la
            fa2 = (mx * E[j - 1, 1] - my * E[j - 1, 0]) * inv_la
            fb0 = (my * E[j, 2] - mz * E[j, 1]) * inv_lb
            fb1 = (mz * E[j, 0] - mx * E[j, 2]) * inv_lb
            fb2 = (mx * E[j, 1] - my * E[j, 0]) * inv_lb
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
        edsq = ED[i, 0] ** 2 + ED[i, 1] ** 2 + ED[i, 2] ** 2
        inv_mi = 1.0 / M[i + 1]
        if i + 1 < n:
            cnext = E[i, 0] * E[i + 1, 0] + E[i, 1] * E[i + 1, 1] + E[i, 2] * E[i + 1, 2]
            tc[i] = -cnext * inv_mi
        else:
            tc[i] = 0.0
        eq_i = E[i, 0] * Q[i + 1, 0] + E[i, 1] * Q[i + 1, 1] + E[i, 2] * Q[i + 1, 2]
        if i == 0:
            ta[i] = 0.0
            tb[i] = inv_mi
            ea0 = E[i, 0] * tow_a_N[0] + E[i, 1] * tow_a_N[1] + E[i, 2] * tow_a_N[2]
            td[i] = ea0 - eq_i * inv_mi + L[0] * edsq
        else:
            inv_mp = 1.0 / M[i]
            cprev = E[i, 0] * E[i - 1, 0] + E[i, 1] * E[i - 1, 1] + E[i, 2] * E[i - 1, 2]
            ta[i] = -cprev * inv_mp
            tb[i] = inv_mp + inv_mi
            eqp = E[i, 0] * Q[i, 0] + E[i, 1] * Q[i, 1] + E[i, 2] * Q[i, 2]
            td[i] = L[i] * edsq + eqp * inv_mp - eq_i * inv_mi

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
            _thomas(ta, tb, tc, td, cp, T, n)
            if T[0] - treel - kd * ld1 <= 0.0:
                locked = False  # the reel takes hose in
        if not locked:
            tb[0] += 1.0 / mr
            td[0] += (treel + kd * ld1) / mr
            _thomas(ta, tb, tc, td, cp, T, n)
            l1dd = (T[0] - treel - kd * ld1) / mr
            l1_rate = ld1
        else:
            l1dd = -ld1 / 0.01  # latched: any residual pay-out rate decays in 10 ms
            ld1 = 0.0
    else:
        _thomas(ta, tb, tc, td, cp, T, n)

    # ---- node accelerations ----
    for k in range(3):
        A[0, k] = tow_a_N[k]
    for i in range(1, n + 1):
        tnext = T[i] if i < n else 0.0
        inv_m = 1.0 / M[i]
        for k in range(3):
            en = E[i, k] if i < n else 0.0
            A[i, k] = (T[i - 1] * E[i - 1, k] - tnext * en + Q[i, k]) * inv_m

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
