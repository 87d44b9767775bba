"""The inner loop's gain schedule: quasi-static 8-state models tabulated on airspeed.

This file format is the contract between the plant side (``aar schedule`` writes it from
``aar linearize``) and the FCS (which never imports the plant). ``fcs/data/schedule.json``::

    {"version": 1, "generated_by": "aar schedule", "alt_m": 1000.0, "weight_lb": 16000.0,
     "states": ["u","v","w","p","q","r","phi","theta"], "inputs": ["lat","lon","col","ped"],
     "points": [{"speed_kt": 0.0, "x_trim": [8 floats], "u_trim_pct": [4 floats],
                 "A": [[8 x 8]], "B": [[8 x 4]]}, ...]}

Each point is a level-flight trim at ``speed_kt`` (true airspeed) and the linear model
``xdot = A (x - x_trim) + B (u - u_trim_pct)`` of the 8 states
(u, v, w body velocity m/s; p, q, r rad/s; phi, theta rad), rotor, inflow and engine
residualised (quasi-static; docs/uh60.md §6.3 and section 1 "Linearise"); ``B`` per percent
of stick travel. Points are strictly increasing in speed. Loading is strict: a missing or
unknown key, a wrong shape, a non-finite number or an unsorted speed is a
:class:`link.params.ParamError` naming the field. ``Schedule.at(speed_kt)`` interpolates
linearly on airspeed and clamps at the table ends.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from link.params import ParamError

Arr = npt.NDArray[np.float64]

VERSION = 1
STATES: tuple[str, ...] = ("u", "v", "w", "p", "q", "r", "phi", "theta")
INPUTS: tuple[str, ...] = ("lat", "lon", "col", "ped")
NX, NU = len(STATES), len(INPUTS)
_TOP_KEYS = {"version", "generated_by", "alt_m", "weight_lb", "states", "inputs", "points"}
_POINT_KEYS = {"speed_kt", "x_trim", "u_trim_pct", "A", "B"}

# The packed model (``Schedule.packed_table``, ``fcs.inner_loop.pack_model``): what the inner
# loop uses of one ScheduledModel, flat: rows u, v, w, p, q, r of A (6 x 8, row-major), the
# same rows of B (6 x 4), x_trim (8), u_trim_pct (4).
PACKED_A, PACKED_B, PACKED_X, PACKED_U = 0, 48, 72, 80
PACKED_LEN = 84


@dataclass(frozen=True)
class ScheduledModel:
    """The quasi-static model at one airspeed: A (8, 8), B (8, 4), x_trim (8,), u_trim_pct (4,)."""

    speed_kt: float
    A: Arr
    B: Arr
    x_trim: Arr
    u_trim_pct: Arr


def _matrix(where: str, value: Any, shape: tuple[int, ...]) -> Arr:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParamError(where, f"expected numbers of shape {shape}") from None
    if arr.shape != shape:
        raise ParamError(where, f"expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ParamError(where, "contains a non-finite number")
    return arr


def _number(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ParamError(where, f"expected a finite number, got {value!r}")
    return float(value)


class Schedule:
    """Quasi-static models on an airspeed grid (see module doc). Immutable after construction."""

    def __init__(
        self,
        speeds_kt: npt.ArrayLike,
        A: npt.ArrayLike,
        B: npt.ArrayLike,
        x_trim: npt.ArrayLike,
        u_trim_pct: npt.ArrayLike,
        *,
        alt_m: float = 1000.0,
        weight_lb: float = 16000.0,
        generated_by: str = "aar schedule",
    ) -> None:
        w = "schedule"
        speeds = np.array(speeds_kt, dtype=float).reshape(-1)
        n = speeds.size
        if n < 1:
            raise ParamError(f"{w}.points", "needs at least one point")
        self.speeds_kt = _matrix(f"{w}.speed_kt", speeds, (n,))
        if n > 1 and not np.all(np.diff(self.speeds_kt) > 0.0):
            raise ParamError(f"{w}.points", "speed_kt must be strictly increasing")
        self.A = _matrix(f"{w}.A", A, (n, NX, NX))
        self.B = _matrix(f"{w}.B", B, (n, NX, NU))
        self.x_trim = _matrix(f"{w}.x_trim", x_trim, (n, NX))
        self.u_trim_pct = _matrix(f"{w}.u_trim_pct", u_trim_pct, (n, NU))
        for arr in (self.speeds_kt, self.A, self.B, self.x_trim, self.u_trim_pct):
            arr.setflags(write=False)
        self._packed = np.concatenate(
            (self.A[:, 0:6].reshape(n, 48), self.B[:, 0:6].reshape(n, 24), self.x_trim,
             self.u_trim_pct),
            axis=1,
        )  # fmt: skip
        self._packed.setflags(write=False)
        self.alt_m = float(alt_m)
        self.weight_lb = float(weight_lb)
        self.generated_by = str(generated_by)

    # ---------------------------------------------------------------- loading and saving
    @classmethod
    def default_path(cls) -> Path:
        return Path(str(resources.files("fcs") / "data" / "schedule.json"))

    @classmethod
    def load(cls, path: str | Path | None = None) -> Schedule:
        """Load strictly from ``path`` (default: the packaged ``fcs/data/schedule.json``)."""
        p = cls.default_path() if path is None else Path(path)
        try:
            text = p.read_text()
        except FileNotFoundError:
            raise ParamError(str(p), "schedule file not found (run `aar schedule`)") from None
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ParamError(str(p), f"malformed JSON: {exc}") from None
        return cls.from_dict(doc)

    @classmethod
    def from_dict(cls, doc: Any) -> Schedule:
        w = "schedule"
        if not isinstance(doc, dict):
            raise ParamError(w, "expected a JSON object")
        for key in doc:
            if key not in _TOP_KEYS:
                raise ParamError(f"{w}.{key}", "unknown key")
        for key in sorted(_TOP_KEYS):
            if key not in doc:
                raise ParamError(f"{w}.{key}", "is required")
        if doc["version"] != VERSION or isinstance(doc["version"], bool):
            raise ParamError(f"{w}.version", f"expected {VERSION}, got {doc['version']!r}")
        if not isinstance(doc["generated_by"], str):
            raise ParamError(f"{w}.generated_by", "expected a string")
        if list(doc["states"]) != list(STATES):
            raise ParamError(f"{w}.states", f"expected {list(STATES)}")
        if list(doc["inputs"]) != list(INPUTS):
            raise ParamError(f"{w}.inputs", f"expected {list(INPUTS)}")
        alt = _number(f"{w}.alt_m", doc["alt_m"])
        weight = _number(f"{w}.weight_lb", doc["weight_lb"])
        points = doc["points"]
        if not isinstance(points, list) or not points:
            raise ParamError(f"{w}.points", "expected a non-empty list")
        sp, As, Bs, xs, us = [], [], [], [], []
        for i, pt in enumerate(points):
            pw = f"{w}.points[{i}]"
            if not isinstance(pt, dict):
                raise ParamError(pw, "expected an object")
            for key in pt:
                if key not in _POINT_KEYS:
                    raise ParamError(f"{pw}.{key}", "unknown key")
            for key in sorted(_POINT_KEYS):
                if key not in pt:
                    raise ParamError(f"{pw}.{key}", "is required")
            sp.append(_number(f"{pw}.speed_kt", pt["speed_kt"]))
            As.append(_matrix(f"{pw}.A", pt["A"], (NX, NX)))
            Bs.append(_matrix(f"{pw}.B", pt["B"], (NX, NU)))
            xs.append(_matrix(f"{pw}.x_trim", pt["x_trim"], (NX,)))
            us.append(_matrix(f"{pw}.u_trim_pct", pt["u_trim_pct"], (NU,)))
        return cls(
            sp, As, Bs, xs, us, alt_m=alt, weight_lb=weight, generated_by=doc["generated_by"]
        )

    def to_dict(self) -> dict[str, Any]:
        return {
            "version": VERSION,
            "generated_by": self.generated_by,
            "alt_m": self.alt_m,
            "weight_lb": self.weight_lb,
            "states": list(STATES),
            "inputs": list(INPUTS),
            "points": [
                {
                    "speed_kt": float(self.speeds_kt[i]),
                    "x_trim": self.x_trim[i].tolist(),
                    "u_trim_pct": self.u_trim_pct[i].tolist(),
                    "A": self.A[i].tolist(),
                    "B": self.B[i].tolist(),
                }
                for i in range(self.speeds_kt.size)
            ],
        }

    def to_json(self) -> str:
        """Canonical text of the file (what ``aar schedule`` writes; stable for diffing)."""
        return json.dumps(self.to_dict(), indent=1) + "\n"

    # ---------------------------------------------------------------- interpolation
    def at(self, speed_kt: float) -> ScheduledModel:
        """The model at ``speed_kt``: linear in airspeed, clamped to the table's ends."""
        s = self.speeds_kt
        v = float(speed_kt)
        if s.size == 1 or v <= s[0]:
            i, f = 0, 0.0
        elif v >= s[-1]:
            i, f = s.size - 2, 1.0
        else:
            i = int(np.searchsorted(s, v, side="right")) - 1
            f = (v - s[i]) / (s[i + 1] - s[i])
        if s.size == 1:
            return ScheduledModel(v, self.A[0], self.B[0], self.x_trim[0], self.u_trim_pct[0])
        g = 1.0 - f
        return ScheduledModel(
            v,
            g * self.A[i] + f * self.A[i + 1],
            g * self.B[i] + f * self.B[i + 1],
            g * self.x_trim[i] + f * self.x_trim[i + 1],
            g * self.u_trim_pct[i] + f * self.u_trim_pct[i + 1],
        )

    def packed_table(self) -> tuple[Arr, Arr]:
        """(speeds_kt (n,), packed (n, PACKED_LEN)): the inner loop's part of every point,
        flat (``PACKED_*``), C-contiguous and read-only; ``fcs.inner_loop.inner_law``
        interpolates it on airspeed exactly as :meth:`at` does (elementwise, bit for bit)."""
        return self.speeds_kt, self._packed
