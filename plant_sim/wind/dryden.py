"""Dryden turbulence, MIL-F-8785C, as a frozen field along the flight path.

References: docs/drogue.md §5.1 (MIL-F-8785C §3.7 / MIL-HDBK-1797 spectra; sigma table of
MIL-F-8785C Fig. 7 as coded in JSBSim FGWinds.cpp; scale lengths; pitfalls).

Spatial spectra (Omega in rad/m, one-sided in the MIL convention):

    Phi_u(Omega) = sigma_u^2 (2 L_u / pi) / (1 + (L_u Omega)^2)
    Phi_v(Omega) = sigma_v^2 (L_v / pi) (1 + 3 (L_v Omega)^2) / (1 + (L_v Omega)^2)^2   (w alike)

Frozen field (Taylor): the gust is a function of the air-mass coordinate xi along the flight
direction only. It is generated ONCE on a uniform grid in xi with the exact discrete
equivalents of the forming filters (u: AR(1) with a = exp(-dx/L); v, w: the two-state
filter (1 + sqrt(3) L s)/(1 + L s)^2 discretised by the matrix exponential and Van Loan's
noise covariance), started from the stationary distribution (no transient), then evaluated
anywhere by linear interpolation (:func:`gust_at`, njit). Same seed -> same field.

Intensities and scales by altitude h (ft inside this module only, converted at the edge):

* h <= 1000 ft: L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2; sigma_w = 0.1 W20,
  sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4; W20 = 15 / 30 / 45 kt for
  light / moderate / severe.
* h >= 2000 ft: L_u = L_v = L_w = 1750 ft (533.4 m); sigma_u = sigma_v = sigma_w from the
  probability-of-exceedance table (POE 1e-2 light, 1e-3 moderate, 1e-5 severe).
* 1000-2000 ft: linear blend of the two.
At 1000 m (3281 ft): sigma = 2.22 / 3.16 / 6.62 m/s, L = 533.4 m (docs/drogue.md §5.1).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import scipy.linalg as sla
from numba import njit

FT = 0.3048
KT = 0.514444
# MIL-F-8785C Fig. 7 (JSBSim FGWinds.cpp POE table rows 3, 4, 6), sigma in ft/s at these
# altitudes (ft); docs/drogue.md §5.1 quotes these five columns. Above 15000 ft: held constant.
POE_ALT_FT = np.array([500.0, 1750.0, 3750.0, 7500.0, 15000.0])
POE_SIGMA_FT_S = {
    "light": np.array([6.6, 6.9, 7.4, 6.7, 4.6]),
    "moderate": np.array([8.6, 9.6, 10.6, 10.1, 8.0]),
    "severe": np.array([15.6, 17.6, 23.0, 23.6, 22.1]),
}
W20_KT = {"light": 15.0, "moderate": 30.0, "severe": 45.0}
L_HIGH_FT = 1750.0


def _low(h_ft: float, severity: str) -> tuple[np.ndarray, np.ndarray]:
    h = max(h_ft, 10.0)
    k = 0.177 + 0.000823 * h
    L = np.array([h / k**1.2, h / k**1.2, h])
    sw = 0.1 * W20_KT[severity] * KT / FT  # ft/s
    s = np.array([sw / k**0.4, sw / k**0.4, sw])
    return s, L


def _high(h_ft: float, severity: str) -> tuple[np.ndarray, np.ndarray]:
    s = float(np.interp(h_ft, POE_ALT_FT, POE_SIGMA_FT_S[severity]))
    return np.full(3, s), np.full(3, L_HIGH_FT)


def sigma_and_scale(alt_m: float, severity: str) -> tuple[np.ndarray, np.ndarray]:
    """(sigma_uvw m/s (3,), L_uvw m (3,)) of MIL-F-8785C Dryden at altitude ``alt_m``."""
    if severity not in W20_KT:
        raise ValueError(f"severity {severity!r}")
    h = alt_m / FT
    if h <= 1000.0:
        s, L = _low(h, severity)
    elif h >= 2000.0:
        s, L = _high(h, severity)
    else:
        f = (h - 1000.0) / 1000.0
        s0, L0 = _low(1000.0, severity)
        s1, L1 = _high(2000.0, severity)
        s, L = (1 - f) * s0 + f * s1, (1 - f) * L0 + f * L1
    return s * FT, L * FT


@lru_cache(maxsize=64)
def _lateral_filter(L: float, dx: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Exact discretisation of x' = A x + B n (spatial), y = C x for (1+sqrt3 L s)/(1+L s)^2.
    Returns Ad, chol(Qd), C (unit output variance), stationary covariance P. Cached: the same
    (L, dx) in every run of a campaign (the matrix exponential and the Lyapunov solve were a
    tenth of a light-turbulence run); the arrays are returned read-only."""
    A = np.array([[0.0, 1.0], [-1.0 / L**2, -2.0 / L]])
    B = np.array([[0.0], [1.0 / L**2]])
    C = np.array([1.0, math.sqrt(3.0) * L])
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    C = C / math.sqrt(float(C @ P @ C))
    # Van Loan: exp([[-A, BB^T],[0, A^T]] dx) -> Qd = F22^T F12
    M = np.zeros((4, 4))
    M[:2, :2] = -A
    M[:2, 2:] = B @ B.T
    M[2:, 2:] = A.T
    F = sla.expm(M * dx)
    Ad = F[2:, 2:].T
    Qd = Ad @ F[:2, 2:]
    Qd = 0.5 * (Qd + Qd.T)
    out = (Ad, np.linalg.cholesky(Qd + 1e-30 * np.eye(2)), C, P)
    for a in out:
        a.setflags(write=False)
    return out


def frozen_field(
    rng: np.random.Generator, sigma: np.ndarray, L: np.ndarray, dx: float, n: int
) -> np.ndarray:
    """Gust field (n, 3): columns u (along the flight direction), v (right), w (down), m/s,
    sampled every ``dx`` metres of air-mass coordinate."""
    out = np.empty((n, 3))
    # u: AR(1), exact
    a = math.exp(-dx / L[0])
    nz = rng.standard_normal(n)
    out[:, 0] = _run_ar1(a, sigma[0] * math.sqrt(1.0 - a * a), sigma[0] * nz[0], nz)
    for col in (1, 2):
        Ad, Lq, C, P = _lateral_filter(float(L[col]), float(dx))
        x = np.linalg.cholesky(P) @ rng.standard_normal(2)
        nz = rng.standard_normal((n, 2))
        out[:, col] = _run_ar2(Ad, Lq, C * sigma[col], x, nz)
    return out


@njit(cache=True)
def _run_ar1(a: float, b: float, u0: float, nz: np.ndarray) -> np.ndarray:
    """u_0 = u0, u_k = a u_(k-1) + b nz_k (the along-track gust's exact AR(1))."""
    n = nz.shape[0]
    y = np.empty(n)
    u = u0
    y[0] = u
    for k in range(1, n):
        u = a * u + b * nz[k]
        y[k] = u
    return y


@njit(cache=True)
def _run_ar2(
    Ad: np.ndarray, Lq: np.ndarray, C: np.ndarray, x0: np.ndarray, nz: np.ndarray
) -> np.ndarray:
    n = nz.shape[0]
    y = np.empty(n)
    x0_, x1_ = x0[0], x0[1]
    for k in range(n):
        y[k] = C[0] * x0_ + C[1] * x1_
        w0 = Lq[0, 0] * nz[k, 0]
        w1 = Lq[1, 0] * nz[k, 0] + Lq[1, 1] * nz[k, 1]
        a0 = Ad[0, 0] * x0_ + Ad[0, 1] * x1_ + w0
        a1 = Ad[1, 0] * x0_ + Ad[1, 1] * x1_ + w1
        x0_, x1_ = a0, a1
    return y


@njit(cache=True)
def gust_at(xi: float, grid: np.ndarray, xi0: float, dx: float, out: np.ndarray) -> None:
    """Linear interpolation of the frozen field at air-mass coordinate ``xi`` (m) into
    ``out`` (3,) = (u, v, w); held at the end values outside the grid."""
    n = grid.shape[0]
    s = (xi - xi0) / dx
    if s <= 0.0:
        for k in range(3):
            out[k] = grid[0, k]
        return
    if s >= n - 1:
        for k in range(3):
            out[k] = grid[n - 1, k]
        return
    i = int(s)
    f = s - i
    for k in range(3):
        out[k] = (1.0 - f) * grid[i, k] + f * grid[i + 1, k]
