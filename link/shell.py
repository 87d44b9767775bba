"""What the two process shells share (``fcs.service``, the FCS; ``plant_sim.server``, the
plant): exit statuses, the link-loss error, the garbage-collector discipline, the socket spin
budgets, the stop signals and the statistics line. The fixed-rate executive and its
catch-up rule are in :mod:`link.executive`.

Garbage collection: before the first frame a shell collects once, freezes what start-up
allocated and disables the automatic collector (:func:`quiet_gc`); from then on it collects
the young generations itself every :data:`GC_EVERY` steps, after a step's frame is out
(:func:`collect_between_steps`). The automatic collector would otherwise stop a step now and
then, and a full collection (tens of milliseconds with numba loaded: docs/performance.md)
must not fall inside the first steps, to which the realtime grid locks.

Exit: :func:`skip_final_collection` makes a process's exit skip the interpreter's last full
collection over everything start-up left tracked (numba's compiler objects: ~120,000 with
the plant and the FCS loaded), which took 0.2 s of every exit (docs/performance.md,
"Start-up and exit").

Spinning: after sending, a shell busy-polls its sockets for a short time before blocking
(``link.udp.wait_readable``), saving a sleeping process's wake-up, only where the process may
use more than one CPU (``link.udp.spin_allowed``): a spin on a single CPU would starve its
peer.
"""

from __future__ import annotations

import atexit
import functools
import gc
import json
import signal
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import Any

from link.files import atomic_write_text, json_safe

EXIT_OK = 0
EXIT_LINK_LOST = 3
#: the modes both shells run in (docs/design.md, "Time")
MODES = ("lockstep", "realtime")
#: the longest a zenoh session may take to close at exit (it waits for its peer, which may be
#: stopped); then the process ends anyway
CLOSE_TIMEOUT_S = 1.0
#: collect the young generations every this many steps (the automatic collector is off)
GC_EVERY = 10
#: lockstep: busy-poll the sockets this long before blocking; the peer's next frame follows
#: well within it (docs/performance.md; ``aar bench sil --only lockstep`` measures the
#: real-time factor with it)
LOCKSTEP_SPIN_MS = 1.0
#: realtime: after a wake-up or a send, busy-poll this long for the peer's frame
REALTIME_SPIN_MS = 1.5
NS_PER_S = 1_000_000_000


class LinkLostError(RuntimeError):
    """The peer stopped sending (the message says which frames, for how long)."""


def spin_seconds(
    mode: str, lockstep_ms: float, realtime_ms: float | None, allowed: bool
) -> tuple[float, float]:
    """(lockstep spin, realtime spin) in seconds for a shell in ``mode``: the one of its mode,
    0 for the other, both 0 where spinning is not ``allowed``."""
    rt = REALTIME_SPIN_MS if realtime_ms is None else realtime_ms
    return (
        lockstep_ms * 1e-3 if mode == "lockstep" and allowed else 0.0,
        rt * 1e-3 if mode == "realtime" and allowed else 0.0,
    )


def quiet_gc() -> None:
    """Before the first frame: collect once, freeze start-up's objects, switch the automatic
    collector off (module doc)."""
    gc.collect()
    gc.freeze()
    gc.disable()


@functools.cache
def skip_final_collection() -> None:
    """At this process's exit, freeze the tracked objects (``gc.freeze`` in an ``atexit``
    hook, which runs before the interpreter's finalisation) so that the finalisation's
    full collection has nothing to traverse; the memory goes back to the system with the
    process. Cyclic garbage then left uncollected is what a killed process leaves too: the
    processes here hold no finaliser that writes anything (files are written atomically and
    closed where they are written). Idempotent."""
    atexit.register(gc.freeze)


def collect_between_steps(steps: int) -> None:
    """After a step's frame is out: the young generations, every :data:`GC_EVERY` steps."""
    if steps % GC_EVERY == 0:
        gc.collect(1)


Handler = Callable[[int, FrameType | None], Any]


def catch_stop_signals(handler: Handler) -> dict[int, Any]:
    """Install ``handler`` for SIGTERM and SIGINT; returns the handlers it replaced, for
    :func:`restore_signals`."""
    return {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}


def restore_signals(old: dict[int, Any]) -> None:
    for s, h in old.items():
        signal.signal(s, h)


def stats_line(stats: dict[str, Any], status: int) -> str:
    """The statistics with the exit status as one line of strict JSON: a non-finite number (a
    diverged state's error) becomes null, so the line always exists (a NaN had made the dump
    raise: exit 1, a traceback and no statistics)."""
    return json.dumps(json_safe({**stats, "exit_status": status}), allow_nan=False)


def publish_stats(text: str, path: Path | None) -> None:
    """Write the statistics line to ``path`` (atomically, when given) and to stdout."""
    if path is not None:
        atomic_write_text(path, text + "\n")  # O_EXCL temporary, then rename
    print(text, flush=True)
