"""Scenarios: tanker, hose, drogue, reel, wind and contact parameters, loaded strictly.

Each scenario is a TOML file ``plant_sim/data/scenarios/<name>.toml`` whose tables map onto
the frozen dataclasses below (unknown key, wrong type or out-of-range value -> ParamError
naming it, e.g. ``rflysim-15m.hose.length_m``). Every number in the TOML cites its source
(docs/drogue.md section) or says it is an estimate.

Hose geometry: ``length_m`` total, ``n_links`` links; if ``first_link_m`` > 0 the first link
has that length and the rest share the remainder equally (docs/drogue.md §4.1: 2 m + 9 x 1.444 m).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from link.params import ParamError, load_dataclass, read_toml, spec
from plant_sim import hose as hm

KT = 0.514444  # m/s per knot (exact: 1852/3600)


@dataclass(frozen=True)
class TankerParams:
    tas_kt: float = field(default=110.0, metadata=spec("kt", 40.0, 400.0, "true airspeed"))
    alt_m: float = field(default=1000.0, metadata=spec("m", 0.0, 11000.0, "altitude"))
    track_deg: float = field(default=0.0, metadata=spec("deg", -360.0, 360.0, "ground track"))
    tow_point_B_m: tuple[float, float, float] = field(
        default=(-3.0, 12.5, 1.5),
        metadata=spec("m", -60.0, 60.0, "tow point from the wing reference point, body FRD"),
    )
    mass_kg: float = field(default=60000.0, metadata=spec("kg", 1000.0, 200000.0, "mass"))
    span_m: float = field(default=40.41, metadata=spec("m", 1.0, 100.0, "wing span"))
    rho_override: float = field(
        default=0.0, metadata=spec("kg/m^3", 0.0, 2.0, "air density; 0 = ISA at alt_m")
    )
    nu_override: float = field(
        default=0.0, metadata=spec("m^2/s", 0.0, 1e-3, "kinematic viscosity; 0 = ISA")
    )
    # the dynamic tanker (plant_sim.tanker module doc: model, bandwidths and their sources)
    dynamic: bool = field(
        default=False, metadata=spec(doc="tanker flies in the gust field under its autopilot")
    )
    wing_area_m2: float = field(default=162.1, metadata=spec("m^2", 1.0, 1000.0, "wing area"))
    lift_to_drag: float = field(default=12.0, metadata=spec("", 2.0, 40.0, "cruise L/D"))
    cy_beta_per_rad: float = field(
        default=-0.9, metadata=spec("1/rad", -5.0, 0.0, "side-force slope")
    )
    weathercock_tau_s: float = field(
        default=1.0, metadata=spec("s", 0.05, 20.0, "lag of the nose behind the air velocity")
    )
    roll_tau_s: float = field(default=1.0, metadata=spec("s", 0.05, 20.0, "roll loop lag"))
    pitch_tau_s: float = field(default=1.0, metadata=spec("s", 0.05, 20.0, "pitch loop lag"))
    engine_tau_s: float = field(default=1.5, metadata=spec("s", 0.05, 20.0, "thrust lag"))
    heading_bw_rad_s: float = field(
        default=0.3, metadata=spec("rad/s", 0.0, 5.0, "heading-hold bandwidth")
    )
    track_bw_rad_s: float = field(
        default=0.05, metadata=spec("rad/s", 0.0, 1.0, "track-hold bandwidth")
    )
    alt_bw_rad_s: float = field(
        default=0.2, metadata=spec("rad/s", 0.0, 5.0, "altitude-hold bandwidth")
    )
    speed_bw_rad_s: float = field(
        default=0.1, metadata=spec("rad/s", 0.0, 5.0, "airspeed-hold bandwidth")
    )
    max_bank_deg: float = field(
        default=10.0, metadata=spec("deg", 0.0, 60.0, "autopilot bank limit")
    )

    @property
    def tas_m_s(self) -> float:
        return self.tas_kt * KT


@dataclass(frozen=True)
class HoseParams:
    length_m: float = field(default=24.4, metadata=spec("m", 0.5, 200.0, "hose length"))
    n_links: int = field(default=20, metadata=spec("", 1, 200, "number of rigid links"))
    first_link_m: float = field(
        default=0.0, metadata=spec("m", 0.0, 50.0, "first-link length; 0 = all equal")
    )
    diameter_m: float = field(default=0.0672, metadata=spec("m", 0.001, 1.0, "outer diameter"))
    linear_density_kg_m: float = field(
        default=4.1, metadata=spec("kg/m", 0.0, 100.0, "mass per length (wet)")
    )
    ei_n_m2: float = field(default=200.0, metadata=spec("N m^2", 0.0, 1e6, "bending stiffness"))
    bend_damping_n_m_s: float = field(
        default=0.0, metadata=spec("N m s/rad", 0.0, 1e5, "joint bending damping")
    )
    drag_model: str = field(
        default="constant", metadata=spec("", doc="'constant' or 'ro_kamman' (docs/drogue.md §3.4)")
    )
    cn: float = field(default=1.2, metadata=spec("", 0.0, 5.0, "cross-flow drag coefficient"))
    cf: float = field(default=0.005, metadata=spec("", 0.0, 1.0, "skin-friction coefficient"))
    mass_model: str = field(
        default="lumped_half", metadata=spec("", doc="'lumped_half' or 'rflysim' (m_i = rho l_i)")
    )

    def __post_init__(self) -> None:
        if self.drag_model not in ("constant", "ro_kamman"):
            raise ParamError("hose.drag_model", f"{self.drag_model!r}: use constant or ro_kamman")
        if self.mass_model not in ("lumped_half", "rflysim"):
            raise ParamError("hose.mass_model", f"{self.mass_model!r}: use lumped_half or rflysim")
        if self.first_link_m >= self.length_m:
            raise ParamError("hose.first_link_m", "must be shorter than hose.length_m")
        if self.n_links == 1 and self.first_link_m > 0:
            raise ParamError("hose.first_link_m", "needs n_links >= 2")

    def lengths(self) -> np.ndarray:
        n = self.n_links
        if self.first_link_m > 0:
            rest = (self.length_m - self.first_link_m) / (n - 1)
            return np.array([self.first_link_m] + [rest] * (n - 1))
        return np.full(n, self.length_m / n)


@dataclass(frozen=True)
class DrogueParams:
    mass_kg: float = field(default=29.5, metadata=spec("kg", 0.1, 500.0, "drogue mass"))
    diameter_m: float = field(default=0.61, metadata=spec("m", 0.05, 5.0, "canopy diameter"))
    cd: float = field(default=0.8, metadata=spec("", 0.0, 3.0, "drag coefficient on pi D^2/4"))
    cn_alpha_per_rad: float = field(
        default=0.0, metadata=spec("1/rad", 0.0, 5.0, "normal-force slope")
    )
    normal_area_m2: float = field(
        default=0.38, metadata=spec("m^2", 0.0, 10.0, "normal-force reference area")
    )
    axis: str = field(
        default="freestream",
        metadata=spec("", doc="drogue axis for the normal force: 'freestream' or 'last_link'"),
    )
    basket_radius_m: float = field(
        default=0.305, metadata=spec("m", 0.01, 3.0, "capture radius for inside_basket")
    )

    def __post_init__(self) -> None:
        if self.axis not in ("freestream", "last_link"):
            raise ParamError("drogue.axis", f"{self.axis!r}: use freestream or last_link")


@dataclass(frozen=True)
class ReelParams:
    enabled: bool = field(
        default=False, metadata=spec(doc="reel law on link 1 (docs/drogue.md §3.7)")
    )
    t0_n: float = field(default=1610.0, metadata=spec("N", 0.0, 1e5, "reel reference force"))
    k: float = field(default=0.5, metadata=spec("", 0.0, 5.0, "reel force exponent"))
    kd_n_s_m: float = field(default=500.0, metadata=spec("N s/m", 0.0, 1e5, "reel damping"))
    mass_kg: float = field(default=68.0, metadata=spec("kg", 0.1, 1e4, "reel equivalent mass"))


@dataclass(frozen=True)
class TurbulenceParams:
    enabled: bool = field(default=False, metadata=spec(doc="Dryden MIL-F-8785C frozen field"))
    severity: str = field(default="light", metadata=spec(doc="light, moderate or severe"))
    sigma_m_s: float | None = field(
        default=None,
        metadata=spec(
            "m/s", 0.0, 30.0, "rms gust intensity of all three axes; unset: the severity table"
        ),
    )
    dx_m: float = field(default=0.5, metadata=spec("m", 0.01, 50.0, "grid spacing"))
    length_m: float = field(
        default=40000.0, metadata=spec("m", 100.0, 1e7, "track length the field covers")
    )

    def __post_init__(self) -> None:
        if self.sigma_m_s is not None and not self.enabled:
            raise ParamError(
                "wind.turbulence.sigma_m_s",
                "set while wind.turbulence.enabled is false (it would have no effect)",
            )
        if self.severity not in ("light", "moderate", "severe"):
            raise ParamError(
                "wind.turbulence.severity", f"{self.severity!r}: light, moderate or severe"
            )


@dataclass(frozen=True)
class WakeParams:
    enabled: bool = field(default=False, metadata=spec(doc="tanker horseshoe wake (§5.5)"))
    core_frac: float = field(
        default=0.05, metadata=spec("", 0.001, 1.0, "core radius / vortex spacing b0")
    )
    bound_core_m: float = field(
        default=4.0, metadata=spec("m", 0.01, 20.0, "bound-vortex core (about the mean chord)")
    )
    scale: float = field(default=1.0, metadata=spec("", 0.0, 2.0, "multiplier on the wake"))


@dataclass(frozen=True)
class BowWaveParams:
    enabled: bool = field(default=False, metadata=spec(doc="helicopter bow wave (§5.6)"))
    r_eq_m: float = field(default=1.0, metadata=spec("m", 0.0, 5.0, "forebody equivalent radius"))
    nose_B_m: float = field(default=5.8, metadata=spec("m", 0.0, 30.0, "nose ahead of the CG"))
    hub_B_m: tuple[float, float, float] = field(
        default=(0.425, 0.0, -1.697), metadata=spec("m", -20.0, 20.0, "rotor hub from the CG")
    )
    rotor_radius_m: float = field(default=8.178, metadata=spec("m", 0.5, 30.0, "rotor radius"))
    rotor_core_m: float = field(
        default=1.0, metadata=spec("m", 0.01, 10.0, "core radius of the rotor horseshoe")
    )
    scale: float = field(default=1.0, metadata=spec("", 0.0, 2.0, "multiplier on the bow wave"))


@dataclass(frozen=True)
class WindParams:
    crosswind_kt: float = field(
        default=0.0, metadata=spec("kt", -50.0, 50.0, "steady wind across the track, + = right")
    )
    crosswind_onset: bool = field(
        default=False,
        metadata=spec(doc="the crosswind starts at t = 0: hose at rest in still air at the start"),
    )
    turbulence: TurbulenceParams = field(default_factory=TurbulenceParams)
    wake: WakeParams = field(default_factory=WakeParams)
    bow_wave: BowWaveParams = field(default_factory=BowWaveParams)


@dataclass(frozen=True)
class TelemetryParams:
    """The drogue state as the tanker sends it (relative GPS plus vision): white Gaussian
    errors on each axis and a transport latency (the sample is stamped with its measurement
    time, ``latency_s`` before it is sent)."""

    pos_noise_m: float = field(default=0.0, metadata=spec("m", 0.0, 5.0, "position error rms"))
    vel_noise_m_s: float = field(default=0.0, metadata=spec("m/s", 0.0, 5.0, "velocity error rms"))
    acc_noise_m_s2: float = field(
        default=0.0, metadata=spec("m/s^2", 0.0, 20.0, "acceleration error rms")
    )
    latency_s: float = field(
        default=0.0, metadata=spec("s", 0.0, 0.4, "age of a sample when it is sent")
    )


@dataclass(frozen=True)
class ContactParams:
    success_radius_m: float = field(
        default=0.2, metadata=spec("m", 0.0, 5.0, "docking success threshold (docs/design.md)")
    )


@dataclass(frozen=True)
class Scenario:
    name: str = field(default="", metadata=spec(doc="scenario name"))
    description: str = field(default="", metadata=spec(doc="one line"))
    tanker: TankerParams = field(default_factory=TankerParams)
    hose: HoseParams = field(default_factory=HoseParams)
    drogue: DrogueParams = field(default_factory=DrogueParams)
    reel: ReelParams = field(default_factory=ReelParams)
    wind: WindParams = field(default_factory=WindParams)
    telemetry: TelemetryParams = field(default_factory=TelemetryParams)
    contact: ContactParams = field(default_factory=ContactParams)

    # ---- derived ----
    def air(self) -> tuple[float, float]:
        """(rho kg/m^3, nu m^2/s) at the tanker altitude (ISA unless overridden)."""
        from plant_sim.atmosphere import isa

        rho, _p, _T, _a, nu = isa(self.tanker.alt_m)
        if self.tanker.rho_override > 0:
            rho = self.tanker.rho_override
        if self.tanker.nu_override > 0:
            nu = self.tanker.nu_override
        return float(rho), float(nu)

    def hose_hp(self, axis_N: np.ndarray | None = None) -> np.ndarray:
        """The ``hp`` vector of plant_sim.hose. ``axis_N``: forward unit vector of the
        tanker's air-relative velocity (fixed drogue axis for axis = 'freestream')."""
        h, d, r = self.hose, self.drogue, self.reel
        hp = np.zeros(hm.N_HP)
        hp[hm.HP_RHO_LIN] = h.linear_density_kg_m
        hp[hm.HP_D] = h.diameter_m
        hp[hm.HP_EI] = h.ei_n_m2
        hp[hm.HP_CB] = h.bend_damping_n_m_s
        hp[hm.HP_DR_MASS] = d.mass_kg
        hp[hm.HP_DR_AREA] = np.pi * d.diameter_m**2 / 4.0
        hp[hm.HP_DR_CD] = d.cd
        hp[hm.HP_DR_CNA] = d.cn_alpha_per_rad
        hp[hm.HP_DR_NAREA] = d.normal_area_m2
        hp[hm.HP_DR_AXMODE] = 1.0 if d.axis == "freestream" else 0.0
        ax = np.array([1.0, 0.0, 0.0]) if axis_N is None else np.asarray(axis_N, float)
        hp[hm.HP_DR_AX : hm.HP_DR_AX + 3] = ax / np.linalg.norm(ax)
        hp[hm.HP_CN_MODE] = 1.0 if h.drag_model == "ro_kamman" else 0.0
        hp[hm.HP_CN] = h.cn
        hp[hm.HP_CF] = h.cf
        hp[hm.HP_MASS_MODE] = 1.0 if h.mass_model == "rflysim" else 0.0
        hp[hm.HP_REEL_ON] = 1.0 if r.enabled else 0.0
        hp[hm.HP_REEL_T0] = r.t0_n
        hp[hm.HP_REEL_K] = r.k
        hp[hm.HP_REEL_KD] = r.kd_n_s_m
        hp[hm.HP_REEL_M] = r.mass_kg
        hp[hm.HP_REEL_L10] = self.hose.lengths()[0]
        hp[hm.HP_G] = hm.G0
        return hp

    def with_overrides(
        self, speed_kt: float | None = None, crosswind_kt: float | None = None
    ) -> Scenario:
        s = self
        if speed_kt is not None:
            s = replace(s, tanker=replace(s.tanker, tas_kt=speed_kt))
        if crosswind_kt is not None:
            s = replace(s, wind=replace(s.wind, crosswind_kt=crosswind_kt))
        return s


def _scenario_dir() -> Path:
    return Path(str(resources.files("plant_sim") / "data" / "scenarios"))


def known_scenarios() -> list[str]:
    return sorted(p.stem for p in _scenario_dir().glob("*.toml"))


def load_scenario_file(path: str | Path, name: str | None = None) -> Scenario:
    """Load a scenario TOML strictly; errors name ``<name>.<table>.<key>``. The parsed
    scenario (frozen) is reused while the file keeps its size and modification time: a
    campaign's runs read it twice each."""
    p = Path(path).resolve()
    st = p.stat()
    return _load_scenario_cached(p, st.st_mtime_ns, st.st_size, name)


@lru_cache(maxsize=32)
def _load_scenario_cached(p: Path, _mtime_ns: int, _size: int, name: str | None) -> Scenario:
    where = name or p.stem
    table = read_toml(p)
    table.setdefault("name", where)
    return load_dataclass(Scenario, table, where)


def load_scenario(name: str) -> Scenario:
    """Load a shipped scenario by name, or a scenario file of one's own by its path (a name
    ending in ``.toml``: copy a shipped one, ``aar drogue --scenario PATH`` checks it). An
    unknown name raises ParamError listing the shipped ones."""
    if name.endswith(".toml"):
        if not Path(name).is_file():
            raise ParamError("scenario", f"{name}: file not found")
        return load_scenario_file(name)
    known = known_scenarios()
    if name not in known:
        raise ParamError(
            "scenario",
            f"unknown scenario {name!r} (known: {', '.join(known)}; or a path to a .toml file)",
        )
    return load_scenario_file(_scenario_dir() / f"{name}.toml", name)


# the receiver's speed range: the UH-60 trims from hover to 160 kt (docs/validation.md)
RECEIVER_SPEED_MAX_KT = 160.0


def load_flyable_scenario(name: str) -> Scenario:
    """:func:`load_scenario` for the commands that fly the helicopter (campaign, sweep, sil,
    plant): a tanker faster than the receiver can trim (``rflysim-15m``'s 233 kt, a hose-only
    validation case for ``aar drogue``) raises ParamError naming it, before anything starts."""
    sc = load_scenario(name)
    if sc.tanker.tas_kt > RECEIVER_SPEED_MAX_KT:
        raise ParamError(
            "scenario",
            f"{sc.name}: tanker.tas_kt {sc.tanker.tas_kt:.1f} is beyond the helicopter's "
            f"0-{RECEIVER_SPEED_MAX_KT:.0f} kt (a case for the hose alone: aar drogue)",
        )
    return sc
