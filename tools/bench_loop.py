"""``aar bench loop [--seed S] [--index I] [--controller C] [--json]``: the in-process closed
loop of one docking (run I of seed S, ``tools.closed_loop``), timed by part.

Prints ``reset_s`` (``PlantCore.reset``: the hose equilibrium, the wind field, the
formation trims), ``fcs_step_us`` and ``plant_step_us`` (mean wall time of one
``FcsCore.step`` and one ``PlantCore.step``, i.e. one FCS period of 10 ms), ``steps``,
``sim_s``, ``loop_wall_s`` (the steps alone), ``real_time_factor`` (sim_s / loop_wall_s,
the speed that carries over to lockstep SIL), ``real_time_factor_with_reset`` and
``fly_docking_wall_s`` (one whole ``fly_docking`` call, as a campaign worker makes it,
histories recorded). A first, untimed docking loads the numba cache and the still-air trim
cache, as a campaign worker's first run does (the plant's set-up cache is cleared before
each timed part, so ``reset_s`` is the set-up of a new draw); then ``--repeat`` timed
dockings, each figure the best of them (the machine is shared: the best is the least
disturbed).
"""

from __future__ import annotations

import argparse
import math
import time
from typing import TYPE_CHECKING, Any

from tools.common import int_at_least, print_json

if TYPE_CHECKING:
    from link.messages import DrogueState

HELP = "in-process closed loop of one docking, timed by part"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int_at_least("seed", 0), default=0, help="root seed (default 0)")
    p.add_argument(
        "--index", type=int_at_least("index", 0), default=0, help="run index (default 0)"
    )
    p.add_argument(
        "--controller",
        choices=("standard", "probe", "predictive"),
        default="probe",
        help="default probe",
    )
    p.add_argument(
        "--repeat",
        type=int_at_least("repeat", 1),
        default=3,
        help="timed dockings; each figure is the best of them (default 3)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def bench_loop(
    seed: int = 0, index: int = 0, controller: str = "probe", repeat: int = 3
) -> dict[str, Any]:
    from plant_sim.plant import PlantConfig, PlantCore, clear_setup_cache
    from plant_sim.runs import draw_run
    from tools.closed_loop import fly_docking, make_fcs

    draw = draw_run(seed, index)
    fly_docking(draw, controller, record=False)  # warm-up: numba cache, still-air trim

    clear_setup_cache()  # the timed runs compute their set-up, as a run of a new draw does
    t0 = time.perf_counter()
    res = fly_docking(draw, controller, record=True)
    t_fly = time.perf_counter() - t0

    best: dict[str, float] = {}
    for _ in range(max(1, repeat)):
        plant = PlantCore(PlantConfig())
        fcs = make_fcs(controller)
        clear_setup_cache()
        t0 = time.perf_counter()
        drogue: DrogueState | None
        own, drogue = plant.reset(draw)
        t_reset = time.perf_counter() - t0
        dt = plant.config.fcs_period_us * 1e-6
        t_fcs = t_plant = 0.0
        steps = 0
        pc = time.perf_counter
        while not plant.done:
            a = pc()
            cmd, _tel = fcs.step(own, drogue, dt)
            b = pc()
            own, drogue, event = plant.step(cmd)
            c = pc()
            t_fcs += b - a
            t_plant += c - b
            steps += 1
            if event is not None:
                break
        for k, v in (
            ("reset", t_reset),
            ("fcs", t_fcs),
            ("plant", t_plant),
            ("loop", t_fcs + t_plant),
            ("total", t_reset + t_fcs + t_plant),
        ):
            best[k] = min(best.get(k, math.inf), v)
    sim_s = plant.t_s
    loop = best["loop"]
    return {
        "seed": seed,
        "index": index,
        "controller": controller,
        "docked": plant.event is not None,
        "error_m": res.error_m,
        "steps": steps,
        "sim_s": sim_s,
        "repeat": max(1, repeat),
        "reset_s": best["reset"],
        "fcs_step_us": 1e6 * best["fcs"] / max(steps, 1),
        "plant_step_us": 1e6 * best["plant"] / max(steps, 1),
        "loop_wall_s": loop,
        "real_time_factor": sim_s / loop if loop > 0 else 0.0,
        "real_time_factor_with_reset": sim_s / best["total"],
        "fly_docking_wall_s": t_fly,
    }


def run(args: argparse.Namespace) -> int:
    out = bench_loop(int(args.seed), int(args.index), args.controller, int(args.repeat))
    if args.json:
        print_json(out)
    else:
        print(
            f"closed loop, run {out['index']} of seed {out['seed']} ({out['controller']}): "
            f"reset {out['reset_s']:.3f} s, FCS step {out['fcs_step_us']:.0f} us, plant step "
            f"{out['plant_step_us']:.0f} us, {out['steps']} steps = {out['sim_s']:.2f} s sim, "
            f"{out['real_time_factor']:.1f}x real time ({out['real_time_factor_with_reset']:.1f}x "
            f"with the reset), fly_docking {out['fly_docking_wall_s']:.3f} s"
        )
    return 0
