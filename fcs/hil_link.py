"""The FCS's plant-facing MAVLink HIL link (plant -> FCS own-ship state, FCS -> plant
HIL_ACTUATOR_CONTROLS; docs/ICD.md): its signed, source- and id-checked socket
(``link.hil_auth``), the decoder and encoder, the own-ship frames waiting for a step, the
counters, the plant's STATUSTEXT (its docking judgement, its ``RUN END``) and the link-lost
watch.

The FCS process (``fcs.service``) owns one: it waits on :attr:`HilLink.ep` with its other
sockets, calls :meth:`HilLink.drain` when it is readable, :meth:`HilLink.take` for the state
to step on, :meth:`HilLink.answer` with the step's actuators, :meth:`HilLink.step_ended`
after the step and :meth:`HilLink.check_alive` while it waits.

Frames: an own-ship frame whose step and time disagree with the newest one taken
(:meth:`HilLink.plausible`) is dropped and counted (``implausible_frames``); a repeated or
older step is dropped and counted (``repeated_frames``), and when it is the step just
answered, the answer is sent again, the same bytes (the plant's start-up freewheel: our
answer may have been lost). Only the plant's own system id speaks for the plant; a
STATUSTEXT from any other is counted (``foreign_texts``). The plant's ``RUN END`` is
acknowledged every time it comes (the plant repeats it until it hears that) and ends the run.

Link lost: no own-ship frame for ``mavlink.link_loss_timeout_s`` (counted from the later of
the last frame and the end of the FCS's own last step) once the plant has made its first
step; before that, ``startup_timeout_s`` (its first call may load or compile its kernels):
:meth:`HilLink.check_alive` raises :class:`link.shell.LinkLostError`.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from fcs.gcs_link import sanitize
from link.executive import NS_PER_S
from link.hil_auth import HilEndpoint
from link.mavlink_codec import (  # common.xml ids and the run-end text (docs/ICD.md)
    MAV_SEVERITY_INFO,
    RUN_END_ACK_TEXT,
    RUN_END_TEXT,
    MavlinkDecoder,
    MavlinkEncoder,
    StatusText,
)
from link.messages import ActuatorCommand, OwnShipState
from link.settings import MavlinkSettings
from link.shell import LinkLostError
from link.udp import UdpEndpoint

# after RUN END: answer its repeats until the plant has been quiet this long (two and a half
# of its 20 ms repeat periods), for at most RUN_END_LINGER_MAX_S
RUN_END_LINGER_QUIET_S = 0.05
RUN_END_LINGER_MAX_S = 0.5


class HilLink:
    """The HIL link (see module doc).

    ``m``: the MAVLink settings (endpoints, ids, the link-loss time); ``period_us``: the FCS
    step (own-ship time moves by that per step); ``secret``: the HIL signing secret, or None
    (unsigned, still source- and id-checked); ``on_text(text, severity)``: a plant
    STATUSTEXT other than ``RUN END``, sanitised, severity clipped to 0..7;
    ``on_run_end(reason)``: the plant's ``RUN END`` came (``reason`` = "plant: <text>").
    """

    def __init__(
        self,
        m: MavlinkSettings,
        period_us: int,
        secret: bytes | None,
        *,
        startup_timeout_s: float,
        on_text: Callable[[str, int], None],
        on_run_end: Callable[[str], None],
    ) -> None:
        self.ep = HilEndpoint(  # signed, source- and id-checked (link.hil_auth)
            UdpEndpoint(m.host, m.fcs_port, remote=m.plant_addr),
            secret,
            m.plant_addr,
            (m.plant_system_id, m.plant_component_id),
        )
        self.enc = MavlinkEncoder(m.fcs_system_id, m.fcs_component_id)
        self.dec = MavlinkDecoder(m.ownship.origin_N_m)
        self._plant_sysid = m.plant_system_id
        self._period_us = period_us
        self._on_text, self._on_run_end = on_text, on_run_end
        self.link_loss_ns = int(m.link_loss_timeout_s * NS_PER_S)
        self._startup_ns = int(startup_timeout_s * NS_PER_S)
        #: the largest step jump taken: the plant steps on alone for at most the link-loss
        #: time, then stops (plant_sim.server), plus a margin of 10 steps
        self.max_step_jump = -(-self.link_loss_ns // (period_us * 1000)) + 10
        self.pending: list[OwnShipState] = []
        self.last_step = -1  # the step answered last
        self.last_rx_ns = 0  # a new own-ship frame last came
        self._last_step_end_ns = 0
        self._last_act: bytes | None = None
        self._ref_own: OwnShipState | None = None  # newest plausible own-ship frame
        self.implausible_frames = 0
        self.repeated_frames = 0
        self.foreign_texts = 0  # STATUSTEXT on the HIL port not from the plant's socket
        self.plant_texts: list[str] = []
        self.run_over = False  # the plant said RUN END
        self.run_end_repeats = 0  # its repeats answered after the run (linger_for_run_end)
        #: the link is lost: HEARTBEAT says MAV_STATE_CRITICAL until the process ends
        self.lost = False

    def drain(self) -> None:
        """Decode every queued HIL datagram; new own-ship states go to :attr:`pending`."""
        while True:
            data = self.ep.recv(0.0)
            if data is None:
                return
            now = time.monotonic_ns()
            for rec in self.dec.feed_datagram(data):
                if isinstance(rec, OwnShipState):
                    if not self.plausible(rec):
                        self.implausible_frames += 1
                        continue
                    if rec.step <= self.last_step or any(p.step == rec.step for p in self.pending):
                        self.repeated_frames += 1
                        if rec.step == self.last_step and self._last_act is not None:
                            # the plant re-sent the state we answered (start-up freewheel:
                            # our answer may have been lost): answer again, same bytes
                            self.ep.send(self._last_act)
                        continue
                    self.pending.append(rec)
                    self.last_rx_ns = now
                elif isinstance(rec, StatusText) and rec.src_system == self._plant_sysid:
                    # only the plant's own socket speaks for the plant (HilEndpoint checks it)
                    text = sanitize(rec.text)
                    if text.startswith(RUN_END_TEXT):
                        # acknowledged every time (the plant repeats it until it hears this)
                        self.ep.send(self.enc.statustext(RUN_END_ACK_TEXT, MAV_SEVERITY_INFO))
                        self.run_over = True
                        self._on_run_end(f"plant: {text}")
                        continue
                    self.plant_texts.append(text)
                    self._on_text(text, max(0, min(7, rec.severity)))
                elif isinstance(rec, StatusText):
                    self.foreign_texts += 1

    def plausible(self, rec: OwnShipState) -> bool:
        """An own-ship frame's step and time against the newest one taken: time moves with
        the step (``period_us`` per step) and the step jumps at most ``max_step_jump`` ahead
        (the plant steps on without us for at most the link-loss time). An implausible frame
        is dropped, never a state change (a step far ahead had made the FCS discard every
        real frame after it)."""
        ref = self._ref_own
        if ref is None:
            self._ref_own = rec
            return True
        dk = rec.step - ref.step
        if dk > self.max_step_jump or rec.time_us - ref.time_us != dk * self._period_us:
            return False
        if dk > 0:
            self._ref_own = rec
        return True

    def take(self, newest: bool) -> tuple[OwnShipState | None, int]:
        """The state to step on and how many pending ones it passed over: the oldest
        pending (``newest=False``, lockstep; none passed over) or the newest (realtime; the
        others are dropped)."""
        if not self.pending:
            return None, 0
        if not newest:
            self.pending.sort(key=lambda s: s.step)
            return self.pending.pop(0), 0
        st = max(self.pending, key=lambda s: s.step)
        passed = len(self.pending) - 1
        self.pending.clear()
        return st, passed

    def answer(self, own: OwnShipState, cmd: ActuatorCommand, *, lockstep: bool) -> None:
        """Send the actuators of the step on ``own`` (kept, to answer a re-sent state)."""
        self._last_act = self.enc.actuators(cmd, armed=True, lockstep=lockstep)
        self.ep.send(self._last_act)
        self.last_step = own.step

    def step_ended(self, end_ns: int) -> None:
        """The FCS's step ended at ``end_ns`` (monotonic): the plant's silence counts from
        the later of this and its last frame."""
        self._last_step_end_ns = end_ns

    def fresh(self) -> bool:
        """The plant's last frame is no older than the link-loss time."""
        return time.monotonic_ns() - self.last_rx_ns <= self.link_loss_ns

    def check_alive(self, steps: int) -> None:
        """Drain, then raise :class:`LinkLostError` when nothing is pending and the plant has
        been silent past its limit (the start-up limit until ``steps`` >= 2)."""
        self.drain()  # what arrived while we were busy counts
        if self.pending or self.run_over:
            return
        # silence counts from the later of the last frame and the end of our own last step;
        # until the plant's first step is done (its first call may load or compile its
        # kernels) the start-up limit applies
        silent = time.monotonic_ns() - max(self.last_rx_ns, self._last_step_end_ns)
        limit = self.link_loss_ns if steps >= 2 else self._startup_ns
        if silent > limit:
            raise LinkLostError(
                f"plant dead: no own-ship state for {silent / 1e9:.2f} s "
                f"(limit {limit / 1e9:g} s) after step {self.last_step}"
            )

    def linger_for_run_end(self, quiet_s: float = RUN_END_LINGER_QUIET_S) -> int:
        """After the plant's ``RUN END``: keep answering its repeats until it has been quiet
        for ``quiet_s`` (it repeats every 20 ms until it hears our acknowledgement; if that
        one was lost, a repeat arriving after we stopped listening went unanswered and the
        plant waited out its link-loss time, 25 repeats, before exiting). Returns the repeats
        answered here. Bounded: at most ``RUN_END_LINGER_MAX_S``."""
        if not self.run_over:
            return 0
        answered = 0
        t_end = time.monotonic() + RUN_END_LINGER_MAX_S
        quiet_until = time.monotonic() + quiet_s
        while True:
            now = time.monotonic()
            left = min(quiet_until, t_end) - now
            if left <= 0.0:
                return answered
            data = self.ep.recv(left)
            if data is None:
                continue
            for rec in self.dec.feed_datagram(data):
                if (
                    isinstance(rec, StatusText)
                    and rec.src_system == self._plant_sysid
                    and sanitize(rec.text).startswith(RUN_END_TEXT)
                ):
                    self.ep.send(self.enc.statustext(RUN_END_ACK_TEXT, MAV_SEVERITY_INFO))
                    answered += 1
                    self.run_end_repeats += 1
                    quiet_until = time.monotonic() + quiet_s

    def close(self) -> None:
        self.ep.close()
