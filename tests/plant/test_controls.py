"""Controls chain: stick percent -> blade angles (docs/uh60.md §2.7, [JGH] control_mixing.jl).

Expected values: the ranges of docs/uh60.md §2.7 ("Resulting ranges", other sticks at 50 %):
collective 0-10 in gives theta0 from 10.1 to 25.7 deg, lateral theta1c from +9.2 to -6.7,
longitudinal theta1s from -16.9 to +12.7, pedal theta_TR from 29.9 to 0.07 deg. They are
quoted to 0.1 deg, hence the 0.06 deg tolerance (rounding of the quoted figures).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from plant_sim.uh60.airframe_data import load_airframe
from plant_sim.uh60.controls import blade_angles_deg, stick_for_blade_angles

AF = load_airframe()


def _at(lat=50.0, lon=50.0, col=50.0, ped=50.0):
    return blade_angles_deg(AF, [lat, lon, col, ped, 100.0])


@pytest.mark.parametrize(
    ("kwargs", "key", "expected"),
    [
        ({"col": 0.0}, "theta0", 10.1),
        ({"col": 100.0}, "theta0", 25.7),
        ({"lat": 0.0}, "theta1c", 9.2),
        ({"lat": 100.0}, "theta1c", -6.7),
        ({"lon": 0.0}, "theta1s", -16.9),
        ({"lon": 100.0}, "theta1s", 12.7),
        ({"ped": 0.0}, "tail", 29.9),
        ({"ped": 100.0}, "tail", 0.07),
    ],
)
def test_ranges_match_reference(kwargs, key, expected):
    assert _at(**kwargs)[key] == pytest.approx(expected, abs=0.06)


def test_collective_sensitivity_and_cross_feeds():
    # docs/uh60.md §2.7: +1.564 deg/in on theta0; cross-feeds +0.25 deg/in to theta1c,
    # -0.45 deg/in to theta1s, +1.58 deg/in to theta_TR (quoted to 2-3 digits: 2 % / 0.01)
    lo, hi = _at(col=40.0), _at(col=50.0)  # 1 inch of collective
    assert hi["theta0"] - lo["theta0"] == pytest.approx(1.564, rel=0.002)
    assert hi["theta1c"] - lo["theta1c"] == pytest.approx(0.25, abs=0.01)
    assert hi["theta1s"] - lo["theta1s"] == pytest.approx(-0.45, abs=0.01)
    assert hi["tail"] - lo["tail"] == pytest.approx(1.58, abs=0.01)


def test_sign_conventions():
    # forward longitudinal stick (lower %) tilts the disc forward: theta1s < 0 (main_rotor
    # convention); right lateral stick gives theta1c < 0: the pitch peaks over the nose
    # (psi = 180 deg), the flap 90 deg later over the left side, so the disc rolls right;
    # right pedal: less tail-rotor pitch.
    assert _at(lon=30.0)["theta1s"] < _at(lon=70.0)["theta1s"]
    assert _at(lat=70.0)["theta1c"] < _at(lat=30.0)["theta1c"]
    assert _at(ped=70.0)["tail"] < _at(ped=30.0)["tail"]


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.0, 100.0), min_size=4, max_size=4))
def test_inverse_round_trip(sticks):
    # the chain is affine, so the inverse is exact up to round-off (1e-9 % is 1e-11 of travel)
    d = blade_angles_deg(AF, sticks + [100.0])
    th = np.radians([d["theta0"], d["theta1c"], d["theta1s"], d["tail"]])
    back = stick_for_blade_angles(AF, th)
    assert np.allclose(back, sticks, atol=1e-9)
