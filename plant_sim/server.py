"""The plant process shell: ``PlantCore`` behind MAVLink (HIL link to the FCS) and zenoh
(the tanker's drogue telemetry and docking events).

Every FCS period the plant sends the own-ship state (ODOMETRY + DEBUG_FLOAT_ARRAY,
``time_usec`` = simulation time) to ``mavlink.fcs_port`` and receives HIL_ACTUATOR_CONTROLS
on ``mavlink.plant_port``. On the steps where the core returns a drogue state (the drogue
rate, 50 Hz by default) it is published on ``zenoh.drogue_key``: in lockstep right after the
own-ship frame (the FCS waits for the sample of a due step; the put overlaps with its
decoding of the frame), in realtime ahead of the frame (below). Each docking is judged by
the core; the plant reports it as STATUSTEXT to the FCS, as an event on ``zenoh.event_key``
and as a line on stderr, then ends the run.

Modes (docs/design.md "Time"):

- ``lockstep``: the plant advances only when the actuator frame answering the current step
  (``ActuatorCommand.step``) arrives; a repeated or older frame is counted and never advances
  time. Until the first answer the plant "freewheels" (PX4 convention, docs/mavlink_zenoh.md
  §1.1): it re-sends step 0 every ``resend_s`` for at most ``startup_timeout_s``. After that,
  an unanswered frame is re-sent every ``resend_s`` (a lost datagram costs that much time,
  not the run), and no answer for ``mavlink.link_loss_timeout_s`` ends the process (status 3,
  one line).
- ``realtime``: a monotonic deadline loop at the FCS rate (``next += period``; a late tick
  catches up, one ``MAX_CATCHUP`` periods late resynchronises and counts slips): at each
  deadline the plant sends the state it has ready; the actuator frame answering it is applied
  as soon as it arrives (the physics for the next period is computed then); a frame that has
  not arrived by the next deadline is counted as late and the last command is held. A due
  drogue state is published ``drogue_lead_ms`` before the deadline of its own-ship frame
  (zenoh's one-way latency is a few tenths of a ms above UDP's), so the FCS does not wait. No
  actuator frame for ``mavlink.link_loss_timeout_s`` ends the process (status 3).

Waiting for the answer to a state, the plant busy-polls its HIL socket for the first
``LOCKSTEP_SPIN_MS`` / ``REALTIME_SPIN_MS`` (``link.udp.wait_readable``), then blocks; only
when the process may run on more than one CPU (a spin on the only CPU would starve the FCS).

Every run that ends normally (docking judged, or ``max_sim_s``) ends with a STATUSTEXT
``RUN END: <reason>`` to the FCS, which then ends too. Exit status: 0 run complete, 1 a link
could not be opened, 3 the FCS went silent, 4 the plant diverged.

Latency = own-ship frame sent -> matching actuator frame received (CLOCK_MONOTONIC), p50/p99
in the statistics the plant prints as JSON on stdout (and writes to ``stats_path``) at exit.
"""

from __future__ import annotations

import gc
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, Protocol, TextIO

import numpy as np

from link.executive import catch_up
from link.hil_auth import HilEndpoint, load_hil_secret
from link.mavlink_codec import (
    RUN_END_ACK_TEXT,
    RUN_END_TEXT,
    ActuatorFrame,
    MavlinkDecoder,
    MavlinkEncoder,
    StatusText,
)
from link.messages import ActuatorCommand, DockingEvent, DrogueState, OwnShipState
from link.params import ParamError
from link.settings import LinkSettings, period_us, ratio
from link.shell import (
    CLOSE_TIMEOUT_S,
    EXIT_LINK_LOST,
    EXIT_OK,
    LOCKSTEP_SPIN_MS,
    MODES,
    NS_PER_S,
    LinkLostError,
    catch_stop_signals,
    collect_between_steps,
    publish_stats,
    quiet_gc,
    restore_signals,
    spin_seconds,
    stats_line,
)
from link.udp import UdpEndpoint, spin_allowed
from link.zenoh_link import TankerPublisher, close_bounded
from plant_sim.plant import PlantConfig, check_rates

EXIT_DIVERGED = 4
EXIT_LINK_OPEN = 1
#: STATUSTEXT prefix the plant sends to the FCS when a run ends normally.

#: realtime: a round trip (running mean, gain RTT_EWMA_GAIN) longer than this fraction of
#: a period is a delayed link, whose late answers are used as soon as they come; on a quick
#: link a late answer waits for the deadline in case the state's own answer still comes
RTT_LATE_FRACTION = 0.8
RTT_EWMA_GAIN = 0.1
#: the end of a run is repeated this often until the FCS acknowledges it
RUN_END_REPEAT_S = 0.02
#: a realtime tick this many periods late resynchronises instead of catching up
MAX_CATCHUP = 10


class PlantCoreLike(Protocol):
    @property
    def config(self) -> PlantConfig: ...

    def reset(self, draw: Any) -> tuple[OwnShipState, DrogueState]: ...

    def step(
        self, cmd: ActuatorCommand
    ) -> tuple[OwnShipState, DrogueState | None, DockingEvent | None]: ...


class LinkOpenError(RuntimeError):
    """A link could not be opened (an endpoint in use)."""


def _pct(samples: list[int], q: float) -> float:
    return float(np.percentile(np.asarray(samples, dtype=np.float64), q)) / 1e6 if samples else 0.0


class PlantServer:
    """The plant process (see module doc). ``run(draw)`` returns the exit status."""

    def __init__(
        self,
        settings: LinkSettings,
        core: PlantCoreLike,
        mode: str = "lockstep",
        *,
        max_sim_s: float = 120.0,
        startup_timeout_s: float = 300.0,
        resend_s: float = 0.1,
        drogue_lead_ms: float = 2.0,
        lockstep_spin_ms: float = LOCKSTEP_SPIN_MS,
        realtime_spin_ms: float | None = None,
        stats_path: str | Path | None = None,
        log: TextIO = sys.stderr,
        hil_secret: bytes | None | str = "settings",
    ) -> None:
        if mode not in MODES:
            raise ParamError("--mode", f"{mode!r} is not one of {', '.join(MODES)}")
        self.s = settings
        self.core = core
        self.mode = mode
        self.log = log
        self.max_sim_us = int(round(max_sim_s * 1e6))
        self.startup_timeout_s = startup_timeout_s
        self.resend_s = resend_s
        self.drogue_lead_ns = int(drogue_lead_ms * 1e6)
        self.spin_s, self.rt_spin_s = spin_seconds(
            mode, lockstep_spin_ms, realtime_spin_ms, spin_allowed()
        )
        self.stats_path = Path(stats_path) if stats_path else None
        m, r = settings.mavlink, settings.rates
        ratio(r.plant_hz, r.fcs_hz)  # integer multiples only (docs/design.md "Time")
        ratio(r.fcs_hz, r.drogue_hz)
        check_rates(core.config, r)  # paced by the settings, stepped by the core: one rate
        self.period_ns = period_us(r.fcs_hz) * 1000
        self.link_loss_ns = int(m.link_loss_timeout_s * NS_PER_S)
        secret = load_hil_secret(m, log=log) if isinstance(hil_secret, str) else hil_secret
        self.hil = HilEndpoint(  # signed, source- and id-checked (link.hil_auth)
            UdpEndpoint(m.host, m.plant_port, remote=m.fcs_addr),
            secret,
            m.fcs_addr,
            (m.fcs_system_id, m.fcs_component_id),
        )
        self.enc = MavlinkEncoder(m.plant_system_id, m.plant_component_id)
        self.dec = MavlinkDecoder()
        self.origin = m.ownship.origin_N_m
        self.tanker: Any = None

        self._stop = False
        self._sent_ns: dict[int, int] = {}
        self._sent_time_us: dict[int, int] = {}  # step -> time of the states not yet answered
        self._last_answered_step = -1
        #: realtime: an answer may be this many steps late (the delay budget, both ways,
        #: mavlink.hil_delay_budget_ms, plus one step); lockstep: none
        self.max_late_steps = (
            0
            if mode == "lockstep"
            else 1 + -(-int(2 * m.hil_delay_budget_ms * 1e6) // self.period_ns)
        )
        self.late_answers = 0
        self._rtt_ns = 0.0  # running mean of the round trip (state sent -> its answer)
        self._unanswered_since_ns: int | None = None
        self._latency_ns: list[int] = []
        self._core_ns: list[int] = []
        self._last_rx_ns = 0
        self._expected_time_us = 0
        self.steps = 0
        self.stale_frames = 0
        self.late_frames = 0
        self.unarmed_frames = 0
        self.run_end_sent = 0
        self.close_timed_out = False
        self.run_end_acked = False
        self.event: DockingEvent | None = None
        self.own: OwnShipState | None = None
        self.t0_us = 0
        self.exit_reason = ""
        self.wall_s = 0.0
        self._clock0: tuple[int, int] | None = None  # (sim time us, CLOCK_MONOTONIC ns)
        self._step0 = 0
        self._end_ns = 0
        # realtime loop statistics (wake-up instants)
        self._wake_ns: list[int] = []
        self.slips = 0
        self.late_ticks = 0

    # ------------------------------------------------------------------ I/O
    def _say(self, text: str) -> None:
        print(f"aar plant: {text}", file=self.log, flush=True)

    def _send_state(self, own: OwnShipState, drogue: DrogueState | None) -> None:
        # realtime: a due drogue state goes out first (the FCS waits for it only briefly);
        # lockstep: after the own-ship frame, so that the zenoh put (docs/performance.md)
        # overlaps with the FCS decoding the frame (the FCS waits for the sample in any order)
        lockstep = self.mode == "lockstep"
        if drogue is not None and not lockstep:
            self.tanker.publish_drogue(drogue)
        data = self.enc.own_ship(own, self.origin)
        now = time.monotonic_ns()
        if self._clock0 is None and own.step > self._step0:
            # the run's clock starts with the first frame after step 0: start-up (the
            # freewheel, a first call that compiles kernels) is not flying time
            self._clock0 = (own.time_us, now)
        self._sent_ns[own.step] = now
        self._sent_time_us[own.step] = own.time_us
        if self._unanswered_since_ns is None:
            self._unanswered_since_ns = now
        self.hil.send(data)
        if drogue is not None and lockstep:
            self.tanker.publish_drogue(drogue)

    def _frames(self, timeout_s: float, spin_s: float = 0.0) -> list[tuple[ActuatorCommand, int]]:
        """Actuator commands received within ``timeout_s`` (first wait only, busy-polling for
        ``spin_s`` of it), with their arrival instants; everything else on the HIL port is
        decoded and dropped."""
        out: list[tuple[ActuatorCommand, int]] = []
        data = self.hil.recv(timeout_s, spin_s)
        while data is not None:
            now = time.monotonic_ns()
            for rec in self.dec.feed_datagram(data):
                if isinstance(rec, ActuatorFrame):
                    out.append((rec.cmd, now))
            data = self.hil.recv(0.0)
        return out

    def _accept(self, cmd: ActuatorCommand, rx_ns: int, step: int, *, taken: bool) -> bool:
        """True if ``cmd`` answers ``step`` (in realtime: or a state up to ``max_late_steps``
        earlier, newer than the last answer used: the freshest answer there is, counted
        ``late_answers``), with that state's time, and this period's answer has not been
        ``taken`` already; records its latency. Others (repeats included) are stale."""
        late = step - cmd.step
        if (
            taken
            or not 0 <= late <= self.max_late_steps
            or cmd.step <= self._last_answered_step
            or self._sent_time_us.get(cmd.step) != cmd.time_us
        ):
            self.stale_frames += 1
            return False
        self._last_answered_step = cmd.step
        sent = self._sent_ns.pop(cmd.step, None)
        if sent is not None:
            self._latency_ns.append(rx_ns - sent)
            rtt = rx_ns - sent  # the round trip's running mean (RTT_EWMA_GAIN per answer)
            self._rtt_ns = (
                rtt if self._rtt_ns == 0 else self._rtt_ns + RTT_EWMA_GAIN * (rtt - self._rtt_ns)
            )
        for k in [k for k in self._sent_time_us if k <= cmd.step]:
            self._sent_time_us.pop(k)
            self._sent_ns.pop(k, None)
        self._last_rx_ns = rx_ns
        self._unanswered_since_ns = None
        return True

    # ------------------------------------------------------------------ docking
    def _report(self, ev: DockingEvent) -> None:
        self.event = ev
        self.hil.send(self.enc.docking_statustext(ev))
        self.tanker.publish_event(ev)
        word = "DOCKED" if ev.docked else "MISSED"
        self._say(
            f"{word}: error {ev.error_norm_m:.4f} m at t={(ev.time_us - self.t0_us) * 1e-6:.3f} s, "
            f"closure {ev.closure_rate_m_s:.2f} m/s, inside basket {ev.inside_basket}"
        )

    def _done(self, own: OwnShipState, ev: DockingEvent | None) -> bool:
        if ev is not None:
            self._report(ev)
            return True
        if own.time_us - self.t0_us >= self.max_sim_us or getattr(self.core, "done", False):
            self._say(f"no docking within {self.max_sim_us * 1e-6:g} s of simulation time")
            return True
        return False

    # ------------------------------------------------------------------ loops
    def _run_lockstep(self, own: OwnShipState, drogue: DrogueState | None) -> None:
        first = True
        while not self._stop:
            self._expected_time_us = own.time_us
            self._send_state(own, drogue)
            t_sent = time.monotonic()
            cmd = None
            limit = self.startup_timeout_s if first else self.link_loss_ns / NS_PER_S
            t_end = t_sent + limit
            while cmd is None and not self._stop:
                left = t_end - time.monotonic()
                if left <= 0.0:
                    what = "within" if first else "for"
                    raise LinkLostError(
                        f"FCS dead: no actuator frame for step {own.step} {what} {limit:g} s"
                    )
                for c, rx in self._frames(min(left, self.resend_s / 2), self.spin_s):
                    if self._accept(c, rx, own.step, taken=cmd is not None):
                        cmd = c
                if cmd is None and time.monotonic() - t_sent >= self.resend_s:
                    # no answer yet: send the same frame again (freewheel at start-up; later
                    # a lost datagram costs resend_s, not the run). The FCS answers a repeat
                    # of the state it answered with the same frame; time does not advance.
                    self._send_state(own, drogue)
                    t_sent = time.monotonic()
            if cmd is None:
                return
            first = False
            t0 = time.monotonic_ns()
            own, drogue, ev = self.core.step(cmd)
            self._core_ns.append(time.monotonic_ns() - t0)
            self.own = own
            self.steps += 1
            collect_between_steps(self.steps)
            if self._done(own, ev):
                return

    def _run_realtime(self, own: OwnShipState, drogue: DrogueState | None) -> None:
        # wait (freewheeling) for the FCS to answer step 0, then start the deadline grid
        self._expected_time_us = own.time_us
        t_end = time.monotonic() + self.startup_timeout_s
        cmd: ActuatorCommand | None = None
        while cmd is None and not self._stop:
            if time.monotonic() > t_end:
                raise LinkLostError(
                    f"FCS dead: no actuator frame within {self.startup_timeout_s:g} s"
                )
            self._send_state(own, drogue)
            t_resend = time.monotonic() + self.resend_s
            while cmd is None and time.monotonic() < t_resend:
                for c, rx in self._frames(self.resend_s / 4):
                    if self._accept(c, rx, own.step, taken=cmd is not None):
                        cmd = c
        if cmd is None:
            return
        own, drogue, ev = self.core.step(cmd)
        self.steps += 1
        self.own = own
        if self._done(own, ev):
            return
        next_ns = time.monotonic_ns()
        last_cmd = cmd
        late_cmd: ActuatorCommand | None = None  # this period's freshest late answer
        ready = True  # the state for the next deadline has been computed
        published = False  # its drogue state (if due) has been published
        while not self._stop:
            # 1. the deadline: send the state that is ready
            now = time.monotonic_ns()
            if not ready:  # the answer to the previous step never came by its deadline:
                if late_cmd is not None:  # step on the freshest earlier answer that came late
                    last_cmd = late_cmd
                    self.late_answers += 1
                else:  # none at all: hold the command
                    self.late_frames += 1
                own, drogue, ev = self.core.step(last_cmd)
                self.steps += 1
                self.own = own
                if self._done(own, ev):
                    return
            self._wake_ns.append(now)
            self._expected_time_us = own.time_us
            self._send_state(own, None if published else drogue)
            ready = published = False
            late_cmd = None
            next_ns, late, slips = catch_up(next_ns, now, self.period_ns, MAX_CATCHUP)
            self.late_ticks += int(late)
            self.slips += slips
            next_ns += self.period_ns
            # 2. until the next deadline: take the answer and compute the next state
            while not self._stop:
                left = next_ns - time.monotonic_ns()
                if left <= 0:
                    break
                if ready:
                    # publish the drogue state drogue_lead before its own-ship frame, so it
                    # is at the FCS when the frame is (zenoh is slower than UDP: ICD)
                    if drogue is not None and not published:
                        wait_ns = left - self.drogue_lead_ns
                        if wait_ns <= 0:
                            self.tanker.publish_drogue(drogue)
                            published = True
                        else:
                            time.sleep(wait_ns / NS_PER_S)
                        continue
                    time.sleep(left / NS_PER_S)
                    continue
                got = self._frames(left / NS_PER_S, self.rt_spin_s)
                for c, rx in sorted(got, key=lambda f: -f[0].step):  # the freshest first
                    if not self._accept(c, rx, own.step, taken=ready):
                        continue
                    if c.step != own.step and self._rtt_ns < RTT_LATE_FRACTION * self.period_ns:
                        # an earlier state's answer after a hiccup (answers normally come
                        # within the period): kept for the deadline in case this state's own
                        # answer does not come. Taken at once, it would leave this one to
                        # wait a period, and every one after it (one hiccup had locked the
                        # loop a period late)
                        late_cmd = c
                    else:
                        # this state's answer, or on a link whose round trip is longer
                        # than a period (a delay): the freshest answer there is, at once
                        if c.step != own.step:
                            self.late_answers += 1
                        last_cmd = c
                        own, drogue, ev = self.core.step(c)
                        self.steps += 1
                        self.own = own
                        ready = True
                        collect_between_steps(self.steps)  # the next frame is due later
                        if self._done(own, ev):
                            return
            # silence counts from the first frame still unanswered (our own compute time
            # before it was sent does not count)
            since = self._unanswered_since_ns
            if since is not None and time.monotonic_ns() - since > self.link_loss_ns:
                raise LinkLostError(
                    f"FCS dead: no actuator frame for {self.link_loss_ns / 1e9:g} s "
                    f"(last answered step {own.step - 1})"
                )

    def _announce_end(self, text: str) -> None:
        """Send the end of the run (signed, like every HIL frame) and repeat it every
        ``RUN_END_REPEAT_S`` until the FCS acknowledges it (RUN END ACK), for at most the
        link-loss time: one lost datagram must not leave the FCS to time out (exit 3)."""
        frame = self.enc.statustext(text)
        t_end = time.monotonic() + self.link_loss_ns / NS_PER_S
        while not self.run_end_acked:
            self.hil.send(frame)
            self.run_end_sent += 1
            t_next = min(time.monotonic() + RUN_END_REPEAT_S, t_end)
            while not self.run_end_acked:
                left = t_next - time.monotonic()
                if left <= 0.0:
                    break
                data = self.hil.recv(left)
                if data is None:
                    continue
                for rec in self.dec.feed_datagram(data):
                    if isinstance(rec, StatusText) and rec.text == RUN_END_ACK_TEXT:
                        self.run_end_acked = True
            if time.monotonic() >= t_end:
                break

    def _on_signal(self, signum: int, frame: object) -> None:
        self._stop = True
        self.exit_reason = f"signal {signum}"

    def run(self, draw: Any) -> int:
        old = catch_stop_signals(self._on_signal)
        status = EXIT_OK
        t_wall0 = time.monotonic()
        try:
            try:
                self.tanker = TankerPublisher(self.s.zenoh)
            except Exception as exc:
                raise LinkOpenError(
                    f"cannot listen on zenoh {self.s.zenoh.tanker_listen}: {exc}"
                ) from None
            own, drogue = self.core.reset(draw)
            self.own = own
            self.t0_us = own.time_us
            self._step0 = own.step
            self._say(
                f"{self.mode}, seed {getattr(draw, 'root_seed', '?')} run "
                f"{getattr(draw, 'index', '?')}; HIL udp {self.s.mavlink.host}:"
                f"{self.s.mavlink.plant_port} -> {self.s.mavlink.fcs_port}, tanker "
                f"{self.s.zenoh.tanker_listen} {self.s.zenoh.drogue_key}"
            )
            # let the zenoh route to the FCS form before the first sample (bounded; the
            # freewheeling start re-publishes anyway)
            t_match = time.monotonic() + min(self.startup_timeout_s, 10.0)
            while not self.tanker.drogue_matched() and time.monotonic() < t_match:
                time.sleep(0.01)
            quiet_gc()  # start-up's objects frozen; cycles collected between steps (link.shell)
            t_wall0 = time.monotonic()
            if self.mode == "lockstep":
                self._run_lockstep(own, drogue)
            else:
                self._run_realtime(own, drogue)
            self.exit_reason = self.exit_reason or (
                "docking judged" if self.event else "time limit"
            )
            # tell the FCS the run is over, so that silence from now on is not a dead plant
            self._announce_end(f"{RUN_END_TEXT}: {self.exit_reason}"[:50])
        except LinkLostError as exc:
            self.exit_reason = str(exc)
            print(f"aar plant: error: {exc}", file=self.log, flush=True)
            status = EXIT_LINK_LOST
        except LinkOpenError as exc:
            self.exit_reason = str(exc)
            print(f"aar plant: error: {exc}", file=self.log, flush=True)
            status = EXIT_LINK_OPEN
        except ArithmeticError as exc:  # the core's divergence check (FloatingPointError)
            self.exit_reason = str(exc)
            print(f"aar plant: error: {exc}", file=self.log, flush=True)
            status = EXIT_DIVERGED
        finally:
            gc.enable()
            self._end_ns = time.monotonic_ns()
            self.wall_s = time.monotonic() - t_wall0
            restore_signals(old)
            publish_stats(self.stats_json(status), self.stats_path)
            if self.tanker is not None:
                time.sleep(0.05)  # let zenoh flush the docking event before closing
                # a close waits for the peer, which may be stopped: bounded (link.zenoh_link)
                if not close_bounded(self.tanker.close, CLOSE_TIMEOUT_S):
                    self.close_timed_out = True
                    self._say(f"zenoh did not close within {CLOSE_TIMEOUT_S:g} s: exiting anyway")
            self.hil.close()
        return status

    def _final_error(self) -> float | None:
        """||probe tip - drogue|| at the end of a run without a docking (as the in-process
        closed loop reports it), when the core exposes its step record."""
        info = getattr(self.core, "info", None)
        if info is None:
            return None
        return float(np.linalg.norm(np.asarray(info.p_probe_N) - np.asarray(info.p_drogue_N)))

    def stats_json(self, status: int) -> str:
        """The statistics with the exit status as one line of strict JSON: a non-finite
        number (a diverged state's error) becomes null, so the file is always written (a
        NaN had made the dump raise: exit 1, a traceback and no statistics)."""
        return stats_line(self.stats(), status)

    def stats(self) -> dict[str, Any]:
        ev = self.event
        sim_s = ((self.own.time_us - self.t0_us) / 1e6) if self.own is not None else 0.0
        wall_s = self.wall_s
        if self._clock0 is not None and self.own is not None:  # flying time, from step 1
            sim_s = (self.own.time_us - self._clock0[0]) / 1e6
            wall_s = (self._end_ns - self._clock0[1]) / NS_PER_S
        w = np.asarray(self._wake_ns, dtype=np.int64)
        rt: dict[str, float | int] = {}
        if len(w) >= 2:
            per = np.diff(w)
            jit = np.abs(per - self.period_ns)
            rt = {
                "rate_hz": (len(w) - 1) * NS_PER_S / float(w[-1] - w[0]),
                "period_jitter_p99_ms": float(np.percentile(jit, 99)) / 1e6,
                "slips": self.slips,
                "late_ticks": self.late_ticks,
            }
        return {
            "process": "plant",
            "mode": self.mode,
            "steps": self.steps,
            "sim_s": sim_s,
            "wall_s": wall_s,
            "real_time_factor": sim_s / wall_s if wall_s > 0 else 0.0,
            "process_wall_s": self.wall_s,
            "docked": bool(ev.docked) if ev is not None else False,
            "judged": ev is not None,
            "docking_error_m": ev.error_norm_m if ev is not None else self._final_error(),
            "event": (
                {
                    "t_s": (ev.time_us - self.t0_us) * 1e-6,
                    "error_N_m": list(ev.error_N_m),
                    "closure_rate_m_s": ev.closure_rate_m_s,
                    "lateral_rel_vel_m_s": ev.lateral_rel_vel_m_s,
                    "vertical_rel_vel_m_s": ev.vertical_rel_vel_m_s,
                    "inside_basket": ev.inside_basket,
                }
                if ev is not None
                else None
            ),
            "latency_ms": {
                "n": len(self._latency_ns),
                "p50": _pct(self._latency_ns, 50),
                "p99": _pct(self._latency_ns, 99),
                "p90": _pct(self._latency_ns, 90),
                "mean": float(np.mean(self._latency_ns)) / 1e6 if self._latency_ns else 0.0,
                "max": max(self._latency_ns) / 1e6 if self._latency_ns else 0.0,
            },
            "core_step_ms": {"p50": _pct(self._core_ns, 50), "p99": _pct(self._core_ns, 99)},
            "loop": rt,
            "stale_frames": self.stale_frames,
            "late_frames": self.late_frames,
            "late_answers": self.late_answers,
            "run_end": {"sent": self.run_end_sent, "acked": self.run_end_acked},
            "hil_decoder": asdict(self.dec.counts),
            "hil_auth": asdict(self.hil.counts),
            "exit_reason": self.exit_reason,
        }
