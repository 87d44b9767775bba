"""The primary servos (plant_sim.uh60.servos; CR-166309's 1 / (0.00114 s^2 + 0.0473 s + 1),
docs/validation.md): the period's mean position against a fine integration of the same
lag, unity gain at rest, and the plant's inputs passing through them when they are on."""

from __future__ import annotations

import dataclasses

import numpy as np

from link.messages import ActuatorCommand
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from plant_sim.uh60 import states as S
from plant_sim.uh60.servos import SERVO_A_S2, SERVO_B_S, PrimaryServos


def _fine(u0: float, u1: float, T: float, n: int, sub: int = 2000) -> list[float]:
    """Mean of y over each period: RK4 of a y'' + b y' + y = u with 2000 steps a period."""
    y, yd, h, out = u0, 0.0, T / sub, []
    f = lambda y_, yd_: (yd_, (u1 - y_ - SERVO_B_S * yd_) / SERVO_A_S2)  # noqa: E731
    for _ in range(n):
        acc = 0.0
        for _ in range(sub):
            k1 = f(y, yd)
            k2 = f(y + 0.5 * h * k1[0], yd + 0.5 * h * k1[1])
            k3 = f(y + 0.5 * h * k2[0], yd + 0.5 * h * k2[1])
            k4 = f(y + h * k3[0], yd + h * k3[1])
            y_new = y + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            yd = yd + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            acc += 0.5 * (y + y_new) * h
            y = y_new
        out.append(acc / T)
    return out


def test_the_period_mean_is_the_lags() -> None:
    T = 0.01
    sv = PrimaryServos(T)
    sv.reset([40.0, 50.0, 60.0])
    got = [sv.step([50.0, 50.0, 60.0])[0] for _ in range(30)]
    ref = _fine(40.0, 50.0, T, 30)
    # the trapezoid mean of a 5 us RK4 integration: both agree to far below 1e-4 %
    assert np.allclose(got, ref, atol=1e-5)
    # a 10 % step: 1.6 % reached in the first period, 95 % after 0.1 s (wn 29.6, zeta 0.70)
    assert 40.0 < got[0] < 41.0 and got[9] > 49.0
    # the other channels, at rest at their input, stay there
    assert np.allclose(sv.step([50.0, 50.0, 60.0])[1:], [50.0, 60.0], atol=1e-9)


def test_the_plant_flies_its_inputs_through_the_servos() -> None:
    draw = draw_run(0, 0)
    on = PlantCore(PlantConfig(servos=True))
    off = PlantCore(PlantConfig())
    on.reset(draw)
    off.reset(draw)
    u = on.u_trim
    cmd = ActuatorCommand(time_us=0, step=0, lat_pct=float(u[S.ULAT]),
                          lon_pct=float(u[S.ULON]), col_pct=float(u[S.UCOL]) + 5.0,
                          ped_pct=float(u[S.UPED]), throttle_pct=100.0)  # fmt: skip
    cols_on, cols_off = [], []
    for k in range(20):
        c = dataclasses.replace(cmd, time_us=k * 10_000, step=k)
        on.step(c)
        off.step(c)
        cols_on.append(float(on.u_eff[S.UCOL]))
        cols_off.append(float(off.u_eff[S.UCOL]))
    target = float(u[S.UCOL]) + 5.0
    assert all(abs(c - target) < 1e-9 for c in cols_off)  # without them: at once
    assert cols_on[0] < float(u[S.UCOL]) + 0.2  # with them: the lag's first period
    # zeta 0.70: a 4.6 % overshoot, peaking near 0.15 s; within 3 % of the step at 0.2 s
    over = (max(cols_on) - target) / 5.0
    assert 0.03 < over < 0.06 and abs(cols_on[-1] - target) < 0.03 * 5.0
