"""One ground-station link of the FCS (MAVLink 2 over UDP): what a ground station sees of the
vehicle and what it may do. :class:`GcsLink` is the protocol side of one link;
:class:`GroundStations` holds the FCS's links (the user's ground station and the harness's,
each with its own socket, encoder, sequence numbers and signing stream), their
:class:`ModeArbiter` and the ground-station-lost watch. The FCS process (``fcs.service``)
owns one, feeds it a :class:`VehicleView` and steps the core. :class:`ModeArbiter` turns mode
commands into core requests and acknowledges each one after the step that carried it out (or
did not).

References: MAVLink common.xml (messages, MAV_CMD, MAV_RESULT), the MAVLink command,
parameter, message-interval, time-sync and signing protocols (mavlink.io guide),
docs/mavlink_zenoh.md §1.5 (what the FCS answers). The full table of what is answered and how:
docs/ICD.md ("Ground station").

Modes. The refuelling phases are MAVLink custom modes ``CUSTOM_MODE_BASE + RefuelPhase``
(0xAA0000 + 0..5: exact in the float32 of a command parameter, and none of ArduPilot's or
PX4's mode numbers, so a client's "ALT_HOLD" or "HOLD" can never name one).
``MAV_CMD_DO_SET_MODE`` is accepted only as param1 with MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
param2 a selectable custom mode (STATION_KEEP, APPROACH, BREAKAWAY) and param3 (custom
submode) 0; any other encoding is DENIED. pymavlink's common dialect has no standard-modes
messages (AVAILABLE_MODES, CURRENT_MODE), so the names are documented instead (docs/ICD.md)
and taught to MAVProxy by ``tools/mavproxy_aar.py``.

Acknowledgements. Every COMMAND_LONG / COMMAND_INT addressed to the FCS from a permitted
sender gets exactly one COMMAND_ACK: ACCEPTED only for what happens (a mode change is
acknowledged after the FCS step that made it, from the phase that step left), otherwise
TEMPORARILY_REJECTED or DENIED with the reason as a STATUSTEXT, UNSUPPORTED for a command the
FCS does not implement. One mode change is in flight at a time.

Authority. With a signing secret, a frame counts only if its signature is good and not
replayed (``link.signing.Verifier``); every other frame is dropped and counted by verdict,
and a rate-limited STATUSTEXT says so. Without a secret, commands and parameter writes are
taken only from the allow-listed system ids (reads from anyone). While APPROACH or CONTACT
is under way every parameter is locked (each one changes what the approach flies), and the
safety-relevant ones (outer-loop gains, probe-tip estimate, drogue timeout) may be written
only within :func:`write_envelope` of the values the FCS started with.

Load. A link decodes at most ``MAX_RX_PER_S`` frames a second and ``MAX_RX_PER_POLL`` at a
time (the rest wait in, or overflow, the socket's buffer), a PARAM_REQUEST_LIST being
answered is not restarted and a new one starts at most every ``PARAM_LIST_MIN_S``; the list
goes out ``PARAM_BURST`` values per poll.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from pymavlink.dialects.v20 import common as mavlink

from fcs.params import ParamEntry, param_kind
from link import signing
from link.mavlink_codec import (
    CommandInt,
    CommandLong,
    FtpFrame,
    Heartbeat,
    MavlinkDecoder,
    MavlinkEncoder,
    MissionRequestList,
    ParamRequestList,
    ParamRequestRead,
    ParamSet,
    Ping,
    SetMode,
    Timesync,
    int_param_from_wire,
    is_for,
)
from link.messages import OwnShipState, RefuelPhase
from link.params import ParamError
from link.settings import GeoReference, MavlinkSettings, RateSettings
from link.udp import UdpEndpoint

if TYPE_CHECKING:
    from fcs.core import FcsTelemetry

CUSTOM_MODE_BASE = 0xAA0000
#: phases a ground station may select, and the core request that selects each
SELECTABLE: dict[RefuelPhase, str] = {
    RefuelPhase.STATION_KEEP: "arm",
    RefuelPhase.APPROACH: "approach",
    RefuelPhase.BREAKAWAY: "breakaway",
}
#: the phases in which parameters are locked
LOCKED_PHASES = (RefuelPhase.APPROACH, RefuelPhase.CONTACT)
#: what a ground station may write, about the values the FCS started with (narrower than the
#: parameter file's bounds): outer-loop gains within GAIN_RATIO of their start values, the
#: probe-tip estimate within PROBE_DELTA_M, the drogue timeout at most the link-loss limit.
#: Measured in-process (tools.closed_loop, seed 0 runs 0-2, both controllers, every corner
#: of KP and KD x0.7 / x1.4 with PRB_Y and PRB_Z +-0.15 m together: 48 dockings): all
#: docked, error 0.08-0.37 m, against 0.43-0.5 m at KP x2 with KD x0.5 alone and 0.5 m for a
#: 0.5 m probe error (in-bounds writes outside it missed by 0.99 m to 17.5 m when it was found).
GAIN_RATIO = (0.7, 1.4)
GAIN_IDS = ("OL_KP_X", "OL_KP_Y", "OL_KP_Z", "OL_KD_X", "OL_KD_Y", "OL_KD_Z")
PROBE_DELTA_M = 0.15
PROBE_IDS = ("PRB_X", "PRB_Y", "PRB_Z")
DROGUE_TIMEOUT_MAX_S = 1.0  # link.settings: a link is lost after at most 1 s

MAX_RX_PER_S = 1000
MAX_RX_PER_POLL = 32
#: and at most this many bytes per poll: splitting junk into frames costs time per byte
#: (``aar bench link hostile`` prints it), so a poll stays bounded whatever arrives
MAX_RX_BYTES_PER_POLL = 16384
PARAM_BURST = 10
PARAM_LIST_MIN_S = 0.5
#: rate limits of STATUSTEXTs per link (burst, then one per this many s): the reasons of
#: refused commands and parameter writes; the summaries of frames refused for authority
TEXT_BURST, TEXT_EVERY_S = 10, 0.2
REJECT_BURST, REJECT_EVERY_S = 2, 2.0
#: a mode change not settled by a step within this time is withdrawn and rejected
MODE_SETTLE_S = 0.5
#: SET_MESSAGE_INTERVAL bounds (simulation time; the streams are decimations of FCS steps)
MIN_INTERVAL_US = 20_000
MAX_INTERVAL_US = 10_000_000

R = mavlink  # common.xml numbers
MAV_CMD_DO_SET_MODE = R.MAV_CMD_DO_SET_MODE
MAV_CMD_COMPONENT_ARM_DISARM = R.MAV_CMD_COMPONENT_ARM_DISARM
MAV_CMD_REQUEST_MESSAGE = R.MAV_CMD_REQUEST_MESSAGE
MAV_CMD_SET_MESSAGE_INTERVAL = R.MAV_CMD_SET_MESSAGE_INTERVAL
MAV_CMD_GET_MESSAGE_INTERVAL = R.MAV_CMD_GET_MESSAGE_INTERVAL
MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES = R.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
MAV_STATE_CRITICAL = R.MAV_STATE_CRITICAL
MAV_STATE_EMERGENCY = R.MAV_STATE_EMERGENCY
MAV_SEVERITY_EMERGENCY = R.MAV_SEVERITY_EMERGENCY
MAV_SEVERITY_CRITICAL = R.MAV_SEVERITY_CRITICAL
CAPABILITIES = (
    R.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | R.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | R.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
)
#: integer parameters go out as INT32 (what MAVSDK's get_param_int reads)
INT_PARAM_TYPE = R.MAV_PARAM_TYPE_INT32
_INT_TYPES = (
    R.MAV_PARAM_TYPE_UINT8, R.MAV_PARAM_TYPE_INT8, R.MAV_PARAM_TYPE_UINT16,
    R.MAV_PARAM_TYPE_INT16, R.MAV_PARAM_TYPE_UINT32, R.MAV_PARAM_TYPE_INT32,
)  # fmt: skip
#: sensors reported absent yet "healthy" so ground stations do not flag them (ArduPilot
#: does the same); geofence, terrain, logging, magnetometer, airspeed: not modelled
_ABSENT_OK = (
    R.MAV_SYS_STATUS_GEOFENCE | R.MAV_SYS_STATUS_TERRAIN | R.MAV_SYS_STATUS_LOGGING
    | R.MAV_SYS_STATUS_SENSOR_3D_MAG | R.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
)  # fmt: skip
#: own-ship state from the plant link: inertial, attitude, GPS-style position
_PLANT_BITS = (
    R.MAV_SYS_STATUS_SENSOR_3D_GYRO | R.MAV_SYS_STATUS_SENSOR_3D_ACCEL | R.MAV_SYS_STATUS_AHRS
    | R.MAV_SYS_STATUS_SENSOR_GPS
)  # fmt: skip
#: the FCS's own control functions (enabled while it flies the aircraft)
_CONTROL_BITS = (
    R.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL | R.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | R.MAV_SYS_STATUS_SENSOR_Z_ALTITUDE_CONTROL | R.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
)  # fmt: skip
#: drogue telemetry (the relative-position sensor of refuelling): VISION_POSITION's bit
DROGUE_BIT = R.MAV_SYS_STATUS_SENSOR_VISION_POSITION
#: message signing on this link and healthy (no rejection in the last second):
#: MAV_SYS_STATUS_PREARM_CHECK's bit is the closest common.xml has; documented in the ICD
SIGNING_BIT = R.MAV_SYS_STATUS_PREARM_CHECK


def custom_mode(phase: RefuelPhase) -> int:
    """The MAVLink custom mode of a phase (HEARTBEAT.custom_mode, DO_SET_MODE param2)."""
    return CUSTOM_MODE_BASE + int(phase)


def phase_of(mode: float) -> RefuelPhase | None:
    """The phase a custom-mode number names, or None."""
    if not math.isfinite(mode) or mode != int(mode):
        return None
    k = int(mode) - CUSTOM_MODE_BASE
    return RefuelPhase(k) if 0 <= k <= max(RefuelPhase) else None


def write_envelope(params: Any) -> dict[str, tuple[float, float]]:
    """The ground-station write bounds about ``params`` (an ``FcsParams``): see GAIN_RATIO."""
    env: dict[str, tuple[float, float]] = {}
    for pid in GAIN_IDS:
        v = params.get(pid)
        env[pid] = (v * GAIN_RATIO[0], v * GAIN_RATIO[1])
    for pid in PROBE_IDS:
        v = params.get(pid)
        env[pid] = (v - PROBE_DELTA_M, v + PROBE_DELTA_M)
    env["MD_DRG_TMO"] = (0.0, DROGUE_TIMEOUT_MAX_S)
    return env


def sanitize(text: str, limit: int = 200) -> str:
    """Printable ASCII only (anything else, terminal escapes included, becomes '?')."""
    return "".join(c if " " <= c <= "~" else "?" for c in text[:limit])


@dataclass(frozen=True, slots=True)
class VehicleView:
    """What a ground-station link reports, as the FCS process sees it now."""

    time_boot_ms: int  # since the FCS started (docs/ICD.md)
    flying: bool  # the FCS is answering the plant: it flies the aircraft
    phase: RefuelPhase
    system_status: int  # MAV_STATE_*
    own: OwnShipState | None
    throttle_pct: float = 0.0
    docking_error_m: float = 0.0
    closure_m_s: float = 0.0
    load_pct: float = 0.0
    errors_comm: int = 0
    plant_ok: bool = False
    drogue_ok: bool = False
    home_N_m: tuple[float, float, float] | None = None


@dataclass
class _Pending:
    target: RefuelPhase
    ack: Callable[[int, str], None]
    t_ns: int


class ModeArbiter:
    """Mode changes through the core, one at a time, each acknowledged after the step that
    carried it. ``core``: an object with ``state.phase``, ``arm()``, ``approach()``,
    ``breakaway()`` (``fcs.core.FcsCore``)."""

    def __init__(self, core: Any, clock: Callable[[], int] = time.monotonic_ns) -> None:
        self.core = core
        self._clock = clock
        self._pending: _Pending | None = None

    @property
    def busy(self) -> bool:
        return self._pending is not None

    def request(
        self, target: RefuelPhase, flying: bool, ack: Callable[[int, str], None]
    ) -> tuple[int, str] | None:
        """An immediate (result, reason), or None when ``ack`` will be called later."""
        phase = self.core.state.phase
        if target not in SELECTABLE:
            return R.MAV_RESULT_DENIED, f"mode {target.name} is not selectable"
        if not flying:
            return R.MAV_RESULT_TEMPORARILY_REJECTED, "not flying (no own-ship state)"
        if self._pending is not None:
            return R.MAV_RESULT_TEMPORARILY_REJECTED, "another mode change is in progress"
        if target == phase:
            return R.MAV_RESULT_ACCEPTED, ""
        req = SELECTABLE[target]
        if target == RefuelPhase.STATION_KEEP and phase != RefuelPhase.STANDBY:
            return (
                R.MAV_RESULT_TEMPORARILY_REJECTED,
                f"STATION_KEEP is entered from STANDBY, not {phase.name}",
            )
        ok = getattr(self.core, req)()
        if not ok:
            return R.MAV_RESULT_TEMPORARILY_REJECTED, f"{target.name} not possible in {phase.name}"
        self._pending = _Pending(target, ack, self._clock())
        return None

    def settle(self) -> None:
        """After a core step: acknowledge the pending change from the phase it left."""
        p = self._pending
        if p is None:
            return
        self._pending = None
        phase = self.core.state.phase
        done = {
            RefuelPhase.STATION_KEEP: (RefuelPhase.STATION_KEEP, RefuelPhase.APPROACH),
            RefuelPhase.APPROACH: (RefuelPhase.APPROACH, RefuelPhase.CONTACT),
            RefuelPhase.BREAKAWAY: (RefuelPhase.BREAKAWAY,),
        }[p.target]
        if phase in done:
            p.ack(R.MAV_RESULT_ACCEPTED, "")
        else:
            p.ack(R.MAV_RESULT_TEMPORARILY_REJECTED, f"{p.target.name} did not take ({phase.name})")

    def expire(self) -> None:
        """Withdraw a change no step has carried out within MODE_SETTLE_S (the plant went
        quiet): the core's request is dropped and the change rejected."""
        p = self._pending
        if p is None or self._clock() - p.t_ns < MODE_SETTLE_S * 1e9:
            return
        from dataclasses import replace

        self.core.state = replace(self.core.state, pending=())
        self._pending = None
        p.ack(R.MAV_RESULT_TEMPORARILY_REJECTED, f"{p.target.name}: no FCS step to carry it")


class _Bucket:
    """Token bucket: ``rate`` per second, at most ``burst`` saved."""

    def __init__(self, rate: float, burst: float, clock: Callable[[], int]) -> None:
        self.rate, self.burst, self._clock = rate, burst, clock
        self.tokens = burst
        self._t = clock()

    def take(self, n: float = 1.0) -> bool:
        self.refill()
        if self.tokens >= n:
            self.tokens -= n
            return True
        return False

    def refill(self) -> float:
        now = self._clock()
        self.tokens = min(self.burst, self.tokens + (now - self._t) * 1e-9 * self.rate)
        self._t = now
        return self.tokens


@dataclass
class LinkCounts:
    """What one ground-station link did (in the FCS's statistics)."""

    frames_in: int = 0
    commands: int = 0
    acks: dict[str, int] = field(default_factory=dict)
    param_sets: int = 0
    param_sets_refused: int = 0
    param_lists: int = 0
    param_lists_ignored: int = 0
    not_allowed: int = 0  # commands/param writes from ids outside the allow-list (ignored)
    not_for_us: int = 0
    texts: int = 0
    texts_suppressed: int = 0
    rx_deferred_polls: int = 0  # polls that left frames waiting (budget spent)


class GcsLink:
    """One ground-station link (see module doc).

    ``ep``: the bound socket, ``ep.remote`` the ground station (udpout); ``enc``: this
    link's own encoder (its own sequence numbers); ``params``: callable returning the
    current ``FcsParams``; ``set_param(pid, value) -> float`` applies a write (ParamError
    when refused); ``view``: callable returning the current :class:`VehicleView`.
    """

    def __init__(
        self,
        name: str,
        ep: UdpEndpoint,
        enc: MavlinkEncoder,
        *,
        params: Callable[[], Any],
        set_param: Callable[[str, float], float],
        view: Callable[[], VehicleView],
        arbiter: ModeArbiter,
        geo: GeoReference,
        allowed_ids: Sequence[int] = (255, 245),
        secret: bytes | None = None,
        link_id: int = 0,
        heartbeat_hz: int = 1,
        telemetry_every: int = 10,
        period_us: int = 10_000,
        version: tuple[int, int, int] = (0, 1, 0),
        log: Callable[[str], None] | None = None,
        clock: Callable[[], int] = time.monotonic_ns,
    ) -> None:
        self.name = name
        self.ep = ep
        self.enc = enc
        self._params, self._set_param, self._view = params, set_param, view
        self.arbiter = arbiter
        self.geo = geo
        self.allowed = frozenset(allowed_ids)
        self.signer = signing.Signer(secret, link_id) if secret is not None else None
        self.verifier = signing.Verifier(secret) if secret is not None else None
        self.dec = MavlinkDecoder()
        self._clock = clock
        self._log = log
        self.c = LinkCounts()
        self._rx = _Bucket(MAX_RX_PER_S, MAX_RX_PER_S / 10, clock)
        self._texts = _Bucket(1.0 / TEXT_EVERY_S, TEXT_BURST, clock)
        self._reject_texts = _Bucket(1.0 / REJECT_EVERY_S, REJECT_BURST, clock)
        self._hb_period_ns = 1_000_000_000 // heartbeat_hz
        self._last_hb_ns = -(10**18)
        self._plist_next: int | None = None
        self._plist_start_ns = -(10**18)
        self._plist_target = (0, 0)
        self._version = version
        self._period_us = period_us
        # streams: message id -> every N FCS steps (0 = off)
        self._default_every = {
            R.MAVLINK_MSG_ID_SYS_STATUS: telemetry_every,
            R.MAVLINK_MSG_ID_ATTITUDE: telemetry_every,
            R.MAVLINK_MSG_ID_LOCAL_POSITION_NED: telemetry_every,
            R.MAVLINK_MSG_ID_GLOBAL_POSITION_INT: telemetry_every,
            R.MAVLINK_MSG_ID_VFR_HUD: telemetry_every,
            R.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT: telemetry_every,
            R.MAVLINK_MSG_ID_GPS_RAW_INT: telemetry_every,
            R.MAVLINK_MSG_ID_EXTENDED_SYS_STATE: telemetry_every,
            R.MAVLINK_MSG_ID_HOME_POSITION: 10 * telemetry_every,
        }
        self.every = dict(self._default_every)
        self.envelope = write_envelope(params())
        self._rejected_since_text: dict[str, int] = {}
        self._last_reject_ns = -(10**18)
        self._peer_sysids: set[int] = set()
        self.unsupported: set[int] = set()  # command ids answered UNSUPPORTED
        #: when a ground station this link takes commands from was last heard (HEARTBEAT;
        #: None: never), for the ground-station-lost failsafe (fcs.service)
        self.gcs_heard_ns: int | None = None

    # ------------------------------------------------------------------ sending
    def send(self, data: bytes) -> None:
        if self.signer is not None:
            data = self.signer.sign_all(data)
        self.ep.send(data)

    def text(
        self, text: str, severity: int = R.MAV_SEVERITY_INFO, *, limited: bool = False
    ) -> None:
        """STATUSTEXT (sanitised); ``limited``: subject to the per-link rate limit."""
        if limited and not self._texts.take():
            self.c.texts_suppressed += 1
            return
        self.c.texts += 1
        self.send(self.enc.statustext(sanitize(text), severity))

    # ------------------------------------------------------------------ polling
    def sockets(self) -> list[UdpEndpoint]:
        """The socket to wait on, or none while the receive budget is spent (so a flood
        cannot keep the FCS's wait loop spinning)."""
        return [self.ep] if self._rx.refill() >= 1.0 else []

    def poll(self) -> None:
        """Decode and answer what has arrived (within the budget)."""
        n = 0
        nbytes = 0
        while n < MAX_RX_PER_POLL and nbytes < MAX_RX_BYTES_PER_POLL:
            if not self._rx.take():
                break
            data = self.ep.recv(0.0)
            if data is None:
                self._rx.tokens += 1.0
                return
            n += 1
            nbytes += min(len(data), self.dec.max_datagram_bytes + 1)
            self._datagram(data)
        self.c.rx_deferred_polls += 1

    def _datagram(self, data: bytes) -> None:
        if len(data) > self.dec.max_datagram_bytes:
            # bounded work per datagram: too big to be ours, dropped unread before the split
            # (the decoder counts it ``oversize``, as every other endpoint's does)
            self.dec.feed_datagram(data)
            return
        for frame in signing.split_frames(data):
            verdict = self.verifier.check(frame) if self.verifier is not None else None
            recs = self.dec.feed_datagram(frame)
            if verdict is not None and verdict is not signing.Verdict.OK:
                if recs:
                    self._rejected(verdict.name.lower(), recs[0])
                continue
            for rec in recs:
                self.c.frames_in += 1
                self._record(rec, verdict is signing.Verdict.OK)

    def _rejected(self, why: str, rec: Any) -> None:
        self._rejected_since_text[why] = self._rejected_since_text.get(why, 0) + 1
        self._last_reject_ns = self._clock()
        if self._reject_texts.take():
            parts = ", ".join(f"{n} {k}" for k, n in sorted(self._rejected_since_text.items()))
            src = getattr(rec, "src_system", "?")
            self.text(f"REJECTED {parts} (last from {src})", R.MAV_SEVERITY_WARNING)
            self._rejected_since_text.clear()
        else:
            self.c.texts_suppressed += 1

    def _permitted(self, rec: Any, signed_ok: bool) -> bool:
        """May this sender command or write? (Reads pass: signing already filtered.)"""
        if self.verifier is not None:
            return signed_ok
        if rec.src_system in self.allowed:
            return True
        self.c.not_allowed += 1
        self._rejected("from an id outside the allow-list", rec)
        return False

    def _record(self, rec: Any, signed_ok: bool) -> None:
        view_ids = (self.enc.system_id, self.enc.component_id)
        if isinstance(rec, Heartbeat):
            self._peer_sysids.add(rec.src_system)
            if signed_ok if self.verifier is not None else rec.src_system in self.allowed:
                self.gcs_heard_ns = self._clock()
            return
        if not is_for(rec, *view_ids):
            self.c.not_for_us += 1
            return
        if isinstance(rec, CommandLong | CommandInt):
            if self._permitted(rec, signed_ok):
                self._command(rec)
        elif isinstance(rec, SetMode):
            if self._permitted(rec, signed_ok):
                self._set_mode_message(rec)
        elif isinstance(rec, ParamSet):
            if self._permitted(rec, signed_ok):
                self._param_set(rec)
        elif isinstance(rec, ParamRequestList):
            self._param_list_request(rec)
        elif isinstance(rec, ParamRequestRead):
            self._param_read(rec.param_id, rec.param_index, rec.src_system, rec.src_component)
        elif isinstance(rec, Timesync):
            if rec.tc1 == 0:
                self.send(self.enc.timesync(self._boot_ns(), rec.ts1))
        elif isinstance(rec, Ping):
            if rec.target_system == 0 and rec.target_component == 0:
                self.send(self.enc.ping(rec.time_usec, rec.seq, rec.src_system, rec.src_component))
        elif isinstance(rec, FtpFrame):
            self.send(self.enc.ftp_nak(rec))
        elif isinstance(rec, MissionRequestList):
            self.send(
                self.enc.mission_count(rec.src_system, rec.src_component, 0, rec.mission_type)
            )

    def _boot_ns(self) -> int:
        return self._view().time_boot_ms * 1_000_000

    # ------------------------------------------------------------------ parameters
    def _entries(self) -> list[ParamEntry]:
        return list(self._params().param_list())

    def _param_out(self, e: ParamEntry, index: int, count: int) -> bytes:
        if param_kind(e.param_id) in ("bool", "controller", "int"):
            return self.enc.param_value_typed(
                e.param_id, int(e.value), INT_PARAM_TYPE, index, count
            )
        return self.enc.param_value(e.param_id, e.value, index, count)

    def _param_list_request(self, rec: ParamRequestList) -> None:
        now = self._clock()
        if self._plist_next is not None or now - self._plist_start_ns < PARAM_LIST_MIN_S * 1e9:
            self.c.param_lists_ignored += 1
            return
        self.c.param_lists += 1
        self._plist_next = 0
        self._plist_start_ns = now

    def _param_stream(self) -> None:
        if self._plist_next is None:
            return
        plist = self._entries()
        i0 = self._plist_next
        i1 = min(len(plist), i0 + PARAM_BURST)
        self.send(b"".join(self._param_out(plist[i], i, len(plist)) for i in range(i0, i1)))
        self._plist_next = None if i1 >= len(plist) else i1

    def _param_read(self, param_id: str, index: int, sys: int, comp: int) -> None:
        plist = self._entries()
        for i, e in enumerate(plist):
            if (index >= 0 and i == index) or (index < 0 and e.param_id == param_id):
                self.send(self._param_out(e, i, len(plist)))
                return
        self.send(
            self.enc.param_error(sys, comp, param_id, index, R.MAV_PARAM_ERROR_DOES_NOT_EXIST)
        )

    def _param_set(self, rec: ParamSet) -> None:
        self.c.param_sets += 1
        pid = rec.param_id
        plist = self._entries()
        idx = next((i for i, e in enumerate(plist) if e.param_id == pid), -1)
        if idx < 0:
            self.c.param_sets_refused += 1
            self.send(
                self.enc.param_error(
                    rec.src_system, rec.src_component, pid, -1, R.MAV_PARAM_ERROR_DOES_NOT_EXIST
                )
            )
            self.text(f"PARAM {pid}: unknown parameter", R.MAV_SEVERITY_WARNING, limited=True)
            return
        value = rec.value
        if rec.param_type in _INT_TYPES:
            value = float(int_param_from_wire(rec.value, rec.param_type))
        phase = self._view().phase
        error, reason = 0, ""
        lo, hi = self.envelope.get(pid, (-math.inf, math.inf))
        if phase in LOCKED_PHASES:
            error, reason = R.MAV_PARAM_ERROR_PERMISSION_DENIED, f"locked during {phase.name}"
        elif not lo - 1e-9 <= value <= hi + 1e-9:
            error = R.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE
            reason = f"{value:g} outside the GCS range {lo:.4g}..{hi:.4g}"
        else:
            try:
                new = self._set_param(pid, value)
                if self._log is not None:
                    self._log(f"param {pid} = {new:g} ({self.name} link, sysid {rec.src_system})")
            except ParamError as exc:
                error, reason = R.MAV_PARAM_ERROR_VALUE_OUT_OF_RANGE, exc.message
        if error:
            self.c.param_sets_refused += 1
            self.send(self.enc.param_error(rec.src_system, rec.src_component, pid, idx, error))
            self.text(f"PARAM {pid} refused: {reason}", R.MAV_SEVERITY_WARNING, limited=True)
        plist = self._entries()
        self.send(self._param_out(plist[idx], idx, len(plist)))  # the value in force

    # ------------------------------------------------------------------ commands
    def _ack(self, rec: Any, result: int, reason: str) -> None:
        name = {
            0: "accepted",
            1: "temporarily_rejected",
            2: "denied",
            3: "unsupported",
            4: "failed",
        }.get(result, str(result))
        self.c.acks[name] = self.c.acks.get(name, 0) + 1
        self.send(self.enc.command_ack_full(rec.command, result, rec.src_system, rec.src_component))
        if result != R.MAV_RESULT_ACCEPTED and reason:
            self.text(f"CMD {rec.command}: {reason}", R.MAV_SEVERITY_WARNING, limited=True)

    def _command(self, rec: CommandLong | CommandInt) -> None:
        self.c.commands += 1
        out = self._dispatch(rec)
        if out is not None:
            self._ack(rec, *out)

    def _set_mode_message(self, rec: SetMode) -> None:
        """SET_MODE under DO_SET_MODE's rules; answered, as ArduPilot does, by a COMMAND_ACK
        whose ``command`` is the message id (11)."""
        self.c.commands += 1
        as_cmd = CommandLong(
            rec.src_system, rec.src_component, rec.target_system, 0, MAV_CMD_DO_SET_MODE, 0,
            (float(rec.base_mode), float(rec.custom_mode), 0.0, 0.0, 0.0, 0.0, 0.0),
        )  # fmt: skip
        ack_as = CommandLong(
            rec.src_system, rec.src_component, rec.target_system, 0,
            R.MAVLINK_MSG_ID_SET_MODE, 0, as_cmd.params,
        )  # fmt: skip
        out = self._mode_command(as_cmd, ack_as)
        if out is not None:
            self._ack(ack_as, *out)

    def _mode_command(self, rec: CommandLong | CommandInt, ack_as: Any) -> tuple[int, str] | None:
        """DO_SET_MODE's rules (module doc); None when the ACK comes after the step."""
        p = rec.params
        base = int(p[0]) if math.isfinite(p[0]) else 0
        target = phase_of(p[1])
        if not base & R.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED:
            return R.MAV_RESULT_DENIED, "DO_SET_MODE needs MAV_MODE_FLAG_CUSTOM_MODE_ENABLED"
        if target is None:
            return R.MAV_RESULT_DENIED, f"unknown custom mode {p[1]:g}"
        if p[2] != 0.0:
            return R.MAV_RESULT_DENIED, f"custom submode must be 0, got {p[2]:g}"
        return self.arbiter.request(
            target, self._view().flying, lambda r, why: self._ack(ack_as, r, why)
        )

    def _dispatch(self, rec: CommandLong | CommandInt) -> tuple[int, str] | None:
        cmd, p = rec.command, rec.params
        view = self._view()
        if cmd == MAV_CMD_DO_SET_MODE:
            return self._mode_command(rec, rec)
        if cmd == MAV_CMD_COMPONENT_ARM_DISARM:
            if p[0] == 1.0:
                if view.phase != RefuelPhase.STANDBY and view.flying:
                    return R.MAV_RESULT_ACCEPTED, ""  # armed already: refuelling engaged
                return self.arbiter.request(
                    RefuelPhase.STATION_KEEP, view.flying, lambda r, why: self._ack(rec, r, why)
                )
            if p[0] == 0.0:
                if not view.flying:
                    return R.MAV_RESULT_ACCEPTED, ""  # disarmed already
                return R.MAV_RESULT_DENIED, "disarm refused: the FCS is flying the aircraft"
            return R.MAV_RESULT_DENIED, f"ARM_DISARM param1 must be 0 or 1, got {p[0]:g}"
        if cmd in (MAV_CMD_REQUEST_MESSAGE, MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES):
            mid = R.MAVLINK_MSG_ID_AUTOPILOT_VERSION if cmd != MAV_CMD_REQUEST_MESSAGE else p[0]
            frame = self._message(int(mid) if math.isfinite(mid) else -1, view)
            if frame is None:
                return R.MAV_RESULT_DENIED, f"message {mid:g} not available"
            self._ack(rec, R.MAV_RESULT_ACCEPTED, "")
            self.send(frame)
            return None
        if cmd == MAV_CMD_SET_MESSAGE_INTERVAL:
            return self._set_interval(p[0], p[1])
        if cmd == MAV_CMD_GET_MESSAGE_INTERVAL:
            mid = int(p[0]) if math.isfinite(p[0]) else -1
            if mid not in self.every:
                return R.MAV_RESULT_DENIED, f"message {p[0]:g} not streamed"
            self._ack(rec, R.MAV_RESULT_ACCEPTED, "")
            every = self.every[mid]
            self.send(self.enc.message_interval(mid, every * self._period_us if every else -1))
            return None
        self.unsupported.add(int(cmd))
        return R.MAV_RESULT_UNSUPPORTED, ""

    def _set_interval(self, mid_f: float, interval_f: float) -> tuple[int, str]:
        mid = int(mid_f) if math.isfinite(mid_f) else -1
        if mid not in self.every:
            return R.MAV_RESULT_DENIED, f"message {mid_f:g} not streamed"
        if not math.isfinite(interval_f):
            return R.MAV_RESULT_DENIED, "interval is not a number"
        us = int(interval_f)
        if us == -1:
            self.every[mid] = 0
        elif us == 0:
            self.every[mid] = self._default_every[mid]
        elif MIN_INTERVAL_US <= us <= MAX_INTERVAL_US:
            self.every[mid] = max(1, round(us / self._period_us))
        else:
            return R.MAV_RESULT_DENIED, (
                f"interval {us} us outside {MIN_INTERVAL_US}..{MAX_INTERVAL_US} (or -1, 0)"
            )
        self.send(
            self.enc.message_interval(
                mid, self.every[mid] * self._period_us if self.every[mid] else -1
            )
        )
        return R.MAV_RESULT_ACCEPTED, ""

    # ------------------------------------------------------------------ messages
    def autopilot_version(self) -> bytes:
        major, minor, patch = self._version
        sw = (major << 24) | (minor << 16) | (patch << 8) | R.FIRMWARE_VERSION_TYPE_DEV
        uid = 0xAA5200000000 | (self.enc.system_id << 8) | self.enc.component_id
        return self.enc.autopilot_version(CAPABILITIES, sw, uid, b"aar-sil")

    def heartbeat(self, view: VehicleView) -> bytes:
        return self.enc.heartbeat(
            custom_mode=custom_mode(view.phase), armed=view.flying, system_status=view.system_status
        )

    def sys_status(self, view: VehicleView) -> bytes:
        present = _PLANT_BITS | _CONTROL_BITS | DROGUE_BIT
        enabled = (_PLANT_BITS | DROGUE_BIT) | (_CONTROL_BITS if view.flying else 0)
        health = _ABSENT_OK
        if view.plant_ok:
            health |= _PLANT_BITS | _CONTROL_BITS
        if view.drogue_ok:
            health |= DROGUE_BIT
        if self.verifier is not None:
            present |= SIGNING_BIT
            enabled |= SIGNING_BIT
            if self._clock() - self._last_reject_ns > 1_000_000_000:
                health |= SIGNING_BIT
        return self.enc.sys_status(
            load_pct=view.load_pct, errors_comm=view.errors_comm,
            present=present, enabled=enabled, health=health,
        )  # fmt: skip

    def _landed_state(self, view: VehicleView) -> int:
        """In air from the first own-ship state on (the scenario starts airborne)."""
        return int(
            R.MAV_LANDED_STATE_IN_AIR if view.own is not None else R.MAV_LANDED_STATE_UNDEFINED
        )

    def _message(self, mid: int, view: VehicleView) -> bytes | None:
        """One message on request (REQUEST_MESSAGE), or None if not available."""
        if mid == R.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
            return self.autopilot_version()
        if mid == R.MAVLINK_MSG_ID_HEARTBEAT:
            return self.heartbeat(view)
        if mid == R.MAVLINK_MSG_ID_SYS_STATUS:
            return self.sys_status(view)
        if mid == R.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
            return self.enc.extended_sys_state(self._landed_state(view))
        if view.own is None:
            return None
        if mid == R.MAVLINK_MSG_ID_HOME_POSITION:
            if view.home_N_m is None:
                return None
            return self.enc.home_position(view.own.time_us, view.home_N_m, self.geo)
        return self._stream_frame(mid, view, view.own)

    def _stream_frame(self, mid: int, view: VehicleView, own: OwnShipState) -> bytes | None:
        t_ms = view.time_boot_ms
        e = self.enc
        if mid == R.MAVLINK_MSG_ID_SYS_STATUS:
            return self.sys_status(view)
        if mid == R.MAVLINK_MSG_ID_ATTITUDE:
            return e.attitude(t_ms, own.euler_rad, own.omega_B_rad_s)
        if mid == R.MAVLINK_MSG_ID_LOCAL_POSITION_NED:
            return e.local_position_ned(t_ms, own.p_N_m, own.v_N_m_s)
        if mid == R.MAVLINK_MSG_ID_GLOBAL_POSITION_INT:
            return e.global_position_int(t_ms, own.p_N_m, own.v_N_m_s, own.euler_rad[2], self.geo)
        if mid == R.MAVLINK_MSG_ID_VFR_HUD:
            vx, vy, vz = own.v_N_m_s
            airspeed = math.sqrt(sum(v * v for v in own.v_air_B_m_s))
            return e.vfr_hud(
                airspeed_m_s=airspeed, groundspeed_m_s=math.hypot(vx, vy),
                heading_deg=math.degrees(own.euler_rad[2]), throttle_pct=view.throttle_pct,
                alt_m=self.geo.alt_m - own.p_N_m[2], climb_m_s=-vz,
            )  # fmt: skip
        if mid == R.MAVLINK_MSG_ID_GPS_RAW_INT:
            return e.gps_raw_int(own.time_us, own.p_N_m, own.v_N_m_s, self.geo)
        if mid == R.MAVLINK_MSG_ID_EXTENDED_SYS_STATE:
            return e.extended_sys_state(self._landed_state(view))
        if mid == R.MAVLINK_MSG_ID_HOME_POSITION:
            if view.home_N_m is None:
                return None
            return e.home_position(own.time_us, view.home_N_m, self.geo)
        if mid == R.MAVLINK_MSG_ID_NAMED_VALUE_FLOAT:
            return e.refuel_figures(t_ms, view.docking_error_m, view.closure_m_s, view.phase) + (
                e.named_value_float(t_ms, "sim_s", own.time_us * 1e-6)
            )
        return None

    # ------------------------------------------------------------------ periodic
    def tick(self) -> None:
        """Wall-clock duties: the heartbeat, the next burst of a parameter list."""
        now = self._clock()
        if now - self._last_hb_ns >= self._hb_period_ns:
            self._last_hb_ns = now
            self.send(self.heartbeat(self._view()))
        self._param_stream()

    def due(self, step: int) -> bool:
        """True if a stream is due after FCS step number ``step``."""
        return any(e and step % e == 0 for e in self.every.values())

    def on_step(self, step: int, view: VehicleView) -> None:
        """After FCS step number ``step``: the streams due (one datagram)."""
        own = view.own
        if own is None:
            return
        parts = []
        for mid, every in self.every.items():
            if every and step % every == 0:
                frame = self._stream_frame(mid, view, own)
                if frame is not None:
                    parts.append(frame)
        if parts:
            self.send(b"".join(parts))

    def stats(self) -> dict[str, Any]:
        c = self.c
        out: dict[str, Any] = {
            "remote": list(self.ep.remote) if self.ep.remote else None,
            "frames_in": c.frames_in,
            "commands": c.commands,
            "acks": dict(c.acks),
            "param_sets": c.param_sets,
            "param_sets_refused": c.param_sets_refused,
            "param_lists": c.param_lists,
            "param_lists_ignored": c.param_lists_ignored,
            "not_allowed": c.not_allowed,
            "not_for_us": c.not_for_us,
            "texts": c.texts,
            "texts_suppressed": c.texts_suppressed,
            "rx_deferred_polls": c.rx_deferred_polls,
            "peers": sorted(self._peer_sysids),
            "unsupported_commands": sorted(self.unsupported),
            "decoder": {k: getattr(self.dec.counts, k) for k in self.dec.counts.__slots__},
        }
        if self.verifier is not None:
            sc = self.verifier.counts
            out["signing"] = {
                "ok": sc.ok, "unsigned": sc.unsigned, "bad_signature": sc.bad_signature,
                "replay": sc.replay, "stale": sc.stale,
                "signed_out": self.signer.count if self.signer else 0,
            }  # fmt: skip
        return out


class GroundStations:
    """The FCS's ground-station side: its :class:`GcsLink` s (the user's, udpout to
    ``mavlink.gcs_addr``, and the harness's, udpout to ``mavlink.harness_addr`` when set),
    the :class:`ModeArbiter` their mode commands go through, and the ground-station-lost
    watch. The FCS process (``fcs.service``) owns one, calls :meth:`tick` whenever it polls
    (wall-clock duties), :meth:`poll` with the sockets found readable, :meth:`settle` and
    :meth:`on_step` after each step.

    ``core``: the ``FcsCore`` (params, set_param, state.phase, breakaway); ``view``:
    callable returning the current :class:`VehicleView`; ``log``: one line to the
    process's log.
    """

    def __init__(
        self,
        m: MavlinkSettings,
        r: RateSettings,
        core: Any,
        *,
        view: Callable[[], VehicleView],
        secret: bytes | None,
        telemetry_every: int,
        period_us: int,
        log: Callable[[str], None],
    ) -> None:
        self.core = core
        self._say = log
        self.arbiter = ModeArbiter(core)
        self.links: list[GcsLink] = []
        ends = [("gcs", m.fcs_gcs_bind_port, m.gcs_addr)]
        if m.harness_addr is not None:
            ends.append(("harness", m.fcs_harness_bind_port, m.harness_addr))
        for link_id, (name, bind, remote) in enumerate(ends, start=1):
            self.links.append(
                GcsLink(
                    name,
                    UdpEndpoint(m.host, bind, remote=remote),
                    MavlinkEncoder(m.fcs_system_id, m.fcs_component_id),
                    params=lambda: self.core.params,
                    set_param=self.core.set_param,
                    view=view,
                    arbiter=self.arbiter,
                    geo=m.geo,
                    allowed_ids=m.gcs_allowed_ids,
                    secret=secret,
                    link_id=link_id,
                    heartbeat_hz=r.gcs_heartbeat_hz,
                    telemetry_every=telemetry_every,
                    period_us=period_us,
                    log=log,
                )
            )
        self.lost = False  # the current ground-station silence has been acted on
        self.losses = 0
        self._last_phase: RefuelPhase | None = None
        #: a failsafe in force (said in the HEARTBEAT's system status), or ""
        self.failsafe = ""

    @property
    def signed(self) -> bool:
        return self.links[0].signer is not None

    def text(self, text: str, severity: int = R.MAV_SEVERITY_INFO) -> None:
        """A STATUSTEXT to every ground-station link (sanitised there)."""
        for link in self.links:
            link.text(text, severity)

    def sockets(self) -> list[UdpEndpoint]:
        """The sockets to wait on (each link's, while its receive budget lasts)."""
        socks: list[UdpEndpoint] = []
        for link in self.links:
            socks += link.sockets()
        return socks

    def poll(self, ready: Sequence[Any]) -> None:
        """Decode and answer what has arrived on the links whose socket is in ``ready``."""
        for link in self.links:
            if link.ep in ready:
                link.poll()

    def tick(self) -> None:
        """Wall-clock duties of the links (heartbeats, parameter lists), of mode changes no
        step has carried, and the ground-station-lost watch."""
        for link in self.links:
            link.tick()
        self.arbiter.expire()
        self._watch()

    def _watch(self) -> None:
        """Ground station lost during APPROACH (failsafe table, docs/FAILSAFE.md): a ground
        station that was heard and has been silent for ``modes.gcs_loss_s`` -> BREAKAWAY (or
        continue, ``modes.gcs_loss_breakaway = false``); said once per loss."""
        md = self.core.params.modes
        heard = [link.gcs_heard_ns for link in self.links if link.gcs_heard_ns is not None]
        if not heard:
            return
        silent = (time.monotonic_ns() - max(heard)) * 1e-9 > md.gcs_loss_s
        if not silent:
            self.lost = False
            return
        if self.lost or self.core.state.phase != RefuelPhase.APPROACH:
            return
        self.lost = True
        self.losses += 1
        if md.gcs_loss_breakaway:
            self._say(f"ground station silent for {md.gcs_loss_s:g} s in APPROACH: BREAKAWAY")
            self.text("FAILSAFE ground station lost: BREAKAWAY", MAV_SEVERITY_CRITICAL)
            self.core.breakaway()
        else:
            self._say(f"ground station silent for {md.gcs_loss_s:g} s in APPROACH: continuing")
            self.text("ground station lost: continuing the approach", R.MAV_SEVERITY_WARNING)

    def settle(self) -> None:
        """After a step: acknowledge the mode change it carried (or not)."""
        self.arbiter.settle()

    def on_step(
        self, step: int, own: OwnShipState, tel: FcsTelemetry, view: Callable[[], VehicleView]
    ) -> None:
        """After FCS step number ``step`` (``own`` in, ``tel`` out): a phase change said (a
        BREAKAWAY with stale drogue telemetry is the drogue-lost failsafe, ``failsafe`` until
        the phase changes again), then each link's streams due (the view taken once, and only
        if one is due)."""
        if tel.phase != self._last_phase:
            self.text(f"FCS phase {tel.phase.name}", R.MAV_SEVERITY_INFO)
            stale = tel.drogue_age_s is None or (
                tel.drogue_age_s > self.core.params.modes.drogue_timeout_s
            )
            if tel.phase == RefuelPhase.BREAKAWAY and stale:
                self.failsafe = "drogue telemetry lost"
                self.text("FAILSAFE drogue telemetry lost: BREAKAWAY", MAV_SEVERITY_CRITICAL)
            elif tel.phase != RefuelPhase.BREAKAWAY:
                self.failsafe = ""
            if self._last_phase is not None:
                self._say(
                    f"phase {self._last_phase.name} -> {tel.phase.name} "
                    f"at t={own.time_us * 1e-6:.2f} s"
                )
            self._last_phase = tel.phase
        v = None
        for link in self.links:
            if link.due(step):
                v = v or view()
                link.on_step(step, v)

    def heartbeat_now(self, view: Callable[[], VehicleView]) -> None:
        """A HEARTBEAT on every link at once (the state has changed: the HIL link is lost)."""
        for link in self.links:
            link.send(link.heartbeat(view()))

    def close(self) -> None:
        for link in self.links:
            link.ep.close()
