"""Airframe components against closed forms: strict data loading, the tail rotor against
momentum theory, the fuselage tables, the stabilator schedule, the engine governor.

Sources: docs/uh60.md §2.4-2.8 ([JGH] data, [TM85890] engine constants); momentum theory for a
hovering rotor, T = 2 rho A v_i^2 (Johnson, Helicopter Theory, §2.3); the GenHel schedule of
``stabSched.jl`` (docs/uh60.md §2.6); the fuselage table D/q(0) = 23.58 ft^2 (docs/uh60.md §2.5).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from link.params import ParamError
from plant_sim.uh60 import airframe_data
from plant_sim.uh60.airframe_data import (
    AF_FUS_ALPHA,
    AF_FUS_TAB_BETA,
    AF_P,
    AIRFRAME_PACK_ORDER,
    DEFAULT_TOML,
    FT,
    load_airframe,
    load_params,
    p_index,
    pack_airframe,
)
from plant_sim.uh60.empennage import stabilator_deg
from plant_sim.uh60.engine import engine_deriv
from plant_sim.uh60.fuselage import fuselage_loads
from plant_sim.uh60.tail_rotor import tail_rotor

AF = load_airframe()
PK = pack_airframe(AF)
P = PK[AF_P]


def test_pack_slots_named_after_the_pack_order():
    """``AF_<NAME>`` is the slot of ``AIRFRAME_PACK_ORDER``'s <name>; the tables sit in the
    slot of their name."""
    assert len(PK) == airframe_data.N_AF == len(AIRFRAME_PACK_ORDER)
    for i, name in enumerate(AIRFRAME_PACK_ORDER):
        assert getattr(airframe_data, "AF_" + name.upper()) == i
        if i >= AF_FUS_ALPHA:
            assert PK[i] is AF.tables[name]


def test_unknown_key_and_bad_values_name_the_field(tmp_path):
    text = DEFAULT_TOML.read_text()
    bad = tmp_path / "uh60.toml"
    bad.write_text(text.replace("[mass]\n", "[mass]\nwingspan_ft = 3.0\n"))
    with pytest.raises(ParamError, match="mass.wingspan_ft"):
        load_params(bad)
    bad.write_text(text.replace("weight_lb = 16000.0", "weight_lb = -5.0"))
    with pytest.raises(ParamError, match="mass.weight_lb"):
        load_params(bad)


def test_geometry_matches_reference():
    # docs/uh60.md §2.2: arms from the [JGH] CG, quoted to 1 mm
    assert np.allclose(AF.arm_m("tr"), [-9.50, -0.356, -1.943], atol=1e-3)
    assert np.allclose(AF.arm_m("ht"), [-8.687, 0.0, 0.107], atol=1e-3)
    assert np.allclose(AF.arm_m("fus"), [0.318, 0.0, 0.361], atol=1e-3)
    # rigid body without the blades: 16,000 lb - 4 x 256.9 lb
    assert P[p_index("MASS")] == pytest.approx((16000.0 - 4 * 256.9) * 0.45359237, rel=1e-12)


def test_tail_rotor_hover_momentum_theory():
    out = np.zeros(10)
    lam = 0.05
    omega = P[p_index("TR_OMEGA")]
    for _ in range(400):  # settle the inflow state (tau about 0.06 s), 2 ms Euler steps
        tail_rotor(np.zeros(3), math.radians(15.0), lam, omega, 0.0, 1.225, P, out)
        lam += 0.002 * out[8]
    T = out[7]
    R = P[p_index("TR_R")]
    vi = lam * omega * R
    blk = P[p_index("TR_BLK0")]
    # momentum theory with the thrust before blockage: T / blk = 2 rho A vi^2 (exact for
    # the model's steady inflow; 1e-3 for the state not quite settled)
    assert T / blk == pytest.approx(2 * 1.225 * math.pi * R * R * vi * vi, rel=1e-3)
    assert out[1] > 0.0 and out[2] < 0.0  # thrust to the right and up (cant)
    assert out[5] < 0.0  # nose-left yawing moment, against the main-rotor torque
    assert math.degrees(math.atan2(-out[2], out[1])) == pytest.approx(20.0, abs=1e-9)


def test_fuselage_zero_alpha_drag():
    out = np.zeros(9)
    v = np.array([50.0, 0.0, 0.0])
    fuselage_loads(v, 1.225, P, *PK[AF_FUS_ALPHA : AF_FUS_TAB_BETA + 1], out)
    q = 0.5 * 1.225 * 50.0**2
    # D/q = 23.58 ft^2 at alpha = beta = 0 (table value, exact)
    assert -out[0] == pytest.approx(q * 23.58 * FT * FT, rel=1e-12)


def test_stabilator_schedule():
    # hover: 42 deg clamped to the 39 deg stop; 110 kt at 47 % collective about +1.3 deg
    # (docs/uh60.md §2.6 [EST], evaluated from the schedule to 0.1 deg)
    assert stabilator_deg(57.0, 0.0, 0.0, 0.0, P) == pytest.approx(39.0)
    assert stabilator_deg(47.0, 110.0, 0.0, 0.0, P) == pytest.approx(1.3, abs=0.1)
    # pitch-rate term: 0.16 deg per deg/s
    d = stabilator_deg(47.0, 110.0, 0.0, math.radians(2.0), P) - stabilator_deg(
        47.0, 110.0, 0.0, 0.0, P
    )
    assert d == pytest.approx(0.32, abs=1e-9)


def test_governor_recovers_a_load_step():
    # engine alone on a rotor whose aerodynamic torque scales with Omega^2: a 20 % torque
    # step droops Omega, the PID governor brings it back (isochronous) within 5 s
    om0 = 27.0
    q0 = 35e3
    ke = P[p_index("EN_KE")]
    x = np.array([om0, q0 * om0 / ke, q0])
    out = np.zeros(6)
    dt = 0.005
    om_min = om0
    hist = []
    for _ in range(int(10.0 / dt)):
        q_load = (1.2 * q0) * (x[0] / om0) ** 2
        engine_deriv(x[0], x[1], x[2], q_load, 0.0, 100.0, P, out)
        x = x + dt * out[:3]
        om_min = min(om_min, x[0])
        hist.append(x[0])
    droop = (om0 - om_min) / om0
    # a visible droop (0.57 % here: the PID governor is stiff), well below 6 %
    assert 0.002 < droop < 0.06
    assert abs(hist[-1] - om0) < 1e-3 * om0  # recovered to 0.1 % after 10 s
    assert abs(hist[int(5.0 / dt)] - om0) < 0.01 * om0  # within 1 % after 5 s
