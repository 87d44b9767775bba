"""Planner (fcs/planner.py): the approach profile reaches the drogue plane at the planned
instant with the commanded closure rate (0.5-2.6 m/s, docs/drogue.md §8), smoothly; the
minimum-jerk pieces meet their boundary conditions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fcs.planner import ApproachSegment, BackoffSegment, DroguePlan, quintic


@pytest.mark.parametrize("rate, ramp, c0x", [(1.5, 6.0, -5.0), (0.5, 4.0, -5.0), (2.6, 6.0, -5.0)])
def test_approach_docks_at_the_closure_rate(rate: float, ramp: float, c0x: float) -> None:
    seg = ApproachSegment(2.0, (c0x, 0.15, -0.1), rate, ramp, 4.0, 1.0)
    c, cd, cdd = seg.at(2.0)
    assert np.allclose(c, [c0x, 0.15, -0.1]) and np.allclose(cd, 0) and np.allclose(cdd, 0)
    c, cd, cdd = seg.at(seg.t_dock_s)
    # the docking instant: c*_x = 0 at the closure rate, y and z aligned and at rest
    assert math.isclose(c[0], 0.0, abs_tol=1e-12) and math.isclose(cd[0], rate, rel_tol=1e-12)
    assert np.allclose(c[1:], 0, atol=1e-12) and np.allclose(cd[1:], 0, atol=1e-12)
    assert 0.5 <= cd[0] <= 2.6
    # after seating: held at +seat depth
    c, cd, _ = seg.at(seg.t_dock_s + 10.0)
    assert math.isclose(c[0], 1.0, rel_tol=1e-12) and math.isclose(cd[0], 0.0, abs_tol=1e-12)


def test_profile_is_smooth() -> None:
    seg = ApproachSegment(0.0, (-5.0, 0.2, 0.1), 1.5, 6.0, 4.0, 2.0)
    h = 1e-4
    ts = np.linspace(0.01, seg.t_dock_s + 3.0, 400)
    for t in ts:
        cm, cdm, cddm = seg.at(t - h)
        cp, cdp, cddp = seg.at(t + h)
        _, cd, cdd = seg.at(t)
        # central differences of C2 pieces: error ~ h^2 * |c'''| ~ 1e-8 * 5; rate jumps would
        # show as errors of order the jump itself (>= 1e-2)
        assert np.allclose((cp - cm) / (2 * h), cd, atol=1e-6)
        assert np.allclose((cdp - cdm) / (2 * h), cdd, atol=1e-4)
        assert np.all(np.abs(cdd) < 2.0)


def test_short_start_shortens_the_ramp() -> None:
    seg = ApproachSegment(0.0, (-1.0, 0.0, 0.0), 1.5, 6.0, 4.0, 1.0)
    assert math.isclose(seg.ramp_eff_s, 2.0 / 1.5)
    c, cd, _ = seg.at(seg.t_dock_s)
    assert math.isclose(c[0], 0.0, abs_tol=1e-12) and math.isclose(cd[0], 1.5, rel_tol=1e-9)


def test_quintic_boundary_conditions() -> None:
    x, v, a = quintic(0.0, 3.0, 1.0, 0.5, -0.2, 4.0, 0.1, 0.3)
    assert np.allclose([x, v, a], [1.0, 0.5, -0.2])
    x, v, a = quintic(3.0 - 1e-12, 3.0, 1.0, 0.5, -0.2, 4.0, 0.1, 0.3)
    assert np.allclose([x, v, a], [4.0, 0.1, 0.3], atol=1e-9)


def test_backoff_and_drogue_plan() -> None:
    b = BackoffSegment(
        1.0, (0.5, 0.1, 0.0), (1.5, 0.0, 0.0), (0.0, 0.0, 0.0), (-5.0, 0.0, 0.0), 7.0
    )
    assert np.allclose(b.at(1.0)[1], [1.5, 0, 0])
    assert np.allclose(b.at(8.0)[0], [-5.0, 0, 0]) and b.done(8.0)
    d = DroguePlan(2.0, (10.0, 1.0, -1000.0), 56.58)
    p, v, a = d.at(4.0)
    assert np.allclose(p, [10.0 + 2 * 56.58, 1.0, -1000.0]) and np.allclose(a, 0)
