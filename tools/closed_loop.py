"""In-process closed loop: the full plant and the FCS cores wired directly, at the rates of
DESIGN.md (plant 200 Hz, FCS 100 Hz, drogue telemetry 50 Hz). The same cores run in the SIL
processes. (The lead writes ``fly_docking``; the result types here are the contract.)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from plant_sim.runs import RunDraw

CONTROLLERS = ("standard", "probe")


@dataclass(frozen=True)
class RunResult:
    """One docking run. ``history`` holds equal-length arrays sampled at the FCS rate:
    t_s (T,), e_m (T,3) the paper's error e (eq. 13), e_dot_m_s (T,3), p_PD_N_m (T,3) probe
    tip minus drogue (NED), a_D_N_m_s2 (T,3) drogue acceleration."""

    index: int
    root_seed: int
    controller: str
    crosswind_kt: float
    delta0_m: tuple[float, float, float]
    docked: bool  # the probe reached the drogue plane before the time limit
    success: bool  # docked and error <= 0.2 m
    docking_time_s: float  # NaN-free: -1.0 when not docked
    error_m: float  # ||x_P - x_D|| at the docking instant (or at the end when not docked)
    error_N_m: tuple[float, float, float]
    closure_rate_m_s: float
    lateral_rel_vel_m_s: float
    vertical_rel_vel_m_s: float
    inside_basket: bool
    delta_D_m_s2: float  # max_t ||xdd_D - xdd_D*||
    delta_R_m_s2: float  # max_t ||(Rdd* - Rdd) xbar||
    e_norm_max_m: float  # max_t ||e(t)||
    wall_s: float
    history: dict[str, np.ndarray] = field(default_factory=dict, repr=False, compare=False)


def fly_docking(draw: RunDraw, controller: str, **options: object) -> RunResult:
    """Fly run ``draw`` with ``controller`` ('standard' or 'probe'); see module doc."""
    raise NotImplementedError("fly_docking is wired by the lead once the plant and FCS exist")
