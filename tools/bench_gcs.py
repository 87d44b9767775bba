"""``aar bench gcs``: the ground-station figures of the GCS-link issue, each printed by one
command (every link on free loopback ports):

- ``mavproxy``: a realtime SIL docking with MAVProxy attached as the ground station: the
  loss MAVProxy's ``link`` reports, and the run's latency p99, FCS period jitter p99 and
  drogue age p99 with the ground station attached (targets 0 % loss; <= 2 ms, < 1 ms,
  < 5 ms);
- ``mavsdk``: MAVSDK-Python against a running FCS: seconds to discover the vehicle, then to
  read AUTOPILOT_VERSION and every parameter (target <= 3 s);
- ``flood``: two realtime SIL dockings, one quiet and one under a flood of
  PARAM_REQUEST_LIST at ``--flood-hz`` (3000/s) on the ground-station link: the FCS rate,
  latency and jitter of both (target: the run not aborted, rate moved < 0.5 %);
- ``reject``: a running FCS, N commands and parameter writes from a system id outside the
  allow-list (target: 100 % ignored), then with signing on N unsigned, N replayed and N
  wrongly signed ones (target: 100 % rejected), counted by the client (ACKs and accepted
  writes that came back) and by the FCS's statistics;
- ``envelope``: in-process dockings (``tools.closed_loop``) at every corner of the ground
  station's write envelope (``fcs.gcs_link.write_envelope``: gains x0.7 / x1.4, probe
  estimate +-0.15 m), seed ``--seed`` runs 0-2, both controllers: docked, worst error.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

from tools.common import int_at_least, print_json

HELP = "ground-station link: MAVProxy loss, MAVSDK discovery, flood, rejection"
PARTS = ("mavproxy", "mavsdk", "flood", "reject", "envelope")


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", choices=PARTS, default=None)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--flood-hz", type=int_at_least("--flood-hz", 1), default=3000)
    p.add_argument("--n", type=int_at_least("--n", 1), default=1000, help="reject: frames per kind")
    p.add_argument("--seed", type=int_at_least("seed", 0), default=0)


def _port(sets: list[str], key: str) -> int:
    return int(next(s for s in sets if s.startswith(key + "=")).split("=", 1)[1])


def _fig(res: dict[str, Any]) -> dict[str, Any]:
    return {
        "docked": res["docked"],
        "exit_status": res["exit_status"],
        "fcs_rate_hz": res["fcs"]["rate_hz"],
        "period_jitter_p99_ms": res["fcs"]["period_jitter_p99_ms"],
        "missed_ticks": res["fcs"]["missed_ticks"],
        "overruns": res["fcs"]["overruns"],
        "latency_p99_ms": res["latency_ms"]["p99"],
        "drogue_age_p99_ms": res["drogue_age_ms"]["p99"],
    }


# --------------------------------------------------------------------------- mavproxy
def _mavproxy_exe() -> str:
    beside = Path(sys.executable).parent / "mavproxy.py"
    exe = str(beside) if beside.exists() else shutil.which("mavproxy.py")
    if exe is None:
        raise RuntimeError("MAVProxy missing: make install (pip install --no-deps mavproxy)")
    return exe


def bench_mavproxy(seed: int) -> dict[str, Any]:
    from tools.sil_cmd import fly
    from tools.sil_launch import free_ports_overrides

    sets = free_ports_overrides()
    tmp = Path(tempfile.mkdtemp(prefix="aar-bench-gcs-"))
    out_path = tmp / "mavproxy.out"
    out = open(out_path, "w")  # noqa: SIM115
    mp = subprocess.Popen(
        [_mavproxy_exe(), f"--master=udpin:127.0.0.1:{_port(sets, 'mavlink.gcs_port')}",
         "--no-state"],
        stdin=subprocess.PIPE, stdout=out, stderr=subprocess.STDOUT, cwd=tmp, text=True,
    )  # fmt: skip
    stop = threading.Event()

    def ask_link() -> None:  # MAVProxy's own loss figure, every second
        while not stop.wait(1.0):
            if mp.stdin is not None and mp.poll() is None:
                mp.stdin.write("link\n")
                mp.stdin.flush()

    t = threading.Thread(target=ask_link, daemon=True)
    t.start()
    try:
        res = fly("realtime", "probe", seed, overrides=sets, log_dir=tmp / "sil")
    finally:
        stop.set()
        mp.terminate()
        try:
            mp.wait(5.0)
        except subprocess.TimeoutExpired:
            mp.kill()
            mp.wait(5.0)
        out.close()
    text = out_path.read_text(errors="replace")
    links = re.findall(r"link 1 OK \((\d+) packets.*?(\d+) lost, ([\d.]+)% loss", text)
    fig = _fig(res)
    fig["mavproxy_packets"] = int(links[-1][0]) if links else None
    fig["mavproxy_lost"] = int(links[-1][1]) if links else None
    fig["mavproxy_loss_pct"] = float(links[-1][2]) if links else None
    fig["detected"] = "Detected vehicle 1:1" in text
    return fig


# --------------------------------------------------------------------------- mavsdk
async def _mavsdk_session(gcs_port: int, started: threading.Event) -> dict[str, float]:
    from mavsdk.asyncio import ComponentType, Configuration, Mavsdk
    from mavsdk.asyncio.plugins.info import InfoAsync
    from mavsdk.asyncio.plugins.param import ParamAsync

    cfg = Configuration.create_with_component_type(ComponentType.GROUND_STATION)
    async with Mavsdk(cfg) as m:
        t0 = time.monotonic()
        await m.add_any_connection(f"udpin://127.0.0.1:{gcs_port}")
        started.set()
        system = await m.first_autopilot(timeout_s=30.0)
        if system is None:
            raise RuntimeError("MAVSDK discovered no autopilot within 30 s")
        t1 = time.monotonic()
        await InfoAsync(system).get_version()
        t2 = time.monotonic()
        allp = await ParamAsync(system).get_all_params()
        t3 = time.monotonic()
        return {
            "discovered_s": t1 - t0,
            "version_s": t2 - t0,
            "all_params_s": t3 - t0,
            "n_params": float(len(allp.int_params) + len(allp.float_params)),
        }


def bench_mavsdk() -> dict[str, Any]:
    from tools.sil_launch import Child, aar_argv, free_ports_overrides

    sets = free_ports_overrides()
    tmp = Path(tempfile.mkdtemp(prefix="aar-bench-gcs-"))
    args = [a for s in sets for a in ("--set", s)]
    fcs = Child("fcs", aar_argv("fcs", "--startup-timeout-s", "120", *args), tmp)
    fcs.start()
    try:
        time.sleep(4.0)  # the FCS up and sending heartbeats (its imports: docs/performance.md)
        started = threading.Event()
        return asyncio.run(_mavsdk_session(_port(sets, "mavlink.gcs_port"), started))
    finally:
        fcs.stop()


# --------------------------------------------------------------------------- flood
def bench_flood(seed: int, flood_hz: int) -> dict[str, Any]:
    from link.mavlink_codec import MavlinkEncoder
    from link.udp import UdpEndpoint
    from tools.sil_cmd import fly
    from tools.sil_launch import free_ports_overrides

    quiet = _fig(fly("realtime", "probe", seed, free_ports=True))
    sets = free_ports_overrides()
    gcs = UdpEndpoint("127.0.0.1", _port(sets, "mavlink.gcs_port"), rcvbuf_bytes=1 << 22)
    stop = threading.Event()
    sent = [0, 0]  # requests sent, datagrams received
    window = [0.0, 0.0]  # flood start and end (monotonic s)

    def flood() -> None:
        enc = MavlinkEncoder(255, 190)
        while not stop.is_set() and gcs.last_peer is None:
            gcs.recv(0.05)
        t0 = window[0] = time.monotonic()
        while not stop.is_set():
            due = int((time.monotonic() - t0) * flood_hz)
            while sent[0] < due and gcs.last_peer is not None:
                gcs.send_to(enc.param_request_list(1, 1), gcs.last_peer)
                sent[0] += 1
            while gcs.recv(0.0) is not None:
                sent[1] += 1
            time.sleep(0.001)
        window[1] = time.monotonic()

    t = threading.Thread(target=flood, daemon=True)
    t.start()
    try:
        res = fly("realtime", "probe", seed, overrides=sets)
    finally:
        stop.set()
        t.join(5.0)
        gcs.close()
    flooded = _fig(res)
    gl = res["fcs_stats"]["gcs_links"]["gcs"]
    flooded.update(
        requests_sent=sent[0],
        request_rate_hz=sent[0] / max(window[1] - window[0], 1e-9),
        datagrams_back=sent[1],
        param_lists_answered=gl["param_lists"],
        param_lists_ignored=gl["param_lists_ignored"],
        frames_decoded=gl["frames_in"],
    )
    moved = abs(flooded["fcs_rate_hz"] - quiet["fcs_rate_hz"]) / quiet["fcs_rate_hz"] * 100.0
    return {"quiet": quiet, "flood": flooded, "rate_moved_pct": moved}


# --------------------------------------------------------------------------- reject
def _reject_run(n: int, signed: bool) -> dict[str, Any]:
    from link.mavlink_codec import CommandAck, MavlinkDecoder, MavlinkEncoder, ParamValue
    from link.signing import Signer, secret_from_passphrase, write_key_file
    from link.udp import UdpEndpoint
    from tools.sil_launch import Child, aar_argv, free_ports_overrides

    sets = free_ports_overrides()
    tmp = Path(tempfile.mkdtemp(prefix="aar-bench-gcs-"))
    args = [a for s in sets for a in ("--set", s)]
    extra: list[str] = []
    phrase = ""
    if signed:
        phrase = write_key_file(tmp / "gcs.key")
        extra = ["--signing-key", str(tmp / "gcs.key")]
    stats = tmp / "fcs.json"
    fcs = Child("fcs", aar_argv("fcs", "--stats", str(stats), *extra, *args), tmp)
    gcs = UdpEndpoint("127.0.0.1", _port(sets, "mavlink.gcs_port"), rcvbuf_bytes=1 << 22)
    dec = MavlinkDecoder()
    recs: list[Any] = []
    fcs.start()
    try:
        t_end = time.monotonic() + 60.0
        while gcs.last_peer is None and time.monotonic() < t_end:
            gcs.recv(0.1)
        if gcs.last_peer is None:
            raise RuntimeError("no FCS heartbeat within 60 s")
        peer = gcs.last_peer
        kinds: dict[str, list[bytes]] = {}
        if signed:
            own = MavlinkEncoder(255, 190)
            key = secret_from_passphrase(phrase)
            wrong = Signer(secret_from_passphrase("not the key"), link_id=3)
            replay = Signer(key, link_id=3).sign(own.param_set(1, 1, "MD_APPR_DELAY", 9.0))
            gcs.send_to(replay, peer)  # the original: accepted (a legitimate write)
            kinds["unsigned"] = [
                own.command_long(1, 1, 176, (1.0, 0xAA0001)) if k % 2 else
                own.param_set(1, 1, "MD_APPR_DELAY", 7.0) for k in range(n)
            ]  # fmt: skip
            kinds["replayed"] = [replay] * n
            kinds["badly_signed"] = [
                wrong.sign(own.command_long(1, 1, 176, (1.0, 0xAA0001))) for _ in range(n)
            ]
        else:
            rogue = MavlinkEncoder(77, 190)
            kinds["not_allowed"] = [
                rogue.command_long(1, 1, 176, (1.0, 0xAA0001)) if k % 2 else
                rogue.param_set(1, 1, "MD_APPR_DELAY", 7.0) for k in range(n)
            ]  # fmt: skip
        time.sleep(0.3)
        sent = 0
        for frames in kinds.values():
            for f in frames:
                gcs.send_to(f, peer)
                sent += 1
                if sent % 200 == 0:
                    time.sleep(0.25)  # inside the link's receive budget (1000 frames/s)
        t_end = time.monotonic() + 2.0
        while time.monotonic() < t_end:
            data = gcs.recv(0.05)
            if data is not None:
                recs.extend(dec.feed_datagram(data))
    finally:
        fcs.stop()
        gcs.close()
    gl = json.loads(stats.read_text())["gcs_links"]["gcs"]
    acks = sum(isinstance(r, CommandAck) for r in recs)
    took = sum(
        isinstance(r, ParamValue) and r.param_id == "MD_APPR_DELAY" and r.value == 7.0 for r in recs
    )
    counted = (
        gl["not_allowed"]
        if not signed
        else gl["signing"]["unsigned"] + gl["signing"]["replay"] + gl["signing"]["bad_signature"]
    )
    return {
        "sent": sent,
        "acks_back": acks,
        "writes_taken": took,
        "fcs_counted_rejected": counted,
        "rejected_pct": 100.0 * (sent - acks - took) / sent,
        "fcs_counts": gl.get("signing", {"not_allowed": gl["not_allowed"]}),
    }


def bench_reject(n: int) -> dict[str, Any]:
    return {"allow_list": _reject_run(n, signed=False), "signing": _reject_run(n, signed=True)}


# --------------------------------------------------------------------------- envelope
def bench_envelope(seed: int) -> dict[str, Any]:
    import itertools

    from fcs.gcs_link import GAIN_IDS, write_envelope
    from fcs.params import load_params
    from plant_sim.runs import draw_run
    from tools.closed_loop import fly_docking

    env = write_envelope(load_params())
    kp = [p for p in GAIN_IDS if "_KP_" in p]
    kd = [p for p in GAIN_IDS if "_KD_" in p]
    runs: list[dict[str, Any]] = []
    for idx, ctrl in itertools.product(range(3), ("probe", "standard")):
        draw = draw_run(seed, idx)
        for ikp, ikd, iprb in itertools.product((0, 1), (0, 1), (0, 1)):
            ov: dict[str, Any] = {p: env[p][ikp] for p in kp} | {p: env[p][ikd] for p in kd}
            ov |= {p: env[p][iprb] for p in ("PRB_Y", "PRB_Z")}
            r = fly_docking(draw, ctrl, record=False, **ov)
            runs.append({"run": idx, "controller": ctrl, "docked": r.docked, "error_m": r.error_m})
    return {
        "dockings": len(runs),
        "all_docked": all(r["docked"] for r in runs),
        "worst_error_m": max(r["error_m"] for r in runs),
        "runs": runs,
    }


# --------------------------------------------------------------------------- main
def run(args: argparse.Namespace) -> int:
    from tools.sil_cmd import SilError

    parts = [args.only] if args.only else list(PARTS)
    out: dict[str, Any] = {}
    try:
        for part in parts:
            print(f"aar bench gcs: {part} ...", file=sys.stderr)
            if part == "mavproxy":
                out[part] = bench_mavproxy(args.seed)
            elif part == "mavsdk":
                out[part] = bench_mavsdk()
            elif part == "flood":
                out[part] = bench_flood(args.seed, args.flood_hz)
            elif part == "envelope":
                out[part] = bench_envelope(args.seed)
            elif part == "reject":
                out[part] = bench_reject(args.n)
    except (SilError, RuntimeError) as exc:
        print(f"aar bench gcs: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print_json(out)
        return 0
    if "mavproxy" in out:
        f = out["mavproxy"]
        print(f"mavproxy: link loss {f['mavproxy_loss_pct']} % ({f['mavproxy_lost']} of "
              f"{f['mavproxy_packets']} packets; target 0 %); with the GCS attached: latency "
              f"p99 {f['latency_p99_ms']:.3f} ms (<= 2), jitter p99 "
              f"{f['period_jitter_p99_ms']:.3f} ms (< 1), drogue age p99 "
              f"{f['drogue_age_p99_ms']:.3f} ms (< 5), docked {f['docked']}")  # fmt: skip
    if "mavsdk" in out:
        f = out["mavsdk"]
        print(f"mavsdk: discovered {f['discovered_s']:.2f} s, version {f['version_s']:.2f} s, "
              f"all {f['n_params']:.0f} parameters {f['all_params_s']:.2f} s "
              f"(target <= 3 s)")  # fmt: skip
    if "flood" in out:
        q, fl = out["flood"]["quiet"], out["flood"]["flood"]
        print(f"flood: {fl['request_rate_hz']:.0f} PARAM_REQUEST_LIST/s; FCS "
              f"{q['fcs_rate_hz']:.3f} -> {fl['fcs_rate_hz']:.3f} Hz "
              f"({out['flood']['rate_moved_pct']:.3f} %, target < 0.5 %), latency p99 "
              f"{q['latency_p99_ms']:.3f} -> {fl['latency_p99_ms']:.3f} ms, jitter p99 "
              f"{q['period_jitter_p99_ms']:.3f} -> {fl['period_jitter_p99_ms']:.3f} ms, "
              f"exit {fl['exit_status']}, docked {fl['docked']}; lists answered "
              f"{fl['param_lists_answered']}, ignored {fl['param_lists_ignored']}")  # fmt: skip
    if "envelope" in out:
        f = out["envelope"]
        print(f"envelope: {f['dockings']} corner dockings, all docked {f['all_docked']}, "
              f"worst error {f['worst_error_m']:.3f} m")  # fmt: skip
    if "reject" in out:
        for name, f in out["reject"].items():
            print(f"reject ({name}): {f['rejected_pct']:.1f} % of {f['sent']} refused "
                  f"({f['acks_back']} ACKs and {f['writes_taken']} writes came back; the FCS "
                  f"counted {f['fcs_counted_rejected']}: {f['fcs_counts']})")  # fmt: skip
    return 0
