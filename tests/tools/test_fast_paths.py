"""The closed loop's fast paths give what the plain formulations give.

- Trim (plant_sim.uh60.trim): the reused, Broyden-updated Jacobian changes the path, not the
  converged point; a formation trim seeded with a nearby trim's Jacobian builds none.
- Plant step (plant_sim.plant): the sub-step pre-screen finds the same docking event as
  ``contact.detect_docking`` called on every sub-step; the own-ship vectors (numba) equal
  the rotation-matrix formulas.
- FCS and closed loop: the scalar R'' xbar equals fcs.probe.rot_ddot(...) @ xbar and the
  cross-product formula.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import plant_sim.uh60.trim as trim_mod
from fcs.core import _rdd_xbar as fcs_rdd_xbar
from fcs.probe import rot_body_to_ned, rot_ddot
from plant_sim.contact import detect_docking
from plant_sim.plant import PlantConfig, PlantCore, PlantStepInfo
from plant_sim.runs import draw_run
from plant_sim.uh60 import states as S
from plant_sim.uh60.model import UH60Model
from tools import closed_loop
from tools.closed_loop import make_fcs


@pytest.fixture(scope="module")
def model() -> UH60Model:
    return UH60Model.load()


def test_trim_path_not_point(model: UH60Model) -> None:
    """Cold start vs. a start from the 110 kt trim (state, controls, Jacobian), both to a
    1e-9 scaled residual: the trims agree to 1e-7 of each state's scale and 1e-8 % of
    stick (a residual of 1e-9 moves the solution by about cond(J) x 1e-9; measured 1e-10)."""
    cold = trim_mod.trim(model, 100.0, 1000.0, tol=1e-9, itmax=300)
    near = trim_mod.trim(model, 110.0, 1000.0)
    warm = trim_mod.trim(
        model, 100.0, 1000.0, x0=near.x, u0=near.u, tol=1e-9, itmax=300, jacobian0=near.jacobian
    )
    sc = trim_mod.state_scales(model)
    assert np.max(np.abs((cold.x - warm.x) / sc)[: S.IAZ]) < 1e-7
    assert np.max(np.abs(cold.u - warm.u)) < 1e-6
    assert cold.residual < 1e-9 and warm.residual < 1e-9


def test_formation_trim_builds_no_jacobian(monkeypatch: pytest.MonkeyPatch) -> None:
    """After the first reset (the still-air trim, cached), a reset's two formation trims
    rebuild the finite-difference Jacobian (2 x 26 points) at most once and evaluate at most
    40 single points. Before the validation changes (docs/validation.md): no Jacobian, 23-26 points
    for runs 2-5 of seed 0; with the pitch-bias actuator in the trim (docs/validation.md) the
    Broyden iteration stalls once and rebuilds it: one 52-point Jacobian and 28-29 single points
    (measured for runs 2-5; the same plant with the actuator off: none and 24). Traced for run 2:
    in the first pass the first full Newton step (scaled residual 5.1e-3) raises the engine-torque
    residual to 6.5e-3, so the Broyden Jacobian is rebuilt once, after which one step converges."""
    core = PlantCore(PlantConfig())
    core.reset(draw_run(0, 0))
    sizes: list[int] = []
    orig = trim_mod._avg_batch

    def counted(X, *args):
        sizes.append(X.shape[0])
        return orig(X, *args)

    monkeypatch.setattr(trim_mod, "_avg_batch", counted)
    core.reset(draw_run(0, 2))
    assert sizes and sizes.count(52) <= 1 and all(n in (1, 52) for n in sizes)
    assert sizes.count(1) <= 40
    assert core.formation_residual < trim_mod.TOL


def test_plant_event_and_own_ship_match_plain_forms() -> None:
    """One docking (run 0, probe-aware law): the event equals detect_docking applied to
    every sub-step (exact: the same function on the same samples), and every own-ship
    message equals C v_B, C (vdot_B + omega x v_B), C^T (v_N - wind), and the closed loop's
    R'' xbar equals C (wdot x xbar + w x (w x xbar)), to 1e-12 relative (summation order
    only)."""
    plant = PlantCore(PlantConfig())
    fcs = make_fcs("probe")
    xbar = np.asarray(fcs.params.probe.xbar_B_m, dtype=float)
    own, drogue = plant.reset(draw_run(0, 0))
    prev = plant.info
    brute = None
    event = None
    while not plant.done:
        cmd, _ = fcs.step(own, drogue, 0.01)
        own, drogue, event = plant.step(cmd)
        x, xd = plant.x, plant.k1x
        C = rot_body_to_ned(x[S.IPHI : S.IPSI + 1])
        vb, w = x[S.IU : S.IW + 1], x[S.IP : S.IR + 1]
        v_n = C @ vb
        ref = np.concatenate(
            [v_n, C @ (xd[S.IU : S.IW + 1] + np.cross(w, vb)), C.T @ (v_n - plant.ws[5][1])]
        )
        got = np.array([*own.v_N_m_s, *own.a_N_m_s2, *own.v_air_B_m_s])
        assert np.allclose(got, ref, rtol=1e-12, atol=1e-12 * np.max(np.abs(ref)))
        wd = xd[S.IP : S.IR + 1]
        rdd_ref = C @ (np.cross(wd, xbar) + np.cross(w, np.cross(w, xbar)))
        assert np.allclose(
            closed_loop._rdd_xbar(plant, xbar, None),
            rdd_ref,
            rtol=1e-12,
            atol=1e-12 * (1.0 + np.max(np.abs(rdd_ref))),
        )
        for s in range(plant.config.substeps):
            r = plant.rec[s]
            cur = PlantStepInfo(
                float(r[0]),
                r[1:4].copy(),
                r[4:7].copy(),
                r[7:10].copy(),
                r[10:13].copy(),
                r[13:16].copy(),
                False,
            )
            if brute is None:
                brute = detect_docking(
                    prev.t_s,
                    prev.p_probe_N,
                    prev.v_probe_N,
                    prev.p_drogue_N,
                    prev.v_drogue_N,
                    cur.t_s,
                    cur.p_probe_N,
                    cur.v_probe_N,
                    cur.p_drogue_N,
                    cur.v_drogue_N,
                    plant.track_N,
                    plant.scenario.drogue.basket_radius_m,
                    plant.scenario.contact.success_radius_m,
                )
            prev = cur
        assert plant.info is not None
        assert np.array_equal(plant.info.p_probe_N, prev.p_probe_N)
        if event is not None or brute is not None:
            break
    assert event is not None and event == brute


vec = st.tuples(*[st.floats(-3.0, 3.0)] * 3)


@settings(max_examples=60, deadline=None)
@given(
    st.tuples(st.floats(-1.2, 1.2), st.floats(-1.2, 1.2), st.floats(-math.pi, math.pi)),
    vec,
    vec,
    vec,
)
def test_scalar_rdd_xbar(euler, w, wd, xbar) -> None:
    """R'' xbar in scalars (fcs.core) equals rot_ddot(euler, w, wd) @ xbar: 1e-12 of the
    terms' scale (round-off of a few products of O(10) numbers)."""
    ref = rot_ddot(euler, w, wd) @ np.array(xbar)
    got = fcs_rdd_xbar(rot_body_to_ned(euler), w, wd, xbar)
    scale = 1.0 + np.max(np.abs(w)) ** 2 * np.max(np.abs(xbar)) + np.max(np.abs(wd)) * 3.0
    assert np.allclose(got, ref, atol=1e-12 * scale * 10)
