"""``aar response --speed-kt V [--alt-m H] [--weight-lb W] [--cg-fs IN] [--pba on|off]
--input lat|lon|col|ped --step-pct D [--at-s T0] [--duration-s T] --json``: an open-loop
step of one stick from a level-flight trim of the UH-60, the bare airframe with the
pitch-bias actuator (when on) acting, no FCS.

The stick step is in percent of travel in the trim convention (+ = right lateral, aft
longitudinal, up collective, right pedal), applied at ``at_s`` and held. The plant is the
UH-60 alone (``plant_sim.uh60.model``, no tanker, hose or wind) integrated by fixed-step
RK4 at 200 Hz (``plant_sim.integrator``) with the sticks and the actuator held over each
10 ms control period, as in the plant process. Output (one sample per control period):
``t_s``, body rates ``p_deg_s q_deg_s r_deg_s``, Euler angles ``phi_deg theta_deg
psi_deg``, body velocities ``u_m_s v_m_s w_m_s``, the pilot's sticks ``lat_pct lon_pct
col_pct ped_pct`` and ``pba_pct``. A step that takes the stick outside 0-100 % is refused
(one line naming it, exit 2); so is a trim that does not converge (exit 1).
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING

import numpy as np

from tools.common import float_in, print_json
from tools.uh60_args import add_condition_args, load_model

if TYPE_CHECKING:
    from plant_sim.uh60.model import UH60Model
    from plant_sim.uh60.trim import TrimResult

HELP = "open-loop stick step from a level-flight trim of the UH-60"
INPUTS = ("lat", "lon", "col", "ped")
DT_S = 0.005  # RK4 step (the plant's 200 Hz)
PERIOD_US = 10_000  # control period: sticks and actuator held (the plant's 100 Hz)


class StepError(ValueError):
    """A step the stick cannot make (saturation); the message names the argument."""


def step_response(
    model: UH60Model,
    tr: TrimResult,
    channel: str,
    step_pct: float,
    *,
    at_s: float = 1.0,
    duration_s: float = 10.0,
    pba: bool | None = None,
) -> dict[str, list[float]]:
    """Simulate the step from trim ``tr`` (``plant_sim.uh60.trim.TrimResult``); returns
    the time histories of the module docstring (lists, one sample per 10 ms)."""
    from plant_sim.atmosphere import isa
    from plant_sim.integrator import uh60_rk4_steps_xd
    from plant_sim.uh60 import states as S
    from plant_sim.uh60.airframe_data import RHO_SL
    from plant_sim.uh60.pba import PitchBiasActuator

    j = INPUTS.index(channel)
    u0 = np.array(tr.u, dtype=float)
    if not (0.0 <= u0[j] + step_pct <= 100.0):
        raise StepError(
            f"step_pct: {channel} {u0[j]:.1f} % + {step_pct:g} % leaves the stick's 0-100 % travel"
        )
    on = model.pba.enabled if pba is None else bool(pba)
    act = PitchBiasActuator(model.pba)
    rho, _, _, a_sound, _ = isa(tr.alt_m)
    sig = math.sqrt(rho / RHO_SL)
    x = np.array(tr.x, dtype=float)
    act.reset(float(x[S.ITHETA]), float(x[S.IQ]), float(np.linalg.norm(x[S.IU : S.IW + 1]) * sig))
    wind = np.zeros((3, 3))
    u_eff = u0.copy()
    u_eff[S.ULON] += act.value_pct if on else 0.0
    xd, _ = model.deriv(x, u_eff, alt_m=tr.alt_m)
    for _ in range(3):  # the acceleration-dependent loads' fixed point at the start
        xd, _ = model.deriv(x, u_eff, xdot_prev=xd, alt_m=tr.alt_m)
    n_per = int(round(PERIOD_US * 1e-6 / DT_S))
    n = int(round(duration_s * 1e6 / PERIOD_US))
    k_step = int(round(at_s * 1e6 / PERIOD_US))
    keys = (
        "t_s",
        "p_deg_s",
        "q_deg_s",
        "r_deg_s",
        "phi_deg",
        "theta_deg",
        "psi_deg",
        "u_m_s",
        "v_m_s",
        "w_m_s",
        "lat_pct",
        "lon_pct",
        "col_pct",
        "ped_pct",
        "pba_pct",
    )
    out: dict[str, list[float]] = {k: [] for k in keys}
    d = math.degrees
    for k in range(n + 1):
        u = u0.copy()
        if k >= k_step:
            u[j] += step_pct
        veq = float(np.linalg.norm(x[S.IU : S.IW + 1])) * sig
        p_pba = act.step(PERIOD_US, float(x[S.ITHETA]), float(x[S.IQ]), veq) if on else 0.0
        row = (
            k * PERIOD_US * 1e-6,
            d(x[S.IP]),
            d(x[S.IQ]),
            d(x[S.IR]),
            d(x[S.IPHI]),
            d(x[S.ITHETA]),
            d(x[S.IPSI]),
            x[S.IU],
            x[S.IV],
            x[S.IW],
            u[0],
            u[1],
            u[2],
            u[3],
            p_pba,
        )
        for key, v in zip(keys, row, strict=True):
            out[key].append(float(v))
        if k == n:
            break
        u_eff = u.copy()
        u_eff[S.ULON] += p_pba
        x = uh60_rk4_steps_xd(x, xd, u_eff, wind, DT_S, n_per, rho, a_sound, *model.packed)
        if not np.all(np.isfinite(x)):
            raise FloatingPointError(f"the response diverged at t = {(k + 1) * 0.01:.2f} s")
    return out


def register(p: argparse.ArgumentParser) -> None:
    add_condition_args(p)
    p.add_argument("--input", choices=INPUTS, required=True, help="stick stepped")
    p.add_argument(
        "--step-pct",
        type=float_in("step_pct", -100.0, 100.0),
        required=True,
        help="step, %% of travel (+ right, aft, up, right pedal)",
    )
    p.add_argument(
        "--at-s",
        type=float_in("at_s", 0.0, 600.0),
        default=1.0,
        help="time of the step, s (default 1)",
    )
    p.add_argument(
        "--duration-s",
        type=float_in("duration_s", 0.01, 600.0),
        default=10.0,
        help="length of the run, s (default 10)",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    from plant_sim.uh60.trim import TrimError, trim

    model = load_model(args, "response")
    if model is None:
        return 2
    try:
        tr = trim(model, args.speed_kt, args.alt_m)
    except TrimError as exc:
        print(f"aar response: {exc}", file=sys.stderr)
        return 1
    try:
        out = step_response(
            model, tr, args.input, args.step_pct, at_s=args.at_s, duration_s=args.duration_s
        )
    except StepError as exc:
        print(f"aar response: {exc}", file=sys.stderr)
        return 2
    except FloatingPointError as exc:
        print(f"aar response: {exc}", file=sys.stderr)
        return 1
    doc = {
        "speed_kt": args.speed_kt,
        "alt_m": args.alt_m,
        "weight_lb": args.weight_lb,
        "cg_fs_in": float(model.airframe.station_cg_in[0]),
        "pba": bool(model.pba.enabled),
        "input": args.input,
        "step_pct": args.step_pct,
        "at_s": args.at_s,
        "trim_controls_pct": tr.controls_pct,
        **out,
    }
    if args.json:
        print_json(doc)
        return 0
    i_end = len(out["t_s"]) - 1
    print(
        f"response to {args.input} {args.step_pct:+g} % at {args.at_s:g} s, {args.speed_kt:g} kt: "
        f"after {out['t_s'][i_end]:g} s p {out['p_deg_s'][i_end]:.2f} q {out['q_deg_s'][i_end]:.2f}"
        f" r {out['r_deg_s'][i_end]:.2f} deg/s, phi {out['phi_deg'][i_end]:.2f} theta "
        f"{out['theta_deg'][i_end]:.2f} deg"
    )
    return 0
