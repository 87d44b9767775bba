"""UH-60A primary servos: a second-order lag between the flight controls and the main rotor.

Reference: Howlett, *UH-60A Black Hawk Engineering Simulation Program*, NASA CR-166309
(1981), the primary servo dynamics as quoted in docs/validation.md:

    servo(s) / input(s) = 1 / (0.00114 s^2 + 0.0473 s + 1)

(natural frequency 29.6 rad/s, damping ratio 0.70; -3 deg of phase at 1 rad/s, -28 deg at
10 rad/s). The three primary servos act on the mixer's outputs; the mixer is linear and the
three lags are equal, so the same lag on the lateral, longitudinal and collective inputs
(the pilot's stick plus the pitch-bias actuator, which acts ahead of them) is the same
thing. The tail-rotor servo is not modelled (no source for its dynamics here): the pedal
reaches the tail rotor at once, as before.

Off by default (``PlantConfig.servos``): the FCS as shipped was tuned on a plant without
them. With them it needs its servo compensation and the predictive law's attitude loops at
5 rad/s (``--servos``), and its vertical channel is still short of margin (docs/turbulence.md,
"Actuator dynamics"). The plant core (``plant_sim.plant.PlantCore``) holds the controls over each
control period, so the servos are advanced over the period by the exact solution of the
linear lag with the period's command held, and the airframe gets their mean position over
the period (exact too: the lag's state augmented with its integral).
"""

from __future__ import annotations

import functools

import numpy as np
import numpy.typing as npt
from scipy.linalg import expm

SERVO_A_S2 = 0.00114  # s^2 coefficient of the denominator (CR-166309)
SERVO_B_S = 0.0473  # s coefficient
N_CHANNELS = 3  # lateral, longitudinal, collective (stick order of plant_sim.uh60.states)


@functools.lru_cache(maxsize=8)
def _matrices(
    period_s: float, a_s2: float, b_s: float
) -> tuple[float, float, float, float, float, float, float, float, float]:
    """The exact one-period solution (module doc), as plain floats: (phi00, phi01, phi10,
    phi11, gam0, gam1, mean_y, mean_yd, mean_u)."""
    # z = (y, ydot, integral of y, u held): dz/dt = M z
    M = np.zeros((4, 4))
    M[0, 1] = 1.0
    M[1, 0] = -1.0 / a_s2
    M[1, 1] = -b_s / a_s2
    M[1, 3] = 1.0 / a_s2
    M[2, 0] = 1.0
    E = expm(M * period_s)
    return (
        float(E[0, 0]), float(E[0, 1]), float(E[1, 0]), float(E[1, 1]),
        float(E[0, 3]), float(E[1, 3]),
        float(E[2, 0]) / period_s, float(E[2, 1]) / period_s, float(E[2, 3]) / period_s,
    )  # fmt: skip


class PrimaryServos:
    """The three primary servos over a fixed control period ``period_s`` (module doc)."""

    def __init__(self, period_s: float, a_s2: float = SERVO_A_S2, b_s: float = SERVO_B_S):
        if not (period_s > 0.0 and a_s2 > 0.0 and b_s > 0.0):
            raise ValueError("servos: period and coefficients must be positive")
        self._m = _matrices(float(period_s), float(a_s2), float(b_s))
        self.y = [0.0] * N_CHANNELS  # positions, percent
        self.yd = [0.0] * N_CHANNELS  # rates, percent/s

    def reset(self, u0: npt.ArrayLike) -> None:
        """At rest at ``u0`` (the trim's inputs, percent)."""
        u = np.asarray(u0, dtype=float)
        self.y = [float(u[i]) for i in range(N_CHANNELS)]
        self.yd = [0.0] * N_CHANNELS

    def step(self, u: npt.ArrayLike) -> npt.NDArray[np.float64]:
        """Advance over one period with ``u`` held; the servos' mean position over it."""
        p00, p01, p10, p11, g0, g1, my, myd, mu = self._m
        uu = np.asarray(u, dtype=float)
        mean = np.empty(N_CHANNELS)
        for i in range(N_CHANNELS):
            ui, y, yd = float(uu[i]), self.y[i], self.yd[i]
            mean[i] = my * y + myd * yd + mu * ui
            self.y[i] = p00 * y + p01 * yd + g0 * ui
            self.yd[i] = p10 * y + p11 * yd + g1 * ui
        return mean
