"""The predictive law's tip steering (fcs/core.py, ``[predictive]`` yaw_steer / pitch_steer):
within ``steer_m`` of the drogue plane the nose is yawed and pitched so that the 9.4 m probe's
tip moves toward the drogue, at most ``yaw_steer_max_deg`` off the planned heading and
``pitch_steer_max_deg`` in pitch; the roll and pitch feed-forwards of the tip to the vertical
channel. Each command is compared with the same step with the steering off, so only the
steering's share is asserted."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np
import pytest
from fcs_testplant import LinearPlant, constant_schedule, helicopter_like_model

from fcs.core import FcsCore
from fcs.params import load_params
from fcs.probe import probe_position
from link.messages import DrogueState, OwnShipState

U0 = 56.58


def _core(**pred: float) -> FcsCore:
    p = load_params()
    p = dataclasses.replace(p, outer=dataclasses.replace(p.outer, controller="predictive"))
    p = dataclasses.replace(p, predictive=dataclasses.replace(p.predictive, **pred))
    # the plan from the fixed initial closure (5 m behind, on the line), not from the
    # measured offset: the test's lateral and vertical offsets are then the law's errors
    p = dataclasses.replace(p, planner=dataclasses.replace(p.planner, closure_from_measured=False))
    return FcsCore(p, constant_schedule())


def _steps(core: FcsCore, offset_N_m: tuple[float, float, float], psi2: float) -> Any:
    """Two steps: the first (heading 0) arms and plans the heading, the second at heading
    ``psi2``; the drogue at ``offset_N_m`` from the probe tip, both at the tanker's speed."""
    A, B, x, u = helicopter_like_model()
    xbar = np.array(core.params.probe.xbar_B_m)
    last = LinearPlant(A, B, x, u, np.array([0.0, 0.0, -1000.0]), psi=psi2)
    # the drogue where the second step's tip sees it, flying with the aircraft at U0
    pD0 = probe_position(last.p_N, last.x[9:12], xbar) + np.array(offset_N_m)
    v_N = (U0, 0.0, 0.0)
    tel = None
    for k, psi in enumerate((0.0, psi2)):
        dx = np.array([U0 * 0.01 * k, 0.0, 0.0])
        plant = LinearPlant(A, B, x, u, np.array([0.0, 0.0, -1000.0]) + dx, psi=psi)
        eta = plant.x[9:12]
        own = OwnShipState(
            k * 10_000, k, tuple(plant.p_N), v_N, (0.0, 0.0, 0.0), tuple(eta),
            (0.0, 0.0, 0.0), tuple(plant.x[3:6]), 27.0,
        )  # fmt: skip
        pD = tuple(float(c) for c in pD0 + dx)
        dro = DrogueState(own.time_us, pD, v_N, (0.0, 0.0, 0.0))
        _cmd, tel = core.step(own, dro, 0.01)
    assert tel is not None
    return tel


def test_yaw_steering_turns_the_nose_toward_the_drogue() -> None:
    off = (3.0, 0.3, 0.0)  # 3 m ahead of the tip, 0.3 m to its right
    on = _steps(_core(), off, 0.0)
    free = _steps(_core(yaw_steer_1_s=0.0), off, 0.0)
    p = load_params().predictive
    # e_lat = +0.3 m (the drogue right of the tip), its rate 0: r = yaw_steer x 0.3 / 9.4 rad/s
    expected = p.yaw_steer_1_s * 0.3 / 9.4
    assert on.psidot_c_rad_s - free.psidot_c_rad_s == pytest.approx(expected, rel=0.05)
    # beyond steer_m from the plane: no steering
    far = _steps(_core(), (12.0, 0.3, 0.0), 0.0)
    far_free = _steps(_core(yaw_steer_1_s=0.0), (12.0, 0.3, 0.0), 0.0)
    assert far.psidot_c_rad_s == pytest.approx(far_free.psidot_c_rad_s, abs=1e-12)


def test_yaw_steering_stops_at_its_heading_limit() -> None:
    # the nose already 1.25 x the limit right of the planned heading: steering further right
    # is cut to nothing, steering back left is not
    psi = 1.25 * math.radians(load_params().predictive.yaw_steer_max_deg)
    right = _steps(_core(), (3.0, 0.3, 0.0), psi)
    right_free = _steps(_core(yaw_steer_1_s=0.0), (3.0, 0.3, 0.0), psi)
    assert right.psidot_c_rad_s == pytest.approx(right_free.psidot_c_rad_s, abs=1e-12)
    left = _steps(_core(), (3.0, -0.3, 0.0), psi)
    left_free = _steps(_core(yaw_steer_1_s=0.0), (3.0, -0.3, 0.0), psi)
    assert left.psidot_c_rad_s < left_free.psidot_c_rad_s - 0.05


def test_pitch_steering_points_the_tip_at_the_drogue_within_its_limit() -> None:
    # the drogue 0.2 m below the tip (NED: +z): nose down by pitch_steer x 0.2 / 9.4 rad
    on = _steps(_core(), (3.0, 0.0, 0.2), 0.0)
    free = _steps(_core(pitch_steer=0.0), (3.0, 0.0, 0.2), 0.0)
    k = load_params().predictive.pitch_steer
    assert on.theta_c_rad - free.theta_c_rad == pytest.approx(-k * 0.2 / 9.4, rel=0.05)
    # 1 m above: capped
    up = _steps(_core(), (3.0, 0.0, -1.0), 0.0)
    up_free = _steps(_core(pitch_steer=0.0), (3.0, 0.0, -1.0), 0.0)
    lim = math.radians(load_params().predictive.pitch_steer_max_deg)
    assert up.theta_c_rad - up_free.theta_c_rad == pytest.approx(lim)


def test_predictive_bank_is_limited_whatever_the_trim_estimate() -> None:
    from fcs.core import MAX_BANK_RAD, predictive_command

    # a 5 m lateral error with a trim-attitude estimate already 10 deg banked: the tilt above
    # the estimate (20 deg) would give 30 deg; the bank itself stops at 25
    oc = predictive_command(
        (0.0, 0.0, 0.0), (0.0, 5.0, 0.0), (0.0, 0.0, 0.0), (0.41, 2.0, 35.0), (0.75, 2.8, 8.8),
        0.0, 0.0, math.radians(10.0), math.radians(20.0), 5.0,
    )  # fmt: skip
    assert oc.phi_c_rad == pytest.approx(MAX_BANK_RAD)
    assert math.degrees(MAX_BANK_RAD) == pytest.approx(25.0)


def test_predictive_forward_acceleration_is_limited_and_a_stop_is_not() -> None:
    from fcs.core import predictive_command
    from fcs.outer_loop import G_M_S2

    kp, kd = (0.41, 2.0, 35.0), (0.75, 2.8, 8.8)
    tilt = math.radians(20.0)
    fwd_max = load_params().predictive.fwd_accel_max_m_s2
    assert 0.0 < fwd_max < G_M_S2 * math.tan(tilt)
    # the drogue 10 m ahead of its plan (a surge away): the chase is held to fwd_max, the
    # nose down by atan(fwd_max / g) only
    chase = predictive_command(
        (0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (0.0, 0.0, 0.0), kp, kd, 0.0, 0.0, 0.0, tilt, 5.0,
        fwd_max,
    )  # fmt: skip
    assert chase.a_c_N_m_s2[0] == pytest.approx(fwd_max)
    assert chase.theta_c_rad == pytest.approx(-math.atan(fwd_max / G_M_S2), rel=1e-3)
    # without the limit the same error takes the whole tilt
    free = predictive_command(
        (0.0, 0.0, 0.0), (10.0, 0.0, 0.0), (0.0, 0.0, 0.0), kp, kd, 0.0, 0.0, 0.0, tilt, 5.0,
    )  # fmt: skip
    assert free.a_c_N_m_s2[0] == pytest.approx(G_M_S2 * math.tan(tilt), rel=1e-6)
    # 10 m too close (a stop): the whole tilt, nose up
    stop = predictive_command(
        (0.0, 0.0, 0.0), (-10.0, 0.0, 0.0), (0.0, 0.0, 0.0), kp, kd, 0.0, 0.0, 0.0, tilt, 5.0,
        fwd_max,
    )  # fmt: skip
    assert stop.a_c_N_m_s2[0] == pytest.approx(-G_M_S2 * math.tan(tilt), rel=1e-6)
    assert stop.theta_c_rad == pytest.approx(tilt, rel=1e-3)
