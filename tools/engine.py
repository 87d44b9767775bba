"""The one engine for parallel runs: Dask distributed, from a laptop to a cluster.

Campaigns (``tools.campaign``) and sweeps fly their runs through this module; no other
pool of workers exists. Two ways to get workers:

* ``workers=K`` (default: the cores this process may use): an in-process ``LocalCluster``
  of K worker processes, one thread each, started on loopback and closed at the end;
* ``scheduler="tcp://HOST:PORT"``: a running cluster (``dask scheduler`` and ``dask
  worker`` processes on machines that have this package installed; README "Campaigns on
  a cluster"). Before any task is sent, every worker is asked which ``aar-sil`` it runs
  (distribution version and a SHA-256 of the package's sources and data,
  :func:`fingerprint`); a worker without the package, or with another version, is refused
  naming both.

API::

    with Engine(workers=None, scheduler=None) as eng:        # EngineError if unusable
        for key, out in eng.map(fn, tasks, progress=True, desc="runs"):
            if isinstance(out, TaskFailure): ...              # that task raised
            else: ...                                         # fn's return value

    for key, out in run_tasks(fn, tasks, workers=None, scheduler=None,
                              progress=True, desc="runs"):   # the same, one call
        ...

``fn`` is a module-level function (pickled by reference: the workers import it);
``tasks`` an iterable of ``(key, args)`` with ``key`` a hashable label unique among the
tasks (str, int or a tuple of them) and ``args`` the tuple ``fn`` is called with. Results
come back to the caller, in completion order (not submission order), each key exactly
once; the workers write nothing, so they need no shared file system. Per-task behaviour:

* a task whose ``fn`` raises an ``Exception`` yields a :class:`TaskFailure` (type, message
  and the worker's traceback); the other tasks go on;
* a worker that dies (killed, lost node) costs nothing: the scheduler re-runs its tasks on
  the others (a task that kills every worker it runs on is given up after Dask's
  ``distributed.scheduler.allowed-failures``, 3 by default, and yields a TaskFailure
  ``KilledWorker``);
* Ctrl-C in the caller (KeyboardInterrupt), or the caller leaving the loop early, cancels
  every outstanding task; what was yielded before stays the caller's;
* a lost scheduler raises :class:`EngineLostError`.

One engine can serve many campaigns (a sweep): ``tools.campaign.run_campaign(cfg,
engine=eng)`` flies on ``eng`` and leaves it open, so the cluster starts once. A script
that starts a local cluster must guard its entry point with ``if __name__ ==
"__main__":`` (the workers, forked from a fork server, import the main module as spawned
processes do; :data:`FORKSERVER_PRELOAD`).

Tasks are submitted in order, so with fewer workers than tasks the early ones run first.
The progress bar (tqdm, on stderr) counts completed tasks. The local cluster's worker
processes exit when their parent dies (Dask's nanny: each worker watches a pipe from its
parent and exits on its end-of-file), so a killed campaign leaves no process behind.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import hashlib
import importlib.metadata
import json
import logging
import multiprocessing
import os
import sys
import traceback
import uuid
from collections.abc import Callable, Hashable, Iterable, Iterator
from pathlib import Path
from typing import Any

from link.params import ParamError
from link.shell import skip_final_collection

DIST_NAME = "aar-sil"
PACKAGES = ("fcs", "plant_sim", "link", "tools")  # the distribution's top-level packages
SOURCE_SUFFIXES = (".py", ".toml", ".json")
CONNECT_TIMEOUT_S = 5.0  # an unreachable scheduler is reported after this long
WORKERS_TIMEOUT_S = 10.0  # a scheduler without any worker is reported after this long


class EngineError(ParamError):
    """The engine cannot be used (unreachable scheduler, a worker without the package or
    with another version, no worker): one line naming ``scheduler`` or ``workers``."""


class EngineLostError(RuntimeError):
    """The scheduler went away while tasks were outstanding (what was yielded stays)."""


@dataclasses.dataclass(frozen=True)
class TaskFailure:
    """A task that raised: the exception's type name and message, and the traceback
    formatted where it was raised (empty when the worker died instead)."""

    error_type: str
    message: str
    traceback: str

    def __str__(self) -> str:
        return f"{self.error_type}: {self.message}"


def _cores() -> int:
    """Cores this process may run on (the affinity mask where the OS has one)."""
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return os.cpu_count() or 1


@functools.cache
def fingerprint() -> str:
    """``"aar-sil <version> (sources <12 hex>)"``: the distribution's version and a SHA-256
    over the relative paths and bytes of its packages' sources and data files, so that two
    installations that could fly a run differently have different fingerprints."""
    try:
        version = importlib.metadata.version(DIST_NAME)
    except importlib.metadata.PackageNotFoundError:
        version = "not installed"
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for pkg in PACKAGES:
        files = sorted(
            p for p in (root / pkg).rglob("*") if p.suffix in SOURCE_SUFFIXES and p.is_file()
        )
        for p in files:
            rel = p.relative_to(root).as_posix()
            if "__pycache__" in rel:
                continue
            h.update(rel.encode() + b"\0" + p.read_bytes() + b"\0")
    return f"{DIST_NAME} {version} (sources {h.hexdigest()[:12]})"


# What a worker is asked, as an expression of builtins only, so that a worker lacking the
# package can still answer (the function that would compute it could not be unpickled
# there). ``eval`` itself is pickled by reference to builtins.
_PROBE = (
    "(lambda u: u.fingerprint() if u is not None else 'no aar-sil installed')"
    "((lambda m: __import__('tools.engine', fromlist=['fingerprint'])"
    " if m.util.find_spec('tools') is not None and m.util.find_spec('tools.engine')"
    " is not None else None)(__import__('importlib.util')))"
)


# The local cluster's workers are forked from a fork server (``multiprocessing``'s
# ``forkserver``, Dask's ``distributed.worker.multiprocessing-method``) that has imported the
# package and flown one draw (:mod:`tools.engine_preload`): a worker then starts with the
# imports, numba's kernels and its set-up done, not 1.3 s away from its first run. The server
# is started by the process's first local cluster and serves every later one; it exits with
# the process (it watches a pipe from it), and a worker it forked still watches its nanny's
# pipe, so a killed campaign leaves no process behind either way.
FORKSERVER_PRELOAD = ("distributed", "tools.engine_preload")
_ENV_KEYS = "AAR_ENGINE_ENV_KEYS"  # the client's variable names, for the worker to match
_env_matched = False


def _start_method() -> str:
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def start_forkserver() -> None:
    """Start the fork server now (it preloads in the background), so that its imports and
    its draw overlap with the caller's own imports; the first local cluster would start it
    anyway. A command that will start a local cluster calls it first (``aar campaign``,
    ``aar sweep``): a fresh ``aar campaign`` then ends 0.1-0.4 s sooner (docs/performance.md,
    "Start-up and exit"). If the command then stops on bad input, the server exits by itself
    once loaded (at most about 2 s later). Does nothing where the platform has no fork
    server."""
    if _start_method() != "forkserver":
        return
    import multiprocessing.forkserver

    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(list(FORKSERVER_PRELOAD))
    multiprocessing.forkserver.ensure_running()


def _match_environment() -> None:
    """Worker side, once: the environment the client had when it started the cluster. A
    forked worker inherits the fork server's environment (the client's when the server
    started) and the nanny then sets the client's current variables; this removes those the
    client no longer has. Dask's own (``distributed.nanny.*environ``) stay."""
    global _env_matched
    if _env_matched:
        return
    _env_matched = True
    names = os.environ.pop(_ENV_KEYS, None)
    if names is None:
        return  # not a local cluster's worker
    import dask

    keep = set(json.loads(names)) | {"PYTHONHASHSEED"}  # the nanny sets it for its workers
    for key in ("distributed.nanny.pre-spawn-environ", "distributed.nanny.environ"):
        keep.update(dask.config.get(key, {}) or {})
    for name in list(os.environ):
        if name not in keep:
            del os.environ[name]


def _call(fn: Callable[..., Any], args: tuple[Any, ...]) -> Any:
    """Worker side: ``fn(*args)``, an Exception turned into a TaskFailure (so the task
    itself succeeds and only its own result says it failed). The worker process's exit then
    skips its final collection (:func:`link.shell.skip_final_collection`): closing a local
    cluster whose workers flew runs took 0.3 s, 0.2 s of it that collection."""
    _match_environment()
    skip_final_collection()
    try:
        return fn(*args)
    except Exception as exc:
        return TaskFailure(type(exc).__name__, str(exc), traceback.format_exc())


def check_address(address: str) -> str:
    """``address`` if it reads ``tcp://HOST:PORT``, else EngineError (TLS would need
    certificates this engine does not take)."""
    proto, sep, rest = address.partition("://")
    host, _, port = rest.rpartition(":")
    if not sep or proto != "tcp" or not host or not port.isdigit():
        raise EngineError("scheduler", f"expected tcp://HOST:PORT, got {address!r}")
    return address


class Engine:
    """A Dask client on a local cluster (``workers``) or a running one (``scheduler``);
    a context manager (see module doc). ``workers`` and ``scheduler`` are exclusive."""

    def __init__(self, workers: int | None = None, scheduler: str | None = None):
        if scheduler is not None and workers is not None:
            raise EngineError("workers", "give --workers or --scheduler, not both")
        if workers is not None and workers < 1:
            raise EngineError("workers", f"must be >= 1, got {workers}")
        self.scheduler = None if scheduler is None else check_address(scheduler)
        self.workers = workers
        self._client: Any = None
        self._cluster: Any = None

    # ------------------------------------------------------------------ life cycle

    def __enter__(self) -> Engine:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        """Start the local cluster or connect to the scheduler, and check the workers."""
        if self._client is not None:
            return
        import dask
        from distributed import Client, LocalCluster

        # Dask's own log lines (a worker restarted, a result fetched again, a reconnection
        # attempt) are not ours to print: what they mean reaches the caller through map().
        # Dask's configuration sets some of its loggers' levels itself: set them all.
        for name in ["distributed", *logging.root.manager.loggerDict]:
            if name == "distributed" or name.startswith("distributed."):
                logging.getLogger(name).setLevel(logging.CRITICAL)
        if self.scheduler is None:
            n = self.workers or _cores()
            # the workers without Dask's statistical profiler: it samples the running task's
            # stack every 10 ms from the worker's event loop, and each sample takes the GIL
            # from the flight (measured, 12-run campaigns: no difference on a quiet machine,
            # half the runs' summed wall time with both cores shared); the nanny hands this
            # configuration to the worker processes it starts
            method = _start_method()
            cfg = {
                "distributed.worker.profile.enabled": False,
                "distributed.worker.multiprocessing-method": method,
            }
            env = dict(os.environ)
            env[_ENV_KEYS] = json.dumps(sorted(env))
            with dask.config.set(cfg):
                if method == "forkserver":
                    from distributed.utils import get_mp_context

                    # Dask sets its own preload list once, on its first call; ours replaces
                    # it, and counts only until the server has started
                    get_mp_context().set_forkserver_preload(list(FORKSERVER_PRELOAD))
                self._cluster = LocalCluster(
                    n_workers=n,
                    threads_per_worker=1,
                    processes=True,
                    host="127.0.0.1",
                    scheduler_port=0,
                    dashboard_address=None,  # nothing reads it; 0.06 s of every start
                    silence_logs=logging.ERROR,
                    env=env,
                )
            self._client = Client(self._cluster)
            return
        try:
            self._client = Client(self.scheduler, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise EngineError(
                "scheduler", f"cannot reach {self.scheduler}: {type(exc).__name__}"
            ) from None
        try:
            self._check_workers()
        except BaseException:
            self.close()
            raise

    def _check_workers(self) -> None:
        client = self._client
        try:
            client.wait_for_workers(1, timeout=WORKERS_TIMEOUT_S)
        except (TimeoutError, OSError):
            raise EngineError(
                "scheduler", f"{self.scheduler} has no worker after {WORKERS_TIMEOUT_S:g} s"
            ) from None
        mine = fingerprint()
        answers = client.run(eval, _PROBE, on_error="return")
        for addr, theirs in sorted(answers.items()):
            if isinstance(theirs, BaseException):
                theirs = f"no usable aar-sil ({type(theirs).__name__}: {theirs})"
            if theirs != mine:
                raise EngineError(
                    "scheduler",
                    f"worker {addr} runs {theirs}; this client runs {mine}",
                )

    def close(self) -> None:
        with contextlib.suppress(Exception):
            if self._client is not None:
                self._client.close()
        with contextlib.suppress(Exception):
            if self._cluster is not None:
                self._cluster.close()
        self._client = None
        self._cluster = None

    def describe(self) -> dict[str, Any]:
        """``{"engine": "local" | scheduler address, "workers": count now}``."""
        n = len(self._client.scheduler_info()["workers"]) if self._client else 0
        return {"engine": self.scheduler or "local", "workers": n}

    # ------------------------------------------------------------------ running

    def map(
        self,
        fn: Callable[..., Any],
        tasks: Iterable[tuple[Hashable, tuple[Any, ...]]],
        *,
        progress: bool = True,
        desc: str = "runs",
        unit: str = "run",
    ) -> Iterator[tuple[Hashable, Any]]:
        """Run ``fn(*args)`` for every ``(key, args)`` of ``tasks``; yield ``(key, result)``
        as each completes, ``result`` a :class:`TaskFailure` if the task raised (module
        doc). ``unit``: what the progress bar counts (one per task)."""
        from distributed import as_completed
        from tqdm import tqdm

        self.start()
        client = self._client
        tag = uuid.uuid4().hex[:8]
        futures: dict[Any, Hashable] = {}
        for n, (key, args) in enumerate(tasks):
            fut = client.submit(_call, fn, tuple(args), key=f"{desc}-{tag}-{n}", pure=False)
            futures[fut] = key
        if len(set(futures.values())) != len(futures):
            client.cancel(list(futures))
            raise ValueError("tasks: repeated key")
        bar = tqdm(total=len(futures), desc=desc, unit=unit, file=sys.stderr,
                   disable=not progress)  # fmt: skip
        left = dict(futures)
        try:
            ac = as_completed(list(futures))
            for fut in ac:
                key = left.get(fut)
                if key is None:  # a future re-added below that completed twice
                    continue
                if fut.status in ("lost", "pending"):
                    # Its result lived on a worker that died before we fetched it: the
                    # scheduler computes it again (we still hold the future); wait again.
                    ac.add(fut)
                    continue
                if fut.status == "finished":
                    out = fut.result()  # waits through a recomputation if lost meanwhile
                elif fut.status == "error":
                    exc = fut.exception()
                    tb = fut.traceback()
                    if isinstance(exc, KeyboardInterrupt | SystemExit):
                        raise exc
                    tb_text = "".join(traceback.format_tb(tb)) if tb is not None else ""
                    msg = str(exc)
                    if type(exc).__name__ == "KilledWorker":  # Dask's is a paragraph
                        msg = msg.split(". ")[0]
                    out = TaskFailure(type(exc).__name__, msg, tb_text)
                else:  # cancelled, and not by us: the scheduler went away
                    raise EngineLostError(f"lost the scheduler ({fut.status} task)")
                del left[fut]
                fut.release()  # the workers may drop the result now
                bar.update(1)
                yield key, out
        finally:
            bar.close()
            if left:
                with contextlib.suppress(Exception):
                    client.cancel(list(left))


def run_tasks(
    fn: Callable[..., Any],
    tasks: Iterable[tuple[Hashable, tuple[Any, ...]]],
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool = True,
    desc: str = "runs",
) -> Iterator[tuple[Hashable, Any]]:
    """One call: an :class:`Engine` for these tasks only, closed when the iteration ends
    (or is abandoned). The engine starts (and may raise :class:`EngineError`) at the first
    ``next()``."""
    with Engine(workers=workers, scheduler=scheduler) as eng:
        yield from eng.map(fn, tasks, progress=progress, desc=desc)
