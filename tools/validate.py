"""``aar validate [--out DIR] [--json]``: the UH-60 plant against published flight test and
GenHel data, with a report.

Sources (copied into ``plant_sim/data/validation/``, each file's header names its primary
publication and who digitised it):

- NASA TM-88360 (Ballin 1987) Fig. B1: the USAAEFA level-flight trim flight test and the
  Sikorsky GenHel curve, 16,000 lb, CG FS 351.0 / WL 231.5 in, 5,250 ft density altitude
  (``ballin_b1.csv``); the plant is trimmed at that weight and CG at the ISA altitude of that
  density altitude (1600 m);
- NASA TM-85890 (Hilbert 1984) Table 4: GenHel's trim, 16,400 lb, CG FS 360.4 / WL 247.2 in,
  sea level (``tm85890_table4.csv``);
- USAAEFA reports 77-17 and 83-24: hover (OGE) and level-flight power coefficients
  (``usaaefa_power.csv``); the flight C_P is the engines' output, compared with the plant's
  main- plus tail-rotor shaft power plus the drive-train losses of NASA TM-88360 App. A
  (gearbox damping and accessories, which the plant does not carry; also reported without);
- Fletcher, ERF 1995, Figs. 3 and 4: on-axis frequency responses identified from flight at
  hover and 80 kt (``fletcher_1995.csv``); the plant's from its full-order linearisation
  (``plant_sim.uh60.linearize``, pitch-bias actuator at its steady law), 16,000 lb, sea
  level (Fletcher's weight and altitude were not available here). The model has no primary
  servos (GenHel's 1/(0.00114 s^2 + 0.0473 s + 1), CR-166309 section 5.5) nor stick
  dynamics; the comparison is the bare airframe's.

``run_validation()`` returns the summary (max and RMS error per quantity, the targets of
the targets with pass/fail); ``write_report(summary, out)`` writes "validation.md", the PNG
figures and ``validation.json`` atomically. Every figure is the plant's, measured when run.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from tools.common import atomic_write_bytes, atomic_write_text, print_json, to_jsonable

HELP = "the UH-60 against flight test: trim, power, Bode, report"
DATA = Path(__file__).resolve().parent.parent / "plant_sim" / "data" / "validation"
KT = 1852.0 / 3600.0
HP = 745.69987158227
LB_N = 4.4482216152605

# NASA TM-88360 Table C1 / Fig. B1 conditions
B1_WEIGHT_LB, B1_CG_FS, B1_CG_WL, B1_ALT_M = 16000.0, 351.0, 231.5, 1600.0
B1_RANGE_KT = (45.0, 145.0)  # the flight-test points compared (docs/validation.md: 50-140 kt)
B1_SPEEDS_KT = tuple(
    [0.0, 10.0, 20.0, 30.0, 40.0] + [45.0 + 5.0 * i for i in range(21)] + [150.0, 160.0]
)
# NASA TM-85890 Table 1 / Table 4
TM_WEIGHT_LB, TM_CG_FS, TM_CG_WL = 16400.0, 360.4, 247.2
# USAAEFA level-flight table row used: C_T = 65e-4 (sea level: 18,340 lb)
UA_CT = 65e-4
UA_MU = (0.14, 0.18, 0.22, 0.26, 0.30, 0.32)
# Drive-train losses of the UH-60A in NASA TM-88360 App. A "Drive Train Constants" (transcribed
# by jgaston93/eyas, data/uh60a/ballin_t700/drive_train_constants.txt): gearbox viscous damping
# DAMPBX = 50 ft lbf s at the rotor speed (HPDBX = DAMPBX Omega^2 / 550, eq. A5) and the nominal
# accessory load ACCHP = 40 hp. The plant carries neither; the USAAEFA C_P is the engines'
# output, so the comparison adds them to the plant's rotor shaft power.
GEARBOX_DAMPING_NMS = 50.0 * 1.3558179483314004  # ft lbf s -> N m s
ACCESSORY_W = 40.0 * 745.69987158227
# Fletcher conditions [EST]: the plant's nominal weight at sea level
FL_WEIGHT_LB, FL_ALT_M = 16000.0, 0.0
PCT_PER_IN = {"p_lat": 10.0, "q_lon": 10.0}  # 10 in of stick travel (CR-166309 Fig. 6.3.1)

B1_QUANTITIES = {  # name in ballin_b1.csv -> (trim field, unit)
    "longitudinal_pct": ("lon", "%"),
    "lateral_pct": ("lat", "%"),
    "collective_pct": ("col", "%"),
    "pedal_pct": ("ped", "%"),
    "pitch_deg": ("pitch", "deg"),
    "roll_deg": ("roll", "deg"),
    "main_rotor_power_hp": ("power_mr_hp", "hp"),
}
TARGETS_TEXT = {
    "b1_sticks_max": "B1 flight test 50-140 kt: every stick within 4 % of travel",
    "b1_lon_rms": "B1: longitudinal RMS <= 2.5 %",
    "b1_lat_rms": "B1: lateral RMS <= 2.5 %",
    "b1_col_rms": "B1: collective RMS <= 2.5 %",
    "b1_pitch_max": "B1: pitch within 1.0 deg",
    "tm_sticks_max": "TM-85890 Table 4, six speeds: every stick within 5 %",
    "tm_pitch_max": "TM-85890 Table 4: pitch within 1.5 deg",
    "hover_power": "USAAEFA hover OGE power within 5 %",
    "level_power": "USAAEFA level flight 80-140 kt power within 5 %",
    "bode_mag_rms": "Fletcher on-axis magnitude RMS within 2 dB (1-10 rad/s)",
    "bode_phase_rms": "Fletcher on-axis phase RMS within 15 deg (1-10 rad/s)",
}


# ----------------------------------------------------------------------------- data
def _rows(name: str) -> list[dict[str, str]]:
    with (DATA / name).open() as fh:
        return list(csv.DictReader(line for line in fh if not line.startswith("#")))


def load_b1() -> dict[str, dict[str, list[tuple[float, float]]]]:
    """{series: {quantity: [(TAS kt, value)]}} from ballin_b1.csv."""
    out: dict[str, dict[str, list[tuple[float, float]]]] = {}
    for r in _rows("ballin_b1.csv"):
        out.setdefault(r["series"], {}).setdefault(r["quantity"], []).append(
            (float(r["true_airspeed_kt"]), float(r["value"]))
        )
    return out


def load_tm85890() -> list[dict[str, float]]:
    """TM-85890 Table 4 in the plant's stick % (header of tm85890_table4.csv)."""
    out = []
    for r in _rows("tm85890_table4.csv"):
        out.append(
            {
                "speed_kt": float(r["speed_kt"]),
                "lon": 50.0 - 10.0 * float(r["lon_in"]),
                "lat": 50.0 + 10.0 * float(r["lat_in"]),
                "col": 10.0 * float(r["col_in"]),
                "ped": 50.0 + 100.0 * float(r["ped_in"]) / 5.38,
                "pitch": float(r["pitch_deg"]),
                "roll": float(r["roll_deg"]),
            }
        )
    return out


def load_usaaefa() -> tuple[tuple[float, float], dict[float, dict[float, float]]]:
    """((c0, k) of the hover fit, {C_T: {mu: C_P}}) from usaaefa_power.csv."""
    hover: dict[str, float] = {}
    level: dict[float, dict[float, float]] = {}
    with (DATA / "usaaefa_power.csv").open() as fh:
        lines = [ln.strip() for ln in fh if ln.strip() and not ln.startswith("#")]
    header: list[str] = []
    for ln in lines:
        cells = ln.split(",")
        if cells[0].startswith("hover_"):
            hover[cells[0]] = float(cells[1])
        elif cells[0] == "ct_x1e4":
            header = cells
        else:
            level[round(float(cells[0]) * 1e-4, 6)] = {
                float(h.split("_")[1]): float(v) * 1e-5
                for h, v in zip(header[1:], cells[1:], strict=True)
            }
    return (hover["hover_c0"], hover["hover_k"]), level


def load_fletcher() -> dict[tuple[str, str], dict[str, list[tuple[float, float]]]]:
    out: dict[tuple[str, str], dict[str, list[tuple[float, float]]]] = {}
    for r in _rows("fletcher_1995.csv"):
        key = (r["condition"], r["response"])
        out.setdefault(key, {}).setdefault(r["quantity"], []).append(
            (float(r["frequency_rad_s"]), float(r["value"]))
        )
    return out


# ----------------------------------------------------------------------------- model
def _trim_fields(tr: Any) -> dict[str, float]:
    c = tr.controls_pct
    return {
        "lon": float(c["lon"]),
        "lat": float(c["lat"]),
        "col": float(c["col"]),
        "ped": float(c["ped"]),
        "pitch": float(tr.pitch_deg),
        "roll": float(tr.roll_deg),
        "sideslip": float(tr.sideslip_deg),
        "power_kw": float(tr.power_kw),
        "power_mr_hp": float(tr.diag["power_mr_W"]) / HP,
        "pba": float(tr.pba_pct),
    }


def trim_sweep(model: Any, speeds_kt: tuple[float, ...], alt_m: float) -> list[dict[str, float]]:
    """Trims at ``speeds_kt`` (each seeded by the previous one)."""
    from plant_sim.uh60.trim import trim

    out = []
    x = u = None
    for v in speeds_kt:
        tr = trim(model, float(v), alt_m, x0=x, u0=u)
        x, u = tr.x, tr.u
        out.append({"speed_kt": float(v), **_trim_fields(tr)})
    return out


def _stats(errors: list[float]) -> dict[str, float]:
    e = np.asarray(errors, dtype=float)
    return {
        "max_abs": float(np.max(np.abs(e))) if e.size else 0.0,
        "rms": float(np.sqrt(np.mean(e * e))) if e.size else 0.0,
        "n": int(e.size),
    }


def _wrap_deg(d: float) -> float:
    return (d + 180.0) % 360.0 - 180.0


def validate_b1() -> dict[str, Any]:
    from plant_sim.uh60.model import UH60Model

    model = UH60Model.load(weight_lb=B1_WEIGHT_LB, fs_cg_in=B1_CG_FS, wl_cg_in=B1_CG_WL)
    sweep = trim_sweep(model, B1_SPEEDS_KT, B1_ALT_M)
    data = load_b1()
    speeds = np.array([p["speed_kt"] for p in sweep])
    out: dict[str, Any] = {"sweep": sweep, "quantities": {}}
    for q, (field, unit) in B1_QUANTITIES.items():
        model_v = np.array([p[field] for p in sweep])
        pts = [
            (v, y)
            for v, y in data["flight_test"].get(q, [])
            if B1_RANGE_KT[0] <= v <= B1_RANGE_KT[1]
        ]
        rows = []
        for v, y in pts:
            m = float(np.interp(v, speeds, model_v))
            err = m - y
            if unit == "hp":
                err = 100.0 * (m / y - 1.0)  # power: per cent of the flight value
            rows.append({"speed_kt": v, "flight": y, "model": m, "error": err})
        out["quantities"][q] = {
            "unit": "%" if unit == "hp" else unit,
            "points": rows,
            **_stats([r["error"] for r in rows]),
        }
        # against the Sikorsky GenHel curve of the same figure, every 10 kt from 50 to 140 kt
        gh = [(v, y) for v, y in data["genhel"].get(q, []) if 50.0 <= v <= 140.0]
        if gh:
            eg = []
            for v, y in gh:
                m = float(np.interp(v, speeds, model_v))
                eg.append(100.0 * (m / y - 1.0) if unit == "hp" else m - y)
            out.setdefault("genhel", {})[q] = _stats(eg)
    return out


def validate_tm85890() -> dict[str, Any]:
    from plant_sim.uh60.model import UH60Model

    model = UH60Model.load(weight_lb=TM_WEIGHT_LB, fs_cg_in=TM_CG_FS, wl_cg_in=TM_CG_WL)
    tm = load_tm85890()
    sweep = trim_sweep(model, tuple(r["speed_kt"] for r in tm), 0.0)
    out: dict[str, Any] = {"sweep": sweep, "quantities": {}}
    for q in ("lon", "lat", "col", "ped", "pitch"):
        rows = [
            {"speed_kt": r["speed_kt"], "genhel": r[q], "model": p[q], "error": p[q] - r[q]}
            for r, p in zip(tm, sweep, strict=True)
        ]
        out["quantities"][q] = {
            "unit": "deg" if q == "pitch" else "%",
            "points": rows,
            **_stats([r["error"] for r in rows]),
        }
    return out


def validate_power() -> dict[str, Any]:
    """Hover at TM-85890's 16,400 lb, sea level; level flight at C_T = 65e-4, sea level."""
    from plant_sim.atmosphere import isa
    from plant_sim.uh60.model import UH60Model
    from plant_sim.uh60.trim import trim

    (c0, k), level = load_usaaefa()
    rho = isa(0.0)[0]
    m0 = UH60Model.load()
    R = m0.rotor.radius_m
    vt = m0.omega_ref * R
    area = math.pi * R * R
    norm = rho * area * vt**3
    out: dict[str, Any] = {}
    model = UH60Model.load(weight_lb=TM_WEIGHT_LB)
    tr = trim(model, 0.0, 0.0)
    loss_w = GEARBOX_DAMPING_NMS * m0.omega_ref**2 + ACCESSORY_W
    ct = TM_WEIGHT_LB * LB_N / (rho * area * vt * vt)
    cp_flight = c0 + k * ct**1.5
    cp_shaft = tr.power_kw * 1e3 / norm
    cp_model = cp_shaft + loss_w / norm
    out["drive_train_loss_kw"] = loss_w / 1e3
    out["hover"] = {
        "weight_lb": TM_WEIGHT_LB,
        "ct": ct,
        "cp_flight": cp_flight,
        "cp_model": cp_model,
        "cp_model_shaft": cp_shaft,
        "power_flight_kw": cp_flight * norm / 1e3,
        "power_model_kw": cp_model * norm / 1e3,
        "power_shaft_kw": tr.power_kw,
        "error_pct": 100.0 * (cp_model / cp_flight - 1.0),
        "error_shaft_pct": 100.0 * (cp_shaft / cp_flight - 1.0),
    }
    w_lb = UA_CT * rho * area * vt * vt / LB_N
    model = UH60Model.load(weight_lb=w_lb)
    rows = []
    x = u = None
    for mu in UA_MU:
        v_kt = mu * vt / KT
        tr = trim(model, v_kt, 0.0, x0=x, u0=u)
        x, u = tr.x, tr.u
        cps = tr.power_kw * 1e3 / norm
        cpm = cps + loss_w / norm
        cpf = level[round(UA_CT, 6)][mu]
        rows.append(
            {
                "mu": mu,
                "speed_kt": v_kt,
                "cp_flight": cpf,
                "cp_model": cpm,
                "cp_model_shaft": cps,
                "error_pct": 100.0 * (cpm / cpf - 1.0),
                "error_shaft_pct": 100.0 * (cps / cpf - 1.0),
            }
        )
    out["level"] = {
        "ct": UA_CT,
        "weight_lb": w_lb,
        "points": rows,
        **_stats([r["error_pct"] for r in rows if 80.0 <= r["speed_kt"] <= 140.0]),
    }
    return out


def frequency_response(lin: Any, out_state: int, in_idx: int, w: np.ndarray) -> np.ndarray:
    """Complex response of state ``out_state`` to input ``in_idx`` of the full-order model."""
    A, B = lin.A, lin.B
    n = A.shape[0]
    return np.array([np.linalg.solve(1j * wk * np.eye(n) - A, B[:, in_idx])[out_state] for wk in w])


def _servo(w: np.ndarray) -> np.ndarray:
    """The primary servos' response (plant_sim.uh60.servos) at ``w`` rad/s."""
    from plant_sim.uh60.servos import SERVO_A_S2, SERVO_B_S

    s = 1j * np.asarray(w, dtype=float)
    return np.asarray(1.0 / (SERVO_A_S2 * s * s + SERVO_B_S * s + 1.0))


def validate_bode() -> dict[str, Any]:
    from plant_sim.uh60 import states as S
    from plant_sim.uh60.linearize import linearize
    from plant_sim.uh60.model import UH60Model
    from plant_sim.uh60.trim import trim

    model = UH60Model.load(weight_lb=FL_WEIGHT_LB)
    data = load_fletcher()
    lins = {}
    derivs = {}
    for cond, v in (("hover", 0.0), ("80kt", 80.0)):
        tr = trim(model, v, FL_ALT_M)
        lin = linearize(model, tr.x, tr.u, alt_m=FL_ALT_M)
        lins[cond] = lin
        derivs[cond] = lin.derivatives
    out: dict[str, Any] = {"responses": {}, "derivatives": derivs}
    w_plot = np.logspace(-1, np.log10(20.0), 120)
    chan = {"p_lat": (S.IP, S.ULAT), "q_lon": (S.IQ, S.ULON)}
    for (cond, resp), d in sorted(data.items()):
        si, ui = chan[resp]
        k = PCT_PER_IN[resp]
        mags = d["magnitude_db"]
        phs = d["phase_deg"]
        wm = np.array([w for w, _ in mags])
        hm = frequency_response(lins[cond], si, ui, wm) * k
        wp = np.array([w for w, _ in phs])
        hp = frequency_response(lins[cond], si, ui, wp) * k
        e_mag = [20.0 * math.log10(abs(h)) - y for h, (_, y) in zip(hm, mags, strict=True)]
        e_ph = [_wrap_deg(math.degrees(np.angle(h)) - y) for h, (_, y) in zip(hp, phs, strict=True)]
        # the same with the primary servos (PlantConfig.servos, off in these figures)
        hms, hps = hm * _servo(wm), hp * _servo(wp)
        e_mag_s = [20.0 * math.log10(abs(h)) - y for h, (_, y) in zip(hms, mags, strict=True)]
        e_ph_s = [
            _wrap_deg(math.degrees(np.angle(h)) - y) for h, (_, y) in zip(hps, phs, strict=True)
        ]
        hplot = frequency_response(lins[cond], si, ui, w_plot) * k
        out["responses"][f"{resp}_{cond}"] = {
            "magnitude_db": _stats(e_mag),
            "phase_deg": _stats(e_ph),
            "with_servos": {"magnitude_db": _stats(e_mag_s), "phase_deg": _stats(e_ph_s)},
            "flight": {"magnitude_db": mags, "phase_deg": phs},
            "model": {
                "w": w_plot.tolist(),
                "magnitude_db": (20.0 * np.log10(np.abs(hplot))).tolist(),
                "phase_deg": np.degrees(np.unwrap(np.angle(hplot))).tolist(),
            },
        }
    return out


def run_validation() -> dict[str, Any]:
    b1 = validate_b1()
    tm = validate_tm85890()
    pw = validate_power()
    bode = validate_bode()
    qb = b1["quantities"]
    qt = tm["quantities"]
    sticks_b1 = max(
        qb[q]["max_abs"] for q in ("longitudinal_pct", "lateral_pct", "collective_pct", "pedal_pct")
    )
    sticks_tm = max(qt[q]["max_abs"] for q in ("lon", "lat", "col", "ped"))
    mag_rms = max(r["magnitude_db"]["rms"] for r in bode["responses"].values())
    ph_rms = max(r["phase_deg"]["rms"] for r in bode["responses"].values())
    vals = {
        "b1_sticks_max": (sticks_b1, 4.0),
        "b1_lon_rms": (qb["longitudinal_pct"]["rms"], 2.5),
        "b1_lat_rms": (qb["lateral_pct"]["rms"], 2.5),
        "b1_col_rms": (qb["collective_pct"]["rms"], 2.5),
        "b1_pitch_max": (qb["pitch_deg"]["max_abs"], 1.0),
        "tm_sticks_max": (sticks_tm, 5.0),
        "tm_pitch_max": (qt["pitch"]["max_abs"], 1.5),
        "hover_power": (abs(pw["hover"]["error_pct"]), 5.0),
        "level_power": (pw["level"]["max_abs"], 5.0),
        "bode_mag_rms": (mag_rms, 2.0),
        "bode_phase_rms": (ph_rms, 15.0),
    }
    targets = {
        k: {"target": TARGETS_TEXT[k], "value": v, "limit": lim, "pass": bool(v <= lim)}
        for k, (v, lim) in vals.items()
    }
    return {"b1": b1, "tm85890": tm, "power": pw, "bode": bode, "targets": targets}


# ----------------------------------------------------------------------------- report
def _png(fig: Any) -> bytes:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return buf.getvalue()


def trim_figure(summary: dict[str, Any]) -> bytes:
    from matplotlib.figure import Figure

    b1, tm = summary["b1"], summary["tm85890"]
    data = load_b1()
    fig = Figure(figsize=(13, 10))
    panels = [
        ("longitudinal_pct", "lon", "longitudinal stick %"),
        ("lateral_pct", "lat", "lateral stick %"),
        ("collective_pct", "col", "collective %"),
        ("pedal_pct", "ped", "pedal %"),
        ("pitch_deg", "pitch", "pitch deg"),
        ("roll_deg", "roll", "roll deg"),
        ("main_rotor_power_hp", "power_mr_hp", "main-rotor power hp"),
    ]
    sp = [p["speed_kt"] for p in b1["sweep"]]
    tsp = [p["speed_kt"] for p in tm["sweep"]]
    tmd = load_tm85890()
    for i, (q, f, label) in enumerate(panels):
        ax = fig.add_subplot(3, 3, i + 1)
        ax.plot(sp, [p[f] for p in b1["sweep"]], "b-", label="plant, B1 conditions")
        gh = data["genhel"].get(q, [])
        if gh:
            ax.plot(*zip(*gh, strict=True), "k--", label="GenHel (TM-88360 B1)")
        ft = data["flight_test"].get(q, [])
        if ft:
            ax.plot(*zip(*ft, strict=True), "ro", label="flight test (TM-88360 B1)")
        if f in ("lon", "lat", "col", "ped", "pitch", "roll"):
            ax.plot(tsp, [p[f] for p in tm["sweep"]], "g:", label="plant, TM-85890 conditions")
            ax.plot(tsp, [r[f] for r in tmd], "gs", mfc="none", label="GenHel (TM-85890 Table 4)")
        ax.set_xlabel("true airspeed, kt")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if i == 0:
            ax.legend(fontsize=7)
    return _png(fig)


def bode_figure(summary: dict[str, Any]) -> bytes:
    from matplotlib.figure import Figure

    resp = summary["bode"]["responses"]
    fig = Figure(figsize=(12, 7))
    for j, (name, r) in enumerate(sorted(resp.items())):
        for i, q in enumerate(("magnitude_db", "phase_deg")):
            ax = fig.add_subplot(2, len(resp), i * len(resp) + j + 1)
            model_y = np.array(r["model"][q])
            fl = r["flight"][q]
            if q == "phase_deg" and fl:  # the plotted phase's branch (hover: -360 offset)
                w0 = fl[0][0]
                m0 = float(np.interp(w0, r["model"]["w"], model_y))
                model_y = model_y + 360.0 * round((fl[0][1] - m0) / 360.0)
            ax.semilogx(r["model"]["w"], model_y, "b-", label="plant (linear, PBA static)")
            ax.semilogx(*zip(*fl, strict=True), "ro", ms=3, label="flight (Fletcher 1995)")
            ax.set_title(name if i == 0 else "")
            ax.set_ylabel("dB (rad/s)/in" if i == 0 else "deg")
            ax.set_xlabel("rad/s")
            ax.grid(True, which="both", alpha=0.3)
            if i == 0 and j == 0:
                ax.legend(fontsize=7)
    return _png(fig)


def _fmt(v: float, d: int = 2) -> str:
    return f"{v:+.{d}f}"


def report_md(s: dict[str, Any]) -> str:
    L = [
        "# UH-60 plant validation",
        "",
        "Written by `aar validate`; every model figure is measured by that run. Sources: "
        "NASA TM-88360 (Ballin 1987) Fig. B1, NASA TM-85890 Table 4, USAAEFA reports 77-17 / "
        "83-24, Fletcher ERF 1995 (files and digitisers in `plant_sim/data/validation/`).",
        "",
        "## Targets",
        "",
        "| target | measured | limit | |",
        "|---|---|---|---|",
    ]
    for t in s["targets"].values():
        L.append(
            f"| {t['target']} | {t['value']:.2f} | {t['limit']:g} | "
            f"{'pass' if t['pass'] else 'FAIL'} |"
        )
    L += [
        "",
        "## Trim against the flight test (TM-88360 Fig. B1: 16,000 lb, CG FS 351.0 / WL "
        "231.5, 5,250 ft)",
        "",
        "![trim](trim.png)",
        "",
        "| TAS kt | " + " | ".join(f"{q} model / flight" for q in B1_QUANTITIES) + " |",
        "|---" * (len(B1_QUANTITIES) + 1) + "|",
    ]
    qs = s["b1"]["quantities"]
    n = len(qs["longitudinal_pct"]["points"])
    for i in range(n):
        cells = [f"{qs['longitudinal_pct']['points'][i]['speed_kt']:.1f}"]
        for q in B1_QUANTITIES:
            pts = qs[q]["points"]
            cells.append(f"{pts[i]['model']:.2f} / {pts[i]['flight']:.2f}" if i < len(pts) else "")
        L.append("| " + " | ".join(cells) + " |")
    L += [
        "",
        "| quantity | max abs error | RMS error | against the B1 GenHel curve, max / RMS |",
        "|---|---|---|---|",
    ]
    for q, d in qs.items():
        g = s["b1"].get("genhel", {}).get(q)
        gtxt = f"{g['max_abs']:.2f} / {g['rms']:.2f}" if g else ""
        L.append(f"| {q} ({d['unit']}) | {d['max_abs']:.2f} | {d['rms']:.2f} | {gtxt} |")
    L += [
        "",
        "## Trim against GenHel (TM-85890 Table 4: 16,400 lb, CG FS 360.4, sea level)",
        "",
        "| kt | "
        + " | ".join(f"{q} model / GenHel" for q in ("lon", "lat", "col", "ped", "pitch"))
        + " |",
        "|---" * 6 + "|",
    ]
    qt = s["tm85890"]["quantities"]
    for i, p in enumerate(qt["lon"]["points"]):
        cells = [f"{p['speed_kt']:g}"] + [
            f"{qt[q]['points'][i]['model']:.2f} / {qt[q]['points'][i]['genhel']:.2f}"
            for q in ("lon", "lat", "col", "ped", "pitch")
        ]
        L.append("| " + " | ".join(cells) + " |")
    L += ["", "| quantity | max abs error | RMS error |", "|---|---|---|"]
    for q, d in qt.items():
        L.append(f"| {q} ({d['unit']}) | {d['max_abs']:.2f} | {d['rms']:.2f} |")
    pw = s["power"]
    h = pw["hover"]
    L += [
        "",
        "## Power against USAAEFA (77-17, 83-24)",
        "",
        f"Hover OGE, {h['weight_lb']:.0f} lb, sea level: C_T {h['ct']:.5f}; flight C_P "
        f"{h['cp_flight']:.4e} ({h['power_flight_kw']:.0f} kW, engine output), plant C_P "
        f"{h['cp_model']:.4e} ({h['power_model_kw']:.0f} kW: main + tail rotor "
        f"{h['power_shaft_kw']:.0f} kW plus the drive-train losses of TM-88360 App. A, "
        f"{pw['drive_train_loss_kw']:.0f} kW): {_fmt(h['error_pct'], 1)} % "
        f"(rotors alone {_fmt(h['error_shaft_pct'], 1)} %).",
        "",
        f"Level flight, C_T {pw['level']['ct']:.4f} ({pw['level']['weight_lb']:.0f} lb, sea "
        "level):",
        "",
        "| mu | kt | C_P flight | C_P plant (with losses) | error % | rotors alone, error % |",
        "|---|---|---|---|---|---|",
    ]
    for r in pw["level"]["points"]:
        L.append(
            f"| {r['mu']:.2f} | {r['speed_kt']:.1f} | {r['cp_flight']:.3e} | "
            f"{r['cp_model']:.3e} | {_fmt(r['error_pct'], 1)} | {_fmt(r['error_shaft_pct'], 1)} |"
        )
    L += [
        "",
        "## Frequency responses against flight (Fletcher ERF 1995)",
        "",
        "![bode](bode.png)",
        "",
        "The last two columns: the same responses with the primary servos",
        "(`PlantConfig.servos`, off by default and in the first two columns;",
        'docs/turbulence.md, "Actuator dynamics").',
        "",
        "| response | magnitude RMS / max dB | phase RMS / max deg | with servos: magnitude"
        " RMS dB | with servos: phase RMS deg |",
        "|---|---|---|---|---|",
    ]
    for name, r in sorted(s["bode"]["responses"].items()):
        ws = r["with_servos"]
        L.append(
            f"| {name} | {r['magnitude_db']['rms']:.2f} / {r['magnitude_db']['max_abs']:.2f}"
            f" | {r['phase_deg']['rms']:.1f} / {r['phase_deg']['max_abs']:.1f}"
            f" | {ws['magnitude_db']['rms']:.2f} | {ws['phase_deg']['rms']:.1f} |"
        )
    L += [
        "",
        "## Quasi-static derivatives (16,000 lb, sea level; per % of stick)",
        "",
        "| | " + " | ".join(s["bode"]["derivatives"]["hover"]) + " |",
        "|---" * (len(s["bode"]["derivatives"]["hover"]) + 1) + "|",
    ]
    for cond, d in s["bode"]["derivatives"].items():
        L.append(f"| {cond} | " + " | ".join(f"{v:.4g}" for v in d.values()) + " |")
    L += [
        "",
        "Flight estimates (docs/validation.md, from Fletcher's 80 kt responses): "
        "Lp -2.7 to -3.4 /s, "
        "L_lat 0.117-0.129 rad/s^2 per %; Nr -0.70 /s, N_ped 0.028 rad/s^2 per %.",
        "",
    ]
    return "\n".join(L)


def write_report(summary: dict[str, Any], out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(out / "trim.png", trim_figure(summary))
    atomic_write_bytes(out / "bode.png", bode_figure(summary))
    atomic_write_text(out / "validation.md", report_md(summary))
    atomic_write_text(
        out / "validation.json", json.dumps(to_jsonable(compact(summary)), indent=1) + "\n"
    )


def compact(summary: dict[str, Any]) -> dict[str, Any]:
    """The JSON summary: targets, max and RMS errors per quantity, the compared points."""
    b1 = {q: {k: v for k, v in d.items()} for q, d in summary["b1"]["quantities"].items()}
    tm = {q: {k: v for k, v in d.items()} for q, d in summary["tm85890"]["quantities"].items()}
    bode = {
        n: {"magnitude_db": r["magnitude_db"], "phase_deg": r["phase_deg"]}
        for n, r in summary["bode"]["responses"].items()
    }
    return {
        "targets": summary["targets"],
        "b1_flight_test": b1,
        "b1_genhel": summary["b1"].get("genhel", {}),
        "tm85890": tm,
        "power": summary["power"],
        "bode": bode,
        "derivatives": summary["bode"]["derivatives"],
    }


def register(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="validation", help="report directory (default ./validation)")
    p.add_argument("--json", action="store_true", help="print the JSON summary")


def run(args: argparse.Namespace) -> int:
    summary = run_validation()
    out = Path(args.out)
    write_report(summary, out)
    if args.json:
        print_json(compact(summary))
    else:
        for t in summary["targets"].values():
            print(
                f"{'pass' if t['pass'] else 'FAIL'}  {t['target']}: {t['value']:.2f} "
                f"(limit {t['limit']:g})"
            )
        print(f"aar validate: wrote {out / 'validation.md'}")
    return 0
