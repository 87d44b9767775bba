"""Linearisation of the UH-60 about a trim, full order and quasi-static (8 states).

Method (docs/uh60.md §1, "Linearise", after J-GenHel ``linearize.jl``): the rotor hub
loads depend on the airframe accelerations, so the model is implicit,
``xdot = F(x, xdot, u)``. Central differences give ``F_x``, ``F_xdot`` and ``F_u``; with
``M = I - F_xdot`` the linear model is ``A = M^-1 F_x``, ``B = M^-1 F_u``. Each Jacobian is
averaged over ``naz`` blade azimuths spread over one blade passage (2 pi / NB), the same
averaging the trim uses, so the periodic 4/rev content drops out. Perturbation sizes are
``rel_step`` times a per-state scale.

Quasi-static model: the rotor (flap, inflow), tail-rotor inflow and engine states are
residualised (their derivatives set to zero), leaving u v w p q r phi theta driven by the
four sticks; heading and position do not feed back and are dropped. Derivatives
``Lp ... Nr`` (1/s) and the control sensitivities ``L_lat, M_lon, N_ped`` (rad/s^2 per %)
are read from its rows.

Pitch-bias actuator (``plant_sim.uh60.pba``, on by default): the inputs are the pilot's
sticks and the actuator is closed around the airframe at its steady law (pitch attitude,
pitch rate and, above 80 kt, airspeed feedback into the longitudinal input); its hold, lag
(0.1 s) and rate limit are not states of the linear model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from plant_sim.uh60 import states as S

if TYPE_CHECKING:
    from plant_sim.uh60.model import UH60Model

# the 27 dynamic states (azimuth excluded)
DYN = list(range(S.N_DYN))
QS_STATES = [S.IU, S.IV, S.IW, S.IP, S.IQ, S.IR, S.IPHI, S.ITHETA]
QS_FAST = [i for i in range(S.IB0, S.IQENG + 1)]  # flap, inflow, tail inflow, engine
STICKS = [S.ULAT, S.ULON, S.UCOL, S.UPED]

# per-state perturbation scale (SI): velocities m/s, rates rad/s, angles rad, position m,
# flap rad, flap rates rad/s, inflow (-), rotor speed rad/s, fuel flow kg/s, torque N m
_SCALE = np.array(
    [1.0, 1.0, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 1.0, 1.0, 1.0,
     0.01, 0.01, 0.01, 0.01, 0.3, 0.3, 0.3, 0.3,
     0.01, 0.01, 0.01, 0.01, 1.0, 0.01, 1000.0]
)  # fmt: skip
_USCALE = np.array([1.0, 1.0, 1.0, 1.0, 1.0])  # percent


@dataclass(frozen=True)
class LinearModel:
    A: np.ndarray  # (27, 27)
    B: np.ndarray  # (27, 5)
    states: tuple[str, ...]
    inputs: tuple[str, ...]
    eigenvalues: np.ndarray
    A_qs: np.ndarray  # (8, 8)
    B_qs: np.ndarray  # (8, 4)
    qs_states: tuple[str, ...]
    qs_inputs: tuple[str, ...]
    derivatives: dict[str, float]


def _avg_deriv(
    model: UH60Model,
    x: np.ndarray,
    u: np.ndarray,
    xdot: np.ndarray,
    wind_N: np.ndarray | None,
    alt_m: float,
    azimuths: np.ndarray,
    pba: bool = False,
) -> np.ndarray:
    acc = np.zeros(S.N_X)
    if pba:  # the pitch-bias actuator at its steady law, on the state (module docstring)
        from plant_sim.atmosphere import isa
        from plant_sim.uh60.trim import pba_lon_pct

        u = u.copy()
        u[S.ULON] += pba_lon_pct(model, x, wind_N, isa(float(alt_m))[0])
    for az in azimuths:
        xa = x.copy()
        xa[S.IAZ] = az
        acc += model.deriv(xa, u, wind_N=wind_N, xdot_prev=xdot, alt_m=alt_m)[0]
    return acc / len(azimuths)


def linearize(
    model: UH60Model,
    x0: np.ndarray,
    u0: np.ndarray,
    *,
    alt_m: float,
    wind_N: np.ndarray | None = None,
    naz: int = 10,
    rel_step: float = 0.01,
    n_blades: int = 4,
    pba: bool | None = None,
) -> LinearModel:
    """Linearise ``model`` (``deriv(x, u, wind_N, xdot_prev, alt_m)``) about (x0, u0);
    ``u0`` is the pilot's stick. ``pba`` (default: the model's ``pba.enabled``, off for a
    model without one): the pitch-bias actuator acts at its steady law."""
    if pba is None:
        pb = getattr(model, "pba", None)
        pba = bool(pb is not None and pb.enabled)
    x0 = np.asarray(x0, dtype=float)
    u0 = np.asarray(u0, dtype=float)
    azimuths = np.arange(naz) * (2.0 * np.pi / n_blades) / naz
    xdot0 = _avg_deriv(model, x0, u0, np.zeros(S.N_X), wind_N, alt_m, azimuths, pba)
    # fixed point for the acceleration-dependent loads
    for _ in range(3):
        xdot0 = _avg_deriv(model, x0, u0, xdot0, wind_N, alt_m, azimuths, pba)
    n = S.N_DYN
    Fx = np.zeros((n, n))
    Fxd = np.zeros((n, n))
    Fu = np.zeros((n, S.N_U))
    for j in range(n):
        h = rel_step * _SCALE[j]
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        fp = _avg_deriv(model, xp, u0, xdot0, wind_N, alt_m, azimuths, pba)
        fm = _avg_deriv(model, xm, u0, xdot0, wind_N, alt_m, azimuths, pba)
        Fx[:, j] = (fp[:n] - fm[:n]) / (2 * h)
        dp, dm = xdot0.copy(), xdot0.copy()
        dp[j] += h
        dm[j] -= h
        fp = _avg_deriv(model, x0, u0, dp, wind_N, alt_m, azimuths, pba)
        fm = _avg_deriv(model, x0, u0, dm, wind_N, alt_m, azimuths, pba)
        Fxd[:, j] = (fp[:n] - fm[:n]) / (2 * h)
    for j in range(S.N_U):
        h = rel_step * _USCALE[j] * 10.0  # 0.1 % of travel
        up, um = u0.copy(), u0.copy()
        up[j] += h
        um[j] -= h
        fp = _avg_deriv(model, x0, up, xdot0, wind_N, alt_m, azimuths, pba)
        fm = _avg_deriv(model, x0, um, xdot0, wind_N, alt_m, azimuths, pba)
        Fu[:, j] = (fp[:n] - fm[:n]) / (2 * h)
    M = np.eye(n) - Fxd
    A = np.linalg.solve(M, Fx)
    B = np.linalg.solve(M, Fu)
    A_qs, B_qs = quasi_static(A, B)
    d = _derivatives(A_qs, B_qs)
    return LinearModel(
        A=A,
        B=B,
        states=S.STATE_NAMES[: S.N_DYN],
        inputs=S.INPUT_NAMES,
        eigenvalues=np.linalg.eigvals(A),
        A_qs=A_qs,
        B_qs=B_qs,
        qs_states=tuple(S.STATE_NAMES[i] for i in QS_STATES),
        qs_inputs=tuple(S.INPUT_NAMES[i] for i in STICKS),
        derivatives=d,
    )


def quasi_static(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Residualise the fast states (flap, inflow, engine): xdot_f = 0."""
    s, f = QS_STATES, QS_FAST
    Ass, Asf = A[np.ix_(s, s)], A[np.ix_(s, f)]
    Afs, Aff = A[np.ix_(f, s)], A[np.ix_(f, f)]
    Bs, Bf = B[np.ix_(s, STICKS)], B[np.ix_(f, STICKS)]
    K = np.linalg.solve(Aff, np.hstack([Afs, Bf]))
    A_qs = Ass - Asf @ K[:, : len(s)]
    B_qs = Bs - Asf @ K[:, len(s) :]
    return A_qs, B_qs


def _derivatives(A_qs: np.ndarray, B_qs: np.ndarray) -> dict[str, float]:
    ip, iq, ir = 3, 4, 5
    return {
        "Lp": float(A_qs[ip, ip]), "Lq": float(A_qs[ip, iq]), "Lr": float(A_qs[ip, ir]),
        "Mp": float(A_qs[iq, ip]), "Mq": float(A_qs[iq, iq]), "Mr": float(A_qs[iq, ir]),
        "Np": float(A_qs[ir, ip]), "Nq": float(A_qs[ir, iq]), "Nr": float(A_qs[ir, ir]),
        "L_lat": float(B_qs[ip, 0]), "M_lon": float(B_qs[iq, 1]), "N_ped": float(B_qs[ir, 3]),
    }  # fmt: skip
