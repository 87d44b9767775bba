"""The plant's compiled RK4 loops are the method's readable form,
``plant_sim.integrator.rk4_reference``, bit for bit (hypothesis over states, steps and
turbulence fields): the UH-60's (``uh60_rk4_steps_xd``: each stage's derivative passed on as
the next one's ``xdot_prev``, the azimuth wrapped after each step), the dynamic tanker's
(``plant_sim.tanker._tanker_states``, from rest in the scenario's gusts) and the whole
plant's (``plant_sim.plant.full_rk4_steps``, helicopter and hose on one step), and the hose
benchmark's (``tools.bench_hose.run_hose``)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from plant_sim import tanker as tk
from plant_sim.atmosphere import isa
from plant_sim.integrator import rk4_reference, uh60_rk4_steps_xd
from plant_sim.scenario import load_scenario
from plant_sim.uh60 import states as S
from plant_sim.uh60.model import N_DIAG, UH60Model, uh60_deriv
from plant_sim.wind.field import pack_wind
from plant_sim.wind.layout import W_DX, W_XI0

MODEL = UH60Model.load()
LIGHT = load_scenario("light")


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n_steps=st.integers(1, 4),
    dt=st.sampled_from([0.0025, 0.005, 0.01]),
)
def test_uh60_loop_is_the_reference(seed: int, n_steps: int, dt: float) -> None:
    rng = np.random.default_rng(seed)
    x0 = rng.normal(0.0, 0.05, S.N_X)
    x0[S.IU] = rng.uniform(0.0, 75.0)
    x0[S.IOMEGA] = 27.0
    x0[S.IAZ] = rng.uniform(-1.0, 2.0 * math.pi + 1.0)  # the wrap, both ways
    u = rng.uniform(10.0, 90.0, 5)
    u[4] = 100.0
    wind = rng.normal(0.0, 3.0, (3, 3))
    xd0 = rng.normal(0.0, 0.5, S.N_X)
    atm = isa(1000.0)
    rho, a_sound = atm[0], atm[3]
    dg = np.empty(N_DIAG)

    def f(t: float, x: np.ndarray, xdot_prev: np.ndarray) -> np.ndarray:
        out = np.empty(S.N_X)
        uh60_deriv(x, u, wind, xdot_prev, rho, a_sound, out, dg, *MODEL.packed)
        return out

    x, k_prev = x0.copy(), xd0.copy()
    for _ in range(n_steps):
        x, k_prev = rk4_reference(f, 0.0, x, dt, f(0.0, x, k_prev))
        az = x[S.IAZ] % (2.0 * math.pi)
        x[S.IAZ] = az if az >= 0.0 else az + 2.0 * math.pi
    xd = xd0.copy()
    got = uh60_rk4_steps_xd(x0, xd, u, wind, dt, n_steps, rho, a_sound, *MODEL.packed)
    assert np.array_equal(got, x) and np.array_equal(xd, k_prev)


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), h=st.sampled_from([0.0025, 0.005]))
def test_tanker_loop_is_the_reference(seed: int, h: float) -> None:
    n = 100
    wp, grid, _ = pack_wind(LIGHT, np.random.default_rng(seed), duration_s=n * h + 1.0)
    tp, ap = tk.tanker_params(LIGHT), tk.autopilot_params(LIGHT)
    xi0, dx = float(wp[W_XI0]), float(wp[W_DX])
    states = np.zeros((n + 1, tk.N_TK))
    derivs = np.zeros((n + 1, tk.N_TK))
    tk._tanker_states(n, h, tp, ap, grid, xi0, dx, states, derivs)
    gust = np.zeros(3)

    def f(t: float, s: np.ndarray, _xdot_prev: np.ndarray) -> np.ndarray:
        out = np.zeros(tk.N_TK)
        tk._gust_tanker(t, s, tp, xi0, dx, grid, gust)
        tk._tk_deriv(s, gust, ap, out)
        return out

    s = np.zeros(tk.N_TK)
    for k in range(n + 1):
        k1 = f(k * h, s, s)
        assert np.array_equal(states[k], s) and np.array_equal(derivs[k], k1)
        s = rk4_reference(f, k * h, s, h, k1)[0]
    assert np.any(states[n] != 0.0)  # the gusts moved it


def test_joint_plant_loop_is_the_reference() -> None:
    """The plant's joint RK4 (``plant_sim.plant.full_rk4_steps``: helicopter and hose on one
    step, the derivative at the new state carried out as the next step's k1) against the
    reference on the joint state, a few steps of a turbulent docking's start. The
    derivative's held wind samples live in its workspace: each side runs on its own copy."""
    import copy

    from plant_sim.plant import N_REC, PlantConfig, PlantCore, full_deriv, full_rk4_steps
    from plant_sim.runs import RunDraw

    core = PlantCore(PlantConfig(scenario="light", max_time_s=5.0))
    core.reset(RunDraw(3, 0, (0.1, -0.1, 0.05), 2.0, 3))
    ref = copy.deepcopy(core)
    dt, n_steps, t0 = core.config.dt_s, 3, 0.0
    rec = np.zeros((n_steps, N_REC))
    full_rk4_steps(
        t0, dt, n_steps, core.x, core.xh, core.k1x, core.k1h, core.u, core.cfg_arr, core.tp,
        core.wind_steady, core.traj, core.r_pts_B, core.probe_B, rec, core.dg, core.hdg,
        core.ws, core.model.packed, core.hose_packed, core.wind_packed,
    )  # fmt: skip
    nx = ref.x.shape[0]

    def f(t: float, z: np.ndarray, zdot_prev: np.ndarray) -> np.ndarray:
        xd, hd = np.empty(nx), np.empty(z.shape[0] - nx)
        full_deriv(
            t, z[:nx].copy(), z[nx:].copy(), ref.u, zdot_prev[:nx].copy(), ref.cfg_arr, ref.tp,
            ref.wind_steady, ref.traj, ref.r_pts_B, xd, hd, ref.dg, ref.hdg, ref.ws,
            ref.model.packed, ref.hose_packed, ref.wind_packed,
        )  # fmt: skip
        return np.concatenate((xd, hd))

    z, k1 = np.concatenate((ref.x, ref.xh)), np.concatenate((ref.k1x, ref.k1h))
    z0, t = z.copy(), t0
    for s in range(n_steps):
        z, k4 = rk4_reference(f, t, z, dt, k1)
        az = z[S.IAZ] % (2.0 * math.pi)
        z[S.IAZ] = az if az >= 0.0 else az + 2.0 * math.pi
        t = t0 + (s + 1) * dt
        k1 = f(t, z, k4)
    assert np.array_equal(z, np.concatenate((core.x, core.xh)))
    assert np.array_equal(k1, np.concatenate((core.k1x, core.k1h)))
    assert not np.array_equal(z, z0)


def test_bench_hose_loop_is_the_reference() -> None:
    """``aar bench hose``'s compiled loop (``tools.bench_hose.run_hose``: the hose alone on
    the tanker's tow point) is the same RK4, bit for bit, on light turbulence."""
    from plant_sim import hose as hm
    from plant_sim.wind.field import wind_at
    from plant_sim.wind.layout import W_TDEV
    from tools.bench_hose import run_hose, setup

    dt, n = 1.0 / 200.0, 5
    s = setup("light", seed=3, duration_s=1.0, dt=dt)
    tp, ws, traj, lengths, hp = s["tp"], s["wind_steady"], s["traj"], s["lengths"], s["hp"]
    nh = lengths.shape[0]
    x0 = s["x"].copy()

    def f(t: float, x: np.ndarray, _xdot_prev: np.ndarray) -> np.ndarray:
        pt, vt, at = np.zeros(3), np.zeros(3), np.zeros(3)
        P, V = np.zeros((nh + 1, 3)), np.zeros((nh + 1, 3))
        tk.tow_point_into(t, tp, ws, traj, pt, vt, at)
        if tp[tk.TP_DYN] > 0.5:
            tk.tanker_ref_deviation_into(t, tp, traj, s["wp"][W_TDEV : W_TDEV + 3])
        hm.hose_nodes(x, pt, vt, P, V, lengths, hp, s["work3"], s["work1"])
        pts = np.vstack([0.5 * (P[:-1] + P[1:]), P[-1:]])
        W = np.zeros((nh + 1, 3))
        wind_at(pts, t, W, s["heli"], s["wp"], s["grid"], s["sc"])
        out = np.zeros(x.shape[0])
        diag = np.zeros(hm.N_DIAG_BASE + nh)
        hm.hose_deriv_after_nodes(
            x, pt, vt, at, W[:nh].copy(), W[nh].copy(), np.zeros(3), s["rho"], s["nu"], out,
            diag, lengths, hp, s["work3"], s["work1"],
        )  # fmt: skip
        return out

    x = x0.copy()
    for k in range(n):
        x = rk4_reference(f, k * dt, x, dt, f(k * dt, x, x))[0]
    got = x0.copy()
    run_hose(got, 0.0, dt, n, tp, ws, traj, s["rho"], s["nu"], s["heli"], s["wp"], s["grid"],
             s["sc"], lengths, hp, s["work3"], s["work1"], np.zeros((n, 3)),
             np.zeros((n, 3)))  # fmt: skip
    assert np.array_equal(got, x)
    assert not np.array_equal(got, x0)
