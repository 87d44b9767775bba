"""At the FCS's contact the predictive law goes on flying the probe tip: the tip steering,
and the tip's pitch and roll feed-forward stay on, and the CG is not flown on a latched lever
(that is for stopping, retreating and holding, ``tests/fcs/test_breakaway_separates.py``).

Why: the FCS declares CONTACT when its drogue estimate crosses the plane; the plant judges
the docking on the true crossing, which can come a few steps later. In moderate turbulence
(seed 7, run 27, before this) the FCS declared contact with the true probe 1 cm short and
closing at 0.2 m/s; the law dropped the pitch steering there, the nose fell 7 deg, the 9.4 m
probe's tip 1 m, and the probe met the plane 2.6 s later 0.68 m off, outside the basket.

Driven open loop, as in ``tests/fcs/test_separation_guard.py``: the aircraft flies at its
start state plus 1 m/s of closure along the track, the drogue (calm air) 0.3 m above its
start so that the pitch steering is working when the plane is reached."""

from __future__ import annotations

import math
from dataclasses import replace

from link.messages import DrogueState, RefuelPhase
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import draw_run
from tools.closed_loop import make_fcs

DT = 0.01
CLOSURE_M_S = 1.0
DZ_M = -0.3  # the drogue this far above its start (NED down)


def test_the_tip_is_still_flown_at_contact() -> None:
    plant = PlantCore(PlantConfig(scenario="calm"))
    own0, d0 = plant.reset(draw_run(0, 0))
    assert d0 is not None
    fcs = make_fcs("predictive")
    vd = d0.v_N_m_s
    sp = math.sqrt(vd[0] ** 2 + vd[1] ** 2 + vd[2] ** 2)
    trk = (vd[0] / sp, vd[1] / sp, vd[2] / sp)
    v_own = tuple(own0.v_N_m_s[i] + CLOSURE_M_S * trk[i] for i in range(3))
    history = []
    for k in range(int(12.0 / DT)):
        t = k * DT
        tu = own0.time_us + round(t * 1e6)
        p = tuple(own0.p_N_m[i] + v_own[i] * t for i in range(3))
        own = replace(own0, time_us=tu, step=own0.step + k, p_N_m=p, v_N_m_s=v_own)
        dp = (d0.p_N_m[0] + vd[0] * t, d0.p_N_m[1] + vd[1] * t, d0.p_N_m[2] + vd[2] * t + DZ_M)
        _cmd, tel = fcs.step(own, DrogueState(tu, dp, vd, d0.a_N_m_s2), DT)
        history.append((tel.phase, tel.theta_c_rad, fcs.state.lever_N_m))
        if len(history) > 20 and history[-20][0] == RefuelPhase.CONTACT:
            break  # 0.2 s into the contact
    phases = [h[0] for h in history]
    assert RefuelPhase.CONTACT in phases, "the open-loop drive never reached the plane"
    k0 = phases.index(RefuelPhase.CONTACT)
    assert phases[k0 - 1] == RefuelPhase.APPROACH
    # the tip, not the CG, is flown through the contact and after it
    assert all(h[2] is None for h in history[k0 - 50 :])
    # no step in the pitch command at the contact: the pitch steering (about 1.8 deg for the
    # 0.3 m vertical offset at the 9.4 m lever) goes on; the plan's own change over one
    # step is well below 0.2 deg
    jump = math.degrees(abs(history[k0][1] - history[k0 - 1][1]))
    assert jump < 0.2, f"the pitch command stepped {jump:.2f} deg at the contact"
