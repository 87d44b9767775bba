"""Servo compensation: the FCS's sticks passed through the inverse of a primary-servo model.

A plant with primary servos (``plant_sim.uh60.servos``, ``PlantConfig.servos``) moves the
main rotor's controls through 1 / (a s^2 + b s + 1) (CR-166309: a = 0.00114 s^2,
b = 0.0473 s; 29.6 rad/s, damping 0.70, -28 deg at 10 rad/s). The inner loops were designed
for controls that act at once; at the predictive law's 6 rad/s attitude loops the servos'
phase lag costs most of the docking in turbulence (docs/turbulence.md, "Actuator
dynamics"). The compensator puts the servo's inverse in front of it, made proper by a double
pole at 1 / tau:

    C(s) = (a s^2 + b s + 1) / (tau s + 1)^2

so servo x compensator = 1 / (tau s + 1)^2, a lag of 2 tau instead of b. Unity at DC. Tustin
at the FCS period, one biquad (transposed direct form II) per channel: lateral,
longitudinal and collective (the pedal's tail-rotor servo is not modelled). ``tau = 0``:
off (the sticks pass unchanged). Pure functions on tuples of floats; the FCS state carries
the six filter states (``fcs.core.FcsState.servo_comp``).
"""

from __future__ import annotations

N_CH = 3  # lateral, longitudinal, collective

Coeffs = tuple[float, float, float, float, float]  # b0, b1, b2, a1, a2 (a0 = 1)
CompState = tuple[float, float, float, float, float, float]  # (s1, s2) per channel


def comp_coeffs(a_s2: float, b_s: float, tau_s: float, dt_s: float) -> Coeffs:
    """The biquad of C(s) by the bilinear transform at period ``dt_s``."""
    K = 2.0 / dt_s
    K2 = K * K
    n0, n1, n2 = a_s2 * K2 + b_s * K + 1.0, 2.0 - 2.0 * a_s2 * K2, a_s2 * K2 - b_s * K + 1.0
    t2 = tau_s * tau_s * K2
    d0, d1, d2 = t2 + 2.0 * tau_s * K + 1.0, 2.0 - 2.0 * t2, t2 - 2.0 * tau_s * K + 1.0
    return (n0 / d0, n1 / d0, n2 / d0, d1 / d0, d2 / d0)


def comp_rest(c: Coeffs, u: tuple[float, ...]) -> CompState:
    """The states of a compensator at rest with input (and output) ``u``."""
    b0, _b1, b2, _a1, a2 = c
    out: list[float] = []
    for i in range(N_CH):
        out += [u[i] * (1.0 - b0), u[i] * (b2 - a2)]
    return (out[0], out[1], out[2], out[3], out[4], out[5])


def comp_step(
    c: Coeffs, s: CompState, u: tuple[float, ...]
) -> tuple[tuple[float, float, float], CompState]:
    """One period: the compensated first three sticks and the new states."""
    b0, b1, b2, a1, a2 = c
    y = [0.0, 0.0, 0.0]
    ns = [0.0] * 6
    for i in range(N_CH):
        x = u[i]
        yi = b0 * x + s[2 * i]
        ns[2 * i] = b1 * x - a1 * yi + s[2 * i + 1]
        ns[2 * i + 1] = b2 * x - a2 * yi
        y[i] = yi
    return (y[0], y[1], y[2]), (ns[0], ns[1], ns[2], ns[3], ns[4], ns[5])
