"""Fixed-rate executive of a process shell, and the loop statistics it keeps. The FCS
(``fcs.service``) ticks on it; the plant (``plant_sim.server``) keeps its own deadline loop,
interleaved with its HIL exchange, and applies the same catch-up rule (:func:`catch_up`).

Two ways to tick (docs/design.md, "Time"):

- **realtime**: a monotonic absolute-deadline loop. Deadline ``k`` is ``t0 + k * period``
  (``next += period``, never ``sleep(period)``, which drifts: docs/mavlink_zenoh.md §2.3,
  docs/performance.md). While it waits, the executive hands the remaining
  time to a ``poll(timeout_s)`` callback so the shell can service its sockets instead of
  sleeping blind. A tick that wakes more than one whole period late is counted and the loop
  catches up (the next deadlines are already due), so the mean rate holds; one that is
  ``max_catchup`` periods or more behind skips the missed deadlines and counts them as slips
  (F Prime's rate groups count slips the same way). A step that ends after the next deadline
  is an overrun.
- **lockstep**: the executive does not look at the clock to decide when to step; the shell
  calls :meth:`Executive.tick_now` for each accepted state frame. Rate and jitter are then
  those of the frames (the simulation runs as fast as the machine allows).

Time inside is integer nanoseconds from ``time.monotonic_ns`` (system-wide on Linux, so two
processes on one host can compare stamps); the simulation time the cores see is integer
microseconds and is owned by the plant.

:class:`LoopStats` records wake-up instants and step execution times and summarises them as
achieved rate, period jitter (|actual period - nominal|) p50/p99/max, overruns, slips and
execution time p50/p99/max, in milliseconds.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

NS_PER_US = 1_000
NS_PER_S = 1_000_000_000


def percentile_ms(samples_ns: list[int] | np.ndarray, q: float) -> float:
    """The ``q``-th percentile (0-100) of nanosecond samples, in ms; 0.0 when empty."""
    if len(samples_ns) == 0:
        return 0.0
    return float(np.percentile(np.asarray(samples_ns, dtype=np.float64), q)) / 1e6


@dataclass
class LoopStats:
    """Timing record of one fixed-rate loop (see module doc). ``period_ns`` is nominal."""

    period_ns: int
    wake_ns: list[int] = field(default_factory=list)
    exec_ns: list[int] = field(default_factory=list)
    overruns: int = 0
    slips: int = 0
    late_ticks: int = 0

    def record_wake(self, t_ns: int) -> None:
        self.wake_ns.append(t_ns)

    def record_exec(self, dt_ns: int) -> None:
        self.exec_ns.append(dt_ns)

    def summary(self, about_mean: bool = False) -> dict[str, float | int]:
        """Achieved rate (Hz, from first to last wake-up), period jitter, overruns, slips
        and execution time (ms). Plain floats and ints, ready for JSON. Jitter is about the
        nominal period, or about the mean one with ``about_mean`` (lockstep, where the
        period is whatever the machine allows)."""
        w = np.asarray(self.wake_ns, dtype=np.int64)
        steps = len(w)
        if steps >= 2:
            periods = np.diff(w)
            rate_hz = (steps - 1) * NS_PER_S / float(w[-1] - w[0]) if w[-1] > w[0] else 0.0
            ref = float(periods.mean()) if about_mean else self.period_ns
            jitter = np.abs(periods - ref)
            jit = (percentile_ms(jitter, 50), percentile_ms(jitter, 99), float(jitter.max()) / 1e6)
            period_max_ms = float(periods.max()) / 1e6
            period_max_at_s = float(w[int(periods.argmax())] - w[0]) / NS_PER_S
        else:
            rate_hz, jit, period_max_ms, period_max_at_s = 0.0, (0.0, 0.0, 0.0), 0.0, 0.0
        ex = self.exec_ns
        return {
            "steps": steps,
            "nominal_rate_hz": NS_PER_S / self.period_ns,
            "rate_hz": rate_hz,
            "period_jitter_p50_ms": jit[0],
            "period_jitter_p99_ms": jit[1],
            "period_jitter_max_ms": jit[2],
            "period_max_ms": period_max_ms,
            "period_max_at_s": period_max_at_s,
            "overruns": self.overruns,
            "slips": self.slips,
            "late_ticks": self.late_ticks,
            "exec_p50_ms": percentile_ms(ex, 50),
            "exec_p99_ms": percentile_ms(ex, 99),
            "exec_max_ms": float(max(ex)) / 1e6 if ex else 0.0,
        }


def catch_up(
    deadline_ns: int, now_ns: int, period_ns: int, max_catchup: int
) -> tuple[int, bool, int]:
    """The catch-up rule of a deadline loop woken at ``now_ns`` for ``deadline_ns``:
    (deadline to advance from, whether the tick was late, slips). A tick more than one whole
    period late is late, and the loop catches up (the next deadlines are already due, so the
    mean rate holds); one ``max_catchup`` periods or more behind skips the missed deadlines
    and counts them as slips (F Prime's rate groups count slips the same way)."""
    late = now_ns - deadline_ns
    if late < period_ns:
        return deadline_ns, False, 0
    if late < max_catchup * period_ns:
        return deadline_ns, True, 0
    missed = late // period_ns
    return deadline_ns + missed * period_ns, True, int(missed)


def _sleep_poll(timeout_s: float) -> None:
    time.sleep(timeout_s)


class Executive:
    """Fixed-rate tick source with timing statistics (see module doc).

    period_us: nominal period (integer microseconds). clock_ns: monotonic clock (ns).
    """

    def __init__(
        self,
        period_us: int,
        *,
        clock_ns: Callable[[], int] = time.monotonic_ns,
        max_catchup: int = 10,
    ) -> None:
        if not isinstance(period_us, int) or period_us <= 0:
            raise ValueError(f"period_us must be a positive integer, got {period_us!r}")
        self.period_ns = period_us * NS_PER_US
        self.clock_ns = clock_ns
        self.max_catchup = max_catchup
        self.stats = LoopStats(self.period_ns)
        self.next_ns: int | None = None
        self._step_start_ns = 0

    # -- realtime --------------------------------------------------------------------------
    def start(self, first_deadline_ns: int | None = None) -> None:
        """Arm the deadline loop; the first deadline is ``first_deadline_ns`` (default now)."""
        self.next_ns = self.clock_ns() if first_deadline_ns is None else first_deadline_ns

    def realign(self, deadline_ns: int) -> None:
        """Move the deadline grid so that a deadline falls at ``deadline_ns`` (phase lock to
        an external tick, e.g. the plant's frames); the period is unchanged."""
        self.next_ns = deadline_ns

    def wait_next(self, poll: Callable[[float], None] = _sleep_poll) -> int:
        """Wait for the next deadline, servicing I/O with ``poll(timeout_s)`` meanwhile.

        ``poll`` must return after at most ``timeout_s`` (it may return earlier, e.g. when a
        frame arrived; the executive then calls it again with what remains). Returns the
        wake-up instant (ns) and advances the deadline by one period, after the catch-up
        rule (:func:`catch_up`: a late tick is counted and caught up; one ``max_catchup``
        periods behind skips the missed deadlines as slips).
        """
        if self.next_ns is None:
            self.start()
        assert self.next_ns is not None
        deadline = self.next_ns
        while True:
            now = self.clock_ns()
            remaining = deadline - now
            if remaining <= 0:
                break
            poll(remaining / NS_PER_S)
        deadline, late, slips = catch_up(deadline, now, self.period_ns, self.max_catchup)
        self.stats.late_ticks += int(late)
        self.stats.slips += slips
        self.next_ns = deadline + self.period_ns
        self.stats.record_wake(now)
        return now

    # -- lockstep ----------------------------------------------------------------------------
    def tick_now(self) -> int:
        """Record a tick at the current instant (lockstep: one per accepted frame)."""
        now = self.clock_ns()
        self.stats.record_wake(now)
        return now

    # -- step timing (both modes) -----------------------------------------------------------
    def step_begin(self) -> None:
        self._step_start_ns = self.clock_ns()

    def step_end(self, *, realtime: bool) -> int:
        """Record the execution time of the step begun by :meth:`step_begin`; in realtime a
        step that ends after the next deadline counts as an overrun. Returns the time (ns)."""
        now = self.clock_ns()
        self.stats.record_exec(now - self._step_start_ns)
        if realtime and self.next_ns is not None and now > self.next_ns:
            self.stats.overruns += 1
        return now
