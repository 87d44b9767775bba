"""Fixed-step RK4 for the UH-60 plant (docs/uh60.md §3.7: dt = 0.005 s, 200 Hz, default).

``uh60_rk4_steps(x, u, wind_N, dt, n_steps, rho, a_sound, *packed) -> x_new`` advances the
28-entry state ``n_steps`` steps in one numba call (inputs, wind, density and speed of
sound held for the call; a caller that wants altitude-varying density updates ``rho`` and
``a_sound`` from ``plant_sim.atmosphere.isa(-x[Z])`` between calls, i.e. per step when it
calls with ``n_steps = 1``; over 1 s of flight at 5 m/s climb the density changes by
0.05 %, far below anything else here).

Blade azimuth: ``x[27]`` is a state with d psi/dt = Omega, so the RK4 sub-steps evaluate the
rotor at consistent azimuths (psi + Omega dt/2 at the mid stages); it is wrapped to
[0, 2 pi) after each step.

Acceleration-dependent loads: each stage passes the previous stage's derivative as
``xdot_prev`` to ``model.uh60_deriv`` (k1 gets the last derivative of the previous step,
k2 gets k1, k3 k2, k4 k3). ``uh60_rk4_steps`` seeds the first step with one extra
evaluation at ``xdot_prev = f(x, 0)``; ``uh60_rk4_steps_xd`` carries the derivative in and
out (``xdot`` updated in place) for callers that step repeatedly.

The method's readable form, :func:`rk4_reference` (numpy, one step, any model), is the
reference the compiled loops are tested against bit for bit (this one, the tanker's in
``plant_sim.tanker`` and the whole plant's in ``plant_sim.plant``;
tests/plant/test_rk4.py): a shared compiled step would take the model as a function
argument, and numba cannot cache a function that does.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numba import njit

from plant_sim.borrow import borrowed, keep
from plant_sim.uh60.model import N_DIAG, uh60_deriv
from plant_sim.uh60.states import IAZ, N_X

DT_DEFAULT = 0.005
_TWO_PI = 2.0 * math.pi


def rk4_reference(
    f: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    t: float,
    x: np.ndarray,
    h: float,
    k1: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """One classical RK4 step of ``h`` from ``(t, x)``, given ``k1 = f(t, x, .)``:
    ``f(t, x, xdot_prev)`` is the model's derivative, each stage passing the previous
    stage's derivative as ``xdot_prev`` (a model without acceleration-dependent loads
    ignores it). Returns ``(x_new, k4)``. The form the compiled loops are tested against."""
    h2 = 0.5 * h
    k2 = f(t + h2, x + h2 * k1, k1)
    k3 = f(t + h2, x + h2 * k2, k2)
    k4 = f(t + h, x + h * k3, k3)
    return x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), k4


@njit(cache=True)
def uh60_rk4_steps_xd(
    x: np.ndarray,
    xdot: np.ndarray,
    u: np.ndarray,
    wind_N: np.ndarray,
    dt: float,
    n_steps: int,
    rho: float,
    a_sound: float,
    *packed: Any,
) -> np.ndarray:
    """RK4 ``n_steps`` from ``x``; ``xdot`` (28,) is the last derivative (in/out).
    Returns the new state (``x`` is not modified)."""
    n = x.shape[0]
    out = x.copy()
    work = np.empty((5, n))
    dg_own = np.empty(N_DIAG)
    # borrowed views (plant_sim.borrow): the caller holds the arguments, the local arrays are
    # kept to the end; no reference counts taken or dropped in the steps
    xdot, u, wind_N, packed = borrowed((xdot, u, wind_N, packed))
    xc, dg = borrowed((out, dg_own))
    xs, k1, k2, k3, k4 = borrowed((work[0], work[1], work[2], work[3], work[4]))
    h2 = 0.5 * dt
    for _ in range(n_steps):
        uh60_deriv(xc, u, wind_N, xdot, rho, a_sound, k1, dg, *packed)
        for i in range(n):
            xs[i] = xc[i] + h2 * k1[i]
        uh60_deriv(xs, u, wind_N, k1, rho, a_sound, k2, dg, *packed)
        for i in range(n):
            xs[i] = xc[i] + h2 * k2[i]
        uh60_deriv(xs, u, wind_N, k2, rho, a_sound, k3, dg, *packed)
        for i in range(n):
            xs[i] = xc[i] + dt * k3[i]
        uh60_deriv(xs, u, wind_N, k3, rho, a_sound, k4, dg, *packed)
        for i in range(n):
            xc[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            xdot[i] = k4[i]
        az = xc[IAZ] % _TWO_PI
        xc[IAZ] = az if az >= 0.0 else az + _TWO_PI
    keep(work)
    keep(dg_own)
    return out


@njit(cache=True)
def uh60_rk4_steps(
    x: np.ndarray,
    u: np.ndarray,
    wind_N: np.ndarray,
    dt: float,
    n_steps: int,
    rho: float,
    a_sound: float,
    *packed: Any,
) -> np.ndarray:
    """RK4 ``n_steps`` of ``dt`` from ``x`` (module docstring); returns the new state."""
    xd0 = np.zeros(N_X)
    xd = np.empty(N_X)
    dg = np.empty(N_DIAG)
    uh60_deriv(x, u, wind_N, xd0, rho, a_sound, xd, dg, *packed)
    return uh60_rk4_steps_xd(x, xd, u, wind_N, dt, n_steps, rho, a_sound, *packed)
