"""``aar sil``: launch the FCS and plant processes, fly one docking, stop both, print figures.

Sequence: the FCS starts first; the launcher listens on the harness port
(``mavlink.harness_port``, a MAVLink link of its own: the ground-station port 14550 stays the
user's, whose ground station gets parameters, commands and modes during the run) and calls
the FCS ready when its HEARTBEAT arrives (not a log line);
then the plant starts and flies run 0 of ``--seed`` (the scenario of run 0 of
``aar campaign --seed S``). When the plant has judged the docking (or hit its time limit)
and exited, the FCS is stopped: SIGTERM, then SIGKILL after a timeout, only the PIDs this
command started. Every MAVLink frame seen on the harness link is written to a
``.tlog`` (8-byte big-endian UNIX time in us + the raw frame, the format pymavlink's
``mavlogfile`` and MAVProxy's tools read).

Printed (``--json``: one JSON object): ``docked`` (the plant's judgement: the probe reached
the drogue plane within the success radius), ``docking_error_m`` (at that instant, or at the
end of a run that never reached the plane), ``sim_s``, ``wall_s``,
``real_time_factor``, ``fcs`` {``rate_hz``, ``period_jitter_p99_ms``, ``overruns``},
``latency_ms`` {``p50``, ``p99``} (own-ship frame sent by the plant -> matching actuator
frame received by the plant), ``drogue_age_ms`` {``p50``, ``p99``} (tanker publish -> use in
an FCS step), and what else the processes reported. In lockstep ``fcs.rate_hz`` is the
step rate the machine achieved and the jitter is about the mean period.

``--hold``: the FCS arms and station-keeps until a ground station commands the approach
(DO_SET_MODE, docs/ICD.md); the run still ends at ``--max-sim-s`` or ``--timeout-s``.
``--signing-key FILE``: both ground-station links signed (the launcher checks the FCS's
signatures on its link and counts bad ones).
"""

from __future__ import annotations

import argparse
import shutil
import struct
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from tools.common import float_in, int_at_least, print_json
from tools.sil_launch import (
    HIL_KEY_ENV,
    Child,
    aar_argv,
    add_settings_args,
    add_signing_arg,
    check_cpu,
    free_ports_overrides,
    load_link_settings,
    load_signing_secret,
    new_hil_key,
    out_dir_arg,
    out_file_arg,
    parse_overrides,
    read_json,
    signing_key_path,
)

HELP = "launch plant and FCS processes and fly one docking"

_TLOG_STAMP = struct.Struct(">Q")
#: realtime default: both processes under SCHED_FIFO 10 where permitted (it cuts the FCS
#: period jitter when another process loads a core: ``aar bench sil --only realtime``
#: prints it). Processes that are not permitted carry on normally.
RT_PRIORITY = 10
# ``--cpu N`` puts both processes (and their zenoh threads) on one CPU; they then block
# instead of busy-polling (``link.udp.spin_allowed``): slower than busy-polling on two CPUs,
# faster than blocking on two (``aar bench sil --only lockstep --cpu N`` against without).
# Useful when the other CPU is busy.


class SilError(RuntimeError):
    """A process failed to start or ended abnormally (message says which and why)."""


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mode", choices=("lockstep", "realtime"), default="lockstep")
    p.add_argument("--controller", choices=("standard", "probe", "predictive"), default="probe")
    p.add_argument(
        "--seed", type=int_at_least("seed", 0), default=0, help="root seed (run 0 of the campaign)"
    )
    p.add_argument(
        "--scenario",
        default=None,
        help="plant scenario: a shipped name or a .toml path (default: the plant's, paper)",
    )
    p.add_argument(
        "--servos",
        action="store_true",
        help="the plant with its primary servos and the FCS set for them "
        "(docs/turbulence.md, 'Actuator dynamics')",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--tlog",
        default=None,
        type=out_file_arg("--tlog"),
        metavar="PATH",
        help="telemetry log of the harness link (default: in the log dir)",
    )
    p.add_argument(
        "--log-dir",
        default=None,
        type=out_dir_arg("--log-dir"),
        help="where the processes' logs go (default: temp)",
    )
    p.add_argument(
        "--max-sim-s",
        type=float_in("--max-sim-s", 1.0, 3600.0),
        default=120.0,
        help="plant's time limit (sim s)",
    )
    p.add_argument(
        "--rt-priority",
        type=int,
        default=RT_PRIORITY,
        metavar="P",
        help=f"realtime: SCHED_FIFO priority of both processes (default {RT_PRIORITY}; 0 = off)",
    )
    p.add_argument(
        "--cpu",
        type=int,
        default=None,
        metavar="N",
        help="run both processes on CPU N only (default: any CPU; lockstep is faster on two)",
    )
    p.add_argument(
        "--timeout-s",
        type=float_in("--timeout-s", 1.0, 86400.0),
        default=900.0,
        help="wall-clock limit of the run",
    )
    p.add_argument(
        "--gcs-forward",
        default=None,
        metavar="HOST:PORT",
        help="also forward every harness-link datagram there (e.g. to aar monitor)",
    )
    p.add_argument(
        "--free-ports",
        action="store_true",
        help="put every link on free loopback ports instead of the settings'",
    )
    p.add_argument(
        "--hold",
        action="store_true",
        help="arm and station-keep until a ground station commands the approach",
    )
    add_signing_arg(p)
    add_settings_args(p)


class GcsTap:
    """The launcher's harness-link socket: sees the FCS HEARTBEAT, tracks the phase and
    sim time it reports, and writes every frame to a tlog. With a signing ``secret`` only
    frames with a good signature count (the others are counted in ``bad_frames``)."""

    def __init__(
        self,
        settings: Any,
        tlog_path: Path,
        forward: tuple[str, int] | None = None,
        secret: bytes | None = None,
    ) -> None:
        from link.mavlink_codec import MavlinkDecoder
        from link.signing import Verifier
        from link.udp import UdpEndpoint

        m = settings.mavlink
        self.fcs_id = (m.fcs_system_id, m.fcs_component_id)
        if m.harness_addr is None:
            raise OSError("no harness link (mavlink.harness_port = 0)")
        self.ep = UdpEndpoint(*m.harness_addr)
        self.verifier = Verifier(secret) if secret is not None else None
        self.bad_frames = 0
        tlog_path.parent.mkdir(parents=True, exist_ok=True)
        self.tlog = open(tlog_path, "wb")  # noqa: SIM115 (closed in close())
        self.dec = MavlinkDecoder(on_frame=self._log)
        self.heartbeats = 0
        self.texts: list[str] = []
        self.sim_ms = 0
        self.frames = 0
        self.forward = forward

    def _log(self, raw: bytes) -> None:
        self.tlog.write(_TLOG_STAMP.pack(int(time.time() * 1e6)) + raw)
        self.frames += 1

    def poll(self, timeout_s: float) -> None:
        from link.mavlink_codec import Heartbeat, NamedValueFloat, StatusText
        from link.signing import Verdict, split_frames

        data = self.ep.recv(timeout_s)
        while data is not None:
            if self.forward is not None:
                self.ep.send_to(data, self.forward)
            if self.verifier is not None:
                frames = split_frames(data)
                good = [f for f in frames if self.verifier.check(f) is Verdict.OK]
                self.bad_frames += len(frames) - len(good)
                data = b"".join(good)
            for rec in self.dec.feed_datagram(data):
                if isinstance(rec, Heartbeat):
                    if (rec.src_system, rec.src_component) == self.fcs_id:
                        self.heartbeats += 1
                elif isinstance(rec, StatusText):
                    self.texts.append(rec.text)
                elif isinstance(rec, NamedValueFloat) and rec.name == "sim_s":
                    self.sim_ms = max(self.sim_ms, int(rec.value * 1000.0))
            data = self.ep.recv(0.0)

    def close(self) -> None:
        self.tlog.close()
        self.ep.close()


def fly(
    mode: str = "lockstep",
    controller: str = "probe",
    seed: int = 0,
    *,
    overrides: list[str] | None = None,
    free_ports: bool = False,
    settings_path: str | None = None,
    tlog: str | Path | None = None,
    log_dir: str | Path | None = None,
    max_sim_s: float = 120.0,
    timeout_s: float = 900.0,
    ready_timeout_s: float = 120.0,
    progress: bool = False,
    fcs_extra: list[str] | None = None,
    plant_extra: list[str] | None = None,
    gcs_forward: tuple[str, int] | None = None,
    rt_priority: int = RT_PRIORITY,
    cpu: int | None = None,
    hold: bool = False,
    signing_key: str | None = None,
) -> dict[str, Any]:
    """Fly one SIL docking (see module doc) and return the figures; ``cpu``: run both
    processes on that CPU only. Raises SilError (ParamError for a CPU not allowed here)."""
    from link.settings import load_settings

    cpus = check_cpu(cpu)
    sets = list(overrides or [])
    if free_ports:
        sets = free_ports_overrides() + sets
    settings = load_settings(settings_path, overrides=parse_overrides(sets))
    key = signing_key or settings.mavlink.signing_key or None
    secret = load_signing_secret(key, "sil")
    ldir = Path(log_dir) if log_dir else Path(tempfile.mkdtemp(prefix="aar-sil-"))
    tlog_path = Path(tlog) if tlog else ldir / "sil.tlog"
    common = [a for s in sets for a in ("--set", s)]
    if mode == "realtime":
        common += ["--rt-priority", str(rt_priority)]
    if settings_path:
        common += ["--settings", settings_path]
    fcs_own = (["--hold"] if hold else []) + (["--signing-key", str(key)] if key else [])
    fcs_stats, plant_stats = ldir / "fcs.json", ldir / "plant.json"
    for f in (fcs_stats, plant_stats):
        f.unlink(missing_ok=True)
    fcs = Child(
        "fcs",
        aar_argv(
            "fcs",
            "--mode",
            mode,
            "--controller",
            controller,
            "--stats",
            str(fcs_stats),
            *fcs_own,
            *common,
            *(fcs_extra or []),
        ),
        ldir,
    )
    plant = Child(
        "plant",
        aar_argv(
            "plant",
            "--mode",
            mode,
            "--seed",
            str(seed),
            "--max-sim-s",
            repr(max_sim_s),
            "--stats",
            str(plant_stats),
            *common,
            *(plant_extra or []),
        ),
        ldir,
    )
    try:
        tap = GcsTap(settings, tlog_path, gcs_forward, secret)
    except OSError as exc:
        raise SilError(
            f"cannot listen on the harness port udp {settings.mavlink.gcs_host}:"
            f"{settings.mavlink.harness_port} ({exc}); another aar sil? try --free-ports"
        ) from None
    bar = None
    t_start = time.monotonic()
    # a new HIL signing key for this run, in a private directory; both processes get its
    # path in their environment (never on the command line: link.hil_auth)
    key_path, key_dir = new_hil_key()
    key_env = {HIL_KEY_ENV: key_path}
    try:
        fcs.start(env=key_env, cpus=cpus)
        t_end = time.monotonic() + ready_timeout_s
        while tap.heartbeats == 0:
            if fcs.poll() is not None:
                raise SilError(
                    f"the FCS exited ({fcs.poll()}) before its first HEARTBEAT: {fcs.stderr_tail()}"
                )
            if time.monotonic() > t_end:
                raise SilError(
                    f"no FCS HEARTBEAT on the harness port {settings.mavlink.harness_port} "
                    f"within {ready_timeout_s:g} s"
                )
            tap.poll(0.05)
        plant.start(env=key_env, cpus=cpus)
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=round(max_sim_s, 1), unit="sim s", file=sys.stderr, leave=False)
        t_end = time.monotonic() + timeout_s
        while plant.poll() is None:
            if time.monotonic() > t_end:
                raise SilError(f"the run did not finish within {timeout_s:g} s of wall time")
            if fcs.poll() is not None:
                plant.wait(2.0)  # the plant notices the dead FCS within its link-loss time
                break
            tap.poll(0.05)
            if bar is not None:
                bar.n = round(tap.sim_ms / 1000.0, 1)
                bar.refresh()
        tap.poll(0.05)
    finally:
        if bar is not None:
            bar.close()
        plant_rc = plant.stop(5.0)
        fcs_rc = fcs.stop(5.0)
        shutil.rmtree(key_dir, ignore_errors=True)
        tap.poll(0.0)
        tap.close()
    total_wall = time.monotonic() - t_start
    ps, fs = read_json(plant_stats), read_json(fcs_stats)
    if ps is None or plant_rc not in (0,):
        raise SilError(
            f"plant failed (exit {plant_rc}): {plant.stderr_tail()}"
            + (f"\nFCS (exit {fcs_rc}): {fcs.stderr_tail()}" if fcs_rc else "")
        )
    if fs is None:
        raise SilError(f"the FCS left no statistics (exit {fcs_rc}): {fcs.stderr_tail()}")
    ex = fs["executive"]
    return {
        "mode": mode,
        "controller": controller,
        "seed": seed,
        "docked": ps["docked"],
        "docking_error_m": ps["docking_error_m"],
        "reached_drogue_plane": ps["judged"],
        "sim_s": ps["sim_s"],
        "wall_s": ps["wall_s"],
        "real_time_factor": ps["real_time_factor"],
        "fcs": {
            "rate_hz": ex["rate_hz"],
            "period_jitter_p99_ms": ex["period_jitter_p99_ms"],
            "overruns": ex["overruns"],
            "slips": ex["slips"],
            "late_ticks": ex["late_ticks"],
            "exec_p99_ms": ex["exec_p99_ms"],
            "missed_ticks": fs["missed_ticks"],
        },
        "latency_ms": {"p50": ps["latency_ms"]["p50"], "p99": ps["latency_ms"]["p99"]},
        "drogue_age_ms": {"p50": fs["drogue_age_ms"]["p50"], "p99": fs["drogue_age_ms"]["p99"]},
        "event": ps["event"],
        "fcs_phase": fs["phase"],
        "fcs_contact_error_m": fs["contact_error_m"],
        "steps": ps["steps"],
        "tlog": str(tlog_path),
        "tlog_frames": tap.frames,
        "tlog_bad_signatures": tap.bad_frames,
        "gcs_port": settings.mavlink.gcs_port,
        "harness_port": settings.mavlink.harness_port,
        "gcs_texts": tap.texts[-10:],
        "log_dir": str(ldir),
        "launcher_wall_s": total_wall,
        "exit_status": {"plant": plant_rc, "fcs": fcs_rc},
        "plant_stats": ps,
        "fcs_stats": fs,
    }


def run(args: argparse.Namespace) -> int:
    settings = load_link_settings(args)  # bad settings: one line, exit 2, before anything starts
    load_signing_secret(signing_key_path(args, settings), "sil")  # a bad key file: the same
    if not 0 <= args.rt_priority <= 99:
        from link.params import ParamError

        raise ParamError("--rt-priority", f"{args.rt_priority} is not in 0..99 (0 = off)")
    check_cpu(args.cpu)  # before anything starts
    plant_extra: list[str] = []
    if args.scenario is not None:
        from plant_sim.scenario import load_flyable_scenario

        # an unknown or unflyable one: one line, exit 2, before anything starts
        load_flyable_scenario(args.scenario)
        plant_extra = ["--scenario", str(Path(args.scenario).resolve())
                       if args.scenario.endswith(".toml") else args.scenario]  # fmt: skip
    fcs_extra: list[str] = []
    if args.servos:
        # the plant's [plant] servos and the FCS's parameters for them, as files the two
        # processes read (tools.closed_loop.SERVO_FCS_PARAMS: the in-process runner's)
        import tempfile

        from fcs.params import params_toml
        from tools.closed_loop import SERVO_FCS_PARAMS

        tmp = tempfile.TemporaryDirectory(prefix="aar-sil-servos-")
        cfg_dir = Path(tmp.name)  # removed with tmp, when this function returns
        (cfg_dir / "plant.toml").write_text("[plant]\nservos = true\n")
        (cfg_dir / "fcs.toml").write_text(params_toml(SERVO_FCS_PARAMS))
        plant_extra += ["--plant-config", str(cfg_dir / "plant.toml")]
        fcs_extra += ["--params", str(cfg_dir / "fcs.toml")]
    forward = None
    if args.gcs_forward:
        host, _, port = args.gcs_forward.rpartition(":")
        if not host or not port.isdigit() or not 1 <= int(port) <= 65535:
            from link.params import ParamError

            raise ParamError("--gcs-forward", f"{args.gcs_forward!r} is not HOST:PORT")
        forward = (host, int(port))
    try:
        res = fly(
            args.mode,
            args.controller,
            args.seed,
            overrides=args.set,
            free_ports=args.free_ports,
            settings_path=args.settings,
            tlog=args.tlog,
            log_dir=args.log_dir,
            max_sim_s=args.max_sim_s,
            timeout_s=args.timeout_s,
            progress=sys.stderr.isatty() and not args.json,
            gcs_forward=forward,
            rt_priority=args.rt_priority,
            cpu=args.cpu,
            plant_extra=plant_extra,
            fcs_extra=fcs_extra,
            hold=args.hold,
            signing_key=args.signing_key,
        )
    except SilError as exc:
        print(f"aar sil: error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        out = {k: v for k, v in res.items() if k not in ("plant_stats", "fcs_stats")}
        print_json(out)
    else:
        err = res["docking_error_m"]
        print(f"{res['mode']} SIL, {res['controller']} controller, seed {res['seed']}")
        print(
            f"  docked           {res['docked']}"
            + (f"  error {err:.4f} m" if err is not None else "")
        )
        print(
            f"  sim / wall       {res['sim_s']:.2f} s / {res['wall_s']:.2f} s "
            f"({res['real_time_factor']:.1f}x real time)"
        )
        f = res["fcs"]
        print(
            f"  FCS rate         {f['rate_hz']:.2f} Hz, jitter p99 "
            f"{f['period_jitter_p99_ms']:.3f} ms, overruns {f['overruns']}"
        )
        lat, age = res["latency_ms"], res["drogue_age_ms"]
        print(f"  latency          p50 {lat['p50']:.3f} ms, p99 {lat['p99']:.3f} ms")
        print(f"  drogue age       p50 {age['p50']:.3f} ms, p99 {age['p99']:.3f} ms")
        print(f"  tlog             {res['tlog']} ({res['tlog_frames']} frames)")
    return 0
