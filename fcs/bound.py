"""The paper's docking-performance guarantee (section IV, eqs. 14-16).

With K_P, K_D positive definite, ||xddot_D - xddot_D*|| < delta_D and
||(Rddot* - Rddot) xbar|| < delta_R, every error trajectory E = (e, edot) of eq. 13 enters and
stays in the invariant set

    Lambda = { E : V(E) < (delta_D + delta_R)^2 / 2 * (smax(K_P) / smin(K_P)^2 + 1 / smin(K_D)^2) }

(eq. 16; ``lyapunov_level`` below), and outside Lambda ||e|| > (delta_D + delta_R) / smin(K_P),
the docking-error bound the paper draws in Fig. 8 (``e_norm_bound_m``). smin/smax are the
extreme singular values. With the paper's gains (K_P = diag(0.41, 0.37, 35),
K_D = diag(0.75, 0.75, 8.8)) and delta_D = 0.18, delta_R = 0.51 m/s^2 the bound is
0.69 / 0.37 = 1.865 m.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from link.params import ParamError

PAPER_KP: tuple[float, float, float] = (0.41, 0.37, 35.0)  # docs/design.md "Gains"
PAPER_KD: tuple[float, float, float] = (0.75, 0.75, 8.8)
PAPER_DELTA_D_M_S2 = 0.18  # paper section VI-B
PAPER_DELTA_R_M_S2 = 0.51


@dataclass(frozen=True, slots=True)
class Bound:
    e_norm_bound_m: float
    lyapunov_level: float
    sigma_min_kp: float
    sigma_max_kp: float
    sigma_min_kd: float
    delta_D_m_s2: float
    delta_R_m_s2: float


def gain_matrix(name: str, k: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """A 3 x 3 gain from a diagonal (3,) or a full (3, 3); ParamError unless symmetric
    positive definite (the paper's K_P, K_D > 0)."""
    a = np.asarray(k, dtype=float)
    if a.shape == (3,):
        a = np.diag(a)
    if a.shape != (3, 3):
        raise ParamError(name, f"expected 3 numbers or a 3 x 3 matrix, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ParamError(name, "contains a non-finite number")
    if not np.allclose(a, a.T, rtol=0.0, atol=1e-12 * max(1.0, float(np.abs(a).max()))):
        raise ParamError(name, "is not symmetric")
    if float(np.linalg.eigvalsh(a).min()) <= 0.0:
        raise ParamError(name, "is not positive definite")
    return a


def docking_bound(
    kp: npt.ArrayLike = PAPER_KP,
    kd: npt.ArrayLike = PAPER_KD,
    delta_D_m_s2: float = PAPER_DELTA_D_M_S2,
    delta_R_m_s2: float = PAPER_DELTA_R_M_S2,
) -> Bound:
    """eq. 16: the level of V bounding Lambda and the bound on ||e|| (see module doc)."""
    KP = gain_matrix("kp", kp)
    KD = gain_matrix("kd", kd)
    for name, d in (("delta_d", delta_D_m_s2), ("delta_r", delta_R_m_s2)):
        if not (d >= 0.0 and np.isfinite(d)):
            raise ParamError(name, f"must be a finite number >= 0, got {d!r}")
    s_kp = np.linalg.svd(KP, compute_uv=False)
    s_kd = np.linalg.svd(KD, compute_uv=False)
    smin_p, smax_p, smin_d = float(s_kp.min()), float(s_kp.max()), float(s_kd.min())
    d = float(delta_D_m_s2) + float(delta_R_m_s2)
    level = 0.5 * d * d * (smax_p / smin_p**2 + 1.0 / smin_d**2)
    return Bound(
        d / smin_p, level, smin_p, smax_p, smin_d, float(delta_D_m_s2), float(delta_R_m_s2)
    )


def lyapunov_value(
    e: npt.ArrayLike, e_dot: npt.ArrayLike, kp: npt.ArrayLike, kd: npt.ArrayLike, eps: float = 0.0
) -> float:
    """V(E) of eq. 14 with the proof's choice Q1 = K_P + eps K_D, Q3 = eps I, Q4 = I."""
    KP = gain_matrix("kp", kp)
    KD = gain_matrix("kd", kd)
    ev = np.asarray(e, dtype=float)
    edv = np.asarray(e_dot, dtype=float)
    Q1 = KP + eps * KD
    return float(0.5 * ev @ Q1 @ ev + 0.5 * edv @ edv + eps * ev @ edv)
