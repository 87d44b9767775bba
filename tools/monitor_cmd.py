"""``aar monitor``: a small live view of a running FCS from its ground-station link.

Listens on the FCS's harness link (``mavlink.gcs_host:harness_port``, or ``--port``; the
ground-station port 14550 stays the user's) and prints, about once a second: simulation time,
refuelling phase, docking error, closure rate and the FCS step rate (simulation time advanced
per wall second times the FCS rate), plus every STATUSTEXT as it arrives. Ends after
``--seconds``. Only one program can listen on a UDP port: to watch an ``aar sil`` run (which
holds the harness port), give the launcher ``--gcs-forward 127.0.0.1:PORT`` and the monitor
``--port PORT``. ``--signing-key FILE``: only frames with a good signature are shown.
"""

from __future__ import annotations

import argparse
import time

from tools.common import float_in
from tools.sil_launch import (
    add_settings_args,
    add_signing_arg,
    load_link_settings,
    load_signing_secret,
    signing_key_path,
)

HELP = "watch a running FCS over its ground-station link"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seconds", type=float_in("--seconds", 0.1, 86400.0), default=30.0)
    p.add_argument(
        "--port", type=int, default=None, help="UDP port (default: mavlink.harness_port)"
    )
    add_signing_arg(p)
    add_settings_args(p)


def run(args: argparse.Namespace) -> int:
    from link.mavlink_codec import Heartbeat, MavlinkDecoder, NamedValueFloat, StatusText
    from link.messages import RefuelPhase
    from link.params import ParamError
    from link.signing import Verdict, Verifier, split_frames
    from link.udp import UdpEndpoint

    s = load_link_settings(args)
    secret = load_signing_secret(signing_key_path(args, s), "monitor")
    verifier = Verifier(secret) if secret is not None else None
    bad = 0
    port = s.mavlink.harness_port if args.port is None else args.port
    if not 1 <= port <= 65535:
        raise ParamError("--port", f"{port} is not a UDP port")
    dec = MavlinkDecoder()
    fig: dict[str, float] = {}
    sim_ms = last_sim_ms = 0
    hb = 0
    t_end = time.monotonic() + args.seconds
    t_print = last_t = time.monotonic()
    print(f"aar monitor: listening on udp {s.mavlink.gcs_host}:{port} for {args.seconds:g} s")
    try:
        ep = UdpEndpoint(s.mavlink.gcs_host, port)
    except OSError as exc:
        raise ParamError(
            "--port", f"cannot listen on udp {s.mavlink.gcs_host}:{port}: {exc}"
        ) from None
    with ep:
        while time.monotonic() < t_end:
            data = ep.recv(min(0.1, max(t_end - time.monotonic(), 0.0)))
            if data and verifier is not None:
                frames = split_frames(data)
                good = [f for f in frames if verifier.check(f) is Verdict.OK]
                bad += len(frames) - len(good)
                data = b"".join(good)
            for rec in dec.feed_datagram(data) if data else []:
                if isinstance(rec, NamedValueFloat):
                    fig[rec.name] = rec.value
                    if rec.name == "sim_s":
                        sim_ms = max(sim_ms, int(rec.value * 1000.0))
                elif isinstance(rec, StatusText):
                    print(f"  [{rec.src_system}:{rec.src_component}] {rec.text}")
                elif isinstance(rec, Heartbeat):
                    hb += 1
            now = time.monotonic()
            if now - t_print >= 1.0:
                rate = (sim_ms - last_sim_ms) / 1000.0 / (now - last_t) * s.rates.fcs_hz
                ph = fig.get("phase")
                name = RefuelPhase(int(ph)).name if ph is not None else "-"
                err, clo = fig.get("dock_err"), fig.get("closure")
                print(
                    f"t={sim_ms / 1000.0:8.2f} s  phase {name:12s} "
                    f"dock_err {'-' if err is None else f'{err:7.3f} m'}  "
                    f"closure {'-' if clo is None else f'{clo:6.2f} m/s'}  "
                    f"rate {rate:7.1f} steps/s  heartbeats {hb}"
                )
                t_print = last_t = now
                last_sim_ms = sim_ms
    c = dec.counts
    signed = f", {bad} without a good signature" if verifier is not None else ""
    print(f"aar monitor: {c.frames} frames, {c.dropped} dropped{signed}")
    return 0
