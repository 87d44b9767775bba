"""A breakaway that separates: on a commanded breakaway and on drogue loss the FCS stops the
closure at once and backs off to its standoff on its own state (the drogue dead-reckoned at
its last velocity), and the probe never reaches the drogue plane after the breakaway starts.
In-process closed loop on the full plant (the same cores as the SIL processes)."""

from __future__ import annotations

import numpy as np
import pytest

from link.messages import RefuelPhase
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from tools.closed_loop import make_fcs


def _fly(controller: str, t_fault: float, fault: str, t_end: float = 14.0):
    plant = PlantCore(PlantConfig(scenario="calm", max_time_s=t_end + 1.0))
    fcs = make_fcs(controller)
    own, drogue = plant.reset(draw_run(0, 0))
    along, vert = [], []
    t_break = None
    for _ in range(int(t_end * 100)):
        t = own.time_us * 1e-6
        if fault == "command" and t >= t_fault and t_break is None:
            assert fcs.breakaway()
        d_in = None if (fault == "loss" and t >= t_fault) else drogue
        cmd, tel = fcs.step(own, d_in, 0.01)
        if t_break is None and tel.phase == RefuelPhase.BREAKAWAY:
            t_break = t
        info = plant.info
        along.append((t, float(info.p_probe_N[0] - info.p_drogue_N[0])))
        # the height of the point the loops hold: the CG plus the probe lever they fly it on
        # while not closing (the latched one, easing to the planned attitude's), else the CG
        lever = fcs.state.lever_N_m
        vert.append((t, float(own.p_N_m[2]) + (lever[2] if lever is not None else 0.0)))
        own, drogue, event = plant.step(cmd)
        assert event is None, f"the probe reached the drogue plane at {event.time_us * 1e-6} s"
    return np.array(along), t_break, fcs, np.array(vert)


@pytest.mark.parametrize("controller", ["probe", "predictive"])
@pytest.mark.parametrize(("fault", "t_fault"), [("command", 2.0), ("command", 4.0),
                                                 ("loss", 1.0), ("loss", 3.0)])  # fmt: skip
def test_breakaway_stops_the_closure_and_reaches_the_standoff(
    controller: str, fault: str, t_fault: float
) -> None:
    along, t_break, fcs, vert = _fly(controller, t_fault, fault)
    assert t_break is not None
    # drogue loss is detected at the telemetry timeout (0.5 s); a command acts at once
    assert t_break - t_fault <= (0.52 if fault == "loss" else 0.02)
    after = along[along[:, 0] >= t_break]
    assert np.max(after[:, 1]) < -0.3  # never near the plane, let alone through it
    # the standoff (5 m behind, the start) reached within 6 s of the breakaway (a brake of
    # about 1 s, then the min-jerk retreat), then held. Band: the paper's along-track loop
    # (wn 0.64 rad/s, zeta 0.59) overshoots the retreat by up to 0.67 m (measured, probe law,
    # commanded at 4 s), so 0.8 m; at the end of the hold within 0.5 m
    c_hold = fcs.state.c_hold_N_m[0]
    settled = after[after[:, 0] >= t_break + 6.0]
    assert settled.size and np.max(np.abs(settled[:, 1] - c_hold)) < 0.8
    assert abs(settled[-1, 1] - c_hold) < 0.5
    assert fcs.state.phase in (RefuelPhase.BREAKAWAY, RefuelPhase.STATION_KEEP)
    # and the predictive law keeps its height: calm air, the point its loops hold (the CG on
    # the probe lever) within 0.5 m of its height at the breakaway (measured 0.07-0.42 m; the
    # tip moves more, by the pitch of the brake and the retreat on its 9.4 m lever, and the
    # CG 0.19-0.75 m, as the lever eases from the attitude at the breakaway to the planned
    # one). Before it flew the CG when not closing, and before the back-off was limited in
    # acceleration, the aircraft sank 5-20 m after a breakaway. The paper's probe-aware law
    # flies the tip by design (eq. 8): its CG moves 0.4-1.7 m
    if controller == "predictive":
        v_after = vert[vert[:, 0] >= t_break]
        assert np.max(np.abs(v_after[:, 1] - v_after[0, 1])) < 0.5
