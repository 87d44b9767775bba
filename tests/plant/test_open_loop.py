"""Open-loop response of the unaugmented UH-60 (docs/uh60.md §4.4): a lateral doublet from the
100 kt trim excites motion that does not die out but grows, as it does on the bare airframe
(no SAS): the roll subsidence damps the doublet within a couple of seconds, then the
unstable long-period mode (phugoid, coupled through the sideslip and pitch-roll cross
coupling) takes the attitude away from trim. Cross-check against our own linearisation:
``aar linearize --speed-kt 100`` has a lightly unstable oscillatory pair near 0.2-0.3 rad/s
(docs/uh60.md §4.5: no published UH-60 eigenvalue table to compare with). The pitch-bias
actuator (part of the augmentation, ``plant_sim.uh60.pba``) is switched off here: its
attitude feedback damps the long-period mode (docs/validation.md)."""

from __future__ import annotations

import numpy as np
import pytest

from plant_sim.atmosphere import isa
from plant_sim.integrator import uh60_rk4_steps_xd
from plant_sim.uh60 import states as S
from plant_sim.uh60.linearize import linearize
from plant_sim.uh60.model import UH60Model
from plant_sim.uh60.trim import trim


@pytest.fixture(scope="module")
def trimmed():
    m = UH60Model.load(pba=False)  # the bare airframe (module docstring)
    return m, trim(m, 100.0, 0.0)


def test_lateral_doublet_diverges(trimmed):
    m, tr = trimmed
    rho, _, _, a, _ = isa(0.0)
    x = tr.x.copy()
    xd = np.zeros(S.N_X)
    wind = np.zeros((3, 3))
    dt = 0.005
    dev = []
    for k in range(int(40.0 / dt)):
        t = k * dt
        u = tr.u.copy()
        if 1.0 <= t < 2.0:
            u[S.ULAT] += 5.0
        elif 2.0 <= t < 3.0:
            u[S.ULAT] -= 5.0
        x = uh60_rk4_steps_xd(x, xd, u, wind, dt, 1, rho, a, *m.packed)
        att = np.degrees(np.abs(x[[S.IPHI, S.ITHETA]] - tr.x[[S.IPHI, S.ITHETA]]))
        dev.append((t, float(att.max())))
    d = np.array(dev)
    early = d[(d[:, 0] > 5.0) & (d[:, 0] < 10.0), 1].max()  # after the roll subsidence
    late = d[(d[:, 0] > 30.0), 1].max()
    # measured: 2.30 deg at 5-10 s, 3.31 deg after 30 s (x 1.44). Before the validation changes
    # (docs/validation.md) it grew to > 10 deg (factor 2 asked); the main-rotor tip loss, root
    # cut-out and elastic twist of GenHel (docs/validation.md) leave the long-period pair at 0.008
    # +- 0.207j /s (time to double ~90 s), so over 40 s the growth is slow: 1.2 still fails a
    # damped (stable) airframe
    assert late > 1.2 * early
    assert np.all(np.isfinite(x))


def test_linearisation_has_the_unstable_long_period_mode(trimmed):
    m, tr = trimmed
    lin = linearize(m, tr.x, tr.u, alt_m=0.0)
    ev = lin.eigenvalues
    slow_unstable = ev[(ev.real > 0.0) & (np.abs(ev) < 1.0) & (np.abs(ev.imag) > 0.05)]
    assert slow_unstable.size >= 1  # the oscillatory divergence the doublet shows
    # everything fast (rotor, inflow, engine) is stable
    assert np.all(ev[np.abs(ev) > 5.0].real < 0.0)
