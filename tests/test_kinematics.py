"""One rotation, many fast forms: every hand-expanded 3-2-1 body-to-NED rotation (and the
probe-tip geometry built on it) agrees with an independent reference on random attitudes.

Reference: ``scipy.spatial.transform.Rotation.from_euler("ZYX", [psi, theta, phi])``, the
intrinsic yaw-pitch-roll sequence (docs/frames.md, "Rotations"). The fast forms are the
FCS's readable one (``fcs.probe.rot_body_to_ned``) and the kernels' expansions
(``plant_sim.uh60.rigid_body``: ``dcm_sc`` and ``c_body_to_ned[_into]`` built on it, the
FCS's compiled step geometry ``fcs.core._geometry``, the closed loop's ``_rdd_xbar``).
Tolerance 1e-12: products of sines and cosines of |angle| <= pi, a few roundings each.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from fcs.core import _geometry
from fcs.probe import probe_position, probe_rotational_acceleration, probe_velocity, rot_body_to_ned
from plant_sim.uh60 import states as S
from plant_sim.uh60.rigid_body import (
    body_to_ned,
    c_body_to_ned,
    c_body_to_ned_into,
    dcm_sc,
    euler_from_dcm,
    ned_to_body,
)
from tools.closed_loop import _rdd_xbar

ANGLE = st.floats(-math.pi, math.pi, allow_nan=False)
PITCH = st.floats(-1.5, 1.5, allow_nan=False)  # away from the 3-2-1 singularity at +-90 deg
VEC = st.lists(st.floats(-50.0, 50.0, allow_nan=False), min_size=3, max_size=3)
ATOL = 1e-12


def _ref(phi: float, theta: float, psi: float) -> np.ndarray:
    return Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()


@settings(max_examples=200, deadline=None)
@given(ANGLE, PITCH, ANGLE)
def test_every_dcm_is_the_reference(phi: float, theta: float, psi: float) -> None:
    ref = _ref(phi, theta, psi)
    np.testing.assert_allclose(rot_body_to_ned((phi, theta, psi)), ref, atol=ATOL)
    c = np.empty((3, 3))
    c_body_to_ned_into(phi, theta, psi, c)
    np.testing.assert_allclose(c, ref, atol=ATOL)
    np.testing.assert_allclose(c_body_to_ned(phi, theta, psi), ref, atol=ATOL)
    sc = dcm_sc(
        math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), math.sin(psi),
        math.cos(psi),
    )  # fmt: skip
    np.testing.assert_allclose(np.array(sc).reshape(3, 3), ref, atol=ATOL)


@settings(max_examples=100, deadline=None)
@given(ANGLE, PITCH, ANGLE, VEC)
def test_plant_rotation_forms_are_the_reference(phi: float, theta: float, psi: float, v) -> None:
    """The plant's vector rotations and the inverse (plant_sim.uh60.rigid_body)."""
    R, v = _ref(phi, theta, psi), np.array(v)
    np.testing.assert_allclose(body_to_ned(v, phi, theta, psi), R @ v, atol=1e-10)
    np.testing.assert_allclose(ned_to_body(v, phi, theta, psi), R.T @ v, atol=1e-10)
    d = np.array(euler_from_dcm(R)) - (phi, theta, psi)
    np.testing.assert_allclose(
        (d + math.pi) % (2.0 * math.pi) - math.pi, 0.0, atol=1e-9
    )  # mod 2 pi


@settings(max_examples=100, deadline=None)
@given(ANGLE, PITCH, ANGLE, VEC, VEC, VEC, VEC)
def test_probe_tip_geometry_against_the_reference(phi, theta, psi, omega, p, v, xbar) -> None:
    """x_P = x + R xbar, xdot_P = xdot + R (omega x xbar) (paper eq. 7): the FCS's compiled
    step geometry and its readable helpers, against the reference rotation."""
    R = _ref(phi, theta, psi)
    w, xb = np.array(omega) * 0.02, np.array(xbar) * 0.2  # rates to 1 rad/s, arms to 10 m
    p_ref = np.array(p) + R @ xb
    v_ref = np.array(v) + R @ np.cross(w, xb)
    e = (phi, theta, psi)
    z3 = (0.0, 0.0, 0.0)
    out = _geometry(e, tuple(w), tuple(p), tuple(v), z3, tuple(xb), z3, z3, z3, 0.0, False,
                    z3, 0.0)  # fmt: skip
    np.testing.assert_allclose(out[0], p_ref, atol=1e-9)
    np.testing.assert_allclose(out[1], v_ref, atol=1e-9)
    np.testing.assert_allclose(probe_position(p, e, xb), p_ref, atol=1e-9)
    np.testing.assert_allclose(probe_velocity(v, e, w, xb), v_ref, atol=1e-9)


@settings(max_examples=100, deadline=None)
@given(ANGLE, PITCH, ANGLE, VEC, VEC, VEC)
def test_closed_loop_rdd_xbar_is_the_fcs_form(phi, theta, psi, omega, omega_dot, xbar) -> None:
    """R'' xbar = R ([wdot]x + [w]x [w]x) xbar: the closed loop's scalar form against the
    FCS's matrix form, with the rate derivative given and taken from the plant's k1x."""
    w, wd, xb = np.array(omega) * 0.02, np.array(omega_dot) * 0.02, np.array(xbar) * 0.2
    x = np.zeros(S.N_X)
    x[S.IPHI], x[S.ITHETA], x[S.IPSI] = phi, theta, psi
    x[S.IP : S.IR + 1] = w
    k1x = np.zeros(S.N_X)
    k1x[S.IP : S.IR + 1] = wd
    plant = SimpleNamespace(x=x, k1x=k1x)
    ref = probe_rotational_acceleration((phi, theta, psi), w, wd, xb)
    np.testing.assert_allclose(_rdd_xbar(plant, xb, wd), ref, atol=1e-9)
    np.testing.assert_allclose(_rdd_xbar(plant, xb, None), ref, atol=1e-9)
