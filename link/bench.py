"""Link benchmarks: codec cost per own-ship datagram and zenoh one-way latency.

``python -m link.bench codec [--n N]``, ``python -m link.bench hostile`` (decoder cost of
worst-case datagrams, HIL signing and verification cost) and ``python -m link.bench zenoh
[--n N] [--hz HZ] [--same-process] [--json]``: a few lines of figures, or all of them as
one JSON object with ``--json``. Same ``register(p)`` / ``run(args)`` shape as the
``aar bench`` targets, so ``tools/bench_cmd.py`` can list it as ``link``.

The zenoh figure is publisher -> subscriber callback, one way, measured with the shared
CLOCK_MONOTONIC: the tanker side in this process, the FCS side in a child process (as in
SIL) unless ``--same-process``; both on loopback with free ports.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import socket
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any

from link.messages import ActuatorCommand, DrogueState, OwnShipState
from link.settings import ZenohSettings, load_settings


def _pct(xs: list[float], q: float) -> float:
    s = sorted(xs)
    return s[min(len(s) - 1, int(q * len(s)))]


def bench_codec(n: int) -> dict[str, Any]:
    from link.mavlink_codec import MavlinkDecoder, MavlinkEncoder

    enc, dec = MavlinkEncoder(2, 1), MavlinkDecoder()
    s = OwnShipState(
        0,
        0,
        (1234.5, 2.0, -1000.0),
        (56.6, 0.1, 0.0),
        (0.0, 0.1, 0.0),
        (0.01, 0.05, 0.0),
        (0.0, 0.0, 0.01),
        (56.6, 0.0, 3.0),
        27.0,
    )
    c = ActuatorCommand(0, 0, 50.0, 48.0, 55.0, 51.0, 100.0)
    out: dict[str, Any] = {"n": n}
    make: Callable[[], bytes]
    for name, make in (
        ("own_ship", lambda: enc.own_ship(s)),
        ("actuators", lambda: enc.actuators(c)),
    ):
        t_enc, t_dec = [], []
        for _ in range(n):
            t0 = time.perf_counter_ns()
            raw = make()
            t1 = time.perf_counter_ns()
            recs = dec.feed_datagram(raw)
            t2 = time.perf_counter_ns()
            assert len(recs) == 1
            t_enc.append((t1 - t0) / 1e3)
            t_dec.append((t2 - t1) / 1e3)
        out[name] = {
            "bytes": len(raw),
            "encode_us_p50": round(statistics.median(t_enc), 2),
            "decode_us_p50": round(statistics.median(t_dec), 2),
            "encode_decode_us_p50": round(
                statistics.median(a + b for a, b in zip(t_enc, t_dec, strict=True)), 2
            ),
            "encode_decode_us_p99": round(
                _pct([a + b for a, b in zip(t_enc, t_dec, strict=True)], 0.99), 2
            ),
        }
    return out


def bench_hostile(n: int) -> dict[str, Any]:
    """Decoder cost of worst-case datagrams (a hostile-input bound; the cost before it:
    docs/performance.md) and the HIL link's signing and verification per own-ship datagram."""
    import numpy as np

    from link.hil_auth import HilEndpoint
    from link.mavlink_codec import MAX_DATAGRAM_BYTES, MavlinkDecoder, MavlinkEncoder
    from link.signing import secret_from_passphrase
    from link.udp import UdpEndpoint

    rng = np.random.default_rng(13)
    k = MAX_DATAGRAM_BYTES
    cases = {
        "fe_64k": b"\xfe" * 65507,
        "fe_4k": b"\xfe" * k,
        "fd_4k": b"\xfd" * k,
        "fd01_4k": b"\xfd\x01" * (k // 2),
        "random_4k": rng.integers(0, 256, k, dtype=np.uint8).tobytes(),
    }
    out: dict[str, Any] = {"n": n}
    dec = MavlinkDecoder()
    for name, data in cases.items():
        t = []
        for _ in range(n):
            t0 = time.perf_counter_ns()
            dec.feed_datagram(data)
            t.append((time.perf_counter_ns() - t0) / 1e3)
        out[name] = {"bytes": len(data), "us_p50": round(statistics.median(t), 1),
                     "us_max": round(max(t), 1)}  # fmt: skip
    key = secret_from_passphrase("bench")
    with UdpEndpoint() as u:
        ep = HilEndpoint(u, key, ("127.0.0.1", 9), (2, 1))
        raw = MavlinkEncoder(2, 1).own_ship(
            OwnShipState(
                0,
                0,
                (1.0, 2.0, -1000.0),
                (56.6, 0.0, 0.0),
                (0.0,) * 3,
                (0.0,) * 3,
                (0.0,) * 3,
                (56.6, 0.0, 0.0),
                27.0,
            )  # fmt: skip
        )
        signed = [ep.sign_datagram(raw) for _ in range(n)]
        t0 = time.perf_counter_ns()
        for _ in range(n):
            ep.sign_datagram(raw)
        t1 = time.perf_counter_ns()
        for d in signed:
            ep._check(d)
        t2 = time.perf_counter_ns()
    out["hil_sign_own_ship_us"] = round((t1 - t0) / n / 1e3, 2)
    out["hil_verify_own_ship_us"] = round((t2 - t1) / n / 1e3, 2)
    return out


def _free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _subscriber_proc(z: ZenohSettings, n: int, conn: Any) -> None:
    from link.zenoh_link import DrogueSubscriber

    lat: list[int] = []
    with DrogueSubscriber(z) as sub:
        conn.send("ready")
        seq = 0
        deadline = time.monotonic() + 120.0
        while len(lat) < n and time.monotonic() < deadline:
            smp = sub.wait_newer(seq, 2.0)
            if smp is None:
                break
            seq = smp.seq
            lat.append(smp.latency_ns)
        conn.send((lat, sub.counts.valid))


def bench_zenoh(n: int, hz: int, same_process: bool, express: bool = True) -> dict[str, Any]:
    from link.zenoh_link import DrogueSubscriber, TankerPublisher

    ep = f"tcp/127.0.0.1:{_free_tcp_port()}"
    over = {"tanker_listen": ep, "fcs_connect": ep, "express": express}
    z = load_settings(overrides={"zenoh": over}).zenoh
    period = 1.0 / hz
    with TankerPublisher(z) as pub:
        if same_process:
            sub = DrogueSubscriber(z)
            proc = None
        else:
            ctx = mp.get_context("spawn")
            parent, child = ctx.Pipe()
            proc = ctx.Process(target=_subscriber_proc, args=(z, n + 50, child), daemon=True)
            proc.start()
            if not parent.poll(30.0):
                raise RuntimeError("subscriber process did not start")
            parent.recv()
        t_end = time.monotonic() + 10.0
        while not pub.drogue_matched() and time.monotonic() < t_end:
            time.sleep(0.001)
        time.sleep(0.05)
        lat_ns: list[int] = []
        nxt = time.monotonic()
        for k in range(n + 50):  # deadline loop; the first 50 are warm-up
            pub.publish_drogue(
                DrogueState(k, (float(k), 0.0, -1000.0), (56.6, 0.0, 0.0), (0.0,) * 3)
            )
            if same_process:
                smp = sub.wait_newer(k, 1.0)
                if smp is not None and k >= 50:
                    lat_ns.append(smp.latency_ns)
            nxt += period
            time.sleep(max(0.0, nxt - time.monotonic()))
        if same_process:
            sub.close()
        else:
            assert proc is not None
            if parent.poll(30.0):
                got, _ = parent.recv()
                lat_ns = got[50:]
            proc.join(10.0)
            if proc.is_alive():
                proc.terminate()
    us = [x / 1e3 for x in lat_ns]
    return {
        "n": len(us),
        "rate_hz": hz,
        "processes": 1 if same_process else 2,
        "express": express,
        "one_way_us_p50": round(statistics.median(us), 1) if us else None,
        "one_way_us_p99": round(_pct(us, 0.99), 1) if us else None,
        "one_way_us_max": round(max(us), 1) if us else None,
    }


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("what", choices=["codec", "zenoh", "hostile"], help="which figure")
    p.add_argument("--n", type=int, default=2000, help="samples (default 2000)")
    p.add_argument("--hz", type=int, default=200, help="zenoh publish rate (default 200)")
    p.add_argument("--same-process", action="store_true", help="zenoh subscriber in this process")
    p.add_argument("--no-express", action="store_true", help="zenoh batching on (express off)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    for name in ("n", "hz"):
        if getattr(args, name) < 1:
            print(f"aar bench link: error: --{name}: must be positive", file=sys.stderr)
            return 2
    if args.what == "codec":
        res = bench_codec(args.n)
    elif args.what == "hostile":
        res = bench_hostile(min(args.n, 200))
    else:
        res = bench_zenoh(args.n, args.hz, args.same_process, not args.no_express)
    if getattr(args, "json", False):
        print(json.dumps(res, indent=2))
    else:
        print(_summary(args.what, res))
    return 0


def _summary(what: str, res: dict[str, Any]) -> str:
    """The figures of ``res`` in a few lines (``--json`` prints them all)."""
    if what == "hostile":
        lines = [
            f"{name}: {r['bytes']} B, decode p50 {r['us_p50']} us, max {r['us_max']} us"
            for name, r in res.items()
            if isinstance(r, dict)
        ]
        lines.append(
            f"HIL own-ship datagram: sign {res['hil_sign_own_ship_us']} us, "
            f"verify {res['hil_verify_own_ship_us']} us"
        )
        return "\n".join(lines)
    if what == "codec":
        return "\n".join(
            f"{name}: {r['bytes']} B, encode {r['encode_us_p50']:.1f} us, decode "
            f"{r['decode_us_p50']:.1f} us (p50); encode+decode p99 "
            f"{r['encode_decode_us_p99']:.1f} us"
            for name, r in res.items()
            if isinstance(r, dict)
        )
    return (
        f"zenoh drogue sample, {res['processes']} process(es) at {res['rate_hz']} Hz: one-way "
        f"p50 {res['one_way_us_p50']} us, p99 {res['one_way_us_p99']} us, "
        f"max {res['one_way_us_max']} us"
    )


if __name__ == "__main__":
    ap = argparse.ArgumentParser(prog="python -m link.bench", description=__doc__)
    register(ap)
    sys.exit(run(ap.parse_args()))
