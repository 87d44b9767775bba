"""The sped-up plant kernels against their formulas as first written (``kernel_reference``):
the same equations, data and resolution, rearranged (per-blade affine terms, tan of a sum,
products by reciprocals, fdlibm's arc tangent), so equal to rounding: ~1e-12 of each output's
scale on random states. The change of docking error this makes is bounded in
``test_kernel_speedups_docking.py`` (slow)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from kernel_reference import _section_cl_cd, hose_deriv_ref, main_rotor_loads_ref

from plant_sim import hose as H
from plant_sim import trig
from plant_sim.plant import PlantConfig, PlantCore
from plant_sim.runs import RunDraw
from plant_sim.uh60.main_rotor import _section_cl_cd_inv, main_rotor_loads
from plant_sim.uh60.rotor_data import (
    G_ACL1,
    G_ACL2,
    G_ACL3,
    G_ACL4,
    G_AF0,
    G_AFD,
    G_AMAX,
    G_AS0,
    G_ASD,
    G_DCD,
    G_MS0,
    G_MSD,
)

REL = 1e-12


@pytest.fixture(scope="module")
def core() -> PlantCore:
    c = PlantCore(PlantConfig(scenario="kc130j-110kt", max_time_s=20.0))
    c.reset(RunDraw(0, 0, (0.0, 0.0, 0.0), 0.0, 0))
    return c


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b) / np.spacing(np.maximum(np.abs(a), np.abs(b)))


def test_atan2_within_two_ulp_of_the_c_library() -> None:
    rng = np.random.default_rng(3)
    n = 200_000
    y = rng.standard_normal(n) * 10.0 ** rng.uniform(-8, 8, n)
    x = rng.standard_normal(n) * 10.0 ** rng.uniform(-8, 8, n)
    # the reduction's break points, tiny and huge ratios
    edge = np.array(
        [0.4375, 0.6875, 1.1875, 2.4375, 1.0, 0.5, 1.5, 2.0**-28, 2.0**-30, 2.0**66, 1e300]
    )
    y = np.concatenate([y, edge, -edge, edge, -edge, np.nextafter(edge, 0.0)])
    x = np.concatenate([x, np.ones(len(edge)), np.ones(len(edge)), -np.ones(len(edge)),
                        -np.ones(len(edge)), np.ones(len(edge))])  # fmt: skip
    got = np.array([trig.atan2(float(a), float(b)) for a, b in zip(y, x, strict=True)])
    want = np.arctan2(y, x)
    assert _ulps(got, want).max() <= 2.0
    # zeros, infinities and NaN: the C library's own answers
    specials = [0.0, -0.0, math.inf, -math.inf, 1.0, -1.0]
    for a in specials:
        for b in specials:
            assert math.copysign(1.0, trig.atan2(a, b)) == math.copysign(1.0, math.atan2(a, b))
            assert trig.atan2(a, b) == math.atan2(a, b)
    assert math.isnan(trig.atan2(math.nan, 1.0)) and math.isnan(trig.atan2(1.0, math.nan))


def test_atan2_over_y_is_the_bend_over_its_sine() -> None:
    """The hose joints' beta / sin(beta) from sin^2 and cos, against atan2(s, c) / s."""
    rng = np.random.default_rng(7)
    beta = np.concatenate(
        [
            rng.uniform(0.0, math.pi, 20_000),
            10.0 ** rng.uniform(-14, -1, 5000),
            [0.0, 1e-13, math.atan(0.4375), np.nextafter(math.atan(0.4375), 1.0)],
        ]
    )
    s, c = np.sin(beta), np.cos(beta)  # of two unit vectors
    got = np.array([trig.atan2_over_y(float(a * a), float(b)) for a, b in zip(s, c, strict=True)])
    want = np.where(s > 1e-12, np.arctan2(s, c) / np.maximum(s, 1e-300), 1.0)
    assert np.allclose(got, want, rtol=1e-14, atol=0.0)


def test_section_coefficients_with_reciprocal_steps(core: PlantCore) -> None:
    g, _r, _dr, _tw, _dt, cl_s, cd_s, cl_f, cd_f, _lift = core.model.packed[1]
    rng = np.random.default_rng(4)
    for _ in range(20_000):
        alpha = float(rng.uniform(-180.0, 180.0))
        cg = float(rng.uniform(0.2, 1.0))
        mach = float(rng.uniform(-0.1, 1.1))
        args = (alpha, cg, mach, g[G_ACL1], g[G_ACL2], g[G_ACL3], g[G_ACL4], g[G_AMAX],
                g[G_MS0])  # fmt: skip
        want = _section_cl_cd(*args, g[G_MSD], g[G_AS0], g[G_ASD], g[G_AF0], g[G_AFD],
                              g[G_DCD], cl_s.shape[0], cl_s.shape[1], cd_s.shape[0],
                              cd_s.shape[1], cl_f.shape[0], cd_f.shape[0], cl_s, cd_s, cl_f,
                              cd_f)  # fmt: skip
        got = _section_cl_cd_inv(*args, 1.0 / g[G_MSD], g[G_AS0], 1.0 / g[G_ASD], g[G_AF0],
                                 1.0 / g[G_AFD], g[G_DCD], cl_s.shape[0], cl_s.shape[1],
                                 cd_s.shape[0], cd_s.shape[1], cl_f.shape[0], cd_f.shape[0],
                                 cl_s, cd_s, cl_f, cd_f)  # fmt: skip
        assert got == pytest.approx(want, rel=REL, abs=REL)


def _rotor_inputs(rng: np.random.Generator, x: np.ndarray) -> tuple[float, ...]:
    """Random main-rotor inputs around the trimmed 110 kt state ``x`` (flap, inflow and
    the hub's motion well beyond a docking's)."""
    u = rng.uniform
    return (
        float(u(-0.05, 0.15)), float(u(-0.1, 0.1)), float(u(-0.1, 0.1)), float(u(-0.02, 0.02)),
        float(u(-1, 1)), float(u(-1, 1)), float(u(-1, 1)), float(u(-0.5, 0.5)),
        float(u(0.0, 0.08)), float(u(-0.03, 0.03)), float(u(-0.03, 0.03)),
        float(u(0.0, 2 * math.pi)), float(u(25.0, 29.0)), float(u(-1, 1)),
        float(u(-10, 80)), float(u(-15, 15)), float(u(-10, 10)),
        float(u(-0.5, 0.5)), float(u(-0.5, 0.5)), float(u(-0.5, 0.5)),
        float(u(-1, 1)), float(u(-1, 1)), float(u(-1, 1)),
        float(u(-3, 3)), float(u(-3, 3)), float(u(-12, -7)),
        float(u(0.05, 0.35)), float(u(-0.1, 0.1)), float(u(-0.15, 0.1)),
        float(u(0.9, 1.3)), float(u(320, 345)),
    )  # fmt: skip


def test_main_rotor_loads_equal_the_reference(core: PlantCore) -> None:
    rt = core.model.packed[1]
    rng = np.random.default_rng(5)
    got, want = [], []
    for _ in range(400):
        a = _rotor_inputs(rng, core.x)
        got.append(main_rotor_loads(*a, *rt))
        want.append(main_rotor_loads_ref(*a, *rt))
    g, w = np.array(got), np.array(want)
    # each output against its own scale over the draws (the hub moments, small differences
    # of large element moments, against theirs)
    scale = np.abs(w).max(axis=0)
    err = np.abs(g - w) / np.where(scale > 0.0, scale, 1.0)
    assert err.max() <= REL, (err.max(axis=0), np.argmax(err.max(axis=0)))


@pytest.mark.parametrize("variant", ["scenario", "ro_kamman_reel"])
def test_hose_deriv_equals_the_reference(core: PlantCore, variant: str) -> None:
    lengths, hp0, w3, w1 = core.hose_packed
    hp = hp0.copy()
    if variant == "ro_kamman_reel":  # the other branches: C_n(Re), C_f(Re) and the reel
        hp[H.HP_CN_MODE] = 1.0
        hp[H.HP_REEL_ON] = 1.0
    n = lengths.shape[0]
    rng = np.random.default_rng(6)
    xh0 = core.xh.copy()
    tow_p = np.zeros(3)
    tow_v = np.array([56.6, 0.0, 0.0])
    for _ in range(200):
        xh = xh0.copy()
        xh[: 2 * n] += rng.uniform(-0.2, 0.2, 2 * n)
        xh[2 * n : 4 * n] = rng.uniform(-1.0, 1.0, 2 * n)
        if variant == "ro_kamman_reel":
            xh[4 * n] = lengths[0] * rng.uniform(0.95, 1.0)
            xh[4 * n + 1] = rng.uniform(-0.5, 0.5)
        tow_a = rng.uniform(-2.0, 2.0, 3)
        wind_mid = rng.uniform(-3.0, 3.0, (n, 3))
        wind_dr = rng.uniform(-3.0, 3.0, 3)
        f_c = rng.uniform(-50.0, 50.0, 3)
        outs = []
        for f in (H.hose_deriv, hose_deriv_ref):
            xd = np.zeros(H.n_state(n))
            dg = np.zeros(H.n_diag(n))
            f(xh, tow_p, tow_v, tow_a, wind_mid, wind_dr, f_c, 1.0, 1.5e-5, xd, dg, lengths,
              hp, np.zeros_like(w3), np.zeros_like(w1))  # fmt: skip
            outs.append(np.concatenate([xd, dg]))
        got, want = outs
        scale = np.maximum(np.abs(want), 1e-3 * np.abs(want).max())
        assert (np.abs(got - want) / scale).max() <= REL
