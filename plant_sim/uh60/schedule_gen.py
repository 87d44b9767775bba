"""Generate the FCS gain schedule (``fcs/data/schedule.json``) from trims and linearisations.

For each airspeed of ``SPEEDS_KT`` at ``ALT_M`` and ``WEIGHT_LB``: a level-flight trim
(:mod:`plant_sim.uh60.trim`), its linearisation and quasi-static reduction
(:mod:`plant_sim.uh60.linearize`), written in the format of :mod:`fcs.schedule`. The FCS loads
the file and never imports the plant; a test checks that the committed file is what this
produces. Trims are chained (each starts from the previous one) so the result does not
depend on initial guesses far from the solution. The trims are converged to TRIM_TOL (1e-9
scaled residual, against the 5e-4 of an interactive trim): a trim is only defined to its
tolerance, and a looser one would let a different BLAS or numpy (a fresh CI environment)
land the Newton iteration elsewhere inside it, so the file would not be reproducible.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from plant_sim.uh60 import states as S
from plant_sim.uh60.linearize import QS_STATES, STICKS, linearize
from plant_sim.uh60.model import UH60Model
from plant_sim.uh60.trim import trim

SPEEDS_KT = (0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 110.0, 120.0, 140.0)
ALT_M = 1000.0  # the refuelling altitude (docs/design.md)
WEIGHT_LB = 16000.0  # docs/uh60.md §2.1 nominal
TRIM_TOL = 1e-9  # scaled residual, ~40 Newton iterations (wall time: `time aar schedule --check`)


def _r(a: np.ndarray, digits: int = 10) -> list[float]:
    """Round to ``digits`` significant figures, so the file is stable across platforms'
    last-bit differences (the linearisation's own truncation error is far larger)."""
    return [float(f"{v:.{digits}g}") for v in np.asarray(a, dtype=float).ravel()]


def generate(
    speeds_kt: Sequence[float] = SPEEDS_KT, alt_m: float = ALT_M, weight_lb: float = WEIGHT_LB
) -> dict[str, Any]:
    model = UH60Model.load(weight_lb=weight_lb)
    points = []
    x_prev = u_prev = None
    for v in speeds_kt:
        tr = trim(model, float(v), alt_m, x0=x_prev, u0=u_prev, tol=TRIM_TOL, itmax=300)
        x_prev, u_prev = tr.x, tr.u
        lin = linearize(model, tr.x, tr.u, alt_m=alt_m)
        A = np.array(_r(lin.A_qs)).reshape(8, 8)
        B = np.array(_r(lin.B_qs)).reshape(8, 4)
        points.append(
            {
                "speed_kt": float(v),
                "x_trim": _r(tr.x[QS_STATES]),
                "u_trim_pct": _r(tr.u[STICKS]),
                "A": A.tolist(),
                "B": B.tolist(),
            }
        )
    return {
        "version": 1,
        "generated_by": "aar schedule",
        "alt_m": float(alt_m),
        "weight_lb": float(weight_lb),
        "states": [S.STATE_NAMES[i] for i in QS_STATES],
        "inputs": [S.INPUT_NAMES[i] for i in STICKS],
        "points": points,
    }
