"""In-process closed loop: the full plant and the FCS cores wired directly, at the rates of
docs/design.md (plant 200 Hz, FCS 100 Hz, drogue telemetry 50 Hz). The same cores run in the SIL
processes.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from link.messages import DrogueState, RefuelPhase
from plant_sim.runs import RunDraw
from plant_sim.uh60 import states as S

if TYPE_CHECKING:
    from fcs.core import FcsCore
    from fcs.params import FcsParams
    from plant_sim.plant import PlantCore

CONTROLLERS = ("standard", "probe", "predictive")
OMEGA_DOT_WINDOW_S = 0.06  # ~ one blade passage, 2 pi / (4 x 27 rad/s) = 0.058 s


@dataclass(frozen=True)
class RunResult:
    """One docking run. ``history`` holds equal-length arrays sampled at the FCS rate:
    t_s (T,), e_m (T,3) the paper's error e (eq. 13), e_dot_m_s (T,3), p_PD_N_m (T,3) probe
    tip minus drogue (NED), a_D_N_m_s2 (T,3) drogue acceleration."""

    index: int
    root_seed: int
    controller: str
    crosswind_kt: float
    delta0_m: tuple[float, float, float]
    docked: bool  # the probe reached the drogue plane before the time limit
    success: bool  # docked and error <= 0.2 m
    docking_time_s: float  # NaN-free: -1.0 when not docked
    error_m: float  # ||x_P - x_D|| at the docking instant (or at the end when not docked)
    error_N_m: tuple[float, float, float]
    closure_rate_m_s: float
    lateral_rel_vel_m_s: float
    vertical_rel_vel_m_s: float
    inside_basket: bool
    delta_D_m_s2: float  # max_t ||xdd_D - xdd_D*||
    delta_R_m_s2: float  # max_t ||(Rdd* - Rdd) xbar||
    e_norm_max_m: float  # max_t ||e(t)||
    wall_s: float
    attempts: int = 1  # approaches flown (the FCS's count; 1 = the paper's single pass)
    history: dict[str, np.ndarray] = field(default_factory=dict, repr=False, compare=False)


def make_fcs(controller: str, **overrides: object) -> FcsCore:
    """An FcsCore with the default parameters, ``controller`` selected."""
    from fcs.core import FcsCore
    from fcs.params import default_path
    from link.params import ParamError

    if controller not in CONTROLLERS:
        raise ParamError(
            "controller", f"unknown controller {controller!r} (known: {', '.join(CONTROLLERS)})"
        )
    st = default_path().stat()
    prm = _default_params(st.st_mtime_ns, st.st_size)
    prm = dataclasses.replace(prm, outer=dataclasses.replace(prm.outer, controller=controller))
    for pid, value in overrides.items():
        prm = prm.set(pid, float(value))  # type: ignore[arg-type]
    return FcsCore(params=prm)


@functools.lru_cache(maxsize=2)
def _default_params(_mtime_ns: int, _size: int) -> FcsParams:
    """The packaged FCS parameters, parsed once while the file keeps its modification time
    and size (a campaign worker makes one FCS per run; FcsParams is frozen, so sharing it is
    safe)."""
    from fcs.params import load_params

    return load_params()


#: The FCS for a plant with its primary servos (``fly_docking(servos=True)``, ``aar campaign
#: --servos``; docs/turbulence.md, "Actuator dynamics"): the servo compensation at 0.008 s
#: (fcs/data/fcs.toml [inner] servo_comp_tau_s) and the predictive law's attitude loops at
#: 5 rad/s instead of 6 (its roll loop and command model; the servos' lag leaves less margin
#: there). Predictive law, 100 runs, first pass: light 52 % with the servos and none of
#: this, 100 % with the compensation; moderate 83 % with the compensation at 0.01 s and
#: 6 rad/s, 88 / 86 / 85 % at 5 rad/s, 90 / 88 / 85 % at 0.008 s and 5 rad/s (seeds 7 / 11 /
#: 13; without the servos 93 / 88 / 85 %; light at 0.008 s: 100 / 99 %, seeds 7 / 11).
SERVO_FCS_PARAMS: dict[str, float] = {
    "IL_SRV_TAU": 0.008,
    "PR_ROLL_WN": 5.0,
    "PR_ATT_CMD_WN": 5.0,
}


def fly_docking(
    draw: RunDraw,
    controller: str,
    max_time_s: float | None = None,
    scenario: str | None = None,
    record: bool = True,
    max_attempts: int | None = None,
    servos: bool = False,
    **fcs_params: object,
) -> RunResult:
    """Fly run ``draw`` with ``controller`` ('standard' or 'probe') in-process: PlantCore
    and FcsCore wired directly, the plant stepping one FCS period per FCS step, the drogue
    telemetry handed over on the steps the plant publishes it (50 Hz), exactly as the SIL
    processes exchange them. ``fcs_params``: FCS parameter overrides by MAVLink param id.
    ``servos``: the plant with its primary servos (``PlantConfig.servos``) and the FCS set
    for them (:data:`SERVO_FCS_PARAMS`, each unless given in ``fcs_params``).

    delta_D = max_t ||xdd_D - xdd_D*|| with xdd_D* = 0 (the planned drogue moves at constant
    velocity); delta_R = max_t ||(Rdd* - Rdd) xbar|| with Rdd* = 0 (constant planned
    attitude), Rdd xbar = R ([wdot]x + [w]x[w]x) xbar from the plant's true rates, with wdot
    the mean angular acceleration over the last ``OMEGA_DOT_WINDOW_S`` (one blade passage):
    the individual-blade rotor shakes the airframe at 4/rev (17 Hz, about 2.5 rad/s^2, i.e.
    ~25 m/s^2 at the probe tip but only ~2 mm of displacement), which is not the attitude
    motion the paper's delta_R bounds; the window average removes it, so delta_R counts from
    the first full window (t >= 0.06 s). e(t) from the plant's
    truth and the FCS's planned closure. Both maxima are taken while the FCS tracks
    (STATION_KEEP, APPROACH).
    """
    from plant_sim.plant import PlantConfig, PlantCore

    t_wall = time.perf_counter()
    cfg_kw: dict[str, object] = {}
    if max_time_s is not None:
        cfg_kw["max_time_s"] = float(max_time_s)
    if scenario is not None:
        cfg_kw["scenario"] = scenario
    if servos:
        cfg_kw["servos"] = True
        fcs_params = {**SERVO_FCS_PARAMS, **fcs_params}
    plant = PlantCore(PlantConfig(**cfg_kw))  # type: ignore[arg-type]
    if max_attempts is not None:
        fcs_params = {**fcs_params, "MD_MAX_ATT": int(max_attempts)}
    fcs = make_fcs(controller, **fcs_params)
    own, drogue = plant.reset(draw)
    dt = plant.config.fcs_period_us * 1e-6
    xbar = np.asarray(fcs.params.probe.xbar_B_m, dtype=float)
    xbar_f = (float(xbar[0]), float(xbar[1]), float(xbar[2]))
    hist: dict[str, list[Any]] = {
        k: []
        for k in (
            "t_s",
            "e_m",
            "e_dot_m_s",
            "p_PD_N_m",
            "a_D_N_m_s2",
            "rdd_xbar_N_m_s2",
            "euler_rad",
            "u_pct",
            "phase",
        )
    }
    d_D = d_R = e_max = 0.0
    n_win = max(1, round(OMEGA_DOT_WINDOW_S / dt))
    omegas: deque[tuple[float, float, float]] = deque()
    event = None
    pending_drogue: DrogueState | None = drogue
    while True:
        cmd, tel = fcs.step(own, pending_drogue, dt)
        info = plant.info
        assert info is not None
        # Python floats: the same IEEE operations as on the arrays, without their overhead
        xl = plant.x.tolist()
        omegas.append((xl[S.IP], xl[S.IQ], xl[S.IR]))
        if len(omegas) > n_win + 1:
            omegas.popleft()
        full_window = len(omegas) == n_win + 1
        wdot: tuple[float, float, float] | None = None
        if len(omegas) > 1:
            (a0, a1, a2), (b0, b1, b2) = omegas[-1], omegas[0]
            den = (len(omegas) - 1) * dt
            wdot = ((a0 - b0) / den, (a1 - b1) / den, (a2 - b2) / den)
        rdd = np.array(_rdd_xbar_f(xl, plant.k1x, xbar_f, wdot))
        p_PD = info.p_probe_N - info.p_drogue_N
        c_ref = tel.c_ref_N_m
        e_true = np.array([c_ref[0] - p_PD[0], c_ref[1] - p_PD[1], c_ref[2] - p_PD[2]])
        tracking = tel.phase in (RefuelPhase.APPROACH, RefuelPhase.STATION_KEEP)
        if tracking:
            d_D = max(d_D, _norm3(info.a_drogue_N))
            if full_window:  # before it, wdot would carry the 4/rev vibration
                d_R = max(d_R, _norm3(rdd))
            e_max = max(e_max, _norm3(e_true))
        if record:
            hist["t_s"].append(plant.t_s)
            hist["e_m"].append(e_true)
            hist["e_dot_m_s"].append(tel.e_dot_N_m_s)
            hist["p_PD_N_m"].append(p_PD)
            hist["a_D_N_m_s2"].append(info.a_drogue_N)
            hist["rdd_xbar_N_m_s2"].append(rdd)
            hist["euler_rad"].append(own.euler_rad)
            hist["u_pct"].append((cmd.lat_pct, cmd.lon_pct, cmd.col_pct, cmd.ped_pct))
            hist["phase"].append(int(tel.phase))
        if plant.done or fcs.episode_over:
            break
        own, pending_drogue, event = plant.step(cmd)
        if event is not None or plant.done:
            if record:
                info = plant.info
                assert info is not None
                hist["t_s"].append(plant.t_s)
                hist["e_m"].append(hist["e_m"][-1])
                hist["e_dot_m_s"].append(hist["e_dot_m_s"][-1])
                hist["p_PD_N_m"].append(info.p_probe_N - info.p_drogue_N)
                hist["a_D_N_m_s2"].append(info.a_drogue_N)
                hist["rdd_xbar_N_m_s2"].append(hist["rdd_xbar_N_m_s2"][-1])
                hist["euler_rad"].append(own.euler_rad)
                hist["u_pct"].append(hist["u_pct"][-1])
                hist["phase"].append(hist["phase"][-1])
            break
    if event is not None:
        err = np.asarray(event.error_N_m)
        docked, t_dock = True, event.time_us * 1e-6
        closure, lat, vert = (
            event.closure_rate_m_s,
            event.lateral_rel_vel_m_s,
            event.vertical_rel_vel_m_s,
        )
        inside, norm = event.inside_basket, event.error_norm_m
    else:
        info = plant.info
        assert info is not None
        err = info.p_probe_N - info.p_drogue_N
        docked, t_dock, closure, lat, vert, inside = False, -1.0, 0.0, 0.0, 0.0, False
        norm = float(np.linalg.norm(err))
    history = (
        {k: np.asarray(v, dtype=np.int8 if k == "phase" else float) for k, v in hist.items()}
        if record
        else {}
    )
    return RunResult(
        index=draw.index,
        root_seed=draw.root_seed,
        controller=controller,
        crosswind_kt=draw.crosswind_kt,
        delta0_m=draw.delta0_m,
        docked=docked,
        success=bool(docked and norm <= plant.scenario.contact.success_radius_m),
        docking_time_s=float(t_dock),
        error_m=float(norm),
        error_N_m=(float(err[0]), float(err[1]), float(err[2])),
        closure_rate_m_s=float(closure),
        lateral_rel_vel_m_s=float(lat),
        vertical_rel_vel_m_s=float(vert),
        inside_basket=bool(inside),
        delta_D_m_s2=d_D,
        delta_R_m_s2=d_R,
        e_norm_max_m=e_max,
        wall_s=time.perf_counter() - t_wall,
        attempts=max(1, fcs.state.attempts),
        history=history,
    )


def _rdd_xbar(plant: PlantCore, xbar: np.ndarray, wdot: np.ndarray | None) -> np.ndarray:
    """R'' xbar = R ([wdot]x + [w]x [w]x) xbar (NED) from the plant's true state; ``wdot``
    (body, rad/s^2) given, or the instantaneous one when None."""
    wd = None if wdot is None else (float(wdot[0]), float(wdot[1]), float(wdot[2]))
    b = (float(xbar[0]), float(xbar[1]), float(xbar[2]))
    return np.array(_rdd_xbar_f(plant.x.tolist(), plant.k1x, b, wd))


def _rdd_xbar_f(
    x: list[float],
    xd: np.ndarray,
    xbar: tuple[float, float, float],
    wdot: tuple[float, float, float] | None,
) -> tuple[float, float, float]:
    """:func:`_rdd_xbar` on Python floats: the state ``x`` as a list, ``xd`` the derivative
    (read only when ``wdot`` is None). Scalar arithmetic: np.cross costs more than the
    arithmetic on 3-vectors, and this runs every FCS step."""
    w0, w1, w2 = x[S.IP], x[S.IQ], x[S.IR]
    if wdot is None:
        d0, d1, d2 = float(xd[S.IP]), float(xd[S.IQ]), float(xd[S.IR])
    else:
        d0, d1, d2 = wdot
    b0, b1, b2 = xbar
    # w x xbar, then w x (w x xbar), plus wdot x xbar
    c0, c1, c2 = w1 * b2 - w2 * b1, w2 * b0 - w0 * b2, w0 * b1 - w1 * b0
    v0 = (d1 * b2 - d2 * b1) + (w1 * c2 - w2 * c1)
    v1 = (d2 * b0 - d0 * b2) + (w2 * c0 - w0 * c2)
    v2 = (d0 * b1 - d1 * b0) + (w0 * c1 - w1 * c0)
    phi, th, psi = x[S.IPHI], x[S.ITHETA], x[S.IPSI]
    cf, sf, ct, st, cp, sp = (
        math.cos(phi),
        math.sin(phi),
        math.cos(th),
        math.sin(th),
        math.cos(psi),
        math.sin(psi),
    )
    return (
        ct * cp * v0 + (sf * st * cp - cf * sp) * v1 + (cf * st * cp + sf * sp) * v2,
        ct * sp * v0 + (sf * st * sp + cf * cp) * v1 + (cf * st * sp - sf * cp) * v2,
        -st * v0 + sf * ct * v1 + cf * ct * v2,
    )  # fmt: skip


def _norm3(v: np.ndarray) -> float:
    """||v|| of a 3-vector (scalar arithmetic: np.linalg.norm's call overhead dominates)."""
    a, b, c = float(v[0]), float(v[1]), float(v[2])
    return math.sqrt(a * a + b * b + c * c)
