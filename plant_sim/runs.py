"""Per-run random draws of the paper's scenario (docs/design.md, "The paper's scenario").

Run ``i`` of root seed ``S`` is the same scenario whatever the controller and whichever tool
flies it (``aar campaign --seed S`` run i, ``aar sil --seed S`` = run 0): its generator is
``numpy.random.default_rng(SeedSequence(S).spawn(i + 1)[i])``.

Draws, in this order (the order is part of the contract):
  1. delta0_m (3,): start-position offset of the helicopter, each axis ~ U[-0.2, 0.2] m;
  2. crosswind_kt: steady horizontal crosswind across the track ~ U[-5, 5] kt (+ = from the
     left, i.e. blowing toward +East for a north-bound track);
  3. turbulence_seed: a 63-bit integer seeding the frozen Dryden field of that run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DELTA0_MAX_M = 0.2  # docs/design.md: delta_0 ~ U[-0.2, 0.2] m per axis
CROSSWIND_MAX_KT = 5.0  # docs/design.md: crosswind ~ U[-5, 5] kt


@dataclass(frozen=True, slots=True)
class RunDraw:
    root_seed: int
    index: int
    delta0_m: tuple[float, float, float]
    crosswind_kt: float
    turbulence_seed: int


def run_generator(root_seed: int, index: int) -> np.random.Generator:
    if index < 0:
        raise ValueError("index must be >= 0")
    child = np.random.SeedSequence(root_seed).spawn(index + 1)[index]
    return np.random.default_rng(child)


def draw_run(root_seed: int, index: int) -> RunDraw:
    rng = run_generator(root_seed, index)
    d0 = rng.uniform(-DELTA0_MAX_M, DELTA0_MAX_M, size=3)
    cw = float(rng.uniform(-CROSSWIND_MAX_KT, CROSSWIND_MAX_KT))
    ts = int(rng.integers(0, 2**63 - 1))
    return RunDraw(root_seed, index, (float(d0[0]), float(d0[1]), float(d0[2])), cw, ts)
