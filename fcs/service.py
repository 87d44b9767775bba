"""The flight-control process shell: ``FcsCore`` behind MAVLink and zenoh, paced by the
executive (``link.executive``).

Links (every endpoint, id and rate from ``link.settings``; wire formats in ``link``):

- HIL (plant -> FCS): own-ship state (ODOMETRY + DEBUG_FLOAT_ARRAY) on ``mavlink.fcs_port``;
  the FCS answers each with HIL_ACTUATOR_CONTROLS to ``mavlink.plant_port``. The plant's
  STATUSTEXT (its docking judgement) is forwarded to the ground station.
- Drogue telemetry (tanker -> FCS): zenoh ``zenoh.drogue_key`` via
  :class:`link.zenoh_link.DrogueSubscriber`.
- Ground stations (FCS <-> GCS): one :class:`fcs.gcs_link.GroundStations` (the links, the
  mode arbiter, the ground-station-lost watch), one :class:`fcs.gcs_link.GcsLink` each, with
  its own socket, encoder (sequence numbers) and signing stream: the user's, udpout to
  ``mavlink.gcs_host:gcs_port`` (14550), and the harness's (``aar sil``, ``aar monitor``),
  udpout to ``mavlink.harness_port``; replies come back to each link's source port.
  HEARTBEAT at ``rates.gcs_heartbeat_hz`` (wall clock), the telemetry streams at
  ``rates.telemetry_hz`` of simulation time (decimations of the FCS steps, SET_MESSAGE_INTERVAL
  per link), STATUSTEXT on every phase change and failure, the parameter protocol, commands
  and modes with one truthful COMMAND_ACK each, authority (signing or an allow-list):
  ``fcs.gcs_link`` and docs/ICD.md.

Modes:

- ``lockstep``: one core step per new own-ship frame (a repeated or older step number is
  counted and dropped). On the steps where drogue telemetry is due (sim time a multiple of the
  drogue period, the plant publishes it right after the state) the FCS waits for the sample
  with that time, so the run is deterministic and equals the in-process loop.
- ``realtime``: a deadline loop at ``rates.fcs_hz``, locked to the arrival of the plant's
  first frame after step 0 (deadline = expected arrival - ``lead``) and re-locked when the
  frames stop arriving there (``RELOCK_AFTER``, ``RELOCK_EARLY_NS``): each tick waits for the
  new frame until two leads before the next deadline, then steps with the newest drogue
  sample (waiting at most ``rt_drogue_wait_ms`` for a due one; the plant publishes it ahead
  of its frame). A tick without a new frame is skipped (counted), never stepped twice on the
  same state.

Waiting for the plant's frame (lockstep: any wait for HIL input; realtime: the wait after a
wake-up) the FCS busy-polls its sockets for the first ``LOCKSTEP_SPIN_MS`` /
``REALTIME_SPIN_MS`` (``link.udp.wait_readable``), then blocks; only when the process may
run on more than one CPU.

Failures: no own-ship frame for ``mavlink.link_loss_timeout_s`` once the plant has made its
first step (before that, ``startup_timeout_s``: its first call may compile its kernels) ends
the process with status 3 and one line on stderr. Malformed input on any link is counted by
the decoders and dropped. The plant's ``RUN END`` STATUSTEXT ends the run normally (status 0);
so do SIGTERM/SIGINT. At the end the statistics are written as JSON (``stats_path``) and
printed on stdout. While flying, the automatic garbage collector is off and cycles are
collected after a step's frame is out (``GC_EVERY``).
"""

from __future__ import annotations

import gc
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any, TextIO

from fcs.core import FcsCore, FcsTelemetry
from fcs.drogue_gate import DrogueGate, GateParams, GateResult, GateVerdict
from fcs.gcs_link import (
    MAV_SEVERITY_CRITICAL,
    MAV_SEVERITY_EMERGENCY,
    MAV_STATE_CRITICAL,
    MAV_STATE_EMERGENCY,
    GroundStations,
    VehicleView,
    sanitize,
)
from link.executive import NS_PER_S, Executive, percentile_ms
from link.hil_auth import HilEndpoint, load_hil_secret
from link.mavlink_codec import (  # common.xml ids and the run-end text (docs/ICD.md)
    MAV_SEVERITY_INFO,
    MAV_SEVERITY_WARNING,
    MAV_STATE_ACTIVE,
    MAV_STATE_STANDBY,
    RUN_END_ACK_TEXT,
    RUN_END_TEXT,
    MavlinkDecoder,
    MavlinkEncoder,
    StatusText,
)
from link.messages import ActuatorCommand, OwnShipState, RefuelPhase
from link.params import ParamError
from link.settings import LinkSettings, period_us, ratio
from link.shell import (
    CLOSE_TIMEOUT_S,
    EXIT_LINK_LOST,
    EXIT_OK,
    LOCKSTEP_SPIN_MS,
    MODES,
    LinkLostError,
    catch_stop_signals,
    collect_between_steps,
    publish_stats,
    quiet_gc,
    restore_signals,
    spin_seconds,
    stats_line,
)
from link.udp import UdpEndpoint, spin_allowed, wait_readable
from link.zenoh_link import DrogueSubscriber, close_bounded

#: realtime phase lock: re-lock the grid after this many misaligned ticks in a row, where a
#: frame that waited this long (ns) before the wake-up counts as misaligned (it adds that
#: much latency; the plant's own wake-up jitter p99 is ~0.3 ms, docs/mavlink_zenoh.md §2.3)
RELOCK_AFTER = 5
RELOCK_EARLY_NS = 1_000_000

#: realtime: this many steps in a row ending past the next deadline (the link-loss time's
#: worth: the FCS has not kept its rate for that long) = BREAKAWAY. A few in a row are a
#: stall's catch-up (5 in a row happened 3 times in 120 s with the machine's load average
#: at 5: a failsafe there broke away from healthy approaches)
OVERRUNS_IN_ROW = 50


class FcsService:
    """The FCS process (see module doc). ``run()`` returns the exit status."""

    def __init__(
        self,
        settings: LinkSettings,
        core: FcsCore,
        mode: str = "lockstep",
        *,
        startup_timeout_s: float = 300.0,
        rt_lead_ms: float = 1.0,
        rt_drogue_wait_ms: float = 0.5,
        lockstep_spin_ms: float = LOCKSTEP_SPIN_MS,
        realtime_spin_ms: float | None = None,
        stats_path: str | Path | None = None,
        log: TextIO = sys.stderr,
        hil_secret: bytes | None | str = "settings",
        signing_secret: bytes | None = None,
    ) -> None:
        if mode not in MODES:
            raise ParamError("--mode", f"{mode!r} is not one of {', '.join(MODES)}")
        self.s = settings
        self.core = core
        self.mode = mode
        self.log = log
        self.stats_path = Path(stats_path) if stats_path else None
        self.startup_timeout_s = startup_timeout_s
        m, r = settings.mavlink, settings.rates
        self.period_us = period_us(r.fcs_hz)
        self.dt_s = self.period_us * 1e-6
        self.drogue_period_us = period_us(r.drogue_hz)
        ratio(r.fcs_hz, r.drogue_hz)  # refused unless an integer multiple (docs/design.md "Time")
        self.telemetry_every = ratio(r.fcs_hz, r.telemetry_hz)
        self.link_loss_ns = int(m.link_loss_timeout_s * NS_PER_S)
        self.rt_lead_ns = int(rt_lead_ms * 1e6)
        self.rt_drogue_wait_s = rt_drogue_wait_ms * 1e-3
        self.spin_s, self.rt_spin_s = spin_seconds(
            mode, lockstep_spin_ms, realtime_spin_ms, spin_allowed()
        )

        secret = load_hil_secret(m, log=log) if isinstance(hil_secret, str) else hil_secret
        self.hil = HilEndpoint(  # signed, source- and id-checked (link.hil_auth)
            UdpEndpoint(m.host, m.fcs_port, remote=m.plant_addr),
            secret,
            m.plant_addr,
            (m.plant_system_id, m.plant_component_id),
        )
        self.enc = MavlinkEncoder(m.fcs_system_id, m.fcs_component_id)  # the HIL link's
        self.hil_dec = MavlinkDecoder(m.ownship.origin_N_m)
        self.ex = Executive(self.period_us)
        self._t0_ns = time.monotonic_ns()
        #: the ground-station side: links, modes, the ground-station-lost watch
        self.gcs = GroundStations(
            m,
            r,
            core,
            view=self._view,
            secret=signing_secret,
            telemetry_every=self.telemetry_every,
            period_us=self.period_us,
            log=self._say,
        )
        self._home_N_m: tuple[float, float, float] | None = None
        self._drogue_sub: Any = None

        self._stop = False
        self.run_over = False
        self._pending: list[OwnShipState] = []
        self._last_step = -1
        self._last_rx_ns = 0
        self._last_step_end_ns = 0
        self._last_drogue_seq = 0
        # a sample may be stamped up to the HIL delay budget ahead of the own-ship state
        # (the drogue feed is not delayed with the HIL link); far ahead is a FUTURE reject
        self.gate = DrogueGate(
            GateParams(
                ahead_tol_us=int(m.hil_delay_budget_ms * 1000),
                defer_us=int(m.link_loss_timeout_s * 1e6),
            )
        )
        self._last_tel: FcsTelemetry | None = None
        self._last_own: OwnShipState | None = None
        self._last_cmd: ActuatorCommand | None = None
        self._last_act: bytes | None = None
        self._steps = 0
        self._drogue_age_ns: list[int] = []
        self._drogue_lat_ns: list[int] = []
        self._input_ns: list[int] = []  # own-ship frame drained -> step begins
        self._ref_own: OwnShipState | None = None  # newest plausible own-ship frame
        #: the largest step jump taken: the plant steps on alone for at most the link-loss
        #: time, then stops (plant_sim.server), plus a margin of 10 steps
        self.max_step_jump = -(-self.link_loss_ns // (self.period_us * 1000)) + 10
        self.implausible_frames = 0
        self._gate_breakaway = False  # the gate asked for a BREAKAWAY (once)
        self._overruns_seen = 0
        self._overruns_in_row = 0
        self.repeated_frames = 0
        self.missed_ticks = 0
        self.drogue_timeouts = 0
        self.relocks = 0
        self._misaligned = 0
        self._missed_run = False
        self.plant_texts: list[str] = []
        self.foreign_texts = 0  # STATUSTEXT on the HIL port not from the plant's socket
        self.exit_reason = ""
        #: the HIL link is lost: HEARTBEAT says MAV_STATE_CRITICAL until the process ends
        self.critical = False
        #: a zenoh close did not return within CLOSE_TIMEOUT_S: end with os._exit
        self.close_timed_out = False

    # ------------------------------------------------------------------ I/O helpers
    def _say(self, text: str) -> None:
        print(f"aar fcs: {text}", file=self.log, flush=True)

    def _flying(self) -> bool:
        """The FCS is flying the aircraft: it has answered the plant and the plant is not
        silent beyond the link-loss time."""
        if self._steps == 0:
            return False
        return time.monotonic_ns() - self._last_rx_ns <= self.link_loss_ns

    def _view(self) -> VehicleView:
        tel, own, cmd = self._last_tel, self._last_own, self._last_cmd
        phase = tel.phase if tel is not None else RefuelPhase.STANDBY
        flying = self._flying()
        drogue_ok = (
            tel is not None
            and tel.drogue_age_s is not None
            and tel.drogue_age_s <= self.core.params.modes.drogue_timeout_s
        )
        if self.critical:  # the HIL link is lost: CRITICAL until the process ends
            status = MAV_STATE_CRITICAL
        elif not flying:
            status = MAV_STATE_STANDBY if self._steps == 0 else MAV_STATE_EMERGENCY
        elif self.gcs.failsafe or (phase != RefuelPhase.STANDBY and not drogue_ok):
            status = MAV_STATE_CRITICAL
        else:
            status = MAV_STATE_ACTIVE
        ex = self.ex.stats.exec_ns
        recent = ex[-self.telemetry_every :]
        load = 100.0 * (sum(recent) / len(recent)) / (self.period_us * 1000) if recent else 0.0
        err = 0.0
        if tel is not None:
            err = tel.contact_error_m if tel.contact_error_m is not None else tel.docking_error_m
        return VehicleView(
            time_boot_ms=(time.monotonic_ns() - self._t0_ns) // 1_000_000,
            flying=flying,
            phase=phase,
            system_status=status,
            own=own,
            throttle_pct=cmd.throttle_pct if cmd is not None else 0.0,
            docking_error_m=err,
            closure_m_s=tel.closure_rate_m_s if tel is not None else 0.0,
            load_pct=load,
            errors_comm=self.hil_dec.counts.dropped,
            plant_ok=flying,
            drogue_ok=drogue_ok,
            home_N_m=self._home_N_m,
        )

    def _drain_hil(self) -> None:
        """Decode every queued HIL datagram; own-ship states go to ``_pending``."""
        while True:
            data = self.hil.recv(0.0)
            if data is None:
                return
            now = time.monotonic_ns()
            for rec in self.hil_dec.feed_datagram(data):
                if isinstance(rec, OwnShipState):
                    if not self._plausible(rec):
                        self.implausible_frames += 1
                        continue
                    if rec.step <= self._last_step or any(
                        p.step == rec.step for p in self._pending
                    ):
                        self.repeated_frames += 1
                        if rec.step == self._last_step and self._last_act is not None:
                            # the plant re-sent the state we answered (start-up freewheel:
                            # our answer may have been lost): answer again, same bytes
                            self.hil.send(self._last_act)
                        continue
                    self._pending.append(rec)
                    self._last_rx_ns = now
                elif (
                    isinstance(rec, StatusText) and rec.src_system == self.s.mavlink.plant_system_id
                ):  # only the plant's own socket speaks for the plant (HilEndpoint checks it)
                    text = sanitize(rec.text)
                    if text.startswith(RUN_END_TEXT):
                        # acknowledged every time (the plant repeats it until it hears this)
                        self.hil.send(self.enc.statustext(RUN_END_ACK_TEXT, MAV_SEVERITY_INFO))
                        self.run_over = True
                        self.exit_reason = f"plant: {text}"
                        continue
                    self.plant_texts.append(text)
                    self._say(f"plant: {text}")
                    self.gcs.text(text, max(0, min(7, rec.severity)))
                elif isinstance(rec, StatusText):
                    self.foreign_texts += 1

    def _plausible(self, rec: OwnShipState) -> bool:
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
        if dk > self.max_step_jump or rec.time_us - ref.time_us != dk * self.period_us:
            return False
        if dk > 0:
            self._ref_own = rec
        return True

    def _wait_hil(self, timeout_s: float, spin_s: float | None = None) -> None:
        """Block at most ``timeout_s`` for HIL input (busy-polling for ``spin_s`` of it
        first; default: the lockstep spin), then drain it."""
        spin = self.spin_s if spin_s is None else spin_s
        socks: list[Any] = [self.hil, *self.gcs.sockets()]
        ready = wait_readable(socks, timeout_s, spin)
        if self.hil in ready:
            self._drain_hil()
        self.gcs.poll(ready)

    def _take_state(self) -> OwnShipState | None:
        """The oldest pending new state (lockstep) / the newest (realtime)."""
        if not self._pending:
            return None
        if self.mode == "lockstep":
            self._pending.sort(key=lambda s: s.step)
            return self._pending.pop(0)
        st = max(self._pending, key=lambda s: s.step)
        self.missed_ticks += len(self._pending) - 1
        self._pending.clear()
        return st

    # ------------------------------------------------------------------ ground station
    def _heartbeat_due(self) -> None:
        """Wall-clock duties of the ground-station side (``GroundStations.tick``)."""
        self.gcs.tick()

    # ------------------------------------------------------------------ one step
    def _step(self, own: OwnShipState, drogue_sample: Any) -> None:
        self.ex.step_begin()
        self._input_ns.append(self.ex._step_start_ns - self._last_rx_ns)
        drogue = None
        if drogue_sample is not None and drogue_sample.seq > self._last_drogue_seq:
            # every sample that came since the last step, up to the one picked, in order,
            # gated against our time and prediction (fcs.drogue_gate): one that follows
            # the real sample cannot hide it. A re-publication of one handed over is STALE.
            news = [
                x
                for x in self._drogue_sub.since(self._last_drogue_seq)
                if x.seq <= drogue_sample.seq
            ] or [drogue_sample]
            chosen = None
            for x in news:
                verdict = self.gate.check(x.state, own.time_us)
                if verdict.verdict is GateVerdict.EARLY:
                    break  # our state is late: this one and those after it, next step
                self._last_drogue_seq = x.seq
                if verdict.verdict is GateVerdict.ACCEPT:
                    chosen = x
                elif verdict.verdict is not GateVerdict.STALE:
                    self._drogue_rejected(verdict, own)
            if chosen is not None:
                drogue = chosen.state
                self._drogue_age_ns.append(time.monotonic_ns() - chosen.pub_mono_ns)
                self._drogue_lat_ns.append(chosen.latency_ns)
        cmd, tel = self.core.step(own, drogue, self.dt_s)
        if self._home_N_m is None:
            self._home_N_m = own.p_N_m  # where the FCS took over: HOME_POSITION
        self._last_act = self.enc.actuators(cmd, armed=True, lockstep=self.mode == "lockstep")
        self.hil.send(self._last_act)
        self._last_step_end_ns = self.ex.step_end(realtime=self.mode == "realtime")
        if self.mode == "realtime":
            self._watch_overruns()
        self._last_step = own.step
        self._last_own, self._last_cmd, self._last_tel = own, cmd, tel
        self._steps += 1
        self.gcs.settle()  # acknowledge the mode change this step carried (or not)
        self.gcs.on_step(self._steps, own, tel, self._view)
        collect_between_steps(self._steps)  # off the latency path: the actuator frame is out

    def _watch_overruns(self) -> None:
        """``OVERRUNS_IN_ROW`` steps in a row that ended past the next deadline: the FCS
        cannot keep its rate, so it says so and breaks away (failsafe table, docs/FAILSAFE.md)."""
        n = self.ex.stats.overruns
        self._overruns_in_row = self._overruns_in_row + 1 if n > self._overruns_seen else 0
        self._overruns_seen = n
        if self._overruns_in_row == OVERRUNS_IN_ROW:
            self._say(f"{OVERRUNS_IN_ROW} overruns in a row: BREAKAWAY")
            self.gcs.text("FCS overruns: BREAKAWAY", MAV_SEVERITY_WARNING)
            self.core.breakaway()

    def _drogue_rejected(self, r: GateResult, own: OwnShipState) -> None:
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
                self.gcs.text("FCS drogue implausible: BREAKAWAY", MAV_SEVERITY_WARNING)
            self.core.breakaway()

    def _drogue_for(self, own: OwnShipState, wait_s: float) -> Any:
        """The drogue sample to use with ``own``: when one is due at ``own.time_us``, wait
        at most ``wait_s`` for it; otherwise the newest there is (or None)."""
        sub = self._drogue_sub
        latest = sub.latest()
        if own.time_us % self.drogue_period_us:
            return latest
        deadline = time.monotonic() + wait_s
        # the due sample: stamped now, or (a tanker that stamps its samples with their
        # measurement time, a latency before it sends them) the first one newer than the last
        # used
        while latest is None or (
            latest.state.time_us < own.time_us and latest.seq <= self._last_drogue_seq
        ):
            left = deadline - time.monotonic()
            if left <= 0.0:
                self.drogue_timeouts += 1
                return latest
            latest = sub.wait_newer(latest.seq if latest else 0, min(left, 0.05))
            if latest is None:
                latest = sub.latest()
            if self._stop:
                return latest
        return latest

    # ------------------------------------------------------------------ loops
    def _wait_first_state(self) -> OwnShipState | None:
        t_end = time.monotonic() + self.startup_timeout_s
        while not self._stop:
            self._heartbeat_due()
            st = self._take_state()
            if st is not None:
                return st
            if time.monotonic() > t_end:
                raise LinkLostError(
                    f"no own-ship state from the plant within {self.startup_timeout_s:g} s "
                    f"(listening on udp {self.s.mavlink.host}:{self.s.mavlink.fcs_port})"
                )
            self._wait_hil(0.05)
        return None

    def _check_alive(self) -> None:
        self._drain_hil()  # what arrived while we were busy counts
        if self._pending or self.run_over:
            return
        # silence counts from the later of the last frame and the end of our own last step;
        # until the plant's first step is done (its first call may load or compile its
        # kernels) the start-up limit applies
        silent = time.monotonic_ns() - max(self._last_rx_ns, self._last_step_end_ns)
        limit = self.link_loss_ns if self._steps >= 2 else int(self.startup_timeout_s * NS_PER_S)
        if silent > limit:
            raise LinkLostError(
                f"plant dead: no own-ship state for {silent / 1e9:.2f} s "
                f"(limit {limit / 1e9:g} s) after step {self._last_step}"
            )

    def _run_lockstep(self) -> None:
        # a due drogue sample is published with its state; allow the link-loss time for it
        drogue_wait = self.link_loss_ns / NS_PER_S
        quiet_gc()  # before the first frame (link.shell)
        own = self._wait_first_state()
        while own is not None and not self._stop and not self.run_over:
            self.ex.tick_now()
            sample = self._drogue_for(own, drogue_wait if self._steps else self.startup_timeout_s)
            self._step(own, sample)
            own = None
            while own is None and not self._stop and not self.run_over:
                self._heartbeat_due()
                own = self._take_state()
                if own is None:
                    self._check_alive()
                    if not self._pending:
                        self._wait_hil(0.02)

    def _run_realtime(self) -> None:
        quiet_gc()
        first = self._wait_first_state()
        if first is None:
            return
        self._step(first, self._drogue_for(first, self.startup_timeout_s))
        # The plant starts its deadline grid when it has our answer to step 0: lock the
        # FCS grid to the arrival of step 1 (deadline = expected arrival - lead).
        own = None
        while own is None and not self._stop and not self.run_over:
            self._heartbeat_due()
            own = self._take_state()
            if own is None:
                self._check_alive()
                if not self._pending:
                    self._wait_hil(0.02)
        if own is None:
            return
        self.ex.start(self._last_rx_ns + self.ex.period_ns - self.rt_lead_ns)
        self._step(own, self._drogue_for(own, self.rt_drogue_wait_s))
        # a tick waits for its frame until 2 leads before the next deadline: a frame that a
        # plant or VM hiccup made late is answered when it comes, and the next tick finds
        # the next frame on time. (With half a period, a frame later than that was answered
        # at the next tick, and every frame after it waited a whole period, ~9 ms, until
        # the grid re-locked RELOCK_AFTER ticks later; measured 2 runs in 6.)
        budget_ns = self.ex.period_ns - 2 * self.rt_lead_ns
        poll: Callable[[float], None] = self._wait_hil
        while not self._stop and not self.run_over:
            wake = self.ex.wait_next(poll)
            self._heartbeat_due()
            own = self._take_state()
            while own is None and time.monotonic_ns() - wake < budget_ns and not self._stop:
                left_s = (budget_ns - (time.monotonic_ns() - wake)) / NS_PER_S
                self._wait_hil(left_s, self.rt_spin_s)
                own = self._take_state()
            if own is None:
                if self.run_over:
                    break
                self.missed_ticks += 1
                self._missed_run = True
                self._check_alive()
                continue
            self._phase_lock(wake)
            self._step(own, self._drogue_for(own, self.rt_drogue_wait_s))

    def _phase_lock(self, wake_ns: int) -> None:
        """Keep the frames arriving ``lead`` after our wake-up. A frame that waited more than
        ``RELOCK_EARLY_NS`` before the wake-up (the grid is late on the plant's), one that
        came more than that after ``lead`` (the grid is early), or ticks that found no
        frame, ``RELOCK_AFTER`` times in a row, move the grid so the next deadline is
        ``lead`` before the next expected frame."""
        early = self._last_rx_ns < wake_ns - RELOCK_EARLY_NS
        late = self._last_rx_ns > wake_ns + self.rt_lead_ns + RELOCK_EARLY_NS
        self._misaligned = self._misaligned + 1 if (early or late or self._missed_run) else 0
        self._missed_run = False
        if self._misaligned >= RELOCK_AFTER:
            self.ex.realign(self._last_rx_ns + self.ex.period_ns - self.rt_lead_ns)
            self._misaligned = 0
            self.relocks += 1

    def _on_signal(self, signum: int, frame: object) -> None:
        self._stop = True
        self.exit_reason = f"signal {signum}"

    def run(self) -> int:
        old = catch_stop_signals(self._on_signal)
        status = EXIT_OK
        try:
            self._drogue_sub = DrogueSubscriber(self.s.zenoh)
            self._say(
                f"{self.mode}, {self.core.params.outer.controller} controller, "
                f"{self.s.rates.fcs_hz} Hz; HIL udp "
                f"{self.s.mavlink.host}:{self.s.mavlink.fcs_port}, "
                f"GCS {self.s.mavlink.gcs_url}{', signed' if self.gcs.signed else ''}"
                + (
                    f", harness udpout:{self.s.mavlink.gcs_host}:{self.s.mavlink.harness_port}"
                    if self.s.mavlink.harness_port
                    else ""
                )
                + f", drogue {self.s.zenoh.fcs_connect} "
                f"{self.s.zenoh.drogue_key}"
            )
            self._heartbeat_due()
            if self.mode == "lockstep":
                self._run_lockstep()
            else:
                self._run_realtime()
            self.exit_reason = self.exit_reason or "stopped"
        except LinkLostError as exc:
            self.exit_reason = str(exc)
            # the ground station hears it at once, and the heartbeat goes on (CRITICAL)
            # until the process ends (CLOSE_TIMEOUT_S at most)
            self.critical = True
            self.gcs.text("FCS HIL link lost: stopping", MAV_SEVERITY_CRITICAL)
            self.gcs.text(f"FCS stopping: {exc}", MAV_SEVERITY_EMERGENCY)
            self.gcs.heartbeat_now(self._view)
            print(f"aar fcs: error: {exc}", file=self.log, flush=True)
            status = EXIT_LINK_LOST
        finally:
            gc.enable()
            restore_signals(old)
            publish_stats(self.stats_json(status), self.stats_path)
            if self._drogue_sub is not None and not close_bounded(
                self._drogue_sub.close, CLOSE_TIMEOUT_S, self._heartbeat_due
            ):
                self.close_timed_out = True
                self._say(f"zenoh did not close within {CLOSE_TIMEOUT_S:g} s: exiting anyway")
            self.hil.close()
            self.gcs.close()
        return status

    # ------------------------------------------------------------------ statistics
    def stats_json(self, status: int) -> str:
        """The statistics with the exit status as one line of strict JSON: a non-finite
        number (a diverged state's error) becomes null, so the file is always written (a
        NaN had made the dump raise: exit 1, a traceback and no statistics)."""
        return stats_line(self.stats(), status)

    def stats(self) -> dict[str, Any]:
        ages = self._drogue_age_ns
        tel = self._last_tel
        zc = self._drogue_sub.counts if self._drogue_sub is not None else None
        return {
            "process": "fcs",
            "mode": self.mode,
            "controller": self.core.params.outer.controller,
            "steps": self._steps,
            "last_step": self._last_step,
            "executive": self.ex.stats.summary(about_mean=self.mode == "lockstep"),
            "drogue_age_ms": {
                "n": len(ages),
                "p50": percentile_ms(ages, 50),
                "p99": percentile_ms(ages, 99),
                "p90": percentile_ms(ages, 90),
                "max": max(ages) / 1e6 if ages else 0.0,
            },
            "drogue_transport_ms": {
                "p50": percentile_ms(self._drogue_lat_ns, 50),
                "p90": percentile_ms(self._drogue_lat_ns, 90),
                "p99": percentile_ms(self._drogue_lat_ns, 99),
            },
            "input_ms": {
                "p50": percentile_ms(self._input_ns, 50),
                "p99": percentile_ms(self._input_ns, 99),
            },
            "repeated_frames": self.repeated_frames,
            "implausible_frames": self.implausible_frames,
            "missed_ticks": self.missed_ticks,
            "relocks": self.relocks,
            "drogue_timeouts": self.drogue_timeouts,
            "drogue_gate": self.gate.summary(),
            "hil_decoder": asdict(self.hil_dec.counts),
            "hil_auth": asdict(self.hil.counts),
            "gcs_decoder": asdict(self.gcs.links[0].dec.counts),
            "gcs_links": {link.name: link.stats() for link in self.gcs.links},
            "foreign_texts": self.foreign_texts,
            "gcs_losses": self.gcs.losses,
            "zenoh": asdict(zc) if zc is not None else None,
            "phase": tel.phase.name if tel is not None else None,
            "contact_error_m": tel.contact_error_m if tel is not None else None,
            "plant_texts": self.plant_texts[-5:],
            "exit_reason": self.exit_reason,
        }
