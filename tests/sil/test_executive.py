"""The fixed-rate executive: deadline arithmetic on a fake clock, and one short real loop."""

from __future__ import annotations

import pytest

from link.executive import Executive

pytestmark = pytest.mark.sil


class FakeClock:
    def __init__(self) -> None:
        self.t_ns = 0

    def __call__(self) -> int:
        return self.t_ns

    def sleep(self, timeout_s: float) -> None:
        self.t_ns += int(round(timeout_s * 1e9))


def test_deadlines_are_absolute_and_slips_are_counted() -> None:
    clk = FakeClock()
    ex = Executive(10_000, clock_ns=clk)
    ex.start(0)
    wakes = [ex.wait_next(clk.sleep) for _ in range(3)]
    assert wakes == [0, 10_000_000, 20_000_000]
    # a step that takes 25 ms: it overruns; the loop catches up on the missed deadline
    ex.step_begin()
    clk.t_ns += 25_000_000
    ex.step_end(realtime=True)
    assert ex.stats.overruns == 1
    assert ex.wait_next(clk.sleep) == 45_000_000 and ex.stats.late_ticks == 1
    assert ex.wait_next(clk.sleep) == 45_000_000  # the 40 ms deadline, due already
    assert ex.wait_next(clk.sleep) == 50_000_000  # back on the grid t0 + k * period
    assert ex.stats.slips == 0
    # a stall of max_catchup (10) periods or more: resynchronise, count the skipped ones
    clk.t_ns += 200_000_000
    assert ex.wait_next(clk.sleep) == 250_000_000
    assert ex.stats.slips == 19
    assert ex.wait_next(clk.sleep) == 260_000_000


def test_real_deadline_loop_holds_its_rate() -> None:
    ex = Executive(10_000)
    ex.start()
    for _ in range(51):
        ex.wait_next()
    s = ex.stats.summary()
    # 50 periods of 10 ms: the mean rate of a deadline loop is set by the first and last
    # wake-ups only; with a wake-up lateness p99 ~0.2-0.5 ms (docs/mavlink_zenoh.md §2.3) the
    # rate over 0.5 s is within 0.5 ms / 0.5 s = 0.1 %; 1 % leaves room for a loaded CI host.
    assert abs(s["rate_hz"] - 100.0) < 1.0
    assert s["steps"] == 51
