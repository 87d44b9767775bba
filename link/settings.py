"""Link settings: every endpoint, port, key, id and rate of the SIL links.

Frozen dataclasses loaded strictly (``link.params``) from ``link/data/link.toml``; each field
has a default, a unit, bounds and a doc. ``load_settings()`` also checks what the loader
cannot: rates that are integer multiples of one another (docs/design.md "Time"), zenoh endpoint
and key-expression syntax, and the FCS/plant/GCS ids being distinct. Any violation raises
:class:`link.params.ParamError` naming the field.

Typical use::

    s = load_settings()                                   # the shipped defaults
    s = load_settings(overrides={"zenoh": {"tanker_listen": "tcp/127.0.0.1:7500",
                                           "fcs_connect": "tcp/127.0.0.1:7500"}})
    period_us(s.rates.fcs_hz)                            # 10_000
"""

from __future__ import annotations

import ipaddress
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from importlib import resources
from pathlib import Path
from typing import Any

from link.params import ParamError, load_dataclass, read_toml, spec

_PORT = dict(lo=0, hi=65535)


@dataclass(frozen=True)
class GeoReference:
    """Geodetic position of the NED origin (for GLOBAL_POSITION_INT only)."""

    lat_deg: float = field(default=37.0, metadata=spec("deg", -90.0, 90.0, "NED origin latitude"))
    lon_deg: float = field(
        default=-75.0, metadata=spec("deg", -180.0, 180.0, "NED origin longitude")
    )
    alt_m: float = field(
        default=0.0, metadata=spec("m", -500.0, 10000.0, "NED origin altitude above MSL")
    )


@dataclass(frozen=True)
class OwnShipWire:
    """Wire-precision choices of the own-ship encoding."""

    origin_N_m: tuple[float, float, float] = field(
        default=(0.0, 0.0, 0.0),
        metadata=spec("m", -1e6, 1e6, "NED origin of the float32 ODOMETRY positions"),
    )


@dataclass(frozen=True)
class MavlinkSettings:
    """MAVLink 2 / UDP endpoints and ids (plant <-> FCS HIL link, FCS -> ground station)."""

    host: str = field(default="127.0.0.1", metadata=spec("", doc="host of the HIL link"))
    plant_port: int = field(
        default=14600, metadata=spec("", 1, 65535, "UDP port the plant listens on")
    )
    fcs_port: int = field(default=14601, metadata=spec("", 1, 65535, "UDP port the FCS listens on"))
    gcs_host: str = field(default="127.0.0.1", metadata=spec("", doc="ground-station host"))
    gcs_port: int = field(
        default=14550, metadata=spec("", 1, 65535, "ground-station UDP port (udpout target)")
    )
    fcs_gcs_bind_port: int = field(
        default=0, metadata=spec("", **_PORT, doc="FCS local port for the GCS link, 0 = ephemeral")
    )
    fcs_system_id: int = field(default=1, metadata=spec("", 1, 255, "FCS MAVLink system id"))
    fcs_component_id: int = field(default=1, metadata=spec("", 1, 255, "FCS component id"))
    plant_system_id: int = field(default=2, metadata=spec("", 1, 255, "plant MAVLink system id"))
    plant_component_id: int = field(default=1, metadata=spec("", 1, 255, "plant component id"))
    gcs_system_id: int = field(default=255, metadata=spec("", 1, 255, "expected GCS system id"))
    harness_port: int = field(
        default=14602,
        metadata=spec(
            "", **_PORT, doc="UDP port of the harness link (aar sil, aar monitor); 0 = none"
        ),
    )
    fcs_harness_bind_port: int = field(
        default=0,
        metadata=spec("", **_PORT, doc="FCS local port for the harness link, 0 = ephemeral"),
    )
    gcs_allowed_ids: tuple[int, ...] = field(
        default=(255, 245),
        metadata=spec("", 1, 255, "system ids whose commands and parameter writes are taken"),
    )
    signing_key: str = field(
        default="",
        metadata=spec("", doc="key file (passphrase) for MAVLink 2 signing of the GCS links"),
    )
    link_loss_timeout_s: float = field(
        default=0.5, metadata=spec("s", 0.01, 1.0, "silence after which a link is lost")
    )
    hil_delay_budget_ms: float = field(
        default=25.0,
        metadata=spec(
            "ms", 0.0, 200.0, "one-way HIL delay + jitter tolerated (late answers used, counted)"
        ),
    )
    hil_signing: bool = field(
        default=True,
        metadata=spec("", doc="MAVLink 2 signing of the HIL link (link.hil_auth); off = unsigned"),
    )
    hil_key_file: str = field(
        default="",
        metadata=spec("", doc="HIL signing key file (0600); $AAR_HIL_KEY_FILE takes precedence"),
    )
    allow_remote: bool = field(
        default=False,
        metadata=spec("", doc="allow a non-loopback or wildcard host (warned at start)"),
    )
    geo: GeoReference = field(default_factory=GeoReference)
    ownship: OwnShipWire = field(default_factory=OwnShipWire)

    @property
    def gcs_url(self) -> str:
        """pymavlink/MAVProxy-style URL of the ground-station link (``udpout:host:port``)."""
        return f"udpout:{self.gcs_host}:{self.gcs_port}"

    @property
    def plant_addr(self) -> tuple[str, int]:
        return (self.host, self.plant_port)

    @property
    def fcs_addr(self) -> tuple[str, int]:
        return (self.host, self.fcs_port)

    @property
    def gcs_addr(self) -> tuple[str, int]:
        return (self.gcs_host, self.gcs_port)

    @property
    def harness_addr(self) -> tuple[str, int] | None:
        """Where the harness listens (None: no harness link)."""
        return (self.gcs_host, self.harness_port) if self.harness_port else None


@dataclass(frozen=True)
class ZenohSettings:
    """Zenoh drogue telemetry: peer mode, no multicast scouting, explicit endpoints."""

    mode: str = field(default="peer", metadata=spec("", doc="zenoh session mode (peer only)"))
    multicast_scouting: bool = field(
        default=False, metadata=spec("", doc="multicast scouting (off: explicit endpoints)")
    )
    tanker_listen: str = field(
        default="tcp/127.0.0.1:7447", metadata=spec("", doc="endpoint the tanker listens on")
    )
    fcs_connect: str = field(
        default="tcp/127.0.0.1:7447", metadata=spec("", doc="endpoint the FCS connects to")
    )
    drogue_key: str = field(
        default="aar/tanker/drogue/state", metadata=spec("", doc="drogue-state key expression")
    )
    event_key: str = field(
        default="aar/tanker/docking/event", metadata=spec("", doc="docking-event key expression")
    )
    schema_version: int = field(
        default=1, metadata=spec("", 1, 65535, "payload schema version (zenoh_link)")
    )
    express: bool = field(default=True, metadata=spec("", doc="zenoh express (no batching)"))
    gossip: bool = field(
        default=False,
        metadata=spec("", doc="gossip scouting (off: a peer never connects to one it was told of)"),
    )
    allow_remote: bool = field(
        default=False,
        metadata=spec("", doc="allow a non-loopback or wildcard endpoint (warned at start)"),
    )
    credentials_file: str = field(
        default="",
        metadata=spec(
            "", doc="file of 'user:password' lines: zenoh usrpwd authentication ('' = off)"
        ),
    )


@dataclass(frozen=True)
class RateSettings:
    """Loop and stream rates (Hz, integers); pairwise integer multiples of one another."""

    plant_hz: int = field(default=200, metadata=spec("Hz", 1, 10000, "plant integration rate"))
    fcs_hz: int = field(
        default=100, metadata=spec("Hz", 1, 10000, "FCS executive rate = own-ship rate")
    )
    drogue_hz: int = field(default=50, metadata=spec("Hz", 1, 10000, "drogue telemetry rate"))
    gcs_heartbeat_hz: int = field(default=1, metadata=spec("Hz", 1, 100, "GCS HEARTBEAT rate"))
    telemetry_hz: int = field(default=10, metadata=spec("Hz", 1, 1000, "GCS telemetry rate"))


@dataclass(frozen=True)
class LinkSettings:
    """All link settings."""

    mavlink: MavlinkSettings = field(default_factory=MavlinkSettings)
    zenoh: ZenohSettings = field(default_factory=ZenohSettings)
    rates: RateSettings = field(default_factory=RateSettings)


def period_us(rate_hz: int) -> int:
    """Period of ``rate_hz`` in integer microseconds; ParamError unless it divides 1 s."""
    if rate_hz <= 0 or 1_000_000 % rate_hz:
        raise ParamError("rate_hz", f"{rate_hz} Hz has no integer period in microseconds")
    return 1_000_000 // rate_hz


def ratio(fast_hz: int, slow_hz: int) -> int:
    """fast_hz / slow_hz as an int; ParamError unless it is a positive integer."""
    if slow_hz <= 0 or fast_hz % slow_hz:
        raise ParamError("rates", f"{fast_hz} Hz is not an integer multiple of {slow_hz} Hz")
    return fast_hz // slow_hz


_KEY_CHUNK = re.compile(r"^[^*$?#/]+$")
_ENDPOINT = re.compile(r"^(tcp|udp)/(\[[0-9a-fA-F:]+\]|[A-Za-z0-9.\-]+):(\d{1,5})$")


def check_key_expr(where: str, key: str) -> None:
    """A concrete zenoh key: '/'-separated non-empty chunks without * $ ? # (mavlink_zenoh §1.9)."""
    chunks = key.split("/")
    if not key or any(not c or not _KEY_CHUNK.match(c) for c in chunks):
        raise ParamError(where, f"{key!r} is not a concrete zenoh key expression")


def check_endpoint(where: str, endpoint: str) -> None:
    """``tcp/HOST:PORT`` or ``udp/HOST:PORT`` with 1 <= PORT <= 65535."""
    m = _ENDPOINT.match(endpoint)
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise ParamError(where, f"{endpoint!r} is not an endpoint like tcp/127.0.0.1:7447")


def is_loopback(host: str) -> bool:
    """True for ``localhost`` and loopback addresses (127.0.0.0/8, ::1); a wildcard
    (0.0.0.0, ::) or any other host is not."""
    h = host.strip("[]")
    if h.lower() == "localhost":
        return True
    try:
        return ipaddress.ip_address(h).is_loopback
    except ValueError:
        return False  # a name: it may resolve off-host


def remote_endpoints(s: LinkSettings) -> list[tuple[str, str]]:
    """(setting, value) of every host or endpoint that is not loopback (docs/FAILSAFE.md: the links
    belong to the processes of one host unless the user opts in)."""
    out = []
    for name in ("host", "gcs_host"):
        v = getattr(s.mavlink, name)
        if not is_loopback(v):
            out.append((f"mavlink.{name}", v))
    for name in ("tanker_listen", "fcs_connect"):
        v = getattr(s.zenoh, name)
        m = _ENDPOINT.match(v)
        if m and not is_loopback(m.group(2)):
            out.append((f"zenoh.{name}", v))
    return out


def remote_warnings(s: LinkSettings) -> list[str]:
    """One line per off-host endpoint the settings allow (for the shells to print)."""
    return [
        f"{name} = {value!r} is not loopback: the link is reachable from other hosts"
        for name, value in remote_endpoints(s)
    ]


def validate(s: LinkSettings) -> LinkSettings:
    """Cross-field checks (rates, ids, zenoh syntax); returns ``s`` or raises ParamError."""
    rates = {f.name: getattr(s.rates, f.name) for f in fields(s.rates)}
    for name, hz in rates.items():
        if 1_000_000 % hz:
            raise ParamError(f"rates.{name}", f"{hz} Hz has no integer period in microseconds")
    names = list(rates)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            fast, slow = max(rates[a], rates[b]), min(rates[a], rates[b])
            if fast % slow:
                raise ParamError(
                    f"rates.{b}",
                    f"{rates[b]} Hz and rates.{a} = {rates[a]} Hz are not integer multiples"
                    " of one another",
                )
    if s.rates.fcs_hz > s.rates.plant_hz:
        raise ParamError("rates.fcs_hz", "must not exceed rates.plant_hz")
    z = s.zenoh
    if z.mode != "peer":
        raise ParamError("zenoh.mode", f"{z.mode!r}: only 'peer' is supported (no router)")
    check_endpoint("zenoh.tanker_listen", z.tanker_listen)
    check_endpoint("zenoh.fcs_connect", z.fcs_connect)
    if z.credentials_file:
        read_credentials(z.credentials_file)
    check_key_expr("zenoh.drogue_key", z.drogue_key)
    check_key_expr("zenoh.event_key", z.event_key)
    if z.drogue_key == z.event_key:
        raise ParamError("zenoh.event_key", "must differ from zenoh.drogue_key")
    m = s.mavlink
    if m.plant_port == m.fcs_port and m.host:
        raise ParamError("mavlink.fcs_port", "must differ from mavlink.plant_port")
    if m.fcs_system_id in (m.plant_system_id, m.gcs_system_id):
        raise ParamError("mavlink.fcs_system_id", "must differ from the plant and GCS ids")
    for name, value in remote_endpoints(s):
        section = name.split(".")[0]
        if not getattr(s, section).allow_remote:
            raise ParamError(
                name,
                f"{value!r} is not loopback (a wildcard or another host): set "
                f"{section}.allow_remote = true to use it",
            )
    if not m.gcs_allowed_ids:
        raise ParamError("mavlink.gcs_allowed_ids", "must name at least one system id")
    if m.fcs_system_id in m.gcs_allowed_ids or m.plant_system_id in m.gcs_allowed_ids:
        raise ParamError("mavlink.gcs_allowed_ids", "must not hold the FCS's or the plant's id")
    if m.harness_port and m.harness_port in (m.gcs_port, m.plant_port, m.fcs_port):
        raise ParamError("mavlink.harness_port", "must differ from the GCS, plant and FCS ports")
    return s


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def default_path() -> Path:
    """The shipped ``link/data/link.toml``."""
    return Path(str(resources.files("link") / "data" / "link.toml"))


def load_settings(
    path: str | Path | None = None, overrides: Mapping[str, Any] | None = None
) -> LinkSettings:
    """Load settings from ``path`` (default: the shipped TOML), deep-merge ``overrides``
    (same nesting as the TOML), load strictly and validate. Raises ParamError."""
    table: dict[str, Any] = read_toml(path if path is not None else default_path())
    if overrides:
        table = _merge(table, overrides)
    return validate(load_dataclass(LinkSettings, table, "link"))


def read_credentials(path: str) -> list[tuple[str, str]]:
    """``user:password`` lines of a credentials file (zenoh's usrpwd dictionary format);
    ParamError naming ``zenoh.credentials_file`` if it cannot be read, has no valid line, or
    is readable by other users (it holds a secret)."""
    where = "zenoh.credentials_file"
    try:
        st = os.stat(path)
        if st.st_mode & 0o077:
            raise ParamError(where, f"{path}: readable by other users (chmod 600)")
        with open(path, encoding="utf-8") as f:
            lines = [ln.strip() for ln in f.read(65536).splitlines()]
    except (OSError, UnicodeDecodeError) as exc:
        raise ParamError(where, f"{path}: {exc.__class__.__name__}") from None
    pairs = []
    for ln in lines:
        if not ln or ln.startswith("#"):
            continue
        user, sep, pw = ln.partition(":")
        if not sep or not user or not pw:
            raise ParamError(where, f"{path}: a line is not user:password")
        pairs.append((user, pw))
    if not pairs:
        raise ParamError(where, f"{path}: no user:password line")
    return pairs
