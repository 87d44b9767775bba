"""The FCS step's fast paths give what the plain formulations give.

- The compiled kernels (numba) equal their own Python source (``.py_func``) bit for bit:
  the inner loop (``fcs.inner_loop._law``, with and without the heave compensator) and the
  step's measured geometry (``fcs.core._geometry``, with and without a drogue sample).
- The kernel's heave filter (inlined in ``_law``) is ``heave_compensator`` (the readable
  form) bit for bit, over random filter states, parameters and inputs (hypothesis).
- The kernel's interpolation of the packed schedule (``Schedule.packed_table``) equals
  ``Schedule.at`` bit for bit: ``inner_law`` on the table at V and ``inner_step`` on
  ``at(V)`` give the same sticks and state.
- ``solve4`` (written-out Gaussian elimination) agrees with ``numpy.linalg.solve`` (LAPACK)
  to rounding, pivots, and raises ``LinAlgError`` on a singular matrix.
- ``fcs.core._advance`` (the per-step state rebuild) carries every other field over, as
  ``dataclasses.replace`` does.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fcs.core import FcsState, _advance, _geometry
from fcs.inner_loop import (
    InnerCommand,
    InnerState,
    _gains,
    _law,
    heave_compensator,
    inner_law,
    inner_step,
    solve4,
)
from fcs.params import InnerLoopParams
from fcs.planner import DroguePlan, HoldSegment
from fcs.schedule import Schedule
from link.messages import DrogueState, RefuelPhase

SCHED = Schedule.load()
P = InnerLoopParams()
P_NO_HEAVE = dataclasses.replace(P, heave_mode_wn_rad_s=0.0)
DT = 0.01


def _draw(rng: np.random.Generator) -> tuple:
    """A state, commands and measurements about level flight at 0-150 kt (beyond both ends
    of the 0-140 kt table, so the clamped branches run too)."""
    state = tuple(rng.normal(0.0, 0.05, 12).tolist())
    cmd = tuple(rng.normal(0.0, 0.1, 4).tolist())
    u = float(rng.uniform(-5.0, 78.0))
    meas = (
        *rng.normal(0.0, 0.2, 3).tolist(),  # euler
        *rng.normal(0.0, 0.3, 3).tolist(),  # omega_B
        u, *rng.normal(0.0, 3.0, 2).tolist(),  # v_air_B
        u, *rng.normal(0.0, 3.0, 2).tolist(),  # v_N
    )  # fmt: skip
    v_kt = float(np.hypot(meas[6], np.hypot(meas[7], meas[8])) / 0.514444)
    return state, cmd, meas, v_kt


@pytest.mark.parametrize("prm", [P, P_NO_HEAVE], ids=["heave", "no_heave"])
def test_compiled_law_is_its_python_source(prm: InnerLoopParams) -> None:
    """Exact: the kernel is compiled without fastmath (no reassociation, no FMA), so the
    machine code performs the same IEEE operations in the same order as the Python."""
    rng = np.random.default_rng(7)
    speeds, table = SCHED.packed_table()
    speeds_grid = speeds.tolist()
    for i in range(300):
        state, cmd, meas, v_kt = _draw(rng)
        if i < len(speeds_grid):
            v_kt = speeds_grid[i]  # on the table's points
        args = (state, cmd, meas, _gains(prm, DT), speeds, table, v_kt, DT, 0.0, 100.0)
        assert _law(*args) == _law.py_func(*args)


def test_compiled_geometry_is_its_python_source() -> None:
    """Exact, as above (the compiled trigonometry is the same libm's)."""
    rng = np.random.default_rng(10)

    def v3(scale: float, mean: float = 0.0) -> tuple[float, float, float]:
        a, b, c = rng.normal(mean, scale, 3).tolist()
        return a, b, c

    for i in range(300):
        args = (
            v3(0.3), v3(0.3), v3(500.0), v3(5.0, 55.0), v3(5.0, 55.0), (6.5, 0.0, 0.6),
            v3(500.0), v3(5.0, 55.0), v3(1.0), float(rng.uniform(0.0, 0.02)), i % 3 != 0,
            v3(0.3), 0.01 * (i % 2),
        )  # fmt: skip
        assert _geometry(*args) == _geometry.py_func(*args)


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    s12=st.tuples(st.floats(-20.0, 20.0), st.floats(-20.0, 20.0)),
    wn=st.floats(0.5, 200.0),
    zeta_p=st.floats(0.01, 2.0),
    zeta_f=st.floats(0.1, 3.0),
    dt=st.sampled_from([0.005, 0.01]),
    on=st.booleans(),
)
def test_kernel_heave_filter_is_heave_compensator(seed, s12, wn, zeta_p, zeta_f, dt, on) -> None:
    """The FCS step's filter (``_law``'s inlined biquad, through ``inner_law``) against
    ``heave_compensator``, exactly: the filter's input is the law's Zddot_des with the
    compensator bypassed (``heave_mode_wn_rad_s = 0``: nothing else of the law depends on
    it), its output and new states are the law's Zddot_des and heave states with it on."""
    state, cmd, meas, v_kt = _draw(np.random.default_rng(seed))
    state = (*state[:10], *s12)
    prm = dataclasses.replace(
        P, heave_mode_wn_rad_s=wn if on else 0.0, heave_mode_zeta=zeta_p, heave_comp_zeta=zeta_f
    )
    bypass = dataclasses.replace(prm, heave_mode_wn_rad_s=0.0)
    speeds, table = SCHED.packed_table()
    s = InnerState(*state)
    x = inner_law(s, cmd, meas, speeds, table, v_kt, bypass, dt)[4]  # the filter's input
    _, _, _, _, y, _, new = inner_law(s, cmd, meas, speeds, table, v_kt, prm, dt)
    assert (y, new.heave_s1, new.heave_s2) == heave_compensator(x, *s12, prm, dt)


def test_table_interpolation_is_schedule_at() -> None:
    """Exact: both interpolate (1 - f) row_i + f row_i+1 elementwise (same f, same rows)."""
    rng = np.random.default_rng(8)
    speeds, table = SCHED.packed_table()
    for i in range(200):
        state, cmd, meas, v_kt = _draw(rng)
        if i < speeds.size:
            v_kt = float(speeds[i])
        s = InnerState(*state)
        u, raw, od, edd, z_dd, sat, new = inner_law(s, cmd, meas, speeds, table, v_kt, P, DT)
        out, new_ref = inner_step(
            s, InnerCommand(*cmd), meas[0:3], meas[3:6], meas[6:9], meas[9:12],
            SCHED.at(v_kt), P, DT,
        )  # fmt: skip
        assert u == tuple(out.u_pct.tolist()) and raw == tuple(out.u_unclipped_pct.tolist())
        assert sat == out.saturated and new == new_ref
        assert od == tuple(out.omega_dot_des_rad_s2.tolist()) and z_dd == out.zddot_des_m_s2


def test_solve4_matches_lapack() -> None:
    """Random 4 x 4 systems (some with zero entries, forcing row swaps): |x - x_lapack| <=
    1e-13 cond(G) |x|_max. Both are backward stable (partial pivoting), so each forward
    error is a few eps cond(G) |x|; 1e-13 is ~450 eps, room for the two sums' orders."""
    rng = np.random.default_rng(9)
    for _ in range(2000):
        G = rng.normal(size=(4, 4))
        G[rng.random((4, 4)) < 0.2] = 0.0
        b = rng.normal(size=4)
        if abs(np.linalg.det(G)) < 1e-6:
            continue
        ref = np.linalg.solve(G, b)
        rows = tuple(tuple(G[i].tolist() + [float(b[i])]) for i in range(4))
        got = np.array(solve4(rows))
        tol = 1e-13 * np.linalg.cond(G) * max(1.0, float(np.abs(ref).max()))
        assert np.max(np.abs(got - ref)) <= tol


def test_solve4_pivots_and_refuses_singular() -> None:
    """A zero leading pivot needs a row swap (exact answer: a permutation); a zero row is
    singular, as numpy.linalg.solve says."""
    G = [[0.0, 1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0], [0.0, 0.0, 4.0, 0.0]]
    b = [3.0, 5.0, 8.0, 8.0]
    assert solve4(tuple(tuple(r + [v]) for r, v in zip(G, b, strict=True))) == (5.0, 3.0, 2.0, 4.0)
    G[2] = [0.0, 0.0, 0.0, 0.0]
    with pytest.raises(np.linalg.LinAlgError):
        solve4(tuple(tuple(r + [v]) for r, v in zip(G, b, strict=True)))
    with pytest.raises(np.linalg.LinAlgError):
        np.linalg.solve(np.array(G), np.array(b))


def test_advance_carries_every_field() -> None:
    """Every field set to a value of its own; _advance == dataclasses.replace."""
    st = FcsState(
        phase=RefuelPhase.APPROACH,
        engaged=True,
        inner=InnerState(*[0.1 * i for i in range(12)]),
        theta_bar_rad=0.01,
        phi_bar_rad=0.02,
        euler_ref_rad=(0.1, 0.2, 0.3),
        segment=HoldSegment((-5.0, 0.0, 0.0)),
        drogue_plan=DroguePlan(1.0, (2.0, 3.0, 4.0), 50.0),
        c_hold_N_m=(-5.0, 0.1, 0.2),
        drogue=DrogueState(1, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0), (0.0, 0.0, 0.0)),
        t_arm_s=1.5,
        auto_armed=True,
        auto_approached=True,
        contact_error_m=0.3,
        last_omega_B_rad_s=(0.4, 0.5, 0.6),
        last_time_us=99,
        last_c_PD_N_m=(0.7, 0.8, 0.9),
        pending=("breakaway",),
        attempts=2,
        final=True,
        t_hold_s=3.0,
        abort_stage=1,
        retreat_N_m=(-2.0, 0.1, 0.2),
        aborted=True,
        t_settle_s=4.0,
        separation_lost=True,
        lever_N_m=(9.0, 0.5, 1.0),
        kf=(5, (1.0,) * 9),
        dob=(0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2),
        tip_vz_f_m_s=0.25,
        servo_comp=(1.0, 2.0, 3.0, 4.0, 5.0, 6.0),
    )
    assert all(getattr(st, f.name) != f.default for f in dataclasses.fields(FcsState))
    new = dict(
        inner=InnerState(), drogue=None, theta_bar_rad=-1.0, phi_bar_rad=-2.0,
        last_c_PD_N_m=None, last_omega_B_rad_s=(1.0, 2.0, 3.0), last_time_us=123,
        kf=(7, (2.0,) * 9), dob=(1.0,) * 12, tip_vz_f_m_s=-0.5, servo_comp=(0.5,) * 6,
    )  # fmt: skip
    assert _advance(st, **new) == dataclasses.replace(st, **new)
