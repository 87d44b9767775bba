"""ISA atmosphere (troposphere, 0-11 km), SI.

Source: ICAO Standard Atmosphere (Doc 7488): T0 = 288.15 K, p0 = 101325 Pa,
lapse rate 0.0065 K/m, R = 287.05287 J/(kg K), gamma = 1.4, g0 = 9.80665 m/s^2.
Sutherland viscosity (mu_ref = 1.458e-6 kg/(m s K^0.5), S = 110.4 K).
Check: 1000 m gives rho = 1.1116 kg/m^3, a = 336.4 m/s (docs/uh60.md §2.9).
"""

from __future__ import annotations

import math

from numba import njit

T0_K = 288.15
P0_PA = 101325.0
LAPSE_K_M = 0.0065
R_AIR = 287.05287
GAMMA = 1.4
G0 = 9.80665
_EXP = G0 / (R_AIR * LAPSE_K_M)


@njit(cache=True)
def isa(alt_m: float) -> tuple[float, float, float, float, float]:
    """Return (rho kg/m^3, p Pa, T K, speed of sound m/s, kinematic viscosity m^2/s)
    at geometric altitude ``alt_m`` (clamped to 0..11000 m)."""
    h = min(max(alt_m, 0.0), 11000.0)
    T = T0_K - LAPSE_K_M * h
    p = P0_PA * (T / T0_K) ** _EXP
    rho = p / (R_AIR * T)
    a = math.sqrt(GAMMA * R_AIR * T)
    mu = 1.458e-6 * T**1.5 / (T + 110.4)
    return rho, p, T, a, mu / rho
