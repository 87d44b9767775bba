"""Level-flight trim of the UH-60 plant, 0-140 kt (docs/uh60.md §3.6, as J-GenHel ``trimmer.jl``
and ``trimInit.jl``).

Method: Newton iteration on the azimuth-averaged state derivative. The derivative is
averaged over NAZ = 10 azimuths of blade 1 per blade passage (2 pi / 4), taken over the
whole revolution (40 azimuths): with the differential-collective flap betad held, the
derivative is periodic in pi, not in pi/2 (a quarter-turn flips the sign of betad's
contribution at every azimuth), so J-GenHel's one-passage average would leave its share
(about 0.01 m/s^2 in du/dt at 100 kt) in the residual. The
Jacobian of the averaged derivative is built by central differences (perturbation 0.01 x
the per-variable scale, 1 % for the sticks), and the step is -0.5 pinv(J) err, a full
Newton step -pinv(J) err once the scaled residual is below FULL_STEP_RES = 0.05. The
Jacobian is not rebuilt every iteration (it costs 2 x 26 averaged derivatives, the step one):
after each step it takes Broyden's rank-one update, and it is rebuilt at the current point
only when a step fails to cut the residual to STALL = 0.8 of its value (that step is then
retried with the new Jacobian). ``jacobian0`` seeds it (a nearby trim's ``jacobian``: the
formation trims of ``plant_sim.plant`` start from the still-air trim's). Only the path
changes, not the converged point: the same residual test ends the iteration. Converged
when max |err_i| / scale_i < 5e-4 (at most 80 iterations).

Trim variables: u, v, w, p, q, r, theta and (above 60 kt) psi or (below 60 kt) phi; the 8
flap MBC states and rates, the 3 Pitt-Peters states, the tail-rotor inflow, the fuel-flow
and engine-torque states; lat, lon, col, ped. Fixed: throttle 100 %, rotor speed at the
governor reference (the isochronous governor puts it there), position, and phi = 0 (above
60 kt) or psi = 0, the heading along the path (below 60 kt), as J-GenHel does: zero bank
with free sideslip at and above 60 kt; at lower speeds heading along the flight path
(north) with the bank free (so the sideslip is zero and the hover bank is what the tail
rotor's side force asks for).

Targets: du..dr = 0, dphi = dtheta = dpsi = 0, dX/dt = V (north), dY/dt = dZ/dt = 0, all
rotor, inflow and tail-rotor derivatives 0, dOmega/dt = 0 and dQ_e/dt = 0. The derivative
passed as ``xdot_prev`` (acceleration-dependent rotor loads) is the target derivative,
i.e. zero accelerations. No wind; speed_kt is the true airspeed (equal to the equivalent
airspeed at sea level, where TM-85890's table applies).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from plant_sim.atmosphere import isa
from plant_sim.uh60 import states as S
from plant_sim.uh60.airframe_data import AF_P, KT, RHO_SL, p_index
from plant_sim.uh60.model import (
    D_POWER,
    D_STAB,
    D_THETA0,
    D_THETA1C,
    D_THETA1S,
    D_THETA_TR,
    D_THETA_TR_EFF,
    DIAG_NAMES,
    N_DIAG,
    UH60Model,
    uh60_deriv,
)

NAZ = 10
TOL = 5e-4
ITMAX = 80
RELAX = 0.5
FULL_STEP_RES = 0.05  # scaled residual below which Newton takes full steps
STALL = 0.8  # a step must cut the residual to this fraction, or the Jacobian is rebuilt
FT = 0.3048
D2R = math.pi / 180.0


class TrimError(RuntimeError):
    """Trim did not converge; ``residual`` is the scaled error reached."""

    def __init__(self, message: str, residual: float, iterations: int) -> None:
        super().__init__(message)
        self.residual = residual
        self.iterations = iterations


@njit(cache=True)
def uh60_deriv_avg(
    x: np.ndarray,
    u: np.ndarray,
    wind_N: np.ndarray,
    xdot_prev: np.ndarray,
    rho: float,
    a_sound: float,
    naz: int,
    xd_out: np.ndarray,
    dg_out: np.ndarray,
    *packed: tuple[np.ndarray, ...],
) -> None:
    """Average of ``uh60_deriv`` over ``naz`` azimuths of blade 1 per blade passage, over
    the whole revolution (psi = k pi / (2 naz), k < 4 naz); ``x[27]`` is ignored."""
    n = x.shape[0]
    xa = x.copy()
    xd = np.empty(n)
    dg = np.empty(dg_out.shape[0])
    for i in range(n):
        xd_out[i] = 0.0
    for i in range(dg_out.shape[0]):
        dg_out[i] = 0.0
    nk = 4 * naz
    for k in range(nk):
        xa[S.IAZ] = k * (0.5 * math.pi) / naz
        uh60_deriv(xa, u, wind_N, xdot_prev, rho, a_sound, xd, dg, *packed)
        for i in range(n):
            xd_out[i] += xd[i] / nk
        for i in range(dg.shape[0]):
            dg_out[i] += dg[i] / nk


@njit(cache=True)
def _avg_batch(
    X: np.ndarray,
    U: np.ndarray,
    wind_N: np.ndarray,
    xdot_prev: np.ndarray,
    rho: float,
    a_sound: float,
    naz: int,
    XD: np.ndarray,
    *packed: tuple[np.ndarray, ...],
) -> None:
    dg = np.empty(N_DIAG)
    xd = np.empty(X.shape[1])
    for j in range(X.shape[0]):
        uh60_deriv_avg(X[j], U[j], wind_N, xdot_prev, rho, a_sound, naz, xd, dg, *packed)
        XD[j, :] = xd


@dataclass(frozen=True)
class TrimResult:
    """A level-flight trim (SI state; the ``aar trim`` JSON fields in their units)."""

    speed_kt: float
    alt_m: float
    weight_lb: float
    x: np.ndarray = field(repr=False)  # (28,) state
    u: np.ndarray  # (5,) percent: lat, lon, col, ped, throttle
    pitch_deg: float
    roll_deg: float
    sideslip_deg: float
    heading_deg: float
    controls_pct: dict[str, float]
    blade_deg: dict[str, float]
    flap_deg: dict[str, float]
    inflow: dict[str, float]
    power_kw: float
    rotor_speed_rad_s: float
    residual: float
    iterations: int
    stabilator_deg: float
    tail_pitch_eff_deg: float
    diag: dict[str, float] = field(repr=False)
    jacobian: np.ndarray | None = field(default=None, repr=False, compare=False)
    pba_pct: float = 0.0  # pitch-bias actuator, % of longitudinal travel (+ aft); 0 if off
    fs_cg_in: float = 358.0  # CG station of the trim

    @property
    def u_eff(self) -> np.ndarray:
        """The sticks the airframe sees (5,): the pilot's ``u`` plus the pitch-bias
        actuator's position on the longitudinal input."""
        u = self.u.copy()
        u[S.ULON] += self.pba_pct
        return u

    def to_json(self) -> dict[str, object]:
        """The keys ``aar trim --json`` prints, in order."""
        return {
            "speed_kt": self.speed_kt,
            "alt_m": self.alt_m,
            "pitch_deg": self.pitch_deg,
            "roll_deg": self.roll_deg,
            "sideslip_deg": self.sideslip_deg,
            "controls_pct": self.controls_pct,
            "blade_deg": self.blade_deg,
            "flap_deg": self.flap_deg,
            "inflow": self.inflow,
            "power_kw": self.power_kw,
            "rotor_speed_rad_s": self.rotor_speed_rad_s,
            "residual": self.residual,
            "pba_pct": self.pba_pct,
            "weight_lb": self.weight_lb,
            "cg_fs_in": self.fs_cg_in,
        }


def pba_lon_pct(
    model: UH60Model,
    x: np.ndarray,
    wind_N: np.ndarray | None,
    rho: float,
    *,
    q: float | None = None,
) -> float:
    """Steady pitch-bias actuator position (% of longitudinal travel, + aft) at state ``x``:
    pitch attitude, pitch rate (``q`` overrides it) and the equivalent airspeed of the
    fuselage's air-relative velocity, as ``model.uh60_deriv`` forms it (D_VEQ)."""
    from plant_sim.uh60.pba import pba_steady_pct

    vb = x[S.IU : S.IW + 1]
    if wind_N is not None:
        sf, cf = math.sin(x[S.IPHI]), math.cos(x[S.IPHI])
        st, ct = math.sin(x[S.ITHETA]), math.cos(x[S.ITHETA])
        sp, cp = math.sin(x[S.IPSI]), math.cos(x[S.IPSI])
        c = np.array(
            [
                [ct * cp, sf * st * cp - cf * sp, cf * st * cp + sf * sp],
                [ct * sp, sf * st * sp + cf * cp, cf * st * sp - sf * cp],
                [-st, sf * ct, cf * ct],
            ]
        )
        vb = vb - c.T @ np.asarray(wind_N)[S.WIND_FUS]
    veq = float(np.linalg.norm(vb)) * math.sqrt(rho / RHO_SL)
    qq = float(x[S.IQ]) if q is None else q
    return pba_steady_pct(model.pba, float(x[S.ITHETA]), qq, veq)


def state_scales(model: UH60Model) -> np.ndarray:
    """Per-state scales (J-GenHel XSCALE in SI): 1 ft/s, 1 deg, 1 ft, 1 deg of flap,
    0.2/(Omega R) of inflow; engine 0.01 rad/s, 1e-3 kg/s, 100 N m."""
    sc = np.ones(S.N_X)
    sc[0:3] = FT
    sc[3:9] = D2R
    sc[9:12] = FT
    sc[12:20] = D2R
    R = model.rotor.radius_m
    om = model.omega_ref
    sc[20:23] = 0.2 / (om * R)
    P = model.packed[0][AF_P]
    sc[S.ILTR] = 0.2 / (P[p_index("TR_OMEGA")] * P[p_index("TR_R")])
    sc[S.IOMEGA] = 0.01
    sc[S.IFUEL] = 1e-3
    sc[S.IQENG] = 100.0
    sc[S.IAZ] = D2R
    return sc


def initial_guess(model: UH60Model, speed_kt: float, alt_m: float) -> tuple[np.ndarray, np.ndarray]:
    x = np.zeros(S.N_X)
    V = speed_kt * KT
    x[S.IU] = V
    x[S.IZ] = -alt_m
    x[S.IB0] = 0.06
    x[S.IL0] = 0.05
    x[S.ILTR] = 0.05
    x[S.IOMEGA] = model.omega_ref
    q_e = 1.0e6 / model.omega_ref
    P = model.packed[0][AF_P]
    x[S.IQENG] = q_e
    x[S.IFUEL] = q_e * model.omega_ref / P[p_index("EN_KE")]
    u = np.array([50.0, 50.0, 50.0, 50.0, 100.0])
    return x, u


def trim(
    model: UH60Model,
    speed_kt: float,
    alt_m: float = 0.0,
    x0: np.ndarray | None = None,
    u0: np.ndarray | None = None,
    itmax: int = ITMAX,
    tol: float = TOL,
    wind_N: np.ndarray | None = None,
    v_ground_N: np.ndarray | None = None,
    jacobian0: np.ndarray | None = None,
    pba: bool | None = None,
) -> TrimResult:
    """Trim in level flight at ``speed_kt`` (true airspeed, heading north, no wind).
    Raises :class:`TrimError` (with the residual reached) if it does not converge.

    Formation trim: with ``wind_N`` ((3, 3), the air velocity NED at the hub, fuselage and
    tail, ``states.WIND_*``) and ``v_ground_N`` (3,), the targets are the ground velocity
    instead of V north, in that air (held fixed during the iteration; the caller re-samples
    the field at the new attitude and trims again if it wants the points to follow);
    ``speed_kt`` then only seeds the initial guess. Bank stays fixed at 0 (>= 60 kt) with
    the heading free, so the helicopter crabs into a crosswind and sideslips as the local
    flow (e.g. a tanker wake) asks.

    ``jacobian0`` ((26, 26), optional): a starting Jacobian of the scaled residual with
    respect to the trim variables, e.g. ``TrimResult.jacobian`` of a nearby trim (module
    doc); the result carries the Jacobian the iteration ended with.

    ``pba`` (default: the model's ``[pba] enabled``): the pitch-bias actuator at its steady
    position acts in the control path (:func:`pba_lon_pct`), so ``u`` and ``controls_pct``
    are the pilot's sticks and ``pba_pct`` the actuator's share of the longitudinal input."""
    rho, _, _, a_sound, _ = isa(alt_m)
    x, u = initial_guess(model, speed_kt, alt_m)
    if x0 is not None:
        x = np.array(x0, dtype=np.float64)
        x[S.IOMEGA] = model.omega_ref
        x[S.IZ] = -alt_m
    if u0 is not None:
        u = np.array(u0, dtype=np.float64)
    u[S.UTHR] = 100.0
    V = speed_kt * KT
    high = speed_kt >= 60.0
    free_att = S.IPSI if high else S.IPHI
    if high:
        x[S.IPHI] = 0.0
    else:
        x[S.IPSI] = 0.0
    xvars = [S.IU, S.IV, S.IW, S.IP, S.IQ, S.IR, free_att, S.ITHETA]
    xvars += list(range(S.IB0, S.IL1C + 1)) + [S.ILTR, S.IFUEL, S.IQENG]
    uvars = [S.ULAT, S.ULON, S.UCOL, S.UPED]
    targets = list(range(0, 12)) + list(range(S.IB0, S.IL1C + 1))
    targets += [S.ILTR, S.IOMEGA, S.IQENG]
    tdes = np.zeros(S.N_X)
    tdes[S.IX] = V
    if v_ground_N is not None:
        tdes[S.IX : S.IZ + 1] = np.asarray(v_ground_N, dtype=float)
    sc = state_scales(model)
    zscale = np.concatenate([sc[xvars], np.ones(len(uvars))])
    tscale = sc[targets]
    nz = len(zscale)
    wind = np.zeros((3, 3)) if wind_N is None else np.ascontiguousarray(wind_N, np.float64)
    xp = np.zeros(S.N_X)
    pk = model.packed

    def pack_z(x: np.ndarray, u: np.ndarray) -> np.ndarray:
        return np.concatenate([x[xvars], u[uvars]])

    def unpack(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xx = x.copy()
        uu = u.copy()
        xx[xvars] = z[: len(xvars)]
        uu[uvars] = z[len(xvars) :]
        return xx, uu

    pba_on = model.pba.enabled if pba is None else bool(pba)

    def evaluate(zs: np.ndarray) -> np.ndarray:
        X = np.empty((zs.shape[0], S.N_X))
        U = np.empty((zs.shape[0], S.N_U))
        for j in range(zs.shape[0]):
            X[j], U[j] = unpack(zs[j])
            if pba_on:
                U[j, S.ULON] += pba_lon_pct(model, X[j], wind, rho)
        XD = np.empty_like(X)
        _avg_batch(X, U, wind, xp, rho, a_sound, NAZ, XD, *pk)
        res: np.ndarray = (XD[:, targets] - tdes[targets]) / tscale
        return res

    pert = 0.01 * zscale
    pert[len(xvars) :] = 1.0

    def jacobian(z: np.ndarray) -> np.ndarray:
        zs = np.empty((2 * nz, nz))
        for j in range(nz):
            zs[2 * j] = z
            zs[2 * j, j] += pert[j]
            zs[2 * j + 1] = z
            zs[2 * j + 1, j] -= pert[j]
        ev = evaluate(zs)
        jac: np.ndarray = ((ev[0::2] - ev[1::2]) / (2.0 * pert[:, None])).T  # (n_targets, nz)
        return jac

    z = pack_z(x, u)
    J = None if jacobian0 is None else np.array(jacobian0, dtype=np.float64)
    if J is not None and J.shape != (len(targets), nz):
        J = None
    fresh = False  # J is a finite-difference Jacobian at the current z
    it = 0
    e = evaluate(z[None, :])[0]
    res = float(np.max(np.abs(e)))
    while it < itmax and np.isfinite(res) and not (res < tol):
        if J is None:
            J = jacobian(z)
            fresh = True
        relax = 1.0 if res < FULL_STEP_RES else RELAX
        dz = -relax * (np.linalg.pinv(J) @ e)
        z_new = z + dz
        e_new = evaluate(z_new[None, :])[0]
        res_new = float(np.max(np.abs(e_new)))
        it += 1
        if not (res_new <= STALL * res):
            # no progress: a reused (chord / Broyden) Jacobian is rebuilt at z and the step
            # retried; a fresh one retries a full step relaxed, then steps regardless (as
            # the plain relaxed Newton iteration does)
            if not fresh:
                J = None
                continue
            if relax == 1.0:
                dz = -RELAX * (np.linalg.pinv(J) @ e)
                z_new = z + dz
                e_new = evaluate(z_new[None, :])[0]
                res_new = float(np.max(np.abs(e_new)))
        # Broyden's rank-one update along the step taken
        dz2 = float(dz @ dz)
        if dz2 > 0.0 and np.all(np.isfinite(e_new)):
            J = J + np.outer(e_new - e - J @ dz, dz) / dz2
        fresh = False
        z, e, res = z_new, e_new, res_new
    if not (res < tol):
        raise TrimError(
            f"trim at {speed_kt:g} kt did not converge: scaled residual {res:.3g} after {it} "
            f"iterations (tolerance {tol:g})",
            residual=res,
            iterations=it,
        )
    x, u = unpack(z)
    x[S.IAZ] = 0.0
    xd = np.zeros(S.N_X)
    dg = np.zeros(N_DIAG)
    pba_pct = pba_lon_pct(model, x, wind, rho) if pba_on else 0.0
    u_eff = u.copy()
    u_eff[S.ULON] += pba_pct
    uh60_deriv_avg(x, u_eff, wind, xp, rho, a_sound, NAZ, xd, dg, *pk)
    vair = math.sqrt(x[S.IU] ** 2 + x[S.IV] ** 2 + x[S.IW] ** 2)
    beta = math.asin(x[S.IV] / vair) if vair > 1e-6 else 0.0
    return TrimResult(
        speed_kt=float(speed_kt),
        alt_m=float(alt_m),
        weight_lb=model.airframe.params.mass.weight_lb,
        x=x,
        u=u,
        pitch_deg=math.degrees(x[S.ITHETA]),
        roll_deg=math.degrees(x[S.IPHI]),
        sideslip_deg=math.degrees(beta),
        heading_deg=math.degrees(x[S.IPSI]),
        controls_pct={"lat": u[0], "lon": u[1], "col": u[2], "ped": u[3]},
        blade_deg={
            "theta0": math.degrees(dg[D_THETA0]),
            "theta1c": math.degrees(dg[D_THETA1C]),
            "theta1s": math.degrees(dg[D_THETA1S]),
            "tail": math.degrees(dg[D_THETA_TR]),
        },
        flap_deg={
            "beta0": math.degrees(x[S.IB0]),
            "beta1c": math.degrees(x[S.IB1C]),
            "beta1s": math.degrees(x[S.IB1S]),
            "betad": math.degrees(x[S.IBD]),
        },
        inflow={
            "lambda0": x[S.IL0],
            "lambda1s": x[S.IL1S],
            "lambda1c": x[S.IL1C],
            "tail": x[S.ILTR],
        },
        power_kw=dg[D_POWER] / 1000.0,
        rotor_speed_rad_s=x[S.IOMEGA],
        residual=res,
        iterations=it,
        stabilator_deg=math.degrees(dg[D_STAB]),
        tail_pitch_eff_deg=math.degrees(dg[D_THETA_TR_EFF]),
        diag={n: float(v) for n, v in zip(DIAG_NAMES, dg, strict=True)},
        jacobian=None if J is None else J.copy(),
        pba_pct=float(pba_pct),
        fs_cg_in=float(model.airframe.station_cg_in[0]),
    )
