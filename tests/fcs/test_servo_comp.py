"""The FCS's servo compensation (fcs.servo_comp): ahead of the plant's primary servos
(plant_sim.uh60.servos, CR-166309's lag) the pair responds as 1 / (tau s + 1)^2; unity at
rest; off (tau 0) the FCS's sticks are untouched."""

from __future__ import annotations

import math

from fcs.servo_comp import comp_coeffs, comp_rest, comp_step
from plant_sim.uh60.servos import SERVO_A_S2, SERVO_B_S, PrimaryServos

DT = 0.01


def _pair_step(tau: float, n: int) -> list[float]:
    """A 10 % collective step through compensator and servos: the servos' period means."""
    c = comp_coeffs(SERVO_A_S2, SERVO_B_S, tau, DT)
    u0 = (40.0, 50.0, 50.0)
    s = comp_rest(c, u0)
    sv = PrimaryServos(DT)
    sv.reset(u0)
    out = []
    for _ in range(n):
        (_a, _b, y), s = comp_step(c, s, (40.0, 50.0, 60.0))
        out.append(float(sv.step((40.0, 50.0, y))[2]))
    return out


def test_at_rest_the_compensator_passes_its_input() -> None:
    c = comp_coeffs(SERVO_A_S2, SERVO_B_S, 0.01, DT)
    assert math.isclose(sum(c[:3]), 1.0 + c[3] + c[4], rel_tol=1e-12)  # unity at DC
    s = comp_rest(c, (10.0, 20.0, 30.0))
    for _ in range(5):
        y, s = comp_step(c, s, (10.0, 20.0, 30.0))
    assert all(
        math.isclose(a, b, rel_tol=1e-12) for a, b in zip(y, (10.0, 20.0, 30.0), strict=True)
    )


def test_the_pair_is_faster_than_the_servos_alone() -> None:
    alone = PrimaryServos(DT)
    alone.reset((40.0, 50.0, 50.0))
    bare = [float(alone.step((40.0, 50.0, 60.0))[2]) for _ in range(8)]
    pair = _pair_step(0.01, 8)

    # 63 % of the step, in the period means: the servos alone in the 7th period (their
    # second-order rise), the pair in the 3rd (2 tau = 20 ms, plus the held first period)
    def first_above(y: list[float]) -> int:
        return next(i for i, v in enumerate(y) if v >= 56.3)

    assert first_above(bare) == 6 and first_above(pair) <= 2
    # and no more than the double pole's overshoot (none) plus the discretisation's: 2 %
    assert max(_pair_step(0.01, 40)) < 60.2


def test_with_the_servos_the_predictive_law_needs_its_compensation() -> None:
    """Light turbulence, seed 7, run 0 (docs/turbulence.md, "Actuator dynamics"): on the plant
    with its servos the predictive law as tuned without them loses the drogue; with the
    compensation and its attitude loops at 5 rad/s (tools.closed_loop.SERVO_FCS_PARAMS) it
    docks as on the plant without servos (0.09 m there)."""
    from plant_sim.runs import draw_run
    from tools.closed_loop import fly_docking

    draw = draw_run(7, 0)
    bare = fly_docking(draw, "predictive", scenario="light", record=False, servos=True,
                       IL_SRV_TAU=0.0, PR_ROLL_WN=6.0, PR_ATT_CMD_WN=6.0)  # fmt: skip
    assert not bare.success
    set_for_them = fly_docking(draw, "predictive", scenario="light", record=False, servos=True)
    assert set_for_them.success and set_for_them.error_m < 0.2
