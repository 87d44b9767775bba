"""Docking judgement (docs/design.md: the probe tip reaching the drogue plane; success <= 0.2 m)
on crossings whose answer is known in closed form."""

from __future__ import annotations

import numpy as np

from plant_sim.contact import detect_docking, track_unit

NORTH = track_unit(0.0)


def _linear(t, p0, v):
    return np.asarray(p0, float) + np.asarray(v, float) * t


def test_interpolated_crossing_north():
    # probe closes at 2 m/s from 0.0123 s * 2 m/s behind; drogue drifts right and down.
    # Everything moves linearly, so linear interpolation inside the step is exact (1e-12).
    v_p = np.array([58.58, 0.10, -0.05])
    v_d = np.array([56.58, 0.30, 0.20])
    t_x = 0.0123
    p_d0 = np.array([100.0, 12.0, -987.0])
    p_p0 = p_d0 + np.array([-2.0 * t_x, 0.05, 0.10])
    # probe relative position r(t) = r0 + dv t, crossing the plane s = 0 at t_x
    t0, t1 = 0.01, 0.015
    ev = detect_docking(
        t0,
        _linear(t0, p_p0, v_p),
        v_p,
        _linear(t0, p_d0, v_d),
        v_d,
        t1,
        _linear(t1, p_p0, v_p),
        v_p,
        _linear(t1, p_d0, v_d),
        v_d,
        NORTH,
        basket_radius_m=0.305,
        success_radius_m=0.2,
    )
    assert ev is not None
    assert ev.time_us == round(t_x * 1e6)
    r = (p_p0 - p_d0) + (v_p - v_d) * t_x
    np.testing.assert_allclose(ev.error_N_m, r, atol=1e-12)
    assert abs(ev.error_N_m[0]) < 1e-12  # on the plane
    assert abs(ev.error_norm_m - np.linalg.norm(r)) < 1e-12
    assert abs(ev.closure_rate_m_s - 2.0) < 1e-12
    assert abs(ev.lateral_rel_vel_m_s - (-0.2)) < 1e-12
    assert abs(ev.vertical_rel_vel_m_s - (-0.25)) < 1e-12
    assert ev.inside_basket and ev.docked


def test_no_crossing_and_backwards_crossing_are_none():
    v = np.zeros(3)
    behind = np.array([-1.0, 0.0, 0.0])
    still = detect_docking(
        0.0, behind, v, np.zeros(3), v, 0.005, behind * 0.5, v, np.zeros(3), v, NORTH
    )
    assert still is None
    back = detect_docking(0.0, -behind, v, np.zeros(3), v, 0.005, behind, v, np.zeros(3), v, NORTH)
    assert back is None


def test_near_miss_is_a_miss_and_basket_flag():
    # radial errors 0.19 m (success), 0.21 m (near miss: a miss), 0.40 m (outside the basket)
    v = np.zeros(3)
    for radial, docked, inside in ((0.19, True, True), (0.21, False, True), (0.40, False, False)):
        p_prev = np.array([-0.01, radial, 0.0])
        p_now = np.array([0.01, radial, 0.0])
        ev = detect_docking(
            0.0,
            p_prev,
            v,
            np.zeros(3),
            v,
            0.005,
            p_now,
            v,
            np.zeros(3),
            v,
            NORTH,
            basket_radius_m=0.305,
            success_radius_m=0.2,
        )
        assert ev is not None
        assert ev.docked is docked and ev.inside_basket is inside
        assert abs(ev.time_us - 2500) <= 1  # halfway


def test_crossing_on_an_east_track():
    # track east: along-track is +E, "lateral" is to the right of the track = south (-N)
    east = track_unit(np.pi / 2)
    v_p = np.array([0.3, 57.0, 0.0])
    v_d = np.array([0.0, 56.0, 0.0])
    p_prev = np.array([0.0, -0.5, 0.0])
    p_next = p_prev + (v_p - v_d) * 1.0
    ev = detect_docking(
        0.0, p_prev, v_p, np.zeros(3), v_d, 1.0, p_next, v_p, np.zeros(3), v_d, east
    )
    assert ev is not None
    assert abs(ev.time_us - 500000) <= 1
    assert abs(ev.closure_rate_m_s - 1.0) < 1e-12
    assert abs(ev.lateral_rel_vel_m_s - (-0.3)) < 1e-12
    np.testing.assert_allclose(ev.error_N_m, [0.15, 0.0, 0.0], atol=1e-12)
