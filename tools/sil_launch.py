"""Process plumbing for the SIL launcher and harness: free loopback ports, child processes
started and stopped by PID (terminate, then kill after a timeout), settings overrides that put
every link of one SIL instance on its own ports.

Nothing here speaks MAVLink or zenoh; the links live in ``link``.
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO


def free_port(kind: int = socket.SOCK_DGRAM) -> int:
    """A port on 127.0.0.1 that is free now for ``kind`` (UDP by default). The kernel picks
    it; another process may take it before we bind, which on a test host is rare enough."""
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def free_ports_overrides() -> list[str]:
    """Settings overrides (``section.key=value``) that move every SIL endpoint of one
    instance to free loopback ports: plant and FCS MAVLink ports, ground-station port and
    the zenoh tanker endpoint."""
    zport = free_port(socket.SOCK_STREAM)
    return [
        f"mavlink.plant_port={free_port()}",
        f"mavlink.fcs_port={free_port()}",
        f"mavlink.gcs_port={free_port()}",
        f"mavlink.harness_port={free_port()}",
        f'zenoh.tanker_listen="tcp/127.0.0.1:{zport}"',
        f'zenoh.fcs_connect="tcp/127.0.0.1:{zport}"',
    ]


#: environment variable with the launcher's PID: a child started by :class:`Child` ends
#: (SIGTERM to itself, its shell's clean stop) when that process is gone
PARENT_ENV = "AAR_PARENT_PID"
#: how often a child looks for its launcher
PARENT_POLL_S = 0.5


def exit_with_parent() -> None:
    """In a child started by :class:`Child` (``$AAR_PARENT_PID`` set): a daemon thread that
    sends SIGTERM to this process once its parent is no longer that PID (killed, even by
    SIGKILL: the child is re-parented), so no plant or FCS outlives a dead launcher by more
    than ``PARENT_POLL_S`` plus its clean stop. Without the variable: nothing."""
    import threading

    want = os.environ.get(PARENT_ENV, "")
    if not want.isdigit():
        return
    ppid = int(want)

    def watch() -> None:
        while os.getppid() == ppid:
            time.sleep(PARENT_POLL_S)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=watch, name="parent-watch", daemon=True).start()


#: environment variable naming the HIL signing key file (link.hil_auth.KEY_FILE_ENV; not
#: imported here so that this module needs no link import)
HIL_KEY_ENV = "AAR_HIL_KEY_FILE"
_session_key: str | None = None


def new_hil_key() -> tuple[str, Path]:
    """A new HIL signing key file (random passphrase, mode 0600) in a new private directory
    (mode 0700); returns (key file path, directory). The caller removes the directory."""
    from link.signing import write_key_file

    d = Path(tempfile.mkdtemp(prefix="aar-key-"))
    path = d / "hil.key"
    write_key_file(path)
    return str(path), d


def session_hil_key() -> str:
    """The key file every child of this launching process gets unless told otherwise
    (``Child.start``): made once, removed at exit. ``aar sil`` makes one per run instead."""
    global _session_key
    if _session_key is None:
        path, d = new_hil_key()
        atexit.register(shutil.rmtree, d, True)
        _session_key = path
    return _session_key


def aar_argv(*args: str) -> list[str]:
    """The command line that runs ``aar ARGS`` with this interpreter (no PATH lookup) from
    the installed package: ``-P`` keeps the working directory off ``sys.path``, so a
    ``tools/`` (or ``fcs/``, ``link/``...) folder there never runs in place of ours."""
    return [sys.executable, "-P", "-m", "tools.cli", *args]


@dataclass
class Child:
    """A child process we started; its stdout/stderr go to files in ``log_dir``."""

    name: str
    argv: list[str]
    log_dir: Path
    proc: subprocess.Popen[bytes] | None = None
    _files: list[TextIO] = field(default_factory=list)

    @property
    def stdout_path(self) -> Path:
        return self.log_dir / f"{self.name}.out"

    @property
    def stderr_path(self) -> Path:
        return self.log_dir / f"{self.name}.err"

    def start(self, env: dict[str, str] | None = None, cpus: set[int] | None = None) -> None:
        """Start the process; ``cpus``: the CPUs it (and its threads) may run on (default:
        ours). The affinity is set on the launching thread around the fork, so the child has
        it from its first instruction."""
        self.log_dir.mkdir(parents=True, exist_ok=True)
        out = open(self.stdout_path, "w")  # noqa: SIM115 (closed in stop())
        err = open(self.stderr_path, "w")  # noqa: SIM115
        self._files = [out, err]
        full_env = dict(os.environ)
        full_env.setdefault("PYTHONUNBUFFERED", "1")
        if env:
            full_env.update(env)
        if not full_env.get(HIL_KEY_ENV):  # a plant and an FCS started here share a key
            full_env[HIL_KEY_ENV] = session_hil_key()
        full_env[PARENT_ENV] = str(os.getpid())  # the child ends when we do (exit_with_parent)
        old_cpus = None
        if cpus is not None:
            old_cpus = os.sched_getaffinity(0)
            os.sched_setaffinity(0, cpus)
        try:
            self.proc = subprocess.Popen(
                self.argv, stdin=subprocess.DEVNULL, stdout=out, stderr=err, env=full_env
            )
        finally:
            if old_cpus is not None:
                os.sched_setaffinity(0, old_cpus)

    @property
    def pid(self) -> int:
        assert self.proc is not None
        return self.proc.pid

    def poll(self) -> int | None:
        return None if self.proc is None else self.proc.poll()

    def wait(self, timeout_s: float) -> int | None:
        if self.proc is None:
            return None
        try:
            return self.proc.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def signal(self, sig: int) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(sig)

    def stop(self, timeout_s: float = 3.0) -> int | None:
        """Terminate (SIGTERM), then kill after ``timeout_s``; returns the exit status."""
        rc = None
        if self.proc is not None:
            if self.proc.poll() is None:
                self.proc.send_signal(signal.SIGTERM)
                rc = self.wait(timeout_s)
                if rc is None:
                    self.proc.kill()
                    rc = self.wait(timeout_s)
            else:
                rc = self.proc.returncode
        for f in self._files:
            f.close()
        self._files = []
        return rc

    def stderr_tail(self, lines: int = 5) -> str:
        try:
            text = self.stderr_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""
        return "\n".join(text.strip().splitlines()[-lines:])


def read_json(path: Path) -> dict[str, Any] | None:
    try:
        data = json.loads(path.read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None
    return data if isinstance(data, dict) else None


def parse_overrides(items: list[str] | None) -> dict[str, Any]:
    """``["mavlink.gcs_port=14560", 'zenoh.drogue_key="a/b"']`` -> nested overrides for
    :func:`link.settings.load_settings`. Values are TOML values; a bare word is a string.
    A malformed item raises ParamError naming it."""
    import tomllib

    from link.params import ParamError

    out: dict[str, Any] = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        path = [k.strip() for k in key.split(".")]
        if not sep or not all(path):
            raise ParamError("--set", f"{item!r}: expected SECTION.KEY=VALUE")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        node = out
        for k in path[:-1]:
            node = node.setdefault(k, {})
            if not isinstance(node, dict):
                raise ParamError("--set", f"{item!r}: {k} is both a value and a table")
        node[path[-1]] = value
    return out


def add_settings_args(p: Any) -> None:
    """The settings options every SIL subcommand shares."""
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="SECTION.KEY=VALUE",
        help="override a link setting (link.toml), e.g. --set mavlink.gcs_port=14560",
    )
    p.add_argument("--settings", default=None, metavar="TOML", help="link settings file")


def add_signing_arg(p: Any) -> None:
    p.add_argument(
        "--signing-key",
        default=None,
        metavar="FILE",
        help="MAVLink 2 signing of the ground-station links with this key file "
        "(aar keygen; default: the setting mavlink.signing_key)",
    )


def signing_key_path(args: Any, settings: Any) -> str | None:
    """The key file in force: ``--signing-key``, else the setting; None = signing off."""
    path = getattr(args, "signing_key", None) or settings.mavlink.signing_key
    return path or None


def load_signing_secret(path: str | None, who: str) -> bytes | None:
    """The secret of a key file (None for none): a missing, unreadable or empty file is a
    ParamError naming it; a file others may read gives a warning on stderr."""
    from link.params import ParamError
    from link.signing import SigningKeyError, read_key_file

    if not path:
        return None
    try:
        kf = read_key_file(path)
    except SigningKeyError as exc:
        raise ParamError("--signing-key", str(exc)) from None
    if kf.warning:
        print(f"aar {who}: warning: {kf.warning}", file=sys.stderr)
    return kf.secret


def load_link_settings(args: Any) -> Any:
    """The settings of ``--settings`` and ``--set``; each off-host endpoint they allow
    (``allow_remote``) is warned about on stderr."""
    from link.settings import load_settings, remote_warnings

    s = load_settings(args.settings, overrides=parse_overrides(args.set))
    for line in remote_warnings(s):
        print(f"aar: warning: {line}", file=sys.stderr)
    return s


def out_file_arg(name: str) -> Callable[[str], str]:
    """argparse type: a file to write at the end of a run; refused now (one line naming
    ``name``, exit 2) if it is a directory or its directory does not exist or takes no new
    file (probed with an anonymous temporary file there), so nothing starts in vain."""
    import argparse
    import tempfile

    def parse(text: str) -> str:
        p = Path(text)
        parent = p.parent if str(p.parent) else Path(".")
        if p.is_dir():
            raise argparse.ArgumentTypeError(f"{name}: {text} is a directory")
        if not parent.is_dir():
            raise argparse.ArgumentTypeError(f"{name}: {parent} is not a directory")
        try:
            with tempfile.TemporaryFile(dir=parent):
                pass
        except OSError as exc:
            raise argparse.ArgumentTypeError(
                f"{name}: cannot write in {parent} ({exc.strerror})"
            ) from None
        return text

    parse.__name__ = name
    return parse


def out_dir_arg(name: str) -> Callable[[str], str]:
    """argparse type: a directory to write in, created now if missing; refused (one line
    naming ``name``, exit 2) if that fails (a file in its path, a read-only place)."""
    import argparse

    def parse(text: str) -> str:
        try:
            Path(text).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise argparse.ArgumentTypeError(
                f"{name}: cannot make directory {text} ({exc.strerror})"
            ) from None
        return text

    parse.__name__ = name
    return parse


def check_cpu(cpu: int | None) -> set[int] | None:
    """``--cpu N`` -> ``{N}`` if this process may run on CPU N, else ParamError; None -> None."""
    from link.params import ParamError

    if cpu is None:
        return None
    allowed = sorted(os.sched_getaffinity(0))
    if cpu not in allowed:
        raise ParamError("--cpu", f"{cpu} is not one of the CPUs allowed here {allowed}")
    return {cpu}


def add_rt_priority_arg(p: Any) -> None:
    p.add_argument(
        "--rt-priority",
        type=int,
        default=0,
        metavar="P",
        help="realtime mode: run under SCHED_FIFO priority P (1-99; 0 = normal scheduling)",
    )


def set_rt_priority(priority: int, who: str) -> None:
    """SCHED_FIFO for this process (threads started later inherit it), as a rig runs its
    executive; where not permitted (no CAP_SYS_NICE) a note on stderr, and carry on. The
    kernel's RT throttling keeps 5 % of each core for everything else."""
    from link.params import ParamError

    if priority == 0:
        return
    if not 1 <= priority <= 99:
        raise ParamError("--rt-priority", f"{priority} is not in 1..99 (0 = off)")
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except (PermissionError, OSError) as exc:
        print(f"aar {who}: note: SCHED_FIFO {priority} not permitted ({exc})", file=sys.stderr)
