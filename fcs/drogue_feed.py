"""The FCS's drogue telemetry feed (tanker -> FCS, zenoh ``zenoh.drogue_key``;
docs/mavlink_zenoh.md): the :class:`link.zenoh_link.DrogueSubscriber`, the wait for a due
sample, the gate every sample passes (``fcs.drogue_gate``) and the counters.

The FCS process (``fcs.service``) owns one: :meth:`DrogueFeed.open` when it starts,
:meth:`DrogueFeed.sample_for` before each step (the sample to use with the own-ship state),
:meth:`DrogueFeed.take` in the step (the drogue state the core steps with, or None),
:meth:`DrogueFeed.close` at the end.

Due samples: the tanker publishes the sample of time t (a multiple of the drogue period)
for the step of time t, right after the plant's own-ship state; on such a step the FCS waits
for it (at most the time it is given), on any other it takes the newest there is. A wait
that runs out is counted (``timeouts``).

Gate: every sample that came since the last step, up to the one picked, in order, is gated
against the own-ship time and the FCS's prediction: one that follows the real sample cannot
hide it, and a re-publication of one handed over is ``STALE``. Rejections are counted
(``gate.counts``), the first ones said; a persistent disagreement is said once and requests
BREAKAWAY (as long as it persists).
"""

from __future__ import annotations

import time
from collections.abc import Callable

from fcs.drogue_gate import DrogueGate, GateParams, GateResult, GateVerdict
from link.mavlink_codec import MAV_SEVERITY_WARNING
from link.messages import DrogueState, OwnShipState
from link.settings import LinkSettings, period_us
from link.zenoh_link import DrogueSample, DrogueSubscriber, close_bounded


class DrogueFeed:
    """The drogue telemetry feed (see module doc).

    ``s``: the link settings (the zenoh endpoint and key, the drogue rate, the HIL delay
    budget and link-loss time that size the gate); ``say``: one line to the process's log;
    ``text(text, severity)``: a STATUSTEXT to the ground stations; ``breakaway()``: ask the
    core for a BREAKAWAY; ``stopped()``: the process is stopping (a wait ends).
    """

    def __init__(
        self,
        s: LinkSettings,
        *,
        say: Callable[[str], None],
        text: Callable[[str, int], None],
        breakaway: Callable[[], object],
        stopped: Callable[[], bool],
    ) -> None:
        m = s.mavlink
        self._zenoh = s.zenoh
        self.period_us = period_us(s.rates.drogue_hz)
        self._say, self._text, self._breakaway, self._stopped = say, text, breakaway, stopped
        self.sub: DrogueSubscriber | None = None
        # a sample may be stamped up to the HIL delay budget ahead of the own-ship state
        # (the drogue feed is not delayed with the HIL link); far ahead is a FUTURE reject
        self.gate = DrogueGate(
            GateParams(
                ahead_tol_us=int(m.hil_delay_budget_ms * 1000),
                defer_us=int(m.link_loss_timeout_s * 1e6),
            )
        )
        self.last_seq = 0  # the newest sample handed to the gate
        self.age_ns: list[int] = []  # publication -> use, per sample taken
        self.latency_ns: list[int] = []  # publication -> reception, per sample taken
        self.timeouts = 0
        self._gate_breakaway = False  # the gate asked for a BREAKAWAY (once)

    def open(self) -> None:
        """Subscribe (a connecting zenoh session from the settings)."""
        self.sub = DrogueSubscriber(self._zenoh)

    def sample_for(self, own: OwnShipState, wait_s: float) -> DrogueSample | None:
        """The drogue sample to use with ``own``: when one is due at ``own.time_us``, wait
        at most ``wait_s`` for it; otherwise the newest there is (or None)."""
        sub = self.sub
        assert sub is not None, "DrogueFeed.open() first"
        latest = sub.latest()
        if own.time_us % self.period_us:
            return latest
        deadline = time.monotonic() + wait_s
        # the due sample: stamped now, or (a tanker that stamps its samples with their
        # measurement time, a latency before it sends them) the first one newer than the last
        # used
        while latest is None or (
            latest.state.time_us < own.time_us and latest.seq <= self.last_seq
        ):
            left = deadline - time.monotonic()
            if left <= 0.0:
                self.timeouts += 1
                return latest
            latest = sub.wait_newer(latest.seq if latest else 0, min(left, 0.05))
            if latest is None:
                latest = sub.latest()
            if self._stopped():
                return latest
        return latest

    def take(self, own: OwnShipState, sample: DrogueSample | None) -> DrogueState | None:
        """The drogue state to step ``own`` with: the newest sample up to ``sample`` that
        passes the gate, or None (nothing new, or nothing accepted)."""
        if sample is None or sample.seq <= self.last_seq:
            return None
        assert self.sub is not None
        news = [x for x in self.sub.since(self.last_seq) if x.seq <= sample.seq] or [sample]
        chosen = None
        for x in news:
            verdict = self.gate.check(x.state, own.time_us)
            if verdict.verdict is GateVerdict.EARLY:
                break  # our state is late: this one and those after it, next step
            self.last_seq = x.seq
            if verdict.verdict is GateVerdict.ACCEPT:
                chosen = x
            elif verdict.verdict is not GateVerdict.STALE:
                self._rejected(verdict, own)
        if chosen is None:
            return None
        self.age_ns.append(time.monotonic_ns() - chosen.pub_mono_ns)
        self.latency_ns.append(chosen.latency_ns)
        return chosen.state

    def _rejected(self, r: GateResult, own: OwnShipState) -> None:
        """A drogue sample failed the gate: counted (``drogue_gate`` in the stats), the first
        ones said; a persistent disagreement is said once and requests BREAKAWAY through the
        core's mode interface (as long as it persists)."""
        n = sum(v for k, v in self.gate.counts.items() if k not in ("accept", "stale", "early"))
        if n in (1, 10, 100, 1000) or n % 10_000 == 0:  # the first ones, then sparsely
            self._say(
                f"drogue sample rejected ({r.verdict.name}, innovation {r.innovation_m:.2f} m)"
                f" at t={own.time_us * 1e-6:.2f} s ({n} so far)"
            )
        if r.breakaway:
            if not self._gate_breakaway:  # said once; requested as long as it persists
                self._gate_breakaway = True
                self._say("drogue telemetry disagrees with its prediction: BREAKAWAY")
                self._text("FCS drogue implausible: BREAKAWAY", MAV_SEVERITY_WARNING)
            self._breakaway()

    def close(self, timeout_s: float, while_waiting: Callable[[], None]) -> bool:
        """Close the subscription within ``timeout_s`` (``while_waiting`` meanwhile); False
        if zenoh did not return in time (``link.zenoh_link.close_bounded``)."""
        if self.sub is None:
            return True
        return close_bounded(self.sub.close, timeout_s, while_waiting)
