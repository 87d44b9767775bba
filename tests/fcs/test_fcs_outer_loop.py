"""Outer loop (fcs/outer_loop.py): eq. 4 inverts eq. 2 exactly; signs and directions of the
attitude commands; eqs. 3/8 as written; authority limits keep the direction."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from fcs.outer_loop import (
    acceleration_from_attitude,
    attitude_from_acceleration,
    closure_error,
    closure_error_t,
    commanded_acceleration,
    outer_command,
)

acc = st.floats(-6.0, 6.0)


@given(acc, acc, st.floats(-math.pi, math.pi), st.floats(-0.2, 0.2), st.floats(-0.2, 0.2))
def test_eq4_inverts_eq2(ax: float, ay: float, psi: float, th_bar: float, ph_bar: float) -> None:
    th, ph = attitude_from_acceleration(ax, ay, psi, th_bar, ph_bar)
    bx, by = acceleration_from_attitude(th, ph, psi, th_bar, ph_bar)
    # atan/tan round trip of O(1) numbers: a few ulps of g ~ 1e-14; 1e-10 m/s^2 is loose
    assert math.isclose(bx, ax, abs_tol=1e-10) and math.isclose(by, ay, abs_tol=1e-10)


def test_directions() -> None:
    # north-bound (psi = 0): accelerate north -> nose down; east -> roll right
    th, ph = attitude_from_acceleration(1.0, 0.0, 0.0, 0.05, 0.01)
    assert th < 0.05 and math.isclose(ph, 0.01, abs_tol=1e-12)
    th, ph = attitude_from_acceleration(0.0, 1.0, 0.0, 0.05, 0.01)
    assert ph > 0.01 and math.isclose(th, 0.05, abs_tol=1e-12)
    # facing east (psi = 90 deg): north is to the left -> roll left
    th, ph = attitude_from_acceleration(1.0, 0.0, math.pi / 2)
    assert ph < 0.0 and abs(th) < 1e-12
    # small-angle values: theta = -ax/g, phi = ay/g
    th, ph = attitude_from_acceleration(0.01, 0.02, 0.0)
    assert math.isclose(th, -0.01 / 9.80665, rel_tol=1e-5)
    assert math.isclose(ph, 0.02 / 9.80665, rel_tol=1e-5)


def test_eq3_pd_law() -> None:
    kp, kd = np.array([0.41, 0.37, 35.0]), np.array([0.75, 0.75, 8.8])
    c_ref, c_ref_dot = np.array([-4.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    p, v = np.array([10.0, 1.0, -999.0]), np.array([56.0, 0.1, 0.2])
    pD, vD = np.array([14.5, 1.2, -999.3]), np.array([56.58, 0.0, 0.0])
    e, ed = closure_error(c_ref, c_ref_dot, p, v, pD, vD)
    assert np.allclose(e, c_ref - (p - pD)) and np.allclose(ed, c_ref_dot - (v - vD))
    a = commanded_acceleration([0.1, 0.0, 0.0], e, ed, kp, kd)
    assert np.allclose(a, [0.1, 0.0, 0.0] + kd * ed + kp * e)
    # the probe is 0.5 m too far behind (e_x > 0) -> accelerate north; too far right of the
    # drogue (e_y > 0 means actual closure y smaller) -> accelerate east
    assert commanded_acceleration([0, 0, 0], [0.5, 0, 0], [0, 0, 0], kp, kd)[0] > 0


def test_limits_keep_direction() -> None:
    kp, kd = np.array([1.0, 1.0, 1.0]), np.array([1.0, 1.0, 1.0])
    oc = outer_command([0, 0, 0], [30.0, 40.0, 100.0], [0, 0, 0], kp, kd, 0.0, 0.0, 0.0, 0.0,
                       math.radians(10.0), 2.0)  # fmt: skip
    ax, ay, az = oc.a_c_N_m_s2
    assert math.isclose(math.hypot(ax, ay), 9.80665 * math.tan(math.radians(10.0)), rel_tol=1e-12)
    assert math.isclose(ay / ax, 40.0 / 30.0, rel_tol=1e-12)
    assert az == 2.0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1e3, 1e3, allow_nan=False), min_size=18, max_size=18))
def test_closure_error_t_is_closure_error_to_the_bit(v: list[float]) -> None:
    """The FCS step's tuple form of eq. 10 (``closure_error_t``, used by ``FcsCore.step``)
    is :func:`closure_error`, bit for bit."""
    c, cd, p, pv, d, dv = (tuple(v[i : i + 3]) for i in range(0, 18, 3))
    e, ed = closure_error(c, cd, p, pv, d, dv)
    et, edt = closure_error_t(c, cd, p, pv, d, dv)  # type: ignore[arg-type]
    assert et == tuple(e.tolist()) and edt == tuple(ed.tolist())
