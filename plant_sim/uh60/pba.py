"""UH-60A pitch-bias actuator (PBA): a series actuator in the longitudinal control path.

Reference: Howlett, *UH-60A Black Hawk Engineering Simulation Program*, NASA CR-166309
(1981), Figure 5.1.4 "Black Hawk pitch bias actuator" and the text of pp. 5.5-2/5.5-3
(transcribed by the public repository ``jgaston93/eyas``, ``data/uh60a/genhel/
fig_5_1_4_pba.txt``). Percent of longitudinal stick travel, + = aft (the stick convention of
``controls``: lon 0 % = full forward), so the effective longitudinal input of the mixer is

    lon_eff = lon_pilot + PBA

Law (the gains and limits are ``[pba]`` of ``uh60.toml``):

    BATEMP = KTHBA limit(theta_deg, +-LMTHBA) + KQQBA limit(q_deg_s, +-LMQQBA)
             + KVXBA limit(Veq_kt + BIAS_VXBA, 0..LMVXBA) + BIAS_BA
    held by a zero-order hold of ZOH_BA;  PBA' = limit(GAIN_BA (held - PBA), +-RATE_BA);
    PBA = limit(integral, +-AUTH_BA)

theta is the pitch attitude (vertical gyro), q the body pitch rate, Veq the equivalent
airspeed (kt). In steady flight PBA = limit(BATEMP, +-AUTH_BA) (:func:`pba_steady_pct`);
the trim (``trim``) and the linearisation (``linearize``) use that steady law, the plant
(``plant_sim.plant.PlantCore``) and ``aar response`` the dynamic actuator
(:class:`PitchBiasActuator`): its position is held over each control period (10 ms) and
moved by the exact solution of the rate-limited first-order lag over the period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from link.params import spec

_R2D = 180.0 / math.pi
KT_M_S = 1852.0 / 3600.0


@dataclass(frozen=True)
class PBAParams:
    """``[pba]`` of ``uh60.toml`` (CR-166309 Fig. 5.1.4 names in the docs)."""

    enabled: bool = field(default=True, metadata=spec("", None, None, "PBA in the control path"))
    k_theta_pct_per_deg: float = field(
        default=-0.375, metadata=spec("%/deg", -5.0, 5.0, "KTHBA, pitch-attitude gain")
    )
    theta_limit_deg: float = field(
        default=20.0, metadata=spec("deg", 0.0, 90.0, "LMTHBA, attitude limit")
    )
    k_q_pct_per_deg_s: float = field(
        default=-0.13125, metadata=spec("%/(deg/s)", -5.0, 5.0, "KQQBA, pitch-rate gain")
    )
    q_limit_deg_s: float = field(
        default=34.5, metadata=spec("deg/s", 0.0, 200.0, "LMQQBA, pitch-rate limit")
    )
    k_v_pct_per_kt: float = field(
        default=0.0525, metadata=spec("%/kt", -1.0, 1.0, "KVXBA, airspeed gain")
    )
    v_bias_kt: float = field(
        default=-80.0, metadata=spec("kt", -300.0, 300.0, "BIAS_VXBA, added to Veq")
    )
    v_limit_kt: float = field(
        default=100.0, metadata=spec("kt", 0.0, 300.0, "LMVXBA, (Veq + bias) limited to 0..this")
    )
    bias_pct: float = field(default=-4.9, metadata=spec("%", -50.0, 50.0, "BIAS_BA"))
    hold_s: float = field(default=0.1, metadata=spec("s", 0.0, 1.0, "ZOH_BA, command hold"))
    gain_per_s: float = field(
        default=10.0, metadata=spec("1/s", 0.1, 1000.0, "GAIN_BA, actuator loop gain")
    )
    rate_pct_s: float = field(default=3.0, metadata=spec("%/s", 0.0, 100.0, "RATE_BA"))
    authority_pct: float = field(default=15.0, metadata=spec("%", 0.0, 50.0, "AUTH_BA"))


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def pba_command_pct(p: PBAParams, theta_rad: float, q_rad_s: float, veq_m_s: float) -> float:
    """BATEMP (% of longitudinal travel, + aft): the actuator's command before its hold."""
    th = _clip(theta_rad * _R2D, -p.theta_limit_deg, p.theta_limit_deg)
    q = _clip(q_rad_s * _R2D, -p.q_limit_deg_s, p.q_limit_deg_s)
    v = _clip(veq_m_s / KT_M_S + p.v_bias_kt, 0.0, p.v_limit_kt)
    return p.k_theta_pct_per_deg * th + p.k_q_pct_per_deg_s * q + p.k_v_pct_per_kt * v + p.bias_pct


def pba_steady_pct(p: PBAParams, theta_rad: float, q_rad_s: float, veq_m_s: float) -> float:
    """The actuator's steady position (%): BATEMP within the authority; 0 when disabled."""
    if not p.enabled:
        return 0.0
    a = p.authority_pct
    return _clip(pba_command_pct(p, theta_rad, q_rad_s, veq_m_s), -a, a)


def advance_pct(p: PBAParams, pba: float, cmd: float, dt_s: float) -> float:
    """Exact solution of PBA' = limit(GAIN (cmd - PBA), +-RATE) over ``dt_s`` with ``cmd``
    held: a rate-limited ramp while |cmd - PBA| > RATE/GAIN, then the exponential lag;
    the result within the authority."""
    e = cmd - pba
    band = p.rate_pct_s / p.gain_per_s
    t = dt_s
    if abs(e) > band:
        t_ramp = (abs(e) - band) / p.rate_pct_s if p.rate_pct_s > 0.0 else math.inf
        s = 1.0 if e > 0.0 else -1.0
        if t <= t_ramp:
            return _clip(pba + s * p.rate_pct_s * t, -p.authority_pct, p.authority_pct)
        t -= t_ramp
        e = s * band
    x = cmd - e * math.exp(-p.gain_per_s * t)
    return _clip(x, -p.authority_pct, p.authority_pct)


class PitchBiasActuator:
    """The dynamic PBA of a shell that owns time (the plant core, ``aar response``).

    ``reset(theta, q, veq)`` puts it at its steady position; ``step(dt_us, theta, q,
    veq)`` returns the position to add to the pilot's longitudinal stick over the next
    period of ``dt_us`` (held, like the stick) and moves it to the period's end, sampling
    the command whenever the hold's period has elapsed (time in integer microseconds)."""

    def __init__(self, params: PBAParams) -> None:
        self.params = params
        self.value_pct = 0.0
        self._cmd = 0.0
        self._t_us = 0
        self._next_us = 0

    @property
    def enabled(self) -> bool:
        return self.params.enabled

    def reset(self, theta_rad: float, q_rad_s: float, veq_m_s: float) -> None:
        self.value_pct = pba_steady_pct(self.params, theta_rad, q_rad_s, veq_m_s)
        self._cmd = self.value_pct
        self._t_us = 0
        self._next_us = 0

    def step(self, dt_us: int, theta_rad: float, q_rad_s: float, veq_m_s: float) -> float:
        """One period of ``dt_us`` from the state at its start: samples the command (if the
        hold is due), returns the position to apply over the period (the one at its start,
        held like the stick) and moves the actuator to the period's end."""
        p = self.params
        if not p.enabled:
            return 0.0
        if self._t_us >= self._next_us:
            self._cmd = pba_command_pct(p, theta_rad, q_rad_s, veq_m_s)
            hold_us = max(1, int(round(p.hold_s * 1e6)))
            self._next_us += hold_us * (1 + (self._t_us - self._next_us) // hold_us)
        applied = self.value_pct
        self.value_pct = advance_pct(p, self.value_pct, self._cmd, dt_us * 1e-6)
        self._t_us += dt_us
        return applied
