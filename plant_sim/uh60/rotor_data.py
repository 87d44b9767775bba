"""UH-60A main-rotor data: strict load, SI conversion, packing for the numba kernel.

Sources: ``plant_sim/data/uh60_rotor.toml`` (every number tagged, docs/uh60.md §2.3) and
``genhel_tables.json`` blocks ``main_rotor_airfoil`` (SC1095-like CL/CD(alpha, Mach) for
|alpha| <= 32 deg, the +-180 deg table, delta CD, yawed-flow breaks) and ``blade_twist``
(non-linear twist vs r/R), both [JGH] (J-GenHel, MIT; notice in ``LICENSE-J-GenHel``).

``load_rotor(path=None) -> RotorData``; ``RotorData.packed`` is the tuple passed as the
trailing arguments of :func:`plant_sim.uh60.main_rotor.main_rotor_kernel`::

    packed = (geom, seg_r, seg_dr, seg_twist, seg_dt_mode, cl_small, cd_small, cl_full, cd_full,
              seg_lift)

- ``geom`` (float64, ``N_GEOM``): scalars, SI, indices ``G_*`` below.
- ``seg_r`` (N,): segment mid radius r/R measured from the shaft (equal annulus area
  from (e + spar)/R to 1, mid point at the area centre); ``seg_dr`` (N,): widths (of R);
  ``seg_twist`` (N,): twist at ``seg_r`` (rad; at ``seg_r - e/R`` with the option
  ``twist_from_hinge``); ``seg_dt_mode`` (N,): elastic-twist mode
  shape 0.28 + 0.72 sin(pi/2 (r - e)/R) [JGH] (tip twist x mode = segment twist);
  ``seg_lift`` (N,): the tip loss, the fraction of each segment's span inboard of B R
  (GenHel's tip-loss factor B, NASA CR-166309 section 5.1.5: no lift outboard of B R; the
  profile drag acts over the whole span) [EST reading of how B applies].
- ``cl_small``/``cd_small`` (11, 33): rows Mach 0..1 step 0.1, columns alpha -32..32 deg
  step 2; ``cl_full``/``cd_full`` (181,): alpha -180..180 deg step 2. The grid origins and
  steps are in ``geom`` (checked uniform on load).

Blade mass model: the blade is a line mass along its span; its three moments about the
hinge (mass m_b, S_beta, I_beta) are reproduced exactly by two equal point masses
m_b/2 at rho_1,2 = S_beta/m_b -/+ sqrt(I_beta/m_b - (S_beta/m_b)^2) from the hinge, which
makes every inertial integrand up to quadratic in rho (flap equation, hub shears and moments
of a rigid blade) exact.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from link.params import ParamError, load_dataclass, read_toml, spec

FT = 0.3048  # m per ft (exact)
IN = 0.0254  # m per in (exact)
LB = 0.45359237  # kg per lb (mass, exact)
SLUG = 14.593902937  # kg per slug
LBF = 4.4482216152605  # N per lbf (exact)
KT_M_S = 1852.0 / 3600.0  # m/s per kt (exact)
RHO0_KG_M3 = 1.225  # ISA sea-level density: nominal Lock number, equivalent airspeed

# indices into geom
G_NB = 0  # number of blades (4)
G_R = 1  # radius (m)
G_C = 2  # chord (m)
G_E = 3  # hinge offset from the shaft (m)
G_MB = 4  # blade mass (kg)
G_SB = 5  # first mass moment about the hinge (kg m)
G_IB = 6  # flap inertia about the hinge (kg m^2)
G_RHO1 = 7  # lumped mass 1: distance from the hinge (m)
G_RHO2 = 8  # lumped mass 2: distance from the hinge (m)
G_M1 = 9  # lumped mass 1 (kg)
G_M2 = 10  # lumped mass 2 (kg)
G_DSP = 11  # swashplate phase (rad)
G_TD3 = 12  # tan(delta3)
G_DCD = 13  # constant CD increment
G_ACL1 = 14  # yawed-flow breaks (deg): ACL1..ACL4
G_ACL2 = 15
G_ACL3 = 16
G_ACL4 = 17
G_AS0 = 18  # small-alpha table: alpha origin (deg)
G_ASD = 19  # small-alpha table: alpha step (deg)
G_MS0 = 20  # small-alpha table: Mach origin
G_MSD = 21  # small-alpha table: Mach step
G_AF0 = 22  # full-range table: alpha origin (deg)
G_AFD = 23  # full-range table: alpha step (deg)
G_AMAX = 24  # |alpha| limit of the small-alpha table (deg)
G_DT_ON = 25  # 1.0: elastic (dynamic) twist on
G_DT_K0 = 26  # tip twist gain K = K0 + K1 Veq(kt), clamped to [KMIN, KMAX] (rad/N)
G_DT_K1 = 27  # (rad/N per kt)
G_DT_KMIN = 28
G_DT_KMAX = 29
G_DT_RHO0 = 30  # sea-level density of the equivalent airspeed (kg/m^3)
N_GEOM = 31


@dataclass(frozen=True)
class MainRotorParams:
    """Main-rotor parameters as in the source (imperial); see uh60_rotor.toml for sources."""

    n_blades: int = field(default=4, metadata=spec("", 4, 4, "number of blades (kernel: 4)"))
    radius_ft: float = field(default=26.83, metadata=spec("ft", 1.0, 60.0, "rotor radius"))
    chord_ft: float = field(default=1.73, metadata=spec("ft", 0.1, 5.0, "blade chord"))
    hinge_offset_ft: float = field(
        default=1.25, metadata=spec("ft", 0.0, 5.0, "flap hinge offset from the shaft")
    )
    spar_ft: float = field(
        default=2.25, metadata=spec("ft", 0.0, 10.0, "hinge to start of the aerofoil")
    )
    omega_nominal_rad_s: float = field(
        default=27.0, metadata=spec("rad/s", 1.0, 100.0, "nominal rotor speed")
    )
    blade_weight_lb: float = field(
        default=256.9, metadata=spec("lb", 1.0, 2000.0, "weight of one blade")
    )
    s_beta_slug_ft: float = field(
        default=86.7, metadata=spec("slug ft", 0.1, 1000.0, "blade first mass moment, hinge")
    )
    i_beta_slug_ft2: float = field(
        default=1512.6, metadata=spec("slug ft^2", 1.0, 50000.0, "blade flap inertia, hinge")
    )
    swashplate_phase_deg: float = field(
        default=-9.7, metadata=spec("deg", -45.0, 45.0, "swashplate phase angle")
    )
    delta3_deg: float = field(
        default=0.0, metadata=spec("deg", -60.0, 60.0, "pitch-flap coupling angle")
    )
    shaft_tilt_fwd_deg: float = field(
        default=3.0, metadata=spec("deg", -10.0, 10.0, "shaft tilt forward of body z")
    )
    hub_fs_in: float = field(default=341.25, metadata=spec("in", 0.0, 1000.0, "hub station"))
    hub_bl_in: float = field(default=0.0, metadata=spec("in", -100.0, 100.0, "hub butt line"))
    hub_wl_in: float = field(default=315.0, metadata=spec("in", 0.0, 1000.0, "hub water line"))
    n_segments: int = field(
        default=10, metadata=spec("", 10, 40, "radial segments (equal annulus area)")
    )
    delta_cd: float = field(default=0.002, metadata=spec("", 0.0, 0.05, "section CD increment"))
    yawed_flow_breaks_deg: tuple[float, float, float, float] = field(
        default=(11.0, 172.0, -5.0, -172.0),
        metadata=spec("deg", -180.0, 180.0, "yawed-flow alpha breaks ACL1..ACL4"),
    )
    lift_slope_nominal_per_rad: float = field(
        default=5.73, metadata=spec("1/rad", 1.0, 10.0, "nominal lift slope (Lock number)")
    )
    dynamic_twist: bool = field(
        default=False, metadata=spec("", None, None, "elastic twist proportional to blade load")
    )
    dyn_twist_k0_deg_per_lb: float = field(
        default=1.4e-4, metadata=spec("deg/lb", -0.01, 0.01, "tip twist gain at 0 kt")
    )
    dyn_twist_k1_deg_per_lb_kt: float = field(
        default=-4.4e-6, metadata=spec("deg/lb/kt", -1e-3, 1e-3, "tip twist gain slope")
    )
    dyn_twist_k_limits_deg_per_lb: tuple[float, float] = field(
        default=(-5.2e-4, -3.0e-4), metadata=spec("deg/lb", -0.01, 0.01, "tip gain clamp")
    )
    dyn_twist_mode: tuple[float, float] = field(
        default=(0.28, 0.72), metadata=spec("", -2.0, 2.0, "mode a + b sin(pi/2 (r - e)/R)")
    )
    tip_loss: float = field(
        default=1.0, metadata=spec("", 0.9, 1.0, "tip-loss factor B: no lift outboard of B R")
    )
    twist_from_hinge: bool = field(
        default=False,
        metadata=spec("", None, None, "twist table read at (r - e)/R, as [JGH] does"),
    )


def _data_path(name: str) -> Path:
    return Path(str(resources.files("plant_sim") / "data" / name))


def _uniform(where: str, xs: np.ndarray) -> tuple[float, float]:
    d = np.diff(xs)
    if xs.ndim != 1 or xs.size < 2 or not np.allclose(d, d[0], rtol=0.0, atol=1e-9) or d[0] <= 0:
        raise ParamError(where, "grid must be uniform and increasing")
    return float(xs[0]), float(d[0])


@dataclass(frozen=True)
class RotorData:
    """Main-rotor parameters (``params``), SI geometry and the kernel's packed arrays."""

    params: MainRotorParams
    packed: tuple[Any, ...]

    # --- SI geometry (derived from params, never hand-maintained) ---
    @property
    def radius_m(self) -> float:
        return self.params.radius_ft * FT

    @property
    def chord_m(self) -> float:
        return self.params.chord_ft * FT

    @property
    def hinge_offset_m(self) -> float:
        return self.params.hinge_offset_ft * FT

    @property
    def omega_nominal_rad_s(self) -> float:
        return self.params.omega_nominal_rad_s

    @property
    def n_blades(self) -> int:
        return self.params.n_blades

    @property
    def blade_mass_kg(self) -> float:
        return self.params.blade_weight_lb * LB

    @property
    def s_beta_kg_m(self) -> float:
        return self.params.s_beta_slug_ft * SLUG * FT

    @property
    def blade_flap_inertia(self) -> float:
        """I_beta about the flap hinge (kg m^2)."""
        return self.params.i_beta_slug_ft2 * SLUG * FT * FT

    @property
    def solidity(self) -> float:
        return self.n_blades * self.chord_m / (math.pi * self.radius_m)

    @property
    def disc_area_m2(self) -> float:
        return math.pi * self.radius_m**2

    @property
    def lock_number(self) -> float:
        """gamma = rho0 a c R^4 / I_beta (sea level, nominal lift slope)."""
        p = self.params
        return (
            RHO0_KG_M3
            * p.lift_slope_nominal_per_rad
            * self.chord_m
            * self.radius_m**4
            / self.blade_flap_inertia
        )

    @property
    def flap_frequency_per_rev(self) -> float:
        """nu_beta = sqrt(1 + e S_beta / I_beta) (rigid blade, no spring)."""
        return math.sqrt(1.0 + self.hinge_offset_m * self.s_beta_kg_m / self.blade_flap_inertia)

    @property
    def polar_inertia_blades(self) -> float:
        """NB (I_beta + 2 e S_beta + e^2 m_b): blades about the shaft (kg m^2)."""
        e = self.hinge_offset_m
        return self.n_blades * (
            self.blade_flap_inertia + 2.0 * e * self.s_beta_kg_m + e * e * self.blade_mass_kg
        )

    @property
    def shaft_tilt_fwd_rad(self) -> float:
        return math.radians(self.params.shaft_tilt_fwd_deg)

    @property
    def hub_station_m(self) -> tuple[float, float, float]:
        """Hub (FS, BL, WL) in metres (Sikorsky stations: FS aft, BL right, WL up)."""
        p = self.params
        return (p.hub_fs_in * IN, p.hub_bl_in * IN, p.hub_wl_in * IN)

    @cached_property
    def geom(self) -> np.ndarray:
        g: np.ndarray = self.packed[0]
        return g


def _segments(n: int, r0: float) -> tuple[np.ndarray, np.ndarray]:
    """Equal-annulus-area segments of the span r0..1 (r/R from the shaft): mid, width."""
    edges = np.sqrt(r0 * r0 + np.arange(n + 1) * (1.0 - r0 * r0) / n)
    mid = np.sqrt(0.5 * (edges[:-1] ** 2 + edges[1:] ** 2))
    return mid, np.diff(edges)


def load_rotor(path: str | Path | None = None, tables: str | Path | None = None) -> RotorData:
    """Load the main rotor from TOML (default: the shipped uh60_rotor.toml) and the tables."""
    toml_path = Path(path) if path is not None else _data_path("uh60_rotor.toml")
    doc = read_toml(toml_path)
    for key in doc:
        if key != "main_rotor":
            raise ParamError(key, "unknown table (known: main_rotor)")
    if "main_rotor" not in doc:
        raise ParamError("main_rotor", "is required")
    p = load_dataclass(MainRotorParams, doc["main_rotor"], "main_rotor")

    tab_path = Path(tables) if tables is not None else _data_path("genhel_tables.json")
    with tab_path.open() as fh:
        js = json.load(fh)
    af = js["main_rotor_airfoil"]
    tw = js["blade_twist"]

    alpha_s = np.asarray(af["alpha_deg"], dtype=np.float64)
    mach_s = np.asarray(af["mach"], dtype=np.float64)
    cl_s = np.ascontiguousarray(np.asarray(af["cl_small_alpha"], dtype=np.float64))
    cd_s = np.ascontiguousarray(np.asarray(af["cd_small_alpha"], dtype=np.float64))
    alpha_f = np.asarray(af["alpha_full_deg"], dtype=np.float64)
    cl_f = np.ascontiguousarray(np.asarray(af["cl_full_range"], dtype=np.float64))
    cd_f = np.ascontiguousarray(np.asarray(af["cd_full_range"], dtype=np.float64))
    if cl_s.shape != (mach_s.size, alpha_s.size) or cd_s.shape != cl_s.shape:
        raise ParamError("main_rotor_airfoil", "small-alpha tables must be (mach, alpha)")
    if cl_f.shape != alpha_f.shape or cd_f.shape != alpha_f.shape:
        raise ParamError("main_rotor_airfoil", "full-range tables must match alpha_full_deg")
    as0, asd = _uniform("main_rotor_airfoil.alpha_deg", alpha_s)
    ms0, msd = _uniform("main_rotor_airfoil.mach", mach_s)
    af0, afd = _uniform("main_rotor_airfoil.alpha_full_deg", alpha_f)
    dcd_json = np.asarray(af["delta_cd"], dtype=np.float64).ravel()
    acl_json = np.asarray(af["yawed_flow_alpha_breaks_deg"], dtype=np.float64)
    if not np.allclose(dcd_json, p.delta_cd):
        raise ParamError("main_rotor.delta_cd", "does not match the tables' delta_cd")
    if not np.allclose(acl_json, p.yawed_flow_breaks_deg):
        raise ParamError("main_rotor.yawed_flow_breaks_deg", "does not match the tables")

    R = p.radius_ft * FT
    e = p.hinge_offset_ft * FT
    r0 = (p.hinge_offset_ft + p.spar_ft) / p.radius_ft
    if r0 >= 0.9:
        raise ParamError("main_rotor.spar_ft", "root cut-out leaves no blade")
    seg_r, seg_dr = _segments(p.n_segments, r0)
    # the twist table is read at r/R from the shaft (its abscissa runs to the tip, 1.0);
    # J-GenHel and the Penn State GenHel port read it at the hinge-relative (r - e)/R
    # (option ``twist_from_hinge``): 0.75 deg more pitch outboard, 3.5 % less collective
    r_tw = seg_r - e / R if p.twist_from_hinge else seg_r
    seg_twist = np.radians(
        np.interp(r_tw, np.asarray(tw["r_over_R"], float), np.asarray(tw["twist_deg"], float))
    )

    m_b = p.blade_weight_lb * LB
    s_b = p.s_beta_slug_ft * SLUG * FT
    i_b = p.i_beta_slug_ft2 * SLUG * FT * FT
    rho_bar = s_b / m_b
    var = i_b / m_b - rho_bar * rho_bar
    if var <= 0.0:
        raise ParamError("main_rotor.i_beta_slug_ft2", "inconsistent with S_beta and mass")
    sd = math.sqrt(var)
    rho1, rho2 = rho_bar - sd, rho_bar + sd
    if rho1 < 0.0 or rho2 > R - e:
        raise ParamError("main_rotor.i_beta_slug_ft2", "mass moments do not fit on the blade")

    geom = np.zeros(N_GEOM)
    geom[G_NB] = p.n_blades
    geom[G_R] = R
    geom[G_C] = p.chord_ft * FT
    geom[G_E] = e
    geom[G_MB] = m_b
    geom[G_SB] = s_b
    geom[G_IB] = i_b
    geom[G_RHO1] = rho1
    geom[G_RHO2] = rho2
    geom[G_M1] = 0.5 * m_b
    geom[G_M2] = 0.5 * m_b
    geom[G_DSP] = math.radians(p.swashplate_phase_deg)
    geom[G_TD3] = math.tan(math.radians(p.delta3_deg))
    geom[G_DCD] = p.delta_cd
    geom[G_ACL1 : G_ACL4 + 1] = p.yawed_flow_breaks_deg
    geom[G_AS0], geom[G_ASD] = as0, asd
    geom[G_MS0], geom[G_MSD] = ms0, msd
    geom[G_AF0], geom[G_AFD] = af0, afd
    geom[G_AMAX] = min(-alpha_s[0], alpha_s[-1])

    geom[G_DT_ON] = 1.0 if p.dynamic_twist else 0.0
    d2r_per_lbf = math.radians(1.0) / LBF
    geom[G_DT_K0] = p.dyn_twist_k0_deg_per_lb * d2r_per_lbf
    geom[G_DT_K1] = p.dyn_twist_k1_deg_per_lb_kt * d2r_per_lbf
    geom[G_DT_KMIN] = min(p.dyn_twist_k_limits_deg_per_lb) * d2r_per_lbf
    geom[G_DT_KMAX] = max(p.dyn_twist_k_limits_deg_per_lb) * d2r_per_lbf
    geom[G_DT_RHO0] = RHO0_KG_M3
    # mode shape over the span measured from the hinge, as [JGH] evaluates it
    a_m, b_m = p.dyn_twist_mode
    seg_dt_mode = a_m + b_m * np.sin(0.5 * math.pi * (seg_r - e / R))

    # tip loss: the share of each segment's span inboard of B R carries lift
    edges = np.sqrt(r0 * r0 + np.arange(p.n_segments + 1) * (1.0 - r0 * r0) / p.n_segments)
    seg_lift = np.clip((p.tip_loss - edges[:-1]) / np.diff(edges), 0.0, 1.0)

    packed = (geom, seg_r, seg_dr, seg_twist, seg_dt_mode, cl_s, cd_s, cl_f, cd_f, seg_lift)
    return RotorData(params=p, packed=packed)
