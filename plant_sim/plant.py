"""The whole plant, wired in one place: UH-60 + KC-130J tanker + hose-drogue + the air.

Order of evaluation inside one derivative call (:func:`full_deriv`); subsystems return
loads or derivatives, only the integrator (:func:`full_rk4_steps`) advances the state:

1. tanker: tow-point position, velocity, acceleration at time t (``tanker.tow_point_into``);
2. atmosphere: ISA density and speed of sound at the helicopter's altitude; the hose uses
   the scenario's air (the same ISA at the tanker altitude unless overridden);
3. wind at the helicopter's sample points (hub, fuselage reference, tail), in the body
   offsets of the airframe data: steady crosswind + Dryden frozen field + tanker wake
   (``wind.wind_at``; the helicopter's own bow wave is not applied to itself); the wake
   there is evaluated every 10 ms and extrapolated in between
   (``wind.field.wind_at_held``), the turbulence at every stage;
4. the UH-60 (``uh60.model.uh60_deriv``: controls, main rotor, tail rotor, engine,
   fuselage, empennage, rigid body); its longitudinal input is the commanded (pilot's) stick
   plus the pitch-bias actuator's position (``uh60.pba``, when ``[pba] enabled``), which
   ``PlantCore.step`` holds over each FCS period and moves once per period;
5. wind at the hose link midpoints and the drogue, now including the helicopter's bow wave
   (its position, velocity, heading and rotor thrust from step 4); the wake and bow wave
   there are evaluated every 10 ms and extrapolated in between
   (``wind.field.wind_at_held``), the turbulence at every stage;
6. hose and drogue (``hose.hose_deriv_after_nodes``: the kinematics of step 5 reused,
   tensions solved in the call).

Contact (``contact.detect_docking``) is judged after every integration step from the probe
tip and the drogue positions at the step ends (interpolated inside the step); ``step``
screens the sub-steps by the sign of the along-track offset first and calls it only where
the sign may change (the same events, without a Python call per sub-step). The run ends
at contact: no probe-drogue coupling is modelled.

Integration: fixed-step RK4 at ``plant_rate_hz`` (200 Hz) on the joint state (helicopter 28,
hose 4N+2), with the first stage of each step evaluated at the end of the previous one
(first-same-as-last bookkeeping: no extra evaluations), so the accelerations at every step
end (own-ship and drogue telemetry) are exact derivative values, not differences.
The acceleration-dependent rotor loads take the previous stage's derivative
(``uh60.model`` docstring).

Start (docs/design.md, "The paper's scenario"): the hose at its static equilibrium in the run's
steady air (crosswind and tanker wake); the helicopter trimmed in formation -- in the air it
flies through at its hub, fuselage and tail (crosswind and wake), at the tanker's ground
velocity, so both crab into the crosswind and hold the northbound track -- with its probe
tip ``start_gap_m`` behind the drogue along the track, then offset by the run's delta0 on
each axis (``PlantCore.reset``). A process keeps the set-up of its last draws
(``SETUP_CACHE_SIZE``), so a campaign worker flying the next law of a draw starts from it: the
same numbers, without the trims.
"""

from __future__ import annotations

import functools
import math
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import njit

from link.messages import ActuatorCommand, DockingEvent, DrogueState, OwnShipState
from link.params import ParamError, load_dataclass, read_toml, spec
from link.settings import RateSettings
from plant_sim import hose as H
from plant_sim import tanker as TK
from plant_sim.atmosphere import isa
from plant_sim.borrow import borrowed, keep
from plant_sim.contact import detect_docking, track_unit
from plant_sim.runs import RunDraw
from plant_sim.scenario import Scenario, load_scenario
from plant_sim.uh60 import states as S
from plant_sim.uh60.model import D_THRUST, D_VEQ, N_DIAG, UH60Model, uh60_deriv
from plant_sim.uh60.pba import PitchBiasActuator
from plant_sim.uh60.rigid_body import c_body_to_ned_into
from plant_sim.uh60.servos import PrimaryServos
from plant_sim.wind.bow_wave import HS_P, HS_PSI, HS_THRUST, HS_V, HS_VALID, HS_VI, N_HELI
from plant_sim.wind.field import make_hold, pack_wind, wind_at, wind_at_held
from plant_sim.wind.layout import W_TDEV

if TYPE_CHECKING:
    from plant_sim.equilibrium import Equilibrium

_TWO_PI = 2.0 * math.pi
KT = 1852.0 / 3600.0
FORMATION_PASSES = 2  # formation trims, each re-sampling the wake at the new attitude
# PlantCore.step pre-screens sub-steps for a drogue-plane crossing with this margin (m) on
# the along-track position: 1 um, orders above the 1e-12 m round-off between its sum and
# contact.along_track's dot product, so every crossing reaches detect_docking
_CROSS_MARGIN_M = 1e-6


@dataclass(frozen=True)
class PlantConfig:
    """The plant process's own parameters (defaults here; ``aar plant --plant-config TOML``
    reads a ``[plant]`` table over them)."""

    scenario: str = field(default="paper", metadata=spec(doc="scenario name (aar drogue)"))
    weight_lb: float = field(
        default=16000.0, metadata=spec("lb", 12000.0, 22000.0, "gross weight (docs/uh60.md §2.1)")
    )
    probe_B_m: tuple[float, float, float] = field(
        default=(9.4, 0.8, -0.1),
        metadata=spec("m", -20.0, 20.0, "probe tip from the CG, body FRD (docs/uh60.md §6.4, EST)"),
    )
    start_gap_m: float = field(
        default=5.0, metadata=spec("m", 0.5, 100.0, "probe tip behind the drogue at t = 0")
    )
    plant_rate_hz: int = field(default=200, metadata=spec("Hz", 50, 2000, "RK4 step rate"))
    fcs_rate_hz: int = field(default=100, metadata=spec("Hz", 10, 1000, "FCS / state rate"))
    drogue_rate_hz: int = field(default=50, metadata=spec("Hz", 1, 1000, "drogue telemetry"))
    max_time_s: float = field(
        default=60.0, metadata=spec("s", 1.0, 3600.0, "end of a run without contact")
    )
    pba: bool = field(
        default=True,
        metadata=spec(doc="pitch-bias actuator in the control path (uh60.pba; off: bare path)"),
    )
    servos: bool = field(
        default=False,
        metadata=spec(doc="primary servo lag on lat/lon/col (uh60.servos; off: at once)"),
    )

    def __post_init__(self) -> None:
        if self.plant_rate_hz % self.fcs_rate_hz:
            raise ParamError("plant.plant_rate_hz", "must be an integer multiple of fcs_rate_hz")
        if self.fcs_rate_hz % self.drogue_rate_hz:
            raise ParamError("plant.fcs_rate_hz", "must be an integer multiple of drogue_rate_hz")
        if 1_000_000 % self.plant_rate_hz:
            raise ParamError("plant.plant_rate_hz", "must divide 1 000 000 (integer-us steps)")

    @property
    def substeps(self) -> int:
        return self.plant_rate_hz // self.fcs_rate_hz

    @property
    def dt_s(self) -> float:
        return 1.0 / self.plant_rate_hz

    @property
    def fcs_period_us(self) -> int:
        return 1_000_000 // self.fcs_rate_hz

    @property
    def drogue_every(self) -> int:
        """Drogue telemetry every this many FCS periods."""
        return self.fcs_rate_hz // self.drogue_rate_hz


#: PlantConfig's rate fields and the link settings' ``rates.*`` they must equal
RATE_FIELDS = (
    ("plant_rate_hz", "plant_hz"),
    ("fcs_rate_hz", "fcs_hz"),
    ("drogue_rate_hz", "drogue_hz"),
)

#: The tanker ground track (deg) the FCS flies: its planner runs the planned drogue x_D* along
#: N's x axis (fcs.planner; docs/design.md, "The paper's scenario"). A plant core refuses a
#: scenario with another track at start rather than fly it with an FCS that assumes north.
FCS_TRACK_DEG = 0.0


def load_plant_config(
    path: str | None = None, rates: RateSettings | None = None, **overrides: object
) -> PlantConfig:
    """PlantConfig from a TOML file (one ``[plant]`` table; anything else in the file is
    refused, naming it) or the defaults, then ``overrides``. ``rates`` (the link settings'):
    the one source of the three rates; a file that sets one to another value is refused,
    naming it."""
    table: dict[str, object] = {}
    if path is not None:
        doc = read_toml(path)
        for key in doc:
            if key != "plant":
                raise ParamError(key, f"unknown in {path}: a plant file holds one [plant] table")
        table = dict(doc.get("plant", {}))
    table.update({k: v for k, v in overrides.items() if v is not None})
    if rates is not None:
        for key, link_key in RATE_FIELDS:
            hz = getattr(rates, link_key)
            if key in table and table[key] != hz:
                raise ParamError(
                    f"plant.{key}",
                    f"{table[key]} Hz against rates.{link_key} = {hz} Hz of the link settings "
                    "(the rates are set there only)",
                )
            table[key] = hz
    return load_dataclass(PlantConfig, table, "plant")


def check_rates(config: PlantConfig, rates: RateSettings) -> None:
    """ParamError naming the first of the link settings' rates that a core built with
    ``config`` would not keep (it steps, stamps and publishes by its own copy)."""
    for key, link_key in RATE_FIELDS:
        if getattr(config, key) != getattr(rates, link_key):
            raise ParamError(
                f"rates.{link_key}",
                f"{getattr(rates, link_key)} Hz, but the plant core runs {key} = "
                f"{getattr(config, key)} Hz: build it from the link settings' rates",
            )


# ---------------------------------------------------------------------------------------
# numba kernels
# ---------------------------------------------------------------------------------------


# The workspace tuple of make_workspace: tow point p, v, a (3); C_NB (3, 3); the helicopter's
# wind sample points (hub, fuselage, tail; 3, 3) and their wind; the helicopter as the bow-wave
# model sees it and the same flagged off (N_HELI, plant_sim.wind.bow_wave layout); hose node
# positions and velocities (n + 1, 3); hose wind points and their wind (n + 1, 3); contact
# force (3); the wind holds of the hose points and of the helicopter's (plant_sim.wind.field).
(WS_TOW_P, WS_TOW_V, WS_TOW_A, WS_C, WS_PTS_H, WS_W_H, WS_BW, WS_BW_OFF, WS_P_NODES,
 WS_V_NODES, WS_PTS_HOSE, WS_W_HOSE, WS_F_CONTACT, WS_W_HOLD, WS_W_HOLD_H) = range(15)  # fmt: skip
N_WS = 15

# A step record of full_rk4_steps (one row per RK4 step): time (s), then NED vectors of 3
REC_T, REC_P_PROBE, REC_V_PROBE, REC_P_DROGUE, REC_V_DROGUE, REC_A_DROGUE = 0, 1, 4, 7, 10, 13
N_REC = 16


@njit(cache=True, inline="always")
def full_deriv(
    t: float,
    x: np.ndarray,
    xh: np.ndarray,
    u: np.ndarray,
    xdot_prev: np.ndarray,
    cfg: np.ndarray,
    tp: np.ndarray,
    wind_steady: np.ndarray,
    traj: np.ndarray,
    r_pts_B: np.ndarray,
    xd_out: np.ndarray,
    xhd_out: np.ndarray,
    dg: np.ndarray,
    hdg: np.ndarray,
    ws: tuple[np.ndarray, ...],
    heli_packed: tuple[Any, ...],
    hose_packed: tuple[np.ndarray, ...],
    wind_packed: tuple[np.ndarray, ...],
) -> None:
    """Joint derivative (module docstring for the order). ``cfg`` = [rho_hose, nu_hose];
    ``r_pts_B`` (3, 3): hub, fuselage reference, tail from the CG (body FRD); ``ws``: the
    workspace tuple of :func:`make_workspace`. Fills xd_out (28), xhd_out (4N+2), dg, hdg."""
    (
        tow_p,
        tow_v,
        tow_a,
        c,
        pts_h,
        w_h,
        bw,
        bw_off,
        p_nodes,
        v_nodes,
        pts_hose,
        w_hose,
        f_contact,
        w_hold,
        w_hold_h,
    ) = ws
    n = p_nodes.shape[0] - 1
    TK.tow_point_into(t, tp, wind_steady, traj, tow_p, tow_v, tow_a)
    if tp[TK.TP_DYN] > 0.5:  # the wake follows the dynamic tanker
        TK.tanker_ref_deviation_into(t, tp, traj, wind_packed[0][W_TDEV : W_TDEV + 3])
    rho, _p, _T, a_sound, _nu = isa(-x[S.IZ])
    c_body_to_ned_into(x[S.IPHI], x[S.ITHETA], x[S.IPSI], c)
    for k in range(3):
        for i in range(3):
            pts_h[k, i] = x[S.IX + i] + (
                c[i, 0] * r_pts_B[k, 0] + c[i, 1] * r_pts_B[k, 1] + c[i, 2] * r_pts_B[k, 2]
            )
    wind_at_held(pts_h, t, w_h, bw_off, w_hold_h, *wind_packed)  # the wake: every 10 ms
    uh60_deriv(x, u, w_h, xdot_prev, rho, a_sound, xd_out, dg, *heli_packed)
    # helicopter as seen by the bow-wave model (plant_sim.wind.bow_wave layout)
    for i in range(3):
        bw[HS_P + i] = x[S.IX + i]
        bw[HS_V + i] = c[i, 0] * x[S.IU] + c[i, 1] * x[S.IV] + c[i, 2] * x[S.IW]
    bw[HS_PSI] = x[S.IPSI]
    bw[HS_THRUST] = dg[D_THRUST]
    bw[HS_VI] = 0.0
    bw[HS_VALID] = 1.0
    H.hose_nodes(xh, tow_p, tow_v, p_nodes, v_nodes, *hose_packed)
    for j in range(n):
        for i in range(3):
            pts_hose[j, i] = 0.5 * (p_nodes[j, i] + p_nodes[j + 1, i])
    for i in range(3):
        pts_hose[n, i] = p_nodes[n, i]
    wind_at_held(pts_hose, t, w_hose, bw, w_hold, *wind_packed)  # wake, bow wave: every 10 ms
    H.hose_deriv_after_nodes(
        xh,
        tow_p,
        tow_v,
        tow_a,
        w_hose[:n],
        w_hose[n],
        f_contact,
        cfg[0],
        cfg[1],
        xhd_out,
        hdg,
        *hose_packed,
    )


@njit(cache=True, inline="always")
def _stage(
    t: float,
    x: np.ndarray,
    xh: np.ndarray,
    a: float,
    kx: np.ndarray,
    kh: np.ndarray,
    xs: np.ndarray,
    hs: np.ndarray,
    u: np.ndarray,
    out_x: np.ndarray,
    out_h: np.ndarray,
    dg: np.ndarray,
    hdg: np.ndarray,
    args: tuple[np.ndarray, ...],
    packs: tuple[Any, ...],
) -> None:
    """One RK4 stage: the derivative at (x + a kx, xh + a kh), kx passed as xdot_prev."""
    for i in range(x.shape[0]):
        xs[i] = x[i] + a * kx[i]
    for i in range(xh.shape[0]):
        hs[i] = xh[i] + a * kh[i]
    cfg, tp, wind_steady, traj, r_pts_B = args
    ws, heli_packed, hose_packed, wind_packed = packs
    full_deriv(t, xs, hs, u, kx, cfg, tp, wind_steady, traj, r_pts_B, out_x, out_h, dg, hdg,
               ws, heli_packed, hose_packed, wind_packed)  # fmt: skip


@njit(cache=True)
def full_rk4_steps(
    t0: float,
    dt: float,
    n_steps: int,
    x: np.ndarray,
    xh: np.ndarray,
    k1x: np.ndarray,
    k1h: np.ndarray,
    u: np.ndarray,
    cfg: np.ndarray,
    tp: np.ndarray,
    wind_steady: np.ndarray,
    traj: np.ndarray,
    r_pts_B: np.ndarray,
    probe_B: np.ndarray,
    rec: np.ndarray,
    dg: np.ndarray,
    hdg: np.ndarray,
    ws: tuple[np.ndarray, ...],
    heli_packed: tuple[Any, ...],
    hose_packed: tuple[np.ndarray, ...],
    wind_packed: tuple[np.ndarray, ...],
) -> None:
    """Advance (x, xh) ``n_steps`` RK4 steps of ``dt`` in place. ``k1x``/``k1h`` hold the
    derivative at the current state (in) and at the new state (out); ``dg``/``hdg`` the
    diagnostics there. ``rec`` (n_steps, N_REC) gets, at each step end (``REC_*`` columns): t, probe
    tip p (3) and v (3) NED, drogue p (3), v (3), a (3)."""
    # below this point every array is a borrowed view (plant_sim.borrow): the caller holds the
    # arguments for the call, and the local arrays are kept to its end; no reference counts
    # are taken or dropped in the steps
    (x, xh, k1x, k1h, u, cfg, tp, wind_steady, traj, r_pts_B, probe_B, rec, dg,
     hdg) = borrowed((x, xh, k1x, k1h, u, cfg, tp, wind_steady, traj, r_pts_B, probe_B, rec,
                      dg, hdg))  # fmt: skip
    ws, heli_packed, hose_packed, wind_packed = borrowed(
        (ws, heli_packed, hose_packed, wind_packed)
    )
    nx = x.shape[0]
    nh = xh.shape[0]
    work_x = np.empty((4, nx))
    work_h = np.empty((4, nh))
    xs, k2x, k3x, k4x = borrowed((work_x[0], work_x[1], work_x[2], work_x[3]))
    hs, k2h, k3h, k4h = borrowed((work_h[0], work_h[1], work_h[2], work_h[3]))
    p_nodes = ws[WS_P_NODES]
    v_nodes = ws[WS_V_NODES]
    c = ws[WS_C]
    n = p_nodes.shape[0] - 1
    h2 = 0.5 * dt
    t = t0
    args = (cfg, tp, wind_steady, traj, r_pts_B)
    packs = (ws, heli_packed, hose_packed, wind_packed)
    for s in range(n_steps):
        _stage(t + h2, x, xh, h2, k1x, k1h, xs, hs, u, k2x, k2h, dg, hdg, args, packs)
        _stage(t + h2, x, xh, h2, k2x, k2h, xs, hs, u, k3x, k3h, dg, hdg, args, packs)
        _stage(t + dt, x, xh, dt, k3x, k3h, xs, hs, u, k4x, k4h, dg, hdg, args, packs)
        for i in range(nx):
            x[i] += dt / 6.0 * (k1x[i] + 2.0 * k2x[i] + 2.0 * k3x[i] + k4x[i])
        for i in range(nh):
            xh[i] += dt / 6.0 * (k1h[i] + 2.0 * k2h[i] + 2.0 * k3h[i] + k4h[i])
        az = x[S.IAZ] % _TWO_PI
        x[S.IAZ] = az if az >= 0.0 else az + _TWO_PI
        t = t0 + (s + 1) * dt
        # first stage of the next step = derivative at the new state (k4 as the previous)
        full_deriv(t, x, xh, u, k4x, cfg, tp, wind_steady, traj, r_pts_B, k1x, k1h, dg, hdg,
                   ws, heli_packed, hose_packed, wind_packed)  # fmt: skip
        # record: probe tip (c holds C_NB at the new state after full_deriv)
        rec[s, REC_T] = t
        om0, om1, om2 = x[S.IP], x[S.IQ], x[S.IR]
        wx = om1 * probe_B[2] - om2 * probe_B[1]
        wy = om2 * probe_B[0] - om0 * probe_B[2]
        wz = om0 * probe_B[1] - om1 * probe_B[0]
        for i in range(3):
            rp = c[i, 0] * probe_B[0] + c[i, 1] * probe_B[1] + c[i, 2] * probe_B[2]
            rec[s, REC_P_PROBE + i] = x[S.IX + i] + rp
            vb = c[i, 0] * (x[S.IU] + wx) + c[i, 1] * (x[S.IV] + wy) + c[i, 2] * (x[S.IW] + wz)
            rec[s, REC_V_PROBE + i] = vb
            rec[s, REC_P_DROGUE + i] = p_nodes[n, i]
            rec[s, REC_V_DROGUE + i] = v_nodes[n, i]
            rec[s, REC_A_DROGUE + i] = hdg[H.DG_A_DR + i]
    keep(work_x)
    keep(work_h)


@njit(cache=True)
def _own_ship_into(x: np.ndarray, xd: np.ndarray, wind_fus_N: np.ndarray, out: np.ndarray) -> None:
    """Own-ship vectors into ``out`` (9,): CG velocity NED, CG acceleration NED
    (C (vdot_B + omega x v_B)), air-relative body velocity C^T (v_N - wind at the fuselage)."""
    c = np.empty((3, 3))
    c_body_to_ned_into(x[S.IPHI], x[S.ITHETA], x[S.IPSI], c)
    u, v, w = x[S.IU], x[S.IV], x[S.IW]
    p, q, r = x[S.IP], x[S.IQ], x[S.IR]
    ab0 = xd[S.IU] + (q * w - r * v)
    ab1 = xd[S.IV] + (r * u - p * w)
    ab2 = xd[S.IW] + (p * v - q * u)
    for i in range(3):
        out[i] = c[i, 0] * u + c[i, 1] * v + c[i, 2] * w
        out[3 + i] = c[i, 0] * ab0 + c[i, 1] * ab1 + c[i, 2] * ab2
    d0 = out[0] - wind_fus_N[0]
    d1 = out[1] - wind_fus_N[1]
    d2 = out[2] - wind_fus_N[2]
    for i in range(3):
        out[6 + i] = c[0, i] * d0 + c[1, i] * d1 + c[2, i] * d2


def make_workspace(n_links: int) -> tuple[np.ndarray, ...]:
    """Scratch arrays of :func:`full_deriv` (a tuple, so numba sees fixed types), in the
    order of the ``WS_*`` indices."""
    return (
        np.zeros(3), np.zeros(3), np.zeros(3), np.zeros((3, 3)),
        np.zeros((3, 3)), np.zeros((3, 3)), np.zeros(N_HELI), np.zeros(N_HELI),
        np.zeros((n_links + 1, 3)), np.zeros((n_links + 1, 3)),
        np.zeros((n_links + 1, 3)), np.zeros((n_links + 1, 3)), np.zeros(3),
        make_hold(n_links + 1), make_hold(3),
    )  # fmt: skip


# ---------------------------------------------------------------------------------------
# trim cache (a trim costs seconds; the start state depends only on speed, altitude, weight)
# ---------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=8)
def _trim_cached(
    speed_kt: float, alt_m: float, weight_lb: float, pba: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Still-air trim: state, controls and the trim's last Jacobian (the formation trims
    start from all three; callers copy before changing them)."""
    from plant_sim.uh60.trim import trim

    model = _model_cached(weight_lb, pba)
    tr = trim(model, speed_kt, alt_m)
    return tr.x.copy(), tr.u.copy(), None if tr.jacobian is None else tr.jacobian.copy()


@functools.lru_cache(maxsize=4)
def _model_cached(weight_lb: float, pba: bool = True) -> UH60Model:
    return UH60Model.load(weight_lb=weight_lb, pba=pba)


# ---------------------------------------------------------------------------------------
# set-up cache: a campaign flies each draw once per law, often in the same worker process
# ---------------------------------------------------------------------------------------

#: draws whose set-up (air, tanker trajectory, hose equilibrium, formation trims) a process
#: keeps, most recent first: a campaign's tasks come draw by draw, every law in turn, so a
#: worker often flies the next law of a draw it has just flown (a few MB each: the frozen
#: field and the tanker's trajectory)
SETUP_CACHE_SIZE = 2
#: the attributes PlantCore.reset's set-up steps (_reset_air_and_tanker, _reset_hose,
#: _trim_in_formation) give the core; with the trimmed (x, u), all that the rest of reset and
#: the run read from them. A function of PlantCore._setup_key's (config, scenario, draw):
#: equal inputs give the same numbers, so a run set up from the cache is the same to the bit
#: (tests/plant/test_setup_cache.py). Stored and handed out as copies: a run writes into
#: some of these arrays (the workspace, the wind parameters' tanker deviation).
_SETUP_ATTRS = (
    "scenario", "draw", "wind_packed", "tp", "wind_steady", "traj",
    "hose_packed", "cfg_arr", "xh", "n_links", "ws", "track_N", "_track_f",
    "r_pts_B", "formation_residual", "_veq_start_m_s", "probe_B",
)  # fmt: skip
_SETUP_CACHE: OrderedDict[tuple[Any, ...], tuple[Any, ...]] = OrderedDict()


def clear_setup_cache() -> None:
    """Forget the kept set-ups (a benchmark timing the set-up itself calls this first)."""
    _SETUP_CACHE.clear()


def _copied(v: Any) -> Any:
    """A copy of ``v`` down to its arrays (tuples, dicts and arrays rebuilt; the rest is
    immutable and shared)."""
    if isinstance(v, np.ndarray):
        return v.copy()
    if isinstance(v, tuple):
        return tuple(_copied(e) for e in v)
    if isinstance(v, dict):
        return {k: _copied(e) for k, e in v.items()}
    return v


def _all_c_contiguous(vals: tuple[Any, ...]) -> bool:
    """True if every array in ``vals`` (tuples searched) is C-contiguous, so its copy has the
    same numba type (a copy of another layout would compile, and may round, differently)."""
    for v in vals:
        if isinstance(v, np.ndarray) and not v.flags.c_contiguous:
            return False
        if isinstance(v, tuple) and not _all_c_contiguous(v):
            return False
    return True


# ---------------------------------------------------------------------------------------
# the plant core (pure step function; the process shell owns time and I/O)
# ---------------------------------------------------------------------------------------


@dataclass
class PlantStepInfo:
    """Truth the plant knows after a step (for logs, histories and the harness)."""

    t_s: float
    p_probe_N: np.ndarray
    v_probe_N: np.ndarray
    p_drogue_N: np.ndarray
    v_drogue_N: np.ndarray
    a_drogue_N: np.ndarray
    slack: bool


def _record_fields(
    r: np.ndarray,
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """A step record's row as PlantStepInfo's first fields (t, probe p, v, drogue p, v, a):
    views into one copy of the row (nothing writes into them; one copy costs less than five)."""
    c = r.copy()
    return (
        float(c[REC_T]),
        c[REC_P_PROBE : REC_P_PROBE + 3],
        c[REC_V_PROBE : REC_V_PROBE + 3],
        c[REC_P_DROGUE : REC_P_DROGUE + 3],
        c[REC_V_DROGUE : REC_V_DROGUE + 3],
        c[REC_A_DROGUE : REC_A_DROGUE + 3],
    )


class PlantCore:
    """The whole plant as a step function at the FCS rate.

    ``reset(draw)`` -> (OwnShipState, DrogueState); ``step(cmd)`` advances one FCS period
    (``substeps`` RK4 steps with the command held) and returns (OwnShipState,
    DrogueState or None when no telemetry is due, DockingEvent or None). ``step`` counts
    FCS periods; time is integer microseconds (``time_us`` = step * period).
    """

    def __init__(self, config: PlantConfig | None = None, scenario: Scenario | None = None):
        self.config = config or PlantConfig()
        self._scenario_override = scenario
        track = (scenario or load_scenario(self.config.scenario)).tanker.track_deg
        if track != FCS_TRACK_DEG:
            raise ParamError(
                "tanker.track_deg",
                f"{track} deg: the FCS flies a north ground track ({FCS_TRACK_DEG} deg) only",
            )
        self.model = _model_cached(self.config.weight_lb, self.config.pba)
        self.done = False
        self.event: DockingEvent | None = None
        self.info: PlantStepInfo | None = None

    # -- set-up -------------------------------------------------------------------------
    def reset(self, draw: RunDraw) -> tuple[OwnShipState, DrogueState]:
        """Start run ``draw``: the scenario's air and tanker, the hose at its static
        equilibrium, the helicopter trimmed in formation behind the drogue, the joint
        derivative at the start, the step records and the drogue telemetry's streams."""
        key = self._setup_key(draw)
        hit = _SETUP_CACHE.get(key)
        if hit is None:
            sc = self._reset_air_and_tanker(draw)
            eq = self._reset_hose(sc)
            x, u = self._trim_in_formation(sc, eq, draw)
            snap = {k: getattr(self, k) for k in _SETUP_ATTRS}
            if _all_c_contiguous((x, u, *snap.values())):
                _SETUP_CACHE[key] = (_copied(snap), x.copy(), u.copy())
                while len(_SETUP_CACHE) > SETUP_CACHE_SIZE:
                    _SETUP_CACHE.popitem(last=False)
        else:
            _SETUP_CACHE.move_to_end(key)
            snap, x, u = _copied(hit)
            for k, v in snap.items():
                setattr(self, k, v)
        self._reset_state(x, u)
        self._reset_records()
        self._reset_telemetry(self.scenario, draw)
        return self.own_ship(), self.drogue_state()

    def _setup_key(self, draw: RunDraw) -> tuple[PlantConfig, Scenario, RunDraw]:
        """What the set-up of a run is a function of (module doc of _SETUP_CACHE): the
        plant's parameters (hence its model), the scenario as loaded now, the draw."""
        return (self.config, self._scenario_override or load_scenario(self.config.scenario), draw)

    def _reset_air_and_tanker(self, draw: RunDraw) -> Scenario:
        """The run's scenario (its crosswind drawn), the packed air (turbulence from the run's
        seed) and the tanker's parameters and trajectory."""
        cfg = self.config
        sc = self._scenario_override or load_scenario(cfg.scenario)
        sc = sc.with_overrides(crosswind_kt=draw.crosswind_kt)
        self.scenario = sc
        self.draw = draw
        rng = np.random.default_rng(draw.turbulence_seed)
        self.wind_packed = pack_wind(
            sc, rng if sc.wind.turbulence.enabled else None, duration_s=cfg.max_time_s + 10.0
        )
        self.tp = TK.tanker_params(sc)
        self.wind_steady = TK.steady_wind_N(sc)
        if sc.tanker.dynamic:  # the tanker in the run's gusts (plant_sim.tanker module doc)
            h_tab = 0.5 * cfg.dt_s  # every RK4 stage time is a grid point
            self.traj = TK.tanker_trajectory(sc, self.wind_packed, cfg.max_time_s + 1.0, h_tab)
            self.tp[TK.TP_DYN] = 1.0
            self.tp[TK.TP_HT] = h_tab
        else:
            self.traj = TK.no_trajectory()
        return sc

    def _reset_hose(self, sc: Scenario) -> Equilibrium:
        """The hose and drogue packed for the kernels and started at their static
        equilibrium (in still air for a crosswind onset)."""
        from plant_sim.equilibrium import solve_scenario

        psi_t, _vg = TK.heading_and_ground_speed(self.tp, self.wind_steady)
        axis = np.array([math.cos(psi_t), math.sin(psi_t), 0.0])
        lengths = sc.hose.lengths()
        self.hose_packed = H.pack(lengths, sc.hose_hp(axis))
        rho_h, nu_h = sc.air()
        self.cfg_arr = np.array([rho_h, nu_h])
        # a crosswind onset at t = 0: the hose starts at rest in the air without it
        sc_hose = sc.with_overrides(crosswind_kt=0.0) if sc.wind.crosswind_onset else sc
        eq = solve_scenario(sc_hose, n_modes=0).eq
        self.xh = eq.xh.copy()
        self.n_links = len(lengths)
        self.ws = make_workspace(self.n_links)
        self.track_N = track_unit(self.tp[TK.TP_TRACK])
        self._track_f = (float(self.track_N[0]), float(self.track_N[1]), float(self.track_N[2]))
        return eq

    def _trim_in_formation(
        self, sc: Scenario, eq: Equilibrium, draw: RunDraw
    ) -> tuple[np.ndarray, np.ndarray]:
        """The helicopter's trimmed state (placed) and controls (see the comment below)."""
        cfg = self.config
        # helicopter: trimmed in formation -- in the air it flies through at the start (the
        # crosswind and the tanker's wake at its hub, fuselage and tail), at the tanker's
        # ground velocity, with the probe tip start_gap_m behind the drogue. Seeded by the
        # still-air trim at the tanker's TAS turned onto the local air direction; the wake
        # is re-sampled at the trimmed attitude and the trim repeated (FORMATION_PASSES).
        # Each pass starts from the previous one's state, controls and Jacobian (the first
        # from the still-air trim's), so a pass costs a few averaged derivatives, not a
        # finite-difference Jacobian per iteration (uh60.trim docstring).
        # The wake's sidewash, downwash and their gradients over the airframe are a few
        # m/s at the pre-contact position: a still-air trim released there settles by
        # ~1.6 deg of pitch during the approach, which is not the paper's trimmed start.
        from plant_sim.uh60.trim import trim

        x_tr, u_tr, jac = _trim_cached(
            float(sc.tanker.tas_kt), float(sc.tanker.alt_m), float(cfg.weight_lb), cfg.pba
        )
        probe = np.asarray(cfg.probe_B_m, dtype=float)
        from plant_sim.uh60.airframe_data import AF_P, p_index

        af = self.model.packed[0][AF_P]

        self.r_pts_B = np.array(
            [[af[p_index(k + "_X") + i] for i in range(3)] for k in ("HUB", "FUS", "TR")]
        )
        tow_p, tow_v, _ = TK.tow_point(0.0, self.tp, self.wind_steady, self.traj)
        v_ground = np.asarray(tow_v, dtype=float)
        p_d = np.asarray(tow_p) + eq.p_T_m[-1]
        x = x_tr.copy()
        u = u_tr.copy()
        C = np.empty((3, 3))
        c_body_to_ned_into(x[S.IPHI], x[S.ITHETA], x[S.IPSI], C)
        v_trim_N = C @ x[S.IU : S.IW + 1]  # still-air trim: earth velocity = air velocity
        course_trim = math.atan2(v_trim_N[1], v_trim_N[0])
        gamma_trim = math.atan2(-v_trim_N[2], math.hypot(v_trim_N[0], v_trim_N[1]))

        def place(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            c_body_to_ned_into(x[S.IPHI], x[S.ITHETA], x[S.IPSI], C)
            p_cg = p_d - cfg.start_gap_m * self.track_N - C @ probe + np.asarray(draw.delta0_m)
            pts = np.ascontiguousarray(p_cg + (C @ self.r_pts_B.T).T)
            w_pts = np.zeros((3, 3))
            wind_at(pts, 0.0, w_pts, np.zeros(N_HELI), *self.wind_packed)
            return p_cg, w_pts

        for _ in range(2):  # seed: turn the still-air trim onto the local air direction
            p_cg, w_pts = place(x)
            v_air_N = v_ground - w_pts[S.WIND_FUS]
            course = math.atan2(v_air_N[1], v_air_N[0])
            gamma = math.atan2(-v_air_N[2], math.hypot(v_air_N[0], v_air_N[1]))
            x[S.IPSI] = x_tr[S.IPSI] + (course - course_trim)
            x[S.ITHETA] = x_tr[S.ITHETA] + (gamma - gamma_trim)
            c_body_to_ned_into(x[S.IPHI], x[S.ITHETA], x[S.IPSI], C)
            x[S.IU : S.IW + 1] = C.T @ v_ground
        for _ in range(FORMATION_PASSES):
            p_cg, w_pts = place(x)
            tr = trim(
                self.model,
                float(sc.tanker.tas_kt),
                float(-p_cg[2]),
                x0=x,
                u0=u,
                wind_N=w_pts,
                v_ground_N=v_ground,
                jacobian0=jac,
            )
            x, u, jac = tr.x.copy(), tr.u.copy(), tr.jacobian
        p_cg, w_pts = place(x)
        self.formation_residual = float(tr.residual)
        self._veq_start_m_s = float(tr.diag["veq_m_s"])  # the pitch-bias actuator's start
        self.probe_B = probe
        x[S.IX : S.IZ + 1] = p_cg
        return x, u

    def _reset_state(self, x: np.ndarray, u: np.ndarray) -> None:
        """The state, the controls, the step buffers and the derivative at the start."""
        cfg = self.config
        u_tr = u
        self.x = x
        self.u = u_tr.copy()
        self.u_trim = u_tr.copy()
        # pitch-bias actuator (uh60.pba): at the formation trim's steady position; the
        # stick the airframe sees is the pilot's (self.u) plus its position (self.u_eff)
        self.pba = PitchBiasActuator(self.model.pba)
        self.pba.reset(float(x[S.ITHETA]), float(x[S.IQ]), self._veq_start_m_s)
        self.u_eff = u_tr.copy()
        self.u_eff[S.ULON] += self.pba.value_pct
        # primary servos (uh60.servos), at rest at the trim's inputs (the PBA's included)
        self.servos = PrimaryServos(cfg.fcs_period_us * 1e-6) if cfg.servos else None
        if self.servos is not None:
            self.servos.reset(self.u_eff[: S.UCOL + 1])
        self.k1x = np.zeros(S.N_X)
        self.k1h = np.zeros(len(self.xh))
        self.dg = np.zeros(N_DIAG)
        self.hdg = np.zeros(H.n_diag(self.n_links))
        self.rec = np.zeros((cfg.substeps, N_REC))
        self._own = np.zeros(9)
        # derivative at the start (two passes for the acceleration-dependent loads)
        for _ in range(2):
            xd_prev = self.k1x.copy()
            full_deriv(
                0.0,
                self.x,
                self.xh,
                self.u_eff,
                xd_prev,
                self.cfg_arr,
                self.tp,
                self.wind_steady,
                self.traj,
                self.r_pts_B,
                self.k1x,
                self.k1h,
                self.dg,
                self.hdg,
                self.ws,
                self.model.packed,
                self.hose_packed,
                self.wind_packed,
            )

    def _reset_records(self) -> None:
        """Step count, docking state and the step record at the start."""
        self.k = 0
        self.done = False
        self.event = None
        p_n, v_n = self.ws[WS_P_NODES], self.ws[WS_V_NODES]
        n = self.n_links
        rec0 = self._record_now(p_n[n].copy(), v_n[n].copy(), self.hdg[0:3].copy())
        self.info = rec0
        self._prev = rec0
        self._s_prev = float(np.dot(rec0.p_probe_N - rec0.p_drogue_N, self.track_N))

    def _reset_telemetry(self, sc: Scenario, draw: RunDraw) -> None:
        """Drogue telemetry as the tanker sends it (scenario [telemetry]): its own stream of
        draws, so the other draws of a run do not depend on the noise settings."""
        cfg = self.config
        tl = sc.telemetry
        self._tel_noise = (tl.pos_noise_m, tl.vel_noise_m_s, tl.acc_noise_m_s2)
        self._tel_rng = np.random.default_rng(
            np.random.SeedSequence(draw.turbulence_seed, spawn_key=(1,))
        )
        self._tel_lag = int(round(tl.latency_s * 1e6 / cfg.fcs_period_us))
        self._truth_hist: list[DrogueState] = [self._drogue_truth()]

    def _record_now(self, p_d: np.ndarray, v_d: np.ndarray, a_d: np.ndarray) -> PlantStepInfo:
        C = np.empty((3, 3))
        x = self.x
        c_body_to_ned_into(x[S.IPHI], x[S.ITHETA], x[S.IPSI], C)
        w = x[S.IP : S.IR + 1]
        p_p = x[S.IX : S.IZ + 1] + C @ self.probe_B
        v_p = C @ (x[S.IU : S.IW + 1] + np.cross(w, self.probe_B))
        return PlantStepInfo(self.t_s, p_p, v_p, p_d, v_d, a_d, bool(self.hdg[H.DG_SLACK] > 0.5))

    @property
    def t_us(self) -> int:
        return self.k * self.config.fcs_period_us

    @property
    def t_s(self) -> float:
        return self.t_us * 1e-6

    # -- outputs -------------------------------------------------------------------------
    def own_ship(self) -> OwnShipState:
        o = self._own
        _own_ship_into(self.x, self.k1x, self.ws[WS_W_H][S.WIND_FUS], o)
        x = self.x.tolist()  # Python floats, as float(x[i]) gives them, in one call
        ol = o.tolist()
        return OwnShipState(
            time_us=self.t_us,
            step=self.k,
            p_N_m=(x[S.IX], x[S.IY], x[S.IZ]),
            v_N_m_s=(ol[0], ol[1], ol[2]),
            a_N_m_s2=(ol[3], ol[4], ol[5]),
            euler_rad=(x[S.IPHI], x[S.ITHETA], x[S.IPSI]),
            omega_B_rad_s=(x[S.IP], x[S.IQ], x[S.IR]),
            v_air_B_m_s=(ol[6], ol[7], ol[8]),
            rotor_speed_rad_s=x[S.IOMEGA],
        )

    def _drogue_truth(self) -> DrogueState:
        info = self.info
        assert info is not None
        return DrogueState(
            self.t_us, _t3(info.p_drogue_N), _t3(info.v_drogue_N), _t3(info.a_drogue_N)
        )

    def drogue_state(self) -> DrogueState:
        """The drogue sample sent now: the truth ``latency_s`` ago (whole FCS periods),
        stamped with its measurement time, with the scenario's telemetry errors added."""
        hist = self._truth_hist
        lag = self._tel_lag
        d = hist[max(0, len(hist) - 1 - lag)]
        sp, sv, sa = self._tel_noise
        if sp == 0.0 and sv == 0.0 and sa == 0.0:
            return d
        e = self._tel_rng.standard_normal(9)
        return DrogueState(
            d.time_us,
            (d.p_N_m[0] + sp * e[0], d.p_N_m[1] + sp * e[1], d.p_N_m[2] + sp * e[2]),
            (d.v_N_m_s[0] + sv * e[3], d.v_N_m_s[1] + sv * e[4], d.v_N_m_s[2] + sv * e[5]),
            (d.a_N_m_s2[0] + sa * e[6], d.a_N_m_s2[1] + sa * e[7], d.a_N_m_s2[2] + sa * e[8]),
        )

    # -- the step ------------------------------------------------------------------------
    def step(
        self, cmd: ActuatorCommand
    ) -> tuple[OwnShipState, DrogueState | None, DockingEvent | None]:
        if self.done:
            raise RuntimeError("the run has ended; reset() first")
        # the throttle clipped too: 0 % is a throttle at idle, not "unset"
        u = np.array([
            _clip_pct(cmd.lat_pct),
            _clip_pct(cmd.lon_pct),
            _clip_pct(cmd.col_pct),
            _clip_pct(cmd.ped_pct),
            _clip_pct(cmd.throttle_pct),
        ], dtype=float)  # fmt: skip
        self.u = u
        cfg = self.config
        t0 = self.t_s
        u_eff = u.copy()
        if self.pba.enabled:  # held over the period, from the state at its start
            x = self.x
            u_eff[S.ULON] += self.pba.step(
                cfg.fcs_period_us, float(x[S.ITHETA]), float(x[S.IQ]), float(self.dg[D_VEQ])
            )
        if self.servos is not None:  # their mean position over the period
            u_eff[: S.UCOL + 1] = self.servos.step(u_eff[: S.UCOL + 1])
        self.u_eff = u_eff
        full_rk4_steps(
            t0,
            cfg.dt_s,
            cfg.substeps,
            self.x,
            self.xh,
            self.k1x,
            self.k1h,
            u_eff,
            self.cfg_arr,
            self.tp,
            self.wind_steady,
            self.traj,
            self.r_pts_B,
            self.probe_B,
            self.rec,
            self.dg,
            self.hdg,
            self.ws,
            self.model.packed,
            self.hose_packed,
            self.wind_packed,
        )
        self.k += 1
        event = None
        prev = self._prev
        sc = self.scenario
        rec = self.rec
        n_sub = cfg.substeps
        # along-track probe-drogue position at each sub-step end (contact.along_track); the
        # exact judgement (detect_docking) runs only where the sign may change, with a margin
        # far above the round-off of the two ways of computing it
        # (Python floats: the same IEEE operations, in the same order, as the array form, at
        # a fraction of its cost on n_sub = 2 rows)
        t0_, t1_, t2_ = self._track_f
        s_end = [
            (r[REC_P_PROBE] - r[REC_P_DROGUE]) * t0_
            + (r[REC_P_PROBE + 1] - r[REC_P_DROGUE + 1]) * t1_
            + (r[REC_P_PROBE + 2] - r[REC_P_DROGUE + 2]) * t2_
            for r in rec[:n_sub].tolist()
        ]
        s_prev = self._s_prev
        for i in range(n_sub):
            s_now = s_end[i]
            if event is None and s_prev < _CROSS_MARGIN_M and s_now >= -_CROSS_MARGIN_M:
                r = rec[i]
                cur = PlantStepInfo(
                    *_record_fields(r),
                    False,
                )
                event = detect_docking(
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
                    self.track_N,
                    sc.drogue.basket_radius_m,
                    sc.contact.success_radius_m,
                )
                prev = cur
            elif i == n_sub - 1 or (event is None and s_end[i + 1] >= -_CROSS_MARGIN_M):
                r = rec[i]
                prev = PlantStepInfo(
                    *_record_fields(r),
                    False,
                )
            s_prev = s_now
        self._s_prev = s_prev
        prev.slack = bool(self.hdg[H.DG_SLACK] > 0.5)
        self._prev = prev
        self.info = prev
        if not _all_finite(self.x):
            self.done = True
            raise FloatingPointError(f"plant state diverged at t = {self.t_s:.3f} s")
        if event is not None:
            self.event = event
            self.done = True
        elif self.t_s >= cfg.max_time_s:
            self.done = True
        hist = self._truth_hist
        hist.append(self._drogue_truth())
        if len(hist) > self._tel_lag + 1:
            del hist[0]
        drogue = self.drogue_state() if self.k % cfg.drogue_every == 0 else None
        return self.own_ship(), drogue, event


def _t3(a: np.ndarray) -> tuple[float, float, float]:
    a0, a1, a2 = a.tolist()
    return (a0, a1, a2)


def _clip_pct(v: float) -> float:
    """``v`` clipped to [0, 100] as ``np.clip`` does it, to the bit (NaN and -0.0 kept: a
    bound replaces only a value beyond it), without an array round trip."""
    if v < 0.0:
        return 0.0
    if v > 100.0:
        return 100.0
    return v


@njit(cache=True)
def _all_finite(x: np.ndarray) -> bool:
    """``np.all(np.isfinite(x))`` of a 1-D array, compiled (one call, no temporaries)."""
    for i in range(x.shape[0]):  # noqa: SIM110  (all() over a generator: not in numba)
        if not math.isfinite(x[i]):
            return False
    return True
