"""The FCS's gate on drogue telemetry: every sample is checked against the FCS's own time
and its own prediction of the drogue before the control laws see it.

A sample is

- ``STALE`` when it is not newer than the last accepted one (a re-publication, or a sample
  overtaken on the way): ignored, not a rejection;
- ``CONFLICT`` when it has the reference's time stamp but another position: two sources
  publish the drogue (a forger relaying the tanker's feed, or one that came first), and the
  gate cannot tell which is the tanker; a rejection, and ``persist_n`` references in a row
  each contradicted this way are a persistent disagreement too (if the forger's samples came
  first they are the reference: the probe must not follow them);
- ``EARLY`` when it is stamped more than ``ahead_tol_us`` but at most ``defer_us`` ahead of
  the own-ship state: the own-ship state is late (a delayed HIL link, a burst of samples
  after a stall), not the sample; it is neither taken nor a rejection, and the shell offers
  it again at the next step;
- ``FUTURE`` when it is stamped more than ``defer_us`` ahead of the own-ship state it
  would be used with (the tanker publishes the sample of time t for the step of time t, so
  only a bad clock or a forger gets ahead). A rejected sample never moves the reference: one
  future stamp used to hide every real sample behind it (~1,670 of them, the attack of
  tests/fcs/test_drogue_gate.py);
- ``JUMP`` when its position is farther from the prediction than the hose can move it: the
  last accepted sample extrapolated at constant acceleration over the time between them,
  with a gate of ``pos_tol_m + 0.5 * accel_max_m_s2 * dt^2`` (a sample 2 m off the true
  drogue fails it at once);
- ``ACCEPT`` otherwise; it becomes the reference.

``persist_n`` rejections (FUTURE, JUMP or CONFLICT) in a row without an accepted sample in
between, or ``persist_n`` contradicted references in a row, are a persistent disagreement:
:attr:`GateResult.breakaway` is set, and the shell asks the
core for a BREAKAWAY (the same request the ground station can make).

Numbers (``GateParams`` defaults): the drogue of the scenario moves by ~0.01-0.1 m between
50 Hz samples with accelerations of a few m/s^2 in gusts and the bow wave
(reference docs/drogue.md §5; the plant's own drogue accelerations in the paper scenario stay
below 5 m/s^2); ``accel_max_m_s2 = 30`` and ``pos_tol_m = 0.25`` leave a factor > 5 on
that, so no real sample is rejected (tests/fcs/test_drogue_gate.py replays the plant's
samples), while a 2 m jump is rejected at any gap up to 0.3 s.

Pure: :func:`check` is a function of (state, sample, own time, params); the shell owns the
state (``DrogueGate`` wraps it with counters).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from link.messages import DrogueState


class GateVerdict(enum.IntEnum):
    ACCEPT = 0
    STALE = 1
    FUTURE = 2
    JUMP = 3
    CONFLICT = 4
    EARLY = 5


@dataclass(frozen=True)
class GateParams:
    """Thresholds of the gate (module doc)."""

    ahead_tol_us: int = 0  # a sample may be at most this much newer than the own-ship state
    defer_us: int = 500_000  # up to this much newer: EARLY (offered again), beyond: FUTURE
    pos_tol_m: float = 0.25  # innovation gate at zero gap (m)
    accel_max_m_s2: float = 30.0  # the largest unmodelled drogue acceleration (m/s^2)
    persist_n: int = 5  # rejections in a row = persistent disagreement (0.1 s at 50 Hz)
    same_tol_m: float = 1e-6  # a re-publication is bit-identical; beyond this: CONFLICT


@dataclass(frozen=True)
class GateState:
    """The reference (last accepted sample) and the current run of rejections."""

    ref: DrogueState | None = None
    rejects_in_row: int = 0
    ref_conflicted: bool = False  # a CONFLICT was seen against the current reference
    conflicted_refs_in_row: int = 0  # references in a row that were contradicted


@dataclass(frozen=True)
class GateResult:
    verdict: GateVerdict
    state: GateState
    innovation_m: float  # |p - prediction| (0 without a reference)
    breakaway: bool  # persistent disagreement: persist_n rejections in a row


def predict(ref: DrogueState, t_us: int) -> tuple[float, float, float]:
    """``ref`` extrapolated at constant acceleration to ``t_us`` (NED, m)."""
    dt = (t_us - ref.time_us) * 1e-6
    p, v, a = ref.p_N_m, ref.v_N_m_s, ref.a_N_m_s2
    return (
        p[0] + v[0] * dt + 0.5 * a[0] * dt * dt,
        p[1] + v[1] * dt + 0.5 * a[1] * dt * dt,
        p[2] + v[2] * dt + 0.5 * a[2] * dt * dt,
    )


def check(st: GateState, s: DrogueState, own_time_us: int, prm: GateParams) -> GateResult:
    """Judge sample ``s`` for use with the own-ship state of ``own_time_us`` (module doc)."""
    ref = st.ref
    if ref is not None and s.time_us == ref.time_us:
        d = math.dist(ref.p_N_m, s.p_N_m)
        if d <= prm.same_tol_m:
            return GateResult(GateVerdict.STALE, st, 0.0, False)
        n = st.conflicted_refs_in_row + (0 if st.ref_conflicted else 1)
        new = GateState(ref, st.rejects_in_row + 1, True, n)
        brk = n >= prm.persist_n or new.rejects_in_row >= prm.persist_n
        return GateResult(GateVerdict.CONFLICT, new, d, brk)
    if ref is not None and s.time_us < ref.time_us:
        return GateResult(GateVerdict.STALE, st, 0.0, False)
    innovation = 0.0
    verdict = GateVerdict.ACCEPT
    if s.time_us > own_time_us + max(prm.ahead_tol_us, prm.defer_us):
        verdict = GateVerdict.FUTURE
    elif s.time_us > own_time_us + prm.ahead_tol_us:
        return GateResult(GateVerdict.EARLY, st, 0.0, False)
    elif ref is not None:
        q = predict(ref, s.time_us)
        innovation = math.dist(q, s.p_N_m)
        dt = (s.time_us - ref.time_us) * 1e-6
        if not innovation <= prm.pos_tol_m + 0.5 * prm.accel_max_m_s2 * dt * dt:
            verdict = GateVerdict.JUMP
    if verdict is GateVerdict.ACCEPT:
        runs = st.conflicted_refs_in_row if st.ref_conflicted else 0
        return GateResult(verdict, GateState(s, 0, False, runs), innovation, False)
    n = st.rejects_in_row + 1
    new = GateState(ref, n, st.ref_conflicted, st.conflicted_refs_in_row)
    return GateResult(verdict, new, innovation, n >= prm.persist_n)


class DrogueGate:
    """The shell's gate: :func:`check` with its state and counters."""

    def __init__(self, params: GateParams | None = None) -> None:
        self.params = params or GateParams()
        self.state = GateState()
        self.counts = dict.fromkeys((v.name.lower() for v in GateVerdict), 0)
        self.breakaways = 0
        self.max_innovation_m = 0.0

    def check(self, s: DrogueState, own_time_us: int) -> GateResult:
        r = check(self.state, s, own_time_us, self.params)
        self.state = r.state
        self.counts[r.verdict.name.lower()] += 1
        if r.verdict is GateVerdict.ACCEPT:
            self.max_innovation_m = max(self.max_innovation_m, r.innovation_m)
        if r.breakaway:
            self.breakaways += 1
        return r

    def summary(self) -> dict[str, object]:
        return {
            **self.counts,
            "breakaways": self.breakaways,
            "max_innovation_m": self.max_innovation_m,
        }
