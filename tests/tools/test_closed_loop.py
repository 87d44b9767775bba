"""A short closed-loop docking on the full plant (run 0 of seed 0, the paper's scenario
of docs/design.md), once with each outer-loop law: the FCS cores flown in-process against
``plant_sim.plant.PlantCore`` by ``tools.closed_loop.fly_docking``.

Checks: the probe reaches the drogue plane; the closure rate at contact lies in the
0.5-2.6 m/s window of docs/drogue.md §8; the docking errors are those of the paper's
effect (the probe-aware law docks inside the 0.2 m success radius, the standard law's error
is the probe's displacement by the attitude change of the approach); the sticks do not
saturate; the vertical channel does not limit-cycle (the 3.5 Hz collective oscillation the
heave compensator of ``fcs.inner_loop`` removes); and each inner-loop channel's step
response on the full plant (the bandwidths documented in ``fcs.inner_loop``).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from plant_sim.runs import draw_run
from tools.closed_loop import fly_docking

CLOSURE_WINDOW_M_S = (0.5, 2.6)  # docs/drogue.md §8
SUCCESS_RADIUS_M = 0.2  # docs/design.md


@pytest.fixture(scope="module")
def runs() -> dict:
    return {c: fly_docking(draw_run(0, 0), c) for c in ("standard", "probe")}


@pytest.mark.parametrize("controller", ["standard", "probe"])
def test_docks_with_closure_in_window(runs: dict, controller: str) -> None:
    r = runs[controller]
    assert r.docked
    # the planner commands 1.5 m/s at contact; the along-track tracking error adds ~0.3 m/s
    lo, hi = CLOSURE_WINDOW_M_S
    assert lo <= r.closure_rate_m_s <= hi


def test_probe_aware_docks_inside_the_success_radius(runs: dict) -> None:
    # measured 0.01-0.08 m over seed 0's campaign; the 0.2 m success radius leaves room for
    # the plant model's refinements
    assert runs["probe"].error_m <= SUCCESS_RADIUS_M


def test_standard_error_is_the_attitude_displacement_of_the_probe(runs: dict) -> None:
    # The standard law regulates the CG: a pitch change between the start and the contact
    # moves the 9.4 m-forward probe (before the validation changes (docs/validation.md): ~1.2 deg,
    # 0.20-0.22 m, 20x the probe-aware law's error). With the pitch-bias actuator of
    # docs/validation.md (attitude feedback) and the GenHel rotor terms the approach of run 0
    # changes pitch by 0.03 deg only: measured 0.054 m (standard) and 0.041 m (probe-aware); over
    # the 100 runs of seed 7 0.080 m and 0.017 m. 0.4 m allows a 2.4 deg attitude change; the
    # probe-aware law, which sees the probe, must still do better.
    std, prb = runs["standard"], runs["probe"]
    assert std.error_m <= 0.4
    assert prb.error_m < std.error_m


@pytest.mark.parametrize("controller", ["standard", "probe"])
def test_sticks_unsaturated_and_no_limit_cycle(runs: dict, controller: str) -> None:
    h = runs[controller].history
    u = h["u_pct"]
    saturated = np.mean(np.any((u <= 0.0) | (u >= 100.0), axis=1))
    # measured 0: no stick reaches its stop. 1 % of the steps tolerates a brief touch.
    assert saturated <= 0.01
    # after the 0.5 s start transient, the collective moves < 0.8 %/step (10 ms); the 3.5 Hz
    # limit cycle of a heave loop without the compensator moved it ~10 %/step
    du = np.abs(np.diff(u[:, 2]))
    assert du[h["t_s"][1:] > 0.5].max() < 3.0


# ------------------------------------------------------------------ inner-loop channels
def _inner_step_response(channel: str, amp: float, t_end_s: float = 3.0) -> np.ndarray:
    """The inner loop alone on the full plant (paper scenario, no crosswind, 60 m behind the
    drogue so that nothing docks): a step of ``amp`` in phi_c or theta_c (rad) or in Zdot_c
    (m/s, closed through Zddot_c = K_dZ (Zdot_c - Zdot), the outer loop's rate gain) at
    t = 0.5 s. Returns rows (t, response - its value at the step, collective %)."""
    import dataclasses

    from fcs.inner_loop import InnerCommand, airspeed_kt, inner_reset, inner_step
    from fcs.params import load_params
    from fcs.schedule import Schedule
    from link.messages import ActuatorCommand
    from plant_sim.plant import PlantConfig, PlantCore

    prm = load_params()
    sched = Schedule.load()
    plant = PlantCore(PlantConfig(start_gap_m=60.0, max_time_s=t_end_s + 1.0))
    draw = dataclasses.replace(draw_run(0, 0), crosswind_kt=0.0, delta0_m=(0.0, 0.0, 0.0))
    own, _ = plant.reset(draw)
    eta0 = np.array(own.euler_rad)
    zdot0 = own.v_N_m_s[2]
    state = inner_reset(own.euler_rad, own.omega_B_rad_s, own.v_N_m_s)
    kdz = prm.outer.kd[2]
    rows = []
    y0 = None
    while own.time_us * 1e-6 < t_end_s:
        t = own.time_us * 1e-6
        s = amp if t >= 0.5 else 0.0
        y = {"phi": own.euler_rad[0], "theta": own.euler_rad[1], "zdot": own.v_N_m_s[2]}[channel]
        if t >= 0.5 and y0 is None:
            y0 = y
        cmd = InnerCommand(
            eta0[0] + (s if channel == "phi" else 0.0),
            eta0[1] + (s if channel == "theta" else 0.0),
            kdz * (zdot0 + (s if channel == "zdot" else 0.0) - own.v_N_m_s[2]),
            0.0,
        )
        v_air = np.array(own.v_air_B_m_s)
        model = sched.at(airspeed_kt(v_air))
        out, state = inner_step(
            state, cmd, own.euler_rad, own.omega_B_rad_s, v_air, own.v_N_m_s, model, prm.inner, 0.01
        )
        rows.append((t, y - (y0 if y0 is not None else y), out.u_pct[2]))
        own, _, _ = plant.step(ActuatorCommand(own.time_us, own.step, *out.u_pct, 100.0))
    return np.array(rows)


def _t63_and_overshoot(rows: np.ndarray, amp: float) -> tuple[float, float]:
    t, y = rows[:, 0], rows[:, 1] / amp
    post = t >= 0.5
    t63 = float(t[post][np.argmax(y[post] >= 0.632)] - 0.5)
    return t63, float(y[post].max() - 1.0)


@pytest.mark.parametrize(
    ("channel", "amp", "t63_range_s", "max_overshoot"),
    [
        # 2nd-order critically damped 3 rad/s command model: t63 = 2.15 / 3 = 0.72 s; the
        # feedback (3.5 / 4.5 rad/s) follows it closely (measured 0.55 s roll, 0.70 s pitch)
        ("phi", math.radians(2.0), (0.35, 1.0), 0.15),
        ("theta", math.radians(2.0), (0.45, 1.0), 0.15),
        # Zdot through K_dZ = 8.8: t63 ~ 1 / 8.8 = 0.11 s ideal, 0.14 s measured (16 %
        # overshoot from the heave lag); without the heave compensator this loop rings
        ("zdot", 1.0, (0.07, 0.3), 0.35),
    ],
)
def test_inner_loop_channel_steps_on_the_full_plant(
    channel: str, amp: float, t63_range_s: tuple[float, float], max_overshoot: float
) -> None:
    rows = _inner_step_response(channel, amp)
    t63, overshoot = _t63_and_overshoot(rows, amp)
    assert t63_range_s[0] <= t63 <= t63_range_s[1]
    assert overshoot <= max_overshoot
    # settled: within 5 % of the step over the last 0.5 s (the integrators remove the rest)
    late = rows[:, 0] > rows[-1, 0] - 0.5
    assert np.all(np.abs(rows[late, 1] / amp - 1.0) < 0.05)
    # no collective ringing once settled (the 3.5 Hz limit cycle swung it +-30 %)
    assert np.ptp(rows[late, 2]) < 3.0
