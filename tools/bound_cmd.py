"""``aar bound``: the paper's docking-error bound and invariant-set level (eq. 16)."""

from __future__ import annotations

import argparse

from fcs.bound import PAPER_DELTA_D_M_S2, PAPER_DELTA_R_M_S2, PAPER_KD, PAPER_KP, docking_bound
from tools.common import float_in, float_list, print_json

HELP = "the paper's docking-error bound (eq. 16)"


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--kp",
        type=float_list("kp", 3),
        default=list(PAPER_KP),
        help="K_P diagonal a,b,c (1/s^2); default the paper's 0.41,0.37,35",
    )
    p.add_argument(
        "--kd",
        type=float_list("kd", 3),
        default=list(PAPER_KD),
        help="K_D diagonal a,b,c (1/s); default the paper's 0.75,0.75,8.8",
    )
    p.add_argument(
        "--delta-d",
        type=float_in("delta_d", 0.0, None),
        default=PAPER_DELTA_D_M_S2,
        help="bound on ||xdd_D - xdd_D*|| (m/s^2); default 0.18",
    )
    p.add_argument(
        "--delta-r",
        type=float_in("delta_r", 0.0, None),
        default=PAPER_DELTA_R_M_S2,
        help="bound on ||(Rdd* - Rdd) xbar|| (m/s^2); default 0.51",
    )
    p.add_argument("--json", action="store_true", help="print one JSON object")


def run(args: argparse.Namespace) -> int:
    b = docking_bound(args.kp, args.kd, args.delta_d, args.delta_r)  # ParamError -> exit 2
    out = {
        "kp": list(args.kp),
        "kd": list(args.kd),
        "delta_D": b.delta_D_m_s2,
        "delta_R": b.delta_R_m_s2,
        "sigma_min_kp": b.sigma_min_kp,
        "sigma_max_kp": b.sigma_max_kp,
        "sigma_min_kd": b.sigma_min_kd,
        "e_norm_bound_m": b.e_norm_bound_m,
        "lyapunov_level": b.lyapunov_level,
    }
    if args.json:
        print_json(out)
    else:
        print(f"||e|| bound: {b.e_norm_bound_m:.4f} m   V level: {b.lyapunov_level:.4f}")
    return 0
