"""The FCS's drogue-sample gate (fcs.drogue_gate): closed-form cases (a future stamp, a jump
the hose cannot make, stale repeats, persistence to a BREAKAWAY) and the plant's own drogue
samples of whole runs, none of which it may reject."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fcs.drogue_gate import DrogueGate, GateParams, GateState, GateVerdict, check, predict
from link.messages import DrogueState

P = 20_000  # drogue period, us (50 Hz)
V = (56.58, 0.0, 0.0)


def _truth(k: int) -> DrogueState:
    """A drogue at constant velocity (the planned trajectory) with a small sway."""
    t = k * P * 1e-6
    return DrogueState(
        k * P,
        (10.0 + V[0] * t, 0.1 * np.sin(2.0 * t), -1000.0),
        (V[0], 0.2 * np.cos(2.0 * t), 0.0),
        (0.0, -0.4 * np.sin(2.0 * t), 0.0),
    )


def test_prediction_is_constant_acceleration_extrapolation():
    s = DrogueState(0, (1.0, 2.0, 3.0), (10.0, 0.0, -1.0), (2.0, 0.0, 0.0))
    assert predict(s, 500_000) == pytest.approx((1.0 + 5.0 + 0.25, 2.0, 3.0 - 0.5))


def test_true_samples_pass_and_become_the_reference():
    g = DrogueGate()
    for k in range(200):
        r = g.check(_truth(k), k * P)
        assert r.verdict is GateVerdict.ACCEPT
    assert g.counts["accept"] == 200 and g.breakaways == 0
    # the sway's unmodelled jerk over 20 ms: |0.8 cos| * dt^3 / 6 ~ 1e-6 m
    assert g.max_innovation_m < 1e-4


def test_future_stamped_sample_is_rejected_and_changes_nothing():
    g = DrogueGate()
    for k in range(10):
        g.check(_truth(k), k * P)
    ref = g.state.ref
    # the attack: one sample stamped far ahead (it had hidden ~1,670 real ones)
    far = dataclasses.replace(_truth(10), time_us=10**12)
    assert g.check(far, 10 * P).verdict is GateVerdict.FUTURE
    assert g.state.ref == ref
    # every real sample after it is taken
    assert all(g.check(_truth(k), k * P).verdict is GateVerdict.ACCEPT for k in range(10, 50))


def test_sample_newer_than_the_own_ship_state_is_early_then_future():
    prm = GateParams()  # ahead_tol_us 0, defer_us 0.5 s
    st = GateState()
    assert check(st, _truth(3), 3 * P, prm).verdict is GateVerdict.ACCEPT
    r = check(st, _truth(3), 3 * P - 1, prm)  # our state is late: offered again, no reject
    assert r.verdict is GateVerdict.EARLY and r.state == st and not r.breakaway
    late = 3 * P - prm.defer_us - 1
    assert check(st, _truth(3), late, prm).verdict is GateVerdict.FUTURE


def test_a_burst_of_early_samples_is_no_disagreement():
    """After a stall the samples of 0.1 s arrive at once, ahead of a late own-ship state:
    none is a rejection (they had made a BREAKAWAY at 20 ms of HIL delay under load)."""
    g = DrogueGate(GateParams(ahead_tol_us=25_000))
    g.check(_truth(0), 0)
    rs = [g.check(_truth(k), 2 * P) for k in range(5, 11)]  # 60-160 ms ahead
    assert all(r.verdict is GateVerdict.EARLY for r in rs)
    assert g.breakaways == 0 and g.state.rejects_in_row == 0


def test_repeat_or_older_sample_is_stale_not_a_rejection():
    g = DrogueGate()
    g.check(_truth(5), 5 * P)
    r = g.check(_truth(5), 6 * P)
    assert r.verdict is GateVerdict.STALE and r.state.rejects_in_row == 0
    assert g.check(_truth(4), 6 * P).verdict is GateVerdict.STALE


def test_fake_drogue_two_metres_east_interleaved_with_the_real_one_is_always_rejected():
    g = DrogueGate()
    g.check(_truth(0), 0)  # the tanker's first sample (a fake first would be the reference,
    # and every real one after it a JUMP: a BREAKAWAY, see the persistence test)
    taken = []
    for k in range(1, 400):
        real = _truth(k)
        fake = dataclasses.replace(
            real, time_us=real.time_us - 1, p_N_m=(real.p_N_m[0], real.p_N_m[1] + 2.0, -1000.0)
        )
        for s in (fake, real):  # the fake just before the real sample of each period
            r = g.check(s, k * P)
            if r.verdict is GateVerdict.ACCEPT:
                taken.append(s)
    assert all(abs(s.p_N_m[1] - _truth(s.time_us // P).p_N_m[1]) < 1e-9 for s in taken)
    assert g.counts["jump"] == 399 and g.breakaways == 0  # a real sample between each


def test_persistent_disagreement_is_a_breakaway():
    prm = GateParams()
    g = DrogueGate(prm)
    for k in range(10):
        g.check(_truth(k), k * P)
    results = []
    for k in range(10, 10 + prm.persist_n):
        off = _truth(k)
        off = dataclasses.replace(off, p_N_m=(off.p_N_m[0], off.p_N_m[1] + 2.0, off.p_N_m[2]))
        results.append(g.check(off, k * P))
    assert [r.breakaway for r in results] == [False] * (prm.persist_n - 1) + [True]
    assert all(r.verdict is GateVerdict.JUMP for r in results)


def test_jump_gate_grows_with_the_gap():
    """After a silence of dt the gate is pos_tol + a_max dt^2 / 2: a 2 m offset fails at
    0.3 s (1.6 m) and passes at 0.4 s (2.65 m)."""
    prm = GateParams()
    ref = _truth(0)
    for dt_us, want in ((300_000, GateVerdict.JUMP), (400_000, GateVerdict.ACCEPT)):
        s = predict(ref, dt_us)
        off = DrogueState(dt_us, (s[0], s[1] + 2.0, s[2]), V, (0.0,) * 3)
        assert check(GateState(ref), off, dt_us, prm).verdict is want


@pytest.mark.parametrize(("scenario", "index"), [(None, 0), (None, 1), ("kc130j-110kt", 2)])
def test_the_plants_own_drogue_samples_all_pass(monkeypatch, scenario, index):
    """Whole in-process runs (crosswind and the scenario's gusts): every sample the plant
    publishes passes the gate with the FCS time it is used at."""
    from plant_sim.plant import PlantCore
    from plant_sim.runs import draw_run
    from tools.closed_loop import fly_docking

    seen: list[DrogueState] = []
    real_step = PlantCore.step

    def step(self, cmd):
        own, drogue, ev = real_step(self, cmd)
        if drogue is not None:
            seen.append(drogue)
        return own, drogue, ev

    monkeypatch.setattr(PlantCore, "step", step)
    fly_docking(draw_run(0, index), "probe", scenario=scenario, record=False)
    g = DrogueGate()
    for s in seen:
        assert g.check(s, s.time_us).verdict is GateVerdict.ACCEPT
    assert len(seen) > 100
    # measured: 2.3e-7 m (paper run 0); the gate is 0.25 m
    assert g.max_innovation_m < 0.05


def test_two_sources_with_the_same_time_stamp_are_a_conflict_and_persist_to_breakaway():
    """A forger whose samples come first is the reference; the tanker's, same stamps and
    2 m away, contradict it every period: persist_n contradicted references = BREAKAWAY."""
    prm = GateParams()
    g = DrogueGate(prm)
    out = []
    for k in range(prm.persist_n):
        real = _truth(k)
        fake = dataclasses.replace(real, p_N_m=(real.p_N_m[0], real.p_N_m[1] + 2.0, -1000.0))
        assert g.check(fake, k * P).verdict is GateVerdict.ACCEPT
        r = g.check(real, k * P)
        assert r.verdict is GateVerdict.CONFLICT and r.innovation_m == pytest.approx(2.0)
        out.append(r.breakaway)
    assert out == [False] * (prm.persist_n - 1) + [True]
    # a bit-identical re-publication is no conflict
    assert g.check(g.state.ref, 0).verdict is GateVerdict.STALE
