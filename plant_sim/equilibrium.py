"""Static equilibrium of the hose-drogue and its linearisation (lowest modes).

References: docs/drogue.md §3.10 (march from the drogue to the tow point: the force a ball-jointed
link carries is minus the sum of the external forces below it, and the link is aligned with
it; iterate per link because its own drag depends on its direction), §9 (validation
targets).

The march gives the shape without bending; a Newton polish on the full dynamic model
(:func:`plant_sim.hose.hose_deriv`, rates zero) then makes every angle acceleration vanish,
bending included. Frame: the tanker-carried frame, NED axes, origin at the tow point, moving
with the (constant) tow-point velocity ``tow_v_N``; a constant-velocity, non-rotating frame,
so the hose state at rest there is a steady state of the inertial model.

``wind_fn(points_T (M, 3)) -> (M, 3)``: air velocity (NED, m/s, inertial) at points given in
the tanker-carried frame; ``None`` = still air.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numba import njit

from plant_sim import hose as hm
from plant_sim.wind.field import wind_at

if TYPE_CHECKING:
    from plant_sim.scenario import Scenario

WindFn = Callable[[np.ndarray], np.ndarray]


class PackedWind:
    """A ``wind_fn`` that is ``plant_sim.wind.wind_at`` of a packed air at time 0, the points
    shifted by ``p0_N`` (the tow point): ``(wp, grid, scratch)`` of ``pack_wind`` and the
    bow-wave helicopter state ``heli``. Being compiled, it lets :func:`static_equilibrium`
    build its Newton Jacobian in one compiled call (:func:`_jacobian_packed`)."""

    def __init__(
        self,
        p0_N: np.ndarray,
        heli: np.ndarray,
        wp: np.ndarray,
        grid: np.ndarray,
        scratch: np.ndarray,
    ) -> None:
        self.args = (np.ascontiguousarray(p0_N, dtype=float), heli, wp, grid, scratch)

    def __call__(self, pts: np.ndarray) -> np.ndarray:
        p0, heli, wp, grid, scratch = self.args
        out = np.zeros_like(pts)
        wind_at(np.ascontiguousarray(pts + p0), 0.0, out, heli, wp, grid, scratch)
        return out


@dataclass(frozen=True)
class Equilibrium:
    """xh: hose state at rest (4N+2); p_T_m: node positions from the tow point (N+1, 3), NED
    axes; tension_n: link tensions T_1..T_N (N); residual: max |angle acceleration| (rad/s^2)."""

    xh: np.ndarray
    p_T_m: np.ndarray
    tension_n: np.ndarray
    residual: float

    @property
    def drogue_T_m(self) -> np.ndarray:
        p: np.ndarray = self.p_T_m[-1]
        return p

    def link_elevation_deg(self) -> np.ndarray:
        """Angle of each link below the horizontal (deg), tow point first."""
        d = self.p_T_m[1:] - self.p_T_m[:-1]
        horiz = np.hypot(d[:, 0], d[:, 1])
        deg: np.ndarray = np.degrees(np.arctan2(d[:, 2], horiz))
        return deg


def node_masses(lengths: np.ndarray, hp: np.ndarray) -> np.ndarray:
    """Node masses m_1..m_N (kg), as hose_deriv computes them (index 0 unused = 0)."""
    n = len(lengths)
    m = np.zeros(n + 1)
    rho_h = hp[hm.HP_RHO_LIN]
    if hp[hm.HP_MASS_MODE] < 0.5:
        for i in range(1, n):
            m[i] = 0.5 * rho_h * (lengths[i - 1] + lengths[i])
        m[n] = 0.5 * rho_h * lengths[n - 1] + hp[hm.HP_DR_MASS]
    else:
        m[1:] = rho_h * lengths
        m[n] += hp[hm.HP_DR_MASS]
    return m


def _angles(e: np.ndarray) -> tuple[float, float]:
    ps = float(np.arcsin(np.clip(e[1], -1.0, 1.0)))
    th = float(np.arctan2(-e[2], e[0]))
    return th, ps


def _e(th: float, ps: float) -> np.ndarray:
    return np.array([np.cos(th) * np.cos(ps), np.sin(ps), -np.sin(th) * np.cos(ps)])


def _winds(p: np.ndarray, wind_fn: WindFn | None) -> tuple[np.ndarray, np.ndarray]:
    n = p.shape[0] - 1
    if wind_fn is None:
        return np.zeros((n, 3)), np.zeros(3)
    pts = np.vstack([0.5 * (p[:-1] + p[1:]), p[-1:]])
    w = np.asarray(wind_fn(pts), dtype=float)
    return np.ascontiguousarray(w[:n]), np.ascontiguousarray(w[n])


def _state(lengths: np.ndarray, th: np.ndarray, ps: np.ndarray) -> np.ndarray:
    n = len(lengths)
    xh = np.zeros(hm.n_state(n))
    xh[:n] = th
    xh[n : 2 * n] = ps
    xh[4 * n] = lengths[0]
    return xh


@njit(cache=True)
def _positions(lengths: np.ndarray, th: np.ndarray, ps: np.ndarray) -> np.ndarray:
    """Node positions from the tow point (0) along the links, p_(i+1) = p_i - l_i e(th_i,
    ps_i) (:func:`_e`). Compiled: the Newton iteration of :func:`static_equilibrium` calls it
    ~250 times per run (the same numbers as the array form, bit for bit)."""
    n = lengths.shape[0]
    p = np.zeros((n + 1, 3))
    for i in range(n):
        cp = np.cos(ps[i])
        e0 = np.cos(th[i]) * cp
        e1 = np.sin(ps[i])
        e2 = -np.sin(th[i]) * cp
        li = lengths[i]
        p[i + 1, 0] = p[i, 0] - li * e0
        p[i + 1, 1] = p[i, 1] - li * e1
        p[i + 1, 2] = p[i, 2] - li * e2
    return p


def march(
    lengths: np.ndarray,
    hp: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    wind_fn: WindFn | None = None,
    outer: int = 4,
    inner: int = 8,
    compiled: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """docs/drogue.md §3.10 march (no bending): returns link angles (th, ps). ``compiled``:
    each pass from the drogue to the tow point in :func:`_march_pass` (the same arithmetic in
    the same order as the Python loop below, which ``compiled=False`` runs: equal to the bit,
    ``tests/plant/test_equilibrium_compiled.py``, at a tenth of its cost)."""
    n = len(lengths)
    m = node_masses(lengths, hp)
    g = np.array([0.0, 0.0, hp[hm.HP_G]])
    tow_v_N = np.asarray(tow_v_N, dtype=float)
    # first guess: straight trailing, 30 deg down (only used to place the wind samples)
    th = np.full(n, np.radians(30.0))
    ps = np.zeros(n)
    xd = np.zeros(hm.n_state(n))
    diag = np.zeros(hm.n_diag(n))
    # one-link helper: the aero force of link i for unit vector e (steady: v_node = tow_v)
    lens1 = np.array([1.0])
    # drogue aero: use hose_deriv on a 1-link dummy with zero hose properties
    hp_dr = hp.copy()
    hp_dr[hm.HP_RHO_LIN] = 0.0
    hp_dr[hm.HP_D] = 0.0
    hp_dr[hm.HP_EI] = 0.0
    hp_dr[hm.HP_CB] = 0.0
    hp_dr[hm.HP_REEL_ON] = 0.0
    hp_dr[hm.HP_DR_MASS] = 1.0
    hp_dr[hm.HP_DR_AXMODE] = hp[hm.HP_DR_AXMODE]
    packed_dr = hm.pack(lens1, hp_dr)
    for _ in range(outer):
        p = _positions(lengths, th, ps)
        w_mid, w_dr = _winds(p, wind_fn)
        if compiled:
            th, ps = _march_pass(
                th, ps, lengths, m, g, rho, nu, tow_v_N, w_mid, w_dr, hp, inner,
                xd[:6], diag[: hm.n_diag(1)], packed_dr,
            )  # fmt: skip
            if wind_fn is None:
                break
            continue
        s = m[n] * g.copy()
        th_new = th.copy()
        ps_new = ps.copy()
        for i in range(n - 1, -1, -1):
            e = _e(th[i], ps[i])
            s_below = s.copy()
            if i == n - 1:
                # drogue force depends on the last link only through the normal-force axis
                for _k in range(inner):
                    f_dr = _drogue_force(e, tow_v_N, w_dr, rho, nu, hp_dr, lens1, xd, diag)
                    f_link = _link_force(e, lengths[i], w_mid[i] - tow_v_N, rho, nu, hp)
                    tot = s_below + f_dr + 0.5 * f_link
                    e = -tot / np.linalg.norm(tot)
                f_dr = _drogue_force(e, tow_v_N, w_dr, rho, nu, hp_dr, lens1, xd, diag)
                s_below = s_below + f_dr
            for _k in range(inner):
                f_link = _link_force(e, lengths[i], w_mid[i] - tow_v_N, rho, nu, hp)
                tot = s_below + 0.5 * f_link
                e = -tot / np.linalg.norm(tot)
            f_link = _link_force(e, lengths[i], w_mid[i] - tow_v_N, rho, nu, hp)
            th_new[i], ps_new[i] = _angles(e)
            # the sum carried by link i-1 adds the other half of link i, and node i-1's weight
            s = s_below + f_link + (m[i] * g if i > 0 else 0.0)
        th, ps = th_new, ps_new
        if wind_fn is None:
            break
    return th, ps


def _link_force(
    e: np.ndarray, l: float, v_rel: np.ndarray, rho: float, nu: float, hp: np.ndarray
) -> np.ndarray:
    vt = float(v_rel @ e)
    vn_vec = v_rel - vt * e
    vn = float(np.linalg.norm(vn_vec))
    d = hp[hm.HP_D]
    if hp[hm.HP_CN_MODE] > 0.5:
        vmag = float(np.linalg.norm(v_rel))
        cn = hm.cn_ro_kamman(vmag * d / nu)
        cf = hm.cf_ro_kamman(np.pi * 0.5 * d * vmag * vmag / (nu * max(vn, 1e-9)))
    else:
        cn, cf = hp[hm.HP_CN], hp[hm.HP_CF]
    f: np.ndarray = (
        0.5 * rho * d * l * cn * vn * vn_vec + 0.5 * rho * np.pi * d * l * cf * abs(vt) * vt * e
    )
    return f


def _drogue_force(
    e: np.ndarray,
    tow_v_N: np.ndarray,
    w_dr: np.ndarray,
    rho: float,
    nu: float,
    hp_dr: np.ndarray,
    lens1: np.ndarray,
    xd: np.ndarray,
    diag: np.ndarray,
) -> np.ndarray:
    """Drogue aerodynamic force for last-link direction e (steady), via hose_deriv itself."""
    th, ps = _angles(e)
    xh = np.array([th, ps, 0.0, 0.0, 1.0, 0.0])
    packed = hm.pack(lens1, hp_dr)
    hm.hose_deriv(
        xh,
        np.zeros(3),
        np.asarray(tow_v_N, float),
        np.zeros(3),
        np.zeros((1, 3)),
        np.asarray(w_dr, float),
        np.zeros(3),
        rho,
        nu,
        xd[:6],
        diag[: hm.n_diag(1)],
        *packed,
    )
    f: np.ndarray = diag[hm.DG_F_DR : hm.DG_F_DR + 3].copy()
    return f


@njit(cache=True)
def _e_nb(th: float, ps: float, e: np.ndarray) -> None:
    """:func:`_e` into ``e``."""
    cp = np.cos(ps)
    e[0] = np.cos(th) * cp
    e[1] = np.sin(ps)
    e[2] = -np.sin(th) * cp


@njit(cache=True)
def _angles_nb(e: np.ndarray) -> tuple[float, float]:
    """:func:`_angles`."""
    e1 = e[1]
    if e1 < -1.0:
        e1 = -1.0
    elif e1 > 1.0:
        e1 = 1.0
    return np.arctan2(-e[2], e[0]), np.arcsin(e1)


@njit(cache=True)
def _dot3(a: np.ndarray, b: np.ndarray) -> float:
    """``a @ b`` of 3-vectors as numpy's BLAS gives it here: summed in order, no FMA."""
    out: float = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return out


@njit(cache=True)
def _link_force_nb(
    e: np.ndarray, l: float, v_rel: np.ndarray, rho: float, nu: float, hp: np.ndarray,
    f: np.ndarray,
) -> None:  # fmt: skip
    """:func:`_link_force` into ``f``, operation for operation."""
    vt = _dot3(v_rel, e)
    vn_vec = np.empty(3)
    for i in range(3):
        vn_vec[i] = v_rel[i] - vt * e[i]
    vn = np.sqrt(_dot3(vn_vec, vn_vec))
    d = hp[hm.HP_D]
    if hp[hm.HP_CN_MODE] > 0.5:
        vmag = np.sqrt(_dot3(v_rel, v_rel))
        cn = hm.cn_ro_kamman(vmag * d / nu)
        cf = hm.cf_ro_kamman(np.pi * 0.5 * d * vmag * vmag / (nu * max(vn, 1e-9)))
    else:
        cn, cf = hp[hm.HP_CN], hp[hm.HP_CF]
    a = 0.5 * rho * d * l * cn * vn
    b = 0.5 * rho * np.pi * d * l * cf * abs(vt) * vt
    for i in range(3):
        f[i] = a * vn_vec[i] + b * e[i]


@njit(cache=True)
def _drogue_force_nb(
    e: np.ndarray,
    tow_v_N: np.ndarray,
    w_dr: np.ndarray,
    rho: float,
    nu: float,
    xd1: np.ndarray,
    dg1: np.ndarray,
    packed_dr: tuple[np.ndarray, ...],
    f_dr: np.ndarray,
) -> None:
    """:func:`_drogue_force` into ``f_dr`` (fresh zero inputs at every call, as there)."""
    t, p = _angles_nb(e)
    xh1 = np.array([t, p, 0.0, 0.0, 1.0, 0.0])
    hm.hose_deriv(
        xh1, np.zeros(3), tow_v_N, np.zeros(3), np.zeros((1, 3)), w_dr, np.zeros(3), rho, nu,
        xd1, dg1, *packed_dr,
    )  # fmt: skip
    for k in range(3):
        f_dr[k] = dg1[hm.DG_F_DR + k]


@njit(cache=True)
def _march_pass(
    th: np.ndarray,
    ps: np.ndarray,
    lengths: np.ndarray,
    m: np.ndarray,
    g: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    w_mid: np.ndarray,
    w_dr: np.ndarray,
    hp: np.ndarray,
    inner: int,
    xd1: np.ndarray,
    dg1: np.ndarray,
    packed_dr: tuple[np.ndarray, ...],
) -> tuple[np.ndarray, np.ndarray]:
    """One pass of :func:`march` from the drogue to the tow point (the Python loop there,
    compiled: the same operations in the same order). ``packed_dr``: the 1-link dummy of
    the drogue's aero force (``hm.pack``); ``xd1``, ``dg1``: its derivative and diagnostics
    buffers."""
    n = lengths.shape[0]
    th_new = th.copy()
    ps_new = ps.copy()
    s = m[n] * g
    e = np.empty(3)
    f_dr = np.empty(3)
    f_link = np.empty(3)
    tot = np.empty(3)
    v_rel = np.empty(3)
    for i in range(n - 1, -1, -1):
        _e_nb(th[i], ps[i], e)
        s_below = s.copy()
        for k in range(3):
            v_rel[k] = w_mid[i, k] - tow_v_N[k]
        if i == n - 1:
            for _k in range(inner):
                _drogue_force_nb(e, tow_v_N, w_dr, rho, nu, xd1, dg1, packed_dr, f_dr)
                _link_force_nb(e, lengths[i], v_rel, rho, nu, hp, f_link)
                for k in range(3):
                    tot[k] = s_below[k] + f_dr[k] + 0.5 * f_link[k]
                nrm = np.sqrt(_dot3(tot, tot))
                for k in range(3):
                    e[k] = -tot[k] / nrm
            _drogue_force_nb(e, tow_v_N, w_dr, rho, nu, xd1, dg1, packed_dr, f_dr)
            for k in range(3):
                s_below[k] = s_below[k] + f_dr[k]
        for _k in range(inner):
            _link_force_nb(e, lengths[i], v_rel, rho, nu, hp, f_link)
            for k in range(3):
                tot[k] = s_below[k] + 0.5 * f_link[k]
            nrm = np.sqrt(_dot3(tot, tot))
            for k in range(3):
                e[k] = -tot[k] / nrm
        _link_force_nb(e, lengths[i], v_rel, rho, nu, hp, f_link)
        th_new[i], ps_new[i] = _angles_nb(e)
        s = np.empty(3)
        for k in range(3):
            s[k] = s_below[k] + f_link[k] + (m[i] * g[k] if i > 0 else 0.0)
    return th_new, ps_new


def _residual(
    ang: np.ndarray,
    lengths: np.ndarray,
    hp: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    wind_fn: WindFn | None,
    packed: tuple[np.ndarray, ...],
    xd: np.ndarray,
    diag: np.ndarray,
) -> np.ndarray:
    n = len(lengths)
    xh = _state(lengths, ang[:n], ang[n:])
    p = _positions(lengths, ang[:n], ang[n:])
    w_mid, w_dr = _winds(p, wind_fn)
    hm.hose_deriv(
        xh,
        np.zeros(3),
        tow_v_N,
        np.zeros(3),
        w_mid,
        w_dr,
        np.zeros(3),
        rho,
        nu,
        xd,
        diag,
        *packed,
    )
    return np.concatenate([xd[2 * n : 3 * n], xd[3 * n : 4 * n]])


@njit(cache=True)
def _residual_packed(
    ang: np.ndarray,
    lengths: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    wind: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    packed: tuple[np.ndarray, ...],
    xd: np.ndarray,
    diag: np.ndarray,
) -> np.ndarray:
    """:func:`_residual` with a :class:`PackedWind` (its ``args``), compiled: the same
    operations in the same order (``_state``, ``_positions``, ``_winds``, ``hose_deriv``)."""
    n = lengths.shape[0]
    xh = np.zeros(4 * n + 2)
    xh[:n] = ang[:n]
    xh[n : 2 * n] = ang[n:]
    xh[4 * n] = lengths[0]
    p = _positions(lengths, ang[:n], ang[n:])
    p0, heli, wp, grid, scratch = wind
    pts = np.empty((n + 1, 3))
    for i in range(n):
        for k in range(3):
            pts[i, k] = 0.5 * (p[i, k] + p[i + 1, k]) + p0[k]
    for k in range(3):
        pts[n, k] = p[n, k] + p0[k]
    w = np.zeros((n + 1, 3))
    wind_at(pts, 0.0, w, heli, wp, grid, scratch)
    w_mid = w[:n].copy()
    w_dr = w[n].copy()
    hm.hose_deriv(
        xh, np.zeros(3), tow_v_N, np.zeros(3), w_mid, w_dr, np.zeros(3), rho, nu, xd, diag,
        *packed,
    )  # fmt: skip
    r = np.empty(2 * n)
    r[:n] = xd[2 * n : 3 * n]
    r[n:] = xd[3 * n : 4 * n]
    return r


@njit(cache=True)
def _jacobian_packed(
    ang: np.ndarray,
    h: float,
    lengths: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    wind: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    packed: tuple[np.ndarray, ...],
    xd: np.ndarray,
    diag: np.ndarray,
) -> np.ndarray:
    """The central-difference Jacobian of :func:`static_equilibrium`'s Newton step, on
    :func:`_residual_packed` (column by column, as the Python loop there)."""
    m = ang.shape[0]
    J = np.empty((m, m))
    for j in range(m):
        a1 = ang.copy()
        a1[j] += h
        a2 = ang.copy()
        a2[j] -= h
        r1 = _residual_packed(a1, lengths, rho, nu, tow_v_N, wind, packed, xd, diag)
        r2 = _residual_packed(a2, lengths, rho, nu, tow_v_N, wind, packed, xd, diag)
        for i in range(m):
            J[i, j] = (r1[i] - r2[i]) / (2 * h)
    return J


def static_equilibrium(
    lengths: np.ndarray,
    hp: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    wind_fn: WindFn | None = None,
    newton_iters: int = 12,
    tol: float = 1e-9,
    compiled: bool = True,
) -> Equilibrium:
    """Hose at rest in the tanker-carried frame: march (§3.10), then Newton on hose_deriv.
    ``compiled``: the march's passes compiled, and with a :class:`PackedWind` the Newton
    residuals and Jacobian too (:func:`_jacobian_packed`); the same numbers to the bit as
    ``compiled=False`` (``tests/plant/test_equilibrium_compiled.py``)."""
    lengths = np.ascontiguousarray(lengths, dtype=float)
    hp = hp.copy()
    hp[hm.HP_REEL_ON] = 0.0  # reel locked at equilibrium
    n = len(lengths)
    tow_v_N = np.ascontiguousarray(tow_v_N, dtype=float)
    th, ps = march(lengths, hp, rho, nu, tow_v_N, wind_fn, compiled=compiled)
    ang = np.concatenate([th, ps])
    packed = hm.pack(lengths, hp)
    xd = np.zeros(hm.n_state(n))
    diag = np.zeros(hm.n_diag(n))

    fast = isinstance(wind_fn, PackedWind) and compiled

    def res(a: np.ndarray) -> np.ndarray:
        if fast:
            assert isinstance(wind_fn, PackedWind)
            return _residual_packed(a, lengths, rho, nu, tow_v_N, wind_fn.args, packed, xd, diag)
        return _residual(a, lengths, hp, rho, nu, tow_v_N, wind_fn, packed, xd, diag)

    r = res(ang)
    for _ in range(newton_iters):
        if np.max(np.abs(r)) < tol:
            break
        h = 1e-7
        if fast:
            assert isinstance(wind_fn, PackedWind)
            J = _jacobian_packed(ang, h, lengths, rho, nu, tow_v_N, wind_fn.args, packed, xd, diag)
        else:
            J = np.empty((2 * n, 2 * n))
            for j in range(2 * n):
                a1 = ang.copy()
                a1[j] += h
                a2 = ang.copy()
                a2[j] -= h
                J[:, j] = (res(a1) - res(a2)) / (2 * h)
        step = np.linalg.lstsq(J, -r, rcond=None)[0]
        # damped step: never move a link by more than 0.2 rad at once
        sc = min(1.0, 0.2 / max(np.max(np.abs(step)), 1e-30))
        ang = ang + sc * step
        r = res(ang)
    xh = _state(lengths, ang[:n], ang[n:])
    res(ang)  # fills diag with the final tensions
    return Equilibrium(
        xh=xh,
        p_T_m=_positions(lengths, ang[:n], ang[n:]),
        tension_n=diag[hm.DG_T : hm.DG_T + n].copy(),
        residual=float(np.max(np.abs(r))),
    )


@dataclass(frozen=True)
class Modes:
    """Lowest modes of the linearised hose-drogue: natural frequency (rad/s), damping ratio,
    and the plane each one moves in ('lateral' if the azimuth angles dominate, else
    'vertical'); A is the full (4N x 4N) matrix of [th, psi, th', psi']."""

    omega_rad_s: np.ndarray
    damping: np.ndarray
    plane: tuple[str, ...]
    A: np.ndarray


def linearise(
    eq: Equilibrium,
    lengths: np.ndarray,
    hp: np.ndarray,
    rho: float,
    nu: float,
    tow_v_N: np.ndarray,
    wind_fn: WindFn | None = None,
    n_modes: int = 4,
) -> Modes:
    """Central finite differences of hose_deriv about ``eq`` (tow point at constant
    velocity, reel locked, air field frozen at the equilibrium positions)."""
    lengths = np.ascontiguousarray(lengths, dtype=float)
    hp = hp.copy()
    hp[hm.HP_REEL_ON] = 0.0
    n = len(lengths)
    tow_v_N = np.ascontiguousarray(tow_v_N, dtype=float)
    w_mid, w_dr = _winds(eq.p_T_m, wind_fn)
    packed = hm.pack(lengths, hp)
    xd = np.zeros(hm.n_state(n))
    diag = np.zeros(hm.n_diag(n))
    nx = 4 * n

    def f(x: np.ndarray) -> np.ndarray:
        xh = eq.xh.copy()
        xh[:nx] = x
        hm.hose_deriv(
            xh,
            np.zeros(3),
            tow_v_N,
            np.zeros(3),
            w_mid,
            w_dr,
            np.zeros(3),
            rho,
            nu,
            xd,
            diag,
            *packed,
        )
        return xd[:nx].copy()

    x0 = eq.xh[:nx].copy()
    A = np.empty((nx, nx))
    for j in range(nx):
        h = 1e-6
        xp = x0.copy()
        xp[j] += h
        xm = x0.copy()
        xm[j] -= h
        A[:, j] = (f(xp) - f(xm)) / (2 * h)
    lam, vec = np.linalg.eig(A)
    keep = lam.imag > 1e-6
    lam = lam[keep]
    vec = vec[:, keep]
    wn = np.abs(lam)
    order = np.argsort(wn)[:n_modes]
    zeta = -lam.real / np.abs(lam)
    planes = []
    for k in order:
        v = vec[:, k]
        e_th = float(np.sum(np.abs(v[:n]) ** 2))
        e_ps = float(np.sum(np.abs(v[n : 2 * n]) ** 2))
        planes.append("lateral" if e_ps > e_th else "vertical")
    return Modes(omega_rad_s=wn[order], damping=zeta[order], plane=tuple(planes), A=A)


@dataclass(frozen=True)
class ScenarioEquilibrium:
    """Equilibrium of a scenario in the tanker-carried frame plus its lowest modes.
    drogue_track_m: drogue from the tow point as [aft, right, down] of the ground track (m)."""

    eq: Equilibrium
    modes: Modes | None
    drogue_track_m: np.ndarray
    heading_rad: float
    wake: bool


def solve_scenario(
    scenario: Scenario, wake: bool | None = None, n_modes: int = 4
) -> ScenarioEquilibrium:
    """Static equilibrium and modes of ``scenario``'s hose-drogue in its steady air: the
    crosswind (the tanker crabs and holds its track) and, if ``wake`` (default: the
    scenario's switch), the tanker wake. Turbulence and bow wave are not steady: left out.
    ``n_modes = 0`` skips the linearisation (``modes`` is then None): a run's start needs
    only the shape."""
    import dataclasses

    from plant_sim import tanker as tk
    from plant_sim.wind import no_helicopter, pack_wind

    use_wake = scenario.wind.wake.enabled if wake is None else wake
    w = scenario.wind
    steady = dataclasses.replace(
        scenario,
        wind=dataclasses.replace(
            w,
            turbulence=dataclasses.replace(w.turbulence, enabled=False, sigma_m_s=None),
            wake=dataclasses.replace(w.wake, enabled=use_wake),
            bow_wave=dataclasses.replace(w.bow_wave, enabled=False),
        ),
    )
    rho, nu = steady.air()
    tp = tk.tanker_params(steady)
    wind = tk.steady_wind_N(steady)
    p0, v0, _a0 = tk.tow_point(0.0, tp, wind)
    psi, _vg = tk.heading_and_ground_speed(tp, wind)
    axis = np.array([np.cos(psi), np.sin(psi), 0.0])
    lengths = steady.hose.lengths()
    hp = steady.hose_hp(axis)
    wp, grid, sc = pack_wind(steady)
    wind_fn = PackedWind(np.asarray(p0, dtype=float), no_helicopter(), wp, grid, sc)
    eq = static_equilibrium(lengths, hp, rho, nu, v0, wind_fn)
    modes = linearise(eq, lengths, hp, rho, nu, v0, wind_fn, n_modes=n_modes) if n_modes else None
    chi = tp[tk.TP_TRACK]
    t_hat = np.array([np.cos(chi), np.sin(chi), 0.0])
    r_hat = np.array([-np.sin(chi), np.cos(chi), 0.0])
    d = eq.drogue_T_m
    track = np.array([-float(d @ t_hat), float(d @ r_hat), float(d[2])])
    return ScenarioEquilibrium(eq, modes, track, float(psi), bool(use_wake))
