"""Tunable FCS parameters: frozen dataclasses, loaded strictly from ``fcs/data/fcs.toml``.

Every field carries ``unit``, ``min``, ``max``, ``doc`` (``link.params.spec``) and a MAVLink
``param_id`` of at most 16 characters (a tuple of ids for a 3-vector field). The ground
station's parameter protocol sees the flat list :meth:`FcsParams.param_list`
(``ParamEntry(param_id, value, min, max)``) and changes a value with
:meth:`FcsParams.set` (bounds enforced; returns a new, validated ``FcsParams``).
Booleans are 0/1 on the wire; the controller choice is 0 = standard, 1 = probe.

Groups (TOML tables): ``outer`` (paper eqs. 3, 4, 8), ``probe`` (eq. 7), ``inner``
(scheduled LDI, docs/uh60.md §6.3), ``planner`` (closure profile), ``modes``.
Gains that are not positive raise :class:`ParamError` naming the field.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

from link.params import ParamError, check_range, load_dataclass, read_toml, spec

CONTROLLERS: tuple[str, ...] = ("standard", "probe", "predictive")


def _p(
    param_id: str | tuple[str, ...], unit: str, lo: float | None, hi: float | None, doc: str
) -> dict[str, Any]:
    ids = (param_id,) if isinstance(param_id, str) else param_id
    for pid in ids:
        assert len(pid) <= 16, pid
    return {**spec(unit, lo, hi, doc), "param_id": param_id}


def _positive(where: str, values: tuple[float, ...]) -> None:
    for i, v in enumerate(values):
        if not (v > 0.0 and math.isfinite(v)):
            raise ParamError(f"{where}[{i}]", f"gain must be positive (finite), got {v!r}")


@dataclass(frozen=True)
class OuterLoopParams:
    """Outer loop (paper eqs. 3 and 8 to 4); gains docs/design.md "Gains"."""

    controller: str = field(
        default="probe",
        metadata=_p(
            "OL_CTRL", "", None, None, "outer-loop law: standard (eq. 3), probe (eq. 8), predictive"
        ),
    )
    kp: tuple[float, float, float] = field(
        default=(0.41, 0.37, 35.0),
        metadata=_p(
            ("OL_KP_X", "OL_KP_Y", "OL_KP_Z"), "1/s^2", 0.0, 400.0, "K_P diagonal (N, E, D)"
        ),
    )
    kd: tuple[float, float, float] = field(
        default=(0.75, 0.75, 8.8),
        metadata=_p(("OL_KD_X", "OL_KD_Y", "OL_KD_Z"), "1/s", 0.0, 100.0, "K_D diagonal (N, E, D)"),
    )
    max_tilt_deg: float = field(
        default=20.0,
        metadata=_p("OL_TILT_MAX", "deg", 1.0, 45.0, "limit of |theta_c - trim|, |phi_c - trim|"),
    )
    max_zddot_m_s2: float = field(
        default=5.0, metadata=_p("OL_ZDD_MAX", "m/s^2", 0.1, 20.0, "limit of |Zddot_c|")
    )
    trim_adapt: bool = field(
        default=True,
        metadata=_p("OL_TRIM_ADPT", "", 0, 1, "estimate trim attitude (eq. 2) from measured accel"),
    )
    trim_tau_s: float = field(
        default=1.0,
        metadata=_p("OL_TRIM_TAU", "s", 0.1, 120.0, "time constant of the trim-attitude estimate"),
    )

    def __post_init__(self) -> None:
        if self.controller not in CONTROLLERS:
            raise ParamError(
                "outer.controller",
                f"unknown controller {self.controller!r} (known: {', '.join(CONTROLLERS)})",
            )
        _positive("outer.kp", self.kp)
        _positive("outer.kd", self.kd)


@dataclass(frozen=True)
class ProbeParams:
    """Probe tip in body axes (docs/uh60.md §6.4, estimate, +-0.5 m per axis)."""

    xbar_B_m: tuple[float, float, float] = field(
        default=(9.4, 0.8, -0.1),
        metadata=_p(("PRB_X", "PRB_Y", "PRB_Z"), "m", -20.0, 20.0, "probe tip from CG, body FRD"),
    )


@dataclass(frozen=True)
class InnerLoopParams:
    """Scheduled LDI bandwidths (Horn-style, docs/uh60.md §6.3; values there or [EST])."""

    att_cmd_wn_rad_s: float = field(
        default=3.0,
        metadata=_p("IL_ATT_CMD_WN", "rad/s", 0.5, 20.0, "roll/pitch 2nd-order command model wn"),
    )
    att_cmd_zeta: float = field(
        default=1.0, metadata=_p("IL_ATT_CMD_Z", "", 0.3, 2.0, "roll/pitch command model damping")
    )
    roll_wn_rad_s: float = field(
        default=3.5, metadata=_p("IL_ROLL_WN", "rad/s", 0.5, 20.0, "roll feedback wn")
    )
    pitch_wn_rad_s: float = field(
        default=4.5, metadata=_p("IL_PITCH_WN", "rad/s", 0.5, 20.0, "pitch feedback wn")
    )
    att_zeta: float = field(
        default=1.0, metadata=_p("IL_ATT_ZETA", "", 0.3, 2.0, "roll/pitch feedback damping")
    )
    att_int_rad_s: float = field(
        default=0.5,
        metadata=_p("IL_ATT_INT", "rad/s", 0.0, 5.0, "attitude integral corner (Ki = wn^2 * this)"),
    )
    yaw_cmd_tau_s: float = field(
        default=0.5, metadata=_p("IL_YAW_TAU", "s", 0.02, 5.0, "yaw-rate 1st-order command filter")
    )
    yaw_wn_rad_s: float = field(
        default=2.0,
        metadata=_p("IL_YAW_WN", "rad/s", 0.2, 20.0, "yaw-rate PI: Kp = 2 wn, Ki = wn^2"),
    )
    zdot_wn_rad_s: float = field(
        default=1.0,
        metadata=_p("IL_ZDOT_WN", "rad/s", 0.2, 20.0, "vertical-speed PI: Kp = 2 wn, Ki = wn^2"),
    )
    zdot_err_max_m_s: float = field(
        default=3.0,
        metadata=_p("IL_ZDOT_EMAX", "m/s", 0.1, 20.0, "limit of |Zdot_model - Zdot| (anti-windup)"),
    )
    heave_col_eff: float = field(
        default=1.0,
        metadata=_p("IL_HV_COL_EFF", "", 0.2, 2.0, "measured / model collective heave effect"),
    )
    heave_mode_wn_rad_s: float = field(
        default=25.0,
        metadata=_p("IL_HV_MODE_WN", "rad/s", 0.0, 200.0, "collective-heave mode wn (0: off)"),
    )
    heave_mode_zeta: float = field(
        default=0.25,
        metadata=_p("IL_HV_MODE_Z", "", 0.01, 2.0, "collective-heave mode damping (cancelled)"),
    )
    heave_comp_zeta: float = field(
        default=0.8,
        metadata=_p("IL_HV_COMP_Z", "", 0.1, 3.0, "damping the compensator puts in its place"),
    )
    servo_comp_tau_s: float = field(
        default=0.0,
        metadata=_p("IL_SRV_TAU", "s", 0.0, 0.1, "servo compensation: filter tau (0: off)"),
    )
    servo_a_s2: float = field(
        default=0.00114,
        metadata=_p("IL_SRV_A", "s^2", 1e-6, 0.1, "servo model: s^2 coefficient"),
    )
    servo_b_s: float = field(
        default=0.0473, metadata=_p("IL_SRV_B", "s", 1e-4, 1.0, "servo model: s coefficient")
    )


@dataclass(frozen=True)
class PlannerParams:
    """Reference trajectories and the closure profile (docs/drogue.md §8; docs/uh60.md §6.4)."""

    tanker_speed_m_s: float = field(
        default=56.58,
        metadata=_p("PL_VT", "m/s", 0.0, 120.0, "planned drogue ground speed v_T (110 kt)"),
    )
    closure_rate_m_s: float = field(
        default=1.5,
        metadata=_p(
            "PL_CLOSE_RATE", "m/s", 0.5, 2.6, "closure rate at contact (docs/drogue.md §8)"
        ),
    )
    closure_ramp_s: float = field(
        default=6.0,
        metadata=_p("PL_RAMP_S", "s", 0.5, 60.0, "smooth ramp from rest to the closure rate"),
    )
    initial_closure_N_m: tuple[float, float, float] = field(
        default=(-5.0, 0.0, 0.0),
        metadata=_p(
            ("PL_C0_X", "PL_C0_Y", "PL_C0_Z"),
            "m",
            -50.0,
            50.0,
            "nominal start: probe minus drogue, NED (5 m behind)",
        ),
    )
    closure_from_measured: bool = field(
        default=True,
        metadata=_p("PL_C0_MEAS", "", 0, 1, "start the closure at the measured offset"),
    )
    align_s: float = field(
        default=4.0,
        metadata=_p("PL_ALIGN_S", "s", 0.5, 60.0, "min-jerk time to null a measured y/z offset"),
    )
    seat_depth_m: float = field(
        default=2.0,
        metadata=_p("PL_SEAT_M", "m", 0.0, 5.0, "probe travel past the drogue plane after contact"),
    )

    def __post_init__(self) -> None:
        if self.initial_closure_N_m[0] >= 0.0:
            raise ParamError(
                "planner.initial_closure_N_m[0]", "the probe must start behind the drogue (< 0)"
            )


@dataclass(frozen=True)
class ModeParams:
    """Refuelling modes. Autonomous default: armed and approaching from t = 0."""

    auto_arm: bool = field(
        default=True, metadata=_p("MD_AUTO_ARM", "", 0, 1, "arm on the first step with a drogue")
    )
    auto_approach: bool = field(
        default=True, metadata=_p("MD_AUTO_APPR", "", 0, 1, "approach automatically once armed")
    )
    approach_delay_s: float = field(
        default=0.0,
        metadata=_p("MD_APPR_DELAY", "s", 0.0, 600.0, "station-keeping time before auto approach"),
    )
    drogue_timeout_s: float = field(
        default=0.5,
        metadata=_p("MD_DRG_TMO", "s", 0.02, 10.0, "drogue telemetry age that forces breakaway"),
    )
    gcs_loss_s: float = field(
        default=5.0,
        metadata=_p("MD_GCS_TMO", "s", 1.0, 120.0, "silence of a ground station heard before"),
    )
    gcs_loss_breakaway: bool = field(
        default=True,
        metadata=_p("MD_GCS_BRK", "", 0, 1, "ground station lost in APPROACH: 1 break away"),
    )
    max_attempts: int = field(
        default=1,
        metadata=_p("MD_MAX_ATT", "", 1, 20, "approach attempts (1: the paper's single pass)"),
    )


@dataclass(frozen=True)
class PredictiveParams:
    """The ``predictive`` law (fcs.predictive module doc). [EST: tuned on the full plant in
    the light and moderate scenarios, see docs/turbulence.md]"""

    kp: tuple[float, float, float] = field(
        default=(0.41, 2.0, 35.0),
        metadata=_p(("PR_KP_X", "PR_KP_Y", "PR_KP_Z"), "1/s^2", 0.0, 400.0, "K_P (N, E, D)"),
    )
    kd: tuple[float, float, float] = field(
        default=(0.75, 2.8, 8.8),
        metadata=_p(("PR_KD_X", "PR_KD_Y", "PR_KD_Z"), "1/s", 0.0, 100.0, "K_D (N, E, D)"),
    )
    ff: tuple[float, float, float] = field(
        default=(0.0, 1.0, 0.0),
        metadata=_p(
            ("PR_FF_X", "PR_FF_Y", "PR_FF_Z"), "", 0.0, 1.0, "drogue acceleration feed-forward"
        ),
    )
    att_cmd_wn_rad_s: float = field(
        default=6.0,
        metadata=_p("PR_ATT_CMD_WN", "rad/s", 0.5, 20.0, "inner roll/pitch command model wn"),
    )
    roll_wn_rad_s: float = field(
        default=6.0, metadata=_p("PR_ROLL_WN", "rad/s", 0.5, 20.0, "inner roll feedback wn")
    )
    pitch_ff: float = field(
        default=1.0,
        metadata=_p("PR_PITCH_FF", "", 0.0, 1.0, "vertical feed-forward of the tip's pitch motion"),
    )
    yaw_cmd_tau_s: float = field(
        default=0.05,
        metadata=_p("PR_YAW_TAU", "s", 0.01, 5.0, "inner yaw-rate command filter"),
    )
    yaw_wn_rad_s: float = field(
        default=6.0, metadata=_p("PR_YAW_WN", "rad/s", 0.5, 20.0, "inner yaw-rate feedback wn")
    )
    roll_ff: float = field(
        default=1.0,
        metadata=_p("PR_ROLL_FF", "", 0.0, 1.0, "vertical feed-forward of the tip's roll motion"),
    )
    tip_vz_wn_rad_s: float = field(
        default=8.0,
        metadata=_p(
            "PR_TIPVZ_WN",
            "rad/s",
            0.0,
            100.0,
            "low-pass of the tip's rotational vertical rate in the vertical loop (0: off)",
        ),
    )
    turn_coord: float = field(
        default=1.0,
        metadata=_p("PR_TURN_COORD", "", 0.0, 1.0, "yaw rate a_lat / V (coordinated turn) share"),
    )
    heading_gain_1_s: float = field(
        default=0.3,
        metadata=_p("PR_K_PSI", "1/s", 0.0, 5.0, "yaw-rate command per rad of heading error"),
    )
    dob_tau_s: float = field(
        default=0.0,
        metadata=_p("PR_DOB_TAU", "s", 0.0, 10.0, "disturbance-observer filter (0: off)"),
    )
    trim_tau_s: float = field(
        default=1.0,
        metadata=_p("PR_TRIM_TAU", "s", 0.1, 120.0, "trim-attitude estimate (with the DOB)"),
    )
    kf_jerk: float = field(
        default=0.3,
        metadata=_p("PR_KF_Q", "m^2/s^5", 1e-4, 1e4, "drogue filter white-jerk intensity"),
    )
    kf_pos_noise_m: float = field(
        default=0.03, metadata=_p("PR_KF_RP", "m", 0.0, 5.0, "drogue position noise (rms)")
    )
    kf_vel_noise_m_s: float = field(
        default=0.05, metadata=_p("PR_KF_RV", "m/s", 0.0, 5.0, "drogue velocity noise (rms)")
    )
    kf_acc_noise_m_s2: float = field(
        default=0.2, metadata=_p("PR_KF_RA", "m/s^2", 0.0, 20.0, "drogue accel noise (rms)")
    )
    precontact_m: float = field(
        default=2.0,
        metadata=_p("PR_PRE_M", "m", 0.5, 10.0, "retreat point behind the drogue after an abort"),
    )
    final_rate_m_s: float = field(
        default=1.0,
        metadata=_p("PR_FINAL_RATE", "m/s", 0.5, 2.6, "closure rate from pre-contact"),
    )
    final_gain: float = field(
        default=1.0,
        metadata=_p("PR_FIN_GAIN", "", 0.2, 5.0, "lateral K_P factor in the last metres"),
    )
    final_gain_m: float = field(
        default=1.5,
        metadata=_p("PR_FIN_GAIN_M", "m", 0.0, 10.0, "distance to the plane of the last metres"),
    )
    yaw_steer_1_s: float = field(
        default=8.0,
        metadata=_p("PR_YAW_STEER", "1/s", 0.0, 10.0, "probe steering by yaw in the last metres"),
    )
    yaw_steer_d: float = field(
        default=1.0,
        metadata=_p("PR_YAW_STEER_D", "", 0.0, 5.0, "probe steering by yaw: rate share"),
    )
    fwd_accel_max_m_s2: float = field(
        default=1.5,
        metadata=_p("PR_FWD_AMAX", "m/s^2", 0.0, 10.0, "forward acceleration limit (0: tilt's)"),
    )
    yaw_steer_max_deg: float = field(
        default=12.0,
        metadata=_p("PR_YAW_STEER_MAX", "deg", 2.5, 30.0, "probe steering by yaw: heading limit"),
    )
    pitch_steer: float = field(
        default=1.5,
        metadata=_p("PR_PITCH_STEER", "", 0.0, 3.0, "probe steering by pitch: error share"),
    )
    pitch_steer_d: float = field(
        default=0.0,
        metadata=_p("PR_PITCH_STEER_D", "s", 0.0, 3.0, "probe steering by pitch: rate share"),
    )
    pitch_steer_max_deg: float = field(
        default=3.0,
        metadata=_p("PR_PSTEER_MAX", "deg", 0.0, 10.0, "probe steering by pitch: limit"),
    )
    steer_m: float = field(
        default=10.0,
        metadata=_p("PR_STEER_M", "m", 0.0, 50.0, "distance to the plane of the tip steering"),
    )
    commit_m: float = field(
        default=0.0,
        metadata=_p("PR_COMMIT_M", "m", 0.0, 1.0, "pre-contact offset to commit (0: no hold)"),
    )
    commit_rate_m_s: float = field(
        default=0.15,
        metadata=_p("PR_COMMIT_V", "m/s", 0.0, 5.0, "pre-contact offset rate to commit"),
    )
    commit_timeout_s: float = field(
        default=15.0,
        metadata=_p("PR_COMMIT_TMO", "s", 0.5, 600.0, "longest pre-contact hold"),
    )
    abort_m: float = field(
        default=2.0, metadata=_p("PR_ABORT_M", "m", 0.02, 2.0, "predicted miss that aborts")
    )
    brake_m_s2: float = field(
        default=2.0, metadata=_p("PR_BRAKE", "m/s^2", 0.2, 5.0, "peak deceleration of an abort")
    )
    abort_max_closure_m_s: float = field(
        default=2.0,
        metadata=_p("PR_ABORT_VMAX", "m/s", 0.5, 5.0, "fastest closure an abort may stop"),
    )
    brake_kp_x: float = field(
        default=1.0, metadata=_p("PR_BRK_KP_X", "1/s^2", 0.0, 400.0, "K_P along track, abort")
    )
    brake_kd_x: float = field(
        default=1.6, metadata=_p("PR_BRK_KD_X", "1/s", 0.0, 100.0, "K_D along track, abort")
    )
    abort_margin_m: float = field(
        default=0.3,
        metadata=_p("PR_ABORT_MRG", "m", 0.0, 3.0, "margin beyond the braking distance"),
    )


@dataclass(frozen=True)
class FcsParams:
    """All tunable FCS parameters (tables of ``fcs/data/fcs.toml``)."""

    outer: OuterLoopParams = field(default_factory=OuterLoopParams)
    probe: ProbeParams = field(default_factory=ProbeParams)
    inner: InnerLoopParams = field(default_factory=InnerLoopParams)
    planner: PlannerParams = field(default_factory=PlannerParams)
    modes: ModeParams = field(default_factory=ModeParams)
    predictive: PredictiveParams = field(default_factory=PredictiveParams)

    # ------------------------------------------------------------ parameter protocol
    def param_list(self) -> list[ParamEntry]:
        """Every tunable value as (param_id, value, min, max), in a stable order."""
        out: list[ParamEntry] = []
        for ref in _param_refs():
            out.append(ParamEntry(ref.param_id, self._get(ref), ref.lo, ref.hi))
        return out

    def get(self, param_id: str) -> float:
        return self._get(_ref(param_id))

    def set(self, param_id: str, value: float) -> FcsParams:
        """A new FcsParams with ``param_id`` = ``value``; out of bounds -> ParamError."""
        ref = _ref(param_id)
        v = float(value)
        check_range(param_id, v, ref.lo, ref.hi)
        grp = getattr(self, ref.group)
        cur = getattr(grp, ref.name)
        new: Any
        if ref.kind == "bool":
            if v not in (0.0, 1.0):
                raise ParamError(param_id, f"expected 0 or 1, got {v!r}")
            new = bool(v)
        elif ref.kind == "controller":
            if v not in tuple(float(i) for i in range(len(CONTROLLERS))):
                names = ", ".join(f"{i} ({c})" for i, c in enumerate(CONTROLLERS))
                raise ParamError(param_id, f"expected {names}, got {v!r}")
            new = CONTROLLERS[int(v)]
        elif ref.kind == "int":
            if v != int(v):
                raise ParamError(param_id, f"expected an integer, got {v!r}")
            new = int(v)
        elif ref.idx is not None:
            lst = list(cur)
            lst[ref.idx] = v
            new = tuple(lst)
        else:
            new = v
        return dataclasses.replace(self, **{ref.group: dataclasses.replace(grp, **{ref.name: new})})

    def _get(self, ref: _Ref) -> float:
        val = getattr(getattr(self, ref.group), ref.name)
        if ref.kind == "controller":
            return float(CONTROLLERS.index(val))
        if ref.idx is not None:
            return float(val[ref.idx])
        return float(val)


class ParamEntry(NamedTuple):
    param_id: str
    value: float
    min: float
    max: float


class _Ref(NamedTuple):
    param_id: str
    group: str
    name: str
    idx: int | None
    kind: str  # "float", "bool", "controller", "int"
    lo: float
    hi: float


_REFS: list[_Ref] | None = None


def _param_refs() -> list[_Ref]:
    global _REFS  # a lazily built constant table, not state
    if _REFS is None:
        refs: list[_Ref] = []
        groups: dict[str, type[Any]] = {
            "outer": OuterLoopParams,
            "probe": ProbeParams,
            "inner": InnerLoopParams,
            "planner": PlannerParams,
            "modes": ModeParams,
            "predictive": PredictiveParams,
        }
        assert set(groups) == {f.name for f in dataclasses.fields(FcsParams)}
        for gname, gcls in groups.items():
            for f in dataclasses.fields(gcls):
                md = f.metadata
                pid = md["param_id"]
                if f.name == "controller":
                    hi = float(len(CONTROLLERS) - 1)
                    refs.append(_Ref(pid, gname, f.name, None, "controller", 0.0, hi))
                elif isinstance(pid, tuple):
                    for i, p in enumerate(pid):
                        refs.append(_Ref(p, gname, f.name, i, "float", md["min"], md["max"]))
                elif f.type in ("bool", bool):
                    refs.append(_Ref(pid, gname, f.name, None, "bool", 0.0, 1.0))
                elif f.type in ("int", int):
                    refs.append(_Ref(pid, gname, f.name, None, "int", md["min"], md["max"]))
                else:
                    refs.append(_Ref(pid, gname, f.name, None, "float", md["min"], md["max"]))
        ids = [r.param_id for r in refs]
        assert len(ids) == len(set(ids)), "duplicate param_id"
        _REFS = refs
    return _REFS


def _ref(param_id: str) -> _Ref:
    for r in _param_refs():
        if r.param_id == param_id:
            return r
    raise ParamError(param_id, "unknown parameter id")


def params_toml(overrides: dict[str, float]) -> str:
    """A partial parameter file (``aar fcs --params``) that sets scalar parameters by id:
    ``{"IL_SRV_TAU": 0.01}`` -> ``[inner]`` ``servo_comp_tau_s = 0.01``. ParamError for an
    unknown id or one of a 3-vector's elements."""
    tables: dict[str, list[str]] = {}
    for pid, value in overrides.items():
        ref = _ref(pid)
        if ref.idx is not None or ref.kind != "float":
            raise ParamError(pid, "only scalar float parameters can be written this way")
        tables.setdefault(ref.group, []).append(f"{ref.name} = {float(value)!r}")
    return "".join(f"[{g}]\n" + "\n".join(lines) + "\n" for g, lines in tables.items())


def param_kind(param_id: str) -> str:
    """How a parameter is typed on the wire: "float", "bool" (0/1) or "controller" (an
    enum, index into CONTROLLERS); ParamError for an unknown id."""
    return _ref(param_id).kind


def default_path() -> Path:
    return Path(str(resources.files("fcs") / "data" / "fcs.toml"))


def load_params(path: str | Path | None = None) -> FcsParams:
    """Load ``FcsParams`` strictly from a TOML file (default: the packaged ``fcs.toml``)."""
    table = read_toml(default_path() if path is None else path)
    return load_dataclass(FcsParams, table, "")


def params_from_table(table: dict[str, Any]) -> FcsParams:
    """``FcsParams`` from an already-parsed table (same strict rules as the file)."""
    return load_dataclass(FcsParams, table, "")
