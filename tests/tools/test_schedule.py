"""The FCS gain schedule committed in ``fcs/data/schedule.json`` is what ``aar schedule``
generates from the current plant (docs/design.md: the FCS never imports the plant; what it needs
of the plant's model it loads from a data file that a command regenerates, with a test that
the committed file matches the command's output)."""

from __future__ import annotations

import json

import numpy as np

from fcs.schedule import Schedule
from tools.schedule_cmd import default_path, render


def test_committed_schedule_matches_the_command_output() -> None:
    """Equal to the last printed digit (10 significant figures, the file's own rounding):
    regenerate with `aar schedule` after any change to the plant model."""
    generated = json.loads(render())
    committed = json.loads(default_path().read_text())
    assert committed["points"] and len(committed["points"]) == len(generated["points"])
    for key in ("version", "alt_m", "weight_lb", "states", "inputs"):
        assert committed[key] == generated[key]
    for pc, pg in zip(committed["points"], generated["points"], strict=True):
        assert pc["speed_kt"] == pg["speed_kt"]
        for key in ("x_trim", "u_trim_pct", "A", "B"):
            # rtol 1e-8: two last-digit steps of the file's 10-figure rounding. atol 1e-8:
            # the round-off floor of the central differences (~1e-15 |f| / h = 1e-11 for
            # h = 1e-3) on entries that are physically zero (measured: 1e-12 entries change
            # sign between two numpy environments on this machine); entries that matter are
            # 1e-4 and up. A platform's last bits never fail it; a model change always does.
            np.testing.assert_allclose(
                np.array(pc[key]),
                np.array(pg[key]),
                rtol=1e-8,
                atol=1e-8,
                err_msg=f"{pc['speed_kt']} kt {key}",
            )


def test_schedule_loads_and_is_physical() -> None:
    """The FCS can load it; at 110 kt the quasi-static roll and pitch damping are negative
    (a helicopter's rate damping) and the on-axis control sensitivities have the signs of the
    stick convention (lateral stick right rolls right, collective up climbs: w decreases)."""
    s = Schedule.load()
    m = s.at(110.0)
    assert m.A[3, 3] < 0 and m.A[4, 4] < 0
    assert m.B[3, 0] > 0  # p per % lateral
    assert m.B[2, 2] < 0  # w per % collective (z down)
