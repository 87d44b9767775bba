"""What the local cluster's fork server loads before it forks any worker (``tools.engine``):
the package's modules, and one draw of two laws flown so that numba's cached kernels and
its target are loaded too. A failure here only costs the workers that time: they import and
load on their first run, as spawned workers do. The set-up cache the draw filled is emptied,
so every worker starts from the same state whichever draws came before."""

from __future__ import annotations

import contextlib

with contextlib.suppress(Exception):
    from plant_sim.plant import clear_setup_cache
    from plant_sim.runs import draw_run
    from tools.campaign import fly_draw

    try:
        fly_draw("tools.closed_loop:fly_docking", draw_run(0, 0), ("standard", "probe"), {})
    finally:
        clear_setup_cache()
