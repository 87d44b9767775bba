"""The flight-control process shell: ``FcsCore`` behind MAVLink and zenoh, paced by the
executive (``link.executive``).

Links (every endpoint, id and rate from ``link.settings``; wire formats in ``link``):

- HIL (plant -> FCS): one :class:`fcs.hil_link.HilLink`: own-ship state (ODOMETRY +
  DEBUG_FLOAT_ARRAY) on ``mavlink.fcs_port``; the FCS answers each with
  HIL_ACTUATOR_CONTROLS to ``mavlink.plant_port``. The plant's STATUSTEXT (its docking
  judgement) is forwarded to the ground station.
- Drogue telemetry (tanker -> FCS): one :class:`fcs.drogue_feed.DrogueFeed`: zenoh
  ``zenoh.drogue_key`` via :class:`link.zenoh_link.DrogueSubscriber`, gated
  (``fcs.drogue_gate``).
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
from fcs.drogue_feed import DrogueFeed
from fcs.gcs_link import (
    MAV_SEVERITY_CRITICAL,
    MAV_SEVERITY_EMERGENCY,
    MAV_STATE_CRITICAL,
    MAV_STATE_EMERGENCY,
    GroundStations,
    VehicleView,
)
from fcs.hil_link import HilLink
from link.executive import NS_PER_S, Executive, percentile_ms
from link.hil_auth import load_hil_secret
from link.mavlink_codec import (  # common.xml ids (docs/ICD.md)
    MAV_SEVERITY_WARNING,
    MAV_STATE_ACTIVE,
    MAV_STATE_STANDBY,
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
from link.udp import spin_allowed, wait_readable

#: realtime phase lock: re-lock the grid after this many misaligned ticks in a row, where a
#: frame that waited this long (ns) before the wake-up counts as misaligned (it adds that
#: much latency; the plant's own wake-up jitter is a fraction of it, docs/performance.md)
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
        ratio(r.fcs_hz, r.drogue_hz)  # refused unless an integer multiple (docs/design.md "Time")
        self.telemetry_every = ratio(r.fcs_hz, r.telemetry_hz)
        self.rt_lead_ns = int(rt_lead_ms * 1e6)
        self.rt_drogue_wait_s = rt_drogue_wait_ms * 1e-3
        self.spin_s, self.rt_spin_s = spin_seconds(
            mode, lockstep_spin_ms, realtime_spin_ms, spin_allowed()
        )

        secret = load_hil_secret(m, log=log) if isinstance(hil_secret, str) else hil_secret
        #: the plant side: the HIL socket, its frames and counters, the link-lost watch
        self.hil = HilLink(
            m,
            self.period_us,
            secret,
            startup_timeout_s=startup_timeout_s,
            on_text=self._plant_text,
            on_run_end=self._run_end,
        )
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
        #: the tanker side: the drogue subscription (opened in ``run``), its gate, counters
        self.drogue = DrogueFeed(
            settings,
            say=self._say,
            text=self.gcs.text,
            breakaway=lambda: self.core.breakaway(),
            stopped=lambda: self._stop,
        )
        self._home_N_m: tuple[float, float, float] | None = None

        self._stop = False
        self._last_tel: FcsTelemetry | None = None
        self._last_own: OwnShipState | None = None
        self._last_cmd: ActuatorCommand | None = None
        self._steps = 0
        self._input_ns: list[int] = []  # own-ship frame drained -> step begins
        self._overruns_seen = 0
        self._overruns_in_row = 0
        self.missed_ticks = 0
        self.relocks = 0
        self._misaligned = 0
        self._missed_run = False
        self.exit_reason = ""
        #: a zenoh close did not return within CLOSE_TIMEOUT_S: end with os._exit
        self.close_timed_out = False

    # ------------------------------------------------------------------ I/O helpers
    def _say(self, text: str) -> None:
        print(f"aar fcs: {text}", file=self.log, flush=True)

    def _plant_text(self, text: str, severity: int) -> None:
        """A plant STATUSTEXT (its docking judgement): logged and forwarded."""
        self._say(f"plant: {text}")
        self.gcs.text(text, severity)

    def _run_end(self, reason: str) -> None:
        self.exit_reason = reason

    def _flying(self) -> bool:
        """The FCS is flying the aircraft: it has answered the plant and the plant is not
        silent beyond the link-loss time."""
        if self._steps == 0:
            return False
        return self.hil.fresh()

    def _view(self) -> VehicleView:
        tel, own, cmd = self._last_tel, self._last_own, self._last_cmd
        phase = tel.phase if tel is not None else RefuelPhase.STANDBY
        flying = self._flying()
        drogue_ok = (
            tel is not None
            and tel.drogue_age_s is not None
            and tel.drogue_age_s <= self.core.params.modes.drogue_timeout_s
        )
        if self.hil.lost:  # the HIL link is lost: CRITICAL until the process ends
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
            errors_comm=self.hil.dec.counts.dropped,
            plant_ok=flying,
            drogue_ok=drogue_ok,
            home_N_m=self._home_N_m,
        )

    def _wait_hil(self, timeout_s: float, spin_s: float | None = None) -> None:
        """Block at most ``timeout_s`` for HIL input (busy-polling for ``spin_s`` of it
        first; default: the lockstep spin), then drain it."""
        spin = self.spin_s if spin_s is None else spin_s
        socks: list[Any] = [self.hil.ep, *self.gcs.sockets()]
        ready = wait_readable(socks, timeout_s, spin)
        if self.hil.ep in ready:
            self.hil.drain()
        self.gcs.poll(ready)

    def _take_state(self) -> OwnShipState | None:
        """The oldest pending new state (lockstep) / the newest (realtime)."""
        st, passed = self.hil.take(newest=self.mode == "realtime")
        self.missed_ticks += passed
        return st

    # ------------------------------------------------------------------ ground station
    def _heartbeat_due(self) -> None:
        """Wall-clock duties of the ground-station side (``GroundStations.tick``)."""
        self.gcs.tick()

    # ------------------------------------------------------------------ one step
    def _step(self, own: OwnShipState, drogue_sample: Any) -> None:
        self.ex.step_begin()
        self._input_ns.append(self.ex._step_start_ns - self.hil.last_rx_ns)
        drogue = self.drogue.take(own, drogue_sample)
        cmd, tel = self.core.step(own, drogue, self.dt_s)
        if self._home_N_m is None:
            self._home_N_m = own.p_N_m  # where the FCS took over: HOME_POSITION
        self.hil.answer(own, cmd, lockstep=self.mode == "lockstep")
        self.hil.step_ended(self.ex.step_end(realtime=self.mode == "realtime"))
        if self.mode == "realtime":
            self._watch_overruns()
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
        self.hil.check_alive(self._steps)

    def _run_lockstep(self) -> None:
        # a due drogue sample is published with its state; allow the link-loss time for it
        drogue_wait = self.hil.link_loss_ns / NS_PER_S
        quiet_gc()  # before the first frame (link.shell)
        own = self._wait_first_state()
        while own is not None and not self._stop and not self.hil.run_over:
            self.ex.tick_now()
            sample = self.drogue.sample_for(
                own, drogue_wait if self._steps else self.startup_timeout_s
            )
            self._step(own, sample)
            own = None
            while own is None and not self._stop and not self.hil.run_over:
                self._heartbeat_due()
                own = self._take_state()
                if own is None:
                    self._check_alive()
                    if not self.hil.pending:
                        self._wait_hil(0.02)

    def _run_realtime(self) -> None:
        quiet_gc()
        first = self._wait_first_state()
        if first is None:
            return
        self._step(first, self.drogue.sample_for(first, self.startup_timeout_s))
        # The plant starts its deadline grid when it has our answer to step 0: lock the
        # FCS grid to the arrival of step 1 (deadline = expected arrival - lead).
        own = None
        while own is None and not self._stop and not self.hil.run_over:
            self._heartbeat_due()
            own = self._take_state()
            if own is None:
                self._check_alive()
                if not self.hil.pending:
                    self._wait_hil(0.02)
        if own is None:
            return
        self.ex.start(self.hil.last_rx_ns + self.ex.period_ns - self.rt_lead_ns)
        self._step(own, self.drogue.sample_for(own, self.rt_drogue_wait_s))
        # a tick waits for its frame until 2 leads before the next deadline: a frame that a
        # plant or VM hiccup made late is answered when it comes, and the next tick finds
        # the next frame on time. (With half a period, a frame later than that was answered
        # at the next tick, and every frame after it waited a whole period, ~9 ms, until
        # the grid re-locked RELOCK_AFTER ticks later; measured 2 runs in 6.)
        budget_ns = self.ex.period_ns - 2 * self.rt_lead_ns
        poll: Callable[[float], None] = self._wait_hil
        while not self._stop and not self.hil.run_over:
            wake = self.ex.wait_next(poll)
            self._heartbeat_due()
            own = self._take_state()
            while own is None and time.monotonic_ns() - wake < budget_ns and not self._stop:
                left_s = (budget_ns - (time.monotonic_ns() - wake)) / NS_PER_S
                self._wait_hil(left_s, self.rt_spin_s)
                own = self._take_state()
            if own is None:
                if self.hil.run_over:
                    break
                self.missed_ticks += 1
                self._missed_run = True
                self._check_alive()
                continue
            self._phase_lock(wake)
            self._step(own, self.drogue.sample_for(own, self.rt_drogue_wait_s))

    def _phase_lock(self, wake_ns: int) -> None:
        """Keep the frames arriving ``lead`` after our wake-up. A frame that waited more than
        ``RELOCK_EARLY_NS`` before the wake-up (the grid is late on the plant's), one that
        came more than that after ``lead`` (the grid is early), or ticks that found no
        frame, ``RELOCK_AFTER`` times in a row, move the grid so the next deadline is
        ``lead`` before the next expected frame."""
        early = self.hil.last_rx_ns < wake_ns - RELOCK_EARLY_NS
        late = self.hil.last_rx_ns > wake_ns + self.rt_lead_ns + RELOCK_EARLY_NS
        self._misaligned = self._misaligned + 1 if (early or late or self._missed_run) else 0
        self._missed_run = False
        if self._misaligned >= RELOCK_AFTER:
            self.ex.realign(self.hil.last_rx_ns + self.ex.period_ns - self.rt_lead_ns)
            self._misaligned = 0
            self.relocks += 1

    def _on_signal(self, signum: int, frame: object) -> None:
        self._stop = True
        self.exit_reason = f"signal {signum}"

    def run(self) -> int:
        old = catch_stop_signals(self._on_signal)
        status = EXIT_OK
        try:
            self.drogue.open()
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
            self.hil.linger_for_run_end()
            self.exit_reason = self.exit_reason or "stopped"
        except LinkLostError as exc:
            self.exit_reason = str(exc)
            # the ground station hears it at once, and the heartbeat goes on (CRITICAL)
            # until the process ends (CLOSE_TIMEOUT_S at most)
            self.hil.lost = True
            self.gcs.text("FCS HIL link lost: stopping", MAV_SEVERITY_CRITICAL)
            self.gcs.text(f"FCS stopping: {exc}", MAV_SEVERITY_EMERGENCY)
            self.gcs.heartbeat_now(self._view)
            print(f"aar fcs: error: {exc}", file=self.log, flush=True)
            status = EXIT_LINK_LOST
        finally:
            gc.enable()
            restore_signals(old)
            publish_stats(self.stats_json(status), self.stats_path)
            if not self.drogue.close(CLOSE_TIMEOUT_S, self._heartbeat_due):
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
        d, h = self.drogue, self.hil
        ages = d.age_ns
        tel = self._last_tel
        zc = d.sub.counts if d.sub is not None else None
        return {
            "process": "fcs",
            "mode": self.mode,
            "controller": self.core.params.outer.controller,
            "steps": self._steps,
            "last_step": h.last_step,
            "executive": self.ex.stats.summary(about_mean=self.mode == "lockstep"),
            "drogue_age_ms": {
                "n": len(ages),
                "p50": percentile_ms(ages, 50),
                "p99": percentile_ms(ages, 99),
                "p90": percentile_ms(ages, 90),
                "max": max(ages) / 1e6 if ages else 0.0,
            },
            "drogue_transport_ms": {
                "p50": percentile_ms(d.latency_ns, 50),
                "p90": percentile_ms(d.latency_ns, 90),
                "p99": percentile_ms(d.latency_ns, 99),
            },
            "input_ms": {
                "p50": percentile_ms(self._input_ns, 50),
                "p99": percentile_ms(self._input_ns, 99),
            },
            "repeated_frames": h.repeated_frames,
            "implausible_frames": h.implausible_frames,
            "missed_ticks": self.missed_ticks,
            "relocks": self.relocks,
            "drogue_timeouts": d.timeouts,
            "drogue_gate": d.gate.summary(),
            "hil_decoder": asdict(h.dec.counts),
            "hil_auth": asdict(h.ep.counts),
            "gcs_decoder": asdict(self.gcs.links[0].dec.counts),
            "gcs_links": {link.name: link.stats() for link in self.gcs.links},
            "foreign_texts": h.foreign_texts,
            "gcs_losses": self.gcs.losses,
            "zenoh": asdict(zc) if zc is not None else None,
            "phase": tel.phase.name if tel is not None else None,
            "contact_error_m": tel.contact_error_m if tel is not None else None,
            "plant_texts": h.plant_texts[-5:],
            "exit_reason": self.exit_reason,
        }
