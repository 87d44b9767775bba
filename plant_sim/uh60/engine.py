"""Engine and drive train of the UH-60: rotor speed, governor fuel flow and engine torque,
a T700-like speed governor (docs/uh60.md §2.8; constants of NASA TM-85890 Table 3 as
transcribed there; the governor structure and the drive-train inertia are [EST]).

States (``plant_sim.uh60.states``): 24 ``Omega`` (rad/s), 25 ``fuel_flow`` (kg/s, the
governor's integrating fuel-flow state), 26 ``Q_engine`` (N m at the main-rotor shaft).

    e = Omega_ref - Omega,  Omega_ref = Omega_0 * throttle / 100
    dOmega/dt = (Q_e - Q_load) / J_drive,  Q_load = Q_MR + gear * Q_TR + Q_acc
    dw_f/dt   = K_g2 e + K_g1 de/dt            (PI part, integrating form)
    w_cmd     = clamp(w_f + K_g3 de/dt, 0, P_max / K_E)   (derivative part, algebraic)
    dQ_e/dt   = (K_E w_cmd / Omega - Q_e) / tau_e

so that the fuel flow delivered is K_g1 e + K_g2 int e + K_g3 de/dt, lagged by the engine
(tau_e). The derivative term is what keeps the loop stable with the 1.25 s lag (without it
the characteristic cubic fails the Routh test). The T700 load-demand (collective)
feed-forward is not modelled: the integral action recovers Omega instead. In trim
dw_f/dt = 0 and dOmega/dt = 0 force Omega = Omega_ref (isochronous governor).

Drive-train inertia J_drive (docs/uh60.md §2.8 [EST]) is derived from the blade data in
``airframe_data.drive_inertia_kgm2``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from plant_sim.uh60.airframe_data import p_index

_KE, _KG1, _KG2, _KG3 = p_index("EN_KE"), p_index("EN_KG1"), p_index("EN_KG2"), p_index("EN_KG3")
_TAU, _PMAX, _QACC, _J = p_index("EN_TAU"), p_index("EN_PMAX"), p_index("EN_QACC"), p_index("EN_J")
_OREF = p_index("EN_OMEGA_REF")


@njit(cache=True)
def engine_deriv(
    omega: float,
    w_f: float,
    q_e: float,
    q_mr: float,
    q_tr_shaft: float,
    throttle_pct: float,
    P: np.ndarray,
    out: np.ndarray,
) -> None:
    """``q_mr`` main-rotor aerodynamic torque, ``q_tr_shaft`` = gear * Q_TR (N m at the
    main-rotor shaft). ``out``: 0 dOmega/dt, 1 dw_f/dt, 2 dQ_e/dt, 3 engine power (W),
    4 delivered fuel flow (kg/s), 5 Q_load (N m)."""
    out[0], out[1], out[2], out[3], out[4], out[5] = engine_deriv_sc(
        omega, w_f, q_e, q_mr, q_tr_shaft, throttle_pct, P
    )


@njit(cache=True, inline="always")
def engine_deriv_sc(
    omega: float,
    w_f: float,
    q_e: float,
    q_mr: float,
    q_tr_shaft: float,
    throttle_pct: float,
    P: np.ndarray,
) -> tuple[float, ...]:
    """:func:`engine_deriv`, returning ``out`` as a tuple."""
    q_load = q_mr + q_tr_shaft + P[_QACC]
    om_dot = (q_e - q_load) / P[_J]
    e = P[_OREF] * throttle_pct / 100.0 - omega
    e_dot = -om_dot
    wf_dot = P[_KG2] * e + P[_KG1] * e_dot
    w_max = P[_PMAX] / P[_KE]
    w_cmd = min(max(w_f + P[_KG3] * e_dot, 0.0), w_max)
    # anti-windup: hold the integrator at the limits
    if (w_f >= w_max and wf_dot > 0.0) or (w_f <= 0.0 and wf_dot < 0.0):
        wf_dot = 0.0
    om = omega if omega > 1.0 else 1.0
    return om_dot, wf_dot, (P[_KE] * w_cmd / om - q_e) / P[_TAU], q_e * omega, w_cmd, q_load
