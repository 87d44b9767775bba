"""Controls chain of the UH-60: stick percent -> inches -> linkage -> mixer -> swashplate
-> blade angles (docs/uh60.md §2.7, [JGH] ``control_mixing.jl``).

Inputs (percent of travel, stick convention of the reference chain; collective 0 = full
down): ``u[0] lat, u[1] lon, u[2] col, u[3] ped`` (``u[4]`` throttle is not used here).
Outputs (rad, before the swashplate phase, which the rotor kernel applies):
``theta0`` collective at the root (the twist table is zero inboard of 0.15 R),
``theta1c``, ``theta1s`` (blade pitch = theta0 + theta1c cos(psi + dsp) + theta1s sin(psi + dsp)
+ twist, psi = 0 aft), and ``theta_tr`` the tail-rotor collective command (before the
tail rotor's delta3 and bias). The chain is linear:

    servo = MIX @ (k * u[:4]),  k = in/% * linkage gain
    [theta1c, theta1s, theta0] = SWASH @ servo[:3] + bias,  cyclic rows times ``cyclic_sign``
    theta_tr = TRGAIN * servo[3] + TRBIAS
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from plant_sim.uh60.airframe_data import AF_CTRL_BIAS, AF_P, Airframe, p_index, pack_airframe

_TRGAIN = p_index("CT_TRGAIN")
_TRBIAS = p_index("CT_TRBIAS")
_CYCSIGN = p_index("CT_CYCSIGN")
_D2R = math.pi / 180.0


@njit(cache=True)
def blade_angles(
    u: np.ndarray,
    P: np.ndarray,
    ctrl_k: np.ndarray,
    ctrl_mix: np.ndarray,
    ctrl_swash: np.ndarray,
    ctrl_bias: np.ndarray,
    out: np.ndarray,
) -> None:
    """Fill ``out[0:4]`` = theta0, theta1c, theta1s, theta_tr (rad) from stick ``u`` (%)."""
    out[0], out[1], out[2], out[3] = blade_angles_s(u, P, ctrl_k, ctrl_mix, ctrl_swash, ctrl_bias)


@njit(cache=True, inline="always")
def blade_angles_s(
    u: np.ndarray,
    P: np.ndarray,
    ctrl_k: np.ndarray,
    ctrl_mix: np.ndarray,
    ctrl_swash: np.ndarray,
    ctrl_bias: np.ndarray,
) -> tuple[float, float, float, float]:
    """(theta0, theta1c, theta1s, theta_tr) (rad) from stick ``u`` (%), as a tuple."""
    s0 = 0.0
    s1 = 0.0
    s2 = 0.0
    s3 = 0.0
    for j in range(4):
        v = ctrl_k[j] * u[j]
        s0 += ctrl_mix[0, j] * v
        s1 += ctrl_mix[1, j] * v
        s2 += ctrl_mix[2, j] * v
        s3 += ctrl_mix[3, j] * v
    th1c = ctrl_swash[0, 0] * s0 + ctrl_swash[0, 1] * s1 + ctrl_swash[0, 2] * s2 + ctrl_bias[0]
    th1s = ctrl_swash[1, 0] * s0 + ctrl_swash[1, 1] * s1 + ctrl_swash[1, 2] * s2 + ctrl_bias[1]
    th0 = ctrl_swash[2, 0] * s0 + ctrl_swash[2, 1] * s1 + ctrl_swash[2, 2] * s2 + ctrl_bias[2]
    sg = P[_CYCSIGN]
    return (th0 * _D2R, sg * th1c * _D2R, sg * th1s * _D2R,
            (P[_TRGAIN] * s3 + P[_TRBIAS]) * _D2R)  # fmt: skip


def blade_angles_deg(af: Airframe, u_pct: ArrayLike) -> dict[str, float]:
    """Python helper: blade angles in degrees for stick percent ``u_pct`` (4 or 5 values)."""
    P, k, mix, swash, bias = pack_airframe(af)[AF_P : AF_CTRL_BIAS + 1]  # the controls chain
    out = np.zeros(4)
    blade_angles(np.asarray(u_pct, dtype=np.float64), P, k, mix, swash, bias, out)
    d = np.degrees(out)
    return {"theta0": d[0], "theta1c": d[1], "theta1s": d[2], "tail": d[3]}


def stick_for_blade_angles(af: Airframe, theta_rad: ArrayLike) -> np.ndarray:
    """Inverse of the (linear) chain: stick % (lat, lon, col, ped) giving the blade angles
    ``theta_rad`` = (theta0, theta1c, theta1s, theta_tr)."""
    P, k, mix, swash, bias = pack_airframe(af)[AF_P : AF_CTRL_BIAS + 1]  # the controls chain
    out = np.zeros(4)
    base = np.zeros(4)
    blade_angles(np.zeros(5), P, k, mix, swash, bias, base)
    jac = np.zeros((4, 4))
    for j in range(4):
        uj = np.zeros(5)
        uj[j] = 1.0
        blade_angles(uj, P, k, mix, swash, bias, out)
        jac[:, j] = out - base
    stick: np.ndarray = np.linalg.solve(jac, np.asarray(theta_rad, dtype=np.float64) - base)
    return stick
