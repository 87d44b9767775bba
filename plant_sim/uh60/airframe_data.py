"""UH-60A airframe data: ``uh60.toml`` plus the fuselage, empennage and interference tables
of ``genhel_tables.json``, converted once to SI and packed for the numba kernels.

Sources: docs/uh60.md §2.1-2.8 ([JGH] J-GenHel ``H60_constants.jl`` for the GenHel data set,
[TM85890] for the engine constants); the tables are J-GenHel's (MIT notice in
``LICENSE-J-GenHel``). Every block of ``uh60.toml`` cites its own source.

Frames: body axes x forward, y right, z down, origin at the rigid-body reference point
(the CG, see :func:`pack_airframe`). Stations (FS + aft, BL + right, WL + up, inches) become
body-axis arms ``r = [(FS_cg - FS), (BL - BL_cg), (WL_cg - WL)] * 0.0254`` m.

Packing: :func:`pack_airframe` returns a tuple of float64 arrays (``AirframePack``); the
first, ``P``, holds the scalar parameters at the indices ``P_*`` defined below; the other
arrays are the tables (angles in rad, areas m^2, volumes m^3).
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from link.params import ParamError, load_dataclass, read_toml, spec
from plant_sim.uh60.pba import PBAParams
from plant_sim.uh60.rotor_data import RotorData, load_rotor

DATA_DIR = Path(__file__).resolve().parent.parent / "data"
DEFAULT_TOML = DATA_DIR / "uh60.toml"
TABLES_JSON = DATA_DIR / "genhel_tables.json"

# unit conversions (docs/uh60.md, "Units")
FT = 0.3048
IN = 0.0254
SLUGFT2 = 1.3558179483314004  # slug ft^2 -> kg m^2
LB_MASS = 0.45359237  # lb -> kg
LBF = 4.4482216152605  # lbf -> N
FTLB = LBF * FT  # ft lbf -> N m
HP = 745.69987158227  # hp -> W
LBH = LB_MASS / 3600.0  # lb/h -> kg/s
KT = 1852.0 / 3600.0  # kt -> m/s
G0 = 9.80665
RHO_SL = 1.225  # ISA sea-level density, for equivalent airspeed
D2R = math.pi / 180.0


# ----------------------------------------------------------------------------- parameters
@dataclass(frozen=True)
class MassParams:
    weight_lb: float = field(metadata=spec("lb", 1000.0, 40000.0, "gross weight, blades included"))
    fs_cg_in: float = field(metadata=spec("in", 0.0, 1000.0, "CG fuselage station"))
    bl_cg_in: float = field(metadata=spec("in", -100.0, 100.0, "CG butt line"))
    wl_cg_in: float = field(metadata=spec("in", 0.0, 1000.0, "CG water line"))
    ixx_slugft2: float = field(metadata=spec("slug ft^2", 0.0, None, "roll inertia"))
    iyy_slugft2: float = field(metadata=spec("slug ft^2", 0.0, None, "pitch inertia"))
    izz_slugft2: float = field(metadata=spec("slug ft^2", 0.0, None, "yaw inertia"))
    ixz_slugft2: float = field(metadata=spec("slug ft^2", None, None, "product of inertia"))
    fs_cg_envelope_in: tuple[float, float] = field(
        default=(341.0, 365.0), metadata=spec("in", 0.0, 1000.0, "longitudinal CG envelope, FS")
    )


@dataclass(frozen=True)
class StationParams:
    fs_fus_in: float = field(metadata=spec("in", 0.0, 1000.0, "fuselage aero ref FS"))
    bl_fus_in: float = field(metadata=spec("in", -100.0, 100.0, "fuselage aero ref BL"))
    wl_fus_in: float = field(metadata=spec("in", 0.0, 1000.0, "fuselage aero ref WL"))
    fs_tr_in: float = field(metadata=spec("in", 0.0, 1500.0, "tail-rotor hub FS"))
    bl_tr_in: float = field(metadata=spec("in", -100.0, 100.0, "tail-rotor hub BL"))
    wl_tr_in: float = field(metadata=spec("in", 0.0, 1000.0, "tail-rotor hub WL"))


@dataclass(frozen=True)
class TailRotorParams:
    radius_ft: float = field(metadata=spec("ft", 0.1, 20.0, "radius"))
    n_blades: int = field(metadata=spec("", 2, 8, "number of blades"))
    chord_ft: float = field(metadata=spec("ft", 0.01, 5.0, "blade chord"))
    omega_rad_s: float = field(metadata=spec("rad/s", 1.0, 500.0, "nominal rotor speed"))
    cant_deg: float = field(metadata=spec("deg", -45.0, 45.0, "cant, thrust tilted up"))
    twist_deg: float = field(metadata=spec("deg", -40.0, 10.0, "linear twist"))
    tan_delta3: float = field(metadata=spec("", 0.0, 3.0, "pitch-flap coupling tan(delta3)"))
    lift_slope_per_rad: float = field(metadata=spec("1/rad", 1.0, 8.0, "lift-curve slope"))
    tip_loss: float = field(metadata=spec("", 0.5, 1.0, "tip-loss factor B"))
    drag_d0: float = field(metadata=spec("", 0.0, 0.1, "profile drag polar delta0"))
    drag_d1: float = field(metadata=spec("1/rad", -1.0, 1.0, "profile drag polar delta1"))
    drag_d2: float = field(metadata=spec("1/rad^2", 0.0, 5.0, "profile drag polar delta2"))
    flap_inertia_slugft2: float = field(metadata=spec("slug ft^2", 0.0, None, "blade flap inertia"))
    pitch_bias_deg: float = field(metadata=spec("deg", -20.0, 20.0, "pitch bias BIASTR"))
    coning_per_thrust_deg_lb: float = field(metadata=spec("deg/lb", 0.0, 0.1, "coning/thrust"))
    blockage_hover: float = field(metadata=spec("", 0.0, 1.0, "fin blockage factor at 0 kt"))
    blockage_speed_kt: float = field(metadata=spec("kt", 1.0, 200.0, "blockage blend speed"))
    airframe_drag_coeff: float = field(metadata=spec("", 0.0, 1.0, "tail-rotor drag CDTR"))


@dataclass(frozen=True)
class StabilatorParams:
    bias_deg: float = field(metadata=spec("deg", -90.0, 90.0, "schedule constant"))
    min_deg: float = field(metadata=spec("deg", -90.0, 90.0, "travel, lower stop"))
    max_deg: float = field(metadata=spec("deg", -90.0, 90.0, "travel, upper stop"))
    v_sched_gain_deg_kt: float = field(metadata=spec("deg/kt", None, None, "speed gain"))
    v_sched_start_kt: float = field(metadata=spec("kt", 0.0, 300.0, "speed ramp start"))
    v_sched_span_kt: float = field(metadata=spec("kt", 0.0, 300.0, "speed ramp span"))
    coll_ramp_start_kt: float = field(metadata=spec("kt", 0.0, 300.0, "collective term start"))
    coll_ramp_span_kt: float = field(metadata=spec("kt", 0.0, 300.0, "collective term span"))
    coll_gain: float = field(metadata=spec("deg/(kt %)", None, None, "collective gain"))
    coll_bias: float = field(metadata=spec("deg/kt", None, None, "collective bias"))
    coll_c1_pct: float = field(metadata=spec("%", 0.0, 100.0, "C1 breakpoint"))
    coll_c1_span_pct: float = field(metadata=spec("%", 0.0, 100.0, "C1 span"))
    coll_c2_pct: float = field(metadata=spec("%", 0.0, 100.0, "C2 breakpoint"))
    coll_c2_span_pct: float = field(metadata=spec("%", 0.0, 100.0, "C2 span"))
    q_gain_deg_per_deg_s: float = field(metadata=spec("s", None, None, "pitch-rate gain"))
    ay_gain_deg_per_g_kt: float = field(metadata=spec("deg/(g kt)", None, None, "ay gain"))
    ay_ramp_start_kt: float = field(metadata=spec("kt", 0.0, 300.0, "ay ramp start"))
    ay_ramp_span_kt: float = field(metadata=spec("kt", 0.0, 300.0, "ay ramp span"))
    ay_limit_g: float = field(metadata=spec("g", 0.0, 2.0, "ay clamp"))


@dataclass(frozen=True)
class ControlParams:
    stick_in_per_pct: tuple[float, float, float, float] = field(
        metadata=spec("in/%", 0.0, 1.0, "stick inches per percent")
    )
    linkage_gain: tuple[float, float, float, float] = field(metadata=spec("", None, None, "link"))
    mixer: tuple[
        tuple[float, float, float, float],
        tuple[float, float, float, float],
        tuple[float, float, float, float],
        tuple[float, float, float, float],
    ] = field(metadata=spec("", None, None, "mixer matrix"))
    swash_gain: tuple[
        tuple[float, float, float], tuple[float, float, float], tuple[float, float, float]
    ] = field(metadata=spec("deg/in", None, None, "swashplate gains"))
    swash_bias_deg: tuple[float, float, float] = field(metadata=spec("deg", None, None, "bias"))
    tr_gain: float = field(metadata=spec("deg/in", None, None, "tail-rotor gain"))
    tr_bias_deg: float = field(metadata=spec("deg", None, None, "tail-rotor bias"))
    cyclic_sign: float = field(metadata=spec("", -1.0, 1.0, "sign on the cyclic outputs"))


@dataclass(frozen=True)
class EngineParams:
    k_e_hp_per_lbh: float = field(metadata=spec("hp/(lb/h)", 0.0, 10.0, "fuel-to-power gain"))
    k_g1_lbh_per_rad_s: float = field(metadata=spec("(lb/h)/(rad/s)", 0.0, None, "P gain"))
    k_g2_lbh_per_rad: float = field(metadata=spec("(lb/h)/rad", 0.0, None, "I gain"))
    k_g3_lbh_per_rad_s2: float = field(metadata=spec("(lb/h)/(rad/s^2)", 0.0, None, "D gain"))
    tau_e_s: float = field(metadata=spec("s", 0.01, 10.0, "engine torque lag"))
    max_power_hp: float = field(metadata=spec("hp", 0.0, 10000.0, "engine power limit"))
    accessory_torque_ftlb: float = field(metadata=spec("ft lb", 0.0, None, "accessory torque"))
    drive_inertia_factor: float = field(metadata=spec("", 1.0, 2.0, "drive/blade inertia"))


@dataclass(frozen=True)
class AirframeParams:
    mass: MassParams
    stations: StationParams
    tail_rotor: TailRotorParams
    stabilator: StabilatorParams
    controls: ControlParams
    engine: EngineParams
    pba: PBAParams = field(default_factory=PBAParams)


# ----------------------------------------------------------------------------- SI model
@dataclass(frozen=True)
class Airframe:
    """The airframe in SI (frozen). Arms are relative to the gross-weight CG."""

    params: AirframeParams
    mass_kg: float
    inertia_kgm2: tuple[float, float, float, float]  # Ixx, Iyy, Izz, Ixz
    station_cg_in: tuple[float, float, float]
    stations_in: dict[str, tuple[float, float, float]]  # name -> (FS, BL, WL)
    tables: dict[str, np.ndarray]

    def arm_m(self, name: str, cg_in: tuple[float, float, float] | None = None) -> np.ndarray:
        """Body-axis arm (m) of station ``name`` from ``cg_in`` (default: the CG)."""
        fs, bl, wl = self.stations_in[name]
        fc, bc, wc = self.station_cg_in if cg_in is None else cg_in
        return np.array([(fc - fs) * IN, (bl - bc) * IN, (wc - wl) * IN])


def _np(v: Any) -> np.ndarray:
    return np.asarray(v, dtype=np.float64)


def load_params(path: str | Path | None = None) -> AirframeParams:
    """Strictly load ``uh60.toml`` (unknown key / out of range -> ParamError)."""
    table = read_toml(DEFAULT_TOML if path is None else path)
    return load_dataclass(AirframeParams, table, "uh60")


def load_airframe(
    path: str | Path | None = None,
    weight_lb: float | None = None,
    fs_cg_in: float | None = None,
    wl_cg_in: float | None = None,
    pba: bool | None = None,
) -> Airframe:
    """Load the airframe data in SI. ``weight_lb`` overrides the gross weight (CG and
    inertias kept, as GenHel does); ``fs_cg_in``/``wl_cg_in`` the CG station (inertias
    kept; the FS must lie in ``mass.fs_cg_envelope_in``); ``pba`` switches the pitch-bias
    actuator (``[pba] enabled``)."""
    prm = load_params(path)
    if weight_lb is not None:
        if not (1000.0 <= weight_lb <= 40000.0) or weight_lb != weight_lb:
            raise ParamError("weight_lb", f"{weight_lb!r} is outside [1000, 40000]")
        prm = dataclasses.replace(
            prm, mass=dataclasses.replace(prm.mass, weight_lb=float(weight_lb))
        )
    if fs_cg_in is not None:
        lo, hi = prm.mass.fs_cg_envelope_in
        if not (lo <= fs_cg_in <= hi):
            raise ParamError(
                "cg_fs", f"{fs_cg_in!r} in is outside the CG envelope FS {lo:g}-{hi:g} in"
            )
        prm = dataclasses.replace(prm, mass=dataclasses.replace(prm.mass, fs_cg_in=fs_cg_in))
    if wl_cg_in is not None:
        if not (200.0 <= wl_cg_in <= 300.0):
            raise ParamError("cg_wl", f"{wl_cg_in!r} in is outside WL 200-300 in")
        prm = dataclasses.replace(prm, mass=dataclasses.replace(prm.mass, wl_cg_in=wl_cg_in))
    if pba is not None:
        prm = dataclasses.replace(prm, pba=dataclasses.replace(prm.pba, enabled=bool(pba)))
    m = prm.mass
    st = prm.stations
    with TABLES_JSON.open() as fh:
        tab = json.load(fh)
    fus = tab["fuselage"]
    emp = tab["empennage"]
    rif = tab["rotor_interference"]
    a2 = FT * FT
    v3 = FT * FT * FT
    tables = {
        "fus_alpha": _np(fus["alpha_deg"]) * D2R,
        "fus_beta": _np(fus["beta_deg"]) * D2R,
        "fus_abs_beta": _np(fus["abs_beta_deg"]) * D2R,
        # rows: D, L, M (vs alpha) | D, M (vs |beta|) | L, Y, R, N (vs beta)
        "fus_tab_alpha": np.vstack(
            [_np(fus["drag_alpha"]) * a2, _np(fus["lift_alpha"]) * a2, _np(fus["pitch_alpha"]) * v3]
        ),
        "fus_tab_abs_beta": np.vstack(
            [_np(fus["drag_abs_beta"]) * a2, _np(fus["pitch_abs_beta"]) * v3]
        ),
        "fus_tab_beta": np.vstack(
            [
                _np(fus["lift_beta"]) * a2,
                _np(fus["side_beta"]) * a2,
                _np(fus["roll_beta"]) * v3,
                _np(fus["yaw_beta"]) * v3,
            ]
        ),
        "emp_alpha": _np(emp["alpha_deg"]) * D2R,
        "emp_cl": _np(emp["cl"]),
        "emp_cd": _np(emp["cd"]),
        "emp_area": _np(emp["area_ft2"]) * a2,
        "emp_dihedral": _np(emp["dihedral_deg"]) * D2R,
        "if_chi": _np(rif["chi_deg"]) * D2R,
        "if_a1f": _np(rif["a1f_deg"]) * D2R,
        # (4, n_a1f, n_chi): kx fuselage, kz fuselage, kx tail, kz tail
        "if_k": np.stack(
            [
                _np(rif["kx_fuselage"]),
                _np(rif["kz_fuselage"]),
                _np(rif["kx_tail"]),
                _np(rif["kz_tail"]),
            ]
        ),
        "qloss_h_alpha": _np(rif["tail_q_loss"]["alpha_deg"]) * D2R,
        "qloss_h": _np(rif["tail_q_loss"]["horizontal"]),
        "qloss_v_psi": _np(rif["tail_q_loss"]["psi_deg"]) * D2R,
        "qloss_v": _np(rif["tail_q_loss"]["vertical"]),
        "dw_alpha": _np(rif["downwash_deg"]["alpha_deg"]) * D2R,
        "dw_eps": _np(rif["downwash_deg"]["eps"]) * D2R,
        "sw_psi": _np(rif["sidewash_deg"]["psi_deg"]) * D2R,
        "sw_sig": _np(rif["sidewash_deg"]["sigma"]) * D2R,
    }
    stations = {
        "fus": (st.fs_fus_in, st.bl_fus_in, st.wl_fus_in),
        "tr": (st.fs_tr_in, st.bl_tr_in, st.wl_tr_in),
        "ht": (float(emp["fs_in"][0]), float(emp["bl_in"][0]), float(emp["wl_in"][0])),
        "vt": (float(emp["fs_in"][1]), float(emp["bl_in"][1]), float(emp["wl_in"][1])),
    }
    return Airframe(
        params=prm,
        mass_kg=m.weight_lb * LB_MASS,
        inertia_kgm2=(
            m.ixx_slugft2 * SLUGFT2,
            m.iyy_slugft2 * SLUGFT2,
            m.izz_slugft2 * SLUGFT2,
            m.ixz_slugft2 * SLUGFT2,
        ),
        station_cg_in=(m.fs_cg_in, m.bl_cg_in, m.wl_cg_in),
        stations_in=stations,
        tables=tables,
    )


# ----------------------------------------------------------------------------- packing
# scalar slots of P (SI unless the name says otherwise)
_P_NAMES = (
    "MASS", "IXX", "IYY", "IZZ", "IXZ",
    "HUB_X", "HUB_Y", "HUB_Z", "SHAFT_TILT",
    "FUS_X", "FUS_Y", "FUS_Z",
    "TR_X", "TR_Y", "TR_Z",
    "HT_X", "HT_Y", "HT_Z", "VT_X", "VT_Y", "VT_Z",
    "TR_R", "TR_NB", "TR_CHORD", "TR_OMEGA", "TR_CANT", "TR_TWIST", "TR_TAND3", "TR_A0",
    "TR_B", "TR_D0", "TR_D1", "TR_D2", "TR_IB", "TR_BIAS", "TR_CONING", "TR_BLK0",
    "TR_BLK_V", "TR_CD", "TR_GEAR",
    "ST_BIAS", "ST_MIN", "ST_MAX", "ST_VG", "ST_V0", "ST_VSPAN", "ST_C0", "ST_CSPAN",
    "ST_CG", "ST_CB", "ST_C1", "ST_C1SPAN", "ST_C2", "ST_C2SPAN", "ST_QG", "ST_AYG",
    "ST_AY0", "ST_AYSPAN", "ST_AYLIM",
    "CT_TRGAIN", "CT_TRBIAS", "CT_CYCSIGN",
    "EN_KE", "EN_KG1", "EN_KG2", "EN_KG3", "EN_TAU", "EN_PMAX", "EN_QACC", "EN_J", "EN_OMEGA_REF",
    "RHO_SL",
)  # fmt: skip
N_P = len(_P_NAMES)


def p_index(name: str) -> int:
    """Index of scalar ``name`` in P (kernels bind these at import: compile-time ints)."""
    return _P_NAMES.index(name)


P_MASS, P_IXX, P_IYY, P_IZZ, P_IXZ = 0, 1, 2, 3, 4
P_SHAFT_TILT = p_index("SHAFT_TILT")


def drive_inertia_kgm2(af: Airframe, rotor: RotorData) -> float:
    """Drive-train polar inertia about the shaft (kg m^2), docs/uh60.md §2.8 [EST]:
    factor * NB (I_beta + 2 e S_beta + e^2 m_b) + NB_TR I_b,TR (Omega_TR/Omega)^2."""
    tr = af.params.tail_rotor
    blades = rotor.polar_inertia_blades
    gear = tr.omega_rad_s / rotor.omega_nominal_rad_s
    j_tr = tr.n_blades * tr.flap_inertia_slugft2 * SLUGFT2 * gear * gear
    return af.params.engine.drive_inertia_factor * blades + j_tr


#: the airframe pack (:func:`pack_airframe`, ``UH60Model.packed[0]``): the name of each slot
AIRFRAME_PACK_ORDER = (
    "P", "ctrl_k", "ctrl_mix", "ctrl_swash", "ctrl_bias",
    "fus_alpha", "fus_beta", "fus_abs_beta", "fus_tab_alpha", "fus_tab_abs_beta", "fus_tab_beta",
    "emp_alpha", "emp_cl", "emp_cd", "emp_area", "emp_dihedral",
    "if_chi", "if_a1f", "if_k",
    "qloss_h_alpha", "qloss_h", "qloss_v_psi", "qloss_v",
    "dw_alpha", "dw_eps", "sw_psi", "sw_sig",
)  # fmt: skip
#: the slots, named ``AF_`` + the slot's name (kernels index the pack with these:
#: compile-time ints). ``AF_P``: the scalars (``p_index``); ``AF_CTRL_*``: the controls
#: chain; the rest: the tables of ``Airframe.tables`` of the same name.
(AF_P, AF_CTRL_K, AF_CTRL_MIX, AF_CTRL_SWASH, AF_CTRL_BIAS,
 AF_FUS_ALPHA, AF_FUS_BETA, AF_FUS_ABS_BETA, AF_FUS_TAB_ALPHA, AF_FUS_TAB_ABS_BETA,
 AF_FUS_TAB_BETA,
 AF_EMP_ALPHA, AF_EMP_CL, AF_EMP_CD, AF_EMP_AREA, AF_EMP_DIHEDRAL,
 AF_IF_CHI, AF_IF_A1F, AF_IF_K,
 AF_QLOSS_H_ALPHA, AF_QLOSS_H, AF_QLOSS_V_PSI, AF_QLOSS_V,
 AF_DW_ALPHA, AF_DW_EPS, AF_SW_PSI, AF_SW_SIG) = range(27)  # fmt: skip
N_AF = len(AIRFRAME_PACK_ORDER)


def pack_airframe(af: Airframe, rotor: RotorData | None = None) -> tuple[np.ndarray, ...]:
    """Pack for numba, with the main-rotor data ``rotor`` (default: ``load_rotor()``),
    which supplies the hub station, the shaft tilt, the blade mass and the rotor speed.

    The rotor kernel applies the blades' own inertial and gravity shears at the hub, so the
    rigid body carries the mass *without* the blades, about the blade-less CG (as J-GenHel
    does); the inertias are the [JGH] values (docs/uh60.md §2.1). Returns the tuple in the order
    of ``AIRFRAME_PACK_ORDER``."""
    if rotor is None:
        rotor = load_rotor()
    n_blades = rotor.n_blades
    blade_mass_kg = rotor.blade_mass_kg
    omega_ref = rotor.omega_nominal_rad_s
    j_drive_kgm2 = drive_inertia_kgm2(af, rotor)
    hub_in = tuple(v / IN for v in rotor.hub_station_m)
    stations = dict(af.stations_in)
    stations["hub"] = hub_in  # type: ignore[assignment]
    af = dataclasses.replace(af, stations_in=stations)
    prm = af.params
    m_rb = af.mass_kg - n_blades * blade_mass_kg
    if m_rb <= 0.0:
        raise ParamError("mass.weight_lb", "smaller than the blade mass")
    hub = af.stations_in["hub"]
    cg = af.station_cg_in
    if blade_mass_kg > 0.0:
        w_b = n_blades * blade_mass_kg
        cg = tuple((af.mass_kg * c - w_b * h) / m_rb for c, h in zip(cg, hub, strict=True))  # type: ignore
    P = np.zeros(N_P)
    P[P_MASS] = m_rb
    P[P_IXX : P_IXZ + 1] = af.inertia_kgm2
    for key, slot in (("hub", "HUB_X"), ("fus", "FUS_X"), ("tr", "TR_X"), ("ht", "HT_X"),
                      ("vt", "VT_X")):  # fmt: skip
        i = p_index(slot)
        P[i : i + 3] = af.arm_m(key, cg)
    P[P_SHAFT_TILT] = rotor.shaft_tilt_fwd_rad
    tr = prm.tail_rotor
    vals = {
        "TR_R": tr.radius_ft * FT,
        "TR_NB": float(tr.n_blades),
        "TR_CHORD": tr.chord_ft * FT,
        "TR_OMEGA": tr.omega_rad_s,
        "TR_CANT": tr.cant_deg * D2R,
        "TR_TWIST": tr.twist_deg * D2R,
        "TR_TAND3": tr.tan_delta3,
        "TR_A0": tr.lift_slope_per_rad,
        "TR_B": tr.tip_loss,
        "TR_D0": tr.drag_d0,
        "TR_D1": tr.drag_d1,
        "TR_D2": tr.drag_d2,
        "TR_IB": tr.flap_inertia_slugft2 * SLUGFT2,
        "TR_BIAS": tr.pitch_bias_deg * D2R,
        "TR_CONING": tr.coning_per_thrust_deg_lb * D2R / LBF,  # rad per N
        "TR_BLK0": tr.blockage_hover,
        "TR_BLK_V": tr.blockage_speed_kt * KT,
        "TR_CD": tr.airframe_drag_coeff,
        "TR_GEAR": tr.omega_rad_s / omega_ref,
    }
    s = prm.stabilator
    vals.update(
        {
            "ST_BIAS": s.bias_deg, "ST_MIN": s.min_deg, "ST_MAX": s.max_deg,
            "ST_VG": s.v_sched_gain_deg_kt, "ST_V0": s.v_sched_start_kt,
            "ST_VSPAN": s.v_sched_span_kt, "ST_C0": s.coll_ramp_start_kt,
            "ST_CSPAN": s.coll_ramp_span_kt, "ST_CG": s.coll_gain, "ST_CB": s.coll_bias,
            "ST_C1": s.coll_c1_pct, "ST_C1SPAN": s.coll_c1_span_pct, "ST_C2": s.coll_c2_pct,
            "ST_C2SPAN": s.coll_c2_span_pct, "ST_QG": s.q_gain_deg_per_deg_s,
            "ST_AYG": s.ay_gain_deg_per_g_kt, "ST_AY0": s.ay_ramp_start_kt,
            "ST_AYSPAN": s.ay_ramp_span_kt, "ST_AYLIM": s.ay_limit_g,
        }
    )  # fmt: skip
    c = prm.controls
    vals.update({"CT_TRGAIN": c.tr_gain, "CT_TRBIAS": c.tr_bias_deg, "CT_CYCSIGN": c.cyclic_sign})
    e = prm.engine
    vals.update(
        {
            "EN_KE": e.k_e_hp_per_lbh * HP / LBH,  # W per kg/s
            "EN_KG1": e.k_g1_lbh_per_rad_s * LBH,  # kg/s per rad/s
            "EN_KG2": e.k_g2_lbh_per_rad * LBH,  # kg/s per rad
            "EN_KG3": e.k_g3_lbh_per_rad_s2 * LBH,  # kg/s per rad/s^2
            "EN_TAU": e.tau_e_s,
            "EN_PMAX": e.max_power_hp * HP,
            "EN_QACC": e.accessory_torque_ftlb * FTLB,
            "EN_J": j_drive_kgm2,
            "EN_OMEGA_REF": omega_ref,
            "RHO_SL": RHO_SL,
        }
    )
    for k, v in vals.items():
        P[p_index(k)] = v
    # controls chain: stick % -> (in/% * linkage) -> mixer -> swashplate (deg)
    ctrl_k = _np(c.stick_in_per_pct) * _np(c.linkage_gain)
    ctrl_mix = _np(c.mixer)
    ctrl_swash = _np(c.swash_gain)
    ctrl_bias = _np(c.swash_bias_deg)
    t = af.tables
    slots = {AF_P: P, AF_CTRL_K: ctrl_k, AF_CTRL_MIX: ctrl_mix, AF_CTRL_SWASH: ctrl_swash,
             AF_CTRL_BIAS: ctrl_bias}  # fmt: skip
    for i in range(AF_FUS_ALPHA, N_AF):  # the tables, by the slot's name
        slots[i] = t[AIRFRAME_PACK_ORDER[i]]
    return tuple(slots[i] for i in range(N_AF))


# ----------------------------------------------------------------------------- lookups
@njit(cache=True, inline="always")
def _locate(xs: np.ndarray, x: float) -> tuple[int, float]:
    """Interval i (0..n-2) and fraction t in [0, 1] of ``x`` on the increasing grid ``xs``
    (clamped at the ends); binary search."""
    n = xs.shape[0]
    if x <= xs[0]:
        return 0, 0.0
    if x >= xs[n - 1]:
        return n - 2, 1.0
    lo = 0
    hi = n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    return lo, (x - xs[lo]) / (xs[lo + 1] - xs[lo])


@njit(cache=True, inline="always")
def interp1(xs: np.ndarray, ys: np.ndarray, x: float) -> float:
    """Linear interpolation on an increasing grid, clamped at the ends (as the source)."""
    i, t = _locate(xs, x)
    return float(ys[i] + t * (ys[i + 1] - ys[i]))


@njit(cache=True, inline="always")
def interp1_row(xs: np.ndarray, table: np.ndarray, row: int, x: float) -> float:
    """interp1 on ``table[row, :]`` (no copy)."""
    i, t = _locate(xs, x)
    return row_at(table, row, i, t)


@njit(cache=True, inline="always")
def grid_cell(xs: np.ndarray, x: float) -> tuple[int, float]:
    """The interval and fraction of ``x`` on ``xs`` as the interpolations here find them
    (binary search, clamped), for :func:`row_at`."""
    return _locate(xs, x)


@njit(cache=True, inline="always")
def row_at(table: np.ndarray, row: int, i: int, t: float) -> float:
    """:func:`interp1_row` at the interval and fraction ``_locate`` found: rows of one table
    (or tables on one grid) looked up at the same point share the search."""
    return float(table[row, i] + t * (table[row, i + 1] - table[row, i]))


@njit(cache=True)
def interp2_k4(
    ys: np.ndarray, xs: np.ndarray, k: np.ndarray, y: float, x: float, out: np.ndarray
) -> None:
    """Bilinear, clamped, for every layer: ``out[w] = k[w](y, x)`` on grids ys (rows) and
    xs (columns), w < k.shape[0]."""
    iy, ty = _locate(ys, y)
    ix, tx = _locate(xs, x)
    for w in range(k.shape[0]):
        a = k[w, iy, ix] + tx * (k[w, iy, ix + 1] - k[w, iy, ix])
        b = k[w, iy + 1, ix] + tx * (k[w, iy + 1, ix + 1] - k[w, iy + 1, ix])
        out[w] = a + ty * (b - a)


@njit(cache=True, inline="always")
def _bilin(k: np.ndarray, w: int, iy: int, ix: int, ty: float, tx: float) -> float:
    a = k[w, iy, ix] + tx * (k[w, iy, ix + 1] - k[w, iy, ix])
    b = k[w, iy + 1, ix] + tx * (k[w, iy + 1, ix + 1] - k[w, iy + 1, ix])
    return float(a + ty * (b - a))


@njit(cache=True, inline="always")
def interp2_k4_sc(
    ys: np.ndarray, xs: np.ndarray, k: np.ndarray, y: float, x: float
) -> tuple[float, float, float, float]:
    """:func:`interp2_k4` for a 4-layer ``k``, returning the 4 values as a tuple."""
    iy, ty = _locate(ys, y)
    ix, tx = _locate(xs, x)
    return (_bilin(k, 0, iy, ix, ty, tx), _bilin(k, 1, iy, ix, ty, tx),
            _bilin(k, 2, iy, ix, ty, tx), _bilin(k, 3, iy, ix, ty, tx))  # fmt: skip
